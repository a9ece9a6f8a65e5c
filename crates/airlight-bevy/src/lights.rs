//! Bevy's lights as airlight's: [`PointLight`], [`SpotLight`] and [`DirectionalLight`] with
//! their transforms, in airlight's units (`units.rs`), gathered from the main world each frame.
//!
//! What maps and what does not:
//! - colour times intensity (lumens) or illuminance (lux) becomes the RGB power, in linear
//!   sRGB primaries as Bevy's own shading uses them;
//! - a spot's `outer_angle` is airlight's cone and `outer_angle - inner_angle` its edge, over which
//!   airlight falls off linearly in angle where Bevy's surfaces use a smooth step;
//! - `range` and `radius` have no counterpart: airlight's point and spot lights are points that
//!   light the medium at any distance (with the inverse square law);
//! - `shadow_maps_enabled` is airlight's `shadows`: a light with Bevy's shadow maps off (Bevy's
//!   default for every kind) lights the medium without volumetric shadows, as Bevy's own
//!   `VolumetricFog` does, and costs no shadow-map draws; meshes with Bevy's `NotShadowCaster`
//!   cast none from any light (`occluders.rs`).
//!
//! Uses: `units`; used by: `crate`, `render`.

use crate::units::{intensity_from_lumens, irradiance_from_lux};
use airlight_core::light::{default_up, Light, LightFrame};
use bevy::prelude::*;
use glam::DVec3;

fn d3(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

fn rgb(color: Color, scale: f64) -> DVec3 {
    let c = color.to_linear();
    DVec3::new(c.red as f64, c.green as f64, c.blue as f64) * scale
}

fn frame(forward: Vec3) -> LightFrame {
    let f = d3(forward);
    LightFrame::new(f, default_up(f))
}

/// A point light at `transform`: `Φ / (4π · 683)` W/sr per channel of its colour.
pub fn point(light: &PointLight, transform: &GlobalTransform) -> Light {
    Light::Point {
        position: d3(transform.translation()),
        intensity: rgb(light.color, intensity_from_lumens(light.intensity as f64)),
        shadows: light.shadow_maps_enabled,
    }
}

/// A spot light at `transform`, along its forward (-Z) axis: on its axis `Φ / (4π · 683)` W/sr,
/// as Bevy's shading has it; cone `outer_angle`, linear edge `outer_angle - inner_angle`.
pub fn spot(light: &SpotLight, transform: &GlobalTransform) -> Light {
    let cone = (light.outer_angle as f64).clamp(1e-4, std::f64::consts::FRAC_PI_2);
    let inner = (light.inner_angle as f64).clamp(0.0, cone);
    Light::Spot {
        position: d3(transform.translation()),
        frame: frame(transform.forward().as_vec3()),
        intensity: rgb(light.color, intensity_from_lumens(light.intensity as f64)),
        cone,
        edge: cone - inner,
        light_map: None,
        shadows: light.shadow_maps_enabled,
    }
}

/// A directional light travelling along its transform's forward (-Z) axis: `E / 683` W/m².
pub fn directional(light: &DirectionalLight, transform: &GlobalTransform) -> Light {
    Light::Directional {
        frame: frame(transform.forward().as_vec3()),
        irradiance: rgb(light.color, irradiance_from_lux(light.illuminance as f64)),
        light_map: None,
        shadows: light.shadow_maps_enabled,
    }
}

/// The world's visible lights this frame, in airlight's units, in the order of their entities
/// (so that the same lights give the same list every frame and only a change rewrites them).
pub fn gather(
    points: &Query<(Entity, &PointLight, &GlobalTransform, &InheritedVisibility)>,
    spots: &Query<(Entity, &SpotLight, &GlobalTransform, &InheritedVisibility)>,
    suns: &Query<(Entity, &DirectionalLight, &GlobalTransform, &InheritedVisibility)>,
) -> Vec<Light> {
    let mut all: Vec<(Entity, Light)> = Vec::new();
    all.extend(points.iter().filter(|l| l.3.get()).map(|(e, l, t, _)| (e, point(l, t))));
    all.extend(spots.iter().filter(|l| l.3.get()).map(|(e, l, t, _)| (e, spot(l, t))));
    all.extend(suns.iter().filter(|l| l.3.get()).map(|(e, l, t, _)| (e, directional(l, t))));
    all.sort_by_key(|(e, _)| *e);
    all.into_iter().map(|(_, l)| l).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Each kind against the closed form: position, axis, cone and power.
    #[test]
    fn bevy_lights_in_airlight_units() {
        let at = GlobalTransform::from(Transform::from_xyz(1.0, 4.0, -2.0).looking_to(Vec3::NEG_Y, Vec3::Z));
        let p = point(&PointLight { intensity: (4.0 * PI * 683.0) as f32, color: Color::WHITE, ..default() }, &at);
        assert!(!p.casts_shadows(), "Bevy's default has no shadow maps: the meshes do not shadow it");
        match p {
            Light::Point { position, intensity, .. } => {
                assert!((position - DVec3::new(1.0, 4.0, -2.0)).length() < 1e-6);
                assert!((intensity - DVec3::ONE).abs().max_element() < 1e-5, "{intensity}");
            }
            other => panic!("{other:?}"),
        }
        let s = spot(
            &SpotLight {
                intensity: 1000.0,
                color: Color::linear_rgb(1.0, 0.5, 0.25),
                outer_angle: 0.5,
                inner_angle: 0.4,
                ..default()
            },
            &at,
        );
        assert!(!s.casts_shadows());
        match s {
            Light::Spot { frame, intensity, cone, edge, .. } => {
                assert!((frame.forward - DVec3::NEG_Y).length() < 1e-6, "{:?}", frame.forward);
                assert!((cone - 0.5).abs() < 1e-6 && (edge - 0.1).abs() < 1e-6, "{cone} {edge}");
                let i = 1000.0 / (4.0 * PI * 683.0);
                assert!((intensity - DVec3::new(i, 0.5 * i, 0.25 * i)).abs().max_element() < 1e-6 * i);
            }
            other => panic!("{other:?}"),
        }
        // With shadow maps on (Bevy's default has them off) the meshes shadow the light.
        let shadowed = PointLight { shadow_maps_enabled: true, ..default() };
        assert!(point(&shadowed, &at).casts_shadows());
        let shadowed = SpotLight { shadow_maps_enabled: true, ..default() };
        assert!(spot(&shadowed, &at).casts_shadows());
        let shadowed = DirectionalLight { shadow_maps_enabled: true, ..default() };
        assert!(directional(&shadowed, &at).casts_shadows());
        match directional(&DirectionalLight { illuminance: 6830.0, color: Color::WHITE, ..default() }, &at) {
            Light::Directional { frame, irradiance, .. } => {
                assert!((frame.forward - DVec3::NEG_Y).length() < 1e-6);
                assert!((irradiance - DVec3::splat(10.0)).abs().max_element() < 1e-5, "{irradiance}");
            }
            other => panic!("{other:?}"),
        }
    }
}
