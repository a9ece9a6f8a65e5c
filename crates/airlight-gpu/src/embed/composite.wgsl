// The embedding's composite (embed.rs): airlight's image written into the host's colour target.
// The beams' image already holds the host's colour attenuated by the medium plus the light
// scattered into each ray, so it replaces the target; the sky alone is written only where the
// host drew nothing (its depth at the clear value), behind the host's geometry.

struct Composite {
    stride: u32,      // pixels from one row of `image` to the next
    sky_only: u32,    // 1: keep the host's pixels where it drew geometry
    far_depth: f32,
    _p: u32,
}

@group(0) @binding(0) var<uniform> comp: Composite;
@group(0) @binding(1) var<storage, read> image: array<vec4<f32>>;
@group(0) @binding(2) var host_depth: texture_depth_2d;

@fragment
fn fs(@builtin(position) clip: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<u32>(clip.xy);
    if comp.sky_only != 0u && textureLoad(host_depth, vec2<i32>(p), 0) != comp.far_depth {
        discard;
    }
    return vec4<f32>(image[p.y * comp.stride + p.x].rgb, 1.0);
}
