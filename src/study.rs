//! Design studies: a base case and axes of overrides over any case fields (a full grid or a list
//! of points). Every combination of the axes other than `motion.omega` is one sweep, stored in
//! its own sweep folder under `groups/`, and each of its frequencies is a run stored as a sweep
//! stores it (atomic, fingerprinted, checksummed, resumable); `study.csv` holds every point in
//! long form. A sweep is the one-axis study, run by the same `sweep::run_jobs`.

use crate::case::{fnv1a, Case, CaseError};
use crate::folders::{write_case_files, FolderError, FolderLock};
use crate::sweep::{
    run_jobs, FrequencyResult, SweepError, SweepFolder, SweepJob, SweepObserver, SweepOutcome,
    Windows, RESULTS_HEADER,
};
use crate::Real;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The study axis that is swept within each group (the frequency of every sweep).
pub const OMEGA_AXIS: &str = "motion.omega";

/// Most points a study may have: 32 frequencies × 6 depths × 4 amplitudes is 768; the bound
/// keeps a typing error from allocating gigabytes of points.
pub const MAX_POINTS: usize = 100_000;

/// The values of one axis: a list, or `{ range = [from, to, count] }` evenly spaced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Axis {
    /// Explicit values.
    Values(Vec<toml::Value>),
    /// `count` values from `from` to `to` inclusive.
    Range {
        /// [from, to, count].
        range: [Real; 3],
    },
}

/// A study file (TOML), as written by the user.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// The base case file, relative to the study file; the embedded paper case when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case: Option<String>,
    /// Factor on the window policy's analysed periods (as `slosh sweep --window-scale`).
    #[serde(default = "one")]
    pub window_scale: Real,
    /// Runs each frequency further while it drifts, up to this factor on its policy's periods
    /// (as `slosh sweep --until-steady`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until_steady: Option<Real>,
    /// A full grid over these axes (dotted case fields); the grid runs in the keys' sorted order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<BTreeMap<String, Axis>>,
    /// Or a list of points, each a table of dotted case fields and values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<BTreeMap<String, toml::Value>>>,
}

impl StudyFile {
    /// How each frequency's window is set (`window_scale`, `until_steady`).
    pub fn windows(&self) -> Windows {
        Windows {
            scale: self.window_scale,
            until_steady: self.until_steady,
        }
    }
}

fn one() -> Real {
    1.0
}

/// Why a study cannot be read or run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The study file is not valid.
    #[error("study file: {0}")]
    Invalid(String),
    /// A point's case is invalid.
    #[error("study point {point}: {error}")]
    Case {
        /// The point's overrides, `field = value, ...`.
        point: String,
        /// What the case says.
        error: CaseError,
    },
    /// The base case could not be read.
    #[error("the study's base case: {0}")]
    Base(CaseError),
    /// The folder is locked, or holds another study.
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// The folder holds another study.
    #[error(
        "the folder {folder} holds another study (fingerprint {existing}, see {folder}/study.toml); this study has fingerprint {requested}: use another --out folder"
    )]
    OtherStudy {
        /// The folder.
        folder: String,
        /// Its study's fingerprint.
        existing: String,
        /// This study's.
        requested: String,
    },
    /// A group's sweep failed.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// Ranks of a distributed study were lost; their points are unfinished, the others stored.
    #[error("{0}; every other point is stored: run the same command again to finish the study")]
    RanksLost(String),
    /// Some points failed; the others are stored.
    #[error("{0}; every other point is stored: run the same command again to finish the study")]
    Unfinished(String),
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// What happened.
        error: std::io::Error,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |error| StudyError::Io {
        path: path.display().to_string(),
        error,
    }
}

/// (dotted case field, value) pairs.
pub type Overrides = Vec<(String, toml::Value)>;

/// (ω, axis value, counteracting moment) cells of one map.
type MapCells = Vec<(Real, Real, Real)>;

/// One sweep of a study: the overrides of the axes other than ω, its case and frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// (dotted field, value) of each axis other than ω, in the study's axis order.
    pub overrides: Vec<(String, toml::Value)>,
    /// The base case with the overrides.
    pub case: Case,
    /// The frequencies of this group (rad/s), each once.
    pub omegas: Vec<Real>,
}

impl Group {
    /// The group's folder name: its overrides as `field=value` joined by `+` (characters
    /// outside letters, digits and `._=+-` replaced by `_`; no comma, so that a folder can be
    /// named in a comma-separated list such as `slosh ship --sweeps`), or `base` without
    /// overrides.
    pub fn label(&self) -> String {
        if self.overrides.is_empty() {
            return "base".into();
        }
        let text: Vec<String> = self
            .overrides
            .iter()
            .map(|(k, v)| format!("{k}={}", value_text(v)))
            .collect();
        text.join("+")
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "._=+-".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

/// A value as written in `study.csv` and folder names (strings without quotes).
fn value_text(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A study read and checked: its base case and its groups.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// The study as written (with `case` naming the stored base case in a study folder).
    pub file: StudyFile,
    /// The base case.
    pub base: Case,
    /// The axes other than ω, in order (the leading columns of `study.csv`).
    pub axis_names: Vec<String>,
    /// One group per combination of those axes.
    pub groups: Vec<Group>,
}

/// The base case with `overrides` (dotted field paths) set, validated; a motion table is kept
/// unless `motion.table` itself is overridden.
pub fn with_overrides(base: &Case, overrides: &[(String, toml::Value)]) -> Result<Case, CaseError> {
    let mut value: toml::Value = toml::from_str(&base.to_toml())
        .map_err(|e| CaseError::Parse(format!("the base case as TOML: {e}")))?;
    for (field, new) in overrides {
        let mut table = value.as_table_mut().expect("a case serialises to a table");
        let parts: Vec<&str> = field.split('.').collect();
        for part in &parts[..parts.len() - 1] {
            table = table
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(Default::default()))
                .as_table_mut()
                .ok_or_else(|| {
                    CaseError::Parse(format!("`{field}`: `{part}` is not a section of the case"))
                })?;
        }
        table.insert(parts[parts.len() - 1].to_string(), new.clone());
    }
    let mut case: Case = value
        .try_into()
        .map_err(|e: toml::de::Error| CaseError::Parse(e.message().to_string()))?;
    if !overrides.iter().any(|(f, _)| f == "motion.table") {
        case.motion_table = base.motion_table.clone();
        case.motion_table_csv = base.motion_table_csv.clone();
    }
    case.validate()?;
    Ok(case)
}

fn point_text(overrides: &[(String, toml::Value)]) -> String {
    if overrides.is_empty() {
        return "(the base case)".into();
    }
    overrides
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn omega_of(value: &toml::Value) -> Result<Real, StudyError> {
    let omega = match value {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as Real,
        other => {
            return Err(StudyError::Invalid(format!(
                "{OMEGA_AXIS} = {other}: must be a number of rad/s"
            )))
        }
    };
    if omega.is_finite() && omega > 0.0 {
        Ok(omega)
    } else {
        Err(StudyError::Invalid(format!(
            "{OMEGA_AXIS} = {omega}: must be a positive number of rad/s"
        )))
    }
}

impl Axis {
    fn values(&self, name: &str) -> Result<Vec<toml::Value>, StudyError> {
        let values = match self {
            Axis::Values(values) => values.clone(),
            Axis::Range {
                range: [from, to, count],
            } => {
                let whole = count.fract() == 0.0 && *count >= 1.0 && *count <= MAX_POINTS as Real;
                if !(from.is_finite() && to.is_finite() && whole) {
                    return Err(StudyError::Invalid(format!(
                        "axis `{name}`: range = [{from}, {to}, {count}] must be two finite numbers and a whole count from 1 to {MAX_POINTS}"
                    )));
                }
                crate::sweep::evenly_spaced(*from, *to, *count as usize)
                    .into_iter()
                    .map(toml::Value::Float)
                    .collect()
            }
        };
        if values.is_empty() {
            return Err(StudyError::Invalid(format!("axis `{name}` has no value")));
        }
        Ok(values)
    }
}

impl Study {
    /// Reads a study file and its base case (relative to the file).
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(path).map_err(io_error(path))?;
        let file: StudyFile =
            toml::from_str(&text).map_err(|e| StudyError::Invalid(e.message().to_string()))?;
        let base = match &file.case {
            Some(name) => Case::load(&path.parent().unwrap_or(Path::new(".")).join(name))
                .map_err(StudyError::Base)?,
            None => Case::paper(),
        };
        Study::new(file, base)
    }

    /// Checks a study against its base case and expands it into groups.
    pub fn new(file: StudyFile, base: Case) -> Result<Study, StudyError> {
        file.windows()
            .check("window_scale", "until_steady")
            .map_err(StudyError::Invalid)?;
        let points: Vec<Vec<(String, toml::Value)>> = match (&file.axes, &file.points) {
            (Some(_), Some(_)) => {
                return Err(StudyError::Invalid(
                    "give either [axes] (a full grid) or [[points]] (a list), not both".into(),
                ))
            }
            (None, None) => {
                return Err(StudyError::Invalid(
                    "give [axes] (a full grid) or [[points]] (a list)".into(),
                ))
            }
            (Some(axes), None) => {
                let mut grid: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
                for (name, axis) in axes {
                    let values = axis.values(name)?;
                    if grid.len().saturating_mul(values.len()) > MAX_POINTS {
                        return Err(StudyError::Invalid(format!(
                            "the grid has more than {MAX_POINTS} points"
                        )));
                    }
                    grid = grid
                        .into_iter()
                        .flat_map(|point| {
                            values.iter().map(move |v| {
                                let mut p = point.clone();
                                p.push((name.clone(), v.clone()));
                                p
                            })
                        })
                        .collect();
                }
                grid
            }
            (None, Some(points)) => {
                if points.is_empty() || points.len() > MAX_POINTS {
                    return Err(StudyError::Invalid(format!(
                        "[[points]] must hold from 1 to {MAX_POINTS} points, got {}",
                        points.len()
                    )));
                }
                points
                    .iter()
                    .map(|p| p.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
                    .collect()
            }
        };
        let mut axis_names: Vec<String> = Vec::new();
        for point in &points {
            for (name, _) in point {
                if name != OMEGA_AXIS && !axis_names.contains(name) {
                    axis_names.push(name.clone());
                }
            }
        }
        let mut groups: Vec<Group> = Vec::new();
        for point in points {
            let omega = match point.iter().find(|(k, _)| k == OMEGA_AXIS) {
                Some((_, v)) => omega_of(v)?,
                None => base.motion.omega,
            };
            let overrides: Vec<(String, toml::Value)> =
                point.into_iter().filter(|(k, _)| k != OMEGA_AXIS).collect();
            match groups.iter_mut().find(|g| g.overrides == overrides) {
                Some(group) => {
                    if !group.omegas.iter().any(|w| w.to_bits() == omega.to_bits()) {
                        group.omegas.push(omega);
                    }
                }
                None => {
                    let case =
                        with_overrides(&base, &overrides).map_err(|error| StudyError::Case {
                            point: point_text(&overrides),
                            error,
                        })?;
                    groups.push(Group {
                        overrides,
                        case,
                        omegas: vec![omega],
                    });
                }
            }
        }
        Ok(Study {
            file,
            base,
            axis_names,
            groups,
        })
    }

    /// How each frequency's window is set (`window_scale`, `until_steady`).
    pub fn windows(&self) -> Windows {
        self.file.windows()
    }

    /// The number of points (runs).
    pub fn points(&self) -> usize {
        self.groups.iter().map(|g| g.omegas.len()).sum()
    }

    /// A stable hash of everything that sets the study's results: the base case's fingerprint,
    /// the window scale, and every group's overrides and frequencies.
    pub fn fingerprint(&self) -> u64 {
        let mut hash = fnv1a(0xcbf29ce484222325, &self.base.fingerprint().to_le_bytes());
        hash = fnv1a(hash, &self.file.window_scale.to_bits().to_le_bytes());
        // Absent, the hash is that of a study stored before `until_steady` existed.
        if let Some(factor) = self.file.until_steady {
            hash = fnv1a(hash, &factor.to_bits().to_le_bytes());
        }
        for g in &self.groups {
            hash = fnv1a(hash, point_text(&g.overrides).as_bytes());
            for w in &g.omegas {
                hash = fnv1a(hash, &w.to_bits().to_le_bytes());
            }
        }
        hash
    }

    /// The study file as stored in its folder: `case` names the stored base case.
    fn stored_text(&self) -> String {
        let mut file = self.file.clone();
        file.case = Some("case.toml".into());
        toml::to_string(&file).expect("a study serialises")
    }
}

/// A study's output folder: `study.toml` and `case.toml` (the study as run), `groups/<label>/`
/// (one sweep folder per group), `study.csv` and `figures/`. Opening it takes its lock.
#[derive(Debug)]
pub struct StudyFolder {
    dir: PathBuf,
    _lock: FolderLock,
}

impl StudyFolder {
    /// Opens (creating) and locks `dir` for `study`, refusing a folder that holds another study.
    pub fn open(dir: &Path, study: &Study) -> Result<Self, StudyError> {
        let lock = FolderLock::acquire(dir)?;
        let fingerprint = format!("{:016x}", study.fingerprint());
        let stored = dir.join("study.toml");
        if stored.exists() {
            let existing = match Study::load(&stored) {
                Ok(s) => format!("{:016x}", s.fingerprint()),
                Err(e) => format!("unreadable: {e}"),
            };
            if existing != fingerprint {
                return Err(StudyError::OtherStudy {
                    folder: dir.display().to_string(),
                    existing,
                    requested: fingerprint,
                });
            }
        } else {
            write_case_files(dir, &study.base)?;
            crate::io::write_atomically(&stored, study.stored_text().as_bytes())
                .map_err(io_error(&stored))?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            _lock: lock,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The sweep folder of a group.
    pub fn group_dir(&self, group: &Group) -> PathBuf {
        self.dir.join("groups").join(group.label())
    }

    /// Opens every group's sweep folder (each locked, as any sweep folder).
    pub fn open_groups(&self, study: &Study) -> Result<Vec<SweepFolder>, StudyError> {
        study
            .groups
            .iter()
            .map(|g| Ok(SweepFolder::open(&self.group_dir(g), &g.case)?))
            .collect()
    }
}

/// One row of `study.csv`: a group's overrides and one of its results.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRow {
    /// The group (index into `Study::groups`).
    pub group: usize,
    /// The stored result.
    pub result: FrequencyResult,
}

/// Writes `study.csv` (long form: the axes other than ω, then the sweep's columns) from every
/// result of the study's points that passes its checks; returns the rows.
pub fn write_study_csv(
    folder: &StudyFolder,
    study: &Study,
    groups: &[SweepFolder],
) -> Result<Vec<StudyRow>, StudyError> {
    let mut rows = Vec::new();
    for (k, (group, sweep)) in study.groups.iter().zip(groups).enumerate() {
        for result in sweep.all_results()? {
            if group
                .omegas
                .iter()
                .any(|w| w.to_bits() == result.omega.to_bits())
            {
                rows.push(StudyRow { group: k, result });
            }
        }
    }
    let mut text = String::new();
    for name in &study.axis_names {
        text.push_str(name);
        text.push(',');
    }
    text.push_str(RESULTS_HEADER);
    text.push('\n');
    for row in &rows {
        let group = &study.groups[row.group];
        for name in &study.axis_names {
            let value = group
                .overrides
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| value_text(v))
                .unwrap_or_default();
            text.push_str(&value);
            text.push(',');
        }
        text.push_str(&crate::sweep::results_row(&row.result));
        text.push('\n');
    }
    let path = folder.dir().join("study.csv");
    crate::io::write_atomically(&path, text.as_bytes()).map_err(io_error(&path))?;
    Ok(rows)
}

/// What a study did.
#[derive(Debug, Clone, Default)]
pub struct StudyOutcome {
    /// Each group's sweep outcome, in the study's group order.
    pub groups: Vec<SweepOutcome>,
    /// The rows of `study.csv`.
    pub rows: Vec<StudyRow>,
}

impl StudyOutcome {
    /// Points computed now.
    pub fn computed(&self) -> usize {
        self.groups.iter().map(|g| g.computed.len()).sum()
    }

    /// Points found finished.
    pub fn skipped(&self) -> usize {
        self.groups.iter().map(|g| g.skipped.len()).sum()
    }
}

/// Runs every point of `study` not yet finished in `folder`, in parallel on this machine (the
/// longest first, as a sweep's frequencies), then writes `study.csv`. `observer(k)` watches
/// group k.
pub fn run_study<'o>(
    study: &Study,
    folder: &StudyFolder,
    force: bool,
    observer: &dyn Fn(usize) -> &'o dyn SweepObserver,
) -> Result<StudyOutcome, StudyError> {
    let groups = folder.open_groups(study)?;
    let jobs: Vec<SweepJob> = study
        .groups
        .iter()
        .zip(&groups)
        .enumerate()
        .map(|(k, (g, sweep))| SweepJob {
            case: &g.case,
            folder: sweep,
            omegas: g.omegas.clone(),
            surface_omegas: Vec::new(),
            observer: observer(k),
        })
        .collect();
    let outcomes = run_jobs(&jobs, study.windows(), force);
    let rows = write_study_csv(folder, study, &groups)?;
    Ok(StudyOutcome {
        groups: outcomes?,
        rows,
    })
}

/// Draws the study's figures into `figures/`: amplitude and phase lag against ω with one curve
/// per group, and maps of the counteracting moment over (ω, depth) — over (ω, the first axis)
/// when the study has no depth axis — one map per combination of the other axes.
pub fn draw_study_figures(
    folder: &Path,
    study: &Study,
    rows: &[StudyRow],
) -> Result<Vec<PathBuf>, crate::report::ReportError> {
    use crate::report::{draw_curves, draw_map};
    let dir = folder.join("figures");
    std::fs::create_dir_all(&dir).map_err(|e| crate::report::ReportError {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let curve = |value: fn(&FrequencyResult) -> Real| -> Vec<(String, Vec<(Real, Real)>)> {
        study
            .groups
            .iter()
            .enumerate()
            .map(|(k, g)| {
                let mut points: Vec<(Real, Real)> = rows
                    .iter()
                    .filter(|r| r.group == k)
                    .map(|r| (r.result.omega, value(&r.result)))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                (point_text(&g.overrides), points)
            })
            .collect()
    };
    let mut files = draw_curves(
        &dir.join("amplitude"),
        "Moment amplitude (first harmonic) per study point",
        ("ω (rad/s)", "moment amplitude (N·m)"),
        &curve(|r| r.amplitude_nm),
        &[],
    )?;
    files.extend(draw_curves(
        &dir.join("phase_lag"),
        "Phase lag of the moment behind the roll per study point",
        ("ω (rad/s)", "phase lag (degrees)"),
        &curve(|r| r.phase_lag_deg),
        &[],
    )?);
    let map_axis = study
        .axis_names
        .iter()
        .find(|n| *n == "liquid.depth")
        .or(study.axis_names.first());
    if let Some(axis) = map_axis {
        // The groups split by their other overrides: one map each.
        let mut maps: Vec<(Overrides, MapCells)> = Vec::new();
        for row in rows {
            let group = &study.groups[row.group];
            let Some(y) = group
                .overrides
                .iter()
                .find(|(k, _)| k == axis)
                .and_then(|(_, v)| v.as_float().or(v.as_integer().map(|i| i as Real)))
            else {
                continue;
            };
            let others: Vec<(String, toml::Value)> = group
                .overrides
                .iter()
                .filter(|(k, _)| k != axis)
                .cloned()
                .collect();
            let cell = (row.result.omega, y, row.result.counteracting_nm);
            match maps.iter_mut().find(|(o, _)| *o == others) {
                Some((_, cells)) => cells.push(cell),
                None => maps.push((others, vec![cell])),
            }
        }
        for (others, cells) in &maps {
            let suffix = if others.is_empty() {
                String::new()
            } else {
                format!(
                    "_{}",
                    Group {
                        overrides: others.clone(),
                        case: study.base.clone(),
                        omegas: Vec::new()
                    }
                    .label()
                )
            };
            let title = format!("Counteracting moment M·sin φ (N·m) {}", point_text(others));
            files.extend(draw_map(
                &dir.join(format!("counteracting_map{suffix}")),
                &title,
                ("ω (rad/s)", axis.as_str()),
                cells,
            )?);
        }
    }
    Ok(files)
}
