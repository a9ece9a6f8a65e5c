// The camera pass: the scene's triangles from the camera, shaded as the reference shades them
// (Lambertian, every light, shadows from the distance maps, attenuation on the light's leg),
// with the hit distance beside. Shadows are exact shadow rays (occluders.wgsl) or, with
// ray_offset = 0, the distance maps. Concatenated after physics.wgsl, lookups.wgsl and
// occluders.wgsl.

struct CameraUniform {
    view_proj: mat4x4<f32>,
    position: vec4<f32>,
    n_lights: u32,
    surface_bias: f32,    // depth-test widening, in texel footprints
    normal_offset: f32,   // shadow lookups start this many texel footprints off the surface
    ray_offset: f32,      // > 0: exact shadow rays start this far (m) off the surface; 0: maps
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
    let to_eye = cam.position.xyz - x;
    let t = length(to_eye);
    o.hit = vec4<f32>(t, 0.0, 0.0, 0.0);
    let facing = dot(normal, to_eye) >= 0.0;
    if v.one_sided > 0.5 && !facing {
        o.radiance = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        return o;
    }
    let n = select(-normal, normal, facing);
    var irradiance = vec3<f32>(0.0);
    for (var i = 0u; i < cam.n_lights; i++) {
        let l = lights[i];
        if l.kind == 2u {
            let dir = -l.forward.xyz;
            let c = dot(n, dir);
            if c <= 0.0 { continue; }
            let offset = faces[l.first_face].texel_angle * cam.normal_offset;
            let vis = surface_visible(l, x, n, dir, 3.0e38, offset, v.primitive);
            let e = emitted(l, l.forward.xyz, x) * exp(-medium.sigma_t.xyz * directional_inside(medium, x, l.forward.xyz));
            irradiance += e * c * vis;
        } else {
            let to_light = l.position.xyz - x;
            let dist = length(to_light);
            let dir = to_light / dist;
            let c = dot(n, dir);
            if c <= 0.0 { continue; }
            let offset = dist * faces[l.first_face].texel_angle * cam.normal_offset;
            let vis = surface_visible(l, x, n, dir, dist, offset, v.primitive);
            let e = emitted(l, -dir, x) * exp(-medium.sigma_t.xyz * length_inside(medium, l.position.xyz, x)) / (dist * dist);
            irradiance += e * c * vis;
        }
    }
    o.radiance = vec4<f32>(v.albedo / PI * irradiance + v.emission, 1.0);
    return o;
}
