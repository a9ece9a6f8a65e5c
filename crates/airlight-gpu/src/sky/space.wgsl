// From space (ours), shared by the compute passes (sky/storage.wgsl) and the fragment passes
// (sky/textures.wgsl): the nodes, the test of a cell and a pixel's interpolation. Each of those
// files defines the nodes' storage:
//   space_ls(i, j) -> vec4<f32>    (ln S, the ray's kind) of node (i, j)
//   space_tau(i, j) -> vec3<f32>   τ
//   space_tb(i, j) -> vec3<f32>    e^{-τ} B, what the ray ends on as it arrives
//   space_cell(i, j) -> u32        how cell (i, j) is read (CELL_EXACT, _BILINEAR, _CUBIC)
// Concatenated after sky/sky.wgsl and sky/view_table.wgsl.
//
// The nodes on the pixels (the first design; SkySettings::space_cell): the sampling spheres
// integrated at a grid of nodes, every space_cell-th
// pixel in each direction (node (i, j) at the centre of pixel (i c, j c), the last row and
// column past the image's edge), and each pixel interpolated bilinearly between its cell's four
// nodes where that is accurate, else integrated itself. Seen from space the planet's image is
// smooth but along two curves, the limb (a ring of air a few pixels wide around the disc) and
// the terminator, so most cells interpolate and a frame costs about 1 / c² of the per-pixel
// one plus the cells along those curves (c = 4: at 720x480 11 % of the pixels integrate; c = 8
// left more cells along the curves integrating and was slower).
//
// When a cell interpolates: bilinear interpolation reproduces 1, x, y and xy exactly, so its
// error inside a cell of h pixels is about (h² / 8)(|f_xx| + |f_yy|), and h² f_xx is the nodes'
// second difference D_xx = f(i-1) - 2 f(i) + f(i+1). What is interpolated is ln S, the log of
// the in-scattered radiance (past the terminator S falls off nearly exponentially, which ln S
// follows with a line: interpolating S itself left 16 % of the pixels integrating, ln S 11 %),
// and the optical depth τ; the pixel is L = S + e^{-τ} B with B what the ray ends on, so errors
// δ ln S, δτ make an error S δ ln S + e^{-τ} B δτ in L. A cell interpolates when its four
// nodes' rays are of one kind, through the air only or to the ground (a cell that the ring or
// the disc's edge crosses never does), and at each of its four corners, per channel,
//   (S (|D_xx ln S| + |D_yy ln S|) + e^{-τ} B (|D_xx τ| + |D_yy τ|)) / 8 <= SPACE_TOLERANCE (L + L_0),
// L_0 = SPACE_FLOOR E / π, a radiance under which an error does not count (see there).
// SPACE_TOLERANCE 4e-3: at 720x480 the image's error against the reference went from 5.8e-4
// (per pixel, relative RMSE) to 7.1e-4, energy-weighted from 4.9e-5 to 1.9e-4; 1e-2 saved 2 %
// of the pixels more for 9.7e-4 / 3.2e-4. A pixel whose own ray is of another kind than its
// nodes' (a sliver of the ring between them) integrates itself. Never interpolated: what the
// ray ends on (the sun's disc, the lit ground: background(), per pixel). Rays that miss the air
// are not integrated at all.
const SPACE_TOLERANCE: f32 = 4e-3;

// A radiance under which an error does not count (per channel, a fraction of a white Lambertian
// ground under the sun, E / π): deep on the night side ln S falls by tens between nodes while S
// is some 1e-20 of the lit disc's, which a relative test alone sends to integrate (at 1280x720
// with the table of rays 4.5 % of the pixels integrated without the floor, 4.3 % with it: what
// is left is the twilight band, where S is not negligible). 1e-5 E / π is some 1e-4 of the lit
// disc's radiance (albedo 0.1-0.3, the sun's transmittance), well under what the metrics count
// (airlight_core::metrics::NEGLIGIBLE, 1e-3 of the image's 99th percentile).
const SPACE_FLOOR: f32 = 1e-5;

// The table of rays from space (ours; SkySettings::space_table). The nodes above sit on the
// pixels, so the ring of air around the disc, a few pixels wide, falls between them and every
// pixel near the limb integrates. A ray from a camera outside the air is fixed, about the
// camera's nadir, by its angle θ from the nadir and its azimuth ψ from the sun's side (the
// planet and the air are symmetric about the plane of the nadir and the sun: ψ in [0, π]); and
// θ by the ray's impact parameter p = r sin θ (r: the camera's distance from the centre). The
// table's nodes are rays at (ψ_i, p_j), in two halves of space_rows rows, as the view table's:
//   the disc (rays to the ground, p < R):   p = R sin α, α = (π/2) A_EDGE w, w = j / (rows - 1),
//     uniform near the disc's centre (p ≈ R α) and, near its edge, in u = R cos α =
//     sqrt(R² - p²), in which the ray's length through the air, sqrt(H² + u²) - u (H² = R_top²
//     - R²), is smooth where in p it has a square root's infinite slope at the edge;
//   the ring (rays through the air only):  p - R = (R_top - R) (a + (b - a) v)², v = j' / (rows - 1),
//     dense near the ground where the air is dense (as the view table's rows at the horizon).
// The table hangs on the camera's position and the sun, not on where the camera looks nor on
// the image's size: its cost is the same at any resolution. A pixel reads its half (its own ray
// says which), interpolates ln S and τ bilinearly between its cell's four nodes where the cell
// agrees (the same test as above, on the table's second differences), or bicubically where only
// the third differences agree (below), else integrates itself;
// so does a pixel whose ray falls outside the rows (the last 50 km of u at the disc's edge, the
// first 100 m and the last 600 m of the ring: slivers under a pixel wide).
const A_EDGE: f32 = 0.995;       // the disc's last row, u = R cos(π/2 A_EDGE) ≈ 50 km
const RING_LOW: f32 = 0.0408;    // sqrt(100 m / 60 km), of the Earth's air; a fraction of any
const RING_HIGH: f32 = 0.995;    // sqrt(1 - 600 m / 60 km)

fn space_tabled() -> bool {
    return sky.space_azimuths > 0u;
}

fn space_node_count() -> vec2<u32> {
    if space_tabled() { return vec2<u32>(sky.space_azimuths, 2u * sky.space_rows); }
    return vec2<u32>((sky.width - 1u) / sky.space_cell + 2u, (sky.height - 1u) / sky.space_cell + 2u);
}

// The ray of node (i, j): of the table (j < rows on the disc, then the ring), or of the pixels.
fn space_node_ray(i: u32, j: u32) -> SkyRay {
    if !space_tabled() {
        return ray_toward(direction_at(vec2<f32>(vec2<u32>(i, j) * sky.space_cell) + 0.5));
    }
    let f = view_frame();
    let rows = sky.space_rows;
    let disc = j < rows;
    let w = f32(select(j - rows, j, disc)) / f32(rows - 1u);
    var p: f32;
    if disc {
        p = sky.bottom * sin(0.5 * PI * A_EDGE * w);
    } else {
        let x = RING_LOW + (RING_HIGH - RING_LOW) * w;
        p = sky.bottom + (sky.top - sky.bottom) * x * x;
    }
    let r = length(sky.cam_p.xyz);
    let sin_t = p / r;
    let cos_t = sqrt(max(1.0 - sin_t * sin_t, 0.0));
    let psi = PI * f32(i) / f32(sky.space_azimuths - 1u);
    return ray_toward(-cos_t * f.up + sin_t * (cos(psi) * f.east + sin(psi) * f.north));
}

// Where a ray of the camera falls in the table: (i, j) in nodes, fractional, j counted from its
// half's first row; or a negative j where it falls outside the half's rows.
fn space_table_at(ray: SkyRay) -> vec2<f32> {
    let f = view_frame();
    let psi = abs(atan2(dot(ray.d, f.north), dot(ray.d, f.east)));
    let fx = psi / PI * f32(sky.space_azimuths - 1u);
    // u² = (r μ)² - ρ_c² = R² - p², exact enough in f32 where p² - R² alone is not.
    let u2 = ray.rmu * ray.rmu - sky.cam_p.w;
    var w: f32;
    if ray.ground {
        let u = sqrt(max(u2, 0.0));
        let p = sqrt(max(sky.bottom * sky.bottom - u2, 0.0));
        w = atan2(p, u) / (0.5 * PI * A_EDGE);
    } else {
        let p = sqrt(max(sky.bottom * sky.bottom - u2, 0.0));
        let x = sqrt(max(-u2 / (p + sky.bottom), 0.0) / (sky.top - sky.bottom));
        w = (x - RING_LOW) / (RING_HIGH - RING_LOW);
    }
    let fy = w * f32(sky.space_rows - 1u);
    if w < 0.0 || w > 1.0 { return vec2<f32>(fx, -1.0); }
    return vec2<f32>(fx, fy);
}

// Node (i, j), clamped to the grid.
fn space_clamped(i: u32, j: u32) -> vec2<u32> {
    let n = space_node_count();
    return vec2<u32>(min(i, n.x - 1u), min(j, n.y - 1u));
}

// How cell (i, j), between nodes (i, j) and (i + 1, j + 1), is read: 0 its pixels integrate,
// 1 bilinearly between its four nodes, 2 (the table of rays only) bicubically between the 4 x 4
// around it.
const CELL_EXACT: u32 = 0u;
const CELL_BILINEAR: u32 = 1u;
const CELL_CUBIC: u32 = 2u;

fn space_cell_kind(ci: u32, cj: u32) -> u32 {
    if space_bilinear_fits(ci, cj) { return CELL_BILINEAR; }
    if space_tabled() && space_cubic_fits(ci, cj) { return CELL_CUBIC; }
    return CELL_EXACT;
}

// The tolerance of both tiers' tests. A dragged sun's frame (sky.space_dragged;
// SkyRenderer::set_sun) is drawn while the sun moves and replaced by the full table's with the
// first still frame; its tests allow SPACE_DRAG_SLACK times more, so that fewer of its pixels
// integrate their own spheres (the night side's limb, the twilight band's sharpest rows).
fn space_tolerance() -> f32 {
    return select(1.0, SPACE_DRAG_SLACK, sky.space_dragged != 0u) * SPACE_TOLERANCE;
}

const SPACE_DRAG_SLACK: f32 = 4.0;

// The bilinear test (above) at the cell's four corners.
fn space_bilinear_fits(ci: u32, cj: u32) -> bool {
    let n = space_node_count();
    // The rows of the cell's half (the table: a cell across the halves' seam is never read).
    var lo = 0u;
    var hi = n.y - 1u;
    if space_tabled() {
        lo = select(0u, sky.space_rows, cj >= sky.space_rows);
        hi = lo + sky.space_rows - 1u;
    }
    let kind = space_ls(ci, cj).w;
    let floor = SPACE_FLOOR / PI * sky.sun_irradiance.xyz;
    var fits = kind != 0.0 && cj + 1u <= hi;
    for (var c = 0u; c < 4u; c++) {
        let k = space_clamped(ci + (c & 1u), min(cj + (c >> 1u), hi));
        // Neighbours clamped at the grid's edge (a one-sided difference there: stricter).
        let l = space_clamped(max(k.x, 1u) - 1u, k.y);
        let r = space_clamped(k.x + 1u, k.y);
        let u = space_clamped(k.x, max(k.y, lo + 1u) - 1u);
        let d = space_clamped(k.x, min(k.y + 1u, hi));
        let s = space_ls(k.x, k.y);
        let t = space_tau(k.x, k.y);
        let lit = exp(s.xyz);
        let ds = abs(space_ls(l.x, l.y).xyz + space_ls(r.x, r.y).xyz - 2.0 * s.xyz)
            + abs(space_ls(u.x, u.y).xyz + space_ls(d.x, d.y).xyz - 2.0 * s.xyz);
        let dt = abs(space_tau(l.x, l.y) + space_tau(r.x, r.y) - 2.0 * t)
            + abs(space_tau(u.x, u.y) + space_tau(d.x, d.y) - 2.0 * t);
        let tb = space_tb(k.x, k.y);
        fits = fits && s.w == kind && all(lit * ds + tb * dt <= 8.0 * space_tolerance() * (lit + tb + floor));
    }
    return fits;
}

// The bicubic tier (ours), for the twilight band beyond the terminator: there the Earth's shadow
// climbs through the air, h ≈ R γ² / 2 at an angle γ past the terminator, and ln S ≈ -h / H
// bends by about R / H per radian² (800 for the air's 8 km, 5 300 for the haze's 1.2 km), some
// 0.1-0.8 a row of the table where the bilinear test allows 0.03; but it is nearly a quadratic,
// and Catmull-Rom's cubic (Catmull and Rom 1974) reproduces quadratics exactly. Its error on a
// cubic f of third difference D₃ = f(2) - 3 f(1) + 3 f(0) - f(-1) is t (1 - t) (1 - 2t) D₃ / 6,
// at most 0.0962 D₃ / 6 = D₃ / 62.4 (at t = (3 - √3) / 6). A cell reads bicubically when, at each
// of its four corners and per channel,
//   (S (E_x ln S + E_y ln S) + e^{-τ} B (E_x τ + E_y τ)) / 16 <= SPACE_TOLERANCE (L + L_0),
// E_x the largest |D₃| along the stencil's four rows, E_y along its four columns: four times the
// cubic's bound, for ln S is not a cubic (with 62, at 160x160 against every pixel's spheres the
// largest pixel's error rose to 1.7e-2 from the bilinear tier's 9.5e-3 and the RMSE from 3.9e-4
// to 8.2e-4; with 16, 9.5e-3 and 5.3e-4; at 1280x720 on earth-from-space with a 128 x 128 table
// 1.9 % of the pixels integrate, 1.2 % with 62, 4.3 % without the tier). Its stencil
// reaches a node beyond the cell on each side, through the table's symmetries: the azimuths
// mirror at 0 and π (ψ and -ψ are the same ray), the disc's row -1 is its row 1 at the mirrored
// azimuth π - ψ (through the nadir), and elsewhere rows stop at their half's ends (clamped: a
// one-sided stencil there, which a linear f already fails: stricter).

// Node (a, b) in 0..4 of cell (ci, cj)'s stencil: the node at (ci - 1 + a, cj - 1 + b).
fn space_stencil(ci: u32, cj: u32, a: u32, b: u32) -> vec2<u32> {
    let last = i32(sky.space_azimuths) - 1;
    let rows = i32(sky.space_rows);
    let lo = select(0, rows, i32(cj) >= rows);
    var i = i32(ci) - 1 + i32(a);
    var j = i32(cj) - 1 + i32(b);
    if j < lo {
        if lo == 0 { j = -j; i = last - i; } else { j = lo; }
    }
    j = min(j, lo + rows - 1);
    if i < 0 { i = -i; }
    if i > last { i = 2 * last - i; }
    return vec2<u32>(u32(i), u32(j));
}

fn space_cubic_fits(ci: u32, cj: u32) -> bool {
    let kind = space_ls(ci, cj).w;
    if kind == 0.0 { return false; }
    var ex = vec3<f32>(0.0);     // E_x ln S, then E_y
    var ey = vec3<f32>(0.0);
    var tx = vec3<f32>(0.0);     // the same of τ
    var ty = vec3<f32>(0.0);
    for (var r = 0u; r < 4u; r++) {
        var row: array<vec4<f32>, 4>;
        var col: array<vec4<f32>, 4>;
        var row_t: array<vec3<f32>, 4>;
        var col_t: array<vec3<f32>, 4>;
        for (var q = 0u; q < 4u; q++) {
            let a = space_stencil(ci, cj, q, r);
            let b = space_stencil(ci, cj, r, q);
            row[q] = space_ls(a.x, a.y);
            col[q] = space_ls(b.x, b.y);
            row_t[q] = space_tau(a.x, a.y);
            col_t[q] = space_tau(b.x, b.y);
            if row[q].w != kind || col[q].w != kind { return false; }
        }
        ex = max(ex, abs(row[3].xyz - 3.0 * row[2].xyz + 3.0 * row[1].xyz - row[0].xyz));
        ey = max(ey, abs(col[3].xyz - 3.0 * col[2].xyz + 3.0 * col[1].xyz - col[0].xyz));
        tx = max(tx, abs(row_t[3] - 3.0 * row_t[2] + 3.0 * row_t[1] - row_t[0]));
        ty = max(ty, abs(col_t[3] - 3.0 * col_t[2] + 3.0 * col_t[1] - col_t[0]));
    }
    let floor = SPACE_FLOOR / PI * sky.sun_irradiance.xyz;
    var fits = true;
    for (var c = 0u; c < 4u; c++) {
        let k = space_stencil(ci, cj, 1u + (c & 1u), 1u + (c >> 1u));
        let lit = exp(space_ls(k.x, k.y).xyz);
        let tb = space_tb(k.x, k.y);
        fits = fits && all(lit * (ex + ey) + tb * (tx + ty) <= 16.0 * space_tolerance() * (lit + tb + floor));
    }
    return fits;
}

// Catmull-Rom's weights at t in [0, 1] for the nodes -1, 0, 1, 2.
fn catmull_rom(t: f32) -> vec4<f32> {
    let t2 = t * t;
    let t3 = t2 * t;
    return 0.5 * vec4<f32>(2.0 * t2 - t - t3, 2.0 - 5.0 * t2 + 3.0 * t3, t + 4.0 * t2 - 3.0 * t3, t3 - t2);
}

// ln S and τ at f in cell (ci, cj), bicubically.
fn space_bicubic(ci: u32, cj: u32, f: vec2<f32>) -> array<vec3<f32>, 2> {
    let wx = catmull_rom(f.x);
    let wy = catmull_rom(f.y);
    var ls = vec3<f32>(0.0);
    var tau = vec3<f32>(0.0);
    for (var b = 0u; b < 4u; b++) {
        for (var a = 0u; a < 4u; a++) {
            let k = space_stencil(ci, cj, a, b);
            let w = wx[a] * wy[b];
            ls += w * space_ls(k.x, k.y).xyz;
            tau += w * space_tau(k.x, k.y);
        }
    }
    return array<vec3<f32>, 2>(ls, tau);
}

// Where a pixel falls among the nodes: its cell g, where in it f, and whether its ray falls
// inside its half's rows (the table of rays) or always (the pixels' grid).
struct SpaceCell {
    g: vec2<u32>,
    f: vec2<f32>,
    inside: bool,
}

fn space_cell_of(pixel: vec2<u32>, ray: SkyRay, kind: u32) -> SpaceCell {
    // The pixel's cell and where in it: in the table by its ray, else by its position.
    let c = max(sky.space_cell, 1u);
    if !space_tabled() {
        return SpaceCell(pixel / c, vec2<f32>(pixel % c) / f32(c), true);
    }
    let n = space_node_count();
    let at = space_table_at(ray);
    let cell = min(vec2<u32>(max(at, vec2<f32>(0.0))), vec2<u32>(n.x - 2u, sky.space_rows - 2u));
    return SpaceCell(cell + vec2<u32>(0u, select(0u, sky.space_rows, kind == 1u)), at - vec2<f32>(cell), at.y >= 0.0);
}

// A pixel's radiance from its cell's bicubic patch (CELL_CUBIC cells).
fn space_cubic_radiance(pixel: vec2<u32>, ray: SkyRay, kind: u32) -> vec3<f32> {
    let c = space_cell_of(pixel, ray, kind);
    let v = space_bicubic(c.g.x, c.g.y, c.f);
    return exp(v[0]) + exp(-v[1]) * background(ray);
}

// A pixel's radiance from its cell's nodes (w = 1) where the cell interpolates and the pixel's
// ray is of its nodes' kind (and in the table, inside its half's rows); else w = 0, and the
// pixel integrates its own spheres. A bicubic cell's pixel: its radiance here when `inline_cubic`
// (the fragment passes), else w = 2 and it is left to space_cubic_radiance (the compute passes
// list such pixels for a pass of their own, as the integrating ones).
fn space_interpolated(pixel: vec2<u32>, ray: SkyRay, kind: u32, inline_cubic: bool) -> vec4<f32> {
    let c = space_cell_of(pixel, ray, kind);
    let g = c.g;
    let f = c.f;
    let s00 = space_ls(g.x, g.y);
    let how = space_cell(g.x, g.y);
    if !c.inside || how == CELL_EXACT || s00.w != f32(kind) { return vec4<f32>(0.0); }
    if how == CELL_CUBIC {
        if !inline_cubic { return vec4<f32>(0.0, 0.0, 0.0, 2.0); }
        return vec4<f32>(space_cubic_radiance(pixel, ray, kind), 1.0);
    }
    let s10 = space_ls(g.x + 1u, g.y).xyz;
    let s01 = space_ls(g.x, g.y + 1u).xyz;
    let s11 = space_ls(g.x + 1u, g.y + 1u).xyz;
    let s = exp(mix(mix(s00.xyz, s10, f.x), mix(s01, s11, f.x), f.y));
    let tau = mix(mix(space_tau(g.x, g.y), space_tau(g.x + 1u, g.y), f.x),
        mix(space_tau(g.x, g.y + 1u), space_tau(g.x + 1u, g.y + 1u), f.x), f.y);
    return vec4<f32>(s + exp(-tau) * background(ray), 1.0);
}
