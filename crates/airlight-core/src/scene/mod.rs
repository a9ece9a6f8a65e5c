//! The scene: what every renderer reads. Parsed from TOML (`docs/scene-format.md` documents
//! every field with its unit), validated, with asset files loaded.
//!
//! Loading never half-succeeds: [`load()`] returns a complete, checked [`Scene`] or one
//! [`InputError`](crate::error::InputError) that names the file, the field and the line.
//!
//! Uses: `assets`, `atmosphere`, `camera`, `geometry`, `light`, `limits`, `medium`, `method`; used
//! by: `crate`, `ray_selection::reference_rays`, `reference`, `scene::gltf`, `scene::load`,
//! `scene::validate`, `scene::validate::contents`.

pub mod gltf;
pub mod load;
mod locate;
mod raw;
mod validate;

use crate::camera::Camera;
use crate::geometry::{Geometry, Primitive, Shape};
use crate::light::Light;
use crate::medium::Medium;
use crate::Rgb;
use glam::DVec3;
use std::path::PathBuf;

pub use crate::assets::{AssetSource, Confined, FileSystem};
pub use load::{load, load_with};
pub use validate::{parse, parse_with, MAX_SIZE, TONEMAPS};

/// The shape of a scene object, in world space.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectShape {
    Sphere {
        center: DVec3,
        radius: f64,
    },
    /// Axis-aligned box.
    Box {
        min: DVec3,
        max: DVec3,
    },
    /// Parallelogram `corner + a edge_u + b edge_v`, a, b in [0, 1]; lit on the side of
    /// `edge_u x edge_v` only, occluding from both sides.
    Quad {
        corner: DVec3,
        edge_u: DVec3,
        edge_v: DVec3,
    },
    /// Triangles already placed in the world, from `file`.
    Mesh {
        file: PathBuf,
        triangles: Vec<[DVec3; 3]>,
    },
}

/// A Lambertian object.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub shape: ObjectShape,
    /// Diffuse reflectance per channel, in [0, 1].
    pub albedo: Rgb,
    /// Emitted radiance (W/(m^2 sr)), >= 0; default 0.
    pub emission: Rgb,
}

/// What is wrong with a shape whose coordinates are finite, if anything: the field at fault
/// and why. One rule for the scene file's objects (`validate.rs`, which also places the error
/// on its line) and for the objects programs build ([`Object::check`]).
pub(crate) fn shape_fault(shape: &ObjectShape) -> Option<(&'static str, String)> {
    match shape {
        ObjectShape::Sphere { radius, .. } if *radius <= 0.0 => {
            Some(("radius", format!("must be positive, got {radius}")))
        }
        ObjectShape::Box { min, max } if !min.cmplt(*max).all() => {
            Some(("max", format!("must be greater than min on every axis, got min {min:?} max {max:?}")))
        }
        ObjectShape::Quad { edge_u, edge_v, .. } => {
            for (name, e) in [("edge_u", edge_u), ("edge_v", edge_v)] {
                if e.length() < 1e-12 {
                    return Some((name, "must not be a zero-length vector".into()));
                }
            }
            (edge_u.normalize().cross(edge_v.normalize()).length() < 1e-6)
                .then(|| ("edge_v", "must not be parallel to edge_u".into()))
        }
        _ => None,
    }
}

impl Object {
    /// The smallest axis-aligned box (m) that holds the object: its lowest and highest corner.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match &self.shape {
            ObjectShape::Sphere { center, radius } => (*center - *radius, *center + *radius),
            ObjectShape::Box { min, max } => (*min, *max),
            ObjectShape::Quad { corner, edge_u, edge_v } => {
                let corners = [*corner, *corner + *edge_u, *corner + *edge_v, *corner + *edge_u + *edge_v];
                corners.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), p| (l.min(*p), h.max(*p)))
            }
            ObjectShape::Mesh { triangles, .. } => triangles
                .iter()
                .flatten()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), p| (l.min(*p), h.max(*p))),
        }
    }

    /// Checks an object built by a program rather than read from a file (a host's geometry
    /// handed to the embedding) by the scene file's rules: every coordinate finite and within
    /// the coordinate limit, the shape's own rules (`shape_fault`), a mesh with triangles, the
    /// albedo in [0, 1] and the emission >= 0. The error names the field, as the scene file's
    /// errors do.
    pub fn check(&self) -> Result<(), String> {
        let coordinate = |name: &str, v: DVec3| {
            if !v.is_finite() {
                Err(format!("{name} must be finite, got {v:?}"))
            } else if v.abs().max_element() > crate::limits::MAX_MAGNITUDE {
                Err(format!(
                    "{name}: {}",
                    crate::limits::past(
                        "a coordinate's magnitude",
                        v.abs().max_element(),
                        crate::limits::MAX_MAGNITUDE
                    )
                ))
            } else {
                Ok(())
            }
        };
        match &self.shape {
            ObjectShape::Sphere { center, radius } => {
                coordinate("center", *center)?;
                coordinate("radius", DVec3::splat(*radius))?;
            }
            ObjectShape::Box { min, max } => {
                coordinate("min", *min)?;
                coordinate("max", *max)?;
            }
            ObjectShape::Quad { corner, edge_u, edge_v } => {
                coordinate("corner", *corner)?;
                coordinate("edge_u", *edge_u)?;
                coordinate("edge_v", *edge_v)?;
            }
            ObjectShape::Mesh { triangles, .. } => {
                if triangles.is_empty() {
                    return Err("triangles: the mesh has none".into());
                }
                for (i, t) in triangles.iter().enumerate() {
                    for v in t {
                        coordinate(&format!("triangles[{i}]"), *v)?;
                    }
                }
            }
        }
        if let Some((field, why)) = shape_fault(&self.shape) {
            return Err(format!("{field} {why}"));
        }
        let (a, e) = (self.albedo, self.emission);
        if !(a.is_finite() && a.min_element() >= 0.0 && a.max_element() <= 1.0) {
            return Err(format!("albedo must be in [0, 1] (an albedo above 1 creates energy), got {a:?}"));
        }
        if !(e.is_finite() && e.min_element() >= 0.0) {
            return Err(format!("emission must be >= 0 (W sr^-1 m^-2), got {e:?}"));
        }
        Ok(())
    }
}

/// Defaults for rendering; command-line flags override them.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// The method; default [`Method::Reference`](crate::method::Method::Reference).
    pub method: crate::method::Method,
    /// Relative tolerance of the reference's quadrature per pixel; default 1e-4.
    pub tolerance: f64,
    /// Exposure of the PNG display copy, in stops (EV); default 0.
    pub exposure: f64,
    /// Tone map of the PNG display copy, one of [`TONEMAPS`]; default `aces`.
    pub tonemap: String,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            method: crate::method::Method::Reference,
            tolerance: 1e-4,
            exposure: 0.0,
            tonemap: "aces".into(),
        }
    }
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The file it was read from.
    pub path: PathBuf,
    pub camera: Camera,
    pub medium: Medium,
    /// Radiance (W/(m^2 sr)) seen by rays that hit nothing, before attenuation.
    pub background: Rgb,
    pub lights: Vec<Light>,
    pub objects: Vec<Object>,
    pub render: RenderSettings,
    /// The planet's atmosphere (`[atmosphere]`), rendered with `sun` instead of the medium,
    /// lights and objects.
    pub atmosphere: Option<crate::atmosphere::Atmosphere>,
    pub sun: Option<crate::atmosphere::Sun>,
    /// Valid but suspicious things (no lights, camera inside an object), one line each.
    pub warnings: Vec<String>,
}

impl Scene {
    /// The surface primitives of all objects, each tagged with its object index.
    pub fn primitives(&self) -> Vec<Primitive> {
        let mut out = Vec::new();
        for (object, o) in self.objects.iter().enumerate() {
            let mut push = |shape, one_sided| out.push(Primitive { shape, object, one_sided });
            match &o.shape {
                ObjectShape::Sphere { center, radius } => {
                    push(Shape::Sphere { center: *center, radius: *radius }, false)
                }
                ObjectShape::Box { min, max } => {
                    for (corner, edge_u, edge_v) in box_faces(*min, *max) {
                        push(Shape::Parallelogram { corner, edge_u, edge_v }, false);
                    }
                }
                ObjectShape::Quad { corner, edge_u, edge_v } => {
                    push(Shape::Parallelogram { corner: *corner, edge_u: *edge_u, edge_v: *edge_v }, true)
                }
                ObjectShape::Mesh { triangles, .. } => {
                    for t in triangles {
                        push(Shape::Triangle { p0: t[0], p1: t[1], p2: t[2] }, false);
                    }
                }
            }
        }
        out
    }

    /// How many primitives [`Scene::primitives`] gives, without building them (a sphere is
    /// one, a box six faces, a quad one, a mesh one per triangle).
    pub fn primitive_count(&self) -> usize {
        self.objects
            .iter()
            .map(|o| match &o.shape {
                ObjectShape::Sphere { .. } | ObjectShape::Quad { .. } => 1,
                ObjectShape::Box { .. } => 6,
                ObjectShape::Mesh { triangles, .. } => triangles.len(),
            })
            .sum()
    }

    /// The primitives with a BVH over them.
    pub fn geometry(&self) -> Geometry {
        Geometry::new(self.primitives())
    }
}

/// The six faces of a box as parallelograms `(corner, edge_u, edge_v)` with `edge_u x edge_v`
/// pointing outwards.
pub fn box_faces(min: DVec3, max: DVec3) -> [(DVec3, DVec3, DVec3); 6] {
    let d = max - min;
    let (dx, dy, dz) = (DVec3::X * d.x, DVec3::Y * d.y, DVec3::Z * d.z);
    [
        (min, dz, dy),
        (DVec3::new(max.x, min.y, min.z), dy, dz),
        (min, dx, dz),
        (DVec3::new(min.x, max.y, min.z), dz, dx),
        (min, dy, dx),
        (DVec3::new(min.x, min.y, max.z), dx, dy),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn box_faces_point_outwards() {
        let (min, max) = (DVec3::new(-1.0, 0.0, 2.0), DVec3::new(1.0, 3.0, 5.0));
        let c = 0.5 * (min + max);
        for (corner, u, v) in box_faces(min, max) {
            let face_centre = corner + 0.5 * (u + v);
            assert!(u.cross(v).dot(face_centre - c) > 0.0);
        }
    }

    #[test]
    fn objects_from_programs_are_checked_field_by_field() {
        let object = |shape| Object { shape, albedo: Rgb::splat(0.5), emission: Rgb::ZERO };
        let good = [
            object(ObjectShape::Sphere { center: DVec3::ZERO, radius: 1.0 }),
            object(ObjectShape::Box { min: DVec3::ZERO, max: DVec3::ONE }),
            object(ObjectShape::Quad { corner: DVec3::ZERO, edge_u: DVec3::X, edge_v: DVec3::Z }),
            object(ObjectShape::Mesh { file: PathBuf::new(), triangles: vec![[DVec3::ZERO, DVec3::X, DVec3::Y]] }),
        ];
        for o in &good {
            assert_eq!(o.check(), Ok(()), "{o:?}");
        }
        let bad = [
            (object(ObjectShape::Sphere { center: DVec3::ZERO, radius: -1.0 }), "radius"),
            (object(ObjectShape::Sphere { center: DVec3::new(f64::NAN, 0.0, 0.0), radius: 1.0 }), "center"),
            (
                object(ObjectShape::Box { min: DVec3::ONE, max: DVec3::new(2.0, 0.5, 2.0) }),
                "max must be greater than min",
            ),
            (object(ObjectShape::Quad { corner: DVec3::ZERO, edge_u: DVec3::X, edge_v: 2.0 * DVec3::X }), "parallel"),
            (
                object(ObjectShape::Quad { corner: DVec3::ZERO, edge_u: DVec3::ZERO, edge_v: DVec3::X }),
                "edge_u must not be a zero-length",
            ),
            (object(ObjectShape::Sphere { center: DVec3::splat(1e300), radius: 1.0 }), "center"),
            (object(ObjectShape::Mesh { file: PathBuf::new(), triangles: vec![] }), "triangles"),
            (
                object(ObjectShape::Mesh {
                    file: PathBuf::new(),
                    triangles: vec![[DVec3::ZERO, DVec3::X, DVec3::Y], [DVec3::ZERO, DVec3::INFINITY, DVec3::Y]],
                }),
                "triangles[1]",
            ),
            (Object { albedo: Rgb::new(0.5, 1.5, 0.5), ..good[0].clone() }, "albedo"),
            (Object { emission: Rgb::new(0.0, -1.0, 0.0), ..good[0].clone() }, "emission"),
        ];
        for (o, field) in bad {
            let e = o.check().expect_err(field);
            assert!(e.contains(field), "{e}");
        }
    }

    /// A light's `shadows`: true unless the file says false; a value that is not a boolean is an
    /// error on its line, naming the field.
    #[test]
    fn a_lights_shadows_default_on_and_must_be_a_boolean() {
        let path = Path::new("scenes/test.toml");
        let file = |extra: &str| {
            format!(
                "[camera]\nposition = [0.0, 1.0, 6.0]\nlook_at = [0.0, 1.0, 0.0]\nfov_y_deg = 50.0\nwidth = 8\nheight = 8\n\
                 [[lights]]\ntype = \"point\"\nposition = [0.0, 2.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n{extra}"
            )
        };
        assert!(parse(path, &file("")).unwrap().lights[0].casts_shadows());
        assert!(!parse(path, &file("shadows = false\n")).unwrap().lights[0].casts_shadows());
        let e = parse(path, &file("shadows = \"no\"\n")).unwrap_err().to_string();
        assert!(e.contains("shadows") && e.contains("test.toml:11: lights[0].shadows"), "{e}");
    }
}
