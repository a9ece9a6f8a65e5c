// Shadow rays against the scene's primitives through the flat hierarchy of occluders.rs: the
// WGSL twin of airlight_core::geometry::Geometry::occluded (and of the stackless walk its tests
// check against it). Needs `bvh_nodes` and `occluders` bound by the including pass.

struct BvhNode {
    lo: vec3<f32>,
    entry: u32,          // next node when the ray meets the box; 0xffffffff at a leaf
    hi: vec3<f32>,
    exit: u32,           // next node otherwise, and after a leaf
    primitive: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

struct Occluder {
    kind: u32,           // 0 sphere (a = centre, radius), 1 parallelogram, 2 triangle
    _p0: u32,
    _p1: u32,
    _p2: u32,
    a: vec4<f32>,
    e1: vec4<f32>,
    e2: vec4<f32>,
}

// Slab test of the segment (0, t_max) against a box, with the direction's reciprocal.
fn segment_meets_box(o: vec3<f32>, inv_d: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>, t_max: f32) -> bool {
    let a = (lo - o) * inv_d;
    let b = (hi - o) * inv_d;
    let near = min(a, b);
    let far = max(a, b);
    let t0 = max(max(near.x, near.y), max(near.z, 0.0));
    let t1 = min(min(far.x, far.y), min(far.z, t_max));
    return t0 <= t1;
}

// airlight_core::geometry::Shape::intersect: the nearest t in (0, t_max) where the ray meets
// p, or -1. `slack` widens parallelograms and triangles by that fraction of their edges.
fn occluder_t(p: Occluder, o: vec3<f32>, d: vec3<f32>, t_max: f32, slack: f32) -> f32 {
    if p.kind == OCCLUDER_SPHERE {
        let q = o - p.a.xyz;
        let hb = dot(d, q);
        let c = dot(q, q) - p.a.w * p.a.w;
        let disc = hb * hb - c;
        if disc < 0.0 { return -1.0; }
        let sq = sqrt(disc);
        // The roots -hb ± sq, the one of hb's sign first and the other as c over it (their
        // product), so neither cancels.
        var near: f32;
        var far: f32;
        if hb <= 0.0 {
            far = -hb + sq;
            near = select(c / far, 0.0, far == 0.0);
        } else {
            near = -hb - sq;
            far = c / near;
        }
        if near > 0.0 && near < t_max { return near; }
        if far > 0.0 && far < t_max { return far; }
        return -1.0;
    }
    // Möller and Trumbore (1997), as plane_hit.
    let e1 = p.e1.xyz;
    let e2 = p.e2.xyz;
    let pvec = cross(d, e2);
    let det = dot(e1, pvec);
    if abs(det) < 1e-30 { return -1.0; }
    let inv = 1.0 / det;
    let tvec = o - p.a.xyz;
    let a = dot(tvec, pvec) * inv;
    let qvec = cross(tvec, e1);
    let b = dot(d, qvec) * inv;
    let e = slack;
    var inside: bool;
    if p.kind == OCCLUDER_PARALLELOGRAM {
        inside = a >= -e && a <= 1.0 + e && b >= -e && b <= 1.0 + e;
    } else {
        inside = a >= -e && b >= -e && a + b <= 1.0 + e;
    }
    if !inside { return -1.0; }
    let t = dot(e2, qvec) * inv;
    return select(-1.0, t, t > 0.0 && t < t_max);
}

// The geometric unit normal of p at x (outward for spheres, e1 x e2 for planar shapes), as
// airlight_core::geometry::Shape::intersect gives it.
fn occluder_normal(p: Occluder, x: vec3<f32>) -> vec3<f32> {
    if p.kind == OCCLUDER_SPHERE {
        return (x - p.a.xyz) / p.a.w;
    }
    return normalize(cross(p.e1.xyz, p.e2.xyz));
}

// A slack of 1e-5 of the edges closes the f32 cracks between neighbours sharing an edge (a
// shadow ray through a mesh edge must not slip through).
const SHADOW_SLACK: f32 = 1e-5;

// The walk of the flat hierarchy: the nearest primitive other than `skip` that the ray
// o + t d (d a unit vector) meets for t in (0, t_max), or, with `any`, the first one found;
// t = -1 when none. Each node is visited at most once; the step bound guards against a
// malformed hierarchy.
struct Hit {
    t: f32,
    primitive: u32,
}

fn walk(o: vec3<f32>, d: vec3<f32>, t_max: f32, skip: u32, any: bool, slack: f32) -> Hit {
    let safe = select(d, vec3<f32>(1e-30), d == vec3<f32>(0.0));
    let inv_d = 1.0 / safe;
    let n = arrayLength(&bvh_nodes);
    var best = Hit(-1.0, 0xffffffffu);
    var t_best = t_max;
    var i = 0u;
    for (var steps = 0u; steps < 2u * n + 2u && i < n; steps++) {
        let node = bvh_nodes[i];
        if node.entry == 0xffffffffu {
            // A leaf's box is its primitive's, padded past the slack (occluders.rs): cheaper to
            // test first than the primitive.
            if node.primitive != skip && node.primitive < arrayLength(&occluders)
                && segment_meets_box(o, inv_d, node.lo, node.hi, t_best) {
                let t = occluder_t(occluders[node.primitive], o, d, t_best, slack);
                if t > 0.0 {
                    t_best = t;
                    best = Hit(t, node.primitive);
                    if any { return best; }
                }
            }
            i = node.exit;
        } else if segment_meets_box(o, inv_d, node.lo, node.hi, t_best) {
            i = node.entry;
        } else {
            i = node.exit;
        }
    }
    return best;
}

// Whether anything but primitive `skip` blocks o + t d, t in (0, t_max).
fn occluded(o: vec3<f32>, d: vec3<f32>, t_max: f32, skip: u32) -> bool {
    return walk(o, d, t_max, skip, true, SHADOW_SLACK).t > 0.0;
}

// The nearest primitive a camera ray meets. Primary rays take a slack of 1e-6 of the edges:
// enough for f32's rounding at a shared mesh edge, small against the pixel footprints of any
// camera.
fn closest_hit(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> Hit {
    return walk(o, d, t_max, 0xffffffffu, false, 1e-6);
}
