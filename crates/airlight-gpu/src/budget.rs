//! What a scene asks of the device, checked against the adapter's limits before anything is
//! built: a clear error that names the limit, the adapter and what to change, instead of a
//! validation panic deep inside wgpu (a 16384² image, hundreds of point lights, a mesh of
//! millions of triangles).
//!
//! Each GPU object a frame creates whose size follows the scene is counted here with the size
//! its renderer gives it: the image buffers (16 bytes a pixel: the image, the sky or the host's
//! background), the camera pass's targets (the image's size), the shadow faces (a layer of a
//! texture array each: six per point light, one per directional light, one per spot light (six
//! for a spot wider than 45°), of
//! `shadow_resolution`² 4-byte texels, in two textures of that size: the distances and the
//! primitive IDs), the light maps' texels (16 bytes each), the scene's
//! triangles for the raster passes and its primitives and hierarchy for the traced ones.
//!
//! Uses: `gpu_scene`, `gpu_scene::light_faces`, `gpu_scene::occluders`, `shadow_maps::pyramid`;
//! used by: `crate`, `embed::embedded`, `frame`.

use crate::gpu_scene::GpuScene;
use crate::Gpu;
use airlight_core::scene::Scene;

/// The most memory the shadow faces may take (bytes): wgpu does not say how much memory a
/// device has, so airlight holds its largest allocation to what any desktop GPU of the last
/// decade, and lavapipe, can give (an allocation past the device's memory is an out-of-memory
/// abort, not an error).
pub const MAX_SHADOW_BYTES: u64 = 2 << 30;

/// One object's need against one limit.
struct Need {
    what: String,
    need: u64,
    limit: u64,
    limit_name: &'static str,
}

fn mib(bytes: u64) -> String {
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
    } else {
        format!("{:.1} MiB", bytes as f64 / (1u64 << 20) as f64)
    }
}

/// An error where `scene` drawn with shadow faces of `shadow_resolution` texels needs more
/// than `gpu`'s adapter allows, naming the first limit passed.
pub fn check(gpu: &Gpu, scene: &Scene, shadow_resolution: u32) -> Result<(), String> {
    let limits = gpu.device.limits();
    let (w, h) = (scene.camera.width as u64, scene.camera.height as u64);
    let storage = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    let faces: u64 = scene.lights.iter().map(|l| u64::from(crate::gpu_scene::light_faces::faces_of(l))).sum();
    let (vertices, texels) = GpuScene::sizes(scene);
    let vertex_bytes = vertices * std::mem::size_of::<crate::gpu_scene::Vertex>() as u64;
    let primitives = scene.primitive_count() as u64;
    let bytes = |label: &str, n: u64| -> Need {
        Need {
            what: format!("{label} ({})", mib(n)),
            need: n,
            limit: storage,
            limit_name: "max_storage_buffer_binding_size",
        }
    };
    let needs = [
        Need {
            what: format!("the {w}x{h} image's side"),
            need: w.max(h),
            limit: limits.max_texture_dimension_2d as u64,
            limit_name: "max_texture_dimension_2d",
        },
        bytes(&format!("the {w}x{h} image's buffer"), w * h * 16),
        Need {
            what: format!("the {faces} shadow faces of {} light(s)", scene.lights.len()),
            need: faces,
            limit: limits.max_texture_array_layers as u64,
            limit_name: "max_texture_array_layers",
        },
        Need {
            what: format!(
                "the {faces} shadow faces of {shadow_resolution}² texels ({})",
                mib(faces * (shadow_resolution as u64).pow(2) * 4)
            ),
            need: faces * (shadow_resolution as u64).pow(2) * 4,
            limit: MAX_SHADOW_BYTES,
            limit_name: "shadow-map budget (bytes, airlight_gpu::budget::MAX_SHADOW_BYTES)",
        },
        Need {
            what: format!("the shadow faces' {shadow_resolution}-texel side"),
            need: shadow_resolution as u64,
            limit: limits.max_texture_dimension_2d as u64,
            limit_name: "max_texture_dimension_2d",
        },
        bytes(
            &format!("the min/max pyramid of the {faces} shadow faces"),
            crate::shadow_maps::pyramid::bytes(faces as u32, shadow_resolution),
        ),
        bytes("the light maps' texels", texels * 16),
        Need {
            what: format!("the scene's {vertices} raster vertices ({})", mib(vertex_bytes)),
            need: vertex_bytes,
            limit: limits.max_buffer_size,
            limit_name: "max_buffer_size",
        },
        bytes(
            &format!("the {primitives} primitives' records"),
            primitives * std::mem::size_of::<crate::gpu_scene::occluders::GpuOccluder>() as u64,
        ),
        // The flat hierarchy has 2n - 1 nodes for n primitives (Geometry::flatten).
        bytes(
            &format!("the hierarchy of {primitives} primitives"),
            2 * primitives * std::mem::size_of::<crate::gpu_scene::occluders::GpuNode>() as u64,
        ),
    ];
    match needs.iter().find(|n| n.need > n.limit) {
        None => Ok(()),
        Some(n) => Err(format!(
            "{} needs {}, past the {} of {} ({}): render smaller, with fewer lights or a smaller --shadow-resolution, or on the CPU (--backend cpu)",
            n.what,
            n.need,
            n.limit_name,
            n.limit,
            gpu.adapter_name()
        )),
    }
}
