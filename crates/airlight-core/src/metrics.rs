//! Error metrics between an image and a reference, over the pixels that matter.
//!
//! Per pixel the relative error is `max_c |x_c - r_c| / max_c r_c` (the worst channel against
//! the pixel's brightest reference channel). Pixels whose reference is negligible, below
//! `1e-3` of the reference's 99th-percentile brightness, are left out: their relative error
//! says nothing a viewer could see.
//!
//! Uses: `image`; used by: `crate`.

use crate::image::HdrImage;

/// Summary of the per-pixel relative errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// sqrt(mean(e²)) over the counted pixels.
    pub relative_rmse: f64,
    /// 99th percentile of e.
    pub p99: f64,
    /// Largest e.
    pub max: f64,
    /// Pixels counted (reference not negligible).
    pub pixels: usize,
    /// Energy-weighted error `||test - reference|| / ||reference||` (L2 over every channel of
    /// every pixel): what the per-pixel figures hide, the error of the brightest pixels (a
    /// light's glow) weighted by their share of the image's energy.
    pub energy: f64,
}

/// Fraction of the reference's 99th-percentile brightness below which a pixel is negligible.
pub const NEGLIGIBLE: f64 = 1e-3;

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

/// Per-pixel relative errors of `test` against `reference` (None where negligible).
pub fn relative_errors(test: &HdrImage, reference: &HdrImage) -> Vec<Option<f64>> {
    assert_eq!((test.width, test.height), (reference.width, reference.height), "images differ in size");
    let mut bright: Vec<f64> = reference.pixels.iter().map(|p| p.max_element()).collect();
    bright.sort_by(f64::total_cmp);
    let floor = NEGLIGIBLE * percentile(&bright, 0.99);
    test.pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(t, r)| {
            let b = r.max_element();
            (b > floor && b > 0.0).then(|| (*t - *r).abs().max_element() / b)
        })
        .collect()
}

/// Relative RMSE, 99th percentile and maximum of the per-pixel relative errors.
pub fn compare(test: &HdrImage, reference: &HdrImage) -> ErrorStats {
    let mut e: Vec<f64> = relative_errors(test, reference).into_iter().flatten().collect();
    e.sort_by(f64::total_cmp);
    let n = e.len();
    let rmse = if n == 0 { 0.0 } else { (e.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt() };
    ErrorStats {
        relative_rmse: rmse,
        p99: percentile(&e, 0.99),
        max: e.last().copied().unwrap_or(0.0),
        pixels: n,
        energy: energy_error(test, reference),
    }
}

/// `||test - reference|| / ||reference||`, the L2 norms over every channel of every pixel (0
/// for an all-black reference matched exactly, infinite for one that is not).
pub fn energy_error(test: &HdrImage, reference: &HdrImage) -> f64 {
    assert_eq!((test.width, test.height), (reference.width, reference.height), "images differ in size");
    let (mut diff, mut norm) = (0.0, 0.0);
    for (t, r) in test.pixels.iter().zip(&reference.pixels) {
        diff += (*t - *r).length_squared();
        norm += r.length_squared();
    }
    if norm == 0.0 {
        return if diff == 0.0 { 0.0 } else { f64::INFINITY };
    }
    (diff / norm).sqrt()
}

/// A heat map of the per-pixel relative error, for display (write it with the `clamp` tone map):
/// black below 1e-4 (and where the reference is negligible), through red at 1e-2, to yellow at
/// 1 and above, on a log scale.
pub fn heat_map(test: &HdrImage, reference: &HdrImage) -> HdrImage {
    let mut heat = HdrImage::new(reference.width, reference.height);
    for (p, e) in heat.pixels.iter_mut().zip(relative_errors(test, reference)) {
        let l = ((e.unwrap_or(0.0).max(1e-4)).log10() + 4.0) / 4.0;
        *p = crate::Rgb::new((2.0 * l).clamp(0.0, 1.0), (2.0 * l - 1.0).clamp(0.0, 1.0), 0.0);
    }
    heat
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;

    #[test]
    fn known_errors() {
        let mut r = HdrImage::new(4, 1);
        for i in 0..4 {
            r.set(i, 0, Rgb::splat(1.0));
        }
        r.set(3, 0, Rgb::ZERO); // negligible: left out
        let mut t = r.clone();
        t.set(0, 0, Rgb::new(1.1, 1.0, 1.0));
        t.set(3, 0, Rgb::splat(5.0));
        let s = compare(&t, &r);
        assert_eq!(s.pixels, 3);
        assert!((s.max - 0.1).abs() < 1e-12);
        assert!((s.relative_rmse - (0.01f64 / 3.0).sqrt()).abs() < 1e-12);
        // ||(0.1, 0, 0, 5, 5, 5)|| / ||(1, ..., 1: nine ones)|| over the whole image.
        let energy = ((0.01 + 75.0) / 9.0f64).sqrt();
        assert!((s.energy - energy).abs() < 1e-12, "{}", s.energy);
    }

    #[test]
    fn energy_error_weights_bright_pixels() {
        // One bright pixel 10 % low among 99 dim ones exact: the per-pixel RMSE is 1 %, the
        // energy-weighted error close to the bright pixel's 10 %.
        let mut r = HdrImage::new(100, 1);
        for i in 0..100 {
            r.set(i, 0, Rgb::splat(if i == 0 { 100.0 } else { 1.0 }));
        }
        let mut t = r.clone();
        t.set(0, 0, Rgb::splat(90.0));
        let s = compare(&t, &r);
        assert!((s.relative_rmse - 0.01).abs() < 1e-12);
        assert!(s.energy > 0.09 && s.energy < 0.1, "{}", s.energy);
    }
}
