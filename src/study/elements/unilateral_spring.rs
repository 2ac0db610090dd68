//! `unilateral_spring`: f = stiffness · (δ − gap) once δ passes the gap (a one-sided contact).

use super::{ElementKind, Placement};
use crate::models::nonlinear::UnilateralSpring as Spring;
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `unilateral_spring`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnilateralSpring {
    /// Gap before contact [m].
    pub gap: f64,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
    /// Rounds the kink over this length [m] (default 0: exact).
    #[serde(default)]
    pub smoothing: f64,
}

impl ElementKind for UnilateralSpring {
    const NAME: &'static str = "unilateral_spring";
    const SUMMARY: &'static str = "f = stiffness·(δ − gap) when δ > gap, else 0 (contact)";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let attach = at.scalar()?;
        at.non_negative(self.smoothing, "smoothing", "a smoothing length [m]")?;
        at.non_negative(self.gap, "gap", "a gap [m]")?;
        at.non_negative(self.stiffness, "stiffness", "a contact stiffness [N/m]")?;
        Ok(Box::new(
            Spring::new(attach, self.gap, self.stiffness).with_smoothing(self.smoothing),
        ))
    }
}
