//! Linear potential-flow theory of a 2D rectangular tank in small roll about a horizontal axis:
//! the liquid's moment per radian of roll K(ω), a reference for the SPH moment at small
//! amplitude (issue 12). The modal solution of Faltinsen & Timokha, *Sloshing* (2009), ch. 5
//! (the Stokes–Joukowski potential of the rotation plus the antisymmetric natural modes),
//! written out for the rectangle in closed form; the derivation is in docs/linear_theory.md.
//!
//! Frame: x across the tank (centre 0), z up from the mean free surface, the roll axis at
//! z_O = −(h + d) (d = `bottom_above_axis`); θ counter-clockwise and the moment about the axis
//! counter-clockwise, as in the project's conventions. Inviscid, irrotational, linear in θ:
//! no damping, so K is real and infinite at the antisymmetric sloshing frequencies ω_n.

use crate::complex::Complex;
use crate::{Real, GRAVITY};
use std::f64::consts::PI;

/// Odd modes summed (n = 1, 3, …, 4001): the terms fall like n⁻⁴, so the truncation leaves a
/// relative error near 1e-11 away from the poles.
const MODES: usize = 2001;

/// A rectangular tank with its liquid, for the linear roll moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectangularTank {
    /// Breadth B (m).
    pub breadth: Real,
    /// Still liquid depth h (m).
    pub depth: Real,
    /// Height d of the tank bottom above the roll axis (m; negative below).
    pub bottom_above_axis: Real,
    /// Horizontal distance e of the tank's centreline from the roll axis (m).
    pub lateral_offset: Real,
    /// Liquid density ρ (kg/m³).
    pub density: Real,
}

/// The quantities of one antisymmetric mode n (odd), k_n = nπ/B.
struct Mode {
    /// ω_n² = g k_n tanh(k_n h) (rad²/s²).
    omega_squared: Real,
    /// The free-surface flux coefficient ∂φ_n/∂z at z = 0: k_n tanh(k_n h) (1/m).
    surface_rate: Real,
    /// c_n, the sine coefficient of x on [−B/2, B/2]: 4(−1)^((n−1)/2)/(B k_n²) (m).
    x_coefficient: Real,
    /// Ψ_n, the sine coefficient of the Stokes–Joukowski potential on the free surface (m²).
    surface_potential: Real,
    /// The mode's share of ∫_walls Ψ ∂Ψ/∂n (m⁴), the sum over n of which is the impulsive inertia.
    wall_potential: Real,
}

impl RectangularTank {
    /// Height of the roll axis above the mean free surface, z_O = −(h + d) (m).
    fn axis_height(&self) -> Real {
        -(self.depth + self.bottom_above_axis)
    }

    /// Mode n (odd). Every hyperbolic function appears as tanh(k h) or tanh(k h/2), so no
    /// term overflows however many modes are summed.
    fn mode(&self, n: usize) -> Mode {
        let (b, h, z_axis) = (self.breadth, self.depth, self.axis_height());
        let k = n as Real * PI / b;
        let sign = mode_sign(n);
        let x_coefficient = sine_coefficient_of_x(n, b);
        let (t, t_half) = ((k * h).tanh(), (0.5 * k * h).tanh());
        // Ψ = z_O x − x z + Σ (2c_n/k_n)[tanh(k_n h/2) cosh k_n z + sinh k_n z] sin k_n x
        // (docs/linear_theory.md, eq. L4): its sine coefficients on z = 0, and its walls' integral.
        let a = 2.0 * x_coefficient / k;
        let surface_potential = z_axis * x_coefficient + a * t_half;
        // Side walls (both alike): Σ s_n ∫ a_n(z)(z_O − z) dz = s_n a (2 tanh(kh/2)/k² − h/k);
        // bottom: (B/2) c_n a tanh(kh/2) (eq. L6).
        let side = sign * a * (2.0 * t_half / (k * k) - h / k);
        let bottom = 0.5 * b * x_coefficient * a * t_half;
        Mode {
            omega_squared: GRAVITY * k * t,
            surface_rate: k * t,
            x_coefficient,
            surface_potential,
            wall_potential: 2.0 * side + bottom,
        }
    }

    /// The static moment per radian at small heel, ρ g [B³/12 + B h (h/2 + d)] (N·m/m/rad): the
    /// free surface's shift and the weight's lever (eq. L7), K(0).
    pub fn static_moment_per_radian(&self) -> Real {
        let (b, h, d) = (self.breadth, self.depth, self.bottom_above_axis);
        self.density * GRAVITY * (b.powi(3) / 12.0 + b * h * (0.5 * h + d))
    }

    /// K(ω): the liquid's moment on the tank about the axis per radian of roll θ = θa sin ωt,
    /// M = K θ (N·m/m/rad, per unit width), eq. L8 of docs/linear_theory.md:
    /// K = K(0) + ρω²[I_Ψ + Σ_n P_n ζ_n / (k_n tanh k_n h)], the sloshing amplitudes per radian
    /// ζ_n = −(ω_n² c_n − ω² k_n tanh(k_n h) Ψ_n)/(ω_n² − ω²) and P_n = (B/2)(k_n tanh(k_n h) Ψ_n − c_n).
    /// Positive: in phase with the roll; negative: in antiphase. Infinite at ω = ω_n.
    pub fn moment_per_radian(&self, omega: Real) -> Real {
        let (b, d, h) = (self.breadth, self.bottom_above_axis, self.depth);
        let top = h + d;
        // The part of ∫_walls Ψ ∂Ψ/∂n from z_O x − x z: the side walls' (B/2)((h+d)³ − d³)/3
        // each, the bottom's d B³/12.
        let mut impulsive = 2.0 * 0.5 * b * (top.powi(3) - d.powi(3)) / 3.0 + d * b.powi(3) / 12.0;
        let mut sloshing = 0.0;
        let omega_squared = omega * omega;
        for n in (1..2 * MODES).step_by(2) {
            let m = self.mode(n);
            impulsive += m.wall_potential;
            let amplitude = -(m.omega_squared * m.x_coefficient
                - omega_squared * m.surface_rate * m.surface_potential)
                / (m.omega_squared - omega_squared);
            let flux = 0.5 * b * (m.surface_rate * m.surface_potential - m.x_coefficient);
            sloshing += flux * amplitude / m.surface_rate;
        }
        // A lateral offset e adds the heave e θ of the tank's centreline, which moves the
        // liquid rigidly at first order: its inertia −m e θ̈ at the lever e (eq. L9).
        let offset = b * h * self.lateral_offset * self.lateral_offset;
        self.static_moment_per_radian()
            + self.density * omega_squared * (impulsive + sloshing + offset)
    }

    /// The antisymmetric sloshing frequency ω_n (n odd) that roll excites (rad/s).
    pub fn sloshing_frequency(&self, n: usize) -> Real {
        self.mode(n).omega_squared.sqrt()
    }
}

/// s_n = sin(nπ/2) = (−1)^((n−1)/2) for odd n.
fn mode_sign(n: usize) -> Real {
    if (n / 2).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}

/// c_n, the coefficient of sin(k_n x) in x on [−B/2, B/2] (n odd): 4 s_n/(B k_n²) (m).
fn sine_coefficient_of_x(n: usize, breadth: Real) -> Real {
    let k = n as Real * PI / breadth;
    4.0 * mode_sign(n) / (breadth * k * k)
}

/// The linear first harmonic of the moment under θ = θa sin ωt: amplitude |K| θa (N·m/m) and
/// phase lag (degrees, 0° in phase, 180° in antiphase, in the conventions' (−90°, 270°]).
pub fn first_harmonic(tank: &RectangularTank, omega: Real, roll_amplitude: Real) -> (Real, Real) {
    let k = tank.moment_per_radian(omega);
    let lag = if k >= 0.0 { 0.0 } else { 180.0 };
    (k.abs() * roll_amplitude, lag)
}

/// The first antisymmetric mode's damping ratio from laminar Stokes layers, by wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaminarDamping {
    /// ζ from the bottom's layer.
    pub bottom: Real,
    /// ζ from the two side walls' layers.
    pub side_walls: Real,
}

impl LaminarDamping {
    /// The total ζ.
    pub fn total(&self) -> Real {
        self.bottom + self.side_walls
    }
}

/// The damping ratio of the first antisymmetric sloshing mode of a 2D rectangular tank
/// (breadth B, depth h, kinematic viscosity ν) from the laminar Stokes layers on its bottom and
/// side walls, the energy method of Keulegan (1959, "Energy dissipation in standing waves in
/// rectangular basins", J. Fluid Mech. 6, 33-50).
///
/// The mode is φ = A cos(k(x + B/2)) cosh(k(y + h))/cosh(kh), k = π/B, ω² = g k tanh(kh) (y up
/// from the still surface). Outside the layers the flow is this potential flow; in a layer of
/// thickness δ_s = √(2ν/ω) a tangential velocity of amplitude U_t dissipates, time-averaged,
/// (ρ/2)√(νω/2) U_t² per unit wall area (Landau & Lifshitz, *Fluid Mechanics*, §24, problem 1;
/// §25 for the damping of waves by it).
/// - Bottom, y = −h: U_t = u = −A k sin(k(x + B/2))/cosh(kh), ∫ u² dx = A²k² (B/2)/cosh²(kh).
/// - Side walls, x = ±B/2: U_t = v = ±A k sinh(k(y + h))/cosh(kh), and per wall
///   ∫ v² dy = A²k² [sinh(2kh)/(4k) − h/2]/cosh²(kh).
///
/// The mode's mean energy is twice its mean kinetic energy, (ρ/4)∫|∇φ|² dA =
/// (ρ/4) ∫ φ φ_y dx at y = 0 = ρ A² k tanh(kh) B/8 per unit width, so E = ρ A² k tanh(kh) B/4.
/// With E ∝ e^{−2ζωt}, ζ = P/(2ωE), P the mean dissipation; using tanh(kh) cosh²(kh) =
/// sinh(2kh)/2:
/// - ζ_bottom = δ_s k / (2 sinh 2kh);
/// - ζ_walls = (δ_s / 2B) (1 − 2kh / sinh 2kh).
///
/// In deep water (kh → ∞) the bottom's share vanishes and the walls' tends to δ_s/(2B); in
/// shallow water the bottom's dominates. The free surface (a contact line, surface films) and
/// the corners are left out, as in Keulegan's laminar estimate.
pub fn laminar_damping(breadth: Real, depth: Real, kinematic_viscosity: Real) -> LaminarDamping {
    let k = PI / breadth;
    let omega = crate::geometry::sloshing_frequency(1, breadth, depth);
    let stokes = (2.0 * kinematic_viscosity / omega).sqrt();
    let two_kh = 2.0 * k * depth;
    // sinh overflows past 2kh ≈ 710: there the bottom's share is zero and the ratio 2kh/sinh too.
    let (bottom, flat) = if two_kh > 700.0 {
        (0.0, 0.0)
    } else {
        let s = two_kh.sinh();
        (stokes * k / (2.0 * s), two_kh / s)
    };
    LaminarDamping {
        bottom,
        side_walls: stokes / (2.0 * breadth) * (1.0 - flat),
    }
}

/// The damping ratio of the first antisymmetric mode from a Newtonian viscosity ν acting on
/// its irrotational flow in the bulk (no wall layers: the walls free-slip), ζ = 2νk²/ω, k = π/B.
///
/// The dissipation of an irrotational flow is 2μ ∫ e_ij e_ij dA (Lamb, *Hydrodynamics*, §329,
/// §348). For the mode φ of `laminar_damping`, e_ij = ∂²φ/∂x_i∂x_j and
/// e_ij e_ij = 2A²k⁴[cos²(kX) cosh²(kY) + sin²(kX) sinh²(kY)]/cosh²(kh) (X = x + B/2,
/// Y = y + h), whose integral over the liquid is A²k³ B sinh(2kh)/(2 cosh²(kh)) =
/// A²k³ B tanh(kh). Time-averaged (a factor ½) P = μ A² k³ B tanh(kh); with the mode's energy
/// E = ρ A² k tanh(kh) B/4, ζ = P/(2ωE) = 2νk²/ω at every depth: the amplitude decays at 2νk²,
/// Lamb's deep-water rate (§348), because this mode's flow is exact with free-slip walls.
pub fn bulk_damping_ratio(breadth: Real, depth: Real, kinematic_viscosity: Real) -> Real {
    let k = PI / breadth;
    let omega = crate::geometry::sloshing_frequency(1, breadth, depth);
    2.0 * kinematic_viscosity * k * k / omega
}

/// The first antisymmetric mode as a long wave over a no-slip bottom (`viscous_long_wave`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousLongWave {
    /// ζ = σ/|ω|: the amplitude decays as e^{−σt}.
    pub damping_ratio: Real,
    /// The damped frequency over the inviscid ω_1, Re ω/ω_1 (0 when the mode is overdamped).
    pub frequency_ratio: Real,
    /// The decay rate σ (1/s).
    pub decay_rate: Real,
}

/// The first antisymmetric mode of a 2D rectangular tank (breadth B, depth h) as a linear long
/// wave in a liquid of kinematic viscosity ν over a no-slip bottom, the bottom's viscous layer
/// of any thickness against the depth (the side walls and the bulk's own dissipation are left
/// out). `laminar_damping`'s thin Stokes layer is the limit ν → 0; here the layer may fill the
/// depth, as the artificial viscosity's does (ν = α h c_s/8 = 2.3·10⁻⁴ m²/s at the paper's
/// resolution: √(2ν/ω) = 13 mm in 30 mm of liquid).
///
/// Derived here from the linearised long-wave equations with the vertical viscous stress
/// (Landau & Lifshitz, *Fluid Mechanics*, §24, for the oscillating layer): u_t = −g η_x + ν
/// u_zz, with u = 0 on the bottom z = 0 and u_z = 0 at the surface z = h. For e^{−iωt},
/// u = (g η_x/(iω)) [1 − cosh(m(h − z))/cosh(mh)] with m² = −iω/ν, whose depth mean is
/// (g η_x/(iω)) (1 − tanh(mh)/(mh)). With η_t + h ū_x = 0 and η ∝ cos(k(x + B/2)), k = π/B:
/// ω² = g h k² (1 − tanh(mh)/(mh)). The inviscid factor g h k² is replaced by the linear
/// ω_1² = g k tanh(kh), so that ν → 0 gives ω_1 back. Solved for the complex root
/// ω = ω_d − iσ by iterating ω ← ω_1 √(1 − tanh(mh)/(mh)) from ω_1.
/// - Thin layer (δ_s = √(2ν/ω) ≪ h): tanh(mh)/(mh) → (1 + i) δ_s/(2h), so
///   ζ = δ_s/(4h) and ω_d = ω_1 (1 − δ_s/(4h)): `laminar_damping`'s bottom share as kh → 0.
/// - Thick layer (ν → ∞): σ = g h³ k²/(3ν), the decay of a thin film by lubrication theory.
///
/// `None` if ν, B or h is not positive or the iteration does not settle.
pub fn viscous_long_wave(
    breadth: Real,
    depth: Real,
    kinematic_viscosity: Real,
) -> Option<ViscousLongWave> {
    if !(breadth > 0.0 && depth > 0.0 && kinematic_viscosity > 0.0) {
        return None;
    }
    let omega_1 = crate::geometry::sloshing_frequency(1, breadth, depth);
    let mut omega = Complex::new(omega_1, 0.0);
    for _ in 0..1000 {
        // m h with m² = −iω/ν.
        let mh = (Complex::new(omega.im, -omega.re).scale(1.0 / kinematic_viscosity))
            .sqrt()
            .scale(depth);
        let next = one_minus_tanh_ratio(mh).sqrt().scale(omega_1);
        let settled = (next - omega).abs() <= 1e-13 * next.abs();
        omega = next;
        if settled {
            let decay_rate = -omega.im;
            return Some(ViscousLongWave {
                damping_ratio: decay_rate / omega.abs(),
                frequency_ratio: omega.re / omega_1,
                decay_rate,
            });
        }
    }
    None
}

/// 1 − tanh(z)/z, by its Taylor series z²/3 − 2z⁴/15 + 17z⁶/315 − 62z⁸/2835 (Abramowitz &
/// Stegun 4.5.64) for |z| < 0.05, where the difference would lose its digits (the next term is
/// below 1e-11 of the first there), directly above.
fn one_minus_tanh_ratio(z: Complex) -> Complex {
    if z.abs() < 0.05 {
        let z2 = z * z;
        let series = [1.0 / 3.0, -2.0 / 15.0, 17.0 / 315.0, -62.0 / 2835.0];
        let mut sum = Complex::ZERO;
        for coefficient in series.iter().rev() {
            sum = (sum + Complex::new(*coefficient, 0.0)) * z2;
        }
        sum
    } else {
        Complex::new(1.0, 0.0) - z.tanh() * z.recip()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_tank() -> RectangularTank {
        RectangularTank {
            breadth: 0.64,
            depth: 0.03,
            bottom_above_axis: 0.10,
            lateral_offset: 0.0,
            density: 1000.0,
        }
    }

    #[test]
    fn tends_to_the_exact_small_heel_hydrostatics_as_omega_goes_to_zero() {
        // Reference: the small-angle slope of the exact static moment of the liquid's weight
        // (geometry::TankShape, a polygon clipped by a level surface), not this module's formula.
        let tank = paper_tank();
        let shape = crate::geometry::TankShape {
            breadth: tank.breadth,
            height: 0.14,
            bottom_above_axis: tank.bottom_above_axis,
        };
        let angle = 1e-4;
        let exact = shape.static_moment(angle, tank.breadth * tank.depth, tank.density) / angle;
        // K(ω) − K(0) = O(ω²): at ω = 1e-3 rad/s it is ~1e-7 of K(0); the exact slope's own
        // O(θ²) error at 1e-4 rad is ~1e-8. So 1e-6 relative.
        let low = tank.moment_per_radian(1e-3);
        assert!(
            (low - exact).abs() < 1e-6 * exact,
            "K(0.001) = {low}, exact static slope {exact}"
        );
    }

    #[test]
    fn has_its_poles_at_the_linear_sloshing_frequencies() {
        // Reference: ω_n² = g k_n tanh(k_n h) (geometry::sloshing_frequency). K changes sign
        // through ±∞ across each odd ω_n and stays finite between; 1e-6 on either side.
        let tank = paper_tank();
        for n in [1_usize, 3, 5] {
            let omega_n = crate::geometry::sloshing_frequency(n as u32, tank.breadth, tank.depth);
            let below = tank.moment_per_radian(omega_n * (1.0 - 1e-6));
            let above = tank.moment_per_radian(omega_n * (1.0 + 1e-6));
            let scale = tank.static_moment_per_radian();
            assert!(
                below.abs() > 1e3 * scale && above.abs() > 1e3 * scale,
                "mode {n}: K = {below} and {above} beside ω_n = {omega_n}"
            );
            assert!(below.signum() != above.signum(), "mode {n}: no sign change");
        }
        // Between ω_1 and ω_3 it is finite (the even modes are not excited by roll).
        let omega_2 = crate::geometry::sloshing_frequency(2, tank.breadth, tank.depth);
        assert!(tank.moment_per_radian(omega_2).is_finite());
    }

    #[test]
    fn far_below_the_tank_the_roll_is_a_sway_and_gives_the_sway_force_of_abramson() {
        // Reference: the linear lateral force of a rectangular tank in sway X (Graham &
        // Rodriguez 1952; Abramson 1966, NASA SP-106, ch. 6), F = m ω² X [1 + Σ m_n/m
        // ω²/(ω_n² − ω²)], m_n/m = 8 tanh(k_n h)/(k_n³ B² h). Rolling about an axis e = h + d
        // below the surface moves the tank by X = −e θ, and the moment is −e F plus the weight's
        // lever m g (h/2 + d) in K(0) (tested above) plus O(e) terms of the rotation itself: so
        // (K − K(0))/e² → m ω² [1 + …] with a relative error O(B²/(h e)) (the bottom's lever
        // d B³/12 against e² B h), 1e-5 at e = 1e6 m: bound 1e-4, and the error must fall ~10×
        // from e = 1e4 to 1e5. (A first version compared K/e² at e = 1000 m and estimated the
        // error as h/e: it missed the weight's lever, 2%, and the B²/(h e) terms, 0.2%.)
        let error = |bottom_above_axis: Real, omega: Real| {
            let tank = RectangularTank {
                bottom_above_axis,
                ..paper_tank()
            };
            let e = tank.depth + tank.bottom_above_axis;
            let mass = tank.density * tank.breadth * tank.depth;
            let mut factor = 1.0;
            for n in (1..4001).step_by(2) {
                let k = n as Real * PI / tank.breadth;
                let share =
                    8.0 * (k * tank.depth).tanh() / (k.powi(3) * tank.breadth.powi(2) * tank.depth);
                let omega_n2 = GRAVITY * k * (k * tank.depth).tanh();
                factor += share * omega * omega / (omega_n2 - omega * omega);
            }
            let sway = mass * omega * omega * factor;
            let roll = (tank.moment_per_radian(omega) - tank.static_moment_per_radian()) / (e * e);
            (roll - sway) / sway
        };
        for omega in [0.7, 2.0, 3.5, 7.0] {
            let far = error(1e6, omega);
            assert!(
                far.abs() < 1e-4,
                "ω = {omega}: (K − K(0))/e² off the sway by {far}"
            );
            let ratio = error(1e4, omega) / error(1e5, omega);
            assert!(
                (5.0..20.0).contains(&ratio),
                "ω = {omega}: error ratio {ratio}"
            );
        }
    }

    #[test]
    fn the_stokes_joukowski_potential_meets_its_boundary_conditions() {
        // Ψ's normal derivative must equal the walls' normal velocity per unit roll rate,
        // n·(−(z − z_O), x), on the walls and on the mean free surface; and Ψ is harmonic.
        // On z = 0 and z = −h the modes carry x through its sine series, whose partial sum
        // converges like 1/N (1e-5 at N = 4001: a first version compared with x itself and
        // failed by that), so there the reference is the same partial sum of x. Centred
        // differences of step 1e-5 m: error ~1e-8 against slopes ~0.1: bound 1e-6.
        let tank = paper_tank();
        let (b, h, z_axis) = (tank.breadth, tank.depth, tank.axis_height());
        let psi = |x: Real, z: Real| {
            let mut value = z_axis * x - x * z;
            for n in (1..4001).step_by(2) {
                let k = n as Real * PI / b;
                let c = sine_coefficient_of_x(n, b);
                // tanh(kh/2) cosh kz + sinh kz = [cosh k(h+z) − cosh kz]/sinh kh, scaled by
                // e^(−kh): the plain form cancels to nothing at the bottom once tanh(kh/2)
                // rounds to 1 (a first version lost the high modes there that way).
                let profile = ((k * z).exp() + (-k * (2.0 * h + z)).exp()
                    - (k * (z - h)).exp()
                    - (-k * (z + h)).exp())
                    / (1.0 - (-2.0 * k * h).exp());
                value += 2.0 * c / k * profile * (k * x).sin();
            }
            value
        };
        let step = 1e-5;
        let dz = |x: Real, z: Real| (psi(x, z + step) - psi(x, z - step)) / (2.0 * step);
        let dx = |x: Real, z: Real| (psi(x + step, z) - psi(x - step, z)) / (2.0 * step);
        let x_series = |x: Real| {
            (1..4001)
                .step_by(2)
                .map(|n| sine_coefficient_of_x(n, b) * (n as Real * PI / b * x).sin())
                .sum::<Real>()
        };
        for &x in &[-0.25, -0.1, 0.05, 0.2] {
            // free surface z = 0, n = +z: ∂Ψ/∂z = x; bottom z = −h, n = −z: −∂Ψ/∂z = −x; the
            // part −x z carries −x exactly, the modes 2x through its series.
            let expected = 2.0 * x_series(x) - x;
            assert!((x_series(x) - x).abs() < 1e-4, "the series of x at {x}");
            assert!(
                (dz(x, 0.0) - expected).abs() < 1e-6,
                "surface at x = {x}: {}",
                dz(x, 0.0)
            );
            assert!(
                (dz(x, -h) - expected).abs() < 1e-6,
                "bottom at x = {x}: {} against {expected}",
                dz(x, -h)
            );
        }
        for &z in &[-0.025, -0.015, -0.005] {
            // right wall x = B/2, n = +x: ∂Ψ/∂x = −(z − z_O).
            let right = dx(0.5 * b, z);
            assert!(
                (right + (z - z_axis)).abs() < 1e-6,
                "wall at z = {z}: {right}"
            );
            let laplacian =
                (psi(0.1 + 1e-3, z) + psi(0.1 - 1e-3, z) + psi(0.1, z + 1e-3) + psi(0.1, z - 1e-3)
                    - 4.0 * psi(0.1, z))
                    / 1e-6;
            assert!(laplacian.abs() < 1e-4, "∇²Ψ = {laplacian} at z = {z}");
        }
    }

    /// Midpoint rule of f over [a, b] with n cells.
    fn midpoint(f: impl Fn(Real) -> Real, a: Real, b: Real, n: usize) -> Real {
        let dx = (b - a) / n as Real;
        (0..n).map(|i| f(a + (i as Real + 0.5) * dx)).sum::<Real>() * dx
    }

    /// The dissipation integrals and the mode's energy by quadrature of the potential flow's
    /// velocities (A = 1, ρ = 1), for `laminar_damping` and `bulk_damping_ratio` to match.
    fn quadrature_damping(b: Real, h: Real, nu: Real) -> (Real, Real, Real) {
        let k = PI / b;
        let omega = (GRAVITY * k * (k * h).tanh()).sqrt();
        let c = (k * h).cosh();
        let u = |x: Real, y: Real| -k * (k * (x + b / 2.0)).sin() * (k * (y + h)).cosh() / c;
        let v = |x: Real, y: Real| k * (k * (x + b / 2.0)).cos() * (k * (y + h)).sinh() / c;
        let n = 2000;
        // Mean kinetic energy (ρ/4)∫∫(u² + v²) by a 2D midpoint rule; the energy twice that.
        let kinetic = 0.25
            * midpoint(
                |x| midpoint(|y| u(x, y).powi(2) + v(x, y).powi(2), -h, 0.0, 400),
                -b / 2.0,
                b / 2.0,
                n,
            );
        let energy = 2.0 * kinetic;
        let layer = 0.5 * (nu * omega / 2.0).sqrt();
        let bottom = layer * midpoint(|x| u(x, -h).powi(2), -b / 2.0, b / 2.0, n);
        let walls = layer
            * (midpoint(|y| v(-b / 2.0, y).powi(2), -h, 0.0, n)
                + midpoint(|y| v(b / 2.0, y).powi(2), -h, 0.0, n));
        // Bulk: 2μ⟨∫ e_ij e_ij⟩ with e_ij from central differences of u and v.
        let d = 1e-6;
        let strain = |x: Real, y: Real| {
            let ux = (u(x + d, y) - u(x - d, y)) / (2.0 * d);
            let vy = (v(x, y + d) - v(x, y - d)) / (2.0 * d);
            let uy = (u(x, y + d) - u(x, y - d)) / (2.0 * d);
            let vx = (v(x + d, y) - v(x - d, y)) / (2.0 * d);
            ux * ux + vy * vy + 0.5 * (uy + vx).powi(2)
        };
        let bulk = 2.0
            * nu
            * 0.5
            * midpoint(
                |x| midpoint(|y| strain(x, y), -h, 0.0, 200),
                -b / 2.0,
                b / 2.0,
                400,
            );
        let ratio = |p: Real| p / (2.0 * omega * energy);
        (ratio(bottom), ratio(walls), ratio(bulk))
    }

    #[test]
    fn the_laminar_and_bulk_damping_match_quadratures_of_the_modes_flow() {
        for (b, h) in [(0.64, 0.03), (0.64, 0.3), (1.0, 0.5)] {
            let nu = 1e-6;
            let (bottom, walls, bulk) = quadrature_damping(b, h, nu);
            let laminar = laminar_damping(b, h, nu);
            // Midpoint rules with 400-2000 cells on smooth integrands: ~1e-6 relative; the
            // strain's central differences at 1e-6 m add ~1e-8 (rounding ~1e-16/1e-12).
            assert!(
                (laminar.bottom / bottom - 1.0).abs() < 1e-5,
                "{b} {h}: {laminar:?} vs {bottom}"
            );
            assert!(
                (laminar.side_walls / walls - 1.0).abs() < 1e-5,
                "{b} {h}: {laminar:?} vs {walls}"
            );
            let zeta = bulk_damping_ratio(b, h, nu);
            assert!(
                (zeta / bulk - 1.0).abs() < 1e-5,
                "{b} {h}: {zeta} vs {bulk}"
            );
        }
    }

    #[test]
    fn in_deep_water_the_bottom_layer_vanishes_and_the_walls_give_the_stokes_thickness_over_2b() {
        let (b, nu) = (0.64, 1e-6);
        let deep = laminar_damping(b, 10.0, nu);
        let omega = crate::geometry::sloshing_frequency(1, b, 10.0);
        let stokes = (2.0 * nu / omega).sqrt();
        // kh = 49: the bottom's share ~e^{−2kh} ~ 1e-43 of the walls', 2kh/sinh 2kh likewise.
        assert!(deep.bottom < 1e-30, "{deep:?}");
        assert!(
            (deep.side_walls / (stokes / (2.0 * b)) - 1.0).abs() < 1e-12,
            "{deep:?}"
        );
        // And deeper still (sinh overflowing) stays finite.
        let deeper = laminar_damping(b, 1e4, nu);
        assert!(deeper.total().is_finite() && deeper.bottom == 0.0);
        // The paper's shallow tank: the bottom dominates.
        let shallow = laminar_damping(b, 0.03, nu);
        assert!(shallow.bottom > 100.0 * shallow.side_walls, "{shallow:?}");
    }

    #[test]
    fn the_viscous_long_wave_tends_to_the_stokes_layer_and_to_lubrication() {
        let (b, h) = (0.64, 0.03);
        let k = PI / b;
        // Thin layer, ν = 1e-9 (δ_s/h = 0.001): the energy method's bottom share. The long wave
        // leaves out the dispersion of the layer's velocity, so they differ by the factor
        // 2kh/sinh(2kh) (0.986 here) and by the next order in δ_s/h; 0.5% covers the second.
        let nu = 1e-9;
        let thin = viscous_long_wave(b, h, nu).unwrap();
        let two_kh = 2.0 * k * h;
        let stokes = laminar_damping(b, h, nu).bottom * two_kh.sinh() / two_kh;
        assert!(
            (thin.damping_ratio / stokes - 1.0).abs() < 5e-3,
            "{thin:?} against {stokes}"
        );
        // …with the frequency lowered by as much as the damping (within the same order).
        assert!(
            ((1.0 - thin.frequency_ratio) / thin.damping_ratio - 1.0).abs() < 5e-3,
            "{thin:?}"
        );
        // Thick layer, ν = 1 m²/s: the film's lubrication decay g h³ k²/(3ν) with
        // g h k² = ω_1²; the next order is (h²ω/ν)², far below 1e-4.
        let omega_1 = crate::geometry::sloshing_frequency(1, b, h);
        let thick = viscous_long_wave(b, h, 1.0).unwrap();
        let lubrication = omega_1 * omega_1 * h * h / 3.0;
        assert!(
            (thick.decay_rate / lubrication - 1.0).abs() < 1e-4,
            "{thick:?} against {lubrication}"
        );
        assert!(thick.frequency_ratio.abs() < 1e-9, "{thick:?}");
        assert_eq!(viscous_long_wave(b, h, 0.0), None);
        assert_eq!(viscous_long_wave(b, -h, 1e-6), None);
    }

    #[test]
    fn one_minus_the_tanh_ratio_is_continuous_where_its_series_takes_over() {
        // At |z| = 0.05 the series' next term is about 1e-12 of the value and the direct
        // difference loses about 1e-13 to cancellation: the two agree within 1e-10.
        for angle in [0.0, 0.7, 1.6, -2.4] {
            let z = Complex::new(0.05 * f64::cos(angle), 0.05 * f64::sin(angle));
            let series =
                one_minus_tanh_ratio(Complex::new(z.re * (1.0 - 1e-12), z.im * (1.0 - 1e-12)));
            let direct = Complex::new(1.0, 0.0) - z.tanh() * z.recip();
            assert!(
                (series - direct).abs() < 1e-10 * direct.abs(),
                "{z:?}: {series:?} against {direct:?}"
            );
        }
    }
}
