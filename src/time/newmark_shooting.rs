//! Free periodic orbits (limit cycles) of second-order systems by shooting on the HHT-α map,
//! for models too stiff for an explicit integrator (FE rotors, whose highest modes would hold
//! Dormand–Prince to steps far below the orbit's time scale).
//!
//! One period T is N steps of h = T/N of the HHT-α rule (α = −0.05, see [`super::Newmark`])
//! from (q₀, v₀) with the consistent a₀ = M⁻¹(f − C v₀ − K q₀ − f_nl). Unknowns
//! u = [q₀; v₀/ν_r; τ] with the period T = T_r (1 + τ/L) (ν_r = 2π/T_r, L a length: every
//! unknown in metres, so one continuation scale fits them all); residual
//! F = [q_N − q₀; (v_N − v₀)/ν_r; v₀,k/ν_r], the phase condition v₀,k = 0 putting an extremum of
//! DOF k at t = 0.
//!
//! The Jacobian is the exact derivative of the discrete map: each step's equilibrium,
//! differentiated at its converged a₁, carries dq, dv, da for the 2n + 1 unknowns through the
//! step's factorised tangent (see `sensitivity_step`). The Floquet multipliers are the
//! eigenvalues of the map's monodromy ∂x_N/∂x₀, the trivial one dropped. They and the period
//! carry the method's O((ωh)²) error: (ωh)²/12 relative in the period, 1.3e-5 at N = 512.

use crate::linalg::{eigenvalues, norm_inf, Lu, C64};
use crate::system::{
    film_contact, Context, ElementScratch, Param, ParamId, Residual, SecondOrderSystem, Status,
};
use faer::{Mat, MatMut};

/// Newton iterations per step before `corrector_failed`.
const MAX_ITERATIONS: usize = 30;
/// Newton's relative displacement tolerance per step.
const TOLERANCE: f64 = 1e-13;
/// Chord contraction factor above which the tangent is refactorised within a step.
const SLOW: f64 = 0.1;
/// Continuation scale of the unknowns, in units of the length L.
const SCALE: f64 = 8.0;
/// HHT α: damps the modes far above the orbit's frequencies (their multipliers would lie on
/// the unit circle with α = 0, anywhere near the trivial 1, leaving Φ − I near singular),
/// spectral radius (1 + α)/(1 − α) = 0.90 per step at ωh → ∞; 2nd order, the orbit's own
/// frequencies damped by O((ωh)²).
const ALPHA: f64 = -0.05;

/// The shooting residual of the free orbits of a second-order system (no harmonic forcing:
/// its external force is constant in time), continued in the named parameter.
pub struct NewmarkShooting<M: SecondOrderSystem> {
    /// The system.
    pub system: M,
    handle: Param,
    n: usize,
    steps: usize,
    phase: usize,
    nu_r: f64,
    period_r: f64,
    length: f64,
    scratch: ElementScratch,
    mass_lu: Lu,
    tangent: Lu,
    kt: Mat<f64>,
    ct: Mat<f64>,
    kt0: Mat<f64>,
    ct0: Mat<f64>,
    sq: Mat<f64>,
    sv: Mat<f64>,
    sa: Mat<f64>,
    b: Mat<f64>,
    d: Mat<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    q1: Vec<f64>,
    v1: Vec<f64>,
    a1: Vec<f64>,
    r: Vec<f64>,
    f: Vec<f64>,
    g0: Vec<f64>,
    /// The orbit's displacements at the N + 1 step times of the last integration.
    samples: Vec<f64>,
    cache_u: Vec<f64>,
    cache_p: f64,
    cache_sens: bool,
    /// Status of the last integration.
    pub last_status: Status,
    /// Whether an integration ended at a bearing's wall since construction.
    pub touched_wall: bool,
}

impl<M: SecondOrderSystem> NewmarkShooting<M> {
    /// Shooting in `param` with `steps` Newmark steps per period, the phase condition on DOF
    /// `phase`, unknowns scaled by the reference period `period` [s] and length `length` [m]
    /// (e.g. a bearing clearance).
    pub fn new(
        system: M,
        param: &ParamId,
        steps: usize,
        phase: usize,
        period: f64,
        length: f64,
    ) -> Result<Self, String> {
        let Some(handle) = system.resolve_param(param) else {
            return Err(format!(
                "parameter `{param}` is unknown; known: {}",
                system.param_names().join(", ")
            ));
        };
        let n = system.ndof();
        let forced = system
            .forcing()
            .iter()
            .any(|h| h.harmonic > 0 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0));
        if forced {
            return Err("Newmark shooting finds free orbits: the system has a forcing".into());
        }
        if phase >= n {
            return Err(format!("phase: expected a DOF < {n}, got {phase}"));
        }
        if steps < 8 {
            return Err(format!("steps: expected at least 8, got {steps}"));
        }
        if !(period.is_finite() && period > 0.0 && length.is_finite() && length > 0.0) {
            return Err("expected a reference period and length > 0".into());
        }
        let mut mass_lu = Lu::new(n);
        mass_lu.factor(system.mass().as_ref());
        if n > 0 && mass_lu.pivot_ratio() < 1e-14 {
            return Err("Newmark shooting needs a regular mass matrix".into());
        }
        let m = 2 * n + 1;
        let z = |r: usize, c: usize| Mat::<f64>::zeros(r, c);
        Ok(NewmarkShooting {
            handle,
            n,
            steps,
            phase,
            nu_r: std::f64::consts::TAU / period,
            period_r: period,
            length,
            scratch: ElementScratch::for_elements(system.nonlinear()),
            mass_lu,
            tangent: Lu::new(n),
            kt: z(n, n),
            ct: z(n, n),
            kt0: z(n, n),
            ct0: z(n, n),
            sq: z(n, m),
            sv: z(n, m),
            sa: z(n, m),
            b: z(n, m),
            d: z(n, m),
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            q1: vec![0.0; n],
            v1: vec![0.0; n],
            a1: vec![0.0; n],
            r: vec![0.0; n],
            f: vec![0.0; n],
            g0: vec![0.0; n],
            samples: Vec::new(),
            cache_u: Vec::new(),
            cache_p: f64::NAN,
            cache_sens: false,
            last_status: Status::Success,
            touched_wall: false,
            system,
        })
    }

    /// The unknowns u of the state x₀ = [q₀; v₀] and period T [s].
    pub fn unknowns(&self, x0: &[f64], period: f64) -> Vec<f64> {
        let n = self.n;
        let mut u: Vec<f64> = x0[..n].to_vec();
        u.extend(x0[n..2 * n].iter().map(|v| v / self.nu_r));
        u.push((period / self.period_r - 1.0) * self.length);
        u
    }

    /// The period T [s] of the unknowns `u`.
    pub fn period(&self, u: &[f64]) -> f64 {
        self.period_r * (1.0 + u[2 * self.n] / self.length)
    }

    /// The state x₀ = [q₀; v₀] of the unknowns `u`.
    pub fn state(&self, u: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut x = u[..n].to_vec();
        x.extend(u[n..2 * n].iter().map(|w| w * self.nu_r));
        x
    }

    /// The orbit through `u` at `p`: displacements at the N + 1 step times t_j = j T/N
    /// (row-major, N + 1 rows of n), `None` if the integration failed.
    pub fn orbit(&mut self, u: &[f64], p: f64) -> Option<&[f64]> {
        self.integrate(u, p, false).then_some(&self.samples[..])
    }

    /// Per DOF, the largest |q(t)| over the orbit through `u` at `p`: the largest sample,
    /// refined by the parabola through it and its neighbours (error O(h³) of the amplitude).
    pub fn peak_amplitudes(&mut self, u: &[f64], p: f64) -> Option<Vec<f64>> {
        let n = self.n;
        let steps = self.steps;
        let s = self.orbit(u, p)?;
        Some(
            (0..n)
                .map(|d| {
                    let at = |j: usize| s[(j % steps) * n + d].abs();
                    let j = (0..steps)
                        .max_by(|&a, &b| at(a).total_cmp(&at(b)))
                        .unwrap_or(0);
                    let (y0, y1, y2) = (at(j + steps - 1), at(j), at(j + 1));
                    let den = y0 - 2.0 * y1 + y2;
                    if den < 0.0 {
                        y1 - 0.125 * (y2 - y0) * (y2 - y0) / den
                    } else {
                        y1
                    }
                })
                .collect(),
        )
    }

    fn apply(&mut self, p: f64) {
        if self.system.param_of(&self.handle) != Some(p) {
            self.system.set_param_of(&self.handle, p);
        }
    }

    /// Internal force g = C v + K q + f_nl(q, v) at (q1, v1) into `r`.
    fn internal(&mut self, ctx: &Context) {
        let sys = &self.system;
        self.r.iter_mut().for_each(|x| *x = 0.0);
        self.scratch
            .add_forces(sys.nonlinear(), ctx, &self.q1, &self.v1, &mut self.r);
        let (k, c) = (sys.stiffness(), sys.damping());
        for j in 0..self.n {
            let (qj, vj) = (self.q1[j], self.v1[j]);
            for i in 0..self.n {
                self.r[i] += k[(i, j)] * qj + c[(i, j)] * vj;
            }
        }
    }

    /// K_t, C_t at (q1, v1).
    fn tangents(&mut self, ctx: &Context) {
        let sys = &self.system;
        self.kt.copy_from(sys.stiffness());
        self.ct.copy_from(sys.damping());
        let (kt, ct) = (&mut self.kt, &mut self.ct);
        self.scratch
            .add_jacobians(sys.nonlinear(), ctx, &self.q1, &self.v1, |i, j, k, c| {
                kt[(i, j)] += k;
                ct[(i, j)] += c;
            });
    }

    /// Integrates one period from `u` at `p` (with the sensitivities when `sens`), unless the
    /// last call did. False on failure (`last_status` says why).
    fn integrate(&mut self, u: &[f64], p: f64, sens: bool) -> bool {
        if self.cache_p == p && self.cache_u == u && (self.cache_sens || !sens) {
            return self.last_status.is_success();
        }
        self.apply(p);
        self.cache_u.clear();
        self.cache_u.extend_from_slice(u);
        self.cache_p = p;
        self.cache_sens = sens;
        self.last_status = self.run(u, sens);
        self.touched_wall |= matches!(self.last_status, Status::BearingContact { .. });
        self.last_status.is_success()
    }

    fn run(&mut self, u: &[f64], sens: bool) -> Status {
        let n = self.n;
        let steps = self.steps;
        let period = self.period(u);
        if !(period.is_finite() && period > 0.0) || u.iter().any(|x| !x.is_finite()) {
            return Status::NonFinite { at: 0.0 };
        }
        let h = period / steps as f64;
        let al = ALPHA;
        let (beta, gamma) = ((1.0 - al) * (1.0 - al) / 4.0, 0.5 - al);
        let (cc, ck) = ((1.0 + al) * gamma * h, (1.0 + al) * beta * h * h);
        self.q1.copy_from_slice(&u[..n]);
        for i in 0..n {
            self.v1[i] = u[n + i] * self.nu_r;
        }
        self.system.external_force_into(0.0, 0.0, &mut self.f);
        let ctx = Context::of(&self.system, 0.0, 0.0);
        self.internal(&ctx);
        self.g0.copy_from_slice(&self.r);
        for i in 0..n {
            self.a1[i] = self.f[i] - self.r[i];
        }
        self.mass_lu.solve_in_place(&mut self.a1);
        if sens {
            // dq₀ = [I 0 0], dv₀ = [0 ν_r I 0], da₀ = −M⁻¹ (K_t dq₀ + C_t dv₀).
            self.tangents(&ctx);
            self.sq.fill(0.0);
            self.sv.fill(0.0);
            for i in 0..n {
                self.sq[(i, i)] = 1.0;
                self.sv[(i, n + i)] = self.nu_r;
                for j in 0..n {
                    self.sa[(i, j)] = -self.kt[(i, j)];
                    self.sa[(i, n + j)] = -self.ct[(i, j)] * self.nu_r;
                }
                self.sa[(i, 2 * n)] = 0.0;
            }
            for c in 0..2 * n + 1 {
                self.mass_lu.solve_in_place(self.sa.col_as_slice_mut(c));
            }
        }
        self.samples.clear();
        self.samples.extend_from_slice(&self.q1);
        for step in 1..=steps {
            std::mem::swap(&mut self.q, &mut self.q1);
            std::mem::swap(&mut self.v, &mut self.v1);
            std::mem::swap(&mut self.a, &mut self.a1);
            if sens {
                // The old state's tangents, for HHT's α-weighted old force.
                std::mem::swap(&mut self.kt0, &mut self.kt);
                std::mem::swap(&mut self.ct0, &mut self.ct);
            }
            self.a1.copy_from_slice(&self.a);
            let t1 = step as f64 * h;
            let ctx = Context::of(&self.system, t1, 0.0);
            // Chord iterations on the last factorised tangent, refreshed at the iterate when
            // they contract slowly; a sensitivity step factorises the converged tangent
            // (exact derivative), which the next step's chord then reuses.
            let mut converged = false;
            let mut last = f64::INFINITY;
            if step == 1 {
                self.predict(h, beta, gamma);
                self.factor_tangent(&ctx, cc, ck);
            }
            for _ in 0..MAX_ITERATIONS {
                self.predict(h, beta, gamma);
                self.internal(&ctx);
                let mass = self.system.mass();
                for i in 0..n {
                    self.r[i] = (1.0 + al) * self.r[i] - al * self.g0[i] - self.f[i];
                }
                for j in 0..n {
                    for i in 0..n {
                        self.r[i] += mass[(i, j)] * self.a1[j];
                    }
                }
                self.tangent.solve_in_place(&mut self.r);
                let mut da = 0.0f64;
                for i in 0..n {
                    self.a1[i] -= self.r[i];
                    da = da.max(self.r[i].abs());
                }
                if !da.is_finite() {
                    return Status::NonFinite { at: t1 };
                }
                if beta * h * h * da <= TOLERANCE * (norm_inf(&self.q1) + TOLERANCE) {
                    converged = true;
                    break;
                }
                if da > SLOW * last {
                    self.predict(h, beta, gamma);
                    self.factor_tangent(&ctx, cc, ck);
                }
                last = da;
            }
            self.predict(h, beta, gamma);
            if film_contact(self.system.nonlinear(), &self.q1) {
                return Status::BearingContact { at: t1 };
            }
            if !converged {
                return Status::CorrectorFailed {
                    at: t1,
                    residual: None,
                };
            }
            self.samples.extend_from_slice(&self.q1);
            if sens {
                self.factor_tangent(&ctx, cc, ck);
                self.sensitivity_step(h, beta, gamma);
            }
            self.internal(&ctx);
            self.g0.copy_from_slice(&self.r);
        }
        Status::Success
    }

    /// Factorises the tangent M + (1+α)(γh C_t + βh² K_t) at (q1, v1), K_t and C_t kept.
    fn factor_tangent(&mut self, ctx: &Context, cc: f64, ck: f64) {
        self.tangents(ctx);
        let mass = self.system.mass();
        let mut s = self.tangent.storage_mut();
        for j in 0..self.n {
            for i in 0..self.n {
                s[(i, j)] = mass[(i, j)] + cc * self.ct[(i, j)] + ck * self.kt[(i, j)];
            }
        }
        self.tangent.factor_stored();
    }

    /// q1, v1 of the iterate a1 from the step's start (q, v, a).
    fn predict(&mut self, h: f64, beta: f64, gamma: f64) {
        for i in 0..self.n {
            let (a0, a1) = (self.a[i], self.a1[i]);
            self.q1[i] = self.q[i] + h * self.v[i] + h * h * ((0.5 - beta) * a0 + beta * a1);
            self.v1[i] = self.v[i] + h * ((1.0 - gamma) * a0 + gamma * a1);
        }
    }

    /// Carries dq, dv, da over the step just taken, whose tangent (factorised at the last
    /// iterate) and K_t, C_t are current, K_t, C_t of its start in `kt0`, `ct0`:
    /// T da₁ = −(1+α)(K_t B + C_t D) + α (K_t,0 dq₀ + C_t,0 dv₀), dq₁ = B + βh² da₁,
    /// dv₁ = D + γh da₁.
    fn sensitivity_step(&mut self, h: f64, beta: f64, gamma: f64) {
        let n = self.n;
        let al = ALPHA;
        let dh = self.period_r / self.length / self.steps as f64;
        let m = 2 * n + 1;
        let (bq, bv) = (h * h * (0.5 - beta), h * (1.0 - gamma));
        for c in 0..m {
            for i in 0..n {
                self.b[(i, c)] = self.sq[(i, c)] + h * self.sv[(i, c)] + bq * self.sa[(i, c)];
                self.d[(i, c)] = self.sv[(i, c)] + bv * self.sa[(i, c)];
            }
        }
        for i in 0..n {
            let (a0, a1) = (self.a[i], self.a1[i]);
            let wq = self.v[i] + 2.0 * h * ((0.5 - beta) * a0 + beta * a1);
            let wv = (1.0 - gamma) * a0 + gamma * a1;
            self.b[(i, 2 * n)] += wq * dh;
            self.d[(i, 2 * n)] += wv * dh;
        }
        let terms = [
            (&self.kt, &self.b, -(1.0 + al)),
            (&self.ct, &self.d, -(1.0 + al)),
            (&self.kt0, &self.sq, al),
            (&self.ct0, &self.sv, al),
        ];
        for (k, (mat, rhs, scale)) in terms.into_iter().enumerate() {
            if scale == 0.0 {
                continue;
            }
            faer::linalg::matmul::matmul(
                self.sa.as_mut(),
                if k == 0 {
                    faer::Accum::Replace
                } else {
                    faer::Accum::Add
                },
                mat.as_ref(),
                rhs.as_ref(),
                scale,
                faer::Par::Seq,
            );
        }
        for c in 0..m {
            self.tangent.solve_in_place(self.sa.col_as_slice_mut(c));
            for i in 0..n {
                self.sq[(i, c)] = self.b[(i, c)] + beta * h * h * self.sa[(i, c)];
                self.sv[(i, c)] = self.d[(i, c)] + gamma * h * self.sa[(i, c)];
            }
        }
    }

    /// The map's monodromy ∂x_N/∂x₀ in the scaled state [q; v/ν_r] (similar to the unscaled
    /// one: the same eigenvalues), `None` if the integration failed.
    fn monodromy(&mut self, u: &[f64], p: f64) -> Option<Mat<f64>> {
        if !self.integrate(u, p, true) {
            return None;
        }
        let n = self.n;
        Some(Mat::from_fn(2 * n, 2 * n, |i, j| {
            if i < n {
                self.sq[(i, j)]
            } else {
                self.sv[(i - n, j)] / self.nu_r
            }
        }))
    }
}

impl<M: SecondOrderSystem> Residual for NewmarkShooting<M> {
    fn dim(&self) -> usize {
        2 * self.n + 1
    }

    fn residual_into(&mut self, u: &[f64], p: f64, out: &mut [f64]) {
        let n = self.n;
        if !self.integrate(u, p, false) {
            out.iter_mut().for_each(|x| *x = f64::NAN);
            return;
        }
        for i in 0..n {
            out[i] = self.q1[i] - u[i];
            out[n + i] = self.v1[i] / self.nu_r - u[n + i];
        }
        out[2 * n] = u[n + self.phase];
    }

    fn jacobian_into(&mut self, u: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        let n = self.n;
        let m = 2 * n + 1;
        if !self.integrate(u, p, true) {
            for j in 0..m {
                for i in 0..m {
                    jac[(i, j)] = f64::NAN;
                }
            }
            return;
        }
        for j in 0..m {
            for i in 0..n {
                jac[(i, j)] = self.sq[(i, j)] - f64::from(u8::from(i == j));
                jac[(n + i, j)] = self.sv[(i, j)] / self.nu_r - f64::from(u8::from(n + i == j));
            }
            jac[(2 * n, j)] = f64::from(u8::from(j == n + self.phase));
        }
    }

    fn prefers_newton(&self) -> bool {
        true
    }

    fn floquet_multipliers(&mut self, u: &[f64], p: f64) -> Option<Vec<C64>> {
        let mut ev = eigenvalues(self.monodromy(u, p)?.as_ref())?;
        let one = C64::new(1.0, 0.0);
        let k =
            (0..ev.len()).min_by(|&a, &b| (ev[a] - one).norm().total_cmp(&(ev[b] - one).norm()))?;
        ev.remove(k);
        Some(ev)
    }
}

/// The limit-cycle branch of `model` in its `speed` traced by shooting with `steps` HHT-α
/// steps per period, from the second cycle of the HB branch `hb` (whose points carry their
/// frequency) in that branch's direction, within `range` [rad/s]: the same curve as HB by an
/// independent method (amplitude at `response_dof`, also the phase DOF; monodromy stability).
/// A branch whose orbit reaches a bearing's wall ends `bearing_contact`. `None` when `hb`
/// has fewer than three cycles or the system cannot be shot.
pub fn limit_cycles<M: SecondOrderSystem + Clone>(
    model: &M,
    hb: &crate::harmonic::response::ResponseCurve,
    steps: usize,
    range: (f64, f64),
    response_dof: usize,
    observer: &mut dyn crate::system::Observer,
) -> Option<crate::harmonic::response::ResponseCurve> {
    use crate::harmonic::measure::{peak, state_at};
    use crate::harmonic::response::{curve_events, CurvePoint, ResponseCurve};
    let n = model.ndof();
    let (p0, p1) = (hb.points.get(1)?, hb.points.get(2)?);
    let w = p0.frequency?;
    let period = std::f64::consts::TAU / w;
    let length = model
        .nonlinear()
        .iter()
        .filter_map(|e| e.film())
        .map(|f| f.clearance)
        .fold(f64::INFINITY, f64::min);
    let length = if length.is_finite() {
        length
    } else {
        p0.amplitude.max(1e-9)
    };
    let blocks = p0.coefficients.len() / n;
    let c: Vec<f64> = (0..blocks)
        .map(|b| p0.coefficients[b * n + response_dof])
        .collect();
    let x0 = state_at(&p0.coefficients, n, w, peak(&c).0);
    let speed = ParamId("speed".into());
    let mut sh =
        NewmarkShooting::new(model.clone(), &speed, steps, response_dof, period, length).ok()?;
    let u0 = sh.unknowns(&x0, period);
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    let to = if p1.parameter > p0.parameter { hi } else { lo };
    // Every DOF's position and velocity is an unknown (HB's condensed unknowns are the
    // journals' alone, which move least): a scale of a few clearances gives steps like HB's.
    let opts = crate::continuation::ContinuationOptions {
        state_scale: SCALE * length,
        ..Default::default()
    };
    let branch = crate::continuation::Palc::new(&mut sh, opts, p0.parameter, to, "speed", observer)
        .with_bounds(lo, hi)
        .run(u0);
    let mut status = branch.status.clone();
    if !status.is_success() && sh.touched_wall {
        if let Some(last) = branch.points.last() {
            status = Status::BearingContact { at: last.parameter };
        }
    }
    let points: Vec<CurvePoint> = branch
        .points
        .iter()
        .map(|p| {
            let amplitudes = sh
                .peak_amplitudes(&p.state, p.parameter)
                .unwrap_or_else(|| vec![f64::NAN; n]);
            CurvePoint {
                parameter: p.parameter,
                amplitude: amplitudes[response_dof],
                amplitudes,
                stable: p.stable,
                multipliers: p.multipliers.clone(),
                event: p.event,
                coefficients: p.state.clone(),
                frequency: Some(std::f64::consts::TAU / sh.period(&p.state)),
            }
        })
        .collect();
    let events = curve_events(&branch.events, &points);
    Some(ResponseCurve {
        schema_version: crate::harmonic::response::SCHEMA_VERSION,
        kind: "shooting".into(),
        parameter: "speed".into(),
        omega: None,
        response_dof,
        response_label: None,
        ndof: n,
        dofs: None,
        harmonics: 0,
        subharmonic: 1,
        samples: steps,
        points,
        events,
        status,
        stats: branch.stats,
        stability_method: Some("monodromy".into()),
        stability_order: Some(2.0 * n as f64),
    })
}
