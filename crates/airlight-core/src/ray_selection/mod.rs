//! Which view rays to integrate: two ways of computing the in-scattered radiance `L_s` at fewer
//! rays than pixels, measured on the same exact values.
//!
//! A beams renderer spends nearly all of a frame integrating `L_s` along view rays; what a
//! pixel shows behind the medium, `L_0` (its lit surface or the background, attenuated), and
//! where its ray ends, `t_1`, come from a cheap per-pixel pass. Both selections here take those
//! per-pixel values as free and count only the rays whose `L_s` they integrate; every other
//! pixel's `L_s` is interpolated. Each is judged by its rays against its error in the final
//! image `L_0 + L_s`, against the image whose every pixel integrates its own ray.
//!
//! - [`lattice`]: the screen's own lattice with refinement at breaks, the CPU twin of
//!   `dobashi2002`'s adaptive path (`adaptive.wgsl`, method.md "Fewer rays");
//! - [`levels`]: that lattice with its first rays at twice the spacing, refined in two levels
//!   (a study for large images, not on the GPU);
//! - [`epipolar`]: epipolar lines from each light's image with samples along them, refined at
//!   depth and radiance breaks and interpolated back to the pixels (Engelhardt and Dachsbacher
//!   2010, *Epipolar sampling for shadows and crepuscular rays in participating media with
//!   single scattering*; Yusov 2013, *Practical implementation of light scattering effects using
//!   epipolar sampling and 1D min/max binary trees*).
//!
//! Both read the rays through a [`Field`], so the same study runs on the CPU reference
//! ([`reference_rays`], the `airlight bench rays` command) and on closed-form fields (the tests). A study, not a
//! renderer: it says how many rays each selection needs for an error, which is what either
//! would cost on a GPU whose per-ray integrator is the same.
//!
//! Uses: `image`; used by: `crate`, `ray_selection::epipolar`, `ray_selection::lattice`,
//! `ray_selection::levels`, `ray_selection::reference_rays`.

pub mod epipolar;
pub mod lattice;
pub mod levels;
pub mod reference_rays;

use crate::image::HdrImage;
use crate::Rgb;

/// The rays a selection reads, at image points `(x, y)` in pixels (pixel `(i, j)`'s centre at
/// `(i + 0.5, j + 0.5)`, y down, as [`crate::camera::Camera::direction_at`]).
pub trait Field: Sync {
    /// Width and height of the image (pixels).
    fn size(&self) -> (usize, usize);
    /// What the ray shows behind the medium, `L_0` (W/(m² sr)), and where it ends, `t_1` (m,
    /// finite): the per-pixel pass's values, not counted as a ray.
    fn seen(&self, x: f64, y: f64) -> (Rgb, f64);
    /// The ray's in-scattered radiance (W/(m² sr)) from light `light` alone, or from every
    /// light (`None`): the integration a selection counts.
    fn scattered(&self, x: f64, y: f64, light: Option<usize>) -> Rgb;
}

/// The per-pixel pass: `L_0` and `t_1` at every pixel centre.
#[derive(Debug, Clone)]
pub struct Seen {
    pub width: usize,
    pub height: usize,
    /// `L_0` (W/(m² sr)), row-major.
    pub shown: Vec<Rgb>,
    /// `t_1` (m), row-major.
    pub depth: Vec<f64>,
}

impl Seen {
    /// Evaluates `field.seen` at every pixel centre.
    pub fn of(field: &dyn Field) -> Seen {
        use rayon::prelude::*;
        let (w, h) = field.size();
        let both: Vec<(Rgb, f64)> =
            (0..w * h).into_par_iter().map(|i| field.seen((i % w) as f64 + 0.5, (i / w) as f64 + 0.5)).collect();
        Seen { width: w, height: h, shown: both.iter().map(|p| p.0).collect(), depth: both.iter().map(|p| p.1).collect() }
    }

    /// `L_0 + L_s` at every pixel: the image a selection's `L_s` gives.
    pub fn image(&self, scattered: &[Rgb]) -> HdrImage {
        assert_eq!(scattered.len(), self.shown.len(), "one L_s a pixel");
        HdrImage {
            width: self.width,
            height: self.height,
            pixels: self.shown.iter().zip(scattered).map(|(a, b)| *a + *b).collect(),
        }
    }
}

/// What a selection produced: `L_s` at every pixel and how many rays it integrated.
#[derive(Debug, Clone)]
pub struct Selection {
    /// `L_s` (W/(m² sr)) at every pixel, row-major: integrated or interpolated.
    pub scattered: Vec<Rgb>,
    /// Rays whose `L_s` was integrated (for the epipolar lines, one light's rays, summed over
    /// the lights).
    pub rays: usize,
    /// Of those, pixels integrated because no interpolation was trusted there.
    pub pixels_integrated: usize,
}

/// Integrates the own rays of the pixels `listed` (row-major indices) into `scattered`: of
/// light `light` alone, or of every light (`None`). The rays a selection gave up interpolating.
pub(crate) fn integrate_pixels(field: &dyn Field, listed: &[usize], light: Option<usize>, scattered: &mut [Rgb]) {
    use rayon::prelude::*;
    let w = field.size().0;
    let own: Vec<Rgb> =
        listed.par_iter().map(|&p| field.scattered((p % w) as f64 + 0.5, (p / w) as f64 + 0.5, light)).collect();
    for (&p, v) in listed.iter().zip(own) {
        scattered[p] = v;
    }
}

/// The largest channel of `v`.
pub(crate) fn largest(v: Rgb) -> f64 {
    v.max_element()
}

/// Closed-form fields for the selections' tests.
#[cfg(test)]
pub(crate) mod tests {
    use super::Field;
    use crate::Rgb;

    /// The interactive preset's lattice.
    pub(crate) const INTERACTIVE: super::lattice::LatticeSettings =
        super::lattice::LatticeSettings { coarse: 4, tolerance: 0.01, depth_tolerance: 0.01 };

    /// A 64 x 48 wedge that covers everything: the smooth field.
    pub(crate) fn smooth() -> Wedge {
        Wedge { width: 64, height: 48, apex: (30.0, 20.0), half_angle: std::f64::consts::PI }
    }

    /// The largest channel difference between a selection's `L_s` and the truth's, over the
    /// pixels.
    pub(crate) fn worst(sel: &super::Selection, truth: &[Rgb]) -> f64 {
        sel.scattered.iter().zip(truth).map(|(a, b)| super::largest((*a - *b).abs())).fold(0.0, f64::max)
    }

    /// Pixel centres of a `w x h` image, row-major.
    fn centres(w: usize, h: usize) -> impl Iterator<Item = (f64, f64)> {
        (0..w * h).map(move |p| ((p % w) as f64 + 0.5, (p / w) as f64 + 0.5))
    }

    /// Light within `half_angle` of the +x axis seen from `apex` (a shaft from a light at the
    /// apex, its edges two rays from it), `L_s = (1 + x / 100 + y^2 / 20 000) (1, 0.8, 0.6)`
    /// there and 0 elsewhere; one depth (10 m) and `L_0 = 0.5` everywhere.
    pub(crate) struct Wedge {
        pub width: usize,
        pub height: usize,
        pub apex: (f64, f64),
        pub half_angle: f64,
    }

    impl Wedge {
        fn value(&self, x: f64, y: f64) -> Rgb {
            let inside = (y - self.apex.1).atan2(x - self.apex.0).abs() <= self.half_angle;
            let g = 1.0 + x / 100.0 + y * y / 20_000.0;
            if inside { Rgb::new(1.0, 0.8, 0.6) * g } else { Rgb::ZERO }
        }

        pub fn truth(&self) -> Vec<Rgb> {
            centres(self.width, self.height).map(|(x, y)| self.value(x, y)).collect()
        }

        /// Pixels from `(x, y)` to the nearer of the wedge's two edges.
        pub fn distance_to_edge(&self, x: f64, y: f64) -> f64 {
            let (dx, dy) = (x - self.apex.0, y - self.apex.1);
            [self.half_angle, -self.half_angle]
                .iter()
                .map(|a| {
                    let (ux, uy) = (a.cos(), a.sin());
                    let along = dx * ux + dy * uy;
                    if along <= 0.0 { dx.hypot(dy) } else { (dx * uy - dy * ux).abs() }
                })
                .fold(f64::INFINITY, f64::min)
        }
    }

    impl Field for Wedge {
        fn size(&self) -> (usize, usize) {
            (self.width, self.height)
        }
        fn seen(&self, _: f64, _: f64) -> (Rgb, f64) {
            (Rgb::splat(0.5), 10.0)
        }
        fn scattered(&self, x: f64, y: f64, _: Option<usize>) -> Rgb {
            self.value(x, y)
        }
    }

    /// A disc (or, with `square`, a square of half side `radius`) nearer than the rest: 3 m
    /// deep and `L_s = 2 + x / 40` on it, 10 m and `L_s = 1 + y / 60` elsewhere; `L_0 = 0.5`.
    pub(crate) struct Disc {
        pub width: usize,
        pub height: usize,
        pub centre: (f64, f64),
        pub radius: f64,
        pub square: bool,
    }

    impl Disc {
        fn on(&self, x: f64, y: f64) -> bool {
            let (dx, dy) = ((x - self.centre.0).abs(), (y - self.centre.1).abs());
            if self.square { dx.max(dy) < self.radius } else { dx.hypot(dy) < self.radius }
        }

        pub fn truth(&self) -> Vec<Rgb> {
            centres(self.width, self.height).map(|(x, y)| self.scattered(x, y, None)).collect()
        }
    }

    impl Field for Disc {
        fn size(&self) -> (usize, usize) {
            (self.width, self.height)
        }
        fn seen(&self, x: f64, y: f64) -> (Rgb, f64) {
            (Rgb::splat(0.5), if self.on(x, y) { 3.0 } else { 10.0 })
        }
        fn scattered(&self, x: f64, y: f64, _: Option<usize>) -> Rgb {
            Rgb::splat(if self.on(x, y) { 2.0 + x / 40.0 } else { 1.0 + y / 60.0 })
        }
    }
}
