// raymarch as a full-screen fragment shader (beams/fragment.rs): each pixel a fragment, the
// same march as the compute entry point. Concatenated after raymarch/raymarch.wgsl (rewritten
// for fragment passes), beams/fragment_data.wgsl and full_screen.wgsl.

@fragment
fn render_fs(v: FullScreen) -> @location(0) vec4<f32> {
    return vec4<f32>(march(texel_of(v)), 1.0);
}
