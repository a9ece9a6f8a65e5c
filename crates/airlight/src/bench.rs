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
use crate::{load_scene, Failure};
use airlight_core::image::HdrImage;
use airlight_core::metrics::compare;
use airlight_gpu::Gpu;
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

// The doc comments are the command line's help, where `[atmosphere]` names a TOML table, not
// a link.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Subcommand)]
pub enum BenchWhat {
    /// The equal-error study of the light-beam methods: sweep dobashi2002's planes and
    /// raymarch's steps, record (GPU time, error) against the reference.
    Beams {
        /// Scene file (TOML, or a glTF file with its lights and camera).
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
        /// dobashi2002 sub-plane thresholds to sweep (at `--epsilon-planes` planes).
        #[arg(long, value_delimiter = ',', default_values_t = vec![0.016, 0.004, 0.001])]
        epsilons: Vec<f32>,
        /// The planes of the ε sweep.
        #[arg(long, default_value_t = airlight_gpu::beams::Settings::default().planes)]
        epsilon_planes: u32,
        /// Write the sweep as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Plot the 99th-percentile error against GPU time into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The sky: GPU time and error against the number of planes (or sampling spheres, for a
    /// camera above the atmosphere), for the fused and the blended-layers pipelines.
    Sky {
        /// Scene file with an [atmosphere] (TOML).
        scene: PathBuf,
        /// The reference image (EXR); rendered when absent.
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Plane (or sphere) counts to sweep.
        #[arg(long, value_delimiter = ',', default_values_t = vec![10, 30, 100, 300])]
        planes: Vec<u32>,
        /// Timed frames per configuration (after one warm-up frame).
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Write the sweep as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Plot the relative RMSE against GPU time into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The sky through the table of view directions against every pixel integrating its own
    /// planes: times at each size (the table's build and a steady frame apart), and both
    /// paths' errors against the references for each plane count.
    SkyTable {
        /// Scene files with an [atmosphere] and no lights (TOML).
        scenes: Vec<PathBuf>,
        /// Reference images (EXR), one per scene in the same order, at the size the errors are
        /// measured at (their own); scenes without one are timed only.
        #[arg(long, value_delimiter = ',')]
        references: Vec<PathBuf>,
        /// Sizes to time, `WxH`, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "720x480,1280x720,1920x1080", value_parser = parse_size)]
        sizes: Vec<(u32, u32)>,
        /// Plane counts of the error sweep.
        #[arg(long, value_delimiter = ',', default_value = "10,30,100")]
        planes: Vec<u32>,
        /// Timed frames per configuration (after one untimed).
        #[arg(long, default_value_t = 3)]
        frames: usize,
        /// The table of view directions, `AxR`: azimuths, rows per half.
        #[arg(long, default_value = "32x256", value_parser = crate::gpu_args::parse_view_table)]
        view_table: [u32; 2],
        /// Only the table: skip the per-pixel frames (each takes seconds at 1280x720 on a
        /// software rasteriser), e.g. to re-measure the table after a change.
        #[arg(long)]
        table_only: bool,
        /// Write the records as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Plot the energy-weighted error against the time per frame into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Frame times of scenes at one size with a method (default dobashi2002), no reference:
    /// what the viewer costs per frame.
    Frames {
        /// Scene files (TOML).
        scenes: Vec<PathBuf>,
        #[arg(long, default_value_t = 1280)]
        width: u32,
        #[arg(long, default_value_t = 720)]
        height: u32,
        #[arg(long, default_value = "dobashi2002", value_parser = crate::gpu_args::parse_method)]
        method: airlight_core::method::Method,
        /// Timed frames per scene (after one warm-up frame).
        #[arg(long, default_value_t = 3)]
        frames: usize,
    },
    /// A soak: one renderer draws many frames of a small orbiting view (a camera move before
    /// each), and the process's resident memory is sampled: it must stay flat.
    Soak {
        /// Scene file (TOML).
        #[arg(default_value = "scenes/stage.toml")]
        scene: PathBuf,
        #[arg(long, default_value_t = 10_000)]
        frames: usize,
        #[arg(long, default_value_t = 64)]
        width: u32,
        #[arg(long, default_value_t = 48)]
        height: u32,
        #[arg(long, default_value = "dobashi2002", value_parser = crate::gpu_args::parse_method)]
        method: airlight_core::method::Method,
        #[command(flatten)]
        gpu: crate::gpu_args::GpuArgs,
    },
    /// The presets against the yardsticks, side by side in one run: for each scene, the trivial
    /// kernel (the frame alone), raymarch and dobashi2002 at each preset, timed by the wall
    /// clock around submit and wait (minimum and median), with the error against the reference
    /// (both metrics) and the work counters of the lit-interval path.
    Presets {
        /// Scene files (TOML).
        scenes: Vec<PathBuf>,
        /// Reference images (EXR), one per scene in the same order; rendered when absent (and
        /// skipped with --no-errors).
        #[arg(long, value_delimiter = ',')]
        references: Vec<PathBuf>,
        /// Render at this size instead of the scene's (the references must match it).
        #[arg(long)]
        width: Option<u32>,
        #[arg(long)]
        height: Option<u32>,
        /// The presets to time (the exact one takes some 30 s a frame on lavapipe).
        #[arg(long, value_delimiter = ',', default_values_t = vec![airlight_gpu::quality::Quality::Interactive, airlight_gpu::quality::Quality::High])]
        qualities: Vec<airlight_gpu::quality::Quality>,
        /// raymarch step counts to time beside them, each with uniform and with equiangular
        /// steps.
        #[arg(long, value_delimiter = ',', default_values_t = vec![64])]
        steps: Vec<u32>,
        /// Also time each lit-interval preset on every pixel (`--coarse 1`), to show what the
        /// adaptive subset saves.
        #[arg(long)]
        every_pixel: bool,
        /// Also time each lit-interval preset at these shadow-map resolutions (texels a side),
        /// comma separated (default: the preset's alone).
        #[arg(long, value_delimiter = ',')]
        shadow_resolutions: Vec<u32>,
        /// Also time each lit-interval preset with its lit runs from the primitives' shadow
        /// volumes (`--visibility volumes`, the check whose cost grows with the triangles).
        #[arg(long)]
        volumes: bool,
        /// Plot the energy-weighted error against the median time into this PNG (one per scene,
        /// named after it, when there are several).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Untimed frames first.
        #[arg(long, default_value_t = 1)]
        warmup: usize,
        /// Timed frames per configuration.
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Time only: no reference, no errors.
        #[arg(long)]
        no_errors: bool,
        /// Write the records as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Time and convergence of the CPU reference renderer.
    Reference {
        /// Scene file (TOML, or a glTF file with its lights and camera).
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
        BenchWhat::Sky { scene, reference, planes, frames, json, plot } => {
            sky(scene, reference, planes, frames, json, plot)
        }
        BenchWhat::SkyTable { scenes, references, sizes, planes, frames, view_table, table_only, json, plot } => {
            crate::bench_sky::run(crate::bench_sky::Plan {
                scenes,
                references,
                sizes,
                planes,
                frames,
                view_table,
                table_only,
                json,
                plot,
            })
        }
        BenchWhat::Frames { scenes, width, height, method, frames } => {
            frame_times(scenes, width, height, method, frames)
        }
        BenchWhat::Soak { scene, frames, width, height, method, gpu } => {
            crate::bench_soak::run(crate::bench_soak::Plan { scene, frames, width, height, method, gpu })
        }
        BenchWhat::Presets {
            scenes,
            references,
            width,
            height,
            qualities,
            steps,
            every_pixel,
            shadow_resolutions,
            volumes,
            plot,
            warmup,
            frames,
            no_errors,
            json,
        } => crate::bench_presets::run(crate::bench_presets::Plan {
            scenes,
            references,
            size: width.zip(height),
            qualities,
            steps,
            every_pixel,
            shadow_resolutions,
            volumes,
            plot,
            warmup,
            frames,
            errors: !no_errors,
            json,
        }),
        BenchWhat::Beams { scene, reference, planes, steps, epsilons, epsilon_planes, frames, json, plot } => {
            beams(scene, reference, Sweep { planes, steps, epsilons, epsilon_planes }, frames, json, plot)
        }
    }
}

/// `WxH` as a size in pixels.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    crate::gpu_args::parse_pair(s, 1..=airlight_core::scene::MAX_SIZE as u32, "1280x720").map(|[w, h]| (w, h))
}

/// The reference image: read from `path`, or rendered now.
fn reference_image(path: Option<PathBuf>, s: &airlight_core::scene::Scene) -> Result<HdrImage, Failure> {
    match path {
        Some(p) => HdrImage::read_exr(&p).map_err(|e| Failure::Other(format!("{}: {e}", p.display()))),
        None => Ok(render_reference(s, s.render.tolerance, 1, "reference")?.image),
    }
}

/// A sweep's JSON: the scene, the adapter, the frames timed and one record per point.
fn write_sweep(path: &Path, scene: &Path, gpu: &Gpu, frames: usize, points: &[String]) -> Result<(), Failure> {
    let text = format!(
        "{{\"scene\": {:?}, \"adapter\": {:?}, \"frames\": {frames}, \"points\": [\n  {}\n]}}\n",
        scene.display().to_string(),
        gpu.adapter_name(),
        points.join(",\n  ")
    );
    airlight_core::image::atomic_write(path, |tmp| std::fs::write(tmp, &text))
        .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", path.display())))
}

/// "SCENE WxH on ADAPTER", a plot's title.
pub(crate) fn plot_title(scene: &Path, s: &airlight_core::scene::Scene, gpu: &Gpu) -> String {
    format!(
        "{} {}x{} on {}",
        scene.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        s.camera.width,
        s.camera.height,
        gpu.adapter_name()
    )
}

/// The knobs swept.
struct Sweep {
    planes: Vec<u32>,
    steps: Vec<u32>,
    epsilons: Vec<f32>,
    epsilon_planes: u32,
}

/// One configuration of the sweep.
struct Point {
    /// The series: "dobashi2002" (planes), "dobashi2002 ε" (epsilon, at `Sweep::epsilon_planes`),
    /// "raymarch".
    method: &'static str,
    knob: String,
    ms: f64,
    rmse: f64,
    p99: f64,
}

fn beams(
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

fn frame_times(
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

fn sky(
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
