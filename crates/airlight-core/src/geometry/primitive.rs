//! Surface primitives: spheres, parallelograms (quads and box faces) and triangles, and their
//! ray intersections.
//!
//! Uses: `geometry`; used by: `geometry`.

use super::Aabb;
use glam::DVec3;

/// The shape of a primitive. Parallelograms are `corner + a edge_u + b edge_v`, a, b in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    Sphere { center: DVec3, radius: f64 },
    Parallelogram { corner: DVec3, edge_u: DVec3, edge_v: DVec3 },
    Triangle { p0: DVec3, p1: DVec3, p2: DVec3 },
}

/// A primitive with the index of the scene object it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Primitive {
    pub shape: Shape,
    /// Index into the scene's objects (for albedo and emission).
    pub object: usize,
    /// One-sided lighting: only the side the geometric normal points to is lit; the back side
    /// reflects nothing. Quads are one-sided; spheres, boxes and meshes are two-sided (each side
    /// is lit by the lights on its side, which for closed shapes is the outward normal).
    pub one_sided: bool,
}

impl Shape {
    pub fn bounds(&self) -> Aabb {
        match *self {
            Shape::Sphere { center, radius } => Aabb::new(center - DVec3::splat(radius), center + DVec3::splat(radius)),
            Shape::Parallelogram { corner, edge_u, edge_v } => {
                let mut b = Aabb::empty();
                for p in [corner, corner + edge_u, corner + edge_v, corner + edge_u + edge_v] {
                    b.grow(p);
                }
                b
            }
            Shape::Triangle { p0, p1, p2 } => {
                let mut b = Aabb::empty();
                for p in [p0, p1, p2] {
                    b.grow(p);
                }
                b
            }
        }
    }

    /// The vertices of a planar shape, in order (None for a sphere).
    pub fn polygon(&self) -> Option<Vec<DVec3>> {
        match *self {
            Shape::Sphere { .. } => None,
            Shape::Parallelogram { corner, edge_u, edge_v } => {
                Some(vec![corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v])
            }
            Shape::Triangle { p0, p1, p2 } => Some(vec![p0, p1, p2]),
        }
    }

    /// Nearest intersection of the ray `o + t d` with `t` in `(t_min, t_max)`: the parameter
    /// and the geometric unit normal (outward for spheres, `edge_u x edge_v` or
    /// `(p1 - p0) x (p2 - p0)` for planar shapes).
    pub fn intersect(&self, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> Option<(f64, DVec3)> {
        match *self {
            Shape::Sphere { center, radius } => {
                // |o + t d - c|² = r²: t² (d·d) + 2 t (d·p) + p·p - r² = 0 with p = o - c.
                let p = o - center;
                let a = d.dot(d);
                let hb = d.dot(p);
                let c = p.dot(p) - radius * radius;
                let disc = hb * hb - a * c;
                if disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                for t in [(-hb - sq) / a, (-hb + sq) / a] {
                    if t > t_min && t < t_max {
                        return Some((t, (o + t * d - center) / radius));
                    }
                }
                None
            }
            Shape::Parallelogram { corner, edge_u, edge_v } => {
                plane_hit(o, d, corner, edge_u, edge_v, t_min, t_max, |a, b| {
                    (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)
                })
            }
            Shape::Triangle { p0, p1, p2 } => {
                plane_hit(o, d, p0, p1 - p0, p2 - p0, t_min, t_max, |a, b| a >= 0.0 && b >= 0.0 && a + b <= 1.0)
            }
        }
    }
}

/// Ray against the plane through `p` spanned by `e1`, `e2` (Möller and Trumbore 1997): solve
/// `o + t d = p + a e1 + b e2` by Cramer's rule, then test `(a, b)` with `inside`.
#[allow(clippy::too_many_arguments)]
fn plane_hit(
    o: DVec3,
    d: DVec3,
    p: DVec3,
    e1: DVec3,
    e2: DVec3,
    t_min: f64,
    t_max: f64,
    inside: impl Fn(f64, f64) -> bool,
) -> Option<(f64, DVec3)> {
    let pvec = d.cross(e2);
    let det = e1.dot(pvec);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let tvec = o - p;
    let a = tvec.dot(pvec) * inv;
    let qvec = tvec.cross(e1);
    let b = d.dot(qvec) * inv;
    if !inside(a, b) {
        return None;
    }
    let t = e2.dot(qvec) * inv;
    if t > t_min && t < t_max {
        Some((t, e1.cross(e2).normalize()))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intersections() {
        let s = Shape::Sphere { center: DVec3::new(0.0, 0.0, -5.0), radius: 1.0 };
        let (t, n) = s.intersect(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), 0.0, f64::INFINITY).unwrap();
        assert!((t - 4.0).abs() < 1e-12 && (n - DVec3::Z).length() < 1e-12);
        let q = Shape::Parallelogram {
            corner: DVec3::new(-1.0, -1.0, -2.0),
            edge_u: DVec3::X * 2.0,
            edge_v: DVec3::Y * 2.0,
        };
        let (t, n) = q.intersect(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), 0.0, f64::INFINITY).unwrap();
        assert!((t - 2.0).abs() < 1e-12 && (n - DVec3::Z).length() < 1e-12);
        assert!(q.intersect(DVec3::new(1.5, 0.0, 0.0), DVec3::new(0.0, 0.0, -1.0), 0.0, f64::INFINITY).is_none());
        let tri = Shape::Triangle {
            p0: DVec3::new(0.0, 0.0, -1.0),
            p1: DVec3::new(1.0, 0.0, -1.0),
            p2: DVec3::new(0.0, 1.0, -1.0),
        };
        assert!(tri.intersect(DVec3::new(0.2, 0.2, 0.0), DVec3::new(0.0, 0.0, -1.0), 0.0, 10.0).is_some());
        assert!(tri.intersect(DVec3::new(0.6, 0.6, 0.0), DVec3::new(0.0, 0.0, -1.0), 0.0, 10.0).is_none());
    }
}
