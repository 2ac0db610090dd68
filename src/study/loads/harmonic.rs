//! `harmonic`: amplitude · cos(order · ω t + phase) at a DOF.

use super::{LoadKind, LoadSite};
use crate::models::Load;
use crate::study::schema::DofRef;
use crate::study::StudyError;
use serde::Deserialize;

/// Keys of `harmonic`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// The loaded DOF.
    pub dof: DofRef,
    /// Amplitude [N].
    pub amplitude: f64,
    /// Phase [rad] (default 0).
    #[serde(default)]
    pub phase: f64,
    /// Harmonic of ω (default 1).
    #[serde(default = "first")]
    pub order: usize,
}

fn first() -> usize {
    1
}

impl LoadKind for Harmonic {
    const NAME: &'static str = "harmonic";
    const SUMMARY: &'static str = "amplitude·cos(order·ω t + phase) at a DOF";
    fn build(&self, at: &mut LoadSite<'_, '_>) -> Result<Load, StudyError> {
        let dof = at.map.dof(at.src, &self.dof, &at.key("dof"))?;
        at.finite(self.amplitude, "amplitude")?;
        at.finite(self.phase, "phase")?;
        if !(1..=64).contains(&self.order) {
            return Err(at.error(
                "order",
                format!(
                    "expected a harmonic order 1..=64 of ω, found {}",
                    self.order
                ),
            ));
        }
        Ok(Load::Harmonic {
            dof,
            amplitude: self.amplitude,
            phase: self.phase,
            order: self.order,
        })
    }
}
