//! Response curves: harmonic balance continued in ω (frequency response) or in any named
//! parameter, with amplitudes and located events in physical terms.

use super::balance::{HarmonicBalance, HarmonicOptions};
use super::measure::peak_amplitude;
use crate::continuation::{Branch, ContinuationOptions, Palc};
use crate::system::{Observer, ParamId, Residual, SecondOrderSystem, Stats, Status};
use serde::{Deserialize, Serialize};

/// Version of the JSON layout of [`ResponseCurve`].
pub const SCHEMA_VERSION: u32 = 1;

/// One point of a response curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Continuation parameter value.
    pub parameter: f64,
    /// max over one period of |q| at the response DOF [m or rad].
    pub amplitude: f64,
    /// max over one period of |q_i| for every DOF i (or each of the curve's `dofs`).
    pub amplitudes: Vec<f64>,
    /// Stability by Hill's method, when computed.
    pub stable: Option<bool>,
    /// Floquet multipliers (re, im).
    pub multipliers: Vec<[f64; 2]>,
    /// Index into `events` when this point is a located special point.
    pub event: Option<usize>,
    /// Fourier coefficients, block by block [c₀ | c₁ | s₁ | …], n DOFs per block (or the
    /// curve's `dofs`).
    pub coefficients: Vec<f64>,
    /// The orbit's own frequency ω [rad/s] on a branch of free (autonomous) orbits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
}

/// A special point in physical terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveEvent {
    /// `fold`, `branch_point`, `period_doubling`, `neimark_sacker`, `hopf`, `cusp`.
    pub kind: String,
    /// Continuation parameter at the event.
    pub parameter: f64,
    /// The plotted measure at the event (true max |q| at the response DOF).
    pub amplitude: f64,
    /// Index of the event's point in `points`.
    pub point: usize,
    /// Located to the arclength tolerance (true) or only bracketed.
    pub located: bool,
    /// The crossing Floquet multiplier, when known.
    pub multiplier: Option<[f64; 2]>,
}

/// A response curve: the result of `frf` and `continuation` analyses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResponseCurve {
    /// Layout version of this file.
    pub schema_version: u32,
    /// `frf` or `continuation`.
    pub kind: String,
    /// Continuation parameter name (`omega` for an FRF).
    pub parameter: String,
    /// ω [rad/s] when it is held fixed (continuation in another parameter).
    pub omega: Option<f64>,
    /// The DOF whose amplitude is plotted.
    pub response_dof: usize,
    /// Its name when the model names its coordinates (`node4.x` on a reduced rotor).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub response_label: Option<String>,
    /// Number of DOFs.
    pub ndof: usize,
    /// The DOFs `amplitudes` and `coefficients` hold, in their order, when not every DOF
    /// (a large model reports its elements' DOFs and the response DOF, or the study's `dofs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<usize>>,
    /// Highest harmonic H.
    pub harmonics: usize,
    /// Subharmonic order ν.
    pub subharmonic: usize,
    /// AFT samples per period.
    pub samples: usize,
    /// Points in order along the branch.
    pub points: Vec<CurvePoint>,
    /// Located special points.
    pub events: Vec<CurveEvent>,
    /// How the run ended.
    pub status: Status,
    /// Work counters.
    pub stats: Stats,
    /// How the stability was computed: `hill_dense` (the companion matrix's QR),
    /// `hill_krylov` (shift-invert Arnoldi: condensed balances and large full ones), `monodromy` (shooting);
    /// absent without stability.
    #[serde(default)]
    pub stability_method: Option<String>,
    /// The mean order of the eigenproblem solved per stability evaluation, its cost: the
    /// dense Hill matrix's 2n(2H+1), the Krylov dimension of `hill_krylov`, the monodromy
    /// matrix's n (absent without stability).
    #[serde(default)]
    pub stability_order: Option<f64>,
}

/// A branch's events as a curve's, each with the amplitude of its point in `points`.
pub fn curve_events(
    events: &[crate::continuation::Event],
    points: &[CurvePoint],
) -> Vec<CurveEvent> {
    events
        .iter()
        .map(|e| CurveEvent {
            kind: e.kind.name().to_string(),
            parameter: e.parameter,
            amplitude: points[e.point].amplitude,
            point: e.point,
            located: e.located,
            multiplier: e.multiplier,
        })
        .collect()
}

/// Per-DOF max |q| of an HB state with `n` DOFs.
pub fn dof_amplitudes(state: &[f64], n: usize) -> Vec<f64> {
    let nb = state.len() / n;
    (0..n)
        .map(|d| {
            let c: Vec<f64> = (0..nb).map(|b| state[b * n + d]).collect();
            peak_amplitude(&c)
        })
        .collect()
}

/// Converts a branch of HB states of an `n`-DOF model into a response curve; `dofs`: the
/// DOFs its states hold when not every DOF (`response_dof` among them).
pub fn curve_from_branch(
    branch: Branch,
    kind: &str,
    omega: Option<f64>,
    response_dof: usize,
    n: usize,
    dofs: Option<&[usize]>,
    hb: &HarmonicOptions,
) -> ResponseCurve {
    let (held, at) = match dofs {
        Some(d) => (d.len(), d.iter().position(|&i| i == response_dof)),
        None => (n, Some(response_dof)),
    };
    let at = at.expect("the response DOF is reported");
    let points: Vec<CurvePoint> = branch
        .points
        .into_iter()
        .map(|p| {
            let amplitudes = dof_amplitudes(&p.state, held);
            CurvePoint {
                parameter: p.parameter,
                amplitude: amplitudes[at],
                amplitudes,
                stable: p.stable,
                multipliers: p.multipliers,
                event: p.event,
                coefficients: p.state,
                frequency: None,
            }
        })
        .collect();
    let events = curve_events(&branch.events, &points);
    ResponseCurve {
        schema_version: SCHEMA_VERSION,
        kind: kind.into(),
        parameter: branch.parameter,
        omega,
        response_dof,
        response_label: None,
        ndof: n,
        dofs: dofs.map(<[usize]>::to_vec),
        harmonics: hb.harmonics,
        subharmonic: hb.subharmonic,
        samples: hb.sample_count(),
        points,
        events,
        status: branch.status,
        stats: branch.stats,
        stability_method: None,
        stability_order: None,
    }
}

/// Continues the HB response of `system` in `param` from `from` to `to` (ω held at `omega`
/// unless `param` is ω), starting from the linear response.
#[allow(clippy::too_many_arguments)]
pub fn continue_response<S: SecondOrderSystem>(
    system: S,
    hb_opts: &HarmonicOptions,
    opts: &ContinuationOptions,
    param: ParamId,
    from: f64,
    to: f64,
    omega: f64,
    response_dof: usize,
    observer: &mut dyn Observer,
) -> ResponseCurve {
    let mut hb = response_balance(system, hb_opts, param, omega);
    continue_balance(&mut hb, (from, to), opts, response_dof, observer)
}

/// Continues the synchronous HB response of `system` in its spin speed Ω from `from` to `to`
/// [rad/s] with the excitation tied to it, ω = `order` · Ω (an unbalance turns at order 1):
/// the unbalance response of a nonlinear rotor, with every speed-dependent part of the model
/// (G, K_c, bearing tables, the unbalances' Ω²) following the speed.
#[allow(clippy::too_many_arguments)]
pub fn continue_in_speed<S: SecondOrderSystem>(
    system: S,
    hb_opts: &HarmonicOptions,
    opts: &ContinuationOptions,
    from: f64,
    to: f64,
    order: usize,
    response_dof: usize,
    observer: &mut dyn Observer,
) -> ResponseCurve {
    let mut hb = speed_balance(system, hb_opts, from, order);
    continue_balance(&mut hb, (from, to), opts, response_dof, observer)
}

/// The balance [`continue_response`] continues: in `param`, ω held at `omega` unless `param`
/// is ω, condensed when `hb_opts` ask for it or it pays ([`HarmonicOptions::condensed_on`]).
pub fn response_balance<S: SecondOrderSystem>(
    system: S,
    hb_opts: &HarmonicOptions,
    param: ParamId,
    omega: f64,
) -> HarmonicBalance<S> {
    condensed_if(HarmonicBalance::new(system, hb_opts, param, omega), hb_opts)
}

/// The balance [`continue_in_speed`] continues: in the speed from `from`, ω = `order` · Ω.
pub fn speed_balance<S: SecondOrderSystem>(
    system: S,
    hb_opts: &HarmonicOptions,
    from: f64,
    order: usize,
) -> HarmonicBalance<S> {
    let hb = HarmonicBalance::new(
        system,
        hb_opts,
        ParamId("speed".into()),
        from * order as f64,
    )
    .with_order(order as f64);
    condensed_if(hb, hb_opts)
}

/// `hb` condensed when `opts` ask for it or it pays ([`HarmonicOptions::condensed_on`]).
fn condensed_if<S: SecondOrderSystem>(
    hb: HarmonicBalance<S>,
    opts: &HarmonicOptions,
) -> HarmonicBalance<S> {
    if opts.condensed_on(&hb.system).is_some() {
        hb.condensed()
    } else {
        hb
    }
}

/// Continues `hb` (from [`response_balance`] or [`speed_balance`], perhaps
/// [`HarmonicBalance::reporting`] only some DOFs) in its parameter from `from` to `to`,
/// starting from the linear response: an `frf` in ω or the speed, a `continuation` in any
/// other parameter at its fixed ω.
pub fn continue_balance<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    (from, to): (f64, f64),
    opts: &ContinuationOptions,
    response_dof: usize,
    observer: &mut dyn Observer,
) -> ResponseCurve {
    let n = hb.ndof();
    let hb_opts = HarmonicOptions {
        harmonics: hb.harmonics(),
        samples: hb.samples(),
        subharmonic: hb.subharmonic(),
        condense: Some(hb.is_condensed()),
    };
    let param = hb.param().clone();
    let frf = param.is_omega() || hb.order.is_some();
    let (kind, omega) = if frf {
        ("frf", None)
    } else {
        ("continuation", Some(hb.omega))
    };
    let u0 = hb.linear_guess(from);
    let mut opts = opts.clone();
    if opts.state_scale == 0.0 {
        opts.state_scale = response_scale(hb, from, to, &u0);
    }
    let stability = opts.stability;
    let branch = Palc::new(&mut *hb, opts, from, to, &param.0, observer).run(u0);
    let method = if hb.hill_by_arnoldi() {
        "hill_krylov"
    } else {
        "hill_dense"
    };
    let dofs = hb.reported_dofs();
    let mut curve = curve_from_branch(branch, kind, omega, response_dof, n, dofs, &hb_opts);
    curve.stability_method = stability.then(|| method.to_string());
    curve.stability_order = hb.mean_stability_order().filter(|_| stability);
    curve
}

/// A response scale for the arclength metric: the largest linear response over a coarse
/// sweep of the range (so the resonance peak, not the start, sets the scale).
pub(crate) fn response_scale<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    from: f64,
    to: f64,
    u0: &[f64],
) -> f64 {
    let mut s = crate::linalg::norm_inf(u0);
    // Each sample is one dense LU of the HB operator: few for large models.
    let samples = if hb.dim() <= 200 { 24 } else { 4 };
    let size = |hb: &mut HarmonicBalance<S>, p: f64| {
        let m = crate::linalg::norm_inf(&hb.linear_guess(p));
        if m.is_finite() {
            m
        } else {
            0.0
        }
    };
    let at = |i: usize| from + (to - from) * i as f64 / samples as f64;
    let sizes: Vec<f64> = (0..=samples).map(|i| size(hb, at(i))).collect();
    s = sizes.iter().fold(s, |a, &b| a.max(b));
    // A lightly damped resonance of a finite-element model (n ≥ 4) is narrower than the
    // sample spacing: refine each sampled local maximum by golden-section search in its
    // bracket, so the peak sets the scale — at most 10³ × the sampled maximum, so that an
    // undamped asymptote still ends the branch as `unbounded`.
    let sampled = s;
    let refine = if hb.ndof() >= 4 { samples } else { 0 };
    for i in 1..refine {
        if sizes[i] >= sizes[i - 1] && sizes[i] >= sizes[i + 1] {
            let (mut a, mut b) = (at(i - 1), at(i + 1));
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..30 {
                let (c, d) = (b - g * (b - a), a + g * (b - a));
                let (fc, fd) = (size(hb, c), size(hb, d));
                s = s.max(fc).max(fd);
                if fc > fd {
                    b = d;
                } else {
                    a = c;
                }
            }
        }
    }
    s = s.min(1e3 * sampled);
    hb.apply_param(from);
    // The linear peak of a lightly damped system overstates a nonlinear one; a third of it
    // keeps the amplitude visible in the metric. The metric is a 2-norm over all n(2H+1)
    // unknowns: on a finite-element model (n ≥ 4) the scale grows as √n so that the many DOFs
    // moving together at a resonance do not shrink every step (the small models keep theirs).
    let n = hb.stride();
    let dofs = if n >= 4 { (n as f64).sqrt() } else { 1.0 };
    (s / 3.0 * dofs)
        .max(crate::linalg::norm_inf(u0))
        .max(1e-300)
}
