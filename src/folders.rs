//! Output folders: an exclusive lock held by one slosh process for its whole life, and a run
//! folder cleared of an earlier run's outputs before a new run writes there.

use crate::case::{Case, STORED_TABLE_NAME};
use crate::io::{naming, write_atomically, RunSummary};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Name of the lock file in every output folder; it holds the pid of the process that last
/// locked the folder (the lock itself is the operating system's, released when the process
/// ends, even by `kill -9`).
pub const LOCK_FILE: &str = ".slosh.lock";

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// Another process holds the folder's lock.
    #[error(
        "the folder {folder} is in use by another slosh process (pid {pid}): wait for it to finish, or use another --out folder"
    )]
    Busy {
        /// The folder.
        folder: String,
        /// The holder's pid as written in its lock file.
        pid: String,
    },
    /// A run was asked to write into a sweep's folder.
    #[error(
        "{folder} holds a sweep (runs/ or results.csv): a run there would replace the sweep's case.toml; use another --out folder"
    )]
    HoldsSweep {
        /// The folder.
        folder: String,
    },
    /// A sweep was asked to write into a single run's folder.
    #[error(
        "{folder} holds a single run (summary.toml or timeseries.csv): use another --out folder for a sweep"
    )]
    HoldsRun {
        /// The folder.
        folder: String,
    },
    /// Something that is not one of slosh's files sits where a run's output goes.
    #[error(
        "{path} is in the way of this run's outputs and is not a file slosh wrote: remove it or use another --out folder"
    )]
    InTheWay {
        /// The path.
        path: String,
    },
    /// A file could not be read or written (the message names it).
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// An exclusive lock on an output folder, held until dropped.
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
}

impl FolderLock {
    /// Creates `dir` if needed and locks it, refusing a folder another process holds.
    pub fn acquire(dir: &Path) -> Result<Self, FolderError> {
        std::fs::create_dir_all(dir).map_err(naming(dir))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(naming(&path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let pid = std::fs::read_to_string(&path).unwrap_or_default();
                let pid = pid.trim();
                return Err(FolderError::Busy {
                    folder: dir.display().to_string(),
                    pid: if pid.is_empty() { "unknown" } else { pid }.to_string(),
                });
            }
            Err(TryLockError::Error(error)) => return Err(naming(&path)(error).into()),
        }
        file.set_len(0).map_err(naming(&path))?;
        writeln!(file, "{}", std::process::id()).map_err(naming(&path))?;
        Ok(Self { _file: file })
    }
}

/// True when `dir` holds a sweep's files.
pub fn holds_sweep(dir: &Path) -> bool {
    dir.join("runs").is_dir() || dir.join("results.csv").exists()
}

/// True when `dir` holds a single run's files.
pub fn holds_run(dir: &Path) -> bool {
    ["summary.toml", "timeseries.csv", "timeseries.csv.partial"]
        .iter()
        .any(|name| dir.join(name).exists())
}

/// Files a run writes at the top of its folder; an earlier run's are removed before a new one.
pub const RUN_OUTPUTS: [&str; 7] = [
    "summary.toml",
    "timeseries.csv",
    "timeseries.csv.partial",
    "gauges.csv",
    "gauges.csv.partial",
    "case.toml",
    STORED_TABLE_NAME,
];

/// A locked run folder, cleared of an earlier run's outputs.
#[derive(Debug)]
pub struct RunFolder {
    dir: PathBuf,
    _lock: FolderLock,
}

impl RunFolder {
    /// Locks `dir` (creating it), refuses a sweep's folder, and removes the outputs of an earlier
    /// run there (returned, so that the caller can say so); other files are left alone.
    pub fn open(dir: &Path) -> Result<(Self, Vec<PathBuf>), FolderError> {
        let lock = FolderLock::acquire(dir)?;
        if holds_sweep(dir) {
            return Err(FolderError::HoldsSweep {
                folder: dir.display().to_string(),
            });
        }
        // Everything is checked before anything is removed.
        let mut files = Vec::new();
        for name in RUN_OUTPUTS {
            let path = dir.join(name);
            match std::fs::symlink_metadata(&path) {
                Err(_) => {}
                Ok(meta) if meta.is_file() => files.push(path),
                Ok(_) => {
                    return Err(FolderError::InTheWay {
                        path: path.display().to_string(),
                    })
                }
            }
        }
        let vtk = dir.join("vtk");
        let vtk_files = if vtk.is_dir() {
            vtk_outputs(&vtk)?
        } else if vtk.exists() {
            return Err(FolderError::InTheWay {
                path: vtk.display().to_string(),
            });
        } else {
            Vec::new()
        };
        for path in files.iter().chain(&vtk_files) {
            std::fs::remove_file(path).map_err(naming(path))?;
        }
        let mut removed = files;
        if !vtk_files.is_empty() {
            removed.push(vtk);
        }
        Ok((
            Self {
                dir: dir.to_path_buf(),
                _lock: lock,
            },
            removed,
        ))
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes the case as run (`case.toml`, and its motion table beside it).
    pub fn write_case(&self, case: &Case) -> Result<(), FolderError> {
        write_case_files(&self.dir, case)
    }

    /// Writes `summary.toml` atomically; the error names the file.
    pub fn save_summary(&self, summary: &RunSummary) -> Result<PathBuf, FolderError> {
        let path = self.dir.join("summary.toml");
        write_atomically(&path, summary.to_toml().as_bytes()).map_err(naming(&path))?;
        Ok(path)
    }
}

/// Writes `case.toml` and the case's motion table into `dir`, each atomically.
pub fn write_case_files(dir: &Path, case: &Case) -> Result<(), FolderError> {
    for (name, text) in case.stored_files() {
        let path = dir.join(name);
        write_atomically(&path, text.as_bytes()).map_err(naming(&path))?;
    }
    Ok(())
}

/// An earlier run's VTK frames and indexes in `vtk`; anything else there is in the way.
fn vtk_outputs(vtk: &Path) -> Result<Vec<PathBuf>, FolderError> {
    let mut files = Vec::new();
    let entries = std::fs::read_dir(vtk).map_err(naming(vtk))?;
    for entry in entries {
        let path = entry.map_err(naming(vtk))?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let frame =
            (name.starts_with("fluid_") || name.starts_with("boundary_")) && name.ends_with(".vtu");
        let index = name == "fluid.pvd" || name == "boundary.pvd";
        if !(frame || index) || !path.is_file() {
            return Err(FolderError::InTheWay {
                path: path.display().to_string(),
            });
        }
        files.push(path);
    }
    Ok(files)
}

/// What `run_in_folder` did.
#[derive(Debug)]
pub struct RunOutcome {
    /// The summary (also in `summary.toml` when `saved` is `Ok`).
    pub summary: RunSummary,
    /// Outputs of an earlier run that were removed first.
    pub removed: Vec<PathBuf>,
    /// Where the summary went, or why the outputs could not all be saved: the computation is
    /// done either way, and the caller prints the summary.
    pub saved: Result<PathBuf, FolderError>,
}

/// Why `run_in_folder` stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    /// The folder cannot be used, or an output could not be started (nothing was computed).
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// The run failed; `summary.toml` says so and the time series up to the failure is kept.
    #[error("{error}\n(the time series up to the failure is in {series})")]
    Run {
        /// What failed.
        error: crate::run::RunError,
        /// The time series.
        series: String,
    },
}

/// Progress of a run in a folder: called after every step with the time reached, the start
/// (the settling's, negative) and the end (s).
pub type Progress<'a> = &'a mut dyn FnMut(crate::Real, crate::Real, crate::Real);

/// The `slosh run` command on a validated case: locks and clears `dir`, writes the case, runs
/// it with the time series (and VTK frames every `vtk_every` s, gauges when the case has them),
/// and saves `summary.toml`. With `until_steady` (a factor checked by
/// `run::check_until_steady`) a drifting window is run on (`run::run_case_until_steady`); the
/// case is written as given, the summary says how many periods were added, and the same
/// command on the written case repeats the run.
pub fn run_in_folder(
    case: &Case,
    dir: &Path,
    vtk_every: Option<crate::Real>,
    until_steady: Option<crate::Real>,
    progress: Progress,
) -> Result<RunOutcome, RunFolderError> {
    use crate::io::RunWriter;
    use crate::run::{run_case, run_case_until_steady, Observer, Sample};
    let (folder, removed) = RunFolder::open(dir)?;
    folder.write_case(case)?;
    let writer = RunWriter::create(dir, case.tank.width, case.run.output_interval, vtk_every)
        .and_then(|writer| writer.with_probes(dir, case))
        .map_err(FolderError::from)?;
    struct Writing<'a, 'b> {
        writer: RunWriter,
        progress: &'a mut Progress<'b>,
    }
    impl Observer for Writing<'_, '_> {
        fn step(
            &mut self,
            sample: &Sample,
            simulation: &crate::solver::Simulation,
        ) -> std::io::Result<()> {
            self.writer.step(sample, simulation)
        }
        fn progress(&mut self, time: crate::Real, start: crate::Real, end: crate::Real) {
            (self.progress)(time, start, end)
        }
    }
    let mut progress = progress;
    let mut observer = Writing {
        writer,
        progress: &mut progress,
    };
    let started = std::time::Instant::now();
    let result = match until_steady {
        None => run_case(case, &mut observer).map(|result| (result, None)),
        Some(factor) => run_case_until_steady(case, factor, &mut observer)
            .map(|(result, transient)| (result, Some(transient - case.motion.transient_periods))),
    };
    // The time series is kept either way: up to the failure, or whole.
    let finished_writing = observer.writer.finish();
    let wall = started.elapsed().as_secs_f64();
    match result {
        Ok((result, periods_added)) => {
            let mut summary = RunSummary::finished(&result, case.motion.omega, wall);
            if let (Some(factor), Some(added)) = (until_steady, periods_added) {
                summary.until_steady = Some(factor);
                summary.periods_added = Some(added);
                if let Some(warning) = &mut summary.warning {
                    warning.push_str(&crate::run::until_steady_cap_note(
                        factor,
                        case.motion.periods + added,
                    ));
                }
            }
            let saved = match finished_writing {
                Ok(()) => folder.save_summary(&summary),
                Err(error) => Err(error.into()),
            };
            Ok(RunOutcome {
                summary,
                removed,
                saved,
            })
        }
        Err(error) => {
            folder.save_summary(&RunSummary::failed(
                &error.to_string(),
                case.motion.omega,
                wall,
            ))?;
            finished_writing.map_err(FolderError::from)?;
            Err(RunFolderError::Run {
                error,
                series: dir.join("timeseries.csv").display().to_string(),
            })
        }
    }
}
