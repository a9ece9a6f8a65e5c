//! Ray geometry in the atmosphere's shell, and optical depths along rays.
//!
//! Uses: `atmosphere`, `quadrature`; used by: `atmosphere`.

use super::Atmosphere;
use crate::quadrature::{integrate_sum, Tolerance};
use crate::Rgb;
use glam::DVec3;

/// Roots of `|o + t d - c|² = r²` for a unit `d`, in increasing order.
pub fn sphere_roots(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<(f64, f64)> {
    // t² + 2 t (d·p) + p·p - r² = 0 with p = o - c; the stable form of the roots.
    let p = o - c;
    let hb = d.dot(p);
    let cc = p.dot(p) - r * r;
    let disc = hb * hb - cc;
    if disc < 0.0 {
        return None;
    }
    let q = -hb - hb.signum() * disc.sqrt();
    let (a, b) = if q != 0.0 { (q, cc / q) } else { (0.0, 0.0) };
    Some((a.min(b), a.max(b)))
}

impl Atmosphere {
    /// The first `t > 0` where the ray meets the ground, if it does.
    pub fn ground_hit(&self, o: DVec3, d: DVec3) -> Option<f64> {
        let (a, b) = sphere_roots(o, d, self.center(), self.bottom_radius)?;
        if a > 0.0 {
            Some(a)
        } else if b > 0.0 && self.altitude(o) < 0.0 {
            Some(b)
        } else {
            None
        }
    }

    /// The part `[t0, t1]` of the ray (t >= 0) inside the top of the atmosphere and in front of
    /// the ground; None when it misses the air.
    pub fn shell_interval(&self, o: DVec3, d: DVec3) -> Option<(f64, f64)> {
        let (a, b) = sphere_roots(o, d, self.center(), self.top_radius)?;
        let t0 = a.max(0.0);
        let mut t1 = b;
        if let Some(g) = self.ground_hit(o, d) {
            t1 = t1.min(g);
        }
        (t1 > t0).then_some((t0, t1))
    }

    /// Where the ray's altitude has a feature worth a cut: its lowest point and the crossings
    /// of the ozone tent's corners, within `[t0, t1]`, sorted, ends included.
    pub fn cuts(&self, o: DVec3, d: DVec3, t0: f64, t1: f64) -> Vec<f64> {
        let c = self.center();
        let mut cuts = vec![t0, t1, (c - o).dot(d)];
        for h in self.kink_altitudes() {
            if let Some((a, b)) = sphere_roots(o, d, c, self.bottom_radius + h) {
                cuts.extend([a, b]);
            }
        }
        let mut cuts: Vec<f64> = cuts.into_iter().filter(|t| *t >= t0 && *t <= t1).collect();
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        cuts
    }

    /// Optical depth `∫_{t0}^{t1} σ_t(h(o + t d)) dt` (dimensionless, per channel), by globally
    /// adaptive Gauss-Kronrod over the pieces between [`Atmosphere::cuts`], to 1e-7 relative.
    pub fn optical_depth(&self, o: DVec3, d: DVec3, t0: f64, t1: f64) -> Rgb {
        if !(t1 > t0) {
            return Rgb::ZERO;
        }
        let cuts = self.cuts(o, d, t0, t1);
        let pieces: Vec<(usize, f64, f64)> = cuts.windows(2).map(|w| (0, w[0], w[1])).collect();
        let tol = Tolerance { relative: 1e-7, absolute: 1e-14, max_intervals: 2000 };
        integrate_sum(&mut |_, t| self.extinction(self.altitude(o + t * d)), &pieces, &tol, Rgb::ZERO).value
    }

    /// Transmittance from `x` to the sun along `s` (0 where the ground is in the way).
    pub fn transmittance_to_sun(&self, x: DVec3, s: DVec3) -> Rgb {
        if self.ground_hit(x, s).is_some() {
            return Rgb::ZERO;
        }
        match sphere_roots(x, s, self.center(), self.top_radius) {
            Some((_, b)) if b > 0.0 => (-self.optical_depth(x, s, 0.0, b)).exp(),
            _ => Rgb::ONE,
        }
    }

    /// Where the ray `o + t d` crosses the boundary of the planet's shadow for the sun along
    /// `s` (the cylinder of radius `bottom_radius` around the axis through the centre along `s`,
    /// on the side away from the sun): the sun's visibility jumps there.
    pub fn shadow_crossings(&self, o: DVec3, d: DVec3, s: DVec3) -> Vec<f64> {
        // |p|² - (p·s)² = R² with p = o - c + t d: a quadratic A t² + B t + C = 0.
        let p = o - self.center();
        let ds = d.dot(s);
        let a = 1.0 - ds * ds;
        let b = 2.0 * (p.dot(d) - p.dot(s) * ds);
        let c = p.dot(p) - p.dot(s).powi(2) - self.bottom_radius * self.bottom_radius;
        if a.abs() < 1e-15 {
            return Vec::new();
        }
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return Vec::new();
        }
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let mut roots = vec![q / a];
        if q != 0.0 {
            roots.push(c / q);
        }
        // Only the crossings on the night side bound the shadow.
        roots.into_iter().filter(|t| (p + *t * d).dot(s) < 0.0).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;

    /// Along a vertical ray from the ground to the top, each exponential profile integrates in
    /// closed form, `β H (1 - e^{-top/H})`, and the ozone tent to `β · half_width`.
    #[test]
    fn vertical_optical_depth_closed_form() {
        let a = Atmosphere::earth();
        let top = a.top_radius - a.bottom_radius;
        let exact = a.rayleigh.scattering * (a.rayleigh.scale_height * (1.0 - (-top / a.rayleigh.scale_height).exp()))
            + a.mie.extinction * (a.mie.scale_height * (1.0 - (-top / a.mie.scale_height).exp()))
            + a.ozone.absorption * a.ozone.half_width;
        let (t0, t1) = a.shell_interval(DVec3::ZERO, DVec3::Y).unwrap();
        assert!(t0 == 0.0 && (t1 - top).abs() < 1e-6);
        let tau = a.optical_depth(DVec3::ZERO, DVec3::Y, t0, t1);
        assert!(((tau - exact) / exact).abs().max_element() < 1e-7, "{tau} vs {exact}");
        // And the transmittance to a sun at the zenith.
        let t = a.transmittance_to_sun(DVec3::ZERO, DVec3::Y);
        assert!(((t - (-exact).exp()) / t).abs().max_element() < 1e-6);
    }

    /// A ray along the horizon from 1 km up: adaptive quadrature against brute force
    /// Gauss-Legendre on 20 000 panels.
    #[test]
    fn horizontal_optical_depth_brute_force() {
        let a = Atmosphere::earth();
        let o = DVec3::new(0.0, 1000.0, 0.0);
        let d = DVec3::new(1.0, 0.02, 0.0).normalize();
        let (t0, t1) = a.shell_interval(o, d).unwrap();
        let tau = a.optical_depth(o, d, t0, t1);
        for c in 0..3 {
            let brute = gauss_legendre(|t| a.extinction(a.altitude(o + t * d))[c], t0, t1, 20_000);
            assert!((tau[c] - brute).abs() / brute < 1e-7, "channel {c}: {} vs {brute}", tau[c]);
        }
    }

    /// g_l at the horizon: the sun exactly on the horizon of a point 10 m up (its rays graze
    /// the ground's tangent plane), against brute-force Gauss-Legendre on 40 000 panels; and
    /// the column table's lookup there.
    #[test]
    fn sun_transmittance_at_the_horizon_brute_force() {
        let a = Atmosphere::earth();
        let x = DVec3::new(0.0, 10.0, 0.0);
        let s = DVec3::X;
        let t = a.transmittance_to_sun(x, s);
        let (_, t1) = a.shell_interval(x, s).unwrap();
        let table = crate::atmosphere::column_table::ColumnTable::build(&a, 256, 64);
        let (r, mu) = crate::atmosphere::column_table::r_mu(a.center(), x, s);
        let n = table.lookup(r, mu);
        let looked_up = (-(a.rayleigh.scattering * n[0] + a.mie.extinction * n[1] + a.ozone.absorption * n[2])).exp();
        for c in 0..3 {
            let brute = (-gauss_legendre(|u| a.extinction(a.altitude(x + u * s))[c], 0.0, t1, 40_000)).exp();
            assert!((t[c] - brute).abs() < 1e-9 + 1e-7 * brute, "channel {c}: {} vs {brute}", t[c]);
            assert!(
                (looked_up[c] - brute).abs() < 2e-3 * brute.max(1e-3),
                "table, channel {c}: {} vs {brute}",
                looked_up[c]
            );
        }
        // Red light survives a grazing path; blue mostly does not.
        assert!(t.x > 10.0 * t.z, "{t}");
    }

    #[test]
    fn ground_and_shadow_geometry() {
        let a = Atmosphere::earth();
        // Looking down hits the ground under the camera; looking up does not.
        let g = a.ground_hit(DVec3::new(0.0, 100.0, 0.0), DVec3::NEG_Y).unwrap();
        assert!((g - 100.0).abs() < 1e-6);
        assert!(a.ground_hit(DVec3::new(0.0, 100.0, 0.0), DVec3::Y).is_none());
        // With the sun 10° below the horizon the zenith is lit high up and dark just above us;
        // the shadow boundary on the vertical ray is where sun rays graze the ground.
        let s = super::super::Sun::direction_from(-10.0, 0.0);
        let cross = a.shadow_crossings(DVec3::ZERO, DVec3::Y, s);
        assert_eq!(cross.len(), 1);
        let h = cross[0];
        let expected = a.bottom_radius / (10f64.to_radians().cos()) - a.bottom_radius;
        assert!((h - expected).abs() < 1e-3 * expected, "{h} vs {expected}");
        assert_eq!(a.transmittance_to_sun(DVec3::new(0.0, 0.5 * h, 0.0), s), Rgb::ZERO);
        assert!(a.transmittance_to_sun(DVec3::new(0.0, 1.5 * h, 0.0), s).min_element() > 0.0);
    }
}
