// dobashi2002, lit intervals (ours, beyond the paper): the fast path of the `interactive` and
// `high` presets. Concatenated after occluders.wgsl and fused.wgsl, whose scattering table
// lookups (`q_h`, `scattering`) and cone clipping (`cone_interval`) it reuses.
//
// The paper samples the illumination f_h = I_l H on m_k sub-planes per slab because a shadow
// map only answers point queries. Here, per pixel and light:
//
// 1. The ray is clipped analytically to the medium, the surface (camera pass) and a spot's cone.
// 2. Its lit runs are found by one of two rules (quality.rs's `Visibility`; `lit_light`, one
//    file each, concatenated after this one):
//    - map_walk.wgsl, the presets: a walk of the shadow maps' min/max pyramid along the ray's
//      projection, at a cost bounded by the map's blocks the ray crosses, whatever the geometry
//      that drew them;
//    - shadow_volumes.wgsl, the check: each primitive's exact shadow volume through the BVH, as
//      the CPU reference finds them (airlight_core::geometry::shadow), at a cost that grows with
//      the primitives whose shadow the ray meets.
// 3. Each lit run is integrated with the cumulative table: with
//        K(t) = e^{-σ_t (t - t0)} H(t - t_f, v) / v,
//    f_l over [t_a, t_b] is K(t_a) - K(t_b) (fused.wgsl's q_slab times c_k), one lookup per
//    boundary. Where I_l is constant (a point light, a spot inside its inner cone without a
//    light map, a directional light without one) that is exact up to the table.
// 4. Only where I_l varies inside a lit run (a light map, a spot's soft edge) or the table's
//    correction for a light outside a bounded medium varies, the run is cut into m sub-pieces
//    sampled at their middles and weighted by their own f_l (a chain of m + 1 lookups):
//        m = clamp(min(max(m_map, m_edge, m_out), m_rule), 1, cap),
//    m_map = ceil(texels crossed in the light map x `samples_per_texel`), m_edge = ceil(change
//    of the spot profile x `edge_samples`), m_out likewise for the outside path, and the
//    paper's rule m_rule = ceil(I_piece / (ε I_pixel)) so that dim pieces get few. The
//    sub-pieces are spaced so that they carry alike (piece_at); they are sub_pieces.wgsl's.

// Pipeline-overridable: 1 writes, instead of radiance, the work of each pixel (`work_counts`
// of the visibility's file: R illumination samples, G table lookups, B hierarchy records read,
// A boundary work), 2 the boundary blocks' clip (boundary_blocks.wgsl); the timed pipeline is
// compiled with 0, so it carries no counting code.
override COUNTERS: u32 = 0u;

// The knobs of the lit-interval path (Settings::intervals), per knob change.
struct IntervalParams {
    samples_per_texel: f32,   // sub-pieces per light-map texel crossed
    edge_samples: f32,        // sub-pieces per unit change of a spot's profile
    outside_samples: f32,     // sub-pieces per unit change of σ_t x (path outside the medium)
    cap: u32,                 // most sub-pieces in one piece
    epsilon: f32,             // the paper's rule: a sub-piece carries at most ε of the pixel
    coarse: u32,              // adaptive.wgsl: the lattice's spacing (pixels; 1: every pixel)
    tolerance: f32,           // adaptive.wgsl: largest spread of a cell's corners, relative
    depth_tolerance: f32,     // adaptive.wgsl: largest relative difference of ray ends
    boundary_samples: f32,    // map_walk.wgsl: sub-pieces per texel crossed in a boundary block
    boundary_mode: u32,       // map_walk.wgsl: boundary blocks by 0 lookups, 1 exact shadow rays, 2 clips
    _p1: f32,
    _p2: f32,
}
@group(0) @binding(19) var<uniform> iparams: IntervalParams;

var<private> count_samples: f32 = 0.0;
var<private> count_lookups: f32 = 0.0;

// [iv.x, iv.y] clipped to f0 + f1 t >= 0: the root -f0 / f1 raises the start where f1 > 0 and
// lowers the end where f1 < 0; where f1 = 0 the interval is kept whole (f0 >= 0) or emptied.
// (By selects, not branches: lavapipe runs each branch's body for every lane anyway, and the
// clip's hottest loops call this.)
fn clip_linear(iv: vec2<f32>, f0: f32, f1: f32) -> vec2<f32> {
    let t = -f0 / select(f1, 1.0, f1 == 0.0);
    var r = vec2<f32>(select(iv.x, max(iv.x, t), f1 > 0.0), select(iv.y, min(iv.y, t), f1 < 0.0));
    return select(r, vec2<f32>(1.0, 0.0), f1 == 0.0 && f0 < 0.0);
}

// Whether a lit run starting at `a` continues one ending at `b` (they meet, to f32 rounding): the
// walk's runs and the runs around a boundary found lit join by this one rule.
fn continues(a: f32, b: f32) -> bool {
    return a <= b + 1e-6 * (1.0 + abs(b));
}

// [lo, hi] clipped by the half-space n·(x - p) >= 0 along o + t d (empty when hi <= lo).
fn clip_half(iv: vec2<f32>, n: vec3<f32>, p: vec3<f32>, o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    return clip_linear(iv, dot(n, o - p), dot(n, d));
}

// Inserts t into knots[1..nk] (sorted, knots[0] the smallest) and counts it.
fn insert_knot(knots: ptr<function, array<f32, 6>>, nk: ptr<function, u32>, t: f32) {
    var k = *nk;
    while k > 1u && (*knots)[k - 1u] > t {
        (*knots)[k] = (*knots)[k - 1u];
        k--;
    }
    (*knots)[k] = t;
    *nk += 1u;
}

// The light's path outside a bounded medium towards x (m; 0 inside): the table assumes the
// whole path inside, so its value is corrected by e^{σ_t x this}.
fn outside_length(lp: vec3<f32>, x: vec3<f32>) -> f32 {
    return length(x - lp) - length_inside(medium, lp, x);
}

fn inside_medium(x: vec3<f32>) -> bool {
    return medium.bounds_min.w == 0.0 || (all(x >= medium.bounds_min.xyz) && all(x <= medium.bounds_max.xyz));
}

// Light-map coordinates in texels of the point x for light l (spot: over the cone's square;
// directional: over its rectangle).
fn map_texel_coords(l: Light, x: vec3<f32>) -> vec2<f32> {
    let size = vec2<f32>(l.map_size);
    if l.kind == LIGHT_DIRECTIONAL {
        let r = x - l.map_center.xyz;
        return vec2<f32>(0.5 + dot(r, l.right.xyz) / l.map_extent.x, 0.5 - dot(r, l.up.xyz) / l.map_extent.y) * size;
    }
    let w = normalize(x - l.position.xyz);
    let k = 1.0 / (max(dot(w, l.forward.xyz), 1e-6) * tan(l.cone));
    return vec2<f32>(0.5 * (1.0 + dot(w, l.right.xyz) * k), 0.5 * (1.0 - dot(w, l.up.xyz) * k)) * size;
}

// I_l at x (the light's emission towards x, with its cone and light map; no visibility).
fn emission_at(l: Light, x: vec3<f32>) -> vec3<f32> {
    if COUNTERS != 0u { count_samples += 1.0; }
    if l.kind == LIGHT_DIRECTIONAL { return emitted(l, l.forward.xyz, x); }
    return emitted(l, normalize(x - l.position.xyz), x);
}

fn spot_profile_at(l: Light, x: vec3<f32>) -> f32 {
    let c = clamp(dot(normalize(x - l.position.xyz), l.forward.xyz), -1.0, 1.0);
    return spot_profile(acos(c), l.cone, l.edge);
}

// Per-channel bounds of a light map over a range of its texels.
struct MapRange {
    lo: vec3<f32>,
    hi: vec3<f32>,
}

// The per-channel minimum and maximum of light l's map over its texels i0..i1 (inclusive,
// clamped to the map), from the coarsest level of its min/max pyramid (gpu_scene.rs's
// min_max_pyramid) at which the range spans at most 2 x 2 blocks. The blocks may take in
// texels past the range, so a range found uniform from them is uniform.
fn map_range(l: Light, i0_in: vec2<i32>, i1_in: vec2<i32>) -> MapRange {
    if COUNTERS != 0u { count_lookups += 1.0; }
    let size = vec2<i32>(l.map_size);
    let i0 = clamp(i0_in, vec2<i32>(0), size - 1);
    let i1 = clamp(i1_in, vec2<i32>(0), size - 1);
    var k = 0u;
    while k < 16u && any((i1 >> vec2<u32>(k)) - (i0 >> vec2<u32>(k)) > vec2<i32>(1)) { k++; }
    let b0 = i0 >> vec2<u32>(k);
    let b1 = i1 >> vec2<u32>(k);
    var r = MapRange(vec3<f32>(1e30), vec3<f32>(-1e30));
    if k == 0u {
        for (var y = b0.y; y <= b1.y; y++) {
            for (var x = b0.x; x <= b1.x; x++) {
                let t = map_texel(l, x, y, size.x);
                r.lo = min(r.lo, t);
                r.hi = max(r.hi, t);
            }
        }
        return r;
    }
    // Level k follows levels 1 .. k-1, each of ceil(dims / 2) blocks of two entries.
    var offset = l.map_pyramid;
    var dims = l.map_size;
    for (var j = 1u; j < k; j++) {
        dims = (dims + 1u) / 2u;
        offset += 2u * dims.x * dims.y;
    }
    dims = (dims + 1u) / 2u;
    for (var y = b0.y; y <= b1.y; y++) {
        for (var x = b0.x; x <= b1.x; x++) {
            let i = offset + 2u * (u32(y) * dims.x + u32(x));
            r.lo = min(r.lo, map_texels[i].xyz);
            r.hi = max(r.hi, map_texels[i + 1u].xyz);
        }
    }
    return r;
}

// Whether light l's map is uniform (to f32 rounding) where bilinear lookups along the straight
// path between texel coordinates c0 and c1 read it (map_texel_coords: a spot's map plane and a
// directional light's rectangle both take straight lines to straight lines).
fn map_uniform(l: Light, c0: vec2<f32>, c1: vec2<f32>) -> bool {
    let i0 = vec2<i32>(floor(min(c0, c1) - 0.5));
    let i1 = vec2<i32>(floor(max(c0, c1) - 0.5)) + 1;
    let r = map_range(l, i0, i1);
    return all(r.hi - r.lo <= 1e-6 * r.hi);
}

// Light-map texels a segment of a piece may cross before the map is read for uniformity.
const SEGMENT_TEXELS: f32 = 8.0;

// The sub-pieces a segment of a piece needs before the paper's rule, between texel coordinates
// c0 and c1 of light l's map: one where the map is uniform, else `samples_per_texel` a texel
// crossed, and at least its share `other` of the profile's and the outside path's count.
fn segment_samples(l: Light, c0: vec2<f32>, c1: vec2<f32>, other: f32) -> f32 {
    var m = ceil(other);
    if !map_uniform(l, c0, c1) {
        m = max(m, ceil(max3(vec3<f32>(abs(c1 - c0), 0.0)) * iparams.samples_per_texel));
    }
    return m;
}

// The in-scattering of light l (per unit intensity times I_l, so in W/(m² sr)) over the piece
// [a, b], inside which the light is unshadowed and its cone, the inner cone and the outside
// path have no kink; `soft` when the piece lies in a spot's soft edge.
fn piece_radiance(ray: PixelRay, l: Light, a: f32, b: f32, soft: bool, outside: bool, budget: f32) -> vec3<f32> {
    let o = ray.o;
    let d = ray.d;
    let xa = o + a * d;
    let xb = o + b * d;
    let xm = o + 0.5 * (a + b) * d;
    // How much the illumination varies: texels crossed, profile change, outside-path change.
    var m_var = 1.0;
    // Beside the map's (m_other): the profile's and the outside path's.
    var m_other = 1.0;
    var ta = vec2<f32>(0.0);
    var tb = vec2<f32>(0.0);
    var texels = 0.0;
    if l.map_offset >= 0 {
        ta = map_texel_coords(l, xa);
        tb = map_texel_coords(l, xb);
        let tm = map_texel_coords(l, xm);
        texels = max3(vec3<f32>(abs(tm - ta) + abs(tb - tm), 0.0));
        m_var = max(m_var, ceil(texels * iparams.samples_per_texel));
    }
    if soft {
        let pa = spot_profile_at(l, xa);
        let pm = spot_profile_at(l, xm);
        let pb = spot_profile_at(l, xb);
        m_other = max(m_other, ceil((abs(pm - pa) + abs(pb - pm)) * iparams.edge_samples));
    }
    // The outside path at the middle (its correction when the piece is not cut).
    var out_m = 0.0;
    if outside {
        let lp = l.position.xyz;
        let oa = outside_length(lp, xa);
        out_m = outside_length(lp, xm);
        let ob = outside_length(lp, xb);
        let change = max3(medium.sigma_t.xyz) * (abs(out_m - oa) + abs(ob - out_m));
        m_other = max(m_other, ceil(change * iparams.outside_samples));
    }
    m_var = max(m_var, m_other);
    // A map crossed over many texels is read by segments of at most SEGMENT_TEXELS: a segment
    // where it is uniform takes one sub-piece (its table difference or closed form is exact
    // there), the others the rule's count, and each its share of m_other.
    let n_seg = u32(clamp(ceil(texels / SEGMENT_TEXELS), 1.0, f32(iparams.cap)));
    if l.kind == LIGHT_DIRECTIONAL && n_seg > 1u {
        var sum = vec3<f32>(0.0);
        var c_prev = ta;
        for (var s = 0u; s < n_seg; s++) {
            let sa = a + (b - a) * f32(s) / f32(n_seg);
            let sb = select(a + (b - a) * f32(s + 1u) / f32(n_seg), b, s + 1u == n_seg);
            let c_next = select(map_texel_coords(l, o + sb * d), tb, s + 1u == n_seg);
            let m = segment_samples(l, c_prev, c_next, m_other / f32(n_seg));
            c_prev = c_next;
            sum += directional_pieces(ray, l, sa, sb, m, budget);
        }
        return sum;
    }
    if l.kind == LIGHT_DIRECTIONAL {
        return directional_pieces(ray, l, a, b, m_var, budget);
    }
    let lp = l.position.xyz;
    let t_f = dot(lp - o, d);
    let v = length(lp - o - t_f * d);
    let ka = k_cumulative(a, ray.t0, t_f, v);
    let kb = k_cumulative(b, ray.t0, t_f, v);
    if n_seg > 1u {
        let pm = piece_map(l, o, d, a, b);
        var sum = vec3<f32>(0.0);
        var t_prev = a;
        var k_prev = ka;
        var c_prev = ta;
        for (var s = 1u; s <= n_seg; s++) {
            var t_next = b;
            var k_next = kb;
            var c_next = tb;
            if s < n_seg {
                t_next = piece_at(pm, f32(s) / f32(n_seg));
                k_next = k_cumulative(t_next, ray.t0, t_f, v);
                c_next = map_texel_coords(l, o + t_next * d);
            }
            var ms = segment_samples(l, c_prev, c_next, m_other / f32(n_seg));
            if ms > 1.0 {
                var whole = (k_prev - k_next) * l.power.xyz;
                if outside { whole *= exp(medium.sigma_t.xyz * out_m); }
                ms = min(ms, max(ceil(max3(whole) / budget), 1.0));
            }
            sum += sub_pieces(ray, l, t_prev, t_next, k_prev, k_next, u32(clamp(ms, 1.0, f32(iparams.cap))), t_f, v, outside);
            t_prev = t_next;
            k_prev = k_next;
            c_prev = c_next;
        }
        return sum;
    }
    var m = m_var;
    if m > 1.0 {
        var whole = (ka - kb) * l.power.xyz;
        if outside { whole *= exp(medium.sigma_t.xyz * out_m); }
        m = min(m, max(ceil(max3(whole) / budget), 1.0));
    }
    let mi = u32(clamp(m, 1.0, f32(iparams.cap)));
    if mi == 1u {
        var f = point_f(a, b, ka, kb, ray.t0, t_f, v);
        if outside { f *= exp(medium.sigma_t.xyz * out_m); }
        return f * emission_at(l, xm);
    }
    return sub_pieces(ray, l, a, b, ka, kb, mi, t_f, v, outside);
}

// Where the path of a directional light inside the bounded medium, from o + t d back along
// -w, changes the face it leaves by: the crossings of the per-axis exit distances (linear in
// t), as (t, t, t) with unused entries outside (a, b).
fn directional_kinks(l: Light, o: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    var out = vec3<f32>(-1e30);
    if medium.bounds_min.w == 0.0 { return out; }
    let w = -l.forward.xyz;
    // Exit distance along w from x on axis i: (B_i - x_i) / w_i = alpha_i + beta_i t.
    var alpha = vec3<f32>(1e30);
    var beta = vec3<f32>(0.0);
    for (var i = 0; i < 3; i++) {
        if abs(w[i]) > 1e-8 {
            let bound = select(medium.bounds_min[i], medium.bounds_max[i], w[i] > 0.0);
            alpha[i] = (bound - o[i]) / w[i];
            beta[i] = -d[i] / w[i];
        }
    }
    var pairs = array<vec2<i32>, 3>(vec2<i32>(0, 1), vec2<i32>(0, 2), vec2<i32>(1, 2));
    for (var k = 0; k < 3; k++) {
        let i = pairs[k].x;
        let j = pairs[k].y;
        if alpha[i] < 1e29 && alpha[j] < 1e29 && beta[i] != beta[j] {
            out[k] = (alpha[j] - alpha[i]) / (beta[i] - beta[j]);
        }
    }
    return out;
}

// The in-scattering of light l over the lit run [a, b]: cut at the inner cone of a spot (and
// at a directional light's kinks and map rectangle), each piece by piece_radiance.
fn run_radiance(ray: PixelRay, l: Light, a_in: f32, b_in: f32, outside: bool, budget: f32) -> vec3<f32> {
    let o = ray.o;
    let d = ray.d;
    var a = a_in;
    var b = b_in;
    var knots = array<f32, 6>(a, b, b, b, b, b);
    var soft = array<bool, 4>(false, false, false, false);
    var nk = 1u;
    if l.kind == LIGHT_SPOT {
        if l.edge > 0.0 {
            let inner = cone_interval(l, o, d, a, b, max(l.cone - l.edge, 0.0));
            if inner.y > inner.x && l.cone - l.edge > 0.0 {
                knots = array<f32, 6>(a, inner.x, inner.y, b, b, b);
                soft = array<bool, 4>(inner.x > a, false, b > inner.y, false);
                nk = 3u;
            } else {
                soft[0] = true;
            }
        }
    } else if l.kind == LIGHT_DIRECTIONAL {
        if l.map_offset >= 0 {
            // The map's rectangle: 0 <= s, t <= 1, each linear in t along the ray.
            var iv = vec2<f32>(a, b);
            let c = l.map_center.xyz;
            let ur = l.right.xyz / l.map_extent.x;
            let uu = l.up.xyz / l.map_extent.y;
            iv = clip_half(iv, ur, c - 0.5 * l.map_extent.x * l.right.xyz, o, d);
            iv = clip_half(iv, -ur, c + 0.5 * l.map_extent.x * l.right.xyz, o, d);
            iv = clip_half(iv, uu, c - 0.5 * l.map_extent.y * l.up.xyz, o, d);
            iv = clip_half(iv, -uu, c + 0.5 * l.map_extent.y * l.up.xyz, o, d);
            if iv.y <= iv.x { return vec3<f32>(0.0); }
            a = iv.x;
            b = iv.y;
        }
        let kinks = directional_kinks(l, o, d);
        knots[0] = a;
        knots[1] = b;
        for (var i = 0; i < 3; i++) {
            let t = kinks[i];
            if t > a && t < b {
                insert_knot(&knots, &nk, t);
            }
        }
        knots[nk] = b;
    }
    var sum = vec3<f32>(0.0);
    for (var p = 0u; p < nk; p++) {
        let pa = knots[p];
        let pb = knots[p + 1u];
        if pb > pa {
            sum += piece_radiance(ray, l, pa, pb, soft[p], outside, budget);
        }
    }
    return sum;
}

// The in-scattering of light l along the pixel's ray: its cone, and the lit runs inside it
// (`lit_light`: map_walk.wgsl or shadow_volumes.wgsl).
fn light_radiance(ray: PixelRay, l: Light, budget: f32) -> vec3<f32> {
    let cone = cone_interval(l, ray.o, ray.d, ray.t0, ray.t1, l.cone);
    if cone.y <= cone.x { return vec3<f32>(0.0); }
    let outside = l.kind != LIGHT_DIRECTIONAL && !inside_medium(l.position.xyz);
    return lit_light(ray, l, cone, outside, budget);
}

// The pixel's unshadowed in-scattering, one table difference per light over its cone: what
// the paper's rule's ε is relative to.
fn unshadowed_estimate(ray: PixelRay) -> f32 {
    var estimate = 0.0;
    for (var i = 0u; i < params.n_lights; i++) {
        let l = lights[i];
        let cone = cone_interval(l, ray.o, ray.d, ray.t0, ray.t1, l.cone);
        if cone.y > cone.x {
            estimate += max3(scattering(l, ray.o, ray.d, ray.t0, cone.x, cone.y) * l.power.xyz);
        }
    }
    return estimate;
}

// The in-scattered radiance along a pixel's ray from all lights, by lit intervals.
fn interval_scattering(ray: PixelRay) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    if has_medium(ray) {
        let budget = max(iparams.epsilon * unshadowed_estimate(ray), 1e-30);
        for (var i = 0u; i < params.n_lights; i++) {
            sum += light_radiance(ray, lights[i], budget);
        }
    }
    return sum;
}

// Every pixel by lit intervals (the presets with `coarse` = 1).
@compute @workgroup_size(8, 8)
fn render_intervals(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let ray = pixel_ray(id.xy);
    var out = vec4<f32>(ray.radiance + interval_scattering(ray), 1.0);
    if COUNTERS != 0u { out = work_counts(); }
    out_image[id.y * params.width + id.x] = out;
}
