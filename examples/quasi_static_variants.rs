//! The quasi-static check of `tests/small_amplitude.rs` (the recommended model rolled at a
//! tenth of ω_1 for three periods, two of them transient, against the exact quasi-static moment
//! times linear theory's dynamic factor K(ω)/K(0)) with one thing changed: particle shifting
//! (Lind et al. 2012, `sph.particle_shifting`) or a jitter of the initial square lattice before
//! settling. docs/fidelity.md, "The heeled tank and the quasi-static limit at 0.5°", has what it
//! measured.
//!
//! The jitter moves each fluid particle by up to ±jitter·dp in x and in y (uniform, from a
//! splitmix64 hash of its index and `seed`, so a run repeats exactly), then the case settles as
//! usual: a crude stand-in for particle packing (Colagrossi, Bouscasse, Antuono & Marrone 2012,
//! "Particle packing algorithm for SPH schemes", Comput. Phys. Commun. 183, 1641-1653), to see
//! whether the square lattice's order is what keeps a 0.5° tilt from leveling.
//!
//! `cargo run --release --example quasi_static_variants -- DP_M SHIFTING_A ROLL_DEG [JITTER [SEED]]`
//! e.g. `... -- 0.005 0.05 0.5` or `... -- 0.005 0 0.5 0.2 1000003` (about 7 minutes each on one
//! core at dp = 5 mm; `RAYON_NUM_THREADS=1` to keep it to one).

use slosh::case::Case;
use slosh::run::{run_settled, settle, Silent};
use slosh::solver::Simulation;
use slosh::Real;

/// A uniform number in [−1, 1) for particle `index`, coordinate `axis` (0: x, 1: y) and `seed`:
/// splitmix64's finaliser (Steele, Lea & Flood 2014) on the three combined.
fn uniform(index: u64, axis: u64, seed: u64) -> Real {
    let mut z = index
        .wrapping_add(seed)
        .wrapping_mul(2)
        .wrapping_add(axis)
        .wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as Real / (1u64 << 52) as Real - 1.0
}

/// Argument `k` as a number, or a message naming it.
fn number(args: &[String], k: usize, name: &str, default: Option<Real>) -> Result<Real, String> {
    match (args.get(k), default) {
        (Some(text), _) => text
            .parse()
            .map_err(|_| format!("{name}: `{text}` is not a number")),
        (None, Some(value)) => Ok(value),
        (None, None) => Err(format!(
            "missing {name}; usage: quasi_static_variants DP_M SHIFTING_A ROLL_DEG [JITTER [SEED]]"
        )),
    }
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let spacing = number(&args, 1, "DP_M", None)?;
    let shifting = number(&args, 2, "SHIFTING_A", None)?;
    let roll_deg = number(&args, 3, "ROLL_DEG", None)?;
    let jitter = number(&args, 4, "JITTER", Some(0.0))?;
    let seed = number(&args, 5, "SEED", Some(0.0))? as u64;
    let mut case = Case::from_toml(include_str!("../cases/paper_dummy_wendland.toml"))
        .map_err(|e| e.to_string())?;
    case.sph.particle_spacing = spacing;
    case.sph.particle_shifting = shifting;
    let omega_1 = case.first_sloshing_frequency();
    case.motion.roll_amplitude_deg = roll_deg;
    case.motion.omega = 0.1 * omega_1;
    case.motion.periods = 3.0;
    case.motion.transient_periods = 2.0;
    case.validate().map_err(|e| e.to_string())?;
    let expected = case.slow_roll_reference_amplitude();
    let started = std::time::Instant::now();
    let mut simulation = Simulation::new(&case);
    for k in 0..simulation.fluid.len() {
        simulation.fluid.x[k] += jitter * spacing * uniform(k as u64, 0, seed);
        simulation.fluid.y[k] += jitter * spacing * uniform(k as u64, 1, seed);
    }
    let end = case.motion.periods * case.period();
    settle(&mut simulation, end, &mut Silent).map_err(|e| e.to_string())?;
    let result = run_settled(simulation, &case, &mut Silent).map_err(|e| e.to_string())?;
    let amplitude = result.tank_moment_amplitude();
    println!(
        "dp {spacing} m, shifting A {shifting}, jitter {jitter} dp (seed {seed}), {roll_deg}°: \
         {amplitude:.6} N·m against {expected:.6} ({:.4}), lag {:.2}°, {:.0} s",
        amplitude / expected,
        result.response.phase_lag.to_degrees(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
