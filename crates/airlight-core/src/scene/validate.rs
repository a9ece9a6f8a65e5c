//! From the raw TOML structures to a checked [`Scene`]: every number finite, every coefficient
//! in range, every vector usable, every asset loaded. The first problem found is returned as an
//! [`InputError`] naming the file, the field and its line.

use super::locate::{line_of, path_at, Locator};
use super::raw::*;
use super::{Object, ObjectShape, RenderSettings, Scene};
use crate::assets::{AssetSource, FileSystem};
use crate::atmosphere::{Atmosphere, Mie, Ozone, Rayleigh, Sun};
use crate::camera::Camera;
use crate::error::InputError;
use crate::geometry::mesh::{placement, read_gltf, triangles_from_bytes};
use crate::geometry::Aabb;
use crate::light::{default_up, Light, LightFrame, OrthoMap};
use crate::limits::{self, MAX_MAGNITUDE};
use crate::medium::Medium;
use crate::phase::Phase;
use crate::texture::Texture;
use crate::Rgb;
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Tone maps for the PNG display copy.
pub const TONEMAPS: &[&str] = &["aces", "reinhard", "clamp"];
/// Largest image side, in pixels.
pub const MAX_SIZE: i64 = 16384;

/// Parses and validates scene text read from `path` (used for messages and to resolve assets,
/// which are read from the file system).
pub fn parse(path: &Path, text: &str) -> Result<Scene, InputError> {
    parse_with(path, text, &FileSystem)
}

/// [`parse`] with the assets read from `assets`: [`crate::assets::Confined`] to one tree, or
/// bundled into the program (the web page).
pub fn parse_with(path: &Path, text: &str, assets: &dyn AssetSource) -> Result<Scene, InputError> {
    let raw: RawScene = toml::from_str(text).map_err(|e| toml_error(path, text, &e))?;
    let mut v = Validator { path, locate: Locator::new(text), assets, warnings: Vec::new() };
    v.scene(raw)
}

/// [`parse_with`] for scene text the program made up (a glTF given alone): its messages name
/// `path` and the field, without line numbers, which would point into text the reader never
/// saw.
pub(crate) fn parse_generated(path: &Path, text: &str, assets: &dyn AssetSource) -> Result<Scene, InputError> {
    let raw: RawScene = toml::from_str(text).map_err(|e| InputError::new(path, "", e.message().trim()))?;
    let mut v = Validator { path, locate: Locator::lineless(text), assets, warnings: Vec::new() };
    v.scene(raw)
}

/// Turns a TOML or serde error into one line with the field path, the line and, for unknown
/// keys, the nearest known key.
fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> InputError {
    let (line, field) = match e.span() {
        Some(span) => (Some(line_of(text, span.start)), path_at(text, span.start)),
        None => (None, String::new()),
    };
    let mut message = e.message().trim().to_string();
    // Name the key a duplicate is of (the parser says only "duplicate key").
    if message.starts_with("duplicate key") {
        if let Some(key) = e.span().and_then(|s| text.get(s)).map(str::trim).filter(|k| !k.is_empty()) {
            message = format!("duplicate key `{}`", crate::error::one_line(key, 80));
        }
    }
    if let Some(rest) = message.strip_prefix("unknown field `") {
        if let Some((name, expected)) = rest.split_once('`') {
            let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
            let best =
                candidates.iter().map(|c| (strsim::jaro_winkler(name, c), *c)).max_by(|a, b| a.0.total_cmp(&b.0));
            message = match best {
                Some((score, c)) if score > 0.7 => format!("unknown field `{name}`; did you mean `{c}`?"),
                _ => format!("unknown field `{name}`; expected one of {}", candidates.join(", ")),
            };
        }
    }
    InputError { file: path.to_path_buf(), line, field, message }
}

struct Validator<'a> {
    path: &'a Path,
    /// The text parsed once, to put lines on errors and warnings.
    locate: Locator<'a>,
    assets: &'a dyn AssetSource,
    warnings: Vec<String>,
}

type R<T> = Result<T, InputError>;

impl Validator<'_> {
    fn err(&self, field: &str, message: impl Into<String>) -> InputError {
        InputError::new(self.path, field, message).at_line(self.locate.line_of_path(field))
    }

    fn warn(&mut self, field: &str, message: &str) {
        let line = self.locate.line_of_path(field).map(|l| format!(":{l}")).unwrap_or_default();
        let field = if field.is_empty() { String::new() } else { format!(" {field}:") };
        self.warnings.push(format!("{}{line}:{field} {message}", self.path.display()));
    }

    fn finite(&self, field: &str, x: f64) -> R<f64> {
        if !x.is_finite() {
            return Err(self.err(field, format!("must be a finite number, got {x}")));
        }
        if x.abs() > MAX_MAGNITUDE {
            return Err(self.err(field, limits::past("its magnitude", x.abs(), MAX_MAGNITUDE)));
        }
        Ok(x)
    }

    fn vec3(&self, field: &str, v: V3) -> R<DVec3> {
        for (i, x) in v.iter().enumerate() {
            if !x.is_finite() {
                return Err(self.err(field, format!("component {i} must be a finite number, got {x}")));
            }
            if x.abs() > MAX_MAGNITUDE {
                return Err(
                    self.err(field, limits::past(&format!("component {i}'s magnitude"), x.abs(), MAX_MAGNITUDE))
                );
            }
        }
        Ok(DVec3::from_array(v))
    }

    fn non_negative(&self, field: &str, v: V3) -> R<Rgb> {
        let c = self.vec3(field, v)?;
        if c.min_element() < 0.0 {
            return Err(self.err(field, format!("must not be negative, got {v:?}")));
        }
        Ok(c)
    }

    fn unit_interval(&self, field: &str, v: V3) -> R<Rgb> {
        let c = self.non_negative(field, v)?;
        if c.max_element() > 1.0 {
            return Err(self.err(field, format!("must be in [0, 1] (an albedo above 1 creates energy), got {v:?}")));
        }
        Ok(c)
    }

    fn direction(&self, field: &str, v: V3) -> R<DVec3> {
        let d = self.vec3(field, v)?;
        if d.length() < 1e-12 {
            return Err(self.err(field, "must not be a zero-length vector"));
        }
        Ok(d.normalize())
    }

    fn required<T>(&self, field: &str, v: Option<T>, what: &str) -> R<T> {
        v.ok_or_else(|| self.err(field, format!("missing field, required for {what}")))
    }

    fn unused<T>(&self, field: &str, v: &Option<T>, what: &str) -> R<()> {
        match v {
            Some(_) => Err(self.err(field, format!("does not apply to {what}"))),
            None => Ok(()),
        }
    }

    /// Refuses the first present field of `fields` (name, present) as not applying to `what`.
    fn none_of(&self, f: &dyn Fn(&str) -> String, fields: &[(&str, bool)], what: &str) -> R<()> {
        match fields.iter().find(|(_, present)| *present) {
            Some((name, _)) => Err(self.err(&f(name), format!("does not apply to {what}"))),
            None => Ok(()),
        }
    }

    fn asset(&self, name: &str) -> PathBuf {
        let base = self.path.parent().unwrap_or(Path::new("."));
        base.join(name)
    }

    fn scene(&mut self, raw: RawScene) -> R<Scene> {
        let gltf = match &raw.gltf {
            Some(g) => Some(self.gltf(g)?),
            None => None,
        };
        let camera = match (&raw.camera, gltf.as_ref().and_then(|g| g.camera)) {
            (Some(c), _) => self.camera(c)?,
            (None, Some(c)) => c,
            (None, None) => {
                return Err(
                    self.err("camera", "is required (a [camera] table, or a [gltf] file with a perspective camera)")
                )
            }
        };
        let medium = match &raw.medium {
            Some(m) => self.medium(m)?,
            None => Medium { sigma_t: Rgb::ZERO, albedo: Rgb::ZERO, phase: Phase::Isotropic, bounds: None },
        };
        let background = match &raw.background {
            Some(b) => self.non_negative("background.radiance", b.radiance)?,
            None => Rgb::ZERO,
        };
        let mut lights = Vec::new();
        for (i, l) in raw.lights.iter().enumerate() {
            lights.push(self.light(i, l)?);
        }
        let mut objects = Vec::new();
        let mut triangles = 0usize;
        for (i, o) in raw.objects.iter().enumerate() {
            let object = self.object(i, o)?;
            if let ObjectShape::Mesh { triangles: t, .. } = &object.shape {
                triangles += t.len();
                if triangles > limits::MAX_TRIANGLES {
                    return Err(self.err(
                        &format!("objects[{i}].file"),
                        limits::past("the scene's triangle count", triangles, limits::MAX_TRIANGLES),
                    ));
                }
            }
            objects.push(object);
        }
        if let Some(g) = gltf {
            for (field, message) in &g.warnings {
                self.warn(&format!("gltf.{field}"), message);
            }
            triangles += g
                .objects
                .iter()
                .map(|o| match &o.shape {
                    ObjectShape::Mesh { triangles, .. } => triangles.len(),
                    _ => 0,
                })
                .sum::<usize>();
            if triangles > limits::MAX_TRIANGLES {
                return Err(
                    self.err("gltf.file", limits::past("the scene's triangle count", triangles, limits::MAX_TRIANGLES))
                );
            }
            objects.extend(g.objects);
            lights.extend(g.lights);
        }
        let render = self.render(raw.render.as_ref())?;
        let atmosphere = match &raw.atmosphere {
            Some(a) => Some(self.atmosphere(a)?),
            None => None,
        };
        let sun = match &raw.sun {
            Some(s) => Some(self.sun(s)?),
            None => None,
        };
        if let Some(atm) = &atmosphere {
            let Some(sun) = &sun else {
                return Err(self.err("sun", "is required with [atmosphere]"));
            };
            if !lights.is_empty() {
                return Err(self.err("lights", "cannot be combined with [atmosphere]: the sun is its light"));
            }
            // Sun shafts: with a medium (haze) or objects under the sky, the sun shines on them
            // as a directional light, attenuated by the air between the top of the atmosphere
            // and the scene (g_l at the medium's centre, or the camera).
            if raw.medium.is_some() || !objects.is_empty() {
                let at = medium.bounds.map_or(camera.position, |b| b.center());
                let towards = -sun.direction;
                lights.push(Light::Directional {
                    frame: LightFrame::new(towards, default_up(towards)),
                    irradiance: sun.irradiance * atm.transmittance_to_sun(at, sun.direction),
                    light_map: None,
                });
            }
        } else if sun.is_some() {
            return Err(self.err("sun", "needs an [atmosphere] to shine through"));
        }

        // An unbounded, non-extinguishing medium lit by a directional light scatters an infinite
        // amount of light into every ray that runs to infinity.
        let scatters = medium.sigma_s().max_element() > 0.0;
        if medium.bounds.is_none() && scatters && medium.sigma_t.min_element() == 0.0 {
            if let Some(i) = lights.iter().position(|l| matches!(l, Light::Directional { .. })) {
                return Err(self.err(
                    "medium.sigma_t",
                    format!("must be > 0 in every channel of an unbounded medium lit by a directional light (lights[{i}]): the scattered radiance would be infinite; give the medium bounds"),
                ));
            }
        }

        if lights.is_empty() && atmosphere.is_none() {
            self.warn("", "the scene has no lights; only emission and the background will show");
        }
        for (i, o) in objects.iter().enumerate() {
            if inside(&o.shape, camera.position) {
                self.warn(&format!("objects[{i}]"), "the camera is inside this object");
            }
            for (k, l) in lights.iter().enumerate() {
                if let Light::Point { position, .. } | Light::Spot { position, .. } = l {
                    if inside(&o.shape, *position) {
                        self.warn(
                            &format!("lights[{k}].position"),
                            &format!("the light is inside objects[{i}] and lights nothing"),
                        );
                    }
                }
            }
        }
        Ok(Scene {
            path: self.path.to_path_buf(),
            camera,
            medium,
            background,
            lights,
            objects,
            render,
            atmosphere,
            sun,
            warnings: std::mem::take(&mut self.warnings),
        })
    }

    /// `[gltf]`: the file's objects, lights and camera (`scene/gltf.rs`).
    fn gltf(&self, g: &RawGltf) -> R<super::gltf::GltfParts> {
        let scale = self.finite("gltf.light_scale", g.light_scale.unwrap_or(super::gltf::DEFAULT_LIGHT_SCALE))?;
        if scale < 0.0 {
            return Err(self.err("gltf.light_scale", format!("must be >= 0 (W/lm), got {scale}")));
        }
        let mut size = [None, None];
        for (k, (name, v)) in [("gltf.width", g.width), ("gltf.height", g.height)].into_iter().enumerate() {
            if let Some(v) = v {
                if !(1..=MAX_SIZE).contains(&v) {
                    return Err(self.err(name, format!("must be in 1..={MAX_SIZE} pixels, got {v}")));
                }
                size[k] = Some(v as u32);
            }
        }
        let path = self.asset(&g.file);
        let located = |mut e: InputError| {
            e.message = format!("{}: {}", path.display(), e.message);
            e.file = self.path.to_path_buf();
            e.field = "gltf.file".into();
            e.at_line(self.locate.line_of_path("gltf.file"))
        };
        let contents = self
            .assets
            .read(&path)
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => InputError::new(&path, "gltf.file", "glTF file not found"),
                _ => InputError::new(&path, "gltf.file", format!("cannot read glTF: {e}")),
            })
            .and_then(|bytes| read_gltf(&path, "gltf.file", &bytes, self.assets))
            .map_err(located)?;
        if contents.triangles.is_empty() && contents.lights.is_empty() {
            return Err(located(InputError::new(&path, "gltf.file", "has no triangles and no lights")));
        }
        if let Some(p) = contents.triangles.iter().flat_map(|(t, _)| t).find(|p| p.abs().max_element() > MAX_MAGNITUDE)
        {
            return Err(self
                .err("gltf.file", limits::past("a placed vertex's coordinate", p.abs().max_element(), MAX_MAGNITUDE)));
        }
        let parts = super::gltf::convert(&path, contents, scale, (size[0], size[1]))
            .map_err(|(field, message)| located(InputError::new(&path, &format!("gltf.{field}"), message)))?;
        if let Some(c) = &parts.camera {
            if c.position.abs().max_element() > MAX_MAGNITUDE {
                return Err(self.err("gltf.file", "the camera lies past the coordinate limit"));
            }
        }
        Ok(parts)
    }

    fn camera(&self, c: &RawCamera) -> R<Camera> {
        let position = self.vec3("camera.position", c.position)?;
        let look_at = self.vec3("camera.look_at", c.look_at)?;
        let up = self.vec3("camera.up", c.up.unwrap_or([0.0, 1.0, 0.0]))?;
        let fov = self.finite("camera.fov_y_deg", c.fov_y_deg)?;
        if !(fov > 0.0 && fov < 180.0) {
            return Err(self.err("camera.fov_y_deg", format!("must be in (0, 180) degrees, got {fov}")));
        }
        for (name, v) in [("camera.width", c.width), ("camera.height", c.height)] {
            if !(1..=MAX_SIZE).contains(&v) {
                return Err(self.err(name, format!("must be in 1..={MAX_SIZE} pixels, got {v}")));
            }
        }
        let view = look_at - position;
        if view.length() < 1e-9 {
            return Err(self.err("camera.look_at", "must differ from camera.position"));
        }
        if up.length() < 1e-12 {
            return Err(self.err("camera.up", "must not be a zero-length vector"));
        }
        if view.normalize().cross(up.normalize()).length() < 1e-6 {
            return Err(self.err("camera.up", "must not be parallel to the view direction (look_at - position)"));
        }
        Ok(Camera { position, look_at, up, fov_y_deg: fov, width: c.width as u32, height: c.height as u32 })
    }

    fn medium(&self, m: &RawMedium) -> R<Medium> {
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

    fn phase(&self, field: &str, p: &RawPhase) -> R<Phase> {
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
    fn atmosphere(&self, a: &RawAtmosphere) -> R<Atmosphere> {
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
    fn sun(&self, s: &RawSun) -> R<Sun> {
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

    fn light(&self, i: usize, l: &RawLight) -> R<Light> {
        let f = |name: &str| format!("lights[{i}].{name}");
        let what = format!("a {} light", l.kind);
        match l.kind.as_str() {
            "point" => {
                self.none_of(
                    &f,
                    &[
                        ("direction", l.direction.is_some()),
                        ("up", l.up.is_some()),
                        ("irradiance", l.irradiance.is_some()),
                        ("cone_deg", l.cone_deg.is_some()),
                        ("edge_deg", l.edge_deg.is_some()),
                        ("light_map", l.light_map.is_some()),
                        ("light_map_size", l.light_map_size.is_some()),
                        ("light_map_center", l.light_map_center.is_some()),
                    ],
                    &what,
                )?;
                let position = self.vec3(&f("position"), self.required(&f("position"), l.position, &what)?)?;
                let intensity =
                    self.non_negative(&f("intensity"), self.required(&f("intensity"), l.intensity, &what)?)?;
                Ok(Light::Point { position, intensity })
            }
            "spot" => {
                self.unused(&f("irradiance"), &l.irradiance, &what)?;
                self.unused(&f("light_map_size"), &l.light_map_size, &what)?;
                self.unused(&f("light_map_center"), &l.light_map_center, &what)?;
                let position = self.vec3(&f("position"), self.required(&f("position"), l.position, &what)?)?;
                let direction = self.direction(&f("direction"), self.required(&f("direction"), l.direction, &what)?)?;
                let frame = self.light_frame(i, direction, l.up)?;
                let intensity =
                    self.non_negative(&f("intensity"), self.required(&f("intensity"), l.intensity, &what)?)?;
                let cone = self.finite(&f("cone_deg"), self.required(&f("cone_deg"), l.cone_deg, &what)?)?;
                if !(cone > 0.0 && cone <= 90.0) {
                    return Err(self.err(&f("cone_deg"), format!("must be in (0, 90] degrees, got {cone}")));
                }
                let edge = self.finite(&f("edge_deg"), l.edge_deg.unwrap_or(0.0))?;
                if !(0.0..=cone).contains(&edge) {
                    return Err(
                        self.err(&f("edge_deg"), format!("must be in [0, cone_deg = {cone}] degrees, got {edge}"))
                    );
                }
                if cone == 90.0 && l.light_map.is_some() {
                    return Err(
                        self.err(&f("light_map"), "a light map needs cone_deg below 90 (it is projected onto a plane)")
                    );
                }
                let light_map = match &l.light_map {
                    None => None,
                    Some(name) => Some(Arc::new(self.texture(&f("light_map"), name)?)),
                };
                Ok(Light::Spot {
                    position,
                    frame,
                    intensity,
                    cone: cone.to_radians(),
                    edge: edge.to_radians(),
                    light_map,
                })
            }
            "directional" => {
                self.none_of(
                    &f,
                    &[
                        ("position", l.position.is_some()),
                        ("intensity", l.intensity.is_some()),
                        ("cone_deg", l.cone_deg.is_some()),
                        ("edge_deg", l.edge_deg.is_some()),
                    ],
                    &what,
                )?;
                let direction = self.direction(&f("direction"), self.required(&f("direction"), l.direction, &what)?)?;
                let frame = self.light_frame(i, direction, l.up)?;
                let irradiance =
                    self.non_negative(&f("irradiance"), self.required(&f("irradiance"), l.irradiance, &what)?)?;
                let light_map = match &l.light_map {
                    None => {
                        self.unused(
                            &f("light_map_size"),
                            &l.light_map_size,
                            "a directional light without a light_map",
                        )?;
                        self.unused(
                            &f("light_map_center"),
                            &l.light_map_center,
                            "a directional light without a light_map",
                        )?;
                        None
                    }
                    Some(name) => {
                        let size = self.required(
                            &f("light_map_size"),
                            l.light_map_size,
                            "a directional light with a light_map",
                        )?;
                        for s in size {
                            if !(s.is_finite() && s > 0.0) {
                                return Err(self.err(
                                    &f("light_map_size"),
                                    format!("must be two positive lengths in metres, got {size:?}"),
                                ));
                            }
                        }
                        let center = self.vec3(&f("light_map_center"), l.light_map_center.unwrap_or([0.0; 3]))?;
                        Some(OrthoMap { texture: Arc::new(self.texture(&f("light_map"), name)?), center, size })
                    }
                };
                Ok(Light::Directional { frame, irradiance, light_map })
            }
            other => Err(self.err(&f("type"), unknown_name(other, &["point", "spot", "directional"]))),
        }
    }

    fn light_frame(&self, i: usize, direction: DVec3, up: Option<V3>) -> R<LightFrame> {
        let field = format!("lights[{i}].up");
        let up = match up {
            Some(u) => self.direction(&field, u)?,
            None => default_up(direction),
        };
        if direction.cross(up).length() < 1e-6 {
            return Err(self.err(&field, "must not be parallel to the light's direction"));
        }
        Ok(LightFrame::new(direction, up))
    }

    fn texture(&self, field: &str, name: &str) -> R<Texture> {
        let path = self.asset(name);
        self.assets
            .read(&path)
            .map_err(|e| InputError::new(&path, field, format!("cannot read light map: {e}")))
            .and_then(|bytes| Texture::from_png(&path, field, &bytes))
            .map_err(|mut e| {
                // Name the scene's field and line, and the asset file in the message.
                e.message = format!("{}: {}", path.display(), e.message);
                e.file = self.path.to_path_buf();
                e.at_line(self.locate.line_of_path(field))
            })
    }

    fn object(&self, i: usize, o: &RawObject) -> R<Object> {
        let f = |name: &str| format!("objects[{i}].{name}");
        let what = format!("a {}", o.shape);
        let albedo = self.unit_interval(&f("albedo"), o.albedo.unwrap_or([0.5, 0.5, 0.5]))?;
        let emission = self.non_negative(&f("emission"), o.emission.unwrap_or([0.0; 3]))?;
        let all: [(&str, bool); 10] = [
            ("center", o.center.is_some()),
            ("radius", o.radius.is_some()),
            ("min", o.min.is_some()),
            ("max", o.max.is_some()),
            ("corner", o.corner.is_some()),
            ("edge_u", o.edge_u.is_some()),
            ("edge_v", o.edge_v.is_some()),
            ("file", o.file.is_some()),
            ("translate", o.translate.is_some() || o.rotate_deg.is_some()),
            ("scale", o.scale.is_some()),
        ];
        let allowed: &[&str] = match o.shape.as_str() {
            "sphere" => &["center", "radius"],
            "box" => &["min", "max"],
            "quad" => &["corner", "edge_u", "edge_v"],
            "mesh" => &["file", "translate", "scale"],
            other => return Err(self.err(&f("shape"), unknown_name(other, &["sphere", "box", "quad", "mesh"]))),
        };
        for (name, present) in all {
            if present && !allowed.contains(&name) {
                let name = if name == "translate" && o.translate.is_none() { "rotate_deg" } else { name };
                return Err(self.err(&f(name), format!("does not apply to {what}")));
            }
        }
        let shape = match o.shape.as_str() {
            "sphere" => {
                let center = self.vec3(&f("center"), self.required(&f("center"), o.center, &what)?)?;
                let radius = self.finite(&f("radius"), self.required(&f("radius"), o.radius, &what)?)?;
                ObjectShape::Sphere { center, radius }
            }
            "box" => {
                let min = self.vec3(&f("min"), self.required(&f("min"), o.min, &what)?)?;
                let max = self.vec3(&f("max"), self.required(&f("max"), o.max, &what)?)?;
                ObjectShape::Box { min, max }
            }
            "quad" => {
                let corner = self.vec3(&f("corner"), self.required(&f("corner"), o.corner, &what)?)?;
                let edge_u = self.vec3(&f("edge_u"), self.required(&f("edge_u"), o.edge_u, &what)?)?;
                let edge_v = self.vec3(&f("edge_v"), self.required(&f("edge_v"), o.edge_v, &what)?)?;
                ObjectShape::Quad { corner, edge_u, edge_v }
            }
            _ => {
                let name = self.required(&f("file"), o.file.as_ref(), &what)?;
                let translate = self.vec3(&f("translate"), o.translate.unwrap_or([0.0; 3]))?;
                let rotate = self.vec3(&f("rotate_deg"), o.rotate_deg.unwrap_or([0.0; 3]))?;
                let scale = self.scale(&f("scale"), o.scale.as_ref())?;
                let path = self.asset(name);
                let triangles = self
                    .assets
                    .read(&path)
                    .map_err(|e| match e.kind() {
                        std::io::ErrorKind::NotFound => InputError::new(&path, &f("file"), "mesh file not found"),
                        _ => InputError::new(&path, &f("file"), format!("cannot read mesh: {e}")),
                    })
                    .and_then(|bytes| triangles_from_bytes(&path, &f("file"), &bytes, self.assets))
                    .map_err(|mut e| {
                        e.message = format!("{}: {}", path.display(), e.message);
                        e.file = self.path.to_path_buf();
                        e.at_line(self.locate.line_of_path(&f("file")))
                    })?;
                let m = placement(translate, rotate, scale);
                let triangles: Vec<_> = triangles.into_iter().map(|t| t.map(|p| m.transform_point3(p))).collect();
                // Placed, the vertices must stay within the limit too (a large scale of a large mesh).
                if let Some(p) = triangles.iter().flatten().find(|p| p.abs().max_element() > MAX_MAGNITUDE) {
                    return Err(self.err(
                        &f("scale"),
                        limits::past("a placed vertex's coordinate", p.abs().max_element(), MAX_MAGNITUDE),
                    ));
                }
                ObjectShape::Mesh { file: path, triangles }
            }
        };
        if let Some((field, why)) = super::shape_fault(&shape) {
            return Err(self.err(&f(field), why));
        }
        Ok(Object { shape, albedo, emission })
    }

    fn scale(&self, field: &str, v: Option<&toml::Value>) -> R<DVec3> {
        let num = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
        let s = match v {
            None => DVec3::ONE,
            Some(x) if num(x).is_some() => DVec3::splat(num(x).unwrap()),
            Some(toml::Value::Array(a)) if a.len() == 3 && a.iter().all(|x| num(x).is_some()) => {
                DVec3::new(num(&a[0]).unwrap(), num(&a[1]).unwrap(), num(&a[2]).unwrap())
            }
            Some(_) => return Err(self.err(field, "must be a number or an array of three numbers")),
        };
        if !(s.is_finite() && s.min_element() > 0.0) {
            return Err(self.err(field, format!("must be positive and finite, got {s:?}")));
        }
        if s.max_element() > MAX_MAGNITUDE {
            return Err(self.err(field, limits::past("the scale", s.max_element(), MAX_MAGNITUDE)));
        }
        Ok(s)
    }

    fn render(&self, r: Option<&RawRender>) -> R<RenderSettings> {
        let mut s = RenderSettings::default();
        let Some(r) = r else { return Ok(s) };
        if let Some(m) = &r.method {
            s.method = m.parse().map_err(|e| self.err("render.method", e))?;
        }
        if let Some(t) = r.tolerance {
            let t = self.finite("render.tolerance", t)?;
            if !(t > 0.0 && t <= 0.1) {
                return Err(self.err("render.tolerance", format!("must be in (0, 0.1], got {t}")));
            }
            s.tolerance = t;
        }
        if let Some(e) = r.exposure {
            s.exposure = self.finite("render.exposure", e)?;
        }
        if let Some(t) = &r.tonemap {
            if !TONEMAPS.contains(&t.as_str()) {
                return Err(self.err("render.tonemap", unknown_name(t, TONEMAPS)));
            }
            s.tonemap = t.clone();
        }
        Ok(s)
    }
}

/// "unknown X; did you mean Y?" or the list of known names.
pub fn unknown_name(name: &str, known: &[&str]) -> String {
    let best = known.iter().map(|k| (strsim::jaro_winkler(name, k), *k)).max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((score, k)) if score > 0.7 => format!("unknown value \"{name}\"; did you mean \"{k}\"?"),
        _ => format!("unknown value \"{name}\"; expected one of {}", known.join(", ")),
    }
}

/// Whether `p` is strictly inside a closed object (spheres and boxes; quads and meshes have no
/// inside that is cheap to know).
fn inside(shape: &ObjectShape, p: DVec3) -> bool {
    match shape {
        ObjectShape::Sphere { center, radius } => (p - *center).length() < *radius,
        ObjectShape::Box { min, max } => p.cmpgt(*min).all() && p.cmplt(*max).all(),
        _ => false,
    }
}
