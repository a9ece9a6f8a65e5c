//! The CPU reference renderer: the single-scattering integral of method.md §1, integrated
//! deterministically to a stated tolerance.
//!
//! For each pixel the ray through its centre is cast through the BVH to its first surface at
//! `T`. Along `[0, T]` inside the medium, each light's *lit intervals* are computed exactly from
//! shadow volumes ([`crate::geometry::shadow`]); the in-scattered radiance is then the sum over
//! lights of integrals over those intervals, which a globally adaptive Gauss-Kronrod (7, 15)
//! rule evaluates until its error estimate is below `tolerance * |pixel radiance|` in every
//! channel ([`crate::quadrature::integrate_sum`]). The pieces are cut wherever the integrand
//! has a kink: at the spot cone and its soft edge, at a map's border, and on every line of
//! texel centres of a light map (bilinear interpolation kinks there), so each piece is smooth
//! and the Gauss-Kronrod error estimate can be trusted.
//!
//! The `1/s²` peak of a point or spot light at the ray's closest approach is removed by a
//! change of variables (the one behind Sun et al. 2005's closed form): with the foot of the
//! perpendicular at `t_f`, the distance `v` from the light to the ray and
//! `t = t_f + v tan θ`, we have `s = v / cos θ` and `dt / s² = dθ / v`, so
//!
//! `∫ σ_s p I e^{-σ_t (t + s)} / s² dt = ∫ σ_s p I e^{-σ_t (t + s)} / v dθ`,
//!
//! a smooth integrand on a finite θ interval, even for an unbounded ray (θ -> π/2).
//! Limits: a ray passing closer than [`MIN_LIGHT_DISTANCE`] to a point light sees an infinite
//! peak; `v` is clamped there. Light maps are sampled bilinearly, as a GPU does.
//!
//! Uses: `atmosphere::multiple`, `atmosphere::sky`, `geometry`, `geometry::shadow`, `image`,
//! `quadrature`, `scene`; used by: `crate`, `ray_selection::reference_rays`, `reference::pixel`.

mod pixel;

pub use pixel::{PixelRadiance, MIN_LIGHT_DISTANCE};

use crate::geometry::shadow::ShadowVolumes;
use crate::geometry::Geometry;
use crate::image::HdrImage;
use crate::quadrature::Tolerance;
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// The reference renderer for one scene; build it once, then render or query rays.
pub struct Reference<'a> {
    pub scene: &'a Scene,
    pub geometry: Geometry,
    /// Shadow volumes of every primitive, per light (same order as `scene.lights`).
    pub volumes: Vec<ShadowVolumes>,
    pub tolerance: Tolerance,
    /// Equal parts each smooth piece is cut into before the adaptive quadrature starts
    /// (default 1). A render with `refine > 1` is a differently discretised answer of the same
    /// integral: the benchmark uses it as the truth to measure convergence against.
    pub refine: usize,
    /// The multiple-scattering table of the scene's atmosphere, when it asks for one.
    pub multiple: Option<crate::atmosphere::multiple::MultipleScattering>,
}

/// What a render produced.
#[derive(Debug, Clone)]
pub struct RenderOutput {
    pub image: HdrImage,
    /// Pixels whose quadrature stopped at its interval budget before meeting the tolerance.
    pub unconverged_pixels: usize,
    /// Gauss-Kronrod interval evaluations, summed over pixels.
    pub intervals: u64,
    /// Wall time (s).
    pub seconds: f64,
}

/// The render was stopped (Ctrl-C) before it finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;

impl<'a> Reference<'a> {
    /// Prepares the BVH and shadow volumes. `relative_tolerance` is the per-pixel relative
    /// error the quadrature aims for (e.g. 1e-4).
    pub fn new(scene: &'a Scene, relative_tolerance: f64) -> Reference<'a> {
        let geometry = scene.geometry();
        // A light the objects do not shadow (`shadows = false`) has no shadow volumes.
        let volumes = scene
            .lights
            .iter()
            .map(|l| ShadowVolumes::new(l.origin(), if l.casts_shadows() { &geometry.primitives } else { &[] }))
            .collect();
        let tolerance = Tolerance { relative: relative_tolerance, absolute: 1e-12, max_intervals: 20_000 };
        let multiple = scene
            .atmosphere
            .filter(|a| a.multiple_scattering)
            .map(|a| crate::atmosphere::multiple::MultipleScattering::build(&a));
        Reference { scene, geometry, volumes, tolerance, refine: 1, multiple }
    }

    /// Renders every pixel in parallel. `progress` is called with the number of rows done;
    /// `cancel` stops the render (returns [`Cancelled`]) when set.
    /// One pixel's ray: the atmosphere's single scattering when the scene is a sky alone, else
    /// the medium, lights and surfaces (before the sky, if any).
    fn pixel(&self, o: glam::DVec3, d: glam::DVec3) -> PixelRadiance {
        match (&self.scene.atmosphere, &self.scene.sun) {
            // The sky alone; with a medium or objects under it (sun shafts), the beams with the
            // sky as their background.
            (Some(atm), Some(sun)) if self.scene.lights.is_empty() => {
                let (radiance, converged) =
                    crate::atmosphere::sky::radiance(atm, sun, self.multiple.as_ref(), o, d, self.tolerance.relative);
                PixelRadiance { radiance, scattered: radiance, converged, intervals: 0 }
            }
            _ => self.radiance(o, d),
        }
    }

    pub fn render(&self, cancel: &AtomicBool, progress: &(dyn Fn(usize) + Sync)) -> Result<RenderOutput, Cancelled> {
        let start = Instant::now();
        let cam = &self.scene.camera;
        let frame = cam.frame();
        let (w, h) = (cam.width as usize, cam.height as usize);
        let rows_done = AtomicUsize::new(0);
        let rows: Vec<Option<Vec<PixelRadiance>>> = (0..h)
            .into_par_iter()
            .map(|j| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let row =
                    (0..w).map(|i| self.pixel(cam.position, cam.pixel_direction(&frame, i as u32, j as u32))).collect();
                progress(rows_done.fetch_add(1, Ordering::Relaxed) + 1);
                Some(row)
            })
            .collect();
        if cancel.load(Ordering::Relaxed) || rows.iter().any(Option::is_none) {
            return Err(Cancelled);
        }
        let mut image = HdrImage::new(w, h);
        let (mut unconverged, mut intervals) = (0, 0u64);
        for (j, row) in rows.into_iter().enumerate() {
            for (i, p) in row.unwrap().into_iter().enumerate() {
                image.set(i, j, p.radiance);
                unconverged += usize::from(!p.converged);
                intervals += p.intervals as u64;
            }
        }
        Ok(RenderOutput { image, unconverged_pixels: unconverged, intervals, seconds: start.elapsed().as_secs_f64() })
    }
}
