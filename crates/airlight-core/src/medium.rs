//! The uniform participating medium: extinction, albedo, phase, optional box bounds.
//!
//! Inside the bounds (everywhere when there are none) light is attenuated by
//! `exp(-sigma_t * length)` and scattered with `sigma_s = albedo * sigma_t`; outside it travels
//! through vacuum.
//!
//! Uses: `geometry`, `phase`; used by: `crate`, `scene`, `scene::validate`, `scene::validate::air`.

use crate::geometry::Aabb;
use crate::phase::Phase;
use crate::Rgb;
use glam::DVec3;

/// A homogeneous medium.
#[derive(Debug, Clone, PartialEq)]
pub struct Medium {
    /// Extinction coefficient per channel (1/m), >= 0.
    pub sigma_t: Rgb,
    /// Single-scattering albedo per channel, in [0, 1].
    pub albedo: Rgb,
    /// Phase function.
    pub phase: Phase,
    /// Axis-aligned box that holds the medium; `None` for an unbounded medium.
    pub bounds: Option<Aabb>,
}

impl Medium {
    /// Scattering coefficient `sigma_s = albedo * sigma_t` (1/m).
    pub fn sigma_s(&self) -> Rgb {
        self.albedo * self.sigma_t
    }

    /// Parameter interval `[t0, t1]` of the ray `o + t d` (t >= 0) inside the medium, or None.
    /// `t1` is infinite for an unbounded medium.
    pub fn ray_interval(&self, o: DVec3, d: DVec3) -> Option<(f64, f64)> {
        match &self.bounds {
            None => Some((0.0, f64::INFINITY)),
            Some(b) => b.ray_interval(o, d, 0.0, f64::INFINITY),
        }
    }

    /// Length (m) of the segment from `a` to `b` that lies inside the medium.
    pub fn length_inside(&self, a: DVec3, b: DVec3) -> f64 {
        let len = (b - a).length();
        match &self.bounds {
            None => len,
            Some(bx) => {
                if len == 0.0 {
                    return 0.0;
                }
                let d = (b - a) / len;
                bx.ray_interval(a, d, 0.0, len).map_or(0.0, |(t0, t1)| t1 - t0)
            }
        }
    }

    /// Length (m) of the path of a directional light, travelling along `w`, inside the medium
    /// before it reaches `x`: where the light enters the medium there is no attenuation before
    /// (method.md §1), and an unbounded medium attenuates nothing along it.
    pub fn directional_path_inside(&self, x: DVec3, w: DVec3) -> f64 {
        match &self.bounds {
            None => 0.0,
            Some(b) => b.ray_interval(x, -w, 0.0, f64::INFINITY).map_or(0.0, |(t0, t1)| t1 - t0),
        }
    }

    /// Transmittance `exp(-sigma_t * length)` per channel.
    pub fn transmittance(&self, length: f64) -> Rgb {
        (-self.sigma_t * length).exp()
    }
}
