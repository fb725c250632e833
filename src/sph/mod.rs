//! The SPH core: the kernel, the equation of state, the artificial viscosity, the density
//! diffusion (δ-SPH), the particle shifting (Lind et al. 2012), the neighbour
//! search, the fluid particle arrays, the per-particle rates, the time-step criteria and the
//! loads. It imports nothing from the layers above (walls, integrators, pair cache, solver,
//! tank, applications): only `Real` and `GRAVITY` from the crate root.

pub mod diffusion;
pub mod eos;
pub mod kernel;
pub mod loads;
pub mod neighbors;
pub mod particles;
pub mod rates;
pub mod shifting;
pub mod time_step;
pub mod viscosity;

/// Particles per parallel chunk of the per-particle update loops: below this they run on one
/// thread (at the paper's resolution the scheduling would cost more than the loop).
pub const SERIAL_LOOP: usize = 8192;

/// Particles per parallel work item of the pair loops (each item visits every pair of its
/// particles): large enough to amortise the scheduling.
pub const PAIR_BLOCK: usize = 256;
