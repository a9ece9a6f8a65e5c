//! Hostile and extreme input past the parser (issue 12): each finding as a regression case.
//! Assets that expand without end, files that are not files, numbers the derived bounds and
//! the GPU's f32 cannot hold, and an output pair that must be written whole or not at all.

use airlight_core::geometry::mesh::triangles_from_bytes;
use airlight_core::image::{HdrImage, ToneMap};
use airlight_core::limits::{read_regular_file, MAX_LIGHT_MAP_PIXELS};
use airlight_core::scene::{load_with, parse, Confined, FileSystem};
use airlight_core::texture::Texture;
use airlight_core::Rgb;
use std::path::{Path, PathBuf};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("airlight-hostile-{}-{name}", std::process::id()));
    // Empty, whatever an earlier run whose process had this id left there.
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A glTF of `nodes` (JSON array text) with no meshes, one scene rooted at node 0.
fn gltf_with_nodes(nodes: &str) -> Vec<u8> {
    format!(r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": {nodes}}}"#)
        .into_bytes()
}

#[test]
fn a_gltf_node_cycle_is_refused() {
    // Finding 1: node 0's child is node 1 and node 1's child node 0 (memory grew without end).
    let bytes = gltf_with_nodes(r#"[{"children": [1]}, {"children": [0]}]"#);
    let e = triangles_from_bytes(Path::new("cycle.gltf"), "objects[0].file", &bytes, &FileSystem).unwrap_err();
    assert!(e.message.contains("reached twice"), "{e}");
}

#[test]
fn a_gltf_that_instances_itself_is_refused() {
    // Finding 2: each node lists the next one twice, 24 levels deep: 2^24 instances.
    let nodes: Vec<String> = (0..24)
        .map(|i| if i < 23 { format!(r#"{{"children": [{}, {}]}}"#, i + 1, i + 1) } else { "{}".into() })
        .collect();
    let bytes = gltf_with_nodes(&format!("[{}]", nodes.join(",")));
    let e = triangles_from_bytes(Path::new("dag.gltf"), "objects[0].file", &bytes, &FileSystem).unwrap_err();
    assert!(e.message.contains("reached twice"), "{e}");
}

/// CRC-32 (ISO 3309, the PNG chunk checksum), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

/// A PNG that declares `w` x `h` grey pixels and holds none (the size is read first).
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    let mut chunk = b"IHDR".to_vec();
    chunk.extend_from_slice(&w.to_be_bytes());
    chunk.extend_from_slice(&h.to_be_bytes());
    chunk.extend_from_slice(&[8, 0, 0, 0, 0]);
    out.extend_from_slice(&13u32.to_be_bytes());
    out.extend_from_slice(&chunk);
    out.extend_from_slice(&crc32(&chunk).to_be_bytes());
    // An empty IDAT: the decoder reads the header up to the first image data.
    out.extend_from_slice(&0u32.to_be_bytes());
    out.extend_from_slice(b"IDAT");
    out.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
    out.extend_from_slice(&0u32.to_be_bytes());
    out.extend_from_slice(b"IEND");
    out.extend_from_slice(&crc32(b"IEND").to_be_bytes());
    out
}

#[test]
fn a_light_map_past_the_pixel_limit_is_refused_before_decoding() {
    // Finding 3: a 249 kB PNG of 16000 x 16000 took 9 GB. The header alone says so.
    let e = Texture::from_png(Path::new("huge.png"), "lights[0].light_map", &png_header(16000, 16000)).unwrap_err();
    assert!(e.message.contains("16000x16000") && e.message.contains(&MAX_LIGHT_MAP_PIXELS.to_string()), "{e}");
    // At the limit the size passes, and the missing image data is what fails.
    let e = Texture::from_png(Path::new("ok.png"), "lights[0].light_map", &png_header(4096, 4096)).unwrap_err();
    assert!(!e.message.contains("limit"), "{e}");
}

#[cfg(unix)]
#[test]
fn only_regular_files_are_read() {
    // Finding 3: /dev/zero read until memory ran out; a FIFO hung.
    let e = read_regular_file(Path::new("/dev/zero")).unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
    let dir = temp("folder");
    assert!(read_regular_file(&dir).unwrap_err().to_string().contains("folder"));
    let fifo = dir.join("fifo");
    let _ = std::fs::remove_file(&fifo);
    if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
        let e = read_regular_file(&fifo).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }
    let file = dir.join("small.bin");
    std::fs::write(&file, [1u8, 2, 3]).unwrap();
    assert_eq!(read_regular_file(&file).unwrap(), vec![1, 2, 3]);
}

const SCENE: &str = r#"
[camera]
position = [0.0, 1.0, 5.0]
look_at = [0.0, 1.0, 0.0]
fov_y_deg = 45.0
width = 8
height = 6

[medium]
sigma_t = [0.1, 0.1, 0.1]

[[lights]]
type = "point"
position = [0.0, 3.0, 0.0]
intensity = [10.0, 10.0, 10.0]

[[objects]]
shape = "sphere"
center = [0.9, 0.5, -0.6]
radius = 0.5
"#;

/// Parses SCENE with `from` replaced by `to`; the error's field and message.
fn error_of(from: &str, to: &str) -> (String, String) {
    assert!(SCENE.contains(from), "no `{from}` in the scene");
    let e = parse(Path::new("hostile.toml"), &SCENE.replacen(from, to, 1)).unwrap_err();
    (e.field.clone(), e.message.clone())
}

#[test]
fn numbers_past_the_magnitude_limit_are_refused_where_they_are_written() {
    assert!(parse(Path::new("hostile.toml"), SCENE).is_ok());
    // Findings 4 and 5: bounds that overflow, a centre the GPU's f32 cannot hold, an intensity
    // that made the reference write inf.
    for (from, to, field) in [
        ("radius = 0.5", "radius = 1e308", "objects[0].radius"),
        ("center = [0.9, 0.5, -0.6]", "center = [0.9, 1e308, -0.6]", "objects[0].center"),
        ("intensity = [10.0, 10.0, 10.0]", "intensity = [1e308, 10.0, 10.0]", "lights[0].intensity"),
        ("sigma_t = [0.1, 0.1, 0.1]", "sigma_t = [0.1, 1e13, 0.1]", "medium.sigma_t"),
    ] {
        let (f, m) = error_of(from, to);
        assert_eq!(f, field, "{to}: {m}");
        assert!(m.contains("limit of 1000000000000"), "{to}: {m}");
    }
    let boxed = SCENE.replace(
        "shape = \"sphere\"\ncenter = [0.9, 0.5, -0.6]\nradius = 0.5",
        "shape = \"box\"\nmin = [-1e308, -1.0, -1.0]\nmax = [1e308, 1.0, 1.0]",
    );
    let e = parse(Path::new("hostile.toml"), &boxed).unwrap_err();
    assert_eq!(e.field, "objects[0].min", "{e}");
}

#[test]
fn a_mesh_scaled_past_the_limit_is_refused() {
    let column = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models/column.glb");
    let mesh = format!("shape = \"mesh\"\nfile = \"{}\"\nscale = SCALE", column.display());
    let text = SCENE.replace("shape = \"sphere\"\ncenter = [0.9, 0.5, -0.6]\nradius = 0.5", &mesh);
    assert!(parse(Path::new("hostile.toml"), &text.replace("SCALE", "2.0")).is_ok());
    for scale in ["1e308", "1e12"] {
        // 1e308 is past the limit itself; 1e12 only once it multiplies the column's 2.8 m.
        let Err(e) = parse(Path::new("hostile.toml"), &text.replace("SCALE", scale)) else {
            panic!("scale {scale} was accepted")
        };
        assert_eq!(e.field, "objects[0].scale", "{scale}: {e}");
        assert!(e.message.contains("limit"), "{scale}: {e}");
    }
}

#[test]
fn many_warnings_each_name_their_own_line() {
    // Finding 9: each warning parsed the whole file again (5 000 took 105 s). Every warning
    // still names its object and that object's line.
    let n = 2000;
    let mut text = SCENE.to_string();
    for _ in 0..n {
        text += "\n[[objects]]\nshape = \"sphere\"\ncenter = [0.0, 1.0, 5.0]\nradius = 0.5\n";
    }
    let s = parse(Path::new("many.toml"), &text).unwrap();
    let inside: Vec<&String> = s.warnings.iter().filter(|w| w.contains("the camera is inside")).collect();
    assert_eq!(inside.len(), n);
    let first_line = SCENE.lines().count() + 2;
    for (k, w) in inside.iter().enumerate().step_by(397) {
        let line = first_line + 5 * k;
        assert!(w.starts_with(&format!("many.toml:{line}: objects[{}]", k + 1)), "{w}");
    }
}

#[test]
fn the_output_pair_is_written_whole_or_not_at_all() {
    // Finding 8: with the PNG's path a folder, the EXR was left behind.
    let dir = temp("pair");
    let mut img = HdrImage::new(4, 3);
    img.set(1, 1, Rgb::new(2.0, 1.0, 0.5));
    let (exr, png) = (dir.join("a.exr"), dir.join("a.png"));
    std::fs::create_dir_all(&png).unwrap();
    assert!(img.write_pair(&exr, &png, 0.0, ToneMap::Aces).is_err());
    assert!(!exr.exists(), "the EXR must not be left behind");
    std::fs::remove_dir(&png).unwrap();
    // No pixel that is not a finite number is ever written.
    img.set(2, 0, Rgb::new(f64::NAN, 0.0, 0.0));
    let e = img.write_pair(&exr, &png, 0.0, ToneMap::Aces).unwrap_err();
    assert!(e.to_string().contains("pixel (2, 0)"), "{e}");
    assert!(!exr.exists() && !png.exists());
    img.set(2, 0, Rgb::ZERO);
    img.write_pair(&exr, &png, 0.0, ToneMap::Aces).unwrap();
    assert_eq!(HdrImage::read_exr(&exr).unwrap().get(1, 1), Rgb::new(2.0, 1.0, 0.5));
    assert!(png.is_file());
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn assets_root_confines_every_read() {
    // Finding 11: `../`, absolute paths and glTF buffer URIs could name any file. Confined to a
    // root, each asset that resolves outside it is refused, naming the field; unconfined, the
    // same scene reads it.
    let dir = temp("confined");
    let root = dir.join("root");
    std::fs::create_dir_all(&root).unwrap();
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::fs::write(root.join("inside.obj"), triangle).unwrap();
    std::fs::write(dir.join("outside.obj"), triangle).unwrap();
    let gobo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/textures/gobo.png");
    std::fs::copy(&gobo, dir.join("outside.png")).unwrap();
    std::fs::write(dir.join("outside.bin"), [0u8; 4]).unwrap();
    let gltf = r#"{"asset": {"version": "2.0"}, "buffers": [{"uri": "..%2Foutside.bin", "byteLength": 4}]}"#;
    std::fs::write(root.join("buffer-outside.gltf"), gltf).unwrap();
    let confined = Confined::new(&root).unwrap();
    let mesh = |file: &str| format!("[[objects]]\nshape = \"mesh\"\nfile = {}\n", toml_string(file));
    let spot_map = |file: &str| {
        format!(
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 3.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\ncone_deg = 20.0\nlight_map = {}\n",
            toml_string(file)
        )
    };
    let outside_png = dir.join("outside.png");
    let cases = [
        ("a mesh through ..", mesh("../outside.obj"), "objects[1].file"),
        ("a light map by an absolute path", spot_map(outside_png.to_str().unwrap()), "lights[1].light_map"),
        ("a glTF buffer", mesh("buffer-outside.gltf"), "objects[1].file"),
    ];
    for (what, extra, field) in cases {
        let scene_file = root.join("scene.toml");
        std::fs::write(&scene_file, format!("{SCENE}\n{extra}")).unwrap();
        let e = load_with(&scene_file, &confined).unwrap_err();
        assert_eq!(e.field, field, "{what}: {e}");
        assert!(e.message.contains("outside the assets root"), "{what}: {e}");
        assert!(!e.to_string().contains('\n'), "{what}: one line: {e}");
        // Unconfined, the file outside is read (the glTF then has no triangles).
        match load_with(&scene_file, &FileSystem) {
            Ok(_) => assert!(what != "a glTF buffer"),
            Err(e) => assert!(what == "a glTF buffer" && e.message.contains("no triangles"), "{what}: {e}"),
        }
    }
    // A scene whose assets are all inside loads, confined.
    let scene_file = root.join("scene.toml");
    std::fs::write(&scene_file, format!("{SCENE}\n{}", mesh("inside.obj"))).unwrap();
    let scene = load_with(&scene_file, &confined).unwrap();
    assert_eq!(scene.objects.len(), 2);
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}
