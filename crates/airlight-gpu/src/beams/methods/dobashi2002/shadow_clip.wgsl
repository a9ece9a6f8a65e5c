// dobashi2002, lit intervals: the shadow of one primitive on a piece of a ray, by clipping it
// against the primitive's shadow volume (ours), exact to f32, and the sorted list the shadowed
// runs are merged into. Shared by shadow_volumes.wgsl (every primitive the BVH finds) and
// map_walk.wgsl (the few primitives a boundary block's texels saw, from the primitive-ID maps).
// Concatenated after intervals.wgsl; reads occluders.wgsl's Occluder.
//
// The shadow of a convex polygon from a point light is the intersection of the half-space
// beyond its plane with the planes through the light and each edge, so along the ray it is one
// interval, found by clipping (airlight_core::geometry::shadow); a sphere's shadow is cut into
// pieces by the ray's crossings of the sphere and of its tangent cone (cylinder) and each piece
// is classified at its middle.

const MAX_RUNS: u32 = 32u;
var<private> run_a: array<f32, 32>;
var<private> run_b: array<f32, 32>;
var<private> n_runs: u32 = 0u;

var<private> count_prims: f32 = 0.0;
var<private> count_joined: f32 = 0.0;

// Adds the shadowed run [a, b] to the sorted, disjoint runs, merging it with those it meets
// (or comes within f32 rounding of: the shadows of two mesh faces meet at their shared edge).
fn add_shadow(a_in: f32, b_in: f32) {
    var a = a_in;
    var b = b_in;
    if b <= a { return; }
    let tol = 2e-6 * (1.0 + abs(b));
    var i = 0u;
    while i < n_runs && run_b[i] < a - tol { i++; }
    var j = i;
    while j < n_runs && run_a[j] <= b + tol {
        a = min(a, run_a[j]);
        b = max(b, run_b[j]);
        j++;
    }
    let removed = j - i;
    if removed == 0u {
        if n_runs == MAX_RUNS {
            // Full: join the run to its nearer neighbour.
            if COUNTERS != 0u { count_joined += 1.0; }
            if i == 0u {
                run_a[0] = a;
            } else if i == n_runs {
                run_b[n_runs - 1u] = b;
            } else if a - run_b[i - 1u] < run_a[i] - b {
                run_b[i - 1u] = b;
            } else {
                run_a[i] = a;
            }
            return;
        }
        var k = n_runs;
        while k > i {
            run_a[k] = run_a[k - 1u];
            run_b[k] = run_b[k - 1u];
            k--;
        }
        run_a[i] = a;
        run_b[i] = b;
        n_runs++;
        return;
    }
    run_a[i] = a;
    run_b[i] = b;
    let shift = removed - 1u;
    if shift > 0u {
        for (var k = j; k < n_runs; k++) {
            run_a[k - shift] = run_a[k];
            run_b[k - shift] = run_b[k];
        }
        n_runs -= shift;
    }
}

// The shadow of a convex polygon on [iv.x, iv.y], from light l (airlight_core::geometry::shadow's
// volume_of and clip): corners p0 p1 p2 p3 in order, p3 = p0 for a triangle. The volume is the
// half-space beyond the polygon's plane, seen from the light, cut by one plane through each
// edge a b that holds the light's direction there: a - light position for a point or spot,
// the direction of travel w for a directional light (whose source lies at -w). Each edge
// plane's normal is cross(b - a, that direction), turned towards the centroid. A triangle's
// fourth edge, p0 to p0, has the normal 0, which clips nothing. (Four edges written out, not
// a loop over an array of corners: on lavapipe that cut the 1.28 M-triangle shade's frame by
// a third, docs/results.md, "The clip without branches".)
fn polygon_shadow(
    l: Light, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>, p3: vec3<f32>, quad: bool,
    o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>,
) -> vec2<f32> {
    let n = cross(p1 - p0, select(p2, p3, quad) - p0);
    let centroid = select((p0 + p1 + p2) / 3.0, 0.25 * (p0 + p1 + p2 + p3), quad);
    let directional = l.kind == LIGHT_DIRECTIONAL;
    let w = l.forward.xyz;
    let lp = l.position.xyz;
    // Towards the light from the polygon: degenerate where the plane holds it.
    let toward = select(lp - p0, -w, directional);
    let side = dot(n, toward);
    if abs(side) <= 1e-7 * length(n) * length(toward) { return vec2<f32>(1.0, 0.0); }
    var r = clip_half(iv, select(n, -n, side > 0.0), p0, o, d);
    r = clip_edge(r, p0, p1, centroid, directional, w, lp, o, d);
    r = clip_edge(r, p1, p2, centroid, directional, w, lp, o, d);
    r = clip_edge(r, p2, p3, centroid, directional, w, lp, o, d);
    return clip_edge(r, p3, p0, centroid, directional, w, lp, o, d);
}

// [iv.x, iv.y] clipped by the plane through the polygon's edge a b and the light's direction
// there (polygon_shadow), kept on the side of the centroid.
fn clip_edge(
    iv: vec2<f32>, a: vec3<f32>, b: vec3<f32>, centroid: vec3<f32>, directional: bool,
    w: vec3<f32>, lp: vec3<f32>, o: vec3<f32>, d: vec3<f32>,
) -> vec2<f32> {
    let m = cross(b - a, select(a - lp, w, directional));
    return clip_half(iv, select(m, -m, dot(m, centroid - a) < 0.0), a, o, d);
}

// Roots of a t² + b t + c = 0 as (r0, r1, count), ascending, robust to a ~ 0.
fn roots2(a: f32, b: f32, c: f32) -> vec3<f32> {
    let scale = max(abs(a), max(abs(b), abs(c)));
    if scale == 0.0 { return vec3<f32>(0.0, 0.0, 0.0); }
    if abs(a) <= 1e-7 * scale {
        if b != 0.0 { return vec3<f32>(-c / b, -c / b, 1.0); }
        return vec3<f32>(0.0, 0.0, 0.0);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 { return vec3<f32>(0.0, 0.0, 0.0); }
    let q = -0.5 * (b + select(-1.0, 1.0, b >= 0.0) * sqrt(disc));
    var r0 = q / a;
    var r1 = r0;
    if q != 0.0 { r1 = c / q; }
    return vec3<f32>(min(r0, r1), max(r0, r1), 2.0);
}

// Whether the path from x to light l meets the sphere (airlight_core's sphere_blocks).
fn sphere_blocks(l: Light, center: vec3<f32>, radius: f32, x: vec3<f32>) -> bool {
    if l.kind == LIGHT_DIRECTIONAL {
        let p = x - center;
        let r = roots2(1.0, -2.0 * dot(p, l.forward.xyz), dot(p, p) - radius * radius);
        return r.z == 2.0 && r.y >= 0.0;
    }
    let lp = l.position.xyz;
    let e = x - lp;
    let p = lp - center;
    let r = roots2(dot(e, e), 2.0 * dot(e, p), dot(p, p) - radius * radius);
    return r.z == 2.0 && r.y >= 0.0 && r.x <= 1.0;
}

// The shadow of a sphere on [iv.x, iv.y]: the pieces between the ray's crossings of the sphere
// and of its tangent cone (cylinder), each classified at its middle.
fn sphere_shadow(l: Light, center: vec3<f32>, radius: f32, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) {
    let p = o - center;
    var knots = array<f32, 6>(iv.x, iv.y, iv.y, iv.y, iv.y, iv.y);
    var nk = 1u;
    let rs = roots2(dot(d, d), 2.0 * dot(d, p), dot(p, p) - radius * radius);
    var rc = vec3<f32>(0.0);
    if l.kind == LIGHT_DIRECTIONAL {
        let w = l.forward.xyz;
        let dp = d - dot(d, w) * w;
        let pp = p - dot(p, w) * w;
        rc = roots2(dot(dp, dp), 2.0 * dot(dp, pp), dot(pp, pp) - radius * radius);
    } else {
        let axis = center - l.position.xyz;
        let dist2 = dot(axis, axis);
        if dist2 > radius * radius {
            let a = axis / sqrt(dist2);
            let cos2 = 1.0 - radius * radius / dist2;
            let w = o - l.position.xyz;
            let da = dot(d, a);
            let wa = dot(w, a);
            rc = roots2(da * da - cos2, 2.0 * (da * wa - cos2 * dot(d, w)), wa * wa - cos2 * dot(w, w));
        }
    }
    var cand = array<f32, 4>(rs.x, rs.y, rc.x, rc.y);
    var valid = array<bool, 4>(rs.z >= 1.0, rs.z >= 2.0, rc.z >= 1.0, rc.z >= 2.0);
    for (var i = 0u; i < 4u; i++) {
        let t = cand[i];
        if valid[i] && t > iv.x && t < iv.y {
            insert_knot(&knots, &nk, t);
        }
    }
    knots[nk] = iv.y;
    for (var i = 0u; i < nk; i++) {
        let a = knots[i];
        let b = knots[i + 1u];
        if b > a && sphere_blocks(l, center, radius, o + 0.5 * (a + b) * d) {
            add_shadow(a, b);
        }
    }
}

// The shadow of polygon q (a triangle or a parallelogram) on [iv.x, iv.y], merged into the runs.
fn polygon_primitive_shadow(l: Light, q: Occluder, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) {
    if COUNTERS != 0u { count_prims += 1.0; }
    let a = q.a.xyz;
    let quad = q.kind == OCCLUDER_PARALLELOGRAM;
    let p2 = select(a + q.e2.xyz, a + q.e1.xyz + q.e2.xyz, quad);
    let p3 = select(a, a + q.e2.xyz, quad);
    let r = polygon_shadow(l, a, a + q.e1.xyz, p2, p3, quad, o, d, iv);
    if r.y > r.x { add_shadow(r.x, r.y); }
}

// The shadow of sphere q on [iv.x, iv.y], merged into the runs.
fn sphere_primitive_shadow(l: Light, q: Occluder, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) {
    if COUNTERS != 0u { count_prims += 1.0; }
    sphere_shadow(l, q.a.xyz, q.a.w, o, d, iv);
}

// The shadow of primitive q on [iv.x, iv.y], merged into the runs.
fn primitive_shadow(l: Light, q: Occluder, o: vec3<f32>, d: vec3<f32>, iv: vec2<f32>) {
    if q.kind == OCCLUDER_SPHERE {
        sphere_primitive_shadow(l, q, o, d, iv);
        return;
    }
    polygon_primitive_shadow(l, q, o, d, iv);
}
