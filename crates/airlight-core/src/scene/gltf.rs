//! Scenes drawn from a glTF file (`[gltf]`): its meshes become objects, its
//! `KHR_lights_punctual` lights airlight's lights, its first perspective camera the camera.
//!
//! Conversions (documented in docs/scene-format.md, `[gltf]`):
//!
//! - Light units. glTF gives point and spot intensities in candela (lm/sr) and directional
//!   ones in lux (lm/m²) (KHR_lights_punctual); airlight's are radiometric, W/sr and W/m². One
//!   factor, `light_scale` (W/lm), converts: by default 1/683, the luminous efficacy that
//!   defines the candela (monochromatic light at 540 THz, 555 nm). Emissive materials are
//!   scaled alike (emissive factor times `KHR_materials_emissive_strength`, read as cd/m²).
//! - Spot cones. glTF's light is full inside `innerConeAngle` and none past `outerConeAngle`;
//!   airlight's spot is full inside `cone - edge` and falls linearly in angle to zero at
//!   `cone`: so `cone = outer`, `edge = outer - inner`. (glTF's recommended fall-off is
//!   smooth in the cosine; the two agree at both ends of the edge.)
//! - glTF's `range` (a cut-off distance) is ignored, with a warning: airlight's lights follow
//!   the inverse-square law everywhere, as glTF's do within their range.
//! - Cameras. The node's -z is the view direction and +y the up vector; `yfov` is the vertical
//!   field of view. The image is `width` pixels wide (640 unless given) and as tall as the
//!   camera's aspect ratio (16:9 where the file gives none) makes it, unless `height` is given.
//! - Materials. The base colour factor (linear) is the albedo, clamped into [0, 1]; glTF's
//!   default material is white. Textures are not read.
//!
//! Uses: `camera`, `geometry::mesh`, `light`, `scene`; used by: `scene`,
//! `scene::validate::contents`.

use super::{Object, ObjectShape};
use crate::camera::Camera;
use crate::geometry::mesh::{GltfContents, GltfLightKind};
use crate::light::{default_up, Light, LightFrame};
use crate::Rgb;
use std::path::Path;

/// The default `light_scale` (W/lm): 1/683.
pub const DEFAULT_LIGHT_SCALE: f64 = 1.0 / 683.0;
/// The image width of a glTF camera when `[gltf] width` is not given (pixels).
pub const DEFAULT_WIDTH: u32 = 640;

/// A scene's share of a glTF file.
pub(super) struct GltfParts {
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
    /// The first perspective camera, sized.
    pub camera: Option<Camera>,
    /// (field, message) of what the conversion could not keep.
    pub warnings: Vec<(String, String)>,
}

/// The objects, lights and camera of `g`, read from `file`; an error names the `[gltf]` field
/// (a suffix of "gltf.") and says why.
pub(super) fn convert(
    file: &Path,
    g: GltfContents,
    light_scale: f64,
    (width, height): (Option<u32>, Option<u32>),
) -> Result<GltfParts, (String, String)> {
    let mut warnings = Vec::new();

    // Objects: one mesh per material (the default material white).
    let mut groups: Vec<(Option<usize>, Vec<[glam::DVec3; 3]>)> = Vec::new();
    for (t, m) in g.triangles {
        match groups.iter_mut().find(|(k, _)| *k == m) {
            Some((_, v)) => v.push(t),
            None => groups.push((m, vec![t])),
        }
    }
    let objects = groups
        .into_iter()
        .map(|(m, triangles)| {
            let (albedo, emission) = match m.and_then(|i| g.materials.get(i)) {
                Some(mat) => (mat.base_color.clamp(Rgb::ZERO, Rgb::ONE), mat.emissive.max(Rgb::ZERO) * light_scale),
                None => (Rgb::ONE, Rgb::ZERO),
            };
            Object { shape: ObjectShape::Mesh { file: file.to_path_buf(), triangles }, albedo, emission }
        })
        .collect();

    // Lights.
    let mut lights = Vec::new();
    for l in &g.lights {
        let what = format!("node {}", l.node);
        if !(l.intensity.is_finite() && l.intensity >= 0.0 && l.color.is_finite()) || l.color.min_element() < 0.0 {
            return Err((
                "file".into(),
                format!("the light of {what} has a negative or non-finite colour or intensity"),
            ));
        }
        let power = l.color * l.intensity * light_scale;
        if l.range.is_some() {
            warnings.push((
                "file".into(),
                format!("the light of {what} has a range, which is ignored (airlight's lights have no cut-off)"),
            ));
        }
        let frame = || {
            if l.direction.length() < 0.5 {
                return Err(("file".into(), format!("the light of {what} has a degenerate orientation")));
            }
            Ok(LightFrame::new(l.direction, default_up(l.direction)))
        };
        lights.push(match l.kind {
            GltfLightKind::Point => Light::Point { position: l.position, intensity: power, shadows: true },
            GltfLightKind::Directional => Light::Directional { frame: frame()?, irradiance: power, light_map: None, shadows: true },
            GltfLightKind::Spot { inner, outer } => {
                let half_pi = std::f64::consts::FRAC_PI_2;
                if !(outer > 0.0 && outer <= half_pi + 1e-9 && (0.0..=outer).contains(&inner)) {
                    return Err((
                        "file".into(),
                        format!(
                            "the spot light of {what} has cone angles inner {inner} and outer {outer} rad: glTF needs 0 <= inner <= outer <= pi/2, outer > 0"
                        ),
                    ));
                }
                let cone = outer.min(half_pi);
                Light::Spot {
                    position: l.position,
                    frame: frame()?,
                    intensity: power,
                    cone,
                    edge: (cone - inner).max(0.0),
                    light_map: None,
                    shadows: true,
                }
            }
        });
    }

    // The camera.
    let camera = match g.cameras.first() {
        None => None,
        Some(c) => {
            let what = format!("the camera of node {}", c.node);
            let fov = c.yfov.to_degrees();
            if !(fov > 0.0 && fov < 180.0) || c.forward.length() < 0.5 || c.forward.cross(c.up).length() < 1e-6 {
                return Err((
                    "file".into(),
                    format!("{what} is not a perspective airlight can use (yfov {} rad)", c.yfov),
                ));
            }
            let aspect = c.aspect_ratio.filter(|a| a.is_finite() && *a > 0.0).unwrap_or(16.0 / 9.0);
            let width = width.unwrap_or(DEFAULT_WIDTH);
            let height = height.unwrap_or_else(|| ((width as f64 / aspect).round() as u32).max(1));
            if g.cameras.len() > 1 {
                warnings.push(("file".into(), format!("has {} cameras; {what} is used", g.cameras.len())));
            }
            Some(Camera {
                position: c.position,
                look_at: c.position + c.forward,
                up: c.up,
                fov_y_deg: fov,
                width,
                height,
            })
        }
    };
    Ok(GltfParts { objects, lights, camera, warnings })
}
