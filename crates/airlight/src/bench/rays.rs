//! `airlight bench rays`: which view rays to integrate, measured on the CPU reference's exact
//! rays (issue 26, item 5). The screen lattice of the presets' adaptive path against epipolar
//! lines from each light (Engelhardt and Dachsbacher 2010; Yusov 2013), each at its settings:
//! the rays it integrates against its error in `L_0 + L_s`, both metrics, against the image
//! whose every pixel integrates its own ray. The rays are the reference's, so the errors are
//! the selections' alone, and the rays' count is what each would cost a GPU with the same
//! per-ray integrator. No GPU is used.
//!
//! Uses: nothing; used by: `bench`.

use crate::{load_scene, Failure};
use airlight_core::metrics::compare;
use airlight_core::ray_selection::epipolar::{self, EpipolarSettings};
use airlight_core::ray_selection::lattice::{self, LatticeSettings};
use airlight_core::ray_selection::reference_rays::ReferenceRays;
use airlight_core::ray_selection::{Field, Seen};
use airlight_core::scene::Scene;
use airlight_core::Rgb;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct Plan {
    /// Scene files (TOML).
    scenes: Vec<PathBuf>,
    /// Study at this size instead of the scene's.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=airlight_core::scene::MAX_SIZE as i64))]
    width: Option<u32>,
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=airlight_core::scene::MAX_SIZE as i64))]
    height: Option<u32>,
    /// Lattice settings, `coarse:tolerance:depth_tolerance`, comma separated (the
    /// interactive and high presets').
    #[arg(long, value_delimiter = ',', default_values_t = vec!["4:0.01:0.01".to_string(), "2:0.002:0.005".to_string()])]
    lattices: Vec<String>,
    /// Epipolar settings, `slices:samples:step:tolerance:depth_tolerance`, comma separated
    /// (`high` for Yusov's high-quality lines and samples for the size, as in
    /// `high:16:0.01:0.01`; `dense` for a line a border pixel and max(W, H) samples). Default:
    /// Yusov's 512 lines of 256 samples and the high-quality ones, each at the presets' two
    /// radiance tolerances and a depth tolerance of 1 % (at 0.5 % the samples a pixel may read
    /// on a grazing floor thin out: `window`'s per-pixel error rose from 3.2e-2 to 8.0e-2), and
    /// the dense ones at the interactive preset's.
    #[arg(long, value_delimiter = ',', default_values_t = vec![
        "512:256:16:0.01:0.01".to_string(), "512:256:16:0.002:0.01".to_string(),
        "high:16:0.01:0.01".to_string(), "high:16:0.002:0.01".to_string(), "dense:4:0.01:0.01".to_string()])]
    epipolar: Vec<String>,
    /// Pixels within this distance (pixels) of the image of a point or spot light in view
    /// integrate their own rays on the epipolar lines, which start there; comma separated, each
    /// epipolar setting is run at each. The lattice lists 2 x coarse (8 at interactive) for a
    /// point light. Of 16, 32 and 64, 64 served the lines best on `lamp` and `stage` (on lamp
    /// at 400x300, Yusov's default took 0.75, 0.70 and 0.64 rays a pixel for 1.3e-2, 1.0e-2
    /// and 9.8e-3 per pixel: fewer samples on the lines, more pixels in the disc).
    #[arg(long, value_delimiter = ',', default_values_t = vec![64.0])]
    epipolar_near: Vec<f64>,
    /// Also the lattice refined in two levels (first rays at twice each `--lattices` spacing;
    /// `ray_selection::levels`, not on the GPU).
    #[arg(long)]
    levels: bool,
    /// Write the records as JSON too.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write each selection's image (EXR) and its error's heat map (PNG) into this folder.
    #[arg(long)]
    images: Option<PathBuf>,
}

/// One selection's outcome.
struct Record {
    selection: String,
    settings: String,
    rays: usize,
    integrated: usize,
    rmse: f64,
    energy: f64,
    p99: f64,
    max: f64,
}

/// A tolerance: finite and not negative.
fn tolerance(t: &str) -> Option<f64> {
    t.parse::<f64>().ok().filter(|x| x.is_finite() && *x >= 0.0)
}

fn parse_lattice(s: &str) -> Result<LatticeSettings, Failure> {
    let v: Vec<&str> = s.split(':').collect();
    let bad = || Failure::Usage(format!("--lattices {s:?}: expected coarse:tolerance:depth_tolerance (coarse >= 1, tolerances finite, >= 0)"));
    let [coarse, tol, dtol] = v.as_slice() else { return Err(bad()) };
    Ok(LatticeSettings {
        coarse: coarse.parse().ok().filter(|&c: &usize| c >= 1).ok_or_else(bad)?,
        tolerance: tolerance(tol).ok_or_else(bad)?,
        depth_tolerance: tolerance(dtol).ok_or_else(bad)?,
    })
}

fn parse_epipolar(s: &str, size: (usize, usize)) -> Result<EpipolarSettings, Failure> {
    let v: Vec<&str> = s.split(':').collect();
    let bad = || {
        Failure::Usage(format!(
            "--epipolar {s:?}: expected slices:samples:step:tolerance:depth_tolerance, or high or dense, then :step:tolerance:depth_tolerance"
        ))
    };
    let num = |t: &str| tolerance(t).ok_or_else(bad);
    let count = |t: &str| t.parse::<usize>().ok().filter(|&n| n >= 1).ok_or_else(bad);
    match v.as_slice() {
        ["high", step, tol, dtol] => {
            Ok(EpipolarSettings { initial_step: count(step)?, ..EpipolarSettings::yusov_high(size, num(tol)?, num(dtol)?) })
        }
        // A line a border pixel, a sample a pixel along the longest.
        ["dense", step, tol, dtol] => Ok(EpipolarSettings {
            slices: 2 * (size.0 + size.1),
            samples: size.0.max(size.1),
            initial_step: count(step)?,
            ..EpipolarSettings::yusov(num(tol)?, num(dtol)?)
        }),
        [slices, samples, step, tol, dtol] => Ok(EpipolarSettings {
            slices: count(slices)?.max(4),
            samples: count(samples)?.max(2),
            initial_step: count(step)?,
            tolerance: num(tol)?,
            depth_tolerance: num(dtol)?,
            near: 0.0,
        }),
        _ => Err(bad()),
    }
}

pub fn run(plan: Plan) -> Result<(), Failure> {
    let lattices = plan.lattices.iter().map(|s| parse_lattice(s)).collect::<Result<Vec<_>, _>>()?;
    if let Some(r) = plan.epipolar_near.iter().find(|r| !(r.is_finite() && **r >= 0.0)) {
        return Err(Failure::Usage(format!("--epipolar-near {r}: a radius in pixels, finite and >= 0")));
    }
    let mut json = Vec::new();
    for path in &plan.scenes {
        let mut scene = load_scene(path)?;
        if let Some(w) = plan.width {
            scene.camera.width = w;
        }
        if let Some(h) = plan.height {
            scene.camera.height = h;
        }
        if scene.lights.is_empty() {
            return Err(Failure::Other(format!("{}: no [[lights]]: the study is of light beams' rays", path.display())));
        }
        let size = (scene.camera.width as usize, scene.camera.height as usize);
        // The epipolar settings' `high` and `dense` depend on the size.
        let settings = plan.epipolar.iter().map(|s| parse_epipolar(s, size)).collect::<Result<Vec<_>, _>>()?;
        let lines: Vec<EpipolarSettings> = settings
            .iter()
            .flat_map(|l| plan.epipolar_near.iter().map(move |&near| EpipolarSettings { near, ..*l }))
            .collect();
        let (records, seconds) = study(&scene, &lattices, plan.levels, &lines, plan.images.as_deref())?;
        print_table(path, &scene, &records, seconds);
        json.push(scene_json(path, &scene, &records));
    }
    if let Some(p) = &plan.json {
        let text = format!("[\n{}\n]\n", json.join(",\n"));
        airlight_core::image::atomic_write(p, |tmp| std::fs::write(tmp, &text))
            .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", p.display())))?;
    }
    Ok(())
}

/// Every selection on one scene, and the study's wall time (s).
fn study(
    scene: &Scene,
    lattices: &[LatticeSettings],
    levels: bool,
    lines: &[EpipolarSettings],
    images: Option<&std::path::Path>,
) -> Result<(Vec<Record>, f64), Failure> {
    let start = Instant::now();
    let singles = ReferenceRays::single_lights(scene);
    let mut rays = ReferenceRays::new(scene, &singles);
    eprintln!("every pixel's own ray ({}x{}) ...", scene.camera.width, scene.camera.height);
    let seen = Seen::of(&rays);
    rays.integrate_every_pixel();
    let (w, h) = rays.size();
    let truth_image = seen.image(rays.every_pixel());
    let stem = scene.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut written = 0;
    let mut judge = |selection: &str, settings: String, sel: &airlight_core::ray_selection::Selection| {
        let image = seen.image(&sel.scattered);
        let e = compare(&image, &truth_image);
        if let Some(dir) = images {
            written += 1;
            let p = dir.join(format!("{stem}-{written}-{selection}.exr"));
            image.write_exr(&p).map_err(|e| Failure::Other(format!("{}: cannot write: {e}", p.display())))?;
            let p = dir.join(format!("{stem}-{written}-{selection}-error.png"));
            airlight_core::metrics::heat_map(&image, &truth_image)
                .write_png(&p, 0.0, airlight_core::image::ToneMap::Clamp)
                .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", p.display())))?;
        }
        Ok::<Record, Failure>(Record {
            selection: selection.to_string(),
            settings,
            rays: sel.rays,
            integrated: sel.pixels_integrated,
            rmse: e.relative_rmse,
            energy: e.energy,
            p99: e.p99,
            max: e.max,
        })
    };
    let mut records = Vec::new();
    for s in lattices {
        let near = |i: usize, j: usize| lattice::near_a_light(&scene.camera, &scene.lights, s.coarse, i, j);
        let sel = lattice::select(&rays, &seen, *s, &near);
        let settings = format!("coarse {}, tolerance {}, depth {}", s.coarse, s.tolerance, s.depth_tolerance);
        records.push(judge("lattice", settings.clone(), &sel)?);
        if levels {
            let sel = airlight_core::ray_selection::levels::select(&rays, &seen, *s, &near);
            records.push(judge("levels", format!("first at {}, {settings}", 2 * s.coarse), &sel)?);
        }
    }
    for s in lines {
        eprintln!("epipolar lines {}x{} ...", s.slices, s.samples);
        let mut total = vec![Rgb::ZERO; w * h];
        let (mut count, mut integrated) = (0, 0);
        for (k, light) in scene.lights.iter().enumerate() {
            let e = epipolar::light_image(&scene.camera, light);
            let glows = epipolar::glows_in_view(&scene.camera, light);
            let sel = epipolar::select(&rays, &seen, k, e, glows, s);
            for (t, v) in total.iter_mut().zip(&sel.scattered) {
                *t += *v;
            }
            count += sel.rays;
            integrated += sel.pixels_integrated;
        }
        let sel = airlight_core::ray_selection::Selection { scattered: total, rays: count, pixels_integrated: integrated };
        let settings = format!(
            "{} lines x {} samples, step {}, tolerance {}, depth {}, near {} px",
            s.slices, s.samples, s.initial_step, s.tolerance, s.depth_tolerance, s.near
        );
        records.push(judge("epipolar", settings, &sel)?);
    }
    if let Some(dir) = images {
        let p = dir.join(format!("{stem}-truth.exr"));
        truth_image.write_exr(&p).map_err(|e| Failure::Other(format!("{}: cannot write: {e}", p.display())))?;
    }
    Ok((records, start.elapsed().as_secs_f64()))
}

/// Rays counted once a light: the lattices' rays integrate every light, an epipolar sample one.
fn light_rays(r: &Record, scene: &Scene) -> usize {
    if r.selection == "epipolar" { r.rays } else { r.rays * scene.lights.len() }
}

fn print_table(path: &std::path::Path, scene: &Scene, records: &[Record], seconds: f64) {
    let pixels = scene.camera.width as usize * scene.camera.height as usize;
    println!(
        "\n{} ({}x{}, {} light(s)): rays integrated against the error in L_0 + L_s (CPU reference rays; study {:.1} s)\n",
        path.display(),
        scene.camera.width,
        scene.camera.height,
        scene.lights.len(),
        seconds
    );
    println!("| selection | settings | rays (x pixels) | light-rays (x pixels) | pixels integrated | rel. RMSE | energy | p99 | max |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in records {
        let light_rays = light_rays(r, scene);
        println!(
            "| {} | {} | {} ({:.3}) | {} ({:.3}) | {} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
            r.selection,
            r.settings,
            r.rays,
            r.rays as f64 / pixels as f64,
            light_rays,
            light_rays as f64 / pixels as f64,
            r.integrated,
            r.rmse,
            r.energy,
            r.p99,
            r.max
        );
    }
}

fn scene_json(path: &std::path::Path, scene: &Scene, records: &[Record]) -> String {
    let rows: Vec<String> = records
        .iter()
        .map(|r| {
            format!(
                "{{\"selection\": {:?}, \"settings\": {:?}, \"rays\": {}, \"light_rays\": {}, \"pixels_integrated\": {}, \"relative_rmse\": {:e}, \"energy\": {:e}, \"p99\": {:e}, \"max\": {:e}}}",
                r.selection, r.settings, r.rays, light_rays(r, scene), r.integrated, r.rmse, r.energy, r.p99, r.max
            )
        })
        .collect();
    format!(
        "{{\"scene\": {:?}, \"width\": {}, \"height\": {}, \"lights\": {}, \"rays_from\": \"CPU reference\", \"records\": [\n  {}\n]}}",
        path.display().to_string(),
        scene.camera.width,
        scene.camera.height,
        scene.lights.len(),
        rows.join(",\n  ")
    )
}
