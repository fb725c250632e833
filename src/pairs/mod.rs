//! The pair cache: the fluid Verlet list (each pair once, `passes`), the kernel gradient of
//! every listed pair, the pairs within 2h packed per particle with their transpose, the pair
//! terms and the rates gathered from them, with a typed state that says which of these belong
//! to the current positions.

pub mod passes;

use crate::sph::diffusion::{
    fill_volumes, DensityDiffusion, DiffusionTerm, NoDiffusion, WithVolumes,
};
use crate::sph::loads::Loads;
use crate::sph::neighbors::{BuildPositions, CellList, NeighborList, ParticleOrder, Queries};
use crate::sph::particles::FluidParticles;
use crate::sph::rates::{FluidPhysics, ParticleRates};
use crate::sph::shifting::{ParticleShifting, Shift};
use crate::sph::{PAIR_BLOCK, SERIAL_LOOP};
use crate::walls::{FluidSide, WallModel};
use crate::Real;
use passes::{
    continuity_pairs, fluid_shift_sums, for_blocks, gathered, momentum_pairs, pair_geometry,
    particle_forces, Incoming,
};
use rayon::prelude::*;

/// Which of the cached values belong to the current positions, lists and wall placement.
/// Each state includes the ones before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum CacheState {
    /// Nothing: the particles moved or the lists were rebuilt since the last pass.
    Stale,
    /// The kernel gradients and the packed in-range pairs.
    Gradients,
    /// Also the rates, loads and nearest wall distance of the last force pass (for the
    /// leap-frog, the rates of the state: its force pass at the end of a step is the next
    /// step's start).
    Rates,
}

/// The velocities the viscosity term of a force pass sees.
#[derive(Debug, Clone, Copy)]
pub enum ViscosityVelocities<'a> {
    /// The particles' own velocities.
    Particles,
    /// Other velocities, one per particle (e.g. the leap-frog's v^{n+1} predicted with a^n).
    Given([&'a [Real]; 2]),
}

/// The fluid pairs and everything computed from them (see the module documentation).
#[derive(Debug, Clone)]
pub struct PairCache {
    /// The fluid particles binned in cells 2h plus the skin wide.
    cells: CellList,
    /// Fluid neighbours within 2h plus the skin at the last rebuild, each pair once, in the
    /// list of its lower index.
    list: NeighborList,
    /// Verlet skin (m).
    skin: Real,
    /// Fluid positions at the last rebuild; None before the first.
    built_at: Option<BuildPositions>,
    /// Rebuilds of the fluid list so far.
    rebuilds: u64,
    /// (dW/dr)/r of every listed pair (aligned with `list`), from the last geometry pass: the
    /// continuity and momentum passes at the same positions reuse it.
    kernel_gradients: Vec<Real>,
    /// The neighbours within 2h, packed at the front of each particle's list slots (aligned
    /// with `kernel_gradients`, `ParticleRates::pairs_in_range` of them): the passes after the
    /// geometry pass skip the skin's pairs, whose kernel gradient is zero.
    packed: Vec<u32>,
    /// The packed pairs seen from their higher particle.
    incoming: Incoming,
    /// The higher particles' parts of the pairs of the last pass, aligned with `packed`
    /// (`passes`): of the continuity rate after a geometry or continuity pass (the first), of
    /// the acceleration, x and y, after a force pass.
    for_higher: [Vec<Real>; 2],
    rates: Vec<ParticleRates>,
    rates_scratch: Vec<ParticleRates>,
    /// P/ρ² of each particle, the pressure term of eq. (5), computed once per force pass.
    pressure_term: Vec<Real>,
    /// Reused by the particles' reordering.
    scratch: Vec<Real>,
    /// m/ρ of every particle for the density diffusion, refilled by each pass that uses it.
    volumes: Vec<Real>,
    /// The particle shifts of the last shift pass (empty while shifting is off).
    shifts: Vec<Shift>,
    /// Loads of the last force pass.
    loads: Loads,
    /// Smallest wall distance of the last force pass (m).
    nearest_wall: Real,
    state: CacheState,
}

impl PairCache {
    /// An empty cache for `particles` fluid particles interacting out to `support_radius` (m),
    /// with a Verlet skin of `skin` (m).
    pub fn new(particles: usize, support_radius: Real, skin: Real) -> Self {
        Self {
            cells: CellList::new(support_radius + skin),
            list: NeighborList::default(),
            skin,
            built_at: None,
            rebuilds: 0,
            kernel_gradients: Vec::new(),
            packed: Vec::new(),
            incoming: Incoming::default(),
            for_higher: [Vec::new(), Vec::new()],
            rates: vec![ParticleRates::default(); particles],
            rates_scratch: Vec::with_capacity(particles),
            pressure_term: vec![0.0; particles],
            scratch: Vec::with_capacity(particles),
            volumes: Vec::with_capacity(particles),
            shifts: Vec::new(),
            loads: Loads::default(),
            nearest_wall: Real::INFINITY,
            state: CacheState::Stale,
        }
    }

    /// What the cache holds for the current state.
    pub fn state(&self) -> CacheState {
        self.state
    }

    /// The particles are about to move: nothing cached stays valid.
    pub fn positions_changed(&mut self) {
        self.state = CacheState::Stale;
    }

    /// The walls or the tank's motion changed: the rates no longer hold, the gradients do.
    pub fn rates_changed(&mut self) {
        self.state = self.state.min(CacheState::Gradients);
    }

    /// Rates of the last force pass (with the continuity rates of the last continuity pass),
    /// one per particle in the particles' current order.
    pub fn rates(&self) -> &[ParticleRates] {
        &self.rates
    }

    /// Loads of the last force pass.
    pub fn loads(&self) -> Loads {
        self.loads
    }

    /// Smallest wall distance of the last force pass (m).
    pub fn nearest_wall(&self) -> Real {
        self.nearest_wall
    }

    /// Fluid-list rebuilds so far and the fluid pairs in the current list (each pair counted
    /// from both sides).
    pub fn statistics(&self) -> (u64, usize) {
        (self.rebuilds, 2 * self.list.pair_count())
    }

    /// Calls `visit(k)` for every fluid particle k that may lie within 2h of the earth point
    /// `point` (a superset, in a fixed order); nothing before the first list build.
    pub fn for_each_fluid_near(&self, point: [Real; 2], visit: impl FnMut(usize)) {
        if self.built_at.is_none() {
            return;
        }
        // The cells were built at the last list rebuild: since then particles moved less than
        // half the skin, and the cells are 2h + skin wide.
        self.cells.for_each_candidate(point[0], point[1], visit);
    }

    /// Rebuilds the neighbour lists if a pair may have come within range since they were built
    /// (fluid pairs: twice the largest fluid displacement against the skin; the walls check
    /// their own pairs). With `ParticleOrder::SortOnRebuild`, a rebuild also puts the particles
    /// (and the cached rates) in cell order for locality.
    pub fn update_lists<W: WallModel>(
        &mut self,
        fluid: &mut FluidParticles,
        walls: &mut W,
        order: ParticleOrder,
    ) {
        if let Some(built_at) = &self.built_at {
            let [fluid_first, fluid_second] = built_at.largest_displacements(&fluid.x, &fluid.y);
            if fluid_first + fluid_second < self.skin {
                // The fluid pairs and their gradients stay as they are.
                walls.refresh_pairs(fluid);
                return;
            }
        }
        self.state = CacheState::Stale;
        self.rebuilds += 1;
        self.cells.build(&fluid.x, &fluid.y);
        if order == ParticleOrder::SortOnRebuild {
            let sorted = self.cells.sorted_order();
            fluid.permute(sorted, &mut self.scratch);
            // The leap-frog still needs a^n after the drift (for the viscosity's velocities).
            self.rates_scratch.clear();
            self.rates_scratch
                .extend(sorted.iter().map(|&k| self.rates[k]));
            std::mem::swap(&mut self.rates, &mut self.rates_scratch);
            self.cells.mark_permuted();
        }
        let (x, y) = (&fluid.x, &fluid.y);
        self.list.build(
            x,
            y,
            &self.cells,
            x,
            y,
            self.cells.cell_size(),
            Queries::HigherIndices,
        );
        walls.rebuild_pairs(fluid);
        self.built_at
            .get_or_insert_with(Default::default)
            .record(&fluid.x, &fluid.y);
    }

    /// Kernel gradients of every listed pair at the current positions, and the continuity rates
    /// (eq. 4, with the physics' density diffusion) with the current velocities.
    pub fn geometry_pass<W: WallModel>(
        &mut self,
        fluid: &FluidParticles,
        physics: &FluidPhysics,
        walls: &W,
    ) {
        // Matched once per pass, so that the pair loop is compiled for each choice.
        match &physics.diffusion {
            None => self.geometry_pass_with(fluid, physics, walls, &NoDiffusion),
            Some(term) => self.with_volumes(fluid, term, |cache, diffusion| {
                cache.geometry_pass_with(fluid, physics, walls, diffusion)
            }),
        }
    }

    /// Runs `pass` with the density diffusion `term` and the particles' volumes m/ρ at their
    /// current densities, filled once into the cache's buffer.
    fn with_volumes(
        &mut self,
        fluid: &FluidParticles,
        term: &DensityDiffusion,
        pass: impl FnOnce(&mut Self, &WithVolumes<'_>),
    ) {
        let mut volumes = std::mem::take(&mut self.volumes);
        fill_volumes(fluid, &mut volumes);
        pass(
            self,
            &WithVolumes {
                term,
                volumes: &volumes,
            },
        );
        self.volumes = volumes;
    }

    fn geometry_pass_with<W: WallModel, D: DiffusionTerm>(
        &mut self,
        fluid: &FluidParticles,
        physics: &FluidPhysics,
        walls: &W,
        diffusion: &D,
    ) {
        let pairs = self.list.pair_count();
        self.kernel_gradients.resize(pairs, 0.0);
        self.packed.resize(pairs, 0);
        let for_higher = &mut self.for_higher[0];
        for_higher.resize(pairs, 0.0);
        let neighbors = &self.list;
        let kernel = &physics.gradients;
        for_blocks(
            neighbors.offsets(),
            0,
            (
                (&mut self.kernel_gradients[..], &mut self.packed[..]),
                &mut for_higher[..],
            ),
            &mut self.rates,
            &|i, slots, rates| {
                (rates.density_rate, rates.pairs_in_range) =
                    pair_geometry(i, kernel, fluid, neighbors.of(i), slots, diffusion);
            },
        );
        self.incoming.build(
            neighbors.offsets(),
            self.rates.iter().map(|r| r.pairs_in_range),
            &self.packed,
        );
        self.gather_density_rates(fluid, walls);
        self.state = CacheState::Gradients;
    }

    /// Adds to every particle's continuity rate (its own pairs' part) what its lower
    /// neighbours left for it, and the walls' part.
    fn gather_density_rates<W: WallModel>(&mut self, fluid: &FluidParticles, walls: &W) {
        let (incoming, for_higher) = (&self.incoming, &self.for_higher[0]);
        self.rates
            .par_iter_mut()
            .with_min_len(PAIR_BLOCK)
            .enumerate()
            .for_each(|(i, out)| {
                out.density_rate = gathered(out.density_rate, incoming.of(i).0, for_higher);
                walls.add_density_rate(i, fluid, &mut out.density_rate);
            });
    }

    /// Continuity rates (eq. 4, with the physics' density diffusion) with the current
    /// velocities and the stored kernel gradients, computed first (`geometry_pass`) if the
    /// positions changed since.
    pub fn continuity_pass<W: WallModel>(
        &mut self,
        fluid: &FluidParticles,
        physics: &FluidPhysics,
        walls: &W,
    ) {
        if self.state < CacheState::Gradients {
            self.geometry_pass(fluid, physics, walls);
        }
        match &physics.diffusion {
            None => self.continuity_pass_with(fluid, walls, &NoDiffusion),
            Some(term) => self.with_volumes(fluid, term, |cache, diffusion| {
                cache.continuity_pass_with(fluid, walls, diffusion)
            }),
        }
        // The rates now mix these continuity rates with the last force pass's accelerations.
        self.state = CacheState::Gradients;
    }

    fn continuity_pass_with<W: WallModel, D: DiffusionTerm>(
        &mut self,
        fluid: &FluidParticles,
        walls: &W,
        diffusion: &D,
    ) {
        let (gradients, packed) = (&self.kernel_gradients, &self.packed);
        let offsets = self.list.offsets();
        for_blocks(
            offsets,
            0,
            &mut self.for_higher[0][..],
            &mut self.rates,
            &|i, for_higher, rates| {
                let own = offsets[i]..offsets[i] + rates.pairs_in_range;
                rates.density_rate = continuity_pairs(
                    i,
                    fluid,
                    (&packed[own.clone()], &gradients[own]),
                    &mut for_higher[..rates.pairs_in_range],
                    diffusion,
                );
            },
        );
        self.gather_density_rates(fluid, walls);
    }

    /// Shifts the particles by `shifting` (Lind et al. 2012, `sph::shifting`): the shift of every
    /// particle from the stored kernel gradients at the current positions (computed first if the
    /// positions changed), the walls' particles as neighbours where they have volume, then
    /// every position and density moved by its shift. The cached geometry becomes stale.
    pub fn shift_pass<W: WallModel>(
        &mut self,
        fluid: &mut FluidParticles,
        physics: &FluidPhysics,
        shifting: &ParticleShifting,
        walls: &W,
    ) {
        if self.state < CacheState::Gradients {
            self.geometry_pass(fluid, physics, walls);
        }
        self.shifts.resize(fluid.len(), Shift::default());
        let (gradients, packed) = (&self.kernel_gradients, &self.packed);
        let (rates, incoming) = (&self.rates, &self.incoming);
        let offsets = self.list.offsets();
        let particles = &*fluid;
        self.shifts
            .par_iter_mut()
            .with_min_len(PAIR_BLOCK)
            .enumerate()
            .for_each(|(i, out)| {
                let own = offsets[i]..offsets[i] + rates[i].pairs_in_range;
                let mut sums = fluid_shift_sums(
                    i,
                    particles,
                    (&packed[own.clone()], &gradients[own]),
                    incoming.of(i),
                    gradients,
                );
                walls.add_shift_sums(i, particles, &mut sums);
                *out = shifting.shift(&sums);
            });
        (&mut fluid.x, &mut fluid.y, &mut fluid.density)
            .into_par_iter()
            .zip(self.shifts.par_iter())
            .with_min_len(SERIAL_LOOP)
            .for_each(|((x, y, density), shift)| {
                *x += shift.dx;
                *y += shift.dy;
                *density += shift.density;
            });
        self.state = CacheState::Stale;
    }

    /// The shifts of the last `shift_pass`, one per particle in the order of that pass (empty
    /// before the first).
    pub fn last_shifts(&self) -> &[Shift] {
        &self.shifts
    }

    /// Pressures from the densities (eq. 8), then the accelerations (eqs. 5-7 and the walls')
    /// and wall reactions with the stored kernel gradients, into the rates, the loads (moment
    /// about the earth point `axis`, the roll axis) and the nearest wall distance.
    pub fn force_pass<W: WallModel>(
        &mut self,
        fluid: &mut FluidParticles,
        physics: &FluidPhysics,
        walls: &mut W,
        velocities: ViscosityVelocities<'_>,
        axis: [Real; 2],
    ) {
        debug_assert!(self.state >= CacheState::Gradients);
        let eos = physics.eos;
        (&mut fluid.pressure, &mut self.pressure_term, &fluid.density)
            .into_par_iter()
            .with_min_len(SERIAL_LOOP)
            .for_each(|(p, term, rho)| {
                *p = eos.pressure(*rho);
                *term = *p / (rho * rho);
            });
        let fluid = &*fluid;
        let side = FluidSide {
            particles: fluid,
            velocities: match velocities {
                ViscosityVelocities::Particles => [&fluid.vx[..], &fluid.vy[..]],
                ViscosityVelocities::Given(given) => given,
            },
            pressure_term: &self.pressure_term,
            physics,
        };
        walls.prepare_forces(&side);
        let walls = &*walls;
        let (gradients, packed) = (&self.kernel_gradients, &self.packed);
        let offsets = self.list.offsets();
        let [for_higher_x, for_higher_y] = &mut self.for_higher;
        for_higher_y.resize(for_higher_x.len(), 0.0);
        for_blocks(
            offsets,
            0,
            (&mut for_higher_x[..], &mut for_higher_y[..]),
            &mut self.rates,
            &|i, (x, y), rates| {
                let count = rates.pairs_in_range;
                let own = offsets[i]..offsets[i] + count;
                (rates.ax, rates.ay) = momentum_pairs(
                    i,
                    &side,
                    (&packed[own.clone()], &gradients[own]),
                    (&mut x[..count], &mut y[..count]),
                );
            },
        );
        let incoming = &self.incoming;
        let [for_higher_x, for_higher_y] = &self.for_higher;
        self.rates
            .par_iter_mut()
            .with_min_len(PAIR_BLOCK)
            .enumerate()
            .for_each(|(i, out)| {
                particle_forces(
                    i,
                    &side,
                    (out.ax, out.ay),
                    incoming.of(i).0,
                    (for_higher_x, for_higher_y),
                    walls,
                    out,
                )
            });
        self.loads = Loads::total(self.rates.iter().map(|r| r.reaction), axis);
        self.nearest_wall = self
            .rates
            .iter()
            .map(|r| r.nearest_wall)
            .fold(Real::INFINITY, Real::min);
        self.state = CacheState::Rates;
    }
}
