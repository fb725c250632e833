//! The weakly compressible SPH solver: the rates of eqs. (4)-(5) with the walls' forces
//! (eqs. 9-11 for the paper's walls), advanced by a kick-drift-kick leap-frog (default) or the
//! predictor-corrector of Monaghan (1989) as used by Gray (2001), with the paper's three
//! time-step criteria (section 3.5). `Simulation` composes the parts: the fluid particles
//! (`sph`), the walls (`walls::Walls`), the pair cache (`pairs::PairCache`) and the integrator
//! (`integrators::Scheme`); `setup` builds it from a case.

mod error;
pub mod setup;

pub use crate::sph::time_step::TimeStepLimits;
pub use error::SimulationError;

use crate::case::Case;
use crate::geometry::TankShape;
use crate::integrators::{FixedPositions, Integrator, ParticleSystem, Scheme};
use crate::motion::{Pose, TankMotion};
use crate::pairs::{CacheState, PairCache, ViscosityVelocities};
use crate::sph::kernel::Kernel;
use crate::sph::loads::Loads;
use crate::sph::neighbors::ParticleOrder;
use crate::sph::particles::FluidParticles;
use crate::sph::rates::{FluidPhysics, ParticleRates};
use crate::walls::{TankInstant, WallModel, Walls};
use crate::Real;

/// Fraction of the settling time with full damping before its linear decay.
const SETTLING_HOLD: Real = 0.5;

/// Verlet skin of the neighbour lists, in smoothing lengths: lists hold pairs out to the
/// interaction range plus the skin and are rebuilt once particles may have crossed it.
const SKIN: Real = 0.2;

/// A time step below this fraction of the acoustic criterion is reported as a collapse.
const MIN_STEP_FRACTION: Real = 1e-3;

/// Runs `$body` with `$model` bound to the concrete wall model inside `$walls`: the pair passes
/// are then compiled once per model, with no dispatch per particle or pair.
macro_rules! with_wall_model {
    ($walls:expr, $model:ident => $body:expr) => {
        match $walls {
            Walls::Repulsive($model) => $body,
            Walls::Dummy($model) => $body,
        }
    };
}

/// What one time step reports: the state at its start t_n (the time-series sample).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// t_n (s); negative during settling, 0 when the motion starts.
    pub time: Real,
    /// Tank pose at t_n.
    pub pose: Pose,
    /// Loads of the liquid on the tank at t_n, per unit width.
    pub loads: Loads,
    /// Step taken from t_n (s).
    pub dt: Real,
    /// The criteria at t_n.
    pub limits: TimeStepLimits,
}

/// Where the run is in time, and the motion that places the tank.
#[derive(Debug, Clone)]
struct Clock {
    /// Current time (s).
    time: Real,
    /// Steps taken so far.
    steps: u64,
    /// The prescribed motion.
    motion: TankMotion,
}

/// What stays fixed during a run.
#[derive(Debug, Clone)]
struct Constants {
    physics: FluidPhysics,
    /// Δt_1 (s).
    gravity_step: Real,
    /// Δt_2 (s).
    acoustic_step: Real,
    settling_time: Real,
    settling_damping_rate: Real,
    /// The tank as drawn.
    tank: TankShape,
    /// The rectangle of the wall particles (the tank, or the tank grown by the offset): a
    /// particle beyond it has left the tank.
    wall_rectangle: TankShape,
    open_top: bool,
}

/// State and buffers of one simulation. Time runs from −settling_time (tank still, damped) to 0,
/// where the motion starts.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// Fluid particles (earth frame).
    pub fluid: FluidParticles,
    /// The walls: their model, and their particles (tank frame and current earth frame), read
    /// through `Deref` (`simulation.boundary.x`, `.len()`, …).
    pub boundary: Walls,
    integrator: Scheme,
    pairs: PairCache,
    clock: Clock,
    constants: Constants,
}

impl Simulation {
    /// Gap δ (m) between the boundary particles and the liquid's edge at rest (see
    /// `setup::wall_gap`).
    pub fn wall_gap(case: &Case) -> Real {
        setup::wall_gap(case)
    }

    /// How far outside the tank's walls the boundary particles sit (m), see
    /// `setup::boundary_offset`.
    pub fn boundary_offset(case: &Case) -> Real {
        setup::boundary_offset(case)
    }

    /// The rectangle the boundary particles line (see `setup::boundary_tank`).
    pub fn boundary_tank(case: &Case) -> TankShape {
        setup::boundary_tank(case)
    }

    /// Distance (m) from a wall at which the repulsion carries the bottom row's hydrostatic
    /// load (see `setup::wall_standoff`).
    pub fn wall_standoff(case: &Case) -> Real {
        setup::wall_standoff(case)
    }

    /// Current time (s).
    pub fn time(&self) -> Real {
        self.clock.time
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.clock.steps
    }

    /// Time at which the motion starts (0); before it the tank is still and velocities damped.
    pub fn settling_start(&self) -> Real {
        -self.constants.settling_time
    }

    /// The prescribed motion.
    pub fn motion(&self) -> &TankMotion {
        &self.clock.motion
    }

    /// The tank shape.
    pub fn tank(&self) -> &TankShape {
        &self.constants.tank
    }

    /// Smoothing length h (m).
    pub fn smoothing_length(&self) -> Real {
        self.constants.physics.kernel.smoothing_length()
    }

    /// Tank pose at time `t` (upright during settling).
    pub fn pose_at(&self, t: Real) -> Pose {
        self.clock.motion.pose(t)
    }

    /// The kernel.
    pub fn kernel(&self) -> &Kernel {
        &self.constants.physics.kernel
    }

    /// Ends settling now: the clock jumps to t = 0, where the motion starts (benchmarks).
    pub fn skip_to_motion(&mut self) {
        if self.clock.time < 0.0 {
            self.clock.time = 0.0;
            self.pairs.rates_changed();
        }
    }

    /// Replaces the motion (e.g. to hold the tank at a fixed tilt or stop it).
    pub fn set_motion(&mut self, motion: TankMotion) {
        self.clock.motion = motion;
        self.pairs.rates_changed();
    }

    /// Replaces the motion from the current time on, keeping the cached rates: the caller
    /// vouches that the new motion's pose at the current time is the old one's (e.g. the next
    /// step of a roll computed as the run goes, `motion::RollSegment`), so the walls stay where
    /// they are. The wall acceleration the walls took at their placement (used by the dummy walls'
    /// pressure, eq. 27 of Adami et al. 2012) stays the old motion's until the next placement.
    pub fn continue_motion(&mut self, motion: TankMotion) {
        self.clock.motion = motion;
    }

    /// The liquid's loads at the current time and the step the next `step(max_dt)` will take
    /// (the time-step criteria at the current state, capped by `max_dt`), without stepping: the
    /// rates this needs are those the step starts from, so it costs no extra evaluation with the
    /// leap-frog (the predictor-corrector evaluates again at its start and may take a step
    /// slightly different from this one).
    pub fn next_step(&mut self, max_dt: Real) -> Result<(Loads, Real), SimulationError> {
        let (_, mut system) = self.parts();
        system.ensure_rates(ParticleOrder::SortOnRebuild);
        let limits = system.time_step_limits()?;
        Ok((self.pairs.loads(), limits.step().min(max_dt)))
    }

    /// The integrator, and the rest of the state as the system it advances.
    fn parts(&mut self) -> (&mut Scheme, Dynamics<'_>) {
        let Self {
            fluid,
            boundary,
            integrator,
            pairs,
            clock,
            constants,
        } = self;
        let system = Dynamics {
            fluid,
            walls: boundary,
            pairs,
            clock,
            constants,
        };
        (integrator, system)
    }

    /// Advances one step of at most `max_dt` seconds; reports the state at the step's start.
    pub fn step(&mut self, max_dt: Real) -> Result<StepReport, SimulationError> {
        let time = self.clock.time;
        let pose = self.clock.motion.pose(time);
        let (integrator, mut system) = self.parts();
        let taken = integrator.step(&mut system, max_dt)?;
        Ok(StepReport {
            time,
            pose,
            loads: taken.loads,
            dt: taken.dt,
            limits: taken.limits,
        })
    }

    /// Loads on the tank in the current state, without stepping (e.g. the last sample of a run):
    /// those of the cached rates, or of an evaluation that keeps the particles' order.
    pub fn current_loads(&mut self) -> (Pose, Loads) {
        let pose = self.clock.motion.pose(self.clock.time);
        let (_, mut system) = self.parts();
        system.ensure_rates(ParticleOrder::Keep);
        (pose, self.pairs.loads())
    }

    /// Force of the liquid on each boundary particle (N/m, earth frame), the reactions of
    /// eqs. (9)-(11) (or of the dummy walls' pair terms of eq. 5) that eq. (12) sums: wall loads resolved along the walls. It reads the
    /// fluid–wall pairs of the last list update, which after a leap-frog step are those of the
    /// current state (after a predictor-corrector step, of its half step: a pair is missed only
    /// if the particles moved more than the skin since). It rebuilds nothing.
    pub fn wall_forces(&self) -> Vec<[Real; 2]> {
        self.boundary.forces_on_wall_particles(&self.fluid)
    }

    /// The pressure the wall feels (Pa) at `tank_point`, when that point lies on a wall (within
    /// dp/2 of it). Repulsive walls: the normal force of the liquid on the wall's boundary
    /// particles per unit length (the reactions of eqs. 9-11, those eq. 12 sums),
    /// Shepard-averaged along the wall with the kernel's weights over ±2h. Dummy walls: the wall
    /// pressure extrapolated to the point by eq. (27) of Adami et al. 2012. None off the walls,
    /// or with no boundary particle (or liquid) near. Like `wall_forces`, from the pairs of the
    /// last list update.
    pub fn wall_pressure(&self, tank_point: [Real; 2]) -> Option<Real> {
        self.boundary
            .wall_pressure(&self.fluid, &self.constants.physics.kernel, tank_point)
    }

    /// Calls `visit(k)` for every fluid particle k that may lie within 2h of the earth point
    /// `point` (a superset, in a fixed order), for interpolation at arbitrary points.
    pub fn for_each_fluid_near(&self, point: [Real; 2], visit: impl FnMut(usize)) {
        self.pairs.for_each_fluid_near(point, visit);
    }

    /// Neighbour-list rebuilds so far and the fluid pairs in the current list (each pair counted
    /// from both sides), for the benchmark's record of where the time goes.
    pub fn neighbor_statistics(&self) -> (u64, usize) {
        self.pairs.statistics()
    }
}

/// The simulation's state as the particle system an integrator advances (everything but the
/// integrator, borrowed).
struct Dynamics<'a> {
    fluid: &'a mut FluidParticles,
    walls: &'a mut Walls,
    pairs: &'a mut PairCache,
    clock: &'a mut Clock,
    constants: &'a Constants,
}

impl Dynamics<'_> {
    /// Moves the walls to the tank's pose at `time`, which it returns.
    fn place_walls(&mut self, time: Real) -> Pose {
        let pose = self.clock.motion.pose(time);
        self.walls.place(&TankInstant {
            pose,
            motion: &self.clock.motion,
            time,
        });
        self.pairs.rates_changed();
        pose
    }
}

impl ParticleSystem for Dynamics<'_> {
    type Error = SimulationError;

    fn time(&self) -> Real {
        self.clock.time
    }

    fn fluid(&self) -> &FluidParticles {
        self.fluid
    }

    fn fluid_at_fixed_positions(&mut self) -> (FixedPositions<'_>, &[ParticleRates]) {
        (FixedPositions::of(self.fluid), self.pairs.rates())
    }

    fn fluid_to_move(&mut self) -> (&mut FluidParticles, &[ParticleRates]) {
        self.pairs.positions_changed();
        (self.fluid, self.pairs.rates())
    }

    fn evaluate(&mut self, time: Real, order: ParticleOrder) {
        let pose = self.place_walls(time);
        self.update_lists(order);
        self.pair_geometry();
        let physics = &self.constants.physics;
        let axis = self.clock.motion.roll_axis(&pose);
        with_wall_model!(&mut *self.walls, walls => self.pairs.force_pass(
            self.fluid,
            physics,
            walls,
            ViscosityVelocities::Particles,
            axis,
        ));
    }

    fn ensure_rates(&mut self, order: ParticleOrder) {
        if self.pairs.state() < CacheState::Rates {
            self.evaluate(self.clock.time, order);
        }
    }

    fn time_step_limits(&self) -> Result<TimeStepLimits, SimulationError> {
        let constants = self.constants;
        let nearest_wall = self.pairs.nearest_wall();
        let limits = TimeStepLimits {
            gravity: constants.gravity_step,
            acoustic: constants.acoustic_step,
            boundary: self.walls.time_step_limit(nearest_wall),
        };
        if limits.step() < MIN_STEP_FRACTION * constants.acoustic_step {
            let rates = self.pairs.rates();
            let closest = (0..rates.len())
                .min_by(|&a, &b| rates[a].nearest_wall.total_cmp(&rates[b].nearest_wall))
                .unwrap_or(0);
            let fluid = &self.fluid;
            let speed = match (fluid.vx.get(closest), fluid.vy.get(closest)) {
                (Some(u), Some(v)) => u.hypot(*v),
                _ => 0.0,
            };
            return Err(SimulationError::TimeStepCollapsed {
                time: self.clock.time,
                particle: self.fluid.id.get(closest).copied().unwrap_or(0),
                dt: limits.step(),
                distance: nearest_wall,
                speed,
                stopped_up_to: self.walls.largest_stopped_speed(),
            });
        }
        Ok(limits)
    }

    fn loads(&self) -> Loads {
        self.pairs.loads()
    }

    fn continuity(&mut self) {
        let physics = &self.constants.physics;
        with_wall_model!(&*self.walls, walls => {
            self.pairs.continuity_pass(self.fluid, physics, walls)
        });
    }

    fn shift_particles(&mut self) {
        let physics = &self.constants.physics;
        let Some(shifting) = &physics.shifting else {
            return;
        };
        with_wall_model!(&*self.walls, walls => {
            self.pairs.shift_pass(self.fluid, physics, shifting, walls)
        });
    }

    fn advance_clock(&mut self, dt: Real) {
        self.clock.time += dt;
        self.clock.steps += 1;
        self.place_walls(self.clock.time);
    }

    fn update_lists(&mut self, order: ParticleOrder) {
        self.pairs.update_lists(self.fluid, self.walls, order);
    }

    fn pair_geometry(&mut self) {
        let physics = &self.constants.physics;
        with_wall_model!(&*self.walls, walls => {
            self.pairs.geometry_pass(self.fluid, physics, walls)
        });
    }

    fn forces_with_velocities(&mut self, velocities: [&[Real]; 2]) {
        let pose = self.clock.motion.pose(self.clock.time);
        let axis = self.clock.motion.roll_axis(&pose);
        let physics = &self.constants.physics;
        with_wall_model!(&mut *self.walls, walls => self.pairs.force_pass(
            self.fluid,
            physics,
            walls,
            ViscosityVelocities::Given(velocities),
            axis,
        ));
    }

    /// During settling (t < 0) the velocities are relaxed at a rate held, then decaying
    /// linearly to zero at t = 0; 1 afterwards.
    fn settling_factor(&self, t: Real, dt: Real) -> Real {
        if t >= 0.0 {
            return 1.0;
        }
        let constants = self.constants;
        let remaining = -(t + 0.5 * dt) / constants.settling_time.max(dt);
        let rate = constants.settling_damping_rate * (remaining / (1.0 - SETTLING_HOLD)).min(1.0);
        1.0 / (1.0 + dt * rate.max(0.0))
    }

    fn check(&self) -> Result<(), SimulationError> {
        let pose = self.clock.motion.pose(self.clock.time);
        error::check_particles(
            self.fluid,
            &self.constants.wall_rectangle,
            self.constants.open_top,
            &pose,
            self.clock.time,
        )
    }
}
