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
use crate::linalg::{norm_inf, Lu};
use crate::system::{Context, ElementScratch, SecondOrderSystem, Status};
use faer::Mat;
use serde::{Deserialize, Serialize};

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
}

impl Default for NewmarkOptions {
    fn default() -> Self {
        NewmarkOptions {
            dt: 1e-2,
            alpha: 0.0,
            tolerance: 1e-12,
            max_iterations: 20,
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
        Ok(())
    }
}

/// Newmark / HHT-α integrator with fixed step `dt` (the step before a target time of
/// [`Newmark::integrate_to`] is shortened to land on it).
pub struct Newmark {
    n: usize,
    opts: NewmarkOptions,
    omega: f64,
    t: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    q1: Vec<f64>,
    v1: Vec<f64>,
    a1: Vec<f64>,
    /// α-weighted old internal force C v₀ + K q₀ + f_nl(q₀, v₀).
    g0: Vec<f64>,
    r: Vec<f64>,
    f: Vec<f64>,
    tmp: Vec<f64>,
    scratch: ElementScratch,
    kt: Mat<f64>,
    ct: Mat<f64>,
    lu: Lu,
    stats: IntegratorStats,
    ready: bool,
}

impl Newmark {
    /// An integrator for `ndof` degrees of freedom.
    pub fn new(ndof: usize, opts: NewmarkOptions) -> Self {
        let v = || vec![0.0; ndof];
        Newmark {
            n: ndof,
            opts,
            omega: 0.0,
            t: 0.0,
            q: v(),
            v: v(),
            a: v(),
            q1: v(),
            v1: v(),
            a1: v(),
            g0: v(),
            r: v(),
            f: v(),
            tmp: v(),
            scratch: ElementScratch::default(),
            kt: Mat::zeros(ndof, ndof),
            ct: Mat::zeros(ndof, ndof),
            lu: Lu::new(ndof),
            stats: IntegratorStats::default(),
            ready: false,
        }
    }

    /// Internal force C v + K q + f_nl(q, v) into `out`.
    fn internal<S: SecondOrderSystem>(
        sys: &S,
        scratch: &mut ElementScratch,
        ctx: &Context,
        q: &[f64],
        v: &[f64],
        tmp: &mut [f64],
        out: &mut [f64],
    ) {
        let n = q.len();
        let (k, c) = (sys.stiffness(), sys.damping());
        tmp.iter_mut().for_each(|x| *x = 0.0);
        scratch.add_forces(sys.nonlinear(), ctx, q, v, tmp);
        for i in 0..n {
            let mut s = tmp[i];
            for j in 0..n {
                s += k[(i, j)] * q[j] + c[(i, j)] * v[j];
            }
            out[i] = s;
        }
    }

    /// Starts at (t0, q0, v0) with excitation frequency `omega` [rad/s]; solves
    /// M a₀ = f_ext − C v₀ − K q₀ − f_nl. `Err(StartFailed)` when M is singular or the
    /// start is not finite.
    pub fn init<S: SecondOrderSystem>(
        &mut self,
        sys: &S,
        omega: f64,
        t0: f64,
        q0: &[f64],
        v0: &[f64],
    ) -> Result<(), Status> {
        assert_eq!(q0.len(), self.n, "Newmark::init: q0 of the wrong length");
        assert_eq!(v0.len(), self.n, "Newmark::init: v0 of the wrong length");
        self.omega = omega;
        self.t = t0;
        self.scratch = ElementScratch::for_elements(sys.nonlinear());
        self.q.copy_from_slice(q0);
        self.v.copy_from_slice(v0);
        Self::internal(
            sys,
            &mut self.scratch,
            &Context::of(sys, t0, omega),
            &self.q,
            &self.v,
            &mut self.tmp,
            &mut self.g0,
        );
        sys.external_force_into(t0, omega, &mut self.f);
        for i in 0..self.n {
            self.a[i] = self.f[i] - self.g0[i];
        }
        self.lu.factor(sys.mass().as_ref());
        self.stats.factorizations += 1;
        if self.n > 0 && self.lu.pivot_ratio() < 1e-14 {
            return Err(Status::start_failed(f64::NAN));
        }
        self.lu.solve_in_place(&mut self.a);
        self.stats.rhs_evaluations += 1;
        if self
            .a
            .iter()
            .chain(&self.q)
            .chain(&self.v)
            .any(|x| !x.is_finite())
        {
            return Err(Status::start_failed(f64::NAN));
        }
        self.ready = true;
        Ok(())
    }

    /// Current time [s].
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Displacements q.
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    /// Velocities q̇.
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    /// Accelerations q̈.
    pub fn a(&self) -> &[f64] {
        &self.a
    }
    /// Work counters.
    pub fn stats(&self) -> &IntegratorStats {
        &self.stats
    }

    /// One step of length `dt`.
    pub fn step<S: SecondOrderSystem>(&mut self, sys: &S) -> Result<(), Status> {
        let dt = self.opts.dt;
        self.step_by(sys, dt)
    }

    /// One step of length `h`; `Err(CorrectorFailed)` when Newton does not converge (the state
    /// stays at the start of the step), `Err(NonFinite)` on blow-up.
    pub fn step_by<S: SecondOrderSystem>(&mut self, sys: &S, h: f64) -> Result<(), Status> {
        if !self.ready {
            return Err(Status::start_failed(f64::NAN));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Status::StepSizeTooSmall { at: self.t });
        }
        if crate::system::interrupt::requested() {
            return Err(Status::Interrupted { at: self.t });
        }
        let n = self.n;
        let al = self.opts.alpha;
        let beta = (1.0 - al) * (1.0 - al) / 4.0;
        let gamma = 0.5 - al;
        let t_alpha = self.t + (1.0 + al) * h;
        sys.external_force_into(t_alpha, self.omega, &mut self.f);
        let ctx = Context::of(sys, self.t + h, self.omega);
        // Predictor: a₁ = a₀.
        self.a1.copy_from_slice(&self.a);
        let mut last = f64::INFINITY;
        for it in 0..self.opts.max_iterations {
            for i in 0..n {
                self.q1[i] = self.q[i]
                    + h * self.v[i]
                    + h * h * ((0.5 - beta) * self.a[i] + beta * self.a1[i]);
                self.v1[i] = self.v[i] + h * ((1.0 - gamma) * self.a[i] + gamma * self.a1[i]);
            }
            Self::internal(
                sys,
                &mut self.scratch,
                &ctx,
                &self.q1,
                &self.v1,
                &mut self.tmp,
                &mut self.r,
            );
            self.stats.rhs_evaluations += 1;
            let m = sys.mass();
            for i in 0..n {
                let mut s = 0.0;
                for j in 0..n {
                    s += m[(i, j)] * self.a1[j];
                }
                self.r[i] = s + (1.0 + al) * self.r[i] - al * self.g0[i] - self.f[i];
            }
            // Tangent (M + (1+α)(γh C_t + βh² K_t)).
            self.kt.copy_from(sys.stiffness());
            self.ct.copy_from(sys.damping());
            add_element_jacobians(
                sys,
                &mut self.scratch,
                &ctx,
                &self.q1,
                &self.v1,
                &mut self.kt,
                &mut self.ct,
            );
            {
                let mut s = self.lu.storage_mut();
                for i in 0..n {
                    for j in 0..n {
                        s[(i, j)] = m[(i, j)]
                            + (1.0 + al)
                                * (gamma * h * self.ct[(i, j)] + beta * h * h * self.kt[(i, j)]);
                    }
                }
            }
            self.lu.factor_stored();
            self.stats.factorizations += 1;
            self.lu.solve_in_place(&mut self.r);
            self.stats.newton_iterations += 1;
            let mut da = 0.0f64;
            for i in 0..n {
                self.a1[i] -= self.r[i];
                da = da.max(self.r[i].abs());
            }
            let dq = beta * h * h * da;
            last = dq;
            if !dq.is_finite() {
                return Err(Status::NonFinite { at: self.t });
            }
            if dq <= self.opts.tolerance * (norm_inf(&self.q1) + self.opts.tolerance)
                || (it > 0 && da == 0.0)
            {
                for i in 0..n {
                    self.q1[i] = self.q[i]
                        + h * self.v[i]
                        + h * h * ((0.5 - beta) * self.a[i] + beta * self.a1[i]);
                    self.v1[i] = self.v[i] + h * ((1.0 - gamma) * self.a[i] + gamma * self.a1[i]);
                }
                std::mem::swap(&mut self.q, &mut self.q1);
                std::mem::swap(&mut self.v, &mut self.v1);
                std::mem::swap(&mut self.a, &mut self.a1);
                self.t += h;
                Self::internal(
                    sys,
                    &mut self.scratch,
                    &ctx,
                    &self.q,
                    &self.v,
                    &mut self.tmp,
                    &mut self.g0,
                );
                self.stats.accepted_steps += 1;
                if self.q.iter().chain(&self.v).any(|x| !x.is_finite()) {
                    return Err(Status::NonFinite { at: self.t });
                }
                return Ok(());
            }
        }
        Err(Status::CorrectorFailed {
            at: self.t,
            residual: last.is_finite().then_some(last),
        })
    }

    /// Steps of `dt` up to `t_end`, the last one shortened to land on it (a remainder below
    /// 1e-9 dt is absorbed into the previous step).
    pub fn integrate_to<S: SecondOrderSystem>(&mut self, sys: &S, t_end: f64) -> Status {
        let dt = self.opts.dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Status::StepSizeTooSmall { at: self.t };
        }
        while self.t < t_end {
            let h = if self.t + dt * (1.0 + 1e-9) >= t_end {
                t_end - self.t
            } else {
                dt
            };
            if let Err(s) = self.step_by(sys, h) {
                return s;
            }
            if h != dt {
                self.t = t_end;
            }
        }
        Status::Success
    }
}

/// Adds the nonlinear elements' ∂f/∂q into `kt` and ∂f/∂q̇ into `ct`.
fn add_element_jacobians<S: SecondOrderSystem>(
    sys: &S,
    scratch: &mut ElementScratch,
    ctx: &Context,
    q: &[f64],
    v: &[f64],
    kt: &mut Mat<f64>,
    ct: &mut Mat<f64>,
) {
    scratch.add_jacobians(sys.nonlinear(), ctx, q, v, |i, j, k, c| {
        kt[(i, j)] += k;
        ct[(i, j)] += c;
    });
}
