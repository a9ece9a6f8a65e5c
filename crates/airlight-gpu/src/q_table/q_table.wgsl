// The cumulative pre-integrated scattering table H(u, v) = v G(u, v) of Dobashi et al. (2002),
// built on the GPU by the rule of airlight_core::tables::q_table (see its module doc):
//   H(u_i) = exp(-sigma_t (u_{i+1} - u_i)) H(u_{i+1}) + v ∫_{u_i}^{u_{i+1}} sigma_s p exp(-sigma_t (s + u' - u_i)) / s² du',
// each step integrated in angle (v du'/s² = dθ) by 8-point Gauss-Legendre on 4 panels.
// One invocation per row (one v); rows run from u = u_max (H = 0) down. Concatenated after
// physics.wgsl (phase_eval).

struct Params {
    sigma_t: vec4<f32>,   // extinction, 1/m (rgb)
    sigma_s: vec4<f32>,   // scattering, 1/m (rgb)
    u_max: f32,           // u covers [-u_max, u_max], m
    v_max: f32,           // v covers [0, v_max], m
    nu: u32,
    nv: u32,
    model: u32,           // 0 isotropic, 1 rayleigh, 2 henyey-greenstein, 3 schlick, 4 cornette-shanks
    g: f32,
    stretch: f32,         // B of u = A sinh(B y)
    v_floor: f32,         // first row at v_floor * v_max
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> table: array<vec4<f32>>;

const GL_X = array<f32, 4>(0.18343464249564981, 0.52553240991632899, 0.79666647741362674, 0.96028985649753623);
const GL_W = array<f32, 4>(0.36268378337836198, 0.31370664587788727, 0.22238103445337448, 0.10122853629037626);

fn u_at(i: u32) -> f32 {
    let y = -1.0 + 2.0 * f32(i) / f32(params.nu - 1u);
    return params.u_max / sinh(params.stretch) * sinh(params.stretch * y);
}

fn v_at(j: u32) -> f32 {
    let x = f32(j) / f32(params.nv - 1u);
    return max(params.v_max * x * x, params.v_floor * params.v_max);
}

// In f32 the angle θ = atan(u'/v) lands so close to ±π/2 far from the foot of the
// perpendicular that cos θ loses its digits, and GPU sin/cos/atan are only required to be good
// to about 2^-11. So each half of the ray is integrated in a rational variable instead, with the
// tangent half-angle τ = tan(θ/2) = u' / (s + v): dθ = 2 dτ / (1 + τ²), sin θ = 2τ / (1 + τ²),
// and s + u' = v (1 + τ) / (1 - τ). Ahead of the foot the variable is r = 1 - τ, behind it
// r = 1 + τ, both in (0, 1] and computed without cancellation:
//   r(u') = v (v / (s + |u'|) + 1) / (s + v),   s = sqrt(u'² + v²).
// Only exp is transcendental.
fn r_of(u: f32, v: f32) -> f32 {
    let s = sqrt(u * u + v * v);
    return v * (v / (s + abs(u)) + 1.0) / (s + v);
}

fn half_segment(v: f32, ua: f32, ub: f32, u_ref: f32, ahead: bool) -> vec3<f32> {
    var ra: f32;
    var rb: f32;
    if ahead {
        ra = r_of(ub, v);
        rb = r_of(ua, v);
    } else {
        ra = r_of(ua, v);
        rb = r_of(ub, v);
    }
    let h = (rb - ra) / 4.0;
    var sum = vec3<f32>(0.0);
    for (var p = 0; p < 4; p++) {
        let mid = ra + (f32(p) + 0.5) * h;
        for (var k = 0; k < 4; k++) {
            for (var side = -1.0; side <= 1.0; side += 2.0) {
                let r = mid + side * 0.5 * h * GL_X[k];
                var tau: f32;
                var path: f32;
                if ahead {
                    tau = 1.0 - r;
                    path = v * (2.0 - r) / r;
                } else {
                    tau = r - 1.0;
                    path = v * r / (2.0 - r);
                }
                let w = 1.0 + tau * tau;
                let c = -2.0 * tau / w;
                let f = params.sigma_s.xyz * phase_eval(params.model, params.g, c) * exp(-params.sigma_t.xyz * (path - u_ref)) * (2.0 / w);
                sum += GL_W[k] * 0.5 * h * f;
            }
        }
    }
    return sum;
}

fn segment(v: f32, ua: f32, ub: f32) -> vec3<f32> {
    if ub <= 0.0 {
        return half_segment(v, ua, ub, ua, false);
    }
    if ua >= 0.0 {
        return half_segment(v, ua, ub, ua, true);
    }
    return half_segment(v, ua, 0.0, ua, false) + half_segment(v, 0.0, ub, ua, true);
}

@compute @workgroup_size(64)
fn build(@builtin(global_invocation_id) id: vec3<u32>) {
    let j = id.x;
    if j >= params.nv {
        return;
    }
    let v = v_at(j);
    let row = j * params.nu;
    var acc = vec3<f32>(0.0);
    table[row + params.nu - 1u] = vec4<f32>(0.0);
    for (var i = i32(params.nu) - 2; i >= 0; i--) {
        let ua = u_at(u32(i));
        let ub = u_at(u32(i) + 1u);
        acc = acc * exp(-params.sigma_t.xyz * (ub - ua)) + segment(v, ua, ub);
        table[row + u32(i)] = vec4<f32>(acc, 0.0);
    }
}
