//! Quality presets of `dobashi2002` and the knobs of its lit-interval path.
//!
//! - [`Quality::Interactive`] and [`Quality::High`] use the lit-interval path
//!   (`dobashi2002/intervals.wgsl`, ours): lit runs from a walk of the shadow maps' min/max
//!   pyramid along each ray ([`Visibility::ShadowMaps`], at a cost that does not grow with the
//!   triangles), each lit run integrated by the cumulative table with one lookup per boundary,
//!   and sub-pieces only where the illumination varies inside a run (light maps, a spot's soft
//!   edge, a light outside a bounded medium) or a shadow edge crosses a block of the map. Both
//!   compute a lattice of pixels first (every 4th in x and y at interactive, every 2nd at high) and interpolate the others where the lattice says that is
//!   accurate, computing the rest (`adaptive.rs`).
//! - [`Quality::Exact`] is the paper's path at the settings that were its defaults before the
//!   presets (32 planes, ε = 0.001, cap 256, edge rays): the check the fast path is measured
//!   against besides the CPU reference.
//!
//! The error and time of each preset on the bundled scenes are in `docs/results.md`.
//!
//! Uses: `beams`, `shadow_maps`; used by: `beams::methods::dobashi2002`,
//! `beams::methods::dobashi2002::intervals`, `beams::scattering`, `controls`, `embed::embedded`.

use crate::beams::Settings;
use crate::shadow_maps::MAX_IDS;

/// Where the lit-interval path's lit runs come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Visibility {
    /// The shadow maps (`dobashi2002/map_walk.wgsl`): a walk of each face's min/max pyramid
    /// along the ray's projection, boundary blocks clipped or sampled (`boundaries`,
    /// `boundary_samples`). Its cost is bounded by the blocks the ray crosses, whatever the
    /// triangle count.
    ShadowMaps,
    /// The primitives' shadow volumes through the BVH (`dobashi2002/shadow_volumes.wgsl`):
    /// exact to f32 on small scenes, the check of the maps; its cost grows with the primitives
    /// whose shadow the ray meets, and past 32 shadow runs on a ray it joins runs (darkening).
    ShadowVolumes,
}

/// How the walk of the shadow maps decides visibility inside a boundary block (a 2 x 2 texel
/// block of the map where a shadow edge or an occluder's surface lies).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundaries {
    /// `boundary_samples` filtered shadow lookups per texel crossed: what a ray marcher's samples
    /// there read (the edge a ramp a texel wide, shifted by the maps' bias).
    Lookups,
    /// The piece clipped against the shadow volumes of the primitives that the block's 4 x 4
    /// texels saw nearest the light (the primitive-ID maps): exact to f32 wherever each
    /// primitive that shadows the block is nearest at one of those texels' centres, at a bounded
    /// cost (at most [`MAX_CLIPPED`] primitives a block, one a texel; a scene of more than 2^24
    /// primitives, which the f32 ID maps cannot name exactly, falls back to `Lookups`). A
    /// primitive smaller than a texel and nearest at no texel centre can be missed (light leaks
    /// through it): on `lamp` cut into 1.28 M triangles, about 3 texels a triangle, the error
    /// stays 1.9e-3 per pixel. Both presets: on `lamp` at 400x300 it
    /// halves the interactive preset's per-pixel error against `Lookups` (1.39e-2 to 6.97e-3) and
    /// makes the high preset 3.8x quicker than `Rays` and more accurate (docs/results.md).
    Clipped,
    /// `boundary_samples` exact shadow rays per texel crossed, through the BVH: exact at each
    /// sample whatever the mesh, at a cost that grows with the log of the primitives (the high
    /// preset's before the clip).
    Rays,
}

/// The most primitives a boundary block is clipped against ([`Boundaries::Clipped`];
/// boundary_blocks.wgsl's `MAX_CLIPPED`).
pub const MAX_CLIPPED: u32 = 16;

impl Boundaries {
    /// The uniform's code (`IntervalParams::boundary_mode`).
    fn code(self) -> u32 {
        match self {
            Boundaries::Lookups => 0,
            Boundaries::Rays => 1,
            Boundaries::Clipped => 2,
        }
    }
}

/// The knobs of the lit-interval path (`intervals.wgsl`'s `IntervalParams`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntervalSettings {
    /// Where the lit runs come from (the presets: the shadow maps).
    pub visibility: Visibility,
    /// Shadow maps: visibility samples per shadow-map texel that a ray crosses inside a
    /// boundary block (2 x 2 texels where a shadow edge or an occluder's surface lies); the
    /// block is integrated with their mean.
    pub boundary_samples: f32,
    /// Shadow maps: how boundary blocks are decided (the maps know an edge's place only to a
    /// texel, shifted by their bias).
    pub boundaries: Boundaries,
    /// Sub-pieces per light-map texel a lit piece crosses (per axis, the larger count).
    pub samples_per_texel: f32,
    /// Sub-pieces per unit change of a spot's cone profile (0 to 1) over a piece of its soft edge.
    pub edge_samples: f32,
    /// Sub-pieces per unit change, along a piece, of σ_t times a point light's path outside a
    /// bounded medium (the table assumes the whole path inside; the correction is taken per
    /// sub-piece).
    pub outside_samples: f32,
    /// Most sub-pieces in one piece.
    pub cap: u32,
    /// The paper's rule as an upper bound: a piece gets no more sub-pieces than its unshadowed
    /// intensity over ε times the pixel's, so dim pieces get few.
    pub epsilon: f32,
    /// Fewer rays (`dobashi2002/adaptive.wgsl`): the spacing, in pixels, of the lattice of
    /// pixels computed first; the others are interpolated from it where it is smooth and
    /// computed where it is not. 1 computes every pixel.
    pub coarse: u32,
    /// The most a pixel's interpolation may err by its estimate (1/8 of the largest second
    /// difference of the in-scattered radiance's largest channel at its cell's corners), as a
    /// fraction of the brightest channel of what the pixel shows, for it to be interpolated.
    pub tolerance: f32,
    /// Likewise for the ray's end (surface or medium exit, m), as a fraction of the pixel's:
    /// a silhouette between lattice pixels makes the estimate as large as the jump.
    pub depth_tolerance: f32,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct IntervalParams {
    pub(crate) samples_per_texel: f32,
    pub(crate) edge_samples: f32,
    pub(crate) outside_samples: f32,
    pub(crate) cap: u32,
    pub(crate) epsilon: f32,
    pub(crate) coarse: u32,
    pub(crate) tolerance: f32,
    pub(crate) depth_tolerance: f32,
    pub(crate) boundary_samples: f32,
    pub(crate) boundary_mode: u32,
    pub(crate) _pad: [f32; 2],
}

impl IntervalSettings {
    /// The kernel's uniform, for a scene of `primitives` primitives.
    pub(crate) fn params(&self, primitives: usize) -> IntervalParams {
        // Where the clip decides every boundary block (the ID maps name every primitive: at
        // most MAX_IDS of them, the test of boundary_blocks.wgsl's `gather_clip_ids`), the
        // sampling loop before it runs one pass, whose value the clip replaces: the count per
        // texel is 0, and the kernel's loop takes at least one. (Chosen in the kernel, this
        // count crashes the compiler of Mesa 22.3's lavapipe.)
        let clipped = self.boundaries == Boundaries::Clipped && primitives <= MAX_IDS as usize;
        IntervalParams {
            samples_per_texel: self.samples_per_texel,
            edge_samples: self.edge_samples,
            outside_samples: self.outside_samples,
            // At least 1; at most 2^20, so that the kernel's loops over sub-pieces (up to the cap,
            // inclusive) end however the count is converted.
            cap: self.cap.clamp(1, 1 << 20),
            epsilon: self.epsilon,
            coarse: self.coarse.max(1),
            tolerance: self.tolerance,
            depth_tolerance: self.depth_tolerance,
            boundary_samples: if clipped { 0.0 } else { self.boundary_samples.max(0.0) },
            boundary_mode: self.boundaries.code(),
            _pad: [0.0; 2],
        }
    }
}

/// A preset of `dobashi2002`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quality {
    /// The viewer's and the web page's default: within 1 % of the reference on the bundled
    /// scenes at the least work.
    Interactive,
    /// `render` and `compare`'s default: within 0.3 %.
    High,
    /// The paper's sub-plane path at ε = 0.001 (the check).
    Exact,
}

impl Quality {
    pub const ALL: [Quality; 3] = [Quality::Interactive, Quality::High, Quality::Exact];

    pub fn name(self) -> &'static str {
        match self {
            Quality::Interactive => "interactive",
            Quality::High => "high",
            Quality::Exact => "exact",
        }
    }

    /// The next preset up in accuracy (and in cost), None past the check: the order a still
    /// view refines in.
    pub fn finer(self) -> Option<Quality> {
        match self {
            Quality::Interactive => Some(Quality::High),
            Quality::High => Some(Quality::Exact),
            Quality::Exact => None,
        }
    }

    /// The preset of a name, or an error that names the choices.
    pub fn from_name(name: &str) -> Result<Quality, String> {
        Quality::ALL.into_iter().find(|q| q.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Quality::ALL.iter().map(|q| q.name()).collect();
            format!("unknown quality {name:?}; the choices are {}", names.join(", "))
        })
    }

    /// The lit-interval knobs of the preset (None for the sub-plane path).
    pub fn intervals(self) -> Option<IntervalSettings> {
        match self {
            Quality::Interactive => Some(IntervalSettings {
                visibility: Visibility::ShadowMaps,
                boundary_samples: 1.0,
                boundaries: Boundaries::Clipped,
                samples_per_texel: 2.0,
                edge_samples: 16.0,
                outside_samples: 16.0,
                cap: 128,
                epsilon: 0.005,
                coarse: 4,
                tolerance: 0.01,
                depth_tolerance: 0.01,
            }),
            Quality::High => Some(IntervalSettings {
                visibility: Visibility::ShadowMaps,
                boundary_samples: 2.0,
                boundaries: Boundaries::Clipped,
                samples_per_texel: 4.0,
                edge_samples: 48.0,
                outside_samples: 48.0,
                cap: 1024,
                epsilon: 0.0005,
                coarse: 2,
                tolerance: 0.002,
                depth_tolerance: 0.005,
            }),
            Quality::Exact => None,
        }
    }

    /// The settings of the preset (the rest at [`Settings::default`]).
    pub fn settings(self) -> Settings {
        Settings { intervals: self.intervals(), ..Settings::default() }
    }
}

impl std::fmt::Display for Quality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Quality {
    type Err = String;
    fn from_str(s: &str) -> Result<Quality, String> {
        Quality::from_name(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the clip decides the boundary blocks, the kernel samples none (its one pass is
    /// replaced); where it cannot (lookups, or too many primitives for the ID maps), the
    /// preset's samples are kept.
    #[test]
    fn clipped_blocks_take_no_samples() {
        for q in [Quality::Interactive, Quality::High] {
            let s = q.intervals().unwrap();
            assert_eq!(s.boundaries, Boundaries::Clipped);
            assert_eq!(s.params(1_000).boundary_samples, 0.0);
            assert_eq!(s.params(MAX_IDS as usize).boundary_samples, 0.0);
            assert_eq!(s.params(MAX_IDS as usize + 1).boundary_samples, s.boundary_samples);
            let lookups = IntervalSettings { boundaries: Boundaries::Lookups, ..s };
            assert_eq!(lookups.params(1_000).boundary_samples, s.boundary_samples);
        }
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_choices() {
        for q in Quality::ALL {
            assert_eq!(Quality::from_name(q.name()), Ok(q));
        }
        let e = Quality::from_name("fast").unwrap_err();
        assert!(e.contains("interactive, high, exact"), "{e}");
    }

    /// The clip's bound is the shader's: its constant and the size of its list of primitives.
    #[test]
    fn the_clip_bound_is_the_shaders() {
        let src = include_str!("boundary_blocks.wgsl");
        assert!(src.contains(&format!("const MAX_CLIPPED: u32 = {MAX_CLIPPED}u;")));
        assert!(src.contains(&format!("var<private> clip_ids: array<u32, {MAX_CLIPPED}>;")));
    }

    #[test]
    fn interactive_samples_less_than_high() {
        let (i, h) = (Quality::Interactive.intervals().unwrap(), Quality::High.intervals().unwrap());
        assert!(i.samples_per_texel < h.samples_per_texel && i.epsilon > h.epsilon && i.cap <= h.cap);
        assert!(Quality::Exact.settings().intervals.is_none());
        assert_eq!(Quality::Interactive.finer().and_then(Quality::finer), Some(Quality::Exact));
        assert_eq!(Quality::Exact.finer(), None);
    }
}
