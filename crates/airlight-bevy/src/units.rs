//! Bevy's photometric light units against airlight's radiometric ones.
//!
//! Bevy gives a point or spot light's *luminous power* Φ in lumens and spreads it over the whole
//! sphere whatever a spot's cone (`bevy_pbr`'s light extraction divides by 4π: the luminous
//! intensity is Φ / 4π candela), and a directional light's *illuminance* E in lux. airlight's
//! lights are a radiant intensity in W/sr (a spot's on its axis) and an irradiance in W/m².
//! Between the two stands the luminous efficacy of 683 lm/W, exact at 555 nm by the SI
//! definition of the candela (BIPM, SI Brochure, 9th ed., 2019, §2.3.1): airlight's channels are
//! taken as radiometric quantities weighted so that one watt is 683 lumens, the convention of
//! renderers that pair photometric lights with an RGB medium (Bevy's own shaders carry lumens
//! and lux through to cd/m² with no spectrum).
//!
//! - point and spot: I = Φ / (4π · 683) W/sr per lumen of luminous power;
//! - directional: E_e = E / 683 W/m² per lux;
//! - what leaves: airlight's radiance L (W sr⁻¹ m⁻²) is a luminance of 683 L cd/m²; Bevy's HDR
//!   target holds luminance times the camera's exposure (`Exposure::exposure()`, 2^-EV100 / 1.2),
//!   so the plugin hands airlight its lights already multiplied by `683 · exposure` and the beams
//!   land in the target's own units (the medium is linear in the lights' power).
//!
//! Uses: nothing; used by: `crate`, `headless`, `lights`, `render`, `scene`.

use std::f64::consts::PI;

/// Lumens per watt at 555 nm, the photometric definition of the candela.
pub const LUMENS_PER_WATT: f64 = 683.0;

/// A Bevy point or spot light's luminous power (lm) as airlight's radiant intensity (W/sr):
/// `Φ / (4π · 683)`.
pub fn intensity_from_lumens(lumens: f64) -> f64 {
    lumens / (4.0 * PI * LUMENS_PER_WATT)
}

/// The inverse of [`intensity_from_lumens`]: the lumens a Bevy light needs to be a radiant
/// intensity of `w_per_sr` W/sr.
pub fn lumens_from_intensity(w_per_sr: f64) -> f64 {
    w_per_sr * 4.0 * PI * LUMENS_PER_WATT
}

/// A Bevy directional light's illuminance (lx) as airlight's irradiance (W/m²): `E / 683`.
pub fn irradiance_from_lux(lux: f64) -> f64 {
    lux / LUMENS_PER_WATT
}

/// The inverse of [`irradiance_from_lux`].
pub fn lux_from_irradiance(w_per_m2: f64) -> f64 {
    w_per_m2 * LUMENS_PER_WATT
}

/// What one unit of airlight's radiance (W sr⁻¹ m⁻²) is in Bevy's HDR target for a camera of
/// `exposure` (Bevy's `Exposure::exposure()`, dimensionless): `683 · exposure`.
pub fn target_per_radiance(exposure: f64) -> f64 {
    LUMENS_PER_WATT * exposure
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed forms: 4π · 683 lm of a point light is 1 W/sr; 683 lx is 1 W/m²; each
    /// inverse undoes its conversion; and a typical 800 lm bulb is 0.093 W/sr.
    #[test]
    fn lumens_and_lux_against_closed_forms() {
        assert!((intensity_from_lumens(4.0 * PI * 683.0) - 1.0).abs() < 1e-12);
        assert!((irradiance_from_lux(683.0) - 1.0).abs() < 1e-12);
        for x in [1e-3, 1.0, 800.0, 1e5] {
            assert!((lumens_from_intensity(intensity_from_lumens(x)) - x).abs() < 1e-9 * x);
            assert!((lux_from_irradiance(irradiance_from_lux(x)) - x).abs() < 1e-9 * x);
        }
        assert!((intensity_from_lumens(800.0) - 0.0932).abs() < 1e-4, "{}", intensity_from_lumens(800.0));
        // Bevy's default exposure (EV100 9.7, `Exposure::BLENDER`): 2^-9.7 / 1.2.
        let blender = 2f64.powf(-9.7) / 1.2;
        assert!((target_per_radiance(blender) - 0.684303).abs() < 1e-5, "{}", target_per_radiance(blender));
    }
}
