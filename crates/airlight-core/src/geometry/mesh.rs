//! Triangle meshes from glTF 2.0 (`.gltf`, `.glb`) and Wavefront `.obj` files.
//!
//! glTF: every triangle primitive of every mesh reachable from the default scene (or the first
//! scene), with the node transforms applied; images are not loaded. OBJ: all faces,
//! triangulated; materials are ignored. Units are the file's (glTF specifies metres).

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
    triangles_from_bytes(path, field, &bytes)
}

/// The triangles of the mesh file `bytes`, read from `path` (its extension picks the format;
/// a `.gltf` file's external buffers are read beside it).
pub fn triangles_from_bytes(path: &Path, field: &str, bytes: &[u8]) -> Result<Vec<Triangle>, InputError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let tris = match ext.as_deref() {
        Some("gltf") | Some("glb") => load_gltf(path, field, bytes)?,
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

fn load_gltf(path: &Path, field: &str, bytes: &[u8]) -> Result<Vec<Triangle>, InputError> {
    let bad = |e: gltf::Error| InputError::new(path, field, format!("not a readable glTF file: {e}"));
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(bytes).map_err(bad)?;
    // External buffers must be regular files within the size limit before they are read (a
    // `uri` may name a FIFO or /dev/zero).
    for buffer in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            if !uri.starts_with("data:") {
                let file = path.parent().unwrap_or(Path::new("")).join(uri);
                crate::limits::check_regular_file(&file).map_err(|e| {
                    InputError::new(path, field, format!("buffer {}: {}: {e}", buffer.index(), file.display()))
                })?;
            }
        }
    }
    let buffers = gltf::import_buffers(&document, path.parent(), blob).map_err(bad)?;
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
    let mut out = Vec::new();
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
                let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(positions) = reader.read_positions() else { continue };
                let pos: Vec<DVec3> =
                    positions.map(|p| m.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))).collect();
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..pos.len() as u32).collect(),
                };
                if out.len() + idx.len() / 3 > MAX_TRIANGLES {
                    let n = out.len() + idx.len() / 3;
                    return Err(InputError::new(path, field, past("the mesh's triangle count", n, MAX_TRIANGLES)));
                }
                for t in idx.chunks_exact(3) {
                    let get = |i: u32| pos.get(i as usize).copied();
                    match (get(t[0]), get(t[1]), get(t[2])) {
                        (Some(a), Some(b), Some(c)) => out.push([a, b, c]),
                        _ => {
                            return Err(InputError::new(path, field, "an index refers to a vertex that does not exist"))
                        }
                    }
                }
            }
        }
        stack.extend(node.children().map(|c| (c, m)));
    }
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
