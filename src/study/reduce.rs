//! `[model] reduce = { method, modes, boundary, speed }` on `rotor` and `ross` models: the
//! rotor's dynamics analyses (harmonic balance, the time domain, equilibria and limit cycles
//! on films) run on its Craig–Bampton, Guyan or modal-truncation reduction
//! ([`crate::reduce`]); the nonlinear elements and point loads stay on the kept boundary DOFs.

use super::composed::DofMap;
use super::error::{Source, StudyError};
use super::schema::DofRef;
use crate::fe::Rotor;
use crate::models::on_boundary::{attached_dofs, loads_on_boundary, on_boundary};
use crate::models::{Loads, MechanicalModel};
use crate::path;
use crate::reduce::{Method, ReduceError, ReducedRotor};
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// `reduce = { … }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReduceSpec {
    /// `craig_bampton` (default), `guyan` or `modal_truncation`.
    pub method: Option<String>,
    /// Fixed-interface (Craig–Bampton) or free (modal truncation) modes kept.
    pub modes: Option<usize>,
    /// The DOFs kept physical (labels or indices); default: those the nonlinear elements and
    /// the point loads act on.
    pub boundary: Option<Vec<DofRef>>,
    /// The speed [rad/s] whose bearing stiffness the basis is built with (default 0).
    pub speed: Option<f64>,
}

/// Most reduced coordinates (the reduced model's matrices are dense).
pub const MAX_REDUCED: usize = 3000;

/// The method `spec.method` names (default Craig–Bampton).
fn method(src: &Source<'_>, spec: &ReduceSpec) -> Result<Method, StudyError> {
    let Some(name) = &spec.method else {
        return Ok(Method::CraigBampton);
    };
    Method::ALL
        .into_iter()
        .find(|m| m.label() == name)
        .ok_or_else(|| {
            let names: Vec<String> = Method::ALL
                .iter()
                .map(|m| format!("\"{}\"", m.label()))
                .collect();
            src.at(
                &path!["model", "reduce", "method"],
                format!(
                    "unknown method `{name}`; expected one of {}",
                    names.join(", ")
                ),
            )
        })
}

/// The reduction of `rotor` that `spec` asks for, keeping the DOFs of `elements` and
/// `loads` (checked against an explicit boundary).
pub fn reduction(
    src: &Source<'_>,
    spec: &ReduceSpec,
    rotor: &Rotor,
    elements: &[Box<dyn LocalNonlinearity>],
    loads: &Loads,
) -> Result<ReducedRotor, StudyError> {
    let at = |k: &str| path!["model", "reduce", k].to_vec();
    let method = method(src, spec)?;
    let map = DofMap::rotor(rotor);
    let labels = rotor.dof_labels();
    let needed = attached_dofs(elements, loads);
    let boundary = match (&spec.boundary, method) {
        (Some(_), Method::ModalTruncation) => {
            return Err(src.at(
                &at("boundary"),
                "modal truncation keeps no physical DOF; expected no `boundary` (or method \
                 \"craig_bampton\" or \"guyan\")",
            ))
        }
        (_, Method::ModalTruncation) => {
            if let Some(&d) = needed.first() {
                return Err(src.at(
                    &at("method"),
                    format!(
                        "modal truncation keeps no physical DOF, but a nonlinear element or a \
                         load acts on `{}`; expected method \"craig_bampton\" or \"guyan\"",
                        labels[d]
                    ),
                ));
            }
            Vec::new()
        }
        (Some(list), _) => {
            let mut b = Vec::with_capacity(list.len());
            for (i, r) in list.iter().enumerate() {
                let key = path!["model", "reduce", "boundary", i];
                let d = map.dof(src, r, &key)?;
                if b.contains(&d) {
                    return Err(src.at(&key, format!("`{}` is listed twice", labels[d])));
                }
                b.push(d);
            }
            if let Some(&d) = needed.iter().find(|d| !b.contains(d)) {
                return Err(src.at(
                    &at("boundary"),
                    format!(
                        "a nonlinear element or a load acts on `{}`; expected it in the \
                         boundary (the DOFs the reduction keeps physical)",
                        labels[d]
                    ),
                ));
            }
            b
        }
        (None, _) => needed,
    };
    let modes = match method {
        Method::Guyan => {
            if spec.modes.is_some_and(|m| m > 0) {
                return Err(src.at(
                    &at("modes"),
                    "Guyan reduction keeps no modes; expected method \"craig_bampton\" for \
                     fixed-interface modes",
                ));
            }
            0
        }
        _ => spec.modes.ok_or_else(|| {
            src.at(
                &path!["model", "reduce"],
                format!(
                    "expected `modes = k`, the number of {} modes kept",
                    if method == Method::CraigBampton {
                        "fixed-interface"
                    } else {
                        "free"
                    }
                ),
            )
        })?,
    };
    if boundary.len() + modes > MAX_REDUCED {
        return Err(src.at(
            &at(if spec.modes.is_some() {
                "modes"
            } else {
                "boundary"
            }),
            format!(
                "expected at most {MAX_REDUCED} reduced coordinates, found {} boundary DOFs + \
                 {modes} modes",
                boundary.len()
            ),
        ));
    }
    let speed = spec.speed.unwrap_or(0.0);
    if !speed.is_finite() || speed < 0.0 {
        return Err(src.at(
            &at("speed"),
            format!("expected a reference speed ≥ 0 rad/s, found {speed}"),
        ));
    }
    ReducedRotor::new(rotor, method, &boundary, modes, speed).map_err(|e| {
        let key = match e {
            ReduceError::TooManyModes { .. } => at("modes"),
            ReduceError::Empty if spec.boundary.is_none() && spec.modes.is_none() => {
                path!["model", "reduce"].to_vec()
            }
            ReduceError::Empty => at(if spec.modes.is_some() {
                "modes"
            } else {
                "boundary"
            }),
            ReduceError::FreeInterior if spec.boundary.is_some() => at("boundary"),
            _ => path!["model", "reduce"].to_vec(),
        };
        let hint = match e {
            ReduceError::Empty => {
                "; expected `modes` ≥ 1 or nonlinear elements and loads whose DOFs to keep"
            }
            _ => "",
        };
        src.at(&key, format!("{e}{hint}"))
    })
}

/// The composed model on `reduced`: the elements and loads moved onto its coordinates (their
/// DOFs are in the boundary, checked by [`reduction`]).
pub fn compose(
    reduced: ReducedRotor,
    elements: Vec<Box<dyn LocalNonlinearity>>,
    loads: &Loads,
) -> MechanicalModel {
    let loads = loads_on_boundary(&reduced, loads).expect("load DOFs are in the boundary");
    let elements = on_boundary(&reduced, elements).expect("element DOFs are in the boundary");
    MechanicalModel::reduced(reduced, 0.0, elements, loads)
}
