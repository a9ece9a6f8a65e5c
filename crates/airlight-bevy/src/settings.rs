//! What a Bevy app sets: [`Airlight`] on a camera (the preset and the method), the medium the
//! light travels through, [`AirlightMedium`] (a resource: one air for the world), and the sky,
//! [`AirlightSky`] (a resource; none by default).
//!
//! Uses: nothing; used by: `crate`, `render`, `scene`.

use airlight_gpu::beams::quality::Quality;
use bevy::prelude::*;

/// Turns airlight on for a 3D camera: the beams of the world's point, spot and directional
/// lights in [`AirlightMedium`], with volumetric shadows cast by the world's meshes, composited
/// into the camera's HDR target after Bevy's main pass and before tone mapping.
///
/// The camera should render to an HDR target (add `Hdr`) without MSAA: the plugin turns MSAA off
/// on cameras that carry this component (airlight reads one depth sample per pixel).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Airlight {
    /// The beams' preset (default [`Quality::Interactive`]: within 1 % of airlight's reference on
    /// its bundled scenes; `High`: about 0.3 %; `Exact`: the check).
    pub quality: Quality,
    /// How the beams are integrated (default [`Method::Dobashi2002`]).
    pub method: Method,
}

impl Default for Airlight {
    fn default() -> Self {
        Airlight { quality: Quality::Interactive, method: Method::Dobashi2002 }
    }
}

/// The beams' method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Dobashi, Yamamoto and Nishita (2002) as airlight builds it: each ray's lit intervals from
    /// the shadow maps' min/max hierarchy, integrated with the precomputed scattering table (the
    /// `quality` preset's knobs).
    #[default]
    Dobashi2002,
    /// A ray march of `steps` steps per ray, equiangular about each point and spot light (Kulla
    /// and Fajardo 2012), reading the same shadow maps: the yardstick, and the way Bevy's own
    /// `VolumetricFog` works.
    Raymarch { steps: u32 },
}

/// The phase function of the medium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// The same in every direction, `1 / 4π`.
    Isotropic,
    /// Henyey and Greenstein (1941), asymmetry `g` in (-1, 1) (> 0: forward scattering, as haze
    /// and smoke).
    HenyeyGreenstein { g: f32 },
    /// Rayleigh scattering by particles much smaller than the wavelength, `3 / 16π (1 + cos²θ)`.
    Rayleigh,
}

/// The participating medium the world's lights scatter in (one for the world).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct AirlightMedium {
    /// Extinction coefficient σ_t per channel (1/m, >= 0; default 0.05: light loses 5 % a metre).
    pub extinction: Vec3,
    /// Single-scattering albedo per channel, in [0, 1] (default 0.9): σ_s = albedo · σ_t.
    pub albedo: Vec3,
    /// Default Henyey-Greenstein with g = 0.3.
    pub phase: Phase,
    /// The box (m, world space) that holds the medium; None (default) fills the world.
    pub bounds: Option<(Vec3, Vec3)>,
}

impl Default for AirlightMedium {
    fn default() -> Self {
        AirlightMedium {
            extinction: Vec3::splat(0.05),
            albedo: Vec3::splat(0.9),
            phase: Phase::HenyeyGreenstein { g: 0.3 },
            bounds: None,
        }
    }
}

impl AirlightMedium {
    /// The medium as airlight's core holds it, or an error naming the field out of range.
    pub fn to_core(&self) -> Result<airlight_core::medium::Medium, String> {
        let d = |v: Vec3| glam::DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        if !(self.extinction.is_finite() && self.extinction.min_element() >= 0.0) {
            return Err(format!("AirlightMedium.extinction must be finite and >= 0 (1/m), got {}", self.extinction));
        }
        if !(self.albedo.is_finite() && self.albedo.min_element() >= 0.0 && self.albedo.max_element() <= 1.0) {
            return Err(format!("AirlightMedium.albedo must be in [0, 1], got {}", self.albedo));
        }
        let phase = match self.phase {
            Phase::Isotropic => airlight_core::phase::Phase::Isotropic,
            Phase::Rayleigh => airlight_core::phase::Phase::Rayleigh,
            Phase::HenyeyGreenstein { g } if g.abs() < 1.0 => {
                airlight_core::phase::Phase::HenyeyGreenstein { g: g as f64 }
            }
            Phase::HenyeyGreenstein { g } => {
                return Err(format!("AirlightMedium.phase: g must be in (-1, 1), got {g}"));
            }
        };
        let bounds = match self.bounds {
            None => None,
            Some((lo, hi)) if lo.cmplt(hi).all() && lo.is_finite() && hi.is_finite() => {
                Some(airlight_core::geometry::Aabb { min: d(lo), max: d(hi) })
            }
            Some((lo, hi)) => {
                return Err(format!("AirlightMedium.bounds: the max corner must exceed the min on every axis, got {lo} .. {hi}"));
            }
        };
        Ok(airlight_core::medium::Medium { sigma_t: d(self.extinction), albedo: d(self.albedo), phase, bounds })
    }
}

/// The Earth's sky seen from the ground (airlight's fused sky: single scattering by Rayleigh
/// and Mie particles and ozone absorption, Bruneton and Neyret 2008's Earth, with airlight's
/// multiple-scattering term), drawn behind the world's geometry where Bevy drew nothing, with the
/// first `DirectionalLight` (by entity) as the sun: its direction, and its illuminance as the
/// sun's at the top of the atmosphere. The sun's light on the medium and the meshes is
/// attenuated by the air down to the medium (sun shafts under the sky). The world's y = 0 is
/// the ground (the planet's centre lies 6 360 km below). Insert the resource to turn it on
/// (`AirlightSky::default()`).
#[derive(Resource, Clone, Copy, Debug, PartialEq, Default)]
pub struct AirlightSky {
    /// Add every order of scattering beyond the first through Hillaire (2020)'s small table
    /// (airlight's `multiple_scattering`; default false, the paper's single scattering): the
    /// twilight and the shadowed sky brighter, as Bevy's own `Atmosphere` draws them.
    pub multiple_scattering: bool,
}
