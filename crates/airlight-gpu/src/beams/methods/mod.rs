//! The scattering pass of each light-beam method, one module each, behind [`Scattering`]:
//!
//! - `fused.rs`: dobashi2002's paper path, one compute pass over each pixel's sampling planes
//!   and sub-planes (`dobashi2002/fused.wgsl`);
//! - `planes.rs`: the same mathematics as the paper's hardware pipeline, blended full-screen
//!   draws (`dobashi2002/planes.wgsl`);
//! - `intervals.rs`: dobashi2002's lit-interval path (ours; the interactive and high presets),
//!   on every pixel or on an adaptive subset (`dobashi2002/adaptive.rs`);
//! - `raymarch.rs`: the modern peer, uniform or equiangular steps;
//! - `baselines.rs`: the paper's predecessor (Dobashi et al. 2000) and interleaved sampling;
//! - `trivial.rs`: no scattering, the benchmarks' yardstick.
//!
//! A module says which WGSL its kernel needs (`source`) and builds its pass from what the frame
//! offers ([`Ctx`]); `scattering.rs` owns the rest of the frame (the camera pass, the uniforms,
//! dobashi2002's lattice and per-slab passes, the image, the timestamps).
//!
//! Uses: `beams`, `stats`; used by: `beams`, `beams::methods::dobashi2000`,
//! `beams::methods::dobashi2002`, `beams::methods::dobashi2002::fused`,
//! `beams::methods::dobashi2002::intervals`, `beams::methods::dobashi2002::planes`,
//! `beams::methods::raymarch`, `beams::methods::trivial`, `beams::scattering`.

mod dobashi2000;
pub mod dobashi2002;
pub(crate) mod raymarch;
mod trivial;

use dobashi2002::{fused, intervals, planes};

use super::{Kernel, Settings};
use crate::Gpu;

/// What a method's pass is built from.
pub(crate) struct Ctx<'a> {
    pub(crate) gpu: &'a Gpu,
    /// The module of the method's [`source`], after the shader library and `beams.wgsl`.
    pub(crate) module: &'a wgpu::ShaderModule,
    /// The bindings the frame offers (`beams.wgsl`'s numbers): the uniforms, the scene's
    /// buffers, the camera targets, the image (9), and where they exist dobashi2002's per-slab
    /// m_k and lattice (11, 12), the occluders (17, 18), the lit-interval knobs (19) and the shadow
    /// faces' min/max pyramid (21).
    pub(crate) offered: Vec<wgpu::BindGroupEntry<'a>>,
    pub(crate) settings: &'a Settings,
    pub(crate) kernel: Kernel,
    pub(crate) size: (u32, u32),
    /// The per-plane buffers hold this many planes.
    pub(crate) plane_capacity: u32,
    /// The scattering uniform (binding 0) and the image (binding 9).
    pub(crate) params: &'a wgpu::Buffer,
    pub(crate) out: &'a wgpu::Buffer,
}

impl Ctx<'_> {
    /// The module's compute pipeline at `entry`, with pipeline-overridable `constants` (counted).
    pub(crate) fn compute(&self, label: &str, entry: &str, constants: &[(&str, f64)]) -> wgpu::ComputePipeline {
        crate::stats::compute_pipeline(
            &self.gpu.device,
            &wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: self.module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
                cache: None,
            },
        )
    }

    /// The offered entries whose bindings are in `used` (the layout of an entry point is
    /// derived from the bindings it reads), and `extra`.
    pub(crate) fn entries<'b>(
        &'b self,
        used: &[u32],
        extra: &[wgpu::BindGroupEntry<'b>],
    ) -> Vec<wgpu::BindGroupEntry<'b>> {
        self.offered.iter().filter(|e| used.contains(&e.binding)).cloned().chain(extra.iter().cloned()).collect()
    }

    /// A bind group for `pipeline`'s layout of these entries.
    pub(crate) fn bind(
        &self,
        label: &str,
        layout: &wgpu::BindGroupLayout,
        entries: &[wgpu::BindGroupEntry],
    ) -> wgpu::BindGroup {
        self.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries })
    }
}

/// A method's scattering pass, built once per group of settings.
pub(crate) trait Scattering: wgpu::WasmNotSendSync {
    /// Records the pass into `enc` after the camera pass; `stamp`: the frame's closing
    /// timestamp. False where nothing was recorded: the planes pipeline, whose draws wait on a
    /// read-back ([`Scattering::planes`]).
    fn encode(&self, enc: &mut wgpu::CommandEncoder, stamp: Option<wgpu::ComputePassTimestampWrites>) -> bool;

    /// The planes pipeline, which a frame drives itself.
    fn planes(&self) -> Option<&planes::PlanesPass> {
        None
    }

    /// How many pixels the last frame computed, where the pass computes a subset (read back).
    fn computed(&self, _gpu: &Gpu) -> Option<u64> {
        None
    }
}

/// The kernel's WGSL (after the shader library and `beams.wgsl`) and its label.
pub(crate) fn source(kernel: Kernel, s: &Settings) -> (&'static str, String) {
    match kernel {
        Kernel::Dobashi2002 if s.intervals.is_some() => intervals::source(s),
        Kernel::Dobashi2002 => fused::source(),
        Kernel::Dobashi2002Planes => planes::source(),
        Kernel::Raymarch { .. } => raymarch::source(),
        Kernel::Dobashi2000 { .. } | Kernel::Interleaved { .. } => dobashi2000::source(),
        Kernel::Trivial => trivial::source(),
    }
}

/// The method's pass.
pub(crate) fn build(ctx: &Ctx) -> Box<dyn Scattering> {
    match ctx.kernel {
        Kernel::Dobashi2002 if ctx.settings.intervals.is_some() => intervals::build(ctx),
        Kernel::Dobashi2002 => Box::new(fused::build(ctx)),
        Kernel::Dobashi2002Planes => Box::new(planes::build(ctx)),
        Kernel::Raymarch { equiangular, .. } => Box::new(raymarch::build(ctx, equiangular)),
        Kernel::Dobashi2000 { .. } | Kernel::Interleaved { .. } => Box::new(dobashi2000::build(ctx)),
        Kernel::Trivial => Box::new(trivial::build(ctx)),
    }
}

/// One compute kernel over the image's pixels (8 x 8 a workgroup), and for the 2000-style
/// baselines a second one (the interleaving filter) after it.
pub(crate) struct ComputePass {
    pub(crate) pipeline: wgpu::ComputePipeline,
    pub(crate) bind: wgpu::BindGroup,
    pub(crate) then: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    pub(crate) size: (u32, u32),
    /// Kept alive for the bind groups.
    pub(crate) _keep: Option<wgpu::Buffer>,
}

impl ComputePass {
    /// `entry` of the module with `constants`, bound to the offered entries in `used`.
    pub(crate) fn new(ctx: &Ctx, entry: &str, constants: &[(&str, f64)], used: &[u32]) -> ComputePass {
        let pipeline = ctx.compute(ctx.kernel.name(), entry, constants);
        let bind = ctx.bind(ctx.kernel.name(), &pipeline.get_bind_group_layout(0), &ctx.entries(used, &[]));
        ComputePass { pipeline, bind, then: None, size: ctx.size, _keep: None }
    }
}

impl Scattering for ComputePass {
    fn encode(&self, enc: &mut wgpu::CommandEncoder, stamp: Option<wgpu::ComputePassTimestampWrites>) -> bool {
        let (w, h) = self.size;
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("scattering"), timestamp_writes: stamp });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        if let Some((p, bg)) = &self.then {
            pass.set_pipeline(p);
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        true
    }
}

/// What the paper's per-pixel kernels read (dobashi2002's fused path, raymarch, the baselines):
/// every offered binding but the lit-interval knobs.
pub(crate) const PER_PIXEL_BINDINGS: [u32; 17] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 15, 16, 17, 18];

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// The bindings (`@binding` numbers) the entry point `entry` of `source` reads or writes,
    /// from naga's analysis of the module (as wgpu derives a pipeline's layout from them).
    fn used_bindings(source: &str, entry: &str) -> BTreeSet<u32> {
        let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
        let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{entry}: {e:?}"));
        let index = module.entry_points.iter().position(|e| e.name == entry).unwrap_or_else(|| panic!("no {entry}"));
        let uses = info.get_entry_point(index);
        module
            .global_variables
            .iter()
            .filter(|(h, _)| !uses[*h].is_empty())
            .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.binding))
            .collect()
    }

    fn module_of(kernel: Kernel, s: &Settings) -> String {
        format!(
            "{}\n{}\n{}",
            super::super::camera_pass::shader_library(),
            super::super::scattering::KERNEL_LIBRARY,
            source(kernel, s).1
        )
    }

    /// The binding lists the methods bind by are the bindings their entry points use: a list
    /// that named one the entry point does not use, or missed one it does, would fail wgpu's
    /// validation when the pipeline is bound; this says which, before a GPU is asked.
    #[test]
    fn binding_lists_are_the_entry_points_bindings() {
        let set = |l: &[u32]| l.iter().copied().collect::<BTreeSet<u32>>();
        let d2002 = Settings::default();
        let intervals = dobashi2002::quality::Quality::Interactive.settings();
        let volumes = Settings {
            intervals: intervals.intervals.map(|i| dobashi2002::quality::IntervalSettings {
                visibility: dobashi2002::quality::Visibility::ShadowVolumes,
                ..i
            }),
            ..intervals
        };
        let raymarch = Kernel::Raymarch { steps: 8, jitter: false, equiangular: false };
        let baseline = Kernel::Dobashi2000 { planes: 8, lattice: [0, 0], eight_bit: false };
        // Exact lists: every binding listed is used.
        for (what, source, entry, list) in [
            ("fused", module_of(Kernel::Dobashi2002, &d2002), "render", set(&PER_PIXEL_BINDINGS[..])),
            (
                "intervals",
                module_of(Kernel::Dobashi2002, &intervals),
                "render_intervals",
                set(&intervals::MAP_BINDINGS),
            ),
            (
                "intervals, shadow volumes",
                module_of(Kernel::Dobashi2002, &volumes),
                "render_intervals",
                set(&intervals::VOLUME_BINDINGS),
            ),
            ("trivial", module_of(Kernel::Trivial, &d2002), "render", set(&trivial::TRIVIAL_BINDINGS)),
            ("planes draws", module_of(Kernel::Dobashi2002Planes, &d2002), "plane_fs", set(&planes::DRAW_BINDINGS)),
            (
                "lattice",
                module_of(Kernel::Dobashi2002, &d2002),
                "lattice_pass",
                set(&super::super::scattering::LATTICE_BINDINGS),
            ),
            (
                "per-slab rule",
                module_of(Kernel::Dobashi2002, &d2002),
                "slab_rule",
                set(&super::super::scattering::SLAB_RULE_BINDINGS),
            ),
        ] {
            let used = used_bindings(&source, entry);
            // The fused kernel does not write the baselines' side buffer (10).
            let list: BTreeSet<u32> = list.into_iter().filter(|b| !(what == "fused" && *b == 10)).collect();
            let fragment_and_vertex = match what {
                "planes draws" => used.union(&used_bindings(&source, "plane_vs")).copied().collect(),
                _ => used,
            };
            assert_eq!(fragment_and_vertex, list, "{what}: the bindings {entry} uses against its list");
        }
        // Lists shared by kernels that bind what is offered of them: each uses no binding
        // outside its list.
        for (what, source, entry, list) in [
            ("raymarch", module_of(raymarch, &d2002), "render", set(&PER_PIXEL_BINDINGS)),
            ("baselines", module_of(baseline, &d2002), "render", set(&PER_PIXEL_BINDINGS)),
            (
                "planes pre-pass",
                module_of(Kernel::Dobashi2002Planes, &d2002),
                "plane_prepass",
                set(&planes::DRAW_BINDINGS).into_iter().chain([14]).collect(),
            ),
        ] {
            let used = used_bindings(&source, entry);
            assert!(
                used.is_subset(&list),
                "{what}: {entry} uses {:?} outside its list",
                used.difference(&list).collect::<Vec<_>>()
            );
        }
    }
}
