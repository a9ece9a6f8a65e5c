//! The scattering of a slab lit by a directional light, in closed form (method.md §2).
//!
//! Along a view ray the phase angle is constant and, while the light enters the medium through
//! one face, the light's path inside the medium is linear in `t`: `s_in(t) = s0 + k t`. The slab
//! `[t_a, t_b]` then scatters
//!
//! `∫ σ_s p E e^{-σ_t (t + s0 + k t)} dt = σ_s p E e^{-σ_t s0} (e^{-a t_a} - e^{-a t_b}) / a`,
//! `a = σ_t (1 + k)`, and `σ_s p E e^{-σ_t s0} (t_b - t_a)` when `a = 0`.
//!
//! Uses: nothing; used by: `tables`.

/// The slab integral above per unit `σ_s p E`: `e^{-σ_t s0} ∫_{t_a}^{t_b} e^{-σ_t (1 + k) t} dt`.
pub fn slab(sigma_t: f64, s0: f64, k: f64, t_a: f64, t_b: f64) -> f64 {
    let a = sigma_t * (1.0 + k);
    let front = (-sigma_t * s0).exp();
    if a.abs() * (t_b - t_a).abs() < 1e-8 {
        // e^{-a t_a} - e^{-a t_b} = e^{-a t_a} (1 - e^{-a Δ}) ~ e^{-a t_a} a Δ (1 - a Δ/2).
        let d = t_b - t_a;
        return front * (-a * t_a).exp() * d * (1.0 - 0.5 * a * d);
    }
    front * ((-a * t_a).exp() - (-a * t_b).exp()) / a
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;

    #[test]
    fn slab_against_quadrature() {
        for &(st, s0, k, ta, tb) in &[
            (0.1, 2.0, 0.3, 1.0, 4.0),
            (0.5, 0.0, -0.5, 0.0, 10.0),
            (0.2, 1.0, -1.0, 2.0, 3.0),
            (0.0, 0.0, 0.0, 0.0, 2.0),
        ] {
            let want = gauss_legendre(|t| (-st * (t + s0 + k * t)).exp(), ta, tb, 100);
            let got = slab(st, s0, k, ta, tb);
            assert!((got - want).abs() < 1e-12 * want.max(1.0), "{st} {s0} {k}: {got} vs {want}");
        }
    }
}
