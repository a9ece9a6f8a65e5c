// The min/max pyramid of one shadow face's distance map (shadow_pyramid.rs): mip level 0 holds
// for each 2 x 2 block of texels (block (x, y): texels 2x, 2x + 1 by 2y, 2y + 1) the least and
// the largest distance that a filtered shadow lookup (lookups.wgsl's `visible`, 2 x 2 texels
// around the point) at any point of the block may read: the 4 x 4 texels from 2x - 1 to 2x + 2,
// clamped to the map as the lookup clamps them (the pyramid's side is a power of two, so blocks
// past a map of another size repeat its edge; walks never reach them). Level k + 1 takes the min of the mins and the max of the maxes of its four
// children. So where a ray's distance from the light stays below (above) a block's range, every
// filtered lookup along it inside the block reads 1 (0).

struct PyramidStep {
    resolution: u32,   // texels along a side of the distance map
    _p0: u32,
    _p1: u32,
    _p2: u32,
}
@group(0) @binding(0) var<uniform> step: PyramidStep;
// The face's layer of the distance maps (from_map) or the finer level (reduce).
@group(0) @binding(1) var source: texture_2d<f32>;
@group(0) @binding(2) var coarser: texture_storage_2d<rg32float, write>;

@compute @workgroup_size(8, 8)
fn from_map(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(coarser);
    if id.x >= size.x || id.y >= size.y { return; }
    let res = i32(step.resolution);
    var lo = 3.0e38;
    var hi = -3.0e38;
    let base = 2 * vec2<i32>(id.xy) - 1;
    for (var j = 0; j < 4; j++) {
        for (var i = 0; i < 4; i++) {
            let p = base + vec2<i32>(i, j);
            let d = textureLoad(source, clamp(p, vec2<i32>(0), vec2<i32>(res - 1)), 0).x;
            lo = min(lo, d);
            hi = max(hi, d);
        }
    }
    textureStore(coarser, id.xy, vec4<f32>(lo, hi, 0.0, 0.0));
}

@compute @workgroup_size(8, 8)
fn reduce(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(coarser);
    if id.x >= size.x || id.y >= size.y { return; }
    // Both entry points bind the same three resources.
    _ = step.resolution;
    var lo = 3.0e38;
    var hi = -3.0e38;
    for (var c = 0u; c < 4u; c++) {
        let r = textureLoad(source, 2u * id.xy + vec2<u32>(c & 1u, c >> 1u), 0).xy;
        lo = min(lo, r.x);
        hi = max(hi, r.y);
    }
    textureStore(coarser, id.xy, vec4<f32>(lo, hi, 0.0, 0.0));
}
