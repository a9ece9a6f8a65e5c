//! `airlight bench presets`: dobashi2002's presets against the yardsticks, in one run.
//!
//! For each scene, side by side on one adapter: the `trivial` kernel (the camera pass and the
//! frame's bindings and dispatch, no scattering), `raymarch` at the given steps (uniform and
//! equiangular), and `dobashi2002` at each preset. Each configuration is prepared once (tables, shadow maps and
//! pipelines are not timed), run for `warmup` frames, then timed over `frames` frames by the
//! wall clock around submit and a blocking wait (lavapipe's timestamps mislead); the table
//! gives the minimum and the median and each median as a multiple of the trivial kernel's.
//! Errors against the reference are the per-pixel relative RMSE, p99 and max and the
//! energy-weighted ||a - b|| / ||b||; the lit-interval presets also report their work
//! counters (a second pipeline with `COUNTERS` on: the timed one carries no counting code) and
//! the fraction of the pixels they computed. With errors, each scene ends with the equal-error
//! comparison: the time of each ray marcher at 1 % energy-weighted error (interpolated along its
//! steps in log-log) against the fastest lit-interval setting within 1 %.
//!
//! Uses: `bench`, `gpu_args`, `plot`, `progress`, `render`, `timing`; used by: `bench`.

use crate::gpu_args::{gpu_frame, GpuArgs};
use crate::{load_scene, Failure};
use airlight_core::image::HdrImage;
use airlight_core::method::Method;
use airlight_core::metrics::compare;
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::frame::Frame;
use std::path::PathBuf;

/// What to measure.
pub struct Plan {
    pub scenes: Vec<PathBuf>,
    pub references: Vec<PathBuf>,
    pub size: Option<(u32, u32)>,
    pub qualities: Vec<Quality>,
    pub steps: Vec<u32>,
    pub every_pixel: bool,
    pub shadow_resolutions: Vec<u32>,
    pub volumes: bool,
    pub plot: Option<PathBuf>,
    pub warmup: usize,
    pub frames: usize,
    pub errors: bool,
    pub json: Option<PathBuf>,
}

/// Work per pixel of a lit-interval render, mean and max over the pixels.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Counters {
    /// Illumination samples (emission: light map, cone profile).
    pub samples_mean: f64,
    pub samples_max: f64,
    /// Table lookups (each a bilinear read of the cumulative table), light-map range reads and
    /// directional closed forms.
    pub lookups_mean: f64,
    pub lookups_max: f64,
    /// Hierarchy records read: with visibility from the shadow maps, blocks of the min/max
    /// pyramid visited (each a step of the walk, descending or not); from the shadow volumes,
    /// BVH nodes visited plus primitives clipped.
    pub records_mean: f64,
    pub records_max: f64,
    /// Shadow maps: boundary blocks (2 x 2 texels, mixed) sampled with filtered lookups;
    /// shadow volumes: shadow runs joined for want of room (light lost).
    pub boundaries_mean: f64,
    pub boundaries_max: f64,
    /// An upper bound on the loads: 4 per bilinear table lookup, 4 per illumination sample
    /// (a bilinear light-map lookup), 1 per hierarchy record.
    pub loads_mean: f64,
    /// Shadow maps: what the boundary blocks' clip did (a second counters frame).
    pub edges: Option<EdgeCounters>,
}

/// The boundary blocks' clip per pixel, mean and max (the `edges` counters image).
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct EdgeCounters {
    /// Boundary blocks clipped against the primitives their texels saw.
    pub clipped_mean: f64,
    pub clipped_max: f64,
    /// Primitives clipped against (each an analytic clip of its shadow volume).
    pub primitives_mean: f64,
    pub primitives_max: f64,
    /// Boundary blocks sampled instead of clipped: a scene of more than 2^24 primitives, which
    /// the ID maps cannot name. (A block's 4 x 4 texels name at most 16 primitives.)
    pub unclipped_mean: f64,
    pub unclipped_max: f64,
    /// Shadow runs joined for want of room (light lost).
    pub joined_max: f64,
}

impl EdgeCounters {
    /// From an `edges` counters image (R clipped, G primitives, B unclipped, A joined).
    pub fn of(pixels: &[[f32; 4]]) -> EdgeCounters {
        let n = pixels.len().max(1) as f64;
        let mut c = EdgeCounters::default();
        for p in pixels {
            let p = p.map(f64::from);
            c.clipped_mean += p[0] / n;
            c.primitives_mean += p[1] / n;
            c.unclipped_mean += p[2] / n;
            c.clipped_max = c.clipped_max.max(p[0]);
            c.primitives_max = c.primitives_max.max(p[1]);
            c.unclipped_max = c.unclipped_max.max(p[2]);
            c.joined_max = c.joined_max.max(p[3]);
        }
        c
    }
}

/// The pixels of the last frame of a counters render (all four channels of its image buffer).
fn counter_pixels(gpu: &airlight_gpu::Gpu, frame: &Frame, width: u32, height: u32) -> Vec<[f32; 4]> {
    let (buffer, stride) = frame.image_buffer();
    let bytes = airlight_gpu::readback::read_buffer(gpu, buffer);
    let all: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
    let mut pixels = Vec::with_capacity((width * height) as usize);
    for y in 0..height as usize {
        pixels.extend_from_slice(&all[y * stride as usize..][..width as usize]);
    }
    pixels
}

impl Counters {
    /// From a counters image (R samples, G lookups, B records, A boundaries per pixel).
    pub fn of(pixels: &[[f32; 4]]) -> Counters {
        let n = pixels.len().max(1) as f64;
        let mut c = Counters::default();
        for p in pixels {
            let p = p.map(f64::from);
            c.samples_mean += p[0] / n;
            c.lookups_mean += p[1] / n;
            c.records_mean += p[2] / n;
            c.boundaries_mean += p[3] / n;
            c.samples_max = c.samples_max.max(p[0]);
            c.lookups_max = c.lookups_max.max(p[1]);
            c.records_max = c.records_max.max(p[2]);
            c.boundaries_max = c.boundaries_max.max(p[3]);
        }
        c.loads_mean = 4.0 * c.lookups_mean + 4.0 * c.samples_mean + c.records_mean;
        c
    }

    /// From the last frame of a counters render (all four channels of its image buffer).
    pub fn of_frame(gpu: &airlight_gpu::Gpu, frame: &Frame, width: u32, height: u32) -> Counters {
        Counters::of(&counter_pixels(gpu, frame, width, height))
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
    /// The fraction of the pixels computed by lit intervals (the rest interpolated).
    pub computed: Option<f64>,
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
        // None: the trivial kernel.
        let mut configs: Vec<(Option<Method>, String, GpuArgs)> = vec![(None, "-".into(), defaults.clone())];
        for &n in &plan.steps {
            configs.push((Some(Method::Raymarch), format!("{n} steps"), GpuArgs { steps: n, ..defaults.clone() }));
            configs.push((
                Some(Method::Raymarch),
                format!("{n} steps, equiangular"),
                GpuArgs { steps: n, equiangular: true, ..defaults.clone() },
            ));
        }
        for &q in &plan.qualities {
            configs.push((
                Some(Method::Dobashi2002),
                q.name().into(),
                GpuArgs { quality: Some(q), ..defaults.clone() },
            ));
            for &r in plan.shadow_resolutions.iter().filter(|_| q != Quality::Exact) {
                configs.push((
                    Some(Method::Dobashi2002),
                    format!("{q}, {r} texels"),
                    GpuArgs { quality: Some(q), shadow_resolution: r, ..defaults.clone() },
                ));
            }
            if plan.volumes && q != Quality::Exact {
                configs.push((
                    Some(Method::Dobashi2002),
                    format!("{q}, shadow volumes"),
                    GpuArgs { quality: Some(q), visibility: "volumes".into(), ..defaults.clone() },
                ));
            }
            if plan.every_pixel && q != Quality::Exact {
                configs.push((
                    Some(Method::Dobashi2002),
                    format!("{q}, every pixel"),
                    GpuArgs { quality: Some(q), coarse: Some(1), ..defaults.clone() },
                ));
            }
        }
        let mut trivial_ms = f64::NAN;
        let mut steps = crate::progress::Steps::new(&path.display().to_string(), configs.len() as u64);
        for (method, setting, args) in configs {
            if crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(Failure::Cancelled);
            }
            steps.doing(&format!("{} {setting}", method.map_or("trivial", |m| m.name())));
            let r = match method {
                Some(m) => gpu_frame(&gpu, &s, m, &args)?,
                None => {
                    let (settings, _) = crate::gpu_args::gpu_method(Method::Dobashi2002, &args)?;
                    let sky = airlight_gpu::sky::SkySettings::default();
                    Frame::new(&gpu, &s, &settings, airlight_gpu::beams::Kernel::Trivial, &sky)
                        .map_err(Failure::Other)?
                }
            };
            let (ms_min, ms_median) =
                crate::timing::time_frames(&gpu, plan.warmup, plan.frames, || r.frame(), || {})?.wall();
            if method.is_none() {
                trivial_ms = ms_median;
            }
            let e = reference.as_ref().map(|re| compare(&r.image(), re));
            let lit_intervals = method == Some(Method::Dobashi2002) && args.quality != Some(Quality::Exact);
            let counters = if lit_intervals {
                let counted = |set: &str| {
                    let show_counters = Some(set.to_string());
                    gpu_frame(&gpu, &s, Method::Dobashi2002, &GpuArgs { show_counters, ..args.clone() }).inspect(|c| {
                        c.frame();
                    })
                };
                let (w, h) = (s.camera.width, s.camera.height);
                let c = counted("work")?;
                let mut work = Counters::of_frame(&gpu, &c, w, h);
                if args.visibility == "maps" {
                    work.edges = Some(EdgeCounters::of(&counter_pixels(&gpu, &counted("edges")?, w, h)));
                }
                Some((work, c.computed_fraction()))
            } else {
                None
            };
            steps.step();
            let rec = Record {
                scene: path.display().to_string(),
                width: s.camera.width,
                height: s.camera.height,
                method: method.map_or("trivial", Method::name).into(),
                setting,
                ms_min,
                ms_median,
                over_trivial: ms_median / trivial_ms,
                relative_rmse: e.map(|e| e.relative_rmse),
                energy: e.map(|e| e.energy),
                p99: e.map(|e| e.p99),
                max: e.map(|e| e.max),
                counters: counters.map(|c| c.0),
                computed: counters.map(|c| c.1),
            };
            eprintln!(
                "{} {} {}: {:.1} ms (min {:.1}), {:.1}x trivial",
                rec.scene, rec.method, rec.setting, rec.ms_median, rec.ms_min, rec.over_trivial
            );
            records.push(rec);
        }
        if reference.is_some() {
            let here: Vec<&Record> = records.iter().filter(|r| r.scene == path.display().to_string()).collect();
            equal_error(&here);
            if let Some(p) = &plan.plot {
                let out = if plan.scenes.len() == 1 { p.clone() } else { per_scene(p, path) };
                plot(&out, &here, &super::plot_title(path, &s, &gpu))?;
            }
        }
    }
    println!(
        "presets on {}; wall clock, submit to done, {} timed frames after {} (ms: min / median)\n",
        gpu.adapter_name(),
        plan.frames,
        plan.warmup
    );
    println!(
        "| scene | size | method | setting | ms min | ms median | x trivial | rel. RMSE | energy | p99 | max | samples / lookups / records / boundaries per pixel (mean; max) | boundary blocks clipped / primitives clipped / blocks sampled instead per pixel (mean; max) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2e}"));
    for r in &records {
        let c = r.counters.map_or("-".to_string(), |c| {
            format!(
                "{:.1} / {:.1} / {:.1} / {:.1}; {:.0} / {:.0} / {:.0} / {:.0}",
                c.samples_mean,
                c.lookups_mean,
                c.records_mean,
                c.boundaries_mean,
                c.samples_max,
                c.lookups_max,
                c.records_max,
                c.boundaries_max
            )
        }) + &r.computed.map_or(String::new(), |f| format!(" ({:.0} % of pixels computed)", 100.0 * f));
        let edges = r.counters.and_then(|c| c.edges).map_or("-".to_string(), |e| {
            format!(
                "{:.1} / {:.1} / {:.2}; {:.0} / {:.0} / {:.0}{}",
                e.clipped_mean,
                e.primitives_mean,
                e.unclipped_mean,
                e.clipped_max,
                e.primitives_max,
                e.unclipped_max,
                if e.joined_max > 0.0 { format!(" ({:.0} runs joined at most)", e.joined_max) } else { String::new() }
            )
        });
        println!(
            "| {} | {}x{} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} |",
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
            c,
            edges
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

/// The energy-weighted error the equal-error comparison is made at.
const EQUAL_ERROR: f64 = 0.01;

/// The median time (ms) at which a sweep of (ms, error) points reaches `target` error, by
/// log-log interpolation between the cheapest point within it and the dearer point before it;
/// None when no point is within it.
pub fn time_at_error(points: &[(f64, f64)], target: f64) -> Option<f64> {
    let mut p: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = p.iter().position(|q| q.1 <= target)?;
    if k == 0 {
        return Some(p[0].0);
    }
    let ((t0, e0), (t1, e1)) = (p[k - 1], p[k]);
    // e0 > target >= e1: interpolate ln t linearly in ln e.
    let s = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
    Some((t0.ln() + s * (t1.ln() - t0.ln())).exp())
}

/// Prints, for one scene's records, each ray marcher's time at 1 % error and the fastest
/// lit-interval setting within it: in the energy-weighted metric, and in both (the larger of
/// the energy-weighted error and the per-pixel relative RMSE), since a marcher that resolves a
/// light's glow can meet the first while its shadows are wrong pixel by pixel.
fn equal_error(records: &[&Record]) {
    let scene = records.first().map_or("", |r| r.scene.as_str());
    type Metric = fn(&Record) -> Option<f64>;
    let metrics: [(&str, Metric); 2] =
        [("energy-weighted error", |r| r.energy), ("error in both metrics", |r| Some(r.energy?.max(r.relative_rmse?)))];
    for (label, error) in metrics {
        let sweep = |equiangular: bool| -> Vec<(f64, f64)> {
            records
                .iter()
                .filter(|r| r.method == "raymarch" && r.setting.contains("equiangular") == equiangular)
                .filter_map(|r| Some((r.ms_median, error(r)?)))
                .collect()
        };
        let (uniform, equi) = (time_at_error(&sweep(false), EQUAL_ERROR), time_at_error(&sweep(true), EQUAL_ERROR));
        let ours = records
            .iter()
            .filter(|r| r.method == "dobashi2002" && error(r).is_some_and(|e| e <= EQUAL_ERROR))
            .min_by(|a, b| a.ms_median.total_cmp(&b.ms_median));
        let show = |t: Option<f64>| t.map_or("not reached by the steps timed".to_string(), |t| format!("{t:.1} ms"));
        eprintln!("{scene}: at {:.0} % {label}", 100.0 * EQUAL_ERROR);
        eprintln!("  raymarch, uniform steps: {}", show(uniform));
        eprintln!("  raymarch, equiangular steps: {}", show(equi));
        match ours {
            Some(o) => {
                let better = [uniform, equi].into_iter().flatten().fold(f64::INFINITY, f64::min);
                let ratio = match better / o.ms_median {
                    r if !r.is_finite() => "the ray marchers do not reach it with the steps timed".to_string(),
                    r if r >= 1.0 => format!("{r:.1}x faster than the better ray marcher"),
                    r => format!("{:.1}x slower than the better ray marcher", 1.0 / r),
                };
                eprintln!("  dobashi2002 {}: {:.1} ms, {ratio}", o.setting, o.ms_median);
            }
            None => eprintln!("  dobashi2002: no setting within it"),
        }
    }
}

/// `base` with the scene's file stem added: plot.png, stage.toml -> plot-stage.png.
fn per_scene(base: &std::path::Path, scene: &std::path::Path) -> PathBuf {
    let stem = base.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    base.with_file_name(format!("{stem}-{name}.png"))
}

/// One scene's error-against-time plot: the two ray marchers along their steps and the
/// lit-interval and sub-plane settings.
fn plot(path: &std::path::Path, records: &[&Record], title: &str) -> Result<(), Failure> {
    let series = |name: &str, f: &dyn Fn(&Record) -> bool| crate::plot::Series {
        name: name.into(),
        points: records
            .iter()
            .filter(|r| f(r))
            .filter_map(|r| Some((r.ms_median, r.energy?, r.setting.replace(", equiangular", ""))))
            .collect(),
    };
    let all = [
        series("raymarch, uniform steps", &|r| r.method == "raymarch" && !r.setting.contains("equiangular")),
        series("raymarch, equiangular steps", &|r| r.method == "raymarch" && r.setting.contains("equiangular")),
        series("dobashi2002, lit intervals", &|r| r.method == "dobashi2002" && r.setting != "exact"),
        series("dobashi2002, sub-planes (exact)", &|r| r.method == "dobashi2002" && r.setting == "exact"),
    ];
    let all: Vec<crate::plot::Series> = all.into_iter().filter(|s| !s.points.is_empty()).collect();
    crate::plot::error_vs_time(
        path,
        title,
        "wall time per frame, submit to done (median ms)",
        "energy-weighted error ||a - b|| / ||b||",
        &all,
    )
    .map_err(Failure::Other)
}

#[cfg(test)]
mod tests {
    use super::time_at_error;

    #[test]
    fn time_at_error_interpolates_in_log_log() {
        // 1 % lies halfway in ln e between 2 % (10 ms) and 0.5 % (20 ms), so halfway in ln t:
        // sqrt(10 x 20) ms.
        let p = [(20.0, 0.005), (10.0, 0.02), (40.0, 0.001)];
        let t = time_at_error(&p, 0.01).unwrap();
        assert!((t - 10.0 * 2f64.sqrt()).abs() < 1e-9, "{t}");
        assert_eq!(time_at_error(&p, 0.05), Some(10.0));
        assert_eq!(time_at_error(&[(5.0, 0.2)], 0.01), None);
    }
}
