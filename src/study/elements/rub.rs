//! `rub`: rotor–stator contact at a node with a radial clearance, a penalty contact and
//! Coulomb friction.

use super::{ElementKind, Placement};
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `rub`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rub {
    /// Radial clearance [m], ≥ 0.
    pub clearance: f64,
    /// Contact (penalty) stiffness [N/m], ≥ 0.
    pub stiffness: f64,
    /// Coulomb friction coefficient μ, ≥ 0 (default 0).
    #[serde(default)]
    pub friction: f64,
    /// Contact damping [N·s/m] on the penetration rate (default 0).
    #[serde(default)]
    pub damping: f64,
    /// Shaft radius at the contact [m] (its surface speed Ω r sets the sliding direction).
    #[serde(default)]
    pub radius: f64,
    /// Regularises the friction's sign over this sliding speed [m/s] (default 0: exact).
    #[serde(default)]
    pub slip_velocity: f64,
    /// Rounds the contact kink over this penetration [m] (default 0: exact), for harmonic
    /// balance on a partial rub.
    #[serde(default)]
    pub smoothing: f64,
}

impl ElementKind for Rub {
    const NAME: &'static str = "rub";
    const SUMMARY: &'static str =
        "rotor–stator rub at a node: radial clearance, penalty contact, Coulomb friction";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let (x, y) = at.pair()?;
        at.non_negative(self.clearance, "clearance", "a radial clearance [m]")?;
        at.non_negative(self.stiffness, "stiffness", "a contact stiffness [N/m]")?;
        at.non_negative(self.friction, "friction", "a friction coefficient")?;
        at.non_negative(self.damping, "damping", "a contact damping [N·s/m]")?;
        at.non_negative(self.radius, "radius", "a shaft radius [m]")?;
        at.non_negative(self.slip_velocity, "slip_velocity", "a slip velocity [m/s]")?;
        at.non_negative(self.smoothing, "smoothing", "a smoothing length [m]")?;
        Ok(Box::new(
            crate::elements::Rub::new(x, y, self.clearance, self.stiffness, self.friction)
                .with_damping(self.damping)
                .with_radius(self.radius)
                .with_slip_velocity(self.slip_velocity)
                .with_smoothing(self.smoothing),
        ))
    }
}
