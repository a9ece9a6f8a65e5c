//! Precomputed quantities of Dobashi et al. (2002)'s light-beam method, built on the CPU (the
//! GPU builds the same tables and is tested against these), and the small closed forms and rules
//! that go with them.
//!
//! - [`q_table`]: the pre-integrated scattering table of a point or spot light, stored
//!   cumulatively so that one table serves every slab width and sub-plane.
//! - [`directional`]: the closed-form scattering of a slab lit by a directional light.
//! - [`sub_planes`]: the paper's adaptive rule for the number of sub-planes `m_k`.
//!
//! Uses: nothing; used by: `crate`.

pub mod directional;
pub mod q_table;
pub mod sub_planes;
