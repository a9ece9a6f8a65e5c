//! What a scene file holds besides the air: the `[camera]`, a `[gltf]` file's objects, lights
//! and camera (read by `scene/gltf.rs`), the `[[lights]]` with their light maps, the
//! `[[objects]]`, and `[render]`. Methods of the scene's validator (`super`).
//!
//! Uses: `camera`, `error`, `geometry::mesh`, `light`, `limits`, `scene`, `scene::gltf`,
//! `scene::raw`, `scene::validate`, `texture`; used by: `scene::validate`.

use super::{Validator, MAX_SIZE, R, TONEMAPS};
use crate::camera::Camera;
use crate::error::unknown_name;
use crate::error::InputError;
use crate::geometry::mesh::{placement, read_gltf, triangles_from_bytes};
use crate::light::{default_up, Light, LightFrame, OrthoMap};
use crate::limits::{self, MAX_MAGNITUDE};
use crate::scene::raw::*;
use crate::scene::{Object, ObjectShape, RenderSettings};
use crate::texture::Texture;
use glam::DVec3;
use std::sync::Arc;

impl Validator<'_> {
    /// `[gltf]`: the file's objects, lights and camera (`scene/gltf.rs`).
    pub(super) fn gltf(&self, g: &RawGltf) -> R<crate::scene::gltf::GltfParts> {
        let scale =
            self.finite("gltf.light_scale", g.light_scale.unwrap_or(crate::scene::gltf::DEFAULT_LIGHT_SCALE))?;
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
        let parts = crate::scene::gltf::convert(&path, contents, scale, (size[0], size[1]))
            .map_err(|(field, message)| located(InputError::new(&path, &format!("gltf.{field}"), message)))?;
        if let Some(c) = &parts.camera {
            if c.position.abs().max_element() > MAX_MAGNITUDE {
                return Err(self.err("gltf.file", "the camera lies past the coordinate limit"));
            }
        }
        Ok(parts)
    }

    pub(super) fn camera(&self, c: &RawCamera) -> R<Camera> {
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

    pub(super) fn light(&self, i: usize, l: &RawLight) -> R<Light> {
        let f = |name: &str| format!("lights[{i}].{name}");
        let what = format!("a {} light", l.kind);
        // Whether the objects shadow the light (default: they do).
        let shadows = l.shadows.unwrap_or(true);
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
                Ok(Light::Point { position, intensity, shadows })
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
                    shadows,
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
                Ok(Light::Directional { frame, irradiance, light_map, shadows })
            }
            other => Err(self.err(&f("type"), unknown_name(other, &["point", "spot", "directional"]))),
        }
    }

    pub(super) fn light_frame(&self, i: usize, direction: DVec3, up: Option<V3>) -> R<LightFrame> {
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

    pub(super) fn texture(&self, field: &str, name: &str) -> R<Texture> {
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

    pub(super) fn object(&self, i: usize, o: &RawObject) -> R<Object> {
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
        if let Some((field, why)) = crate::scene::shape_fault(&shape) {
            return Err(self.err(&f(field), why));
        }
        Ok(Object { shape, albedo, emission })
    }

    pub(super) fn scale(&self, field: &str, v: Option<&toml::Value>) -> R<DVec3> {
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

    pub(super) fn render(&self, r: Option<&RawRender>) -> R<RenderSettings> {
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
