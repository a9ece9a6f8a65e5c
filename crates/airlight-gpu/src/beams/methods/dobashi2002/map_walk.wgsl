// dobashi2002, lit intervals: visibility in the medium from the shadow maps (ours), at a cost
// that does not depend on the scene's geometry. Concatenated with intervals.wgsl, whose
// `run_radiance` integrates each lit run with the cumulative table.
//
// A ray segment inside one shadow face projects onto a straight line of the face: its texel
// coordinates are projective in t, e_x(t) = X(t) / W(t), e_y(t) = Y(t) / W(t) with X, Y, W
// linear in t (the face's view-projection times o + t d), so the t where the line crosses a
// block's edge solves a linear equation. Along the segment the distance from the light (from
// the face's plane, directional) s(t) has at most one minimum (at the foot of the perpendicular).
//
// The walk goes along the line through the blocks of the faces' min/max pyramid
// (shadow_maps/pyramid.rs: each block holds the range of distances that the medium's filtered shadow
// lookup `visible` may read in it), top-down: a block whose least distance is beyond the
// threshold of the segment's largest s inside it is wholly lit (every lookup there reads 1),
// one whose largest distance is short of the threshold of its smallest s is wholly shadowed;
// only mixed blocks descend. It starts at the level whose blocks are about the size of the
// segment's projection, and after a decided block climbs to the highest level at which the
// block it enters differs from the one it left (below that the two share a parent, found
// mixed): the maximum-mipmap walk of Tevs, Ihrke and Seidel 2008.
//
// A mixed block of level 0 (2 x 2 texels) is a boundary, returned to be sampled or clipped
// (boundary_blocks.wgsl).
//
// The walk is resumable (`next_segment`): it stops at each lit run it closes (consecutive lit
// blocks join) and at each boundary block, and `lit_light` samples and integrates what it
// returns, so the boundary samples run once per segment, outside the walk's loop, and the
// table's integration of a run once per run, outside the loop that samples (on a SIMD machine a
// body inside a loop runs at every pass of the slowest lane; on lavapipe, which runs every
// branch's body whether or not a lane takes it, a call inside a loop costs every pass). No
// list, no cap on the runs. The work is bounded by the blocks the line crosses, and
// for coherent shadows grows with the log of the map's size, not with the triangles that drew
// it. Against the exact shadow volumes (shadow_volumes.wgsl) the filtered maps' shadow edge is a
// ramp a texel wide, shifted by the bias, whose integral along a ray is right to second order
// in the texel size.

// The faces (binding 3) and their distance maps (6) are beams.wgsl's.
// The faces' min/max pyramids (shadow_maps/pyramid.rs): per face, its levels from 0 (2 x 2 texel
// blocks, `pyramid_side` a side) to one block, each level's blocks row by row, (min, max) each.
@group(0) @binding(21) var<storage, read> shadow_pyramid: array<vec2<f32>>;

// The pyramid's level-0 side for faces of `resolution` texels: the resolution rounded up to a
// power of two, halved (shadow_maps/pyramid.rs's base_side).
fn pyramid_side(resolution: u32) -> u32 {
    return max((1u << (32u - countLeadingZeros(max(resolution, 1u) - 1u))) / 2u, 1u);
}

// The first block of `level` of face `face` (shadow_maps/pyramid.rs's `offset`).
fn pyramid_offset(side: u32, face: u32, level: u32) -> u32 {
    let s = side >> level;
    return face * ((4u * side * side - 1u) / 3u) + 4u * (side * side - s * s) / 3u;
}

// The bias of the medium's filtered lookup, in texel footprints: the pyramid's thresholds
// (`face_threshold`) and the boundaries' lookups must use the same (raymarch and fused.wgsl
// pass `visible` the same 1.5).
const MEDIUM_BIAS: f32 = 1.5;

// Most blocks one face's walk visits; past it the rest of the face's part is returned as one
// boundary, sampled (never seen on the bundled scenes: a line crosses at most about 2 x the
// pyramid's side of level-0 blocks, each visited a few times).
const MAX_WALK: u32 = 8192u;

// What `next_segment` returns.
const SEG_DONE: u32 = 0u;
const SEG_LIT: u32 = 1u;
const SEG_BOUNDARY: u32 = 2u;

var<private> count_blocks: f32 = 0.0;
var<private> count_boundaries: f32 = 0.0;

// The walk's state between calls of `next_segment` (one ray and light at a time).
// The faces' parts of the segment, in order along it.
var<private> wk_start: array<f32, 6>;
var<private> wk_end: array<f32, 6>;
var<private> wk_face: array<u32, 6>;
var<private> wk_n: u32 = 0u;
var<private> wk_k: u32 = 0u;         // the next face to enter
var<private> wk_cursor: f32 = 0.0;   // t walked up to, between faces
var<private> wk_cone_end: f32 = 0.0;
var<private> wk_tail: bool = false;  // the part after the last face is added
// The face being walked (wk_in_face): its line X, Y, W = (x0 + x1 τ, ...) in τ = t - t_ref.
var<private> wk_in_face: bool = false;
var<private> fc_index: u32 = 0u;
var<private> fc_radial: bool = false;   // the face holds |x - L| (else a depth along the light)
var<private> fc_origin: vec3<f32>;
var<private> fc_forward: vec3<f32>;
var<private> fc_keep: f32 = 0.0;        // `visible`'s threshold: s (1 - keep) or s - keep
var<private> fc_top: i32 = 0;           // the pyramid's top level
var<private> fc_side: i32 = 0;          // the side of its level 0
var<private> fc_o: vec3<f32>;
var<private> fc_t_ref: f32 = 0.0;
var<private> fc_line: array<f32, 6>;  // x0, x1, y0, y1, w0, w1
var<private> fc_sign: vec2<f32>;
var<private> fc_t_f: f32 = 0.0;
var<private> fc_t: f32 = 0.0;
var<private> fc_end: f32 = 0.0;
var<private> fc_level: i32 = 0;
var<private> fc_steps: u32 = 0u;
var<private> fc_id_base: u32 = 0u;      // where the face's primitive-ID map starts (id_map_base)
// The open lit run, and the segment returned.
var<private> lit_open: bool = false;
var<private> lit_a: f32 = 0.0;
var<private> lit_b: f32 = 0.0;
var<private> seg_a: f32 = 0.0;
var<private> seg_b: f32 = 0.0;
// A boundary returned: [bd_a, bd_b] (τ of the walked face; then t), and bd_vis its mean
// visibility once sampled.
var<private> bd_a: f32 = 0.0;
var<private> bd_b: f32 = 0.0;
var<private> bd_vis: f32 = 0.0;
// Its level-0 block of the walked face (texels 2 bd_cell .. 2 bd_cell + 1); x < 0 for the rest
// of a face past MAX_WALK (sampled).
var<private> bd_cell: vec2<i32>;

// The part of [iv.x, iv.y] of the ray o + t d that face f sees: in front of it (W > 0) and
// inside its square (|x| <= W, |y| <= W in clip space), as `visible` tests it.
fn face_interval(f: Face, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) -> vec2<f32> {
    let c0 = f.view_proj * vec4<f32>(o, 1.0);
    let c1 = f.view_proj * vec4<f32>(d, 0.0);
    var r = clip_linear(iv, c0.w, c1.w);
    r = clip_linear(r, c0.w + c0.x, c1.w + c1.x);
    r = clip_linear(r, c0.w - c0.x, c1.w - c1.x);
    r = clip_linear(r, c0.w + c0.y, c1.w + c1.y);
    r = clip_linear(r, c0.w - c0.y, c1.w - c1.y);
    return r;
}

// The distance that `visible` compares with the walked face's map at fc_o + τ d: |x - L|
// (radial) or the depth along the light (planar).
fn face_distance(d: vec3<f32>, t: f32) -> f32 {
    let x = fc_o + t * d - fc_origin;
    if fc_radial { return length(x); }
    return dot(x, fc_forward);
}

// `visible`'s threshold: a stored distance at least this lights the point at distance s.
fn face_threshold(s: f32) -> f32 {
    if fc_radial { return s * (1.0 - fc_keep); }
    return s - fc_keep;
}

// Adds the lit run [a, b] (after every run before it): true when it did not join the open run,
// which is then closed into [seg_a, seg_b] to be returned.
fn lit_extend(a: f32, b: f32) -> bool {
    if b <= a { return false; }
    if lit_open && continues(a, lit_b) {
        lit_b = max(lit_b, b);
        return false;
    }
    let closed = lit_open;
    seg_a = lit_a;
    seg_b = lit_b;
    lit_a = a;
    lit_b = b;
    lit_open = true;
    return closed;
}

// Closes the open run into [seg_a, seg_b]; false when none was open.
fn lit_close() -> bool {
    let closed = lit_open && lit_b > lit_a;
    seg_a = lit_a;
    seg_b = lit_b;
    lit_open = false;
    return closed;
}

// The texel coordinates of the walked face's line at τ, and its depth W.
fn fc_at(t: f32) -> vec3<f32> {
    let w = fc_line[4] + fc_line[5] * t;
    return vec3<f32>(vec2<f32>(fc_line[0] + fc_line[1] * t, fc_line[2] + fc_line[3] * t) / w, w);
}

// Starts the walk of face `fi` over [ta, tb] of the ray (o, d). It runs in τ = t - t_ref from
// o_ref = o + t_ref d, the point of the part nearest the light (radial faces), so that a ray
// passing microns from the light, whose projection sweeps the whole face within microns of
// t_ref, is walked at the precision of τ rather than of t.
fn enter_face(fi: u32, o: vec3<f32>, d: vec3<f32>, ta: f32, tb: f32) {
    let f = faces[fi];
    var t_ref = ta;
    if f.kind != FACE_PLANAR { t_ref = clamp(dot(f.origin.xyz - o, d), ta, tb); }
    let or = o + t_ref * d;
    let c0 = f.view_proj * vec4<f32>(or, 1.0);
    let c1 = f.view_proj * vec4<f32>(d, 0.0);
    let res = f32(f.resolution);
    // Texel-edge coordinates e = (X, Y) / W, each of X, Y, W linear in τ.
    let x0 = 0.5 * res * (c0.w + c0.x);
    let x1 = 0.5 * res * (c1.w + c1.x);
    let y0 = 0.5 * res * (c0.w - c0.y);
    let y1 = 0.5 * res * (c1.w - c1.y);
    fc_line = array<f32, 6>(x0, x1, y0, y1, c0.w, c1.w);
    // The direction e moves in as τ grows (constant where W > 0).
    fc_sign = vec2<f32>(sign(x1 * c0.w - x0 * c1.w), sign(y1 * c0.w - y0 * c1.w));
    fc_index = fi;
    fc_radial = f.kind != FACE_PLANAR;
    fc_origin = f.origin.xyz;
    fc_forward = f.forward.xyz;
    fc_keep = MEDIUM_BIAS * f.texel_angle;
    let side = pyramid_side(f.resolution);
    fc_top = i32(firstTrailingBit(side));
    fc_side = i32(side);
    fc_o = or;
    fc_t_ref = t_ref;
    // The foot of the perpendicular from the light (radial faces: where s is least).
    fc_t_f = dot(f.origin.xyz - or, d);
    fc_t = ta - t_ref;
    fc_end = tb - t_ref;
    // Start at the level whose blocks are about as large as the part's projection (texels),
    // not at the top: the walk would only descend to it.
    let ea = fc_at(fc_t).xy;
    let eb = fc_at(fc_end).xy;
    let extent = max(max(abs(eb.x - ea.x), abs(eb.y - ea.y)), 1.0);
    fc_level = clamp(i32(ceil(log2(extent))) - 1, 0, fc_top);
    fc_steps = 0u;
    fc_id_base = id_map_base(side, fi);
    wk_in_face = true;
}

// One step of the walked face: SEG_LIT or SEG_BOUNDARY when it returns a segment, SEG_DONE when
// it only moved on (or left the face).
fn face_step(d: vec3<f32>) -> u32 {
    if fc_t >= fc_end || fc_steps >= MAX_WALK {
        if fc_t < fc_end {
            // Past MAX_WALK: the rest as one boundary, after the open run.
            if lit_close() { return SEG_LIT; }
            bd_a = fc_t;
            bd_b = fc_end;
            bd_cell = vec2<i32>(-1);
            fc_t = fc_end;
            wk_in_face = false;
            return SEG_BOUNDARY;
        }
        wk_in_face = false;
        return SEG_DONE;
    }
    fc_steps++;
    if COUNTERS != 0u { count_blocks += 1.0; }
    let t = fc_t;
    let level = fc_level;
    let e = fc_at(t).xy;
    // Blocks of level k are 2^(k+1) texels a side.
    let size = f32(2 << u32(level));
    let g = e / size;
    var c = floor(g);
    // On an edge, the block the line enters.
    let sx = fc_sign.x;
    let sy = fc_sign.y;
    if sx > 0.0 && g.x - c.x > 1.0 - 1e-4 { c.x += 1.0; }
    if sx < 0.0 && g.x - c.x < 1e-4 { c.x -= 1.0; }
    if sy > 0.0 && g.y - c.y > 1.0 - 1e-4 { c.y += 1.0; }
    if sy < 0.0 && g.y - c.y < 1e-4 { c.y -= 1.0; }
    // Where the line leaves the block: the first edge ahead in x or y. The point lies at least
    // 1e-4 of a block inside the edge it moves towards, so a crossing is strictly ahead; none
    // (the line nears the edge only at infinity: its vanishing point lies on it) is no exit.
    var te = fc_end;
    // The block the line enters there.
    var next = c;
    if sx != 0.0 {
        let edge = (c.x + select(0.0, 1.0, sx > 0.0)) * size;
        let tx = (edge * fc_line[4] - fc_line[0]) / (fc_line[1] - edge * fc_line[5]);
        if tx > t && tx < te {
            te = tx;
            next = c + vec2<f32>(sx, 0.0);
        }
    }
    if sy != 0.0 {
        let edge = (c.y + select(0.0, 1.0, sy > 0.0)) * size;
        let ty = (edge * fc_line[4] - fc_line[2]) / (fc_line[3] - edge * fc_line[5]);
        if ty > t && ty < te {
            te = ty;
            next = c + vec2<f32>(0.0, sy);
        }
    }
    let n_side = max(fc_side >> u32(level), 1);
    let cell = clamp(vec2<i32>(c), vec2<i32>(0), vec2<i32>(n_side - 1));
    let range = shadow_pyramid[pyramid_offset(u32(fc_side), fc_index, u32(level)) + u32(cell.y * n_side + cell.x)];
    // The segment's distances inside the block.
    let sa = face_distance(d, t);
    let sb = face_distance(d, te);
    var s_lo = min(sa, sb);
    let s_hi = max(sa, sb);
    if fc_radial && fc_t_f > t && fc_t_f < te {
        s_lo = face_distance(d, fc_t_f);
    }
    var out = SEG_DONE;
    if range.x >= face_threshold(s_hi) {
        if lit_extend(fc_t_ref + t, fc_t_ref + te) { out = SEG_LIT; }
    } else if range.y < face_threshold(s_lo) {
        // Wholly shadowed.
    } else if level > 0 {
        fc_level = level - 1;
        return SEG_DONE;
    } else {
        // A boundary block, returned after the open run (the block is then walked again next
        // time, the same way, with no run open) for the caller to sample (`sample_boundary`):
        // the filtered lookups stay out of the walk's loop.
        if lit_close() {
            fc_steps--;
            return SEG_LIT;
        }
        bd_a = t;
        bd_b = te;
        bd_cell = cell;
        out = SEG_BOUNDARY;
    }
    // Climb to the highest level at which the block entered is not the one left (below it the
    // two share a parent, which was found mixed: climbing there would only descend again).
    fc_t = te;
    var up = level;
    var left = c;
    var entered = next;
    loop {
        if up >= fc_top { break; }
        let pf = floor(0.5 * left);
        let pt = floor(0.5 * entered);
        if all(pf == pt) { break; }
        left = pf;
        entered = pt;
        up++;
    }
    fc_level = up;
    return out;
}

// The next segment of the walk of the ray (o, d): SEG_LIT ([seg_a, seg_b], to integrate),
// SEG_BOUNDARY (bd_*, to sample) or SEG_DONE at the end of the cone.
fn next_segment(o: vec3<f32>, d: vec3<f32>) -> u32 {
    loop {
        // The walked face's blocks, in a loop of their own: its body is one block's test, not
        // the faces' entry below too (lavapipe runs every branch of a loop's body at each pass).
        var r = SEG_DONE;
        loop {
            if !wk_in_face { break; }
            r = face_step(d);
            if r != SEG_DONE { break; }
        }
        if r != SEG_DONE { return r; }
        if wk_k < wk_n {
            // The gap before the next face (no face sees it: lit), then the face.
            let k = wk_k;
            wk_k++;
            let a = max(wk_start[k], wk_cursor);
            let gap = lit_extend(wk_cursor, a);
            if wk_end[k] > a { enter_face(wk_face[k], o, d, a, wk_end[k]); }
            wk_cursor = max(wk_cursor, wk_end[k]);
            if gap { return SEG_LIT; }
            continue;
        }
        if !wk_tail {
            wk_tail = true;
            if lit_extend(wk_cursor, wk_cone_end) { return SEG_LIT; }
        }
        if lit_close() { return SEG_LIT; }
        return SEG_DONE;
    }
    return SEG_DONE;
}

// Starts the walk of light l over [cone.x, cone.y] of the ray (o, d): the parts of it that its
// faces see, sorted along the ray.
fn begin_walk(l: Light, o: vec3<f32>, d: vec3<f32>, cone: vec2<f32>) {
    var n_faces = 1u;
    if l.kind != LIGHT_DIRECTIONAL && faces[l.first_face].kind == FACE_RADIAL { n_faces = 6u; }
    wk_n = 0u;
    for (var k = 0u; k < n_faces; k++) {
        let fi = l.first_face + k;
        let iv = face_interval(faces[fi], o, d, cone);
        if iv.y <= iv.x { continue; }
        var j = wk_n;
        while j > 0u && wk_start[j - 1u] > iv.x {
            wk_start[j] = wk_start[j - 1u];
            wk_end[j] = wk_end[j - 1u];
            wk_face[j] = wk_face[j - 1u];
            j--;
        }
        wk_start[j] = iv.x;
        wk_end[j] = iv.y;
        wk_face[j] = fi;
        wk_n++;
    }
    wk_k = 0u;
    wk_cursor = cone.x;
    wk_cone_end = cone.y;
    wk_tail = false;
    wk_in_face = false;
    lit_open = false;
}

// The in-scattering of light l over its cone [cone.x, cone.y] of the ray, with visibility from
// its shadow faces: the lit runs and the boundaries of the walk, each integrated as it comes.
// Boundaries that every lookup finds lit join the lit runs around them.
fn lit_light(ray: PixelRay, l: Light, cone: vec2<f32>, outside: bool, budget: f32) -> vec3<f32> {
    begin_walk(l, ray.o, ray.d, cone);
    var sum = vec3<f32>(0.0);
    // The lit run not yet integrated.
    var open = false;
    var pa = 0.0;
    var pb = 0.0;
    loop {
        // Walk, sample the boundaries and integrate the partly lit ones, until a lit piece
        // starts a new run (the open one is then integrated here, outside this inner loop, whose
        // passes lavapipe would otherwise all run `run_radiance` in) or the cone ends.
        // (The inner loop ends at the cone's end, `done`, or at a run to close, which is open.)
        var done = false;
        var na = 0.0;
        var nb = 0.0;
        loop {
            let kind = next_segment(ray.o, ray.d);
            if kind == SEG_DONE {
                done = true;
                break;
            }
            var a = seg_a;
            var b = seg_b;
            var vis = 1.0;
            if kind == SEG_BOUNDARY {
                sample_boundary(l, ray.d);
                a = bd_a;
                b = bd_b;
                vis = bd_vis;
            }
            if vis >= 1.0 {
                if open && continues(a, pb) {
                    pb = max(pb, b);
                } else if open {
                    na = a;
                    nb = b;
                    break;
                } else {
                    open = true;
                    pa = a;
                    pb = b;
                }
            } else if vis > 0.0 {
                sum += boundary_radiance(ray, l, outside);
            }
        }
        if open { sum += run_radiance(ray, l, pa, pb, outside, budget); }
        if done { break; }
        pa = na;
        pb = nb;
    }
    return sum;
}

// The counters' image. COUNTERS = 1, the work: illumination samples, table lookups, pyramid
// blocks visited, boundary blocks decided (clipped or sampled). COUNTERS = 2, the boundary
// blocks' clip: blocks clipped, primitives clipped against (shadow_clip.wgsl's
// `primitive_shadow` calls), blocks sampled because their texels saw more than MAX_CLIPPED
// primitives, shadow runs joined for want of room (light lost: none while a block's primitives,
// each one shadow run on a ray, are fewer than MAX_RUNS).
fn work_counts() -> vec4<f32> {
    if COUNTERS == 2u { return vec4<f32>(count_clipped, count_prims, count_unclipped, count_joined); }
    return vec4<f32>(count_samples, count_lookups, count_blocks, count_boundaries);
}

// What this visibility binds, touched for adaptive.wgsl's `same_bindings`.
fn touch_visibility() {
    _ = faces[0];
    _ = textureLoad(distance_maps, vec2<i32>(0), 0, 0);
    _ = shadow_pyramid[0];
    _ = bvh_nodes[0];
    _ = occluders[0];
}
