//! The fragment path's draws ([`super::fragment`], [`super::fragment_space`]): whether a device
//! draws into a format, the textures the passes draw into, and full-screen triangles drawn by a
//! fragment shader into them.
//!
//! Uses: `passes`; used by: `sky`, `sky::fragment`, `sky::fragment_space`.

use crate::Gpu;

/// Whether `gpu` can draw into `format` textures.
pub(super) fn renderable(gpu: &Gpu, format: wgpu::TextureFormat) -> bool {
    gpu.adapter.get_texture_format_features(format).allowed_usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
}

/// A 2D texture of `size` that passes draw into (where the device can) and read.
pub(super) fn target(gpu: &Gpu, label: &str, size: [u32; 3], format: wgpu::TextureFormat) -> wgpu::Texture {
    let drawn =
        if renderable(gpu, format) { wgpu::TextureUsages::RENDER_ATTACHMENT } else { wgpu::TextureUsages::COPY_DST };
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: size[2] },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: drawn | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// A pipeline of full-screen triangles drawing `fs` of `module` into `formats`.
pub(super) fn pipeline(
    d: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    fs: &str,
    formats: &[wgpu::TextureFormat],
) -> wgpu::RenderPipeline {
    let targets: Vec<Option<wgpu::ColorTargetState>> = formats
        .iter()
        .map(|&format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL }))
        .collect();
    crate::passes::fullscreen_pipeline_into(d, module, fs, ("full_screen_vs", fs), Some(layout), &targets)
}

/// One full-screen draw of `pipeline` into `views`, its fragments limited to the `[0, w) x
/// [0, h)` texels of the targets where `within` is `Some([w, h])` (a dragged sun's smaller
/// table); the rest is cleared.
pub(super) fn draw(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    views: &[&wgpu::TextureView],
    p: &wgpu::RenderPipeline,
    bind: &wgpu::BindGroup,
    within: Option<[u32; 2]>,
) {
    let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = views
        .iter()
        .map(|view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    crate::passes::fullscreen_draw(enc, label, &attachments, None, p, bind, within);
}
