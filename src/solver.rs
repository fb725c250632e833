//! The weakly compressible SPH solver: rates of eqs. (4)-(5) with the boundary force of
//! eqs. (9)-(11), advanced by a kick-drift-kick leap-frog (default) or the predictor-corrector of
//! Monaghan (1989) as used by Gray (2001), with the paper's three time-step criteria (section 3.5).

use crate::boundary::{BoundaryParticles, RepulsiveForce};
use crate::case::{BoundaryPlacement, Case, Integrator};
use crate::eos::Tait;
use crate::geometry::TankShape;
use crate::kernel::{CubicSpline, GradientTable};
use crate::loads::{BoundaryReaction, Loads};
use crate::motion::{Pose, TankMotion};
use crate::neighbors::{CellList, NeighborList};
use crate::particles::FluidParticles;
use crate::viscosity::ArtificialViscosity;
use crate::{Real, GRAVITY};
use rayon::prelude::*;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// A fluid particle crossed a wall.
    #[error(
        "at t = {time:.6} s fluid particle {particle} left the tank: tank coordinates ({x:.5}, {y:.5}) m are outside x in [{x_min}, {x_max}], y in [{y_min}, {y_max}]"
    )]
    ParticleLeftTank {
        /// Simulated time (s).
        time: Real,
        /// Particle id (its index in the initial lattice).
        particle: u32,
        /// Tank-frame x (m).
        x: Real,
        /// Tank-frame y (m).
        y: Real,
        /// Tank interior bounds (m).
        x_min: Real,
        /// Tank interior bounds (m).
        x_max: Real,
        /// Tank interior bounds (m).
        y_min: Real,
        /// Tank interior bounds (m).
        y_max: Real,
    },
    /// A density, velocity or position became NaN or infinite.
    #[error("at t = {time:.6} s fluid particle {particle} has a non-finite {quantity} ({value})")]
    NonFinite {
        /// Simulated time (s).
        time: Real,
        /// Particle id.
        particle: u32,
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: Real,
    },
    /// The boundary criterion drove the time step to a vanishing value.
    #[error(
        "at t = {time:.6} s the time step collapsed to {dt:.3e} s: fluid particle {particle} is {distance:.3e} m from a wall (boundary criterion of section 3.5); the run is unstable"
    )]
    TimeStepCollapsed {
        /// Simulated time (s).
        time: Real,
        /// Id of the particle closest to a wall.
        particle: u32,
        /// The step (s).
        dt: Real,
        /// Smallest normal distance to a boundary particle (m).
        distance: Real,
    },
}

/// Time derivatives and wall reactions of one fluid particle.
#[derive(Debug, Clone, Copy, Default)]
struct Rates {
    ax: Real,
    ay: Real,
    density_rate: Real,
    reaction: BoundaryReaction,
    /// Smallest normal distance to an interacting boundary particle (m), for Δt_3.
    nearest_wall: Real,
    /// How many of the particle's listed neighbours are within 2h (see `pairs_in_range`).
    pairs_in_range: usize,
}

/// The constants of the rate equations.
#[derive(Debug, Clone)]
struct Physics {
    kernel: CubicSpline,
    /// The kernel's (dW/dr)/r tabulated against r², for the pair loop.
    gradients: GradientTable,
    eos: Tait,
    viscosity: ArtificialViscosity,
    wall: RepulsiveForce,
}

/// The three criteria of section 3.5, in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// Gravity: Δt_1 = 0.5 √(h/g).
    pub gravity: Real,
    /// Viscous (Courant): Δt_2 = C · 2h / (c_s (2 + α)), C the case's `courant_factor`
    /// (the paper prints no factor; see `SphSection::courant_factor`).
    pub viscous: Real,
    /// Boundary: Δt_3 = 0.5 min r⊥ / √(0.01 c_s²) (infinite with no particle near a wall).
    pub boundary: Real,
}

impl TimeStepLimits {
    /// The step taken: the smallest criterion.
    pub fn step(&self) -> Real {
        self.gravity.min(self.viscous).min(self.boundary)
    }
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

/// Velocity relaxation rate during settling, in units of √(g/dp), the frequency of gravity waves
/// at the particle scale. The rate is held over the first part of settling and decays linearly to
/// zero at t = 0. 0.2 still overdamps the first sloshing mode, yet lets the particles of the
/// initial square lattice finish their small rearrangements (single particles hopping to a
/// staggered neighbour arrangement) during settling: at 1.0 they crept, stalled by the damping,
/// and hopped at up to 10% of √(g h) after it, in the still tank of `tests/physics.rs`.
const SETTLING_DAMPING: Real = 0.2;

/// Fraction of the settling time with full damping before its linear decay.
const SETTLING_HOLD: Real = 0.5;

/// Verlet skin of the neighbour lists, in smoothing lengths: lists hold pairs out to the
/// interaction range plus the skin and are rebuilt once particles may have crossed it.
const SKIN: Real = 0.2;

/// Positions at which the neighbour lists were built.
#[derive(Debug, Clone, Default)]
struct ListReference {
    /// Fluid positions at the last fluid-list build.
    fluid_x: Vec<Real>,
    fluid_y: Vec<Real>,
    /// Fluid and wall positions at the last wall-list build.
    wall_fluid_x: Vec<Real>,
    wall_fluid_y: Vec<Real>,
    boundary_x: Vec<Real>,
    boundary_y: Vec<Real>,
}

/// The two largest distances moved by any points since `x0`, `y0` (largest first): no pair
/// can have closed in by more than their sum.
fn largest_displacements(x: &[Real], y: &[Real], x0: &[Real], y0: &[Real]) -> [Real; 2] {
    // The two largest squared displacements, merged pairwise (exact, so in any order).
    let push = |[first, second]: [Real; 2], d: Real| {
        if d > second {
            [d.max(first), d.min(first)]
        } else {
            [first, second]
        }
    };
    let [first, second] = (0..x.len())
        .into_par_iter()
        .with_min_len(SERIAL_LOOP)
        .fold(
            || [0.0, 0.0],
            |top, k| push(top, (x[k] - x0[k]).powi(2) + (y[k] - y0[k]).powi(2)),
        )
        .reduce(|| [0.0, 0.0], |a, b| push(push(a, b[0]), b[1]));
    [first.sqrt(), second.sqrt()]
}

/// A time step below this fraction of the viscous criterion is reported as a collapse.
const MIN_STEP_FRACTION: Real = 1e-3;

/// State and buffers of one simulation. Time runs from −settling_time (tank still, damped) to 0,
/// where the motion starts.
#[derive(Debug, Clone)]
pub struct Simulation {
    physics: Physics,
    integrator: Integrator,
    motion: TankMotion,
    open_top: bool,
    tank: TankShape,
    /// The rectangle of the boundary particles (the tank, or the tank grown by the offset).
    boundary_tank: TankShape,
    settling_time: Real,
    settling_damping_rate: Real,
    /// Initial particle spacing dp (m).
    particle_spacing: Real,
    gravity_step: Real,
    viscous_step: Real,
    boundary_step_factor: Real,
    /// Fluid particles (earth frame).
    pub fluid: FluidParticles,
    /// Boundary particles (tank frame and current earth frame).
    pub boundary: BoundaryParticles,
    time: Real,
    steps: u64,
    fluid_cells: CellList,
    boundary_cells: CellList,
    list_reference: Option<ListReference>,
    fluid_neighbors: NeighborList,
    wall_neighbors: NeighborList,
    skin: Real,
    rates: Vec<Rates>,
    rates_scratch: Vec<Rates>,
    /// (dW/dr)/r of every listed fluid pair (aligned with `fluid_neighbors`), from the last
    /// geometry pass: the continuity and momentum passes at the same positions reuse it.
    kernel_gradients: Vec<Real>,
    /// The neighbours within 2h, packed at the front of each particle's list slots (aligned
    /// with `kernel_gradients`, `Rates::pairs_in_range` of them): the passes after the geometry
    /// pass skip the skin's pairs, whose kernel gradient is zero.
    pairs_in_range: Vec<u32>,
    /// `kernel_gradients` belong to the current positions and lists.
    gradients_current: bool,
    /// `rates` and `last_loads` belong to the current state (leap-frog: the end of the last step).
    rates_current: bool,
    /// Neighbour-list rebuilds so far.
    list_rebuilds: u64,
    /// Loads of the last force evaluation.
    last_loads: Loads,
    /// Smallest wall distance of the last force evaluation (m).
    last_nearest_wall: Real,
    /// P/ρ² of each particle, the pressure term of eq. (5), computed once per evaluation.
    pressure_term: Vec<Real>,
    start_x: Vec<Real>,
    start_y: Vec<Real>,
    start_vx: Vec<Real>,
    start_vy: Vec<Real>,
    start_density: Vec<Real>,
    scratch: Vec<Real>,
}

impl Simulation {
    /// Builds the initial state of a validated case: a lattice filling the liquid rectangle with
    /// hydrostatic densities (inverse of eq. 8), at rest, the tank still at its heel angle.
    pub fn new(case: &Case) -> Self {
        let h = case.smoothing_length();
        let kernel = CubicSpline::new(h);
        let eos = Tait::new(case.liquid.density, case.sph.sound_speed);
        let viscosity = ArtificialViscosity {
            alpha: case.sph.viscosity_alpha,
            sound_speed: case.sph.sound_speed,
            smoothing_length: h,
        };
        let wall =
            RepulsiveForce::new(h, case.sph.sound_speed, case.sph.boundary_force_coefficient);
        let tank = case.tank_shape();
        let boundary_tank = Self::boundary_tank(case);
        let boundary = BoundaryParticles::for_tank(
            &boundary_tank,
            case.sph.boundary_spacing,
            case.tank.open_top,
        );
        let fluid = Self::initial_lattice(case, &eos);
        let n = fluid.len();
        let max_spacing = boundary.spacing.iter().cloned().fold(0.0, Real::max);
        let f = case.sph.boundary_force_coefficient * case.sph.sound_speed.powi(2);
        let mut sim = Self {
            physics: Physics {
                kernel,
                gradients: GradientTable::new(&kernel),
                eos,
                viscosity,
                wall,
            },
            integrator: case.sph.integrator,
            motion: TankMotion::of_case(case),
            open_top: case.tank.open_top,
            tank,
            boundary_tank,
            settling_time: case.run.settling_time,
            settling_damping_rate: SETTLING_DAMPING * (GRAVITY / case.sph.particle_spacing).sqrt(),
            particle_spacing: case.sph.particle_spacing,
            gravity_step: 0.5 * (h / GRAVITY).sqrt(),
            viscous_step: case.sph.time_step_factor() * 2.0 * h
                / (case.sph.sound_speed * (2.0 + case.sph.viscosity_alpha)),
            boundary_step_factor: 0.5 / f.sqrt(),
            fluid,
            boundary,
            time: -case.run.settling_time,
            steps: 0,
            fluid_cells: CellList::new(kernel.support_radius() + SKIN * h),
            // A wall particle interacts out to r⊥ < 2h and r∥ < Δp.
            boundary_cells: CellList::new(
                (kernel.support_radius().powi(2) + max_spacing.powi(2)).sqrt() + SKIN * h,
            ),
            list_reference: None,
            fluid_neighbors: NeighborList::default(),
            wall_neighbors: NeighborList::default(),
            skin: SKIN * h,
            rates: vec![Rates::default(); n],
            rates_scratch: Vec::with_capacity(n),
            kernel_gradients: Vec::new(),
            pairs_in_range: Vec::new(),
            gradients_current: false,
            rates_current: false,
            list_rebuilds: 0,
            last_loads: Loads::default(),
            last_nearest_wall: Real::INFINITY,
            pressure_term: vec![0.0; n],
            start_x: vec![0.0; n],
            start_y: vec![0.0; n],
            start_vx: vec![0.0; n],
            start_vy: vec![0.0; n],
            start_density: vec![0.0; n],
            scratch: Vec::with_capacity(n),
        };
        let start = sim.motion.pose(sim.time);
        sim.boundary.place(&start);
        // The lattice was laid out in the tank at its heel with the roll axis at the origin;
        // carry it to where the motion starts (e.g. a sway A cos ωt starts at x = A).
        let lattice_pose = Pose::tilted(case.motion.heel_deg.to_radians()).rotation();
        let start_pose = start.rotation();
        for k in 0..sim.fluid.len() {
            let tank = lattice_pose.to_tank([sim.fluid.x[k], sim.fluid.y[k]]);
            let [x, y] = start_pose.to_earth(tank);
            sim.fluid.x[k] = x;
            sim.fluid.y[k] = y;
        }
        sim
    }

    /// Gap δ (m) between the boundary particles and the liquid's edge at rest: the wall standoff
    /// of the outer particles less half a spacing (README, "The wall gap").
    pub fn wall_gap(case: &Case) -> Real {
        Self::wall_standoff(case) - 0.5 * case.sph.particle_spacing
    }

    /// How far outside the tank's walls the boundary particles sit (m): the wall gap with the
    /// offset placement, zero on the walls (the paper's).
    pub fn boundary_offset(case: &Case) -> Real {
        match case.sph.boundary_placement {
            BoundaryPlacement::Offset => Self::wall_gap(case).max(0.0),
            BoundaryPlacement::OnWall => 0.0,
        }
    }

    /// Distance (m) from the tank's walls to the centres of the liquid's outer particles at rest.
    fn fluid_inset(case: &Case) -> Real {
        Self::wall_standoff(case) - Self::boundary_offset(case)
    }

    /// The rectangle the boundary particles line: the tank grown by the boundary offset.
    pub fn boundary_tank(case: &Case) -> TankShape {
        let offset = Self::boundary_offset(case);
        TankShape {
            breadth: case.tank.breadth + 2.0 * offset,
            height: case.tank.height + 2.0 * offset,
            bottom_above_axis: case.tank.bottom_above_axis - offset,
        }
    }

    /// Distance (m) from a wall at which the repulsion of eq. (9) carries the hydrostatic load of
    /// the bottom row, f/h·F_b(u) = g·depth/dp: the lattice starts there so that settling is short.
    pub fn wall_standoff(case: &Case) -> Real {
        Self::standoff_under(case, case.liquid.depth)
    }

    /// Distance (m) from a wall at which the repulsion balances the hydrostatic pressure at
    /// `depth` below the surface on a particle of spacing dp: f/h·F_b(u) = g·depth/dp, u = r⊥/h.
    fn standoff_under(case: &Case, depth: Real) -> Real {
        let h = case.smoothing_length();
        let f = case.sph.boundary_force_coefficient * case.sph.sound_speed.powi(2);
        let needed = GRAVITY * depth / case.sph.particle_spacing * h / f;
        // Invert the decreasing profile on [2/3, 2] by bisection; the plateau caps it at u = 2/3.
        let (mut low, mut high) = (2.0 / 3.0, 2.0);
        for _ in 0..60 {
            let mid = 0.5 * (low + high);
            if crate::kernel::boundary_profile(mid) > needed {
                low = mid;
            } else {
                high = mid;
            }
        }
        0.5 * (low + high) * h
    }

    /// A lattice of whole columns and rows of about the nominal spacing dp, its outer particles at
    /// the wall standoff, stretched so that it keeps the liquid's area B·depth (each particle
    /// carries ρ0·B·depth/N); densities are hydrostatic below the lattice's own free surface.
    fn initial_lattice(case: &Case, eos: &Tait) -> FluidParticles {
        if let Some(regions) = &case.liquid.regions {
            return Self::region_lattice(case, eos, regions);
        }
        if case.motion.heel_deg != 0.0 {
            return Self::level_lattice_in_heeled_tank(case, eos);
        }
        let dp = case.sph.particle_spacing;
        let (breadth, depth) = (case.tank.breadth, case.liquid.depth);
        let columns = (breadth / dp).round().max(2.0) as usize;
        let rows = (depth / dp).round().max(2.0) as usize;
        let standoff = Self::fluid_inset(case).min(0.25 * breadth);
        let dx = (breadth - 2.0 * standoff) / (columns - 1) as Real;
        let dy = breadth * depth / ((columns * rows) as Real * dx);
        let rho0 = case.liquid.density;
        let mass = rho0 * breadth * depth / (columns * rows) as Real;
        let surface = standoff + (rows as Real - 0.5) * dy;
        let mut fluid = FluidParticles::default();
        for row in 0..rows {
            let height = standoff + row as Real * dy;
            let pressure = rho0 * GRAVITY * (surface - height);
            let density = eos.density(pressure);
            for column in 0..columns {
                let x = -0.5 * breadth + standoff + column as Real * dx;
                let y = case.tank.bottom_above_axis + height;
                fluid.push([x, y], density, pressure, mass);
            }
        }
        fluid
    }

    /// The liquid as a union of rectangles (from the tank's inner bottom-left corner): each a
    /// lattice of whole columns and rows of about dp, its sides on a wall kept at the wall
    /// standoff and its free sides half a spacing in, each particle carrying ρ0·area/N of its
    /// rectangle; points already inside an earlier rectangle are skipped. Densities are
    /// hydrostatic below the rectangle's top.
    fn region_lattice(case: &Case, eos: &Tait, regions: &[[Real; 4]]) -> FluidParticles {
        let dp = case.sph.particle_spacing;
        let standoff = Self::fluid_inset(case);
        let (breadth, height) = (case.tank.breadth, case.tank.height);
        let rho0 = case.liquid.density;
        let mut fluid = FluidParticles::default();
        let contains =
            |r: &[Real; 4], x: Real, y: Real| x >= r[0] && x <= r[2] && y >= r[1] && y <= r[3];
        for (k, r) in regions.iter().enumerate() {
            let [x0, y0, x1, y1] = *r;
            let columns = ((x1 - x0) / dp).round().max(2.0) as usize;
            let rows = ((y1 - y0) / dp).round().max(2.0) as usize;
            let on_wall = |value: Real, wall: Real| (value - wall).abs() < 1e-12;
            // Centres of the outer particles: at the standoff from a wall, half a cell from a
            // free side.
            let inset = |at_wall: bool, cell: Real| if at_wall { standoff } else { 0.5 * cell };
            let (cell_x, cell_y) = ((x1 - x0) / columns as Real, (y1 - y0) / rows as Real);
            let left = x0 + inset(on_wall(x0, 0.0), cell_x);
            let right = x1 - inset(on_wall(x1, breadth), cell_x);
            let bottom = y0 + inset(on_wall(y0, 0.0), cell_y);
            let top = y1 - inset(on_wall(y1, height), cell_y);
            let dx = (right - left) / (columns - 1) as Real;
            let dy = (top - bottom) / (rows - 1) as Real;
            let mass = rho0 * (x1 - x0) * (y1 - y0) / (columns * rows) as Real;
            let surface = top + 0.5 * dy;
            for row in 0..rows {
                let y = bottom + row as Real * dy;
                for column in 0..columns {
                    let x = left + column as Real * dx;
                    if regions[..k].iter().any(|earlier| contains(earlier, x, y)) {
                        continue;
                    }
                    let pressure = rho0 * GRAVITY * (surface - y);
                    let tank_point = [x - 0.5 * breadth, case.tank.bottom_above_axis + y];
                    fluid.push(tank_point, eos.density(pressure), pressure, mass);
                }
            }
        }
        fluid
    }

    /// For a heeled tank: an earth-frame square lattice of spacing dp, kept at the wall standoff
    /// inside the tank, below the level whose particle count best matches the liquid area
    /// B·depth. Each particle has volume dp², so the liquid's area is N·dp² (within a row of B·depth).
    fn level_lattice_in_heeled_tank(case: &Case, eos: &Tait) -> FluidParticles {
        let dp = case.sph.particle_spacing;
        let standoff = Self::fluid_inset(case);
        let pose = Pose::tilted(case.motion.heel_deg.to_radians());
        let rotation = pose.rotation();
        let tank = case.tank_shape();
        let inside = |p: [Real; 2]| {
            let [x, y] = rotation.to_tank(p);
            x.abs() <= 0.5 * tank.breadth - standoff
                && y >= tank.bottom_above_axis + standoff
                && y <= tank.bottom_above_axis + tank.height - standoff
        };
        let corners = tank.corners_in(&pose);
        let (x_min, x_max) = corners
            .iter()
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), c| {
                (a.min(c[0]), b.max(c[0]))
            });
        let y_min = corners.iter().map(|c| c[1]).fold(Real::INFINITY, Real::min);
        // Lattice rows from the lowest corner up; take rows until the count reaches the area.
        let target = (case.tank.breadth * case.liquid.depth / (dp * dp)).round() as usize;
        let mut points: Vec<[Real; 2]> = Vec::new();
        let mut row = 0;
        while points.len() < target {
            let y = y_min + (row as Real + 0.5) * dp;
            let mut x = x_min + 0.5 * dp;
            let mut row_points = Vec::new();
            while x <= x_max {
                if inside([x, y]) {
                    row_points.push([x, y]);
                }
                x += dp;
            }
            // Stop before a row that overshoots the area by more than it undershoots.
            if points.len() + row_points.len() > target
                && points.len() + row_points.len() - target > target - points.len()
                && !points.is_empty()
            {
                break;
            }
            points.extend(row_points);
            row += 1;
            if row > 1_000_000 {
                break;
            }
        }
        let surface = points
            .iter()
            .map(|p| p[1])
            .fold(Real::NEG_INFINITY, Real::max)
            + 0.5 * dp;
        let rho0 = case.liquid.density;
        let mut fluid = FluidParticles::default();
        for p in points {
            let pressure = rho0 * GRAVITY * (surface - p[1]);
            fluid.push(p, eos.density(pressure), pressure, rho0 * dp * dp);
        }
        fluid
    }

    /// Current time (s).
    pub fn time(&self) -> Real {
        self.time
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time at which the motion starts (0); before it the tank is still and velocities damped.
    pub fn settling_start(&self) -> Real {
        -self.settling_time
    }

    /// The prescribed motion.
    pub fn motion(&self) -> &TankMotion {
        &self.motion
    }

    /// The tank shape.
    pub fn tank(&self) -> &TankShape {
        &self.tank
    }

    /// Smoothing length h (m).
    pub fn smoothing_length(&self) -> Real {
        self.physics.kernel.smoothing_length()
    }

    /// Tank pose at time `t` (upright during settling).
    pub fn pose_at(&self, t: Real) -> Pose {
        self.motion.pose(t)
    }

    /// Ends settling now: the clock jumps to t = 0, where the motion starts (benchmarks).
    pub fn skip_to_motion(&mut self) {
        if self.time < 0.0 {
            self.time = 0.0;
            self.rates_current = false;
        }
    }

    /// Replaces the motion (e.g. to hold the tank at a fixed tilt or stop it).
    pub fn set_motion(&mut self, motion: TankMotion) {
        self.motion = motion;
        self.rates_current = false;
    }

    /// Advances one step of at most `max_dt` seconds; reports the state at the step's start.
    pub fn step(&mut self, max_dt: Real) -> Result<StepReport, SimulationError> {
        match self.integrator {
            Integrator::Leapfrog => self.step_leapfrog(max_dt),
            Integrator::PredictorCorrector => self.step_predictor_corrector(max_dt),
        }
    }

    /// The step allowed at the current state by the three criteria, or the collapse error.
    fn time_step(&self, nearest_wall: Real) -> Result<TimeStepLimits, SimulationError> {
        let limits = TimeStepLimits {
            gravity: self.gravity_step,
            viscous: self.viscous_step,
            boundary: self.boundary_step_factor * nearest_wall,
        };
        if limits.step() < MIN_STEP_FRACTION * self.viscous_step {
            let closest = (0..self.rates.len())
                .min_by(|&a, &b| {
                    self.rates[a]
                        .nearest_wall
                        .total_cmp(&self.rates[b].nearest_wall)
                })
                .unwrap_or(0);
            return Err(SimulationError::TimeStepCollapsed {
                time: self.time,
                particle: self.fluid.id.get(closest).copied().unwrap_or(0),
                dt: limits.step(),
                distance: nearest_wall,
            });
        }
        Ok(limits)
    }

    /// Kick-drift-kick leap-frog (velocity Verlet) with the density drifted alongside the
    /// positions: v^{n+1/2} = v^n + Δt/2 a^n; x^{n+1} = x^n + Δt v^{n+1/2};
    /// ρ^{n+1} = ρ^n + Δt/2 [D(x^n) + D(x^{n+1})] with both continuity rates D (eq. 4) taken
    /// with v^{n+1/2}; v^{n+1} = v^{n+1/2} + Δt/2 a^{n+1}. Velocity and density are staggered
    /// as in the symplectic leap-frog of the linear acoustic system, so the scheme is stable up to
    /// c k Δt = 2, where the predictor-corrector grows for every Δt (README, "Departures").
    /// One momentum pass per step; the artificial viscosity (eq. 6) sees v^{n+1} predicted with a^n.
    fn step_leapfrog(&mut self, max_dt: Real) -> Result<StepReport, SimulationError> {
        let t = self.time;
        let pose = self.motion.pose(t);
        if !self.rates_current {
            self.evaluate(&pose, true);
            self.rates_current = true;
        }
        let (loads, limits) = (self.last_loads, self.time_step(self.last_nearest_wall)?);
        let dt = limits.step().min(max_dt);
        let half = 0.5 * dt;
        // Kick with a^n.
        kick(&mut self.fluid, &self.rates, half, 1.0);
        // First half of the density drift: continuity at x^n with v^{n+1/2}; then the drift.
        if !self.gradients_current {
            self.geometry_pass();
        }
        self.cached_density_rates();
        {
            let f = &mut self.fluid;
            (&mut f.x, &mut f.y, &mut f.density, (&f.vx, &f.vy))
                .into_par_iter()
                .zip(self.rates.par_iter())
                .with_min_len(SERIAL_LOOP)
                .for_each(|((x, y, density, (vx, vy)), r)| {
                    *density += half * r.density_rate;
                    *x += dt * vx;
                    *y += dt * vy;
                });
        }
        self.gradients_current = false;
        let end_pose = self.advance_clock(t, dt);
        self.update_lists(true);
        // Second half of the density drift at x^{n+1}, then the forces there; the viscosity
        // sees v^{n+1} predicted with a^n.
        self.geometry_pass();
        {
            let f = &mut self.fluid;
            (
                &mut f.density,
                &mut self.start_vx,
                &mut self.start_vy,
                (&f.vx, &f.vy),
            )
                .into_par_iter()
                .zip(self.rates.par_iter())
                .with_min_len(SERIAL_LOOP)
                .for_each(|((density, px, py, (vx, vy)), r)| {
                    *density += half * r.density_rate;
                    *px = vx + half * r.ax;
                    *py = vy + half * r.ay;
                });
        }
        self.force_pass(&end_pose, true);
        // Kick with a^{n+1}, and the settling's velocity relaxation.
        let factor = self.settling_factor(t, dt);
        kick(&mut self.fluid, &self.rates, half, factor);
        self.check(&end_pose)?;
        Ok(StepReport {
            time: t,
            pose,
            loads,
            dt,
            limits,
        })
    }

    /// The conventions' predictor-corrector: predict v, ρ and r to the half step with the rates
    /// at t_n, evaluate the rates there, correct, and extrapolate to t_n + Δt.
    fn step_predictor_corrector(&mut self, max_dt: Real) -> Result<StepReport, SimulationError> {
        let t = self.time;
        let pose = self.motion.pose(t);
        self.evaluate(&pose, true);
        let (loads, limits) = (self.last_loads, self.time_step(self.last_nearest_wall)?);
        let dt = limits.step().min(max_dt);
        let half = 0.5 * dt;
        let n = self.fluid.len();
        self.start_x.copy_from_slice(&self.fluid.x);
        self.start_y.copy_from_slice(&self.fluid.y);
        self.start_vx.copy_from_slice(&self.fluid.vx);
        self.start_vy.copy_from_slice(&self.fluid.vy);
        self.start_density.copy_from_slice(&self.fluid.density);
        // Predictor: rates at t_n carry the state to t_n + dt/2.
        for k in 0..n {
            let r = &self.rates[k];
            self.fluid.x[k] = self.start_x[k] + half * self.start_vx[k];
            self.fluid.y[k] = self.start_y[k] + half * self.start_vy[k];
            self.fluid.vx[k] = self.start_vx[k] + half * r.ax;
            self.fluid.vy[k] = self.start_vy[k] + half * r.ay;
            self.fluid.density[k] = self.start_density[k] + half * r.density_rate;
        }
        self.gradients_current = false;
        let pose_half = self.motion.pose(t + half);
        self.evaluate(&pose_half, false);
        // Corrector at the half step with its own rates, then x^{n+1} = 2 x^{n+1/2} − x^n.
        for k in 0..n {
            let r = &self.rates[k];
            let vx_half = self.start_vx[k] + half * r.ax;
            let vy_half = self.start_vy[k] + half * r.ay;
            self.fluid.x[k] = self.start_x[k] + dt * vx_half;
            self.fluid.y[k] = self.start_y[k] + dt * vy_half;
            self.fluid.vx[k] = self.start_vx[k] + dt * r.ax;
            self.fluid.vy[k] = self.start_vy[k] + dt * r.ay;
            self.fluid.density[k] = self.start_density[k] + dt * r.density_rate;
        }
        self.gradients_current = false;
        self.rates_current = false;
        self.relax_if_settling(t, dt);
        // The walls where the state is (for wall pressures read between steps).
        let end_pose = self.advance_clock(t, dt);
        self.check(&end_pose)?;
        Ok(StepReport {
            time: t,
            pose,
            loads,
            dt,
            limits,
        })
    }

    /// Moves the clock from `t` to `t + dt` (one step more) and the walls to the pose there,
    /// which it returns.
    fn advance_clock(&mut self, t: Real, dt: Real) -> Pose {
        self.time = t + dt;
        self.steps += 1;
        let pose = self.motion.pose(self.time);
        self.boundary.place(&pose);
        pose
    }

    /// The factor on the velocities after a step from `t` of `dt`: during settling (t < 0) they
    /// are relaxed at a rate held, then decaying linearly to zero at t = 0; 1 afterwards.
    fn settling_factor(&self, t: Real, dt: Real) -> Real {
        if t >= 0.0 {
            return 1.0;
        }
        let remaining = -(t + 0.5 * dt) / self.settling_time.max(dt);
        let rate = self.settling_damping_rate * (remaining / (1.0 - SETTLING_HOLD)).min(1.0);
        1.0 / (1.0 + dt * rate.max(0.0))
    }

    /// Settling (t < 0): relax velocities by `settling_factor`.
    fn relax_if_settling(&mut self, t: Real, dt: Real) {
        let factor = self.settling_factor(t, dt);
        if factor == 1.0 {
            return;
        }
        for k in 0..self.fluid.len() {
            self.fluid.vx[k] *= factor;
            self.fluid.vy[k] *= factor;
        }
    }

    /// Loads on the tank in the current state, without stepping (e.g. the last sample of a run).
    pub fn current_loads(&mut self) -> (Pose, Loads) {
        let pose = self.motion.pose(self.time);
        if !self.rates_current {
            self.evaluate(&pose, false);
            // The predictor-corrector recomputes its rates at every step start anyway.
            self.rates_current = self.integrator == Integrator::Leapfrog;
        }
        (pose, self.last_loads)
    }

    /// Force of the liquid on each boundary particle (N/m, earth frame) in the current state,
    /// the reactions of eqs. (9)-(11) that eq. (12) sums: wall loads resolved along the walls.
    pub fn wall_forces(&mut self) -> Vec<[Real; 2]> {
        let pose = self.motion.pose(self.time);
        self.boundary.place(&pose);
        self.update_lists(false);
        let mut forces = vec![[0.0; 2]; self.boundary.len()];
        let b = &self.boundary;
        self.for_each_wall_reaction(|a, force| {
            // The reaction: the liquid pushes the wall along −n.
            forces[a][0] -= force * b.nx[a];
            forces[a][1] -= force * b.ny[a];
        });
        forces
    }

    /// Calls `visit(a, F)` for every fluid-wall pair in range, in a fixed order: F (N/m) is the
    /// magnitude of the liquid's push on boundary particle a along −n, m_i times the repulsion
    /// of eqs. (9)-(11), with the current lists and wall placement.
    fn for_each_wall_reaction(&self, mut visit: impl FnMut(usize, Real)) {
        let (f, b) = (&self.fluid, &self.boundary);
        for i in 0..f.len() {
            for &a in self.wall_neighbors.of(i) {
                let a = a as usize;
                if let Some((acceleration, _)) = self.physics.wall.repulsion(b, a, f.x[i], f.y[i]) {
                    visit(a, f.mass[i] * acceleration);
                }
            }
        }
    }

    /// The pressure the wall feels (Pa) at `tank_point`, when that point lies on a wall (within
    /// dp/2 of it): the normal force of the liquid on the wall's boundary particles per unit
    /// length (the reactions of eqs. 9-11, those eq. 12 sums), Shepard-averaged along the wall
    /// with the kernel's weights over ±2h. None off the walls, or with no boundary particle near.
    pub fn wall_pressure(&self, tank_point: [Real; 2]) -> Option<Real> {
        let tank = &self.tank;
        let [x, y] = tank_point;
        let (left, right) = (-0.5 * tank.breadth, 0.5 * tank.breadth);
        let (bottom, top) = (tank.bottom_above_axis, tank.bottom_above_axis + tank.height);
        // (distance to the wall, inward normal, coordinate along the wall)
        let top_distance = if self.open_top {
            Real::INFINITY
        } else {
            top - y
        };
        let walls = [
            (x - left, [1.0, 0.0], y),
            (right - x, [-1.0, 0.0], y),
            (y - bottom, [0.0, 1.0], x),
            (top_distance, [0.0, -1.0], x),
        ];
        let (distance, normal, along) = walls
            .into_iter()
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))?;
        if distance.abs() > 0.5 * self.particle_spacing {
            return None;
        }
        let kernel = &self.physics.kernel;
        let b = &self.boundary;
        let weight = |a: usize| -> Real {
            if b.tank_nx[a] != normal[0] || b.tank_ny[a] != normal[1] {
                return 0.0;
            }
            let position = if normal[0] == 0.0 {
                b.tank_x[a]
            } else {
                b.tank_y[a]
            };
            kernel.value((position - along).abs())
        };
        let total_weight: Real = (0..b.len()).map(weight).sum();
        if total_weight == 0.0 {
            return None;
        }
        let mut weighted = 0.0;
        self.for_each_wall_reaction(|a, force| weighted += weight(a) * force / b.spacing[a]);
        Some(weighted / total_weight)
    }

    /// Calls `visit(k)` for every fluid particle k that may lie within 2h of the earth point
    /// `point` (a superset, in a fixed order), for interpolation at arbitrary points.
    pub fn for_each_fluid_near(&self, point: [Real; 2], visit: impl FnMut(usize)) {
        if self.list_reference.is_none() {
            return;
        }
        // The cells were built at the last list rebuild: since then particles moved less than
        // half the skin, and the cells are 2h + skin wide.
        self.fluid_cells
            .for_each_candidate(point[0], point[1], visit);
    }

    /// Neighbour-list rebuilds so far and the fluid pairs in the current list (each pair counted
    /// from both sides), for the benchmark's record of where the time goes.
    pub fn neighbor_statistics(&self) -> (u64, usize) {
        (self.list_rebuilds, self.fluid_neighbors.pair_count())
    }

    /// The kernel.
    pub fn kernel(&self) -> &CubicSpline {
        &self.physics.kernel
    }

    /// Rebuilds the fluid-wall pair list at the current positions.
    fn build_wall_list(&mut self) {
        self.boundary_cells
            .build(&self.boundary.x, &self.boundary.y);
        self.wall_neighbors.build(
            &self.fluid.x,
            &self.fluid.y,
            &self.boundary_cells,
            &self.boundary.x,
            &self.boundary.y,
            self.boundary_cells.cell_size(),
            false,
        );
    }

    /// Rebuilds the neighbour lists if a pair may have come within range since they were built
    /// (fluid pairs: twice the largest fluid displacement; wall pairs: fluid plus wall
    /// displacement, compared with the skin). With `allow_permute`, a rebuild also puts the
    /// particles in cell order for locality.
    fn update_lists(&mut self, allow_permute: bool) {
        if let Some(reference) = &self.list_reference {
            let [fluid_first, fluid_second] = largest_displacements(
                &self.fluid.x,
                &self.fluid.y,
                &reference.fluid_x,
                &reference.fluid_y,
            );
            if fluid_first + fluid_second < self.skin {
                let [wall_moved, _] = largest_displacements(
                    &self.boundary.x,
                    &self.boundary.y,
                    &reference.boundary_x,
                    &reference.boundary_y,
                );
                let [fluid_moved, _] = largest_displacements(
                    &self.fluid.x,
                    &self.fluid.y,
                    &reference.wall_fluid_x,
                    &reference.wall_fluid_y,
                );
                if fluid_moved + wall_moved >= self.skin {
                    // The fluid pairs and their gradients stay as they are.
                    self.build_wall_list();
                    self.remember_wall_list_positions();
                }
                return;
            }
        }
        self.gradients_current = false;
        self.list_rebuilds += 1;
        self.fluid_cells.build(&self.fluid.x, &self.fluid.y);
        if allow_permute {
            let order = self.fluid_cells.sorted_order();
            self.fluid.permute(order, &mut self.scratch);
            // The leap-frog still needs a^n after the drift (for the viscosity's velocities).
            self.rates_scratch.clear();
            self.rates_scratch
                .extend(order.iter().map(|&k| self.rates[k]));
            std::mem::swap(&mut self.rates, &mut self.rates_scratch);
            self.fluid_cells.mark_permuted();
        }
        let (x, y) = (&self.fluid.x, &self.fluid.y);
        self.fluid_neighbors.build(
            x,
            y,
            &self.fluid_cells,
            x,
            y,
            self.fluid_cells.cell_size(),
            true,
        );
        self.build_wall_list();
        let reference = self.list_reference.get_or_insert_with(Default::default);
        reference.fluid_x.clear();
        reference.fluid_x.extend_from_slice(&self.fluid.x);
        reference.fluid_y.clear();
        reference.fluid_y.extend_from_slice(&self.fluid.y);
        self.remember_wall_list_positions();
    }

    /// Records the fluid and wall positions the wall list was built at.
    fn remember_wall_list_positions(&mut self) {
        let reference = self.list_reference.get_or_insert_with(Default::default);
        for (target, source) in [
            (&mut reference.wall_fluid_x, &self.fluid.x),
            (&mut reference.wall_fluid_y, &self.fluid.y),
            (&mut reference.boundary_x, &self.boundary.x),
            (&mut reference.boundary_y, &self.boundary.y),
        ] {
            target.clear();
            target.extend_from_slice(source);
        }
    }

    /// Places the walls for `pose`, updates the neighbour lists, and computes every particle's
    /// rates at the current state, with `last_loads` and `last_nearest_wall`.
    fn evaluate(&mut self, pose: &Pose, allow_permute: bool) {
        self.boundary.place(pose);
        self.update_lists(allow_permute);
        self.geometry_pass();
        self.force_pass(pose, false)
    }

    /// Kernel gradients of every listed pair at the current positions, and the continuity rates
    /// (eq. 4) with the current velocities.
    fn geometry_pass(&mut self) {
        let pairs = self.fluid_neighbors.pair_count();
        self.kernel_gradients.resize(pairs, 0.0);
        self.pairs_in_range.resize(pairs, 0);
        let fluid = &self.fluid;
        let neighbors = &self.fluid_neighbors;
        let kernel = &self.physics.gradients;
        for_blocks(
            neighbors.offsets(),
            0,
            &mut self.kernel_gradients,
            &mut self.pairs_in_range,
            &mut self.rates,
            &|i, gradients, in_range, rates| {
                (rates.density_rate, rates.pairs_in_range) =
                    pair_geometry(i, kernel, fluid, neighbors.of(i), gradients, in_range);
            },
        );
        self.gradients_current = true;
    }

    /// Continuity rates (eq. 4) with the current velocities and the stored kernel gradients.
    fn cached_density_rates(&mut self) {
        let fluid = &self.fluid;
        let gradients = &self.kernel_gradients;
        let in_range = &self.pairs_in_range;
        let offsets = self.fluid_neighbors.offsets();
        self.rates
            .par_iter_mut()
            .with_min_len(BLOCK)
            .enumerate()
            .for_each(|(i, out)| {
                let pairs = offsets[i]..offsets[i] + out.pairs_in_range;
                out.density_rate =
                    cached_density_rate(i, fluid, &in_range[pairs.clone()], &gradients[pairs]);
            });
    }

    /// Pressures from the densities (eq. 8), then the accelerations (eqs. 5-7, 9-11) and wall
    /// reactions with the stored kernel gradients, into `rates`, `last_loads` (moment about the
    /// axis of `pose`) and `last_nearest_wall`.
    /// With `predicted_velocities`, the viscosity uses `start_vx`, `start_vy` instead of the
    /// particles' velocities.
    fn force_pass(&mut self, pose: &Pose, predicted_velocities: bool) {
        debug_assert!(self.gradients_current);
        let eos = self.physics.eos;
        (
            &mut self.fluid.pressure,
            &mut self.pressure_term,
            &self.fluid.density,
        )
            .into_par_iter()
            .with_min_len(SERIAL_LOOP)
            .for_each(|(p, term, rho)| {
                *p = eos.pressure(*rho);
                *term = *p / (rho * rho);
            });
        let fluid = &self.fluid;
        let boundary = &self.boundary;
        let fluid_neighbors = &self.fluid_neighbors;
        let wall_neighbors = &self.wall_neighbors;
        let physics = &self.physics;
        let pressure_term = &self.pressure_term;
        let gradients = &self.kernel_gradients;
        let in_range = &self.pairs_in_range;
        let offsets = fluid_neighbors.offsets();
        let velocities = if predicted_velocities {
            [&self.start_vx[..], &self.start_vy[..]]
        } else {
            [&fluid.vx[..], &fluid.vy[..]]
        };
        self.rates
            .par_iter_mut()
            .with_min_len(BLOCK)
            .enumerate()
            .for_each(|(i, out)| {
                let pairs = offsets[i]..offsets[i] + out.pairs_in_range;
                particle_forces(
                    i,
                    physics,
                    fluid,
                    velocities,
                    pressure_term,
                    &in_range[pairs.clone()],
                    &gradients[pairs],
                    boundary,
                    wall_neighbors.of(i),
                    out,
                )
            });
        self.last_loads = Loads::total(self.rates.iter().map(|r| r.reaction), pose.offset);
        self.last_nearest_wall = self
            .rates
            .iter()
            .map(|r| r.nearest_wall)
            .fold(Real::INFINITY, Real::min);
    }

    fn check(&self, pose: &Pose) -> Result<(), SimulationError> {
        // A particle has crossed a wall when it is beyond the boundary particles' line.
        let walls = &self.boundary_tank;
        let [x_min, y_min] = [-0.5 * walls.breadth, walls.bottom_above_axis];
        let [x_max, y_max] = [x_min + walls.breadth, y_min + walls.height];
        let f = &self.fluid;
        let rotation = pose.rotation();
        let failure = |k: usize| -> Option<SimulationError> {
            let fields = [
                ("density", f.density[k]),
                ("x velocity", f.vx[k]),
                ("y velocity", f.vy[k]),
                ("x position", f.x[k]),
                ("y position", f.y[k]),
            ];
            if let Some((quantity, value)) = fields.into_iter().find(|(_, v)| !v.is_finite()) {
                return Some(SimulationError::NonFinite {
                    time: self.time,
                    particle: f.id[k],
                    quantity,
                    value,
                });
            }
            let [x, y] = rotation.to_tank([f.x[k], f.y[k]]);
            if x < x_min || x > x_max || y < y_min || (y > y_max && !self.open_top) {
                return Some(SimulationError::ParticleLeftTank {
                    time: self.time,
                    particle: f.id[k],
                    x,
                    y,
                    x_min,
                    x_max,
                    y_min,
                    y_max,
                });
            }
            None
        };
        // The first failing particle in storage order, whatever the thread count.
        match (0..f.len())
            .into_par_iter()
            .with_min_len(SERIAL_LOOP)
            .find_map_first(failure)
        {
            Some(error) => Err(error),
            None => Ok(()),
        }
    }
}

/// Particles per parallel chunk of the per-particle update loops: below this they run on one
/// thread (at the paper's resolution the scheduling would cost more than the loop).
const SERIAL_LOOP: usize = 8192;

/// v ← (v + Δt/2 · a)·factor for every particle (factor < 1 relaxes velocities in settling).
fn kick(fluid: &mut FluidParticles, rates: &[Rates], half: Real, factor: Real) {
    (&mut fluid.vx, &mut fluid.vy)
        .into_par_iter()
        .zip(rates.par_iter())
        .with_min_len(SERIAL_LOOP)
        .for_each(|((vx, vy), r)| {
            *vx = (*vx + half * r.ax) * factor;
            *vy = (*vy + half * r.ay) * factor;
        });
}

/// Particles per parallel work item: large enough to amortise the scheduling.
const BLOCK: usize = 256;

/// Runs `work(i, gradient slots of i, in-range slots of i, rates of i)` for every particle of the
/// block starting at `first`, splitting the pair arrays along the list offsets so that threads
/// write disjoint parts without locks or allocation.
fn for_blocks<F>(
    offsets: &[usize],
    first: usize,
    gradients: &mut [Real],
    in_range: &mut [u32],
    rates: &mut [Rates],
    work: &F,
) where
    F: Fn(usize, &mut [Real], &mut [u32], &mut Rates) + Sync,
{
    let count = rates.len();
    if count <= BLOCK {
        let base = offsets[first];
        for (k, rate) in rates.iter_mut().enumerate() {
            let i = first + k;
            let slots = offsets[i] - base..offsets[i + 1] - base;
            work(i, &mut gradients[slots.clone()], &mut in_range[slots], rate);
        }
        return;
    }
    let middle = count / 2;
    let split = offsets[first + middle] - offsets[first];
    let (rates_low, rates_high) = rates.split_at_mut(middle);
    let (low, high) = gradients.split_at_mut(split);
    let (in_range_low, in_range_high) = in_range.split_at_mut(split);
    rayon::join(
        || for_blocks(offsets, first, low, in_range_low, rates_low, work),
        || {
            for_blocks(
                offsets,
                first + middle,
                high,
                in_range_high,
                rates_high,
                work,
            )
        },
    );
}

/// Packs the neighbours of particle i within 2h, with (dW/dr)/r of each, at the front of its
/// slots, and returns its continuity rate (eq. 4) with the current velocities and their number.
#[inline]
fn pair_geometry(
    i: usize,
    kernel: &GradientTable,
    fluid: &FluidParticles,
    neighbors: &[u32],
    gradients: &mut [Real],
    in_range: &mut [u32],
) -> (Real, usize) {
    let (xi, yi) = (fluid.x[i], fluid.y[i]);
    let (vxi, vyi) = (fluid.vx[i], fluid.vy[i]);
    let mut density_rate = 0.0;
    let mut count = 0;
    for &j in neighbors {
        let index = j as usize;
        let dx = xi - fluid.x[index];
        let dy = yi - fluid.y[index];
        // No range test: the kernel derivative is zero beyond 2h, so the skin's pairs add exact
        // zeros here, and the branch-free packing below drops them (the test is unpredictable).
        let grad = kernel.at(dx * dx + dy * dy);
        let v_dot_r = (vxi - fluid.vx[index]) * dx + (vyi - fluid.vy[index]) * dy;
        density_rate += fluid.mass[index] * v_dot_r * grad;
        gradients[count] = grad;
        in_range[count] = j;
        count += (grad != 0.0) as usize;
    }
    (density_rate, count)
}

/// Continuity rate of particle i (eq. 4) with the current velocities and its pairs' stored
/// kernel gradients (positions unchanged since they were computed).
#[inline]
fn cached_density_rate(
    i: usize,
    fluid: &FluidParticles,
    neighbors: &[u32],
    gradients: &[Real],
) -> Real {
    let (xi, yi) = (fluid.x[i], fluid.y[i]);
    let (vxi, vyi) = (fluid.vx[i], fluid.vy[i]);
    let mut density_rate = 0.0;
    for (&grad, &j) in gradients.iter().zip(neighbors) {
        let j = j as usize;
        let v_dot_r =
            (vxi - fluid.vx[j]) * (xi - fluid.x[j]) + (vyi - fluid.vy[j]) * (yi - fluid.y[j]);
        density_rate += fluid.mass[j] * v_dot_r * grad;
    }
    density_rate
}

/// Accelerations of fluid particle i: momentum with artificial viscosity and gravity
/// (eqs. 5-7) and the boundary repulsion (eqs. 9-11) with its reaction for the loads (eq. 12).
/// Each particle writes only its own result, so threads need no locks and sums keep their order.
#[allow(clippy::too_many_arguments)]
#[inline]
fn particle_forces(
    i: usize,
    physics: &Physics,
    fluid: &FluidParticles,
    [vx, vy]: [&[Real]; 2],
    pressure_term: &[Real],
    fluid_neighbors: &[u32],
    gradients: &[Real],
    boundary: &BoundaryParticles,
    wall_neighbors: &[u32],
    out: &mut Rates,
) {
    let (xi, yi) = (fluid.x[i], fluid.y[i]);
    let (vxi, vyi) = (vx[i], vy[i]);
    let rho_i = fluid.density[i];
    let pressure_term_i = pressure_term[i];
    let (mut ax, mut ay) = (0.0, -GRAVITY);
    for (&grad, &j) in gradients.iter().zip(fluid_neighbors) {
        let j = j as usize;
        let dx = xi - fluid.x[j];
        let dy = yi - fluid.y[j];
        let r2 = dx * dx + dy * dy;
        let v_dot_r = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy;
        let pi_ij = physics
            .viscosity
            .pi(v_dot_r, r2, 0.5 * (rho_i + fluid.density[j]));
        let coefficient = fluid.mass[j] * (pressure_term_i + pressure_term[j] + pi_ij) * grad;
        ax -= coefficient * dx;
        ay -= coefficient * dy;
    }
    let m_i = fluid.mass[i];
    let mut reaction = BoundaryReaction::default();
    let mut nearest_wall = Real::INFINITY;
    for &a in wall_neighbors {
        let a = a as usize;
        let Some((acceleration, normal)) = physics.wall.repulsion(boundary, a, xi, yi) else {
            continue;
        };
        let (nx, ny) = (boundary.nx[a], boundary.ny[a]);
        ax += acceleration * nx;
        ay += acceleration * ny;
        let (fx, fy) = (m_i * acceleration * nx, m_i * acceleration * ny);
        reaction.force_x += fx;
        reaction.force_y += fy;
        reaction.moment += boundary.x[a] * fy - boundary.y[a] * fx;
        nearest_wall = nearest_wall.min(normal.max(0.0));
    }
    out.ax = ax;
    out.ay = ay;
    out.reaction = reaction;
    out.nearest_wall = nearest_wall;
}
