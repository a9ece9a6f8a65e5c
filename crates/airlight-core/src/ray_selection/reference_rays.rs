//! The scene's view rays through the CPU reference, as a [`Field`]: what `airlight bench rays`
//! and the GPU lattice's cross-check read.
//!
//! Uses: `camera`, `ray_selection`, `reference`, `scene`; used by: `ray_selection`.

use super::Field;
use crate::camera::Frame;
use crate::reference::Reference;
use crate::scene::Scene;
use crate::Rgb;
use rayon::prelude::*;

/// The CPU reference's rays of a scene: every light together, and each light alone.
pub struct ReferenceRays<'a> {
    all: Reference<'a>,
    each: Vec<Reference<'a>>,
    frame: Frame,
    /// `L_s` of every light at every pixel centre, once [`ReferenceRays::integrate_every_pixel`]
    /// ran: then a ray of every light through a pixel centre (the lattice's) reads it rather
    /// than integrating again. A ray of one light (an epipolar sample) is always integrated.
    every_pixel: Vec<Rgb>,
}

impl<'a> ReferenceRays<'a> {
    /// The scene once per light, with that light alone (for [`ReferenceRays::new`]).
    pub fn single_lights(scene: &Scene) -> Vec<Scene> {
        (0..scene.lights.len()).map(|k| Scene { lights: vec![scene.lights[k].clone()], ..scene.clone() }).collect()
    }

    /// The rays of `scene`; `singles` is [`ReferenceRays::single_lights`] of it. Each
    /// reference integrates to the scene's `render.tolerance`.
    pub fn new(scene: &'a Scene, singles: &'a [Scene]) -> ReferenceRays<'a> {
        assert_eq!(singles.len(), scene.lights.len(), "one single-light scene a light");
        let tol = scene.render.tolerance;
        ReferenceRays {
            all: Reference::new(scene, tol),
            each: singles.iter().map(|s| Reference::new(s, tol)).collect(),
            frame: scene.camera.frame(),
            every_pixel: Vec::new(),
        }
    }

    /// Integrates every pixel centre's ray (in parallel) and keeps the values.
    pub fn integrate_every_pixel(&mut self) {
        let (w, h) = self.size();
        self.every_pixel =
            (0..w * h).into_par_iter().map(|p| self.scattered((p % w) as f64 + 0.5, (p / w) as f64 + 0.5, None)).collect();
    }

    /// `L_s` of every light at every pixel centre (empty before
    /// [`ReferenceRays::integrate_every_pixel`]).
    pub fn every_pixel(&self) -> &[Rgb] {
        &self.every_pixel
    }

    fn ray(&self, x: f64, y: f64) -> (glam::DVec3, glam::DVec3) {
        let cam = &self.all.scene.camera;
        (cam.position, cam.direction_at(&self.frame, x, y))
    }
}

impl Field for ReferenceRays<'_> {
    fn size(&self) -> (usize, usize) {
        (self.all.scene.camera.width as usize, self.all.scene.camera.height as usize)
    }

    fn seen(&self, x: f64, y: f64) -> (Rgb, f64) {
        let (o, d) = self.ray(x, y);
        let (shown, t) = self.all.seen(o, d);
        // Where the ray ends: its surface or the medium's far side, whichever is nearer.
        let exit = self.all.scene.medium.ray_interval(o, d).map_or(f64::INFINITY, |(_, b)| b);
        (shown, t.min(exit).min(1e12))
    }

    fn scattered(&self, x: f64, y: f64, light: Option<usize>) -> Rgb {
        let (w, _) = self.size();
        let (i, j) = (x - 0.5, y - 0.5);
        if light.is_none() && !self.every_pixel.is_empty() && i.fract() == 0.0 && j.fract() == 0.0 {
            return self.every_pixel[j as usize * w + i as usize];
        }
        let (o, d) = self.ray(x, y);
        match light {
            Some(k) => self.each[k].radiance(o, d).scattered,
            None => self.all.radiance(o, d).scattered,
        }
    }
}
