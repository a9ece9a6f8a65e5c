//! The paper's rule for the number of sub-planes of a slab (Dobashi et al. 2002): sample the
//! illumination component on `m_k` sub-planes so that each contributes about the same amount,
//! `intensity_k / m_k <= ε`, with `intensity_k` the slab's scattered intensity estimated from
//! the scattering table.
//!
//! Uses: nothing; used by: `tables`.

/// `m_k = clamp(ceil(intensity / epsilon), 1, cap)`: the fewest sub-planes with
/// `intensity / m_k <= epsilon`, at least one, at most `cap`.
pub fn sub_plane_count(intensity: f64, epsilon: f64, cap: u32) -> u32 {
    assert!(epsilon > 0.0 && cap >= 1, "epsilon must be positive and the cap at least 1");
    if !(intensity > 0.0) {
        return 1;
    }
    let m = (intensity / epsilon).ceil();
    if m >= cap as f64 {
        cap
    } else {
        (m as u32).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubling_the_intensity_doubles_the_count_up_to_the_cap() {
        let eps = 0.01;
        for base in [0.03, 0.05, 0.08, 0.2] {
            let m = sub_plane_count(base, eps, 64);
            assert!(base / m as f64 <= eps);
            assert_eq!(sub_plane_count(2.0 * base, eps, 64), (2 * m).min(64));
        }
        assert_eq!(sub_plane_count(100.0, eps, 64), 64);
        assert_eq!(sub_plane_count(0.0, eps, 64), 1);
        assert_eq!(sub_plane_count(1e-9, eps, 64), 1);
    }
}
