//! Visibility in the medium from the shadow maps (`dobashi2002/map_walk.wgsl`, the presets'
//! lit runs) on whatever GPU is present (lavapipe in CI):
//!
//! - Real meshes: `lamp`'s shade cut into 1.28 million triangles (every triangle into 64 x 64
//!   in its own plane, so the picture is the same) against the CPU reference of the shade's 312,
//!   within the preset's 1 %, where the shadow-volume path lost 11 % of the light; its work per
//!   pixel (pyramid blocks, boundaries, lookups) the same as at 312 triangles.
//! - The walk against the exact shadow volumes (`--visibility volumes`) on a mesh scene: lit
//!   runs from the hierarchy against exact shadow runs, ray by ray (pixel by pixel); and the
//!   boundary blocks clipped against the primitives of the ID maps against the same, closer
//!   than the filtered lookups get.
//! - Apex rays: rays passing 10 µm to 10 cm from a point light and a spot's position, inside
//!   its cone and just outside it, against the reference.
//! - Lights the objects do not shadow (`shadows = false`) on every path, against the reference.

use airlight_core::image::HdrImage;
use airlight_core::metrics::compare;
use airlight_core::reference::Reference;
use airlight_core::scene::{load, parse, ObjectShape, Scene};
use airlight_gpu::beams::quality::{Boundaries, IntervalSettings, Quality, Visibility};
use airlight_gpu::beams::{render, Counters, Kernel, Renderer, Settings};
use airlight_gpu::Gpu;
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn reference_of(scene: &Scene) -> HdrImage {
    Reference::new(scene, 1e-4).render(&AtomicBool::new(false), &|_| {}).unwrap().image
}

/// The point k/n of the way along the edge (p, q), computed from the edge's lesser end so that
/// the two triangles sharing the edge get the same point, bit for bit.
fn on_edge(p: DVec3, q: DVec3, k: usize, n: usize) -> DVec3 {
    if p.to_array() < q.to_array() {
        p + (q - p) * (k as f64 / n as f64)
    } else {
        q + (p - q) * ((n - k) as f64 / n as f64)
    }
}

/// Each triangle cut into n² in its own plane (a barycentric grid; tools/make_shade.py's rule),
/// the winding kept.
fn subdivide(triangles: &[[DVec3; 3]], n: usize) -> Vec<[DVec3; 3]> {
    let mut out = Vec::with_capacity(triangles.len() * n * n);
    for &[a, b, c] in triangles {
        let at = |u: usize, v: usize| -> DVec3 {
            match (u, v) {
                (0, 0) => a,
                (u, 0) if u == n => b,
                (0, v) if v == n => c,
                (u, 0) => on_edge(a, b, u, n),
                (0, v) => on_edge(a, c, v, n),
                (u, v) if u + v == n => on_edge(b, c, v, n),
                (u, v) => a + (b - a) * (u as f64 / n as f64) + (c - a) * (v as f64 / n as f64),
            }
        };
        for v in 0..n {
            for u in 0..n - v {
                out.push([at(u, v), at(u + 1, v), at(u, v + 1)]);
                if u + v + 1 < n {
                    out.push([at(u + 1, v), at(u + 1, v + 1), at(u, v + 1)]);
                }
            }
        }
    }
    out
}

/// `lamp` at `width` x `height` with its shade's triangles cut n² each.
fn lamp(n: usize, width: u32, height: u32) -> Scene {
    let mut scene = load(&repo().join("scenes/lamp.toml")).unwrap();
    scene.camera.width = width;
    scene.camera.height = height;
    for o in &mut scene.objects {
        if let ObjectShape::Mesh { triangles, .. } = &mut o.shape {
            *triangles = subdivide(triangles, n);
        }
    }
    scene
}

fn triangles(scene: &Scene) -> usize {
    scene
        .objects
        .iter()
        .map(|o| if let ObjectShape::Mesh { triangles, .. } = &o.shape { triangles.len() } else { 0 })
        .sum()
}

/// Per-pixel counts of a counters render, means over the pixels and the largest, per channel.
/// (All four channels, read from the image buffer: an `HdrImage` keeps three.)
fn counts(gpu: &Gpu, scene: &Scene, q: Quality, set: Counters) -> ([f64; 4], [f64; 4]) {
    let s = Settings { counters: set, ..q.settings() };
    let r = Renderer::new(gpu, scene, &s, Kernel::Dobashi2002);
    r.frame();
    let bytes = airlight_gpu::readback::read_buffer(gpu, r.image_buffer());
    let all: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
    let (w, h, stride) = (scene.camera.width as usize, scene.camera.height as usize, r.row_stride() as usize);
    let pixels: Vec<[f64; 4]> = (0..h).flat_map(|y| all[y * stride..][..w].iter().map(|p| p.map(f64::from))).collect();
    let n = pixels.len() as f64;
    let mean = [0, 1, 2, 3].map(|c| pixels.iter().map(|p| p[c]).sum::<f64>() / n);
    let max = [0, 1, 2, 3].map(|c| pixels.iter().map(|p| p[c]).fold(0.0, f64::max));
    (mean, max)
}

/// Per-pixel work of a counters render: (samples, lookups, blocks) means over the pixels.
fn work(gpu: &Gpu, scene: &Scene, q: Quality) -> [f64; 3] {
    let (mean, _) = counts(gpu, scene, q, Counters::Work);
    [mean[0], mean[1], mean[2]]
}

/// The same picture from 312 and from 1.28 million triangles: within 1 % of the reference in
/// both metrics at the interactive preset, and the same work per pixel.
#[test]
fn a_million_triangles_cost_what_three_hundred_do() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let (w, h) = (64, 48);
    let coarse = lamp(1, w, h);
    let fine = lamp(64, w, h);
    assert_eq!((triangles(&coarse), triangles(&fine)), (312, 312 * 64 * 64));
    let reference = reference_of(&coarse);
    let mut failures = Vec::new();
    for (name, scene) in [("312 triangles", &coarse), ("1.28 M triangles", &fine)] {
        let image = render(&gpu, scene, &Quality::Interactive.settings(), Kernel::Dobashi2002).image;
        let e = compare(&image, &reference);
        eprintln!(
            "lamp, {name} (interactive): relative RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e}",
            e.relative_rmse, e.energy, e.p99, e.max
        );
        // The preset's bound is 1 % in both metrics, with lamp's exception of the rims of the
        // shade's holes in the per-pixel figure (tests/intervals.rs): held at the bound here
        // too, at this size.
        if !(e.energy < 1e-2 && e.relative_rmse < 1e-2) {
            failures.push(format!("{name}: {e:?}"));
        }
    }
    let (a, b) = (work(&gpu, &coarse, Quality::Interactive), work(&gpu, &fine, Quality::Interactive));
    eprintln!(
        "per pixel at 312 / 1.28 M triangles: samples {:.1} / {:.1}, lookups {:.1} / {:.1}, blocks {:.1} / {:.1}",
        a[0], b[0], a[1], b[1], a[2], b[2]
    );
    // The work is the shadow maps', which the tessellation does not change (up to the
    // rasteriser's rounding on shared edges): within 5 % on every counter.
    for c in 0..3 {
        if !((b[c] - a[c]).abs() <= 0.05 * a[c] + 0.5) {
            failures.push(format!("counter {c}: {} at 312 triangles, {} at 1.28 M", a[c], b[c]));
        }
    }
    // The boundary blocks' clip is bounded whatever the mesh: at most MAX_CLIPPED (16, one a
    // texel of the 4 x 4 around the block) primitives a clipped block, and no shadow run joined
    // (light lost). Below 2^24 primitives every block is clipped, none sampled.
    let edges: Vec<_> = [&coarse, &fine].map(|s| counts(&gpu, s, Quality::Interactive, Counters::Edges)).into();
    for (name, (mean, max)) in ["312 triangles", "1.28 M triangles"].iter().zip(&edges) {
        eprintln!(
            "{name}: boundary blocks clipped {:.2}, primitives clipped {:.2}, blocks sampled instead {:.2} per pixel \
             (max {:.0} / {:.0} / {:.0}), shadow runs joined at most {:.0}",
            mean[0], mean[1], mean[2], max[0], max[1], max[2], max[3]
        );
        if !(mean[1] <= 16.0 * mean[0] && max[3] == 0.0 && mean[0] + mean[2] > 0.0) {
            failures.push(format!("{name}: the clip's counts out of bounds: mean {mean:?}, max {max:?}"));
        }
    }
    // Both meshes are far below 2^24 primitives: no block is sampled.
    let (coarse_mean, _) = edges[0];
    for (name, (mean, _)) in ["312 triangles", "1.28 M triangles"].iter().zip(&edges) {
        if mean[2] != 0.0 {
            failures.push(format!("{name}: {:.3} blocks a pixel sampled instead of clipped", mean[2]));
        }
    }
    // The clip and the sampling together decide every boundary block the walk returned that
    // lies in a face (a pixel's blocks the same at either count, within 5 %).
    let (fine_mean, _) = edges[1];
    let decided = [coarse_mean[0] + coarse_mean[2], fine_mean[0] + fine_mean[2]];
    if !((decided[1] - decided[0]).abs() <= 0.05 * decided[0] + 0.5) {
        failures.push(format!("boundary blocks decided: {} at 312 triangles, {} at 1.28 M", decided[0], decided[1]));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Lit runs from the pyramid's walk against exact shadow runs from the shadow volumes, ray by
/// ray, on `lamp` (a mesh whose holes cut every ray into many runs) at 16 x 16 subdivision (80 k
/// triangles, few enough for the volumes' 32 runs), at the high preset: its boundary blocks
/// clipped against the primitives of the ID maps, so the two
/// agree closely everywhere but where a ray grazes an edge.
#[test]
fn the_walk_against_exact_shadow_runs_on_a_mesh() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let scene = lamp(16, 64, 48);
    let every = |visibility| Settings {
        intervals: Quality::High.intervals().map(|i| IntervalSettings { visibility, coarse: 1, ..i }),
        ..Quality::High.settings()
    };
    let maps = render(&gpu, &scene, &every(Visibility::ShadowMaps), Kernel::Dobashi2002).image;
    let volumes = render(&gpu, &scene, &every(Visibility::ShadowVolumes), Kernel::Dobashi2002).image;
    let e = compare(&maps, &volumes);
    eprintln!(
        "lamp, 80 k triangles, maps against volumes: relative RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e}",
        e.relative_rmse, e.energy, e.p99, e.max
    );
    assert!(e.energy < 3e-3 && e.relative_rmse < 1e-2 && e.p99 < 3e-2, "{e:?}");
}

/// The boundary blocks clipped against the shadow volumes of the primitives the ID maps list
/// (the interactive preset's `Boundaries::Clipped`) against the exact shadow volumes, every
/// pixel computed, on `lamp` at 312 and 4 992 triangles (a few texels a triangle: every block's
/// primitives fit the clip): the clip puts each edge where the volumes do, so it is several
/// times closer to them than the filtered lookups (a ramp a texel wide, shifted by the bias),
/// and close in both metrics.
#[test]
fn clipped_boundaries_against_exact_shadow_runs() {
    let Some(gpu) = Gpu::for_tests() else { return };
    for n in [1, 4] {
        let scene = lamp(n, 64, 48);
        let every = |visibility, boundaries| Settings {
            intervals: Quality::Interactive.intervals().map(|i| IntervalSettings {
                visibility,
                boundaries,
                coarse: 1,
                ..i
            }),
            ..Quality::Interactive.settings()
        };
        let volumes =
            render(&gpu, &scene, &every(Visibility::ShadowVolumes, Boundaries::Lookups), Kernel::Dobashi2002).image;
        let mut errors = Vec::new();
        for b in [Boundaries::Clipped, Boundaries::Lookups] {
            let image = render(&gpu, &scene, &every(Visibility::ShadowMaps, b), Kernel::Dobashi2002).image;
            let e = compare(&image, &volumes);
            eprintln!(
                "lamp, {} triangles, maps ({b:?}) against volumes: relative RMSE {:.2e}, energy {:.2e}, p99 {:.2e}, max {:.2e}",
                triangles(&scene),
                e.relative_rmse,
                e.energy,
                e.p99,
                e.max
            );
            errors.push(e);
        }
        let (clipped, lookups) = (&errors[0], &errors[1]);
        assert!(clipped.energy < 1e-3 && clipped.relative_rmse < 3e-3 && clipped.p99 < 1e-2, "{clipped:?}");
        assert!(
            clipped.relative_rmse < 0.5 * lookups.relative_rmse && clipped.energy < lookups.energy,
            "clipped {clipped:?} against lookups {lookups:?}"
        );
    }
}

/// Rays through the image's one pixel pass `v` from a light 0.5 m ahead of the camera: a point
/// light, a spot pointing across the ray (lit for |τ| < v tan 20° about the foot of the
/// perpendicular), the same spot turned 0.5° past its cone out of the ray's plane (unlit), and
/// the case (4 mm from the apex, 3 mm inside the cone). The camera and light are placed
/// so that the ray is exact in f32 (o = 0, d = -z), so what is measured is the method.
#[test]
fn apex_rays_from_ten_microns_to_ten_centimetres() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let medium = "[medium]\nsigma_t = [0.1, 0.15, 0.2]\nalbedo = [0.9, 0.9, 0.9]\nphase = { model = \"henyey-greenstein\", g = 0.3 }\n";
    let camera =
        "[camera]\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nfov_y_deg = 1.0\nwidth = 1\nheight = 1\n";
    let mut failures = Vec::new();
    for v in [1e-5, 1e-4, 1e-3, 1e-2, 1e-1] {
        let (cone, past) = (20.0f64, 20.5f64.to_radians());
        let lights = [
            ("point", format!("type = \"point\"\nposition = [{v}, 0.0, -0.5]\nintensity = [1.0, 1.0, 1.0]")),
            (
                "spot across the ray",
                format!("type = \"spot\"\nposition = [{v}, 0.0, -0.5]\ndirection = [-1.0, 0.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\ncone_deg = {cone}\nedge_deg = 2.0"),
            ),
            (
                "spot just outside",
                format!(
                    "type = \"spot\"\nposition = [{v}, 0.0, -0.5]\ndirection = [{}, {}, 0.0]\nintensity = [1.0, 1.0, 1.0]\ncone_deg = {cone}\nedge_deg = 2.0",
                    -past.cos(),
                    past.sin()
                ),
            ),
        ];
        for (name, light) in &lights {
            let text = format!("{camera}{medium}[[lights]]\n{light}\n");
            let scene = parse(&repo().join("scenes/apex.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
            let want = reference_of(&scene).pixels[0];
            for q in [Quality::Interactive, Quality::High] {
                let got = render(&gpu, &scene, &q.settings(), Kernel::Dobashi2002).image.pixels[0];
                let scale = want.max_element().max(1e-30);
                let err = (got - want).abs().max_element() / scale;
                eprintln!("{name}, v = {v:e} m ({q}): {got:?} against {want:?}, {err:.1e}");
                let ok = if *name == "spot just outside" {
                    got.max_element() <= 1e-6 && want.max_element() <= 1e-6
                } else {
                    err < 1e-2
                };
                if !ok {
                    failures.push(format!("{name}, v = {v:e} ({q}): {got:?} against {want:?}"));
                }
            }
        }
    }
    // The ray: 4 mm from a spot's position, 3 mm inside its cone (the cone's axis tilted
    // so that the ray's nearest point sees it at 3 mm / 4 mm short of the edge).
    let text = format!(
        "{camera}{medium}[[lights]]\ntype = \"spot\"\nposition = [0.004, 0.0, -0.5]\ndirection = [-1.0, 0.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\ncone_deg = 36.87\nedge_deg = 0.0\n"
    );
    let scene = parse(&repo().join("scenes/apex.toml"), &text).unwrap();
    let want = reference_of(&scene).pixels[0];
    for q in [Quality::Interactive, Quality::High] {
        let got = render(&gpu, &scene, &q.settings(), Kernel::Dobashi2002).image.pixels[0];
        let err = (got - want).abs().max_element() / want.max_element();
        eprintln!("spot, 4 mm from the apex, 3 mm inside ({q}): {got:?} against {want:?}, {err:.1e}");
        if !(err < 1e-2) {
            failures.push(format!("4 mm / 3 mm ({q}): {got:?} against {want:?}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Lights the objects do not shadow (`shadows = false`, Bevy's lights with their shadow maps
/// off): a point light inside the perforated shade whose holes it ignores, beside a spot whose
/// beam a sphere does shadow, against the CPU reference of the same file on every path that
/// reads visibility (the presets' walk, the exact sub-planes with their shadow rays at edges,
/// the shadow volumes, the ray marcher) and on the surfaces (exact shadow rays). The point
/// light's shadows change the picture (the reference with them differs by far more than the
/// tolerance), so a path that shadowed it anyway would fail. Turning the shadows on and off on a
/// built renderer draws the light's faces again and matches a fresh build; a moved object draws
/// again only the shadowed light's faces.
#[test]
fn lights_the_objects_do_not_shadow() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let text = |point_shadows: &str| {
        format!(
            "[camera]\nposition = [0.0, 1.2, 5.0]\nlook_at = [0.0, 1.0, 0.0]\nfov_y_deg = 50.0\nwidth = 48\nheight = 36\n\
             [medium]\nsigma_t = [0.1, 0.15, 0.2]\nalbedo = [0.9, 0.9, 0.9]\n\
             [[lights]]\ntype = \"point\"\nposition = [0.0, 1.6, 0.0]\nintensity = [20.0, 20.0, 20.0]\n{point_shadows}\
             [[lights]]\ntype = \"spot\"\nposition = [1.5, 3.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncone_deg = 20.0\n\
             edge_deg = 3.0\nintensity = [30.0, 30.0, 30.0]\n\
             [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n\
             [[objects]]\nshape = \"mesh\"\nfile = \"models/shade.obj\"\ntranslate = [0.0, 1.6, 0.0]\nscale = 0.5\n\
             [[objects]]\nshape = \"sphere\"\ncenter = [1.5, 2.0, 0.0]\nradius = 0.25\n"
        )
    };
    let path = repo().join("scenes/test.toml");
    let scene = parse(&path, &text("shadows = false\n")).unwrap_or_else(|e| panic!("{e}"));
    let shadowed = parse(&path, &text("")).unwrap();
    let reference = reference_of(&scene);
    let apart = compare(&reference_of(&shadowed), &reference);
    eprintln!("the point light's shadows: {:.2e} energy-weighted, {:.2e} per pixel", apart.energy, apart.relative_rmse);
    assert!(apart.energy > 0.1, "the shade must shadow the point light: {apart:?}");
    // ... and the sphere the spot, by more than the bounds below: a path that dropped every
    // light's shadows would fail too.
    let spot_free = text("shadows = false\n").replacen("edge_deg = 3.0\n", "edge_deg = 3.0\nshadows = false\n", 1);
    let spot_free = parse(&path, &spot_free).unwrap();
    assert!(!spot_free.lights[1].casts_shadows());
    let spot_apart = compare(&reference_of(&spot_free), &reference);
    eprintln!("the spot's shadows: {:.2e} energy-weighted, {:.2e} per pixel", spot_apart.energy, spot_apart.relative_rmse);
    assert!(spot_apart.energy > 4e-3, "the sphere must shadow the spot: {spot_apart:?}");

    let with = |q: Quality, visibility| Settings {
        intervals: q.intervals().map(|i| IntervalSettings { visibility, ..i }),
        ..q.settings()
    };
    let paths = [
        // (name, settings, kernel, bound on both metrics: the measured errors, 7e-5 to 4e-4 on
        // lavapipe, with a margin)
        ("interactive", with(Quality::Interactive, Visibility::ShadowMaps), Kernel::Dobashi2002, 5e-4),
        ("high", with(Quality::High, Visibility::ShadowMaps), Kernel::Dobashi2002, 5e-4),
        ("high, shadow volumes", with(Quality::High, Visibility::ShadowVolumes), Kernel::Dobashi2002, 5e-4),
        ("exact", Quality::Exact.settings(), Kernel::Dobashi2002, 2e-3),
        ("raymarch, 256 steps", Quality::High.settings(), Kernel::Raymarch { steps: 256, jitter: false, equiangular: true }, 2e-3),
    ];
    for (name, s, kernel, bound) in paths {
        let e = compare(&render(&gpu, &scene, &s, kernel).image, &reference);
        eprintln!(
            "{name}: energy {:.2e}, relative RMSE {:.2e}, p99 {:.2e}, max {:.2e} on {}",
            e.energy,
            e.relative_rmse,
            e.p99,
            e.max,
            gpu.adapter_name()
        );
        assert!(e.energy < bound && e.relative_rmse < bound, "{name}: {e:?}");
    }

    // On and off on a built renderer: the point light's 6 faces drawn again, the same frame as a
    // fresh build's.
    let s = Quality::Interactive.settings();
    let mut r = Renderer::new(&gpu, &shadowed, &s, Kernel::Dobashi2002);
    let (drawn, _) = r.set_lights(&scene).unwrap();
    assert_eq!(drawn, 6, "the point light's cube faces");
    r.frame();
    let fresh = Renderer::new(&gpu, &scene, &s, Kernel::Dobashi2002);
    fresh.frame();
    let m = compare(&r.image(), &fresh.image());
    assert!(m.max < 1e-5, "shadows turned off against a fresh build: {m:?}");
    // The sphere moved 5 cm: only the spot's one face sees it and is drawn again.
    let mut moved = scene.clone();
    if let ObjectShape::Sphere { center, .. } = &mut moved.objects[2].shape {
        center.x += 0.05;
    }
    let faces = r.set_objects(&moved, (DVec3::new(1.2, 1.7, -0.3), DVec3::new(1.85, 2.3, 0.3))).unwrap();
    assert_eq!(faces, 1, "only the shadowed spot's face");
}
