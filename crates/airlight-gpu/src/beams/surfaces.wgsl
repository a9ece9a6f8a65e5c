// The camera pass: what each pixel's ray sees, shaded as the reference shades it (Lambertian,
// every light, attenuation on the light's leg), with the hit distance beside. Two ways to find
// the surface: `trace` (a compute pass) follows each pixel's ray through the flat hierarchy of
// occluders.wgsl to the nearest primitive, as the reference does in f64; `vs`/`fs` rasterise
// the scene's triangles (the paper's way), whose f32 edge rules disagree with the ray on pixels
// within a rasteriser's sub-pixel step of an edge. Shadows are exact shadow rays (occluders.wgsl)
// or, with ray_offset = 0, the distance maps. Concatenated after physics.wgsl, lookups.wgsl and
// occluders.wgsl.

struct CameraUniform {
    view_proj: mat4x4<f32>,
    position: vec4<f32>,
    n_lights: u32,
    surface_bias: f32,    // depth-test widening, in texel footprints
    normal_offset: f32,   // shadow lookups start this many texel footprints off the surface
    ray_offset: f32,      // > 0: exact shadow rays start this far (m) off the surface; 0: maps
    forward: vec4<f32>,   // the camera's frame, for `trace`: forward,
    right: vec4<f32>,     // right * tan(fov/2) * W/H,
    up: vec4<f32>,        // up * tan(fov/2)
    width: u32,
    height: u32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> cam: CameraUniform;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
@group(0) @binding(2) var<storage, read> faces: array<Face>;
@group(0) @binding(3) var<storage, read> map_texels: array<vec4<f32>>;
@group(0) @binding(4) var distance_maps: texture_2d_array<f32>;
@group(0) @binding(5) var<uniform> medium: MediumParams;
@group(0) @binding(6) var<storage, read> bvh_nodes: array<BvhNode>;
@group(0) @binding(7) var<storage, read> occluders: array<Occluder>;

// Whether the surface point x (normal n, facing the light) sees light l, which lies along the
// unit direction `dir` at distance `dist` (infinite for directional lights).
// Shadow rays skip the surface's own primitive, so they need only a small offset against
// its neighbours (box edges, mesh triangles).
fn surface_visible(l: Light, x: vec3<f32>, n: vec3<f32>, dir: vec3<f32>, dist: f32, offset: f32, own: u32) -> f32 {
    if !casts_shadows(l) { return 1.0; }
    if cam.ray_offset > 0.0 {
        let o = x + n * cam.ray_offset;
        return select(1.0, 0.0, occluded(o, dir, dist - cam.ray_offset, own));
    }
    return visible(l, x + n * offset, cam.surface_bias);
}

struct VIn {
    @location(0) position: vec3<f32>,
    @location(1) one_sided: f32,
    @location(2) normal: vec3<f32>,
    @location(3) albedo: vec3<f32>,
    @location(4) emission: vec3<f32>,
    @location(5) sphere: vec4<f32>,
    @location(6) primitive: u32,
}

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) normal: vec3<f32>,
    @location(2) @interpolate(flat) albedo: vec3<f32>,
    @location(3) @interpolate(flat) emission: vec3<f32>,
    @location(4) @interpolate(flat) one_sided: f32,
    @location(5) @interpolate(flat) sphere: vec4<f32>,
    @location(6) @interpolate(flat) primitive: u32,
}


@vertex
fn vs(v: VIn) -> VOut {
    var o: VOut;
    o.clip = cam.view_proj * vec4<f32>(v.position, 1.0);
    o.world = v.position;
    o.normal = v.normal;
    o.albedo = v.albedo;
    o.emission = v.emission;
    o.one_sided = v.one_sided;
    o.sphere = v.sphere;
    o.primitive = v.primitive;
    return o;
}

struct FOut {
    @location(0) radiance: vec4<f32>,
    @location(1) hit: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs(v: VOut) -> FOut {
    var o: FOut;
    var x = v.world;
    var normal = v.normal;
    o.depth = v.clip.z;
    if v.sphere.w > 0.0 {
        // The camera ray through this fragment against the true sphere.
        let dir = normalize(v.world - cam.position.xyz);
        let t = sphere_hit(cam.position.xyz, dir, v.sphere);
        if t < 0.0 { discard; }
        x = cam.position.xyz + t * dir;
        normal = (x - v.sphere.xyz) / v.sphere.w;
        let clip = cam.view_proj * vec4<f32>(x, 1.0);
        o.depth = clip.z / clip.w;
    }
    o.hit = vec4<f32>(length(cam.position.xyz - x), 0.0, 0.0, 0.0);
    o.radiance = vec4<f32>(shade(x, normal, v.albedo, v.emission, v.one_sided > 0.5, v.primitive), 1.0);
    return o;
}

// The radiance leaving surface point x (geometric normal `normal`, of primitive `own`) towards
// the camera, before the medium.
fn shade(x: vec3<f32>, normal: vec3<f32>, albedo: vec3<f32>, emission: vec3<f32>, one_sided: bool, own: u32) -> vec3<f32> {
    let to_eye = cam.position.xyz - x;
    let facing = dot(normal, to_eye) >= 0.0;
    if one_sided && !facing {
        return vec3<f32>(0.0);
    }
    let n = select(-normal, normal, facing);
    var irradiance = vec3<f32>(0.0);
    for (var i = 0u; i < cam.n_lights; i++) {
        let l = lights[i];
        if l.kind == LIGHT_DIRECTIONAL {
            let dir = -l.forward.xyz;
            let c = dot(n, dir);
            if c <= 0.0 { continue; }
            let offset = faces[l.first_face].texel_angle * cam.normal_offset;
            let vis = surface_visible(l, x, n, dir, 3.0e38, offset, own);
            let e = emitted(l, l.forward.xyz, x) * exp(-medium.sigma_t.xyz * directional_inside(medium, x, l.forward.xyz));
            irradiance += e * c * vis;
        } else {
            let to_light = l.position.xyz - x;
            let dist = length(to_light);
            let dir = to_light / dist;
            let c = dot(n, dir);
            if c <= 0.0 { continue; }
            let offset = dist * faces[l.first_face].texel_angle * cam.normal_offset;
            let vis = surface_visible(l, x, n, dir, dist, offset, own);
            let e = emitted(l, -dir, x) * exp(-medium.sigma_t.xyz * length_inside(medium, l.position.xyz, x)) / (dist * dist);
            irradiance += e * c * vis;
        }
    }
    return albedo / PI * irradiance + emission;
}

// A primitive's surface (occluders.rs's GpuMaterial): albedo (w = 1 when one-sided), emission.
struct Material {
    albedo: vec4<f32>,
    emission: vec4<f32>,
}

@group(0) @binding(8) var<storage, read> materials: array<Material>;
@group(0) @binding(9) var surface_out: texture_storage_2d<rgba32float, write>;
@group(0) @binding(10) var hit_out: texture_storage_2d<r32float, write>;

// The camera pass by ray tracing: pixel centres as in beams.wgsl's pixel_ray.
@compute @workgroup_size(8, 8)
fn trace(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= cam.width || id.y >= cam.height { return; }
    let ndc = vec2<f32>((f32(id.x) + 0.5) / f32(cam.width) * 2.0 - 1.0, 1.0 - (f32(id.y) + 0.5) / f32(cam.height) * 2.0);
    let o = cam.position.xyz;
    let d = normalize(cam.forward.xyz + ndc.x * cam.right.xyz + ndc.y * cam.up.xyz);
    let hit = closest_hit(o, d, 3.0e38);
    var radiance = vec3<f32>(0.0);
    var t = -1.0;
    if hit.t > 0.0 {
        t = hit.t;
        let x = o + t * d;
        let p = occluders[hit.primitive];
        let m = materials[hit.primitive];
        radiance = shade(x, occluder_normal(p, x), m.albedo.xyz, m.emission.xyz, m.albedo.w > 0.5, hit.primitive);
    }
    textureStore(surface_out, vec2<i32>(id.xy), vec4<f32>(radiance, 1.0));
    textureStore(hit_out, vec2<i32>(id.xy), vec4<f32>(t, 0.0, 0.0, 0.0));
}
