//! Gauges, probes, liquid regions and the open top, against the exact geometry and analytic
//! fields.

mod common;

use slosh::probes::{gauge_elevation, probe_pressure};
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
use slosh::Real;

fn settled(heel_deg: Real) -> (slosh::case::Case, Simulation) {
    let mut case = common::coarse_case();
    case.motion.heel_deg = heel_deg;
    case.motion.roll_amplitude_deg = 0.0;
    case.validate().unwrap();
    let mut sim = Simulation::new(&case);
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    (case, sim)
}

/// The free-surface level (earth y) of the liquid at rest in the tank, exactly, for the
/// liquid's area (the particles' volume).
fn exact_level(case: &slosh::case::Case, sim: &Simulation) -> Real {
    let area: Real = sim.fluid.mass.iter().sum::<Real>() / case.liquid.density;
    case.tank_shape()
        .liquid_polygon(case.motion.heel_deg.to_radians(), area)
        .iter()
        .map(|p| p[1])
        .fold(Real::NEG_INFINITY, Real::max)
}

#[test]
fn gauges_read_the_still_surface_upright_and_heeled() {
    for heel in [0.0, 3.0] {
        let (case, sim) = settled(heel);
        let level = exact_level(&case, &sim);
        let angle = heel.to_radians();
        for x in [-0.2, 0.0, 0.25] {
            // The gauge line x = const of the tank meets the level y_earth = level where
            // x sin θ + y cos θ = level; its elevation is measured from the tank bottom.
            // Upright this is the case's depth (the lattice carries exactly B·depth).
            let expected = if heel == 0.0 {
                case.liquid.depth
            } else {
                (level - x * angle.sin()) / angle.cos() - case.tank.bottom_above_axis
            };
            let measured = gauge_elevation(&sim, &case, x);
            // Half a particle spacing: the bound; the surface is resolved to about
            // that by the ½ crossing of the interpolated volume fraction.
            assert!(
                (measured - expected).abs() < 0.5 * case.sph.particle_spacing,
                "heel {heel}°, x = {x}: gauge {measured:.5} m vs exact {expected:.5} m"
            );
        }
    }
}

#[test]
fn wall_probes_read_the_hydrostatic_pressure_upright_and_heeled() {
    for heel in [0.0, 3.0] {
        let (case, sim) = settled(heel);
        let level = exact_level(&case, &sim);
        let pose = slosh::motion::Pose::tilted(heel.to_radians());
        for x in [-0.1, 0.0, 0.1] {
            let tank_point = [x, case.tank.bottom_above_axis];
            let depth_above = level - pose.to_earth(tank_point)[1];
            let expected = case.liquid.density * slosh::GRAVITY * depth_above;
            let measured = probe_pressure(&sim, tank_point);
            // 5%: the bound for a probe in a resting column.
            assert!(
                (measured / expected - 1.0).abs() < 0.05,
                "heel {heel}°, bottom probe at x = {x}: {measured:.1} Pa vs ρ0 g d = {expected:.1} Pa"
            );
        }
    }
}

#[test]
fn probes_interpolate_the_pressure_at_their_tank_point() {
    // Probes interpolate whatever field the particles carry: give them p = a + b·y (earth),
    // and a probe inside the liquid must read it at its own (rolled) position.
    let (case, mut sim) = settled(3.0);
    let (a, b) = (1000.0, -9810.0);
    for k in 0..sim.fluid.len() {
        sim.fluid.pressure[k] = a + b * sim.fluid.y[k];
    }
    let pose = slosh::motion::Pose::tilted(3.0_f64.to_radians());
    let level = exact_level(&case, &sim);
    for x in [-0.15, 0.0, 0.15] {
        // Halfway between the bottom and the surface, where the kernel is least truncated.
        let bottom = pose.to_earth([x, case.tank.bottom_above_axis])[1];
        let half_depth = 0.5 * (level - bottom) / 3.0_f64.to_radians().cos();
        let tank_point = [x, case.tank.bottom_above_axis + half_depth];
        let earth = pose.to_earth(tank_point);
        let expected = a + b * earth[1];
        let measured = probe_pressure(&sim, tank_point);
        // Shepard interpolation reproduces a linear field up to b times the offset of the
        // kernel-weighted mean position, well under a tenth of a spacing inside the liquid.
        assert!(
            (measured - expected).abs() < 0.1 * b.abs() * case.sph.particle_spacing,
            "x = {x}: probe {measured:.2} Pa vs field {expected:.2} Pa"
        );
    }
    // A probe above the liquid is dry.
    assert!(probe_pressure(&sim, [0.0, case.tank.bottom_above_axis + 0.13]).is_nan());
}

#[test]
fn liquid_regions_keep_their_mass_and_an_open_top_has_no_top_wall() {
    let mut case = common::coarse_case();
    case.tank.open_top = true;
    // A dam-break column at the left wall, 0.1 m wide and 0.06 m high, and a pool on the right.
    case.liquid.regions = Some(vec![[0.0, 0.0, 0.1, 0.06], [0.5, 0.0, 0.64, 0.02]]);
    case.validate().unwrap();
    let sim = Simulation::new(&case);
    let area: Real = sim.fluid.mass.iter().sum::<Real>() / case.liquid.density;
    // Each rectangle's particles carry exactly its area.
    assert!(
        (area - (0.1 * 0.06 + 0.14 * 0.02)).abs() < 1e-12,
        "area {area}"
    );
    // No boundary particle of a top wall (inward normal pointing down).
    assert!(sim.boundary.tank_ny.iter().all(|&n| n != -1.0));
    assert!(!sim.boundary.is_empty());
    let bad = slosh::case::Case::from_toml(&slosh::case::DEFAULT_CASE_TOML.replace(
        "density = 1000.0",
        "density = 1000.0\nregions = [[0.0, 0.0, 0.9, 0.05]]",
    ));
    let message = bad.unwrap_err().to_string();
    assert!(message.contains("liquid.regions"), "{message}");
}
