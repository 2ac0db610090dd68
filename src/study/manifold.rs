//! `kind = "invariant_manifold"`: the invariant manifold of a linear mode, expanded to an
//! order ([`crate::nnm::manifold`], `method = "asymptotic"`) or by the nonlinear Galerkin
//! method to large amplitude ([`crate::nnm::galerkin`], `method = "galerkin"`), and its
//! one-DOF reduced-order model ([`crate::nnm::reduced_model`]): backbone and decay rate over
//! the amplitude, the orbit of every DOF, and the forced response when the model carries a
//! harmonic load.

use super::error::{Source, StudyError};
use super::output::{OutputError, Staged};
use super::schema::AnalysisSpec;
use crate::harmonic::response::ResponseCurve;
use crate::models::MechanicalModel;
use crate::nnm::galerkin::{galerkin, GalerkinOptions};
use crate::nnm::manifold::{expand, ManifoldError, Style};
use crate::nnm::reduced_model::{
    reduced_model, InvariantManifold, Overlay, OverlayPoint, RomOptions, SCHEMA_VERSION,
};
use crate::path;
use crate::system::{ParamId, SecondOrderSystem, Status};
use serde::Deserialize;

/// The largest model the dense expansion takes (one complex LU of 2n + 2 per monomial);
/// reduce larger ones first (`[model] reduce`).
pub const MAX_MANIFOLD_DOFS: usize = 400;

/// The largest Galerkin system N (2n(2H + 1) + 2) solved densely (a 4000² LU, 0.13 GB,
/// about a second a Newton step).
pub const MAX_GALERKIN_UNKNOWNS: usize = 4000;

/// The largest number of backbone points.
pub const MAX_POINTS: usize = 100_000;

/// Keys of `invariant_manifold`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifoldSpec {
    /// The master mode, 1 = the lowest frequency (default 1).
    #[serde(default = "first")]
    pub mode: usize,
    /// `asymptotic` (default) or `galerkin`.
    pub method: Option<String>,
    /// Order of the asymptotic expansion (default 5).
    pub order: Option<usize>,
    /// Highest harmonic of the Galerkin manifold (default 9).
    pub harmonics: Option<usize>,
    /// Chebyshev amplitudes of the Galerkin manifold (default 12).
    pub nodes: Option<usize>,
    /// Force samples per period of the Galerkin manifold (default 4(H + 1)).
    pub samples: Option<usize>,
    /// Largest normal-form amplitude ρ [m] (ρ is the phase DOF's amplitude to first order).
    pub amplitude: f64,
    /// Backbone points from ρ/points to ρ (default 100).
    #[serde(default = "default_points")]
    pub points: usize,
    /// Spin speed Ω of a rotor [rad/s] (default: the model's).
    pub speed: Option<f64>,
    /// DOF of the `amplitude` column and of the forced response (default: the master shape's
    /// largest).
    pub response_dof: Option<usize>,
    /// Name of an earlier `frf` of this study drawn under the reduced model's forced response.
    pub overlay: Option<String>,
}

impl ManifoldSpec {
    fn by_galerkin(&self) -> bool {
        self.method.as_deref() == Some("galerkin")
    }
    fn order(&self) -> usize {
        self.order.unwrap_or(5)
    }
    fn galerkin(&self) -> GalerkinOptions {
        let d = GalerkinOptions::default();
        GalerkinOptions {
            harmonics: self.harmonics.unwrap_or(d.harmonics),
            nodes: self.nodes.unwrap_or(d.nodes),
            samples: self.samples.unwrap_or(d.samples),
        }
    }
}

fn first() -> usize {
    1
}
fn default_points() -> usize {
    100
}

/// Whether `model` carries a static (harmonic 0) load.
fn statically_loaded(model: &MechanicalModel) -> bool {
    model
        .forcing()
        .iter()
        .any(|h| h.harmonic == 0 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0))
}

/// Checks `analysis[i]`: the method's keys and bounds, a mode the model has, no internal
/// resonance up to the order (asymptotic), a finite amplitude and bounded points, an earlier
/// `frf` to overlay.
pub(super) fn validate(
    src: &Source<'_>,
    i: usize,
    s: &ManifoldSpec,
    model: &MechanicalModel,
    before: &[AnalysisSpec],
) -> Result<(), StudyError> {
    let at = |k: &str| path!["analysis", i, k];
    let n = model.ndof();
    let galerkin = match s.method.as_deref() {
        None | Some("asymptotic") => false,
        Some("galerkin") => true,
        Some(m) => {
            return Err(src.at(
                &at("method"),
                format!("expected `asymptotic` or `galerkin`, found `{m}`"),
            ))
        }
    };
    let foreign: &[(&str, bool)] = if galerkin {
        &[("order", s.order.is_some())]
    } else {
        &[
            ("harmonics", s.harmonics.is_some()),
            ("nodes", s.nodes.is_some()),
            ("samples", s.samples.is_some()),
        ]
    };
    if let Some((key, _)) = foreign.iter().find(|(_, given)| *given) {
        let msg = if galerkin {
            "`order` is the asymptotic expansion's; the Galerkin manifold takes `harmonics`, \
             `nodes` and `samples`"
        } else {
            "`harmonics`, `nodes` and `samples` are the Galerkin manifold's; expected `method = \
             \"galerkin\"` with them"
        };
        return Err(src.at(&at(key), msg));
    }
    if n > MAX_MANIFOLD_DOFS {
        return Err(src.at(
            &at("kind"),
            format!(
                "the manifold is computed densely: expected at most {MAX_MANIFOLD_DOFS} DOFs, \
                 the model has {n}; reduce it first (`[model] reduce = {{ method = \
                 \"craig_bampton\", … }}`)"
            ),
        ));
    }
    let higher = model
        .forcing()
        .iter()
        .any(|h| h.harmonic > 1 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0));
    if higher || (!galerkin && statically_loaded(model)) {
        return Err(src.at(
            &at("kind"),
            if galerkin {
                "the forced response takes a load at the excitation frequency; expected no \
                 higher-harmonic load"
            } else {
                "the expansion grows from the unloaded equilibrium q = 0 and its forced \
                 response takes a load at the excitation frequency; expected no static or \
                 higher-harmonic load (`method = \"galerkin\"` grows from the static \
                 equilibrium)"
            },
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
    if let Some(w) = s.speed {
        super::resolve::finite(src, w, &at("speed"))?;
        if !model.has_speed() {
            return Err(src.at(
                &at("speed"),
                "this model does not spin; expected no `speed`",
            ));
        }
        if w < 0.0 {
            return Err(src.at(&at("speed"), "expected a speed ≥ 0 [rad/s]"));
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
    if galerkin {
        let g = s.galerkin();
        let bounded = |key: &str, v: usize, lo: usize, hi: usize| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(src.at(&at(key), format!("expected {lo} to {hi}, found {v}")))
            }
        };
        bounded("harmonics", g.harmonics, 1, 64)?;
        bounded("nodes", g.nodes, 2, 64)?;
        if let Some(l) = s.samples {
            bounded("samples", l, 2 * g.harmonics + 1, 4096)?;
        }
        let unknowns = g.nodes * (2 * n * (2 * g.harmonics + 1) + 2);
        if unknowns > MAX_GALERKIN_UNKNOWNS {
            return Err(src.at(
                &at("harmonics"),
                format!(
                    "{} amplitudes × (2 × {n} DOFs × {} coefficients + 2) = {unknowns} unknowns, \
                     solved densely; expected at most {MAX_GALERKIN_UNKNOWNS} (fewer `harmonics` \
                     or `nodes`, or a reduced model)",
                    g.nodes,
                    2 * g.harmonics + 1
                ),
            ));
        }
        if s.mode == 0 || s.mode > n {
            return Err(src.at(
                &at("mode"),
                format!("expected a mode between 1 and {n}, found {}", s.mode),
            ));
        }
        return Ok(());
    }
    expand(model, s.mode, s.order(), Style::NormalForm).map_err(|e| match e {
        ManifoldError::NotPolynomial(_) => src.at(
            &at("kind"),
            format!(
                "{e}: expected only `cubic_spring` and `polynomial_spring` elements (or `method \
                 = \"galerkin\"`)"
            ),
        ),
        ManifoldError::Order(_) => src.at(&at("order"), e.to_string()),
        _ => src.at(&at("mode"), e.to_string()),
    })?;
    Ok(())
}

/// Runs `analysis`: the manifold, the reduced model, its CSV (`rho`, `frequency`,
/// `decay_rate`, `damping_ratio`, `amplitude`, `energy`, `amp_<dof>`), JSON and plot.
pub(super) fn run(
    model: &MechanicalModel,
    s: &ManifoldSpec,
    out: &mut Staged,
    earlier: &super::run_time::Earlier,
) -> Result<(Status, Vec<super::run::SummaryEvent>), OutputError> {
    let mut model = model.clone();
    if let Some(w) = s.speed {
        model.set_param(&ParamId("speed".into()), w);
    }
    let names: Vec<String> = model
        .coordinate_names()
        .unwrap_or_else(|| (0..model.ndof()).map(|d| d.to_string()).collect());
    let forced = model.synchronous_omega().is_none();
    let opts = |phase_dof: usize, about_origin: bool| {
        let dof = s.response_dof.unwrap_or(phase_dof);
        RomOptions {
            rho_max: s.amplitude,
            points: s.points,
            response_dof: dof,
            response_label: names[dof].clone(),
            forced,
            about_origin,
        }
    };
    let mut rom = if s.by_galerkin() {
        let q0 = if statically_loaded(&model) {
            crate::modal::equilibrium::static_equilibrium(&mut model)
        } else {
            Some(vec![0.0; model.ndof()])
        };
        let origin = q0.as_ref().is_some_and(|q| q.iter().all(|&v| v == 0.0));
        match q0.map(|q| galerkin(&model, s.mode, s.amplitude, Some(&q), &s.galerkin())) {
            Some(Ok(g)) => {
                // The manifold may end short of the asked amplitude (its status says so).
                let o = RomOptions {
                    rho_max: g.rho_max(),
                    ..opts(g.phase_dof, origin)
                };
                reduced_model(&model, &g, &o)
            }
            Some(Err(_)) => failed(s, "galerkin", Status::StartFailed { residual: None }),
            None => failed(s, "galerkin", Status::NoEquilibrium { at: 0.0 }),
        }
    } else {
        let e = expand(&model, s.mode, s.order(), Style::NormalForm).expect("checked by resolve");
        reduced_model(&model, &e, &opts(e.phase_dof, true))
    };
    rom.overlay = s
        .overlay
        .as_ref()
        .and_then(|o| earlier.iter().find(|(n, _)| n == o))
        .map(|(name, c)| overlay(name, c, rom.response_dof));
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

/// The empty result of a manifold that could not start.
fn failed(s: &ManifoldSpec, method: &str, status: Status) -> InvariantManifold {
    InvariantManifold {
        schema_version: SCHEMA_VERSION,
        kind: "invariant_manifold".into(),
        method: method.into(),
        order: s.galerkin().harmonics,
        mode: s.mode,
        eigenvalue: [f64::NAN, f64::NAN],
        phase_dof: 0,
        response_dof: s.response_dof.unwrap_or(0),
        response_label: String::new(),
        normal_form: Vec::new(),
        points: Vec::new(),
        forcing: None,
        forced: Vec::new(),
        folds: Vec::new(),
        overlay: None,
        status,
    }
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
