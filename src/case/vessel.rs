//! The `[ship]` section of a case: the roll model of the ship or test rig that carries the tank,
//! as the case file gives it, and its validation. What is computed with it is in `ship`.

use super::{invalid, non_negative, positive, CaseError};
use crate::Real;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The `[ship]` section of a case: the roll model of the ship or test rig carrying the tank.
/// SI units (the names carry them). The tank of the case is the (model) tank whose sweeps give
/// the liquid's moment; the ship is at full scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShipSection {
    /// Roll inertia I (kg·m²) of the dry ship about the roll axis, the empty tank included and
    /// the added inertia of the surrounding water with it; the tank liquid's inertia is in the
    /// computed liquid moment.
    #[serde(rename = "inertia_kgm2")]
    pub inertia: Real,
    /// Linear roll damping B1 (N·m·s/rad): the moment B1 φ̇.
    #[serde(rename = "linear_damping_Nms")]
    pub linear_damping: Real,
    /// Quadratic roll damping B2 (N·m·s²/rad²): the moment B2 φ̇|φ̇| (default 0).
    #[serde(rename = "quadratic_damping_Nms2", default)]
    pub quadratic_damping: Real,
    /// Coulomb friction Kf (N·m): the moment Kf sign(φ̇), e.g. a test rig's bearings (default 0).
    #[serde(rename = "friction_Nm", default)]
    pub friction: Real,
    /// Restoring coefficient C (N·m/rad): the moment C sin φ, linearised to C φ here. C = Δ g GM
    /// with the tank's liquid counted as a weight on the roll axis: the liquid's own moment (its
    /// height above the axis and its free surface) is in the computed liquid moment, not in C.
    #[serde(rename = "restoring_Nm_per_rad")]
    pub restoring: Real,
    /// Amplitude of the harmonic external heeling moment M_ext sin ωt (N·m); ω runs over the
    /// frequencies of `slosh ship`.
    #[serde(rename = "external_moment_Nm")]
    pub external_moment: Real,
    /// Froude scale λ of the simulated tank: the ship's tank is λ times the case's (moments
    /// × λ⁴, times × √λ, frequencies / √λ; the same liquid density). Default 1.
    #[serde(default = "default_tank_scale")]
    pub tank_scale: Real,
    /// Number of identical tanks on board, their moments added. Default 1.
    #[serde(default = "default_tanks")]
    pub tanks: u32,
}

fn default_tank_scale() -> Real {
    1.0
}

fn default_tanks() -> u32 {
    1
}

/// Most tanks a ship section accepts (a larger count is a typing error).
pub const MAX_TANKS: u32 = 100;

/// Largest and smallest Froude scale accepted: beyond these the "model" is not a model.
pub const TANK_SCALE_LIMITS: (Real, Real) = (1e-3, 1e3);

impl ShipSection {
    /// Checks every field; the error names the field (`ship.…`), its value and what is allowed.
    pub fn validate(&self) -> Result<(), CaseError> {
        positive("ship.inertia_kgm2", self.inertia)?;
        positive("ship.linear_damping_Nms", self.linear_damping)?;
        non_negative("ship.quadratic_damping_Nms2", self.quadratic_damping)?;
        non_negative("ship.friction_Nm", self.friction)?;
        positive("ship.restoring_Nm_per_rad", self.restoring)?;
        positive("ship.external_moment_Nm", self.external_moment)?;
        let (low, high) = TANK_SCALE_LIMITS;
        if !(self.tank_scale.is_finite() && (low..=high).contains(&self.tank_scale)) {
            return Err(invalid(
                "ship.tank_scale",
                self.tank_scale,
                format!("must be a Froude scale from {low} to {high} (1: the tank as simulated)"),
            ));
        }
        if !(1..=MAX_TANKS).contains(&self.tanks) {
            return Err(invalid(
                "ship.tanks",
                self.tanks as Real,
                format!("must be a whole number of tanks from 1 to {MAX_TANKS}"),
            ));
        }
        let sticking = 4.0 * self.friction / PI;
        if sticking >= self.external_moment {
            return Err(invalid(
                "ship.friction_Nm",
                self.friction,
                format!(
                    "4·Kf/π = {sticking} N·m must stay below ship.external_moment_Nm = {}: below it the friction holds the ship and the describing function has no roll to describe",
                    self.external_moment
                ),
            ));
        }
        Ok(())
    }
}
