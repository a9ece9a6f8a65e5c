//! The screen's lattice with refinement at breaks: the CPU twin of `dobashi2002`'s adaptive
//! path (`beams/methods/dobashi2002/adaptive.wgsl`, method.md "Fewer rays").
//!
//! Every `coarse`-th pixel in x and y (and the last row and column) integrates its ray. Any
//! other pixel takes `L_s` by bilinear interpolation of the four lattice pixels around it,
//! unless a break lies between them: linear interpolation over a step errs by at most 1/8 of
//! the second difference of a smooth function, and a break (a silhouette, a shadow edge, a
//! light's glow) makes the second differences next to it as large as the jump. With `B` the
//! largest second difference along x or y at the cell's four corners (the largest channel of
//! `L_s`'s, and `t_1`'s), the pixel is interpolated when
//!
//! `B(L_s) / 8 <= tolerance * max_c (L_0 + min_k L_s,k)_c` and `B(t_1) / 8 <= depth_tolerance * t_1`,
//!
//! and otherwise integrates its own ray; so does a pixel whose ray passes a point or spot
//! light's position closer than the lattice resolves ([`near_a_light`]).
//!
//! Uses: `camera`, `light`, `ray_selection`; used by: `ray_selection`, `ray_selection::levels`.

use super::{integrate_pixels, largest, Field, Seen, Selection};
use crate::camera::Camera;
use crate::light::Light;
use crate::Rgb;
use rayon::prelude::*;

/// The lattice's knobs (the GPU presets': interactive `coarse` 4, `tolerance` and
/// `depth_tolerance` 0.01; high 2, 0.002, 0.005).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSettings {
    /// Lattice spacing (pixels), >= 1.
    pub coarse: usize,
    /// Allowed interpolation error of `L_s`, relative to what the pixel shows.
    pub tolerance: f64,
    /// Allowed interpolation error of `t_1`, relative to `t_1`.
    pub depth_tolerance: f64,
}

/// Lattice points along an axis of `size` pixels at spacing `f`: ceil((size - 1) / f) + 1.
pub(super) fn points(size: usize, f: usize) -> usize {
    (size.max(1) - 1).div_ceil(f) + 1
}

/// The weight of pixel `x` towards `x1` in `[x0, x1]`.
pub(super) fn weight(x: usize, x0: usize, x1: usize) -> f64 {
    if x1 > x0 { (x - x0) as f64 / (x1 - x0) as f64 } else { 0.0 }
}

/// The lattice interval `[i0, i1]` around pixel `x` and `x`'s weight towards `i1`.
fn span(x: usize, size: usize, n: usize, f: usize) -> (usize, usize, f64) {
    let i0 = x / f;
    let i1 = (i0 + 1).min(n - 1);
    (i0, i1, weight(x, i0 * f, (i1 * f).min(size - 1)))
}

/// Bilinear interpolation of the corners `c` (x0y0, x1y0, x0y1, x1y1) at weights `(wx, wy)`.
pub(super) fn bilinear(c: [Rgb; 4], wx: f64, wy: f64) -> Rgb {
    (c[0] * (1.0 - wx) + c[1] * wx) * (1.0 - wy) + (c[2] * (1.0 - wx) + c[3] * wx) * wy
}

/// The second difference `a + c - 2 m` across three (L_s, t_1) points, as (L_s's largest
/// channel's magnitude, t_1's magnitude).
pub(super) fn second_difference(a: (Rgb, f64), m: (Rgb, f64), c: (Rgb, f64)) -> (f64, f64) {
    (largest((a.0 + c.0 - m.0 * 2.0).abs()), (a.1 + c.1 - 2.0 * m.1).abs())
}

/// The larger of two (L_s, t_1) bends, each part apart.
pub(super) fn larger(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0.max(b.0), a.1.max(b.1))
}

/// The lattice's test: a pixel showing `shown` at depth `depth`, with `lo` the smallest of
/// its corners' `L_s` and `bend` their largest second differences, interpolates.
pub(super) fn interpolates(s: &LatticeSettings, bend: (f64, f64), shown: Rgb, lo: Rgb, depth: f64) -> bool {
    bend.0 / 8.0 <= s.tolerance * largest(shown + lo) && bend.1 / 8.0 <= s.depth_tolerance * depth.abs()
}

/// Whether the centre ray of pixel `(i, j)` passes a point or spot light's position within
/// `f (1 + 1 / tan θ)` pixels of its image (2 f for a point light): where a spot's cone is
/// narrower than the lattice (derivation in `adaptive.wgsl`'s `near_a_light`).
pub fn near_a_light(camera: &Camera, lights: &[Light], f: usize, i: usize, j: usize) -> bool {
    let frame = camera.frame();
    let d = camera.direction_at(&frame, i as f64 + 0.5, j as f64 + 0.5);
    let alpha = 2.0 * camera.tan_half_fov() / camera.height as f64;
    lights.iter().any(|l| {
        let (position, reach) = match l {
            Light::Point { position, .. } => (*position, 2.0),
            Light::Spot { position, cone, .. } => (*position, 1.0 + 1.0 / cone.clamp(1e-3, 1.5).tan()),
            Light::Directional { .. } => return false,
        };
        let v = position - camera.position;
        let t = v.dot(d);
        let r2 = (v.dot(v) - t * t).max(0.0);
        let rho = f as f64 * reach * t * alpha;
        t > 0.0 && r2 < rho * rho
    })
}

/// The lattice's selection over `field`, with the per-pixel pass `seen` and `near(i, j)`
/// marking pixels near a light (listed whatever their corners read).
pub fn select(field: &dyn Field, seen: &Seen, s: LatticeSettings, near: &(dyn Fn(usize, usize) -> bool + Sync)) -> Selection {
    let (w, h) = (seen.width, seen.height);
    let f = s.coarse.max(1);
    let (nx, ny) = (points(w, f), points(h, f));
    let pixel = |c: (usize, usize)| ((c.0 * f).min(w - 1), (c.1 * f).min(h - 1));
    // The lattice: (L_s, t_1) a point.
    let cells: Vec<(Rgb, f64)> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            let (i, j) = pixel((k % nx, k / nx));
            (field.scattered(i as f64 + 0.5, j as f64 + 0.5, None), seen.depth[j * w + i])
        })
        .collect();
    let cell = |x: isize, y: isize| cells[y.clamp(0, ny as isize - 1) as usize * nx + x.clamp(0, nx as isize - 1) as usize];
    // The second differences at lattice point (x, y), the larger of x and y: (L_s's largest
    // channel, t_1).
    let bend = |x: isize, y: isize| {
        let m = cell(x, y);
        larger(second_difference(cell(x - 1, y), m, cell(x + 1, y)), second_difference(cell(x, y - 1), m, cell(x, y + 1)))
    };
    let decided: Vec<(Rgb, bool)> = (0..w * h)
        .into_par_iter()
        .map(|p| {
            let (i, j) = (p % w, p / w);
            let on = (i % f == 0 || i == w - 1) && (j % f == 0 || j == h - 1);
            if on {
                return (cells[(j.div_ceil(f).min(ny - 1)) * nx + i.div_ceil(f).min(nx - 1)].0, false);
            }
            let (x0, x1, wx) = span(i, w, nx, f);
            let (y0, y1, wy) = span(j, h, ny, f);
            let c = |x: usize, y: usize| cells[y * nx + x];
            let (c00, c10, c01, c11) = (c(x0, y0), c(x1, y0), c(x0, y1), c(x1, y1));
            let lo = c00.0.min(c10.0).min(c01.0.min(c11.0));
            let b = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
                .iter()
                .map(|&(x, y)| bend(x as isize, y as isize))
                .fold((0.0, 0.0), larger);
            let ls = bilinear([c00.0, c10.0, c01.0, c11.0], wx, wy);
            (ls, !interpolates(&s, b, seen.shown[p], lo, seen.depth[p]) || near(i, j))
        })
        .collect();
    let listed: Vec<usize> = (0..w * h).filter(|&p| decided[p].1).collect();
    let mut scattered: Vec<Rgb> = decided.iter().map(|d| d.0).collect();
    integrate_pixels(field, &listed, None, &mut scattered);
    Selection { scattered, rays: nx * ny + listed.len(), pixels_integrated: listed.len() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ray_selection::tests::{smooth, worst, Disc, Wedge, INTERACTIVE};

    #[test]
    fn a_smooth_field_takes_one_ray_in_sixteen() {
        // L_s = 1 + x / 100 + y^2 / 20 000: linear in x, gently curved in y.
        let field = smooth();
        let seen = Seen::of(&field);
        let sel = select(&field, &seen, INTERACTIVE, &|_, _| false);
        // ceil(63 / 4) + 1 = 17 points along x, ceil(47 / 4) + 1 = 13 along y.
        assert_eq!(sel.rays, 17 * 13, "the lattice alone: {} rays", sel.rays);
        let truth: Vec<Rgb> = field.truth();
        let worst = worst(&sel, &truth);
        // Linear interpolation over 4 pixels errs by at most 4^2 / 8 f'' = 2 * 1e-4.
        assert!(worst <= 2e-4 + 1e-12, "interpolated within the curvature's bound: {worst}");
    }

    #[test]
    fn a_shadow_edge_is_listed_and_exact() {
        // Light inside a wedge, none outside: a step across the wedge's two edges.
        let field = Wedge { width: 64, height: 48, apex: (30.0, 20.0), half_angle: 0.3 };
        let seen = Seen::of(&field);
        // Near its apex the wedge is narrower than a cell: there the pixels are listed as near a
        // light's image, as a spot's of this half angle would be.
        let reach = 4.0 * (1.0 + 1.0 / 0.3f64.tan());
        let near = |i: usize, j: usize| ((i as f64 + 0.5 - 30.0).powi(2) + (j as f64 + 0.5 - 20.0).powi(2)).sqrt() < reach;
        let sel = select(&field, &seen, INTERACTIVE, &near);
        let truth = field.truth();
        let worst = worst(&sel, &truth);
        // Off by no more than the smooth part's curvature bound (2e-4, as above): every pixel of
        // a cell across an edge integrates its ray (interpolated over, one would be off by ~1).
        assert!(worst <= 2e-4 + 1e-12, "every pixel of a cell across an edge integrates its ray: {worst}");
        assert!(sel.rays < 64 * 48 / 2, "{} rays of {}", sel.rays, 64 * 48);
        assert!(sel.pixels_integrated > 0);
    }

    #[test]
    fn a_silhouette_is_listed() {
        // A square: a straight rim that crosses a cell leaves corners on both sides (a curved
        // one can clip a cell's side between two corners, which no lattice sees).
        let field = Disc { width: 48, height: 40, centre: (20.3, 17.6), radius: 9.0, square: true };
        let seen = Seen::of(&field);
        let sel = select(&field, &seen, INTERACTIVE, &|_, _| false);
        let worst = worst(&sel, &field.truth());
        // Bilinear interpolation of a linear L_s on either side is exact.
        assert!(worst < 1e-12, "no interpolation across the square's rim: {worst}");
    }
}
