//! The constants the host and the shaders share, defined here once and emitted into WGSL.
//!
//! Every module begins with [`physics`]: these constants as WGSL `const` declarations, then
//! `physics.wgsl`. The records' codes (a light's kind, a shadow face's, an occluder's, the phase
//! model) are written by the host with the Rust constants below and tested by the shaders with
//! the same names, so that neither side types a number the other must match. (The records'
//! layouts are checked by `layout.rs`.)
//!
//! Uses: nothing; used by: `crate`, `beams::camera_pass`, `beams::fragment`,
//! `beams::methods::dobashi2002::fused`, `beams::methods::dobashi2002::intervals`,
//! `beams::methods::dobashi2002::planes`, `beams::resources`, `display`, `embed::embedded`,
//! `gpu_scene`, `gpu_scene::light_faces`, `gpu_scene::occluders`, `q_table`, `shadow_maps`,
//! `sky::stages`, `view`.

/// `GpuLight::kind`: a point light.
pub const LIGHT_POINT: u32 = 0;
/// `GpuLight::kind`: a spot light.
pub const LIGHT_SPOT: u32 = 1;
/// `GpuLight::kind`: a directional light.
pub const LIGHT_DIRECTIONAL: u32 = 2;

/// `GpuFace::kind`: a cube face of a point light (or a spot wider than 45°), holding the
/// distance |x - L|.
pub const FACE_RADIAL: u32 = 0;
/// `GpuFace::kind`: a directional light's face, holding the distance along its direction.
pub const FACE_PLANAR: u32 = 1;
/// `GpuFace::kind`: a spot light's only face, a perspective view along its axis fitted to its
/// cone, holding the distance |x - L|.
pub const FACE_SPOT: u32 = 2;

/// `GpuOccluder::kind`: a sphere (`a` = centre and radius).
pub const OCCLUDER_SPHERE: u32 = 0;
/// `GpuOccluder::kind`: a parallelogram (`a` a corner, `e1` and `e2` its edges).
pub const OCCLUDER_PARALLELOGRAM: u32 = 1;
/// `GpuOccluder::kind`: a triangle (`a` a vertex, `e1` and `e2` the edges from it).
pub const OCCLUDER_TRIANGLE: u32 = 2;

/// `MediumParams::model` and the sky's Mie model (`q_table::phase_model`).
pub const PHASE_ISOTROPIC: u32 = 0;
pub const PHASE_RAYLEIGH: u32 = 1;
pub const PHASE_HENYEY_GREENSTEIN: u32 = 2;
pub const PHASE_SCHLICK: u32 = 3;
pub const PHASE_CORNETTE_SHANKS: u32 = 4;

/// The constants above, by their names in both languages.
const SHARED: [(&str, u32); 14] = [
    ("LIGHT_POINT", LIGHT_POINT),
    ("LIGHT_SPOT", LIGHT_SPOT),
    ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
    ("FACE_RADIAL", FACE_RADIAL),
    ("FACE_PLANAR", FACE_PLANAR),
    ("FACE_SPOT", FACE_SPOT),
    ("OCCLUDER_SPHERE", OCCLUDER_SPHERE),
    ("OCCLUDER_PARALLELOGRAM", OCCLUDER_PARALLELOGRAM),
    ("OCCLUDER_TRIANGLE", OCCLUDER_TRIANGLE),
    ("PHASE_ISOTROPIC", PHASE_ISOTROPIC),
    ("PHASE_RAYLEIGH", PHASE_RAYLEIGH),
    ("PHASE_HENYEY_GREENSTEIN", PHASE_HENYEY_GREENSTEIN),
    ("PHASE_SCHLICK", PHASE_SCHLICK),
    ("PHASE_CORNETTE_SHANKS", PHASE_CORNETTE_SHANKS),
];

/// The shared constants as WGSL.
fn constants() -> String {
    let mut out = String::from("// Emitted by crates/airlight-gpu/src/shader/mod.rs: the host's constants.\n");
    for (name, value) in SHARED {
        out.push_str(&format!("const {name}: u32 = {value}u;\n"));
    }
    out
}

/// `lookups.wgsl`: light maps, emission and the shadow maps' lookups, which every beams module
/// reads after [`physics`].
pub const LOOKUPS: &str = include_str!("lookups.wgsl");

/// `occluders.wgsl`: the primitives' records and their exact intersections (camera rays, exact
/// shadow rays), for the kernels that bind the BVH.
pub const OCCLUDERS: &str = include_str!("occluders.wgsl");

/// `full_screen.wgsl`: the vertex stage of one triangle covering the target.
pub const FULL_SCREEN: &str = include_str!("full_screen.wgsl");

/// A vector as a record's `vec4<f32>` (w = 0), the layout every `vec3` field of the records has.
pub(crate) fn v4(v: glam::DVec3) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, 0.0]
}

/// What every module begins with: the shared constants, then `physics.wgsl` (the records and
/// the small pure functions of the physics).
pub fn physics() -> String {
    format!("{}\n{}", constants(), include_str!("physics.wgsl"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every constant is emitted once, with its value; and no shader tests a record's code by
    /// number instead of by name.
    #[test]
    fn constants_are_emitted_and_the_shaders_use_their_names() {
        let text = constants();
        for (name, value) in SHARED {
            assert_eq!(text.matches(&format!("const {name}: u32 = {value}u;")).count(), 1, "{name}");
        }
        let shaders: [(&str, &str); 17] = [
            ("physics.wgsl", include_str!("physics.wgsl")),
            ("lookups.wgsl", LOOKUPS),
            ("occluders.wgsl", OCCLUDERS),
            ("surfaces.wgsl", include_str!("../beams/surfaces.wgsl")),
            ("distance.wgsl", include_str!("../shadow_maps/distance.wgsl")),
            ("beams.wgsl", include_str!("../beams/beams.wgsl")),
            ("dobashi2002/fused.wgsl", include_str!("../beams/methods/dobashi2002/fused.wgsl")),
            ("dobashi2002/intervals.wgsl", include_str!("../beams/methods/dobashi2002/intervals.wgsl")),
            ("dobashi2002/sub_pieces.wgsl", include_str!("../beams/methods/dobashi2002/sub_pieces.wgsl")),
            ("dobashi2002/map_walk.wgsl", include_str!("../beams/methods/dobashi2002/map_walk.wgsl")),
            ("dobashi2002/boundary_blocks.wgsl", include_str!("../beams/methods/dobashi2002/boundary_blocks.wgsl")),
            ("dobashi2002/shadow_volumes.wgsl", include_str!("../beams/methods/dobashi2002/shadow_volumes.wgsl")),
            ("dobashi2002/shadow_clip.wgsl", include_str!("../beams/methods/dobashi2002/shadow_clip.wgsl")),
            ("shadow_pyramid.wgsl", include_str!("../shadow_maps/pyramid.wgsl")),
            ("dobashi2002/planes.wgsl", include_str!("../beams/methods/dobashi2002/planes.wgsl")),
            ("raymarch/raymarch.wgsl", include_str!("../beams/methods/raymarch/raymarch.wgsl")),
            ("planes2000/planes2000.wgsl", include_str!("../beams/methods/dobashi2000/planes2000.wgsl")),
        ];
        for (file, source) in shaders {
            for (n, line) in source.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                let by_number = ["kind == ", "kind != ", "model == "]
                    .iter()
                    .any(|t| code.split(t).skip(1).any(|rest| rest.starts_with(|c: char| c.is_ascii_digit())))
                    || (file == "physics.wgsl" && code.trim_start().starts_with("case ") && code.contains("u:"));
                assert!(!by_number, "{file}:{}: a code by number: {line}", n + 1);
            }
        }
    }
}
