// The light beams' fragment passes (beams/fragment.rs), for devices without storage buffers
// (WebGL2): what the compute passes read from storage buffers, read from textures of u32
// texels instead (bit for bit: the records' bytes as uploaded, four words a texel, DATA_WIDTH
// texels a row). The lights and shadow faces are uniform arrays (beams/fragment.rs rewrites
// their declarations), indexed as before. Concatenated after the module it serves.

@group(1) @binding(0) var<uniform> data_lengths: vec4<u32>;   // BVH nodes, occluders
@group(1) @binding(1) var map_texels_data: texture_2d<u32>;

const DATA_WIDTH: u32 = 1024u;

fn data_at(i: u32) -> vec2<i32> {
    return vec2<i32>(i32(i % DATA_WIDTH), i32(i / DATA_WIDTH));
}

// map_texels[i] of the compute passes.
fn map_texels_at(i: u32) -> vec4<f32> {
    return bitcast<vec4<f32>>(textureLoad(map_texels_data, data_at(i), 0));
}
