//! The bundled scenes: they load (the format example verbatim), their assets agree, and their
//! shadowed pixels match a brute-force integral that finds shadows with shadow rays; the scenes
//! that tools/make_lights.py writes load and hold what it says.

use airlight_core::geometry::mesh::load_triangles;
use airlight_core::light::Light;
use airlight_core::quadrature::gauss_legendre;
use airlight_core::reference::Reference;
use airlight_core::scene::{load, Scene};
use airlight_core::Rgb;
use glam::DVec3;
use std::path::{Path, PathBuf};

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

#[test]
fn every_bundled_scene_loads_without_warnings() {
    for name in ["example", "stage", "window", "lamp"] {
        let s = load(&scenes().join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty(), "{name}: {:?}", s.warnings);
        assert!(!s.lights.is_empty() && !s.objects.is_empty());
    }
    // The example holds every light type and shape of the format.
    let s = load(&scenes().join("example.toml")).unwrap();
    assert_eq!((s.camera.width, s.camera.height), (300, 450));
    assert!(matches!(s.lights[0], Light::Spot { light_map: Some(_), .. }));
    assert!(matches!(s.lights[1], Light::Point { .. }));
    assert!(matches!(s.lights[2], Light::Directional { .. }));
    assert_eq!(s.objects.len(), 4);
}

#[test]
fn column_glb_and_obj_hold_the_same_triangles() {
    let a = load_triangles(&scenes().join("models/column.glb"), "file").unwrap();
    let b = load_triangles(&scenes().join("models/column.obj"), "file").unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        for k in 0..3 {
            assert!((x[k] - y[k]).length() < 1e-6);
        }
    }
}

/// The in-scattered radiance along a ray by Gauss-Legendre on many panels in `t`, with the
/// visibility of each light found by a shadow ray through the BVH at every node (no shadow
/// volumes, no substitution, no cuts). Only for rays that end on a surface inside the medium.
fn brute_force(r: &Reference, o: DVec3, d: DVec3, panels: usize) -> Rgb {
    let s: &Scene = r.scene;
    let m = &s.medium;
    let hit = r.geometry.closest_hit(o, d, 0.0, f64::INFINITY).expect("the ray ends on a surface");
    let (t0, t1) = m.ray_interval(o, d).unwrap();
    let t1 = t1.min(hit.t);
    let mut total = Rgb::ZERO;
    for c in 0..3 {
        total[c] = gauss_legendre(
            |t| {
                let x = o + t * d;
                let mut sum = 0.0;
                for light in &s.lights {
                    let (e, w, s_med) = match light {
                        Light::Point { position, .. } | Light::Spot { position, .. } => {
                            let dist = (x - *position).length();
                            let w = (x - *position) / dist;
                            if r.geometry.occluded(x, -w, 1e-9, dist) {
                                continue;
                            }
                            (light.emitted(w, x)[c] / (dist * dist), w, m.length_inside(*position, x))
                        }
                        Light::Directional { frame, .. } => {
                            if r.geometry.occluded(x, -frame.forward, 1e-9, f64::INFINITY) {
                                continue;
                            }
                            (
                                light.emitted(frame.forward, x)[c],
                                frame.forward,
                                m.directional_path_inside(x, frame.forward),
                            )
                        }
                    };
                    sum += m.sigma_s()[c] * m.phase.eval(-w.dot(d)) * e * (-m.sigma_t[c] * ((t - t0) + s_med)).exp();
                }
                sum
            },
            t0,
            t1,
            panels,
        );
    }
    total
}

fn check_pixels(name: &str, pixels: &[(u32, u32)]) {
    let s = load(&scenes().join(format!("{name}.toml"))).unwrap();
    let r = Reference::new(&s, 1e-6);
    let f = s.camera.frame();
    for &(i, j) in pixels {
        let d = s.camera.pixel_direction(&f, i, j);
        let o = s.camera.position;
        let got = r.radiance(o, d).scattered;
        let want = brute_force(&r, o, d, 100_000);
        let err = (got - want).abs().max_element() / want.max_element();
        // Gauss-Legendre in t converges only linearly across each shadow edge: 2e-3 is its
        // accuracy here, not the reference's.
        assert!(err < 2e-3, "{name} pixel ({i}, {j}): in-scattering {got:?} vs brute force {want:?} ({err:e})");
        assert!(want.max_element() > 0.0);
    }
}

#[test]
fn lamp_beams_through_the_shade_match_brute_force() {
    // Rays through the beams escaping the shade's holes and its open bottom.
    check_pixels("lamp", &[(200, 120), (150, 60), (260, 100), (200, 230), (120, 200)]);
}

#[test]
fn window_beam_through_bars_and_coloured_panes_matches_brute_force() {
    check_pixels("window", &[(190, 180), (220, 200), (250, 230), (170, 150)]);
}

/// The atmosphere scenes: the example loads verbatim and equals the Earth preset; the
/// bundled skies load; bad atmosphere fields are named.
#[test]
fn atmosphere_scenes_load_and_bad_fields_are_named() {
    use airlight_core::atmosphere::{Atmosphere, Sun};
    use airlight_core::scene::parse;
    let s = load(&scenes().join("sky-example.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.atmosphere, Some(Atmosphere::earth()));
    let sun = s.sun.unwrap();
    assert!((sun.direction - Sun::direction_from(20.0, 0.0)).length() < 1e-15);
    assert_eq!(sun, Atmosphere::earth_sun(sun.direction));
    for name in ["sky-noon", "sunset", "twilight", "earth-from-space"] {
        let s = load(&scenes().join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty() && s.atmosphere.is_some(), "{name}: {:?}", s.warnings);
    }
    let camera =
        "[camera]\nposition = [0.0, 2.0, 0.0]\nlook_at = [0.0, 2.0, -1.0]\nfov_y_deg = 60.0\nwidth = 8\nheight = 8\n";
    let path = scenes().join("bad.toml");
    for (body, field, says) in [
        ("[atmosphere]\npreset = \"earth\"\nmie = { scattering = [5e-6, 5e-6, 5e-6] }\n[sun]\nelevation_deg = 10.0\n", "atmosphere.mie.extinction", ">="),
        ("[atmosphere]\npreset = \"earth\"\ntop_radius = 6000000.0\n[sun]\nelevation_deg = 10.0\n", "atmosphere.top_radius", "greater"),
        ("[atmosphere]\npreset = \"mars\"\n[sun]\nelevation_deg = 10.0\n", "atmosphere.preset", "earth"),
        ("[atmosphere]\nbottom_radius = 6360000.0\n[sun]\nelevation_deg = 10.0\n", "atmosphere.top_radius", "without a preset"),
        ("[atmosphere]\npreset = \"earth\"\n", "sun", "required"),
        ("[atmosphere]\npreset = \"earth\"\n[sun]\nelevation_deg = 10.0\n[[lights]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n", "lights", "the sun is its light"),
        ("[atmosphere]\npreset = \"earth\"\n[sun]\nelevation_deg = 95.0\n", "sun.elevation_deg", "[-90, 90]"),
        ("[atmosphere]\npreset = \"earth\"\nmie = { phase = { model = \"henyey-greenstein\" } }\n[sun]\nelevation_deg = 10.0\n", "atmosphere.mie.phase.g", "required"),
    ] {
        let e = parse(&path, &format!("{camera}{body}")).expect_err(body).to_string();
        assert!(e.contains(field) && e.contains(says), "{body}: {e}");
    }
}

/// `tools/make_lights.py` (the scenes of docs/results.md's table of cost against the lights):
/// each scene loads without warnings, holds N spots whose intensities sum to the tool's 300 W/sr
/// in red, each aimed down at the stage with a light map, and `stage`'s occluders. Skipped,
/// saying so, where python3 is absent.
#[test]
fn make_lights_writes_stage_with_n_spots() {
    let dir = std::env::temp_dir().join(format!("airlight-make-lights-{}", std::process::id()));
    let tool = scenes().join("../tools/make_lights.py");
    let run = std::process::Command::new("python3").arg(&tool).args(["--ladder", "1,3,8", "--dir"]).arg(&dir).output();
    let Ok(out) = run else {
        eprintln!("skipped: python3 not found");
        return;
    };
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stage = load(&scenes().join("stage.toml")).unwrap();
    for n in [1usize, 3, 8] {
        let s = load(&dir.join(format!("stage-lights-{n}.toml"))).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty(), "{n}: {:?}", s.warnings);
        assert_eq!((s.lights.len(), s.objects.len()), (n, stage.objects.len()));
        let mut red = 0.0;
        for l in &s.lights {
            let Light::Spot { intensity, frame, light_map, .. } = l else { panic!("{n}: {l:?} is not a spot") };
            red += intensity.x;
            assert!(frame.forward.y < -0.8 && light_map.is_some(), "{n}: {l:?}");
        }
        assert!((red - 300.0).abs() < 1e-6, "{n} spots: {red} W/sr in red");
    }
    std::fs::remove_dir_all(&dir).ok();
}
