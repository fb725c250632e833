//! The `slosh` command line: parses arguments, reads the case, draws progress and calls the library.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use slosh::analysis::{response, whole_period_window};
use slosh::case::{Case, DEFAULT_CASE_TOML};
use slosh::io::{read_signal, signal_columns, summary_text, RunWriter};
use slosh::run::{run_case, Observer, Sample};
use slosh::solver::Simulation;
use slosh::Real;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// SPH simulation of liquid sloshing in a tank under forced roll: the liquid moment about the
/// roll axis, its first-harmonic amplitude and phase lag.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, global = true)]
    threads: Option<usize>,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one roll frequency and analyse the moment.
    Run {
        /// Case file (TOML); the paper's case when omitted (`slosh case` prints it).
        case: Option<PathBuf>,
        /// Roll frequency ω (rad/s), overriding the case.
        #[arg(long)]
        omega: Option<Real>,
        /// Periods to simulate after settling, overriding the case.
        #[arg(long)]
        periods: Option<Real>,
        /// Output folder.
        #[arg(long, default_value = "slosh-run")]
        out: PathBuf,
        /// Write VTK particle snapshots (ParaView) every T seconds of simulated time.
        #[arg(long, value_name = "T")]
        vtk_every: Option<Real>,
    },
    /// Print the embedded default case (the paper's) as a TOML file to start from.
    Case,
    /// First harmonic of a measured signal (CSV: time s, angle, moment), the angle's own first
    /// harmonic giving the reference phase.
    Analyze {
        /// Signal CSV; slosh's own timeseries.csv is recognised by its header.
        signal: PathBuf,
        /// Frequency ω (rad/s) of the motion.
        #[arg(long)]
        omega: Real,
        /// Leading periods to leave out as transient.
        #[arg(long, default_value_t = 0.0)]
        transient_periods: Real,
    },
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    if let Some(threads) = cli.threads {
        if threads == 0 {
            bail!("--threads must be at least 1");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .context("setting up the thread pool")?;
    }
    match cli.command {
        Command::Run {
            case,
            omega,
            periods,
            out,
            vtk_every,
        } => run(case.as_deref(), omega, periods, &out, vtk_every),
        Command::Case => {
            print!("{DEFAULT_CASE_TOML}");
            Ok(())
        }
        Command::Analyze {
            signal,
            omega,
            transient_periods,
        } => analyze(&signal, omega, transient_periods),
    }
}

/// Reads the case file, or the embedded paper case.
fn load_case(path: Option<&Path>) -> Result<Case> {
    match path {
        None => Ok(Case::paper()),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading case file {}", path.display()))?;
            Case::from_toml(&text).with_context(|| format!("in case file {}", path.display()))
        }
    }
}

/// Writes the case file, the time series and the summary, with a progress bar.
struct CliObserver {
    writer: RunWriter,
    bar: ProgressBar,
}

impl Observer for CliObserver {
    fn step(&mut self, sample: &Sample, simulation: &Simulation) -> std::io::Result<()> {
        self.writer.step(sample, simulation)
    }

    fn progress(&mut self, time: Real, start: Real, end: Real) {
        let fraction = (time - start) / (end - start);
        self.bar.set_position((fraction * 1000.0) as u64);
        let phase = if time < 0.0 { "settling" } else { "rolling" };
        self.bar
            .set_message(format!("{phase} t = {time:.3} s of {end:.2} s"));
    }
}

fn run(
    case_path: Option<&Path>,
    omega: Option<Real>,
    periods: Option<Real>,
    out: &Path,
    vtk_every: Option<Real>,
) -> Result<()> {
    let mut case = load_case(case_path)?;
    if let Some(omega) = omega {
        case.motion.omega = omega;
    }
    if let Some(periods) = periods {
        case.motion.periods = periods;
    }
    case.validate().context("after the command-line overrides")?;
    if let Some(every) = vtk_every {
        if !(every.is_finite() && every > 0.0) {
            bail!("--vtk-every must be a positive number of seconds, got {every}");
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("case.toml"), case.to_toml())?;
    let writer = RunWriter::create(out, case.tank.width, case.run.output_interval, vtk_every)?;
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% {msg} [{elapsed_precise}, eta {eta}]")
            .expect("valid template"),
    );
    let mut observer = CliObserver { writer, bar };
    let started = Instant::now();
    let result = run_case(&case, &mut observer);
    observer.writer.finish()?;
    observer.bar.finish_and_clear();
    let result = match result {
        Ok(result) => result,
        Err(error) => {
            std::fs::write(
                out.join("summary.toml"),
                format!("# run failed\nerror = {:?}\n", error.to_string()),
            )?;
            bail!(
                "{error}\n(the time series up to the failure is in {})",
                out.join("timeseries.csv").display()
            );
        }
    };
    let summary = summary_text(&result, case.motion.omega, started.elapsed().as_secs_f64());
    std::fs::write(out.join("summary.toml"), &summary)?;
    print!("{summary}");
    println!("# outputs in {}", out.display());
    Ok(())
}

fn analyze(path: &Path, omega: Real, transient_periods: Real) -> Result<()> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let signal = read_signal(&text, signal_columns(&text))
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("in {}", path.display()))?;
    let first = signal.times[0];
    let last = signal.times[signal.times.len() - 1];
    let window = whole_period_window(first, last, omega, transient_periods)?;
    let r = response(&signal.times, &signal.angles, &signal.moments, omega, window)?;
    println!("omega_rad_per_s = {omega}");
    println!("analysis_start_s = {:.6}", window.start);
    println!("analysis_end_s = {:.6}", window.end);
    println!("analysis_periods = {}", window.periods);
    println!("moment_amplitude = {:.6e}", r.moment.amplitude);
    println!("angle_amplitude = {:.6e}", r.angle.amplitude);
    println!("phase_lag_deg = {:.3}", r.phase_lag.to_degrees());
    println!("in_phase = {:.6e}", r.in_phase());
    println!("counteracting = {:.6e}", r.counteracting());
    Ok(())
}
