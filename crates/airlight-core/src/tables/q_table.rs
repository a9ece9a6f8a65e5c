//! The pre-integrated scattering table of a point or spot light (Dobashi et al. 2002,
//! method.md §2), stored cumulatively.
//!
//! In the frame of a view ray, `u'` is the signed coordinate along the ray measured from the foot
//! of the perpendicular dropped from the light, `v` the distance from the light to the ray and
//! `s = sqrt(u'² + v²)`. A slab `[u, u + Δt]` of the ray scatters, per unit intensity,
//!
//! `q(u, v) = ∫_u^{u+Δt} σ_s p(-u'/s) exp(-σ_t (s + u' - u)) / s² du'`
//!
//! (then `f_l = c_k q` with `c_k = exp(-σ_t t_k)`). *(ours)* We store the cumulative
//! `G(u, v) = ∫_u^{U} ... du'` (`U` the end of the table's domain), from which every slab width
//! and sub-plane follows: `q(u, v) = G(u, v) - exp(-σ_t Δt) G(u + Δt, v)`, because
//! `exp(-σ_t Δt) G(u + Δt, v) = ∫_{u+Δt}^{U} σ_s p exp(-σ_t (s + u' - u)) / s² du'`.
//!
//! The `1/s²` peak makes `G` grow like `1/v` near the light, so the table holds `H = v G`, which
//! stays finite: with `u' = v tan θ`, `du' / s² = dθ / v` and
//! `H(u, v) = ∫_{θ(u)}^{θ(U)} σ_s p(-sin θ) exp(-σ_t (v sec θ + v tan θ - u)) dθ`.
//! As `v -> 0`, `H` steps at `u = 0` over a width ~`v`, while far from the light it changes over
//! the attenuation length `1/σ_t`. Both axes are therefore non-uniform *(ours)*:
//! `u = A sinh(B y)`, `y` in [-1, 1] (texels crowd near the foot of the perpendicular), and
//! `v = V x²`, `x` in [0, 1] (rows crowd near the light). Texel centres sit on the end points.
//! (A table against θ = atan(u/v) instead has no step, but squeezes the far field into a layer
//! of width ~`σ_t v` below θ = π/2 that no fixed θ axis resolves for small `v`.)
//!
//! The table is built the way it is read: cumulatively from `U` down, one texel step at a time,
//! `H(u_i) = exp(-σ_t (u_{i+1} - u_i)) H(u_{i+1}) + v ∫_{u_i}^{u_{i+1}} (...)`, each step by
//! Gauss-Legendre in θ, so the table is exact to the quadrature at every texel.
//!
//! Uses: `phase`, `quadrature`; used by: `tables`.

use crate::phase::Phase;
use crate::quadrature::gauss_legendre;
use crate::Rgb;

/// The stretch `B` of the `u` axis: texels near `u = 0` are `cosh(B)` (about 27) times closer
/// than at the ends.
pub const U_STRETCH: f64 = 4.0;

/// Smallest `v` (as a fraction of `v_max`) the first row is evaluated at: the integral over a
/// ray through the light itself is infinite.
pub const V_FLOOR: f64 = 1e-6;

/// The domain and resolution of a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QDomain {
    /// `u` covers `[-u_max, u_max]` (m): the table answers for rays that end before `u_max`.
    pub u_max: f64,
    /// `v` covers `[0, v_max]` (m).
    pub v_max: f64,
    /// Texels along `u` (>= 2).
    pub nu: usize,
    /// Texels along `v` (>= 2).
    pub nv: usize,
}

/// The medium quantities the table depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QMedium {
    /// Extinction (1/m).
    pub sigma_t: Rgb,
    /// Scattering (1/m).
    pub sigma_s: Rgb,
    pub phase: Phase,
}

/// The cumulative table `H(u, v) = v G(u, v)` per channel (units 1/(m sr)), `nu` x `nv`
/// texels, `u` fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct QTable {
    pub domain: QDomain,
    pub medium: QMedium,
    /// `H` at texel (i, j) is `data[j * nu + i]`.
    pub data: Vec<Rgb>,
}

impl QDomain {
    /// The default shape: 2048 x 128 texels (as many as 512 x 512, 4 MiB as RGBA32F). The
    /// accuracy of slabs is set by the `u` resolution; 128 rows of the quadratic `v` axis are
    /// plenty (measured in the tests: 2048 x 128 is 5 to 50 times more accurate than 256 x 256).
    pub fn recommended(u_max: f64, v_max: f64) -> QDomain {
        QDomain { u_max, v_max, nu: 2048, nv: 128 }
    }

    /// `A` of `u = A sinh(B y)`, so that `y = 1` is `u_max`.
    pub fn u_scale(&self) -> f64 {
        self.u_max / U_STRETCH.sinh()
    }
    /// `u` of texel column `i`.
    pub fn u_at(&self, i: usize) -> f64 {
        let y = -1.0 + 2.0 * i as f64 / (self.nu - 1) as f64;
        self.u_scale() * (U_STRETCH * y).sinh()
    }
    /// Continuous column coordinate of `u` (0 at `-u_max`, `nu - 1` at `u_max`).
    pub fn u_coord(&self, u: f64) -> f64 {
        let y = (u / self.u_scale()).asinh() / U_STRETCH;
        (y + 1.0) * 0.5 * (self.nu - 1) as f64
    }
    /// `v` of texel row `j`: `v_max x²`, the first row at `V_FLOOR v_max`.
    pub fn v_at(&self, j: usize) -> f64 {
        let x = j as f64 / (self.nv - 1) as f64;
        (self.v_max * x * x).max(V_FLOOR * self.v_max)
    }
    /// Continuous row coordinate of `v`.
    pub fn v_coord(&self, v: f64) -> f64 {
        (v / self.v_max).max(0.0).sqrt() * (self.nv - 1) as f64
    }
}

/// `v ∫_{u_a}^{u_b} σ_s p exp(-σ_t (s + u' - u_ref)) / s² du'`, by Gauss-Legendre in θ on
/// `panels` panels (units 1/(m sr)); a segment across the foot of the perpendicular (`u' = 0`,
/// where the integrand in θ has its widest flank) is split there, as the GPU build does.
pub fn h_segment(m: &QMedium, v: f64, u_a: f64, u_b: f64, u_ref: f64, panels: usize) -> Rgb {
    if u_a < 0.0 && u_b > 0.0 {
        return h_segment(m, v, u_a, 0.0, u_ref, panels) + h_segment(m, v, 0.0, u_b, u_ref, panels);
    }
    let (ta, tb) = ((u_a / v).atan(), (u_b / v).atan());
    let mut out = Rgb::ZERO;
    for c in 0..3 {
        let (st, ss) = (m.sigma_t[c], m.sigma_s[c]);
        out[c] = gauss_legendre(
            |th: f64| {
                let (s, u) = (v / th.cos(), v * th.tan());
                ss * m.phase.eval(-th.sin()) * (-st * (s + u - u_ref)).exp()
            },
            ta,
            tb,
            panels,
        );
    }
    out
}

impl QTable {
    /// Builds the table on the CPU.
    pub fn build(domain: QDomain, medium: QMedium) -> QTable {
        assert!(domain.nu >= 2 && domain.nv >= 2, "a table needs at least 2 x 2 texels");
        let (nu, nv) = (domain.nu, domain.nv);
        let mut data = vec![Rgb::ZERO; nu * nv];
        for j in 0..nv {
            let v = domain.v_at(j);
            for i in (0..nu - 1).rev() {
                let (ua, ub) = (domain.u_at(i), domain.u_at(i + 1));
                let step = (-medium.sigma_t * (ub - ua)).exp();
                data[j * nu + i] = data[j * nu + i + 1] * step + h_segment(&medium, v, ua, ub, ua, 4);
            }
        }
        QTable { domain, medium, data }
    }

    /// `H(u, v)` by bilinear interpolation in the texel coordinates (those the GPU samples):
    /// 0 from `u_max` on, clamped below `-u_max` and above `v_max`.
    pub fn h(&self, u: f64, v: f64) -> Rgb {
        let d = &self.domain;
        if u >= d.u_max {
            return Rgb::ZERO;
        }
        let x = d.u_coord(u).clamp(0.0, (d.nu - 1) as f64);
        let y = d.v_coord(v).clamp(0.0, (d.nv - 1) as f64);
        let (i0, j0) = ((x.floor() as usize).min(d.nu - 2), (y.floor() as usize).min(d.nv - 2));
        let (fx, fy) = (x - i0 as f64, y - j0 as f64);
        let at = |i: usize, j: usize| self.data[j * d.nu + i];
        let top = at(i0, j0) * (1.0 - fx) + at(i0 + 1, j0) * fx;
        let bottom = at(i0, j0 + 1) * (1.0 - fx) + at(i0 + 1, j0 + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// The slab integral over `[u, u + dt]`: `(H(u, v) - exp(-σ_t dt) H(u + dt, v)) / v`
    /// (per unit intensity, 1/(m² sr) · m).
    pub fn q(&self, u: f64, v: f64, dt: f64) -> Rgb {
        let v = v.max(V_FLOOR * self.domain.v_max);
        (self.h(u, v) - (-self.medium.sigma_t * dt).exp() * self.h(u + dt, v)) / v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::sun_f;
    use std::f64::consts::{FRAC_PI_4, PI};

    /// The closed form of method.md §2 for an isotropic phase:
    /// `q = (2 σ_s p / v) e^{σ u} [F(σ v, x'(u + dt)) - F(σ v, x'(u))]`, `x' = π/4 + atan(u'/v)/2`.
    fn closed_q(st: f64, ss: f64, u: f64, v: f64, dt: f64) -> f64 {
        let x = |w: f64| FRAC_PI_4 + 0.5 * (w / v).atan();
        2.0 * ss / (4.0 * PI) / v * (st * u).exp() * (sun_f(st * v, x(u + dt)) - sun_f(st * v, x(u)))
    }

    fn iso() -> QMedium {
        QMedium { sigma_t: Rgb::new(0.05, 0.1, 0.3), sigma_s: Rgb::new(0.04, 0.09, 0.2), phase: Phase::Isotropic }
    }

    #[test]
    fn texel_values_equal_the_closed_form() {
        // H(u) = v G(u) = v q(u, v, U - u).
        let domain = QDomain { u_max: 20.0, v_max: 10.0, nu: 65, nv: 33 };
        let t = QTable::build(domain, iso());
        let m = iso();
        for j in [1, 5, 16, 32] {
            for i in [0, 10, 31, 32, 50, 63] {
                let (u, v) = (domain.u_at(i), domain.v_at(j));
                let h = t.data[j * domain.nu + i];
                for c in 0..3 {
                    let want = v * closed_q(m.sigma_t[c], m.sigma_s[c], u, v, domain.u_max - u);
                    assert!((h[c] - want).abs() <= 1e-9 * want.abs() + 1e-14, "({i}, {j}) c{c}: {} vs {want}", h[c]);
                }
            }
        }
    }

    /// Between texels the table is interpolated. The worst relative error of `q` over slabs of
    /// `dt` in `[dt_min, dt_max]` (m) for rays passing at least `v_min` from the light, for a
    /// table over u in [-20, 20] m and v in [0, 10] m.
    fn worst_slab_error(t: &QTable, v_min: f64, dt_min: f64, dt_max: f64) -> f64 {
        let m = iso();
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            let a = (k as f64 * 0.618_033_988_75).fract();
            let b = (k as f64 * 0.414_213_562_37).fract();
            let c = (k as f64 * 0.732_050_807_57).fract();
            let v = v_min + (10.0 - v_min) * b * b;
            let dt = dt_min + (dt_max - dt_min) * c;
            let u = -19.0 + (38.0 - dt) * a;
            let q = t.q(u, v, dt);
            let want = closed_q(m.sigma_t.y, m.sigma_s.y, u, v, dt);
            if want > 1e-6 {
                worst = worst.max(((q.y - want) / want).abs());
            }
        }
        worst
    }

    /// Slabs from the interpolated table against the closed form. A thin slab reads the slope
    /// of the interpolated cumulative table, so slabs are less accurate than whole rays (whose
    /// slabs telescope to two lookups, `(H(u_0) - e^{-σ T} H(u_n)) / v`); the `u` resolution is
    /// what sets both. Measured (and asserted with a margin) for the recommended 2048 x 128,
    /// with 256 x 256 printed beside it for comparison.
    #[test]
    fn interpolated_slabs_against_the_closed_form() {
        let mut rows = Vec::new();
        for (nu, nv) in [(2048, 128), (256, 256)] {
            let t = QTable::build(QDomain { u_max: 20.0, v_max: 10.0, nu, nv }, iso());
            let e = [
                worst_slab_error(&t, 0.5, 10.0, 30.0),
                worst_slab_error(&t, 0.05, 10.0, 30.0),
                worst_slab_error(&t, 0.5, 1.0, 2.0),
                worst_slab_error(&t, 0.5, 0.05, 0.2),
            ];
            eprintln!(
                "{nu} x {nv} q table, worst relative error: 10-30 m rays {:.1e} (v >= 0.5 m), {:.1e} (v >= 5 cm); 1-2 m slabs {:.1e}; 5-20 cm slabs {:.1e}",
                e[0], e[1], e[2], e[3]
            );
            rows.push(e);
        }
        let e = rows[0];
        assert!(e[0] < 1e-3 && e[1] < 5e-3, "whole rays: {e:?}");
        assert!(e[2] < 5e-3, "1-2 m slabs: {e:?}");
        assert!(e[3] < 1.5e-2, "5-20 cm slabs: {e:?}");
        // The finer u axis is what buys the accuracy.
        assert!(rows[1][2] > 10.0 * e[2]);
    }

    #[test]
    fn henyey_greenstein_table_against_direct_quadrature() {
        let m =
            QMedium { sigma_t: Rgb::splat(0.1), sigma_s: Rgb::splat(0.08), phase: Phase::HenyeyGreenstein { g: 0.6 } };
        let domain = QDomain { u_max: 15.0, v_max: 8.0, nu: 129, nv: 129 };
        let t = QTable::build(domain, m);
        // Over one texel step of a row, q equals a direct quadrature in u'.
        let (i, j) = (40, 60);
        let (u, v) = (domain.u_at(i), domain.v_at(j));
        let du = domain.u_at(i + 1) - u;
        let direct = gauss_legendre(
            |w| {
                let s = (w * w + v * v).sqrt();
                0.08 * m.phase.eval(-w / s) * (-0.1 * (s + w - u)).exp() / (s * s)
            },
            u,
            u + du,
            2000,
        );
        let q = t.q(u, v, du).x;
        assert!(((q - direct) / direct).abs() < 1e-8, "{q} vs {direct}");
    }

    #[test]
    fn table_is_cumulative_and_vanishes_at_the_end() {
        let domain = QDomain { u_max: 10.0, v_max: 5.0, nu: 32, nv: 16 };
        let t = QTable::build(domain, iso());
        for j in 0..16 {
            assert_eq!(t.data[j * 32 + 31], Rgb::ZERO);
            for i in 0..31 {
                let step = (-iso().sigma_t * (domain.u_at(i + 1) - domain.u_at(i))).exp();
                // Each texel holds the attenuated next one plus a non-negative segment.
                assert!(t.data[j * 32 + i].cmpge(t.data[j * 32 + i + 1] * step).all());
            }
        }
        // The coordinate mapping inverts the texel positions.
        for i in [0, 7, 16, 31] {
            assert!((domain.u_coord(domain.u_at(i)) - i as f64).abs() < 1e-9);
        }
    }
}
