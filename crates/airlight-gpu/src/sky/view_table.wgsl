// The sky through a table of view directions (ours, after Hillaire 2020's sky-view table):
// the camera's sky depends on the direction alone, and away from the horizon and the sun it
// varies slowly, so the slabs are integrated for a small table of directions once per frame
// (or once per camera altitude and sun) and each pixel reads it.
//
// What the table holds: along a direction d, single scattering is
//   L(d) = Σ_k T_k E own_k g_l,k [β_R R_R,k P_R(cos) + β_M R_M,k P_M(cos)] + MS(d) + T(d) L_end
// with cos = d · sun the same on every slab, so the phase functions factor out: the table keeps
//   A_R(d) = Σ_k T_k E own_k g_l,k β_R R_R,k   (rgb)
//   A_M(d) = Σ_k T_k E own_k g_l,k β_M R_M,k   (rgb)
//   A_S(d) = Σ_k T_k E own_k (β_R R_R,k + β_M R_M,k) Ψ_ms,k   (multiple scattering, rgb)
//   τ(d)   = Σ_k τ_k, T(d) = e^{-τ(d)}          (rgb: the optical depth, which interpolates
//                                                far better than T near the horizon)
// and a pixel evaluates L = P_R(cos) A_R + P_M(cos) A_M + A_S + T L_end with its own exact
// direction: the Mie lobe around the sun (g = 0.8) is not interpolated, and neither is what the
// ray ends on (the sun's disc, the lit ground). (T from the column table's lookup instead, on
// rays that leave the air, was worse on the sun's disc: 5.6e-4 energy-weighted against 2.4e-4
// at sunset.)
//
// Parametrisation: about the camera's zenith `up`, the zenith angle θ and the azimuth φ from
// the sun's vertical plane (the sky is symmetric about it, so φ in [0, π]). The horizon (the
// ground's tangent from the camera, θ_h = acos(-ρ/r)) splits the table into a sky half and a
// ground half, each with `view_rows` rows at v = sqrt(angle from the horizon / the half's span)
// (dense at the horizon, where the sky changes fastest, as Hillaire's non-linear latitude).
// A pixel reads only the half its ray is on (known exactly from the ray), so no texel ever
// blends the ground with the sky across the horizon. Rows and columns are nodes: row 0 is the
// direction just off the horizon (v = 1e-3), the last row the zenith or nadir.
//
// Each direction is integrated over its own extent in the atmosphere with `n_planes` slabs
// spaced exponentially along the ray (t_k = t0 + (t1 - t0) (e^{c k/n} - 1) / (e^c - 1)): the
// sampling planes perpendicular to that direction. Inside the atmosphere only; from space the
// renderer integrates the sampling spheres at the nodes of a table of rays and interpolates
// where a test of the interpolation's error allows, the rest per pixel (sky/space.wgsl): this
// table read everywhere was tried there (its sky half spanning the thin ring of the limb, each
// direction cut by its own spheres) and gave 4.6e-2 relative RMSE and 2.8e-3 energy-weighted
// against 3.1e-3 and 2.9e-4 per pixel at 720x480 with 64 x 128 texels, still 1.1e-2 / 2.5e-3
// with 256 azimuths: the terminator needs the pixel's own spheres.
// Concatenated after physics.wgsl and sky/sky.wgsl.

// The table: six layers of view_azimuths x view_rows texels, A_R, A_M and A_S of the sky half,
// then of the ground half (apart, so that no filter reaches across the horizon), with τ's red,
// green and blue in their w (three filtered reads a pixel, not four); written by view_node's
// callers (a compute pass storing texels, sky/storage.wgsl, or a fragment pass drawing three
// layers at once, sky/textures.wgsl), read filtered (bilinear, clamped at the edges) by the
// pixels.
@group(0) @binding(5) var view_table: texture_2d_array<f32>;
@group(0) @binding(6) var view_sampler: sampler;

const V_EDGE: f32 = 1e-3;

// The camera's zenith and the two horizontal axes: `east` towards the sun's azimuth (any
// horizontal axis when the sun is at the zenith or nadir), `north` = up × east.
struct ViewFrame {
    up: vec3<f32>,
    east: vec3<f32>,
    north: vec3<f32>,
    horizon: f32,   // θ_h, the zenith angle of the ground's tangent (rad)
}

fn view_frame() -> ViewFrame {
    var f: ViewFrame;
    let r = length(sky.cam_p.xyz);
    f.up = sky.cam_p.xyz / r;
    var e = sky.sun.xyz - dot(sky.sun.xyz, f.up) * f.up;
    if dot(e, e) < 1e-12 {
        e = cross(f.up, select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(f.up.x) > 0.9));
    }
    f.east = normalize(e);
    f.north = cross(f.up, f.east);
    f.horizon = acos(clamp(-sqrt(max(sky.cam_p.w, 0.0)) / r, -1.0, 1.0));
    return f;
}

// The zenith angle of row coordinate v in [0, 1] of a half (0: just off the horizon).
fn row_angle(f: ViewFrame, v: f32, ground: bool) -> f32 {
    let w = max(v, V_EDGE);
    if ground {
        return f.horizon + (PI - f.horizon) * w * w;
    }
    return f.horizon * (1.0 - w * w);
}

// The row coordinate of zenith angle θ on its half (the inverse of row_angle, clamped).
fn angle_row(f: ViewFrame, theta: f32, ground: bool) -> f32 {
    if ground {
        return sqrt(clamp((theta - f.horizon) / max(PI - f.horizon, 1e-6), 0.0, 1.0));
    }
    return sqrt(clamp((f.horizon - theta) / max(f.horizon, 1e-6), 0.0, 1.0));
}

// How many slabs a direction gets (ours): n_planes on the longest ray the camera sees (the
// horizon's tangent, z_max = ρ_c + the tangent from the ground to the top), and on a shorter
// ray of length L through the air
//   n(L) = ceil(n_planes sqrt(L / z_max)),
// at least n_planes / 2 on rays to the sky and VIEW_MIN_SLABS on rays to the ground. Each
// slab's rules (3 Gauss-Legendre nodes for the densities, 2 for g_l) are exact to high order on
// a slab short against the scale heights; what needs the slabs is the long grazing rays, where
// the density and g_l change most along the ray, and, in twilight, every ray to the sky that the
// Earth's shadow crosses (the floor of half: with sqrt alone the zenith's 30 slabs left 3.4e-3
// relative RMSE at -4° against 2.0e-3). A ray down to the nearby ground is a tiny fraction of
// z_max: from a camera near the ground the ground half of the table costs little but its rows
// at the horizon. `view_by_length` 0: every direction n_planes (SkySettings::view_slabs).
const VIEW_MIN_SLABS: u32 = 8u;

fn view_slabs(ray: SkyRay) -> u32 {
    if sky.view_by_length == 0u { return sky.n_planes; }
    let frac = clamp((ray.t1 - ray.t0) / sky.z_max, 0.0, 1.0);
    var share = sqrt(frac);
    // The sun below the camera's horizon: the Earth's shadow crosses the rays to the sky.
    if !ray.ground && dot(sky.sun.xyz, sky.cam_p.xyz) < 0.0 { share = max(share, 0.5); }
    let n = u32(ceil(f32(sky.n_planes) * share));
    return clamp(n, min(VIEW_MIN_SLABS, sky.n_planes), sky.n_planes);
}

// Layer k of n along the ray's own extent.
fn own_layer(ray: SkyRay, k: u32, n_slabs: u32) -> vec2<f32> {
    let c = sky.spacing;
    let n = f32(n_slabs);
    let scale = (ray.t1 - ray.t0) / (exp(c) - 1.0);
    return vec2<f32>(ray.t0 + scale * (exp(c * f32(k) / n) - 1.0), ray.t0 + scale * (exp(c * f32(k + 1u) / n) - 1.0));
}

// One table entry: the sums A_R, A_M, A_S and τ along direction d.
fn view_entry(d: vec3<f32>) -> array<vec3<f32>, 4> {
    let ray = ray_toward(d);
    var a_r = vec3<f32>(0.0);
    var a_m = vec3<f32>(0.0);
    var a_s = vec3<f32>(0.0);
    var t = vec3<f32>(1.0);
    var tau_sum = vec3<f32>(0.0);
    if ray.t1 > ray.t0 {
        let n = view_slabs(ray);
        for (var k = 0u; k < n; k++) {
            let span = own_layer(ray, k, n);
            let ta = span.x;
            let tb = span.y;
            if tb <= ta { continue; }
            let p = slab_parts(ray, ta, tb);
            let w = t * sky.sun_irradiance.xyz * p.own;
            a_r += w * p.g_r * sky.rayleigh.xyz * p.r.x;
            a_m += w * p.g_m * sky.mie_s.xyz * p.r.y;
            if sky.multiple != 0u {
                a_s += w * (sky.rayleigh.xyz * p.r.x + sky.mie_s.xyz * p.r.y) * p.psi;
            }
            t *= p.dg;
            tau_sum += p.tau;
        }
    }
    return array<vec3<f32>, 4>(a_r, a_m, a_s, tau_sum);
}

// The direction of table node (i, j) on a half.
fn node_direction(f: ViewFrame, i: u32, j: u32, ground: bool) -> vec3<f32> {
    let phi = PI * f32(i) / f32(sky.view_azimuths - 1u);
    let theta = row_angle(f, f32(j) / f32(sky.view_rows - 1u), ground);
    return cos(theta) * f.up + sin(theta) * (cos(phi) * f.east + sin(phi) * f.north);
}

// Node (i, j) of a half (ground: the ground half): A_R, A_M, A_S, τ.
fn view_node(i: u32, j: u32, ground: bool) -> array<vec3<f32>, 4> {
    return view_entry(node_direction(view_frame(), i, j, ground));
}

// A pixel through the table: read it (bilinear on the ray's half), then the phase functions and
// what the ray ends on, exactly.
fn sky_pixel_from_view_table(pixel: vec2<u32>) -> vec3<f32> {
    let ray = sky_ray(pixel);
    var sum = vec3<f32>(0.0);
    var t = vec3<f32>(1.0);
    if ray.t1 > ray.t0 {
        let f = view_frame();
        let theta = acos(clamp(dot(ray.d, f.up), -1.0, 1.0));
        let phi = abs(atan2(dot(ray.d, f.north), dot(ray.d, f.east)));
        let half = select(0u, 1u, ray.ground);
        let fx = phi / PI * f32(sky.view_azimuths - 1u);
        let fy = angle_row(f, theta, ray.ground) * f32(sky.view_rows - 1u);
        // Texel centres are the nodes; the texture may hold more rows than the table in use
        // (a sun being dragged integrates half of them, sky/renderer.rs's `set_sun`).
        let texels = vec2<f32>(textureDimensions(view_table).xy);
        let uv = (vec2<f32>(fx, fy) + 0.5) / texels;
        let a_r = textureSampleLevel(view_table, view_sampler, uv, 3u * half, 0.0);
        let a_m = textureSampleLevel(view_table, view_sampler, uv, 3u * half + 1u, 0.0);
        let a_s = textureSampleLevel(view_table, view_sampler, uv, 3u * half + 2u, 0.0);
        let cos = dot(sky.sun.xyz, ray.d);
        sum = a_r.xyz * (3.0 / (16.0 * PI) * (1.0 + cos * cos)) + a_m.xyz * phase_eval(sky.mie_model, sky.mie_t.w, cos) + a_s.xyz;
        t = exp(-vec3<f32>(a_r.w, a_m.w, a_s.w));
    }
    return sum + t * background(ray);
}
