//! Pseudo-arclength continuation (Keller 1977) of F(u; p) = 0 with located special points.
//!
//! Unknowns y = (u, p) are measured in scaled coordinates z = (u/s_u, p/s_p), so that a step
//! `ds` is a fraction of the parameter range and of the response scale. Each step:
//!
//! 1. **Predictor** along the unit tangent t_k, bent by the last step's change of tangent:
//!    y = y_k + ds t_k + ½ ds² (t_k − t_{k−1}) / ds_{k−1}.
//! 2. **Corrector**: Newton on [F(y); ⟨t_k, y − y_k⟩ − ds] = 0. It first runs as a chord
//!    iteration on the factorisation already made at y_k (the bordered matrix
//!    [[F_u, F_p], [t_kᵀW]], W = diag(1/s²)), and only refactorises if that stalls (or from
//!    the start when the residual's Jacobian is cheap); it stops when the step, or the error
//!    its contraction bounds, is below the tolerance.
//! 3. **Tangent** at y_{k+1}: one LU of [[F_u, F_p], [t_kᵀW]] and one solve; bordering with the
//!    previous tangent keeps the direction through folds. The same LU gives the sign of the
//!    determinant (the branch-point test) and is reused by the next corrector, so a step costs
//!    about one LU.
//! 4. **Step control**: ds grows or shrinks with the corrector's iteration count, is halved on
//!    failure or when the tangent turns more than `max_turn` degrees.
//! 5. **Events**: sign changes of the test functions between y_k and y_{k+1} — the parameter
//!    component of the tangent (fold), the bordered determinant (branch point), the order
//!    statistic of |μ| that crosses 1 (period doubling, Neimark–Sacker) — are located by
//!    Illinois regula falsi on the arclength of the step, each trial point being solved on the
//!    same arclength constraint, to `event_tolerance` in scaled arclength ([`events`]).

use super::branch::{Branch, BranchPoint, Event};
use super::newton::{self, NewtonOptions};
use crate::linalg::{Lu, C64};
use crate::system::{Observer, Residual, Stats, Status};
use serde::{Deserialize, Serialize};

mod events;
mod switch;
use events::{Found, Test};

/// Numerical options of pseudo-arclength continuation. Steps are in scaled arclength: 1 is
/// the whole parameter range (or the response scale).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContinuationOptions {
    /// Initial step.
    pub step: f64,
    /// Smallest step before giving up with `step_size_too_small`.
    pub step_min: f64,
    /// Largest step.
    pub step_max: f64,
    /// Largest number of accepted steps.
    pub max_steps: usize,
    /// Corrector tolerance on the scaled Newton step.
    pub tolerance: f64,
    /// Largest number of corrector iterations per step.
    pub max_iterations: usize,
    /// Largest angle between successive tangents [deg].
    pub max_turn: f64,
    /// Compute Floquet multipliers and stability at every point.
    pub stability: bool,
    /// Detect and locate special points.
    pub events: bool,
    /// Tolerance of event location in scaled arclength.
    pub event_tolerance: f64,
    /// Scale of the unknowns u [their units]; 0 picks it from the problem.
    pub state_scale: f64,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            step: 0.01,
            step_min: 1e-7,
            step_max: 0.05,
            max_steps: 5000,
            tolerance: 1e-10,
            max_iterations: 12,
            max_turn: 12.0,
            stability: true,
            events: true,
            event_tolerance: 1e-9,
            state_scale: 0.0,
        }
    }
}

impl ContinuationOptions {
    /// Checks the options; returns the offending key and what was expected.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.step_min) {
            return Err(("step_min", "expected a finite number > 0".into()));
        }
        if !pos(self.step_max) || self.step_max < self.step_min {
            return Err(("step_max", "expected a finite number ≥ step_min".into()));
        }
        if !pos(self.step) || self.step < self.step_min || self.step > self.step_max {
            return Err((
                "step",
                "expected a finite number between step_min and step_max".into(),
            ));
        }
        if self.max_steps == 0 {
            return Err(("max_steps", "expected a whole number ≥ 1".into()));
        }
        if !pos(self.tolerance) || self.tolerance >= 1e-2 {
            return Err(("tolerance", "expected a number in (0, 0.01)".into()));
        }
        if self.max_iterations < 2 {
            return Err(("max_iterations", "expected a whole number ≥ 2".into()));
        }
        if !(self.max_turn > 0.0 && self.max_turn < 90.0) {
            return Err(("max_turn", "expected an angle in (0, 90) degrees".into()));
        }
        if !pos(self.event_tolerance) {
            return Err(("event_tolerance", "expected a finite number > 0".into()));
        }
        if !(self.state_scale.is_finite() && self.state_scale >= 0.0) {
            return Err((
                "state_scale",
                "expected 0 (automatic) or a finite number > 0".into(),
            ));
        }
        Ok(())
    }
}

/// |μ| above 1 + this counts as unstable.
const STABILITY_TOL: f64 = 1e-6;

/// The branch is declared unbounded ([`Status::Unbounded`]) when its largest unknown passes
/// this many response scales.
pub const UNBOUNDED_SCALES: f64 = 1e6;

/// Above this many response scales, a branch whose tangent has turned to the state axis
/// (|τ_p| below [`ASYMPTOTE_TAU`]) and hardly turns (less than [`ASYMPTOTE_TURN_DEG`]) is on an
/// asymptote: its step may grow past `step_max`, up to half the current norm, so that an
/// undamped resonance reaches [`UNBOUNDED_SCALES`] in a few dozen steps, not ~10⁸.
const ASYMPTOTE_SCALES: f64 = 10.0;
/// See [`ASYMPTOTE_SCALES`].
const ASYMPTOTE_TAU: f64 = 1e-3;
/// See [`ASYMPTOTE_SCALES`].
const ASYMPTOTE_TURN_DEG: f64 = 1.0;

/// When the start fails (an undamped HB problem is singular exactly at ω = ω_n/k, where the
/// free vibration at ω_n has the period of harmonic k), the start is retried this fraction of
/// the range inside it.
const START_NUDGE: f64 = 1e-9;

/// Corrector iterations per step that the step control aims for. Chord iterations are cheap
/// (one residual and one solve each) next to what every accepted point costs (a Jacobian, the
/// tangent's LU and, with stability, a Hill eigenproblem), so the target is set high: 8
/// instead of 6 takes the Duffing FRF of `studies/duffing_frf.toml` from 211 to 145 steps and
/// 26 % fewer instructions (callgrind), the contact FRF 4 % fewer, folds unchanged to 1e-9.
const TARGET_ITERATIONS: f64 = 8.0;

/// Test-function values at one point.
#[derive(Clone, Debug)]
struct Tests {
    tau_p: f64,
    det_sign: f64,
    log_det: f64,
    multipliers: Option<Vec<C64>>,
}

impl Tests {
    fn unstable(&self) -> Option<usize> {
        self.multipliers
            .as_ref()
            .map(|m| m.iter().filter(|z| z.norm() > 1.0 + STABILITY_TOL).count())
    }
    /// |μ| sorted descending.
    fn moduli(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self
            .multipliers
            .as_ref()
            .map(|m| m.iter().map(|z| z.norm()).collect())
            .unwrap_or_default();
        v.sort_by(|a, b| b.partial_cmp(a).unwrap_or(std::cmp::Ordering::Equal));
        v
    }
}

/// A point with its tangent and tests.
#[derive(Clone, Debug)]
struct Node {
    y: Vec<f64>,
    t: Vec<f64>,
    tests: Tests,
}

/// Pseudo-arclength continuation of a [`Residual`] from a start point towards a parameter
/// bound. `init` finds the first point; `step` advances one accepted step; `run` does both.
pub struct Palc<'a, R: Residual + ?Sized> {
    r: &'a mut R,
    opts: ContinuationOptions,
    n: usize,
    p_start: f64,
    p_end: f64,
    /// The parameter range the branch may use (default: between start and end).
    bounds: (f64, f64),
    w: Vec<f64>,
    scale: Vec<f64>,
    ds: f64,
    base: Option<Node>,
    /// dt/ds over the last accepted step (the predictor's second-order term), once known.
    curvature: Option<Vec<f64>>,
    lu_base: Lu,
    lu_new: Lu,
    lu_trial: Lu,
    fp: Vec<f64>,
    g: Vec<f64>,
    arclength: f64,
    base_arclength: f64,
    /// The result so far.
    pub branch: Branch,
    observer: &'a mut dyn Observer,
}

/// What one call to [`Palc::step`] did.
#[derive(Clone, Debug, PartialEq)]
pub enum StepOutcome {
    /// A step was accepted; more may follow.
    Continue,
    /// The run is over with this status.
    Done(Status),
}

impl<'a, R: Residual + ?Sized> Palc<'a, R> {
    /// With the branch free to use [lo, hi] ⊇ [start, end] (a branch started inside a range
    /// that turns at a fold and comes back past its start, as limit cycles from a subcritical
    /// Hopf point do, goes on to the range's other end).
    pub fn with_bounds(mut self, lo: f64, hi: f64) -> Self {
        let (a, b) = (self.p_start.min(self.p_end), self.p_start.max(self.p_end));
        self.bounds = (lo.min(a), hi.max(b));
        self
    }

    /// Continuation of `r` from the guess `u0` at `p_start` towards `p_end`; the branch stops
    /// when it leaves [min(p_start, p_end), max(p_start, p_end)] (or [`Palc::with_bounds`]).
    pub fn new(
        r: &'a mut R,
        opts: ContinuationOptions,
        p_start: f64,
        p_end: f64,
        parameter_name: &str,
        observer: &'a mut dyn Observer,
    ) -> Self {
        let n = r.dim();
        Palc {
            n,
            p_start,
            p_end,
            bounds: (p_start.min(p_end), p_start.max(p_end)),
            w: vec![1.0; n + 1],
            scale: vec![1.0; n + 1],
            ds: opts.step,
            base: None,
            curvature: None,
            lu_base: Lu::new(n + 1),
            lu_new: Lu::new(n + 1),
            lu_trial: Lu::new(n + 1),
            fp: vec![0.0; n],
            g: vec![0.0; n + 1],
            arclength: 0.0,
            base_arclength: 0.0,
            branch: Branch {
                parameter: parameter_name.to_string(),
                points: Vec::new(),
                events: Vec::new(),
                status: Status::Success,
                stats: Stats::default(),
            },
            opts,
            r,
            observer,
        }
    }

    /// Solves for the first point from `u0` at `p_start`, sets the scales and the tangent
    /// pointing towards `p_end`.
    pub fn init(&mut self, u0: Vec<f64>) -> StepOutcome {
        let first = match self.start(u0.clone(), self.p_start) {
            Ok(node) => node,
            Err(status) => {
                // A start on a singular point (e.g. an undamped harmonic at exact resonance,
                // where the periodic solution is not unique) is retried just inside the range.
                let p = self.p_start + START_NUDGE * (self.p_end - self.p_start);
                match self.start(u0, p) {
                    Ok(node) => node,
                    Err(_) => return self.finish(status),
                }
            }
        };
        self.push_point(&first, None);
        std::mem::swap(&mut self.lu_base, &mut self.lu_new);
        self.base = Some(first);
        StepOutcome::Continue
    }

    /// Newton from `u0` at `p0`, the scales, and the start tangent towards `p_end`.
    fn start(&mut self, mut u0: Vec<f64>, p0: f64) -> Result<Node, Status> {
        let n = self.n;
        let su = if self.opts.state_scale > 0.0 {
            self.opts.state_scale
        } else {
            crate::linalg::norm_inf(&u0).max(1e-300)
        };
        let nopts = NewtonOptions {
            tolerance: self.opts.tolerance,
            max_iterations: 4 * self.opts.max_iterations,
            scale: su,
        };
        let rep = newton::solve(self.r, &mut u0, p0, &nopts, &mut self.branch.stats);
        if !rep.converged {
            return Err(Status::start_failed(rep.residual));
        }
        let su = if self.opts.state_scale > 0.0 {
            self.opts.state_scale
        } else {
            crate::linalg::norm_inf(&u0).max(su).max(1e-300)
        };
        let sp = (self.p_end - self.p_start).abs().max(1e-300);
        for i in 0..n {
            self.scale[i] = su;
        }
        self.scale[n] = sp;
        for i in 0..=n {
            self.w[i] = 1.0 / (self.scale[i] * self.scale[i]);
        }
        let mut y = u0;
        y.push(p0);
        // Start tangent: bordering row e_p, oriented towards p_end.
        let mut row = vec![0.0; n + 1];
        row[n] = (self.p_end - self.p_start).signum() / self.w[n];
        self.evaluate(&y, &row, Which::New, true)
            .ok_or(Status::start_failed(f64::NAN))
    }

    /// Runs `init` then `step` until done; returns the branch.
    pub fn run(mut self, u0: Vec<f64>) -> Branch {
        if let StepOutcome::Done(_) = self.init(u0) {
            return self.branch;
        }
        while let StepOutcome::Continue = self.step() {}
        self.branch
    }

    /// The scale of the unknowns u in use (their units).
    pub fn state_scale(&self) -> f64 {
        self.scale[0]
    }

    /// Sets the scale of the unknowns u to `su` between steps, for families whose size
    /// changes by decades (NNM backbones from 1e-2 to 1e2): the corrector's tolerance and the
    /// metric stay relative to the solution's size. The base tangent is renormalised in the
    /// new metric and its bordered system refactorised; the step, in scaled arclength, is
    /// kept (the reported arclength changes units at this point).
    pub fn rescale(&mut self, su: f64) {
        let n = self.n;
        if !(su.is_finite() && su > 0.0) || self.base.is_none() {
            return;
        }
        for i in 0..n {
            self.scale[i] = su;
            self.w[i] = 1.0 / (su * su);
        }
        let Some(mut base) = self.base.take() else {
            return;
        };
        let norm = self.inner(&base.t, &base.t).sqrt();
        if norm.is_finite() && norm > 0.0 {
            base.t.iter_mut().for_each(|x| *x /= norm);
        }
        self.factor_bordered(Which::New, &base.y, &base.t);
        std::mem::swap(&mut self.lu_base, &mut self.lu_new);
        self.curvature = None;
        self.base = Some(base);
    }

    fn finish(&mut self, status: Status) -> StepOutcome {
        self.branch.status = status.clone();
        StepOutcome::Done(status)
    }

    fn inner(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.w)
            .map(|((x, y), w)| x * y * w)
            .sum()
    }

    /// Assembles [[F_u, F_p], [rowᵀW]] at `y` into the chosen LU and factorises it.
    fn factor_bordered(&mut self, which: Which, y: &[f64], row: &[f64]) {
        let n = self.n;
        let (u, p) = (&y[..n], y[n]);
        let lu = match which {
            Which::New => &mut self.lu_new,
            Which::Trial => &mut self.lu_trial,
        };
        {
            let mut a = lu.storage_mut();
            self.r
                .jacobian_into(u, p, a.rb_mut().submatrix_mut(0, 0, n, n));
            self.r.dfdp_into(u, p, &mut self.fp);
            for i in 0..n {
                a[(i, n)] = self.fp[i];
            }
            for j in 0..=n {
                a[(n, j)] = row[j] * self.w[j];
            }
        }
        lu.factor_stored();
        self.branch.stats.jacobians += 1;
        self.branch.stats.factorizations += 1;
    }

    /// Jacobian, bordered LU with `row` (a tangent, in y-space), tangent, tests at `y`.
    fn evaluate(&mut self, y: &[f64], row: &[f64], which: Which, floquet: bool) -> Option<Node> {
        let n = self.n;
        let (u, p) = (&y[..n], y[n]);
        self.factor_bordered(which, y, row);
        let lu = match which {
            Which::New => &mut self.lu_new,
            Which::Trial => &mut self.lu_trial,
        };
        let mut t = vec![0.0; n + 1];
        t[n] = 1.0;
        lu.solve_in_place(&mut t);
        let norm = t
            .iter()
            .zip(&self.w)
            .map(|(x, w)| x * x * w)
            .sum::<f64>()
            .sqrt();
        if !norm.is_finite() || norm == 0.0 {
            return None;
        }
        t.iter_mut().for_each(|x| *x /= norm);
        let (det_sign, log_det) = (lu.det_sign(), lu.log_abs_det());
        let multipliers = if self.opts.stability && floquet {
            self.branch.stats.eigen_solves += 1;
            self.r.floquet_multipliers(u, p)
        } else {
            None
        };
        Some(Node {
            y: y.to_vec(),
            tests: Tests {
                tau_p: t[n],
                det_sign,
                log_det,
                multipliers,
            },
            t,
        })
    }

    /// Corrector from `base` at arclength `s` along its tangent: chord on `lu_base`, then full
    /// Newton on `lu_trial` if the chord stalls. Returns the point and the iterations used.
    /// An iteration that stops contracting (θ ≥ ½) with its step already below `floor` (≥ the
    /// tolerance) is accepted as it is: the residual's noise floor, which a nearly singular
    /// Jacobian amplifies near a branch point (event location passes 1e3 × the tolerance).
    fn correct(
        &mut self,
        base_y: &[f64],
        base_t: &[f64],
        s: f64,
        floor: f64,
    ) -> Option<(Vec<f64>, usize)> {
        let n = self.n;
        // Predictor: along the tangent, bent by the last step's change of tangent.
        let mut y: Vec<f64> = base_y.iter().zip(base_t).map(|(a, t)| a + s * t).collect();
        if let Some(k) = &self.curvature {
            for (yi, ki) in y.iter_mut().zip(k) {
                *yi += 0.5 * s * s * ki;
            }
        }
        let tol = self.opts.tolerance;
        let max_it = self.opts.max_iterations;
        let mut last = f64::INFINITY;
        let mut full = self.r.prefers_newton();
        let mut growing = false;
        for it in 0..max_it {
            self.r.residual_into(&y[..n], y[n], &mut self.g[..n]);
            self.branch.stats.residuals += 1;
            let mut arc = -s;
            for i in 0..=n {
                arc += base_t[i] * self.w[i] * (y[i] - base_y[i]);
            }
            self.g[n] = arc;
            if full {
                self.factor_bordered(Which::Trial, &y, base_t);
                let lu = &mut self.lu_trial;
                lu.solve_in_place(&mut self.g);
            } else {
                self.lu_base.solve_in_place(&mut self.g);
            }
            self.branch.stats.newton_iterations += 1;
            let mut step = 0.0f64;
            for i in 0..=n {
                y[i] -= self.g[i];
                step = step.max(self.g[i].abs() / self.scale[i]);
            }
            if !step.is_finite() {
                return None;
            }
            // Converged: this step is below the tolerance, or Newton contracts so fast that
            // the error left after it, at most θ/(1 − θ) of the step (θ the contraction), is
            // (Deuflhard 2004, *Newton Methods for Nonlinear Problems*, §2.1).
            let theta = step / last;
            if step <= tol || (full && it > 0 && theta < 0.5 && theta / (1.0 - theta) * step <= tol)
            {
                return Some((y, it + 1));
            }
            if it > 0 && theta >= 0.5 && step <= floor {
                return Some((y, it + 1));
            }
            // Full Newton that grows its step twice running diverges (Deuflhard 2004, §3.1.3:
            // θ ≥ 1): the step is rejected now rather than after max_iterations evaluations,
            // each dearer than the last for a shooting residual on an orbit that blows up.
            if full && it >= 2 && theta > 1.0 && growing {
                return None;
            }
            growing = full && it >= 1 && theta > 1.0;
            // Chord too slow (contraction worse than 1/2) or diverging: switch to full Newton.
            if !full && it >= 1 && step > 0.5 * last {
                full = true;
            }
            last = step;
        }
        None
    }

    /// Newton at the parameter value `p` exactly, from `y` (bordered with p's unit row);
    /// `None` if it does not converge.
    fn land(&mut self, y: &[f64], p: f64) -> Option<Vec<f64>> {
        let n = self.n;
        let mut y = y.to_vec();
        y[n] = p;
        let mut row = vec![0.0; n + 1];
        row[n] = 1.0;
        for _ in 0..self.opts.max_iterations {
            self.r.residual_into(&y[..n], p, &mut self.g[..n]);
            self.branch.stats.residuals += 1;
            self.g[n] = 0.0;
            self.factor_bordered(Which::Trial, &y, &row);
            self.lu_trial.solve_in_place(&mut self.g);
            self.branch.stats.newton_iterations += 1;
            let mut step = 0.0f64;
            for i in 0..n {
                y[i] -= self.g[i];
                step = step.max(self.g[i].abs() / self.scale[i]);
            }
            if !step.is_finite() {
                return None;
            }
            if step <= self.opts.tolerance {
                return Some(y);
            }
        }
        None
    }

    /// The Floquet multipliers of `node` when stability is on and it has none yet.
    fn add_multipliers(&mut self, node: &mut Node) {
        if self.opts.stability && node.tests.multipliers.is_none() {
            let n = self.n;
            self.branch.stats.eigen_solves += 1;
            node.tests.multipliers = self.r.floquet_multipliers(&node.y[..n], node.y[n]);
        }
    }

    fn push_point(&mut self, node: &Node, event: Option<usize>) {
        let n = self.n;
        let stable = node.tests.unstable().map(|k| k == 0);
        let multipliers = node
            .tests
            .multipliers
            .as_ref()
            .map(|m| m.iter().map(|z| [z.re, z.im]).collect())
            .unwrap_or_default();
        let state = self.r.reported_state(&node.y[..n], node.y[n]);
        self.observer.point(node.y[n], &state, stable);
        self.branch.points.push(BranchPoint {
            parameter: node.y[n],
            state,
            arclength: self.arclength,
            stable,
            multipliers,
            event,
        });
    }

    /// One accepted step (with any special points inside it), or the end of the run.
    pub fn step(&mut self) -> StepOutcome {
        let n = self.n;
        let Some(base) = self.base.clone() else {
            return self.finish(Status::start_failed(f64::NAN));
        };
        if self.branch.stats.steps >= self.opts.max_steps {
            return self.finish(Status::MaxSteps {
                steps: self.branch.stats.steps,
            });
        }
        let (lo, hi) = self.bounds;
        loop {
            if crate::system::interrupt::requested() {
                return self.finish(Status::Interrupted { at: base.y[n] });
            }
            if self.ds < self.opts.step_min {
                return self.finish(Status::StepSizeTooSmall { at: base.y[n] });
            }
            let ds = self.ds;
            let Some((mut y, iters)) = self.correct(&base.y, &base.t, ds, self.opts.tolerance)
            else {
                self.reject();
                continue;
            };
            // Leaving the parameter range: land exactly on the bound.
            let mut s_end = ds;
            let mut finishing = false;
            if y[n] > hi || y[n] < lo {
                let bound = if y[n] > hi { hi } else { lo };
                let f0 = base.y[n] - bound;
                let f1 = y[n] - bound;
                if f0 == 0.0 {
                    return self.finish(Status::Success);
                }
                match self.locate(Test::Bound { value: bound }, ds, f0, f1) {
                    Some((s, node, _)) => {
                        // Located to the event tolerance; solved again on the bound itself.
                        y = self.land(&node.y, bound).unwrap_or_else(|| {
                            let mut y = node.y.clone();
                            y[n] = y[n].clamp(lo, hi);
                            y
                        });
                        s_end = s;
                        finishing = true;
                    }
                    None => {
                        self.reject();
                        continue;
                    }
                }
            }
            // Stability only once the step is accepted (a rejected turn wastes no
            // eigenproblem).
            let Some(mut node) = self.evaluate(&y, &base.t, Which::New, false) else {
                self.reject();
                continue;
            };
            if !node.y.iter().all(|v| v.is_finite()) {
                return self.finish(Status::NonFinite { at: base.y[n] });
            }
            let cos = self.inner(&base.t, &node.t);
            let max_cos = self.opts.max_turn.to_radians().cos();
            if cos < max_cos && ds > 4.0 * self.opts.step_min && !finishing {
                self.reject();
                continue;
            }
            self.add_multipliers(&mut node);
            // Special points inside the step.
            let mut found: Vec<Found> = Vec::new();
            if self.opts.events {
                found = self.detect(&base, &node, s_end);
            }
            found.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
            for (s, kind, enode, located, multiplier) in found {
                self.arclength = self.base_arclength + s;
                let idx = self.branch.events.len();
                self.branch.events.push(Event {
                    kind,
                    point: self.branch.points.len(),
                    parameter: enode.y[n],
                    located,
                    multiplier,
                });
                self.push_point(&enode, Some(idx));
            }
            self.arclength = self.base_arclength + s_end;
            self.base_arclength = self.arclength;
            self.push_point(&node, None);
            self.branch.stats.steps += 1;
            std::mem::swap(&mut self.lu_base, &mut self.lu_new);
            self.curvature = (s_end > 0.0).then(|| {
                node.t
                    .iter()
                    .zip(&base.t)
                    .map(|(a, b)| (a - b) / s_end)
                    .collect()
            });
            self.base = Some(node);
            self.observer
                .progress(((y[n] - self.p_start) / (self.p_end - self.p_start)).clamp(0.0, 1.0));
            if finishing {
                return self.finish(Status::Success);
            }
            let norm = crate::linalg::norm_inf(&y[..n]) / self.scale[0];
            if norm > UNBOUNDED_SCALES {
                return self.finish(Status::Unbounded {
                    at: y[n],
                    norm: norm * self.scale[0],
                    bound: UNBOUNDED_SCALES * self.scale[0],
                });
            }
            // Step adaptation on the corrector's work.
            let factor = (TARGET_ITERATIONS / iters.max(1) as f64).clamp(0.5, 1.6);
            let factor = if cos < (0.5 * self.opts.max_turn).to_radians().cos() {
                factor.min(1.0)
            } else {
                factor
            };
            let asymptote = norm > ASYMPTOTE_SCALES
                && self.base.as_ref().map_or(0.0, |b| b.tests.tau_p).abs() < ASYMPTOTE_TAU
                && cos > ASYMPTOTE_TURN_DEG.to_radians().cos();
            let step_max = if asymptote {
                self.opts.step_max.max(0.5 * norm)
            } else {
                self.opts.step_max
            };
            self.ds = (self.ds * factor).clamp(self.opts.step_min, step_max);
            return StepOutcome::Continue;
        }
    }

    fn reject(&mut self) {
        self.branch.stats.rejected_steps += 1;
        self.ds *= 0.5;
    }
}

#[derive(Clone, Copy)]
enum Which {
    New,
    Trial,
}

use faer::reborrow::ReborrowMut;
