//! Loads of the liquid on the tank from the boundary-particle forces: the moment about the roll
//! axis, eq. (12), and the net force.

use crate::Real;

/// Contribution of one fluid particle i to the loads: the sum over boundary particles a of the
/// force F_ia of a on i and of its moment r_a × F_ia, r_a from the roll axis (earth frame).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BoundaryReaction {
    /// Σ_a F_ia, x (N/m: force per unit width on the liquid).
    pub force_x: Real,
    /// Σ_a F_ia, y (N/m).
    pub force_y: Real,
    /// Σ_a (r_a × F_ia)·e_z (N·m/m).
    pub moment: Real,
}

/// Loads of the liquid on the tank, per unit width.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Loads {
    /// Moment about the roll axis, counter-clockwise positive (N·m/m), eq. (12):
    /// M = −Σ_a (r_a × F_a)·e_z.
    pub moment: Real,
    /// Force of the liquid on the tank, x (N/m): −Σ_a F_a.
    pub force_x: Real,
    /// Force of the liquid on the tank, y (N/m).
    pub force_y: Real,
}

impl Loads {
    /// Totals the per-particle reactions in index order, so the sum is the same for any thread
    /// count. The liquid's load on the tank is the opposite of the walls' force on the liquid.
    pub fn total(reactions: impl IntoIterator<Item = BoundaryReaction>) -> Loads {
        let mut sum = BoundaryReaction::default();
        for r in reactions {
            sum.force_x += r.force_x;
            sum.force_y += r.force_y;
            sum.moment += r.moment;
        }
        Loads {
            moment: -sum.moment,
            force_x: -sum.force_x,
            force_y: -sum.force_y,
        }
    }
}
