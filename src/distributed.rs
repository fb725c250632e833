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
use std::path::Path;

/// Rank 0's answer that there is no point left.
const STOP: u64 = u64::MAX;

/// A worker's message: ready for its first point, its last point done, or failed.
const READY: u64 = 0;
const DONE: u64 = 1;
const FAILED: u64 = 2;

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
    },
}

/// Runs `study` in `dir` over the ranks of `world`. With one rank it is the one-process study.
/// `observer(k)` watches group k on rank 0 (told of each point as its worker reports it).
pub fn run_study_distributed<'o, C: Communicator>(
    world: &C,
    study: &Study,
    dir: &Path,
    force: bool,
    observer: &dyn Fn(usize) -> &'o dyn SweepObserver,
) -> Result<RankOutcome, StudyError> {
    if world.size() == 1 {
        let folder = StudyFolder::open(dir, study)?;
        return Ok(RankOutcome::Coordinator(crate::study::run_study(
            study, &folder, force, observer,
        )?));
    }
    if world.rank() == 0 {
        coordinate(world, study, dir, force, observer).map(RankOutcome::Coordinator)
    } else {
        work(world, study, dir).map(|computed| RankOutcome::Worker {
            rank: world.rank(),
            computed,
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
    let (mut outcomes, pending) = pending_points(&jobs, study.file.window_scale, force)?;
    let mut next = pending.iter();
    let mut working: Vec<Option<(usize, Real)>> = vec![None; world.size() as usize];
    let mut stopped = 0;
    let mut failed = 0;
    while stopped < world.size() - 1 {
        let (message, status) = world.any_process().receive::<u64>();
        let rank = status.source_rank();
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
            None => {
                world.process_at_rank(rank).send(&[STOP, 0][..]);
                stopped += 1;
            }
        }
    }
    for (job, outcome) in jobs.iter().zip(&mut outcomes) {
        outcome.computed.sort_by(|a, b| a.total_cmp(b));
        let stored = job.folder.write_results_csv()?;
        outcome.results = stored.results;
        outcome.rejected = stored.rejected;
    }
    let rows = write_study_csv(&folder, study, &groups)?;
    if failed > 0 {
        return Err(StudyError::Invalid(format!(
            "{failed} points failed on their ranks (their messages are above); the others are stored: run the same command again to retry them"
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

/// Any rank but 0: asks for points until told to stop, computing each and storing its result.
fn work<C: Communicator>(world: &C, study: &Study, dir: &Path) -> Result<usize, StudyError> {
    let coordinator = world.process_at_rank(0);
    coordinator.send(&READY);
    let mut point = coordinator.receive_vec::<u64>().0;
    if point[0] == STOP {
        return Ok(0);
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
            Some(state) => compute_frequency(&jobs[k], omega, study.file.window_scale, state)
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
    Ok(computed)
}
