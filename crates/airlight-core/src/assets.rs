//! Where a scene's asset files (light maps, meshes, glTF files and their buffers) are read
//! from, and the tree they may be read from.
//!
//! A scene names its assets relative to its own folder, and a desktop renderer follows the
//! name wherever it leads: `../`, an absolute path, a glTF buffer whose `uri` is
//! `/etc/passwd`. A program that renders scenes it did not write confines the reads to one
//! tree with [`Confined`] (`airlight --assets-root DIR`): every asset, glTF buffers included,
//! must resolve (symbolic links followed) to a regular file inside it. Every read is also
//! bounded by [`crate::limits`] (regular files only, [`crate::limits::MAX_ASSET_BYTES`]).
//!
//! Uses: `error`, `limits`; used by: `crate`, `geometry::mesh`, `scene`, `scene::load`,
//! `scene::validate`.

use crate::limits;
use std::io;
use std::path::{Path, PathBuf};

/// Where a scene's asset files come from.
pub trait AssetSource {
    /// The bytes of the asset at `path` (the scene file's folder joined with the name the scene
    /// gives).
    fn read(&self, path: &Path) -> io::Result<Vec<u8>>;

    /// Whether the file at `path` may be read, by others (a glTF file's external buffers,
    /// which the glTF reader opens itself): an error says why not. By default, whether
    /// [`AssetSource::read`] succeeds.
    fn check(&self, path: &Path) -> io::Result<()> {
        self.read(path).map(|_| ())
    }
}

/// Assets from the file system, wherever their names lead.
pub struct FileSystem;

impl AssetSource for FileSystem {
    /// Reads a regular file of at most [`limits::MAX_ASSET_BYTES`] (a FIFO, a device such as
    /// `/dev/zero` or a folder is refused before reading).
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        limits::read_regular_file(path)
    }

    fn check(&self, path: &Path) -> io::Result<()> {
        limits::check_regular_file(path).map(|_| ())
    }
}

/// Assets from the file system, confined to the tree under one folder: a name that resolves
/// outside it (through `..`, an absolute path or a symbolic link) is refused with
/// [`io::ErrorKind::PermissionDenied`], before anything is read.
#[derive(Debug, Clone)]
pub struct Confined {
    root: PathBuf,
}

impl Confined {
    /// Confines reads to the folder `root` (which must exist).
    pub fn new(root: &Path) -> io::Result<Confined> {
        let real = root.canonicalize().map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", root.display())))?;
        if !real.is_dir() {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("{}: not a folder", root.display())));
        }
        Ok(Confined { root: real })
    }

    /// The root, resolved.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `path` resolved, if it lies inside the root.
    fn inside(&self, path: &Path) -> io::Result<PathBuf> {
        let real = path.canonicalize()?;
        if !real.starts_with(&self.root) {
            return Err(io::Error::new(
                io::ErrorKind::PermissionDenied,
                format!("{} is outside the assets root {}", real.display(), self.root.display()),
            ));
        }
        Ok(real)
    }
}

impl AssetSource for Confined {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        limits::read_regular_file(&self.inside(path)?)
    }

    fn check(&self, path: &Path) -> io::Result<()> {
        limits::check_regular_file(&self.inside(path)?).map(|_| ())
    }
}

/// The file a glTF buffer's `uri` names, relative to the folder of the glTF file, as the glTF
/// reader resolves it: `None` for data URIs (the bytes are in the URI), the path after `file:`
/// or `file://`, else the URI percent-decoded and joined to `base` (glTF 2.0 §3.9.2: URIs are
/// RFC 3986 references). An error for another scheme.
pub fn buffer_file(base: &Path, uri: &str) -> Result<Option<PathBuf>, String> {
    if uri.starts_with("data:") {
        return Ok(None);
    }
    if let Some(rest) = uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
        return Ok(Some(PathBuf::from(rest)));
    }
    if uri.contains(':') {
        return Err(format!("unsupported URI scheme in {:?}", crate::error::one_line(uri, 80)));
    }
    let decoded = urlencoding::decode(uri)
        .map_err(|e| format!("{:?} is not valid percent-encoded UTF-8: {e}", crate::error::one_line(uri, 80)))?;
    Ok(Some(base.join(&*decoded)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("airlight-assets-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("root/maps")).unwrap();
        std::fs::write(dir.join("root/maps/a.png"), b"inside").unwrap();
        std::fs::write(dir.join("secret.txt"), b"outside").unwrap();
        dir
    }

    #[test]
    fn confined_reads_inside_and_refuses_outside() {
        let dir = tree("confined");
        let c = Confined::new(&dir.join("root")).unwrap();
        assert_eq!(c.read(&dir.join("root/maps/a.png")).unwrap(), b"inside");
        // `..` that stays inside is fine; one that leaves is not, nor an absolute path.
        assert_eq!(c.read(&dir.join("root/maps/../maps/a.png")).unwrap(), b"inside");
        for outside in [dir.join("root/../secret.txt"), dir.join("secret.txt")] {
            let e = c.read(&outside).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::PermissionDenied, "{e}");
            assert!(e.to_string().contains("outside the assets root"), "{e}");
            assert_eq!(c.check(&outside).unwrap_err().kind(), io::ErrorKind::PermissionDenied);
        }
        // A missing file is not found, whichever side it would be on.
        assert_eq!(c.read(&dir.join("root/none.png")).unwrap_err().kind(), io::ErrorKind::NotFound);
        // The root itself must be a folder.
        assert!(Confined::new(&dir.join("secret.txt")).is_err());
        assert!(Confined::new(&dir.join("absent")).is_err());
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_out_of_the_root_is_refused() {
        let dir = tree("link");
        std::os::unix::fs::symlink(dir.join("secret.txt"), dir.join("root/maps/link.png")).unwrap();
        let c = Confined::new(&dir.join("root")).unwrap();
        let e = c.read(&dir.join("root/maps/link.png")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::PermissionDenied, "{e}");
        // Unconfined, the link is followed.
        assert_eq!(FileSystem.read(&dir.join("root/maps/link.png")).unwrap(), b"outside");
    }

    #[test]
    fn buffer_uris_resolve_as_the_gltf_reader_does() {
        let base = Path::new("/scenes/models");
        assert_eq!(buffer_file(base, "data:application/octet-stream;base64,AAAA"), Ok(None));
        assert_eq!(buffer_file(base, "a%20b.bin"), Ok(Some(base.join("a b.bin"))));
        assert_eq!(buffer_file(base, "..%2F..%2Fetc%2Fpasswd"), Ok(Some(base.join("../../etc/passwd"))));
        assert_eq!(buffer_file(base, "file:///etc/passwd"), Ok(Some(PathBuf::from("/etc/passwd"))));
        assert_eq!(buffer_file(base, "file:/etc/passwd"), Ok(Some(PathBuf::from("/etc/passwd"))));
        assert!(buffer_file(base, "https://example.com/a.bin").is_err());
    }
}
