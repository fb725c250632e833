//! Repulsive boundary particles on the tank walls and the force they exert on fluid particles,
//! eqs. (9)-(11) (Monaghan & Kos 1999; Gray 2001), in the conventions' reading.

use crate::geometry::TankShape;
use crate::kernel::{boundary_profile, tangential_weight};
use crate::motion::Pose;
use crate::Real;

/// Boundary particles: fixed tank-frame positions and normals, and their earth-frame copies for
/// the current pose. Each wall is a straight row from corner to corner, so that the tangential
/// weights P of eq. (11) sum to one all along it; the two corner particles of adjacent walls
/// share a position and keep their own wall's normal.
#[derive(Debug, Clone, Default)]
pub struct BoundaryParticles {
    /// Tank-frame x (m).
    pub tank_x: Vec<Real>,
    /// Tank-frame y (m).
    pub tank_y: Vec<Real>,
    /// Tank-frame unit normal, x component (points into the liquid).
    pub tank_nx: Vec<Real>,
    /// Tank-frame unit normal, y component.
    pub tank_ny: Vec<Real>,
    /// Spacing Δp along this particle's wall (m).
    pub spacing: Vec<Real>,
    /// Earth-frame x for the current pose (m).
    pub x: Vec<Real>,
    /// Earth-frame y (m).
    pub y: Vec<Real>,
    /// Earth-frame normal, x component.
    pub nx: Vec<Real>,
    /// Earth-frame normal, y component.
    pub ny: Vec<Real>,
}

impl BoundaryParticles {
    /// Particles along the walls of `tank` (the top one too unless `open_top`), at most
    /// `target_spacing` apart.
    pub fn for_tank(tank: &TankShape, target_spacing: Real, open_top: bool) -> Self {
        let mut b = Self::default();
        let [bl, br, tr, tl] = tank.corners();
        // Walls as (start, end, inward normal).
        let walls = [
            (bl, br, [0.0, 1.0]),  // bottom
            (br, tr, [-1.0, 0.0]), // right
            (tr, tl, [0.0, -1.0]), // top
            (tl, bl, [1.0, 0.0]),  // left
        ];
        for (k, (start, end, normal)) in walls.into_iter().enumerate() {
            if open_top && k == 2 {
                continue;
            }
            let length = ((end[0] - start[0]).powi(2) + (end[1] - start[1]).powi(2)).sqrt();
            let intervals = (length / target_spacing).ceil().max(1.0) as usize;
            let spacing = length / intervals as Real;
            for k in 0..=intervals {
                let w = k as Real / intervals as Real;
                b.tank_x.push(start[0] + w * (end[0] - start[0]));
                b.tank_y.push(start[1] + w * (end[1] - start[1]));
                b.tank_nx.push(normal[0]);
                b.tank_ny.push(normal[1]);
                b.spacing.push(spacing);
            }
        }
        let n = b.tank_x.len();
        b.x = vec![0.0; n];
        b.y = vec![0.0; n];
        b.nx = vec![0.0; n];
        b.ny = vec![0.0; n];
        b.place(&Pose::UPRIGHT);
        b
    }

    /// Number of boundary particles.
    pub fn len(&self) -> usize {
        self.tank_x.len()
    }

    /// True when there is no boundary particle.
    pub fn is_empty(&self) -> bool {
        self.tank_x.is_empty()
    }

    /// The repulsion of boundary particle `a` on a fluid particle at the earth point (x, y):
    /// the acceleration along a's normal n (m/s²) and the normal distance r⊥ (m), or `None`
    /// beyond the force's reach (|r⊥| ≥ 2h or r∥ ≥ Δp). eqs. (9)-(11).
    #[inline]
    pub fn repulsion(
        &self,
        force: &RepulsiveForce,
        a: usize,
        x: Real,
        y: Real,
    ) -> Option<(Real, Real)> {
        let (rx, ry) = (x - self.x[a], y - self.y[a]);
        let (nx, ny) = (self.nx[a], self.ny[a]);
        let normal = rx * nx + ry * ny;
        if normal <= -force.range() {
            return None;
        }
        let acceleration = force.acceleration(normal, rx * ny - ry * nx, self.spacing[a]);
        (acceleration != 0.0).then_some((acceleration, normal))
    }

    /// Moves the particles rigidly to `pose` (earth positions and normals).
    pub fn place(&mut self, pose: &Pose) {
        let rotation = pose.rotation();
        for k in 0..self.len() {
            let p = rotation.to_earth([self.tank_x[k], self.tank_y[k]]);
            let n = rotation.rotate([self.tank_nx[k], self.tank_ny[k]]);
            self.x[k] = p[0];
            self.y[k] = p[1];
            self.nx[k] = n[0];
            self.ny[k] = n[1];
        }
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_run_corner_to_corner_with_inward_normals() {
        let tank = TankShape {
            breadth: 0.64,
            height: 0.14,
            bottom_above_axis: 0.10,
        };
        let b = BoundaryParticles::for_tank(&tank, 0.003, false);
        // ceil(0.64/0.003) = 214 intervals, ceil(0.14/0.003) = 47: 2·215 + 2·48 particles.
        assert_eq!(b.len(), 2 * 215 + 2 * 48);
        for k in 0..b.len() {
            // Moving a little along the normal from a wall particle stays inside the tank.
            let (x, y) = (
                b.tank_x[k] + 1e-3 * b.tank_nx[k],
                b.tank_y[k] + 1e-3 * b.tank_ny[k],
            );
            assert!(
                x.abs() <= 0.32 + 1e-12 && (0.10 - 1e-12..=0.24 + 1e-12).contains(&y),
                "particle {k}"
            );
            assert!(b.spacing[k] <= 0.003);
        }
    }

    #[test]
    fn normals_stay_unit_and_rotate_with_a_swayed_rolled_tank() {
        let tank = TankShape {
            breadth: 0.6,
            height: 0.3,
            bottom_above_axis: -0.15,
        };
        let mut b = BoundaryParticles::for_tank(&tank, 0.01, false);
        let pose = Pose {
            angle: 0.1,
            offset: [0.05, -0.02],
            ..Pose::UPRIGHT
        };
        b.place(&pose);
        let (sin, cos) = (0.1 as Real).sin_cos();
        for k in 0..b.len() {
            // Directions only rotate: the sway and heave of the axis must not shift them.
            let (tx, ty) = (b.tank_nx[k], b.tank_ny[k]);
            assert!(
                (b.nx[k] - (cos * tx - sin * ty)).abs() < 1e-12,
                "particle {k}"
            );
            assert!(
                (b.ny[k] - (sin * tx + cos * ty)).abs() < 1e-12,
                "particle {k}"
            );
        }
    }

    #[test]
    fn a_particle_sliding_along_a_wall_feels_a_constant_force() {
        let tank = TankShape {
            breadth: 1.0,
            height: 0.5,
            bottom_above_axis: 0.0,
        };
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
}
