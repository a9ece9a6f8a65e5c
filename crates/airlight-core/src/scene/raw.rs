//! The scene file as written: serde structures that mirror the TOML one to one. Unknown keys
//! are refused here; values are checked in `validate`.
//!
//! Uses: nothing; used by: `scene`, `scene::validate`, `scene::validate::air`,
//! `scene::validate::contents`.

use serde::Deserialize;

pub type V3 = [f64; 3];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    /// Required unless `gltf` names a file with a perspective camera.
    pub camera: Option<RawCamera>,
    pub gltf: Option<RawGltf>,
    pub medium: Option<RawMedium>,
    pub background: Option<RawBackground>,
    #[serde(default)]
    pub lights: Vec<RawLight>,
    #[serde(default)]
    pub objects: Vec<RawObject>,
    pub render: Option<RawRender>,
    pub atmosphere: Option<RawAtmosphere>,
    pub sun: Option<RawSun>,
}

/// `[gltf]`: a glTF file whose meshes, lights and camera join the scene.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGltf {
    pub file: String,
    pub light_scale: Option<f64>,
    pub width: Option<i64>,
    pub height: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    pub position: V3,
    pub look_at: V3,
    pub up: Option<V3>,
    pub fov_y_deg: f64,
    pub width: i64,
    pub height: i64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMedium {
    pub sigma_t: V3,
    pub albedo: Option<V3>,
    pub phase: Option<RawPhase>,
    pub bounds: Option<RawBounds>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPhase {
    pub model: String,
    pub g: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBounds {
    pub min: V3,
    pub max: V3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBackground {
    pub radiance: V3,
}

/// One light; which fields apply depends on `type`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLight {
    #[serde(rename = "type")]
    pub kind: String,
    pub position: Option<V3>,
    pub direction: Option<V3>,
    pub up: Option<V3>,
    pub intensity: Option<V3>,
    pub irradiance: Option<V3>,
    pub cone_deg: Option<f64>,
    pub edge_deg: Option<f64>,
    pub light_map: Option<String>,
    pub light_map_size: Option<[f64; 2]>,
    pub light_map_center: Option<V3>,
    pub shadows: Option<bool>,
}

/// One object; which fields apply depends on `shape`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObject {
    pub shape: String,
    pub center: Option<V3>,
    pub radius: Option<f64>,
    pub min: Option<V3>,
    pub max: Option<V3>,
    pub corner: Option<V3>,
    pub edge_u: Option<V3>,
    pub edge_v: Option<V3>,
    pub file: Option<String>,
    pub translate: Option<V3>,
    pub rotate_deg: Option<V3>,
    /// A number (uniform) or three numbers (per axis).
    pub scale: Option<toml::Value>,
    pub albedo: Option<V3>,
    pub emission: Option<V3>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRender {
    pub method: Option<String>,
    pub tolerance: Option<f64>,
    pub exposure: Option<f64>,
    pub tonemap: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAtmosphere {
    pub preset: Option<String>,
    pub bottom_radius: Option<f64>,
    pub top_radius: Option<f64>,
    pub rayleigh: Option<RawRayleigh>,
    pub mie: Option<RawMie>,
    pub ozone: Option<RawOzone>,
    pub ground_albedo: Option<V3>,
    pub multiple_scattering: Option<bool>,
    pub aerial_perspective: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRayleigh {
    pub scattering: Option<V3>,
    pub scale_height: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMie {
    pub scattering: Option<V3>,
    pub extinction: Option<V3>,
    pub scale_height: Option<f64>,
    pub phase: Option<RawPhase>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOzone {
    pub absorption: Option<V3>,
    pub peak_altitude: Option<f64>,
    pub half_width: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSun {
    pub elevation_deg: f64,
    pub azimuth_deg: Option<f64>,
    pub irradiance: Option<V3>,
    pub angular_radius: Option<f64>,
    /// Whether the objects shadow the sun's light in a sun-shaft scene (default true).
    pub shadows: Option<bool>,
}
