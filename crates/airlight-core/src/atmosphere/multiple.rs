//! Multiple scattering, beyond the paper (off by default): the small table of Hillaire (2020,
//! "A Scalable and Production Ready Sky and Atmosphere Rendering Technique", §5.5).
//!
//! At a point x (altitude h, sun zenith cosine μ_s), assuming the light around x is the same
//! as at x everywhere and scattered isotropically (p_u = 1/(4π)), the radiance of the second
//! order and the transfer of energy back to x are
//!
//! ```text
//! L_2(x) = ∫_Ω p_u [ ∫_0^t T(x, y) σ_s(y) p_u T_sun(y) E dt + T(x, y_g) (ρ/π) E T_sun(y_g) max(0, n·s) ] dω
//! f_ms(x) = ∫_Ω p_u ∫_0^t T(x, y) σ_s(y) dt dω
//! ```
//!
//! and all orders together are the geometric series `Ψ_ms = L_2 / (1 - f_ms)`, per unit
//! irradiance E. A view ray then gains `∫ T(o, x) σ_s(x) Ψ_ms(x) E dt` (σ_s the Rayleigh + Mie
//! scattering). The table holds Ψ_ms on 32 x 32 points, linear in h and μ_s; it is built on
//! the CPU (128 directions, 32 midpoint steps along each, the sun's transmittance from the
//! column table) and read by the CPU reference and the GPU sky alike, so the two compare the
//! same model.
//!
//! Uses: `atmosphere`, `atmosphere::column_table`; used by: `atmosphere`, `atmosphere::sky`,
//! `reference`.

use super::column_table::{r_mu, ColumnTable};
use super::Atmosphere;
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::PI;

/// Ψ_ms per unit irradiance on an `n_h` x `n_mu` grid (row-major in h).
#[derive(Debug, Clone)]
pub struct MultipleScattering {
    pub n_h: usize,
    pub n_mu: usize,
    pub psi: Vec<Rgb>,
    /// Thickness of the atmosphere (m), the h axis's end.
    pub thickness: f64,
}

impl MultipleScattering {
    pub const SIZE: usize = 32;

    pub fn build(atm: &Atmosphere) -> MultipleScattering {
        let n = Self::SIZE;
        let table = ColumnTable::build(atm, 128, 32);
        let thickness = atm.top_radius - atm.bottom_radius;
        let c = atm.center();
        let optical =
            |n: [f64; 3]| atm.rayleigh.scattering * n[0] + atm.mie.extinction * n[1] + atm.ozone.absorption * n[2];
        let sun_t = |y: DVec3, s: DVec3| -> Rgb {
            let (r, mu) = r_mu(c, y, s);
            let rho2 = (r * r - atm.bottom_radius * atm.bottom_radius).max(0.0);
            if mu < 0.0 && (r * mu).powi(2) >= rho2 {
                return Rgb::ZERO;
            }
            (-optical(table.lookup(r, mu))).exp()
        };
        let p_u = 1.0 / (4.0 * PI);
        let (n_theta, n_phi, steps) = (8usize, 16usize, 32usize);
        let mut psi = Vec::with_capacity(n * n);
        for i in 0..n {
            let h = thickness * (i as f64 + 0.01) / n as f64;
            for j in 0..n {
                let mu_s = -1.0 + 2.0 * j as f64 / (n - 1) as f64;
                let s = DVec3::new((1.0 - mu_s * mu_s).max(0.0).sqrt(), mu_s, 0.0);
                let x = DVec3::new(0.0, h, 0.0);
                let (mut l2, mut f_ms) = (Rgb::ZERO, Rgb::ZERO);
                let dw = 4.0 * PI / (n_theta * n_phi) as f64;
                for a in 0..n_theta {
                    let cos_t = -1.0 + 2.0 * (a as f64 + 0.5) / n_theta as f64;
                    let sin_t = (1.0 - cos_t * cos_t).sqrt();
                    for b in 0..n_phi {
                        let phi = 2.0 * PI * (b as f64 + 0.5) / n_phi as f64;
                        let w = DVec3::new(sin_t * phi.cos(), cos_t, sin_t * phi.sin());
                        let Some((t0, t1)) = atm.shell_interval(x, w) else { continue };
                        let ground = atm.ground_hit(x, w).is_some();
                        let dt = (t1 - t0) / steps as f64;
                        let mut tr = Rgb::ONE;
                        let (mut lum, mut fms) = (Rgb::ZERO, Rgb::ZERO);
                        for k in 0..steps {
                            let y = x + (t0 + (k as f64 + 0.5) * dt) * w;
                            let hy = atm.altitude(y);
                            let sigma_s = atm.rayleigh.scattering * atm.rayleigh_density(hy)
                                + atm.mie.scattering * atm.mie_density(hy);
                            // Midpoint with the segment's own attenuation.
                            let step_t = (-atm.extinction(hy) * dt).exp();
                            let half = (-atm.extinction(hy) * (0.5 * dt)).exp();
                            lum += tr * half * sigma_s * p_u * sun_t(y, s) * dt;
                            fms += tr * half * sigma_s * dt;
                            tr *= step_t;
                        }
                        if ground {
                            let g = x + t1 * w;
                            let n_g = (g - c).normalize();
                            let cos = n_g.dot(s);
                            if cos > 0.0 {
                                lum += tr * atm.ground_albedo / PI * sun_t(g + 0.01 * n_g, s) * cos;
                            }
                        }
                        l2 += lum * p_u * dw;
                        f_ms += fms * p_u * dw;
                    }
                }
                psi.push(l2 / (Rgb::ONE - f_ms));
            }
        }
        MultipleScattering { n_h: n, n_mu: n, psi, thickness }
    }

    /// Ψ_ms at altitude `h` for sun zenith cosine `mu_s`, bilinear.
    pub fn psi(&self, h: f64, mu_s: f64) -> Rgb {
        let fx = ((mu_s + 1.0) * 0.5).clamp(0.0, 1.0) * (self.n_mu - 1) as f64;
        let fy = (h / self.thickness * self.n_h as f64 - 0.01).clamp(0.0, (self.n_h - 1) as f64);
        let (i0, j0) = ((fx as usize).min(self.n_mu - 2), (fy as usize).min(self.n_h - 2));
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let t = |j: usize, i: usize| self.psi[j * self.n_mu + i];
        let a = t(j0, i0) * (1.0 - tx) + t(j0, i0 + 1) * tx;
        let b = t(j0 + 1, i0) * (1.0 - tx) + t(j0 + 1, i0 + 1) * tx;
        a * (1.0 - ty) + b * ty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ψ_ms is positive where the sun is up, falls towards night, and the energy sent back,
    /// f_ms, stays below 1 (checked through Ψ_ms being finite and smaller than the
    /// single-scattered radiance the point receives in all directions would allow, E/(4π)).
    #[test]
    fn table_is_physical() {
        let atm = Atmosphere::earth();
        let ms = MultipleScattering::build(&atm);
        let noon = ms.psi(0.0, 1.0);
        let dusk = ms.psi(0.0, 0.0);
        let night = ms.psi(0.0, -1.0);
        assert!(noon.min_element() > 0.0 && noon.max_element() < 1.0 / (4.0 * PI), "{noon}");
        assert!(
            dusk.max_element() < noon.max_element() && night.max_element() < 1e-3 * noon.max_element(),
            "{dusk} {night}"
        );
        // Blue is scattered most: more blue multiply-scattered light near the ground at noon.
        assert!(noon.z > noon.x, "{noon}");
        // High up there is less air to scatter from.
        assert!(ms.psi(50_000.0, 1.0).max_element() < noon.max_element());
    }
}
