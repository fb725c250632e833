//! Sway and heave: the walls translate with the tank, and the liquid's load obeys the momentum
//! balance.

mod common;

use slosh::analysis::{first_harmonic, whole_period_window};
use slosh::case::HarmonicSection;
use slosh::motion::Dof;
use slosh::run::{run_case, run_motion, settle, Observer, Sample, Silent};
use slosh::solver::Simulation;
use slosh::{Real, GRAVITY};

/// Collects the vertical force of every sample.
#[derive(Default)]
struct Forces {
    times: Vec<Real>,
    force_y: Vec<Real>,
}

impl Observer for Forces {
    fn step(&mut self, sample: &Sample, _: &Simulation) -> std::io::Result<()> {
        self.times.push(sample.time);
        self.force_y.push(sample.loads.force_y);
        Ok(())
    }
}

#[test]
fn heave_loads_the_tank_with_the_liquid_inertia() {
    // Heave y = A sin ωt with the level liquid moving rigidly with the tank: the liquid's
    // vertical load on the tank is −m (g + ÿ) = −m g + m A ω² sin ωt (momentum balance).
    let mut case = common::coarse_case();
    case.motion.roll_amplitude_deg = 0.0;
    case.motion.omega = 10.0;
    // Five analysed periods: over two, the wall-rattle noise alone moved the phase by ~5°.
    case.motion.periods = 6.0;
    case.motion.ramp_periods = 0.0;
    case.motion.transient_periods = 1.0;
    let (amplitude, omega) = (0.002, 10.0);
    case.motion.harmonic = vec![HarmonicSection {
        dof: Dof::Heave,
        amplitude,
        omega,
        phase_deg: 0.0,
    }];
    case.validate().unwrap();
    let mut sim = Simulation::new(&case);
    let mass: Real = sim.fluid.mass.iter().sum();
    settle(&mut sim, 1.0, &mut Silent).unwrap();
    let mut forces = Forces::default();
    run_motion(sim, &case, &mut forces).expect("the heaving tank stays valid");
    let last = *forces.times.last().unwrap();
    let window = whole_period_window(0.0, last, omega, 1.0).unwrap();
    let harmonic = first_harmonic(&forces.times, &forces.force_y, omega, window).unwrap();
    let expected = mass * amplitude * omega * omega;
    // 5%: the liquid is nearly rigid at ω = 1.2 ω_1 with 2 mm of heave (no surface wave is
    // forced by a vertical motion of a level surface); what remains is wall-rattle noise.
    assert!(
        (harmonic.amplitude / expected - 1.0).abs() < 0.05,
        "first harmonic of F_y {:.4} N/m vs m A ω² = {expected:.4}",
        harmonic.amplitude
    );
    assert!(
        harmonic.phase.abs() < 5f64.to_radians(),
        "phase {}",
        harmonic.phase
    );
    let mean = forces.force_y.iter().sum::<Real>() / forces.force_y.len() as Real;
    assert!(
        (mean / (-mass * GRAVITY) - 1.0).abs() < 0.01,
        "mean F_y {mean}"
    );
}

#[test]
fn a_displaced_tank_at_rest_feels_the_same_loads_about_its_axis() {
    // Sway x = A cos ωt and heave y = B cos ωt: before the motion starts the tank rests at
    // (A, B), its axis with it. The still, symmetric liquid then loads it exactly as the
    // upright tank at the origin: its weight m g pushing straight down, and the same moment
    // about the axis. (Taken about the earth origin, the moment would differ by m g A.)
    let mut case = common::coarse_case();
    case.motion.roll_amplitude_deg = 0.0;
    case.motion.ramp_periods = 0.0;
    let (sway, heave) = (0.05, 0.02);
    case.motion.harmonic = [(Dof::Sway, sway), (Dof::Heave, heave)]
        .into_iter()
        .map(|(dof, amplitude)| HarmonicSection {
            dof,
            amplitude,
            omega: 1.0,
            phase_deg: 90.0,
        })
        .collect();
    case.validate().unwrap();
    let settled_loads = |case: &slosh::case::Case| {
        let mut sim = Simulation::new(case);
        settle(&mut sim, 1.0, &mut Silent).unwrap();
        let mass: Real = sim.fluid.mass.iter().sum();
        let (pose, loads) = sim.current_loads();
        (pose, loads, mass)
    };
    let (pose, loads, mass) = settled_loads(&case);
    assert!(
        (pose.offset[0] - sway).abs() < 1e-12 && (pose.offset[1] - heave).abs() < 1e-12,
        "{pose:?}"
    );
    let mut upright = case.clone();
    upright.motion.harmonic.clear();
    let (_, reference, _) = settled_loads(&upright);
    let weight = mass * GRAVITY;
    // 1% of m g: the settled lattice is the same in both tanks up to rounding of the shifted
    // coordinates; the old earth-origin moment would differ by m g A = 9.4 N·m/m.
    assert!(
        (loads.moment - reference.moment).abs() < 0.01 * weight * sway,
        "moment {:.4} N·m/m displaced vs {:.4} upright (m g A = {:.3})",
        loads.moment,
        reference.moment,
        weight * sway
    );
    assert!(
        (loads.force_y / -weight - 1.0).abs() < 0.01,
        "F_y {}",
        loads.force_y
    );
    assert!(loads.force_x.abs() < 0.01 * weight, "F_x {}", loads.force_x);
}

#[test]
fn sway_below_resonance_lags_the_displacement_by_half_a_period() {
    // Sway x = A sin ωt well below the first mode: the liquid follows the apparent gravity
    // (−ẍ, −g) as if the tank were heeled by ẍ/g = −(A ω²/g) sin ωt, so the moment about the
    // axis is that heel's quasi-static moment: opposite to the displacement (180° lag), of
    // amplitude K A ω²/g with K the static moment per radian of heel.
    let mut case = common::coarse_case();
    case.motion.roll_amplitude_deg = 0.0;
    let omega = 0.3 * case.first_sloshing_frequency();
    // An apparent heel of 1°: smaller ones move the surface by a fraction of a particle
    // spacing, where the model's moment falls short of the quasi-static one (also in roll).
    let heel = 1f64.to_radians();
    let amplitude = GRAVITY * heel / (omega * omega);
    case.motion.omega = omega;
    case.motion.harmonic = vec![HarmonicSection {
        dof: Dof::Sway,
        amplitude,
        omega,
        phase_deg: 0.0,
    }];
    case.motion.periods = 3.0;
    case.motion.transient_periods = 1.0;
    case.validate().unwrap();
    assert_eq!(case.phase_reference(), Dof::Sway);
    let result = run_case(&case, &mut Silent).expect("the swaying tank stays valid");
    let lag = result.response.phase_lag.to_degrees();
    let area = case.liquid.depth * case.tank.breadth;
    let expected = case
        .tank_shape()
        .quasi_static_amplitude(heel, area, case.liquid.density);
    let ratio = result.response.moment.amplitude / expected;
    // 20°: a roll of 1° at this frequency lags its quasi-static moment by 13° in this model
    // (the first mode's response with its damping); the sway should lag 180° more.
    assert!(
        (lag - 180.0).abs() < 20.0,
        "phase lag {lag:.1}° against the sway"
    );
    // The first mode amplifies the quasi-static moment by up to 1/(1 − 0.3²) = 1.10; 5% below
    // it for the discretisation, as in the quasi-static roll test of the sweep.
    assert!(
        (0.95..1.2).contains(&ratio),
        "moment {:.4} N·m/m against quasi-static {expected:.4}",
        result.response.moment.amplitude
    );
    // The same tank rolled by the same 1° instead: the two frames are equivalent up to the
    // roll's own angular acceleration, θ̈ r ≈ ω² r/g = 2% of the tilted gravity at the walls.
    let mut rolled = case.clone();
    rolled.motion.harmonic.clear();
    rolled.motion.roll_amplitude_deg = 1.0;
    let roll = run_case(&rolled, &mut Silent).expect("the rolling tank stays valid");
    let roll_lag = roll.response.phase_lag.to_degrees();
    let amplitudes = result.response.moment.amplitude / roll.response.moment.amplitude;
    assert!(
        (amplitudes - 1.0).abs() < 0.03,
        "sway moment {amplitudes:.4} × the roll's"
    );
    assert!(
        (lag - 180.0 - roll_lag).abs() < 3.0,
        "sway lag {lag:.1}° vs roll lag {roll_lag:.1}° + 180°"
    );
}
