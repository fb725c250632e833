//! Shared helpers of the integration tests.
#![allow(dead_code)]

use slosh::case::Case;
use slosh::Real;

/// The paper's tank and liquid at a coarse resolution (dp = 5 mm: 128 × 6 fluid particles), so
/// that a second of simulated time takes seconds. Tolerances in the tests are argued from it.
pub fn coarse_case() -> Case {
    let mut case = Case::paper();
    case.sph.particle_spacing = 0.005;
    case.sph.boundary_spacing = 0.005;
    case.motion.periods = 3.0;
    case.motion.transient_periods = 1.0;
    case.validate().expect("coarse case is valid");
    case
}

/// Largest particle speed (m/s).
pub fn max_speed(sim: &slosh::solver::Simulation) -> Real {
    slosh::run::max_speed(sim)
}
