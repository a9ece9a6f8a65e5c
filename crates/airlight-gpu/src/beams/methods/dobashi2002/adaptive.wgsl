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
//    the pixel shows, as the per-pixel error is). Otherwise the pixel is appended to a list.
// 3. `exact_args` turns the list's length into an indirect dispatch, and `exact_intervals`
//    computes the listed pixels exactly.
//
// Limits: a feature narrower than the lattice's spacing that no corner sees (a thin shadow
// between four lit corners, a light smaller than a cell) is interpolated over; the presets'
// spacing is chosen so that the bundled scenes stay within their documented error
// (docs/results.md).

// The lattice and the exact list in one buffer (a browser's device has 8 storage buffers a
// stage). `cells` holds the lattice's (L_s, t_1) as f32 bits, row by row, then the listed
// pixels' indices, four to a cell, then one spare cell.
struct Adaptive {
    listed: atomic<u32>,        // pixels in the exact list (cleared each frame)
    groups_x: u32,              // exact_args: the exact pass's dispatch (copied to the
    groups_y: u32,              //   indirect buffer between the passes)
    groups_z: u32,
    cells: array<vec4<u32>>,
}
@group(0) @binding(20) var<storage, read_write> adaptive: Adaptive;

// Most workgroups along x of the exact pass's dispatch (the rest go along y).
const EXACT_ROW: u32 = 32768u;

// Lattice points along x and y: ceil((size - 1) / f) + 1.
fn lattice_size() -> vec2<u32> {
    let f = iparams.coarse;
    return vec2<u32>((params.width + f - 2u) / f + 1u, (params.height + f - 2u) / f + 1u);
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

@compute @workgroup_size(8, 8)
fn fill_intervals(@builtin(global_invocation_id) id: vec3<u32>) {
    same_bindings();
    if id.x >= params.width || id.y >= params.height { return; }
    let f = iparams.coarse;
    let on_x = id.x % f == 0u || id.x == params.width - 1u;
    let on_y = id.y % f == 0u || id.y == params.height - 1u;
    if on_x && on_y { return; } // a lattice pixel: written by coarse_intervals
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
    // Without branches (lavapipe, Mesa 22.3, faults on this kernel with a store under a branch
    // on the corners): every pixel writes its interpolation (the exact pass overwrites the
    // listed ones) and adds 0 or 1 to the list, an unlisted pixel writing its index into the
    // spare cell past the list.
    out_image[i] = select(vec4<f32>(ray.radiance + ls, 1.0), vec4<f32>(0.0, 0.0, 0.0, 1.0), COUNTERS != 0u);
    let listed = !(smooth_light && same_depth);
    let k = atomicAdd(&adaptive.listed, u32(listed));
    let spare = n.x * n.y + (params.width * params.height + 3u) / 4u;
    let slot = select(spare, n.x * n.y + k / 4u, listed);
    adaptive.cells[slot][k % 4u] = i;
}

@compute @workgroup_size(1)
fn exact_args() {
    same_bindings();
    _ = textureLoad(surface, vec2<i32>(0), 0);
    _ = textureLoad(hit_t, vec2<i32>(0), 0);
    let groups = (atomicLoad(&adaptive.listed) + 63u) / 64u;
    adaptive.groups_x = min(groups, EXACT_ROW);
    adaptive.groups_y = (groups + EXACT_ROW - 1u) / EXACT_ROW;
    adaptive.groups_z = 1u;
}

@compute @workgroup_size(64)
fn exact_intervals(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let listed = atomicLoad(&adaptive.listed);
    let row = min((listed + 63u) / 64u, EXACT_ROW);
    let k = (wg.y * row + wg.x) * 64u + li;
    if k >= listed { return; }
    let n = lattice_size();
    let i = adaptive.cells[n.x * n.y + k / 4u][k % 4u];
    let ray = pixel_ray(vec2<u32>(i % params.width, i / params.width));
    var out = vec4<f32>(ray.radiance + interval_scattering(ray), 1.0);
    if COUNTERS != 0u { out = work_counts(); }
    out_image[i] = out;
}
