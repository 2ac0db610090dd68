//! `polynomial_spring`: f = c₁ δ + c₂ δ² + c₃ δ³ + … on one DOF or between two.

use super::{ElementKind, Placement};
use crate::models::nonlinear::PolynomialSpring as Spring;
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `polynomial_spring`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolynomialSpring {
    /// c₁, c₂, … [N/m^k].
    pub coefficients: Vec<f64>,
}

impl ElementKind for PolynomialSpring {
    const NAME: &'static str = "polynomial_spring";
    const SUMMARY: &'static str = "f = c1·δ + c2·δ² + c3·δ³ + … (`coefficients`)";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let attach = at.scalar()?;
        if self.coefficients.is_empty() {
            return Err(at.error(
                "coefficients",
                "expected at least one coefficient [c1, c2, …]",
            ));
        }
        for (k, &c) in self.coefficients.iter().enumerate() {
            crate::study::resolve::finite(at.src, c, &at.entry("coefficients", k))?;
        }
        Ok(Box::new(Spring::new(attach, self.coefficients.clone())))
    }
}
