//! Pieces every pass set shares: full-screen draw pipelines, GPU timers, and reading an image
//! buffer back.

use crate::readback::read_buffer;
use crate::Gpu;
use airlight_core::image::HdrImage;
use airlight_core::Rgb;

/// A pipeline of full-screen triangles (`vs` emits one covering the target from the vertex
/// index) drawing `fs` into one `format` target with `blend`.
pub fn fullscreen_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    label: &str,
    (vs, fs): (&str, &str),
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
) -> wgpu::RenderPipeline {
    crate::stats::render_pipeline(
        device,
        &wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: None,
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format, blend, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        },
    )
}

/// A `format` texture of `width` x `height` to draw into and copy out of.
pub fn render_target(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Bytes per row of a texture copy: `row_bytes` rounded up to the 256 a copy needs.
pub fn padded_row(row_bytes: u64) -> u64 {
    row_bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64
}

/// A render pass into `view` that starts by clearing it to transparent black.
pub fn clear_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    label: &str,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: None,
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Copies the whole of `texture` into `buffer`, rows `padded_row` bytes apart.
pub fn copy_to_buffer(enc: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, buffer: &wgpu::Buffer, padded_row: u64) {
    enc.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row as u32),
                rows_per_image: None,
            },
        },
        texture.size(),
    );
}

/// The bytes of a colour texture, and the bytes from one row to the next.
pub fn read_texture(gpu: &Gpu, texture: &wgpu::Texture) -> (Vec<u8>, u64) {
    let size = texture.size();
    let texel = texture.format().block_copy_size(None).expect("a colour format") as u64;
    let row = padded_row(size.width as u64 * texel);
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("texture readback"),
        size: row * size.height as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    copy_to_buffer(&mut enc, texture, &buffer, row);
    gpu.queue.submit([enc.finish()]);
    (read_buffer(gpu, &buffer), row)
}

/// Two timestamps around a frame's passes, where the adapter has timestamp queries.
pub struct Timer {
    pub set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
}

impl Timer {
    pub fn new(gpu: &Gpu, label: &str) -> Option<Timer> {
        gpu.features.contains(wgpu::Features::TIMESTAMP_QUERY).then(|| Timer {
            set: gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some(label),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
        })
    }

    /// Records the resolve of both timestamps (at the end of the frame's encoder).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.set, 0..2, &self.resolve, 0);
    }

    /// Milliseconds between the two timestamps (after the frame was submitted).
    pub fn ms(&self, gpu: &Gpu) -> f64 {
        let bytes = read_buffer(gpu, &self.resolve);
        let t: &[u64] = bytemuck::cast_slice(&bytes);
        t[1].saturating_sub(t[0]) as f64 * gpu.queue.get_timestamp_period() as f64 * 1e-6
    }
}

/// Reads an image buffer of `vec4<f32>` per pixel, rows `padded_row` bytes apart.
pub fn read_image(gpu: &Gpu, buffer: &wgpu::Buffer, width: u32, height: u32, padded_row: u64) -> HdrImage {
    let bytes = read_buffer(gpu, buffer);
    let (w, h) = (width as usize, height as usize);
    let mut image = HdrImage::new(w, h);
    for y in 0..h {
        let px: &[[f32; 4]] = bytemuck::cast_slice(&bytes[y * padded_row as usize..][..w * 16]);
        for (x, p) in px.iter().enumerate() {
            image.set(x, y, Rgb::new(p[0] as f64, p[1] as f64, p[2] as f64));
        }
    }
    image
}
