//! The plugin in a headless Bevy app on the test machine's GPU (lavapipe in CI): a bundled scene
//! (`scenes/room.toml`) spawned in Bevy, drawn by Bevy with the plugin into an HDR image, read
//! back and compared with airlight's own render of the same scene: within 1 % per pixel and
//! energy-weighted, with the beams a large part of the frame.

use airlight_bevy::headless::Headless;
use airlight_bevy::{Airlight, Quality};
use airlight_core::image::HdrImage;
use airlight_core::metrics;
use airlight_core::scene::{ObjectShape, Scene};
use bevy::prelude::*;
use std::sync::Mutex;

/// One test at a time: each runs a Bevy app on the device, and the build counters the move
/// test reads are per process.
static DEVICE: Mutex<()> = Mutex::new(());

const W: u32 = 256;
const H: u32 = 160;

/// `image` against `reference`, printed under `what` in both metrics with p99 and max: within
/// 1 % per pixel and energy-weighted.
fn within_one_percent(what: &str, image: &HdrImage, reference: &HdrImage) {
    let s = metrics::compare(image, reference);
    eprintln!("{what}, {W}x{H}: rel. RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e}", s.relative_rmse, s.energy, s.p99, s.max);
    assert!(s.relative_rmse < 1e-2 && s.energy < 1e-2, "{what}: rel. RMSE {:.2e}, energy {:.2e}", s.relative_rmse, s.energy);
}

/// The bundled room at the test's size, every surface of albedo 0 emitting a little (so that
/// Bevy's unlit surfaces are exactly airlight's, and the frame tests the beams, the depth and
/// the attenuation of the surfaces behind them, not Bevy's shading).
fn room() -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/room.toml");
    let mut scene = airlight_core::scene::load(&path).unwrap();
    scene.camera.width = W;
    scene.camera.height = H;
    for o in &mut scene.objects {
        o.emission = o.albedo * 0.02;
        o.albedo = glam::DVec3::ZERO;
    }
    scene
}

/// Whether a GPU is here (a failure where CI requires one).
fn gpu_here() -> bool {
    airlight_gpu::Gpu::for_tests().is_some()
}

/// The plugin's frame of `scene` (`Some(quality)`), or Bevy's alone.
fn bevy_app(scene: &Scene, quality: Option<Quality>) -> Headless {
    Headless::new(scene, move |c| {
        match quality {
            Some(q) => c.insert(Airlight { quality: q, ..default() }),
            None => c.remove::<Airlight>(),
        };
    })
}

/// airlight's own render of `scene` at the interactive preset.
fn airlight_render(scene: &Scene) -> HdrImage {
    let gpu = airlight_gpu::Gpu::new().unwrap();
    let settings = Quality::Interactive.settings();
    let kernel = airlight_gpu::beams::Kernel::Dobashi2002;
    let frame = airlight_gpu::frame::Frame::new(&gpu, scene, &settings, kernel, &Default::default()).unwrap();
    frame.frame();
    frame.image()
}

/// The pillar of the room (the box that reaches the ceiling at x = -1.5..-1.1).
fn pillar(scene: &Scene) -> usize {
    scene
        .objects
        .iter()
        .position(|o| matches!(o.shape, ObjectShape::Box { min, max } if min.x == -1.5 && max.y == 3.2))
        .expect("the room's pillar")
}

#[test]
fn the_plugin_draws_what_airlight_draws() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    if !gpu_here() {
        return;
    }
    let scene = room();
    let own = airlight_render(&scene);
    let with = bevy_app(&scene, Some(Quality::Interactive)).steady(300);
    let without = bevy_app(&scene, None).steady(300);
    let n = own.pixels.len();
    let lit = (0..n).filter(|&i| with.pixels[i].max_element() > 1.5 * without.pixels[i].max_element() + 1e-4).count();
    eprintln!("{lit} of {n} pixels brighter by half with the plugin");
    assert!(lit * 4 > n, "only {lit} of {n} pixels carry the beams");
    within_one_percent("the plugin against airlight's own render", &with, &own);
}

/// A mesh moved in Bevy (the pillar, 0.8 m east) moves its shadows in the beams: the frame
/// matches airlight's own render of the moved room, and the move built no pipeline or table and
/// rendered again only some of the lights' 8 shadow faces (sun 1, spot 1, point light 6).
#[test]
fn a_moved_mesh_moves_its_shadows_and_builds_nothing() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    if !gpu_here() {
        return;
    }
    let scene = room();
    let mut h = bevy_app(&scene, Some(Quality::Interactive));
    let before_image = h.steady(300);
    let i = pillar(&scene);
    let shift = glam::DVec3::new(0.8, 0.0, 0.0);
    let mut moved = scene.clone();
    if let ObjectShape::Box { min, max } = &mut moved.objects[i].shape {
        (*min, *max) = (*min + shift, *max + shift);
    }
    let before = airlight_gpu::stats::builds();
    let world = h.app.world_mut();
    let mut q = world.query::<&mut Transform>();
    let mut pillars: Vec<_> =
        q.iter_mut(world).filter(|t| (t.translation - Vec3::new(-1.3, 1.6, -2.4)).length() < 1e-5).collect();
    assert_eq!(pillars.len(), 1, "one pillar in the Bevy world");
    pillars[0].translation.x += shift.x as f32;
    let after_image = h.steady(300);
    let built = airlight_gpu::stats::builds().since(&before);
    eprintln!("the move: {built:?}");
    assert_eq!((built.pipelines, built.tables), (0, 0), "the move built {built:?}");
    assert!(built.shadow_faces >= 1 && built.shadow_faces < 8, "{} shadow faces rendered", built.shadow_faces);
    assert_ne!(before_image.pixels, after_image.pixels, "the shadows did not move");
    within_one_percent("moved", &after_image, &airlight_render(&moved));
}

/// The sky (`AirlightSky`) over a bundled scene under the Earth's atmosphere (`sky-shafts`: the
/// sun 9° up behind buildings in a ground haze), the sun a Bevy `DirectionalLight` of the
/// scene's sun at the top of the atmosphere: within 1 % of airlight's own render of the file;
/// and again after the sun moved in Bevy, which builds nothing.
#[test]
fn the_sky_and_its_shafts_match_airlight() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    if !gpu_here() {
        return;
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/sky-shafts.toml");
    let mut scene = airlight_core::scene::load(&path).unwrap();
    (scene.camera.width, scene.camera.height) = (W, H);
    for o in &mut scene.objects {
        o.emission = o.albedo * 0.002;
        o.albedo = glam::DVec3::ZERO;
    }
    // Bevy's sun: the top of the atmosphere's (the plugin attenuates it as the file's loader does).
    let sun = scene.sun.clone().unwrap();
    let mut for_bevy = scene.clone();
    for_bevy.lights = vec![for_bevy.lights[0].clone().with_power(sun.irradiance)];
    let own = airlight_render(&scene);
    let mut h = bevy_app(&for_bevy, Some(Quality::Interactive));
    h.app.insert_resource(airlight_bevy::AirlightSky::default());
    let with = h.steady(300);
    let sky_pixels = with.pixels.iter().filter(|p| p.min_element() > 0.0).count();
    assert!(sky_pixels * 2 > with.pixels.len(), "only {sky_pixels} pixels lit");
    within_one_percent("sky-shafts in Bevy against airlight's own render", &with, &own);

    // The sun raised from 9° to 14° in Bevy (its DirectionalLight turned): the sky's parameters
    // rewritten and the sun's one shadow face rendered again, nothing built; the frame matches
    // airlight's own render of the file with that sun.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("elevation_deg = 9.0"), "sky-shafts' sun is 9° up");
    let mut raised = airlight_core::scene::parse(&path, &text.replace("elevation_deg = 9.0", "elevation_deg = 14.0")).unwrap();
    (raised.camera.width, raised.camera.height) = (W, H);
    raised.objects = scene.objects.clone();
    let sun = raised.sun.unwrap();
    let before = airlight_gpu::stats::builds();
    let world = h.app.world_mut();
    let mut q = world.query_filtered::<&mut Transform, With<DirectionalLight>>();
    let mut suns: Vec<_> = q.iter_mut(world).collect();
    assert_eq!(suns.len(), 1, "one sun in the Bevy world");
    let towards = Vec3::new(sun.direction.x as f32, sun.direction.y as f32, sun.direction.z as f32);
    *suns[0] = Transform::default().looking_to(-towards, Vec3::Y);
    let moved = h.steady(300);
    let built = airlight_gpu::stats::builds().since(&before);
    eprintln!("the sun's move: {built:?}");
    assert_eq!((built.pipelines, built.tables, built.sky_columns, built.shadow_faces), (0, 0, 0, 1), "the sun's move built {built:?}");
    assert_ne!(with.pixels, moved.pixels, "the sky did not follow the sun");
    within_one_percent("sky-shafts with the sun raised, in Bevy against airlight's own render", &moved, &airlight_render(&raised));
}
