// raymarch: the modern peer of the light-beam methods (e.g. Bevy's volumetric fog, the ray
// marchers that froxel and epipolar methods accelerate): per pixel, N equal steps over the ray's
// extent in the medium, each step's integrand sampled once (at its middle, or with per-pixel
// jitter at an offset shared by all steps of the pixel), with the shadow maps for visibility:
//   L_s ≈ Σ_i σ_s p(cos) E_l(x_i) V(x_i) exp(-σ_t (t_i - t0)) Δt.
// It shares the frame (camera pass, shadow maps) and the parameter block (beams.wgsl) of dobashi2002:
// `n_planes` holds the number of steps, `cap` 1 for jitter. Concatenated after physics.wgsl,
// lookups.wgsl and beams.wgsl.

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
    if l.kind == 2u {
        let e = vis * emitted(l, l.forward.xyz, x) * exp(-medium.sigma_t.xyz * directional_inside(medium, x, l.forward.xyz));
        return medium.sigma_s.xyz * phase_eval(medium.model, medium.g, dot(l.forward.xyz, -d)) * e;
    }
    let to_x = x - l.position.xyz;
    let s = length(to_x);
    let w = to_x / s;
    let e = vis * emitted(l, w, x) * exp(-medium.sigma_t.xyz * length_inside(medium, l.position.xyz, x)) / (s * s);
    return medium.sigma_s.xyz * phase_eval(medium.model, medium.g, dot(w, -d)) * e;
}

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let ray = pixel_ray(id.xy);
    let o = ray.o;
    let d = ray.d;
    let t0 = ray.t0;
    // The same extent as dobashi2002's planes: up to the far plane.
    let t1 = min(ray.t1, params.z_far / dot(d, params.cam_forward.xyz));
    var radiance = ray.radiance;
    _ = q_table[0];
    if t1 > t0 && max3(medium.sigma_s.xyz) > 0.0 {
        let n = params.n_planes;
        let dt = (t1 - t0) / f32(n);
        var offset = 0.5;
        if params.cap != 0u { offset = hash(id.xy); }
        var sum = vec3<f32>(0.0);
        for (var i = 0u; i < n; i++) {
            let t = t0 + (f32(i) + offset) * dt;
            let x = o + t * d;
            var f = vec3<f32>(0.0);
            for (var k = 0u; k < params.n_lights; k++) {
                f += density(lights[k], x, d);
            }
            sum += f * exp(-medium.sigma_t.xyz * (t - t0));
        }
        radiance += sum * dt;
    }
    out_image[id.y * params.width + id.x] = vec4<f32>(radiance, 1.0);
}
