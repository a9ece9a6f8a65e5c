//! Lights: point, spot (cone, edge, projected light map) and directional (optional projected
//! light map). Any number of each.
//!
//! Units: point and spot intensities in W/sr (a spot's on its axis), directional irradiance in
//! W/m^2 on a plane perpendicular to the light where it enters the medium.
//!
//! Uses: `geometry::shadow`, `texture`; used by: `crate`, `ray_selection::epipolar`,
//! `ray_selection::lattice`, `reference::pixel`, `scene`, `scene::gltf`, `scene::validate`,
//! `scene::validate::contents`.

use crate::geometry::shadow::LightOrigin;
use crate::texture::Texture;
use crate::Rgb;
use glam::DVec3;
use std::sync::Arc;

/// The orthonormal frame of a projecting light: `forward` along the light, `right` and `up`
/// the image axes (a light map's top row lies towards `up`, its left column towards `-right`,
/// like a slide projector seen from behind).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightFrame {
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
}

impl LightFrame {
    /// `right = normalize(forward x up_hint)`, `up = right x forward`, as for the camera.
    pub fn new(forward: DVec3, up_hint: DVec3) -> LightFrame {
        let forward = forward.normalize();
        let right = forward.cross(up_hint).normalize();
        LightFrame { forward, right, up: right.cross(forward) }
    }
}

/// The `up` a light uses when the scene gives none: world +y, or -z when the light points
/// (nearly) straight up or down, so that a map projected onto the floor by a light hanging
/// above it reads upright for a camera looking along -z.
pub fn default_up(direction: DVec3) -> DVec3 {
    if direction.normalize().y.abs() > 0.999 {
        DVec3::NEG_Z
    } else {
        DVec3::Y
    }
}

/// A light map projected by a directional light: orthographic, over a `size` (m) rectangle
/// centred on the line through `center` along the light; zero outside the rectangle.
#[derive(Debug, Clone, PartialEq)]
pub struct OrthoMap {
    pub texture: Arc<Texture>,
    /// A point (m) on the projection axis: the rectangle's centre.
    pub center: DVec3,
    /// Width and height (m) of the projected rectangle.
    pub size: [f64; 2],
}

#[derive(Debug, Clone, PartialEq)]
pub enum Light {
    Point {
        /// Position (m).
        position: DVec3,
        /// Radiant intensity (W/sr), the same in every direction.
        intensity: Rgb,
        /// Whether the scene's objects shadow the light, in the medium and on surfaces (the
        /// scene file's `shadows`, default true); without, it lights all it reaches.
        shadows: bool,
    },
    Spot {
        position: DVec3,
        /// Frame; `frame.forward` is the axis of the cone.
        frame: LightFrame,
        /// Radiant intensity on the axis (W/sr).
        intensity: Rgb,
        /// Half angle of the cone (radians) in (0, π/2]; zero intensity outside.
        cone: f64,
        /// Width (radians) of the linear fall-off inside the cone edge, in [0, cone].
        edge: f64,
        /// Projected over the square that circumscribes the cone's cross-section.
        light_map: Option<Arc<Texture>>,
        /// As [`Light::Point`]'s.
        shadows: bool,
    },
    Directional {
        /// Frame; `frame.forward` is the direction of travel.
        frame: LightFrame,
        /// Irradiance (W/m^2) where the light enters the medium.
        irradiance: Rgb,
        light_map: Option<OrthoMap>,
        /// As [`Light::Point`]'s.
        shadows: bool,
    },
}

/// The spot cone profile in angle θ from the axis: 1 for `θ <= cone - edge`, falling linearly
/// to 0 at `θ = cone`, and 0 beyond.
pub fn spot_profile(theta: f64, cone: f64, edge: f64) -> f64 {
    if theta >= cone {
        0.0
    } else if theta <= cone - edge {
        1.0
    } else {
        (cone - theta) / edge
    }
}

/// Light-map coordinates of a direction `w` (from the light) for a spot light: the map fills
/// the square `|x|, |y| <= tan(cone)` on the plane at unit distance along the axis, so
/// `s = (1 + x / tan(cone)) / 2`, `t = (1 - y / tan(cone)) / 2` with `x = w·right / w·forward`
/// and `y = w·up / w·forward`. None behind the light.
pub fn spot_map_coords(frame: &LightFrame, cone: f64, w: DVec3) -> Option<(f64, f64)> {
    let z = w.dot(frame.forward);
    if z <= 0.0 {
        return None;
    }
    let k = 1.0 / (z * cone.tan());
    Some((0.5 * (1.0 + w.dot(frame.right) * k), 0.5 * (1.0 - w.dot(frame.up) * k)))
}

/// Light-map coordinates of a point `x` for a directional light's orthographic map.
pub fn ortho_map_coords(frame: &LightFrame, map: &OrthoMap, x: DVec3) -> (f64, f64) {
    let r = x - map.center;
    (0.5 + r.dot(frame.right) / map.size[0], 0.5 - r.dot(frame.up) / map.size[1])
}

impl Light {
    /// Where the light's shadows are cast from.
    pub fn origin(&self) -> LightOrigin {
        match self {
            Light::Point { position, .. } | Light::Spot { position, .. } => LightOrigin::Point(*position),
            Light::Directional { frame, .. } => LightOrigin::Directional(frame.forward),
        }
    }

    /// Whether the scene's objects shadow the light (its `shadows` field).
    pub fn casts_shadows(&self) -> bool {
        match self {
            Light::Point { shadows, .. } | Light::Spot { shadows, .. } | Light::Directional { shadows, .. } => *shadows,
        }
    }

    /// The light's power: the radiant intensity (W/sr; a spot's on its axis) of point and spot
    /// lights, the irradiance (W/m²) of directional lights.
    pub fn power(&self) -> Rgb {
        match self {
            Light::Point { intensity, .. } | Light::Spot { intensity, .. } => *intensity,
            Light::Directional { irradiance, .. } => *irradiance,
        }
    }

    /// The same light with its [`Light::power`] replaced.
    pub fn with_power(mut self, power: Rgb) -> Light {
        match &mut self {
            Light::Point { intensity, .. } | Light::Spot { intensity, .. } => *intensity = power,
            Light::Directional { irradiance, .. } => *irradiance = power,
        }
        self
    }

    /// For point and spot lights: the radiant intensity (W/sr) leaving the light along the unit
    /// direction `w`, with the cone profile and the light map.
    /// For directional lights: the irradiance (W/m^2) before attenuation arriving at `x`, with
    /// the light map. (`w` is ignored for directional lights, `x` for point and spot lights.)
    pub fn emitted(&self, w: DVec3, x: DVec3) -> Rgb {
        match self {
            Light::Point { intensity, .. } => *intensity,
            Light::Spot { frame, intensity, cone, edge, light_map, .. } => {
                let cos = w.dot(frame.forward).clamp(-1.0, 1.0);
                let profile = spot_profile(cos.acos(), *cone, *edge);
                if profile == 0.0 {
                    return Rgb::ZERO;
                }
                let map = match light_map {
                    None => Rgb::ONE,
                    Some(t) => match spot_map_coords(frame, *cone, w) {
                        Some((s, tt)) => t.sample(s, tt),
                        None => Rgb::ZERO,
                    },
                };
                *intensity * profile * map
            }
            Light::Directional { frame, irradiance, light_map, .. } => match light_map {
                None => *irradiance,
                Some(m) => {
                    let (s, t) = ortho_map_coords(frame, m, x);
                    if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
                        *irradiance * m.texture.sample(s, t)
                    } else {
                        Rgb::ZERO
                    }
                }
            },
        }
    }
}

impl Light {
    /// Whether the light's emission is zero on the whole piece of ray around `x`, where the
    /// piece lies between two kinks of [`Light::emitted`] (so it is entirely inside or outside
    /// the cone, the map rectangle and one bilinear cell of the map): outside a spot's cone, or on
    /// a map cell whose four texels are black.
    pub fn dark_between_kinks(&self, x: DVec3) -> bool {
        match self {
            Light::Point { .. } => false,
            Light::Spot { position, frame, cone, light_map, .. } => {
                let w = (x - *position).normalize();
                if w.dot(frame.forward) <= cone.cos() {
                    return true;
                }
                match (light_map, spot_map_coords(frame, *cone, w)) {
                    (Some(t), Some((s, tt))) => t.cell_is_zero(s, tt),
                    _ => false,
                }
            }
            Light::Directional { frame, light_map, .. } => match light_map {
                None => false,
                Some(m) => {
                    let (s, t) = ortho_map_coords(frame, m, x);
                    !((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t)) || m.texture.cell_is_zero(s, t)
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_profile_is_flat_then_linear_then_zero() {
        let (cone, edge) = (25f64.to_radians(), 5f64.to_radians());
        assert_eq!(spot_profile(0.0, cone, edge), 1.0);
        assert_eq!(spot_profile(19.9f64.to_radians(), cone, edge), 1.0);
        assert!((spot_profile(22.5f64.to_radians(), cone, edge) - 0.5).abs() < 1e-12);
        assert!((spot_profile(24f64.to_radians(), cone, edge) - 0.2).abs() < 1e-12);
        assert_eq!(spot_profile(25.0001f64.to_radians(), cone, edge), 0.0);
        // A hard edge.
        assert_eq!(spot_profile(cone - 1e-9, cone, 0.0), 1.0);
        assert_eq!(spot_profile(cone, cone, 0.0), 0.0);
    }

    /// A 2 x 2 map, red top-left, green top-right, blue bottom-left, white bottom-right,
    /// projected by a spot looking along -z with up +y: a direction up and to the right of the
    /// axis (as seen from behind the light) must read green, down-left blue.
    #[test]
    fn spot_light_map_orientation() {
        let tex = Texture::from_texels(2, 2, vec![Rgb::X, Rgb::Y, Rgb::Z, Rgb::ONE]);
        let frame = LightFrame::new(DVec3::NEG_Z, DVec3::Y);
        assert!((frame.right - DVec3::X).length() < 1e-12);
        let light = Light::Spot {
            position: DVec3::ZERO,
            frame,
            intensity: Rgb::ONE,
            cone: 40f64.to_radians(),
            edge: 0.0,
            light_map: Some(Arc::new(tex)),
            shadows: true,
        };
        // Directions through the texel centres: x / tan(cone) = ±1/2.
        let h = 0.5 * 40f64.to_radians().tan();
        let dir = |x: f64, y: f64| DVec3::new(x, y, -1.0).normalize();
        let at = |x, y| light.emitted(dir(x, y), DVec3::ZERO);
        assert!((at(h, h) - Rgb::Y).length() < 1e-9, "up-right {:?}", at(h, h));
        assert!((at(-h, h) - Rgb::X).length() < 1e-9);
        assert!((at(-h, -h) - Rgb::Z).length() < 1e-9);
        assert!((at(h, -h) - Rgb::ONE).length() < 1e-9);
        // Outside the cone, nothing.
        assert_eq!(at(2.0, 0.0), Rgb::ZERO);
    }

    #[test]
    fn ortho_map_is_zero_outside_its_rectangle() {
        let tex = Texture::from_texels(1, 1, vec![Rgb::ONE]);
        let frame = LightFrame::new(DVec3::NEG_Y, default_up(DVec3::NEG_Y));
        let light = Light::Directional {
            frame,
            irradiance: Rgb::splat(2.0),
            light_map: Some(OrthoMap { texture: Arc::new(tex), center: DVec3::ZERO, size: [2.0, 1.0] }),
            shadows: true,
        };
        assert_eq!(light.emitted(DVec3::ZERO, DVec3::new(0.9, 5.0, 0.4)), Rgb::splat(2.0));
        assert_eq!(light.emitted(DVec3::ZERO, DVec3::new(1.1, 5.0, 0.0)), Rgb::ZERO);
        assert_eq!(light.emitted(DVec3::ZERO, DVec3::new(0.0, 5.0, 0.6)), Rgb::ZERO);
    }
}
