// dobashi2002, lit intervals: the boundary blocks of the shadow maps' walk (map_walk.wgsl), each
// a mixed block of level 0 that the walk returns: its visibility, and its in-scattering.
// Concatenated with map_walk.wgsl, whose walked face (`fc_*`) and boundary (`bd_*`) it reads.
//
// A mixed block of level 0 (2 x 2 texels) is a boundary. By default (`boundary_mode` 2, both
// presets) its piece of the ray is clipped against the shadow volumes of the
// primitives that the primitive-ID maps saw nearest the light at the 4 x 4 texels around it (the
// same texels the pyramid's range of the block covers; shadow_clip.wgsl): exact to f32 wherever
// every primitive that shadows the piece is nearest at one of those texel centres, which a
// primitive a few texels across always is (a convex polygon covering all 16 centres covers the
// block). The work is bounded: at most MAX_CLIPPED (16, one a texel) distinct primitives a
// block; a scene of more than MAX_IDS primitives, which the maps cannot name exactly, has its
// blocks sampled instead. Otherwise visibility is
// sampled `boundary_samples` times per texel the ray crosses in it, by exact shadow rays through
// the BVH (mode 1, high) or by `visible` (mode 0: what a ray marcher's samples there read).
// Where the piece is wholly lit (shadowed) the block is lit (shadowed), else the piece is
// integrated with its mean visibility.

// After every face's levels, the same buffer holds the faces' primitive-ID maps
// (shadow_maps/pyramid.rs's `id_entry`): per texel the index into `occluders` of the primitive
// nearest the light as a float (exact below MAX_IDS), -1 where none.
const MAX_IDS: u32 = 16777216u;

// Where face `face`'s ID map starts in the buffer (pyramid.rs's `id_entry`): after every
// face's levels; the buffer holds per face its levels and its IDs, so the faces are its length
// over both.
fn id_map_base(side: u32, face: u32) -> u32 {
    let per_face = (4u * side * side - 1u) / 3u;
    let n_faces = arrayLength(&shadow_pyramid) / (per_face + 2u * side * side);
    return n_faces * per_face + face * 2u * side * side;
}

// The primitive ID at texel p of the ID map at `base` (-1 where none), `side` its level-0
// blocks a side: pyramid.rs's `id_entry`.
fn texel_id(base: u32, side: u32, p: vec2<u32>) -> f32 {
    let e = shadow_pyramid[base + 2u * ((p.y >> 1u) * side + (p.x >> 1u)) + (p.y & 1u)];
    return select(e.x, e.y, (p.x & 1u) == 1u);
}

// Most distinct primitives a boundary block is clipped against (quality.rs's MAX_CLIPPED).
const MAX_CLIPPED: u32 = 16u;
const BOUNDARY_LOOKUPS: u32 = 0u;
const BOUNDARY_RAYS: u32 = 1u;
const BOUNDARY_CLIPPED: u32 = 2u;
// Whether the pipeline carries the clip at all (intervals.rs sets it from the settings): off
// (`--medium-edges maps` or `rays`), the drivers can drop its code, the kernel's largest
// optional part.
override CLIP_EDGES: u32 = 1u;

// The clip's counts (COUNTERS = 2): boundary blocks clipped, and those sampled instead because
// the scene has too many primitives (more than MAX_IDS) for the maps to name them exactly. (The
// 4 x 4 texels name at most MAX_CLIPPED primitives, so no block has more.)
var<private> count_clipped: f32 = 0.0;
var<private> count_unclipped: f32 = 0.0;

// The primitives a boundary block is clipped against (n_clip of them, at most one a texel of
// the 4 x 4 around it, so never more than MAX_CLIPPED).
var<private> clip_ids: array<u32, 16>;
var<private> n_clip: u32 = 0u;
// The spheres among them, found by the polygons' loop for a loop of their own.
var<private> clip_spheres: array<u32, 16>;

// No primitive at a texel: sorts after every index.
const NO_ID: u32 = 0xffffffffu;

// The index into `occluders` that the walked face's ID map holds at texel `cell_base + (dx, dy)`
// (clamped to the map's `last` texel), NO_ID where none (or not an occluder).
fn clip_key(cell_base: vec2<i32>, last: i32, dx: i32, dy: i32, n_occluders: u32) -> u32 {
    let p = clamp(cell_base + vec2<i32>(dx, dy), vec2<i32>(0), vec2<i32>(last));
    let v = texel_id(fc_id_base, u32(fc_side), vec2<u32>(p));
    let id = u32(max(v, 0.0));
    return select(NO_ID, id, v >= 0.0 && id < n_occluders);
}

// Orders s[i] and s[j] (a compare-exchange of the sorting network below; i and j constants).
fn ce(s: ptr<function, array<u32, 16>>, i: u32, j: u32) {
    let lo = min((*s)[i], (*s)[j]);
    (*s)[j] = max((*s)[i], (*s)[j]);
    (*s)[i] = lo;
}

// Appends v to clip_ids where it is a primitive and differs from `before`, its predecessor in
// sorted order.
fn keep_clip_id(v: u32, before: u32) {
    clip_ids[n_clip] = v;
    n_clip += select(0u, 1u, v != before && v != NO_ID);
}

// The distinct primitives that the walked face's ID map holds at the 4 x 4 texels around its
// level-0 block `cell` (texels 2 cell - 1 .. 2 cell + 2, clamped to the map: those whose
// distances the pyramid's range of the block covers), into clip_ids; false where the scene's
// primitives are too many for the maps to name exactly.
//
// The 16 indices are sorted by Batcher's odd-even merge network (63 compare-exchanges in 10
// layers: Knuth, TAOCP vol. 3, 5.3.4) and the distinct ones kept: a fixed sequence of min and
// max on values that stay in registers, where comparing each texel's index with those held
// so far ran up to 120 dependent passes over a private array, for every lane.
fn gather_clip_ids(cell: vec2<i32>) -> bool {
    n_clip = 0u;
    let n_occluders = arrayLength(&occluders);
    if n_occluders > MAX_IDS { return false; }
    let last = i32(faces[fc_index].resolution) - 1;
    let c = 2 * cell - 1;
    var s: array<u32, 16>;
    for (var k = 0; k < 16; k++) {
        s[k] = clip_key(c, last, k & 3, k >> 2u, n_occluders);
    }
    // The network, a layer a line or two (the pairs of one layer are disjoint).
    ce(&s, 0u, 1u); ce(&s, 2u, 3u); ce(&s, 4u, 5u); ce(&s, 6u, 7u);
    ce(&s, 8u, 9u); ce(&s, 10u, 11u); ce(&s, 12u, 13u); ce(&s, 14u, 15u);
    ce(&s, 0u, 2u); ce(&s, 1u, 3u); ce(&s, 4u, 6u); ce(&s, 5u, 7u);
    ce(&s, 8u, 10u); ce(&s, 9u, 11u); ce(&s, 12u, 14u); ce(&s, 13u, 15u);
    ce(&s, 1u, 2u); ce(&s, 5u, 6u); ce(&s, 0u, 4u); ce(&s, 3u, 7u);
    ce(&s, 9u, 10u); ce(&s, 13u, 14u); ce(&s, 8u, 12u); ce(&s, 11u, 15u);
    ce(&s, 2u, 6u); ce(&s, 1u, 5u); ce(&s, 10u, 14u); ce(&s, 9u, 13u);
    ce(&s, 0u, 8u); ce(&s, 7u, 15u);
    ce(&s, 2u, 4u); ce(&s, 3u, 5u); ce(&s, 10u, 12u); ce(&s, 11u, 13u);
    ce(&s, 1u, 2u); ce(&s, 3u, 4u); ce(&s, 5u, 6u); ce(&s, 9u, 10u);
    ce(&s, 11u, 12u); ce(&s, 13u, 14u);
    ce(&s, 4u, 12u); ce(&s, 2u, 10u); ce(&s, 6u, 14u); ce(&s, 1u, 9u);
    ce(&s, 5u, 13u); ce(&s, 3u, 11u);
    ce(&s, 4u, 8u); ce(&s, 6u, 10u); ce(&s, 5u, 9u); ce(&s, 7u, 11u);
    ce(&s, 2u, 4u); ce(&s, 6u, 8u); ce(&s, 10u, 12u); ce(&s, 3u, 5u);
    ce(&s, 7u, 9u); ce(&s, 11u, 13u);
    ce(&s, 1u, 2u); ce(&s, 3u, 4u); ce(&s, 5u, 6u); ce(&s, 7u, 8u);
    ce(&s, 9u, 10u); ce(&s, 11u, 12u); ce(&s, 13u, 14u);
    // Sorted, NO_ID last: an index is new where it differs from the one before it.
    clip_ids[0] = s[0];
    n_clip = select(1u, 0u, s[0] == NO_ID);
    keep_clip_id(s[1], s[0]); keep_clip_id(s[2], s[1]); keep_clip_id(s[3], s[2]);
    keep_clip_id(s[4], s[3]); keep_clip_id(s[5], s[4]); keep_clip_id(s[6], s[5]);
    keep_clip_id(s[7], s[6]); keep_clip_id(s[8], s[7]); keep_clip_id(s[9], s[8]);
    keep_clip_id(s[10], s[9]); keep_clip_id(s[11], s[10]); keep_clip_id(s[12], s[11]);
    keep_clip_id(s[13], s[12]); keep_clip_id(s[14], s[13]); keep_clip_id(s[15], s[14]);
    return true;
}

// The lit fraction of the piece [a, b] (τ) of the ray fc_o + τ d: 1 minus the length of the
// union of the clip_ids primitives' shadows on it (shadow_clip.wgsl's runs, merged), over b - a.
// The polygons' loop sets the spheres aside for their own loop, which a mesh never enters.
fn clipped_visibility(l: Light, d: vec3<f32>, a: f32, b: f32) -> f32 {
    n_runs = 0u;
    var n_spheres = 0u;
    for (var k = 0u; k < n_clip; k++) {
        let q = occluders[clip_ids[k]];
        if q.kind == OCCLUDER_SPHERE {
            clip_spheres[n_spheres] = clip_ids[k];
            n_spheres++;
        } else {
            polygon_primitive_shadow(l, q, fc_o, d, vec2<f32>(a, b));
        }
    }
    for (var k = 0u; k < n_spheres; k++) {
        sphere_primitive_shadow(l, occluders[clip_spheres[k]], fc_o, d, vec2<f32>(a, b));
    }
    var shadowed = 0.0;
    for (var i = 0u; i < n_runs; i++) {
        shadowed += min(run_b[i], b) - max(run_a[i], a);
    }
    // Within 1e-4 of wholly lit or shadowed is taken as such (f32 slivers between the shadows
    // of a mesh's neighbours), so that the piece joins the lit runs around it.
    let v = 1.0 - shadowed / max(b - a, 1e-30);
    return select(select(v, 1.0, v > 1.0 - 1e-4), 0.0, v < 1e-4);
}

// The boundary block [bd_a, bd_b] (τ) just returned by the walked face: clipped against the
// primitives its texels saw (`boundary_mode` 2, where they are at most MAX_CLIPPED), or sampled
// `boundary_samples` times a texel it crosses (at most `cap`), by exact shadow rays through the
// BVH (mode 1, high) or filtered lookups (mode 0), at the middles of sub-pieces uniform in the
// face's plane (perspective-correct in τ, W the depth); its mean visibility into bd_vis and the
// block's range of the ray (t) into [bd_a, bd_b].
fn sample_boundary(l: Light, d: vec3<f32>) {
    if COUNTERS != 0u { count_boundaries += 1.0; }
    let a = bd_a;
    let b = bd_b;
    let ea = fc_at(a);
    let eb = fc_at(b);
    let texels = abs(eb.x - ea.x) + abs(eb.y - ea.y);
    let n = u32(clamp(ceil(texels * iparams.boundary_samples), 1.0, f32(iparams.cap)));
    var vis = 0.0;
    for (var j = 0u; j < n; j++) {
        let mu = (f32(j) + 0.5) / f32(n);
        let tm = a + (b - a) * mu * ea.z / max((1.0 - mu) * eb.z + mu * ea.z, 1e-30);
        let x = fc_o + tm * d;
        if iparams.boundary_mode == BOUNDARY_RAYS {
            vis += ray_visible(l, x);
        } else {
            vis += visible(l, x, MEDIUM_BIAS);
        }
    }
    bd_vis = vis / f32(n);
    // The clip replaces the lookups where the maps name the block's primitives. (It follows
    // the samples rather than skipping them: lavapipe of Mesa 22.3 crashes compiling the
    // kernel with the sampling loop inside a branch, or with its count chosen here. So the
    // host sets `boundary_samples` to 0 where the clip applies, and the loop runs one pass:
    // quality.rs's `params`.)
    if CLIP_EDGES != 0u && iparams.boundary_mode == BOUNDARY_CLIPPED && bd_cell.x >= 0 {
        let fits = gather_clip_ids(bd_cell);
        if fits { bd_vis = clipped_visibility(l, d, a, b); }
        if COUNTERS != 0u {
            count_clipped += select(0.0, 1.0, fits);
            count_unclipped += select(1.0, 0.0, fits);
        }
    }
    bd_a = fc_t_ref + a;
    bd_b = fc_t_ref + b;
}

// The in-scattering of the boundary just returned: its f_l and I_l at its middle times its mean
// visibility (the block is at most 2 x 2 texels, over which f_l and I_l barely vary).
fn boundary_radiance(ray: PixelRay, l: Light, outside: bool) -> vec3<f32> {
    let d = ray.d;
    let a = bd_a;
    let b = bd_b;
    let x = ray.o + 0.5 * (a + b) * d;
    var f: vec3<f32>;
    if l.kind == LIGHT_DIRECTIONAL {
        if COUNTERS != 0u { count_lookups += 1.0; }
        f = scattering(l, ray.o, d, ray.t0, a, b);
    } else {
        let lp = l.position.xyz;
        let t_f = dot(lp - ray.o, d);
        let v = length(lp - ray.o - t_f * d);
        f = point_f(a, b, k_cumulative(a, ray.t0, t_f, v), k_cumulative(b, ray.t0, t_f, v), ray.t0, t_f, v);
        if outside { f *= exp(medium.sigma_t.xyz * outside_length(lp, x)); }
    }
    return bd_vis * f * emission_at(l, x);
}

