// dobashi2002, lit intervals: the sub-pieces of a lit piece (intervals.wgsl's piece_radiance),
// each its table difference (or closed form) times I_l at its middle: the table's cumulative K,
// the light at its source (near_f), the sub-pieces' spacing, and their chains per kind of light.
// Concatenated with intervals.wgsl.

// K(t) = e^{-σ_t (t - t0)} H(t - t_f, v) / v for a point or spot light: f_l over [t_a, t_b]
// is K(t_a) - K(t_b) (per unit intensity, without the outside-path correction).
fn k_cumulative(t: f32, t0: f32, t_f: f32, v: f32) -> vec3<f32> {
    if COUNTERS != 0u { count_lookups += 1.0; }
    let vv = max(v, params.v_floor * params.v_max);
    return exp(-medium.sigma_t.xyz * (t - t0)) * q_h(t - t_f, vv) / vv;
}

// Gauss-Legendre nodes and weights on [-1, 1], 16 points (the positive half; symmetric).
const GL_X = array<f32, 8>(0.0950125098, 0.2816035508, 0.4580167777, 0.6178762444, 0.7554044084, 0.8656312024, 0.9445750231, 0.9894009350);
const GL_W = array<f32, 8>(0.1894506105, 0.1826034150, 0.1691565194, 0.1495959888, 0.1246289713, 0.0951585117, 0.0622535239, 0.0271524594);

// Rays this close to a point or spot light (m) see the table's step at the foot of the
// perpendicular (width ~v) narrower than 32 of its u texels: there f_l is integrated directly
// (near_f). The u axis u = A sinh(B y) has its finest spacing A B 2 / (nu - 1) at 0. (8 texels
// left stage's energy-weighted error at high at 2.4e-3 once the table was sized for the scene,
// finer than before; 32 give 8.8e-4 for 5 % more lookups.)
fn near_v() -> f32 {
    let a = params.u_max / sinh(params.stretch);
    return 32.0 * a * params.stretch * 2.0 / f32(params.nu - 1u);
}

// The light at its source (ours): f_l over [t_a, t_b] for a ray passing the light at v, by
// 16-point Gauss-Legendre in the angle θ seen from the light, t = t_f + v tan θ, where
//   f_l = ∫ σ_s p(-sin θ) e^{-σ_t ((t - t0) + v sec θ)} / v dθ
// (airlight_core's reference integrand per unit intensity) is smooth, up to a boundary layer of
// width ~σ_t v below θ = π/2 where the attenuation sets in; past θ_c = π/2 - 20 σ_t v (u' of
// order 1/(20 σ_t), where the table is fine) the table takes over.
fn near_f(a: f32, b: f32, t0: f32, t_f: f32, v: f32) -> vec3<f32> {
    let st = medium.sigma_t.xyz;
    let tha = atan((a - t_f) / v);
    var thb = atan((b - t_f) / v);
    var far = vec3<f32>(0.0);
    let thc = 0.5 * PI - 20.0 * max3(st) * v;
    if thb > thc && thc > tha {
        let tc = t_f + v * tan(thc);
        far = k_cumulative(tc, t0, t_f, v) - k_cumulative(b, t0, t_f, v);
        thb = thc;
    }
    let half = 0.5 * (thb - tha);
    let mid = 0.5 * (thb + tha);
    var sum = vec3<f32>(0.0);
    for (var i = 0; i < 16; i++) {
        let k = i % 8;
        let th = mid + select(-1.0, 1.0, i < 8) * half * GL_X[k];
        let t = t_f + v * tan(th);
        let sec = 1.0 / cos(th);
        let p = phase_eval(medium.model, medium.g, -sin(th));
        sum += GL_W[k] * p * exp(-st * ((t - t0) + v * sec));
    }
    if COUNTERS != 0u { count_lookups += 16.0; }
    return far + medium.sigma_s.xyz * sum * half / v;
}

// f_l over [a, b] for a point or spot light: the table's difference, or near the light near_f.
fn point_f(a: f32, b: f32, ka: vec3<f32>, kb: vec3<f32>, t0: f32, t_f: f32, v: f32) -> vec3<f32> {
    if v < near_v() && v > 0.0 {
        return near_f(a, b, t0, t_f, v);
    }
    return ka - kb;
}

// The point of the piece [a, b] at fraction μ of it, so that the sub-pieces carry alike:
// directional lights in t; point lights uniform in the angle θ seen from the light,
// t = t_f + v tan θ (equiangular, Kulla and Fajardo 2012: the table's weight per unit θ is
// nearly flat, so each sub-piece's middle is near its centroid); spots uniform in their map
// plane, where the map and the profile vary (perspective-correct: λ = μ z_a / ((1 - μ) z_b +
// μ z_a), z the depth along the spot's axis). What does not depend on μ is found once a piece
// (`piece_map`), so that a loop over sub-pieces runs no atan.
struct PieceMap {
    kind: u32,
    a: f32,
    b: f32,
    t_f: f32,
    v: f32,
    th_a: f32,
    th_b: f32,
    za: f32,
    zb: f32,
}

fn piece_map(l: Light, o: vec3<f32>, d: vec3<f32>, a: f32, b: f32) -> PieceMap {
    let t_f = dot(l.position.xyz - o, d);
    let v = max(length(l.position.xyz - o - t_f * d), 1e-6);
    let za = max(dot(o + a * d - l.position.xyz, l.forward.xyz), 1e-12);
    let zb = max(dot(o + b * d - l.position.xyz, l.forward.xyz), 1e-12);
    return PieceMap(l.kind, a, b, t_f, v, atan((a - t_f) / v), atan((b - t_f) / v), za, zb);
}

fn piece_at(m: PieceMap, mu: f32) -> f32 {
    if m.kind == LIGHT_DIRECTIONAL { return m.a + mu * (m.b - m.a); }
    if m.kind == LIGHT_POINT { return point_at(m, mu); }
    return spot_at(m, mu);
}

// piece_at for a point light (uniform in θ) and for a spot (uniform in its map plane), for the
// loops that know the kind.
fn point_at(m: PieceMap, mu: f32) -> f32 {
    return clamp(m.t_f + m.v * tan(m.th_a + mu * (m.th_b - m.th_a)), m.a, m.b);
}

fn spot_at(m: PieceMap, mu: f32) -> f32 {
    let lambda = mu * m.za / ((1.0 - mu) * m.zb + mu * m.za);
    return m.a + lambda * (m.b - m.a);
}

// Up to m sub-pieces of the piece [a, b] of a directional light, as many as the paper's rule
// allows: the closed form per sub-piece (scattering), no table, each weighted by I_l at its
// middle.
fn directional_pieces(ray: PixelRay, l: Light, a: f32, b: f32, m_in: f32, budget: f32) -> vec3<f32> {
    let o = ray.o;
    let d = ray.d;
    var m = m_in;
    if m > 1.0 {
        let whole = max3(scattering(l, o, d, ray.t0, a, b) * l.power.xyz);
        m = min(m, max(ceil(whole / budget), 1.0));
    }
    let mi = u32(clamp(m, 1.0, f32(iparams.cap)));
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j < mi; j++) {
        let sa = a + (b - a) * f32(j) / f32(mi);
        let sb = select(a + (b - a) * f32(j + 1u) / f32(mi), b, j + 1u == mi);
        if COUNTERS != 0u { count_lookups += 1.0; }
        sum += scattering(l, o, d, ray.t0, sa, sb) * emission_at(l, o + 0.5 * (sa + sb) * d);
    }
    return sum;
}

// A chain of mi sub-pieces of the piece [a, b] of a point or spot light (K = ka and kb at its
// ends): one lookup per inner boundary, each sub-piece weighted by I_l at its middle. Point
// lights, spots and rays passing near the light (point_f's near_f) take loops of their own,
// each with only its kind's work: lavapipe runs a branch's body whether or not a lane takes
// it, and a loop no lane enters costs one pass, so one loop for all would run near_f's
// quadrature, a point's tan and a spot's map at every sub-piece of every ray.
fn sub_pieces(ray: PixelRay, l: Light, a: f32, b: f32, ka: vec3<f32>, kb: vec3<f32>, mi: u32, t_f: f32, v: f32, outside: bool) -> vec3<f32> {
    let o = ray.o;
    let d = ray.d;
    let lp = l.position.xyz;
    let pm = piece_map(l, o, d, a, b);
    let near = v < near_v() && v > 0.0;
    let spot = l.kind == LIGHT_SPOT;
    let m_point = select(select(mi, 0u, spot), 0u, near);
    let m_spot = select(select(0u, mi, spot), 0u, near);
    let m_near = select(0u, mi, near);
    var sum = vec3<f32>(0.0);
    var k_prev = ka;
    // A point light: uniform in θ seen from it; I_l is its intensity.
    for (var j = 1u; j <= m_point; j++) {
        var k_next = kb;
        if j < m_point {
            k_next = k_cumulative(point_at(pm, f32(j) / f32(m_point)), ray.t0, t_f, v);
        }
        var f = k_prev - k_next;
        if outside {
            let x = o + point_at(pm, (f32(j) - 0.5) / f32(m_point)) * d;
            f *= exp(medium.sigma_t.xyz * outside_length(lp, x));
        }
        if COUNTERS != 0u { count_samples += 1.0; }
        sum += f * l.power.xyz;
        k_prev = k_next;
    }
    // A spot: uniform in its map plane; I_l its profile times its map.
    for (var j = 1u; j <= m_spot; j++) {
        var k_next = kb;
        if j < m_spot {
            k_next = k_cumulative(spot_at(pm, f32(j) / f32(m_spot)), ray.t0, t_f, v);
        }
        let x = o + spot_at(pm, (f32(j) - 0.5) / f32(m_spot)) * d;
        var f = k_prev - k_next;
        if outside { f *= exp(medium.sigma_t.xyz * outside_length(lp, x)); }
        if COUNTERS != 0u { count_samples += 1.0; }
        sum += f * spot_emitted(l, normalize(x - lp));
        k_prev = k_next;
    }
    var t_prev = a;
    for (var j = 1u; j <= m_near; j++) {
        let t_next = select(piece_at(pm, f32(j) / f32(m_near)), b, j == m_near);
        let x = o + piece_at(pm, (f32(j) - 0.5) / f32(m_near)) * d;
        var f = near_f(t_prev, t_next, ray.t0, t_f, v);
        t_prev = t_next;
        if outside { f *= exp(medium.sigma_t.xyz * outside_length(lp, x)); }
        sum += f * emission_at(l, x);
    }
    return sum;
}

