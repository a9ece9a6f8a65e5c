//! Pieces every pass set shares: full-screen draw pipelines and the layout entries of those
//! with layouts of their own, GPU timers, and reading an image buffer or texture back.
//!
//! Uses: `readback`, `stats`; used by: `crate`, `beams::fragment`,
//! `beams::methods::dobashi2002::planes`, `beams::scattering`, `display`, `embed::embedded`,
//! `sky::fragment`, `sky::fragment_draw`, `sky::fragment_space`, `sky::renderer`.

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
    let target = wgpu::ColorTargetState { format, blend, write_mask: wgpu::ColorWrites::ALL };
    fullscreen_pipeline_into(device, module, label, (vs, fs), None, &[Some(target)])
}

/// [`fullscreen_pipeline`] with a bind group `layout` of its own (None: derived from the
/// shaders) and any `targets` (several for a fragment shader that writes several).
pub fn fullscreen_pipeline_into(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    label: &str,
    shaders: (&str, &str),
    layout: Option<&wgpu::BindGroupLayout>,
    targets: &[Option<wgpu::ColorTargetState>],
) -> wgpu::RenderPipeline {
    fullscreen_pipeline_with_depth(device, module, label, shaders, layout, targets, None)
}

/// [`fullscreen_pipeline_into`] with a depth test and writes (`depth_stencil`; None: no depth
/// attachment).
pub fn fullscreen_pipeline_with_depth(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    label: &str,
    (vs, fs): (&str, &str),
    layout: Option<&wgpu::BindGroupLayout>,
    targets: &[Option<wgpu::ColorTargetState>],
    depth_stencil: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    let pipeline_layout = layout.map(|l| {
        device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(l)],
            immediate_size: 0,
        })
    });
    crate::stats::render_pipeline(
        device,
        &wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: pipeline_layout.as_ref(),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets,
            }),
            multiview_mask: None,
            cache: None,
        },
    )
}

/// One render pass into `color` (and `depth`) drawing one full-screen triangle with `p` and
/// its one bind group `bind`; its fragments limited to the `[0, w) x [0, h)` corner of the
/// targets where `within` is `Some([w, h])` (a scissor: the rest of the targets is cleared or
/// loaded as the attachments say, not drawn).
pub fn fullscreen_draw(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    color: &[Option<wgpu::RenderPassColorAttachment>],
    depth: Option<wgpu::RenderPassDepthStencilAttachment>,
    p: &wgpu::RenderPipeline,
    bind: &wgpu::BindGroup,
    within: Option<[u32; 2]>,
) {
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: color,
        depth_stencil_attachment: depth,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(p);
    pass.set_bind_group(0, bind, &[]);
    if let Some([w, h]) = within {
        pass.set_scissor_rect(0, 0, w, h);
    }
    pass.draw(0..3, 0..1);
}

/// Bind group layout entries of the fragment stage (the passes with layouts of their own).
pub fn fragment_entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::FRAGMENT, ty, count: None }
}

/// A uniform buffer's entry.
pub fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    fragment_entry(
        binding,
        wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
    )
}

/// A float texture's entry (`filterable` false for one read by `textureLoad` alone, such as
/// rgba32float on a device without float32 filtering).
pub fn texture_entry(
    binding: u32,
    dimension: wgpu::TextureViewDimension,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    fragment_entry(
        binding,
        wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: dimension,
            multisampled: false,
        },
    )
}

/// The image of an rgba32float or rgba16float texture, read back (blocks; not on the web).
pub fn texture_image(gpu: &Gpu, texture: &wgpu::Texture) -> HdrImage {
    let (bytes, row) = read_texture(gpu, texture);
    let size = texture.size();
    let (w, h) = (size.width as usize, size.height as usize);
    let f16 = texture.format() == wgpu::TextureFormat::Rgba16Float;
    let mut image = HdrImage::new(w, h);
    for y in 0..h {
        let line = &bytes[y * row as usize..];
        for x in 0..w {
            let c: [f32; 3] = if f16 {
                let t: &[u16] = bytemuck::cast_slice(&line[x * 8..x * 8 + 8]);
                [half_to_f32(t[0]), half_to_f32(t[1]), half_to_f32(t[2])]
            } else {
                let t: &[f32] = bytemuck::cast_slice(&line[x * 16..x * 16 + 16]);
                [t[0], t[1], t[2]]
            };
            image.set(x, y, Rgb::new(c[0] as f64, c[1] as f64, c[2] as f64));
        }
    }
    image
}

/// An IEEE half's value.
fn half_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let e = ((h >> 10) & 0x1f) as i32;
    let m = (h & 0x3ff) as f32;
    sign * match e {
        0 => m * 2f32.powi(-24),
        31 => f32::INFINITY,
        _ => (1.0 + m / 1024.0) * 2f32.powi(e - 15),
    }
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

#[cfg(test)]
mod tests {
    use super::half_to_f32;

    #[test]
    fn halves_decode() {
        assert_eq!(half_to_f32(0x3c00), 1.0);
        assert_eq!(half_to_f32(0xc000), -2.0);
        assert_eq!(half_to_f32(0x7bff), 65504.0);
        assert_eq!(half_to_f32(0x0001), 2f32.powi(-24));
    }
}

/// Records `encode` into one command buffer, submits it and waits: the wall-clock time (ms)
/// from recording to completion, or None where the device was lost. On lavapipe the wall time
/// of a submitted frame is its GPU time (timestamp queries there read far too little once
/// another renderer has run on the device). Native only: a page must not block.
pub fn timed(gpu: &Gpu, label: &str, encode: impl FnOnce(&mut wgpu::CommandEncoder)) -> Option<f64> {
    let start = std::time::Instant::now();
    let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
    encode(&mut enc);
    gpu.queue.submit([enc.finish()]);
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).ok()?;
    Some(start.elapsed().as_secs_f64() * 1e3)
}
