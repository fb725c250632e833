use slosh::case::Case;
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
fn main() {
    let mut case = Case::paper();
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    case.sph.particle_spacing = a[0];
    case.sph.boundary_spacing = a[1];
    case.run.settling_time = a[2];
    case.sph.viscosity_alpha = a[3];
    case.motion.roll_amplitude_deg = 0.0;
    if a.len() > 4 {
        case.sph.courant_factor = a[4];
    }
    let mut sim = Simulation::new(&case);
    eprintln!(
        "fluid {} boundary {} dt {:?}",
        sim.fluid.len(),
        sim.boundary.len(),
        case.sph
    );
    settle(&mut sim, 1.0, &mut Silent).unwrap();
    let mut next = 0.0;
    while sim.time() < 1.0 {
        sim.step(1.0).unwrap();
        if sim.time() >= next {
            next += 0.1;
            let f = &sim.fluid;
            let k = (0..f.len())
                .max_by(|&a, &b| f.vx[a].hypot(f.vy[a]).total_cmp(&f.vx[b].hypot(f.vy[b])))
                .unwrap();
            let mut speeds: Vec<f64> = (0..f.len()).map(|k| f.vx[k].hypot(f.vy[k])).collect();
            speeds.sort_by(|a, b| b.total_cmp(a));
            println!("t {:.2} vmax {:.4} at ({:.4}, {:.4}) v=({:.3},{:.3}) rho {:.2} | 10th {:.4} median {:.4}", sim.time(), speeds[0], f.x[k], f.y[k] - 0.1, f.vx[k], f.vy[k], f.density[k], speeds[9], speeds[f.len()/2]);
        }
    }
}
