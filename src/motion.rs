//! Prescribed rigid motion of the tank about the roll axis (the origin of tank coordinates).
//! Boundary particles follow it rigidly; gravity stays fixed in the earth frame.

use crate::Real;
use std::f64::consts::PI;

/// Rigid pose of the tank at one instant: rotation about the roll axis, counter-clockwise positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Roll angle θ (rad).
    pub angle: Real,
    /// dθ/dt (rad/s).
    pub angular_velocity: Real,
}

impl Pose {
    /// The tank at rest, upright.
    pub const UPRIGHT: Pose = Pose {
        angle: 0.0,
        angular_velocity: 0.0,
    };

    /// Earth coordinates of a point given in tank coordinates.
    #[inline]
    pub fn to_earth(&self, tank: [Real; 2]) -> [Real; 2] {
        let (s, c) = self.angle.sin_cos();
        [c * tank[0] - s * tank[1], s * tank[0] + c * tank[1]]
    }

    /// Tank coordinates of a point given in earth coordinates.
    #[inline]
    pub fn to_tank(&self, earth: [Real; 2]) -> [Real; 2] {
        let (s, c) = self.angle.sin_cos();
        [c * earth[0] + s * earth[1], -s * earth[0] + c * earth[1]]
    }

    /// A fixed-angle rotation for transforming many points without recomputing sin and cos.
    pub fn rotation(&self) -> Rotation {
        let (sin, cos) = self.angle.sin_cos();
        Rotation { sin, cos }
    }
}

/// Rotation by a fixed angle, sin and cos precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation {
    sin: Real,
    cos: Real,
}

impl Rotation {
    /// Tank → earth.
    #[inline]
    pub fn to_earth(&self, p: [Real; 2]) -> [Real; 2] {
        [
            self.cos * p[0] - self.sin * p[1],
            self.sin * p[0] + self.cos * p[1],
        ]
    }

    /// Earth → tank.
    #[inline]
    pub fn to_tank(&self, p: [Real; 2]) -> [Real; 2] {
        [
            self.cos * p[0] + self.sin * p[1],
            -self.sin * p[0] + self.cos * p[1],
        ]
    }
}

/// Forced harmonic roll θ(t) = θ0 + θa s(t) sin(ωt) (conventions, with a static heel θ0), with
/// an optional smooth start s(t) = ½(1 − cos(π t / T_ramp)) for t < T_ramp and 1 afterwards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicRoll {
    /// Static heel θ0 (rad) about which the tank rolls; the tank holds it while settling.
    pub heel: Real,
    /// Roll amplitude θa (rad).
    pub amplitude: Real,
    /// Angular frequency ω (rad/s); 0 keeps the tank still.
    pub omega: Real,
    /// Duration of the smooth start (s); 0 starts abruptly.
    pub ramp_duration: Real,
}

impl HarmonicRoll {
    /// The roll of a case's `[motion]` section.
    pub fn of_case(case: &crate::case::Case) -> Self {
        Self {
            heel: case.motion.heel_deg.to_radians(),
            amplitude: case.roll_amplitude(),
            omega: case.motion.omega,
            ramp_duration: case.motion.ramp_periods * case.period(),
        }
    }

    /// Ramp factor s(t) and its derivative.
    fn ramp(&self, t: Real) -> (Real, Real) {
        if t <= 0.0 {
            (0.0, 0.0)
        } else if t >= self.ramp_duration {
            (1.0, 0.0)
        } else {
            let phase = PI * t / self.ramp_duration;
            (
                0.5 * (1.0 - phase.cos()),
                0.5 * PI / self.ramp_duration * phase.sin(),
            )
        }
    }

    /// Pose at time `t` (s); the tank is still at the heel angle for t ≤ 0.
    pub fn pose(&self, t: Real) -> Pose {
        if t <= 0.0 || self.omega == 0.0 {
            return Pose {
                angle: self.heel,
                angular_velocity: 0.0,
            };
        }
        let (s, ds) = self.ramp(t);
        let (sin, cos) = (self.omega * t).sin_cos();
        Pose {
            angle: self.heel + self.amplitude * s * sin,
            angular_velocity: self.amplitude * (ds * sin + s * self.omega * cos),
        }
    }

    /// Period 2π/ω (s).
    pub fn period(&self) -> Real {
        2.0 * PI / self.omega
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angular_velocity_is_the_derivative_of_the_angle() {
        let roll = HarmonicRoll {
            heel: 0.05,
            amplitude: 0.1,
            omega: 2.65,
            ramp_duration: 2.0,
        };
        let step = 1e-6;
        for k in 1..400 {
            let t = k as Real * 0.01 + 0.003;
            let fd = (roll.pose(t + step).angle - roll.pose(t - step).angle) / (2.0 * step);
            // Central difference error ~ step²·θ''' ≈ 1e-12·2: 1e-8 is ample.
            assert!((fd - roll.pose(t).angular_velocity).abs() < 1e-8, "t = {t}");
        }
    }

    #[test]
    fn rotation_is_counter_clockwise_and_invertible() {
        let pose = Pose {
            angle: 0.3,
            angular_velocity: 0.0,
        };
        // The left end of the bottom (x < 0) goes down for θ > 0.
        let left = pose.to_earth([-0.32, 0.1]);
        assert!(left[1] < 0.1);
        let back = pose.to_tank(left);
        assert!((back[0] + 0.32).abs() < 1e-15 && (back[1] - 0.1).abs() < 1e-15);
    }
}
