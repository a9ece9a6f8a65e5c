//! `airlight bench reference`: how fast the CPU reference converges.
//!
//! Renders the scene once as the "truth": at a tight tolerance and with every smooth piece cut
//! into `--truth-refine` parts before the adaptive quadrature starts, a differently discretised
//! answer to the same integral. Then renders at each requested tolerance and reports for each
//! the wall time and the per-pixel relative error against the truth (maximum, 99th percentile,
//! RMSE). This is a benchmark, never a test: times depend on
//! the machine.

use crate::render::render_reference;
use crate::{load_scene, Failure};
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
    let BenchWhat::Reference { scene, tolerances, truth, truth_refine, json } = a.what;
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
            Some(e) => println!("| {tol:e} | {secs:.2} | {:.2e} | {:.2e} | {:.2e} | {intervals} | {short} |", e.max, e.p99, e.relative_rmse),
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
