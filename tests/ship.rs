//! `slosh ship` and `slosh tune` on real coarse sweeps of the small tank: the CSV and figures,
//! the quasi-static limit of the tank's moment per radian, the tank damping the resonance, and
//! the refusals of bad input.

mod common;

use slosh::case::Case;
use slosh::ship::{load_sweeps, study, ShipSection, SHIP_HEADER};
use slosh::sweep::{run_sweep, QuietSweep, SweepFolder};
use slosh::Real;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("ship-{name}"))
}

/// The swept roll amplitudes (degrees).
const AMPLITUDES: [Real; 2] = [3.0, 6.0];

/// Froude scale of the test's "ship": frequencies / 2, moments × 256.
const TANK_SCALE: Real = 4.0;

/// Two coarse sweeps of the small tank (B = 0.2 m, ω_1 = 8.2 rad/s, dp = 5 mm, 0.3 s of
/// settling) at 3° and 6°, each at 0.1, 0.5, 1 and 1.5 ω_1, run once for every test here;
/// the sweep case itself has no [ship] section.
struct Sweeps {
    case: Case,
    dirs: Vec<PathBuf>,
}

/// Held by each test that reads the sweep folders: reading locks a folder (as a sweep does), so
/// two readers at once would refuse each other.
static READERS: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn sweeps() -> &'static Sweeps {
    static SWEEPS: OnceLock<Sweeps> = OnceLock::new();
    SWEEPS.get_or_init(|| {
        // One folder per process: a runner that starts each test in its own process
        // (cargo nextest) runs this once per test, and the runs must not share a folder.
        let root = scratch(&format!("sweeps-{}", std::process::id()));
        let base = common::small_case();
        let omega_1 = base.first_sloshing_frequency();
        let omegas: Vec<Real> = [0.1, 0.5, 1.0, 1.5].iter().map(|f| f * omega_1).collect();
        let dirs = AMPLITUDES
            .iter()
            .map(|&amplitude| {
                let mut case = base.clone();
                case.motion.roll_amplitude_deg = amplitude;
                let dir = root.join(format!("sweep-{amplitude}deg"));
                let folder = SweepFolder::open(&dir, &case).unwrap();
                run_sweep(&case, &omegas, 1.0, &folder, false, &[], &QuietSweep).unwrap();
                dir
            })
            .collect();
        Sweeps { case: base, dirs }
    })
}

/// The test ship: natural frequency at the tank's ω_1 (ship scale), restoring moment 20 times
/// the tank's quasi-static moment per radian at 6° (ship scale), B1 at 2% of critical, and an
/// external moment that rolls it by 20° at resonance without the tank (with the tank, its roll
/// then crosses the swept 3° near the resonance, so that both flags appear).
fn test_ship(case: &Case) -> ShipSection {
    let omega_n = case.first_sloshing_frequency() / TANK_SCALE.sqrt();
    let mut six = case.clone();
    six.motion.roll_amplitude_deg = 6.0;
    let quasi_static = six.quasi_static_amplitude() / six.roll_amplitude() * TANK_SCALE.powi(4);
    let restoring = 20.0 * quasi_static;
    let inertia = restoring / (omega_n * omega_n);
    let linear_damping = 0.02 * 2.0 * (restoring * inertia).sqrt();
    ShipSection {
        tank_scale: TANK_SCALE,
        ..ShipSection::linear(
            inertia,
            linear_damping,
            restoring,
            20.0_f64.to_radians() * linear_damping * omega_n,
        )
    }
}

/// Writes `case` with `ship` as `name` in `dir`.
fn write_case(dir: &Path, name: &str, case: &Case, ship: Option<ShipSection>) -> PathBuf {
    let mut case = case.clone();
    case.ship = ship;
    let path = dir.join(name);
    std::fs::write(&path, case.to_toml()).unwrap();
    path
}

fn columns(line: &str) -> Vec<&str> {
    line.split(',').collect()
}

#[test]
fn slosh_ship_writes_the_response_and_the_figures() {
    let s = sweeps();
    let _reading = READERS.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("cli");
    let ship = test_ship(&s.case);
    // The [ship] section leaves the fingerprint alone: the sweep folders accept the case with it.
    let mut with_ship = s.case.clone();
    with_ship.ship = Some(ship.clone());
    with_ship.motion.roll_amplitude_deg = AMPLITUDES[0];
    drop(SweepFolder::open(&s.dirs[0], &with_ship).expect("same fingerprint"));
    let case_path = write_case(&dir, "ship.toml", &s.case, Some(ship.clone()));
    let out = dir.join("out");
    let sweeps = format!("{},{}", s.dirs[0].display(), s.dirs[1].display());
    let points = 30;
    let output = common::slosh(&[
        "ship",
        case_path.to_str().unwrap(),
        "--sweeps",
        &sweeps,
        "--out",
        out.to_str().unwrap(),
        "--points",
        &points.to_string(),
    ]);
    let stdout = String::from_utf8(output.stdout).unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(output.status.success(), "{stderr}");
    assert!(stdout.contains("at √(C/I)"), "{stdout}");
    let text = std::fs::read_to_string(out.join("ship.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(SHIP_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(columns).collect();
    assert_eq!(rows.len(), points);
    let number = |row: &[&str], k: usize| -> Real { row[k].parse().unwrap() };
    let omega_1 = s.case.first_sloshing_frequency();
    let first = number(&rows[0], 0);
    let last = number(&rows[points - 1], 0);
    // The grid spans the swept range at the ship's scale, ω_model/√λ, and no more (1e-12:
    // the frequencies are written exactly).
    assert!(
        (first / (0.1 * omega_1 / 2.0) - 1.0).abs() < 1e-12,
        "{first}"
    );
    assert!((last / (1.5 * omega_1 / 2.0) - 1.0).abs() < 1e-12, "{last}");
    let (low, high) = (AMPLITUDES[0], AMPLITUDES[1]);
    for row in &rows {
        let omega = number(row, 0);
        assert!((number(row, 1) / (2.0 * omega) - 1.0).abs() < 1e-12);
        // Without the tank: the analytic 1-DOF response (1e-8: ten significant digits written).
        let analytic = 1.0
            / (ship.restoring - ship.inertia * omega * omega).hypot(ship.linear_damping * omega);
        assert!(
            (number(row, 2) / analytic - 1.0).abs() < 1e-8,
            "ω = {omega}"
        );
        let roll = number(row, 5);
        // θa used is the roll with the tank, clamped to the swept 3° to 6° (written to 1e-4°).
        let used = number(row, 10);
        assert!(
            (used - roll.clamp(low, high)).abs() < 2e-4,
            "{used} vs {roll}"
        );
        // The flag says where the roll is; rows within printing precision of a bound are
        // not decided by the written digits.
        let flag = row[13];
        if roll > high + 1e-5 {
            assert_eq!(flag, "above", "ω = {omega}, roll {roll}");
        } else if roll < low - 1e-5 {
            assert_eq!(flag, "below", "ω = {omega}, roll {roll}");
        } else if roll > low + 1e-5 && roll < high - 1e-5 {
            assert_eq!(flag, "inside", "ω = {omega}, roll {roll}");
        }
        assert_eq!(row[12], "true", "converged at ω = {omega}");
    }
    // The flags were exercised both ways (see `test_ship`).
    let flags: Vec<&str> = rows.iter().map(|r| r[13]).collect();
    assert!(
        flags.contains(&"inside") && flags.iter().any(|f| *f != "inside"),
        "{flags:?}"
    );
    // Rows below the swept amplitudes are named in a printed warning, too.
    assert_eq!(
        flags.contains(&"below"),
        stderr.contains("warning:") && stderr.contains("below the smallest swept amplitude"),
        "{stderr}"
    );
    for name in ["roll_response", "tank_moment"] {
        let png = std::fs::read(out.join("figures").join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        let svg = std::fs::read_to_string(out.join("figures").join(format!("{name}.svg"))).unwrap();
        let legend = if name == "roll_response" {
            "with the tank"
        } else {
            "counteracting"
        };
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{name}.svg");
        assert!(svg.contains(legend), "{name}.svg has no legend `{legend}`");
    }
    // A study of fewer than two frequencies is refused, naming the option.
    let out = common::slosh(&[
        "ship",
        case_path.to_str().unwrap(),
        "--sweeps",
        &sweeps,
        "--out",
        dir.join("one").to_str().unwrap(),
        "--points",
        "1",
    ]);
    assert!(!out.status.success());
    let error = String::from_utf8(out.stderr).unwrap();
    assert!(error.contains("--points = 1"), "{error}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_real_tank_moment_tends_to_the_quasi_static_one_and_damps_the_resonance() {
    let s = sweeps();
    let _reading = READERS.lock().unwrap_or_else(|e| e.into_inner());
    let loaded = load_sweeps(&s.dirs, &s.case).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let table = &loaded.table;
    let lowest = 0.1 * s.case.first_sloshing_frequency();
    for &amplitude in &AMPLITUDES {
        let mut case = s.case.clone();
        case.motion.roll_amplitude_deg = amplitude;
        let theta_a = case.roll_amplitude();
        let quasi_static = case.quasi_static_amplitude() / theta_a;
        let (k, _) = table.per_radian(lowest, theta_a).unwrap();
        // 5% and 5°: the bounds of tests/sweep.rs at 0.1 ω_1, where the dynamic part of the
        // moment is about (0.1)² = 1% of the static one.
        assert!(
            (k.re / quasi_static - 1.0).abs() < 0.05,
            "{amplitude}°: K = {k:?}, quasi-static {quasi_static}"
        );
        assert!(k.im.abs() < 5.0_f64.to_radians().tan() * k.abs(), "{k:?}");
    }
    let ship = test_ship(&s.case);
    let result = study(&ship, table, 30).unwrap();
    let at = result
        .at_natural_frequency
        .expect("√(C/I) is inside the sweep");
    // At the tank's resonance the liquid lags the roll by less than 180°: a counteracting
    // moment, which must then damp the ship's resonance (|Z| ≥ Im Z = B1 ω + Q/θa > B1 ω).
    assert!(at.with_tank.tank_counteracting() > 0.0, "{at:?}");
    assert!(
        at.with_tank.amplitude() < at.without_tank.amplitude(),
        "{at:?}"
    );
}

#[test]
fn bad_input_is_refused_with_the_field_and_value() {
    let dir = scratch("bad");
    let case = common::small_case();
    let ship = test_ship(&case);
    let missing = dir.join("no-such-sweep");
    let missing_text = missing.to_str().unwrap();
    let refused = |case_path: &Path, sweeps: &str, extra: &[&str]| -> String {
        let mut args = vec!["ship", case_path.to_str().unwrap(), "--sweeps", sweeps];
        args.extend_from_slice(extra);
        let out = common::slosh(&args);
        assert!(!out.status.success(), "slosh {args:?} succeeded");
        String::from_utf8(out.stderr).unwrap()
    };
    let plain = write_case(&dir, "plain.toml", &case, None);
    let error = refused(&plain, missing_text, &[]);
    assert!(
        error.contains("[ship]") && error.contains(plain.to_str().unwrap()),
        "{error}"
    );
    let good = write_case(&dir, "good.toml", &case, Some(ship.clone()));
    let error = refused(&good, missing_text, &[]);
    assert!(
        error.contains(missing_text) && error.contains("does not exist"),
        "{error}"
    );
    for (value, shown) in [("-1.0", "-1"), ("nan", "NaN")] {
        let text = std::fs::read_to_string(&good).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with("inertia_kgm2"))
            .unwrap();
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, text.replace(line, &format!("inertia_kgm2 = {value}"))).unwrap();
        let error = refused(&bad, missing_text, &[]);
        assert!(
            error.contains("ship.inertia_kgm2") && error.contains(shown),
            "{value}: {error}"
        );
    }
    // A sweep folder of another tank is refused, naming the section.
    let other = dir.join("other-tank");
    let mut wider = case.clone();
    wider.tank.breadth = 0.3;
    drop(SweepFolder::open(&other, &wider).unwrap());
    let error = refused(&good, other.to_str().unwrap(), &[]);
    assert!(
        error.contains("[tank]") && error.contains(other.to_str().unwrap()),
        "{error}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The number printed after `key = ` in `slosh tune`'s output.
fn printed(stdout: &str, key: &str) -> Real {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{key} = ")))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key} in {stdout}"))
}

#[test]
fn slosh_tune_gives_the_depth_of_the_ship_frequency() {
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/paper.toml");
    let stdout = common::slosh_ok(&["tune", paper, "--ship-omega", "2.653"]);
    // 1%: the brief's bound; ω_1(0.03 m) = 2.6533 rad/s rounds to 2.653.
    assert!(
        (printed(&stdout, "depth_m") / 0.03 - 1.0).abs() < 0.01,
        "{stdout}"
    );
    // The printed check recomputes ω_1 from the depth (written to 1e-6 rad/s).
    assert!(
        (printed(&stdout, "omega_1_rad_per_s") - 2.653).abs() < 2e-6,
        "{stdout}"
    );
    let out = common::slosh(&["tune", paper, "--ship-omega", "10"]);
    assert!(!out.status.success());
    let error = String::from_utf8(out.stderr).unwrap();
    assert!(error.contains("deep-water limit"), "{error}");
    // The worked example: its tank at the ship's scale is tuned to the ship (its comment says
    // 0.51% above √(C/I); 0.6% leaves the rounding of its inputs to four digits).
    let example_path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/ship_example.toml");
    let example = Case::load(Path::new(example_path)).unwrap();
    let ship = example
        .ship
        .as_ref()
        .expect("the example has a [ship] section");
    let omega_n = ship.natural_frequency();
    let tank = ship
        .scaling()
        .ship_omega(example.first_sloshing_frequency());
    assert!((tank / omega_n - 1.0).abs() < 0.006, "{tank} vs {omega_n}");
    let stdout = common::slosh_ok(&["tune", example_path, "--ship-omega", &omega_n.to_string()]);
    assert_eq!(printed(&stdout, "tank_scale"), 10.0, "{stdout}");
    let model = omega_n * 10.0_f64.sqrt();
    assert!(
        (printed(&stdout, "omega_1_rad_per_s") - model).abs() < 2e-6,
        "{stdout}"
    );
    // In shallow water h ∝ ω² up to (kh)²/3 = 0.7% of the change: 1e-3 bounds the rest.
    let expected = example.liquid.depth * (omega_n / tank).powi(2);
    let depth = printed(&stdout, "depth_m");
    assert!(
        (depth / expected - 1.0).abs() < 1e-3,
        "{depth} vs {expected}"
    );
}

#[test]
fn a_study_over_roll_amplitudes_is_the_set_of_sweeps() {
    let s = sweeps();
    let omega_1 = s.case.first_sloshing_frequency();
    let omegas: Vec<toml::Value> = [0.1, 0.5, 1.0, 1.5]
        .iter()
        .map(|f| toml::Value::Float(f * omega_1))
        .collect();
    let mut axes = std::collections::BTreeMap::new();
    axes.insert(
        "motion.roll_amplitude_deg".to_string(),
        slosh::study::Axis::Values(AMPLITUDES.iter().map(|a| toml::Value::Float(*a)).collect()),
    );
    axes.insert(
        "motion.omega".to_string(),
        slosh::study::Axis::Values(omegas),
    );
    let file = slosh::study::StudyFile {
        case: None,
        window_scale: 1.0,
        until_steady: None,
        axes: Some(axes),
        points: None,
    };
    let study = slosh::study::Study::new(file, s.case.clone()).unwrap();
    let dir = scratch("study");
    {
        let folder = slosh::study::StudyFolder::open(&dir, &study).unwrap();
        slosh::study::run_study(&study, &folder, false, &|_| &QuietSweep).unwrap();
    }
    let _reading = READERS.lock().unwrap_or_else(|e| e.into_inner());
    let from_study = load_sweeps(std::slice::from_ref(&dir), &s.case).unwrap();
    let from_sweeps = load_sweeps(&s.dirs, &s.case).unwrap();
    // The study's points are the sweeps' frequencies, computed the same way: K is equal exactly.
    for f in [0.1, 0.7, 1.2] {
        for theta in [3.0_f64, 4.5, 6.0] {
            let (omega, theta) = (f * omega_1, theta.to_radians());
            let k = from_study.table.per_radian(omega, theta);
            assert!(k.is_some(), "ω = {omega} is inside the swept range");
            assert_eq!(k, from_sweeps.table.per_radian(omega, theta));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
