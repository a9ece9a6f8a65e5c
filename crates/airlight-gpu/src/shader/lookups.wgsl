// Lookups shared by the shaders that bind `map_texels`, `faces` and `distance_maps`: light
// maps, emission and shadows. Concatenated after physics.wgsl.

// airlight_core::texture::Texture::sample: bilinear between texel centres, clamp to edge.
fn map_sample(l: Light, s: f32, t: f32) -> vec3<f32> {
    let w = i32(l.map_size.x);
    let h = i32(l.map_size.y);
    let x = s * f32(w) - 0.5;
    let y = t * f32(h) - 0.5;
    let x0 = floor(x);
    let y0 = floor(y);
    let fx = x - x0;
    let fy = y - y0;
    let ix = i32(x0);
    let iy = i32(y0);
    let a = map_texel(l, clamp(ix, 0, w - 1), clamp(iy, 0, h - 1), w);
    let b = map_texel(l, clamp(ix + 1, 0, w - 1), clamp(iy, 0, h - 1), w);
    let c = map_texel(l, clamp(ix, 0, w - 1), clamp(iy + 1, 0, h - 1), w);
    let d = map_texel(l, clamp(ix + 1, 0, w - 1), clamp(iy + 1, 0, h - 1), w);
    return mix(mix(a, b, fx), mix(c, d, fx), fy);
}

fn map_texel(l: Light, x: i32, y: i32, w: i32) -> vec3<f32> {
    return map_texels[u32(l.map_offset + y * w + x)].xyz;
}

// A spot's light-map coordinates (over its cone's square) along the unit direction w, whose
// cosine to the axis is c.
fn spot_map_coords(l: Light, w: vec3<f32>, c: f32) -> vec2<f32> {
    let k = 1.0 / (c * tan(l.cone));
    return vec2<f32>(0.5 * (1.0 + dot(w, l.right.xyz) * k), 0.5 * (1.0 - dot(w, l.up.xyz) * k));
}

// `emitted` for a spot light alone (l.kind == LIGHT_SPOT), for loops that know the kind.
fn spot_emitted(l: Light, w: vec3<f32>) -> vec3<f32> {
    let c = clamp(dot(w, l.forward.xyz), -1.0, 1.0);
    let profile = spot_profile(acos(c), l.cone, l.edge);
    if profile == 0.0 { return vec3<f32>(0.0); }
    if l.map_offset < 0 { return l.power.xyz * profile; }
    let st = spot_map_coords(l, w, c);
    return l.power.xyz * profile * map_sample(l, st.x, st.y);
}

// airlight_core::light::Light::emitted: intensity along the unit direction w from a point or
// spot light, or the irradiance a directional light brings to x, before attenuation and shadows.
// The map's coordinates are found per kind and the map read once (lavapipe runs both sides of
// a branch, so two reads in two branches would cost every call both).
fn emitted(l: Light, w: vec3<f32>, x: vec3<f32>) -> vec3<f32> {
    if l.kind == LIGHT_POINT {
        return l.power.xyz;
    }
    var profile = 1.0;
    var st: vec2<f32>;
    if l.kind == LIGHT_SPOT {
        let c = clamp(dot(w, l.forward.xyz), -1.0, 1.0);
        profile = spot_profile(acos(c), l.cone, l.edge);
        st = spot_map_coords(l, w, c);
    } else {
        let r = x - l.map_center.xyz;
        st = vec2<f32>(0.5 + dot(r, l.right.xyz) / l.map_extent.x, 0.5 - dot(r, l.up.xyz) / l.map_extent.y);
        // A directional light's map covers its rectangle; outside it the light brings nothing.
        if l.map_offset >= 0 && (any(st < vec2<f32>(0.0)) || any(st > vec2<f32>(1.0))) { profile = 0.0; }
    }
    if profile == 0.0 { return vec3<f32>(0.0); }
    if l.map_offset < 0 { return l.power.xyz * profile; }
    return l.power.xyz * profile * map_sample(l, st.x, st.y);
}

// How much of light l x sees, from its distance maps, in [0, 1]: the depth test at the four
// texel centres around x weighted bilinearly (percentage-closer filtering, Reeves, Salesin and
// Cook 1987). A shadow edge becomes a ramp one texel wide centred on the edge, so the integral
// of the visibility along a ray that crosses it is right to second order in the texel size,
// where the nearest texel's staircase is right only to first. `bias_texels` widens the depth
// test by that many texel footprints (surfaces need more than points in the medium).
fn visible(l: Light, x: vec3<f32>, bias_texels: f32) -> f32 {
    var face_index = l.first_face;
    // A cube of six faces unless the light is directional or a spot with one face.
    if l.kind != LIGHT_DIRECTIONAL && faces[face_index].kind == FACE_RADIAL {
        let w = x - l.position.xyz;
        let a = abs(w);
        if a.x >= a.y && a.x >= a.z {
            face_index += select(1u, 0u, w.x > 0.0);
        } else if a.y >= a.z {
            face_index += select(3u, 2u, w.y > 0.0);
        } else {
            face_index += select(5u, 4u, w.z > 0.0);
        }
    }
    let f = faces[face_index];
    let clip = f.view_proj * vec4<f32>(x, 1.0);
    let ndc = clip.xyz / clip.w;
    // Outside the face (for a spot's face: outside its cone, where it emits nothing).
    if clip.w <= 0.0 || ndc.x < -1.0 || ndc.x > 1.0 || ndc.y < -1.0 || ndc.y > 1.0 {
        return 1.0;
    }
    var dist: f32;
    var footprint: f32;
    if f.kind != FACE_PLANAR {
        dist = length(x - f.origin.xyz);
        footprint = dist * f.texel_angle;
    } else {
        dist = dot(x - f.origin.xyz, f.forward.xyz);
        footprint = f.texel_angle;
    }
    let threshold = dist - bias_texels * footprint;
    let res = i32(f.resolution);
    // Texel coordinates with texel centres at integers.
    let gx = (ndc.x * 0.5 + 0.5) * f32(res) - 0.5;
    let gy = (0.5 - ndc.y * 0.5) * f32(res) - 0.5;
    let x0 = floor(gx);
    let y0 = floor(gy);
    let fx = gx - x0;
    let fy = gy - y0;
    var lit = array<f32, 4>(0.0, 0.0, 0.0, 0.0);
    for (var c = 0; c < 4; c++) {
        let px = clamp(i32(x0) + (c & 1), 0, res - 1);
        let py = clamp(i32(y0) + (c >> 1), 0, res - 1);
        let stored = textureLoad(distance_maps, vec2<i32>(px, py), i32(face_index), 0).x;
        lit[c] = select(0.0, 1.0, stored >= threshold);
    }
    return mix(mix(lit[0], lit[1], fx), mix(lit[2], lit[3], fx), fy);
}
