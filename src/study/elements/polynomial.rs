//! `polynomial`: f_a = Σ_z C[a][z] Π_b q_b^E[z][b] over any DOFs (NLvib's polynomial
//! stiffness).

use super::{ElementKind, Placement};
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `polynomial`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polynomial {
    /// E[z][b]: exponent of DOF b in monomial z.
    pub exponents: Vec<Vec<u32>>,
    /// C[a][z]: coefficient of monomial z in the force on DOF a.
    pub coefficients: Vec<Vec<f64>>,
}

impl ElementKind for Polynomial {
    const NAME: &'static str = "polynomial";
    const SUMMARY: &'static str =
        "f_a = Σ_z C[a][z] Π_b q_b^E[z][b] over any DOFs (NLvib's polynomial stiffness)";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let dofs = at.dof_list()?;
        for (a, row) in self.coefficients.iter().enumerate() {
            for (z, &c) in row.iter().enumerate() {
                let path = crate::path!["model", "nonlinear", at.index(), "coefficients", a, z];
                crate::study::resolve::finite(at.src, c, &path)?;
            }
        }
        if self.exponents.iter().flatten().any(|&x| x > 16) {
            return Err(at.error("exponents", "expected exponents ≤ 16"));
        }
        let element = crate::elements::Polynomial::new(
            dofs,
            self.exponents.clone(),
            self.coefficients.clone(),
        )
        .map_err(|m| at.src.at(&at.table(), format!("expected {m}")))?;
        Ok(Box::new(element))
    }
}
