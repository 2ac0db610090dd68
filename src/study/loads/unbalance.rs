//! `unbalance`: m·e [kg·m] at a node (or an x–y DOF pair), its force turning with the rotor:
//! m e Ω² in steady state, with the Ω̇ terms in the time domain.

use super::{LoadKind, LoadSite};
use crate::models::Load;
use crate::study::schema::DofRef;
use crate::study::StudyError;
use serde::Deserialize;

/// Keys of `unbalance`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unbalance {
    /// Rotor node.
    pub node: Option<usize>,
    /// The x–y DOF pair (matrix models).
    #[serde(default, deserialize_with = "crate::study::fixed::exact_opt")]
    pub dofs: Option<[DofRef; 2]>,
    /// m e [kg·m], ≥ 0.
    pub magnitude: f64,
    /// Phase [rad] (default 0).
    #[serde(default)]
    pub phase: f64,
}

impl LoadKind for Unbalance {
    const NAME: &'static str = "unbalance";
    const SUMMARY: &'static str = "m·e [kg·m] at a node, turning with the rotor (ω = Ω)";
    fn build(&self, at: &mut LoadSite<'_, '_>) -> Result<Load, StudyError> {
        let dofs = self.dofs.as_ref().map(|d| &d[..]);
        let (x, y) = at.map.pair(at.src, self.node, dofs, &at.table())?;
        at.non_negative(self.magnitude, "magnitude", "an unbalance m·e [kg·m]")?;
        at.finite(self.phase, "phase")?;
        Ok(Load::Unbalance {
            x,
            y,
            magnitude: self.magnitude,
            phase: self.phase,
        })
    }
}
