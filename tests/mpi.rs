//! `slosh study` over MPI ranks (issue 14), built with `--features mpi`: `mpirun -np 3` gives the
//! one-process study's folder byte for byte (wall times aside), and a study whose rank is killed
//! resumes with the same command.
#![cfg(feature = "mpi")]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-mpi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Two depths × three frequencies of the small tank: six short points.
fn write_study(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("case.toml"), common::small_case().to_toml()).unwrap();
    let path = dir.join("study.toml");
    std::fs::write(
        &path,
        "case = \"case.toml\"\n[axes]\n\"liquid.depth\" = [0.025, 0.03]\n\"motion.omega\" = [14.0, 16.0, 20.0]\n",
    )
    .unwrap();
    path
}

/// `mpirun -np 3` (oversubscribed: CI has 2 cores; as root where CI runs so) of the study.
fn mpirun(study: &Path, out: &Path) -> Command {
    let mut command = Command::new("mpirun");
    command.args(["-np", "3", "--oversubscribe"]);
    if std::env::var("USER").as_deref() == Ok("root") || is_root() {
        command.arg("--allow-run-as-root");
    }
    command
        .arg(env!("CARGO_BIN_EXE_slosh"))
        .args(["--threads", "1", "study"])
        .arg(study)
        .arg("--out")
        .arg(out);
    command
}

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .map(|s| {
            s.lines()
                .any(|l| l.starts_with("Uid:") && l.split_whitespace().nth(1) == Some("0"))
        })
        .unwrap_or(false)
}

/// Every file under `dir` (relative path, contents), with the lines and columns that hold wall
/// times and the checksums over them removed, and the lock file left out.
fn folder_contents(dir: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.strip_prefix(dir).unwrap().display().to_string();
            // The lock, the ranks' heartbeats and the figures' binary files are left out.
            if name.ends_with(".lock")
                || name.starts_with(".ranks")
                || name.ends_with(".png")
                || name.ends_with(".svg")
            {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let text = if name.ends_with(".csv") && text.starts_with("liquid.depth,")
                || name.ends_with("results.csv")
            {
                // The last column of results.csv and study.csv is wall_seconds.
                text.lines()
                    .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string())
                    .collect::<Vec<_>>()
                    .join("\n")
            } else if name.ends_with(".toml") {
                text.lines()
                    .filter(|l| !l.starts_with("wall_seconds") && !l.starts_with("checksum"))
                    .collect::<Vec<_>>()
                    .join("\n")
            } else {
                text
            };
            files.push((name, text));
        }
    }
    files.sort();
    files
}

#[test]
fn three_ranks_give_the_one_process_study() {
    let dir = scratch("equal");
    let study = write_study(&dir);
    let alone = dir.join("alone");
    let one = common::slosh(&[
        "--threads",
        "1",
        "study",
        study.to_str().unwrap(),
        "--out",
        alone.to_str().unwrap(),
    ]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let ranks = dir.join("ranks");
    let out = mpirun(&study, &ranks).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (folder_contents(&alone), folder_contents(&ranks));
    assert_eq!(a.len(), b.len());
    for ((name_a, text_a), (name_b, text_b)) in a.iter().zip(&b) {
        assert_eq!(name_a, name_b);
        assert!(text_a == text_b, "{name_a} differs");
    }
    assert!(a.iter().any(|(n, _)| n.ends_with("_timeseries.csv")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_killed_rank_leaves_only_its_point_unfinished_and_a_second_run_completes_it() {
    let dir = scratch("killed");
    let study = write_study(&dir);
    let out = dir.join("out");
    // OpenMPI ends the whole job when a rank dies unless recovery is enabled; rank 0 then
    // notices the silent heartbeat (4 s here, the heartbeat is 1 s) and finishes the others.
    let job = mpirun(&study, &out)
        .args(["--rank-timeout", "4"])
        .env("OMPI_MCA_orte_enable_recovery", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Kill worker rank 2 (its pid is in its heartbeat file) once it is computing.
    let heartbeat = out.join(".ranks").join("2");
    let start = std::time::Instant::now();
    let pid = loop {
        assert!(start.elapsed().as_secs() < 120, "rank 2 never started");
        if let Ok(text) = std::fs::read_to_string(&heartbeat) {
            if let Some(pid) = text.split_whitespace().nth(1) {
                if common::stored_study_points(&out) >= 1 {
                    break pid.to_string();
                }
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    Command::new("kill").args(["-9", &pid]).status().unwrap();
    let output = job.wait_with_output().unwrap();
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("rank 2") && message.contains("lost"),
        "{message}"
    );
    // Only the killed rank's point is missing (it may have been between points: then none).
    let stored = common::stored_study_points(&out);
    assert!(
        stored >= 5,
        "{stored} of 6 points stored: more than the killed rank's were lost"
    );
    // The same command completes the study.
    let resumed = mpirun(&study, &out).output().unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(common::stored_study_points(&out), 6);
    let printed = String::from_utf8_lossy(&resumed.stdout);
    assert!(
        printed.contains(&format!("{stored} already done")),
        "{printed}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
