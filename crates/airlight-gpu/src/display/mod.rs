//! The display pass: a renderer's HDR image buffer drawn into a window, a web page's canvas or
//! an offscreen target (screenshots), exposed and tone mapped like the PNG copies; optionally
//! the CPU reference beside it (A/B split) or their difference as a heat map. Shared by the
//! viewer and the web page.
//!
//! Uses: `passes`, `shader`; used by: `crate`.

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
    /// The stand-in for a missing reference (image buffers only; None for image textures).
    no_reference: Option<wgpu::Buffer>,
}

fn uniform_buffer(device: &wgpu::Device) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("display"),
        size: std::mem::size_of::<DisplayUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A render pass that clears `target` and draws one full-screen triangle.
fn draw_into(
    enc: &mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    p: &wgpu::RenderPipeline,
    bind: &wgpu::BindGroup,
) {
    let color = [Some(wgpu::RenderPassColorAttachment {
        view: target,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
    })];
    crate::passes::fullscreen_draw(enc, "display", &color, None, p, bind, None);
}

/// `display.wgsl` after the full-screen triangle (`full_screen.wgsl`).
pub(crate) fn display_source() -> String {
    format!("{}\n{}", crate::shader::FULL_SCREEN, include_str!("display.wgsl"))
}

fn display_module(device: &wgpu::Device) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("display.wgsl"),
        source: wgpu::ShaderSource::Wgsl(display_source().into()),
    })
}

impl DisplayPass {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> DisplayPass {
        let module = display_module(device);
        let pipeline =
            crate::passes::fullscreen_pipeline(device, &module, "display", ("full_screen_vs", "fs"), format, None);
        let uniform = uniform_buffer(device);
        let no_reference = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("no reference"),
            contents: &[0u8; 16],
            usage: wgpu::BufferUsages::STORAGE,
        });
        let layout = pipeline.get_bind_group_layout(0);
        DisplayPass { pipeline, uniform, layout, no_reference: Some(no_reference) }
    }

    /// The display of an HDR image texture (rgba32float or rgba16float, read texel by texel)
    /// rather than a buffer, for devices without storage buffers (WebGL2); no A/B split.
    pub fn for_textures(device: &wgpu::Device, format: wgpu::TextureFormat) -> DisplayPass {
        let module = display_module(device);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("display of a texture"),
            entries: &[
                crate::passes::uniform_entry(0),
                crate::passes::texture_entry(3, wgpu::TextureViewDimension::D2, false),
            ],
        });
        let target = wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL };
        let pipeline = crate::passes::fullscreen_pipeline_into(
            device,
            &module,
            "display of a texture",
            ("full_screen_vs", "fs_texture"),
            Some(&layout),
            &[Some(target)],
        );
        DisplayPass { pipeline, uniform: uniform_buffer(device), layout, no_reference: None }
    }

    /// Draws the image texture `image` into `target` with the settings of `u` (a pass made by
    /// [`DisplayPass::for_textures`]; `u`'s stride and reference are not used).
    pub fn draw_texture(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        image: &wgpu::TextureView,
        u: &DisplayUniform,
    ) {
        assert!(self.no_reference.is_none(), "DisplayPass::draw_texture needs DisplayPass::for_textures");
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(u));
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("display of a texture"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(image) },
            ],
        });
        draw_into(enc, target, &self.pipeline, &bind);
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
        let no_reference = self.no_reference.as_ref().expect("DisplayPass::draw needs DisplayPass::new");
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(u));
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("display"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: image.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: reference.unwrap_or(no_reference).as_entire_binding() },
            ],
        });
        draw_into(enc, target, &self.pipeline, &bind);
    }
}
