// The min/max pyramid of one shadow face's distance map (shadow_maps/pyramid.rs), into a storage
// buffer: level 0 holds for each 2 x 2 block of texels (block (x, y): texels 2x, 2x + 1 by 2y,
// 2y + 1) the least and the largest distance that a filtered shadow lookup (lookups.wgsl's
// `visible`, 2 x 2 texels around the point) at any point of the block may read: the 4 x 4
// texels from 2x - 1 to 2x + 2, clamped to the map as the lookup clamps them (the pyramid's side
// is a power of two, so blocks past a map of another size repeat its edge; walks never reach
// them). Level k + 1 takes the min of the mins and the max of the maxes of its four children.
// So where a ray's distance from the light stays below (above) a block's range, every filtered
// lookup along it inside the block reads 1 (0).
//
// Layout (shadow_maps/pyramid.rs's `offset`, map_walk.wgsl's `pyramid_offset`): the faces one after
// another, each its levels from 0, each level's blocks row by row, a vec2 (min, max) each. Then
// (pyramid.rs's `id_entry`, map_walk.wgsl's `texel_id`) each face's primitive-ID map, copied by
// from_map: per level-0 block, its two rows of two texels' IDs (f32), a vec2 each.

struct PyramidStep {
    resolution: u32,   // texels along a side of the distance map
    side: u32,         // blocks along a side of level 0 (a power of two)
    level: u32,        // the level written
    face: u32,         // the face (layer) written
    faces: u32,        // the faces the buffer holds
    _p0: u32,
    _p1: u32,
    _p2: u32,
}
@group(0) @binding(0) var<uniform> step: PyramidStep;
// The face's layer of the distance maps (from_map).
@group(0) @binding(1) var source: texture_2d<f32>;
@group(0) @binding(2) var<storage, read_write> pyramid: array<vec2<f32>>;
// The face's layer of the primitive-ID maps (from_map).
@group(0) @binding(3) var ids: texture_2d<f32>;

// The first block of a level of a face: levels 0 .. k-1 hold 4 (side² - (side >> k)²) / 3.
fn level_offset(side: u32, face: u32, level: u32) -> u32 {
    let per_face = (4u * side * side - 1u) / 3u;
    let s = side >> level;
    return face * per_face + 4u * (side * side - s * s) / 3u;
}

@compute @workgroup_size(8, 8)
fn from_map(@builtin(global_invocation_id) id: vec3<u32>) {
    let side = step.side;
    if id.x >= side || id.y >= side { return; }
    let res = i32(step.resolution);
    var lo = 3.0e38;
    var hi = -3.0e38;
    let base = 2 * vec2<i32>(id.xy) - 1;
    for (var j = 0; j < 4; j++) {
        for (var i = 0; i < 4; i++) {
            let p = clamp(base + vec2<i32>(i, j), vec2<i32>(0), vec2<i32>(res - 1));
            let d = textureLoad(source, p, 0).x;
            lo = min(lo, d);
            hi = max(hi, d);
        }
    }
    pyramid[level_offset(side, step.face, 0u) + id.y * side + id.x] = vec2<f32>(lo, hi);
    // The block's 2 x 2 primitive IDs (clamped to the map like the distances), after every
    // face's levels.
    // After every face's levels (face `faces` at level 0 is where they end), two entries a
    // level-0 block per face.
    let id_base = level_offset(side, step.faces, 0u) + step.face * 2u * side * side;
    let block = id.y * side + id.x;
    for (var j = 0; j < 2; j++) {
        let y = min(2 * i32(id.y) + j, res - 1);
        let x0 = min(2 * i32(id.x), res - 1);
        let x1 = min(2 * i32(id.x) + 1, res - 1);
        pyramid[id_base + 2u * block + u32(j)] =
            vec2<f32>(textureLoad(ids, vec2<i32>(x0, y), 0).x, textureLoad(ids, vec2<i32>(x1, y), 0).x);
    }
}

@compute @workgroup_size(8, 8)
fn reduce(@builtin(global_invocation_id) id: vec3<u32>) {
    let s = step.side >> step.level;
    if id.x >= s || id.y >= s { return; }
    let finer = level_offset(step.side, step.face, step.level - 1u);
    var lo = 3.0e38;
    var hi = -3.0e38;
    for (var c = 0u; c < 4u; c++) {
        let p = 2u * id.xy + vec2<u32>(c & 1u, c >> 1u);
        let r = pyramid[finer + p.y * 2u * s + p.x];
        lo = min(lo, r.x);
        hi = max(hi, r.y);
    }
    pyramid[level_offset(step.side, step.face, step.level) + id.y * s + id.x] = vec2<f32>(lo, hi);
}
