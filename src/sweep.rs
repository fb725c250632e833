//! Frequency sweeps: one independent run per roll frequency, in parallel, each result written
//! atomically the moment it finishes, so an interrupted sweep resumes where it stopped.

use crate::analysis::unsteady_warning;
use crate::case::{checksum, Case};
use crate::folders::{holds_run, holds_sweep, write_case_files, FolderError, FolderLock};
pub use crate::io::Snapshot;
use crate::io::{write_atomically, RunWriter};
use crate::motion::Dof;
use crate::run::{
    run_settled, run_settled_until_steady, settle, Observer, RunError, Sample, Silent,
};
use crate::solver::Simulation;
use crate::Real;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// The paper's sweep: 32 frequencies evenly spaced from 0.24 to 8.21 rad/s (conventions).
pub fn paper_omegas() -> Vec<Real> {
    evenly_spaced(0.24, 8.21, 32)
}

/// `count` values from `from` to `to` inclusive.
pub fn evenly_spaced(from: Real, to: Real, count: usize) -> Vec<Real> {
    match count {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..count)
            .map(|k| from + (to - from) * k as Real / (count - 1) as Real)
            .collect(),
    }
}

/// Most frequencies one sweep accepts: ten thousand runs is beyond any study on one machine
/// (the paper's sweep is 32), and the bound keeps `--range` from allocating gigabytes.
pub const MAX_FREQUENCIES: usize = 10_000;

/// Parses `FROM:TO:COUNT` (rad/s, rad/s, a count from 1 to `MAX_FREQUENCIES`).
pub fn parse_range(text: &str) -> Result<Vec<Real>, String> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("--range must be FROM:TO:COUNT, got `{text}`"));
    }
    let number = |name: &str, part: &str| -> Result<Real, String> {
        match part.trim().parse::<Real>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
            _ => Err(format!(
                "--range {name} must be a positive number of rad/s, got `{part}`"
            )),
        }
    };
    let from = number("FROM", parts[0])?;
    let to = number("TO", parts[1])?;
    let count: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| format!("--range COUNT must be a whole number, got `{}`", parts[2]))?;
    if !(1..=MAX_FREQUENCIES).contains(&count) {
        return Err(format!(
            "--range COUNT must be from 1 to {MAX_FREQUENCIES}, got {count}"
        ));
    }
    let omegas = evenly_spaced(from, to, count);
    match omegas.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        Some(bad) => Err(format!(
            "--range {text} gives the frequency {bad}, not a positive number of rad/s"
        )),
        None => Ok(omegas),
    }
}

/// How long one frequency is simulated, in periods of the roll.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionWindow {
    /// Smooth start, in periods.
    pub ramp_periods: Real,
    /// Left out of the analysis, in periods.
    pub transient_periods: Real,
    /// Analysed, in whole periods.
    pub analysed_periods: Real,
}

impl MotionWindow {
    /// Total periods simulated.
    pub fn periods(&self) -> Real {
        self.transient_periods + self.analysed_periods
    }
}

/// How a sweep sets each frequency's window: the policy's (`window_policy`) with its analysed
/// periods times `scale` (`--window-scale`), and with `until_steady` run further while the
/// response still drifts (`run::run_settled_until_steady`), up to `until_steady` times the
/// policy's periods in all (`--until-steady`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Windows {
    /// The factor on the policy's analysed periods.
    pub scale: Real,
    /// The most periods a frequency may run, as a multiple of its policy's; None: the policy's.
    pub until_steady: Option<Real>,
}

/// A bare factor is the policy's windows scaled by it (`Windows::scaled`).
impl From<Real> for Windows {
    fn from(scale: Real) -> Self {
        Self::scaled(scale)
    }
}

impl Windows {
    /// The policy's windows with the analysed periods times `scale`, never extended.
    pub fn scaled(scale: Real) -> Self {
        Self {
            scale,
            until_steady: None,
        }
    }

    /// Refuses a scale outside (0, 100] or an `until_steady` factor outside [1, 100], naming
    /// them as given (`--window-scale` on the command line, `window_scale` in a study file).
    pub fn check(&self, scale_name: &str, until_steady_name: &str) -> Result<(), String> {
        if !(self.scale.is_finite() && self.scale > 0.0 && self.scale <= 100.0) {
            return Err(format!(
                "{scale_name} must be a factor in (0, 100], got {}",
                self.scale
            ));
        }
        match self.until_steady {
            Some(f) => crate::run::check_until_steady(f, until_steady_name, "the policy's periods"),
            None => Ok(()),
        }
    }
}

/// The window policy. With T = 2π/ω and T_1 = 2π/ω_1 the first sloshing period:
/// - from ω_1/2 up: free sloshing excited by the start decays over a few T_1, so the transient
///   is max(3, ⌈2 T_1/T⌉) periods; max(3, ⌈4 T_1/T⌉) periods are analysed (at high ω the
///   small moment fluctuates from period to period, and 5 periods at 6 rad/s moved by 3.4% when
///   doubled, 10 by 0.6%);
/// - below ω_1/2 the response is nearly quasi-static and a period is long: the transient is
///   2 T_1 of time (at least the ramp) and one period is analysed (the cap).
///
/// The ramp lasts min(1 period, T_1). `scale` multiplies the analysed periods (2 doubles the
/// window, as in the README's convergence table).
pub fn window_policy(omega: Real, omega_1: Real, scale: Real) -> MotionWindow {
    let period = 2.0 * std::f64::consts::PI / omega;
    let first_period = 2.0 * std::f64::consts::PI / omega_1;
    let ramp_periods = (first_period / period).min(1.0);
    let (transient_periods, analysed) = if period > 2.0 * first_period {
        ((2.0 * first_period / period).max(ramp_periods), 1.0)
    } else {
        let transient = (2.0 * first_period / period).ceil().max(3.0);
        (transient, (4.0 * first_period / period).ceil().max(3.0))
    };
    MotionWindow {
        ramp_periods,
        transient_periods,
        analysed_periods: (analysed * scale).round().max(1.0),
    }
}

/// Result of one frequency of a sweep (tank moments in N·m: 2D moments times the width).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrequencyResult {
    /// Roll frequency ω (rad/s).
    pub omega: Real,
    /// ω/ω_1, ω_1 the linear first sloshing frequency.
    pub omega_ratio: Real,
    /// First-harmonic amplitude of the tank moment (N·m).
    pub amplitude_nm: Real,
    /// Phase lag of the moment behind the roll (degrees, in (−90, 270]).
    pub phase_lag_deg: Real,
    /// In-phase part M·cos φ (N·m).
    pub in_phase_nm: Real,
    /// Counteracting part M·sin φ (N·m).
    pub counteracting_nm: Real,
    /// Quasi-static first-harmonic amplitude (N·m), from the exact geometry.
    pub quasi_static_amplitude_nm: Real,
    /// Linear potential-flow first-harmonic amplitude (N·m) at this ω and θa
    /// (`Case::linear_theory_response`); None for a motion it does not describe, or in a
    /// result stored before it existed.
    #[serde(default)]
    pub linear_theory_amplitude_nm: Option<Real>,
    /// Standard deviation of the single periods' tank moment amplitudes in the window (N·m):
    /// how steady the response is (`analysis::period_spread`); None for one period analysed,
    /// or in a result stored before it existed.
    #[serde(default)]
    pub amplitude_period_sd_nm: Option<Real>,
    /// Standard deviation of the single periods' phase lags (degrees); None as above.
    #[serde(default)]
    pub phase_lag_period_sd_deg: Option<Real>,
    /// The window's later half's mean single-period tank moment amplitude minus its earlier
    /// half's (N·m): a response still settling drifts (`analysis::PeriodSpread`); None as above.
    #[serde(default)]
    pub amplitude_drift_nm: Option<Real>,
    /// The same for the phase lag (degrees); None as above.
    #[serde(default)]
    pub phase_lag_drift_deg: Option<Real>,
    /// The window simulated.
    pub window: MotionWindow,
    /// Whole periods analysed.
    pub periods_analysed: usize,
    /// Time steps of the motion phase.
    pub steps: u64,
    /// Wall-clock seconds of this frequency's motion phase.
    pub wall_seconds: Real,
    /// Fingerprint of the sweep's case (hex), to never mix results of different cases.
    pub case_fingerprint: String,
    /// The factor on the policy's analysed periods (`--window-scale`).
    pub window_scale: Real,
    /// `--until-steady`'s factor, if the window could grow (`Windows`); None in a result of the
    /// policy's window, and in one stored before the option existed.
    #[serde(default)]
    pub until_steady: Option<Real>,
    /// Fingerprint (hex) of this frequency's whole computation: the sweep case at this exact ω
    /// with its window (and motion table): a stored result is reused only for the same one.
    pub computation_fingerprint: String,
    /// Checksum (FNV-1a 64, hex) of the frequency's time series file as written.
    pub series_checksum: String,
    /// Checksum (FNV-1a 64, hex) of this result's TOML text written with an empty `checksum`:
    /// an edited or damaged result file is detected and recomputed.
    pub checksum: String,
}

impl FrequencyResult {
    /// A warning when the response still drifts over its window (`analysis::unsteady_warning`),
    /// saying so when `--until-steady` had run it on as far as it allows; None when steady, for
    /// one period analysed, or for a result stored before drift existed.
    pub fn unsteady_warning(&self) -> Option<String> {
        match (
            self.amplitude_period_sd_nm,
            self.amplitude_drift_nm,
            self.phase_lag_drift_deg,
        ) {
            (Some(sd), Some(drift), Some(lag_drift)) => {
                let warning = unsteady_warning(self.amplitude_nm, sd, drift, lag_drift)?;
                Some(match self.until_steady {
                    Some(factor) => {
                        warning + &crate::run::until_steady_cap_note(factor, self.window.periods())
                    }
                    None => warning,
                })
            }
            _ => None,
        }
    }

    /// The checksum of the result's other fields (the `checksum` field's value is ignored).
    fn own_checksum(&self) -> String {
        let mut unsigned = self.clone();
        unsigned.checksum = String::new();
        checksum(
            toml::to_string(&unsigned)
                .expect("a result serialises")
                .as_bytes(),
        )
    }
}

/// The fingerprint (hex) of one frequency's computation: the frequency's case (exact ω, its
/// window from the policy and `window_scale`, the motion table's contents).
/// With `until_steady` its factor is part of it; without, the fingerprint is the frequency
/// case's alone, as stored before the option existed.
pub fn computation_fingerprint(case: &Case, omega: Real, windows: impl Into<Windows>) -> String {
    let windows = windows.into();
    let fingerprint = frequency_case(case, omega, windows.scale).0.fingerprint();
    let fingerprint = match windows.until_steady {
        None => fingerprint,
        Some(factor) => crate::case::fnv1a(
            crate::case::fnv1a(fingerprint, b"until_steady"),
            &factor.to_bits().to_le_bytes(),
        ),
    };
    format!("{fingerprint:016x}")
}

/// A stored result that is not used, and why (it is recomputed when its ω is asked for).
#[derive(Debug, Clone, PartialEq)]
pub struct Rejected {
    /// The result file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub reason: String,
}

impl std::fmt::Display for Rejected {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {}; not used (recomputed when its frequency is swept)",
            self.path.display(),
            self.reason
        )
    }
}

/// Why a frequency of a sweep failed, kept in its folder (`runs/omega_<ω>_failed.toml`) until
/// the frequency is computed: a missing frequency says why it is missing. It is no result and
/// nothing reads a number from it; a sweep computes the frequency again and says so.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureRecord {
    /// The frequency (rad/s).
    pub omega: Real,
    /// The failed computation (`computation_fingerprint`).
    pub computation_fingerprint: String,
    /// The error, as printed.
    pub error: String,
}

/// The results found in a sweep folder.
#[derive(Debug, Clone, Default)]
pub struct StoredResults {
    /// The results that passed every check, by increasing ω.
    pub results: Vec<FrequencyResult>,
    /// Result files that did not.
    pub rejected: Vec<Rejected>,
}

/// Why a sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The folder holds results of another case.
    #[error(
        "the folder {folder} holds a sweep of another case (fingerprint {existing}, see {folder}/case.toml); this case has fingerprint {requested}: use another --out folder"
    )]
    OtherCase {
        /// The output folder.
        folder: String,
        /// Fingerprint stored in the folder.
        existing: String,
        /// Fingerprint of the case asked for.
        requested: String,
    },
    /// A frequency's run failed (the others were kept).
    #[error("ω = {omega} rad/s failed: {error}")]
    Run {
        /// The frequency.
        omega: Real,
        /// What happened.
        error: RunError,
    },
    /// Several frequencies failed (the others were kept).
    #[error("{} frequencies failed:\n{}", .0.len(), .0.iter().map(|e| format!("  {e}")).collect::<Vec<_>>().join("\n"))]
    Several(Vec<SweepError>),
    /// Files could not be read or written.
    #[error("{context}: {error}")]
    Io {
        /// What was being done.
        context: String,
        /// The error.
        error: std::io::Error,
    },
    /// The folder is locked, or is a run's.
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// The sweep was refused before it started.
    #[error("{0}")]
    Plan(String),
    /// A frequency does not fit the machine.
    #[error(transparent)]
    Resources(#[from] crate::resources::ResourceError),
    /// A frequency's case is invalid.
    #[error("the case at ω = {omega} rad/s: {error}")]
    Case {
        /// The frequency.
        omega: Real,
        /// What is wrong.
        error: crate::case::CaseError,
    },
}

fn io_error(context: impl Into<String>) -> impl FnOnce(std::io::Error) -> SweepError {
    let context = context.into();
    move |error| SweepError::Io { context, error }
}

/// A sweep's output folder: `case.toml` (with its motion table), `runs/` (one result and one
/// time series per frequency), `results.csv` and `figures/`. Opening it takes the folder's lock,
/// held until the `SweepFolder` is dropped.
#[derive(Debug)]
pub struct SweepFolder {
    dir: PathBuf,
    fingerprint: String,
    /// The folder's lock (none for a distributed study's ranks other than 0).
    _lock: Option<FolderLock>,
}

/// Refuses the folder `dir` when its `case.toml` (with its motion table) is not the case of
/// `fingerprint`, naming the folder and both fingerprints.
fn refuse_another_case(dir: &Path, fingerprint: &str) -> Result<(), SweepError> {
    let existing = match Case::load(&dir.join("case.toml")) {
        Ok(stored) => format!("{:016x}", stored.fingerprint()),
        Err(error) => format!("unreadable: {error}"),
    };
    if existing != fingerprint {
        return Err(SweepError::OtherCase {
            folder: dir.display().to_string(),
            existing,
            requested: fingerprint.to_string(),
        });
    }
    Ok(())
}

/// Name stem of a frequency's files: ω written exactly (shortest round-trip decimal), so that
/// two frequencies never share a file.
fn stem(omega: Real) -> String {
    format!("omega_{omega}")
}

impl SweepFolder {
    /// Opens (creating if needed) and locks the folder for `case`, refusing one that another
    /// process holds, a single run's folder, or one that holds another case.
    pub fn open(dir: &Path, case: &Case) -> Result<Self, SweepError> {
        let lock = FolderLock::acquire(dir)?;
        if !holds_sweep(dir) && holds_run(dir) {
            return Err(FolderError::HoldsRun {
                folder: dir.display().to_string(),
            }
            .into());
        }
        let fingerprint = format!("{:016x}", case.fingerprint());
        std::fs::create_dir_all(dir.join("runs"))
            .map_err(io_error(format!("creating {}", dir.join("runs").display())))?;
        if dir.join("case.toml").exists() {
            refuse_another_case(dir, &fingerprint)?;
        } else {
            write_case_files(dir, case)?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            fingerprint,
            _lock: Some(lock),
        })
    }

    /// Opens an existing sweep folder of `case` without its lock, for the ranks of a distributed
    /// study whose rank 0 holds the lock of the study and of each of its sweep folders; refuses a
    /// folder that holds another case. Results are still written atomically.
    pub fn open_shared(dir: &Path, case: &Case) -> Result<Self, SweepError> {
        let fingerprint = format!("{:016x}", case.fingerprint());
        refuse_another_case(dir, &fingerprint)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            fingerprint,
            _lock: None,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of a frequency's result file.
    pub fn result_path(&self, omega: Real) -> PathBuf {
        self.dir.join("runs").join(format!("{}.toml", stem(omega)))
    }

    /// Path of a frequency's time series.
    pub fn series_path(&self, omega: Real) -> PathBuf {
        self.dir
            .join("runs")
            .join(format!("{}_timeseries.csv", stem(omega)))
    }

    /// Path of a frequency's failure record (`FailureRecord`).
    pub fn failure_path(&self, omega: Real) -> PathBuf {
        self.dir
            .join("runs")
            .join(format!("{}_failed.toml", stem(omega)))
    }

    /// The failure record of ω, if the folder keeps a readable one.
    pub fn failure(&self, omega: Real) -> Option<FailureRecord> {
        let text = std::fs::read_to_string(self.failure_path(omega)).ok()?;
        toml::from_str(&text).ok()
    }

    /// Every readable failure record in `runs/`, by increasing ω.
    pub fn failures(&self) -> Result<Vec<FailureRecord>, SweepError> {
        let mut records = Vec::new();
        for (path, name) in self.runs_files()? {
            if name.ends_with("_failed.toml") {
                let text = std::fs::read_to_string(&path)
                    .map_err(io_error(format!("reading {}", path.display())))?;
                if let Ok(record) = toml::from_str::<FailureRecord>(&text) {
                    records.push(record);
                }
            }
        }
        records.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        Ok(records)
    }

    /// Every file in `runs/`, with its name.
    fn runs_files(&self) -> Result<Vec<(PathBuf, String)>, SweepError> {
        let runs = self.dir.join("runs");
        let entries =
            std::fs::read_dir(&runs).map_err(io_error(format!("reading {}", runs.display())))?;
        let mut files = Vec::new();
        for entry in entries {
            let path = entry.map_err(io_error("listing runs"))?.path();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            files.push((path, name));
        }
        Ok(files)
    }

    /// Keeps `record` as its frequency's failure record.
    fn write_failure(&self, record: &FailureRecord) -> Result<(), SweepError> {
        let path = self.failure_path(record.omega);
        let text = toml::to_string(record).expect("a failure record serialises");
        write_atomically(&path, text.as_bytes())
            .map_err(io_error(format!("writing {}", path.display())))
    }

    /// Removes ω's failure record, if any: the frequency has a result now.
    fn clear_failure(&self, omega: Real) -> Result<(), SweepError> {
        let path = self.failure_path(omega);
        match std::fs::remove_file(&path) {
            Err(error) if error.kind() != std::io::ErrorKind::NotFound => Err(SweepError::Io {
                context: format!("removing {}", path.display()),
                error,
            }),
            _ => Ok(()),
        }
    }

    /// Path of a frequency's free-surface snapshot at `which` ("theta0" or "thetamax").
    pub fn surface_path(&self, omega: Real, which: &str) -> PathBuf {
        self.dir
            .join("runs")
            .join(format!("{}_surface_{which}.csv", stem(omega)))
    }

    /// Reads and checks the result file at `path`: it must parse, carry its own checksum, be
    /// of this folder's case, sit under its own ω's name, and its time series must exist with
    /// the checksum it was written with.
    fn check(&self, path: &Path) -> Result<FrequencyResult, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("unreadable ({e})"))?;
        let result: FrequencyResult = toml::from_str(&text).map_err(|e| {
            let message = e.message().replace('\n', "; ");
            format!("not a result of this slosh version ({message})")
        })?;
        if result.checksum != result.own_checksum() {
            return Err("its checksum does not match its contents (edited or damaged)".into());
        }
        if result.case_fingerprint != self.fingerprint {
            return Err(format!(
                "it belongs to another case (fingerprint {})",
                result.case_fingerprint
            ));
        }
        if self.result_path(result.omega) != path {
            return Err(format!(
                "it holds ω = {} rad/s, whose file name is {}",
                result.omega,
                self.result_path(result.omega).display()
            ));
        }
        let series = self.series_path(result.omega);
        let bytes = std::fs::read(&series)
            .map_err(|e| format!("its time series {} is missing ({e})", series.display()))?;
        if checksum(&bytes) != result.series_checksum {
            return Err(format!(
                "its time series {} does not match the checksum it was written with",
                series.display()
            ));
        }
        Ok(result)
    }

    /// The stored result of ω if it passes every check and comes from the same computation
    /// (`computation` is `computation_fingerprint`); otherwise why not, when a file is there.
    fn reusable(
        &self,
        omega: Real,
        computation: &str,
    ) -> Result<Option<FrequencyResult>, Rejected> {
        let path = self.result_path(omega);
        if !path.exists() {
            return Ok(None);
        }
        let result = self.check(&path).map_err(|reason| Rejected {
            path: path.clone(),
            reason,
        })?;
        if result.omega.to_bits() != omega.to_bits() {
            return Err(Rejected {
                path,
                reason: format!("it holds ω = {} rad/s, not {omega}", result.omega),
            });
        }
        if result.computation_fingerprint != computation {
            return Err(Rejected {
                path,
                reason: format!(
                    "it was computed with another window (--window-scale {}{}) or motion table",
                    result.window_scale,
                    result
                        .until_steady
                        .map_or(String::new(), |f| format!(", --until-steady {f}"))
                ),
            });
        }
        Ok(Some(result))
    }

    /// Every result file in `runs/` (files named `omega_*.toml`; anything else is ignored),
    /// checked: those that pass by increasing ω, and those that do not with the reason.
    pub fn stored_results(&self) -> Result<StoredResults, SweepError> {
        let mut stored = StoredResults::default();
        for (path, name) in self.runs_files()? {
            if !(name.starts_with("omega_") && name.ends_with(".toml"))
                || name.ends_with("_failed.toml")
            {
                continue;
            }
            match self.check(&path) {
                Ok(result) => stored.results.push(result),
                Err(reason) => stored.rejected.push(Rejected { path, reason }),
            }
        }
        stored.results.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        stored.rejected.sort_by(|a, b| a.path.cmp(&b.path));
        Ok(stored)
    }

    /// The stored result of ω if it passes its checks (of any window).
    pub fn finished_result(&self, omega: Real) -> Option<FrequencyResult> {
        self.check(&self.result_path(omega)).ok()
    }

    /// Every result in the folder that passes its checks, by increasing ω.
    pub fn all_results(&self) -> Result<Vec<FrequencyResult>, SweepError> {
        Ok(self.stored_results()?.results)
    }

    fn write_result(&self, result: &FrequencyResult) -> Result<(), SweepError> {
        let path = self.result_path(result.omega);
        let text = toml::to_string(result).expect("a result serialises");
        write_atomically(&path, text.as_bytes())
            .map_err(io_error(format!("writing {}", path.display())))
    }

    /// Writes `results.csv` from every result that passes its checks; returns them and the
    /// result files that were left out.
    pub fn write_results_csv(&self) -> Result<StoredResults, SweepError> {
        let stored = self.stored_results()?;
        let mut text = String::from(RESULTS_HEADER);
        text.push('\n');
        for r in &stored.results {
            text.push_str(&results_row(r));
            text.push('\n');
        }
        let path = self.dir.join("results.csv");
        write_atomically(&path, text.as_bytes())
            .map_err(io_error(format!("writing {}", path.display())))?;
        Ok(stored)
    }
}

/// One row of `results.csv` (without its line end), in `RESULTS_HEADER`'s columns.
pub fn results_row(r: &FrequencyResult) -> String {
    format!(
        "{},{:.6},{:.6e},{:.4},{:.6e},{:.6e},{:.6e},{},{},{},{},{},{},{},{:.2}",
        r.omega,
        r.omega_ratio,
        r.amplitude_nm,
        r.phase_lag_deg,
        r.in_phase_nm,
        r.counteracting_nm,
        r.quasi_static_amplitude_nm,
        r.linear_theory_amplitude_nm
            .map_or(String::new(), |a| format!("{a:.6e}")),
        r.amplitude_period_sd_nm
            .map_or(String::new(), |a| format!("{a:.3e}")),
        r.phase_lag_period_sd_deg
            .map_or(String::new(), |l| format!("{l:.2}")),
        r.amplitude_drift_nm
            .map_or(String::new(), |a| format!("{a:.3e}")),
        r.phase_lag_drift_deg
            .map_or(String::new(), |l| format!("{l:.2}")),
        r.periods_analysed,
        r.steps,
        r.wall_seconds
    )
}

/// Header of `results.csv`; units in the names.
pub const RESULTS_HEADER: &str = "omega_rad_per_s,omega_over_omega1,amplitude_Nm,phase_lag_deg,in_phase_Nm,counteracting_Nm,quasi_static_amplitude_Nm,linear_theory_amplitude_Nm,amplitude_period_sd_Nm,phase_lag_period_sd_deg,amplitude_drift_Nm,phase_lag_drift_deg,periods_analysed,steps,wall_seconds";

/// Receives the progress of a sweep from several threads at once.
pub trait SweepObserver: Sync {
    /// A frequency started; `end` is its simulated duration (s).
    fn started(&self, _omega: Real, _end: Real) {}
    /// A frequency reached time `time` of `end`.
    fn progress(&self, _omega: Real, _time: Real, _end: Real) {}
    /// A frequency finished (or was found finished).
    fn finished(&self, _result: &FrequencyResult, _computed: bool) {}
    /// A stored result was not used (it is recomputed).
    fn rejected(&self, _rejected: &Rejected) {}
    /// A frequency about to be computed failed in an earlier sweep of this folder (`path`).
    fn failed_before(&self, _record: &FailureRecord, _path: &Path) {}
}

/// Ignores a sweep's progress.
pub struct QuietSweep;
impl SweepObserver for QuietSweep {}

/// What a sweep did.
#[derive(Debug, Clone, Default)]
pub struct SweepOutcome {
    /// Frequencies computed now.
    pub computed: Vec<Real>,
    /// Frequencies found finished and skipped.
    pub skipped: Vec<Real>,
    /// Every result of the folder after the sweep, by increasing ω.
    pub results: Vec<FrequencyResult>,
    /// Frequencies given more than once, computed once.
    pub merged_duplicates: usize,
    /// Result files in the folder that were left out of `results.csv`.
    pub rejected: Vec<Rejected>,
}

/// A sweep checked before anything is computed.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPlan {
    /// The frequencies to sweep, each once, in the order given.
    pub omegas: Vec<Real>,
    /// Frequencies given more than once.
    pub merged_duplicates: usize,
    /// The sweep frequencies nearest to the surface pictures asked for.
    pub surface_omegas: Vec<Real>,
}

/// Checks a sweep before it runs: at most `MAX_FREQUENCIES` positive frequencies, merged when
/// repeated; a window scale in (0, 100]; a case with motion at ω; every frequency's case valid
/// and, with `concurrent` frequencies at once, within the machine's memory (and the soft limit
/// unless `allow_large`). Picks the frequencies nearest to `surface_targets` for the pictures.
pub fn plan(
    case: &Case,
    asked: &[Real],
    windows: impl Into<Windows>,
    surface_targets: &[Real],
    concurrent: usize,
    allow_large: bool,
) -> Result<SweepPlan, SweepError> {
    let windows = windows.into();
    let refuse = |message: String| Err(SweepError::Plan(message));
    if asked.len() > MAX_FREQUENCIES {
        return refuse(format!(
            "a sweep takes at most {MAX_FREQUENCIES} frequencies, got {}",
            asked.len()
        ));
    }
    if let Some(bad) = asked.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return refuse(format!(
            "every frequency must be a positive number of rad/s, got {bad}"
        ));
    }
    windows
        .check("--window-scale", "--until-steady")
        .map_err(SweepError::Plan)?;
    if case.motion.roll_amplitude_deg == 0.0 && case.reference_component().is_none() {
        return refuse("the case has no motion to sweep: motion.roll_amplitude_deg is 0 and no [[motion.harmonic]] component runs at motion.omega".into());
    }
    let omegas = unique_omegas(asked);
    let concurrent = concurrent.clamp(1, omegas.len().max(1));
    for &omega in &omegas {
        let frequency_case = validated_frequency_case(case, omega, windows.scale)?;
        // The memory of the longest run it may become.
        let longest = crate::run::longest_run(&frequency_case, windows.until_steady);
        crate::resources::check(
            &longest,
            concurrent,
            allow_large,
            &format!("the sweep at ω = {omega} rad/s"),
        )?;
    }
    let surface_omegas = surface_targets
        .iter()
        .filter_map(|target| {
            omegas
                .iter()
                .copied()
                .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
        })
        .collect();
    Ok(SweepPlan {
        merged_duplicates: asked.len() - omegas.len(),
        omegas,
        surface_omegas,
    })
}

/// The frequencies of `omegas` in their order, each once (compared exactly).
pub fn unique_omegas(omegas: &[Real]) -> Vec<Real> {
    let mut unique: Vec<Real> = Vec::with_capacity(omegas.len());
    for &omega in omegas {
        if !unique.iter().any(|u| u.to_bits() == omega.to_bits()) {
            unique.push(omega);
        }
    }
    unique
}

/// The case of one frequency of a sweep: the sweep case with ω and the policy's window (also
/// returned).
pub fn frequency_case(case: &Case, omega: Real, window_scale: Real) -> (Case, MotionWindow) {
    let window = window_policy(omega, case.first_sloshing_frequency(), window_scale);
    let mut c = case.with_omega(omega);
    c.motion.ramp_periods = window.ramp_periods;
    c.motion.transient_periods = window.transient_periods;
    c.motion.periods = window.periods();
    (c, window)
}

/// `frequency_case`, validated (its window, its ω).
fn validated_frequency_case(
    case: &Case,
    omega: Real,
    window_scale: Real,
) -> Result<Case, SweepError> {
    let (frequency_case, _) = frequency_case(case, omega, window_scale);
    frequency_case
        .validate()
        .map_err(|error| SweepError::Case { omega, error })?;
    Ok(frequency_case)
}

/// Keeps the particle state at the last up-crossing through zero and the last maximum of the
/// phase reference (the roll angle θ, or a sway or heave case's displacement).
struct SurfaceCapture {
    reference: Dof,
    previous: Option<(Real, Real)>,
    at_zero: Option<Snapshot>,
    at_max: Option<Snapshot>,
}

impl SurfaceCapture {
    fn new(reference: Dof) -> Self {
        Self {
            reference,
            previous: None,
            at_zero: None,
            at_max: None,
        }
    }

    fn observe(&mut self, simulation: &Simulation) {
        let pose = simulation
            .motion()
            .axis_pose(&simulation.pose_at(simulation.time()));
        let (value, rate) = (self.reference.of(&pose), self.reference.rate_of(&pose));
        if let Some((previous_value, previous_rate)) = self.previous {
            if previous_value < 0.0 && value >= 0.0 {
                self.at_zero = Some(Snapshot::of(simulation));
            }
            if previous_rate > 0.0 && rate <= 0.0 {
                self.at_max = Some(Snapshot::of(simulation));
            }
        }
        self.previous = Some((value, rate));
    }
}

/// The observer of one frequency: time series, optional surface capture, progress.
struct FrequencyObserver<'a> {
    writer: RunWriter,
    capture: Option<SurfaceCapture>,
    omega: Real,
    sweep: &'a dyn SweepObserver,
}

impl Observer for FrequencyObserver<'_> {
    fn step(&mut self, sample: &Sample, simulation: &Simulation) -> std::io::Result<()> {
        if let Some(capture) = &mut self.capture {
            capture.observe(simulation);
        }
        self.writer.step(sample, simulation)
    }

    fn progress(&mut self, time: Real, _start: Real, end: Real) {
        self.sweep.progress(self.omega, time, end);
    }
}

/// Runs every frequency of `omegas` not yet finished in `folder` (all with `force`), in
/// parallel; free-surface snapshots are kept for the frequencies in `surface_omegas`. The
/// one-job case of `run_jobs`, which a study runs with one job per point of its other axes.
pub fn run_sweep(
    case: &Case,
    omegas: &[Real],
    windows: impl Into<Windows>,
    folder: &SweepFolder,
    force: bool,
    surface_omegas: &[Real],
    observer: &dyn SweepObserver,
) -> Result<SweepOutcome, SweepError> {
    let job = SweepJob {
        case,
        folder,
        omegas: omegas.to_vec(),
        surface_omegas: surface_omegas.to_vec(),
        observer,
    };
    let mut outcomes = run_jobs(&[job], windows.into(), force)?;
    Ok(outcomes.remove(0))
}

/// One sweep of a batch: a case, its folder, its frequencies, and who watches it.
pub struct SweepJob<'a> {
    /// The case (its ω is replaced by each frequency's).
    pub case: &'a Case,
    /// Where its results go.
    pub folder: &'a SweepFolder,
    /// Its frequencies (repeats are merged).
    pub omegas: Vec<Real>,
    /// The frequencies that keep free-surface snapshots.
    pub surface_omegas: Vec<Real>,
    /// Progress and results.
    pub observer: &'a dyn SweepObserver,
}

/// The estimated cost of one frequency (particles × time steps), to start the longest first:
/// runs differ several-fold in cost, and a long one started last would leave the others idle.
pub fn frequency_cost(case: &Case, omega: Real, windows: Windows) -> Real {
    let e = crate::resources::estimate(&frequency_case(case, omega, windows.scale).0);
    (e.fluid_particles + e.boundary_particles) * e.steps
}

/// The frequencies of `job` still to compute (all with `force`); reports the finished ones to
/// its observer and fills `outcome`'s merged and skipped counts.
fn pending_frequencies(
    job: &SweepJob,
    windows: Windows,
    force: bool,
    outcome: &mut SweepOutcome,
) -> Result<Vec<Real>, SweepError> {
    let omegas = unique_omegas(&job.omegas);
    outcome.merged_duplicates = job.omegas.len() - omegas.len();
    for &omega in &omegas {
        validated_frequency_case(job.case, omega, windows.scale)?;
    }
    let mut pending = Vec::new();
    for &omega in &omegas {
        let computation = computation_fingerprint(job.case, omega, windows);
        match job.folder.reusable(omega, &computation) {
            Ok(Some(result)) if !force => {
                job.observer.finished(&result, false);
                outcome.skipped.push(omega);
            }
            Ok(_) => pending.push(omega),
            Err(rejected) => {
                job.observer.rejected(&rejected);
                pending.push(omega);
            }
        }
        if pending.last() == Some(&omega) {
            if let Some(record) = job.folder.failure(omega) {
                job.observer
                    .failed_before(&record, &job.folder.failure_path(omega));
            }
        }
    }
    Ok(pending)
}

/// The settled state of a case at t = 0 (it does not depend on ω: every frequency of a job
/// starts from it).
pub fn settled_state(case: &Case) -> Result<Simulation, RunError> {
    let mut settled = Simulation::new(case);
    settle(&mut settled, 0.0, &mut Silent)?;
    Ok(settled)
}

/// Computes one frequency of `job` from its settled state and stores the result in its folder.
pub fn compute_frequency(
    job: &SweepJob,
    omega: Real,
    windows: Windows,
    settled: &Simulation,
) -> Result<FrequencyResult, SweepError> {
    let capture = job.surface_omegas.iter().any(|s| (s - omega).abs() < 1e-9);
    let outcome = run_one(
        job.case,
        omega,
        windows,
        job.folder,
        settled,
        capture,
        job.observer,
    );
    let result = match outcome {
        Ok(result) => result,
        Err(SweepError::Run { omega, error }) => {
            // The simulation itself failed: the folder keeps why, beside the missing result.
            job.folder.write_failure(&FailureRecord {
                omega,
                computation_fingerprint: computation_fingerprint(job.case, omega, windows),
                error: error.to_string(),
            })?;
            return Err(SweepError::Run { omega, error });
        }
        Err(error) => return Err(error),
    };
    job.folder.clear_failure(omega)?;
    job.observer.finished(&result, true);
    Ok(result)
}

/// A point of a batch of sweeps: the job's index and the frequency.
pub type Point = (usize, Real);

/// The (job, ω) points of a batch still to compute, the longest first, with each job's outcome
/// so far (merged and skipped frequencies).
pub fn pending_points(
    jobs: &[SweepJob],
    windows: Windows,
    force: bool,
) -> Result<(Vec<SweepOutcome>, Vec<Point>), SweepError> {
    let mut outcomes: Vec<SweepOutcome> = jobs.iter().map(|_| SweepOutcome::default()).collect();
    let mut pending: Vec<(usize, Real)> = Vec::new();
    for (k, job) in jobs.iter().enumerate() {
        let omegas = pending_frequencies(job, windows, force, &mut outcomes[k])?;
        pending.extend(omegas.into_iter().map(|omega| (k, omega)));
    }
    let cost = |&(k, omega): &(usize, Real)| frequency_cost(jobs[k].case, omega, windows);
    pending.sort_by(|a, b| cost(b).total_cmp(&cost(a)));
    Ok((outcomes, pending))
}

/// Runs several sweeps as one batch: each job settles once, then every pending frequency of
/// every job runs in parallel, the longest first. Results go to each job's folder; a failure
/// of one frequency keeps the others.
pub fn run_jobs(
    jobs: &[SweepJob],
    windows: Windows,
    force: bool,
) -> Result<Vec<SweepOutcome>, SweepError> {
    let (mut outcomes, pending) = pending_points(jobs, windows, force)?;
    let mut settled: Vec<Option<Simulation>> = jobs.iter().map(|_| None).collect();
    for &(k, omega) in &pending {
        if settled[k].is_none() {
            let state =
                settled_state(jobs[k].case).map_err(|error| SweepError::Run { omega, error })?;
            settled[k] = Some(state);
        }
    }
    let failures = Mutex::new(Vec::new());
    let computed = Mutex::new(Vec::new());
    pending.par_iter().with_max_len(1).for_each(|&(k, omega)| {
        let state = settled[k].as_ref().expect("settled above");
        match compute_frequency(&jobs[k], omega, windows, state) {
            Ok(_) => computed.lock().expect("not poisoned").push((k, omega)),
            Err(error) => failures.lock().expect("not poisoned").push(error),
        }
    });
    for (k, omega) in computed.into_inner().expect("not poisoned") {
        outcomes[k].computed.push(omega);
    }
    let mut failures = failures.into_inner().expect("not poisoned");
    for (job, outcome) in jobs.iter().zip(&mut outcomes) {
        outcome.computed.sort_by(|a, b| a.total_cmp(b));
        let stored = job.folder.write_results_csv()?;
        outcome.results = stored.results;
        outcome.rejected = stored.rejected;
    }
    match failures.len() {
        0 => Ok(outcomes),
        1 => Err(failures.remove(0)),
        _ => Err(SweepError::Several(failures)),
    }
}

#[allow(clippy::too_many_arguments)]
fn run_one(
    case: &Case,
    omega: Real,
    windows: Windows,
    folder: &SweepFolder,
    settled: &Simulation,
    capture_surface: bool,
    observer: &dyn SweepObserver,
) -> Result<FrequencyResult, SweepError> {
    let (run_case, mut window) = frequency_case(case, omega, windows.scale);
    let quasi_static = run_case.quasi_static_amplitude();
    let end = run_case.motion.periods * run_case.period();
    observer.started(omega, end);
    let series_path = folder.series_path(omega);
    let dir = folder.dir.join("runs");
    let writer = RunWriter::create_named(&dir, &series_path, run_case.tank.width, 0.0, None)
        .map_err(io_error("starting the time series"))?;
    let mut frequency_observer = FrequencyObserver {
        writer,
        capture: capture_surface.then(|| SurfaceCapture::new(run_case.phase_reference())),
        omega,
        sweep: observer,
    };
    let started = Instant::now();
    let run = match windows.until_steady {
        None => run_settled(settled.clone(), &run_case, &mut frequency_observer),
        Some(factor) => run_settled_until_steady(
            settled.clone(),
            &run_case,
            factor * window.periods(),
            &mut frequency_observer,
        )
        .map(|(run, transient_periods)| {
            window.transient_periods = transient_periods;
            run
        }),
    }
    .map_err(|error| SweepError::Run { omega, error })?;
    let wall_seconds = started.elapsed().as_secs_f64();
    frequency_observer
        .writer
        .finish()
        .map_err(io_error("finishing the time series"))?;
    let series = std::fs::read(&series_path)
        .map_err(io_error(format!("reading {}", series_path.display())))?;
    if let Some(capture) = frequency_observer.capture {
        for (which, snapshot) in [("theta0", capture.at_zero), ("thetamax", capture.at_max)] {
            if let Some(snapshot) = snapshot {
                let path = folder.surface_path(omega, which);
                write_atomically(&path, snapshot.to_csv().as_bytes())
                    .map_err(io_error(format!("writing {}", path.display())))?;
            }
        }
    }
    let r = &run.response;
    let spread = run.tank_moment_spread();
    let drift = run.tank_moment_drift();
    let result = FrequencyResult {
        omega,
        omega_ratio: omega / case.first_sloshing_frequency(),
        amplitude_nm: run.tank_moment_amplitude(),
        phase_lag_deg: r.phase_lag.to_degrees(),
        in_phase_nm: r.in_phase() * run.width,
        counteracting_nm: r.counteracting() * run.width,
        quasi_static_amplitude_nm: quasi_static,
        linear_theory_amplitude_nm: run_case.linear_theory_response().map(|(a, _)| a),
        amplitude_period_sd_nm: spread.map(|(a, _)| a),
        phase_lag_period_sd_deg: spread.map(|(_, l)| l),
        amplitude_drift_nm: drift.map(|(a, _)| a),
        phase_lag_drift_deg: drift.map(|(_, l)| l),
        window,
        periods_analysed: r.window.periods,
        steps: run.motion.steps,
        wall_seconds,
        case_fingerprint: folder.fingerprint.clone(),
        window_scale: windows.scale,
        until_steady: windows.until_steady,
        computation_fingerprint: computation_fingerprint(case, omega, windows),
        series_checksum: checksum(&series),
        checksum: String::new(),
    };
    let result = FrequencyResult {
        checksum: result.own_checksum(),
        ..result
    };
    folder.write_result(&result)?;
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_frequencies() {
        let omegas = paper_omegas();
        assert_eq!(omegas.len(), 32);
        assert_eq!(omegas[0], 0.24);
        assert!((omegas[31] - 8.21).abs() < 1e-12);
        // Conventions: step ≈ 0.257, the paper's "0.26".
        assert!((omegas[1] - omegas[0] - 0.2571).abs() < 1e-4);
    }

    #[test]
    fn window_policy_covers_whole_periods_after_the_ramp() {
        for omega in paper_omegas() {
            let w = window_policy(omega, 2.653, 1.0);
            assert!(w.ramp_periods <= w.transient_periods + 1e-12);
            assert!(w.analysed_periods >= 1.0 && w.analysed_periods.fract() == 0.0);
            let doubled = window_policy(omega, 2.653, 2.0);
            assert_eq!(doubled.analysed_periods, 2.0 * w.analysed_periods);
        }
    }

    #[test]
    fn snapshot_csv_round_trips() {
        let s = Snapshot {
            time: 1.25,
            angle: -0.01,
            particles: vec![[0.1, 0.2, 0.3, 0.4, 500.0]],
        };
        let back = Snapshot::from_csv(&s.to_csv()).unwrap();
        assert_eq!(back.time, 1.25);
        assert_eq!(back.particles.len(), 1);
    }
}
