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
// block; a scene of MAX_IDS primitives or more, which the maps cannot name exactly, has its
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

// The clip's counts (COUNTERS = 2): boundary blocks clipped, and those whose texels saw more
// than MAX_CLIPPED primitives (sampled instead).
var<private> count_clipped: f32 = 0.0;
var<private> count_unclipped: f32 = 0.0;

// The primitives a boundary block is clipped against: n_clip polygons from the front of
// clip_ids, n_clip_spheres spheres from its back (so that the clip runs the two kinds' code in
// two loops, each only as often as its kind is there, rather than both for every primitive).
var<private> clip_ids: array<u32, 16>;
var<private> n_clip: u32 = 0u;
var<private> n_clip_spheres: u32 = 0u;

// The distinct primitives that the walked face's ID map holds at the 4 x 4 texels around its
// level-0 block `cell` (texels 2 cell - 1 .. 2 cell + 2, clamped to the map: those whose
// distances the pyramid's range of the block covers), into clip_ids; false where they are more
// than MAX_CLIPPED (or the scene's primitives too many for the maps to name exactly).
fn gather_clip_ids(cell: vec2<i32>) -> bool {
    n_clip = 0u;
    n_clip_spheres = 0u;
    let n_occluders = arrayLength(&occluders);
    if n_occluders > MAX_IDS { return false; }
    let last = i32(faces[fc_index].resolution) - 1;
    let base = 2 * cell - 1;
    var fits = true;
    // (No early exits: lavapipe of Mesa 22.3 crashes compiling the kernel with nested loops
    // that continue or return here. The inner loops run as often as the most primitives any
    // lane holds so far, not MAX_CLIPPED times.)
    for (var k = 0u; k < 16u; k++) {
        let p = clamp(base + vec2<i32>(i32(k & 3u), i32(k >> 2u)), vec2<i32>(0), vec2<i32>(last));
        let v = texel_id(fc_id_base, u32(fc_side), vec2<u32>(p));
        let id = u32(max(v, 0.0));
        var fresh = v >= 0.0 && id < n_occluders;
        for (var m = 0u; m < n_clip; m++) {
            fresh = fresh && clip_ids[m] != id;
        }
        for (var m = 0u; m < n_clip_spheres; m++) {
            fresh = fresh && clip_ids[MAX_CLIPPED - 1u - m] != id;
        }
        if fresh {
            if n_clip + n_clip_spheres < MAX_CLIPPED {
                let sphere = occluders[id].kind == OCCLUDER_SPHERE;
                clip_ids[select(n_clip, MAX_CLIPPED - 1u - n_clip_spheres, sphere)] = id;
                n_clip += select(1u, 0u, sphere);
                n_clip_spheres += select(0u, 1u, sphere);
            } else {
                fits = false;
            }
        }
    }
    return fits;
}

// The lit fraction of the piece [a, b] (τ) of the ray fc_o + τ d: 1 minus the length of the
// union of the clip_ids primitives' shadows on it (shadow_clip.wgsl's runs, merged), over b - a.
fn clipped_visibility(l: Light, d: vec3<f32>, a: f32, b: f32) -> f32 {
    n_runs = 0u;
    for (var k = 0u; k < n_clip; k++) {
        polygon_primitive_shadow(l, occluders[clip_ids[k]], fc_o, d, vec2<f32>(a, b));
    }
    for (var k = 0u; k < n_clip_spheres; k++) {
        let q = occluders[clip_ids[MAX_CLIPPED - 1u - k]];
        if COUNTERS != 0u { count_prims += 1.0; }
        sphere_shadow(l, q.a.xyz, q.a.w, fc_o, d, vec2<f32>(a, b));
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
    // The clip replaces the lookups where the block's primitives are few. (It follows the
    // samples rather than skipping them: lavapipe of Mesa 22.3 crashes compiling the kernel
    // with the sampling loop inside a branch.)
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

