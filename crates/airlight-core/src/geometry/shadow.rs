//! Exact shadow volumes: where along a view ray a light is blocked.
//!
//! The reference renderer does not sample visibility along a ray; it computes the set of ray
//! parameters `t` where the segment from `x(t)` to the light (or, for a directional light, the
//! half-line from `x(t)` back towards it) crosses a surface, as a union of intervals.
//!
//! - A segment from the light to `x` meets a closed surface or a mesh exactly when it crosses one
//!   of its faces, so the shadow of an object is the union of the shadows of its faces.
//! - The shadow of a convex planar polygon from a point light `L` is the convex region
//!   `{x : x lies beyond the polygon's plane, seen from L, and inside every plane through L and an
//!   edge}`; for a directional light the edge planes contain the direction of travel instead.
//!   Along a ray each of these half-spaces is `a + b t >= 0`, so the shadow is one interval,
//!   found by clipping: exact up to rounding.
//! - A sphere's shadow is bounded by the cone (point light) or cylinder (directional light)
//!   tangent to it and by the sphere itself; the ray's crossings of those quadrics cut it into
//!   pieces of constant visibility, and the midpoint of each piece is classified exactly.
//!
//! Groups of faces (one scene object) are culled first by the cone or cylinder around the
//! object's bounding sphere.
//!
//! Uses: `geometry`; used by: `geometry`, `light`, `reference`.

use super::{Primitive, Shape};
use glam::DVec3;

/// Where the light comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightOrigin {
    /// A point or spot light at this position (m).
    Point(DVec3),
    /// A directional light travelling along this unit direction.
    Directional(DVec3),
}

/// Half-space `n · x - c >= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HalfSpace {
    n: DVec3,
    c: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Volume {
    /// Intersection of half-spaces (at most 5: a quad's four edges and its plane).
    Convex {
        planes: [HalfSpace; 5],
        count: usize,
    },
    Sphere {
        center: DVec3,
        radius: f64,
    },
}

/// A bounding sphere of a group, for culling.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bound {
    center: DVec3,
    radius: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct Group {
    bound: Bound,
    volumes: Vec<Volume>,
}

/// The shadow volumes of every primitive for one light.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowVolumes {
    origin: LightOrigin,
    groups: Vec<Group>,
}

/// Roots of `a t² + b t + c = 0` (none, one or two, ascending), robust to `a ~ 0`.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return vec![];
    }
    if a.abs() <= 1e-14 * scale {
        return if b != 0.0 { vec![-c / b] } else { vec![] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return vec![];
    }
    // q = -(b + sign(b) sqrt(disc)) / 2 avoids cancellation; roots q/a and c/q.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let mut r = if q != 0.0 { vec![q / a, c / q] } else { vec![0.0] };
    r.sort_by(f64::total_cmp);
    r
}

impl ShadowVolumes {
    /// Builds the volumes of `primitives` (grouped by their object) for one light.
    pub fn new(origin: LightOrigin, primitives: &[Primitive]) -> ShadowVolumes {
        let mut groups: Vec<Group> = Vec::new();
        let mut group_of_object: std::collections::HashMap<usize, usize> = Default::default();
        let mut points: Vec<Vec<DVec3>> = Vec::new();
        for p in primitives {
            let Some(volume) = volume_of(origin, &p.shape) else { continue };
            let g = *group_of_object.entry(p.object).or_insert_with(|| {
                groups.push(Group { bound: Bound { center: DVec3::ZERO, radius: 0.0 }, volumes: vec![] });
                points.push(vec![]);
                groups.len() - 1
            });
            groups[g].volumes.push(volume);
            let b = p.shape.bounds();
            points[g].extend([b.min, b.max]);
        }
        for (g, pts) in groups.iter_mut().zip(points) {
            let mut b = super::Aabb::empty();
            for p in pts {
                b.grow(p);
            }
            g.bound = Bound { center: b.center(), radius: 0.5 * b.diagonal() * (1.0 + 1e-9) + 1e-9 };
        }
        ShadowVolumes { origin, groups }
    }

    /// The light these volumes belong to.
    pub fn origin(&self) -> LightOrigin {
        self.origin
    }

    /// Sorted, disjoint intervals of `[t0, t1]` where the ray `o + t d` is lit (visible from the
    /// light), appended to `out` (which is cleared first).
    pub fn lit_intervals(&self, o: DVec3, d: DVec3, t0: f64, t1: f64, out: &mut Vec<(f64, f64)>) {
        out.clear();
        let mut shadow: Vec<(f64, f64)> = Vec::new();
        for group in &self.groups {
            if !self.may_shadow(&group.bound, o, d, t0, t1) {
                continue;
            }
            for v in &group.volumes {
                match v {
                    Volume::Convex { planes, count } => {
                        if let Some(iv) = clip(&planes[..*count], o, d, t0, t1) {
                            shadow.push(iv);
                        }
                    }
                    Volume::Sphere { center, radius } => {
                        self.sphere_shadow(*center, *radius, o, d, t0, t1, &mut shadow)
                    }
                }
            }
        }
        shadow.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut cursor = t0;
        for (a, b) in shadow {
            if a > cursor {
                out.push((cursor, a));
            }
            cursor = cursor.max(b);
        }
        if cursor < t1 {
            out.push((cursor, t1));
        }
    }

    /// Whether `x` is visible from the light, by the same volumes (used by tests).
    pub fn visible(&self, x: DVec3) -> bool {
        let mut out = Vec::new();
        // A degenerate ray of length zero at x.
        self.lit_intervals(x, DVec3::X, 0.0, 0.0, &mut out);
        !out.is_empty() || self.groups.iter().all(|g| g.volumes.iter().all(|v| !self.inside(v, x)))
    }

    fn inside(&self, v: &Volume, x: DVec3) -> bool {
        match v {
            Volume::Convex { planes, count } => planes[..*count].iter().all(|h| h.n.dot(x) - h.c >= 0.0),
            Volume::Sphere { center, radius } => self.sphere_blocks(*center, *radius, x),
        }
    }

    /// Conservative cull: can the ray pass through the shadow of the bounding sphere? Tests the
    /// ray against the double cone (or the cylinder) tangent to the sphere.
    fn may_shadow(&self, b: &Bound, o: DVec3, d: DVec3, t0: f64, t1: f64) -> bool {
        let (a2, b1, c0) = match self.origin {
            LightOrigin::Point(l) => {
                let axis = b.center - l;
                let dist2 = axis.length_squared();
                if dist2 <= b.radius * b.radius {
                    return true;
                }
                let axis = axis / dist2.sqrt();
                let cos2 = 1.0 - b.radius * b.radius / dist2;
                let w = o - l;
                let (da, wa) = (d.dot(axis), w.dot(axis));
                // Inside the double cone where (x-L)·a)² - cos²α |x-L|² >= 0.
                (da * da - cos2, 2.0 * (da * wa - cos2 * d.dot(w)), wa * wa - cos2 * w.dot(w))
            }
            LightOrigin::Directional(wdir) => {
                let p = o - b.center;
                let dp = d - d.dot(wdir) * wdir;
                let pp = p - p.dot(wdir) * wdir;
                // Inside the cylinder where r² - |perp(x - c)|² >= 0.
                (-dp.dot(dp), -2.0 * dp.dot(pp), b.radius * b.radius - pp.dot(pp))
            }
        };
        let f = |t: f64| (a2 * t + b1) * t + c0;
        let finite_t1 = if t1.is_finite() { t1 } else { f64::MAX.sqrt() };
        if f(t0) >= 0.0 || f(finite_t1) >= 0.0 {
            return true;
        }
        // Both ends outside: inside somewhere between only if the parabola peaks above zero there.
        if a2 < 0.0 {
            let tv = -b1 / (2.0 * a2);
            return tv > t0 && tv < finite_t1 && f(tv) >= 0.0;
        }
        false
    }

    /// Does the path from the light to `x` meet the sphere?
    fn sphere_blocks(&self, center: DVec3, radius: f64, x: DVec3) -> bool {
        match self.origin {
            LightOrigin::Point(l) => {
                // |L + s e - c|² = r² for s in [0, 1], e = x - L.
                let e = x - l;
                let p = l - center;
                let roots = quadratic_roots(e.dot(e), 2.0 * e.dot(p), p.dot(p) - radius * radius);
                roots.len() == 2 && roots[1] >= 0.0 && roots[0] <= 1.0
            }
            LightOrigin::Directional(w) => {
                // |x - λ w - c|² = r² for λ >= 0.
                let p = x - center;
                let roots = quadratic_roots(1.0, -2.0 * p.dot(w), p.dot(p) - radius * radius);
                roots.len() == 2 && roots[1] >= 0.0
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn sphere_shadow(
        &self,
        center: DVec3,
        radius: f64,
        o: DVec3,
        d: DVec3,
        t0: f64,
        t1: f64,
        out: &mut Vec<(f64, f64)>,
    ) {
        let p = o - center;
        let mut cuts = quadratic_roots(d.dot(d), 2.0 * d.dot(p), p.dot(p) - radius * radius);
        match self.origin {
            LightOrigin::Point(l) => {
                let axis = center - l;
                let dist2 = axis.length_squared();
                if dist2 > radius * radius {
                    let axis = axis / dist2.sqrt();
                    let cos2 = 1.0 - radius * radius / dist2;
                    let w = o - l;
                    let (da, wa) = (d.dot(axis), w.dot(axis));
                    cuts.extend(quadratic_roots(
                        da * da - cos2,
                        2.0 * (da * wa - cos2 * d.dot(w)),
                        wa * wa - cos2 * w.dot(w),
                    ));
                }
            }
            LightOrigin::Directional(w) => {
                let dp = d - d.dot(w) * w;
                let pp = p - p.dot(w) * w;
                cuts.extend(quadratic_roots(dp.dot(dp), 2.0 * dp.dot(pp), pp.dot(pp) - radius * radius));
            }
        }
        let mut knots = vec![t0];
        knots.extend(cuts.into_iter().filter(|&t| t > t0 && t < t1));
        knots.push(t1);
        knots.sort_by(f64::total_cmp);
        for w in knots.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a && !(a == b && t0 == t1) {
                continue;
            }
            let mid = if b.is_finite() { 0.5 * (a + b) } else { a + 1.0 + a.abs() };
            if self.sphere_blocks(center, radius, o + mid * d) {
                out.push((a, b));
            }
        }
    }
}

/// Clips `[t0, t1]` by the half-spaces `n · (o + t d) - c >= 0`.
fn clip(planes: &[HalfSpace], o: DVec3, d: DVec3, t0: f64, t1: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (t0, t1);
    for h in planes {
        let a = h.n.dot(o) - h.c;
        let b = h.n.dot(d);
        if b > 0.0 {
            lo = lo.max(-a / b);
        } else if b < 0.0 {
            hi = hi.min(-a / b);
        } else if a < 0.0 {
            return None;
        }
        if lo > hi {
            return None;
        }
    }
    if hi > lo || (hi == lo && t0 == t1) {
        Some((lo, hi))
    } else {
        None
    }
}

/// The shadow volume of one primitive from one light (None where it has no volume, e.g. a
/// polygon seen edge-on from the light).
fn volume_of(origin: LightOrigin, shape: &Shape) -> Option<Volume> {
    if let Shape::Sphere { center, radius } = *shape {
        return Some(Volume::Sphere { center, radius });
    }
    let poly = shape.polygon()?;
    let n = (poly[1] - poly[0]).cross(poly[poly.len() - 1] - poly[0]).normalize();
    let centroid = poly.iter().copied().sum::<DVec3>() / poly.len() as f64;
    // Orient a plane through `point` so that `inside` is on its positive side.
    let oriented = |hn: DVec3, point: DVec3, inside: DVec3| {
        let hn = if hn.dot(inside - point) < 0.0 { -hn } else { hn };
        HalfSpace { n: hn, c: hn.dot(point) }
    };
    let mut list: Vec<HalfSpace> = Vec::with_capacity(5);
    match origin {
        LightOrigin::Point(l) => {
            let side = n.dot(l - poly[0]);
            if side.abs() < 1e-12 {
                return None;
            }
            // Beyond the polygon's plane, seen from L: the opposite side from L.
            list.push(HalfSpace { n: -side.signum() * n, c: -side.signum() * n.dot(poly[0]) });
            for i in 0..poly.len() {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                let m = (a - l).cross(b - l);
                if m.length_squared() == 0.0 {
                    return None;
                }
                list.push(oriented(m.normalize(), l, centroid));
            }
        }
        LightOrigin::Directional(w) => {
            let side = n.dot(w);
            if side.abs() < 1e-12 {
                return None;
            }
            // Beyond the plane along the direction of travel.
            list.push(HalfSpace { n: side.signum() * n, c: side.signum() * n.dot(poly[0]) });
            for i in 0..poly.len() {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                let m = (b - a).cross(w);
                if m.length_squared() == 0.0 {
                    return None;
                }
                list.push(oriented(m.normalize(), a, centroid));
            }
        }
    }
    let mut planes = [HalfSpace { n: DVec3::ZERO, c: 0.0 }; 5];
    let count = list.len();
    planes[..count].copy_from_slice(&list);
    Some(Volume::Convex { planes, count })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prim(shape: Shape) -> Primitive {
        Primitive { shape, object: 0, one_sided: false }
    }

    /// Brute force: sample the ray densely and test each point with a shadow ray through the
    /// primitive's own intersection routine; the intervals must agree with the samples.
    fn check_against_brute_force(origin: LightOrigin, shape: Shape, o: DVec3, d: DVec3, t1: f64) {
        let vols = ShadowVolumes::new(origin, &[prim(shape)]);
        let mut lit = Vec::new();
        vols.lit_intervals(o, d, 0.0, t1, &mut lit);
        let n = 4000;
        let mut mismatches = 0;
        for i in 0..n {
            let t = (i as f64 + 0.5) / n as f64 * t1;
            let x = o + t * d;
            let blocked = match origin {
                LightOrigin::Point(l) => {
                    let len = (l - x).length();
                    shape.intersect(x, (l - x) / len, 1e-9, len - 1e-9).is_some()
                }
                LightOrigin::Directional(w) => shape.intersect(x, -w, 1e-9, f64::INFINITY).is_some(),
            };
            let in_lit = lit.iter().any(|&(a, b)| t >= a && t <= b);
            if in_lit == blocked {
                mismatches += 1;
            }
        }
        assert_eq!(mismatches, 0, "{origin:?} {shape:?}: lit {lit:?}");
    }

    #[test]
    fn polygon_and_sphere_shadows_match_brute_force() {
        let shapes = [
            Shape::Sphere { center: DVec3::new(0.3, 1.0, 0.1), radius: 0.4 },
            Shape::Parallelogram {
                corner: DVec3::new(-0.5, 1.0, -0.5),
                edge_u: DVec3::new(1.0, 0.1, 0.0),
                edge_v: DVec3::new(0.0, 0.0, 0.7),
            },
            Shape::Triangle {
                p0: DVec3::new(-0.5, 1.2, -0.5),
                p1: DVec3::new(0.6, 0.9, -0.3),
                p2: DVec3::new(0.0, 1.1, 0.8),
            },
        ];
        let origins = [
            LightOrigin::Point(DVec3::new(0.1, 3.0, 0.2)),
            LightOrigin::Directional(DVec3::new(0.2, -1.0, 0.1).normalize()),
        ];
        let rays = [
            (DVec3::new(-4.0, 0.0, 0.3), DVec3::new(1.0, 0.05, 0.0).normalize()),
            (DVec3::new(0.2, -1.0, -4.0), DVec3::new(0.0, 0.3, 1.0).normalize()),
            (DVec3::new(-3.0, 4.0, 0.0), DVec3::new(1.0, -1.2, 0.05).normalize()),
        ];
        for &origin in &origins {
            for &shape in &shapes {
                for &(o, d) in &rays {
                    check_against_brute_force(origin, shape, o, d, 9.0);
                }
            }
        }
    }

    #[test]
    fn quadratic_roots_are_accurate() {
        assert_eq!(quadratic_roots(1.0, -3.0, 2.0), vec![1.0, 2.0]);
        let r = quadratic_roots(1.0, -1e8, 1.0);
        assert!((r[0] - 1e-8).abs() < 1e-20);
        assert!(quadratic_roots(1.0, 0.0, 1.0).is_empty());
    }
}
