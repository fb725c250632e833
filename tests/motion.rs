//! Sway and heave: the walls translate with the tank, and the liquid's load obeys the momentum
//! balance.

mod common;

use slosh::analysis::{first_harmonic, whole_period_window};
use slosh::case::HarmonicSection;
use slosh::motion::Dof;
use slosh::run::{run_motion, settle, Observer, Sample, Silent};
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
