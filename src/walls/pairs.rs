//! The fluid–wall Verlet list a wall model keeps for its particles, rebuilt when the fluid or
//! the walls may have moved a pair into range.

use super::particles::BoundaryParticles;
use crate::sph::neighbors::{BuildPositions, CellList, NeighborList, Queries, Transpose};
use crate::sph::particles::FluidParticles;
use crate::Real;

/// For every fluid particle, the wall particles within the interaction range plus the skin
/// when the list was built.
#[derive(Debug, Clone)]
pub struct WallPairs {
    /// The wall particles binned in cells of the range plus the skin.
    cells: CellList,
    list: NeighborList,
    /// Verlet skin (m): the list is rebuilt once fluid and wall displacements add up to it.
    skin: Real,
    /// Fluid and wall positions at the last build; None before the first.
    built_at: Option<[BuildPositions; 2]>,
    /// The transpose of `list`: for every wall particle, the fluid particles whose lists hold
    /// it, in increasing order. A loop over the wall particles then meets each one's pairs in
    /// the order a loop over the fluid does, so it can run in parallel and sum in the same
    /// order.
    by_wall: Transpose,
}

impl WallPairs {
    /// An empty list for a wall particle whose force reaches `interaction_range` (m), with a
    /// Verlet skin of `skin` (m).
    pub fn new(interaction_range: Real, skin: Real) -> Self {
        Self {
            cells: CellList::new(interaction_range + skin),
            list: NeighborList::default(),
            skin,
            built_at: None,
            by_wall: Transpose::default(),
        }
    }

    /// Rebuilds the list at the current fluid and wall positions.
    pub fn rebuild(&mut self, fluid: &FluidParticles, walls: &BoundaryParticles) {
        self.cells.build(&walls.x, &walls.y);
        self.list.build(
            &fluid.x,
            &fluid.y,
            &self.cells,
            &walls.x,
            &walls.y,
            self.cells.cell_size(),
            Queries::OtherPoints,
        );
        let offsets = self.list.offsets();
        self.by_wall.build(
            walls.len(),
            (0..fluid.len()).map(|i| (offsets[i], self.list.of(i))),
        );
        let [fluid_at_build, walls_at_build] = self.built_at.get_or_insert_with(Default::default);
        fluid_at_build.record(&fluid.x, &fluid.y);
        walls_at_build.record(&walls.x, &walls.y);
    }

    /// Rebuilds the list if a pair may have come into range since it was built: the largest
    /// fluid displacement plus the largest wall displacement reach the skin.
    pub fn refresh(&mut self, fluid: &FluidParticles, walls: &BoundaryParticles) {
        let Some([fluid_at_build, walls_at_build]) = &self.built_at else {
            self.rebuild(fluid, walls);
            return;
        };
        let [wall_moved, _] = walls_at_build.largest_displacements(&walls.x, &walls.y);
        let [fluid_moved, _] = fluid_at_build.largest_displacements(&fluid.x, &fluid.y);
        if fluid_moved + wall_moved >= self.skin {
            self.rebuild(fluid, walls);
        }
    }

    /// Whether the list was built at least once.
    pub fn is_built(&self) -> bool {
        self.built_at.is_some()
    }

    /// The wall particles listed for fluid particle i (the list must have been built).
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        self.list.of(i)
    }

    /// The fluid particles whose lists hold wall particle a, in increasing order (the list
    /// must have been built).
    #[inline]
    pub fn fluid_of(&self, a: usize) -> &[u32] {
        self.by_wall.of(a).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_wall_particle_lists_the_fluid_particles_that_list_it_in_increasing_order() {
        // Scattered fluid points and wall points on a row below them; a range that gives each
        // fluid point a few wall partners and leaves some wall points without any.
        let mut fluid = FluidParticles::default();
        for k in 0..200 {
            let x = ((k * 37) % 101) as Real * 0.01;
            let y = 0.002 + ((k * 53) % 6) as Real * 0.002;
            fluid.push([x, y], 1000.0, 0.0, 0.01);
        }
        let mut walls = BoundaryParticles::default();
        for k in 0..150 {
            let (x, y) = (k as Real * 0.008 - 0.1, -0.002 * (k % 3) as Real);
            walls.tank_x.push(x);
            walls.tank_y.push(y);
            walls.x.push(x);
            walls.y.push(y);
        }
        let mut pairs = WallPairs::new(0.012, 0.002);
        pairs.rebuild(&fluid, &walls);
        let mut listed = 0;
        for a in 0..walls.x.len() {
            let expected: Vec<u32> = (0..fluid.len() as u32)
                .filter(|&i| pairs.of(i as usize).contains(&(a as u32)))
                .collect();
            assert_eq!(pairs.fluid_of(a), &expected[..], "wall particle {a}");
            listed += expected.len();
        }
        let total: usize = (0..fluid.len()).map(|i| pairs.of(i).len()).sum();
        assert_eq!(listed, total);
        assert!(
            total > fluid.len(),
            "the set-up should give most points several pairs"
        );
        assert!((0..walls.x.len()).any(|a| pairs.fluid_of(a).is_empty()));
    }
}
