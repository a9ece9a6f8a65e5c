//! The view: what a camera changes, and nothing else.
//!
//! A light-beam renderer keeps its state by how often it changes: the scene's geometry, BVH,
//! shadow faces and scattering table are built once ([`crate::beams::Renderer::new`]), a
//! method's pipelines once per group of settings; a camera move rewrites two uniforms
//! ([`crate::beams::Renderer::set_camera`]). What a camera
//! decides is here: the depth range the sampling planes span, where unbounded rays end, and
//! the reach of the scattering table a view needs.
//!
//! The table `H(u, v)` is looked up at `u`, the distance along a ray from the foot of a point or
//! spot light's perpendicular to a point the ray integrates, so `|u|` is at most that point's
//! distance from the light. The table is sized for the scene, not the view: for a bounded
//! medium every integrated point is inside the box, whatever the camera; for an unbounded one,
//! rays run to `t_far` past the camera, and the table covers every camera inside the scene's
//! extent. A camera beyond that needs a larger table (`set_camera` says so, and the caller
//! builds anew).
//!
//! Uses: `shader`; used by: `crate`, `beams`, `beams::fragment`, `beams::resources`,
//! `beams::scattering`, `sky::fragment`, `sky::renderer`.

use airlight_core::camera::Camera;
use airlight_core::geometry::shadow::LightOrigin;
use airlight_core::scene::Scene;
use glam::{DVec3, Mat4};

/// What the view's quantities need of the scene (kept by the renderer).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ViewInputs {
    /// The scene's bounding box (geometry and lights, m).
    pub extent: (DVec3, DVec3),
    /// The medium's box, where it is bounded (m).
    pub bounds: Option<(DVec3, DVec3)>,
    /// The smallest extinction coefficient (1/m), at least 1e-6.
    pub sigma_min: f64,
    /// Where point and spot lights are (m).
    pub point_lights: Vec<DVec3>,
}

impl ViewInputs {
    pub fn of(scene: &Scene, extent: (DVec3, DVec3)) -> ViewInputs {
        ViewInputs {
            extent,
            bounds: scene.medium.bounds.as_ref().map(|b| (b.min, b.max)),
            sigma_min: scene.medium.sigma_t.min_element().max(1e-6),
            point_lights: scene
                .lights
                .iter()
                .filter_map(|l| match l.origin() {
                    LightOrigin::Point(p) => Some(p),
                    LightOrigin::Directional(_) => None,
                })
                .collect(),
        }
    }

    /// The scene's diagonal (m).
    pub fn diagonal(&self) -> f64 {
        (self.extent.1 - self.extent.0).length()
    }
}

fn corners((lo, hi): (DVec3, DVec3)) -> impl Iterator<Item = DVec3> {
    (0..8).map(move |i| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// An error where a camera move changes the image's size (`(w, h)`, pixels), which every
/// renderer's targets are sized for: a new renderer is needed.
pub(crate) fn same_size(cam: &Camera, (w, h): (u32, u32)) -> Result<(), String> {
    if (cam.width, cam.height) != (w, h) {
        return Err(format!("the image size changed ({w}x{h} to {}x{}): build a new renderer", cam.width, cam.height));
    }
    Ok(())
}

/// The view-depth range (m, along the camera's forward axis) the planes must cover, and the
/// end of unbounded rays (m from the camera): (z_near, z_far, t_far).
pub(crate) fn depth_range(cam: &Camera, v: &ViewInputs) -> (f64, f64, f64) {
    let fwd = cam.frame().forward;
    match v.bounds {
        Some(b) => {
            let depths: Vec<f64> = corners(b).map(|c| (c - cam.position).dot(fwd)).collect();
            let near = depths.iter().cloned().fold(f64::INFINITY, f64::min).max(0.0);
            let far = depths.iter().cloned().fold(0.0, f64::max);
            (near, far, far * 4.0)
        }
        None => {
            let far_scene = corners(v.extent).map(|c| (c - cam.position).dot(fwd)).fold(0.0, f64::max);
            // Past the scene, in-scattering falls as 1/s² and e^{-σ t}: 4 attenuation lengths more.
            let far = far_scene + 4.0 / v.sigma_min;
            (0.0, far, far * 2.0)
        }
    }
}

/// The farthest any point a view integrates can be from a point or spot light (m), which bounds
/// the table's |u|: inside a bounded medium, its box's farthest corner; otherwise the camera's
/// distance from the light plus `t_far`.
pub(crate) fn view_reach(cam: &Camera, v: &ViewInputs) -> f64 {
    let t_far = depth_range(cam, v).2;
    let far_from = |l: DVec3| match v.bounds {
        Some(b) => corners(b).map(|c| (c - l).length()).fold(0.0, f64::max),
        None => (cam.position - l).length() + t_far,
    };
    v.point_lights.iter().map(|&l| far_from(l)).fold(0.0, f64::max)
}

/// The reach the table is built for: that of any camera inside the scene's extent (for an
/// unbounded medium, a light's distance to the extent's farthest corner plus the longest
/// `t_far` from inside it), and at least `cam`'s.
pub(crate) fn table_reach(cam: &Camera, v: &ViewInputs) -> f64 {
    let inside = match v.bounds {
        Some(_) => 0.0,
        None => {
            let t_far = 2.0 * (v.diagonal() + 4.0 / v.sigma_min);
            v.point_lights
                .iter()
                .map(|&l| corners(v.extent).map(|c| (c - l).length()).fold(0.0, f64::max) + t_far)
                .fold(0.0, f64::max)
        }
    };
    inside.max(view_reach(cam, v))
}

/// The table's v axis: v, a light's distance from a ray's line, is at most the distance from the
/// light of any point the ray integrates. Inside a bounded medium that is within the scene's
/// extent (which holds the box and the lights); an unbounded medium's rays start at the camera,
/// so v is at most the camera's distance from the light, within the extent's diagonal for a
/// camera inside it. Sized for the scene and at least for `cam` (m).
pub(crate) fn table_v_max(cam: &Camera, v: &ViewInputs) -> f64 {
    v.diagonal().max(view_v_max(cam, v)).max(1e-3)
}

/// The largest v of `cam`'s view (m): 0 for a bounded medium (the extent's diagonal bounds it),
/// else the farthest point or spot light's distance from the camera.
pub(crate) fn view_v_max(cam: &Camera, v: &ViewInputs) -> f64 {
    match v.bounds {
        Some(_) => 0.0,
        None => v.point_lights.iter().map(|&l| (cam.position - l).length()).fold(0.0, f64::max),
    }
}

/// What a camera sets in the beams' uniforms: the camera pass's projection and the rays'
/// frame (right and up scaled to the image plane at unit distance), the planes' depth range
/// and the end of unbounded rays (m).
pub(crate) struct ViewFields {
    pub(crate) view_proj: [[f32; 4]; 4],
    pub(crate) position: [f32; 4],
    pub(crate) forward: [f32; 4],
    pub(crate) right: [f32; 4],
    pub(crate) up: [f32; 4],
    pub(crate) z_near: f32,
    pub(crate) z_far: f32,
    pub(crate) t_far: f32,
}

pub(crate) fn view_fields(cam: &Camera, v: &ViewInputs) -> ViewFields {
    let (z_near, z_far, t_far) = depth_range(cam, v);
    let frame = cam.frame();
    let aspect = cam.width as f64 / cam.height as f64;
    let tan = cam.tan_half_fov();
    let diagonal = v.diagonal();
    let near = 1e-4 * diagonal.max(1e-3);
    let proj = Mat4::perspective_rh(
        cam.fov_y_deg.to_radians() as f32,
        aspect as f32,
        near as f32,
        (t_far * 2.0 + diagonal) as f32,
    );
    let view = Mat4::look_at_rh(cam.position.as_vec3(), cam.look_at.as_vec3(), cam.up.as_vec3());
    ViewFields {
        view_proj: (proj * view).to_cols_array_2d(),
        position: crate::shader::v4(cam.position),
        forward: crate::shader::v4(frame.forward),
        right: crate::shader::v4(frame.right * (tan * aspect)),
        up: crate::shader::v4(frame.up * tan),
        z_near: z_near as f32,
        z_far: z_far as f32,
        t_far: t_far as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(bounds: Option<(DVec3, DVec3)>) -> ViewInputs {
        ViewInputs {
            extent: (DVec3::splat(-2.0), DVec3::splat(2.0)),
            bounds,
            sigma_min: 0.1,
            point_lights: vec![DVec3::new(0.0, 1.5, 0.0)],
        }
    }

    fn camera(position: DVec3) -> Camera {
        Camera { position, look_at: DVec3::ZERO, up: DVec3::Y, fov_y_deg: 50.0, width: 8, height: 8 }
    }

    /// Brute force: the largest |u| over points along rays of the view, u measured from the
    /// light's foot, is within the reach.
    #[test]
    fn the_reach_bounds_every_lookup_of_a_view() {
        for bounds in [None, Some((DVec3::new(-1.5, 0.0, -1.5), DVec3::new(1.5, 3.0, 1.5)))] {
            let v = inputs(bounds);
            for position in [DVec3::new(0.0, 1.0, 1.9), DVec3::new(1.9, -1.9, 1.9), DVec3::new(0.3, 0.2, -1.0)] {
                let cam = camera(position);
                let reach = view_reach(&cam, &v);
                assert!(reach <= table_reach(&cam, &v));
                let (_, _, t_far) = depth_range(&cam, &v);
                let (mut largest, mut largest_v) = (0.0f64, 0.0f64);
                let frame = cam.frame();
                for i in 0..64 {
                    let d = cam.pixel_direction(&frame, i % 8, i / 8);
                    let (t0, t1) = match bounds {
                        Some((lo, hi)) => {
                            let inv = d.recip();
                            let (a, b) = ((lo - position) * inv, (hi - position) * inv);
                            (a.min(b).max_element().max(0.0), a.max(b).min_element())
                        }
                        None => (0.0, t_far),
                    };
                    for k in 0..=100 {
                        let t = t0 + (t1 - t0) * k as f64 / 100.0;
                        if t1 < t0 {
                            break;
                        }
                        let light = v.point_lights[0];
                        let t_foot = (light - position).dot(d);
                        largest = largest.max((t - t_foot).abs());
                        let line = (light - position - t_foot * d).length();
                        largest_v = largest_v.max(line);
                    }
                }
                assert!(largest <= reach * (1.0 + 1e-12), "{largest} > {reach} at {position}");
                let v_max = table_v_max(&cam, &v);
                assert!(largest_v <= v_max * (1.0 + 1e-12), "v {largest_v} > {v_max} at {position}");
            }
        }
    }

    /// A camera inside the extent needs no larger table than the one built for the scene; a
    /// camera far outside an unbounded medium does.
    #[test]
    fn cameras_inside_the_extent_fit_the_scenes_table() {
        let v = inputs(None);
        let built = table_reach(&camera(DVec3::new(0.0, 1.0, 1.9)), &v);
        for position in [DVec3::new(1.9, 1.9, 1.9), DVec3::new(-1.9, -1.9, 0.5)] {
            assert!(view_reach(&camera(position), &v) <= built);
        }
        assert!(view_reach(&camera(DVec3::new(0.0, 0.0, 200.0)), &v) > built);
    }
}
