//! slosh: 2D weakly compressible SPH of liquid sloshing in a tank under forced roll.
//!
//! The method follows Delorme, Casasús, Pérez-Rojas & Souto-Iglesias, "Calculation of liquid loads
//! response to forced roll with SPH" (equation numbers in doc comments are that paper's), with the
//! readings fixed in the project's conventions (SI units, θ = θa sin ωt counter-clockwise, moments
//! about the roll axis counter-clockwise). The library never prints; the `slosh` binary does.
#![warn(missing_docs)]

pub mod analysis;
pub mod bench;
pub mod case;
pub mod complex;
pub mod csv;
pub mod decay;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod folders;
pub mod geometry;
pub mod integrators;
pub mod io;
pub mod linear_theory;
pub mod motion;
pub mod pairs;
pub mod probes;
pub mod report;
pub mod resources;
pub mod run;
pub mod ship;
pub mod solver;
pub mod sph;
pub mod study;
pub mod sweep;
pub mod validate;
pub mod walls;

// Old paths, kept for the modules and tests that still use them: the SPH core at the crate
// root (`crate::eos`, …), and the kernel and boundary modules as they were before the walls
// took the boundary particles and their force law.
pub use sph::{eos, loads, neighbors, particles, viscosity};

/// The cubic spline kernel (`sph::kernel`) with the boundary profile and tangential weight of
/// eqs. (9)-(11) (`walls::repulsive`), under their old path.
pub mod kernel {
    pub use crate::sph::kernel::*;
    pub use crate::walls::repulsive::{boundary_profile, tangential_weight};
}

/// The boundary particles (`walls::particles`) and their repulsion law of eqs. (9)-(11)
/// (`walls::repulsive`), under their old path.
pub mod boundary {
    pub use crate::walls::particles::BoundaryParticles;
    pub use crate::walls::repulsive::RepulsiveForce;
}

/// Floating-point type of every physical quantity (moments are small differences of large sums).
pub type Real = f64;

/// Standard gravity (m/s²), acting along −y in the earth frame.
pub const GRAVITY: Real = 9.81;
