//! dobashi2002, the paper's path as one compute pass (`dobashi2002/fused.wgsl`): per pixel,
//! the sampling planes back to front, each slab's smooth part from the cumulative table and its
//! sharp part averaged over the sub-planes the rule gives.

use super::{ComputePass, Ctx, PER_PIXEL_BINDINGS};

pub(super) fn source() -> (&'static str, String) {
    (
        "dobashi2002/fused.wgsl",
        format!("{}\n{}", include_str!("../../occluders.wgsl"), include_str!("../../dobashi2002/fused.wgsl")),
    )
}

pub(super) fn build(ctx: &Ctx) -> ComputePass {
    ComputePass::new(ctx, "render", &[], &PER_PIXEL_BINDINGS)
}
