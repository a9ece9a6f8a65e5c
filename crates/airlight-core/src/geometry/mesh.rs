//! Triangle meshes from glTF 2.0 (`.gltf`, `.glb`) and Wavefront `.obj` files.
//!
//! glTF: every triangle primitive of every mesh reachable from the default scene (or the first
//! scene), with the node transforms applied; images are not loaded. [`read_gltf`] also gives
//! the materials' base colour and emission, the `KHR_lights_punctual` lights and the
//! perspective cameras, for scenes drawn from a glTF (`scene::gltf`). OBJ: all faces,
//! triangulated; materials are ignored. Units are the file's (glTF specifies metres).
//!
//! Uses: `assets`, `error`, `limits`; used by: `geometry`, `scene::gltf`,
//! `scene::validate::contents`.

use crate::assets::{buffer_file, AssetSource, FileSystem};
use crate::error::InputError;
use crate::limits::{past, MAX_TRIANGLES};
use glam::{DMat4, DVec3, Mat4};
use std::path::Path;

/// A triangle by its three vertices (m).
pub type Triangle = [DVec3; 3];

/// Loads the triangles of a mesh file; `field` names the scene field, for errors.
pub fn load_triangles(path: &Path, field: &str) -> Result<Vec<Triangle>, InputError> {
    let bytes = crate::limits::read_regular_file(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => InputError::new(path, field, "mesh file not found"),
        _ => InputError::new(path, field, format!("cannot read mesh: {e}")),
    })?;
    triangles_from_bytes(path, field, &bytes, &FileSystem)
}

/// The triangles of the mesh file `bytes`, read from `path` (its extension picks the format;
/// a `.gltf` file's external buffers are read beside it).
pub fn triangles_from_bytes(
    path: &Path,
    field: &str,
    bytes: &[u8],
    assets: &dyn AssetSource,
) -> Result<Vec<Triangle>, InputError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let tris = match ext.as_deref() {
        Some("gltf") | Some("glb") => load_gltf(path, field, bytes, assets)?,
        Some("obj") => load_obj(path, field, bytes)?,
        _ => return Err(InputError::new(path, field, "unknown mesh format: expected .gltf, .glb or .obj")),
    };
    if tris.is_empty() {
        return Err(InputError::new(path, field, "the mesh has no triangles"));
    }
    if tris.iter().flatten().any(|v| !v.is_finite()) {
        return Err(InputError::new(path, field, "the mesh has a vertex that is not a finite number"));
    }
    Ok(tris)
}

fn load_gltf(path: &Path, field: &str, bytes: &[u8], assets: &dyn AssetSource) -> Result<Vec<Triangle>, InputError> {
    Ok(read_gltf(path, field, bytes, assets)?.triangles.into_iter().map(|(t, _)| t).collect())
}

/// What a glTF file holds for airlight: its triangles in the world (m) with their material,
/// its materials, and its `KHR_lights_punctual` lights and perspective cameras, each placed by
/// its node's world transform.
#[derive(Debug, Clone, Default)]
pub struct GltfContents {
    /// Triangles, each with its material's index into `materials` (None: glTF's default).
    pub triangles: Vec<(Triangle, Option<usize>)>,
    pub materials: Vec<GltfMaterial>,
    pub lights: Vec<GltfLight>,
    pub cameras: Vec<GltfCamera>,
}

/// A material's base colour (linear, the alpha dropped) and emission (its emissive factor
/// times `KHR_materials_emissive_strength`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfMaterial {
    pub base_color: DVec3,
    pub emissive: DVec3,
}

/// A `KHR_lights_punctual` light in the world: colour (linear) times intensity (candela for
/// point and spot lights, lux for directional ones), as the file gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfLight {
    /// The node index (for messages).
    pub node: usize,
    pub kind: GltfLightKind,
    /// Position (m), for point and spot lights.
    pub position: DVec3,
    /// Unit direction the light shines in (the node's -z), for spot and directional lights.
    pub direction: DVec3,
    pub color: DVec3,
    pub intensity: f64,
    /// The distance past which the file's light is meant to stop (m); airlight's lights follow
    /// the inverse-square law without a cut-off.
    pub range: Option<f64>,
}

/// Which light, with a spot's cone half-angles (radians): full intensity inside `inner`, none
/// past `outer`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GltfLightKind {
    Point,
    Spot { inner: f64, outer: f64 },
    Directional,
}

/// A perspective camera in the world: position (m), unit forward (the node's -z) and up (+y),
/// vertical field of view (radians) and, where the file gives it, the aspect ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfCamera {
    pub node: usize,
    pub position: DVec3,
    pub forward: DVec3,
    pub up: DVec3,
    pub yfov: f64,
    pub aspect_ratio: Option<f64>,
}

/// Reads a glTF file's triangles, materials, lights and cameras (see [`GltfContents`]); its
/// external buffers must be files that `assets` allows.
pub fn read_gltf(path: &Path, field: &str, bytes: &[u8], assets: &dyn AssetSource) -> Result<GltfContents, InputError> {
    let bad = |e: gltf::Error| InputError::new(path, field, format!("not a readable glTF file: {e}"));
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(bytes).map_err(bad)?;
    // External buffers must be regular files within the size limit (a `uri` may name a FIFO or
    // /dev/zero) and within the assets' tree, before the glTF reader opens them.
    for buffer in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            let buffer_error = |e: String| InputError::new(path, field, format!("buffer {}: {e}", buffer.index()));
            let file = buffer_file(path.parent().unwrap_or(Path::new("")), uri).map_err(buffer_error)?;
            if let Some(file) = file {
                assets.check(&file).map_err(|e| buffer_error(format!("{}: {e}", file.display())))?;
            }
        }
    }
    let buffers = gltf::import_buffers(&document, path.parent(), blob).map_err(bad)?;
    let v3 = |a: [f32; 3]| DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
    let mut out = GltfContents {
        materials: document
            .materials()
            .map(|m| GltfMaterial {
                base_color: v3(m.pbr_metallic_roughness().base_color_factor()[..3].try_into().expect("4 > 3")),
                emissive: v3(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0) as f64,
            })
            .collect(),
        ..Default::default()
    };
    let scene = document.default_scene().or_else(|| document.scenes().next());
    let roots: Vec<gltf::Node> = match scene {
        Some(s) => s.nodes().collect(),
        None => document.nodes().collect(),
    };
    // Depth-first over the node tree with an explicit stack. glTF 2.0 requires the node
    // hierarchy to be a set of disjoint trees (no cycles, at most one parent per node, §3.5.3);
    // a node reached twice breaks that, and is refused: a cycle would never end, and a node
    // listed twice at each of 24 levels instances its mesh 16 million times.
    let mut seen = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, DMat4)> = roots.into_iter().map(|n| (n, DMat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut seen[node.index()], true) {
            return Err(InputError::new(
                path,
                field,
                format!(
                    "node {} is reached twice (a cycle, or a node with two parents): glTF node hierarchies must be trees",
                    node.index()
                ),
            ));
        }
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                let material = prim.material().index();
                let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(positions) = reader.read_positions() else { continue };
                let pos: Vec<DVec3> =
                    positions.map(|p| m.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))).collect();
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..pos.len() as u32).collect(),
                };
                if out.triangles.len() + idx.len() / 3 > MAX_TRIANGLES {
                    let n = out.triangles.len() + idx.len() / 3;
                    return Err(InputError::new(path, field, past("the mesh's triangle count", n, MAX_TRIANGLES)));
                }
                for t in idx.chunks_exact(3) {
                    let get = |i: u32| pos.get(i as usize).copied();
                    match (get(t[0]), get(t[1]), get(t[2])) {
                        (Some(a), Some(b), Some(c)) => out.triangles.push(([a, b, c], material)),
                        _ => {
                            return Err(InputError::new(path, field, "an index refers to a vertex that does not exist"))
                        }
                    }
                }
            }
        }
        // Lights and cameras look down their node's -z with +y up; scale does not apply.
        let position = m.transform_point3(DVec3::ZERO);
        let forward = m.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let up = m.transform_vector3(DVec3::Y).normalize_or_zero();
        if let Some(light) = node.light() {
            use gltf::khr_lights_punctual::Kind;
            let kind = match light.kind() {
                Kind::Point => GltfLightKind::Point,
                Kind::Directional => GltfLightKind::Directional,
                Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                    GltfLightKind::Spot { inner: inner_cone_angle as f64, outer: outer_cone_angle as f64 }
                }
            };
            out.lights.push(GltfLight {
                node: node.index(),
                kind,
                position,
                direction: forward,
                color: v3(light.color()),
                intensity: light.intensity() as f64,
                range: light.range().map(f64::from),
            });
        }
        if let Some(camera) = node.camera() {
            if let gltf::camera::Projection::Perspective(p) = camera.projection() {
                out.cameras.push(GltfCamera {
                    node: node.index(),
                    position,
                    forward,
                    up,
                    yfov: p.yfov() as f64,
                    aspect_ratio: p.aspect_ratio().map(f64::from),
                });
            }
        }
        stack.extend(node.children().map(|c| (c, m)));
    }
    // Lights and cameras in the order of their nodes, whatever the walk's order.
    out.lights.sort_by_key(|l| l.node);
    out.cameras.sort_by_key(|c| c.node);
    Ok(out)
}

fn load_obj(path: &Path, field: &str, bytes: &[u8]) -> Result<Vec<Triangle>, InputError> {
    let opts = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let mut reader = std::io::Cursor::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| InputError::new(path, field, format!("not a readable OBJ file: {e}")))?;
    let mut out = Vec::new();
    for m in models {
        let p = &m.mesh.positions;
        let v = |i: u32| -> Option<DVec3> {
            let i = i as usize * 3;
            (i + 2 < p.len()).then(|| DVec3::new(p[i] as f64, p[i + 1] as f64, p[i + 2] as f64))
        };
        for t in m.mesh.indices.chunks_exact(3) {
            match (v(t[0]), v(t[1]), v(t[2])) {
                (Some(a), Some(b), Some(c)) => out.push([a, b, c]),
                _ => return Err(InputError::new(path, field, "a face refers to a vertex that does not exist")),
            }
        }
    }
    Ok(out)
}

/// The placement of a mesh: `world = translate + R (scale * p)`, with `R = Rz Ry Rx` (rotations
/// about the world x, then y, then z axes by `rotate_deg`, right-handed, in degrees).
pub fn placement(translate: DVec3, rotate_deg: DVec3, scale: DVec3) -> DMat4 {
    let r = rotate_deg * (std::f64::consts::PI / 180.0);
    DMat4::from_translation(translate)
        * DMat4::from_rotation_z(r.z)
        * DMat4::from_rotation_y(r.y)
        * DMat4::from_rotation_x(r.x)
        * DMat4::from_scale(scale)
}
