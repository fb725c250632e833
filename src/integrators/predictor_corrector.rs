//! The predictor-corrector of Monaghan (1989) as used by Gray (2001), in the conventions'
//! reading.

use super::{Integrator, ParticleSystem, StepTaken};
use crate::sph::neighbors::ParticleOrder;
use crate::Real;

/// Predict v, ρ and r to the half step with the rates at t_n, evaluate the rates there,
/// correct, and extrapolate to t_n + Δt: two evaluations per step.
#[derive(Debug, Clone, Default)]
pub struct PredictorCorrector {
    /// The state at t_n, saved for the corrector.
    start_x: Vec<Real>,
    start_y: Vec<Real>,
    start_vx: Vec<Real>,
    start_vy: Vec<Real>,
    start_density: Vec<Real>,
}

impl PredictorCorrector {
    /// The integrator for `particles` fluid particles.
    pub fn new(particles: usize) -> Self {
        Self {
            start_x: vec![0.0; particles],
            start_y: vec![0.0; particles],
            start_vx: vec![0.0; particles],
            start_vy: vec![0.0; particles],
            start_density: vec![0.0; particles],
        }
    }
}

impl Integrator for PredictorCorrector {
    fn step<S: ParticleSystem>(
        &mut self,
        system: &mut S,
        max_dt: Real,
    ) -> Result<StepTaken, S::Error> {
        let t = system.time();
        system.evaluate(t, ParticleOrder::SortOnRebuild);
        let (loads, limits) = (system.loads(), system.time_step_limits()?);
        let dt = limits.step().min(max_dt);
        let half = 0.5 * dt;
        let fluid = system.fluid();
        let n = fluid.len();
        self.start_x.copy_from_slice(&fluid.x);
        self.start_y.copy_from_slice(&fluid.y);
        self.start_vx.copy_from_slice(&fluid.vx);
        self.start_vy.copy_from_slice(&fluid.vy);
        self.start_density.copy_from_slice(&fluid.density);
        // Predictor: rates at t_n carry the state to t_n + dt/2.
        let (fluid, rates) = system.fluid_to_move();
        for (k, r) in rates.iter().enumerate() {
            fluid.x[k] = self.start_x[k] + half * self.start_vx[k];
            fluid.y[k] = self.start_y[k] + half * self.start_vy[k];
            fluid.vx[k] = self.start_vx[k] + half * r.ax;
            fluid.vy[k] = self.start_vy[k] + half * r.ay;
            fluid.density[k] = self.start_density[k] + half * r.density_rate;
        }
        // The particles keep their order: the saved state stays aligned with them.
        system.evaluate(t + half, ParticleOrder::Keep);
        // Corrector at the half step with its own rates, then x^{n+1} = 2 x^{n+1/2} − x^n.
        let (fluid, rates) = system.fluid_to_move();
        for (k, r) in rates.iter().enumerate() {
            let vx_half = self.start_vx[k] + half * r.ax;
            let vy_half = self.start_vy[k] + half * r.ay;
            fluid.x[k] = self.start_x[k] + dt * vx_half;
            fluid.y[k] = self.start_y[k] + dt * vy_half;
            fluid.vx[k] = self.start_vx[k] + dt * r.ax;
            fluid.vy[k] = self.start_vy[k] + dt * r.ay;
            fluid.density[k] = self.start_density[k] + dt * r.density_rate;
        }
        // Settling (t < 0): relax the velocities.
        let factor = system.settling_factor(t, dt);
        if factor != 1.0 {
            let (fluid, _) = system.fluid_at_fixed_positions();
            for k in 0..n {
                fluid.vx[k] *= factor;
                fluid.vy[k] *= factor;
            }
        }
        // The walls where the state is (for wall pressures read between steps).
        system.advance_clock(dt);
        system.check()?;
        Ok(StepTaken { dt, loads, limits })
    }
}
