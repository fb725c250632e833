//! Without artificial viscosity the SPH equations conserve energy (kinetic, gravitational,
//! internal of eq. 8 and the boundary force's potential); the leap-frog must keep it.

mod common;

use slosh::case::{Case, Integrator};
use slosh::kernel::tangential_weight;
use slosh::run::{settle, Silent};
use slosh::solver::Simulation;
use slosh::{Real, GRAVITY};

/// ∫_u^2 F_b(s) ds, the potential of the boundary profile of eq. (9) (u = r⊥/h).
fn profile_potential(u: Real) -> Real {
    let tail = |u: Real| (2.0 - u).powi(3) / 6.0;
    let middle = |u: Real| 0.5 - (u * u - 0.5 * u * u * u) + tail(1.0);
    if u >= 2.0 {
        0.0
    } else if u >= 1.0 {
        tail(u)
    } else if u >= 2.0 / 3.0 {
        middle(u)
    } else {
        2.0 / 3.0 * (2.0 / 3.0 - u) + middle(2.0 / 3.0)
    }
}

/// Total energy per unit width (J/m) of the liquid in the still tank.
fn energy(sim: &Simulation, case: &Case) -> Real {
    let f = &sim.fluid;
    let b = &sim.boundary;
    let h = case.smoothing_length();
    let strength = case.sph.boundary_force_coefficient * case.sph.sound_speed.powi(2);
    let rho0 = case.liquid.density;
    let stiffness = case.sph.sound_speed.powi(2) * rho0 / 7.0;
    // e(ρ) = ∫ P/ρ² dρ for P = B[(ρ/ρ0)^7 − 1].
    let internal = |rho: Real| stiffness * (rho / rho0).powi(6) / (6.0 * rho) + stiffness / rho;
    let mut total = 0.0;
    for i in 0..f.len() {
        let kinetic = 0.5 * (f.vx[i].powi(2) + f.vy[i].powi(2));
        let mut wall = 0.0;
        for a in 0..b.len() {
            let (rx, ry) = (f.x[i] - b.x[a], f.y[i] - b.y[a]);
            let normal = rx * b.nx[a] + ry * b.ny[a];
            let along = rx * b.ny[a] - ry * b.nx[a];
            wall +=
                strength * profile_potential(normal / h) * tangential_weight(along, b.spacing[a]);
        }
        total += f.mass[i] * (kinetic + GRAVITY * f.y[i] + internal(f.density[i]) + wall);
    }
    total
}

/// Settles a deep tank, starts its first sloshing mode as a potential flow and returns the
/// largest departure of the energy from its start over `duration`, over the start's kinetic
/// energy.
fn relative_energy_error(integrator: Integrator, factor: Real, duration: Real) -> Real {
    let mut case = common::coarse_case();
    case.tank.breadth = 0.3;
    case.tank.height = 0.3;
    case.liquid.depth = 0.1;
    case.motion.roll_amplitude_deg = 0.0;
    case.sph.viscosity_alpha = 0.0;
    case.sph.integrator = integrator;
    case.sph.courant_factor = Some(factor);
    case.run.settling_time = 1.0;
    case.validate().unwrap();
    let mut sim = Simulation::new(&case);
    settle(&mut sim, 1.0, &mut Silent).expect("settling runs");
    // φ = A cos k(x + B/2) cosh k(y − y_b) / cosh kh, k = π/B: v = ∇φ, 20 cm/s at the surface.
    let k = std::f64::consts::PI / case.tank.breadth;
    let (bottom, amplitude) = (case.tank.bottom_above_axis, 0.2 / k);
    let scale = amplitude * k / (k * case.liquid.depth).cosh();
    for i in 0..sim.fluid.len() {
        let (x, y) = (
            sim.fluid.x[i] + 0.5 * case.tank.breadth,
            sim.fluid.y[i] - bottom,
        );
        sim.fluid.vx[i] = -scale * (k * x).sin() * (k * y).cosh();
        sim.fluid.vy[i] = scale * (k * x).cos() * (k * y).sinh();
    }
    let kinetic: Real = (0..sim.fluid.len())
        .map(|i| 0.5 * sim.fluid.mass[i] * (sim.fluid.vx[i].powi(2) + sim.fluid.vy[i].powi(2)))
        .sum();
    let start = energy(&sim, &case);
    let mut worst: Real = 0.0;
    let mut count = 0;
    while sim.time() < duration {
        sim.step(1.0).expect("the free wave stays valid");
        count += 1;
        if count % 25 == 0 {
            worst = worst.max((energy(&sim, &case) - start).abs());
        }
    }
    worst / kinetic
}

#[test]
fn leapfrog_keeps_the_energy_of_a_free_wave_where_the_predictor_corrector_grows() {
    let full = relative_energy_error(Integrator::Leapfrog, 1.0, 1.0);
    let quarter = relative_energy_error(Integrator::Leapfrog, 0.25, 1.0);
    let reference = relative_energy_error(Integrator::PredictorCorrector, 0.25, 0.5);
    eprintln!(
        "largest energy error, in units of the wave's kinetic energy: leap-frog {full:.3} \
         (at Δt_2/4: {quarter:.3}) over 1 s, predictor-corrector {reference:.1} over 0.5 s"
    );
    // 0.5: the leap-frog's error does not shrink with the step (0.24-0.32 measured at Δt_2,
    // Δt_2/2 and Δt_2/4), so it is the model's own: the tangential weights P of eq. (11) carry
    // no tangential force, so the wall force is not exactly a potential force.
    for error in [full, quarter] {
        assert!(
            error < 0.5,
            "leap-frog energy error {error:.3} of the wave's kinetic energy"
        );
    }
    // Without viscosity the predictor-corrector (explicit midpoint) grows every acoustic
    // mode: the departure README explains. 5 is far below its e-fold growth every ~0.2 s.
    assert!(
        reference > 5.0,
        "predictor-corrector energy error only {reference:.2}"
    );
}
