//! # Embedding: airlight's beams and skies over a host's own frame
//!
//! For programs that draw their own scene with their own wgpu device: [`Embedded`] adds the
//! light beams of a scene's lights (with volumetric shadows) and, for a scene with an
//! atmosphere, the sky, onto the host's colour target, reading each pixel's distance from the
//! host's depth buffer instead of tracing airlight's own camera rays.
//!
//! ```no_run
//! # fn host(adapter: &wgpu::Adapter, device: &wgpu::Device, queue: &wgpu::Queue,
//! #         color: &wgpu::TextureView, depth: &wgpu::TextureView) -> Result<(), airlight_gpu::embed::EmbedError> {
//! use airlight_gpu::embed::{Embedded, HostCamera, HostDepth, HostImage, Options};
//! let scene = airlight_core::scene::load("scenes/stage.toml".as_ref()).unwrap();
//! let gpu = airlight_gpu::Gpu::from_host(adapter, device, queue);
//! let camera = HostCamera { camera: scene.camera, near: 0.05, far: 100.0, depth: HostDepth::Standard };
//! let mut airlight = Embedded::new(&gpu, &scene, &camera, &Options::new(wgpu::TextureFormat::Rgba16Float))?;
//! // Each frame: the host draws its geometry with `camera.clip_from_world()` into `color` and
//! // `depth`, then
//! let mut enc = device.create_command_encoder(&Default::default());
//! airlight.set_camera(&camera)?;
//! airlight.encode(&mut enc, &HostImage { color, depth })?;
//! queue.submit([enc.finish()]);
//! # Ok(()) }
//! ```
//!
//! What each frame does (all recorded into the host's encoder, nothing submitted or waited on):
//!
//! 1. the host pass (`embed/host_input.wgsl`): the host's depth, unprojected through the
//!    inverse of [`HostCamera::clip_from_world`], gives the distance each pixel's ray travels
//!    before it meets the host's geometry; the host's colour is what leaves that surface. Pixels
//!    at the depth the host clears to see the background (the host's colour there, or the sky);
//! 2. for a scene with lights, the scattering kernel of `dobashi2002` at the chosen preset
//!    (`quality.rs`), which attenuates the host's colour through the medium and adds the light
//!    scattered towards the eye; for an atmosphere, the fused sky first;
//! 3. the composite (`embed/composite.wgsl`): the result written into the host's colour target
//!    (linear radiance, W sr⁻¹ m⁻² in the scene's units; tone mapping is the host's).
//!
//! State follows how often it changes: the tables, shadow faces and pipelines are built once per
//! scene in [`Embedded::new`]; [`Embedded::set_camera`] rewrites uniforms only, and rebuilds
//! only when the camera leaves the reach the tables were built for or the size changes.
//!
//! Limits: shadows in the medium come from the scene's objects, not from the host's depth buffer
//! (hand the host's geometry in with the scene or later with [`Embedded::set_objects`], or load
//! it from a glTF: `airlight_core::scene`); the host's projection
//! must be the perspective of [`HostCamera::clip_from_world`], in one of the depth conventions
//! of [`HostDepth`] (wgpu's 0..1 depth cleared to 1, or reversed: near 1, cleared to 0, with a
//! finite or an infinite far plane); a sky with no lights is drawn behind the host's geometry
//! without aerial perspective over it (a scene with an atmosphere and lights, the sun shafts,
//! attenuates the host's geometry through the air as well). The host's colour texture needs
//! `TEXTURE_BINDING | RENDER_ATTACHMENT` usage, its depth `TEXTURE_BINDING`, both one sample
//! per pixel and of the camera's size.
//!
//! Uses: `beams`, `sky`; used by: `crate`, `embed::embedded`.

use crate::beams::quality::Quality;
use crate::beams::Kernel;
use crate::sky::SkySettings;
use airlight_core::camera::Camera;
use glam::Mat4;
use std::fmt;

mod embedded;

pub use embedded::Embedded;

/// Why the embedding could not be built or could not draw a frame. Nothing panics on the
/// host's behalf: each error leaves the host's device and frame as they were.
#[derive(Debug, Clone, PartialEq)]
pub enum EmbedError {
    /// The host's device lacks a limit or feature airlight needs (see [`Gpu::required_limits`](crate::Gpu::required_limits)),
    /// or wgpu refused an object (its validation message).
    Device(String),
    /// The scene cannot be drawn this way (no lights and no atmosphere, for example).
    Scene(String),
    /// The host's images do not fit (size, format, usage).
    Image(String),
}

impl fmt::Display for EmbedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EmbedError::Device(m) => write!(f, "the host's device: {m}"),
            EmbedError::Scene(m) => write!(f, "the scene: {m}"),
            EmbedError::Image(m) => write!(f, "the host's images: {m}"),
        }
    }
}

impl std::error::Error for EmbedError {}

/// The host's camera: airlight's camera (position, look-at point and up in m; vertical field of
/// view in degrees; the image's width and height in pixels), the depth range of the host's
/// perspective projection and its depth convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HostCamera {
    pub camera: Camera,
    /// Near plane (m, > 0).
    pub near: f32,
    /// Far plane (m, > near). Geometry past it is clipped by the host and shows the background.
    /// Unused with [`HostDepth::ReversedInfinite`].
    pub far: f32,
    /// How the host's depth buffer holds distance (default [`HostDepth::Standard`]).
    pub depth: HostDepth,
}

/// The host's depth convention: what its depth buffer holds at the near plane and what it
/// clears to (where it drew nothing, which airlight reads as the background).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HostDepth {
    /// wgpu's 0..1 depth: 0 at the near plane, 1 at the far one, cleared to 1, compare `Less`.
    #[default]
    Standard,
    /// Reversed depth: 1 at the near plane, 0 at the far one, cleared to 0, compare `Greater`
    /// (the f32 depth's precision then follows the distance's; most engines draw so).
    Reversed,
    /// Reversed depth with the far plane at infinity: 1 at the near plane, 0 at infinity.
    ReversedInfinite,
}

impl HostDepth {
    /// The depth the host clears to: what a pixel holds where the host drew nothing.
    pub fn clear_value(self) -> f32 {
        match self {
            HostDepth::Standard => 1.0,
            HostDepth::Reversed | HostDepth::ReversedInfinite => 0.0,
        }
    }

    /// The depth test the host's geometry passes with: nearer wins.
    pub fn compare(self) -> wgpu::CompareFunction {
        match self {
            HostDepth::Standard => wgpu::CompareFunction::Less,
            HostDepth::Reversed | HostDepth::ReversedInfinite => wgpu::CompareFunction::Greater,
        }
    }
}

impl HostCamera {
    /// The view-projection the host draws with: glam's right-handed perspective in the
    /// convention `depth` (wgpu's 0..1 depth, or reversed by swapping the planes, or reversed
    /// with an infinite far plane) times the look-at view, so that its pixels are airlight's
    /// rays.
    pub fn clip_from_world(&self) -> Mat4 {
        let c = &self.camera;
        let (fov, aspect) = ((c.fov_y_deg as f32).to_radians(), c.width as f32 / c.height as f32);
        let proj = match self.depth {
            HostDepth::Standard => Mat4::perspective_rh(fov, aspect, self.near, self.far),
            HostDepth::Reversed => Mat4::perspective_rh(fov, aspect, self.far, self.near),
            HostDepth::ReversedInfinite => Mat4::perspective_infinite_reverse_rh(fov, aspect, self.near),
        };
        proj * Mat4::look_at_rh(c.position.as_vec3(), c.look_at.as_vec3(), c.up.as_vec3())
    }
}

/// What [`Embedded::new`] is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The host colour target's format (any float or unorm colour format it renders to).
    pub target_format: wgpu::TextureFormat,
    /// The beams' preset (default `interactive`: within 1 % of the reference on the bundled
    /// scenes; `high`: 0.3 %).
    pub quality: Quality,
    /// The sky's knobs (default: the fused sky through its table of view directions).
    pub sky: SkySettings,
    /// The beams' method (default [`Kernel::Dobashi2002`], whose knobs `quality` sets; a
    /// compute kernel: the fragment pipelines of the planes, dobashi2000 and interleaved
    /// sampling are not embedded).
    pub kernel: Kernel,
}

impl Options {
    /// The defaults for a target of `format`.
    pub fn new(target_format: wgpu::TextureFormat) -> Options {
        Options { target_format, quality: Quality::Interactive, sky: SkySettings::default(), kernel: Kernel::Dobashi2002 }
    }
}

/// The host's images of a frame: its colour (read, then written with airlight's result) and its
/// depth, both of the camera's size.
pub struct HostImage<'a> {
    pub color: &'a wgpu::TextureView,
    pub depth: &'a wgpu::TextureView,
}

pub(super) fn check_camera(c: &HostCamera) -> Result<(), EmbedError> {
    let cam = &c.camera;
    let finite = [cam.position, cam.look_at, cam.up].iter().all(|v| v.is_finite());
    let dir = (cam.look_at - cam.position).normalize_or_zero();
    let ok = finite
        && cam.width > 0
        && cam.height > 0
        && cam.fov_y_deg > 0.0
        && cam.fov_y_deg < 180.0
        && dir != glam::DVec3::ZERO
        && dir.cross(cam.up).length() > 1e-9
        && c.near > 0.0
        && c.near.is_finite()
        && (c.depth == HostDepth::ReversedInfinite || (c.far > c.near && c.far.is_finite()));
    if ok {
        Ok(())
    } else {
        Err(EmbedError::Scene(format!(
            "the camera is not a perspective airlight can follow (position {:?}, look_at {:?}, up {:?}, fov_y_deg {}, {}x{}, near {}, far {})",
            cam.position.as_vec3(),
            cam.look_at.as_vec3(),
            cam.up.as_vec3(),
            cam.fov_y_deg,
            cam.width,
            cam.height,
            c.near,
            c.far
        )))
    }
}
