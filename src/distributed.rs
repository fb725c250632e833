//! A study distributed over MPI ranks (`mpirun -np N slosh study STUDY.toml --out DIR`, built
//! with `--features mpi`): rank 0 holds the folder's lock and hands points to idle ranks, the
//! longest first; every other rank computes the points it is given, each from its group's
//! settled state (settled by that rank, deterministically), and writes each result atomically
//! into the shared folder. Results are those of the one-process study, bit for bit.

use crate::study::{write_study_csv, Study, StudyError, StudyFolder, StudyOutcome};
use crate::sweep::{
    compute_frequency, pending_points, settled_state, QuietSweep, SweepFolder, SweepJob,
    SweepObserver,
};
use crate::Real;
use mpi::traits::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Rank 0's answer that there is no point left.
const STOP: u64 = u64::MAX;

/// A worker's message: ready for its first point, its last point done, or failed.
const READY: u64 = 0;
const DONE: u64 = 1;
const FAILED: u64 = 2;

/// How often a worker writes its heartbeat file (`.ranks/<rank>` in the study folder).
const HEARTBEAT: Duration = Duration::from_secs(1);

/// The default time after which a worker whose heartbeat has not changed is taken as lost:
/// plain MPI tells no rank that another died, and with `--mca orte_enable_recovery 1` OpenMPI
/// keeps the job going without it. Twenty heartbeats: a slow shared file system does not lose
/// a rank by accident.
pub const LOST_AFTER: Duration = Duration::from_secs(20);

/// The heartbeat file of `rank`.
fn heartbeat_path(dir: &Path, rank: i32) -> PathBuf {
    dir.join(".ranks").join(rank.to_string())
}

/// Writes a counter into this rank's heartbeat file every `HEARTBEAT` until dropped.
struct Heartbeat {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Heartbeat {
    fn start(dir: &Path, rank: i32) -> Self {
        let path = heartbeat_path(dir, rank);
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let _ = std::fs::create_dir_all(path.parent().expect("a folder"));
            let mut beat: u64 = 0;
            while !flag.load(Ordering::Relaxed) {
                beat += 1;
                let text = format!("pid {} beat {beat}\n", std::process::id());
                let _ = crate::io::write_atomically(&path, text.as_bytes());
                std::thread::sleep(HEARTBEAT);
            }
        });
        Self {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Rank 0's view of one worker's heartbeat: the last content seen and when it changed.
struct Pulse {
    last: Option<String>,
    changed: Instant,
}

impl Pulse {
    /// Reads the worker's heartbeat; true when it has not changed for `lost_after`.
    fn lost(&mut self, dir: &Path, rank: i32, lost_after: Duration) -> bool {
        let now = std::fs::read_to_string(heartbeat_path(dir, rank)).ok();
        if now.is_some() && now != self.last {
            self.last = now;
            self.changed = Instant::now();
        }
        self.changed.elapsed() > lost_after
    }
}

/// What one rank did.
#[derive(Debug)]
pub enum RankOutcome {
    /// Rank 0: the study's outcome (points computed by the workers count as computed).
    Coordinator(StudyOutcome),
    /// Any other rank: how many points it computed.
    Worker {
        /// This rank.
        rank: i32,
        /// Points it computed.
        computed: usize,
        /// A rank was lost: MPI cannot finalize with it, so this process must end without
        /// finalizing (`std::process::exit`), as rank 0 does.
        abandon: bool,
    },
}

/// Runs `study` in `dir` over the ranks of `world`. With one rank it is the one-process study.
/// `observer(k)` watches group k on rank 0 (told of each point as its worker reports it). A
/// worker whose heartbeat stays silent for `lost_after` is taken as lost: its point is left
/// unfinished, the others go on (under `mpirun --mca orte_enable_recovery 1`; without it
/// OpenMPI ends the whole job when a rank dies).
pub fn run_study_distributed<'o, C: Communicator>(
    world: &C,
    study: &Study,
    dir: &Path,
    force: bool,
    lost_after: Duration,
    observer: &dyn Fn(usize) -> &'o dyn SweepObserver,
) -> Result<RankOutcome, StudyError> {
    if world.size() == 1 {
        let folder = StudyFolder::open(dir, study)?;
        return Ok(RankOutcome::Coordinator(crate::study::run_study(
            study, &folder, force, observer,
        )?));
    }
    if world.rank() == 0 {
        coordinate(world, study, dir, force, lost_after, observer).map(RankOutcome::Coordinator)
    } else {
        work(world, study, dir).map(|(computed, abandon)| RankOutcome::Worker {
            rank: world.rank(),
            computed,
            abandon,
        })
    }
}

/// Rank 0: locks and prepares the folders, hands out the pending points longest first, and
/// writes `study.csv` when every worker has stopped.
fn coordinate<'o, C: Communicator>(
    world: &C,
    study: &Study,
    dir: &Path,
    force: bool,
    lost_after: Duration,
    observer: &dyn Fn(usize) -> &'o dyn SweepObserver,
) -> Result<StudyOutcome, StudyError> {
    let prepared = StudyFolder::open(dir, study).and_then(|folder| {
        let groups = folder.open_groups(study)?;
        Ok((folder, groups))
    });
    let (folder, groups) = match prepared {
        Ok(prepared) => prepared,
        Err(error) => {
            // Stop every worker before reporting: they are waiting for their first point.
            for _ in 1..world.size() {
                let (_, status) = world.any_process().receive::<u64>();
                world
                    .process_at_rank(status.source_rank())
                    .send(&[STOP, 0][..]);
            }
            return Err(error);
        }
    };
    let jobs = jobs(study, &groups, &|k| observer(k));
    let (mut outcomes, pending) = pending_points(&jobs, study.windows(), force)?;
    let mut next = pending.iter();
    let ranks = world.size() as usize;
    let mut working: Vec<Option<(usize, Real)>> = vec![None; ranks];
    let mut stopped = vec![false; ranks];
    stopped[0] = true;
    let mut pulses: Vec<Pulse> = (0..ranks)
        .map(|_| Pulse {
            last: None,
            changed: Instant::now(),
        })
        .collect();
    let mut failed = 0;
    let mut lost = Vec::new();
    let mut idle = Vec::new();
    while stopped.iter().any(|s| !s) {
        let Some(status) = world.any_process().immediate_probe() else {
            // Nobody is talking: check that every running worker is still alive.
            for rank in 1..ranks {
                if !stopped[rank] && pulses[rank].lost(dir, rank as i32, lost_after) {
                    stopped[rank] = true;
                    if let Some((k, omega)) = working[rank].take() {
                        failed += 1;
                        lost.push(format!(
                            "rank {rank} (computing {}, ω = {omega} rad/s)",
                            study.groups[k].label()
                        ));
                    } else {
                        lost.push(format!("rank {rank}"));
                    }
                }
            }
            std::thread::sleep(Duration::from_millis(5));
            continue;
        };
        let rank = status.source_rank();
        let (message, _) = world.process_at_rank(rank).receive::<u64>();
        if let Some((k, omega)) = working[rank as usize].take() {
            match (message, jobs[k].folder.finished_result(omega)) {
                (DONE, Some(result)) => {
                    jobs[k].observer.finished(&result, true);
                    outcomes[k].computed.push(omega);
                }
                _ => failed += 1,
            }
        }
        match next.next() {
            Some(&(k, omega)) => {
                working[rank as usize] = Some((k, omega));
                world
                    .process_at_rank(rank)
                    .send(&[k as u64, omega.to_bits()][..]);
            }
            // No point left: the rank waits for the final word, sent once every rank is known
            // to be idle or lost (whether MPI can be finalized depends on it).
            None => {
                idle.push(rank);
                stopped[rank as usize] = true;
            }
        }
    }
    let abandon = u64::from(!lost.is_empty());
    for rank in idle {
        world.process_at_rank(rank).send(&[STOP, abandon][..]);
    }
    for (job, outcome) in jobs.iter().zip(&mut outcomes) {
        outcome.computed.sort_by(|a, b| a.total_cmp(b));
        let stored = job.folder.write_results_csv()?;
        outcome.results = stored.results;
        outcome.rejected = stored.rejected;
    }
    let rows = write_study_csv(&folder, study, &groups)?;
    if !lost.is_empty() {
        return Err(StudyError::RanksLost(format!(
            "{} lost (no heartbeat for {} s): its point is left unfinished",
            lost.join(", "),
            lost_after.as_secs_f64()
        )));
    }
    if failed > 0 {
        return Err(StudyError::Unfinished(format!(
            "{failed} points failed on their ranks (their messages are above)"
        )));
    }
    Ok(StudyOutcome {
        groups: outcomes,
        rows,
    })
}

/// The sweep jobs of a study over its group folders.
fn jobs<'a>(
    study: &'a Study,
    groups: &'a [SweepFolder],
    observer: &dyn Fn(usize) -> &'a dyn SweepObserver,
) -> Vec<SweepJob<'a>> {
    study
        .groups
        .iter()
        .zip(groups)
        .enumerate()
        .map(|(k, (g, folder))| SweepJob {
            case: &g.case,
            folder,
            omegas: g.omegas.clone(),
            surface_omegas: Vec::new(),
            observer: observer(k),
        })
        .collect()
}

/// Any rank but 0: asks for points until told to stop, computing each and storing its result;
/// returns the points computed and whether a rank was lost (then MPI must not be finalized).
fn work<C: Communicator>(
    world: &C,
    study: &Study,
    dir: &Path,
) -> Result<(usize, bool), StudyError> {
    let _heartbeat = Heartbeat::start(dir, world.rank());
    let coordinator = world.process_at_rank(0);
    coordinator.send(&READY);
    let mut point = coordinator.receive_vec::<u64>().0;
    if point[0] == STOP {
        return Ok((0, point[1] != 0));
    }
    // Rank 0 has created every group folder before handing out the first point.
    let groups: Vec<SweepFolder> = match study
        .groups
        .iter()
        .map(|g| SweepFolder::open_shared(&dir.join("groups").join(g.label()), &g.case))
        .collect::<Result<_, _>>()
    {
        Ok(groups) => groups,
        Err(error) => {
            // Rank 0 waits for an answer to every point it hands out: fail each until stopped.
            while point[0] != STOP {
                coordinator.send(&FAILED);
                point = coordinator.receive_vec::<u64>().0;
            }
            return Err(error.into());
        }
    };
    let jobs = jobs(study, &groups, &|_| &QuietSweep);
    let mut settled: Vec<Option<crate::solver::Simulation>> = jobs.iter().map(|_| None).collect();
    let mut computed = 0;
    while point[0] != STOP {
        let (k, omega) = (point[0] as usize, Real::from_bits(point[1]));
        if settled[k].is_none() {
            settled[k] = settled_state(jobs[k].case).ok();
        }
        let result = match &settled[k] {
            Some(state) => compute_frequency(&jobs[k], omega, study.windows(), state)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            None => Err("the group's case did not settle".to_string()),
        };
        let message = match result {
            Ok(()) => {
                computed += 1;
                DONE
            }
            Err(error) => {
                eprintln!("rank {}: ω = {omega} rad/s failed: {error}", world.rank());
                FAILED
            }
        };
        coordinator.send(&message);
        point = coordinator.receive_vec::<u64>().0;
    }
    Ok((computed, point[1] != 0))
}
