// The sky's passes drawn by fragment shaders (sky/fragment.rs), for devices without compute
// shaders or storage buffers (WebGL2): the same mathematics as sky/storage.wgsl's compute
// passes, each texel or pixel a fragment of a full-screen triangle, the tables read from
// textures (textureLoad, their texels exact) and the table of view directions drawn three
// layers at a time. Concatenated after sky/sky.wgsl, sky/view_table.wgsl and full_screen.wgsl.

@group(0) @binding(1) var columns_texture: texture_2d<f32>;
@group(0) @binding(3) var ms_texture: texture_2d<f32>;

fn column_texel(i: u32, j: u32) -> vec3<f32> {
    return textureLoad(columns_texture, vec2<i32>(i32(i), i32(j)), 0).xyz;
}

fn ms_texel(i: u32, j: u32) -> vec3<f32> {
    return textureLoad(ms_texture, vec2<i32>(i32(i), i32(j)), 0).xyz;
}

// The column table, nx_mu x nx_r texels.
@fragment
fn build_columns_fs(v: FullScreen) -> @location(0) vec4<f32> {
    let p = texel_of(v);
    return vec4<f32>(column_node(p.x, p.y), 0.0);
}

// The three layers of one half of the table of view directions (A_R, A_M, A_S; τ in w).
struct ViewTexels {
    @location(0) a_r: vec4<f32>,
    @location(1) a_m: vec4<f32>,
    @location(2) a_s: vec4<f32>,
}

fn view_texels(v: FullScreen, ground: bool) -> ViewTexels {
    let p = texel_of(v);
    let a = view_node(p.x, p.y, ground);
    return ViewTexels(vec4<f32>(a[0], a[3].x), vec4<f32>(a[1], a[3].y), vec4<f32>(a[2], a[3].z));
}

@fragment
fn build_view_sky_fs(v: FullScreen) -> ViewTexels {
    return view_texels(v, false);
}

@fragment
fn build_view_ground_fs(v: FullScreen) -> ViewTexels {
    return view_texels(v, true);
}

// The pixels: every pixel its own planes or spheres, or through the table.
@fragment
fn sky_fused_fs(v: FullScreen) -> @location(0) vec4<f32> {
    return vec4<f32>(sky_pixel(texel_of(v)), 1.0);
}

@fragment
fn sky_from_view_table_fs(v: FullScreen) -> @location(0) vec4<f32> {
    return vec4<f32>(sky_pixel_from_view_table(texel_of(v)), 1.0);
}

// From space (sky/space.wgsl), with the table of rays: the nodes in two rgba32float textures,
// (ln S, kind) and (τ, 0) (two targets of 16 bytes: WebGL2's 32 bytes a sample), e^{-τ} B
// evaluated again from the node's ray where the cells' test asks for it, and the cells in an
// rgba8unorm texture (x: half how the cell is read, 0, 1/2 or 1). The pixels in three draws
// (below; no list here).
@group(0) @binding(7) var space_ls_texture: texture_2d<f32>;
@group(0) @binding(8) var space_tau_texture: texture_2d<f32>;
@group(0) @binding(9) var space_cells_texture: texture_2d<f32>;

fn space_ls(i: u32, j: u32) -> vec4<f32> {
    return textureLoad(space_ls_texture, vec2<i32>(i32(i), i32(j)), 0);
}

fn space_tau(i: u32, j: u32) -> vec3<f32> {
    return textureLoad(space_tau_texture, vec2<i32>(i32(i), i32(j)), 0).xyz;
}

fn space_tb(i: u32, j: u32) -> vec3<f32> {
    return exp(-space_tau(i, j)) * background(space_node_ray(i, j));
}

fn space_cell(i: u32, j: u32) -> u32 {
    return u32(round(2.0 * textureLoad(space_cells_texture, vec2<i32>(i32(i), i32(j)), 0).x));
}

struct SpaceTexels {
    @location(0) ls: vec4<f32>,
    @location(1) tau: vec4<f32>,
}

@fragment
fn sky_space_nodes_fs(v: FullScreen) -> SpaceTexels {
    let p = texel_of(v);
    let ray = space_node_ray(p.x, p.y);
    let acc = slabs_along(ray);
    return SpaceTexels(
        vec4<f32>(log(max(acc.s, vec3<f32>(1e-30))), f32(ray_kind(ray))),
        vec4<f32>(-log(max(acc.t, vec3<f32>(1e-30))), 0.0),
    );
}

@fragment
fn sky_space_cells_fs(v: FullScreen) -> @location(0) vec4<f32> {
    let p = texel_of(v);
    return vec4<f32>(0.5 * f32(space_cell_kind(p.x, p.y)), 0.0, 0.0, 1.0);
}

// The pixels from space in three draws (sky/fragment.rs), for lavapipe runs a branch's code for
// every fragment of a block where one needs it, and a fragment cannot hand its pixel to a packed
// pass: the first draws what interpolates bilinearly (or misses the air) and marks the others in
// the depth buffer, SPACE_CUBIC_DEPTH where a bicubic cell serves and SPACE_EXACT_DEPTH where the
// pixel integrates; the second and third are drawn at those depths with an equal test, so only
// the marked pixels run their shaders (a block with none is skipped before shading). (One
// shader doing all three cost 4x the compute path's frame: 204-212 ms at 1280x720 with its
// pixels on the disc writing a constant, against 240 ms doing the work.)
const SPACE_CUBIC_DEPTH: f32 = 0.25;
const SPACE_EXACT_DEPTH: f32 = 0.75;

struct SpacePixel {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn sky_from_space_table_fs(v: FullScreen) -> SpacePixel {
    let pixel = texel_of(v);
    let ray = sky_ray(pixel);
    let kind = ray_kind(ray);
    if kind == 0u { return SpacePixel(vec4<f32>(background(ray), 1.0), 0.0); }
    let l = space_interpolated(pixel, ray, kind, false);
    if l.w == 1.0 { return SpacePixel(l, 0.0); }
    return SpacePixel(vec4<f32>(0.0, 0.0, 0.0, 1.0), select(SPACE_EXACT_DEPTH, SPACE_CUBIC_DEPTH, l.w == 2.0));
}

@vertex
fn full_screen_cubic_vs(@builtin(vertex_index) vi: u32) -> FullScreen {
    return full_screen_at(vi, SPACE_CUBIC_DEPTH);
}

@vertex
fn full_screen_exact_vs(@builtin(vertex_index) vi: u32) -> FullScreen {
    return full_screen_at(vi, SPACE_EXACT_DEPTH);
}

@fragment
fn sky_space_cubic_fs(v: FullScreen) -> @location(0) vec4<f32> {
    let pixel = texel_of(v);
    let ray = sky_ray(pixel);
    return vec4<f32>(space_cubic_radiance(pixel, ray, ray_kind(ray)), 1.0);
}

@fragment
fn sky_space_exact_fs(v: FullScreen) -> @location(0) vec4<f32> {
    let ray = sky_ray(texel_of(v));
    let acc = slabs_along(ray);
    return vec4<f32>(acc.s + acc.t * background(ray), 1.0);
}
