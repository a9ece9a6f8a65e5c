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

// From space (ours): the sampling spheres integrated at a grid of nodes, every space_cell-th
// pixel in each direction (node (i, j) at the centre of pixel (i c, j c), the last row and
// column past the image's edge), and each pixel interpolated bilinearly between its cell's four
// nodes where that is accurate, else integrated itself. Seen from space the planet's image is
// smooth but along two curves, the limb (a ring of air a few pixels wide around the disc) and
// the terminator, so most cells interpolate and a frame costs about 1 / c² of the per-pixel
// one plus the cells along those curves (c = 4: at 720x480 11 % of the pixels integrate; c = 8
// left more cells along the curves integrating and was slower).
//
// When a cell interpolates: bilinear interpolation reproduces 1, x, y and xy exactly, so its
// error inside a cell of h pixels is about (h² / 8)(|f_xx| + |f_yy|), and h² f_xx is the nodes'
// second difference D_xx = f(i-1) - 2 f(i) + f(i+1). What is interpolated is ln S, the log of
// the in-scattered radiance (past the terminator S falls off nearly exponentially, which ln S
// follows with a line: interpolating S itself left 16 % of the pixels integrating, ln S 11 %),
// and the optical depth τ; the pixel is L = S + e^{-τ} B with B what the ray ends on, so errors
// δ ln S, δτ make an error S δ ln S + e^{-τ} B δτ in L. A cell interpolates when its four
// nodes' rays are of one kind, through the air only or to the ground (a cell that the ring or
// the disc's edge crosses never does), and at each of its four corners, per channel,
//   (S (|D_xx ln S| + |D_yy ln S|) + e^{-τ} B (|D_xx τ| + |D_yy τ|)) / 8 <= SPACE_TOLERANCE L.
// SPACE_TOLERANCE 4e-3: at 720x480 the image's error against the reference went from 5.8e-4
// (per pixel, relative RMSE) to 7.1e-4, energy-weighted from 4.9e-5 to 1.9e-4; 1e-2 saved 2 %
// of the pixels more for 9.7e-4 / 3.2e-4. A pixel whose own ray is of another kind than its
// nodes' (a sliver of the ring between them) integrates itself. Never interpolated: what the
// ray ends on (the sun's disc, the lit ground: background(), per pixel). Rays that miss the air
// are not integrated at all.
@group(0) @binding(7) var<storage, read_write> space_nodes: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> space_cells: array<u32>;

const SPACE_TOLERANCE: f32 = 4e-3;

fn space_node_count() -> vec2<u32> {
    return vec2<u32>((sky.width - 1u) / sky.space_cell + 2u, (sky.height - 1u) / sky.space_cell + 2u);
}

// Node (i, j): (ln S, kind) at 3 (j n_x + i), then (τ, 0), then (e^{-τ} B, 0).
@compute @workgroup_size(8, 8)
fn sky_space_nodes(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = space_node_count();
    if id.x >= n.x || id.y >= n.y { return; }
    let ray = ray_toward(direction_at(vec2<f32>(id.xy * sky.space_cell) + 0.5));
    let acc = slabs_along(ray);
    let k = 3u * (id.y * n.x + id.x);
    space_nodes[k] = vec4<f32>(log(max(acc.s, vec3<f32>(1e-30))), f32(ray_kind(ray)));
    space_nodes[k + 1u] = vec4<f32>(-log(max(acc.t, vec3<f32>(1e-30))), 0.0);
    space_nodes[k + 2u] = vec4<f32>(acc.t * background(ray), 0.0);
}

fn space_node(i: u32, j: u32, n: vec2<u32>) -> u32 {
    return 3u * (min(j, n.y - 1u) * n.x + min(i, n.x - 1u));
}

// Cell (i, j), between nodes (i, j) and (i + 1, j + 1): 1 where its pixels interpolate.
@compute @workgroup_size(8, 8)
fn sky_space_cells(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = space_node_count();
    if id.x + 1u >= n.x || id.y + 1u >= n.y { return; }
    let kind = space_nodes[space_node(id.x, id.y, n)].w;
    var fits = kind != 0.0;
    for (var c = 0u; c < 4u; c++) {
        let i = id.x + (c & 1u);
        let j = id.y + (c >> 1u);
        let k = space_node(i, j, n);
        // Neighbours clamped at the grid's edge (a one-sided difference there: stricter).
        let l = space_node(max(i, 1u) - 1u, j, n);
        let r = space_node(i + 1u, j, n);
        let u = space_node(i, max(j, 1u) - 1u, n);
        let d = space_node(i, j + 1u, n);
        let s = space_nodes[k];
        let t = space_nodes[k + 1u].xyz;
        let lit = exp(s.xyz);
        let ds = abs(space_nodes[l].xyz + space_nodes[r].xyz - 2.0 * s.xyz)
            + abs(space_nodes[u].xyz + space_nodes[d].xyz - 2.0 * s.xyz);
        let dt = abs(space_nodes[l + 1u].xyz + space_nodes[r + 1u].xyz - 2.0 * t)
            + abs(space_nodes[u + 1u].xyz + space_nodes[d + 1u].xyz - 2.0 * t);
        let tb = space_nodes[k + 2u].xyz;
        fits = fits && s.w == kind && all(lit * ds + tb * dt <= 8.0 * SPACE_TOLERANCE * (lit + tb));
    }
    space_cells[id.y * (n.x - 1u) + id.x] = u32(fits);
}

// The pixels that integrate their own spheres are listed, and integrated by a dispatch of their
// own (sky_space_exact, indirect, 64 to a workgroup), so that the interpolating pass stays a
// small kernel and the integrating invocations are packed (lavapipe, earth-from-space at
// 720x480: with the integration inline, 182 ms a frame at 8 spheres and 391-507 ms at 64; listed,
// 124 and 392 ms). What is left is mostly the integrating pixels themselves: the 11 % of the
// image that integrates is about 30 % of the planet's disc, at the limb where the rays are long.
struct SpaceList {
    groups: vec3<u32>,         // the exact pass's workgroups (an indirect dispatch's x, y, z)
    count: atomic<u32>,        // pixels listed this frame
}
@group(0) @binding(9) var<storage, read_write> space_list: SpaceList;
@group(0) @binding(10) var<storage, read_write> space_pixels: array<u32>;

@compute @workgroup_size(1)
fn sky_space_reset() {
    space_list.groups = vec3<u32>(0u, 1u, 1u);
    atomicStore(&space_list.count, 0u);
}

// Each pixel: what the ray ends on where it misses the air, its cell's interpolation where the
// cell interpolates, else listed for sky_space_exact.
@compute @workgroup_size(8, 8)
fn sky_from_space_nodes(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= sky.width || id.y >= sky.height { return; }
    let pixel = id.xy;
    let ray = sky_ray(pixel);
    let kind = ray_kind(ray);
    let at = id.y * sky.width + id.x;
    if kind == 0u {
        sky_image[at] = vec4<f32>(background(ray), 1.0);
        return;
    }
    let n = space_node_count();
    let g = pixel / sky.space_cell;
    let k00 = 3u * (g.y * n.x + g.x);
    let k01 = k00 + 3u * n.x;
    let s00 = space_nodes[k00];
    if space_cells[g.y * (n.x - 1u) + g.x] == 1u && s00.w == f32(kind) {
        let f = vec2<f32>(pixel % sky.space_cell) / f32(sky.space_cell);
        let s = exp(mix(mix(s00.xyz, space_nodes[k00 + 3u].xyz, f.x), mix(space_nodes[k01].xyz, space_nodes[k01 + 3u].xyz, f.x), f.y));
        let tau = mix(mix(space_nodes[k00 + 1u].xyz, space_nodes[k00 + 4u].xyz, f.x),
            mix(space_nodes[k01 + 1u].xyz, space_nodes[k01 + 4u].xyz, f.x), f.y);
        sky_image[at] = vec4<f32>(s + exp(-tau) * background(ray), 1.0);
        return;
    }
    space_pixels[atomicAdd(&space_list.count, 1u)] = at;
}

// The exact pass's workgroups, and the list padded to a whole last workgroup with NO_PIXEL (the
// exact pass cannot read the count: its header is the dispatch's indirect buffer then).
const NO_PIXEL: u32 = 0xffffffffu;

@compute @workgroup_size(64)
fn sky_space_groups(@builtin(local_invocation_index) i: u32) {
    let count = atomicLoad(&space_list.count);
    let groups = (count + 63u) / 64u;
    if count + i < groups * 64u { space_pixels[count + i] = NO_PIXEL; }
    if i == 0u { space_list.groups = vec3<u32>(groups, 1u, 1u); }
}

@compute @workgroup_size(64)
fn sky_space_exact(@builtin(global_invocation_id) id: vec3<u32>) {
    let at = space_pixels[id.x];
    if at == NO_PIXEL { return; }
    let ray = sky_ray(vec2<u32>(at % sky.width, at / sky.width));
    let acc = slabs_along(ray);
    sky_image[at] = vec4<f32>(acc.s + acc.t * background(ray), 1.0);
}
