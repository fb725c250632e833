//! Case files (TOML): every parameter of a run, the paper's case as the embedded default, and
//! validation that names the field, the value and what is allowed.

pub mod vessel;

use crate::geometry::TankShape;
use crate::motion::Dof;
use crate::Real;
use serde::{Deserialize, Serialize};

/// The paper's case (Delorme et al., section 2), embedded as the default.
pub const DEFAULT_CASE_TOML: &str = include_str!("../cases/paper.toml");

/// A case as written in a TOML file. Unknown keys are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Tank geometry and roll axis.
    pub tank: TankSection,
    /// Liquid filling.
    pub liquid: LiquidSection,
    /// SPH discretisation and model constants.
    pub sph: SphSection,
    /// Prescribed roll.
    pub motion: MotionSection,
    /// Run control and output.
    #[serde(default)]
    pub run: RunSection,
    /// Free-surface elevation gauges: vertical lines fixed to the tank.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gauges: Vec<GaugeSection>,
    /// Pressure probes: points fixed to the tank.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeSection>,
    /// The ship (or test rig) carrying the tank, for `slosh ship` and `slosh tune`; a sweep's
    /// results do not depend on it (it is left out of the fingerprint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<vessel::ShipSection>,
    /// The motion table named by `motion.table`, read by `Case::load` (not part of the TOML).
    #[serde(skip)]
    pub motion_table: Option<crate::motion::MotionTable>,
    /// The motion table's CSV text as read, so that a stored case carries its table beside it
    /// and the fingerprint covers the table's contents, not only its file name.
    #[serde(skip)]
    pub motion_table_csv: Option<String>,
}

/// File name of the motion table stored beside a case written into an output folder.
pub const STORED_TABLE_NAME: &str = "motion_table.csv";

/// Largest liquid density accepted (kg/m³): above mercury's 13 546 with margin; a larger value
/// is a typing error, and the pressures it gives overflow the time-step criteria.
pub const MAX_DENSITY: Real = 25_000.0;

/// Largest numerical sound speed accepted (m/s): above water's physical 1 480 m/s a weakly
/// compressible model gains nothing, and the step count grows with c_s.
pub const MAX_SOUND_SPEED: Real = 2_000.0;

/// Largest δ of `sph.density_diffusion` accepted. The term diffuses density with a coefficient
/// of the order of δ h c_s, so an explicit step Δt ≈ h/c_s (Δt_2) has a diffusion number of
/// about δ: above 1 it is no longer a small correction and the explicit update is unstable.
/// δ-SPH uses 0.1 (Molteni & Colagrossi 2009; Antuono et al. 2010).
pub const MAX_DENSITY_DIFFUSION: Real = 1.0;

/// Largest A of `sph.particle_shifting` accepted. A particle displaced by ε from its site in a
/// square lattice is shifted back by about 0.81 A ε per step (cubic spline, h = 1.3 dp;
/// `sph::shifting`): above A ≈ 2.5 the shift overshoots and grows; at 1 it already removes most
/// of a displacement in one step, no longer a small correction.
pub const MAX_PARTICLE_SHIFTING: Real = 1.0;

/// Largest |`tank.bottom_above_axis`| accepted, in units of the tank's larger side: further off
/// the axis the rotation's accelerations, not the liquid, set every number.
pub const MAX_AXIS_DISTANCE_IN_TANK_SIZES: Real = 50.0;

/// Most particles (fluid and boundary) a case may have: 2D runs beyond this do not fit any
/// machine this tool targets (about 1 KiB of memory per particle).
pub const MAX_PARTICLES: Real = 5.0e7;

/// Largest total roll angle (degrees) of heel, harmonic roll and table together.
pub const MAX_ROLL_DEG: Real = 45.0;

/// A free-surface elevation gauge: the vertical line x = `x` of tank coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaugeSection {
    /// Name, used in the output column `gauge_<name>_m`.
    pub name: String,
    /// Tank x coordinate of the line (m).
    pub x: Real,
}

/// A pressure probe at the tank point (x, y) (m, tank coordinates).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSection {
    /// Name, used in the output column `probe_<name>_Pa`.
    pub name: String,
    /// Tank x (m).
    pub x: Real,
    /// Tank y (m).
    pub y: Real,
}

/// An extra harmonic component of the motion, a·sin(ωt + φ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicSection {
    /// `roll` (amplitude in degrees), `sway` or `heave` (amplitude in m).
    pub dof: Dof,
    /// Amplitude a (degrees for roll, m for sway and heave).
    pub amplitude: Real,
    /// ω (rad/s).
    pub omega: Real,
    /// φ (degrees).
    #[serde(default)]
    pub phase_deg: Real,
}

/// Rectangular tank, in metres; tank coordinates have their origin on the roll axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSection {
    /// Breadth B (m), along x.
    pub breadth: Real,
    /// Height H (m), along y.
    pub height: Real,
    /// Out-of-plane width w (m): the tank moment is the 2D moment times w.
    pub width: Real,
    /// No top wall (e.g. a dam-break tank); particles may rise above the tank height.
    #[serde(default)]
    pub open_top: bool,
    /// Distance d from the roll axis up to the tank bottom (m); negative puts the axis above it.
    pub bottom_above_axis: Real,
    /// Horizontal distance e from the roll axis to the tank's centreline (m), positive when the
    /// tank sits to the right (+x) of the axis (default 0: the tank straddles the axis). The
    /// roll carries the tank round the axis; moments are about the axis.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub lateral_offset: Real,
}

/// Liquid at rest before the motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiquidSection {
    /// Still-water depth h (m).
    pub depth: Real,
    /// Reference density ρ0 (kg/m³).
    pub density: Real,
    /// The liquid as a union of rectangles [x0, y0, x1, y1] (m), measured from the tank's inner
    /// bottom-left corner (e.g. a dam-break column); when absent, a layer of `depth`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regions: Option<Vec<[Real; 4]>>,
}

/// SPH discretisation (paper section 3) and model constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphSection {
    /// Initial fluid particle spacing dp (m).
    pub particle_spacing: Real,
    /// Smoothing length over particle spacing, h/dp; when absent the kernel's default
    /// (`KernelShape::default_smoothing_ratio`: 1.3 for the cubic spline, as the conventions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing_ratio: Option<Real>,
    /// The kernel function W (`"cubic-spline"`, the paper's and the default, or
    /// `"wendland-c2"`, Wendland 1995), both with support 2h.
    #[serde(default, skip_serializing_if = "is_default_kernel")]
    pub kernel: crate::sph::kernel::KernelShape,
    /// Numerical sound speed c_s (m/s), eq. (8).
    pub sound_speed: Real,
    /// Artificial viscosity α, eq. (6).
    #[serde(default = "default_alpha")]
    pub viscosity_alpha: Real,
    /// Boundary force coefficient: f = coefficient × c_s², eq. (9) (paper: 0.01).
    #[serde(default = "default_boundary_coefficient")]
    pub boundary_force_coefficient: Real,
    /// Target spacing Δp of the boundary particles along the walls (m), eq. (11).
    pub boundary_spacing: Real,
    /// Where the boundary particles sit (see `BoundaryPlacement`).
    #[serde(default)]
    pub boundary_placement: BoundaryPlacement,
    /// The wall model (see `WallKind`): `"repulsive"` (the default, the paper's eqs. 9-11) or
    /// `"dummy"` (layers of dummy particles after Adami, Hu & Adams 2012, J. Comput. Phys.
    /// 231, 7057-7075; also spelled `"adami2012"`). Left out of the TOML when it is the
    /// default, so that the existing cases keep their text and fingerprint.
    #[serde(default, skip_serializing_if = "WallKind::is_repulsive")]
    pub walls: WallKind,
    /// The slip condition of the dummy walls (see `WallSlip`): `"free"` (the default: only the
    /// normal relative velocity enters the artificial viscosity) or `"no-slip"` (the wall's
    /// velocity in the viscosity is ṽ_w = 2 v_w − v̂_w, v̂_w the Shepard average of the fluid
    /// velocities, Adami, Hu & Adams 2012, J. Comput. Phys. 231, 7057-7075, eqs. 22-23).
    /// Only with `walls = "dummy"`: the repulsive walls have no viscous term, and a case asking
    /// them for no-slip is refused. Left out of the TOML when it is the default, so that the
    /// existing cases keep their text and fingerprint.
    #[serde(default, skip_serializing_if = "WallSlip::is_free")]
    pub wall_slip: WallSlip,
    /// The form of the dummy walls' pressure term (see `WallPressureForce`): `"central"`
    /// (the default: along the pair's line, Adami, Hu & Adams 2012 eq. 5) or `"smooth"` (ours:
    /// along the wall the difference form of the pair term, so that a uniform pressure pushes
    /// only along the wall's normal, without the sideways pull of the band's lattice that makes
    /// a liquid stick to the wall; docs/fidelity.md).
    /// Only with `walls = "dummy"`: the repulsive walls push along their normal already. Left
    /// out of the TOML when it is the default, so that the existing cases keep their text and
    /// fingerprint.
    #[serde(default, skip_serializing_if = "WallPressureForce::is_central")]
    pub wall_pressure_force: WallPressureForce,
    /// δ of the δ-SPH density diffusion in the continuity equation (Molteni & Colagrossi 2009,
    /// Comput. Phys. Commun. 180, 861-872: D_a = δ h c_s Σ_b ψ_ab·∇_a W_ab V_b, fluid pairs
    /// only; `sph::diffusion`); 0.1 is their value. Absent or 0: off, the paper's eq. (4)
    /// alone (the default for now; left out of the TOML when 0, so that the existing cases
    /// keep their text and fingerprint). At most `MAX_DENSITY_DIFFUSION`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub density_diffusion: Real,
    /// Whether the density diffusion leaves the hydrostatic density profile alone: ψ_ab takes
    /// the pair's hydrostatic density difference from the Tait equation off, as Fourtakas et
    /// al. 2019 (Comput. Fluids 190, 346-361) do. Default true; false is Molteni &
    /// Colagrossi's term as published, which diffuses a still column's density profile away.
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub density_diffusion_hydrostatic: bool,
    /// A of the particle shift δr_i = −A h² ∇C_i applied once per step before the drift
    /// (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231, 1499-1523, with D = A h²; their
    /// free-surface rule; `sph::shifting`), the density corrected by δr·∇ρ. Absent or 0: off,
    /// the paper's model (left out of the TOML when 0, so that the existing cases keep their
    /// text and fingerprint). At most `MAX_PARTICLE_SHIFTING`; leap-frog only.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub particle_shifting: Real,
    /// Time integration scheme (see `Integrator`).
    #[serde(default)]
    pub integrator: Integrator,
    /// Factor C on the viscous (Courant) time-step criterion Δt_2 = C·2h/(c_s(2+α)); the paper
    /// prints none (C = 1). When absent: 1 for the leap-frog, 0.25 for the predictor-corrector,
    /// which amplifies acoustic modes by about 1 + (c k Δt)⁴/8 per step (see README).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub courant_factor: Option<Real>,
}

/// Where the repulsive boundary particles are placed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundaryPlacement {
    /// One wall gap δ outside the walls, δ = standoff − dp/2 with the standoff where the
    /// repulsion of eq. (9) carries the bottom's hydrostatic load: the liquid then fills the
    /// tank as drawn (its edge particles dp/2 from the walls), instead of a tank shrunk by δ.
    #[default]
    Offset,
    /// On the walls, as in the paper: the liquid keeps a gap δ from every wall.
    OnWall,
}

/// The wall model of a case (`sph.walls`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallKind {
    /// The paper's walls (eqs. 9-11, Monaghan & Kos 1999): one row of boundary particles on
    /// each wall repelling the liquid along its normal, outside the continuity and momentum
    /// sums; `boundary_spacing`, `boundary_force_coefficient` and `boundary_placement` set it.
    #[default]
    Repulsive,
    /// Dummy particles after Adami, Hu & Adams 2012: layers of wall particles on the fluid's
    /// lattice (spacing dp) filling the kernel support behind every wall, corners included,
    /// with the pressure extrapolated from the liquid (their eq. 27) including the tank's
    /// acceleration. They take part in the continuity and momentum sums; the liquid fills the
    /// tank as drawn, dp/2 from the walls. `boundary_spacing`, `boundary_force_coefficient`
    /// and the "offset" placement do not apply to them (`boundary_placement = "on-wall"`,
    /// which asks for the paper's gap, is refused).
    #[serde(alias = "adami2012")]
    Dummy,
}

impl WallKind {
    /// The case-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            WallKind::Repulsive => "repulsive",
            WallKind::Dummy => "dummy",
        }
    }

    /// How figure legends name the model.
    pub fn description(self) -> &'static str {
        match self {
            WallKind::Repulsive => "repulsive walls (the paper's)",
            WallKind::Dummy => "dummy walls",
        }
    }

    /// Whether this is the default, the paper's repulsive walls.
    pub fn is_repulsive(&self) -> bool {
        *self == WallKind::Repulsive
    }

    /// Every model, in the order the benchmark and the docs list them.
    pub const ALL: [WallKind; 2] = [WallKind::Repulsive, WallKind::Dummy];
}

impl std::str::FromStr for WallKind {
    type Err = String;

    /// The case-file spellings (`adami2012` for `dummy` too), for the command line.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "repulsive" => Ok(WallKind::Repulsive),
            "dummy" | "adami2012" => Ok(WallKind::Dummy),
            other => Err(format!(
                "unknown wall model `{other}`: repulsive or dummy (adami2012)"
            )),
        }
    }
}

pub use crate::sph::rates::WallPressureForce;
pub use crate::sph::viscosity::WallSlip;

/// How the particles are advanced in time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Kick-drift-kick leap-frog with the density drifted by the half-step velocities: one
    /// force evaluation per step, stable at the paper's full Δt_2.
    #[default]
    Leapfrog,
    /// The conventions' predictor-corrector (Monaghan 1989, Gray 2001): two evaluations per
    /// step, stable only at a fraction of Δt_2.
    PredictorCorrector,
}

impl Integrator {
    /// The case-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Leapfrog => "leapfrog",
            Integrator::PredictorCorrector => "predictor-corrector",
        }
    }

    /// The default factor on Δt_2 for this scheme.
    pub fn default_courant_factor(self) -> Real {
        match self {
            Integrator::Leapfrog => 1.0,
            Integrator::PredictorCorrector => 0.25,
        }
    }
}

/// Model choices laid over a case's own (`slosh validate` and `slosh bench`: `--walls --kernel
/// --smoothing-ratio --diffusion --wall-pressure-force`), to set the models side by side; None
/// keeps the case's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModelOverride {
    /// `sph.walls`.
    pub walls: Option<WallKind>,
    /// `sph.kernel`, at its default h/dp unless `smoothing_ratio` is given.
    pub kernel: Option<crate::sph::kernel::KernelShape>,
    /// `sph.smoothing_ratio` (h/dp).
    pub smoothing_ratio: Option<Real>,
    /// `sph.density_diffusion` (δ).
    pub density_diffusion: Option<Real>,
    /// `sph.wall_pressure_force` (dummy walls).
    pub wall_pressure_force: Option<WallPressureForce>,
}

impl ModelOverride {
    /// Lays the choices over `sph`.
    pub fn apply(&self, sph: &mut SphSection) {
        if let Some(walls) = self.walls {
            sph.walls = walls;
        }
        if let Some(kernel) = self.kernel {
            // At the kernel's own default h/dp unless the override names one.
            sph.kernel = kernel;
            sph.smoothing_ratio = None;
        }
        if let Some(ratio) = self.smoothing_ratio {
            sph.smoothing_ratio = Some(ratio);
        }
        if let Some(delta) = self.density_diffusion {
            sph.density_diffusion = delta;
        }
        if let Some(force) = self.wall_pressure_force {
            sph.wall_pressure_force = force;
        }
    }

    /// The overrides as the command-line flags that set them (" --walls dummy …"), empty when
    /// none.
    pub fn flags(&self) -> String {
        let mut flags = String::new();
        if let Some(w) = self.walls {
            flags += &format!(" --walls {}", w.name());
        }
        if let Some(k) = self.kernel {
            flags += &format!(" --kernel {}", k.name());
        }
        if let Some(r) = self.smoothing_ratio {
            flags += &format!(" --smoothing-ratio {r}");
        }
        if let Some(d) = self.density_diffusion {
            flags += &format!(" --diffusion {d}");
        }
        if let Some(f) = self.wall_pressure_force {
            flags += &format!(" --wall-pressure-force {}", f.name());
        }
        flags
    }
}

impl SphSection {
    /// h/dp in use: the case's, or the kernel's default.
    pub fn smoothing_ratio(&self) -> Real {
        self.smoothing_ratio
            .unwrap_or_else(|| self.kernel.default_smoothing_ratio())
    }

    /// The factor C on Δt_2 in use: the case's, or the integrator's default.
    pub fn time_step_factor(&self) -> Real {
        self.courant_factor
            .unwrap_or_else(|| self.integrator.default_courant_factor())
    }
}

fn is_default_kernel(kernel: &crate::sph::kernel::KernelShape) -> bool {
    *kernel == crate::sph::kernel::KernelShape::default()
}
fn is_zero(value: &Real) -> bool {
    *value == 0.0
}
fn is_true(value: &bool) -> bool {
    *value
}
fn default_true() -> bool {
    true
}
fn default_alpha() -> Real {
    0.02
}
fn default_boundary_coefficient() -> Real {
    0.01
}

/// Harmonic roll θ = θa sin(ωt) about the roll axis (conventions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSection {
    /// Static heel θ0 (degrees) about which the tank rolls (0 = upright); the liquid starts
    /// level in the heeled tank.
    #[serde(default)]
    pub heel_deg: Real,
    /// Roll amplitude θa (degrees).
    pub roll_amplitude_deg: Real,
    /// Roll frequency ω (rad/s).
    pub omega: Real,
    /// Smooth start: the amplitude ramps up over this many periods (0 = abrupt start).
    #[serde(default)]
    pub ramp_periods: Real,
    /// Periods simulated after the settling phase.
    pub periods: Real,
    /// Leading periods left out of the analysis as transient.
    pub transient_periods: Real,
    /// Extra harmonic components (sway, heave, roll), added to the roll above.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub harmonic: Vec<HarmonicSection>,
    /// A motion table (CSV `t_s,x_m,y_m,angle_deg`, path relative to the case file), added to
    /// the harmonic motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<String>,
}

/// Run control and output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Duration of the damped settling phase with the tank still (s), before the motion starts.
    #[serde(default = "default_settling_time")]
    pub settling_time: Real,
    /// Interval between rows of the time-series file (s); 0 writes every time step.
    /// The analysis always uses every time step.
    #[serde(default)]
    pub output_interval: Real,
    /// Interval between rows of `gauges.csv` (s), when the case has gauges or probes.
    #[serde(default = "default_probe_interval")]
    pub probe_interval: Real,
}

fn default_probe_interval() -> Real {
    1e-3
}

fn default_settling_time() -> Real {
    1.5
}

impl Default for RunSection {
    fn default() -> Self {
        Self {
            settling_time: default_settling_time(),
            output_interval: 0.0,
            probe_interval: default_probe_interval(),
        }
    }
}

/// A case file field that failed validation, with its value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// The TOML could not be parsed into a case (syntax, unknown key, missing key, wrong type).
    #[error("case file: {0}")]
    Parse(String),
    /// A field has a value outside its allowed range.
    #[error("case field `{field}` = {value}: {allowed}")]
    Invalid {
        /// Dotted name of the field, e.g. `liquid.depth`.
        field: &'static str,
        /// The offending value as written.
        value: String,
        /// What is allowed, possibly in terms of other fields.
        allowed: String,
    },
}

/// An optional model's coefficient `symbol` = `value` of `field`: finite, in [0, `max`] (0 = off);
/// the error names the field, the range and `source` (the published value or form).
fn coefficient_up_to(
    field: &'static str,
    value: Real,
    max: Real,
    symbol: &str,
    source: &str,
) -> Result<(), CaseError> {
    if value.is_finite() && (0.0..=max).contains(&value) {
        return Ok(());
    }
    Err(invalid(
        field,
        value,
        format!("must be a finite {symbol} in [0, {max}] (0 = off; {source})"),
    ))
}

pub(crate) fn invalid(field: &'static str, value: Real, allowed: impl Into<String>) -> CaseError {
    CaseError::Invalid {
        field,
        value: format!("{value}"),
        allowed: allowed.into(),
    }
}

pub(crate) fn positive(field: &'static str, value: Real) -> Result<(), CaseError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, value, "must be a positive finite number"))
    }
}

pub(crate) fn non_negative(field: &'static str, value: Real) -> Result<(), CaseError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, value, "must be a finite number ≥ 0"))
    }
}

/// The smallest number of particle spacings the liquid depth must span (a thinner layer has no
/// interior particle and no meaningful pressure).
pub const MIN_DEPTH_IN_SPACINGS: Real = 3.0;

impl Case {
    /// The embedded paper case.
    pub fn paper() -> Case {
        Case::from_toml(DEFAULT_CASE_TOML).expect("the embedded case is valid")
    }

    /// Reads, parses and validates a case file, with its motion table (relative to the file).
    pub fn load(path: &std::path::Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CaseError::Parse(format!("reading {}: {e}", path.display())))?;
        let mut case = Case::parse(&text)?;
        if let Some(table) = &case.motion.table {
            let table_path = path
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(table);
            let text = std::fs::read_to_string(&table_path).map_err(|e| CaseError::Invalid {
                field: "motion.table",
                value: table.clone(),
                allowed: format!(
                    "must name a readable CSV file ({}: {e})",
                    table_path.display()
                ),
            })?;
            let parsed =
                crate::motion::MotionTable::from_csv(&text).map_err(|e| CaseError::Invalid {
                    field: "motion.table",
                    value: table.clone(),
                    allowed: format!("must be a CSV of t_s,x_m,y_m,angle_deg: {e}"),
                })?;
            case.motion_table = Some(parsed);
            case.motion_table_csv = Some(text);
        }
        case.validate()?;
        Ok(case)
    }

    /// Parses and validates a case from TOML text (a case naming a motion table must be read
    /// with `Case::load`, which finds the table beside the file).
    pub fn from_toml(text: &str) -> Result<Case, CaseError> {
        let case = Case::parse(text)?;
        case.validate()?;
        Ok(case)
    }

    /// Parses TOML text into a case without validating it.
    fn parse(text: &str) -> Result<Case, CaseError> {
        toml::from_str(text).map_err(|e| CaseError::Parse(e.to_string()))
    }

    /// The case as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case always serialises")
    }

    /// Checks every field; the error names the first bad field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), CaseError> {
        let t = &self.tank;
        positive("tank.breadth", t.breadth)?;
        positive("tank.height", t.height)?;
        positive("tank.width", t.width)?;
        let axis_limit = MAX_AXIS_DISTANCE_IN_TANK_SIZES * t.breadth.max(t.height);
        if !(t.bottom_above_axis.is_finite() && t.bottom_above_axis.abs() <= axis_limit) {
            return Err(invalid(
                "tank.bottom_above_axis",
                t.bottom_above_axis,
                format!(
                    "must be a finite number of metres within {MAX_AXIS_DISTANCE_IN_TANK_SIZES} tank sizes of the axis, |d| ≤ {axis_limit}"
                ),
            ));
        }
        if !(t.lateral_offset.is_finite() && t.lateral_offset.abs() <= axis_limit) {
            return Err(invalid(
                "tank.lateral_offset",
                t.lateral_offset,
                format!(
                    "must be a finite number of metres within {MAX_AXIS_DISTANCE_IN_TANK_SIZES} tank sizes of the axis, |e| ≤ {axis_limit}"
                ),
            ));
        }
        let l = &self.liquid;
        positive("liquid.depth", l.depth)?;
        if l.depth >= t.height {
            return Err(invalid(
                "liquid.depth",
                l.depth,
                format!("must be below the tank height tank.height = {}", t.height),
            ));
        }
        positive("liquid.density", l.density)?;
        if l.density > MAX_DENSITY {
            return Err(invalid(
                "liquid.density",
                l.density,
                format!("must be at most {MAX_DENSITY} kg/m³ (mercury is 13 546)"),
            ));
        }
        let s = &self.sph;
        positive("sph.particle_spacing", s.particle_spacing)?;
        if s.particle_spacing * MIN_DEPTH_IN_SPACINGS > l.depth {
            return Err(invalid(
                "sph.particle_spacing",
                s.particle_spacing,
                format!(
                    "must be at most liquid.depth / {MIN_DEPTH_IN_SPACINGS} = {} so that the liquid is at least {MIN_DEPTH_IN_SPACINGS} particles deep",
                    l.depth / MIN_DEPTH_IN_SPACINGS
                ),
            ));
        }
        positive("sph.smoothing_ratio", s.smoothing_ratio())?;
        if !(1.0..=2.5).contains(&s.smoothing_ratio()) {
            return Err(invalid(
                "sph.smoothing_ratio",
                s.smoothing_ratio(),
                "must be between 1.0 and 2.5 (h/dp; 1.3 is usual)",
            ));
        }
        positive("sph.sound_speed", s.sound_speed)?;
        if s.sound_speed > MAX_SOUND_SPEED {
            return Err(invalid(
                "sph.sound_speed",
                s.sound_speed,
                format!(
                    "must be at most {MAX_SOUND_SPEED} m/s (water's physical sound speed is 1480 m/s; weakly compressible SPH uses about 10 times the largest flow speed)"
                ),
            ));
        }
        non_negative("sph.viscosity_alpha", s.viscosity_alpha)?;
        coefficient_up_to(
            "sph.density_diffusion",
            s.density_diffusion,
            MAX_DENSITY_DIFFUSION,
            "δ",
            "δ-SPH uses 0.1, Molteni & Colagrossi 2009",
        )?;
        coefficient_up_to(
            "sph.particle_shifting",
            s.particle_shifting,
            MAX_PARTICLE_SHIFTING,
            "A",
            "the shift is −A h² ∇C, Lind et al. 2012",
        )?;
        if s.particle_shifting > 0.0 && s.integrator != Integrator::Leapfrog {
            return Err(invalid(
                "sph.particle_shifting",
                s.particle_shifting,
                "is applied in the leap-frog's drift only: needs sph.integrator = \"leapfrog\"",
            ));
        }
        positive(
            "sph.boundary_force_coefficient",
            s.boundary_force_coefficient,
        )?;
        positive("sph.boundary_spacing", s.boundary_spacing)?;
        let factor = s.time_step_factor();
        if !(factor.is_finite() && factor > 0.0 && factor <= 1.0) {
            return Err(invalid(
                "sph.courant_factor",
                factor,
                "must be in (0, 1] (1 is the paper's criterion; the predictor-corrector needs about 0.25)",
            ));
        }
        let smoothing_length = s.particle_spacing * s.smoothing_ratio();
        if s.boundary_spacing > 2.0 * smoothing_length {
            return Err(invalid(
                "sph.boundary_spacing",
                s.boundary_spacing,
                format!(
                    "must be at most the kernel support 2h = {} m, or liquid leaks between boundary particles",
                    2.0 * smoothing_length
                ),
            ));
        }
        // The walls repel up to 2h from each side: a narrower tank has no interior left.
        if t.breadth < 10.0 * s.particle_spacing {
            return Err(invalid(
                "tank.breadth",
                t.breadth,
                format!(
                    "does not fit the resolution: must be at least 10 particle spacings ({} m)",
                    10.0 * s.particle_spacing
                ),
            ));
        }
        let (fluid, boundary) = self.estimated_particles();
        if fluid + boundary > MAX_PARTICLES {
            return Err(invalid(
                if fluid > boundary {
                    "sph.particle_spacing"
                } else {
                    "sph.boundary_spacing"
                },
                if fluid > boundary {
                    s.particle_spacing
                } else {
                    s.boundary_spacing
                },
                format!(
                    "gives about {fluid:.3e} fluid and {boundary:.3e} boundary particles, above the {MAX_PARTICLES:.0e} any machine can hold (about 1 KiB each)"
                ),
            ));
        }
        let m = &self.motion;
        if !(m.roll_amplitude_deg.is_finite() && m.roll_amplitude_deg.abs() < 45.0) {
            return Err(invalid(
                "motion.roll_amplitude_deg",
                m.roll_amplitude_deg,
                "must be a finite angle below 45 degrees",
            ));
        }
        if !(m.heel_deg.is_finite() && m.heel_deg.abs() + m.roll_amplitude_deg.abs() < 45.0) {
            return Err(invalid(
                "motion.heel_deg",
                m.heel_deg,
                "must be finite, with |heel| + |roll amplitude| below 45 degrees",
            ));
        }
        positive("motion.omega", m.omega)?;
        non_negative("motion.ramp_periods", m.ramp_periods)?;
        positive("motion.periods", m.periods)?;
        non_negative("motion.transient_periods", m.transient_periods)?;
        if m.transient_periods + 1.0 > m.periods + 1e-9 {
            return Err(invalid(
                "motion.transient_periods",
                m.transient_periods,
                format!(
                    "must leave at least one whole period to analyse: at most motion.periods − 1 = {}",
                    m.periods - 1.0
                ),
            ));
        }
        if m.ramp_periods > m.transient_periods + 1e-9 {
            return Err(invalid(
                "motion.ramp_periods",
                m.ramp_periods,
                format!(
                    "must not exceed motion.transient_periods = {}: the ramp is not a steady response",
                    m.transient_periods
                ),
            ));
        }
        non_negative("run.settling_time", self.run.settling_time)?;
        non_negative("run.output_interval", self.run.output_interval)?;
        positive("run.probe_interval", self.run.probe_interval)?;
        for h in &m.harmonic {
            if !(h.amplitude.is_finite() && h.phase_deg.is_finite()) {
                return Err(invalid(
                    "motion.harmonic.amplitude",
                    if h.amplitude.is_finite() {
                        h.phase_deg
                    } else {
                        h.amplitude
                    },
                    "amplitude and phase_deg must be finite",
                ));
            }
            if h.dof == Dof::Roll && h.amplitude.abs() >= 45.0 {
                return Err(invalid(
                    "motion.harmonic.amplitude",
                    h.amplitude,
                    "a roll component must stay below 45 degrees",
                ));
            }
            positive("motion.harmonic.omega", h.omega)?;
        }
        self.validate_regions()?;
        self.validate_table()?;
        match s.walls {
            WallKind::Repulsive => {
                if s.wall_slip != WallSlip::Free {
                    return Err(CaseError::Invalid {
                        field: "sph.wall_slip",
                        value: format!("\"{}\"", s.wall_slip.name()),
                        allowed: "must be \"free\" with sph.walls = \"repulsive\": the repulsive walls push the liquid along their normal only and have no viscous term to make a no-slip wall; use sph.walls = \"dummy\"".into(),
                    });
                }
                if s.wall_pressure_force != WallPressureForce::Central {
                    return Err(CaseError::Invalid {
                        field: "sph.wall_pressure_force",
                        value: format!("\"{}\"", s.wall_pressure_force.name()),
                        allowed: "must be \"central\" with sph.walls = \"repulsive\": it chooses the form of the dummy walls' pressure term, and the repulsive walls push along their normal only; use sph.walls = \"dummy\"".into(),
                    });
                }
                self.validate_repulsive_load()?
            }
            WallKind::Dummy => {
                if s.boundary_placement == BoundaryPlacement::OnWall {
                    return Err(CaseError::Invalid {
                        field: "sph.boundary_placement",
                        value: "\"on-wall\"".into(),
                        allowed: "must not be \"on-wall\" with sph.walls = \"dummy\": the dummy particles fill the kernel support behind the walls and the liquid fills the tank as drawn, without the repulsive walls' gap".into(),
                    });
                }
            }
        }
        validate_names("gauges.name", self.gauges.iter().map(|g| g.name.as_str()))?;
        validate_names("probes.name", self.probes.iter().map(|p| p.name.as_str()))?;
        for g in &self.gauges {
            if !(g.x.is_finite() && g.x.abs() < 0.5 * t.breadth) {
                return Err(invalid(
                    "gauges.x",
                    g.x,
                    format!(
                        "gauge `{}` must lie inside the tank, |x| < B/2 = {}",
                        g.name,
                        0.5 * t.breadth
                    ),
                ));
            }
        }
        for p in &self.probes {
            let inside_x = p.x.is_finite() && p.x.abs() <= 0.5 * t.breadth;
            let inside_y = p.y.is_finite()
                && p.y >= t.bottom_above_axis
                && p.y <= t.bottom_above_axis + t.height;
            if !inside_x || !inside_y {
                let value = if inside_x { p.y } else { p.x };
                return Err(invalid(
                    if inside_x { "probes.y" } else { "probes.x" },
                    value,
                    format!(
                        "probe `{}` must lie in the tank or on its walls: |x| ≤ {}, {} ≤ y ≤ {}",
                        p.name,
                        0.5 * t.breadth,
                        t.bottom_above_axis,
                        t.bottom_above_axis + t.height
                    ),
                ));
            }
        }
        if let Some(ship) = &self.ship {
            ship.validate()?;
        }
        Ok(())
    }

    /// A named motion table must be loaded (`Case::load`), end after t = 0 (a table that ends before the motion starts does nothing), and keep the
    /// total roll angle (heel, harmonic roll and table) below 45 degrees, as the harmonic roll.
    fn validate_table(&self) -> Result<(), CaseError> {
        let Some(name) = &self.motion.table else {
            return Ok(());
        };
        let Some(table) = &self.motion_table else {
            return Err(CaseError::Invalid {
                field: "motion.table",
                value: name.clone(),
                allowed: "names a file relative to the case file: read the case with Case::load (a case given as text cannot find it)".into(),
            });
        };
        let end = *table.times.last().expect("a table has two rows");
        if end <= 0.0 {
            return Err(CaseError::Invalid {
                field: "motion.table",
                value: name.clone(),
                allowed: format!(
                    "must reach past the start of the motion (t = 0 s): its last time is {end} s, so it would never move the tank"
                ),
            });
        }
        let m = &self.motion;
        let harmonic_roll: Real = m
            .harmonic
            .iter()
            .filter(|h| h.dof == Dof::Roll)
            .map(|h| h.amplitude.abs())
            .sum();
        let table_roll = table
            .angle
            .iter()
            .fold(0.0, |a: Real, v| a.max(v.abs()))
            .to_degrees();
        let total = m.heel_deg.abs() + m.roll_amplitude_deg.abs() + harmonic_roll + table_roll;
        if total >= MAX_ROLL_DEG {
            return Err(CaseError::Invalid {
                field: "motion.table",
                value: name.clone(),
                allowed: format!(
                    "its largest angle {table_roll:.3}° with the heel and harmonic roll makes {total:.3}°: the total roll must stay below {MAX_ROLL_DEG} degrees"
                ),
            });
        }
        Ok(())
    }

    /// The deepest still liquid of the case (m): the highest top of its rectangles
    /// (`liquid.regions`, upright), or the layer's depth; in a heeled tank, the height of the
    /// level above the lowest corner of the liquid's exact polygon (`geometry`).
    pub fn deepest_still_liquid(&self) -> Real {
        if let Some(regions) = &self.liquid.regions {
            return regions.iter().map(|r| r[3]).fold(0.0, Real::max);
        }
        if self.motion.heel_deg == 0.0 {
            return self.liquid.depth;
        }
        let polygon = self.tank_shape().liquid_polygon(
            self.motion.heel_deg.to_radians(),
            self.tank.breadth * self.liquid.depth,
        );
        let (low, high) = polygon
            .iter()
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), p| {
                (a.min(p[1]), b.max(p[1]))
            });
        high - low
    }

    /// The deepest still liquid (m) one row of repulsive boundary particles can carry: at the
    /// plateau of eq. (9), F_b = 2/3, the repulsion on a particle of the bottom row is
    /// (f/h)·(2/3) per unit of the tangential weights of eq. (11), which sum to one along a
    /// wall; it carries the weight of its column, g·depth/dp per unit mass, up to
    /// depth = (2/3)·f·dp/(g·h), f = coefficient·c_s². (The second row, beyond 2h/dp − 1 ≈ 1.6
    /// spacings, feels a little; at the plateau the profile's slope is zero, so a load at the
    /// limit has no stiffness left to hold it.)
    pub fn repulsive_depth_limit(&self) -> Real {
        let s = &self.sph;
        let f = s.boundary_force_coefficient * s.sound_speed * s.sound_speed;
        2.0 / 3.0 * f * s.particle_spacing / (crate::GRAVITY * self.smoothing_length())
    }

    /// The repulsive walls must carry the hydrostatic load of the deepest still liquid
    /// (`repulsive_depth_limit`); beyond it the bottom row is pushed through the wall (the set-up
    /// used to cap its standoff at the plateau silently).
    fn validate_repulsive_load(&self) -> Result<(), CaseError> {
        let (deepest, limit) = (self.deepest_still_liquid(), self.repulsive_depth_limit());
        if deepest > limit {
            return Err(invalid(
                "liquid.depth",
                deepest,
                format!(
                    "the still liquid {deepest:.4} m deep (the deepest point, heel and regions included) is deeper than the repulsive walls of eq. (9) can hold: one row carries at most (2/3)·f·dp/(g·h) = {limit:.4} m with f = sph.boundary_force_coefficient·c_s² = {:.4} m²/s², dp = {} m, h = {:.5} m; raise sph.sound_speed or sph.boundary_force_coefficient, or use sph.walls = \"dummy\"",
                    self.sph.boundary_force_coefficient * self.sph.sound_speed.powi(2),
                    self.sph.particle_spacing,
                    self.smoothing_length()
                ),
            ));
        }
        Ok(())
    }

    /// Liquid rectangles inside the tank, each at least three spacings in both directions.
    fn validate_regions(&self) -> Result<(), CaseError> {
        let Some(regions) = &self.liquid.regions else {
            return Ok(());
        };
        if self.motion.heel_deg != 0.0 {
            return Err(invalid(
                "motion.heel_deg",
                self.motion.heel_deg,
                "must be 0 when liquid.regions places the liquid (the rectangles are in the upright tank)",
            ));
        }
        if regions.is_empty() {
            return Err(CaseError::Invalid {
                field: "liquid.regions",
                value: "[]".into(),
                allowed: "must hold at least one rectangle [x0, y0, x1, y1]".into(),
            });
        }
        let dp = self.sph.particle_spacing;
        for r in regions {
            let [x0, y0, x1, y1] = *r;
            let fits = r.iter().all(|v| v.is_finite())
                && x0 >= 0.0
                && y0 >= 0.0
                && x1 <= self.tank.breadth
                && y1 <= self.tank.height
                && x1 - x0 >= MIN_DEPTH_IN_SPACINGS * dp
                && y1 - y0 >= MIN_DEPTH_IN_SPACINGS * dp;
            if !fits {
                return Err(CaseError::Invalid {
                    field: "liquid.regions",
                    value: format!("{r:?}"),
                    allowed: format!(
                        "each rectangle [x0, y0, x1, y1] must lie in 0 ≤ x ≤ {}, 0 ≤ y ≤ {} (from the inner bottom-left corner) and span at least {MIN_DEPTH_IN_SPACINGS} spacings each way",
                        self.tank.breadth, self.tank.height
                    ),
                });
            }
        }
        Ok(())
    }

    /// The tank shape in tank coordinates.
    pub fn tank_shape(&self) -> TankShape {
        TankShape {
            breadth: self.tank.breadth,
            height: self.tank.height,
            bottom_above_axis: self.tank.bottom_above_axis,
        }
    }

    /// Smoothing length h = (h/dp)·dp (m).
    pub fn smoothing_length(&self) -> Real {
        self.sph.particle_spacing * self.sph.smoothing_ratio()
    }

    /// The motion the moment's phase lag is measured against ("against the motion"): the roll
    /// when it has an amplitude, else `reference_component`'s (a sway or heave case), else the
    /// roll.
    pub fn phase_reference(&self) -> Dof {
        self.reference_component().map_or(Dof::Roll, |h| h.dof)
    }

    /// With no roll amplitude, the first harmonic component at the case's ω with one: the motion
    /// a sway or heave case is analysed against. None when the roll has an amplitude.
    pub fn reference_component(&self) -> Option<&HarmonicSection> {
        if self.motion.roll_amplitude_deg != 0.0 {
            return None;
        }
        self.motion
            .harmonic
            .iter()
            .find(|h| h.omega == self.motion.omega && h.amplitude != 0.0)
    }

    /// First-harmonic amplitude (N·m) of the tank moment if the liquid stayed at rest relative to
    /// the tank, against the case's phase reference: the static moment of the tilted tank under a
    /// roll θa sin ωt (the case's, or a harmonic roll component's); that of the apparent heel
    /// under a sway of amplitude A (acceleration A ω²); zero under heave, which leaves the liquid
    /// level. Exact from the geometry.
    pub fn quasi_static_amplitude(&self) -> Real {
        let shape = self.tank_shape();
        let area = self.tank.breadth * self.liquid.depth;
        let density = self.liquid.density;
        let per_width = match self.reference_component() {
            None => shape.quasi_static_amplitude(self.roll_amplitude(), area, density),
            Some(h) => match h.dof {
                Dof::Roll => shape.quasi_static_amplitude(h.amplitude.to_radians(), area, density),
                Dof::Sway => shape.quasi_static_sway_amplitude(
                    h.amplitude * h.omega * h.omega,
                    area,
                    density,
                ),
                Dof::Heave => 0.0,
            },
        };
        per_width * self.tank.width
    }

    /// The reference of a slow roll's first harmonic (N·m): the exact quasi-static moment
    /// (`quasi_static_amplitude`) times linear theory's dynamic factor K(ω)/K(0) of the liquid's
    /// small inertia (docs/linear_theory.md), 1.011 at a tenth of ω_1 in the paper's tank.
    pub fn slow_roll_reference_amplitude(&self) -> Real {
        let tank = self.linear_tank();
        let dynamic = tank.moment_per_radian(self.motion.omega) / tank.static_moment_per_radian();
        self.quasi_static_amplitude() * dynamic
    }

    /// The tank (and its liquid) of linear theory: `linear_theory::RectangularTank`.
    pub fn linear_tank(&self) -> crate::linear_theory::RectangularTank {
        crate::linear_theory::RectangularTank {
            breadth: self.tank.breadth,
            depth: self.liquid.depth,
            bottom_above_axis: self.tank.bottom_above_axis,
            lateral_offset: self.tank.lateral_offset,
            density: self.liquid.density,
        }
    }

    /// The linear potential-flow first harmonic of the tank moment (N·m, degrees) at the
    /// case's ω and roll amplitude (docs/linear_theory.md, eq. L8): for a pure harmonic roll
    /// about the upright only (no heel, no other component, no table), else None.
    pub fn linear_theory_response(&self) -> Option<(Real, Real)> {
        let m = &self.motion;
        let pure_roll =
            m.heel_deg == 0.0 && m.table.is_none() && m.harmonic.iter().all(|h| h.amplitude == 0.0);
        if !pure_roll || m.roll_amplitude_deg == 0.0 {
            return None;
        }
        let (amplitude, lag) = crate::linear_theory::first_harmonic(
            &self.linear_tank(),
            m.omega,
            self.roll_amplitude(),
        );
        Some((amplitude * self.tank.width, lag))
    }

    /// Roll amplitude θa (rad).
    pub fn roll_amplitude(&self) -> Real {
        self.motion.roll_amplitude_deg.to_radians()
    }

    /// Roll period 2π/ω (s).
    pub fn period(&self) -> Real {
        2.0 * std::f64::consts::PI / self.motion.omega
    }

    /// Linear first sloshing frequency ω_1 of the tank and depth (rad/s).
    pub fn first_sloshing_frequency(&self) -> Real {
        crate::geometry::sloshing_frequency(1, self.tank.breadth, self.liquid.depth)
    }

    /// A copy with another motion frequency: the roll's, and that of every harmonic component
    /// that ran at the case's ω (a sway case sweeps its sway); other fields are kept.
    pub fn with_omega(&self, omega: Real) -> Case {
        let mut case = self.clone();
        for h in &mut case.motion.harmonic {
            if h.omega == self.motion.omega {
                h.omega = omega;
            }
        }
        case.motion.omega = omega;
        case
    }

    /// A stable hash (FNV-1a, 64 bit) of everything that sets the case's results: its TOML text
    /// without the table's file name and the `[ship]` section (the tank's results do not depend
    /// on the ship), and the table's contents. A case moved with its table into an output folder
    /// keeps its fingerprint; an edited table changes it.
    pub fn fingerprint(&self) -> u64 {
        let mut without_path = self.clone();
        without_path.motion.table = None;
        without_path.ship = None;
        let hash = fnv1a(FNV_OFFSET, without_path.to_toml().as_bytes());
        match &self.motion_table_csv {
            None => hash,
            Some(csv) => fnv1a(fnv1a(hash, b"\0motion table\0"), csv.as_bytes()),
        }
    }

    /// The files that store this case in an output folder, as (file name, contents): `case.toml`
    /// and, with a motion table, the table beside it under `STORED_TABLE_NAME`, so that the stored
    /// case can be loaded (and re-run) from the folder alone.
    pub fn stored_files(&self) -> Vec<(&'static str, String)> {
        let mut case = self.clone();
        let mut files = Vec::new();
        if let (Some(_), Some(csv)) = (&case.motion.table, &self.motion_table_csv) {
            case.motion.table = Some(STORED_TABLE_NAME.to_string());
            files.push((STORED_TABLE_NAME, csv.clone()));
        }
        files.insert(0, ("case.toml", case.to_toml()));
        files
    }

    /// Fluid particles of the initial lattice, estimated from the liquid's area (the lattice
    /// itself is never built for the estimate), and boundary particles from the walls' length.
    pub fn estimated_particles(&self) -> (Real, Real) {
        let dp = self.sph.particle_spacing;
        let area = match &self.liquid.regions {
            Some(regions) => regions
                .iter()
                .map(|[x0, y0, x1, y1]| (x1 - x0).abs() * (y1 - y0).abs())
                .sum(),
            None => self.tank.breadth * self.liquid.depth,
        };
        let perimeter = 2.0 * (self.tank.breadth + self.tank.height);
        (area / (dp * dp), perimeter / self.sph.boundary_spacing)
    }
}

/// The prescribed motion is read from a case here, so that `motion` (below the case) never
/// imports it.
impl crate::motion::TankMotion {
    /// The motion of a case's `[motion]` section.
    pub fn of_case(case: &Case) -> Self {
        let mut motion = Self::roll(
            case.motion.heel_deg.to_radians(),
            case.roll_amplitude(),
            case.motion.omega,
            case.motion.ramp_periods * case.period(),
        );
        for h in &case.motion.harmonic {
            motion.components.push(crate::motion::HarmonicComponent {
                dof: h.dof,
                amplitude: match h.dof {
                    Dof::Roll => h.amplitude.to_radians(),
                    Dof::Sway | Dof::Heave => h.amplitude,
                },
                omega: h.omega,
                phase: h.phase_deg.to_radians(),
            });
        }
        motion.table = case.motion_table.clone();
        motion.lateral_offset = case.tank.lateral_offset;
        motion
    }
}

/// Gauge or probe names become CSV column names: each must be non-empty, unique in its list,
/// and made of letters, digits, `_`, `-` and `.` only (a comma or quote would break the CSV).
fn validate_names<'a>(
    field: &'static str,
    names: impl Iterator<Item = &'a str>,
) -> Result<(), CaseError> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names {
        let allowed_chars = name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if name.is_empty() || !allowed_chars {
            return Err(CaseError::Invalid {
                field,
                value: format!("{name:?}"),
                allowed: "must be a non-empty name of letters, digits, `_`, `-` and `.` (it becomes a CSV column name)".into(),
            });
        }
        if seen.contains(&name) {
            return Err(CaseError::Invalid {
                field,
                value: format!("{name:?}"),
                allowed: "must be unique: two columns of gauges.csv would have the same name"
                    .into(),
            });
        }
        seen.push(name);
    }
    Ok(())
}

/// FNV-1a's 64-bit offset basis.
const FNV_OFFSET: u64 = 0xcbf29ce484222325;

/// FNV-1a (64 bit) of `bytes`, continuing from `hash` (`FNV_OFFSET` to start).
pub fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(hash, |h, &b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

/// FNV-1a (64 bit) of `bytes` as 16 hexadecimal digits: the checksums of stored results.
pub fn checksum(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(FNV_OFFSET, bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_case_is_the_papers() {
        let case = Case::paper();
        assert_eq!(case.tank.breadth, 0.64);
        assert_eq!(case.tank.height, 0.14);
        assert_eq!(case.tank.width, 0.252);
        assert_eq!(case.tank.bottom_above_axis, 0.10);
        assert_eq!(case.liquid.depth, 0.03);
        assert_eq!(case.motion.roll_amplitude_deg, 6.0);
        assert_eq!(case.sph.sound_speed, 25.0);
    }

    #[test]
    fn the_slow_roll_reference_is_the_quasi_static_moment_with_an_inertia_growing_as_omega_squared()
    {
        let mut case = Case::paper();
        case.motion.roll_amplitude_deg = 0.5;
        let omega_1 = case.first_sloshing_frequency();
        let factor = |omega: Real| {
            let mut c = case.clone();
            c.motion.omega = omega;
            c.slow_roll_reference_amplitude() / c.quasi_static_amplitude()
        };
        // ω → 0: the exact quasi-static moment; the inertia's part is O((ω/ω_1)²) ≈ 1e-8 here.
        assert!((factor(1e-4 * omega_1) - 1.0).abs() < 1e-6);
        // Below ω_1 the dynamic part grows as ω² (linear theory's K(ω) is even in ω): doubling ω
        // from 0.05 to 0.1 ω_1 multiplies it by 4, to the next order's (0.1)² ≈ 1% share.
        let (low, high) = (factor(0.05 * omega_1) - 1.0, factor(0.1 * omega_1) - 1.0);
        assert!(
            low > 0.0 && (high / low / 4.0 - 1.0).abs() < 0.02,
            "{low} {high}"
        );
    }

    #[test]
    fn a_new_frequency_moves_the_components_that_ran_at_the_old_one() {
        let mut case = Case::paper();
        case.motion.roll_amplitude_deg = 0.0;
        let omega = case.motion.omega;
        case.motion.harmonic = [(Dof::Sway, omega), (Dof::Heave, 2.0 * omega)]
            .into_iter()
            .map(|(dof, omega)| HarmonicSection {
                dof,
                amplitude: 0.01,
                omega,
                phase_deg: 0.0,
            })
            .collect();
        let swept = case.with_omega(1.5);
        assert_eq!(swept.motion.omega, 1.5);
        assert_eq!(swept.motion.harmonic[0].omega, 1.5);
        assert_eq!(swept.motion.harmonic[1].omega, 2.0 * omega);
        assert_eq!(swept.phase_reference(), Dof::Sway);
    }

    #[test]
    fn case_round_trips_through_toml() {
        let case = Case::paper();
        assert_eq!(Case::from_toml(&case.to_toml()).unwrap(), case);
    }
}
