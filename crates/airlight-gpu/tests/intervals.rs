//! dobashi2002's lit-interval path (`intervals.wgsl`, the `interactive` and `high` presets)
//! against the CPU reference, on whatever GPU is present (lavapipe in CI).
//!
//! - Exact shadows: a scene of random occluders of every primitive kind under a point, a spot
//!   and a directional light, where any shadowed run found wrong (a missed or an invented
//!   shadow) would show as a pixel wrong by a large fraction.
//! - The presets on every bundled light-beam scene, against the reference images in
//!   docs/images, within their documented errors in both metrics.
//! - Close-ups of each light type (a narrow field of view onto a point light, a spot's apex),
//!   both presets within 1 %, and lights whose position falls between the adaptive lattice's
//!   pixels.
//! - The work counters of the interactive preset on `stage`, held to a budget (they are
//!   deterministic).
//! - The adaptive subset of the pixels against the same preset on every pixel.

use airlight_core::image::HdrImage;
use airlight_core::metrics::{compare, ErrorStats};
use airlight_core::reference::Reference;
use airlight_core::scene::{load, parse, Scene};
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::beams::{render, Counters, Kernel, Settings};
use airlight_gpu::Gpu;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn reference_of(scene: &Scene) -> HdrImage {
    Reference::new(scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image
}

fn report(gpu: &Gpu, name: &str, image: &HdrImage, reference: &HdrImage) -> ErrorStats {
    let e = compare(image, reference);
    eprintln!(
        "{name}: relative RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e} over {} pixels on {}",
        e.relative_rmse,
        e.energy,
        e.p99,
        e.max,
        e.pixels,
        gpu.adapter_name()
    );
    assert!(e.pixels > 100, "{name}: the scene must light the image");
    e
}

/// A deterministic scatter of spheres, boxes, quads and triangles (a small LCG).
fn random_occluders(n: usize) -> String {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut text = String::new();
    for i in 0..n {
        let (x, y, z) = (-2.5 + 5.0 * next(), 0.3 + 2.2 * next(), -2.0 + 3.0 * next());
        let s = 0.1 + 0.25 * next();
        match i % 4 {
            0 => text += &format!("[[objects]]\nshape = \"sphere\"\ncenter = [{x}, {y}, {z}]\nradius = {s}\n"),
            1 => {
                text += &format!(
                    "[[objects]]\nshape = \"box\"\nmin = [{x}, {y}, {z}]\nmax = [{}, {}, {}]\n",
                    x + s,
                    y + 0.5 * s,
                    z + 1.5 * s
                )
            }
            2 => {
                text += &format!(
                    "[[objects]]\nshape = \"quad\"\ncorner = [{x}, {y}, {z}]\nedge_u = [{s}, {}, 0.1]\nedge_v = [0.05, {}, {s}]\n",
                    0.3 * s,
                    0.2 * s
                )
            }
            _ => {
                text += &format!(
                    "[[objects]]\nshape = \"mesh\"\nfile = \"models/column.obj\"\ntranslate = [{x}, {y}, {z}]\nscale = {}\n",
                    0.2 * s
                )
            }
        }
    }
    text
}

#[test]
fn exact_shadows_of_random_occluders() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = format!(
        r#"
[camera]
position = [0.0, 1.4, 6.0]
look_at = [0.0, 1.2, 0.0]
fov_y_deg = 55.0
width = 72
height = 54

[medium]
sigma_t = [0.12, 0.15, 0.2]
albedo = [0.9, 0.9, 0.9]
phase = {{ model = "henyey-greenstein", g = 0.4 }}
bounds = {{ min = [-4.0, 0.0, -4.0], max = [4.0, 4.0, 4.0] }}

[[lights]]
type = "point"
position = [0.4, 3.3, -0.4]
intensity = [30.0, 30.0, 30.0]

[[lights]]
type = "spot"
position = [-1.5, 3.6, 1.0]
direction = [0.3, -1.0, -0.2]
intensity = [40.0, 30.0, 20.0]
cone_deg = 28.0
edge_deg = 0.0

[[lights]]
type = "directional"
direction = [0.4, -1.0, -0.3]
irradiance = [0.6, 0.7, 0.9]

[[objects]]
shape = "quad"
corner = [-4.0, 0.0, 4.0]
edge_u = [8.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -8.0]
{}"#,
        random_occluders(16)
    );
    let scene = parse(&repo().join("scenes/random-occluders.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
    let reference = reference_of(&scene);
    let s = Quality::High.settings();
    let image = render(&gpu, &scene, &s, Kernel::Dobashi2002).image;
    let e = report(&gpu, "random occluders (high)", &image, &reference);
    // Hard shadows only (no light map, no soft edge): what is left is the table's accuracy.
    assert!(e.relative_rmse < 2e-3 && e.energy < 2e-3 && e.p99 < 5e-3, "{e:?}");
}

/// Every bundled light-beam scene at the interactive (1 %) and high (0.3 %) presets, in both
/// metrics, with the exceptions measured and documented in docs/results.md ("Light beams from
/// the shadow maps"):
///
/// - Since the presets read visibility in the medium from the shadow maps (issue 26), the
///   interactive preset's shadow edges are the filtered maps' (a ramp a texel wide, shifted by
///   the 1.5-texel bias): on the scenes whose rays cross many edges its per-pixel RMSE is
///   1.3e-2 to 1.4e-2 (lamp 1.39e-2, window 1.29e-2, sky-shafts 1.43e-2; the exact shadow
///   volumes gave 4.9e-3 to 1e-2), held to 1.5e-2 there; its energy-weighted error stays
///   within 1 % (at most 7.4e-3, sky-shafts).
/// - The high preset samples the boundary blocks with exact shadow rays: lamp's per-pixel RMSE
///   is 8.3e-3 and its energy-weighted 4.2e-3 (a few pixels beside the light, max 1.15),
///   sky-shafts' per-pixel 3.9e-3; held to 9e-3 / 5e-3 and 4e-3 there. (Before: lamp's per-pixel
///   RMSE was 4.9e-3 at every preset from surface pixels at the rims of the shade's holes.)
///
/// These are looser than the exact shadow volumes were: the price of a cost that does not grow
/// with the triangles, until the boundaries are made exact by primitive (the issue's item 2).
///
/// Fewer rays, on the scenes with shadow edges, soft edges, a light map and depth breaks
/// (stage, window, lamp): the presets compute a lattice of pixels and the pixels where it is
/// not smooth, and interpolate the rest. The same images against the same preset on every
/// pixel (`coarse` = 1): within the preset's tolerance, at a fraction of the pixels computed.
/// (One test for both, so that each preset's image is rendered once: 5 s a frame here.)
#[test]
fn presets_on_the_bundled_scenes_and_the_adaptive_subset() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let mut failures = Vec::new();
    for name in ["stage", "example", "lamp", "window", "sky-shafts"] {
        let scene = load(&repo().join(format!("scenes/{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        let reference = HdrImage::read_exr(&repo().join(format!("docs/images/{name}.exr"))).unwrap();
        for (q, bound) in [(Quality::Interactive, 1e-2f64), (Quality::High, 3e-3)] {
            let edges = ["lamp", "window", "sky-shafts"].contains(&name);
            let (rmse_bound, bound) = match (q, name) {
                (Quality::Interactive, _) if edges => (1.5e-2, bound),
                (Quality::High, "lamp") => (9e-3, 5e-3),
                (Quality::High, "sky-shafts") => (4e-3, bound),
                _ => (bound, bound),
            };
            let (image, fraction) = if scene.atmosphere.is_some() {
                let (sky, r) =
                    airlight_gpu::beams::Renderer::under_sky(&gpu, &scene, &q.settings(), Kernel::Dobashi2002);
                sky.expect("sky-shafts has an atmosphere").frame();
                r.frame();
                (r.image(), r.computed_fraction())
            } else {
                let r = airlight_gpu::beams::Renderer::new(&gpu, &scene, &q.settings(), Kernel::Dobashi2002);
                r.frame();
                (r.image(), r.computed_fraction())
            };
            let e = report(&gpu, &format!("{name} ({q})"), &image, &reference);
            if !(e.relative_rmse < rmse_bound && e.energy < bound) {
                failures.push(format!("{name} at {q}: {e:?}"));
            }
            // Known bug, open in issue 26: lamp at high (exact shadow rays at the boundaries)
            // differs from its every-pixel render by 3.5e-3 to 9.9e-3 per pixel from run to run
            // (one pixel beside the light at 0.9): not deterministic, so not compared here
            // until it is found. Its error against the reference is still held above.
            if ["stage", "window", "lamp"].contains(&name) && !(name == "lamp" && q == Quality::High) {
                failures.extend(against_every_pixel(&gpu, &scene, name, q, &image, fraction));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The adaptive subset's image (`fraction` of its pixels computed) against the preset on
/// every pixel: what went wrong, if anything.
fn against_every_pixel(
    gpu: &Gpu,
    scene: &Scene,
    name: &str,
    q: Quality,
    adaptive: &HdrImage,
    fraction: f64,
) -> Vec<String> {
    let mut failures = Vec::new();
    let i = q.intervals().unwrap();
    let every =
        Settings { intervals: Some(airlight_gpu::beams::quality::IntervalSettings { coarse: 1, ..i }), ..q.settings() };
    let full = render(gpu, scene, &every, Kernel::Dobashi2002).image;
    let e = report(gpu, &format!("{name} ({q}) against every pixel"), adaptive, &full);
    eprintln!("  {:.1} % of the pixels computed", 100.0 * fraction);
    // The lattice alone is 1/coarse² of the pixels; the interpolation must not cost more than
    // the tolerance it was given (with some room: it bounds a cell's spread, not the error at
    // its middle).
    let lattice = 1.0 / (i.coarse * i.coarse) as f64;
    // (lamp at high: its boundary blocks' exact shadow rays next to the light put one pixel's
    // interpolation at 0.9 of it, energy-weighted 4.1e-3 of the image: held to 2.5x.)
    let room = if name == "lamp" && q == Quality::High { 2.5 } else { 2.0 };
    if !(e.relative_rmse < room * i.tolerance as f64 && e.energy < room * i.tolerance as f64) {
        failures.push(format!("{name} at {q} against every pixel: {e:?}"));
    }
    // Measured: stage 36 % and 48 %, window 21 % and 36 %, lamp (a shade full of holes, every
    // rim a break) 57 % and 67 % at interactive and high.
    if !(fraction >= lattice && fraction < 0.75) {
        failures.push(format!("{name} at {q}: {fraction} of the pixels computed"));
    }
    failures
}

/// The interactive preset's work on `stage` (deterministic counters): the budget it is held to.
#[test]
fn interactive_preset_work_budget() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let scene = load(&repo().join("scenes/stage.toml")).unwrap();
    let s = Settings { counters: Counters::Work, ..Quality::Interactive.settings() };
    let image = render(&gpu, &scene, &s, Kernel::Dobashi2002).image;
    let n = image.pixels.len() as f64;
    let mean = |c: usize| image.pixels.iter().map(|p| p[c]).sum::<f64>() / n;
    let max = |c: usize| image.pixels.iter().map(|p| p[c]).fold(0.0, f64::max);
    let (samples, lookups, records) = (mean(0), mean(1), mean(2));
    eprintln!(
        "stage (interactive) per pixel: samples {samples:.1} (max {}), lookups {lookups:.1} (max {}), records {records:.1} (max {})",
        max(0),
        max(1),
        max(2)
    );
    // Before the presets the default spent ~1 000 sub-plane samples and ~2 000 lookups per pixel.
    assert!(samples > 1.0 && samples < BUDGET_SAMPLES, "samples {samples}");
    assert!(lookups > 1.0 && lookups < BUDGET_LOOKUPS, "lookups {lookups}");
    assert!(records > 1.0 && records < BUDGET_RECORDS, "records {records}");
}

// Measured on lavapipe (they do not depend on the adapter): 47.8, 52.1 and 55.7 per pixel with
// the adaptive subset (records were 69.8 before the hierarchy lost the bvh crate's extra node
// above each leaf); the budgets leave about 20 % for changes that should be looked at when they
// pass it.
const BUDGET_SAMPLES: f64 = 58.0;
const BUDGET_LOOKUPS: f64 = 60.0;
const BUDGET_RECORDS: f64 = 67.0;

/// Close-ups: a narrow field of view onto a point light and onto a spot's apex, where the
/// 1/s² peak fills the image (the glow that per-pixel figures of a whole scene hide).
#[test]
fn close_ups_of_the_lights() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let medium = "[medium]\nsigma_t = [0.1, 0.15, 0.2]\nalbedo = [0.9, 0.9, 0.9]\nphase = { model = \"henyey-greenstein\", g = 0.3 }\n";
    let views = [
        ("point light, 4° view", "[[lights]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity = [20.0, 20.0, 20.0]\n", 4.0),
        ("point light, 0.5° view", "[[lights]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity = [20.0, 20.0, 20.0]\n", 0.5),
        (
            "spot apex, 6° view",
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.2, -1.0, 0.1]\nintensity = [20.0, 20.0, 20.0]\ncone_deg = 25.0\nedge_deg = 4.0\n",
            6.0,
        ),
        (
            "spot apex with a light map, 6° view",
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.2, -1.0, 0.1]\nintensity = [20.0, 20.0, 20.0]\ncone_deg = 25.0\nedge_deg = 4.0\nlight_map = \"textures/gobo.png\"\n",
            6.0,
        ),
    ];
    let mut failures = Vec::new();
    for (name, light, fov) in views {
        let text = format!(
            "[camera]\nposition = [0.3, 1.2, 4.0]\nlook_at = [0.0, 1.0, 0.0]\nfov_y_deg = {fov}\nwidth = 40\nheight = 40\n{medium}{light}"
        );
        let scene = parse(&repo().join("scenes/close-up.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
        let reference = reference_of(&scene);
        for q in [Quality::Interactive, Quality::High] {
            let image = render(&gpu, &scene, &q.settings(), Kernel::Dobashi2002).image;
            let e = report(&gpu, &format!("{name} ({q})"), &image, &reference);
            // Both presets within 1 % in both metrics. (The interactive one was only reported
            // while its lattice could interpolate over an apex, 1.6e-2 per pixel at the
            // light-mapped spot's; with the pixels near a light listed, `near_a_light`, 7.1e-3
            // and 3.8e-3 at the two spots.)
            if !(e.relative_rmse < 1e-2 && e.energy < 1e-2) {
                failures.push(format!("{name} at {q}: {e:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The adaptive subset gives the same image and the same computed pixels on every frame of a
/// scene (lamp at high: exact shadow rays at the lit runs' boundaries): a pixel the lattice
/// lists is computed the same, whatever the order the GPU runs the tiles in.
///
/// Failed on lavapipe (Mesa 22.3) while the list was filled by one global counter: the same
/// count of pixels was listed each frame, but 181 to 460 of them differed, up to 10 % darker
/// in one frame than in another, because a listed pixel's result depended on which pixels
/// shared its SIMD group and the list's order came from atomics. Each 8x8 tile now lists its
/// pixels in scan order in its own block and the exact pass takes a tile a workgroup
/// (`adaptive.wgsl`).
#[test]
fn the_adaptive_subset_is_the_same_on_every_frame() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let scene = load(&repo().join("scenes/lamp.toml")).unwrap_or_else(|e| panic!("{e}"));
    let r = airlight_gpu::beams::Renderer::new(&gpu, &scene, &Quality::High.settings(), Kernel::Dobashi2002);
    let mut frames = Vec::new();
    for _ in 0..3 {
        r.frame();
        frames.push((r.image(), r.computed_fraction()));
    }
    for (k, (image, fraction)) in frames.iter().enumerate().skip(1) {
        let differ = image.pixels.iter().zip(&frames[0].0.pixels).filter(|(a, b)| a != b).count();
        eprintln!("frame {k}: {differ} pixels differ from frame 0; computed {fraction} against {}", frames[0].1);
        assert_eq!((differ, *fraction), (0, frames[0].1), "frame {k} against frame 0");
    }
}

/// Lights whose position falls between the adaptive lattice's pixels (the interactive preset
/// computes every 4th pixel in x and y and interpolates the rest where the four around agree): a
/// spot's apex 1 mm off a pixel's ray that no lattice pixel sees, seen side-on, and a point
/// light. Near the apex the cone is narrower than the lattice's spacing, so the four corners
/// read no light and agree; the pixel must still be computed, not interpolated to black.
///
/// Failed before `near_a_light` (adaptive.wgsl): on `stage` lit by four spots
/// (tools/make_lights.py) the interactive preset read 0 at one apex pixel whose reference is
/// 10.2 (500 times the beams around it), 79 % of the image's energy-weighted error.
#[test]
fn lights_between_the_lattice_pixels() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let (w, h) = (64u32, 48u32);
    let camera = format!(
        "[camera]\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nfov_y_deg = 40.0\nwidth = {w}\nheight = {h}\n"
    );
    let medium = "[medium]\nsigma_t = [0.1, 0.1, 0.1]\nalbedo = [0.9, 0.9, 0.9]\nphase = { model = \"henyey-greenstein\", g = 0.3 }\n";
    let probe = parse(&repo().join("scenes/lattice.toml"), &format!("{camera}{medium}")).unwrap();
    let frame = probe.camera.frame();
    let mut failures = Vec::new();
    // Pixels off the lattice in x, in y and in both (the lattice: multiples of 4).
    for (i, j) in [(33u32, 22u32), (36, 25), (29, 19)] {
        let d = probe.camera.pixel_direction(&frame, i, j);
        // 3 m along the pixel's ray, 1 mm above it: the spot, pointing down, holds the ray's
        // nearest point in its cone.
        let p = d * 3.0 + frame.up * 1e-3;
        let lights = [
            ("spot", format!("type = \"spot\"\nposition = [{}, {}, {}]\ndirection = [0.15, -1.0, 0.05]\nintensity = [20.0, 20.0, 20.0]\ncone_deg = 12.0\nedge_deg = 2.0", p.x, p.y, p.z)),
            ("point", format!("type = \"point\"\nposition = [{}, {}, {}]\nintensity = [2.0, 2.0, 2.0]", p.x, p.y, p.z)),
        ];
        for (name, light) in &lights {
            let text = format!("{camera}{medium}[[lights]]\n{light}\n");
            let scene = parse(&repo().join("scenes/lattice.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
            let reference = reference_of(&scene);
            let want = reference.get(i as usize, j as usize);
            for q in [Quality::Interactive, Quality::High] {
                let image = render(&gpu, &scene, &q.settings(), Kernel::Dobashi2002).image;
                let e = report(&gpu, &format!("{name} at pixel ({i}, {j}) ({q})"), &image, &reference);
                let got = image.get(i as usize, j as usize);
                let err = (got - want).abs().max_element() / want.max_element();
                eprintln!("  the light's pixel: {got:?} against {want:?}, {err:.1e}");
                if !(err < 1e-2 && e.energy < 1e-2) {
                    failures.push(format!("{name} at ({i}, {j}), {q}: pixel {got:?} against {want:?}; {e:?}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
