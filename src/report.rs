//! The paper's figures from a sweep's results: moment amplitude (fig. 7), phase lag (fig. 6),
//! phase diagram (fig. 8), and free-surface pictures (figs. 9-12), each as PNG and SVG.

use crate::case::Case;
use crate::geometry::sloshing_frequency;
use crate::motion::Pose;
use crate::sweep::{FrequencyResult, Snapshot, SweepFolder};
use crate::Real;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Measured or published points to overlay: ω (rad/s), amplitude (N·m), phase lag (degrees).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reference {
    /// (ω, amplitude, phase) rows.
    pub points: Vec<[Real; 3]>,
}

impl Reference {
    /// Parses a CSV of `omega,amplitude,phase` (header line and `#` comments allowed).
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let rows = crate::io::read_number_rows(text, &[0, 1, 2], "omega, amplitude, phase")?;
        Ok(Self {
            points: rows.iter().map(|r| [r[0], r[1], r[2]]).collect(),
        })
    }
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("drawing {path}: {message}")]
pub struct ReportError {
    /// The figure file.
    pub path: String,
    /// What failed.
    pub message: String,
}

const FONT: &str = "dejavu-sans";
const SIZE: (u32, u32) = (900, 600);

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans: figures render the same on a machine without fonts.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Something drawn the same way on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static;
}

/// Draws one figure into `stem`.png and `stem`.svg.
fn both_formats(
    stem: &Path,
    size: (u32, u32),
    figure: &impl Figure,
) -> Result<Vec<PathBuf>, ReportError> {
    register_font();
    // Appended, not `with_extension`: stems hold frequencies like `omega_4.3400`.
    let svg = PathBuf::from(format!("{}.svg", stem.display()));
    let png = PathBuf::from(format!("{}.png", stem.display()));
    let fail = |path: &Path, message: String| ReportError {
        path: path.display().to_string(),
        message,
    };
    {
        let area = SVGBackend::new(&svg, size).into_drawing_area();
        figure.draw(&area).map_err(|m| fail(&svg, m))?;
        area.present().map_err(|e| fail(&svg, e.to_string()))?;
    }
    {
        let area = BitMapBackend::new(&png, size).into_drawing_area();
        figure.draw(&area).map_err(|m| fail(&png, m))?;
        area.present().map_err(|e| fail(&png, e.to_string()))?;
    }
    Ok(vec![png, svg])
}

/// A curve in pieces (broken where it is undefined).
type Pieces = Vec<Vec<(Real, Real)>>;

/// A dashed reference curve of a chart.
struct Dashed {
    label: String,
    pieces: Pieces,
    /// Whether the chart's range takes it in (a bounded curve); if not (a curve with poles),
    /// it is clipped to the range of the rest.
    widens_range: bool,
}

/// One simulated series of a chart: its legend label and points, and error bars (x, low, high)
/// where the points have a spread to show.
struct SphPoints {
    label: String,
    points: Vec<(Real, Real)>,
    bars: Vec<(Real, Real, Real)>,
    /// The points whose window had not settled (`FrequencyResult::unsteady_warning`), ringed.
    unsteady: Vec<(Real, Real)>,
}

/// The legend of the rings around points whose window had not settled.
const UNSTEADY_LABEL: &str = "ringed: window not settled (halves differ > 3% or 3°)";

/// The marker shape of an SPH series.
#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Square,
}

/// Colour and marker of the k-th SPH series (cycled): blue circles first, as the single-sweep
/// figures have always been drawn, then purple squares, apart from the red reference triangles,
/// the green quasi-static line and the orange linear theory.
const SPH_STYLES: [(RGBColor, Marker); 2] = [
    (RGBColor(0, 0, 255), Marker::Circle),
    (RGBColor(130, 40, 170), Marker::Square),
];

/// Half the side of a square marker and the radius of a circle one (pixels).
const MARKER_SIZE: i32 = 4;

/// A scatter-and-line chart of y against x, with vertical marks at the sloshing frequencies.
struct Chart<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    /// The simulated series, each joined by a line and drawn in its `SPH_STYLES` style.
    sph: Vec<SphPoints>,
    reference: Vec<(Real, Real)>,
    line: Option<(&'a str, Vec<(Real, Real)>)>,
    /// A reference drawn dashed in pieces (a theory with poles).
    dashed: Option<Dashed>,
    marks: Vec<(String, Real)>,
    equal_axes: bool,
    /// Draw a marker at every SPH point (off for dense time series).
    markers: bool,
}

fn range_of(values: impl Iterator<Item = Real>) -> (Real, Real) {
    let (mut low, mut high) = (Real::INFINITY, Real::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        low = low.min(v);
        high = high.max(v);
    }
    if !low.is_finite() {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (high - low).max(1e-9);
    (low - pad, high + pad)
}

impl Figure for Chart<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(|e| e.to_string())?;
        let bar_ends: Vec<(Real, Real)> = self
            .sph
            .iter()
            .flat_map(|s| s.bars.iter())
            .flat_map(|&(x, low, high)| [(x, low), (x, high)])
            .collect();
        let all = self
            .sph
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(&bar_ends)
            .chain(&self.reference)
            .chain(self.line.iter().flat_map(|(_, l)| l.iter()))
            .chain(
                self.dashed
                    .iter()
                    .filter(|d| d.widens_range)
                    .flat_map(|d| d.pieces.iter().flatten()),
            );
        let (mut x0, mut x1) = range_of(all.clone().map(|p| p.0));
        let (mut y0, mut y1) = range_of(all.map(|p| p.1));
        if self.equal_axes {
            x0 = x0.min(0.0);
            y0 = y0.min(0.0);
            let span = (x1 - x0).max(y1 - y0);
            x1 = x0 + span;
            y1 = y0 + span;
        }
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, (FONT, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .label_style((FONT, 15))
            .draw()
            .map_err(|e| e.to_string())?;
        draw_marks(&mut chart, &self.marks, (x0, x1), (y0, y1), 0.0)?;
        let dashed_pieces = self
            .dashed
            .as_ref()
            .map(|d| clipped_pieces(&d.pieces, (y0, y1)))
            .unwrap_or_default();
        if let Some(Dashed { label, .. }) = &self.dashed {
            let style = ShapeStyle::from(&RGBColor(200, 100, 0)).stroke_width(2);
            for (k, piece) in dashed_pieces.iter().enumerate() {
                let series = chart
                    .draw_series(DashedLineSeries::new(piece.iter().copied(), 8, 5, style))
                    .map_err(|e| e.to_string())?;
                if k == 0 {
                    series
                        .label(label.as_str())
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
                }
            }
        }
        if let Some((label, line)) = &self.line {
            chart
                .draw_series(LineSeries::new(line.iter().cloned(), GREEN.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(*label)
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], GREEN.stroke_width(2)));
        }
        let bars_label = "bars: ± s.d. of the single periods";
        let labelled_bars = self.sph.iter().position(|s| !s.bars.is_empty());
        for (k, series) in self.sph.iter().enumerate() {
            let (colour, marker) = SPH_STYLES[k % SPH_STYLES.len()];
            let bars = chart
                .draw_series(
                    series
                        .bars
                        .iter()
                        .map(|&(x, low, high)| PathElement::new([(x, low), (x, high)], colour)),
                )
                .map_err(|e| e.to_string())?;
            if labelled_bars == Some(k) {
                bars.label(bars_label).legend(move |(x, y)| {
                    PathElement::new([(x + 10, y - 6), (x + 10, y + 6)], colour)
                });
            }
            let caps = series
                .bars
                .iter()
                .flat_map(|&(x, low, high)| [(x, low), (x, high)]);
            chart
                .draw_series(
                    caps.map(|end| {
                        EmptyElement::at(end) + PathElement::new([(-3, 0), (3, 0)], colour)
                    }),
                )
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(
                    series.points.iter().cloned(),
                    colour.stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
            let markers = if self.markers {
                series.points.as_slice()
            } else {
                &[]
            };
            let style = colour.filled();
            let (r, label) = (MARKER_SIZE, series.label.as_str());
            match marker {
                Marker::Circle => {
                    chart
                        .draw_series(markers.iter().map(|p| Circle::new(*p, r, style)))
                        .map_err(|e| e.to_string())?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), r, style));
                }
                Marker::Square => {
                    chart
                        .draw_series(markers.iter().map(|p| {
                            EmptyElement::at(*p) + Rectangle::new([(-r, -r), (r, r)], style)
                        }))
                        .map_err(|e| e.to_string())?
                        .label(label)
                        .legend(move |(x, y)| {
                            Rectangle::new([(x + 10 - r, y - r), (x + 10 + r, y + r)], style)
                        });
                }
            }
        }
        // Rings around the points whose window had not settled, in red, one legend entry.
        let ringed: Vec<(Real, Real)> = if self.markers {
            self.sph.iter().flat_map(|s| s.unsteady.clone()).collect()
        } else {
            Vec::new()
        };
        if !ringed.is_empty() {
            let ring = RED.stroke_width(2);
            chart
                .draw_series(
                    ringed
                        .iter()
                        .map(|p| Circle::new(*p, MARKER_SIZE + 4, ring)),
                )
                .map_err(|e| e.to_string())?
                .label(UNSTEADY_LABEL)
                .legend(move |(x, y)| Circle::new((x + 10, y), MARKER_SIZE + 4, ring));
        }
        if !self.reference.is_empty() {
            chart
                .draw_series(
                    self.reference
                        .iter()
                        .map(|p| TriangleMarker::new(*p, 6, RED.filled())),
                )
                .map_err(|e| e.to_string())?
                .label("reference")
                .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, RED.filled()));
        }
        let mut drawn: Vec<&[(Real, Real)]> = dashed_pieces.iter().map(Vec::as_slice).collect();
        let mut labels: Vec<&str> = Vec::new();
        if let (Some(dashed), false) = (&self.dashed, dashed_pieces.is_empty()) {
            labels.push(&dashed.label);
        }
        if let Some((label, line)) = &self.line {
            drawn.push(line);
            labels.push(label);
        }
        for series in &self.sph {
            drawn.push(&series.points);
            labels.push(&series.label);
        }
        if labelled_bars.is_some() {
            drawn.push(&bar_ends);
            labels.push(bars_label);
        }
        if !ringed.is_empty() {
            drawn.push(&ringed);
            labels.push(UNSTEADY_LABEL);
        }
        if !self.reference.is_empty() {
            // Each triangle on its own, not joined.
            drawn.extend(self.reference.iter().map(std::slice::from_ref));
            labels.push("reference");
        }
        draw_legend(&mut chart, &drawn, &labels)
    }
}

/// The sloshing frequencies ω_1, ω_2, ... of the case, for the vertical marks.
fn sloshing_marks(case: &Case) -> Vec<(String, Real)> {
    (1..=4)
        .map(|n| {
            (
                format!("ω{n}"),
                sloshing_frequency(n, case.tank.breadth, case.liquid.depth),
            )
        })
        .collect()
}

/// The linear-theory first harmonic over a sweep's ω range, in pieces broken at its poles
/// (and, for the phase lag, where it jumps between 0° and 180°).
struct LinearCurves {
    label: String,
    amplitude: Pieces,
    phase_lag: Pieces,
}

/// Samples per linear-theory curve.
const LINEAR_SAMPLES: usize = 600;

/// `Case::linear_theory_response` from ω = `low` to `high`; None for a motion it does not
/// describe or an empty range (a single frequency).
fn linear_theory_curves(case: &Case, (low, high): (Real, Real)) -> Option<LinearCurves> {
    case.linear_theory_response()?;
    let (tank, roll_amplitude) = (case.linear_tank(), case.roll_amplitude());
    if high <= low {
        return None;
    }
    let mut amplitude: Pieces = vec![Vec::new()];
    let mut phase_lag: Pieces = vec![Vec::new()];
    let mut previous: Option<(Real, Real)> = None;
    for k in 0..=LINEAR_SAMPLES {
        let omega = low + (high - low) * k as Real / LINEAR_SAMPLES as Real;
        let (a, lag) = crate::linear_theory::first_harmonic(&tank, omega, roll_amplitude);
        let a = a * case.tank.width;
        if let Some((previous_omega, previous_lag)) = previous {
            let pole = (1..=9).step_by(2).any(|n| {
                let pole = sloshing_frequency(n, case.tank.breadth, case.liquid.depth);
                previous_omega < pole && pole <= omega
            });
            if pole {
                amplitude.push(Vec::new());
            }
            if pole || lag != previous_lag {
                phase_lag.push(Vec::new());
            }
        }
        previous = Some((omega, lag));
        amplitude.last_mut()?.push((omega, a));
        phase_lag.last_mut()?.push((omega, lag));
    }
    Some(LinearCurves {
        label: format!("linear theory at θa = {}°", case.motion.roll_amplitude_deg),
        amplitude,
        phase_lag,
    })
}

/// The pieces cut where they leave [y0, y1] (a pole's branches), dropping what is outside.
fn clipped_pieces(pieces: &[Vec<(Real, Real)>], (y0, y1): (Real, Real)) -> Pieces {
    let mut out = Vec::new();
    for piece in pieces {
        let mut current = Vec::new();
        for &(x, y) in piece {
            if y.is_finite() && (y0..=y1).contains(&y) {
                current.push((x, y));
            } else if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
        }
        if current.len() > 1 {
            out.push(current);
        }
    }
    out.retain(|p| p.len() > 1);
    out
}

fn chart_files(stem: &Path, chart: &Chart) -> Result<Vec<PathBuf>, ReportError> {
    both_formats(stem, SIZE, chart)
}

/// One sweep's results on the response figures, with the legend label of its SPH model.
#[derive(Debug, Clone, Copy)]
pub struct SweepSeries<'a> {
    /// Legend label (`sph_model_label` of the sweep's case).
    pub label: &'a str,
    /// The sweep's results, by increasing ω.
    pub results: &'a [FrequencyResult],
}

/// The legend label of a case's SPH series: its wall model, kernel and particle spacing, and the
/// options that change the model when set (h/dp off the kernel's default, no-slip walls, the
/// smooth wall pressure force, density diffusion, particle shifting), e.g. "SPH, dummy walls, Wendland C2, dp = 2.8 mm": two sweeps
/// of one tank on one figure are told apart by what was simulated.
pub fn sph_model_label(case: &Case) -> String {
    let sph = &case.sph;
    let mut parts = vec![
        "SPH".to_string(),
        sph.walls.description().to_string(),
        sph.kernel.description().to_string(),
    ];
    if sph.smoothing_ratio() != sph.kernel.default_smoothing_ratio() {
        parts.push(format!("h/dp = {}", sph.smoothing_ratio()));
    }
    if sph.wall_slip != crate::case::WallSlip::Free {
        parts.push(format!("{} walls", sph.wall_slip.name()));
    }
    if sph.wall_pressure_force != crate::case::WallPressureForce::Central {
        parts.push(format!("{} wall pressure", sph.wall_pressure_force.name()));
    }
    if sph.density_diffusion != 0.0 {
        parts.push(format!("δ-SPH δ = {}", sph.density_diffusion));
    }
    if sph.particle_shifting != 0.0 {
        parts.push(format!("shifting A = {}", sph.particle_shifting));
    }
    // Millimetres to three decimals, trailing zeros dropped (0.0028 m: "2.8").
    let millimetres = format!("{:.3}", sph.particle_spacing * 1e3);
    let millimetres = millimetres.trim_end_matches('0').trim_end_matches('.');
    parts.push(format!("dp = {millimetres} mm"));
    parts.join(", ")
}

/// Each series' (x, y) points of its results, with a bar of ± `spread` about y where it gives
/// one (the period-to-period standard deviation).
fn series_points(
    sweeps: &[SweepSeries],
    point: impl Fn(&FrequencyResult) -> (Real, Real),
    spread: impl Fn(&FrequencyResult) -> Option<Real>,
) -> Vec<SphPoints> {
    sweeps
        .iter()
        .map(|s| SphPoints {
            label: s.label.to_string(),
            points: s.results.iter().map(&point).collect(),
            bars: s
                .results
                .iter()
                .filter_map(|r| {
                    let (x, y) = point(r);
                    spread(r)
                        .filter(|d| d.is_finite() && *d > 0.0)
                        .map(|d| (x, y - d, y + d))
                })
                .collect(),
            unsteady: s
                .results
                .iter()
                .filter(|r| r.unsteady_warning().is_some())
                .map(&point)
                .collect(),
        })
        .collect()
}

/// Draws the amplitude, phase-lag and phase-diagram figures into `dir`, one SPH series per
/// sweep (the first in blue circles, the next in purple squares); returns the files. The
/// sloshing marks, the linear theory (over every sweep's ω range) and the quasi-static curve are
/// `case`'s, drawn once: the sweeps must be of its tank and roll (`curve_differences`).
pub fn draw_response_figures(
    dir: &Path,
    case: &Case,
    sweeps: &[SweepSeries],
    reference: &Reference,
) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let marks = sloshing_marks(case);
    let mut quasi_static: Vec<(Real, Real)> = sweeps
        .iter()
        .flat_map(|s| s.results.iter())
        .map(|r| (r.omega, r.quasi_static_amplitude_nm))
        .collect();
    quasi_static.sort_by(|a, b| a.0.total_cmp(&b.0));
    quasi_static.dedup_by(|a, b| a.0 == b.0);
    let linear = match (quasi_static.first(), quasi_static.last()) {
        (Some(first), Some(last)) => linear_theory_curves(case, (first.0, last.0)),
        _ => None,
    };
    let mut files = chart_files(
        &dir.join("amplitude"),
        &Chart {
            title: "Moment amplitude (first harmonic), cf. paper fig. 7",
            x_label: "ω (rad/s)",
            y_label: "moment amplitude (N·m)",
            sph: series_points(
                sweeps,
                |r| (r.omega, r.amplitude_nm),
                |r| r.amplitude_period_sd_nm,
            ),
            reference: reference.points.iter().map(|p| (p[0], p[1])).collect(),
            line: Some(("quasi-static", quasi_static)),
            dashed: linear.as_ref().map(|l| Dashed {
                label: l.label.clone(),
                pieces: l.amplitude.clone(),
                widens_range: false,
            }),
            marks: marks.clone(),
            equal_axes: false,
            markers: true,
        },
    )?;
    files.extend(chart_files(
        &dir.join("phase_lag"),
        &Chart {
            title: "Phase lag of the moment behind the roll, cf. paper fig. 6",
            x_label: "ω (rad/s)",
            y_label: "phase lag (degrees)",
            sph: series_points(
                sweeps,
                |r| (r.omega, r.phase_lag_deg),
                |r| r.phase_lag_period_sd_deg,
            ),
            reference: reference.points.iter().map(|p| (p[0], p[2])).collect(),
            line: None,
            dashed: linear.map(|l| Dashed {
                label: l.label,
                pieces: l.phase_lag,
                widens_range: true,
            }),
            marks,
            equal_axes: false,
            markers: true,
        },
    )?);
    files.extend(chart_files(
        &dir.join("phase_diagram"),
        &Chart {
            title: "Phase diagram, cf. paper fig. 8",
            x_label: "M·cos φ, in phase with the roll (N·m)",
            y_label: "M·sin φ, counteracting (N·m)",
            sph: series_points(sweeps, |r| (r.in_phase_nm, r.counteracting_nm), |_| None),
            reference: reference
                .points
                .iter()
                .map(|p| {
                    let phase = p[2].to_radians();
                    (p[1] * phase.cos(), p[1] * phase.sin())
                })
                .collect(),
            line: None,
            dashed: None,
            marks: Vec::new(),
            equal_axes: true,
            markers: true,
        },
    )?);
    Ok(files)
}

/// A simulated curve (line) next to measured points (triangles), as `stem`.png and .svg.
pub fn draw_comparison(
    stem: &Path,
    title: &str,
    labels: (&str, &str),
    simulated: &[(Real, Real)],
    measured: &[(Real, Real)],
) -> Result<Vec<PathBuf>, ReportError> {
    chart_files(
        stem,
        &Chart {
            title,
            x_label: labels.0,
            y_label: labels.1,
            sph: vec![SphPoints {
                label: "SPH (slosh)".to_string(),
                points: simulated.to_vec(),
                bars: Vec::new(),
                unsteady: Vec::new(),
            }],
            reference: measured.to_vec(),
            line: None,
            dashed: None,
            marks: Vec::new(),
            equal_axes: false,
            markers: false,
        },
    )
}

/// Colour of a value in [0, 1] on a blue-to-red scale.
fn colour(value: Real) -> RGBColor {
    let v = value.clamp(0.0, 1.0);
    RGBColor(
        (255.0 * v) as u8,
        (80.0 + 100.0 * (1.0 - (2.0 * v - 1.0).abs())) as u8,
        (255.0 * (1.0 - v)) as u8,
    )
}

/// A free-surface picture.
struct Surface<'a> {
    case: &'a Case,
    snapshot: &'a Snapshot,
    title: String,
}

impl Figure for Surface<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        draw_surface(area, self.case, self.snapshot, &self.title)
    }
}

fn draw_surface<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    case: &Case,
    snapshot: &Snapshot,
    title: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let pose = Pose::tilted(snapshot.angle);
    let corners = case.tank_shape().corners_in(&pose);
    let (x0, x1) = range_of(corners.iter().map(|c| c[0]));
    let (y0, y_top) = range_of(corners.iter().map(|c| c[1]));
    // Equal scales on both axes: the plotting area is about (width − 80) × (height − 90) pixels.
    let (width, height) = area.dim_in_pixel();
    let aspect = (height as Real - 90.0) / (width as Real - 80.0);
    let y1 = (y0 + (x1 - x0) * aspect).min(y_top.max(y0 + 1e-6));
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT, 13))
        .disable_mesh()
        .draw()
        .map_err(|e| e.to_string())?;
    let outline: Vec<(Real, Real)> = corners
        .iter()
        .chain(std::iter::once(&corners[0]))
        .map(|c| (c[0], c[1]))
        .collect();
    chart
        .draw_series(LineSeries::new(outline, BLACK.stroke_width(2)))
        .map_err(|e| e.to_string())?;
    let p_max = snapshot.particles.iter().map(|p| p[4]).fold(1.0, Real::max);
    chart
        .draw_series(
            snapshot
                .particles
                .iter()
                .map(|p| Circle::new((p[0], p[1]), 2, colour(p[4] / p_max).filled())),
        )
        .map_err(|e| e.to_string())?;
    // Velocity vectors: the fastest particle's arrow is 4% of the tank breadth.
    let v_max = snapshot
        .particles
        .iter()
        .map(|p| p[2].hypot(p[3]))
        .fold(1e-9, Real::max);
    let scale = 0.04 * case.tank.breadth / v_max;
    chart
        .draw_series(snapshot.particles.iter().step_by(2).map(|p| {
            PathElement::new(
                [(p[0], p[1]), (p[0] + scale * p[2], p[1] + scale * p[3])],
                BLACK.mix(0.6).stroke_width(1),
            )
        }))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Top of the pressure colour scale: twice the still-water bottom pressure 2ρ0 g h, so pictures
/// of different frequencies share one scale and the (noisy) weakly compressible pressure of a
/// few particles does not wash out the rest.
fn pressure_scale(case: &Case) -> Real {
    2.0 * case.liquid.density * crate::GRAVITY * case.liquid.depth
}

/// Free-surface picture of one snapshot (particles coloured by pressure, velocity vectors, the
/// tank outline in its rolled position), as `stem`.png and .svg.
pub fn draw_surface_figure(
    stem: &Path,
    case: &Case,
    snapshot: &Snapshot,
    omega: Real,
) -> Result<Vec<PathBuf>, ReportError> {
    let title = format!(
        "ω = {omega:.2} rad/s, θ = {:.1}°, t = {:.2} s; pressure blue 0 to red {:.0} Pa; arrows: velocity",
        snapshot.angle.to_degrees(),
        snapshot.time,
        pressure_scale(case)
    );
    // Wide enough for the tank's aspect, at most 1400 × 700 pixels.
    let tank_aspect = (case.tank.height / case.tank.breadth).clamp(0.2, 1.0);
    let size = (1400, (1400.0 * tank_aspect + 120.0).min(700.0) as u32);
    both_formats(
        stem,
        size,
        &Surface {
            case,
            snapshot,
            title,
        },
    )
}

/// What `redraw_sweep` drew.
#[derive(Debug, Clone, Default)]
pub struct Redrawn {
    /// `results.csv`.
    pub results_csv: PathBuf,
    /// Every figure file written.
    pub figures: Vec<PathBuf>,
    /// Result files left out (failed their checks), with the reason.
    pub rejected: Vec<crate::sweep::Rejected>,
    /// Results drawn.
    pub results: usize,
    /// Frequencies that failed in a sweep of the folder and have no result, with why.
    pub failures: Vec<crate::sweep::FailureRecord>,
    /// The drawn frequencies (rad/s) whose response still drifts over its window, with the
    /// warning (`FrequencyResult::unsteady_warning`).
    pub unsteady: Vec<(Real, String)>,
}

/// The failed frequencies of `records` for a message: empty, or "; failed: ω = … rad/s (…)".
fn failed_list(records: &[crate::sweep::FailureRecord]) -> String {
    if records.is_empty() {
        return String::new();
    }
    let each: Vec<String> = records
        .iter()
        .map(|r| format!("ω = {} rad/s ({})", r.omega, r.error))
        .collect();
    format!("; failed: {}", each.join("; "))
}

/// Why a sweep folder could not be redrawn.
#[derive(Debug, thiserror::Error)]
pub enum RedrawError {
    /// The folder's results could not be read or written.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// A figure failed.
    #[error(transparent)]
    Figure(#[from] ReportError),
    /// A surface snapshot is damaged.
    #[error("{0}: not a free-surface snapshot written by slosh")]
    Snapshot(String),
    /// The folder holds no result that passes its checks (and these failed frequencies).
    #[error("{folder} holds no finished frequency yet{}", failed_list(failures))]
    Empty {
        /// The folder.
        folder: String,
        /// Its failed frequencies.
        failures: Vec<crate::sweep::FailureRecord>,
    },
    /// The sweep to compare is of another tank or roll than the folder's.
    #[error(
        "{other} cannot be drawn on the figures of {folder}: the linear-theory and quasi-static curves are drawn once, so both sweeps must be of the same tank, liquid and roll, and {}",
        describe_differences(differences, folder, other)
    )]
    Incomparable {
        /// The folder redrawn.
        folder: String,
        /// The folder compared with it.
        other: String,
        /// The fields that differ.
        differences: Vec<FieldDifference>,
    },
}

/// A case field whose value differs between two cases.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldDifference {
    /// The field's dotted name in the case file (e.g. `tank.breadth`).
    pub field: String,
    /// Its value in the first case, as TOML (`absent` when left out).
    pub first: String,
    /// Its value in the second case.
    pub second: String,
}

fn describe_differences(differences: &[FieldDifference], first: &str, second: &str) -> String {
    differences
        .iter()
        .map(|d| {
            format!(
                "{} is {} in {first} but {} in {second}",
                d.field, d.first, d.second
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The case fields the curves drawn once on the response figures depend on, by dotted name
/// with their TOML value: the `tank` and `liquid` sections, the roll amplitude and heel, the
/// extra harmonic components and the motion table's contents.
fn curve_fields(case: &Case) -> std::collections::BTreeMap<String, String> {
    let mut fields = std::collections::BTreeMap::new();
    let value = |v: toml::Value| v.to_string();
    for (section, table) in [
        ("tank", toml::Value::try_from(&case.tank)),
        ("liquid", toml::Value::try_from(&case.liquid)),
    ] {
        if let Ok(toml::Value::Table(table)) = table {
            for (key, v) in table {
                fields.insert(format!("{section}.{key}"), value(v));
            }
        }
    }
    let motion = &case.motion;
    fields.insert(
        "motion.roll_amplitude_deg".into(),
        motion.roll_amplitude_deg.to_string(),
    );
    fields.insert("motion.heel_deg".into(), motion.heel_deg.to_string());
    if let Ok(harmonic) = toml::Value::try_from(&motion.harmonic) {
        fields.insert("motion.harmonic".into(), value(harmonic));
    }
    if let Some(csv) = &case.motion_table_csv {
        let name = motion.table.as_deref().unwrap_or("table");
        fields.insert(
            "motion.table".into(),
            format!(
                "{name} (contents {})",
                crate::case::checksum(csv.as_bytes())
            ),
        );
    }
    fields
}

/// The fields of `curve_fields` whose values differ between `first` and `second` (empty: the
/// two sweeps can share one figure's linear-theory and quasi-static curves).
pub fn curve_differences(first: &Case, second: &Case) -> Vec<FieldDifference> {
    let (a, b) = (curve_fields(first), curve_fields(second));
    let mut names: Vec<&String> = a.keys().chain(b.keys()).collect();
    names.sort();
    names.dedup();
    let shown = |fields: &std::collections::BTreeMap<String, String>, name: &str| {
        fields.get(name).cloned().unwrap_or_else(|| "absent".into())
    };
    names
        .into_iter()
        .filter(|name| a.get(*name) != b.get(*name))
        .map(|name| FieldDifference {
            field: name.clone(),
            first: shown(&a, name),
            second: shown(&b, name),
        })
        .collect()
}

/// Another sweep drawn beside a folder's own on its response figures (`slosh report DIR
/// --compare OTHER`): its folder and case.
#[derive(Debug, Clone, Copy)]
pub struct ComparedSweep<'a> {
    /// The other sweep's folder.
    pub folder: &'a SweepFolder,
    /// Its case.
    pub case: &'a Case,
}

/// The compared sweep's legend label and stored results, refusing a sweep of another tank or
/// roll than `case` (naming the fields) and one with no finished frequency.
fn compared_results(
    folder: &SweepFolder,
    case: &Case,
    other: ComparedSweep,
) -> Result<(String, crate::sweep::StoredResults), RedrawError> {
    let differences = curve_differences(case, other.case);
    if !differences.is_empty() {
        return Err(RedrawError::Incomparable {
            folder: folder.dir().display().to_string(),
            other: other.folder.dir().display().to_string(),
            differences,
        });
    }
    let stored = other.folder.stored_results()?;
    if stored.results.is_empty() {
        return Err(RedrawError::Empty {
            folder: other.folder.dir().display().to_string(),
            failures: other.folder.failures()?,
        });
    }
    Ok((sph_model_label(other.case), stored))
}

/// Rewrites `results.csv` and draws every figure of a sweep folder (the response figures with
/// `reference` overlaid, and the free-surface pictures of the frequencies that kept snapshots).
/// With `compared`, the response figures also draw that sweep's results as a second series
/// (its folder is only read); it is refused unless of the same tank and roll as `case`.
pub fn redraw_sweep(
    folder: &SweepFolder,
    case: &Case,
    reference: &Reference,
    compared: Option<ComparedSweep>,
) -> Result<Redrawn, RedrawError> {
    let other = compared
        .map(|other| compared_results(folder, case, other))
        .transpose()?;
    let mut stored = folder.write_results_csv()?;
    if stored.results.is_empty() {
        return Err(RedrawError::Empty {
            folder: folder.dir().display().to_string(),
            failures: folder.failures()?,
        });
    }
    let label = sph_model_label(case);
    let mut sweeps = vec![SweepSeries {
        label: &label,
        results: &stored.results,
    }];
    if let Some((label, other_stored)) = &other {
        sweeps.push(SweepSeries {
            label,
            results: &other_stored.results,
        });
    }
    let figures = folder.dir().join("figures");
    let mut files = draw_response_figures(&figures, case, &sweeps, reference)?;
    for r in &stored.results {
        for which in ["theta0", "thetamax"] {
            let path = folder.surface_path(r.omega, which);
            if let Ok(text) = std::fs::read_to_string(&path) {
                let snapshot = Snapshot::from_csv(&text)
                    .ok_or_else(|| RedrawError::Snapshot(path.display().to_string()))?;
                let stem = figures.join(format!("surface_omega_{:.4}_{which}", r.omega));
                files.extend(draw_surface_figure(&stem, case, &snapshot, r.omega)?);
            }
        }
    }
    let results = stored.results.len();
    let unsteady = stored
        .results
        .iter()
        .filter_map(|r| r.unsteady_warning().map(|w| (r.omega, w)))
        .collect();
    let failures = folder
        .failures()?
        .into_iter()
        .filter(|f| {
            !stored
                .results
                .iter()
                .any(|r| r.omega.to_bits() == f.omega.to_bits())
        })
        .collect();
    if let Some((_, other_stored)) = other {
        stored.rejected.extend(other_stored.rejected);
    }
    Ok(Redrawn {
        results_csv: folder.dir().join("results.csv"),
        figures: files,
        results,
        rejected: stored.rejected,
        failures,
        unsteady,
    })
}

/// Named curves against one x axis, with vertical marks, the y axis from zero (or below).
/// Vertical grey lines at the marks' x inside the chart, each labelled near the top; the k-th
/// label is lowered by `stagger`·k of the height.
fn draw_marks<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    marks: &[(String, Real)],
    (x0, x1): (Real, Real),
    (y0, y1): (Real, Real),
    stagger: Real,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    for (k, (label, x)) in marks.iter().enumerate() {
        if *x > x0 && *x < x1 {
            chart
                .draw_series(LineSeries::new(
                    [(*x, y0), (*x, y1)],
                    ShapeStyle::from(&RGBColor(150, 150, 150)).stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
            let y = y1 - (0.04 + stagger * k as Real) * (y1 - y0);
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*x, y),
                    (FONT, 14).into_font().color(&RGBColor(90, 90, 90)),
                )))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// The corners a legend may take, in order of preference when several hide as little.
const LEGEND_CORNERS: [SeriesLabelPosition; 4] = [
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::LowerLeft,
    SeriesLabelPosition::LowerRight,
];

/// Font size of legend labels (pixels).
const LEGEND_FONT: u32 = 15;

/// The corner of a plotting area of `area` pixels where a legend box of `legend` pixels
/// covers the fewest of `drawn` (pixels from the area's upper left), the earliest of
/// `LEGEND_CORNERS` on a tie. A long model label otherwise hides the points it names.
fn emptiest_corner(
    drawn: &[(i32, i32)],
    area: (i32, i32),
    legend: (i32, i32),
) -> SeriesLabelPosition {
    // plotters keeps a legend 5 px from the area's edges (`layout_label_area`).
    let edge = 5;
    let covered = |corner: &SeriesLabelPosition| {
        let left = match corner {
            SeriesLabelPosition::UpperLeft | SeriesLabelPosition::LowerLeft => edge,
            _ => area.0 - legend.0 - edge,
        };
        let top = match corner {
            SeriesLabelPosition::UpperLeft | SeriesLabelPosition::UpperRight => edge,
            _ => area.1 - legend.1 - edge,
        };
        drawn
            .iter()
            .filter(|(x, y)| {
                (left..=left + legend.0).contains(x) && (top..=top + legend.1).contains(y)
            })
            .count()
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperLeft);
    for corner in LEGEND_CORNERS {
        let count = covered(&corner);
        if count < best.0 {
            best = (count, corner);
        }
    }
    best.1
}

/// The pixels (from the plotting area's upper left) that the polylines `drawn` pass through,
/// sampled every 3 pixels or closer along each segment, those outside the area left out.
fn drawn_pixels<DB: DrawingBackend>(
    chart: &ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    drawn: &[&[(Real, Real)]],
) -> Vec<(i32, i32)> {
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let mut pixels = Vec::new();
    for line in drawn {
        let points: Vec<(i32, i32)> = line
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|p| {
                let (x, y) = chart.backend_coord(p);
                (x - xs.start, y - ys.start)
            })
            .collect();
        pixels.extend(points.first().copied());
        for pair in points.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 3).clamp(1, 10_000);
            pixels.extend(
                (1..=steps).map(|k| (a.0 + (b.0 - a.0) * k / steps, a.1 + (b.1 - a.1) * k / steps)),
            );
        }
    }
    let (width, height) = (xs.end - xs.start, ys.end - ys.start);
    pixels.retain(|(x, y)| (0..=width).contains(x) && (0..=height).contains(y));
    pixels
}

/// The legend of a chart's labelled series `labels`, in the corner of its plotting area where
/// it hides the fewest of the lines and points `drawn` (`emptiest_corner`).
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    drawn: &[&[(Real, Real)]],
    labels: &[&str],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let font = (FONT, LEGEND_FONT).into_font();
    let style = TextStyle::from(font.clone());
    let mut text = (0, 0);
    for label in labels {
        let (w, h) = chart
            .plotting_area()
            .estimate_text_size(label, &style)
            .map_err(|e| e.to_string())?;
        text = (
            text.0.max(w as i32),
            text.1 + (h as i32).max(LEGEND_FONT as i32),
        );
    }
    // plotters adds its key column (30 px) and a margin of 10 px on each side; a line is
    // taken as 1.25 of the text's height, rounded up here so the box is not underestimated.
    let legend = (text.0 + 30 + 20, text.1 * 5 / 4 + 20);
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let corner = emptiest_corner(
        &drawn_pixels(chart, drawn),
        (xs.end - xs.start, ys.end - ys.start),
        legend,
    );
    chart
        .configure_series_labels()
        .position(corner)
        .label_font(font)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// A cartesian chart on `area` with its caption, margins and labelled mesh drawn: the frame
/// shared by the curve and map figures.
fn framed_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    labels: (&str, &str),
    x: (Real, Real),
    y: (Real, Real),
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    String,
>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .label_style((FONT, 15))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

struct Curves<'a> {
    title: &'a str,
    labels: (&'a str, &'a str),
    curves: &'a [(String, Vec<(Real, Real)>)],
    marks: &'a [(String, Real)],
}

/// Colours of successive curves.
const CURVE_COLOURS: [RGBColor; 8] = [
    RGBColor(30, 90, 200),
    RGBColor(210, 40, 40),
    RGBColor(20, 150, 60),
    RGBColor(0, 0, 0),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

/// Curves with at most this many points get a marker at each (a study's few frequencies);
/// denser ones (a computed response) are drawn as lines only.
const MARKED_CURVE_POINTS: usize = 60;

impl Figure for Curves<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(|e| e.to_string())?;
        let points = || self.curves.iter().flat_map(|(_, c)| c.iter());
        let (x0, x1) = range_of(points().map(|p| p.0));
        let (y0, y1) = range_of(points().map(|p| p.1).chain(std::iter::once(0.0)));
        let mut chart = framed_chart(area, self.title, self.labels, (x0, x1), (y0, y1))?;
        // Labels staggered down the top, so that two close marks stay readable.
        draw_marks(&mut chart, self.marks, (x0, x1), (y0, y1), 0.05)?;
        for (k, (label, curve)) in self.curves.iter().enumerate() {
            let colour = CURVE_COLOURS[k % CURVE_COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    curve.iter().cloned(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            if curve.len() <= MARKED_CURVE_POINTS {
                chart
                    .draw_series(curve.iter().map(|p| Circle::new(*p, 3, colour.filled())))
                    .map_err(|e| e.to_string())?;
            }
        }
        let drawn: Vec<&[(Real, Real)]> = self.curves.iter().map(|(_, c)| c.as_slice()).collect();
        let labels: Vec<&str> = self
            .curves
            .iter()
            .map(|(label, _)| label.as_str())
            .collect();
        draw_legend(&mut chart, &drawn, &labels)
    }
}

/// Most samples per curve of a time series' figure (its CSV keeps more).
pub const FIGURE_SAMPLES: usize = 4000;

/// Thins a time series to at most `FIGURE_SAMPLES` points (every n-th) for a figure, each value
/// times `scale`.
pub fn thinned(times: &[Real], values: &[Real], scale: Real) -> Vec<(Real, Real)> {
    let stride = times.len().div_ceil(FIGURE_SAMPLES).max(1);
    times
        .iter()
        .zip(values)
        .step_by(stride)
        .map(|(t, v)| (*t, v * scale))
        .collect()
}

/// Draws named curves (lines) of y against x with vertical marks at `marks` (label, x), as
/// `stem`.png and .svg; `labels` are the x and y axis titles.
pub fn draw_curves(
    stem: &Path,
    title: &str,
    labels: (&str, &str),
    curves: &[(String, Vec<(Real, Real)>)],
    marks: &[(String, Real)],
) -> Result<Vec<PathBuf>, ReportError> {
    both_formats(
        stem,
        SIZE,
        &Curves {
            title,
            labels,
            curves,
            marks,
        },
    )
}

/// A map of `value` over (x, y) as coloured cells (blue low to red high) with the scale in the
/// title, as `stem`.png/.svg. Cells span halfway to their neighbours.
pub fn draw_map(
    stem: &Path,
    title: &str,
    labels: (&str, &str),
    cells: &[(Real, Real, Real)],
) -> Result<Vec<PathBuf>, ReportError> {
    let (low, high) = cells
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(l, h), c| {
            (l.min(c.2), h.max(c.2))
        });
    let title = format!("{title}: blue {low:.3} to red {high:.3}");
    both_formats(
        stem,
        SIZE,
        &Map {
            title: &title,
            labels,
            cells,
            range: (low, high),
        },
    )
}

struct Map<'a> {
    title: &'a str,
    labels: (&'a str, &'a str),
    cells: &'a [(Real, Real, Real)],
    range: (Real, Real),
}

/// The half-widths of cells centred on the sorted distinct `values`.
fn cell_edges(values: &mut Vec<Real>) -> Vec<(Real, Real)> {
    values.sort_by(|a, b| a.total_cmp(b));
    values.dedup();
    let n = values.len();
    (0..n)
        .map(|k| {
            let left = if k > 0 {
                values[k] - values[k - 1]
            } else if n > 1 {
                values[1] - values[0]
            } else {
                1.0
            };
            let right = if k + 1 < n {
                values[k + 1] - values[k]
            } else {
                left
            };
            (values[k] - 0.5 * left, values[k] + 0.5 * right)
        })
        .collect()
}

impl Figure for Map<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        area.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut xs: Vec<Real> = self.cells.iter().map(|c| c.0).collect();
        let mut ys: Vec<Real> = self.cells.iter().map(|c| c.1).collect();
        let x_edges = cell_edges(&mut xs);
        let y_edges = cell_edges(&mut ys);
        let (x0, x1) = (x_edges[0].0, x_edges[x_edges.len() - 1].1);
        let (y0, y1) = (y_edges[0].0, y_edges[y_edges.len() - 1].1);
        let mut chart = framed_chart(area, self.title, self.labels, (x0, x1), (y0, y1))?;
        let (low, high) = self.range;
        let span = (high - low).max(1e-300);
        let cell = |c: &(Real, Real, Real)| {
            let kx = xs.iter().position(|x| *x == c.0).expect("x of a cell");
            let ky = ys.iter().position(|y| *y == c.1).expect("y of a cell");
            let f = ((c.2 - low) / span).clamp(0.0, 1.0);
            let colour = RGBColor((255.0 * f) as u8, 60, (255.0 * (1.0 - f)) as u8);
            Rectangle::new(
                [
                    (x_edges[kx].0, y_edges[ky].0),
                    (x_edges[kx].1, y_edges[ky].1),
                ],
                colour.filled(),
            )
        };
        chart
            .draw_series(self.cells.iter().map(cell))
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::WallKind;
    use crate::sph::kernel::KernelShape;

    #[test]
    fn the_legend_goes_to_the_corner_it_hides_least() {
        let (area, legend) = ((800, 500), (300, 80));
        // Nothing drawn: the upper left, as before.
        assert!(matches!(
            emptiest_corner(&[], area, legend),
            SeriesLabelPosition::UpperLeft
        ));
        // A curve across the top left (a resonance peak at low frequency): another corner.
        let peak: Vec<(i32, i32)> = (0..400).map(|x| (x, 40)).collect();
        assert!(matches!(
            emptiest_corner(&peak, area, legend),
            SeriesLabelPosition::UpperRight
        ));
        // Points everywhere but the lower right.
        let mut most: Vec<(i32, i32)> = (0..800)
            .step_by(10)
            .flat_map(|x| (0..500).step_by(10).map(move |y| (x, y)))
            .collect();
        most.retain(|&(x, y)| x < 450 || y < 380);
        assert!(matches!(
            emptiest_corner(&most, area, legend),
            SeriesLabelPosition::LowerRight
        ));
    }

    #[test]
    fn the_sph_label_names_the_model_and_its_resolution() {
        let mut case = Case::paper();
        assert_eq!(
            sph_model_label(&case),
            "SPH, repulsive walls (the paper's), cubic spline, dp = 2.8 mm"
        );
        case.sph.walls = WallKind::Dummy;
        case.sph.kernel = KernelShape::WendlandC2;
        case.sph.smoothing_ratio = None;
        case.sph.density_diffusion = 0.1;
        case.sph.particle_spacing = 0.005;
        assert_eq!(
            sph_model_label(&case),
            "SPH, dummy walls, Wendland C2, δ-SPH δ = 0.1, dp = 5 mm"
        );
        case.sph.smoothing_ratio = Some(1.5);
        assert!(sph_model_label(&case).contains("h/dp = 1.5"));
    }

    #[test]
    fn only_the_tank_liquid_and_roll_must_agree() {
        let paper = Case::paper();
        let mut other = paper.clone();
        // Another model and resolution: the curves drawn once stay the same.
        other.sph.walls = WallKind::Dummy;
        other.sph.particle_spacing = 0.005;
        other.motion.omega = 4.0;
        assert_eq!(curve_differences(&paper, &other), Vec::new());
        other.motion.roll_amplitude_deg = 3.0;
        other.liquid.depth = 0.04;
        let fields: Vec<String> = curve_differences(&paper, &other)
            .into_iter()
            .map(|d| format!("{} {} {}", d.field, d.first, d.second))
            .collect();
        assert_eq!(
            fields,
            ["liquid.depth 0.03 0.04", "motion.roll_amplitude_deg 6 3"]
        );
    }
}
