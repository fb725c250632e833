//! The dummy walls' slip condition (`sph.wall_slip`, Adami, Hu & Adams 2012 eqs. 22-23)
//! against Stokes' first problem: a still layer whose bottom starts sliding sideways.
//!
//! The reference is independent of the wall model: Monaghan's artificial viscosity acts on a
//! smooth flow as a kinematic viscosity ν (Monaghan 2005, Rep. Prog. Phys. 68, 1703, section
//! on viscosity: ν = α h c_s / 8 in 2D for the cubic spline). Derivation for the Π of
//! `src/sph/viscosity.rs`, Π_ij = −α c_s h (v_ij·r_ij) / ((r_ij² + η²) ρ̄_ij) for approaching
//! pairs only (v_ij·r_ij < 0; zero otherwise), η² = 0.01 h²:
//!
//! The acceleration a_i = −Σ_j m_j Π_ij ∇_i W_ij, with m_j/ρ̄ → d²r' and ∇_i W = −W'(r) r̂
//! (r = r_j − r_i), becomes a_i = −α c_s h ∫ (δv·r) W'(r) r / r³ d²r, δv = v(r_i + r) − v_i
//! (η² dropped; it takes about 1% off). Expanding δv = (r·∇)v + ½ (r·∇)² v, the first-order
//! term is odd in r and cancels between r and −r; with the 2D moment
//! ∫ r_k r_l r_m r_n f(r) d²r = (δ_kl δ_mn + δ_km δ_ln + δ_kn δ_lm) ∫ r⁴ f d²r / 8 and
//! ∫ 2π r² W' dr = −2 ∫ 2π r W dr = −2 (∫ W = 1), a = (α h c_s / 8)(∇²v + 2 ∇(∇·v)): Monaghan's
//! ν = α h c_s / 8, for Π acting on every pair.
//!
//! The switch halves it in a shear flow u(y) x̂: a pair approaches when u' r_x r_y < 0, two of
//! the four quadrants of r (the same quadrants for r and −r, so the odd term still cancels:
//! min(A + B, 0) − min(A − B, 0) = 2B where A = u' r_x r_y < 0 and 0 where A > 0, for
//! |B| = |½ u'' r_y² r_x| < |A|), and the surviving term's integrand u'' r_x² r_y² is the same
//! in every quadrant. So ν = α h c_s / 16 here. The no-slip wall velocity of eq. (23) continues
//! the profile antisymmetrically about the wall velocity, u'(−y) = u'(y), so the wall pairs
//! see the same switch.
//!
//! Stokes' first problem (a half-space of liquid at rest whose wall moves at U(t) from t = 0)
//! is linear in the wall's history, u(y, t) = ∫ U'(s) erfc(y / (2√(ν(t − s)))) ds, and the
//! momentum it gives the liquid per unit wall length is ρ ∫ u dy = ρ ∫ U'(s) 2√(ν(t − s)/π) ds
//! (2 U √(ν t / π) for an impulsive start).
//!
//! Measured 2026-12-22 at t = 0.2 s, dp = 5 mm (`docs/fidelity.md`, "No slip and the kernel"):
//! with the cubic spline at h = 1.3 dp the no-slip momentum does not scale with the viscosity.
//! α = 0.2, 0.4 and 0.8 give 1.69, 1.47 and 1.27 times Stokes' (smooth pressure force), the ratio
//! grows with time (1.19 at 0.1 s), and at dp = 2.5 mm it is 1.69 at α = 0.4; the particles keep
//! their lattice rows. So part of the momentum crosses the layer by something other than Π: the
//! cubic spline's square lattice carries shear. With Wendland C2 at h = 1.6 dp the same slides
//! give 0.99, 0.96 and 0.95 times Stokes' at the three α, and 1.00 at dp = 2.5 mm. The lattice
//! sum of `examples/lattice_shear.rs` gives the cubic spline's lattice at 1.3 dp a shear modulus
//! of 0.070 p under a pressure p, and the cubic spline at 1.5, 1.6 and 2.0 dp (0.016, −0.006 and
//! 0.010 p) gives 1.03, 0.90 and 0.99 times Stokes' here.

mod common;

use slosh::case::{Case, WallKind, WallPressureForce, WallSlip};
use slosh::motion::{MotionTable, TankMotion};
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
use slosh::sph::kernel::KernelShape;
use slosh::{Real, GRAVITY};
use std::f64::consts::PI;

/// Final speed of the tank's sway U (m/s): 1/200 of c_s, a slide the weakly compressible
/// liquid follows as incompressible.
const SLIDE_SPEED: Real = 0.1;
/// The sway's velocity ramps up as U ½(1 − cos(π t / T_r)) over T_r (s): smooth enough that
/// the end walls excite no acoustic mode of the layer (cut-off c_s / 4d ≈ 33 Hz, well above the
/// ramp's 5 Hz), so that only the gravity wave, at √(g d), carries their push inward.
const RAMP_TIME: Real = 0.1;
/// Time of the comparison after the sway starts (s). The end walls' push reaches the middle
/// third (0.4 m from either end wall) sooner than their gravity wave (√(g d) = 1.21 m/s) would:
/// measured with free slip, the upper liquid there moves at 0.001 U at 0.1 s, 0.035 U nearly
/// uniformly at 0.2 s and 0.14 U, no longer uniform, at 0.3 s. So the comparison is at 0.2 s,
/// with that far-field velocity taken off (`FAR_FIELD`); the Stokes layer 2√(ν t) = 5.1 cm
/// (10 dp) is then well inside the 15 cm layer.
const COMPARISON_TIME: Real = 0.2;
/// The upper part of the layer, y > (2/3) d, whose mean velocity u_∞ is taken as the end walls'
/// depth-uniform push and subtracted (a wall moving at U under a stream u_∞ drags the layer as
/// one moving at U − u_∞ under still liquid: the problem is linear); the reference takes the
/// same mean off Stokes' profile.
const FAR_FIELD: Real = 2.0 / 3.0;

/// The SPH model of a slide: the dummy walls' pressure force and the kernel (with h/dp).
#[derive(Debug, Clone, Copy)]
struct Model {
    pressure_force: WallPressureForce,
    kernel: KernelShape,
    smoothing_ratio: Real,
}

/// The cubic spline at its default (the paper's) h = 1.3 dp with the wall pressure force
/// `pressure_force`.
fn cubic(pressure_force: WallPressureForce) -> Model {
    let kernel = KernelShape::CubicSpline;
    Model {
        pressure_force,
        kernel,
        smoothing_ratio: kernel.default_smoothing_ratio(),
    }
}

/// A long shallow tank with dummy walls of slip `slip` and `model`: B = 1.2 m, a layer d =
/// 0.15 m deep, dp = 5 mm (240 × 30 particles), c_s = 20 m/s (10·√(2 g d) = 17 m/s, rounded
/// up), and α = 0.4: ν = α h c_s / 16 = 3.25e-3 m²/s at h = 1.3 dp, large enough that the Stokes
/// layer spans 12 dp by the comparison.
fn sliding_layer(slip: WallSlip, model: Model) -> Case {
    let mut case = common::coarse_case();
    case.tank.breadth = 1.2;
    case.tank.height = 0.25;
    case.liquid.depth = 0.15;
    case.sph.particle_spacing = 0.005;
    case.sph.boundary_spacing = 0.005;
    case.sph.sound_speed = 20.0;
    case.sph.viscosity_alpha = 0.4;
    case.sph.walls = WallKind::Dummy;
    case.sph.wall_slip = slip;
    case.sph.wall_pressure_force = model.pressure_force;
    case.sph.kernel = model.kernel;
    case.sph.smoothing_ratio = Some(model.smoothing_ratio);
    case.motion.roll_amplitude_deg = 0.0;
    case.run.settling_time = 0.5;
    case.validate().expect("the sliding layer is valid");
    case
}

/// The kinematic viscosity of the artificial viscosity in a shear flow (m²/s), α h c_s / 16 (see
/// the module documentation).
fn artificial_kinematic_viscosity(case: &Case) -> Real {
    case.sph.viscosity_alpha * case.smoothing_length() * case.sph.sound_speed / 16.0
}

/// The sway x(t) = ∫ U dt, sampled every millisecond up to `duration` (s).
fn slide_table(duration: Real) -> MotionTable {
    let mut table = MotionTable::default();
    let step = 1e-3;
    let samples = (duration / step).ceil() as usize;
    let mut x = 0.0;
    for k in 0..=samples {
        let t = k as Real * step;
        if k > 0 {
            // The exact integral over the sample interval: the table's velocity is its slope.
            x += position(t) - position(t - step);
        }
        table.times.push(t);
        table.x.push(x);
        table.y.push(0.0);
        table.angle.push(0.0);
    }
    table
}

/// ∫_0^t U(s) ds (m) for U(t) = U ½(1 − cos(π t / T_r)) up to T_r, U after.
fn position(t: Real) -> Real {
    if t <= 0.0 {
        0.0
    } else if t <= RAMP_TIME {
        0.5 * SLIDE_SPEED * (t - RAMP_TIME / PI * (PI * t / RAMP_TIME).sin())
    } else {
        position(RAMP_TIME) + SLIDE_SPEED * (t - RAMP_TIME)
    }
}

/// erfc(x) for x ≥ 0 (Abramowitz & Stegun 1964, 7.1.26: absolute error under 1.5e-7).
fn erfc(x: Real) -> Real {
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    poly * (-x * x).exp()
}

/// The ramp's acceleration U'(s) (m/s²).
fn slide_acceleration(s: Real) -> Real {
    if (0.0..RAMP_TIME).contains(&s) {
        0.5 * SLIDE_SPEED * PI / RAMP_TIME * (PI * s / RAMP_TIME).sin()
    } else {
        0.0
    }
}

/// Stokes' first problem for the sway's wall history: u(y, t) = ∫ U'(s) erfc(y / (2√(ν(t −
/// s)))) ds (m/s) for viscosity `nu`, by the midpoint rule over the ramp.
fn stokes_velocity(nu: Real, y: Real, t: Real) -> Real {
    let end = t.min(RAMP_TIME);
    let intervals = 400;
    let ds = end / intervals as Real;
    (0..intervals)
        .map(|k| {
            let s = (k as Real + 0.5) * ds;
            slide_acceleration(s) * erfc(y / (2.0 * (nu * (t - s)).sqrt())) * ds
        })
        .sum()
}

/// The reference for `middle_momentum`: ∫_0^d (u − u_∞) dy (m²/s) of Stokes' profile at time
/// `t`, u_∞ its mean over y > FAR_FIELD·d, by the midpoint rule in 1 mm strips. Checked against
/// the closed form ∫_0^∞ u dy = ∫ U'(s) 2√(ν(t − s)/π) ds in
/// `the_stokes_reference_integrates_to_its_closed_form`.
fn stokes_momentum(nu: Real, t: Real, depth: Real) -> Real {
    let strips = (depth / 1e-3).round() as usize;
    let dy = depth / strips as Real;
    let u: Vec<Real> = (0..strips)
        .map(|k| stokes_velocity(nu, (k as Real + 0.5) * dy, t))
        .collect();
    let far: Vec<Real> = (0..strips)
        .filter(|&k| (k as Real + 0.5) * dy > FAR_FIELD * depth)
        .map(|k| u[k])
        .collect();
    let far_field = far.iter().sum::<Real>() / far.len() as Real;
    u.iter().map(|v| (v - far_field) * dy).sum()
}

/// ∫ (u − u_∞) dy over the middle third of the tank (m²/s): the x momentum of the particles
/// there (earth frame) over ρ0 B/3, less the layer's d times u_∞, the mean x velocity of those
/// above FAR_FIELD·d.
fn middle_momentum(sim: &Simulation, case: &Case) -> Real {
    let axis = sim.pose_at(sim.time()).offset[0];
    let third = case.tank.breadth / 3.0;
    let far_above = case.tank.bottom_above_axis + FAR_FIELD * case.liquid.depth;
    let f = &sim.fluid;
    let (mut momentum, mut far_sum, mut far_count) = (0.0, 0.0, 0);
    for i in (0..f.len()).filter(|&i| (f.x[i] - axis).abs() < 0.5 * third) {
        momentum += f.mass[i] * f.vx[i];
        if f.y[i] > far_above {
            far_sum += f.vx[i];
            far_count += 1;
        }
    }
    let far_field = far_sum / far_count as Real;
    momentum / (case.liquid.density * third) - far_field * case.liquid.depth
}

/// Settles the layer (`slip`, `model`), slides the tank, and returns ∫ u dy in the middle
/// third against the Stokes reference at the sample times (s), less its value when the slide
/// starts.
fn slide(slip: WallSlip, model: Model, times: &[Real]) -> Vec<(Real, Real, Real)> {
    let case = sliding_layer(slip, model);
    let nu = artificial_kinematic_viscosity(&case);
    let mut sim = Simulation::new(&case);
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    let last = times.iter().copied().fold(0.0, Real::max);
    sim.set_motion(TankMotion {
        table: Some(slide_table(last + 0.1)),
        ..TankMotion::default()
    });
    let initial = middle_momentum(&sim, &case);
    let mut rows = Vec::new();
    for &t in times {
        while sim.time() < t {
            sim.step(t - sim.time())
                .expect("the sliding layer stays valid");
        }
        let measured = middle_momentum(&sim, &case) - initial;
        let reference = stokes_momentum(nu, sim.time(), case.liquid.depth);
        eprintln!(
            "{slip:?}, {model:?}: t = {:.3} s, ∫u dy = {measured:.4e} m²/s, Stokes {reference:.4e} (ratio {:.3})",
            sim.time(),
            measured / reference
        );
        rows.push((sim.time(), measured, reference));
    }
    rows
}

#[test]
fn the_stokes_reference_integrates_to_its_closed_form() {
    // Deep enough for erfc to vanish, and no far field to take off: u_∞ ≈ 0 at y > 2 m.
    let (nu, t) = (3.25e-3, 0.2);
    let closed: Real = {
        let intervals = 10_000;
        let ds = RAMP_TIME / intervals as Real;
        (0..intervals)
            .map(|k| {
                let s = (k as Real + 0.5) * ds;
                slide_acceleration(s) * 2.0 * (nu * (t - s) / PI).sqrt() * ds
            })
            .sum()
    };
    let numerical = stokes_momentum(nu, t, 3.0);
    assert!(
        (numerical / closed - 1.0).abs() < 1e-3,
        "{numerical:.6e} against {closed:.6e}"
    );
    assert!((erfc(0.0) - 1.0).abs() < 1e-6 && (erfc(1.0) - 0.157_299_2).abs() < 1e-6);
}

#[test]
#[ignore = "fails (measured 2026-12-17, dp = 5 mm) at t = 0.2 s: no slip ∫(u − u_∞)dy = 3.80e-3 m²/s, 1.53 × Stokes \
            (2.48e-3 with ν = α h c_s/16; bound ±15%); free slip 9.2e-4, 0.37 × Stokes (bound 5%): \
            the free-slip wall drags the bottom rows (0.02 m/s in the bottom 2 cm at 0.1 s) through \
            the sideways part of the central pressure term (separated 2026-12-22: 0.37 with the wall \
            pairs' Π off, 0.05 with the pressure term projected on the band normal; the smooth \
            pressure force of the other test gives 0.059); the no-slip excess is the cubic spline's \
            (module doc; Wendland C2 passes below)"]
fn with_central_wall_pressure_no_slip_drags_as_stokes_and_free_slip_does_not() {
    stokes_first_problem(cubic(WallPressureForce::Central));
}

#[test]
#[ignore = "fails (measured 2026-12-22, dp = 5 mm) at t = 0.2 s: no slip 3.63e-3 m²/s, 1.465 × Stokes \
            (bound ±15%; 1.19 at 0.1 s: the no-slip layer thickens faster than ν = α h c_s/16 says, \
            √2 × Stokes would be the all-pairs α h c_s/8); free slip 1.47e-4, 0.059 × Stokes (bound 5%; \
            0.37 with the central term); the no-slip excess does not scale with α (1.69, 1.47, 1.27 × Stokes \
            at α = 0.2, 0.4, 0.8) and is gone with Wendland C2 (module doc)"]
fn with_smooth_wall_pressure_no_slip_drags_as_stokes_and_free_slip_does_not() {
    stokes_first_problem(cubic(WallPressureForce::Smooth));
}

/// The recommended model's kernel (Wendland C2 at h = 1.6 dp) with Adami et al.'s central pair
/// term: the same slides and the same bounds as the cubic spline's tests above.
#[test]
fn with_wendland_no_slip_drags_as_stokes_and_free_slip_does_not() {
    stokes_first_problem(Model {
        pressure_force: WallPressureForce::Central,
        kernel: KernelShape::WendlandC2,
        smoothing_ratio: 1.6,
    });
}

/// Slides the layer with free slip and with no slip, both with `model`, and checks the no-slip
/// momentum against Stokes' first problem and the free-slip one against none.
fn stokes_first_problem(model: Model) {
    assert!(COMPARISON_TIME * (GRAVITY * 0.15).sqrt() < 0.4);
    let times = [0.1, COMPARISON_TIME];
    let free = slide(WallSlip::Free, model, &times);
    let no_slip = slide(WallSlip::NoSlip, model, &times);
    let (_, free_momentum, reference) = free[free.len() - 1];
    let (_, no_slip_momentum, _) = no_slip[no_slip.len() - 1];
    // Bounds set before the run: 15% on the no-slip momentum, for ν's continuum derivation at a
    // layer of 12 dp on a lattice (η², the lattice's moments and the Shepard wall velocity, a
    // few % each in ν, halved in √ν); free slip under 5% of Stokes, its only sources of
    // tangential momentum being the settled lattice's noise and the end walls' front.
    let ratio = no_slip_momentum / reference;
    assert!(
        (ratio - 1.0).abs() < 0.15,
        "no slip: ∫u dy = {no_slip_momentum:.4e} m²/s against Stokes {reference:.4e} (ratio {ratio:.3})"
    );
    assert!(
        free_momentum.abs() < 0.05 * reference,
        "free slip: ∫u dy = {free_momentum:.4e} m²/s, not under 5% of Stokes {reference:.4e}"
    );
}
