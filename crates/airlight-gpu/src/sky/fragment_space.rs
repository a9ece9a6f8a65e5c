//! From space on the fragment path ([`super::fragment`], WebGL2): the table of rays
//! (`sky/space.wgsl`) drawn by fragment shaders, and the pixels in three draws.
//!
//! - The table, whenever the camera moved: its nodes, one draw into two rgba32float targets of
//!   `azimuths x 2 rows` texels ((ln S, kind) and (τ, 0); two targets of 16 bytes, within
//!   WebGL2's 32 bytes a sample), and its cells, one draw into an rgba8unorm texture.
//! - The pixels: those that interpolate bilinearly (or miss the air) first, marking the others in
//!   a depth buffer; then, at their marks' depths under an equal test, the bicubic cells' pixels
//!   and the integrating ones (`sky/textures.wgsl`, "in three draws"). A block of fragments
//!   without such pixels is not shaded: lavapipe runs a branch's code for every fragment of a
//!   block where one takes it, and one shader doing all three cost 2.6x as much (235-245 against
//!   88-94 ms a steady frame at 1280x720, docs/results.md).
//!
//! Limits: the device must draw into rgba32float (WebGL2's `EXT_color_buffer_float`); where it
//! cannot, [`super::fragment::FragmentSky`] has every pixel integrate its spheres.
//!
//! Uses: `passes`, `sky::fragment_draw`, `sky::params`, `sky::stages`; used by: `sky`,
//! `sky::fragment`.

use super::fragment_draw::{draw, pipeline, target};
use super::params::SkyParams;
use crate::passes::{fullscreen_draw, fullscreen_pipeline_with_depth, texture_entry, uniform_entry};
use crate::Gpu;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// The texel format of the table's nodes (ln S to f32's precision: f16's 2^-11 of a logarithm
/// some tens large is a few % of S).
pub(super) const SPACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The depth buffer's format for the pixels' marks (0, 1/4, 3/4: `sky/textures.wgsl`).
const SPACE_DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The bind group layouts: the cells' draw (the nodes' textures) and the pixels' (and the cells').
pub(super) struct SpaceLayouts {
    cells: wgpu::BindGroupLayout,
    pub(super) pixels: wgpu::BindGroupLayout,
}

pub(super) fn layouts(d: &wgpu::Device) -> SpaceLayouts {
    let with = |label, cells: bool| {
        let float = |b| texture_entry(b, wgpu::TextureViewDimension::D2, false);
        let mut entries = vec![uniform_entry(0), float(1), float(3), float(7), float(8)];
        if cells {
            entries.push(float(9));
        }
        d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
    };
    SpaceLayouts { cells: with("fragment sky: space cells", false), pixels: with("fragment sky: pixels from space", true) }
}

/// A pipeline of full-screen triangles (`vs`, `fs`) into `format`, with a depth test `compare`
/// against [`SPACE_DEPTH`] and depth writes where `write`.
fn depth_pipeline(
    d: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    shaders: (&str, &str),
    format: wgpu::TextureFormat,
    (compare, write): (wgpu::CompareFunction, bool),
) -> wgpu::RenderPipeline {
    let target = wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL };
    let depth = wgpu::DepthStencilState {
        format: SPACE_DEPTH,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    };
    fullscreen_pipeline_with_depth(d, module, shaders.1, shaders, Some(layout), &[Some(target)], Some(depth))
}

/// The pixels' first draw: every pixel, writing its mark (`sky_from_space_table_fs`).
pub(super) fn first_draw(
    d: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layouts: &SpaceLayouts,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let always = (wgpu::CompareFunction::Always, true);
    depth_pipeline(d, module, &layouts.pixels, ("full_screen_vs", "sky_from_space_table_fs"), format, always)
}

/// The table of rays: its nodes' draw and its cells' draw, the textures they fill, whether they
/// hold this view's; the pixels' second and third draws and the depth buffer of the marks.
pub(super) struct SpaceTable {
    nodes: wgpu::RenderPipeline,
    cells: wgpu::RenderPipeline,
    nodes_bind: wgpu::BindGroup,
    cells_bind: wgpu::BindGroup,
    /// (ln S, kind) and (τ, 0) of each node; the cells.
    views: [wgpu::TextureView; 3],
    cubic: wgpu::RenderPipeline,
    exact: wgpu::RenderPipeline,
    depth: wgpu::TextureView,
    /// Nodes: azimuths, rows of both halves.
    size: [u32; 2],
    built: AtomicBool,
    /// Whether it holds a dragged sun's table (`stages::space_drag_size`'s nodes, in the
    /// textures' corner; `FragmentSky::set_sun`): the next frame without a move draws it in full.
    pub(super) dragged: AtomicBool,
    /// Times the table was drawn.
    draws: AtomicU32,
}

impl SpaceTable {
    /// The table for `params` (its `space_azimuths` and `space_rows`) and an image of `size`
    /// pixels in `format`; `with_tables` and `table_entries` bind the parameters and the
    /// column and multiple-scattering tables.
    pub(super) fn new(
        gpu: &Gpu,
        module: &wgpu::ShaderModule,
        (with_tables, layouts): (&wgpu::BindGroupLayout, &SpaceLayouts),
        params: &SkyParams,
        table_entries: &[wgpu::BindGroupEntry],
        (format, size): (wgpu::TextureFormat, (u32, u32)),
    ) -> SpaceTable {
        let d = &gpu.device;
        let n = [params.space_azimuths, 2 * params.space_rows];
        let textures = [
            target(gpu, "fragment sky: space nodes, ln S", [n[0], n[1], 1], SPACE_FORMAT),
            target(gpu, "fragment sky: space nodes, tau", [n[0], n[1], 1], SPACE_FORMAT),
            target(gpu, "fragment sky: space cells", [n[0] - 1, n[1] - 1, 1], wgpu::TextureFormat::Rgba8Unorm),
        ];
        let views = textures.each_ref().map(|t| t.create_view(&Default::default()));
        let mut cells_entries = table_entries.to_vec();
        cells_entries.extend([
            wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&views[0]) },
            wgpu::BindGroupEntry { binding: 8, resource: wgpu::BindingResource::TextureView(&views[1]) },
        ]);
        let equal = (wgpu::CompareFunction::Equal, false);
        let depth = d.create_texture(&wgpu::TextureDescriptor {
            label: Some("fragment sky: marks of the pixels from space"),
            size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SPACE_DEPTH,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        SpaceTable {
            nodes: pipeline(d, module, with_tables, "sky_space_nodes_fs", &[SPACE_FORMAT; 2]),
            cells: pipeline(d, module, &layouts.cells, "sky_space_cells_fs", &[wgpu::TextureFormat::Rgba8Unorm]),
            nodes_bind: d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("fragment sky: space nodes"),
                layout: with_tables,
                entries: table_entries,
            }),
            cells_bind: d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("fragment sky: space cells"),
                layout: &layouts.cells,
                entries: &cells_entries,
            }),
            views,
            cubic: depth_pipeline(d, module, &layouts.pixels, ("full_screen_cubic_vs", "sky_space_cubic_fs"), format, equal),
            exact: depth_pipeline(d, module, &layouts.pixels, ("full_screen_exact_vs", "sky_space_exact_fs"), format, equal),
            depth: depth.create_view(&Default::default()),
            size: n,
            built: AtomicBool::new(false),
            dragged: AtomicBool::new(false),
            draws: AtomicU32::new(0),
        }
    }

    /// The pixels' bindings of the table: its nodes' two textures and its cells'.
    pub(super) fn bind_entries(&self) -> impl Iterator<Item = wgpu::BindGroupEntry<'_>> {
        [7, 8, 9]
            .into_iter()
            .zip(&self.views)
            .map(|(binding, v)| wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(v) })
    }

    /// The next frame draws the table again (the camera moved).
    pub(super) fn invalidate(&self) {
        self.built.store(false, Ordering::Relaxed);
    }

    /// Whether the table holds this view's and sun's.
    pub(super) fn is_built(&self) -> bool {
        self.built.load(Ordering::Relaxed)
    }

    /// How many times the table has been drawn.
    pub(super) fn draws(&self) -> u32 {
        self.draws.load(Ordering::Relaxed)
    }

    /// Records the table's two draws if it does not hold this view's.
    pub(super) fn encode_table(&self, enc: &mut wgpu::CommandEncoder) {
        if self.built.swap(true, Ordering::Relaxed) {
            return;
        }
        let v = &self.views;
        // A dragged sun's: its nodes in the textures' corner.
        let n = if self.dragged.load(Ordering::Relaxed) { super::stages::space_drag_nodes(self.size) } else { self.size };
        draw(enc, "fragment sky: space nodes", &[&v[0], &v[1]], &self.nodes, &self.nodes_bind, Some(n));
        draw(enc, "fragment sky: space cells", &[&v[2]], &self.cells, &self.cells_bind, Some(n.map(|k| k - 1)));
        self.draws.fetch_add(1, Ordering::Relaxed);
    }

    /// The pixels' three draws into `image`: `first` (from [`first_draw`]) clears the image and
    /// the marks, the next two load them; `bind` binds the pixels' layout.
    pub(super) fn draw_pixels(
        &self,
        enc: &mut wgpu::CommandEncoder,
        image: &wgpu::TextureView,
        first: &wgpu::RenderPipeline,
        bind: &wgpu::BindGroup,
    ) {
        let draws = [
            ("fragment sky: pixels from space", first),
            ("fragment sky: bicubic pixels", &self.cubic),
            ("fragment sky: integrating pixels", &self.exact),
        ];
        for (k, (label, p)) in draws.into_iter().enumerate() {
            let (color, depth) = if k == 0 {
                (wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), wgpu::LoadOp::Clear(0.0))
            } else {
                (wgpu::LoadOp::Load, wgpu::LoadOp::Load)
            };
            let color = [Some(wgpu::RenderPassColorAttachment {
                view: image,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: color, store: wgpu::StoreOp::Store },
            })];
            let depth = wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations { load: depth, store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            };
            fullscreen_draw(enc, label, &color, Some(depth), p, bind, None);
        }
    }
}
