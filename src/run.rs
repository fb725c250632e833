//! One forced-roll run of a case: settling, the motion, and the first-harmonic analysis of the
//! moment, with an observer that receives every step (for output files and progress).

use crate::analysis::{
    first_harmonic, period_spread, response, unsteady_warning, whole_period_window, AnalysisError,
    PeriodSpread, Response,
};
use crate::case::Case;
use crate::loads::Loads;
use crate::motion::Pose;
use crate::solver::{Simulation, SimulationError};
use crate::Real;

/// One sample of the time series, at the start t_n of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time since the motion started (s).
    pub time: Real,
    /// Tank pose (roll angle and rate).
    pub pose: Pose,
    /// Loads of the liquid on the tank, per unit width.
    pub loads: Loads,
    /// Earth position of the roll axis (m): the pose's origin unless the tank sits off the axis
    /// (`TankMotion::roll_axis`).
    pub axis: [Real; 2],
    /// Time step taken from this sample (s).
    pub dt: Real,
}

impl Sample {
    /// The phase reference's coordinate: the roll angle, or the roll axis' sway or heave.
    pub fn reference(&self, dof: crate::motion::Dof) -> Real {
        dof.of(&Pose {
            offset: self.axis,
            ..self.pose
        })
    }
}

/// Receives the run as it goes. Errors stop the run.
pub trait Observer {
    /// Called after every step of the motion phase with the sample at the step's start and
    /// the state at its end.
    fn step(&mut self, sample: &Sample, simulation: &Simulation) -> std::io::Result<()>;
    /// Called after every step (settling included) with the time reached and the final time.
    fn progress(&mut self, _time: Real, _start: Real, _end: Real) {}
}

/// An observer that ignores everything.
pub struct Silent;

impl Observer for Silent {
    fn step(&mut self, _: &Sample, _: &Simulation) -> std::io::Result<()> {
        Ok(())
    }
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation became invalid.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The analysis could not be done.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// An output could not be written.
    #[error("writing output: {0}")]
    Io(#[from] std::io::Error),
}

/// Command-line values that replace a case's (`slosh run --omega --periods --transient-periods`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Roll frequency ω (rad/s).
    pub omega: Option<Real>,
    /// Periods simulated.
    pub periods: Option<Real>,
    /// Leading periods left out of the analysis.
    pub transient_periods: Option<Real>,
}

impl Overrides {
    /// The case with the overrides applied, validated. A shorter run keeps its transient inside
    /// it (at most periods − 1, the ramp no longer than the transient) unless the transient is
    /// given too.
    pub fn apply(&self, case: &Case) -> Result<Case, crate::case::CaseError> {
        let mut case = case.clone();
        if let Some(omega) = self.omega {
            case = case.with_omega(omega);
        }
        if let Some(periods) = self.periods {
            case.motion.periods = periods;
            if self.transient_periods.is_none() && case.motion.transient_periods > periods - 1.0 {
                case.motion.transient_periods = (periods - 1.0).max(0.0);
                case.motion.ramp_periods =
                    case.motion.ramp_periods.min(case.motion.transient_periods);
            }
        }
        if let Some(transient) = self.transient_periods {
            case.motion.transient_periods = transient;
        }
        case.validate()?;
        Ok(case)
    }
}

/// Outcome of a run: the first-harmonic response and how the run went.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// First harmonics of the moment per unit width and of the phase reference, and the lag.
    pub response: Response,
    /// What the phase lag is measured against.
    pub phase_reference: crate::motion::Dof,
    /// Out-of-plane width (m): tank moment = moment per unit width × width.
    pub width: Real,
    /// Settling duration (s).
    pub settling_time: Real,
    /// Mean time step during the motion (s).
    pub mean_dt: Real,
    /// The motion's samples and step counts.
    pub motion: Motion,
    /// How much the single periods of the window differ (moment per unit width); None for a
    /// window of one period or a response with no phase.
    pub spread: Option<PeriodSpread>,
}

impl RunResult {
    /// First-harmonic amplitude of the tank moment (N·m), the 2D amplitude times the width.
    pub fn tank_moment_amplitude(&self) -> Real {
        self.response.moment.amplitude * self.width
    }

    /// Period-to-period standard deviations of the tank moment's amplitude (N·m) and of the
    /// phase lag (degrees), if measured (`analysis::period_spread`).
    pub fn tank_moment_spread(&self) -> Option<(Real, Real)> {
        self.spread
            .map(|s| (s.amplitude * self.width, s.phase_lag.to_degrees()))
    }

    /// How much the window's later half differs from its earlier half: the tank moment's
    /// amplitude (N·m) and the lag (degrees), if measured (`analysis::PeriodSpread`).
    pub fn tank_moment_drift(&self) -> Option<(Real, Real)> {
        self.spread.map(|s| {
            (
                s.amplitude_drift * self.width,
                s.phase_lag_drift.to_degrees(),
            )
        })
    }

    /// A warning when the response still drifts over its window (`analysis::unsteady_warning`).
    pub fn unsteady_warning(&self) -> Option<String> {
        self.spread.and_then(|s| {
            unsteady_warning(
                self.response.moment.amplitude,
                s.amplitude,
                s.amplitude_drift,
                s.phase_lag_drift.to_degrees(),
            )
        })
    }
}

/// Largest particle speed (m/s).
pub fn max_speed(simulation: &Simulation) -> Real {
    let f = &simulation.fluid;
    f.vx.iter()
        .zip(&f.vy)
        .map(|(u, v)| u.hypot(*v))
        .fold(0.0, Real::max)
}

/// Runs the settling phase (tank still, velocities damped) until t = 0.
pub fn settle(
    simulation: &mut Simulation,
    end: Real,
    observer: &mut dyn Observer,
) -> Result<(), SimulationError> {
    let start = simulation.settling_start();
    while simulation.time() < 0.0 {
        simulation.step(-simulation.time())?;
        observer.progress(simulation.time(), start, end);
    }
    Ok(())
}

/// Runs a validated case end to end: settling, `case.motion.periods` periods of roll, and the
/// first-harmonic analysis over the whole periods after `case.motion.transient_periods`.
pub fn run_case(case: &Case, observer: &mut dyn Observer) -> Result<RunResult, RunError> {
    let mut simulation = Simulation::new(case);
    let end = case.motion.periods * case.period();
    settle(&mut simulation, end, observer)?;
    run_settled(simulation, case, observer)
}

/// The time loop of the motion phase: every sample, and how many steps it took.
#[derive(Debug, Clone, Default)]
pub struct Motion {
    /// Sample times (s), every step and the closing state.
    pub times: Vec<Real>,
    /// The phase reference's coordinate (`Case::phase_reference`: rad for roll, m for sway or
    /// heave).
    pub references: Vec<Real>,
    /// Moments per unit width (N·m/m).
    pub moments: Vec<Real>,
    /// Steps taken.
    pub steps: u64,
    /// Steps of the settling before it.
    pub settling_steps: u64,
    /// Largest particle speed at the start of the motion (m/s).
    pub settling_residual_speed: Real,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Boundary particles.
    pub boundary_particles: usize,
    /// Neighbour-list rebuilds during the motion.
    pub list_rebuilds: u64,
    /// Fluid pairs in the neighbour list at the end (each pair counted from both sides).
    pub neighbor_pairs: usize,
    /// Particle-steps of the motion in which a wall face pushed a fluid particle by its
    /// short-range contact (`Loads::face_contacts`; the dummy walls' safety net).
    pub face_contact_particle_steps: u64,
}

/// Runs `case.motion.periods` periods of the case's roll from a settled simulation (the
/// settled state does not depend on the roll frequency, so a sweep settles once).
pub fn run_motion(
    simulation: Simulation,
    case: &Case,
    observer: &mut dyn Observer,
) -> Result<Motion, RunError> {
    run_prescribed(
        simulation,
        crate::motion::TankMotion::of_case(case),
        case.motion.periods * case.period(),
        case.phase_reference(),
        observer,
    )
}

/// Runs a settled simulation under `motion` until t = `end` (s), recording every step with
/// `reference` as the phase reference's coordinate: the time loop of `run_motion`, for a motion
/// that is not the case's own (a forced roll that stops, `decay`).
pub fn run_prescribed(
    mut simulation: Simulation,
    motion: crate::motion::TankMotion,
    end: Real,
    reference: crate::motion::Dof,
    observer: &mut dyn Observer,
) -> Result<Motion, RunError> {
    simulation.set_motion(motion);
    let settling_steps = simulation.steps();
    let (settling_rebuilds, _) = simulation.neighbor_statistics();
    let settling_residual_speed = max_speed(&simulation);
    let (mut times, mut references, mut moments) = (Vec::new(), Vec::new(), Vec::new());
    let mut face_contacts = 0;
    let start = simulation.settling_start();
    loop {
        let remaining = end - simulation.time();
        if remaining <= 1e-12 * end {
            break;
        }
        let report = simulation.step(remaining)?;
        let sample = Sample {
            time: report.time,
            pose: report.pose,
            loads: report.loads,
            axis: simulation.motion().roll_axis(&report.pose),
            dt: report.dt,
        };
        times.push(sample.time);
        references.push(sample.reference(reference));
        moments.push(sample.loads.moment);
        face_contacts += u64::from(sample.loads.face_contacts);
        observer.step(&sample, &simulation)?;
        observer.progress(simulation.time(), start, end);
    }
    // The state at the end closes the last period.
    let (pose, loads) = simulation.current_loads();
    let last = Sample {
        time: simulation.time(),
        pose,
        loads,
        axis: simulation.motion().roll_axis(&pose),
        dt: 0.0,
    };
    times.push(last.time);
    references.push(last.reference(reference));
    moments.push(loads.moment);
    observer.step(&last, &simulation)?;
    let (rebuilds, neighbor_pairs) = simulation.neighbor_statistics();
    Ok(Motion {
        list_rebuilds: rebuilds - settling_rebuilds,
        neighbor_pairs,
        face_contact_particle_steps: face_contacts,
        times,
        references,
        moments,
        steps: simulation.steps() - settling_steps,
        settling_steps,
        settling_residual_speed,
        fluid_particles: simulation.fluid.len(),
        boundary_particles: simulation.boundary.len(),
    })
}

/// Runs the motion of `case` from an already settled simulation and analyses it. Gives exactly
/// what `run_case` gives.
pub fn run_settled(
    simulation: Simulation,
    case: &Case,
    observer: &mut dyn Observer,
) -> Result<RunResult, RunError> {
    let end = case.motion.periods * case.period();
    let motion = run_motion(simulation, case, observer)?;
    let (times, references, moments) = (&motion.times, &motion.references, &motion.moments);
    let window = whole_period_window(
        0.0,
        *times.last().unwrap_or(&0.0),
        case.motion.omega,
        case.motion.transient_periods,
    )?;
    let omega = case.motion.omega;
    let response = match response(times, references, moments, omega, window) {
        Ok(response) => response,
        // No motion at ω to lag behind (e.g. a tabulated motion only): the moment's first
        // harmonic stands, the phase is not a number (the summary leaves it out).
        Err(AnalysisError::NoReference { .. }) => Response {
            moment: first_harmonic(times, moments, omega, window)?,
            angle: first_harmonic(times, references, omega, window)?,
            phase_lag: Real::NAN,
            window,
        },
        Err(error) => return Err(error.into()),
    };
    // The single periods are analysed as the window was. Should one still fail (a reference
    // that moves in only part of the window), the spread is not measured: the run's result
    // stands without it. A lag-less response has no lag to spread.
    let spread = if response.phase_lag.is_finite() {
        period_spread(times, references, moments, omega, window)
            .ok()
            .flatten()
    } else {
        None
    };
    Ok(RunResult {
        response,
        phase_reference: case.phase_reference(),
        width: case.tank.width,
        settling_time: case.run.settling_time,
        mean_dt: end / motion.steps.max(1) as Real,
        motion,
        spread,
    })
}
