//! One forced-roll run of a case: settling, the motion, and the first-harmonic analysis of the
//! moment, with an observer that receives every step (for output files and progress).

use crate::analysis::{
    first_harmonic, period_spread, response, whole_period_window, AnalysisError, PeriodSpread,
    Response,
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
        self.spread
            .and_then(|s| s.unsteady_warning(self.response.moment.amplitude))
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
    run_settled(settled(case, observer)?, case, observer)
}

/// A new simulation of `case`, settled (the progress reported against the case's own end).
fn settled(case: &Case, observer: &mut dyn Observer) -> Result<Simulation, RunError> {
    let mut simulation = Simulation::new(case);
    settle(
        &mut simulation,
        case.motion.periods * case.period(),
        observer,
    )?;
    Ok(simulation)
}

/// `case` as long as the longest run `until_steady` may make of it (its periods times the
/// factor): what the memory check must allow for.
pub fn longest_run(case: &Case, until_steady: Option<Real>) -> Case {
    let mut longest = case.clone();
    longest.motion.periods *= until_steady.unwrap_or(1.0);
    longest
}

/// `run_case`, run further while its window drifts (`run_settled_until_steady`), up to `factor`
/// times the case's periods in all (`slosh run --until-steady`). Returns the result and the
/// transient periods it ended with.
pub fn run_case_until_steady(
    case: &Case,
    factor: Real,
    observer: &mut dyn Observer,
) -> Result<(RunResult, Real), RunError> {
    let simulation = settled(case, observer)?;
    run_settled_until_steady(simulation, case, factor * case.motion.periods, observer)
}

/// What an unsettled window's warning adds when `--until-steady factor` had run it on to
/// `periods` periods in all: it stopped there because the next extension would pass the cap.
pub fn until_steady_cap_note(factor: Real, periods: Real) -> String {
    format!("; it was run on to {periods} periods, as far as --until-steady {factor} allows")
}

/// Refuses an until-steady factor outside [1, 100] (the most periods a run may take, as a
/// multiple of `of_what`), naming it `name` as given.
pub fn check_until_steady(factor: Real, name: &str, of_what: &str) -> Result<(), String> {
    if factor.is_finite() && (1.0..=100.0).contains(&factor) {
        Ok(())
    } else {
        Err(format!(
            "{name} must be a factor in [1, 100] on {of_what}, got {factor}"
        ))
    }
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
    simulation: Simulation,
    motion: crate::motion::TankMotion,
    end: Real,
    reference: crate::motion::Dof,
    observer: &mut dyn Observer,
) -> Result<Motion, RunError> {
    let mut recording = Recording::start(simulation, motion, reference);
    recording.advance(end, observer)?;
    recording.finish(observer)
}

/// A motion phase under way: the simulation and every step's sample so far, so that it can be
/// run further once its samples have been looked at (`run_settled_until_steady`).
struct Recording {
    simulation: Simulation,
    reference: crate::motion::Dof,
    times: Vec<Real>,
    references: Vec<Real>,
    moments: Vec<Real>,
    face_contacts: u64,
    settling_steps: u64,
    settling_rebuilds: u64,
    settling_residual_speed: Real,
}

impl Recording {
    /// Sets the motion of a settled simulation; nothing is run yet.
    fn start(
        mut simulation: Simulation,
        motion: crate::motion::TankMotion,
        reference: crate::motion::Dof,
    ) -> Self {
        simulation.set_motion(motion);
        let (settling_rebuilds, _) = simulation.neighbor_statistics();
        Self {
            settling_steps: simulation.steps(),
            settling_rebuilds,
            settling_residual_speed: max_speed(&simulation),
            simulation,
            reference,
            times: Vec::new(),
            references: Vec::new(),
            moments: Vec::new(),
            face_contacts: 0,
        }
    }

    /// Steps until t = `end` (s), the last step shortened to land on it.
    fn advance(&mut self, end: Real, observer: &mut dyn Observer) -> Result<(), RunError> {
        let start = self.simulation.settling_start();
        loop {
            let remaining = end - self.simulation.time();
            if remaining <= 1e-12 * end {
                return Ok(());
            }
            let report = self.simulation.step(remaining)?;
            let sample = Sample {
                time: report.time,
                pose: report.pose,
                loads: report.loads,
                axis: self.simulation.motion().roll_axis(&report.pose),
                dt: report.dt,
            };
            self.push(&sample);
            self.face_contacts += u64::from(sample.loads.face_contacts);
            observer.step(&sample, &self.simulation)?;
            observer.progress(self.simulation.time(), start, end);
        }
    }

    fn push(&mut self, sample: &Sample) {
        self.times.push(sample.time);
        self.references.push(sample.reference(self.reference));
        self.moments.push(sample.loads.moment);
    }

    /// The sample of the current state, which closes the last period.
    fn closing_sample(&mut self) -> Sample {
        let (pose, loads) = self.simulation.current_loads();
        Sample {
            time: self.simulation.time(),
            pose,
            loads,
            axis: self.simulation.motion().roll_axis(&pose),
            dt: 0.0,
        }
    }

    /// `look` at the samples so far, closed by the current state's, which is then taken off
    /// again (the next step records that state itself).
    fn look<R>(&mut self, look: impl FnOnce(&[Real], &[Real], &[Real]) -> R) -> R {
        let closing = self.closing_sample();
        self.push(&closing);
        let seen = look(&self.times, &self.references, &self.moments);
        self.times.pop();
        self.references.pop();
        self.moments.pop();
        seen
    }

    /// Closes the last period with the current state and hands over the samples.
    fn finish(mut self, observer: &mut dyn Observer) -> Result<Motion, RunError> {
        let last = self.closing_sample();
        self.push(&last);
        observer.step(&last, &self.simulation)?;
        let simulation = &self.simulation;
        let (rebuilds, neighbor_pairs) = simulation.neighbor_statistics();
        Ok(Motion {
            list_rebuilds: rebuilds - self.settling_rebuilds,
            neighbor_pairs,
            face_contact_particle_steps: self.face_contacts,
            steps: simulation.steps() - self.settling_steps,
            settling_steps: self.settling_steps,
            settling_residual_speed: self.settling_residual_speed,
            fluid_particles: simulation.fluid.len(),
            boundary_particles: simulation.boundary.len(),
            times: self.times,
            references: self.references,
            moments: self.moments,
        })
    }
}

/// Runs the motion of `case` from an already settled simulation and analyses it. Gives exactly
/// what `run_case` gives.
pub fn run_settled(
    simulation: Simulation,
    case: &Case,
    observer: &mut dyn Observer,
) -> Result<RunResult, RunError> {
    let motion = run_motion(simulation, case, observer)?;
    let end = case.motion.periods * case.period();
    analysed(motion, case, case.motion.transient_periods, end)
}

/// `run_settled`, run further while the response is not steady: while the analysed window's
/// halves differ beyond `analysis::unsteady_warning`'s bounds, the transient grows by half the
/// analysed periods (rounded up) and the run goes on by as much, the analysed count kept,
/// until it is steady or `max_periods` in all would be passed. Returns the result and the
/// transient periods it ended with. A window of one period has no halves: it is not extended.
pub fn run_settled_until_steady(
    simulation: Simulation,
    case: &Case,
    max_periods: Real,
    observer: &mut dyn Observer,
) -> Result<(RunResult, Real), RunError> {
    let (omega, period) = (case.motion.omega, case.period());
    let analysed_periods = case.motion.periods - case.motion.transient_periods;
    let extension = (analysed_periods / 2.0).ceil().max(1.0);
    let mut transient = case.motion.transient_periods;
    let mut recording = Recording::start(
        simulation,
        crate::motion::TankMotion::of_case(case),
        case.phase_reference(),
    );
    let mut total = case.motion.periods;
    let mut end;
    loop {
        end = total * period;
        recording.advance(end, observer)?;
        let unsteady = recording.look(|times, references, moments| {
            let (response, spread) = window_response(times, references, moments, omega, transient)?;
            Ok::<_, RunError>(
                spread.is_some_and(|s| s.unsteady_warning(response.moment.amplitude).is_some()),
            )
        })?;
        if !unsteady || total + extension > max_periods + 1e-9 {
            break;
        }
        transient += extension;
        total += extension;
    }
    let motion = recording.finish(observer)?;
    Ok((analysed(motion, case, transient, end)?, transient))
}

/// The first harmonic over the whole periods after `transient_periods`, and the single
/// periods' spread.
fn window_response(
    times: &[Real],
    references: &[Real],
    moments: &[Real],
    omega: Real,
    transient_periods: Real,
) -> Result<(Response, Option<PeriodSpread>), RunError> {
    let window = whole_period_window(0.0, *times.last().unwrap_or(&0.0), omega, transient_periods)?;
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
    Ok((response, spread))
}

/// The run's result from its motion's samples up to t = `end` (s), analysed after
/// `transient_periods`.
fn analysed(
    motion: Motion,
    case: &Case,
    transient_periods: Real,
    end: Real,
) -> Result<RunResult, RunError> {
    let (response, spread) = window_response(
        &motion.times,
        &motion.references,
        &motion.moments,
        case.motion.omega,
        transient_periods,
    )?;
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
