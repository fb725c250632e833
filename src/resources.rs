//! What a case will cost, estimated from its fields before anything is built: particles, time
//! steps and memory, checked against the machine so that an impossible case is refused with
//! the estimate in the message instead of aborting on a failed allocation.

use crate::case::Case;
use crate::{Real, GRAVITY};

/// Memory per particle (bytes): at 16× the paper's resolution `slosh bench` measures 965 B per
/// particle for the paper's model and 1094 B for the recommended one (dummy walls, Wendland C2
/// at h = 1.6 dp: more pairs; 2026-12-25, docs/performance.md); 1.25 KiB leaves a margin.
pub const BYTES_PER_PARTICLE: Real = 1280.0;

/// Memory per motion time step (bytes): the run keeps time, reference and moment of every step
/// (3 × 8 B) for the analysis, and a sweep's result copies them once more.
pub const BYTES_PER_STEP: Real = 48.0;

/// Memory a command may use without `--allow-large` (bytes): 4 GiB, a laptop's comfortable share.
pub const SOFT_MEMORY_LIMIT: Real = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Fewest time steps per period of the motion: the first-harmonic analysis refuses fewer
/// than `analysis::SAMPLES_PER_PERIOD` samples per period.
pub const STEPS_PER_PERIOD: Real = crate::analysis::SAMPLES_PER_PERIOD as Real;

/// The estimated cost of one run of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Fluid particles.
    pub fluid_particles: Real,
    /// Boundary particles.
    pub boundary_particles: Real,
    /// Largest time step (s): the smaller of the paper's gravity and acoustic criteria (section
    /// 3.5, Δt_1 = 0.5 √(h/g) and C·Δt_2 = C·2h/(c_s(2 + α))); the boundary criterion only
    /// lowers it.
    pub time_step: Real,
    /// Time steps of settling and motion, at least.
    pub steps: Real,
    /// Memory of the run (bytes).
    pub bytes: Real,
}

/// Estimates particles, steps and memory of `case` from its fields alone.
pub fn estimate(case: &Case) -> Estimate {
    let (fluid, boundary) = case.estimated_particles();
    let h = case.smoothing_length();
    let sph = &case.sph;
    let gravity_step = 0.5 * (h / GRAVITY).sqrt();
    let acoustic_step =
        sph.time_step_factor() * 2.0 * h / (sph.sound_speed * (2.0 + sph.viscosity_alpha));
    let time_step = gravity_step.min(acoustic_step);
    let motion_steps = case.motion.periods * case.period() / time_step;
    let steps = case.run.settling_time / time_step + motion_steps;
    Estimate {
        fluid_particles: fluid,
        boundary_particles: boundary,
        time_step,
        steps,
        bytes: (fluid + boundary) * BYTES_PER_PARTICLE + motion_steps * BYTES_PER_STEP,
    }
}

/// Why a case is refused before it runs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResourceError {
    /// More memory than the machine has.
    #[error(
        "{what} needs about {} ({:.3e} particles, {:.3e} time steps{}), more than this machine's {}: coarsen the case (sph.particle_spacing, motion.periods) or run it on a larger machine",
        gib(*.bytes), .particles, .steps, concurrency(*.concurrent), gib(*.machine)
    )]
    TooLarge {
        /// What was estimated.
        what: String,
        /// Bytes needed.
        bytes: Real,
        /// Particles per run.
        particles: Real,
        /// Steps per run.
        steps: Real,
        /// Runs at once.
        concurrent: usize,
        /// Bytes the machine has.
        machine: Real,
    },
    /// More memory than the soft limit, without `--allow-large`.
    #[error(
        "{what} needs about {} ({:.3e} particles, {:.3e} time steps{}), above the {} a command may take without --allow-large",
        gib(*.bytes), .particles, .steps, concurrency(*.concurrent), gib(SOFT_MEMORY_LIMIT)
    )]
    AboveSoftLimit {
        /// What was estimated.
        what: String,
        /// Bytes needed.
        bytes: Real,
        /// Particles per run.
        particles: Real,
        /// Steps per run.
        steps: Real,
        /// Runs at once.
        concurrent: usize,
    },
    /// The motion's period is shorter than `STEPS_PER_PERIOD` time steps.
    #[error(
        "{what}: the period 2π/ω = {period:.4e} s is shorter than {} time steps of about {time_step:.4e} s: the moment's first harmonic cannot be resolved (lower motion.omega or refine sph.particle_spacing)",
        STEPS_PER_PERIOD
    )]
    PeriodUnresolved {
        /// What was estimated.
        what: String,
        /// The period (s).
        period: Real,
        /// The time step (s).
        time_step: Real,
    },
}

fn gib(bytes: Real) -> String {
    format!("{:.2} GiB", bytes / (1024.0 * 1024.0 * 1024.0))
}

fn concurrency(runs: usize) -> String {
    if runs > 1 {
        format!(", {runs} runs at once")
    } else {
        String::new()
    }
}

/// The machine's memory (bytes) from `/proc/meminfo`, where there is one.
pub fn machine_memory() -> Option<Real> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: Real = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Checks that `concurrent` runs of `case` at once (a sweep's frequencies in parallel) fit the
/// machine and, unless `allow_large`, the soft limit, and that the motion's period spans enough
/// time steps. `what` names the work in the message.
pub fn check(
    case: &Case,
    concurrent: usize,
    allow_large: bool,
    what: &str,
) -> Result<Estimate, ResourceError> {
    let e = estimate(case);
    let period = case.period();
    if period < STEPS_PER_PERIOD * e.time_step {
        return Err(ResourceError::PeriodUnresolved {
            what: what.to_string(),
            period,
            time_step: e.time_step,
        });
    }
    let concurrent = concurrent.max(1);
    let bytes = e.bytes * concurrent as Real;
    let particles = e.fluid_particles + e.boundary_particles;
    if let Some(machine) = machine_memory() {
        if bytes > machine {
            return Err(ResourceError::TooLarge {
                what: what.to_string(),
                bytes,
                particles,
                steps: e.steps,
                concurrent,
                machine,
            });
        }
    }
    if bytes > SOFT_MEMORY_LIMIT && !allow_large {
        return Err(ResourceError::AboveSoftLimit {
            what: what.to_string(),
            bytes,
            particles,
            steps: e.steps,
            concurrent,
        });
    }
    Ok(e)
}

/// Most worker threads accepted: more than 8 per core only adds switching.
pub fn max_threads() -> usize {
    8 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_case_fits_and_its_estimate_is_its_lattice() {
        let case = Case::paper();
        let e = check(&case, 1, false, "the paper's case").unwrap();
        // The lattice is 229 × 11 = 2519 particles; the area estimate differs by the edge rows.
        assert!((e.fluid_particles / 2519.0 - 1.0).abs() < 0.05, "{e:?}");
        assert!(e.bytes < 1e8);
    }

    #[test]
    fn a_period_shorter_than_the_steps_is_refused() {
        let mut case = Case::paper();
        case.motion.omega = 1e9;
        let err = check(&case, 1, false, "run").unwrap_err();
        assert!(
            matches!(err, ResourceError::PeriodUnresolved { .. }),
            "{err}"
        );
    }
}
