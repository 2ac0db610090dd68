//! `gravity`: an acceleration [g_x, g_y] on all the mass of a rotor, its consistent load
//! M·r·g (r the rigid translation).

use super::{LoadKind, LoadSite};
use crate::fe::rotor::Dof;
use crate::models::Load;
use crate::study::StudyError;
use serde::Deserialize;

/// Keys of `gravity`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gravity {
    /// [g_x, g_y] [m/s²], e.g. [0.0, -9.81].
    #[serde(deserialize_with = "crate::study::fixed::exact")]
    pub acceleration: [f64; 2],
}

impl LoadKind for Gravity {
    const NAME: &'static str = "gravity";
    const SUMMARY: &'static str = "acceleration [g_x, g_y] on all the mass (consistent M·r·g)";
    fn build(&self, at: &mut LoadSite<'_, '_>) -> Result<Load, StudyError> {
        let Some(rotor) = at.map.of_rotor() else {
            return Err(at.error(
                "kind",
                "gravity acts on a rotor's translations; on a matrix model give the \
                 weight as `{ kind = \"static\", dof = i, force = … }` loads",
            ));
        };
        for (i, &a) in self.acceleration.iter().enumerate() {
            crate::study::resolve::finite(at.src, a, &at.entry("acceleration", i))?;
        }
        let n = at.map.len();
        let mut r = vec![0.0; n];
        for node in 0..rotor.nodes() {
            r[rotor.dof(node, Dof::X)] = self.acceleration[0];
            r[rotor.dof(node, Dof::Y)] = self.acceleration[1];
        }
        let m = at.mass();
        let f = (0..n)
            .map(|i| (0..n).map(|j| m[(i, j)] * r[j]).sum())
            .collect();
        Ok(Load::Static(f))
    }
}
