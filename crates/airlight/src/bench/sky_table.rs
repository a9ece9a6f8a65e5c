//! `airlight bench sky-table`: the sky through the table of view directions against every
//! pixel integrating its own planes, side by side in one run.
//!
//! For each scene: at each size, the per-pixel frame and, for the table, its build and a
//! steady frame (the pixels reading it), each timed by the wall clock from submit to done
//! (minimum and median); at the reference's size, both paths' errors against the reference for
//! each plane count (per-pixel relative RMSE, energy-weighted, p99, max, and the same within 2°
//! of the horizon), the table with its directions' slabs by length (the default) and with every
//! direction at the plane count (`ViewSlabs::Full`), so that the two rules meet at equal error;
//! and the same sky drawn by fragment shaders (`sky::fragment`, the web page's WebGL2 path):
//! its table's build, a steady frame, and a frame after each of a dragged sun's moves beside a
//! twin's steady frame, at each size.
//! From space the table is the table of rays ([`SkySettings::space_table`]: the spheres
//! integrated for a table of the camera's rays, kept while the camera only turns), its build and
//! a steady frame apart; beside it, the design before it, the nodes on the pixels (every few
//! pixels, [`SkySettings::space_cell`]; a pass of every frame, so its steady frame is its whole
//! cost), with the share of pixels that integrate their own spheres in each.
//!
//! Uses: `bench`, `gpu_args`, `plot`, `progress`, `timing`; used by: `bench`.

use crate::{load_scene, Failure};
use airlight_core::image::HdrImage;
use airlight_core::metrics::{compare, ErrorStats};
use airlight_core::scene::Scene;
use airlight_gpu::sky::fragment::FragmentSky;
use airlight_gpu::sky::{SkyPipeline, SkyRenderer, SkySettings, ViewSlabs};
use std::path::PathBuf;

/// What to run (`airlight bench sky-table`'s arguments).
#[derive(clap::Args)]
pub struct Plan {
    /// Scene files with an [atmosphere] and no lights (TOML).
    pub scenes: Vec<PathBuf>,
    /// Reference images (EXR), one per scene in the same order, at the size the errors are
    /// measured at (their own); scenes without one are timed only.
    #[arg(long, value_delimiter = ',')]
    pub references: Vec<PathBuf>,
    /// Sizes to time, `WxH`, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "720x480,1280x720,1920x1080", value_parser = super::parse_size)]
    pub sizes: Vec<(u32, u32)>,
    /// Plane counts of the error sweep.
    #[arg(long, value_delimiter = ',', default_value = "10,30,100")]
    pub planes: Vec<u32>,
    /// Timed frames per configuration (after one untimed).
    #[arg(long, default_value_t = 3)]
    pub frames: usize,
    /// The table of view directions, `AxR`: azimuths, rows per half.
    #[arg(long, default_value = "32x256", value_parser = crate::gpu_args::parse_view_table)]
    pub view_table: [u32; 2],
    /// From space, the table of rays, `AxR`: azimuths, rows per half (disc, ring); the nodes
    /// on the pixels are timed and measured beside it.
    #[arg(long, default_value = "96x96", value_parser = crate::gpu_args::parse_view_table)]
    pub space_table: [u32; 2],
    /// Only the table: skip the per-pixel frames (each takes seconds at 1280x720 on a
    /// software rasteriser), e.g. to re-measure the table after a change.
    #[arg(long)]
    pub table_only: bool,
    /// Write the records as JSON too.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Plot the energy-weighted error against the time per frame into this PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(serde::Serialize, Clone, Copy)]
struct Errors {
    relative_rmse: f64,
    energy: f64,
    p99: f64,
    max: f64,
}

impl From<ErrorStats> for Errors {
    fn from(e: ErrorStats) -> Errors {
        Errors { relative_rmse: e.relative_rmse, energy: e.energy, p99: e.p99, max: e.max }
    }
}

#[derive(serde::Serialize)]
struct Timing {
    scene: String,
    width: u32,
    height: u32,
    planes: u32,
    /// Min and median of a frame with every pixel integrating its own slabs (None with
    /// `--table-only`).
    per_pixel_ms: Option<[f64; 2]>,
    /// Build of the table of view directions (None from space, where there is none).
    table_build_ms: Option<[f64; 2]>,
    table_steady_ms: Option<[f64; 2]>,
    /// A frame after the sun moved (`SkyRenderer::set_sun`, 0.5° in elevation and in azimuth a
    /// frame): the table of view directions integrated again and the pixels. (A sun turned in
    /// azimuth alone keeps the table: that frame is a steady one.)
    sun_drag_ms: Option<[f64; 2]>,
    /// Each drag frame over a steady frame of a twin renderer (its table kept) timed just before
    /// it, min and median of those ratios: side by side, so the machine's drift within a run
    /// (up to 2x on the development machine) does not enter the ratio as it does
    /// `sun_drag_ms / table_steady_ms`, measured minutes apart.
    sun_drag_ratio: Option<[f64; 2]>,
    /// The table's build with every direction at `planes` slabs (ViewSlabs::Full), beside it.
    table_build_full_ms: Option<[f64; 2]>,
    /// The same sky drawn by fragment shaders (the WebGL2 path, `sky::fragment`): the table's
    /// build (f16 texels, two draws of three targets) and a steady frame, or from space the
    /// per-pixel spheres.
    fragment_build_ms: Option<[f64; 2]>,
    fragment_steady_ms: [f64; 2],
    /// The fragment passes' frame after a sun move (`FragmentSky::set_sun`: a dragged sun's
    /// smaller table), as `sun_drag_ms`, and over a twin's steady frame beside it, as
    /// `sun_drag_ratio` (None without a table).
    fragment_sun_drag_ms: Option<[f64; 2]>,
    fragment_sun_drag_ratio: Option<[f64; 2]>,
    /// From space, beside the table of rays (`table_steady_ms`): the nodes on the pixels, every
    /// `SPACE_CELL`-th (the design before it), a steady frame.
    space_pixels_ms: Option<[f64; 2]>,
    /// From space: the share of the image's pixels that integrate their own spheres, with the
    /// table of rays and with the nodes on the pixels.
    exact_share: Option<[f64; 2]>,
}

#[derive(serde::Serialize)]
struct Accuracy {
    scene: String,
    width: u32,
    height: u32,
    planes: u32,
    path: &'static str,
    /// A frame's time (ms, median), the table's build included.
    ms: f64,
    all: Errors,
    horizon: Errors,
}

/// Times `f` (ms, wall) `frames` times after one untimed call.
fn times(frames: usize, f: impl Fn() -> Option<f64>) -> [f64; 2] {
    f();
    let v: Vec<f64> = (0..frames.max(1)).map(|_| f().unwrap_or(f64::NAN)).collect();
    let (min, median) = crate::timing::min_median(&v);
    [min, median]
}

/// The image with every pixel whose direction is more than 2° from the horizontal zeroed.
fn horizon_band(scene: &Scene, img: &HdrImage) -> HdrImage {
    let cam = &scene.camera;
    let frame = cam.frame();
    let mut out = img.clone();
    for j in 0..cam.height {
        for i in 0..cam.width {
            if cam.pixel_direction(&frame, i, j).y.abs().asin().to_degrees() >= 2.0 {
                out.set(i as usize, j as usize, airlight_core::Rgb::ZERO);
            }
        }
    }
    out
}

/// The error sweep's knobs: `planes` planes, or as many sampling spheres from space.
fn settings(planes: u32, table: Option<[u32; 2]>, space: Option<[u32; 2]>) -> SkySettings {
    SkySettings { planes, spheres: planes, view_table: table, space_table: space, ..Default::default() }
}

/// The timings' knobs: the defaults (100 planes, 24 spheres from space).
fn default_settings(table: Option<[u32; 2]>, space: Option<[u32; 2]>) -> SkySettings {
    SkySettings { view_table: table, space_table: space, ..Default::default() }
}

/// The share of the pixels that integrated their own spheres in `r`'s last frame.
fn exact_share(r: &SkyRenderer, s: &Scene) -> Option<f64> {
    let n = r.space_exact_pixels()?;
    Some(n as f64 / (s.camera.width as f64 * s.camera.height as f64))
}

pub fn run(plan: Plan) -> Result<(), Failure> {
    let gpu = airlight_gpu::Gpu::new().map_err(|e| Failure::Other(e.to_string()))?;
    let cancelled = || crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed);
    let mut timings = Vec::new();
    let mut accuracy = Vec::new();
    let default_planes = SkySettings::default().planes;
    let paths = if plan.table_only { 2 } else { 3 };
    let work = plan.scenes.len() * plan.sizes.len() + plan.references.len() * plan.planes.len() * paths;
    let mut steps = crate::progress::Steps::new("bench sky-table", work as u64);
    for (k, path) in plan.scenes.iter().enumerate() {
        let base = load_scene(path)?;
        if base.atmosphere.is_none() || !base.lights.is_empty() {
            return Err(Failure::Other(format!(
                "{}: a sky alone is timed here ([atmosphere], no lights)",
                path.display()
            )));
        }
        let name = path.display().to_string();
        for &(w, h) in &plan.sizes {
            if cancelled() {
                return Err(Failure::Cancelled);
            }
            steps.next(&format!("{name} {w}x{h}"));
            let mut s = base.clone();
            (s.camera.width, s.camera.height) = (w, h);
            let per_pixel_ms = if plan.table_only {
                None
            } else {
                let per_pixel =
                    SkyRenderer::new(&gpu, &s, &default_settings(None, None), SkyPipeline::Fused).map_err(Failure::Other)?;
                Some(times(plan.frames, || per_pixel.frame()))
            };
            let space = Some(plan.space_table);
            // The table's settings: its renderer's, its twin's, the fragment passes'.
            let tabled_settings = default_settings(Some(plan.view_table), space);
            let mut table = SkyRenderer::new(&gpu, &s, &tabled_settings, SkyPipeline::Fused).map_err(Failure::Other)?;
            let (build, steady) = if table.has_view_table() || table.has_space_table() {
                table.frame();
                (Some(times(plan.frames, || table.build_view_table())), Some(times(plan.frames, || table.frame())))
            } else if table.has_space_nodes() {
                // From space on the pixels' grid: the nodes are integrated with every frame.
                (None, Some(times(plan.frames, || table.frame())))
            } else {
                (None, None)
            };
            // From space, the nodes on the pixels beside the table of rays (the two designs).
            let (space_pixels, exact) = if table.has_space_nodes() {
                let on_pixels = SkyRenderer::new(&gpu, &s, &default_settings(Some(plan.view_table), None), SkyPipeline::Fused)
                    .map_err(Failure::Other)?;
                let ms = times(plan.frames, || on_pixels.frame());
                (Some(ms), exact_share(&table, &s).zip(exact_share(&on_pixels, &s)).map(|(a, b)| [a, b]))
            } else {
                (None, None)
            };
            // The drag, beside a twin renderer's steady frames (built only where there is a drag).
            let drag = if s.sun.is_some() && (table.has_view_table() || table.has_space_nodes()) {
                let twin = SkyRenderer::new(&gpu, &s, &tabled_settings, SkyPipeline::Fused).map_err(Failure::Other)?;
                sun_drag(&mut table, &twin, &s, plan.frames)?
            } else {
                None
            };
            let full = SkySettings { view_slabs: ViewSlabs::Full, ..tabled_settings };
            let full = SkyRenderer::new(&gpu, &s, &full, SkyPipeline::Fused).map_err(Failure::Other)?;
            let build_full = full.has_view_table().then(|| {
                full.frame();
                times(plan.frames, || full.build_view_table())
            });
            drop(full);
            let mut fragment = FragmentSky::new(&gpu, &s, &tabled_settings).map_err(Failure::Other)?;
            fragment.frame();
            let tabled = fragment.has_view_table() || fragment.has_space_table();
            let fragment_build = tabled.then(|| times(plan.frames, || fragment.build_view_table()));
            let fragment_steady = times(plan.frames, || fragment.frame());
            let fragment_drag = if s.sun.is_some() && tabled {
                let twin = FragmentSky::new(&gpu, &s, &tabled_settings).map_err(Failure::Other)?;
                sun_drag(&mut fragment, &twin, &s, plan.frames)?
            } else {
                None
            };
            drop(fragment);
            eprintln!(
                "{name} {w}x{h} (min / median, ms): per pixel {}, table build {} ({} with every direction at \
                 {default_planes} slabs), steady {}, after a sun move {}; fragment passes: build {}, steady {}, \
                 after a sun move {}; \
                 from space, nodes on the pixels {}, pixels integrating {}",
                pair(per_pixel_ms),
                pair(build),
                pair(build_full),
                pair(steady),
                pair(drag.map(|d| d.ms)),
                pair(fragment_build),
                pair(Some(fragment_steady)),
                pair(fragment_drag.map(|d| d.ms)),
                pair(space_pixels),
                shares(exact)
            );
            timings.push(Timing {
                scene: name.clone(),
                width: w,
                height: h,
                // Sampling spheres from space.
                planes: if table.has_space_nodes() { SkySettings::default().spheres } else { default_planes },
                per_pixel_ms,
                table_build_ms: build,
                table_steady_ms: steady,
                sun_drag_ms: drag.map(|d| d.ms),
                sun_drag_ratio: drag.map(|d| d.ratio),
                table_build_full_ms: build_full,
                fragment_build_ms: fragment_build,
                fragment_steady_ms: fragment_steady,
                fragment_sun_drag_ms: fragment_drag.map(|d| d.ms),
                fragment_sun_drag_ratio: fragment_drag.map(|d| d.ratio),
                space_pixels_ms: space_pixels,
                exact_share: exact,
            });
        }
        let Some(reference_path) = plan.references.get(k) else { continue };
        let reference = HdrImage::read_exr(reference_path)
            .map_err(|e| Failure::Other(format!("{}: {e}", reference_path.display())))?;
        let mut s = base.clone();
        (s.camera.width, s.camera.height) = (reference.width as u32, reference.height as u32);
        let reference_band = horizon_band(&s, &reference);
        for &n in &plan.planes {
            // The table's two slab rules side by side, so that they can be compared at equal
            // error (fewer planes for every direction against more planes by length).
            // From space the table's two designs of nodes instead: over the rays, over the pixels.
            let space = Some(plan.space_table);
            for (label, table, slabs, space) in [
                ("per pixel", None, ViewSlabs::ByLength, space),
                ("view table", Some(plan.view_table), ViewSlabs::ByLength, space),
                ("view table, full slabs", Some(plan.view_table), ViewSlabs::Full, space),
                ("nodes on the pixels", Some(plan.view_table), ViewSlabs::ByLength, None),
            ] {
                if plan.table_only && table.is_none() {
                    continue;
                }
                let from_space = s.camera.position.distance(
                    s.atmosphere.as_ref().map_or(glam::DVec3::ZERO, |a| a.center()),
                ) > s.atmosphere.as_ref().map_or(f64::INFINITY, |a| a.top_radius);
                if space.is_none() && !from_space {
                    continue;
                }
                if cancelled() {
                    return Err(Failure::Cancelled);
                }
                steps.next(&format!("{name}, {n} planes, {label}"));
                let knobs = SkySettings { view_slabs: slabs, ..settings(n, table, space) };
                let r = SkyRenderer::new(&gpu, &s, &knobs, SkyPipeline::Fused).map_err(Failure::Other)?;
                if slabs == ViewSlabs::Full && !r.has_view_table() {
                    continue;
                }
                let ms = times(plan.frames, || {
                    let build = r.build_view_table().unwrap_or(0.0);
                    Some(build + r.frame()?)
                })[1];
                let image = r.image();
                let all = compare(&image, &reference);
                let horizon = compare(&horizon_band(&s, &image), &reference_band);
                let path_name = if r.has_space_table() {
                    "space table"
                } else if r.has_space_nodes() {
                    "space nodes on the pixels"
                } else if r.has_view_table() || table.is_none() {
                    label
                } else {
                    "per pixel (spheres)"
                };
                let worst = airlight_core::metrics::relative_errors(&image, &reference)
                    .into_iter()
                    .enumerate()
                    .filter_map(|(i, e)| e.map(|e| (i, e)))
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((i, e)) = worst {
                    let (x, y) = (i % image.width, i / image.width);
                    eprintln!(
                        "  worst pixel ({x}, {y}): {e:.2e}, {:?} against {:?}",
                        image.get(x, y).to_array(),
                        reference.get(x, y).to_array()
                    );
                }
                eprintln!(
                    "{name} {n} planes, {path_name}: {ms:.1} ms, RMSE {:.2e}, energy {:.2e}; horizon RMSE {:.2e}",
                    all.relative_rmse, all.energy, horizon.relative_rmse
                );
                accuracy.push(Accuracy {
                    scene: name.clone(),
                    width: s.camera.width,
                    height: s.camera.height,
                    planes: n,
                    path: path_name,
                    ms,
                    all: all.into(),
                    horizon: horizon.into(),
                });
            }
        }
    }
    let adapter = gpu.adapter_name();
    println!(
        "sky on {adapter}; wall clock from submit to done, min / median of {} frames; {default_planes} planes \
         ({} sampling spheres from space); table {}x{} per half\n",
        plan.frames,
        SkySettings::default().spheres,
        plan.view_table[0],
        plan.view_table[1]
    );
    println!("| scene | size | per pixel (ms) | table build (ms) | build, {default_planes} slabs each (ms) | steady frame (ms) | table total (ms) | speed-up | Mpixel/s (table total) | after a sun move (ms; x a steady frame beside it) | fragment passes: build / steady (ms); after a sun move, x a steady frame beside it | from space: nodes on the pixels, steady (ms) | from space: pixels integrating (table of rays / nodes on the pixels) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for t in &timings {
        println!("{}", timing_row(t));
    }
    if !accuracy.is_empty() {
        println!(
            "\n| scene | size | planes | path | ms | rel. RMSE | energy | p99 | max | horizon RMSE | horizon energy |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|");
        for a in &accuracy {
            println!(
                "| {} | {}x{} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} |",
                a.scene,
                a.width,
                a.height,
                a.planes,
                a.path,
                a.ms,
                sci(a.all.relative_rmse),
                sci(a.all.energy),
                sci(a.all.p99),
                sci(a.all.max),
                sci(a.horizon.relative_rmse),
                sci(a.horizon.energy)
            );
        }
    }
    if let Some(p) = &plan.json {
        let json = serde_json::json!({
            "adapter": adapter,
            "frames": plan.frames,
            "view_table": plan.view_table,
            "timings": timings,
            "accuracy": accuracy,
        });
        let text = serde_json::to_string_pretty(&json).expect("JSON of numbers and strings") + "\n";
        airlight_core::image::atomic_write(p, |tmp| std::fs::write(tmp, &text))
            .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", p.display())))?;
    }
    if let Some(p) = &plan.plot {
        let series: Vec<crate::plot::Series> = plan
            .scenes
            .iter()
            .flat_map(|scene| {
                let scene = scene.display().to_string();
                let short = std::path::Path::new(&scene)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                ["per pixel", "view table", "view table, full slabs", "space table", "space nodes on the pixels"]
                    .into_iter().map({
                    let accuracy = &accuracy;
                    move |path| crate::plot::Series {
                        name: format!("{short}, {path}"),
                        points: accuracy
                            .iter()
                            .filter(|a| a.scene == scene && a.path == path)
                            .map(|a| (a.ms, a.all.energy, a.planes.to_string()))
                            .collect(),
                    }
                })
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        if !series.is_empty() {
            let title = format!("sky, per pixel, through the table and at nodes from space, on {adapter}");
            crate::plot::error_vs_time(
                p,
                &title,
                "wall time per frame, table included (ms)",
                "energy-weighted error",
                &series,
            )
            .map_err(Failure::Other)?;
        }
    }
    Ok(())
}

/// A dragged sun's frames: their time (ms, min and median) and each over the steady frame of a
/// twin renderer timed just before it (min and median of the ratios).
#[derive(Clone, Copy)]
struct Drag {
    ms: [f64; 2],
    ratio: [f64; 2],
}

/// A sky whose sun moves in place: the compute passes ([`SkyRenderer`]) or the fragment passes
/// ([`FragmentSky`]), each drawing a frame and waiting for it.
trait SunMoves {
    fn move_sun(&mut self, sun: &airlight_core::atmosphere::Sun) -> Result<(), String>;
    fn draw(&self);
}

impl SunMoves for SkyRenderer {
    fn move_sun(&mut self, sun: &airlight_core::atmosphere::Sun) -> Result<(), String> {
        self.set_sun(sun)
    }
    fn draw(&self) {
        self.frame();
    }
}

impl SunMoves for FragmentSky {
    fn move_sun(&mut self, sun: &airlight_core::atmosphere::Sun) -> Result<(), String> {
        self.set_sun(sun)
    }
    fn draw(&self) {
        self.frame();
    }
}

/// A frame after each of `frames` moves of the sun (0.5° up and 0.5° round each, after one
/// untimed), each just after a steady frame of `twin` (the same sky, its table kept): the drag's
/// times (wall clock around the move and the frame, GPU finished) and its ratios to the steady
/// frame beside it; the sun put back. None where the sky draws no frames of its own (neither a
/// table nor nodes).
fn sun_drag<R: SunMoves>(r: &mut R, twin: &R, s: &Scene, frames: usize) -> Result<Option<Drag>, Failure> {
    let Some(sun) = s.sun else { return Ok(None) };
    twin.draw();
    let (mut ms, mut ratio) = (Vec::new(), Vec::new());
    for i in 0..=frames.max(1) {
        let d = sun.direction;
        let (elevation, azimuth) = (d.y.clamp(-1.0, 1.0).asin().to_degrees(), d.x.atan2(-d.z).to_degrees());
        let step = 0.5 * (i + 1) as f64;
        let direction = airlight_core::atmosphere::Sun::direction_from(elevation + step, azimuth + step);
        let moved = airlight_core::atmosphere::Sun { direction, ..sun };
        let start = std::time::Instant::now();
        twin.draw();
        let steady = start.elapsed().as_secs_f64() * 1e3;
        let start = std::time::Instant::now();
        r.move_sun(&moved).map_err(Failure::Other)?;
        r.draw();
        let drag = start.elapsed().as_secs_f64() * 1e3;
        if i > 0 {
            ms.push(drag);
            ratio.push(drag / steady);
        }
    }
    r.move_sun(&sun).map_err(Failure::Other)?;
    let (min, median) = crate::timing::min_median(&ms);
    let (ratio_min, ratio_median) = crate::timing::min_median(&ratio);
    Ok(Some(Drag { ms: [min, median], ratio: [ratio_min, ratio_median] }))
}

/// A min / median pair of times (ms) as a table cell, `-` where the column does not apply.
fn pair(v: Option<[f64; 2]>) -> String {
    v.map_or("-".into(), |v| format!("{:.1} / {:.1}", v[0], v[1]))
}

/// The shares of pixels integrating (table of rays, nodes on the pixels) as percentages.
fn shares(v: Option<[f64; 2]>) -> String {
    v.map_or("-".into(), |v| format!("{:.1} % / {:.1} %", 100.0 * v[0], 100.0 * v[1]))
}

/// An error as a table cell, `-` where there is none (no pixel near the horizon, say).
fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2e}")
    } else {
        "-".into()
    }
}

/// One row of the timing table: min / median times in ms, the table's total (its build and a
/// steady frame, medians), the speed-up over the per-pixel path and the pixel rate.
fn timing_row(t: &Timing) -> String {
    // A frame whose table is built anew (from space: every frame, no table).
    let total = t.table_steady_ms.map(|s| s[1] + t.table_build_ms.map_or(0.0, |b| b[1]));
    let fragment = format!(
        "{} / {:.1}{}",
        t.fragment_build_ms.map_or("-".into(), |b| format!("{:.1}", b[1])),
        t.fragment_steady_ms[1],
        t.fragment_sun_drag_ratio.map_or(String::new(), |r| format!("; sun moved {:.2}x ({:.2}x min)", r[1], r[0]))
    );
    let speed_up = match (total, t.per_pixel_ms) {
        (Some(v), Some(p)) => format!("{:.1}x", p[1] / v),
        _ => "-".into(),
    };
    // The drag's ratio side by side with a steady frame where measured so, else the medians'.
    let sun = match (t.sun_drag_ms, t.sun_drag_ratio, t.table_steady_ms) {
        (Some(d), Some(r), _) => format!("{}; {:.2}x ({:.2}x min)", pair(Some(d)), r[1], r[0]),
        (Some(d), None, Some(s)) => format!("{}; {:.2}x", pair(Some(d)), d[1] / s[1]),
        (d, _, _) => pair(d),
    };
    format!(
        "| {} | {}x{} | {} | {} | {} | {} | {} | {speed_up} | {} | {sun} | {fragment} | {} | {} |",
        t.scene,
        t.width,
        t.height,
        pair(t.per_pixel_ms),
        pair(t.table_build_ms),
        pair(t.table_build_full_ms),
        pair(t.table_steady_ms),
        total.map_or("-".into(), |v| format!("{v:.1}")),
        total.map_or("-".into(), |v| format!("{:.2}", (t.width * t.height) as f64 / (v * 1e3))),
        pair(t.space_pixels_ms),
        shares(t.exact_share),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row with every optional column absent (from space, `--table-only`) reads `-` there, and
    /// one with them all reads numbers: never Rust's `Some(..)`, `None` or `NaN`.
    #[test]
    fn rows_print_numbers_or_a_dash() {
        let mut t = Timing {
            scene: "earth-from-space".into(),
            width: 64,
            height: 36,
            planes: 64,
            per_pixel_ms: None,
            table_build_ms: None,
            table_steady_ms: Some([2.0, 2.5]),
            sun_drag_ms: None,
            sun_drag_ratio: None,
            table_build_full_ms: None,
            fragment_build_ms: None,
            fragment_steady_ms: [3.0, 3.5],
            fragment_sun_drag_ms: None,
            fragment_sun_drag_ratio: None,
            space_pixels_ms: None,
            exact_share: None,
        };
        let row = timing_row(&t);
        assert_eq!(row, "| earth-from-space | 64x36 | - | - | - | 2.0 / 2.5 | 2.5 | - | 0.92 | - | - / 3.5 | - | - |");
        t.per_pixel_ms = Some([10.0, 12.5]);
        t.table_build_ms = Some([1.0, 2.5]);
        t.sun_drag_ms = Some([4.0, 5.0]);
        t.space_pixels_ms = Some([6.0, 7.0]);
        t.exact_share = Some([0.012, 0.11]);
        let row = timing_row(&t);
        assert_eq!(
            row,
            "| earth-from-space | 64x36 | 10.0 / 12.5 | 1.0 / 2.5 | - | 2.0 / 2.5 | 5.0 | 2.5x | 0.46 | 4.0 / 5.0; 2.00x | - / 3.5 | 6.0 / 7.0 | 1.2 % / 11.0 % |"
        );
        t.sun_drag_ratio = Some([1.5, 1.75]);
        assert!(timing_row(&t).contains("| 4.0 / 5.0; 1.75x (1.50x min) |"), "{}", timing_row(&t));
        (t.fragment_build_ms, t.fragment_sun_drag_ratio) = (Some([1.0, 1.5]), Some([1.1, 1.25]));
        assert!(timing_row(&t).contains("| 1.5 / 3.5; sun moved 1.25x (1.10x min) |"), "{}", timing_row(&t));
        assert_eq!((sci(f64::NAN), sci(1.5e-3)), ("-".to_string(), "1.50e-3".to_string()));
    }
}
