//! A [`SecondOrderSystem`] as a first-order system x' = f(t, x), x = [q; q̇]:
//!
//! q̇' = M⁻¹ (f_ext(t; ω) − C q̇ − K q − f_nl(q, q̇)),
//!
//! with the analytic Jacobian ∂f/∂x = [[0, I], [−M⁻¹(K + ∂f_nl/∂q), −M⁻¹(C + ∂f_nl/∂q̇)]].

use crate::linalg::Lu;
use crate::system::{
    Context, ElementScratch, FirstOrderSystem, Param, ParamId, ParamTarget, SecondOrderSystem,
};
use faer::MatMut;

/// The state-space form of a mechanical system at excitation frequency ω [rad/s]. M⁻¹ is
/// formed once (and again whenever a parameter change alters M).
#[derive(Clone)]
pub struct StateSpace<S: SecondOrderSystem> {
    sys: S,
    omega: f64,
    n: usize,
    /// Row-major copies of M⁻¹, K, C and of M (to notice mass changes).
    minv: Vec<f64>,
    k: Vec<f64>,
    c: Vec<f64>,
    m: Vec<f64>,
    forced: bool,
    /// K and C may have moved under [`StateSpace::system_mut`]: re-read them.
    stale: bool,
    // Scratch.
    f: Vec<f64>,
    fnl: Vec<f64>,
    kt: Vec<f64>,
    ct: Vec<f64>,
    col: Vec<f64>,
    scratch: ElementScratch,
}

/// Whether some harmonic k ≥ 1 of ω has a non-zero amplitude.
pub fn is_forced<S: SecondOrderSystem>(sys: &S) -> bool {
    sys.forcing()
        .iter()
        .any(|h| h.harmonic >= 1 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0))
}

/// Copies `m` into `v` row-major (reusing its storage).
fn row_major_into(m: &faer::Mat<f64>, v: &mut Vec<f64>) {
    let (r, c) = (m.nrows(), m.ncols());
    v.resize(r * c, 0.0);
    for i in 0..r {
        for j in 0..c {
            v[i * c + j] = m[(i, j)];
        }
    }
}

impl<S: SecondOrderSystem> StateSpace<S> {
    /// Wraps `sys` at excitation frequency `omega` [rad/s]. Errors when M is singular, the
    /// matrices are not n × n, or ω is not finite (or not > 0 for a forced system).
    pub fn new(sys: S, omega: f64) -> Result<Self, String> {
        let n = sys.ndof();
        for (name, m) in [
            ("mass", sys.mass()),
            ("damping", sys.damping()),
            ("stiffness", sys.stiffness()),
        ] {
            if m.nrows() != n || m.ncols() != n {
                return Err(format!("{name} matrix is not {n} × {n}"));
            }
        }
        let forced = is_forced(&sys);
        if !omega.is_finite() || omega < 0.0 || (forced && omega == 0.0) {
            return Err(format!(
                "omega: expected a finite excitation frequency > 0 [rad/s], got {omega}"
            ));
        }
        let mut s = StateSpace {
            omega,
            n,
            minv: vec![0.0; n * n],
            k: Vec::new(),
            c: Vec::new(),
            m: Vec::new(),
            forced,
            stale: false,
            f: vec![0.0; n],
            fnl: vec![0.0; n],
            kt: vec![0.0; n * n],
            ct: vec![0.0; n * n],
            col: vec![0.0; n],
            scratch: ElementScratch::for_elements(sys.nonlinear()),
            sys,
        };
        s.refresh()?;
        Ok(s)
    }

    /// Re-reads K, C and (when it changed) M from the system.
    fn refresh(&mut self) -> Result<(), String> {
        let n = self.n;
        row_major_into(self.sys.stiffness(), &mut self.k);
        row_major_into(self.sys.damping(), &mut self.c);
        let mass = self.sys.mass();
        let changed = self.m.len() != n * n
            || (0..n).any(|i| (0..n).any(|j| self.m[i * n + j] != mass[(i, j)]));
        if changed {
            let mut lu = Lu::new(n);
            lu.factor(self.sys.mass().as_ref());
            if n > 0 && lu.pivot_ratio() < 1e-14 {
                return Err("mass matrix is singular".into());
            }
            for j in 0..n {
                self.col.iter_mut().for_each(|v| *v = 0.0);
                self.col[j] = 1.0;
                lu.solve_in_place(&mut self.col);
                for i in 0..n {
                    self.minv[i * n + j] = self.col[i];
                }
            }
            if self.minv.iter().any(|v| !v.is_finite()) {
                return Err("mass matrix is singular".into());
            }
            row_major_into(self.sys.mass(), &mut self.m);
        }
        self.forced = is_forced(&self.sys);
        Ok(())
    }

    /// Re-reads K(Ω), C(Ω) when the system follows a speed history and its speed moved.
    fn follow_spin(&mut self, t: f64) {
        if self.sys.follow_spin(t) || std::mem::take(&mut self.stale) {
            row_major_into(self.sys.stiffness(), &mut self.k);
            row_major_into(self.sys.damping(), &mut self.c);
        }
    }

    /// The wrapped mechanical system.
    pub fn system(&self) -> &S {
        &self.sys
    }
    /// The wrapped system, for an integrator of its own ([`crate::time::Newmark`]) that moves
    /// its speed; the copies of K and C are re-read at the next evaluation.
    pub fn system_mut(&mut self) -> &mut S {
        self.stale = true;
        &mut self.sys
    }
    /// Excitation frequency ω [rad/s].
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// Number of DOFs n (the state has 2n components).
    pub fn ndof(&self) -> usize {
        self.n
    }
}

impl<S: SecondOrderSystem> FirstOrderSystem for StateSpace<S> {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn at_wall(&self, x: &[f64]) -> bool {
        crate::system::film_contact(self.sys.nonlinear(), &x[..self.n])
    }

    fn rhs_into(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.follow_spin(t);
        let n = self.n;
        let (q, v) = x.split_at(n);
        self.sys.external_force_into(t, self.omega, &mut self.f);
        if !self.sys.nonlinear().is_empty() {
            self.fnl.iter_mut().for_each(|x| *x = 0.0);
            let ctx = Context::of(&self.sys, t, self.omega);
            self.scratch
                .add_forces(self.sys.nonlinear(), &ctx, q, v, &mut self.fnl);
            for i in 0..n {
                self.f[i] -= self.fnl[i];
            }
        }
        for i in 0..n {
            let (kr, cr) = (&self.k[i * n..(i + 1) * n], &self.c[i * n..(i + 1) * n]);
            let mut s = 0.0;
            for j in 0..n {
                s += kr[j] * q[j] + cr[j] * v[j];
            }
            self.f[i] -= s;
        }
        let (dq, dv) = dxdt.split_at_mut(n);
        dq.copy_from_slice(v);
        for i in 0..n {
            let mr = &self.minv[i * n..(i + 1) * n];
            dv[i] = mr.iter().zip(&self.f).map(|(a, b)| a * b).sum();
        }
    }

    fn jacobian_into(&mut self, t: f64, x: &[f64], mut jac: MatMut<'_, f64>) {
        self.follow_spin(t);
        let n = self.n;
        let (q, v) = x.split_at(n);
        let ctx = Context::of(&self.sys, t, self.omega);
        self.kt.copy_from_slice(&self.k);
        self.ct.copy_from_slice(&self.c);
        let (kt, ct) = (&mut self.kt, &mut self.ct);
        self.scratch
            .add_jacobians(self.sys.nonlinear(), &ctx, q, v, |i, j, k, c| {
                kt[i * n + j] += k;
                ct[i * n + j] += c;
            });
        for i in 0..2 * n {
            for j in 0..2 * n {
                jac[(i, j)] = 0.0;
            }
        }
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
            let mr = &self.minv[i * n..(i + 1) * n];
            for j in 0..n {
                let (mut a, mut b) = (0.0, 0.0);
                for l in 0..n {
                    a += mr[l] * self.kt[l * n + j];
                    b += mr[l] * self.ct[l * n + j];
                }
                jac[(n + i, j)] = -a;
                jac[(n + i, n + j)] = -b;
            }
        }
    }

    /// 2π/ω when forced at a steady speed; `None` under a speed history (not periodic).
    fn forcing_period(&self) -> Option<f64> {
        (self.forced && !self.sys.speed_profiled()).then(|| 2.0 * std::f64::consts::PI / self.omega)
    }

    fn param(&self, id: &ParamId) -> Option<f64> {
        self.param_of(&self.resolve_param(id)?)
    }

    fn set_param(&mut self, id: &ParamId, value: f64) -> bool {
        match self.resolve_param(id) {
            Some(p) => self.set_param_of(&p, value),
            None => false,
        }
    }

    /// ω, or the system's own parameters. On a system whose loads turn with the rotor ω is
    /// the spin speed: `omega` resolves to `speed`.
    fn resolve_param(&self, id: &ParamId) -> Option<Param> {
        if !id.is_omega() {
            return self.sys.resolve_param(id);
        }
        if self.sys.synchronous_omega().is_none() {
            return Some(Param::new(id, ParamTarget::Omega));
        }
        let speed = self.sys.resolve_param(&ParamId("speed".into()))?;
        Some(Param::new(id, speed.target))
    }

    fn param_of(&self, p: &Param) -> Option<f64> {
        match p.target {
            ParamTarget::Omega => Some(self.omega),
            _ => self.sys.param_of(p),
        }
    }

    /// Sets ω or a system parameter (then K, C and, if it changed, M⁻¹ are refreshed; a change
    /// that makes M singular is refused and returns false).
    fn set_param_of(&mut self, p: &Param, value: f64) -> bool {
        if p.target == ParamTarget::Omega {
            if !value.is_finite() || value <= 0.0 {
                return false;
            }
            self.omega = value;
            return true;
        }
        let old = self.sys.param_of(p);
        if !self.sys.set_param_of(p, value) {
            return false;
        }
        if let Some(w) = self.sys.synchronous_omega() {
            self.omega = w;
        }
        if self.refresh().is_ok() {
            return true;
        }
        // Singular mass: put the old value back.
        if let Some(v) = old {
            self.sys.set_param_of(p, v);
            let _ = self.refresh();
        }
        false
    }

    fn param_names(&self) -> Vec<String> {
        let mut v = self.sys.param_names();
        if !v.iter().any(|s| s == "omega") {
            v.insert(0, "omega".into());
        }
        v
    }

    /// `q0 … v0 …`, or a reduced model's coordinate names and their rates (`node4.x`, …,
    /// `node4.x_dot`, …).
    fn state_names(&self) -> Vec<String> {
        match self.sys.coordinate_names() {
            Some(c) => c
                .iter()
                .cloned()
                .chain(c.iter().map(|s| format!("{s}_dot")))
                .collect(),
            None => (0..self.n)
                .map(|i| format!("q{i}"))
                .chain((0..self.n).map(|i| format!("v{i}")))
                .collect(),
        }
    }
}
