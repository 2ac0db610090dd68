//! `kind = "invariant_manifold"`: the invariant manifold of a linear mode expanded to an
//! order ([`crate::nnm::manifold`]) and its one-DOF reduced-order model
//! ([`crate::nnm::reduced_model`]): backbone and decay rate over the amplitude, the orbit of
//! every DOF, and the forced response when the model carries a harmonic load.

use super::error::{Source, StudyError};
use super::output::{OutputError, Staged};
use super::schema::AnalysisSpec;
use crate::harmonic::response::ResponseCurve;
use crate::models::MechanicalModel;
use crate::nnm::manifold::{expand, ManifoldError, Style};
use crate::nnm::reduced_model::{reduced_model, Overlay, OverlayPoint};
use crate::path;
use crate::system::{SecondOrderSystem, Status};
use serde::Deserialize;

/// The largest model the dense expansion takes (one complex LU of 2n + 2 per monomial);
/// reduce larger ones first (`[model] reduce`).
pub const MAX_MANIFOLD_DOFS: usize = 400;

/// The largest number of backbone points.
pub const MAX_POINTS: usize = 100_000;

/// Keys of `invariant_manifold`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifoldSpec {
    /// The master mode, 1 = the lowest frequency (default 1).
    #[serde(default = "first")]
    pub mode: usize,
    /// Order of the expansion (default 5).
    #[serde(default = "default_order")]
    pub order: usize,
    /// Largest normal-form amplitude ρ [m] (ρ is the phase DOF's amplitude to first order).
    pub amplitude: f64,
    /// Backbone points from ρ/points to ρ (default 100).
    #[serde(default = "default_points")]
    pub points: usize,
    /// `asymptotic` (the only method so far).
    pub method: Option<String>,
    /// DOF of the `amplitude` column and of the forced response (default: the master shape's
    /// largest).
    pub response_dof: Option<usize>,
    /// Name of an earlier `frf` of this study drawn under the reduced model's forced response.
    pub overlay: Option<String>,
}

fn first() -> usize {
    1
}
fn default_order() -> usize {
    5
}
fn default_points() -> usize {
    100
}

/// Checks `analysis[i]`: a model the expansion takes, a mode it has, no internal resonance
/// up to the order, a finite amplitude and bounded points, an earlier `frf` to overlay.
pub(super) fn validate(
    src: &Source<'_>,
    i: usize,
    s: &ManifoldSpec,
    model: &MechanicalModel,
    before: &[AnalysisSpec],
) -> Result<(), StudyError> {
    let at = |k: &str| path!["analysis", i, k];
    let n = model.ndof();
    if let Some(m) = &s.method {
        if m != "asymptotic" {
            return Err(src.at(&at("method"), format!("expected `asymptotic`, found `{m}`")));
        }
    }
    if n > MAX_MANIFOLD_DOFS {
        return Err(src.at(
            &at("kind"),
            format!(
                "the expansion is dense: expected at most {MAX_MANIFOLD_DOFS} DOFs, the model has \
                 {n}; reduce it first (`[model] reduce = {{ method = \"craig_bampton\", … }}`)"
            ),
        ));
    }
    let statics = model
        .forcing()
        .iter()
        .any(|h| h.harmonic != 1 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0));
    if statics {
        return Err(src.at(
            &at("kind"),
            "the manifold grows from the unloaded equilibrium q = 0 and its forced response takes \
             a load at the excitation frequency; expected no static or higher-harmonic load",
        ));
    }
    super::resolve::finite(src, s.amplitude, &at("amplitude"))?;
    if s.amplitude <= 0.0 {
        return Err(src.at(&at("amplitude"), "expected an amplitude > 0 [m]"));
    }
    if s.points == 0 || s.points > MAX_POINTS {
        return Err(src.at(
            &at("points"),
            format!("expected 1 to {MAX_POINTS} points, found {}", s.points),
        ));
    }
    if let Some(d) = s.response_dof {
        if d >= n {
            return Err(src.at(
                &at("response_dof"),
                format!("DOF {d} does not exist; expected 0..{}", n - 1),
            ));
        }
    }
    if let Some(o) = &s.overlay {
        let frf = before
            .iter()
            .any(|b| b.name() == o && matches!(b.kind, super::schema::AnalysisKind::Frf(_)));
        if !frf {
            return Err(src.at(
                &at("overlay"),
                "expected the name of an earlier `frf` analysis of this study",
            ));
        }
    }
    expand(model, s.mode, s.order, Style::NormalForm).map_err(|e| match e {
        ManifoldError::NotPolynomial(_) => src.at(
            &at("kind"),
            format!("{e}: expected only `cubic_spring` and `polynomial_spring` elements"),
        ),
        ManifoldError::Order(_) => src.at(&at("order"), e.to_string()),
        _ => src.at(&at("mode"), e.to_string()),
    })?;
    Ok(())
}

/// Runs `analysis`: the expansion, the reduced model, its CSV (`rho`, `frequency`,
/// `decay_rate`, `damping_ratio`, `amplitude`, `energy`, `amp_<dof>`), JSON and plot.
pub(super) fn run(
    model: &MechanicalModel,
    s: &ManifoldSpec,
    out: &mut Staged,
    earlier: &super::run_time::Earlier,
) -> Result<(Status, Vec<super::run::SummaryEvent>), OutputError> {
    let e = expand(model, s.mode, s.order, Style::NormalForm).expect("checked by resolve");
    let names: Vec<String> = model
        .coordinate_names()
        .unwrap_or_else(|| (0..model.ndof()).map(|d| d.to_string()).collect());
    let dof = s.response_dof.unwrap_or(e.phase_dof);
    let mut rom = reduced_model(model, &e, s.amplitude, s.points, dof, names[dof].clone());
    rom.overlay = s
        .overlay
        .as_ref()
        .and_then(|o| earlier.iter().find(|(n, _)| n == o))
        .map(|(name, c)| overlay(name, c, dof));
    let mut csv = String::from("rho,frequency,decay_rate,damping_ratio,amplitude,energy");
    for name in &names {
        csv.push_str(&format!(",amp_{name}"));
    }
    csv.push('\n');
    for p in &rom.points {
        csv.push_str(&format!(
            "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
            p.rho, p.frequency, p.decay_rate, p.damping_ratio, p.amplitude, p.energy
        ));
        for v in &p.amplitudes {
            csv.push_str(&format!(",{v:.12e}"));
        }
        csv.push('\n');
    }
    out.write("csv", csv.as_bytes())?;
    out.json(&rom)?;
    out.render(|p| crate::plot::invariant_manifold(&rom, p))?;
    let folds = rom
        .folds
        .iter()
        .map(|p| super::run::SummaryEvent {
            kind: "fold".into(),
            parameter: p.omega,
            amplitude: p.amplitude,
            omega: None,
        })
        .collect();
    Ok((rom.status.clone(), folds))
}

/// The points of an earlier `frf` at `dof` (its `amplitudes` entry when it wrote that DOF,
/// else its own response amplitude).
fn overlay(name: &str, c: &ResponseCurve, dof: usize) -> Overlay {
    let column = match &c.dofs {
        Some(d) => d.iter().position(|&x| x == dof),
        None => (dof < c.ndof).then_some(dof),
    };
    Overlay {
        analysis: name.to_string(),
        points: c
            .points
            .iter()
            .map(|p| OverlayPoint {
                omega: p.parameter,
                amplitude: column
                    .and_then(|j| p.amplitudes.get(j).copied())
                    .unwrap_or(p.amplitude),
                stable: p.stable,
            })
            .collect(),
    }
}
