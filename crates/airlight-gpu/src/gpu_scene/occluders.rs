//! Rays on the GPU: the scene's primitives and the `bvh` crate's hierarchy over them, flattened
//! for a walk without a stack (`airlight_core::geometry::FlatNode`), as storage buffers that
//! `occluders.wgsl` reads, with each primitive's material for the traced camera pass.
//!
//! Surfaces use them for exact shadows, as the CPU reference does: a shadow map decides a
//! surface point's visibility to within a texel, and a pixel that a texel's error puts on the
//! wrong side of a shadow edge is wrong by the whole light (relative error of order 1 or more),
//! which a relative RMSE cannot forgive. The medium keeps the paper's shadow maps: there the
//! error is averaged along the ray.
//!
//! Uses: `shader`; used by: `beams::fragment`, `beams::resources`, `budget`, `gpu_scene`.

use airlight_core::geometry::{Geometry, Shape};
use airlight_core::scene::Scene;
use wgpu::util::DeviceExt;

/// A node of the flat hierarchy (see `occluders.wgsl`'s `BvhNode`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuNode {
    pub lo: [f32; 3],
    /// Next node when the ray meets the box; `u32::MAX` at a leaf.
    pub entry: u32,
    pub hi: [f32; 3],
    /// Next node otherwise (and after a leaf).
    pub exit: u32,
    /// The leaf's primitive.
    pub primitive: u32,
    pub _pad: [u32; 3],
}

/// A primitive (see `occluders.wgsl`'s `Occluder`): kind 0 sphere (`a` = centre and radius),
/// 1 parallelogram, 2 triangle (`a` = corner, `e1`, `e2` = edges).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuOccluder {
    pub kind: u32,
    pub _pad: [u32; 3],
    pub a: [f32; 4],
    pub e1: [f32; 4],
    pub e2: [f32; 4],
}

/// A primitive's surface for the traced camera pass (`surfaces.wgsl`'s `Material`): albedo
/// (w = 1 when one-sided) and emission (W/(m² sr)).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuMaterial {
    pub albedo: [f32; 4],
    pub emission: [f32; 4],
}

/// The three buffers, and the offset (m) shadow rays start off a surface (1e-6 of the scene's
/// size: a few times the f32 rounding of the hit point; the ray skips its own primitive).
pub struct Occluders {
    pub nodes: wgpu::Buffer,
    pub primitives: wgpu::Buffer,
    pub materials: wgpu::Buffer,
    pub ray_offset: f32,
    /// The scene's primitives (`primitives` holds one record more where there are none).
    pub count: usize,
}

/// The materials of the primitives of `geometry` (the scene's), in the order of [`records`].
pub fn materials(scene: &Scene, geometry: &Geometry) -> Vec<GpuMaterial> {
    let f = |v: airlight_core::Rgb, w: f32| [v.x as f32, v.y as f32, v.z as f32, w];
    geometry
        .primitives
        .iter()
        .map(|p| {
            let o = &scene.objects[p.object];
            GpuMaterial { albedo: f(o.albedo, if p.one_sided { 1.0 } else { 0.0 }), emission: f(o.emission, 0.0) }
        })
        .collect()
}

/// The records of a scene's primitives (its `geometry`) and their flat hierarchy.
pub fn records(geometry: &Geometry) -> (Vec<GpuNode>, Vec<GpuOccluder>) {
    let f = |v: glam::DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    let prims = geometry
        .primitives
        .iter()
        .map(|p| match p.shape {
            Shape::Sphere { center, radius } => GpuOccluder {
                kind: crate::shader::OCCLUDER_SPHERE,
                _pad: [0; 3],
                a: f(center, radius),
                e1: [0.0; 4],
                e2: [0.0; 4],
            },
            Shape::Parallelogram { corner, edge_u, edge_v } => GpuOccluder {
                kind: crate::shader::OCCLUDER_PARALLELOGRAM,
                _pad: [0; 3],
                a: f(corner, 0.0),
                e1: f(edge_u, 0.0),
                e2: f(edge_v, 0.0),
            },
            Shape::Triangle { p0, p1, p2 } => GpuOccluder {
                kind: crate::shader::OCCLUDER_TRIANGLE,
                _pad: [0; 3],
                a: f(p0, 0.0),
                e1: f(p1 - p0, 0.0),
                e2: f(p2 - p0, 0.0),
            },
        })
        .collect();
    let nodes = geometry
        .flatten()
        .iter()
        .map(|n| {
            // The bvh crate leaves a leaf's box empty; give it its primitive's, which the
            // lit-interval kernel's shadow cull and the ray walks read.
            let bounds =
                if n.entry == u32::MAX { geometry.primitives[n.primitive as usize].shape.bounds() } else { n.bounds };
            // Widen the boxes by f32 rounding so a box test never misses what the exact one meets.
            let pad = 1e-5 * (1.0 + bounds.diagonal().min(1e12));
            let lo = (bounds.min - glam::DVec3::splat(pad)).as_vec3().to_array();
            let hi = (bounds.max + glam::DVec3::splat(pad)).as_vec3().to_array();
            GpuNode { lo, entry: n.entry, hi, exit: n.exit, primitive: n.primitive, _pad: [0; 3] }
        })
        .collect();
    (nodes, prims)
}

impl Occluders {
    pub fn new(device: &wgpu::Device, scene: &Scene, scene_size: f64) -> Occluders {
        // One hierarchy for both: building it is the costly part.
        let geometry = scene.geometry();
        let (nodes, prims) = records(&geometry);
        let storage = |label, bytes: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            })
        };
        // Empty scenes still bind one (unvisited) record of each.
        let empty = GpuNode { lo: [0.0; 3], entry: u32::MAX, hi: [0.0; 3], exit: 1, primitive: u32::MAX, _pad: [0; 3] };
        let node_bytes: Vec<u8> =
            bytemuck::cast_slice(if nodes.is_empty() { std::slice::from_ref(&empty) } else { &nodes }).to_vec();
        let prim_bytes: Vec<u8> = if prims.is_empty() { vec![0; 64] } else { bytemuck::cast_slice(&prims).to_vec() };
        let mats = materials(scene, &geometry);
        let mat_bytes: Vec<u8> = if mats.is_empty() { vec![0; 32] } else { bytemuck::cast_slice(&mats).to_vec() };
        Occluders {
            nodes: storage("shadow-ray hierarchy", &node_bytes),
            primitives: storage("shadow-ray primitives", &prim_bytes),
            materials: storage("primitive materials", &mat_bytes),
            ray_offset: (1e-6 * (1.0 + scene_size)) as f32,
            count: prims.len(),
        }
    }
}
