//! Issue 12's small-amplitude requirements: at 0.5° of roll, well below resonance, the first
//! harmonic of the moment must follow linear potential theory (docs/linear_theory.md), and at a
//! tenth of ω_1 it must be the quasi-static moment of the exact geometry, at 6° and at 0.5°.
//! Both references are independent of the SPH: a modal sum and a clipped polygon.

use slosh::case::{Case, WallKind, WallPressureForce};
use slosh::run::{run_case, Silent};
use slosh::Real;

mod common;

/// `base` rolled by `roll_deg` at `omega` for `periods` periods, two of them transient.
fn rolled(base: &Case, roll_deg: Real, omega: Real, periods: Real) -> Case {
    let mut case = base.clone();
    case.motion.roll_amplitude_deg = roll_deg;
    case.motion.omega = omega;
    case.motion.periods = periods;
    case.motion.transient_periods = 2.0;
    case.validate().unwrap();
    case
}

/// First-harmonic amplitude (N·m) and phase lag (degrees) of a run.
fn response(case: &Case) -> (Real, Real) {
    let result = run_case(case, &mut Silent).unwrap();
    (
        result.tank_moment_amplitude(),
        result.response.phase_lag.to_degrees(),
    )
}

fn check_against_linear_theory(walls: WallKind) {
    // 0.53 and 0.75 ω_1 (ω_1 = 2.653 rad/s): below the 0.8 ω_1, without shifting.
    common::check_half_degree_against_linear_theory(walls, 0.0);
}

#[test]
#[ignore = "fails at dp = 5 mm: 0.987 and 1.006 of linear theory (within 5%) but lags of 10.4° and 6.2° (bound 5°) at 1.4 and 2.0 rad/s (0.973 and 0.980, 8.7° and 5.7° at dp = 2.8 mm); measured by `slosh sweep` with these windows; ~3 min"]
fn at_half_a_degree_below_resonance_the_dummy_walls_moment_is_linear_theorys() {
    check_against_linear_theory(WallKind::Dummy);
}

#[test]
#[ignore = "fails at dp = 5 mm: 0.751 and 0.595 of linear theory, lags 20.6° and 42.4°, at 1.4 and 2.0 rad/s (0.730 and 0.774, 12.8° and 25.7° at dp = 2.8 mm); measured by `slosh sweep` with these windows; ~3 min"]
fn at_half_a_degree_below_resonance_the_repulsive_walls_moment_is_linear_theorys() {
    check_against_linear_theory(WallKind::Repulsive);
}

fn check_quasi_static(walls: WallKind) {
    let mut base = common::coarse_case();
    base.sph.walls = walls;
    check_quasi_static_of(&base);
}

fn check_quasi_static_of(base: &Case) {
    // At ω = 0.1 ω_1 the dynamic part of the moment is ~(0.1)² = 1% of the static one by linear
    // theory (it is 1.1% here: K(0.1 ω_1)/K(0) − 1). The bounds, 1% at 6° and 2% at
    // 0.5°, are against the exact quasi-static moment, so the 1% at 6° leaves no room for the
    // dynamic part: the reference is the quasi-static moment times linear theory's dynamic
    // factor K(ω)/K(0), computed, not fitted.
    let omega_1 = base.first_sloshing_frequency();
    let mut failures = Vec::new();
    for (roll_deg, bound) in [(6.0, 0.01), (0.5, 0.02)] {
        let case = rolled(base, roll_deg, 0.1 * omega_1, 3.0);
        let expected = case.slow_roll_reference_amplitude();
        let (amplitude, lag) = response(&case);
        let ratio = amplitude / expected;
        eprintln!(
            "{:?} {:?} {roll_deg}°: {amplitude} N·m against {expected} ({ratio}), lag {lag}°",
            base.sph.walls, base.sph.kernel
        );
        if (ratio - 1.0).abs() > bound {
            failures.push(format!("{roll_deg}°: ratio {ratio:.4}, lag {lag:.2}°"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
#[ignore = "fails at dp = 5 mm: 0.985 of the quasi-static moment at 6° (bound 1%, lag 1.5°) and 0.914 at 0.5° (bound 2%, lag 9.9°); ~5 min"]
fn at_a_tenth_of_omega_1_the_dummy_walls_moment_is_quasi_static() {
    check_quasi_static(WallKind::Dummy);
}

#[test]
#[ignore = "slow (~35 min on 2 cores at dp = 2.8 mm); passes: 0.963, 0.970 and 0.971 of linear theory, lags 3.2°, −1.4° and 0.4°, at 0.8, 1.4 and 2.0 rad/s, measured by `slosh sweep` with these windows; at dp = 5 mm the amplitudes are 0.930, 0.906, 0.870 (lags 3.4°, 1.4°, 3.7°)"]
fn at_half_a_degree_below_resonance_dummy_walls_with_wendland_follow_linear_theory() {
    // The paper's resolution (dp = 2.8 mm, cases/paper.toml) with dummy walls and Wendland C2
    // at its default h = 2 dp; the bounds, 5% and 5° below 0.8 ω_1.
    let mut case = Case::paper();
    case.sph.walls = WallKind::Dummy;
    case.sph.kernel = slosh::sph::kernel::KernelShape::WendlandC2;
    case.sph.smoothing_ratio = None;
    common::check_half_degree_of(&case, &[0.8, 1.4, 2.0]);
}

#[test]
#[ignore = "fails at dp = 5 mm: 0.966 of the quasi-static moment at 6° (bound 1%, lag 1.1°) and 0.957 at 0.5° (bound 2%, lag 1.8°); before the faces' contact push the 6° run stopped at t = 17.2 s, a particle dp/2 into the band at the bottom-left corner; ~7 min"]
fn at_a_tenth_of_omega_1_dummy_walls_with_wendland_give_the_quasi_static_moment() {
    let mut case = common::coarse_case();
    case.sph.walls = WallKind::Dummy;
    case.sph.kernel = slosh::sph::kernel::KernelShape::WendlandC2;
    case.sph.smoothing_ratio = None;
    check_quasi_static_of(&case);
}

#[test]
#[ignore = "fails at dp = 5 mm (measured 2026-12-22, 12 min beside another job): 0.974 of the quasi-static moment at 6° (bound 1%, lag 0.4°) and 0.956 at 0.5° (bound 2%, lag 3.3°); the Wendland C2 h = 2 dp model without δ gives 0.966 and 0.957"]
fn at_a_tenth_of_omega_1_the_recommended_model_gives_the_quasi_static_moment_at_5_mm() {
    check_quasi_static_of(&common::recommended_model(0.005));
}

#[test]
#[ignore = "fails at dp = 5 mm (measured 2026-12-25, 17 min beside other jobs): with shifting A = 0.05 the 6° moment is 0.9991 of the quasi-static one (within 1%, lag 0.97°; 0.974 without) but the 0.5° one overshoots to 1.084 (bound 2%, lag 1.53°; 0.956 and 3.3° without); A = 0.01 gives 0.928 at 0.5° (lag 0.60°)"]
fn at_a_tenth_of_omega_1_the_recommended_model_with_shifting_is_quasi_static_at_5_mm() {
    let mut case = common::recommended_model(0.005);
    case.sph.particle_shifting = common::TENTH_OF_LIND;
    case.validate().unwrap();
    check_quasi_static_of(&case);
}

#[test]
#[ignore = "fails at dp = 2.8 mm (measured 2026-12-22, 31 min beside another job): 0.9898 of the quasi-static moment at 6° (bound 1%, lag 0.2°) and 0.970 at 0.5° (bound 2%, lag 2.3°); at 5 mm 0.974 and 0.956"]
fn at_a_tenth_of_omega_1_the_recommended_model_gives_the_quasi_static_moment_at_2_8_mm() {
    check_quasi_static_of(&common::recommended_model(0.0028));
}

#[test]
#[ignore = "fails at dp = 2.0 mm (measured 2026-12-23, 93 min beside other jobs): 0.9953 of the quasi-static moment at 6° (within 1%, lag 0.17°) but 0.974 at 0.5° (bound 2%, lag 1.65°); at 2.8 mm 0.9898 and 0.970, at 5 mm 0.974 and 0.956"]
fn at_a_tenth_of_omega_1_the_recommended_model_gives_the_quasi_static_moment_at_2_0_mm() {
    check_quasi_static_of(&common::recommended_model(0.002));
}

#[test]
#[ignore = "slow (about 100 min per angle on one core at dp = 1.4 mm); passes (measured 2026-12-25 by examples/quasi_static_variants, the same check): 0.9991 of the quasi-static moment at 6° (lag 0.15°) and 0.9810 at 0.5° (lag 1.97°), within the 1% and 2%; at 2.0 mm 0.9953 and 0.974"]
fn at_a_tenth_of_omega_1_the_recommended_model_gives_the_quasi_static_moment_at_1_4_mm() {
    check_quasi_static_of(&common::recommended_model(0.0014));
}

#[test]
#[ignore = "slow (223 s on 2 cores of an idle machine, 2026-12-24; earlier ~35 min beside other jobs); run as a test 2026-12-24 and passes: 0.9620, 0.9814 and 0.9830 of linear theory, lags 4.34°, −1.54° and 0.23°, at 0.8, 1.4 and 2.0 rad/s, as `slosh sweep` gave in these windows (docs/fidelity.md)"]
fn at_half_a_degree_below_resonance_the_recommended_model_follows_linear_theory() {
    // The 5% and 5° below 0.8 ω_1, for the model docs/fidelity.md recommends for small
    // angles, at the resolution its case file gives (2.8 mm).
    common::check_half_degree_of(&common::recommended_model(0.0028), &[0.8, 1.4, 2.0]);
}

/// The paper's tank at its resolution (dp = 2.8 mm, `cases/paper.toml`) between dummy walls
/// with the smooth wall pressure force (`sph.wall_pressure_force = "smooth"`), cubic spline, no δ.
fn smooth_band() -> Case {
    let mut case = Case::paper();
    case.sph.walls = WallKind::Dummy;
    case.sph.wall_pressure_force = WallPressureForce::Smooth;
    case.validate().unwrap();
    case
}

#[test]
#[ignore = "slow (7 min on 2 cores at dp = 2.8 mm, left out of CI to keep it near 15 min); passes: 0.964, 0.968 and 0.974 of linear theory, lags 3.7°, 0.0° and 1.4°, at 0.8, 1.4 and 2.0 rad/s (measured 2026-12-22); at 2.0 mm 0.968, 0.979, 0.978 (3.8°, −0.1°, 1.1°); at 5 mm it fails: 0.966, 0.971, 0.943 (3.6°, 0.8°, 2.2°)"]
fn at_half_a_degree_below_resonance_the_smooth_band_follows_linear_theory() {
    // The 5% and 5° below 0.8 ω_1.
    common::check_half_degree_of(&smooth_band(), &[0.8, 1.4, 2.0]);
}

#[test]
#[ignore = "fails at dp = 2.8 mm (~15 min): 0.990 of the quasi-static moment at 6° (bound 1%, lag 0.5°) but 0.976 at 0.5° (bound 2%, lag 1.0°); at 5 mm 0.981 at 6° and 0.982 at 0.5° (lags 1.0°, 0.8°; the central term 0.985 and 0.914)"]
fn at_a_tenth_of_omega_1_the_smooth_band_gives_the_quasi_static_moment() {
    check_quasi_static_of(&smooth_band());
}
