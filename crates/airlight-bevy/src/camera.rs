//! Bevy's view as airlight's host camera: the eye, the look direction and up from the view's
//! transform, the vertical field of view and near plane from its projection (Bevy's perspective
//! is reversed Z with the far plane at infinity), the size from its viewport.
//!
//! For `clip_from_view` of Bevy's perspective (`bevy_render`'s `ExtractedView` documents it),
//! column-major:
//!
//! ```text
//! | f/a  0   0   0 |
//! |  0   f   0   0 |      f = 1 / tan(fov_y / 2), a = width / height
//! |  0   0   0  n  |      n = the near plane (m)
//! |  0   0  -1   0 |
//! ```
//!
//! so fov_y = 2 atan(1 / m[1][1]), n = m[3][2]; the aspect must be the viewport's, which is
//! checked (a projection not of this form is refused with the reason).
//!
//! Uses: nothing; used by: `crate`, `render`.

use airlight_core::camera::Camera;
use airlight_gpu::embed::{HostCamera, HostDepth};
use bevy::prelude::*;
use glam::DVec3;

/// The host camera of a view of `size` pixels, seen from `world_from_view` through
/// `clip_from_view`, or why airlight cannot follow it.
pub fn host_camera(clip_from_view: &Mat4, world_from_view: &GlobalTransform, size: UVec2) -> Result<HostCamera, String> {
    let m = clip_from_view.to_cols_array_2d();
    let infinite_reverse = m[2][2] == 0.0 && m[2][3] == -1.0 && m[3][3] == 0.0 && m[3][2] > 0.0;
    let centred = m[2][0] == 0.0 && m[2][1] == 0.0 && m[1][0] == 0.0 && m[0][1] == 0.0;
    if !(infinite_reverse && centred) {
        return Err(format!(
            "the camera's projection is not Bevy's centred perspective with reversed, infinite depth \
             (orthographic and custom projections are not supported): {clip_from_view:?}"
        ));
    }
    if size.x == 0 || size.y == 0 {
        return Err(format!("the view is {}x{} pixels", size.x, size.y));
    }
    let (f, near) = (m[1][1] as f64, m[3][2]);
    let aspect = f / m[0][0] as f64;
    let viewport_aspect = size.x as f64 / size.y as f64;
    if (aspect / viewport_aspect - 1.0).abs() > 1e-3 {
        return Err(format!(
            "the projection's aspect ratio {aspect:.5} is not the viewport's {viewport_aspect:.5} ({}x{})",
            size.x, size.y
        ));
    }
    let d = |v: Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
    let position = d(world_from_view.translation());
    let forward = d(world_from_view.forward().as_vec3());
    Ok(HostCamera {
        camera: Camera {
            position,
            look_at: position + forward,
            up: d(world_from_view.up().as_vec3()),
            fov_y_deg: (2.0 * (1.0 / f).atan()).to_degrees(),
            width: size.x,
            height: size.y,
        },
        near,
        far: f32::INFINITY,
        depth: HostDepth::ReversedInfinite,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::camera::{CameraProjection, OrthographicProjection, PerspectiveProjection};

    /// The host camera's view-projection (airlight's, from the fields recovered) against Bevy's
    /// own projection times its view: the same matrix, so a pixel's depth unprojects to the same
    /// point; and an orthographic projection is refused.
    #[test]
    fn bevy_perspective_round_trips() {
        let size = UVec2::new(640, 360);
        let projection = PerspectiveProjection {
            fov: 0.9,
            aspect_ratio: 640.0 / 360.0,
            near: 0.1,
            ..default()
        };
        let clip_from_view = projection.get_clip_from_view();
        let view = GlobalTransform::from(Transform::from_xyz(1.0, 2.0, 6.0).looking_at(Vec3::new(0.0, 1.5, 0.0), Vec3::Y));
        let host = host_camera(&clip_from_view, &view, size).unwrap();
        assert!((host.camera.fov_y_deg - 0.9f64.to_degrees()).abs() < 1e-4, "{}", host.camera.fov_y_deg);
        assert!((host.near - 0.1).abs() < 1e-7);
        let bevy = (clip_from_view * view.to_matrix().inverse()).to_cols_array();
        let ours = host.clip_from_world().to_cols_array();
        for (a, b) in bevy.iter().zip(ours.iter()) {
            assert!((a - b).abs() < 1e-4 * (1.0 + a.abs()), "Bevy {bevy:?}\nours {ours:?}");
        }
        let ortho = OrthographicProjection::default_3d().get_clip_from_view();
        assert!(host_camera(&ortho, &view, size).unwrap_err().contains("orthographic"));
        assert!(host_camera(&clip_from_view, &view, UVec2::new(360, 360)).unwrap_err().contains("aspect"));
    }
}
