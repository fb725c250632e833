//! Free-surface elevation gauges and pressure probes fixed to the tank, read from the particles
//! by kernel interpolation (the cubic spline of eq. 1).

use crate::case::Case;
use crate::solver::Simulation;
use crate::Real;

/// Shepard-normalised kernel interpolation at the earth point `point`:
/// (Σ_j f_j W_j V_j / Σ_j W_j V_j, Σ_j W_j V_j) with V_j = m_j/ρ_j, eq. (2) divided by the
/// interpolated volume fraction. The second value is that fraction (1 inside the liquid,
/// about ½ on its free surface, 0 outside).
fn shepard(
    simulation: &Simulation,
    point: [Real; 2],
    field: &dyn Fn(usize) -> Real,
) -> (Real, Real) {
    let f = &simulation.fluid;
    let kernel = simulation.kernel();
    let support = kernel.support_radius();
    let (mut weighted, mut fraction) = (0.0, 0.0);
    simulation.for_each_fluid_near(point, |j| {
        let r = (f.x[j] - point[0]).hypot(f.y[j] - point[1]);
        if r < support {
            let w = kernel.value(r) * f.mass[j] / f.density[j];
            weighted += w * field(j);
            fraction += w;
        }
    });
    if fraction > 0.0 {
        (weighted / fraction, fraction)
    } else {
        (Real::NAN, 0.0)
    }
}

/// Pressure (Pa) at the tank point `tank_point`. On a wall (within dp/2), the pressure the wall
/// feels: its boundary particles' normal load per unit length, Shepard-averaged along the wall
/// (`Simulation::wall_pressure`), what a flush-mounted sensor measures and what the loads of
/// eq. (12) are made of. Elsewhere the particles' pressures, Shepard-normalised; NaN when no
/// particle is within 2h (the point is dry).
pub fn probe_pressure(simulation: &Simulation, tank_point: [Real; 2]) -> Real {
    if let Some(pressure) = simulation.wall_pressure(tank_point) {
        return pressure;
    }
    let pose = simulation.pose_at(simulation.time());
    let point = pose.to_earth(tank_point);
    shepard(simulation, point, &|j| simulation.fluid.pressure[j]).0
}

/// Free-surface elevation (m above the tank bottom) along the vertical tank line x = `tank_x`:
/// the highest height where the kernel-interpolated volume fraction Σ_j W_j m_j/ρ_j falls
/// through ½, found on steps of dp/4 from the bottom up and refined linearly. 0 when dry.
pub fn gauge_elevation(simulation: &Simulation, case: &Case, tank_x: Real) -> Real {
    let pose = simulation.pose_at(simulation.time());
    let step = 0.25 * case.sph.particle_spacing;
    let steps = (case.tank.height / step).ceil() as usize;
    let fraction_at = |height: Real| {
        let point = pose.to_earth([tank_x, case.tank.bottom_above_axis + height]);
        shepard(simulation, point, &|_| 0.0).1
    };
    last_half_crossing(steps, step, fraction_at)
}

/// The farthest s = k·step (k ≤ `steps`) where `fraction_at(s)` falls through ½, refined
/// linearly between the two samples around it; 0 when it never does.
fn last_half_crossing(steps: usize, step: Real, fraction_at: impl Fn(Real) -> Real) -> Real {
    let mut crossing = 0.0;
    let mut previous = fraction_at(0.0);
    for k in 1..=steps {
        let s = k as Real * step;
        let current = fraction_at(s);
        if previous >= 0.5 && current < 0.5 {
            let w = (previous - 0.5) / (previous - current);
            crossing = s - step + w * step;
        }
        previous = current;
    }
    crossing
}

/// Position of a surge front along the tank bottom (m from the left wall): the farthest point
/// of the line one particle spacing above the bottom where the kernel-interpolated volume
/// fraction is still ½ or more (the gauges' free-surface test laid along the floor), found on
/// steps of dp/4 and refined linearly. Particles thrown ahead of the surge do not count.
pub fn front_position(simulation: &Simulation, case: &Case) -> Real {
    let pose = simulation.pose_at(simulation.time());
    let dp = case.sph.particle_spacing;
    let step = 0.25 * dp;
    let steps = (case.tank.breadth / step).ceil() as usize;
    let fraction_at = |distance: Real| {
        let tank = [
            distance - 0.5 * case.tank.breadth,
            case.tank.bottom_above_axis + dp,
        ];
        shepard(simulation, pose.to_earth(tank), &|_| 0.0).1
    };
    last_half_crossing(steps, step, fraction_at)
}

/// Header of `gauges.csv` for the case's gauges and probes.
pub fn header(case: &Case) -> String {
    let mut columns = vec!["t_s".to_string()];
    columns.extend(case.gauges.iter().map(|g| format!("gauge_{}_m", g.name)));
    columns.extend(case.probes.iter().map(|p| format!("probe_{}_Pa", p.name)));
    columns.join(",")
}

/// One row of `gauges.csv`: time, then every gauge's elevation and every probe's pressure.
pub fn row(simulation: &Simulation, case: &Case) -> Vec<Real> {
    let mut values = vec![simulation.time()];
    values.extend(
        case.gauges
            .iter()
            .map(|g| gauge_elevation(simulation, case, g.x)),
    );
    values.extend(
        case.probes
            .iter()
            .map(|p| probe_pressure(simulation, [p.x, p.y])),
    );
    values
}
