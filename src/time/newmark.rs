//! Newmark's average-acceleration rule and the HHT-α method (Hilber, Hughes & Taylor,
//! *Earthquake Eng. Struct. Dyn.* 5:283, 1977; Hughes, *The Finite Element Method*, 1987,
//! §9.3) for M q'' + C q̇ + K q + f_nl(q, q̇) = f_ext(t; ω).
//!
//! With α ∈ [−1/3, 0], β = (1 − α)²/4, γ = 1/2 − α and step h, the new acceleration a₁
//! solves the equilibrium at the shifted time t_α = t₀ + (1 + α) h
//!
//! M a₁ + (1+α) [C v₁ + K q₁ + f_nl(q₁, v₁)] − α [C v₀ + K q₀ + f_nl(q₀, v₀)] = f_ext(t_α),
//! q₁ = q₀ + h v₀ + h² [(½ − β) a₀ + β a₁],   v₁ = v₀ + h [(1 − γ) a₀ + γ a₁],
//!
//! by Newton's method on a₁ with the tangent M + (1+α)[γh (C + ∂f/∂q̇) + βh² (K + ∂f/∂q)].
//! α = 0 is the trapezoidal (average acceleration) rule: 2nd order, unconditionally stable, no
//! numerical damping; α < 0 damps high frequencies and stays 2nd order.

use super::IntegratorStats;
use crate::linalg::{norm_inf, Columns, Lu};
use crate::system::{Context, ElementScratch, SecondOrderSystem, Status};
use serde::{Deserialize, Serialize};

/// Halvings of a step whose corrector failed.
const MAX_SPLITS: u32 = 8;

/// Options of [`Newmark`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NewmarkOptions {
    /// Time step h [s] (> 0).
    pub dt: f64,
    /// HHT α ∈ [−1/3, 0]; 0 is Newmark's average acceleration.
    pub alpha: f64,
    /// Newton converges when the displacement increment βh²‖Δa‖∞ ≤ tolerance·(‖q‖∞ + tolerance).
    pub tolerance: f64,
    /// Newton iterations per step before `CorrectorFailed`.
    pub max_iterations: usize,
    /// Largest number of steps per `integrate_to` run (or between budget resets).
    pub max_steps: usize,
}

impl Default for NewmarkOptions {
    fn default() -> Self {
        NewmarkOptions {
            dt: 1e-2,
            alpha: 0.0,
            tolerance: 1e-12,
            max_iterations: 20,
            max_steps: 10_000_000,
        }
    }
}

impl NewmarkOptions {
    /// Checks the options; the message names the offending key.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(format!("dt: expected a finite number > 0, got {}", self.dt));
        }
        if !(-1.0 / 3.0..=0.0).contains(&self.alpha) {
            return Err(format!(
                "alpha: expected a number in [-1/3, 0], got {}",
                self.alpha
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1e-2) {
            return Err(format!(
                "tolerance: expected a number in (0, 0.01), got {}",
                self.tolerance
            ));
        }
        if self.max_iterations == 0 {
            return Err("max_iterations: expected a whole number ≥ 1".into());
        }
        if self.max_steps == 0 {
            return Err("max_steps: expected a whole number ≥ 1".into());
        }
        Ok(())
    }
}

/// Newmark / HHT-α integrator with fixed step `dt` (a step reaching a target time of
/// [`Newmark::integrate_to`] or the stop time is shortened to land on it).
///
/// Newton's tangent is factorised once and kept while it converges fast (modified Newton):
/// a linear system at a steady speed is factorised once per step size for the whole run, a
/// run-up or a contact only when the stale tangent slows the iteration down.
pub struct Newmark {
    n: usize,
    opts: NewmarkOptions,
    omega: f64,
    t: f64,
    t_prev: f64,
    /// State [q; q̇] and acceleration, now and at the start of the last step.
    x: Vec<f64>,
    a: Vec<f64>,
    x_prev: Vec<f64>,
    a_prev: Vec<f64>,
    /// Newton's iterate [q₁; v₁], a₁.
    x1: Vec<f64>,
    a1: Vec<f64>,
    /// α-weighted old internal force C v₀ + K q₀ + f_nl(q₀, v₀).
    g0: Vec<f64>,
    r: Vec<f64>,
    f: Vec<f64>,
    tmp: Vec<f64>,
    /// The non-zeros of M, K, C (K and C re-read when the speed moves).
    m: Columns,
    k: Columns,
    c: Columns,
    scratch: ElementScratch,
    lu: Lu,
    /// Step size the factorised tangent belongs to (NaN: none).
    lu_h: f64,
    t_stop: Option<f64>,
    attempts: usize,
    stats: IntegratorStats,
    ready: bool,
}

/// Newton's contraction factor above which a stale tangent is refactorised within a step.
const SLOW: f64 = 0.2;
/// Contraction factor of a converged step above which the next step refactorises: a
/// factorisation costs about 20 iterations, and a tangent this stale costs an iteration or two
/// per step (ROSS's compressor run-up: 59 factorisations, 3.7 iterations per step, against 2
/// and 7.2 when the tangent is kept).
const DRIFTED: f64 = 0.005;

impl Newmark {
    /// An integrator for `ndof` degrees of freedom.
    pub fn new(ndof: usize, opts: NewmarkOptions) -> Self {
        let v = |len: usize| vec![0.0; len];
        Newmark {
            n: ndof,
            opts,
            omega: 0.0,
            t: 0.0,
            t_prev: 0.0,
            x: v(2 * ndof),
            a: v(ndof),
            x_prev: v(2 * ndof),
            a_prev: v(ndof),
            x1: v(2 * ndof),
            a1: v(ndof),
            g0: v(ndof),
            r: v(ndof),
            f: v(ndof),
            tmp: v(ndof),
            m: Columns::default(),
            k: Columns::default(),
            c: Columns::default(),
            scratch: ElementScratch::default(),
            lu: Lu::new(ndof),
            lu_h: f64::NAN,
            t_stop: None,
            attempts: 0,
            stats: IntegratorStats::default(),
            ready: false,
        }
    }

    /// Internal force C v + K q + f_nl(q, v) at the state x = [q; v] into `out`.
    fn internal<S: SecondOrderSystem>(&mut self, sys: &S, ctx: &Context, which: State) {
        let n = self.n;
        let x = match which {
            State::Now => &self.x,
            State::Iterate => &self.x1,
        };
        let (q, v) = x.split_at(n);
        self.tmp.iter_mut().for_each(|x| *x = 0.0);
        if !sys.nonlinear().is_empty() {
            self.scratch
                .add_forces(sys.nonlinear(), ctx, q, v, &mut self.tmp);
        }
        let out = match which {
            State::Now => &mut self.g0,
            State::Iterate => &mut self.r,
        };
        out.copy_from_slice(&self.tmp);
        self.k.mul_add(1.0, q, out);
        self.c.mul_add(1.0, v, out);
    }

    /// Starts at (t0, q0, v0) with excitation frequency `omega` [rad/s]; solves
    /// M a₀ = f_ext − C v₀ − K q₀ − f_nl. `Err(StartFailed)` when M is singular or the
    /// start is not finite.
    pub fn init<S: SecondOrderSystem>(
        &mut self,
        sys: &mut S,
        omega: f64,
        t0: f64,
        q0: &[f64],
        v0: &[f64],
    ) -> Result<(), Status> {
        let n = self.n;
        assert_eq!(q0.len(), n, "Newmark::init: q0 of the wrong length");
        assert_eq!(v0.len(), n, "Newmark::init: v0 of the wrong length");
        self.ready = false;
        self.omega = omega;
        self.t = t0;
        self.t_prev = t0;
        sys.follow_spin(t0);
        match sys.sparse_pattern() {
            Some((start, row)) => {
                for m in [&mut self.m, &mut self.c, &mut self.k] {
                    m.set_pattern(start, row);
                }
            }
            None => self.m.fill_from(sys.mass().as_ref()),
        }
        self.read_matrices(sys);
        self.scratch = ElementScratch::for_elements(sys.nonlinear());
        self.x[..n].copy_from_slice(q0);
        self.x[n..].copy_from_slice(v0);
        self.internal(sys, &Context::of(sys, t0, omega), State::Now);
        sys.external_force_into(t0, omega, &mut self.f);
        for i in 0..n {
            self.a[i] = self.f[i] - self.g0[i];
        }
        self.lu.factor(sys.mass().as_ref());
        self.lu_h = f64::NAN;
        self.stats.factorizations += 1;
        if n > 0 && self.lu.pivot_ratio() < 1e-14 {
            return Err(Status::start_failed(f64::NAN));
        }
        self.lu.solve_in_place(&mut self.a);
        self.stats.rhs_evaluations += 1;
        if self.a.iter().chain(&self.x).any(|x| !x.is_finite()) {
            return Err(Status::start_failed(f64::NAN));
        }
        self.x_prev.copy_from_slice(&self.x);
        self.a_prev.copy_from_slice(&self.a);
        self.ready = true;
        Ok(())
    }

    /// Re-reads C and K (and M on a sparse system, whose values come together) at the
    /// system's current speed: O(nnz) on sparse systems.
    fn read_matrices<S: SecondOrderSystem>(&mut self, sys: &S) {
        if sys.sparse_pattern().is_some() {
            sys.sparse_values_into([
                self.m.values_mut(),
                self.c.values_mut(),
                self.k.values_mut(),
            ]);
        } else {
            self.k.fill_from(sys.stiffness().as_ref());
            self.c.fill_from(sys.damping().as_ref());
        }
    }

    /// Current time [s].
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Start of the last step [s].
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }
    /// State [q; q̇].
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// Displacements q.
    pub fn q(&self) -> &[f64] {
        &self.x[..self.n]
    }
    /// Velocities q̇.
    pub fn v(&self) -> &[f64] {
        &self.x[self.n..]
    }
    /// Accelerations q̈.
    pub fn a(&self) -> &[f64] {
        &self.a
    }
    /// Work counters.
    pub fn stats(&self) -> &IntegratorStats {
        &self.stats
    }
    /// Sets (or clears) a time the steps will not pass: the step reaching it is shortened.
    pub fn set_stop(&mut self, t_stop: Option<f64>) {
        self.t_stop = t_stop;
    }
    /// Resets the step counter that `max_steps` limits.
    pub fn reset_step_budget(&mut self) {
        self.attempts = 0;
    }

    /// The state [q; q̇] at t in the last step [t_prev, t]: cubic Hermite interpolation of q
    /// from (q, q̇) and of q̇ from (q̇, q̈) at both ends (third-order, inside the method's
    /// second-order accuracy). Outside the step it extrapolates.
    pub fn dense_into(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let h = self.t - self.t_prev;
        if h == 0.0 {
            out.copy_from_slice(&self.x);
            return;
        }
        let s = (t - self.t_prev) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            (s3 - 2.0 * s2 + s) * h,
            3.0 * s2 - 2.0 * s3,
            (s3 - s2) * h,
        );
        let (x0, x1) = (&self.x_prev, &self.x);
        for i in 0..n {
            out[i] = h00 * x0[i] + h10 * x0[n + i] + h01 * x1[i] + h11 * x1[n + i];
            out[n + i] = h00 * x0[n + i] + h10 * self.a_prev[i] + h01 * x1[n + i] + h11 * self.a[i];
        }
    }

    /// One step of length `dt` (shortened to land on the stop time).
    pub fn step<S: SecondOrderSystem>(&mut self, sys: &mut S) -> Result<(), Status> {
        let mut h = self.opts.dt;
        if let Some(ts) = self.t_stop {
            if self.t + h * (1.0 + 1e-9) >= ts {
                h = ts - self.t;
            }
        }
        self.step_by(sys, h)?;
        if let Some(ts) = self.t_stop {
            if (self.t - ts).abs() <= 1e-9 * self.opts.dt {
                self.t = ts;
            }
        }
        Ok(())
    }

    /// q₁, v₁ of the iterate a₁.
    fn predict(&mut self, h: f64, beta: f64, gamma: f64) {
        let n = self.n;
        for i in 0..n {
            let (q, v, a, a1) = (self.x[i], self.x[n + i], self.a[i], self.a1[i]);
            self.x1[i] = q + h * v + h * h * ((0.5 - beta) * a + beta * a1);
            self.x1[n + i] = v + h * ((1.0 - gamma) * a + gamma * a1);
        }
    }

    /// Factorises the tangent M + (1+α)(γh C_t + βh² K_t) at the iterate.
    fn factor_tangent<S: SecondOrderSystem>(&mut self, sys: &S, ctx: &Context, h: f64) {
        let n = self.n;
        let al = self.opts.alpha;
        let beta = (1.0 - al) * (1.0 - al) / 4.0;
        let gamma = 0.5 - al;
        let (ck, cc) = ((1.0 + al) * beta * h * h, (1.0 + al) * gamma * h);
        let mut s = self.lu.storage_mut();
        for j in 0..n {
            for i in 0..n {
                s[(i, j)] = 0.0;
            }
        }
        self.m.add_scaled_to(1.0, s.as_mut());
        self.c.add_scaled_to(cc, s.as_mut());
        self.k.add_scaled_to(ck, s.as_mut());
        if !sys.nonlinear().is_empty() {
            let (q, v) = self.x1.split_at(n);
            self.scratch
                .add_jacobians(sys.nonlinear(), ctx, q, v, |i, j, k, c| {
                    s[(i, j)] += cc * c + ck * k;
                });
        }
        self.lu.factor_stored();
        self.lu_h = h;
        self.stats.factorizations += 1;
    }

    /// One step of length `h`. Where Newton does not converge the step is retried as two
    /// halves, down to h/2⁸ (a non-smooth force, such as a π film whose velocity vector turns
    /// through zero, can stall it at one step size and not at a smaller one);
    /// `Err(CorrectorFailed)` if that fails too (the state stays at the start of the failed
    /// part), `Err(BearingContact)` when a journal is at its wall, `Err(NonFinite)` on
    /// blow-up, `Err(MaxSteps)` when the step budget is used up.
    pub fn step_by<S: SecondOrderSystem>(&mut self, sys: &mut S, h: f64) -> Result<(), Status> {
        self.step_split(sys, h, 0)
    }

    fn step_split<S: SecondOrderSystem>(
        &mut self,
        sys: &mut S,
        h: f64,
        depth: u32,
    ) -> Result<(), Status> {
        match self.try_step(sys, h) {
            Err(Status::CorrectorFailed { .. }) if depth < MAX_SPLITS => {
                self.step_split(sys, 0.5 * h, depth + 1)?;
                self.step_split(sys, 0.5 * h, depth + 1)
            }
            // A journal driven into its bearing's wall (where the film is held at its limit
            // eccentricity) is the physics' end, not the corrector's: judged on the last,
            // shortest try (a longer step's diverged iterate may lie anywhere).
            Err(Status::CorrectorFailed { .. })
                if crate::system::film_contact(sys.nonlinear(), &self.x1[..self.n]) =>
            {
                Err(Status::BearingContact { at: self.t })
            }
            r => r,
        }
    }

    /// One Newmark step of length `h` (no splitting).
    fn try_step<S: SecondOrderSystem>(&mut self, sys: &mut S, h: f64) -> Result<(), Status> {
        if !self.ready {
            return Err(Status::start_failed(f64::NAN));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Status::StepSizeTooSmall { at: self.t });
        }
        if crate::system::interrupt::requested() {
            return Err(Status::Interrupted { at: self.t });
        }
        if self.attempts >= self.opts.max_steps {
            return Err(Status::MaxSteps {
                steps: self.attempts,
            });
        }
        self.attempts += 1;
        let n = self.n;
        let al = self.opts.alpha;
        let beta = (1.0 - al) * (1.0 - al) / 4.0;
        let gamma = 0.5 - al;
        let t1 = self.t + h;
        if sys.follow_spin(t1) {
            self.read_matrices(sys);
        }
        sys.external_force_into(self.t + (1.0 + al) * h, self.omega, &mut self.f);
        let ctx = Context::of(sys, t1, self.omega);
        // Predictor: a₁ extrapolated linearly from the last step (a₀ at the start); the
        // tangent is reused while it is the current step size's.
        // (At most one previous interval: after a short step landing on a target time, h/h_prev
        // would be huge and throw the predictor far away, even through a bearing's wall.)
        let h_prev = self.t - self.t_prev;
        let ratio = if h_prev > 0.0 {
            (h / h_prev).min(1.0)
        } else {
            0.0
        };
        for i in 0..n {
            self.a1[i] = self.a[i] + ratio * (self.a[i] - self.a_prev[i]);
        }
        let mut fresh = false;
        // (A landing step within rounding of the factorised one keeps its tangent; NaN: none.)
        let factorised = (h - self.lu_h).abs() <= 1e-6 * h;
        if !factorised {
            self.predict(h, beta, gamma);
            self.factor_tangent(sys, &ctx, h);
            fresh = true;
        }
        let mut last = f64::INFINITY;
        let mut rate = 0.0f64;
        for _ in 0..self.opts.max_iterations {
            self.predict(h, beta, gamma);
            self.internal(sys, &ctx, State::Iterate);
            self.stats.rhs_evaluations += 1;
            for i in 0..n {
                self.r[i] = (1.0 + al) * self.r[i] - al * self.g0[i] - self.f[i];
            }
            self.m.mul_add(1.0, &self.a1, &mut self.r);
            self.lu.solve_in_place(&mut self.r);
            self.stats.newton_iterations += 1;
            let mut da = 0.0f64;
            for i in 0..n {
                self.a1[i] -= self.r[i];
                da = da.max(self.r[i].abs());
            }
            let dq = beta * h * h * da;
            if !dq.is_finite() {
                return Err(Status::NonFinite { at: self.t });
            }
            let q1 = norm_inf(&self.x1[..n]);
            if last.is_finite() && last > 0.0 {
                rate = rate.max(dq / last);
            }
            if dq <= self.opts.tolerance * (q1 + self.opts.tolerance) || da == 0.0 {
                // A tangent that drifted (a run-up's C(Ω), K(Ω)) is refreshed for the next step.
                if rate > DRIFTED {
                    self.lu_h = f64::NAN;
                }
                self.accept(sys, &ctx, h, beta, gamma);
                return if self.x.iter().any(|x| !x.is_finite()) {
                    Err(Status::NonFinite { at: self.t })
                } else if crate::system::film_contact(sys.nonlinear(), &self.x[..n]) {
                    Err(Status::BearingContact { at: self.t })
                } else {
                    Ok(())
                };
            }
            // A stale tangent that converges slowly is refreshed at the current iterate.
            if !fresh && dq > SLOW * last {
                self.predict(h, beta, gamma);
                self.factor_tangent(sys, &ctx, h);
                fresh = true;
            }
            last = dq;
        }
        // Failed: the next step starts from a fresh tangent.
        self.lu_h = f64::NAN;
        if crate::system::film_contact(sys.nonlinear(), &self.x[..n]) {
            return Err(Status::BearingContact { at: self.t });
        }
        Err(Status::CorrectorFailed {
            at: self.t,
            residual: last.is_finite().then_some(last),
        })
    }

    /// Takes the converged iterate as the new state.
    fn accept<S: SecondOrderSystem>(
        &mut self,
        sys: &S,
        ctx: &Context,
        h: f64,
        beta: f64,
        gamma: f64,
    ) {
        self.predict(h, beta, gamma);
        std::mem::swap(&mut self.x_prev, &mut self.x);
        std::mem::swap(&mut self.a_prev, &mut self.a);
        std::mem::swap(&mut self.x, &mut self.x1);
        std::mem::swap(&mut self.a, &mut self.a1);
        self.t_prev = self.t;
        self.t += h;
        // The α-weighted old force is needed by HHT only.
        if self.opts.alpha != 0.0 {
            self.internal(sys, ctx, State::Now);
            self.stats.rhs_evaluations += 1;
        }
        self.stats.accepted_steps += 1;
    }

    /// Steps of `dt` up to `t_end`, the last one shortened to land on it (a remainder below
    /// 1e-9 dt is absorbed into the previous step). The step budget applies to this call.
    pub fn integrate_to<S: SecondOrderSystem>(&mut self, sys: &mut S, t_end: f64) -> Status {
        self.attempts = 0;
        if t_end.is_nan() {
            return Status::NonFinite { at: self.t };
        }
        self.t_stop = Some(t_end);
        let mut status = Status::Success;
        while self.t < t_end {
            if let Err(s) = self.step(sys) {
                status = s;
                break;
            }
        }
        self.t_stop = None;
        status
    }
}

/// Which state an internal force is evaluated at.
#[derive(Clone, Copy)]
enum State {
    /// The accepted state (into g₀).
    Now,
    /// Newton's iterate (into the residual).
    Iterate,
}
