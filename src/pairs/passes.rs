//! The loops over the cached pairs: kernel gradients with the continuity rates (eq. 4, with the
//! δ-SPH density diffusion when the case asks for it), the continuity rates again from stored
//! gradients, and the momentum equation (eqs. 5-7) with the
//! walls' part (the wall model's `add_forces`). Each particle writes only its own result, so
//! threads need no locks and sums keep their order whatever the thread count.

use crate::sph::diffusion::DiffusionTerm;
use crate::sph::kernel::GradientTable;
use crate::sph::particles::FluidParticles;
use crate::sph::rates::ParticleRates;
use crate::sph::shifting::ShiftSums;
use crate::walls::{FluidSide, WallModel};
use crate::{Real, GRAVITY};

/// Particles per parallel work item: large enough to amortise the scheduling.
pub const BLOCK: usize = 256;

/// Runs `work(i, gradient slots of i, in-range slots of i, rates of i)` for every particle of the
/// block starting at `first`, splitting the pair arrays along the list offsets so that threads
/// write disjoint parts without locks or allocation.
pub fn for_blocks<F>(
    offsets: &[usize],
    first: usize,
    gradients: &mut [Real],
    in_range: &mut [u32],
    rates: &mut [ParticleRates],
    work: &F,
) where
    F: Fn(usize, &mut [Real], &mut [u32], &mut ParticleRates) + Sync,
{
    let count = rates.len();
    if count <= BLOCK {
        let base = offsets[first];
        for (k, rate) in rates.iter_mut().enumerate() {
            let i = first + k;
            let slots = offsets[i] - base..offsets[i + 1] - base;
            work(i, &mut gradients[slots.clone()], &mut in_range[slots], rate);
        }
        return;
    }
    let middle = count / 2;
    let split = offsets[first + middle] - offsets[first];
    let (rates_low, rates_high) = rates.split_at_mut(middle);
    let (low, high) = gradients.split_at_mut(split);
    let (in_range_low, in_range_high) = in_range.split_at_mut(split);
    rayon::join(
        || for_blocks(offsets, first, low, in_range_low, rates_low, work),
        || {
            for_blocks(
                offsets,
                first + middle,
                high,
                in_range_high,
                rates_high,
                work,
            )
        },
    );
}

/// Packs the neighbours of particle i within 2h, with (dW/dr)/r of each, at the front of its
/// slots, and returns its continuity rate (eq. 4) with the current velocities, plus the
/// density diffusion `diffusion` (δ-SPH; `NoDiffusion` adds nothing), and their number.
#[inline]
pub fn pair_geometry<D: DiffusionTerm>(
    i: usize,
    kernel: &GradientTable,
    fluid: &FluidParticles,
    neighbors: &[u32],
    gradients: &mut [Real],
    in_range: &mut [u32],
    diffusion: &D,
) -> (Real, usize) {
    let c = fluid.columns();
    let (xi, yi) = (c.x[i], c.y[i]);
    let (vxi, vyi) = (c.vx[i], c.vy[i]);
    let density_i = diffusion.particle_density(c.density, i);
    let mut density_rate = 0.0;
    let mut diffusion_sum = 0.0;
    let mut count = 0;
    for &j in neighbors {
        let index = j as usize;
        let dx = xi - c.x[index];
        let dy = yi - c.y[index];
        // No range test: the kernel derivative is zero beyond 2h, so the skin's pairs add exact
        // zeros here, and the branch-free packing below drops them (the test is unpredictable).
        let grad = kernel.at(dx * dx + dy * dy);
        let v_dot_r = (vxi - c.vx[index]) * dx + (vyi - c.vy[index]) * dy;
        density_rate += c.mass[index] * v_dot_r * grad;
        diffusion_sum += diffusion.pair(c.density, density_i, index, dy, grad);
        gradients[count] = grad;
        in_range[count] = j;
        count += (grad != 0.0) as usize;
    }
    diffusion.add(diffusion_sum, &mut density_rate);
    (density_rate, count)
}

/// Continuity rate of particle i (eq. 4) with the current velocities and its pairs' stored
/// kernel gradients (positions unchanged since they were computed), plus the density
/// diffusion `diffusion` (δ-SPH; `NoDiffusion` adds nothing).
#[inline]
pub fn cached_density_rate<D: DiffusionTerm>(
    i: usize,
    fluid: &FluidParticles,
    neighbors: &[u32],
    gradients: &[Real],
    diffusion: &D,
) -> Real {
    let c = fluid.columns();
    let (xi, yi) = (c.x[i], c.y[i]);
    let (vxi, vyi) = (c.vx[i], c.vy[i]);
    let density_i = diffusion.particle_density(c.density, i);
    let mut density_rate = 0.0;
    let mut diffusion_sum = 0.0;
    for (&grad, &j) in gradients.iter().zip(neighbors) {
        let j = j as usize;
        let dy = yi - c.y[j];
        let v_dot_r = (vxi - c.vx[j]) * (xi - c.x[j]) + (vyi - c.vy[j]) * dy;
        density_rate += c.mass[j] * v_dot_r * grad;
        diffusion_sum += diffusion.pair(c.density, density_i, j, dy, grad);
    }
    diffusion.add(diffusion_sum, &mut density_rate);
    density_rate
}

/// The particle-shift sums of particle i (∇C, ∇·r, ∇ρ; `sph::shifting`) over its in-range
/// fluid pairs `neighbors` with their stored kernel `gradients` (positions unchanged since),
/// each neighbour j of volume m_j/ρ_j.
#[inline]
pub fn fluid_shift_sums(
    i: usize,
    fluid: &FluidParticles,
    neighbors: &[u32],
    gradients: &[Real],
) -> ShiftSums {
    let (xi, yi, density_i) = (fluid.x[i], fluid.y[i], fluid.density[i]);
    let mut sums = ShiftSums::default();
    for (&grad, &j) in gradients.iter().zip(neighbors) {
        let j = j as usize;
        let density_j = fluid.density[j];
        sums.add(
            fluid.mass[j] / density_j,
            density_j - density_i,
            xi - fluid.x[j],
            yi - fluid.y[j],
            grad,
        );
    }
    sums
}

/// Accelerations of fluid particle i: momentum with artificial viscosity and gravity
/// (eqs. 5-7) over its in-range fluid pairs `fluid_neighbors` with their stored kernel
/// `gradients`, then the walls' part (the repulsion of eqs. 9-11 with its reaction for the
/// loads of eq. 12, for the paper's walls).
#[inline]
pub fn particle_forces<W: WallModel>(
    i: usize,
    fluid: &FluidSide<'_>,
    fluid_neighbors: &[u32],
    gradients: &[Real],
    walls: &W,
    out: &mut ParticleRates,
) {
    let FluidSide {
        particles: f,
        velocities: [vx, vy],
        pressure_term,
        physics,
    } = *fluid;
    // Every array cut to the particle count: one bounds check per neighbour (`Columns`).
    let c = f.columns();
    let n = f.len();
    let (vx, vy, pressure_term) = (&vx[..n], &vy[..n], &pressure_term[..n]);
    let (xi, yi) = (c.x[i], c.y[i]);
    let (vxi, vyi) = (vx[i], vy[i]);
    let rho_i = c.density[i];
    let pressure_term_i = pressure_term[i];
    let (mut ax, mut ay) = (0.0, -GRAVITY);
    for (&grad, &j) in gradients.iter().zip(fluid_neighbors) {
        let j = j as usize;
        let dx = xi - c.x[j];
        let dy = yi - c.y[j];
        let r2 = dx * dx + dy * dy;
        let v_dot_r = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy;
        let pi_ij = physics
            .viscosity
            .pi(v_dot_r, r2, 0.5 * (rho_i + c.density[j]));
        let coefficient = c.mass[j] * (pressure_term_i + pressure_term[j] + pi_ij) * grad;
        ax -= coefficient * dx;
        ay -= coefficient * dy;
    }
    out.ax = ax;
    out.ay = ay;
    walls.add_forces(i, fluid, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::diffusion::{fill_volumes, DensityDiffusion, NoDiffusion, WithVolumes};
    use crate::sph::eos::Tait;
    use crate::sph::kernel::{Kernel, KernelShape};
    use crate::sph::shifting::{ParticleShifting, Shift};

    const SPACING: Real = 0.005;
    const SOUND_SPEED: Real = 25.0;
    const REFERENCE_DENSITY: Real = 1000.0;

    /// A lattice of `columns` × `rows` particles of spacing dp at rest, the top row at y = 0,
    /// jittered by up to `jitter`·dp (a fixed pseudo-random sequence), with density ρ0 and mass
    /// ρ0 dp².
    fn lattice(columns: usize, rows: usize, jitter: Real) -> FluidParticles {
        let mut fluid = FluidParticles::default();
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut random = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as Real / (1u64 << 53) as Real - 0.5
        };
        for row in 0..rows {
            for column in 0..columns {
                let x = column as Real * SPACING + jitter * SPACING * random();
                let y = -(row as Real) * SPACING + jitter * SPACING * random();
                fluid.push(
                    [x, y],
                    REFERENCE_DENSITY,
                    0.0,
                    REFERENCE_DENSITY * SPACING * SPACING,
                );
            }
        }
        fluid
    }

    /// The continuity rates of every particle, all others as neighbours (the kernel is zero
    /// beyond 2h), by the geometry pass's loop; checks that the stored-gradient loop agrees.
    fn rates<D: DiffusionTerm>(
        fluid: &FluidParticles,
        kernel: &GradientTable,
        diffusion: &D,
    ) -> Vec<Real> {
        let n = fluid.len();
        (0..n)
            .map(|i| {
                let neighbors: Vec<u32> = (0..n as u32).filter(|&j| j as usize != i).collect();
                let mut gradients = vec![0.0; n - 1];
                let mut in_range = vec![0; n - 1];
                let (rate, count) = pair_geometry(
                    i,
                    kernel,
                    fluid,
                    &neighbors,
                    &mut gradients,
                    &mut in_range,
                    diffusion,
                );
                let cached = cached_density_rate(
                    i,
                    fluid,
                    &in_range[..count],
                    &gradients[..count],
                    diffusion,
                );
                // The same terms, summed without the skin's zeros: rounding only.
                assert!((cached - rate).abs() <= 1e-12 * rate.abs().max(1e-300));
                rate
            })
            .collect()
    }

    /// `rates` with the δ-SPH term `term` as the pair passes add it, with the volumes m/ρ.
    fn rates_with(
        fluid: &FluidParticles,
        kernel: &GradientTable,
        term: &DensityDiffusion,
    ) -> Vec<Real> {
        let mut volumes = Vec::new();
        fill_volumes(fluid, &mut volumes);
        rates(
            fluid,
            kernel,
            &WithVolumes {
                term,
                volumes: &volumes,
            },
        )
    }

    fn diffusion(corrected: bool, kernel: &Kernel) -> DensityDiffusion {
        DensityDiffusion::new(
            0.1,
            kernel.smoothing_length(),
            SOUND_SPEED,
            REFERENCE_DENSITY,
            corrected,
        )
    }

    fn kernel(shape: KernelShape) -> Kernel {
        Kernel::new(shape, shape.default_smoothing_ratio() * SPACING)
    }

    #[test]
    fn the_diffusion_only_moves_density_between_particles() {
        // Any particles, any densities: Σ_a V_a D_a = 0 because each pair's term is
        // antisymmetric (also with the hydrostatic correction, whose ρ^H_ab is odd in z_ab).
        let mut fluid = lattice(12, 8, 0.6);
        for (k, rho) in fluid.density.iter_mut().enumerate() {
            *rho = REFERENCE_DENSITY * (1.0 + 0.01 * ((k * 7919 % 101) as Real / 100.0 - 0.5));
        }
        for shape in [KernelShape::CubicSpline, KernelShape::WendlandC2] {
            let kernel = kernel(shape);
            let table = GradientTable::new(&kernel);
            for corrected in [false, true] {
                let rates = rates_with(&fluid, &table, &diffusion(corrected, &kernel));
                let volume = |a: usize| fluid.mass[a] / fluid.density[a];
                let total: Real = (0..fluid.len()).map(|a| volume(a) * rates[a]).sum();
                let scale: Real = (0..fluid.len()).map(|a| (volume(a) * rates[a]).abs()).sum();
                eprintln!(
                    "{shape:?}, corrected {corrected}: Σ V D = {total:e} of Σ |V D| = {scale:e}"
                );
                // 96 particles of about 20 pairs each: the rounding of ~2000 products of
                // relative error 1e-16 cannot exceed 1e-12 of their absolute sum.
                assert!(
                    scale > 0.0 && total.abs() < 1e-12 * scale,
                    "{total} of {scale}"
                );
            }
        }
    }

    #[test]
    fn a_uniform_density_and_a_hydrostatic_one_with_the_correction_do_not_diffuse() {
        let mut fluid = lattice(16, 7, 0.3);
        let kernel = kernel(KernelShape::CubicSpline);
        let table = GradientTable::new(&kernel);
        // Uniform density, no correction: every pair term is (ρ_a − ρ_b)·… = 0 exactly.
        let uniform = rates_with(&fluid, &table, &diffusion(false, &kernel));
        assert!(uniform.iter().all(|&d| d == 0.0), "{uniform:?}");
        // Hydrostatic densities, the inverse of eq. (8) of ρ0 g (depth below y = dp/2, above
        // every jittered particle of the top row).
        let eos = Tait::new(REFERENCE_DENSITY, SOUND_SPEED);
        for k in 0..fluid.len() {
            let depth = 0.5 * SPACING - fluid.y[k];
            fluid.density[k] = eos.density(REFERENCE_DENSITY * crate::GRAVITY * depth);
        }
        let plain = rates_with(&fluid, &table, &diffusion(false, &kernel));
        let corrected = rates_with(&fluid, &table, &diffusion(true, &kernel));
        let largest = |d: &[Real]| d.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
        let (plain_max, corrected_max) = (largest(&plain), largest(&corrected));
        eprintln!("hydrostatic column: largest |D| {plain_max:e} without the correction, {corrected_max:e} with it");
        // Left is the Tait curvature the pairwise ρ^H_ab does not see: relative
        // (1 − 1/γ)·γ g d/c_s² = 2.8e-3 at the bottom (d = 3 cm); 1e-2 leaves a factor 3.5.
        assert!(plain_max > 0.0 && corrected_max < 1e-2 * plain_max);
        // Without the correction the column's profile diffuses: the top row (kernel cut by
        // the surface, denser neighbours below only) gains density.
        let top_row: Vec<usize> = (2..14).collect();
        assert!(top_row.iter().all(|&k| plain[k] > 0.0), "{plain:?}");
    }

    #[test]
    fn a_density_bump_is_lowered_by_what_its_neighbours_gain() {
        for shape in [KernelShape::CubicSpline, KernelShape::WendlandC2] {
            let mut fluid = lattice(11, 11, 0.0);
            let kernel = kernel(shape);
            let table = GradientTable::new(&kernel);
            let bump = 5 * 11 + 5;
            let excess = 1.0;
            fluid.density[bump] += excess;
            // Without gravity's correction the bump's own rate is 2 δ h c_s Δρ Σ_b (dW/dr)/r V_b,
            // from the kernel itself (not the table).
            let term = diffusion(false, &kernel);
            let rates = rates_with(&fluid, &table, &term);
            let expected: Real = 2.0
                * term.delta
                * kernel.smoothing_length()
                * SOUND_SPEED
                * excess
                * (0..fluid.len())
                    .filter(|&b| b != bump)
                    .map(|b| {
                        let r = (fluid.x[b] - fluid.x[bump]).hypot(fluid.y[b] - fluid.y[bump]);
                        kernel.derivative_over_distance(r) * fluid.mass[b] / fluid.density[b]
                    })
                    .sum::<Real>();
            eprintln!("{shape:?}: bump rate {:e} vs {expected:e}", rates[bump]);
            assert!(rates[bump] < 0.0, "the bump grows: {}", rates[bump]);
            // The table is within 1e-6 of the kernel's largest value from r = h/2 on (the
            // lattice's nearest neighbour is at dp ≥ h/2); over ~20 pairs 1e-4 bounds it.
            assert!((rates[bump] / expected - 1.0).abs() < 1e-4);
            // Every neighbour within 2h gains, and nobody else changes.
            for b in (0..fluid.len()).filter(|&b| b != bump) {
                let r = (fluid.x[b] - fluid.x[bump]).hypot(fluid.y[b] - fluid.y[bump]);
                if r < kernel.support_radius() {
                    assert!(rates[b] > 0.0, "neighbour {b} at r = {r}: {}", rates[b]);
                } else {
                    assert_eq!(rates[b], 0.0);
                }
            }
        }
    }

    /// The shift of particle `i` with all other particles of `fluid` as neighbours (the table's
    /// gradient is zero beyond 2h), as the shift pass computes it without walls.
    fn shift_of(
        i: usize,
        fluid: &FluidParticles,
        table: &GradientTable,
        shifting: &ParticleShifting,
    ) -> Shift {
        let neighbors: Vec<u32> = (0..fluid.len() as u32)
            .filter(|&j| j as usize != i)
            .collect();
        let gradients: Vec<Real> = neighbors
            .iter()
            .map(|&j| {
                let j = j as usize;
                let (dx, dy) = (fluid.x[i] - fluid.x[j], fluid.y[i] - fluid.y[j]);
                table.at(dx * dx + dy * dy)
            })
            .collect();
        shifting.shift(&fluid_shift_sums(i, fluid, &neighbors, &gradients))
    }

    #[test]
    fn the_shift_vanishes_in_a_uniform_lattice_and_pushes_a_particle_off_a_cluster() {
        let (columns, rows) = (15, 15);
        let mut fluid = lattice(columns, rows, 0.0);
        let kernel = kernel(KernelShape::CubicSpline);
        let table = GradientTable::new(&kernel);
        let coefficient = 0.5;
        let shifting = ParticleShifting::new(
            coefficient,
            kernel.smoothing_length(),
            kernel.support_radius(),
            SPACING,
            |r| kernel.derivative_over_distance(r),
        );
        let index = |column: usize, row: usize| row * columns + column;
        // Interior (three spacings from every edge: 2h = 2.6 dp): the lattice is symmetric
        // about every particle, so ∇C and ∇ρ cancel pair by pair, to rounding (1e-12 dp).
        for row in 3..rows - 3 {
            for column in 3..columns - 3 {
                let shift = shift_of(index(column, row), &fluid, &table, &shifting);
                assert!(shift.dx.hypot(shift.dy) < 1e-12 * SPACING, "{shift:?}");
                assert_eq!(shift.density, 0.0);
            }
        }
        // The top row and the one under it (supports cut by the edge) are not shifted.
        for column in 0..columns {
            for row in [0, 1] {
                let shift = shift_of(index(column, row), &fluid, &table, &shifting);
                assert_eq!(shift, Shift::default(), "row {row}, column {column}");
            }
        }
        // The particle in the middle moved by ε towards its right neighbour: the pair is a
        // cluster, and the shift sends it back, opposite ε. Continuum estimate of the module
        // documentation: 0.81 A ε; the lattice sum's curvature differs from the integral's, so
        // the bound is a factor 2 either way, and below ε (no overshoot at A = 0.5).
        let middle = index(7, 7);
        let epsilon = 0.1 * SPACING;
        fluid.x[middle] += epsilon;
        let shift = shift_of(middle, &fluid, &table, &shifting);
        let estimate = 0.81 * coefficient * epsilon;
        eprintln!("ε = {epsilon:e} m: shift {shift:?}, estimate −{estimate:e}");
        assert!(shift.dx < -0.5 * estimate && shift.dx > -(2.0 * estimate).min(epsilon));
        // Symmetric about the x axis: no y shift beyond rounding.
        assert!(shift.dy.abs() < 1e-12 * SPACING);
        // In a density field linear in y the density correction is δr·∇ρ: a shift along x
        // leaves ρ alone; a displacement along y is corrected by δy·dρ/dy, to the few percent
        // the lattice sum Σ V r_ij ⊗ ∇W differs from −I (the ∇·r = 2 sum is within 2.5%).
        fluid.x[middle] -= epsilon;
        fluid.y[middle] += epsilon;
        let slope = 50.0;
        for k in 0..fluid.len() {
            fluid.density[k] = REFERENCE_DENSITY + slope * fluid.y[k];
        }
        let shift = shift_of(middle, &fluid, &table, &shifting);
        assert!(shift.dy < 0.0);
        let expected = slope * shift.dy;
        eprintln!("δρ {} vs δy dρ/dy {expected}", shift.density);
        assert!((shift.density / expected - 1.0).abs() < 0.05);
    }

    #[test]
    fn without_diffusion_the_loops_are_those_of_eq_4() {
        // NoDiffusion adds nothing: the rates of moving particles are the plain continuity sums.
        let mut fluid = lattice(6, 5, 0.4);
        for k in 0..fluid.len() {
            fluid.vx[k] = 0.01 * (k % 3) as Real;
            fluid.vy[k] = -0.02 * (k % 5) as Real;
            fluid.density[k] += (k % 4) as Real;
        }
        let kernel = kernel(KernelShape::CubicSpline);
        let table = GradientTable::new(&kernel);
        let rates = rates(&fluid, &table, &NoDiffusion);
        for (i, &rate) in rates.iter().enumerate() {
            let expected: Real = (0..fluid.len())
                .filter(|&j| j != i)
                .map(|j| {
                    let (dx, dy) = (fluid.x[i] - fluid.x[j], fluid.y[i] - fluid.y[j]);
                    let v_dot_r =
                        (fluid.vx[i] - fluid.vx[j]) * dx + (fluid.vy[i] - fluid.vy[j]) * dy;
                    fluid.mass[j] * v_dot_r * table.at(dx * dx + dy * dy)
                })
                .sum();
            assert_eq!(rate, expected);
        }
    }
}
