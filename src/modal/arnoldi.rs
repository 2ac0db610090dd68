//! Shift-invert Arnoldi for the eigenvalues of M q̈ + C q̇ + K q = 0 nearest a real shift σ:
//! the Krylov space of the operator (A − σI)⁻¹ of the state form ẋ = A x, x = (q, q̇), applied
//! with one sparse LU of K + σC + σ²M (factored once; its symbolic analysis follows the
//! non-zeros of the three matrices):
//!
//! (A − σI) y = x ⇔ (K + σC + σ²M) y₁ = −M x₂ − (C + σM) x₁,  y₂ = x₁ + σ y₁,
//!
//! iterated on the balanced state (q, q̇ / s), s = √(tr K / tr M), so that the velocity part
//! (≈ |λ| times the displacement) does not dominate the Ritz residual.
//!
//! The basis is one contiguous column-major block, orthogonalised by classical Gram–Schmidt
//! with the DGKS correction (Daniel, Gragg, Kaufman & Stewart 1976: a second pass when the
//! first removes more than 1 − 1/√2 of the vector), so each projection is two
//! matrix–vector products. The Ritz values θ of the Hessenberg matrix H give λ = σ + 1/θ; a
//! Ritz pair has converged when its residual β |e_mᵀ s| is below 1e-10 |θ| (Saad 2011, §6.2,
//! Prop. 6.8), and only the eigenvectors s of the wanted Ritz values are computed, by inverse
//! iteration on the Hessenberg matrix. When the wanted pairs have not converged the
//! factorisation is extended (never restarted from scratch) until they have or the space is
//! the whole state space.

use crate::linalg::C64;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par};

/// The eigenpairs found and the Krylov dimension it took.
#[derive(Clone, Debug)]
pub struct Eigenpairs {
    /// (λ, displacement part of the eigenvector), Im λ > 0, by increasing |λ|.
    pub pairs: Vec<(C64, Vec<C64>)>,
    /// Dimension of the Krylov space at convergence.
    pub krylov: usize,
}

/// The operator (A − σI)⁻¹ of the state form, with its factorisation and workspace.
struct ShiftInvert {
    n: usize,
    sigma: f64,
    /// Velocity scale s of the state x = (q, q̇ / s).
    scale: f64,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// M on the pattern.
    m_val: Vec<f64>,
    /// C + σM on the pattern.
    c_val: Vec<f64>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    stack: MemBuffer,
    r: Vec<f64>,
}

impl ShiftInvert {
    /// Factors K + σC + σ²M; `None` if it is singular to working precision.
    fn new(
        m: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        k: MatRef<'_, f64>,
        sigma: f64,
        scale: f64,
    ) -> Option<Self> {
        let n = m.nrows();
        let mut col_ptr = Vec::with_capacity(n + 1);
        // FE matrices: a few 4 × 4 blocks per column.
        let guess = 16 * n;
        let mut row_idx = Vec::with_capacity(guess);
        let (mut m_val, mut c_val, mut a_val) = (
            Vec::with_capacity(guess),
            Vec::with_capacity(guess),
            Vec::with_capacity(guess),
        );
        col_ptr.push(0);
        for j in 0..n {
            let (mj, cj, kj) = (col(m, j), col(c, j), col(k, j));
            for i in 0..n {
                let (mij, cij, kij) = (mj[i], cj[i], kj[i]);
                if mij != 0.0 || cij != 0.0 || kij != 0.0 || i == j {
                    row_idx.push(i);
                    m_val.push(mij);
                    c_val.push(cij + sigma * mij);
                    a_val.push(kij + sigma * cij + sigma * sigma * mij);
                }
            }
            col_ptr.push(row_idx.len());
        }
        if !a_val.iter().all(|x| x.is_finite()) {
            return None;
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_lu(sym, LuSymbolicParams::default()).ok()?;
        let req = symbolic
            .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let mut op = ShiftInvert {
            n,
            sigma,
            scale,
            col_ptr,
            row_idx,
            m_val,
            c_val,
            symbolic,
            numeric: NumericLu::new(),
            stack: MemBuffer::new(req),
            r: vec![0.0; n],
        };
        let a = SparseColMatRef::new(sym_of(&op.col_ptr, &op.row_idx, n), &a_val);
        op.symbolic
            .factorize_numeric_lu(
                &mut op.numeric,
                a,
                Par::Seq,
                MemStack::new(&mut op.stack),
                Default::default(),
            )
            .ok()?;
        // Singularity check: one solve must reproduce its right-hand side.
        let b: Vec<f64> = (0..n).map(|i| 1.0 + 1.0 / (1.0 + i as f64)).collect();
        op.r.copy_from_slice(&b);
        op.solve();
        let mut worst = 0.0f64;
        let mut ax = vec![0.0; n];
        for j in 0..n {
            for p in op.col_ptr[j]..op.col_ptr[j + 1] {
                ax[op.row_idx[p]] += a_val[p] * op.r[j];
            }
        }
        let scale = a_val.iter().fold(0.0f64, |s, x| s.max(x.abs()))
            * op.r.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            worst = worst.max((ax[i] - b[i]).abs());
        }
        if worst.is_nan() || worst > 1e-10 * scale.max(f64::MIN_POSITIVE) {
            return None;
        }
        Some(op)
    }

    fn solve(&mut self) {
        let lu = faer::sparse::linalg::lu::LuRef::new_unchecked(&self.symbolic, &self.numeric);
        let n = self.n;
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.r, n, 1),
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
    }

    /// y = (A − σI)⁻¹ x in the scaled state (q, q̇ / s).
    fn apply(&mut self, x: &[f64], y: &mut [f64]) {
        let n = self.n;
        let (x1, x2) = x.split_at(n);
        self.r.iter_mut().for_each(|v| *v = 0.0);
        let (s, inv) = (self.scale, 1.0 / self.scale);
        for j in 0..n {
            let (a1, a2) = (x1[j], s * x2[j]);
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                self.r[self.row_idx[p]] -= self.m_val[p] * a2 + self.c_val[p] * a1;
            }
        }
        self.solve();
        let (y1, y2) = y.split_at_mut(n);
        y1.copy_from_slice(&self.r);
        for i in 0..n {
            y2[i] = (x1[i] + self.sigma * self.r[i]) * inv;
        }
    }
}

/// Column `j` of a column-major matrix as a slice.
fn col(a: MatRef<'_, f64>, j: usize) -> &[f64] {
    a.col(j)
        .try_as_col_major()
        .expect("contiguous columns")
        .as_slice()
}

fn sym_of<'a>(
    col_ptr: &'a [usize],
    row_idx: &'a [usize],
    n: usize,
) -> SymbolicSparseColMatRef<'a, usize> {
    SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx)
}

/// Options of [`eigenpairs`].
#[derive(Clone, Debug)]
pub struct ArnoldiOptions {
    /// Initial Krylov dimension.
    pub start_size: usize,
    /// Vectors added each time the wanted pairs have not converged.
    pub step: usize,
}

impl ArnoldiOptions {
    /// The default sizes for `count` wanted pairs (2·count Ritz values): 4·count + 8 first,
    /// then 8 more at a time (on ROSS's compressor, 12 pairs converge at 56–64 vectors).
    pub fn for_count(count: usize) -> Self {
        ArnoldiOptions {
            start_size: 4 * count + 8,
            step: 8,
        }
    }
}

/// The `count` eigenpairs of M q̈ + C q̇ + K q = 0 with Im λ > 0 nearest zero, by shift-invert
/// Arnoldi with a small negative real shift σ (so a free rotor's singular K does no harm) on
/// the state scaled to x = (q, q̇ / s), s = √(tr K / tr M), which balances the displacement and
/// velocity parts of the Ritz residual. `None` if K + σC + σ²M is singular or the pairs do
/// not converge in the whole state space.
pub fn eigenpairs(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    count: usize,
    options: &ArnoldiOptions,
) -> Option<Eigenpairs> {
    run(m, c, k, count, options, false)
}

/// The `count` eigenvalues of M q̈ + C q̇ + K q = 0 nearest zero with Im λ ≥ 0 (the real ones
/// included, a complex pair counted once), converged as in [`eigenpairs`]; no vectors.
pub fn eigenvalues_nearest_zero(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    count: usize,
    options: &ArnoldiOptions,
) -> Option<Vec<C64>> {
    run(m, c, k, count, options, true).map(|e| e.pairs.into_iter().map(|p| p.0).collect())
}

fn run(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    count: usize,
    options: &ArnoldiOptions,
    spectrum: bool,
) -> Option<Eigenpairs> {
    let n = m.nrows();
    let tr_k: f64 = (0..n).map(|i| k[(i, i)].abs()).sum();
    let tr_m: f64 = (0..n).map(|i| m[(i, i)].abs()).sum();
    let scale = (tr_k / tr_m.max(f64::MIN_POSITIVE)).sqrt().max(1e-3);
    let sigma = -1e-4 * scale;
    let mut op = ShiftInvert::new(m.as_ref(), c.as_ref(), k.as_ref(), sigma, scale)?;
    let dim = 2 * n;
    let mut size = options.start_size.max(2 * count + 2).min(dim);
    let mut krylov = Krylov::new(dim, size);
    // q0_i = 1 + sin(0.7 i) / 2, the sines by their three-term recurrence.
    let (c2, mut s0, mut s1) = (2.0 * 0.7f64.cos(), 0.0f64, 0.7f64.sin());
    let q0: Vec<f64> = (0..dim)
        .map(|_| {
            let q = 1.0 + 0.5 * s0;
            (s0, s1) = (s1, c2 * s1 - s0);
            q
        })
        .collect();
    krylov.set_start(&q0);
    loop {
        if !krylov.extend(&mut op, size) {
            return None;
        }
        if let Some(out) = krylov.ritz(count, sigma, n, spectrum) {
            return Some(out);
        }
        if krylov.steps >= dim || krylov.breakdown {
            return None;
        }
        size = (size + options.step.max(1)).min(dim);
    }
}

/// An Arnoldi factorisation A V_m = V_m H_m + β v_{m+1} e_mᵀ.
struct Krylov {
    dim: usize,
    /// Column-major basis, `cap + 1` columns.
    v: Vec<f64>,
    cap: usize,
    /// (cap + 1) × cap Hessenberg matrix, column-major.
    h: Mat<f64>,
    steps: usize,
    breakdown: bool,
    proj: Vec<f64>,
    corr: Vec<f64>,
}

impl Krylov {
    fn new(dim: usize, cap: usize) -> Self {
        Krylov {
            dim,
            v: vec![0.0; dim * (cap + 1)],
            cap,
            h: Mat::zeros(cap + 1, cap),
            steps: 0,
            breakdown: false,
            proj: vec![0.0; cap + 1],
            corr: vec![0.0; cap + 1],
        }
    }

    fn set_start(&mut self, q: &[f64]) {
        let nq = crate::linalg::norm2(q);
        for (a, b) in self.v[..self.dim].iter_mut().zip(q) {
            *a = b / nq;
        }
    }

    fn grow(&mut self, cap: usize) {
        if cap <= self.cap {
            return;
        }
        self.v.resize(self.dim * (cap + 1), 0.0);
        let mut h = Mat::zeros(cap + 1, cap);
        h.as_mut()
            .submatrix_mut(0, 0, self.cap + 1, self.cap)
            .copy_from(self.h.as_ref());
        self.h = h;
        self.cap = cap;
        self.proj.resize(cap + 1, 0.0);
        self.corr.resize(cap + 1, 0.0);
    }

    /// Arnoldi steps up to `size`; false on a non-finite vector.
    fn extend(&mut self, op: &mut ShiftInvert, size: usize) -> bool {
        self.grow(size);
        let dim = self.dim;
        while self.steps < size && !self.breakdown {
            let j = self.steps;
            let (done, rest) = self.v.split_at_mut(dim * (j + 1));
            let w = &mut rest[..dim];
            op.apply(&done[dim * j..], w);
            let basis = MatRef::from_column_major_slice(done, dim, j + 1);
            let before = crate::linalg::norm2(w);
            // Classical Gram–Schmidt, with one DGKS correction pass when needed.
            let mut nw = before;
            for pass in 0..2 {
                let hj = if pass == 0 {
                    &mut self.proj
                } else {
                    &mut self.corr
                };
                let hcol = MatMut::from_column_major_slice_mut(&mut hj[..j + 1], j + 1, 1);
                matmul(
                    hcol,
                    Accum::Replace,
                    basis.transpose(),
                    MatRef::from_column_major_slice(w, dim, 1),
                    1.0,
                    Par::Seq,
                );
                matmul(
                    MatMut::from_column_major_slice_mut(w, dim, 1),
                    Accum::Add,
                    basis,
                    MatRef::from_column_major_slice(&hj[..j + 1], j + 1, 1),
                    -1.0,
                    Par::Seq,
                );
                let after = crate::linalg::norm2(w);
                if pass == 0 {
                    for i in 0..=j {
                        self.h[(i, j)] = self.proj[i];
                    }
                } else {
                    for i in 0..=j {
                        self.h[(i, j)] += self.corr[i];
                    }
                }
                let enough = after > std::f64::consts::FRAC_1_SQRT_2 * nw;
                nw = after;
                if enough {
                    break;
                }
            }
            if !nw.is_finite() || !before.is_finite() {
                return false;
            }
            self.h[(j + 1, j)] = nw;
            self.steps = j + 1;
            if nw <= 1e-14 * before.max(f64::MIN_POSITIVE) || nw == 0.0 || j + 1 == dim {
                self.breakdown = true;
                break;
            }
            w.iter_mut().for_each(|x| *x /= nw);
        }
        true
    }

    /// The wanted Ritz pairs if they have converged.
    /// `spectrum`: the real eigenvalues are wanted too (and no vectors are formed).
    fn ritz(&self, count: usize, sigma: f64, n: usize, spectrum: bool) -> Option<Eigenpairs> {
        let m = self.steps;
        let beta = if self.breakdown {
            0.0
        } else {
            self.h[(m, m - 1)]
        };
        let hm = self.h.as_ref().submatrix(0, 0, m, m);
        let theta = hessenberg_eigenvalues(hm)?;
        // Candidates: Im λ > 0 (Im θ < 0), and the real ones for the spectrum, by increasing
        // |λ|.
        let floor = if spectrum { -1e-9 } else { 1e-9 };
        let mut cand: Vec<(C64, C64)> = theta
            .iter()
            .filter(|t| t.norm() > 0.0)
            .map(|&t| (C64::new(sigma, 0.0) + C64::new(1.0, 0.0) / t, t))
            .filter(|(l, _)| l.im > floor * l.norm())
            .collect();
        cand.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
        let mut iter = HessInverse::new(hm);
        // Residuals on demand: (converged, s) per candidate.
        let mut memo: Vec<Option<(bool, Vec<C64>)>> = vec![None; cand.len()];
        let mut eval = |i: usize, memo: &mut Vec<Option<(bool, Vec<C64>)>>| -> Option<bool> {
            if memo[i].is_none() {
                let th = cand[i].1;
                let s = iter.null_vector(th)?;
                let resid = beta * s[m - 1].norm();
                memo[i] = Some((resid <= 1e-10 * th.norm(), s));
            }
            Some(memo[i].as_ref().expect("set").0)
        };
        // The largest |θ| converge first: the `count` nearest zero must all have converged,
        // except an unconverged copy within 1e-8 of a converged one (the second vector of a
        // nearly double eigenvalue emerging from rounding).
        let mut kept: Vec<usize> = Vec::with_capacity(count);
        for i in 0..cand.len() {
            if kept.len() == count {
                break;
            }
            if eval(i, &mut memo)? {
                kept.push(i);
                continue;
            }
            let l = cand[i].0;
            let mut twin = false;
            for j in 0..cand.len() {
                if j != i && (cand[j].0 - l).norm() <= 1e-8 * l.norm() && eval(j, &mut memo)? {
                    twin = true;
                    break;
                }
            }
            if !twin {
                return None;
            }
        }
        if kept.len() < count {
            return None;
        }
        if spectrum {
            let pairs = kept.iter().map(|&i| (cand[i].0, Vec::new())).collect();
            return Some(Eigenpairs { pairs, krylov: m });
        }
        // Ritz vectors y = V s, displacement part, all in one product.
        let basis = MatRef::from_column_major_slice_with_stride(&self.v, n, m, self.dim);
        let kk = kept.len();
        let mut sm = Mat::<f64>::zeros(m, 2 * kk);
        for (c, &i) in kept.iter().enumerate() {
            let s = &memo[i].as_ref().expect("evaluated").1;
            for r in 0..m {
                sm[(r, c)] = s[r].re;
                sm[(r, kk + c)] = s[r].im;
            }
        }
        let mut y = Mat::<f64>::zeros(n, 2 * kk);
        matmul(
            y.as_mut(),
            Accum::Replace,
            basis,
            sm.as_ref(),
            1.0,
            Par::Seq,
        );
        let pairs = kept
            .iter()
            .enumerate()
            .map(|(c, &i)| {
                let shape = (0..n)
                    .map(|r| C64::new(y[(r, c)], y[(r, kk + c)]))
                    .collect();
                (cand[i].0, shape)
            })
            .collect();
        Some(Eigenpairs { pairs, krylov: m })
    }
}

/// Eigenvalues of a (small) upper Hessenberg matrix.
fn hessenberg_eigenvalues(h: MatRef<'_, f64>) -> Option<Vec<C64>> {
    let mut work = Vec::new();
    hessenberg_qr(h, &mut work)
}

/// Inverse iteration on H − θI for an upper Hessenberg H (O(m²) per solve: Gaussian
/// elimination with partial pivoting between neighbouring rows).
struct HessInverse {
    m: usize,
    /// H, row-major.
    h: Vec<f64>,
    /// max |H_ij|.
    hnorm: f64,
    a: Vec<C64>,
    x: Vec<C64>,
    /// Per elimination step: rows swapped, multiplier.
    steps: Vec<(bool, C64)>,
}

impl HessInverse {
    fn new(h: MatRef<'_, f64>) -> Self {
        let m = h.nrows();
        let mut hr = vec![0.0; m * m];
        let mut hnorm = 0.0f64;
        for j in 0..m {
            for i in 0..(j + 2).min(m) {
                hr[i * m + j] = h[(i, j)];
                hnorm = hnorm.max(h[(i, j)].abs());
            }
        }
        HessInverse {
            m,
            h: hr,
            hnorm,
            a: vec![C64::new(0.0, 0.0); m * m],
            x: vec![C64::new(0.0, 0.0); m],
            steps: vec![(false, C64::new(0.0, 0.0)); m],
        }
    }

    /// A unit vector s with (H − θI) s ≈ 0 (θ an eigenvalue of H to working precision).
    fn null_vector(&mut self, theta: C64) -> Option<Vec<C64>> {
        let m = self.m;
        // Row-major copy of H − θI (the Hessenberg part; the rest stays zero).
        let a = &mut self.a;
        for i in 0..m {
            let lo = i.saturating_sub(1);
            for j in lo..m {
                a[i * m + j] = C64::new(self.h[i * m + j], 0.0);
            }
            a[i * m + i] -= theta;
        }
        let hnorm = self.hnorm;
        let tiny = f64::EPSILON * hnorm.max(theta.norm()).max(f64::MIN_POSITIVE);
        // Eliminate the sub-diagonal, pivoting between rows k and k + 1: P(H − θI) = L U.
        // Inverse iteration solves U x = b directly (the L factor only mixes b).
        for k in 0..m.saturating_sub(1) {
            let (p, q) = (a[k * m + k], a[(k + 1) * m + k]);
            let swap = q.norm_sqr() > p.norm_sqr();
            if swap {
                for j in k..m {
                    a.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = a[k * m + k];
            let piv = if piv.norm_sqr() < tiny * tiny {
                C64::new(tiny, 0.0)
            } else {
                piv
            };
            a[k * m + k] = piv;
            let f = a[(k + 1) * m + k] / piv;
            a[(k + 1) * m + k] = C64::new(0.0, 0.0);
            self.steps[k] = (swap, f);
            if f.re != 0.0 || f.im != 0.0 {
                for j in k + 1..m {
                    let u = a[k * m + j];
                    a[(k + 1) * m + j] -= f * u;
                }
            }
        }
        if a[(m - 1) * m + m - 1].norm_sqr() < tiny * tiny {
            a[(m - 1) * m + m - 1] = C64::new(tiny, 0.0);
        }
        let x = &mut self.x;
        x.iter_mut().for_each(|v| *v = C64::new(1.0, 0.0));
        for pass in 0..2 {
            if pass > 0 {
                // x ← L⁻¹ P x (the first pass takes b = L⁻¹ P b' for some b').
                for k in 0..m.saturating_sub(1) {
                    let (swap, f) = self.steps[k];
                    if swap {
                        x.swap(k, k + 1);
                    }
                    let xk = x[k];
                    x[k + 1] -= f * xk;
                }
            }
            for i in (0..m).rev() {
                let mut acc = x[i];
                for j in i + 1..m {
                    acc -= a[i * m + j] * x[j];
                }
                x[i] = acc / a[i * m + i];
            }
            let nx = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            if !nx.is_finite() || nx == 0.0 {
                return None;
            }
            x.iter_mut().for_each(|z| *z *= 1.0 / nx);
            // One solve from b = 1 amplifies the eigenvector by ~1/(ε‖H‖) when θ is an
            // eigenvalue to working precision; a second only when it did not.
            if nx * tiny >= 1e-3 {
                break;
            }
        }
        Some(x.clone())
    }
}

/// Eigenvalues of the upper Hessenberg `h` by the Francis double-shift QR iteration without
/// accumulating transformations (Golub & Van Loan 2013, Alg. 7.5.1–7.5.2; the deflation,
/// shift and exceptional-shift rules of EISPACK's `hqr`, Wilkinson & Reinsch 1971, II/14).
/// `work` holds m² values. `None` if an eigenvalue needs more than 30 m iterations.
pub fn hessenberg_qr(h: MatRef<'_, f64>, work: &mut Vec<f64>) -> Option<Vec<C64>> {
    let m = h.nrows();
    work.clear();
    work.resize(m * m, 0.0);
    let a = work.as_mut_slice();
    let mut norm = 0.0f64;
    for i in 0..m {
        for j in i.saturating_sub(1)..m {
            a[i * m + j] = h[(i, j)];
            norm += h[(i, j)].abs();
        }
    }
    let at = |i: usize, j: usize| i * m + j;
    let mut out = vec![C64::new(0.0, 0.0); m];
    if m == 0 {
        return Some(out);
    }
    let eps = f64::EPSILON;
    let mut nn = m as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let n_ = nn as usize;
            // A negligible sub-diagonal element splits the matrix.
            let mut l = n_;
            while l >= 1 {
                let mut s = a[at(l - 1, l - 1)].abs() + a[at(l, l)].abs();
                if s == 0.0 {
                    s = norm;
                }
                if a[at(l, l - 1)].abs() <= eps * s {
                    a[at(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[at(n_, n_)];
            if l == n_ {
                out[n_] = C64::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = a[at(n_ - 1, n_ - 1)];
            let mut w = a[at(n_, n_ - 1)] * a[at(n_ - 1, n_)];
            if l == n_ - 1 {
                // A 2 × 2 block: its two eigenvalues.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    let lo = if z != 0.0 { x - w / z } else { x + z };
                    out[n_ - 1] = C64::new(x + z, 0.0);
                    out[n_] = C64::new(lo, 0.0);
                } else {
                    out[n_ - 1] = C64::new(x + p, z);
                    out[n_] = C64::new(x + p, -z);
                }
                nn -= 2;
                break;
            }
            if its >= 30 * m {
                return None;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=n_ {
                    a[at(i, i)] -= x;
                }
                let s = a[at(n_, n_ - 1)].abs() + a[at(n_ - 1, n_ - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // The double shift's first column, and two consecutive small sub-diagonal
            // elements to start the bulge at.
            let mut mm = n_ - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[at(mm, mm)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[at(mm + 1, mm)] + a[at(mm, mm + 1)];
                q = a[at(mm + 1, mm + 1)] - z - rr - ss;
                r = a[at(mm + 2, mm + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if mm == l {
                    break;
                }
                let u = a[at(mm, mm - 1)].abs() * (q.abs() + r.abs());
                let v =
                    p.abs() * (a[at(mm - 1, mm - 1)].abs() + z.abs() + a[at(mm + 1, mm + 1)].abs());
                if u <= eps * v {
                    break;
                }
                mm -= 1;
            }
            for i in mm + 2..=n_ {
                a[at(i, i - 2)] = 0.0;
                if i != mm + 2 {
                    a[at(i, i - 3)] = 0.0;
                }
            }
            // The double-shift QR step on rows and columns l..=nn, by 3 × 3 reflectors.
            let mut xk = 0.0;
            for k in mm..n_ {
                if k != mm {
                    p = a[at(k, k - 1)];
                    q = a[at(k + 1, k - 1)];
                    r = if k != n_ - 1 {
                        a[at(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    xk = p.abs() + q.abs() + r.abs();
                    if xk != 0.0 {
                        p /= xk;
                        q /= xk;
                        r /= xk;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s == 0.0 {
                    continue;
                }
                if k == mm {
                    if l != mm {
                        a[at(k, k - 1)] = -a[at(k, k - 1)];
                    }
                } else {
                    a[at(k, k - 1)] = -s * xk;
                }
                p += s;
                let (vx, vy, vz) = (p / s, q / s, r / s);
                q /= p;
                r /= p;
                for j in k..=n_ {
                    let mut pp = a[at(k, j)] + q * a[at(k + 1, j)];
                    if k != n_ - 1 {
                        pp += r * a[at(k + 2, j)];
                        a[at(k + 2, j)] -= pp * vz;
                    }
                    a[at(k + 1, j)] -= pp * vy;
                    a[at(k, j)] -= pp * vx;
                }
                let imax = if n_ < k + 3 { n_ } else { k + 3 };
                for i in l..=imax {
                    let mut pp = vx * a[at(i, k)] + vy * a[at(i, k + 1)];
                    if k != n_ - 1 {
                        pp += vz * a[at(i, k + 2)];
                        a[at(i, k + 2)] -= pp * r;
                    }
                    a[at(i, k + 1)] -= pp * q;
                    a[at(i, k)] -= pp;
                }
            }
        }
    }
    if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(out)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent reference: nalgebra's Schur decomposition (Hessenberg reduction + QR with
    /// its own shifts) of the same matrices; eigenvalues matched pairwise to 1e-12 of ‖H‖ (both
    /// are backward stable, and these random matrices have well-separated eigenvalues).
    #[test]
    fn hessenberg_qr_matches_nalgebra() {
        let mut work = Vec::new();
        for (m, seed) in [
            (1usize, 1.0f64),
            (2, 2.0),
            (3, 3.0),
            (7, 4.0),
            (40, 5.0),
            (90, 6.0),
        ] {
            let h = Mat::from_fn(m, m, |i, j| {
                if i > j + 1 {
                    0.0
                } else {
                    ((i * 31 + j * 17) as f64 * 0.37 + seed).sin()
                }
            });
            let ours = hessenberg_qr(h.as_ref(), &mut work).expect("converges");
            let nm = nalgebra::DMatrix::from_fn(m, m, |i, j| h[(i, j)]);
            let theirs = nm.complex_eigenvalues();
            let scale = (0..m)
                .flat_map(|i| (0..m).map(move |j| (i, j)))
                .fold(0.0f64, |s, (i, j)| s.max(h[(i, j)].abs()));
            let mut used = vec![false; m];
            for z in &ours {
                let (best, d) = (0..m)
                    .filter(|&j| !used[j])
                    .map(|j| (j, (C64::new(theirs[j].re, theirs[j].im) - z).norm()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("one left");
                used[best] = true;
                assert!(d < 1e-12 * scale * m as f64, "m = {m}: {z:?} off by {d:e}");
            }
        }
    }
}
