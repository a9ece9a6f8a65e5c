// One triangle that covers the target, from the vertex index alone (no vertex buffer), for the
// passes whose fragments are texels or pixels (sky/textures.wgsl, beams/fragment_kernel.wgsl,
// display.wgsl, embed/composite.wgsl).

struct FullScreen {
    @builtin(position) clip: vec4<f32>,
}

// The triangle's vertex vi at depth z (0 for full_screen_vs; other depths for passes that test
// a depth buffer, sky/textures.wgsl).
fn full_screen_at(vi: u32, z: f32) -> FullScreen {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    return FullScreen(vec4<f32>(xy, z, 1.0));
}

@vertex
fn full_screen_vs(@builtin(vertex_index) vi: u32) -> FullScreen {
    return full_screen_at(vi, 0.0);
}

// The fragment's texel or pixel (its centre is at half-integer window coordinates).
fn texel_of(v: FullScreen) -> vec2<u32> {
    return vec2<u32>(u32(v.clip.x), u32(v.clip.y));
}
