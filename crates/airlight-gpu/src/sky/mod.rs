//! The sky on the GPU: the Earth's atmosphere seen from inside it with view-aligned sampling
//! planes (Dobashi et al. 2002, method.md §3).
//!
//! Algorithm (`sky/sky.wgsl`): the cumulative column-density table of
//! `airlight_core::atmosphere::column_table` is built on the GPU (the same quadrature; tested
//! against the CPU build); each view ray is cut by `planes` view-aligned planes, exponentially
//! spaced in depth (`z_k = z_max (e^{c k/n} - 1) / (e^c - 1)`: metres apart near the camera where
//! the air is dense, kilometres at the far end); slab k scatters `S_k = E Σ_i β_i p_i R_i ḡ_i (1 -
//! dg_v) / Δτ` (ḡ_i: the sun's transmittance averaged over the slab at two Gauss-Legendre
//! nodes, where the paper takes it at the middle) and passes `dg_v` of what lies behind. Two pipelines of the same mathematics:
//! [`SkyPipeline::Planes`], one draw per plane composited with dual-source blending
//! `FB = S + dg_v · FB` (the paper's hardware form; needs `DUAL_SOURCE_BLENDING`), and
//! [`SkyPipeline::Fused`], one compute pass summing the slabs front to back (the fallback where
//! dual-source blending is missing, as in browsers). By default each slab's densities come
//! from a 3-point rule on the slab and the table serves g_l; `table_slabs` takes R and dg_v
//! from the table too, as the paper does (measured against each other in docs/results.md).
//!
//! From above the atmosphere the layers are those between `spheres` concentric *sampling
//! spheres* (the paper's view of the Earth from space), spaced by altitude, dense near the
//! ground; the same slab and the same compositing serve both. There the spheres are integrated
//! for a table of the camera's rays (impact parameter across the disc and the ring of air,
//! azimuth from the sun's side; `sky/space.wgsl`), kept while the camera turns, and each pixel
//! interpolates it where a test of the interpolation's error allows, else integrates its own
//! ([`SkySettings::space_table`]; the design before it, nodes on the pixels,
//! [`SkySettings::space_cell`]; docs/method.md).
//!
//! Multiple scattering (beyond the paper, off unless the scene's `multiple_scattering` is set)
//! adds `σ_s Ψ_ms` per slab from Hillaire (2020)'s table, the same one the CPU reference uses.
//!
//! Limits: the switch from planes to spheres happens at the top of the
//! atmosphere (both are within 1 % of the reference there, so a rising camera sees at most that
//! step); no objects or sun shafts.
//!
//! Uses: nothing; used by: `crate`, `beams`, `controls`, `embed`, `embed::embedded`, `frame`,
//! `sky::fragment`, `sky::params`, `sky::renderer`.

use crate::Gpu;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;

pub mod fragment;
mod fragment_draw;
mod fragment_space;
pub(crate) mod params;
mod renderer;
pub(crate) mod stages;

pub use renderer::SkyRenderer;

/// The knobs of the sky.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkySettings {
    /// Sampling planes (the paper's sky used 100).
    pub planes: u32,
    /// Texels of the column-density table, (x_μ, x_r).
    pub table: [u32; 2],
    /// Growth `c` of the planes' exponential spacing.
    pub spacing: f32,
    /// The paper's form: each slab's density R and attenuation dg_v from the table (here as
    /// differences of the cumulative columns). Off (default, ours): R from a 3-point
    /// Gauss-Legendre rule on the slab, the table serving g_l; differences of long columns
    /// lose their precision on short slabs (rays grazing the ground).
    pub table_slabs: bool,
    /// Sampling spheres, used when the camera is above the atmosphere (default 24: at 720x480
    /// on `earth-from-space`, 3.3e-4 energy-weighted and 3.5e-3 per pixel against the reference
    /// in half the time of 64, whose 1.9e-4 / 7.1e-4 the 0.3 % does not ask for;
    /// docs/results.md, "Fewer spheres from space").
    pub spheres: u32,
    /// Planes or spheres; `Auto` (default): planes inside the atmosphere, spheres above it.
    pub layers: Layers,
    /// Growth `c` of the spheres' altitudes, `h_k = (top - bottom) (e^{c k/n} - 1) / (e^c - 1)`.
    pub sphere_spacing: f32,
    /// The fused pipeline inside the atmosphere: integrate the slabs for a table of view
    /// directions, `[azimuths, rows per half]`, and have each pixel read it
    /// (`sky/view_table.wgsl`); `None`: every pixel integrates its own planes (the check), and
    /// from space its own spheres (no nodes, [`SkySettings::space_cell`]).
    pub view_table: Option<[u32; 2]>,
    /// How many slabs each direction of the table of view directions integrates (default
    /// [`ViewSlabs::ByLength`]).
    pub view_slabs: ViewSlabs,
    /// From space with `space_table` None (sampling spheres, the fused pipeline, `view_table`
    /// set): the spheres are integrated at every `space_cell`-th pixel in each direction and a
    /// pixel is interpolated between its cell's four where they agree, else integrated itself
    /// (`sky/space.wgsl`); default 4. 0 or 1, or `view_table` `None`: every pixel integrates its
    /// spheres (the check).
    pub space_cell: u32,
    /// From space, the nodes over the rays instead of over the pixels: `[azimuths, rows per
    /// half]` of a table about the camera's nadir, its rows across the planet's disc and across
    /// the ring of air around it (`sky/space.wgsl`, "The table of rays from space"); a pixel
    /// interpolates between its four where they agree, else integrates itself, as with
    /// `space_cell`, or bicubically between the sixteen around it where that test fails and
    /// one of its third differences passes. Kept while the camera only turns. Default
    /// [`SPACE_TABLE`] (at 1280x720 on `earth-from-space`, 2.5 % of the pixels integrate against
    /// 7.1 % with the nodes on the pixels, at equal error: docs/results.md, "A table of rays
    /// from space"); `None`: the nodes every `space_cell`-th pixel.
    pub space_table: Option<[u32; 2]>,
}

/// The slabs of each direction of the table of view directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewSlabs {
    /// Every direction `planes` slabs (session 9's table).
    Full,
    /// As many as the ray's length through the air asks: `planes` on the longest ray the
    /// camera sees, `planes sqrt(L / L_h)` on a shorter one (at least half of them on rays to
    /// the sky, at least 8 on rays to the ground; `view_slabs` in `sky/view_table.wgsl`).
    #[default]
    ByLength,
}

impl Default for SkySettings {
    fn default() -> Self {
        SkySettings {
            planes: 100,
            table: [256, 64],
            spacing: 10.0,
            table_slabs: false,
            spheres: 24,
            sphere_spacing: 6.0,
            layers: Layers::Auto,
            view_table: Some(VIEW_TABLE),
            view_slabs: ViewSlabs::ByLength,
            space_cell: SPACE_CELL,
            space_table: Some(SPACE_TABLE),
        }
    }
}

/// The default table of view directions: azimuths over [0, π] from the sun's vertical plane,
/// and rows on each side of the horizon.
pub const VIEW_TABLE: [u32; 2] = [32, 256];

/// The default cell of the nodes from space, in pixels a side.
pub const SPACE_CELL: u32 = 4;

/// The default table of rays from space: azimuths over [0, π] from the sun's side of the nadir,
/// and rows on the disc and on the ring.
pub const SPACE_TABLE: [u32; 2] = [96, 96];

/// What cuts the view rays into slabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layers {
    Auto,
    Planes,
    Spheres,
}

/// Which pipeline draws the planes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkyPipeline {
    Fused,
    Planes,
}

/// Renders the sky of `scene` once.
pub fn render(gpu: &Gpu, scene: &Scene, s: &SkySettings, pipeline: SkyPipeline) -> Result<HdrImage, String> {
    let r = SkyRenderer::new(gpu, scene, s, pipeline)?;
    r.frame();
    Ok(r.image())
}
