//! How stiff the settled particle lattice is in shear, for each kernel: the shear modulus G of a
//! square lattice of spacing dp under a uniform pressure p, from the Delorme paper's momentum
//! equation (eq. 5) alone.
//!
//! Particles of mass ρ0 dp² on a square lattice, all at pressure p and density ρ0, displaced
//! along x by u(y) = ½ κ y² (a shear that varies with depth, as in a Stokes layer). Eq. (5)
//! gives the particle at the origin a_x = −(2p/ρ0) dp² Σ_j (dW/dr)/r (x_i − x_j). A continuum
//! under a uniform pressure feels no force from a shear that keeps its area (∫∇W = 0 over any
//! displaced uniform distribution), so any a_x is the lattice's; read as an elastic solid's
//! ρ0 a_x = G ∂²u/∂y² = G κ, it is a shear modulus G = ρ0 a_x / κ, proportional to p. A
//! positive G resists the shear like a solid and carries momentum across the layer as a shear
//! wave of speed √(G/ρ0), which no viscosity accounts for (`tests/wall_slip.rs`, the cubic
//! spline's no-slip excess).
//!
//! This is the long-wave limit of the linear stability analysis of a particle lattice that
//! Dehnen & Aly (2012, "Improving convergence in smoothed particle hydrodynamics simulations
//! without pairing instability", MNRAS 425, 1068-1082) carry out over all wave numbers, where
//! they find the Wendland kernels free of the pairing instability at any neighbour number.
//!
//! `cargo run --release --example lattice_shear`

use slosh::sph::kernel::{Kernel, KernelShape};
use slosh::{Real, GRAVITY};

/// G/p of the square lattice of spacing `dp` for `kernel`, at curvature `curvature` (1/m), for
/// a shear along the unit vector (cos φ, sin φ) that varies across it, φ = `angle` (0: the
/// rows slide along x; π/4: along the lattice's diagonal). A square lattice has two shear
/// moduli, one for each of these (c44 and (c11 − c12)/2 of a cubic crystal).
fn shear_modulus_over_pressure(kernel: &Kernel, dp: Real, curvature: Real, angle: Real) -> Real {
    let (along, across) = ([angle.cos(), angle.sin()], [-angle.sin(), angle.cos()]);
    let reach = (kernel.support_radius() / dp).ceil() as i64 + 2;
    let mut sum = 0.0;
    for jx in -reach..=reach {
        for jy in -reach..=reach {
            if jx == 0 && jy == 0 {
                continue;
            }
            let (x0, y0) = (jx as Real * dp, jy as Real * dp);
            // Displaced by ½ κ s² along `along`, s the distance across the shear.
            let s = x0 * across[0] + y0 * across[1];
            let shift = 0.5 * curvature * s * s;
            let (x, y) = (x0 + shift * along[0], y0 + shift * along[1]);
            // x_i − x_j with particle i at the origin (not displaced).
            let (dx, dy) = (-x, -y);
            let r = (dx * dx + dy * dy).sqrt();
            let factor = kernel.derivative_over_distance(r);
            sum += factor * (dx * along[0] + dy * along[1]);
        }
    }
    // a = −(2p/ρ0) dp² Σ along the shear, G = ρ0 a / κ.
    -2.0 * dp * dp * sum / curvature
}

fn main() {
    let dp = 0.005;
    // The sliding layer of tests/wall_slip.rs: 15 cm deep, so p = ρ0 g d/2 at mid-depth.
    let mid_depth_pressure_head = GRAVITY * 0.15 / 2.0;
    println!("kernel, h/dp: G/p at κ dp = 1e-3, 1e-4 (linear if equal); shear-wave speed at mid-depth of a 15 cm layer");
    let ratios = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 2.0, 2.2, 2.5];
    let shapes = [KernelShape::CubicSpline, KernelShape::WendlandC2];
    for (shape, ratio) in shapes
        .into_iter()
        .flat_map(|shape| ratios.map(|ratio| (shape, ratio)))
    {
        let kernel = Kernel::new(shape, ratio * dp);
        let coarse = shear_modulus_over_pressure(&kernel, dp, 1e-3 / dp, 0.0);
        let fine = shear_modulus_over_pressure(&kernel, dp, 1e-4 / dp, 0.0);
        let diagonal =
            shear_modulus_over_pressure(&kernel, dp, 1e-4 / dp, std::f64::consts::FRAC_PI_4);
        let speed = if fine > 0.0 {
            format!("{:.3} m/s", (fine * mid_depth_pressure_head).sqrt())
        } else {
            "none (G ≤ 0)".into()
        };
        println!(
            "{}, {ratio}: G/p = {coarse:.5}, {fine:.5}; {speed}; diagonal G/p = {diagonal:.5}",
            shape.name()
        );
    }
}
