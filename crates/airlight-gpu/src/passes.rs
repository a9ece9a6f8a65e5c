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
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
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
    })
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
