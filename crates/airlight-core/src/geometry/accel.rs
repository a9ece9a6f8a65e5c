//! Ray casting through a bounding volume hierarchy (the `bvh` crate, SAH build).

use super::{Aabb, Primitive};
use bvh::aabb::{Aabb as BAabb, Bounded};
use bvh::bounding_hierarchy::BHShape;
use bvh::bvh::Bvh;
use bvh::ray::Ray;
use glam::DVec3;
use nalgebra::{Point3, Vector3};

/// A BVH leaf: a primitive's index and its (slightly padded) bounds.
struct Leaf {
    index: usize,
    bounds: BAabb<f64, 3>,
    node: usize,
}

impl Bounded<f64, 3> for Leaf {
    fn aabb(&self) -> BAabb<f64, 3> {
        self.bounds
    }
}

impl BHShape<f64, 3> for Leaf {
    fn set_bh_node_index(&mut self, i: usize) {
        self.node = i;
    }
    fn bh_node_index(&self) -> usize {
        self.node
    }
}

/// The nearest surface along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter (m, for a unit direction).
    pub t: f64,
    /// Geometric unit normal of the primitive (not flipped towards the ray).
    pub normal: DVec3,
    /// Index of the primitive in [`Geometry::primitives`].
    pub primitive: usize,
}

/// All primitives of a scene with a BVH over them.
pub struct Geometry {
    pub primitives: Vec<Primitive>,
    leaves: Vec<Leaf>,
    bvh: Option<Bvh<f64, 3>>,
    /// Bounds of all primitives (empty when there are none).
    pub bounds: Aabb,
}

fn point(v: DVec3) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

impl Geometry {
    pub fn new(primitives: Vec<Primitive>) -> Geometry {
        let mut bounds = Aabb::empty();
        let mut leaves: Vec<Leaf> = primitives
            .iter()
            .enumerate()
            .map(|(index, p)| {
                let b = p.shape.bounds();
                bounds = bounds.union(&b);
                // Pad flat boxes (quads, axis-aligned triangles) so the slab test sees them.
                let pad = DVec3::splat(1e-9 * (1.0 + b.diagonal()));
                Leaf { index, bounds: BAabb::with_bounds(point(b.min - pad), point(b.max + pad)), node: 0 }
            })
            .collect();
        let bvh = if leaves.is_empty() { None } else { Some(Bvh::build(&mut leaves)) };
        Geometry { primitives, leaves, bvh, bounds }
    }

    /// Nearest hit of `o + t d` with `t` in `(t_min, t_max)`.
    pub fn closest_hit(&self, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let ray = Ray::new(point(o), Vector3::new(d.x, d.y, d.z));
        let mut best: Option<Hit> = None;
        for leaf in bvh.traverse_iterator(&ray, &self.leaves) {
            let limit = best.map_or(t_max, |h| h.t);
            if let Some((t, normal)) = self.primitives[leaf.index].shape.intersect(o, d, t_min, limit) {
                best = Some(Hit { t, normal, primitive: leaf.index });
            }
        }
        best
    }

    /// Whether anything blocks `o + t d` for `t` in `(t_min, t_max)`.
    pub fn occluded(&self, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> bool {
        let Some(bvh) = self.bvh.as_ref() else { return false };
        let ray = Ray::new(point(o), Vector3::new(d.x, d.y, d.z));
        bvh.traverse_iterator(&ray, &self.leaves)
            .any(|leaf| self.primitives[leaf.index].shape.intersect(o, d, t_min, t_max).is_some())
    }
}
