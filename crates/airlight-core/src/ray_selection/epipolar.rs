//! Epipolar lines: rays sampled along lines from a light's image, refined at breaks and
//! interpolated back to the pixels (Engelhardt and Dachsbacher 2010; Yusov 2013).
//!
//! Seen from the camera, every shadow a light casts into the medium is bounded by rays from
//! the light, and those project onto lines through the light's image `e` (the epipole): so
//! along each epipolar line `L_s` changes smoothly except at depth breaks, and the shafts' edges
//! run along the lines, not across them. The selection, per light:
//!
//! 1. `slices` lines from `e` to points spaced evenly by arc length along the screen's border
//!    (DiligentFX's implementation of Yusov's method gives each edge a quarter of the lines
//!    instead), each clipped to the screen (from `e` when `e` is inside), with `samples`
//!    points evenly along it, or one a pixel where the line is shorter (as DiligentFX's
//!    `OPTIMIZE_SAMPLE_LOCATIONS`); where `e` lies outside, a line whose border point faces
//!    the light sees nothing and is dropped. For a point or spot light in front of the camera
//!    a line starts `near` pixels from `e`: the pixels nearer integrate their own rays (the
//!    glow's `1 / distance` there is steeper than the samples follow), as the lattice lists
//!    the pixels around a light's image;
//! 2. every `initial_step`-th sample (and the last) integrates its ray; between two integrated
//!    samples `a < b`, the middle one is integrated too, and each half refined alike, while
//!    the depth is not linear between them (some sample `j` in between with
//!    `|t_j - lerp(t_a, t_b)| > depth_tolerance t_j`; the depths are the free per-pixel pass's)
//!    or their radiances differ (`max_c |L_s,a - L_s,b| > tolerance * S`, `S` the larger at
//!    `a` and `b` of `max_c (L_0 + min(L_s,a, L_s,b))`: a criterion on the difference, as
//!    Yusov's, but on the integrated samples where his compares a cheap coarse estimate); the
//!    other samples interpolate linearly between the integrated ones around them;
//! 3. each pixel reads the two lines on either side of it (by its direction from `e`) at its
//!    distance from `e`, bilinearly in (line, sample), leaving out a line that does not reach
//!    that distance (Yusov gives it no weight) and the samples whose depth
//!    differs from the pixel's by more than `depth_tolerance` of it (a silhouette between
//!    them; an allowance for the surface's slope, tried, let the pixels in `lamp`'s small holes
//!    read the shade's far side: its energy-weighted error went from 5.4e-4 to 9.8e-4);
//!    Yusov weighs the depth softly (within 3 %) where this is a hard cut; a pixel with no
//!    sample left integrates its own ray (counted).
//!
//! Limits: across the lines the interpolation is as fine as the lines: a shaft's edge lies
//! between two lines and is blurred over their spacing, `perimeter / slices` pixels at the
//! border (Yusov's high quality, (W + H) / 2 lines, has one a four border pixels). A feature
//! between two integrated samples whose ends agree is interpolated over, as on the lattice.
//! Not modelled: Yusov's denser first samples near the epipole (`EpipoleSamplingDensityFactor`).
//!
//! Uses: `camera`, `light`, `ray_selection`; used by: `ray_selection`.

use super::{integrate_pixels, largest, Field, Seen, Selection};
use crate::camera::Camera;
use crate::light::Light;
use crate::Rgb;
use glam::DVec2;
use rayon::prelude::*;

/// The lines' knobs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpipolarSettings {
    /// Lines from the light's image, >= 4.
    pub slices: usize,
    /// Samples along a line, >= 2.
    pub samples: usize,
    /// Samples from one first-integrated sample to the next, >= 1.
    pub initial_step: usize,
    /// Allowed difference of two integrated samples' `L_s` before the samples between them
    /// are refined, relative to what they show.
    pub tolerance: f64,
    /// Allowed departure of the depth from linear between integrated samples, and of a
    /// sample's depth from the pixel's that reads it, relative to the depth.
    pub depth_tolerance: f64,
    /// Pixels nearer than this (pixels) to the image of a point or spot light in front of the
    /// camera integrate their own rays, and the lines start there: the glow's `1 / distance`
    /// is steeper than the samples' spacing follows. The lattice lists `2 coarse` (8 at the
    /// interactive preset) for a point light.
    pub near: f64,
}

impl EpipolarSettings {
    /// Yusov 2013's sample as kept in DiligentFX's `EpipolarLightScattering` defaults: 512
    /// lines of at most 256 samples (one a pixel on shorter lines), integrated every 16
    /// samples first.
    pub fn yusov(tolerance: f64, depth_tolerance: f64) -> EpipolarSettings {
        EpipolarSettings { slices: 512, samples: 256, initial_step: 16, tolerance, depth_tolerance, near: 8.0 }
    }

    /// Yusov's "high quality": (W + H) / 2 lines of max(W, H) / 2 samples.
    pub fn yusov_high(size: (usize, usize), tolerance: f64, depth_tolerance: f64) -> EpipolarSettings {
        EpipolarSettings {
            slices: (size.0 + size.1) / 2,
            samples: size.0.max(size.1) / 2,
            initial_step: 16,
            tolerance,
            depth_tolerance,
            near: 8.0,
        }
    }
}

/// The image point (pixels) of a light: a point or spot light's position, or for a
/// directional light the direction it comes from; behind the camera, the point where the line
/// from the eye through the light meets the image plane (the lines then converge on it).
pub fn light_image(camera: &Camera, light: &Light) -> DVec2 {
    let frame = camera.frame();
    let v = match light {
        Light::Point { position, .. } | Light::Spot { position, .. } => *position - camera.position,
        Light::Directional { frame: f, .. } => -f.forward,
    };
    let mut z = v.dot(frame.forward);
    let floor = 1e-9 * v.length().max(1e-300);
    if z.abs() < floor {
        z = floor.copysign(z);
    }
    let (w, h, t) = (camera.width as f64, camera.height as f64, camera.tan_half_fov());
    let ndc = DVec2::new(v.dot(frame.right) / (z * t * w / h), v.dot(frame.up) / (z * t));
    DVec2::new((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h)
}

/// Whether `light` is a point or spot light in front of the camera: one whose image holds a
/// glow (a directional light's phase peak is smooth; the image of a light behind the camera
/// is where the lines converge, with no light there).
pub fn glows_in_view(camera: &Camera, light: &Light) -> bool {
    match light {
        Light::Point { position, .. } | Light::Spot { position, .. } => {
            (*position - camera.position).dot(camera.frame().forward) > 0.0
        }
        Light::Directional { .. } => false,
    }
}

/// The screen `[0, w] x [0, h]` (pixels) and its border, walked clockwise from the top left.
#[derive(Debug, Clone, Copy)]
struct Screen {
    w: f64,
    h: f64,
}

impl Screen {
    fn perimeter(&self) -> f64 {
        2.0 * (self.w + self.h)
    }

    /// The border point at arc length `s` from the top-left corner.
    fn border_point(&self, s: f64) -> DVec2 {
        let (w, h) = (self.w, self.h);
        let s = s.rem_euclid(self.perimeter());
        if s < w {
            DVec2::new(s, 0.0)
        } else if s < w + h {
            DVec2::new(w, s - w)
        } else if s < 2.0 * w + h {
            DVec2::new(w - (s - w - h), h)
        } else {
            DVec2::new(0.0, h - (s - 2.0 * w - h))
        }
    }

    /// The arc length of a point on the border (the nearest edge's).
    fn border_arc(&self, p: DVec2) -> f64 {
        let (w, h) = (self.w, self.h);
        let d = [p.y.abs(), (p.x - w).abs(), (p.y - h).abs(), p.x.abs()];
        let edge = (0..4).min_by(|&a, &b| d[a].total_cmp(&d[b])).expect("four edges");
        match edge {
            0 => p.x.clamp(0.0, w),
            1 => w + p.y.clamp(0.0, h),
            2 => w + h + (w - p.x.clamp(0.0, w)),
            _ => 2.0 * w + h + (h - p.y.clamp(0.0, h)),
        }
    }

    /// The parameters `[λ_in, λ_out]` of the line `o + λ v` inside the screen, if it meets it.
    fn clip(&self, o: DVec2, v: DVec2) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (o, v, size) in [(o.x, v.x, self.w), (o.y, v.y, self.h)] {
            if v == 0.0 {
                if o < 0.0 || o > size {
                    return None;
                }
            } else {
                let (a, b) = ((0.0 - o) / v, (size - o) / v);
                lo = lo.max(a.min(b));
                hi = hi.min(a.max(b));
            }
        }
        (hi > lo).then_some((lo, hi))
    }
}

/// One epipolar line on the screen: its `samples` run evenly from `start` to `end`.
#[derive(Debug, Clone, Copy)]
struct Line {
    start: DVec2,
    end: DVec2,
    samples: usize,
}

/// The lines of `slices` from `e`, each starting at least `near` pixels from it, with at most
/// `samples` samples and about one a pixel (None: the line sees nothing of the screen).
fn lines(screen: Screen, e: DVec2, slices: usize, samples: usize, near: f64) -> Vec<Option<Line>> {
    (0..slices)
        .map(|k| {
            let b = screen.border_point((k as f64 + 0.5) * screen.perimeter() / slices as f64);
            let v = b - e;
            if v.length() < 1e-9 {
                return None;
            }
            let (lo, hi) = screen.clip(e, v)?;
            let from = lo.max(0.0).max(near / v.length());
            // The border point is this line's far end only if the line leaves the screen there.
            if (hi - 1.0).abs() > 1e-9 || hi <= from + 1e-9 {
                return None;
            }
            let start = e + from * v;
            let per_pixel = (b - start).length().ceil() as usize + 1;
            Some(Line { start, end: b, samples: per_pixel.clamp(2, samples.max(2)) })
        })
        .collect()
}

/// The samples of one line after refinement: depth, `L_s` (integrated or interpolated), and
/// how many were integrated.
struct Samples {
    depth: Vec<f64>,
    value: Vec<Rgb>,
    integrated: usize,
}

/// Step 2 on one line.
fn refine_line(field: &dyn Field, light: usize, line: Line, s: &EpipolarSettings) -> Samples {
    let m = line.samples;
    let at = |j: usize| line.start + (line.end - line.start) * (j as f64 / (m - 1) as f64);
    let seen: Vec<(Rgb, f64)> = (0..m).map(|j| field.seen(at(j).x, at(j).y)).collect();
    let depth: Vec<f64> = seen.iter().map(|p| p.1).collect();
    let mut value: Vec<Option<Rgb>> = vec![None; m];
    let mut integrated = 0;
    let mut integrate = |j: usize, value: &mut Vec<Option<Rgb>>| {
        if value[j].is_none() {
            let p = at(j);
            value[j] = Some(field.scattered(p.x, p.y, Some(light)));
            integrated += 1;
        }
    };
    let step = s.initial_step.max(1);
    let mut marks: Vec<usize> = (0..m).step_by(step).collect();
    if *marks.last().expect("a sample") != m - 1 {
        marks.push(m - 1);
    }
    for &j in &marks {
        integrate(j, &mut value);
    }
    // Segments still to look at, as a stack.
    let mut todo: Vec<(usize, usize)> = marks.windows(2).map(|w| (w[0], w[1])).collect();
    while let Some((a, b)) = todo.pop() {
        if b - a <= 1 {
            continue;
        }
        let (la, lb) = (value[a].expect("integrated"), value[b].expect("integrated"));
        let depth_bends = (a + 1..b).any(|j| {
            let lerp = depth[a] + (depth[b] - depth[a]) * ((j - a) as f64 / (b - a) as f64);
            (depth[j] - lerp).abs() > s.depth_tolerance * depth[j].abs()
        });
        let shown = largest(seen[a].0 + la.min(lb)).max(largest(seen[b].0 + la.min(lb)));
        let light_differs = largest((la - lb).abs()) > s.tolerance * shown;
        if depth_bends || light_differs {
            let c = (a + b) / 2;
            integrate(c, &mut value);
            todo.push((a, c));
            todo.push((c, b));
        }
    }
    // The samples between integrated ones, linearly.
    let mut out = vec![Rgb::ZERO; m];
    let mut last = 0;
    for j in 0..m {
        if let Some(v) = value[j] {
            out[j] = v;
            for i in last + 1..j {
                let w = (i - last) as f64 / (j - last) as f64;
                out[i] = out[last] * (1.0 - w) + v * w;
            }
            last = j;
        }
    }
    Samples { depth, value: out, integrated }
}

/// Epipolar lines for light `light`, whose image is `e` (pixels; [`light_image`]), over
/// `field`, with the per-pixel pass `seen` (its depths). Returns that light's `L_s` at
/// every pixel and the rays it integrated. `glows`: the light is a point or spot light in front
/// of the camera ([`glows_in_view`]), whose glow the pixels within [`EpipolarSettings::near`]
/// of its image integrate.
pub fn select(
    field: &dyn Field,
    seen: &Seen,
    light: usize,
    e: DVec2,
    glows: bool,
    s: &EpipolarSettings,
) -> Selection {
    let (w, h) = field.size();
    let screen = Screen { w: w as f64, h: h as f64 };
    let n = s.slices.max(4);
    let lines = lines(screen, e, n, s.samples, if glows { s.near } else { 0.0 });
    let depth = &seen.depth;
    let sampled: Vec<Option<Samples>> =
        lines.par_iter().map(|l| l.map(|l| refine_line(field, light, l, s))).collect();
    // Step 3: a pixel's value from the lines on either side, or None where no sample fits.
    let read = |p: usize| -> Option<Rgb> {
        let q = DVec2::new((p % w) as f64 + 0.5, (p / w) as f64 + 0.5);
        let v = q - e;
        if v.length() < 1e-9 {
            return None;
        }
        let (_, hi) = screen.clip(e, v)?;
        let u = screen.border_arc(e + hi * v) * n as f64 / screen.perimeter() - 0.5;
        let k0 = u.floor();
        let wk = u - k0;
        let (mut sum, mut weight) = (Rgb::ZERO, 0.0);
        for (k, wk) in [(k0 as i64, 1.0 - wk), (k0 as i64 + 1, wk)] {
            let k = k.rem_euclid(n as i64) as usize;
            let (Some(line), Some(smp)) = (lines[k], sampled[k].as_ref()) else { continue };
            let (rs, re) = ((line.start - e).length(), (line.end - e).length());
            let r = v.length();
            // A line that does not reach the pixel's distance (it starts past it, near the
            // light, or leaves the screen before it, near a corner) has nothing to give it.
            if r < rs - 1e-9 || r > re + 1e-9 {
                continue;
            }
            let m = line.samples;
            let jf = ((r - rs) / (re - rs).max(1e-300)).clamp(0.0, 1.0) * (m - 1) as f64;
            // With no `near` disc, the sample on the image of a light in view passes through
            // the light: the pixels before the next one integrate their own rays.
            if glows && rs < 1e-9 && jf < 1.0 {
                return None;
            }
            let j0 = (jf.floor() as usize).min(m - 2);
            let wj = jf - j0 as f64;
            for (j, wj) in [(j0, 1.0 - wj), (j0 + 1, wj)] {
                let fits = (smp.depth[j] - depth[p]).abs() <= s.depth_tolerance * depth[p].abs();
                if fits && wk * wj > 0.0 {
                    sum += smp.value[j] * (wk * wj);
                    weight += wk * wj;
                }
            }
        }
        (weight > 0.0).then(|| sum / weight)
    };
    let read: Vec<Option<Rgb>> = (0..w * h).into_par_iter().map(read).collect();
    let missing: Vec<usize> = (0..w * h).filter(|&p| read[p].is_none()).collect();
    let mut scattered: Vec<Rgb> = read.iter().map(|v| v.unwrap_or(Rgb::ZERO)).collect();
    integrate_pixels(field, &missing, Some(light), &mut scattered);
    let on_lines: usize = sampled.iter().flatten().map(|s| s.integrated).sum();
    Selection { scattered, rays: on_lines + missing.len(), pixels_integrated: missing.len() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ray_selection::tests::{smooth, worst, Disc, Wedge};

    #[test]
    fn the_border_round_trips() {
        let screen = Screen { w: 40.0, h: 30.0 };
        for k in 0..140 {
            let s = k as f64;
            let back = screen.border_arc(screen.border_point(s));
            assert!((back - s).abs() < 1e-9, "{s} -> {back}");
        }
    }

    #[test]
    fn lines_cover_the_screen_from_inside_and_outside() {
        let screen = Screen { w: 40.0, h: 30.0 };
        for e in [DVec2::new(13.0, 11.0), DVec2::new(-25.0, 12.0), DVec2::new(70.0, -40.0)] {
            let inside = (0.0..=40.0).contains(&e.x) && (0.0..=30.0).contains(&e.y);
            for near in [0.0, 5.0] {
                let l = lines(screen, e, 64, 1000, near);
                for line in l.iter().flatten() {
                    for p in [line.start, line.end] {
                        assert!(p.x > -1e-9 && p.x < 40.0 + 1e-9 && p.y > -1e-9 && p.y < 30.0 + 1e-9, "{p}");
                    }
                    // About a sample a pixel: no more than the line's length in pixels, plus 2.
                    assert!(line.samples as f64 <= (line.end - line.start).length() + 2.0, "{} samples", line.samples);
                    if inside {
                        assert!(((line.start - e).length() - near).abs() < 1e-9, "a line starts {near} px from an epipole inside");
                    }
                }
                let kept = l.iter().flatten().count();
                if inside {
                    assert_eq!(kept, 64);
                } else {
                    // From outside, the lines whose border point faces the light are dropped.
                    assert!(kept > 8 && kept < 64, "{kept} of 64 lines");
                }
            }
        }
    }

    #[test]
    fn a_light_in_view_is_at_its_pixel() {
        let camera = Camera {
            position: glam::DVec3::ZERO,
            look_at: glam::DVec3::new(0.0, 0.0, -1.0),
            up: glam::DVec3::Y,
            fov_y_deg: 60.0,
            width: 80,
            height: 60,
        };
        let frame = camera.frame();
        let d = camera.direction_at(&frame, 17.25, 41.5);
        let light = Light::Point { position: d * 3.7, intensity: Rgb::ONE, shadows: true };
        let e = light_image(&camera, &light);
        assert!((e - DVec2::new(17.25, 41.5)).length() < 1e-9, "{e}");
    }

    /// The smooth wedge's error bound at Yusov's settings: its first samples are 16 apart, one
    /// a pixel, and a segment whose ends differ by less than the tolerance is not refined
    /// (the difference criterion), so linear interpolation over 16 pixels of its `y^2 / 20 000`
    /// errs by up to `16^2 / 8 * 1e-4 = 3.2e-3`; the lines' spacing adds some 1e-5.
    const SMOOTH_BOUND: f64 = 3.3e-3;


    #[test]
    fn shafts_along_the_lines_take_few_rays() {
        // Light in a wedge from the epipole: its edges run along the lines, so with a line every
        // two border pixels only the pixels within a line's spacing of an edge are off by more than
        // the smooth part's interpolation (its values are about 1: an edge blurred is off by
        // up to that).
        let field = Wedge { width: 64, height: 48, apex: (30.0, 20.0), half_angle: 0.3 };
        let seen = Seen::of(&field);
        let s = EpipolarSettings { slices: 112, samples: 32, initial_step: 8, tolerance: 0.01, depth_tolerance: 0.01, near: 0.0 };
        let sel = select(&field, &seen, 0, DVec2::new(30.0, 20.0), false, &s);
        let truth = field.truth();
        let far_off = (0..64 * 48)
            .filter(|&p| largest((sel.scattered[p] - truth[p]).abs()) > 1e-2)
            .map(|p| field.distance_to_edge((p % 64) as f64 + 0.5, (p / 64) as f64 + 0.5))
            .fold(0.0, f64::max);
        assert!(far_off < 2.0, "a pixel {far_off} px from the wedge's edges is off");
        assert!(sel.rays < 64 * 48 / 2, "{} rays", sel.rays);
    }

    #[test]
    fn a_smooth_field_reads_the_lines() {
        let field = smooth();
        let seen = Seen::of(&field);
        let s = EpipolarSettings::yusov(0.01, 0.01);
        let sel = select(&field, &seen, 0, DVec2::new(30.0, 20.0), false, &s);
        assert_eq!(sel.pixels_integrated, 0);
        assert!(worst(&sel, &field.truth()) < SMOOTH_BOUND, "{}", worst(&sel, &field.truth()));
    }

    #[test]
    fn no_sample_is_read_across_a_silhouette() {
        // L_s jumps by about 1 at the rim (2 + x / 40 inside, 1 + y / 60 outside), so a sample
        // read across it is off by some 0.3 or more. A pixel whose other samples lie across the
        // rim reads the same side's nearest, up to a line's spacing (1 px at the border here)
        // and a sample's (about 1 px) away: off by at most 2 px times the gradient, 1 / 40 a
        // pixel, 0.05.
        let field = Disc { width: 48, height: 40, centre: (20.3, 17.6), radius: 9.0, square: false };
        let seen = Seen::of(&field);
        for e in [DVec2::new(5.0, 6.0), DVec2::new(-30.0, 20.0), DVec2::new(60.0, 70.0)] {
            let s = EpipolarSettings { slices: 176, samples: 48, initial_step: 8, tolerance: 0.01, depth_tolerance: 0.01, near: 0.0 };
            let sel = select(&field, &seen, 0, e, false, &s);
            assert!(worst(&sel, &field.truth()) < 0.05, "epipole {e}: {}", worst(&sel, &field.truth()));
        }
    }

    #[test]
    fn a_smooth_field_from_an_epipole_off_the_screen() {
        // The lines converge on (or spread from) a point off the screen, as a sun low in the
        // sky or behind the camera makes them.
        let field = smooth();
        let seen = Seen::of(&field);
        for e in [DVec2::new(-40.0, 24.0), DVec2::new(90.0, -300.0)] {
            let sel = select(&field, &seen, 0, e, false, &EpipolarSettings::yusov(0.01, 0.01));
            assert!(worst(&sel, &field.truth()) < SMOOTH_BOUND, "epipole {e}: {}", worst(&sel, &field.truth()));
        }
    }

    #[test]
    fn the_glow_disc_integrates_its_pixels() {
        // Around the image of a light in view the pixels within `near` integrate their own rays
        // and the lines start there; with no glow, nothing near the image is integrated.
        let field = smooth();
        let seen = Seen::of(&field);
        let s = EpipolarSettings { near: 6.0, ..EpipolarSettings::yusov(0.01, 0.01) };
        let e = DVec2::new(30.0, 20.0);
        let disc = (0..64 * 48)
            .filter(|&p| (DVec2::new((p % 64) as f64 + 0.5, (p / 64) as f64 + 0.5) - e).length() < 6.0 - 1e-9)
            .count();
        let glowing = select(&field, &seen, 0, e, true, &s);
        assert!(glowing.pixels_integrated >= disc, "{} integrated, {disc} in the disc", glowing.pixels_integrated);
        assert!(glowing.pixels_integrated < disc + 30, "{} integrated, {disc} in the disc", glowing.pixels_integrated);
        assert_eq!(select(&field, &seen, 0, e, false, &s).pixels_integrated, 0);
        assert!(worst(&glowing, &field.truth()) < SMOOTH_BOUND);
    }
}
