//! The paper's baselines (`planes2000.wgsl`): its predecessor (Dobashi et al. 2000:
//! uniform planes, the smooth part on an M x N lattice, optionally in 8 bits) and interleaved
//! sampling (Keller and Heidrich 2001: the planes' offsets interleaved over a k x k pixel
//! pattern). The kernel writes its in-scattered light to a side buffer; a second one (the
//! interleaving filter, k x k) adds it to the image.
//!
//! Uses: `beams::methods`; used by: `beams::methods`.

use super::{ComputePass, Ctx, PER_PIXEL_BINDINGS};

pub(super) fn source() -> (&'static str, String) {
    ("dobashi2000/planes2000.wgsl", include_str!("planes2000.wgsl").to_string())
}

pub(super) fn build(ctx: &Ctx) -> ComputePass {
    let (w, h) = ctx.size;
    let side = ctx.gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("in-scattered light"),
        size: (w as u64) * (h as u64) * 16,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let side_entry = wgpu::BindGroupEntry { binding: 10, resource: side.as_entire_binding() };
    let pipeline = ctx.compute(ctx.kernel.name(), "render", &[]);
    let entries = ctx.entries(&PER_PIXEL_BINDINGS, std::slice::from_ref(&side_entry));
    let bind = ctx.bind(ctx.kernel.name(), &pipeline.get_bind_group_layout(0), &entries);
    let filter = ctx.compute("interleaving filter", "resolve", &[]);
    let filter_bind = ctx.bind(
        "interleaving filter",
        &filter.get_bind_group_layout(0),
        &[
            wgpu::BindGroupEntry { binding: 0, resource: ctx.params.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 9, resource: ctx.out.as_entire_binding() },
            side_entry.clone(),
        ],
    );
    ComputePass { pipeline, bind, then: Some((filter, filter_bind)), size: ctx.size, _keep: Some(side) }
}
