//! The air of a scene file: `[medium]` (with its phase function), `[atmosphere]` and `[sun]`,
//! each checked field by field into `airlight_core`'s media. Methods of the scene's validator
//! (`super`); uses the raw tables (`scene::raw`) and the physics modules.
//!
//! Uses: `atmosphere`, `error`, `geometry`, `medium`, `phase`, `scene::raw`, `scene::validate`;
//! used by: `scene::validate`.

use super::{Validator, R};
use crate::atmosphere::{Atmosphere, Mie, Ozone, Rayleigh, Sun};
use crate::error::unknown_name;
use crate::geometry::Aabb;
use crate::medium::Medium;
use crate::phase::Phase;
use crate::scene::raw::*;
use crate::Rgb;

impl Validator<'_> {
    pub(super) fn medium(&self, m: &RawMedium) -> R<Medium> {
        let sigma_t = self.non_negative("medium.sigma_t", m.sigma_t)?;
        let albedo = self.unit_interval("medium.albedo", m.albedo.unwrap_or([1.0, 1.0, 1.0]))?;
        let phase = match &m.phase {
            None => Phase::Isotropic,
            Some(p) => self.phase("medium.phase", p)?,
        };
        let bounds = match &m.bounds {
            None => None,
            Some(b) => {
                let min = self.vec3("medium.bounds.min", b.min)?;
                let max = self.vec3("medium.bounds.max", b.max)?;
                if !min.cmplt(max).all() {
                    return Err(self.err(
                        "medium.bounds.max",
                        format!(
                            "must be greater than medium.bounds.min on every axis, got min {:?} max {:?}",
                            b.min, b.max
                        ),
                    ));
                }
                Some(Aabb::new(min, max))
            }
        };
        Ok(Medium { sigma_t, albedo, phase, bounds })
    }

    pub(super) fn phase(&self, field: &str, p: &RawPhase) -> R<Phase> {
        let g_field = format!("{field}.g");
        let model_field = format!("{field}.model");
        let g = |this: &Self| -> R<f64> {
            let g = this.finite(&g_field, this.required(&g_field, p.g, &format!("the {} phase function", p.model))?)?;
            if !(g > -1.0 && g < 1.0) {
                return Err(this.err(&g_field, format!("must be in (-1, 1), got {g}")));
            }
            Ok(g)
        };
        Ok(match p.model.as_str() {
            "isotropic" | "rayleigh" => {
                self.unused(&g_field, &p.g, &format!("the {} phase function", p.model))?;
                if p.model == "isotropic" {
                    Phase::Isotropic
                } else {
                    Phase::Rayleigh
                }
            }
            "henyey-greenstein" => Phase::HenyeyGreenstein { g: g(self)? },
            "schlick" => Phase::Schlick { g: g(self)? },
            "cornette-shanks" => Phase::CornetteShanks { g: g(self)? },
            other => {
                return Err(self.err(
                    &model_field,
                    unknown_name(other, &["isotropic", "rayleigh", "henyey-greenstein", "schlick", "cornette-shanks"]),
                ))
            }
        })
    }

    /// `[atmosphere]`: the preset's values (the Earth's) where given, every field overriding it.
    pub(super) fn atmosphere(&self, a: &RawAtmosphere) -> R<Atmosphere> {
        let base = match a.preset.as_deref() {
            Some("earth") => Some(Atmosphere::earth()),
            Some(other) => return Err(self.err("atmosphere.preset", unknown_name(other, &["earth"]))),
            None => None,
        };
        let what = "an atmosphere without a preset";
        let pick = |field: &str, v: Option<f64>, d: Option<f64>| -> R<f64> {
            let x = self.required(field, v.or(d), what)?;
            let x = self.finite(field, x)?;
            if !(x > 0.0) {
                return Err(self.err(field, format!("must be > 0, got {x}")));
            }
            Ok(x)
        };
        let pick3 = |field: &str, v: Option<V3>, d: Option<Rgb>| -> R<Rgb> {
            match v {
                Some(v) => self.non_negative(field, v),
                None => self.required(field, d, what),
            }
        };
        let bottom_radius = pick("atmosphere.bottom_radius", a.bottom_radius, base.map(|b| b.bottom_radius))?;
        let top_radius = pick("atmosphere.top_radius", a.top_radius, base.map(|b| b.top_radius))?;
        if top_radius <= bottom_radius {
            return Err(self.err(
                "atmosphere.top_radius",
                format!("must be greater than atmosphere.bottom_radius ({bottom_radius}), got {top_radius}"),
            ));
        }
        let r = a.rayleigh.as_ref();
        let rayleigh = Rayleigh {
            scattering: pick3(
                "atmosphere.rayleigh.scattering",
                r.and_then(|r| r.scattering),
                base.map(|b| b.rayleigh.scattering),
            )?,
            scale_height: pick(
                "atmosphere.rayleigh.scale_height",
                r.and_then(|r| r.scale_height),
                base.map(|b| b.rayleigh.scale_height),
            )?,
        };
        let m = a.mie.as_ref();
        let mie = Mie {
            scattering: pick3(
                "atmosphere.mie.scattering",
                m.and_then(|m| m.scattering),
                base.map(|b| b.mie.scattering),
            )?,
            extinction: pick3(
                "atmosphere.mie.extinction",
                m.and_then(|m| m.extinction),
                base.map(|b| b.mie.extinction),
            )?,
            scale_height: pick(
                "atmosphere.mie.scale_height",
                m.and_then(|m| m.scale_height),
                base.map(|b| b.mie.scale_height),
            )?,
            phase: match m.and_then(|m| m.phase.as_ref()) {
                Some(p) => self.phase("atmosphere.mie.phase", p)?,
                None => self.required("atmosphere.mie.phase", base.map(|b| b.mie.phase), what)?,
            },
        };
        if mie.extinction.cmplt(mie.scattering).any() {
            return Err(self.err(
                "atmosphere.mie.extinction",
                format!(
                    "must be >= atmosphere.mie.scattering in every channel (extinction = scattering + absorption), got extinction {:?} and scattering {:?}",
                    mie.extinction.to_array(),
                    mie.scattering.to_array()
                ),
            ));
        }
        let o = a.ozone.as_ref();
        let ozone = Ozone {
            absorption: pick3(
                "atmosphere.ozone.absorption",
                o.and_then(|o| o.absorption),
                base.map(|b| b.ozone.absorption),
            )?,
            peak_altitude: {
                let field = "atmosphere.ozone.peak_altitude";
                let x = self.required(
                    field,
                    o.and_then(|o| o.peak_altitude).or(base.map(|b| b.ozone.peak_altitude)),
                    what,
                )?;
                self.finite(field, x)?
            },
            half_width: pick(
                "atmosphere.ozone.half_width",
                o.and_then(|o| o.half_width),
                base.map(|b| b.ozone.half_width),
            )?,
        };
        let ground_albedo = match a.ground_albedo {
            Some(v) => self.unit_interval("atmosphere.ground_albedo", v)?,
            None => self.required("atmosphere.ground_albedo", base.map(|b| b.ground_albedo), what)?,
        };
        Ok(Atmosphere {
            bottom_radius,
            top_radius,
            rayleigh,
            mie,
            ozone,
            ground_albedo,
            multiple_scattering: a.multiple_scattering.unwrap_or(false),
            aerial_perspective: a.aerial_perspective.unwrap_or(false),
        })
    }

    /// `[sun]`: position in the sky of the origin, and the Earth's irradiance and size unless
    /// given.
    pub(super) fn sun(&self, s: &RawSun) -> R<Sun> {
        let e = self.finite("sun.elevation_deg", s.elevation_deg)?;
        if !(-90.0..=90.0).contains(&e) {
            return Err(self.err("sun.elevation_deg", format!("must be in [-90, 90], got {e}")));
        }
        let az = self.finite("sun.azimuth_deg", s.azimuth_deg.unwrap_or(0.0))?;
        let earth = Atmosphere::earth_sun(Sun::direction_from(e, az));
        let irradiance = match s.irradiance {
            Some(v) => self.non_negative("sun.irradiance", v)?,
            None => earth.irradiance,
        };
        let angular_radius = self.finite("sun.angular_radius", s.angular_radius.unwrap_or(earth.angular_radius))?;
        if !(angular_radius > 0.0 && angular_radius < 0.2) {
            return Err(self.err("sun.angular_radius", format!("must be in (0, 0.2) radians, got {angular_radius}")));
        }
        Ok(Sun { direction: earth.direction, irradiance, angular_radius })
    }
}
