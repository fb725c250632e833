//! Output files: the time-series CSV, VTK particle snapshots (ParaView), the run summary, and
//! reading a measured signal for `slosh analyze`.

use crate::run::{Observer, RunResult, Sample};
use crate::solver::Simulation;
use crate::Real;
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

/// Writes `timeseries.csv` rows (at most one per `interval` seconds, every step if 0) and
/// VTK snapshots every `vtk_interval` seconds (never if `None`).
pub struct RunWriter {
    series: BufWriter<File>,
    width: Real,
    interval: Real,
    next_row: Real,
    vtk: Option<VtkSeries>,
    probes: Option<ProbeWriter>,
}

/// Writes `gauges.csv`: the case's gauges and probes every `run.probe_interval` seconds.
struct ProbeWriter {
    file: BufWriter<File>,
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
        let mut series = BufWriter::new(File::create(series_path)?);
        writeln!(series, "{TIMESERIES_HEADER}")?;
        let vtk = match vtk_interval {
            Some(every) => Some(VtkSeries::create(&dir.join("vtk"), every)?),
            None => None,
        };
        Ok(Self {
            series,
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
        let mut file = BufWriter::new(File::create(dir.join("gauges.csv"))?);
        writeln!(file, "{}", crate::probes::header(case))?;
        self.probes = Some(ProbeWriter {
            file,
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
            s.pose.offset[0],
            s.pose.offset[1]
        )
    }

    /// Flushes the files (also done when dropped).
    pub fn finish(&mut self) -> std::io::Result<()> {
        self.series.flush()?;
        if let Some(probes) = &mut self.probes {
            probes.file.flush()?;
        }
        if let Some(vtk) = &mut self.vtk {
            vtk.write_index()?;
        }
        Ok(())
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
                writeln!(probes.file, "{}", text.join(","))?;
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
        std::fs::create_dir_all(dir)?;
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
        write_fluid_vtu(&self.dir.join(&fluid_name), simulation)?;
        write_boundary_vtu(&self.dir.join(&boundary_name), simulation)?;
        self.frames
            .push((simulation.time(), fluid_name, boundary_name));
        self.next += self.interval;
        // Keep the index current, so an interrupted run leaves a readable series.
        self.write_index()
    }

    /// Writes `fluid.pvd` and `boundary.pvd`.
    pub fn write_index(&self) -> std::io::Result<()> {
        for (name, pick) in [("fluid.pvd", 0), ("boundary.pvd", 1)] {
            let mut out = BufWriter::new(File::create(self.dir.join(name))?);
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
            out.flush()?;
        }
        Ok(())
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

/// The summary of a run as `key = value` lines (TOML), units in the keys.
pub fn summary_text(result: &RunResult, omega: Real, wall_seconds: Real) -> String {
    let r = &result.response;
    format!(
        "# slosh {} run summary\n\
         omega_rad_per_s = {omega}\n\
         moment_amplitude_per_width_Nm_per_m = {:.6e}\n\
         tank_moment_amplitude_Nm = {:.6e}\n\
         phase_lag_deg = {:.3}\n\
         phase_reference = \"{}\"\n\
         in_phase_Nm = {:.6e}\n\
         counteracting_Nm = {:.6e}\n\
         analysis_start_s = {:.6}\n\
         analysis_end_s = {:.6}\n\
         analysis_periods = {}\n\
         settling_time_s = {}\n\
         settling_steps = {}\n\
         settling_residual_speed_m_per_s = {:.4e}\n\
         steps = {}\n\
         mean_dt_s = {:.4e}\n\
         fluid_particles = {}\n\
         boundary_particles = {}\n\
         wall_seconds = {:.2}\n",
        env!("CARGO_PKG_VERSION"),
        r.moment.amplitude,
        result.tank_moment_amplitude(),
        r.phase_lag.to_degrees(),
        result.phase_reference.name(),
        r.in_phase() * result.width,
        r.counteracting() * result.width,
        r.window.start,
        r.window.end,
        r.window.periods,
        result.settling_time,
        result.settling_steps,
        result.settling_residual_speed,
        result.steps,
        result.mean_dt,
        result.fluid_particles,
        result.boundary_particles,
        wall_seconds,
    )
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

/// Reads the numbers in `columns` (from 0) of every row of a CSV: blank lines and `#` comments
/// are skipped, a first row that is not numeric is taken as the header. `what` names the
/// columns in error messages, which give the line number.
pub fn read_number_rows(
    text: &str,
    columns: &[usize],
    what: &str,
) -> Result<Vec<Vec<Real>>, String> {
    let mut rows: Vec<Vec<Real>> = Vec::new();
    let mut first = true;
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed: Option<Vec<Real>> = columns
            .iter()
            .map(|&c| fields.get(c).and_then(|f| f.parse::<Real>().ok()))
            .collect();
        match parsed {
            Some(values) => {
                if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
                    return Err(format!("line {}: value {bad} is not finite", number + 1));
                }
                rows.push(values);
            }
            None if first => {}
            None => {
                return Err(format!(
                    "line {}: expected numbers in columns {:?} ({what}), found `{line}`",
                    number + 1,
                    columns.iter().map(|c| c + 1).collect::<Vec<_>>()
                ))
            }
        }
        first = false;
    }
    Ok(rows)
}

/// Reads a signal CSV (one optional header line, `#` comments allowed), taking time, angle and
/// moment from `columns`.
pub fn read_signal(text: &str, columns: SignalColumns) -> Result<Signal, String> {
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
