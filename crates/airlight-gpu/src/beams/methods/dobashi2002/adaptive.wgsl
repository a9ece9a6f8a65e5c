// dobashi2002, fewer rays (ours): the lit-interval path on an adaptive subset of the pixels.
// Concatenated after intervals.wgsl; used where IntervalParams.coarse > 1.
//
// The in-scattered radiance L_s of a view ray is smooth across the screen except at depth
// breaks (a surface's silhouette), shadow edges and the glow of a light. Three passes, in the
// spirit of the epipolar and reduced-resolution methods (Engelhardt and Dachsbacher 2010;
// Yusov 2013) but on the screen's own lattice, so no resampling is needed:
//
// 1. `coarse_intervals`: every f-th pixel in x and y (f = `coarse`, the last row and column
//    included) is computed exactly; its L_s and ray end t_1 are kept in the lattice.
// 2. `fill_intervals`: every other pixel takes L_s by bilinear interpolation of the four
//    lattice pixels around it where that is accurate. Linear interpolation over a step errs
//    by at most 1/8 of the second difference of a smooth function, and a break between lattice
//    pixels (a silhouette, a shadow or cone edge, a light's glow) makes the second differences
//    next to it as large as the jump. So with B the largest second difference, along x or y,
//    at the cell's four corners (of L_s's largest channel, and of t_1):
//        B(L_s) / 8 <= tolerance * max_c (L_0 + min_k L_s,k)_c,   B(t_1) / 8 <= depth_tolerance t_1
//    (L_0 the pixel's own attenuated surface or background, so the test is relative to what
//    the pixel shows, as the per-pixel error is). Otherwise the pixel is listed: each 8x8 tile
//    (one workgroup) lists its pixels in its own block, in scan order, and a tile with any
//    appends its index to the tiles' list.
// 3. `exact_args` turns the tiles' count into an indirect dispatch, and `exact_intervals`
//    computes the listed pixels exactly, a workgroup a tile.
//
// Why per tile: a pixel's result on lavapipe depended on which pixels shared its SIMD group
// (the same pixel, computed in another company, came out up to 10 % darker; issue 26), and a
// list filled by one global atomic counter put pixels from all over the screen together in an
// order that changed with the machine's load, so frames differed and a CI run under load saw
// `lamp` at `high` 3 % off. With a tile's block in scan order each SIMD group holds the same
// neighbouring pixels every frame, as in the every-pixel render; only the order of the tiles'
// list varies, and it does not change what a workgroup computes.
//
//    A pixel whose ray passes near a light's position is listed whatever its corners read
//    (`near_a_light`): there a spot's cone is narrower than the lattice, so all four corners
//    can miss it and agree on no light while the pixel between them holds the apex's glow.
//
// Limits: a feature narrower than the lattice's spacing that no corner sees (a thin shadow
// between four lit corners, a spot's whole beam thinner than a cell) is interpolated over; the
// presets' spacing is chosen so that the bundled scenes stay within their documented error
// (docs/results.md).

// The lattice and the exact lists in one buffer (a browser's device has 8 storage buffers a
// stage). `cells` holds the lattice's (L_s, t_1) as f32 bits, row by row; then a block of 17
// cells a tile: (count, 0, 0, 0) and its listed pixels' indices, four to a cell; then the
// tiles' list, a tile index a cell. Each cell is written whole, or by one invocation: nothing
// writes a part of a cell that another invocation writes too.
struct Adaptive {
    listed: atomic<u32>,        // pixels listed (cleared each frame): the work's counter
    groups_x: u32,              // exact_args: the exact pass's dispatch (copied to the
    groups_y: u32,              //   indirect buffer between the passes)
    groups_z: u32,
    tiles: atomic<u32>,         // tiles with a listed pixel (cleared each frame)
    pad0: u32,
    pad1: u32,
    pad2: u32,
    cells: array<vec4<u32>>,
}
@group(0) @binding(20) var<storage, read_write> adaptive: Adaptive;

// Most workgroups along x of the exact pass's dispatch (the rest go along y).
const EXACT_ROW: u32 = 32768u;
// Cells a tile's block takes: its count, then 64 indices.
const TILE_CELLS: u32 = 17u;

// Lattice points along x and y: ceil((size - 1) / f) + 1.
fn lattice_size() -> vec2<u32> {
    let f = iparams.coarse;
    return vec2<u32>((params.width + f - 2u) / f + 1u, (params.height + f - 2u) / f + 1u);
}

// Tiles of 8x8 pixels along x and y.
fn tile_grid() -> vec2<u32> {
    return vec2<u32>((params.width + 7u) / 8u, (params.height + 7u) / 8u);
}

// The first cell of tile k's block, and of the tiles' list.
fn tile_block(k: u32) -> u32 {
    let n = lattice_size();
    return n.x * n.y + k * TILE_CELLS;
}
fn tile_list() -> u32 {
    let g = tile_grid();
    return tile_block(g.x * g.y);
}

// The pixel of lattice point c.
fn lattice_pixel(c: vec2<u32>) -> vec2<u32> {
    return min(c * iparams.coarse, vec2<u32>(params.width - 1u, params.height - 1u));
}

// The four entry points bind the same resources, so that one list of entries fits each one's
// derived layout: what the fill and the dispatch passes do not read is touched here.
fn same_bindings() {
    _ = lights[0];
    _ = map_texels[0];
    _ = q_table[0];
    touch_visibility();
    _ = iparams.cap;
    _ = params.width;
    _ = medium.sigma_t;
    _ = air.sigma_t;
    _ = background_image[0];
    _ = out_image[0];
}

@compute @workgroup_size(8, 8)
fn coarse_intervals(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = lattice_size();
    if id.x >= n.x || id.y >= n.y { return; }
    let p = lattice_pixel(id.xy);
    let ray = pixel_ray(p);
    let ls = interval_scattering(ray);
    adaptive.cells[id.y * n.x + id.x] = bitcast<vec4<u32>>(vec4<f32>(ls, ray.t1));
    var out = vec4<f32>(ray.radiance + ls, 1.0);
    if COUNTERS != 0u { out = work_counts(); }
    out_image[p.y * params.width + p.x] = out;
}

// The lattice interval [i0, i1] around pixel coordinate x along an axis of `size` pixels
// with `points` lattice points, and x's weight towards i1.
fn lattice_span(x: u32, size: u32, points: u32) -> vec3<f32> {
    let f = iparams.coarse;
    let i0 = x / f;
    let i1 = min(i0 + 1u, points - 1u);
    let x0 = i0 * f;
    let x1 = min(i1 * f, size - 1u);
    var w = 0.0;
    if x1 > x0 { w = f32(x - x0) / f32(x1 - x0); }
    return vec3<f32>(f32(i0), f32(i1), w);
}

// (L_s, t_1) of lattice point c, clamped to the lattice.
fn lattice_cell(c: vec2<i32>, n: vec2<u32>) -> vec4<f32> {
    let k = vec2<u32>(clamp(c, vec2<i32>(0), vec2<i32>(n) - 1));
    return bitcast<vec4<f32>>(adaptive.cells[k.y * n.x + k.x]);
}

// The second differences of L_s (its largest channel) and of t_1 at lattice point c, the larger
// of x and y. Linear interpolation over a lattice step errs by at most 1/8 of the second
// difference of a smooth function, and a break (a silhouette, a shadow edge) makes it as large
// as the jump; at the lattice's border the one-sided first difference stands in.
fn lattice_bend(c: vec2<i32>, n: vec2<u32>) -> vec2<f32> {
    let m = lattice_cell(c, n);
    let dx = lattice_cell(c - vec2<i32>(1, 0), n) + lattice_cell(c + vec2<i32>(1, 0), n) - 2.0 * m;
    let dy = lattice_cell(c - vec2<i32>(0, 1), n) + lattice_cell(c + vec2<i32>(0, 1), n) - 2.0 * m;
    return vec2<f32>(max(max3(abs(dx.xyz)), max3(abs(dy.xyz))), max(abs(dx.w), abs(dy.w)));
}

// Whether `ray` passes a point or spot light's position closer than the lattice resolves.
// Seen from the camera, a spot of half angle θ is a wedge from its apex's image, of half angle
// at least θ (the projection of a cone seen at an angle β to its axis has sin(φ/2) = sin θ /
// sin β >= sin θ), so at ρ pixels from the apex it is 2 ρ tan θ pixels wide at least. A strip
// wider than a cell's diagonal, f √2 pixels at spacing f, holds a lattice pixel, so the corners
// can all miss the beam only where ρ < f √2 / (2 tan θ) = 0.71 f / tan θ. A ray at distance r
// from the light, the light at depth t along it, passes ρ = r / (t α) pixels from the light's
// image (α: a pixel's angle at the image's centre, 2 tan(fov/2) / height, the largest). Listed:
// ρ < f (1 + 1 / tan θ), the bound with its margin. A point light's glow (π / r for a ray at
// distance r in a thin medium) bends so fast near it that the corners' test lists those pixels
// anyway; listed too within 2 f. Some π f² (1 + 1 / tan θ)² pixels a light in view (an 18°
// spot at f = 4, about 800), a few of a frame's.
// Called outside any branch (a loop inside one crashed lavapipe's compiler, Mesa 22.3), for
// the pixel's centre ray, without its textures.
fn near_a_light(pixel: vec2<u32>) -> bool {
    let d = direction_at(f32(pixel.x) + 0.5, f32(pixel.y) + 0.5);
    let alpha = 2.0 * length(params.cam_up.xyz) / f32(params.height);
    let f = f32(iparams.coarse);
    var near = false;
    for (var k = 0u; k < params.n_lights; k++) {
        let l = lights[k];
        let v = l.position.xyz - params.cam_position.xyz;
        let t = dot(v, d);
        let r2 = max(dot(v, v) - t * t, 0.0);
        let reach = select(2.0, 1.0 + 1.0 / tan(clamp(l.cone, 1e-3, 1.5)), l.kind == LIGHT_SPOT);
        let rho = f * reach * t * alpha;
        near = near || (l.kind != LIGHT_DIRECTIONAL && t > 0.0 && r2 < rho * rho);
    }
    return near;
}

// Each invocation's verdict, as pixel index + 1 (0: not listed), for the tile's compaction.
var<workgroup> tile_listed: array<u32, 64>;

@compute @workgroup_size(8, 8)
fn fill_intervals(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
) {
    same_bindings();
    let f = iparams.coarse;
    let inside = id.x < params.width && id.y < params.height;
    let on_x = id.x % f == 0u || id.x == params.width - 1u;
    let on_y = id.y % f == 0u || id.y == params.height - 1u;
    // Lattice pixels are written by coarse_intervals; the rest interpolate or are listed. No
    // early return: every invocation reaches the barrier below.
    var verdict = 0u;
    let near = near_a_light(id.xy);
    if inside && !(on_x && on_y) {
        let n = lattice_size();
        let sx = lattice_span(id.x, params.width, n.x);
        let sy = lattice_span(id.y, params.height, n.y);
        let c00 = bitcast<vec4<f32>>(adaptive.cells[u32(sy.x) * n.x + u32(sx.x)]);
        let c10 = bitcast<vec4<f32>>(adaptive.cells[u32(sy.x) * n.x + u32(sx.y)]);
        let c01 = bitcast<vec4<f32>>(adaptive.cells[u32(sy.y) * n.x + u32(sx.x)]);
        let c11 = bitcast<vec4<f32>>(adaptive.cells[u32(sy.y) * n.x + u32(sx.y)]);
        let ray = pixel_ray(id.xy);
        let lo = min(min(c00.xyz, c10.xyz), min(c01.xyz, c11.xyz));
        let corners = vec4<i32>(i32(sx.x), i32(sy.x), i32(sx.y), i32(sy.y));
        let bend = max(
            max(lattice_bend(corners.xy, n), lattice_bend(corners.zy, n)),
            max(lattice_bend(corners.xw, n), lattice_bend(corners.zw, n)),
        ) / 8.0;
        let smooth_light = bend.x <= iparams.tolerance * max3(ray.radiance + lo);
        let same_depth = bend.y <= iparams.depth_tolerance * abs(ray.t1);
        let i = id.y * params.width + id.x;
        let ls = mix(mix(c00.xyz, c10.xyz, sx.z), mix(c01.xyz, c11.xyz, sx.z), sy.z);
        // Every such pixel writes its interpolation, whatever the verdict (the exact pass
        // overwrites the listed ones): no store under a branch on the corners (lavapipe,
        // Mesa 22.3, faulted on this kernel with one). With the counters on, an interpolated
        // pixel did no work: all four counts 0 (its alpha too, which counts boundary blocks).
        out_image[i] = select(vec4<f32>(ray.radiance + ls, 1.0), vec4<f32>(0.0), COUNTERS != 0u);
        verdict = select(0u, i + 1u, !(smooth_light && same_depth) || near);
    }
    tile_listed[li] = verdict;
    workgroupBarrier();
    if li == 0u {
        // The tile's listed pixels in scan order, whole cells at a time.
        let tile = wg.y * tile_grid().x + wg.x;
        let block = tile_block(tile);
        var count = 0u;
        var cell = vec4<u32>(0u);
        for (var j = 0u; j < 64u; j++) {
            let v = tile_listed[j];
            if v != 0u {
                cell[count % 4u] = v - 1u;
                count++;
                if count % 4u == 0u {
                    adaptive.cells[block + count / 4u] = cell;
                    cell = vec4<u32>(0u);
                }
            }
        }
        if count % 4u != 0u { adaptive.cells[block + 1u + count / 4u] = cell; }
        adaptive.cells[block] = vec4<u32>(count, 0u, 0u, 0u);
        if count > 0u {
            atomicAdd(&adaptive.listed, count);
            let k = atomicAdd(&adaptive.tiles, 1u);
            adaptive.cells[tile_list() + k] = vec4<u32>(tile, 0u, 0u, 0u);
        }
    }
}

@compute @workgroup_size(1)
fn exact_args() {
    same_bindings();
    _ = textureLoad(surface, vec2<i32>(0), 0);
    _ = textureLoad(hit_t, vec2<i32>(0), 0);
    let groups = atomicLoad(&adaptive.tiles);
    adaptive.groups_x = min(groups, EXACT_ROW);
    adaptive.groups_y = (groups + EXACT_ROW - 1u) / EXACT_ROW;
    adaptive.groups_z = 1u;
}

// A workgroup a listed tile; invocation k computes the tile's k-th listed pixel.
@compute @workgroup_size(64)
fn exact_intervals(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let tiles = atomicLoad(&adaptive.tiles);
    let w = wg.y * min(tiles, EXACT_ROW) + wg.x;
    if w >= tiles { return; }
    let block = tile_block(adaptive.cells[tile_list() + w].x);
    if li >= adaptive.cells[block].x { return; }
    let i = adaptive.cells[block + 1u + li / 4u][li % 4u];
    let ray = pixel_ray(vec2<u32>(i % params.width, i / params.width));
    var out = vec4<f32>(ray.radiance + interval_scattering(ray), 1.0);
    if COUNTERS != 0u { out = work_counts(); }
    out_image[i] = out;
}
