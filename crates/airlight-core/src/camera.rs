//! The pinhole camera shared by every renderer (method.md §1).
//!
//! Uses: nothing; used by: `crate`, `ray_selection::epipolar`, `ray_selection::lattice`,
//! `ray_selection::reference_rays`, `scene`, `scene::gltf`, `scene::validate::contents`.

use glam::DVec3;

/// A pinhole camera. Lengths in scene units; the image is `width x height` pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position (m).
    pub position: DVec3,
    /// Point looked at (m); differs from `position`.
    pub look_at: DVec3,
    /// Approximate up vector; not parallel to the view direction.
    pub up: DVec3,
    /// Vertical field of view, degrees in (0, 180).
    pub fov_y_deg: f64,
    /// Image width in pixels, 1..=16384.
    pub width: u32,
    /// Image height in pixels, 1..=16384.
    pub height: u32,
}

/// Orthonormal camera frame: `forward` along the view, `right` and `up` spanning the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
}

impl Camera {
    /// `forward = normalize(look_at - position)`, `right = normalize(forward x up_given)`,
    /// `up = right x forward`.
    pub fn frame(&self) -> Frame {
        let forward = (self.look_at - self.position).normalize();
        let right = forward.cross(self.up).normalize();
        Frame { forward, right, up: right.cross(forward) }
    }

    /// `tan(fov_y / 2)`.
    pub fn tan_half_fov(&self) -> f64 {
        (self.fov_y_deg.to_radians() * 0.5).tan()
    }

    /// Unit direction through the image point `(x, y)` in pixels (x from the left, y from the
    /// top; pixel (i, j) has its centre at `(i + 0.5, j + 0.5)`):
    /// `ndc = (x/W * 2 - 1, 1 - y/H * 2)`,
    /// `d = normalize(forward + ndc.x tan(fov/2) W/H right + ndc.y tan(fov/2) up)`.
    pub fn direction_at(&self, frame: &Frame, x: f64, y: f64) -> DVec3 {
        let (w, h) = (self.width as f64, self.height as f64);
        let ndc_x = x / w * 2.0 - 1.0;
        let ndc_y = 1.0 - y / h * 2.0;
        let t = self.tan_half_fov();
        (frame.forward + frame.right * (ndc_x * t * w / h) + frame.up * (ndc_y * t)).normalize()
    }

    /// Unit direction through the centre of pixel (i, j).
    pub fn pixel_direction(&self, frame: &Frame, i: u32, j: u32) -> DVec3 {
        self.direction_at(frame, i as f64 + 0.5, j as f64 + 0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_and_corners() {
        let cam = Camera {
            position: DVec3::ZERO,
            look_at: DVec3::new(0.0, 0.0, -1.0),
            up: DVec3::Y,
            fov_y_deg: 90.0,
            width: 200,
            height: 100,
        };
        let f = cam.frame();
        assert!((f.right - DVec3::X).length() < 1e-12);
        let centre = cam.direction_at(&f, 100.0, 50.0);
        assert!((centre - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        // Top-left image corner: ndc (-1, 1), tan 45° = 1, aspect 2 -> (-2, 1, -1) normalised.
        let corner = cam.direction_at(&f, 0.0, 0.0);
        assert!((corner - DVec3::new(-2.0, 1.0, -1.0).normalize()).length() < 1e-12);
    }
}
