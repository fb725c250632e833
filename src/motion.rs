//! Prescribed rigid motion of the tank: rotation about the roll axis (the origin of tank
//! coordinates) and translation of that axis (sway along x, heave along y). Boundary particles
//! follow it rigidly; gravity stays fixed in the earth frame.

use crate::Real;
use std::f64::consts::PI;

/// Rigid pose of the tank at one instant: rotation about the roll axis, counter-clockwise
/// positive, and the earth position of the roll axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Roll angle θ (rad).
    pub angle: Real,
    /// dθ/dt (rad/s).
    pub angular_velocity: Real,
    /// Earth position of the roll axis (m): sway along x, heave along y.
    pub offset: [Real; 2],
    /// Velocity of the roll axis (m/s).
    pub velocity: [Real; 2],
}

impl Pose {
    /// The tank at rest, upright, its roll axis at the earth origin.
    pub const UPRIGHT: Pose = Pose {
        angle: 0.0,
        angular_velocity: 0.0,
        offset: [0.0, 0.0],
        velocity: [0.0, 0.0],
    };

    /// The tank at rest, rolled by `angle` about the axis at the earth origin.
    pub fn tilted(angle: Real) -> Pose {
        Pose {
            angle,
            ..Pose::UPRIGHT
        }
    }

    /// Earth coordinates of a point given in tank coordinates.
    #[inline]
    pub fn to_earth(&self, tank: [Real; 2]) -> [Real; 2] {
        self.rotation().to_earth(tank)
    }

    /// Tank coordinates of a point given in earth coordinates.
    #[inline]
    pub fn to_tank(&self, earth: [Real; 2]) -> [Real; 2] {
        self.rotation().to_tank(earth)
    }

    /// A fixed pose for transforming many points without recomputing sin and cos.
    pub fn rotation(&self) -> Rotation {
        let (sin, cos) = self.angle.sin_cos();
        Rotation {
            sin,
            cos,
            offset: self.offset,
        }
    }
}

/// A pose's rotation (sin and cos precomputed) and translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation {
    sin: Real,
    cos: Real,
    offset: [Real; 2],
}

impl Rotation {
    /// Tank → earth, for points.
    #[inline]
    pub fn to_earth(&self, p: [Real; 2]) -> [Real; 2] {
        let [x, y] = self.rotate(p);
        [x + self.offset[0], y + self.offset[1]]
    }

    /// Earth → tank, for points.
    #[inline]
    pub fn to_tank(&self, p: [Real; 2]) -> [Real; 2] {
        let (x, y) = (p[0] - self.offset[0], p[1] - self.offset[1]);
        [self.cos * x + self.sin * y, -self.sin * x + self.cos * y]
    }

    /// Tank → earth, for directions (no translation).
    #[inline]
    pub fn rotate(&self, p: [Real; 2]) -> [Real; 2] {
        [
            self.cos * p[0] - self.sin * p[1],
            self.sin * p[0] + self.cos * p[1],
        ]
    }
}

/// A degree of freedom of the tank motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    /// Rotation about the roll axis (amplitude in rad inside, degrees in case files).
    Roll,
    /// Horizontal translation (m).
    Sway,
    /// Vertical translation (m).
    Heave,
}

impl std::str::FromStr for Dof {
    type Err = String;

    /// The case-file spelling (`Dof::name`).
    fn from_str(text: &str) -> Result<Self, String> {
        Dof::ALL
            .into_iter()
            .find(|d| d.name() == text)
            .ok_or_else(|| format!("`{text}`: expected roll, sway or heave"))
    }
}

impl Dof {
    /// The case-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            Dof::Roll => "roll",
            Dof::Sway => "sway",
            Dof::Heave => "heave",
        }
    }

    /// Every degree of freedom.
    pub const ALL: [Dof; 3] = [Dof::Roll, Dof::Sway, Dof::Heave];

    /// This degree of freedom's coordinate in `pose`: the angle (rad) or the axis' x or y (m).
    pub fn of(self, pose: &Pose) -> Real {
        match self {
            Dof::Roll => pose.angle,
            Dof::Sway => pose.offset[0],
            Dof::Heave => pose.offset[1],
        }
    }

    /// The rate of that coordinate in `pose` (rad/s or m/s).
    pub fn rate_of(self, pose: &Pose) -> Real {
        match self {
            Dof::Roll => pose.angular_velocity,
            Dof::Sway => pose.velocity[0],
            Dof::Heave => pose.velocity[1],
        }
    }
}

/// One harmonic component a·sin(ωt + φ) of the motion along `dof`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicComponent {
    /// Degree of freedom.
    pub dof: Dof,
    /// Amplitude a (rad for roll, m for sway and heave).
    pub amplitude: Real,
    /// Angular frequency ω (rad/s).
    pub omega: Real,
    /// Phase φ (rad).
    pub phase: Real,
}

/// A motion given as a table of (t, x, y, θ) samples, linearly interpolated (velocities are the
/// slopes of the segments); held at the first and last samples outside the table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotionTable {
    /// Times (s), increasing.
    pub times: Vec<Real>,
    /// Sway x (m).
    pub x: Vec<Real>,
    /// Heave y (m).
    pub y: Vec<Real>,
    /// Roll angle (rad).
    pub angle: Vec<Real>,
}

impl MotionTable {
    /// Parses a CSV of `t_s,x_m,y_m,angle_deg` (header line and `#` comments allowed).
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let rows = crate::csv::read_number_rows(text, &[0, 1, 2, 3], "t_s, x_m, y_m, angle_deg")?;
        let mut table = MotionTable::default();
        for (k, row) in rows.iter().enumerate() {
            if let Some(&last) = table.times.last() {
                if row[0] <= last {
                    return Err(format!(
                        "row {}: time {} does not increase (previous {last})",
                        k + 1,
                        row[0]
                    ));
                }
            }
            table.times.push(row[0]);
            table.x.push(row[1]);
            table.y.push(row[2]);
            table.angle.push(row[3].to_radians());
        }
        if table.times.len() < 2 {
            return Err("the motion table needs at least two rows".into());
        }
        Ok(table)
    }

    /// Position (x, y, θ) and velocity at time `t`.
    pub fn sample(&self, t: Real) -> ([Real; 3], [Real; 3]) {
        let n = self.times.len();
        let at = |k: usize| [self.x[k], self.y[k], self.angle[k]];
        if t <= self.times[0] {
            return (at(0), [0.0; 3]);
        }
        if t >= self.times[n - 1] {
            return (at(n - 1), [0.0; 3]);
        }
        let k = self.times.partition_point(|&s| s <= t).clamp(1, n - 1);
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let w = (t - t0) / (t1 - t0);
        let (a, b) = (at(k - 1), at(k));
        let position = [0, 1, 2].map(|i| a[i] + w * (b[i] - a[i]));
        let velocity = [0, 1, 2].map(|i| (b[i] - a[i]) / (t1 - t0));
        (position, velocity)
    }

    /// Acceleration (ẍ, ÿ, θ̈) at time `t`: the table's velocity is piecewise constant, so this
    /// is a centred difference, the slope of the velocity interpolated linearly between the
    /// midpoints of the segments around t (zero outside the table and on its end segments'
    /// outer halves).
    pub fn acceleration(&self, t: Real) -> [Real; 3] {
        let n = self.times.len();
        if n < 3 || t <= self.times[0] || t >= self.times[n - 1] {
            return [0.0; 3];
        }
        let at = |k: usize| [self.x[k], self.y[k], self.angle[k]];
        let mid = |k: usize| 0.5 * (self.times[k - 1] + self.times[k]);
        let slope = |k: usize| {
            let (a, b) = (at(k - 1), at(k));
            let dt = self.times[k] - self.times[k - 1];
            [0, 1, 2].map(|i| (b[i] - a[i]) / dt)
        };
        // Segment k runs from times[k-1] to times[k]; the midpoints around t bracket it.
        let k = self.times.partition_point(|&s| s <= t).clamp(1, n - 1);
        let (first, second) = if t < mid(k) { (k - 1, k) } else { (k, k + 1) };
        if first < 1 || second > n - 1 {
            return [0.0; 3];
        }
        let (v0, v1) = (slope(first), slope(second));
        let span = mid(second) - mid(first);
        [0, 1, 2].map(|i| (v1[i] - v0[i]) / span)
    }
}

/// One step of a roll computed as it goes (the ship's roll equation coupled to the liquid,
/// `ship::coupled`): the cubic Hermite polynomial through the angles and rates at the step's
/// two ends, θ(t0) = θ0, θ̇(t0) = ω0, θ(t1) = θ1, θ̇(t1) = ω1 (e.g. Burden & Faires,
/// *Numerical Analysis*, section 3.4, Hermite interpolation). Its angle, rate and angular
/// acceleration are the polynomial's at any t (meant for t in [t0, t1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollSegment {
    /// Start t0 (s).
    pub start: Real,
    /// End t1 (s), after t0.
    pub end: Real,
    /// θ0, θ1 (rad).
    pub angles: [Real; 2],
    /// θ̇0, θ̇1 (rad/s).
    pub rates: [Real; 2],
}

impl RollSegment {
    /// Angle, rate and angular acceleration at t: with s = (t − t0)/Δ, Δ = t1 − t0,
    /// θ = h00 θ0 + h10 Δ ω0 + h01 θ1 + h11 Δ ω1 (the cubic Hermite basis h00 = 2s³ − 3s² + 1,
    /// h10 = s³ − 2s² + s, h01 = −2s³ + 3s², h11 = s³ − s²) and its derivatives.
    pub fn at(&self, t: Real) -> (Real, Real, Real) {
        let span = self.end - self.start;
        let s = (t - self.start) / span;
        let [a0, a1] = self.angles;
        let [m0, m1] = [self.rates[0] * span, self.rates[1] * span];
        let (s2, s3) = (s * s, s * s * s);
        let angle = (2.0 * s3 - 3.0 * s2 + 1.0) * a0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * a1
            + (s3 - s2) * m1;
        let slope = (6.0 * s2 - 6.0 * s) * a0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * a1
            + (3.0 * s2 - 2.0 * s) * m1;
        let curvature = (12.0 * s - 6.0) * a0
            + (6.0 * s - 4.0) * m0
            + (-12.0 * s + 6.0) * a1
            + (6.0 * s - 2.0) * m1;
        (angle, slope / span, curvature / (span * span))
    }
}

/// The smooth end of a motion's harmonic components: their envelope is multiplied by
/// r(t) = 1 − (10u³ − 15u⁴ + 6u⁵), u = (t − start)/duration clamped to [0, 1], the quintic
/// "smootherstep" whose first and second derivatives vanish at both ends (Perlin 2002,
/// "Improving noise", SIGGRAPH). The angle, rate and angular acceleration of a harmonic roll
/// therefore stay continuous through the stop whatever its phase, and the tank is still from
/// `start + duration` on. The dummy walls read the motion's analytic acceleration, so a stop
/// with a jump in θ̈ (a table, or a cosine step not at a zero of sin ωt) would kick the liquid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// When the step-down starts (s).
    pub start: Real,
    /// How long it takes (s), positive.
    pub duration: Real,
}

impl Stop {
    /// r(t), r'(t) and r''(t).
    pub fn factor(&self, t: Real) -> (Real, Real, Real) {
        let u = (t - self.start) / self.duration;
        if u <= 0.0 {
            return (1.0, 0.0, 0.0);
        }
        if u >= 1.0 {
            return (0.0, 0.0, 0.0);
        }
        let d = self.duration;
        let value = 1.0 - u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let slope = -30.0 * u * u * (1.0 - u) * (1.0 - u) / d;
        let curvature = -60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (d * d);
        (value, slope, curvature)
    }
}

/// The prescribed motion: a static heel θ0 plus harmonic components (roll, sway, heave, each
/// with its amplitude, frequency and phase) ramped in by s(t) = ½(1 − cos(π t / T_ramp)) and
/// optionally ramped out (`Stop`), plus an optional table, plus an optional roll segment. The
/// tank is still at its heel for t ≤ 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TankMotion {
    /// Static heel θ0 (rad).
    pub heel: Real,
    /// Harmonic components.
    pub components: Vec<HarmonicComponent>,
    /// Duration of the smooth start (s); 0 starts abruptly.
    pub ramp_duration: Real,
    /// A tabulated motion added to the rest (not ramped).
    pub table: Option<MotionTable>,
    /// A roll step computed as the run goes (`RollSegment`), added to the rest (not ramped).
    pub segment: Option<RollSegment>,
    /// The smooth end of the harmonic components (a free decay after a forced roll); none
    /// keeps them going.
    pub stop: Option<Stop>,
    /// Horizontal distance e (m) from the roll axis to the tank's centreline, in the tank's
    /// axes (`tank.lateral_offset`). Tank coordinates stay centred on the tank: their origin is
    /// the point at the axis' height below the centreline, which the roll carries round the
    /// axis on a circle of radius e, so `Pose::offset` is that point and `roll_axis` the axis.
    pub lateral_offset: Real,
}

impl TankMotion {
    /// The conventions' forced roll θ(t) = θa s(t) sin(ωt) with a heel θ0.
    pub fn roll(heel: Real, amplitude: Real, omega: Real, ramp_duration: Real) -> Self {
        Self {
            heel,
            components: vec![HarmonicComponent {
                dof: Dof::Roll,
                amplitude,
                omega,
                phase: 0.0,
            }],
            ramp_duration,
            table: None,
            segment: None,
            stop: None,
            lateral_offset: 0.0,
        }
    }

    /// The pose of the roll axis itself in `pose` (its earth position and velocity), the
    /// tank origin's less the lateral offset's circle: offset − e (cos θ, sin θ), velocity
    /// − θ̇ e (−sin θ, cos θ). The moments are taken about it, and a sway or heave is read
    /// from it (`Dof::of`).
    pub fn axis_pose(&self, pose: &Pose) -> Pose {
        if self.lateral_offset == 0.0 {
            return *pose;
        }
        let (sin, cos) = pose.angle.sin_cos();
        let e = self.lateral_offset;
        Pose {
            offset: [pose.offset[0] - e * cos, pose.offset[1] - e * sin],
            velocity: [
                pose.velocity[0] + e * sin * pose.angular_velocity,
                pose.velocity[1] - e * cos * pose.angular_velocity,
            ],
            ..*pose
        }
    }

    /// Earth position of the roll axis in `pose` (`axis_pose`).
    pub fn roll_axis(&self, pose: &Pose) -> [Real; 2] {
        self.axis_pose(pose).offset
    }

    /// Adds the lateral offset's circle to a pose about the axis: the tank origin at
    /// axis + e (cos θ, sin θ), moving at θ̇ e (−sin θ, cos θ).
    fn carry_round_the_axis(&self, pose: &mut Pose) {
        if self.lateral_offset == 0.0 {
            return;
        }
        let (sin, cos) = pose.angle.sin_cos();
        let e = self.lateral_offset;
        pose.offset[0] += e * cos;
        pose.offset[1] += e * sin;
        pose.velocity[0] -= e * sin * pose.angular_velocity;
        pose.velocity[1] += e * cos * pose.angular_velocity;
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

    /// Ramp factor's second derivative s''(t).
    fn ramp_curvature(&self, t: Real) -> Real {
        if t <= 0.0 || t >= self.ramp_duration {
            0.0
        } else {
            let rate = PI / self.ramp_duration;
            0.5 * rate * rate * (rate * t).cos()
        }
    }

    /// The harmonic components' envelope and its first two derivatives at t > 0: the ramp s(t)
    /// times the stop's r(t) when there is one (the product rule).
    fn envelope(&self, t: Real) -> (Real, Real, Real) {
        let (s, ds, dds) = if self.ramp_duration > 0.0 {
            let (s, ds) = self.ramp(t);
            (s, ds, self.ramp_curvature(t))
        } else {
            (1.0, 0.0, 0.0)
        };
        match &self.stop {
            None => (s, ds, dds),
            Some(stop) => {
                let (r, dr, ddr) = stop.factor(t);
                (s * r, ds * r + s * dr, dds * r + 2.0 * ds * dr + s * ddr)
            }
        }
    }

    /// The rigid motion's accelerations at time `t` (s): the roll axis' (ẍ, ÿ) (m/s²) and the
    /// angular acceleration θ̈ (rad/s²). Analytic for the ramped harmonic components
    /// (d²/dt² of a·s(t)·sin(ωt + φ) = a(s'' sin + 2 s' ω cos − s ω² sin)); for a table, the
    /// centred difference of its velocity (`MotionTable::acceleration`). Zero for t ≤ 0, where
    /// the tank is still.
    pub fn acceleration(&self, t: Real) -> ([Real; 2], Real) {
        let (mut axis, mut angular) = ([0.0; 2], 0.0);
        if t <= 0.0 {
            return (axis, angular);
        }
        let (s, ds, dds) = self.envelope(t);
        for c in &self.components {
            if c.omega == 0.0 || c.amplitude == 0.0 {
                continue;
            }
            let (sin, cos) = (c.omega * t + c.phase).sin_cos();
            let value =
                c.amplitude * (dds * sin + 2.0 * ds * c.omega * cos - s * c.omega * c.omega * sin);
            match c.dof {
                Dof::Roll => angular += value,
                Dof::Sway => axis[0] += value,
                Dof::Heave => axis[1] += value,
            }
        }
        if let Some(table) = &self.table {
            let a = table.acceleration(t);
            axis[0] += a[0];
            axis[1] += a[1];
            angular += a[2];
        }
        if let Some(segment) = &self.segment {
            angular += segment.at(t).2;
        }
        if self.lateral_offset != 0.0 {
            // d²/dt² of e (cos θ, sin θ): the tank origin's tangential and centripetal terms.
            let pose = self.pose_after_start(t);
            let (sin, cos) = pose.angle.sin_cos();
            let (e, rate) = (self.lateral_offset, pose.angular_velocity);
            axis[0] += e * (-sin * angular - cos * rate * rate);
            axis[1] += e * (cos * angular - sin * rate * rate);
        }
        (axis, angular)
    }

    /// Pose at time `t` (s), with exact (analytic) velocities for the harmonic part. Before the
    /// start (t ≤ 0) the tank rests where the motion starts, e.g. at x = A for a sway A cos ωt.
    pub fn pose(&self, t: Real) -> Pose {
        if t <= 0.0 {
            let start = self.pose_after_start(0.0);
            return Pose {
                angular_velocity: 0.0,
                velocity: [0.0, 0.0],
                ..start
            };
        }
        self.pose_after_start(t)
    }

    fn pose_after_start(&self, t: Real) -> Pose {
        let mut pose = Pose::tilted(self.heel);
        let (s, ds, _) = self.envelope(t);
        for c in &self.components {
            if c.omega == 0.0 || c.amplitude == 0.0 {
                continue;
            }
            let (sin, cos) = (c.omega * t + c.phase).sin_cos();
            let value = c.amplitude * s * sin;
            let rate = c.amplitude * (ds * sin + s * c.omega * cos);
            match c.dof {
                Dof::Roll => {
                    pose.angle += value;
                    pose.angular_velocity += rate;
                }
                Dof::Sway => {
                    pose.offset[0] += value;
                    pose.velocity[0] += rate;
                }
                Dof::Heave => {
                    pose.offset[1] += value;
                    pose.velocity[1] += rate;
                }
            }
        }
        if let Some(table) = &self.table {
            let (p, v) = table.sample(t);
            pose.offset[0] += p[0];
            pose.offset[1] += p[1];
            pose.angle += p[2];
            pose.velocity[0] += v[0];
            pose.velocity[1] += v[1];
            pose.angular_velocity += v[2];
        }
        if let Some(segment) = &self.segment {
            let (angle, rate, _) = segment.at(t);
            pose.angle += angle;
            pose.angular_velocity += rate;
        }
        self.carry_round_the_axis(&mut pose);
        pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_roll_segment_meets_its_ends_and_its_derivatives_agree() {
        let segment = RollSegment {
            start: 0.3,
            end: 0.3 + 2e-3,
            angles: [0.05, 0.0512],
            rates: [0.55, 0.65],
        };
        let (a0, r0, _) = segment.at(segment.start);
        let (a1, r1, _) = segment.at(segment.end);
        // 1e-15: the basis is exact at s = 0 and 1, up to rounding of the angles ~0.05.
        assert!((a0 - 0.05).abs() < 1e-15 && (a1 - 0.0512).abs() < 1e-15);
        // Rates are multiplied by the span and divided back: rounding ~1e-15 relative.
        assert!((r0 - 0.55).abs() < 1e-12 && (r1 - 0.65).abs() < 1e-12);
        let step = 1e-7;
        for k in 1..10 {
            let t = segment.start + k as Real * 2e-4;
            let (b, a) = (segment.at(t + step), segment.at(t - step));
            let (_, rate, curvature) = segment.at(t);
            // Central differences of a cubic: the rate's exact but for rounding, 1e-17/1e-7;
            // the acceleration's error step² θ'''' = 0 plus rounding of the rate ~1e-16/1e-7.
            assert!(((b.0 - a.0) / (2.0 * step) - rate).abs() < 1e-8, "t = {t}");
            assert!(
                ((b.1 - a.1) / (2.0 * step) - curvature).abs() < 1e-5,
                "t = {t}"
            );
        }
        // Its pose and acceleration enter the motion.
        let motion = TankMotion {
            segment: Some(segment),
            ..TankMotion::default()
        };
        let t = segment.start + 1e-3;
        assert_eq!(motion.pose(t).angle, segment.at(t).0);
        assert_eq!(motion.acceleration(t).1, segment.at(t).2);
    }

    #[test]
    fn a_stopped_roll_keeps_angle_rate_and_acceleration_continuous_and_then_rests() {
        let omega = 2.65;
        let period = 2.0 * PI / omega;
        // The stop starts off a zero of sin ωt on purpose: continuity must not rest on the phase.
        let stop = Stop {
            start: 3.3 * period,
            duration: 0.5 * period,
        };
        let motion = TankMotion {
            stop: Some(stop),
            ..TankMotion::roll(0.0, 0.1, omega, period)
        };
        let free = TankMotion::roll(0.0, 0.1, omega, period);
        // Before the stop the motion is the unstopped one, bit for bit.
        let before = stop.start - 1e-3;
        assert_eq!(motion.pose(before), free.pose(before));
        assert_eq!(motion.acceleration(before), free.acceleration(before));
        let step = 1e-6;
        for k in 0..=40 {
            let t = stop.start + (k as Real / 40.0 - 0.05) * stop.duration * 1.1;
            let (b, a) = (motion.pose(t + step), motion.pose(t - step));
            let (_, angular) = motion.acceleration(t);
            let rate = motion.pose(t).angular_velocity;
            // Central differences: error step² θ‴/6 ~ 1e-12 × 1e3 plus rounding 1e-17/1e-6;
            // 1e-6 rad/s and 1e-4 rad/s² hold with margin and catch a missing product-rule
            // term (each ~0.1 ω / T_stop ~ 0.2).
            assert!(
                ((b.angle - a.angle) / (2.0 * step) - rate).abs() < 1e-6,
                "t = {t}"
            );
            let difference = (b.angular_velocity - a.angular_velocity) / (2.0 * step);
            assert!((difference - angular).abs() < 1e-4, "t = {t}");
        }
        // Across both ends of the step-down the angle, rate and acceleration do not jump.
        for edge in [stop.start, stop.start + stop.duration] {
            let (b, a) = (motion.pose(edge + 1e-9), motion.pose(edge - 1e-9));
            let (ab, aa) = (
                motion.acceleration(edge + 1e-9).1,
                motion.acceleration(edge - 1e-9).1,
            );
            // Over 2e-9 s the changes are θ̇, θ̈ and θ‴ times 2e-9: all below 1e-6.
            assert!((b.angle - a.angle).abs() < 1e-7, "{edge}");
            assert!(
                (b.angular_velocity - a.angular_velocity).abs() < 1e-7,
                "{edge}"
            );
            assert!((ab - aa).abs() < 1e-6, "{edge}");
        }
        let after = stop.start + stop.duration + 0.1;
        assert_eq!(motion.pose(after).angle, 0.0);
        assert_eq!(motion.pose(after).angular_velocity, 0.0);
        assert_eq!(motion.acceleration(after).1, 0.0);
    }

    fn mixed() -> TankMotion {
        let mut motion = TankMotion::roll(0.05, 0.1, 2.65, 2.0);
        motion.components.push(HarmonicComponent {
            dof: Dof::Sway,
            amplitude: 0.03,
            omega: 4.8,
            phase: 0.7,
        });
        motion.components.push(HarmonicComponent {
            dof: Dof::Heave,
            amplitude: 0.01,
            omega: 1.3,
            phase: -0.4,
        });
        motion
    }

    /// `mixed`, and the same with the tank 0.4 m off the axis.
    fn mixed_and_offset() -> [TankMotion; 2] {
        let offset = TankMotion {
            lateral_offset: 0.4,
            ..mixed()
        };
        [mixed(), offset]
    }

    #[test]
    fn an_offset_tank_turns_round_the_fixed_axis() {
        let mut motion = TankMotion::roll(0.0, 0.1, 2.65, 1.0);
        motion.lateral_offset = -0.3;
        for k in 0..200 {
            let pose = motion.pose(k as Real * 0.013);
            // The axis stays where it is and the tank origin on the circle of radius |e| round
            // it, at the roll angle (rounding only: 1e-15).
            let axis = motion.roll_axis(&pose);
            assert!(axis[0].abs() < 1e-15 && axis[1].abs() < 1e-15, "{axis:?}");
            // And it does not move (velocities ~0.3 m/s: rounding 1e-16).
            let still = motion.axis_pose(&pose).velocity;
            assert!(
                still[0].abs() < 1e-15 && still[1].abs() < 1e-15,
                "{still:?}"
            );
            let along = pose.to_earth([0.3, 0.0]);
            assert!(
                along[0].abs() < 1e-15 && along[1].abs() < 1e-15,
                "{along:?}"
            );
        }
    }

    #[test]
    fn velocities_are_the_derivatives_of_the_positions() {
        for motion in mixed_and_offset() {
            check_velocities(&motion);
        }
    }

    fn check_velocities(motion: &TankMotion) {
        let step = 1e-6;
        for k in 1..400 {
            // Off the ramp's end (t = 2), where the second derivative jumps.
            let t = k as Real * 0.01 + 0.003;
            let (a, b, p) = (motion.pose(t - step), motion.pose(t + step), motion.pose(t));
            // Central difference error ~ step²·x''' ≈ 1e-12·(ω³ a ≈ 3): 1e-8 is ample.
            assert!(((b.angle - a.angle) / (2.0 * step) - p.angular_velocity).abs() < 1e-8);
            for i in 0..2 {
                let fd = (b.offset[i] - a.offset[i]) / (2.0 * step);
                assert!((fd - p.velocity[i]).abs() < 1e-8, "t = {t}, axis {i}");
            }
        }
    }

    #[test]
    fn accelerations_are_the_derivatives_of_the_velocities() {
        for motion in mixed_and_offset() {
            check_accelerations(&motion);
        }
        check_tabulated_accelerations(&mixed());
    }

    fn check_accelerations(motion: &TankMotion) {
        let step = 1e-6;
        for k in 1..400 {
            // Off the ramp's end (t = 2), where the second derivative jumps.
            let t = k as Real * 0.01 + 0.003;
            let (a, b) = (motion.pose(t - step), motion.pose(t + step));
            let (axis, angular) = motion.acceleration(t);
            // Central difference error ~ step²·x'''' ≈ 1e-12·(ω⁴ a ≈ 16): 1e-6 is ample
            // beside the rounding of velocities ~1 over 2e-6 (1e-10).
            let fd = (b.angular_velocity - a.angular_velocity) / (2.0 * step);
            assert!((fd - angular).abs() < 1e-6, "t = {t}: {fd} vs {angular}");
            for (i, exact) in axis.into_iter().enumerate() {
                let fd = (b.velocity[i] - a.velocity[i]) / (2.0 * step);
                assert!((fd - exact).abs() < 1e-6, "t = {t}, axis {i}");
            }
        }
    }

    fn check_tabulated_accelerations(motion: &TankMotion) {
        // A table sampled from the same motion gives the same accelerations to its
        // discretisation: a centred difference over 1 ms errs by ~(1 ms)²·x''''/6 ≈ 3e-6.
        let mut table = MotionTable::default();
        for k in 0..=6000 {
            let t = k as Real * 1e-3;
            let p = motion.pose(t);
            table.times.push(t);
            table.x.push(p.offset[0]);
            table.y.push(p.offset[1]);
            table.angle.push(p.angle - motion.heel);
        }
        let tabulated = TankMotion {
            table: Some(table),
            ..TankMotion::default()
        };
        for k in 1..500 {
            let t = k as Real * 0.0101 + 0.0003;
            if (t - 2.0).abs() < 0.005 {
                // The ramp ends at t = 2, where the exact second derivative jumps.
                continue;
            }
            let (exact, angular) = motion.acceleration(t);
            let (from_table, table_angular) = tabulated.acceleration(t);
            // Linear interpolation of the position gives a midpoint-slope error ~dt²x'''/24,
            // whose centred difference adds ~dt·x''''/12 ≈ 2e-3 (x'''' ≈ ω⁴ a ≈ 16 for the sway).
            assert!((angular - table_angular).abs() < 1e-2, "t = {t}");
            assert!((exact[0] - from_table[0]).abs() < 1e-2, "t = {t}");
        }
    }

    #[test]
    fn a_table_of_a_harmonic_motion_gives_the_same_trajectory() {
        let harmonic = mixed();
        let mut table = MotionTable::default();
        let dt = 1e-3;
        for k in 0..=6000 {
            let t = k as Real * dt;
            let p = harmonic.pose(t);
            table.times.push(t);
            table.x.push(p.offset[0]);
            table.y.push(p.offset[1]);
            table.angle.push(p.angle - harmonic.heel);
        }
        let tabulated = TankMotion {
            heel: harmonic.heel,
            components: Vec::new(),
            ramp_duration: 0.0,
            table: Some(table),
            segment: None,
            stop: None,
            lateral_offset: 0.0,
        };
        for k in 1..590 {
            let t = k as Real * 0.0101;
            let (a, b) = (harmonic.pose(t), tabulated.pose(t));
            // Linear interpolation error ≤ dt²/8·max|x''|: for the ramped roll |θ''| reaches
            // θa(s'' + 2s'ω + ω²) ≈ 1.3 rad/s², so 1.6e-7 rad; sway and heave stay below 1e-7 m.
            assert!((a.angle - b.angle).abs() < 2e-7, "t = {t}");
            assert!((a.offset[0] - b.offset[0]).abs() < 1e-7, "t = {t}");
            assert!((a.offset[1] - b.offset[1]).abs() < 1e-7, "t = {t}");
            // Segment slopes approximate the velocity to dt·max|x''|/2.
            assert!((a.velocity[0] - b.velocity[0]).abs() < 1e-3, "t = {t}");
        }
    }

    #[test]
    fn rotation_is_counter_clockwise_about_the_moving_axis_and_invertible() {
        let pose = Pose {
            angle: 0.3,
            offset: [0.1, -0.02],
            ..Pose::UPRIGHT
        };
        // The left end of the bottom (x < 0) goes down for θ > 0.
        let left = Pose::tilted(0.3).to_earth([-0.32, 0.1]);
        assert!(left[1] < 0.1);
        let earth = pose.to_earth([-0.32, 0.1]);
        assert!((earth[0] - left[0] - 0.1).abs() < 1e-15);
        let back = pose.to_tank(earth);
        assert!((back[0] + 0.32).abs() < 1e-15 && (back[1] - 0.1).abs() < 1e-15);
    }

    #[test]
    fn motion_table_refuses_bad_rows() {
        assert!(MotionTable::from_csv("t,x,y,a\n0,0,0,0\n1,0,0,1\n").is_ok());
        let err = MotionTable::from_csv("t,x,y,a\n0,0,0,0\n0,0,0,1\n").unwrap_err();
        assert!(err.contains("row 2"), "{err}");
        assert!(MotionTable::from_csv("0,0,0,nan\n1,0,0,0\n").is_err());
    }
}
