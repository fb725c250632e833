//! The ship's roll in the time domain, coupled to the SPH liquid (issue 13, `slosh ship
//! --coupled`): the roll angle is no longer prescribed, each SPH step advances the ship's roll
//! equation (module `ship`) with the liquid's moment of that step.
//!
//! **The partitioned scheme.** At the start t_n of a step the liquid's moment M_n (the loads of
//! the step's own rates, eq. 12) is held over the step, the roll equation
//! I φ̈ + B1 φ̇ + B2 φ̇|φ̇| + Kf sign φ̇ + C sin φ = M_ext(t) + M_n is integrated from (φ_n, φ̇_n)
//! over the step (classical RK4 substeps, the external moment evaluated at each), and the walls
//! follow the cubic Hermite polynomial between (φ_n, φ̇_n) and (φ_{n+1}, φ̇_{n+1})
//! (`motion::RollSegment`) while the SPH step runs. The pose at t_n is the previous step's end, so
//! the cached rates stay valid (`Simulation::continue_motion`); the wall acceleration the dummy
//! walls use at t_n is the previous segment's end value, one step behind the new segment's start
//! (the repulsive walls of the paper use no acceleration).
//!
//! **Its stability limit.** The liquid's moment holds an inertial part −I_a φ̈ (the added roll
//! inertia of the liquid). Lagged by one step, it makes I φ̈_{n+1} ≈ −I_a φ̈_n + …, whose
//! amplification −I_a/I grows without bound once I_a ≥ I: the added-mass instability of explicit
//! partitioned fluid-structure coupling (Causin, Gerbeau & Nobile, *Added-mass effect in the
//! design of partitioned algorithms for fluid-structure problems*, CMAME 194, 2005). An upper
//! bound of I_a: the impulsive flow of the liquid (zero pressure impulse on the free surface,
//! the walls' normal velocity on the walls) has the least kinetic energy of all incompressible
//! flows with those wall velocities (Kelvin's minimum-energy theorem, e.g. Lamb, *Hydrodynamics*,
//! §45; with a free surface the cross term ∫∇ϕ·w vanishes because ϕ = 0 there), and the frozen
//! liquid rotating with the tank is one of them, so I_a ≤ I_frozen = ρ w ∫ (x² + y²) dA about
//! the roll axis. `check_stability` refuses I_frozen/I ≥ 1 (at the ship's scale: × tanks λ⁵).
//! A sufficient bound, not a necessary one: the weakly compressible liquid feels only the part of
//! its added inertia an acoustic wave reaches in a step.

use super::{ShipError, ShipSection};
use crate::analysis::{response, whole_period_window, Harmonic, Window};
pub use crate::case::vessel::MomentTable;
use crate::case::Case;
use crate::motion::{RollSegment, TankMotion};
use crate::solver::Simulation;
use crate::Real;
use serde::Serialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The added-inertia ratio at which `check_stability` refuses a coupled run.
pub const ADDED_INERTIA_LIMIT: Real = 1.0;

/// RK4 substeps of the roll equation per SPH step are chosen so that each substep is at most
/// this fraction of the shortest period involved (the ship's natural one, the forcing's).
const SUBSTEP_FRACTION_OF_PERIOD: Real = 1.0 / 200.0;

/// The CSV time series keeps at least this many samples per period of the forcing (or of the
/// free roll), every SPH step when fewer.
const CSV_SAMPLES_PER_PERIOD: Real = 400.0;

/// The rotational inertia (kg·m², simulated tank) of the liquid frozen upright about the roll
/// axis: ρ w ∫ (x² + y²) dA over x in [−B/2, B/2], y in [d, d + h] (conventions' tank
/// coordinates) = ρ w B h [B²/12 + d² + d h + h²/3], the bound of the added roll inertia (module
/// doc).
pub fn frozen_liquid_inertia(case: &Case) -> Real {
    let (b, h, d, e) = (
        case.tank.breadth,
        case.liquid.depth,
        case.tank.bottom_above_axis,
        case.tank.lateral_offset,
    );
    // ∫ x² over [e − b/2, e + b/2] is b (b²/12 + e²); ∫ y² over [d, d + h] is h (d² + d h + h²/3).
    case.liquid.density
        * case.tank.width
        * b
        * h
        * (b * b / 12.0 + e * e + d * d + d * h + h * h / 3.0)
}

/// The stability margin of the partitioned scheme for a case and its ship.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stability {
    /// The frozen liquid's inertia at the ship's scale, tanks × λ⁵ × `frozen_liquid_inertia`
    /// (kg·m²; inertia is mass × length², Froude: × λ³ × λ²).
    pub liquid_inertia_kgm2: Real,
    /// The ship's I (kg·m²).
    pub ship_inertia_kgm2: Real,
    /// Their ratio, below `ADDED_INERTIA_LIMIT` for a run.
    pub ratio: Real,
}

/// The added-inertia bound against the ship's inertia (module doc), refused at or above
/// `ADDED_INERTIA_LIMIT`, the message with both numbers.
pub fn check_stability(case: &Case, ship: &ShipSection) -> Result<Stability, ShipError> {
    let scaling = ship.scaling();
    let liquid = frozen_liquid_inertia(case) * scaling.tanks as Real * scaling.tank_scale.powi(5);
    let stability = Stability {
        liquid_inertia_kgm2: liquid,
        ship_inertia_kgm2: ship.inertia,
        ratio: liquid / ship.inertia,
    };
    if stability.ratio.is_nan() || stability.ratio >= ADDED_INERTIA_LIMIT {
        return Err(ShipError::AddedMass {
            liquid,
            ship: ship.inertia,
            ratio: stability.ratio,
        });
    }
    Ok(stability)
}

/// The external heeling moment of a coupled run (N·m, ship time in s).
#[derive(Debug, Clone, PartialEq)]
pub enum ExternalMoment {
    /// None: a free decay.
    None,
    /// M s(t) sin ωt with the ramp s(t) = ½(1 − cos(π t/T_ramp)) up to T_ramp, 1 after (the
    /// motion's ramp, `motion::TankMotion`).
    Harmonic {
        /// Amplitude M (N·m).
        amplitude: Real,
        /// ω (rad/s, ship scale).
        omega: Real,
        /// T_ramp (s, ship time); 0 starts abruptly.
        ramp: Real,
    },
    /// A table of (t, M) linearly interpolated, held at its ends.
    Table(MomentTable),
}

impl ExternalMoment {
    /// The moment at ship time t (s).
    pub fn at(&self, t: Real) -> Real {
        match self {
            ExternalMoment::None => 0.0,
            ExternalMoment::Harmonic {
                amplitude,
                omega,
                ramp,
            } => {
                let s = if t <= 0.0 {
                    0.0
                } else if t >= *ramp {
                    1.0
                } else {
                    0.5 * (1.0 - (PI * t / ramp).cos())
                };
                amplitude * s * (omega * t).sin()
            }
            ExternalMoment::Table(table) => table.at(t),
        }
    }
}

/// The source of the liquid's moment a coupled run steps with: the SPH tank (`SphTank`), or no
/// liquid at all (`NoLiquid`), which drives the same coupling with a zero moment.
pub trait LiquidMoment {
    /// The liquid's moment on the ship now (N·m, ship scale) and the model time step the next
    /// `advance` will take (s, at most `max_dt`).
    fn next(&mut self, max_dt: Real) -> Result<(Real, Real), ShipError>;
    /// Advances the liquid one step with the walls on `segment` (model time); gives the step
    /// taken (s).
    fn advance(&mut self, segment: RollSegment) -> Result<Real, ShipError>;
    /// Model time now (s).
    fn time(&self) -> Real;
}

/// The SPH tank: its moment per unit width × the tank width × tanks λ⁴ (`Scaling`).
pub struct SphTank {
    simulation: Simulation,
    factor: Real,
    /// The case's `tank.lateral_offset` (m), which every roll segment carries.
    lateral_offset: Real,
}

impl SphTank {
    /// A tank of `case` settled upright (or heeled by `heel` rad) until t = 0.
    pub fn settled(case: &Case, ship: &ShipSection, heel: Real) -> Result<Self, ShipError> {
        let mut simulation = Simulation::new(case);
        let lateral_offset = case.tank.lateral_offset;
        simulation.set_motion(TankMotion {
            heel,
            lateral_offset,
            ..TankMotion::default()
        });
        crate::run::settle(&mut simulation, 0.0, &mut crate::run::Silent)?;
        Ok(Self {
            simulation,
            factor: case.tank.width * ship.scaling().moment_factor(),
            lateral_offset,
        })
    }

    /// The simulation.
    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }
}

impl LiquidMoment for SphTank {
    fn next(&mut self, max_dt: Real) -> Result<(Real, Real), ShipError> {
        let (loads, dt) = self.simulation.next_step(max_dt)?;
        Ok((loads.moment * self.factor, dt))
    }

    fn advance(&mut self, segment: RollSegment) -> Result<Real, ShipError> {
        self.simulation.continue_motion(TankMotion {
            segment: Some(segment),
            lateral_offset: self.lateral_offset,
            ..TankMotion::default()
        });
        let report = self.simulation.step(segment.end - segment.start)?;
        Ok(report.dt)
    }

    fn time(&self) -> Real {
        self.simulation.time()
    }
}

/// No liquid: a zero moment at a fixed model time step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoLiquid {
    /// The step (s, model time).
    pub step: Real,
    /// Model time now (s).
    pub time: Real,
}

impl LiquidMoment for NoLiquid {
    fn next(&mut self, max_dt: Real) -> Result<(Real, Real), ShipError> {
        Ok((0.0, self.step.min(max_dt)))
    }

    fn advance(&mut self, segment: RollSegment) -> Result<Real, ShipError> {
        let dt = segment.end - segment.start;
        self.time += dt;
        Ok(dt)
    }

    fn time(&self) -> Real {
        self.time
    }
}

impl ShipSection {
    /// The restoring moment (N·m) at roll φ (rad): Δ g GZ(φ) with a GZ curve (the righting
    /// arm's definition, e.g. Lloyd 1989, ch. on roll), else C sin φ, the moment of a constant
    /// metacentric height GM, C = Δ g GM (the initial-stability GZ = GM sin φ, ibid.).
    pub fn restoring_moment(&self, roll: Real) -> Real {
        match (&self.gz, self.displacement) {
            (Some(curve), Some(displacement)) => displacement * crate::GRAVITY * curve.arm(roll),
            _ => self.restoring * roll.sin(),
        }
    }

    /// φ̈ (rad/s²) from the roll equation (module `ship`) at roll φ, rate φ̇ and the moment on
    /// its right-hand side (N·m): (M − B1 φ̇ − B2 φ̇|φ̇| − Kf sign φ̇ − C sin φ)/I, sign 0 = 0.
    pub fn roll_acceleration(&self, roll: Real, rate: Real, moment: Real) -> Real {
        let friction = if rate == 0.0 {
            0.0
        } else {
            self.friction * rate.signum()
        };
        (moment
            - self.linear_damping * rate
            - self.quadratic_damping * rate * rate.abs()
            - friction
            - self.restoring_moment(roll))
            / self.inertia
    }
}

/// Integrates the roll equation over [t, t + span] (ship time) from (φ, φ̇) with the liquid's
/// moment held, classical RK4 in `substeps` equal substeps (e.g. Hairer, Nørsett & Wanner,
/// *Solving ODEs I*, section II.1).
fn integrate_roll(
    ship: &ShipSection,
    external: &ExternalMoment,
    liquid: Real,
    start: (Real, Real, Real),
    span: Real,
    substeps: usize,
) -> (Real, Real) {
    let (t0, mut roll, mut rate) = start;
    let h = span / substeps as Real;
    let f = |t: Real, roll: Real, rate: Real| {
        (
            rate,
            ship.roll_acceleration(roll, rate, external.at(t) + liquid),
        )
    };
    for k in 0..substeps {
        let t = t0 + k as Real * h;
        let k1 = f(t, roll, rate);
        let k2 = f(t + 0.5 * h, roll + 0.5 * h * k1.0, rate + 0.5 * h * k1.1);
        let k3 = f(t + 0.5 * h, roll + 0.5 * h * k2.0, rate + 0.5 * h * k2.1);
        let k4 = f(t + h, roll + h * k3.0, rate + h * k3.1);
        roll += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        rate += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    (roll, rate)
}

/// The time series of a coupled run, at every step's start (and the closing state), in ship
/// time and at the ship's scale.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CoupledSeries {
    /// t (s, ship time; model time × √λ).
    pub times: Vec<Real>,
    /// φ (rad).
    pub roll: Vec<Real>,
    /// φ̇ (rad/s, ship time).
    pub rate: Vec<Real>,
    /// The liquid's moment on the ship (N·m).
    pub liquid: Vec<Real>,
    /// The external moment (N·m).
    pub external: Vec<Real>,
}

/// Runs the coupled roll for `duration` seconds of ship time from the roll `heel` (rad) at rest:
/// every step of `liquid` as in the module doc. `shortest_period` (s, ship time) sets the RK4
/// substeps.
pub fn run_coupled(
    ship: &ShipSection,
    external: &ExternalMoment,
    heel: Real,
    duration: Real,
    shortest_period: Real,
    liquid: &mut dyn LiquidMoment,
    progress: &mut dyn FnMut(Real, Real),
) -> Result<CoupledSeries, ShipError> {
    let root = ship.scaling().tank_scale.sqrt();
    let end = duration / root;
    let mut series = CoupledSeries::default();
    let (mut roll, mut rate) = (heel, 0.0);
    let largest_substep = SUBSTEP_FRACTION_OF_PERIOD * shortest_period;
    loop {
        let t = liquid.time();
        let remaining = end - t;
        let (moment, dt) = liquid.next(remaining.max(Real::MIN_POSITIVE))?;
        let ship_time = t * root;
        series.times.push(ship_time);
        series.roll.push(roll);
        series.rate.push(rate);
        series.liquid.push(moment);
        series.external.push(external.at(ship_time));
        if remaining <= 1e-12 * end {
            break;
        }
        let span = dt * root;
        let substeps = (span / largest_substep).ceil().max(1.0) as usize;
        let (next_roll, next_rate) = integrate_roll(
            ship,
            external,
            moment,
            (ship_time, roll, rate),
            span,
            substeps,
        );
        let segment = RollSegment {
            start: t,
            end: t + dt,
            angles: [roll, next_roll],
            rates: [rate * root, next_rate * root],
        };
        let taken = liquid.advance(segment)?;
        if taken == dt {
            (roll, rate) = (next_roll, next_rate);
        } else {
            // A shorter step than announced: the walls stand on the segment at its end.
            let (angle, model_rate, _) = segment.at(t + taken);
            (roll, rate) = (angle, model_rate / root);
        }
        progress(liquid.time() * root, duration);
    }
    Ok(series)
}

/// The steady response of a harmonic coupled run: the first harmonics (conventions) over the
/// whole periods after the transient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyRoll {
    /// Roll amplitude (degrees).
    pub roll_amplitude_deg: Real,
    /// Lag of the roll behind the external moment (degrees, in (−90°, 270°]).
    pub roll_phase_lag_deg: Real,
    /// The liquid's moment's first harmonic (N·m, ship scale).
    pub liquid_moment_amplitude_nm: Real,
    /// Its lag behind the roll (degrees).
    pub liquid_phase_lag_deg: Real,
    /// Its part in phase with the roll, M cos φ (N·m).
    pub liquid_in_phase_nm: Real,
    /// Its counteracting part, M sin φ (N·m).
    pub liquid_counteracting_nm: Real,
    /// Window start and end (s, ship time).
    pub window_s: [Real; 2],
    /// Whole periods in it.
    pub periods: usize,
    /// The steadiness check: the roll amplitude (degrees) over the window's first and its last
    /// ⌊n/2⌋ periods (n the window's), equal when the run is steady; none for a one-period
    /// window.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll_amplitude_halves_deg: Option<[Real; 2]>,
    /// The roll's lag behind the external moment (degrees) over the same two halves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll_phase_lag_halves_deg: Option<[Real; 2]>,
}

impl SteadyRoll {
    /// The relative change of the roll amplitude and the change of its lag (degrees) from the
    /// window's first half to its second (`roll_amplitude_halves_deg`), None for a one-period
    /// window.
    pub fn drift(&self) -> Option<(Real, Real)> {
        let [a0, a1] = self.roll_amplitude_halves_deg?;
        let [p0, p1] = self.roll_phase_lag_halves_deg?;
        Some((a1 / a0 - 1.0, p1 - p0))
    }
}

/// The first-harmonic analysis of a harmonic run (module `analysis`): the roll against the
/// external moment, the liquid's moment against the roll, over the whole periods of 2π/ω after
/// `transient_periods`.
pub fn steady_roll(
    series: &CoupledSeries,
    omega: Real,
    transient_periods: Real,
) -> Result<SteadyRoll, ShipError> {
    let last = *series.times.last().unwrap_or(&0.0);
    let window = whole_period_window(0.0, last, omega, transient_periods)?;
    let roll = response(&series.times, &series.external, &series.roll, omega, window)?;
    let liquid = response(&series.times, &series.roll, &series.liquid, omega, window)?;
    let moment: Harmonic = liquid.moment;
    let half = window.periods / 2;
    let halves = if half == 0 {
        None
    } else {
        let span = half as Real * 2.0 * PI / omega;
        let first = Window {
            start: window.start,
            end: window.start + span,
            periods: half,
        };
        let second = Window {
            start: window.end - span,
            end: window.end,
            periods: half,
        };
        let a = response(&series.times, &series.external, &series.roll, omega, first)?;
        let b = response(&series.times, &series.external, &series.roll, omega, second)?;
        Some((
            [a.moment.amplitude, b.moment.amplitude].map(Real::to_degrees),
            [a.phase_lag, b.phase_lag].map(Real::to_degrees),
        ))
    };
    Ok(SteadyRoll {
        roll_amplitude_deg: roll.moment.amplitude.to_degrees(),
        roll_phase_lag_deg: roll.phase_lag.to_degrees(),
        liquid_moment_amplitude_nm: moment.amplitude,
        liquid_phase_lag_deg: liquid.phase_lag.to_degrees(),
        liquid_in_phase_nm: liquid.in_phase(),
        liquid_counteracting_nm: liquid.counteracting(),
        window_s: [window.start, window.end],
        periods: window.periods,
        roll_amplitude_halves_deg: halves.map(|h| h.0),
        roll_phase_lag_halves_deg: halves.map(|h| h.1),
    })
}

/// A free decay's peaks and what they give.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decay {
    /// Times of the roll's positive maxima (s, ship time), each the vertex of the parabola
    /// through the three samples around it.
    pub peak_times_s: Vec<Real>,
    /// Their roll (degrees).
    pub peak_rolls_deg: Vec<Real>,
    /// Damped frequency 2π/T_d (rad/s), T_d the least-squares spacing of successive maxima.
    pub damped_frequency_rad_per_s: Real,
    /// Logarithmic decrement ln(φ_k/φ_{k+1}): minus the least-squares slope of ln φ_k.
    pub log_decrement: Real,
}

/// The decay's positive maxima, one per cycle (`analysis::decay_extrema`), and the damped
/// frequency and logarithmic decrement of the least-squares fits through all of them
/// (`analysis::fit_free_decay`); None with fewer than two maxima.
pub fn decay(series: &CoupledSeries) -> Option<Decay> {
    use crate::analysis::{fit_free_decay, Extrema};
    // The roll is smooth (an ODE's solution): no hysteresis, and every maximum fitted.
    let fit = fit_free_decay(&series.times, &series.roll, Extrema::Maxima, 0.0, 0).ok()?;
    Some(Decay {
        damped_frequency_rad_per_s: fit.damped_frequency,
        log_decrement: fit.log_decrement,
        peak_rolls_deg: fit.peak_values.iter().map(|p| p.to_degrees()).collect(),
        peak_times_s: fit.peak_times,
    })
}

/// Header of `coupled.csv`; units in the names.
pub const COUPLED_HEADER: &str =
    "t_ship_s,roll_deg,roll_rate_deg_per_s,liquid_moment_Nm,external_moment_Nm";

impl CoupledSeries {
    /// `coupled.csv` (`COUPLED_HEADER`), every `stride`-th sample and the last.
    pub fn to_csv(&self, stride: usize) -> String {
        let mut text = String::from(COUPLED_HEADER);
        text.push('\n');
        let n = self.times.len();
        for k in (0..n).filter(|k| k % stride.max(1) == 0 || *k + 1 == n) {
            text.push_str(&format!(
                "{},{:.9e},{:.9e},{:.9e},{:.9e}\n",
                self.times[k],
                self.roll[k].to_degrees(),
                self.rate[k].to_degrees(),
                self.liquid[k],
                self.external[k]
            ));
        }
        text
    }

    /// The stride that keeps about `per_period` samples per `period` (s), 1 when the steps are
    /// coarser.
    pub fn stride(&self, period: Real, per_period: Real) -> usize {
        let n = self.times.len();
        if n < 2 {
            return 1;
        }
        let mean = (self.times[n - 1] - self.times[0]) / (n - 1) as Real;
        ((period / per_period) / mean).floor().max(1.0) as usize
    }
}

/// `coupled.toml`: what was run and what came out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoupledSummary {
    /// Version of slosh.
    pub slosh_version: String,
    /// `harmonic`, `table` or `decay`.
    pub excitation: String,
    /// ω of a harmonic external moment (rad/s, ship scale).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega_rad_per_s: Option<Real>,
    /// The external moment's amplitude (N·m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub external_moment_nm: Option<Real>,
    /// Initial heel of a decay (degrees).
    pub initial_heel_deg: Real,
    /// Duration (s, ship time).
    pub duration_s: Real,
    /// The Froude scale λ and the tank count.
    pub tank_scale: Real,
    /// Number of tanks.
    pub tanks: u32,
    /// The stability check's numbers.
    pub stability: Stability,
    /// The steady response of a harmonic run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady: Option<SteadyRoll>,
    /// The free decay's peaks, frequency and decrement.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay: Option<Decay>,
    /// The roll after the run's last step (degrees), e.g. the static heel under a constant
    /// moment.
    pub final_roll_deg: Real,
    /// SPH steps.
    pub steps: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Wall-clock seconds.
    pub wall_seconds: Real,
}

/// What `write_coupled` wrote.
#[derive(Debug, Clone)]
pub struct CoupledOutputs {
    /// `coupled.csv`.
    pub csv: PathBuf,
    /// `coupled.toml`.
    pub summary: PathBuf,
    /// The figures (PNG and SVG).
    pub figures: Vec<PathBuf>,
}

/// Writes `coupled.csv` (thinned to about `CSV_SAMPLES_PER_PERIOD` per `period`),
/// `coupled.toml` and the figures `figures/roll` (roll against time) and `figures/moments` (the
/// liquid's and the external moment against time) into `out`, locked while written, each file
/// through its partial name (`folders::FolderLock`, `io::write_atomically`).
pub fn write_coupled(
    out: &Path,
    series: &CoupledSeries,
    summary: &CoupledSummary,
    period: Real,
) -> Result<CoupledOutputs, ShipError> {
    let _lock = crate::folders::FolderLock::acquire(out)?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|error| ShipError::Io {
        path: figures.display().to_string(),
        error,
    })?;
    let write = |name: &str, text: String| -> Result<PathBuf, ShipError> {
        let path = out.join(name);
        crate::io::write_atomically(&path, text.as_bytes()).map_err(|error| ShipError::Io {
            path: path.display().to_string(),
            error,
        })?;
        Ok(path)
    };
    let csv = write(
        "coupled.csv",
        series.to_csv(series.stride(period, CSV_SAMPLES_PER_PERIOD)),
    )?;
    let toml = toml::to_string(summary).expect("a summary serialises");
    let summary_path = write(
        "coupled.toml",
        format!("# slosh {} coupled roll\n{toml}", summary.slosh_version),
    )?;
    let mut files = crate::report::draw_curves(
        &figures.join("roll"),
        &format!("Roll, coupled to the tank ({})", summary.excitation),
        ("t, ship time (s)", "roll (degrees)"),
        &[(
            "roll".to_string(),
            crate::report::thinned(&series.times, &series.roll, 180.0 / PI),
        )],
        &[],
    )?;
    files.extend(crate::report::draw_curves(
        &figures.join("moments"),
        "Moments on the ship",
        ("t, ship time (s)", "moment (N·m)"),
        &[
            (
                "liquid".to_string(),
                crate::report::thinned(&series.times, &series.liquid, 1.0),
            ),
            (
                "external".to_string(),
                crate::report::thinned(&series.times, &series.external, 1.0),
            ),
        ],
        &[],
    )?);
    Ok(CoupledOutputs {
        csv,
        summary: summary_path,
        figures: files,
    })
}

/// What drives a coupled run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Excitation {
    /// The harmonic external moment `ship.external_moment_Nm` at ω (rad/s, ship scale).
    Harmonic {
        /// ω (rad/s).
        omega: Real,
    },
    /// A free decay from the heel (rad), the liquid settled at it.
    Decay {
        /// Initial heel (rad).
        heel: Real,
    },
    /// The tabulated external moment `ship.external_moment_table`.
    Table,
}

/// The options of `slosh ship --coupled`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledOptions {
    /// The excitation.
    pub excitation: Excitation,
    /// Periods run (of the forcing, or of √(C/I) for a decay); the case's `motion.periods`
    /// when None. A table runs to its last time.
    pub periods: Option<Real>,
    /// Leading periods left out of the steady analysis; the case's `motion.transient_periods`
    /// when None. The harmonic moment is ramped over the case's `motion.ramp_periods`.
    pub transient_periods: Option<Real>,
}

/// A coupled run set up from a case: the external moment, the start, the duration.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledPlan {
    /// The external moment.
    pub external: ExternalMoment,
    /// Roll at t = 0 (rad), at rest.
    pub heel: Real,
    /// Duration (s, ship time).
    pub duration: Real,
    /// The forcing's period, or √(C/I)'s for a decay or a table (s, ship time).
    pub period: Real,
    /// The shortest period involved (s), for the RK4 substeps.
    pub shortest_period: Real,
    /// Leading periods left out of the steady analysis.
    pub transient_periods: Real,
    /// `harmonic`, `table` or `decay`.
    pub name: &'static str,
}

fn setting(name: &'static str, value: Real, allowed: &str) -> ShipError {
    ShipError::Setting {
        name,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// The plan of a coupled run, the options checked (each refusal names the option and its value).
pub fn plan(
    case: &Case,
    ship: &ShipSection,
    options: &CoupledOptions,
) -> Result<CoupledPlan, ShipError> {
    let natural_period = 2.0 * PI / ship.natural_frequency();
    let periods = options.periods.unwrap_or(case.motion.periods);
    let transient_periods = options
        .transient_periods
        .unwrap_or(case.motion.transient_periods);
    if !(periods.is_finite() && periods > 0.0) {
        return Err(setting(
            "--periods",
            periods,
            "must be a positive number of periods",
        ));
    }
    if !(transient_periods.is_finite() && (0.0..periods).contains(&transient_periods)) {
        return Err(setting(
            "--transient-periods",
            transient_periods,
            &format!("must be from 0 to below the {periods} periods run"),
        ));
    }
    let (external, heel, period, name) = match options.excitation {
        Excitation::Harmonic { omega } => {
            if !(omega.is_finite() && omega > 0.0) {
                return Err(setting(
                    "--omega",
                    omega,
                    "must be a positive frequency (rad/s, ship scale)",
                ));
            }
            let period = 2.0 * PI / omega;
            let external = ExternalMoment::Harmonic {
                amplitude: ship.external_moment,
                omega,
                ramp: case.motion.ramp_periods * period,
            };
            (external, 0.0, period, "harmonic")
        }
        Excitation::Decay { heel } => {
            if !(heel.is_finite() && heel != 0.0 && heel.abs() < 0.25 * PI) {
                return Err(setting(
                    "--decay",
                    heel.to_degrees(),
                    "must be an initial heel in degrees, not zero, below 45 in size",
                ));
            }
            (ExternalMoment::None, heel, natural_period, "decay")
        }
        Excitation::Table => {
            let Some(table) = &ship.moment_table else {
                return Err(ShipError::Table(
                    "--table needs ship.external_moment_table in the case's [ship] section".into(),
                ));
            };
            (
                ExternalMoment::Table(table.clone()),
                0.0,
                natural_period,
                "table",
            )
        }
    };
    let duration = match &external {
        ExternalMoment::Table(table) => *table.times.last().expect("a table has rows"),
        _ => periods * period,
    };
    Ok(CoupledPlan {
        external,
        heel,
        duration,
        period,
        shortest_period: period.min(natural_period),
        transient_periods,
        name,
    })
}

/// A finished coupled run.
#[derive(Debug, Clone)]
pub struct CoupledRun {
    /// The plan it ran.
    pub plan: CoupledPlan,
    /// Its time series.
    pub series: CoupledSeries,
    /// Its summary.
    pub summary: CoupledSummary,
}

/// Runs `plan` with `liquid` and analyses it: the steady response of a harmonic run, the peaks
/// of a decay.
pub fn run_plan(
    plan: CoupledPlan,
    ship: &ShipSection,
    stability: Stability,
    liquid: &mut dyn LiquidMoment,
    progress: &mut dyn FnMut(Real, Real),
) -> Result<CoupledRun, ShipError> {
    let clock = std::time::Instant::now();
    let series = run_coupled(
        ship,
        &plan.external,
        plan.heel,
        plan.duration,
        plan.shortest_period,
        liquid,
        progress,
    )?;
    let (steady, omega) = match plan.external {
        ExternalMoment::Harmonic { omega, .. } => (
            Some(steady_roll(&series, omega, plan.transient_periods)?),
            Some(omega),
        ),
        _ => (None, None),
    };
    let decay = matches!(plan.external, ExternalMoment::None)
        .then(|| decay(&series))
        .flatten();
    let summary = CoupledSummary {
        slosh_version: env!("CARGO_PKG_VERSION").to_string(),
        excitation: plan.name.to_string(),
        omega_rad_per_s: omega,
        external_moment_nm: omega.map(|_| ship.external_moment),
        initial_heel_deg: plan.heel.to_degrees(),
        duration_s: plan.duration,
        tank_scale: ship.tank_scale,
        tanks: ship.tanks,
        stability,
        steady,
        decay,
        final_roll_deg: series.roll.last().copied().unwrap_or(0.0).to_degrees(),
        steps: series.times.len().saturating_sub(1),
        fluid_particles: 0,
        wall_seconds: 0.0,
    };
    let mut run = CoupledRun {
        plan,
        series,
        summary,
    };
    run.summary.wall_seconds = clock.elapsed().as_secs_f64();
    Ok(run)
}

/// `slosh ship CASE --coupled`: the stability check, the liquid settled (at the decay's heel),
/// the coupled run and its analysis. `progress` gets (ship time, duration) after every step.
pub fn run_case_coupled(
    case: &Case,
    ship: &ShipSection,
    options: &CoupledOptions,
    progress: &mut dyn FnMut(Real, Real),
) -> Result<CoupledRun, ShipError> {
    let clock = std::time::Instant::now();
    let stability = check_stability(case, ship)?;
    let plan = plan(case, ship, options)?;
    let mut tank = SphTank::settled(case, ship, plan.heel)?;
    let mut run = run_plan(plan, ship, stability, &mut tank, progress)?;
    run.summary.fluid_particles = tank.simulation().fluid.len();
    run.summary.wall_seconds = clock.elapsed().as_secs_f64();
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frozen_liquid_inertia_is_the_integral_of_r_squared() {
        let case = Case::paper();
        // Midpoint rule over a 400 × 400 grid of the liquid rectangle: error ~ (cell)²/12 of
        // the second derivatives, below 1e-5 relative here.
        let (b, h, d) = (0.64, 0.03, 0.10);
        let n = 400;
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = -b / 2.0 + (i as Real + 0.5) * b / n as Real;
                let y = d + (j as Real + 0.5) * h / n as Real;
                sum += (x * x + y * y) * (b / n as Real) * (h / n as Real);
            }
        }
        let expected = 1000.0 * 0.252 * sum;
        let got = frozen_liquid_inertia(&case);
        assert!((got / expected - 1.0).abs() < 1e-5, "{got} vs {expected}");
    }
}
