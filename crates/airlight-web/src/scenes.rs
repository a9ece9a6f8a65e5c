//! The bundled scenes and their assets (light maps, meshes), compiled into the module: a page has
//! no file system, so scenes are parsed with an [`AssetSource`] that serves these bytes. Used by
//! the page's [`App`](crate::App).
//!
//! Uses: nothing; used by: `crate`, `prepare`.

use airlight_core::scene::AssetSource;
use std::path::Path;
use wasm_bindgen::prelude::*;

/// The bundled scenes, by name, with their text.
pub(crate) const SCENES: &[(&str, &str)] = &[
    ("sky-noon", include_str!("../../../scenes/sky-noon.toml")),
    ("sunset", include_str!("../../../scenes/sunset.toml")),
    ("twilight", include_str!("../../../scenes/twilight.toml")),
    ("earth-from-space", include_str!("../../../scenes/earth-from-space.toml")),
    ("sky-shafts", include_str!("../../../scenes/sky-shafts.toml")),
    ("stage", include_str!("../../../scenes/stage.toml")),
    ("example", include_str!("../../../scenes/example.toml")),
    ("window", include_str!("../../../scenes/window.toml")),
    ("lamp", include_str!("../../../scenes/lamp.toml")),
];

/// The assets the bundled scenes name, by their path under `scenes/`.
pub(crate) const ASSETS: &[(&str, &[u8])] = &[
    ("textures/gobo.png", include_bytes!("../../../scenes/textures/gobo.png")),
    ("textures/lamp_pattern.png", include_bytes!("../../../scenes/textures/lamp_pattern.png")),
    ("textures/stained_glass.png", include_bytes!("../../../scenes/textures/stained_glass.png")),
    ("textures/orientation.png", include_bytes!("../../../scenes/textures/orientation.png")),
    ("models/shade.obj", include_bytes!("../../../scenes/models/shade.obj")),
    ("models/column.obj", include_bytes!("../../../scenes/models/column.obj")),
    ("models/column.glb", include_bytes!("../../../scenes/models/column.glb")),
];

/// Serves [`ASSETS`] to the scene parser: a path matches the asset whose name it ends with.
pub(crate) struct Bundled;

impl AssetSource for Bundled {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        ASSETS
            .iter()
            .find(|(name, _)| path.ends_with(name))
            .map(|(_, bytes)| bytes.to_vec())
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "not bundled with the web page"))
    }
}

/// The names of the bundled scenes, for the page's menu.
#[wasm_bindgen]
pub fn scene_names() -> Vec<String> {
    SCENES.iter().map(|(n, _)| n.to_string()).collect()
}
