//! Why a run stops early, and the check after every step that finds it.

use crate::geometry::TankShape;
use crate::motion::Pose;
use crate::sph::particles::FluidParticles;
use crate::sph::SERIAL_LOOP;
use crate::Real;
use rayon::prelude::*;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// A fluid particle crossed a wall.
    #[error(
        "at t = {time:.6} s fluid particle {particle} left the tank: tank coordinates ({x:.5}, {y:.5}) m are outside x in [{x_min}, {x_max}], y in [{y_min}, {y_max}]"
    )]
    ParticleLeftTank {
        /// Simulated time (s).
        time: Real,
        /// Particle id (its index in the initial lattice).
        particle: u32,
        /// Tank-frame x (m).
        x: Real,
        /// Tank-frame y (m).
        y: Real,
        /// Tank interior bounds (m).
        x_min: Real,
        /// Tank interior bounds (m).
        x_max: Real,
        /// Tank interior bounds (m).
        y_min: Real,
        /// Tank interior bounds (m).
        y_max: Real,
    },
    /// A density, velocity or position became NaN or infinite.
    #[error("at t = {time:.6} s fluid particle {particle} has a non-finite {quantity} ({value})")]
    NonFinite {
        /// Simulated time (s).
        time: Real,
        /// Particle id.
        particle: u32,
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: Real,
    },
    /// The boundary criterion drove the time step to a vanishing value.
    #[error(
        "at t = {time:.6} s the time step collapsed to {dt:.3e} s: fluid particle {particle} is {distance:.3e} m from a wall (boundary criterion of section 3.5), moving at {speed:.2} m/s; the run is unstable{}",
        collapse_hint(*stopped_up_to)
    )]
    TimeStepCollapsed {
        /// Simulated time (s).
        time: Real,
        /// Id of the particle closest to a wall.
        particle: u32,
        /// The step (s).
        dt: Real,
        /// Smallest normal distance to a boundary particle (m).
        distance: Real,
        /// That particle's speed (m/s, earth frame).
        speed: Real,
        /// The largest speed the walls stop a lone particle at (m/s), for a bounded wall force
        /// (`Walls::largest_stopped_speed`).
        stopped_up_to: Option<Real>,
    },
}

/// What to do about a collapsed step: with a bounded wall force, its limit and the remedies.
fn collapse_hint(stopped_up_to: Option<Real>) -> String {
    match stopped_up_to {
        Some(speed) => format!(
            ". The repulsive walls (eqs. 9-11) stop a lone particle running straight at a wall \
             only up to {speed:.2} m/s, and less when liquid pushes behind it (a wave impact): \
             raise sph.boundary_force_coefficient or use sph.walls = \"dummy\""
        ),
        None => String::new(),
    }
}

/// Whether the fluid at `time`, with the tank at `pose`, is still physical: the first particle
/// in storage order (whatever the thread count) with a non-finite value, or beyond the line of
/// the wall particles (`walls`, the rectangle they line; no top line with `open_top`).
pub fn check_particles(
    fluid: &FluidParticles,
    walls: &TankShape,
    open_top: bool,
    pose: &Pose,
    time: Real,
) -> Result<(), SimulationError> {
    // A particle has crossed a wall when it is beyond the boundary particles' line.
    let [x_min, y_min] = [-0.5 * walls.breadth, walls.bottom_above_axis];
    let [x_max, y_max] = [x_min + walls.breadth, y_min + walls.height];
    let f = fluid;
    let rotation = pose.rotation();
    let failure = |k: usize| -> Option<SimulationError> {
        let fields = [
            ("density", f.density[k]),
            ("x velocity", f.vx[k]),
            ("y velocity", f.vy[k]),
            ("x position", f.x[k]),
            ("y position", f.y[k]),
        ];
        if let Some((quantity, value)) = fields.into_iter().find(|(_, v)| !v.is_finite()) {
            return Some(SimulationError::NonFinite {
                time,
                particle: f.id[k],
                quantity,
                value,
            });
        }
        let [x, y] = rotation.to_tank([f.x[k], f.y[k]]);
        if x < x_min || x > x_max || y < y_min || (y > y_max && !open_top) {
            return Some(SimulationError::ParticleLeftTank {
                time,
                particle: f.id[k],
                x,
                y,
                x_min,
                x_max,
                y_min,
                y_max,
            });
        }
        None
    };
    // The first failing particle in storage order, whatever the thread count.
    match (0..f.len())
        .into_par_iter()
        .with_min_len(SERIAL_LOOP)
        .find_map_first(failure)
    {
        Some(error) => Err(error),
        None => Ok(()),
    }
}
