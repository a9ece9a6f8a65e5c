//! The viewer as a user sees it: started under Xvfb (a virtual X server), it draws frames, and
//! what it shows matches a headless render of the same view; with its panel, text shows.
//! Needs `xvfb-run` (Debian: xvfb, xauth) and a GPU (lavapipe in CI); without them the test
//! skips with a reason, or fails where `AIRLIGHT_REQUIRE_GPU=1`.

use std::path::Path;
use std::process::Command;

const SCENE: &str = r#"
[camera]
position = [0.0, 1.0, 6.0]
look_at = [0.0, 1.0, 0.0]
fov_y_deg = 50.0
width = 240
height = 160
[medium]
sigma_t = [0.1, 0.15, 0.2]
albedo = [0.9, 0.9, 0.9]
phase = { model = "henyey-greenstein", g = 0.3 }
[[lights]]
type = "point"
position = [0.3, 1.5, 0.0]
intensity = [20.0, 20.0, 20.0]
[[objects]]
shape = "box"
min = [-5.0, -0.1, -5.0]
max = [5.0, 0.0, 5.0]
[[objects]]
shape = "sphere"
center = [0.3, 0.9, 0.0]
radius = 0.3
[render]
exposure = 1.0
"#;

fn view(dir: &Path, scene: &Path, shot: &Path, extra: &[&str]) -> bool {
    view_frames(dir, scene, shot, 2, extra).status.success()
}

fn view_frames(dir: &Path, scene: &Path, shot: &Path, frames: u32, extra: &[&str]) -> std::process::Output {
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(env!("CARGO_BIN_EXE_airlight"))
        .args(["view"])
        .arg(scene)
        .args(["--scale", "1", "--frames", &frames.to_string(), "--screenshot"])
        .arg(shot)
        .args(extra)
        .env("XDG_RUNTIME_DIR", dir)
        .output()
        .expect("xvfb-run runs");
    if !out.status.success() {
        eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    }
    out
}

/// `airlight render` of `scene` with dobashi2002 at `quality`, as a picture.
fn headless(dir: &Path, scene: &Path, quality: &str) -> image::RgbImage {
    let out = dir.join(format!("headless-{quality}.png"));
    let status = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .args(["render"])
        .arg(scene)
        .args(["--method", "dobashi2002", "--quality", quality, "-o"])
        .arg(&out)
        .env("XDG_RUNTIME_DIR", dir)
        .status()
        .unwrap();
    assert!(status.success(), "airlight render --quality {quality} failed");
    image::open(&out).unwrap().to_rgb8()
}

/// The mean and the largest difference of two pictures (of 255, per channel).
fn difference(a: &image::RgbImage, b: &image::RgbImage) -> (f64, u8) {
    let (mut sum, mut worst) = (0.0, 0u8);
    for (p, q) in a.pixels().zip(b.pixels()) {
        for c in 0..3 {
            let d = p[c].abs_diff(q[c]);
            sum += d as f64;
            worst = worst.max(d);
        }
    }
    (sum / (3.0 * a.pixels().len() as f64), worst)
}

#[test]
fn viewer_under_xvfb_matches_a_headless_render() {
    let required = std::env::var("AIRLIGHT_REQUIRE_GPU").as_deref() == Ok("1");
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        assert!(!required, "AIRLIGHT_REQUIRE_GPU=1 but xvfb-run is missing (apt-get install xvfb xauth)");
        eprintln!("skipping: no xvfb-run");
        return;
    }
    let dir = std::env::temp_dir().join(format!("airlight-view-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("view.toml");
    std::fs::write(&scene, SCENE).unwrap();

    // Without the panel the window holds the image at 1:1.
    let shot = dir.join("shot.png");
    assert!(view(&dir, &scene, &shot, &["--no-panel"]), "the viewer failed");
    let a = image::open(&shot).unwrap().to_rgb8();
    let b = headless(&dir, &scene, "interactive");
    assert_eq!(a.dimensions(), b.dimensions(), "the window shows the image at 1:1");
    let (mean, worst) = difference(&a, &b);
    eprintln!("viewer against headless render: mean {mean:.3} and worst {worst} of 255 per channel");
    assert!(mean < 0.5 && worst <= 3, "mean {mean}, worst {worst}");
    // The image is not blank.
    assert!(a.pixels().any(|p| p[0] > 100), "the beam shows");

    // A lost device (destroyed after the first frame, as a driver reset would lose it): the
    // viewer makes a new one, says so, and draws the same view.
    let shot = dir.join("lost.png");
    let out = view_frames(&dir, &scene, &shot, 3, &["--no-panel", "--lose-device-after", "1"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the viewer failed after a device loss: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("the GPU device was lost") && text.contains("drawing again on a new device"), "{text}");
    let after = image::open(&shot).unwrap().to_rgb8();
    assert_eq!(after, a, "the view drawn on the new device is the same image");

    // With the panel: wider by it, and its text drawn (many shades where the labels are).
    let shot = dir.join("panel.png");
    assert!(view(&dir, &scene, &shot, &[]), "the viewer failed with its panel");
    let p = image::open(&shot).unwrap().to_rgb8();
    assert!(p.width() >= a.width() + 300, "{} vs {}", p.width(), a.width());
    let mut shades = std::collections::HashSet::new();
    for y in 0..p.height().min(300) {
        for x in 0..300 {
            shades.insert(p.get_pixel(x, y).0);
        }
    }
    assert!(shades.len() > 20, "the panel shows text and widgets ({} shades)", shades.len());

    // Camera moves: after the first frame the camera orbits 5 degrees a frame; each move is
    // drawn without building a pipeline, a table or a shadow face.
    let shot = dir.join("orbit.png");
    let out = view_frames(&dir, &scene, &shot, 4, &["--no-panel", "--orbit", "5"]);
    assert!(out.status.success(), "the viewer failed orbiting");
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}");
    assert!(
        text.contains("camera moves: 3 without a rebuild; built during them: 0 pipelines, 0 tables, 0 shadow faces"),
        "{text}"
    );
    let moved = image::open(&shot).unwrap().to_rgb8();
    assert!(moved.pixels().zip(a.pixels()).any(|(p, q)| p != q), "the orbit moved the view");

    // Still, the interactive picture refines to the high preset, and what shows is what a
    // headless render at high shows.
    let shot = dir.join("refined.png");
    let out = view_frames(&dir, &scene, &shot, 2, &["--no-panel", "--refine", "high"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "the viewer failed refining");
    assert!(text.contains("refined while still: interactive -> high; built "), "{text}");
    let refined = image::open(&shot).unwrap().to_rgb8();
    let (mean, worst) = difference(&refined, &headless(&dir, &scene, "high"));
    eprintln!("refined viewer against a headless render at high: mean {mean:.3} and worst {worst} of 255");
    assert!(mean < 0.5 && worst <= 3, "mean {mean}, worst {worst}");
    assert!(refined != a, "the refined picture differs from the interactive one");

    // The refinement built pipelines but no table and no shadow face; a move after it draws the
    // interactive preset again, and the still view refines once more, building nothing.
    let out = view_frames(&dir, &scene, &shot, 4, &["--no-panel", "--refine", "high", "--orbit", "5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}");
    assert!(out.status.success(), "the viewer failed refining and orbiting");
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("refined while still")).collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(
        !lines[0].contains("built 0 pipelines") && lines[0].ends_with("pipelines, 0 tables, 0 shadow faces"),
        "{text}"
    );
    assert!(lines[1].ends_with("interactive -> high; built 0 pipelines, 0 tables, 0 shadow faces"), "{text}");
    assert!(
        text.contains("camera moves: 1 without a rebuild; built during them: 0 pipelines, 0 tables, 0 shadow faces"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
