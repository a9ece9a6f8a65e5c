//! airlight's sky in Bevy (`AirlightSky`) beside Bevy's own `Atmosphere` (Hillaire 2020) on the
//! same sky from the ground, at the same size, in the same run: time per frame (wall clock, GPU
//! finished, min and median) and the error of each against airlight's CPU reference of the sky
//! (single scattering and Hillaire's multiple-scattering term, converged to 1e-4 per pixel).
//!
//! ```text
//! cargo run -p airlight-bevy --example sky_side_by_side -- --frames 5 --json docs/results/bevy-sky-side-by-side.json
//! ```
//!
//! The view looks 30° up over a 60° field (from the horizon to 60° up), the sun out of it (so
//! that neither the ground nor the sun's disc, which the two draw differently, is in the
//! picture). Bevy's atmosphere is given
//! airlight's Earth term by term (`ScatteringMedium` with curves for the exact densities and
//! the Cornette-Shanks phase, a 60 km shell): its own `ScatteringMedium::earth()` is another
//! air (a 60 km falloff under the 100 km shell of `Atmosphere::earth`, its Mie absorption and
//! scattering the other way round from Hillaire's). The sun is a `DirectionalLight` of
//! airlight's solar irradiance in lux (683 lm/W) and colour, the same light in both rows.
//!
//! Rows: Bevy alone (the yardstick: no sky), Bevy's `Atmosphere` by its lookup textures (the
//! default) and ray-marched per pixel, and airlight's `AirlightSky` with multiple scattering.

use airlight_bevy::headless::{Headless, Measured};
use airlight_bevy::{Airlight, AirlightSky};
use airlight_core::image::HdrImage;
use airlight_core::metrics;
use airlight_core::scene::Scene;
use bevy_curve::{interval, FunctionCurve, Interval};
use bevy::light::atmosphere::{Falloff, PhaseFunction, ScatteringMedium, ScatteringTerm};
use bevy::light::{Atmosphere, SunDisk};
use bevy::pbr::{AtmosphereMode, AtmosphereSettings};
use bevy::prelude::*;
use clap::Parser;

#[derive(Parser)]
struct Args {
    /// Image width and height (pixels).
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 180)]
    height: u32,
    /// Frames timed per row (after the frames steady).
    #[arg(long, default_value_t = 5)]
    frames: usize,
    /// Only these rows (0: Bevy alone, 1: Bevy's lookup textures, 2: Bevy ray-marched, 3:
    /// airlight), comma separated.
    #[arg(long, value_delimiter = ',')]
    rows: Option<Vec<usize>>,
    /// Also where each row's light differs: its green and blue over the reference's in six
    /// bands of the image from the top (60° up) to the bottom (the horizon), four columns each.
    #[arg(long)]
    bands: bool,
    /// Writes the rows as JSON too.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
}

/// What a row draws.
#[derive(Clone, Copy)]
enum Row {
    Bevy,
    BevyAtmosphere(AtmosphereMode),
    Airlight,
}

impl Row {
    fn name(&self) -> String {
        match self {
            Row::Bevy => "Bevy alone (no sky)".into(),
            Row::BevyAtmosphere(AtmosphereMode::LookupTexture) => "Bevy Atmosphere, lookup textures (default)".into(),
            Row::BevyAtmosphere(_) => "Bevy Atmosphere, ray-marched".into(),
            Row::Airlight => "airlight AirlightSky, multiple scattering".into(),
        }
    }
}

/// The sky: airlight's Earth with multiple scattering, the sun 25° up behind the camera's
/// right shoulder, the camera 2 m up looking 30° above the horizon. (No medium: the plugin's
/// beams then add nothing, and the picture is the sky's alone.)
fn sky(w: u32, h: u32) -> Scene {
    let text = format!(
        "[camera]\nposition = [0.0, 2.0, 0.0]\nlook_at = [0.0, {}, -100.0]\nfov_y_deg = 60.0\nwidth = {w}\nheight = {h}\n\
         [atmosphere]\npreset = \"earth\"\nmultiple_scattering = true\n\
         [sun]\nelevation_deg = 25.0\nazimuth_deg = 140.0\n",
        2.0 + 100.0 * 30f64.to_radians().tan()
    );
    airlight_core::scene::parse(std::path::Path::new("sky side by side"), &text).unwrap_or_else(|e| panic!("{e}"))
}

/// airlight's Earth (`Atmosphere::earth`) as Bevy's terms, over the falloff parameter p (1 at
/// the ground, 0 at the top, linear in altitude: h = (1 - p) · 60 km).
fn earth_medium(air: &airlight_core::atmosphere::Atmosphere) -> ScatteringMedium {
    let top = (air.top_radius - air.bottom_radius) as f32;
    let v = |c: glam::DVec3| Vec3::new(c.x as f32, c.y as f32, c.z as f32);
    let exponential = |scale_height: f32| {
        Falloff::from_curve(FunctionCurve::new(Interval::UNIT, move |p: f32| (-(1.0 - p) * top / scale_height).exp()))
    };
    let (peak, half) = (air.ozone.peak_altitude as f32, air.ozone.half_width as f32);
    let tent = Falloff::from_curve(FunctionCurve::new(Interval::UNIT, move |p: f32| {
        (1.0 - ((1.0 - p) * top - peak).abs() / half).max(0.0)
    }));
    let g = air.mie.phase.g();
    let cornette_shanks = PhaseFunction::from_curve(FunctionCurve::new(interval(-1.0, 1.0).unwrap(), move |mu: f32| {
        airlight_core::phase::cornette_shanks(g, mu as f64) as f32
    }));
    ScatteringMedium::new(
        256,
        256,
        [
            ScatteringTerm {
                absorption: Vec3::ZERO,
                scattering: v(air.rayleigh.scattering),
                falloff: exponential(air.rayleigh.scale_height as f32),
                phase: PhaseFunction::Rayleigh,
            },
            ScatteringTerm {
                absorption: v(air.mie.extinction - air.mie.scattering),
                scattering: v(air.mie.scattering),
                falloff: exponential(air.mie.scale_height as f32),
                phase: cornette_shanks,
            },
            ScatteringTerm {
                absorption: v(air.ozone.absorption),
                scattering: Vec3::ZERO,
                falloff: tent,
                phase: PhaseFunction::Isotropic,
            },
        ],
    )
    .with_label("airlight's earth")
}

fn measure(scene: &Scene, row: Row, frames: usize) -> Measured {
    let mut app = Headless::new(scene, move |c| match row {
        Row::Airlight => {}
        Row::Bevy => {
            c.remove::<Airlight>();
        }
        Row::BevyAtmosphere(mode) => {
            c.remove::<Airlight>();
            c.insert(AtmosphereSettings { rendering_method: mode, ..default() });
        }
    });
    let air = scene.atmosphere.expect("a sky");
    let sun = scene.sun.expect("a sun");
    let world = app.app.world_mut();
    // The sun: airlight's irradiance (W m⁻² nm⁻¹ per channel, the reference's units) as lux at
    // 683 lm/W, its colour the channels' ratios (linear).
    let e = sun.irradiance;
    let peak = e.max_element();
    world.spawn((
        DirectionalLight {
            color: Color::linear_rgb((e.x / peak) as f32, (e.y / peak) as f32, (e.z / peak) as f32),
            illuminance: (683.0 * peak) as f32,
            shadow_maps_enabled: false,
            ..default()
        },
        SunDisk::OFF,
        Transform::default().looking_to(-Vec3::new(sun.direction.x as f32, sun.direction.y as f32, sun.direction.z as f32), Vec3::Y),
    ));
    match row {
        Row::BevyAtmosphere(_) => {
            let medium = world.resource_mut::<Assets<ScatteringMedium>>().add(earth_medium(&air));
            world.spawn((
                Atmosphere {
                    inner_radius: air.bottom_radius as f32,
                    outer_radius: air.top_radius as f32,
                    ground_albedo: Vec3::splat(air.ground_albedo.x as f32),
                    medium,
                },
                Transform::from_xyz(0.0, -air.bottom_radius as f32, 0.0),
            ));
        }
        Row::Airlight => {
            world.insert_resource(AirlightSky { multiple_scattering: true });
        }
        Row::Bevy => {}
    }
    app.measure(row.name(), frames, 900)
}

/// Prints `m`'s light over the reference's, green / blue, in 6 bands x 4 columns of the image.
fn bands(m: &Measured, reference: &HdrImage) {
    let (w, h) = (m.image.width, m.image.height);
    println!("\n{}: green / blue over the reference's, bands from the top (60° up) to the horizon", m.name);
    for band in 0..6 {
        let mut row = String::new();
        for col in 0..4 {
            let (mut a, mut b) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
            for y in band * h / 6..(band + 1) * h / 6 {
                for x in col * w / 4..(col + 1) * w / 4 {
                    a += m.image.pixels[y * w + x];
                    b += reference.pixels[y * w + x];
                }
            }
            row += &format!(" {:.3} / {:.3} |", a.y / b.y, a.z / b.z);
        }
        println!("|{row}");
    }
    println!();
}

fn main() {
    let args = Args::parse();
    let scene = sky(args.width, args.height);

    let reference = airlight_bevy::headless::reference(&scene);
    // Beside it, single scattering alone: how much of the sky the multiple-scattering term is,
    // against which a difference between two renderers' terms can be judged.
    let mut single = scene.clone();
    single.atmosphere = single.atmosphere.map(|a| airlight_core::atmosphere::Atmosphere { multiple_scattering: false, ..a });
    let single = airlight_bevy::headless::reference(&single);
    let ms = metrics::compare(&single, &reference);
    println!(
        "single scattering alone against the reference (the multiple-scattering term's share): energy {:.2e}, rel. RMSE {:.2e}",
        ms.energy, ms.relative_rmse
    );
    let rows = [
        Row::Bevy,
        Row::BevyAtmosphere(AtmosphereMode::LookupTexture),
        Row::BevyAtmosphere(AtmosphereMode::Raymarched),
        Row::Airlight,
    ];
    let adapter = airlight_gpu::Gpu::new().map(|g| g.adapter_name()).unwrap_or_else(|e| e.to_string());
    println!("{}x{}, {} frames a row, on {adapter}", args.width, args.height, args.frames);
    println!("| path | ms min (median) | x Bevy alone | energy | rel. RMSE | p99 | max | light / the reference's (R / G / B) |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut json = Vec::new();
    let mut base = None;
    for (i, row) in rows.into_iter().enumerate() {
        if args.rows.as_ref().is_some_and(|only| !only.contains(&i)) {
            continue;
        }
        eprintln!("{} ...", row.name());
        let m = measure(&scene, row, args.frames);
        let s = metrics::compare(&m.image, &reference);
        // The ratio of the image's light to the reference's, per channel (a scale error reads
        // here as other than 1 in every channel alike).
        let sum = |img: &HdrImage| img.pixels.iter().fold(glam::DVec3::ZERO, |a, p| a + *p);
        let ratio = sum(&m.image) / sum(&reference).max(glam::DVec3::splat(1e-30));
        if args.bands {
            bands(&m, &reference);
        }
        let base_ms = *base.get_or_insert(m.median_ms);
        println!(
            "| {} | {:.0} ({:.0}) | {:.2} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.3} / {:.3} / {:.3} |",
            m.name,
            m.min_ms,
            m.median_ms,
            m.median_ms / base_ms,
            s.energy,
            s.relative_rmse,
            s.p99,
            s.max,
            ratio.x,
            ratio.y,
            ratio.z
        );
        json.push(serde_json::json!({
            "path": m.name, "ms_min": m.min_ms, "ms_median": m.median_ms,
            "energy": s.energy, "relative_rmse": s.relative_rmse, "p99": s.p99, "max": s.max,
            "light_over_reference": [ratio.x, ratio.y, ratio.z],
        }));
    }
    if let Some(path) = args.json {
        let doc = serde_json::json!({
            "adapter": adapter, "width": args.width, "height": args.height, "frames": args.frames, "rows": json,
        });
        airlight_bevy::headless::write_json(&path, &doc).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}
