//! Benchmarks (never tests: times depend on the machine).
//!
//! `airlight bench beams`: the equal-error study of dobashi2002 against raymarch (below).
//!
//! `airlight bench reference`: how fast the CPU reference converges.
//!
//! Renders the scene once as the "truth": at a tight tolerance and with every smooth piece cut
//! into `--truth-refine` parts before the adaptive quadrature starts, a differently discretised
//! answer to the same integral. Then renders at each requested tolerance and reports for each
//! the wall time and the per-pixel relative error against the truth (maximum, 99th percentile,
//! RMSE). This is a benchmark, never a test: times depend on
//! the machine.

use crate::render::render_reference;
use crate::{load_scene, median, Failure};
use airlight_core::metrics::compare;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Subcommand)]
pub enum BenchWhat {
    /// The equal-error study of the light-beam methods: sweep dobashi2002's planes and
    /// raymarch's steps, record (GPU time, error) against the reference.
    Beams {
        /// Scene file (TOML).
        scene: PathBuf,
        /// The reference image (EXR); rendered when absent.
        #[arg(long)]
        reference: Option<PathBuf>,
        /// dobashi2002 plane counts to sweep.
        #[arg(long, value_delimiter = ',', default_values_t = vec![8, 16, 32, 64])]
        planes: Vec<u32>,
        /// raymarch step counts to sweep.
        #[arg(long, value_delimiter = ',', default_values_t = vec![32, 64, 128, 256, 512])]
        steps: Vec<u32>,
        /// Timed frames per configuration (after one warm-up frame).
        #[arg(long, default_value_t = 3)]
        frames: usize,
        /// Write the sweep as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Time and convergence of the CPU reference renderer.
    Reference {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Tolerances to time, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1e-2, 1e-3, 1e-4])]
        tolerances: Vec<f64>,
        /// Tolerance of the render taken as the truth.
        #[arg(long, default_value_t = 1e-8)]
        truth: f64,
        /// Parts each smooth piece of the truth is cut into before adapting.
        #[arg(long, default_value_t = 4)]
        truth_refine: usize,
        /// Write the table as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

pub fn run(a: BenchArgs) -> Result<(), Failure> {
    match a.what {
        BenchWhat::Reference { scene, tolerances, truth, truth_refine, json } => {
            reference(scene, tolerances, truth, truth_refine, json)
        }
        BenchWhat::Beams { scene, reference, planes, steps, frames, json } => {
            beams(scene, reference, planes, steps, frames, json)
        }
    }
}

/// One configuration of the sweep.
struct Point {
    method: &'static str,
    knob: u32,
    ms: f64,
    rmse: f64,
    p99: f64,
}

fn beams(
    scene: PathBuf,
    reference: Option<PathBuf>,
    planes: Vec<u32>,
    steps: Vec<u32>,
    frames: usize,
    json: Option<PathBuf>,
) -> Result<(), Failure> {
    use airlight_gpu::beams::{Kernel, Renderer, Settings};
    let s = load_scene(&scene)?;
    let reference = match reference {
        Some(p) => {
            airlight_core::image::HdrImage::read_exr(&p).map_err(|e| Failure::Other(format!("{}: {e}", p.display())))?
        }
        None => render_reference(&s, s.render.tolerance, 1, "reference")?.image,
    };
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    let configs: Vec<(&'static str, u32, Kernel)> = planes
        .iter()
        .map(|&p| ("dobashi2002", p, Kernel::Dobashi2002))
        .chain(steps.iter().map(|&n| ("raymarch", n, Kernel::Raymarch { steps: n, jitter: false })))
        .collect();
    let mut points = Vec::new();
    for (method, knob, kernel) in configs {
        if crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(Failure::Cancelled);
        }
        let settings = Settings {
            planes: if method == "dobashi2002" { knob } else { Settings::default().planes },
            ..Default::default()
        };
        let r = Renderer::new(&gpu, &s, &settings, kernel);
        r.frame();
        let mut ms = Vec::new();
        for _ in 0..frames.max(1) {
            let start = std::time::Instant::now();
            ms.push(r.frame().unwrap_or_else(|| start.elapsed().as_secs_f64() * 1e3));
        }
        let e = compare(&r.image(), &reference);
        eprintln!("{method} {knob}: {:.1} ms, RMSE {:.2e}, p99 {:.2e}", median(ms.clone()), e.relative_rmse, e.p99);
        points.push(Point { method, knob, ms: median(ms), rmse: e.relative_rmse, p99: e.p99 });
    }
    println!(
        "equal-error study on {} ({}x{}) on {}; median GPU time of {frames} frames (timestamps around the camera and scattering passes; shadow maps and tables are built once and not counted)\n",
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
    println!("\n| dobashi2002 planes | its p99 | cheapest raymarch reaching it | speed-up of dobashi2002 |\n|---|---|---|---|");
    for d in points.iter().filter(|p| p.method == "dobashi2002") {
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
                    "{{\"method\": {:?}, \"knob\": {}, \"ms\": {:.4}, \"rmse\": {:e}, \"p99\": {:e}}}",
                    p.method, p.knob, p.ms, p.rmse, p.p99
                )
            })
            .collect();
        let text = format!(
            "{{\"scene\": {:?}, \"adapter\": {:?}, \"frames\": {frames}, \"points\": [\n  {}\n]}}\n",
            scene.display().to_string(),
            gpu.adapter_name(),
            body.join(",\n  ")
        );
        airlight_core::image::atomic_write(&path, |tmp| std::fs::write(tmp, &text))
            .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", path.display())))?;
    }
    Ok(())
}

fn reference(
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
