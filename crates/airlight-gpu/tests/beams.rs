//! dobashi2002 (fused) against the CPU reference on small scenes of each light type, on
//! whatever GPU is present (lavapipe in CI). Thresholds are the measured errors with a margin
//! (docs/results.md has the numbers); shadow-map edges are what keeps shadowed scenes from the
//! 1 % RMSE target, so those assert the 99th percentile and report the RMSE.

use airlight_core::metrics::{compare, ErrorStats};
use airlight_core::reference::Reference;
use airlight_core::scene::parse;
use airlight_gpu::beams::{render, Kernel, Settings};
use airlight_gpu::Gpu;
use std::path::Path;
use std::sync::atomic::AtomicBool;

const CAMERA: &str = r#"
[camera]
position = [0.0, 1.0, 6.0]
look_at = [0.0, 1.0, 0.0]
fov_y_deg = 50.0
width = 64
height = 48
"#;

const MEDIUM: &str = r#"
[medium]
sigma_t = [0.1, 0.15, 0.2]
albedo = [0.9, 0.9, 0.9]
phase = { model = "henyey-greenstein", g = 0.3 }
"#;

fn errors(gpu: &Gpu, name: &str, text: &str) -> ErrorStats {
    errors_with(gpu, name, text, Kernel::Dobashi2002)
}

fn errors_with(gpu: &Gpu, name: &str, text: &str, kernel: Kernel) -> ErrorStats {
    errors_set(gpu, name, text, kernel, &Settings::default())
}

fn errors_set(gpu: &Gpu, name: &str, text: &str, kernel: Kernel, settings: &Settings) -> ErrorStats {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let scene = parse(&path, text).unwrap_or_else(|e| panic!("{e}"));
    let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let image = render(gpu, &scene, settings, kernel).image;
    let e = compare(&image, &reference);
    eprintln!(
        "{name} ({}): relative RMSE {:.2e}, p99 {:.2e}, max {:.2e} over {} pixels on {}",
        kernel.name(),
        e.relative_rmse,
        e.p99,
        e.max,
        e.pixels,
        gpu.adapter_name()
    );
    assert!(e.pixels > 100, "{name}: the scene must light the image");
    e
}

#[test]
fn point_light_unshadowed() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"point\"\nposition = [0.3, 1.5, 0.0]\nintensity = [20.0, 20.0, 20.0]\n"
    );
    let e = errors(&gpu, "point", &text);
    assert!(e.relative_rmse < 1e-3, "{e:?}");
}

#[test]
fn spot_light_with_soft_edge() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"spot\"\nposition = [0.3, 1.5, 0.0]\ndirection = [0.1, -1.0, 0.0]\nintensity = [20.0, 20.0, 20.0]\ncone_deg = 30.0\nedge_deg = 6.0\n"
    );
    let e = errors(&gpu, "spot", &text);
    assert!(e.relative_rmse < 5e-3, "{e:?}");
}

#[test]
fn directional_light_in_a_bounded_medium() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}bounds = {{ min = [-3.0, 0.0, -3.0], max = [3.0, 3.0, 3.0] }}\n[[lights]]\ntype = \"directional\"\ndirection = [0.3, -1.0, 0.2]\nirradiance = [3.0, 3.0, 3.0]\n"
    );
    let e = errors(&gpu, "directional", &text);
    assert!(e.relative_rmse < 1e-3, "{e:?}");
}

#[test]
fn light_map_projected_onto_a_wall_through_haze() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"spot\"\nposition = [0.0, 1.0, 5.0]\ndirection = [0.0, 0.0, -1.0]\nintensity = [40.0, 40.0, 40.0]\ncone_deg = 20.0\nlight_map = \"textures/orientation.png\"\n\
         [[objects]]\nshape = \"quad\"\ncorner = [-4.0, -2.0, -1.0]\nedge_u = [8.0, 0.0, 0.0]\nedge_v = [0.0, 6.0, 0.0]\nalbedo = [0.8, 0.8, 0.8]\n"
    );
    let e = errors(&gpu, "light map", &text);
    assert!(e.relative_rmse < 1e-2 && e.p99 < 3e-2, "{e:?}");
}

#[test]
fn shadows_of_a_sphere_and_a_floor() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"point\"\nposition = [0.3, 1.5, 0.0]\nintensity = [20.0, 20.0, 20.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n[[objects]]\nshape = \"sphere\"\ncenter = [0.3, 0.9, 0.0]\nradius = 0.3\n"
    );
    let e = errors(&gpu, "shadowed", &text);
    assert!(e.relative_rmse < 1e-2 && e.p99 < 1e-2, "{e:?}");
    // The shadow maps on the surfaces instead of exact shadow rays: shadow-edge pixels go wrong.
    let maps = Settings { traced_surface_shadows: false, ..Default::default() };
    let m = errors_set(&gpu, "shadowed, surface shadow maps", &text, Kernel::Dobashi2002, &maps);
    assert!(m.max > e.max, "maps {m:?}, traced {e:?}");
}

/// Shadow rays through the flat BVH against a mesh: the lamp-like case of a light inside a
/// perforated shade, where every hole's edge is a shadow edge on the floor. Asserted against
/// the reference; the maps alternative is reported.
#[test]
fn traced_surface_shadows_of_a_perforated_mesh() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"point\"\nposition = [0.0, 1.6, 0.0]\nintensity = [20.0, 20.0, 20.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n\
         [[objects]]\nshape = \"mesh\"\nfile = \"models/shade.obj\"\ntranslate = [0.0, 1.6, 0.0]\nscale = 0.5\n"
    );
    let e = errors(&gpu, "perforated shade", &text);
    let maps = Settings { traced_surface_shadows: false, ..Default::default() };
    let m = errors_set(&gpu, "perforated shade, surface shadow maps", &text, Kernel::Dobashi2002, &maps);
    assert!(e.p99 < m.p99 && e.relative_rmse < m.relative_rmse, "traced {e:?}, maps {m:?}");
}

/// The paper's M x N lattice: the smooth terms of every plane at the lattice vertices,
/// interpolated. Finer lattices converge to the per-fragment evaluation.
#[test]
fn lattice_converges_to_per_fragment() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"spot\"\nposition = [0.3, 2.0, 0.5]\ndirection = [0.0, -1.0, -0.2]\nintensity = [30.0, 30.0, 30.0]\ncone_deg = 35.0\nedge_deg = 5.0\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n"
    );
    let mut rmse = Vec::new();
    for lattice in [[4, 3], [16, 12], [0, 0]] {
        let s = Settings { lattice, ..Default::default() };
        rmse.push(errors_set(&gpu, &format!("lattice {lattice:?}"), &text, Kernel::Dobashi2002, &s).relative_rmse);
    }
    assert!(rmse[0] > rmse[1] && rmse[1] > rmse[2], "4x3, 16x12, per fragment: {rmse:?}");
}

/// raymarch converges to the reference as its steps grow (the midpoint rule on each ray), and
/// on the same scene dobashi2002 at its defaults is closer than raymarch at 64 steps.
#[test]
fn raymarch_converges_and_dobashi2002_beats_it_at_64_steps() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"point\"\nposition = [0.3, 1.5, 0.0]\nintensity = [20.0, 20.0, 20.0]\n"
    );
    let coarse = errors_with(&gpu, "point", &text, Kernel::Raymarch { steps: 64, jitter: false, equiangular: false });
    let fine = errors_with(&gpu, "point", &text, Kernel::Raymarch { steps: 1024, jitter: false, equiangular: false });
    let planes = errors(&gpu, "point", &text);
    assert!(fine.relative_rmse < coarse.relative_rmse / 4.0, "64 steps {coarse:?}, 1024 steps {fine:?}");
    assert!(planes.relative_rmse < coarse.relative_rmse / 10.0, "dobashi2002 {planes:?}, raymarch 64 {coarse:?}");
    let dir = format!(
        "{CAMERA}{MEDIUM}bounds = {{ min = [-3.0, 0.0, -3.0], max = [3.0, 3.0, 3.0] }}\n[[lights]]\ntype = \"directional\"\ndirection = [0.3, -1.0, 0.2]\nirradiance = [3.0, 3.0, 3.0]\n"
    );
    let e = errors_with(&gpu, "directional", &dir, Kernel::Raymarch { steps: 512, jitter: true, equiangular: false });
    assert!(e.relative_rmse < 1e-3, "{e:?}");
}

/// The planes pipeline (one blended draw per plane and sub-plane, the paper's hardware
/// pipeline) and the fused one compute the same mathematics: they agree to 1e-3 relative.
#[test]
fn planes_and_fused_pipelines_agree() {
    let Some(gpu) = Gpu::for_tests() else { return };
    if !gpu.features.contains(wgpu::Features::FLOAT32_BLENDABLE) {
        eprintln!("skipping: {} has no float32 blending for the planes pipeline", gpu.adapter_name());
        return;
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"spot\"\nposition = [0.3, 2.0, 0.5]\ndirection = [0.0, -1.0, -0.2]\nintensity = [30.0, 30.0, 30.0]\ncone_deg = 35.0\nedge_deg = 5.0\nlight_map = \"textures/gobo.png\"\n\
         [[lights]]\ntype = \"point\"\nposition = [-1.0, 1.5, 0.0]\nintensity = [5.0, 5.0, 5.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n[[objects]]\nshape = \"sphere\"\ncenter = [0.3, 1.0, 0.3]\nradius = 0.3\n"
    );
    let scene = parse(&path, &text).unwrap_or_else(|e| panic!("{e}"));
    for lattice in [[0, 0], [8, 6]] {
        let settings = Settings { planes: 12, cap: 8, lattice, ..Default::default() };
        let fused = render(&gpu, &scene, &settings, Kernel::Dobashi2002).image;
        let planes = render(&gpu, &scene, &settings, Kernel::Dobashi2002Planes).image;
        let e = compare(&planes, &fused);
        eprintln!(
            "planes vs fused, lattice {lattice:?}: max relative difference {:.2e} over {} pixels",
            e.max, e.pixels
        );
        assert!(e.pixels > 1000);
        assert!(e.max < 1e-3, "{e:?}");
    }
}

/// The baselines of the paper's comparison: the previous method converges as planes are added
/// (per fragment), its 8-bit accumulation is visibly worse than float accumulation, and
/// interleaved sampling with a 1 x 1 pattern is the previous method itself.
#[test]
fn dobashi2000_and_interleaved_baselines() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"point\"\nposition = [0.3, 1.5, 0.0]\nintensity = [20.0, 20.0, 20.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n"
    );
    let few = errors_with(&gpu, "floor", &text, Kernel::Dobashi2000 { planes: 16, lattice: [0, 0], eight_bit: false });
    let many =
        errors_with(&gpu, "floor", &text, Kernel::Dobashi2000 { planes: 256, lattice: [0, 0], eight_bit: false });
    let eight =
        errors_with(&gpu, "floor", &text, Kernel::Dobashi2000 { planes: 256, lattice: [0, 0], eight_bit: true });
    let lattice =
        errors_with(&gpu, "floor", &text, Kernel::Dobashi2000 { planes: 256, lattice: [8, 6], eight_bit: false });
    assert!(many.relative_rmse < few.relative_rmse / 2.0, "16 planes {few:?}, 256 planes {many:?}");
    assert!(eight.relative_rmse > 2.0 * many.relative_rmse, "8-bit {eight:?}, float {many:?}");
    assert!(lattice.relative_rmse > many.relative_rmse, "an 8 x 6 lattice {lattice:?}, per fragment {many:?}");

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let scene = parse(&path, &text).unwrap();
    let s = Settings::default();
    let previous =
        render(&gpu, &scene, &s, Kernel::Dobashi2000 { planes: 40, lattice: [0, 0], eight_bit: false }).image;
    let one = render(&gpu, &scene, &s, Kernel::Interleaved { planes: 40, k: 1, lattice: [0, 0] }).image;
    assert_eq!(previous.pixels, one.pixels, "a 1 x 1 interleaving pattern changes nothing");
    let inter = errors_with(&gpu, "floor", &text, Kernel::Interleaved { planes: 40, k: 4, lattice: [0, 0] });
    let plain =
        errors_with(&gpu, "floor", &text, Kernel::Dobashi2000 { planes: 40, lattice: [0, 0], eight_bit: false });
    eprintln!("40 planes: interleaved 4x4 RMSE {:.2e}, plain {:.2e}", inter.relative_rmse, plain.relative_rmse);
}

/// The paper's per-slab sub-plane rule (one m_k per slab for the whole image) against ours, per
/// pixel, on a spot light with a 256² gobo (the hardest case for sub-planes): per pixel puts the
/// sub-planes where each pixel's light is and is the more accurate (measured on lavapipe: RMSE
/// 4.4e-2 per pixel, 1.45e-1 per slab).
#[test]
fn per_slab_and_per_pixel_sub_plane_rules() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"spot\"\nposition = [0.3, 2.0, 0.5]\ndirection = [0.0, -1.0, -0.2]\nintensity = [30.0, 30.0, 30.0]\ncone_deg = 35.0\nedge_deg = 5.0\nlight_map = \"textures/gobo.png\"\n"
    );
    let scene = parse(&path, &text).unwrap_or_else(|e| panic!("{e}"));
    let reference = Reference::new(&scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let mut worst = Vec::new();
    for per_slab in [false, true] {
        let s = Settings { per_slab, ..Default::default() };
        let e = compare(&render(&gpu, &scene, &s, Kernel::Dobashi2002).image, &reference);
        eprintln!("gobo spot, per_slab {per_slab}: relative RMSE {:.2e}, p99 {:.2e}", e.relative_rmse, e.p99);
        worst.push(e.relative_rmse);
    }
    assert!(worst[0] < worst[1], "per pixel {}, per slab {}", worst[0], worst[1]);
}

/// The paper's sub-plane rule as the GPU runs it: m_k = clamp(ceil(I_k / (ε I_pixel)), 1, cap).
/// Halving ε doubles every slab's estimated intensity against its budget, so m_k doubles: per
/// pixel, the new Σ m lies in [2 Σ m - n, 2 Σ m] over its n terms (slab pieces and lights)
/// when none is capped; and no term ever exceeds the cap.
#[test]
fn sub_plane_rule_doubles_with_the_intensity() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"spot\"\nposition = [0.3, 2.0, 0.5]\ndirection = [0.0, -1.0, -0.2]\nintensity = [30.0, 30.0, 30.0]\ncone_deg = 35.0\nedge_deg = 5.0\n\
         [[lights]]\ntype = \"point\"\nposition = [-1.0, 1.5, 0.0]\nintensity = [5.0, 5.0, 5.0]\n"
    );
    let scene = parse(&path, &text).unwrap_or_else(|e| panic!("{e}"));
    let counts = |epsilon: f32, cap: u32| {
        let s = Settings { show_sub_planes: true, epsilon, cap, ..Default::default() };
        render(&gpu, &scene, &s, Kernel::Dobashi2002).image
    };
    // A cap high enough that it does not bind here (the slabs next to the point light want a
    // few hundred sub-planes at these thresholds).
    let (a, b) = (counts(0.004, 2048), counts(0.002, 2048));
    let (mut tested, mut grew) = (0, 0);
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        assert_eq!(p.y, q.y, "the same slabs and lights are counted");
        if p.z == 0.0 && q.z == 0.0 && p.y > 0.0 {
            assert!(q.x >= 2.0 * p.x - p.y && q.x <= 2.0 * p.x, "ε 0.004: {p}, ε 0.002: {q}");
            tested += 1;
            grew += usize::from(q.x > p.x);
        }
    }
    eprintln!("sub-plane rule: {tested} pixels checked, {grew} grew");
    assert!(tested > 1000 && grew > 1000, "{tested} {grew}");
    let capped = counts(0.0005, 4);
    assert!(capped.pixels.iter().all(|p| p.x <= 4.0 * p.y), "a term exceeds the cap of 4");
    assert!(capped.pixels.iter().any(|p| p.z > 0.0), "the cap must bind somewhere at ε = 5e-4");
}

/// The camera pass by ray tracing (the default): with no medium every pixel is its surface, and
/// the rays through the BVH find the reference's surface at every pixel, box edges and the
/// sphere's silhouette included. The rasterised pass (the paper's) is reported beside it: its
/// f32 edge rules may give a pixel centre near an edge the other face.
#[test]
fn traced_camera_rays_see_the_reference_surfaces() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}[[lights]]\ntype = \"point\"\nposition = [1.0, 2.5, 1.0]\nintensity = [20.0, 20.0, 20.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-1.3, 0.0, -0.7]\nmax = [-0.3, 0.8, 0.3]\nalbedo = [0.6, 0.4, 0.2]\n\
         [[objects]]\nshape = \"sphere\"\ncenter = [0.7, 0.5, 0.0]\nradius = 0.5\n\
         [[objects]]\nshape = \"quad\"\ncorner = [-3.0, 0.0, -2.0]\nedge_u = [6.0, 0.0, 0.0]\nedge_v = [0.0, 3.0, 0.0]\n"
    );
    let traced = errors(&gpu, "surfaces, traced camera rays", &text);
    assert!(traced.max < 1e-3, "{traced:?}");
    let raster = Settings { traced_camera_rays: false, ..Default::default() };
    errors_set(&gpu, "surfaces, rasterised camera pass", &text, Kernel::Dobashi2002, &raster);
}

/// Exact shadow rays in the medium within a texel of a shadow edge (`edge_rays`, the default):
/// the beam a sphere cuts out of a point light's, with coarse (128²) shadow faces. The filtered
/// maps alone know the beam's edge to half a texel; with the rays the edge is exact and the
/// sub-planes' edge search places it.
#[test]
fn exact_shadow_rays_at_the_edges_of_beams() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        "{CAMERA}{MEDIUM}[[lights]]\ntype = \"point\"\nposition = [0.3, 1.5, 0.0]\nintensity = [20.0, 20.0, 20.0]\n\
         [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n[[objects]]\nshape = \"sphere\"\ncenter = [0.3, 0.9, 0.0]\nradius = 0.3\n"
    );
    let rays = Settings { shadow_resolution: 128, ..Default::default() };
    let maps = Settings { edge_rays: false, ..rays };
    let r = errors_set(&gpu, "beam edges, 128² maps + rays", &text, Kernel::Dobashi2002, &rays);
    let m = errors_set(&gpu, "beam edges, 128² maps alone", &text, Kernel::Dobashi2002, &maps);
    assert!(r.relative_rmse < 0.5 * m.relative_rmse && r.p99 < m.p99, "rays {r:?}, maps {m:?}");
}

/// A scene past the adapter's limits is refused before anything is built, with the limit named:
/// hundreds of point lights (six shadow faces each), and an image too large for one buffer.
#[test]
fn a_scene_past_the_adapters_limits_is_an_error_naming_the_limit() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let limits = gpu.device.limits();
    let frame_at = |text: &str, shadow_resolution: u32| {
        let scene = parse(Path::new("limits.toml"), text).unwrap();
        let settings = Settings { shadow_resolution, ..Settings::default() };
        airlight_gpu::frame::Frame::new(&gpu, &scene, &settings, Kernel::Dobashi2002, &Default::default()).err()
    };
    let frame = |text: &str| frame_at(text, 64);
    let camera = |w: u32, h: u32| {
        format!("[camera]\nposition = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_y_deg = 40.0\nwidth = {w}\nheight = {h}\n[medium]\nsigma_t = [0.1, 0.1, 0.1]\n")
    };
    let light = |i: u32| {
        format!(
            "[[lights]]\ntype = \"point\"\nposition = [{}, 1.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n",
            i as f64 * 0.01
        )
    };

    // One light more than the faces' texture array holds.
    let n = limits.max_texture_array_layers / 6 + 1;
    let many: String = (0..n).map(light).collect();
    let e = frame(&format!("{}{many}", camera(8, 8))).expect("refused");
    assert!(
        e.contains("max_texture_array_layers")
            && e.contains(&format!("{} shadow faces", n * 6))
            && e.contains("--backend cpu"),
        "{e}"
    );
    // As many as it holds are fine, with small faces; at 1024² texels they pass the memory budget.
    let fits: String = (0..n - 1).map(light).collect();
    assert_eq!(frame(&format!("{}{fits}", camera(8, 8))), None);
    let e = frame_at(&format!("{}{fits}", camera(8, 8)), 1024).expect("refused");
    assert!(e.contains("shadow-map budget") && e.contains("1024² texels"), "{e}");

    // The largest image the scene format allows: a 4 GiB image buffer.
    let e = frame(&format!("{}{}", camera(16384, 16384), light(0))).expect("refused");
    assert!(e.contains("16384x16384") && e.contains("past the max_"), "{e}");
}

/// A lost device (here `Device::destroy`; a driver reset in the field) is recorded with its
/// reason, and a read-back after it fails saying so (the command line turns that into an
/// error line and exit status 1) rather than with an unrelated validation panic.
#[test]
fn a_lost_device_is_recorded_and_named_by_a_read_back() {
    let Some(gpu) = Gpu::for_tests() else { return };
    assert_eq!(gpu.lost(), None);
    let buffer = gpu.device.create_buffer(&airlight_gpu::wgpu::BufferDescriptor {
        label: Some("test: read after loss"),
        size: 16,
        usage: airlight_gpu::wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    gpu.device.destroy();
    let _ = gpu.device.poll(airlight_gpu::wgpu::PollType::wait_indefinitely());
    let why = gpu.lost().expect("the loss is recorded");
    assert!(why.contains("Destroyed"), "{why}");
    assert_eq!(airlight_gpu::device::lost_device().as_deref(), Some(why.as_str()));
    let panic =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| airlight_gpu::readback::read_buffer(&gpu, &buffer)))
            .expect_err("a read-back of a lost device fails");
    let message = panic.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(message.contains("the GPU device was lost") && message.contains("Destroyed"), "{message}");
}

/// The light beams drawn by fragment shaders (the web page's WebGL2 path, here on whatever
/// adapter the tests have) against the compute raymarch they restate, both with the rasterised
/// camera pass and exact surface shadow rays: a spot light with a light map behind a sphere and
/// a quad, a point light and a directional light over a floor; and the bundled lamp (a mesh
/// shade around a point light). A camera move matches a fresh build.
#[test]
fn fragment_beams_match_the_compute_raymarch() {
    use airlight_gpu::beams::fragment::FragmentBeams;
    let Some(gpu) = Gpu::for_tests() else { return };
    let s = Settings { traced_camera_rays: false, shadow_resolution: 256, ..Settings::default() };
    let steps = 48;
    let kernel = Kernel::Raymarch { steps, jitter: false, equiangular: false };
    let lights = format!(
        "{CAMERA}{MEDIUM}\n[[lights]]\ntype = \"spot\"\nposition = [0.0, 3.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\n\
         cone_deg = 30.0\nedge_deg = 5.0\nintensity = [20.0, 18.0, 15.0]\nlight_map = \"textures/gobo.png\"\n\
         [[lights]]\ntype = \"point\"\nposition = [1.5, 1.0, 1.0]\nintensity = [4.0, 4.0, 6.0]\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0.3, -1.0, -0.2]\nirradiance = [0.5, 0.5, 0.4]\n\
         [[objects]]\nshape = \"sphere\"\ncenter = [0.0, 1.5, 0.0]\nradius = 0.4\nalbedo = [0.7, 0.7, 0.7]\n\
         [[objects]]\nshape = \"quad\"\ncorner = [-3.0, 0.0, -3.0]\nedge_u = [0.0, 0.0, 6.0]\nedge_v = [6.0, 0.0, 0.0]\n\
         albedo = [0.5, 0.5, 0.5]\n"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let lamp_text = std::fs::read_to_string(root.join("lamp.toml")).unwrap();
    let lamp = parse(&root.join("lamp.toml"), &lamp_text).unwrap_or_else(|e| panic!("{e}"));
    let mut lamp = lamp;
    (lamp.camera.width, lamp.camera.height) = (80, 60);
    let shapes = parse(&root.join("test.toml"), &lights).unwrap_or_else(|e| panic!("{e}"));
    for (name, scene) in [("spot, point and directional", shapes), ("lamp", lamp)] {
        let compute = render(&gpu, &scene, &s, kernel).image;
        let f = FragmentBeams::new(&gpu, &scene, &s, steps).unwrap_or_else(|e| panic!("{name}: {e}"));
        f.submit();
        let image = f.image();
        let e = compare(&image, &compute);
        eprintln!(
            "{name}: fragment passes against the compute raymarch: relative RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e} over {} pixels",
            e.relative_rmse, e.energy, e.p99, e.max, e.pixels
        );
        assert!(e.pixels > 1000, "{name}: the scene must light the image");
        assert!(e.relative_rmse < 1e-4 && e.energy < 1e-4 && e.p99 < 1e-4, "{name}: {e:?}");

        // A camera move: the frame of a renderer built there. (That it builds nothing is held
        // by the web page's test: the build counts are process-wide, and these tests run in
        // parallel.)
        let mut moved = scene.clone();
        moved.camera.position.x += 0.7;
        moved.camera.look_at.y += 0.2;
        let mut f = f;
        f.set_camera(&moved.camera).unwrap();
        f.submit();
        let fresh = FragmentBeams::new(&gpu, &moved, &s, steps).unwrap();
        fresh.submit();
        let m = compare(&f.image(), &fresh.image());
        assert!(m.max < 1e-6, "{name}, moved: {m:?}");
    }
}
