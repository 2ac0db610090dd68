//! Invariant-manifold NNMs by asymptotic expansion (the parametrisation method of Cabré,
//! Fontich & de la Llave 2003, as Haro et al. 2016 and Jain & Haller 2022 apply it to
//! mechanical models; Shaw & Pierre 1993, *J. Sound Vib.* 164, 85–124, is its graph style).
//!
//! In first-order form x = [q; q̇], B ẋ = A x + F(x) with B = diag(I, M), A = [[0, I], [−K, −C]]
//! and F = [0; −f(q)] (C = C(Ω), K = K(Ω) at the model's speed: damping, gyroscopic and
//! circulatory terms as they come), the two-dimensional manifold tangent to the master pair
//! (λ, λ̄) at the equilibrium x = 0 is x = W(p, p̄) = Σ w_ab p^a p̄^b, on which the motion is
//! the reduced one ṗ = R(p, p̄) = λ p + Σ r_ab p^a p̄^b. Invariance, B DW·R = A W + F(W),
//! gives at each monomial of order k = a + b ≥ 2 the linear equation
//!
//! (A − μB) w_ab − B v r_ab − B v̄ r̄_ba = B m_ab − F_ab,  μ = aλ + bλ̄,
//!
//! where v is the master eigenvector, m_ab the terms of DW·R from lower orders and F_ab the
//! order-k coefficient of F(W) (from W up to order k − 1: the elements' linear parts are in K).
//! Each of r_ab, r̄_ba that is kept comes with the normalisation uᵀBw_ab = 0 (u the left
//! eigenvector), a bordered system regular even at exact resonance:
//!
//! * [`Style::NormalForm`] keeps r only where aλ + bλ̄ is near λ (a = b + 1): the reduced
//!   dynamics is ṗ = Σ βₖ p^{k+1} p̄^k (β₀ = λ), so with p = ρ e^{iθ} the amplitude and phase
//!   separate, ρ̇ = ρ Σ Re βₖ ρ^{2k} and θ̇ = ω(ρ) = Σ Im βₖ ρ^{2k}: the backbone and the
//!   amplitude-dependent decay rate of the one-DOF reduced-order model;
//! * [`Style::Graph`] keeps every r_ab: W has no master component beyond the linear one, so
//!   the slave coordinates are Shaw & Pierre's graph over the master modal displacement and
//!   velocity.
//!
//! A slave eigenvalue λ_s equal to some μ is an internal resonance: the equation is singular
//! and the manifold is not a graph over this mode alone ([`ManifoldError::InternalResonance`]
//! names the pair and the order). The elements must be polynomials of displacement
//! ([`LocalNonlinearity::polynomial`](crate::system::LocalNonlinearity::polynomial)).

use crate::linalg::C64;
use crate::system::SecondOrderSystem;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Highest order of the expansion (its coefficients grow like the inverse of the smallest
/// |μ − λ_s|; beyond this the monomials' count and their rounding are not worth it).
pub const MAX_ORDER: usize = 25;

/// Relative distance |μ − λ_s| / |λ_s| below which a slave eigenvalue is resonant.
pub const RESONANCE_TOLERANCE: f64 = 1e-6;

/// How the manifold is parametrised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// Complex normal form: the reduced dynamics keeps only the terms p^{k+1} p̄^k.
    NormalForm,
    /// Graph over the master modal coordinates (Shaw & Pierre 1993).
    Graph,
}

/// Why a manifold cannot be expanded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ManifoldError {
    /// The mode asked for does not exist (or is overdamped).
    #[error("expected a mode between 1 and {count}, found {mode}")]
    NoMode {
        /// Mode asked for (1-based).
        mode: usize,
        /// Oscillating modes the model has.
        count: usize,
    },
    /// An element whose force is not a polynomial of displacement.
    #[error(
        "element {0} is not a polynomial spring; the asymptotic manifold expands polynomial \
         forces of displacement only"
    )]
    NotPolynomial(usize),
    /// Order out of range.
    #[error("expected an order between 2 and {MAX_ORDER}, found {0}")]
    Order(usize),
    /// The linear modes could not be computed.
    #[error("the linear modes of the model could not be computed")]
    Modes,
    /// μ = aλ + bλ̄ meets a slave eigenvalue.
    #[error(
        "internal resonance at order {order}: {a}λ + {b}λ̄ = {combination:.6} rad/s of mode \
         {mode} meets mode {slave_mode} at {slave:.6} rad/s; the manifold is not a graph over \
         mode {mode} alone"
    )]
    InternalResonance {
        /// Order a + b of the resonant monomial.
        order: usize,
        /// Power of p.
        a: usize,
        /// Power of p̄.
        b: usize,
        /// The master mode (1-based).
        mode: usize,
        /// Im(aλ + bλ̄) [rad/s].
        combination: f64,
        /// The resonant slave mode (1-based, in the order of the modes).
        slave_mode: usize,
        /// Its frequency Im λ_s [rad/s].
        slave: f64,
    },
}

/// Index of the monomial p^a p̄^b among those of order ≤ N: orders in turn, b ascending.
#[inline]
pub fn monomial(a: usize, b: usize) -> usize {
    let k = a + b;
    k * (k + 1) / 2 + b
}

/// Number of monomials of order ≤ `order`.
#[inline]
fn monomials(order: usize) -> usize {
    (order + 1) * (order + 2) / 2
}

/// The truncated product z = x·y of two polynomials in (p, p̄), both of order ≤ `order`.
fn multiply(x: &[C64], y: &[C64], order: usize, z: &mut [C64]) {
    z.iter_mut().for_each(|v| *v = C64::new(0.0, 0.0));
    for k1 in 1..=order {
        for b1 in 0..=k1 {
            let xv = x[monomial(k1 - b1, b1)];
            if xv == C64::new(0.0, 0.0) {
                continue;
            }
            for k2 in 1..=order - k1 {
                for b2 in 0..=k2 {
                    z[monomial(k1 - b1 + k2 - b2, b1 + b2)] += xv * y[monomial(k2 - b2, b2)];
                }
            }
        }
    }
}

/// An asymptotic invariant manifold of a master mode pair and its reduced dynamics.
#[derive(Clone, Debug)]
pub struct Expansion {
    /// Highest order N of W and R.
    pub order: usize,
    /// The parametrisation.
    pub style: Style,
    /// The master mode (1-based).
    pub mode: usize,
    /// Its eigenvalue λ [1/s].
    pub lambda: C64,
    /// The DOF where the master shape is largest; the shape is scaled to ½ there, so that the
    /// DOF moves as ρ cos θ to first order.
    pub phase_dof: usize,
    n: usize,
    /// w_ab ([q; q̇], 2n entries) at [`monomial`]`(a, b)`.
    w: Vec<Vec<C64>>,
    /// r_ab at [`monomial`]`(a, b)`.
    r: Vec<C64>,
    /// The left eigenvector u ([u₁; ψ], uᵀBv = 1).
    left: Vec<C64>,
}

impl Expansion {
    /// DOFs of the model.
    pub fn ndof(&self) -> usize {
        self.n
    }

    /// ψ, the displacement part of the left eigenvector (uᵀBv = 1): a load f(t) enters ṗ as
    /// ψᵀf.
    pub fn left_displacement(&self) -> &[C64] {
        &self.left[self.n..]
    }

    /// w_ab: the coefficient of p^a p̄^b in W ([q; q̇], 2n entries).
    pub fn coefficient(&self, a: usize, b: usize) -> &[C64] {
        &self.w[monomial(a, b)]
    }

    /// r_ab: the coefficient of p^a p̄^b in ṗ.
    pub fn reduced(&self, a: usize, b: usize) -> C64 {
        self.r[monomial(a, b)]
    }

    /// The normal form's βₖ = r_{k+1,k}, k = 0, 1, … (β₀ = λ).
    pub fn normal_form(&self) -> Vec<C64> {
        (0..=(self.order - 1) / 2)
            .map(|k| self.r[monomial(k + 1, k)])
            .collect()
    }

    /// The state x = W(p, p̄) = [q; q̇] at `p` into `out` (2n entries).
    pub fn state_into(&self, p: C64, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let pb = p.conj();
        for k in 1..=self.order {
            for b in 0..=k {
                let a = k - b;
                let m = p.powu(a as u32) * pb.powu(b as u32);
                for (o, w) in out.iter_mut().zip(&self.w[monomial(a, b)]) {
                    *o += (w * m).re;
                }
            }
        }
    }

    /// ṗ = R(p, p̄).
    pub fn rate(&self, p: C64) -> C64 {
        let pb = p.conj();
        let mut z = C64::new(0.0, 0.0);
        for k in 1..=self.order {
            for b in 0..=k {
                let r = self.r[monomial(k - b, b)];
                if r != C64::new(0.0, 0.0) {
                    z += r * p.powu((k - b) as u32) * pb.powu(b as u32);
                }
            }
        }
        z
    }

    /// The reduced model's frequency θ̇ = ω(ρ) [rad/s] and decay rate −ρ̇/ρ [1/s] at amplitude
    /// ρ (normal form only: `None` for a graph).
    pub fn backbone(&self, rho: f64) -> Option<(f64, f64)> {
        if self.style != Style::NormalForm {
            return None;
        }
        if rho == 0.0 {
            return Some((self.lambda.im, -self.lambda.re));
        }
        let (w, _, d, _) = super::reduced_model::ReducedDynamics::polar(self, rho);
        Some((w, d / rho))
    }

    /// The Fourier coefficients c_h (h = 0..=N) of DOF `dof`'s displacement over the orbit
    /// p = ρ e^{iθ} of the normal form: q_dof(θ) = Re Σ c_h e^{ihθ}.
    fn harmonics(&self, dof: usize, rho: f64) -> Vec<C64> {
        let mut c = vec![C64::new(0.0, 0.0); self.order + 1];
        for k in 1..=self.order {
            let scale = rho.powi(k as i32);
            for b in 0..=k {
                let a = k - b;
                let w = self.w[monomial(a, b)][dof] * scale;
                // w_ab e^{ihθ} (h = a − b) and its conjugate partner w_ba e^{−ihθ} add to
                // 2 Re w_ab e^{ihθ}.
                if a > b {
                    c[a - b] += w * 2.0;
                } else if a == b {
                    c[0] += w;
                }
            }
        }
        c
    }

    /// The largest |q_dof| over the orbit at amplitude ρ (normal form).
    pub fn amplitude(&self, dof: usize, rho: f64) -> f64 {
        max_abs(&self.harmonics(dof, rho))
    }
}

/// max over θ of |Re Σ_h c_h e^{ihθ}|, by sampling 16 points per harmonic and Newton on the
/// derivative from the largest sample.
pub(super) fn max_abs(c: &[C64]) -> f64 {
    let value = |t: f64, d: u32| -> f64 {
        c.iter()
            .enumerate()
            .map(|(h, z)| {
                let hf = h as f64;
                let e = C64::new(0.0, hf * t).exp() * C64::new(0.0, hf).powu(d);
                (z * e).re
            })
            .sum()
    };
    let samples = 16 * c.len().max(1);
    let (mut best, mut at) = (-1.0f64, 0.0);
    for l in 0..samples {
        let t = std::f64::consts::TAU * l as f64 / samples as f64;
        let v = value(t, 0).abs();
        if v > best {
            best = v;
            at = t;
        }
    }
    for _ in 0..4 {
        let (d1, d2) = (value(at, 1), value(at, 2));
        if d2 == 0.0 {
            break;
        }
        at -= d1 / d2;
    }
    best.max(value(at, 0).abs())
}

/// The master eigenvector v = [φ; λφ] (φ scaled to ½ at its largest DOF j), the left one
/// u = [(Cᵀ + λMᵀ)ψ; ψ] with ψᵀ(K + λC + λ²M) = 0 scaled to uᵀBv = 1, and j.
fn master_pair(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    lambda: C64,
    shape: &[C64],
) -> Option<(Vec<C64>, Vec<C64>, usize)> {
    let n = m.nrows();
    let j = (0..n).max_by(|&a, &b| shape[a].norm().total_cmp(&shape[b].norm()))?;
    let s = C64::new(0.5, 0.0) / shape[j];
    let phi: Vec<C64> = shape.iter().map(|z| z * s).collect();
    let t = |a: &Mat<f64>| a.transpose().to_owned();
    let psi =
        crate::modal::modal::pencil_null_vector(&t(m), &t(c), (&t(k), None), lambda, 0, |_| {})?;
    let mut u = vec![C64::new(0.0, 0.0); 2 * n];
    for i in 0..n {
        u[n + i] = psi[i];
        for l in 0..n {
            u[i] += (c[(l, i)] + lambda * m[(l, i)]) * psi[l];
        }
    }
    let mut v = vec![C64::new(0.0, 0.0); 2 * n];
    for i in 0..n {
        v[i] = phi[i];
        v[n + i] = lambda * phi[i];
    }
    let mut ubv = C64::new(0.0, 0.0);
    for i in 0..n {
        ubv += u[i] * v[i];
        for l in 0..n {
            ubv += u[n + i] * m[(i, l)] * v[n + l];
        }
    }
    if !(ubv.norm() > 0.0 && ubv.norm().is_finite()) {
        return None;
    }
    u.iter_mut().for_each(|z| *z /= ubv);
    Some((v, u, j))
}

/// The master mode of the linearised model M, C, K: its eigenvalue, right and left
/// eigenvectors ([`master_pair`]), phase DOF, and every oscillating mode (Im λ > 0, by
/// frequency).
pub(super) struct Master {
    pub lambda: C64,
    pub v: Vec<C64>,
    pub u: Vec<C64>,
    pub phase_dof: usize,
    pub modes: Vec<(C64, Vec<C64>)>,
}

/// Linear mode `mode` (1-based, by frequency) of M, C, K.
pub(super) fn master(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    mode: usize,
) -> Result<Master, ManifoldError> {
    let n = m.nrows();
    let mut modes =
        crate::modal::modal::dense_eigenpairs(m, c, k, n).map_err(|_| ManifoldError::Modes)?;
    modes.sort_by(|a, b| a.0.im.total_cmp(&b.0.im));
    if mode == 0 || mode > modes.len() {
        return Err(ManifoldError::NoMode {
            mode,
            count: modes.len(),
        });
    }
    let (lambda, shape) = modes[mode - 1].clone();
    let (v, u, phase_dof) = master_pair(m, c, k, lambda, &shape).ok_or(ManifoldError::Modes)?;
    Ok(Master {
        lambda,
        v,
        u,
        phase_dof,
        modes,
    })
}

/// y = B x with B = diag(I, M).
fn apply_b(m: &Mat<f64>, x: &[C64], y: &mut [C64]) {
    let n = m.nrows();
    y[..n].copy_from_slice(&x[..n]);
    for i in 0..n {
        y[n + i] = (0..n).map(|l| x[n + l] * m[(i, l)]).sum();
    }
}

/// Expands the invariant manifold of linear mode `mode` (1 = lowest frequency; the model's
/// elements linearised into K) to `order` in `style`.
pub fn expand<S: SecondOrderSystem>(
    model: &S,
    mode: usize,
    order: usize,
    style: Style,
) -> Result<Expansion, ManifoldError> {
    if !(2..=MAX_ORDER).contains(&order) {
        return Err(ManifoldError::Order(order));
    }
    let n = model.ndof();
    let m = model.mass().clone();
    let c = model.damping().clone();
    let mut k = model.stiffness().clone();
    // The elements' polynomials; their linear coefficients join K.
    let mut springs: Vec<(&[usize], &[f64])> = Vec::new();
    for (e, el) in model.nonlinear().iter().enumerate() {
        let coeffs = el.polynomial().ok_or(ManifoldError::NotPolynomial(e))?;
        let d = el.dofs();
        if let Some(&c1) = coeffs.first() {
            k[(d[0], d[0])] += c1;
            if d.len() == 2 {
                k[(d[1], d[1])] += c1;
                k[(d[0], d[1])] -= c1;
                k[(d[1], d[0])] -= c1;
            }
        }
        springs.push((d, coeffs));
    }
    let Master {
        lambda,
        v,
        u,
        phase_dof,
        modes,
    } = master(&m, &c, &k, mode)?;
    let vb: Vec<C64> = v.iter().map(|z| z.conj()).collect();
    let ub: Vec<C64> = u.iter().map(|z| z.conj()).collect();
    let (mut bv, mut bvb) = (
        vec![C64::new(0.0, 0.0); 2 * n],
        vec![C64::new(0.0, 0.0); 2 * n],
    );
    apply_b(&m, &v, &mut bv);
    apply_b(&m, &vb, &mut bvb);
    // Left rows uᵀB: u₁ᵀ, u₂ᵀM.
    let left = |u: &[C64]| -> Vec<C64> {
        let mut row = u.to_vec();
        for l in 0..n {
            row[n + l] = (0..n).map(|i| u[n + i] * m[(i, l)]).sum();
        }
        row
    };
    let (ubm, ubbm) = (left(&u), left(&ub));
    // Slave eigenvalues for the resonance test: every mode but the master pair.
    let slaves: Vec<(usize, C64)> = modes
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != mode - 1)
        .flat_map(|(i, (l, _))| [(i + 1, *l), (i + 1, l.conj())])
        .collect();

    let count = monomials(order);
    let zero = C64::new(0.0, 0.0);
    let mut w = vec![vec![zero; 2 * n]; count];
    let mut r = vec![zero; count];
    w[monomial(1, 0)] = v.clone();
    w[monomial(0, 1)] = vb.clone();
    r[monomial(1, 0)] = lambda;

    let mut delta = vec![zero; count];
    let (mut power, mut next, mut force) =
        (vec![zero; count], vec![zero; count], vec![zero; count]);
    let mut fq = vec![vec![zero; n]; order + 1];
    let mut mixed = vec![zero; 2 * n];
    let mut rhs = vec![zero; 2 * n];
    for ord in 2..=order {
        // F's order-ord coefficients from W up to ord − 1: each spring's Σ_{m ≥ 2} c_m δ^m.
        fq.iter_mut()
            .for_each(|f| f.iter_mut().for_each(|z| *z = zero));
        for (d, coeffs) in &springs {
            for (i, z) in delta.iter_mut().enumerate() {
                let wi = &w[i];
                *z = if d.len() == 2 {
                    wi[d[0]] - wi[d[1]]
                } else {
                    wi[d[0]]
                };
            }
            power.copy_from_slice(&delta);
            force.iter_mut().for_each(|z| *z = zero);
            for cm in coeffs.iter().skip(1) {
                multiply(&power, &delta, ord, &mut next);
                std::mem::swap(&mut power, &mut next);
                for (f, p) in force.iter_mut().zip(&power) {
                    *f += p * *cm;
                }
            }
            for b in 0..=ord {
                let s = force[monomial(ord - b, b)];
                fq[b][d[0]] += s;
                if d.len() == 2 {
                    fq[b][d[1]] -= s;
                }
            }
        }
        for b in 0..=ord {
            let a = ord - b;
            let mu = lambda * a as f64 + lambda.conj() * b as f64;
            let m_border = style == Style::Graph || a == b + 1;
            let mb_border = style == Style::Graph || b == a + 1;
            for &(s, ls) in &slaves {
                if (mu - ls).norm() <= RESONANCE_TOLERANCE * ls.norm().max(mu.norm()) {
                    return Err(ManifoldError::InternalResonance {
                        order: ord,
                        a,
                        b,
                        mode,
                        combination: mu.im,
                        slave_mode: s,
                        slave: ls.im,
                    });
                }
            }
            // m_ab: lower-order terms of DW·R = ∂W/∂p R + ∂W/∂p̄ R̄ (both factors of order ≥ 2).
            mixed.iter_mut().for_each(|z| *z = zero);
            for k1 in 2..ord {
                let k2 = ord - k1 + 1;
                for b1 in 0..=k1 {
                    let a1 = k1 - b1;
                    let wv = &w[monomial(a1, b1)];
                    for d2 in 0..=k2 {
                        let c2 = k2 - d2;
                        // a1 w p^{a1−1} p̄^{b1} · r_{c2 d2} p^{c2} p̄^{d2}
                        if a1 >= 1 && a1 - 1 + c2 == a && b1 + d2 == b {
                            let s = r[monomial(c2, d2)] * a1 as f64;
                            if s != zero {
                                mixed.iter_mut().zip(wv).for_each(|(z, x)| *z += x * s);
                            }
                        }
                        // b1 w p^{a1} p̄^{b1−1} · conj(r_{c2 d2}) p̄^{c2} p^{d2}
                        if b1 >= 1 && a1 + d2 == a && b1 - 1 + c2 == b {
                            let s = r[monomial(c2, d2)].conj() * b1 as f64;
                            if s != zero {
                                mixed.iter_mut().zip(wv).for_each(|(z, x)| *z += x * s);
                            }
                        }
                    }
                }
            }
            apply_b(&m, &mixed, &mut rhs);
            for i in 0..n {
                rhs[n + i] += fq[b][i];
            }
            // [A − μB, −Bv, −Bv̄; uᵀB; ūᵀB] [w; r_ab; r̄_ba] = [B m − F; 0; 0].
            let borders: Vec<(&[C64], &[C64])> = [(m_border, &bv, &ubm), (mb_border, &bvb, &ubbm)]
                .into_iter()
                .filter(|t| t.0)
                .map(|t| (t.1.as_slice(), t.2.as_slice()))
                .collect();
            let size = 2 * n + borders.len();
            let sys = Mat::<C64>::from_fn(size, size, |i, j| {
                if i < 2 * n && j < 2 * n {
                    let (bi, bj) = (i >= n, j >= n);
                    let a_ij = match (bi, bj) {
                        (false, false) => 0.0,
                        (false, true) => (j - n == i) as u8 as f64,
                        (true, false) => -k[(i - n, j)],
                        (true, true) => -c[(i - n, j - n)],
                    };
                    let b_ij = match (bi, bj) {
                        (false, false) => (i == j) as u8 as f64,
                        (true, true) => m[(i - n, j - n)],
                        _ => 0.0,
                    };
                    C64::new(a_ij, 0.0) - mu * b_ij
                } else if j >= 2 * n && i < 2 * n {
                    -borders[j - 2 * n].0[i]
                } else if i >= 2 * n && j < 2 * n {
                    borders[i - 2 * n].1[j]
                } else {
                    zero
                }
            });
            let rhs_mat =
                Mat::<C64>::from_fn(size, 1, |i, _| if i < 2 * n { rhs[i] } else { zero });
            let sol = sys.partial_piv_lu().solve(&rhs_mat);
            let at = monomial(a, b);
            for i in 0..2 * n {
                w[at][i] = sol[(i, 0)];
            }
            if m_border {
                r[at] = sol[(2 * n, 0)];
            }
        }
    }
    Ok(Expansion {
        order,
        style,
        mode,
        lambda,
        phase_dof,
        n,
        w,
        r,
        left: u,
    })
}
