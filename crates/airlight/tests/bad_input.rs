//! Bad input gets one clear line naming the file, the field and the line, exit status 2, and
//! no output file; suspicious but valid input gets a warning and renders.

use std::path::{Path, PathBuf};
use std::process::Command;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").canonicalize().unwrap()
}

/// A small valid scene using every kind of light and shape.
fn base() -> String {
    let a = assets();
    format!(
        r#"[camera]
position = [0.0, 1.6, 8.0]
look_at = [0.0, 1.2, 0.0]
up = [0.0, 1.0, 0.0]
fov_y_deg = 45.0
width = 6
height = 8

[medium]
sigma_t = [0.08, 0.08, 0.08]
albedo = [0.9, 0.9, 0.9]
phase = {{ model = "henyey-greenstein", g = 0.4 }}

[[lights]]
type = "spot"
position = [0.0, 3.8, 0.0]
direction = [0.0, -1.0, 0.0]
intensity = [60.0, 60.0, 60.0]
cone_deg = 25.0
edge_deg = 5.0
light_map = "{gobo}"

[[lights]]
type = "point"
position = [2.0, 3.0, -1.0]
intensity = [10.0, 8.0, 6.0]

[[objects]]
shape = "sphere"
center = [0.0, 2.0, 0.0]
radius = 0.4

[[objects]]
shape = "mesh"
file = "{column}"
albedo = [0.6, 0.6, 0.6]
"#,
        gobo = a.join("textures/gobo.png").display(),
        column = a.join("models/column.glb").display()
    )
}

struct Run {
    code: i32,
    stderr: String,
    scene: PathBuf,
    out_exists: bool,
}

fn run(name: &str, text: &str) -> Run {
    let dir = std::env::temp_dir().join(format!("airlight-bad-input-{}-{name}", std::process::id()));
    // Empty, whatever an earlier run whose process had this id left there.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("out.png");
    let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    let out_exists = out.exists() || dir.join("out.exr").exists();
    let stray = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"))
        .count();
    assert_eq!(stray, 0, "{name}: temporary files left behind");
    Run {
        code: o.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        scene,
        out_exists,
    }
}

/// Replaces `from` (which must occur) with `to` in the base scene, runs it, and checks the
/// error: exit 2, one line, names the scene file, `field` and `line` (if given), and `says`.
fn bad(name: &str, from: &str, to: &str, field: &str, line: Option<usize>, says: &str) {
    let text = base();
    assert!(text.contains(from), "{name}: the base scene has no `{from}`");
    let r = run(name, &text.replacen(from, to, 1));
    assert_eq!(r.code, 2, "{name}: exit status {} with stderr {}", r.code, r.stderr);
    assert!(!r.out_exists, "{name}: an output file was written");
    let lines: Vec<&str> = r.stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(lines.len(), 1, "{name}: expected one error line, got {}", r.stderr);
    let l = lines[0];
    let want_prefix = match line {
        Some(n) => format!("error: {}:{n}: ", r.scene.display()),
        None => format!("error: {}", r.scene.display()),
    };
    assert!(l.starts_with(&want_prefix), "{name}: `{l}` should start with `{want_prefix}`");
    assert!(l.contains(field), "{name}: `{l}` should name the field `{field}`");
    assert!(l.contains(says), "{name}: `{l}` should say `{says}`");
}

#[test]
fn the_base_scene_is_valid_and_renders() {
    let r = run("valid", &base());
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.out_exists);
}

#[test]
fn malformed_toml() {
    bad("malformed", "[medium]", "[medium", "", Some(9), "");
}

#[test]
fn unknown_key_suggests_the_near_miss() {
    bad("unknown", "sigma_t =", "sigmat =", "medium", Some(10), "did you mean `sigma_t`?");
    bad("unknown-light", "cone_deg = 25.0", "cone_degs = 25.0", "lights[0]", Some(19), "did you mean `cone_deg`?");
}

#[test]
fn wrong_types() {
    bad("type-fov", "fov_y_deg = 45.0", "fov_y_deg = \"wide\"", "camera.fov_y_deg", Some(5), "invalid type");
    bad(
        "type-vec",
        "position = [0.0, 1.6, 8.0]",
        "position = [0.0, 1.6]",
        "camera.position",
        Some(2),
        "invalid length",
    );
}

#[test]
fn nan_and_infinite_numbers() {
    bad("nan", "sigma_t = [0.08, 0.08, 0.08]", "sigma_t = [nan, 0.08, 0.08]", "medium.sigma_t", Some(10), "finite");
    bad("inf", "fov_y_deg = 45.0", "fov_y_deg = inf", "camera.fov_y_deg", Some(5), "finite");
    bad("inf-radius", "radius = 0.4", "radius = -inf", "objects[0].radius", Some(31), "finite");
}

#[test]
fn negative_coefficients_and_albedo_above_one() {
    bad(
        "negative",
        "sigma_t = [0.08, 0.08, 0.08]",
        "sigma_t = [0.08, -0.08, 0.08]",
        "medium.sigma_t",
        Some(10),
        "negative",
    );
    bad("albedo", "albedo = [0.9, 0.9, 0.9]", "albedo = [0.9, 1.2, 0.9]", "medium.albedo", Some(11), "[0, 1]");
    bad(
        "object-albedo",
        "albedo = [0.6, 0.6, 0.6]",
        "albedo = [0.6, 0.6, 1.01]",
        "objects[1].albedo",
        Some(36),
        "[0, 1]",
    );
    bad(
        "negative-intensity",
        "intensity = [10.0, 8.0, 6.0]",
        "intensity = [10.0, -8.0, 6.0]",
        "lights[1].intensity",
        Some(26),
        "negative",
    );
}

#[test]
fn phase_g_outside_the_open_interval() {
    bad("g1", "g = 0.4", "g = 1.0", "medium.phase.g", Some(12), "(-1, 1)");
    bad("g-1", "g = 0.4", "g = -1.5", "medium.phase.g", Some(12), "(-1, 1)");
    bad(
        "model",
        "henyey-greenstein",
        "henyey-greenstien",
        "medium.phase.model",
        Some(12),
        "did you mean \"henyey-greenstein\"?",
    );
}

#[test]
fn field_of_view_and_image_size() {
    bad("fov0", "fov_y_deg = 45.0", "fov_y_deg = 0.0", "camera.fov_y_deg", Some(5), "(0, 180)");
    bad("fov180", "fov_y_deg = 45.0", "fov_y_deg = 180.0", "camera.fov_y_deg", Some(5), "(0, 180)");
    bad("width0", "width = 6", "width = 0", "camera.width", Some(6), "1..=16384");
    bad("height-big", "height = 8", "height = 16385", "camera.height", Some(7), "1..=16384");
}

#[test]
fn zero_length_and_parallel_vectors() {
    bad("look-at", "look_at = [0.0, 1.2, 0.0]", "look_at = [0.0, 1.6, 8.0]", "camera.look_at", Some(3), "must differ");
    bad("up-parallel", "up = [0.0, 1.0, 0.0]", "up = [0.0, -0.4, -8.0]", "camera.up", Some(4), "parallel");
    bad("up-zero", "up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 0.0]", "camera.up", Some(4), "zero-length");
    bad(
        "direction-zero",
        "direction = [0.0, -1.0, 0.0]",
        "direction = [0.0, 0.0, 0.0]",
        "lights[0].direction",
        Some(17),
        "zero-length",
    );
}

#[test]
fn quad_edges_and_box_extents() {
    let text = base();
    let quad = text.replace(
        "shape = \"sphere\"\ncenter = [0.0, 2.0, 0.0]\nradius = 0.4",
        "shape = \"quad\"\ncorner = [0.0, 2.0, 0.0]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [-2.0, 0.0, 0.0]",
    );
    let r = run("quad-parallel", &quad);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("objects[0].edge_v") && r.stderr.contains("parallel to edge_u"), "{}", r.stderr);
    assert!(r.stderr.contains(":32: "), "the line of edge_v: {}", r.stderr);
    let boxed = text.replace(
        "shape = \"sphere\"\ncenter = [0.0, 2.0, 0.0]\nradius = 0.4",
        "shape = \"box\"\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 0.0, 1.0]",
    );
    let r = run("box-flat", &boxed);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("objects[0].max") && r.stderr.contains("greater than min"), "{}", r.stderr);
}

#[test]
fn integers_are_accepted_where_numbers_are_expected() {
    let r = run(
        "integers",
        &base().replace("fov_y_deg = 45.0", "fov_y_deg = 45").replace("cone_deg = 25.0", "cone_deg = 25"),
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn cone_and_edge() {
    bad("cone95", "cone_deg = 25.0", "cone_deg = 95.0", "lights[0].cone_deg", Some(19), "(0, 90]");
    bad("cone0", "cone_deg = 25.0", "cone_deg = 0.0", "lights[0].cone_deg", Some(19), "(0, 90]");
    bad("edge", "edge_deg = 5.0", "edge_deg = 30.0", "lights[0].edge_deg", Some(20), "[0, cone_deg");
    bad(
        "point-cone",
        "intensity = [10.0, 8.0, 6.0]",
        "intensity = [10.0, 8.0, 6.0]\ncone_deg = 3.0",
        "lights[1].cone_deg",
        Some(27),
        "does not apply to a point light",
    );
    bad("light-type", "type = \"point\"", "type = \"pointy\"", "lights[1].type", Some(24), "did you mean \"point\"?");
}

#[test]
fn missing_and_malformed_assets() {
    let dir = std::env::temp_dir().join(format!("airlight-bad-assets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let junk_png = dir.join("junk.png");
    std::fs::write(&junk_png, b"this is not a png").unwrap();
    let junk_glb = dir.join("junk.glb");
    std::fs::write(&junk_glb, b"glTF\x02\x00\x00\x00garbage").unwrap();
    let bad_obj = dir.join("bad.obj");
    std::fs::write(&bad_obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    let a = assets();
    let gobo = a.join("textures/gobo.png").display().to_string();
    let column = a.join("models/column.glb").display().to_string();
    bad("missing-png", &gobo, "/nonexistent/gobo.png", "lights[0].light_map", Some(21), "cannot read light map");
    bad("junk-png", &gobo, &junk_png.display().to_string(), "lights[0].light_map", Some(21), "not a readable PNG");
    bad("missing-mesh", &column, "/nonexistent/column.glb", "objects[1].file", Some(35), "not found");
    bad("junk-glb", &column, &junk_glb.display().to_string(), "objects[1].file", Some(35), "not a readable glTF");
    bad("bad-obj", &column, &bad_obj.display().to_string(), "objects[1].file", Some(35), "out of bounds");
    bad("mesh-format", &column, &junk_png.display().to_string(), "objects[1].file", Some(35), "unknown mesh format");
}

#[test]
fn suspicious_scenes_warn_but_render() {
    let text = base();
    // No lights at all.
    let start = text.find("[[lights]]").unwrap();
    let end = text.find("[[objects]]").unwrap();
    let no_lights = format!("{}{}", &text[..start], &text[end..]);
    let r = run("no-lights", &no_lights);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("warning") && r.stderr.contains("no lights"), "{}", r.stderr);
    assert!(r.out_exists);
    // The camera inside the sphere.
    let inside = text.replace("center = [0.0, 2.0, 0.0]\nradius = 0.4", "center = [0.0, 1.6, 8.0]\nradius = 0.4");
    let r = run("inside", &inside);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("warning") && r.stderr.contains("camera is inside") && r.stderr.contains("objects[0]"),
        "{}",
        r.stderr
    );
}

#[test]
fn bad_output_path_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("airlight-bad-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args(["render", scene.to_str().unwrap(), "-o", dir.join("out.jpg").to_str().unwrap()])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".exr or .png"));
}

#[test]
fn unknown_method_in_the_scene_names_the_near_miss() {
    bad(
        "method",
        "[medium]",
        "[render]\nmethod = \"dobashi2002-plane\"\n\n[medium]",
        "render.method",
        Some(10),
        "did you mean \"dobashi2002-planes\"?",
    );
}

/// An unknown method on the command line is a usage error (exit 2) that lists the methods,
/// for each command that takes one.
#[test]
fn unknown_method_on_the_command_line_is_a_usage_error() {
    let dir = std::env::temp_dir().join(format!("airlight-bad-method-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base()).unwrap();
    let out = dir.join("out.png");
    let (scene, out) = (scene.to_str().unwrap(), out.to_str().unwrap());
    for args in [
        vec!["render", scene, "-o", out, "--method", "foo"],
        vec!["compare", scene, "--methods", "dobashi2002,foo"],
        vec!["view", scene, "--method", "foo"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_airlight")).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for m in ["reference", "dobashi2002", "dobashi2002-planes", "dobashi2000", "interleaved", "raymarch"] {
            assert!(err.contains(m), "{args:?}: `{err}` should list {m}");
        }
        assert!(!dir.join("out.png").exists() && !dir.join("out.exr").exists());
    }
}

/// Command-line values that cannot be used are usage errors, exit 2, like clap's own.
#[test]
fn bad_command_line_values_exit_2() {
    let dir = std::env::temp_dir().join(format!("airlight-bad-values-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base()).unwrap();
    let out = dir.join("out.png");
    for (flag, value, says) in [
        ("--tolerance", "nan", "--tolerance"),
        ("--width", "0", "--width"),
        ("--exposure", "nan", "--exposure"),
        ("--tonemap", "filmic", "--tonemap"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
            .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), flag, value])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(says), "{flag} {value}: {err}");
        assert!(!out.exists() && !dir.join("out.exr").exists(), "{flag} {value}: an output was written");
    }
}

/// The EXR and the PNG are a pair: when the PNG cannot be written (its path is a folder),
/// the EXR is not left behind either.
#[test]
fn an_unwritable_png_leaves_no_exr() {
    let dir = std::env::temp_dir().join(format!("airlight-bad-pair-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("out.png")).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args(["render", scene.to_str().unwrap(), "-o", dir.join("out.exr").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join("out.exr").exists(), "the EXR was left behind");
    let stray = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"))
        .count();
    assert_eq!(stray, 0);
}

/// A duplicate key is named; a quoted key holding a newline still gives one line.
#[test]
fn duplicate_and_odd_keys_are_named_on_one_line() {
    bad(
        "duplicate",
        "fov_y_deg = 45.0",
        "fov_y_deg = 45.0\nfov_y_deg = 50.0",
        "",
        Some(6),
        "duplicate key `fov_y_deg`",
    );
    bad("newline-key", "fov_y_deg = 45.0", "fov_y_deg = 45.0\n\"fov\\ny\" = 1.0", "camera.", Some(6), "unknown field");
}

/// `--assets-root`: the base scene's light map and mesh lie under scenes/; confined to the
/// scene's own folder they are refused (exit 2, the field named, nothing written), confined to
/// scenes/ the scene renders; a root that is not a folder is a usage error.
#[test]
fn assets_root_confines_the_reads() {
    let dir = std::env::temp_dir().join(format!("airlight-bad-input-{}-assets-root", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base()).unwrap();
    let out = dir.join("out.exr");
    let render = |root: &Path| {
        Command::new(env!("CARGO_BIN_EXE_airlight"))
            .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--assets-root"])
            .arg(root)
            .output()
            .unwrap()
    };
    let o = render(&dir);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("lights[0].light_map") && stderr.contains("outside the assets root"), "{stderr}");
    assert!(!out.exists());
    let o = render(&assets());
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
    let o = render(&dir.join("absent"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with("error: --assets-root"), "{stderr}");
}
