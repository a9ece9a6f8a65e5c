//! dobashi2002's lit-interval path (ours; `dobashi2002/intervals.wgsl`): exact shadowed runs
//! from the primitives' shadow volumes through the BVH, each lit run integrated by the
//! cumulative table with one lookup per boundary, sub-pieces only where the illumination
//! varies. On every pixel (`coarse` 1), or on an adaptive subset of them (`crate::adaptive`,
//! `dobashi2002/adaptive.wgsl`). Its counters are a pipeline-overridable constant, so the timed
//! pipeline carries no counting code.

use super::{ComputePass, Ctx, Scattering};
use crate::adaptive::AdaptivePasses;

/// The bindings the lit-interval kernel reads (its layout is derived from them).
pub(super) const INTERVAL_BINDINGS: [u32; 13] = [0, 1, 2, 4, 5, 7, 8, 9, 15, 16, 17, 18, 19];

pub(super) fn source() -> (&'static str, String) {
    (
        "dobashi2002/intervals.wgsl",
        format!(
            "{}\n{}\n{}\n{}",
            include_str!("../../occluders.wgsl"),
            include_str!("../../dobashi2002/fused.wgsl"),
            include_str!("../../dobashi2002/intervals.wgsl"),
            include_str!("../../dobashi2002/adaptive.wgsl")
        ),
    )
}

pub(super) fn build(ctx: &Ctx) -> Box<dyn Scattering> {
    let constants = [("COUNTERS", if ctx.settings.counters { 1.0 } else { 0.0 })];
    let coarse = ctx.settings.intervals.map_or(1, |i| i.coarse.max(1));
    if coarse > 1 {
        let entries = ctx.entries(&INTERVAL_BINDINGS, &[]);
        Box::new(AdaptivePasses::new(&ctx.gpu.device, ctx.module, &entries, &constants, ctx.size, coarse))
    } else {
        Box::new(ComputePass::new(ctx, "render_intervals", &constants, &INTERVAL_BINDINGS))
    }
}

impl Scattering for AdaptivePasses {
    fn encode(&self, enc: &mut wgpu::CommandEncoder, stamp: Option<wgpu::ComputePassTimestampWrites>) -> bool {
        AdaptivePasses::encode(self, enc, stamp);
        true
    }

    fn computed(&self, gpu: &crate::Gpu) -> Option<u64> {
        Some(AdaptivePasses::computed(self, gpu))
    }
}
