//! Axis-aligned boxes.
//!
//! Uses: nothing; used by: `geometry`.

use glam::DVec3;

/// An axis-aligned box `[min, max]` (m), with `min <= max` per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub fn new(min: DVec3, max: DVec3) -> Aabb {
        Aabb { min, max }
    }

    /// The empty box (grows to anything by `union`).
    pub fn empty() -> Aabb {
        Aabb { min: DVec3::splat(f64::INFINITY), max: DVec3::splat(f64::NEG_INFINITY) }
    }

    pub fn grow(&mut self, p: DVec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// Whether `p` is inside or on the box.
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    pub fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }

    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).length()
    }

    /// Slab test (Kay and Kajiya 1986): the parameter interval of the ray `o + t d` inside the
    /// box, intersected with `[t_min, t_max]`; None when they do not overlap. Per axis the ray is
    /// inside between `(min - o)/d` and `(max - o)/d`; an axis with `d = 0` keeps the ray inside
    /// only if `o` lies within that slab.
    pub fn ray_interval(&self, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (t_min, t_max);
        for a in 0..3 {
            if d[a] == 0.0 {
                if o[a] < self.min[a] || o[a] > self.max[a] {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / d[a];
            let (mut n, mut f) = ((self.min[a] - o[a]) * inv, (self.max[a] - o[a]) * inv);
            if n > f {
                std::mem::swap(&mut n, &mut f);
            }
            t0 = t0.max(n);
            t1 = t1.min(f);
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_test() {
        let b = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let (t0, t1) = b.ray_interval(DVec3::new(-3.0, 0.0, 0.0), DVec3::X, 0.0, f64::INFINITY).unwrap();
        assert_eq!((t0, t1), (2.0, 4.0));
        assert!(b.ray_interval(DVec3::new(-3.0, 2.0, 0.0), DVec3::X, 0.0, f64::INFINITY).is_none());
        let (t0, t1) = b.ray_interval(DVec3::ZERO, DVec3::Y, 0.0, f64::INFINITY).unwrap();
        assert_eq!((t0, t1), (0.0, 1.0));
    }
}
