//! dobashi2002's lit-interval path (ours; `dobashi2002/intervals.wgsl`): lit runs from the
//! shadow maps' min/max pyramid (`map_walk.wgsl`) or, as a check, from the primitives' shadow
//! volumes through the BVH (`shadow_volumes.wgsl`), each lit run integrated by the cumulative
//! table with one lookup per boundary, sub-pieces only where the illumination varies. On every
//! pixel (`coarse` 1), or on an adaptive subset of them (`adaptive.rs`,
//! `adaptive.wgsl`). Its counters are a pipeline-overridable constant, so the timed
//! pipeline carries no counting code.
//!
//! Uses: `beams`, `beams::methods`, `beams::methods::dobashi2002::adaptive`,
//! `beams::methods::dobashi2002::quality`, `shader`; used by: `beams::methods::dobashi2002`.

use super::adaptive::AdaptivePasses;
use super::quality::{Boundaries, Visibility};
use crate::beams::methods::{ComputePass, Ctx, Scattering};
use crate::beams::Settings;

/// The bindings the lit-interval kernel reads with visibility from the shadow maps (the faces,
/// their distance maps, and the pyramid with the primitive-ID maps: 3, 6, 21; the BVH and
/// primitives for the boundaries' exact shadow rays and clips: 17, 18); its layout is derived
/// from them.
pub(in crate::beams::methods) const MAP_BINDINGS: [u32; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 15, 16, 17, 18, 19, 21];
/// ... and from the shadow volumes (the BVH and primitives: 17, 18).
pub(in crate::beams::methods) const VOLUME_BINDINGS: [u32; 13] = [0, 1, 2, 4, 5, 7, 8, 9, 15, 16, 17, 18, 19];

fn visibility(s: &Settings) -> Visibility {
    s.intervals.map_or(Visibility::ShadowMaps, |i| i.visibility)
}

pub(in crate::beams::methods) fn source(s: &Settings) -> (&'static str, String) {
    let lit = match visibility(s) {
        Visibility::ShadowMaps => concat!(include_str!("map_walk.wgsl"), "\n", include_str!("boundary_blocks.wgsl")),
        Visibility::ShadowVolumes => include_str!("shadow_volumes.wgsl"),
    };
    (
        "dobashi2002/intervals.wgsl",
        format!(
            "{}\n{}\n{}\n{}\n{}\n{}\n{}",
            crate::shader::OCCLUDERS,
            include_str!("fused.wgsl"),
            include_str!("intervals.wgsl"),
            include_str!("sub_pieces.wgsl"),
            include_str!("shadow_clip.wgsl"),
            lit,
            include_str!("adaptive.wgsl")
        ),
    )
}

pub(in crate::beams::methods) fn build(ctx: &Ctx) -> Box<dyn Scattering> {
    // The counters, and whether the clip of the boundary blocks is compiled in at all (it is
    // the kernel's largest optional part).
    // (Declared by map_walk.wgsl alone: the shadow volumes' kernel has no boundary blocks.)
    let clip = ctx.settings.intervals.is_some_and(|i| i.boundaries == Boundaries::Clipped);
    let mut constants = vec![("COUNTERS", ctx.settings.counters.code())];
    if visibility(ctx.settings) == Visibility::ShadowMaps {
        constants.push(("CLIP_EDGES", if clip { 1.0 } else { 0.0 }));
    }
    let coarse = ctx.settings.intervals.map_or(1, |i| i.coarse.max(1));
    let bindings: &[u32] = match visibility(ctx.settings) {
        Visibility::ShadowMaps => &MAP_BINDINGS,
        Visibility::ShadowVolumes => &VOLUME_BINDINGS,
    };
    if coarse > 1 {
        let entries = ctx.entries(bindings, &[]);
        Box::new(AdaptivePasses::new(&ctx.gpu.device, ctx.module, &entries, &constants, ctx.size, coarse))
    } else {
        Box::new(ComputePass::new(ctx, "render_intervals", &constants, bindings))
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
