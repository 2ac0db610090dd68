//! `quadratic_damper`: f = coefficient · δ̇ |δ̇| on one DOF or between two.

use super::{ElementKind, Placement};
use crate::models::nonlinear::QuadraticDamper as Damper;
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `quadratic_damper`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadraticDamper {
    /// [N·s²/m²].
    pub coefficient: f64,
}

impl ElementKind for QuadraticDamper {
    const NAME: &'static str = "quadratic_damper";
    const SUMMARY: &'static str = "f = coefficient·δ'·|δ'|";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let attach = at.scalar()?;
        at.finite(self.coefficient, "coefficient")?;
        Ok(Box::new(Damper::new(attach, self.coefficient)))
    }
}
