//! The sky's compute stages (one entry point of its module with its bind group), the passes
//! built of them (the table of view directions; the nodes from space), the sky's WGSL
//! (`sky.wgsl`, `view_table.wgsl`, `space.wgsl`, `storage.wgsl`, `textures.wgsl`), and what a
//! moved sun changes in both paths' tables (a dragged sun's sizes and uniform).
//!
//! Uses the shared shader pieces (`crate::shader`) and the pipeline counters (`crate::stats`);
//! used by the renderer (`renderer.rs`) and the fragment passes (`fragment.rs`).
//!
//! Uses: `shader`, `sky::params`, `stats`; used by: `sky`, `sky::fragment`, `sky::fragment_space`,
//! `sky::renderer`.

use super::params::SkyParams;
use crate::Gpu;
use airlight_core::atmosphere::Sun;
use glam::DVec3;

/// One compute entry point of the sky's module, with its bind group (labelled by the entry).
pub(super) struct Stage {
    pub(super) pipeline: wgpu::ComputePipeline,
    pub(super) bind: wgpu::BindGroup,
    pub(super) entry: &'static str,
}

impl Stage {
    pub(super) fn new(
        d: &wgpu::Device,
        module: &wgpu::ShaderModule,
        entry: &'static str,
        entries: &[wgpu::BindGroupEntry],
    ) -> Stage {
        let pipeline = crate::stats::compute_pipeline(
            d,
            &wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: None,
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            },
        );
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(entry),
            layout: &pipeline.get_bind_group_layout(0),
            entries,
        });
        Stage { pipeline, bind, entry }
    }

    /// A compute pass of its own dispatching `groups` workgroups.
    pub(super) fn dispatch(&self, enc: &mut wgpu::CommandEncoder, groups: [u32; 3]) {
        let mut pass = self.pass(enc);
        pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
    }

    pub(super) fn pass<'e>(&self, enc: &'e mut wgpu::CommandEncoder) -> wgpu::ComputePass<'e> {
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(self.entry), timestamp_writes: None });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass
    }
}

pub(super) fn entry(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() }
}

/// The texels of a dragged sun's table of view directions (azimuths, rows per half), the full
/// table having `size`: half the azimuths and a quarter of the rows, an eighth of the texels
/// (16 x 64 of the default 32 x 256). Half of each (docs/results.md, "A moved sun": 4.9e-4
/// against 2.5e-4 energy-weighted at sunset) left the dragged frame at 720x480 1.36-1.52x a
/// steady frame beside it (sunset, sky-noon, twilight; two runs of 15 frames, medians), where
/// the steady frame is some 10 ms; an eighth, 1.00-1.39x in the same runs, the dragged sunset
/// 5.0e-4 energy-weighted and 4.9e-4 per pixel from a frame built for the new sun
/// (tests/camera_moves.rs; 3.9e-4 and 3.0e-4 with half of each, both at half the slabs).
pub(super) fn drag_size(size: [u32; 2]) -> [u32; 2] {
    [(size[0] / 2).max(2), (size[1] / 4).max(2)]
}

/// The slabs on the longest ray of a dragged sun's table of view directions (from the ground;
/// the pixels read the table only, so only the table sees them), the still table having `n`:
/// half, at least 8. At 720x480 a steady frame from the ground is some 10 ms, so even the
/// quarter-size table (`drag_size`) left a dragged sunset 1.55x a steady frame beside it; with
/// half the slabs 1.31-1.47x (twilight 1.22-1.53x, sky-noon 1.46-1.54x; at 1280x720 1.13-1.25x),
/// and the dragged frame 3.9e-4 energy-weighted and 3.0e-4 per pixel from a frame built for the
/// new sun (tests/camera_moves.rs; 1.2e-4 and 9.0e-5 with every slab).
pub(super) fn drag_slabs(n: u32) -> u32 {
    (n / 2).max(8).min(n)
}

/// The nodes of a dragged sun's table of rays from space (the table having `size` nodes,
/// azimuths x rows): half of each, a quarter of the nodes. Its frame's cells also pass the tiers'
/// tests more easily (`sky/space.wgsl`, `space_tolerance`), so that few of its pixels integrate.
/// (Measured at 720x480 on `earth-from-space`, 15 frames a run, the frame after a move against a
/// steady frame beside it, medians: 1.41-1.52x with half the azimuths and every row, the tests
/// as a still frame's (before); with the slack 1.25-1.37x, and 1.17-1.36x with half of each as
/// here, three, five and five runs; at 1920x1080 0.97x and 0.89-1.05x. docs/results.md, "A dragged sun's
/// looser tests". Without the slack, half of each had read 1.80-2.12x: its pixels integrating
/// cost more than its nodes saved.)
pub(super) fn space_drag_size(size: [u32; 2]) -> [u32; 2] {
    size.map(|n| (n / 2).max(2))
}

/// The nodes of a dragged sun's table of rays as its buffer or textures hold them (azimuths,
/// rows of both halves), for a table of `nodes` (the same, both halves' rows): from
/// [`space_drag_size`] per half, so that the nodes drawn are the nodes the uniform names.
pub(super) fn space_drag_nodes(nodes: [u32; 2]) -> [u32; 2] {
    let [a, r] = space_drag_size([nodes[0], nodes[1] / 2]);
    [a, 2 * r]
}

/// The sampling spheres of a dragged sun's frame from space (its nodes' and its integrating
/// pixels'), the still frame having `n`: three quarters, at least 8 (18 of the default 24). At
/// 720x480 the steady frame costs about what the whole table's build does, so half the
/// azimuths alone left the drag's frame 1.73x a steady one beside it there (1.45x at 1280x720);
/// with 18 spheres 1.46-1.59x and 1.29-1.30x, with 16 1.48-1.49x and 1.18-1.25x (docs/results.md,
/// "A dragged sun side by side"). 16 put the dragged frame 1.1e-2 per pixel (relative RMSE) from
/// a frame built for the new sun (tests/camera_moves.rs, whose bound is 1e-2); 18, 3.0e-3.
pub(super) fn space_drag_spheres(n: u32) -> u32 {
    (n * 3 / 4).max(8).min(n)
}

/// An error for a sun whose direction is not a unit vector (what `set_sun` refuses).
pub(super) fn check_sun_direction(sun: &Sun) -> Result<(), String> {
    if !(sun.direction.is_finite() && (sun.direction.length() - 1.0).abs() < 1e-6) {
        return Err(format!("the sun's direction {:?} is not a unit vector", sun.direction));
    }
    Ok(())
}

/// Whether the sun's move from `old` to `new` only turned it about `up`, the camera's zenith
/// (unit): the air and the ground are symmetric about that axis, and both the table of view
/// directions and the table of rays count their azimuths from the sun's side, so their texels
/// stay.
pub(super) fn turned_about_zenith(old: &Sun, new: &Sun, up: DVec3) -> bool {
    new.irradiance == old.irradiance
        && new.angular_radius == old.angular_radius
        && (new.direction.dot(up) - old.direction.dot(up)).abs() <= 1e-12
}

/// `params` as a frame reads them while the table of view directions (`view`) or the table
/// of rays (`space`) holds a dragged sun's: that table's smaller sizes ([`drag_size`],
/// [`space_drag_size`]), its slabs or spheres ([`drag_slabs`], [`space_drag_spheres`]) and,
/// from space, the looser tests (`space_dragged`).
pub(super) fn dragged_params(params: &SkyParams, view: bool, space: bool) -> SkyParams {
    let mut p = *params;
    if view {
        [p.view_azimuths, p.view_rows] = drag_size([params.view_azimuths, params.view_rows]);
        p.n_planes = drag_slabs(params.n_planes);
    }
    if space {
        [p.space_azimuths, p.space_rows] = space_drag_size([params.space_azimuths, params.space_rows]);
        p.n_planes = space_drag_spheres(params.n_planes);
        p.space_dragged = 1;
    }
    p
}

/// The build of the table of view directions, and whether this view's table is built.
pub(super) struct ViewTablePass {
    pub(super) stage: Stage,
    /// Texels per layer: azimuths, rows per half.
    pub(super) size: [u32; 2],
    pub(super) built: std::sync::atomic::AtomicBool,
    /// Whether the texture holds the table of a sun being dragged (`drag_size`'s texels,
    /// `SkyRenderer::set_sun`): the next frame without a move integrates it in full.
    pub(super) dragged: std::sync::atomic::AtomicBool,
    pub(super) _texture: wgpu::Texture,
}

/// From space, every frame: before the pixels, the lists emptied, the spheres integrated at the
/// nodes and which cells interpolate (the table of rays only when its camera position or sun
/// changed); after them, the listed pixels integrated, and the bicubic cells' pixels
/// interpolated, by two indirect dispatches (`sky/storage.wgsl`).
pub(super) struct SpaceNodesPass {
    pub(super) reset: Stage,
    pub(super) nodes: Stage,
    pub(super) cells: Stage,
    pub(super) groups: Stage,
    pub(super) exact: Stage,
    /// The bicubic cells' listed pixels.
    pub(super) cubic: Stage,
    /// Nodes: columns, rows.
    pub(super) size: [u32; 2],
    /// Whether the nodes hang on the camera's position and the sun alone (the table of rays,
    /// `SkySettings::space_table`), not on where it looks: then they are kept between frames.
    pub(super) tabled: bool,
    /// Whether the nodes and cells hold this view's (always false on the pixels' grid).
    pub(super) built: std::sync::atomic::AtomicBool,
    /// Whether they hold a dragged sun's table (`drag_size`'s, `SkyRenderer::set_sun`): the
    /// next frame without a move integrates it in full.
    pub(super) dragged: std::sync::atomic::AtomicBool,
    /// The nodes, the cells, the lists' header (the exact pass's workgroups and count, then the
    /// bicubic pass's) and the listed pixels.
    pub(super) buffers: [wgpu::Buffer; 4],
}

impl SpaceNodesPass {
    pub(super) fn before(&self, enc: &mut wgpu::CommandEncoder) {
        self.reset.dispatch(enc, [1, 1, 1]);
        if !self.built.load(std::sync::atomic::Ordering::Relaxed) {
            self.encode_nodes(enc);
        }
    }

    /// The nodes and the cells (the table of rays kept until the camera or the sun moves).
    pub(super) fn encode_nodes(&self, enc: &mut wgpu::CommandEncoder) {
        // A dragged sun's table: a quarter of the nodes (`SkyRenderer::set_sun`).
        let dragged = self.dragged.load(std::sync::atomic::Ordering::Relaxed);
        let size = if dragged { space_drag_nodes(self.size) } else { self.size };
        let groups = [size[0].div_ceil(8), size[1].div_ceil(8), 1];
        self.nodes.dispatch(enc, groups);
        self.cells.dispatch(enc, groups);
        if self.tabled {
            self.built.store(true, std::sync::atomic::Ordering::Relaxed);
            crate::stats::count_sky_space_table();
        }
    }

    pub(super) fn after(&self, enc: &mut wgpu::CommandEncoder) {
        self.groups.dispatch(enc, [1, 1, 1]);
        self.exact.pass(enc).dispatch_workgroups_indirect(&self.buffers[2], 0);
        self.cubic.pass(enc).dispatch_workgroups_indirect(&self.buffers[2], 16);
    }
}

pub(super) enum Pass {
    Fused { pixels: Stage, view_table: Option<ViewTablePass>, space_nodes: Option<Box<SpaceNodesPass>> },
    Planes { pipeline: wgpu::RenderPipeline, bind: wgpu::BindGroup, target: wgpu::Texture },
}

impl ViewTablePass {
    pub(super) fn encode(&self, enc: &mut wgpu::CommandEncoder) {
        // A dragged sun's table: the texels it integrates (`SkyRenderer::set_sun`).
        let size = if self.dragged.load(std::sync::atomic::Ordering::Relaxed) { drag_size(self.size) } else { self.size };
        self.stage.dispatch(enc, [size[0].div_ceil(8), size[1].div_ceil(8), 2]);
        self.built.store(true, std::sync::atomic::Ordering::Relaxed);
        crate::stats::count_sky_view_table();
    }
}

/// The texel format of the table of view directions: f32 where the device filters it, else f16
/// (relative precision 2^-11, against the table's own error of some 1e-4).
pub(super) fn view_table_format(gpu: &Gpu) -> wgpu::TextureFormat {
    if gpu.features.contains(wgpu::Features::FLOAT32_FILTERABLE) {
        wgpu::TextureFormat::Rgba32Float
    } else {
        wgpu::TextureFormat::Rgba16Float
    }
}

/// The sky's WGSL for the compute passes: physics, the slabs, the table of view directions and
/// the passes (`sky/storage.wgsl`), whose table's texel format (`VIEW_FORMAT` there) is
/// `view_format`, rgba32float or rgba16float.
pub(crate) fn sky_source(view_format: wgpu::TextureFormat) -> String {
    let format_name = if view_format == wgpu::TextureFormat::Rgba32Float { "rgba32float" } else { "rgba16float" };
    format!(
        "{}\n{}\n{}\n{}\n{}",
        crate::shader::physics(),
        include_str!("sky.wgsl"),
        include_str!("view_table.wgsl"),
        include_str!("space.wgsl"),
        include_str!("storage.wgsl").replace("VIEW_FORMAT", format_name)
    )
}

/// The same mathematics for the fragment passes of [`fragment`] (`sky/textures.wgsl`).
pub(super) fn sky_fragment_source() -> String {
    format!(
        "{}\n{}\n{}\n{}\n{}\n{}",
        crate::shader::physics(),
        include_str!("sky.wgsl"),
        include_str!("view_table.wgsl"),
        include_str!("space.wgsl"),
        crate::shader::FULL_SCREEN,
        include_str!("textures.wgsl")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dragged sun's tables fit in the full tables' storage (the fragment passes draw them
    /// under a scissor of that size, which must lie inside the target), and the nodes drawn are
    /// the ones the uniform's per-half sizes name.
    #[test]
    fn dragged_tables_fit_in_the_full_ones() {
        for a in 2..=130u32 {
            for r in 2..=130u32 {
                let [da, dr] = space_drag_size([a, r]);
                assert_eq!(space_drag_nodes([a, 2 * r]), [da, 2 * dr], "{a} x {r}");
                assert!(da <= a && dr <= r && da >= 2 && dr >= 2, "{a} x {r}: {da} x {dr}");
                let [va, vr] = drag_size([a, r]);
                assert!(va <= a && vr <= r && va >= 2 && vr >= 2, "{a} x {r}: {va} x {vr}");
            }
        }
        for n in 1..=512u32 {
            assert!((1..=n).contains(&drag_slabs(n)), "{n} slabs");
            assert!(space_drag_spheres(n) <= n, "{n} spheres");
        }
    }
}
