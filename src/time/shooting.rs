//! Periodic orbits by single shooting (Seydel, *Practical Bifurcation and Stability Analysis*,
//! 3rd ed. 2010, §7.3; Nayfeh & Balachandran, *Applied Nonlinear Dynamics*, 1995, §6.1).
//!
//! Forced systems (period T = ν T_f fixed by the forcing period T_f): u = x₀,
//! F(u; p) = φ_T(x₀; p) − x₀.
//!
//! Autonomous systems (period unknown): u = [x₀; T],
//! F = [φ_T(x₀) − x₀; f_k(x₀)], the phase condition f_k(x₀) = 0 putting an extremum of
//! component k at t = 0 (parameter independent, so it stays valid along a branch).
//!
//! ∂F/∂x₀ = Φ(T) − I with the monodromy matrix Φ from the variational equation
//! Φ' = ∂f/∂x Φ, Φ(0) = I, integrated alongside the orbit by the same [`Dopri5`]; the
//! parameter sensitivity s' = ∂f/∂x s + ∂f/∂p, s(0) = 0 is integrated with it, so
//! ∂F/∂p = s(T) + f(T, x_T) dT/dp. The Floquet multipliers are the eigenvalues of Φ(T)
//! (for autonomous orbits the trivial multiplier 1 is dropped).

use super::{Dopri5, IntegratorOptions, Variational};
use crate::continuation::{Branch, ContinuationOptions, EventKind, Palc, StepOutcome};
use crate::linalg::{eigenvalues, norm_inf, Lu, C64};
use crate::system::{FirstOrderSystem, Param, ParamId, Residual, Silent, Status};
use faer::{Mat, MatMut};
use serde::{Deserialize, Serialize};

/// Options of [`Shooting`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShootingOptions {
    /// Integrator of the orbit and of its variational equations.
    pub integrator: IntegratorOptions,
    /// Component k of the autonomous phase condition f_k(x₀) = 0.
    pub phase_component: usize,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        ShootingOptions {
            integrator: IntegratorOptions {
                rtol: 1e-11,
                atol: 1e-13,
                ..Default::default()
            },
            phase_component: 0,
        }
    }
}

impl ShootingOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), String> {
        self.integrator.validate()
    }
}

/// The shooting residual of a forced or autonomous [`FirstOrderSystem`], continued in the
/// named parameter `param`.
pub struct Shooting<S: FirstOrderSystem> {
    /// The system.
    pub system: S,
    param: ParamId,
    /// `param` resolved once.
    handle: Param,
    nu: usize,
    autonomous: bool,
    n: usize,
    opts: ShootingOptions,
    orbit: Dopri5,
    var: Dopri5,
    jac: Mat<f64>,
    z0: Vec<f64>,
    // Cache of the last variational integration.
    cache_u: Vec<f64>,
    cache_p: f64,
    cached: bool,
    monodromy: Mat<f64>,
    x_end: Vec<f64>,
    f_end: Vec<f64>,
    sens: Vec<f64>,
    f0: Vec<f64>,
    dtdp: f64,
    /// Status of the last integration.
    pub last_status: Status,
}

impl<S: FirstOrderSystem> Shooting<S> {
    fn build(
        system: S,
        param: ParamId,
        nu: usize,
        autonomous: bool,
        opts: ShootingOptions,
    ) -> Result<Self, String> {
        opts.validate()?;
        let Some(handle) = system.resolve_param(&param) else {
            return Err(format!(
                "parameter `{param}` is unknown; known: {}",
                system.param_names().join(", ")
            ));
        };
        let n = system.dim();
        if autonomous && opts.phase_component >= n {
            return Err(format!(
                "phase_component: expected a state index < {n}, got {}",
                opts.phase_component
            ));
        }
        let nv = n + n * (n + 1);
        Ok(Shooting {
            param,
            handle,
            nu,
            autonomous,
            n,
            orbit: Dopri5::new(n, opts.integrator.clone()),
            var: Dopri5::new(nv, opts.integrator.clone()),
            opts,
            jac: Mat::zeros(n, n),
            z0: vec![0.0; nv],
            cache_u: Vec::new(),
            cache_p: f64::NAN,
            cached: false,
            monodromy: Mat::zeros(n, n),
            x_end: vec![0.0; n],
            f_end: vec![0.0; n],
            sens: vec![0.0; n],
            f0: vec![0.0; n],
            dtdp: 0.0,
            last_status: Status::Success,
            system,
        })
    }

    /// Shooting for the ν-periodic (`subharmonic` = ν ≥ 1) orbits of a forced system: T = ν
    /// times the forcing period, re-read after every parameter change (so it follows ω).
    pub fn forced(
        system: S,
        param: ParamId,
        subharmonic: usize,
        opts: ShootingOptions,
    ) -> Result<Self, String> {
        if subharmonic == 0 {
            return Err("subharmonic: expected a whole number ≥ 1".into());
        }
        match system.forcing_period() {
            Some(t) if t.is_finite() && t > 0.0 => {}
            _ => return Err("forced shooting needs a system with a finite forcing period".into()),
        }
        Self::build(system, param, subharmonic, false, opts)
    }

    /// Shooting for the periodic orbits of an autonomous system, u = [x₀; T].
    pub fn autonomous(system: S, param: ParamId, opts: ShootingOptions) -> Result<Self, String> {
        if system.forcing_period().is_some() {
            return Err("autonomous shooting needs a system without forcing".into());
        }
        Self::build(system, param, 1, true, opts)
    }

    /// The continuation parameter.
    pub fn param(&self) -> &ParamId {
        &self.param
    }
    /// ν.
    pub fn subharmonic(&self) -> usize {
        self.nu
    }
    /// Dimension of the state.
    pub fn state_dim(&self) -> usize {
        self.n
    }

    fn apply(&mut self, p: f64) {
        if self.system.param_of(&self.handle) != Some(p) {
            self.system.set_param_of(&self.handle, p);
        }
    }

    /// The period T [s] of the orbit `u` at `p`.
    pub fn period(&mut self, u: &[f64], p: f64) -> f64 {
        self.apply(p);
        if self.autonomous {
            u[self.n]
        } else {
            self.nu as f64 * self.system.forcing_period().unwrap_or(f64::NAN)
        }
    }

    /// Integrates the orbit and variational equations at (u, p) unless cached. False on failure.
    fn variational(&mut self, u: &[f64], p: f64) -> bool {
        if self.cached && self.cache_p == p && self.cache_u == u {
            return self.last_status.is_success();
        }
        let n = self.n;
        let t_end = self.period(u, p);
        self.cached = true;
        self.cache_p = p;
        self.cache_u.clear();
        self.cache_u.extend_from_slice(u);
        if !(t_end.is_finite() && t_end > 0.0) {
            self.last_status = Status::NonFinite { at: 0.0 };
            return false;
        }
        self.z0.iter_mut().for_each(|v| *v = 0.0);
        self.z0[..n].copy_from_slice(&u[..n]);
        for c in 0..n {
            self.z0[n + c * n + c] = 1.0;
        }
        let mut v = Variational::new(&mut self.system, &mut self.jac, n + 1)
            .with_sensitivity(self.handle.clone(), p);
        self.var.init(&mut v, 0.0, &self.z0);
        self.last_status = self.var.integrate_to(&mut v, t_end);
        let z = self.var.x();
        self.x_end.copy_from_slice(&z[..n]);
        for c in 0..n {
            for i in 0..n {
                self.monodromy[(i, c)] = z[n + c * n + i];
            }
        }
        self.sens.copy_from_slice(&z[n + n * n..]);
        self.f_end.copy_from_slice(&self.var.dxdt()[..n]);
        // dT/dp for forced systems (the period follows ω): central differences of T_f(p).
        self.dtdp = 0.0;
        if !self.autonomous {
            let h = 1e-6 * p.abs().max(1e-2);
            let mut tp = [0.0; 2];
            for (k, s) in [1.0, -1.0].into_iter().enumerate() {
                self.system.set_param_of(&self.handle, p + s * h);
                tp[k] = self.system.forcing_period().unwrap_or(f64::NAN);
            }
            self.system.set_param_of(&self.handle, p);
            self.dtdp = self.nu as f64 * (tp[0] - tp[1]) / (2.0 * h);
        }
        self.last_status.is_success() && z.iter().all(|v| v.is_finite())
    }

    /// The monodromy matrix Φ(T) at (u, p), `None` if the integration failed.
    pub fn monodromy(&mut self, u: &[f64], p: f64) -> Option<Mat<f64>> {
        self.variational(u, p).then(|| self.monodromy.clone())
    }

    /// The periodic orbit through `u` at `p` sampled at t_j = j T / samples, j = 0..samples
    /// (both ends included), as (t [s], state) pairs. Stops early if the integration fails.
    pub fn orbit(&mut self, u: &[f64], p: f64, samples: usize) -> Vec<(f64, Vec<f64>)> {
        let t_end = self.period(u, p);
        let samples = samples.max(1);
        let mut out = Vec::with_capacity(samples + 1);
        self.orbit.init(&mut self.system, 0.0, &u[..self.n]);
        out.push((0.0, u[..self.n].to_vec()));
        for j in 1..=samples {
            let t = t_end * j as f64 / samples as f64;
            if !self.orbit.integrate_to(&mut self.system, t).is_success() {
                break;
            }
            out.push((t, self.orbit.x().to_vec()));
        }
        out
    }

    /// The largest |x_c(t)| over one period of the orbit through `u` at `p`: the maximum over
    /// the steps, refined inside the step that holds it by golden-section search on the dense
    /// output (its error is that of the integrator, ~rtol).
    pub fn peak_amplitude(&mut self, u: &[f64], p: f64, component: usize) -> f64 {
        let t_end = self.period(u, p);
        let n = self.n;
        if component >= n || !(t_end.is_finite() && t_end > 0.0) {
            return f64::NAN;
        }
        let mut buf = vec![0.0; n];
        self.orbit.init(&mut self.system, 0.0, &u[..n]);
        self.orbit.reset_step_budget();
        self.orbit.set_stop(Some(t_end));
        let mut best = u[component].abs();
        while self.orbit.t() < t_end {
            if self.orbit.step(&mut self.system).is_err() {
                self.orbit.set_stop(None);
                return f64::NAN;
            }
            let (a, b) = (self.orbit.t_prev(), self.orbit.t());
            let m = 8;
            let mut ibest = None;
            for j in 0..=m {
                let t = a + (b - a) * j as f64 / m as f64;
                self.orbit.dense_into(t, &mut buf);
                if buf[component].abs() > best {
                    best = buf[component].abs();
                    ibest = Some(j);
                }
            }
            if let Some(j) = ibest {
                let hstep = (b - a) / m as f64;
                let (mut lo, mut hi) = (
                    (a + hstep * (j as f64 - 1.0)).max(a),
                    (a + hstep * (j as f64 + 1.0)).min(b),
                );
                let g = 0.5 * (5f64.sqrt() - 1.0);
                let val = |t: f64, buf: &mut [f64]| {
                    self.orbit.dense_into(t, buf);
                    buf[component].abs()
                };
                let mut c = hi - g * (hi - lo);
                let mut d = lo + g * (hi - lo);
                let (mut fc, mut fd) = (val(c, &mut buf), val(d, &mut buf));
                for _ in 0..60 {
                    if fc > fd {
                        hi = d;
                        d = c;
                        fd = fc;
                        c = hi - g * (hi - lo);
                        fc = val(c, &mut buf);
                    } else {
                        lo = c;
                        c = d;
                        fc = fd;
                        d = lo + g * (hi - lo);
                        fd = val(d, &mut buf);
                    }
                    if hi - lo < 1e-12 * (1.0 + hi.abs()) {
                        break;
                    }
                }
                best = best.max(fc).max(fd);
            }
        }
        self.orbit.set_stop(None);
        best
    }
}

impl<S: FirstOrderSystem> Residual for Shooting<S> {
    fn dim(&self) -> usize {
        self.n + usize::from(self.autonomous)
    }

    fn residual_into(&mut self, u: &[f64], p: f64, out: &mut [f64]) {
        let n = self.n;
        if self.cached && self.cache_p == p && self.cache_u == u && self.last_status.is_success() {
            for i in 0..n {
                out[i] = self.x_end[i] - u[i];
            }
        } else {
            let t_end = self.period(u, p);
            if !(t_end.is_finite() && t_end > 0.0) {
                out.iter_mut().for_each(|v| *v = f64::NAN);
                return;
            }
            self.orbit.init(&mut self.system, 0.0, &u[..n]);
            let s = self.orbit.integrate_to(&mut self.system, t_end);
            if !s.is_success() {
                self.last_status = s;
                out.iter_mut().for_each(|v| *v = f64::NAN);
                return;
            }
            let x = self.orbit.x();
            for i in 0..n {
                out[i] = x[i] - u[i];
            }
        }
        if self.autonomous {
            self.system.rhs_into(0.0, &u[..n], &mut self.f0);
            out[n] = self.f0[self.opts.phase_component];
        }
    }

    fn jacobian_into(&mut self, u: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        let n = self.n;
        let m = self.dim();
        if !self.variational(u, p) {
            for i in 0..m {
                for j in 0..m {
                    jac[(i, j)] = f64::NAN;
                }
            }
            return;
        }
        for i in 0..n {
            for j in 0..n {
                jac[(i, j)] = self.monodromy[(i, j)] - if i == j { 1.0 } else { 0.0 };
            }
        }
        if self.autonomous {
            for i in 0..n {
                jac[(i, n)] = self.f_end[i];
            }
            self.system.jacobian_into(0.0, &u[..n], self.jac.as_mut());
            let k = self.opts.phase_component;
            for j in 0..n {
                jac[(n, j)] = self.jac[(k, j)];
            }
            jac[(n, n)] = 0.0;
        }
    }

    fn floquet_multipliers(&mut self, u: &[f64], p: f64) -> Option<Vec<C64>> {
        if !self.variational(u, p) {
            return None;
        }
        let mut ev = eigenvalues(self.monodromy.as_ref())?;
        if self.autonomous && !ev.is_empty() {
            let one = C64::new(1.0, 0.0);
            let (k, _) = ev
                .iter()
                .enumerate()
                .map(|(k, z)| (k, (*z - one).norm()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            ev.remove(k);
        }
        Some(ev)
    }

    fn dfdp_into(&mut self, u: &[f64], p: f64, out: &mut [f64]) {
        let n = self.n;
        if !self.variational(u, p) {
            out.iter_mut().for_each(|v| *v = f64::NAN);
            return;
        }
        for i in 0..n {
            out[i] = self.sens[i] + self.f_end[i] * self.dtdp;
        }
        if self.autonomous {
            // ∂/∂p of the phase condition f_k(x₀; p).
            let h = 1e-6 * p.abs().max(1e-2);
            let k = self.opts.phase_component;
            self.system.set_param_of(&self.handle, p + h);
            self.system.rhs_into(0.0, &u[..n], &mut self.f0);
            let fp = self.f0[k];
            self.system.set_param_of(&self.handle, p - h);
            self.system.rhs_into(0.0, &u[..n], &mut self.f0);
            self.system.set_param_of(&self.handle, p);
            out[n] = (fp - self.f0[k]) / (2.0 * h);
        }
    }
}

/// Options of [`period_doubling_cascade`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CascadeOptions {
    /// Continuation of each branch.
    pub continuation: ContinuationOptions,
    /// Shooting (integrator tolerances).
    pub shooting: ShootingOptions,
    /// Period doublings to locate (≥ 1).
    pub max_doublings: usize,
    /// Forcing periods integrated from the guess before the first Newton solve.
    pub transient_periods: usize,
}

impl Default for CascadeOptions {
    fn default() -> Self {
        CascadeOptions {
            continuation: ContinuationOptions {
                step: 0.005,
                step_max: 0.02,
                ..Default::default()
            },
            shooting: ShootingOptions::default(),
            max_doublings: 4,
            transient_periods: 200,
        }
    }
}

/// A located period doubling of the cascade.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoublingPoint {
    /// Parameter value.
    pub parameter: f64,
    /// Period of the orbit that loses stability, in forcing periods (1, 2, 4, …).
    pub subharmonic: usize,
    /// The critical multiplier (re, im), ≈ (−1, 0).
    pub multiplier: Option<[f64; 2]>,
    /// Whether the PALC event was located (not only bracketed).
    pub located: bool,
    /// The orbit's initial state at the doubling.
    pub state: Vec<f64>,
}

/// The result of [`period_doubling_cascade`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cascade {
    /// Located doublings in order.
    pub doublings: Vec<DoublingPoint>,
    /// Feigenbaum ratios (p_k − p_{k−1}) / (p_{k+1} − p_k), k = 2.. (→ 4.6692…).
    pub ratios: Vec<f64>,
    /// The continued branches (period 1, 2, 4, …), each up to its first doubling.
    pub branches: Vec<Branch>,
    /// `Success` when `max_doublings` were found, otherwise why the cascade stopped.
    pub status: Status,
}

/// Follows a period-doubling cascade of a forced system in `param` from `from` towards `to`.
///
/// The period-1 orbit is found by shooting after `transient_periods` forcing periods from the
/// guess `x0`, then continued by PALC until its first period doubling (a multiplier through
/// −1). There the branch is switched to the period-2ν orbit: with v the eigenvector of the
/// critical multiplier (inverse iteration on Φ + (1 + 10⁻⁶) I), the bordered system
/// [F_{2ν}(x; p) = 0, vᵀ(x − x_PD) = a] is solved by Newton for (x, p), a a small fraction of
/// |x_PD| — the standard switch at a pitchfork of the doubled map (Seydel 2010, §5.6). The new
/// branch is continued to its own doubling, and so on. Bad input (a guess of the wrong length,
/// an empty range, an unknown parameter, an unforced system) ends with `StartFailed`.
///
/// On the double-well Duffing oscillator (δ = 0.3, ω = 1.2, continued in γ) it finds six
/// doublings at the default options (γ = 0.26558, 0.28669, 0.29109, 0.29203, 0.292233,
/// 0.292276) with ratios 4.80, 4.672, 4.659, 4.667 → δ = 4.669.
pub fn period_doubling_cascade<S: FirstOrderSystem + Clone>(
    sys: S,
    param: ParamId,
    from: f64,
    to: f64,
    x0: &[f64],
    opts: &CascadeOptions,
) -> Cascade {
    let mut out = Cascade {
        doublings: Vec::new(),
        ratios: Vec::new(),
        branches: Vec::new(),
        status: Status::Success,
    };
    let fail = |mut out: Cascade, s: Status| {
        out.status = s;
        out
    };
    if opts.max_doublings == 0
        || opts.continuation.validate().is_err()
        || opts.shooting.validate().is_err()
    {
        return fail(out, Status::start_failed(f64::NAN));
    }
    let mut base = sys;
    if x0.len() != base.dim() || !(from.is_finite() && to.is_finite()) || from == to {
        return fail(out, Status::start_failed(f64::NAN));
    }
    if !base.set_param(&param, from) {
        return fail(out, Status::start_failed(f64::NAN));
    }
    let Some(tf) = base.forcing_period() else {
        return fail(out, Status::start_failed(f64::NAN));
    };
    let mut integ = Dopri5::new(base.dim(), opts.shooting.integrator.clone());
    integ.init(&mut base, 0.0, x0);
    let s = integ.integrate_to(&mut base, opts.transient_periods as f64 * tf);
    if !s.is_success() {
        return fail(out, s);
    }
    let mut u0 = integ.x().to_vec();
    let mut p0 = from;
    let mut nu = 1usize;
    let mut last_gap: Option<f64> = None;
    let dir = (to - from).signum();
    loop {
        let mut sh = match Shooting::forced(base.clone(), param.clone(), nu, opts.shooting.clone())
        {
            Ok(s) => s,
            Err(_) => return fail(out, Status::start_failed(f64::NAN)),
        };
        let mut copts = opts.continuation.clone();
        if let Some(g) = last_gap {
            // The next doubling is expected about g/δ beyond: steps of a fraction of it.
            let range = (to - p0).abs().max(1e-300);
            let smax = (0.1 * g / FEIGENBAUM_DELTA / range).max(10.0 * copts.step_min);
            copts.step_max = copts.step_max.min(smax);
            copts.step = copts.step.min(0.25 * copts.step_max).max(copts.step_min);
        }
        copts.stability = true;
        copts.events = true;
        let mut silent = Silent;
        let mut palc = Palc::new(&mut sh, copts, p0, to, &param.0, &mut silent);
        let mut done = palc.init(u0.clone());
        let mut pd = None;
        while done == StepOutcome::Continue {
            pd = palc
                .branch
                .events
                .iter()
                .find(|e| e.kind == EventKind::PeriodDoubling && (e.parameter - p0) * dir > 0.0)
                .cloned();
            if pd.is_some() {
                break;
            }
            done = palc.step();
        }
        let branch = palc.branch.clone();
        drop(palc);
        out.branches.push(branch.clone());
        let Some(e) = pd else {
            let s = if branch.status.is_success() {
                Status::MaxSteps {
                    steps: branch.points.len(),
                }
            } else {
                branch.status.clone()
            };
            return fail(out, s);
        };
        let x_pd = branch.points[e.point].state.clone();
        out.doublings.push(DoublingPoint {
            parameter: e.parameter,
            subharmonic: nu,
            multiplier: e.multiplier,
            located: e.located,
            state: x_pd.clone(),
        });
        let k = out.doublings.len();
        if k >= 3 {
            let g = |i: usize| out.doublings[i].parameter;
            out.ratios
                .push((g(k - 2) - g(k - 3)) / (g(k - 1) - g(k - 2)));
        }
        if k >= opts.max_doublings {
            return out;
        }
        // Branch switch to the period-2ν orbit.
        let Some(phi) = sh.monodromy(&x_pd, e.parameter) else {
            return fail(out, sh.last_status.clone());
        };
        let v = critical_vector(&phi, -1.0);
        let mut sh2 =
            match Shooting::forced(base.clone(), param.clone(), 2 * nu, opts.shooting.clone()) {
                Ok(s) => s,
                Err(_) => return fail(out, Status::start_failed(f64::NAN)),
            };
        let scale = norm_inf(&x_pd).max(1e-6);
        // Land on the new branch about 1 % of the expected next gap beyond the doubling
        // (gaps shrink by δ ≈ 4.67): p − p_PD ≈ c a² near the pitchfork, c measured by a
        // first solve at a small a.
        let prev = if k >= 2 {
            out.doublings[k - 2].parameter
        } else {
            p0
        };
        let gap = (e.parameter - prev).abs().max(1e-12);
        let target = 0.01 * gap / FEIGENBAUM_DELTA;
        let mut switched = None;
        for a0 in [1e-2, -1e-2, 3e-3, -3e-3, 3e-2, -3e-2] {
            let a0 = a0 * scale;
            let Some((x1, p1)) = bordered_newton(&mut sh2, &x_pd, e.parameter, &v, a0) else {
                continue;
            };
            let c = (p1 - e.parameter) / (a0 * a0);
            let a = if c != 0.0 && c.is_finite() {
                (target / c.abs()).sqrt().min(0.2 * scale) * a0.signum()
            } else {
                a0
            };
            let (x, p) = if (a - a0).abs() > 1e-3 * a0.abs() {
                match bordered_newton(&mut sh2, &x_pd, e.parameter, &v, a) {
                    Some(r) => r,
                    None => (x1, p1),
                }
            } else {
                (x1, p1)
            };
            // Distinct from the period-ν orbit: its ν-shooting residual is not small.
            let mut r = vec![0.0; x.len()];
            sh.residual_into(&x, p, &mut r);
            if norm_inf(&r) > 1e-3 * a.abs() {
                switched = Some((x, p));
                break;
            }
        }
        let Some((x, p)) = switched else {
            return fail(
                out,
                Status::CorrectorFailed {
                    at: e.parameter,
                    residual: None,
                },
            );
        };
        last_gap = Some(gap);
        u0 = x;
        p0 = p;
        nu *= 2;
    }
}

/// Feigenbaum's δ = 4.6692… (Feigenbaum 1978), used only to size steps.
const FEIGENBAUM_DELTA: f64 = 4.669_201_609;

/// Eigenvector of `phi` for the real eigenvalue nearest `mu`, by inverse iteration.
fn critical_vector(phi: &Mat<f64>, mu: f64) -> Vec<f64> {
    let n = phi.nrows();
    let mut a = phi.clone();
    let shift = mu - 1e-6;
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    let mut lu = Lu::new(n);
    lu.factor(a.as_ref());
    let mut v: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
    for _ in 0..6 {
        lu.solve_in_place(&mut v);
        let s = crate::linalg::norm2(&v);
        if !(s.is_finite() && s > 0.0) {
            break;
        }
        v.iter_mut().for_each(|x| *x /= s);
    }
    v
}

/// Newton on [F(x; p) = 0, vᵀ(x − x_ref) = a] for (x, p), from (x_ref + a v, p_ref).
fn bordered_newton<R: Residual>(
    r: &mut R,
    x_ref: &[f64],
    p_ref: f64,
    v: &[f64],
    a: f64,
) -> Option<(Vec<f64>, f64)> {
    let n = r.dim();
    let mut x: Vec<f64> = (0..n).map(|i| x_ref[i] + a * v[i]).collect();
    let mut p = p_ref;
    let mut lu = Lu::new(n + 1);
    let mut f = vec![0.0; n];
    let mut fp = vec![0.0; n];
    let mut rhs = vec![0.0; n + 1];
    let scale = norm_inf(x_ref).max(1e-6);
    for _ in 0..30 {
        r.residual_into(&x, p, &mut f);
        if f.iter().any(|z| !z.is_finite()) {
            return None;
        }
        r.jacobian_into(&x, p, lu.storage_mut().submatrix_mut(0, 0, n, n));
        r.dfdp_into(&x, p, &mut fp);
        {
            let mut s = lu.storage_mut();
            for i in 0..n {
                s[(i, n)] = fp[i];
                s[(n, i)] = v[i];
            }
            s[(n, n)] = 0.0;
        }
        lu.factor_stored();
        rhs[..n].copy_from_slice(&f);
        rhs[n] = (0..n).map(|i| v[i] * (x[i] - x_ref[i])).sum::<f64>() - a;
        lu.solve_in_place(&mut rhs);
        if rhs.iter().any(|z| !z.is_finite()) {
            return None;
        }
        for i in 0..n {
            x[i] -= rhs[i];
        }
        p -= rhs[n];
        let step = norm_inf(&rhs[..n]);
        if step <= 1e-11 * scale && rhs[n].abs() <= 1e-11 * p.abs().max(1e-6) {
            return Some((x, p));
        }
    }
    None
}
