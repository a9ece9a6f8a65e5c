// The baselines of the paper's comparison, on the shared frame (beams.wgsl):
//
// - dobashi2000 (Dobashi, Nishita et al. 2000): uniform sampling planes; on each plane the smooth
//   part of the integrand (phase, 1/s², attenuation on both legs) is evaluated at the vertices of
//   an M x N screen lattice and interpolated, the light map and the shadow map per fragment; the
//   planes are accumulated in the frame buffer, optionally in 8 bits (quantised per plane and
//   saturating, the weakness the 2002 slides name).
// - interleaved (Keller and Heidrich 2001): the same planes, their depth offsets interleaved over
//   a k x k pixel pattern (pixel (x, y) samples at offset ((x mod k) + k (y mod k) + 1/2) / k² of a
//   plane step), then the pattern removed by a k x k box filter of the in-scattered light.
//
// Parameters reuse the block of beams.wgsl: n_planes planes; `cap` packs the lattice and options:
// bits 0-7 lattice columns M (0: per fragment), 8-15 rows N, 16-19 interleave k (1: none),
// bit 20 8-bit accumulation; `epsilon` holds the radiance that maps to 255 in 8 bits.
// Concatenated after physics.wgsl, lookups.wgsl and beams.wgsl.

@group(0) @binding(10) var<storage, read_write> scattered_image: array<vec4<f32>>;

fn lattice_m() -> u32 { return params.cap & 255u; }
fn lattice_n() -> u32 { return (params.cap >> 8u) & 255u; }
fn interleave() -> u32 { return max((params.cap >> 16u) & 15u, 1u); }
fn eight_bit() -> bool { return (params.cap & (1u << 20u)) != 0u; }

// The smooth part at the point of view depth z on the ray (o, d), light l, per unit emission:
// σ_s p e^{-σ_t (t_med + s_med)} / s² (point, spot) or σ_s p e^{-σ_t (t_med + s_in)}
// (directional), times the ray length per unit depth (1 / cos).
fn smooth_part(l: Light, d: vec3<f32>, z: f32, t0: f32) -> vec3<f32> {
    let o = params.cam_position.xyz;
    let cos_f = dot(d, params.cam_forward.xyz);
    let t = z / cos_f;
    let x = o + t * d;
    let st = medium.sigma_t.xyz;
    if l.kind == LIGHT_DIRECTIONAL {
        let a = exp(-st * ((t - t0) + directional_inside(medium, x, l.forward.xyz)));
        return medium.sigma_s.xyz * phase_eval(medium.model, medium.g, dot(l.forward.xyz, -d)) * a / cos_f;
    }
    let w = x - l.position.xyz;
    let s = length(w);
    let a = exp(-st * ((t - t0) + length_inside(medium, l.position.xyz, x)));
    return medium.sigma_s.xyz * phase_eval(medium.model, medium.g, dot(w / s, -d)) * a / (s * s * cos_f);
}

// The smooth part for pixel (px, py): per fragment, or bilinear between the lattice vertices.
fn smooth_at(l: Light, px: f32, py: f32, d: vec3<f32>, z: f32, t0: f32) -> vec3<f32> {
    let m = lattice_m();
    let n = lattice_n();
    if m == 0u || n == 0u {
        return smooth_part(l, d, z, t0);
    }
    // Lattice vertices at the image corners and m x n cells between.
    let gx = px / f32(params.width) * f32(m);
    let gy = py / f32(params.height) * f32(n);
    let i0 = min(floor(gx), f32(m) - 1.0);
    let j0 = min(floor(gy), f32(n) - 1.0);
    let fx = gx - i0;
    let fy = gy - j0;
    let cx = f32(params.width) / f32(m);
    let cy = f32(params.height) / f32(n);
    let a = smooth_part(l, direction_at(i0 * cx, j0 * cy), z, t0);
    let b = smooth_part(l, direction_at((i0 + 1.0) * cx, j0 * cy), z, t0);
    let c = smooth_part(l, direction_at(i0 * cx, (j0 + 1.0) * cy), z, t0);
    let e = smooth_part(l, direction_at((i0 + 1.0) * cx, (j0 + 1.0) * cy), z, t0);
    return mix(mix(a, b, fx), mix(c, e, fx), fy);
}

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let ray = pixel_ray(id.xy);
    _ = q_table[0];
    let index = id.y * params.width + id.x;
    out_image[index] = vec4<f32>(ray.radiance, 1.0);
    var sum = vec3<f32>(0.0);
    if ray.t1 > ray.t0 && max3(medium.sigma_s.xyz) > 0.0 {
        let k = interleave();
        let offset = (f32(id.x % k) + f32(k) * f32(id.y % k) + 0.5) / f32(k * k);
        let dz = (params.z_far - params.z_near) / f32(params.n_planes);
        let cos_f = dot(ray.d, params.cam_forward.xyz);
        let px = f32(id.x) + 0.5;
        let py = f32(id.y) + 0.5;
        for (var i = 0u; i < params.n_planes; i++) {
            let z = params.z_near + (f32(i) + offset) * dz;
            let t = z / cos_f;
            if t < ray.t0 || t > ray.t1 { continue; }
            let x = ray.o + t * ray.d;
            var plane = vec3<f32>(0.0);
            for (var j = 0u; j < params.n_lights; j++) {
                let l = lights[j];
                let vis = visible(l, x, 1.5);
                if vis == 0.0 { continue; }
                var e: vec3<f32>;
                if l.kind == LIGHT_DIRECTIONAL {
                    e = emitted(l, l.forward.xyz, x);
                } else {
                    e = emitted(l, normalize(x - l.position.xyz), x);
                }
                plane += smooth_at(l, px, py, ray.d, z, ray.t0) * e * (vis * dz);
            }
            if eight_bit() {
                // The frame buffer holds 8 bits of [0, white]: each plane is rounded to a step
                // of white/255 and the sum saturates at white.
                let white = params.epsilon;
                plane = round(plane / white * 255.0) / 255.0 * white;
                sum = min(sum + plane, vec3<f32>(white));
            } else {
                sum += plane;
            }
        }
    }
    scattered_image[index] = vec4<f32>(sum, 0.0);
}

// The k x k box filter that removes the interleaving pattern, added to the surface term.
@compute @workgroup_size(8, 8)
fn resolve(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let k = i32(interleave());
    var sum = vec3<f32>(0.0);
    var count = 0.0;
    let lo = -(k / 2);
    for (var dy = lo; dy < lo + k; dy++) {
        for (var dx = lo; dx < lo + k; dx++) {
            let x = i32(id.x) + dx;
            let y = i32(id.y) + dy;
            if x < 0 || y < 0 || x >= i32(params.width) || y >= i32(params.height) { continue; }
            sum += scattered_image[u32(y) * params.width + u32(x)].xyz;
            count += 1.0;
        }
    }
    let index = id.y * params.width + id.x;
    out_image[index] = vec4<f32>(out_image[index].xyz + sum / count, 1.0);
}
