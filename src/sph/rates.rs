//! The constants of the fluid's rate equations and what one evaluation of them gives per fluid
//! particle.

use super::diffusion::DensityDiffusion;
use super::eos::Tait;
use super::kernel::{GradientTable, Kernel};
use super::loads::BoundaryReaction;
use super::shifting::ParticleShifting;
use super::viscosity::ArtificialViscosity;
use crate::Real;
use serde::{Deserialize, Serialize};

/// Time derivatives and wall reactions of one fluid particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct ParticleRates {
    /// Acceleration dv_x/dt (m/s²): momentum with gravity (eqs. 5-7) and the walls' forces.
    pub ax: Real,
    /// Acceleration dv_y/dt (m/s²).
    pub ay: Real,
    /// Continuity rate dρ/dt (kg/(m³·s)), eq. (4).
    pub density_rate: Real,
    /// The walls' force on the particle and its moment, summed by eq. (12) into the loads.
    pub reaction: BoundaryReaction,
    /// Smallest normal distance to an interacting wall particle (m), for Δt_3 (section 3.5).
    pub nearest_wall: Real,
    /// How many of the particle's listed (higher) neighbours are within 2h: the pair cache
    /// packs them at the front of the particle's list slots.
    pub pairs_in_range: usize,
}

/// The constants of the fluid's rate equations: kernel (eqs. 1-3), equation of state (eq. 8),
/// artificial viscosity (eqs. 6-7), the optional density diffusion of the continuity
/// equation (δ-SPH, `diffusion::DensityDiffusion`) and the optional particle shifting
/// (`shifting::ParticleShifting`).
#[derive(Debug, Clone)]
pub struct FluidPhysics {
    /// The kernel W.
    pub kernel: Kernel,
    /// The kernel's (dW/dr)/r tabulated against r², for the pair loop.
    pub gradients: GradientTable,
    /// Tait equation of state.
    pub eos: Tait,
    /// Monaghan's artificial viscosity.
    pub viscosity: ArtificialViscosity,
    /// The δ-SPH term of the continuity equation; None for the paper's eq. (4) alone.
    pub diffusion: Option<DensityDiffusion>,
    /// The particle shift of the integrator's drift; None for none (the paper's model).
    pub shifting: Option<ParticleShifting>,
}

impl FluidPhysics {
    /// The constants for `kernel`, `eos` and `viscosity`, with the kernel's gradient table and
    /// no density diffusion.
    pub fn new(kernel: Kernel, eos: Tait, viscosity: ArtificialViscosity) -> Self {
        Self {
            kernel,
            gradients: GradientTable::new(&kernel),
            eos,
            viscosity,
            diffusion: None,
            shifting: None,
        }
    }

    /// The same constants with the density diffusion `diffusion` (None: none).
    pub fn with_diffusion(self, diffusion: Option<DensityDiffusion>) -> Self {
        Self { diffusion, ..self }
    }

    /// The same constants with the particle shifting `shifting` (None: none).
    pub fn with_shifting(self, shifting: Option<ParticleShifting>) -> Self {
        Self { shifting, ..self }
    }
}

/// How a wall particle's pressure term acts on a fluid particle (`sph.wall_pressure_force`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallPressureForce {
    /// Along the pair's line r_iw, as Adami et al. 2012 have it (eq. 5 with the wall particles as
    /// neighbours): a central force. The band's lattice then pushes a particle sideways as well,
    /// towards the hollows between wall particles, and a liquid sliding along the wall has to
    /// climb out of them (`walls::adami2012`).
    #[default]
    Central,
    /// A smooth band (ours): along the wall particle's band normal n_w the pair term as Adami et
    /// al. have it, and along the wall the difference form, −m_w (p_w/ρ_w² − p_i/ρ_i²) ∇_t W_iw
    /// (∇_t W the gradient's part along the wall). A uniform pressure then pushes only along
    /// n_w, so the lattice has no hollows, while a pressure that varies along the wall (a side
    /// wall's hydrostatics) still acts there. The viscous term stays along r_iw. Not central:
    /// its reaction on the tank acts along the same line through the fluid particle.
    Smooth,
}

impl WallPressureForce {
    /// The case-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            WallPressureForce::Central => "central",
            WallPressureForce::Smooth => "smooth",
        }
    }

    /// Whether this is the default, Adami et al.'s central pair term.
    pub fn is_central(&self) -> bool {
        *self == WallPressureForce::Central
    }

    /// Every choice, in the order the docs list them.
    pub const ALL: [WallPressureForce; 2] = [WallPressureForce::Central, WallPressureForce::Smooth];
}

impl std::str::FromStr for WallPressureForce {
    type Err = String;

    /// The case-file spellings, for the command line.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "central" => Ok(WallPressureForce::Central),
            "smooth" => Ok(WallPressureForce::Smooth),
            other => Err(format!(
                "unknown wall pressure force `{other}`: central or smooth"
            )),
        }
    }
}
