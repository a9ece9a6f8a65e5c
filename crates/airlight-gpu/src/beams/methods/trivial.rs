//! No scattering (`trivial.wgsl`): the same camera pass, bindings and dispatch, writing each
//! pixel's attenuated surface radiance. The yardstick the benchmarks divide by.

use super::{ComputePass, Ctx};

pub(super) fn source() -> (&'static str, String) {
    ("trivial.wgsl", include_str!("../../trivial.wgsl").to_string())
}

pub(super) fn build(ctx: &Ctx) -> ComputePass {
    ComputePass::new(ctx, "render", &[], &[0, 1, 7, 8, 9, 15, 16])
}
