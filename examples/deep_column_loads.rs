//! Where the weight of tests/dummy_walls.rs's 1 m still column goes (docs/fidelity.md, "The
//! smooth band and the deep column"): the liquid's force on the bottom band, the side bands and
//! the corner blocks of the dummy walls, the bottom's load and probes across the width, and the
//! lowest row of particles, after the test's 8 s of settling and 1 s at rest.
//!
//!   cargo run --release --example deep_column_loads -- central
//!   cargo run --release --example deep_column_loads -- smooth [δ] [A]
//!
//! with the density diffusion δ (`sph.density_diffusion`) and the shifting coefficient A
//! (`sph.particle_shifting`), both 0 when left out.

use slosh::case::{Case, WallKind, WallPressureForce};
use slosh::probes::probe_pressure;
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
use slosh::walls::WallModel;
use slosh::Real;

/// Columns of the bottom's load and probe rows (one per particle column).
const COLUMNS: usize = 10;

fn main() {
    let choice = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "central".to_string());
    let pressure_force: WallPressureForce = choice.parse().unwrap_or_else(|message| {
        eprintln!("{message}");
        std::process::exit(2)
    });
    // The column of tests/dummy_walls.rs: B = 0.2 m, 1 m deep, dp = 2 cm, c_s = 45 m/s.
    let mut case = Case::paper();
    case.tank.breadth = 0.2;
    case.tank.height = 1.2;
    case.liquid.depth = 1.0;
    case.sph.particle_spacing = 0.02;
    case.sph.boundary_spacing = 0.02;
    case.sph.sound_speed = 45.0;
    case.sph.walls = WallKind::Dummy;
    case.sph.wall_pressure_force = pressure_force;
    case.motion.roll_amplitude_deg = 0.0;
    case.run.settling_time = 8.0;
    let number = |k: usize| -> Real {
        std::env::args().nth(k).map_or(0.0, |text| {
            text.parse().unwrap_or_else(|_| {
                eprintln!("argument {k}: `{text}` is not a number");
                std::process::exit(2)
            })
        })
    };
    case.sph.density_diffusion = number(2);
    case.sph.particle_shifting = number(3);
    if let Err(error) = case.validate() {
        eprintln!("{error}");
        std::process::exit(2)
    }
    let mut sim = Simulation::new(&case);
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    while sim.time() < 1.0 {
        sim.step(1.0).expect("the still column stays valid");
    }

    let half = 0.5 * case.tank.breadth;
    let bottom = case.tank.bottom_above_axis;
    let width = case.tank.breadth / COLUMNS as Real;
    let weight = case.liquid.density * case.tank.breadth * case.liquid.depth * slosh::GRAVITY;
    let rho_g_d = weight / case.tank.breadth;
    // The liquid's force on each wall particle, summed per band (tank frame = earth frame here).
    let forces = sim.wall_forces();
    let particles = sim.boundary.particles();
    let (mut bottom_band, mut side_bands, mut corners) = (0.0, 0.0, 0.0);
    let mut bottom_load = [0.0; COLUMNS];
    for (a, force) in forces.iter().enumerate() {
        let (x, y) = (particles.tank_x[a], particles.tank_y[a]);
        let (beside, below) = (x.abs() > half, y < bottom);
        match (beside, below) {
            (true, true) => corners -= force[1],
            (true, false) => side_bands -= force[1],
            (false, _) => {
                bottom_band -= force[1];
                let column = ((x + half) / width)
                    .floor()
                    .clamp(0.0, (COLUMNS - 1) as Real);
                bottom_load[column as usize] -= force[1];
            }
        }
    }
    println!(
        "{choice} wall pressure force, δ = {}, A = {}:",
        case.sph.density_diffusion, case.sph.particle_shifting
    );
    println!("the column's weight {weight:.1} N/m carried by");
    println!("  the bottom band   {:.4}", bottom_band / weight);
    println!("  the side bands    {:.4}", side_bands / weight);
    println!("  the corner blocks {:.4}", corners / weight);
    let row = |values: Vec<Real>| {
        values
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "bottom band's load per column / (ρ0 g d · B/{COLUMNS}): {}",
        row(bottom_load.iter().map(|f| f / (rho_g_d * width)).collect())
    );
    println!(
        "bottom probes / ρ0 g d:                        {}",
        row((0..COLUMNS)
            .map(|k| {
                let x = -half + (k as Real + 0.5) * width;
                probe_pressure(&sim, [x, bottom]) / rho_g_d
            })
            .collect())
    );
    let fluid = &sim.fluid;
    let mut lowest: Vec<usize> = (0..fluid.len()).collect();
    lowest.sort_by(|&i, &j| fluid.y[i].total_cmp(&fluid.y[j]));
    lowest.truncate(COLUMNS);
    lowest.sort_by(|&i, &j| fluid.x[i].total_cmp(&fluid.x[j]));
    println!(
        "lowest row, height above the bottom / dp:      {}",
        row(lowest
            .iter()
            .map(|&i| (fluid.y[i] - bottom) / case.sph.particle_spacing)
            .collect())
    );
    println!(
        "lowest row, pressure / ρ0 g d:                 {}",
        row(lowest
            .iter()
            .map(|&i| fluid.pressure[i] / rho_g_d)
            .collect())
    );
}
