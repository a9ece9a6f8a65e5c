// The shadow-ray hierarchy and its primitives from u32 textures (beams/fragment_data.wgsl):
// bvh_nodes[i] and occluders[i] of the compute passes, with their lengths. Concatenated after
// occluders.wgsl and beams/fragment_data.wgsl.

@group(1) @binding(2) var bvh_data: texture_2d<u32>;
@group(1) @binding(3) var occluder_data: texture_2d<u32>;

fn bvh_len() -> u32 {
    return data_lengths.x;
}

fn occluder_len() -> u32 {
    return data_lengths.y;
}

// BvhNode: lo, entry | hi, exit | primitive, 3 pads (three texels).
fn bvh_node(i: u32) -> BvhNode {
    let a = textureLoad(bvh_data, data_at(3u * i), 0);
    let b = textureLoad(bvh_data, data_at(3u * i + 1u), 0);
    let c = textureLoad(bvh_data, data_at(3u * i + 2u), 0);
    return BvhNode(bitcast<vec3<f32>>(a.xyz), a.w, bitcast<vec3<f32>>(b.xyz), b.w, c.x, c.y, c.z, c.w);
}

// Occluder: kind, 3 pads | a | e1 | e2 (four texels).
fn occluder(i: u32) -> Occluder {
    let k = textureLoad(occluder_data, data_at(4u * i), 0);
    let a = textureLoad(occluder_data, data_at(4u * i + 1u), 0);
    let e1 = textureLoad(occluder_data, data_at(4u * i + 2u), 0);
    let e2 = textureLoad(occluder_data, data_at(4u * i + 3u), 0);
    return Occluder(k.x, k.y, k.z, k.w, bitcast<vec4<f32>>(a), bitcast<vec4<f32>>(e1), bitcast<vec4<f32>>(e2));
}
