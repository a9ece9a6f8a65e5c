// The frame shared by the per-pixel light-beam kernels (dobashi2002/fused.wgsl,
// raymarch/raymarch.wgsl): their parameters, their bindings, and each pixel's ray with the
// surface (or background) it ends on, attenuated to the eye. Concatenated after physics.wgsl and
// lookups.wgsl, before the kernel.

struct Params {
    cam_position: vec4<f32>,
    cam_forward: vec4<f32>,
    cam_right: vec4<f32>,     // right * tan(fov/2) * W/H
    cam_up: vec4<f32>,        // up * tan(fov/2)
    background: vec4<f32>,
    width: u32,
    height: u32,
    n_planes: u32,
    cap: u32,                 // most sub-planes per slab
    z_near: f32,
    z_far: f32,
    epsilon: f32,
    n_lights: u32,
    // q table: u in [-u_max, u_max] as u = A sinh(B y), v in [0, v_max] as v = v_max x^2.
    u_max: f32,
    v_max: f32,
    nu: u32,
    nv: u32,
    stretch: f32,
    v_floor: f32,
    t_far: f32,               // end of unbounded rays that hit nothing (m)
    per_slab: u32,            // dobashi2002: 1 for the paper's per-slab sub-plane rule
    lattice_m: u32,           // dobashi2002: M x N lattice of the smooth terms (0: per fragment)
    lattice_n: u32,
    show_sub_planes: u32,     // dobashi2002: 1 writes (Σ m_k, terms, capped terms) instead of radiance
    sky_background: u32,      // 1: rays that leave the scene see `background_image` (the sky)
    edge_rays: u32,           // dobashi2002: 1 asks exact shadow rays within a texel of an edge
    _e0: u32,
    _e1: u32,
    _e2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> medium: MediumParams;
@group(0) @binding(2) var<storage, read> lights: array<Light>;
@group(0) @binding(3) var<storage, read> faces: array<Face>;
@group(0) @binding(4) var<storage, read> map_texels: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> q_table: array<vec4<f32>>;
@group(0) @binding(6) var distance_maps: texture_2d_array<f32>;
@group(0) @binding(7) var surface: texture_2d<f32>;
@group(0) @binding(8) var hit_t: texture_2d<f32>;
@group(0) @binding(9) var<storage, read_write> out_image: array<vec4<f32>>;
// The sky behind the scene, per pixel (airlight_gpu::sky), where `sky_background` is set.
@group(0) @binding(15) var<storage, read> background_image: array<vec4<f32>>;

// Aerial perspective (an option of atmosphere scenes): the air at the camera's altitude,
// uniform over the scene (its height is small against the scale heights), in closed form.
struct Air {
    sigma_t: vec4<f32>,    // extinction (1/m); w = 1 when on
    rayleigh: vec4<f32>,   // Rayleigh scattering here (1/m); w = Mie g
    mie: vec4<f32>,        // Mie scattering here; w = Mie phase model
    sun_dir: vec4<f32>,    // unit vector to the sun
    sun_e: vec4<f32>,      // the sun's irradiance here, E T_sun
    ms: vec4<f32>,         // multiple scattering here, σ_s Ψ_ms E (0 when off)
}
@group(0) @binding(16) var<uniform> air: Air;

fn max3(v: vec3<f32>) -> f32 {
    return max(v.x, max(v.y, v.z));
}

// A pixel's view ray: origin, direction, its extent [t0, t1] in the medium up to the surface,
// and the surface's radiance (or the background's) attenuated along it.
struct PixelRay {
    o: vec3<f32>,
    d: vec3<f32>,
    t0: f32,
    t1: f32,
    radiance: vec3<f32>,
}

// The unit direction through image point (x, y) in pixels (x from the left, y from the top;
// pixel (i, j)'s centre at (i + 0.5, j + 0.5)), airlight_core::camera's direction_at.
fn direction_at(x: f32, y: f32) -> vec3<f32> {
    let ndc = vec2<f32>(x / f32(params.width) * 2.0 - 1.0, 1.0 - y / f32(params.height) * 2.0);
    return normalize(params.cam_forward.xyz + ndc.x * params.cam_right.xyz + ndc.y * params.cam_up.xyz);
}

fn pixel_ray(pixel: vec2<u32>) -> PixelRay {
    let o = params.cam_position.xyz;
    let d = direction_at(f32(pixel.x) + 0.5, f32(pixel.y) + 0.5);
    let texel = vec2<i32>(i32(pixel.x), i32(pixel.y));
    let t_hit_raw = textureLoad(hit_t, texel, 0).x;
    let hit = t_hit_raw > 0.0;
    var t_hit = params.t_far;
    if hit { t_hit = t_hit_raw; }

    // The ray's extent in the medium.
    var iv = vec2<f32>(0.0, params.t_far);
    if medium.bounds_min.w != 0.0 {
        iv = box_interval(o, d, medium.bounds_min.xyz, medium.bounds_max.xyz);
    }
    let t0 = iv.x;
    let t1 = min(iv.y, t_hit);

    // Surface or background, attenuated to the eye.
    var radiance: vec3<f32>;
    if hit {
        radiance = textureLoad(surface, texel, 0).xyz * exp(-medium.sigma_t.xyz * length_inside(medium, o, o + t_hit * d));
        if air.sigma_t.w != 0.0 {
            // L = L_surface e^{-σ t} + S (1 - e^{-σ t}) / σ for a uniform slab of air.
            let c = dot(air.sun_dir.xyz, d);
            let s = air.sun_e.xyz * (air.rayleigh.xyz * (3.0 / (16.0 * PI)) * (1.0 + c * c)
                + air.mie.xyz * phase_eval(u32(air.mie.w), air.rayleigh.w, c)) + air.ms.xyz;
            let tr = exp(-air.sigma_t.xyz * t_hit);
            var own = vec3<f32>(t_hit);
            for (var k = 0; k < 3; k++) {
                if air.sigma_t[k] * t_hit > 1e-5 { own[k] = (1.0 - tr[k]) / air.sigma_t[k]; }
            }
            radiance = radiance * tr + s * own;
        }
    } else {
        var inside = max(iv.y - iv.x, 0.0);
        if medium.bounds_min.w == 0.0 { inside = 1e30; }
        var behind = params.background.xyz;
        if params.sky_background != 0u { behind = background_image[pixel.y * params.width + pixel.x].xyz; }
        radiance = behind * select(exp(-medium.sigma_t.xyz * inside), vec3<f32>(1.0), medium.sigma_t.xyz == vec3<f32>(0.0));
    }

    return PixelRay(o, d, t0, t1, radiance);
}
