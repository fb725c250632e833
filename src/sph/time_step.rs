//! The time-step criteria of section 3.5.

use crate::{Real, GRAVITY};

/// The three criteria of section 3.5, in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// Gravity: Δt_1 = 0.5 √(h/g).
    pub gravity: Real,
    /// Acoustic (Courant): Δt_2 = C · 2h / (c_s (2 + α)), C the case's `courant_factor`
    /// (the paper calls it the viscous criterion and prints no factor; see
    /// `SphSection::courant_factor`).
    pub acoustic: Real,
    /// Boundary: Δt_3 = 0.5 min r⊥ / √(0.01 c_s²) (infinite with no particle near a wall).
    pub boundary: Real,
}

impl TimeStepLimits {
    /// The step taken: the smallest criterion.
    pub fn step(&self) -> Real {
        self.gravity.min(self.acoustic).min(self.boundary)
    }

    /// Δt_1 = 0.5 √(h/g) for smoothing length `smoothing_length` (section 3.5).
    pub fn gravity_limit(smoothing_length: Real) -> Real {
        0.5 * (smoothing_length / GRAVITY).sqrt()
    }

    /// Δt_2 = C · 2h / (c_s (2 + α)) (section 3.5) for the factor C `courant_factor`, smoothing
    /// length h, sound speed c_s and viscosity α.
    pub fn acoustic_limit(
        courant_factor: Real,
        smoothing_length: Real,
        sound_speed: Real,
        alpha: Real,
    ) -> Real {
        courant_factor * 2.0 * smoothing_length / (sound_speed * (2.0 + alpha))
    }
}
