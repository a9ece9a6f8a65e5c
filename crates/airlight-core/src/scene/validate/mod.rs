//! From the raw TOML structures to a checked [`Scene`]: every number finite, every coefficient
//! in range, every vector usable, every asset loaded. The first problem found is returned as an
//! [`InputError`] naming the file, the field and its line.
//!
//! The validator and the scene as a whole are here; the air (`air.rs`: medium, phase,
//! atmosphere, sun) and the contents (`contents.rs`: camera, glTF, lights, objects, render)
//! are checked by its methods in the files beside it.
//!
//! Uses: `assets`, `error`, `light`, `limits`, `medium`, `phase`, `scene`, `scene::locate`,
//! `scene::raw`; used by: `scene`, `scene::load`, `scene::validate::air`,
//! `scene::validate::contents`.

use super::locate::{line_of, path_at, Locator};
use super::raw::*;
use super::{ObjectShape, Scene};
use crate::assets::{AssetSource, FileSystem};
use crate::error::InputError;
use crate::light::{default_up, Light, LightFrame};
use crate::limits::{self, MAX_MAGNITUDE};
use crate::medium::Medium;
use crate::phase::Phase;
use crate::Rgb;
use glam::DVec3;
use std::path::{Path, PathBuf};

mod air;
mod contents;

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
                    shadows: raw.sun.as_ref().and_then(|s| s.shadows).unwrap_or(true),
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
