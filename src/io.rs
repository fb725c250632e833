//! Output files: the time-series CSV, VTK particle snapshots (ParaView), the run summary, and
//! reading a measured signal for `slosh analyze`.

pub use crate::csv::read_number_rows;
use crate::run::{Observer, RunResult, Sample};
use crate::solver::Simulation;
use crate::Real;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Header of `timeseries.csv`; units in the names.
pub const TIMESERIES_HEADER: &str =
    "t_s,theta_rad,theta_rate_rad_per_s,moment_per_width_Nm_per_m,tank_moment_Nm,force_x_N_per_m,force_y_N_per_m,axis_x_m,axis_y_m";

/// Writes `bytes` to `path` through a temporary file and a rename, so that readers (and a
/// resumed sweep) see either the old file or the whole new one, never a part.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(".tmp");
    let temporary = PathBuf::from(temporary);
    {
        let mut file = File::create(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
    }
    std::fs::rename(&temporary, path)
}

/// `path` with `.partial` appended: where an output is written until it is complete.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    PathBuf::from(partial)
}

/// Wraps an I/O error so that its message names the file.
pub fn naming(path: &Path) -> impl Fn(std::io::Error) -> std::io::Error + '_ {
    move |error| std::io::Error::new(error.kind(), format!("{}: {error}", path.display()))
}

/// Writes `timeseries.csv` rows (at most one per `interval` seconds, every step if 0) and
/// VTK snapshots every `vtk_interval` seconds (never if `None`). The time series and the gauges
/// are written under `.partial` names and renamed by `finish`, so an interrupted run never
/// leaves a file that looks complete; every write error names its file.
pub struct RunWriter {
    series: BufWriter<File>,
    series_path: PathBuf,
    width: Real,
    interval: Real,
    next_row: Real,
    vtk: Option<VtkSeries>,
    probes: Option<ProbeWriter>,
}

/// Writes `gauges.csv`: the case's gauges and probes every `run.probe_interval` seconds.
struct ProbeWriter {
    file: BufWriter<File>,
    path: PathBuf,
    case: crate::case::Case,
    next: Real,
}

impl RunWriter {
    /// Creates `timeseries.csv` (and `vtk/`) in `dir` (which must exist).
    pub fn create(
        dir: &Path,
        width: Real,
        interval: Real,
        vtk_interval: Option<Real>,
    ) -> std::io::Result<Self> {
        Self::create_named(
            dir,
            &dir.join("timeseries.csv"),
            width,
            interval,
            vtk_interval,
        )
    }

    /// As `create`, with the time series at `series_path`.
    pub fn create_named(
        dir: &Path,
        series_path: &Path,
        width: Real,
        interval: Real,
        vtk_interval: Option<Real>,
    ) -> std::io::Result<Self> {
        let partial = partial_path(series_path);
        let mut series = BufWriter::new(File::create(&partial).map_err(naming(&partial))?);
        writeln!(series, "{TIMESERIES_HEADER}").map_err(naming(&partial))?;
        let vtk = match vtk_interval {
            Some(every) => Some(VtkSeries::create(&dir.join("vtk"), every)?),
            None => None,
        };
        Ok(Self {
            series,
            series_path: series_path.to_path_buf(),
            width,
            interval,
            next_row: Real::NEG_INFINITY,
            vtk,
            probes: None,
        })
    }

    /// Also writes `gauges.csv` in `dir` if the case has gauges or probes.
    pub fn with_probes(mut self, dir: &Path, case: &crate::case::Case) -> std::io::Result<Self> {
        if case.gauges.is_empty() && case.probes.is_empty() {
            return Ok(self);
        }
        let path = dir.join("gauges.csv");
        let partial = partial_path(&path);
        let mut file = BufWriter::new(File::create(&partial).map_err(naming(&partial))?);
        writeln!(file, "{}", crate::probes::header(case)).map_err(naming(&partial))?;
        self.probes = Some(ProbeWriter {
            file,
            path,
            case: case.clone(),
            next: 0.0,
        });
        Ok(self)
    }

    /// Writes the row of one sample.
    pub fn write_row(&mut self, s: &Sample) -> std::io::Result<()> {
        writeln!(
            self.series,
            "{:.9},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
            s.time,
            s.pose.angle,
            s.pose.angular_velocity,
            s.loads.moment,
            s.loads.moment * self.width,
            s.loads.force_x,
            s.loads.force_y,
            s.axis[0],
            s.axis[1]
        )
        .map_err(naming(&partial_path(&self.series_path)))
    }

    /// Flushes the files and gives them their final names (the VTK index is kept current).
    pub fn finish(&mut self) -> std::io::Result<()> {
        let partial = partial_path(&self.series_path);
        self.series.flush().map_err(naming(&partial))?;
        std::fs::rename(&partial, &self.series_path).map_err(naming(&self.series_path))?;
        if let Some(probes) = &mut self.probes {
            let partial = partial_path(&probes.path);
            probes.file.flush().map_err(naming(&partial))?;
            std::fs::rename(&partial, &probes.path).map_err(naming(&probes.path))?;
        }
        if let Some(vtk) = &mut self.vtk {
            vtk.write_index()?;
        }
        Ok(())
    }

    /// The final path of the time series.
    pub fn series_path(&self) -> &Path {
        &self.series_path
    }
}

impl Observer for RunWriter {
    fn step(&mut self, sample: &Sample, simulation: &Simulation) -> std::io::Result<()> {
        // The closing sample (dt = 0) is always written: it ends the last analysed period.
        if sample.time >= self.next_row || sample.dt == 0.0 {
            self.write_row(sample)?;
            self.next_row = sample.time + self.interval;
        }
        if let Some(vtk) = &mut self.vtk {
            vtk.maybe_write(simulation)?;
        }
        if let Some(probes) = &mut self.probes {
            if simulation.time() + 1e-12 >= probes.next {
                let values = crate::probes::row(simulation, &probes.case);
                let text: Vec<String> = values.iter().map(|v| format!("{v:.6e}")).collect();
                writeln!(probes.file, "{}", text.join(","))
                    .map_err(naming(&partial_path(&probes.path)))?;
                probes.next += probes.case.run.probe_interval;
            }
        }
        Ok(())
    }
}

/// A series of `.vtu` files (fluid and boundary particles) with `.pvd` indexes for ParaView.
pub struct VtkSeries {
    dir: PathBuf,
    interval: Real,
    next: Real,
    frames: Vec<(Real, String, String)>,
}

impl VtkSeries {
    /// Creates the folder; a frame is written every `interval` seconds of simulated time.
    pub fn create(dir: &Path, interval: Real) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir).map_err(naming(dir))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            interval,
            next: 0.0,
            frames: Vec::new(),
        })
    }

    /// Writes a frame if the simulation reached the next frame time.
    pub fn maybe_write(&mut self, simulation: &Simulation) -> std::io::Result<()> {
        if simulation.time() + 1e-12 < self.next {
            return Ok(());
        }
        let k = self.frames.len();
        let fluid_name = format!("fluid_{k:05}.vtu");
        let boundary_name = format!("boundary_{k:05}.vtu");
        let (fluid_path, boundary_path) =
            (self.dir.join(&fluid_name), self.dir.join(&boundary_name));
        write_fluid_vtu(&fluid_path, simulation).map_err(naming(&fluid_path))?;
        write_boundary_vtu(&boundary_path, simulation).map_err(naming(&boundary_path))?;
        self.frames
            .push((simulation.time(), fluid_name, boundary_name));
        self.next += self.interval;
        // Keep the index current, so an interrupted run leaves a readable series.
        self.write_index()
    }

    /// Writes `fluid.pvd` and `boundary.pvd`.
    pub fn write_index(&self) -> std::io::Result<()> {
        for (name, pick) in [("fluid.pvd", 0), ("boundary.pvd", 1)] {
            let path = self.dir.join(name);
            self.write_index_file(&path, pick).map_err(naming(&path))?;
        }
        Ok(())
    }

    fn write_index_file(&self, path: &Path, pick: usize) -> std::io::Result<()> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "<?xml version=\"1.0\"?>")?;
        writeln!(
            out,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>"
        )?;
        for (t, fluid, boundary) in &self.frames {
            let file = if pick == 0 { fluid } else { boundary };
            writeln!(
                out,
                "<DataSet timestep=\"{t:.6}\" part=\"0\" file=\"{file}\"/>"
            )?;
        }
        writeln!(out, "</Collection>\n</VTKFile>")?;
        out.flush()
    }
}

/// A named point-data array: name, number of components, and the components of point k.
type PointArray<'a> = (&'a str, usize, &'a dyn Fn(usize) -> Vec<Real>);

fn write_points(
    out: &mut impl Write,
    x: &[Real],
    y: &[Real],
    arrays: &[PointArray],
) -> std::io::Result<()> {
    let n = x.len();
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(
        out,
        "<UnstructuredGrid><Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    )?;
    writeln!(out, "<PointData>")?;
    for (name, components, value) in arrays {
        writeln!(
            out,
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">"
        )?;
        for k in 0..n {
            let v: Vec<String> = value(k).iter().map(|c| format!("{c:.7e}")).collect();
            writeln!(out, "{}", v.join(" "))?;
        }
        writeln!(out, "</DataArray>")?;
    }
    writeln!(out, "</PointData>\n<Points>")?;
    writeln!(
        out,
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for k in 0..n {
        writeln!(out, "{:.8e} {:.8e} 0", x[k], y[k])?;
    }
    writeln!(out, "</DataArray>\n</Points>\n<Cells>")?;
    writeln!(
        out,
        "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    )?;
    for k in 0..n {
        writeln!(out, "{k}")?;
    }
    writeln!(
        out,
        "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    )?;
    for k in 0..n {
        writeln!(out, "{}", k + 1)?;
    }
    // VTK cell type 1: a vertex per particle.
    writeln!(
        out,
        "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    )?;
    for _ in 0..n {
        writeln!(out, "1")?;
    }
    writeln!(
        out,
        "</DataArray>\n</Cells>\n</Piece></UnstructuredGrid>\n</VTKFile>"
    )?;
    out.flush()
}

/// One `.vtu` of the fluid particles: velocity (m/s), pressure (Pa), density (kg/m³), id.
pub fn write_fluid_vtu(path: &Path, simulation: &Simulation) -> std::io::Result<()> {
    let f = &simulation.fluid;
    let mut out = BufWriter::new(File::create(path)?);
    write_points(
        &mut out,
        &f.x,
        &f.y,
        &[
            ("velocity_m_per_s", 3, &|k| vec![f.vx[k], f.vy[k], 0.0]),
            ("pressure_Pa", 1, &|k| vec![f.pressure[k]]),
            ("density_kg_per_m3", 1, &|k| vec![f.density[k]]),
            ("id", 1, &|k| vec![f.id[k] as Real]),
        ],
    )
}

/// One `.vtu` of the boundary particles with their wall normals.
pub fn write_boundary_vtu(path: &Path, simulation: &Simulation) -> std::io::Result<()> {
    let b = &simulation.boundary;
    let mut out = BufWriter::new(File::create(path)?);
    write_points(
        &mut out,
        &b.x,
        &b.y,
        &[("normal", 3, &|k| vec![b.nx[k], b.ny[k], 0.0])],
    )
}

/// The summary of a run (`summary.toml`), units in the keys. Written with the `toml`
/// serializer, so it is valid TOML whatever the numbers; a phase that does not exist (no motion
/// at ω) is left out with a note instead of written as NaN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Version of slosh that ran the case.
    pub slosh_version: String,
    /// `finished`, or `failed` (with `error`).
    pub status: String,
    /// Why the run failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Roll frequency ω (rad/s).
    pub omega_rad_per_s: Real,
    /// First-harmonic moment amplitude per unit width (N·m/m).
    #[serde(rename = "moment_amplitude_per_width_Nm_per_m")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_amplitude_per_width: Option<Real>,
    /// First-harmonic tank moment amplitude (N·m).
    #[serde(rename = "tank_moment_amplitude_Nm")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tank_moment_amplitude: Option<Real>,
    /// Phase lag behind the reference (degrees); absent when there is no motion at ω.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_lag_deg: Option<Real>,
    /// What the lag is measured against (`roll`, `sway`, `heave`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_reference: Option<String>,
    /// Why there is no phase lag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_note: Option<String>,
    /// In-phase part M·cos φ (N·m).
    #[serde(rename = "in_phase_Nm")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub in_phase: Option<Real>,
    /// Counteracting part M·sin φ (N·m).
    #[serde(rename = "counteracting_Nm")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counteracting: Option<Real>,
    /// Standard deviation of the single periods' tank moment amplitudes in the window (N·m):
    /// how steady the response is (`analysis::period_spread`); absent for one period.
    #[serde(rename = "amplitude_period_sd_Nm")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_period_sd: Option<Real>,
    /// Standard deviation of the single periods' phase lags (degrees); absent for one period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_lag_period_sd_deg: Option<Real>,
    /// The window's later half's mean single-period amplitude minus its earlier half's (N·m):
    /// a response still settling drifts (`analysis::PeriodSpread`); absent for one period.
    #[serde(rename = "amplitude_drift_Nm")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_drift: Option<Real>,
    /// The same for the phase lag (degrees); absent for one period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_lag_drift_deg: Option<Real>,
    /// Why the result may not have settled (`analysis::unsteady_warning`); absent when the
    /// window's halves agree.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
    /// Analysis window start (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis_start_s: Option<Real>,
    /// Analysis window end (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis_end_s: Option<Real>,
    /// Whole periods analysed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis_periods: Option<usize>,
    /// Settling duration (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling_time_s: Option<Real>,
    /// Steps of the settling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling_steps: Option<u64>,
    /// Largest particle speed at the end of settling (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling_residual_speed_m_per_s: Option<Real>,
    /// Steps of the motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Mean time step of the motion (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_dt_s: Option<Real>,
    /// Fluid particles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluid_particles: Option<usize>,
    /// Boundary particles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary_particles: Option<usize>,
    /// Particle-steps of the motion in which a dummy wall's face pushed a fluid particle by
    /// its short-range contact (a safety net against particles sinking into the wall band;
    /// 0 when it never acted, and always 0 with repulsive walls).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face_contact_particle_steps: Option<u64>,
    /// The most periods the run could take, as a multiple of the case's own (`slosh run
    /// --until-steady`); absent without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until_steady: Option<Real>,
    /// Periods run beyond the case's own while the window drifted, the transient grown by as
    /// many (`--until-steady`); absent without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periods_added: Option<Real>,
    /// Wall-clock seconds of the whole run.
    pub wall_seconds: Real,
}

impl RunSummary {
    /// The summary of a finished run.
    pub fn finished(result: &RunResult, omega: Real, wall_seconds: Real) -> Self {
        let r = &result.response;
        let has_phase = r.phase_lag.is_finite();
        let spread = result.tank_moment_spread();
        let drift = result.tank_moment_drift();
        let phase = |value: Real| has_phase.then_some(value);
        Self {
            slosh_version: env!("CARGO_PKG_VERSION").to_string(),
            status: "finished".into(),
            error: None,
            omega_rad_per_s: omega,
            moment_amplitude_per_width: Some(r.moment.amplitude),
            tank_moment_amplitude: Some(result.tank_moment_amplitude()),
            phase_lag_deg: phase(r.phase_lag.to_degrees()),
            phase_reference: Some(result.phase_reference.name().to_string()),
            phase_note: (!has_phase).then(|| {
                "no phase lag: the phase reference has no motion at ω (e.g. a tabulated motion only)"
                    .to_string()
            }),
            in_phase: phase(r.in_phase() * result.width),
            counteracting: phase(r.counteracting() * result.width),
            amplitude_period_sd: spread.map(|(a, _)| a),
            phase_lag_period_sd_deg: spread.map(|(_, l)| l),
            amplitude_drift: drift.map(|(a, _)| a),
            phase_lag_drift_deg: drift.map(|(_, l)| l),
            warning: result.unsteady_warning(),
            analysis_start_s: Some(r.window.start),
            analysis_end_s: Some(r.window.end),
            analysis_periods: Some(r.window.periods),
            settling_time_s: Some(result.settling_time),
            settling_steps: Some(result.motion.settling_steps),
            settling_residual_speed_m_per_s: Some(result.motion.settling_residual_speed),
            steps: Some(result.motion.steps),
            mean_dt_s: Some(result.mean_dt),
            fluid_particles: Some(result.motion.fluid_particles),
            boundary_particles: Some(result.motion.boundary_particles),
            face_contact_particle_steps: Some(result.motion.face_contact_particle_steps),
            until_steady: None,
            periods_added: None,
            wall_seconds,
        }
    }

    /// The summary of a run that failed with `error`.
    pub fn failed(error: &str, omega: Real, wall_seconds: Real) -> Self {
        Self {
            slosh_version: env!("CARGO_PKG_VERSION").to_string(),
            status: "failed".into(),
            error: Some(error.to_string()),
            omega_rad_per_s: omega,
            moment_amplitude_per_width: None,
            tank_moment_amplitude: None,
            phase_lag_deg: None,
            phase_reference: None,
            phase_note: None,
            in_phase: None,
            counteracting: None,
            amplitude_period_sd: None,
            phase_lag_period_sd_deg: None,
            amplitude_drift: None,
            phase_lag_drift_deg: None,
            warning: None,
            analysis_start_s: None,
            analysis_end_s: None,
            analysis_periods: None,
            settling_time_s: None,
            settling_steps: None,
            settling_residual_speed_m_per_s: None,
            steps: None,
            mean_dt_s: None,
            fluid_particles: None,
            boundary_particles: None,
            face_contact_particle_steps: None,
            until_steady: None,
            periods_added: None,
            wall_seconds,
        }
    }

    /// The TOML text of `summary.toml`, with a first comment line.
    pub fn to_toml(&self) -> String {
        format!(
            "# slosh {} run summary\n{}",
            self.slosh_version,
            toml::to_string(self).expect("a summary serialises")
        )
    }
}

/// Particles at one instant, for the free-surface pictures.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Time (s).
    pub time: Real,
    /// Roll angle (rad).
    pub angle: Real,
    /// x (m), y (m), vx (m/s), vy (m/s), pressure (Pa) of each particle.
    pub particles: Vec<[Real; 5]>,
}

impl Snapshot {
    /// The fluid particles of `simulation` now.
    pub fn of(simulation: &Simulation) -> Self {
        let f = &simulation.fluid;
        Self {
            time: simulation.time(),
            angle: simulation.pose_at(simulation.time()).angle,
            particles: (0..f.len())
                .map(|k| [f.x[k], f.y[k], f.vx[k], f.vy[k], f.pressure[k]])
                .collect(),
        }
    }

    /// CSV text: a comment line with time and angle, a header, one row per particle.
    pub fn to_csv(&self) -> String {
        let mut text = format!(
            "# t_s = {}, theta_rad = {}\nx_m,y_m,vx_m_per_s,vy_m_per_s,pressure_Pa\n",
            self.time, self.angle
        );
        for p in &self.particles {
            text.push_str(&format!(
                "{:.6e},{:.6e},{:.5e},{:.5e},{:.5e}\n",
                p[0], p[1], p[2], p[3], p[4]
            ));
        }
        text
    }

    /// Parses `to_csv` output.
    pub fn from_csv(text: &str) -> Option<Self> {
        let mut lines = text.lines();
        let first = lines.next()?.strip_prefix("# ")?;
        let mut snapshot = Snapshot::default();
        for part in first.split(", ") {
            let (key, value) = part.split_once(" = ")?;
            match key {
                "t_s" => snapshot.time = value.parse().ok()?,
                "theta_rad" => snapshot.angle = value.parse().ok()?,
                _ => {}
            }
        }
        lines.next()?;
        for line in lines {
            let v: Vec<Real> = line.split(',').filter_map(|s| s.parse().ok()).collect();
            if v.len() != 5 {
                return None;
            }
            snapshot.particles.push([v[0], v[1], v[2], v[3], v[4]]);
        }
        Some(snapshot)
    }
}

/// A measured signal: time (s), roll angle (any unit), moment (any unit), from a CSV file with a
/// header line; the first three columns are used.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Signal {
    /// Times (s).
    pub times: Vec<Real>,
    /// Angles.
    pub angles: Vec<Real>,
    /// Moments.
    pub moments: Vec<Real>,
}

/// Column indices (from 0) of time, angle and moment in a signal CSV.
pub type SignalColumns = [usize; 3];

/// The columns to read (time, reference, moment): in slosh's own `timeseries.csv`, recognised
/// by its time and moment columns, those and the roll angle or, for `reference` sway or heave,
/// the axis' x or y, found by name; in any other CSV the first three columns, the reference
/// second (only a roll reference is accepted there: the file does not say what it holds).
pub fn signal_columns(text: &str, reference: crate::motion::Dof) -> Result<SignalColumns, String> {
    use crate::motion::Dof;
    let header: Vec<&str> = text
        .lines()
        .next()
        .unwrap_or("")
        .trim()
        .split(',')
        .collect();
    let column = |name: &str| header.iter().position(|c| *c == name);
    let reference_name = match reference {
        Dof::Roll => "theta_rad",
        Dof::Sway => "axis_x_m",
        Dof::Heave => "axis_y_m",
    };
    match (column("t_s"), column("moment_per_width_Nm_per_m")) {
        (Some(time), Some(moment)) => column(reference_name)
            .map(|r| [time, r, moment])
            .ok_or_else(|| {
                format!(
                    "this timeseries.csv has no `{reference_name}` column (written by an older slosh): --reference {} needs it",
                    reference.name()
                )
            }),
        _ if reference == Dof::Roll => Ok([0, 1, 2]),
        _ => Err(format!(
            "--reference {} reads slosh's own timeseries.csv; in another CSV the reference is the second column (use --reference roll)",
            reference.name()
        )),
    }
}

/// Reads a signal CSV (one optional header line, `#` comments allowed), taking time, angle and
/// moment from `columns`. The text must end with a newline: a last row without one may have
/// been cut mid-number by an interrupted writer, and would be read as a wrong value.
pub fn read_signal(text: &str, columns: SignalColumns) -> Result<Signal, String> {
    if !text.is_empty() && !text.ends_with('\n') {
        let last = text.lines().last().unwrap_or("");
        return Err(format!(
            "the last line `{last}` has no line end: the file may have been cut while it was written (add a newline if the row is complete)"
        ));
    }
    let rows = read_number_rows(text, &columns, "time, angle, moment")?;
    if rows.len() < 2 {
        return Err("the signal has fewer than two samples".into());
    }
    Ok(Signal {
        times: rows.iter().map(|r| r[0]).collect(),
        angles: rows.iter().map(|r| r[1]).collect(),
        moments: rows.iter().map(|r| r[2]).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timeseries_columns_are_found_by_name() {
        use crate::motion::Dof;
        let columns = |dof| signal_columns(TIMESERIES_HEADER, dof).unwrap();
        assert_eq!(columns(Dof::Roll), [0, 1, 3]);
        assert_eq!(columns(Dof::Sway), [0, 7, 3]);
        assert_eq!(columns(Dof::Heave), [0, 8, 3]);
        // A series written before the axis columns existed still serves the roll.
        let old = "t_s,theta_rad,theta_rate_rad_per_s,moment_per_width_Nm_per_m,tank_moment_Nm";
        assert_eq!(signal_columns(old, Dof::Roll), Ok([0, 1, 3]));
        assert!(signal_columns(old, Dof::Sway)
            .unwrap_err()
            .contains("axis_x_m"));
        assert_eq!(signal_columns("t,angle,M\n0,0,0", Dof::Roll), Ok([0, 1, 2]));
    }
}
