//! The fluid–wall Verlet list a wall model keeps for its particles, rebuilt when the fluid or
//! the walls may have moved a pair into range.

use super::particles::BoundaryParticles;
use crate::sph::neighbors::{BuildPositions, CellList, NeighborList, Queries};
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
}
