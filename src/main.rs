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

/// Writes to standard output like `print!`, but ends the process quietly when the reader has
/// gone (`slosh … | head`), where `print!` would panic on the broken pipe.
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write;
        if let Err(error) = write!(std::io::stdout(), $($arg)*) {
            exit_on_closed_output(error);
        }
    }};
}

/// `say_raw!` with a newline, as `println!`.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        if let Err(error) = writeln!(std::io::stdout(), $($arg)*) {
            exit_on_closed_output(error);
        }
    }};
}

/// Ends the process quietly when standard output was closed by its reader; reports anything
/// else on standard error.
fn exit_on_closed_output(error: std::io::Error) {
    if error.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: writing to standard output: {error}");
    std::process::exit(1);
}

/// SPH simulation of liquid sloshing in a tank under forced roll: the liquid moment about the
/// roll axis, its first-harmonic amplitude and phase lag.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Worker threads (default: all cores). Results do not depend on it. For `bench`, the
    /// comma-separated thread counts to time each resolution with (default 1,2).
    #[arg(long, global = true, value_delimiter = ',')]
    threads: Vec<usize>,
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
        /// Leading periods left out of the analysis, overriding the case.
        #[arg(long)]
        transient_periods: Option<Real>,
        /// Output folder.
        #[arg(long, default_value = "slosh-run")]
        out: PathBuf,
        /// Write VTK particle snapshots (ParaView) every T seconds of simulated time.
        #[arg(long, value_name = "T")]
        vtk_every: Option<Real>,
    },
    /// The frequency sweep: one run per roll frequency (in parallel), results.csv and the paper's
    /// figures; finished frequencies are kept and skipped when run again.
    Sweep {
        /// Case file (TOML); the paper's case when omitted.
        case: Option<PathBuf>,
        /// Frequencies (rad/s), comma separated; default the paper's 32 from 0.24 to 8.21.
        #[arg(long, value_delimiter = ',', conflicts_with = "range")]
        omegas: Option<Vec<Real>>,
        /// Evenly spaced frequencies FROM:TO:COUNT (rad/s).
        #[arg(long, value_name = "FROM:TO:COUNT")]
        range: Option<String>,
        /// Output folder.
        #[arg(long, default_value = "slosh-sweep")]
        out: PathBuf,
        /// Recompute frequencies that are already finished.
        #[arg(long)]
        force: bool,
        /// Measured or published points to overlay (CSV: omega, amplitude N·m, phase deg).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Free-surface pictures at the sweep frequencies nearest to these (rad/s).
        #[arg(long, value_delimiter = ',', default_value = "4.34,4.87")]
        surface_omegas: Vec<Real>,
        /// Multiplies the analysed periods of the window policy (2 doubles the window).
        #[arg(long, default_value_t = 1.0)]
        window_scale: Real,
    },
    /// Redraw every figure of a sweep folder from its results, without recomputing.
    Report {
        /// The sweep's output folder.
        dir: PathBuf,
        /// Measured or published points to overlay (CSV: omega, amplitude N·m, phase deg).
        #[arg(long)]
        reference: Option<PathBuf>,
    },
    /// Speed benchmark: the default case rolled at ω_1 for a fixed simulated time at several
    /// resolutions and thread counts, one table row per configuration.
    Bench {
        /// Approximate fluid particle counts (the paper's is 2519).
        #[arg(long, value_delimiter = ',', default_value = "2519,40000")]
        particles: Vec<usize>,
        /// Simulated seconds of roll timed per configuration.
        #[arg(long, default_value_t = 0.2)]
        sim_time: Real,
        /// Untimed warm-up steps before each configuration.
        #[arg(long, default_value_t = 20)]
        warmup_steps: u64,
        /// Also write the table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Instead of the table, time the whole default sweep (the paper's 32 frequencies,
        /// default windows, all cores) in a temporary folder: the sweep's speed target.
        #[arg(long, conflicts_with_all = ["particles", "sim_time", "warmup_steps"])]
        sweep: bool,
    },
    /// One benchmark configuration in this process (used by `bench` to measure peak memory).
    #[command(hide = true)]
    BenchOne {
        #[arg(long)]
        particles: usize,
        #[arg(long)]
        sim_time: Real,
        #[arg(long)]
        warmup_steps: u64,
    },
    /// The validation suite: each case next to its digitised experiment; per comparison a
    /// figure and the simulated curve (CSV), validation.csv (one error figure per comparison)
    /// and index.html in the output folder.
    Validate {
        /// Run only this case (`--list` shows the names).
        #[arg(long = "case")]
        only: Option<String>,
        /// List the cases and stop.
        #[arg(long)]
        list: bool,
        /// Particle spacing divided by this factor in every case (2: twice as many particles
        /// across, about 8 times the run time), for convergence checks.
        #[arg(long, default_value_t = 1.0)]
        refine: Real,
        /// Output folder.
        #[arg(long, default_value = "slosh-validation")]
        out: PathBuf,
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
        /// What the phase lag is measured against: roll (the angle column), or, in slosh's own
        /// timeseries.csv, sway or heave (the axis' x or y).
        #[arg(long, default_value = "roll")]
        reference: slosh::motion::Dof,
    },
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    if let Some(bad) = cli.threads.iter().find(|&&t| t == 0) {
        bail!("--threads must be at least 1, got {bad}");
    }
    let is_bench = matches!(cli.command, Command::Bench { .. });
    if !is_bench && cli.threads.len() > 1 {
        bail!(
            "--threads takes one count (a list only for `slosh bench`), got {:?}",
            cli.threads
        );
    }
    let sweep_bench = matches!(cli.command, Command::Bench { sweep: true, .. });
    if sweep_bench && cli.threads.len() > 1 {
        bail!("--sweep times the sweep on one thread pool: give --threads one count");
    }
    if let (false, Some(&threads)) = (is_bench && !sweep_bench, cli.threads.first()) {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .context("setting up the thread pool")?;
    }
    // The command itself runs on a worker of the pool: its parallel loops then start on the
    // calling thread instead of handing every loop over to the pool and waiting for it.
    rayon::scope(move |_| dispatch(cli))
}

/// Runs the parsed command.
fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            case,
            omega,
            periods,
            transient_periods,
            out,
            vtk_every,
        } => run(
            case.as_deref(),
            Overrides {
                omega,
                periods,
                transient_periods,
            },
            &out,
            vtk_every,
        ),
        Command::Sweep {
            case,
            omegas,
            range,
            out,
            force,
            reference,
            surface_omegas,
            window_scale,
        } => sweep(
            case.as_deref(),
            omegas,
            range.as_deref(),
            &out,
            force,
            reference.as_deref(),
            &surface_omegas,
            window_scale,
        ),
        Command::Report { dir, reference } => report(&dir, reference.as_deref()),
        Command::Bench {
            sweep: true, csv, ..
        } => bench_sweep(csv.as_deref()),
        Command::Bench {
            particles,
            sim_time,
            warmup_steps,
            csv,
            sweep: false,
        } => bench(
            &particles,
            if cli.threads.is_empty() {
                &[1, 2]
            } else {
                &cli.threads
            },
            sim_time,
            warmup_steps,
            csv.as_deref(),
        ),
        Command::BenchOne {
            particles,
            sim_time,
            warmup_steps,
        } => {
            let case = slosh::bench::case_for(&Case::paper(), particles, sim_time);
            slosh::bench::validate(&case)?;
            let row = slosh::bench::bench_one(&case, warmup_steps)?;
            say!("{}", row.to_csv());
            Ok(())
        }
        Command::Validate {
            only,
            list,
            refine,
            out,
        } => validate(only.as_deref(), list, refine, &out),
        Command::Case => {
            say_raw!("{DEFAULT_CASE_TOML}");
            Ok(())
        }
        Command::Analyze {
            signal,
            omega,
            transient_periods,
            reference,
        } => analyze(&signal, omega, transient_periods, reference),
    }
}

/// Reads the case file, or the embedded paper case.
fn load_case(path: Option<&Path>) -> Result<Case> {
    match path {
        None => Ok(Case::paper()),
        Some(path) => Case::load(path).with_context(|| format!("in case file {}", path.display())),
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

/// Command-line values that replace the case's.
struct Overrides {
    omega: Option<Real>,
    periods: Option<Real>,
    transient_periods: Option<Real>,
}

fn run(
    case_path: Option<&Path>,
    overrides: Overrides,
    out: &Path,
    vtk_every: Option<Real>,
) -> Result<()> {
    let mut case = load_case(case_path)?;
    if let Some(omega) = overrides.omega {
        case.motion.omega = omega;
    }
    if let Some(periods) = overrides.periods {
        case.motion.periods = periods;
        // Keep the transient inside a shortened run unless it was given too.
        if overrides.transient_periods.is_none() && case.motion.transient_periods > periods - 1.0 {
            case.motion.transient_periods = (periods - 1.0).max(0.0);
            case.motion.ramp_periods = case.motion.ramp_periods.min(case.motion.transient_periods);
        }
    }
    if let Some(transient) = overrides.transient_periods {
        case.motion.transient_periods = transient;
    }
    case.validate()
        .context("after the command-line overrides")?;
    if let Some(every) = vtk_every {
        if !(every.is_finite() && every > 0.0) {
            bail!("--vtk-every must be a positive number of seconds, got {every}");
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("case.toml"), case.to_toml())?;
    let writer = RunWriter::create(out, case.tank.width, case.run.output_interval, vtk_every)?
        .with_probes(out, &case)?;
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
    say_raw!("{summary}");
    say!("# outputs in {}", out.display());
    Ok(())
}

fn analyze(
    path: &Path,
    omega: Real,
    transient_periods: Real,
    reference: slosh::motion::Dof,
) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let columns = signal_columns(&text, reference)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("in {}", path.display()))?;
    let signal = read_signal(&text, columns)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("in {}", path.display()))?;
    let first = signal.times[0];
    let last = signal.times[signal.times.len() - 1];
    let window = whole_period_window(first, last, omega, transient_periods)?;
    let r = response(
        &signal.times,
        &signal.angles,
        &signal.moments,
        omega,
        window,
    )?;
    say!("omega_rad_per_s = {omega}");
    say!("analysis_start_s = {:.6}", window.start);
    say!("analysis_end_s = {:.6}", window.end);
    say!("analysis_periods = {}", window.periods);
    say!("moment_amplitude = {:.6e}", r.moment.amplitude);
    say!("reference_amplitude = {:.6e}", r.angle.amplitude);
    say!("phase_lag_deg = {:.3}", r.phase_lag.to_degrees());
    say!("phase_reference = \"{}\"", reference.name());
    say!("in_phase = {:.6e}", r.in_phase());
    say!("counteracting = {:.6e}", r.counteracting());
    Ok(())
}

/// Parses `FROM:TO:COUNT`.
fn parse_range(text: &str) -> Result<Vec<Real>> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        bail!("--range must be FROM:TO:COUNT, got `{text}`");
    }
    let from: Real = parts[0]
        .parse()
        .with_context(|| format!("--range FROM `{}`", parts[0]))?;
    let to: Real = parts[1]
        .parse()
        .with_context(|| format!("--range TO `{}`", parts[1]))?;
    let count: usize = parts[2]
        .parse()
        .with_context(|| format!("--range COUNT `{}`", parts[2]))?;
    if count == 0 {
        bail!("--range COUNT must be at least 1");
    }
    Ok(slosh::sweep::evenly_spaced(from, to, count))
}

/// Progress of a sweep: one overall bar and a line per running frequency.
struct SweepBars {
    multi: indicatif::MultiProgress,
    overall: ProgressBar,
    running: std::sync::Mutex<Vec<(Real, ProgressBar)>>,
}

impl SweepBars {
    /// The overall bar for `count` frequencies; lines are added as frequencies start.
    fn new(count: usize) -> Self {
        let multi = indicatif::MultiProgress::new();
        let overall = multi.add(ProgressBar::new(count as u64));
        overall.set_style(
            ProgressStyle::with_template(
                "sweep {bar:40} {pos}/{len} frequencies [{elapsed_precise}, eta {eta}]",
            )
            .expect("valid template"),
        );
        Self {
            multi,
            overall,
            running: std::sync::Mutex::new(Vec::new()),
        }
    }
}

impl slosh::sweep::SweepObserver for SweepBars {
    fn started(&self, omega: Real, _end: Real) {
        let bar = self.multi.add(ProgressBar::new(1000));
        bar.set_style(
            ProgressStyle::with_template("  ω = {prefix:>6} rad/s {bar:30} {percent:>3}% {msg}")
                .expect("valid template"),
        );
        bar.set_prefix(format!("{omega:.3}"));
        self.running
            .lock()
            .expect("not poisoned")
            .push((omega, bar));
    }

    fn progress(&self, omega: Real, time: Real, end: Real) {
        let running = self.running.lock().expect("not poisoned");
        if let Some((_, bar)) = running.iter().find(|(w, _)| *w == omega) {
            let fraction = if time < 0.0 { 0.0 } else { time / end };
            bar.set_position((fraction * 1000.0) as u64);
            bar.set_message(format!("t = {time:.2} of {end:.2} s"));
        }
    }

    fn finished(&self, result: &slosh::sweep::FrequencyResult, computed: bool) {
        let mut running = self.running.lock().expect("not poisoned");
        if let Some(k) = running.iter().position(|(w, _)| *w == result.omega) {
            let (_, bar) = running.remove(k);
            bar.finish_and_clear();
            self.multi.remove(&bar);
        }
        self.overall.inc(1);
        let how = if computed { "computed" } else { "already done" };
        self.multi.suspend(|| {
            say!(
                "ω = {:.3} rad/s: amplitude {:.4} N·m, phase lag {:.1}° ({how})",
                result.omega,
                result.amplitude_nm,
                result.phase_lag_deg
            )
        });
    }
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    case_path: Option<&Path>,
    omegas: Option<Vec<Real>>,
    range: Option<&str>,
    out: &Path,
    force: bool,
    reference: Option<&Path>,
    surface_omegas: &[Real],
    window_scale: Real,
) -> Result<()> {
    let case = load_case(case_path)?;
    let omegas = match (omegas, range) {
        (Some(list), _) => list,
        (None, Some(range)) => parse_range(range)?,
        (None, None) => slosh::sweep::paper_omegas(),
    };
    if let Some(bad) = omegas.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        bail!("every frequency must be a positive number of rad/s, got {bad}");
    }
    if !(window_scale.is_finite() && window_scale > 0.0) {
        bail!("--window-scale must be positive, got {window_scale}");
    }
    // Every frequency's case must be valid too (e.g. its window).
    for &omega in &omegas {
        slosh::sweep::frequency_case(&case, omega, window_scale)
            .0
            .validate()
            .with_context(|| format!("the case at ω = {omega} rad/s"))?;
    }
    let folder = slosh::sweep::SweepFolder::open(out, &case)?;
    if let Some(reference) = reference {
        let text = std::fs::read_to_string(reference)
            .with_context(|| format!("reading {}", reference.display()))?;
        slosh::report::Reference::from_csv(&text)
            .map_err(anyhow::Error::msg)
            .with_context(|| format!("in {}", reference.display()))?;
        std::fs::write(out.join("reference.csv"), text)?;
    }
    // Surface pictures at the sweep frequencies nearest to those asked for.
    let surface: Vec<Real> = surface_omegas
        .iter()
        .filter_map(|target| {
            omegas
                .iter()
                .cloned()
                .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
        })
        .collect();
    let bars = SweepBars::new(omegas.len());
    let started = Instant::now();
    let outcome = slosh::sweep::run_sweep(
        &case,
        &omegas,
        window_scale,
        &folder,
        force,
        &surface,
        &bars,
    );
    bars.overall.finish_and_clear();
    let outcome = match outcome {
        Ok(outcome) => outcome,
        Err(error) => {
            // Draw what finished before reporting the failure: those results are kept.
            if folder.all_results().map(|r| !r.is_empty()).unwrap_or(false) {
                report(out, None)?;
            }
            return Err(error.into());
        }
    };
    say!(
        "{} frequencies computed, {} already done, in {:.1} s",
        outcome.computed.len(),
        outcome.skipped.len(),
        started.elapsed().as_secs_f64()
    );
    report(out, None)
}

fn report(dir: &Path, reference: Option<&Path>) -> Result<()> {
    let case_path = dir.join("case.toml");
    let case = load_case(Some(&case_path))
        .with_context(|| format!("{} is not a sweep folder", dir.display()))?;
    let folder = slosh::sweep::SweepFolder::open(dir, &case)?;
    let results = folder.write_results_csv()?;
    if results.is_empty() {
        bail!("{} holds no finished frequency yet", dir.display());
    }
    let reference_path = reference
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join("reference.csv"));
    let reference = if reference_path.exists() {
        let text = std::fs::read_to_string(&reference_path)?;
        slosh::report::Reference::from_csv(&text)
            .map_err(anyhow::Error::msg)
            .with_context(|| format!("in {}", reference_path.display()))?
    } else {
        slosh::report::Reference::default()
    };
    let figures = dir.join("figures");
    let mut files = slosh::report::draw_response_figures(&figures, &case, &results, &reference)?;
    for r in &results {
        for which in ["theta0", "thetamax"] {
            let path = folder.surface_path(r.omega, which);
            if let Ok(text) = std::fs::read_to_string(&path) {
                let snapshot = slosh::sweep::Snapshot::from_csv(&text)
                    .with_context(|| format!("reading {}", path.display()))?;
                let stem = figures.join(format!("surface_omega_{:.4}_{which}", r.omega));
                files.extend(slosh::report::draw_surface_figure(
                    &stem, &case, &snapshot, r.omega,
                )?);
            }
        }
    }
    say!("results: {}", dir.join("results.csv").display());
    for file in files {
        say!("figure: {}", file.display());
    }
    Ok(())
}

/// Runs each configuration in a child process (so that peak memory is its own) and prints the
/// table.
fn bench(
    particles: &[usize],
    threads: &[usize],
    sim_time: Real,
    warmup_steps: u64,
    csv: Option<&Path>,
) -> Result<()> {
    if !(sim_time.is_finite() && sim_time > 0.0) {
        bail!("--sim-time must be a positive number of seconds, got {sim_time}");
    }
    if let Some(bad) = particles.iter().find(|&&n| n < 100) {
        bail!("--particles must be at least 100 each, got {bad}");
    }
    for &n in particles {
        slosh::bench::validate(&slosh::bench::case_for(&Case::paper(), n, sim_time))
            .with_context(|| format!("--particles {n}"))?;
    }
    let exe = std::env::current_exe().context("locating the slosh binary")?;
    say!(
        "{:>8} {:>8} {:>7} {:>8} {:>10} {:>9} {:>12} {:>14} {:>10} {:>9} {:>10}",
        "fluid",
        "boundary",
        "threads",
        "steps",
        "mean dt s",
        "wall s",
        "wall/sim s",
        "particle-st/s",
        "peak MiB",
        "rebuilds",
        "neighbors"
    );
    let mut rows = vec![slosh::bench::BenchRow::CSV_HEADER.to_string()];
    for &n in particles {
        for &t in threads {
            let output = std::process::Command::new(&exe)
                .args(["--threads", &t.to_string(), "bench-one"])
                .args([
                    "--particles",
                    &n.to_string(),
                    "--sim-time",
                    &sim_time.to_string(),
                ])
                .args(["--warmup-steps", &warmup_steps.to_string()])
                .output()
                .context("running a benchmark configuration")?;
            if !output.status.success() {
                bail!(
                    "benchmark at {n} particles, {t} threads failed: {}",
                    String::from_utf8_lossy(&output.stderr)
                );
            }
            let line = String::from_utf8_lossy(&output.stdout).trim().to_string();
            let row = slosh::bench::BenchRow::from_csv(&line)
                .with_context(|| format!("unreadable benchmark row `{line}`"))?;
            say!(
                "{:>8} {:>8} {:>7} {:>8} {:>10.3e} {:>9.2} {:>12.2} {:>14.3e} {:>10} {:>9} {:>10.1}",
                row.fluid_particles,
                row.boundary_particles,
                row.threads,
                row.steps,
                row.mean_dt,
                row.wall_seconds,
                row.wall_per_simulated_second(),
                row.particle_steps_per_second(),
                row.peak_memory_bytes
                    .map(|b| format!("{:.1}", b as Real / 1048576.0))
                    .unwrap_or_else(|| "n/a".into()),
                row.list_rebuilds,
                row.neighbors_per_particle,
            );
            rows.push(line);
        }
    }
    if let Some(path) = csv {
        std::fs::write(path, rows.join("\n") + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// Times the whole default sweep in a fresh temporary folder and prints one row.
fn bench_sweep(csv: Option<&Path>) -> Result<()> {
    let case = Case::paper();
    let omegas = slosh::sweep::paper_omegas();
    let dir = std::env::temp_dir().join(format!("slosh-bench-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let folder = slosh::sweep::SweepFolder::open(&dir, &case)?;
    let simulated: Real = omegas
        .iter()
        .map(|&omega| {
            let (c, _) = slosh::sweep::frequency_case(&case, omega, 1.0);
            c.motion.periods * c.period()
        })
        .sum::<Real>()
        + case.run.settling_time;
    let bars = SweepBars::new(omegas.len());
    let started = Instant::now();
    let outcome = slosh::sweep::run_sweep(&case, &omegas, 1.0, &folder, true, &[], &bars);
    let wall = started.elapsed().as_secs_f64();
    bars.overall.finish_and_clear();
    let _ = std::fs::remove_dir_all(&dir);
    let outcome = outcome?;
    let steps: u64 = outcome.results.iter().map(|r| r.steps).sum();
    let threads = rayon::current_num_threads();
    say!(
        "default sweep: {} frequencies, {steps} steps, {simulated:.1} simulated s (settling once), {wall:.1} wall s ({:.1} min) on {threads} threads",
        outcome.results.len(),
        wall / 60.0
    );
    if let Some(path) = csv {
        std::fs::write(
            path,
            format!(
                "frequencies,steps,simulated_s,wall_s,threads\n{},{steps},{simulated:.3},{wall:.3},{threads}\n",
                outcome.results.len()
            ),
        )
        .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn validate(only: Option<&str>, list: bool, refine: Real, out: &Path) -> Result<()> {
    if !(refine.is_finite() && refine > 0.0) {
        bail!("--refine must be a positive number (particles across each length), got {refine}");
    }
    let suite = slosh::validate::suite();
    if list {
        for c in &suite {
            say!("{:<22} {}", c.name, c.title);
        }
        return Ok(());
    }
    let cases: Vec<_> = match only {
        Some(name) => {
            let found: Vec<_> = suite.into_iter().filter(|c| c.name == name).collect();
            if found.is_empty() {
                bail!("no validation case `{name}` (slosh validate --list shows them)");
            }
            found
        }
        None => suite,
    };
    let cases: Vec<_> = cases.into_iter().map(|c| c.refined(refine)).collect();
    for c in &cases {
        c.case.validate().with_context(|| {
            format!(
                "--refine {refine} leaves validation case {} invalid",
                c.name
            )
        })?;
    }
    let mut report = slosh::validate::Report::new(out)?;
    for c in &cases {
        let bar = ProgressBar::new_spinner();
        bar.set_message(format!("validating {}", c.name));
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        let started = Instant::now();
        let result = slosh::validate::run_validation(c);
        bar.finish_and_clear();
        let simulated = result.with_context(|| format!("validation case {}", c.name))?;
        let wall = started.elapsed().as_secs_f64();
        for row in report.add(c, &simulated, wall)? {
            say!(
                "{:<22} {:<10} RMS error {:.4} ({}) over {} points [{:.1} s]",
                c.name,
                row.comparison,
                row.rms,
                row.units,
                row.points,
                wall
            );
        }
    }
    let index = report.finish()?;
    say!("report: {}", index.display());
    Ok(())
}
