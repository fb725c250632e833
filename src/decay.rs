//! Free decay of the first sloshing mode (`slosh decay`): the liquid settles, the tank rolls at
//! ω (the first linear sloshing frequency unless given) for a few periods, the roll stops
//! smoothly (`motion::Stop`) and the tank is held still while the wave dies out. The liquid's
//! moment about the roll axis then oscillates about its static value at the first mode's damped
//! frequency; its extrema give the logarithmic decrement and the damping ratio
//! (`analysis::decay_extrema`, `analysis::fit_extrema`), set next to the laminar boundary-layer and the bulk
//! artificial-viscosity estimates (`linear_theory::laminar_damping`,
//! `linear_theory::bulk_damping_ratio`).

use crate::analysis::{
    decay_extrema, fit_extrema, moving_average, AnalysisError, Extrema, FreeDecay,
};
use crate::case::{Case, CaseError};
use crate::linear_theory::{
    bulk_damping_ratio, laminar_damping, viscous_long_wave, LaminarDamping, ViscousLongWave,
};
use crate::motion::{Stop, TankMotion};
use crate::run::{run_prescribed, settle, Observer, RunError};
use crate::solver::Simulation;
use crate::Real;
use serde::Serialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Kinematic viscosity of water near 20 °C (m²/s), the laminar estimate's default.
pub const WATER_KINEMATIC_VISCOSITY: Real = 1.0e-6;

/// The CSV keeps about this many samples per period of the forcing (every step when fewer).
const CSV_SAMPLES_PER_PERIOD: Real = 400.0;

/// Half cycles of the smoothed moment count only once it passes this fraction of its largest
/// |value| (the hysteresis of `analysis::decay_extrema`): below it the drift of the moment's
/// level (0.4-0.8% of the first extremum in the paper's case at dp = 5 mm) is no longer small
/// against the mode.
const FLOOR_FRACTION: Real = 0.02;

/// Moving averages over a quarter period applied in turn: their gain on the mode is
/// (sin(π/4)/(π/4))³ = 0.73, at 4ω zero, and above it falls like (ω/ω')³.
const SMOOTHING_PASSES: usize = 3;

/// The extrema are the mode's while successive ones are half a period apart within this
/// fraction (a damped frequency 25% off ω_1 would no longer be the first mode's).
const REGULARITY: Real = 0.25;

/// What `slosh decay` runs; `None` takes the case's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayOptions {
    /// Roll frequency ω of the forced part (rad/s); the case's first linear sloshing frequency
    /// when `None`.
    pub omega: Option<Real>,
    /// Roll amplitude θa (degrees); the case's when `None`.
    pub amplitude_deg: Option<Real>,
    /// Periods of forced roll from the start, the case's ramp included.
    pub forced_periods: Real,
    /// Periods of 2π/ω with the tank held still after the stop.
    pub free_periods: Real,
    /// Leading extrema of the smoothed moment left out of the fit (higher modes die out in
    /// them). The smoothing already starts 3/8 of a period into the free part, so 1 leaves out
    /// the first half cycle and a half.
    pub skip_extrema: usize,
    /// Kinematic viscosity ν of the liquid for the laminar estimate (m²/s).
    pub kinematic_viscosity: Real,
}

impl Default for DecayOptions {
    fn default() -> Self {
        Self {
            omega: None,
            amplitude_deg: None,
            forced_periods: 4.0,
            free_periods: 15.0,
            skip_extrema: 1,
            kinematic_viscosity: WATER_KINEMATIC_VISCOSITY,
        }
    }
}

/// Why a decay could not be run.
#[derive(Debug, thiserror::Error)]
pub enum DecayError {
    /// An option is out of range.
    #[error("{flag} {value}: {allowed}")]
    Setting {
        /// The command-line flag.
        flag: &'static str,
        /// Its value.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The case cannot be rolled as asked.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The case has a motion the stop would not end.
    #[error("{0}")]
    Motion(&'static str),
    /// The simulation failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The free part could not be fitted. The simulated moment is kept, so that
    /// `write_unfitted` can store it for a look at what the liquid did.
    #[error("analysing the free decay: {error}")]
    Analysis {
        /// Why the fit failed.
        #[source]
        error: AnalysisError,
        /// The run's plan and its moment from the free part's start.
        run: Box<UnfittedDecay>,
    },
    /// The output folder cannot be used.
    #[error(transparent)]
    Folder(#[from] crate::folders::FolderError),
    /// A file could not be written.
    #[error("writing {path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        error: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
}

/// A decay run whose free part could not be fitted: its plan and the moment about the roll
/// axis from the free part's start, as `DecayRun` holds them.
#[derive(Debug, Clone)]
pub struct UnfittedDecay {
    /// The timing and the case as rolled.
    pub plan: DecayPlan,
    /// The sample times from the free part's start (s from the start of the motion).
    pub times: Vec<Real>,
    /// The moment per unit width about the roll axis at those times (N·m/m).
    pub moments: Vec<Real>,
}

/// The timing of a decay run, all times from the start of the motion (s).
#[derive(Debug, Clone, PartialEq)]
pub struct DecayPlan {
    /// The case as rolled: ω and θa set.
    pub case: Case,
    /// The forcing's ω (rad/s).
    pub omega: Real,
    /// The roll's smooth stop: from the end of the forced periods over half a period.
    pub stop: Stop,
    /// When the tank is still and the free part starts (s).
    pub free_start: Real,
    /// The end of the run (s).
    pub end: Real,
}

impl DecayPlan {
    /// The forced roll of the case, ending in the stop.
    pub fn motion(&self) -> TankMotion {
        TankMotion {
            stop: Some(self.stop),
            ..TankMotion::of_case(&self.case)
        }
    }
}

fn setting(flag: &'static str, value: Real, allowed: &'static str) -> DecayError {
    DecayError::Setting {
        flag,
        value: value.to_string(),
        allowed,
    }
}

/// Checks the options against the case and times the run: forced roll from t = 0 for
/// `forced_periods` (a whole number of periods ends at a zero of the angle), the stop over
/// half a period, then `free_periods` still.
pub fn plan(case: &Case, options: &DecayOptions) -> Result<DecayPlan, DecayError> {
    let omega = options
        .omega
        .unwrap_or_else(|| case.first_sloshing_frequency());
    if !(omega.is_finite() && omega > 0.0) {
        return Err(setting(
            "--omega",
            omega,
            "must be a positive number of rad/s",
        ));
    }
    if let Some(a) = options.amplitude_deg {
        if !(a.is_finite() && a > 0.0 && a < 90.0) {
            return Err(setting(
                "--amplitude",
                a,
                "must be a roll amplitude in degrees, above 0 and below 90",
            ));
        }
    }
    if !(options.forced_periods.is_finite() && options.forced_periods >= 1.0) {
        return Err(setting(
            "--forced-periods",
            options.forced_periods,
            "must be at least 1 period of forced roll",
        ));
    }
    if !(options.free_periods.is_finite() && options.free_periods >= 2.0) {
        return Err(setting(
            "--free-periods",
            options.free_periods,
            "must be at least 2 periods: the fit needs whole cycles after the left-out extrema",
        ));
    }
    let nu = options.kinematic_viscosity;
    if !(nu.is_finite() && nu > 0.0) {
        return Err(setting(
            "--viscosity",
            nu,
            "must be a positive kinematic viscosity in m²/s (water: 1e-6)",
        ));
    }
    if case.motion_table.is_some() {
        return Err(DecayError::Motion(
            "the case has a motion table (motion.table), which the stop does not end: a free decay needs a case whose motion is harmonic only",
        ));
    }
    let mut case = case.with_omega(omega);
    if let Some(a) = options.amplitude_deg {
        case.motion.roll_amplitude_deg = a;
    }
    let period = 2.0 * PI / omega;
    let forced = options.forced_periods;
    case.motion.ramp_periods = case.motion.ramp_periods.min(forced);
    let total = forced + 0.5 + options.free_periods;
    case.motion.periods = total;
    case.motion.transient_periods = (total - 1.0).max(0.0);
    case.validate()?;
    let stop = Stop {
        start: forced * period,
        duration: 0.5 * period,
    };
    Ok(DecayPlan {
        free_start: stop.start + stop.duration,
        end: total * period,
        case,
        omega,
        stop,
    })
}

/// A finished decay run.
#[derive(Debug, Clone)]
pub struct DecayRun {
    /// What ran.
    pub plan: DecayPlan,
    /// Times of the free part (s, from the start of the motion).
    pub times: Vec<Real>,
    /// The moment per unit width about the roll axis at those times (N·m/m).
    pub moments: Vec<Real>,
    /// The fit of the free part (times from the free part's start, the moment less its level).
    pub fit: FreeFit,
    /// The summary written to decay.toml.
    pub summary: DecaySummary,
}

/// The laminar and artificial-viscosity estimates of the first mode's damping ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampingEstimates {
    /// ν of the liquid (m²/s).
    pub kinematic_viscosity_m2_per_s: Real,
    /// The laminar Stokes layers' ζ on the bottom.
    pub laminar_bottom: Real,
    /// … on the two side walls.
    pub laminar_side_walls: Real,
    /// Their sum.
    pub laminar: Real,
    /// The artificial viscosity as a kinematic viscosity, α h c_s / 8 (Monaghan 2005, 2D).
    pub artificial_viscosity_m2_per_s: Real,
    /// The bulk ζ = 2 ν_art k²/ω of that viscosity.
    pub bulk_artificial: Real,
    /// The bulk ζ of half that viscosity, α h c_s / 16: the Π term acts on approaching pairs
    /// only (tests/wall_slip.rs measures this half).
    pub bulk_artificial_approaching_only: Real,
    /// ζ of a no-slip bottom's layer of the artificial viscosity α h c_s / 8, of any thickness
    /// against the depth (`linear_theory::viscous_long_wave`): what the artificial viscosity
    /// would damp if the bottom held the liquid (`sph.wall_slip = "no-slip"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_slip_bottom_artificial: Option<Real>,
    /// The damped over the inviscid ω_1 with that layer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_slip_bottom_artificial_frequency_ratio: Option<Real>,
    /// ζ of the same layer with half that viscosity, α h c_s / 16.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_slip_bottom_artificial_approaching_only: Option<Real>,
    /// The damped over the inviscid ω_1 with that layer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_slip_bottom_artificial_approaching_only_frequency_ratio: Option<Real>,
}

impl DampingEstimates {
    /// The estimates for the case's tank at ω_1 with ν.
    pub fn of_case(case: &Case, kinematic_viscosity: Real) -> Self {
        let (b, h) = (case.tank.breadth, case.liquid.depth);
        let LaminarDamping { bottom, side_walls } = laminar_damping(b, h, kinematic_viscosity);
        let artificial =
            case.sph.viscosity_alpha * case.smoothing_length() * case.sph.sound_speed / 8.0;
        let layer = viscous_long_wave(b, h, artificial);
        let half_layer = viscous_long_wave(b, h, 0.5 * artificial);
        let zeta = |wave: Option<ViscousLongWave>| wave.map(|w| w.damping_ratio);
        let ratio = |wave: Option<ViscousLongWave>| wave.map(|w| w.frequency_ratio);
        Self {
            kinematic_viscosity_m2_per_s: kinematic_viscosity,
            laminar_bottom: bottom,
            laminar_side_walls: side_walls,
            laminar: bottom + side_walls,
            artificial_viscosity_m2_per_s: artificial,
            bulk_artificial: bulk_damping_ratio(b, h, artificial),
            bulk_artificial_approaching_only: bulk_damping_ratio(b, h, 0.5 * artificial),
            no_slip_bottom_artificial: zeta(layer),
            no_slip_bottom_artificial_frequency_ratio: ratio(layer),
            no_slip_bottom_artificial_approaching_only: zeta(half_layer),
            no_slip_bottom_artificial_approaching_only_frequency_ratio: ratio(half_layer),
        }
    }
}

/// decay.toml.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecaySummary {
    /// The slosh version that ran.
    pub slosh_version: String,
    /// The wall model (`sph.walls`).
    pub walls: String,
    /// dp (m).
    pub particle_spacing_m: Real,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// The forcing's ω (rad/s).
    pub omega_forced_rad_per_s: Real,
    /// The case's first linear sloshing frequency ω_1 (rad/s).
    pub omega_1_linear_rad_per_s: Real,
    /// θa of the forced part (degrees).
    pub roll_amplitude_deg: Real,
    /// The stop's start and the free part's start and end (s from the start of the motion).
    pub stop_start_s: Real,
    /// When the tank is still.
    pub free_start_s: Real,
    /// The run's end.
    pub end_s: Real,
    /// The settled liquid's moment before the roll (N·m/m).
    pub settled_moment_nm_per_m: Real,
    /// The level the free part oscillates about, its mean over the last period (N·m/m).
    pub level_nm_per_m: Real,
    /// The moving average's width (s).
    pub smoothing_s: Real,
    /// The hysteresis below which half cycles are not counted (N·m/m).
    pub floor_nm_per_m: Real,
    /// Damped frequency ω_d (rad/s).
    pub damped_frequency_rad_per_s: Real,
    /// ω_d / ω_1.
    pub damped_over_linear: Real,
    /// Logarithmic decrement δ per cycle.
    pub log_decrement: Real,
    /// Damping ratio ζ = δ/√(4π² + δ²).
    pub damping_ratio: Real,
    /// ζω_n (1/s).
    pub decay_rate_per_s: Real,
    /// The fitted envelope at the free part's start, on the raw moment's scale (N·m/m).
    pub envelope_at_free_start_nm_per_m: Real,
    /// Extrema found (maxima and minima).
    pub extrema: usize,
    /// Extrema fitted (after the left-out ones, before the noise floor).
    pub extrema_fitted: usize,
    /// Extrema left out at the start.
    pub extrema_skipped: usize,
    /// The extrema's times from the free part's start (s).
    pub extremum_times_s: Vec<Real>,
    /// The smoothed moment less the level there (N·m/m; the raw mode's extrema times
    /// `FreeFit::gain`, about 0.73).
    pub extremum_moments_nm_per_m: Vec<Real>,
    /// The estimates next to ζ.
    pub estimates: DampingEstimates,
    /// SPH steps of the motion.
    pub steps: u64,
    /// Wall time (s).
    pub wall_seconds: Real,
}

/// The mean of `values(times)` over the last `span` seconds (trapezoids), or over all of it
/// when shorter.
fn trailing_mean(times: &[Real], values: &[Real], span: Real) -> Real {
    let end = times.last().copied().unwrap_or(0.0);
    let first = times
        .partition_point(|t| *t < end - span)
        .min(times.len().saturating_sub(2));
    let (mut sum, mut duration) = (0.0, 0.0);
    for k in first + 1..times.len() {
        let dt = times[k] - times[k - 1];
        sum += 0.5 * dt * (values[k] + values[k - 1]);
        duration += dt;
    }
    if duration > 0.0 {
        sum / duration
    } else {
        values.last().copied().unwrap_or(0.0)
    }
}

/// How the free part is fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeFit {
    /// The fit (times from the free part's start).
    pub decay: FreeDecay,
    /// The level the moment oscillates about (N·m/m): its mean over the last period.
    pub level: Real,
    /// Each moving average's width (s).
    pub smoothing: Real,
    /// The hysteresis of the sign changes (N·m/m), below which half cycles are not counted.
    pub floor: Real,
    /// The smoothed oscillation about the level: times from the free part's start, values.
    pub smoothed: (Vec<Real>, Vec<Real>),
}

impl FreeFit {
    /// The moving averages' gain on the mode, (sin(ω_d w/2)/(ω_d w/2))^passes (its decay over
    /// the window, ζ-small, left out): the smoothed moment's extrema are the raw mode's times
    /// this.
    pub fn gain(&self) -> Real {
        let half = 0.5 * self.decay.damped_frequency * self.smoothing;
        (half.sin() / half).powi(SMOOTHING_PASSES as i32)
    }

    /// The fitted envelope A0 e^{−ζω_n t} on the raw moment's scale (N·m/m), t from the free
    /// part's start.
    pub fn envelope(&self, t: Real) -> Real {
        self.decay.envelope(t) / self.gain()
    }
}

/// Fits the free part of `period` (s): the moment less its level (its mean over the last
/// period, where the wave has died down or averages out: a decaying sinusoid's mean over a
/// period is ζ-small), smoothed by `SMOOTHING_PASSES` moving averages over a quarter period
/// each (`analysis::moving_average`: they keep the mode's frequency and decay rate and cut the
/// moment's noise of impacts and sound waves, which with the dummy walls is larger than the
/// mode), against the time since the free part's start. A half cycle counts once the smoothed
/// moment passes `FLOOR_FRACTION` of its largest |value| and a quarter period after the last
/// sign change (`analysis::decay_extrema`); the extrema are the mode's while their spacing stays
/// within `REGULARITY` of half the period, and the fit (`analysis::fit_extrema`) stops at the
/// first that is not: past it the mode has drowned in the noise. The first `skip` are left out.
pub fn analyse_free_part(
    times: &[Real],
    moments: &[Real],
    free_start: Real,
    period: Real,
    skip: usize,
) -> Result<FreeFit, AnalysisError> {
    let level = trailing_mean(times, moments, period);
    let mut t: Vec<Real> = times.iter().map(|t| t - free_start).collect();
    let mut y: Vec<Real> = moments.iter().map(|m| m - level).collect();
    let smoothing = 0.25 * period;
    for _ in 0..SMOOTHING_PASSES {
        (t, y) = moving_average(&t, &y, smoothing);
    }
    let largest = y.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    let floor = FLOOR_FRACTION * largest;
    let (mut peak_times, mut peak_values) =
        decay_extrema(&t, &y, Extrema::Both, floor, 0.25 * period);
    let regular = peak_times
        .windows(2)
        .position(|w| ((w[1] - w[0]) / (0.5 * period) - 1.0).abs() > REGULARITY)
        .map_or(peak_times.len(), |k| k + 1);
    peak_times.truncate(regular);
    peak_values.truncate(regular);
    let decay = fit_extrema(peak_times, peak_values, Extrema::Both, skip)?;
    Ok(FreeFit {
        decay,
        level,
        smoothing,
        floor,
        smoothed: (t, y),
    })
}

/// Runs the decay of `case` (settling, forced roll, stop, free part) and fits it.
pub fn run_decay(
    case: &Case,
    options: &DecayOptions,
    observer: &mut dyn Observer,
) -> Result<DecayRun, DecayError> {
    let clock = std::time::Instant::now();
    let plan = plan(case, options)?;
    let mut simulation = Simulation::new(&plan.case);
    settle(&mut simulation, plan.end, observer).map_err(RunError::from)?;
    let (_, settled) = simulation.current_loads();
    let fluid_particles = simulation.fluid.len();
    let motion = run_prescribed(
        simulation,
        plan.motion(),
        plan.end,
        plan.case.phase_reference(),
        observer,
    )?;
    let first = motion.times.partition_point(|t| *t < plan.free_start);
    let times = motion.times[first..].to_vec();
    let moments = motion.moments[first..].to_vec();
    let free = match analyse_free_part(
        &times,
        &moments,
        plan.free_start,
        2.0 * PI / plan.omega,
        options.skip_extrema,
    ) {
        Ok(free) => free,
        Err(error) => {
            let run = Box::new(UnfittedDecay {
                plan,
                times,
                moments,
            });
            return Err(DecayError::Analysis { error, run });
        }
    };
    let fit = &free.decay;
    let estimates = DampingEstimates::of_case(&plan.case, options.kinematic_viscosity);
    let omega_1 = plan.case.first_sloshing_frequency();
    let summary = DecaySummary {
        slosh_version: env!("CARGO_PKG_VERSION").to_string(),
        walls: plan.case.sph.walls.name().to_string(),
        particle_spacing_m: plan.case.sph.particle_spacing,
        fluid_particles,
        omega_forced_rad_per_s: plan.omega,
        omega_1_linear_rad_per_s: omega_1,
        roll_amplitude_deg: plan.case.motion.roll_amplitude_deg,
        stop_start_s: plan.stop.start,
        free_start_s: plan.free_start,
        end_s: plan.end,
        settled_moment_nm_per_m: settled.moment,
        level_nm_per_m: free.level,
        smoothing_s: free.smoothing,
        floor_nm_per_m: free.floor,
        damped_frequency_rad_per_s: fit.damped_frequency,
        damped_over_linear: fit.damped_frequency / omega_1,
        log_decrement: fit.log_decrement,
        damping_ratio: fit.damping_ratio,
        decay_rate_per_s: fit.decay_rate,
        envelope_at_free_start_nm_per_m: free.envelope(0.0),
        extrema: fit.peak_times.len(),
        extrema_fitted: fit.peak_times.len() - fit.skipped,
        extrema_skipped: fit.skipped,
        extremum_times_s: fit.peak_times.clone(),
        extremum_moments_nm_per_m: fit.peak_values.clone(),
        estimates,
        steps: motion.steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
    };
    Ok(DecayRun {
        plan,
        times,
        moments,
        fit: free,
        summary,
    })
}

/// Header of decay.csv; units in the names.
pub const DECAY_HEADER: &str = "t_s,t_free_s,moment_Nm_per_m";

/// What `write_decay` wrote.
#[derive(Debug, Clone)]
pub struct DecayOutputs {
    /// decay.csv.
    pub csv: PathBuf,
    /// decay.toml.
    pub summary: PathBuf,
    /// The figure (PNG and SVG).
    pub figures: Vec<PathBuf>,
}

/// Writes decay.csv (the free part, about `CSV_SAMPLES_PER_PERIOD` samples per period),
/// decay.toml, the case (case.toml) and figures/decay (the moment less its level against the
/// time since the tank stopped, smoothed and raw, with the fitted envelope ±A0 e^{−ζω_n t} over
/// the fitted extrema) into `out`, locked while written, each file through its partial name.
pub fn write_decay(out: &Path, run: &DecayRun) -> Result<DecayOutputs, DecayError> {
    let _lock = crate::folders::FolderLock::acquire(out)?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(io_error(&figures))?;
    let write = |name: &str, text: String| -> Result<PathBuf, DecayError> {
        let path = out.join(name);
        crate::io::write_atomically(&path, text.as_bytes()).map_err(io_error(&path))?;
        Ok(path)
    };
    let (times, moments) = (&run.times, &run.moments);
    let free_start = run.plan.free_start;
    let csv = write_case_and_series(out, &run.plan, times, moments)?;
    let toml = toml::to_string(&run.summary).expect("a summary serialises");
    let summary = write(
        "decay.toml",
        format!("# slosh {} free decay\n{toml}", run.summary.slosh_version),
    )?;
    let relative: Vec<Real> = times.iter().map(|t| t - free_start).collect();
    let oscillation: Vec<Real> = moments.iter().map(|m| m - run.fit.level).collect();
    let (smooth_t, smooth_y) = &run.fit.smoothed;
    // The envelope over the fitted extrema only: extrapolated before them it would dwarf the
    // moment when the decay is fast.
    let decay = &run.fit.decay;
    let fitted = (decay.peak_times.get(decay.skipped).copied())
        .zip(decay.peak_times.last().copied())
        .unwrap_or((0.0, 0.0));
    let envelope = |sign: Real| -> Vec<(Real, Real)> {
        crate::report::thinned(smooth_t, smooth_t, 1.0)
            .into_iter()
            .filter(|(t, _)| (fitted.0..=fitted.1).contains(t))
            .map(|(t, _)| (t, sign * run.fit.envelope(t)))
            .collect()
    };
    let s = &run.summary;
    let figures = crate::report::draw_curves(
        &figures.join("decay"),
        &format!(
            "Free decay, {} walls, dp = {} mm: ω_d = {:.4} rad/s, ζ = {:.4}",
            s.walls,
            1e3 * s.particle_spacing_m,
            s.damped_frequency_rad_per_s,
            s.damping_ratio
        ),
        ("t since the tank stopped (s)", "moment − level (N·m/m)"),
        &[
            (
                "moment".to_string(),
                crate::report::thinned(&relative, &oscillation, 1.0),
            ),
            (
                "smoothed".to_string(),
                crate::report::thinned(smooth_t, smooth_y, 1.0),
            ),
            ("+A0 e^(−ζωt)".to_string(), envelope(1.0)),
            ("−A0 e^(−ζωt)".to_string(), envelope(-1.0)),
        ],
        &[],
    )?;
    Ok(DecayOutputs {
        csv,
        summary,
        figures,
    })
}

/// decay.csv's text: the free part's moment, about `CSV_SAMPLES_PER_PERIOD` samples per period
/// of the forcing (every sample when fewer), the last sample always.
fn series_csv(plan: &DecayPlan, times: &[Real], moments: &[Real]) -> String {
    let free_start = plan.free_start;
    let duration = times.last().copied().unwrap_or(free_start) - free_start;
    let wanted = duration * plan.omega / (2.0 * PI) * CSV_SAMPLES_PER_PERIOD;
    let stride = ((times.len() as Real / wanted.max(1.0)).floor() as usize).max(1);
    let mut text = String::from(DECAY_HEADER);
    text.push('\n');
    let n = times.len();
    for k in (0..n).filter(|k| k % stride == 0 || k + 1 == n) {
        text.push_str(&format!(
            "{:.6},{:.6},{:.6e}\n",
            times[k],
            times[k] - free_start,
            moments[k]
        ));
    }
    text
}

/// Writes what a decay without a fit leaves to look at: the case (case.toml) and decay.csv, as
/// `write_decay` does, into `out`. An earlier run's decay.toml and figures/decay there are
/// removed, so that the folder holds no fit of another run. Returns decay.csv's path.
pub fn write_unfitted(out: &Path, run: &UnfittedDecay) -> Result<PathBuf, DecayError> {
    let _lock = crate::folders::FolderLock::acquire(out)?;
    let figures = out.join("figures");
    for stale in [
        out.join("decay.toml"),
        figures.join("decay.png"),
        figures.join("decay.svg"),
    ] {
        match std::fs::remove_file(&stale) {
            Err(error) if error.kind() != std::io::ErrorKind::NotFound => {
                return Err(io_error(&stale)(error))
            }
            _ => {}
        }
    }
    write_case_and_series(out, &run.plan, &run.times, &run.moments)
}

/// What every decay run leaves in `out`, fitted or not: the case (case.toml) and decay.csv.
/// Returns decay.csv's path.
fn write_case_and_series(
    out: &Path,
    plan: &DecayPlan,
    times: &[Real],
    moments: &[Real],
) -> Result<PathBuf, DecayError> {
    crate::folders::write_case_files(out, &plan.case)?;
    let path = out.join("decay.csv");
    let text = series_csv(plan, times, moments);
    crate::io::write_atomically(&path, text.as_bytes()).map_err(io_error(&path))?;
    Ok(path)
}

/// The error of an I/O failure on `path`.
fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> DecayError {
    let path = path.display().to_string();
    move |error| DecayError::Io { path, error }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_options_are_refused_naming_the_flag_and_value() {
        let case = Case::paper();
        let cases = [
            (
                DecayOptions {
                    free_periods: -1.0,
                    ..DecayOptions::default()
                },
                "--free-periods -1",
            ),
            (
                DecayOptions {
                    forced_periods: Real::NAN,
                    ..DecayOptions::default()
                },
                "--forced-periods NaN",
            ),
            (
                DecayOptions {
                    omega: Some(0.0),
                    ..DecayOptions::default()
                },
                "--omega 0",
            ),
            (
                DecayOptions {
                    amplitude_deg: Some(Real::INFINITY),
                    ..DecayOptions::default()
                },
                "--amplitude inf",
            ),
            (
                DecayOptions {
                    kinematic_viscosity: -1e-6,
                    ..DecayOptions::default()
                },
                "--viscosity -0.000001",
            ),
        ];
        for (options, start) in cases {
            let message = plan(&case, &options).unwrap_err().to_string();
            assert!(message.starts_with(start), "{message}");
        }
    }

    #[test]
    fn the_plan_rolls_at_omega_1_stops_at_a_whole_period_and_holds_still() {
        let case = Case::paper();
        let p = plan(&case, &DecayOptions::default()).unwrap();
        let omega_1 = case.first_sloshing_frequency();
        let period = 2.0 * PI / omega_1;
        assert_eq!(p.omega, omega_1);
        // 4 forced periods, half a period of stop, 15 still: exact multiples up to rounding.
        assert!((p.stop.start - 4.0 * period).abs() < 1e-12);
        assert!((p.free_start - 4.5 * period).abs() < 1e-12);
        assert!((p.end - 19.5 * period).abs() < 1e-12);
        let motion = p.motion();
        // The case's 6° until the stop, then still.
        let peak = motion.pose(3.25 * period).angle;
        assert!((peak - 6.0_f64.to_radians()).abs() < 1e-12, "{peak}");
        let still = motion.pose(p.free_start + 0.1);
        assert_eq!((still.angle, still.angular_velocity), (0.0, 0.0));
        assert_eq!(motion.acceleration(p.free_start + 0.1).1, 0.0);
    }

    #[test]
    fn a_synthetic_free_part_about_an_offset_level_gives_its_damping_back() {
        let (zeta, omega_n): (Real, Real) = (0.03, 2.65);
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let period = 2.0 * PI / omega_n;
        let start = 10.0;
        let times: Vec<Real> = (0..200_000).map(|k| start + k as Real * 2e-4).collect();
        // Decaying mode about a level of 0.3, plus a 40 rad/s ripple of 30% of the mode.
        let moments: Vec<Real> = times
            .iter()
            .map(|t| {
                let s = t - start;
                0.3 + 5.0 * (-zeta * omega_n * s).exp() * (omega_d * s).cos()
                    + 1.5 * (40.0 * s).sin()
            })
            .collect();
        let fit = analyse_free_part(&times, &moments, start, period, 1).unwrap();
        // The filters keep e^{(−σ+iω)t} exactly; they pass |sin x/x|³ < 1e-3 of the ripple
        // (x = 40 w/2 ≈ 11.9) and the level is off by ζ-small: 2% on ζ, 0.5% on ω_d.
        assert!((fit.level - 0.3).abs() < 0.05, "{}", fit.level);
        assert!(
            (fit.decay.damping_ratio / zeta - 1.0).abs() < 0.02,
            "{:?}",
            fit.decay
        );
        assert!((fit.decay.damped_frequency / omega_d - 1.0).abs() < 0.005);
    }
}
