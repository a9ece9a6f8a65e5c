//! `airlight bench soak`: one renderer draws many frames of a small view orbiting the scene's
//! look-at point, a camera move before each frame as in the viewer, while the process's resident
//! memory (`VmRSS` of /proc/self/status, Linux) is sampled. A leak per frame (a buffer, a bind
//! group, a pipeline rebuilt on a move) shows as memory that grows with the frames; the builds
//! counted by `airlight_gpu::stats` must not change after the first frame.
//!
//! Uses: `gpu_args`, `progress`; used by: `bench`.

use crate::{load_scene, Failure, CANCEL};
use airlight_core::camera::Camera;
use glam::DQuat;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// What to soak.
pub struct Plan {
    pub scene: PathBuf,
    pub frames: usize,
    pub width: u32,
    pub height: u32,
    pub method: airlight_core::method::Method,
    pub gpu: crate::gpu_args::GpuArgs,
}

/// The resident memory of this process (bytes), where the system says.
fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn mib(bytes: Option<u64>) -> String {
    bytes.map_or("n/a".into(), |b| format!("{:.1}", b as f64 / (1 << 20) as f64))
}

/// The camera turned by `angle` (rad) about the vertical through the point it looks at.
fn orbited(cam: &Camera, angle: f64) -> Camera {
    let r = DQuat::from_rotation_y(angle);
    Camera { position: cam.look_at + r * (cam.position - cam.look_at), ..*cam }
}

pub fn run(p: Plan) -> Result<(), Failure> {
    if p.frames == 0 {
        return Err(Failure::Usage("--frames must be at least 1".into()));
    }
    let mut scene = load_scene(&p.scene)?;
    scene.camera.width = p.width;
    scene.camera.height = p.height;
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    let mut r = crate::gpu_args::gpu_frame(&gpu, &scene, p.method, &p.gpu)?;
    let start_camera = scene.camera;
    // The first frame builds what is built lazily; memory is measured from after it.
    r.frame();
    let builds = airlight_gpu::stats::builds();
    let first = resident_bytes();
    println!(
        "soak: {} with {} at {}x{} on {}, {} frames, the camera turned 1° a frame\n",
        p.scene.display(),
        p.method,
        p.width,
        p.height,
        gpu.adapter_name(),
        p.frames
    );
    println!("| frames | resident memory (MiB) | ms per frame since the last row |\n|---|---|---|");
    println!("| 1 | {} | - |", mib(first));
    let rows = 10.min(p.frames);
    let mut steps = crate::progress::Steps::new("bench soak", p.frames as u64);
    let mut last = Instant::now();
    let mut last_frame = 1;
    let mut peak = first;
    let start = Instant::now();
    for k in 1..=p.frames {
        if CANCEL.load(Ordering::SeqCst) {
            return Err(Failure::Cancelled);
        }
        r.set_camera(&orbited(&start_camera, (k as f64).to_radians())).map_err(Failure::Other)?;
        r.frame();
        steps.step();
        let now = resident_bytes();
        peak = peak.max(now);
        if k % (p.frames / rows).max(1) == 0 || k == p.frames {
            let ms = last.elapsed().as_secs_f64() * 1e3 / (k + 1 - last_frame) as f64;
            println!("| {} | {} | {ms:.1} |", k + 1, mib(now));
            (last, last_frame) = (Instant::now(), k + 1);
        }
    }
    drop(steps);
    let end = resident_bytes();
    let rebuilt = airlight_gpu::stats::builds() != builds;
    println!(
        "\nresident memory after the first frame {} MiB, after the last {} MiB (change {} MiB), peak {} MiB; {:.1} ms a frame; builds during the soak: {}",
        mib(first),
        mib(end),
        match (first, end) {
            (Some(a), Some(b)) => format!("{:+.1}", (b as f64 - a as f64) / (1 << 20) as f64),
            _ => "n/a".into(),
        },
        mib(peak),
        start.elapsed().as_secs_f64() * 1e3 / p.frames as f64,
        if rebuilt { format!("{:?} -> {:?}", builds, airlight_gpu::stats::builds()) } else { "none".into() }
    );
    Ok(())
}
