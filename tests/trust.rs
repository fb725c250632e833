//! Issue 10: a result folder never hands back a wrong number without a word. One test per item
//! of the issue (numbered as there), each the issue's reproduction at a coarse resolution.

mod common;

use common::{slosh, small_case};
use slosh::case::Case;
use slosh::sweep::{run_sweep, QuietSweep, Rejected, SweepError, SweepFolder, SweepObserver};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-trust-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `case` as `case.toml` in `dir` and returns its path.
fn case_file(dir: &Path, case: &Case) -> PathBuf {
    let path = dir.join("case.toml");
    std::fs::write(&path, case.to_toml()).unwrap();
    path
}

fn text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `slosh run CASE --omega 16 --out OUT`: a run of `small_case` takes about a second.
fn run_at_16(case: &str, out: &str) -> std::process::Output {
    slosh(&["run", case, "--omega", "16", "--out", out])
}

/// Keeps every rejected result a sweep reports.
#[derive(Default)]
struct Rejections(Mutex<Vec<Rejected>>);

impl SweepObserver for Rejections {
    fn rejected(&self, rejected: &Rejected) {
        self.0.lock().unwrap().push(rejected.clone());
    }
}

/// Waits (at most a minute) until `condition` holds.
fn wait_for(what: &str, condition: impl Fn() -> bool) {
    let start = Instant::now();
    while !condition() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Starts `slosh args` in the background.
fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn item_1_a_locked_sweep_folder_refuses_a_second_sweep_naming_the_holder() {
    let dir = scratch("lock");
    let case = case_file(&dir, &small_case());
    let out = dir.join("D");
    let (case_arg, out_arg) = (case.to_str().unwrap(), out.to_str().unwrap());
    // A long first sweep (twenty times the analysed window) that holds the folder.
    let args = [
        "sweep",
        case_arg,
        "--omegas",
        "16",
        "--window-scale",
        "20",
        "--out",
        out_arg,
    ];
    let mut first = spawn(&args);
    let pid = first.id().to_string();
    let lock = out.join(slosh::folders::LOCK_FILE);
    wait_for("the first sweep's lock", || {
        std::fs::read_to_string(&lock).is_ok_and(|t| t.trim() == pid)
    });
    let second = slosh(&args);
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!second.status.success());
    let message = stderr(&second);
    assert!(
        message.contains(out_arg) && message.contains(&pid),
        "{message}"
    );
    // Once the holder is gone (even killed) the folder can be opened again.
    assert!(SweepFolder::open(&out, &small_case()).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_1_repeated_frequencies_are_computed_once() {
    let dir = scratch("duplicates");
    let case = small_case();
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let outcome = run_sweep(&case, &[16.0, 16.0], 1.0, &folder, false, &[], &QuietSweep).unwrap();
    assert_eq!(outcome.computed, vec![16.0]);
    assert_eq!(outcome.merged_duplicates, 1);
    assert_eq!(outcome.results.len(), 1);
    let range = slosh::sweep::parse_range("1:1:3").unwrap();
    assert_eq!(slosh::sweep::unique_omegas(&range), vec![1.0]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_2_reuse_means_the_same_computation() {
    let dir = scratch("fingerprint");
    let case = small_case();
    let folder = SweepFolder::open(&dir.join("D"), &case).unwrap();
    // Two frequencies 4e-5 apart are two results, two rows.
    let close = [16.0, 16.00004];
    let outcome = run_sweep(&case, &close, 1.0, &folder, false, &[], &QuietSweep).unwrap();
    assert_eq!(outcome.results.len(), 2);
    assert_eq!(outcome.results[1].omega, 16.00004);
    let rows = text(&dir.join("D/results.csv")).lines().count();
    assert_eq!(rows, 3, "header and two rows");
    // Another window is another computation: recomputed, not "already done".
    let rejections = Rejections::default();
    let doubled = run_sweep(&case, &[16.0], 2.0, &folder, false, &[], &rejections).unwrap();
    assert_eq!(doubled.computed, vec![16.0]);
    assert_eq!(rejections.0.lock().unwrap().len(), 1);
    let result = doubled.results.iter().find(|r| r.omega == 16.0).unwrap();
    assert_eq!(result.window_scale, 2.0);
    assert_eq!(
        result.periods_analysed,
        2 * outcome.results[0].periods_analysed
    );
    drop(folder);
    // An edited motion table is another case.
    let table_dir = dir.join("table");
    std::fs::create_dir_all(&table_dir).unwrap();
    let mut tabled = small_case();
    tabled.motion.table = Some("roll.csv".into());
    std::fs::write(
        table_dir.join("roll.csv"),
        "t_s,x_m,y_m,angle_deg\n0,0,0,0\n1,0,0,1\n",
    )
    .unwrap();
    let path = case_file(&table_dir, &tabled);
    let before = Case::load(&path).unwrap();
    let table_folder = dir.join("T");
    drop(SweepFolder::open(&table_folder, &before).unwrap());
    std::fs::write(
        table_dir.join("roll.csv"),
        "t_s,x_m,y_m,angle_deg\n0,0,0,0\n1,0,0,2\n",
    )
    .unwrap();
    let after = Case::load(&path).unwrap();
    assert_ne!(before.fingerprint(), after.fingerprint());
    assert!(matches!(
        SweepFolder::open(&table_folder, &after),
        Err(SweepError::OtherCase { .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_3_stored_results_are_checked_before_they_are_trusted() {
    let dir = scratch("checksum");
    let case = small_case();
    let folder = SweepFolder::open(&dir, &case).unwrap();
    let first = run_sweep(&case, &[16.0, 20.0], 1.0, &folder, false, &[], &QuietSweep).unwrap();
    let amplitude = first.results[0].amplitude_nm;
    // An edited result is named and recomputed.
    let result_path = folder.result_path(16.0);
    let edited = text(&result_path)
        .lines()
        .map(|l| {
            if l.starts_with("amplitude_nm") {
                "amplitude_nm = 99.0".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&result_path, edited).unwrap();
    // A deleted time series is noticed too.
    std::fs::remove_file(folder.series_path(20.0)).unwrap();
    // A stray file and a truncated result block nothing.
    std::fs::write(dir.join("runs/notes.toml"), "these are my notes").unwrap();
    std::fs::write(dir.join("runs/omega_3.toml"), "omega = ").unwrap();
    let rejections = Rejections::default();
    let again = run_sweep(&case, &[16.0, 20.0], 1.0, &folder, false, &[], &rejections).unwrap();
    assert_eq!(again.computed, vec![16.0, 20.0]);
    let named: Vec<PathBuf> = rejections
        .0
        .lock()
        .unwrap()
        .iter()
        .map(|r| r.path.clone())
        .collect();
    assert!(named.contains(&result_path) && named.contains(&folder.result_path(20.0)));
    assert_eq!(again.results[0].amplitude_nm, amplitude);
    // The truncated result is named in results.csv's rejections; the stray file is ignored.
    assert_eq!(again.rejected.len(), 1, "{:?}", again.rejected);
    assert!(again.rejected[0].path.ends_with("omega_3.toml"));
    drop(folder);
    let report = slosh(&["report", dir.to_str().unwrap()]);
    assert!(report.status.success(), "{}", stderr(&report));
    assert!(stderr(&report).contains("omega_3.toml"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_4_a_motion_table_case_survives_its_own_folder() {
    let dir = scratch("table");
    let mut case = small_case();
    case.motion.table = Some("roll.csv".into());
    std::fs::write(
        dir.join("roll.csv"),
        "t_s,x_m,y_m,angle_deg\n0,0,0,0\n0.5,0,0,0.5\n",
    )
    .unwrap();
    let path = case_file(&dir, &case);
    let out = dir.join("sweep");
    let sweep = slosh(&[
        "sweep",
        path.to_str().unwrap(),
        "--omegas",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(sweep.status.success(), "{}", stderr(&sweep));
    let report = slosh(&["report", out.to_str().unwrap()]);
    assert!(report.status.success(), "{}", stderr(&report));
    // The stored case loads from the folder alone, table included, with the same fingerprint.
    let stored = Case::load(&out.join("case.toml")).unwrap();
    assert_eq!(
        stored.fingerprint(),
        Case::load(&path).unwrap().fingerprint()
    );
    // A run's own case.toml can be run again from its folder.
    let run_dir = dir.join("run");
    let run = run_at_16(path.to_str().unwrap(), run_dir.to_str().unwrap());
    assert!(run.status.success(), "{}", stderr(&run));
    let rerun = slosh(&[
        "run",
        run_dir.join("case.toml").to_str().unwrap(),
        "--out",
        dir.join("rerun").to_str().unwrap(),
    ]);
    assert!(rerun.status.success(), "{}", stderr(&rerun));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_5_a_run_replaces_an_earlier_run_and_an_interrupted_one_looks_unfinished() {
    let dir = scratch("rerun");
    let path = case_file(&dir, &small_case());
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("vtk")).unwrap();
    std::fs::write(
        out.join("summary.toml"),
        "status = \"finished\"\nstale = true\n",
    )
    .unwrap();
    std::fs::write(out.join("gauges.csv"), "t_s,gauge_old_m\n").unwrap();
    std::fs::write(out.join("vtk/fluid_00000.vtu"), "<old/>").unwrap();
    std::fs::write(out.join("my_notes.txt"), "kept").unwrap();
    let (path_arg, out_arg) = (path.to_str().unwrap(), out.to_str().unwrap());
    let run = run_at_16(path_arg, out_arg);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(!text(&out.join("summary.toml")).contains("stale"));
    assert!(!out.join("gauges.csv").exists() && !out.join("vtk/fluid_00000.vtu").exists());
    assert_eq!(text(&out.join("my_notes.txt")), "kept");
    // Killed mid-run: no summary, and the time series only under its partial name.
    let mut long = spawn(&[
        "run",
        path_arg,
        "--omega",
        "16",
        "--periods",
        "400",
        "--out",
        out_arg,
    ]);
    let partial = out.join("timeseries.csv.partial");
    wait_for("the partial time series", || partial.exists());
    long.kill().unwrap();
    long.wait().unwrap();
    assert!(!out.join("summary.toml").exists());
    assert!(!out.join("timeseries.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_6_a_run_into_a_sweep_folder_is_refused() {
    let dir = scratch("run-into-sweep");
    let case = small_case();
    let folder = SweepFolder::open(&dir.join("D"), &case).unwrap();
    run_sweep(&case, &[16.0], 1.0, &folder, false, &[], &QuietSweep).unwrap();
    drop(folder);
    let stored = text(&dir.join("D/case.toml"));
    let mut other = small_case();
    other.liquid.depth = 0.02;
    let path = case_file(&dir, &other);
    let run = slosh(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        dir.join("D").to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    assert!(stderr(&run).contains("holds a sweep"), "{}", stderr(&run));
    assert_eq!(text(&dir.join("D/case.toml")), stored);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_7_a_summary_that_cannot_be_saved_is_printed_and_its_file_named() {
    let dir = scratch("unwritable");
    let path = case_file(&dir, &small_case());
    let out = dir.join("out");
    // The summary is written through summary.toml.tmp: a folder there makes the write fail
    // after the whole computation (root ignores permissions, so a read-only file would not).
    std::fs::create_dir_all(out.join("summary.toml.tmp/blocked")).unwrap();
    let run = run_at_16(path.to_str().unwrap(), out.to_str().unwrap());
    assert!(!run.status.success());
    assert!(stderr(&run).contains("summary.toml"), "{}", stderr(&run));
    let printed = String::from_utf8_lossy(&run.stdout);
    assert!(printed.contains("tank_moment_amplitude_Nm"), "{printed}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_8_summary_is_valid_toml_without_a_roll() {
    let dir = scratch("no-roll");
    let mut case = small_case();
    case.motion.roll_amplitude_deg = 0.0;
    let path = case_file(&dir, &case);
    let out = dir.join("out");
    let run = run_at_16(path.to_str().unwrap(), out.to_str().unwrap());
    assert!(run.status.success(), "{}", stderr(&run));
    let summary: toml::Value = toml::from_str(&text(&out.join("summary.toml"))).unwrap();
    assert!(summary.get("phase_lag_deg").is_none(), "{summary}");
    assert!(summary["phase_note"].as_str().is_some());
    assert!(summary["tank_moment_amplitude_Nm"]
        .as_float()
        .unwrap()
        .is_finite());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A signal CSV of `rows` (t, angle, moment) with a header, every row ended by a newline.
fn signal(dir: &Path, name: &str, rows: impl Iterator<Item = (f64, f64, f64)>) -> PathBuf {
    let mut body = String::from("t_s,angle,moment\n");
    for (t, a, m) in rows {
        body.push_str(&format!("{t},{a},{m}\n"));
    }
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path
}

fn analyze(path: &Path, omega: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["analyze", path.to_str().unwrap(), "--omega", omega];
    args.extend_from_slice(extra);
    slosh(&args)
}

#[test]
fn item_9_meaningless_numbers_are_refused() {
    let dir = scratch("meaningless");
    let omega = 2.0;
    let wave = |t: f64| ((omega * t).sin(), 3.0 * (omega * t - 0.5).sin());
    let times = |end: f64| (0..=(end * 100.0) as usize).map(|k| k as f64 * 0.01);
    // A good signal is analysed (the control).
    let good = signal(
        &dir,
        "good.csv",
        times(9.5).map(|t| (t, wave(t).0, wave(t).1)),
    );
    let out = analyze(&good, "2", &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    // A period far shorter than the sampling.
    let out = analyze(&good, "1e9", &[]);
    assert!(!out.status.success() && stderr(&out).contains("samples per period"));
    // A zero reference.
    let flat = signal(&dir, "flat.csv", times(9.5).map(|t| (t, 0.0, wave(t).1)));
    let out = analyze(&flat, "2", &[]);
    assert!(
        !out.status.success() && stderr(&out).contains("no first harmonic"),
        "{}",
        stderr(&out)
    );
    // A 3 s hole in the data.
    let holed = signal(
        &dir,
        "holed.csv",
        times(12.0)
            .filter(|t| !(4.0..7.0).contains(t))
            .map(|t| (t, wave(t).0, wave(t).1)),
    );
    let out = analyze(&holed, "2", &[]);
    assert!(
        !out.status.success() && stderr(&out).contains("gap"),
        "{}",
        stderr(&out)
    );
    // A last row cut mid-line.
    let cut_path = dir.join("cut.csv");
    let mut cut = text(&good);
    cut.truncate(cut.len() - 4);
    std::fs::write(&cut_path, cut).unwrap();
    let out = analyze(&cut_path, "2", &[]);
    assert!(
        !out.status.success() && stderr(&out).contains("cut"),
        "{}",
        stderr(&out)
    );
    // `run --omega 1e9` is refused before it runs.
    let path = case_file(&dir, &small_case());
    let run = slosh(&[
        "run",
        path.to_str().unwrap(),
        "--omega",
        "1e9",
        "--out",
        dir.join("r").to_str().unwrap(),
    ]);
    assert!(
        !run.status.success() && stderr(&run).contains("period"),
        "{}",
        stderr(&run)
    );
    // `--reference heave` on a roll run's time series: the axis never heaves.
    let out_dir = dir.join("roll");
    let run = run_at_16(path.to_str().unwrap(), out_dir.to_str().unwrap());
    assert!(run.status.success(), "{}", stderr(&run));
    let series = out_dir.join("timeseries.csv");
    let out = analyze(
        &series,
        "16",
        &["--reference", "heave", "--transient-periods", "1"],
    );
    assert!(
        !out.status.success() && stderr(&out).contains("no first harmonic"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_10_report_with_a_missing_reference_is_an_error() {
    let dir = scratch("report-reference");
    let case = small_case();
    let folder = SweepFolder::open(&dir, &case).unwrap();
    run_sweep(&case, &[16.0], 1.0, &folder, false, &[], &QuietSweep).unwrap();
    drop(folder);
    let out = slosh(&[
        "report",
        dir.to_str().unwrap(),
        "--reference",
        "/nonexistent/ref.csv",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("/nonexistent/ref.csv"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default case's text with `key = value` lines replaced.
fn paper_with(replacements: &[(&str, &str)]) -> String {
    let mut text = slosh::case::DEFAULT_CASE_TOML.to_string();
    for (key, value) in replacements {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} =")))
            .unwrap_or_else(|| panic!("no key {key}"))
            .to_string();
        text = text.replacen(&line, &format!("{key} = {value}"), 1);
    }
    text
}

#[test]
fn item_11_sizes_are_bounded_before_anything_is_allocated() {
    let dir = scratch("bounds");
    let out = dir.join("out");
    for (replacements, field) in [
        (
            &[("particle_spacing", "1e-6"), ("boundary_spacing", "1e-6")][..],
            "sph.particle_spacing",
        ),
        (&[("boundary_spacing", "1e-9")][..], "sph.boundary_spacing"),
        (&[("breadth", "1e12")][..], "particles"),
    ] {
        let path = dir.join("case.toml");
        std::fs::write(&path, paper_with(replacements)).unwrap();
        let run = slosh(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        // Exit code 1 with a message, not an abort (134) on a failed allocation.
        let message = stderr(&run);
        assert_eq!(run.status.code(), Some(1), "{replacements:?}: {message}");
        assert!(message.contains(field), "{replacements:?}: {message}");
    }
    let refine = slosh(&[
        "validate",
        "--refine",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(refine.status.code(), Some(1), "{}", stderr(&refine));
    assert!(stderr(&refine).contains("particles"), "{}", stderr(&refine));
    let range = slosh(&[
        "sweep",
        "--range",
        "1:2:100000000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(range.status.code(), Some(1), "{}", stderr(&range));
    assert!(stderr(&range).contains("COUNT"), "{}", stderr(&range));
    // A case that fits the soft limit only with --allow-large says so, with its estimate.
    let path = dir.join("large.toml");
    std::fs::write(
        &path,
        paper_with(&[
            ("particle_spacing", "0.00005"),
            ("boundary_spacing", "0.00005"),
        ]),
    )
    .unwrap();
    let run = slosh(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let message = stderr(&run);
    assert!(
        message.contains("GiB")
            && (message.contains("--allow-large") || message.contains("machine")),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn case_error(text: &str) -> String {
    Case::from_toml(text).unwrap_err().to_string()
}

#[test]
fn item_12_physical_ranges_are_refused_with_the_field() {
    for (key, value, field) in [
        ("density", "1e308", "liquid.density"),
        ("sound_speed", "1e200", "sph.sound_speed"),
        ("bottom_above_axis", "1e300", "tank.bottom_above_axis"),
    ] {
        let message = case_error(&paper_with(&[(key, value)]));
        assert!(message.contains(field), "{key}: {message}");
    }
    // Gauge and probe names become column names.
    let base = slosh::case::DEFAULT_CASE_TOML;
    let repeated =
        format!("{base}\n[[gauges]]\nname = \"a\"\nx = 0.0\n\n[[gauges]]\nname = \"a\"\nx = 0.1\n");
    assert!(case_error(&repeated).contains("gauges.name"));
    let comma = format!("{base}\n[[probes]]\nname = \"p,1\"\nx = 0.0\ny = 0.11\n");
    assert!(case_error(&comma).contains("probes.name"));
    // Motion tables: held to the roll limit, and refused when they end before the motion.
    let dir = scratch("tables");
    for (rows, expected) in [
        ("0,0,0,0\n1,0,0,50\n", "45"),
        ("-2,0,0,0\n-1,0,0,1\n", "t = 0"),
    ] {
        std::fs::write(
            dir.join("roll.csv"),
            format!("t_s,x_m,y_m,angle_deg\n{rows}"),
        )
        .unwrap();
        let mut case = Case::paper();
        case.motion.table = Some("roll.csv".into());
        let path = case_file(&dir, &case);
        let message = Case::load(&path).unwrap_err().to_string();
        assert!(
            message.contains("motion.table") && message.contains(expected),
            "{message}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn item_13_user_errors_never_print_a_stack_trace() {
    let out = Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args(["run", "/nonexistent/case.toml"])
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.contains("/nonexistent/case.toml"), "{message}");
    assert!(!message.to_lowercase().contains("backtrace"), "{message}");
}
