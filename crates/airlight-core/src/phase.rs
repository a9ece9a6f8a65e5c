//! Phase functions, normalised over the sphere: `integral p(cos) dω = 1` (units 1/sr).
//!
//! `cos` is the cosine of the angle between the light's direction of travel and the direction
//! towards the viewer, so `cos = 1` is forward scattering (method.md §1). Every model can be
//! evaluated and sampled; sampling returns a cosine distributed with density `2π p(cos)` on
//! [-1, 1] (the azimuth is uniform and left to the caller).
//!
//! Uses: nothing; used by: `crate`, `atmosphere::profile`, `medium`, `scene::validate`,
//! `scene::validate::air`, `tables::q_table`.

use std::f64::consts::PI;

/// A phase function model. `g` is the asymmetry parameter in (-1, 1) where a model has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// `p = 1 / (4π)`.
    Isotropic,
    /// Rayleigh scattering by small particles: `p = 3/(16π) (1 + cos²)`.
    Rayleigh,
    /// Henyey and Greenstein (1941).
    HenyeyGreenstein { g: f64 },
    /// Schlick's rational approximation of Henyey-Greenstein (Blasi, Le Saëc and Schlick 1993),
    /// with `k = 1.55 g - 0.55 g³` (clamped to |k| <= 0.999).
    Schlick { g: f64 },
    /// Cornette and Shanks (1992): a Henyey-Greenstein lobe with a Rayleigh-like factor.
    CornetteShanks { g: f64 },
}

impl Phase {
    /// The model's name as written in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            Phase::Isotropic => "isotropic",
            Phase::Rayleigh => "rayleigh",
            Phase::HenyeyGreenstein { .. } => "henyey-greenstein",
            Phase::Schlick { .. } => "schlick",
            Phase::CornetteShanks { .. } => "cornette-shanks",
        }
    }

    /// The asymmetry parameter written in the scene (0 for models without one).
    pub fn g(&self) -> f64 {
        match *self {
            Phase::Isotropic | Phase::Rayleigh => 0.0,
            Phase::HenyeyGreenstein { g } | Phase::Schlick { g } | Phase::CornetteShanks { g } => g,
        }
    }

    /// Value of the phase function (1/sr) at `cos` in [-1, 1].
    pub fn eval(&self, cos: f64) -> f64 {
        let c = cos.clamp(-1.0, 1.0);
        match *self {
            Phase::Isotropic => 1.0 / (4.0 * PI),
            Phase::Rayleigh => rayleigh(c),
            Phase::HenyeyGreenstein { g } => henyey_greenstein(g, c),
            Phase::Schlick { g } => schlick(schlick_k(g), c),
            Phase::CornetteShanks { g } => cornette_shanks(g, c),
        }
    }

    /// Draws a cosine with density `2π p(cos)` from two uniform numbers in [0, 1).
    /// Cornette-Shanks uses rejection against Henyey-Greenstein, so it draws further numbers
    /// from `more` (a stream of uniforms in [0, 1)).
    pub fn sample_cos(&self, u1: f64, u2: f64, more: &mut dyn FnMut() -> f64) -> f64 {
        match *self {
            Phase::Isotropic => 1.0 - 2.0 * u1,
            Phase::Rayleigh => rayleigh_sample(u1),
            Phase::HenyeyGreenstein { g } => henyey_greenstein_sample(g, u1),
            Phase::Schlick { g } => schlick_sample(schlick_k(g), u1),
            Phase::CornetteShanks { g } => {
                // CS / HG = 3/2 (1 + cos²) / (2 + g²) <= 3 / (2 + g²) =: M. Accept with
                // probability (CS/HG)/M = (1 + cos²)/2.
                let (mut a, mut b) = (u1, u2);
                loop {
                    let c = henyey_greenstein_sample(g, a);
                    if b < 0.5 * (1.0 + c * c) {
                        return c;
                    }
                    a = more();
                    b = more();
                }
            }
        }
    }
}

/// Rayleigh: `p(cos) = 3/(16π) (1 + cos²)`; integrates to 1 since `∫(1 + c²) 2π dc = 16π/3`.
pub fn rayleigh(cos: f64) -> f64 {
    3.0 / (16.0 * PI) * (1.0 + cos * cos)
}

/// Henyey-Greenstein: `p(cos) = (1 - g²) / (4π (1 + g² - 2 g cos)^{3/2})`.
pub fn henyey_greenstein(g: f64, cos: f64) -> f64 {
    let denom = 1.0 + g * g - 2.0 * g * cos;
    (1.0 - g * g) / (4.0 * PI * denom * denom.sqrt())
}

/// Schlick's `k` from the Henyey-Greenstein `g`: `k = 1.55 g - 0.55 g³`. The fit passes
/// |k| = 1 near |g| = 0.94, where the function stops being a density, so `k` is clamped to
/// [-0.999, 0.999].
pub fn schlick_k(g: f64) -> f64 {
    (1.55 * g - 0.55 * g * g * g).clamp(-0.999, 0.999)
}

/// Schlick: `p(cos) = (1 - k²) / (4π (1 - k cos)²)`. With `w = 1 - k c`,
/// `∫_{-1}^{1} (1 - k²)/(1 - k c)² dc = (1 - k²)/k [1/w]_{1+k}^{1-k} = 2`, so it integrates to 1.
pub fn schlick(k: f64, cos: f64) -> f64 {
    let d = 1.0 - k * cos;
    (1.0 - k * k) / (4.0 * PI * d * d)
}

/// Cornette-Shanks: `p(cos) = 3/(8π) (1 - g²)(1 + cos²) / ((2 + g²)(1 + g² - 2 g cos)^{3/2})`.
pub fn cornette_shanks(g: f64, cos: f64) -> f64 {
    let denom = 1.0 + g * g - 2.0 * g * cos;
    3.0 / (8.0 * PI) * (1.0 - g * g) * (1.0 + cos * cos) / ((2.0 + g * g) * denom * denom.sqrt())
}

/// Inverse CDF of Henyey-Greenstein. The CDF in `c` is
/// `P(c) = (1 - g²)/(2g) [(1 + g² - 2gc)^{-1/2} - (1 + g)^{-1}]`; solving `P = u` gives
/// `c = (1 + g² - ((1 - g²)/(1 - g + 2 g u))²) / (2 g)`, and `c = 1 - 2u` as `g -> 0`.
pub fn henyey_greenstein_sample(g: f64, u: f64) -> f64 {
    if g.abs() < 1e-4 {
        return 1.0 - 2.0 * u;
    }
    let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
}

/// Inverse CDF of Schlick. `P(c) = (1 - k²)/(2k) [1/(1 - k c) - 1/(1 + k)]`; solving `P = u`:
/// `1/(1 - k c) = 2 k u/(1 - k²) + 1/(1 + k)`, i.e. `c = (1 - 1/w)/k` with that `w`.
pub fn schlick_sample(k: f64, u: f64) -> f64 {
    if k.abs() < 1e-4 {
        return 1.0 - 2.0 * u;
    }
    let w = 2.0 * k * u / (1.0 - k * k) + 1.0 / (1.0 + k);
    ((1.0 - 1.0 / w) / k).clamp(-1.0, 1.0)
}

/// Inverse CDF of Rayleigh. `P(c) = (3c + c³ + 4)/8`; `c³ + 3c = 8u - 4 =: q` has the single
/// real root (Cardano, with `p = 3`) `c = A - 1/A`, `A = cbrt(q/2 + sqrt(q²/4 + 1))`.
pub fn rayleigh_sample(u: f64) -> f64 {
    let q = 8.0 * u - 4.0;
    let a = (0.5 * q + (0.25 * q * q + 1.0).sqrt()).cbrt();
    (a - 1.0 / a).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;

    fn all_models() -> Vec<Phase> {
        let mut v = vec![Phase::Isotropic, Phase::Rayleigh];
        for g in [-0.7, -0.2, 0.0, 0.4, 0.8, 0.95] {
            v.push(Phase::HenyeyGreenstein { g });
            v.push(Phase::Schlick { g });
            v.push(Phase::CornetteShanks { g });
        }
        v
    }

    /// `∫ p dω = 2π ∫_{-1}^{1} p(c) dc = 1`, by Gauss-Legendre quadrature on many panels.
    #[test]
    fn phase_functions_integrate_to_one() {
        for p in all_models() {
            let integral = 2.0 * PI * gauss_legendre(|c| p.eval(c), -1.0, 1.0, 4000);
            assert!((integral - 1.0).abs() < 1e-9, "{p:?} integrates to {integral}");
        }
    }

    /// Henyey-Greenstein's mean cosine is g (a property of the model, not of the code).
    #[test]
    fn henyey_greenstein_mean_cosine_is_g() {
        for g in [-0.5, 0.3, 0.8] {
            let p = Phase::HenyeyGreenstein { g };
            let mean = 2.0 * PI * gauss_legendre(|c| c * p.eval(c), -1.0, 1.0, 4000);
            assert!((mean - g).abs() < 1e-9, "g {g}: mean cosine {mean}");
        }
    }

    /// Samples follow the density: their histogram over 20 bins of cos matches the integral
    /// of 2π p over each bin within 4 standard deviations of the binomial count.
    #[test]
    fn sampling_matches_density() {
        let mut state = 0x9E3779B97F4A7C15u64;
        let mut rng = move || {
            // SplitMix64: a small, well-mixed generator for a deterministic test.
            state = state.wrapping_add(0x9E3779B97F4A7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 200_000usize;
        let bins = 20usize;
        for p in all_models() {
            let mut hist = vec![0usize; bins];
            for _ in 0..n {
                let (u1, u2) = (rng(), rng());
                let c = p.sample_cos(u1, u2, &mut rng);
                assert!((-1.0..=1.0).contains(&c));
                let b = (((c + 1.0) / 2.0) * bins as f64).floor().min(bins as f64 - 1.0) as usize;
                hist[b] += 1;
            }
            for (b, &count) in hist.iter().enumerate() {
                let lo = -1.0 + 2.0 * b as f64 / bins as f64;
                let hi = lo + 2.0 / bins as f64;
                let prob = 2.0 * PI * gauss_legendre(|c| p.eval(c), lo, hi, 50);
                let expected = prob * n as f64;
                let sd = (n as f64 * prob * (1.0 - prob)).sqrt().max(1.0);
                assert!(
                    (count as f64 - expected).abs() < 4.0 * sd + 2.0,
                    "{p:?} bin {b}: {count} samples, expected {expected:.1}"
                );
            }
        }
    }
}
