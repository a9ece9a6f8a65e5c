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

// From space (sky/space.wgsl): the nodes in a storage buffer, (ln S, kind) at 3 (j n_x + i),
// then (τ, 0), then (e^{-τ} B, 0), and a u32 a cell, how it is read (CELL_EXACT, ...).
@group(0) @binding(7) var<storage, read_write> space_nodes: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> space_cells: array<u32>;

fn space_at(i: u32, j: u32) -> u32 {
    return 3u * (j * space_node_count().x + i);
}

fn space_ls(i: u32, j: u32) -> vec4<f32> {
    return space_nodes[space_at(i, j)];
}

fn space_tau(i: u32, j: u32) -> vec3<f32> {
    return space_nodes[space_at(i, j) + 1u].xyz;
}

fn space_tb(i: u32, j: u32) -> vec3<f32> {
    return space_nodes[space_at(i, j) + 2u].xyz;
}

fn space_cell(i: u32, j: u32) -> u32 {
    return space_cells[j * (space_node_count().x - 1u) + i];
}

@compute @workgroup_size(8, 8)
fn sky_space_nodes(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = space_node_count();
    if id.x >= n.x || id.y >= n.y { return; }
    let ray = space_node_ray(id.x, id.y);
    let acc = slabs_along(ray);
    let k = space_at(id.x, id.y);
    space_nodes[k] = vec4<f32>(log(max(acc.s, vec3<f32>(1e-30))), f32(ray_kind(ray)));
    space_nodes[k + 1u] = vec4<f32>(-log(max(acc.t, vec3<f32>(1e-30))), 0.0);
    space_nodes[k + 2u] = vec4<f32>(acc.t * background(ray), 0.0);
}

@compute @workgroup_size(8, 8)
fn sky_space_cells(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = space_node_count();
    if id.x + 1u >= n.x || id.y + 1u >= n.y { return; }
    space_cells[id.y * (n.x - 1u) + id.x] = space_cell_kind(id.x, id.y);
}

// The pixels that integrate their own spheres are listed, and integrated by a dispatch of their
// own (sky_space_exact, indirect, 64 to a workgroup), so that the interpolating pass stays a
// small kernel and the integrating invocations are packed (lavapipe, earth-from-space at
// 720x480: with the integration inline, 182 ms a frame at 8 spheres and 391-507 ms at 64; listed,
// 124 and 392 ms). What is left is mostly the integrating pixels themselves: with the nodes on
// the pixels 11 % of the image at 720x480, about 30 % of the planet's disc, at the limb where the
// rays are long; with the table of rays and its bicubic tier 2-3 %, at the night side's limb.
struct SpaceList {
    groups: vec3<u32>,         // the exact pass's workgroups (an indirect dispatch's x, y, z)
    count: atomic<u32>,        // pixels listed this frame
    cubic_groups: vec3<u32>,   // the same of the bicubic cells' pixels (at byte 16)
    cubic_count: atomic<u32>,
}
@group(0) @binding(9) var<storage, read_write> space_list: SpaceList;
// The integrating pixels from the front, the bicubic ones from the back (each pixel is in one
// list at most; the array has room for both paddings).
@group(0) @binding(10) var<storage, read_write> space_pixels: array<u32>;

@compute @workgroup_size(1)
fn sky_space_reset() {
    space_list.groups = vec3<u32>(0u, 1u, 1u);
    atomicStore(&space_list.count, 0u);
    space_list.cubic_groups = vec3<u32>(0u, 1u, 1u);
    atomicStore(&space_list.cubic_count, 0u);
}

fn cubic_slot(k: u32) -> u32 {
    return arrayLength(&space_pixels) - 1u - k;
}

// Each pixel: what the ray ends on where it misses the air, its cell's bilinear interpolation
// where the cell interpolates so, else listed: for sky_space_cubic (a bicubic cell, 32 nodes'
// loads) or sky_space_exact (its own spheres). (Read inline, the bicubic pixels cost this pass
// about what the integrating ones cost: lavapipe runs a branch for a whole vector of lanes
// where one needs it, and the bicubic band is wide.)
@compute @workgroup_size(8, 8)
fn sky_from_space_nodes(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= sky.width || id.y >= sky.height { return; }
    let ray = sky_ray(id.xy);
    let kind = ray_kind(ray);
    let at = id.y * sky.width + id.x;
    if kind == 0u {
        sky_image[at] = vec4<f32>(background(ray), 1.0);
        return;
    }
    let v = space_interpolated(id.xy, ray, kind, false);
    if v.w == 1.0 {
        sky_image[at] = v;
        return;
    }
    if v.w == 2.0 {
        space_pixels[cubic_slot(atomicAdd(&space_list.cubic_count, 1u))] = at;
        return;
    }
    space_pixels[atomicAdd(&space_list.count, 1u)] = at;
}

// The two passes' workgroups, and each list padded to a whole last workgroup with NO_PIXEL
// (those passes cannot read the counts: the header is their indirect buffer then).
const NO_PIXEL: u32 = 0xffffffffu;

@compute @workgroup_size(64)
fn sky_space_groups(@builtin(local_invocation_index) i: u32) {
    let count = atomicLoad(&space_list.count);
    let groups = (count + 63u) / 64u;
    if count + i < groups * 64u { space_pixels[count + i] = NO_PIXEL; }
    let cubic = atomicLoad(&space_list.cubic_count);
    let cubic_groups = (cubic + 63u) / 64u;
    if cubic + i < cubic_groups * 64u { space_pixels[cubic_slot(cubic + i)] = NO_PIXEL; }
    if i == 0u {
        space_list.groups = vec3<u32>(groups, 1u, 1u);
        space_list.cubic_groups = vec3<u32>(cubic_groups, 1u, 1u);
    }
}

@compute @workgroup_size(64)
fn sky_space_exact(@builtin(global_invocation_id) id: vec3<u32>) {
    let at = space_pixels[id.x];
    if at == NO_PIXEL { return; }
    let ray = sky_ray(vec2<u32>(at % sky.width, at / sky.width));
    let acc = slabs_along(ray);
    sky_image[at] = vec4<f32>(acc.s + acc.t * background(ray), 1.0);
}

@compute @workgroup_size(64)
fn sky_space_cubic(@builtin(global_invocation_id) id: vec3<u32>) {
    let at = space_pixels[cubic_slot(id.x)];
    if at == NO_PIXEL { return; }
    let pixel = vec2<u32>(at % sky.width, at / sky.width);
    let ray = sky_ray(pixel);
    sky_image[at] = vec4<f32>(space_cubic_radiance(pixel, ray, ray_kind(ray)), 1.0);
}
