//! Validation of the time-domain analyses: every key is checked against the model before
//! anything runs, and the resolved horizons, sections and components are what the runner uses.

use super::dynamics::{Dynamics, Model};
use super::error::{Seg, Source, StudyError};
use super::schema::{AnalysisKind, AnalysisSpec};
use super::time_kinds::{SectionSpec, TimeAnalysis, ViewKind};
use crate::explore::DiagramOptions;
use crate::path;
use crate::system::{FirstOrderSystem, ParamId};
use crate::time::{Crossing, Hyperplane};

/// Largest number of samples or section points one analysis records.
pub const MAX_SAMPLES: usize = 1 << 24;

/// A section resolved against the model.
#[derive(Clone, Debug)]
pub enum Section {
    /// Every `every` forcing periods.
    Stroboscopic { every: usize },
    /// Crossings of a hyperplane.
    Hyperplane(Hyperplane),
}

/// A horizon resolved to seconds at the model's forcing period.
#[derive(Clone, Copy, Debug)]
pub struct Horizon {
    /// Transient [s].
    pub transient: f64,
    /// Recorded span [s].
    pub duration: f64,
}

/// The model in first-order form with the analysis's `omega` and `set` applied.
pub fn dynamics<T>(model: &Model, t: &TimeAnalysis<T>) -> Result<Dynamics, (Vec<Seg>, String)> {
    // On a model whose unbalance turns with the rotor, ω is the speed `set` gives.
    let omega = match (t.time.omega, t.time.set.get("speed")) {
        (None, Some(&w)) if model.synchronous() => Some(w),
        (w, _) => w,
    };
    let profile = match t.time.speed_profile {
        None => None,
        Some(super::time_kinds::SpeedProfileSpec::Ramp { from, to, duration }) => {
            let at = |k: &str| path!["speed_profile", k].to_vec();
            for (k, v) in [("from", from), ("to", to)] {
                if !(v.is_finite() && (0.0..=super::rotor::MAX_SPEED).contains(&v)) {
                    return Err((
                        at(k),
                        format!(
                            "expected a speed in [0, {:e}] rad/s, found {v}",
                            super::rotor::MAX_SPEED
                        ),
                    ));
                }
            }
            if !(duration.is_finite() && duration > 0.0) {
                return Err((
                    at("duration"),
                    format!("expected a ramp duration > 0 [s] (a profile increasing in time), found {duration}"),
                ));
            }
            if !model.matrix().is_some_and(|m| m.has_speed()) {
                return Err((
                    vec![Seg::from("speed_profile")],
                    super::composed::NO_SPEED.into(),
                ));
            }
            Some(crate::models::SpeedProfile::Ramp { from, to, duration })
        }
    };
    let mut d = model
        .dynamics_with(omega, profile)
        .map_err(|m| (vec![Seg::from("omega")], m))?;
    if let Some(w) = t.time.omega {
        if !matches!(d, Dynamics::Matrix(_)) && !d.set_param(&ParamId::omega(), w) {
            return Err((
                vec![Seg::from("omega")],
                "this model has no forcing frequency `omega`".into(),
            ));
        }
    }
    for (k, &v) in &t.time.set {
        if !v.is_finite() {
            return Err((
                path!["set", k.as_str()].to_vec(),
                "expected a finite value".into(),
            ));
        }
        if !d.set_param(&ParamId(k.clone()), v) {
            return Err((
                path!["set", k.as_str()].to_vec(),
                format!(
                    "unknown parameter `{k}`; expected one of: {}",
                    d.param_names().join(", ")
                ),
            ));
        }
    }
    Ok(d)
}

/// The initial state: `initial_state`, or zero.
pub fn initial_state<T>(d: &Dynamics, t: &TimeAnalysis<T>) -> Result<Vec<f64>, (Vec<Seg>, String)> {
    let n = d.dim();
    match &t.time.initial_state {
        None => Ok(vec![0.0; n]),
        Some(x) if x.len() != n => Err((
            vec![Seg::from("initial_state")],
            format!(
                "expected {n} values ({}), found {}",
                d.state_names().join(", "),
                x.len()
            ),
        )),
        Some(x) => match x.iter().position(|v| !v.is_finite()) {
            Some(i) => Err((
                path!["initial_state", i].to_vec(),
                "expected a finite value".into(),
            )),
            None => Ok(x.clone()),
        },
    }
}

/// Resolves the horizon: `(transient, recorded)` defaults in forcing periods when forced.
///
/// A run-up (`speed_profile`) is a transient itself: its defaults are no transient and the
/// ramp's duration. The length is bounded by the work it takes: cycles of the fastest motion
/// for Dormand–Prince, steps for Newmark (whose fixed step ignores the unresolved modes).
pub fn horizon<T>(
    d: &Dynamics,
    t: &TimeAnalysis<T>,
    defaults: (f64, f64),
    needs_span: bool,
) -> Result<Horizon, (Vec<Seg>, String)> {
    let h = &t.horizon;
    let defaults = match t.time.speed_profile {
        Some(super::time_kinds::SpeedProfileSpec::Ramp { duration, .. }) => (0.0, duration),
        None => defaults,
    };
    let period = d.forcing_period();
    let pick = |periods: Option<f64>,
                time: Option<f64>,
                kp: &str,
                kt: &str,
                default: f64|
     -> Result<f64, (Vec<Seg>, String)> {
        let check = |v: f64, k: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err((vec![Seg::from(k)], "expected a finite value ≥ 0".into()))
            }
        };
        match (periods, time, period) {
            (Some(_), Some(_), _) => Err((
                vec![Seg::from(kt)],
                format!("give `{kp}` or `{kt}`, not both"),
            )),
            (Some(_), None, None) => Err((
                vec![Seg::from(kp)],
                format!("this model is not forced; expected `{kt}` [s] instead"),
            )),
            (Some(p), None, Some(tf)) => Ok(check(p, kp)? * tf),
            (None, Some(t), _) => check(t, kt),
            (None, None, Some(tf)) => Ok(default * tf),
            (None, None, None) => Ok(default),
        }
    };
    let transient = pick(
        h.transient_periods,
        h.transient_time,
        "transient_periods",
        "transient_time",
        defaults.0,
    )?;
    let duration = pick(h.periods, h.duration, "periods", "duration", defaults.1)?;
    if needs_span && duration <= 0.0 {
        return Err((
            vec![Seg::from(if period.is_some() {
                "periods"
            } else {
                "duration"
            })],
            "expected a recorded span > 0".into(),
        ));
    }
    if !needs_span && (h.periods.is_some() || h.duration.is_some()) {
        let k = if h.periods.is_some() {
            "periods"
        } else {
            "duration"
        };
        return Err((
            vec![Seg::from(k)],
            "this analysis records a number of section points (`points`), not a span".into(),
        ));
    }
    let longest = || {
        [
            (h.transient_periods, "transient_periods"),
            (h.transient_time, "transient_time"),
            (h.periods, "periods"),
            (h.duration, "duration"),
        ]
        .into_iter()
        .filter_map(|(v, k)| v.map(|v| (v, k)))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(Vec::new(), |(_, k)| vec![Seg::from(k)])
    };
    let newmark = t.time.integrator.as_ref().and_then(|s| {
        match s.method(&crate::time::IntegratorOptions::default()) {
            Ok(crate::time::Method::Newmark(o)) => Some(o.dt),
            _ => None,
        }
    });
    if let Some(step) = newmark {
        let steps = (transient + duration) / step;
        if steps > MAX_NEWMARK_STEPS {
            return Err((
                longest(),
                format!(
                    "integrating {:.3e} s (transient and span) at the Newmark step {step:.3e} s \
                     is ~{steps:.1e} steps; expected at most {MAX_NEWMARK_STEPS:.0e} (a shorter \
                     transient or span, or a longer step)",
                    transient + duration
                ),
            ));
        }
        return Ok(Horizon {
            transient,
            duration,
        });
    }
    let (cycles, omega) = horizon_cycles(d, transient + duration);
    if cycles > MAX_CYCLES {
        return Err((
            longest(),
            format!(
                "integrating {:.3e} s (transient and span) is ~{cycles:.1e} cycles of the fastest motion \
                 (ω ≈ {omega:.3e} rad/s), ~{:.0e} time steps; expected at most {MAX_CYCLES:.0e} \
                 cycles (a shorter transient or span, or `integrator = {{ kind = \"newmark\", … }}` \
                 for a stiff model)",
                transient + duration,
                cycles * STEPS_PER_CYCLE
            ),
        ));
    }
    Ok(Horizon {
        transient,
        duration,
    })
}

/// Largest number of cycles of a model's fastest motion one time-domain analysis integrates
/// (~2·10⁸ Dormand–Prince steps, tens of minutes; `periods = 1e308` ran forever).
pub const MAX_CYCLES: f64 = 1e7;
/// Largest number of Newmark steps one time-domain analysis takes (a few minutes of a
/// 224-DOF rotor, hours of nothing useful beyond).
pub const MAX_NEWMARK_STEPS: f64 = 2e8;
/// Dormand–Prince steps per cycle at the default tolerances, for the message's estimate.
const STEPS_PER_CYCLE: f64 = 20.0;

/// Cycles of the fastest motion in `span` seconds and that frequency [rad/s]: the forcing
/// frequency, and for matrix models the largest √(Σⱼ|K_ij|/M_ii) and |C_ii|/M_ii (Gershgorin
/// bounds of the stiffness and damping rates); 1 rad/s for unforced models of other kinds.
fn horizon_cycles(d: &Dynamics, span: f64) -> (f64, f64) {
    let mut omega = d
        .forcing_period()
        .map_or(0.0, |t| 2.0 * std::f64::consts::PI / t);
    if let Dynamics::Matrix(m) = d {
        use crate::system::SecondOrderSystem;
        let sys = m.system();
        let (mm, k, c) = (sys.mass(), sys.stiffness(), sys.damping());
        for i in 0..mm.nrows() {
            let mi = mm[(i, i)].abs();
            let row: f64 = (0..k.ncols()).map(|j| k[(i, j)].abs()).sum();
            omega = omega.max((row / mi).sqrt()).max(c[(i, i)].abs() / mi);
        }
    }
    if omega.is_nan() || omega <= 0.0 {
        omega = 1.0;
    }
    (span * omega / (2.0 * std::f64::consts::PI), omega)
}

/// Resolves the section: the given one, or stroboscopic when forced (`None` when autonomous).
pub fn section(
    d: &Dynamics,
    s: Option<&SectionSpec>,
) -> Result<Option<Section>, (Vec<Seg>, String)> {
    let forced = d.forcing_period().is_some();
    match s {
        None if forced => Ok(Some(Section::Stroboscopic { every: 1 })),
        None => Ok(None),
        Some(SectionSpec::Stroboscopic { every }) => {
            if !forced {
                return Err((
                    vec![Seg::from("section")],
                    "a stroboscopic section needs a forced model; expected \
                     `section = { kind = \"hyperplane\", … }`"
                        .into(),
                ));
            }
            if !(1..=1024).contains(every) {
                return Err((
                    path!["section", "every"].to_vec(),
                    "expected 1 ≤ every ≤ 1024 forcing periods".into(),
                ));
            }
            Ok(Some(Section::Stroboscopic { every: *every }))
        }
        Some(SectionSpec::Hyperplane(h)) => {
            let plane = Hyperplane {
                normal: h.normal.clone(),
                offset: h.offset,
                direction: h.direction.unwrap_or(Crossing::Positive),
            };
            plane.validate(d.dim()).map_err(|m| {
                let key = m.split(':').next().unwrap_or("normal").to_string();
                (path!["section", key.as_str()].to_vec(), m)
            })?;
            Ok(Some(Section::Hyperplane(plane)))
        }
    }
}

/// The index of a state component by name (or by its index written as text).
pub fn component(d: &Dynamics, name: &str, at: Vec<Seg>) -> Result<usize, (Vec<Seg>, String)> {
    let names = d.state_names();
    names
        .iter()
        .position(|n| n == name)
        .or_else(|| name.parse::<usize>().ok().filter(|&i| i < names.len()))
        .ok_or_else(|| {
            (
                at,
                format!(
                    "unknown state component `{name}`; expected one of: {}",
                    names.join(", ")
                ),
            )
        })
}

/// The components a view draws (defaults: time series the first; phase portrait the first
/// displacement and its velocity; orbit and Poincaré map the first two; spectrum the first).
pub fn view_components(
    d: &Dynamics,
    view: ViewKind,
    given: &[String],
) -> Result<Vec<usize>, (Vec<Seg>, String)> {
    let n = d.dim();
    let wanted = match view {
        ViewKind::PhasePortrait | ViewKind::Orbit | ViewKind::PoincareMap => 2,
        ViewKind::Spectrum | ViewKind::Waterfall => 1,
        ViewKind::TimeSeries => 0,
    };
    if given.is_empty() {
        return Ok(match view {
            ViewKind::PhasePortrait | ViewKind::PoincareMap => vec![0, n / 2],
            ViewKind::Orbit => vec![0, 1.min(n - 1)],
            ViewKind::Spectrum | ViewKind::Waterfall | ViewKind::TimeSeries => vec![0],
        });
    }
    if wanted > 0 && given.len() != wanted {
        return Err((
            vec![Seg::from("components")],
            format!("expected {wanted} component name(s), found {}", given.len()),
        ));
    }
    given
        .iter()
        .enumerate()
        .map(|(k, c)| component(d, c, path!["components", k].to_vec()))
        .collect()
}

/// A parameter that can be swept or continued: `omega` when forced, or a model parameter.
fn sweepable(d: &Dynamics, name: &str) -> Result<(), (Vec<Seg>, String)> {
    if d.param(&ParamId(name.to_string())).is_some() {
        return Ok(());
    }
    Err((
        vec![Seg::from("parameter")],
        format!(
            "unknown parameter `{name}`; expected one of: {}",
            d.param_names().join(", ")
        ),
    ))
}

fn range(r: &[f64; 2]) -> Result<(), (Vec<Seg>, String)> {
    for (k, v) in r.iter().enumerate() {
        if !v.is_finite() {
            return Err((path!["range", k].to_vec(), "expected a finite value".into()));
        }
    }
    if r[0] == r[1] {
        return Err((
            vec![Seg::from("range")],
            "expected [from, to] with from ≠ to".into(),
        ));
    }
    Ok(())
}

/// A range of the forcing frequency must stay above zero: every sample, section and shooting
/// period is 2π/ω, which does not exist at ω ≤ 0 (a model at ω = 0 is not forced at all).
fn omega_range(parameter: &str, r: &[f64; 2]) -> Result<(), (Vec<Seg>, String)> {
    if parameter != "omega" {
        return Ok(());
    }
    match r.iter().position(|w| *w <= 0.0) {
        Some(k) => Err((
            path!["range", k].to_vec(),
            format!(
                "expected ω > 0 [rad/s] (the forcing period is 2π/ω), found {}",
                r[k]
            ),
        )),
        None => Ok(()),
    }
}

fn samples(n: usize, key: &str, min: usize) -> Result<(), (Vec<Seg>, String)> {
    if (min..=MAX_SAMPLES).contains(&n) {
        Ok(())
    } else {
        Err((
            vec![Seg::from(key)],
            format!("expected {min} ≤ {key} ≤ {MAX_SAMPLES}, found {n}"),
        ))
    }
}

/// The shared checks of the shooting-based kinds: a forced model, a known parameter, a finite
/// non-empty range, a known component.
fn branch<T>(
    model: &Model,
    t: &TimeAnalysis<T>,
    (parameter, r, comp): (&str, &[f64; 2], &Option<String>),
    needs_forcing: &str,
) -> Result<Dynamics, (Vec<Seg>, String)> {
    let d = variational(model, t)?;
    sweepable(&d, parameter)?;
    range(r)?;
    omega_range(parameter, r)?;
    if d.forcing_period().is_none() {
        return Err((vec![Seg::from("parameter")], needs_forcing.to_string()));
    }
    if let Some(c) = comp {
        component(&d, c, vec![Seg::from("component")])?;
    }
    Ok(d)
}

fn continuation(c: &crate::continuation::ContinuationOptions) -> Result<(), (Vec<Seg>, String)> {
    c.validate()
        .map_err(|(k, m)| (path!["continuation", k].to_vec(), m))
}

/// The model in first-order form, with a valid initial state and integrator options.
fn common<T>(model: &Model, t: &TimeAnalysis<T>) -> Result<Dynamics, (Vec<Seg>, String)> {
    let d = dynamics(model, t)?;
    initial_state(&d, t)?;
    if let Some(spec) = &t.time.integrator {
        let at = |(k, m): (&str, String)| (path!["integrator", k].to_vec(), m);
        let method = spec
            .method(&crate::time::IntegratorOptions::default())
            .map_err(at)?;
        if matches!(method, crate::time::Method::Newmark(_)) && !matches!(d, Dynamics::Matrix(_)) {
            return Err(at((
                "kind",
                format!(
                    "Newmark integrates second-order models (mechanical, duffing, rotor, ross); \
                     `{}` is a first-order model: expected `kind = \"dormand_prince\"`",
                    model.kind()
                ),
            )));
        }
    }
    Ok(d)
}

/// [`common`] for the analyses that integrate variational equations (Dormand–Prince only).
fn variational<T>(model: &Model, t: &TimeAnalysis<T>) -> Result<Dynamics, (Vec<Seg>, String)> {
    let d = common(model, t)?;
    if let Some(spec) = &t.time.integrator {
        spec.dormand_prince(&crate::time::IntegratorOptions::default())
            .map_err(|(k, m)| (path!["integrator", k].to_vec(), m))?;
    }
    Ok(d)
}

/// Checks a time-domain analysis `i` against the model and the analyses before it.
pub fn validate(
    src: &Source<'_>,
    i: usize,
    a: &AnalysisSpec,
    model: &Model,
    before: &[AnalysisSpec],
) -> Result<(), StudyError> {
    let at = |(p, m): (Vec<Seg>, String)| {
        let mut full = path!["analysis", i].to_vec();
        full.extend(p);
        src.at(&full, m)
    };
    match &a.kind {
        AnalysisKind::BifurcationDiagram(t) => {
            let d = common(model, t).map_err(at)?;
            let spec = &t.spec;
            sweepable(&d, &spec.parameter).map_err(at)?;
            range(&spec.range).map_err(at)?;
            omega_range(&spec.parameter, &spec.range).map_err(at)?;
            DiagramOptions {
                values: spec.values,
                sweep: spec.sweep,
                threads: spec.threads,
            }
            .validate()
            .map_err(|(k, m)| at((vec![Seg::from(k)], m)))?;
            samples(spec.points, "points", 1).map_err(at)?;
            if !spec.perturbation.is_finite() {
                return Err(at((
                    vec![Seg::from("perturbation")],
                    "expected a finite value".into(),
                )));
            }
            horizon(&d, t, (200.0, 0.0), false).map_err(at)?;
            if section(&d, t.section.as_ref()).map_err(at)?.is_none() {
                return Err(at((
                    vec![Seg::from("section")],
                    "this model is not forced; expected `section = { kind = \"hyperplane\", … }`"
                        .into(),
                )));
            }
            if let Some(c) = &spec.component {
                component(&d, c, vec![Seg::from("component")]).map_err(at)?;
            }
            if let Some(o) = &spec.overlay {
                let found = before.iter().find(|b| b.name() == o.as_str());
                let ok = match found.map(|b| &b.kind) {
                    Some(AnalysisKind::Frf(f)) => spec.parameter == f.parameter_name(),
                    Some(AnalysisKind::Continuation(c)) => c.parameter == spec.parameter,
                    Some(AnalysisKind::Shooting(s)) => s.spec.parameter == spec.parameter,
                    Some(AnalysisKind::Rotor(
                        super::rotor_analyses::RotorAnalysis::LimitCycles(_),
                    )) => spec.parameter == "speed",
                    _ => false,
                };
                if !ok {
                    return Err(at((
                        vec![Seg::from("overlay")],
                        format!(
                            "expected the name of an earlier `frf`, `continuation`, `shooting` \
                             or `limit_cycles` analysis in `{}`",
                            spec.parameter
                        ),
                    )));
                }
            }
            Ok(())
        }
        AnalysisKind::View(view, t) => {
            if *view == ViewKind::Waterfall && t.time.speed_profile.is_none() {
                return Err(at((
                    vec![Seg::from("kind")],
                    "a waterfall follows a run-up or coast-down; expected \
                     `speed_profile = { kind = \"ramp\", from, to, duration }`"
                        .into(),
                )));
            }
            let d = common(model, t).map_err(at)?;
            let poincare = *view == ViewKind::PoincareMap;
            let s = section(&d, t.section.as_ref()).map_err(at)?;
            if poincare && s.is_none() {
                return Err(at((
                    vec![Seg::from("section")],
                    "this model is not forced; expected `section = { kind = \"hyperplane\", … }`"
                        .into(),
                )));
            }
            horizon(&d, t, (100.0, 20.0), !poincare).map_err(at)?;
            if let Some(n) = t.spec.samples {
                samples(n, "samples", if poincare { 1 } else { 2 }).map_err(at)?;
            }
            view_components(&d, *view, &t.spec.components).map_err(at)?;
            let waterfall = *view == ViewKind::Waterfall;
            for (key, given) in [
                ("slices", t.spec.slices.is_some()),
                ("orders", t.spec.orders.is_some()),
            ] {
                if given && !waterfall {
                    return Err(at((
                        vec![Seg::from(key)],
                        format!("`{key}` belongs to `kind = \"waterfall\"`"),
                    )));
                }
            }
            if waterfall {
                let n = t.spec.samples.unwrap_or(4096);
                let slices = t.spec.slices.unwrap_or(40);
                if !(1..=1000).contains(&slices) || n / slices.max(1) < 16 {
                    return Err(at((
                        vec![Seg::from("slices")],
                        format!(
                            "expected 1 ≤ slices ≤ 1000 with at least 16 samples each \
                             ({n} samples), found {slices}"
                        ),
                    )));
                }
                let orders = t.spec.orders.as_deref().unwrap_or(&[]);
                if orders.len() > 16 || orders.iter().any(|o| !(o.is_finite() && *o > 0.0)) {
                    return Err(at((
                        vec![Seg::from("orders")],
                        "expected at most 16 orders, each finite and > 0".into(),
                    )));
                }
            }
            Ok(())
        }
        AnalysisKind::Lyapunov(t) => {
            let d = variational(model, t).map_err(at)?;
            horizon(&d, t, (100.0, 500.0), true).map_err(at)?;
            if let Some(r) = t.spec.renormalise_every {
                if !(r.is_finite() && r > 0.0) {
                    return Err(at((
                        vec![Seg::from("renormalise_every")],
                        "expected a time > 0 [s]".into(),
                    )));
                }
            }
            Ok(())
        }
        AnalysisKind::Shooting(t) => {
            let s = &t.spec;
            let what = "shooting needs a forced model (autonomous orbits are not offered by \
                        study files yet)";
            branch(model, t, (&s.parameter, &s.range, &s.component), what).map_err(at)?;
            if !(1..=64).contains(&s.subharmonic) {
                return Err(at((
                    vec![Seg::from("subharmonic")],
                    "expected 1 ≤ subharmonic ≤ 64".into(),
                )));
            }
            continuation(&s.continuation).map_err(at)
        }
        AnalysisKind::Cascade(t) => {
            let s = &t.spec;
            let what = "a period-doubling cascade needs a forced model";
            branch(model, t, (&s.parameter, &s.range, &s.component), what).map_err(at)?;
            if !(1..=8).contains(&s.doublings) {
                return Err(at((
                    vec![Seg::from("doublings")],
                    "expected 1 ≤ doublings ≤ 8".into(),
                )));
            }
            continuation(&s.continuation).map_err(at)
        }
        _ => Ok(()),
    }
}
