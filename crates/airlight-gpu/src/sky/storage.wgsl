// The sky's compute passes (sky.rs): its tables in storage buffers, its image a storage buffer
// and the table of view directions a storage texture. Concatenated after sky/sky.wgsl and
// sky/view_table.wgsl; sky/textures.wgsl is the same passes drawn by fragment shaders.

@group(0) @binding(1) var<storage, read_write> columns: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> ms_table: array<vec4<f32>>;

fn column_texel(i: u32, j: u32) -> vec3<f32> {
    return columns[j * sky.nx_mu + i].xyz;
}

fn ms_texel(i: u32, j: u32) -> vec3<f32> {
    return ms_table[j * 32u + i].xyz;
}

@compute @workgroup_size(64)
fn build_columns(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= sky.nx_mu * sky.nx_r { return; }
    columns[id.x] = vec4<f32>(column_node(id.x % sky.nx_mu, id.x / sky.nx_mu), 0.0);
}

// The fused pipeline: one full-screen pass over the planes of each pixel.
@group(0) @binding(2) var<storage, read_write> sky_image: array<vec4<f32>>;

@compute @workgroup_size(8, 8)
fn sky_fused(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= sky.width || id.y >= sky.height { return; }
    sky_image[id.y * sky.width + id.x] = vec4<f32>(sky_pixel(id.xy), 1.0);
}

// The table of view directions, stored; its texel format is rgba32float where the device
// filters it, else rgba16float (VIEW_FORMAT, replaced by the host).
@group(0) @binding(4) var view_table_out: texture_storage_2d_array<VIEW_FORMAT, write>;

// Texel (i, j) of half id.z (0: sky, 1: ground).
@compute @workgroup_size(8, 8)
fn build_view_table(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= sky.view_azimuths || id.y >= sky.view_rows { return; }
    let a = view_node(id.x, id.y, id.z == 1u);
    for (var c = 0u; c < 3u; c++) {
        textureStore(view_table_out, id.xy, 3u * id.z + c, vec4<f32>(a[c], a[3][c]));
    }
}

@compute @workgroup_size(8, 8)
fn sky_from_view_table(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= sky.width || id.y >= sky.height { return; }
    sky_image[id.y * sky.width + id.x] = vec4<f32>(sky_pixel_from_view_table(id.xy), 1.0);
}
