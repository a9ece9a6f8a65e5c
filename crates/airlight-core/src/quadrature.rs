//! Deterministic quadrature: composite Gauss-Legendre for tests and tables, and a globally
//! adaptive Gauss-Kronrod (7, 15) integrator of RGB-valued functions for the reference
//! renderer, plus Sun et al.'s dimensionless airlight function `F(a, b)`.
//!
//! Uses: nothing; used by: `crate`, `atmosphere::optics`, `atmosphere::sky`, `reference`,
//! `reference::pixel`, `tables::q_table`.

use crate::Rgb;
use std::collections::BinaryHeap;

/// Nodes and weights of 8-point Gauss-Legendre on [-1, 1] (positive half; symmetric).
const GL8_X: [f64; 4] =
    [0.183_434_642_495_649_8, 0.525_532_409_916_329_0, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
const GL8_W: [f64; 4] =
    [0.362_683_783_378_362_0, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];

/// `∫_a^b f(x) dx` by 8-point Gauss-Legendre on `panels` equal panels (exact for polynomials
/// of degree 15 on each panel). Used where an independent, fixed rule is wanted.
pub fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let h = (b - a) / panels as f64;
    let mut sum = 0.0;
    for i in 0..panels {
        let mid = a + (i as f64 + 0.5) * h;
        let half = 0.5 * h;
        for k in 0..4 {
            sum += GL8_W[k] * (f(mid - half * GL8_X[k]) + f(mid + half * GL8_X[k])) * half;
        }
    }
    sum
}

/// Kronrod 15-point nodes on [0, 1] of [-1, 1] (node 7 is the centre); the odd indices 1, 3, 5
/// are the Gauss 7-point nodes. Values from Piessens et al., QUADPACK (1983).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss 7-point weights for the nodes XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] =
    [0.129_484_966_168_869_7, 0.279_705_391_489_276_7, 0.381_830_050_505_118_9, 0.417_959_183_673_469_4];

/// One Gauss-Kronrod (7, 15) estimate on [a, b]: the Kronrod value and, per channel, the
/// difference from the Gauss value (a conservative error estimate for smooth integrands).
pub fn gauss_kronrod_15(f: &mut impl FnMut(f64) -> Rgb, a: f64, b: f64) -> (Rgb, Rgb) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut kron = fc * WGK[7];
    let mut gauss = fc * WG[3];
    for j in 0..7 {
        let dx = h * XGK[j];
        let s = f(c - dx) + f(c + dx);
        kron += s * WGK[j];
        if j % 2 == 1 {
            gauss += s * WG[j / 2];
        }
    }
    (kron * h, ((kron - gauss) * h).abs())
}

/// Tolerance of an adaptive integral, per channel: the estimated error must fall below
/// `relative * |total| + absolute` in every channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance (dimensionless), e.g. 1e-4.
    pub relative: f64,
    /// Absolute floor in the units of the integral, for channels whose total is ~0.
    pub absolute: f64,
    /// Most interval evaluations (15 function calls each) before giving up.
    pub max_intervals: usize,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { relative: 1e-4, absolute: 1e-10, max_intervals: 4000 }
    }
}

/// Result of an adaptive integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integral {
    /// The estimate.
    pub value: Rgb,
    /// The error estimate, per channel.
    pub error: Rgb,
    /// Whether the tolerance was met before `max_intervals` was reached.
    pub converged: bool,
    /// Gauss-Kronrod interval evaluations spent.
    pub intervals: usize,
}

struct Piece {
    priority: f64,
    a: f64,
    b: f64,
    value: Rgb,
    error: Rgb,
    /// Which integrand of the sum this piece belongs to.
    which: usize,
}
impl PartialEq for Piece {
    fn eq(&self, o: &Self) -> bool {
        self.priority == o.priority
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Piece {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.priority.total_cmp(&o.priority)
    }
}

/// Globally adaptive integration of a *sum* of integrals `Σ_i ∫ f_i` over the pieces
/// `(i, a, b)`, where several pieces may share one integrand `i`. The piece with the largest
/// error (relative to the current tolerance) is bisected until the summed error estimate meets
/// `tol` in every channel. One error budget for the whole sum is what a pixel needs: its
/// radiance is the sum over lights and lit intervals. `known` is a part of the total computed
/// otherwise (e.g. the surface term); the relative tolerance applies to `known + Σ ∫ f_i`.
pub fn integrate_sum(
    f: &mut impl FnMut(usize, f64) -> Rgb,
    pieces: &[(usize, f64, f64)],
    tol: &Tolerance,
    known: Rgb,
) -> Integral {
    let mut heap = BinaryHeap::new();
    let mut value = Rgb::ZERO;
    let mut error = Rgb::ZERO;
    let mut evaluations = 0usize;
    for &(which, a, b) in pieces {
        if !(b > a) {
            continue;
        }
        let (v, e) = gauss_kronrod_15(&mut |x| f(which, x), a, b);
        evaluations += 1;
        value += v;
        error += e;
        heap.push(Piece { priority: e.max_element(), a, b, value: v, error: e, which });
    }
    let meets = |value: Rgb, error: Rgb| {
        let bound = (value + known).abs() * tol.relative + Rgb::splat(tol.absolute);
        error.cmple(bound).all()
    };
    while !meets(value, error) {
        if evaluations >= tol.max_intervals {
            return Integral { value, error, converged: false, intervals: evaluations };
        }
        let Some(piece) = heap.pop() else { break };
        let m = 0.5 * (piece.a + piece.b);
        if !(m > piece.a && m < piece.b) {
            // The interval cannot be split further in floating point; accept it.
            continue;
        }
        let mut g = |x| f(piece.which, x);
        let (v1, e1) = gauss_kronrod_15(&mut g, piece.a, m);
        let (v2, e2) = gauss_kronrod_15(&mut g, m, piece.b);
        evaluations += 2;
        value += v1 + v2 - piece.value;
        error += e1 + e2 - piece.error;
        error = error.max(Rgb::ZERO);
        // Weight each channel's error by its share of that channel's budget, so that a dim
        // channel is not starved by a bright one.
        let budget = ((value + known).abs() * tol.relative + Rgb::splat(tol.absolute)).max(Rgb::splat(1e-300));
        heap.push(Piece {
            priority: (e1 / budget).max_element(),
            a: piece.a,
            b: m,
            value: v1,
            error: e1,
            which: piece.which,
        });
        heap.push(Piece {
            priority: (e2 / budget).max_element(),
            a: m,
            b: piece.b,
            value: v2,
            error: e2,
            which: piece.which,
        });
    }
    Integral { value, error, converged: meets(value, error), intervals: evaluations }
}

/// Sun, Ramamoorthi, Narasimhan and Nayar (2005)'s dimensionless function
/// `F(a, b) = ∫_0^b exp(-a tan ξ) dξ`, for `a >= 0` and `0 <= b <= π/2`, by adaptive
/// Gauss-Kronrod to 1e-14 relative. The integrand is smooth but, for small `a`, falls from 1 to
/// 0 in a layer of width ~`a` below π/2, which a fixed rule would miss.
pub fn sun_f(a: f64, b: f64) -> f64 {
    let tol = Tolerance { relative: 1e-14, absolute: 1e-300, max_intervals: 100_000 };
    let r = integrate_sum(&mut |_, x: f64| Rgb::splat((-a * x.tan()).exp()), &[(0, 0.0, b)], &tol, Rgb::ZERO);
    r.value.x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        let v = gauss_legendre(|x| 7.0 * x.powi(15) - x.powi(6) + 2.0, -1.0, 2.0, 1);
        let exact = 7.0 / 16.0 * (2f64.powi(16) - 1.0) - (2f64.powi(7) + 1.0) / 7.0 + 6.0;
        assert!((v - exact).abs() < 1e-9 * exact.abs(), "{v} vs {exact}");
    }

    #[test]
    fn adaptive_resolves_a_sharp_peak() {
        // ∫_{-10}^{10} 1/(x² + w²) dx = (2/w) atan(10/w): a Lorentzian like the 1/s² peak.
        let w: f64 = 1e-3;
        let exact = 2.0 / w * (10.0f64 / w).atan();
        let tol = Tolerance { relative: 1e-8, absolute: 0.0, max_intervals: 100_000 };
        let r = integrate_sum(&mut |_, x| Rgb::splat(1.0 / (x * x + w * w)), &[(0, -10.0, 10.0)], &tol, Rgb::ZERO);
        assert!(r.converged);
        assert!(((r.value.x - exact) / exact).abs() < 1e-8, "{} vs {exact}", r.value.x);
    }

    #[test]
    fn adaptive_sum_of_pieces() {
        // ∫_0^1 e^x + ∫_2^3 e^x over two pieces of one integrand, and a second integrand.
        let tol = Tolerance { relative: 1e-12, absolute: 0.0, max_intervals: 1000 };
        let pieces = [(0, 0.0, 1.0), (0, 2.0, 3.0), (1, 0.0, 1.0)];
        let r = integrate_sum(
            &mut |i, x| if i == 0 { Rgb::splat(x.exp()) } else { Rgb::new(1.0, 2.0, 3.0) * x },
            &pieces,
            &tol,
            Rgb::ZERO,
        );
        let e = std::f64::consts::E;
        let exact = (e - 1.0) + (e.powi(3) - e.powi(2));
        assert!((r.value.x - (exact + 0.5)).abs() < 1e-10);
        assert!((r.value.z - (exact + 1.5)).abs() < 1e-10);
    }

    #[test]
    fn sun_f_limits() {
        // F(0, b) = b; F(a, b) ~ b - a b²/2 for small b (tan ξ ~ ξ).
        assert!((sun_f(0.0, 1.2) - 1.2).abs() < 1e-13);
        let (a, b) = (0.3, 1e-3);
        assert!((sun_f(a, b) - (b - a * b * b / 2.0)).abs() < 1e-10);
        // F(a, π/2) = ∫_0^∞ e^{-a x} / (1 + x²) dx is the auxiliary function f(a) of Abramowitz and
        // Stegun 5.2.6/5.2.12: f(1) = Ci(1) sin 1 + (π/2 - Si(1)) cos 1, with the tabulated
        // Ci(1) = 0.33740392290097, Si(1) = 0.94608307036718, gives 0.6214496242358134.
        let v = sun_f(1.0, std::f64::consts::FRAC_PI_2);
        assert!((v - 0.621_449_624_235_813).abs() < 1e-9, "{v}");
    }
}
