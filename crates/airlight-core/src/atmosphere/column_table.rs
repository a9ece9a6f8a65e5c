//! The precomputed table of the GPU sky: column densities from a point to the top of the
//! atmosphere.
//!
//! The paper stores g_l(h, θ_l) (attenuation to the sun), dg_v(h, θ_v) (attenuation between two
//! sampling planes) and R(h, θ_v) (density between them) as 2D textures. *(ours)* As with the q
//! table, one cumulative table serves all three: the column densities
//! `N_i(r, μ) = ∫_0^{d(r, μ)} ρ_i(|p + s ω|) ds` (i = Rayleigh, Mie, ozone) from a point at radius
//! `r` along a direction of zenith cosine `μ` to the top of the atmosphere, for directions that
//! do not meet the ground. Then
//!
//! - `g_l = exp(-Σ_i β_i N_i(r, μ_sun))` (0 where the sun is below the ground's horizon),
//! - between the planes at P and Q = P + Δ ω: `R_i = N_i(P, ω) - N_i(Q, ω)`, and
//!   `dg_v = exp(-Σ_i β_i R_i)`; for a ray that meets the ground the segment is read backwards,
//!   `R_i = N_i(Q, -ω) - N_i(P, -ω)` (the reversed rays rise to the top).
//!
//! Parametrisation (Bruneton 2017, §"transmittance"): with `H = sqrt(r_top² - r_bottom²)` and
//! `ρ = sqrt(r² - r_bottom²)`, `x_r = ρ / H`, and `x_μ = (d - d_min) / (d_max - d_min)` with
//! `d_min = r_top - r`, `d_max = ρ + H`: every (x_μ, x_r) in [0, 1]² is a direction that reaches
//! the top, the horizon included. Texel centres sit on the end points (`x = i / (n - 1)`),
//! bilinear in between.
//!
//! Quadrature (the same rule on the GPU, `sky.wgsl`): the path is cut at its lowest point, and
//! each piece is integrated by 4-point Gauss-Legendre on 48 panels in `u`, with `s = s_end ∓
//! length · u²` clustering the nodes at the low (dense) end.
//!
//! Uses: `atmosphere`; used by: `atmosphere`, `atmosphere::multiple`.

use super::Atmosphere;
use glam::DVec3;

/// The table: `nx_mu` x `nx_r` texels of (N_Rayleigh, N_Mie, N_ozone) in metres, row-major in
/// x_r.
#[derive(Debug, Clone)]
pub struct ColumnTable {
    pub nx_mu: usize,
    pub nx_r: usize,
    pub texels: Vec<[f64; 3]>,
    pub bottom_radius: f64,
    pub top_radius: f64,
}

/// Panels and Gauss-Legendre order of the table's quadrature.
pub const PANELS: usize = 48;

/// (r, μ) of the texel coordinates (x_μ, x_r) in [0, 1].
pub fn r_mu_of(bottom: f64, top: f64, x_mu: f64, x_r: f64) -> (f64, f64) {
    let h = (top * top - bottom * bottom).sqrt();
    let rho = h * x_r;
    let r = (rho * rho + bottom * bottom).sqrt();
    let d_min = top - r;
    let d_max = rho + h;
    let d = d_min + x_mu * (d_max - d_min);
    let mu = if d == 0.0 { 1.0 } else { ((h * h - rho * rho - d * d) / (2.0 * r * d)).clamp(-1.0, 1.0) };
    (r, mu)
}

/// The texel coordinates (x_μ, x_r) of (r, μ), for a direction that reaches the top.
pub fn coords_of(bottom: f64, top: f64, r: f64, mu: f64) -> (f64, f64) {
    let h = (top * top - bottom * bottom).sqrt();
    let rho = (r * r - bottom * bottom).max(0.0).sqrt();
    // Distance to the top: the positive root of d² + 2 r μ d + r² - top² = 0.
    let disc = (r * r * (mu * mu - 1.0) + top * top).max(0.0);
    let d = (-r * mu + disc.sqrt()).max(0.0);
    let d_min = top - r;
    let d_max = rho + h;
    let x_mu = if d_max > d_min { ((d - d_min) / (d_max - d_min)).clamp(0.0, 1.0) } else { 0.0 };
    (x_mu, (rho / h).clamp(0.0, 1.0))
}

const GL4_X: [f64; 4] =
    [-0.861_136_311_594_052_6, -0.339_981_043_584_856_3, 0.339_981_043_584_856_3, 0.861_136_311_594_052_6];
const GL4_W: [f64; 4] =
    [0.347_854_845_137_453_9, 0.652_145_154_862_546_1, 0.652_145_154_862_546_1, 0.347_854_845_137_453_9];

/// Column densities from radius `r` along zenith cosine `μ` to the top, by the table's rule.
pub fn column_densities(atm: &Atmosphere, r: f64, mu: f64) -> [f64; 3] {
    let top = atm.top_radius;
    let disc = (r * r * (mu * mu - 1.0) + top * top).max(0.0);
    let d = (-r * mu + disc.sqrt()).max(0.0);
    // The lowest point of the path, at s_p = -r μ when the ray first descends.
    let s_p = (-r * mu).clamp(0.0, d);
    let mut out = [0.0; 3];
    let mut add = |s: f64, w: f64| {
        // Altitude at distance s: |p + s ω| with |p| = r and p·ω = r μ.
        let radius = (r * r + 2.0 * r * mu * s + s * s).sqrt();
        let h = radius - atm.bottom_radius;
        out[0] += w * atm.rayleigh_density(h);
        out[1] += w * atm.mie_density(h);
        out[2] += w * atm.ozone_density(h);
    };
    // Pieces: [0, s_p] (descending, dense end at s_p) and [s_p, d] (rising, dense end at s_p).
    for (len, sign) in [(s_p, -1.0), (d - s_p, 1.0)] {
        if len <= 0.0 {
            continue;
        }
        for panel in 0..PANELS {
            let (a, b) = (panel as f64 / PANELS as f64, (panel + 1) as f64 / PANELS as f64);
            for k in 0..4 {
                let u = 0.5 * (a + b) + 0.5 * (b - a) * GL4_X[k];
                let w = 0.5 * (b - a) * GL4_W[k];
                // s = s_p ± len u², ds = 2 len u du.
                add(s_p + sign * len * u * u, w * 2.0 * len * u);
            }
        }
    }
    out
}

impl ColumnTable {
    /// Builds the table on the CPU (the GPU builds the same one, `airlight_gpu::sky`).
    pub fn build(atm: &Atmosphere, nx_mu: usize, nx_r: usize) -> ColumnTable {
        assert!(nx_mu >= 2 && nx_r >= 2);
        let mut texels = Vec::with_capacity(nx_mu * nx_r);
        for j in 0..nx_r {
            for i in 0..nx_mu {
                let (r, mu) = r_mu_of(
                    atm.bottom_radius,
                    atm.top_radius,
                    i as f64 / (nx_mu - 1) as f64,
                    j as f64 / (nx_r - 1) as f64,
                );
                texels.push(column_densities(atm, r, mu));
            }
        }
        ColumnTable { nx_mu, nx_r, texels, bottom_radius: atm.bottom_radius, top_radius: atm.top_radius }
    }

    /// Bilinear lookup at (r, μ) (a direction that reaches the top).
    pub fn lookup(&self, r: f64, mu: f64) -> [f64; 3] {
        let (x_mu, x_r) = coords_of(self.bottom_radius, self.top_radius, r, mu);
        let fx = x_mu * (self.nx_mu - 1) as f64;
        let fy = x_r * (self.nx_r - 1) as f64;
        let i0 = (fx as usize).min(self.nx_mu - 2);
        let j0 = (fy as usize).min(self.nx_r - 2);
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let t = |i: usize, j: usize| self.texels[j * self.nx_mu + i];
        let mut out = [0.0; 3];
        for c in 0..3 {
            let top = t(i0, j0)[c] * (1.0 - tx) + t(i0 + 1, j0)[c] * tx;
            let bottom = t(i0, j0 + 1)[c] * (1.0 - tx) + t(i0 + 1, j0 + 1)[c] * tx;
            out[c] = top * (1.0 - ty) + bottom * ty;
        }
        out
    }
}

/// (r, μ) of a point and direction, about the planet's centre `c`.
pub fn r_mu(c: DVec3, x: DVec3, d: DVec3) -> (f64, f64) {
    let p = x - c;
    let r = p.length();
    (r, (p.dot(d) / r).clamp(-1.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn optical(atm: &Atmosphere, n: [f64; 3]) -> crate::Rgb {
        atm.rayleigh.scattering * n[0] + atm.mie.extinction * n[1] + atm.ozone.absorption * n[2]
    }

    /// The table's rule against the adaptive optical depth of `optics`, over directions from the
    /// zenith to the horizon and altitudes from the ground to the top.
    #[test]
    fn column_rule_matches_adaptive_optical_depth() {
        let atm = Atmosphere::earth();
        let c = atm.center();
        let mut worst: f64 = 0.0;
        for &h in &[0.0, 500.0, 3000.0, 12_000.0, 40_000.0] {
            for &elev in &[90.0f64, 30.0, 5.0, 1.0, 0.0, -0.5] {
                let x = DVec3::new(0.0, h, 0.0);
                let d = DVec3::new(elev.to_radians().cos(), elev.to_radians().sin(), 0.0);
                if atm.ground_hit(x, d).is_some() {
                    continue;
                }
                let (r, mu) = r_mu(c, x, d);
                let (_, t1) = atm.shell_interval(x, d).unwrap();
                let exact = atm.optical_depth(x, d, 0.0, t1);
                let rule = optical(&atm, column_densities(&atm, r, mu));
                let e = ((rule - exact) / exact).abs().max_element();
                worst = worst.max(e);
                // The rule does not cut the ozone tent's kinks; 1e-4 in optical depth is 1e-4 of
                // τ in transmittance, ten times below the table's interpolation error.
                assert!(e < 1e-4, "h {h} elev {elev}: {rule} vs {exact}");
            }
        }
        eprintln!("column rule: worst relative optical-depth error {worst:.1e}");
    }

    /// Coordinates round-trip, and the table at 256 x 64 interpolates within 1e-3 in
    /// transmittance over the sky's directions.
    #[test]
    fn table_coordinates_and_interpolation() {
        let atm = Atmosphere::earth();
        for &(xm, xr) in &[(0.0, 0.0), (0.3, 0.7), (1.0, 1.0), (0.999, 0.01)] {
            let (r, mu) = r_mu_of(atm.bottom_radius, atm.top_radius, xm, xr);
            let (a, b) = coords_of(atm.bottom_radius, atm.top_radius, r, mu);
            assert!((a - xm).abs() < 1e-6 && (b - xr).abs() < 1e-9, "{xm},{xr} -> {a},{b}");
        }
        let t = ColumnTable::build(&atm, 256, 64);
        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let h = 60_000.0 * ((k * 37 % 200) as f64 / 200.0).powi(3);
            let mu = -0.05 + 1.05 * (k as f64 / 199.0);
            let r = atm.bottom_radius + h;
            let horizon = -(1.0 - (atm.bottom_radius / r).powi(2)).sqrt();
            if mu <= horizon {
                continue;
            }
            let exact = (-optical(&atm, column_densities(&atm, r, mu))).exp();
            let got = (-optical(&atm, t.lookup(r, mu))).exp();
            worst = worst.max((got - exact).abs().max_element());
        }
        assert!(worst < 1e-3, "worst transmittance error {worst}");
    }
}
