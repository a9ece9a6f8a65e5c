//! An airlight scene file's world in Bevy: its boxes, spheres, quads and meshes as Bevy meshes,
//! its lights as Bevy's (in lumens and lux, `units.rs`), its medium as [`AirlightMedium`] and
//! its camera as a `Camera3d` with [`Airlight`]: what the plugin's test, example and benchmark
//! draw, and a way for a user to bring a scene made for airlight's CLI into an app.
//!
//! Spheres become Bevy's UV spheres and so occlude as their facets do, which airlight's own
//! render of the file does not (it traces the sphere); boxes, quads and meshes are the same
//! triangles in both.
//!
//! Uses: `settings`, `units`; used by: `crate`, `headless`.

use crate::settings::{Airlight, AirlightMedium, Phase};
use crate::units::{lumens_from_intensity, lux_from_irradiance};
use airlight_core::light::Light;
use airlight_core::scene::{ObjectShape, Scene};
use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use glam::DVec3;

/// How the scene's surfaces are drawn by Bevy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surfaces {
    /// Bevy's own shading of a `StandardMaterial` with the object's albedo as its base colour.
    Lit,
    /// Unlit, in the colour of the object's emission times `target_per_radiance` (what one
    /// W sr⁻¹ m⁻² is in the target: `units::target_per_radiance`): the surfaces airlight's own
    /// render shows for objects of albedo 0, so that a frame can be compared with it.
    Emission { target_per_radiance: f32 },
}

fn v(d: DVec3) -> Vec3 {
    Vec3::new(d.x as f32, d.y as f32, d.z as f32)
}

/// A colour and a scalar whose product is `rgb`: the colour normalised to its largest channel.
fn split(rgb: DVec3) -> (Color, f64) {
    let m = rgb.max_element();
    if m <= 0.0 {
        return (Color::BLACK, 0.0);
    }
    (Color::linear_rgb((rgb.x / m) as f32, (rgb.y / m) as f32, (rgb.z / m) as f32), m)
}

/// A mesh of world-space triangles (flat normals).
fn triangle_mesh(triangles: &[[DVec3; 3]]) -> Mesh {
    let positions: Vec<[f32; 3]> = triangles.iter().flatten().map(|p| v(*p).to_array()).collect();
    let normals: Vec<[f32; 3]> = triangles
        .iter()
        .flat_map(|t| {
            let n = v((t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero()).to_array();
            [n, n, n]
        })
        .collect();
    Mesh::new(PrimitiveTopology::TriangleList, RenderAssetUsages::default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
        .with_inserted_indices(Indices::U32((0..triangles.len() as u32 * 3).collect()))
}

/// The medium of `scene` as the plugin's resource (an error for a phase the plugin lacks).
pub fn medium(scene: &Scene) -> Result<AirlightMedium, String> {
    let m = &scene.medium;
    let phase = match m.phase {
        airlight_core::phase::Phase::Isotropic => Phase::Isotropic,
        airlight_core::phase::Phase::Rayleigh => Phase::Rayleigh,
        airlight_core::phase::Phase::HenyeyGreenstein { g } => Phase::HenyeyGreenstein { g: g as f32 },
        other => return Err(format!("the plugin has no {other:?} phase")),
    };
    Ok(AirlightMedium {
        extinction: v(m.sigma_t),
        albedo: v(m.albedo),
        phase,
        bounds: m.bounds.map(|b| (v(b.min), v(b.max))),
    })
}

/// Spawns `scene`'s objects, lights and camera (with [`Airlight`]) and inserts its medium;
/// returns the camera. Light maps are not carried over (the plugin has none).
pub fn spawn(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    scene: &Scene,
    surfaces: Surfaces,
) -> Result<Entity, String> {
    commands.insert_resource(medium(scene)?);
    for o in &scene.objects {
        let material = materials.add(match surfaces {
            Surfaces::Lit => StandardMaterial { base_color: Color::linear_rgb(o.albedo.x as f32, o.albedo.y as f32, o.albedo.z as f32), ..default() },
            Surfaces::Emission { target_per_radiance: k } => StandardMaterial {
                base_color: Color::linear_rgb(
                    o.emission.x as f32 * k,
                    o.emission.y as f32 * k,
                    o.emission.z as f32 * k,
                ),
                unlit: true,
                ..default()
            },
        });
        let (mesh, transform) = match &o.shape {
            ObjectShape::Box { min, max } => {
                (Mesh::from(Cuboid::from_size(v(*max - *min))), Transform::from_translation(v((*min + *max) * 0.5)))
            }
            ObjectShape::Sphere { center, radius } => {
                (Mesh::from(Sphere::new(*radius as f32)), Transform::from_translation(v(*center)))
            }
            ObjectShape::Quad { corner, edge_u, edge_v } => (
                triangle_mesh(&[
                    [*corner, *corner + *edge_u, *corner + *edge_u + *edge_v],
                    [*corner, *corner + *edge_u + *edge_v, *corner + *edge_v],
                ]),
                Transform::IDENTITY,
            ),
            ObjectShape::Mesh { triangles, .. } => (triangle_mesh(triangles), Transform::IDENTITY),
        };
        commands.spawn((Mesh3d(meshes.add(mesh)), MeshMaterial3d(material), transform));
    }
    // Each light's `shadows` as Bevy's shadow maps (which airlight's beams follow, lights.rs),
    // so that Bevy's lit surfaces have the shadows the beams have.
    for l in &scene.lights {
        let shadows = l.casts_shadows();
        match l {
            Light::Point { position, intensity, .. } => {
                let (color, w) = split(*intensity);
                commands.spawn((
                    PointLight {
                        color,
                        intensity: lumens_from_intensity(w) as f32,
                        range: 100.0,
                        shadow_maps_enabled: shadows,
                        ..default()
                    },
                    Transform::from_translation(v(*position)),
                ));
            }
            Light::Spot { position, frame, intensity, cone, edge, .. } => {
                let (color, w) = split(*intensity);
                commands.spawn((
                    SpotLight {
                        color,
                        intensity: lumens_from_intensity(w) as f32,
                        outer_angle: *cone as f32,
                        inner_angle: (*cone - *edge) as f32,
                        range: 100.0,
                        shadow_maps_enabled: shadows,
                        ..default()
                    },
                    Transform::from_translation(v(*position)).looking_to(v(frame.forward), v(frame.up)),
                ));
            }
            Light::Directional { frame, irradiance, .. } => {
                let (color, w) = split(*irradiance);
                commands.spawn((
                    DirectionalLight {
                        color,
                        illuminance: lux_from_irradiance(w) as f32,
                        shadow_maps_enabled: shadows,
                        ..default()
                    },
                    Transform::IDENTITY.looking_to(v(frame.forward), v(frame.up)),
                ));
            }
        }
    }
    let c = &scene.camera;
    let camera = commands
        .spawn((
            Camera3d::default(),
            Projection::Perspective(PerspectiveProjection {
                fov: (c.fov_y_deg as f32).to_radians(),
                near: 0.05,
                ..default()
            }),
            Transform::from_translation(v(c.position)).looking_at(v(c.look_at), v(c.up)),
            Airlight::default(),
        ))
        .id();
    Ok(camera)
}
