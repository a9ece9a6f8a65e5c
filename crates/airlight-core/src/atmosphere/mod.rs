//! The Earth's atmosphere (method.md §3): a spherical shell of air over a Lambertian ground,
//! with Rayleigh and Mie (aerosol) scattering whose densities fall exponentially with altitude,
//! and ozone absorption in a tent-shaped layer. The planet's centre is at `(0, -bottom_radius,
//! 0)`, so the ground is at y = 0 under the origin. Lengths in m, coefficients in 1/m.
//!
//! - [`profile`]: the atmosphere's constants, densities and coefficients, and the Earth preset
//!   (the standard values of Bruneton 2017 and Hillaire 2020, method.md §3's table).
//! - [`optics`]: ray geometry in the shell and optical depths (adaptive Gauss-Kronrod), tested
//!   against the closed form of the exponential profile.
//! - [`multiple`]: multiple scattering (off by default), Hillaire (2020)'s small table.
//! - [`sky`]: the CPU reference: single-scattered radiance along a view ray, the lit ground
//!   seen through the air, and the sun's disc.
//!
//! Uses: nothing; used by: `crate`, `atmosphere::column_table`, `atmosphere::multiple`,
//! `atmosphere::optics`, `atmosphere::sky`, `scene`, `scene::validate::air`.

pub mod column_table;
pub mod multiple;
pub mod optics;
pub mod profile;
pub mod sky;

pub use profile::{Atmosphere, Mie, Ozone, Rayleigh, Sun};
