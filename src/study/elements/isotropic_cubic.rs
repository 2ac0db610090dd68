//! `isotropic_cubic`: f = γ (x² + y²)(x, y) at a node, a von Kármán shaft's stiffening.

use super::{ElementKind, Placement};
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `isotropic_cubic`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IsotropicCubic {
    /// γ [N/m³].
    pub coefficient: f64,
}

impl ElementKind for IsotropicCubic {
    const NAME: &'static str = "isotropic_cubic";
    const SUMMARY: &'static str = "γ (x² + y²)(x, y) at a node: a von Kármán shaft's stiffening";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let (x, y) = at.pair()?;
        at.finite(self.coefficient, "coefficient")?;
        Ok(Box::new(crate::elements::Polynomial::isotropic_cubic(
            x,
            y,
            self.coefficient,
        )))
    }
}
