//! Reading a scene file: a TOML scene, or a glTF file given alone (with the TOML of the same
//! name beside it where there is one, else in a default medium).
//!
//! Uses the validator (`scene::validate`); used by the front ends through [`crate::scene::load()`].
//!
//! Uses: `assets`, `error`, `scene`, `scene::validate`; used by: `scene`.

use super::validate::{parse_generated, parse_with};
use super::Scene;
use crate::assets::{AssetSource, FileSystem};
use crate::error::InputError;
use std::path::Path;

/// Reads and validates a scene file; asset paths are relative to the scene file's folder. A
/// glTF file (`.gltf`, `.glb`) is a scene too: see [`load_alone`].
pub fn load(path: &Path) -> Result<Scene, InputError> {
    load_with(path, &FileSystem)
}

/// [`load`] with the assets read from `assets` (e.g. [`Confined`](crate::assets::Confined) to one tree; the scene file
/// itself is read from `path` as given).
pub fn load_with(path: &Path, assets: &dyn AssetSource) -> Result<Scene, InputError> {
    if is_gltf(path) {
        return load_alone_with(path, assets);
    }
    let text =
        std::fs::read_to_string(path).map_err(|e| InputError::new(path, "", format!("cannot read scene file: {e}")))?;
    parse_with(path, &text, assets)
}

/// The medium of a glTF given alone, without a TOML file beside it.
pub const DEFAULT_MEDIUM: &str =
    "[medium]\nsigma_t = [0.02, 0.02, 0.02]\nalbedo = [0.9, 0.9, 0.9]\nphase = { model = \"henyey-greenstein\", g = 0.3 }\n";

/// Whether `path` names a glTF file (by its extension).
pub fn is_gltf(path: &Path) -> bool {
    matches!(path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref(), Some("gltf" | "glb"))
}

/// A glTF file as a whole scene: with the TOML file of the same name beside it where there is
/// one (its `[gltf] file` defaulting to this glTF: the TOML adds the medium, more lights or
/// objects, or a camera), else the file alone in [`DEFAULT_MEDIUM`] (said in a warning). The
/// glTF must then hold a perspective camera.
pub fn load_alone(path: &Path) -> Result<Scene, InputError> {
    load_alone_with(path, &FileSystem)
}

/// [`load_alone`] with the glTF and its buffers read from `assets` (the TOML beside it, a
/// scene file, from the file system).
pub fn load_alone_with(path: &Path, assets: &dyn AssetSource) -> Result<Scene, InputError> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
    let source = format!("[gltf]\nfile = {}\n", toml::Value::String(name.to_string()));
    let beside = path.with_extension("toml");
    if beside.is_file() {
        let text = std::fs::read_to_string(&beside)
            .map_err(|e| InputError::new(&beside, "", format!("cannot read scene file: {e}")))?;
        // The TOML's own [gltf] wins; otherwise the glTF given joins it (a table appended at the
        // end keeps the TOML's line numbers for its messages).
        let names_one = text.parse::<toml::Table>().map(|t| t.contains_key("gltf")).unwrap_or(false);
        let text = if names_one { text } else { format!("{text}\n{source}") };
        return parse_with(&beside, &text, assets);
    }
    let mut scene = parse_generated(path, &format!("{source}{DEFAULT_MEDIUM}"), assets)?;
    scene.warnings.push(format!(
        "{}: no {} beside it, so the medium is airlight's default (sigma_t 0.02 1/m everywhere, albedo 0.9, Henyey-Greenstein g = 0.3); write that file with a [medium] table to change it",
        path.display(),
        beside.file_name().and_then(|n| n.to_str()).unwrap_or_default()
    ));
    Ok(scene)
}
