//! Shadow maps as distance maps: for every point light six cube faces, for a spot light one
//! perspective face along its axis fitted to its cone (six cube faces for a spot wider than
//! `gpu_scene::light_faces::SPOT_ONE_FACE_MAX`), for every directional light one orthographic face fitted to the
//! scene's extent (or to its light map), all layers of one R32Float texture array. A texel holds the distance from the light (or, for
//! a directional light, from the face's plane along the light) to the nearest surface, so a point
//! is lit when its own distance is not beyond the stored one. Beside it, a primitive-ID map
//! (the same layers) holds the index of that nearest primitive (-1 where none) as an f32, exact
//! below 2^24 primitives, copied into the min/max pyramid's buffer (`pyramid.rs`): where a
//! shadow edge crosses a block of the map, the lit-interval walk clips the ray against the
//! shadow volumes of the few primitives the block's texels saw (`boundary_blocks.wgsl`). (The walk
//! reads them from that buffer rather than from the texture: one texture binding more in the
//! lit-interval kernel crashes lavapipe of Mesa 22.3 when it runs.)
//!
//! Uses: `gpu_scene`, `gpu_scene::light_faces`, `shader`, `stats`; used by: `crate`,
//! `beams::camera_pass`, `beams::fragment`, `beams::methods::dobashi2002::quality`,
//! `beams::resources`.

use crate::gpu_scene::light_faces::{face_count, spot_face_half_angle};
use crate::gpu_scene::{GpuScene, Vertex};
use crate::Gpu;
use glam::{DVec3, Mat4, Vec3};
use pyramid::ShadowPyramid;
use wgpu::util::DeviceExt;

pub(crate) mod pyramid;

/// One face as the shaders read it (`physics.wgsl`'s `Face`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuFace {
    pub view_proj: [[f32; 4]; 4],
    pub origin: [f32; 4],
    pub forward: [f32; 4],
    pub kind: u32,
    pub resolution: u32,
    pub texel_angle: f32,
    /// 1 where the face's light is not shadowed by the objects (`Light::casts_shadows` false):
    /// nothing is drawn into it, it reads "lit" everywhere and moved objects leave it alone; 0
    /// otherwise. (Part of the bytes compared by `ShadowMaps::redraw`, so turning a light's
    /// shadows on or off draws its faces again.)
    pub unshadowed: f32,
}

/// The faces of a scene's lights and the texture holding them, with what renders a face again
/// (a light that moved: `ShadowMaps::redraw`, used by the beams' `set_lights`).
pub struct ShadowMaps {
    pub faces: Vec<GpuFace>,
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    /// The primitive-ID maps (R32Float, a layer per face): `Scene::primitives`'s index of the
    /// primitive nearest the light at each texel, as a float ([`MAX_IDS`] and above are not
    /// exact), `NO_PRIMITIVE` where none.
    pub ids: wgpu::Texture,
    pub id_view: wgpu::TextureView,
    pipeline: wgpu::RenderPipeline,
    depth_view: wgpu::TextureView,
    /// The faces' min/max pyramid (the lit-interval path's visibility in the medium), rebuilt
    /// with each face drawn; None without compute shaders (WebGL2).
    pub(crate) pyramid: Option<ShadowPyramid>,
}

/// What the primitive-ID maps hold where no primitive was drawn.
pub const NO_PRIMITIVE: f64 = -1.0;

/// The primitive-ID maps hold indices below this exactly (f32's 24-bit significand); a scene of
/// more primitives has its boundary blocks sampled, never clipped (map_walk.wgsl).
pub const MAX_IDS: u32 = 1 << 24;

/// The depth test both scene passes (shadow faces, camera) use: Depth32Float, nearest first.
pub(crate) fn nearest_first() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: wgpu::TextureFormat::Depth32Float,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

/// Cube-face directions and up vectors, in the order +x, -x, +y, -y, +z, -z (the order the
/// shaders pick faces in).
const CUBE: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::Y),
    (Vec3::NEG_X, Vec3::Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::Z),
    (Vec3::Z, Vec3::Y),
    (Vec3::NEG_Z, Vec3::Y),
];

/// A perspective face from `p` along `dir` (up `up`) of half angle `half` (rad) over distances
/// `range` (m), holding |x - p|: a cube face (π/4) or a spot's face. Its texel angle is the one at
/// its centre, 2 tan(half) / resolution.
fn radial_face(p: Vec3, dir: Vec3, up: Vec3, half: f32, range: (f32, f32), kind: u32, resolution: u32) -> GpuFace {
    let proj = Mat4::perspective_rh(2.0 * half, 1.0, range.0, range.1);
    let view = Mat4::look_at_rh(p, p + dir, up);
    GpuFace {
        view_proj: (proj * view).to_cols_array_2d(),
        origin: p.extend(0.0).to_array(),
        forward: dir.extend(0.0).to_array(),
        kind,
        resolution,
        texel_angle: 2.0 * half.tan() / resolution as f32,
        unshadowed: 0.0,
    }
}

/// The faces of every light of `scene`, each `resolution` texels square.
pub fn faces(scene: &GpuScene, resolution: u32) -> Vec<GpuFace> {
    let diag = scene.diagonal().max(1e-3) as f32;
    let centre = (0.5 * (scene.extent_min + scene.extent_max)).as_vec3();
    let mut out = Vec::new();
    for l in &scene.lights {
        let first = out.len();
        if l.kind == crate::shader::LIGHT_DIRECTIONAL {
            let fwd = Vec3::from_slice(&l.forward[..3]);
            let up = Vec3::from_slice(&l.up[..3]);
            // Depth: the scene's bounding sphere. Across: the scene, or, when the light has a
            // light map (no light outside it), the square around the map's rectangle, which is
            // often much smaller (the window's stained glass: 2.6 m against the room's 9.4 m).
            let depth = 0.5 * diag * 1.01;
            let mut r = depth;
            let mut axis = centre;
            if l.map_offset >= 0 {
                let half = 0.5 * l.map_extent[0].max(l.map_extent[1]) * 1.01;
                if half < r {
                    r = half;
                    axis = Vec3::from_slice(&l.map_center[..3]);
                }
            }
            // The face's plane is `depth` before the scene's centre along the light; its centre
            // lies on the line through `axis` along the light.
            let origin = axis + fwd * (fwd.dot(centre - axis) - depth);
            let view = Mat4::look_at_rh(origin, origin + fwd, up);
            let proj = Mat4::orthographic_rh(-r, r, -r, r, 0.0, 2.0 * depth);
            out.push(GpuFace {
                view_proj: (proj * view).to_cols_array_2d(),
                origin: origin.extend(0.0).to_array(),
                forward: fwd.extend(0.0).to_array(),
                kind: crate::shader::FACE_PLANAR,
                resolution,
                texel_angle: 2.0 * r / resolution as f32,
                unshadowed: 0.0,
            });
        } else {
            let p = Vec3::from_slice(&l.position[..3]);
            // The range of distances: the scene's, from any light inside its extent.
            let (near, far) = (1e-4 * diag, 4.0 * diag);
            if face_count(l.kind, l.cone, l.edge) == 1 {
                let (fwd, up) = (Vec3::from_slice(&l.forward[..3]), Vec3::from_slice(&l.up[..3]));
                let half = spot_face_half_angle(l.cone, l.edge);
                out.push(radial_face(p, fwd, up, half, (near, far), crate::shader::FACE_SPOT, resolution));
            } else {
                for (dir, up) in CUBE {
                    let half = std::f32::consts::FRAC_PI_4;
                    out.push(radial_face(p, dir, up, half, (near, far), crate::shader::FACE_RADIAL, resolution));
                }
            }
        }
        // A light the objects do not shadow (its record's `position.w`, gpu_scene.rs).
        for f in &mut out[first..] {
            f.unshadowed = l.position[3];
        }
    }
    out
}

impl ShadowMaps {
    /// Renders every face of the scene's lights.
    pub fn render(gpu: &Gpu, scene: &GpuScene, vertices: &wgpu::Buffer, resolution: u32) -> ShadowMaps {
        let d = &gpu.device;
        let faces = faces(scene, resolution);
        // wgpu's GL back end makes a square texture of 6k layers a cube map (a heuristic of
        // wgpu-hal's, since GL fixes the target at creation), which the shaders' 2D-array reads
        // then see as empty: one spare layer keeps it an array there.
        let mut layers = (faces.len() as u32).max(1);
        if gpu.info.backend == wgpu::Backend::Gl && layers % 6 == 0 {
            layers += 1;
        }
        // The distances and the primitive IDs: one R32Float layer per face each.
        let layered = |label| {
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: resolution, height: resolution, depth_or_array_layers: layers },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let (texture, ids) = (layered("shadow distance maps"), layered("shadow primitive ids"));
        let depth = d.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow depth scratch"),
            size: wgpu::Extent3d { width: resolution, height: resolution, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let depth_view = depth.create_view(&Default::default());
        let source = format!("{}\n{}", crate::shader::physics(), include_str!("distance.wgsl"));
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("distance.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = crate::stats::render_pipeline(
            d,
            &wgpu::RenderPipelineDescriptor {
                label: Some("shadow distance map"),
                layout: None,
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &[
                            wgpu::VertexAttribute {
                                format: wgpu::VertexFormat::Float32x3,
                                offset: 0,
                                shader_location: 0,
                            },
                            wgpu::VertexAttribute {
                                format: wgpu::VertexFormat::Uint32,
                                offset: std::mem::offset_of!(Vertex, primitive) as u64,
                                shader_location: 1,
                            },
                            wgpu::VertexAttribute {
                                format: wgpu::VertexFormat::Float32x4,
                                offset: std::mem::offset_of!(Vertex, sphere) as u64,
                                shader_location: 5,
                            },
                        ],
                    })],
                },
                primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
                depth_stencil: Some(crate::shadow_maps::nearest_first()),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[
                        Some(wgpu::ColorTargetState {
                            format: wgpu::TextureFormat::R32Float,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        }),
                        Some(wgpu::ColorTargetState {
                            format: wgpu::TextureFormat::R32Float,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        }),
                    ],
                }),
                multiview_mask: None,
                cache: None,
            },
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("shadow distance maps"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let id_view = ids.create_view(&wgpu::TextureViewDescriptor {
            label: Some("shadow primitive ids"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let all: Vec<usize> = (0..faces.len()).collect();
        let pyramid = gpu.has_compute().then(|| ShadowPyramid::new(gpu, faces.len() as u32, resolution));
        let maps = ShadowMaps { faces, texture, view, ids, id_view, pipeline, depth_view, pyramid };
        maps.draw(gpu, &all, vertices, scene.vertices.len() as u32);
        maps
    }

    /// Gives the faces `faces` (the same lights, some moved) and renders again the layers whose
    /// face changed; returns how many.
    pub(crate) fn redraw(&mut self, gpu: &Gpu, faces: Vec<GpuFace>, vertices: &wgpu::Buffer, n_vertices: u32) -> usize {
        assert_eq!(faces.len(), self.faces.len(), "the same lights' faces");
        let changed: Vec<usize> =
            (0..faces.len()).filter(|&i| bytemuck::bytes_of(&faces[i]) != bytemuck::bytes_of(&self.faces[i])).collect();
        self.faces = faces;
        self.draw(gpu, &changed, vertices, n_vertices);
        changed.len()
    }

    /// Renders again the layers whose face sees any part of the box `lo`..`hi` (m): what objects
    /// that moved within it change (the box holds where they were and where they are); returns
    /// how many. A face is skipped only where all eight corners of the box lie outside one of
    /// its clip planes (a conservative test: a face it keeps may see nothing new).
    pub(crate) fn redraw_seeing(
        &mut self,
        gpu: &Gpu,
        (lo, hi): (DVec3, DVec3),
        vertices: &wgpu::Buffer,
        n_vertices: u32,
    ) -> usize {
        let which: Vec<usize> = (0..self.faces.len())
            .filter(|&i| self.faces[i].unshadowed == 0.0 && face_sees_box(&self.faces[i], lo, hi))
            .collect();
        self.draw(gpu, &which, vertices, n_vertices);
        which.len()
    }

    /// Renders the layers `which` from the scene's `n_vertices` raster vertices.
    fn draw(&self, gpu: &Gpu, which: &[usize], vertices: &wgpu::Buffer, n_vertices: u32) {
        crate::stats::count_shadow_faces(which.len());
        let d = &gpu.device;
        let (pipeline, texture, depth_view) = (&self.pipeline, &self.texture, &self.depth_view);
        let layer_of = |t: &wgpu::Texture, label, i: usize| {
            t.create_view(&wgpu::TextureViewDescriptor {
                label: Some(label),
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: i as u32,
                array_layer_count: Some(1),
                ..Default::default()
            })
        };
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("shadow maps") });
        for &i in which {
            let f = &self.faces[i];
            let uniform = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("shadow face"),
                contents: bytemuck::bytes_of(f),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shadow face"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
            });
            let layer = layer_of(texture, "shadow face layer", i);
            let id_layer = layer_of(&self.ids, "shadow face ids", i);
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow face"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &layer,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r: 1e30, g: 0.0, b: 0.0, a: 0.0 }),
                        store: wgpu::StoreOp::Store,
                    },
                }), Some(wgpu::RenderPassColorAttachment {
                    view: &id_layer,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r: NO_PRIMITIVE, g: 0.0, b: 0.0, a: 0.0 }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if n_vertices > 0 && f.unshadowed == 0.0 {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..));
                pass.draw(0..n_vertices, 0..1);
            }
        }
        if let Some(p) = &self.pyramid {
            p.build(d, &mut enc, texture, &self.ids, which);
        }
        gpu.queue.submit([enc.finish()]);
    }
}

/// Whether the face may see any point of the box `lo`..`hi`: false only where the box's eight
/// corners, taken to the face's clip space, all lie beyond one clip plane (x, y in [-w, w],
/// z in [0, w], as the face's raster pass clips).
fn face_sees_box(face: &GpuFace, lo: DVec3, hi: DVec3) -> bool {
    let m = Mat4::from_cols_array_2d(&face.view_proj);
    let corners: Vec<glam::Vec4> = (0..8)
        .map(|i| {
            let p = DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            m * p.as_vec3().extend(1.0)
        })
        .collect();
    let planes: [fn(&glam::Vec4) -> f32; 6] =
        [|c| c.w + c.x, |c| c.w - c.x, |c| c.w + c.y, |c| c.w - c.y, |c| c.z, |c| c.w - c.z];
    // A little slack for f32 rounding: a box touching a plane counts as seen.
    planes.iter().all(|plane| corners.iter().any(|c| plane(c) >= -1e-4 * c.w.abs().max(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4Swizzles;

    /// A directional light with a light map gets a face fitted to the map (no light outside
    /// it): the map's corners fall inside the face, and its texels are the map's size over the
    /// resolution, not the scene's.
    #[test]
    fn directional_face_fits_the_light_map() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let scene = airlight_core::scene::load(&dir.join("window.toml")).unwrap();
        let gs = GpuScene::new(&scene);
        let face = faces(&gs, 1024)[0];
        let l = &gs.lights[0];
        let side = l.map_extent[0].max(l.map_extent[1]);
        assert!((face.texel_angle - side * 1.01 / 1024.0).abs() < 1e-6 * side, "{}", face.texel_angle);
        assert!(face.texel_angle < 0.5 * gs.diagonal() as f32 / 1024.0);
        let m = Mat4::from_cols_array_2d(&face.view_proj);
        let (c, r, u) =
            (Vec3::from_slice(&l.map_center[..3]), Vec3::from_slice(&l.right[..3]), Vec3::from_slice(&l.up[..3]));
        for (a, b) in [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)] {
            let p = c + r * (a * l.map_extent[0]) + u * (b * l.map_extent[1]);
            let ndc = m * p.extend(1.0);
            let ndc = ndc.xyz() / ndc.w;
            assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z), "{p} at {ndc}");
        }
        // Every point of the scene lies within the face's depth range.
        for p in [gs.extent_min, gs.extent_max] {
            let z = (m * p.as_vec3().extend(1.0)).z;
            assert!((0.0..=1.0).contains(&z), "{p}: depth {z}");
        }
    }

    /// A spot light gets one face along its axis that holds its whole cone and soft edge (every
    /// direction up to cone + edge from the axis projects inside it, at any angle around the
    /// axis), with texels no coarser than a cube face's; a spot wider than 45° keeps the cube.
    #[test]
    fn spot_face_fits_the_cone() {
        let scene_of = |cone: f64, edge: f64| {
            let toml = format!(
                "[camera]\nposition = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_y_deg = 40.0\nwidth = 8\nheight = 8\n\
                 [medium]\nsigma_t = [0.1, 0.1, 0.1]\nalbedo = [0.9, 0.9, 0.9]\n\
                 [[lights]]\ntype = \"spot\"\nposition = [0.5, 2.0, -0.3]\ndirection = [0.3, -1.0, 0.2]\n\
                 intensity = [1.0, 1.0, 1.0]\ncone_deg = {cone}\nedge_deg = {edge}\n\
                 [[objects]]\nshape = \"box\"\nmin = [-3.0, -0.1, -3.0]\nmax = [3.0, 0.0, 3.0]\nalbedo = [0.5, 0.5, 0.5]\n"
            );
            GpuScene::new(&airlight_core::scene::parse(std::path::Path::new("spot.toml"), &toml).unwrap())
        };
        let gs = scene_of(25.0, 5.0);
        let f = faces(&gs, 1024);
        assert_eq!((f.len(), gs.face_count(), f[0].kind), (1, 1, crate::shader::FACE_SPOT));
        assert!(f[0].texel_angle < 2.0 / 1024.0, "{}", f[0].texel_angle);
        let l = &gs.lights[0];
        let (p, fwd, right, up) = (
            Vec3::from_slice(&l.position[..3]),
            Vec3::from_slice(&l.forward[..3]),
            Vec3::from_slice(&l.right[..3]),
            Vec3::from_slice(&l.up[..3]),
        );
        let m = Mat4::from_cols_array_2d(&f[0].view_proj);
        let outer = l.cone + l.edge;
        for k in 0..64 {
            let phi = k as f32 / 64.0 * std::f32::consts::TAU;
            let w = fwd * outer.cos() + (right * phi.cos() + up * phi.sin()) * outer.sin();
            let clip = m * (p + 1.5 * w).extend(1.0);
            let ndc = clip.xyz() / clip.w;
            assert!(
                clip.w > 0.0 && ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0 && (0.0..=1.0).contains(&ndc.z),
                "{phi}: {ndc}"
            );
        }
        // Past the face's margin a direction falls outside it: the face is fitted, not a cube's.
        let w = fwd * (1.1 * outer).cos() + right * (1.1 * outer).sin();
        let clip = m * (p + w).extend(1.0);
        assert!((clip.x / clip.w).abs() > 1.0, "{clip}");
        let wide = scene_of(40.0, 8.0);
        assert_eq!((faces(&wide, 256).len(), wide.face_count()), (6, 6));
        assert!(faces(&wide, 256).iter().all(|f| f.kind == crate::shader::FACE_RADIAL));
    }
}
