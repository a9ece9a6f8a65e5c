// A shadow face: the scene's triangles rasterised from a light into a distance map (R32Float):
// |x - L| for point and spot lights (FACE_RADIAL, FACE_SPOT), the distance along the light from the face's plane for a
// directional light; and into the primitive-ID map (R32Float) beside it, the index of the
// primitive nearest the light, as a float. Concatenated after physics.wgsl.

@group(0) @binding(0) var<uniform> face: Face;

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) sphere: vec4<f32>,
    @location(2) @interpolate(flat) primitive: u32,
}

struct FOut {
    @location(0) distance: vec4<f32>,
    @location(1) primitive: vec4<f32>,
}

@vertex
fn vs(@location(0) position: vec3<f32>, @location(1) primitive: u32, @location(5) sphere: vec4<f32>) -> VOut {
    var o: VOut;
    o.clip = face.view_proj * vec4<f32>(position, 1.0);
    o.world = position;
    o.sphere = sphere;
    o.primitive = primitive;
    return o;
}

@fragment
fn fs(v: VOut) -> FOut {
    var x = v.world;
    if v.sphere.w > 0.0 {
        // The ray from the light (or along it) through this fragment, against the true sphere.
        var o: vec3<f32>;
        var dir: vec3<f32>;
        if face.kind != FACE_PLANAR {
            o = face.origin.xyz;
            dir = normalize(v.world - o);
        } else {
            dir = face.forward.xyz;
            o = v.world - dir * dot(v.world - face.origin.xyz, dir);
        }
        let t = sphere_hit(o, dir, v.sphere);
        if t < 0.0 { discard; }
        x = o + t * dir;
    }
    var d: f32;
    if face.kind != FACE_PLANAR {
        d = length(x - face.origin.xyz);
    } else {
        d = dot(x - face.origin.xyz, face.forward.xyz);
    }
    return FOut(vec4<f32>(d, 0.0, 0.0, 0.0), vec4<f32>(f32(v.primitive), 0.0, 0.0, 0.0));
}
