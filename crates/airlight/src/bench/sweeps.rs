//! The sweeps of `airlight bench beams`, `sky`, `frames` and `reference`: one knob varied per
//! scene, each point's time (wall clock) and error against the reference, as a table, JSON and
//! a plot.
//!
//! Uses the shared helpers of `bench` (`super`), the timing, progress and plot modules; used by
//! `bench::run`.
//!
//! Uses: `bench`, `gpu_args`, `plot`, `progress`, `render`, `timing`; used by: `bench`.

use super::{plot_title, reference_image, write_sweep};
use crate::render::render_reference;
use crate::{load_scene, Failure};
use airlight_core::metrics::compare;
use std::path::PathBuf;

/// The knobs swept.
pub(super) struct Sweep {
    pub(super) planes: Vec<u32>,
    pub(super) steps: Vec<u32>,
    pub(super) epsilons: Vec<f32>,
    pub(super) epsilon_planes: u32,
}

/// One configuration of the sweep.
pub(super) struct Point {
    /// The series: "dobashi2002" (planes), "dobashi2002 ε" (epsilon, at `Sweep::epsilon_planes`),
    /// "raymarch".
    pub(super) method: &'static str,
    pub(super) knob: String,
    pub(super) ms: f64,
    pub(super) rmse: f64,
    p99: f64,
}

pub(super) fn beams(
    scene: PathBuf,
    reference: Option<PathBuf>,
    sweep: Sweep,
    frames: usize,
    json: Option<PathBuf>,
    plot: Option<PathBuf>,
) -> Result<(), Failure> {
    use airlight_gpu::beams::{Kernel, Renderer, Settings};
    let s = load_scene(&scene)?;
    let reference = reference_image(reference, &s)?;
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    let base = Settings::default();
    let configs: Vec<(&'static str, String, Settings, Kernel)> = sweep
        .planes
        .iter()
        .map(|&p| ("dobashi2002", p.to_string(), Settings { planes: p, ..base }, Kernel::Dobashi2002))
        .chain(sweep.epsilons.iter().map(|&e| {
            let s = Settings { epsilon: e, planes: sweep.epsilon_planes, ..base };
            ("dobashi2002 ε", format!("{e}"), s, Kernel::Dobashi2002)
        }))
        .chain(sweep.steps.iter().map(|&n| {
            ("raymarch", n.to_string(), base, Kernel::Raymarch { steps: n, jitter: false, equiangular: false })
        }))
        .collect();
    let sweep_planes = sweep.epsilon_planes;
    let mut points = Vec::new();
    let mut steps = crate::progress::Steps::new("bench beams", configs.len() as u64);
    for (method, knob, settings, kernel) in configs {
        if crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(Failure::Cancelled);
        }
        steps.next(&format!("{method} {knob}"));
        let r = Renderer::new(&gpu, &s, &settings, kernel);
        let (ms, _) = crate::timing::time_frames(&gpu, 1, frames, || r.frame(), || {})?.median();
        let e = compare(&r.image(), &reference);
        eprintln!("{method} {knob}: {ms:.1} ms, RMSE {:.2e}, p99 {:.2e}", e.relative_rmse, e.p99);
        points.push(Point { method, knob, ms, rmse: e.relative_rmse, p99: e.p99 });
    }
    println!(
        "equal-error study on {} ({}x{}) on {}; median frame time of {frames} frames (GPU timestamps around the camera and scattering passes where the adapter has them, else the wall clock; shadow maps and tables are built once and not counted)\n",
        scene.display(),
        s.camera.width,
        s.camera.height,
        gpu.adapter_name()
    );
    println!("| method | planes / steps | GPU time (ms) | rel. RMSE | p99 rel. error |\n|---|---|---|---|---|");
    for p in &points {
        println!("| {} | {} | {:.1} | {:.2e} | {:.2e} |", p.method, p.knob, p.ms, p.rmse, p.p99);
    }
    // Equal error: for each dobashi2002 point, the cheapest raymarch point at least as good (p99).
    println!("\n| dobashi2002 (planes or ε) | its p99 | cheapest raymarch reaching it | speed-up of dobashi2002 |\n|---|---|---|---|");
    for d in points.iter().filter(|p| p.method != "raymarch") {
        let best =
            points.iter().filter(|p| p.method == "raymarch" && p.p99 <= d.p99).min_by(|a, b| a.ms.total_cmp(&b.ms));
        match best {
            Some(r) => {
                println!("| {} | {:.2e} | {} steps, {:.1} ms | {:.2}x |", d.knob, d.p99, r.knob, r.ms, r.ms / d.ms)
            }
            None => println!(
                "| {} | {:.2e} | not reached by the sweep | > {:.2}x |",
                d.knob,
                d.p99,
                points.iter().filter(|p| p.method == "raymarch").map(|p| p.ms).fold(0.0, f64::max) / d.ms
            ),
        }
    }
    if let Some(path) = json {
        let body: Vec<String> = points
            .iter()
            .map(|p| {
                format!(
                    "{{\"method\": {:?}, \"knob\": {:?}, \"ms\": {:.4}, \"rmse\": {:e}, \"p99\": {:e}}}",
                    p.method, p.knob, p.ms, p.rmse, p.p99
                )
            })
            .collect();
        write_sweep(&path, &scene, &gpu, frames, &body)?;
    }
    if let Some(path) = plot {
        let series: Vec<crate::plot::Series> = ["dobashi2002", "dobashi2002 ε", "raymarch"]
            .iter()
            .map(|m| crate::plot::Series {
                name: match *m {
                    "dobashi2002" => "dobashi2002, planes".into(),
                    "dobashi2002 ε" => format!("dobashi2002, ε ({} planes)", sweep_planes),
                    _ => "raymarch, steps".into(),
                },
                points: points.iter().filter(|p| p.method == *m).map(|p| (p.ms, p.p99, p.knob.clone())).collect(),
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        let title = plot_title(&scene, &s, &gpu);
        crate::plot::error_vs_time(
            &path,
            &title,
            "GPU time per frame, timestamps (ms)",
            "99th-percentile relative error",
            &series,
        )
        .map_err(Failure::Other)?;
    }
    Ok(())
}

pub(super) fn frame_times(
    scenes: Vec<PathBuf>,
    width: u32,
    height: u32,
    method: airlight_core::method::Method,
    frames: usize,
) -> Result<(), Failure> {
    use clap::Parser;
    #[derive(clap::Parser)]
    struct Defaults {
        #[command(flatten)]
        gpu: crate::gpu_args::GpuArgs,
    }
    let args = Defaults::parse_from(["airlight"]).gpu;
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    println!("{method} at {width}x{height} on {}; median frame time of {frames} frames after one (GPU timestamps where the adapter has them, else the wall clock, submit to done)\n", gpu.adapter_name());
    println!("| scene | time per frame (ms) | frames/s | timer |\n|---|---|---|---|");
    for path in scenes {
        let mut s = load_scene(&path)?;
        s.camera.width = width;
        s.camera.height = height;
        let r = crate::gpu_args::gpu_frame(&gpu, &s, method, &args)?;
        let (m, timer) = crate::timing::time_frames(&gpu, 1, frames, || r.frame(), || {})?.median();
        println!("| {} | {m:.1} | {:.2} | {timer} |", path.display(), 1e3 / m);
    }
    Ok(())
}

pub(super) fn sky(
    scene: PathBuf,
    reference: Option<PathBuf>,
    planes: Vec<u32>,
    frames: usize,
    json: Option<PathBuf>,
    plot: Option<PathBuf>,
) -> Result<(), Failure> {
    use airlight_gpu::sky::{SkyPipeline, SkyRenderer, SkySettings};
    let s = load_scene(&scene)?;
    if s.atmosphere.is_none() {
        return Err(Failure::Other(format!("{}: the scene has no [atmosphere]", scene.display())));
    }
    let reference = reference_image(reference, &s)?;
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    let mut pipelines = vec![("fused", SkyPipeline::Fused)];
    if gpu.features.contains(airlight_gpu::wgpu::Features::DUAL_SOURCE_BLENDING) {
        pipelines.push(("planes (dual-source blending)", SkyPipeline::Planes));
    }
    let mut points: Vec<(&str, u32, f64, airlight_core::metrics::ErrorStats)> = Vec::new();
    let mut steps = crate::progress::Steps::new("bench sky", (pipelines.len() * planes.len()) as u64);
    for &(name, pipeline) in &pipelines {
        for &n in &planes {
            if crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(Failure::Cancelled);
            }
            steps.next(&format!("{name}, {n} planes"));
            let settings = SkySettings { planes: n, spheres: n, ..Default::default() };
            let r = SkyRenderer::new(&gpu, &s, &settings, pipeline).map_err(Failure::Other)?;
            let (ms, _) = crate::timing::time_frames(&gpu, 1, frames, || r.frame(), || {})?.median();
            let e = compare(&r.image(), &reference);
            eprintln!("{name} {n}: {ms:.2} ms, RMSE {:.2e}", e.relative_rmse);
            points.push((name, n, ms, e));
        }
    }
    let outside = s.camera.position.distance(s.atmosphere.unwrap().center()) > s.atmosphere.unwrap().top_radius;
    let layer = if outside { "spheres" } else { "planes" };
    println!(
        "sky on {} ({}x{}) on {}; median frame time of {frames} frames (wall, submit to done); layers: {layer}\n",
        scene.display(),
        s.camera.width,
        s.camera.height,
        gpu.adapter_name()
    );
    println!("| pipeline | {layer} | GPU time (ms) | rel. RMSE | p99 rel. error | max |\n|---|---|---|---|---|---|");
    for (name, n, ms, e) in &points {
        println!("| {name} | {n} | {ms:.2} | {:.2e} | {:.2e} | {:.2e} |", e.relative_rmse, e.p99, e.max);
    }
    if let Some(path) = json {
        let body: Vec<String> = points
            .iter()
            .map(|(name, n, ms, e)| {
                format!(
                    "{{\"pipeline\": {name:?}, \"{layer}\": {n}, \"ms\": {ms:.4}, \"rmse\": {:e}, \"p99\": {:e}, \"max\": {:e}}}",
                    e.relative_rmse, e.p99, e.max
                )
            })
            .collect();
        write_sweep(&path, &scene, &gpu, frames, &body)?;
    }
    if let Some(path) = plot {
        let series: Vec<crate::plot::Series> = pipelines
            .iter()
            .map(|(name, _)| crate::plot::Series {
                name: format!("{name}, {layer}"),
                points: points
                    .iter()
                    .filter(|p| p.0 == *name)
                    .map(|p| (p.2, p.3.relative_rmse, p.1.to_string()))
                    .collect(),
            })
            .collect();
        let title = plot_title(&scene, &s, &gpu);
        crate::plot::error_vs_time(&path, &title, "time per frame, wall clock (ms)", "relative RMSE", &series)
            .map_err(Failure::Other)?;
    }
    Ok(())
}

pub(super) fn reference(
    scene: PathBuf,
    tolerances: Vec<f64>,
    truth: f64,
    truth_refine: usize,
    json: Option<PathBuf>,
) -> Result<(), Failure> {
    let s = load_scene(&scene)?;
    let threads = rayon::current_num_threads();
    eprintln!("rendering the truth at tolerance {truth:e}, pieces cut in {truth_refine}...");
    let t = render_reference(&s, truth, truth_refine, "truth")?;
    let mut rows = vec![(truth, t.seconds, None, t.unconverged_pixels, t.intervals)];
    for &tol in &tolerances {
        let out = render_reference(&s, tol, 1, &format!("tolerance {tol:e}"))?;
        rows.push((tol, out.seconds, Some(compare(&out.image, &t.image)), out.unconverged_pixels, out.intervals));
    }
    println!(
        "reference on {} ({}x{}), {threads} thread(s); errors per pixel against the render at tolerance {truth:e} with pieces cut in {truth_refine}\n",
        scene.display(),
        s.camera.width,
        s.camera.height
    );
    println!("| tolerance | time (s) | max rel. error | p99 rel. error | rel. RMSE | GK intervals | pixels short |");
    println!("|---|---|---|---|---|---|---|");
    let mut entries = Vec::new();
    for (tol, secs, stats, short, intervals) in &rows {
        match stats {
            Some(e) => println!(
                "| {tol:e} | {secs:.2} | {:.2e} | {:.2e} | {:.2e} | {intervals} | {short} |",
                e.max, e.p99, e.relative_rmse
            ),
            None => println!("| {tol:e} (truth) | {secs:.2} | - | - | - | {intervals} | {short} |"),
        }
        entries.push(format!(
            "{{\"tolerance\": {tol:e}, \"seconds\": {secs:.4}, \"max\": {}, \"p99\": {}, \"rmse\": {}, \"intervals\": {intervals}, \"unconverged_pixels\": {short}}}",
            stats.map_or("null".into(), |e| format!("{:e}", e.max)),
            stats.map_or("null".into(), |e| format!("{:e}", e.p99)),
            stats.map_or("null".into(), |e| format!("{:e}", e.relative_rmse)),
        ));
    }
    if let Some(path) = json {
        let text = format!(
            "{{\"scene\": {:?}, \"width\": {}, \"height\": {}, \"threads\": {threads}, \"truth_tolerance\": {truth:e}, \"truth_refine\": {truth_refine}, \"runs\": [\n  {}\n]}}\n",
            scene.display().to_string(),
            s.camera.width,
            s.camera.height,
            entries.join(",\n  ")
        );
        airlight_core::image::atomic_write(&path, |tmp| std::fs::write(tmp, &text))
            .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", path.display())))?;
    }
    Ok(())
}
