//! airlight's plugin beside Bevy's own `VolumetricFog` on the same room (`scenes/room.toml`), at
//! the same size, in the same run: time per frame (wall clock, GPU finished, min and median) and
//! the error of each against airlight's CPU reference of the scene. The surfaces are unlit and
//! emit (as in the plugin's test), so every difference is the medium's.
//!
//! ```text
//! cargo run -p airlight-bevy --example side_by_side -- --frames 5 --per-light --json docs/results/bevy-side-by-side.json
//! ```
//!
//! Rows: Bevy alone (the yardstick: no medium), Bevy's `VolumetricFog` (a ray march of 32, 64
//! and 128 steps through a `FogVolume` box with the room's coefficients, Henyey-Greenstein g,
//! every light `VolumetricLight` with shadow maps on), airlight's `interactive` and `high`
//! presets and its 16-step equiangular ray march.

use airlight_bevy::headless::{Headless, Measured};
use airlight_bevy::{Airlight, Method, Quality};
use airlight_core::image::HdrImage;
use airlight_core::metrics;
use airlight_core::scene::Scene;
use bevy::light::{FogVolume, VolumetricFog, VolumetricLight};
use bevy::prelude::*;
use clap::Parser;

#[derive(Parser)]
struct Args {
    /// Image width and height (pixels).
    #[arg(long, default_value_t = 480)]
    width: u32,
    #[arg(long, default_value_t = 320)]
    height: u32,
    /// Frames timed per row (after the frames steady).
    #[arg(long, default_value_t = 5)]
    frames: usize,
    /// Also each light alone (Bevy's 64-step fog and airlight's interactive preset, each
    /// against the reference of that light alone): which light kinds each gets right.
    #[arg(long)]
    per_light: bool,
    /// Writes the rows as JSON too.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
}

/// What a row draws.
#[derive(Clone, Copy)]
enum Row {
    Bevy,
    BevyFog { steps: u32 },
    Airlight(Quality, Method),
}

impl Row {
    fn name(&self) -> String {
        match self {
            Row::Bevy => "Bevy alone (no medium)".into(),
            Row::BevyFog { steps } => format!("Bevy VolumetricFog, {steps} steps"),
            Row::Airlight(q, Method::Dobashi2002) => format!("airlight {q}"),
            Row::Airlight(_, Method::Raymarch { steps }) => format!("airlight raymarch, {steps} equiangular steps"),
        }
    }
}

fn room(w: u32, h: u32) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/room.toml");
    let mut scene = airlight_core::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (scene.camera.width, scene.camera.height) = (w, h);
    for o in &mut scene.objects {
        o.emission = o.albedo * 0.02;
        o.albedo = glam::DVec3::ZERO;
    }
    scene
}

/// Bevy's fog for `scene`'s medium: a `FogVolume` box over its bounds with σ_a, σ_s and g.
fn bevy_fog(app: &mut App, scene: &Scene, steps: u32) {
    let m = &scene.medium;
    let b = m.bounds.expect("the room's medium is bounded");
    let (sigma_s, sigma_t) = (m.sigma_s().x as f32, m.sigma_t.x as f32);
    let g = match m.phase {
        airlight_core::phase::Phase::HenyeyGreenstein { g } => g as f32,
        _ => 0.0,
    };
    let world = app.world_mut();
    world.spawn((
        FogVolume {
            fog_color: Color::WHITE,
            density_factor: 1.0,
            absorption: sigma_t - sigma_s,
            scattering: sigma_s,
            scattering_asymmetry: g,
            light_tint: Color::WHITE,
            light_intensity: 1.0,
            ..default()
        },
        Transform::from_translation(((b.min + b.max) * 0.5).as_vec3().to_array().into())
            .with_scale((b.max - b.min).as_vec3().to_array().into()),
    ));
    let mut cams = world.query_filtered::<Entity, With<Camera3d>>();
    let cams: Vec<Entity> = cams.iter(world).collect();
    for c in cams {
        world.entity_mut(c).insert(VolumetricFog { ambient_intensity: 0.0, jitter: 0.0, step_count: steps, ..default() });
    }
    let mut lights = world.query_filtered::<Entity, Or<(With<PointLight>, With<SpotLight>, With<DirectionalLight>)>>();
    let lights: Vec<Entity> = lights.iter(world).collect();
    for l in lights {
        let mut e = world.entity_mut(l);
        e.insert(VolumetricLight);
        if let Some(mut p) = e.get_mut::<PointLight>() {
            p.shadow_maps_enabled = true;
        }
        if let Some(mut s) = e.get_mut::<SpotLight>() {
            s.shadow_maps_enabled = true;
        }
        if let Some(mut d) = e.get_mut::<DirectionalLight>() {
            d.shadow_maps_enabled = true;
        }
    }
}

fn measure(scene: &Scene, row: Row, frames: usize) -> Measured {
    let mut app = Headless::new(scene, move |c| {
        match row {
            Row::Airlight(quality, method) => c.insert(Airlight { quality, method }),
            _ => c.remove::<Airlight>(),
        };
    });
    if let Row::BevyFog { steps } = row {
        // The first frame runs Startup, which spawns the camera and the lights the fog needs.
        app.frame();
        bevy_fog(&mut app.app, scene, steps);
    }
    app.measure(row.name(), frames, 900)
}

fn main() {
    let args = Args::parse();
    let scene = room(args.width, args.height);
    let reference = airlight_bevy::headless::reference(&scene);
    let rows = [
        Row::Bevy,
        Row::BevyFog { steps: 32 },
        Row::BevyFog { steps: 64 },
        Row::BevyFog { steps: 128 },
        Row::Airlight(Quality::Interactive, Method::Dobashi2002),
        Row::Airlight(Quality::High, Method::Dobashi2002),
        Row::Airlight(Quality::Interactive, Method::Raymarch { steps: 16 }),
    ];
    let adapter = airlight_gpu::Gpu::new().map(|g| g.adapter_name()).unwrap_or_else(|e| e.to_string());
    println!("{}x{}, {} frames a row, on {adapter}", args.width, args.height, args.frames);
    println!("| path | ms min (median) | x Bevy alone | energy | rel. RMSE | p99 | max |");
    println!("|---|---|---|---|---|---|---|");
    let mut json = Vec::new();
    let mut base = None;
    let mut table = |scene: &Scene, reference: &HdrImage, rows: &[Row], label: &str| {
        for &row in rows {
            eprintln!("{}{label} ...", row.name());
            let m = measure(scene, row, args.frames);
            let s = metrics::compare(&m.image, reference);
            let base_ms = *base.get_or_insert(m.median_ms);
            println!(
                "| {}{label} | {:.0} ({:.0}) | {:.2} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
                m.name,
                m.min_ms,
                m.median_ms,
                m.median_ms / base_ms,
                s.energy,
                s.relative_rmse,
                s.p99,
                s.max
            );
            json.push(serde_json::json!({
                "path": format!("{}{label}", m.name), "ms_min": m.min_ms, "ms_median": m.median_ms,
                "energy": s.energy, "relative_rmse": s.relative_rmse, "p99": s.p99, "max": s.max,
            }));
        }
    };
    table(&scene, &reference, &rows, "");
    if args.per_light {
        for (i, light) in scene.lights.iter().enumerate() {
            let mut alone = scene.clone();
            alone.lights = vec![light.clone()];
            let reference = airlight_bevy::headless::reference(&alone);
            let kind = match light {
                airlight_core::light::Light::Point { .. } => "point",
                airlight_core::light::Light::Spot { .. } => "spot",
                airlight_core::light::Light::Directional { .. } => "directional",
            };
            let rows = [Row::BevyFog { steps: 64 }, Row::Airlight(Quality::Interactive, Method::Dobashi2002)];
            table(&alone, &reference, &rows, &format!(", lights[{i}] ({kind}) alone"));
        }
    }
    if let Some(path) = args.json {
        let doc = serde_json::json!({
            "adapter": adapter, "width": args.width, "height": args.height, "frames": args.frames, "rows": json,
        });
        airlight_bevy::headless::write_json(&path, &doc).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}
