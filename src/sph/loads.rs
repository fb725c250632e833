//! Loads of the liquid on the tank from the boundary-particle forces: the moment about the roll
//! axis, eq. (12), and the net force.

use crate::Real;

/// Contribution of one fluid particle i to the loads: the sum over boundary particles a of the
/// force F_ia of a on i and of its moment r_a × F_ia, r_a from the earth origin (earth frame);
/// `Loads::total` moves the moment to the roll axis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BoundaryReaction {
    /// Σ_a F_ia, x (N/m: force per unit width on the liquid).
    pub force_x: Real,
    /// Σ_a F_ia, y (N/m).
    pub force_y: Real,
    /// Σ_a (r_a × F_ia)·e_z (N·m/m).
    pub moment: Real,
    /// Wall faces pushing the particle by their short-range contact (dummy walls only).
    pub face_contacts: u32,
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
    /// Fluid particles a wall face pushed by its short-range contact in this force evaluation
    /// (the dummy walls' safety net; 0 for the repulsive walls): how often it acted.
    pub face_contacts: u32,
}

impl Loads {
    /// Totals the per-particle reactions in index order, so the sum is the same for any thread
    /// count, with the moment taken about the roll axis at the earth point `axis` (it moves
    /// with sway and heave): Σ (r_a − axis) × F_a = Σ r_a × F_a − axis × Σ F_a. The liquid's
    /// load on the tank is the opposite of the walls' force on the liquid.
    pub fn total(reactions: impl IntoIterator<Item = BoundaryReaction>, axis: [Real; 2]) -> Loads {
        let mut sum = BoundaryReaction::default();
        for r in reactions {
            sum.force_x += r.force_x;
            sum.force_y += r.force_y;
            sum.moment += r.moment;
            sum.face_contacts += r.face_contacts.min(1);
        }
        let moment_about_axis = sum.moment - (axis[0] * sum.force_y - axis[1] * sum.force_x);
        Loads {
            moment: -moment_about_axis,
            force_x: -sum.force_x,
            force_y: -sum.force_y,
            face_contacts: sum.face_contacts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_is_taken_about_the_moving_axis() {
        // A single downward force of 1 N/m on the liquid applied at x = 0.3 m about the
        // origin; the axis has swayed to x = 0.1 m, so the arm is 0.2 m.
        let reaction = BoundaryReaction {
            force_x: 0.0,
            force_y: -1.0,
            moment: -0.3,
            face_contacts: 0,
        };
        let loads = Loads::total([reaction], [0.1, 0.05]);
        // The liquid pushes the tank up by 1 N/m at 0.2 m right of the axis: +0.2 N·m/m.
        assert!((loads.moment - 0.2).abs() < 1e-15, "{}", loads.moment);
        assert_eq!((loads.force_x, loads.force_y), (0.0, 1.0));
    }
}
