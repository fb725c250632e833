//! The `slosh` binary end to end: case, run, analyze, and its errors.

mod common;

use common::{slosh, slosh_ok};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The printed default case with some `key = value` lines replaced.
fn case_file(dir: &Path, replacements: &[(&str, &str)]) -> PathBuf {
    let mut text = slosh_ok(&["case"]);
    for (key, value) in replacements {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} =")))
            .unwrap_or_else(|| panic!("no key {key}"))
            .to_string();
        text = text.replacen(&line, &format!("{key} = {value}"), 1);
    }
    text.push_str(
        "\n[[gauges]]\nname = \"mid\"\nx = 0.0\n\n[[probes]]\nname = \"floor\"\nx = 0.1\ny = 0.1\n",
    );
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A short coarse run: dp = 5 mm, 0.1 s of settling, a half-period ramp, one transient period.
const SHORT_RUN: [(&str, &str); 5] = [
    ("particle_spacing", "0.005"),
    ("boundary_spacing", "0.005"),
    ("settling_time", "0.1"),
    ("ramp_periods", "0.5"),
    ("transient_periods", "1.0"),
];

fn summary_value(text: &str, key: &str) -> f64 {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{key} = ")))
        .unwrap_or_else(|| panic!("no {key} in {text}"))
        .trim()
        .parse()
        .unwrap()
}

#[test]
fn printed_case_is_the_valid_default() {
    let text = slosh_ok(&["case"]);
    let case = slosh::case::Case::from_toml(&text).unwrap();
    assert_eq!(case, slosh::case::Case::paper());
}

#[test]
fn run_writes_outputs_and_analyze_agrees() {
    let dir = scratch("run");
    let case = case_file(&dir, &SHORT_RUN);
    let out_dir = dir.join("out");
    let printed = slosh_ok(&[
        "run",
        case.to_str().unwrap(),
        "--omega",
        "8.0",
        "--periods",
        "3",
        "--out",
        out_dir.to_str().unwrap(),
        "--vtk-every",
        "0.3",
    ]);
    let summary = std::fs::read_to_string(out_dir.join("summary.toml")).unwrap();
    assert!(printed.contains("phase_lag_deg"));
    for file in [
        "timeseries.csv",
        "case.toml",
        "vtk/fluid.pvd",
        "vtk/fluid_00000.vtu",
        "vtk/boundary_00000.vtu",
    ] {
        assert!(out_dir.join(file).exists(), "{file} missing");
    }
    let series = std::fs::read_to_string(out_dir.join("timeseries.csv")).unwrap();
    assert!(series.starts_with("t_s,theta_rad,"));
    // Gauges and probes: a row every 1 ms of the 2.36 s of motion, elevations near the depth.
    let gauges = std::fs::read_to_string(out_dir.join("gauges.csv")).unwrap();
    let mut rows = gauges.lines();
    assert_eq!(rows.next(), Some("t_s,gauge_mid_m,probe_floor_Pa"));
    let rows: Vec<Vec<f64>> = rows
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!((rows.len() as i64 - 2356).abs() <= 2, "{} rows", rows.len());
    assert!(
        rows.iter().all(|r| r[1] > 0.02 && r[1] < 0.06),
        "elevations off"
    );
    // The VTK index lists every frame: t = 0, 0.3, ..., 2.1 s within 3 periods of 0.785 s.
    let pvd = std::fs::read_to_string(out_dir.join("vtk/fluid.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 8, "{pvd}");
    // The measured-signal analysis of the written series gives the run's own result: the same
    // function on the same samples, up to the 10 digits the CSV keeps.
    let analyzed = slosh_ok(&[
        "analyze",
        out_dir.join("timeseries.csv").to_str().unwrap(),
        "--omega",
        "8.0",
        "--transient-periods",
        "1",
    ]);
    let amplitude = summary_value(&summary, "moment_amplitude_per_width_Nm_per_m");
    let lag = summary_value(&summary, "phase_lag_deg");
    assert!((summary_value(&analyzed, "moment_amplitude") / amplitude - 1.0).abs() < 1e-5);
    assert!((summary_value(&analyzed, "phase_lag_deg") - lag).abs() < 1e-2);
    // The two periods analysed give the period-to-period spread, in the summary as the tank's
    // (per unit width times the case's 0.252 m) and from `analyze` per unit width, which prints
    // 4 significant digits (5e-4) and the lag's to 1e-3°.
    let width = slosh::case::Case::paper().tank.width;
    let amplitude_sd = summary_value(&summary, "amplitude_period_sd_Nm") / width;
    let lag_sd = summary_value(&summary, "phase_lag_period_sd_deg");
    assert!(amplitude_sd > 0.0 && lag_sd > 0.0, "{summary}");
    let analyzed_sd = summary_value(&analyzed, "moment_amplitude_period_sd");
    assert!(
        (analyzed_sd / amplitude_sd - 1.0).abs() < 1e-3,
        "{analyzed}"
    );
    assert!((summary_value(&analyzed, "phase_lag_period_sd_deg") - lag_sd).abs() < 1e-2);
    // With two periods the halves are the periods themselves: |a₂ − a₁| = √2 × their sample
    // standard deviation, in the summary (4 significant digits each: 1e-3) and from `analyze`.
    let drift = summary_value(&summary, "amplitude_drift_Nm") / width;
    let lag_drift = summary_value(&summary, "phase_lag_drift_deg");
    assert!(
        (drift.abs() / (2f64.sqrt() * amplitude_sd) - 1.0).abs() < 1e-3,
        "{summary}"
    );
    assert!(
        (lag_drift.abs() - 2f64.sqrt() * lag_sd).abs() < 2e-2,
        "{summary}"
    );
    let analyzed_drift = summary_value(&analyzed, "moment_amplitude_drift");
    assert!((analyzed_drift / drift - 1.0).abs() < 1e-3, "{analyzed}");
    assert!((summary_value(&analyzed, "phase_lag_drift_deg") - lag_drift).abs() < 1e-2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_until_steady_runs_a_drifting_window_on_and_says_so() {
    let dir = scratch("until-steady");
    let mut replacements = SHORT_RUN.to_vec();
    replacements.push(("breadth", "0.2"));
    let case = case_file(&dir, &replacements);
    // `slosh run CASE ARGS --out DIR/NAME`: that folder and its summary.
    let run = |case: &Path, name: &str, args: &[&str]| {
        let out = dir.join(name);
        let mut all = vec!["run", case.to_str().unwrap()];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out.to_str().unwrap()]);
        slosh_ok(&all);
        let summary = std::fs::read_to_string(out.join("summary.toml")).unwrap();
        (out, summary)
    };
    let near_resonance = ["--omega", "8.2", "--periods", "3"];
    // Near this tank's ω_1 = 8.2 rad/s the response is still building up over the case's two
    // analysed periods (measured when the test was written: the later one 20% above).
    let (plain_dir, plain) = run(&case, "plain", &near_resonance);
    assert!(plain.contains("warning = "), "{plain}");
    assert!(!plain.contains("until_steady") && !plain.contains("periods_added"));
    let (steady_dir, steady) = run(
        &case,
        "steady",
        &[&near_resonance[..], &["--until-steady", "3"]].concat(),
    );
    assert_eq!(summary_value(&steady, "until_steady"), 3.0);
    // Run on a period at a time (half of the two analysed), at most to 3 × 3 periods; steady
    // at its end unless the next period would pass the cap.
    let added = summary_value(&steady, "periods_added");
    assert!(
        added >= 1.0 && added.fract() == 0.0 && 3.0 + added <= 9.0,
        "{steady}"
    );
    assert!(
        !steady.contains("warning = ") || 3.0 + added + 1.0 > 9.0,
        "{steady}"
    );
    assert_eq!(summary_value(&steady, "analysis_periods"), 2.0);
    // The case is written as given, and the run went on from where the plain one stopped: the
    // same rows before its end, more after.
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(
        read(&plain_dir, "case.toml"),
        read(&steady_dir, "case.toml")
    );
    let end = 3.0 * 2.0 * std::f64::consts::PI / 8.2;
    let (short, long) = (
        read(&plain_dir, "timeseries.csv"),
        read(&steady_dir, "timeseries.csv"),
    );
    assert_eq!(
        common::series_rows_before(&short, end),
        common::series_rows_before(&long, end)
    );
    assert!(long.lines().count() > short.lines().count());
    // The same command on the written case repeats the run.
    let (again_dir, again) = run(
        &steady_dir.join("case.toml"),
        "again",
        &["--until-steady", "3"],
    );
    let without_clock = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| !l.starts_with("wall_seconds"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(without_clock(&steady), without_clock(&again));
    assert_eq!(long, read(&again_dir, "timeseries.csv"));
    // At 16 rad/s the halves still differ after one more period (measured when the test was
    // written), where a cap of 1.5 × 3 periods stops it: the warning stays and says so.
    let (_, capped) = run(
        &case,
        "capped",
        &["--omega", "16", "--periods", "3", "--until-steady", "1.5"],
    );
    assert_eq!(summary_value(&capped, "periods_added"), 1.0, "{capped}");
    assert!(
        capped.contains("run on to 4 periods, as far as --until-steady 1.5 allows"),
        "{capped}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_case_is_refused_naming_the_field() {
    let dir = scratch("bad");
    let case = case_file(&dir, &[("depth", "0.5")]);
    let out = slosh(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(
        message.contains("liquid.depth") && message.contains("0.5"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn blow_up_stops_with_a_clear_error_and_keeps_the_series() {
    let dir = scratch("blowup");
    // A sound speed of 8 m/s is far too soft for the walls under the 6° roll: particles are
    // driven into them. (At 4 m/s the case is refused before it runs: one row of repulsive
    // particles could not carry even the still layer, `Case::repulsive_depth_limit`; at 8 m/s
    // it carries 0.0335 m of the 0.03 m.)
    let case = case_file(
        &dir,
        &[
            ("particle_spacing", "0.005"),
            ("boundary_spacing", "0.005"),
            ("sound_speed", "8.0"),
            ("settling_time", "0.05"),
        ],
    );
    let out_dir = dir.join("out");
    let out = slosh(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(
        message.contains("at t = ") && message.contains("particle"),
        "{message}"
    );
    let series = std::fs::read_to_string(out_dir.join("timeseries.csv")).unwrap();
    assert!(series.starts_with("t_s,"));
    let summary = std::fs::read_to_string(out_dir.join("summary.toml")).unwrap();
    let parsed: toml::Value = toml::from_str(&summary).expect("summary.toml is valid TOML");
    assert_eq!(parsed["status"].as_str(), Some("failed"), "{summary}");
    assert!(
        parsed["error"].as_str().unwrap().contains("at t = "),
        "{summary}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn analyze_refuses_a_bad_signal() {
    let dir = scratch("signal");
    let path = dir.join("signal.csv");
    std::fs::write(&path, "time,angle,moment\n0,0,1\n0.1,nope,2\n").unwrap();
    let out = slosh(&["analyze", path.to_str().unwrap(), "--omega", "2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 3"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_prints_a_well_formed_row() {
    let dir = scratch("bench");
    let csv = dir.join("bench.csv");
    let table = slosh_ok(&[
        "bench",
        "--particles",
        "300",
        "--threads",
        "1",
        "--sim-time",
        "0.005",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    // A row per wall model (both by default), repulsive first.
    assert_eq!(table.lines().count(), 3, "{table}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(slosh::bench::BenchRow::CSV_HEADER));
    let row = slosh::bench::BenchRow::from_csv(lines.next().unwrap()).expect("a row");
    let dummy = slosh::bench::BenchRow::from_csv(lines.next().unwrap()).expect("a second row");
    assert_eq!(row.walls, slosh::case::WallKind::Repulsive);
    assert_eq!(dummy.walls, slosh::case::WallKind::Dummy);
    assert!(
        dummy.boundary_particles > row.boundary_particles,
        "{dummy:?}"
    );
    assert!(
        row.fluid_particles > 250 && row.fluid_particles < 350,
        "{row:?}"
    );
    assert_eq!(row.threads, 1);
    assert!(row.steps > 0 && row.wall_seconds > 0.0 && row.mean_dt > 0.0);
    // The row's simulated time is the one asked for (steps × mean dt; the CSV keeps 5 digits).
    assert!((row.steps as f64 * row.mean_dt / 0.005 - 1.0).abs() < 1e-4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn thread_counts_are_checked() {
    // A list is the bench's (thread counts to time); every other command takes one count.
    for (args, expected) in [
        (&["run", "--threads", "1,2"][..], "one count"),
        (&["run", "--threads", "0"][..], "from 1 to"),
        (&["run", "--threads", "100000"][..], "from 1 to"),
        (&["bench", "--threads", "1,0"][..], "from 1 to"),
        (&["bench", "--sweep", "--threads", "1,2"][..], "one count"),
        (
            &["bench", "--sweep", "--particles", "300"][..],
            "cannot be used with",
        ),
    ] {
        let out = slosh(args);
        assert!(!out.status.success(), "{args:?} was accepted");
        let message = String::from_utf8_lossy(&out.stderr);
        assert!(message.contains(expected), "{args:?}: {message}");
    }
}

#[test]
fn sweep_refuses_bad_frequency_lists() {
    for (args, expected) in [
        (&["sweep", "--range", "1:2"][..], "FROM:TO:COUNT"),
        (&["sweep", "--range", "1:2:0"][..], "COUNT"),
        (&["sweep", "--omegas", "1.0,-2.0"][..], "-2"),
        (&["sweep", "--window-scale", "0"][..], "--window-scale"),
        (&["sweep", "--until-steady", "0.5"][..], "--until-steady"),
        (&["sweep", "--until-steady", "NaN"][..], "got NaN"),
        (&["run", "--until-steady", "0.5"][..], "--until-steady"),
        (&["run", "--until-steady", "inf"][..], "got inf"),
        (&["validate", "--refine", "0", "--list"][..], "--refine"),
        (&["validate", "--refine", "NaN", "--list"][..], "got NaN"),
        (
            &["validate", "--refine", "0.05", "--case", "faltinsen"][..],
            "leaves validation case faltinsen invalid",
        ),
    ] {
        let out = slosh(args);
        assert!(!out.status.success(), "{args:?} was accepted");
        let message = String::from_utf8_lossy(&out.stderr);
        assert!(message.contains(expected), "{args:?}: {message}");
    }
}

#[test]
fn a_sway_run_is_analysed_against_its_sway() {
    let dir = scratch("sway");
    let no_roll = [
        ("roll_amplitude_deg", "0.0"),
        ("omega", "8.0"),
        ("periods", "2.0"),
    ];
    let case = case_file(&dir, &[&SHORT_RUN[..], &no_roll].concat());
    let mut text = std::fs::read_to_string(&case).unwrap();
    text.push_str("\n[[motion.harmonic]]\ndof = \"sway\"\namplitude = 0.005\nomega = 8.0\n");
    std::fs::write(&case, text).unwrap();
    let out_dir = dir.join("out");
    let printed = slosh_ok(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(printed.contains("phase_reference = \"sway\""), "{printed}");
    let series = out_dir.join("timeseries.csv");
    let analyze = |reference: &str| {
        slosh(&[
            "analyze",
            series.to_str().unwrap(),
            "--omega",
            "8.0",
            "--transient-periods",
            "1",
            "--reference",
            reference,
        ])
    };
    let analyzed = analyze("sway");
    assert!(analyzed.status.success());
    let analyzed = String::from_utf8(analyzed.stdout).unwrap();
    // The same function on the same samples (10 digits in the CSV): the run's own lag, and the
    // sway's amplitude as the reference's.
    let lag = summary_value(&printed, "phase_lag_deg");
    assert!((summary_value(&analyzed, "phase_lag_deg") - lag).abs() < 1e-2);
    assert!((summary_value(&analyzed, "reference_amplitude") / 0.005 - 1.0).abs() < 1e-3);
    // A file of another kind cannot say which column is the sway.
    let other = dir.join("signal.csv");
    std::fs::write(&other, "t,a,m\n0,0,0\n1,1,1\n").unwrap();
    let refused = slosh(&[
        "analyze",
        other.to_str().unwrap(),
        "--omega",
        "8.0",
        "--reference",
        "sway",
    ]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--reference sway"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_times_every_combination_of_kernel_and_diffusion_asked_for() {
    let dir = scratch("bench-models");
    let csv = dir.join("bench.csv");
    let table = slosh_ok(&[
        "bench",
        "--particles",
        "300",
        "--threads",
        "1",
        "--sim-time",
        "0.005",
        "--walls",
        "dummy",
        "--kernel",
        "wendland-c2",
        "--smoothing-ratio",
        "1.6",
        "--diffusion",
        "0,0.1",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(table.lines().count(), 3, "{table}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<_> = text
        .lines()
        .skip(1)
        .map(|l| slosh::bench::BenchRow::from_csv(l).expect("a row"))
        .collect();
    assert_eq!(rows.len(), 2);
    for (row, delta) in rows.iter().zip([0.0, 0.1]) {
        assert_eq!(row.walls, slosh::case::WallKind::Dummy);
        assert_eq!(row.kernel, slosh::sph::kernel::KernelShape::WendlandC2);
        assert_eq!(row.smoothing_ratio, 1.6);
        assert_eq!(row.density_diffusion, delta);
    }
    // A bad value is refused before anything runs, naming the field.
    let out = slosh(&["bench", "--particles", "300", "--smoothing-ratio", "-1"]);
    assert!(!out.status.success());
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("smoothing_ratio"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn decay_writes_its_fit_and_a_failed_fit_leaves_the_moment_and_no_fit() {
    let dir = scratch("decay");
    let case = case_file(
        &dir,
        &[
            ("particle_spacing", "0.005"),
            ("boundary_spacing", "0.005"),
            ("settling_time", "0.2"),
        ],
    );
    let text =
        std::fs::read_to_string(&case)
            .unwrap()
            .replacen("[sph]", "[sph]\nwalls = \"dummy\"", 1);
    std::fs::write(&case, text).unwrap();
    let out_dir = dir.join("out");
    let (case, out) = (case.to_str().unwrap(), out_dir.to_str().unwrap());
    let printed = slosh_ok(&[
        "--threads",
        "1",
        "decay",
        case,
        "--amplitude",
        "1",
        "--forced-periods",
        "2",
        "--free-periods",
        "6",
        "--out",
        out,
    ]);
    assert!(printed.contains("ζ = "), "{printed}");
    let summary = std::fs::read_to_string(out_dir.join("decay.toml")).unwrap();
    let parsed: toml::Value = toml::from_str(&summary).expect("decay.toml is valid TOML");
    let zeta = parsed["damping_ratio"].as_float().unwrap();
    assert!(zeta > 0.0 && zeta < 1.0, "{summary}");
    assert!(out_dir.join("figures/decay.png").is_file());

    // The same folder again, with every extremum left out of the fit: the run is kept as
    // decay.csv, and the earlier run's fit and figure are gone.
    let failed = slosh(&[
        "--threads",
        "1",
        "decay",
        case,
        "--amplitude",
        "1",
        "--free-periods",
        "2",
        "--skip-extrema",
        "50",
        "--out",
        out,
    ]);
    assert!(!failed.status.success());
    let message = String::from_utf8_lossy(&failed.stderr);
    assert!(
        message.contains("analysing the free decay")
            && message.contains("decay.csv")
            && message.contains("no decay.toml"),
        "{message}"
    );
    assert!(!out_dir.join("decay.toml").exists());
    assert!(!out_dir.join("figures/decay.png").exists());
    assert!(!out_dir.join("figures/decay.svg").exists());
    let series = std::fs::read_to_string(out_dir.join("decay.csv")).unwrap();
    let mut lines = series.lines();
    assert_eq!(lines.next(), Some(slosh::decay::DECAY_HEADER));
    // The free part of this run: 2 periods of 2π/ω_1 after the stop.
    let last_free: f64 = lines
        .last()
        .and_then(|l| l.split(',').nth(1))
        .and_then(|t| t.parse().ok())
        .unwrap();
    let period = 2.0 * std::f64::consts::PI / slosh::case::Case::paper().first_sloshing_frequency();
    assert!((last_free - 2.0 * period).abs() < 0.01, "{last_free}");
    let _ = std::fs::remove_dir_all(&dir);
}
