// dobashi2002, planes pipeline: the hardware pipeline of the paper. Every sampling plane and
// every sub-plane is one full-screen draw, blended additively into a float target, back to
// front; draw (k, j) adds sub-plane j of slab k (dobashi2002/fused.wgsl's slab_contribution with
// only_j = j), and a first draw lays down the attenuated surface. The mathematics is the fused
// kernel's, so the two agree to float rounding. Concatenated after fused.wgsl.
//
// The instance index names the draw: k * cap + j for the sub-planes, n_planes * cap for the
// surface.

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
        return vec4<f32>(ray.radiance, 1.0);
    }
    if !has_medium(ray) {
        return vec4<f32>(0.0);
    }
    let k = v.draw / cap;
    let j = v.draw % cap;
    // Each fragment recomputes its pixel's estimate (cheap with a lattice; a pre-pass would save
    // the work per fragment).
    return vec4<f32>(slab_at(ray, pixel, k, pixel_budget(ray, pixel), i32(j)), 0.0);
}
