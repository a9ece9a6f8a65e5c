//! The radiance along one ray: the surface (or background) term and the in-scattering
//! integrals of every light.
//!
//! Uses: `atmosphere::sky`, `light`, `quadrature`, `reference`; used by: `reference`.

use super::Reference;
use crate::light::{ortho_map_coords, Light};
use crate::quadrature::integrate_sum;
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::{FRAC_1_PI, FRAC_PI_2};

/// Closest distance (m) a view ray is taken to pass from a point or spot light; a ray through
/// the light itself would see an infinite peak.
pub const MIN_LIGHT_DISTANCE: f64 = 1e-6;

/// Offset (m, relative to the scene size) of shadow-ray origins off a surface.
const SURFACE_EPSILON: f64 = 1e-7;

/// Radiance along one ray and how its quadrature went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRadiance {
    /// W/(m^2 sr), per channel: `scattered` plus the attenuated surface or background.
    pub radiance: Rgb,
    /// The in-scattered part alone (W/(m^2 sr)).
    pub scattered: Rgb,
    pub converged: bool,
    pub intervals: usize,
}

/// How the pieces of one light are parametrised.
#[derive(Debug, Clone, Copy)]
enum Param {
    /// Point or spot light: `t = t_f + v tan θ`; pieces are in θ.
    Angle { t_f: f64, v: f64 },
    /// Directional light: pieces are in t.
    Distance,
}

impl Reference<'_> {
    /// Radiance reaching `o` along the unit direction `d` (the ray `o + t d`, t >= 0).
    pub fn radiance(&self, o: DVec3, d: DVec3) -> PixelRadiance {
        let scene = self.scene;
        let medium = &scene.medium;
        let (known, t_end) = self.seen(o, d);

        let sigma_s = medium.sigma_s();
        let Some((t0, t1)) = medium.ray_interval(o, d) else {
            return PixelRadiance { radiance: known, scattered: Rgb::ZERO, converged: true, intervals: 0 };
        };
        let t1 = t1.min(t_end);
        if sigma_s.max_element() == 0.0 || t1 <= t0 {
            return PixelRadiance { radiance: known, scattered: Rgb::ZERO, converged: true, intervals: 0 };
        }

        // The pieces of every light, and how each light is parametrised.
        let mut pieces: Vec<(usize, f64, f64)> = Vec::new();
        let mut params: Vec<Param> = Vec::with_capacity(scene.lights.len());
        let mut lit = Vec::new();
        for (k, light) in scene.lights.iter().enumerate() {
            self.volumes[k].lit_intervals(o, d, t0, t1, &mut lit);
            let param = match light {
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    let t_f = (*position - o).dot(d);
                    let v = (*position - o - t_f * d).length().max(MIN_LIGHT_DISTANCE);
                    Param::Angle { t_f, v }
                }
                Light::Directional { .. } => Param::Distance,
            };
            params.push(param);
            let cuts = kinks(light, o, d);
            for &(a, b) in &lit {
                // An unbounded ray lit by a directional light: the integrand falls as
                // e^{-σ_t t}; past 40/σ_t (e^{-40} < 1e-17) nothing is left.
                let b = match param {
                    Param::Distance if b.is_infinite() => a + 40.0 / medium.sigma_t.min_element(),
                    _ => b,
                };
                let mut knots = vec![a];
                knots.extend(cuts.iter().copied().filter(|&c| c > a && c < b));
                knots.push(b);
                for w in knots.windows(2) {
                    // Any point inside the piece tells whether the light is dark on all of it.
                    let inner = if w[1].is_finite() { 0.5 * (w[0] + w[1]) } else { w[0] + 1.0 + w[0].abs() };
                    if light.dark_between_kinks(o + inner * d) {
                        continue;
                    }
                    let (ua, ub) = match param {
                        Param::Angle { t_f, v } => (angle(w[0], t_f, v), angle(w[1], t_f, v)),
                        Param::Distance => (w[0], w[1]),
                    };
                    if ub > ua {
                        let n = self.refine.max(1);
                        for i in 0..n {
                            let lo = ua + (ub - ua) * i as f64 / n as f64;
                            let hi = if i + 1 == n { ub } else { ua + (ub - ua) * (i + 1) as f64 / n as f64 };
                            pieces.push((k, lo, hi));
                        }
                    }
                }
            }
        }

        let phase = medium.phase;
        let mut integrand = |k: usize, u: f64| -> Rgb {
            let light = &scene.lights[k];
            match (light, params[k]) {
                (Light::Point { position, .. } | Light::Spot { position, .. }, Param::Angle { t_f, v }) => {
                    // t = t_f + v tan θ; the integrand in θ is σ_s p I e^{-σ_t (t_med + s_med)} / v.
                    let t = t_f + v * u.tan();
                    let x = o + t * d;
                    let to_x = x - *position;
                    let s = to_x.length();
                    if s == 0.0 {
                        return Rgb::ZERO;
                    }
                    let w = to_x / s;
                    let emitted = light.emitted(w, x);
                    if emitted == Rgb::ZERO {
                        return Rgb::ZERO;
                    }
                    let s_med = if medium.bounds.is_some() { medium.length_inside(*position, x) } else { s };
                    let atten = medium.transmittance((t - t0) + s_med);
                    sigma_s * phase.eval(-w.dot(d)) * emitted * atten / v
                }
                (Light::Directional { frame, .. }, _) => {
                    let x = o + u * d;
                    let emitted = light.emitted(frame.forward, x);
                    if emitted == Rgb::ZERO {
                        return Rgb::ZERO;
                    }
                    let atten = medium.transmittance((u - t0) + medium.directional_path_inside(x, frame.forward));
                    sigma_s * phase.eval(-frame.forward.dot(d)) * emitted * atten
                }
                _ => unreachable!("a light's parametrisation follows its type"),
            }
        };
        let r = integrate_sum(&mut integrand, &pieces, &self.tolerance, known);
        PixelRadiance { radiance: known + r.value, scattered: r.value, converged: r.converged, intervals: r.intervals }
    }

    /// What the ray `o + t d` shows behind the medium, without the in-scattering: the surface it
    /// hits first (lit, and attenuated along the ray) or the background, and the distance `t` to
    /// that surface (∞ where none). `L_0` of method.md, a view ray's part that every renderer
    /// shades per pixel.
    pub fn seen(&self, o: DVec3, d: DVec3) -> (Rgb, f64) {
        let scene = self.scene;
        let medium = &scene.medium;
        let hit = self.geometry.closest_hit(o, d, 0.0, f64::INFINITY);
        let t_end = hit.map_or(f64::INFINITY, |h| h.t);
        let known = match hit {
            Some(h) => {
                let x = o + h.t * d;
                let surface = self.surface_radiance(x, d, h.normal, h.primitive);
                let mut l = surface * medium.transmittance(medium.length_inside(o, x));
                // Aerial perspective (an option of atmosphere scenes): the air before the
                // surface scatters the sun into the ray and dims what lies behind.
                if let (Some(atm), Some(sun)) = (&scene.atmosphere, &scene.sun) {
                    if atm.aerial_perspective {
                        let (air, tr) = crate::atmosphere::sky::segment(
                            atm,
                            sun,
                            self.multiple.as_ref(),
                            o,
                            d,
                            h.t,
                            l,
                            self.tolerance.relative,
                        );
                        l = l * tr + air;
                    }
                }
                l
            }
            None => {
                let inside = medium.ray_interval(o, d).map_or(0.0, |(a, b)| b - a);
                // exp(-σ ∞) is 0 for σ > 0 and 1 for σ = 0, channel by channel.
                let tr = |sigma: f64| if sigma == 0.0 { 1.0 } else { (-sigma * inside).exp() };
                let s = medium.sigma_t;
                self.background(o, d) * Rgb::new(tr(s.x), tr(s.y), tr(s.z))
            }
        };
        (known, t_end)
    }

    /// What a ray that leaves the scene sees: the sky of the scene's atmosphere (its single
    /// scattering, the planet's ground and the sun's disc), or the uniform background.
    pub fn background(&self, o: DVec3, d: DVec3) -> Rgb {
        match (&self.scene.atmosphere, &self.scene.sun) {
            (Some(atm), Some(sun)) => {
                crate::atmosphere::sky::radiance(atm, sun, self.multiple.as_ref(), o, d, self.tolerance.relative).0
            }
            _ => self.scene.background,
        }
    }

    /// Lambertian radiance leaving the surface point `x` towards `-d`:
    /// `albedo/π Σ_lights E_l(x) V(x) max(0, n·l)` plus emission, with `n` facing the viewer
    /// (two-sided) or the geometric normal only (one-sided quads, whose back is black).
    fn surface_radiance(&self, x: DVec3, d: DVec3, normal: DVec3, primitive: usize) -> Rgb {
        let prim = &self.geometry.primitives[primitive];
        let object = &self.scene.objects[prim.object];
        let facing = normal.dot(-d) >= 0.0;
        if prim.one_sided && !facing {
            return Rgb::ZERO;
        }
        let n = if facing { normal } else { -normal };
        let medium = &self.scene.medium;
        let eps = SURFACE_EPSILON * (1.0 + self.geometry.bounds.diagonal().min(1e6));
        let origin = x + n * eps;
        let mut irradiance = Rgb::ZERO;
        for light in &self.scene.lights {
            let shadowed = light.casts_shadows();
            match light {
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    // Distances from the surface point itself; only the shadow ray starts
                    // off the surface.
                    let to_light = *position - x;
                    let dist = to_light.length();
                    let l = to_light / dist;
                    let cos = n.dot(l);
                    if cos <= 0.0 || shadowed && self.geometry.occluded(origin, l, 0.0, dist - eps) {
                        continue;
                    }
                    let e =
                        light.emitted(-l, x) * medium.transmittance(medium.length_inside(*position, x)) / (dist * dist);
                    irradiance += e * cos;
                }
                Light::Directional { frame, .. } => {
                    let l = -frame.forward;
                    let cos = n.dot(l);
                    if cos <= 0.0 || shadowed && self.geometry.occluded(origin, l, 0.0, f64::INFINITY) {
                        continue;
                    }
                    irradiance += light.emitted(frame.forward, x)
                        * medium.transmittance(medium.directional_path_inside(x, frame.forward))
                        * cos;
                }
            }
        }
        object.albedo * FRAC_1_PI * irradiance + object.emission
    }
}

/// `θ = atan((t - t_f) / v)`, with `t = ∞` at π/2.
fn angle(t: f64, t_f: f64, v: f64) -> f64 {
    if t.is_infinite() {
        FRAC_PI_2
    } else {
        ((t - t_f) / v).atan()
    }
}

/// Ray parameters where a light's emission has a kink or a jump: the spot's outer cone and
/// the start of its edge (ray-cone intersections), the border of a directional light's map, and
/// the lines of texel centres of either light's map (where bilinear interpolation kinks), so
/// that every piece the quadrature sees is smooth.
fn kinks(light: &Light, o: DVec3, d: DVec3) -> Vec<f64> {
    let mut out = Vec::new();
    match light {
        Light::Spot { position, frame, cone, edge, .. } => {
            let w = o - *position;
            let a = frame.forward;
            let mut angles = vec![*cone];
            if *edge > 0.0 && *edge < *cone {
                angles.push(*cone - *edge);
            }
            for ang in angles {
                // ((w + t d)·a)² = cos² |w + t d|²: a quadratic in t (both nappes; extra roots
                // only add harmless cuts).
                let c2 = ang.cos().powi(2);
                let (da, wa) = (d.dot(a), w.dot(a));
                let qa = da * da - c2;
                let qb = 2.0 * (da * wa - c2 * d.dot(w));
                let qc = wa * wa - c2 * w.dot(w);
                if qa.abs() > 1e-15 {
                    let disc = qb * qb - 4.0 * qa * qc;
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        out.push((-qb - sq) / (2.0 * qa));
                        out.push((-qb + sq) / (2.0 * qa));
                    }
                } else if qb != 0.0 {
                    out.push(-qc / qb);
                }
            }
            // A bilinear light map has kinks on the lines through texel centres. Projected from
            // the light they are planes through it: column i, at x/tan(cone) = 2 s_i - 1, is
            // (x - L)·(right - (2 s_i - 1) tan(cone) forward) = 0; row j likewise with up and
            // 1 - 2 t_j. Cut where the ray crosses them inside the cone.
            if let Light::Spot { light_map: Some(map), .. } = light {
                let tc = cone.tan();
                let (tw, th) = (map.width, map.height);
                let cos_cone = cone.cos();
                let columns =
                    (0..tw).map(|i| frame.right - (2.0 * (i as f64 + 0.5) / tw as f64 - 1.0) * tc * frame.forward);
                let rows = (0..th).map(|j| frame.up - (1.0 - 2.0 * (j as f64 + 0.5) / th as f64) * tc * frame.forward);
                for n in columns.chain(rows) {
                    let b = d.dot(n);
                    if b != 0.0 {
                        let t = -w.dot(n) / b;
                        let x = w + t * d;
                        if x.dot(a) >= cos_cone * x.length() * (1.0 - 1e-12) {
                            out.push(t);
                        }
                    }
                }
            }
        }
        Light::Directional { frame, light_map: Some(m), .. } => {
            // The border, (x - c)·right = ±w/2 and (x - c)·up = ±h/2, and every line of texel
            // centres, (x - c)·right = (s_i - 1/2) w and (x - c)·up = (1/2 - t_j) h.
            let (tw, th) = (m.texture.width, m.texture.height);
            let columns = (0..tw).map(|i| ((i as f64 + 0.5) / tw as f64 - 0.5) * m.size[0]);
            let rows = (0..th).map(|j| (0.5 - (j as f64 + 0.5) / th as f64) * m.size[1]);
            let border = [
                (frame.right, 0.5 * m.size[0]),
                (frame.right, -0.5 * m.size[0]),
                (frame.up, 0.5 * m.size[1]),
                (frame.up, -0.5 * m.size[1]),
            ];
            let planes = border.into_iter().chain(columns.map(|c| (frame.right, c))).chain(rows.map(|r| (frame.up, r)));
            for (axis, offset) in planes {
                let (a, b) = ((o - m.center).dot(axis), d.dot(axis));
                if b != 0.0 {
                    let t = (offset - a) / b;
                    let (s, tt) = ortho_map_coords(frame, m, o + t * d);
                    if (-1e-9..=1.0 + 1e-9).contains(&s) && (-1e-9..=1.0 + 1e-9).contains(&tt) {
                        out.push(t);
                    }
                }
            }
        }
        _ => {}
    }
    out.retain(|t| t.is_finite());
    out.sort_by(f64::total_cmp);
    out
}
