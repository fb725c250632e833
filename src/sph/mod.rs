//! The SPH core: the kernel, the equation of state, the artificial viscosity, the neighbour
//! search, the fluid particle arrays and the loads. It imports nothing from the layers above
//! (walls, integrators, pair cache, solver, tank, applications): only `Real` and `GRAVITY`.

pub mod eos;
pub mod kernel;
pub mod loads;
pub mod neighbors;
pub mod particles;
pub mod viscosity;
