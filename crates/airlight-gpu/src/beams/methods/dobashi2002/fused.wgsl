// dobashi2002, fused pipeline: one compute pass that, per pixel, walks the view-aligned
// sampling planes back to front... in closed form: the slabs are independent (blending is
// additive, the attenuation to the eye is inside c_k), so it sums them in any order.
//
// Per slab k (between the planes at view depths z_k, z_{k+1}, clipped to the medium and the
// scene's depth) and per light:
//   scattering   f_l = c_k q(u, v, Δt)               point and spot: the cumulative q table
//                f_l = σ_s p E-slab closed form       directional (airlight_core::tables::directional)
//   illumination f_h = 1/m_k Σ_j I_l(r_j) H(r_j)      m_k sub-planes: light map, cone, shadow map
//                (ours: each sub-plane weighted by its own sub-slab's f_l from the same table)
//   m_k = clamp(ceil(I_k / (ε I_pixel)), 1, cap)      the paper's rule, with ε relative to the
//                                                     pixel's unshadowed estimate (ours)
// With an M x N lattice (the paper's mesh, 10 x 15 in its table), `lattice_pass` evaluates f_l of
// every plane and light at the lattice vertices once per frame; the fragments of full slabs
// interpolate it bilinearly and average I_l H over their m_k sub-planes (the paper's plain
// mean); slabs cut by the medium's bounds or the surface stay per fragment.
// Concatenated after physics.wgsl, lookups.wgsl and beams.wgsl.

// airlight_core::tables::q_table::QTable::h: bilinear in the texel coordinates.
fn q_h(u: f32, v: f32) -> vec3<f32> {
    if u >= params.u_max { return vec3<f32>(0.0); }
    let a = params.u_max / sinh(params.stretch);
    let fx = clamp((asinh(u / a) / params.stretch + 1.0) * 0.5 * f32(params.nu - 1u), 0.0, f32(params.nu - 1u));
    let fy = clamp(sqrt(max(v / params.v_max, 0.0)) * f32(params.nv - 1u), 0.0, f32(params.nv - 1u));
    let i0 = min(u32(fx), params.nu - 2u);
    let j0 = min(u32(fy), params.nv - 2u);
    let tx = fx - f32(i0);
    let ty = fy - f32(j0);
    let r0 = j0 * params.nu;
    let r1 = r0 + params.nu;
    let top = mix(q_table[r0 + i0].xyz, q_table[r0 + i0 + 1u].xyz, tx);
    let bottom = mix(q_table[r1 + i0].xyz, q_table[r1 + i0 + 1u].xyz, tx);
    return mix(top, bottom, ty);
}

// airlight_core::tables::q_table::QTable::q: the slab [u, u + dt], per unit intensity.
fn q_slab(u: f32, v: f32, dt: f32) -> vec3<f32> {
    let vv = max(v, params.v_floor * params.v_max);
    return (q_h(u, vv) - exp(-medium.sigma_t.xyz * dt) * q_h(u + dt, vv)) / vv;
}

// airlight_core::tables::directional::slab, per channel, times e^{-σ (t_a - t0)}:
// ∫_{t_a}^{t_b} e^{-σ (t - t0)} e^{-σ (s_a + k (t - t_a))} dt.
fn directional_slab(t0: f32, ta: f32, dt: f32, s_a: f32, k: f32) -> vec3<f32> {
    let st = medium.sigma_t.xyz;
    let front = exp(-st * ((ta - t0) + s_a));
    let a = st * (1.0 + k);
    var out: vec3<f32>;
    for (var c = 0; c < 3; c++) {
        out[c] = front[c] * dt * one_minus_exp_over(a[c] * dt);
    }
    return out;
}

// The part of the ray inside a spot light's outer cone (ours: the cone is the sharpest feature
// of I_l, so slabs are clipped to it exactly rather than left to the sub-planes). A line meets a
// single-nappe cone of half angle below 90° in one interval; its ends are among the roots of
// ((p + τ d)·a)² = cos²(cone) |p + τ d|², and each piece between them is classified at its
// middle. The quadratic is written about the foot of the perpendicular from the light,
// t = t_c + τ with p = o + t_c d - L (|p| = v, the ray's distance from the light): written about
// o instead, its coefficients are of the order of |o - L|² and cancel to v² (a ray passing 4 mm
// from a spot 5 m away lost its whole cone in f32). Returns (1, 0) when the ray misses the cone.
fn inside_cone(l: Light, x: vec3<f32>, angle: f32) -> bool {
    return in_cone(l, x - l.position.xyz, angle);
}

// Whether the offset w from a spot's position lies inside its cone of half angle `angle`.
fn in_cone(l: Light, w: vec3<f32>, angle: f32) -> bool {
    return dot(w, l.forward.xyz) >= cos(angle) * length(w);
}

fn cone_interval(l: Light, o: vec3<f32>, d: vec3<f32>, t0: f32, t1: f32, angle: f32) -> vec2<f32> {
    if l.kind != LIGHT_SPOT || angle >= 1.5707 {
        return vec2<f32>(t0, t1);
    }
    let a = l.forward.xyz;
    let t_c = dot(l.position.xyz - o, d);
    let p = (o - l.position.xyz) + t_c * d;
    let c2 = cos(angle) * cos(angle);
    let da = dot(d, a);
    let pa = dot(p, a);
    let qa = da * da - c2;
    let qb = 2.0 * (da * pa - c2 * dot(d, p));
    let qc = pa * pa - c2 * dot(p, p);
    var knots = array<f32, 4>(t0 - t_c, t0 - t_c, t1 - t_c, t1 - t_c);
    let disc = qb * qb - 4.0 * qa * qc;
    if abs(qa) > 1e-12 && disc >= 0.0 {
        let q = -0.5 * (qb + select(-1.0, 1.0, qb >= 0.0) * sqrt(disc));
        let r1 = q / qa;
        var r2 = r1;
        if q != 0.0 { r2 = qc / q; }
        knots[1] = clamp(min(r1, r2), knots[0], knots[3]);
        knots[2] = clamp(max(r1, r2), knots[0], knots[3]);
    } else if abs(qa) <= 1e-12 && qb != 0.0 {
        let r = clamp(-qc / qb, knots[0], knots[3]);
        knots[1] = r;
        knots[2] = r;
    }
    var lo = 1.0;
    var hi = 0.0;
    for (var i = 0; i < 3; i++) {
        let a0 = knots[i];
        let b0 = knots[i + 1];
        if b0 <= a0 { continue; }
        if in_cone(l, p + 0.5 * (a0 + b0) * d, angle) {
            if lo > hi { lo = a0; }
            hi = b0;
        }
    }
    if lo > hi { return vec2<f32>(1.0, 0.0); }
    return vec2<f32>(max(t_c + lo, t0), min(t_c + hi, t1));
}

// The scattering component of slab [ta, tb] for light l (per unit light power).
fn scattering(l: Light, o: vec3<f32>, d: vec3<f32>, t0: f32, ta: f32, tb: f32) -> vec3<f32> {
    let dt = tb - ta;
    if l.kind == LIGHT_DIRECTIONAL {
        let s_a = directional_inside(medium, o + ta * d, l.forward.xyz);
        let s_b = directional_inside(medium, o + tb * d, l.forward.xyz);
        let p = phase_eval(medium.model, medium.g, dot(l.forward.xyz, -d));
        return medium.sigma_s.xyz * p * directional_slab(t0, ta, dt, s_a, (s_b - s_a) / dt);
    }
    let lp = l.position.xyz;
    let t_f = dot(lp - o, d);
    let v = length(lp - o - t_f * d);
    let c_k = exp(-medium.sigma_t.xyz * (ta - t0));
    var f = c_k * q_slab(ta - t_f, v, dt);
    if medium.bounds_min.w != 0.0 {
        // The table assumes the light's whole path lies in the medium; correct at the slab's
        // middle for the part outside.
        let x = o + 0.5 * (ta + tb) * d;
        f *= exp(medium.sigma_t.xyz * (length(x - lp) - length_inside(medium, lp, x)));
    }
    return f;
}

// The scene's hierarchy and primitives (occluders.rs), for exact shadow rays near edges.
@group(0) @binding(17) var<storage, read> bvh_nodes: array<BvhNode>;
@group(0) @binding(18) var<storage, read> occluders: array<Occluder>;

// Whether x in the medium sees light l, by a shadow ray through the hierarchy.
fn ray_visible(l: Light, x: vec3<f32>) -> f32 {
    if !casts_shadows(l) { return 1.0; }
    if l.kind == LIGHT_DIRECTIONAL {
        return select(1.0, 0.0, occluded(x, -l.forward.xyz, 3.0e38, 0xffffffffu));
    }
    let to_light = l.position.xyz - x;
    let dist = length(to_light);
    return select(1.0, 0.0, occluded(x, to_light / dist, dist, 0xffffffffu));
}

// I_l H at a point of the ray: the light's emission towards x (with cone and light map) and
// its visibility: the filtered shadow map, or, where that is neither 0 nor 1 (x lies within a
// texel of a shadow edge, whose place the map knows only to half a texel) and `edge_rays` is
// on, an exact shadow ray (ours: the map serves as a cache of shadow rays away from edges).
fn illumination(l: Light, x: vec3<f32>) -> vec3<f32> {
    var vis = visible(l, x, 1.5);
    if params.edge_rays != 0u && vis > 0.0 && vis < 1.0 {
        vis = ray_visible(l, x);
    }
    if vis == 0.0 { return vec3<f32>(0.0); }
    if l.kind == LIGHT_DIRECTIONAL {
        return vis * emitted(l, l.forward.xyz, x);
    }
    return vis * emitted(l, normalize(x - l.position.xyz), x);
}


// m_k per slab for the per-slab rule (written by `slab_rule`).
@group(0) @binding(11) var<storage, read_write> slab_m: array<u32>;
// f_l per lattice vertex, plane and light (written by `lattice_pass`), per unit light power.
@group(0) @binding(12) var<storage, read_write> lattice_fl: array<vec4<f32>>;

fn lattice_on() -> bool {
    return params.lattice_m > 0u && params.lattice_n > 0u;
}

fn lattice_index(vx: u32, vy: u32, k: u32, i: u32) -> u32 {
    return ((k * params.n_lights + i) * (params.lattice_n + 1u) + vy) * (params.lattice_m + 1u) + vx;
}

// The ray through the image point (x, y) in pixels, with its extent in the medium (no surface).
fn screen_ray(x: f32, y: f32) -> PixelRay {
    let o = params.cam_position.xyz;
    let d = direction_at(x, y);
    var iv = vec2<f32>(0.0, params.t_far);
    if medium.bounds_min.w != 0.0 {
        iv = box_interval(o, d, medium.bounds_min.xyz, medium.bounds_max.xyz);
    }
    return PixelRay(o, d, iv.x, iv.y, vec3<f32>(0.0));
}

// The smooth terms at lattice vertex id.x (row-major over (M + 1) x (N + 1), at the image's
// corners and the M x N cells between) for plane id.y, every light.
@compute @workgroup_size(64)
fn lattice_pass(@builtin(global_invocation_id) id: vec3<u32>) {
    let cols = params.lattice_m + 1u;
    let k = id.y;
    if id.x >= cols * (params.lattice_n + 1u) || k >= params.n_planes { return; }
    let vx = id.x % cols;
    let vy = id.x / cols;
    let ray = screen_ray(f32(vx) * f32(params.width) / f32(params.lattice_m), f32(vy) * f32(params.height) / f32(params.lattice_n));
    let s = plane_slab(ray, k);
    for (var i = 0u; i < params.n_lights; i++) {
        var f = vec3<f32>(0.0);
        if s.y > s.x { f = scattering(lights[i], ray.o, ray.d, ray.t0, s.x, s.y); }
        lattice_fl[lattice_index(vx, vy, k, i)] = vec4<f32>(f, 0.0);
    }
}

// f_l of slab k and light i at the pixel's ray, bilinear between the lattice vertices.
fn lattice_at(pixel: vec2<u32>, k: u32, i: u32) -> vec3<f32> {
    let gx = (f32(pixel.x) + 0.5) / f32(params.width) * f32(params.lattice_m);
    let gy = (f32(pixel.y) + 0.5) / f32(params.height) * f32(params.lattice_n);
    let i0 = min(u32(gx), params.lattice_m - 1u);
    let j0 = min(u32(gy), params.lattice_n - 1u);
    let fx = gx - f32(i0);
    let fy = gy - f32(j0);
    let a = lattice_fl[lattice_index(i0, j0, k, i)].xyz;
    let b = lattice_fl[lattice_index(i0 + 1u, j0, k, i)].xyz;
    let c = lattice_fl[lattice_index(i0, j0 + 1u, k, i)].xyz;
    let e = lattice_fl[lattice_index(i0 + 1u, j0 + 1u, k, i)].xyz;
    return mix(mix(a, b, fx), mix(c, e, fx), fy);
}

// Whether slab k of the ray is whole (not cut by the medium's bounds or the surface).
fn slab_is_whole(ray: PixelRay, k: u32) -> bool {
    let cos_f = dot(ray.d, params.cam_forward.xyz);
    let za = params.z_near + (params.z_far - params.z_near) * f32(k) / f32(params.n_planes);
    let zb = params.z_near + (params.z_far - params.z_near) * f32(k + 1u) / f32(params.n_planes);
    return za / cos_f >= ray.t0 && zb / cos_f <= ray.t1;
}

// Slab k from the lattice: f_l interpolated, times the plain mean of I_l H over m_k sub-planes
// (only sub-plane only_j when only_j >= 0).
fn lattice_slab(ray: PixelRay, pixel: vec2<u32>, k: u32, budget: f32, only_j: i32) -> vec3<f32> {
    let s = plane_slab(ray, k);
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < params.n_lights; i++) {
        let l = lights[i];
        let f = lattice_at(pixel, k, i);
        let intensity = max3(f * l.power.xyz);
        if intensity <= 0.0 { continue; }
        let m = sub_plane_count(intensity, budget, k);
        if counting != 0u {
            sum = count_term(sum, m);
            continue;
        }
        let h = (s.y - s.x) / f32(m);
        var j0 = 0u;
        var j1 = m;
        if only_j >= 0 {
            j0 = u32(only_j);
            j1 = min(j0 + 1u, m);
        }
        for (var j = j0; j < j1; j++) {
            sum += f * illumination(l, ray.o + (s.x + (f32(j) + 0.5) * h) * ray.d) / f32(m);
        }
    }
    return sum;
}

// The pixel's unshadowed estimate from the lattice (every slab, every light).
fn lattice_estimate(pixel: vec2<u32>) -> f32 {
    var estimate = 0.0;
    for (var k = 0u; k < params.n_planes; k++) {
        for (var i = 0u; i < params.n_lights; i++) {
            estimate += max3(lattice_at(pixel, k, i) * lights[i].power.xyz);
        }
    }
    return estimate;
}

// The slab of sampling plane k on the ray (between the planes at view depths z_k, z_{k+1},
// clipped to the ray's extent in the medium); empty when y <= x.
fn plane_slab(ray: PixelRay, k: u32) -> vec2<f32> {
    let cos_f = dot(ray.d, params.cam_forward.xyz);
    let za = params.z_near + (params.z_far - params.z_near) * f32(k) / f32(params.n_planes);
    let zb = params.z_near + (params.z_far - params.z_near) * f32(k + 1u) / f32(params.n_planes);
    return vec2<f32>(max(za / cos_f, ray.t0), min(zb / cos_f, ray.t1));
}

// The unshadowed intensity light l scatters into the slab s of the ray (clipped to a spot's
// cone), shot through the scattering table: what the sub-plane rule divides by ε.
fn unshadowed_intensity(ray: PixelRay, l: Light, s: vec2<f32>) -> f32 {
    let cone = cone_interval(l, ray.o, ray.d, ray.t0, ray.t1, l.cone);
    let ca = max(s.x, cone.x);
    let cb = min(s.y, cone.y);
    if cb <= ca { return 0.0; }
    return max3(scattering(l, ray.o, ray.d, ray.t0, ca, cb) * l.power.xyz);
}

// The pixel's unshadowed in-scattering estimate over all slabs and lights, shot through the
// scattering table: the reference the sub-plane rule's ε is relative to.
fn pixel_estimate(ray: PixelRay) -> f32 {
    var estimate = 0.0;
    for (var k = 0u; k < params.n_planes; k++) {
        let s = plane_slab(ray, k);
        if s.y <= s.x { continue; }
        for (var i = 0u; i < params.n_lights; i++) {
            estimate += unshadowed_intensity(ray, lights[i], s);
        }
    }
    return estimate;
}

// The in-scattering of slab k: for each light, the slab (clipped to a spot's cone and split at
// its inner cone) gets m sub-planes by the rule intensity / m <= budget, and sub-plane j adds its
// sub-slab's f_l (from the same cumulative table: ours, a weighted rather than a plain mean of
// I_l H) times I_l H at its middle. With `only_j` >= 0 only sub-plane only_j is added (the planes
// pipeline draws them one by one); with -1 all are.
fn slab_contribution(ray: PixelRay, k: u32, budget: f32, only_j: i32) -> vec3<f32> {
    let s = plane_slab(ray, k);
    var sum = vec3<f32>(0.0);
    if s.y <= s.x { return sum; }
    let o = ray.o;
    let d = ray.d;
    for (var i = 0u; i < params.n_lights; i++) {
        let l = lights[i];
        let cone = cone_interval(l, o, d, ray.t0, ray.t1, l.cone);
        let ca = max(s.x, cone.x);
        let cb = min(s.y, cone.y);
        if cb <= ca { continue; }
        // Inside the inner cone (cone - edge) the profile is 1: split the slab there so the
        // sub-planes only have the soft edge, the light map and the shadows to resolve.
        var cuts = array<f32, 4>(ca, ca, cb, cb);
        if l.kind == LIGHT_SPOT && l.edge > 0.0 && l.edge < l.cone {
            let inner = cone_interval(l, o, d, ca, cb, l.cone - l.edge);
            if inner.y > inner.x {
                cuts[1] = inner.x;
                cuts[2] = inner.y;
            }
        }
        for (var p = 0; p < 3; p++) {
            let pa = cuts[p];
            let pb = cuts[p + 1];
            if pb <= pa { continue; }
            let intensity = max3(scattering(l, o, d, ray.t0, pa, pb) * l.power.xyz);
            if intensity <= 0.0 { continue; }
            let m = sub_plane_count(intensity, budget, k);
            if counting != 0u {
                sum = count_term(sum, m);
                continue;
            }
            let h = (pb - pa) / f32(m);
            var j0 = 0u;
            var j1 = m;
            if only_j >= 0 {
                j0 = u32(only_j);
                j1 = min(j0 + 1u, m);
            }
            // Sub-plane j adds its own sample and the edge between it and sub-plane j - 1.
            var before = vec3<f32>(0.0);
            if j0 > 0u {
                before = illumination(l, o + (pa + (f32(j0) - 0.5) * h) * d);
            }
            for (var j = j0; j < j1; j++) {
                let sa = pa + f32(j) * h;
                let f = scattering(l, o, d, ray.t0, sa, sa + h);
                let here = illumination(l, o + (sa + 0.5 * h) * d);
                sum += f * here;
                if j > 0u {
                    sum += edge_correction(l, ray, sa - 0.5 * h, sa + 0.5 * h, before, here, f, budget);
                }
                before = here;
            }
        }
    }
    return sum;
}

// Bisection steps of the edge search: an edge is placed to 1/2^EDGE_STEPS of the sub-plane
// spacing.
const EDGE_STEPS: u32 = 6u;

// Edge-located sub-planes (ours). Between the middles a < b of two neighbouring sub-planes
// whose samples of I_l H differ (i_a, i_b), the plain sum takes I_l H to switch from i_a to i_b
// at their shared boundary (a + b) / 2. Where the change is an edge (a shadow, a cone, a pane
// of the light map), its true place c is found by bisection on the fraction
// s(t) = (I_l H(t) - i_a)·(i_b - i_a) / |i_b - i_a|² crossing 1/2, and the sum is corrected by
//   (i_b - i_a) f_l[c, (a + b) / 2]   when c < (a + b) / 2 (f_l of the sub-slab from the table),
//   (i_a - i_b) f_l[(a + b) / 2, c]   otherwise.
// A change spread over [a, b] (a ramp: s within 1/4 of 1/2 at the middle) is left to the
// plain sum, which is right for it to second order; at an edge the error drops from half a
// sub-plane's f_l |Δ| to 2^-EDGE_STEPS of that. Edges whose whole error would be below 1/20 of
// the pixel's budget (`f` is a sub-plane's f_l) are left alone.
fn edge_correction(l: Light, ray: PixelRay, a: f32, b: f32, i_a: vec3<f32>, i_b: vec3<f32>, f: vec3<f32>, budget: f32) -> vec3<f32> {
    let delta = i_b - i_a;
    let dd = dot(delta, delta);
    if dd <= 0.0 || max3(f * abs(delta)) * 0.5 < 0.05 * budget {
        return vec3<f32>(0.0);
    }
    // The first step doubles as the test for an edge: a change spread over [a, b] has s near
    // 1/2 at the middle, where the plain sum is already right to second order.
    let m0 = 0.5 * (a + b);
    let s0 = dot(illumination(l, ray.o + m0 * ray.d) - i_a, delta) / dd;
    if abs(s0 - 0.5) < 0.25 {
        return vec3<f32>(0.0);
    }
    var lo = select(a, m0, s0 < 0.5);
    var hi = select(m0, b, s0 < 0.5);
    for (var step = 1u; step < EDGE_STEPS; step++) {
        let c = 0.5 * (lo + hi);
        let s = dot(illumination(l, ray.o + c * ray.d) - i_a, delta) / dd;
        if s < 0.5 { lo = c; } else { hi = c; }
    }
    let c = 0.5 * (lo + hi);
    let m = 0.5 * (a + b);
    if c < m {
        return delta * scattering(l, ray.o, ray.d, ray.t0, c, m);
    }
    if c > m {
        return -delta * scattering(l, ray.o, ray.d, ray.t0, m, c);
    }
    return vec3<f32>(0.0);
}

// What slab_contribution and lattice_slab return: 0 radiance; 1 the sub-plane counts
// (Σ m, terms, capped terms: the --show-sub-planes diagnostic); 2 the largest m in x (the
// planes pipeline's draw count per slab).
var<private> counting: u32 = 0u;

fn count_term(acc: vec3<f32>, m: u32) -> vec3<f32> {
    if counting == 2u {
        return vec3<f32>(max(acc.x, f32(m)), 0.0, 0.0);
    }
    return acc + vec3<f32>(f32(m), 1.0, select(0.0, 1.0, m == params.cap));
}

// The paper's rule: m_k = clamp(ceil(I_k / budget), 1, cap) sub-planes for a slab (piece) of
// estimated intensity I_k (airlight_core::tables::sub_planes::sub_plane_count), or the per-slab
// rule's m_k.
fn sub_plane_count(intensity: f32, budget: f32, k: u32) -> u32 {
    if params.per_slab != 0u {
        return slab_m[k];
    }
    return u32(clamp(ceil(intensity / budget), 1.0, f32(params.cap)));
}

fn pixel_budget(ray: PixelRay, pixel: vec2<u32>) -> f32 {
    if lattice_on() {
        return max(params.epsilon * lattice_estimate(pixel), 1e-30);
    }
    return max(params.epsilon * pixel_estimate(ray), 1e-30);
}

// Slab k of the pixel: from the lattice where it is on and the slab is whole, else per fragment.
fn slab_at(ray: PixelRay, pixel: vec2<u32>, k: u32, budget: f32, only_j: i32) -> vec3<f32> {
    if lattice_on() && slab_is_whole(ray, k) {
        return lattice_slab(ray, pixel, k, budget, only_j);
    }
    return slab_contribution(ray, k, budget, only_j);
}

fn has_medium(ray: PixelRay) -> bool {
    return ray.t1 > ray.t0 && max3(medium.sigma_s.xyz) > 0.0;
}

// The paper's per-slab rule: shoot rays on a 16 x 16 grid over the image through the table,
// take each slab's largest unshadowed intensity I_k over the rays and lights, and give the slab
// m_k = clamp(ceil(I_k / (ε I_max)), 1, cap) sub-planes for the whole image, I_max the
// brightest grid ray's estimate (airlight_core::tables::sub_planes::sub_plane_count).
@compute @workgroup_size(64)
fn slab_rule(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if k >= params.n_planes { return; }
    var slab_max = 0.0;
    var ray_max = 0.0;
    for (var gy = 0u; gy < 16u; gy++) {
        for (var gx = 0u; gx < 16u; gx++) {
            let px = min((2u * gx + 1u) * params.width / 32u, params.width - 1u);
            let py = min((2u * gy + 1u) * params.height / 32u, params.height - 1u);
            let ray = pixel_ray(vec2<u32>(px, py));
            if !has_medium(ray) { continue; }
            ray_max = max(ray_max, pixel_estimate(ray));
            let s = plane_slab(ray, k);
            if s.y <= s.x { continue; }
            for (var i = 0u; i < params.n_lights; i++) {
                slab_max = max(slab_max, unshadowed_intensity(ray, lights[i], s));
            }
        }
    }
    let budget = max(params.epsilon * ray_max, 1e-30);
    slab_m[k] = u32(clamp(ceil(slab_max / budget), 1.0, f32(params.cap)));
}

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let ray = pixel_ray(id.xy);
    var radiance = ray.radiance;
    if params.show_sub_planes != 0u {
        counting = 1u;
        radiance = vec3<f32>(0.0);
    }
    if has_medium(ray) {
        let budget = pixel_budget(ray, id.xy);
        for (var k = 0u; k < params.n_planes; k++) {
            radiance += slab_at(ray, id.xy, k, budget, -1);
        }
    }
    out_image[id.y * params.width + id.x] = vec4<f32>(radiance, 1.0);
}
