//! A ship (or test rig) rolling with the stabilizer tank, in the frequency domain (issue 13, first
//! step), and the tuning of the tank's fill depth to the ship's roll frequency.
//!
//! The ship is one degree of freedom, its roll angle φ, under a harmonic external heeling moment
//! M_ext sin ωt and the liquid's moment M_tank about the roll axis:
//!
//!   I φ̈ + B1 φ̇ + B2 φ̇|φ̇| + Kf sign(φ̇) + C φ = M_ext sin ωt + M_tank
//!
//! (the single-degree-of-freedom roll equation of e.g. Lloyd, *Seakeeping: Ship Behaviour in
//! Rough Weather*, 1989, in its chapters on roll and roll stabilisation, with the tank's moment
//! on the right-hand side). The restoring moment is linearised (C sin φ ≈ C φ); the damping terms are replaced by
//! their equivalent linear damping (`equivalent_damping`).
//!
//! **Sign convention of the tank's complex moment K.** With the project's conventions
//! θ = θa sin ωt and M = A sin(ωt − φ), every harmonic quantity is written as the imaginary part
//! of a complex amplitude times e^{iωt}: θ = Im(θa e^{iωt}), M = Im(A e^{−iφ} e^{iωt}). The
//! tank's moment per radian of roll is then
//!
//!   K(ω, θa) = A e^{−iφ}/θa = (A cos φ − i A sin φ)/θa = (in_phase − i·counteracting)/θa,
//!
//! and the roll equation becomes [C − Iω² + iωB_eq − K]·Φ = M_ext: a liquid moment in phase with
//! the roll (Re K > 0, e.g. the liquid at rest in a heeled tank, which pushes the tank further
//! over) lowers the restoring moment, and a counteracting moment (Im K < 0, φ between 0° and
//! 180°) adds iQ/θa to iωB_eq, i.e. acts as the extra damping B_tank = Q/(ω θa)
//! (`tests`: `a_counteracting_moment_damps_the_resonance`). Issue 13 writes K = (in-phase +
//! i·counteracting)/θa: that is the same K in the other usual convention, with time factor
//! e^{−iωt} (θ = Re(iθa e^{−iωt})), in which the damping term is −iωB. Mixing the two (K with
//! "+i" in an equation with +iωB) would make the tank an undamping and is not done here.

pub mod coupled;

use crate::analysis::wrap_phase;
use crate::case::Case;
pub use crate::complex::Complex;
use crate::sweep::{FrequencyResult, SweepError, SweepFolder};
use crate::Real;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

pub use crate::case::vessel::{ShipSection, MAX_TANKS, TANK_SCALE_LIMITS};

impl ShipSection {
    /// The ship section of a case read from `case_file`, with its tables read beside the file
    /// (`read_tables`), or an error naming the case file when it has none.
    pub fn of_case(case: &Case, case_file: &Path) -> Result<ShipSection, ShipError> {
        let mut ship = case.ship.clone().ok_or_else(|| ShipError::NoShip {
            case: case_file.display().to_string(),
        })?;
        let dir = case_file.parent().unwrap_or(Path::new("."));
        ship.read_tables(dir).map_err(ShipError::Case)?;
        Ok(ship)
    }

    /// Natural roll frequency √(C/I) (rad/s) of the ship without the tank's liquid.
    pub fn natural_frequency(&self) -> Real {
        (self.restoring / self.inertia).sqrt()
    }

    /// The Froude scaling of the tank.
    pub fn scaling(&self) -> Scaling {
        Scaling {
            tank_scale: self.tank_scale,
            tanks: self.tanks,
        }
    }

    /// Equivalent linear damping (N·m·s/rad) at frequency ω and roll amplitude a > 0:
    /// B_eq = B1 + (8/(3π)) B2 ω a + 4 Kf/(π ω a). Each term dissipates the same energy per
    /// period as its nonlinear moment under φ = a sin ωt (the energy-equivalence, or
    /// describing-function, linearisation): ∮ B2 |φ̇|³ dt = (8/3) B2 a³ ω² and ∮ Kf |φ̇| dt = 4 Kf a
    /// against ∮ B_eq φ̇² dt = π B_eq a² ω. Sources: Himeno, *Prediction of ship roll damping -
    /// state of the art*, Univ. of Michigan NAME report 239 (1981), the equivalent linear
    /// damping B_e = B1 + (8/3π) ω φa B2; Den Hartog, *Forced vibrations with combined Coulomb and
    /// viscous friction*, Trans. ASME APM-53-9 (1931), for the Coulomb term.
    pub fn equivalent_damping(&self, omega: Real, amplitude: Real) -> Real {
        let mut damping = self.linear_damping;
        if self.quadratic_damping > 0.0 {
            damping += 8.0 / (3.0 * PI) * self.quadratic_damping * omega * amplitude;
        }
        if self.friction > 0.0 {
            damping += 4.0 * self.friction / (PI * omega * amplitude);
        }
        damping
    }

    /// The roll impedance Z = C − Iω² + iω B_eq(ω, a) − K (N·m/rad), K the tank's moment per
    /// radian at the ship's scale (module doc: the sign convention); Φ = M_ext / Z.
    pub fn impedance(&self, omega: Real, amplitude: Real, tank: Complex) -> Complex {
        Complex::new(
            self.restoring - self.inertia * omega * omega,
            omega * self.equivalent_damping(omega, amplitude),
        ) - tank
    }
}

/// Froude similarity between the simulated tank and the ship's tanks (same liquid, same g; the
/// Froude number U/√(gL) kept, e.g. Newman, *Marine Hydrodynamics*, 1977, ch. 2 on model
/// testing): lengths × λ, times × √λ (so frequencies / √λ), forces × λ³, moments × λ⁴; the
/// moments of `tanks` identical tanks add. (Viscous effects do not scale so; the SPH's
/// artificial viscosity is not a physical one anyway.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    /// λ, ship tank length over simulated tank length.
    pub tank_scale: Real,
    /// Number of tanks.
    pub tanks: u32,
}

impl Scaling {
    /// The simulated tank's frequency for a ship frequency: ω_model = ω_ship √λ.
    pub fn model_omega(&self, ship_omega: Real) -> Real {
        ship_omega * self.tank_scale.sqrt()
    }

    /// The ship frequency of a simulated tank's frequency: ω_ship = ω_model / √λ.
    pub fn ship_omega(&self, model_omega: Real) -> Real {
        model_omega / self.tank_scale.sqrt()
    }

    /// Factor from the simulated tank's moment to the ship's: tanks × λ⁴.
    pub fn moment_factor(&self) -> Real {
        self.tanks as Real * self.tank_scale.powi(4)
    }
}

/// The tank's moment per radian from a harmonic moment's parts: K = (in_phase − i·counteracting)/θa
/// (module doc: θ = Im(θa e^{iωt}), M = Im(A e^{−iφ} e^{iωt}), so K = A e^{−iφ}/θa).
pub fn moment_per_radian(in_phase: Real, counteracting: Real, roll_amplitude: Real) -> Complex {
    Complex::new(in_phase, -counteracting).scale(1.0 / roll_amplitude)
}

/// One frequency of a tank sweep: ω (rad/s) and the parts of the tank moment (N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TankPoint {
    /// ω of the simulated tank (rad/s).
    pub omega: Real,
    /// In-phase part M cos φ (N·m).
    pub in_phase_nm: Real,
    /// Counteracting part M sin φ (N·m).
    pub counteracting_nm: Real,
}

impl From<&FrequencyResult> for TankPoint {
    fn from(r: &FrequencyResult) -> Self {
        Self {
            omega: r.omega,
            in_phase_nm: r.in_phase_nm,
            counteracting_nm: r.counteracting_nm,
        }
    }
}

/// A finished sweep of the tank at one roll amplitude.
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeSweep {
    /// Roll amplitude θa of the sweep (rad).
    pub roll_amplitude: Real,
    /// The frequencies, by increasing ω.
    pub points: Vec<TankPoint>,
    /// Where the sweep came from (a folder), for messages.
    pub source: String,
}

impl AmplitudeSweep {
    /// K(ω) of this sweep (N·m/rad, simulated tank) by linear interpolation in ω between the
    /// swept frequencies; None outside them.
    fn per_radian(&self, omega: Real) -> Option<Complex> {
        let p = &self.points;
        let k = p.partition_point(|q| q.omega < omega);
        let at = |q: &TankPoint| {
            moment_per_radian(q.in_phase_nm, q.counteracting_nm, self.roll_amplitude)
        };
        if k == 0 {
            return (p[0].omega == omega).then(|| at(&p[0]));
        }
        if k == p.len() {
            return None;
        }
        let (a, b) = (&p[k - 1], &p[k]);
        let w = (omega - a.omega) / (b.omega - a.omega);
        Some(at(a).scale(1.0 - w) + at(b).scale(w))
    }
}

/// Where a roll amplitude sits against the swept amplitudes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AmplitudeRange {
    /// Between the smallest and the largest swept amplitude.
    Inside,
    /// Below the smallest: the tank's moment is that of the smallest (clamped).
    Below,
    /// Above the largest: the tank's moment is that of the largest (clamped).
    Above,
}

impl AmplitudeRange {
    /// Name in `ship.csv`.
    pub fn name(self) -> &'static str {
        match self {
            AmplitudeRange::Inside => "inside",
            AmplitudeRange::Below => "below",
            AmplitudeRange::Above => "above",
        }
    }
}

/// The tank's moment per radian K(ω, θa) from sweeps at several roll amplitudes, at the
/// simulated tank's scale.
#[derive(Debug, Clone, PartialEq)]
pub struct TankTable {
    sweeps: Vec<AmplitudeSweep>,
    omega_range: (Real, Real),
}

/// Relative slack at the ends of the swept ranges, for frequencies that went through a
/// scaling and back (ω √λ / √λ is not always ω to the last bit).
const RANGE_SLACK: Real = 1e-12;

impl TankTable {
    /// Checks the sweeps (each with two or more frequencies, finite values, distinct roll
    /// amplitudes, a shared frequency range) and orders them by amplitude.
    pub fn new(mut sweeps: Vec<AmplitudeSweep>) -> Result<Self, ShipError> {
        let refuse = |message: String| Err(ShipError::Table(message));
        if sweeps.is_empty() {
            return refuse("no sweep given".into());
        }
        for s in &mut sweeps {
            if !(s.roll_amplitude.is_finite() && s.roll_amplitude > 0.0) {
                return refuse(format!(
                    "{}: roll amplitude {} rad, the tank's moment per radian needs a positive one",
                    s.source, s.roll_amplitude
                ));
            }
            s.points.sort_by(|a, b| a.omega.total_cmp(&b.omega));
            if s.points.len() < 2 {
                return refuse(format!(
                    "{}: {} finished frequencies; the interpolation in ω needs at least 2",
                    s.source,
                    s.points.len()
                ));
            }
            let finite = s.points.iter().all(|p| {
                p.omega.is_finite()
                    && p.omega > 0.0
                    && p.in_phase_nm.is_finite()
                    && p.counteracting_nm.is_finite()
            });
            if !finite {
                return refuse(format!(
                    "{}: a frequency with a non-finite result",
                    s.source
                ));
            }
            if s.points.windows(2).any(|w| w[0].omega == w[1].omega) {
                return refuse(format!("{}: a frequency given twice", s.source));
            }
        }
        sweeps.sort_by(|a, b| a.roll_amplitude.total_cmp(&b.roll_amplitude));
        if let Some(w) = sweeps
            .windows(2)
            .find(|w| w[0].roll_amplitude == w[1].roll_amplitude)
        {
            return refuse(format!(
                "{} and {} are both sweeps at θa = {}°: give one sweep per roll amplitude",
                w[0].source,
                w[1].source,
                w[0].roll_amplitude.to_degrees()
            ));
        }
        let low = sweeps
            .iter()
            .map(|s| s.points[0].omega)
            .fold(Real::NEG_INFINITY, Real::max);
        let high = sweeps
            .iter()
            .map(|s| s.points[s.points.len() - 1].omega)
            .fold(Real::INFINITY, Real::min);
        if low >= high {
            return refuse(format!(
                "the sweeps share no range of frequencies (the largest lowest frequency is {low} rad/s, the smallest highest {high} rad/s)"
            ));
        }
        Ok(Self {
            sweeps,
            omega_range: (low, high),
        })
    }

    /// The frequencies (rad/s, simulated tank) every sweep covers: from the largest of the
    /// lowest swept frequencies to the smallest of the highest.
    pub fn omega_range(&self) -> (Real, Real) {
        self.omega_range
    }

    /// The sweeps, by increasing roll amplitude.
    pub fn sweeps(&self) -> &[AmplitudeSweep] {
        &self.sweeps
    }

    /// K(ω, θa) (N·m/rad, simulated tank): linear in ω within each sweep, then linear in θa
    /// between the two sweeps around θa, clamped to the nearest swept amplitude outside them
    /// (and said so). None when ω leaves `omega_range`: no extrapolation.
    pub fn per_radian(
        &self,
        omega: Real,
        roll_amplitude: Real,
    ) -> Option<(Complex, AmplitudeRange)> {
        let (low, high) = self.omega_range;
        if !(omega >= low * (1.0 - RANGE_SLACK) && omega <= high * (1.0 + RANGE_SLACK)) {
            return None;
        }
        let omega = omega.clamp(low, high);
        let s = &self.sweeps;
        let (first, last) = (&s[0], &s[s.len() - 1]);
        if roll_amplitude <= first.roll_amplitude {
            let range = if roll_amplitude < first.roll_amplitude * (1.0 - RANGE_SLACK) {
                AmplitudeRange::Below
            } else {
                AmplitudeRange::Inside
            };
            return Some((first.per_radian(omega)?, range));
        }
        if roll_amplitude >= last.roll_amplitude {
            let range = if roll_amplitude > last.roll_amplitude * (1.0 + RANGE_SLACK) {
                AmplitudeRange::Above
            } else {
                AmplitudeRange::Inside
            };
            return Some((last.per_radian(omega)?, range));
        }
        let k = s.partition_point(|x| x.roll_amplitude < roll_amplitude);
        let (a, b) = (&s[k - 1], &s[k]);
        let w = (roll_amplitude - a.roll_amplitude) / (b.roll_amplitude - a.roll_amplitude);
        let k = a.per_radian(omega)?.scale(1.0 - w) + b.per_radian(omega)?.scale(w);
        Some((k, AmplitudeRange::Inside))
    }

    /// The swept amplitude the tank's moment is taken at for a roll amplitude (rad): itself
    /// inside the swept amplitudes, the nearest end outside.
    pub fn clamped_amplitude(&self, roll_amplitude: Real) -> Real {
        let s = &self.sweeps;
        roll_amplitude.clamp(s[0].roll_amplitude, s[s.len() - 1].roll_amplitude)
    }
}

/// Why a ship study or a tuning was refused.
#[derive(Debug, thiserror::Error)]
pub enum ShipError {
    /// The case has no `[ship]` section.
    #[error("the case file {case} has no [ship] section: `slosh ship` needs the ship's roll model (ship.inertia_kgm2, ship.linear_damping_Nms, ship.restoring_Nm_per_rad, ship.external_moment_Nm; see cases/ship_example.toml)")]
    NoShip {
        /// The case file.
        case: String,
    },
    /// A sweep folder cannot be used.
    #[error("sweep folder {folder}: {message}")]
    Folder {
        /// The folder.
        folder: String,
        /// What is wrong.
        message: String,
    },
    /// Reading a sweep folder failed.
    #[error("sweep folder {folder}: {error}")]
    Sweep {
        /// The folder.
        folder: String,
        /// The error.
        error: SweepError,
    },
    /// The sweeps do not make one table K(ω, θa).
    #[error("the sweeps: {0}")]
    Table(String),
    /// A setting of the study is out of range.
    #[error("{name} = {value}: {allowed}")]
    Setting {
        /// The option.
        name: &'static str,
        /// Its value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The tuning has no depth to give.
    #[error("{0}")]
    Tune(String),
    /// An output could not be written.
    #[error("writing {path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        error: std::io::Error,
    },
    /// A figure failed.
    #[error(transparent)]
    Figure(#[from] crate::report::ReportError),
    /// The coupled run's partitioned scheme would be unstable (`coupled::check_stability`).
    #[error("the coupled roll is refused: the tank liquid's frozen roll inertia at the ship's scale, {liquid:.4e} kg·m² (an upper bound of its added inertia), is {ratio:.3} times ship.inertia_kgm2 = {ship:.4e} kg·m²; the explicit coupling, which lags the liquid's moment by one step, is stable only below 1 (the added-mass instability, docs and README)")]
    AddedMass {
        /// The liquid's bound (kg·m²).
        liquid: Real,
        /// The ship's I (kg·m²).
        ship: Real,
        /// Their ratio.
        ratio: Real,
    },
    /// The ship section's tables are not readable.
    #[error(transparent)]
    Case(crate::case::CaseError),
    /// The SPH of a coupled run failed.
    #[error(transparent)]
    Simulation(#[from] crate::solver::SimulationError),
    /// The analysis of a coupled run failed.
    #[error(transparent)]
    Analysis(#[from] crate::analysis::AnalysisError),
    /// The output folder could not be locked.
    #[error(transparent)]
    OutputFolder(#[from] crate::folders::FolderError),
}

/// The finished sweeps read from their folders, as one table.
#[derive(Debug, Clone)]
pub struct LoadedSweeps {
    /// K(ω, θa) of the simulated tank.
    pub table: TankTable,
    /// Result files left out of a folder (failed their checks), as messages.
    pub warnings: Vec<String>,
    /// The results used whose window had not settled (`FrequencyResult::unsteady_warning`),
    /// as messages naming the folder and ω.
    pub unsteady: Vec<String>,
}

/// `dirs` with every study folder (one holding `study.toml`) replaced by its groups' sweep
/// folders, in name order: a study over roll amplitudes is a set of sweeps.
pub fn expand_studies(dirs: &[PathBuf]) -> Vec<PathBuf> {
    let mut expanded = Vec::new();
    for dir in dirs {
        let groups = dir.join("groups");
        match std::fs::read_dir(&groups) {
            Ok(entries) if dir.join("study.toml").exists() => {
                let mut found: Vec<PathBuf> = entries
                    .flatten()
                    .map(|e| e.path())
                    .filter(|p| p.is_dir())
                    .collect();
                found.sort();
                expanded.extend(found);
            }
            _ => expanded.push(dir.clone()),
        }
    }
    expanded
}

/// Reads the finished sweeps in `dirs` (each a `slosh sweep` folder: `case.toml`, `runs/`; a
/// study folder stands for its groups' sweep folders), each
/// at its case's `motion.roll_amplitude_deg`. Each folder is locked while it is read (a sweep
/// still running there is refused). Every sweep must be a pure roll (no heel, no extra harmonic,
/// no motion table) of the tank and liquid of `case`.
pub fn load_sweeps(dirs: &[PathBuf], case: &Case) -> Result<LoadedSweeps, ShipError> {
    let mut sweeps = Vec::new();
    let (mut warnings, mut unsteady) = (Vec::new(), Vec::new());
    for dir in &expand_studies(dirs) {
        let folder_error = |message: String| ShipError::Folder {
            folder: dir.display().to_string(),
            message,
        };
        if !dir.is_dir() {
            return Err(folder_error("does not exist (or is not a folder)".into()));
        }
        let case_path = dir.join("case.toml");
        if !crate::folders::holds_sweep(dir) || !case_path.exists() {
            return Err(folder_error(
                "is not a sweep folder (it needs the case.toml and runs/ that `slosh sweep` writes)"
                    .into(),
            ));
        }
        let swept = Case::load(&case_path)
            .map_err(|e| folder_error(format!("its case.toml is not readable: {e}")))?;
        let m = &swept.motion;
        let pure_roll = m.heel_deg == 0.0 && m.harmonic.is_empty() && m.table.is_none();
        if m.roll_amplitude_deg <= 0.0 || !pure_roll {
            return Err(folder_error(format!(
                "is not a sweep of a pure roll (motion.roll_amplitude_deg = {}, motion.heel_deg = {}, {} harmonic components, {}): the tank's moment per radian needs one",
                m.roll_amplitude_deg,
                m.heel_deg,
                m.harmonic.len(),
                if m.table.is_some() { "a motion table" } else { "no table" }
            )));
        }
        if swept.tank != case.tank {
            return Err(folder_error(format!(
                "its [tank] differs from the case's ({:?} against {:?}): the sweeps must be of the case's tank",
                swept.tank, case.tank
            )));
        }
        if swept.liquid != case.liquid {
            return Err(folder_error(format!(
                "its [liquid] differs from the case's ({:?} against {:?}): the sweeps must be of the case's tank and filling",
                swept.liquid, case.liquid
            )));
        }
        let folder = SweepFolder::open(dir, &swept).map_err(|error| ShipError::Sweep {
            folder: dir.display().to_string(),
            error,
        })?;
        let stored = folder.stored_results().map_err(|error| ShipError::Sweep {
            folder: dir.display().to_string(),
            error,
        })?;
        warnings.extend(stored.rejected.iter().map(|r| format!("{r}")));
        unsteady.extend(stored.results.iter().filter_map(|r| {
            r.unsteady_warning()
                .map(|w| format!("{}, ω = {} rad/s: {w}", dir.display(), r.omega))
        }));
        sweeps.push(AmplitudeSweep {
            roll_amplitude: swept.roll_amplitude(),
            points: stored.results.iter().map(TankPoint::from).collect(),
            source: dir.display().to_string(),
        });
    }
    Ok(LoadedSweeps {
        table: TankTable::new(sweeps)?,
        warnings,
        unsteady,
    })
}

/// Most fixed-point iterations per frequency.
pub const MAX_ITERATIONS: usize = 500;

/// Relative change of the roll amplitude at which the fixed point is taken as found.
pub const ITERATION_TOLERANCE: Real = 1e-12;

/// The ship's steady roll at one frequency under M_ext sin ωt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollSolution {
    /// Complex roll amplitude Φ (rad): φ = Im(Φ e^{iωt}).
    pub roll: Complex,
    /// The roll amplitude a (rad) at which the damping and the tank's moment were evaluated
    /// (= |Φ| when converged).
    pub amplitude_used: Real,
    /// The tank's moment per radian K (N·m/rad, ship scale) at `amplitude_used`; zero without a
    /// tank.
    pub tank: Complex,
    /// Where `amplitude_used` sits against the swept amplitudes.
    pub range: AmplitudeRange,
    /// Fixed-point iterations done.
    pub iterations: usize,
    /// Whether the iteration met `ITERATION_TOLERANCE` within `MAX_ITERATIONS`.
    pub converged: bool,
}

impl RollSolution {
    /// Roll amplitude |Φ| (rad).
    pub fn amplitude(&self) -> Real {
        self.roll.abs()
    }

    /// Phase lag ψ of the roll behind the external moment (rad, in (−π/2, 3π/2]):
    /// φ = |Φ| sin(ωt − ψ), ψ = −arg Φ.
    pub fn phase_lag(&self) -> Real {
        wrap_phase(-self.roll.arg())
    }

    /// In-phase part of the tank's moment (N·m, ship scale): Re K · |Φ|.
    pub fn tank_in_phase(&self) -> Real {
        self.tank.re * self.amplitude()
    }

    /// Counteracting part of the tank's moment (N·m, ship scale): −Im K · |Φ|.
    pub fn tank_counteracting(&self) -> Real {
        -self.tank.im * self.amplitude()
    }
}

/// Solves [C − Iω² + iωB_eq(ω, a) − K(ω, a)]·Φ = M_ext for the roll at frequency ω, with the
/// roll amplitude a = |Φ| found by fixed-point iteration from `start` (rad, > 0): a ← a + r (|Φ(a)|
/// − a), with the relaxation r = 1 halved whenever the change grows (down to 1/1024), so that a
/// strongly amplitude-dependent damping does not make the iteration oscillate. `tank` gives K
/// (N·m/rad, ship scale) at a roll amplitude; `|_| (Complex::ZERO, AmplitudeRange::Inside)` is
/// the ship without the tank.
pub fn solve_roll(
    ship: &ShipSection,
    omega: Real,
    tank: &dyn Fn(Real) -> (Complex, AmplitudeRange),
    start: Real,
) -> RollSolution {
    let moment = Complex::new(ship.external_moment, 0.0);
    let evaluate = |a: Real| {
        let (k, range) = tank(a);
        let roll = moment * ship.impedance(omega, a, k).recip();
        (roll, k, range)
    };
    let mut a = if start.is_finite() && start > 0.0 {
        start
    } else {
        ship.external_moment / ship.restoring
    };
    let mut relaxation: Real = 1.0;
    let mut previous_change = Real::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let (roll, tank, range) = evaluate(a);
        let next = roll.abs();
        let change = next - a;
        if change.abs() <= ITERATION_TOLERANCE * a.max(next) {
            return RollSolution {
                roll,
                amplitude_used: a,
                tank,
                range,
                iterations: iteration,
                converged: true,
            };
        }
        if change.abs() > previous_change {
            relaxation = (0.5 * relaxation).max(1.0 / 1024.0);
        }
        previous_change = change.abs();
        // (1 − r) a + r |Φ| stays positive for 0 < r ≤ 1.
        a += relaxation * change;
    }
    let (roll, tank, range) = evaluate(a);
    RollSolution {
        roll,
        amplitude_used: a,
        tank,
        range,
        iterations: MAX_ITERATIONS,
        converged: false,
    }
}

/// One frequency of a ship study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShipRow {
    /// ω at the ship's scale (rad/s).
    pub omega: Real,
    /// The simulated tank's ω (rad/s): ω √λ.
    pub model_omega: Real,
    /// The roll without the tank (its liquid's moment left out).
    pub without_tank: RollSolution,
    /// The roll with the tank.
    pub with_tank: RollSolution,
}

/// The ship's roll response with and without the tank over the swept frequencies.
#[derive(Debug, Clone)]
pub struct ShipStudy {
    /// The frequencies, by increasing ω.
    pub rows: Vec<ShipRow>,
    /// The ship's natural roll frequency √(C/I) (rad/s) and its roll there, when it lies inside
    /// the swept range.
    pub at_natural_frequency: Option<ShipRow>,
    /// The frequencies covered (rad/s, ship scale).
    pub omega_range: (Real, Real),
    /// The swept roll amplitudes (rad).
    pub swept_amplitudes: Vec<Real>,
    /// The external moment amplitude (N·m).
    pub external_moment: Real,
}

/// Most frequencies a study accepts (each is a handful of complex divisions, but the CSV and the
/// figures grow with it).
pub const MAX_POINTS: usize = 100_000;

/// The roll with and without the tank at one ship frequency; the fixed points start from
/// `start` = (without, with), each a roll amplitude (rad) or `None` for the linear response.
fn ship_row(
    ship: &ShipSection,
    table: &TankTable,
    omega: Real,
    start: (Option<Real>, Option<Real>),
) -> Option<ShipRow> {
    let scaling = ship.scaling();
    let model_omega = scaling.model_omega(omega);
    table.per_radian(model_omega, table.clamped_amplitude(0.0))?;
    let linear = ship.external_moment
        / ship
            .impedance(omega, 1.0, Complex::ZERO)
            .abs()
            .max(Real::MIN_POSITIVE);
    let no_tank = |_: Real| (Complex::ZERO, AmplitudeRange::Inside);
    let without_tank = solve_roll(ship, omega, &no_tank, start.0.unwrap_or(linear));
    let tank = |a: Real| {
        let (k, range) = table
            .per_radian(model_omega, a)
            .expect("ω was checked inside the swept range");
        (k.scale(scaling.moment_factor()), range)
    };
    let with_tank = solve_roll(
        ship,
        omega,
        &tank,
        start.1.unwrap_or(without_tank.amplitude()),
    );
    Some(ShipRow {
        omega,
        model_omega,
        without_tank,
        with_tank,
    })
}

/// The roll with and without the tank at `points` frequencies evenly spaced over the range the
/// sweeps cover (ship scale ω = ω_model/√λ; nothing outside it), each fixed point started from
/// the previous frequency's (continuation upwards in ω: where the response has two branches,
/// the one reached from below), the first from the linear response without the tank.
pub fn study(ship: &ShipSection, table: &TankTable, points: usize) -> Result<ShipStudy, ShipError> {
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(ShipError::Setting {
            name: "--points",
            value: points.to_string(),
            allowed: format!("must be from 2 to {MAX_POINTS} frequencies"),
        });
    }
    let scaling = ship.scaling();
    let (low, high) = table.omega_range();
    let omega_range = (scaling.ship_omega(low), scaling.ship_omega(high));
    let mut rows: Vec<ShipRow> = Vec::with_capacity(points);
    for omega in crate::sweep::evenly_spaced(omega_range.0, omega_range.1, points) {
        let start = rows.last().map_or((None, None), |r| {
            (
                Some(r.without_tank.amplitude()),
                Some(r.with_tank.amplitude()),
            )
        });
        let row = ship_row(ship, table, omega, start).expect("the grid lies in the swept range");
        rows.push(row);
    }
    let natural = ship.natural_frequency();
    let at_natural_frequency = (natural >= omega_range.0 && natural <= omega_range.1)
        .then(|| {
            let nearest = rows
                .iter()
                .min_by(|a, b| {
                    (a.omega - natural)
                        .abs()
                        .total_cmp(&(b.omega - natural).abs())
                })
                .expect("two or more rows");
            let start = (
                Some(nearest.without_tank.amplitude()),
                Some(nearest.with_tank.amplitude()),
            );
            ship_row(ship, table, natural, start)
        })
        .flatten();
    Ok(ShipStudy {
        rows,
        at_natural_frequency,
        omega_range,
        swept_amplitudes: table.sweeps().iter().map(|s| s.roll_amplitude).collect(),
        external_moment: ship.external_moment,
    })
}

/// Header of `ship.csv`; units in the names.
pub const SHIP_HEADER: &str = "omega_ship_rad_per_s,omega_model_rad_per_s,roll_per_moment_without_tank_rad_per_Nm,roll_per_moment_with_tank_rad_per_Nm,roll_without_tank_deg,roll_with_tank_deg,phase_lag_without_tank_deg,phase_lag_with_tank_deg,tank_in_phase_Nm,tank_counteracting_Nm,theta_a_used_deg,iterations,converged,amplitude_vs_swept";

impl ShipStudy {
    /// `ship.csv`: one row per frequency (`SHIP_HEADER`). The roll per unit moment is |Φ|/M_ext
    /// at the case's M_ext (with a nonlinear damping or the tank, the response depends on it);
    /// the phases are the roll's lag behind the external moment; the tank's parts are its
    /// moment at the ship's scale against the roll; `theta_a_used_deg` is the swept amplitude
    /// the tank's moment was taken at (the roll amplitude, clamped to the swept ones);
    /// `iterations` and `converged` are the fixed point's with the tank (`converged` also needs
    /// the one without); `amplitude_vs_swept` says `inside`, `below` or `above`.
    pub fn to_csv(&self) -> String {
        let mut text = String::from(SHIP_HEADER);
        text.push('\n');
        for r in &self.rows {
            let (a, b) = (&r.without_tank, &r.with_tank);
            let clamped = b.amplitude_used.clamp(
                self.swept_amplitudes[0],
                self.swept_amplitudes[self.swept_amplitudes.len() - 1],
            );
            text.push_str(&format!(
                "{},{},{:.9e},{:.9e},{:.6},{:.6},{:.4},{:.4},{:.6e},{:.6e},{:.4},{},{},{}\n",
                r.omega,
                r.model_omega,
                a.amplitude() / self.external_moment,
                b.amplitude() / self.external_moment,
                a.amplitude().to_degrees(),
                b.amplitude().to_degrees(),
                a.phase_lag().to_degrees(),
                b.phase_lag().to_degrees(),
                b.tank_in_phase(),
                b.tank_counteracting(),
                clamped.to_degrees(),
                b.iterations,
                a.converged && b.converged,
                b.range.name()
            ));
        }
        text
    }

    /// What the reader must know: frequencies whose roll left the swept amplitudes (the tank's
    /// moment clamped there), fixed points that did not converge, a natural frequency outside
    /// the swept range.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        let degrees = |a: Real| format!("{:.3}°", a.to_degrees());
        let swept: Vec<String> = self.swept_amplitudes.iter().map(|&a| degrees(a)).collect();
        for (range, side) in [
            (AmplitudeRange::Below, "below the smallest"),
            (AmplitudeRange::Above, "above the largest"),
        ] {
            let left: Vec<&ShipRow> = self
                .rows
                .iter()
                .filter(|r| r.with_tank.range == range)
                .collect();
            if let (Some(first), Some(last)) = (left.first(), left.last()) {
                let rolls = left.iter().map(|r| r.with_tank.amplitude());
                let (lo, hi) = rolls.fold((Real::INFINITY, 0.0_f64), |(lo, hi), a| {
                    (lo.min(a), hi.max(a))
                });
                warnings.push(format!(
                    "at {} of {} frequencies (ω from {:.4} to {:.4} rad/s) the roll with the tank, {} to {}, is {side} swept amplitude (swept: {}): the tank's moment there is the nearest swept amplitude's (clamped, not extrapolated; column amplitude_vs_swept = {}); sweep the tank at that amplitude to know it",
                    left.len(),
                    self.rows.len(),
                    first.omega,
                    last.omega,
                    degrees(lo),
                    degrees(hi),
                    swept.join(", "),
                    range.name()
                ));
            }
        }
        let unconverged = self
            .rows
            .iter()
            .filter(|r| !(r.with_tank.converged && r.without_tank.converged))
            .count();
        if unconverged > 0 {
            warnings.push(format!(
                "at {unconverged} frequencies the fixed point of the roll amplitude did not converge in {MAX_ITERATIONS} iterations (column converged = false): their roll is the last iterate"
            ));
        }
        if self.at_natural_frequency.is_none() {
            warnings.push(format!(
                "the ship's natural roll frequency lies outside the swept range {:.4} to {:.4} rad/s (ship scale): sweep the tank over it",
                self.omega_range.0, self.omega_range.1
            ));
        }
        warnings
    }

    /// The largest roll without and with the tank over the rows: (ω, amplitude rad) each.
    pub fn largest_rolls(&self) -> ((Real, Real), (Real, Real)) {
        let largest = |of: &dyn Fn(&ShipRow) -> Real| {
            self.rows
                .iter()
                .map(|r| (r.omega, of(r)))
                .fold(
                    (Real::NAN, 0.0),
                    |best, x| if x.1 > best.1 { x } else { best },
                )
        };
        (
            largest(&|r| r.without_tank.amplitude()),
            largest(&|r| r.with_tank.amplitude()),
        )
    }
}

/// What `write_outputs` wrote.
#[derive(Debug, Clone)]
pub struct ShipOutputs {
    /// `ship.csv`.
    pub csv: PathBuf,
    /// The figure files (PNG and SVG).
    pub figures: Vec<PathBuf>,
}

/// Writes `ship.csv` and the figures `figures/roll_response` (the roll with and without the tank
/// against ω, for the case's M_ext) and `figures/tank_moment` (the tank's in-phase and
/// counteracting moments against ω) into `out`, marking the ship's natural frequency and the
/// tank's first sloshing frequency at the ship's scale (`tank_omega_1`).
pub fn write_outputs(
    out: &Path,
    study: &ShipStudy,
    ship: &ShipSection,
    tank_omega_1: Real,
) -> Result<ShipOutputs, ShipError> {
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|error| ShipError::Io {
        path: figures.display().to_string(),
        error,
    })?;
    let csv = out.join("ship.csv");
    crate::io::write_atomically(&csv, study.to_csv().as_bytes()).map_err(|error| {
        ShipError::Io {
            path: csv.display().to_string(),
            error,
        }
    })?;
    let marks = vec![
        ("ship √(C/I)".to_string(), ship.natural_frequency()),
        ("tank ω1".to_string(), tank_omega_1),
    ];
    let curve = |of: &dyn Fn(&ShipRow) -> Real| -> Vec<(Real, Real)> {
        study.rows.iter().map(|r| (r.omega, of(r))).collect()
    };
    let title = format!(
        "Roll amplitude under a heeling moment of {:.4e} N·m",
        ship.external_moment
    );
    let mut files = crate::report::draw_curves(
        &figures.join("roll_response"),
        &title,
        ("ω, ship scale (rad/s)", "roll amplitude (degrees)"),
        &[
            (
                "without the tank".to_string(),
                curve(&|r| r.without_tank.amplitude().to_degrees()),
            ),
            (
                "with the tank".to_string(),
                curve(&|r| r.with_tank.amplitude().to_degrees()),
            ),
        ],
        &marks,
    )?;
    files.extend(crate::report::draw_curves(
        &figures.join("tank_moment"),
        "Tank moment on the ship (first harmonic, against the roll)",
        ("ω, ship scale (rad/s)", "moment (N·m)"),
        &[
            (
                "in phase with the roll, M cos φ".to_string(),
                curve(&|r| r.with_tank.tank_in_phase()),
            ),
            (
                "counteracting, M sin φ".to_string(),
                curve(&|r| r.with_tank.tank_counteracting()),
            ),
        ],
        &marks,
    )?);
    Ok(ShipOutputs {
        csv,
        figures: files,
    })
}

/// The fill depth that tunes the tank's first linear sloshing frequency to a ship frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    /// The ship's roll frequency W asked for (rad/s, ship scale).
    pub ship_omega: Real,
    /// The simulated tank's frequency W √λ (rad/s).
    pub model_omega: Real,
    /// λ used.
    pub tank_scale: Real,
    /// The depth h of the simulated tank (m): the value for `liquid.depth`.
    pub depth: Real,
    /// The ship tank's depth λ h (m).
    pub ship_depth: Real,
    /// ω_1 recomputed from `depth` (rad/s, simulated tank), the check of the inversion.
    pub omega_1: Real,
    /// The deep-water limit √(g k) (rad/s, simulated tank) no depth reaches.
    pub deep_water_limit: Real,
    /// What the case needs to simulate that depth (empty when nothing).
    pub notes: Vec<String>,
}

/// The depth h (m) whose linear first sloshing frequency ω_1 = √(g k tanh(k h)), k = π/B (the
/// conventions' ω_n with n = 1: the natural sloshing frequencies of a rectangular tank, e.g.
/// Faltinsen & Timokha, *Sloshing*, 2009), equals `omega`:
/// h = atanh(ω²/(g k))/k. Refused when ω is not below the deep-water limit √(g k).
pub fn depth_for_frequency(breadth: Real, omega: Real) -> Result<Real, ShipError> {
    let k = PI / breadth;
    let ratio = omega * omega / (crate::GRAVITY * k);
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ShipError::Tune(format!(
            "the frequency to tune to must be a positive number of rad/s, got {omega}"
        )));
    }
    if ratio >= 1.0 {
        return Err(ShipError::Tune(format!(
            "ω = {omega} rad/s is at or above the deep-water limit √(g k) = {:.6} rad/s (k = π/B, B = {breadth} m): the first sloshing frequency of this tank stays below it at any depth; a narrower tank (or a smaller tank_scale) reaches higher frequencies",
            (crate::GRAVITY * k).sqrt()
        )));
    }
    Ok(ratio.atanh() / k)
}

/// `slosh tune`: the fill depth of the case's tank whose ω_1 is the ship frequency W (rad/s,
/// ship scale); with a `[ship]` section's `tank_scale` λ the simulated tank is tuned to W √λ
/// (Froude: frequencies / √λ at the ship). Refuses W at or above the deep-water limit, and a
/// depth that does not fit in the tank.
pub fn tune(case: &Case, ship_omega: Real) -> Result<Tuning, ShipError> {
    let tank_scale = case.ship.as_ref().map_or(1.0, |s| s.tank_scale);
    let scaling = Scaling {
        tank_scale,
        tanks: 1,
    };
    let model_omega = scaling.model_omega(ship_omega);
    let breadth = case.tank.breadth;
    let depth = depth_for_frequency(breadth, model_omega).map_err(|e| match e {
        ShipError::Tune(message) if tank_scale != 1.0 => ShipError::Tune(format!(
            "--ship-omega {ship_omega} rad/s is {model_omega} rad/s for the simulated tank (× √λ, ship.tank_scale = {tank_scale}): {message}"
        )),
        other => other,
    })?;
    if depth >= case.tank.height {
        return Err(ShipError::Tune(format!(
            "ω = {model_omega} rad/s needs a depth of {depth:.6} m, not below the tank height tank.height = {} m; the highest first sloshing frequency this tank holds is {:.6} rad/s",
            case.tank.height,
            crate::geometry::sloshing_frequency(1, breadth, case.tank.height)
        )));
    }
    let mut notes = Vec::new();
    let min_depth = crate::case::MIN_DEPTH_IN_SPACINGS * case.sph.particle_spacing;
    if depth < min_depth {
        notes.push(format!(
            "the depth is below {} particle spacings ({min_depth} m at sph.particle_spacing = {} m): set sph.particle_spacing at most {:.6} m to simulate it",
            crate::case::MIN_DEPTH_IN_SPACINGS,
            case.sph.particle_spacing,
            depth / crate::case::MIN_DEPTH_IN_SPACINGS
        ));
    }
    Ok(Tuning {
        ship_omega,
        model_omega,
        tank_scale,
        depth,
        ship_depth: depth * tank_scale,
        omega_1: crate::geometry::sloshing_frequency(1, breadth, depth),
        deep_water_limit: (crate::GRAVITY * PI / breadth).sqrt(),
        notes,
    })
}

/// Frequencies of each short sweep of `tune_depths`, evenly spaced over
/// `DEPTH_SWEEP_RANGE` × √(C/I) (ship scale, simulated at × √λ).
pub const DEPTH_SWEEP_POINTS: usize = 7;

/// The range of each short sweep of `tune_depths`, as fractions of √(C/I).
pub const DEPTH_SWEEP_RANGE: (Real, Real) = (0.6, 1.4);

/// One depth of `tune_depths`.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthRow {
    /// The simulated tank's depth h (m).
    pub depth: Real,
    /// Its first linear sloshing frequency at the ship's scale (rad/s).
    pub ship_omega_1: Real,
    /// The largest roll with the tank over the study (rad) and its ω (rad/s, ship scale).
    pub peak_roll: Real,
    /// ω of that roll (rad/s, ship scale).
    pub peak_omega: Real,
    /// The sweep folder.
    pub folder: PathBuf,
}

/// `slosh tune --depths`: for each depth, a short sweep of the tank at the case's roll amplitude
/// (`DEPTH_SWEEP_POINTS` frequencies over `DEPTH_SWEEP_RANGE` × √(C/I), into `out/depth-<h>m`,
/// resumable like any sweep) and the frequency-domain ship response over it (`study`); the rows
/// in the order given, with the index of the one with the lowest peak roll.
pub fn tune_depths(
    case: &Case,
    ship: &ShipSection,
    depths: &[Real],
    out: &Path,
    observer: &dyn crate::sweep::SweepObserver,
) -> Result<(Vec<DepthRow>, usize), ShipError> {
    if depths.is_empty() {
        return Err(ShipError::Setting {
            name: "--depths",
            value: String::new(),
            allowed: "must list one or more depths (m), comma separated".into(),
        });
    }
    let scaling = ship.scaling();
    let natural = ship.natural_frequency();
    let omegas = crate::sweep::evenly_spaced(
        scaling.model_omega(DEPTH_SWEEP_RANGE.0 * natural),
        scaling.model_omega(DEPTH_SWEEP_RANGE.1 * natural),
        DEPTH_SWEEP_POINTS,
    );
    let mut cases = Vec::with_capacity(depths.len());
    for &depth in depths {
        let mut at_depth = case.clone();
        at_depth.liquid.depth = depth;
        at_depth.validate().map_err(|e| ShipError::Setting {
            name: "--depths",
            value: depth.to_string(),
            allowed: format!("each depth must make a valid case: {e}"),
        })?;
        cases.push(at_depth);
    }
    let mut rows = Vec::with_capacity(depths.len());
    for at_depth in &cases {
        let depth = at_depth.liquid.depth;
        let dir = out.join(format!("depth-{depth:.4}m"));
        let folder_error = |error: SweepError| ShipError::Sweep {
            folder: dir.display().to_string(),
            error,
        };
        {
            let folder = SweepFolder::open(&dir, at_depth).map_err(folder_error)?;
            crate::sweep::run_sweep(at_depth, &omegas, 1.0, &folder, false, &[], observer)
                .map_err(folder_error)?;
        }
        let loaded = load_sweeps(std::slice::from_ref(&dir), at_depth)?;
        let response = study(ship, &loaded.table, 201)?;
        let (_, (peak_omega, peak_roll)) = response.largest_rolls();
        rows.push(DepthRow {
            depth,
            ship_omega_1: scaling.ship_omega(at_depth.first_sloshing_frequency()),
            peak_roll,
            peak_omega,
            folder: dir,
        });
    }
    let best = (0..rows.len())
        .min_by(|&a, &b| rows[a].peak_roll.total_cmp(&rows[b].peak_roll))
        .expect("one or more depths");
    Ok((rows, best))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ship section with everything set, for the tests: I = 2e6 kg·m², C = 1.8e6 N·m/rad
    /// (ω_n ≈ 0.95 rad/s), B1 at 5% of critical.
    fn ship() -> ShipSection {
        let (inertia, restoring) = (2.0e6, 1.8e6);
        ShipSection::linear(
            inertia,
            0.05 * 2.0 * (inertia * restoring).sqrt(),
            restoring,
            4.0e4,
        )
    }

    fn no_tank(_: Real) -> (Complex, AmplitudeRange) {
        (Complex::ZERO, AmplitudeRange::Inside)
    }

    /// The analytic single-degree-of-freedom response: |Φ| = M/√((C − Iω²)² + (B1ω)²), lag
    /// atan2(B1ω, C − Iω²).
    fn analytic(ship: &ShipSection, omega: Real) -> (Real, Real) {
        let real = ship.restoring - ship.inertia * omega * omega;
        let imag = ship.linear_damping * omega;
        (ship.external_moment / real.hypot(imag), imag.atan2(real))
    }

    #[test]
    fn without_a_tank_the_response_is_the_analytic_one() {
        let s = ship();
        for omega in [0.1, 0.5, 0.9, s.natural_frequency(), 1.2, 3.0] {
            let r = solve_roll(&s, omega, &no_tank, 1.0);
            let (amplitude, lag) = analytic(&s, omega);
            // 1e-9: the brief's bound; the solve is a complex division, exact to ~1e-15.
            assert!(r.converged);
            assert!(
                (r.amplitude() / amplitude - 1.0).abs() < 1e-9,
                "ω = {omega}"
            );
            assert!(
                (r.phase_lag() - lag).abs() < 1e-9 * lag.abs().max(1.0),
                "ω = {omega}"
            );
        }
    }

    #[test]
    fn a_quadratic_damping_fixed_point_is_self_consistent() {
        let mut s = ship();
        s.quadratic_damping = 5.0e6;
        let omega = s.natural_frequency();
        let r = solve_roll(&s, omega, &no_tank, 0.01);
        assert!(r.converged, "{} iterations", r.iterations);
        // B_eq evaluated at the roll it produces gives that roll back: |M/Z(|Φ|)| = |Φ|.
        let a = r.amplitude();
        let again = s.external_moment / s.impedance(omega, a, Complex::ZERO).abs();
        // 1e-9: the iteration stops at a relative change of 1e-12.
        assert!((again / a - 1.0).abs() < 1e-9, "{again} vs {a}");
        // The same fixed point from the other side: the moment that gives a chosen amplitude
        // a* through B_eq(a*) is answered by a*.
        let chosen = 0.2;
        s.external_moment = chosen * s.impedance(omega, chosen, Complex::ZERO).abs();
        let r = solve_roll(&s, omega, &no_tank, 0.01);
        assert!(r.converged);
        assert!(
            (r.amplitude() / chosen - 1.0).abs() < 1e-9,
            "{}",
            r.amplitude()
        );
        // The damping is larger than B1 alone, so the roll is smaller than the linear one.
        assert!(r.amplitude() < analytic(&s, omega).0);
    }

    #[test]
    fn a_coulomb_friction_fixed_point_is_self_consistent() {
        let mut s = ship();
        let omega = 0.8;
        let chosen = 0.1;
        s.friction = 2.0e3;
        s.external_moment = chosen * s.impedance(omega, chosen, Complex::ZERO).abs();
        s.validate().unwrap();
        let r = solve_roll(&s, omega, &no_tank, 1.0);
        assert!(r.converged);
        // 1e-9: as above.
        assert!(
            (r.amplitude() / chosen - 1.0).abs() < 1e-9,
            "{}",
            r.amplitude()
        );
        // Den Hartog's closed form for the same equivalent damping: with Z0 = R + iX the
        // linear impedance, (aR)² + (aX + 4Kf/π)² = M².
        let z0 = Complex::new(
            s.restoring - s.inertia * omega * omega,
            s.linear_damping * omega,
        );
        let c = 4.0 * s.friction / PI;
        let lhs = (chosen * z0.re).powi(2) + (chosen * z0.im + c).powi(2);
        assert!((lhs / s.external_moment.powi(2) - 1.0).abs() < 1e-9);
    }

    /// A synthetic tank: a damped oscillator of the moment per radian,
    /// K(ω) = K0 ω1²/(ω1² − ω² + 2iζω1ω), written as the in-phase and counteracting parts a
    /// sweep stores (amplitude K0 ω1² θa/|ω1² − ω² + 2iζω1ω|, lag atan2(2ζω1ω, ω1² − ω²)).
    fn synthetic_sweep(roll_amplitude: Real, k0: Real, omegas: &[Real]) -> AmplitudeSweep {
        let (omega_1, zeta) = (2.65, 0.2);
        let points = omegas
            .iter()
            .map(|&omega| {
                let real = omega_1 * omega_1 - omega * omega;
                let imag = 2.0 * zeta * omega_1 * omega;
                let gain = k0 * omega_1 * omega_1 / real.hypot(imag);
                let lag = imag.atan2(real);
                let amplitude = gain * roll_amplitude;
                TankPoint {
                    omega,
                    in_phase_nm: amplitude * lag.cos(),
                    counteracting_nm: amplitude * lag.sin(),
                }
            })
            .collect();
        AmplitudeSweep {
            roll_amplitude,
            points,
            source: format!("synthetic {roll_amplitude}"),
        }
    }

    #[test]
    fn the_tank_moment_tends_to_the_quasi_static_one_at_low_frequency() {
        let k0 = 3.0;
        let omegas: Vec<Real> = (0..40).map(|k| 0.02 + 0.2 * k as Real).collect();
        let table = TankTable::new(vec![synthetic_sweep(0.1, k0, &omegas)]).unwrap();
        let mut previous = Real::INFINITY;
        for omega in [0.4, 0.2, 0.1, 0.05, 0.02] {
            let (k, range) = table.per_radian(omega, 0.1).unwrap();
            assert_eq!(range, AmplitudeRange::Inside);
            let distance = (k - Complex::new(k0, 0.0)).abs();
            assert!(distance < previous, "ω = {omega}: {distance}");
            previous = distance;
            // The counteracting part is positive: Im K < 0 in this convention.
            assert!(k.im < 0.0);
        }
        // At the lowest ω: the oscillator's own deviation 2ζω/ω1 = 3e-3 of K0, plus nothing
        // from the interpolation (a swept point); 5e-3 bounds it.
        assert!(previous < 5e-3 * k0, "{previous}");
        assert!(
            table.per_radian(0.01, 0.1).is_none(),
            "no extrapolation below the sweep"
        );
        assert!(table.per_radian(8.0, 0.1).is_none(), "nor above it");
    }

    #[test]
    fn the_table_interpolates_in_amplitude_and_clamps_outside() {
        let omegas = [1.0, 2.0, 3.0];
        let table = TankTable::new(vec![
            synthetic_sweep(0.1, 4.0, &omegas),
            synthetic_sweep(0.05, 2.0, &omegas),
        ])
        .unwrap();
        let at = |a: Real| table.per_radian(1.5, a).unwrap();
        let (low, high) = (at(0.05).0, at(0.1).0);
        let (middle, range) = at(0.075);
        assert_eq!(range, AmplitudeRange::Inside);
        // Linear in θa, so the midpoint is the mean (to rounding).
        assert!((middle - (low + high).scale(0.5)).abs() < 1e-12 * high.abs());
        assert_eq!(at(0.01), (low, AmplitudeRange::Below));
        assert_eq!(at(0.3), (high, AmplitudeRange::Above));
        // Linear in ω between swept points.
        let w = |omega: Real| table.per_radian(omega, 0.05).unwrap().0;
        let mean = (w(1.0) + w(2.0)).scale(0.5);
        assert!((w(1.5) - mean).abs() < 1e-12 * mean.abs());
        // Two sweeps at one amplitude are refused, naming both.
        let error = TankTable::new(vec![
            synthetic_sweep(0.1, 4.0, &omegas),
            synthetic_sweep(0.1, 2.0, &omegas),
        ])
        .unwrap_err()
        .to_string();
        assert!(
            error.contains("synthetic 0.1") && error.contains("both"),
            "{error}"
        );
    }

    #[test]
    fn the_sign_of_k_follows_the_conventions() {
        // θ = θa sin ωt, M = A sin(ωt − φ): sample both and project on e^{iωt} with the
        // imaginary-part convention, Φ ∝ ∫ f(t) (sin ωt + i cos ωt) dt; K is M's over θ's.
        let (theta_a, amplitude, lag) = (0.1, 2.0, 60.0_f64.to_radians());
        let n = 4096;
        let project = |f: &dyn Fn(Real) -> Real| {
            (0..n).fold(Complex::ZERO, |sum, k| {
                let s = 2.0 * PI * (k as Real + 0.5) / n as Real;
                sum + Complex::new(s.sin(), s.cos()).scale(f(s))
            })
        };
        let theta = project(&|s| theta_a * s.sin());
        let moment = project(&|s| amplitude * (s - lag).sin());
        let measured = moment * theta.recip();
        let k = moment_per_radian(amplitude * lag.cos(), amplitude * lag.sin(), theta_a);
        // Midpoint rule on a sinusoid: exact to rounding.
        assert!(
            (measured - k).abs() < 1e-12 * k.abs(),
            "{measured:?} vs {k:?}"
        );
        assert!(
            k.im < 0.0,
            "a lag between 0 and 180° has a negative imaginary part"
        );
    }

    #[test]
    fn a_counteracting_moment_damps_the_resonance() {
        let s = ship();
        let omega = s.natural_frequency();
        let theta_a = 0.05;
        // A tank moment of 1e4 N·m lagging the roll by 90°: purely counteracting.
        let k = moment_per_radian(0.0, 1.0e4, theta_a);
        let with = solve_roll(&s, omega, &|_| (k, AmplitudeRange::Inside), 0.05);
        let without = solve_roll(&s, omega, &no_tank, 0.05);
        assert!(with.amplitude() < without.amplitude());
        // It acts as the damping Q/(ω θa) added to B1, so the roll equals the analytic one
        // with that damping (1e-9: a complex division).
        let mut damped = s.clone();
        damped.linear_damping += 1.0e4 / (omega * theta_a);
        let (expected, _) = analytic(&damped, omega);
        assert!((with.amplitude() / expected - 1.0).abs() < 1e-9);
        // And a moment in phase with the roll lowers the restoring moment: the natural
        // frequency drops, so below √(C/I) the roll grows.
        let k = moment_per_radian(0.2 * s.restoring * theta_a, 0.0, theta_a);
        let below = 0.9 * omega;
        let with = solve_roll(&s, below, &|_| (k, AmplitudeRange::Inside), 0.05);
        let without = solve_roll(&s, below, &no_tank, 0.05);
        assert!(with.amplitude() > without.amplitude());
    }

    #[test]
    fn froude_scaling_moves_the_tank_to_the_ship() {
        let mut s = ship();
        s.tank_scale = 9.0;
        s.tanks = 2;
        let omegas: Vec<Real> = (1..=10).map(|k| 0.5 * k as Real).collect();
        let table = TankTable::new(vec![synthetic_sweep(0.1, 3.0, &omegas)]).unwrap();
        let study = study(&s, &table, 11).unwrap();
        // Frequencies / √λ = / 3; the ship-scale range maps back onto the swept one.
        assert!((study.omega_range.0 - 0.5 / 3.0).abs() < 1e-15);
        assert!((study.omega_range.1 - 5.0 / 3.0).abs() < 1e-15);
        for r in &study.rows {
            assert!((r.model_omega - 3.0 * r.omega).abs() < 1e-12);
            let (k, _) = table
                .per_radian(r.model_omega, r.with_tank.amplitude_used)
                .unwrap();
            // Moments × tanks λ⁴ = 2 × 9⁴.
            let expected = k.scale(2.0 * 9.0_f64.powi(4));
            assert!((r.with_tank.tank - expected).abs() < 1e-12 * expected.abs());
        }
        assert_eq!(study.rows.len(), 11);
    }

    #[test]
    fn the_study_flags_rolls_outside_the_swept_amplitudes() {
        let s = ship();
        let omegas: Vec<Real> = (1..=10).map(|k| 0.3 * k as Real).collect();
        // Swept at 0.5° and 1°; M_ext = 4e4 N·m rolls the ship by far more near √(C/I).
        let table = TankTable::new(vec![
            synthetic_sweep(0.5_f64.to_radians(), 3.0e4, &omegas),
            synthetic_sweep(1.0_f64.to_radians(), 3.0e4, &omegas),
        ])
        .unwrap();
        let study = study(&s, &table, 50).unwrap();
        let mut flagged = 0;
        for r in &study.rows {
            let a = r.with_tank.amplitude();
            let expected = if a > 1.0_f64.to_radians() * (1.0 + 1e-9) {
                AmplitudeRange::Above
            } else if a < 0.5_f64.to_radians() * (1.0 - 1e-9) {
                AmplitudeRange::Below
            } else {
                AmplitudeRange::Inside
            };
            assert_eq!(r.with_tank.range, expected, "ω = {}, a = {a}", r.omega);
            flagged += (expected != AmplitudeRange::Inside) as usize;
        }
        assert!(flagged > 0);
        let warnings = study.warnings().join("\n");
        assert!(warnings.contains("clamped"), "{warnings}");
        let csv = study.to_csv();
        assert_eq!(csv.lines().count(), 51);
        assert_eq!(
            csv.lines()
                .skip(1)
                .filter(|l| !l.ends_with(",inside"))
                .count(),
            flagged
        );
    }

    #[test]
    fn tuning_inverts_the_first_sloshing_frequency() {
        // The paper's tank: ω_1 = 2.653 rad/s at 3 cm (conventions).
        let case = Case::paper();
        let t = tune(&case, 2.653).unwrap();
        // 1%: the brief's bound; 2.653 is ω_1(0.03 m) rounded to 4 digits (about 2e-4 in h).
        assert!((t.depth / 0.03 - 1.0).abs() < 0.01, "{}", t.depth);
        for omega in [0.5, 1.0, 2.0, 3.0, 3.8] {
            let h = depth_for_frequency(0.64, omega).unwrap();
            let back = crate::geometry::sloshing_frequency(1, 0.64, h);
            // 1e-12: atanh and tanh are inverse to rounding at these arguments (below 0.93).
            assert!((back / omega - 1.0).abs() < 1e-12, "{omega}: {back}");
        }
        let limit = (crate::GRAVITY * PI / 0.64).sqrt();
        // Just above the limit (at it, √ and ² round either way; tune then refuses the depth).
        let error = depth_for_frequency(0.64, limit * (1.0 + 1e-9))
            .unwrap_err()
            .to_string();
        assert!(error.contains("deep-water limit"), "{error}");
        // With λ the model tank is tuned to W √λ, and the ship tank is λ h deep.
        let mut scaled = Case::paper();
        let mut s = ship();
        s.tank_scale = 10.0;
        scaled.ship = Some(s);
        let t = tune(&scaled, 2.653 / 10.0_f64.sqrt()).unwrap();
        assert!((t.model_omega - 2.653).abs() < 1e-12);
        assert!((t.depth / 0.03 - 1.0).abs() < 0.01);
        assert!((t.ship_depth - 10.0 * t.depth).abs() < 1e-15);
        // A depth above the tank's height is refused.
        // ω_1 = 5.36 rad/s at the full height 0.14 m; 6 rad/s needs about 0.2 m.
        let error = tune(&case, 6.0).unwrap_err().to_string();
        assert!(error.contains("tank.height"), "{error}");
    }

    #[test]
    fn the_ship_section_does_not_change_the_fingerprint() {
        let plain = Case::paper();
        let mut with_ship = plain.clone();
        with_ship.ship = Some(ship());
        with_ship.validate().unwrap();
        assert_eq!(plain.fingerprint(), with_ship.fingerprint());
        // It is kept in the TOML, though, and read back.
        let back = Case::from_toml(&with_ship.to_toml()).unwrap();
        assert_eq!(back.ship, with_ship.ship);
        assert!(!plain.to_toml().contains("[ship]"));
    }

    #[test]
    fn bad_ship_fields_are_named() {
        for (field, value) in [
            ("inertia_kgm2", -1.0),
            ("inertia_kgm2", Real::NAN),
            ("linear_damping_Nms", 0.0),
            ("restoring_Nm_per_rad", Real::INFINITY),
            ("external_moment_Nm", -5.0),
            ("tank_scale", 0.0),
            ("quadratic_damping_Nms2", -1.0),
            ("friction_Nm", 1e9),
        ] {
            let mut s = ship();
            match field {
                "inertia_kgm2" => s.inertia = value,
                "linear_damping_Nms" => s.linear_damping = value,
                "restoring_Nm_per_rad" => s.restoring = value,
                "external_moment_Nm" => s.external_moment = value,
                "tank_scale" => s.tank_scale = value,
                "quadratic_damping_Nms2" => s.quadratic_damping = value,
                _ => s.friction = value,
            }
            let error = s.validate().unwrap_err().to_string();
            assert!(
                error.contains(&format!("ship.{field}")) && error.contains(&format!("{value}")),
                "{field} = {value}: {error}"
            );
        }
        let mut s = ship();
        s.tanks = 0;
        assert!(s.validate().unwrap_err().to_string().contains("ship.tanks"));
    }
}
