//! The speed benchmark behind `slosh bench`: the default case rolled at ω_1 for a fixed
//! simulated time at a chosen resolution, through the same code path as `slosh run`.

use crate::case::{Case, ModelOverride, WallKind};
use crate::run::{run_motion, RunError, Silent};
use crate::solver::Simulation;
use crate::sph::kernel::KernelShape;
use crate::Real;
use std::time::Instant;

/// One row of the benchmark table.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Boundary particles.
    pub boundary_particles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Time steps timed.
    pub steps: u64,
    /// Mean time step (s).
    pub mean_dt: Real,
    /// Wall-clock seconds of the timed part.
    pub wall_seconds: Real,
    /// Peak resident memory of the process (bytes), if the system reports it.
    pub peak_memory_bytes: Option<u64>,
    /// Neighbour-list rebuilds in the timed part.
    pub list_rebuilds: u64,
    /// Listed fluid neighbours per fluid particle at the end (pairs out to 2h plus the skin).
    pub neighbors_per_particle: Real,
    /// The wall model (`sph.walls`).
    pub walls: WallKind,
    /// The kernel (`sph.kernel`).
    pub kernel: KernelShape,
    /// h/dp.
    pub smoothing_ratio: Real,
    /// δ of the density diffusion (0: none).
    pub density_diffusion: Real,
}

impl BenchRow {
    /// Wall seconds per simulated second.
    pub fn wall_per_simulated_second(&self) -> Real {
        self.wall_seconds / (self.steps as Real * self.mean_dt)
    }

    /// Fluid particle-steps per wall second.
    pub fn particle_steps_per_second(&self) -> Real {
        self.fluid_particles as Real * self.steps as Real / self.wall_seconds
    }

    /// CSV header matching `to_csv`.
    pub const CSV_HEADER: &'static str = "fluid_particles,boundary_particles,threads,steps,mean_dt_s,wall_s,wall_s_per_sim_s,particle_steps_per_s,peak_memory_MiB,list_rebuilds,neighbors_per_particle,walls,kernel,smoothing_ratio,density_diffusion";

    /// The row as CSV.
    pub fn to_csv(&self) -> String {
        format!(
            "{},{},{},{},{:.4e},{:.3},{:.3},{:.4e},{},{},{:.2},{},{},{},{}",
            self.fluid_particles,
            self.boundary_particles,
            self.threads,
            self.steps,
            self.mean_dt,
            self.wall_seconds,
            self.wall_per_simulated_second(),
            self.particle_steps_per_second(),
            self.peak_memory_bytes
                .map(|b| format!("{:.1}", b as Real / 1048576.0))
                .unwrap_or_default(),
            self.list_rebuilds,
            self.neighbors_per_particle,
            self.walls.name(),
            self.kernel.name(),
            self.smoothing_ratio,
            self.density_diffusion,
        )
    }

    /// Parses `to_csv`.
    pub fn from_csv(line: &str) -> Option<Self> {
        let f: Vec<&str> = line.trim().split(',').collect();
        if f.len() != 15 {
            return None;
        }
        Some(Self {
            fluid_particles: f[0].parse().ok()?,
            boundary_particles: f[1].parse().ok()?,
            threads: f[2].parse().ok()?,
            steps: f[3].parse().ok()?,
            mean_dt: f[4].parse().ok()?,
            wall_seconds: f[5].parse().ok()?,
            peak_memory_bytes: f[8].parse::<Real>().ok().map(|m| (m * 1048576.0) as u64),
            list_rebuilds: f[9].parse().ok()?,
            neighbors_per_particle: f[10].parse().ok()?,
            walls: f[11].parse().ok()?,
            kernel: f[12].parse().ok()?,
            smoothing_ratio: f[13].parse().ok()?,
            density_diffusion: f[14].parse().ok()?,
        })
    }
}

/// The case at about `fluid_particles` fluid particles: dp and the boundary spacing scaled
/// together from the case's, the roll at ω_1, `simulated_time` seconds of motion, and the
/// model choices `model` over the case's own.
pub fn case_for(
    base: &Case,
    fluid_particles: usize,
    simulated_time: Real,
    model: &ModelOverride,
) -> Case {
    let mut case = base.clone();
    model.apply(&mut case.sph);
    let area = case.tank.breadth * case.liquid.depth;
    let dp = (area / fluid_particles.max(1) as Real).sqrt();
    let ratio = dp / case.sph.particle_spacing;
    case.sph.particle_spacing = dp;
    case.sph.boundary_spacing *= ratio;
    case.motion.omega = case.first_sloshing_frequency();
    case.motion.periods = simulated_time / case.period();
    case.motion.ramp_periods = 0.0;
    case.motion.transient_periods = 0.0;
    case
}

/// Checks every field of a benchmark case but the window (which may be shorter than a period:
/// the benchmark does not analyse).
pub fn validate(case: &Case) -> Result<(), crate::case::CaseError> {
    let mut check = case.clone();
    check.motion.periods = 2.0;
    check.validate()
}

/// Peak resident memory of this process (VmHWM of /proc/self/status), where available.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Runs one benchmark configuration in the current thread pool: `warmup_steps` untimed steps
/// of settling, then the timed roll through `run_motion`, the time loop of `slosh run`.
pub fn bench_one(case: &Case, warmup_steps: u64) -> Result<BenchRow, RunError> {
    let mut simulation = Simulation::new(case);
    for _ in 0..warmup_steps {
        if simulation.time() >= 0.0 {
            break;
        }
        simulation.step(-simulation.time())?;
    }
    let mut settled = simulation;
    // Skip what remains of settling: the timed part is the forced motion.
    settled.skip_to_motion();
    let started = Instant::now();
    let motion = run_motion(settled, case, &mut Silent)?;
    let wall_seconds = started.elapsed().as_secs_f64();
    Ok(BenchRow {
        fluid_particles: motion.fluid_particles,
        boundary_particles: motion.boundary_particles,
        threads: rayon::current_num_threads(),
        steps: motion.steps,
        mean_dt: case.motion.periods * case.period() / motion.steps.max(1) as Real,
        wall_seconds,
        peak_memory_bytes: peak_memory_bytes(),
        list_rebuilds: motion.list_rebuilds,
        neighbors_per_particle: motion.neighbor_pairs as Real
            / motion.fluid_particles.max(1) as Real,
        walls: case.sph.walls,
        kernel: case.sph.kernel,
        smoothing_ratio: case.sph.smoothing_ratio(),
        density_diffusion: case.sph.density_diffusion,
    })
}

/// Why a benchmark configuration could not be timed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The child process could not be started.
    #[error("running a benchmark configuration: {0}")]
    Spawn(std::io::Error),
    /// The configuration failed.
    #[error("benchmark at {particles} particles, {threads} threads failed: {message}")]
    Failed {
        /// Fluid particles asked for.
        particles: usize,
        /// Threads.
        threads: usize,
        /// Its standard error.
        message: String,
    },
    /// Its row could not be read.
    #[error("unreadable benchmark row `{0}`")]
    Row(String),
    /// The sweep failed.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
}

/// Times one configuration in a child process of `exe` (`slosh bench-one`), so that the peak
/// memory measured is that configuration's alone; returns its CSV line and row.
pub fn time_in_child(
    exe: &std::path::Path,
    particles: usize,
    threads: usize,
    sim_time: Real,
    warmup_steps: u64,
    model: &ModelOverride,
) -> Result<(String, BenchRow), BenchError> {
    let output = std::process::Command::new(exe)
        .args(["--threads", &threads.to_string(), "bench-one"])
        .args(["--particles", &particles.to_string()])
        .args(["--sim-time", &sim_time.to_string()])
        .args(["--warmup-steps", &warmup_steps.to_string()])
        .args(model.flags().split_whitespace())
        .output()
        .map_err(BenchError::Spawn)?;
    if !output.status.success() {
        return Err(BenchError::Failed {
            particles,
            threads,
            message: String::from_utf8_lossy(&output.stderr).into_owned(),
        });
    }
    let line = String::from_utf8_lossy(&output.stdout).trim().to_string();
    let row = BenchRow::from_csv(&line).ok_or_else(|| BenchError::Row(line.clone()))?;
    Ok((line, row))
}

/// The whole default sweep, timed.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepBench {
    /// Frequencies run.
    pub frequencies: usize,
    /// Time steps of all their motions.
    pub steps: u64,
    /// Simulated seconds: every frequency's motion and one settling.
    pub simulated_seconds: Real,
    /// Wall-clock seconds of the whole sweep.
    pub wall_seconds: Real,
    /// Worker threads.
    pub threads: usize,
}

impl SweepBench {
    /// The CSV header and row.
    pub fn to_csv(&self) -> String {
        format!(
            "frequencies,steps,simulated_s,wall_s,threads\n{},{},{:.3},{:.3},{}\n",
            self.frequencies, self.steps, self.simulated_seconds, self.wall_seconds, self.threads
        )
    }
}

/// Runs the paper's whole default sweep (32 frequencies, default windows) in a fresh temporary
/// folder, removed afterwards: the sweep's speed target.
pub fn time_default_sweep(
    observer: &dyn crate::sweep::SweepObserver,
) -> Result<SweepBench, BenchError> {
    let case = Case::paper();
    let omegas = crate::sweep::paper_omegas();
    let dir = std::env::temp_dir().join(format!("slosh-bench-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let folder = crate::sweep::SweepFolder::open(&dir, &case)?;
    let simulated: Real = omegas
        .iter()
        .map(|&omega| {
            let (c, _) = crate::sweep::frequency_case(&case, omega, 1.0);
            c.motion.periods * c.period()
        })
        .sum::<Real>()
        + case.run.settling_time;
    let started = Instant::now();
    let outcome = crate::sweep::run_sweep(&case, &omegas, 1.0, &folder, true, &[], observer);
    let wall_seconds = started.elapsed().as_secs_f64();
    drop(folder);
    let _ = std::fs::remove_dir_all(&dir);
    let outcome = outcome?;
    Ok(SweepBench {
        frequencies: outcome.results.len(),
        steps: outcome.results.iter().map(|r| r.steps).sum(),
        simulated_seconds: simulated,
        wall_seconds,
        threads: rayon::current_num_threads(),
    })
}
