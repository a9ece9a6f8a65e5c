//! The modern peer (`raymarch.wgsl`): per pixel, N steps over the ray's extent in the
//! medium through the shadow maps, equal in length or, with `equiangular`, equal in the angle
//! seen from each point or spot light (Kulla and Fajardo 2012), a pipeline-overridable constant.
//!
//! Uses: `beams::methods`; used by: `beams::fragment`, `beams::methods`.

use super::{ComputePass, Ctx, PER_PIXEL_BINDINGS};

/// The ray marcher's WGSL, which the fragment path (`beams::fragment`) also compiles.
pub(crate) const SHADER: &str = include_str!("raymarch.wgsl");

pub(super) fn source() -> (&'static str, String) {
    ("raymarch/raymarch.wgsl", SHADER.to_string())
}

pub(super) fn build(ctx: &Ctx, equiangular: bool) -> ComputePass {
    ComputePass::new(ctx, "render", &[("EQUIANGULAR", if equiangular { 1.0 } else { 0.0 })], &PER_PIXEL_BINDINGS)
}
