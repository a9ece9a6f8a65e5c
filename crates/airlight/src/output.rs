//! Writing a rendered image: the EXR (reference format) and the PNG display copy, side by side.
//!
//! Uses: nothing; used by: `crate`, `render`, `view::state`.

use crate::Failure;
use airlight_core::image::{HdrImage, ToneMap};
use std::path::{Path, PathBuf};

/// The two files written for an output path: `x.png` or `x.exr` gives both `x.exr` and
/// `x.png`; another extension is an error.
pub fn output_paths(out: &Path) -> Result<(PathBuf, PathBuf), Failure> {
    match out.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("png") | Some("exr") => Ok((out.with_extension("exr"), out.with_extension("png"))),
        _ => Err(Failure::Other(format!("{}: the output must end in .exr or .png (both are written)", out.display()))),
    }
}

/// Writes both files as a pair: neither is left behind when one cannot be written, and an
/// image with a non-finite pixel writes nothing.
pub fn write_both(img: &HdrImage, out: &Path, exposure: f64, tonemap: ToneMap) -> Result<(PathBuf, PathBuf), Failure> {
    let (exr, png) = output_paths(out)?;
    if let Some(dir) = exr.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| Failure::Other(format!("{}: cannot create folder: {e}", dir.display())))?;
    }
    img.write_pair(&exr, &png, exposure, tonemap)
        .map_err(|e| Failure::Other(format!("cannot write the images: {e}")))?;
    Ok((exr, png))
}
