//! Shared helpers of the integration tests.
#![allow(dead_code)]

use slosh::case::{Case, WallKind};
use slosh::motion::{MotionTable, TankMotion};
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
use slosh::Real;

/// The paper's tank and liquid at a coarse resolution (dp = 5 mm: 128 × 6 fluid particles), so
/// that a second of simulated time takes seconds. Tolerances in the tests are argued from it.
pub fn coarse_case() -> Case {
    let mut case = Case::paper();
    case.sph.particle_spacing = 0.005;
    case.sph.boundary_spacing = 0.005;
    case.motion.periods = 3.0;
    case.motion.transient_periods = 1.0;
    case.validate().expect("coarse case is valid");
    case
}

/// The recommended small-angle model (`cases/paper_dummy_wendland.toml`: dummy walls, Wendland
/// C2 at h = 1.6 dp, δ = 0.1) at `particle_spacing` (m).
pub fn recommended_model(particle_spacing: Real) -> Case {
    let mut case = Case::from_toml(include_str!("../../cases/paper_dummy_wendland.toml"))
        .expect("the recommended model's case parses");
    case.sph.particle_spacing = particle_spacing;
    case.validate().unwrap();
    case
}

/// A in D = A h² of particle shifting (Lind et al. 2012): a tenth of the 0.5 the issue reads from
/// Lind et al., whether a weaker shift keeps a still tank quiet and still frees the leveling
/// (reported beside A = 0.5, not chosen to pass).
pub const TENTH_OF_LIND: Real = 0.05;

/// A small tank (B = 0.2 m, ω_1 = 8.2 rad/s) for the bookkeeping tests: 240 particles.
pub fn small_case() -> Case {
    let mut case = coarse_case();
    case.tank.breadth = 0.2;
    case.run.settling_time = 0.3;
    case.validate().unwrap();
    case
}

/// Runs the `slosh` binary with `args` (no backtraces in its messages).
pub fn slosh(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .expect("slosh runs")
}

/// Runs `slosh` with `args`, asserts success and returns its standard output.
pub fn slosh_ok(args: &[&str]) -> String {
    let out = slosh(args);
    assert!(
        out.status.success(),
        "slosh {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The result files stored so far under a study folder's groups (`groups/*/runs/omega_*.toml`).
pub fn stored_study_points(out: &std::path::Path) -> usize {
    let Ok(groups) = std::fs::read_dir(out.join("groups")) else {
        return 0;
    };
    groups
        .flatten()
        .filter_map(|g| std::fs::read_dir(g.path().join("runs")).ok())
        .flat_map(|runs| runs.flatten())
        .filter(|f| {
            let name = f.file_name().to_string_lossy().into_owned();
            name.starts_with("omega_") && name.ends_with(".toml")
        })
        .count()
}

/// Settles the paper tank at spacing `dp` upright with `walls` and density diffusion δ = `delta`
/// (0: none), still, heels it to `heel_deg` along
/// θ = θ_h ½(1 − cos(π t/T_r)) over T_r = three first-mode periods (a motion table sampled
/// every millisecond), holds it, and returns the mean moment over one first-mode period from
/// half a period after the heel is reached, with the exact static moment of the liquid's
/// weight in the drawn tank.
pub fn heeled_moment(walls: WallKind, delta: Real, heel_deg: Real, dp: Real) -> (Real, Real) {
    heeled_moment_shifted(walls, delta, 0.0, heel_deg, dp)
}

/// `heeled_moment` with the particle shifting A = `shifting` (`sph.particle_shifting`, 0: none).
pub fn heeled_moment_shifted(
    walls: WallKind,
    delta: Real,
    shifting: Real,
    heel_deg: Real,
    dp: Real,
) -> (Real, Real) {
    let mut case = coarse_case();
    case.sph.walls = walls;
    case.sph.density_diffusion = delta;
    case.sph.particle_shifting = shifting;
    case.sph.particle_spacing = dp;
    case.sph.boundary_spacing = dp;
    heeled_moment_of(case, heel_deg)
}

/// `heeled_moment` of any case (its roll amplitude set to 0): the model choices are the case's.
pub fn heeled_moment_of(mut case: Case, heel_deg: Real) -> (Real, Real) {
    case.motion.roll_amplitude_deg = 0.0;
    case.validate().unwrap();
    let mut sim = Simulation::new(&case);
    let area: Real = sim.fluid.mass.iter().sum::<Real>() / case.liquid.density;
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    let period = 2.0 * std::f64::consts::PI / case.first_sloshing_frequency();
    let ramp = 3.0 * period;
    let heel = heel_deg.to_radians();
    let table = roll_table(ramp, 1e-3, |t| {
        0.5 * heel * (1.0 - (std::f64::consts::PI * t / ramp).cos())
    });
    sim.set_motion(TankMotion {
        table: Some(table),
        ..TankMotion::default()
    });
    let (start, end) = (ramp + 0.5 * period, ramp + 1.5 * period);
    let (mut integral, mut span) = (0.0, 0.0);
    while sim.time() < end {
        let report = sim.step(1.0).expect("the heeled tank stays valid");
        if report.time >= start {
            integral += report.loads.moment * report.dt;
            span += report.dt;
        }
    }
    let expected = case
        .tank_shape()
        .static_moment(heel, area, case.liquid.density);
    (integral / span, expected)
}

/// The bottom pressure as the repulsive walls feel it (Pa): the normal force of the liquid on
/// the bottom boundary particles in the middle half of the tank, per unit length (the corners,
/// where the side walls share the load, are left out).
pub fn repulsive_bottom_pressure(sim: &Simulation, case: &Case) -> Real {
    let forces = sim.wall_forces();
    let b = &sim.boundary;
    let middle: Vec<usize> = (0..b.len())
        .filter(|&a| b.tank_ny[a] == 1.0 && b.tank_x[a].abs() < 0.25 * case.tank.breadth)
        .collect();
    let load: Real = middle.iter().map(|&a| -forces[a][1]).sum();
    load / (middle.len() as Real * b.spacing[middle[0]])
}

/// A motion table of the roll angle `angle(t)` (rad) alone, sampled every `step` seconds from
/// t = 0 to `duration` (held at its last row afterwards).
pub fn roll_table(duration: Real, step: Real, angle: impl Fn(Real) -> Real) -> MotionTable {
    let mut table = MotionTable::default();
    let samples = (duration / step).ceil() as usize;
    for k in 0..=samples {
        let t = duration * k as Real / samples as Real;
        table.times.push(t);
        table.x.push(0.0);
        table.y.push(0.0);
        table.angle.push(angle(t));
    }
    table
}

/// The 0.5° harmonic roll at ω = 1.4 and 2.0 rad/s (0.53 and 0.75 ω_1) with `walls` and
/// shifting A = `shifting` (0: none): amplitude ratio and lag difference against linear theory, printed, and checked
/// against the bounds.
pub fn check_half_degree_against_linear_theory(walls: WallKind, shifting: Real) {
    let mut base = coarse_case();
    base.sph.walls = walls;
    base.sph.particle_shifting = shifting;
    check_half_degree_of(&base, &[1.4, 2.0]);
}

/// `check_half_degree_against_linear_theory` of any case at the frequencies `omegas`.
pub fn check_half_degree_of(base: &Case, omegas: &[Real]) {
    let (walls, shifting) = (base.sph.walls, base.sph.particle_shifting);
    let mut failures = Vec::new();
    for &omega in omegas {
        let mut case = base.clone();
        case.motion.roll_amplitude_deg = 0.5;
        case.motion.omega = omega;
        case.validate().unwrap();
        // The window `slosh sweep` gives this frequency (its ramp, transient and periods).
        let (case, _) = slosh::sweep::frequency_case(&case, omega, 1.0);
        let result = slosh::run::run_case(&case, &mut Silent).unwrap();
        let (amplitude, lag) = (
            result.tank_moment_amplitude(),
            result.response.phase_lag.to_degrees(),
        );
        let (theory, theory_lag) = case.linear_theory_response().expect("a pure roll");
        let ratio = amplitude / theory;
        eprintln!(
            "{walls:?}, A = {shifting}, ω = {omega}: {amplitude:.5} N·m against {theory:.5} \
             (ratio {ratio:.4}), lag {lag:.2}° against {theory_lag:.2}° ({:+.2}°)",
            lag - theory_lag
        );
        // The bounds, 5% in amplitude and 5° in lag.
        if (ratio - 1.0).abs() > 0.05 || (lag - theory_lag).abs() > 5.0 {
            failures.push(format!("ω = {omega}: ratio {ratio:.4}, lag {lag:.2}°"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// A fresh (emptied) folder `name` under cargo's scratch space for integration tests.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The attribute text of every `<name …>` element of an SVG document (up to its closing `>`).
pub fn svg_elements<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    svg.split(&format!("<{name} "))
        .skip(1)
        .map(|element| &element[..element.find('>').unwrap_or(element.len())])
        .collect()
}

/// The data rows of a time-series CSV (`t_s` first) sampled before t = `end` (s).
pub fn series_rows_before(text: &str, end: Real) -> Vec<String> {
    text.lines()
        .skip(1)
        .filter(|row| row.split(',').next().unwrap().parse::<Real>().unwrap() < end - 1e-9)
        .map(str::to_string)
        .collect()
}
