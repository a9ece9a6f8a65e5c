//! Ray casting through a bounding volume hierarchy (the `bvh` crate, SAH build).
//!
//! Uses: `geometry`; used by: `geometry`.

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

/// A node of the hierarchy flattened for traversal without a stack (the GPU's shadow rays):
/// visit nodes in order from 0; at an inner node go to `entry` when the ray meets `bounds`,
/// else to `exit`; at a leaf (`entry == u32::MAX`; `bounds` holds its primitive, and a walk
/// may test the box first or not) test `primitive` and go to `exit`. The walk ends at an index
/// past the last node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatNode {
    pub bounds: Aabb,
    pub entry: u32,
    pub exit: u32,
    /// Index into [`Geometry::primitives`] (leaves only).
    pub primitive: u32,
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

    /// The hierarchy as [`FlatNode`]s (empty without primitives): one node per node of the
    /// tree, 2n - 1 for n primitives, in depth-first order, each with its own box (a leaf's is
    /// the box its parent keeps for it). The bvh crate's own flat form puts a navigating node
    /// above every leaf as well, 3n - 2 in all: half as many again, and a million-triangle mesh
    /// past a 128 MiB storage binding.
    pub fn flatten(&self) -> Vec<FlatNode> {
        use bvh::bvh::BvhNode;
        let Some(bvh) = self.bvh.as_ref() else { return Vec::new() };
        let to_aabb =
            |b: &BAabb<f64, 3>| Aabb::new(DVec3::new(b.min.x, b.min.y, b.min.z), DVec3::new(b.max.x, b.max.y, b.max.z));
        enum Step {
            Enter(usize, Aabb),
            /// The subtree of the node at this flat index is done: its exit is the next index.
            Leave(usize),
        }
        let mut out: Vec<FlatNode> = Vec::with_capacity(bvh.nodes.len());
        let mut stack = vec![Step::Enter(0, self.bounds)];
        while let Some(step) = stack.pop() {
            match step {
                Step::Leave(at) => out[at].exit = out.len() as u32,
                Step::Enter(node, bounds) => {
                    let at = out.len();
                    match &bvh.nodes[node] {
                        BvhNode::Leaf { shape_index, .. } => out.push(FlatNode {
                            bounds,
                            entry: u32::MAX,
                            exit: at as u32 + 1,
                            primitive: self.leaves[*shape_index].index as u32,
                        }),
                        BvhNode::Node { child_l_index, child_l_aabb, child_r_index, child_r_aabb, .. } => {
                            out.push(FlatNode { bounds, entry: at as u32 + 1, exit: 0, primitive: u32::MAX });
                            stack.push(Step::Leave(at));
                            stack.push(Step::Enter(*child_r_index, to_aabb(child_r_aabb)));
                            stack.push(Step::Enter(*child_l_index, to_aabb(child_l_aabb)));
                        }
                    }
                }
            }
        }
        out
    }

    /// Whether anything blocks `o + t d` for `t` in `(t_min, t_max)`.
    pub fn occluded(&self, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> bool {
        let Some(bvh) = self.bvh.as_ref() else { return false };
        let ray = Ray::new(point(o), Vector3::new(d.x, d.y, d.z));
        bvh.traverse_iterator(&ray, &self.leaves)
            .any(|leaf| self.primitives[leaf.index].shape.intersect(o, d, t_min, t_max).is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Shape;

    /// The stackless walk of `flatten`'s nodes, as the GPU's shadow rays do it.
    fn flat_occluded(g: &Geometry, nodes: &[FlatNode], o: DVec3, d: DVec3, t_max: f64) -> bool {
        let mut i = 0usize;
        while i < nodes.len() {
            let n = &nodes[i];
            if n.entry == u32::MAX {
                if g.primitives[n.primitive as usize].shape.intersect(o, d, 0.0, t_max).is_some() {
                    return true;
                }
                i = n.exit as usize;
            } else if n.bounds.ray_interval(o, d, 0.0, t_max).is_some() {
                i = n.entry as usize;
            } else {
                i = n.exit as usize;
            }
        }
        false
    }

    #[test]
    fn flattened_walk_agrees_with_the_hierarchy() {
        // A cloud of small triangles and spheres; shadow rays between random points.
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut prims = Vec::new();
        for i in 0..200 {
            let c = DVec3::new(rnd(), rnd(), rnd()) * 10.0;
            let shape = if i % 5 == 0 {
                Shape::Sphere { center: c, radius: 0.3 }
            } else {
                let e = |r: &mut dyn FnMut() -> f64| DVec3::new(r() - 0.5, r() - 0.5, r() - 0.5);
                Shape::Triangle { p0: c, p1: c + e(&mut rnd), p2: c + e(&mut rnd) }
            };
            prims.push(Primitive { shape, object: 0, one_sided: false });
        }
        let g = Geometry::new(prims);
        let nodes = g.flatten();
        assert!(nodes.iter().filter(|n| n.entry == u32::MAX).count() == 200, "every primitive is a leaf");
        assert_eq!(nodes.len(), 2 * 200 - 1, "one node per node of the tree");
        for n in nodes.iter().filter(|n| n.entry == u32::MAX) {
            let b = g.primitives[n.primitive as usize].shape.bounds();
            assert!(
                n.bounds.min.cmple(b.min).all() && n.bounds.max.cmpge(b.max).all(),
                "a leaf's box holds its primitive"
            );
        }
        let mut blocked = 0;
        for _ in 0..2000 {
            let a = DVec3::new(rnd(), rnd(), rnd()) * 10.0;
            let b = DVec3::new(rnd(), rnd(), rnd()) * 10.0;
            let d = (b - a).normalize();
            let t = (b - a).length();
            let want = g.occluded(a, d, 0.0, t);
            assert_eq!(flat_occluded(&g, &nodes, a, d, t), want);
            blocked += usize::from(want);
        }
        assert!(blocked > 100 && blocked < 1900, "the test rays must be mixed: {blocked} blocked");
    }
}
