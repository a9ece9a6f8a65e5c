// The trivial kernel (Kernel::Trivial): the frame of every light-beam kernel and nothing
// else. It reads the camera pass's output through pixel_ray (the surface or the background,
// attenuated to the eye) and writes the image, with the same bindings, workgroup size and
// dispatch as the methods, so that `airlight bench frames` can give each method's time as a
// multiple of it. Concatenated after physics.wgsl, lookups.wgsl and beams.wgsl.

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height { return; }
    let ray = pixel_ray(id.xy);
    out_image[id.y * params.width + id.x] = vec4<f32>(ray.radiance, 1.0);
}
