//! Hill stability of condensed harmonic-balance solutions without the dense Hill matrices:
//! the Hill eigenvalues nearest a real shift σ by shift-invert Arnoldi.
//!
//! On the companion state (u, v = λu) of (Δ₂ λ² + Δ₁ λ + Δ₀) u = 0 (see [`super::hill`]),
//! (A − σI)⁻¹ (a, b) = (u, a + σu) with Q(σ) u = −Δ₂ b − (Δ₁ + σΔ₂) a and
//! Q(σ) = Δ₀ + σΔ₁ + σ²Δ₂. The linear part of Q(σ) is, harmonic by harmonic, the dynamic
//! stiffness Z(σ + ikw), so the linear DOFs are eliminated as in the condensed balance
//! ([`super::condensed`]) and each solve is one m(2H+1) LU solve plus a Z_bb solve per
//! harmonic. The state is scaled to (u, v / w) so both parts weigh alike.
//!
//! Kept are the converged Ritz values of the fundamental strip |Im λ| ≤ w/2: all of them
//! within |λ − σ| ≤ 0.6w, which holds every crossing of the imaginary axis (folds at 0,
//! period doublings at ±iw/2, Neimark–Sacker points in between), and those right of σ
//! within |λ − σ| ≤ w (unstable exponents with |μ| up to e^{5.4} ≈ 200 at the strip's edge).
//! The copies λ ± ikw outside the strip are never waited for. Exponents of modes far above
//! the highest harmonic (ω_j > (H + ½)w), which the truncated Hill problem does not resolve
//! anyway, fall outside. Arnoldi grows until those have converged and one value beyond
//! 0.6w has too, and the next point starts at the dimension this one needed (Saad 2011,
//! *Numerical Methods for Large Eigenvalue Problems*, §6.2 and §7.1).
//!
//! A full balance too large for the dense Hill eigenproblem ([`DENSE_HILL_MAX`]) takes the
//! same iteration on Hill's dense matrices ([`floquet_exponents_full`]): Q(σ) factorised once
//! (an LU of the balance's size, n(2H+1)), each application one solve and products with Δ₁
//! and Δ₂, instead of the QR of the 2n(2H+1) companion matrix (~10 (2n(2H+1))³ flops).

use super::balance::HarmonicBalance;
use super::condensed::{add_complex_at, complex_at, Condensation, Level, Split};
use super::linear::Linear;
use crate::linalg::arnoldi::{Krylov, Operator, RitzTest};
use crate::linalg::{all_finite, Columns, Lu, C64};
use crate::system::SecondOrderSystem;
use faer::Mat;

/// The shift as a fraction of the base frequency w (slightly left of the axis: Q(0) is the
/// HB Jacobian, singular at a fold).
const SHIFT: f64 = -0.02;
/// Krylov dimension to start with (at the first point), growth per extension, and the
/// smallest start.
const START: usize = 32;
const STEP: usize = 4;
const FLOOR: usize = 16;
/// Largest Krylov dimension tried.
const MAX_KRYLOV: usize = 600;
/// Ritz residual tolerance relative to |θ|.
const TOL: f64 = 1e-9;
/// Radius around σ, in units of w, inside which every exponent of the strip is found: it
/// holds every crossing of the imaginary axis with room (a period doubling's ±iw/2 at
/// 0.5w), and |μ| ≥ e^{−2π·0.33} ≈ 0.12 at the strip's edge.
const NEED: f64 = 0.6;
/// Radius of the disc in units of w within which the unstable exponents (right of σ) are
/// found too, and converged values beyond NEED are kept.
const RADIUS: f64 = 1.0;
/// Residual tolerance of the value that proves nothing nearer σ is still to emerge.
const PROOF: f64 = 1e-7;

/// Largest companion order 2n(2H+1) whose eigenvalues a full balance takes densely (QR);
/// above it, shift-invert Arnoldi. Measured on cubic chains (H = 5, 2026-12-25): at order 110
/// the dense QR takes 1.6 ms and Arnoldi 0.28 ms, at 440 330 ms and 4.9 ms, at 1100 5.0 s
/// and 58 ms, every strip exponent found by both. Arnoldi is quicker even on the Duffing
/// oscillator (order 30: 38 µs against 55 µs), but below this order the dense QR costs little
/// and returns every exponent of the strip however far from σ (Arnoldi only those within w).
pub const DENSE_HILL_MAX: usize = 100;

/// Floquet multipliers μ = exp(λT) by shift-invert Arnoldi, T = 2π/w: on the condensed
/// balance when there is one, else on the full balance's dense Hill matrices.
pub fn floquet_multipliers<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let ev = if hb.condensation.is_some() {
        floquet_exponents(hb, x, p)?
    } else {
        floquet_exponents_full(hb, x, p)?
    };
    Some(super::hill::multipliers(ev, hb.base_frequency(p)))
}

/// Floquet exponents λ [1/s] of the condensed HB solution `x` at `p` in the strip
/// |Im λ| ≤ w/2 and the disc |λ − σ| ≤ w, by decreasing real part; `None` when the
/// elimination is singular or Arnoldi does not converge.
pub fn floquet_exponents<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let (j0, j1) = hb.element_hill_blocks(x, p);
    let mut cond = hb.condensation.take()?;
    let mut krylov_size = hb.hill_krylov;
    let mut used = 0;
    let out = exponents(
        hb,
        &mut cond,
        p,
        j0,
        j1.as_ref(),
        &mut krylov_size,
        &mut used,
    );
    hb.condensation = Some(cond);
    record(hb, krylov_size, out.is_some().then_some(used));
    out
}

/// Floquet exponents λ [1/s] of the full HB solution `x` at `p` in the strip |Im λ| ≤ w/2
/// and the disc |λ − σ| ≤ w, by decreasing real part, from Hill's matrices Δ₀, Δ₁, Δ₂
/// ([`HarmonicBalance::hill_matrices`]); `None` for non-finite matrices, a singular Q(σ) or
/// no convergence.
pub fn floquet_exponents_full<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let (d0, d1, d2) = hb.hill_matrices(x, p);
    let nd = d0.nrows();
    let w = hb.base_frequency(p);
    let sigma = SHIFT * w;
    let q = Mat::from_fn(nd, nd, |i, j| {
        d0[(i, j)] + sigma * d1[(i, j)] + sigma * sigma * d2[(i, j)]
    });
    if ![&q, &d1, &d2].iter().all(|m| all_finite(m.as_ref())) {
        return None;
    }
    let mut lu = Lu::new(nd);
    lu.factor(q.as_ref());
    if lu.pivot_ratio() == 0.0 {
        return None;
    }
    let mut op = DenseHill {
        d1,
        d2,
        lu,
        w,
        sigma,
        tmp: vec![0.0; nd],
    };
    let (mut size, mut used) = (hb.hill_krylov, 0);
    let out = arnoldi(&mut op, 2 * nd, sigma, w, &mut size, &mut used);
    record(hb, size, out.is_some().then_some(used));
    out
}

/// Keeps the Krylov dimension the next point starts at and counts a settled solve's
/// dimension in the balance's stability cost.
fn record<S: SecondOrderSystem>(hb: &mut HarmonicBalance<S>, size: usize, used: Option<usize>) {
    hb.hill_krylov = size;
    if let Some(used) = used {
        hb.stability_orders.0 += used;
        hb.stability_orders.1 += 1;
    }
}

/// (A − σI)⁻¹ of Hill's companion form on the scaled state (u, v / w), from the dense Δ₁, Δ₂
/// and the LU of Q(σ).
struct DenseHill {
    d1: Mat<f64>,
    d2: Mat<f64>,
    lu: Lu,
    w: f64,
    sigma: f64,
    tmp: Vec<f64>,
}

impl Operator for DenseHill {
    fn apply(&mut self, x: &[f64], y: &mut [f64]) {
        let nd = self.tmp.len();
        let (a, b) = x.split_at(nd);
        let (u, v) = y.split_at_mut(nd);
        // u = Q(σ)⁻¹ (−Δ₂ (w b + σ a) − Δ₁ a), b unscaled being w b.
        for i in 0..nd {
            self.tmp[i] = self.w * b[i] + self.sigma * a[i];
        }
        u.iter_mut().for_each(|z| *z = 0.0);
        for j in 0..nd {
            let (t, aj) = (self.tmp[j], a[j]);
            let (c2, c1) = (self.d2.col_as_slice(j), self.d1.col_as_slice(j));
            for i in 0..nd {
                u[i] -= c2[i] * t + c1[i] * aj;
            }
        }
        self.lu.solve_in_place(u);
        for i in 0..nd {
            v[i] = (a[i] + self.sigma * u[i]) / self.w;
        }
    }
}

fn exponents<S: SecondOrderSystem>(
    hb: &HarmonicBalance<S>,
    cond: &mut Condensation,
    p: f64,
    j0: Mat<f64>,
    j1: Option<&Mat<f64>>,
    krylov_size: &mut usize,
    used: &mut usize,
) -> Option<Vec<C64>> {
    let w = hb.base_frequency(p);
    let sigma = SHIFT * w;
    let (lev, cond) = hb.eliminate(cond, p, sigma, true)?;
    let nd = j0.nrows();
    let mut q = j0;
    let mut s = Mat::zeros(nd, nd);
    lev.linear_into(s.as_mut());
    for j in 0..nd {
        for i in 0..nd {
            q[(i, j)] += s[(i, j)] + j1.map_or(0.0, |m| sigma * m[(i, j)]);
        }
    }
    if !(0..nd).all(|j| (0..nd).all(|i| q[(i, j)].is_finite())) {
        return None;
    }
    let mut lu = Lu::new(nd);
    lu.factor(q.as_ref());
    let n = hb.ndof();
    let h = hb.harmonics();
    let big = n * (2 * h + 1);
    let [m, c] = Linear::of(&hb.system).mass_damping_columns();
    let mut op = HillOperator {
        n,
        h,
        w,
        sigma,
        m,
        c,
        cond,
        lev,
        j1,
        lu,
        rhs: vec![0.0; big],
        tmp: vec![0.0; big],
        ua: vec![0.0; nd],
        ja: vec![0.0; nd],
        rest: vec![C64::new(0.0, 0.0); (h + 1) * cond.drop.len()],
        db: vec![C64::new(0.0, 0.0); cond.drop.len()],
    };
    arnoldi(&mut op, 2 * big, sigma, w, krylov_size, used)
}

/// Shift-invert Arnoldi on `op` = (A − σI)⁻¹ of dimension `dim` until the strip's exponents
/// have settled ([`settled`]); `krylov_size` carries the dimension from point to point and
/// `used` reports this point's.
fn arnoldi(
    op: &mut impl Operator,
    dim: usize,
    sigma: f64,
    w: f64,
    krylov_size: &mut usize,
    used: &mut usize,
) -> Option<Vec<C64>> {
    let cap = dim.min(MAX_KRYLOV);
    // Neighbouring points settle at about the same size: start at the last one's, one step
    // smaller when that settled at once (so the size follows the need down as well as up).
    let start = match *krylov_size {
        0 => START,
        k => k,
    }
    .clamp(FLOOR, cap);
    let mut size = start;
    let mut krylov = Krylov::new(dim, size);
    // A fixed start with every component non-zero: 1 + sin(0.7 i) / 2.
    let q0: Vec<f64> = (0..dim)
        .map(|i| 1.0 + 0.5 * (0.7 * i as f64).sin())
        .collect();
    krylov.set_start(&q0);
    loop {
        if !krylov.extend(op, size) {
            return None;
        }
        let (theta, mut test) = krylov.ritz_values()?;
        let (steps, breakdown) = krylov.size();
        let done = settled(&theta, &mut test, sigma, w, breakdown)?;
        if done.is_none() && breakdown {
            return None;
        }
        if let Some(mut ev) = done {
            *used = steps;
            *krylov_size = if steps == start {
                steps.saturating_sub(STEP)
            } else {
                steps
            };
            ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
            return Some(ev);
        }
        if steps >= cap {
            return None;
        }
        size = (size + STEP).min(cap);
    }
}

/// The strip's exponents once Arnoldi has settled, `None` while it has not.
///
/// Settled: every Ritz value of the strip inside |λ − σ| ≤ NEED·w has converged, so has
/// every one of the strip right of σ inside the disc (an unstable exponent still forming
/// holds the iteration), and one value beyond NEED·w to PROOF: shift-invert converges from
/// the smallest |λ − σ| outwards, so a converged value farther out says none nearer is still
/// to emerge (`exact`: the Krylov space is invariant, nothing is). Kept: the strip's
/// converged values in the disc.
fn settled(
    theta: &[C64],
    test: &mut RitzTest,
    sigma: f64,
    w: f64,
    exact: bool,
) -> Option<Option<Vec<C64>>> {
    let mut proof = exact;
    let mut ev = Vec::new();
    for &t in theta {
        if t.norm() == 0.0 {
            continue;
        }
        let d = C64::new(1.0, 0.0) / t;
        let lam = C64::new(sigma, 0.0) + d;
        let dist = d.norm() / w;
        let strip = lam.im.abs() <= 0.5 * w * (1.0 + 1e-9);
        let must = strip && (dist <= NEED || (lam.re > sigma && dist <= RADIUS));
        if must {
            if !test.converged(t, TOL)? {
                return Some(None);
            }
            ev.push(lam);
        } else if dist > NEED {
            if strip && dist <= RADIUS && test.converged(t, TOL)? {
                ev.push(lam);
                proof = true;
            } else if !proof && test.converged(t, PROOF)? {
                proof = true;
            }
        }
    }
    Some(proof.then_some(ev))
}

/// (A − σI)⁻¹ of Hill's companion form on the scaled state (u, v / w).
struct HillOperator<'a> {
    n: usize,
    h: usize,
    w: f64,
    sigma: f64,
    /// M and C on their non-zeros.
    m: Columns,
    c: Columns,
    cond: &'a Split,
    lev: &'a Level,
    j1: Option<&'a Mat<f64>>,
    /// Ŝ(σ) + J₀ + σJ₁ factorised.
    lu: Lu,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    ua: Vec<f64>,
    ja: Vec<f64>,
    rest: Vec<C64>,
    db: Vec<C64>,
}

impl Operator for HillOperator<'_> {
    fn apply(&mut self, x: &[f64], y: &mut [f64]) {
        let (n, h, w, sigma) = (self.n, self.h, self.w, self.sigma);
        let big = n * (2 * h + 1);
        let (a, b) = x.split_at(big);
        // rhs = −Δ₂ b − (Δ₁ + σΔ₂) a, Δ₂ = I⊗M, Δ₁ = I⊗C + 2(I⊗M)D + J₁ (b unscaled: w b).
        for i in 0..big {
            self.tmp[i] = w * b[i] + sigma * a[i];
        }
        // D: c'_k = k w s_k, s'_k = −k w c_k, so 2MDa adds 2kwM s_k to row c_k and
        // −2kwM c_k to row s_k.
        for k in 1..=h {
            let kw2 = 2.0 * k as f64 * w;
            let (rc, rs) = ((2 * k - 1) * n, 2 * k * n);
            for i in 0..n {
                self.tmp[rc + i] += kw2 * a[rs + i];
                self.tmp[rs + i] -= kw2 * a[rc + i];
            }
        }
        self.rhs.iter_mut().for_each(|v| *v = 0.0);
        for blk in 0..(2 * h + 1) {
            let o = blk * n;
            let out = &mut self.rhs[o..o + n];
            self.m.mul_add(-1.0, &self.tmp[o..o + n], out);
            self.c.mul_add(-1.0, &a[o..o + n], out);
        }
        let na = self.cond.keep.len();
        if let Some(j1) = self.j1 {
            for blk in 0..(2 * h + 1) {
                for (l, &d) in self.cond.keep.iter().enumerate() {
                    self.ua[blk * na + l] = a[blk * n + d];
                }
            }
            let nd = self.ua.len();
            for i in 0..nd {
                self.ja[i] = (0..nd).map(|j| j1[(i, j)] * self.ua[j]).sum();
            }
            for blk in 0..(2 * h + 1) {
                for (l, &d) in self.cond.keep.iter().enumerate() {
                    self.rhs[blk * n + d] -= self.ja[blk * na + l];
                }
            }
        }
        // Q(σ) u = rhs: eliminate b, solve on a, reconstruct b.
        self.lev.project(
            self.cond,
            &self.rhs,
            &mut self.ua,
            &mut self.rest,
            &mut self.db,
        );
        self.lu.solve_in_place(&mut self.ua);
        let (u, v) = y.split_at_mut(big);
        u.iter_mut().for_each(|z| *z = 0.0);
        let nb = self.cond.drop.len();
        for k in 0..=h {
            for (l, &d) in self.cond.keep.iter().enumerate() {
                add_complex_at(u, n, k, d, complex_at(&self.ua, na, k, l));
            }
            let x = self.lev.x(k);
            for (i, &d) in self.cond.drop.iter().enumerate() {
                let mut z = self.rest[k * nb + i];
                for l in 0..na {
                    z -= x[(i, l)] * complex_at(&self.ua, na, k, l);
                }
                add_complex_at(u, n, k, d, z);
            }
        }
        for i in 0..big {
            v[i] = (a[i] + sigma * u[i]) / w;
        }
    }
}
