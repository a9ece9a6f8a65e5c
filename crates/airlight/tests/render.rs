//! `airlight render` end to end: both files, the EXR holding the reference's radiance, and a
//! clean stop on Ctrl-C.

use airlight_core::image::HdrImage;
use airlight_core::reference::Reference;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("airlight-render-{}-{name}", std::process::id()));
    // Empty, whatever an earlier run whose process had this id left there.
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn renders_exr_and_png_holding_the_reference_radiance() {
    let dir = temp("small");
    let out = dir.join("lamp.png");
    let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args([
            "render",
            scenes().join("lamp.toml").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "40",
            "--height",
            "30",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = image::open(&out).unwrap().to_rgb8();
    assert_eq!(png.dimensions(), (40, 30));
    let exr = HdrImage::read_exr(&dir.join("lamp.exr")).unwrap();
    assert_eq!((exr.width, exr.height), (40, 30));
    // The EXR holds the radiance of the ray through each pixel centre, as float32.
    let mut scene = airlight_core::scene::load(&scenes().join("lamp.toml")).unwrap();
    scene.camera.width = 40;
    scene.camera.height = 30;
    let r = Reference::new(&scene, 1e-4);
    let f = scene.camera.frame();
    for (i, j) in [(20, 12), (5, 25), (33, 4)] {
        let want = r.radiance(scene.camera.position, scene.camera.pixel_direction(&f, i, j)).radiance;
        let got = exr.get(i as usize, j as usize);
        assert!(
            (got - want).abs().max_element() <= 1e-6 * want.max_element().max(1e-3),
            "({i}, {j}): {got:?} vs {want:?}"
        );
    }
    assert!(exr.pixels.iter().any(|p| p.max_element() > 0.01), "the lamp lights the image");
}

#[test]
fn ctrl_c_stops_cleanly_and_writes_nothing() {
    let dir = temp("cancel");
    let out = dir.join("stage.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args([
            "render",
            scenes().join("stage.toml").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "600",
            "--height",
            "900",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "exit status after Ctrl-C");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "nothing may be written: {left:?}");
}

/// A GPU render stops at Ctrl-C too (it rendered on and wrote both files): exit 130 and
/// nothing written. The frame already submitted runs to its end, so the scene is small.
#[test]
fn ctrl_c_stops_a_gpu_render_and_writes_nothing() {
    let dir = temp("cancel-gpu");
    let out = dir.join("stage.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args([
            "render",
            scenes().join("stage.toml").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--method",
            "dobashi2002",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    if let Some(status) = child.try_wait().unwrap() {
        let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
        if err.contains("no GPU adapter") && std::env::var("AIRLIGHT_REQUIRE_GPU").as_deref() != Ok("1") {
            eprintln!("skipped: no GPU adapter ({err})");
            return;
        }
        panic!("the render ended within 1.5 s ({status}), before it could be stopped: {err}");
    }
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(status.code(), Some(130), "exit status after Ctrl-C: {err}");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "nothing may be written: {left:?}");
}

/// `--sky-per-pixel` reaches the sky: from space the default interpolates the sampling spheres
/// between nodes, the flag has every pixel integrate them (the check), so the two images differ
/// a little; both are within 1 % of each other.
#[test]
fn sky_per_pixel_flag_selects_the_check_path() {
    let dir = temp("sky-per-pixel");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.join(format!("{name}.exr"));
        let scene = scenes().join("earth-from-space.toml");
        let mut args: Vec<&str> = vec!["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend(["--method", "dobashi2002", "--width", "96", "--height", "64"]);
        args.extend(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_airlight")).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        if !o.status.success()
            && err.contains("no GPU adapter")
            && std::env::var("AIRLIGHT_REQUIRE_GPU").as_deref() != Ok("1")
        {
            return None;
        }
        assert!(o.status.success(), "{err}");
        Some(HdrImage::read_exr(&out).unwrap())
    };
    let Some(nodes) = render("nodes", &[]) else {
        eprintln!("skipped: no GPU adapter");
        return;
    };
    let per_pixel = render("per-pixel", &["--sky-per-pixel"]).expect("the adapter was there a moment ago");
    let e = airlight_core::metrics::compare(&nodes, &per_pixel);
    assert!(e.max > 0.0, "--sky-per-pixel drew the same image as the default: {e:?}");
    assert!(e.relative_rmse < 1e-2 && e.energy < 1e-2, "{e:?}");
}
