//! `slosh study` (issue 14) on one machine: a 2 × 3 study's rows, each equal to the separate run
//! of its point, resumed after an interruption, refused in another study's folder.

mod common;

use common::{slosh, small_case};
use slosh::study::{run_study, Study, StudyError, StudyFile, StudyFolder};
use slosh::sweep::{QuietSweep, SweepObserver};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Two depths × three frequencies of the small tank (ω_1 ≈ 8 rad/s, fast high frequencies).
const STUDY: &str = r#"
case = "case.toml"
[axes]
"liquid.depth" = [0.025, 0.03]
"motion.omega" = [12.0, 16.0, 20.0]
"#;

fn write_study(dir: &Path, text: &str) -> PathBuf {
    std::fs::write(dir.join("case.toml"), small_case().to_toml()).unwrap();
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn quiet(_: usize) -> &'static dyn SweepObserver {
    &QuietSweep
}

#[test]
fn a_grid_study_equals_the_runs_of_its_points_and_resumes() {
    let dir = scratch("grid");
    let path = write_study(&dir, STUDY);
    let study = Study::load(&path).unwrap();
    assert_eq!(study.groups.len(), 2);
    assert_eq!(study.points(), 6);
    // Interrupted: killed once its first point is stored.
    let out = dir.join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args([
            "--threads",
            "1",
            "study",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while common::stored_study_points(&out) == 0 {
        assert!(start.elapsed().as_secs() < 120, "no point finished");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = common::stored_study_points(&out);
    assert!(done < 6, "killed too late to test the resume");
    // Resumed with the same study: only the missing points are computed.
    let folder = StudyFolder::open(&out, &study).unwrap();
    let outcome = run_study(&study, &folder, false, &quiet).unwrap();
    assert_eq!(outcome.skipped(), done);
    assert_eq!(outcome.computed(), 6 - done);
    // study.csv: a header and one row per point, the depth first.
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7, "{csv}");
    assert!(lines[0].starts_with("liquid.depth,omega_rad_per_s,"));
    assert!(lines[1].starts_with("0.025,12,") && lines[6].starts_with("0.03,20,"));
    // Each point equals the separate run of its case at its frequency and window.
    for row in &outcome.rows {
        let group = &study.groups[row.group];
        let (case, _) = slosh::sweep::frequency_case(&group.case, row.result.omega, 1.0);
        let run = slosh::run::run_case(&case, &mut slosh::run::Silent).unwrap();
        assert_eq!(run.tank_moment_amplitude(), row.result.amplitude_nm);
        assert_eq!(
            run.response.phase_lag.to_degrees(),
            row.result.phase_lag_deg
        );
    }
    drop(folder);
    // Another study in the same folder is refused, naming the folder.
    let mut one_depth = study.file.clone();
    one_depth.axes.as_mut().unwrap().insert(
        "liquid.depth".into(),
        slosh::study::Axis::Values(vec![toml::Value::Float(0.025)]),
    );
    let other = Study::new(one_depth, study.base.clone()).unwrap();
    match StudyFolder::open(&out, &other) {
        Err(e @ StudyError::OtherStudy { .. }) => {
            assert!(e.to_string().contains(&out.display().to_string()))
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_study_command_writes_its_table_and_figures_and_refuses_bad_axes() {
    let dir = scratch("cli");
    let path = write_study(
        &dir,
        r#"
case = "case.toml"
[[points]]
"liquid.depth" = 0.025
"motion.omega" = 16.0
[[points]]
"liquid.depth" = 0.03
"motion.omega" = 16.0
"#,
    );
    let out = dir.join("out");
    let printed = slosh(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        printed.status.success(),
        "{}",
        String::from_utf8_lossy(&printed.stderr)
    );
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    for figure in ["amplitude.png", "phase_lag.svg", "counteracting_map.png"] {
        assert!(out.join("figures").join(figure).exists(), "{figure}");
    }
    // A field that does not exist, or a value out of range, names the point and the field.
    for (text, expected) in [
        ("[axes]\n\"liquid.colour\" = [1.0]\n", "colour"),
        ("[axes]\n\"liquid.depth\" = [0.5]\n", "liquid.depth"),
        ("[axes]\n\"motion.omega\" = [-1.0]\n", "motion.omega"),
        (
            "[axes]\n\"motion.omega\" = { range = [1.0, 2.0, 1e12] }\n",
            "range",
        ),
        (
            "until_steady = 0.5\n[axes]\n\"motion.omega\" = [1.0]\n",
            "until_steady must be a factor in [1, 100]",
        ),
    ] {
        let bad = write_study(&dir, &format!("case = \"case.toml\"\n{text}"));
        let out = slosh(&[
            "study",
            bad.to_str().unwrap(),
            "--out",
            dir.join("bad").to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(1), "{text}");
        let message = String::from_utf8_lossy(&out.stderr);
        assert!(message.contains(expected), "{text}: {message}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_study_file_round_trips_and_rejects_unknown_keys() {
    let file: StudyFile = toml::from_str(STUDY).unwrap();
    let text = toml::to_string(&file).unwrap();
    assert_eq!(toml::from_str::<StudyFile>(&text).unwrap(), file);
    assert!(toml::from_str::<StudyFile>("axes_typo = 1").is_err());
}
