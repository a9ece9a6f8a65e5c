//! dobashi2002, the paper's path as one compute pass (`dobashi2002/fused.wgsl`): per pixel,
//! the sampling planes back to front, each slab's smooth part from the cumulative table and its
//! sharp part averaged over the sub-planes the rule gives.
//!
//! Uses: `beams::methods`, `shader`; used by: `beams::methods::dobashi2002`.

use crate::beams::methods::{ComputePass, Ctx, PER_PIXEL_BINDINGS};

pub(in crate::beams::methods) fn source() -> (&'static str, String) {
    ("dobashi2002/fused.wgsl", format!("{}\n{}", crate::shader::OCCLUDERS, include_str!("fused.wgsl")))
}

pub(in crate::beams::methods) fn build(ctx: &Ctx) -> ComputePass {
    ComputePass::new(ctx, "render", &[], &PER_PIXEL_BINDINGS)
}
