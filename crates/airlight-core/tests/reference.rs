//! The CPU reference against independent answers: closed forms through Sun et al.'s F,
//! brute-force quadrature, and analytically clipped shadows.

use airlight_core::light::spot_profile;
use airlight_core::phase::henyey_greenstein;
use airlight_core::quadrature::{gauss_legendre, sun_f};
use airlight_core::reference::Reference;
use airlight_core::scene::{parse, Scene};
use airlight_core::Rgb;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn scene(text: &str) -> Scene {
    // Assets resolve against the bundled scenes folder.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/test.toml");
    parse(&path, text).unwrap_or_else(|e| panic!("{e}"))
}

/// The closed form of method.md §2 for an isotropic point light, integrated over
/// `u' in [u, ∞)` (u measured from the foot of the perpendicular, v the distance to the ray):
/// `∫_u^∞ σ_s p e^{-σ (s + u' - u)} / s² du' = (2 σ_s p / v) e^{σ u} [F(σ v, π/2) - F(σ v, x'(u))]`
/// with `x'(u) = π/4 + atan(u / v) / 2`.
fn isotropic_tail(sigma_t: f64, sigma_s: f64, u: f64, v: f64) -> f64 {
    let p = 1.0 / (4.0 * PI);
    let x = FRAC_PI_4 + 0.5 * (u / v).atan();
    2.0 * sigma_s * p / v * (sigma_t * u).exp() * (sun_f(sigma_t * v, FRAC_PI_2) - sun_f(sigma_t * v, x))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn isotropic_point_light_equals_closed_form_through_sun_f() {
    let s = scene(
        r#"
        [camera]
        position = [0.0, 0.0, 0.0]
        look_at = [0.0, 0.0, -1.0]
        fov_y_deg = 30.0
        width = 5
        height = 5
        [medium]
        sigma_t = [0.05, 0.1, 0.4]
        albedo = [0.8, 0.5, 0.9]
        phase = { model = "isotropic" }
        [[lights]]
        type = "point"
        position = [0.0, 0.7, -5.0]
        intensity = [10.0, 20.0, 30.0]
        "#,
    );
    let r = Reference::new(&s, 1e-7);
    let img = r.render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    // Pixel (2, 2) of a 5 x 5 image looks straight along -z. The ray starts at u = -5 from the
    // foot of the perpendicular, v = 0.7, and c_k = 1.
    let got = img.get(2, 2);
    let sigma_t = [0.05, 0.1, 0.4];
    let sigma_s = [0.04, 0.05, 0.36];
    let intensity = [10.0, 20.0, 30.0];
    for c in 0..3 {
        let want = intensity[c] * isotropic_tail(sigma_t[c], sigma_s[c], -5.0, 0.7);
        assert!(rel(got[c], want) < 1e-6, "channel {c}: {} vs closed form {want}", got[c]);
    }
}

#[test]
fn half_space_shadow_clips_the_integral_analytically() {
    // A wall in the plane x = 0 for z <= 0 (a half-plane, 10 km wide), a light at (1, 0, -2),
    // and a ray along +z at x = -1: the segment from (-1, 0, z) to the light crosses x = 0 at
    // z' = (z - 2)/2, on the wall while z <= 2. The ray starts at z = -10, so it is lit for
    // t >= 12 only; the foot of the perpendicular is at t = 8 and v = 2.
    let s = scene(
        r#"
        [camera]
        position = [-1.0, 0.0, -10.0]
        look_at = [-1.0, 0.0, 0.0]
        fov_y_deg = 30.0
        width = 5
        height = 5
        [medium]
        sigma_t = [0.1, 0.1, 0.1]
        albedo = [0.7, 0.7, 0.7]
        [[lights]]
        type = "point"
        position = [1.0, 0.0, -2.0]
        intensity = [50.0, 50.0, 50.0]
        [[objects]]
        shape = "quad"
        corner = [0.0, -5000.0, -10000.0]
        edge_u = [0.0, 10000.0, 0.0]
        edge_v = [0.0, 0.0, 10000.0]
        "#,
    );
    let r = Reference::new(&s, 1e-7);
    let got = r.radiance(DVec3::new(-1.0, 0.0, -10.0), DVec3::Z).radiance.x;
    // ∫_{u=4}^∞ ... with e^{-σ t} = e^{-σ (u' + 8)}: the tail at u = 4 times e^{-σ 12}.
    let want = 50.0 * (-0.1f64 * 12.0).exp() * isotropic_tail(0.1, 0.07, 4.0, 2.0);
    assert!(rel(got, want) < 1e-6, "{got} vs clipped closed form {want}");
    // Without the wall the whole ray is lit: clearly more light.
    let unclipped = 50.0 * isotropic_tail(0.1, 0.07, -8.0, 2.0);
    assert!(got < 0.5 * unclipped);
}

/// Box intersection written out again for the brute force (slab test).
fn box_interval(o: DVec3, d: DVec3, min: DVec3, max: DVec3) -> (f64, f64) {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        let (n, f) = ((min[a] - o[a]) / d[a], (max[a] - o[a]) / d[a]);
        t0 = t0.max(n.min(f));
        t1 = t1.min(n.max(f));
    }
    (t0, t1)
}

#[test]
fn unshadowed_spot_pixel_equals_brute_force_quadrature() {
    // A spot with a soft edge, Henyey-Greenstein scattering, a bounded medium: the centre
    // pixel's ray crosses the cone and its edge.
    let s = scene(
        r#"
        [camera]
        position = [0.0, 1.0, 6.0]
        look_at = [0.0, 1.0, 0.0]
        fov_y_deg = 40.0
        width = 3
        height = 3
        [medium]
        sigma_t = [0.2, 0.3, 0.5]
        albedo = [0.9, 0.8, 0.7]
        phase = { model = "henyey-greenstein", g = 0.4 }
        bounds = { min = [-3.0, -1.0, -4.0], max = [3.0, 3.0, 4.0] }
        [[lights]]
        type = "spot"
        position = [0.6, 2.5, -0.5]
        direction = [-0.1, -1.0, 0.2]
        intensity = [40.0, 30.0, 20.0]
        cone_deg = 30.0
        edge_deg = 8.0
        "#,
    );
    let r = Reference::new(&s, 1e-7);
    let img = r.render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let got = img.get(1, 1);

    let o = DVec3::new(0.0, 1.0, 6.0);
    let d = DVec3::new(0.0, 0.0, -1.0);
    let l = DVec3::new(0.6, 2.5, -0.5);
    let axis = DVec3::new(-0.1, -1.0, 0.2).normalize();
    let (bmin, bmax) = (DVec3::new(-3.0, -1.0, -4.0), DVec3::new(3.0, 3.0, 4.0));
    let (t0, t1) = box_interval(o, d, bmin, bmax);
    let sigma_t = Rgb::new(0.2, 0.3, 0.5);
    let sigma_s = sigma_t * Rgb::new(0.9, 0.8, 0.7);
    let integrand = |t: f64, c: usize| {
        let x = o + t * d;
        let s = (x - l).length();
        let w = (x - l) / s;
        let profile = spot_profile(w.dot(axis).clamp(-1.0, 1.0).acos(), 30f64.to_radians(), 8f64.to_radians());
        // The light's path inside the box: from the light (inside) to x (inside) is all inside.
        let atten = (-sigma_t[c] * ((t - t0) + s)).exp();
        sigma_s[c] * henyey_greenstein(0.4, -w.dot(d)) * [40.0, 30.0, 20.0][c] * profile * atten / (s * s)
    };
    for c in 0..3 {
        let want = gauss_legendre(|t| integrand(t, c), t0, t1, 200_000);
        assert!(rel(got[c], want) < 1e-4, "channel {c}: {} vs brute force {want}", got[c]);
    }
}

#[test]
fn spot_cone_and_edge_profile_on_a_wall() {
    // The camera sits at the spot light and looks along its axis at a white wall 4 m away; the
    // pixel at angle θ from the axis sees the wall at distance 4/cos θ, lit at incidence θ:
    // L = (albedo/π) I profile(θ) cos³θ / 4².
    let s = scene(
        r#"
        [camera]
        position = [0.0, 0.0, 0.0]
        look_at = [0.0, 0.0, -1.0]
        fov_y_deg = 60.0
        width = 41
        height = 41
        [[lights]]
        type = "spot"
        position = [0.0, 0.0, 0.0]
        direction = [0.0, 0.0, -1.0]
        intensity = [100.0, 100.0, 100.0]
        cone_deg = 20.0
        edge_deg = 6.0
        [[objects]]
        shape = "quad"
        corner = [-10.0, -10.0, -4.0]
        edge_u = [20.0, 0.0, 0.0]
        edge_v = [0.0, 20.0, 0.0]
        albedo = [0.8, 0.8, 0.8]
        "#,
    );
    let r = Reference::new(&s, 1e-6);
    let img = r.render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let cam = s.camera;
    let frame = cam.frame();
    let mut seen_edge = false;
    for i in 20..41 {
        let d = cam.pixel_direction(&frame, i, 20);
        let theta = d.dot(DVec3::NEG_Z).acos();
        let profile = spot_profile(theta, 20f64.to_radians(), 6f64.to_radians());
        seen_edge |= profile > 0.0 && profile < 1.0;
        let want = 0.8 / PI * 100.0 * profile * theta.cos().powi(3) / 16.0;
        let got = img.get(i as usize, 20).x;
        assert!((got - want).abs() <= 1e-9 + 1e-9 * want, "pixel {i} at {:.2}°: {got} vs {want}", theta.to_degrees());
    }
    assert!(seen_edge, "some pixels must fall on the soft edge");
}

#[test]
fn light_map_is_projected_upright() {
    // A spot at the camera, with the same frame, projects textures/orientation.png (red
    // top-left, green top-right, blue bottom-left, white bottom-right) onto a wall; with the
    // field of view equal to the cone the image shows the map upright.
    let s = scene(
        r#"
        [camera]
        position = [0.0, 0.0, 0.0]
        look_at = [0.0, 0.0, -1.0]
        up = [0.0, 1.0, 0.0]
        fov_y_deg = 50.0
        width = 8
        height = 8
        [[lights]]
        type = "spot"
        position = [0.0, 0.0, 0.0]
        direction = [0.0, 0.0, -1.0]
        up = [0.0, 1.0, 0.0]
        intensity = [10.0, 10.0, 10.0]
        cone_deg = 25.0
        light_map = "textures/orientation.png"
        [[objects]]
        shape = "quad"
        corner = [-10.0, -10.0, -3.0]
        edge_u = [20.0, 0.0, 0.0]
        edge_v = [0.0, 20.0, 0.0]
        albedo = [1.0, 1.0, 1.0]
        "#,
    );
    let r = Reference::new(&s, 1e-4);
    let img = r.render(&AtomicBool::new(false), &|_| {}).unwrap().image;
    let colour = |i, j| {
        let p: Rgb = img.get(i, j);
        p / p.max_element()
    };
    let near = |a: Rgb, b: Rgb| (a - b).abs().max_element() < 0.05;
    assert!(near(colour(2, 2), Rgb::X), "top-left should be red: {:?}", colour(2, 2));
    assert!(near(colour(5, 2), Rgb::Y), "top-right should be green: {:?}", colour(5, 2));
    assert!(near(colour(2, 5), Rgb::Z), "bottom-left should be blue: {:?}", colour(2, 5));
    assert!(near(colour(5, 5), Rgb::ONE), "bottom-right should be white: {:?}", colour(5, 5));
}

#[test]
fn directional_light_in_a_bounded_medium_matches_closed_form() {
    // Light travelling straight down into a slab y in [0, 2]; a horizontal ray at height y
    // along the slab: s_in = 2 - y is constant, so L = σ_s p E e^{-σ (2 - y)} (1 - e^{-σ D}) / σ
    // over the D = 8 m the ray spends in the box.
    let s = scene(
        r#"
        [camera]
        position = [0.0, 0.5, 4.0]
        look_at = [0.0, 0.5, 0.0]
        fov_y_deg = 30.0
        width = 5
        height = 5
        [medium]
        sigma_t = [0.3, 0.3, 0.3]
        albedo = [0.6, 0.6, 0.6]
        phase = { model = "rayleigh" }
        bounds = { min = [-5.0, 0.0, -4.0], max = [5.0, 2.0, 4.0] }
        [[lights]]
        type = "directional"
        direction = [0.0, -1.0, 0.0]
        irradiance = [2.0, 2.0, 2.0]
        "#,
    );
    let r = Reference::new(&s, 1e-8);
    let got = r.radiance(DVec3::new(0.0, 0.5, 4.0), DVec3::NEG_Z).radiance.x;
    let (sigma, e) = (0.3f64, 2.0);
    // cos between travel (0,-1,0) and towards the viewer (0,0,1) is 0: p = 3/(16π).
    let want = 0.18 * 3.0 / (16.0 * PI) * e * (-sigma * 1.5).exp() * (1.0 - (-sigma * 8.0).exp()) / sigma;
    assert!(rel(got, want) < 1e-7, "{got} vs {want}");
}

#[test]
fn shadowed_surface_and_sphere_beam_shadow() {
    // A sphere between a point light and the floor: the floor point straight below it is in
    // shadow (only the ambient-free medium term remains), and a ray through the sphere's shadow
    // cone sees less light than the same ray with the sphere removed.
    let base = r#"
        [camera]
        position = [0.0, 2.0, 6.0]
        look_at = [0.0, 0.0, 0.0]
        fov_y_deg = 40.0
        width = 4
        height = 4
        [medium]
        sigma_t = [0.1, 0.1, 0.1]
        albedo = [0.5, 0.5, 0.5]
        [[lights]]
        type = "point"
        position = [0.0, 4.0, 0.0]
        intensity = [30.0, 30.0, 30.0]
        [[objects]]
        shape = "box"
        min = [-5.0, -0.1, -5.0]
        max = [5.0, 0.0, 5.0]
    "#;
    let with_sphere = format!("{base}\n[[objects]]\nshape = \"sphere\"\ncenter = [0.0, 2.0, 0.0]\nradius = 0.5\n");
    let a = scene(&with_sphere);
    let b = scene(base);
    let (ra, rb) = (Reference::new(&a, 1e-6), Reference::new(&b, 1e-6));
    // A ray from beside, horizontally through the shadow cone under the sphere at y = 1.
    let o = DVec3::new(-4.0, 1.0, 0.0);
    let la = ra.radiance(o, DVec3::X).radiance.x;
    let lb = rb.radiance(o, DVec3::X).radiance.x;
    assert!(la < lb * 0.95 && la > 0.0, "with sphere {la}, without {lb}");
    // Looking straight down at the floor below the sphere: the surface is in shadow, so only
    // in-scattering above it remains, which is less than the lit floor's radiance.
    let down = DVec3::new(0.0, -1.0, 0.0);
    let sa = ra.radiance(DVec3::new(0.0, 1.0, 0.0), down).radiance.x;
    let sb = rb.radiance(DVec3::new(0.0, 1.0, 0.0), down).radiance.x;
    let lit_floor = 0.5 / PI * 30.0 / 16.0 * (-0.1f64 * 4.0).exp() * (-0.1f64 * 1.0).exp();
    assert!(sb > lit_floor && sa < lit_floor * 0.2, "shadowed {sa}, lit {sb}, floor term {lit_floor}");
}

/// A light the objects do not shadow (`shadows = false`): every ray that misses the blocker sees
/// exactly what it sees with the blocker taken away, in the haze and on the floor in the
/// blocker's shadow, for each kind of light; with shadows on, the same rays see at least 1 %
/// less (the directional light's shadow crosses the haze ray for 0.8 m of its length only).
#[test]
fn a_light_without_shadows_sees_through_the_objects() {
    let medium = "[medium]\nsigma_t = [0.2, 0.2, 0.2]\nalbedo = [0.9, 0.9, 0.9]\n";
    let camera = "[camera]\nposition = [0.0, 1.0, 6.0]\nlook_at = [0.0, 1.0, 0.0]\nfov_y_deg = 50.0\nwidth = 8\nheight = 8\n";
    let floor = "[[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\n";
    let blocker = "[[objects]]\nshape = \"box\"\nmin = [-0.4, 1.2, -0.4]\nmax = [0.4, 1.3, 0.4]\n";
    let lights = [
        "type = \"point\"\nposition = [0.0, 1.6, 0.0]\nintensity = [10.0, 10.0, 10.0]\n",
        "type = \"spot\"\nposition = [0.0, 1.6, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncone_deg = 50.0\nintensity = [10.0, 10.0, 10.0]\n",
        "type = \"directional\"\ndirection = [0.0, -1.0, 0.0]\nirradiance = [2.0, 2.0, 2.0]\n",
    ];
    let o = DVec3::new(0.0, 1.0, 6.0);
    // To the floor under the blocker, and into the haze under it: both pass below the blocker.
    let rays = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.1, 0.0, 0.2), DVec3::new(0.0, 0.6, -3.0)].map(|p| (p - o).normalize());
    for light in lights {
        let text = |shadows: &str, objects: &str| format!("{camera}{medium}[[lights]]\n{light}{shadows}{floor}{objects}");
        let without = scene(&text("shadows = false\n", blocker));
        let taken_away = scene(&text("", ""));
        let shadowed = scene(&text("", blocker));
        assert!(!without.lights[0].casts_shadows() && shadowed.lights[0].casts_shadows());
        let (a, b, c) = (Reference::new(&without, 1e-6), Reference::new(&taken_away, 1e-6), Reference::new(&shadowed, 1e-6));
        for d in rays {
            let (x, y, z) = (a.radiance(o, d).radiance, b.radiance(o, d).radiance, c.radiance(o, d).radiance);
            assert!(rel(x.x, y.x) < 1e-5, "{light}: without shadows {x}, blocker taken away {y}");
            assert!(z.x < 0.99 * y.x, "{light}: the blocker must shadow the ray {d} ({z} against {y})");
        }
    }
}
