//! The GPU sky against the CPU: the column table built on the GPU against the CPU build, the
//! fused sky against the CPU reference for sun elevations 90, 30, 5 and -2 degrees (the
//! horizon band reported on its own), and the planes pipeline against the fused one.

use airlight_core::atmosphere::column_table::ColumnTable;
use airlight_core::atmosphere::Sun;
use airlight_core::image::HdrImage;
use airlight_core::metrics::{compare, ErrorStats};
use airlight_core::reference::Reference;
use airlight_core::scene::{parse, Scene};
use airlight_gpu::sky::{render, Layers, SkyPipeline, SkyRenderer, SkySettings, ViewSlabs};
use airlight_gpu::Gpu;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn sky_scene(elevation: f64, width: u32, height: u32) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let text = format!(
        "[camera]\nposition = [0.0, 2.0, 0.0]\nlook_at = [0.0, 30.0, -100.0]\nfov_y_deg = 80.0\nwidth = {width}\nheight = {height}\n\
         [atmosphere]\npreset = \"earth\"\n[sun]\nelevation_deg = {elevation}\nazimuth_deg = 20.0\n"
    );
    parse(&path, &text).unwrap_or_else(|e| panic!("{e}"))
}

/// Pixels whose view direction lies within 2° of the horizon, and the rest.
fn split_horizon(scene: &Scene, img: &HdrImage) -> (HdrImage, HdrImage) {
    let cam = &scene.camera;
    let frame = cam.frame();
    let (mut band, mut rest) = (img.clone(), img.clone());
    for j in 0..cam.height {
        for i in 0..cam.width {
            let d = cam.pixel_direction(&frame, i, j);
            let near = d.y.abs().asin().to_degrees() < 2.0;
            let target = if near { &mut rest } else { &mut band };
            target.set(i as usize, j as usize, airlight_core::Rgb::ZERO);
        }
    }
    (band, rest)
}

fn stats(name: &str, gpu: &HdrImage, reference: &HdrImage) -> ErrorStats {
    let e = compare(gpu, reference);
    eprintln!(
        "{name}: relative RMSE {:.2e}, p99 {:.2e}, max {:.2e} over {} pixels",
        e.relative_rmse, e.p99, e.max, e.pixels
    );
    e
}

#[test]
fn column_table_gpu_equals_cpu() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let scene = sky_scene(30.0, 8, 8);
    let s = SkySettings { table: [64, 16], ..Default::default() };
    let r = SkyRenderer::new(&gpu, &scene, &s, SkyPipeline::Fused).unwrap();
    let gpu_table = r.columns();
    let cpu = ColumnTable::build(scene.atmosphere.as_ref().unwrap(), 64, 16);
    let mut worst: f64 = 0.0;
    for (g, c) in gpu_table.iter().zip(&cpu.texels) {
        for k in 0..3 {
            // Relative to the texel's Rayleigh column (the ozone and Mie columns of texels
            // high up are tiny).
            worst = worst.max((g[k] as f64 - c[k]).abs() / c[0].max(1.0));
        }
    }
    eprintln!("column table: GPU against CPU, worst difference {worst:.2e} of the Rayleigh column");
    assert!(worst < 1e-4, "{worst}");
}

/// The fused sky both ways, each pixel integrating its planes (the check) and through the
/// table of view directions (the default), against the CPU reference: all pixels and the band
/// within 2° of the horizon within 0.3 % in both metrics (per-pixel relative RMSE and
/// energy-weighted), from noon to twilight (the sun 4° below the horizon, where the sun's
/// transmittance changes by orders of magnitude along one slab).
#[test]
fn fused_sky_against_the_reference() {
    let Some(gpu) = Gpu::for_tests() else { return };
    for elevation in [90.0, 30.0, 5.0, -2.0, -4.0] {
        let scene = sky_scene(elevation, 48, 32);
        let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
        let (r_band, r_rest) = split_horizon(&scene, &reference);
        let mut errors = Vec::new();
        // The table's default (each direction's slabs by its length) and every direction at
        // all the planes (ViewSlabs::Full, twice the build) meet the same bounds.
        let table = Some(airlight_gpu::sky::VIEW_TABLE);
        for (path, view_table, view_slabs) in [
            ("per pixel", None, ViewSlabs::ByLength),
            ("view table", table, ViewSlabs::ByLength),
            ("view table, full slabs", table, ViewSlabs::Full),
        ] {
            let s = SkySettings { view_table, view_slabs, ..Default::default() };
            let image = render(&gpu, &scene, &s, SkyPipeline::Fused).unwrap();
            let all = stats(&format!("sun {elevation}°, {path}, all pixels"), &image, &reference);
            let (g_band, g_rest) = split_horizon(&scene, &image);
            let band = stats(&format!("sun {elevation}°, {path}, within 2° of the horizon"), &g_band, &r_band);
            let rest = stats(&format!("sun {elevation}°, {path}, away from the horizon"), &g_rest, &r_rest);
            eprintln!(
                "sun {elevation}°, {path}: energy-weighted {:.2e} (all), {:.2e} (horizon band)",
                all.energy, band.energy
            );
            assert!(all.pixels > 500 && band.pixels > 10, "{all:?} {band:?}");
            assert!(rest.relative_rmse < 1e-2, "sun {elevation}°, {path}: {rest:?}");
            assert!(all.relative_rmse < 3e-3 && all.energy < 3e-3, "sun {elevation}°, {path}: {all:?}");
            assert!(band.relative_rmse < 3e-3 && band.energy < 3e-3, "sun {elevation}°, {path}: {band:?}");
            errors.push((all, image));
        }
        // The table against the per-pixel path it stands for.
        let e = stats(&format!("sun {elevation}°, view table against per pixel"), &errors[1].1, &errors[0].1);
        eprintln!("sun {elevation}°: view table against per pixel, energy-weighted {:.2e}", e.energy);
        assert!(e.relative_rmse < 5e-3 && e.energy < 5e-3, "sun {elevation}°: {e:?}");
        if elevation == 5.0 {
            // The paper's form, R and dg_v from the table: differences of long columns lose
            // their precision on the short slabs of rays that graze the ground.
            let s = SkySettings { table_slabs: true, view_table: None, ..Default::default() };
            let paper = render(&gpu, &scene, &s, SkyPipeline::Fused).unwrap();
            let p = stats("sun 5°, R and dg_v from the table", &paper, &reference);
            assert!(p.relative_rmse > errors[0].0.relative_rmse, "table {p:?}, quadrature {:?}", errors[0].0);
        }
    }
}

const SPACE: &str = "[camera]\nposition = [0.0, 12000000.0, 0.0]\nlook_at = [0.0, -6360000.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfov_y_deg = 50.0\nwidth = 40\nheight = 40\n\
    [atmosphere]\npreset = \"earth\"\n[sun]\nelevation_deg = 20.0\nazimuth_deg = 90.0\n";

/// The Earth from 12 000 km with sampling spheres: within 2 % of the reference.
#[test]
fn earth_from_space_against_the_reference() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let scene = parse(&path, SPACE).unwrap_or_else(|e| panic!("{e}"));
    let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let image = render(&gpu, &scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
    let e = stats("earth from 12 000 km", &image, &reference);
    assert!(e.pixels > 300 && e.relative_rmse < 2e-2, "{e:?}");
}

/// From space the default interpolates the spheres between the nodes of a table of the
/// camera's rays where that is accurate (`SkySettings::space_table`), and the design before it
/// between nodes every 4 pixels (`space_table` None, `space_cell` 4): each against every pixel
/// integrating its spheres, at 160 x 160 (the disc's limb and terminator crossing many cells),
/// within 3e-3 in both metrics; both differ from it (the nodes are read); the table, whose rows
/// cross the ring of air around the disc, leaves fewer pixels to integrate and reads some
/// bicubically (work counts); a cell of 1 without the table is the per-pixel path exactly.
#[test]
fn space_nodes_against_the_per_pixel_spheres() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let mut scene = parse(&path, SPACE).unwrap_or_else(|e| panic!("{e}"));
    (scene.camera.width, scene.camera.height) = (160, 160);
    let per_pixel =
        render(&gpu, &scene, &SkySettings { view_table: None, ..Default::default() }, SkyPipeline::Fused).unwrap();
    let (mut listed, mut cubic) = (Vec::new(), Vec::new());
    for (name, s) in [
        ("the table of rays", SkySettings::default()),
        ("nodes on the pixels", SkySettings { space_table: None, ..Default::default() }),
    ] {
        let nodes = SkyRenderer::new(&gpu, &scene, &s, SkyPipeline::Fused).unwrap();
        assert!(nodes.has_space_nodes());
        assert_eq!(nodes.has_space_table(), s.space_table.is_some());
        nodes.frame();
        let image = nodes.image();
        let e = stats(&format!("space, {name}, against the per-pixel spheres"), &image, &per_pixel);
        assert!(e.pixels > 10_000 && e.relative_rmse < 3e-3 && e.energy < 3e-3, "{name}: {e:?}");
        assert!(e.max > 0.0, "{name}: the nodes were never interpolated: {e:?}");
        listed.push(nodes.space_exact_pixels().unwrap());
        cubic.push(nodes.space_cubic_pixels().unwrap());
    }
    eprintln!(
        "pixels integrating their own spheres: {} with the table of rays, {} on the pixels; bicubic {:?}",
        listed[0], listed[1], cubic
    );
    assert!(listed[0] < listed[1], "{listed:?}");
    // The table's bicubic tier is read (the twilight band), the pixels' grid has none.
    assert!(cubic[0] > 0 && cubic[1] == 0, "{cubic:?}");
    let one = SkySettings { space_cell: 1, space_table: None, ..Default::default() };
    let cell_one = SkyRenderer::new(&gpu, &scene, &one, SkyPipeline::Fused).unwrap();
    assert!(!cell_one.has_space_nodes());
    cell_one.frame();
    assert_eq!(cell_one.image().pixels, per_pixel.pixels);
}

#[test]
fn planes_and_fused_skies_agree() {
    let Some(gpu) = Gpu::for_tests() else { return };
    if !gpu.features.contains(wgpu::Features::DUAL_SOURCE_BLENDING) {
        eprintln!("skipping: {} has no dual-source blending", gpu.adapter_name());
        return;
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let space = parse(&path, SPACE).unwrap();
    for (name, scene) in [("from the ground", sky_scene(5.0, 48, 32)), ("from space", space)] {
        // The same per-pixel planes both ways (the table of view directions is the fused
        // pipeline's alone).
        let s = SkySettings { view_table: None, ..Default::default() };
        let fused = render(&gpu, &scene, &s, SkyPipeline::Fused).unwrap();
        let planes = render(&gpu, &scene, &s, SkyPipeline::Planes).unwrap();
        let e = stats(&format!("sky {name}: blended layers vs fused"), &planes, &fused);
        assert!(e.pixels > 300 && e.max < 1e-3, "{e:?}");
    }
}

/// A camera rising from the ground to 40 000 km, looking at the horizon: every frame within
/// 1 % of the reference in both metrics, none black, and planes and spheres
/// agree where the renderer switches from one to the other (the top of the atmosphere), so the
/// switch cannot pop by more than that.
#[test]
fn rising_camera_has_no_black_frames_or_pops() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let scene_at = |altitude: f64| {
        // Look at the horizon point of the altitude, from above the origin.
        let r = 6_360_000.0 + altitude;
        let dip = (6_360_000.0 / r).acos();
        let look = [0.0, altitude - 1000.0 * dip.sin(), -1000.0 * dip.cos()];
        let text = format!(
            "[camera]\nposition = [0.0, {altitude}, 0.0]\nlook_at = [{}, {}, {}]\nfov_y_deg = 60.0\nwidth = 36\nheight = 24\n\
             [atmosphere]\npreset = \"earth\"\n[sun]\nelevation_deg = 25.0\nazimuth_deg = 30.0\n",
            look[0], look[1], look[2]
        );
        parse(&path, &text).unwrap_or_else(|e| panic!("{e}"))
    };
    for altitude in [2.0, 1_000.0, 30_000.0, 59_000.0, 61_000.0, 400_000.0, 12_000_000.0, 40_000_000.0] {
        let scene = scene_at(altitude);
        let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
        let image = render(&gpu, &scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
        let e = stats(&format!("rising camera at {altitude} m"), &image, &reference);
        assert!(image.pixels.iter().any(|p| p.max_element() > 0.0), "a black frame at {altitude} m");
        // Issue 13: within 1 % at every altitude (above the air too, through the nodes).
        eprintln!("  energy-weighted {:.2e}", e.energy);
        assert!(e.relative_rmse < 1e-2 && e.energy < 1e-2, "{altitude} m: {e:?}");
    }
    // Just below the top: planes (what the renderer uses) against spheres.
    let scene = scene_at(59_000.0);
    let planes =
        render(&gpu, &scene, &SkySettings { layers: Layers::Planes, ..Default::default() }, SkyPipeline::Fused)
            .unwrap();
    let spheres =
        render(&gpu, &scene, &SkySettings { layers: Layers::Spheres, ..Default::default() }, SkyPipeline::Fused)
            .unwrap();
    let e = stats("at 59 km: spheres against planes", &spheres, &planes);
    assert!(e.relative_rmse < 1e-2, "{e:?}");
}

/// Sun shafts under the sky (the bundled `sky-shafts`, at 60 x 40): the light beams of the sun,
/// attenuated by the air above, in a ground haze with buildings, in front of the GPU sky.
#[test]
fn sun_shafts_under_the_sky_against_the_reference() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/sky-shafts.toml");
    let mut scene = airlight_core::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.lights.len(), 1, "the sun is the scene's one light");
    scene.camera.width = 60;
    scene.camera.height = 40;
    let mut images = Vec::new();
    for aerial in [false, true] {
        scene.atmosphere.as_mut().unwrap().aerial_perspective = aerial;
        let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
        let kernel = airlight_gpu::beams::Kernel::Dobashi2002;
        let image = airlight_gpu::beams::render(&gpu, &scene, &Default::default(), kernel).image;
        let e = stats(&format!("sun shafts under the sky, 60 x 40, aerial perspective {aerial}"), &image, &reference);
        assert!(e.pixels > 1500 && e.relative_rmse < 3e-2, "{e:?}");
        images.push((image, reference));
    }
    // Aerial perspective changes the surfaces, on the GPU as in the reference, alike.
    let (gpu_change, ref_change) = (compare(&images[1].0, &images[0].0), compare(&images[1].1, &images[0].1));
    eprintln!(
        "aerial perspective changes pixels by up to {:.2e} (GPU), {:.2e} (reference)",
        gpu_change.max, ref_change.max
    );
    assert!(ref_change.max > 1e-3 && gpu_change.max > 0.5 * ref_change.max && gpu_change.max < 2.0 * ref_change.max);
}

/// Multiple scattering (off by default): the GPU sky with Hillaire's table against the CPU
/// reference with the same table, at sunset and in twilight, where it matters most; and it
/// only ever adds light.
#[test]
fn multiple_scattering_against_the_reference() {
    let Some(gpu) = Gpu::for_tests() else { return };
    for elevation in [5.0, -2.0] {
        let single = sky_scene(elevation, 48, 32);
        let mut scene = single.clone();
        scene.atmosphere.as_mut().unwrap().multiple_scattering = true;
        let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
        let image = render(&gpu, &scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
        let e = stats(&format!("multiple scattering, sun {elevation}°"), &image, &reference);
        assert!(e.relative_rmse < 1e-2, "{e:?}");
        let plain = render(&gpu, &single, &SkySettings::default(), SkyPipeline::Fused).unwrap();
        let gain: Vec<f64> = image.pixels.iter().zip(&plain.pixels).map(|(m, p)| (*m - *p).min_element()).collect();
        assert!(gain.iter().all(|g| *g >= -1e-9), "multiple scattering took light away");
        let mean = |img: &HdrImage| img.pixels.iter().map(|p| p.y).sum::<f64>() / img.pixels.len() as f64;
        eprintln!(
            "sun {elevation}°: multiple scattering adds {:.1} % to the mean green radiance",
            100.0 * (mean(&image) / mean(&plain) - 1.0)
        );
    }
}

/// A sky drawn after light beams on the same device is the same sky, and its frame is timed
/// (by the clock: lavapipe's timestamps read ~0.05 ms there).
#[test]
fn sky_after_beams_on_the_same_device() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let scene = sky_scene(30.0, 48, 32);
    let alone = SkyRenderer::new(&gpu, &scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
    let t_alone = alone.frame();
    let img_alone = alone.image();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/lamp.toml");
    let mut lamp = airlight_core::scene::load(&path).unwrap();
    lamp.camera.width = 40;
    lamp.camera.height = 30;
    let beams =
        airlight_gpu::beams::Renderer::new(&gpu, &lamp, &Default::default(), airlight_gpu::beams::Kernel::Dobashi2002);
    beams.frame();
    drop(beams);
    let after = SkyRenderer::new(&gpu, &scene, &SkySettings::default(), SkyPipeline::Fused).unwrap();
    let t_after = after.frame();
    let e = compare(&after.image(), &img_alone);
    eprintln!("sky alone {t_alone:?} ms, after beams {t_after:?} ms; images differ by {:.2e}", e.max);
    assert!(e.max < 1e-6, "{e:?}");
    assert!(t_after.unwrap() > 0.1 * t_alone.unwrap(), "{t_after:?} against {t_alone:?}");
}

/// The sky drawn by fragment shaders (the web page's WebGL2 path, here on whatever adapter the
/// tests have) against the compute path it restates and against the CPU reference: through the
/// table of view directions from noon to twilight and with per-pixel sampling spheres from
/// space, the same bounds as the compute path's; a turn of the camera draws without drawing
/// the table again, a move draws it again and matches a fresh renderer, and so does a moved
/// sun (a dragged sun's smaller table first; the table kept where it only turned about the
/// zenith). (That a move builds
/// no pipeline is held by the web page's test: the build counts are process-wide, and the
/// tests here run in parallel.)
#[test]
fn fragment_sky_against_the_compute_path_and_the_reference() {
    use airlight_gpu::sky::fragment::FragmentSky;
    let Some(gpu) = Gpu::for_tests() else { return };
    let s = SkySettings::default();
    for elevation in [30.0, 5.0, -4.0] {
        let scene = sky_scene(elevation, 48, 32);
        let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
        let compute = render(&gpu, &scene, &s, SkyPipeline::Fused).unwrap();
        let f = FragmentSky::new(&gpu, &scene, &s).unwrap();
        assert!(f.has_view_table());
        f.submit();
        let image = f.image();
        let all = stats(&format!("sun {elevation}°, fragment passes against the reference"), &image, &reference);
        let (g_band, _) = split_horizon(&scene, &image);
        let (r_band, _) = split_horizon(&scene, &reference);
        let band = stats(&format!("sun {elevation}°, fragment passes, within 2° of the horizon"), &g_band, &r_band);
        let same = stats(&format!("sun {elevation}°, fragment passes against the compute passes"), &image, &compute);
        eprintln!(
            "sun {elevation}°: energy-weighted {:.2e} against the reference, {:.2e} (horizon band), {:.2e} against compute",
            all.energy, band.energy, same.energy
        );
        assert!(all.pixels > 500 && band.pixels > 10, "{all:?} {band:?}");
        assert!(all.relative_rmse < 3e-3 && all.energy < 3e-3, "sun {elevation}°: {all:?}");
        assert!(band.relative_rmse < 3e-3 && band.energy < 3e-3, "sun {elevation}°: {band:?}");
        assert!(same.relative_rmse < 2e-3 && same.energy < 2e-3, "sun {elevation}°: {same:?}");
    }

    // Camera moves: turned, the same table serves; moved up 1 km, the next frame draws the
    // table again and equals a renderer built there.
    let scene = sky_scene(5.0, 48, 32);
    let mut f = FragmentSky::new(&gpu, &scene, &s).unwrap();
    f.submit();
    let mut turned = scene.camera;
    turned.look_at = glam::DVec3::new(40.0, 30.0, -100.0);
    f.set_camera(&turned).unwrap();
    f.submit();
    assert_eq!(f.view_table_draws(), 1, "a turn draws from the same table");
    let mut moved = scene.clone();
    moved.camera.position.y += 1000.0;
    moved.camera.look_at.y += 1000.0;
    f.set_camera(&moved.camera).unwrap();
    f.submit();
    assert_eq!(f.view_table_draws(), 2, "a move draws the table again");
    let fresh = FragmentSky::new(&gpu, &moved, &s).unwrap();
    fresh.submit();
    let e = stats("moved 1 km up: against a fresh renderer", &f.image(), &fresh.image());
    assert!(e.max < 1e-6, "{e:?}");
    // Sun moves (issue 29): turned about the camera's zenith, the same table serves (the image
    // turns with the sun); risen, the next frame draws a dragged sun's smaller table (close to
    // a renderer built for the new sun: within 3e-3 energy-weighted and 1e-2 per pixel, the
    // compute path's bounds) and the frame after it the full table (what that renderer draws).
    let sun = moved.sun.unwrap();
    let up = (moved.camera.position - moved.atmosphere.unwrap().center()).normalize();
    let turned_sun = Sun { direction: glam::DQuat::from_axis_angle(up, 0.4) * sun.direction, ..sun };
    let risen_sun = Sun { direction: Sun::direction_from(25.0, 40.0), ..sun };
    for (step, new_sun, draws) in [("the sun turned about the zenith", turned_sun, 2), ("the sun risen", risen_sun, 4)] {
        let before = f.image();
        f.set_sun(&new_sun).unwrap();
        f.submit();
        let dragged = f.image();
        // Risen, the sky holds a dragged sun's table until a frame without a move.
        assert_eq!(f.is_dragged(), draws != 2, "{step}: is_dragged after the move's frame");
        f.submit();
        assert!(!f.is_dragged(), "{step}: is_dragged after the still frame");
        assert_eq!(f.view_table_draws(), draws, "{step}: the table's draws");
        let fresh = FragmentSky::new(&gpu, &Scene { sun: Some(new_sun), ..moved.clone() }, &s).unwrap();
        fresh.submit();
        let drag = stats(&format!("{step}: the move's frame against a fresh renderer"), &dragged, &fresh.image());
        let e = stats(&format!("{step}: the frame after it against a fresh renderer"), &f.image(), &fresh.image());
        let changed = stats(&format!("{step}: against the frame before"), &f.image(), &before);
        // (A turned table's texels agree up to f32 rounding of the rotated sun's direction.)
        assert!(e.max < 1e-3 && changed.relative_rmse > 1e-2, "{step}: {e:?}, changed {changed:?}");
        assert!(drag.energy < 3e-3 && drag.relative_rmse < 1e-2, "{step}: the move's frame {drag:?}");
        // Risen, the move's frame is the smaller table's, not the full one's.
        assert!(draws == 2 || drag.max > 0.0, "{step}: the move's frame is the full table's");
    }
    assert!(f.set_sun(&Sun { direction: glam::DVec3::new(0.0, 2.0, 0.0), ..sun }).is_err());

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let space = parse(&path, SPACE).unwrap_or_else(|e| panic!("{e}"));
    let reference = Reference::new(&space, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let f = FragmentSky::new(&gpu, &space, &s).unwrap();
    assert!(!f.has_view_table());
    f.submit();
    let image = f.image();
    let e = stats("earth from 12 000 km, fragment passes", &image, &reference);
    assert!(e.pixels > 300 && e.relative_rmse < 2e-2, "{e:?}");
    // The table of rays where the device draws into rgba32float, else every pixel its spheres:
    // against the compute path's same design, equal but for rounding and a cell on the edge of
    // its test (there the difference is within the test's 4e-3), or an f16 image's rounding
    // (2^-11 at most) on a GLES 3 device without EXT_color_buffer_float.
    let table = f.has_space_table();
    assert_eq!(table, f.image_format() == wgpu::TextureFormat::Rgba32Float);
    let compute_settings = if table { s } else { SkySettings { space_table: None, space_cell: 1, ..s } };
    let compute = render(&gpu, &space, &compute_settings, SkyPipeline::Fused).unwrap();
    let same = stats("earth from 12 000 km, fragment passes against compute", &image, &compute);
    let bound = if table { 4e-3 } else { 1e-3 };
    assert!(same.relative_rmse < bound / 4.0 && same.max < bound, "{same:?}");
    if table {
        assert_eq!(f.space_table_draws(), 1);
        // A moved sun from space: the table of rays drawn again, the frame a fresh renderer's.
        let mut f = f;
        let risen = Sun { direction: Sun::direction_from(35.0, 60.0), ..space.sun.unwrap() };
        f.set_sun(&risen).unwrap();
        f.submit();
        let dragged = f.image();
        assert!(f.is_dragged());
        f.submit();
        assert!(!f.is_dragged());
        assert_eq!(f.space_table_draws(), 3, "a moved sun draws a dragged sun's table of rays, then the full one");
        let fresh = FragmentSky::new(&gpu, &Scene { sun: Some(risen), ..space.clone() }, &s).unwrap();
        fresh.submit();
        let drag = stats("from space, the sun risen: the move's frame against a fresh renderer", &dragged, &fresh.image());
        let e = stats("from space, the sun risen: the frame after it against a fresh renderer", &f.image(), &fresh.image());
        assert!(drag.energy < 3e-3 && drag.relative_rmse < 1e-2 && drag.max > 0.0, "{drag:?}");
        assert!(e.max < 1e-6, "{e:?}");
        let per_pixel = render(&gpu, &space, &SkySettings { view_table: None, ..s }, SkyPipeline::Fused).unwrap();
        let e = stats("earth from 12 000 km, fragment passes against every pixel's spheres", &image, &per_pixel);
        assert!(e.relative_rmse < 3e-3 && e.energy < 3e-3 && e.max > 0.0, "{e:?}");
    }
}
