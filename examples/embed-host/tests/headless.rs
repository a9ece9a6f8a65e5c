//! The example host, headless: its frame against airlight's own render of the same scene, the
//! sky layer against the sky's render, errors as values, camera moves that build nothing, and
//! the host's geometry handed in as the shadows' occluders.

use airlight_core::image::HdrImage;
use airlight_core::metrics;
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::beams::Kernel;
use airlight_gpu::embed::{EmbedError, Embedded, HostCamera, HostDepth, Options};
use airlight_gpu::frame::Frame;
use airlight_gpu::{wgpu, Gpu};
use embed_host::{beams_scene, demo_boxes, demo_camera, sky_scene, Host, COLOR_FORMAT};
use std::sync::Mutex;

/// One test at a time on the device (the build counters are per process).
static DEVICE: Mutex<()> = Mutex::new(());

const W: u32 = 160;
const H: u32 = 100;

/// The host's device, or None with a printed reason (a failure where CI requires a GPU).
fn host() -> Option<(Gpu, wgpu::Adapter)> {
    match embed_host::host_device(None) {
        Ok((adapter, device, queue)) => Some((Gpu::from_host(&adapter, &device, &queue), adapter)),
        Err(e) if std::env::var("AIRLIGHT_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("AIRLIGHT_REQUIRE_GPU=1 but {e}")
        }
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

/// airlight's own render of `scene` (what `airlight render --quality q` draws).
fn airlight_render(gpu: &Gpu, scene: &airlight_core::scene::Scene, q: Quality) -> HdrImage {
    let frame = Frame::new(gpu, scene, &q.settings(), Kernel::Dobashi2002, &Default::default()).unwrap();
    frame.frame();
    frame.image()
}

/// The example host's frame seen by `camera` (drawn in its depth convention) with `layers`.
fn host_frame(gpu: &Gpu, camera: &HostCamera, layers: &[&Embedded]) -> HdrImage {
    let host = Host::with_depth(&gpu.device, &demo_boxes(), camera.camera.width, camera.camera.height, camera.depth);
    host.frame(&gpu.queue, camera, layers).unwrap();
    host.read_color(gpu)
}

#[test]
fn host_frame_with_beams_matches_airlight_render() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, _)) = host() else { return };
    let camera = demo_camera(W, H, 0.35);
    let scene = beams_scene(&demo_boxes(), &camera);
    for q in [Quality::Interactive, Quality::High, Quality::Exact] {
        let options = Options { quality: q, ..Options::new(COLOR_FORMAT) };
        let beams = Embedded::new(&gpu, &scene, &camera, &options).unwrap();
        let embedded = host_frame(&gpu, &camera, &[&beams]);
        let own = airlight_render(&gpu, &scene, q);
        let s = metrics::compare(&embedded, &own);
        let energy = s.energy;
        eprintln!("{q}: rel. RMSE {:.2e}, energy {energy:.2e}, p99 {:.2e}, max {:.2e}", s.relative_rmse, s.p99, s.max);
        // The beams themselves: a column of light over a good part of the frame, not a
        // pass-through of the host's image.
        let no_beams = host_frame(&gpu, &camera, &[]);
        let lit = (0..own.pixels.len())
            .filter(|&i| embedded.pixels[i].max_element() > 1.5 * no_beams.pixels[i].max_element())
            .count();
        assert!(lit * 20 > own.pixels.len(), "only {lit} pixels brighter by half than the host's own");
        assert!(s.relative_rmse < 1e-2 && energy < 1e-2, "{q}: rel. RMSE {:.2e}, energy {energy:.2e}", s.relative_rmse);
    }
}

#[test]
fn sky_layer_fills_only_the_background() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, _)) = host() else { return };
    let camera = demo_camera(W, H, 0.35);
    let sky = Embedded::new(&gpu, &sky_scene(&camera), &camera, &Options::new(COLOR_FORMAT)).unwrap();
    let with_sky = host_frame(&gpu, &camera, &[&sky]);
    let bare = host_frame(&gpu, &camera, &[]);
    let own = airlight_render(&gpu, &sky_scene(&camera), Quality::Interactive);
    let clear = glam::DVec3::from_array(embed_host::CLEAR.map(f64::from));
    let (mut background, mut geometry) = (0, 0);
    for i in 0..bare.pixels.len() {
        if (bare.pixels[i] - clear).abs().max_element() < 1e-9 {
            background += 1;
            let (a, b) = (with_sky.pixels[i], own.pixels[i]);
            assert!(
                (a - b).abs().max_element() <= 1e-6 * b.max_element().max(1e-3),
                "pixel {i}: {a} against the sky's {b}"
            );
        } else {
            geometry += 1;
            assert_eq!(with_sky.pixels[i], bare.pixels[i], "pixel {i}: the host's geometry changed");
        }
    }
    assert!(background > 1000 && geometry > 1000, "{background} background, {geometry} geometry pixels");
}

/// A reversed-Z host (1 at the near plane, cleared to 0, `Greater`), with a finite or an
/// infinite far plane, gets the standard host's frame: the same beams over the same geometry
/// under the same sky. Told the wrong convention, the frame is wrong (so the check can fail).
#[test]
fn reversed_depth_hosts_get_the_same_frame() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, _)) = host() else { return };
    let standard = demo_camera(W, H, 0.35);
    let scene = beams_scene(&demo_boxes(), &standard);
    let options = Options::new(COLOR_FORMAT);
    // The host draws in `drawn`'s convention; airlight is told `told`.
    let frame = |drawn: HostDepth, told: HostDepth| {
        let camera = HostCamera { depth: drawn, ..standard };
        let told = HostCamera { depth: told, ..standard };
        let beams = Embedded::new(&gpu, &scene, &told, &options).unwrap();
        let sky = Embedded::new(&gpu, &sky_scene(&standard), &told, &options).unwrap();
        host_frame(&gpu, &camera, &[&sky, &beams])
    };
    let reference = frame(HostDepth::Standard, HostDepth::Standard);
    for depth in [HostDepth::Reversed, HostDepth::ReversedInfinite] {
        let s = metrics::compare(&frame(depth, depth), &reference);
        eprintln!(
            "{depth:?} against the standard host: rel. RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e}",
            s.relative_rmse, s.energy, s.p99, s.max
        );
        assert!(s.relative_rmse < 1e-4 && s.energy < 1e-4 && s.max < 1e-3, "{depth:?}: {s:?}");
    }
    let wrong = metrics::compare(&frame(HostDepth::Reversed, HostDepth::Standard), &reference);
    eprintln!(
        "a reversed host taken for a standard one: rel. RMSE {:.2e}, energy {:.2e}",
        wrong.relative_rmse, wrong.energy
    );
    assert!(wrong.relative_rmse > 1e-2, "{wrong:?}");
}

#[test]
fn errors_are_values() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, adapter)) = host() else { return };
    let camera = demo_camera(W, H, 0.35);
    let scene = beams_scene(&demo_boxes(), &camera);
    let options = Options::new(COLOR_FORMAT);

    // Images of the wrong size: an error, nothing recorded.
    let beams = Embedded::new(&gpu, &scene, &camera, &options).unwrap();
    let small = Host::new(&gpu.device, &demo_boxes(), W / 2, H);
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    match beams.encode(&mut enc, &small.images()) {
        Err(EmbedError::Image(m)) => assert!(m.contains("80x100") && m.contains("160x100"), "{m}"),
        other => panic!("{:?}", other.err()),
    }

    // Nothing to draw; a camera that is no perspective.
    let mut empty = scene.clone();
    empty.lights.clear();
    assert!(matches!(Embedded::new(&gpu, &empty, &camera, &options), Err(EmbedError::Scene(_))));
    let mut bad = camera;
    bad.near = 0.0;
    assert!(matches!(Embedded::new(&gpu, &scene, &bad, &options), Err(EmbedError::Scene(_))));
    // An infinite far plane: only in the reversed-infinite convention, which ignores it.
    let infinite = HostCamera { far: f32::INFINITY, ..camera };
    assert!(matches!(Embedded::new(&gpu, &scene, &infinite, &options), Err(EmbedError::Scene(_))));
    let infinite = HostCamera { depth: HostDepth::ReversedInfinite, ..infinite };
    assert!(Embedded::new(&gpu, &scene, &infinite, &options).is_ok());

    // A target format that is not the one the embedding was built for.
    let other = Options::new(wgpu::TextureFormat::Rgba16Float);
    let wrong = Embedded::new(&gpu, &scene, &camera, &other).unwrap();
    let host = Host::new(&gpu.device, &demo_boxes(), W, H);
    assert!(matches!(wrong.encode(&mut enc, &host.images()), Err(EmbedError::Image(_))));

    // A device with wgpu's default limits has too few storage buffers per stage.
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default())).unwrap();
    let small_device = Gpu::from_host(&adapter, &device, &queue);
    match Embedded::new(&small_device, &scene, &camera, &options) {
        Err(EmbedError::Device(m)) => assert!(m.contains("max_storage_buffers_per_shader_stage"), "{m}"),
        other => panic!("{:?}", other.err()),
    }
}

#[test]
fn camera_moves_build_nothing() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, _)) = host() else { return };
    let camera = demo_camera(W, H, 0.35);
    let options = Options::new(COLOR_FORMAT);
    let mut beams = Embedded::new(&gpu, &beams_scene(&demo_boxes(), &camera), &camera, &options).unwrap();
    let mut sky = Embedded::new(&gpu, &sky_scene(&camera), &camera, &options).unwrap();
    let host = Host::new(&gpu.device, &demo_boxes(), W, H);
    host.frame(&gpu.queue, &camera, &[&sky, &beams]).unwrap();
    let before = airlight_gpu::stats::builds();
    let moved = demo_camera(W, H, 1.2);
    beams.set_camera(&moved).unwrap();
    sky.set_camera(&moved).unwrap();
    host.frame(&gpu.queue, &moved, &[&sky, &beams]).unwrap();
    let after = airlight_gpu::stats::builds();
    assert_eq!(
        (after.pipelines, after.tables, after.shadow_faces),
        (before.pipelines, before.tables, before.shadow_faces),
        "a camera move built something"
    );
    // And the moved frame is the frame of a renderer built for the new view.
    let moved_image = host.read_color(&gpu);
    let fresh_beams = Embedded::new(&gpu, &beams_scene(&demo_boxes(), &moved), &moved, &options).unwrap();
    let fresh_sky = Embedded::new(&gpu, &sky_scene(&moved), &moved, &options).unwrap();
    let fresh = host_frame(&gpu, &moved, &[&fresh_sky, &fresh_beams]);
    assert_eq!(moved_image.pixels, fresh.pixels);

    // Another preset and back: pipelines once, no table or shadow face, and going back builds
    // nothing and draws the same frame.
    let before = airlight_gpu::stats::builds();
    beams.set_quality(airlight_gpu::beams::quality::Quality::High).unwrap();
    host.frame(&gpu.queue, &moved, &[&sky, &beams]).unwrap();
    let high = airlight_gpu::stats::builds();
    assert!(
        high.pipelines > before.pipelines && (high.tables, high.shadow_faces) == (before.tables, before.shadow_faces)
    );
    beams.set_quality(airlight_gpu::beams::quality::Quality::Interactive).unwrap();
    host.frame(&gpu.queue, &moved, &[&sky, &beams]).unwrap();
    assert_eq!(airlight_gpu::stats::builds(), high, "going back built something");
    assert_eq!(host.read_color(&gpu).pixels, moved_image.pixels);

    // A light moved: its shadow faces rendered again, no pipeline; the frame of a renderer
    // built with it.
    let mut lit = beams_scene(&demo_boxes(), &moved);
    for l in &mut lit.lights {
        if let airlight_core::light::Light::Spot { position, .. }
        | airlight_core::light::Light::Point { position, .. } = l
        {
            *position += glam::DVec3::new(0.05, -0.05, 0.0);
        }
    }
    let before = airlight_gpu::stats::builds();
    beams.set_lights(&lit.lights).unwrap();
    host.frame(&gpu.queue, &moved, &[&sky, &beams]).unwrap();
    let after = airlight_gpu::stats::builds();
    assert_eq!(after.pipelines, before.pipelines, "a light move built a pipeline");
    assert!(after.shadow_faces > before.shadow_faces, "the moved light's faces were rendered again");
    let lit_image = host.read_color(&gpu);
    let fresh_beams = Embedded::new(&gpu, &lit, &moved, &options).unwrap();
    assert_eq!(lit_image.pixels, host_frame(&gpu, &moved, &[&fresh_sky, &fresh_beams]).pixels);
}

#[test]
fn host_geometry_handed_in_casts_shadows() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, _)) = host() else { return };
    let camera = demo_camera(W, H, 0.35);
    let options = Options::new(COLOR_FORMAT);
    let with = beams_scene(&demo_boxes(), &camera);
    let mut bare = with.clone();
    bare.objects.clear();
    // Without objects the beams pass through the host's pillar; handed in, it shadows them.
    let mut beams = Embedded::new(&gpu, &bare, &camera, &options).unwrap();
    let unshadowed = host_frame(&gpu, &camera, &[&beams]);
    beams.set_objects(&with.objects).unwrap();
    let shadowed = host_frame(&gpu, &camera, &[&beams]);
    let fresh = Embedded::new(&gpu, &with, &camera, &options).unwrap();
    assert_eq!(shadowed.pixels, host_frame(&gpu, &camera, &[&fresh]).pixels, "set_objects is not a fresh build");
    let n = shadowed.pixels.len();
    let darker =
        (0..n).filter(|&i| shadowed.pixels[i].element_sum() < 0.95 * unshadowed.pixels[i].element_sum()).count();
    // Occluders only take light away: no pixel brighter (beyond the quadrature's own 1e-2).
    let brightest = (0..n)
        .map(|i| shadowed.pixels[i].element_sum() / unshadowed.pixels[i].element_sum().max(1e-12))
        .fold(0.0, f64::max);
    eprintln!(
        "{darker} of {n} pixels darker by 5 % with the host's geometry as occluders; at most {brightest:.4}x as bright"
    );
    // The pillar's shadow in the spot's cone: some 2 % of this frame.
    assert!(darker * 100 > n, "only {darker} of {n} pixels in the objects' shadows");
    assert!(brightest < 1.01, "a pixel {brightest}x as bright with occluders");
    // An invalid object: an error that names it and its field, the embedding unchanged.
    let mut bad = with.objects.clone();
    bad.push(airlight_core::scene::Object {
        shape: airlight_core::scene::ObjectShape::Sphere { center: glam::DVec3::ZERO, radius: -1.0 },
        ..with.objects[0].clone()
    });
    match beams.set_objects(&bad) {
        Err(EmbedError::Scene(m)) => {
            assert!(m.contains(&format!("objects[{}]", bad.len() - 1)) && m.contains("radius"), "{m}")
        }
        other => panic!("{:?}", other.err()),
    }
    assert_eq!(host_frame(&gpu, &camera, &[&beams]).pixels, shadowed.pixels);
}

/// A host's geometry that moves (the small box carried 0.6 m, inside the scene's extent) is
/// updated in place: no pipeline built, only the shadow faces that see where it was or is
/// rendered again (2 of the lights' 7), and the frame equals a fresh build's.
#[test]
fn moved_geometry_updates_in_place() {
    let _one = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let Some((gpu, _)) = host() else { return };
    let camera = demo_camera(W, H, 0.35);
    let options = Options::new(COLOR_FORMAT);
    let mut scene = beams_scene(&demo_boxes(), &camera);
    // A point light above the pillar as well: of its six faces only the one looking down sees
    // the pillar, where it was and where it goes.
    scene.lights.push(airlight_core::light::Light::Point {
        position: glam::DVec3::new(0.0, 5.5, 0.0),
        intensity: airlight_core::Rgb::splat(40.0),
        shadows: true,
    });
    // One face for the spot (its cone is under 45°), six for the point light.
    let faces_total = 7;
    let mut beams = Embedded::new(&gpu, &scene, &camera, &options).unwrap();
    let before_image = host_frame(&gpu, &camera, &[&beams]);
    let mut moved = scene.objects.clone();
    let pillar = moved.iter().position(|o| matches!(o.shape, airlight_core::scene::ObjectShape::Box { max, .. } if max.y > 2.0)).unwrap();
    if let airlight_core::scene::ObjectShape::Box { min, max } = &mut moved[pillar].shape {
        *min += glam::DVec3::new(0.6, 0.0, 0.0);
        *max += glam::DVec3::new(0.6, 0.0, 0.0);
    }
    let before = airlight_gpu::stats::builds();
    let drawn = beams.set_objects(&moved).unwrap().expect("updated in place, not built again");
    let after = airlight_gpu::stats::builds();
    assert_eq!(after.pipelines, before.pipelines, "a moved object built a pipeline");
    assert_eq!(after.tables, before.tables, "a moved object built the table");
    // The spot's face and the point light's downward one.
    assert_eq!(drawn, 2, "{drawn} of {faces_total} faces rendered");
    assert_eq!(after.shadow_faces - before.shadow_faces, drawn as u64);
    let image = host_frame(&gpu, &camera, &[&beams]);
    assert_ne!(image.pixels, before_image.pixels, "the pillar's shadow did not move");
    let mut fresh_scene = scene.clone();
    fresh_scene.objects = moved.clone();
    let fresh = Embedded::new(&gpu, &fresh_scene, &camera, &options).unwrap();
    let s = metrics::compare(&image, &host_frame(&gpu, &camera, &[&fresh]));
    eprintln!("moved in place against a fresh build: {drawn} of {faces_total} faces, rel. RMSE {:.2e}, energy {:.2e}, max {:.2e}", s.relative_rmse, s.energy, s.max);
    // The BVH is built by the same code from the same objects: the same image to rounding.
    assert!(s.max < 1e-5, "max {:.2e}", s.max);
    // Nothing moved: nothing rendered.
    assert_eq!(beams.set_objects(&moved).unwrap(), Some(0));
}
