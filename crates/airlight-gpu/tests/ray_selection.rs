//! The CPU twin of the adaptive lattice (`airlight_core::ray_selection::lattice`, which
//! `airlight bench rays` sets against epipolar lines) against the GPU's own lattice
//! (`dobashi2002/adaptive.wgsl`): on the same scenes at the same preset the two integrate about
//! the same share of the pixels, so the study's lattice rows speak for the presets. The twin
//! reads the reference's f64 rays where the GPU reads its own f32 ones, so the shares may differ
//! by the few cells whose verdict sits on the tolerance: measured on lavapipe, within 1e-4 of
//! the pixels on all six (lamp, window and stage at both presets); held to 0.5 %. Lamp's point
//! light is in view, so the twin's `near_a_light` is held here too.

use airlight_core::ray_selection::lattice::{near_a_light, select, LatticeSettings};
use airlight_core::ray_selection::reference_rays::ReferenceRays;
use airlight_core::ray_selection::Seen;
use airlight_core::scene::load;
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::beams::{Kernel, Renderer};
use airlight_gpu::Gpu;
use std::path::Path;

#[test]
fn the_lattice_twin_integrates_what_the_gpu_integrates() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut failures = Vec::new();
    for (name, size) in [("lamp", (160, 120)), ("window", (180, 120)), ("stage", (100, 150))] {
        let mut scene = load(&repo.join(format!("scenes/{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        (scene.camera.width, scene.camera.height) = size;
        for q in [Quality::Interactive, Quality::High] {
            let settings = q.settings();
            let r = Renderer::new(&gpu, &scene, &settings, Kernel::Dobashi2002);
            r.frame();
            let on_gpu = r.computed_fraction();
            let knobs = q.intervals().expect("a lit-interval preset");
            let s = LatticeSettings {
                coarse: knobs.coarse as usize,
                tolerance: knobs.tolerance as f64,
                depth_tolerance: knobs.depth_tolerance as f64,
            };
            let singles = ReferenceRays::single_lights(&scene);
            let rays = ReferenceRays::new(&scene, &singles);
            let seen = Seen::of(&rays);
            let near = |i: usize, j: usize| near_a_light(&scene.camera, &scene.lights, s.coarse, i, j);
            let twin = select(&rays, &seen, s, &near);
            let on_cpu = twin.rays as f64 / (size.0 * size.1) as f64;
            eprintln!("{name} at {q}: GPU {on_gpu:.4}, CPU twin {on_cpu:.4} of the pixels integrated ({})", gpu.adapter_name());
            if (on_gpu - on_cpu).abs() > 0.005 {
                failures.push(format!("{name} at {q}: GPU {on_gpu:.4} against the twin's {on_cpu:.4}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
