//! Invariant-manifold NNMs at large amplitude by a nonlinear Galerkin method in amplitude–phase
//! coordinates (Pesheck, Pierre & Shaw 2002, *J. Sound Vib.* 249, 971–993; Legrand, Jiang,
//! Pierre & Shaw 2004 for rotors on journal bearings), in the normal-form parametrisation of
//! [`super::manifold`] so that the two agree where both apply.
//!
//! The manifold is q = Q(ρ, θ), q̇ = V(ρ, θ) with the reduced dynamics ρ̇ = R(ρ),
//! θ̇ = Ω(ρ); invariance of M q̈ + C q̇ + K q + f(q, q̇) = 0 (f the elements' force less its
//! value at the equilibrium) reads
//!
//! V = R ∂Q/∂ρ + Ω ∂Q/∂θ,  M (R ∂V/∂ρ + Ω ∂V/∂θ) + C V + K Q + f(Q, V) = 0,
//!
//! with, at each ρ, the normalisation that the master modal coordinate uᵀB[Q; V] has the
//! first harmonic ρ e^{iθ} (real). Q and V are Fourier series in θ (harmonics 0…H, the force
//! by alternating frequency–time) collocated at the Chebyshev–Lobatto amplitudes
//! ρ_k = ρ_max (1 − cos kπ/N)/2 (ρ₀ = 0, where the manifold is the equilibrium), ∂/∂ρ by
//! Chebyshev differentiation; the unknowns at each amplitude are Q, V, Ω and R. Without
//! damping R = 0 and each amplitude is the periodic orbit of that amplitude (the conservative
//! NNM); with damping R couples them. Newton on the whole system, continued from small
//! ρ_max up (each solution rescaled as the next guess).

use super::manifold::{master, max_abs, ManifoldError, Master};
use crate::linalg::C64;
use crate::system::{Context, ElementScratch, SecondOrderSystem, Status};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Discretisation of a Galerkin manifold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GalerkinOptions {
    /// Highest harmonic H in θ.
    pub harmonics: usize,
    /// Chebyshev intervals N in ρ (N amplitudes besides ρ = 0).
    pub nodes: usize,
    /// Time samples of the force per period (0: 4(H + 1)).
    pub samples: usize,
}

impl Default for GalerkinOptions {
    fn default() -> Self {
        GalerkinOptions {
            harmonics: 9,
            nodes: 12,
            samples: 0,
        }
    }
}

/// A Galerkin invariant manifold.
#[derive(Clone, Debug)]
pub struct GalerkinManifold {
    /// The master mode (1-based).
    pub mode: usize,
    /// Its eigenvalue λ [1/s].
    pub lambda: C64,
    /// The DOF where the master shape is largest (scaled to ½ there).
    pub phase_dof: usize,
    /// Highest harmonic.
    pub harmonics: usize,
    /// The collocation amplitudes ρ₀ = 0 < ρ₁ < … < ρ_N = ρ_max.
    pub rho: Vec<f64>,
    /// θ̇ = Ω at each amplitude [rad/s] (at ρ₀: Im λ).
    pub omega: Vec<f64>,
    /// ρ̇ = R at each amplitude (at ρ₀: 0).
    pub rate: Vec<f64>,
    n: usize,
    /// [Q; V] coefficients at each amplitude, per DOF: [c₀, c₁, s₁, …, c_H, s_H].
    coefficients: Vec<Vec<f64>>,
    left: Vec<C64>,
    /// Barycentric weights of the Chebyshev–Lobatto amplitudes.
    weights: Vec<f64>,
    /// Chebyshev differentiation in ρ.
    diff: Mat<f64>,
    /// `Success`, or `CorrectorFailed` at the largest ρ_max solved (the manifold up to it
    /// kept) when Newton stopped converging before the asked one.
    pub status: Status,
}

/// Why a Galerkin manifold could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GalerkinError {
    /// The linear part is not usable.
    #[error(transparent)]
    Linear(#[from] ManifoldError),
    /// Newton did not converge even for a tiny ρ_max; or it stopped converging on the way.
    #[error("the Galerkin manifold stopped converging at ρ_max = {reached:e} (asked {asked:e})")]
    Stalled {
        /// The largest ρ_max solved.
        reached: f64,
        /// The asked one.
        asked: f64,
    },
}

/// Chebyshev–Lobatto amplitudes on [0, ρ_max], their barycentric weights and the
/// differentiation matrix d/dρ (Trefethen, *Spectral Methods in MATLAB*, 2000, ch. 6).
fn chebyshev(nodes: usize, rho_max: f64) -> (Vec<f64>, Vec<f64>, Mat<f64>) {
    let n = nodes;
    let x: Vec<f64> = (0..=n)
        .map(|k| (std::f64::consts::PI * k as f64 / n as f64).cos())
        .collect();
    let rho: Vec<f64> = x.iter().map(|x| 0.5 * rho_max * (1.0 - x)).collect();
    let c = |k: usize| if k == 0 || k == n { 2.0 } else { 1.0 };
    let sign = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    let mut d = Mat::<f64>::zeros(n + 1, n + 1);
    for i in 0..=n {
        for j in 0..=n {
            if i != j {
                d[(i, j)] = c(i) / c(j) * sign(i + j) / (x[i] - x[j]);
            }
        }
        let row: f64 = (0..=n).filter(|&j| j != i).map(|j| d[(i, j)]).sum();
        d[(i, i)] = -row;
    }
    // dρ = −ρ_max/2 dx.
    let scale = -2.0 / rho_max;
    let d = Mat::from_fn(n + 1, n + 1, |i, j| scale * d[(i, j)]);
    let weights = (0..=n).map(|k| sign(k) / c(k)).collect();
    (rho, weights, d)
}

/// The barycentric interpolation weights at ρ of the amplitudes `nodes` with weights `w`
/// (the node itself when ρ is one).
fn interpolation(nodes: &[f64], w: &[f64], rho: f64) -> Vec<f64> {
    if let Some(k) = nodes.iter().position(|&r| r == rho) {
        let mut e = vec![0.0; nodes.len()];
        e[k] = 1.0;
        return e;
    }
    let t: Vec<f64> = nodes.iter().zip(w).map(|(r, w)| w / (rho - r)).collect();
    let s: f64 = t.iter().sum();
    t.into_iter().map(|v| v / s).collect()
}

/// Value of Fourier basis function `g` (1, cos θ, sin θ, cos 2θ, …) at θ.
fn basis(g: usize, theta: f64) -> f64 {
    if g == 0 {
        1.0
    } else {
        let h = g.div_ceil(2) as f64;
        if g % 2 == 1 {
            (h * theta).cos()
        } else {
            (h * theta).sin()
        }
    }
}

/// The linearisation of `model` at the equilibrium `q0`: M, C + ∂f/∂q̇, K + ∂f/∂q.
fn linearised<S: SecondOrderSystem>(model: &S, q0: &[f64]) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let (mut c, mut k) = (model.damping().clone(), model.stiffness().clone());
    let ctx = Context::of(model, 0.0, 0.0);
    let zero = vec![0.0; q0.len()];
    let mut scratch = ElementScratch::for_elements(model.nonlinear());
    scratch.add_jacobians(model.nonlinear(), &ctx, q0, &zero, |i, j, kq, cq| {
        k[(i, j)] += kq;
        c[(i, j)] += cq;
    });
    (model.mass().clone(), c, k)
}

/// The Galerkin system: residual and Jacobian of the unknowns at the N amplitudes besides 0.
struct System<'m, S: SecondOrderSystem> {
    model: &'m S,
    q0: Vec<f64>,
    f0: Vec<f64>,
    n: usize,
    h: usize,
    samples: usize,
    /// Rows a = u₁ and b = Mᵀu₂ of the master coordinate y = aᵀQ + bᵀV.
    a: Vec<C64>,
    b: Vec<C64>,
    scratch: ElementScratch,
    /// basis(g, θ_s) at the force samples, per basis function g.
    table: Vec<Vec<f64>>,
}

/// The Fourier basis (2H + 1 functions) at `samples` equally spaced angles.
fn basis_table(h: usize, samples: usize) -> Vec<Vec<f64>> {
    (0..2 * h + 1)
        .map(|g| {
            (0..samples)
                .map(|s| basis(g, std::f64::consts::TAU * s as f64 / samples as f64))
                .collect()
        })
        .collect()
}

impl<S: SecondOrderSystem> System<'_, S> {
    fn f(&self) -> usize {
        2 * self.h + 1
    }
    /// Unknowns per amplitude: Q, V (n F each), Ω, R.
    fn per(&self) -> usize {
        2 * self.n * self.f() + 2
    }
    /// The derivative in θ of a coefficient block (one DOF).
    fn d_theta(&self, x: &[f64], out: &mut [f64]) {
        out[0] = 0.0;
        for h in 1..=self.h {
            let hf = h as f64;
            out[2 * h - 1] = hf * x[2 * h];
            out[2 * h] = -hf * x[2 * h - 1];
        }
    }

    /// Residual (and, with `jac`, the Jacobian) at `x` for amplitudes `rho` (ρ₁…ρ_N) and the
    /// differentiation matrix `d` (over ρ₀…ρ_N).
    fn evaluate(
        &mut self,
        x: &[f64],
        rho: &[f64],
        d: &Mat<f64>,
        res: &mut [f64],
        mut jac: Option<&mut Mat<f64>>,
    ) {
        let (n, fl, p) = (self.n, self.f(), self.per());
        let nf = n * fl;
        let nodes = rho.len();
        let (m, c, k) = (
            self.model.mass(),
            self.model.damping(),
            self.model.stiffness(),
        );
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        let mut dq = vec![0.0; fl];
        let mut dv = vec![0.0; fl];
        let mut drq = vec![0.0; nf];
        let mut drv = vec![0.0; nf];
        let mut dtv = vec![0.0; nf];
        let ls = self.samples;
        let table = &self.table;
        let ctx = Context::of(self.model, 0.0, 0.0);
        let elements = self.model.nonlinear();
        let (mut qs, mut vs, mut fs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut force = vec![0.0; nf];
        for j in 0..nodes {
            let base = j * p;
            let xq = &x[base..base + nf];
            let xv = &x[base + nf..base + 2 * nf];
            let (om, r) = (x[base + 2 * nf], x[base + 2 * nf + 1]);
            // ∂/∂ρ of Q and V at ρ_j (ρ₀ = 0 contributes nothing).
            drq.iter_mut().for_each(|v| *v = 0.0);
            drv.iter_mut().for_each(|v| *v = 0.0);
            for kk in 0..nodes {
                let djk = d[(j + 1, kk + 1)];
                let kb = kk * p;
                for i in 0..nf {
                    drq[i] += djk * x[kb + i];
                    drv[i] += djk * x[kb + nf + i];
                }
            }
            // The force by AFT, and its Jacobian blocks.
            force.iter_mut().for_each(|v| *v = 0.0);
            for s in 0..ls {
                for i in 0..n {
                    let (mut qv, mut vv) = (0.0, 0.0);
                    for g in 0..fl {
                        qv += xq[i * fl + g] * table[g][s];
                        vv += xv[i * fl + g] * table[g][s];
                    }
                    qs[i] = self.q0[i] + qv;
                    vs[i] = vv;
                }
                fs.iter_mut().for_each(|v| *v = 0.0);
                self.scratch.add_forces(elements, &ctx, &qs, &vs, &mut fs);
                for i in 0..n {
                    let fi = fs[i] - self.f0[i];
                    for g in 0..fl {
                        let w = if g == 0 { 1.0 } else { 2.0 } / ls as f64;
                        force[i * fl + g] += w * fi * table[g][s];
                    }
                }
                if let Some(jm) = jac.as_deref_mut() {
                    self.scratch
                        .add_jacobians(elements, &ctx, &qs, &vs, |a, b, kq, cq| {
                            for f in 0..fl {
                                let w = if f == 0 { 1.0 } else { 2.0 } / ls as f64 * table[f][s];
                                let row = base + nf + a * fl + f;
                                for g in 0..fl {
                                    let t = w * table[g][s];
                                    jm[(row, base + b * fl + g)] += t * kq;
                                    jm[(row, base + nf + b * fl + g)] += t * cq;
                                }
                            }
                        });
                }
            }
            // E1 = V − R ∂Q/∂ρ − Ω ∂Q/∂θ; E2 = M(R ∂V/∂ρ + Ω ∂V/∂θ) + C V + K Q + f.
            for i in 0..n {
                self.d_theta(&xq[i * fl..(i + 1) * fl], &mut dq);
                for f in 0..fl {
                    res[base + i * fl + f] = xv[i * fl + f] - r * drq[i * fl + f] - om * dq[f];
                }
                if let Some(jm) = jac.as_deref_mut() {
                    for f in 0..fl {
                        let row = base + i * fl + f;
                        jm[(row, base + nf + i * fl + f)] += 1.0;
                        for kk in 0..nodes {
                            jm[(row, kk * p + i * fl + f)] -= r * d[(j + 1, kk + 1)];
                        }
                        jm[(row, base + 2 * nf + 1)] = -drq[i * fl + f];
                        jm[(row, base + 2 * nf)] = -dq[f];
                    }
                    for h in 1..=self.h {
                        let hf = h as f64;
                        jm[(base + i * fl + 2 * h - 1, base + i * fl + 2 * h)] -= om * hf;
                        jm[(base + i * fl + 2 * h, base + i * fl + 2 * h - 1)] += om * hf;
                    }
                }
            }
            // ∂V/∂θ of every DOF, once per amplitude.
            for l in 0..n {
                self.d_theta(&xv[l * fl..(l + 1) * fl], &mut dv);
                dtv[l * fl..(l + 1) * fl].copy_from_slice(&dv);
            }
            for i in 0..n {
                for f in 0..fl {
                    let mut e2 = force[i * fl + f];
                    for l in 0..n {
                        let (mil, cil, kil) = (m[(i, l)], c[(i, l)], k[(i, l)]);
                        if mil == 0.0 && cil == 0.0 && kil == 0.0 {
                            continue;
                        }
                        e2 += mil * (r * drv[l * fl + f] + om * dtv[l * fl + f])
                            + cil * xv[l * fl + f]
                            + kil * xq[l * fl + f];
                    }
                    res[base + nf + i * fl + f] = e2;
                }
                if let Some(jm) = jac.as_deref_mut() {
                    for l in 0..n {
                        let (mil, cil, kil) = (m[(i, l)], c[(i, l)], k[(i, l)]);
                        if mil == 0.0 && cil == 0.0 && kil == 0.0 {
                            continue;
                        }
                        for f in 0..fl {
                            let row = base + nf + i * fl + f;
                            for kk in 0..nodes {
                                jm[(row, kk * p + nf + l * fl + f)] += mil * r * d[(j + 1, kk + 1)];
                            }
                            jm[(row, base + nf + l * fl + f)] += cil;
                            jm[(row, base + l * fl + f)] += kil;
                            jm[(row, base + 2 * nf + 1)] += mil * drv[l * fl + f];
                            jm[(row, base + 2 * nf)] += mil * dtv[l * fl + f];
                        }
                        for h in 1..=self.h {
                            let hf = h as f64;
                            let (rc, rs) =
                                (base + nf + i * fl + 2 * h - 1, base + nf + i * fl + 2 * h);
                            jm[(rc, base + nf + l * fl + 2 * h)] += mil * om * hf;
                            jm[(rs, base + nf + l * fl + 2 * h - 1)] -= mil * om * hf;
                        }
                    }
                }
            }
            // The master coordinate's first harmonic: Σ a_i (c₁ − i s₁)/2 + b_i (…) = ρ_j.
            let mut y = C64::new(0.0, 0.0);
            for i in 0..n {
                let zq = C64::new(xq[i * fl + 1], -xq[i * fl + 2]) * 0.5;
                let zv = C64::new(xv[i * fl + 1], -xv[i * fl + 2]) * 0.5;
                y += self.a[i] * zq + self.b[i] * zv;
            }
            res[base + 2 * nf] = y.re - rho[j];
            res[base + 2 * nf + 1] = y.im;
            if let Some(jm) = jac.as_deref_mut() {
                for i in 0..n {
                    for (off, w) in [(0, self.a[i]), (nf, self.b[i])] {
                        // ∂/∂c₁ = w/2, ∂/∂s₁ = −i w/2.
                        jm[(base + 2 * nf, base + off + i * fl + 1)] = 0.5 * w.re;
                        jm[(base + 2 * nf + 1, base + off + i * fl + 1)] = 0.5 * w.im;
                        jm[(base + 2 * nf, base + off + i * fl + 2)] = 0.5 * w.im;
                        jm[(base + 2 * nf + 1, base + off + i * fl + 2)] = -0.5 * w.re;
                    }
                }
            }
        }
    }
}

/// The Galerkin manifold of linear mode `mode` (1 = lowest frequency) of `model` about its
/// equilibrium `q0` (zero when `None`) up to amplitude `rho_max`.
pub fn galerkin<S: SecondOrderSystem>(
    model: &S,
    mode: usize,
    rho_max: f64,
    q0: Option<&[f64]>,
    opts: &GalerkinOptions,
) -> Result<GalerkinManifold, GalerkinError> {
    let n = model.ndof();
    let q0 = q0.map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
    let (m, c, k) = linearised(model, &q0);
    let Master {
        lambda,
        v,
        u,
        phase_dof,
        ..
    } = master(&m, &c, &k, mode)?;
    let h = opts.harmonics.max(1);
    let samples = if opts.samples == 0 {
        4 * (h + 1)
    } else {
        opts.samples
    };
    let mut f0 = vec![0.0; n];
    let mut scratch = ElementScratch::for_elements(model.nonlinear());
    scratch.add_forces(
        model.nonlinear(),
        &Context::of(model, 0.0, 0.0),
        &q0,
        &vec![0.0; n],
        &mut f0,
    );
    let b: Vec<C64> = (0..n)
        .map(|l| (0..n).map(|i| u[n + i] * m[(i, l)]).sum())
        .collect();
    let mut sys = System {
        model,
        q0,
        f0,
        n,
        h,
        samples,
        a: u[..n].to_vec(),
        b,
        scratch,
        table: basis_table(h, samples),
    };
    let (fl, p) = (sys.f(), sys.per());
    let nf = n * fl;
    let nodes = opts.nodes.max(2);
    let size = nodes * p;
    // The linear manifold as the first guess: Q = 2ρ Re(φ e^{iθ}), V = 2ρ Re(λφ e^{iθ}).
    let linear = |rho: &[f64]| -> Vec<f64> {
        let mut x = vec![0.0; size];
        for (j, &r) in rho.iter().enumerate() {
            for i in 0..n {
                let (zq, zv) = (v[i] * (2.0 * r), v[n + i] * (2.0 * r));
                x[j * p + i * fl + 1] = zq.re;
                x[j * p + i * fl + 2] = -zq.im;
                x[j * p + nf + i * fl + 1] = zv.re;
                x[j * p + nf + i * fl + 2] = -zv.im;
            }
            x[j * p + 2 * nf] = lambda.im;
            x[j * p + 2 * nf + 1] = lambda.re * r;
        }
        x
    };
    let mut res = vec![0.0; size];
    let mut jac = Mat::<f64>::zeros(size, size);
    let mut solve =
        |x: &mut Vec<f64>, rho: &[f64], d: &Mat<f64>, sys: &mut System<'_, S>| -> bool {
            // A step that doubles after a few iterations means the guess was too far: give up
            // early, so that the continuation retries a smaller amplitude step.
            let mut last = f64::INFINITY;
            for iteration in 0..30 {
                sys.evaluate(x, rho, d, &mut res, Some(&mut jac));
                let rhs = Mat::from_fn(size, 1, |i, _| res[i]);
                let dx = jac.partial_piv_lu().solve(&rhs);
                let mut step = 0.0f64;
                for i in 0..size {
                    x[i] -= dx[(i, 0)];
                    step = step.max(dx[(i, 0)].abs());
                }
                if !step.is_finite() || (iteration >= 4 && step > 2.0 * last) {
                    return false;
                }
                last = step;
                let size_x = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if step <= 1e-11 * size_x {
                    sys.evaluate(x, rho, d, &mut res, None);
                    return res.iter().all(|r| r.is_finite());
                }
            }
            false
        };
    // Continuation in ρ_max from a small manifold, rescaling each solution as the next guess.
    let mut reached = 0.0;
    let mut target = rho_max / 32.0;
    let mut x: Vec<f64> = Vec::new();
    let mut growth = 2.0f64;
    let status = loop {
        let (rho, _, d) = chebyshev(nodes, target);
        let inner = &rho[1..];
        let mut guess = if reached == 0.0 {
            linear(inner)
        } else {
            let s = target / reached;
            let mut g = x.clone();
            for j in 0..nodes {
                for i in 0..2 * nf {
                    g[j * p + i] *= s;
                }
                g[j * p + 2 * nf + 1] *= s;
            }
            g
        };
        if solve(&mut guess, inner, &d, &mut sys) {
            x = guess;
            reached = target;
            if reached >= rho_max {
                break Status::Success;
            }
            target = (reached * growth).min(rho_max);
        } else {
            growth = growth.sqrt();
            if reached == 0.0 {
                return Err(GalerkinError::Stalled {
                    reached,
                    asked: rho_max,
                });
            }
            if growth < 1.0 + 1e-3 {
                break Status::CorrectorFailed {
                    at: reached,
                    residual: None,
                };
            }
            target = (reached * growth).min(rho_max);
        }
    };
    let (rho, weights, diff) = chebyshev(nodes, reached);
    let mut coefficients = vec![vec![0.0; 2 * nf]];
    let (mut omega, mut rate) = (vec![lambda.im], vec![0.0]);
    for j in 0..nodes {
        coefficients.push(x[j * p..j * p + 2 * nf].to_vec());
        omega.push(x[j * p + 2 * nf]);
        rate.push(x[j * p + 2 * nf + 1]);
    }
    Ok(GalerkinManifold {
        mode,
        lambda,
        phase_dof,
        harmonics: h,
        rho,
        omega,
        rate,
        n,
        coefficients,
        left: u,
        weights,
        diff,
        status,
    })
}

impl GalerkinManifold {
    /// DOFs of the model.
    pub fn ndof(&self) -> usize {
        self.n
    }
    /// ψ, the displacement part of the left eigenvector.
    pub fn left_displacement(&self) -> &[C64] {
        &self.left[self.n..]
    }
    /// The largest amplitude.
    pub fn rho_max(&self) -> f64 {
        *self.rho.last().expect("nodes")
    }
    fn weights_at(&self, rho: f64) -> Vec<f64> {
        interpolation(&self.rho, &self.weights, rho)
    }
    /// The [Q; V] coefficients at ρ (Chebyshev interpolation).
    pub fn coefficients_at(&self, rho: f64) -> Vec<f64> {
        let w = self.weights_at(rho);
        let mut out = vec![0.0; self.coefficients[0].len()];
        for (wk, ck) in w.iter().zip(&self.coefficients) {
            out.iter_mut().zip(ck).for_each(|(o, c)| *o += wk * c);
        }
        out
    }
    /// Ω, dΩ/dρ, D = −R and dD/dρ at ρ.
    pub fn polar_at(&self, rho: f64) -> (f64, f64, f64, f64) {
        let w = self.weights_at(rho);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        // Derivatives: interpolate the nodal derivatives D·values.
        let deriv = |vals: &[f64]| -> Vec<f64> {
            (0..vals.len())
                .map(|i| (0..vals.len()).map(|j| self.diff[(i, j)] * vals[j]).sum())
                .collect()
        };
        let (dom, drate) = (deriv(&self.omega), deriv(&self.rate));
        (
            dot(&w, &self.omega),
            dot(&w, &dom),
            -dot(&w, &self.rate),
            -dot(&w, &drate),
        )
    }
    /// Largest |q_dof| over the orbit at ρ.
    pub fn amplitude_at(&self, dof: usize, rho: f64) -> f64 {
        let x = self.coefficients_at(rho);
        let fl = 2 * self.harmonics + 1;
        let q = &x[dof * fl..(dof + 1) * fl];
        let mut c = vec![C64::new(q[0], 0.0)];
        for h in 1..=self.harmonics {
            c.push(C64::new(q[2 * h - 1], -q[2 * h]));
        }
        max_abs(&c)
    }
    /// The state [q; q̇] (relative to the equilibrium) at (ρ, θ).
    pub fn state_at(&self, rho: f64, theta: f64, out: &mut [f64]) {
        let x = self.coefficients_at(rho);
        let fl = 2 * self.harmonics + 1;
        for (i, o) in out.iter_mut().enumerate() {
            let c = &x[i * fl..(i + 1) * fl];
            *o = (0..fl).map(|g| c[g] * basis(g, theta)).sum();
        }
    }
}

impl super::reduced_model::ReducedDynamics for GalerkinManifold {
    fn method(&self) -> &'static str {
        "galerkin"
    }
    fn order(&self) -> usize {
        self.harmonics
    }
    fn mode(&self) -> usize {
        self.mode
    }
    fn lambda(&self) -> C64 {
        self.lambda
    }
    fn phase_dof(&self) -> usize {
        self.phase_dof
    }
    fn ndof(&self) -> usize {
        self.n
    }
    fn left_displacement(&self) -> &[C64] {
        GalerkinManifold::left_displacement(self)
    }
    fn normal_form(&self) -> Vec<C64> {
        Vec::new()
    }
    fn polar(&self, rho: f64) -> (f64, f64, f64, f64) {
        self.polar_at(rho)
    }
    fn amplitude(&self, dof: usize, rho: f64) -> f64 {
        self.amplitude_at(dof, rho)
    }
    fn state_into(&self, rho: f64, out: &mut [f64]) {
        self.state_at(rho, 0.0, out)
    }
    fn status(&self) -> Status {
        self.status.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic Jacobian of the Galerkin system equals central differences of its
    /// residual (a damped, velocity-dependent model: a cubic spring and a film-like
    /// quadratic damper), to the differences' own error.
    #[test]
    fn jacobian_is_the_residual_derivative() {
        use crate::models::nonlinear::{Attachment, PolynomialSpring};
        use crate::models::MechanicalModel;
        let mat = |r: [[f64; 2]; 2]| Mat::from_fn(2, 2, |i, j| r[i][j]);
        let model = MechanicalModel::new(
            mat([[1.0, 0.0], [0.0, 1.5]]),
            mat([[0.05, 0.3], [-0.3, 0.04]]),
            mat([[2.0, -1.0], [-1.2, 2.0]]),
            vec![
                Box::new(PolynomialSpring::cubic(Attachment::Grounded(0), 0.5))
                    as Box<dyn crate::system::LocalNonlinearity>,
                Box::new(PolynomialSpring::new(
                    Attachment::Between(0, 1),
                    vec![0.0, 0.2],
                )),
            ],
            vec![0.0, 0.0],
        );
        let (m, c, k) = linearised(&model, &[0.0, 0.0]);
        let ms = master(&m, &c, &k, 1).unwrap();
        let n = 2;
        let b: Vec<C64> = (0..n)
            .map(|l| (0..n).map(|i| ms.u[n + i] * m[(i, l)]).sum())
            .collect();
        let mut sys = System {
            model: &model,
            q0: vec![0.0; n],
            f0: vec![0.0; n],
            n,
            h: 3,
            samples: 32,
            a: ms.u[..n].to_vec(),
            b,
            scratch: ElementScratch::for_elements(model.nonlinear()),
            table: basis_table(3, 32),
        };
        let nodes = 4;
        let (rho, _, d) = chebyshev(nodes, 0.5);
        let size = nodes * sys.per();
        let x: Vec<f64> = (0..size)
            .map(|i| 0.3 * ((i as f64) * 0.7).sin() + 0.1)
            .collect();
        let mut jac = Mat::<f64>::zeros(size, size);
        let mut r0 = vec![0.0; size];
        sys.evaluate(&x, &rho[1..], &d, &mut r0, Some(&mut jac));
        let (mut rp, mut rm) = (vec![0.0; size], vec![0.0; size]);
        let mut worst = 0.0f64;
        for j in 0..size {
            let h = 1e-6;
            let mut xp = x.clone();
            xp[j] += h;
            sys.evaluate(&xp, &rho[1..], &d, &mut rp, None);
            xp[j] -= 2.0 * h;
            sys.evaluate(&xp, &rho[1..], &d, &mut rm, None);
            for i in 0..size {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                worst = worst.max((fd - jac[(i, j)]).abs());
            }
        }
        assert!(worst < 1e-7, "Jacobian off by {worst}");
    }
}
