//! No scattering (`trivial.wgsl`): the same camera pass, bindings and dispatch, writing each
//! pixel's attenuated surface radiance. The yardstick the benchmarks divide by.
//!
//! Uses: `beams::methods`; used by: `beams::methods`.

use super::{ComputePass, Ctx};

pub(super) fn source() -> (&'static str, String) {
    ("trivial/trivial.wgsl", include_str!("trivial.wgsl").to_string())
}

/// The bindings it reads: the uniforms, the camera targets, the image, the sky and the air.
pub(super) const TRIVIAL_BINDINGS: [u32; 7] = [0, 1, 7, 8, 9, 15, 16];

pub(super) fn build(ctx: &Ctx) -> ComputePass {
    ComputePass::new(ctx, "render", &[], &TRIVIAL_BINDINGS)
}
