//! `slosh sweep` and `slosh report` at a coarse resolution: response shape, the quasi-static
//! limit, resume, refusal of another case, and the figures.

mod common;

use slosh::sweep::{run_sweep, QuietSweep, SweepError, SweepFolder};
use slosh::Real;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

use common::small_case;

#[test]
fn response_peaks_at_resonance_and_lags_more_above_it() {
    let case = common::coarse_case();
    let omega_1 = case.first_sloshing_frequency();
    let omegas = [0.5 * omega_1, omega_1, 2.0 * omega_1];
    let dir = scratch("shape");
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let outcome = run_sweep(&case, &omegas, 1.0, &folder, false, &[], &QuietSweep).unwrap();
    let r = &outcome.results;
    assert_eq!(r.len(), 3);
    assert!(
        r[1].amplitude_nm > r[0].amplitude_nm && r[1].amplitude_nm > r[2].amplitude_nm,
        "amplitudes {:?}",
        r.iter().map(|x| x.amplitude_nm).collect::<Vec<_>>()
    );
    assert!(
        r[0].phase_lag_deg < 45.0,
        "lag at ω_1/2: {}",
        r[0].phase_lag_deg
    );
    assert!(
        r[2].phase_lag_deg > 90.0,
        "lag at 2ω_1: {}",
        r[2].phase_lag_deg
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn slow_roll_gives_the_quasi_static_moment() {
    let case = common::coarse_case();
    let omega = 0.1 * case.first_sloshing_frequency();
    let dir = scratch("quasi");
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let outcome = run_sweep(&case, &[omega], 1.0, &folder, false, &[], &QuietSweep).unwrap();
    let result = &outcome.results[0];
    // The quasi-static first harmonic of the tank as drawn, from the geometry (results.csv).
    let expected = result.quasi_static_amplitude_nm;
    // 5% and 5°: the bounds; at 0.1 ω_1 the dynamic part of the moment is about
    // (0.1)² = 1% of the static one.
    assert!(
        (result.amplitude_nm / expected - 1.0).abs() < 0.05,
        "amplitude {} vs quasi-static {expected}",
        result.amplitude_nm
    );
    assert!(
        result.phase_lag_deg.abs() < 5.0,
        "lag {}",
        result.phase_lag_deg
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The physics columns of a result (wall time differs between runs).
fn physics(r: &slosh::sweep::FrequencyResult) -> (Real, Real, Real, u64, usize) {
    (
        r.omega,
        r.amplitude_nm,
        r.phase_lag_deg,
        r.steps,
        r.periods_analysed,
    )
}

#[test]
fn an_interrupted_sweep_resumes_with_the_same_results() {
    let case = small_case();
    let omegas = [10.0, 16.0];
    let whole = scratch("whole");
    let folder = SweepFolder::open(&whole, &case).unwrap();
    let uninterrupted = run_sweep(&case, &omegas, 1.0, &folder, false, &[], &QuietSweep).unwrap();
    // A sweep stopped after its first frequency left only that one's files.
    let resumed_dir = scratch("resumed");
    let folder = SweepFolder::open(&resumed_dir, &case).unwrap();
    run_sweep(&case, &omegas[..1], 1.0, &folder, false, &[], &QuietSweep).unwrap();
    let resumed = run_sweep(&case, &omegas, 1.0, &folder, false, &[], &QuietSweep).unwrap();
    assert_eq!(resumed.skipped, vec![10.0]);
    assert_eq!(resumed.computed, vec![16.0]);
    let a: Vec<_> = uninterrupted.results.iter().map(physics).collect();
    let b: Vec<_> = resumed.results.iter().map(physics).collect();
    assert_eq!(a, b);
    // --force recomputes; a changed case in the same folder is refused, naming the folder.
    let forced = run_sweep(&case, &omegas[..1], 1.0, &folder, true, &[], &QuietSweep).unwrap();
    assert_eq!(forced.computed, vec![10.0]);
    let mut other = case.clone();
    other.liquid.depth = 0.025;
    drop(folder); // releases the folder's lock
    match SweepFolder::open(&resumed_dir, &other) {
        Err(e @ SweepError::OtherCase { .. }) => {
            assert!(e.to_string().contains(&resumed_dir.display().to_string()))
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&resumed_dir);
}

#[test]
fn report_rebuilds_every_figure() {
    let case = small_case();
    let dir = scratch("report");
    std::fs::create_dir_all(&dir).unwrap();
    let case_path = dir.join("input.toml");
    std::fs::write(&case_path, case.to_toml()).unwrap();
    let reference = dir.join("reference.input.csv");
    std::fs::write(&reference, "omega,amplitude,phase\n12,0.5,40\n14,0.4,60\n").unwrap();
    let out = dir.join("out");
    common::slosh_ok(&[
        "sweep",
        case_path.to_str().unwrap(),
        "--omegas",
        "12,14,16",
        "--surface-omegas",
        "14",
        "--out",
        out.to_str().unwrap(),
        "--reference",
        reference.to_str().unwrap(),
    ]);
    let figures = out.join("figures");
    std::fs::remove_dir_all(&figures).unwrap();
    common::slosh_ok(&["report", out.to_str().unwrap()]);
    for name in [
        "amplitude",
        "phase_lag",
        "phase_diagram",
        "surface_omega_14.0000_theta0",
        "surface_omega_14.0000_thetamax",
    ] {
        let png = std::fs::read(figures.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is not a PNG");
        let svg = std::fs::read_to_string(figures.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}.svg"
        );
    }
    // Three SPH points (plus one legend marker) and two reference triangles (plus one); a
    // hollow ring (plus one in the legend) around each point whose window's halves differ by
    // more than 3% of its amplitude or 3°, read from results.csv's drift columns.
    let amplitude = std::fs::read_to_string(figures.join("amplitude.svg")).unwrap();
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(results.lines().count(), 1 + 3);
    let header: Vec<&str> = results.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let unsteady = results
        .lines()
        .skip(1)
        .filter(|row| {
            let cells: Vec<&str> = row.split(',').collect();
            let value = |name: &str| cells[at(name)].parse::<Real>().unwrap();
            (value("amplitude_drift_Nm") / value("amplitude_Nm")).abs() > 0.03
                || value("phase_lag_drift_deg").abs() > 3.0
        })
        .count();
    let circles = common::svg_elements(&amplitude, "circle");
    let rings = circles
        .iter()
        .filter(|c| c.contains("fill=\"none\""))
        .count();
    let rings_expected = if unsteady > 0 { unsteady + 1 } else { 0 };
    assert_eq!(rings, rings_expected, "rings of unsettled points");
    assert_eq!(circles.len() - rings, 3 + 1, "SPH points");
    assert_eq!(
        amplitude.contains("window not settled"),
        unsteady > 0,
        "the rings' legend"
    );
    assert_eq!(
        amplitude.matches("<polygon").count(),
        2 + 1,
        "reference points"
    );
    // The linear-theory column holds the library's value at each row's ω (written to 7
    // significant digits: 1e-6), and the figures draw it with its label.
    let column = results
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "linear_theory_amplitude_Nm")
        .expect("a linear_theory_amplitude_Nm column");
    for row in results.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        let omega: Real = cells[0].parse().unwrap();
        let written: Real = cells[column].parse().unwrap();
        let (expected, _) = case.with_omega(omega).linear_theory_response().unwrap();
        assert!(
            (written / expected - 1.0).abs() < 1e-6,
            "ω = {omega}: {written} vs {expected}"
        );
    }
    // The period-to-period spread: in every row that analysed more than one period, a
    // standard deviation, so not negative and below the amplitude itself.
    let header: Vec<&str> = results.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|c| *c == name).unwrap();
    for row in results.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        let periods: usize = cells[at("periods_analysed")].parse().unwrap();
        let amplitude_nm: Real = cells[at("amplitude_Nm")].parse().unwrap();
        let sd: Option<Real> = cells[at("amplitude_period_sd_Nm")].parse().ok();
        let lag_sd: Option<Real> = cells[at("phase_lag_period_sd_deg")].parse().ok();
        let drift: Option<Real> = cells[at("amplitude_drift_Nm")].parse().ok();
        let lag_drift: Option<Real> = cells[at("phase_lag_drift_deg")].parse().ok();
        if periods > 1 {
            let (sd, lag_sd) = (sd.unwrap(), lag_sd.unwrap());
            assert!((0.0..amplitude_nm).contains(&sd) && lag_sd >= 0.0, "{row}");
            // The halves' means differ by at most twice the largest deviation from the mean,
            // which is at most sd·(n − 1)/√n (Samuelson's inequality); the written digits (4
            // significant, lags to 0.01°) allow 1e-3 and 0.01° of rounding.
            let bound = |sd: Real| 2.0 * sd * (periods as Real - 1.0) / (periods as Real).sqrt();
            let (drift, lag_drift) = (drift.unwrap(), lag_drift.unwrap());
            assert!(drift.abs() <= bound(sd) * 1.001 + 1e-12, "{row}");
            assert!(lag_drift.abs() <= bound(lag_sd) * 1.001 + 0.01, "{row}");
        } else {
            assert!(sd.is_none() && lag_sd.is_none(), "{row}");
            assert!(drift.is_none() && lag_drift.is_none(), "{row}");
        }
    }
    // The figures draw those spreads as bars, named in the legend.
    let spreads = results.lines().skip(1).any(|row| {
        let cells: Vec<&str> = row.split(',').collect();
        cells[at("amplitude_period_sd_Nm")].parse::<Real>().is_ok()
    });
    assert!(spreads, "no row with a spread: {results}");
    assert!(amplitude.contains("bars: ± s.d. of the single periods"));
    for name in ["amplitude", "phase_lag"] {
        let svg = std::fs::read_to_string(figures.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.contains("linear theory at θa"),
            "{name}.svg has no linear theory"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sway_case_sweeps_its_sway() {
    // The small tank swayed instead of rolled: the sweep moves the sway's frequency, measures
    // the lag against the sway and takes its quasi-static moment from the apparent heel.
    let mut case = small_case();
    case.motion.roll_amplitude_deg = 0.0;
    case.motion.harmonic = vec![slosh::case::HarmonicSection {
        dof: slosh::motion::Dof::Sway,
        amplitude: 0.002,
        omega: case.motion.omega,
        phase_deg: 0.0,
    }];
    case.validate().unwrap();
    let omega_1 = case.first_sloshing_frequency();
    let omegas = [0.5 * omega_1, 2.0 * omega_1];
    let dir = scratch("sway");
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let outcome = run_sweep(&case, &omegas, 1.0, &folder, false, &omegas, &QuietSweep).unwrap();
    let r = &outcome.results;
    // The sway's lag less 180° (the apparent gravity tilts the liquid away from the
    // displacement) behaves as the roll's lag in `response_peaks_at_resonance_...`.
    let roll_like = |lag: Real| lag.rem_euclid(360.0) - 180.0;
    assert!(
        roll_like(r[0].phase_lag_deg).abs() < 45.0,
        "lag {}",
        r[0].phase_lag_deg
    );
    assert!(
        roll_like(r[1].phase_lag_deg) > 90.0,
        "lag {}",
        r[1].phase_lag_deg
    );
    for (result, omega) in r.iter().zip(omegas) {
        let expected = case.tank_shape().quasi_static_sway_amplitude(
            0.002 * omega * omega,
            case.tank.breadth * case.liquid.depth,
            case.liquid.density,
        ) * case.tank.width;
        assert!(expected > 0.0);
        assert!((result.quasi_static_amplitude_nm / expected - 1.0).abs() < 1e-12);
        // Linear roll theory does not describe a sway: no value, rather than a wrong one.
        assert_eq!(result.linear_theory_amplitude_nm, None);
        // Free-surface pictures at the sway's zero up-crossing and maximum.
        for which in ["theta0", "thetamax"] {
            assert!(
                folder.surface_path(omega, which).exists(),
                "{which} at {omega}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_compares_a_second_wall_model_of_the_same_tank() {
    // Two small sweeps of one tank, the paper's walls and dummy walls, drawn on one figure; a
    // sweep of another tank is refused, naming the field. (Dummy walls with Wendland C2 lose a
    // particle into the side wall's band at ω = 12 in this coarse tank: docs/fidelity.md.)
    let repulsive = small_case();
    let mut dummy = small_case();
    dummy.sph.walls = slosh::case::WallKind::Dummy;
    dummy.validate().unwrap();
    let dir = scratch("compare");
    let (first, second) = (dir.join("repulsive"), dir.join("dummy"));
    for (case, out) in [(&repulsive, &first), (&dummy, &second)] {
        let folder = SweepFolder::open(out, case).unwrap();
        run_sweep(case, &[12.0, 14.0], 0.25, &folder, false, &[], &QuietSweep).unwrap();
    }
    let svg_of = |name: &str| std::fs::read_to_string(first.join(format!("figures/{name}.svg")));
    common::slosh_ok(&["report", first.to_str().unwrap()]);
    let alone = svg_of("amplitude").unwrap();
    let printed = common::slosh_ok(&[
        "report",
        first.to_str().unwrap(),
        "--compare",
        second.to_str().unwrap(),
    ]);
    let repulsive_label = "SPH, repulsive walls (the paper";
    let dummy_label = "SPH, dummy walls, cubic spline, dp = 5 mm";
    assert!(alone.contains(repulsive_label), "the single sweep's label");
    assert!(!alone.contains(dummy_label));
    for name in ["amplitude", "phase_lag", "phase_diagram"] {
        assert!(printed.contains(&format!("{name}.png")), "{printed}");
        let png = std::fs::read(first.join(format!("figures/{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is not a PNG");
        let svg = svg_of(name).unwrap();
        assert!(svg.contains(repulsive_label), "{name}.svg: first label");
        assert!(svg.contains(dummy_label), "{name}.svg: second label");
    }
    // The second sweep's two points and its legend marker are squares (`<rect`), the first's
    // stay filled circles (hollow ones ring the unsettled points of either sweep); the linear
    // theory and the quasi-static line are drawn once.
    let compared = svg_of("amplitude").unwrap();
    let count = |svg: &str, what: &str| svg.matches(what).count();
    let filled_circles = |svg: &str| {
        common::svg_elements(svg, "circle")
            .into_iter()
            .filter(|c| !c.contains("fill=\"none\""))
            .count()
    };
    assert_eq!(count(&compared, "<rect"), count(&alone, "<rect") + 2 + 1);
    assert_eq!(filled_circles(&compared), 2 + 1);
    assert_eq!(count(&compared, "linear theory at θa"), 1);
    assert_eq!(count(&compared, "\nquasi-static\n"), 1);
    // Another tank: refused before drawing, naming the field and both folders.
    let mut wider = small_case();
    wider.tank.breadth = 0.3;
    let other = dir.join("wider");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("case.toml"), wider.to_toml()).unwrap();
    let refused = common::slosh(&[
        "report",
        first.to_str().unwrap(),
        "--compare",
        other.to_str().unwrap(),
    ]);
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        message.contains("tank.breadth is 0.2 in") && message.contains("but 0.3 in"),
        "{message}"
    );
    assert!(message.contains(&other.display().to_string()), "{message}");
    assert_eq!(svg_of("amplitude").unwrap(), compared, "left as it was");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Records the failure records a sweep reports before computing their frequencies again.
#[derive(Default)]
struct FailedBefore(std::sync::Mutex<Vec<slosh::sweep::FailureRecord>>);

impl slosh::sweep::SweepObserver for FailedBefore {
    fn failed_before(&self, record: &slosh::sweep::FailureRecord, _path: &std::path::Path) {
        self.0.lock().unwrap().push(record.clone());
    }
}

/// The coarse paper tank rolled 20° at ω = 4.34 rad/s with a fifth of the paper's wall force:
/// the wave front reaches a wall and the step collapses about 1.3 s into the roll.
fn failing_case() -> slosh::case::Case {
    let mut case = common::coarse_case();
    case.motion.roll_amplitude_deg = 20.0;
    case.sph.boundary_force_coefficient = 0.002;
    case.run.settling_time = 0.5;
    case.validate().unwrap();
    case
}

#[test]
fn a_failed_frequency_leaves_why_in_its_folder_and_the_next_sweep_says_so() {
    let case = failing_case();
    let omega = 4.34;
    let dir = scratch("failed");
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let first = run_sweep(&case, &[omega], 1.0, &folder, false, &[], &QuietSweep);
    assert!(
        matches!(first, Err(SweepError::Run { .. })),
        "the weak walls held: {first:?}"
    );
    let record = folder.failure(omega).expect("a failure record");
    assert!(
        record.error.contains("time step collapsed"),
        "{}",
        record.error
    );
    assert_eq!(
        record.computation_fingerprint,
        slosh::sweep::computation_fingerprint(&case, omega, 1.0)
    );
    // The record is no result: nothing is rejected, results.csv has only its header.
    let stored = folder.write_results_csv().unwrap();
    assert!(stored.results.is_empty() && stored.rejected.is_empty());
    assert_eq!(folder.failures().unwrap(), vec![record.clone()]);
    // The next sweep says so before computing it again (and it fails again).
    let observer = FailedBefore::default();
    let second = run_sweep(&case, &[omega], 1.0, &folder, false, &[], &observer);
    assert!(second.is_err());
    assert_eq!(*observer.0.lock().unwrap(), vec![record]);
    let message =
        slosh::report::redraw_sweep(&folder, &case, &slosh::report::Reference::default(), None)
            .expect_err("nothing to draw")
            .to_string();
    assert!(
        message.contains("failed: ω = 4.34 rad/s"),
        "report without the failure: {message}"
    );
}

#[test]
fn a_computed_frequency_clears_its_old_failure_record() {
    let case = small_case();
    let omega = case.first_sloshing_frequency();
    let dir = scratch("cleared");
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let record = slosh::sweep::FailureRecord {
        omega,
        computation_fingerprint: slosh::sweep::computation_fingerprint(&case, omega, 1.0),
        error: "an earlier failure".into(),
    };
    std::fs::write(
        folder.failure_path(omega),
        toml::to_string(&record).unwrap(),
    )
    .unwrap();
    let observer = FailedBefore::default();
    run_sweep(&case, &[omega], 1.0, &folder, false, &[], &observer).unwrap();
    assert_eq!(*observer.0.lock().unwrap(), vec![record]);
    assert!(folder.failure(omega).is_none());
    assert!(!folder.failure_path(omega).exists());
}

#[test]
fn until_steady_runs_an_unsteady_frequency_on_from_where_the_policy_stopped() {
    let case = small_case();
    // Near ω_1 = 8.2 rad/s the response starts slowly: here the policy's windows at 8.2 and 9
    // rad/s differ between their halves by more than 3% (measured when the test was written),
    // the one at 16 rad/s does not; at 2.5 rad/s one period is analysed, which has no halves.
    let omegas = [2.5, 8.2, 9.0, 16.0];
    let windows = slosh::sweep::Windows {
        scale: 1.0,
        until_steady: Some(3.0),
    };
    let (policy_dir, steady_dir) = (scratch("policy"), scratch("until-steady"));
    let policy_folder = SweepFolder::open(&policy_dir, &case).unwrap();
    let policy = run_sweep(&case, &omegas, 1.0, &policy_folder, false, &[], &QuietSweep).unwrap();
    let steady_folder = SweepFolder::open(&steady_dir, &case).unwrap();
    let steady = run_sweep(
        &case,
        &omegas,
        windows,
        &steady_folder,
        false,
        &[],
        &QuietSweep,
    )
    .unwrap();
    let (mut extended, mut kept) = (0, 0);
    for (p, s) in policy.results.iter().zip(&steady.results) {
        assert_eq!(p.omega, s.omega);
        assert_eq!(s.until_steady, Some(3.0));
        assert_eq!(s.window.analysed_periods, p.window.analysed_periods);
        if p.unsteady_warning().is_none() {
            // Steady in the policy's window: the same run, the same numbers.
            assert_eq!(physics(p), physics(s), "ω = {}", p.omega);
            assert_eq!(s.window, p.window);
            kept += 1;
            continue;
        }
        extended += 1;
        // A window that --until-steady had to leave unsettled says how far it ran it.
        let left_unsettled = slosh::sweep::FrequencyResult {
            until_steady: Some(3.0),
            ..p.clone()
        };
        assert_eq!(
            left_unsettled.unsteady_warning().unwrap(),
            p.unsteady_warning().unwrap()
                + &format!(
                    "; it was run on to {} periods, as far as --until-steady 3 allows",
                    p.window.periods()
                )
        );
        // Run on by half windows (rounded up) until steady or the next step would pass 3×.
        let step = (p.window.analysed_periods / 2.0).ceil();
        let added = s.window.transient_periods - p.window.transient_periods;
        assert!(
            added >= step && (added / step).fract() == 0.0,
            "ω = {}: {added}",
            s.omega
        );
        let cap = 3.0 * p.window.periods();
        assert!(
            s.unsteady_warning().is_none() || s.window.periods() + step > cap,
            "ω = {}: stopped unsteady at {} of at most {cap} periods",
            s.omega,
            s.window.periods()
        );
        assert!(s.window.periods() <= cap);
        // It went on from where the policy's run stopped: the same time series before then.
        let series =
            |folder: &SweepFolder| std::fs::read_to_string(folder.series_path(p.omega)).unwrap();
        let (before, after) = (series(&policy_folder), series(&steady_folder));
        let end = p.window.periods() * 2.0 * std::f64::consts::PI / p.omega;
        assert_eq!(
            common::series_rows_before(&before, end),
            common::series_rows_before(&after, end),
            "ω = {}",
            p.omega
        );
        assert!(after.lines().count() > before.lines().count());
    }
    assert!(
        extended > 0,
        "no window of {omegas:?} was unsteady: the test shows nothing"
    );
    assert!(
        kept > 0,
        "every window of {omegas:?} was unsteady: the steady case is not shown"
    );
    // A result of the policy's window is not reused for --until-steady (nor the other way).
    assert_ne!(
        slosh::sweep::computation_fingerprint(&case, 16.0, 1.0),
        slosh::sweep::computation_fingerprint(&case, 16.0, windows)
    );
    let _ = std::fs::remove_dir_all(&policy_dir);
    let _ = std::fs::remove_dir_all(&steady_dir);
}
