//! Set-up of a simulation from a case: the fluid lattice, the walls and their placement (the
//! wall standoff and offset), apart from the stepping.

use super::{Clock, Constants, Simulation, SKIN};
use crate::case::{self, BoundaryPlacement, Case, WallKind};
use crate::geometry::TankShape;
use crate::integrators::{Leapfrog, PredictorCorrector, Scheme};
use crate::motion::{Pose, TankMotion};
use crate::pairs::PairCache;
use crate::sph::diffusion::DensityDiffusion;
use crate::sph::eos::Tait;
use crate::sph::kernel::Kernel;
use crate::sph::particles::FluidParticles;
use crate::sph::rates::FluidPhysics;
use crate::sph::shifting::ParticleShifting;
use crate::sph::time_step::TimeStepLimits;
use crate::sph::viscosity::ArtificialViscosity;
use crate::walls::adami2012::DummyWalls;
use crate::walls::repulsive::{profile_distance, RepulsiveWalls};
use crate::walls::{TankInstant, WallModel, WallSetup, Walls};
use crate::{Real, GRAVITY};

/// Velocity relaxation rate during settling, in units of √(g/dp), the frequency of gravity waves
/// at the particle scale. The rate is held over the first part of settling and decays linearly to
/// zero at t = 0. 0.2 still overdamps the first sloshing mode, yet lets the particles of the
/// initial square lattice finish their small rearrangements (single particles hopping to a
/// staggered neighbour arrangement) during settling: at 1.0 they crept, stalled by the damping,
/// and hopped at up to 10% of √(g h) after it, in the still tank of `tests/physics.rs`.
const SETTLING_DAMPING: Real = 0.2;

impl Simulation {
    /// Builds the initial state of a validated case: a lattice filling the liquid rectangle with
    /// hydrostatic densities (inverse of eq. 8), at rest, the tank still at its heel angle.
    pub fn new(case: &Case) -> Self {
        let h = case.smoothing_length();
        let kernel = Kernel::new(case.sph.kernel, h);
        let eos = Tait::new(case.liquid.density, case.sph.sound_speed);
        let viscosity = ArtificialViscosity {
            alpha: case.sph.viscosity_alpha,
            sound_speed: case.sph.sound_speed,
            smoothing_length: h,
        };
        let tank = case.tank_shape();
        let wall_rectangle = boundary_tank(case);
        let skin = SKIN * h;
        let diffusion = (case.sph.density_diffusion > 0.0).then(|| {
            DensityDiffusion::new(
                case.sph.density_diffusion,
                h,
                case.sph.sound_speed,
                case.liquid.density,
                case.sph.density_diffusion_hydrostatic,
            )
        });
        let shifting = (case.sph.particle_shifting > 0.0).then(|| {
            ParticleShifting::new(
                case.sph.particle_shifting,
                h,
                kernel.support_radius(),
                case.sph.particle_spacing,
                |r| kernel.derivative_over_distance(r),
            )
        });
        let physics = FluidPhysics::new(kernel, eos, viscosity)
            .with_diffusion(diffusion)
            .with_shifting(shifting);
        let setup = WallSetup {
            tank,
            wall_rectangle,
            open_top: case.tank.open_top,
            wall_spacing: case.sph.boundary_spacing,
            particle_spacing: case.sph.particle_spacing,
            smoothing_length: h,
            support_radius: kernel.support_radius(),
            sound_speed: case.sph.sound_speed,
            skin,
        };
        let walls = match case.sph.walls {
            WallKind::Repulsive => Walls::Repulsive(RepulsiveWalls::for_tank(
                &setup,
                case.sph.boundary_force_coefficient,
            )),
            WallKind::Dummy => Walls::Dummy(DummyWalls::for_tank(
                &setup,
                &physics,
                case.sph.wall_slip,
                case.sph.wall_pressure_force,
            )),
        };
        let fluid = initial_lattice(case, &eos);
        let n = fluid.len();
        let integrator = match case.sph.integrator {
            case::Integrator::Leapfrog => Scheme::Leapfrog(Leapfrog::new(n)),
            case::Integrator::PredictorCorrector => {
                Scheme::PredictorCorrector(PredictorCorrector::new(n))
            }
        };
        let mut sim = Self {
            fluid,
            boundary: walls,
            integrator,
            pairs: PairCache::new(n, kernel.support_radius(), skin),
            clock: Clock {
                time: -case.run.settling_time,
                steps: 0,
                motion: TankMotion::of_case(case),
            },
            constants: Constants {
                physics,
                gravity_step: TimeStepLimits::gravity_limit(h),
                acoustic_step: TimeStepLimits::acoustic_limit(
                    case.sph.time_step_factor(),
                    h,
                    case.sph.sound_speed,
                    case.sph.viscosity_alpha,
                ),
                settling_time: case.run.settling_time,
                settling_damping_rate: SETTLING_DAMPING
                    * (GRAVITY / case.sph.particle_spacing).sqrt(),
                tank,
                wall_rectangle,
                open_top: case.tank.open_top,
            },
        };
        let time = sim.clock.time;
        let start = sim.clock.motion.pose(time);
        sim.boundary.place(&TankInstant {
            pose: start,
            motion: &sim.clock.motion,
            time,
        });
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
}

/// Gap δ (m) between the boundary particles and the liquid's edge at rest: the wall standoff
/// of the outer particles less half a spacing (README, "The wall gap").
pub fn wall_gap(case: &Case) -> Real {
    wall_standoff(case) - 0.5 * case.sph.particle_spacing
}

/// How far outside the tank's walls the boundary particles sit (m): the wall gap with the
/// offset placement, zero on the walls (the paper's); dp/2 for the dummy walls, their first
/// layer.
pub fn boundary_offset(case: &Case) -> Real {
    if case.sph.walls == WallKind::Dummy {
        // The dummy particles fill a band behind the drawn walls; the rectangle is that of
        // their first layer's centres, dp/2 outside, beyond which a particle has left the
        // tank: a liquid particle may cross the wall face by a little, held by the band's
        // pressure, as by any fluid neighbour, but one past the first layer is in the wall (a
        // dam-break particle that crossed it by 0.01 dp slid up inside the band, between dp/2
        // and h deep, to the top of the tank).
        return 0.5 * case.sph.particle_spacing;
    }
    match case.sph.boundary_placement {
        BoundaryPlacement::Offset => wall_gap(case).max(0.0),
        BoundaryPlacement::OnWall => 0.0,
    }
}

/// Distance (m) from the tank's walls to the centres of the liquid's outer particles at rest.
fn fluid_inset(case: &Case) -> Real {
    if case.sph.walls == WallKind::Dummy {
        // The liquid fills the drawn tank: its lattice continues the dummy particles' one.
        return 0.5 * case.sph.particle_spacing;
    }
    wall_standoff(case) - boundary_offset(case)
}

/// The rectangle the boundary particles line: the tank grown by the boundary offset.
pub fn boundary_tank(case: &Case) -> TankShape {
    let offset = boundary_offset(case);
    TankShape {
        breadth: case.tank.breadth + 2.0 * offset,
        height: case.tank.height + 2.0 * offset,
        bottom_above_axis: case.tank.bottom_above_axis - offset,
    }
}

/// Distance (m) from a wall at which the repulsion of eq. (9) carries the hydrostatic load of
/// the bottom row, f/h·F_b(u) = g·depth/dp: the lattice starts there so that settling is short.
pub fn wall_standoff(case: &Case) -> Real {
    standoff_under(case, case.liquid.depth)
}

/// Distance (m) from a wall at which the repulsion balances the hydrostatic pressure at
/// `depth` below the surface on a particle of spacing dp: f/h·F_b(u) = g·depth/dp, u = r⊥/h.
/// Beyond the plateau of eq. (9) (F_b = 2/3) no distance does, and the bisection stops at
/// u = 2/3: `Case::validate` refuses such a case (`Case::repulsive_depth_limit`), so a
/// validated case never reaches that cap.
fn standoff_under(case: &Case, depth: Real) -> Real {
    let h = case.smoothing_length();
    let f = case.sph.boundary_force_coefficient * case.sph.sound_speed.powi(2);
    let needed = GRAVITY * depth / case.sph.particle_spacing * h / f;
    profile_distance(needed) * h
}

/// A lattice of whole columns and rows of about the nominal spacing dp, its outer particles at
/// the wall standoff, stretched so that it keeps the liquid's area B·depth (each particle
/// carries ρ0·B·depth/N); densities are hydrostatic below the lattice's own free surface.
fn initial_lattice(case: &Case, eos: &Tait) -> FluidParticles {
    if let Some(regions) = &case.liquid.regions {
        return region_lattice(case, eos, regions);
    }
    if case.motion.heel_deg != 0.0 {
        return level_lattice_in_heeled_tank(case, eos);
    }
    let dp = case.sph.particle_spacing;
    let (breadth, depth) = (case.tank.breadth, case.liquid.depth);
    let columns = (breadth / dp).round().max(2.0) as usize;
    let rows = (depth / dp).round().max(2.0) as usize;
    let standoff = fluid_inset(case).min(0.25 * breadth);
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
    let standoff = fluid_inset(case);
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
    let standoff = fluid_inset(case);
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
