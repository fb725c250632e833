//! Tait equation of state, eq. (8), with B = c_s² ρ0 / γ (conventions: the paper's c_s ρ0/γ is
//! dimensionally wrong) so that c_s is the sound speed at ρ0.

use crate::Real;

/// P = B [(ρ/ρ0)^γ − 1], B = c_s² ρ0 / γ (eq. 8).
#[derive(Debug, Clone, Copy)]
pub struct Tait {
    /// Reference density ρ0 (kg/m³).
    pub reference_density: Real,
    /// Numerical sound speed c_s (m/s).
    pub sound_speed: Real,
}

/// Exponent γ of eq. (8): 7 for water (Batchelor 1967).
pub const GAMMA: i32 = 7;

impl Tait {
    /// Tait law for reference density ρ0 (kg/m³) and sound speed c_s (m/s).
    pub fn new(reference_density: Real, sound_speed: Real) -> Self {
        Self {
            reference_density,
            sound_speed,
        }
    }

    /// Stiffness B = c_s² ρ0 / γ (Pa).
    pub fn stiffness(&self) -> Real {
        self.sound_speed * self.sound_speed * self.reference_density / GAMMA as Real
    }

    /// Pressure (Pa) at density `density` (kg/m³), eq. (8).
    pub fn pressure(&self, density: Real) -> Real {
        let ratio = density / self.reference_density;
        self.stiffness() * (ratio.powi(GAMMA) - 1.0)
    }

    /// Density (kg/m³) giving pressure `pressure` (Pa): the inverse of eq. (8). At p = 0 it is
    /// exactly ρ0 without the powf (the dummy walls' band above the liquid, every force pass).
    pub fn density(&self, pressure: Real) -> Real {
        if pressure == 0.0 {
            return self.reference_density;
        }
        self.reference_density * (1.0 + pressure / self.stiffness()).powf(1.0 / GAMMA as Real)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GRAVITY;

    #[test]
    fn pressure_and_density_round_trip() {
        let eos = Tait::new(1000.0, 25.0);
        for p in [-500.0, 0.0, 1.0, 294.3, 5e4] {
            let back = eos.pressure(eos.density(p));
            // Two pow() calls: relative rounding ~1e-15 of B = 89 kPa.
            assert!((back - p).abs() < 1e-9 * eos.stiffness(), "{p} -> {back}");
        }
        assert_eq!(eos.pressure(1000.0), 0.0);
    }

    #[test]
    fn sound_speed_is_the_slope() {
        let eos = Tait::new(1000.0, 25.0);
        let d = 1e-4;
        let c2 = (eos.pressure(1000.0 + d) - eos.pressure(1000.0 - d)) / (2.0 * d);
        // dP/dρ at ρ0 is c_s² = 625 exactly; central difference error ~ d² P''' ≈ 1e-8.
        assert!((c2 - 625.0).abs() < 1e-5, "c² = {c2}");
    }

    #[test]
    fn hydrostatic_density_gives_hydrostatic_pressure() {
        let eos = Tait::new(1000.0, 25.0);
        let depth = 0.03;
        let rho = eos.density(1000.0 * GRAVITY * depth);
        let p = eos.pressure(rho);
        assert!((p - 1000.0 * GRAVITY * depth).abs() < 1e-9);
        // The relative compression ρg h/(ρ0 c_s²) = 4.7e-4 is far below the 1% design limit.
        assert!(rho > 1000.0 && rho < 1000.5);
    }
}
