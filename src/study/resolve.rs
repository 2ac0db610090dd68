//! Parse and validate a study file into a plain, checked configuration. Nothing runs and
//! nothing is written until this has succeeded for the whole file.

use super::dynamics::Model;
use super::error::{Seg, Source, StudyError};
use super::schema::{AnalysisKind, AnalysisSpec, ModelSpec};
use crate::models::spatial_pendulum::SpatialPendulum;
use crate::models::thin_walled_beam::ThinWalledBeam;
use crate::models::{duffing, MechanicalModel};
use crate::path;
use crate::system::{ParamId, SecondOrderSystem};
use faer::Mat;

/// A study that passed every check.
pub struct Study {
    /// The study name (a plain file name).
    pub name: String,
    /// The model.
    pub model: super::dynamics::Model,
    /// The analyses in file order.
    pub analyses: Vec<AnalysisSpec>,
}

/// Reads, parses and validates a study file.
pub fn load(path: &std::path::Path) -> Result<Study, StudyError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| StudyError {
        file: file.clone(),
        line: 1,
        col: 1,
        message: format!("cannot read the study file: {e}"),
    })?;
    resolve_in(&file, &text, path.parent())
}

/// Parses and validates study-file text (`file` names it in messages); files the study refers
/// to (`kind = "ross"`) are relative to the current directory.
pub fn resolve(file: &str, text: &str) -> Result<Study, StudyError> {
    resolve_in(file, text, None)
}

/// [`resolve`] with the folder that files named in the study are relative to (`None`: the
/// current directory).
pub fn resolve_in(
    file: &str,
    text: &str,
    dir: Option<&std::path::Path>,
) -> Result<Study, StudyError> {
    let src = Source::new(file, text)?;
    let spec = super::schema::parse(&src)?;
    validate_name(&src, &spec.name, &path!["name"], "study name")?;
    let model = match &spec.model {
        ModelSpec::Rotor(r) => {
            let rotating_frame = spec.analysis.iter().any(|a| {
                matches!(
                    &a.kind,
                    AnalysisKind::Rotor(super::rotor_analyses::RotorAnalysis::StabilityMap(_))
                )
            });
            let mut m = super::rotor::build(&src, r, rotating_frame)?;
            (m.dynamic, m.reduction) = compose_rotor(
                &src,
                &m.rotor,
                &r.attached,
                r.reduce.as_ref(),
                &spec.analysis,
            )?;
            Model::Rotor(m)
        }
        ModelSpec::Ross(r) => {
            let rotor = super::ross::build(&src, r, dir)?;
            let (dynamic, reduction) =
                compose_rotor(&src, &rotor, &r.attached, r.reduce.as_ref(), &spec.analysis)?;
            Model::Rotor(super::rotor::RotorModel {
                rotor,
                rotating: Err("a rotor read from a ROSS file has no asymmetric sections".into()),
                asymmetric: false,
                loss_factors: None,
                dynamic,
                reduction,
            })
        }
        other => build_model(&src, other)?,
    };
    let mut spec = spec;
    resolve_response_dofs(&src, &mut spec, &model)?;
    let mut names: Vec<&str> = Vec::new();
    for (i, a) in spec.analysis.iter().enumerate() {
        validate_name(
            &src,
            a.name(),
            &path!["analysis", i, "name"],
            "analysis name",
        )?;
        if let (Model::Rotor(r), AnalysisKind::Rotor(k)) = (&model, &a.kind) {
            super::rotor_analyses::validate(&src, i, k, r)?;
        } else if let AnalysisKind::Rotor(_) = &a.kind {
            return Err(src.at(
                &path!["analysis", i, "kind"],
                format!(
                    "`{}` analyses a finite-element rotor; expected `[model] kind = \"rotor\"`",
                    a.kind()
                ),
            ));
        } else if a.on_matrix() {
            let Some(m) = model.matrix() else {
                return Err(src.at(
                    &path!["analysis", i, "kind"],
                    format!(
                        "`{}` works on matrix models; a `{}` model takes the time-domain \
                         analyses",
                        a.kind(),
                        model.kind()
                    ),
                ));
            };
            if let AnalysisKind::Manifold(s) = &a.kind {
                super::manifold::validate(&src, i, s, m, &spec.analysis[..i])?;
            } else if matches!(model, Model::Rotor(_)) && m.loads().list.is_empty() {
                return Err(src.at(
                    &path!["analysis", i, "kind"],
                    format!(
                        "`{}` on a rotor needs something to respond to; expected \
                         `loads = [ {{ kind = \"unbalance\", node = …, magnitude = … }} ]` \
                         (or a harmonic or static load) in `[model]`",
                        a.kind()
                    ),
                ));
            } else {
                validate_analysis(&src, i, a, m, m.ndof())?;
            }
        } else {
            super::resolve_time::validate(&src, i, a, &model, &spec.analysis[..i])?;
        }
        if names.contains(&a.name()) {
            return Err(src.at(
                &path!["analysis", i, "name"],
                format!(
                    "duplicate analysis name `{}`; expected unique names",
                    a.name()
                ),
            ));
        }
        names.push(a.name());
    }
    if spec.analysis.is_empty() {
        return Err(src.at(&[], "expected at least one [[analysis]] table"));
    }
    complete_reported_dofs(&mut spec.analysis, &model);
    Ok(Study {
        name: spec.name,
        model,
        analyses: spec.analysis,
    })
}

/// A plain file name: letters, digits, `_`, `-`, `.`, not starting with `.`, no separators.
fn validate_name(src: &Source<'_>, name: &str, at: &[Seg], what: &str) -> Result<(), StudyError> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
    if ok && name != "summary" {
        Ok(())
    } else {
        Err(src.at(
            at,
            format!(
                "{what} `{name}` is not a plain file name; expected letters, digits, `_`, `-` \
                 or `.` (no path separators, no leading `.`, not `summary`)"
            ),
        ))
    }
}

/// Smallest Duffing `mass` [kg] (10⁻²⁰ kg: below any resonator; 1e-308 ran forever).
pub const MIN_MASS: f64 = 1e-20;

/// A finite number, or an error at `at`.
pub(super) fn finite(src: &Source<'_>, v: f64, at: &[Seg]) -> Result<(), StudyError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(src.at(at, format!("expected a finite number, found {v}")))
    }
}

/// A square, symmetric, finite matrix of size n (n from the first matrix when `None`).
fn matrix(
    src: &Source<'_>,
    rows: &[Vec<f64>],
    key: &str,
    n: Option<usize>,
) -> Result<Mat<f64>, StudyError> {
    let size = n.unwrap_or(rows.len());
    if rows.is_empty() || rows.len() != size {
        return Err(src.at(
            &path!["model", key],
            format!(
                "expected a {size}×{size} matrix (one row per DOF), found {} rows",
                rows.len()
            ),
        ));
    }
    for (i, r) in rows.iter().enumerate() {
        if r.len() != size {
            return Err(src.at(
                &path!["model", key, i],
                format!(
                    "expected a square matrix: row {i} has {} entries, expected {size}",
                    r.len()
                ),
            ));
        }
        for (j, &v) in r.iter().enumerate() {
            finite(src, v, &path!["model", key, i, j])?;
        }
    }
    for i in 0..size {
        for j in 0..i {
            let (a, b) = (rows[i][j], rows[j][i]);
            if (a - b).abs() > 1e-12 * a.abs().max(b.abs()).max(f64::MIN_POSITIVE) {
                return Err(src.at(
                    &path!["model", key, i, j],
                    format!("expected a symmetric matrix: [{i}][{j}] = {a} but [{j}][{i}] = {b}"),
                ));
            }
        }
    }
    Ok(Mat::from_fn(size, size, |i, j| rows[i][j]))
}

fn positive_definite(m: &Mat<f64>) -> bool {
    m.llt(faer::Side::Lower).is_ok()
}

/// Resolves every analysis's `response_dof` to the model's coordinate: the default (absent)
/// is the first; on a reduced rotor a physical DOF becomes its place among the kept DOFs
/// (an error at the key if the reduction does not keep it).
fn resolve_response_dofs(
    src: &Source<'_>,
    spec: &mut super::schema::StudyFile,
    model: &Model,
) -> Result<(), StudyError> {
    use super::rotor_analyses::RotorAnalysis;
    let reduced = match model {
        Model::Rotor(r) => r
            .dynamic
            .as_ref()
            .filter(|m| m.coordinate_names().is_some()),
        _ => None,
    };
    for (i, a) in spec.analysis.iter_mut().enumerate() {
        let given = a.common.response_dof != super::schema::UNSET_DOF;
        let mut dofs: Vec<(Vec<Seg>, &mut usize)> = Vec::new();
        if given {
            dofs.push((
                path!["analysis", i, "response_dof"].to_vec(),
                &mut a.common.response_dof,
            ));
        } else {
            a.common.response_dof = 0;
        }
        match &mut a.kind {
            AnalysisKind::Rotor(RotorAnalysis::LimitCycles(l)) => dofs.extend(
                l.response_dof
                    .as_mut()
                    .map(|d| (path!["analysis", i, "response_dof"].to_vec(), d)),
            ),
            AnalysisKind::Manifold(s) => dofs.extend(
                s.response_dof
                    .as_mut()
                    .map(|d| (path!["analysis", i, "response_dof"].to_vec(), d)),
            ),
            AnalysisKind::Frf(super::schema::FrfSpec { dofs: Some(l), .. })
            | AnalysisKind::Continuation(super::schema::ContinuationSpec {
                dofs: Some(l), ..
            }) => dofs.extend(
                l.iter_mut()
                    .enumerate()
                    .map(|(j, d)| (path!["analysis", i, "dofs", j].to_vec(), d)),
            ),
            _ => {}
        }
        let (Some(m), Model::Rotor(r)) = (reduced, model) else {
            continue;
        };
        let labels = r.rotor.dof_labels();
        for (at, d) in dofs {
            if *d >= labels.len() {
                continue; // out of range: reported by the analysis's own check
            }
            *d = m.coordinate_of(*d).ok_or_else(|| {
                let kept = m.coordinate_names().unwrap_or_default();
                let kept: Vec<&str> = kept
                    .iter()
                    .map(String::as_str)
                    .filter(|l| !l.starts_with("mode"))
                    .collect();
                src.at(
                    &at,
                    format!(
                        "the reduction does not keep `{}`; expected one of its boundary DOFs \
                         ({}), or that DOF added to `model.reduce.boundary`",
                        labels[*d],
                        kept.join(", ")
                    ),
                )
            })?;
        }
    }
    Ok(())
}

/// The DOFs each `frf` and `continuation` writes: the listed ones with `response_dof` added
/// when missing; absent, every DOF, except on a rotor above [`MAX_DENSE_DOFS`] (unreduced),
/// whose every DOF at every point would be megabytes: its elements' DOFs and `response_dof`.
fn complete_reported_dofs(analyses: &mut [AnalysisSpec], model: &Model) {
    let large = match model {
        Model::Rotor(r) => r
            .dynamic
            .as_ref()
            .filter(|m| m.ndof() > MAX_DENSE_DOFS && m.coordinate_names().is_none()),
        _ => None,
    };
    for a in analyses {
        let response = a.common.response_dof;
        let Some(dofs) = a.reported_dofs_mut() else {
            continue;
        };
        match (dofs.as_mut(), large) {
            (Some(list), _) if !list.contains(&response) => list.push(response),
            (None, Some(m)) => {
                let mut list = crate::harmonic::balance::nonlinear_dofs(m);
                if let Err(at) = list.binary_search(&response) {
                    list.insert(at, response);
                }
                *dofs = Some(list);
            }
            _ => {}
        }
    }
}

/// Most DOFs of a rotor whose dynamics analyses run on dense matrices (3000: 72 MB a matrix).
/// Larger rotors take harmonic balance condensed on their elements' DOFs by sparse
/// eliminations, which never makes a dense matrix, and the linear rotordynamic analyses.
pub const MAX_DENSE_DOFS: usize = 3000;

/// The composed model of a rotor for its dynamics analyses (`None` when the study has none;
/// the elements and loads are checked either way), on the reduction `reduce` asks for (also
/// returned) when there is one. Above [`MAX_DENSE_DOFS`] without a reduction, an analysis
/// that would need the dense matrices is refused at its `kind` (or `condense`).
fn compose_rotor(
    src: &Source<'_>,
    rotor: &crate::fe::Rotor,
    attached: &super::composed::Attached,
    reduce: Option<&super::reduce::ReduceSpec>,
    analyses: &[AnalysisSpec],
) -> Result<(Option<MechanicalModel>, Option<crate::reduce::ReducedRotor>), StudyError> {
    let wanted = analyses
        .iter()
        .any(|a| !matches!(a.kind, AnalysisKind::Rotor(_)));
    let map = super::composed::DofMap::rotor(rotor);
    let n = rotor.ndof();
    let large = reduce.is_none() && n > MAX_DENSE_DOFS;
    let (elements, loads) = super::composed::build(src, attached, &map, || rotor.mass().clone())?;
    if large && elements.iter().any(|e| e.film().is_some()) {
        return Err(src.at(
            &path!["model"],
            format!(
                "film bearings put every analysis of a rotor on its static equilibrium, \
                 solved on dense matrices up to {MAX_DENSE_DOFS} DOFs; this one has {n}: \
                 expected fewer elements or a `reduce` table (Craig–Bampton)"
            ),
        ));
    }
    let reduced = reduce
        .map(|spec| super::reduce::reduction(src, spec, rotor, &elements, &loads))
        .transpose()?;
    // Film bearings enter the linear analyses through the rotor's equilibrium on them.
    let films = elements.iter().any(|e| e.film().is_some());
    let dynamic = (wanted || films).then(|| match &reduced {
        Some(r) => super::reduce::compose(r.clone(), elements, &loads),
        None => MechanicalModel::rotor(rotor.clone(), 0.0, elements, loads),
    });
    if let (true, Some(model)) = (large, &dynamic) {
        for (i, a) in analyses.iter().enumerate() {
            let sparse = matches!(a.kind, AnalysisKind::Frf(_) | AnalysisKind::Continuation(_))
                && a.condensed_on(model).is_some_and(|c| c.sparse);
            if sparse || matches!(a.kind, AnalysisKind::Rotor(_)) {
                continue;
            }
            let key = if a.common.condense == Some(false) {
                "condense"
            } else {
                "kind"
            };
            return Err(src.at(
                &path!["analysis", i, key],
                format!(
                    "a rotor of {n} DOFs (above {MAX_DENSE_DOFS}, the most on dense matrices) \
                     takes `frf` and `continuation` condensed on its nonlinear elements' DOFs \
                     (damped, elements on at most half the DOFs) and the linear rotordynamic \
                     analyses; `{}` here needs its dense matrices: expected fewer elements or \
                     a `reduce` table (Craig–Bampton)",
                    a.kind()
                ),
            ));
        }
    }
    Ok((dynamic, reduced))
}

fn build_model(src: &Source<'_>, spec: &ModelSpec) -> Result<Model, StudyError> {
    let field = |(f, what): (String, String)| {
        src.at(&path!["model", f.as_str()], format!("expected {what}"))
    };
    match spec {
        ModelSpec::ThinWalledBeam(p) => {
            p.validate().map_err(field)?;
            Ok(Model::ThinWalledBeam(
                ThinWalledBeam::new(p.clone()).map_err(field)?,
            ))
        }
        ModelSpec::SpatialPendulum(p) => {
            p.validate().map_err(field)?;
            Ok(Model::SpatialPendulum(
                SpatialPendulum::new(p.clone()).map_err(field)?,
            ))
        }
        _ => build_matrix_model(src, spec).map(Model::Matrix),
    }
}

fn build_matrix_model(src: &Source<'_>, spec: &ModelSpec) -> Result<MechanicalModel, StudyError> {
    match spec {
        ModelSpec::Duffing(d) => {
            for (k, v) in [
                ("mass", d.mass),
                ("damping", d.damping),
                ("stiffness", d.stiffness),
                ("cubic", d.cubic),
                ("force", d.force),
            ] {
                finite(src, v, &path!["model", k])?;
            }
            if d.mass < MIN_MASS {
                return Err(src.at(
                    &path!["model", "mass"],
                    format!(
                        "expected a mass ≥ {MIN_MASS:e} kg (a lighter one puts √(k/m) beyond \
                         any time step or Hill matrix), found {:e}",
                        d.mass
                    ),
                ));
            }
            Ok(duffing(d.mass, d.damping, d.stiffness, d.cubic, d.force))
        }
        ModelSpec::Rotor(_) | ModelSpec::Ross(_) => {
            unreachable!("rotor models are built by study::rotor and study::ross")
        }
        ModelSpec::Mechanical(spec) => {
            let (mass, damping, stiffness, attached, forcing) = (
                &spec.mass,
                &spec.damping,
                &spec.stiffness,
                &spec.attached,
                &spec.forcing,
            );
            let m = matrix(src, mass, "mass", None)?;
            let n = m.nrows();
            if !positive_definite(&m) {
                return Err(src.at(
                    &path!["model", "mass"],
                    "expected a positive-definite mass matrix",
                ));
            }
            let c = match damping {
                Some(d) => matrix(src, d, "damping", Some(n))?,
                None => Mat::zeros(n, n),
            };
            let k = matrix(src, stiffness, "stiffness", Some(n))?;
            let amplitude = match forcing {
                Some(f) => f.amplitude.clone(),
                None => vec![0.0; n],
            };
            if amplitude.len() != n {
                return Err(src.at(
                    &path!["model", "forcing", "amplitude"],
                    format!(
                        "expected {n} forcing amplitudes (one per DOF), found {}",
                        amplitude.len()
                    ),
                ));
            }
            for (i, &f) in amplitude.iter().enumerate() {
                finite(src, f, &path!["model", "forcing", "amplitude", i])?;
            }
            let map = super::composed::DofMap::matrix(n);
            let (elements, loads) = super::composed::build(src, attached, &map, || m.clone())?;
            Ok(MechanicalModel::new(m, c, k, elements, amplitude).with_loads(loads, 0.0))
        }
        ModelSpec::ThinWalledBeam(_) | ModelSpec::SpatialPendulum(_) => {
            unreachable!("first-order models are built by build_model")
        }
    }
}

fn validate_analysis(
    src: &Source<'_>,
    i: usize,
    a: &AnalysisSpec,
    model: &MechanicalModel,
    n: usize,
) -> Result<(), StudyError> {
    let at = |k: &str| path!["analysis", i, k];
    let hb = a.harmonic();
    hb.validate().map_err(|(k, m)| src.at(&at(k), m))?;
    if a.common.condense == Some(true) {
        if matches!(
            a.kind,
            AnalysisKind::FoldCurve(_) | AnalysisKind::Backbone(_)
        ) {
            return Err(src.at(
                &at("condense"),
                "expected `condense` only on `frf` and `continuation`: a fold curve's or a \
                 backbone's extended system is solved on every DOF",
            ));
        }
        if a.condensed_on(model).is_none() {
            return Err(src.at(
                &at("condense"),
                format!(
                    "condensation keeps the DOFs of the nonlinear elements and eliminates the \
                     others; expected elements acting on some but not all of the model's {n} \
                     DOFs"
                ),
            ));
        }
    }
    let cost = hb.cost(n, a.condensed_on(model), a.common.continuation.stability);
    if let Some(m) = cost.refusal(&hb, n) {
        let key = if cost.aft_bytes >= cost.matrix_bytes && a.common.samples > 0 {
            "samples"
        } else {
            "harmonics"
        };
        return Err(src.at(&at(key), m));
    }
    a.common
        .continuation
        .validate()
        .map_err(|(k, m)| src.at(&path!["analysis", i, "continuation", k], m))?;
    if a.common.response_dof >= n {
        return Err(src.at(
            &at("response_dof"),
            format!(
                "DOF {} does not exist; expected 0..{}",
                a.common.response_dof,
                n - 1
            ),
        ));
    }
    if let Some(dofs) = a.reported_dofs() {
        if dofs.is_empty() {
            return Err(src.at(&at("dofs"), "expected at least one DOF (absent: every DOF)"));
        }
        for (j, &d) in dofs.iter().enumerate() {
            let problem = if d >= n {
                format!("DOF {d} does not exist; expected 0..{}", n - 1)
            } else if dofs[..j].contains(&d) {
                format!("DOF {d} is listed twice")
            } else {
                continue;
            };
            return Err(src.at(&path!["analysis", i, "dofs", j], problem));
        }
    }
    for f in model.forcing() {
        // Both factors are bounded by HarmonicOptions::validate, so this cannot overflow.
        let k = f.harmonic * hb.subharmonic;
        if k > hb.harmonics {
            return Err(src.at(
                &at("harmonics"),
                format!("the forcing acts at harmonic {k} of ω/ν; expected harmonics ≥ {k}"),
            ));
        }
    }
    let omega_range = |r: &[f64; 2], key: &str| -> Result<(), StudyError> {
        finite(src, r[0], &path!["analysis", i, key, 0])?;
        finite(src, r[1], &path!["analysis", i, key, 1])?;
        if !(r[0] > 0.0 && r[1] > r[0]) {
            return Err(src.at(
                &at(key),
                format!(
                    "expected [from, to] with 0 < from < to [rad/s], found [{}, {}]",
                    r[0], r[1]
                ),
            ));
        }
        Ok(())
    };
    let param_range = |name: &str, r: &[f64; 2]| -> Result<(), StudyError> {
        if ParamId(name.to_string()).is_omega() {
            return Err(src.at(
                &at("parameter"),
                "`omega` is continued by `kind = \"frf\"`; expected a model parameter",
            ));
        }
        if model.param(&ParamId(name.to_string())).is_none() {
            return Err(src.at(
                &at("parameter"),
                format!(
                    "unknown parameter `{name}`; expected one of: {}",
                    model.param_names()[1..].join(", ")
                ),
            ));
        }
        finite(src, r[0], &path!["analysis", i, "range", 0])?;
        finite(src, r[1], &path!["analysis", i, "range", 1])?;
        if r[0] == r[1] {
            return Err(src.at(
                &at("range"),
                "expected [from, to] with from ≠ to (an empty range)",
            ));
        }
        Ok(())
    };
    match &a.kind {
        AnalysisKind::Frf(f) => {
            if model.synchronous_omega().is_some() && f.parameter.is_none() {
                return Err(src.at(
                    &at("omega"),
                    "this model's unbalance turns with the rotor (ω = Ω); expected \
                     `parameter = \"speed\"` and `range = [from, to]` [rad/s]",
                ));
            }
            match (&f.omega, &f.parameter, &f.range) {
                (Some(w), None, None) => {
                    if f.order.is_some() {
                        return Err(src.at(
                            &at("order"),
                            "`order` ties ω to the speed; expected it with `parameter = \"speed\"`",
                        ));
                    }
                    omega_range(w, "omega")
                }
                (None, Some(p), Some(r)) => {
                    if p != "speed" {
                        return Err(src.at(
                            &at("parameter"),
                            format!(
                                "an `frf` continues `omega` or the spin `speed`, found `{p}`; \
                                 expected `parameter = \"speed\"` (other parameters: \
                                 `kind = \"continuation\"`)"
                            ),
                        ));
                    }
                    if !model.has_speed() {
                        return Err(src.at(&at("parameter"), super::composed::NO_SPEED));
                    }
                    let order = f.order.unwrap_or(1);
                    if !(1..=16).contains(&order) {
                        return Err(src.at(
                            &at("order"),
                            format!("expected an order 1..=16 (ω = order · Ω), found {order}"),
                        ));
                    }
                    if order != 1 && model.synchronous_omega().is_some() {
                        return Err(src.at(
                            &at("order"),
                            "an unbalance turns at 1 × Ω; expected `order = 1` on this model",
                        ));
                    }
                    omega_range(r, "range")
                }
                _ => Err(src.at(
                    &path!["analysis", i],
                    "expected either `omega = [from, to]` [rad/s], or `parameter = \"speed\"` \
                     with `range = [from, to]` [rad/s] (and optionally `order`)",
                )),
            }
        }
        AnalysisKind::Continuation(c) => {
            param_range(&c.parameter, &c.range)?;
            finite(src, c.omega, &at("omega"))?;
            if c.omega <= 0.0 {
                return Err(src.at(&at("omega"), "expected ω > 0 [rad/s]"));
            }
            Ok(())
        }
        AnalysisKind::FoldCurve(f) => {
            omega_range(&f.omega, "omega")?;
            param_range(&f.parameter, &f.range)
        }
        AnalysisKind::Backbone(b) => backbone(src, i, b, model),
        _ => Ok(()),
    }
}

/// `nnm_backbone`: an undamped, unforced model, a mode it has, 0 < E_from < E_to, and
/// 0 < lo < hi in frequency.
fn backbone(
    src: &Source<'_>,
    i: usize,
    b: &super::schema::BackboneSpec,
    model: &MechanicalModel,
) -> Result<(), StudyError> {
    let at = |k: &str| path!["analysis", i, k];
    let n = model.ndof();
    if model
        .damping()
        .col_iter()
        .any(|c| c.iter().any(|&v| v != 0.0))
    {
        return Err(src.at(
            &path!["analysis", i, "kind"],
            "a backbone is the free orbits of an undamped model; expected a model without \
             damping",
        ));
    }
    let forced = model
        .forcing()
        .iter()
        .any(|h| h.harmonic > 0 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0));
    if forced {
        return Err(src.at(
            &path!["analysis", i, "kind"],
            "a backbone is the free orbits of an unforced model; expected a model without \
             harmonic forcing",
        ));
    }
    if let Some(m) = &b.method {
        if m != crate::nnm::backbone::HARMONIC_BALANCE && m != crate::nnm::shooting::SHOOTING {
            return Err(src.at(
                &at("method"),
                format!("expected `harmonic_balance` or `shooting`, found `{m}`"),
            ));
        }
    }
    if let Some(k) = b.branch_point {
        if k == 0 {
            return Err(src.at(
                &at("branch_point"),
                "expected the number of a branch point of the family, 1 for the first",
            ));
        }
        if b.by_shooting() {
            return Err(src.at(
                &at("branch_point"),
                "branch switching runs on the harmonic balance; expected no `method = \"shooting\"` \
                 with it",
            ));
        }
    }
    if b.integrator.is_some() && !b.by_shooting() {
        return Err(src.at(
            &at("integrator"),
            "`integrator` sets the shooting's Dormand–Prince; expected `method = \"shooting\"` \
             with it",
        ));
    }
    b.shooting()
        .map_err(|(k, m)| src.at(&path!["analysis", i, "integrator", k], m))?;
    if b.mode == 0 || b.mode > n {
        return Err(src.at(
            &at("mode"),
            format!("expected a mode between 1 and {n}, found {}", b.mode),
        ));
    }
    for (k, v) in b.energy.iter().enumerate() {
        finite(src, *v, &path!["analysis", i, "energy", k])?;
    }
    if !(b.energy[0] > 0.0 && b.energy[1] > b.energy[0]) {
        return Err(src.at(
            &at("energy"),
            format!(
                "expected [from, to] with 0 < from < to [J], found [{}, {}]",
                b.energy[0], b.energy[1]
            ),
        ));
    }
    if let Some(f) = b.frequency {
        for (k, v) in f.iter().enumerate() {
            finite(src, *v, &path!["analysis", i, "frequency", k])?;
        }
        if !(f[0] > 0.0 && f[1] > f[0]) {
            return Err(src.at(
                &at("frequency"),
                format!(
                    "expected [lo, hi] with 0 < lo < hi [rad/s], found [{}, {}]",
                    f[0], f[1]
                ),
            ));
        }
    }
    Ok(())
}
