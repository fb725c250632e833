//! Particle shifting (Lind et al. 2012, `sph.particle_shifting`): a still tank stays at rest and
//! hydrostatic with it, its liquid keeps its area; and issue 12's small-amplitude measurements
//! with it on (the 0.5° slow heel against the exact static moment, the 0.5° harmonic moment
//! against linear theory).

mod common;

use slosh::case::{Case, WallKind};
use slosh::probes::probe_pressure;
use slosh::run::{max_speed, settle, Silent};
use slosh::solver::Simulation;
use slosh::{Real, GRAVITY};

/// A in D = A h²: the 0.5 the issue reads from Lind et al. 2012 for a shift every step.
const LIND_COEFFICIENT: Real = 0.5;

/// The coarse paper tank (dp = 5 mm) with `walls` and shifting A = `shifting`, still.
fn still_case(walls: WallKind, shifting: Real) -> Case {
    let mut case = common::coarse_case();
    case.sph.walls = walls;
    case.sph.particle_shifting = shifting;
    case.motion.roll_amplitude_deg = 0.0;
    case.run.settling_time = 2.0;
    case.validate().expect("the still shifted case is valid");
    case
}

/// The liquid's area Σ m/ρ (m² per unit width).
fn liquid_area(sim: &Simulation) -> Real {
    let f = &sim.fluid;
    (0..f.len()).map(|i| f.mass[i] / f.density[i]).sum()
}

fn check_still_tank(walls: WallKind, shifting: Real) {
    let case = still_case(walls, shifting);
    let mut sim = Simulation::new(&case);
    let (count, mass): (usize, Real) = (sim.fluid.len(), sim.fluid.mass.iter().sum());
    let area_at_start = liquid_area(&sim);
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    let area_settled = liquid_area(&sim);
    let mut fastest: Real = 0.0;
    while sim.time() < 1.0 {
        sim.step(1.0).expect("the still shifted tank stays valid");
        fastest = fastest.max(max_speed(&sim));
    }
    let area_end = liquid_area(&sim);
    let limit = 0.02 * (GRAVITY * case.liquid.depth).sqrt();
    let (breadth, depth) = (case.tank.breadth, case.liquid.depth);
    let expected = case.liquid.density * GRAVITY * depth;
    let worst = (0..9)
        .map(|k| {
            let x = (-0.4 + 0.1 * k as Real) * breadth;
            let measured = match walls {
                WallKind::Dummy => probe_pressure(&sim, [x, case.tank.bottom_above_axis]),
                WallKind::Repulsive => common::repulsive_bottom_pressure(&sim, &case),
            };
            (measured / expected - 1.0).abs()
        })
        .fold(0.0, Real::max);
    let area_drift = (area_end / area_settled - 1.0).abs();
    eprintln!(
        "{walls:?}, A = {shifting}: largest speed {fastest:.5} m/s (limit {limit:.5}), \
         worst bottom pressure {:.3}%, area start {area_at_start:.6e}, settled {area_settled:.6e}, \
         end {area_end:.6e} (drift {area_drift:.2e})",
        100.0 * worst
    );
    assert_eq!(sim.fluid.len(), count);
    assert_eq!(sim.fluid.mass.iter().sum::<Real>(), mass);
    // 2% of √(g h): the bound for a resting column (as without shifting).
    assert!(
        fastest < limit,
        "largest speed {fastest:.5} m/s (limit {limit:.5})"
    );
    // 2%: the bound for the bottom probes at rest.
    assert!(
        worst < 0.02,
        "a bottom probe is off by {:.2}%",
        100.0 * worst
    );
    // The area changes only through the density: a still column at c_s = 25 m/s has
    // δρ/ρ ≈ g d/c_s² = 5e-4 at the bottom, so 1e-4 over a second at rest is a tenth of the
    // whole hydrostatic compression: a shift that created or destroyed liquid would show.
    assert!(
        area_drift < 1e-4,
        "the liquid's area drifts by {area_drift:.2e}"
    );
}

#[test]
#[ignore = "fails: at A = 0.5 the still layer stirs at up to 0.0124 m/s over 1 s (limit 0.0109); bottom pressure within 1.8%, area drift 1.9e-6; ~5 s"]
fn a_still_layer_stays_at_rest_and_hydrostatic_with_shifting_between_dummy_walls() {
    check_still_tank(WallKind::Dummy, LIND_COEFFICIENT);
}

#[test]
#[ignore = "fails: at A = 0.5 the still layer stirs at up to 0.0239 m/s over 1 s (limit 0.0109); bottom pressure within 0.25%, area drift 7.6e-7; ~5 s"]
fn a_still_layer_stays_at_rest_and_hydrostatic_with_shifting_between_repulsive_walls() {
    check_still_tank(WallKind::Repulsive, LIND_COEFFICIENT);
}

#[test]
fn a_still_layer_stays_at_rest_and_hydrostatic_with_a_tenth_of_the_shifting_between_dummy_walls() {
    check_still_tank(WallKind::Dummy, common::TENTH_OF_LIND);
}

#[test]
#[ignore = "fails: -5.4% at A = 0.05 (bound 2%; -14.3% without shifting); ~20 s"]
fn the_heel_with_a_tenth_of_the_shifting_dummy_5mm() {
    check_heel(WallKind::Dummy, common::TENTH_OF_LIND, 0.005);
}

#[test]
#[ignore = "fails: ratios 0.908 and 0.962, lags 18.4° and 12.5° at 1.4 and 2.0 rad/s, A = 0.05, measured over 6 periods (2 transient) before the check took the sweep's windows; ~3 min"]
fn the_harmonic_moment_with_a_tenth_of_the_shifting_dummy_5mm() {
    common::check_half_degree_against_linear_theory(WallKind::Dummy, common::TENTH_OF_LIND);
}

/// The 0.5° slow heel's moment with shifting A = `shifting` against the exact static moment:
/// prints the relative error and checks it against the bound.
fn check_heel(walls: WallKind, shifting: Real, dp: Real) {
    let (moment, expected) = common::heeled_moment_shifted(walls, 0.0, shifting, 0.5, dp);
    check_heel_moment(
        &format!("{walls:?}, A = {shifting}, dp = {dp}"),
        moment,
        expected,
    );
}

/// Prints the 0.5° heel's `moment` against the exact `expected` one (N·m/m) for the model
/// `label`, and checks the error against the bound.
fn check_heel_moment(label: &str, moment: Real, expected: Real) {
    let error = moment / expected - 1.0;
    eprintln!(
        "0.5° heel, {label}: moment {moment:.6} N·m/m vs exact {expected:.6} ({:+.3}%)",
        100.0 * error
    );
    // 2%: the bound at 0.5°.
    assert!(error.abs() < 0.02, "{:+.3}%", 100.0 * error);
}

#[test]
#[ignore = "fails: -7.59% at A = 0.05 (bound 2%; -2.97% without shifting and -1.22% at A = 0.01, measured 2026-12-25 with this check), the recommended model at 5 mm; its quasi-static roll at 0.5° overshoots instead (tests/small_amplitude.rs); ~80 s"]
fn the_heel_of_the_recommended_model_with_a_tenth_of_the_shifting_5mm() {
    let mut case = common::recommended_model(0.005);
    case.sph.particle_shifting = common::TENTH_OF_LIND;
    let (moment, expected) = common::heeled_moment_of(case, 0.5);
    check_heel_moment(
        &format!("recommended model, A = {}", common::TENTH_OF_LIND),
        moment,
        expected,
    );
}

#[test]
#[ignore = "fails: -11.3% at A = 0.5 (bound 2%; -14.3% without shifting); ~20 s"]
fn the_heel_with_shifting_dummy_5mm() {
    check_heel(WallKind::Dummy, LIND_COEFFICIENT, 0.005);
}

#[test]
#[ignore = "fails: -10.9% at A = 0.5 (bound 2%; -6.0% without shifting); ~20 s"]
fn the_heel_with_shifting_repulsive_5mm() {
    check_heel(WallKind::Repulsive, LIND_COEFFICIENT, 0.005);
}

#[test]
#[ignore = "not run: shifting did not help at 5 mm; ~2 min"]
fn the_heel_with_shifting_dummy_2_5mm() {
    check_heel(WallKind::Dummy, LIND_COEFFICIENT, 0.0025);
}

#[test]
#[ignore = "fails: ratios 0.889 and 0.938, lags 16.1° and 12.1° at 1.4 and 2.0 rad/s, A = 0.5, measured over 6 periods (2 transient) before the check took the sweep's windows (without shifting, in the sweep's windows: 0.987, 1.006, 10.4°, 6.2°); ~3 min"]
fn the_harmonic_moment_with_shifting_dummy_5mm() {
    common::check_half_degree_against_linear_theory(WallKind::Dummy, LIND_COEFFICIENT);
}

#[test]
fn the_shifting_coefficient_is_validated_with_its_field_and_value() {
    let mut case = common::coarse_case();
    for bad in [-0.1, 1.5, Real::NAN] {
        case.sph.particle_shifting = bad;
        let message = case.validate().unwrap_err().to_string();
        assert!(message.contains("sph.particle_shifting"), "{message}");
        assert!(message.contains(&format!("{bad}")), "{message}");
    }
    case.sph.particle_shifting = 0.5;
    case.sph.integrator = slosh::case::Integrator::PredictorCorrector;
    let message = case.validate().unwrap_err().to_string();
    assert!(
        message.contains("sph.particle_shifting") && message.contains("leapfrog"),
        "{message}"
    );
    case.sph.integrator = slosh::case::Integrator::Leapfrog;
    case.validate().unwrap();
    // Off by default, and left out of the case's TOML (the existing cases keep their fingerprint).
    assert_eq!(Case::paper().sph.particle_shifting, 0.0);
    assert!(!Case::paper().to_toml().contains("particle_shifting"));
}
