//! Dummy-particle walls after Adami, Hu & Adams 2012 ("A generalized wall boundary condition for
//! smoothed particle hydrodynamics", J. Comput. Phys. 231, 7057-7075). Equation numbers below
//! are that paper's. They were first written from memory; eq. (27) for the extrapolated
//! pressure and eq. (22) for the Shepard-smoothed fluid velocity agree with the docstrings of
//! PySPH's implementation of the paper (`pysph.sph.wc.transport_velocity`), the one
//! independent source available here; eqs. (23) and (28) are unchecked.
//!
//! Layers of wall particles on a lattice of the fluid's spacing fill a band at least the kernel
//! support 2h thick behind every wall, corners included, so that a fluid particle at a wall
//! sees a complete kernel and there is no leak path. Before every force evaluation each wall
//! particle w takes the pressure extrapolated from its fluid neighbours f (eq. 27),
//!
//!   p_w = [Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f r_wf W_wf] / Σ_f W_wf,   r_wf = r_w − r_f,
//!
//! with a_w the wall's own acceleration in the earth frame (the tank's rigid motion: the
//! axis' acceleration, the tangential θ̈ × r and the centripetal −θ̇² r terms, from the
//! motion's analytic derivatives, `TankMotion::acceleration`), and the density of that
//! pressure by inverting the equation of state (eq. 28, the inverse of the Delorme paper's
//! eq. 8). The wall particles then enter the Delorme paper's sums as fluid neighbours of
//! volume dp² and mass m_w = ρ0·dp²: the continuity equation (eq. 4) with their rigid-body
//! velocity v_w, the momentum equation (eq. 5) with their p_w, ρ_w, and the artificial
//! viscosity (eqs. 6-7) with a wall velocity that `sph.wall_slip` chooses:
//!
//! - `"free"` (the default): only the normal part of the relative velocity,
//!   ((v_i − v_w)·n_w) n_w (n_w the wall particle's band normal). Π damps the liquid's approach
//!   to the wall and not a slide along it (the paper's liquid has no physical viscosity to
//!   make a no-slip wall meaningful).
//! - `"no-slip"`: the full relative velocity v_i − ṽ_w with the no-slip wall velocity of
//!   eq. (23), ṽ_w = 2 v_w − v̂_w, v̂_w = Σ_f v_f W_wf / Σ_f W_wf the Shepard average of the
//!   fluid velocities around the wall particle (eq. 22; the viscous term's velocities, summed
//!   in the same pass as eq. 27's), so that the velocity extrapolated into the wall is the
//!   fluid's mirrored about v_w and the liquid's relative velocity vanishes at the wall face. A
//!   wall particle without fluid neighbours keeps v_w. The artificial viscosity is meant to
//!   act on a slide along the wall as a kinematic viscosity. Against Stokes' first problem
//!   (`tests/wall_slip.rs`) with the cubic spline it drags too much: 1.53 times Stokes'
//!   momentum, and free slip 0.37 times it, where it should give none (ignored as failing;
//!   with the smooth pressure force below 1.47 and 0.059). The excess is the cubic spline's
//!   lattice, not this wall: with Wendland C2 at h = 1.6 dp it gives 0.95 and 0.042, within
//!   the bounds. The paper applies
//!   eq. (23) to its physical viscous term; here it enters Monaghan's Π, the model's only
//!   viscosity.
//!
//! The form of the pressure term is chosen by `sph.wall_pressure_force`:
//!
//! - `"central"` (the default): along r_iw, as in Adami et al.'s eq. (5). The band is a
//!   lattice, so for a particle that is not straight above a wall particle this term has a
//!   sideways part, towards the hollows between wall particles. A liquid sliding along the
//!   wall must climb out of them: the walls act like a washboard. That sideways part is
//!   what dragged the free-slip layer above (0.37 of Stokes' momentum; 0.37 also with the
//!   wall pairs' Π switched off). At 0.5° of roll it is the stick-slip that holds the
//!   liquid back from its level (docs/fidelity.md).
//! - `"smooth"` (ours): along n_w the pair term as above; along the wall its difference
//!   form, −m_w (p_w/ρ_w² − p_i/ρ_i²) ∇_t W_iw. The sum and difference forms differ along the
//!   wall by −2 m_w (p_i/ρ_i²) Σ_w ∇_t W_iw, which is zero under a continuous wall and is
//!   exactly the lattice's sideways push. So a uniform pressure pushes only along n_w, while
//!   a pressure that varies along the wall still pushes there: on a side wall that is part
//!   of the hydrostatic balance of the liquid beside it. (Projecting the whole pressure term
//!   on n_w, tried first, lost that part: a 1 m column at rest reached 0.62 m/s in 1 s.) The
//!   viscous term stays central. The pair force is then not central, so its reaction on the
//!   tank is taken along the same line through the fluid particle: the load's moment is the
//!   opposite of the walls' moment on the liquid (`tests/dummy_walls.rs` checks the balance).
//!
//! The continuity equation keeps the rigid v_w with either slip condition, and Π stays a
//! scalar on r_iw, so the balances below hold (with the smooth pressure force, through the
//! moment taken at the fluid particle). The extrapolated pressure is floored at
//! zero (a departure from eq. 27: where the free surface meets a wall it can turn negative, and
//! a wall in tension pulls the contact line's particles into its band: they left the tank
//! through the side wall within 10 s of a 0.5° heel). The fluid particle's own pressure is not
//! floored: a particle in tension is still pulled by the wall. That is what lets a dam-break
//! jet tip, stretched to ρ ≈ 0.93 ρ0 as it runs up a wall, into the band without density
//! diffusion (Buchner, Lobovsky with Wendland C2; with δ-SPH it does not happen). A wall pair
//! that only pushes cures those impacts, but it cost the small-amplitude moment its accuracy
//! at the paper's resolution (0.5° at 2.0 rad/s, Wendland C2, 2.8 mm: 0.914 of linear theory
//! with the pair's pressure term floored, 0.891 with the fluid's term floored, 0.971 without;
//! docs/fidelity.md), so it is not used. Instead the drawn faces push a particle that comes
//! within dp/4 of one (`FaceContact`, ours), which a liquid at rest, sitting dp/2 off the
//! faces, never feels.
//!
//! With the central pressure force every wall pair term is a force along r_iw (the faces' push
//! acts along a face normal, through the particle), so the load on the tank is exactly the reaction
//! of what the walls do to the liquid (action equals reaction): the force of wall particle a on
//! fluid particle i is F_ia = −m_i m_a (p_i/ρ_i² + p_a/ρ_a² + Π_ia) ∇_i W_ia, and the moment about
//! the roll axis, M = −Σ (r_a − axis) × F_ia (eq. 12 of the Delorme paper), is the same whether
//! taken at r_a or r_i, the force being central.

use super::pairs::WallPairs;
use super::particles::BoundaryParticles;
use super::{FluidSide, TankInstant, WallModel, WallSetup};
use crate::geometry::TankShape;
use crate::motion::Pose;
use crate::sph::eos::Tait;
use crate::sph::kernel::{GradientTable, Kernel};
use crate::sph::loads::BoundaryReaction;
use crate::sph::particles::FluidParticles;
use crate::sph::rates::{FluidPhysics, ParticleRates};
use crate::sph::shifting::ShiftSums;
use crate::sph::viscosity::{ArtificialViscosity, WallSlip};
use crate::sph::PAIR_BLOCK;
use crate::{Real, GRAVITY};

/// The rigid motion of the tank at the current placement, for the wall velocities and the
/// acceleration of eq. (27).
#[derive(Debug, Clone, Copy, Default)]
struct RigidMotion {
    /// Earth position of the roll axis (m).
    axis: [Real; 2],
    /// θ̇ (rad/s).
    angular_velocity: Real,
    /// θ̈ (rad/s²).
    angular_acceleration: Real,
    /// Acceleration of the roll axis (m/s²).
    axis_acceleration: [Real; 2],
}

impl RigidMotion {
    /// Acceleration (m/s²) of the tank's material point at the earth point `p`:
    /// a_axis + θ̈ e_z × r − θ̇² r, r = p − axis.
    fn acceleration_at(&self, p: [Real; 2]) -> [Real; 2] {
        let (rx, ry) = (p[0] - self.axis[0], p[1] - self.axis[1]);
        let (alpha, omega2) = (self.angular_acceleration, self.angular_velocity.powi(2));
        [
            self.axis_acceleration[0] - alpha * ry - omega2 * rx,
            self.axis_acceleration[1] + alpha * rx - omega2 * ry,
        ]
    }
}

pub use crate::sph::rates::WallPressureForce;

/// Dummy wall particles after Adami et al. 2012 (see the module documentation).
#[derive(Debug, Clone)]
pub struct DummyWalls {
    particles: BoundaryParticles,
    pairs: WallPairs,
    /// Velocity of each wall particle, the tank's rigid motion at its position (m/s).
    vx: Vec<Real>,
    /// y velocity (m/s).
    vy: Vec<Real>,
    /// Extrapolated pressure of each wall particle (Pa), eq. (27).
    pressure: Vec<Real>,
    /// Its density from the pressure (kg/m³), eq. (28).
    density: Vec<Real>,
    /// p_w/ρ_w², the wall particle's pressure term in eq. (5).
    pressure_term: Vec<Real>,
    /// The slip condition of the viscous term (`sph.wall_slip`).
    slip: WallSlip,
    /// The form of the pair's pressure term (`sph.wall_pressure_force`).
    pressure_force: WallPressureForce,
    /// Each wall particle's velocity in the viscous term with no slip, ṽ_w = 2 v_w − v̂_w
    /// (eq. 23), x (m/s); v_w where the particle has no fluid neighbour. Unused with free slip.
    no_slip_vx: Vec<Real>,
    /// y (m/s).
    no_slip_vy: Vec<Real>,
    /// Scratch sums of eqs. (27) and (22): Σ W, Σ p W, Σ ρ r_wf W (x, y), Σ v W (x, y).
    sums: Vec<[Real; 6]>,
    motion: RigidMotion,
    /// Mass of a wall particle, ρ0 times its lattice cell (kg/m).
    mass: Real,
    kernel: Kernel,
    gradients: GradientTable,
    eos: Tait,
    viscosity: ArtificialViscosity,
    /// The tank as drawn (wall probes read points on its walls).
    tank: TankShape,
    open_top: bool,
    /// Fluid particle spacing dp (m): a probe point within dp/2 of a wall reads the wall.
    particle_spacing: Real,
    /// The tank's rotation at the current placement (sin and cos precomputed).
    rotation: crate::motion::Rotation,
    /// The short-range push of the drawn wall faces (see `FaceContact`).
    contact: FaceContact,
}

impl DummyWalls {
    /// The dummy walls of `setup`'s tank as drawn (the wall rectangle is not used: the band lies
    /// behind the drawn walls), with the fluid's kernel, equation of state and viscosity, and the
    /// slip condition `slip` of the viscous term and the form `pressure_force` of the
    /// pressure term.
    pub fn for_tank(
        setup: &WallSetup,
        physics: &FluidPhysics,
        slip: WallSlip,
        pressure_force: WallPressureForce,
    ) -> Self {
        let (particles, cell) = dummy_lattice(
            &setup.tank,
            setup.particle_spacing,
            setup.support_radius,
            setup.open_top,
        );
        let n = particles.len();
        let eos = physics.eos;
        Self {
            pairs: WallPairs::new(setup.support_radius, setup.skin),
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            pressure: vec![0.0; n],
            density: vec![eos.reference_density; n],
            pressure_term: vec![0.0; n],
            slip,
            pressure_force,
            no_slip_vx: vec![0.0; n],
            no_slip_vy: vec![0.0; n],
            sums: vec![[0.0; 6]; n],
            motion: RigidMotion::default(),
            mass: eos.reference_density * cell,
            kernel: physics.kernel,
            gradients: physics.gradients.clone(),
            eos,
            viscosity: physics.viscosity,
            tank: setup.tank,
            open_top: setup.open_top,
            particle_spacing: setup.particle_spacing,
            rotation: Pose::UPRIGHT.rotation(),
            contact: FaceContact::new(
                setup.particle_spacing,
                setup.smoothing_length,
                setup.sound_speed,
            ),
            particles,
        }
    }

    /// Extrapolated pressure of every wall particle (Pa), eq. (27), from the last force pass.
    pub fn pressures(&self) -> &[Real] {
        &self.pressure
    }

    /// The pair term of wall particle a on the fluid particle `i`: the acceleration of i is
    /// −coefficient·(x_i − x_a), so the force of a on i is −m_i·coefficient·(x_i − x_a).
    /// Returns the coefficient and the distance vector; zero beyond 2h.
    #[inline]
    fn pair(&self, a: usize, i: &FluidPoint) -> (Real, Real, Real) {
        let (dx, dy, grad, pi) = self.pair_geometry(a, i);
        // Eq. (5) as Adami et al. have it: a fluid particle in tension is pulled by the wall
        // (flooring this pair term cost 8.6% of the 0.5° moment at 2.0 rad/s; module doc).
        (
            self.mass * (i.pressure_term + self.pressure_term[a] + pi) * grad,
            dx,
            dy,
        )
    }

    /// Π_iw of eq. (6) for wall particle a and the fluid particle `i` at distance vector
    /// (dx, dy) = x_i − x_a, r2 = |x_i − x_a|², with the relative velocity `sph.wall_slip` chooses.
    #[inline]
    fn viscous_pi(&self, a: usize, i: &FluidPoint, dx: Real, dy: Real, r2: Real) -> Real {
        let b = &self.particles;
        let v_dot_r = match self.slip {
            // Free slip: only the relative velocity along the wall particle's normal enters Π
            // (eq. 6), so Π damps the approach to the wall and not a slide along it.
            WallSlip::Free => {
                let (nx, ny) = (b.nx[a], b.ny[a]);
                let normal_velocity = (i.vx - self.vx[a]) * nx + (i.vy - self.vy[a]) * ny;
                normal_velocity * (nx * dx + ny * dy)
            }
            // No slip: the full velocity relative to the wall's viscous velocity ṽ_w (eq. 23).
            // Π stays a scalar on the central pair term, so the pair force stays along r_iw.
            WallSlip::NoSlip => (i.vx - self.no_slip_vx[a]) * dx + (i.vy - self.no_slip_vy[a]) * dy,
        };
        self.viscosity
            .pi(v_dot_r, r2, 0.5 * (i.density + self.density[a]))
    }

    /// The distance vector x_i − x_a, the kernel gradient factor (zero beyond 2h) and Π_iw of
    /// the pair of wall particle a and fluid particle `i`: what `pair` and `smooth_pair` share.
    #[inline]
    fn pair_geometry(&self, a: usize, i: &FluidPoint) -> (Real, Real, Real, Real) {
        let b = &self.particles;
        let (dx, dy) = (i.x - b.x[a], i.y - b.y[a]);
        let r2 = dx * dx + dy * dy;
        let grad = self.gradients.at(r2);
        let pi = self.viscous_pi(a, i, dx, dy, r2);
        (dx, dy, grad, pi)
    }

    /// The acceleration of fluid particle `i` by wall particle a with the smooth pressure force
    /// (`WallPressureForce::Smooth`), and the distance vector x_i − x_a.
    #[inline]
    fn smooth_pair(&self, a: usize, i: &FluidPoint) -> ([Real; 2], Real, Real) {
        let (dx, dy, grad, pi) = self.pair_geometry(a, i);
        // m_w (P_i + P_w) ∇W, m_w (P_w − P_i) ∇W and m_w Π ∇W as coefficients of x_i − x_a
        // (P = p/ρ²).
        let scale = self.mass * grad;
        let sum = scale * (i.pressure_term + self.pressure_term[a]);
        let difference = scale * (self.pressure_term[a] - i.pressure_term);
        let viscous = scale * pi;
        let (nx, ny) = (self.particles.nx[a], self.particles.ny[a]);
        let normal = dx * nx + dy * ny;
        let (tx, ty) = (dx - normal * nx, dy - normal * ny);
        (
            [
                -(sum * normal * nx + difference * tx + viscous * dx),
                -(sum * normal * ny + difference * ty + viscous * dy),
            ],
            dx,
            dy,
        )
    }
}

/// Eq. (27) from its sums [Σ W, Σ p W, Σ ρ r_x W, Σ ρ r_y W] (Σ W > 0) and the wall's
/// acceleration a_w: [Σ p W + (g − a_w)·Σ ρ r W] / Σ W with g = (0, −g), floored at zero. No
/// tension at the wall: where the free surface meets a wall the extrapolation can turn
/// negative, and a wall that pulls sucks the contact line's particles into its band (they left
/// the tank through the side wall within 10 s of a 0.5° heel).
fn extrapolated_pressure(sums: [Real; 4], acceleration: [Real; 2]) -> Real {
    let [weight, pressure, rho_rx, rho_ry] = sums;
    let [ax, ay] = acceleration;
    ((pressure + (-ax) * rho_rx + (-GRAVITY - ay) * rho_ry) / weight).max(0.0)
}

/// A short-range push of the drawn wall faces on a fluid particle that comes within s_c = dp/4
/// of one (a departure from Adami et al. 2012, ours): a(s) = a_0 (1 − s/s_c)² along the face's
/// inward normal for 0 ≤ s < s_c, a_0 beyond the face, none farther than s_c.
///
/// Why: the extrapolated wall pressure balances the liquid's pressure gradient, so the dummy
/// particles hold a liquid out only through the compression a particle gains as it closes on
/// them (eq. 4). In a thin fast film along the bottom (a dam-break front, or the paper's tank
/// at 6° with Wendland C2 at h = 1.6 dp or 2 dp) that compression is tiny or diffused away (δ-SPH
/// spreads a particle's density over dp in about dp²/(δ h c_s) ≈ 1 ms), and a particle sinks
/// slowly (about 1 cm/s) through the face into the band. A liquid at rest sits at dp/2 from
/// the face, so the push never acts on it or on any flow that keeps its lattice.
///
/// a_0 = κ c_s²/s_c with κ = ½ (s_c/h)²: the push's stiffness |da/ds| ≤ 2a_0/s_c = c_s²/h² gives
/// an oscillation frequency ω ≤ c_s/h, so ω Δt ≤ 1 at the acoustic step Δt_2 ≤ h/c_s, inside
/// the leap-frog's stability limit of 2: it never limits the step. It stops a particle whose
/// approach speed v_n has ½ v_n² < ∫ a ds = a_0 s_c/3, v_n < c_s (s_c/h)/√3 (2.3 m/s at c_s =
/// 25 m/s and h = 1.6 dp); the liquid's own pressure stops faster impacts. Its reaction is part
/// of the wall load and the moment, so the balances stay closed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FaceContact {
    /// s_c (m).
    range: Real,
    /// a_0 (m/s²).
    acceleration_at_face: Real,
}

impl FaceContact {
    /// s_c as a fraction of dp.
    const RANGE_IN_SPACINGS: Real = 0.25;

    /// The push for spacing dp = `particle_spacing`, smoothing length h and sound speed c_s.
    fn new(particle_spacing: Real, smoothing_length: Real, sound_speed: Real) -> Self {
        let range = Self::RANGE_IN_SPACINGS * particle_spacing;
        let kappa = 0.5 * (range / smoothing_length).powi(2);
        Self {
            range,
            acceleration_at_face: kappa * sound_speed * sound_speed / range,
        }
    }

    /// a(s) (m/s²) at the signed distance s = `distance` from the face (positive inside).
    #[inline]
    fn acceleration(&self, distance: Real) -> Real {
        if distance >= self.range {
            return 0.0;
        }
        let depth = 1.0 - distance.max(0.0) / self.range;
        self.acceleration_at_face * depth * depth
    }
}

/// What a wall pair needs of its fluid particle.
#[derive(Debug, Clone, Copy)]
struct FluidPoint {
    /// Earth x (m).
    x: Real,
    /// Earth y (m).
    y: Real,
    /// The velocity of the viscosity term, x (m/s).
    vx: Real,
    /// y (m/s).
    vy: Real,
    /// ρ_i (kg/m³).
    density: Real,
    /// P_i/ρ_i² of eq. (5).
    pressure_term: Real,
}

/// The dummy particles of `tank`: the lattice of the fluid (columns of B/round(B/dp), rows of
/// H/round(H/dp), nodes at cell centres) continued outside the tank for as many layers as fill
/// the support `support` behind each wall, corners included; no top band when `open_top`.
/// Returns them with the area of one lattice cell (m²). Each particle's normal is its band's
/// inward normal (corners: the diagonal).
fn dummy_lattice(
    tank: &TankShape,
    dp: Real,
    support: Real,
    open_top: bool,
) -> (BoundaryParticles, Real) {
    let columns = (tank.breadth / dp).round().max(1.0) as i64;
    let rows = (tank.height / dp).round().max(1.0) as i64;
    let (dx, dy) = (tank.breadth / columns as Real, tank.height / rows as Real);
    // Layers k = 0.. at (k + ½) cells behind the wall: L of them reach L cells, ≥ 2h.
    let layers = (support / dx.min(dy) - 1e-9).ceil().max(1.0) as i64;
    let top_layers = if open_top { 0 } else { layers };
    let mut b = BoundaryParticles::default();
    let (left, bottom) = (-0.5 * tank.breadth, tank.bottom_above_axis);
    for j in -layers..rows + top_layers {
        for i in -layers..columns + layers {
            let inside_x = (0..columns).contains(&i);
            let inside_y = (0..rows).contains(&j);
            if inside_x && inside_y {
                continue;
            }
            if open_top && j >= rows {
                continue;
            }
            let nx = if i < 0 {
                1.0
            } else if i >= columns {
                -1.0
            } else {
                0.0
            };
            let ny = if j < 0 {
                1.0
            } else if j >= rows {
                -1.0
            } else {
                0.0
            };
            let norm = Real::hypot(nx, ny);
            b.tank_x.push(left + (i as Real + 0.5) * dx);
            b.tank_y.push(bottom + (j as Real + 0.5) * dy);
            b.tank_nx.push(nx / norm);
            b.tank_ny.push(ny / norm);
            b.spacing.push(if ny != 0.0 { dx } else { dy });
        }
    }
    let n = b.len();
    b.x = vec![0.0; n];
    b.y = vec![0.0; n];
    b.nx = vec![0.0; n];
    b.ny = vec![0.0; n];
    b.place(&Pose::UPRIGHT);
    (b, dx * dy)
}

impl WallModel for DummyWalls {
    fn particles(&self) -> &BoundaryParticles {
        &self.particles
    }

    /// Moves the particles with the tank and sets their rigid-body velocities
    /// v_w = v_axis + θ̇ e_z × (r_w − axis), and the motion's accelerations for eq. (27).
    fn place(&mut self, tank: &TankInstant<'_>) {
        let pose = tank.pose;
        self.rotation = pose.rotation();
        self.particles.place(&pose);
        let (axis_acceleration, angular_acceleration) = tank.motion.acceleration(tank.time);
        self.motion = RigidMotion {
            axis: pose.offset,
            angular_velocity: pose.angular_velocity,
            angular_acceleration,
            axis_acceleration,
        };
        let b = &self.particles;
        for a in 0..b.len() {
            let (rx, ry) = (b.x[a] - pose.offset[0], b.y[a] - pose.offset[1]);
            self.vx[a] = pose.velocity[0] - pose.angular_velocity * ry;
            self.vy[a] = pose.velocity[1] + pose.angular_velocity * rx;
        }
    }

    fn rebuild_pairs(&mut self, fluid: &FluidParticles) {
        self.pairs.rebuild(fluid, &self.particles);
    }

    fn refresh_pairs(&mut self, fluid: &FluidParticles) {
        self.pairs.refresh(fluid, &self.particles);
    }

    /// The wall pressures of eq. (27) with the fluid pressures just computed, and their
    /// densities (eq. 28); with no slip also the wall velocities of the viscous term, ṽ_w =
    /// 2 v_w − v̂_w (eq. 23) with v̂_w the Shepard average of the viscous term's fluid velocities
    /// (eq. 22). In parallel over the wall particles, each summing its fluid pairs in
    /// increasing fluid order (`WallPairs::fluid_of`): the result does not depend on the
    /// thread count.
    fn prepare_forces(&mut self, fluid: &FluidSide<'_>) {
        use rayon::prelude::*;
        let f = fluid.particles;
        let [fluid_vx, fluid_vy] = fluid.velocities;
        let b = &self.particles;
        let (pairs, kernel) = (&self.pairs, &self.kernel);
        // The fluid velocities of eq. (22) only matter with no slip.
        let no_slip = self.slip == WallSlip::NoSlip;
        self.sums
            .par_iter_mut()
            .with_min_len(PAIR_BLOCK)
            .enumerate()
            .for_each(|(a, sums)| {
                let mut s = [0.0; 6];
                let (xa, ya) = (b.x[a], b.y[a]);
                for &i in pairs.fluid_of(a) {
                    let i = i as usize;
                    let (rx, ry) = (xa - f.x[i], ya - f.y[i]);
                    let w = kernel.value((rx * rx + ry * ry).sqrt());
                    if w == 0.0 {
                        continue;
                    }
                    s[0] += w;
                    s[1] += f.pressure[i] * w;
                    s[2] += f.density[i] * rx * w;
                    s[3] += f.density[i] * ry * w;
                    if no_slip {
                        s[4] += fluid_vx[i] * w;
                        s[5] += fluid_vy[i] * w;
                    }
                }
                *sums = s;
            });
        let (motion, eos) = (&self.motion, &self.eos);
        let (vx, vy) = (&self.vx, &self.vy);
        (
            &mut self.pressure,
            &mut self.density,
            &mut self.pressure_term,
            &mut self.no_slip_vx,
            &mut self.no_slip_vy,
            &self.sums,
        )
            .into_par_iter()
            .with_min_len(PAIR_BLOCK)
            .enumerate()
            .for_each(
                |(a, (pressure, density, pressure_term, no_slip_vx, no_slip_vy, sums))| {
                    let [weight, pressure_sum, rho_rx, rho_ry, vx_sum, vy_sum] = *sums;
                    let p = if weight > 0.0 {
                        let acceleration = motion.acceleration_at([b.x[a], b.y[a]]);
                        extrapolated_pressure([weight, pressure_sum, rho_rx, rho_ry], acceleration)
                    } else {
                        0.0
                    };
                    let rho = eos.density(p);
                    *pressure = p;
                    *density = rho;
                    *pressure_term = p / (rho * rho);
                    // Eq. (23) with eq. (22)'s v̂_w = Σ v_f W / Σ W; a wall particle without fluid
                    // neighbours (it has no pair term either) keeps its rigid velocity.
                    (*no_slip_vx, *no_slip_vy) = if no_slip && weight > 0.0 {
                        (2.0 * vx[a] - vx_sum / weight, 2.0 * vy[a] - vy_sum / weight)
                    } else {
                        (vx[a], vy[a])
                    };
                },
            );
    }

    /// The wall particles' part of eq. (4): Σ_w m_w (v_i − v_w)·∇_i W_iw.
    #[inline]
    fn add_density_rate(&self, i: usize, fluid: &FluidParticles, density_rate: &mut Real) {
        let b = &self.particles;
        let (xi, yi, vxi, vyi) = (fluid.x[i], fluid.y[i], fluid.vx[i], fluid.vy[i]);
        let mut rate = 0.0;
        for &a in self.pairs.of(i) {
            let a = a as usize;
            let (dx, dy) = (xi - b.x[a], yi - b.y[a]);
            let grad = self.gradients.at(dx * dx + dy * dy);
            rate += ((vxi - self.vx[a]) * dx + (vyi - self.vy[a]) * dy) * grad;
        }
        *density_rate += self.mass * rate;
    }

    /// The wall particles as neighbours of the particle shift: volume dp² (their lattice cell,
    /// m_w/ρ0) and the density ρ_w of the last force pass (eq. 28).
    #[inline]
    fn add_shift_sums(&self, i: usize, fluid: &FluidParticles, sums: &mut ShiftSums) {
        let b = &self.particles;
        let (xi, yi, density_i) = (fluid.x[i], fluid.y[i], fluid.density[i]);
        let volume = self.mass / self.eos.reference_density;
        for &a in self.pairs.of(i) {
            let a = a as usize;
            let (dx, dy) = (xi - b.x[a], yi - b.y[a]);
            let grad = self.gradients.at(dx * dx + dy * dy);
            sums.add(volume, self.density[a] - density_i, dx, dy, grad);
        }
    }

    /// The wall particles' part of eq. (5) as fluid neighbours with p_w, ρ_w (eq. 27-28), with
    /// the reaction of every pair for the loads (eq. 12).
    #[inline]
    fn add_forces(&self, i: usize, fluid: &FluidSide<'_>, out: &mut ParticleRates) {
        let f = fluid.particles;
        let b = &self.particles;
        let [vx, vy] = fluid.velocities;
        let point = FluidPoint {
            x: f.x[i],
            y: f.y[i],
            vx: vx[i],
            vy: vy[i],
            density: f.density[i],
            pressure_term: fluid.pressure_term[i],
        };
        let m_i = f.mass[i];
        let (mut ax, mut ay) = (out.ax, out.ay);
        let mut reaction = BoundaryReaction::default();
        let mut nearest_wall = Real::INFINITY;
        let smooth = self.pressure_force == WallPressureForce::Smooth;
        for &a in self.pairs.of(i) {
            let a = a as usize;
            if smooth {
                let ([gx, gy], dx, dy) = self.smooth_pair(a, &point);
                if gx == 0.0 && gy == 0.0 {
                    continue;
                }
                ax += gx;
                ay += gy;
                // Not central: the reaction on the tank acts along the same line through the
                // particle, so the moment is taken at x_i (the liquid's balance closes).
                let (fx, fy) = (m_i * gx, m_i * gy);
                reaction.force_x += fx;
                reaction.force_y += fy;
                reaction.moment += point.x * fy - point.y * fx;
                nearest_wall = nearest_wall.min((dx * dx + dy * dy).sqrt());
                continue;
            }
            let (coefficient, dx, dy) = self.pair(a, &point);
            if coefficient == 0.0 {
                continue;
            }
            ax -= coefficient * dx;
            ay -= coefficient * dy;
            let (fx, fy) = (-m_i * coefficient * dx, -m_i * coefficient * dy);
            reaction.force_x += fx;
            reaction.force_y += fy;
            reaction.moment += b.x[a] * fy - b.y[a] * fx;
            nearest_wall = nearest_wall.min((dx * dx + dy * dy).sqrt());
        }
        // The faces' contact push, for a particle within s_c of a face (`FaceContact`); a
        // particle with no wall pair is far from every face.
        if nearest_wall.is_finite() {
            let (xi, yi) = (f.x[i], f.y[i]);
            let tank_point = self.rotation.to_tank([xi, yi]);
            for (distance, normal, _) in super::wall_faces(&self.tank, self.open_top, tank_point) {
                let magnitude = self.contact.acceleration(distance);
                if magnitude == 0.0 {
                    continue;
                }
                let [nx, ny] = self.rotation.rotate(normal);
                ax += magnitude * nx;
                ay += magnitude * ny;
                // Its reaction on the tank acts along the same line, through the particle.
                let (fx, fy) = (m_i * magnitude * nx, m_i * magnitude * ny);
                reaction.force_x += fx;
                reaction.force_y += fy;
                reaction.moment += xi * fy - yi * fx;
                reaction.face_contacts += 1;
            }
        }
        out.ax = ax;
        out.ay = ay;
        out.reaction = reaction;
        out.nearest_wall = nearest_wall;
    }

    /// No wall criterion: the wall terms are pair terms of the same kernel, bounded by the
    /// acoustic criterion Δt_2 like the fluid's own.
    fn time_step_limit(&self, _nearest_wall: Real) -> Real {
        Real::INFINITY
    }

    /// The reactions of the pair forces of eq. (5) on each wall particle (those eq. 12 sums),
    /// with the fluid's own velocities in the viscosity and the wall pressures and (no slip) wall
    /// velocities ṽ_w of the last force pass, as `add_forces` used them. The faces' contact
    /// push (`FaceContact`) acts on no wall particle and is left out; the loads include it.
    fn forces_on_wall_particles(&self, fluid: &FluidParticles) -> Vec<[Real; 2]> {
        let mut forces = vec![[0.0; 2]; self.particles.len()];
        if !self.pairs.is_built() {
            return forces;
        }
        let f = fluid;
        let smooth = self.pressure_force == WallPressureForce::Smooth;
        for i in 0..f.len() {
            let rho_i = f.density[i];
            let point = FluidPoint {
                x: f.x[i],
                y: f.y[i],
                vx: f.vx[i],
                vy: f.vy[i],
                density: rho_i,
                pressure_term: f.pressure[i] / (rho_i * rho_i),
            };
            for &a in self.pairs.of(i) {
                let a = a as usize;
                if smooth {
                    let ([gx, gy], _, _) = self.smooth_pair(a, &point);
                    forces[a][0] -= f.mass[i] * gx;
                    forces[a][1] -= f.mass[i] * gy;
                    continue;
                }
                let (coefficient, dx, dy) = self.pair(a, &point);
                // The wall feels the opposite of its force on i, −m_i·coefficient·r_ia.
                forces[a][0] += f.mass[i] * coefficient * dx;
                forces[a][1] += f.mass[i] * coefficient * dy;
            }
        }
        forces
    }

    /// On a wall (within dp/2 of it): the extrapolated wall pressure of eq. (27) evaluated at
    /// the probe point itself on the wall, from the fluid particles within 2h of it and the
    /// tank's acceleration there, floored at zero like theirs: what a flush sensor reads, the
    /// wall particles' pressure field at the wall face. None off the walls, or with no fluid particle within 2h (dry).
    fn wall_pressure(
        &self,
        fluid: &FluidParticles,
        kernel: &Kernel,
        tank_point: [Real; 2],
    ) -> Option<Real> {
        let (nearest, _, _) = super::nearest_wall(&self.tank, self.open_top, tank_point);
        if nearest.abs() > 0.5 * self.particle_spacing || !self.pairs.is_built() {
            return None;
        }
        let point = self.rotation.to_earth(tank_point);
        let support = kernel.support_radius();
        let (mut weight, mut pressure, mut rho_rx, mut rho_ry) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..fluid.len() {
            let (rx, ry) = (point[0] - fluid.x[i], point[1] - fluid.y[i]);
            let r = (rx * rx + ry * ry).sqrt();
            if r >= support {
                continue;
            }
            let w = kernel.value(r);
            weight += w;
            pressure += fluid.pressure[i] * w;
            rho_rx += fluid.density[i] * rx * w;
            rho_ry += fluid.density[i] * ry * w;
        }
        // Floored at zero as the wall particles' own pressure is: the wall carries no tension,
        // so a sensor on it reads none.
        (weight > 0.0).then(|| {
            extrapolated_pressure(
                [weight, pressure, rho_rx, rho_ry],
                self.motion.acceleration_at(point),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_fills_the_support_behind_every_wall_and_the_corners() {
        let tank = TankShape {
            breadth: 0.2,
            height: 0.1,
            bottom_above_axis: 0.05,
        };
        let (dp, support) = (0.01, 0.026);
        let (b, cell) = dummy_lattice(&tank, dp, support, false);
        // 3 layers (3 dp ≥ 2h = 2.6 dp): a (20 + 6) × (10 + 6) grid less the 20 × 10 interior.
        assert_eq!(b.len(), 26 * 16 - 20 * 10);
        assert!((cell - dp * dp).abs() < 1e-15);
        // Every point within 2h behind the walls (corners included) has a particle within
        // dp/√2 (the lattice's largest hole): no gap in the band.
        for k in 0..200 {
            for m in 0..200 {
                let x = -0.1 - support + (0.2 + 2.0 * support) * k as Real / 199.0;
                let y = 0.05 - support + (0.1 + 2.0 * support) * m as Real / 199.0;
                let inside = x.abs() < 0.1 && (0.05..0.15).contains(&y);
                if inside {
                    continue;
                }
                let nearest = (0..b.len())
                    .map(|a| (b.tank_x[a] - x).hypot(b.tank_y[a] - y))
                    .fold(Real::INFINITY, Real::min);
                assert!(nearest <= dp / 2.0_f64.sqrt() + 1e-12, "hole at ({x}, {y})");
            }
        }
    }
}
