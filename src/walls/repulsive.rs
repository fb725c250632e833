//! The paper's walls: repulsive boundary particles, eqs. (9)-(11) (Monaghan & Kos 1999;
//! Gray 2001), in the conventions' reading. One row of particles along each wall pushes a fluid
//! particle back along the wall's normal with a = (f/h) F_b(r⊥/h) P(r∥) n; the particles take
//! no part in the continuity and momentum sums, and the loads are the reactions of these forces
//! (eq. 12).

use super::pairs::WallPairs;
use super::particles::BoundaryParticles;
use super::{FluidSide, TankInstant, WallModel, WallSetup};
use crate::geometry::TankShape;
use crate::sph::kernel::Kernel;
use crate::sph::loads::BoundaryReaction;
use crate::sph::particles::FluidParticles;
use crate::sph::rates::ParticleRates;
use crate::Real;
use std::f64::consts::PI;

/// Repulsive boundary particles (eqs. 9-11) with their fluid–wall pairs: the paper's wall model.
#[derive(Debug, Clone)]
pub struct RepulsiveWalls {
    particles: BoundaryParticles,
    force: RepulsiveForce,
    pairs: WallPairs,
    /// Δt_3 per metre of the smallest wall distance: 0.5/√f, f = coefficient·c_s²
    /// (section 3.5).
    step_factor: Real,
    /// The tank as drawn (wall probes read points on its walls), not the particles' rectangle.
    tank: TankShape,
    /// No top wall.
    open_top: bool,
    /// Fluid particle spacing dp (m): a probe point within dp/2 of a wall reads the wall.
    particle_spacing: Real,
}

impl RepulsiveWalls {
    /// The walls of `setup`, their force f = `coefficient`·c_s² (the paper's 0.01), placed
    /// upright until the first `place`.
    pub fn for_tank(setup: &WallSetup, coefficient: Real) -> Self {
        let particles =
            BoundaryParticles::for_tank(&setup.wall_rectangle, setup.wall_spacing, setup.open_top);
        let max_spacing = particles.spacing.iter().cloned().fold(0.0, Real::max);
        let f = coefficient * setup.sound_speed.powi(2);
        Self {
            force: RepulsiveForce::new(setup.smoothing_length, setup.sound_speed, coefficient),
            // A wall particle interacts out to r⊥ < 2h and r∥ < Δp.
            pairs: WallPairs::new(
                (setup.support_radius.powi(2) + max_spacing.powi(2)).sqrt(),
                setup.skin,
            ),
            particles,
            step_factor: 0.5 / f.sqrt(),
            tank: setup.tank,
            open_top: setup.open_top,
            particle_spacing: setup.particle_spacing,
        }
    }

    /// The largest speed (m/s) at which a lone particle running straight at a wall is stopped
    /// before its line (`RepulsiveForce::largest_stopped_speed`).
    pub fn largest_stopped_speed(&self) -> Real {
        self.force.largest_stopped_speed()
    }

    /// Calls `visit(a, F)` for every fluid-wall pair in range, in a fixed order: F (N/m) is the
    /// magnitude of the liquid's push on boundary particle a along −n, m_i times the repulsion
    /// of eqs. (9)-(11), with the pairs of the last list update (none before the first) and the
    /// current placement.
    fn for_each_reaction(&self, fluid: &FluidParticles, mut visit: impl FnMut(usize, Real)) {
        if !self.pairs.is_built() {
            return;
        }
        let (f, b) = (fluid, &self.particles);
        for i in 0..f.len() {
            for &a in self.pairs.of(i) {
                let a = a as usize;
                if let Some((acceleration, _)) = self.force.repulsion(b, a, f.x[i], f.y[i]) {
                    visit(a, f.mass[i] * acceleration);
                }
            }
        }
    }
}

impl WallModel for RepulsiveWalls {
    fn particles(&self) -> &BoundaryParticles {
        &self.particles
    }

    fn place(&mut self, tank: &TankInstant<'_>) {
        self.particles.place(&tank.pose);
    }

    fn rebuild_pairs(&mut self, fluid: &FluidParticles) {
        self.pairs.rebuild(fluid, &self.particles);
    }

    fn refresh_pairs(&mut self, fluid: &FluidParticles) {
        self.pairs.refresh(fluid, &self.particles);
    }

    /// The boundary repulsion (eqs. 9-11) on fluid particle i, with its reaction for the loads
    /// (eq. 12) and the smallest normal distance for Δt_3.
    #[inline]
    fn add_forces(&self, i: usize, fluid: &FluidSide<'_>, out: &mut ParticleRates) {
        let f = fluid.particles;
        let boundary = &self.particles;
        let (xi, yi) = (f.x[i], f.y[i]);
        let (mut ax, mut ay) = (out.ax, out.ay);
        let m_i = f.mass[i];
        let mut reaction = BoundaryReaction::default();
        let mut nearest_wall = Real::INFINITY;
        for &a in self.pairs.of(i) {
            let a = a as usize;
            let Some((acceleration, normal)) = self.force.repulsion(boundary, a, xi, yi) else {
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

    /// Δt_3 = 0.5 min r⊥ / √f (section 3.5).
    fn time_step_limit(&self, nearest_wall: Real) -> Real {
        self.step_factor * nearest_wall
    }

    /// The reactions of eqs. (9)-(11) that eq. (12) sums, per boundary particle: wall loads
    /// resolved along the walls.
    fn forces_on_wall_particles(&self, fluid: &FluidParticles) -> Vec<[Real; 2]> {
        let mut forces = vec![[0.0; 2]; self.particles.len()];
        let b = &self.particles;
        self.for_each_reaction(fluid, |a, force| {
            // The reaction: the liquid pushes the wall along −n.
            forces[a][0] -= force * b.nx[a];
            forces[a][1] -= force * b.ny[a];
        });
        forces
    }

    /// On a wall (within dp/2 of it): the normal force of the liquid on the wall's boundary
    /// particles per unit length (the reactions of eqs. 9-11, those eq. 12 sums),
    /// Shepard-averaged along the wall with the kernel's weights over ±2h. None off the walls,
    /// with no boundary particle near, or before the first list build (no reactions yet).
    fn wall_pressure(
        &self,
        fluid: &FluidParticles,
        kernel: &Kernel,
        tank_point: [Real; 2],
    ) -> Option<Real> {
        if !self.pairs.is_built() {
            return None;
        }
        let (distance, normal, along) = super::nearest_wall(&self.tank, self.open_top, tank_point);
        if distance.abs() > 0.5 * self.particle_spacing {
            return None;
        }
        let b = &self.particles;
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
        self.for_each_reaction(fluid, |a, force| {
            weighted += weight(a) * force / b.spacing[a]
        });
        Some(weighted / total_weight)
    }
}

/// The repulsion law of eqs. (9)-(11) as an acceleration: a = (f/h) F_b(r⊥/h) P(r∥) n,
/// f = coefficient·c_s² (conventions: the 1/h follows Monaghan & Kos 1999).
#[derive(Debug, Clone, Copy)]
pub struct RepulsiveForce {
    /// f/h (m/s²).
    strength_over_h: Real,
    /// 1/h (1/m).
    inverse_smoothing_length: Real,
    /// Range of the normal distance, 2h (m).
    range: Real,
}

impl RepulsiveForce {
    /// Force law for smoothing length `smoothing_length`, sound speed `sound_speed` and
    /// coefficient `coefficient` (the paper's 0.01).
    pub fn new(smoothing_length: Real, sound_speed: Real, coefficient: Real) -> Self {
        let f = coefficient * sound_speed * sound_speed;
        Self {
            strength_over_h: f / smoothing_length,
            inverse_smoothing_length: 1.0 / smoothing_length,
            range: 2.0 * smoothing_length,
        }
    }

    /// Normal range 2h (m): no force beyond it.
    pub fn range(&self) -> Real {
        self.range
    }

    /// The largest normal speed (m/s) a lone particle running straight at a wall can have and
    /// still be stopped before the wall line: ½v² = (f/h)·h ∫₀² F_b(u) du = (22/27) f, from
    /// eq. (9) (the force is bounded, so it cannot stop any speed). Liquid pushing behind the
    /// particle lowers it.
    pub fn largest_stopped_speed(&self) -> Real {
        let f = self.strength_over_h / self.inverse_smoothing_length;
        (2.0 * BOUNDARY_PROFILE_INTEGRAL * f).sqrt()
    }

    /// Magnitude of the acceleration (m/s²) along n for normal distance `normal_distance` and
    /// tangential distance `tangential_distance` to a boundary particle of spacing `spacing`.
    #[inline]
    pub fn acceleration(
        &self,
        normal_distance: Real,
        tangential_distance: Real,
        spacing: Real,
    ) -> Real {
        if normal_distance >= self.range {
            return 0.0;
        }
        let weight = tangential_weight(tangential_distance, spacing);
        if weight == 0.0 {
            return 0.0;
        }
        self.strength_over_h
            * boundary_profile(normal_distance * self.inverse_smoothing_length)
            * weight
    }

    /// The repulsion of wall particle `a` of `walls` on a fluid particle at the earth point
    /// (x, y): the acceleration along a's normal n (m/s²) and the normal distance r⊥ (m), or
    /// `None` beyond the force's reach (|r⊥| ≥ 2h or r∥ ≥ Δp). eqs. (9)-(11).
    #[inline]
    pub fn repulsion(
        &self,
        walls: &BoundaryParticles,
        a: usize,
        x: Real,
        y: Real,
    ) -> Option<(Real, Real)> {
        let (rx, ry) = (x - walls.x[a], y - walls.y[a]);
        let (nx, ny) = (walls.nx[a], walls.ny[a]);
        let normal = rx * nx + ry * ny;
        if normal <= -self.range() {
            return None;
        }
        let acceleration = self.acceleration(normal, rx * ny - ry * nx, walls.spacing[a]);
        (acceleration != 0.0).then_some((acceleration, normal))
    }
}

/// ∫₀² F_b(u) du of eq. (9): 4/9 on the plateau, 1/2 − 4/9 + 4/27 on [2/3, 1], 1/6 on [1, 2].
pub const BOUNDARY_PROFILE_INTEGRAL: Real = 22.0 / 27.0;

/// Dimensionless profile of the boundary repulsion, eq. (9) without the factor f:
/// 2/3 for u < 2/3, 2u − 3/2 u² for 2/3 ≤ u ≤ 1, (2 − u)²/2 for 1 < u ≤ 2, 0 beyond.
/// Distances at or behind the wall (u ≤ 0) get the plateau value, pushing the particle back.
pub fn boundary_profile(u: Real) -> Real {
    if u < 2.0 / 3.0 {
        2.0 / 3.0
    } else if u <= 1.0 {
        2.0 * u - 1.5 * u * u
    } else if u <= 2.0 {
        let s = 2.0 - u;
        0.5 * s * s
    } else {
        0.0
    }
}

/// The normalised distance u in [2/3, 2] at which the profile F_b of eq. (9) falls to `value`,
/// by bisection (the profile decreases there; the plateau caps u at 2/3).
pub fn profile_distance(value: Real) -> Real {
    let (mut low, mut high) = (2.0 / 3.0, 2.0);
    for _ in 0..60 {
        let mid = 0.5 * (low + high);
        if boundary_profile(mid) > value {
            low = mid;
        } else {
            high = mid;
        }
    }
    0.5 * (low + high)
}

/// Tangential weight of eq. (11): P = ½(1 + cos(π r∥/Δp)) for r∥ < Δp, 0 beyond, so that the
/// weights of equally spaced boundary particles along a straight wall sum to one.
pub fn tangential_weight(tangential_distance: Real, boundary_spacing: Real) -> Real {
    let r = tangential_distance.abs();
    if r < boundary_spacing {
        0.5 * (1.0 + (PI * r / boundary_spacing).cos())
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tank 1 m wide and 0.5 m high, its bottom on the axis: long straight walls.
    fn wide_tank() -> TankShape {
        TankShape {
            breadth: 1.0,
            height: 0.5,
            bottom_above_axis: 0.0,
        }
    }

    #[test]
    fn a_particle_sliding_along_a_wall_feels_a_constant_force() {
        let tank = wide_tank();
        let b = BoundaryParticles::for_tank(&tank, 0.01, false);
        let force = RepulsiveForce::new(0.013, 25.0, 0.01);
        let total = |x: Real| -> Real {
            (0..b.len())
                .filter(|&k| b.tank_ny[k] == 1.0)
                .map(|k| force.acceleration(0.01, x - b.tank_x[k], b.spacing[k]))
                .sum()
        };
        let reference = total(0.0);
        for k in 0..100 {
            let x = -0.3 + k as Real * 0.00537;
            // P sums to one along the wall, so the sum is f/h·F_b(u) up to rounding.
            assert!((total(x) - reference).abs() < 1e-9 * reference);
        }
    }

    #[test]
    fn the_profile_integral_is_the_quadrature_of_the_profile() {
        // Midpoint rule with 2·10⁵ cells on a piecewise quadratic with two kinks: error below
        // 1e-9, far under the 1e-6 checked.
        let cells = 200_000;
        let width = 2.0 / cells as Real;
        let sum: Real = (0..cells)
            .map(|k| boundary_profile((k as Real + 0.5) * width) * width)
            .sum();
        assert!((sum - BOUNDARY_PROFILE_INTEGRAL).abs() < 1e-6, "{sum}");
    }

    /// Whether a lone particle started 2.5h above the bottom wall of a wide tank, running
    /// straight down at `speed`, reaches the wall line: leap-frog under the summed repulsion of
    /// every bottom-wall particle (eqs. 9-11), no gravity, no liquid.
    fn reaches_the_wall(force: &RepulsiveForce, walls: &BoundaryParticles, speed: Real) -> bool {
        let h = force.range() / 2.0;
        let (x, mut y, mut v) = (0.0123, 2.5 * h, -speed);
        let dt = 1e-4 * h / speed;
        let acceleration = |y: Real| -> Real {
            (0..walls.len())
                .filter(|&a| walls.ny[a] == 1.0)
                .filter_map(|a| force.repulsion(walls, a, x, y))
                .map(|(acceleration, _)| acceleration)
                .sum()
        };
        let mut a = acceleration(y);
        while v < 0.0 {
            v += 0.5 * dt * a;
            y += dt * v;
            if y <= 0.0 {
                return true;
            }
            a = acceleration(y);
            v += 0.5 * dt * a;
        }
        false
    }

    #[test]
    fn a_lone_particle_is_stopped_below_the_largest_stopped_speed_and_not_above() {
        let tank = wide_tank();
        // The paper's 2.8 mm case: h = 3.64 mm, Δp = 3 mm, c_s = 25 m/s, f = 0.01 c_s².
        let walls = BoundaryParticles::for_tank(&tank, 0.003, false);
        let force = RepulsiveForce::new(0.00364, 25.0, 0.01);
        let largest = force.largest_stopped_speed();
        // √(2 · 22/27 · 6.25) by hand.
        assert!((largest - 3.1914).abs() < 1e-4, "{largest}");
        // 3% in speed is 6% of the energy, thousands of times the leap-frog's energy error
        // with 10⁴ steps over the range.
        assert!(!reaches_the_wall(&force, &walls, 0.97 * largest));
        assert!(reaches_the_wall(&force, &walls, 1.03 * largest));
    }

    #[test]
    fn boundary_profile_is_continuous() {
        for u0 in [2.0 / 3.0, 1.0, 2.0] {
            let eps = 1e-9;
            let jump = (boundary_profile(u0 + eps) - boundary_profile(u0 - eps)).abs();
            // A continuous piecewise polynomial with slopes ≤ 2 moves ≤ 4e-9 over 2e-9.
            assert!(jump < 1e-8, "jump {jump} at u = {u0}");
        }
        assert_eq!(boundary_profile(2.5), 0.0);
        assert_eq!(boundary_profile(-0.1), 2.0 / 3.0);
    }

    #[test]
    fn tangential_weights_sum_to_one_along_a_wall() {
        let spacing = 0.003;
        for k in 0..50 {
            let position = k as Real * spacing / 50.0;
            let sum: Real = (-10..=10)
                .map(|a| tangential_weight(position - a as Real * spacing, spacing))
                .sum();
            // ½(1+cos) of two neighbours adds to 1 exactly up to rounding.
            assert!((sum - 1.0).abs() < 1e-12, "sum {sum} at {position}");
        }
    }
}
