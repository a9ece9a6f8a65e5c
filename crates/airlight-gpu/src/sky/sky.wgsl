// The sky with sampling planes (Dobashi et al. 2002, method.md §3): view-aligned planes cut
// each view ray into slabs; slab k contributes F(α) R_k g_l(P_k) and attenuates what lies behind
// it by dg_v, composited back to front as FB = FB * dg_v + F R g_l. All three factors come from
// one cumulative table of column densities N_i(r, μ) (airlight_core::atmosphere::column_table):
//   R_i  = N_i(P, ω) - N_i(Q, ω)   (read backwards, N_i(Q, -ω) - N_i(P, -ω), on rays that
//                                   meet the ground)
//   dg_v = exp(-Σ β_i R_i),  g_l = exp(-Σ β_i N_i(P, sun)) (0 below P's horizon), averaged
//   over the slab (slab_parts)
// and (ours) the slab's own attenuation (1 - dg_v) / Δτ, exact for a uniform slab.
// Geometry is written in ρ² = r² - r_bottom² (the camera's is given exactly from the CPU), so
// that altitudes near the ground keep their precision in f32.
// Concatenated after physics.wgsl.

struct SkyParams {
    cam_forward: vec4<f32>,
    cam_right: vec4<f32>,      // right * tan(fov/2) * W/H
    cam_up: vec4<f32>,         // up * tan(fov/2)
    cam_p: vec4<f32>,          // camera - planet centre (m); w = ρ² of the camera (m²)
    sun: vec4<f32>,            // unit vector to the sun; w = sin² of its angular radius
    sun_irradiance: vec4<f32>, // w = the disc's solid angle (sr)
    rayleigh: vec4<f32>,       // scattering (1/m); w = scale height (m)
    mie_s: vec4<f32>,          // scattering; w = scale height
    mie_t: vec4<f32>,          // extinction; w = phase g
    ozone: vec4<f32>,          // absorption; w = peak altitude
    albedo: vec4<f32>,         // ground albedo; w = ozone half width
    bottom: f32,               // radii (m)
    top: f32,
    width: u32,
    height: u32,
    n_planes: u32,
    nx_mu: u32,
    nx_r: u32,
    mie_model: u32,
    z_max: f32,                // planes span view depths [z_min, z_max] (m)
    spacing: f32,              // z_k = z_min + (z_max - z_min) (e^{c k/n} - 1) / (e^c - 1), c = spacing
    z_min: f32,
    table_slabs: u32,          // 1: R and dg_v from table differences (the paper's textures);
                               // 0: R by 3-point Gauss-Legendre of the densities (ours)
    spheres: u32,              // 1: sampling spheres (n_planes of them) instead of planes
    multiple: u32,             // 1: add multiple scattering from `ms_table` (Hillaire 2020)
    view_azimuths: u32,        // the table of view directions (sky/view_table.wgsl): columns,
    view_rows: u32,            // and rows per half (sky, ground); 0: every pixel integrates
    view_by_length: u32,       // 1: each table direction's slabs follow its length (view_slabs)
    space_cell: u32,           // from space: spheres integrated at every space_cell-th pixel and
                               // interpolated where the nodes agree (sky/storage.wgsl); 0: per pixel
    space_azimuths: u32,       // from space, the table of rays (sky/storage.wgsl): azimuths and
    space_rows: u32,           // rows per half (disc, ring); 0: the nodes are every space_cell-th pixel
    space_dragged: u32,        // 1: a dragged sun's frame from space (sky/space.wgsl, space_cell_kind)
}

@group(0) @binding(0) var<uniform> sky: SkyParams;
// The two tables this file reads, the column densities (nx_mu x nx_r texels, N_R, N_M, N_O) and
// Ψ_ms per unit irradiance (32 x 32, in μ_s and h; airlight_core::atmosphere::multiple), are
// bound by what follows it: storage buffers for the compute passes (sky/storage.wgsl) or
// textures for the fragment passes (sky/textures.wgsl), each defining
//   column_texel(i, j) -> vec3<f32>    (x_μ node i, x_r node j)
//   ms_texel(i, j) -> vec3<f32>        (μ_s node i, h node j)

// MultipleScattering::psi: bilinear, linear in μ_s over [-1, 1] and in h.
fn ms_psi(h: f32, mu_s: f32) -> vec3<f32> {
    let n = 32u;
    let fx = clamp((mu_s + 1.0) * 0.5, 0.0, 1.0) * f32(n - 1u);
    let fy = clamp(h / (sky.top - sky.bottom) * f32(n) - 0.01, 0.0, f32(n - 1u));
    let i0 = min(u32(fx), n - 2u);
    let j0 = min(u32(fy), n - 2u);
    let tx = fx - f32(i0);
    let ty = fy - f32(j0);
    let a = mix(ms_texel(i0, j0), ms_texel(i0 + 1u, j0), tx);
    let b = mix(ms_texel(i0, j0 + 1u), ms_texel(i0 + 1u, j0 + 1u), tx);
    return mix(a, b, ty);
}

fn h_span() -> f32 {
    return sqrt((sky.top - sky.bottom) * (sky.top + sky.bottom));
}

// Densities at altitude h (airlight_core::atmosphere::Atmosphere::*_density).
fn densities(h: f32) -> vec3<f32> {
    if h > sky.top - sky.bottom { return vec3<f32>(0.0); }
    let o = max(1.0 - abs(h - sky.ozone.w) / sky.albedo.w, 0.0);
    return vec3<f32>(exp(-h / sky.rayleigh.w), exp(-h / sky.mie_s.w), o);
}

// Altitude from ρ² = r² - r_bottom².
fn altitude(rho2: f32) -> f32 {
    return rho2 / (sqrt(rho2 + sky.bottom * sky.bottom) + sky.bottom);
}

// column_table::column_densities: from the point with ρ², r μ = rmu along a direction to the top.
fn column(rho2: f32, rmu: f32) -> vec3<f32> {
    let hh = h_span();
    let rest = hh * hh - rho2;                       // top² - r²
    let disc = max(rmu * rmu + rest, 0.0);
    var d: f32;
    if rmu > 0.0 { d = max(rest, 0.0) / (rmu + sqrt(disc)); } else { d = -rmu + sqrt(disc); }
    let s_p = clamp(-rmu, 0.0, d);
    var out = vec3<f32>(0.0);
    let x = array<f32, 4>(-0.8611363, -0.3399810, 0.3399810, 0.8611363);
    let w = array<f32, 4>(0.3478548, 0.6521452, 0.6521452, 0.3478548);
    for (var piece = 0; piece < 2; piece++) {
        var len = s_p;
        var sign = -1.0;
        if piece == 1 { len = d - s_p; sign = 1.0; }
        if len <= 0.0 { continue; }
        for (var p = 0u; p < 48u; p++) {
            let a = f32(p) / 48.0;
            let b = f32(p + 1u) / 48.0;
            for (var k = 0; k < 4; k++) {
                let u = 0.5 * (a + b) + 0.5 * (b - a) * x[k];
                let s = s_p + sign * len * u * u;
                // ρ² along the ray: ρ² + 2 r μ s + s².
                out += 0.5 * (b - a) * w[k] * 2.0 * len * u * densities(altitude(rho2 + 2.0 * rmu * s + s * s));
            }
        }
    }
    return out;
}

// Node (i, j) of the column table: column_table::r_mu_of, in ρ and r μ.
fn column_node(i: u32, j: u32) -> vec3<f32> {
    let hh = h_span();
    let rho = hh * f32(j) / f32(sky.nx_r - 1u);
    let r = sqrt(rho * rho + sky.bottom * sky.bottom);
    let d_min = (hh * hh - rho * rho) / (sky.top + r);
    let d_max = rho + hh;
    let d = d_min + f32(i) / f32(sky.nx_mu - 1u) * (d_max - d_min);
    var rmu = 0.0;
    if d > 0.0 { rmu = (hh * hh - rho * rho - d * d) / (2.0 * d); }
    return column(rho * rho, rmu);
}

// ColumnTable::lookup at (ρ², r μ).
fn lookup(rho2: f32, rmu: f32) -> vec3<f32> {
    let hh = h_span();
    let rho = sqrt(max(rho2, 0.0));
    let r = sqrt(rho2 + sky.bottom * sky.bottom);
    let rest = hh * hh - rho2;
    let disc = max(rmu * rmu + rest, 0.0);
    var d: f32;
    if rmu > 0.0 { d = max(rest, 0.0) / (rmu + sqrt(disc)); } else { d = -rmu + sqrt(disc); }
    let d_min = max(rest, 0.0) / (sky.top + r);
    let d_max = rho + hh;
    let x_mu = clamp((d - d_min) / max(d_max - d_min, 1e-6), 0.0, 1.0);
    let x_r = clamp(rho / hh, 0.0, 1.0);
    let fx = x_mu * f32(sky.nx_mu - 1u);
    let fy = x_r * f32(sky.nx_r - 1u);
    let i0 = min(u32(fx), sky.nx_mu - 2u);
    let j0 = min(u32(fy), sky.nx_r - 2u);
    let tx = fx - f32(i0);
    let ty = fy - f32(j0);
    let a = mix(column_texel(i0, j0), column_texel(i0 + 1u, j0), tx);
    let b = mix(column_texel(i0, j0 + 1u), column_texel(i0 + 1u, j0 + 1u), tx);
    return mix(a, b, ty);
}

fn optical(n: vec3<f32>) -> vec3<f32> {
    return sky.rayleigh.xyz * n.x + sky.mie_t.xyz * n.y + sky.ozone.xyz * n.z;
}

// The view ray of a pixel in the planet's frame.
struct SkyRay {
    d: vec3<f32>,
    rmu: f32,          // r μ at the camera: (camera - centre) · d
    t0: f32,           // extent in the atmosphere
    t1: f32,
    ground: bool,      // whether it ends on the ground
}

// ρ² at distance t along the ray.
fn rho2_at(ray: SkyRay, t: f32) -> f32 {
    return sky.cam_p.w + 2.0 * ray.rmu * t + t * t;
}

fn sky_ray(pixel: vec2<u32>) -> SkyRay {
    return ray_toward(pixel_direction(pixel));
}

// The unit view direction through a pixel's centre.
fn pixel_direction(pixel: vec2<u32>) -> vec3<f32> {
    return direction_at(vec2<f32>(pixel) + 0.5);
}

// The unit view direction through image point xy (pixels from the top left corner; any point,
// inside the image or not).
fn direction_at(xy: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(xy.x / f32(sky.width) * 2.0 - 1.0, 1.0 - xy.y / f32(sky.height) * 2.0);
    return normalize(sky.cam_forward.xyz + ndc.x * sky.cam_right.xyz + ndc.y * sky.cam_up.xyz);
}

// What a ray is: 0 misses the air, 1 crosses the air only, 2 ends on the ground.
fn ray_kind(ray: SkyRay) -> u32 {
    if ray.t1 <= ray.t0 { return 0u; }
    return select(1u, 2u, ray.ground);
}

// The ray from the camera along unit direction d: its extent in the atmosphere, and whether
// it ends on the ground.
fn ray_toward(d: vec3<f32>) -> SkyRay {
    var ray: SkyRay;
    ray.d = d;
    ray.rmu = dot(sky.cam_p.xyz, d);
    ray.ground = false;
    let hh = h_span();
    // Top: t² + 2 rμ t + (ρ_c² - H²) = 0.
    let c_top = sky.cam_p.w - hh * hh;
    let disc_top = ray.rmu * ray.rmu - c_top;
    if disc_top < 0.0 {
        ray.t0 = 0.0;
        ray.t1 = 0.0;
        return ray;
    }
    // The stable pair of roots, q and c / q.
    let q = -ray.rmu - select(-1.0, 1.0, ray.rmu >= 0.0) * sqrt(disc_top);
    var near = q;
    var far = q;
    if q != 0.0 {
        near = min(q, c_top / q);
        far = max(q, c_top / q);
    }
    ray.t0 = max(near, 0.0);
    ray.t1 = max(far, 0.0);
    // Ground: t² + 2 rμ t + ρ_c² = 0, the first root when the ray descends.
    let disc_g = ray.rmu * ray.rmu - sky.cam_p.w;
    if ray.rmu < 0.0 && disc_g >= 0.0 {
        let tg = sky.cam_p.w / (-ray.rmu + sqrt(disc_g));
        if tg < ray.t1 {
            ray.t1 = tg;
            ray.ground = true;
        }
    }
    return ray;
}

// The sun's transmittance g_l at distance t along the ray (0 below that point's horizon).
fn sun_transmittance(ray: SkyRay, t: f32) -> vec3<f32> {
    let rho2 = rho2_at(ray, t);
    let rmu_s = dot(sky.cam_p.xyz + t * ray.d, sky.sun.xyz);
    // Below the horizon: the sun ray meets the ground (r μ_s < 0 and r² μ_s² >= r² - R² = ρ²).
    if rmu_s < 0.0 && rmu_s * rmu_s >= rho2 { return vec3<f32>(0.0); }
    return exp(-optical(lookup(rho2, rmu_s)));
}

// Column densities from distance t along the ray to the top, forwards (or, on rays that meet
// the ground, from the top backwards to t).
fn along(ray: SkyRay, t: f32) -> vec3<f32> {
    let rmu = ray.rmu + t;
    if ray.ground {
        return lookup(rho2_at(ray, t), -rmu);
    }
    return lookup(rho2_at(ray, t), rmu);
}

// The depth of plane k.
fn plane_depth(k: u32) -> f32 {
    let c = sky.spacing;
    return sky.z_min + (sky.z_max - sky.z_min) * (exp(c * f32(k) / f32(sky.n_planes)) - 1.0) / (exp(c) - 1.0);
}

// Slab k of the ray: (scattered radiance S, attenuation dg_v).
struct Slab {
    s: vec3<f32>,
    dg: vec3<f32>,
}

// The densities integrated over [ta, tb] by 3-point Gauss-Legendre (the slab is short against
// the scale heights; the table's differences lose precision on short slabs of long columns,
// such as rays that graze the ground).
fn slab_density(ray: SkyRay, ta: f32, tb: f32) -> vec3<f32> {
    let m = 0.5 * (ta + tb);
    let h = 0.5 * (tb - ta);
    let x = 0.7745967 * h;
    return h * (0.5555556 * densities(altitude(rho2_at(ray, m - x))) + 0.8888889 * densities(altitude(rho2_at(ray, m)))
        + 0.5555556 * densities(altitude(rho2_at(ray, m + x))));
}

// Sampling spheres (the paper's view from space): n concentric spheres at altitudes
// h_k = (top - bottom) (e^{c k/n} - 1) / (e^c - 1), dense near the ground where the air is. A
// ray meets them in layers: layers 0..n-1 going down (from the top sphere inwards, the one
// where the ray turns holding the whole dip), layers n..2n-1 going up again.
fn sphere_rho2(k: u32) -> f32 {
    let c = sky.spacing;
    let h = (sky.top - sky.bottom) * (exp(c * f32(k) / f32(sky.n_planes)) - 1.0) / (exp(c) - 1.0);
    return h * (2.0 * sky.bottom + h);
}

// The entry and exit of the ray through sphere k (x > y when it misses).
fn sphere_roots(ray: SkyRay, k: u32) -> vec2<f32> {
    let c = sky.cam_p.w - sphere_rho2(k);
    let disc = ray.rmu * ray.rmu - c;
    if disc < 0.0 { return vec2<f32>(1.0, -1.0); }
    let q = -ray.rmu - select(-1.0, 1.0, ray.rmu >= 0.0) * sqrt(disc);
    if q == 0.0 { return vec2<f32>(0.0, 0.0); }
    return vec2<f32>(min(q, c / q), max(q, c / q));
}

fn layer_count() -> u32 {
    if sky.spheres != 0u { return 2u * sky.n_planes; }
    return sky.n_planes;
}

// Layer i of the ray, front to back: [ta, tb] before clipping to the ray's extent.
fn layer(ray: SkyRay, i: u32) -> vec2<f32> {
    if sky.spheres == 0u {
        let cos_f = dot(ray.d, sky.cam_forward.xyz);
        return vec2<f32>(plane_depth(i) / cos_f, plane_depth(i + 1u) / cos_f);
    }
    let n = sky.n_planes;
    if i < n {
        // Down from sphere n - i to sphere n - i - 1, or through the dip.
        let outer = sphere_roots(ray, n - i);
        if outer.x > outer.y { return vec2<f32>(1.0, 0.0); }
        let inner = sphere_roots(ray, n - i - 1u);
        if inner.x > inner.y { return outer; }
        return vec2<f32>(outer.x, inner.x);
    }
    let j = i - n;
    let inner = sphere_roots(ray, j);
    if inner.x > inner.y { return vec2<f32>(1.0, 0.0); }
    let outer = sphere_roots(ray, j + 1u);
    return vec2<f32>(inner.y, outer.y);
}

// What the slab [ta, tb] of the ray holds before the phase functions: its column densities R
// (Rayleigh, Mie, ozone), optical depth τ, attenuation dg_v = e^{-τ}, its own attenuation
// (1 - dg_v) / τ (exact for a uniform slab), the sun's transmittance g_l averaged over the slab
// for each of Rayleigh and Mie (below) and, with multiple scattering, Ψ_ms at its middle (else
// 0). Shared by the per-pixel slabs and the table of view directions (sky/view_table.wgsl).
struct SlabParts {
    r: vec3<f32>,
    tau: vec3<f32>,
    dg: vec3<f32>,
    own: vec3<f32>,
    g_r: vec3<f32>,   // g_l seen by the slab's Rayleigh scattering
    g_m: vec3<f32>,   // g_l seen by its Mie scattering
    psi: vec3<f32>,
}

// The slab scatters toward the eye
//   S_i = E P_i β_i ∫ ρ_i(t) g_l(t) e^{-τ(ta, t)} dt
// which the paper takes as E P_i β_i R_i g_l(P_mid) (one sample of the sun's transmittance per
// slab). Ours: with R_i = ∫ ρ_i and own = (1 - e^{-τ})/τ, write S_i = E P_i β_i R_i own ḡ_i,
//   ḡ_i = Σ_j ρ_i(t_j) e^{-τ s_j} g_l(t_j) / Σ_j ρ_i(t_j) e^{-τ s_j},
// g_l averaged over the slab's 2-point Gauss-Legendre nodes t_j = ta + s_j (tb - ta),
// s_j = 1/2 ∓ 1/(2√3), weighted by what each node scatters to the eye. A uniform g_l gives back
// g_l exactly; a varying one (twilight: along a slab, the sun's ray grazing the ground changes
// by orders of magnitude) keeps the rule's fourth order where the midpoint's is second.
fn slab_parts(ray: SkyRay, ta: f32, tb: f32) -> SlabParts {
    var p: SlabParts;
    if sky.table_slabs != 0u {
        p.r = along(ray, ta) - along(ray, tb);
        if ray.ground { p.r = -p.r; }
        p.r = max(p.r, vec3<f32>(0.0));
    } else {
        p.r = slab_density(ray, ta, tb);
    }
    p.tau = optical(p.r);
    p.dg = exp(-p.tau);
    for (var c = 0; c < 3; c++) {
        p.own[c] = one_minus_exp_over(p.tau[c]);
    }
    let s = array<f32, 2>(0.2113249, 0.7886751);
    var g_r = vec3<f32>(0.0);
    var g_m = vec3<f32>(0.0);
    var n_r = vec3<f32>(0.0);
    var n_m = vec3<f32>(0.0);
    for (var j = 0; j < 2; j++) {
        let t = ta + s[j] * (tb - ta);
        let rho = densities(altitude(rho2_at(ray, t)));
        let g = sun_transmittance(ray, t);
        let a = exp(-p.tau * s[j]);
        g_r += a * rho.x * g;
        g_m += a * rho.y * g;
        n_r += a * rho.x;
        n_m += a * rho.y;
    }
    // Where the slab holds no air of a kind its ḡ is never used (R_i = 0).
    p.g_r = select(vec3<f32>(0.0), g_r / n_r, n_r > vec3<f32>(0.0));
    p.g_m = select(vec3<f32>(0.0), g_m / n_m, n_m > vec3<f32>(0.0));
    let mid = 0.5 * (ta + tb);
    p.psi = vec3<f32>(0.0);
    if sky.multiple != 0u {
        let rho2 = rho2_at(ray, mid);
        let mu_s = dot(sky.cam_p.xyz + mid * ray.d, sky.sun.xyz) / sqrt(rho2 + sky.bottom * sky.bottom);
        p.psi = ms_psi(altitude(rho2), mu_s);
    }
    return p;
}

fn slab(ray: SkyRay, k: u32) -> Slab {
    var out = Slab(vec3<f32>(0.0), vec3<f32>(1.0));
    let span = layer(ray, k);
    let ta = max(span.x, ray.t0);
    let tb = min(span.y, ray.t1);
    if tb <= ta { return out; }
    let p = slab_parts(ray, ta, tb);
    out.dg = p.dg;
    let cos = dot(sky.sun.xyz, ray.d);
    var light = sky.rayleigh.xyz * (p.r.x * 3.0 / (16.0 * PI) * (1.0 + cos * cos)) * p.g_r
        + sky.mie_s.xyz * (p.r.y * phase_eval(sky.mie_model, sky.mie_t.w, cos)) * p.g_m;
    if sky.multiple != 0u {
        light += (sky.rayleigh.xyz * p.r.x + sky.mie_s.xyz * p.r.y) * p.psi;
    }
    out.s = sky.sun_irradiance.xyz * light * p.own;
    return out;
}

// What the ray ends on, before the air's attenuation: the lit ground, the sun's disc, or
// black space.
fn background(ray: SkyRay) -> vec3<f32> {
    let s = sky.sun.xyz;
    if ray.ground {
        let p = sky.cam_p.xyz + ray.t1 * ray.d;
        let n = normalize(p);
        let cos = dot(n, s);
        if cos <= 0.0 { return vec3<f32>(0.0); }
        // The sun's transmittance from the ground point (ρ² = 0 there).
        let g = exp(-optical(lookup(0.0, sky.bottom * cos)));
        return sky.albedo.xyz / PI * sky.sun_irradiance.xyz * g * cos;
    }
    let dc = cross(ray.d, s);
    if dot(ray.d, s) > 0.0 && dot(dc, dc) <= sky.sun.w {
        return sky.sun_irradiance.xyz / sky.sun_irradiance.w;
    }
    return vec3<f32>(0.0);
}

// What a ray's slabs hold together: the radiance they scatter toward the eye and their
// transmittance.
struct SlabSum {
    s: vec3<f32>,
    t: vec3<f32>,
}

fn add_slab(acc: ptr<function, SlabSum>, ray: SkyRay, k: u32) {
    let sl = slab(ray, k);
    (*acc).s += (*acc).t * sl.s;
    (*acc).t *= sl.dg;
}

// The ray's slabs summed front to back (the same sum as the blended planes, FB = FB * dg_v + S
// from the back). Through sampling spheres only the layers the ray meets are visited: the way
// down ends at the dip (the first layer whose inner sphere the ray misses; on a ray to the
// ground, at the ground), and the way up starts from the deepest sphere met (none on a ray to
// the ground, which ends before its dip). The layers skipped are empty (slab gives S = 0,
// dg_v = 1), so the sum is the same as over every layer, in half the steps or fewer.
fn slabs_along(ray: SkyRay) -> SlabSum {
    var acc = SlabSum(vec3<f32>(0.0), vec3<f32>(1.0));
    if ray.t1 <= ray.t0 { return acc; }
    if sky.spheres == 0u {
        for (var k = 0u; k < layer_count(); k++) { add_slab(&acc, ray, k); }
        return acc;
    }
    let n = sky.n_planes;
    var deepest = 0u;   // the deepest sphere the ray meets
    for (var i = 0u; i < n; i++) {
        add_slab(&acc, ray, i);
        let inner = sphere_roots(ray, n - i - 1u);
        if inner.x > inner.y { deepest = n - i; break; }
    }
    if ray.ground { return acc; }
    for (var j = deepest; j < n; j++) { add_slab(&acc, ray, n + j); }
    return acc;
}

// A pixel of the fused pipeline: its slabs, then what the ray ends on.
fn sky_pixel(pixel: vec2<u32>) -> vec3<f32> {
    let ray = sky_ray(pixel);
    let acc = slabs_along(ray);
    return acc.s + acc.t * background(ray);
}
