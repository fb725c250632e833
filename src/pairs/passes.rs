//! The loops over the cached pairs. Each fluid pair is listed once, in the slots of its lower
//! index i (`Queries::HigherIndices`), and its terms are computed once, in i's slots: the
//! kernel gradient (packed with the pairs within 2h), the continuity pair terms of eq. (4)
//! with the δ-SPH density diffusion when the case asks for it, and the momentum pair terms of
//! eqs. (5)-(7). Each particle then gathers its sums from its own slots and from the slots of
//! its lower neighbours that hold it (`Incoming`), and adds the walls' part (the wall model's
//! `add_density_rate`, `add_forces`). Every pair term is symmetric or antisymmetric in its two
//! particles, so one evaluation serves both (Monaghan 1992, "Smoothed particle hydrodynamics",
//! Annu. Rev. Astron. Astrophys. 30, §3: the symmetric forms conserve momentum pair by pair).
//! Each pass writes only its own particles' slots or results, so threads need no locks, and
//! the sums keep their order whatever the thread count.

use crate::sph::diffusion::DiffusionTerm;
use crate::sph::kernel::GradientTable;
use crate::sph::neighbors::Transpose;
use crate::sph::particles::{Columns, FluidParticles};
use crate::sph::rates::ParticleRates;
use crate::sph::shifting::ShiftSums;
use crate::walls::{FluidSide, WallModel};
use crate::{Real, GRAVITY};

use crate::sph::PAIR_BLOCK;

/// Per-slot arrays that a pass writes, split along the particles' slot ranges so that threads
/// write disjoint parts: a mutable slice, or a pair of them.
pub trait Slots: Send + Sized {
    /// The first `at` slots and the rest.
    fn split_slots(self, at: usize) -> (Self, Self);
}

impl<T: Send> Slots for &mut [T] {
    fn split_slots(self, at: usize) -> (Self, Self) {
        self.split_at_mut(at)
    }
}

impl<A: Slots, B: Slots> Slots for (A, B) {
    fn split_slots(self, at: usize) -> (Self, Self) {
        let (a_low, a_high) = self.0.split_slots(at);
        let (b_low, b_high) = self.1.split_slots(at);
        ((a_low, b_low), (a_high, b_high))
    }
}

/// Runs `work(i, slots of i, per-particle value of i)` for every particle of the block starting
/// at `first` (`particles` holds one value per particle of the block, `slots` their slots as
/// `offsets` places them), splitting both in halves down to `PAIR_BLOCK` particles, in parallel,
/// without locks or allocation.
pub fn for_blocks<S, P, F>(offsets: &[usize], first: usize, slots: S, particles: &mut [P], work: &F)
where
    S: Slots,
    P: Send,
    F: Fn(usize, S, &mut P) + Sync,
{
    let count = particles.len();
    if count <= PAIR_BLOCK {
        let mut rest = slots;
        for (k, particle) in particles.iter_mut().enumerate() {
            let i = first + k;
            let (own, after) = rest.split_slots(offsets[i + 1] - offsets[i]);
            work(i, own, particle);
            rest = after;
        }
        return;
    }
    let middle = count / 2;
    let split = offsets[first + middle] - offsets[first];
    let (particles_low, particles_high) = particles.split_at_mut(middle);
    let (low, high) = slots.split_slots(split);
    rayon::join(
        || for_blocks(offsets, first, low, particles_low, work),
        || for_blocks(offsets, first + middle, high, particles_high, work),
    );
}

/// For every particle, where its pairs with lower neighbours are: the slots (in the lower
/// neighbour's part of the pair arrays) and the neighbours, in increasing neighbour order.
/// The transpose of the packed pairs within 2h, rebuilt after every geometry pass.
#[derive(Debug, Clone, Default)]
pub struct Incoming(Transpose);

impl Incoming {
    /// Rebuilds it for `offsets.len() − 1` particles whose packed in-range higher neighbours are
    /// `packed[offsets[i]..offsets[i] + counts[i]]`.
    pub fn build(
        &mut self,
        offsets: &[usize],
        counts: impl Iterator<Item = usize> + Clone,
        packed: &[u32],
    ) {
        let rows = counts
            .enumerate()
            .map(|(i, count)| (offsets[i], &packed[offsets[i]..offsets[i] + count]));
        self.0.build(offsets.len().saturating_sub(1), rows);
    }

    /// The slots and lower neighbours of particle j's pairs held by those neighbours.
    #[inline]
    pub fn of(&self, j: usize) -> (&[u32], &[u32]) {
        self.0.of(j)
    }
}

/// The continuity pair (i, j) at x_i − x_j = (dx, dy) with (dW/dr)/r = `grad`: its part of
/// i's rate, m_j (v_i − v_j)·r_ij (dW/dr)/r (eq. 4) plus the density diffusion's
/// (ρ_i − ρ_j + ρ^H_ij) (dW/dr)/r weighted by j, and its part of j's rate, the same velocity
/// term with m_i and the opposite diffusion term weighted by i.
#[inline(always)]
fn continuity_pair<D: DiffusionTerm>(
    fluid: &Columns<'_>,
    particle_i: &ContinuityPoint,
    j: usize,
    (dx, dy): (Real, Real),
    grad: Real,
    diffusion: &D,
) -> (Real, Real) {
    let v_dot_r = (particle_i.vx - fluid.vx[j]) * dx + (particle_i.vy - fluid.vy[j]) * dy;
    let velocity_term = v_dot_r * grad;
    let term = diffusion.pair(fluid.density, particle_i.density, j, dy, grad);
    (
        diffusion.combine(fluid.mass[j] * velocity_term, term, diffusion.weight(j)),
        diffusion.combine(particle_i.mass * velocity_term, -term, particle_i.weight),
    )
}

/// What the continuity pairs need of their lower particle i.
#[derive(Debug, Clone, Copy)]
struct ContinuityPoint {
    vx: Real,
    vy: Real,
    /// ρ_i as the diffusion takes it.
    density: Real,
    mass: Real,
    /// The diffusion's weight of i.
    weight: Real,
}

impl ContinuityPoint {
    #[inline(always)]
    fn new<D: DiffusionTerm>(fluid: &Columns<'_>, i: usize, diffusion: &D) -> Self {
        Self {
            vx: fluid.vx[i],
            vy: fluid.vy[i],
            density: diffusion.particle_density(fluid.density, i),
            mass: fluid.mass[i],
            weight: diffusion.weight(i),
        }
    }
}

/// The three per-slot arrays of the geometry pass: ((kernel gradients, packed neighbours),
/// the continuity pair terms of the higher particles).
pub type PairSlots<'a> = ((&'a mut [Real], &'a mut [u32]), &'a mut [Real]);

/// Particle i's higher neighbours within 2h packed at the front of its slots with their
/// (dW/dr)/r and their parts of the continuity pairs (`continuity_pair`) at the current
/// positions and velocities; returns i's part (the sum over these pairs) and how many there are.
#[inline]
pub fn pair_geometry<D: DiffusionTerm>(
    i: usize,
    kernel: &GradientTable,
    fluid: &FluidParticles,
    neighbors: &[u32],
    ((gradients, packed), for_higher): PairSlots<'_>,
    diffusion: &D,
) -> (Real, usize) {
    let c = fluid.columns();
    let (xi, yi) = (c.x[i], c.y[i]);
    let particle_i = ContinuityPoint::new(&c, i, diffusion);
    let mut own = 0.0;
    let mut count = 0;
    for &j in neighbors {
        let index = j as usize;
        let dx = xi - c.x[index];
        let dy = yi - c.y[index];
        // No range test: the kernel derivative is zero beyond 2h, so the skin's pairs give
        // exact zeros, and the branch-free packing below drops them (the test is unpredictable).
        let grad = kernel.at(dx * dx + dy * dy);
        let (for_i, for_j) = continuity_pair(&c, &particle_i, index, (dx, dy), grad, diffusion);
        own += for_i;
        gradients[count] = grad;
        packed[count] = j;
        for_higher[count] = for_j;
        count += (grad != 0.0) as usize;
    }
    (own, count)
}

/// The continuity pairs (`continuity_pair`) of particle i's packed pairs `packed` with their
/// stored kernel gradients (positions unchanged since) at the current velocities and
/// densities: the higher particles' parts into `for_higher`, i's part returned.
#[inline]
pub fn continuity_pairs<D: DiffusionTerm>(
    i: usize,
    fluid: &FluidParticles,
    (packed, gradients): (&[u32], &[Real]),
    for_higher: &mut [Real],
    diffusion: &D,
) -> Real {
    let c = fluid.columns();
    let (xi, yi) = (c.x[i], c.y[i]);
    let particle_i = ContinuityPoint::new(&c, i, diffusion);
    let mut own = 0.0;
    for ((&grad, &j), out) in gradients.iter().zip(packed).zip(for_higher) {
        let j = j as usize;
        let (for_i, for_j) = continuity_pair(
            &c,
            &particle_i,
            j,
            (xi - c.x[j], yi - c.y[j]),
            grad,
            diffusion,
        );
        own += for_i;
        *out = for_j;
    }
    own
}

/// `own` plus the parts that particle's lower neighbours left for it: `terms` at its
/// incoming `slots`.
#[inline]
pub fn gathered(own: Real, slots: &[u32], terms: &[Real]) -> Real {
    slots
        .iter()
        .fold(own, |sum, &slot| sum + terms[slot as usize])
}

/// The particle-shift sums of particle i (∇C, ∇·r, ∇ρ; `sph::shifting`) over its fluid pairs
/// within 2h: its own packed pairs `packed` with their stored `gradients`, and those its
/// lower neighbours hold (`incoming`, their gradients at those slots of `all_gradients`), each
/// neighbour j of volume m_j/ρ_j.
#[inline]
pub fn fluid_shift_sums(
    i: usize,
    fluid: &FluidParticles,
    (packed, gradients): (&[u32], &[Real]),
    (incoming_slots, incoming_partners): (&[u32], &[u32]),
    all_gradients: &[Real],
) -> ShiftSums {
    let (xi, yi, density_i) = (fluid.x[i], fluid.y[i], fluid.density[i]);
    let mut sums = ShiftSums::default();
    let mut add = |j: usize, grad: Real| {
        let density_j = fluid.density[j];
        sums.add(
            fluid.mass[j] / density_j,
            density_j - density_i,
            xi - fluid.x[j],
            yi - fluid.y[j],
            grad,
        );
    };
    for (&grad, &j) in gradients.iter().zip(packed) {
        add(j as usize, grad);
    }
    for (&slot, &k) in incoming_slots.iter().zip(incoming_partners) {
        add(k as usize, all_gradients[slot as usize]);
    }
    sums
}

/// The momentum pairs (eqs. 5-7) of particle i's packed pairs `packed` with their stored
/// kernel `gradients`: with c_ij = (P_i/ρ_i² + P_j/ρ_j² + Π_ij) (dW/dr)/r, the pair
/// accelerates i by −m_j c_ij (x_i − x_j) and j by +m_i c_ij (x_i − x_j). The higher
/// particles' parts go into `for_higher` (x, y), i's (with gravity) is returned.
#[inline]
pub fn momentum_pairs(
    i: usize,
    fluid: &FluidSide<'_>,
    (packed, gradients): (&[u32], &[Real]),
    (for_higher_x, for_higher_y): (&mut [Real], &mut [Real]),
) -> (Real, Real) {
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
    let (rho_i, m_i) = (c.density[i], c.mass[i]);
    let pressure_term_i = pressure_term[i];
    let (mut ax, mut ay) = (0.0, -GRAVITY);
    for (((&grad, &j), out_x), out_y) in gradients
        .iter()
        .zip(packed)
        .zip(for_higher_x)
        .zip(for_higher_y)
    {
        let j = j as usize;
        let dx = xi - c.x[j];
        let dy = yi - c.y[j];
        let r2 = dx * dx + dy * dy;
        let v_dot_r = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy;
        let pi_ij = physics
            .viscosity
            .pi(v_dot_r, r2, 0.5 * (rho_i + c.density[j]));
        let coefficient = (pressure_term_i + pressure_term[j] + pi_ij) * grad;
        let (cx, cy) = (coefficient * dx, coefficient * dy);
        ax -= c.mass[j] * cx;
        ay -= c.mass[j] * cy;
        *out_x = m_i * cx;
        *out_y = m_i * cy;
    }
    (ax, ay)
}

/// Accelerations of fluid particle i: its own pairs' part `own` (`momentum_pairs`, with
/// gravity) and what its lower neighbours left for it (`for_higher` at its incoming `slots`),
/// then the walls' part (the repulsion of eqs. 9-11 with its reaction for the loads of eq. 12,
/// for the paper's walls).
#[inline]
pub fn particle_forces<W: WallModel>(
    i: usize,
    fluid: &FluidSide<'_>,
    own: (Real, Real),
    slots: &[u32],
    (for_higher_x, for_higher_y): (&[Real], &[Real]),
    walls: &W,
    out: &mut ParticleRates,
) {
    let (mut ax, mut ay) = own;
    for &slot in slots {
        let slot = slot as usize;
        ax += for_higher_x[slot];
        ay += for_higher_y[slot];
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
    use crate::sph::rates::FluidPhysics;
    use crate::sph::shifting::{ParticleShifting, Shift};
    use crate::sph::viscosity::ArtificialViscosity;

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

    /// Every pair of `n` particles listed once, in the list of its lower index: the offsets
    /// and the higher indices.
    fn all_pairs(n: usize) -> (Vec<usize>, Vec<u32>) {
        let mut offsets = vec![0];
        let mut higher = Vec::new();
        for i in 0..n {
            higher.extend((i + 1..n).map(|j| j as u32));
            offsets.push(higher.len());
        }
        (offsets, higher)
    }

    /// The continuity rates of every particle, every pair listed (the kernel is zero beyond
    /// 2h), by the geometry pass and the gather; checks that the stored-gradient loop gives the
    /// same pair parts.
    fn rates<D: DiffusionTerm>(
        fluid: &FluidParticles,
        kernel: &GradientTable,
        diffusion: &D,
    ) -> Vec<Real> {
        let n = fluid.len();
        let (offsets, higher) = all_pairs(n);
        let slots = higher.len();
        let (mut gradients, mut packed, mut for_higher) =
            (vec![0.0; slots], vec![0; slots], vec![0.0; slots]);
        let mut own = vec![(0.0, 0); n];
        for_blocks(
            &offsets,
            0,
            ((&mut gradients[..], &mut packed[..]), &mut for_higher[..]),
            &mut own,
            &|i, slots, own| {
                *own = pair_geometry(
                    i,
                    kernel,
                    fluid,
                    &higher[offsets[i]..offsets[i + 1]],
                    slots,
                    diffusion,
                );
            },
        );
        let mut incoming = Incoming::default();
        incoming.build(&offsets, own.iter().map(|o| o.1), &packed);
        (0..n)
            .map(|i| {
                let (rate, count) = own[i];
                let range = offsets[i]..offsets[i] + count;
                let mut again = vec![0.0; count];
                let cached = continuity_pairs(
                    i,
                    fluid,
                    (&packed[range.clone()], &gradients[range.clone()]),
                    &mut again,
                    diffusion,
                );
                // The same pair terms, summed without the skin's zeros: rounding only.
                assert!((cached - rate).abs() <= 1e-12 * rate.abs().max(1e-300));
                assert_eq!(again, for_higher[range]);
                gathered(rate, incoming.of(i).0, &for_higher)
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
        // Every neighbour as i's own (none incoming): the sums treat both alike.
        shifting.shift(&fluid_shift_sums(
            i,
            fluid,
            (&neighbors, &gradients),
            (&[], &[]),
            &[],
        ))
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
            let terms: Vec<Real> = (0..fluid.len())
                .filter(|&j| j != i)
                .map(|j| {
                    let (dx, dy) = (fluid.x[i] - fluid.x[j], fluid.y[i] - fluid.y[j]);
                    let v_dot_r =
                        (fluid.vx[i] - fluid.vx[j]) * dx + (fluid.vy[i] - fluid.vy[j]) * dy;
                    fluid.mass[j] * v_dot_r * table.at(dx * dx + dy * dy)
                })
                .collect();
            let expected: Real = terms.iter().sum();
            let scale: Real = terms.iter().map(|t| t.abs()).sum();
            // The same ~20 products per particle summed in another order (each pair's from the
            // lower particle's slots): rounding of 1e-16 each, well inside 1e-13 of their sum.
            assert!(
                (rate - expected).abs() <= 1e-13 * scale,
                "{i}: {rate} vs {expected}"
            );
        }
    }

    #[test]
    fn the_momentum_pairs_are_eq_5_and_conserve_momentum() {
        // Moving, compressed, jittered particles: each pair computed once must give every
        // particle the acceleration of eq. (5) summed over all its neighbours, and Σ m_i a_i
        // must be the weight alone (the pair forces cancel: Newton's third law, pair by pair).
        let mut fluid = lattice(9, 7, 0.4);
        let eos = Tait::new(REFERENCE_DENSITY, SOUND_SPEED);
        for k in 0..fluid.len() {
            fluid.vx[k] = 0.05 * ((k * 37 % 11) as Real - 5.0);
            fluid.vy[k] = -0.03 * ((k * 17 % 7) as Real - 3.0);
            fluid.density[k] += 2.0 * ((k * 13 % 5) as Real - 2.0);
            fluid.pressure[k] = eos.pressure(fluid.density[k]);
        }
        let kernel = kernel(KernelShape::WendlandC2);
        let physics = FluidPhysics::new(
            kernel,
            eos,
            ArtificialViscosity {
                alpha: 0.02,
                sound_speed: SOUND_SPEED,
                smoothing_length: kernel.smoothing_length(),
            },
        );
        let n = fluid.len();
        let pressure_term: Vec<Real> = (0..n)
            .map(|k| fluid.pressure[k] / fluid.density[k].powi(2))
            .collect();
        let side = FluidSide {
            particles: &fluid,
            velocities: [&fluid.vx, &fluid.vy],
            pressure_term: &pressure_term,
            physics: &physics,
        };
        let (offsets, higher) = all_pairs(n);
        let slots = higher.len();
        let (mut gradients, mut packed) = (vec![0.0; slots], vec![0; slots]);
        let mut counts = vec![0; n];
        for i in 0..n {
            let range = offsets[i]..offsets[i + 1];
            let mut unused = vec![0.0; range.len()];
            (_, counts[i]) = pair_geometry(
                i,
                &physics.gradients,
                &fluid,
                &higher[range.clone()],
                (
                    (&mut gradients[range.clone()], &mut packed[range]),
                    &mut unused,
                ),
                &NoDiffusion,
            );
        }
        let mut incoming = Incoming::default();
        incoming.build(&offsets, counts.iter().copied(), &packed);
        let (mut for_x, mut for_y) = (vec![0.0; slots], vec![0.0; slots]);
        let own: Vec<(Real, Real)> = (0..n)
            .map(|i| {
                let range = offsets[i]..offsets[i] + counts[i];
                momentum_pairs(
                    i,
                    &side,
                    (&packed[range.clone()], &gradients[range.clone()]),
                    (&mut for_x[range.clone()], &mut for_y[range]),
                )
            })
            .collect();
        let (mut total_x, mut total_y, mut scale) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let slots = incoming.of(i).0;
            let ax = gathered(own[i].0, slots, &for_x);
            let ay = gathered(own[i].1, slots, &for_y);
            // Eq. (5) over every other particle, from the particle's side alone.
            let (mut ex, mut ey, mut magnitude) = (0.0, -crate::GRAVITY, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                let (dx, dy) = (fluid.x[i] - fluid.x[j], fluid.y[i] - fluid.y[j]);
                let r2 = dx * dx + dy * dy;
                let v_dot_r = (fluid.vx[i] - fluid.vx[j]) * dx + (fluid.vy[i] - fluid.vy[j]) * dy;
                let pi =
                    physics
                        .viscosity
                        .pi(v_dot_r, r2, 0.5 * (fluid.density[i] + fluid.density[j]));
                let c = fluid.mass[j]
                    * (pressure_term[i] + pressure_term[j] + pi)
                    * kernel.derivative_over_distance(r2.sqrt());
                ex -= c * dx;
                ey -= c * dy;
                magnitude += (c * dx).abs() + (c * dy).abs();
            }
            // The table is within 1e-6 of the kernel from r = h/2 on (the lattice's jitter
            // keeps pairs beyond 0.2 dp ≥ h/8 apart, where it is within 1e-4): 1e-4 of the
            // absolute sum bounds it.
            assert!(
                (ax - ex).abs() + (ay - ey).abs() <= 1e-4 * magnitude,
                "{i}: ({ax}, {ay}) vs ({ex}, {ey})"
            );
            total_x += fluid.mass[i] * ax;
            total_y += fluid.mass[i] * (ay + crate::GRAVITY);
            scale += fluid.mass[i] * magnitude;
        }
        // Each pair's two parts cancel to rounding (1e-16 of each of ~1500 terms).
        assert!(
            total_x.abs() + total_y.abs() < 1e-13 * scale,
            "Σ m a = ({total_x}, {total_y}) of {scale}"
        );
    }
}
