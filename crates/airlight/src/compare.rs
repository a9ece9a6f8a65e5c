//! `airlight compare`: each method against the reference, timed on the GPU.
//!
//! Renders every method named, times GPU methods with timestamp queries (median of `--frames`
//! frames after two warm-up frames; the adapter is named), compares each image with the
//! reference (relative RMSE over pixels with non-negligible radiance, 99th percentile, maximum;
//! see `airlight_core::metrics`), and writes a markdown table, a JSON file, the images and error
//! heat maps. The reference is rendered and cached beside the outputs when not given.
//!
//! Uses: `gpu_args`, `progress`, `render`, `timing`; used by: `crate`.

use crate::gpu_args::{gpu_frame, parse_method, GpuArgs};
use crate::render::render_reference;
use crate::{load_scene, Failure};
use airlight_core::image::{HdrImage, ToneMap};
use airlight_core::method::Method;
use airlight_core::metrics::{compare, heat_map, ErrorStats};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct CompareArgs {
    /// Scene file (TOML, or a glTF file with its lights and camera).
    pub scene: PathBuf,
    /// Methods to compare, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "dobashi2002", value_parser = parse_method)]
    pub methods: Vec<Method>,
    /// The reference image (EXR); rendered and cached in the output folder when absent.
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Output folder for images, heat maps, table.md and results.json.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Also write the JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Timed frames per GPU method (after two warm-up frames).
    #[arg(long, default_value_t = 10)]
    pub frames: usize,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

struct Row {
    method: Method,
    ms: f64,
    timer: &'static str,
    stats: ErrorStats,
}

pub fn run(a: CompareArgs) -> Result<(), Failure> {
    let scene = load_scene(&a.scene)?;
    let stem = a.scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
    let dir = a.out.join(&stem);
    std::fs::create_dir_all(&dir)
        .map_err(|e| Failure::Other(format!("{}: cannot create folder: {e}", dir.display())))?;
    let io = |p: &std::path::Path, e: std::io::Error| Failure::Other(format!("{}: {e}", p.display()));

    // The reference: given, cached (newer than the scene file), or rendered now.
    let cached = dir.join("reference.exr");
    let reference = match &a.reference {
        Some(p) => HdrImage::read_exr(p).map_err(|e| io(p, e))?,
        None => {
            let fresh = |p: &std::path::Path| -> Option<()> {
                let scene_time = std::fs::metadata(&a.scene).ok()?.modified().ok()?;
                (std::fs::metadata(p).ok()?.modified().ok()? > scene_time).then_some(())
            };
            match fresh(&cached).and_then(|_| HdrImage::read_exr(&cached).ok()) {
                Some(img) => {
                    eprintln!("using the cached reference {}", cached.display());
                    img
                }
                None => {
                    let out = render_reference(&scene, scene.render.tolerance, 1, "reference")?;
                    out.image.write_exr(&cached).map_err(|e| io(&cached, e))?;
                    out.image
                }
            }
        }
    };
    if (reference.width, reference.height) != (scene.camera.width as usize, scene.camera.height as usize) {
        return Err(Failure::Other(format!(
            "the reference is {}x{}, the scene {}x{}",
            reference.width, reference.height, scene.camera.width, scene.camera.height
        )));
    }

    let mut rows = Vec::new();
    let mut adapter = String::from("none (CPU only)");
    let gpu = if a.methods.iter().any(|m| m.on_gpu()) {
        let g = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
        adapter = g.adapter_name();
        Some(g)
    } else {
        None
    };
    let gpu_frames = a.methods.iter().filter(|m| m.on_gpu()).count() as u64 * (a.frames.max(1) as u64 + 2);
    let mut steps = crate::progress::Steps::new("compare", gpu_frames);
    for &m in &a.methods {
        steps.doing(m.name());
        let (image, ms, timer) = match m {
            Method::Reference => {
                let start = Instant::now();
                let out = render_reference(&scene, scene.render.tolerance, 1, "reference")?;
                (out.image, start.elapsed().as_secs_f64() * 1e3, "CPU wall")
            }
            _ => {
                let gpu = gpu.as_ref().expect("a GPU for GPU methods");
                let r = gpu_frame(gpu, &scene, m, &a.gpu)?;
                let t = crate::timing::time_frames(gpu, 2, a.frames, || r.frame(), || steps.step())?;
                let (ms, timer) = t.median();
                // The sky's frames are timed by the wall clock (Frame::timer says which).
                let timer = if timer == "GPU timestamps" { r.timer() } else { timer };
                (r.image(), ms, timer)
            }
        };
        let stats = compare(&image, &reference);
        let base = dir.join(m.name());
        image.write_exr(&base.with_extension("exr")).map_err(|e| io(&base, e))?;
        image
            .write_png(
                &base.with_extension("png"),
                scene.render.exposure,
                ToneMap::from_name(&scene.render.tonemap).unwrap_or(ToneMap::Aces),
            )
            .map_err(|e| io(&base, e))?;
        let heat = dir.join(format!("{m}-error.png"));
        heat_map(&image, &reference).write_png(&heat, 0.0, ToneMap::Clamp).map_err(|e| io(&heat, e))?;
        rows.push(Row { method: m, ms, timer, stats });
    }

    let mut table = format!(
        "{} ({}x{}) on {adapter}; errors against the reference: per pixel (relative RMSE, p99, max) and \
         energy-weighted (||a-b||/||b||)\n\n| method | time (ms) | timer | rel. RMSE | p99 rel. error | max rel. error | energy |\n|---|---|---|---|---|---|---|\n",
        a.scene.display(),
        scene.camera.width,
        scene.camera.height
    );
    for r in &rows {
        table += &format!(
            "| {} | {:.2} | {} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |\n",
            r.method, r.ms, r.timer, r.stats.relative_rmse, r.stats.p99, r.stats.max, r.stats.energy
        );
    }
    print!("{table}");
    let json = serde_json::json!({
        "scene": a.scene.display().to_string(),
        "width": scene.camera.width,
        "height": scene.camera.height,
        "adapter": adapter,
        "frames": a.frames,
        "methods": rows.iter().map(|r| serde_json::json!({
            "method": r.method.name(),
            "ms": r.ms,
            "timer": r.timer,
            "rmse": r.stats.relative_rmse,
            "p99": r.stats.p99,
            "max": r.stats.max,
            "energy": r.stats.energy,
            "pixels": r.stats.pixels,
        })).collect::<Vec<_>>(),
    });
    let json = serde_json::to_string_pretty(&json).expect("JSON of numbers and strings") + "\n";
    let write = |p: &std::path::Path, text: &str| {
        airlight_core::image::atomic_write(p, |tmp| std::fs::write(tmp, text)).map_err(|e| io(p, e))
    };
    write(&dir.join("table.md"), &table)?;
    write(&dir.join("results.json"), &json)?;
    if let Some(p) = &a.json {
        write(p, &json)?;
    }
    eprintln!("wrote images, heat maps, table.md and results.json in {}", dir.display());
    Ok(())
}
