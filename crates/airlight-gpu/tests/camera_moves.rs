//! State by update frequency. A camera move (`Renderer::set_camera`) rewrites the view's
//! uniforms and builds nothing: no pipeline, scattering table or shadow face (counted by
//! `airlight_gpu::stats`), and the frame it draws is the image of a renderer built for the new
//! view; the sky's (`SkyRenderer::set_camera`) alike. A knob that lives in a uniform
//! (`Renderer::set_settings`: planes, ε, steps) and a light's power (`set_light_power`) build
//! nothing either; another preset builds pipelines but no table or shadow face, and going back
//! to a preset drawn before builds nothing. One test in this file, so that no other test's
//! builds run beside it (the counts are process-wide).

use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::{load, parse, Scene};
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::beams::{Kernel, Renderer, Settings};
use airlight_gpu::sky::{SkyPipeline, SkyRenderer, SkySettings, VIEW_TABLE};
use airlight_gpu::stats::builds;
use airlight_gpu::Gpu;
use glam::{DQuat, DVec3};
use std::path::Path;

/// The camera turned by `angle` (rad) about the vertical through the point it looks at.
fn orbited(cam: &Camera, angle: f64) -> Camera {
    let r = DQuat::from_rotation_y(angle);
    Camera { position: cam.look_at + r * (cam.position - cam.look_at), ..*cam }
}

/// The largest difference of two images, relative to the brightest channel of `b`.
fn largest_difference(a: &HdrImage, b: &HdrImage) -> f64 {
    let peak = b.pixels.iter().map(|p| p.max_element()).fold(0.0, f64::max).max(1e-30);
    a.pixels.iter().zip(&b.pixels).map(|(x, y)| (*x - *y).abs().max_element()).fold(0.0, f64::max) / peak
}

#[test]
fn a_camera_move_builds_nothing_and_draws_the_new_view() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let kernels = [
        ("interactive", Quality::Interactive.settings(), Kernel::Dobashi2002),
        // The paper's sub-plane path (the exact preset's), at a coarser ε: the move's state
        // split is what is tested, and ε = 1e-3 spends ~1 000 samples a pixel (20 s a frame
        // here on lavapipe).
        ("sub-planes, ε 0.02", Settings { epsilon: 0.02, ..Quality::Exact.settings() }, Kernel::Dobashi2002),
        ("raymarch", Settings::default(), Kernel::Raymarch { steps: 32, jitter: false, equiangular: true }),
    ];
    let mut failures = Vec::new();
    // stage: a bounded medium; lamp: an unbounded one, the camera inside the room.
    for name in ["stage", "lamp"] {
        let mut scene = load(&repo.join(format!("scenes/{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        scene.camera.width /= 4;
        scene.camera.height /= 4;
        let moved = orbited(&scene.camera, 0.25);
        let mut at_moved = scene.clone();
        at_moved.camera = moved;
        for (label, settings, kernel) in &kernels {
            let mut r = Renderer::new(&gpu, &scene, settings, *kernel);
            r.frame();
            let first = r.image();
            let before = builds();
            r.set_camera(&moved).unwrap_or_else(|e| panic!("{name} {label}: {e}"));
            r.frame();
            let image = r.image();
            let after = builds();
            let fresh = Renderer::new(&gpu, &at_moved, settings, *kernel);
            fresh.frame();
            let (same, changed) = (largest_difference(&image, &fresh.image()), largest_difference(&first, &image));
            eprintln!(
                "{name} {label}: builds during the move {:?} -> {:?}; against a renderer built for the new view {same:.1e}; against the first view {changed:.2}",
                before, after
            );
            if after != before {
                failures.push(format!("{name} {label}: the move built {before:?} -> {after:?}"));
            }
            if same > 1e-6 {
                failures.push(format!("{name} {label}: {same:e} from a renderer built for the new view"));
            }
            if changed < 1e-2 {
                failures.push(format!("{name} {label}: the image did not change ({changed:e})"));
            }
        }
        // What a move cannot take: another image size.
        let mut r = Renderer::new(&gpu, &scene, &Quality::Interactive.settings(), Kernel::Dobashi2002);
        let bigger = Camera { width: scene.camera.width + 1, ..scene.camera };
        assert!(r.set_camera(&bigger).unwrap_err().contains("size"));
    }
    // A camera far outside an unbounded medium's scene needs a larger table than the one built.
    let mut lamp = load(&repo.join("scenes/lamp.toml")).unwrap();
    (lamp.camera.width, lamp.camera.height) = (16, 12);
    let mut r = Renderer::new(&gpu, &lamp, &Quality::Interactive.settings(), Kernel::Dobashi2002);
    let far = Camera { position: lamp.camera.look_at + DVec3::new(0.0, 0.0, 5e3), ..lamp.camera };
    let e = r.set_camera(&far).unwrap_err();
    assert!(e.contains("table"), "{e}");

    // The sky: a turn keeps its table of view directions, a climb integrates it again; neither
    // builds a pipeline, and both draw what a renderer built for the new view draws. The
    // per-pixel path alike.
    let mut sunset = load(&repo.join("scenes/sunset.toml")).unwrap();
    (sunset.camera.width, sunset.camera.height) = (60, 40);
    let turned = Camera { look_at: sunset.camera.look_at + DVec3::new(30.0, 10.0, 0.0), ..sunset.camera };
    let climbed = Camera { position: turned.position + DVec3::new(0.0, 1500.0, 0.0), ..turned };
    for (label, view_table) in [("view table", Some(VIEW_TABLE)), ("per pixel", None)] {
        let s = SkySettings { view_table, ..Default::default() };
        sky_moves(
            &gpu,
            &format!("sky {label}"),
            &sunset,
            &s,
            &[("turned", turned), ("climbed", climbed)],
            &mut failures,
        );
    }
    // From space: the nodes and the list of integrating pixels are of each frame; a turn and a
    // move (staying above the air) build nothing and draw what a new renderer draws.
    let mut space = load(&repo.join("scenes/earth-from-space.toml")).unwrap();
    (space.camera.width, space.camera.height) = (96, 64);
    let turned = Camera { look_at: space.camera.look_at + DVec3::new(2.0e6, 0.0, 0.5e6), ..space.camera };
    let moved = Camera { position: turned.position + DVec3::new(1.0e6, -2.0e6, 0.0), ..turned };
    assert!(SkyRenderer::new(&gpu, &space, &SkySettings::default(), SkyPipeline::Fused).unwrap().has_space_nodes());
    let steps = [("turned", turned), ("moved", moved)];
    sky_moves(&gpu, "sky from space", &space, &SkySettings::default(), &steps, &mut failures);
    let on_pixels = SkySettings { space_table: None, ..Default::default() };
    sky_moves(&gpu, "sky from space, nodes on the pixels", &space, &on_pixels, &steps, &mut failures);
    space_table_moves(&gpu, &space, turned, moved, &mut failures);
    knob_changes(&gpu, &repo, &mut failures);
    sun_moves(&gpu, &repo, &mut failures);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// `file`'s scene with its `[sun]` at `elevation` and `azimuth` (degrees), validated again (so
/// that a sun-shaft scene's directional light follows), at a quarter of its size.
fn with_sun(repo: &Path, file: &str, elevation: f64, azimuth: f64) -> Scene {
    let path = repo.join(file);
    let mut table: toml::Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let sun = table.get_mut("sun").and_then(|s| s.as_table_mut()).expect("a [sun]");
    sun.insert("elevation_deg".into(), elevation.into());
    sun.insert("azimuth_deg".into(), azimuth.into());
    let mut scene = parse(&path, &toml::to_string(&table).unwrap()).unwrap_or_else(|e| panic!("{e}"));
    (scene.camera.width, scene.camera.height) = (scene.camera.width / 4, scene.camera.height / 4);
    scene
}

/// A moved sun (issue 29: dragging the sun rebuilds only what depends on it). The sky alone
/// (`SkyRenderer::set_sun`) and sun shafts (`Frame::set_lights` with the scene of the new sun:
/// the sky's sun and the directional light under it) build no pipeline, scattering table or
/// column table; the shafts render the sun's one shadow face again; the sky's table of view
/// directions is integrated with the next frame at an eighth of its texels (a dragged sun's:
/// close to a frame built for the new sun), and in full with the frame after, which is then
/// that frame.
fn sun_moves(gpu: &Gpu, repo: &Path, failures: &mut Vec<String>) {
    use airlight_gpu::frame::Frame;
    use airlight_gpu::stats::sky_view_tables;
    for (file, (e0, a0), (e1, a1)) in
        [("scenes/sunset.toml", (2.0, 0.0), (12.0, 25.0)), ("scenes/sky-shafts.toml", (9.0, 8.0), (14.0, -6.0))]
    {
        let (from, to) = (with_sun(repo, file, e0, a0), with_sun(repo, file, e1, a1));
        let settings = Quality::Interactive.settings();
        let mut frame = Frame::new(gpu, &from, &settings, Kernel::Dobashi2002, &SkySettings::default()).unwrap();
        frame.frame();
        let first = frame.image();
        let (before, tables_before) = (builds(), sky_view_tables());
        let drawn = frame.set_lights(&to).unwrap_or_else(|e| panic!("{file}: {e}"));
        // The frame after the move (a dragged sun's: an eighth of the table's texels), then a
        // still one (the full table again).
        frame.frame();
        let dragged = frame.image();
        frame.frame();
        let image = frame.image();
        let (built, tables) = (builds().since(&before), sky_view_tables() - tables_before);
        let fresh = Frame::new(gpu, &to, &settings, Kernel::Dobashi2002, &SkySettings::default()).unwrap();
        fresh.frame();
        let fresh = fresh.image();
        let (same, changed) = (largest_difference(&image, &fresh), largest_difference(&first, &image));
        let drag = airlight_core::metrics::compare(&dragged, &fresh);
        eprintln!(
            "{file}: the sun moved from ({e0}°, {a0}°) to ({e1}°, {a1}°): built {built:?}, shadow faces drawn {drawn:?}, \
             view tables integrated {tables}; the dragged frame against a frame built for the new sun: energy {:.2e}, \
             rel. RMSE {:.2e}, max {:.2e}; the still frame {same:.1e}; changed {changed:.2}",
            drag.energy, drag.relative_rmse, drag.max
        );
        let faces = if to.lights.is_empty() { 0 } else { 1 };
        if (built.pipelines, built.tables, built.sky_columns, built.shadow_faces, tables) != (0, 0, 0, faces, 2) {
            failures.push(format!("{file}: the sun's move built {built:?} and {tables} view tables"));
        }
        // The small table's frame: within the sky's 1 % budget (docs/results.md: 4.9e-4
        // energy-weighted at sunset), and not the full table's.
        if !(drag.energy < 3e-3 && drag.relative_rmse < 1e-2 && drag.max > 0.0) {
            failures.push(format!("{file}: the dragged frame against the new sun's {drag:?}"));
        }
        if same > 1e-6 {
            failures.push(format!("{file}: {same:e} from a frame built for the new sun"));
        }
        if changed < 1e-2 {
            failures.push(format!("{file}: the image did not change with the sun ({changed:e})"));
        }
    }
    // The sun turned about the camera's zenith (its elevation there kept): the table of view
    // directions, counted from the sun's azimuth, is kept, and the frame is still a new sun's.
    let scene = with_sun(repo, "scenes/sunset.toml", 2.0, 0.0);
    let mut sky = SkyRenderer::new(gpu, &scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
    sky.frame();
    let first = sky.image();
    let atm = scene.atmosphere.unwrap();
    let up = (scene.camera.position - atm.center()).normalize();
    let sun = scene.sun.unwrap();
    let turned = airlight_core::atmosphere::Sun { direction: DQuat::from_axis_angle(up, 0.4) * sun.direction, ..sun };
    let (before, tables_before) = (builds(), sky_view_tables());
    sky.set_sun(&turned).unwrap();
    sky.frame();
    let image = sky.image();
    let (built, tables) = (builds().since(&before), sky_view_tables() - tables_before);
    let fresh = SkyRenderer::new(gpu, &airlight_core::scene::Scene { sun: Some(turned), ..scene.clone() }, &SkySettings::default(), SkyPipeline::Fused).unwrap();
    fresh.frame();
    let (same, changed) = (largest_difference(&image, &fresh.image()), largest_difference(&first, &image));
    eprintln!(
        "sunset: the sun turned 0.4 rad about the camera's zenith: built {built:?}, view tables integrated {tables}; \
         against a renderer built for it {same:.1e}; changed {changed:.2}"
    );
    if (built.pipelines, built.sky_columns, tables) != (0, 0, 0) || same > 1e-5 || changed < 1e-2 {
        failures.push(format!("sunset, the sun turned: built {built:?}, {tables} view tables, {same:e} from a fresh renderer, changed {changed}"));
    }
}

/// From space, the table of rays (issue 29): integrated with the first frame, kept while the
/// camera only turns or the sun only turns about the camera's zenith, integrated again with the
/// next frame after the camera moved; after the sun moved otherwise, a dragged sun's table (half
/// the azimuths and half the rows, three quarters of the spheres, tests four times looser) with
/// the next frame (close to a frame built for
/// the new sun: within 3e-3 energy-weighted and 1e-2 per pixel) and the full table with the
/// frame after it; nothing built, and each still frame what a renderer built for the
/// new view and sun draws.
fn space_table_moves(gpu: &Gpu, scene: &Scene, turned: Camera, moved: Camera, failures: &mut Vec<String>) {
    use airlight_core::atmosphere::Sun;
    use airlight_gpu::stats::sky_space_tables;
    let atm = scene.atmosphere.unwrap();
    let sun = scene.sun.unwrap();
    let up = (moved.position - atm.center()).normalize();
    let about_zenith = Sun { direction: DQuat::from_axis_angle(up, 0.5) * sun.direction, ..sun };
    let risen = Sun { direction: Sun::direction_from(35.0, 60.0), ..sun };
    let tables_before = sky_space_tables();
    let mut r = SkyRenderer::new(gpu, scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
    assert!(r.has_space_table());
    r.frame();
    let mut at = scene.clone();
    let mut previous = r.image();
    // (what moves, the camera, the sun, the tables its frame integrates)
    let steps = [
        ("a still frame", scene.camera, sun, 0),
        ("the camera turned", turned, sun, 0),
        ("the camera moved", moved, sun, 1),
        ("the sun turned about the camera's zenith", moved, about_zenith, 0),
        ("the sun risen", moved, risen, 2),
    ];
    let mut counts = vec![sky_space_tables() - tables_before];
    for (step, cam, new_sun, tables) in steps {
        let (before, tables_before) = (builds(), sky_space_tables());
        r.set_camera(&cam).unwrap();
        r.set_sun(&new_sun).unwrap();
        r.frame();
        let first = r.image();
        let dragged = r.is_dragged();
        // The frame after it, still.
        r.frame();
        let image = r.image();
        // Only a sun moved otherwise than about the zenith leaves a dragged sun's table, and
        // only until the still frame.
        if dragged != (step == "the sun risen") || r.is_dragged() {
            failures.push(format!("space table, {step}: is_dragged {dragged} after the move, {} after", r.is_dragged()));
        }
        let (built, integrated) = (builds().since(&before), sky_space_tables() - tables_before);
        counts.push(integrated);
        (at.camera, at.sun) = (cam, Some(new_sun));
        let fresh = SkyRenderer::new(gpu, &at, &SkySettings::default(), SkyPipeline::Fused).unwrap();
        fresh.frame();
        let fresh = fresh.image();
        let (same, changed) = (largest_difference(&image, &fresh), largest_difference(&previous, &image));
        let drag = airlight_core::metrics::compare(&first, &fresh);
        eprintln!("space table, {step}: the move's frame against a fresh renderer: energy {:.2e}, rel. RMSE {:.2e}", drag.energy, drag.relative_rmse);
        if !(drag.energy < 3e-3 && drag.relative_rmse < 1e-2) {
            failures.push(format!("space table, {step}: the move's frame against the new view's {drag:?}"));
        }
        eprintln!("space table, {step}: tables integrated {integrated}, built {built:?}; against a fresh renderer {same:.1e}; changed {changed:.2}");
        if integrated != tables || built.pipelines != 0 || built.sky_columns != 0 {
            failures.push(format!("space table, {step}: {integrated} tables (expected {tables}), built {built:?}"));
        }
        // The same table, up to f32 rounding of its rays' directions (about 1e-7 rad): at the
        // limb the radiance goes from nothing to its peak within a few mrad, so such rounding
        // reads up to some 1e-4 of the peak there (7.8e-5 for the sun turned about the zenith,
        // whose table's axes are new vectors); 0 where nothing was rotated.
        if same > 1e-3 {
            failures.push(format!("space table, {step}: {same:e} from a renderer built for it"));
        }
        if step != "a still frame" && changed < 1e-2 {
            failures.push(format!("space table, {step}: the image did not change ({changed:e})"));
        }
        previous = image;
    }
    if counts[0] != 1 {
        failures.push(format!("space table: the first frame integrated {} tables", counts[0]));
    }
}

/// The sky of `scene` moved through `steps` in place: each move builds nothing, changes the image
/// and draws what a renderer built for the new view draws.
fn sky_moves(
    gpu: &Gpu,
    label: &str,
    scene: &Scene,
    s: &SkySettings,
    steps: &[(&str, Camera)],
    failures: &mut Vec<String>,
) {
    let mut r = SkyRenderer::new(gpu, scene, s, SkyPipeline::Fused).unwrap();
    r.frame();
    let mut previous = r.image();
    for (step, cam) in steps {
        let before = builds();
        r.set_camera(cam).unwrap_or_else(|e| panic!("{label} {step}: {e}"));
        r.frame();
        let image = r.image();
        let after = builds();
        let mut at = scene.clone();
        at.camera = *cam;
        let fresh = SkyRenderer::new(gpu, &at, s, SkyPipeline::Fused).unwrap();
        fresh.frame();
        let (same, changed) = (largest_difference(&image, &fresh.image()), largest_difference(&previous, &image));
        eprintln!(
            "{label} {step}: builds {before:?} -> {after:?}; against a fresh renderer {same:.1e}; changed {changed:.2}"
        );
        if after != before {
            failures.push(format!("{label} {step}: the move built {before:?} -> {after:?}"));
        }
        if same > 1e-6 {
            failures.push(format!("{label} {step}: {same:e} from a renderer built for the new view"));
        }
        if changed < 1e-3 {
            failures.push(format!("{label} {step}: the image did not change ({changed:e})"));
        }
        previous = image;
    }
}

/// What a settings change builds, and that the frame after it is the image of a renderer built
/// with the new settings.
fn knob_changes(gpu: &Gpu, repo: &Path, failures: &mut Vec<String>) {
    let mut stage = load(&repo.join("scenes/stage.toml")).unwrap();
    stage.camera.width /= 4;
    stage.camera.height /= 4;
    let sub_planes = |planes, epsilon| Settings { planes, epsilon, ..Quality::Exact.settings() };
    let marched = |steps| Kernel::Raymarch { steps, jitter: false, equiangular: true };
    let d2002 = Kernel::Dobashi2002;
    // (what, from, to, whether pipelines may be built)
    let changes = [
        ("planes and ε", (sub_planes(32, 0.02), d2002), (sub_planes(20, 0.05), d2002), false),
        ("raymarch steps", (Settings::default(), marched(32)), (Settings::default(), marched(12)), false),
        ("interactive to high", (Quality::Interactive.settings(), d2002), (Quality::High.settings(), d2002), true),
        ("a method", (Quality::Interactive.settings(), d2002), (Settings::default(), marched(16)), true),
    ];
    for (what, (s0, k0), (s1, k1), compiles) in changes {
        let mut r = Renderer::new(gpu, &stage, &s0, k0);
        r.frame();
        let first = r.image();
        let before = builds();
        r.set_settings(&s1, k1).unwrap_or_else(|e| panic!("{what}: {e}"));
        r.frame();
        let image = r.image();
        let after = builds();
        let fresh = Renderer::new(gpu, &stage, &s1, k1);
        fresh.frame();
        let same = largest_difference(&image, &fresh.image());
        // And back: the passes drawn before are taken back, nothing is built.
        let before_back = builds();
        r.set_settings(&s0, k0).unwrap_or_else(|e| panic!("{what}, back: {e}"));
        r.frame();
        let back = largest_difference(&r.image(), &first);
        let after_back = builds();
        eprintln!(
            "settings, {what}: builds {before:?} -> {after:?}; against a renderer built with them {same:.1e}; \
             back {before_back:?} -> {after_back:?}, against the first image {back:.1e}"
        );
        let built = (
            after.pipelines - before.pipelines,
            after.tables - before.tables,
            after.shadow_faces - before.shadow_faces,
        );
        if built.1 + built.2 > 0 || (!compiles && built.0 > 0) || (compiles && built.0 == 0) {
            failures.push(format!("settings, {what}: built {built:?} (pipelines, tables, faces)"));
        }
        if after_back != before_back {
            failures.push(format!("settings, {what}: going back built {before_back:?} -> {after_back:?}"));
        }
        if same > 1e-6 || back > 1e-6 {
            failures.push(format!("settings, {what}: {same:e} from a fresh renderer, {back:e} from the first image"));
        }
    }
    // A light's power: rewritten in place; anything more about a light is refused.
    let mut r = Renderer::new(gpu, &stage, &Quality::Interactive.settings(), d2002);
    let mut brighter = stage.clone();
    for l in &mut brighter.lights {
        *l = l.clone().with_power(l.power() * 2.5);
    }
    let before = builds();
    r.set_light_power(&brighter.lights).unwrap_or_else(|e| panic!("light power: {e}"));
    r.frame();
    let image = r.image();
    let after = builds();
    let fresh = Renderer::new(gpu, &brighter, &Quality::Interactive.settings(), d2002);
    fresh.frame();
    let same = largest_difference(&image, &fresh.image());
    eprintln!("light power x2.5: builds {before:?} -> {after:?}; against a renderer built for it {same:.1e}");
    if after != before || same > 1e-6 {
        failures.push(format!("light power: built {before:?} -> {after:?}, {same:e} from a fresh renderer"));
    }
    let mut moved = brighter.lights.clone();
    if let airlight_core::light::Light::Spot { position, .. } = &mut moved[0] {
        *position += DVec3::X;
    }
    let e = r.set_light_power(&moved).unwrap_err();
    assert!(e.contains("lights[0]"), "{e}");

    // A light moved and its cone widened (inside the medium's box): its one shadow face (fitted
    // to the cone) is rendered again, no other, and the table over its new reach; no pipeline.
    let mut dragged = brighter.clone();
    if let airlight_core::light::Light::Spot { position, cone, .. } = &mut dragged.lights[0] {
        *position += DVec3::new(0.4, -0.3, 0.2);
        *cone *= 1.2;
    }
    let before = builds();
    let (faces, rebuilt) = r.set_lights(&dragged).unwrap_or_else(|e| panic!("a light moved: {e}"));
    r.frame();
    let image = r.image();
    let after = builds();
    let fresh = Renderer::new(gpu, &dragged, &Quality::Interactive.settings(), d2002);
    fresh.frame();
    let same = largest_difference(&image, &fresh.image());
    eprintln!(
        "a light moved: {faces} shadow faces rendered, table built again: {rebuilt}; builds {before:?} -> {after:?}; \
         against a renderer built for it {same:.1e}"
    );
    if faces != 1 || after.pipelines != before.pipelines || after.shadow_faces - before.shadow_faces != 1 {
        failures.push(format!("a light moved: {faces} faces, builds {before:?} -> {after:?}"));
    }
    if after.tables - before.tables != u64::from(rebuilt) || same > 1e-6 {
        failures.push(format!("a light moved: tables {before:?} -> {after:?}, {same:e} from a fresh renderer"));
    }
    // An unbounded medium's table reaches from the light: moving the lamp's light builds it again
    // (the same pass, into the same buffer).
    let mut lamp = load(&repo.join("scenes/lamp.toml")).unwrap();
    (lamp.camera.width, lamp.camera.height) = (lamp.camera.width / 4, lamp.camera.height / 4);
    let mut r2 = Renderer::new(gpu, &lamp, &Quality::Interactive.settings(), d2002);
    let mut lowered = lamp.clone();
    if let airlight_core::light::Light::Point { position, .. } = &mut lowered.lights[0] {
        *position += DVec3::new(0.1, -0.3, 0.0);
    }
    let before = builds();
    let (faces, rebuilt) = r2.set_lights(&lowered).unwrap_or_else(|e| panic!("the lamp moved: {e}"));
    r2.frame();
    let after = builds();
    let fresh = Renderer::new(gpu, &lowered, &Quality::Interactive.settings(), d2002);
    fresh.frame();
    let same = largest_difference(&r2.image(), &fresh.image());
    eprintln!("the lamp's light moved: {faces} faces, table built again: {rebuilt}; builds {before:?} -> {after:?}; against a fresh renderer {same:.1e}");
    if !rebuilt || after.tables != before.tables + 1 || after.pipelines != before.pipelines || same > 1e-6 {
        failures.push(format!("the lamp moved: rebuilt {rebuilt}, builds {before:?} -> {after:?}, {same:e}"));
    }
    // Out of the scene's extent: refused, nothing changed.
    let mut far = dragged.clone();
    if let airlight_core::light::Light::Spot { position, .. } = &mut far.lights[0] {
        *position += DVec3::new(0.0, 50.0, 0.0);
    }
    let e = r.set_lights(&far).unwrap_err();
    assert!(e.contains("extent"), "{e}");
    let e = r.set_settings(&Settings { shadow_resolution: 512, ..Quality::Interactive.settings() }, d2002).unwrap_err();
    assert!(e.contains("shadow resolution"), "{e}");
}
