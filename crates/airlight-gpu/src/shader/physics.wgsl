// Shared by the GPU shaders (after the constants that shader.rs emits): the records they read and the small pure functions of the
// physics, each the WGSL twin of a function in airlight-core (named beside it).

const PI: f32 = 3.14159265358979;

struct Light {
    kind: u32,            // LIGHT_POINT, LIGHT_SPOT or LIGHT_DIRECTIONAL (shader.rs)
    first_face: u32,      // first shadow face (6 for a point light, 1 for a directional light, 1 or 6 for a spot: shadow_maps.rs)
    map_offset: i32,      // first texel of its light map in `map_texels`, -1 for none
    map_pyramid: u32,     // first entry of the map's min/max pyramid in `map_texels`
    map_size: vec2<u32>,
    cone: f32,            // spot half angle (rad)
    edge: f32,            // spot soft edge (rad)
    position: vec4<f32>,  // w: 1 where the objects do not shadow the light (the scene's `shadows = false`), else 0
    forward: vec4<f32>,   // spot axis / directional direction of travel
    right: vec4<f32>,
    up: vec4<f32>,
    power: vec4<f32>,     // intensity W/sr, or irradiance W/m^2
    map_center: vec4<f32>,
    map_extent: vec4<f32>,
}

// Whether the objects shadow light l (airlight_core::light::Light::casts_shadows; its record's
// position.w is 1 where they do not, gpu_scene.rs).
fn casts_shadows(l: Light) -> bool {
    return l.position.w == 0.0;
}

// One shadow face: a distance map rendered from the light. `kind` FACE_RADIAL (a cube face) or
// FACE_SPOT (a spot's one face along its axis): the map holds the distance |x - L|;
// FACE_PLANAR: the distance along `forward` from the plane through `origin`.
struct Face {
    view_proj: mat4x4<f32>,
    origin: vec4<f32>,
    forward: vec4<f32>,
    kind: u32,
    resolution: u32,
    texel_angle: f32,     // angular (kind 0) or linear (kind 1) size of a texel
    unshadowed: f32,      // 1 where the objects do not shadow its light: nothing drawn, lit everywhere
}

struct MediumParams {
    sigma_t: vec4<f32>,
    sigma_s: vec4<f32>,
    bounds_min: vec4<f32>,  // w = 1 when the medium is bounded
    bounds_max: vec4<f32>,
    model: u32,
    g: f32,
    _pad: vec2<f32>,
}

// airlight_core::phase::Phase::eval
fn phase_eval(model: u32, g: f32, c: f32) -> f32 {
    switch model {
        case PHASE_ISOTROPIC: { return 1.0 / (4.0 * PI); }
        case PHASE_RAYLEIGH: { return 3.0 / (16.0 * PI) * (1.0 + c * c); }
        case PHASE_HENYEY_GREENSTEIN: {
            let d = 1.0 + g * g - 2.0 * g * c;
            return (1.0 - g * g) / (4.0 * PI * d * sqrt(d));
        }
        case PHASE_SCHLICK: {
            let k = clamp(1.55 * g - 0.55 * g * g * g, -0.999, 0.999);
            let d = 1.0 - k * c;
            return (1.0 - k * k) / (4.0 * PI * d * d);
        }
        case PHASE_CORNETTE_SHANKS, default: {
            let d = 1.0 + g * g - 2.0 * g * c;
            return 3.0 / (8.0 * PI) * (1.0 - g * g) * (1.0 + c * c) / ((2.0 + g * g) * d * sqrt(d));
        }
    }
}

// (1 - e^{-x}) / x. In f32, 1 - e^{-x} loses the digits of x where x is small (a relative
// error of about 6e-8 / x), so below |x| = 0.05 its series 1 - x/2 + x²/6 - x³/24 is used,
// whose truncation error is below x⁴/120 < 6e-8 (found by the twin test of the directional
// slab, twins.rs: 9e-4 at x = 5e-4 with the direct form).
fn one_minus_exp_over(x: f32) -> f32 {
    if abs(x) < 0.05 {
        return 1.0 - x * (0.5 - x * (1.0 / 6.0 - x / 24.0));
    }
    return (1.0 - exp(-x)) / x;
}

// airlight_core::light::spot_profile
fn spot_profile(theta: f32, cone: f32, edge: f32) -> f32 {
    if theta >= cone { return 0.0; }
    if theta <= cone - edge { return 1.0; }
    return (cone - theta) / edge;
}

// airlight_core::geometry::Shape::intersect for a sphere (centre, radius): the nearest t >= 0,
// or -1 when the ray misses.
fn sphere_hit(o: vec3<f32>, d: vec3<f32>, sphere: vec4<f32>) -> f32 {
    let p = o - sphere.xyz;
    let hb = dot(d, p);
    let c = dot(p, p) - sphere.w * sphere.w;
    let disc = hb * hb - c;
    if disc < 0.0 { return -1.0; }
    let sq = sqrt(disc);
    let t0 = -hb - sq;
    if t0 >= 0.0 { return t0; }
    let t1 = -hb + sq;
    if t1 >= 0.0 { return t1; }
    return -1.0;
}

// airlight_core::medium::Medium::ray_interval for a box: the slab test.
fn box_interval(o: vec3<f32>, d: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    let inv = 1.0 / d;
    let t0 = (lo - o) * inv;
    let t1 = (hi - o) * inv;
    let tn = min(t0, t1);
    let tf = max(t0, t1);
    return vec2<f32>(max(max(max(tn.x, tn.y), tn.z), 0.0), min(min(tf.x, tf.y), tf.z));
}

// Length of the segment a -> b inside the medium (airlight_core::medium::Medium::length_inside).
fn length_inside(m: MediumParams, a: vec3<f32>, b: vec3<f32>) -> f32 {
    let len = length(b - a);
    if m.bounds_min.w == 0.0 || len == 0.0 { return len; }
    let iv = box_interval(a, (b - a) / len, m.bounds_min.xyz, m.bounds_max.xyz);
    return max(min(iv.y, len) - iv.x, 0.0);
}

// The path of a directional light inside the medium before x (0 unbounded).
fn directional_inside(m: MediumParams, x: vec3<f32>, w: vec3<f32>) -> f32 {
    if m.bounds_min.w == 0.0 { return 0.0; }
    let iv = box_interval(x, -w, m.bounds_min.xyz, m.bounds_max.xyz);
    return max(iv.y - iv.x, 0.0);
}
