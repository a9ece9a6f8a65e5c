//! How many shadow faces each light has: six cube faces for a point light (and a spot wider than
//! [`SPOT_ONE_FACE_MAX`]), one face fitted to a spot's cone, one orthographic face for a
//! directional light. The scene's light records number their faces by it (`first_face`); the
//! shadow maps (`crate::shadow_maps`) draw them and the budget counts them.
//!
//! Uses the records' codes (`crate::shader`); used by `gpu_scene`, `shadow_maps`, `budget` and
//! the beams' resources.
//!
//! Uses: `shader`; used by: `beams::resources`, `budget`, `gpu_scene`, `shadow_maps`.

/// The widest spot, half angle (rad) of its cone with its soft edge and the face's margin, drawn
/// in one face: up to 45° a face of `resolution` texels is at least as fine as a cube face (its
/// texel's angle at the centre, 2 tan(half)/resolution, at most the cube's 2/resolution), and
/// renders one layer where the cube renders six. Wider spots keep the cube.
pub const SPOT_ONE_FACE_MAX: f32 = std::f32::consts::FRAC_PI_4;

/// The half angle (rad) of a spot's one face: its cone and soft edge (outside which it emits
/// nothing) with a margin of 2 %.
pub(crate) fn spot_face_half_angle(cone: f32, edge: f32) -> f32 {
    (cone + edge) * 1.02 + 1e-3
}

/// How many shadow faces a light of `kind` (with a spot's `cone` and `edge`, rad) has.
pub(crate) fn face_count(kind: u32, cone: f32, edge: f32) -> u32 {
    match kind {
        crate::shader::LIGHT_DIRECTIONAL => 1,
        crate::shader::LIGHT_SPOT if spot_face_half_angle(cone, edge) <= SPOT_ONE_FACE_MAX => 1,
        _ => 6,
    }
}

/// How many shadow faces the scene's light `l` has ([`face_count`] of its record).
pub(crate) fn faces_of(l: &airlight_core::light::Light) -> u32 {
    use airlight_core::light::Light;
    match l {
        Light::Point { .. } => face_count(crate::shader::LIGHT_POINT, 0.0, 0.0),
        Light::Spot { cone, edge, .. } => face_count(crate::shader::LIGHT_SPOT, *cone as f32, *edge as f32),
        Light::Directional { .. } => face_count(crate::shader::LIGHT_DIRECTIONAL, 0.0, 0.0),
    }
}
