//! δ-SPH density diffusion: a diffusive term added to the continuity equation (eq. 4) that
//! damps the particle-scale noise of the density, and hence of the pressure, of weakly
//! compressible SPH.
//!
//! The term is that of Molteni & Colagrossi (2009, "A simple procedure to improve the pressure
//! evaluation in hydrodynamic context using the SPH", Comput. Phys. Commun. 180, 861-872):
//!
//!   D_a = δ h c_s Σ_b ψ_ab · ∇_a W_ab V_b,   ψ_ab = 2 (ρ_b − ρ_a) (r_b − r_a) / |r_ab|²,
//!
//! with r_ab = r_a − r_b, ∇_a W_ab = (dW/dr)/r · r_ab and V_b = m_b/ρ_b. Written with the
//! (dW/dr)/r the pair passes store (negative inside the support), ψ_ab·∇_a W_ab =
//! −2 (ρ_b − ρ_a) (dW/dr)/r, so
//!
//!   D_a = 2 δ h c_s Σ_b (ρ_a − ρ_b) (dW/dr)/r|_ab V_b:
//!
//! a particle denser than its neighbours (ρ_a > ρ_b, (dW/dr)/r < 0) loses density, its
//! neighbours gain it: the term diffuses, like δ h c_s ∇²ρ to which it tends for a smooth field.
//!
//! In a still liquid the density rises with depth (the inverse of eq. 8 of the hydrostatic
//! pressure), and the term above diffuses that profile away: the column loses its hydrostatic
//! pressure over time. Fourtakas, Dominguez, Vacondio & Rogers (2019, "Local uniform stencil
//! (LUST) boundary condition for arbitrary 3-D boundaries in parallel smoothed particle
//! hydrodynamics (SPH) models", Comput. Fluids 190, 346-361; the "density diffusion term"
//! of DualSPHysics) subtract the hydrostatic density difference of the pair, from the Tait
//! equation for the vertical separation z_ab = y_a − y_b:
//!
//!   ρ^H_ab = ρ0 [(1 + ρ0 g z_ab / B)^{1/γ} − 1],   B = c_s² ρ0/γ (eq. 8),
//!
//! the density of b minus that of a when a sits at the free surface and b at z_ab below it.
//! The pair term becomes (ρ_a − ρ_b + ρ^H_ab): zero in a hydrostatic column. Here ρ^H_ab is
//! taken as the odd part of that expression, ½[ρ^H(z_ab) − ρ^H(−z_ab)], so that it is exactly
//! antisymmetric (ρ^H_ba = −ρ^H_ab) and the pair term too: Σ_a V_a D_a = 0 for any particles,
//! the diffusion only moves density between neighbours. The even part it drops is
//! (1/γ)(1/γ − 1)/2 · ρ0 a² with a = ρ0 g z_ab/B ≤ γ g 2h/c_s² (1.4·10⁻³ in the paper's
//! case), about 6·10⁻⁴ of the odd part there, less than the difference between either form
//! and the exact hydrostatic difference of two particles 3 cm below the surface (3·10⁻³). The
//! odd part is evaluated by its Taylor series ρ0 [a/γ + (1/γ)(1/γ − 1)(1/γ − 2) a³/6], whose
//! next term is 1.5·10⁻¹ a⁴ of the first (below 10⁻¹¹ in the paper's case).
//!
//! Gravity is the earth frame's, (0, −g), also while the tank rolls and accelerates: the
//! particles are in the earth frame, the hydrostatic part of their density gradient is set by
//! the weight of the liquid, and what the tank's acceleration adds to the pressure gradient is
//! the liquid's own dynamic response (a few percent of g at the paper's 6° roll, θa ω² r), which
//! the diffusion should damp like the rest of the noise rather than be told about. It also
//! keeps ρ^H_ab a fixed function of z_ab, with no per-step input from the motion.
//!
//! Only fluid–fluid pairs carry the term. The repulsive walls (eqs. 9-11) have no density; the
//! dummy walls' density is not integrated but set from their pressure extrapolated from the
//! fluid (Adami et al. 2012, eqs. 27-28): a fluid–wall flux would leave the liquid without
//! reaching a particle whose density it changes, so it would create or destroy mass, and near a
//! wall the fluid-only sum merely sees a truncated kernel, as it does at the free surface.

use super::eos::GAMMA;
use super::particles::FluidParticles;
use crate::{Real, GRAVITY};

/// The diffusive term of the continuity equation that the pair passes add, once per fluid
/// pair and once per particle: an implementation that adds nothing (`NoDiffusion`) compiles
/// the passes exactly as without the term.
pub trait DiffusionTerm: Sync {
    /// ρ_i as `pair` takes it, from the particles' densities `density` (read once per
    /// particle; `NoDiffusion` reads nothing).
    fn particle_density(&self, density: &[Real], i: usize) -> Real;

    /// The pair term of particles i and j, (ρ_i − ρ_j + ρ^H_ij) (dW/dr)/r, with ρ_i =
    /// `density_i`, y_i − y_j = `dy` (m) and the pair's (dW/dr)/r = `gradient` (zero beyond
    /// 2h); `density` holds every particle's density. It is odd in the pair: the term of (j, i)
    /// is its opposite.
    fn pair(&self, density: &[Real], density_i: Real, j: usize, dy: Real, gradient: Real) -> Real;

    /// 2 δ h c_s V_j, V_j = m_j/ρ_j: the weight of a pair term in the rate of particle i when
    /// its partner is j.
    fn weight(&self, j: usize) -> Real;

    /// A pair's part of a particle's continuity rate: the velocity part `velocity_part` plus the
    /// pair term `term` times the partner's `weight` (for `NoDiffusion` exactly the velocity
    /// part).
    fn combine(&self, velocity_part: Real, term: Real, weight: Real) -> Real;
}

/// No density diffusion: the paper's continuity equation (eq. 4).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoDiffusion;

impl DiffusionTerm for NoDiffusion {
    #[inline(always)]
    fn particle_density(&self, _: &[Real], _: usize) -> Real {
        0.0
    }

    #[inline(always)]
    fn pair(&self, _: &[Real], _: Real, _: usize, _: Real, _: Real) -> Real {
        0.0
    }

    #[inline(always)]
    fn weight(&self, _: usize) -> Real {
        0.0
    }

    #[inline(always)]
    fn combine(&self, velocity_part: Real, _: Real, _: Real) -> Real {
        velocity_part
    }
}

/// The δ-SPH term of Molteni & Colagrossi (2009), with or without the hydrostatic correction of
/// Fourtakas et al. (2019) (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensityDiffusion {
    /// δ (dimensionless; 0.1 in Molteni & Colagrossi 2009).
    pub delta: Real,
    /// 2 δ h c_s (m²/s): the factor of the pair sum, with the 2 of ψ_ab.
    scale: Real,
    /// ρ0 g / c_s² (kg/m⁴): the first term of ρ^H_ab per metre of z_ab; 0 without the
    /// correction.
    hydrostatic_linear: Real,
    /// The third-order term of ρ^H_ab per m³ of z_ab³, ρ0 (1/γ)(1/γ−1)(1/γ−2)/6 (ρ0 g/B)³.
    hydrostatic_cubic: Real,
}

impl DensityDiffusion {
    /// The term with coefficient δ = `delta` for smoothing length h = `smoothing_length` (m),
    /// sound speed c_s = `sound_speed` (m/s) and reference density ρ0 = `reference_density`
    /// (kg/m³); with the hydrostatic correction of Fourtakas et al. (2019) when
    /// `hydrostatic_correction`.
    pub fn new(
        delta: Real,
        smoothing_length: Real,
        sound_speed: Real,
        reference_density: Real,
        hydrostatic_correction: bool,
    ) -> Self {
        let exponent = 1.0 / GAMMA as Real;
        // a = ρ0 g z / B per metre of z, B = c_s² ρ0 / γ.
        let a_per_metre = GAMMA as Real * GRAVITY / (sound_speed * sound_speed);
        let (linear, cubic) = if hydrostatic_correction {
            (
                reference_density * exponent * a_per_metre,
                reference_density * exponent * (exponent - 1.0) * (exponent - 2.0) / 6.0
                    * a_per_metre.powi(3),
            )
        } else {
            (0.0, 0.0)
        };
        Self {
            delta,
            scale: 2.0 * delta * smoothing_length * sound_speed,
            hydrostatic_linear: linear,
            hydrostatic_cubic: cubic,
        }
    }

    /// Whether the hydrostatic correction is on.
    pub fn corrects_hydrostatics(&self) -> bool {
        self.hydrostatic_linear != 0.0
    }

    /// ρ^H_ab (kg/m³): the hydrostatic density of b minus that of a for y_a − y_b = `dy` (m), the
    /// odd part of Fourtakas et al.'s Tait expression (module documentation); 0 without the
    /// correction.
    #[inline(always)]
    pub fn hydrostatic_difference(&self, dy: Real) -> Real {
        dy * (self.hydrostatic_linear + self.hydrostatic_cubic * dy * dy)
    }
}

/// The δ-SPH term as the pair passes add it, with each particle's volume V_j = m_j/ρ_j computed
/// once per pass (`fill_volumes`) instead of once per pair: no division in the pair loop.
#[derive(Debug, Clone, Copy)]
pub struct WithVolumes<'a> {
    /// The term.
    pub term: &'a DensityDiffusion,
    /// V_j = m_j/ρ_j of every particle (m²), at the densities of the pass.
    pub volumes: &'a [Real],
}

/// Fills `volumes` with m_j/ρ_j of every particle of `fluid`.
pub fn fill_volumes(fluid: &FluidParticles, volumes: &mut Vec<Real>) {
    volumes.clear();
    volumes.extend(
        fluid
            .mass
            .iter()
            .zip(&fluid.density)
            .map(|(m, rho)| m / rho),
    );
}

impl DiffusionTerm for WithVolumes<'_> {
    #[inline(always)]
    fn particle_density(&self, density: &[Real], i: usize) -> Real {
        density[i]
    }

    /// (ρ_i − ρ_j + ρ^H_ij) (dW/dr)/r.
    #[inline(always)]
    fn pair(&self, density: &[Real], density_i: Real, j: usize, dy: Real, gradient: Real) -> Real {
        (density_i - density[j] + self.term.hydrostatic_difference(dy)) * gradient
    }

    #[inline(always)]
    fn weight(&self, j: usize) -> Real {
        self.term.scale * self.volumes[j]
    }

    /// The pair's share of D_i = 2 δ h c_s Σ_j (ρ_i − ρ_j + ρ^H_ij) (dW/dr)/r V_j.
    #[inline(always)]
    fn combine(&self, velocity_part: Real, term: Real, weight: Real) -> Real {
        velocity_part + term * weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hydrostatic_difference_is_the_odd_part_of_the_tait_expression() {
        let (rho0, c) = (1000.0, 25.0);
        let diffusion = DensityDiffusion::new(0.1, 0.0065, c, rho0, true);
        let stiffness = c * c * rho0 / GAMMA as Real;
        let exponent = 1.0 / GAMMA as Real;
        let tait = |z: Real| rho0 * ((1.0 + rho0 * GRAVITY * z / stiffness).powf(exponent) - 1.0);
        // Out to z = 1 m (a = 0.11, far beyond the paper's 2h = 13 mm) the dropped fifth-order
        // term is 0.15 a⁴ = 2·10⁻⁵ of the value: 1e-4 bounds it; the powf form itself is
        // exact to rounding (1e-16 of ρ0 against a value of 16 kg/m³ there).
        for z in [1e-4, 1e-3, 0.013, 0.1, 1.0] {
            let odd = 0.5 * (tait(z) - tait(-z));
            let series = diffusion.hydrostatic_difference(z);
            assert!(
                (series / odd - 1.0).abs() < 1e-4,
                "z = {z}: series {series} vs {odd}"
            );
            assert_eq!(diffusion.hydrostatic_difference(-z), -series);
        }
        // Against the full (not antisymmetrised) expression, at the paper's 2h: the even part
        // is (1 − 1/γ)/2 · a ≈ 6e-4 of it at a = 1.4e-3; 1e-3 bounds that.
        let z = 0.013;
        let full = tait(z);
        assert!((diffusion.hydrostatic_difference(z) / full - 1.0).abs() < 1e-3);
        // Without the correction there is none.
        let plain = DensityDiffusion::new(0.1, 0.0065, c, rho0, false);
        assert_eq!(plain.hydrostatic_difference(z), 0.0);
        assert!(!plain.corrects_hydrostatics() && diffusion.corrects_hydrostatics());
    }
}
