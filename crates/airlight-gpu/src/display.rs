//! The display pass: a renderer's HDR image buffer drawn into a window, a web page's canvas or
//! an offscreen target (screenshots), exposed and tone mapped like the PNG copies; optionally
//! the CPU reference beside it (A/B split) or their difference as a heat map. Shared by the
//! viewer and the web page.

use wgpu::util::DeviceExt;

/// The display's settings (`display.wgsl`'s `Display`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DisplayUniform {
    pub size: [u32; 2],
    pub stride: u32,
    pub srgb_target: u32,
    /// The image's place in the window: x0, y0, width, height (pixels).
    pub view: [f32; 4],
    pub exposure: f32,
    pub split: f32,
    pub has_reference: u32,
    pub difference: u32,
}

/// The pipeline and its uniform.
pub struct DisplayPass {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    no_reference: wgpu::Buffer,
}

impl DisplayPass {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> DisplayPass {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("display.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("display.wgsl").into()),
        });
        let pipeline = crate::passes::fullscreen_pipeline(device, &module, "display", ("vs", "fs"), format, None);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("display"),
            size: std::mem::size_of::<DisplayUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let no_reference = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("no reference"),
            contents: &[0u8; 16],
            usage: wgpu::BufferUsages::STORAGE,
        });
        let layout = pipeline.get_bind_group_layout(0);
        DisplayPass { pipeline, uniform, layout, no_reference }
    }

    /// Draws `image` (and `reference`) into `target` with the settings of `u`.
    pub fn draw(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        image: &wgpu::Buffer,
        reference: Option<&wgpu::Buffer>,
        u: &DisplayUniform,
    ) {
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(u));
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("display"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: image.as_entire_binding() },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: reference.unwrap_or(&self.no_reference).as_entire_binding(),
                },
            ],
        });
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("display"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
}
