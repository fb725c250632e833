//! slosh: 2D weakly compressible SPH of liquid sloshing in a tank under forced roll.
//!
//! The method follows Delorme, Casasús, Pérez-Rojas & Souto-Iglesias, "Calculation of liquid loads
//! response to forced roll with SPH" (equation numbers in doc comments are that paper's), with the
//! readings fixed in the project's conventions (SI units, θ = θa sin ωt counter-clockwise, moments
//! about the roll axis counter-clockwise). The library never prints; the `slosh` binary does.
#![warn(missing_docs)]

pub mod analysis;
pub mod bench;
pub mod boundary;
pub mod case;
pub mod csv;
pub mod eos;
pub mod folders;
pub mod geometry;
pub mod io;
pub mod kernel;
pub mod loads;
pub mod motion;
pub mod neighbors;
pub mod particles;
pub mod probes;
pub mod report;
pub mod resources;
pub mod run;
pub mod ship;
pub mod solver;
pub mod sweep;
pub mod validate;
pub mod viscosity;

/// Floating-point type of every physical quantity (moments are small differences of large sums).
pub type Real = f64;

/// Standard gravity (m/s²), acting along −y in the earth frame.
pub const GRAVITY: Real = 9.81;
