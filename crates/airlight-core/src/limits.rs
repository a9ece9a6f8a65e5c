//! The resource limits of a scene, checked before anything is allocated.
//!
//! A scene file is small, but what it names can be large or hostile: a 1 kB glTF whose nodes
//! list each other expands to millions of instances, a small PNG can declare 16000 x 16000
//! pixels, an asset path can name a FIFO or `/dev/zero`, and numbers near `f64::MAX` overflow
//! the derived bounds (and cannot be represented in the GPU's f32 at all). Each limit below is
//! checked where the value is first known, and its message gives the limit and the value.
//! They are documented in `docs/scene-format.md` ("Limits").
//!
//! Uses: nothing; used by: `crate`, `assets`, `geometry::mesh`, `scene`, `scene::validate`,
//! `scene::validate::contents`, `texture`.

use std::path::Path;

/// The largest asset file (mesh, glTF buffer, light map) read, in bytes: 512 MiB.
pub const MAX_ASSET_BYTES: u64 = 512 << 20;

/// The most triangles of one scene (all its meshes, after glTF instancing): 16 million.
/// A scanned model of a few million triangles is ordinary; the limit stops a small file that
/// instances itself from exhausting memory.
pub const MAX_TRIANGLES: usize = 16_000_000;

/// The most pixels of one light map: 4096 x 4096 (each texel is kept as three f64, 24 bytes:
/// 400 MB at the limit).
pub const MAX_LIGHT_MAP_PIXELS: u64 = 4096 * 4096;

/// The largest magnitude of any number in a scene (lengths in m, coefficients per m, intensities
/// in W/sr, irradiance in W/m²): 1e12. Squares and products of such values stay finite in the
/// GPU's f32 (its largest is 3.4e38), and placed bounds cannot overflow. The Earth seen from
/// 40 000 km uses 4e7 m.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// The message for `value` past `limit` of `what`.
pub fn past(what: &str, value: impl std::fmt::Display, limit: impl std::fmt::Display) -> String {
    format!("{what} is {value}, past airlight's limit of {limit} (see \"Limits\" in docs/scene-format.md)")
}

/// The size of `path` if it is a regular file of at most [`MAX_ASSET_BYTES`]; otherwise an
/// error that says what it is (a folder, a device, FIFO or socket, or too large). Nothing is
/// read (files that others read, such as glTF buffers, are checked with it first).
pub fn check_regular_file(path: &Path) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "a folder" } else { "not a regular file (a device, FIFO or socket)" };
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, what));
    }
    if meta.len() > MAX_ASSET_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            past("the file's size", meta.len(), MAX_ASSET_BYTES),
        ));
    }
    Ok(meta.len())
}

/// Reads `path` if it is a regular file of at most [`MAX_ASSET_BYTES`]; otherwise an
/// error that says what it is. The read itself stops at the limit, should the file grow.
pub fn read_regular_file(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let len = check_regular_file(path)?;
    let too_big =
        |n: u64| std::io::Error::new(std::io::ErrorKind::InvalidData, past("the file's size", n, MAX_ASSET_BYTES));
    let mut bytes = Vec::with_capacity(len as usize);
    std::fs::File::open(path)?.take(MAX_ASSET_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_ASSET_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}
