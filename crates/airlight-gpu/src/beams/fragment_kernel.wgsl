// raymarch as a full-screen fragment shader (beams/fragment.rs): each pixel a fragment, the
// same march as the compute entry point. Concatenated after raymarch/raymarch.wgsl (rewritten
// for fragment passes) and beams/fragment_data.wgsl.

struct FullScreen {
    @builtin(position) clip: vec4<f32>,
}

@vertex
fn full_screen_vs(@builtin(vertex_index) vi: u32) -> FullScreen {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    return FullScreen(vec4<f32>(xy, 0.0, 1.0));
}

@fragment
fn render_fs(v: FullScreen) -> @location(0) vec4<f32> {
    return vec4<f32>(march(vec2<u32>(u32(v.clip.x), u32(v.clip.y))), 1.0);
}
