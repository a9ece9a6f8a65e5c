//! Scenes drawn from a glTF file: a glTF written here with a floor, a point light, a spot light
//! and a camera, against the same scene typed out in TOML (lights, camera, an OBJ of the
//! floor), field by field and rendered by the reference.

use airlight_core::light::Light;
use airlight_core::reference::Reference;
use airlight_core::scene::{load, Scene};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// A fresh folder for one test's files.
fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("airlight-gltf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The floor: a 6 m square at y = 0 as two triangles.
const FLOOR: [[f32; 3]; 4] = [[-3.0, 0.0, -3.0], [3.0, 0.0, -3.0], [3.0, 0.0, 3.0], [-3.0, 0.0, 3.0]];
const FLOOR_INDICES: [u16; 6] = [0, 2, 1, 0, 3, 2];

/// A quaternion (x, y, z, w) turning by `deg` about the x axis.
fn about_x(deg: f64) -> [f64; 4] {
    let h = deg.to_radians() / 2.0;
    [h.sin(), 0.0, 0.0, h.cos()]
}

/// Writes `scene.gltf` and `scene.bin` into `dir`: the floor (base colour 0.6, 0.5, 0.4), a point
/// light of 50 W/sr at [0.5, 2, 0.3] (in candela: x 683), a spot light of 80 W/sr at [-1, 3, 0]
/// turned 60° down about x (inner 0.2, outer 0.35 rad), and a camera at [0, 1.5, 5] pitched 10°
/// down (yfov 0.8 rad, aspect 1.5). `spot_outer` overrides the spot's outer angle.
fn write_gltf(dir: &Path, spot_outer: f64, with_camera: bool) {
    let mut bin: Vec<u8> = FLOOR.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    bin.extend(FLOOR_INDICES.iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    let (spot, cam) = (about_x(-60.0), about_x(-10.0));
    let camera_node = if with_camera { ", 3" } else { "" };
    let json = format!(
        r#"{{
  "asset": {{ "version": "2.0", "generator": "airlight tests" }},
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {{ "KHR_lights_punctual": {{ "lights": [
    {{ "type": "point", "color": [1.0, 0.9, 0.8], "intensity": {point} }},
    {{ "type": "spot", "color": [0.7, 0.8, 1.0], "intensity": {spot_i}, "range": 40.0,
       "spot": {{ "innerConeAngle": 0.2, "outerConeAngle": {spot_outer} }} }}
  ] }} }},
  "scene": 0,
  "scenes": [{{ "nodes": [0, 1, 2{camera_node}] }}],
  "nodes": [
    {{ "name": "floor", "mesh": 0 }},
    {{ "name": "lamp", "translation": [0.5, 2.0, 0.3], "extensions": {{ "KHR_lights_punctual": {{ "light": 0 }} }} }},
    {{ "name": "spot", "translation": [-1.0, 3.0, 0.0], "rotation": [{s0}, {s1}, {s2}, {s3}],
       "extensions": {{ "KHR_lights_punctual": {{ "light": 1 }} }} }},
    {{ "name": "camera", "translation": [0.0, 1.5, 5.0], "rotation": [{c0}, {c1}, {c2}, {c3}], "camera": 0 }}
  ],
  "cameras": [{{ "type": "perspective", "perspective": {{ "yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1 }} }}],
  "materials": [{{ "pbrMetallicRoughness": {{ "baseColorFactor": [0.6, 0.5, 0.4, 1.0] }} }}],
  "meshes": [{{ "primitives": [{{ "attributes": {{ "POSITION": 0 }}, "indices": 1, "material": 0 }}] }}],
  "buffers": [{{ "uri": "scene.bin", "byteLength": {len} }}],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 48 }},
    {{ "buffer": 0, "byteOffset": 48, "byteLength": 12 }}
  ],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-3, 0, -3], "max": [3, 0, 3] }},
    {{ "bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR" }}
  ]
}}"#,
        point = 50.0 * 683.0,
        spot_i = 80.0 * 683.0,
        len = bin.len(),
        s0 = spot[0],
        s1 = spot[1],
        s2 = spot[2],
        s3 = spot[3],
        c0 = cam[0],
        c1 = cam[1],
        c2 = cam[2],
        c3 = cam[3],
    );
    std::fs::write(dir.join("scene.gltf"), json).unwrap();
}

const MEDIUM: &str = "[medium]\nsigma_t = [0.1, 0.1, 0.1]\nalbedo = [0.9, 0.9, 0.9]\nphase = { model = \"henyey-greenstein\", g = 0.4 }\n";

/// The same scene typed out: the camera, the lights in airlight's units, the floor as an OBJ.
fn typed_scene(dir: &Path) -> Scene {
    let obj = "v -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 3 2\nf 1 4 3\n";
    std::fs::write(dir.join("floor.obj"), obj).unwrap();
    let (s10, c10) = 10f64.to_radians().sin_cos();
    let (s60, c60) = 60f64.to_radians().sin_cos();
    let toml = format!(
        "[camera]\nposition = [0.0, 1.5, 5.0]\nlook_at = [0.0, {}, {}]\nup = [0.0, {c10}, {}]\nfov_y_deg = {}\nwidth = 48\nheight = 32\n\
         {MEDIUM}\n\
         [[lights]]\ntype = \"point\"\nposition = [0.5, 2.0, 0.3]\nintensity = [50.0, 45.0, 40.0]\n\
         [[lights]]\ntype = \"spot\"\nposition = [-1.0, 3.0, 0.0]\ndirection = [0.0, {}, {}]\nintensity = [56.0, 64.0, 80.0]\n\
         cone_deg = {}\nedge_deg = {}\n\
         [[objects]]\nshape = \"mesh\"\nfile = \"floor.obj\"\nalbedo = [0.6, 0.5, 0.4]\n",
        1.5 - s10,
        5.0 - c10,
        -s10,
        0.8f64.to_degrees(),
        -s60,
        -c60,
        0.35f64.to_degrees(),
        (0.35f64 - 0.2).to_degrees(),
    );
    std::fs::write(dir.join("typed.toml"), toml).unwrap();
    load(&dir.join("typed.toml")).unwrap()
}

fn gltf_scene(dir: &Path, extra: &str) -> Result<Scene, String> {
    let toml = format!("[gltf]\nfile = \"scene.gltf\"\nwidth = 48\n{extra}\n{MEDIUM}");
    std::fs::write(dir.join("from-gltf.toml"), toml).unwrap();
    load(&dir.join("from-gltf.toml")).map_err(|e| e.to_string())
}

fn close(a: glam::DVec3, b: glam::DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol * b.abs().max_element().max(1.0)
}

#[test]
fn a_gltf_with_lights_and_a_camera_is_the_typed_scene() {
    let dir = folder("equal");
    write_gltf(&dir, 0.35, true);
    let typed = typed_scene(&dir);
    let from = gltf_scene(&dir, "").unwrap();

    // The camera: the node's -z and +y, yfov, 48 wide and 48 / 1.5 high.
    let (a, b) = (&from.camera, &typed.camera);
    assert_eq!((a.width, a.height), (48, 32));
    assert!(
        close(a.position, b.position, 1e-6) && close(a.look_at, b.look_at, 1e-6) && close(a.up, b.up, 1e-6),
        "{a:?} vs {b:?}"
    );
    assert!((a.fov_y_deg - b.fov_y_deg).abs() < 1e-5, "{} vs {}", a.fov_y_deg, b.fov_y_deg);

    // The lights, in airlight's units (candela / 683 = W/sr) and cones.
    assert_eq!(from.lights.len(), 2);
    match (&from.lights[0], &typed.lights[0]) {
        (Light::Point { position: p, intensity: i, .. }, Light::Point { position: q, intensity: j, .. }) => {
            assert!(close(*p, *q, 1e-6) && close(*i, *j, 1e-6), "{i} vs {j}");
        }
        other => panic!("{other:?}"),
    }
    match (&from.lights[1], &typed.lights[1]) {
        (
            Light::Spot { position: p, frame: f, intensity: i, cone: c, edge: e, .. },
            Light::Spot { position: q, frame: g, intensity: j, cone: d, edge: k, .. },
        ) => {
            assert!(close(*p, *q, 1e-6) && close(f.forward, g.forward, 1e-6) && close(*i, *j, 1e-6));
            assert!((c - d).abs() < 1e-6 && (e - k).abs() < 1e-6, "cone {c} {d}, edge {e} {k}");
        }
        other => panic!("{other:?}"),
    }
    // The floor with its material's colour; the range is reported as ignored.
    assert_eq!(from.objects.len(), 1);
    assert!(close(from.objects[0].albedo, glam::DVec3::new(0.6, 0.5, 0.4), 1e-6));
    assert!(from.warnings.iter().any(|w| w.contains("range")), "{:?}", from.warnings);

    // Rendered by the reference, the two are the same picture.
    let render = |s: &Scene| Reference::new(s, 1e-6).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let (ia, ib) = (render(&from), render(&typed));
    let stats = airlight_core::metrics::compare(&ia, &ib);
    let peak = ib.pixels.iter().map(|p| p.max_element()).fold(0.0, f64::max);
    assert!(peak > 1e-3, "the typed scene renders black");
    assert!(
        stats.relative_rmse < 1e-4 && stats.energy < 1e-4,
        "rel. RMSE {:.2e}, energy {:.2e}",
        stats.relative_rmse,
        stats.energy
    );
}

#[test]
fn the_toml_camera_and_light_scale_win() {
    let dir = folder("override");
    write_gltf(&dir, 0.35, true);
    let cam =
        "[camera]\nposition = [0.0, 2.0, 6.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_y_deg = 40.0\nwidth = 20\nheight = 10\n";
    let s = gltf_scene(&dir, &format!("light_scale = 0.002\n{cam}")).unwrap();
    assert_eq!((s.camera.width, s.camera.height, s.camera.fov_y_deg), (20, 10, 40.0));
    let Light::Point { intensity, .. } = &s.lights[0] else { panic!() };
    assert!((intensity.x - 50.0 * 683.0 * 0.002).abs() < 1e-6, "{intensity}");
}

#[test]
fn bad_gltf_scenes_name_the_file_and_field() {
    let dir = folder("bad");
    // A spot cone wider than glTF allows.
    write_gltf(&dir, 2.0, true);
    let e = gltf_scene(&dir, "").unwrap_err();
    assert!(e.contains("gltf.file") && e.contains("scene.gltf") && e.contains("node 2") && e.contains("outer"), "{e}");
    // No camera in the file and none in the TOML.
    write_gltf(&dir, 0.35, false);
    let e = gltf_scene(&dir, "").unwrap_err();
    assert!(e.contains("camera") && e.contains("is required"), "{e}");
    // A file that is not glTF, on one line.
    std::fs::write(dir.join("scene.gltf"), "{ not json").unwrap();
    let e = gltf_scene(&dir, "").unwrap_err();
    assert!(e.contains("gltf.file") && e.contains("not a readable glTF file") && !e.contains('\n'), "{e}");
    // A missing file; an unknown key.
    std::fs::remove_file(dir.join("scene.gltf")).unwrap();
    let e = gltf_scene(&dir, "").unwrap_err();
    assert!(e.contains("glTF file not found"), "{e}");
    let e = gltf_scene(&dir, "lights = true").unwrap_err();
    assert!(e.contains("lights") && e.contains("gltf"), "{e}");
}

#[test]
fn a_gltf_alone_is_a_scene_with_the_toml_beside_it_as_its_override() {
    let dir = folder("alone");
    write_gltf(&dir, 0.35, true);
    // Alone: the default medium, said in a warning; the glTF's lights and camera.
    let s = load(&dir.join("scene.gltf")).unwrap();
    assert_eq!(s.lights.len(), 2);
    assert_eq!(s.medium.sigma_t, glam::DVec3::splat(0.02));
    assert!(s.warnings.iter().any(|w| w.contains("no scene.toml beside it")), "{:?}", s.warnings);
    // The scene text behind a glTF alone is made up: no message points at a line of it.
    for w in &s.warnings {
        let after = w.split_once("scene.gltf:").map_or("", |(_, rest)| rest);
        assert!(!after.starts_with(|c: char| c.is_ascii_digit()), "a line number in {w:?}");
    }
    assert_eq!(s.camera.width, airlight_core::scene::gltf::DEFAULT_WIDTH);
    // With scene.toml beside it: its medium, and one more light typed there.
    let toml =
        format!("{MEDIUM}\n[[lights]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n");
    std::fs::write(dir.join("scene.toml"), toml).unwrap();
    let s = load(&dir.join("scene.gltf")).unwrap();
    assert_eq!(s.medium.sigma_t, glam::DVec3::splat(0.1));
    assert_eq!(s.lights.len(), 3);
    assert!(!s.warnings.iter().any(|w| w.contains("beside it")), "{:?}", s.warnings);
    // An error in the TOML beside it names that file and its line.
    std::fs::write(dir.join("scene.toml"), format!("{MEDIUM}\n[[lights]]\ntype = \"point\"\n")).unwrap();
    let e = load(&dir.join("scene.gltf")).unwrap_err().to_string();
    assert!(e.contains("scene.toml") && e.contains("lights[0]"), "{e}");
}
