// The sky's planes pipeline: the paper's hardware form. One full-screen draw lays down the
// background (ground, sun disc or black), then each sampling plane, back to front, is drawn with
// dual-source blending: the fragment's first output is the slab's scattered light S, its second
// the slab's attenuation dg_v, and the blend FB = 1 * S + dg_v * FB is the paper's
// FB = FB * dg_v + F R g_l, per channel. Concatenated after sky.wgsl (and `enable
// dual_source_blending;` before everything).

struct SkyPlaneV {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) draw: u32,
}

struct SkyPlaneOut {
    @location(0) @blend_src(0) color: vec4<f32>,
    @location(0) @blend_src(1) factor: vec4<f32>,
}

@vertex
fn sky_plane_vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) draw: u32) -> SkyPlaneV {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    var o: SkyPlaneV;
    o.clip = vec4<f32>(xy, 0.0, 1.0);
    o.draw = draw;
    return o;
}

// Draw layer_count() is the background; draw k below it is layer k (a plane, or a layer
// between sampling spheres).
@fragment
fn sky_plane_fs(v: SkyPlaneV) -> SkyPlaneOut {
    let ray = sky_ray(vec2<u32>(u32(v.clip.x), u32(v.clip.y)));
    var o: SkyPlaneOut;
    if v.draw == layer_count() {
        o.color = vec4<f32>(background(ray), 1.0);
        o.factor = vec4<f32>(0.0);
        return o;
    }
    o.color = vec4<f32>(0.0);
    o.factor = vec4<f32>(1.0);
    if ray.t1 > ray.t0 {
        let sl = slab(ray, v.draw);
        o.color = vec4<f32>(sl.s, 0.0);
        o.factor = vec4<f32>(sl.dg, 1.0);
    }
    return o;
}
