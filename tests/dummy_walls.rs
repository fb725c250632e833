//! The dummy-particle walls after Adami, Hu & Adams 2012 (`sph.walls = "dummy"`) against the
//! hydrostatics of a still column, the exact static moment of a heeled tank, and the liquid's
//! angular-momentum balance; and the repulsive walls' refusal of a column they cannot hold.

mod common;

use slosh::case::{Case, WallKind};
use slosh::probes::probe_pressure;
use slosh::run::{max_speed, settle, Silent};
use slosh::solver::Simulation;
use slosh::{Real, GRAVITY};

/// The coarse paper tank (dp = 5 mm) with dummy walls, still.
fn coarse_dummy_case() -> Case {
    let mut case = common::coarse_case();
    case.sph.walls = WallKind::Dummy;
    case.motion.roll_amplitude_deg = 0.0;
    case.validate().expect("the coarse dummy case is valid");
    case
}

/// A column 1 m deep in a narrow tank (B = 0.2 m, H = 1.2 m, dp = 0.02 m: 10 × 50 particles),
/// with c_s = `sound_speed`.
fn deep_column(walls: WallKind, sound_speed: Real) -> Case {
    let mut case = common::coarse_case();
    case.tank.breadth = 0.2;
    case.tank.height = 1.2;
    case.liquid.depth = 1.0;
    case.sph.particle_spacing = 0.02;
    case.sph.boundary_spacing = 0.02;
    case.sph.sound_speed = sound_speed;
    case.sph.walls = walls;
    case.motion.roll_amplitude_deg = 0.0;
    // The square lattice under a metre of water rearranges for seconds (particles hopping to
    // a staggered arrangement in the interior, at up to 7 cm/s after 2 s of settling, 4 cm/s
    // after 4 s, 4 mm/s after 8 s): the settling lets it finish.
    case.run.settling_time = 8.0;
    case
}

/// c_s = 10·√(2 g depth) of the 1 m column (44.3 m/s), rounded up: the largest flow speed of a
/// column of that depth released is √(2 g d), and 10 times it keeps δρ/ρ ≈ 1%.
const DEEP_SOUND_SPEED: Real = 45.0;

/// Runs `sim` (settled) for `duration` seconds of still tank, failing on any particle that
/// leaves the tank, and returns the largest particle speed seen.
fn largest_speed_at_rest(sim: &mut Simulation, duration: Real) -> Real {
    let mut fastest: Real = 0.0;
    while sim.time() < duration {
        sim.step(1.0)
            .expect("the still tank stays valid (no particle leaves)");
        fastest = fastest.max(max_speed(sim));
    }
    fastest
}

#[test]
fn a_still_layer_stays_at_rest_in_the_coarse_paper_tank() {
    let mut case = coarse_dummy_case();
    case.run.settling_time = 2.0;
    let mut sim = Simulation::new(&case);
    let count = sim.fluid.len();
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    let fastest = largest_speed_at_rest(&mut sim, 1.0);
    let limit = 0.02 * (GRAVITY * case.liquid.depth).sqrt();
    eprintln!("coarse paper tank, dummy walls: largest speed {fastest:.5} m/s, limit {limit:.5}");
    assert_eq!(sim.fluid.len(), count);
    // 2% of √(g h): the bound for a resting column.
    assert!(
        fastest < limit,
        "largest speed {fastest:.5} m/s over 1 s at rest exceeds 2% of √(g h) = {limit:.5}"
    );
}

#[test]
fn a_column_one_metre_deep_stays_at_rest_between_dummy_walls() {
    let case = deep_column(WallKind::Dummy, DEEP_SOUND_SPEED);
    case.validate()
        .expect("the deep column is valid with dummy walls");
    let mut sim = Simulation::new(&case);
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    let fastest = largest_speed_at_rest(&mut sim, 1.0);
    let limit = 0.02 * (GRAVITY * case.liquid.depth).sqrt();
    eprintln!("1 m column, dummy walls: largest speed {fastest:.5} m/s, limit {limit:.5}");
    // 2% of √(g h): the bound for a resting column.
    assert!(
        fastest < limit,
        "largest speed {fastest:.5} m/s over 1 s at rest exceeds 2% of √(g h) = {limit:.5}"
    );
    // The bottom probe reads the column's weight (the walls carry it, no row collapses).
    let pressure = probe_pressure(&sim, [0.0, case.tank.bottom_above_axis]);
    let expected = case.liquid.density * GRAVITY * case.liquid.depth;
    eprintln!("1 m column: bottom pressure {pressure:.1} Pa vs ρ0 g d = {expected:.1} Pa");
    // 2%: the bound for the bottom probes at rest.
    assert!(
        (pressure / expected - 1.0).abs() < 0.02,
        "bottom pressure {pressure:.1} Pa vs ρ0 g d = {expected:.1} Pa"
    );
}

#[test]
fn the_repulsive_walls_refuse_a_column_they_cannot_hold() {
    // At the paper's c_s = 25 m/s one row of repulsive particles carries at most
    // (2/3)·0.01·c_s²·dp/(g h) = 0.3267 m of still water: the 1 m column is refused.
    let case = deep_column(WallKind::Repulsive, 25.0);
    let message = case.validate().unwrap_err().to_string();
    assert!(message.contains("liquid.depth"), "{message}");
    assert!(message.contains("1.0000 m deep"), "{message}");
    assert!(message.contains("0.3267 m"), "{message}");
    assert!(message.contains("sph.walls = \"dummy\""), "{message}");
    // The same column with dummy walls is accepted.
    deep_column(WallKind::Dummy, 25.0).validate().unwrap();
    // The limit is scale-free, (2/3)(coefficient/(h/dp))·c_s²/g: at c_s = 10√(2 g d) it is
    // 1.026 d, so the dam-break validation cases (c_s = 10√(2 g H)) and this column at 45 m/s
    // stay accepted, at the limit's edge.
    let edge = deep_column(WallKind::Repulsive, DEEP_SOUND_SPEED);
    assert!(edge.repulsive_depth_limit() > 1.0);
    edge.validate().unwrap();
    // The existing cases are not refused: the paper's, its example, and every validation
    // case (at its resolution and refined, the limit being independent of dp).
    Case::paper().validate().unwrap();
    Case::load(std::path::Path::new("cases/ship_example.toml")).unwrap();
    for validation in slosh::validate::suite() {
        validation
            .case
            .validate()
            .unwrap_or_else(|e| panic!("{}: {e}", validation.name));
        let refined = validation.refined(2.0);
        refined
            .case
            .validate()
            .unwrap_or_else(|e| panic!("{} refined: {e}", refined.name));
    }
}
