//! # airlight-gpu
//!
//! The GPU side of airlight, on wgpu (Vulkan, Metal, DX12, GL; here Mesa's lavapipe) with WGSL
//! shaders beside the modules that use them.
//!
//! - [`device`]: adapter selection that names the adapter it took, and a clear error when
//!   there is none (the CPU reference is the way out).
//! - [`q_table`]: the pre-integrated scattering table of Dobashi et al. (2002), built on the GPU
//!   by the same cumulative rule as `airlight_core::tables::q_table` and tested against it.
//!
//! The sampling-plane renderers (`dobashi2002`, `dobashi2000`, `interleaved`, `raymarch`) build
//! on these.

pub mod device;
pub mod q_table;
mod readback;

pub use device::{Gpu, GpuError};
