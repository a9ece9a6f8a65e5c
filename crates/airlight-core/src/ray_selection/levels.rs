//! A lattice refined in two levels (a study, not on the GPU): the first rays at twice the
//! spacing, the finer lattice only in the cells where the coarse one is not smooth.
//!
//! The presets' lattice ([`super::lattice`]) integrates every `coarse`-th pixel, 1/16 of the
//! pixels at spacing 4, wherever the image is smooth; on a large image those first rays are
//! half of what it integrates. Here the first lattice is at `2 coarse`. A pixel passes when
//! the test of [`super::lattice`] at that spacing (the largest second difference at its cell's
//! corners, against `tolerance` of what it shows, and the depth's against `depth_tolerance`)
//! does; the cells of the pixels that fail integrate the finer lattice inside them (the 3 x 3
//! points at spacing `coarse`), and each failing pixel takes the same test again on that 3 x 3
//! grid's second differences, interpolating from its subcell or integrating its own ray. Pixels
//! near a light's image integrate theirs, as on the lattice.
//!
//! Uses: `ray_selection`, `ray_selection::lattice`; used by: `ray_selection`.

use super::lattice::{bilinear, interpolates, larger, points, second_difference, weight, LatticeSettings};
use super::{integrate_pixels, Field, Seen, Selection};
use crate::Rgb;
use rayon::prelude::*;
use std::collections::HashMap;

/// The cell `[x0, x1]` (pixels) around pixel `x` at spacing `f`, and its index.
fn cell(x: usize, size: usize, f: usize) -> (usize, usize, usize) {
    let n = points(size, f);
    let i0 = (x / f).min(n - 1);
    let x0 = i0 * f;
    (x0, ((i0 + 1).min(n - 1) * f).min(size - 1), i0)
}

/// The two-level selection; `s.coarse` is the finer spacing, the first is twice it.
pub fn select(field: &dyn Field, seen: &Seen, s: LatticeSettings, near: &(dyn Fn(usize, usize) -> bool + Sync)) -> Selection {
    let (w, h) = (seen.width, seen.height);
    let f = s.coarse.max(1);
    let big = 2 * f;
    let (nx, ny) = (points(w, big), points(h, big));
    let at = |i: usize, j: usize| field.scattered(i as f64 + 0.5, j as f64 + 0.5, None);
    let first: Vec<Rgb> =
        (0..nx * ny).into_par_iter().map(|k| at(((k % nx) * big).min(w - 1), ((k / nx) * big).min(h - 1))).collect();
    let coarse = |x: isize, y: isize| {
        let (x, y) = (x.clamp(0, nx as isize - 1) as usize, y.clamp(0, ny as isize - 1) as usize);
        (first[y * nx + x], seen.depth[(y * big).min(h - 1) * w + (x * big).min(w - 1)])
    };
    // The largest second differences (L_s's largest channel, t_1) at coarse point (x, y).
    let bend = |x: isize, y: isize| {
        let m = coarse(x, y);
        larger(second_difference(coarse(x - 1, y), m, coarse(x + 1, y)), second_difference(coarse(x, y - 1), m, coarse(x, y + 1)))
    };
    let passes = |b: (f64, f64), p: usize, lo: Rgb| interpolates(&s, b, seen.shown[p], lo, seen.depth[p]);
    // Step 1: the coarse verdict of every pixel; None where it fails.
    let verdict: Vec<Option<Rgb>> = (0..w * h)
        .into_par_iter()
        .map(|p| {
            let (i, j) = (p % w, p / w);
            let ((x0, x1, cx), (y0, y1, cy)) = (cell(i, w, big), cell(j, h, big));
            let corner = |x: usize, y: usize| first[y * nx + x];
            let (cx1, cy1) = ((cx + 1).min(nx - 1), (cy + 1).min(ny - 1));
            let c = [corner(cx, cy), corner(cx1, cy), corner(cx, cy1), corner(cx1, cy1)];
            if (i == x0 || i == x1) && (j == y0 || j == y1) {
                return Some(c[usize::from(i == x1 && x1 > x0) + 2 * usize::from(j == y1 && y1 > y0)]);
            }
            let lo = c[0].min(c[1]).min(c[2].min(c[3]));
            let b = [(cx, cy), (cx1, cy), (cx, cy1), (cx1, cy1)]
                .iter()
                .map(|&(x, y)| bend(x as isize, y as isize))
                .fold((0.0, 0.0), larger);
            (passes(b, p, lo) && !near(i, j)).then(|| bilinear(c, weight(i, x0, x1), weight(j, y0, y1)))
        })
        .collect();
    // Step 2: the finer points (a 3 x 3 grid) of every cell with a failing pixel.
    let mut cells: Vec<(usize, usize)> =
        (0..w * h).filter(|&p| verdict[p].is_none()).map(|p| (cell(p % w, w, big).2, cell(p / w, h, big).2)).collect();
    cells.sort_unstable();
    cells.dedup();
    let grid = |c: usize, size: usize| {
        let x0 = c * big;
        let x1 = ((c + 1) * big).min(size - 1).max(x0);
        [x0, (x0 + f).min(x1), x1]
    };
    let mut wanted: Vec<(usize, usize)> = cells
        .iter()
        .flat_map(|&(cx, cy)| {
            let (gx, gy) = (grid(cx, w), grid(cy, h));
            gy.into_iter().flat_map(move |y| gx.into_iter().map(move |x| (x, y)))
        })
        .filter(|&(x, y)| !(x % big == 0 || x == w - 1) || !(y % big == 0 || y == h - 1))
        .collect();
    wanted.sort_unstable();
    wanted.dedup();
    let mut fine: HashMap<(usize, usize), Rgb> = wanted.par_iter().map(|&(x, y)| ((x, y), at(x, y))).collect();
    let second = wanted.len();
    for k in 0..nx * ny {
        fine.insert((((k % nx) * big).min(w - 1), ((k / nx) * big).min(h - 1)), first[k]);
    }
    // Step 3: each failing pixel on its subcell, or its own ray.
    let mut listed = Vec::new();
    let mut scattered: Vec<Rgb> = verdict.iter().map(|v| v.unwrap_or(Rgb::ZERO)).collect();
    for p in (0..w * h).filter(|&p| verdict[p].is_none()) {
        let (i, j) = (p % w, p / w);
        if let Some(&own) = fine.get(&(i, j)) {
            scattered[p] = own;
            continue;
        }
        let (gx, gy) = (grid(cell(i, w, big).2, w), grid(cell(j, h, big).2, h));
        let v = |x: usize, y: usize| (fine[&(gx[x], gy[y])], seen.depth[gy[y] * w + gx[x]]);
        let b = (0..3)
            .flat_map(|k| [second_difference(v(0, k), v(1, k), v(2, k)), second_difference(v(k, 0), v(k, 1), v(k, 2))])
            .fold((0.0, 0.0), larger);
        let (sx, sy) = (usize::from(i > gx[1]), usize::from(j > gy[1]));
        let (x0, x1, y0, y1) = (gx[sx], gx[sx + 1], gy[sy], gy[sy + 1]);
        let c = [fine[&(x0, y0)], fine[&(x1, y0)], fine[&(x0, y1)], fine[&(x1, y1)]];
        let lo = c[0].min(c[1]).min(c[2].min(c[3]));
        if passes(b, p, lo) && !near(i, j) {
            scattered[p] = bilinear(c, weight(i, x0, x1), weight(j, y0, y1));
        } else {
            listed.push(p);
        }
    }
    integrate_pixels(field, &listed, None, &mut scattered);
    Selection { scattered, rays: nx * ny + second + listed.len(), pixels_integrated: listed.len() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ray_selection::tests::{smooth, worst, Disc, INTERACTIVE};

    #[test]
    fn a_smooth_field_takes_the_coarse_lattice_alone() {
        let field = smooth();
        let sel = select(&field, &Seen::of(&field), INTERACTIVE, &|_, _| false);
        // ceil(63 / 8) + 1 = 9 points along x, ceil(47 / 8) + 1 = 7 along y.
        assert_eq!(sel.rays, 9 * 7);
        let worst = worst(&sel, &field.truth());
        // Linear interpolation over 8 pixels of y^2 / 20 000: at most 8^2 / 8 * 1e-4.
        assert!(worst <= 8e-4 + 1e-12, "{worst}");
    }

    #[test]
    fn a_silhouette_is_refined_to_its_pixels() {
        let field = Disc { width: 48, height: 40, centre: (20.3, 17.6), radius: 9.0, square: true };
        let sel = select(&field, &Seen::of(&field), INTERACTIVE, &|_, _| false);
        let worst = worst(&sel, &field.truth());
        assert!(worst < 1e-12, "no interpolation across the square's rim: {worst}");
        let flat = super::super::lattice::select(&field, &Seen::of(&field), INTERACTIVE, &|_, _| false);
        assert!(sel.rays < flat.rays, "{} rays in levels against {} on the lattice", sel.rays, flat.rays);
    }
}
