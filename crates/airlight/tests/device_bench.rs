//! `tools/device-bench.sh`, the benchmark for machines with a hardware GPU, run small here (64x48,
//! one frame) so that it keeps working: it must time every configuration on every scene and
//! write its JSON and table. Needs a GPU (lavapipe in CI); without one it skips with a reason,
//! or fails where `AIRLIGHT_REQUIRE_GPU=1`.

use std::path::Path;
use std::process::Command;

#[test]
fn device_bench_times_every_configuration_on_every_scene() {
    if let Err(e) = airlight_gpu::Gpu::new() {
        assert!(std::env::var("AIRLIGHT_REQUIRE_GPU").as_deref() != Ok("1"), "AIRLIGHT_REQUIRE_GPU=1 but: {e}");
        eprintln!("skipping: {e}");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("airlight-device-bench-{}", std::process::id()));
    let o = Command::new("bash")
        .arg(root.join("tools/device-bench.sh"))
        .arg(env!("CARGO_BIN_EXE_airlight"))
        .arg(&out)
        .env("AIRLIGHT_BENCH_SIZE", "64x48")
        .env("AIRLIGHT_BENCH_FRAMES", "1")
        .env("AIRLIGHT_BENCH_WARMUP", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("device-bench.json")).unwrap()).unwrap();
    let records = json["records"].as_array().unwrap();
    // trivial, raymarch uniform and equiangular, three presets; three scenes.
    assert_eq!(records.len(), 3 * 6, "{records:?}");
    for scene in ["stage", "window", "lamp"] {
        let here: Vec<_> = records.iter().filter(|r| r["scene"].as_str().unwrap().contains(scene)).collect();
        assert_eq!(here.len(), 6, "{scene}");
        for r in here {
            assert_eq!((r["width"].as_u64(), r["height"].as_u64()), (Some(64), Some(48)));
            assert!(r["ms_median"].as_f64().unwrap() > 0.0, "{r}");
        }
    }
    let table = std::fs::read_to_string(out.join("device-bench.md")).unwrap();
    assert!(table.contains("| stage") || table.contains("stage.toml"), "{table}");
    let _ = std::fs::remove_dir_all(&out);
}
