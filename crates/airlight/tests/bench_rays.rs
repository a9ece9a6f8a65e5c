//! `airlight bench rays`: the study runs on a bundled scene, writes its JSON with both
//! selections, and refuses unusable settings with a usage error that names the flag, writing
//! nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("airlight-bench-rays-{name}-{}", std::process::id()));
    // Empty, whatever an earlier run whose process had this id left there.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The value of `"key": N` in each record of `json`, in order.
fn numbers(json: &str, key: &str) -> Vec<f64> {
    let tag = format!("\"{key}\": ");
    json.match_indices(&tag)
        .map(|(i, _)| {
            let rest = &json[i + tag.len()..];
            let end = rest.find([',', '}']).unwrap();
            rest[..end].trim().parse().unwrap()
        })
        .collect()
}

#[test]
fn the_study_writes_both_selections() {
    let dir = temp("ok");
    let json = dir.join("rays.json");
    let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
        .current_dir(repo())
        .args(["bench", "rays", "scenes/lamp.toml", "--width", "48", "--height", "36"])
        .args(["--lattices", "4:0.01:0.01", "--epipolar", "96:48:4:0.01:0.01", "--epipolar-near", "8"])
        .args(["--json", json.to_str().unwrap()])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("| lattice |") && out.contains("| epipolar |"), "{out}");
    let text = std::fs::read_to_string(&json).unwrap();
    let rays = numbers(&text, "rays");
    let energy = numbers(&text, "energy");
    assert_eq!((rays.len(), energy.len()), (2, 2), "{text}");
    let pixels = 48.0 * 36.0;
    // The lattice: at least its 13 x 10 points and at most every pixel.
    assert!(rays[0] >= 130.0 && rays[0] <= pixels, "{text}");
    // Both are judged against every pixel's own ray: an error, not a copy of it.
    assert!(energy.iter().all(|e| e.is_finite() && *e >= 0.0 && *e < 0.5), "{text}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn unusable_settings_are_usage_errors_and_write_nothing() {
    let dir = temp("bad");
    let json = dir.join("rays.json");
    for (flag, value) in [
        ("--lattices", "0:0.01:0.01"),
        ("--lattices", "4:nan:0.01"),
        ("--epipolar", "512:256"),
        ("--epipolar", "high:16:-1:0.01"),
        ("--epipolar-near", "nan"),
        ("--width", "0"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_airlight"))
            .current_dir(repo())
            .args(["bench", "rays", "scenes/lamp.toml", "--width", "24", "--height", "18", flag, value])
            .args(["--json", json.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(flag), "{flag} {value}: {err}");
        assert!(!json.exists(), "{flag} {value}: the JSON was written");
    }
    std::fs::remove_dir_all(dir).ok();
}
