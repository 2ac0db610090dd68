//! Study-file keys of the time-domain analyses: bifurcation diagrams, trajectory views
//! (time series, phase portrait, Poincaré map, orbit, spectrum), the largest Lyapunov exponent,
//! and periodic orbits continued by shooting.
//!
//! Every time-domain analysis shares [`TimeSpec`]: the forcing frequency, named parameter
//! values to set first, the initial state and the integrator options. Horizons are given in
//! forcing periods (`transient_periods`, `periods`; forced models only) or in seconds
//! (`transient_time`, `duration`; any model), never both.

use crate::continuation::ContinuationOptions;
use crate::explore::Sweep;
use crate::time::{Crossing, IntegratorOptions, Method, NewmarkOptions};
use serde::Deserialize;
use std::collections::BTreeMap;

/// Keys every time-domain analysis has.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Excitation frequency ω [rad/s] of a forced matrix model (`mechanical`, `duffing`).
    pub omega: Option<f64>,
    /// Parameter values set before the analysis, e.g. `set = { "forcing.amplitude" = 0.3 }`.
    #[serde(default)]
    pub set: BTreeMap<String, f64>,
    /// Initial state x(0) (default: zero, or the model's own rest state).
    pub initial_state: Option<Vec<f64>>,
    /// The integrator and its options (Dormand–Prince 5(4) unless `kind = "newmark"`);
    /// defaults per analysis (tighter for shooting).
    pub integrator: Option<IntegratorSpec>,
    /// A prescribed spin-speed history (run-up / coast-down) on models with a speed.
    pub speed_profile: Option<SpeedProfileSpec>,
}

impl TimeSpec {
    /// The keys taken out of an analysis table for this struct.
    pub const KEYS: [&'static str; 5] = [
        "omega",
        "set",
        "initial_state",
        "integrator",
        "speed_profile",
    ];
}

/// Which integrator: `kind` in `integrator = { kind = …, … }`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Dormand–Prince 5(4) with error control (the default).
    #[default]
    DormandPrince,
    /// Newmark average acceleration / HHT-α, fixed step, Newton on the elements.
    Newmark,
}

/// `integrator = { … }`: Dormand–Prince's `rtol`, `atol`, `h_init`, `h_min`, `h_max`,
/// `max_steps`, `fixed_step`, or with `kind = "newmark"` the step `step` [s], `alpha`
/// (HHT-α ∈ [−1/3, 0]), `tolerance`, `max_iterations`, `max_steps`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    /// `dormand_prince` (default) or `newmark`.
    #[serde(default)]
    pub kind: IntegratorKind,
    /// Dormand–Prince: relative tolerance.
    pub rtol: Option<f64>,
    /// Dormand–Prince: absolute tolerance.
    pub atol: Option<f64>,
    /// Dormand–Prince: first step [s].
    pub h_init: Option<f64>,
    /// Dormand–Prince: relative step floor.
    pub h_min: Option<f64>,
    /// Dormand–Prince: largest step [s].
    pub h_max: Option<f64>,
    /// Dormand–Prince: fixed step [s] (no error control).
    pub fixed_step: Option<f64>,
    /// Either: largest number of steps per run.
    pub max_steps: Option<usize>,
    /// Newmark: the time step [s] (required).
    pub step: Option<f64>,
    /// Newmark: HHT α ∈ [−1/3, 0] (default 0, average acceleration).
    pub alpha: Option<f64>,
    /// Newmark: Newton's relative displacement tolerance (default 1e-12).
    pub tolerance: Option<f64>,
    /// Newmark: Newton iterations per step (default 20).
    pub max_iterations: Option<usize>,
}

impl IntegratorSpec {
    /// The method with its options, missing keys from `base` (Dormand–Prince) or the Newmark
    /// defaults; `Err((key, message))` for a key of the other integrator or a bad value.
    pub fn method(&self, base: &IntegratorOptions) -> Result<Method, (&'static str, String)> {
        let given = |keys: &[(&'static str, bool)], kind: &str, hint: &str| {
            keys.iter().find(|(_, g)| *g).map(|(k, _)| {
                (
                    *k,
                    format!("`{k}` is not a key of the {kind} integrator ({hint})"),
                )
            })
        };
        let named = |m: String| -> (&'static str, String) {
            let key = m.split(':').next().unwrap_or("");
            let key = [
                "rtol",
                "atol",
                "h_init",
                "h_min",
                "h_max",
                "fixed_step",
                "max_steps",
                "alpha",
                "tolerance",
                "max_iterations",
            ]
            .into_iter()
            .find(|k| *k == key)
            .unwrap_or(if key == "dt" { "step" } else { "kind" });
            (key, m.replacen("dt:", "step:", 1))
        };
        match self.kind {
            IntegratorKind::DormandPrince => {
                if let Some(e) = given(
                    &[
                        ("step", self.step.is_some()),
                        ("alpha", self.alpha.is_some()),
                        ("tolerance", self.tolerance.is_some()),
                        ("max_iterations", self.max_iterations.is_some()),
                    ],
                    "Dormand–Prince",
                    "`kind = \"newmark\"` steps by a fixed `step`",
                ) {
                    return Err(e);
                }
                let o = IntegratorOptions {
                    rtol: self.rtol.unwrap_or(base.rtol),
                    atol: self.atol.unwrap_or(base.atol),
                    h_init: self.h_init.or(base.h_init),
                    h_min: self.h_min.unwrap_or(base.h_min),
                    h_max: self.h_max.unwrap_or(base.h_max),
                    max_steps: self.max_steps.unwrap_or(base.max_steps),
                    fixed_step: self.fixed_step.or(base.fixed_step),
                };
                o.validate().map_err(named)?;
                Ok(Method::DormandPrince(o))
            }
            IntegratorKind::Newmark => {
                if let Some(e) = given(
                    &[
                        ("rtol", self.rtol.is_some()),
                        ("atol", self.atol.is_some()),
                        ("h_init", self.h_init.is_some()),
                        ("h_min", self.h_min.is_some()),
                        ("h_max", self.h_max.is_some()),
                        ("fixed_step", self.fixed_step.is_some()),
                    ],
                    "Newmark",
                    "it steps by `step` [s], without error control",
                ) {
                    return Err(e);
                }
                let d = NewmarkOptions::default();
                let Some(dt) = self.step else {
                    return Err((
                        "kind",
                        "expected `step = …`, the Newmark time step [s]".into(),
                    ));
                };
                let o = NewmarkOptions {
                    dt,
                    alpha: self.alpha.unwrap_or(d.alpha),
                    tolerance: self.tolerance.unwrap_or(d.tolerance),
                    max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
                    max_steps: self.max_steps.unwrap_or(d.max_steps),
                };
                o.validate().map_err(named)?;
                Ok(Method::Newmark(o))
            }
        }
    }

    /// The Dormand–Prince options of an analysis that integrates variational equations
    /// (shooting, Lyapunov exponents, cascades).
    pub fn dormand_prince(
        &self,
        base: &IntegratorOptions,
    ) -> Result<IntegratorOptions, (&'static str, String)> {
        match self.method(base)? {
            Method::DormandPrince(o) => Ok(o),
            Method::Newmark(_) => Err((
                "kind",
                "this analysis integrates the variational equations with Dormand–Prince; \
                 expected `kind = \"dormand_prince\"` (or no `kind`)"
                    .into(),
            )),
        }
    }
}

/// `speed_profile = { kind = "ramp", from, to, duration }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedProfileSpec {
    /// Ω from `from` to `to` [rad/s] at constant acceleration over `duration` [s], then `to`.
    Ramp {
        /// Ω(0) [rad/s].
        from: f64,
        /// Final Ω [rad/s].
        to: f64,
        /// Ramp length [s].
        duration: f64,
    },
}

/// How long to integrate: in forcing periods or in seconds.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HorizonSpec {
    /// Transient discarded first, in forcing periods.
    pub transient_periods: Option<f64>,
    /// Transient discarded first [s].
    pub transient_time: Option<f64>,
    /// Recorded span, in forcing periods.
    pub periods: Option<f64>,
    /// Recorded span [s].
    pub duration: Option<f64>,
}

impl HorizonSpec {
    /// The keys taken out of an analysis table for this struct.
    pub const KEYS: [&'static str; 4] =
        ["transient_periods", "transient_time", "periods", "duration"];
}

/// A Poincaré section.
#[derive(Clone, Debug, PartialEq)]
pub enum SectionSpec {
    /// `"stroboscopic"` or `{ kind = "stroboscopic", every = ν }`: x(t₀ + k ν T).
    Stroboscopic {
        /// Forcing periods between samples (default 1).
        every: usize,
    },
    /// `{ kind = "hyperplane", normal = […], offset = c, direction = "positive" }`:
    /// crossings of n·x = c.
    Hyperplane(HyperplaneSpec),
}

impl Default for SectionSpec {
    fn default() -> Self {
        SectionSpec::Stroboscopic { every: 1 }
    }
}

/// Keys of the stroboscopic section table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StroboscopicSpec {
    /// Forcing periods between samples (default 1).
    #[serde(default = "one")]
    pub every: usize,
}

fn one() -> usize {
    1
}

/// Keys of the hyperplane section table.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HyperplaneSpec {
    /// Normal n of the plane, one entry per state component.
    pub normal: Vec<f64>,
    /// Offset c in n·x = c.
    #[serde(default)]
    pub offset: f64,
    /// `positive` (n·x increasing; the default), `negative` or `both`.
    pub direction: Option<Crossing>,
}

/// A time-domain analysis: the shared keys, the horizon, the section and the kind's own keys.
#[derive(Clone, Debug)]
pub struct TimeAnalysis<T> {
    /// Model setup and integrator.
    pub time: TimeSpec,
    /// Transient and recorded span.
    pub horizon: HorizonSpec,
    /// `section = …`, when given.
    pub section: Option<SectionSpec>,
    /// The kind's own keys.
    pub spec: T,
}

/// The trajectory views.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewKind {
    /// `time_series`: components against time.
    TimeSeries,
    /// `phase_portrait`: velocity against displacement, section points marked.
    PhasePortrait,
    /// `orbit`: one component against another on equal scales (a rotor node's x–y whirl).
    Orbit,
    /// `poincare_map`: the section points only.
    PoincareMap,
    /// `spectrum`: amplitude spectrum of one component.
    Spectrum,
    /// `waterfall`: spectra of one component over a run-up's speed, with order tracks.
    Waterfall,
}

impl ViewKind {
    /// The `kind` tag.
    pub fn tag(self) -> &'static str {
        match self {
            ViewKind::TimeSeries => "time_series",
            ViewKind::PhasePortrait => "phase_portrait",
            ViewKind::Orbit => "orbit",
            ViewKind::PoincareMap => "poincare_map",
            ViewKind::Spectrum => "spectrum",
            ViewKind::Waterfall => "waterfall",
        }
    }
    /// The view of a tag.
    pub fn of(tag: &str) -> Option<Self> {
        [
            ViewKind::TimeSeries,
            ViewKind::PhasePortrait,
            ViewKind::Orbit,
            ViewKind::PoincareMap,
            ViewKind::Spectrum,
            ViewKind::Waterfall,
        ]
        .into_iter()
        .find(|v| v.tag() == tag)
    }
}

/// Keys of `bifurcation_diagram`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiagramSpec {
    /// The swept parameter (`omega` or a model parameter).
    pub parameter: String,
    /// [from, to] of the parameter.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub range: [f64; 2],
    /// Grid size (default 200).
    #[serde(default = "default_values")]
    pub values: usize,
    /// `up_down` (default), `up`, `down` or `independent`.
    #[serde(default)]
    pub sweep: Sweep,
    /// Worker threads, 0 = one per core.
    #[serde(default)]
    pub threads: usize,
    /// Section points recorded per value (default 50).
    #[serde(default = "default_points")]
    pub points: usize,
    /// Added to every state component at the start of each value (default 0), so a sweep can
    /// leave an invariant subspace (e.g. a planar orbit) once it turns unstable.
    #[serde(default)]
    pub perturbation: f64,
    /// Plotted state component (name or index as text; default the first).
    pub component: Option<String>,
    /// Name of a `frf`, `continuation` or `shooting` analysis of this study (or a
    /// `limit_cycles` one in `speed`) whose branch is drawn over the diagram (stable solid,
    /// unstable dashed; with a hyperplane section, an HB orbit's first crossing of it).
    pub overlay: Option<String>,
}

fn default_values() -> usize {
    200
}
fn default_points() -> usize {
    50
}

/// Keys of the trajectory views `time_series`, `phase_portrait`, `orbit`, `poincare_map`,
/// `spectrum`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// State components drawn (names); defaults depend on the view.
    #[serde(default)]
    pub components: Vec<String>,
    /// Output samples over the recorded span (default 4096; section points for a Poincaré map,
    /// default 500).
    pub samples: Option<usize>,
    /// Spectrum window: `hann` (default) or `rectangular`.
    #[serde(default)]
    pub window: crate::explore::Window,
    /// `waterfall`: number of consecutive slices, one spectrum each (default 40).
    pub slices: Option<usize>,
    /// `waterfall`: the tracked orders n of n × Ω (default [0.5, 1, 2]).
    pub orders: Option<Vec<f64>>,
}

/// Keys of `lyapunov`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LyapunovSpec {
    /// Time between renormalisations of the tangent vector [s] (default: one forcing period,
    /// or 1 s when autonomous).
    pub renormalise_every: Option<f64>,
}

/// Keys of `shooting`: periodic orbits found by shooting and continued by PALC.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShootingSpec {
    /// The continued parameter (`omega` or a model parameter).
    pub parameter: String,
    /// [from, to] of the parameter.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub range: [f64; 2],
    /// Orbit period in forcing periods ν (default 1).
    #[serde(default = "one")]
    pub subharmonic: usize,
    /// Component whose peak |x| over the orbit is plotted (default the first).
    pub component: Option<String>,
    /// Periods integrated from `initial_state` before the first shooting Newton solve
    /// (default 200), so the start lies near a stable orbit.
    #[serde(default = "default_settle")]
    pub settle_periods: usize,
    /// Continuation options.
    #[serde(default)]
    pub continuation: ContinuationOptions,
}

fn default_settle() -> usize {
    200
}

/// Keys of `period_doubling_cascade`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CascadeSpec {
    /// The continued parameter.
    pub parameter: String,
    /// [from, to] of the parameter.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub range: [f64; 2],
    /// Number of period doublings to locate (default 4).
    #[serde(default = "default_doublings")]
    pub doublings: usize,
    /// Component whose peak |x| is plotted (default the first).
    pub component: Option<String>,
    /// Continuation options.
    #[serde(default)]
    pub continuation: ContinuationOptions,
}

fn default_doublings() -> usize {
    4
}
