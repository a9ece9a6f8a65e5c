// raymarch: the modern peer of the light-beam methods (e.g. Bevy's volumetric fog, the ray
// marchers that froxel and epipolar methods accelerate): per pixel, N equal steps over the ray's
// extent in the medium, each step's integrand sampled once (at its middle, or with per-pixel
// jitter at an offset shared by all steps of the pixel), with the shadow maps for visibility:
//   L_s ≈ Σ_i σ_s p(cos) E_l(x_i) V(x_i) exp(-σ_t (t_i - t0)) Δt.
// It shares the frame (camera pass, shadow maps) and the parameter block (beams.wgsl) of dobashi2002:
// `n_planes` holds the number of steps, `cap` 1 for jitter. Concatenated after physics.wgsl,
// lookups.wgsl and beams.wgsl.
//
// With EQUIANGULAR = 1 (Kulla and Fajardo 2012, "Importance sampling techniques for path
// tracing in participating media", deterministic here) each point or spot light gets its own
// N steps, equally spaced in the angle θ the ray subtends at the light: with D the light's
// distance from the ray's line and t_c the foot of the perpendicular,
//     t = t_c + D tan θ,   dt = D / cos²θ dθ = (D² + (t - t_c)²) / D dθ,
// so the 1/s² of the light's falloff is cancelled by the step lengths and the integrand in θ is
// as smooth as the phase function and the shadows. Directional lights keep the uniform steps.
// The work is the same as the uniform marcher's: N density evaluations per light.

// A per-pixel offset in [0, 1) (a 2D integer hash).
fn hash(p: vec2<u32>) -> f32 {
    var h = p.x * 1664525u + p.y * 1013904223u;
    h ^= h >> 16u;
    h *= 2246822519u;
    h ^= h >> 13u;
    h *= 3266489917u;
    h ^= h >> 16u;
    return f32(h) / 4294967296.0;
}

// σ_s p E_l V at x: the in-scattering density towards the eye (per metre of ray).
fn density(l: Light, x: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let vis = visible(l, x, 1.5);
    if vis == 0.0 { return vec3<f32>(0.0); }
    if l.kind == LIGHT_DIRECTIONAL {
        let e = vis * emitted(l, l.forward.xyz, x) * exp(-medium.sigma_t.xyz * directional_inside(medium, x, l.forward.xyz));
        return medium.sigma_s.xyz * phase_eval(medium.model, medium.g, dot(l.forward.xyz, -d)) * e;
    }
    let to_x = x - l.position.xyz;
    let s = length(to_x);
    let w = to_x / s;
    let e = vis * emitted(l, w, x) * exp(-medium.sigma_t.xyz * length_inside(medium, l.position.xyz, x)) / (s * s);
    return medium.sigma_s.xyz * phase_eval(medium.model, medium.g, dot(w, -d)) * e;
}

// Pipeline-overridable: 1 places the steps equiangularly per point or spot light.
override EQUIANGULAR: u32 = 0u;

// Light l's in-scattering along [t0, t1] by n equal steps in the angle seen from the light, the
// steps at fraction `offset` of their angle; 0 where the ray passes (almost) through the light,
// which the caller marches uniformly instead.
fn equiangular(l: Light, o: vec3<f32>, d: vec3<f32>, t0: f32, t1: f32, n: u32, offset: f32) -> vec3<f32> {
    let to_l = l.position.xyz - o;
    let tc = dot(to_l, d);
    let dist = length(to_l - tc * d);
    let theta_a = atan2(t0 - tc, dist);
    let theta_b = atan2(t1 - tc, dist);
    let dtheta = (theta_b - theta_a) / f32(n);
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < n; i++) {
        let theta = theta_a + (f32(i) + offset) * dtheta;
        let t = tc + dist * tan(theta);
        let c = cos(theta);
        sum += density(l, o + t * d, d) * exp(-medium.sigma_t.xyz * (t - t0)) * (dist / (c * c));
    }
    return sum * dtheta;
}

// Whether light l is marched equiangularly along a ray of length `span` from o in direction d.
fn equiangular_for(l: Light, o: vec3<f32>, d: vec3<f32>, span: f32) -> bool {
    let to_l = l.position.xyz - o;
    return EQUIANGULAR != 0u && l.kind != LIGHT_DIRECTIONAL && length(to_l - dot(to_l, d) * d) > 1e-6 * span;
}

// The radiance reaching the eye through a pixel: the surface's (or background's), attenuated,
// plus the in-scattered light marched along the ray.
fn march(pixel: vec2<u32>) -> vec3<f32> {
    let ray = pixel_ray(pixel);
    let o = ray.o;
    let d = ray.d;
    let t0 = ray.t0;
    // The same extent as dobashi2002's planes: up to the far plane.
    let t1 = min(ray.t1, params.z_far / dot(d, params.cam_forward.xyz));
    var radiance = ray.radiance;
    if t1 > t0 && max3(medium.sigma_s.xyz) > 0.0 {
        let n = params.n_planes;
        let dt = (t1 - t0) / f32(n);
        var offset = 0.5;
        if params.cap != 0u { offset = hash(pixel); }
        var sum = vec3<f32>(0.0);
        var uniform_lights = 0u;
        for (var k = 0u; k < params.n_lights; k++) {
            if !equiangular_for(lights[k], o, d, t1 - t0) { uniform_lights++; }
        }
        for (var i = 0u; i < n * u32(uniform_lights > 0u); i++) {
            let t = t0 + (f32(i) + offset) * dt;
            let x = o + t * d;
            var f = vec3<f32>(0.0);
            for (var k = 0u; k < params.n_lights; k++) {
                if !equiangular_for(lights[k], o, d, t1 - t0) { f += density(lights[k], x, d); }
            }
            sum += f * exp(-medium.sigma_t.xyz * (t - t0));
        }
        radiance += sum * dt;
        if EQUIANGULAR != 0u {
            for (var k = 0u; k < params.n_lights; k++) {
                if equiangular_for(lights[k], o, d, t1 - t0) {
                    radiance += equiangular(lights[k], o, d, t0, t1, n, offset);
                }
            }
        }
    }
    return radiance;
}

// The compute entry point (the fragment one: beams/fragment.rs).
@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    _ = q_table[0];
    out_image[id.y * params.width + id.x] = vec4<f32>(march(id.xy), 1.0);
}
