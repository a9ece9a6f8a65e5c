//! The atmosphere's constants and its coefficients at an altitude.
//!
//! Uses: `phase`; used by: `atmosphere`.

use crate::phase::Phase;
use crate::Rgb;
use glam::DVec3;

/// Rayleigh (air molecule) scattering: `β_R(h) = scattering · exp(-h / scale_height)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rayleigh {
    /// Scattering coefficient at the ground, per channel (1/m); extinction equals it.
    pub scattering: Rgb,
    /// Scale height (m).
    pub scale_height: f64,
}

/// Mie (aerosol) scattering: density `exp(-h / scale_height)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mie {
    /// Scattering coefficient at the ground (1/m).
    pub scattering: Rgb,
    /// Extinction coefficient at the ground (1/m), >= scattering (the rest is absorbed).
    pub extinction: Rgb,
    /// Scale height (m).
    pub scale_height: f64,
    pub phase: Phase,
}

/// Ozone absorption: density a tent, 1 at `peak_altitude`, falling linearly to 0 at
/// `peak_altitude ± half_width`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ozone {
    /// Absorption coefficient at the peak (1/m).
    pub absorption: Rgb,
    /// Altitude of the peak (m).
    pub peak_altitude: f64,
    /// Half width of the tent (m).
    pub half_width: f64,
}

/// The atmosphere of a planet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    /// Radius of the ground (m).
    pub bottom_radius: f64,
    /// Radius of the top of the atmosphere (m); nothing scatters above it.
    pub top_radius: f64,
    pub rayleigh: Rayleigh,
    pub mie: Mie,
    pub ozone: Ozone,
    /// Lambertian reflectance of the ground.
    pub ground_albedo: Rgb,
    /// Beyond the paper: add multiple scattering (`multiple::MultipleScattering`); default
    /// off, since it changes the single-scattering answer.
    pub multiple_scattering: bool,
    /// Beyond the paper: the air between the camera and a scene's surfaces scatters and
    /// attenuates (sun-shaft scenes); default off.
    pub aerial_perspective: bool,
}

/// The sun: a distant disc of uniform radiance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sun {
    /// Unit vector towards the sun.
    pub direction: DVec3,
    /// Irradiance at the top of the atmosphere, perpendicular to the sun's rays, per channel
    /// (the Earth preset gives spectral irradiance in W m⁻² nm⁻¹ at 680, 550, 440 nm; images
    /// are then spectral radiance in W m⁻² sr⁻¹ nm⁻¹).
    pub irradiance: Rgb,
    /// Angular radius of the disc (rad).
    pub angular_radius: f64,
}

impl Sun {
    /// The direction towards a sun at `elevation_deg` above the horizon of the origin and at
    /// `azimuth_deg` (0 towards -z, 90 towards +x).
    pub fn direction_from(elevation_deg: f64, azimuth_deg: f64) -> DVec3 {
        let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
        DVec3::new(a.sin() * e.cos(), e.sin(), -a.cos() * e.cos())
    }

    /// Radiance of the disc (irradiance over its solid angle `2π (1 - cos α)`).
    pub fn disc_radiance(&self) -> Rgb {
        self.irradiance / (2.0 * std::f64::consts::PI * (1.0 - self.angular_radius.cos()))
    }
}

impl Atmosphere {
    /// The Earth (method.md §3; Bruneton 2017, Hillaire 2020): radii 6 360 / 6 420 km,
    /// Rayleigh 5.802, 13.558, 33.1 e-6 /m with H = 8 km, Mie 3.996e-6 scattering and 4.44e-6
    /// extinction with H = 1.2 km and a Cornette-Shanks phase of g = 0.8, ozone 0.65, 1.881,
    /// 0.085 e-6 /m in a tent from 10 to 40 km peaking at 25 km, ground albedo 0.1.
    pub fn earth() -> Atmosphere {
        Atmosphere {
            bottom_radius: 6_360_000.0,
            top_radius: 6_420_000.0,
            rayleigh: Rayleigh { scattering: Rgb::new(5.802e-6, 13.558e-6, 33.1e-6), scale_height: 8000.0 },
            mie: Mie {
                scattering: Rgb::splat(3.996e-6),
                extinction: Rgb::splat(4.44e-6),
                scale_height: 1200.0,
                phase: Phase::CornetteShanks { g: 0.8 },
            },
            ozone: Ozone {
                absorption: Rgb::new(0.65e-6, 1.881e-6, 0.085e-6),
                peak_altitude: 25_000.0,
                half_width: 15_000.0,
            },
            ground_albedo: Rgb::splat(0.1),
            multiple_scattering: false,
            aerial_perspective: false,
        }
    }

    /// The Earth's sun (method.md §3): irradiance 1.474, 1.8504, 1.91198 W m⁻² nm⁻¹, angular
    /// radius 0.004675 rad.
    pub fn earth_sun(direction: DVec3) -> Sun {
        Sun { direction, irradiance: Rgb::new(1.474, 1.8504, 1.91198), angular_radius: 0.004675 }
    }

    /// The planet's centre (m).
    pub fn center(&self) -> DVec3 {
        DVec3::new(0.0, -self.bottom_radius, 0.0)
    }

    /// Altitude of `x` above the ground (m).
    pub fn altitude(&self, x: DVec3) -> f64 {
        (x - self.center()).length() - self.bottom_radius
    }

    /// Rayleigh density `exp(-h / H_R)` (0 above the top).
    pub fn rayleigh_density(&self, h: f64) -> f64 {
        if h > self.top_radius - self.bottom_radius {
            return 0.0;
        }
        (-h / self.rayleigh.scale_height).exp()
    }

    /// Mie density `exp(-h / H_M)` (0 above the top).
    pub fn mie_density(&self, h: f64) -> f64 {
        if h > self.top_radius - self.bottom_radius {
            return 0.0;
        }
        (-h / self.mie.scale_height).exp()
    }

    /// Ozone density: `max(0, 1 - |h - peak| / half_width)`.
    pub fn ozone_density(&self, h: f64) -> f64 {
        (1.0 - (h - self.ozone.peak_altitude).abs() / self.ozone.half_width).max(0.0)
    }

    /// Extinction coefficient at altitude `h` (1/m): Rayleigh + Mie extinction + ozone.
    pub fn extinction(&self, h: f64) -> Rgb {
        self.rayleigh.scattering * self.rayleigh_density(h)
            + self.mie.extinction * self.mie_density(h)
            + self.ozone.absorption * self.ozone_density(h)
    }

    /// Scattering coefficient times phase at altitude `h` for the cosine `cos` between the
    /// sun's direction of travel and the direction towards the viewer (1/(m sr)).
    pub fn scattering_phase(&self, h: f64, cos: f64) -> Rgb {
        self.rayleigh.scattering * (self.rayleigh_density(h) * crate::phase::rayleigh(cos))
            + self.mie.scattering * (self.mie_density(h) * self.mie.phase.eval(cos))
    }

    /// Altitudes where the extinction has a kink (the ozone tent's corners), for cutting
    /// integration pieces.
    pub fn kink_altitudes(&self) -> [f64; 3] {
        let o = &self.ozone;
        [o.peak_altitude - o.half_width, o.peak_altitude, o.peak_altitude + o.half_width]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Earth constants of method.md §3, pinned (a swap of Mie scattering and extinction,
    /// or of channels, fails here).
    #[test]
    fn earth_constants() {
        let a = Atmosphere::earth();
        assert_eq!((a.bottom_radius, a.top_radius), (6_360_000.0, 6_420_000.0));
        assert_eq!(a.rayleigh.scattering, Rgb::new(5.802e-6, 13.558e-6, 33.1e-6));
        assert_eq!(a.rayleigh.scale_height, 8000.0);
        assert_eq!((a.mie.scattering, a.mie.extinction), (Rgb::splat(3.996e-6), Rgb::splat(4.44e-6)));
        assert!(a.mie.extinction.cmpge(a.mie.scattering).all());
        assert_eq!(a.mie.scale_height, 1200.0);
        assert_eq!(a.mie.phase, Phase::CornetteShanks { g: 0.8 });
        assert_eq!(a.ozone.absorption, Rgb::new(0.65e-6, 1.881e-6, 0.085e-6));
        assert_eq!((a.ozone_density(10_000.0), a.ozone_density(25_000.0), a.ozone_density(40_000.0)), (0.0, 1.0, 0.0));
        assert_eq!(a.ground_albedo, Rgb::splat(0.1));
        let s = Atmosphere::earth_sun(DVec3::Y);
        assert_eq!((s.irradiance, s.angular_radius), (Rgb::new(1.474, 1.8504, 1.91198), 0.004675));
    }

    #[test]
    fn sun_direction_convention() {
        // Azimuth 0 looks towards -z, 90 towards +x; elevation 90 is the zenith.
        assert!((Sun::direction_from(0.0, 0.0) - DVec3::NEG_Z).length() < 1e-12);
        assert!((Sun::direction_from(0.0, 90.0) - DVec3::X).length() < 1e-12);
        assert!((Sun::direction_from(90.0, 37.0) - DVec3::Y).length() < 1e-12);
        // The disc's radiance times its solid angle is the irradiance.
        let s = Atmosphere::earth_sun(DVec3::Y);
        let omega = 2.0 * std::f64::consts::PI * (1.0 - s.angular_radius.cos());
        assert!(((s.disc_radiance() * omega) - s.irradiance).abs().max_element() < 1e-12);
    }
}
