// The display pass (display.rs): the renderer's HDR image (a storage buffer of vec4 per pixel) on
// the window, exposed, tone mapped like the PNG copies (Narkowicz's ACES fit) and encoded as
// sRGB; with the A/B split, the CPU reference's image on the right of `split`. `fs_texture`
// shows an image texture instead (the fragment passes of devices without storage buffers,
// WebGL2), without the A/B split; display.rs binds one or the other.

struct Display {
    size: vec2<u32>,        // image size (pixels)
    stride: u32,            // pixels from one row to the next
    srgb_target: u32,       // 1: the target encodes sRGB itself
    view: vec4<f32>,        // the image's place in the window: x0, y0, width, height (pixels)
    exposure: f32,          // 2^stops
    split: f32,             // A/B: window x (pixels) right of which the reference shows; < 0 off
    has_reference: u32,
    difference: u32,        // 1: show |A - B| / B as a heat map instead
}

@group(0) @binding(0) var<uniform> display: Display;
@group(0) @binding(1) var<storage, read> image: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> reference: array<vec4<f32>>;
@group(0) @binding(3) var image_texture: texture_2d<f32>;

fn aces(x: vec3<f32>) -> vec3<f32> {
    let v = max(x, vec3<f32>(0.0));
    return clamp(v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn srgb(c: vec3<f32>) -> vec3<f32> {
    return select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
}

// The image's pixel under window position `clip` (None outside the image: x = size.x).
fn image_pixel(clip: vec2<f32>) -> vec2<u32> {
    let p = (clip - display.view.xy) / display.view.zw;
    if p.x < 0.0 || p.y < 0.0 || p.x >= 1.0 || p.y >= 1.0 {
        return display.size;
    }
    return min(vec2<u32>(p * vec2<f32>(display.size)), display.size - 1u);
}

const OUTSIDE: vec4<f32> = vec4<f32>(0.05, 0.05, 0.06, 1.0);

// Exposed, tone mapped and encoded for the target.
fn shown(c: vec3<f32>) -> vec4<f32> {
    var out = aces(c * display.exposure);
    if display.srgb_target == 0u { out = srgb(out); }
    return vec4<f32>(out, 1.0);
}

@fragment
fn fs_texture(v: FullScreen) -> @location(0) vec4<f32> {
    let q = image_pixel(v.clip.xy);
    if q.x >= display.size.x { return OUTSIDE; }
    return shown(textureLoad(image_texture, vec2<i32>(q), 0).xyz);
}

@fragment
fn fs(v: FullScreen) -> @location(0) vec4<f32> {
    let q = image_pixel(v.clip.xy);
    if q.x >= display.size.x { return OUTSIDE; }
    let px = q.x;
    let py = q.y;
    let a = image[py * display.stride + px].xyz;
    var c = a;
    if display.has_reference != 0u {
        let b = reference[py * display.size.x + px].xyz;
        if display.difference != 0u {
            // The compare command's heat map: black below 1e-4, red at 1e-2, yellow at 1.
            let e = max(max(abs(a.x - b.x), abs(a.y - b.y)), abs(a.z - b.z)) / max(max(b.x, max(b.y, b.z)), 1e-30);
            let l = (log(max(e, 1e-4)) / log(10.0) + 4.0) / 4.0;
            let heat = vec3<f32>(clamp(2.0 * l, 0.0, 1.0), clamp(2.0 * l - 1.0, 0.0, 1.0), 0.0);
            return vec4<f32>(select(srgb(heat), heat, display.srgb_target != 0u), 1.0);
        }
        if display.split >= 0.0 && v.clip.x >= display.split {
            c = b;
        }
    }
    var out = aces(c * display.exposure);
    if display.split >= 0.0 && display.has_reference != 0u && abs(v.clip.x - display.split) < 1.0 {
        out = vec3<f32>(1.0);
    }
    if display.srgb_target == 0u { out = srgb(out); }
    return vec4<f32>(out, 1.0);
}
