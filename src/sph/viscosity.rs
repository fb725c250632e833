//! Monaghan artificial viscosity, eqs. (6)-(7) (Monaghan 1994, as used by Gray 2001).

use serde::{Deserialize, Serialize};

/// The slip condition of the dummy walls (`sph.wall_slip`), after Adami, Hu & Adams 2012
/// (`walls::adami2012`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallSlip {
    /// Free slip: only the normal part of the liquid's velocity relative to the wall enters the
    /// artificial viscosity, which damps the approach to a wall and not a slide along it.
    #[default]
    Free,
    /// No slip (Adami et al. 2012, eqs. 22-23): each wall particle's velocity in the viscosity
    /// is ṽ_w = 2 v_w − v̂_w, the rigid velocity v_w mirrored about the Shepard-smoothed fluid
    /// velocity v̂_w around it, and the full relative velocity enters Π: the artificial
    /// viscosity then drags the liquid along the wall as a kinematic viscosity would.
    NoSlip,
}

impl WallSlip {
    /// The case-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            WallSlip::Free => "free",
            WallSlip::NoSlip => "no-slip",
        }
    }

    /// Whether this is the default, free slip.
    pub fn is_free(&self) -> bool {
        *self == WallSlip::Free
    }

    /// Every condition, in the order the docs list them.
    pub const ALL: [WallSlip; 2] = [WallSlip::Free, WallSlip::NoSlip];
}

impl std::str::FromStr for WallSlip {
    type Err = String;

    /// The case-file spellings, for the command line.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "free" => Ok(WallSlip::Free),
            "no-slip" => Ok(WallSlip::NoSlip),
            other => Err(format!("unknown wall slip `{other}`: free or no-slip")),
        }
    }
}

use crate::Real;

/// Π_ij of eqs. (6)-(7): −α c_s μ_ij / ρ̄_ij with μ_ij = h (v_ij·r_ij) / (r_ij² + η²),
/// η² = 0.01 h² (conventions' reading of the paper's "(r_ij + η)²"), for approaching pairs
/// (v_ij·r_ij < 0) only; zero otherwise.
#[derive(Debug, Clone, Copy)]
pub struct ArtificialViscosity {
    /// α (dimensionless); the paper uses 0.02.
    pub alpha: Real,
    /// Sound speed c_s (m/s).
    pub sound_speed: Real,
    /// Smoothing length h (m).
    pub smoothing_length: Real,
}

impl ArtificialViscosity {
    /// η² = 0.01 h², the regularisation of eq. (7).
    pub fn eta_squared(&self) -> Real {
        0.01 * self.smoothing_length * self.smoothing_length
    }

    /// Π_ij (m⁵/(kg·s²), the units of P/ρ²·... ) for relative velocity·position `v_dot_r` (m²/s),
    /// squared distance `distance_squared` (m²) and mean density `mean_density` (kg/m³).
    /// Branch-free: receding pairs give μ = 0 through min(v·r, 0).
    #[inline]
    pub fn pi(&self, v_dot_r: Real, distance_squared: Real, mean_density: Real) -> Real {
        // −α c_s μ / ρ̄ with μ = h (v·r) / (r² + η²), as one division.
        -self.alpha * self.sound_speed * self.smoothing_length * v_dot_r.min(0.0)
            / ((distance_squared + self.eta_squared()) * mean_density)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_approaching_pairs_are_damped() {
        let visc = ArtificialViscosity {
            alpha: 0.02,
            sound_speed: 25.0,
            smoothing_length: 0.0035,
        };
        assert_eq!(visc.pi(1e-3, 1e-5, 1000.0), 0.0);
        let approaching = visc.pi(-1e-3, 1e-5, 1000.0);
        // Π > 0 for approaching pairs: it adds to the pressure terms and repels.
        let expected = 0.02 * 25.0 * 0.0035 * 1e-3 / (1e-5 + 0.01 * 0.0035 * 0.0035) / 1000.0;
        assert!((approaching - expected).abs() < 1e-15);
    }
}
