//! The camera pass of the light beams: each pixel's surface radiance and hit distance, shaded as
//! the CPU reference shades surfaces (`surfaces.wgsl`), which the scattering pass then reads.
//!
//! Two ways to find the surface: each pixel's ray traced through the scene's BVH to the nearest
//! hit, as the reference finds it (`trace`, [`Settings::traced_camera_rays`], the default), or the
//! scene's triangles rasterised (the paper's way; pixels within the rasteriser's sub-pixel step
//! of an edge may see the other face). Surface shadows come from exact shadow rays through the
//! same BVH or from the shadow maps ([`Settings::traced_surface_shadows`]).
//!
//! Uses: `beams`, `beams::resources`, `gpu_scene`, `shader`, `shadow_maps`, `stats`; used by:
//! `beams`, `beams::fragment`, `beams::scattering`.

use super::resources::SceneResources;
use super::Settings;
use crate::Gpu;
use wgpu::util::DeviceExt;

/// The camera pass's uniform (`surfaces.wgsl`'s `CameraUniform`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct CameraUniform {
    /// The raster pass's projection (clip from world).
    pub(crate) view_proj: [[f32; 4]; 4],
    /// The camera's position (m).
    pub(crate) position: [f32; 4],
    pub(crate) n_lights: u32,
    /// Shadow maps: the depth bias and the normal offset, in texel footprints.
    pub(crate) surface_bias: f32,
    pub(crate) normal_offset: f32,
    /// Traced shadow rays start this far (m) off the surface; 0: the shadow maps answer.
    pub(crate) ray_offset: f32,
    /// The rays' frame: forward, and right and up scaled to the image plane at unit distance.
    pub(crate) forward: [f32; 4],
    pub(crate) right: [f32; 4],
    pub(crate) up: [f32; 4],
    /// The image (pixels).
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) _pad: [u32; 2],
}

/// The pass and the two targets it writes.
pub(crate) struct CameraPass {
    /// The uniform as last written, and its buffer.
    pub(crate) uniform: CameraUniform,
    pub(crate) buffer: wgpu::Buffer,
    raster: (wgpu::RenderPipeline, wgpu::BindGroup),
    /// The traced pass, in place of the rasterised one.
    traced: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    /// Surface radiance (rgba32float, W/(m² sr)) and hit distance (r32float, m; negative where
    /// the ray leaves the scene), and the raster pass's depth.
    pub(crate) surface: wgpu::TextureView,
    pub(crate) hit: wgpu::TextureView,
    depth: wgpu::TextureView,
    size: (u32, u32),
}

/// `physics.wgsl` and `lookups.wgsl`, which every beams module begins with.
pub(crate) fn shader_library() -> String {
    format!("{}\n{}", crate::shader::physics(), crate::shader::LOOKUPS)
}

impl CameraPass {
    /// The pass of `res`'s scene at `size` pixels with the settings' surface knobs; the view is
    /// written by the caller ([`CameraPass::write`]).
    pub(crate) fn new(gpu: &Gpu, res: &SceneResources, s: &Settings, size: (u32, u32)) -> CameraPass {
        let d = &gpu.device;
        let (w, h) = size;
        let uniform = CameraUniform {
            n_lights: res.n_lights,
            surface_bias: s.surface_bias,
            normal_offset: s.normal_offset,
            ray_offset: if s.traced_surface_shadows { res.occluders.ray_offset } else { 0.0 },
            width: w,
            height: h,
            ..bytemuck::Zeroable::zeroed()
        };
        let buffer = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("camera"),
            contents: bytemuck::bytes_of(&uniform),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let traced = s.traced_camera_rays;
        let target = |label, format| {
            let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            if traced && format != wgpu::TextureFormat::Depth32Float {
                usage |= wgpu::TextureUsages::STORAGE_BINDING;
            }
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
            .create_view(&Default::default())
        };
        let surface = target("surface radiance", wgpu::TextureFormat::Rgba32Float);
        let hit = target("hit distance", wgpu::TextureFormat::R32Float);
        let depth = target("camera depth", wgpu::TextureFormat::Depth32Float);
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("surfaces.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                format!("{}\n{}\n{}", shader_library(), crate::shader::OCCLUDERS, include_str!("surfaces.wgsl")).into(),
            ),
        });
        let pipeline = raster_pipeline(d, &module);
        // What both camera passes bind; the traced one adds the materials and its two targets.
        let entries = [
            wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: res.lights.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: res.faces.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: res.maps.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&res.shadows.view) },
            wgpu::BindGroupEntry { binding: 5, resource: res.medium.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 6, resource: res.occluders.nodes.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 7, resource: res.occluders.primitives.as_entire_binding() },
        ];
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera pass"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let traced = traced.then(|| {
            let pipeline = crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some("camera rays"),
                    layout: None,
                    module: &module,
                    entry_point: Some("trace"),
                    compilation_options: Default::default(),
                    cache: None,
                },
            );
            let more = [
                wgpu::BindGroupEntry { binding: 8, resource: res.occluders.materials.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 9, resource: wgpu::BindingResource::TextureView(&surface) },
                wgpu::BindGroupEntry { binding: 10, resource: wgpu::BindingResource::TextureView(&hit) },
            ];
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("camera rays"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[entries.as_slice(), &more].concat(),
            });
            (pipeline, bind)
        });
        CameraPass { uniform, buffer, raster: (pipeline, bind), traced, surface, hit, depth, size }
    }

    /// Uploads [`CameraPass::uniform`].
    pub(crate) fn write(&self, gpu: &Gpu) {
        gpu.queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(&self.uniform));
    }

    /// Whether the targets take storage writes (the traced pass), so that another pass may
    /// write them in its place (the embedding's host pass).
    pub(crate) fn takes_storage_writes(&self) -> bool {
        self.traced.is_some()
    }

    /// Records the pass; `first_stamp`: the frame's opening timestamp.
    pub(crate) fn encode(
        &self,
        enc: &mut wgpu::CommandEncoder,
        res: &SceneResources,
        first_stamp: Option<&wgpu::QuerySet>,
    ) {
        let (w, h) = self.size;
        if let Some((pipeline, bind)) = &self.traced {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("camera rays"),
                timestamp_writes: first_stamp.map(|set| wgpu::ComputePassTimestampWrites {
                    query_set: set,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: None,
                }),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
            return;
        }
        let timestamps = first_stamp.map(|set| wgpu::RenderPassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: None,
        });
        let mut pass = raster_pass(enc, "camera pass", (&self.surface, &self.hit, &self.depth), timestamps);
        if res.n_vertices > 0 {
            pass.set_pipeline(&self.raster.0);
            pass.set_bind_group(0, &self.raster.1, &[]);
            pass.set_vertex_buffer(0, res.vertices.slice(..));
            pass.draw(0..res.n_vertices, 0..1);
        }
    }
}

/// The rasterised camera pass's render pass: the surface radiance cleared to 0, the hit
/// distance to -1 (no surface), the depth to the far plane.
pub(super) fn raster_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    (surface, hit, depth): (&wgpu::TextureView, &wgpu::TextureView, &wgpu::TextureView),
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let clear = |c: f64| wgpu::Operations {
        load: wgpu::LoadOp::Clear(wgpu::Color { r: c, g: 0.0, b: 0.0, a: 0.0 }),
        store: wgpu::StoreOp::Store,
    };
    let attachment =
        |view, ops| Some(wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops });
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[attachment(surface, clear(0.0)), attachment(hit, clear(-1.0))],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
            stencil_ops: None,
        }),
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The rasterised camera pass: the scene's vertices (`gpu_scene::Vertex`) to the two targets.
pub(super) fn raster_pipeline(d: &wgpu::Device, module: &wgpu::ShaderModule) -> wgpu::RenderPipeline {
    let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32x3, 4 => Float32x3, 5 => Float32x4, 6 => Uint32];
    let attributes = [
        wgpu::VertexAttribute { offset: 0, ..attrs[0] },
        wgpu::VertexAttribute { offset: 12, ..attrs[1] },
        wgpu::VertexAttribute { offset: 16, ..attrs[2] },
        wgpu::VertexAttribute { offset: 32, ..attrs[3] },
        wgpu::VertexAttribute { offset: 48, ..attrs[4] },
        wgpu::VertexAttribute { offset: 64, ..attrs[5] },
        wgpu::VertexAttribute { offset: 28, ..attrs[6] },
    ];
    let target = |format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL });
    crate::stats::render_pipeline(
        d,
        &wgpu::RenderPipelineDescriptor {
            label: Some("camera pass"),
            layout: None,
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<crate::gpu_scene::Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(crate::shadow_maps::nearest_first()),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[target(wgpu::TextureFormat::Rgba32Float), target(wgpu::TextureFormat::R32Float)],
            }),
            multiview_mask: None,
            cache: None,
        },
    )
}
