//! # airlight-gpu
//!
//! The GPU side of airlight, on wgpu (Vulkan, Metal, DX12, GL; here Mesa's lavapipe) with WGSL
//! shaders beside the modules that use them.
//!
//! - [`device`]: adapter selection that names the adapter it took, and a clear error when
//!   there is none (the CPU reference is the way out).
//! - [`q_table`]: the pre-integrated scattering table of Dobashi et al. (2002), built on the GPU
//!   by the same cumulative rule as `airlight_core::tables::q_table` and tested against it.
//! - [`gpu_scene`], [`shadow_maps`]: the scene as triangles and light records (with
//!   [`gpu_scene::occluders`], the primitives and a flat BVH for camera rays and exact shadow
//!   rays); distance-map shadows (cube faces for point lights, one face fitted to a spot's cone,
//!   an orthographic face for directional ones), and their min/max pyramid
//!   (`shadow_maps/pyramid.rs`), which the lit-interval path walks for visibility in the medium.
//! - [`beams`]: light beams: the shared frame (shadow maps, the camera pass, the table) and,
//!   one room each under `beams/methods/`, the scattering pass of `dobashi2002` (the paper's
//!   method, `fused` and `planes` pipelines, and ours, the lit-interval path, with the presets
//!   [`beams::quality`] and their adaptive subset of the pixels), `dobashi2000`, `interleaved`,
//!   `raymarch` (the modern peer) and `trivial` (the yardstick of the benchmarks).
//! - `view`: what a camera changes (the depth range, the table's reach), so that
//!   `beams::Renderer::set_camera` rewrites two uniforms and builds nothing; [`stats`]: counts of
//!   the pipelines, tables and shadow faces built (what the tests of camera moves read).
//! - `layout` (tests): every uploaded record against its WGSL struct's layout, by naga.
//! - [`sky`]: the Earth's atmosphere from the ground and from space (planes and spheres).
//! - [`budget`]: what a scene asks of the device (image, shadow faces, buffers) against the
//!   adapter's limits, an error naming the limit before anything is built.
//! - [`frame`]: which renderers draw a scene (beams, sky, or the sky then the beams), the one
//!   dispatcher of the command line, the benchmarks, the viewer and the page.
//! - [`embed`]: airlight over a host program's own wgpu frame (its device, camera, colour and
//!   depth), the entry point for engines and tools.
//! - [`display`]: an HDR image tone mapped into a window, canvas or offscreen target;
//!   [`controls`]: what an interactive view edits in the scene.
//!
//! Shaders: [`shader`] holds the pieces every module shares (the host's constants emitted as
//! WGSL, `physics.wgsl`: records and pure functions, twins of airlight-core's; `lookups.wgsl`:
//! light maps, emission, shadows; `occluders.wgsl`; `full_screen.wgsl`); each pass's own WGSL
//! sits beside its Rust. The map of the crate: `ARCHITECTURE.md`.

pub mod beams;
pub mod budget;
pub mod controls;
pub mod device;
pub mod display;
pub mod embed;
pub mod frame;
pub mod gpu_scene;
#[cfg(test)]
mod layout;
pub mod passes;
pub mod q_table;
pub mod readback;
pub mod shader;
pub mod shadow_maps;
pub mod sky;
pub mod stats;
#[cfg(test)]
mod twins;
mod view;

pub use device::{Gpu, GpuError};
/// The wgpu this crate is built on, for callers that check features.
pub use wgpu;
