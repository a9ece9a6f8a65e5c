//! dobashi2002 as the paper's hardware pipeline (`dobashi2002/planes.wgsl`): the same
//! mathematics as the fused pass, drawn as one additively blended full-screen triangle per plane
//! and sub-plane into a float target (needs float32 blending), copied to the image. A pre-pass
//! finds each slab's largest m_k, read back so that only the draws some pixel needs are issued.
//!
//! Uses: `beams::methods`, `passes`, `readback`, `shader`; used by: `beams::methods::dobashi2002`.

use crate::beams::methods::{Ctx, Scattering};
use crate::readback::read_buffer;
use crate::Gpu;

/// The bindings the draws read: the frame's, dobashi2002's and the per-pixel budgets (13); the
/// pre-pass also writes the largest m_k per slab (14).
pub(in crate::beams::methods) const DRAW_BINDINGS: [u32; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 12, 13, 15, 16, 17, 18];

pub(in crate::beams::methods) fn source() -> (&'static str, String) {
    (
        "dobashi2002/planes.wgsl",
        format!("{}\n{}\n{}", crate::shader::OCCLUDERS, include_str!("fused.wgsl"), include_str!("planes.wgsl")),
    )
}

/// The pipelines, their bindings and the target.
pub(crate) struct PlanesPass {
    pipeline: wgpu::RenderPipeline,
    bind: wgpu::BindGroup,
    target: wgpu::Texture,
    prepass: wgpu::ComputePipeline,
    prepass_bind: wgpu::BindGroup,
    /// Largest m_k per slab (atomic, cleared each frame; read back).
    slab_draws: wgpu::Buffer,
    _budgets: wgpu::Buffer,
    size: (u32, u32),
}

pub(in crate::beams::methods) fn build(ctx: &Ctx) -> PlanesPass {
    let d = &ctx.gpu.device;
    let (w, h) = ctx.size;
    let target = crate::passes::render_target(d, "planes accumulation", (w, h), wgpu::TextureFormat::Rgba32Float);
    let add = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    let pipeline = crate::passes::fullscreen_pipeline(
        d,
        ctx.module,
        "dobashi2002 planes",
        ("plane_vs", "plane_fs"),
        wgpu::TextureFormat::Rgba32Float,
        Some(wgpu::BlendState { color: add, alpha: add }),
    );
    let budgets = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("sub-plane budget per pixel"),
        size: 4 * w as u64 * h as u64,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let slab_draws = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("largest m_k per slab"),
        size: 4 * ctx.plane_capacity as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let budgets_entry = wgpu::BindGroupEntry { binding: 13, resource: budgets.as_entire_binding() };
    let draws_entry = wgpu::BindGroupEntry { binding: 14, resource: slab_draws.as_entire_binding() };
    let bind = ctx.bind(
        "dobashi2002 planes",
        &pipeline.get_bind_group_layout(0),
        &ctx.entries(&DRAW_BINDINGS, std::slice::from_ref(&budgets_entry)),
    );
    let prepass = ctx.compute("dobashi2002 planes pre-pass", "plane_prepass", &[]);
    let prepass_bind = ctx.bind(
        "dobashi2002 planes pre-pass",
        &prepass.get_bind_group_layout(0),
        &ctx.entries(&DRAW_BINDINGS, &[budgets_entry, draws_entry]),
    );
    PlanesPass { pipeline, bind, target, prepass, prepass_bind, slab_draws, _budgets: budgets, size: ctx.size }
}

impl Scattering for PlanesPass {
    fn encode(&self, _: &mut wgpu::CommandEncoder, _: Option<wgpu::ComputePassTimestampWrites>) -> bool {
        false
    }

    fn planes(&self) -> Option<&PlanesPass> {
        Some(self)
    }
}

impl PlanesPass {
    /// The pre-pass, submitted with what `enc` holds, its per-slab draw counts read back, then
    /// the draws of `n_planes` slabs of at most `cap` sub-planes in a new encoder (returned),
    /// closing with `stamp` and copying the target into `out` (rows `padded_row` bytes apart).
    pub(crate) fn record(
        &self,
        gpu: &Gpu,
        mut enc: wgpu::CommandEncoder,
        (n_planes, cap): (u32, u32),
        stamp: Option<&wgpu::QuerySet>,
        (out, padded_row): (&wgpu::Buffer, u64),
    ) -> wgpu::CommandEncoder {
        let (w, h) = self.size;
        enc.clear_buffer(&self.slab_draws, 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("planes pre-pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.prepass);
            pass.set_bind_group(0, &self.prepass_bind, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        gpu.queue.submit([enc.finish()]);
        let bytes = read_buffer(gpu, &self.slab_draws);
        let m_k: Vec<u32> = bytemuck::cast_slice::<u8, u32>(&bytes).to_vec();
        enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dobashi2002 planes") });
        let view = self.target.create_view(&Default::default());
        {
            let timestamps = stamp.map(|set| wgpu::RenderPassTimestampWrites {
                query_set: set,
                beginning_of_pass_write_index: None,
                end_of_pass_write_index: Some(1),
            });
            let mut pass = crate::passes::clear_pass(&mut enc, &view, "sampling planes", timestamps);
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind, &[]);
            // The surface first, then the planes back to front, each sub-plane a draw;
            // only the sub-planes some pixel of the slab uses.
            let surface = n_planes * cap;
            pass.draw(0..3, surface..surface + 1);
            for k in (0..n_planes).rev() {
                for j in (0..m_k[k as usize].min(cap)).rev() {
                    pass.draw(0..3, k * cap + j..k * cap + j + 1);
                }
            }
        }
        crate::passes::copy_to_buffer(&mut enc, &self.target, out, padded_row);
        enc
    }
}
