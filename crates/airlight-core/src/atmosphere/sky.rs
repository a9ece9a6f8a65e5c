//! The CPU reference for the atmosphere: single scattering along a view ray.
//!
//! For a view ray `x(t) = o + t d` through the shell (`[t0, t1]`, ending on the ground or at
//! the top), `s` towards the sun, and the phase angle's cosine taken between the sun's
//! direction of travel `-s` and the direction towards the viewer `-d`, i.e. `cos = s·d`:
//!
//! ```text
//! L = ∫_{t0}^{t1} T(o, x) Σ_i β_i(h) p_i(cos) T_sun(x) E dt
//!     + T(o, x_g) (albedo/π) E T_sun(x_g) max(0, n·s)        when the ray ends on the ground
//!     + T(o, ∞) L_disc                                       when it sees the sun's disc
//! ```
//!
//! `T(o, x) = exp(-∫ σ_t)` along the view ray, `T_sun(x)` the transmittance from x to the sun (0
//! in the planet's shadow), `E` the sun's irradiance at the top. The outer integral is globally
//! adaptive Gauss-Kronrod to a relative tolerance over pieces cut at the ray's lowest point,
//! the ozone tent's corners and the planet's shadow boundary; the inner optical depths are
//! adaptive too (1e-7). Single scattering only: no light scattered more than once.
//!
//! Uses: `atmosphere`, `atmosphere::multiple`, `quadrature`; used by: `atmosphere`, `reference`,
//! `reference::pixel`.

use super::multiple::MultipleScattering;
use super::{Atmosphere, Sun};
use crate::quadrature::{integrate_sum, Tolerance};
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::FRAC_1_PI;

/// The radiance reaching `o` along the unit direction `d`, and whether the quadrature met
/// `tolerance` (relative).
///
/// With `ms` (the scene's `multiple_scattering`), the view ray also gains
/// `∫ T(o, x) σ_s(x) Ψ_ms(h, μ_s) E dt` from the table of `multiple`.
pub fn radiance(
    atm: &Atmosphere,
    sun: &Sun,
    ms: Option<&MultipleScattering>,
    o: DVec3,
    d: DVec3,
    tolerance: f64,
) -> (Rgb, bool) {
    let s = sun.direction;
    let Some((t0, t1)) = atm.shell_interval(o, d) else {
        // Outside the air, looking past it: only the sun's disc (space is black).
        let disc = if d.dot(s) >= sun.angular_radius.cos() { sun.disc_radiance() } else { Rgb::ZERO };
        return (disc, true);
    };
    let ground = atm.ground_hit(o, d);
    let tau_all = atm.optical_depth(o, d, t0, t1);

    // The surface term: ground or sun's disc, attenuated along the whole view ray.
    let known = match ground {
        Some(tg) => {
            let x = o + tg * d;
            let n = (x - atm.center()).normalize();
            let cos = n.dot(s);
            if cos > 0.0 {
                // The sun ray starts 1 cm up, clear of the ground sphere's rounding.
                let sun_t = atm.transmittance_to_sun(x + 0.01 * n, s);
                atm.ground_albedo * FRAC_1_PI * sun.irradiance * sun_t * cos * (-tau_all).exp()
            } else {
                Rgb::ZERO
            }
        }
        None if d.dot(s) >= sun.angular_radius.cos() => sun.disc_radiance() * (-tau_all).exp(),
        None => Rgb::ZERO,
    };

    let (value, converged) = in_scattering(atm, sun, ms, o, d, (t0, t1), known, tolerance);
    (known + value, converged)
}

/// The air's in-scattered radiance over `[t0, t1]` of the ray, with `T(o, x)` from `t0` (the
/// entry of the air), to `tolerance` relative to `known` + itself.
#[allow(clippy::too_many_arguments)]
fn in_scattering(
    atm: &Atmosphere,
    sun: &Sun,
    ms: Option<&MultipleScattering>,
    o: DVec3,
    d: DVec3,
    (t0, t1): (f64, f64),
    known: Rgb,
    tolerance: f64,
) -> (Rgb, bool) {
    let s = sun.direction;
    let mut cuts = atm.cuts(o, d, t0, t1);
    cuts.extend(atm.shadow_crossings(o, d, s).into_iter().filter(|t| *t > t0 && *t < t1));
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let pieces: Vec<(usize, f64, f64)> = cuts.windows(2).map(|w| (0, w[0], w[1])).collect();
    let cos = s.dot(d);
    let mut f = |_: usize, t: f64| {
        let x = o + t * d;
        let h = atm.altitude(x);
        let sun_t = atm.transmittance_to_sun(x, s);
        let multiple = ms.map(|m| {
            let mu_s = (x - atm.center()).normalize().dot(s);
            (atm.rayleigh.scattering * atm.rayleigh_density(h) + atm.mie.scattering * atm.mie_density(h))
                * m.psi(h, mu_s)
        });
        if sun_t == Rgb::ZERO && multiple.is_none() {
            return Rgb::ZERO;
        }
        let view_t = (-atm.optical_depth(o, d, t0, t)).exp();
        view_t * (atm.scattering_phase(h, cos) * sun_t + multiple.unwrap_or(Rgb::ZERO)) * sun.irradiance
    };
    let tol = Tolerance { relative: tolerance, absolute: 1e-12, max_intervals: 4000 };
    let r = integrate_sum(&mut f, &pieces, &tol, known);
    (r.value, r.converged)
}

/// Aerial perspective: the air between `o` and the point `o + t_end d` of a scene's surface,
/// as (its in-scattered radiance, its transmittance); `surface` is what the point sends back,
/// for the tolerance.
pub fn segment(
    atm: &Atmosphere,
    sun: &Sun,
    ms: Option<&MultipleScattering>,
    o: DVec3,
    d: DVec3,
    t_end: f64,
    surface: Rgb,
    tolerance: f64,
) -> (Rgb, Rgb) {
    let Some((t0, t1)) = atm.shell_interval(o, d) else { return (Rgb::ZERO, Rgb::ONE) };
    let t1 = t1.min(t_end);
    if t1 <= t0 {
        return (Rgb::ZERO, Rgb::ONE);
    }
    let tr = (-atm.optical_depth(o, d, t0, t1)).exp();
    let (value, _) = in_scattering(atm, sun, ms, o, d, (t0, t1), surface * tr, tolerance);
    (value, tr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;

    /// The zenith seen from the ground with the sun at 30°: the adaptive answer against brute
    /// force (Gauss-Legendre, 4000 panels, with the view transmittance accumulated panel by
    /// panel, itself from 16 sub-panels each).
    #[test]
    fn zenith_radiance_against_brute_force() {
        let atm = Atmosphere::earth();
        let sun = Atmosphere::earth_sun(Sun::direction_from(30.0, 0.0));
        let o = DVec3::new(0.0, 1.0, 0.0);
        let d = DVec3::Y;
        let (l, ok) = radiance(&atm, &sun, None, o, d, 1e-6);
        assert!(ok);
        let (t0, t1) = atm.shell_interval(o, d).unwrap();
        let cos = sun.direction.dot(d);
        for c in 0..3 {
            let n = 4000;
            let h = (t1 - t0) / n as f64;
            let mut tau = 0.0;
            let mut sum = 0.0;
            for i in 0..n {
                let (a, b) = (t0 + i as f64 * h, t0 + (i + 1) as f64 * h);
                let tau_at = |t: f64| tau + gauss_legendre(|u| atm.extinction(atm.altitude(o + u * d))[c], a, t, 1);
                sum += gauss_legendre(
                    |t| {
                        let x = o + t * d;
                        (-tau_at(t)).exp()
                            * atm.scattering_phase(atm.altitude(x), cos)[c]
                            * atm.transmittance_to_sun(x, sun.direction)[c]
                            * sun.irradiance[c]
                    },
                    a,
                    b,
                    1,
                );
                tau += gauss_legendre(|u| atm.extinction(atm.altitude(o + u * d))[c], a, b, 16);
            }
            assert!((l[c] - sum).abs() / sum < 1e-4, "channel {c}: {} vs {sum}", l[c]);
        }
        // A blue sky: Rayleigh makes blue brightest at the zenith.
        assert!(l.z > l.y && l.y > l.x, "{l}");
    }

    #[test]
    fn sun_disc_ground_and_space() {
        let atm = Atmosphere::earth();
        let sun = Atmosphere::earth_sun(Sun::direction_from(20.0, 0.0));
        let o = DVec3::new(0.0, 2.0, 0.0);
        // Looking at the sun: the attenuated disc dominates.
        let (disc, _) = radiance(&atm, &sun, None, o, sun.direction, 1e-4);
        assert!(disc.min_element() > 1e3, "{disc}");
        // Looking down: the lit ground, albedo/π E T cos θ, attenuated, plus a little air.
        let (ground, _) = radiance(&atm, &sun, None, o, DVec3::NEG_Y, 1e-4);
        let bare = atm.ground_albedo
            * FRAC_1_PI
            * sun.irradiance
            * atm.transmittance_to_sun(DVec3::ZERO, sun.direction)
            * 20f64.to_radians().sin();
        assert!(((ground - bare) / bare).abs().max_element() < 1e-3, "{ground} vs {bare}");
        // From deep space, looking away from the planet and the sun: black.
        let far = DVec3::new(0.0, 12_000_000.0, 0.0);
        let (space, _) = radiance(&atm, &sun, None, far, DVec3::Y, 1e-4);
        assert_eq!(space, Rgb::ZERO);
        // From deep space, looking at the lit limb: the air glows.
        let limb_point = atm.center() + DVec3::new(0.0, 0.0, -(atm.bottom_radius + 20_000.0));
        let limb_dir = (limb_point - far).normalize();
        let (limb, ok) = radiance(&atm, &sun, None, far, limb_dir, 1e-4);
        assert!(ok && limb.max_element() > 0.0);
    }
}
