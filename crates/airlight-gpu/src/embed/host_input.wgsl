// The embedding's host pass (embed.rs): the host's colour and depth turned into what airlight's
// camera pass writes, so that the scattering kernels run unchanged on the host's view.
//
// A pixel whose depth is the host's clear value (`far_depth`) sees the background: the kernels'
// `hit_t` is negative there and the host's colour becomes the background behind the medium.
// Elsewhere the depth is unprojected through the host's inverse view-projection to the world
// point x, the hit distance is |x - camera|, and the host's colour is the radiance leaving the
// surface towards the eye, before the medium (the kernels attenuate it and add the beams).

struct Host {
    world_from_clip: mat4x4<f32>, // the inverse of the host's view-projection
    position: vec4<f32>,          // the camera (m)
    width: u32,
    height: u32,
    far_depth: f32,               // the depth the host clears to (1 for wgpu's 0..1 depth, 0 reversed)
    _p: u32,
}

@group(0) @binding(0) var<uniform> host: Host;
@group(0) @binding(1) var host_color: texture_2d<f32>;
@group(0) @binding(2) var host_depth: texture_depth_2d;
@group(0) @binding(3) var surface_out: texture_storage_2d<rgba32float, write>;
@group(0) @binding(4) var hit_out: texture_storage_2d<r32float, write>;
@group(0) @binding(5) var<storage, read_write> background: array<vec4<f32>>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= host.width || id.y >= host.height { return; }
    let p = vec2<i32>(id.xy);
    let c = textureLoad(host_color, p, 0).rgb;
    let z = textureLoad(host_depth, p, 0);
    var t = -1.0;
    var surface = vec3<f32>(0.0);
    if z != host.far_depth {
        // Pixel centres as beams.wgsl's pixel_ray, y down.
        let ndc = vec2<f32>((f32(id.x) + 0.5) / f32(host.width) * 2.0 - 1.0, 1.0 - (f32(id.y) + 0.5) / f32(host.height) * 2.0);
        let w = host.world_from_clip * vec4<f32>(ndc, z, 1.0);
        t = length(w.xyz / w.w - host.position.xyz);
        surface = c;
    }
    textureStore(surface_out, p, vec4<f32>(surface, 1.0));
    textureStore(hit_out, p, vec4<f32>(t, 0.0, 0.0, 0.0));
    background[id.y * host.width + id.x] = vec4<f32>(c, 1.0);
}
