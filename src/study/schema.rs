//! The study-file schema: TOML, unknown keys rejected, `kind` tags in snake_case, SI units,
//! keys identical to the Rust field names. Defaults come from the option structs' `Default`.
//!
//! Tables with a `kind` are dispatched here by reading `kind` first and deserialising the
//! concrete struct from the span-keeping toml_edit document. (serde's internally tagged enums
//! buffer their content and lose every position inside the table.)

use super::error::{Seg, Source, StudyError};
use super::time_kinds::{
    HorizonSpec, HyperplaneSpec, SectionSpec, StroboscopicSpec, TimeAnalysis, TimeSpec, ViewKind,
};
use crate::continuation::ContinuationOptions;
use crate::harmonic::HarmonicOptions;
use serde::de::{DeserializeOwned, IntoDeserializer};
use serde::Deserialize;
use toml_edit::{InlineTable, Value};

/// A whole study: a name, one model, a list of analyses.
#[derive(Clone, Debug)]
pub struct StudyFile {
    /// Plain file name; the default output folder is `output/<name>/`.
    pub name: String,
    /// The model every analysis runs on.
    pub model: ModelSpec,
    /// The analyses, run in order.
    pub analysis: Vec<AnalysisSpec>,
}

/// Model kinds.
#[derive(Clone, Debug)]
pub enum ModelSpec {
    /// `kind = "mechanical"`.
    Mechanical(MechanicalSpec),
    /// `kind = "duffing"`.
    Duffing(DuffingSpec),
    /// `kind = "thin_walled_beam"`: Galerkin-reduced nonlinear open-section beam.
    ThinWalledBeam(crate::models::thin_walled_beam::ThinWalledBeamParams),
    /// `kind = "spatial_pendulum"`: pendulum on a horizontal axis carried by a vertical one.
    SpatialPendulum(crate::models::spatial_pendulum::SpatialPendulumParams),
    /// `kind = "rotor"`: a finite-element rotor.
    Rotor(super::rotor::RotorSpec),
    /// `kind = "ross"`: a rotor read from a ROSS file.
    Ross(super::ross::RossSpec),
}

/// M q'' + C q' + K q + f_nl = a · f cos(ω t) with dense symmetric matrices.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanicalSpec {
    /// Mass matrix [kg], symmetric positive definite.
    pub mass: Vec<Vec<f64>>,
    /// Damping matrix [N·s/m], symmetric; zero when omitted.
    #[serde(default)]
    pub damping: Option<Vec<Vec<f64>>>,
    /// Stiffness matrix [N/m], symmetric.
    pub stiffness: Vec<Vec<f64>>,
    /// Local nonlinear elements and loads (dispatched on their own `kind`).
    #[serde(skip)]
    pub attached: super::composed::Attached,
    /// The harmonic excitation (zero when omitted: a model loaded by `loads` only).
    #[serde(default)]
    pub forcing: Option<ForcingSpec>,
}

/// m x'' + c x' + k x + γ x³ = F cos(ω t).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DuffingSpec {
    /// m [kg].
    #[serde(default = "one")]
    pub mass: f64,
    /// c [N·s/m].
    pub damping: f64,
    /// k [N/m].
    pub stiffness: f64,
    /// γ [N/m³].
    pub cubic: f64,
    /// F [N].
    pub force: f64,
}

fn one() -> f64 {
    1.0
}

/// The excitation of the mechanical model.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcingSpec {
    /// Cosine amplitude per DOF [N]: f_ext = amplitude · cos(ω t).
    pub amplitude: Vec<f64>,
}

/// A DOF named by its index or by its label (`node3.x` on a rotor; `q3` on a matrix model).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum DofRef {
    /// Global index.
    Index(usize),
    /// Label.
    Label(String),
}

/// The attachment keys every element has.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttachmentSpec {
    /// Grounded on this DOF.
    pub dof: Option<DofRef>,
    /// Between these two DOFs (scalar elements), or the element's DOFs in order.
    pub dofs: Option<Vec<DofRef>>,
    /// The x–y pair of this rotor node (rotor elements).
    pub node: Option<usize>,
}

impl AttachmentSpec {
    /// The keys an attachment takes.
    pub const KEYS: [&'static str; 3] = ["dof", "dofs", "node"];
}

fn default_harmonics() -> usize {
    HarmonicOptions::default().harmonics
}
fn default_samples() -> usize {
    HarmonicOptions::default().samples
}
fn default_subharmonic() -> usize {
    HarmonicOptions::default().subharmonic
}

/// An analysis: the keys every kind shares, and the kind's own.
#[derive(Clone, Debug)]
pub struct AnalysisSpec {
    /// Shared keys.
    pub common: CommonSpec,
    /// The kind and its keys.
    pub kind: AnalysisKind,
}

/// Keys every analysis has.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommonSpec {
    /// Plain file name of the outputs.
    pub name: String,
    /// Highest harmonic H (default 7).
    #[serde(default = "default_harmonics")]
    pub harmonics: usize,
    /// AFT samples per period (0 = automatic).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Subharmonic order ν (default 1).
    #[serde(default = "default_subharmonic")]
    pub subharmonic: usize,
    /// DOF whose amplitude is plotted (default 0: the first coordinate). Parsed as given
    /// ([`UNSET_DOF`] when absent), then resolved to the model's coordinate (the place of a
    /// kept DOF on a reduced rotor) before anything else sees it.
    #[serde(default = "unset_dof")]
    pub response_dof: usize,
    /// Continuation options.
    #[serde(default)]
    pub continuation: ContinuationOptions,
    /// HB condensed on the nonlinear DOFs (absent: when it pays).
    #[serde(default)]
    pub condense: Option<bool>,
}

/// `response_dof` when the study does not give it.
pub const UNSET_DOF: usize = usize::MAX;

fn unset_dof() -> usize {
    UNSET_DOF
}

impl CommonSpec {
    const KEYS: [&'static str; 7] = [
        "name",
        "harmonics",
        "samples",
        "subharmonic",
        "response_dof",
        "continuation",
        "condense",
    ];
}

/// Analysis kinds.
#[derive(Clone, Debug)]
pub enum AnalysisKind {
    /// `frf`: HB continued in ω.
    Frf(FrfSpec),
    /// `continuation`: HB continued in a named parameter at fixed ω.
    Continuation(ContinuationSpec),
    /// `fold_curve`: a fold of the FRF followed in (ω, a second parameter).
    FoldCurve(FoldCurveSpec),
    /// `nnm_backbone`: the free orbits of an undamped model continued from a linear mode.
    Backbone(BackboneSpec),
    /// `invariant_manifold`: a mode's invariant manifold and its reduced-order model.
    Manifold(super::manifold::ManifoldSpec),
    /// `bifurcation_diagram`: brute-force section points over a parameter grid.
    BifurcationDiagram(TimeAnalysis<super::time_kinds::DiagramSpec>),
    /// A trajectory view: `time_series`, `phase_portrait`, `orbit`, `poincare_map`,
    /// `spectrum`.
    View(ViewKind, TimeAnalysis<super::time_kinds::ViewSpec>),
    /// `lyapunov`: the largest Lyapunov exponent.
    Lyapunov(TimeAnalysis<super::time_kinds::LyapunovSpec>),
    /// `shooting`: periodic orbits by shooting, continued in a parameter.
    Shooting(TimeAnalysis<super::time_kinds::ShootingSpec>),
    /// `period_doubling_cascade`: successive period doublings located by shooting.
    Cascade(TimeAnalysis<super::time_kinds::CascadeSpec>),
    /// A rotordynamic analysis of a `rotor` model.
    Rotor(super::rotor_analyses::RotorAnalysis),
}

/// Keys of `frf`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrfSpec {
    /// [from, to] excitation frequency range [rad/s], 0 < from < to.
    #[serde(default, deserialize_with = "super::fixed::exact_opt")]
    pub omega: Option<[f64; 2]>,
    /// `"speed"`: the synchronous response continued in the spin speed Ω (ω = order · Ω),
    /// instead of `omega`.
    pub parameter: Option<String>,
    /// [from, to] speed range [rad/s] with `parameter = "speed"`.
    #[serde(default, deserialize_with = "super::fixed::exact_opt")]
    pub range: Option<[f64; 2]>,
    /// ω = order · Ω (default 1; an unbalance turns at order 1).
    pub order: Option<usize>,
    /// The DOFs whose amplitudes and coefficients are written (absent: every DOF up to
    /// [`super::resolve::MAX_DENSE_DOFS`], above it the elements' DOFs and `response_dof`).
    pub dofs: Option<Vec<usize>>,
}

impl FrfSpec {
    /// The continued parameter's name: `omega` or `speed`.
    pub fn parameter_name(&self) -> &str {
        self.parameter.as_deref().unwrap_or("omega")
    }
}

/// Keys of `continuation`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSpec {
    /// The continued parameter, e.g. `forcing.amplitude`, `cubic`, `nonlinear[0].gap`.
    pub parameter: String,
    /// [from, to]: start value and end value of the parameter.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub range: [f64; 2],
    /// The fixed excitation frequency ω [rad/s].
    pub omega: f64,
    /// The DOFs written, as `frf`'s `dofs`.
    pub dofs: Option<Vec<usize>>,
}

/// Keys of `fold_curve`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoldCurveSpec {
    /// [from, to] ω range [rad/s] of the FRF that finds the starting fold.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub omega: [f64; 2],
    /// The second parameter.
    pub parameter: String,
    /// [from, to] of the second parameter; the fold is found at `from`.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub range: [f64; 2],
    /// Which fold of the FRF to start from (0 = the first met from `omega[0]`).
    #[serde(default)]
    pub fold: usize,
}

/// Keys of `nnm_backbone`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackboneSpec {
    /// The linear mode it starts from, 1 = the lowest (default 1).
    #[serde(default = "first_mode")]
    pub mode: usize,
    /// [from, to] energy [J]: the first orbit's and the one where the family stops.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub energy: [f64; 2],
    /// [lo, hi] frequency bounds [rad/s] (default: a tenth to ten times the linear one).
    #[serde(default, deserialize_with = "super::fixed::exact_opt")]
    pub frequency: Option<[f64; 2]>,
    /// `harmonic_balance` (default) or `shooting`.
    pub method: Option<String>,
    /// Dormand–Prince's options of a shooting backbone (default rtol 1e-11, atol 1e-13).
    pub integrator: Option<super::time_kinds::IntegratorSpec>,
    /// Switch at the family's k-th located branch point (1-based) onto the family that
    /// crosses it there, and continue that one instead.
    pub branch_point: Option<usize>,
}

impl BackboneSpec {
    /// Whether the family is continued by shooting.
    pub fn by_shooting(&self) -> bool {
        self.method.as_deref() == Some(crate::nnm::shooting::SHOOTING)
    }
    /// The shooting options: the defaults with the study's `integrator` keys;
    /// `Err((key, message))` for a key Dormand–Prince does not take or a bad value.
    pub fn shooting(&self) -> Result<crate::time::ShootingOptions, (&'static str, String)> {
        let base = crate::time::ShootingOptions::default();
        Ok(match &self.integrator {
            None => base,
            Some(spec) => crate::time::ShootingOptions {
                integrator: spec.dormand_prince(&base.integrator)?,
                ..base
            },
        })
    }
}

fn first_mode() -> usize {
    1
}

impl AnalysisSpec {
    /// The analysis name.
    pub fn name(&self) -> &str {
        &self.common.name
    }
    /// The `kind` tag.
    pub fn kind(&self) -> &'static str {
        match &self.kind {
            AnalysisKind::Frf(_) => "frf",
            AnalysisKind::Continuation(_) => "continuation",
            AnalysisKind::FoldCurve(_) => "fold_curve",
            AnalysisKind::Backbone(_) => "nnm_backbone",
            AnalysisKind::Manifold(_) => "invariant_manifold",
            AnalysisKind::BifurcationDiagram(_) => "bifurcation_diagram",
            AnalysisKind::View(v, _) => v.tag(),
            AnalysisKind::Lyapunov(_) => "lyapunov",
            AnalysisKind::Shooting(_) => "shooting",
            AnalysisKind::Cascade(_) => "period_doubling_cascade",
            AnalysisKind::Rotor(r) => r.kind(),
        }
    }
    /// Whether the analysis works on the matrix model: harmonic balance and invariant
    /// manifolds.
    pub fn on_matrix(&self) -> bool {
        self.is_harmonic() || matches!(self.kind, AnalysisKind::Manifold(_))
    }
    /// Whether the analysis runs harmonic balance (and needs a matrix model).
    pub fn is_harmonic(&self) -> bool {
        matches!(
            self.kind,
            AnalysisKind::Frf(_)
                | AnalysisKind::Continuation(_)
                | AnalysisKind::FoldCurve(_)
                | AnalysisKind::Backbone(_)
        )
    }
    /// The DOFs an `frf` or `continuation` writes when the study lists them (`dofs`).
    pub fn reported_dofs(&self) -> Option<&Vec<usize>> {
        match &self.kind {
            AnalysisKind::Frf(f) => f.dofs.as_ref(),
            AnalysisKind::Continuation(c) => c.dofs.as_ref(),
            _ => None,
        }
    }
    /// Mutable [`Self::reported_dofs`] (`None` on kinds without the key).
    pub fn reported_dofs_mut(&mut self) -> Option<&mut Option<Vec<usize>>> {
        match &mut self.kind {
            AnalysisKind::Frf(f) => Some(&mut f.dofs),
            AnalysisKind::Continuation(c) => Some(&mut c.dofs),
            _ => None,
        }
    }
    /// The retained DOFs when this analysis's harmonic balance is condensed (a fold curve's
    /// extended system is always full).
    pub fn condensed_on(
        &self,
        model: &crate::models::MechanicalModel,
    ) -> Option<crate::harmonic::balance::Condensed> {
        match self.kind {
            AnalysisKind::FoldCurve(_) | AnalysisKind::Backbone(_) => None,
            _ => self.harmonic().condensed_on(model),
        }
    }
    /// Harmonic-balance options.
    pub fn harmonic(&self) -> HarmonicOptions {
        HarmonicOptions {
            harmonics: self.common.harmonics,
            samples: self.common.samples,
            subharmonic: self.common.subharmonic,
            condense: self.common.condense,
        }
    }
}

/// Parses a study file into its schema; every error is positioned.
pub fn parse(src: &Source<'_>) -> Result<StudyFile, StudyError> {
    let root = src.document().as_table();
    for (key, _) in root.iter() {
        if !["name", "model", "analysis"].contains(&key) {
            let at = root.key(key).and_then(|k| k.span()).map_or(0, |r| r.start);
            return Err(src.at_offset(
                at,
                format!("unknown field `{key}`, expected `name`, `model` or `analysis`"),
            ));
        }
    }
    let value = |key: &str| root.get(key).and_then(|i| i.clone().into_value().ok());
    let name: String = match value("name") {
        Some(v) => deserialize(src, v, &[Seg::from("name")])?,
        None => return Err(src.at(&[], "expected `name = \"…\"` (the study name)")),
    };
    let Some(model) = value("model") else {
        return Err(src.at(&[], "expected a `[model]` table"));
    };
    let model = parse_model(src, model)?;
    let analysis = match root.get("analysis") {
        None => Vec::new(),
        Some(item) => {
            let Some(Value::Array(list)) = item.clone().into_value().ok() else {
                return Err(src.at(
                    &[Seg::from("analysis")],
                    "expected a list of `[[analysis]]` tables",
                ));
            };
            let mut out = Vec::new();
            for (i, a) in list.into_iter().enumerate() {
                out.push(parse_analysis(src, a, i)?);
            }
            out
        }
    };
    Ok(StudyFile {
        name,
        model,
        analysis,
    })
}

/// Deserialises `value` (found at `path`) into `T`, positioning serde's error.
pub(super) fn deserialize<T: DeserializeOwned>(
    src: &Source<'_>,
    value: Value,
    path: &[Seg],
) -> Result<T, StudyError> {
    T::deserialize(value.into_deserializer()).map_err(|e| {
        let message = e.message().trim().to_string();
        match e.span() {
            Some(span) => src.at_offset(span.start, message),
            None => src.at(path, message),
        }
    })
}

/// A table whose `kind` has been read and removed; `take` splits off shared keys.
struct Tagged {
    kind: String,
    table: InlineTable,
}

fn tagged(src: &Source<'_>, value: Value, path: &[Seg], what: &str) -> Result<Tagged, StudyError> {
    let Value::InlineTable(mut table) = value else {
        return Err(src.at(path, format!("expected a table for {what}")));
    };
    let Some(kind) = table.remove("kind") else {
        return Err(src.at(path, format!("expected `kind = \"…\"` for {what}")));
    };
    let mut kpath = path.to_vec();
    kpath.push(Seg::from("kind"));
    let kind: String = deserialize(src, kind, &kpath)?;
    Ok(Tagged { kind, table })
}

impl Tagged {
    /// Removes and returns the entries named in `keys`.
    fn take(&mut self, keys: &[&str]) -> Value {
        let mut part = InlineTable::new();
        for k in keys {
            if let Some((key, v)) = self.table.remove_entry(k) {
                part.insert_formatted(&key, v);
            }
        }
        Value::InlineTable(part)
    }
    fn rest(self) -> Value {
        Value::InlineTable(self.table)
    }
}

fn unknown_kind(src: &Source<'_>, path: &[Seg], kind: &str, expected: &str) -> StudyError {
    let mut kpath = path.to_vec();
    kpath.push(Seg::from("kind"));
    src.at(
        &kpath,
        format!("unknown kind `{kind}`; expected one of {expected}"),
    )
}

fn parse_model(src: &Source<'_>, value: Value) -> Result<ModelSpec, StudyError> {
    let path = [Seg::from("model")];
    let mut t = tagged(src, value, &path, "the model")?;
    match t.kind.as_str() {
        "duffing" => Ok(ModelSpec::Duffing(deserialize(src, t.rest(), &path)?)),
        "thin_walled_beam" => Ok(ModelSpec::ThinWalledBeam(deserialize(
            src,
            t.rest(),
            &path,
        )?)),
        "spatial_pendulum" => Ok(ModelSpec::SpatialPendulum(deserialize(
            src,
            t.rest(),
            &path,
        )?)),
        "rotor" => {
            let attached = parse_attached(src, &mut t)?;
            let mut spec: super::rotor::RotorSpec = deserialize(src, t.rest(), &path)?;
            spec.attached = attached;
            Ok(ModelSpec::Rotor(spec))
        }
        "ross" => {
            let attached = parse_attached(src, &mut t)?;
            let mut spec: super::ross::RossSpec = deserialize(src, t.rest(), &path)?;
            spec.attached = attached;
            Ok(ModelSpec::Ross(spec))
        }
        "mechanical" => {
            let attached = parse_attached(src, &mut t)?;
            let mut spec: MechanicalSpec = deserialize(src, t.rest(), &path)?;
            spec.attached = attached;
            Ok(ModelSpec::Mechanical(spec))
        }
        other => Err(unknown_kind(
            src,
            &path,
            other,
            "`mechanical`, `duffing`, `thin_walled_beam`, `spatial_pendulum`, `rotor`, `ross`",
        )),
    }
}

/// Takes the model's `nonlinear = [...]` and `loads = [...]` lists out of its table.
fn parse_attached(
    src: &Source<'_>,
    t: &mut Tagged,
) -> Result<super::composed::Attached, StudyError> {
    let mut attached = super::composed::Attached::default();
    for key in ["nonlinear", "loads"] {
        let Some(list) = t.table.remove(key) else {
            continue;
        };
        let lpath = [Seg::from("model"), Seg::from(key)];
        let Value::Array(list) = list else {
            return Err(src.at(&lpath, format!("expected a list of {key} tables")));
        };
        for (e, v) in list.into_iter().enumerate() {
            if key == "nonlinear" {
                attached.nonlinear.push(parse_element(src, v, e)?);
            } else {
                let path = [Seg::from("model"), Seg::from("loads"), Seg::from(e)];
                let t = tagged(src, v, &path, "a load")?;
                let rest = Value::InlineTable(t.table.clone());
                let load = super::loads::parse(src, &t.kind, rest, &path).unwrap_or_else(|| {
                    Err(unknown_kind(
                        src,
                        &path,
                        &t.kind,
                        &super::loads::kind_names(),
                    ))
                })?;
                attached.loads.push(load);
            }
        }
    }
    Ok(attached)
}

fn parse_element(
    src: &Source<'_>,
    value: Value,
    e: usize,
) -> Result<super::elements::ElementSpec, StudyError> {
    let path = [Seg::from("model"), Seg::from("nonlinear"), Seg::from(e)];
    let mut t = tagged(src, value, &path, "a nonlinear element")?;
    let attachment = deserialize(src, t.take(&AttachmentSpec::KEYS), &path)?;
    let kind = t.kind.clone();
    super::elements::parse(src, attachment, &kind, t.rest(), &path).unwrap_or_else(|| {
        Err(unknown_kind(
            src,
            &path,
            &kind,
            &super::elements::kind_names(),
        ))
    })
}

/// The analysis kinds, for messages.
const ANALYSIS_KINDS: &str = "`frf`, `continuation`, `fold_curve`, `nnm_backbone`, \
`invariant_manifold`, `bifurcation_diagram`, \
`time_series`, `phase_portrait`, `orbit`, `poincare_map`, `spectrum`, `waterfall`, `lyapunov`, \
`shooting`, \
`period_doubling_cascade`, `modal`, `campbell`, `critical_speeds`, `stability`, \
`unbalance_response`, `stability_map`, `bearing_equilibrium`, `limit_cycles`";

/// The rotordynamic kinds (sharing only `name`), or `None` for other kinds.
fn parse_rotor_analysis(
    src: &Source<'_>,
    t: &mut Tagged,
    path: &[Seg],
) -> Result<Option<AnalysisSpec>, StudyError> {
    use super::rotor_analyses::RotorAnalysis as R;
    let rotor = [
        "modal",
        "campbell",
        "critical_speeds",
        "stability",
        "unbalance_response",
        "stability_map",
        "bearing_equilibrium",
        "limit_cycles",
    ];
    if !rotor.contains(&t.kind.as_str()) {
        return Ok(None);
    }
    let common = deserialize(src, t.take(&["name"]), path)?;
    let rest = t.table.clone();
    let rest = Value::InlineTable(rest);
    let kind = match t.kind.as_str() {
        "modal" => R::Modal(deserialize(src, rest, path)?),
        "campbell" => R::Campbell(deserialize(src, rest, path)?),
        "critical_speeds" => R::CriticalSpeeds(deserialize(src, rest, path)?),
        "stability" => R::Stability(deserialize(src, rest, path)?),
        "stability_map" => R::StabilityMap(deserialize(src, rest, path)?),
        "bearing_equilibrium" => R::BearingEquilibrium(deserialize(src, rest, path)?),
        "limit_cycles" => R::LimitCycles(deserialize(src, rest, path)?),
        _ => R::Unbalance(deserialize(src, rest, path)?),
    };
    Ok(Some(AnalysisSpec {
        common,
        kind: AnalysisKind::Rotor(kind),
    }))
}

fn parse_analysis(src: &Source<'_>, value: Value, i: usize) -> Result<AnalysisSpec, StudyError> {
    let path = [Seg::from("analysis"), Seg::from(i)];
    let mut t = tagged(src, value, &path, "an analysis")?;
    let kind = t.kind.clone();
    let harmonic = ["frf", "continuation", "fold_curve", "nnm_backbone"].contains(&kind.as_str());
    let time = [
        "bifurcation_diagram",
        "lyapunov",
        "shooting",
        "period_doubling_cascade",
    ]
    .contains(&kind.as_str())
        || ViewKind::of(&kind).is_some();
    if let Some(r) = parse_rotor_analysis(src, &mut t, &path)? {
        return Ok(r);
    }
    if kind == "invariant_manifold" {
        let common = deserialize(src, t.take(&["name"]), &path)?;
        let spec = deserialize(src, t.rest(), &path)?;
        return Ok(AnalysisSpec {
            common,
            kind: AnalysisKind::Manifold(spec),
        });
    }
    if !harmonic && !time {
        return Err(unknown_kind(src, &path, &kind, ANALYSIS_KINDS));
    }
    // Time-domain kinds share only `name` with the harmonic-balance ones.
    let keys: &[&str] = if harmonic {
        &CommonSpec::KEYS
    } else {
        &["name"]
    };
    let common = deserialize(src, t.take(keys), &path)?;
    if !harmonic {
        let time = parse_time(src, &mut t, &path)?;
        let rest = t.rest();
        let kind = match kind.as_str() {
            "bifurcation_diagram" => {
                AnalysisKind::BifurcationDiagram(time.with(deserialize(src, rest, &path)?))
            }
            "lyapunov" => AnalysisKind::Lyapunov(time.with(deserialize(src, rest, &path)?)),
            "shooting" => AnalysisKind::Shooting(time.with(deserialize(src, rest, &path)?)),
            "period_doubling_cascade" => {
                AnalysisKind::Cascade(time.with(deserialize(src, rest, &path)?))
            }
            other => match ViewKind::of(other) {
                Some(v) => AnalysisKind::View(v, time.with(deserialize(src, rest, &path)?)),
                None => return Err(unknown_kind(src, &path, other, ANALYSIS_KINDS)),
            },
        };
        return Ok(AnalysisSpec { common, kind });
    }
    let rest = t.rest();
    let kind = match kind.as_str() {
        "frf" => AnalysisKind::Frf(deserialize(src, rest, &path)?),
        "continuation" => AnalysisKind::Continuation(deserialize(src, rest, &path)?),
        "fold_curve" => AnalysisKind::FoldCurve(deserialize(src, rest, &path)?),
        "nnm_backbone" => AnalysisKind::Backbone(deserialize(src, rest, &path)?),
        other => return Err(unknown_kind(src, &path, other, ANALYSIS_KINDS)),
    };
    Ok(AnalysisSpec { common, kind })
}

/// The shared time-domain keys, split off a tagged analysis table.
fn parse_time(
    src: &Source<'_>,
    t: &mut Tagged,
    path: &[Seg],
) -> Result<TimeAnalysis<()>, StudyError> {
    let time: TimeSpec = deserialize(src, t.take(&TimeSpec::KEYS), path)?;
    let horizon: HorizonSpec = deserialize(src, t.take(&HorizonSpec::KEYS), path)?;
    let section = match t.table.remove("section") {
        None => None,
        Some(v) => Some(parse_section(src, v, path)?),
    };
    Ok(TimeAnalysis {
        time,
        horizon,
        section,
        spec: (),
    })
}

impl TimeAnalysis<()> {
    fn with<T>(self, spec: T) -> TimeAnalysis<T> {
        TimeAnalysis {
            time: self.time,
            horizon: self.horizon,
            section: self.section,
            spec,
        }
    }
}

/// `section = "stroboscopic"`, `{ kind = "stroboscopic", every = ν }` or
/// `{ kind = "hyperplane", normal = […], offset = c, direction = "…" }`.
fn parse_section(src: &Source<'_>, value: Value, path: &[Seg]) -> Result<SectionSpec, StudyError> {
    let mut spath = path.to_vec();
    spath.push(Seg::from("section"));
    let expected = "`stroboscopic` or `hyperplane`";
    if let Value::String(s) = &value {
        return match s.value().as_str() {
            "stroboscopic" => Ok(SectionSpec::Stroboscopic { every: 1 }),
            "hyperplane" => Err(src.at(
                &spath,
                "a hyperplane needs its plane: expected \
                 `section = { kind = \"hyperplane\", normal = […], offset = … }`",
            )),
            other => Err(src.at(
                &spath,
                format!("unknown section `{other}`; expected {expected}"),
            )),
        };
    }
    let t = tagged(src, value, &spath, "the section")?;
    match t.kind.as_str() {
        "stroboscopic" => {
            let s: StroboscopicSpec = deserialize(src, t.rest(), &spath)?;
            Ok(SectionSpec::Stroboscopic { every: s.every })
        }
        "hyperplane" => {
            let h: HyperplaneSpec = deserialize(src, t.rest(), &spath)?;
            Ok(SectionSpec::Hyperplane(h))
        }
        other => Err(unknown_kind(src, &spath, other, expected)),
    }
}
