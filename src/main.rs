//! The `slosh` command line: parses arguments, reads the case, draws progress and calls the library.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use slosh::analysis::{period_spread, response, whole_period_window};
use slosh::case::{Case, WallKind, DEFAULT_CASE_TOML};
use slosh::io::{read_signal, signal_columns};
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
    /// Lift the soft memory limit (4 GiB) on a run, sweep or validation; the machine's own
    /// memory stays a hard limit.
    #[arg(long, global = true)]
    allow_large: bool,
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
        /// Runs on, half the analysed periods at a time, while the window's later half differs
        /// from its earlier half by more than 3% or 3°, up to FACTOR times the case's periods
        /// in all (the transient grows, the analysed periods stay).
        #[arg(long, value_name = "FACTOR")]
        until_steady: Option<Real>,
    },
    /// The first sloshing mode's free decay: forced roll at ω_1, a smooth stop, the tank held
    /// still; the damped frequency and damping ratio of the liquid's moment, next to the
    /// laminar boundary-layer and artificial-viscosity estimates (decay.csv, decay.toml,
    /// figures/decay).
    Decay {
        /// Case file (TOML); the paper's case when omitted.
        case: Option<PathBuf>,
        /// Roll frequency of the forced part (rad/s); default the case's linear ω_1.
        #[arg(long, allow_negative_numbers = true)]
        omega: Option<Real>,
        /// Roll amplitude of the forced part (degrees); default the case's.
        #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
        amplitude: Option<Real>,
        /// Periods of forced roll (the case's ramp included) before the stop.
        #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
        forced_periods: Real,
        /// Periods with the tank held still after the stop (half a period).
        #[arg(long, default_value_t = 15.0, allow_negative_numbers = true)]
        free_periods: Real,
        /// Leading extrema (maxima and minima) of the smoothed free part left out of the fit.
        #[arg(long, default_value_t = 1)]
        skip_extrema: usize,
        /// Kinematic viscosity of the liquid for the laminar estimate (m²/s).
        #[arg(
            long,
            default_value_t = slosh::decay::WATER_KINEMATIC_VISCOSITY,
            allow_negative_numbers = true
        )]
        viscosity: Real,
        /// Output folder.
        #[arg(long, default_value = "slosh-decay")]
        out: PathBuf,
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
        /// Runs a frequency further, half a window at a time, while its window's later half
        /// differs from its earlier half by more than 3% or 3°, up to FACTOR times the policy's
        /// periods in all (the finer dp, the lighter the damping and the longer the start).
        #[arg(long, value_name = "FACTOR")]
        until_steady: Option<Real>,
    },
    /// A design study: a base case and axes of overrides (depth × amplitude × frequency ...),
    /// each point a stored, resumable run; study.csv in long form and its figures.
    Study {
        /// Study file (TOML): `case`, `[axes]` (a full grid) or `[[points]]`, `window_scale`,
        /// `until_steady`.
        study: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "slosh-study")]
        out: PathBuf,
        /// Recompute points that are already finished.
        #[arg(long)]
        force: bool,
        /// Under MPI: seconds after which a rank whose heartbeat is silent is taken as lost (its
        /// point is left unfinished, the study goes on; needs `mpirun --mca
        /// orte_enable_recovery 1` with OpenMPI).
        #[arg(long, default_value_t = 20.0)]
        rank_timeout: Real,
    },
    /// Redraw every figure of a sweep folder from its results, without recomputing.
    Report {
        /// The sweep's output folder.
        dir: PathBuf,
        /// Measured or published points to overlay (CSV: omega, amplitude N·m, phase deg).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Another sweep folder of the same tank, liquid and roll (e.g. another wall model):
        /// its points are drawn as a second SPH series on DIR's amplitude, phase-lag and
        /// phase-diagram figures, which are rewritten in DIR/figures (OTHER_DIR is only read;
        /// a later `slosh sweep` or `slosh report` of DIR alone draws DIR's series only).
        #[arg(long, value_name = "OTHER_DIR")]
        compare: Option<PathBuf>,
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
        /// Wall models (`sph.walls`) to time, each at every particle count and thread count.
        #[arg(long, value_delimiter = ',', default_value = "repulsive,dummy")]
        walls: Vec<WallKind>,
        /// Kernels (`sph.kernel`) to time, each with every wall model, at the kernel's default
        /// h/dp unless `--smoothing-ratio`.
        #[arg(long, value_delimiter = ',', default_value = "cubic-spline")]
        kernel: Vec<slosh::sph::kernel::KernelShape>,
        /// h/dp of every configuration (`sph.smoothing_ratio`); each kernel's default when
        /// omitted.
        #[arg(long, allow_negative_numbers = true)]
        smoothing_ratio: Option<Real>,
        /// δ of the density diffusion to time (`sph.density_diffusion`, 0 for none), each with
        /// every wall model and kernel.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "0",
            allow_negative_numbers = true
        )]
        diffusion: Vec<Real>,
        /// Also write the table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Instead of the table, time the whole default sweep (the paper's 32 frequencies,
        /// default windows, all cores) in a temporary folder: the sweep's speed target.
        #[arg(long, conflicts_with_all = ["particles", "sim_time", "warmup_steps", "walls", "kernel", "smoothing_ratio", "diffusion"])]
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
        /// The wall model; the case's own when omitted.
        #[arg(long)]
        walls: Option<WallKind>,
        /// The kernel; the case's own when omitted.
        #[arg(long)]
        kernel: Option<slosh::sph::kernel::KernelShape>,
        /// h/dp; the kernel's default (or the case's) when omitted.
        #[arg(long, allow_negative_numbers = true)]
        smoothing_ratio: Option<Real>,
        /// δ of the density diffusion; the case's own when omitted.
        #[arg(long, allow_negative_numbers = true)]
        diffusion: Option<Real>,
        /// The dummy walls' pressure force (`sph.wall_pressure_force`); the case's own when omitted.
        #[arg(long)]
        wall_pressure_force: Option<slosh::case::WallPressureForce>,
        /// The case to scale (e.g. with `sph.density_diffusion` set, to time a model option);
        /// the paper's case when omitted.
        #[arg(long)]
        case: Option<PathBuf>,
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
        /// Wall model of every case (`sph.walls`); each case's own (the paper's) when omitted.
        #[arg(long)]
        walls: Option<WallKind>,
        /// Kernel of every case (`sph.kernel`, at its default h/dp unless `--smoothing-ratio`); each case's own when
        /// omitted.
        #[arg(long)]
        kernel: Option<slosh::sph::kernel::KernelShape>,
        /// h/dp of every case (`sph.smoothing_ratio`); the kernel's default when omitted.
        #[arg(long, allow_negative_numbers = true)]
        smoothing_ratio: Option<Real>,
        /// δ of the density diffusion in every case (`sph.density_diffusion`; 0.1 is Molteni &
        /// Colagrossi's); each case's own (none) when omitted.
        #[arg(long, allow_negative_numbers = true)]
        diffusion: Option<Real>,
        /// The dummy walls' pressure force in every case (`sph.wall_pressure_force`: central or
        /// smooth); each case's own (central) when omitted.
        #[arg(long)]
        wall_pressure_force: Option<slosh::case::WallPressureForce>,
        /// Output folder.
        #[arg(long, default_value = "slosh-validation")]
        out: PathBuf,
    },
    /// The ship's roll with and without the stabilizer tank, in the frequency domain, from
    /// finished sweeps of the tank at one or more roll amplitudes: ship.csv and the figures.
    Ship {
        /// Case file with a [ship] section; its tank and liquid are the sweeps'.
        case: PathBuf,
        /// Finished sweep folders of the tank (`slosh sweep --out DIR`), comma separated, one per
        /// roll amplitude.
        #[arg(long, value_delimiter = ',', required_unless_present = "coupled")]
        sweeps: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "slosh-ship")]
        out: PathBuf,
        /// Frequencies of the study, evenly spaced over the range the sweeps cover (ship scale).
        #[arg(long, default_value_t = 201)]
        points: usize,
        /// The time domain instead: the ship's roll equation stepped with the SPH liquid's
        /// moment (coupled.csv, coupled.toml, figures/roll, figures/moments).
        #[arg(long, conflicts_with = "sweeps")]
        coupled: bool,
        /// With --coupled: the harmonic external moment's ω (rad/s, ship scale); default √(C/I).
        #[arg(long, requires = "coupled", conflicts_with_all = ["decay", "table"])]
        omega: Option<Real>,
        /// With --coupled: a free decay from this initial heel (degrees), no external moment.
        #[arg(long, requires = "coupled", conflicts_with = "table")]
        decay: Option<Real>,
        /// With --coupled: the external moment of ship.external_moment_table.
        #[arg(long, requires = "coupled")]
        table: bool,
        /// With --coupled: periods run (default the case's motion.periods).
        #[arg(long, requires = "coupled")]
        periods: Option<Real>,
        /// With --coupled: leading periods left out of the analysis (default the case's
        /// motion.transient_periods).
        #[arg(long, requires = "coupled")]
        transient_periods: Option<Real>,
    },
    /// The fill depth that puts the tank's first linear sloshing frequency at the ship's roll
    /// frequency (with [ship] tank_scale λ, the simulated tank is tuned to W·√λ).
    Tune {
        /// Case file (its tank; its [ship] section's tank_scale, if any).
        case: PathBuf,
        /// The ship's natural roll frequency W (rad/s, ship scale).
        #[arg(long)]
        ship_omega: Real,
        /// Depths (m) to compare by simulation: for each, a short sweep around √(C/I) and the
        /// frequency-domain roll; the depth with the lowest peak roll is reported.
        #[arg(long, value_delimiter = ',')]
        depths: Vec<Real>,
        /// Output folder of the --depths sweeps.
        #[arg(long, default_value = "slosh-tune")]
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

fn main() -> std::process::ExitCode {
    // A user's error is reported by its message and causes, never a stack trace, whatever
    // RUST_BACKTRACE says; anyhow reads RUST_LIB_BACKTRACE first. Panics keep theirs.
    std::env::set_var("RUST_LIB_BACKTRACE", "0");
    match run_cli(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            for cause in error.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            std::process::ExitCode::FAILURE
        }
    }
}

fn run_cli(cli: Cli) -> Result<()> {
    let most = slosh::resources::max_threads();
    if let Some(bad) = cli.threads.iter().find(|&&t| t == 0 || t > most) {
        bail!("--threads must be from 1 to {most} (8 per core of this machine), got {bad}");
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
    // A study under MPI talks to the other ranks from this (the main) thread.
    #[cfg(feature = "mpi")]
    if let Command::Study {
        study,
        out,
        force,
        rank_timeout,
    } = &cli.command
    {
        return study_distributed(study, out, *force, *rank_timeout, cli.allow_large);
    }
    // The command itself runs on a worker of the pool: its parallel loops then start on the
    // calling thread instead of handing every loop over to the pool and waiting for it.
    rayon::scope(move |_| dispatch(cli))
}

/// Runs the parsed command.
fn dispatch(cli: Cli) -> Result<()> {
    let allow_large = cli.allow_large;
    match cli.command {
        Command::Run {
            case,
            omega,
            periods,
            transient_periods,
            out,
            vtk_every,
            until_steady,
        } => run(
            case.as_deref(),
            slosh::run::Overrides {
                omega,
                periods,
                transient_periods,
            },
            &out,
            vtk_every,
            until_steady,
            allow_large,
        ),
        Command::Decay {
            case,
            omega,
            amplitude,
            forced_periods,
            free_periods,
            skip_extrema,
            viscosity,
            out,
        } => decay(
            case.as_deref(),
            &slosh::decay::DecayOptions {
                omega,
                amplitude_deg: amplitude,
                forced_periods,
                free_periods,
                skip_extrema,
                kinematic_viscosity: viscosity,
            },
            &out,
            allow_large,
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
            until_steady,
        } => sweep(
            case.as_deref(),
            omegas,
            range.as_deref(),
            &out,
            force,
            reference.as_deref(),
            &surface_omegas,
            slosh::sweep::Windows {
                scale: window_scale,
                until_steady,
            },
            allow_large,
        ),
        Command::Report {
            dir,
            reference,
            compare,
        } => report(&dir, reference.as_deref(), compare.as_deref()),
        Command::Study {
            study,
            out,
            force,
            rank_timeout,
        } => {
            check_rank_timeout(rank_timeout)?;
            study_command(&study, &out, force, allow_large)
        }
        Command::Bench {
            sweep: true, csv, ..
        } => bench_sweep(csv.as_deref()),
        Command::Bench {
            particles,
            sim_time,
            warmup_steps,
            walls,
            kernel,
            smoothing_ratio,
            diffusion,
            csv,
            sweep: false,
        } => bench(
            &bench_models(&walls, &kernel, smoothing_ratio, &diffusion),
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
            walls,
            kernel,
            smoothing_ratio,
            diffusion,
            wall_pressure_force,
            case,
        } => {
            let base = load_case(case.as_deref())?;
            let model = slosh::case::ModelOverride {
                walls,
                kernel,
                smoothing_ratio,
                density_diffusion: diffusion,
                wall_pressure_force,
            };
            let case = slosh::bench::case_for(&base, particles, sim_time, &model);
            slosh::bench::validate(&case)?;
            let row = slosh::bench::bench_one(&case, warmup_steps)?;
            say!("{}", row.to_csv());
            Ok(())
        }
        Command::Validate {
            only,
            list,
            refine,
            walls,
            kernel,
            smoothing_ratio,
            diffusion,
            wall_pressure_force,
            out,
        } => validate(
            only.as_deref(),
            list,
            refine,
            &slosh::validate::ModelOverride {
                walls,
                kernel,
                smoothing_ratio,
                density_diffusion: diffusion,
                wall_pressure_force,
            },
            &out,
            allow_large,
        ),
        Command::Ship {
            case,
            sweeps,
            out,
            points,
            coupled,
            omega,
            decay,
            table,
            periods,
            transient_periods,
        } => {
            if coupled {
                let excitation = match (decay, table) {
                    (Some(heel), _) => slosh::ship::coupled::Excitation::Decay {
                        heel: heel.to_radians(),
                    },
                    (None, true) => slosh::ship::coupled::Excitation::Table,
                    (None, false) => slosh::ship::coupled::Excitation::Harmonic {
                        omega: omega.unwrap_or(Real::NAN),
                    },
                };
                let options = slosh::ship::coupled::CoupledOptions {
                    excitation,
                    periods,
                    transient_periods,
                };
                ship_coupled(&case, options, omega.is_none(), &out)
            } else {
                ship(&case, &sweeps, &out, points)
            }
        }
        Command::Tune {
            case,
            ship_omega,
            depths,
            out,
        } => {
            tune(&case, ship_omega)?;
            if depths.is_empty() {
                Ok(())
            } else {
                tune_depths(&case, &depths, &out)
            }
        }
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

fn run(
    case_path: Option<&Path>,
    overrides: slosh::run::Overrides,
    out: &Path,
    vtk_every: Option<Real>,
    until_steady: Option<Real>,
    allow_large: bool,
) -> Result<()> {
    let case = overrides
        .apply(&load_case(case_path)?)
        .context("after the command-line overrides")?;
    if let Some(every) = vtk_every {
        if !(every.is_finite() && every > 0.0) {
            bail!("--vtk-every must be a positive number of seconds, got {every}");
        }
    }
    if let Some(factor) = until_steady {
        slosh::run::check_until_steady(factor, "--until-steady", "the case's periods")
            .map_err(anyhow::Error::msg)?;
    }
    let longest = slosh::run::longest_run(&case, until_steady);
    slosh::resources::check(&longest, 1, allow_large, "this run")?;
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% {msg} [{elapsed_precise}, eta {eta}]")
            .expect("valid template"),
    );
    let mut progress = |time: Real, start: Real, end: Real| {
        bar.set_position(((time - start) / (end - start) * 1000.0) as u64);
        let phase = if time < 0.0 { "settling" } else { "rolling" };
        bar.set_message(format!("{phase} t = {time:.3} s of {end:.2} s"));
    };
    let outcome = slosh::folders::run_in_folder(&case, out, vtk_every, until_steady, &mut progress);
    bar.finish_and_clear();
    let outcome = outcome?;
    if !outcome.removed.is_empty() {
        let names: Vec<_> = outcome
            .removed
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        eprintln!(
            "note: {} held an earlier run; its outputs were replaced ({})",
            out.display(),
            names.join(", ")
        );
    }
    say_raw!("{}", outcome.summary.to_toml());
    if let Some(warning) = &outcome.summary.warning {
        eprintln!("warning: {warning}");
    }
    match outcome.saved {
        Ok(_) => {
            say!("# outputs in {}", out.display());
            Ok(())
        }
        // The computation is done: its summary is above, whatever could not be saved.
        Err(error) => Err(anyhow::Error::from(error).context(
            "the run finished, but its outputs could not all be saved: the summary is printed above",
        )),
    }
}

/// `slosh decay`: the run with a progress bar, its outputs, and a one-line summary.
fn decay(
    case_path: Option<&Path>,
    options: &slosh::decay::DecayOptions,
    out: &Path,
    allow_large: bool,
) -> Result<()> {
    let case = load_case(case_path)?;
    let plan = slosh::decay::plan(&case, options)?;
    slosh::resources::check(&plan.case, 1, allow_large, "this decay")?;
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% {msg} [{elapsed_precise}, eta {eta}]")
            .expect("valid template"),
    );
    let (stop, free) = (plan.stop.start, plan.free_start);
    let mut progress = |time: Real, start: Real, end: Real| {
        bar.set_position(((time - start) / (end - start) * 1000.0) as u64);
        let phase = match time {
            t if t < 0.0 => "settling",
            t if t < stop => "rolling",
            t if t < free => "stopping",
            _ => "free",
        };
        bar.set_message(format!("{phase} t = {time:.3} s of {end:.2} s"));
    };
    let outcome = slosh::decay::run_decay(&case, options, &mut ProgressOnly(&mut progress));
    bar.finish_and_clear();
    let run = match outcome {
        Err(slosh::decay::DecayError::Analysis { error, run }) => {
            let csv = slosh::decay::write_unfitted(out, &run)?;
            bail!(
                "analysing the free decay: {error}; the moment of the free part is in {} (no decay.toml written)",
                csv.display()
            );
        }
        outcome => outcome?,
    };
    let outputs = slosh::decay::write_decay(out, &run)?;
    let s = &run.summary;
    say!(
        "decay ({} walls, dp = {} m): ω_d = {:.4} rad/s ({:.4} ω_1), δ = {:.4}, ζ = {:.5} over {} extrema; laminar ζ = {:.5}, artificial-viscosity bulk ζ = {:.5} (α h c_s/8) or {:.5} (/16), with a no-slip bottom's layer of it {} (/8) or {} (/16); {:.0} s",
        s.walls,
        s.particle_spacing_m,
        s.damped_frequency_rad_per_s,
        s.damped_over_linear,
        s.log_decrement,
        s.damping_ratio,
        s.extrema_fitted,
        s.estimates.laminar,
        s.estimates.bulk_artificial,
        s.estimates.bulk_artificial_approaching_only,
        optional_ratio(s.estimates.no_slip_bottom_artificial),
        optional_ratio(s.estimates.no_slip_bottom_artificial_approaching_only),
        s.wall_seconds
    );
    say!("results: {}", outputs.csv.display());
    say!("summary: {}", outputs.summary.display());
    for file in outputs.figures {
        say!("figure: {}", file.display());
    }
    Ok(())
}

/// A damping ratio to 5 decimals, or "–" where the estimate has none.
fn optional_ratio(value: Option<Real>) -> String {
    value.map_or_else(|| "–".to_string(), |v| format!("{v:.5}"))
}

/// An observer that only reports progress.
struct ProgressOnly<'a>(&'a mut dyn FnMut(Real, Real, Real));

impl slosh::run::Observer for ProgressOnly<'_> {
    fn step(
        &mut self,
        _: &slosh::run::Sample,
        _: &slosh::solver::Simulation,
    ) -> std::io::Result<()> {
        Ok(())
    }

    fn progress(&mut self, time: Real, start: Real, end: Real) {
        (self.0)(time, start, end)
    }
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
    let window = whole_period_window(first, last, omega, transient_periods)
        .with_context(|| format!("analysing {} at --omega {omega}", path.display()))?;
    let r = response(
        &signal.times,
        &signal.angles,
        &signal.moments,
        omega,
        window,
    )
    .with_context(|| {
        format!(
            "analysing {} at --omega {omega} against its {} column",
            path.display(),
            reference.name()
        )
    })?;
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
    match period_spread(
        &signal.times,
        &signal.angles,
        &signal.moments,
        omega,
        window,
    ) {
        Ok(Some(spread)) => {
            say!("moment_amplitude_period_sd = {:.3e}", spread.amplitude);
            say!(
                "phase_lag_period_sd_deg = {:.3}",
                spread.phase_lag.to_degrees()
            );
            say!("moment_amplitude_drift = {:.3e}", spread.amplitude_drift);
            say!(
                "phase_lag_drift_deg = {:.3}",
                spread.phase_lag_drift.to_degrees()
            );
            if let Some(warning) = spread.unsteady_warning(r.moment.amplitude) {
                eprintln!("warning: {warning}");
            }
        }
        Ok(None) => {}
        // The window's own result above stands; only its spread could not be measured.
        Err(error) => eprintln!("note: no period-to-period spread: {error}"),
    }
    Ok(())
}

/// `slosh ship`: reads the case's [ship] section and the sweeps, solves the roll at every
/// frequency, writes ship.csv and the figures, and prints the headline numbers.
fn ship(case_path: &Path, sweeps: &[PathBuf], out: &Path, points: usize) -> Result<()> {
    let case = load_case(Some(case_path))?;
    let ship = slosh::ship::ShipSection::of_case(&case, case_path)?;
    let loaded = slosh::ship::load_sweeps(sweeps, &case)?;
    for warning in loaded.warnings.iter().chain(&loaded.unsteady) {
        eprintln!("warning: {warning}");
    }
    let study = slosh::ship::study(&ship, &loaded.table, points)?;
    let tank_omega_1 = ship.scaling().ship_omega(case.first_sloshing_frequency());
    let outputs = slosh::ship::write_outputs(out, &study, &ship, tank_omega_1)?;
    let natural = ship.natural_frequency();
    say!(
        "# ship: natural roll frequency √(C/I) = {natural:.4} rad/s (period {:.3} s); tank ω_1 at the ship's scale {tank_omega_1:.4} rad/s (tank_scale {}, {} tank(s))",
        2.0 * std::f64::consts::PI / natural,
        ship.tank_scale,
        ship.tanks
    );
    for s in loaded.table.sweeps() {
        say!(
            "# sweep {}: θa = {:.4}°, {} frequencies",
            s.source,
            s.roll_amplitude.to_degrees(),
            s.points.len()
        );
    }
    say!(
        "# {} frequencies from {:.4} to {:.4} rad/s (ship scale), external moment {} N·m",
        study.rows.len(),
        study.omega_range.0,
        study.omega_range.1,
        ship.external_moment
    );
    if let Some(r) = &study.at_natural_frequency {
        let (without, with) = (r.without_tank.amplitude(), r.with_tank.amplitude());
        say!(
            "at √(C/I) = {:.4} rad/s: roll {:.3}° without the tank, {:.3}° with it ({:+.1}%); tank moment {:.4e} N·m in phase, {:.4e} N·m counteracting",
            r.omega,
            without.to_degrees(),
            with.to_degrees(),
            100.0 * (with / without - 1.0),
            r.with_tank.tank_in_phase(),
            r.with_tank.tank_counteracting()
        );
    }
    let ((omega_without, without), (omega_with, with)) = study.largest_rolls();
    say!(
        "largest roll: {:.3}° at {omega_without:.4} rad/s without the tank, {:.3}° at {omega_with:.4} rad/s with it",
        without.to_degrees(),
        with.to_degrees()
    );
    for warning in study.warnings() {
        eprintln!("warning: {warning}");
    }
    say!("results: {}", outputs.csv.display());
    for file in outputs.figures {
        say!("figure: {}", file.display());
    }
    Ok(())
}

/// `slosh ship --coupled`: runs the roll coupled to the SPH liquid, writes its outputs and
/// prints the headline numbers. Without --omega a harmonic run is at √(C/I).
fn ship_coupled(
    case_path: &Path,
    mut options: slosh::ship::coupled::CoupledOptions,
    at_natural_frequency: bool,
    out: &Path,
) -> Result<()> {
    use slosh::ship::coupled::{run_case_coupled, write_coupled, Excitation};
    let case = load_case(Some(case_path))?;
    let ship = slosh::ship::ShipSection::of_case(&case, case_path)?;
    if let (Excitation::Harmonic { omega }, true) = (&mut options.excitation, at_natural_frequency)
    {
        *omega = ship.natural_frequency();
    }
    let mut last_percent = -1;
    let mut progress = |t: Real, end: Real| {
        let percent = (100.0 * t / end).floor() as i64;
        if percent / 10 > last_percent / 10 {
            eprintln!("coupled: {percent}% ({t:.2} of {end:.2} s, ship time)");
            last_percent = percent;
        }
    };
    let run = run_case_coupled(&case, &ship, &options, &mut progress)?;
    let outputs = write_coupled(out, &run.series, &run.summary, run.plan.period)?;
    let s = &run.summary;
    say!(
        "# coupled {}: {:.2} s of ship time in {} SPH steps ({} fluid particles), {:.1} s wall; liquid's frozen inertia / I = {:.4} (stable below 1)",
        s.excitation,
        s.duration_s,
        s.steps,
        s.fluid_particles,
        s.wall_seconds,
        s.stability.ratio
    );
    if let Some(steady) = &s.steady {
        say!(
            "steady roll {:.4}° lagging the external moment by {:.2}° (over {} periods); liquid moment {:.4e} N·m in phase, {:.4e} N·m counteracting",
            steady.roll_amplitude_deg,
            steady.roll_phase_lag_deg,
            steady.periods,
            steady.liquid_in_phase_nm,
            steady.liquid_counteracting_nm
        );
        if let Some((amplitude, lag)) = steady.drift() {
            say!(
                "steadiness: from the window's first half to its last the roll amplitude changed by {:+.3}%, its lag by {:+.3}°",
                100.0 * amplitude,
                lag
            );
        }
    }
    if let Some(decay) = &s.decay {
        say!(
            "decay: damped frequency {:.5} rad/s, log decrement {:.5} over {} maxima",
            decay.damped_frequency_rad_per_s,
            decay.log_decrement,
            decay.peak_rolls_deg.len()
        );
    }
    say!("final roll {:.4}°", s.final_roll_deg);
    say!("results: {}", outputs.csv.display());
    say!("summary: {}", outputs.summary.display());
    for file in outputs.figures {
        say!("figure: {}", file.display());
    }
    Ok(())
}

/// `slosh tune --depths`: the short sweeps and the ship's roll for each depth, printed as a
/// table with the depth of the lowest peak roll.
fn tune_depths(case_path: &Path, depths: &[Real], out: &Path) -> Result<()> {
    let case = load_case(Some(case_path))?;
    let ship = slosh::ship::ShipSection::of_case(&case, case_path)?;
    let (rows, best) =
        slosh::ship::tune_depths(&case, &ship, depths, out, &slosh::sweep::QuietSweep)?;
    say!("depth_m,ship_omega_1_rad_per_s,peak_roll_deg,peak_omega_rad_per_s,folder");
    for r in &rows {
        say!(
            "{},{:.5},{:.4},{:.5},{}",
            r.depth,
            r.ship_omega_1,
            r.peak_roll.to_degrees(),
            r.peak_omega,
            r.folder.display()
        );
    }
    say!(
        "lowest peak roll: depth {} m ({:.4}°)",
        rows[best].depth,
        rows[best].peak_roll.to_degrees()
    );
    Ok(())
}

/// `slosh tune`: prints the tuned depth and its check.
fn tune(case_path: &Path, ship_omega: Real) -> Result<()> {
    let case = load_case(Some(case_path))?;
    let t = slosh::ship::tune(&case, ship_omega)?;
    say!("ship_omega_rad_per_s = {}", t.ship_omega);
    say!("tank_scale = {}", t.tank_scale);
    say!("model_omega_rad_per_s = {}", t.model_omega);
    say!(
        "depth_m = {:.6}  # liquid.depth of the simulated tank",
        t.depth
    );
    say!("ship_depth_m = {:.6}", t.ship_depth);
    say!(
        "omega_1_rad_per_s = {:.6}  # recomputed from depth_m",
        t.omega_1
    );
    say!("deep_water_limit_rad_per_s = {:.6}", t.deep_water_limit);
    for note in &t.notes {
        eprintln!("note: {note}");
    }
    Ok(())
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

    fn rejected(&self, rejected: &slosh::sweep::Rejected) {
        self.multi.suspend(|| eprintln!("warning: {rejected}"));
    }

    fn failed_before(&self, record: &slosh::sweep::FailureRecord, path: &Path) {
        self.multi
            .suspend(|| eprintln!("{}", failed_before_note(record, path)));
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
            // An unsettled window is marked here and warned about with the figures, at the end.
            say!(
                "ω = {} rad/s: {} ({how})",
                result.omega,
                response_text(result)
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
    windows: slosh::sweep::Windows,
    allow_large: bool,
) -> Result<()> {
    let case = load_case(case_path)?;
    let asked = match (omegas, range) {
        (Some(list), _) => list,
        (None, Some(range)) => slosh::sweep::parse_range(range).map_err(anyhow::Error::msg)?,
        (None, None) => slosh::sweep::paper_omegas(),
    };
    let plan = slosh::sweep::plan(
        &case,
        &asked,
        windows,
        surface_omegas,
        rayon::current_num_threads(),
        allow_large,
    )?;
    if plan.merged_duplicates > 0 {
        say!(
            "# {} repeated frequencies merged: {} to compute",
            plan.merged_duplicates,
            plan.omegas.len()
        );
    }
    let reference = match reference {
        Some(path) => Some(read_reference(path)?),
        None => None,
    };
    let folder = slosh::sweep::SweepFolder::open(out, &case)?;
    if let Some((text, _)) = &reference {
        let path = out.join("reference.csv");
        slosh::io::write_atomically(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let bars = SweepBars::new(plan.omegas.len());
    let started = Instant::now();
    let outcome = slosh::sweep::run_sweep(
        &case,
        &plan.omegas,
        windows,
        &folder,
        force,
        &plan.surface_omegas,
        &bars,
    );
    bars.overall.finish_and_clear();
    let outcome = match outcome {
        Ok(outcome) => outcome,
        Err(error) => {
            // Draw what finished before reporting the failure: those results are kept.
            if folder.all_results().map(|r| !r.is_empty()).unwrap_or(false) {
                redraw(&folder, &case)?;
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
    redraw(&folder, &case)
}

/// The note printed before a frequency that failed in an earlier sweep is computed again.
fn failed_before_note(record: &slosh::sweep::FailureRecord, path: &Path) -> String {
    format!(
        "note: ω = {} rad/s failed in an earlier sweep of this folder ({}): {}; computing it again",
        record.omega,
        path.display(),
        record.error
    )
}

/// Progress of a study: one overall bar over its points and a line per finished point.
struct StudyBars {
    overall: ProgressBar,
    label: String,
}

impl slosh::sweep::SweepObserver for StudyBars {
    fn rejected(&self, rejected: &slosh::sweep::Rejected) {
        self.overall.suspend(|| eprintln!("warning: {rejected}"));
    }

    fn failed_before(&self, record: &slosh::sweep::FailureRecord, path: &Path) {
        self.overall
            .suspend(|| eprintln!("{}", failed_before_note(record, path)));
    }

    fn finished(&self, result: &slosh::sweep::FrequencyResult, computed: bool) {
        self.overall.inc(1);
        let how = if computed { "computed" } else { "already done" };
        self.overall.suspend(|| {
            say!(
                "{}, ω = {} rad/s: {} ({how})",
                self.label,
                result.omega,
                response_text(result)
            );
            if let Some(warning) = result.unsteady_warning() {
                eprintln!(
                    "warning: {}, ω = {} rad/s: {warning}",
                    self.label, result.omega
                );
            }
        });
    }
}

/// "amplitude A N·m, phase lag φ°", with the single periods' standard deviations where measured,
/// and a mark when the window had not settled.
fn response_text(result: &slosh::sweep::FrequencyResult) -> String {
    let text = response_numbers(result);
    match result.unsteady_warning() {
        Some(_) => format!("{text}; window not settled"),
        None => text,
    }
}

fn response_numbers(result: &slosh::sweep::FrequencyResult) -> String {
    match (result.amplitude_period_sd_nm, result.phase_lag_period_sd_deg) {
        (Some(amplitude_sd), Some(lag_sd)) => format!(
            "amplitude {:.4} N·m, phase lag {:.1}°; from period to period ± {amplitude_sd:.4} N·m, ± {lag_sd:.1}° over {} periods",
            result.amplitude_nm, result.phase_lag_deg, result.periods_analysed
        ),
        _ => format!(
            "amplitude {:.4} N·m, phase lag {:.1}°",
            result.amplitude_nm, result.phase_lag_deg
        ),
    }
}

/// Reads a study and checks every group as a sweep would be checked (the same on every rank).
fn load_study(path: &Path, allow_large: bool) -> Result<slosh::study::Study> {
    let study =
        slosh::study::Study::load(path).with_context(|| format!("in {}", path.display()))?;
    let concurrent = rayon::current_num_threads();
    for group in &study.groups {
        slosh::sweep::plan(
            &group.case,
            &group.omegas,
            study.windows(),
            &[],
            concurrent,
            allow_large,
        )?;
    }
    Ok(study)
}

/// One bar over the study's points, one observer per group printing its finished points.
fn study_bars(study: &slosh::study::Study) -> (ProgressBar, Vec<StudyBars>) {
    let overall = ProgressBar::new(study.points() as u64);
    overall.set_style(
        ProgressStyle::with_template(
            "study {bar:40} {pos}/{len} points [{elapsed_precise}, eta {eta}]",
        )
        .expect("valid template"),
    );
    let bars = study
        .groups
        .iter()
        .map(|g| StudyBars {
            overall: overall.clone(),
            label: g.label(),
        })
        .collect();
    (overall, bars)
}

/// Prints what a study did and draws its figures.
fn finish_study(
    study: &slosh::study::Study,
    out: &Path,
    outcome: &slosh::study::StudyOutcome,
    seconds: Real,
) -> Result<()> {
    say!(
        "{} points computed, {} already done, in {seconds:.1} s",
        outcome.computed(),
        outcome.skipped()
    );
    say!("results: {}", out.join("study.csv").display());
    for file in slosh::study::draw_study_figures(out, study, &outcome.rows)? {
        say!("figure: {}", file.display());
    }
    Ok(())
}

/// `--rank-timeout` must span several heartbeats (1 s each), or a rank alive but slow to write
/// its heartbeat on a shared file system would be taken as lost.
fn check_rank_timeout(seconds: Real) -> Result<()> {
    if !(seconds.is_finite() && (3.0..=1e6).contains(&seconds)) {
        bail!("--rank-timeout must be at least 3 seconds (three heartbeats), got {seconds}");
    }
    Ok(())
}

/// `slosh study` over the MPI ranks of `mpirun` (one rank: the one-process study).
#[cfg(feature = "mpi")]
fn study_distributed(
    path: &Path,
    out: &Path,
    force: bool,
    rank_timeout: Real,
    allow_large: bool,
) -> Result<()> {
    check_rank_timeout(rank_timeout)?;
    let universe = mpi::initialize().context("initialising MPI")?;
    let world = universe.world();
    let study = load_study(path, allow_large)?;
    let (overall, bars) = study_bars(&study);
    let started = Instant::now();
    let outcome = slosh::distributed::run_study_distributed(
        &world,
        &study,
        out,
        force,
        std::time::Duration::from_secs_f64(rank_timeout),
        &|k| &bars[k],
    );
    overall.finish_and_clear();
    use mpi::topology::Communicator;
    use slosh::distributed::RankOutcome;
    let abandon = matches!(
        outcome,
        Err(slosh::study::StudyError::RanksLost(_)) | Ok(RankOutcome::Worker { abandon: true, .. })
    );
    if abandon {
        // MPI cannot be finalized with a rank gone. Rank 0 ends the job (MPI_Abort: every rank
        // has stopped or is lost, and every finished point is stored); a worker just exits.
        match outcome {
            Err(error) => {
                eprintln!("error: {error}");
                world.abort(1);
            }
            Ok(_) => {
                std::mem::forget(universe);
                std::process::exit(0);
            }
        }
    }
    match outcome? {
        RankOutcome::Coordinator(outcome) => {
            finish_study(&study, out, &outcome, started.elapsed().as_secs_f64())
        }
        RankOutcome::Worker { .. } => Ok(()),
    }
}

fn study_command(path: &Path, out: &Path, force: bool, allow_large: bool) -> Result<()> {
    let study = load_study(path, allow_large)?;
    let folder = slosh::study::StudyFolder::open(out, &study)?;
    let (overall, bars) = study_bars(&study);
    let started = Instant::now();
    let outcome = slosh::study::run_study(&study, &folder, force, &|k| &bars[k]);
    overall.finish_and_clear();
    finish_study(&study, out, &outcome?, started.elapsed().as_secs_f64())
}

/// Reads and checks a reference CSV (text and points); a missing file is an error.
fn read_reference(path: &Path) -> Result<(String, slosh::report::Reference)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let points = slosh::report::Reference::from_csv(&text)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("in {}", path.display()))?;
    Ok((text, points))
}

/// The reference points stored in a sweep folder by `slosh sweep --reference` (none if absent).
fn stored_reference(folder: &slosh::sweep::SweepFolder) -> Result<slosh::report::Reference> {
    let stored = folder.dir().join("reference.csv");
    if stored.exists() {
        Ok(read_reference(&stored)?.1)
    } else {
        Ok(slosh::report::Reference::default())
    }
}

/// Redraws a locked sweep folder with its stored reference, printing what it wrote.
fn redraw(folder: &slosh::sweep::SweepFolder, case: &Case) -> Result<()> {
    let reference = stored_reference(folder)?;
    print_redrawn(slosh::report::redraw_sweep(folder, case, &reference, None)?);
    Ok(())
}

fn print_redrawn(redrawn: slosh::report::Redrawn) {
    for rejected in &redrawn.rejected {
        eprintln!("warning: {rejected}");
    }
    for failure in &redrawn.failures {
        eprintln!(
            "warning: ω = {} rad/s has no result: it failed ({})",
            failure.omega, failure.error
        );
    }
    for (omega, warning) in &redrawn.unsteady {
        eprintln!("warning: ω = {omega} rad/s: {warning}");
    }
    say!("results: {}", redrawn.results_csv.display());
    for file in redrawn.figures {
        say!("figure: {}", file.display());
    }
}

/// An existing sweep folder's case (its `case.toml`) and the folder, locked.
fn open_sweep_folder(dir: &Path) -> Result<(Case, slosh::sweep::SweepFolder)> {
    let case_path = dir.join("case.toml");
    if !case_path.exists() {
        bail!(
            "{} is not a sweep folder (it has no case.toml)",
            dir.display()
        );
    }
    let case = load_case(Some(&case_path))
        .with_context(|| format!("{} is not a readable sweep folder", dir.display()))?;
    let folder = slosh::sweep::SweepFolder::open(dir, &case)?;
    Ok((case, folder))
}

fn report(dir: &Path, reference: Option<&Path>, compare: Option<&Path>) -> Result<()> {
    if let Some(other) = compare {
        let same = |path: &Path| std::fs::canonicalize(path).ok();
        if same(other).is_some() && same(other) == same(dir) {
            bail!(
                "--compare {} names the folder being redrawn itself",
                other.display()
            );
        }
    }
    let (case, folder) = open_sweep_folder(dir)?;
    let other = compare.map(open_sweep_folder).transpose()?;
    let reference = match reference {
        Some(path) => read_reference(path)?.1,
        None => stored_reference(&folder)?,
    };
    let compared = other
        .as_ref()
        .map(|(case, folder)| slosh::report::ComparedSweep { folder, case });
    print_redrawn(slosh::report::redraw_sweep(
        &folder, &case, &reference, compared,
    )?);
    Ok(())
}

/// Every combination of the benchmark's wall models, kernels and δ, with h/dp `ratio` (each
/// kernel's default when None), walls varying slowest.
fn bench_models(
    walls: &[WallKind],
    kernels: &[slosh::sph::kernel::KernelShape],
    ratio: Option<Real>,
    deltas: &[Real],
) -> Vec<slosh::case::ModelOverride> {
    let mut models = Vec::new();
    for &w in walls {
        for &k in kernels {
            for &d in deltas {
                models.push(slosh::case::ModelOverride {
                    walls: Some(w),
                    kernel: Some(k),
                    smoothing_ratio: ratio,
                    density_diffusion: Some(d),
                    wall_pressure_force: None,
                });
            }
        }
    }
    models
}

/// Runs each configuration in a child process (so that peak memory is its own) and prints the
/// table.
fn bench(
    models: &[slosh::case::ModelOverride],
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
        for model in models {
            slosh::bench::validate(&slosh::bench::case_for(&Case::paper(), n, sim_time, model))
                .with_context(|| format!("--particles {n}{}", model.flags()))?;
        }
    }
    let exe = std::env::current_exe().context("locating the slosh binary")?;
    say!(
        "{:>8} {:>8} {:>7} {:>8} {:>10} {:>9} {:>12} {:>14} {:>10} {:>9} {:>10} {:>10} {:>13} {:>5} {:>5}",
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
        "neighbors",
        "walls",
        "kernel",
        "h/dp",
        "δ"
    );
    let mut rows = vec![slosh::bench::BenchRow::CSV_HEADER.to_string()];
    for &n in particles {
        for (model, &t) in models
            .iter()
            .flat_map(|m| threads.iter().map(move |t| (m, t)))
        {
            let (line, row) =
                slosh::bench::time_in_child(&exe, n, t, sim_time, warmup_steps, model)?;
            say!(
                "{:>8} {:>8} {:>7} {:>8} {:>10.3e} {:>9.2} {:>12.2} {:>14.3e} {:>10} {:>9} {:>10.1} {:>10} {:>13} {:>5} {:>5}",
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
                row.walls.name(),
                row.kernel.name(),
                row.smoothing_ratio,
                row.density_diffusion,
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
    let bars = SweepBars::new(slosh::sweep::paper_omegas().len());
    let timed = slosh::bench::time_default_sweep(&bars);
    bars.overall.finish_and_clear();
    let b = timed?;
    say!(
        "default sweep: {} frequencies, {} steps, {:.1} simulated s (settling once), {:.1} wall s ({:.1} min) on {} threads",
        b.frequencies,
        b.steps,
        b.simulated_seconds,
        b.wall_seconds,
        b.wall_seconds / 60.0,
        b.threads
    );
    if let Some(path) = csv {
        std::fs::write(path, b.to_csv()).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn validate(
    only: Option<&str>,
    list: bool,
    refine: Real,
    model: &slosh::validate::ModelOverride,
    out: &Path,
    allow_large: bool,
) -> Result<()> {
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
    let cases: Vec<_> = cases
        .into_iter()
        .map(|c| c.refined(refine).with_model(model))
        .collect();
    for c in &cases {
        c.case.validate().with_context(|| {
            format!(
                "--refine {refine}{} leaves validation case {} invalid",
                model.flags(),
                c.name
            )
        })?;
        slosh::resources::check(
            &c.case,
            1,
            allow_large,
            &format!("validation case {} at --refine {refine}", c.name),
        )?;
    }
    let mut report = slosh::validate::Report::new(out)?;
    let mut failed = Vec::new();
    for c in &cases {
        let bar = ProgressBar::new_spinner();
        bar.set_message(format!("validating {}", c.name));
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        let started = Instant::now();
        let result = slosh::validate::run_validation(c);
        bar.finish_and_clear();
        let simulated = match result {
            Ok(simulated) => simulated,
            Err(error) => {
                let error = format!("{:#}", anyhow::Error::new(error));
                say!("{:<22} failed: {error}", c.name);
                report.add_failure(c, &error);
                failed.push(c.name);
                continue;
            }
        };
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
    if !failed.is_empty() {
        bail!(
            "{} of {} validation cases stopped: {} (the report has the others)",
            failed.len(),
            cases.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
