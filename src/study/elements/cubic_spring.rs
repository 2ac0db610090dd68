//! `cubic_spring`: f = coefficient · δ³ on one DOF or between two.

use super::{ElementKind, Placement};
use crate::models::nonlinear::PolynomialSpring;
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `cubic_spring`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubicSpring {
    /// [N/m³].
    pub coefficient: f64,
}

impl ElementKind for CubicSpring {
    const NAME: &'static str = "cubic_spring";
    const SUMMARY: &'static str = "f = coefficient·δ³ on `dof` or between `dofs = [i, j]`";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let attach = at.scalar()?;
        at.finite(self.coefficient, "coefficient")?;
        Ok(Box::new(PolynomialSpring::cubic(attach, self.coefficient)))
    }
}
