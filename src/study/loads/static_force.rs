//! `static`: a constant force at a DOF (a mean, 0th-harmonic term).

use super::{LoadKind, LoadSite};
use crate::models::Load;
use crate::study::schema::DofRef;
use crate::study::StudyError;
use serde::Deserialize;

/// Keys of `static`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Static {
    /// The loaded DOF.
    pub dof: DofRef,
    /// Force [N].
    pub force: f64,
}

impl LoadKind for Static {
    const NAME: &'static str = "static";
    const SUMMARY: &'static str = "a constant force at a DOF";
    fn build(&self, at: &mut LoadSite<'_, '_>) -> Result<Load, StudyError> {
        let dof = at.map.dof(at.src, &self.dof, &at.key("dof"))?;
        at.finite(self.force, "force")?;
        let mut f = vec![0.0; at.map.len()];
        f[dof] = self.force;
        Ok(Load::Static(f))
    }
}
