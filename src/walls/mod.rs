//! The tank walls, behind one trait: a wall model owns its particles, sets them up from the
//! tank, moves them with it, adds its part to the fluid's rates, and reports the reactions
//! from which the loads (eq. 12) and the wall probes are computed.
//!
//! Two models: the paper's repulsive boundary particles (eqs. 9-11,
//! `repulsive::RepulsiveWalls`), and the dummy particles of Adami, Hu & Adams 2012
//! (`adami2012::DummyWalls`), whose wall particles take part in the continuity and momentum
//! sums with their own pressure: `place` gives them the tank's motion (for the wall
//! acceleration), `prepare_forces` the fluid pressures to extrapolate, `add_density_rate` and
//! `add_forces` their terms.

pub mod adami2012;
pub mod pairs;
pub mod particles;
pub mod repulsive;

use crate::geometry::TankShape;
use crate::motion::{Pose, TankMotion};
use crate::sph::kernel::Kernel;
use crate::sph::particles::FluidParticles;
use crate::sph::rates::{FluidPhysics, ParticleRates};
use crate::sph::shifting::ShiftSums;
use crate::Real;
use adami2012::DummyWalls;
use particles::BoundaryParticles;
use repulsive::RepulsiveWalls;

/// The drawn wall of `tank` nearest to the tank point `point`, for the wall probes: its signed
/// distance (positive inside), its inward normal and the point's coordinate along it. The top
/// wall counts only when the tank is closed.
pub fn nearest_wall(tank: &TankShape, open_top: bool, point: [Real; 2]) -> (Real, [Real; 2], Real) {
    wall_faces(tank, open_top, point)
        .into_iter()
        .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
        .expect("four walls")
}

/// The four drawn walls of `tank` seen from the tank point `point`: each one's signed distance
/// (positive inside), inward normal and the point's coordinate along it. A wall that is not
/// there is infinitely far: the top of an open tank, and its side walls above their tops.
pub fn wall_faces(
    tank: &TankShape,
    open_top: bool,
    point: [Real; 2],
) -> [(Real, [Real; 2], Real); 4] {
    let [x, y] = point;
    let (left, right) = (-0.5 * tank.breadth, 0.5 * tank.breadth);
    let (bottom, top) = (tank.bottom_above_axis, tank.bottom_above_axis + tank.height);
    let top_distance = if open_top { Real::INFINITY } else { top - y };
    let (left_distance, right_distance) = if open_top && y > top {
        (Real::INFINITY, Real::INFINITY)
    } else {
        (x - left, right - x)
    };
    [
        (left_distance, [1.0, 0.0], y),
        (right_distance, [-1.0, 0.0], y),
        (y - bottom, [0.0, 1.0], x),
        (top_distance, [0.0, -1.0], x),
    ]
}

/// What a wall model is set up from: the tank, where its particles go, and the resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallSetup {
    /// The tank as drawn: wall probes read points on its walls.
    pub tank: TankShape,
    /// The rectangle the wall particles line (the tank, or the tank grown by an offset).
    pub wall_rectangle: TankShape,
    /// No top wall.
    pub open_top: bool,
    /// Largest spacing of the wall particles along a wall (m).
    pub wall_spacing: Real,
    /// Initial fluid particle spacing dp (m).
    pub particle_spacing: Real,
    /// Smoothing length h (m).
    pub smoothing_length: Real,
    /// The kernel's support radius 2h (m).
    pub support_radius: Real,
    /// Numerical sound speed c_s (m/s).
    pub sound_speed: Real,
    /// Verlet skin of the fluid–wall lists (m).
    pub skin: Real,
}

/// The tank at one instant, what the walls move with.
#[derive(Debug, Clone, Copy)]
pub struct TankInstant<'a> {
    /// The tank's pose.
    pub pose: Pose,
    /// The prescribed motion the pose comes from, for a model that needs more of it than the
    /// pose (the wall acceleration in the pressure extrapolation of Adami et al. 2012).
    pub motion: &'a TankMotion,
    /// The time of the instant (s).
    pub time: Real,
}

/// The fluid as the force pass sees it, handed to a wall model for its part of a particle's
/// rates.
#[derive(Debug, Clone, Copy)]
pub struct FluidSide<'a> {
    /// The particles, their pressures already from their densities (eq. 8).
    pub particles: &'a FluidParticles,
    /// The velocities of the viscosity term (the particles' own or an integrator's prediction).
    pub velocities: [&'a [Real]; 2],
    /// P/ρ² of every particle, the pressure term of eq. (5).
    pub pressure_term: &'a [Real],
    /// The kernel, equation of state and viscosity.
    pub physics: &'a FluidPhysics,
}

/// A model of the tank walls. The pair passes call `add_density_rate` and `add_forces` once per
/// fluid particle, generically (no dynamic dispatch in the loops).
pub trait WallModel: Sync {
    /// The wall particles (tank-frame and current earth-frame positions and normals).
    fn particles(&self) -> &BoundaryParticles;

    /// Moves the walls rigidly with the tank to `tank`.
    fn place(&mut self, tank: &TankInstant<'_>);

    /// Rebuilds the fluid–wall pairs at the current positions.
    fn rebuild_pairs(&mut self, fluid: &FluidParticles);

    /// Rebuilds the fluid–wall pairs only if one may have come into range since they were built.
    fn refresh_pairs(&mut self, fluid: &FluidParticles);

    /// Called by the force pass once the fluid pressures are known, before `add_forces`: a
    /// model whose wall particles carry a pressure extrapolates it here. Nothing by default.
    fn prepare_forces(&mut self, _fluid: &FluidSide<'_>) {}

    /// Adds the walls' part of fluid particle i's continuity rate (eq. 4) to `density_rate`.
    /// Nothing by default: walls that only repel take no part in the sums.
    #[inline]
    fn add_density_rate(&self, _i: usize, _fluid: &FluidParticles, _density_rate: &mut Real) {}

    /// Adds the wall particles near fluid particle i to the sums of its particle shift (∇C, ∇·r,
    /// ∇ρ; `sph::shifting`) as neighbours with their volume and density. Nothing by default:
    /// walls without volume leave the support cut, and the shift skips such particles.
    #[inline]
    fn add_shift_sums(&self, _i: usize, _fluid: &FluidParticles, _sums: &mut ShiftSums) {}

    /// Adds the walls' accelerations on fluid particle i to `rates.ax`, `rates.ay` (the fluid's
    /// part already there) and sets `rates.reaction` (the walls' force on the particle and its
    /// moment, for eq. 12) and `rates.nearest_wall` (for Δt_3).
    fn add_forces(&self, i: usize, fluid: &FluidSide<'_>, rates: &mut ParticleRates);

    /// The walls' time-step limit (s) given the smallest `nearest_wall` of the rates: Δt_3 of
    /// section 3.5 for the repulsive walls.
    fn time_step_limit(&self, nearest_wall: Real) -> Real;

    /// Force of the liquid on each wall particle (N/m, earth frame), with the fluid–wall pairs of
    /// the last list update.
    fn forces_on_wall_particles(&self, fluid: &FluidParticles) -> Vec<[Real; 2]>;

    /// The pressure the wall feels (Pa) at `tank_point` when it lies on a wall, None elsewhere,
    /// with the fluid–wall pairs of the last list update.
    fn wall_pressure(
        &self,
        fluid: &FluidParticles,
        kernel: &Kernel,
        tank_point: [Real; 2],
    ) -> Option<Real>;
}

/// The wall model a case chose. Passes that loop over pairs match on it once and run
/// monomorphised for the model (see `Simulation`'s `with_wall_model!`); the trait
/// implementation below serves the rest.
// One `Walls` per simulation: the variants' sizes do not matter, and boxing would put a
// pointer chase in front of the pair loops' wall data.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Walls {
    /// Repulsive boundary particles, eqs. (9)-(11).
    Repulsive(RepulsiveWalls),
    /// Dummy particles after Adami, Hu & Adams 2012 (`adami2012::DummyWalls`).
    Dummy(DummyWalls),
}

impl Walls {
    /// The largest speed (m/s) at which the walls stop a lone particle running straight at
    /// them, for a bounded wall force (the repulsive walls); `None` for the dummy walls, whose
    /// pressure grows with the compression.
    pub fn largest_stopped_speed(&self) -> Option<Real> {
        match self {
            Walls::Repulsive(walls) => Some(walls.largest_stopped_speed()),
            Walls::Dummy(_) => None,
        }
    }
}

impl WallModel for Walls {
    fn particles(&self) -> &BoundaryParticles {
        match self {
            Walls::Repulsive(walls) => walls.particles(),
            Walls::Dummy(walls) => walls.particles(),
        }
    }

    fn place(&mut self, tank: &TankInstant<'_>) {
        match self {
            Walls::Repulsive(walls) => walls.place(tank),
            Walls::Dummy(walls) => walls.place(tank),
        }
    }

    fn rebuild_pairs(&mut self, fluid: &FluidParticles) {
        match self {
            Walls::Repulsive(walls) => walls.rebuild_pairs(fluid),
            Walls::Dummy(walls) => walls.rebuild_pairs(fluid),
        }
    }

    fn refresh_pairs(&mut self, fluid: &FluidParticles) {
        match self {
            Walls::Repulsive(walls) => walls.refresh_pairs(fluid),
            Walls::Dummy(walls) => walls.refresh_pairs(fluid),
        }
    }

    fn prepare_forces(&mut self, fluid: &FluidSide<'_>) {
        match self {
            Walls::Repulsive(walls) => walls.prepare_forces(fluid),
            Walls::Dummy(walls) => walls.prepare_forces(fluid),
        }
    }

    #[inline]
    fn add_density_rate(&self, i: usize, fluid: &FluidParticles, density_rate: &mut Real) {
        match self {
            Walls::Repulsive(walls) => walls.add_density_rate(i, fluid, density_rate),
            Walls::Dummy(walls) => walls.add_density_rate(i, fluid, density_rate),
        }
    }

    #[inline]
    fn add_shift_sums(&self, i: usize, fluid: &FluidParticles, sums: &mut ShiftSums) {
        match self {
            Walls::Repulsive(walls) => walls.add_shift_sums(i, fluid, sums),
            Walls::Dummy(walls) => walls.add_shift_sums(i, fluid, sums),
        }
    }

    #[inline]
    fn add_forces(&self, i: usize, fluid: &FluidSide<'_>, rates: &mut ParticleRates) {
        match self {
            Walls::Repulsive(walls) => walls.add_forces(i, fluid, rates),
            Walls::Dummy(walls) => walls.add_forces(i, fluid, rates),
        }
    }

    fn time_step_limit(&self, nearest_wall: Real) -> Real {
        match self {
            Walls::Repulsive(walls) => walls.time_step_limit(nearest_wall),
            Walls::Dummy(walls) => walls.time_step_limit(nearest_wall),
        }
    }

    fn forces_on_wall_particles(&self, fluid: &FluidParticles) -> Vec<[Real; 2]> {
        match self {
            Walls::Repulsive(walls) => walls.forces_on_wall_particles(fluid),
            Walls::Dummy(walls) => walls.forces_on_wall_particles(fluid),
        }
    }

    fn wall_pressure(
        &self,
        fluid: &FluidParticles,
        kernel: &Kernel,
        tank_point: [Real; 2],
    ) -> Option<Real> {
        match self {
            Walls::Repulsive(walls) => walls.wall_pressure(fluid, kernel, tank_point),
            Walls::Dummy(walls) => walls.wall_pressure(fluid, kernel, tank_point),
        }
    }
}

/// Read access to the wall particles (`simulation.boundary.x`, `.len()`, …), whatever the model.
impl std::ops::Deref for Walls {
    type Target = BoundaryParticles;

    fn deref(&self) -> &BoundaryParticles {
        self.particles()
    }
}
