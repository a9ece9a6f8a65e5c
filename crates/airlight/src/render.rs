//! `airlight render`.
//!
//! Uses: `gpu_args`, `output`, `progress`; used by: `crate`, `bench`, `bench::presets`,
//! `bench::sweeps`, `compare`.

use crate::gpu_args::{gpu_frame, parse_method, GpuArgs};
use crate::{load_scene, output, Failure, CANCEL};
use airlight_core::image::ToneMap;
use airlight_core::method::Method;
use airlight_core::reference::{Reference, RenderOutput};
use airlight_core::scene::{Scene, MAX_SIZE, TONEMAPS};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Args)]
pub struct RenderArgs {
    /// Scene file (TOML), or a glTF file (`.gltf`, `.glb`) with its lights and camera: see docs/scene-format.md, `[gltf]`.
    pub scene: PathBuf,
    /// Output image: `.exr` or `.png`; both are written (`x.exr` and `x.png`).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Method (default: the scene's `render.method`, else `reference`).
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    /// Override the image width (pixels).
    #[arg(long)]
    pub width: Option<u32>,
    /// Override the image height (pixels).
    #[arg(long)]
    pub height: Option<u32>,
    /// Relative tolerance per pixel of the reference's quadrature (default: the scene's, 1e-4).
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Exposure of the PNG, in stops.
    #[arg(long)]
    pub exposure: Option<f64>,
    /// Tone map of the PNG: aces, reinhard or clamp.
    #[arg(long)]
    pub tonemap: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// `cpu` renders with the CPU reference whatever the method (the way out where there is
    /// no GPU); `gpu` (default) uses the method's backend.
    #[arg(long, default_value = "gpu", value_parser = ["gpu", "cpu"])]
    pub backend: String,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// Applies the command-line overrides to a loaded scene.
pub fn apply_overrides(scene: &mut Scene, a: &RenderArgs) -> Result<(), Failure> {
    if let Some(m) = a.method {
        scene.render.method = m;
    }
    if a.backend == "cpu" {
        scene.render.method = Method::Reference;
    }
    for (name, v) in [("--width", a.width), ("--height", a.height)] {
        if let Some(v) = v {
            if !(1..=MAX_SIZE).contains(&(v as i64)) {
                return Err(Failure::Usage(format!("{name} must be in 1..={MAX_SIZE}, got {v}")));
            }
        }
    }
    if let Some(w) = a.width {
        scene.camera.width = w;
    }
    if let Some(h) = a.height {
        scene.camera.height = h;
    }
    if let Some(t) = a.tolerance {
        if !(t > 0.0 && t <= 0.1) {
            return Err(Failure::Usage(format!("--tolerance must be in (0, 0.1], got {t}")));
        }
        scene.render.tolerance = t;
    }
    if let Some(e) = a.exposure {
        if !e.is_finite() || e.abs() > 100.0 {
            return Err(Failure::Usage(format!("--exposure must be a finite number of stops in [-100, 100], got {e}")));
        }
        scene.render.exposure = e;
    }
    if let Some(t) = &a.tonemap {
        if !TONEMAPS.contains(&t.as_str()) {
            return Err(Failure::Usage(format!("--tonemap must be one of {}, got {t}", TONEMAPS.join(", "))));
        }
        scene.render.tonemap = t.clone();
    }
    Ok(())
}

/// Renders with the reference, with a progress bar (shown once the render has taken a second).
pub fn render_reference(scene: &Scene, tolerance: f64, refine: usize, label: &str) -> Result<RenderOutput, Failure> {
    let mut reference = Reference::new(scene, tolerance);
    reference.refine = refine;
    let rows = scene.camera.height as u64;
    let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} rows, {elapsed} elapsed, ETA {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_message(label.to_string());
    let start = Instant::now();
    let shown = std::sync::atomic::AtomicBool::new(false);
    let progress = |done: usize| {
        if !shown.load(std::sync::atomic::Ordering::Relaxed) && start.elapsed() > Duration::from_secs(1) {
            shown.store(true, std::sync::atomic::Ordering::Relaxed);
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        bar.set_position(done as u64);
    };
    let result = reference.render(&CANCEL, &progress);
    bar.finish_and_clear();
    result.map_err(|_| Failure::Cancelled)
}

pub fn run(a: RenderArgs) -> Result<(), Failure> {
    if let Some(n) = a.threads {
        let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
    }
    output::output_paths(&a.output)?;
    let mut scene = load_scene(&a.scene)?;
    apply_overrides(&mut scene, &a)?;
    let out = match scene.render.method {
        Method::Reference => render_reference(&scene, scene.render.tolerance, 1, "reference")?,
        method => {
            let start = std::time::Instant::now();
            let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
            let device = start.elapsed().as_secs_f64();
            let (shaders, pipelines) = (airlight_gpu::stats::shader_seconds(), airlight_gpu::stats::pipeline_seconds());
            // Ctrl-C is honoured between the preparation and the frame and after the frame
            // (a submitted frame runs to its end): exit 130, nothing written.
            let cancelled = || CANCEL.load(std::sync::atomic::Ordering::Relaxed);
            let r = crate::progress::waiting("preparing the tables, shadow maps and pipelines", || {
                gpu_frame(&gpu, &scene, method, &a.gpu)
            })?;
            if cancelled() {
                return Err(Failure::Cancelled);
            }
            let set_up = start.elapsed().as_secs_f64();
            crate::progress::waiting(&format!("drawing {method} on the GPU"), || r.frame());
            if cancelled() {
                return Err(Failure::Cancelled);
            }
            // The set-up apart from the frame: the device, and the driver's compile time of the
            // shader modules and pipelines within it (summed: some are built at once on two
            // threads); the rest is the tables, shadow maps and their pyramids, the hierarchy.
            let compile = airlight_gpu::stats::shader_seconds() - shaders + airlight_gpu::stats::pipeline_seconds()
                - pipelines;
            eprintln!(
                "{} on {}: set-up {:.2} s (device {:.2} s; shaders and pipelines compiled for {:.2} s), frame {:.2} s",
                scene.render.method,
                gpu.adapter_name(),
                set_up,
                device,
                compile,
                start.elapsed().as_secs_f64() - set_up
            );
            RenderOutput {
                image: r.image(),
                unconverged_pixels: 0,
                intervals: 0,
                seconds: start.elapsed().as_secs_f64(),
            }
        }
    };
    let tonemap = ToneMap::from_name(&scene.render.tonemap).expect("validated tone map");
    let (exr, png) = output::write_both(&out.image, &a.output, scene.render.exposure, tonemap)?;
    eprintln!(
        "{}x{} {} in {:.2} s ({} GK intervals{}); wrote {} and {}",
        scene.camera.width,
        scene.camera.height,
        scene.render.method,
        out.seconds,
        out.intervals,
        if out.unconverged_pixels > 0 {
            format!(", {} pixels short of the tolerance", out.unconverged_pixels)
        } else {
            String::new()
        },
        exr.display(),
        png.display()
    );
    Ok(())
}
