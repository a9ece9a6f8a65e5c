//! The scene as the GPU reads it: a triangle list with per-vertex shading data, the lights as
//! records, the light maps as one texel buffer, and the extent that sizes tables and shadow maps.
//!
//! Uses: `shader`; used by: `crate`, `beams::camera_pass`, `beams::fragment`, `beams::resources`,
//! `budget`, `shadow_maps`.

use crate::shader::{LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT};
use airlight_core::geometry::Shape;
use airlight_core::light::Light;
use airlight_core::scene::{ObjectShape, Scene};
use glam::DVec3;

pub(crate) mod light_faces;
pub mod occluders;

/// One vertex of the triangle list (every triangle has its own three vertices): position (m),
/// the triangle's geometric normal, the object's albedo and emission, whether it is one-sided
/// (quads), and for spheres the true sphere (centre, radius; radius 0 otherwise): spheres are
/// drawn as a circumscribing polyhedron whose fragments intersect the true sphere exactly, so
/// silhouettes, normals and shadows are the sphere's, not the facets'.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub one_sided: f32,
    pub normal: [f32; 3],
    /// Index of the primitive in `Scene::primitives` (shadow rays skip their own).
    pub primitive: u32,
    pub albedo: [f32; 3],
    pub _pad1: f32,
    pub emission: [f32; 3],
    pub _pad2: f32,
    pub sphere: [f32; 4],
}

/// A light as the shaders read it (see `common.wgsl`'s `Light`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuLight {
    /// `shader::LIGHT_POINT`, `LIGHT_SPOT` or `LIGHT_DIRECTIONAL`.
    pub kind: u32,
    /// First layer of its shadow faces (6 for point and spot, 1 for directional).
    pub first_face: u32,
    /// Light map: first texel in the texel buffer, or -1 for none.
    pub map_offset: i32,
    /// Light map: first entry of its min/max pyramid ([`min_max_pyramid`]) in the texel buffer.
    pub map_pyramid: u32,
    pub map_size: [u32; 2],
    /// Spot: cone and edge half angles (rad).
    pub cone: f32,
    pub edge: f32,
    /// Position (m) of a point or spot light; in w, 1 where the objects do not shadow the light
    /// (`Light::casts_shadows` false), else 0.
    pub position: [f32; 4],
    /// Spot axis, or the directional light's direction of travel.
    pub forward: [f32; 4],
    pub right: [f32; 4],
    pub up: [f32; 4],
    /// Intensity (W/sr) or irradiance (W/m²).
    pub power: [f32; 4],
    /// Directional light map: centre (m) and, in w, unused.
    pub map_center: [f32; 4],
    /// Directional light map: width and height (m).
    pub map_extent: [f32; 4],
}

/// The min/max pyramid of a `w` x `h` light map (ours): level k = 1, 2, ... holds, for each
/// block of 2^k x 2^k texels (clipped at the map's right and bottom edges), the per-channel
/// minimum and then the maximum (two entries a block), row-major, ceil(w / 2^k) x ceil(h / 2^k)
/// blocks, the levels one after another down to 1 x 1. The lit-interval kernel reads it to
/// find where the map is uniform along a ray (`map_range` in intervals.wgsl): there one table
/// difference is exact, and no sub-pieces are spent.
pub fn min_max_pyramid(w: usize, h: usize, texels: &[[f32; 4]]) -> Vec<[f32; 4]> {
    let mut out = Vec::new();
    // The level below, as (min, max) per block: level 0 is the texels themselves.
    let mut below: Vec<([f32; 4], [f32; 4])> = texels[..w * h].iter().map(|t| (*t, *t)).collect();
    let (mut bw, mut bh) = (w, h);
    while bw > 1 || bh > 1 {
        let (nw, nh) = (bw.div_ceil(2), bh.div_ceil(2));
        let mut level = Vec::with_capacity(nw * nh);
        for y in 0..nh {
            for x in 0..nw {
                let (mut lo, mut hi) = ([f32::INFINITY; 4], [f32::NEG_INFINITY; 4]);
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = (2 * x + dx, 2 * y + dy);
                    if sx < bw && sy < bh {
                        let (l, m) = below[sy * bw + sx];
                        for c in 0..4 {
                            lo[c] = lo[c].min(l[c]);
                            hi[c] = hi[c].max(m[c]);
                        }
                    }
                }
                level.push((lo, hi));
            }
        }
        out.extend(level.iter().flat_map(|(l, m)| [*l, *m]));
        (below, bw, bh) = (level, nw, nh);
    }
    out
}

/// The entries [`min_max_pyramid`] makes for a `w` x `h` map.
pub fn pyramid_len(w: usize, h: usize) -> usize {
    let (mut bw, mut bh, mut n) = (w, h, 0);
    while bw > 1 || bh > 1 {
        (bw, bh) = (bw.div_ceil(2), bh.div_ceil(2));
        n += 2 * bw * bh;
    }
    n
}

/// Triangles of a UV sphere of `rings` x `2 rings` quads whose vertices lie on the sphere of
/// `radius` (pass a radius enlarged by [`circumscribe`] to enclose the true sphere).
fn sphere_triangles(center: DVec3, radius: f64, rings: usize) -> Vec<[DVec3; 3]> {
    let segs = 2 * rings;
    let p = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / rings as f64;
        let ph = 2.0 * std::f64::consts::PI * j as f64 / segs as f64;
        center + radius * DVec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
    };
    let mut out = Vec::new();
    for i in 0..rings {
        for j in 0..segs {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            // At the poles one of the two triangles of a quad collapses (a = d at the top,
            // b = c at the bottom).
            if i + 1 < rings {
                out.push([a, c, b]);
            }
            if i > 0 {
                out.push([a, d, c]);
            }
        }
    }
    out
}

/// The radius whose `rings`-ring UV sphere encloses the sphere of radius `r`: every facet of a
/// UV sphere lies within `cos(π / rings)^2` of its vertex radius (the angular half-extent of a
/// facet is at most π/rings along each of two axes).
fn circumscribe(r: f64, rings: usize) -> f64 {
    r / (std::f64::consts::PI / rings as f64).cos().powi(2)
}

/// The GPU form of a scene.
pub struct GpuScene {
    pub vertices: Vec<Vertex>,
    pub lights: Vec<GpuLight>,
    /// Linear RGB texels of every light map, each map row-major from the top.
    pub map_texels: Vec<[f32; 4]>,
    /// A box (m) holding the lights, the objects and the medium's bounds (not the camera).
    pub extent_min: DVec3,
    pub extent_max: DVec3,
}

/// The rings of the triangulated sphere the raster passes draw for a sphere primitive.
const SPHERE_RINGS: usize = 24;

impl GpuScene {
    /// At most how many raster vertices and light-map texels [`GpuScene::new`] makes of
    /// `scene`, counted without building them (degenerate triangles are dropped when built):
    /// what `budget::check` holds against the device's limits.
    pub fn sizes(scene: &Scene) -> (u64, u64) {
        let sphere = (2 * SPHERE_RINGS * 2 * SPHERE_RINGS) as u64; // two a quad of the lattice
        let triangles: u64 = scene
            .objects
            .iter()
            .map(|o| match &o.shape {
                ObjectShape::Sphere { .. } => sphere,
                ObjectShape::Box { .. } => 12,
                ObjectShape::Quad { .. } => 2,
                ObjectShape::Mesh { triangles, .. } => triangles.len() as u64,
            })
            .sum();
        let texels: u64 = scene
            .lights
            .iter()
            .filter_map(|l| match l {
                Light::Spot { light_map: Some(t), .. } => {
                    Some((t.texels.len() + pyramid_len(t.width, t.height)) as u64)
                }
                Light::Directional { light_map: Some(m), .. } => {
                    Some((m.texture.texels.len() + pyramid_len(m.texture.width, m.texture.height)) as u64)
                }
                _ => None,
            })
            .sum();
        (3 * triangles, texels.max(1))
    }

    pub fn new(scene: &Scene) -> GpuScene {
        Self::with_geometry_extent(scene).0
    }

    /// [`GpuScene::new`], and the box of the objects and the medium's bounds alone (without the
    /// lights; see [`GpuScene::geometry`]).
    pub(crate) fn with_geometry_extent(scene: &Scene) -> (GpuScene, (DVec3, DVec3)) {
        let (vertices, geometry) = Self::geometry(scene);
        let (lights, map_texels) = Self::lights_of(scene);
        let (extent_min, extent_max) = Self::extent_with_lights(geometry, scene);
        (GpuScene { vertices, lights, map_texels, extent_min, extent_max }, geometry)
    }

    /// The raster vertices of the scene's objects, and the box (m) holding them and the
    /// medium's bounds (empty, min above max, where there are neither).
    pub(crate) fn geometry(scene: &Scene) -> (Vec<Vertex>, (DVec3, DVec3)) {
        let mut vertices = Vec::new();
        // Not the camera: the extent is the scene's, so that a camera move changes nothing
        // built from it (the table's reach, the directional shadow faces; view.rs).
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for (index, prim) in scene.primitives().into_iter().enumerate() {
            let o = &scene.objects[prim.object];
            let mut sphere = [0.0f32; 4];
            let tris: Vec<[DVec3; 3]> = match prim.shape {
                Shape::Sphere { center, radius } => {
                    sphere = [center.x as f32, center.y as f32, center.z as f32, radius as f32];
                    sphere_triangles(center, circumscribe(radius, SPHERE_RINGS), SPHERE_RINGS)
                }
                Shape::Parallelogram { corner, edge_u, edge_v } => {
                    vec![
                        [corner, corner + edge_u, corner + edge_u + edge_v],
                        [corner, corner + edge_u + edge_v, corner + edge_v],
                    ]
                }
                Shape::Triangle { p0, p1, p2 } => vec![[p0, p1, p2]],
            };
            for t in tris {
                let n = (t[1] - t[0]).cross(t[2] - t[0]);
                if n.length_squared() == 0.0 {
                    continue;
                }
                let n = n.normalize().as_vec3();
                for p in t {
                    lo = lo.min(p);
                    hi = hi.max(p);
                    vertices.push(Vertex {
                        position: p.as_vec3().to_array(),
                        one_sided: if prim.one_sided { 1.0 } else { 0.0 },
                        normal: n.to_array(),
                        primitive: index as u32,
                        albedo: o.albedo.as_vec3().to_array(),
                        _pad1: 0.0,
                        emission: o.emission.as_vec3().to_array(),
                        _pad2: 0.0,
                        sphere,
                    });
                }
            }
        }
        if let Some(b) = &scene.medium.bounds {
            lo = lo.min(b.min);
            hi = hi.max(b.max);
        }
        (vertices, (lo, hi))
    }

    /// The lights' records and their light maps' texels (each map followed by its min/max
    /// pyramid), in the scene's order.
    pub(crate) fn lights_of(scene: &Scene) -> (Vec<GpuLight>, Vec<[f32; 4]>) {
        let mut lights = Vec::new();
        let mut map_texels: Vec<[f32; 4]> = Vec::new();
        let mut face = 0u32;
        let v4 = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        for l in &scene.lights {
            let mut g = GpuLight {
                kind: LIGHT_POINT,
                first_face: face,
                map_offset: -1,
                map_pyramid: 0,
                map_size: [0, 0],
                cone: 0.0,
                edge: 0.0,
                position: [0.0; 4],
                forward: [0.0; 4],
                right: [0.0; 4],
                up: [0.0; 4],
                power: [0.0; 4],
                map_center: [0.0; 4],
                map_extent: [0.0; 4],
            };
            let mut add_map = |g: &mut GpuLight, t: &airlight_core::texture::Texture| {
                g.map_offset = map_texels.len() as i32;
                g.map_size = [t.width as u32, t.height as u32];
                let first = map_texels.len();
                map_texels.extend(t.texels.iter().map(|c| [c.x as f32, c.y as f32, c.z as f32, 0.0]));
                g.map_pyramid = map_texels.len() as u32;
                let pyramid = min_max_pyramid(t.width, t.height, &map_texels[first..]);
                map_texels.extend(pyramid);
            };
            match l {
                Light::Point { position, intensity, .. } => {
                    g.kind = LIGHT_POINT;
                    g.position = v4(*position);
                    g.power = v4(*intensity);
                }
                Light::Spot { position, frame, intensity, cone, edge, light_map, .. } => {
                    g.kind = LIGHT_SPOT;
                    g.position = v4(*position);
                    g.forward = v4(frame.forward);
                    g.right = v4(frame.right);
                    g.up = v4(frame.up);
                    g.power = v4(*intensity);
                    g.cone = *cone as f32;
                    g.edge = *edge as f32;
                    if let Some(t) = light_map {
                        add_map(&mut g, t);
                    }
                }
                Light::Directional { frame, irradiance, light_map, .. } => {
                    g.kind = LIGHT_DIRECTIONAL;
                    g.forward = v4(frame.forward);
                    g.right = v4(frame.right);
                    g.up = v4(frame.up);
                    g.power = v4(*irradiance);
                    if let Some(m) = light_map {
                        add_map(&mut g, &m.texture);
                        g.map_center = v4(m.center);
                        g.map_extent = [m.size[0] as f32, m.size[1] as f32, 0.0, 0.0];
                    }
                }
            }
            // A light the objects do not shadow: its faces are left empty (shadow_maps.rs) and
            // the shaders' exact shadow rays skip it.
            g.position[3] = if l.casts_shadows() { 0.0 } else { 1.0 };
            face += crate::gpu_scene::light_faces::face_count(g.kind, g.cone, g.edge);
            lights.push(g);
        }
        if map_texels.is_empty() {
            map_texels.push([0.0; 4]);
        }
        (lights, map_texels)
    }

    /// The scene's extent: the `geometry` box (from [`GpuScene::geometry`]) and the point and
    /// spot lights' positions; not the camera, so that a camera move changes nothing built from
    /// it (the table's reach, the directional shadow faces; view.rs).
    pub(crate) fn extent_with_lights((mut lo, mut hi): (DVec3, DVec3), scene: &Scene) -> (DVec3, DVec3) {
        for l in &scene.lights {
            if let Light::Point { position, .. } | Light::Spot { position, .. } = l {
                lo = lo.min(*position);
                hi = hi.max(*position);
            }
        }
        if lo.cmpgt(hi).any() {
            // Nothing but a medium without bounds and directional lights: a point at the camera.
            (lo, hi) = (scene.camera.position, scene.camera.position);
        }
        (lo, hi)
    }

    /// Number of shadow faces (layers) all lights need.
    pub fn face_count(&self) -> u32 {
        self.lights.iter().map(|l| crate::gpu_scene::light_faces::face_count(l.kind, l.cone, l.edge)).sum()
    }

    /// Diagonal (m) of the extent.
    pub fn diagonal(&self) -> f64 {
        (self.extent_max - self.extent_min).length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each block of each level holds the minimum and maximum of its texels, by brute force.
    #[test]
    fn min_max_pyramid_against_brute_force() {
        let (w, h) = (13usize, 6usize);
        let texels: Vec<[f32; 4]> =
            (0..w * h).map(|i| [(i * 7 % 11) as f32, (i % 5) as f32, (i / w) as f32, 0.0]).collect();
        let p = min_max_pyramid(w, h, &texels);
        assert_eq!(p.len(), pyramid_len(w, h));
        let (mut at, mut k) = (0usize, 1u32);
        loop {
            let s = 1usize << k;
            let (bw, bh) = (w.div_ceil(s), h.div_ceil(s));
            for by in 0..bh {
                for bx in 0..bw {
                    for c in 0..3 {
                        let block = (by * s..((by + 1) * s).min(h))
                            .flat_map(|y| (bx * s..((bx + 1) * s).min(w)).map(move |x| (x, y)))
                            .map(|(x, y)| texels[y * w + x][c]);
                        let lo = block.clone().fold(f32::INFINITY, f32::min);
                        let hi = block.fold(f32::NEG_INFINITY, f32::max);
                        let i = at + 2 * (by * bw + bx);
                        assert_eq!((p[i][c], p[i + 1][c]), (lo, hi), "level {k} block ({bx}, {by}) channel {c}");
                    }
                }
            }
            at += 2 * bw * bh;
            if bw == 1 && bh == 1 {
                break;
            }
            k += 1;
        }
        assert_eq!(at, p.len());
    }

    /// The counts the budget holds against the limits bound what is built, and are close.
    #[test]
    fn sizes_bound_what_is_built() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        for name in ["stage", "example", "lamp", "window"] {
            let scene = airlight_core::scene::load(&dir.join(format!("{name}.toml"))).unwrap();
            let (vertices, texels) = GpuScene::sizes(&scene);
            let built = GpuScene::new(&scene);
            let n = built.vertices.len() as u64;
            assert!(vertices >= n && vertices <= n + n / 10 + 300, "{name}: {vertices} for {n} vertices");
            assert_eq!(texels, built.map_texels.len() as u64, "{name}");
            assert_eq!(scene.primitive_count(), scene.primitives().len(), "{name}");
        }
    }

    #[test]
    fn circumscribed_tessellation_encloses_the_sphere() {
        // Every facet's closest point to the centre lies at or outside the true radius.
        let tris = sphere_triangles(DVec3::ZERO, circumscribe(1.0, 24), 24);
        for t in &tris {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            assert!(n.dot(t[0]).abs() >= 1.0 - 1e-12, "a facet cuts into the sphere: {}", n.dot(t[0]));
        }
    }

    #[test]
    fn sphere_tessellation_is_closed_and_outward() {
        let tris = sphere_triangles(DVec3::new(1.0, 2.0, 3.0), 0.5, 24);
        let c = DVec3::new(1.0, 2.0, 3.0);
        // Signed volume (divergence theorem) just below the sphere's, so the polyhedron is
        // closed, inscribed and wound outwards.
        let vol: f64 = tris.iter().map(|t| (t[0] - c).dot((t[1] - c).cross(t[2] - c)) / 6.0).sum();
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
        assert!(vol > 0.98 * exact && vol < exact, "volume {vol} vs {exact}");
    }
}
