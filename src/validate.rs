//! The validation suite: the solver next to digitised experiments (the `validation/` folder,
//! embedded at build time), each case's geometry and motion taken from its SOURCE.md.

pub use crate::case::ModelOverride;
use crate::case::{Case, GaugeSection, HarmonicSection, ProbeSection};
use crate::motion::Dof;
use crate::report::{draw_comparison, ReportError};
use crate::run::{run_motion, settle, Observer, RunError, Sample, Silent};
use crate::solver::Simulation;
use crate::{Real, GRAVITY};
use std::path::{Path, PathBuf};

/// What a comparison measures in the simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measured {
    /// Surge-front position from the back (left) wall, divided by `scale` (m).
    Front,
    /// Probe `index` of the case, pressure divided by `scale` (Pa).
    Probe(usize),
    /// Gauge `index` of the case, elevation minus its value at t = 0, divided by `scale` (m).
    Gauge(usize),
}

/// One measured curve compared with the simulation.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Short name, e.g. `front` or `sensor1`.
    pub name: &'static str,
    /// The digitised data (CSV: time-like column, value column, one header line).
    pub data: &'static str,
    /// The data file, for the report.
    pub data_file: &'static str,
    /// The simulation quantity.
    pub measured: Measured,
    /// Divides the simulated quantity into the data's units.
    pub scale: Real,
    /// Multiplies simulated time into the data's time column.
    pub time_scale: Real,
    /// Axis labels: time column, value column.
    pub labels: (&'static str, &'static str),
}

/// A validation case: a case to run, for how long, and what to compare.
#[derive(Debug, Clone)]
pub struct ValidationCase {
    /// Name for `--case`.
    pub name: &'static str,
    /// One line on the experiment.
    pub title: &'static str,
    /// What SOURCE.md leaves out and what was assumed instead.
    pub assumptions: &'static str,
    /// The case (at the suite's resolution).
    pub case: Case,
    /// Simulated time (s).
    pub duration: Real,
    /// The comparisons.
    pub comparisons: Vec<Comparison>,
}

macro_rules! data {
    ($file:literal) => {
        (include_str!(concat!("../validation/", $file)), $file)
    };
}

/// A dam-break case: a column `width` × `height` at the left wall of an open tank of length
/// `length`, released at t = 0 (no settling), sound speed ten times the largest velocity
/// √(2 g height), `columns` particles across the column.
fn dam_break(length: Real, width: Real, height: Real, columns: Real, tank_height: Real) -> Case {
    let mut case = Case::paper();
    let dp = width / columns;
    case.tank.breadth = length;
    case.tank.height = tank_height;
    case.tank.width = 1.0;
    case.tank.bottom_above_axis = 0.0;
    case.tank.open_top = true;
    case.liquid.depth = height;
    case.liquid.regions = Some(vec![[0.0, 0.0, width, height]]);
    case.sph.particle_spacing = dp;
    case.sph.boundary_spacing = dp;
    case.sph.sound_speed = 10.0 * (2.0 * GRAVITY * height).sqrt();
    case.motion.roll_amplitude_deg = 0.0;
    case.run.settling_time = 0.0;
    case
}

/// A surge-front case: a column `width` wide and twice as high in an open tank `length_factor`
/// widths long, run to the dimensionless time `duration` = t √(2g/width).
#[allow(clippy::too_many_arguments)]
fn front_case(
    name: &'static str,
    title: &'static str,
    assumptions: &'static str,
    width: Real,
    length_factor: Real,
    duration: Real,
    file: (&'static str, &'static str),
    labels: (&'static str, &'static str),
) -> ValidationCase {
    let time_scale = (2.0 * GRAVITY / width).sqrt();
    ValidationCase {
        name,
        title,
        assumptions,
        case: dam_break(length_factor * width, width, 2.0 * width, 20.0, 3.0 * width),
        duration: duration / time_scale,
        comparisons: vec![Comparison {
            name: "front",
            data: file.0,
            data_file: file.1,
            measured: Measured::Front,
            scale: width,
            time_scale,
            labels,
        }],
    }
}

/// Sloshing-tank base case: tank `breadth` × `height`, `depth` of water, `rows` particle rows.
fn sloshing(breadth: Real, height: Real, depth: Real, rows: Real) -> Case {
    let mut case = Case::paper();
    case.tank.breadth = breadth;
    case.tank.height = height;
    case.tank.width = 1.0;
    case.tank.bottom_above_axis = 0.0;
    case.liquid.depth = depth;
    case.sph.particle_spacing = depth / rows;
    case.sph.boundary_spacing = depth / rows;
    case.sph.sound_speed = (10.0 * (2.0 * GRAVITY * depth).sqrt()).max(25.0);
    case.motion.roll_amplitude_deg = 0.0;
    case.run.settling_time = 1.0;
    case
}

impl ValidationCase {
    /// The case with its particle spacings divided by `factor` (more particles across), for
    /// convergence checks; the sound speed and everything else unchanged.
    pub fn refined(mut self, factor: Real) -> Self {
        self.case.sph.particle_spacing /= factor;
        self.case.sph.boundary_spacing /= factor;
        self
    }

    /// The case with the model choices of `model` in place of its own, to set the models side
    /// by side.
    pub fn with_model(mut self, model: &ModelOverride) -> Self {
        model.apply(&mut self.case.sph);
        self
    }
}

/// Every case of the suite, at a resolution that fits a laptop.
pub fn suite() -> Vec<ValidationCase> {
    let inch = 0.0254;
    let mut cases = vec![
        front_case(
            "martin_moyce_2.25in",
            "Dam break, surge front: Martin & Moyce 1952 (column a wide, 2a high)",
            "SOURCE.md gives the column (a, height 2a) but no tank: an open tank 16a long and 3a high is used, long enough for the front to reach the last measured Z/a.",
            2.25 * inch,
            16.0,
            9.5,
            data!("pysph-dambreak/martin_moyce_1952_a2.25in.csv"),
            ("T = t √(2g/a)", "Z/a"),
        ),
        front_case(
            "martin_moyce_1.125in",
            "Dam break, surge front: Martin & Moyce 1952 (column a wide, 2a high)",
            "SOURCE.md gives the column (a, height 2a) but no tank: an open tank 16a long and 3a high is used, long enough for the front to reach the last measured Z/a.",
            1.125 * inch,
            16.0,
            9.5,
            data!("pysph-dambreak/martin_moyce_1952_a1.125in.csv"),
            ("T = t √(2g/a)", "Z/a"),
        ),
        front_case(
            "koshizuka_oka",
            "Dam break, surge front: Koshizuka & Oka 1996 (column L wide, 2L high)",
            "SOURCE.md gives the data in units of the column width L but not L: L = 0.146 m is assumed (any L gives the same dimensionless front in inviscid flow); open tank 5L long, 3L high.",
            0.146,
            5.0,
            3.2,
            data!("pysph-dambreak/koshizuka_oka_1996_experiment.csv"),
            ("T = t √(2g/L)", "Z/L"),
        ),
    ];
    let h = 0.3;
    let mut lobovsky = dam_break(1.61, 0.6, h, 60.0, 4.0 * h);
    // The paper's f = 0.01 c_s² cannot stop the impact jet (about twice √(2gH)) within the
    // kernel range 2h (it stops a lone particle up to 3.1 m/s here,
    // `RepulsiveForce::largest_stopped_speed`): particles reach the wall and Δt_3 collapses.
    // 4× stops it in 0.75h.
    lobovsky.sph.boundary_force_coefficient = 0.04;
    lobovsky.probes = [("sensor1", 0.003), ("sensor3", 0.030), ("sensor4", 0.080)]
        .iter()
        .map(|(name, z)| ProbeSection {
            name: name.to_string(),
            x: 0.5 * 1.61,
            y: *z,
        })
        .collect();
    let sensors = [
        data!("pysph-dambreak/lobovsky_2014_H300_sensor1_z3mm.csv"),
        data!("pysph-dambreak/lobovsky_2014_H300_sensor3_z30mm.csv"),
        data!("pysph-dambreak/lobovsky_2014_H300_sensor4_z80mm.csv"),
    ];
    cases.push(ValidationCase {
        name: "lobovsky",
        title: "Dam break, downstream-wall pressure: Lobovsky et al. 2014 (H = 300 mm, column 600 mm)",
        assumptions: "SOURCE.md gives no tank height: 0.6 m, open top. Which Lobovsky record was digitised (single or median) is not stated. Pressures are Shepard-interpolated at the wall points.",
        case: lobovsky,
        duration: 7.0 / (GRAVITY / h).sqrt(),
        comparisons: ["sensor1", "sensor3", "sensor4"]
            .iter()
            .zip(sensors)
            .enumerate()
            .map(|(k, (name, file))| Comparison {
                name,
                data: file.0,
                data_file: file.1,
                measured: Measured::Probe(k),
                scale: 1000.0 * GRAVITY * h,
                time_scale: (GRAVITY / h).sqrt(),
                labels: ("t √(g/H)", "p/(ρ g H)"),
            })
            .collect(),
    });
    let hb = 0.3;
    let mut buchner = dam_break(5.366 * hb, 2.0 * hb, hb, 60.0, 4.0 * hb);
    buchner.sph.boundary_force_coefficient = 0.04;
    buchner.probes = vec![ProbeSection {
        name: "wall".into(),
        x: 0.5 * 5.366 * hb,
        y: 0.2 * hb,
    }];
    let bu = data!("pysph-dambreak/buchner_2002_pressure.csv");
    cases.push(ValidationCase {
        name: "buchner",
        title: "Dam break, far-wall pressure at 0.2H: Buchner 2002 (column 2H wide, H high)",
        assumptions: "SOURCE.md gives the geometry in units of H but not H: H = 0.3 m is assumed (Froude scaling); tank height 2H, open top. The boundary force coefficient is 0.04 (not the paper's 0.01) so that the walls stop the impact jet.",
        case: buchner,
        duration: 7.4 / (GRAVITY / hb).sqrt(),
        comparisons: vec![Comparison {
            name: "wall",
            data: bu.0,
            data_file: bu.1,
            measured: Measured::Probe(0),
            scale: 1000.0 * GRAVITY * hb,
            time_scale: (GRAVITY / hb).sqrt(),
            labels: ("t √(g/H)", "p/(ρ g H)"),
        }],
    });
    // Faltinsen et al. 2000, fig. 7: sway x = A cos(2πt/T) = A sin(ωt + 90°).
    let mut faltinsen = sloshing(1.73, 1.15, 0.6, 20.0);
    let omega = 2.0 * std::f64::consts::PI / 1.3;
    faltinsen.motion.harmonic = vec![HarmonicSection {
        dof: Dof::Sway,
        amplitude: 0.032,
        omega,
        phase_deg: 90.0,
    }];
    faltinsen.motion.omega = omega;
    faltinsen.gauges = vec![GaugeSection {
        name: "left".into(),
        x: -0.5 * 1.73 + 0.05,
    }];
    let fa = data!("pysph-sloshing/faltinsen_2000_fig7_elevation.csv");
    cases.push(ValidationCase {
        name: "faltinsen",
        title: "Sway sloshing, elevation 0.05 m from the left wall: Faltinsen et al. 2000, fig. 7",
        assumptions: "The sway x = A cos(2πt/T) starts abruptly at t = 0 from rest, as the PySPH script does; the elevation is the gauge's reading minus its still-water reading.",
        case: faltinsen,
        duration: 10.0,
        comparisons: vec![Comparison {
            name: "elevation",
            data: fa.0,
            data_file: fa.1,
            measured: Measured::Gauge(0),
            scale: 1.0,
            time_scale: 1.0,
            labels: ("t (s)", "η (m)"),
        }],
    });
    // Bouscasse et al. 2013, series 5: L = 1 m, h = 0.03 L, sway 2.333 h at 1.231 ω_1.
    let depth = 0.03;
    let mut bouscasse = sloshing(1.0, 0.3, depth, 6.0);
    let omega_1 = crate::geometry::sloshing_frequency(1, 1.0, depth);
    bouscasse.motion.harmonic = vec![HarmonicSection {
        dof: Dof::Sway,
        amplitude: 2.333 * depth,
        omega: 1.231 * omega_1,
        phase_deg: 0.0,
    }];
    bouscasse.motion.omega = 1.231 * omega_1;
    bouscasse.gauges = vec![GaugeSection {
        name: "left".into(),
        x: -0.5 + 0.05,
    }];
    let bo = data!("pysph-sloshing/bouscasse_2013_series5_elevation.csv");
    // SOURCE.md labels the time column t [s], but PySPH's st_bouscasse.py, where the block is
    // used, plots it against t/T (T = 2π/ω = 3.0 s) up to t = 33 s, and the measured crests
    // repeat every 0.99 units: once per forcing period. The suite reads it as t/T.
    let period = 2.0 * std::f64::consts::PI / (1.231 * omega_1);
    cases.push(ValidationCase {
        name: "bouscasse",
        title: "Shallow-water sway sloshing (h/L = 0.03), elevation 0.05 m from the left wall: Bouscasse et al. 2013, series 5",
        assumptions: "SOURCE.md gives no tank height (0.3 m used, closed) and no phase of the sway (A sin ωt from rest assumed, as PySPH's st_bouscasse.py does). SOURCE.md labels the time column t [s], but the script the data come from plots them against t/T, T = 2π/ω = 3.0 s, and the measured crests repeat every 0.99 units, once per forcing period: the column is read as t/T (8.5-11 periods).",
        case: bouscasse,
        duration: 11.0 * period,
        comparisons: vec![Comparison {
            name: "elevation",
            data: bo.0,
            data_file: bo.1,
            measured: Measured::Gauge(0),
            scale: 1.0,
            time_scale: 1.0 / period,
            labels: ("t/T", "η (m)"),
        }],
    });
    // Akyildiz & Unal 2006: pitch 4° at 2 rad/s, 75% of 0.62 m.
    let mut akyildiz = sloshing(0.92, 0.62, 0.75 * 0.62, 15.0);
    akyildiz.tank.bottom_above_axis = -0.31;
    akyildiz.motion.roll_amplitude_deg = 4.0;
    akyildiz.motion.omega = 2.0;
    akyildiz.probes = vec![
        ProbeSection {
            name: "probe2".into(),
            x: -0.46,
            y: -0.31 + 0.17,
        },
        ProbeSection {
            name: "probe8".into(),
            x: 0.46,
            y: -0.31 + 0.45,
        },
    ];
    let p2 = data!("pysph-sloshing/akyildiz_unal_2006_fig5_probe2.csv");
    let p8 = data!("pysph-sloshing/akyildiz_unal_2006_fig5_probe8.csv");
    cases.push(ValidationCase {
        name: "akyildiz_unal",
        title: "Pitch sloshing, wall pressure: Akyildiz & Unal 2006, fig. 5 (4°, 2 rad/s, 75% fill)",
        assumptions: "SOURCE.md does not say where points 1 and 3 are nor where the pitch axis is: point 1 is taken at the bottom of the left wall, point 3 at the bottom of the right wall, the axis at the tank's centre; the motion starts from rest without a ramp.",
        case: akyildiz,
        duration: 10.0,
        comparisons: [("probe2", p2), ("probe8", p8)]
            .into_iter()
            .enumerate()
            .map(|(k, (name, file))| Comparison {
                name,
                data: file.0,
                data_file: file.1,
                measured: Measured::Probe(k),
                scale: 1000.0,
                time_scale: 1.0,
                labels: ("t (s)", "p (kPa)"),
            })
            .collect(),
    });
    for c in &mut cases {
        // One whole "period" covering the run: the suite does not take first harmonics.
        if c.case.motion.roll_amplitude_deg == 0.0 && c.case.motion.harmonic.is_empty() {
            c.case.motion.omega = 2.0 * std::f64::consts::PI / c.duration;
        }
        c.case.motion.ramp_periods = 0.0;
        c.case.motion.transient_periods = 0.0;
        c.case.motion.periods = c.duration * c.case.motion.omega / (2.0 * std::f64::consts::PI);
        c.case.run.probe_interval = 1e-3;
    }
    cases
}

/// Parses a two-column data CSV with one header line (the embedded data always parse).
pub fn read_data(text: &str) -> Vec<(Real, Real)> {
    crate::io::read_number_rows(text, &[0, 1], "time, value")
        .expect("embedded validation data are numeric")
        .iter()
        .map(|r| (r[0], r[1]))
        .collect()
}

/// The simulated curves of one case, in the data's units: one (time, value) list per comparison.
#[derive(Debug, Clone, Default)]
pub struct Simulated {
    /// Per comparison, (scaled time, scaled value) samples.
    pub curves: Vec<Vec<(Real, Real)>>,
}

struct Recorder<'a> {
    validation: &'a ValidationCase,
    next: Real,
    gauge_zero: Vec<Option<Real>>,
    curves: Vec<Vec<(Real, Real)>>,
}

impl Observer for Recorder<'_> {
    fn step(&mut self, _: &Sample, simulation: &Simulation) -> std::io::Result<()> {
        let t = simulation.time();
        if t + 1e-12 < self.next {
            return Ok(());
        }
        self.next += self.validation.case.run.probe_interval;
        let case = &self.validation.case;
        for (k, c) in self.validation.comparisons.iter().enumerate() {
            let value = match c.measured {
                Measured::Front => crate::probes::front_position(simulation, case),
                Measured::Probe(i) => {
                    let p = &case.probes[i];
                    crate::probes::probe_pressure(simulation, [p.x, p.y])
                }
                Measured::Gauge(i) => {
                    let reading =
                        crate::probes::gauge_elevation(simulation, case, case.gauges[i].x);
                    let zero = *self.gauge_zero[i].get_or_insert(reading);
                    reading - zero
                }
            };
            // A dry probe reads zero pressure.
            let value = if value.is_nan() { 0.0 } else { value };
            self.curves[k].push((t * c.time_scale, value / c.scale));
        }
        Ok(())
    }
}

/// Runs one validation case and returns its curves.
pub fn run_validation(validation: &ValidationCase) -> Result<Simulated, RunError> {
    let mut simulation = Simulation::new(&validation.case);
    settle(&mut simulation, 0.0, &mut Silent)?;
    let mut recorder = Recorder {
        validation,
        next: 0.0,
        gauge_zero: vec![None; validation.case.gauges.len()],
        curves: vec![Vec::new(); validation.comparisons.len()],
    };
    run_motion(simulation, &validation.case, &mut recorder)?;
    Ok(Simulated {
        curves: recorder.curves,
    })
}

/// RMS difference between the data and the simulated curve (interpolated linearly at the
/// data's times), over the data points inside the simulated time; and how many there were.
pub fn rms_error(data: &[(Real, Real)], simulated: &[(Real, Real)]) -> (Real, usize) {
    if simulated.len() < 2 {
        return (Real::NAN, 0);
    }
    let times: Vec<Real> = simulated.iter().map(|p| p.0).collect();
    let values: Vec<Real> = simulated.iter().map(|p| p.1).collect();
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let mut sum = 0.0;
    let mut count = 0;
    for &(t, value) in data.iter().filter(|(t, _)| *t >= t0 && *t <= t1) {
        let k = times.partition_point(|&s| s <= t).clamp(1, times.len() - 1);
        let w = (t - times[k - 1]) / (times[k] - times[k - 1]).max(Real::MIN_POSITIVE);
        let sim = values[k - 1] + w.clamp(0.0, 1.0) * (values[k] - values[k - 1]);
        sum += (sim - value).powi(2);
        count += 1;
    }
    if count == 0 {
        (Real::NAN, 0)
    } else {
        ((sum / count as Real).sqrt(), count)
    }
}

/// A failure while writing the validation report.
#[derive(Debug, thiserror::Error)]
pub enum ValidationReportError {
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] ReportError),
    /// A file or the folder could not be written.
    #[error("writing {path}: {source}")]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// One comparison's error, as written to `validation.csv`.
#[derive(Debug, Clone)]
pub struct ErrorRow {
    /// The comparison's name.
    pub comparison: &'static str,
    /// RMS difference at the measured times, in the data's units.
    pub rms: Real,
    /// Measured points compared.
    pub points: usize,
    /// The data's units (its value-axis label).
    pub units: &'static str,
}

/// The report folder: per comparison a figure (PNG and SVG) and the simulated curve (CSV), then
/// `validation.csv` and `index.html` at `finish`.
#[derive(Debug)]
pub struct Report {
    out: PathBuf,
    csv: String,
    table: String,
    sections: String,
}

fn write(path: PathBuf, text: &str) -> Result<(), ValidationReportError> {
    std::fs::write(&path, text).map_err(|source| ValidationReportError::Write { path, source })
}

impl Report {
    /// Starts a report in `out` (created if missing).
    pub fn new(out: &Path) -> Result<Self, ValidationReportError> {
        std::fs::create_dir_all(out).map_err(|source| ValidationReportError::Write {
            path: out.to_path_buf(),
            source,
        })?;
        Ok(Self {
            out: out.to_path_buf(),
            csv: String::from(
                "case,comparison,data_file,metric,value,points_compared,wall_seconds\n",
            ),
            table: String::new(),
            sections: String::new(),
        })
    }

    /// Adds one case's results (run in `wall_seconds`): writes its figures and curves and
    /// returns the error of each comparison.
    pub fn add(
        &mut self,
        case: &ValidationCase,
        simulated: &Simulated,
        wall_seconds: Real,
    ) -> Result<Vec<ErrorRow>, ValidationReportError> {
        self.sections.push_str(&format!(
            "<h2>{}</h2>\n<p>{}</p>\n<p><em>Assumptions:</em> {}</p>\n<p>Particle spacing dp = {:.4e} m, sound speed {:.1} m/s, {:.3} s simulated in {:.1} s.</p>\n",
            case.name,
            case.title,
            case.assumptions,
            case.case.sph.particle_spacing,
            case.case.sph.sound_speed,
            case.duration,
            wall_seconds
        ));
        let mut rows = Vec::new();
        for (comparison, curve) in case.comparisons.iter().zip(&simulated.curves) {
            let data = read_data(comparison.data);
            let (rms, points) = rms_error(&data, curve);
            let stem = self.out.join(format!("{}_{}", case.name, comparison.name));
            draw_comparison(
                &stem,
                &format!("{}: {}", case.name, comparison.name),
                comparison.labels,
                curve,
                &data,
            )?;
            let (time_label, value_label) = comparison.labels;
            let mut text = format!(
                "{},{}\n",
                time_label.replace(',', ";"),
                value_label.replace(',', ";")
            );
            for (t, value) in curve {
                text.push_str(&format!("{t:.6},{value:.6}\n"));
            }
            write(PathBuf::from(format!("{}.csv", stem.display())), &text)?;
            self.csv.push_str(&format!(
                "{},{},{},rms_{},{:.5},{},{:.1}\n",
                case.name,
                comparison.name,
                comparison.data_file,
                value_label.replace(',', ";"),
                rms,
                points,
                wall_seconds
            ));
            self.table.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{:.4} ({})</td><td>{}</td></tr>\n",
                case.name, comparison.name, rms, value_label, points
            ));
            let image = format!("{}_{}.png", case.name, comparison.name);
            self.sections
                .push_str(&format!("<p><img src=\"{image}\" alt=\"{image}\"></p>\n"));
            rows.push(ErrorRow {
                comparison: comparison.name,
                rms,
                points,
                units: value_label,
            });
        }
        Ok(rows)
    }

    /// Records a case whose simulation stopped with `error`: a `failed` row per comparison in
    /// `validation.csv` (no value), and the error in the index, so that one failing case does
    /// not hide the others' results.
    pub fn add_failure(&mut self, case: &ValidationCase, error: &str) {
        let error = error.replace(['\n', ','], " ");
        for comparison in &case.comparisons {
            self.csv.push_str(&format!(
                "{},{},{},failed: {},,0,\n",
                case.name, comparison.name, comparison.data_file, error
            ));
            self.table.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>failed</td><td>0</td></tr>\n",
                case.name, comparison.name
            ));
        }
        self.sections.push_str(&format!(
            "<h2>{}</h2>\n<p>{}</p>\n<p><strong>The simulation stopped:</strong> {}</p>\n",
            case.name, case.title, error
        ));
    }

    /// Writes `validation.csv` and `index.html`; returns the path of the latter.
    pub fn finish(self) -> Result<PathBuf, ValidationReportError> {
        let mut html = String::from(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>slosh validation</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:auto}img{max-width:100%}td,th{padding:2px 8px;text-align:left}</style></head><body>\n<h1>slosh validation</h1>\n",
        );
        html.push_str(&format!("<p>slosh {}. Each figure: the simulation (line) and the digitised experiment (triangles). The error is the RMS difference at the measured times, in the units of the data.</p>\n<table><tr><th>case</th><th>comparison</th><th>RMS error</th><th>points</th></tr>\n", env!("CARGO_PKG_VERSION")));
        html.push_str(&self.table);
        html.push_str("</table>\n");
        html.push_str(&self.sections);
        html.push_str("</body></html>\n");
        write(self.out.join("validation.csv"), &self.csv)?;
        let index = self.out.join("index.html");
        write(index.clone(), &html)?;
        Ok(index)
    }
}
