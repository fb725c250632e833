//! Exact hydrostatics of a statically tilted rectangular tank: the liquid region is the tank
//! polygon clipped by a level free surface. Gives the quasi-static moment (conventions) and the
//! reference of the tilted-tank test.

use crate::motion::Pose;
use crate::Real;

/// Area (m²) and centroid (m) of a simple polygon (shoelace formula).
pub fn area_and_centroid(polygon: &[[Real; 2]]) -> (Real, [Real; 2]) {
    let mut area2 = 0.0;
    let (mut cx, mut cy) = (0.0, 0.0);
    for k in 0..polygon.len() {
        let p = polygon[k];
        let q = polygon[(k + 1) % polygon.len()];
        let cross = p[0] * q[1] - q[0] * p[1];
        area2 += cross;
        cx += (p[0] + q[0]) * cross;
        cy += (p[1] + q[1]) * cross;
    }
    if area2.abs() < Real::MIN_POSITIVE {
        return (0.0, [0.0, 0.0]);
    }
    (0.5 * area2, [cx / (3.0 * area2), cy / (3.0 * area2)])
}

/// The part of a convex polygon below the horizontal line y = `level` (Sutherland-Hodgman).
pub fn clip_below(polygon: &[[Real; 2]], level: Real) -> Vec<[Real; 2]> {
    let mut out = Vec::with_capacity(polygon.len() + 2);
    for k in 0..polygon.len() {
        let p = polygon[k];
        let q = polygon[(k + 1) % polygon.len()];
        let (p_in, q_in) = (p[1] <= level, q[1] <= level);
        if p_in {
            out.push(p);
        }
        if p_in != q_in {
            let w = (level - p[1]) / (q[1] - p[1]);
            out.push([p[0] + w * (q[0] - p[0]), level]);
        }
    }
    out
}

/// A rectangular tank in tank coordinates: x in [−B/2, B/2], y in [d, d + H] (conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TankShape {
    /// Breadth B (m).
    pub breadth: Real,
    /// Height H (m).
    pub height: Real,
    /// Distance d from the roll axis up to the tank bottom (m); may be negative.
    pub bottom_above_axis: Real,
}

impl TankShape {
    /// Corners counter-clockwise in tank coordinates.
    pub fn corners(&self) -> [[Real; 2]; 4] {
        let (l, r) = (-0.5 * self.breadth, 0.5 * self.breadth);
        let (b, t) = (self.bottom_above_axis, self.bottom_above_axis + self.height);
        [[l, b], [r, b], [r, t], [l, t]]
    }

    /// Corners in the earth frame for a tank in pose `pose`.
    pub fn corners_in(&self, pose: &Pose) -> [[Real; 2]; 4] {
        self.corners().map(|c| pose.to_earth(c))
    }

    /// The liquid region (earth frame) of area `liquid_area` at rest in the tank tilted by `angle`:
    /// the tilted rectangle clipped by the level that encloses that area (bisection to 1e-14 m).
    pub fn liquid_polygon(&self, angle: Real, liquid_area: Real) -> Vec<[Real; 2]> {
        let pose = Pose::tilted(angle);
        let corners = self.corners_in(&pose);
        let mut low = corners.iter().map(|c| c[1]).fold(Real::INFINITY, Real::min);
        let mut high = corners
            .iter()
            .map(|c| c[1])
            .fold(Real::NEG_INFINITY, Real::max);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if area_and_centroid(&clip_below(&corners, mid)).0 < liquid_area {
                low = mid;
            } else {
                high = mid;
            }
            if high - low < 1e-14 {
                break;
            }
        }
        clip_below(&corners, 0.5 * (low + high))
    }

    /// Moment per unit width (N·m/m) about the roll axis of the weight of liquid of density
    /// `density` and area `liquid_area`, at rest in the tank tilted by `angle`: −ρ g A x_c,
    /// positive counter-clockwise (conventions: it has the sign of θ).
    pub fn static_moment(&self, angle: Real, liquid_area: Real, density: Real) -> Real {
        let (area, centroid) = area_and_centroid(&self.liquid_polygon(angle, liquid_area));
        -density * crate::GRAVITY * area * centroid[0]
    }

    /// Quasi-static first-harmonic amplitude (N·m/m): the first harmonic of the static moment
    /// over θ = θa sin(s), s ∈ [0, 2π) (conventions), by the midpoint rule on 2048 points.
    pub fn quasi_static_amplitude(
        &self,
        roll_amplitude: Real,
        liquid_area: Real,
        density: Real,
    ) -> Real {
        sine_harmonic(|s| self.static_moment(roll_amplitude * s.sin(), liquid_area, density))
    }

    /// Quasi-static first-harmonic amplitude (N·m/m) under a sway x = A sin(s) of acceleration
    /// amplitude `acceleration` = A ω²: the liquid at rest under the apparent gravity (−ẍ, −g)
    /// of the translating tank, i.e. the static moment of the tank heeled by atan(ẍ/g) under
    /// gravity g√(1 + (ẍ/g)²) (equivalence of the two frames). The moment is in antiphase with
    /// the displacement; the amplitude returned is positive.
    pub fn quasi_static_sway_amplitude(
        &self,
        acceleration: Real,
        liquid_area: Real,
        density: Real,
    ) -> Real {
        -sine_harmonic(|s| {
            let ratio = -acceleration * s.sin() / crate::GRAVITY;
            (1.0 + ratio * ratio).sqrt() * self.static_moment(ratio.atan(), liquid_area, density)
        })
    }
}

/// (1/π) ∫₀^2π f(s) sin s ds, the sine part of f's first harmonic, by the midpoint rule on 2048
/// points (exact for trigonometric polynomials of lower degree).
fn sine_harmonic(f: impl Fn(Real) -> Real) -> Real {
    let n = 2048;
    let ds = 2.0 * std::f64::consts::PI / n as Real;
    (0..n)
        .map(|k| {
            let s = (k as Real + 0.5) * ds;
            f(s) * s.sin()
        })
        .sum::<Real>()
        * ds
        / std::f64::consts::PI
}

/// Linear sloshing frequency ω_n = √(g k_n tanh(k_n h)), k_n = nπ/B (conventions).
pub fn sloshing_frequency(mode: u32, breadth: Real, depth: Real) -> Real {
    let k = mode as Real * std::f64::consts::PI / breadth;
    (crate::GRAVITY * k * (k * depth).tanh()).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gentle_sway_tilts_the_liquid_like_the_same_small_heel() {
        let area = 0.64 * 0.03;
        // A ω²/g = 10⁻³: the apparent heel is 10⁻³ rad and its gravity g to 10⁻⁶.
        let sway = PAPER_TANK.quasi_static_sway_amplitude(1e-3 * crate::GRAVITY, area, 1000.0);
        let heel = PAPER_TANK.quasi_static_amplitude(1e-3, area, 1000.0);
        assert!((sway / heel - 1.0).abs() < 1e-5, "{sway} vs {heel}");
    }

    const PAPER_TANK: TankShape = TankShape {
        breadth: 0.64,
        height: 0.14,
        bottom_above_axis: 0.10,
    };

    #[test]
    fn upright_tank_moment_vanishes_and_level_is_the_depth() {
        let area = 0.64 * 0.03;
        let poly = PAPER_TANK.liquid_polygon(0.0, area);
        let top = poly.iter().map(|p| p[1]).fold(Real::MIN, Real::max);
        assert!((top - 0.13).abs() < 1e-12);
        assert!(PAPER_TANK.static_moment(0.0, area, 1000.0).abs() < 1e-9);
    }

    #[test]
    fn small_tilt_matches_the_metacentric_formula() {
        // Small θ with the bottom covered: M = ρ g θ [A (d + h/2) + B³/12] (free-surface
        // inertia B³/12 plus the shift of the centroid), exact to O(θ³).
        let (depth, theta) = (0.03, 1e-4);
        let area = 0.64 * depth;
        let expected =
            1000.0 * 9.81 * theta * (area * (0.10 + depth / 2.0) + 0.64_f64.powi(3) / 12.0);
        let m = PAPER_TANK.static_moment(theta, area, 1000.0);
        assert!((m / expected - 1.0).abs() < 1e-6, "{m} vs {expected}");
        assert!(PAPER_TANK.static_moment(-theta, area, 1000.0) < 0.0);
    }

    #[test]
    fn first_sloshing_frequency_of_the_paper_tank() {
        // Conventions: ω_1 = 2.653 rad/s for B = 0.64 m, h = 0.03 m.
        assert!((sloshing_frequency(1, 0.64, 0.03) - 2.653).abs() < 5e-4);
    }
}
