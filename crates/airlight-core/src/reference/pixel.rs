//! The radiance along one ray: the surface (or background) term and the in-scattering
//! integrals of every light.

use super::Reference;
use crate::light::{ortho_map_coords, spot_map_coords, Light};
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
    /// W/(m^2 sr), per channel.
    pub radiance: Rgb,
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
        let hit = self.geometry.closest_hit(o, d, 0.0, f64::INFINITY);
        let t_end = hit.map_or(f64::INFINITY, |h| h.t);

        // Surface or background, attenuated along the view ray.
        let known = match hit {
            Some(h) => {
                let x = o + h.t * d;
                self.surface_radiance(x, d, h.normal, h.primitive) * medium.transmittance(medium.length_inside(o, x))
            }
            None => {
                let inside = medium.ray_interval(o, d).map_or(0.0, |(a, b)| b - a);
                // exp(-σ ∞) is 0 for σ > 0 and 1 for σ = 0, channel by channel.
                let tr = |sigma: f64| if sigma == 0.0 { 1.0 } else { (-sigma * inside).exp() };
                let s = medium.sigma_t;
                scene.background * Rgb::new(tr(s.x), tr(s.y), tr(s.z))
            }
        };

        let sigma_s = medium.sigma_s();
        let Some((t0, t1)) = medium.ray_interval(o, d) else {
            return PixelRadiance { radiance: known, converged: true, intervals: 0 };
        };
        let t1 = t1.min(t_end);
        if sigma_s.max_element() == 0.0 || t1 <= t0 {
            return PixelRadiance { radiance: known, converged: true, intervals: 0 };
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
                    let (ua, ub) = match param {
                        Param::Angle { t_f, v } => (angle(w[0], t_f, v), angle(w[1], t_f, v)),
                        Param::Distance => (w[0], w[1]),
                    };
                    if ub <= ua {
                        continue;
                    }
                    let n = self.map_pieces(light, param, o, d, ua, ub);
                    for i in 0..n {
                        let lo = ua + (ub - ua) * i as f64 / n as f64;
                        let hi = ua + (ub - ua) * (i + 1) as f64 / n as f64;
                        pieces.push((k, lo, hi));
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
        PixelRadiance { radiance: known + r.value, converged: r.converged, intervals: r.intervals }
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
            match light {
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    // Distances from the surface point itself; only the shadow ray starts
                    // off the surface.
                    let to_light = *position - x;
                    let dist = to_light.length();
                    let l = to_light / dist;
                    let cos = n.dot(l);
                    if cos <= 0.0 || self.geometry.occluded(origin, l, 0.0, dist - eps) {
                        continue;
                    }
                    let e = light.emitted(-l, x) * medium.transmittance(medium.length_inside(*position, x)) / (dist * dist);
                    irradiance += e * cos;
                }
                Light::Directional { frame, .. } => {
                    let l = -frame.forward;
                    let cos = n.dot(l);
                    if cos <= 0.0 || self.geometry.occluded(origin, l, 0.0, f64::INFINITY) {
                        continue;
                    }
                    irradiance += light.emitted(frame.forward, x) * medium.transmittance(medium.directional_path_inside(x, frame.forward)) * cos;
                }
            }
        }
        object.albedo * FRAC_1_PI * irradiance + object.emission
    }

    /// How many equal pieces a piece `[ua, ub]` needs so that each spans at most about two
    /// texels of the light's map (1 without a map), judged from 17 points along it.
    fn map_pieces(&self, light: &Light, param: Param, o: DVec3, d: DVec3, ua: f64, ub: f64) -> usize {
        let res = light.map_resolution();
        if res == 0 {
            return 1;
        }
        let coords = |u: f64| -> Option<(f64, f64)> {
            match (light, param) {
                (Light::Spot { position, frame, cone, .. }, Param::Angle { t_f, v }) => {
                    let x = o + (t_f + v * u.tan()) * d;
                    spot_map_coords(frame, *cone, (x - *position).normalize())
                }
                (Light::Directional { frame, light_map: Some(m), .. }, _) => Some(ortho_map_coords(frame, m, o + u * d)),
                _ => None,
            }
        };
        let samples = 16;
        let mut texels = 0.0;
        let mut prev = coords(ua);
        for i in 1..=samples {
            let cur = coords(ua + (ub - ua) * i as f64 / samples as f64);
            if let (Some(p), Some(c)) = (prev, cur) {
                // Only the part inside the map matters.
                let inside = |q: (f64, f64)| (-0.1..=1.1).contains(&q.0) && (-0.1..=1.1).contains(&q.1);
                if inside(p) || inside(c) {
                    texels += ((c.0 - p.0).abs() + (c.1 - p.1).abs()) * res as f64;
                }
            }
            prev = cur;
        }
        ((texels / 2.0).ceil() as usize).clamp(1, 512)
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
/// the start of its edge (ray-cone intersections), and the border of a directional light's map.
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
        }
        Light::Directional { frame, light_map: Some(m), .. } => {
            // (x - c)·right = ±w/2 and (x - c)·up = ±h/2.
            for (axis, half) in [(frame.right, 0.5 * m.size[0]), (frame.up, 0.5 * m.size[1])] {
                let (a, b) = ((o - m.center).dot(axis), d.dot(axis));
                if b != 0.0 {
                    out.push((half - a) / b);
                    out.push((-half - a) / b);
                }
            }
        }
        _ => {}
    }
    out.retain(|t| t.is_finite());
    out.sort_by(f64::total_cmp);
    out
}
