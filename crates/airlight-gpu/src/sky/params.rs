//! The sky's uniform record (`sky.wgsl`'s `SkyParams`) and how a camera, the atmosphere, the
//! sun and the knobs fill it: what a camera move rewrites.
//!
//! Uses the atmosphere and camera of `airlight_core`; used by the renderer (`renderer.rs`) and
//! the fragment passes (`fragment.rs`).
//!
//! Uses: `q_table`, `sky`; used by: `sky`, `sky::fragment`, `sky::fragment_space`, `sky::renderer`,
//! `sky::stages`.

use super::{Layers, SkyPipeline, SkySettings, ViewSlabs};
use airlight_core::atmosphere::{Atmosphere, Sun};
use airlight_core::camera::Camera;
use airlight_core::Rgb;
use glam::DVec3;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct SkyParams {
    pub(crate) cam_forward: [f32; 4],
    pub(crate) cam_right: [f32; 4],
    pub(crate) cam_up: [f32; 4],
    pub(crate) cam_p: [f32; 4],
    pub(crate) sun: [f32; 4],
    pub(crate) sun_irradiance: [f32; 4],
    pub(crate) rayleigh: [f32; 4],
    pub(crate) mie_s: [f32; 4],
    pub(crate) mie_t: [f32; 4],
    pub(crate) ozone: [f32; 4],
    pub(crate) albedo: [f32; 4],
    pub(crate) bottom: f32,
    pub(crate) top: f32,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) n_planes: u32,
    pub(crate) nx_mu: u32,
    pub(crate) nx_r: u32,
    pub(crate) mie_model: u32,
    pub(crate) z_max: f32,
    pub(crate) spacing: f32,
    pub(crate) z_min: f32,
    pub(crate) table_slabs: u32,
    pub(crate) spheres: u32,
    pub(crate) multiple: u32,
    pub(crate) view_azimuths: u32,
    pub(crate) view_rows: u32,
    pub(crate) view_by_length: u32,
    pub(crate) space_cell: u32,
    pub(crate) space_azimuths: u32,
    pub(crate) space_rows: u32,
    /// 1 in a dragged sun's frame from space (`SkyRenderer::set_sun`): a cell of the table of
    /// rays that neither tier's test passes reads bilinearly all the same where its four nodes
    /// are of one kind, instead of its pixels integrating; 0 otherwise.
    pub(crate) space_dragged: u32,
    /// To `sky.wgsl`'s size, a multiple of 16 bytes.
    pub(crate) _pad: [u32; 3],
}

fn v4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

fn c4(v: Rgb, w: f64) -> [f32; 4] {
    v4(v, w)
}

pub(super) fn sky_params(
    cam: &Camera,
    atm: &Atmosphere,
    sun: &Sun,
    s: &SkySettings,
    pipeline: SkyPipeline,
) -> SkyParams {
    let frame = cam.frame();
    let aspect = cam.width as f64 / cam.height as f64;
    let tan = cam.tan_half_fov();
    let p = cam.position - atm.center();
    // ρ² = r² - R² = (r - R)(r + R), exact from the altitude.
    let alt = p.length() - atm.bottom_radius;
    let rho2 = alt * (p.length() + atm.bottom_radius);
    let h_span = (atm.top_radius * atm.top_radius - atm.bottom_radius * atm.bottom_radius).sqrt();
    // The planes reach the farthest point of the atmosphere a ray from the camera can see.
    let z_max = (rho2.max(0.0).sqrt() + h_span).max(1.0);
    // From above the atmosphere the planes start at the shell's nearest possible depth (its
    // distance times the cosine of the half diagonal of the view), and are spaced nearly
    // uniformly: the dense air lies at the far side of the shell, not next to the camera.
    let outside = p.length() > atm.top_radius;
    let spheres = match s.layers {
        Layers::Auto => outside,
        Layers::Planes => false,
        Layers::Spheres => true,
    };
    let half_diagonal = (tan * (1.0 + aspect * aspect).sqrt()).atan();
    let z_min = if outside { (p.length() - atm.top_radius) * half_diagonal.cos() } else { 0.0 };
    // Above the atmosphere: sampling spheres, spaced by altitude with growth `sphere_spacing`.
    let spacing = if spheres { s.sphere_spacing } else { s.spacing };
    let omega = 2.0 * std::f64::consts::PI * (1.0 - sun.angular_radius.cos());
    // The table of view directions: the fused pipeline, with planes (inside the atmosphere;
    // from above it the spheres are per pixel or at nodes, see sky/storage.wgsl).
    let view_table = s.view_table.filter(|_| pipeline == SkyPipeline::Fused && !spheres);
    // From above it: nodes where a pixel interpolates, over the rays (space_table) or over the
    // pixels (space_cell); `view_table` None turns both off (every pixel integrates: the check).
    let space_nodes = pipeline == SkyPipeline::Fused && spheres && s.view_table.is_some();
    let space_table = s.space_table.filter(|_| space_nodes);
    SkyParams {
        cam_forward: v4(frame.forward, 0.0),
        cam_right: v4(frame.right * (tan * aspect), 0.0),
        cam_up: v4(frame.up * tan, 0.0),
        cam_p: v4(p, rho2),
        sun: v4(sun.direction, sun.angular_radius.sin().powi(2)),
        sun_irradiance: c4(sun.irradiance, omega),
        rayleigh: c4(atm.rayleigh.scattering, atm.rayleigh.scale_height),
        mie_s: c4(atm.mie.scattering, atm.mie.scale_height),
        mie_t: c4(atm.mie.extinction, atm.mie.phase.g()),
        ozone: c4(atm.ozone.absorption, atm.ozone.peak_altitude),
        albedo: c4(atm.ground_albedo, atm.ozone.half_width),
        bottom: atm.bottom_radius as f32,
        top: atm.top_radius as f32,
        width: cam.width,
        height: cam.height,
        n_planes: if spheres { s.spheres.max(1) } else { s.planes.max(1) },
        nx_mu: s.table[0].max(2),
        nx_r: s.table[1].max(2),
        mie_model: crate::q_table::phase_model(&atm.mie.phase),
        z_max: z_max as f32,
        spacing,
        z_min: z_min as f32,
        table_slabs: u32::from(s.table_slabs),
        spheres: u32::from(spheres),
        multiple: u32::from(atm.multiple_scattering),
        view_azimuths: view_table.map_or(0, |t| t[0].max(2)),
        view_rows: view_table.map_or(0, |t| t[1].max(2)),
        view_by_length: u32::from(s.view_slabs == ViewSlabs::ByLength),
        space_cell: if space_nodes && space_table.is_none() && s.space_cell > 1 { s.space_cell } else { 0 },
        space_azimuths: space_table.map_or(0, |t| t[0].max(2)),
        space_rows: space_table.map_or(0, |t| t[1].max(2)),
        space_dragged: 0,
        _pad: [0; 3],
    }
}
