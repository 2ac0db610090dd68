//! `[model] kind = "ross"`: a rotor read from a file saved by ROSS (`Rotor.save`), converted
//! element for element by [`crate::fe::ross::load`]. The path is relative to the study file's
//! folder (to the current directory for study text without a file); errors inside the ROSS
//! file are reported at that file's line:column.

use super::error::{Source, StudyError};
use crate::fe::Rotor;
use crate::path;
use serde::Deserialize;
use std::path::Path;

/// `[model] kind = "ross", file = "…"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RossSpec {
    /// The ROSS rotor file (TOML), relative to the study file's folder.
    pub file: String,
    /// DOFs per node: `"lateral"` (default) or `"lateral_axial_torsional"` (ROSS's 6 DOF
    /// per node; the bearings' `kzz`, `czz` are kept).
    pub dofs: Option<String>,
    /// The dynamics analyses' reduction (`reduce = { method, modes, boundary, speed }`).
    pub reduce: Option<super::reduce::ReduceSpec>,
    /// Nonlinear elements and loads (`nonlinear = [...]`, `loads = [...]`).
    #[serde(skip)]
    pub attached: super::composed::Attached,
}

/// Reads and converts the ROSS file; `dir` is the study file's folder (`None`: the current
/// directory).
pub fn build(src: &Source<'_>, spec: &RossSpec, dir: Option<&Path>) -> Result<Rotor, StudyError> {
    let dofs = super::rotor::dof_set(src, &spec.dofs, &path!["model", "dofs"])?;
    let path = match dir {
        Some(d) => d.join(&spec.file),
        None => Path::new(&spec.file).to_path_buf(),
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        src.at(
            &path!["model", "file"],
            format!(
                "cannot read the ROSS file `{}`: {e} (expected a path relative to the study \
                 file's folder)",
                path.display()
            ),
        )
    })?;
    crate::fe::ross::load_with(&path.display().to_string(), &text, dofs).map_err(|e| StudyError {
        file: e.file,
        line: e.line,
        col: e.col,
        message: e.message,
    })
}
