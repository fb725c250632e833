use slosh::case::Case;
use slosh::motion::Pose;
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
fn main() {
    let mut case = Case::paper();
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    case.sph.particle_spacing = a[0];
    case.sph.boundary_spacing = a[0];
    case.run.settling_time = 1.0;
    let w1 = case.first_sloshing_frequency();
    let period = 2.0 * std::f64::consts::PI / w1;
    let amp = a[1].to_radians();
    let mut sim = Simulation::new(&case);
    settle(&mut sim, 1.0, &mut Silent).unwrap();
    let pose_of = move |_: &Simulation, t: f64| {
        if t <= 0.0 || t >= period {
            Pose::UPRIGHT
        } else {
            Pose {
                angle: amp * (w1 * t).sin(),
                angular_velocity: amp * w1 * (w1 * t).cos(),
            }
        }
    };
    let mut next = 0.0;
    while sim.time() < 4.5 * period {
        let r = sim.step_with_pose(1.0, &pose_of).unwrap();
        if r.time >= next {
            next += 0.05;
            println!("{:.2} {:.4}", r.time, r.loads.moment);
        }
    }
}
