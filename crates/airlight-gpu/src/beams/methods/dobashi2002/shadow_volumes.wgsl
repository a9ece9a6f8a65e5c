// dobashi2002, lit intervals: visibility from the primitives' shadow volumes (ours), exact to
// f32 and the check of map_walk.wgsl. Concatenated with intervals.wgsl and shadow_clip.wgsl (each
// primitive's shadow on the ray, merged into sorted, disjoint runs) in map_walk.wgsl's place;
// reads the BVH and primitives of occluders.wgsl.
//
// The BVH is walked with a conservative cull: a node can shadow the ray only where the ray
// enters the cone (point light) or cylinder (directional) tangent to the node's bounding
// sphere, beyond its near side; every primitive of a leaf it reaches is clipped.
//
// Limits: at most MAX_RUNS merged shadow runs per ray and light (more are joined to a
// neighbour, which darkens the gap between them; the counters report it), and a cost that
// grows with the primitives whose shadow cone the ray meets: not for meshes of real size.

var<private> count_nodes: f32 = 0.0;

// Conservative cull: can a box (lo, hi) shadow the ray on [iv.x, iv.y]? Its shadow lies inside
// the cone from a point light tangent to the box's bounding sphere (the cylinder along a
// directional light's travel), beyond the sphere's near side.
fn box_may_shadow(l: Light, lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) -> bool {
    let c = 0.5 * (lo + hi);
    let r = 0.5 * length(hi - lo) * (1.0 + 1e-5) + 1e-6;
    var a2: f32;
    var b1: f32;
    var c0: f32;
    var seg = iv;
    if l.kind == LIGHT_DIRECTIONAL {
        let w = l.forward.xyz;
        seg = clip_half(seg, w, c - r * w, o, d);
        if seg.y < seg.x { return false; }
        let p = o - c;
        let dp = d - dot(d, w) * w;
        let pp = p - dot(p, w) * w;
        a2 = -dot(dp, dp);
        b1 = -2.0 * dot(dp, pp);
        c0 = r * r - dot(pp, pp);
    } else {
        let lp = l.position.xyz;
        let axis = c - lp;
        let dist2 = dot(axis, axis);
        if dist2 <= r * r { return true; }
        let dist = sqrt(dist2);
        let a = axis / dist;
        seg = clip_half(seg, a, lp + (dist - r) * a, o, d);
        if seg.y < seg.x { return false; }
        let cos2 = 1.0 - r * r / dist2;
        let w = o - lp;
        let da = dot(d, a);
        let wa = dot(w, a);
        a2 = da * da - cos2;
        b1 = 2.0 * (da * wa - cos2 * dot(d, w));
        c0 = wa * wa - cos2 * dot(w, w);
    }
    let fa = (a2 * seg.x + b1) * seg.x + c0;
    let fb = (a2 * seg.y + b1) * seg.y + c0;
    if fa >= 0.0 || fb >= 0.0 { return true; }
    if a2 < 0.0 {
        let tv = -b1 / (2.0 * a2);
        return tv > seg.x && tv < seg.y && (a2 * tv + b1) * tv + c0 >= 0.0;
    }
    return false;
}

// The shadowed runs of light l on [iv.x, iv.y] of the ray, into run_a/run_b (n_runs of them):
// the walk of the flat hierarchy, entering a node only where its box may shadow the ray.
fn find_shadows(l: Light, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) {
    n_runs = 0u;
    if !casts_shadows(l) { return; }
    let n = arrayLength(&bvh_nodes);
    var i = 0u;
    for (var steps = 0u; steps < 2u * n + 2u && i < n; steps++) {
        let node = bvh_nodes[i];
        if COUNTERS != 0u { count_nodes += 1.0; }
        if !box_may_shadow(l, node.lo, node.hi, o, d, iv) {
            i = node.exit;
        } else if node.entry == 0xffffffffu {
            if node.primitive < arrayLength(&occluders) {
                primitive_shadow(l, occluders[node.primitive], o, d, iv);
            }
            i = node.exit;
        } else {
            i = node.entry;
        }
    }
}


// The in-scattering of light l over its cone [cone.x, cone.y] of the ray: its shadowed runs,
// and the lit runs between them.
fn lit_light(ray: PixelRay, l: Light, cone: vec2<f32>, outside: bool, budget: f32) -> vec3<f32> {
    find_shadows(l, ray.o, ray.d, cone);
    var sum = vec3<f32>(0.0);
    var cursor = cone.x;
    for (var i = 0u; i <= n_runs; i++) {
        var end = cone.y;
        if i < n_runs { end = min(run_a[i], cone.y); }
        if end > cursor {
            sum += run_radiance(ray, l, cursor, end, outside, budget);
        }
        if i < n_runs { cursor = max(cursor, run_b[i]); }
    }
    return sum;
}

// The counters' image (COUNTERS = 1): illumination samples, table lookups, hierarchy records
// read (BVH nodes visited plus primitives clipped, one load each), shadow runs joined for want
// of room. (COUNTERS = 2 counts the shadow maps' boundary blocks, which the volumes do not have:
// zero.)
fn work_counts() -> vec4<f32> {
    if COUNTERS == 2u { return vec4<f32>(0.0); }
    return vec4<f32>(count_samples, count_lookups, count_nodes + count_prims, count_joined);
}

// What this visibility binds, touched for adaptive.wgsl's `same_bindings`.
fn touch_visibility() {
    _ = bvh_nodes[0];
    _ = occluders[0];
}
