//! `airlight bench presets`: dobashi2002's presets against the yardsticks, in one run.
//!
//! For each scene, side by side on one adapter: the `trivial` kernel (the camera pass and the
//! frame's bindings and dispatch, no scattering), `raymarch` at the given steps, and
//! `dobashi2002` at each preset. Each configuration is prepared once (tables, shadow maps and
//! pipelines are not timed), run for `warmup` frames, then timed over `frames` frames by the
//! wall clock around submit and a blocking wait (lavapipe's timestamps mislead); the table
//! gives the minimum and the median and each median as a multiple of the trivial kernel's.
//! Errors against the reference are the per-pixel relative RMSE, p99 and max and the
//! energy-weighted ||a - b|| / ||b||; the lit-interval presets also report their work
//! counters (a second pipeline with `COUNTERS` on: the timed one carries no counting code).

use crate::gpu_args::{GpuArgs, GpuRenderer};
use crate::{load_scene, Failure};
use airlight_core::image::HdrImage;
use airlight_core::metrics::compare;
use airlight_gpu::quality::Quality;
use std::path::PathBuf;
use std::time::Instant;

/// What to measure.
pub struct Plan {
    pub scenes: Vec<PathBuf>,
    pub references: Vec<PathBuf>,
    pub size: Option<(u32, u32)>,
    pub qualities: Vec<Quality>,
    pub steps: Vec<u32>,
    pub warmup: usize,
    pub frames: usize,
    pub errors: bool,
    pub json: Option<PathBuf>,
}

/// Work per pixel of a lit-interval render, mean and max over the pixels.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Counters {
    pub samples_mean: f64,
    pub samples_max: f64,
    pub lookups_mean: f64,
    pub lookups_max: f64,
    pub records_mean: f64,
    pub records_max: f64,
    /// An upper bound on the loads: 4 per bilinear table lookup, 4 per illumination sample
    /// (a bilinear light-map lookup), 1 per hierarchy record.
    pub loads_mean: f64,
}

impl Counters {
    /// From a counters image (R samples, G lookups, B records per pixel).
    pub fn of(image: &HdrImage) -> Counters {
        let n = image.pixels.len().max(1) as f64;
        let mut c = Counters::default();
        for p in &image.pixels {
            c.samples_mean += p.x / n;
            c.lookups_mean += p.y / n;
            c.records_mean += p.z / n;
            c.samples_max = c.samples_max.max(p.x);
            c.lookups_max = c.lookups_max.max(p.y);
            c.records_max = c.records_max.max(p.z);
        }
        c.loads_mean = 4.0 * c.lookups_mean + 4.0 * c.samples_mean + c.records_mean;
        c
    }
}

/// One configuration's record.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Record {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub method: String,
    pub setting: String,
    pub ms_min: f64,
    pub ms_median: f64,
    /// Median over the trivial kernel's median, same scene, same run.
    pub over_trivial: f64,
    pub relative_rmse: Option<f64>,
    pub energy: Option<f64>,
    pub p99: Option<f64>,
    pub max: Option<f64>,
    pub counters: Option<Counters>,
}

/// Wall-clock milliseconds of `frames` frames after `warmup`, each from submit to done.
fn time_frames(gpu: &airlight_gpu::Gpu, r: &GpuRenderer, warmup: usize, frames: usize) -> Vec<f64> {
    let frame = || {
        let start = Instant::now();
        r.frame();
        gpu.device.poll(airlight_gpu::wgpu::PollType::wait_indefinitely()).expect("the device answers");
        start.elapsed().as_secs_f64() * 1e3
    };
    for _ in 0..warmup {
        frame();
    }
    (0..frames.max(1)).map(|_| frame()).collect()
}

fn min_median(v: Vec<f64>) -> (f64, f64) {
    (v.iter().copied().fold(f64::INFINITY, f64::min), crate::median(v))
}

pub fn run(plan: Plan) -> Result<(), Failure> {
    use clap::Parser;
    #[derive(clap::Parser)]
    struct Defaults {
        #[command(flatten)]
        gpu: GpuArgs,
    }
    let defaults = Defaults::parse_from(["airlight"]).gpu;
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    let mut records: Vec<Record> = Vec::new();
    for (i, path) in plan.scenes.iter().enumerate() {
        let mut s = load_scene(path)?;
        if let Some((w, h)) = plan.size {
            s.camera.width = w;
            s.camera.height = h;
        }
        let reference = if plan.errors {
            let r = match plan.references.get(i) {
                Some(p) => HdrImage::read_exr(p).map_err(|e| Failure::Other(format!("{}: {e}", p.display())))?,
                None => crate::render::render_reference(&s, s.render.tolerance, 1, "reference")?.image,
            };
            if (r.width, r.height) != (s.camera.width as usize, s.camera.height as usize) {
                return Err(Failure::Other(format!(
                    "{}: the reference is {}x{}, the render {}x{}",
                    path.display(),
                    r.width,
                    r.height,
                    s.camera.width,
                    s.camera.height
                )));
            }
            Some(r)
        } else {
            None
        };
        let mut configs: Vec<(&str, String, GpuArgs)> = vec![("trivial", "-".into(), defaults.clone())];
        for &n in &plan.steps {
            configs.push(("raymarch", format!("{n} steps"), GpuArgs { steps: n, ..defaults.clone() }));
        }
        for &q in &plan.qualities {
            configs.push(("dobashi2002", q.name().into(), GpuArgs { quality: Some(q), ..defaults.clone() }));
        }
        let mut trivial_ms = f64::NAN;
        for (method, setting, args) in configs {
            if crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(Failure::Cancelled);
            }
            let r = GpuRenderer::new(&gpu, &s, method, &args)?;
            let (ms_min, ms_median) = min_median(time_frames(&gpu, &r, plan.warmup, plan.frames));
            if method == "trivial" {
                trivial_ms = ms_median;
            }
            let e = reference.as_ref().map(|re| compare(&r.image(), re));
            let lit_intervals = method == "dobashi2002" && args.quality != Some(Quality::Exact);
            let counters = if lit_intervals {
                let c = GpuRenderer::new(&gpu, &s, method, &GpuArgs { show_counters: true, ..args.clone() })?;
                c.frame();
                Some(Counters::of(&c.image()))
            } else {
                None
            };
            let rec = Record {
                scene: path.display().to_string(),
                width: s.camera.width,
                height: s.camera.height,
                method: method.into(),
                setting,
                ms_min,
                ms_median,
                over_trivial: ms_median / trivial_ms,
                relative_rmse: e.map(|e| e.relative_rmse),
                energy: e.map(|e| e.energy),
                p99: e.map(|e| e.p99),
                max: e.map(|e| e.max),
                counters,
            };
            eprintln!(
                "{} {} {}: {:.1} ms (min {:.1}), {:.1}x trivial",
                rec.scene, rec.method, rec.setting, rec.ms_median, rec.ms_min, rec.over_trivial
            );
            records.push(rec);
        }
    }
    println!(
        "presets on {}; wall clock, submit to done, {} timed frames after {} (ms: min / median)\n",
        gpu.adapter_name(),
        plan.frames,
        plan.warmup
    );
    println!(
        "| scene | size | method | setting | ms min | ms median | x trivial | rel. RMSE | energy | p99 | max | samples / lookups / records per pixel (mean) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2e}"));
    for r in &records {
        let c = r.counters.map_or("-".to_string(), |c| {
            format!("{:.1} / {:.1} / {:.1}", c.samples_mean, c.lookups_mean, c.records_mean)
        });
        println!(
            "| {} | {}x{} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {} | {} | {} | {} |",
            r.scene,
            r.width,
            r.height,
            r.method,
            r.setting,
            r.ms_min,
            r.ms_median,
            r.over_trivial,
            opt(r.relative_rmse),
            opt(r.energy),
            opt(r.p99),
            opt(r.max),
            c
        );
    }
    if let Some(path) = &plan.json {
        let body = serde_json::json!({
            "adapter": gpu.adapter_name(),
            "warmup": plan.warmup,
            "frames": plan.frames,
            "timer": "wall clock, submit to done",
            "records": records,
        });
        let text = serde_json::to_string_pretty(&body).map_err(|e| Failure::Other(e.to_string()))?;
        airlight_core::image::atomic_write(path, |tmp| std::fs::write(tmp, &text))
            .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", path.display())))?;
    }
    Ok(())
}
