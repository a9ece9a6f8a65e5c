//! dobashi2002: the paper's method (Dobashi, Yamamoto and Nishita 2002) and ours beside it,
//! one room with its WGSL.
//!
//! - `fused.rs` (`fused.wgsl`): the paper's path as one compute pass over each pixel's sampling
//!   planes and sub-planes; `fused.wgsl` also holds the slab mathematics the other two reuse.
//! - `planes.rs` (`planes.wgsl`): the same mathematics drawn as the paper's hardware pipeline,
//!   blended full-screen draws.
//! - `intervals.rs` (`intervals.wgsl` and its `sub_pieces.wgsl`, `map_walk.wgsl` and its
//!   `boundary_blocks.wgsl`, `shadow_volumes.wgsl`): the lit-interval path (ours, the
//!   `interactive` and `high` presets), lit runs from the shadow maps' min/max pyramid or, as a
//!   check, from the primitives' shadow volumes.
//! - `adaptive.rs` (`adaptive.wgsl`): the presets' adaptive subset of the pixels.
//! - [`quality`]: the presets and the lit-interval knobs.
//!
//! Uses the frame's method plumbing (`beams::methods`: `Ctx`, `ComputePass`, `Scattering`), the
//! shared shader pieces (`crate::shader`) and the frame's passes helpers; used by
//! `beams::methods` (which pass a kernel builds) and, for the presets, by every front end.
//!
//! Uses: `beams::methods`; used by: `beams::methods`.

pub(crate) mod adaptive;
pub(in crate::beams::methods) mod fused;
pub(in crate::beams::methods) mod intervals;
pub(crate) mod planes;
pub mod quality;
