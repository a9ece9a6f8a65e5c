// dobashi2002, planes pipeline: the hardware pipeline of the paper. Every sampling plane and
// every sub-plane is one full-screen draw, blended additively into a float target, back to
// front; draw (k, j) adds sub-plane j of slab k (dobashi2002/fused.wgsl's slab_contribution with
// only_j = j), and a first draw lays down the attenuated surface. The mathematics is the fused
// kernel's, so the two agree to float rounding. Concatenated after fused.wgsl.
//
// The instance index names the draw: k * cap + j for the sub-planes, n_planes * cap for the
// surface. A pre-pass (`plane_prepass`) stores each pixel's sub-plane budget and the largest
// m_k any pixel wants per slab, which the CPU reads back to issue only the draws some pixel
// needs (the paper decides m_k on the CPU, per slab, the same way).

@group(0) @binding(13) var<storage, read_write> pixel_budgets: array<f32>;
@group(0) @binding(14) var<storage, read_write> slab_draws: array<atomic<u32>>;

@compute @workgroup_size(8, 8)
fn plane_prepass(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let ray = pixel_ray(id.xy);
    if !has_medium(ray) { return; }
    let budget = pixel_budget(ray, id.xy);
    pixel_budgets[id.y * params.width + id.x] = budget;
    counting = 2u;
    for (var k = 0u; k < params.n_planes; k++) {
        let m = u32(slab_at(ray, id.xy, k, budget, -1).x);
        if m > 0u { atomicMax(&slab_draws[k], m); }
    }
}

struct PlaneOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) draw: u32,
}

@vertex
fn plane_vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) draw: u32) -> PlaneOut {
    // One triangle covering the screen.
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    var o: PlaneOut;
    o.clip = vec4<f32>(xy, 0.0, 1.0);
    o.draw = draw;
    return o;
}

@fragment
fn plane_fs(v: PlaneOut) -> @location(0) vec4<f32> {
    let pixel = vec2<u32>(u32(v.clip.x), u32(v.clip.y));
    let ray = pixel_ray(pixel);
    let cap = params.cap;
    if v.draw == params.n_planes * cap {
        return vec4<f32>(select(ray.radiance, vec3<f32>(0.0), params.show_sub_planes != 0u), 1.0);
    }
    if !has_medium(ray) {
        return vec4<f32>(0.0);
    }
    let k = v.draw / cap;
    let j = v.draw % cap;
    if params.show_sub_planes != 0u {
        // The diagnostic: every pixel's counts, once (in the draw of sub-plane 0).
        if j != 0u { return vec4<f32>(0.0); }
        counting = 1u;
    }
    var only_j = i32(j);
    if counting == 1u { only_j = -1; }
    return vec4<f32>(slab_at(ray, pixel, k, pixel_budgets[pixel.y * params.width + pixel.x], only_j), 0.0);
}
