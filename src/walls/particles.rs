//! The wall particles' geometry, shared by every wall model: fixed tank-frame positions and
//! normals, moved rigidly with the tank.

use crate::geometry::TankShape;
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
}
