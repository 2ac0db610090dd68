//! Harmonic balance with the alternating frequency–time (AFT) scheme, as a [`Residual`].
//!
//! The periodic response is q(t) = c₀ + Σ_{k=1..H} [c_k cos(k w t) + s_k sin(k w t)] with base
//! frequency w = ω/ν (ν = 1 for period-T responses, ν > 1 for subharmonics of period ν T).
//! The unknowns are stored harmonic-block by harmonic-block: `[c₀ | c₁ | s₁ | … | c_H | s_H]`,
//! each block holding the n DOFs. Balancing the coefficients of M q'' + C q' + K q + f_nl = f_ext
//! gives, for k ≥ 1,
//!
//! cos: (K − k²w²M) c_k + k w C s_k + f̂ᶜ_k = f_ext,kᶜ,  sin: (K − k²w²M) s_k − k w C c_k + f̂ˢ_k = f_ext,kˢ,
//!
//! where f̂ are the Fourier coefficients of f_nl(q(t), q̇(t)) computed by sampling q and q̇ at N
//! equispaced instants (inverse real FFT), evaluating the local elements, and transforming back
//! (Cameron & Griffin 1989, *J. Appl. Mech.* 56:149). Only the DOFs touched by nonlinear
//! elements are transformed. The Jacobian of f̂ is the exact derivative of the sampled scheme:
//! Σ_j P_r(t_j) [∂f/∂q(t_j) φ_c(t_j) + ∂f/∂q̇(t_j) φ̇_c(t_j)] for trial functions φ.

use crate::system::{
    Context, ElementScratch, LocalNonlinearity, Param, ParamId, ParamTarget, Residual,
    SecondOrderSystem,
};
use faer::{Mat, MatMut};
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::Arc;

pub use super::cost::{Condensed, HarmonicCost, MAX_BYTES};

/// Options of the harmonic-balance discretisation.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HarmonicOptions {
    /// Highest harmonic H of the base frequency ω/ν.
    pub harmonics: usize,
    /// Time samples per period for the AFT; 0 picks the default, the smallest power of two
    /// ≥ 4(H + 1) and ≥ 64. A cubic term of a response with harmonics ≤ H has harmonics ≤ 3H,
    /// which alias onto 0..H only when N ≤ 4H, so the default is alias-free for polynomial
    /// springs up to cubic; non-smooth elements want more samples.
    pub samples: usize,
    /// Subharmonic order ν: the response has base frequency ω/ν (period ν·2π/ω).
    pub subharmonic: usize,
    /// Condense the balance on the DOFs the nonlinear elements act on (see
    /// [`super::condensed`]): `Some(true)` always, `Some(false)` never, `None` when it pays
    /// ([`HarmonicOptions::condenses`]).
    pub condense: Option<bool>,
}

impl Default for HarmonicOptions {
    fn default() -> Self {
        HarmonicOptions {
            harmonics: 7,
            samples: 0,
            subharmonic: 1,
            condense: None,
        }
    }
}

/// Largest accepted H (the HB Jacobian has n(2H+1) rows).
pub const MAX_HARMONICS: usize = 1000;
/// Largest accepted subharmonic order ν.
pub const MAX_SUBHARMONIC: usize = 64;
/// Largest accepted number of AFT samples per period.
pub const MAX_SAMPLES: usize = 1 << 20;

impl HarmonicOptions {
    /// Checks the options; the message names the offending key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if !(1..=MAX_HARMONICS).contains(&self.harmonics) {
            return Err((
                "harmonics",
                format!("expected a whole number ≥ 1 and ≤ {MAX_HARMONICS}"),
            ));
        }
        if !(1..=MAX_SUBHARMONIC).contains(&self.subharmonic) {
            return Err((
                "subharmonic",
                format!("expected a whole number ≥ 1 and ≤ {MAX_SUBHARMONIC}"),
            ));
        }
        if self.samples > MAX_SAMPLES {
            return Err((
                "samples",
                format!("expected at most {MAX_SAMPLES} samples per period"),
            ));
        }
        if self.samples != 0 && self.samples < 2 * self.harmonics + 2 {
            return Err((
                "samples",
                format!(
                    "expected 0 (automatic) or at least 2·harmonics + 2 = {}",
                    2 * self.harmonics + 2
                ),
            ));
        }
        if self.samples % 2 == 1 {
            return Err(("samples", "expected an even number of samples".into()));
        }
        Ok(())
    }

    /// The number of AFT samples actually used.
    pub fn sample_count(&self) -> usize {
        if self.samples > 0 {
            self.samples
        } else {
            (4 * (self.harmonics + 1)).max(64).next_power_of_two()
        }
    }
}

/// The DOFs some nonlinear element of `system` acts on, sorted, each once.
pub fn nonlinear_dofs<S: SecondOrderSystem + ?Sized>(system: &S) -> Vec<usize> {
    let mut dofs: Vec<usize> = system
        .nonlinear()
        .iter()
        .flat_map(|e| e.dofs().to_vec())
        .collect();
    dofs.sort_unstable();
    dofs.dedup();
    dofs
}

/// The harmonic-balance residual of a [`SecondOrderSystem`], continued in ω or in any named
/// parameter of the system (then ω is held at [`HarmonicBalance::omega`]).
pub struct HarmonicBalance<S: SecondOrderSystem> {
    /// The mechanical system.
    pub system: S,
    /// Excitation frequency ω [rad/s] (the continuation parameter when `param` is `omega`).
    pub omega: f64,
    pub(super) param: ParamId,
    /// `param` resolved once against the system (target `Omega` for ω).
    handle: Param,
    /// ω = order × p when the excitation is tied to the parameter (synchronous with the speed).
    pub(super) order: Option<f64>,
    /// Base frequency of the last synthesis (the AFT samples' time step follows from it).
    sample_w: f64,
    pub(super) n: usize,
    pub(super) h: usize,
    pub(super) nu: usize,
    pub(super) nt: usize,
    /// Nonlinear DOFs (sorted) and, per element, the local → nonlinear-DOF index map.
    pub(super) nl_dofs: Vec<usize>,
    elem_map: Vec<Vec<usize>>,
    /// Pairs (row nl-dof, col nl-dof) coupled by some element, and per element the pair index
    /// of each local (a, b).
    pairs: Vec<(usize, usize)>,
    elem_pairs: Vec<Vec<usize>>,
    elements: ElementScratch,
    pub(super) velocity: bool,
    // Trial functions φ_c(t_j), their time derivatives divided by w, projections P_r(t_j).
    basis: Mat<f64>,
    basis_dot: Mat<f64>,
    proj: Mat<f64>,
    fft: Arc<dyn RealToComplex<f64>>,
    ifft: Arc<dyn ComplexToReal<f64>>,
    // Scratch (no allocation during evaluation).
    spec: Vec<Complex<f64>>,
    fft_scratch: Vec<Complex<f64>>,
    q_t: Vec<f64>,
    v_t: Vec<f64>,
    f_t: Vec<f64>,
    gq_t: Vec<f64>,
    gv_t: Vec<f64>,
    tmp: Mat<f64>,
    /// One (2H+1)² AFT block.
    block: Mat<f64>,
    pub(super) fd_plus: Vec<f64>,
    pub(super) fd_minus: Vec<f64>,
    /// DOFs per harmonic block of the unknowns: n, or m when condensed.
    pub(super) stride: usize,
    /// Position of each nonlinear DOF inside a block of the unknowns.
    pub(super) nl_pos: Vec<usize>,
    /// The elimination of the linear DOFs, when condensed.
    pub(super) condensation: Option<super::condensed::Condensation>,
    /// Orders of the stability eigenproblems solved (sum, count): the dense Hill matrix's
    /// 2n(2H+1), or the Krylov dimension.
    pub(super) stability_orders: (usize, usize),
    /// The DOFs whose coefficients a reported state holds (`None`: every DOF).
    pub(super) report: Option<Vec<usize>>,
    /// The Krylov dimension Hill's Arnoldi last settled at (condensed or full; 0: none yet),
    /// where the next point's starts.
    pub(super) hill_krylov: usize,
}

impl<S: SecondOrderSystem> HarmonicBalance<S> {
    /// Harmonic balance of `system` continued in `param` (ω when `param.is_omega()`), with ω
    /// fixed at `omega` otherwise.
    pub fn new(system: S, opts: &HarmonicOptions, param: ParamId, omega: f64) -> Self {
        let n = system.ndof();
        let h = opts.harmonics;
        let nt = opts.sample_count();
        let nl_dofs = nonlinear_dofs(&system);
        let local = |d: usize| nl_dofs.binary_search(&d).unwrap();
        let elem_map: Vec<Vec<usize>> = system
            .nonlinear()
            .iter()
            .map(|e| e.dofs().iter().map(|&d| local(d)).collect())
            .collect();
        let mut pairs = Vec::new();
        let mut elem_pairs = Vec::new();
        for m in &elem_map {
            let mut ep = Vec::new();
            for &a in m {
                for &b in m {
                    let idx = match pairs.iter().position(|&p| p == (a, b)) {
                        Some(i) => i,
                        None => {
                            pairs.push((a, b));
                            pairs.len() - 1
                        }
                    };
                    ep.push(idx);
                }
            }
            elem_pairs.push(ep);
        }
        let velocity = system.nonlinear().iter().any(|e| e.depends_on_velocity());
        let nb = 2 * h + 1;
        let theta = |j: usize| 2.0 * std::f64::consts::PI * j as f64 / nt as f64;
        let mut basis = Mat::zeros(nb, nt);
        let mut basis_dot = Mat::zeros(nb, nt);
        let mut proj = Mat::zeros(nb, nt);
        for j in 0..nt {
            basis[(0, j)] = 1.0;
            proj[(0, j)] = 1.0 / nt as f64;
            for k in 1..=h {
                let (s, c) = (k as f64 * theta(j)).sin_cos();
                basis[(2 * k - 1, j)] = c;
                basis[(2 * k, j)] = s;
                basis_dot[(2 * k - 1, j)] = -(k as f64) * s;
                basis_dot[(2 * k, j)] = k as f64 * c;
                proj[(2 * k - 1, j)] = 2.0 * c / nt as f64;
                proj[(2 * k, j)] = 2.0 * s / nt as f64;
            }
        }
        let mut planner = RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(nt);
        let ifft = planner.plan_fft_inverse(nt);
        let scratch_len = fft.get_scratch_len().max(ifft.get_scratch_len());
        let nn = nl_dofs.len();
        let handle = if param.is_omega() {
            Param::new(&param, ParamTarget::Omega)
        } else {
            system
                .resolve_param(&param)
                .unwrap_or_else(|| Param::named(&param))
        };
        HarmonicBalance {
            omega,
            handle,
            param,
            order: None,
            sample_w: 1.0,
            n,
            h,
            nu: opts.subharmonic,
            nt,
            elem_map,
            gq_t: vec![0.0; pairs.len() * nt],
            gv_t: vec![0.0; pairs.len() * nt],
            pairs,
            elem_pairs,
            elements: ElementScratch::for_elements(system.nonlinear()),
            velocity,
            basis,
            basis_dot,
            proj,
            spec: vec![Complex::new(0.0, 0.0); nt / 2 + 1],
            fft_scratch: vec![Complex::new(0.0, 0.0); scratch_len],
            q_t: vec![0.0; nn * nt],
            v_t: vec![0.0; nn * nt],
            f_t: vec![0.0; nn * nt],
            tmp: Mat::zeros(nb, nt),
            block: Mat::zeros(nb, nb),
            fd_minus: vec![0.0; n * nb],
            fd_plus: vec![0.0; n * nb],
            stride: n,
            nl_pos: nl_dofs.clone(),
            condensation: None,
            stability_orders: (0, 0),
            hill_krylov: 0,
            report: None,
            nl_dofs,
            fft,
            ifft,
            system,
        }
    }

    /// Number of DOFs n.
    pub fn ndof(&self) -> usize {
        self.n
    }

    /// Reports only the coefficients of `dofs` (distinct, each < n): a reported state then
    /// holds `dofs.len()` per block, in the order given, and a condensed balance reconstructs
    /// only those (a large model's every DOF at every point is what this saves).
    pub fn reporting(mut self, dofs: Vec<usize>) -> Self {
        self.report = Some(dofs);
        self
    }

    /// The DOFs a reported state holds (`None`: every DOF).
    pub fn reported_dofs(&self) -> Option<&[usize]> {
        self.report.as_deref()
    }
    /// The DOFs the nonlinear elements act on (sorted).
    pub fn nonlinear_dofs(&self) -> &[usize] {
        &self.nl_dofs
    }
    /// Highest harmonic H.
    pub fn harmonics(&self) -> usize {
        self.h
    }
    /// Subharmonic order ν.
    pub fn subharmonic(&self) -> usize {
        self.nu
    }
    /// The continuation parameter.
    pub fn param(&self) -> &ParamId {
        &self.param
    }
    /// AFT samples per period.
    pub fn samples(&self) -> usize {
        self.nt
    }
    /// Base frequency w = ω/ν [rad/s] at continuation value `p`.
    pub fn base_frequency(&self, p: f64) -> f64 {
        self.omega_at(p) / self.nu as f64
    }
    /// Ties the excitation to the continuation parameter: ω = `order` × p (a synchronous
    /// response continued in the spin speed p = Ω, or an order n × Ω excitation). The
    /// parameter's whole effect (G, K_c and the bearing tables at Ω, the unbalance's Ω², ω)
    /// then enters the residual and, by central differences of it, ∂F/∂p.
    pub fn with_order(mut self, order: f64) -> Self {
        self.order = Some(order);
        self.omega = order
            * self
                .system
                .param_of(&self.handle)
                .unwrap_or(self.omega / order);
        self
    }

    /// Whether Hill stability goes by shift-invert Arnoldi (condensed, or a companion order
    /// 2n(2H+1) above [`super::hill_krylov::DENSE_HILL_MAX`]) rather than a dense QR.
    pub fn hill_by_arnoldi(&self) -> bool {
        self.condensation.is_some() || 2 * self.dim() > super::hill_krylov::DENSE_HILL_MAX
    }

    /// The mean order of the stability eigenproblems solved so far (`None`: none).
    pub fn mean_stability_order(&self) -> Option<f64> {
        let (sum, count) = self.stability_orders;
        (count > 0).then(|| sum as f64 / count as f64)
    }

    /// Whether the continuation parameter is ω itself.
    pub(super) fn in_omega(&self) -> bool {
        self.handle.target == ParamTarget::Omega
    }

    /// ω at continuation value `p`.
    pub fn omega_at(&self, p: f64) -> f64 {
        if self.in_omega() {
            p
        } else if let Some(n) = self.order {
            n * p
        } else {
            self.omega
        }
    }

    /// Applies the continuation value `p` to the system (no-op for ω).
    pub fn apply_param(&mut self, p: f64) {
        if !self.in_omega() && self.system.param_of(&self.handle) != Some(p) {
            self.system.set_param_of(&self.handle, p);
        }
        if let Some(n) = self.order {
            self.omega = n * p;
        }
    }

    /// Index among the unknowns of DOF `dof`'s coefficient in block `block` (condensed: only
    /// the retained DOFs have one).
    pub fn unknown_index(&self, block: usize, dof: usize) -> Option<usize> {
        if self.condensation.is_some() {
            let slot = self.nl_dofs.iter().position(|&d| d == dof)?;
            Some(block * self.stride + slot)
        } else {
            (dof < self.n).then_some(block * self.n + dof)
        }
    }

    /// Index of the coefficient of DOF `dof` in harmonic block `block` (0 = c₀, 2k−1 = c_k,
    /// 2k = s_k).
    #[inline]
    pub fn index(&self, block: usize, dof: usize) -> usize {
        block * self.n + dof
    }

    /// The Fourier coefficients (c₀, c₁, s₁, …) of one DOF.
    pub fn dof_coefficients(&self, x: &[f64], dof: usize) -> Vec<f64> {
        (0..2 * self.h + 1).map(|b| x[self.index(b, dof)]).collect()
    }

    /// Linear response (no nonlinear forces) at continuation value `p`: the usual start guess.
    /// On fluid films (which alone may carry the structure) it is the response linearised
    /// about the static equilibrium (films' exact derivatives there).
    pub fn linear_guess(&mut self, p: f64) -> Vec<f64> {
        if crate::modal::equilibrium::has_films(&self.system) {
            if let Some(u) = self.equilibrium_guess(p) {
                return u;
            }
        }
        if self.condensation.is_some() {
            return self.condensed_linear_guess(p);
        }
        self.apply_param(p);
        let nd = self.dim();
        let mut a = Mat::zeros(nd, nd);
        let w = self.base_frequency(p);
        self.linear_into(w, a.as_mut());
        let mut f = vec![0.0; nd];
        self.add_forcing(&mut f, -1.0);
        let mut lu = crate::linalg::Lu::new(nd);
        lu.factor(a.as_ref());
        let rhs = f.clone();
        lu.solve_in_place(&mut f);
        if f.iter().all(|v| v.is_finite()) {
            return f;
        }
        // Λ(w) is singular: without damping, a harmonic k with k w on a natural frequency
        // (the second harmonic of ω = ω_n/2, at the start of an undamped FRF from 0.5 ω_n)
        // has a zero block. Λ is block diagonal by harmonic, so solve block by block: an
        // unforced block's response is zero whether or not it is singular.
        self.blockwise_linear_solve(a.as_ref(), &rhs)
    }

    /// The static equilibrium at `p` as unknowns, plus the linear response about it (`None`
    /// if no equilibrium is found).
    fn equilibrium_guess(&mut self, p: f64) -> Option<Vec<f64>> {
        self.apply_param(p);
        let q = crate::modal::equilibrium::static_equilibrium(&mut self.system)?;
        let mut u = vec![0.0; self.dim()];
        if self.condensation.is_some() {
            for (slot, &d) in self.nl_dofs.iter().enumerate() {
                u[slot] = q[d];
            }
        } else {
            u[..self.n].copy_from_slice(&q);
        }
        // One Newton step from the constant orbit: the response of the structure with the
        // elements linearised at the equilibrium (the harmonics of the AFT Jacobian there).
        let nd = self.dim();
        let mut r = vec![0.0; nd];
        self.residual_into(&u, p, &mut r);
        let mut lu = crate::linalg::Lu::new(nd);
        self.jacobian_into(&u, p, lu.storage_mut());
        lu.factor_stored();
        lu.solve_in_place(&mut r);
        if r.iter().all(|v| v.is_finite()) {
            for (a, d) in u.iter_mut().zip(&r) {
                *a -= d;
            }
        }
        Some(u)
    }

    /// Solves Λ x = f harmonic block by block (Λ from [`Self::linear_into`]), leaving the
    /// blocks with no forcing at zero.
    fn blockwise_linear_solve(&self, a: faer::MatRef<'_, f64>, f: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut x = vec![0.0; f.len()];
        let blocks = std::iter::once((0, n)).chain((1..=self.h).map(|k| ((2 * k - 1) * n, 2 * n)));
        for (start, size) in blocks {
            let rhs = &f[start..start + size];
            if rhs.iter().all(|&v| v == 0.0) {
                continue;
            }
            let mut lu = crate::linalg::Lu::new(size);
            lu.factor(a.submatrix(start, start, size, size));
            let mut b = rhs.to_vec();
            lu.solve_in_place(&mut b);
            x[start..start + size].copy_from_slice(&b);
        }
        x
    }

    /// Adds `sign` × the forcing coefficients to `out`.
    pub(super) fn add_forcing(&self, out: &mut [f64], sign: f64) {
        for hf in self.system.forcing() {
            let k = hf.harmonic * self.nu;
            if k > self.h {
                continue;
            }
            for i in 0..self.n {
                if k == 0 {
                    out[i] -= sign * hf.cos[i];
                } else {
                    out[self.index(2 * k - 1, i)] -= sign * hf.cos[i];
                    out[self.index(2 * k, i)] -= sign * hf.sin[i];
                }
            }
        }
    }

    /// Writes the linear HB operator Λ(w) into `a` (overwrites it).
    fn linear_into(&self, w: f64, mut a: MatMut<'_, f64>) {
        a.fill(0.0);
        let (m, c, k) = (
            self.system.mass(),
            self.system.damping(),
            self.system.stiffness(),
        );
        let n = self.n;
        for i in 0..n {
            for j in 0..n {
                a[(i, j)] = k[(i, j)];
            }
        }
        for h in 1..=self.h {
            let kw = h as f64 * w;
            let (rc, rs) = ((2 * h - 1) * n, 2 * h * n);
            for i in 0..n {
                for j in 0..n {
                    let d = k[(i, j)] - kw * kw * m[(i, j)];
                    let g = kw * c[(i, j)];
                    a[(rc + i, rc + j)] = d;
                    a[(rs + i, rs + j)] = d;
                    a[(rc + i, rs + j)] = g;
                    a[(rs + i, rc + j)] = -g;
                }
            }
        }
    }

    /// Adds Λ(w) x to `out`.
    pub(super) fn add_linear(&self, x: &[f64], w: f64, out: &mut [f64]) {
        super::linear::Linear::of(&self.system).add_balance(x, w, self.h, None, out);
    }

    /// Samples q and q̇ of the nonlinear DOFs over one base period (inverse FFT).
    pub(super) fn synthesize(&mut self, x: &[f64], w: f64) {
        let nt = self.nt;
        self.sample_w = w;
        let stride = self.stride;
        for (l, &d) in self.nl_pos.iter().enumerate() {
            for deriv in [false, true] {
                self.spec
                    .iter_mut()
                    .for_each(|z| *z = Complex::new(0.0, 0.0));
                if !deriv {
                    self.spec[0] = Complex::new(x[d], 0.0);
                }
                for k in 1..=self.h {
                    let c = x[(2 * k - 1) * stride + d];
                    let s = x[2 * k * stride + d];
                    self.spec[k] = if deriv {
                        let kw = k as f64 * w;
                        Complex::new(0.5 * kw * s, 0.5 * kw * c)
                    } else {
                        Complex::new(0.5 * c, -0.5 * s)
                    };
                }
                let out = if deriv {
                    &mut self.v_t[l * nt..(l + 1) * nt]
                } else {
                    &mut self.q_t[l * nt..(l + 1) * nt]
                };
                self.ifft
                    .process_with_scratch(&mut self.spec, out, &mut self.fft_scratch)
                    .expect("inverse FFT sizes are fixed at construction");
            }
        }
    }

    /// Evaluates element forces (and, when `jac`, their Jacobians) at every sample.
    pub(super) fn sample_forces(&mut self, jac: bool) {
        let nt = self.nt;
        self.f_t.iter_mut().for_each(|v| *v = 0.0);
        if jac {
            self.gq_t.iter_mut().for_each(|v| *v = 0.0);
            self.gv_t.iter_mut().for_each(|v| *v = 0.0);
        }
        let elements: &[Box<dyn LocalNonlinearity>] = self.system.nonlinear();
        let sc = &mut self.elements;
        // Sample j sits at t_j = 2π j / (nt w) of the base period, at the steady speed.
        let omega = self.sample_w * self.nu as f64;
        let dt = 2.0 * std::f64::consts::PI / (nt as f64 * self.sample_w);
        for (e, el) in elements.iter().enumerate() {
            let map = &self.elem_map[e];
            for j in 0..nt {
                let ctx = Context::of(&self.system, j as f64 * dt, omega);
                let (q_t, v_t) = (&self.q_t, &self.v_t);
                let m = sc.gather(map, |l| q_t[l * nt + j], |l| v_t[l * nt + j]);
                el.add_force(&ctx, &sc.q[..m], &sc.v[..m], &mut sc.f[..m]);
                for (a, &l) in map.iter().enumerate() {
                    self.f_t[l * nt + j] += sc.f[a];
                }
                if jac {
                    el.add_jacobian(
                        &ctx,
                        &sc.q[..m],
                        &sc.v[..m],
                        &mut sc.kq[..m * m],
                        &mut sc.cq[..m * m],
                    );
                    for (ab, &pi) in self.elem_pairs[e].iter().enumerate() {
                        self.gq_t[pi * nt + j] += sc.kq[ab];
                        self.gv_t[pi * nt + j] += sc.cq[ab];
                    }
                }
            }
        }
    }

    /// Adds the Fourier coefficients of the sampled nonlinear forces to `out` (forward FFT).
    pub(super) fn add_nonlinear_coefficients(&mut self, out: &mut [f64]) {
        let nt = self.nt;
        let scale = 1.0 / nt as f64;
        let stride = self.stride;
        for (l, &d) in self.nl_pos.iter().enumerate() {
            // The FFT overwrites its input; f_t is not needed afterwards.
            let inp = &mut self.f_t[l * nt..(l + 1) * nt];
            self.fft
                .process_with_scratch(inp, &mut self.spec, &mut self.fft_scratch)
                .expect("forward FFT sizes are fixed at construction");
            out[d] += self.spec[0].re * scale;
            for k in 1..=self.h {
                out[(2 * k - 1) * stride + d] += 2.0 * self.spec[k].re * scale;
                out[2 * k * stride + d] -= 2.0 * self.spec[k].im * scale;
            }
        }
    }

    /// Adds into `jac` the AFT blocks Σ_j P_r(t_j) g(t_j) φ_c(t_j) for the sampled element
    /// Jacobians: ∂f/∂q with φ, plus ∂f/∂q̇ with w φ̇ (`with_velocity_derivative`) or with φ
    /// (the Hill λ-term, `!with_velocity_derivative`, where only ∂f/∂q̇ is used).
    pub(super) fn add_aft_blocks(
        &mut self,
        w: f64,
        mut jac: MatMut<'_, f64>,
        hill_velocity_term: bool,
    ) {
        let nt = self.nt;
        let nb = 2 * self.h + 1;
        for (pi, &(a, b)) in self.pairs.iter().enumerate() {
            let (da, db) = (self.nl_pos[a], self.nl_pos[b]);
            let gq = &self.gq_t[pi * nt..(pi + 1) * nt];
            let gv = &self.gv_t[pi * nt..(pi + 1) * nt];
            for c in 0..nb {
                for j in 0..nt {
                    self.tmp[(c, j)] = if hill_velocity_term {
                        gv[j] * self.basis[(c, j)]
                    } else if self.velocity {
                        gq[j] * self.basis[(c, j)] + w * gv[j] * self.basis_dot[(c, j)]
                    } else {
                        gq[j] * self.basis[(c, j)]
                    };
                }
            }
            // block = P tmpᵀ: (2H+1) × N times N × (2H+1).
            faer::linalg::matmul::matmul(
                self.block.as_mut(),
                faer::Accum::Replace,
                self.proj.as_ref(),
                self.tmp.as_ref().transpose(),
                1.0,
                faer::Par::Seq,
            );
            for c in 0..nb {
                for r in 0..nb {
                    jac[(r * self.stride + da, c * self.stride + db)] += self.block[(r, c)];
                }
            }
        }
    }

    /// ∂F/∂ω at fixed coefficients (analytic for the linear part, the velocity-dependent
    /// nonlinear part by central differences in ω).
    pub fn dfdomega_into(&mut self, x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        self.add_dlinear_domega(x, out);
        self.add_dnonlinear_domega(x, out);
    }

    /// Adds ∂(Λ(ω/ν) x)/∂ω of a full state `x` (n DOFs per block) to `out`, at ω =
    /// [`Self::omega`].
    pub(super) fn add_dlinear_domega(&self, x: &[f64], out: &mut [f64]) {
        let nu = self.nu as f64;
        let linear = super::linear::Linear::of(&self.system);
        linear.add_balance(x, self.omega / nu, self.h, Some(1.0 / nu), out);
    }

    /// Adds ∂f̂/∂ω of the unknowns `x` (velocity-dependent elements, by central differences)
    /// to `out`, at ω = [`Self::omega`].
    pub(super) fn add_dnonlinear_domega(&mut self, x: &[f64], out: &mut [f64]) {
        if !self.velocity {
            return;
        }
        let w = self.omega / self.nu as f64;
        let dw = 1.0 / self.nu as f64;
        let nd = self.dim();
        let hstep = crate::system::fd_step(w);
        let mut fp = std::mem::take(&mut self.fd_plus);
        let mut fm = std::mem::take(&mut self.fd_minus);
        fp.iter_mut().chain(fm.iter_mut()).for_each(|v| *v = 0.0);
        self.synthesize(x, w + hstep);
        self.sample_forces(false);
        self.add_nonlinear_coefficients(&mut fp);
        self.synthesize(x, w - hstep);
        self.sample_forces(false);
        self.add_nonlinear_coefficients(&mut fm);
        for i in 0..nd {
            out[i] += (fp[i] - fm[i]) / (2.0 * hstep) * dw;
        }
        self.fd_plus = fp;
        self.fd_minus = fm;
    }

    /// The three Hill matrices of the quadratic eigenproblem (Δ₂ λ² + Δ₁ λ + Δ₀) v = 0 at the
    /// solution `x`: Δ₀ = ∂F/∂x, Δ₁ = 2(I⊗M)D + I⊗C + [∂f/∂q̇], Δ₂ = I⊗M, with D the time
    /// derivative on the coefficients (von Groll & Ewins 2001; Lazarus & Thomas 2010).
    pub fn hill_matrices(&mut self, x: &[f64], p: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let nd = self.dim();
        let mut d0 = Mat::zeros(nd, nd);
        self.jacobian_into(x, p, d0.as_mut());
        let w = self.base_frequency(p);
        let n = self.n;
        let mut d1 = Mat::zeros(nd, nd);
        let mut d2 = Mat::zeros(nd, nd);
        let (m, c) = (self.system.mass(), self.system.damping());
        for blk in 0..(2 * self.h + 1) {
            for i in 0..n {
                for j in 0..n {
                    d2[(blk * n + i, blk * n + j)] = m[(i, j)];
                    d1[(blk * n + i, blk * n + j)] = c[(i, j)];
                }
            }
        }
        for h in 1..=self.h {
            let kw = h as f64 * w;
            let (rc, rs) = ((2 * h - 1) * n, 2 * h * n);
            for i in 0..n {
                for j in 0..n {
                    // (D x): c'_k = k w s_k, s'_k = −k w c_k.
                    d1[(rc + i, rs + j)] += 2.0 * kw * m[(i, j)];
                    d1[(rs + i, rc + j)] -= 2.0 * kw * m[(i, j)];
                }
            }
        }
        if self.velocity {
            // gq/gv are still those sampled by jacobian_into at x.
            self.add_aft_blocks(w, d1.as_mut(), true);
        }
        (d0, d1, d2)
    }
}

impl<S: SecondOrderSystem> Residual for HarmonicBalance<S> {
    fn dim(&self) -> usize {
        self.stride * (2 * self.h + 1)
    }

    fn residual_into(&mut self, x: &[f64], p: f64, out: &mut [f64]) {
        if self.condensation.is_some() {
            return self.condensed_residual(x, p, out);
        }
        self.apply_param(p);
        let w = self.base_frequency(p);
        out.iter_mut().for_each(|v| *v = 0.0);
        self.add_linear(x, w, out);
        self.add_forcing(out, 1.0);
        if !self.nl_dofs.is_empty() {
            self.synthesize(x, w);
            self.sample_forces(false);
            self.add_nonlinear_coefficients(out);
        }
    }

    fn jacobian_into(&mut self, x: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        if self.condensation.is_some() {
            return self.condensed_jacobian(x, p, jac);
        }
        self.apply_param(p);
        let w = self.base_frequency(p);
        self.linear_into(w, jac.rb_mut());
        if !self.nl_dofs.is_empty() {
            self.synthesize(x, w);
            self.sample_forces(true);
            self.add_aft_blocks(w, jac, false);
        }
    }

    fn dfdp_into(&mut self, x: &[f64], p: f64, out: &mut [f64]) {
        if self.condensation.is_some() {
            return self.condensed_dfdp(x, p, out);
        }
        if self.in_omega() {
            self.omega = p;
            self.dfdomega_into(x, out);
        } else {
            let n = self.dim();
            let h = crate::system::fd_step(p);
            let mut fm = std::mem::take(&mut self.fd_minus);
            self.residual_into(x, p + h, out);
            self.residual_into(x, p - h, &mut fm);
            for i in 0..n {
                out[i] = (out[i] - fm[i]) / (2.0 * h);
            }
            self.fd_minus = fm;
            self.apply_param(p);
        }
    }

    /// Condensed: the Jacobian reuses the residual's elimination and its LU is m(2H+1).
    fn prefers_newton(&self) -> bool {
        self.condensation.is_some()
    }

    fn reported_state(&mut self, x: &[f64], p: f64) -> Vec<f64> {
        match self.report.take() {
            None => self.expand(x, p),
            Some(dofs) => {
                let out = self.expand_dofs(x, p, &dofs);
                self.report = Some(dofs);
                out
            }
        }
    }

    fn floquet_multipliers(&mut self, x: &[f64], p: f64) -> Option<Vec<crate::linalg::C64>> {
        if self.hill_by_arnoldi() {
            return super::hill_krylov::floquet_multipliers(self, x, p);
        }
        self.stability_orders.0 += 2 * self.n * (2 * self.h + 1);
        self.stability_orders.1 += 1;
        super::hill::floquet_multipliers(self, x, p)
    }
}

use faer::reborrow::ReborrowMut;
