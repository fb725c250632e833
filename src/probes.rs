//! Free-surface elevation gauges and pressure probes fixed to the tank, read from the particles
//! by kernel interpolation (the cubic spline of eq. 1).

use crate::case::Case;
use crate::solver::Simulation;
use crate::sph::neighbors::CellList;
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

/// Smallest cluster that counts as liquid body for the surge front: fragments of film count,
/// drops of one to three particles thrown ahead (spray) do not.
const FRONT_CLUSTER: usize = 4;

/// Position of a surge front (m from the left wall, along the tank): the farthest particle of
/// any cluster of at least `FRONT_CLUSTER` particles linked by distances below 2h (particles
/// that interact), plus dp/2 so that the resting column reads its width. This is the leading
/// edge the experiments read off photographs. It does not jump back when a thin tip floats
/// above the floor or loses a drop, which a fluid-fraction test along the floor did (±10%
/// between samples).
pub fn front_position(simulation: &Simulation, case: &Case) -> Real {
    let pose = simulation.pose_at(simulation.time());
    let rotation = pose.rotation();
    let f = &simulation.fluid;
    let (x, y): (Vec<Real>, Vec<Real>) = (0..f.len())
        .map(|k| {
            let [x, y] = rotation.to_tank([f.x[k], f.y[k]]);
            (x, y)
        })
        .unzip();
    let link = simulation.kernel().support_radius();
    match farthest_in_clusters(&x, &y, link, FRONT_CLUSTER) {
        Some(k) => x[k] + 0.5 * case.sph.particle_spacing + 0.5 * case.tank.breadth,
        None => 0.0,
    }
}

/// Index of the largest-x point among the clusters of at least `min_size` points, points being
/// in one cluster when a chain of distances below `link` joins them; None when no cluster is
/// that large. The project's cell list (cells `link` wide) keeps the search linear.
fn farthest_in_clusters(x: &[Real], y: &[Real], link: Real, min_size: usize) -> Option<usize> {
    let mut cells = CellList::new(link);
    cells.build(x, y);
    let link_squared = link * link;
    let mut visited = vec![false; x.len()];
    let mut stack = Vec::new();
    let mut farthest: Option<usize> = None;
    for seed in 0..x.len() {
        if visited[seed] {
            continue;
        }
        visited[seed] = true;
        stack.push(seed);
        let (mut size, mut tip) = (0, seed);
        while let Some(k) = stack.pop() {
            size += 1;
            if x[k] > x[tip] {
                tip = k;
            }
            cells.for_each_candidate(x[k], y[k], |other| {
                let distance_squared = (x[other] - x[k]).powi(2) + (y[other] - y[k]).powi(2);
                if !visited[other] && distance_squared < link_squared {
                    visited[other] = true;
                    stack.push(other);
                }
            });
        }
        if size >= min_size && farthest.is_none_or(|f| x[tip] > x[f]) {
            farthest = Some(tip);
        }
    }
    farthest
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A block of `columns` × `rows` points spaced 1 apart from (x0, 0).
    fn block(x0: Real, columns: usize, rows: usize) -> (Vec<Real>, Vec<Real>) {
        (0..columns * rows)
            .map(|k| (x0 + (k % columns) as Real, (k / columns) as Real))
            .unzip()
    }

    #[test]
    fn the_front_is_the_body_not_the_spray() {
        let (mut x, mut y) = block(0.0, 10, 5);
        // A three-point drop well ahead, and a lone point farther still.
        x.extend([20.0, 20.5, 21.0, 30.0]);
        y.extend([0.0, 0.0, 0.0, 0.0]);
        let front = farthest_in_clusters(&x, &y, 1.5, 4).unwrap();
        assert_eq!(x[front], 9.0);
    }

    #[test]
    fn a_thin_attached_film_counts_to_its_tip() {
        let (mut x, mut y) = block(0.0, 10, 5);
        // A film one point thick running on from the block, with a 1.4 gap below the link.
        x.extend((0..8).map(|k| 10.4 + 1.4 * k as Real));
        y.extend([0.0; 8]);
        let front = farthest_in_clusters(&x, &y, 1.5, 4).unwrap();
        assert!((x[front] - (10.4 + 1.4 * 7.0)).abs() < 1e-12);
        // A four-point fragment detached from it still counts: it is liquid, not spray.
        x.extend([40.0, 41.0, 42.0, 43.0]);
        y.extend([0.0; 4]);
        let front = farthest_in_clusters(&x, &y, 1.5, 4).unwrap();
        assert_eq!(x[front], 43.0);
        assert_eq!(farthest_in_clusters(&x, &y, 1.5, 100), None);
    }
}
