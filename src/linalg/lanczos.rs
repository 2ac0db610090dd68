//! The lowest eigenpairs of the symmetric pencil K x = λ M x (K positive definite, M positive
//! definite, both sparse): Lanczos on the operator K⁻¹M in the M inner product (shift-invert
//! at σ = 0, Ericsson & Ruhe 1980), with full reorthogonalisation (two classical Gram–Schmidt
//! passes, Parlett 1980 §13-4), one sparse Cholesky factor of K for every solve, and
//! Rayleigh–Ritz on the operator in the M-orthonormal Krylov basis V:
//! (MV)ᵀ K⁻¹ M V y = θ y, λ = 1/θ, x = V y (on the operator, whose norm is 1/λ_min: K's own
//! norm, the stiffest FE mode, ~1e19 on a rotor with short elements, would leave the low
//! modes only a few digits). A Ritz pair has converged when its residual is a backward error
//! of 1e-9 of the operator, ‖K⁻¹M x − θ x‖_M ≤ 1e-9 θ_max (θ_max = 1/λ_min ≈ ‖K⁻¹M‖_M;
//! the eigenvalue is then good to ~(1e-9 θ_max)²/gap, Parlett §11-5, the vector to 1e-9 over
//! the relative gap: far below what a reduction basis needs); the space grows (by a quarter,
//! at least 8 vectors) until the `count` lowest have, or it is the whole space (then the
//! pairs are exact to rounding). The computed operator is M-symmetric only to ~ε·cond(K), so
//! on a badly conditioned K the residuals stall (measured 2–5e-10 on a 20-span line shaft
//! on 1e14 N/m pins): when the worst has not halved over two growths and is below 1e-6, the
//! best pairs are returned ([`SymmetricModes::residual`] says how good they are).

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// The lowest eigenpairs found.
#[derive(Clone, Debug)]
pub struct SymmetricModes {
    /// Eigenvalues λ (= ω² [rad²/s²] for stiffness and mass), ascending.
    pub values: Vec<f64>,
    /// Their vectors as columns, M-orthonormal (xᵀ M x = 1), each with its largest entry
    /// positive.
    pub vectors: Mat<f64>,
    /// Dimension of the Krylov space it took.
    pub krylov: usize,
    /// The worst backward error ‖K⁻¹M x − θ x‖_M / θ_max of the pairs (≤ 1e-9 unless the
    /// residuals stalled; see the module documentation).
    pub residual: f64,
}

/// The Ritz pairs are accepted at this backward error …
const TOL: f64 = 1e-9;
/// … or, once the residuals stall (no halving over [`STALL`] growths), at this one.
const STALLED_TOL: f64 = 1e-6;
const STALL: usize = 2;

/// Why the lowest modes could not be found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LanczosError {
    /// K is singular or indefinite (a free rigid-body motion, a negative stiffness).
    #[error("the stiffness matrix is not positive definite")]
    NotPositiveDefinite,
    /// The Ritz pairs did not converge (rounding on a near-singular pencil).
    #[error("the Lanczos iteration did not converge")]
    NoConvergence,
}

/// y ← A x for a sparse matrix in compressed columns.
pub fn sparse_mul(a: SparseColMatRef<'_, usize, f64>, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    let (sym, val) = a.parts();
    let (start, row) = (sym.col_ptr(), sym.row_idx());
    for j in 0..a.ncols() {
        let xj = x[j];
        if xj != 0.0 {
            for p in start[j]..start[j + 1] {
                y[row[p]] += val[p] * xj;
            }
        }
    }
}

/// The `count` lowest eigenpairs of K x = λ M x (see the module documentation); `count` is
/// capped at the order of the matrices.
pub fn lowest_modes(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: SparseColMatRef<'_, usize, f64>,
    count: usize,
) -> Result<SymmetricModes, LanczosError> {
    let llt: Llt<usize, f64> = stiffness
        .sp_cholesky(Side::Lower)
        .map_err(|_| LanczosError::NotPositiveDefinite)?;
    lowest_modes_factored(&llt, stiffness, mass, count)
}

/// [`lowest_modes`] with K's Cholesky factor `llt` made by the caller (who reuses it).
pub fn lowest_modes_factored(
    llt: &Llt<usize, f64>,
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: SparseColMatRef<'_, usize, f64>,
    count: usize,
) -> Result<SymmetricModes, LanczosError> {
    let n = stiffness.nrows();
    let count = count.min(n);
    if count == 0 {
        return Ok(SymmetricModes {
            values: Vec::new(),
            vectors: Mat::zeros(n, 0),
            krylov: 0,
            residual: 0.0,
        });
    }
    let mut space = Krylov::new(n, (2 * count + 8).min(n));
    let mut w = vec![0.0; n];
    let mut target = (2 * count + 8).min(n);
    let (mut seed, mut breakdowns) = (0usize, 0usize);
    let (mut best, mut stall): (Option<SymmetricModes>, usize) = (None, 0);
    loop {
        while space.len() < target {
            // The next direction: K⁻¹ M v_j, or a fresh start (first, or after a breakdown).
            if space.len() < BLOCK || space.broke {
                start_vector(seed, &mut w);
                seed += 1;
            } else {
                let j = space.len() - BLOCK;
                w.copy_from_slice(col(&space.s, j));
            }
            match space.push(&mut w, llt, mass) {
                Some(true) => breakdowns = 0,
                Some(false) => {
                    breakdowns += 1;
                    if breakdowns > 8 {
                        return Err(LanczosError::NoConvergence);
                    }
                }
                None => return Err(LanczosError::NotPositiveDefinite),
            }
        }
        let exact = space.len() == n;
        let modes = space.ritz(count, exact, mass);
        if let Some(m) = &modes {
            // A rounding-level eigenvalue is a rigid-body motion K's factor did not catch.
            let lowest = m.values[0];
            if lowest.is_nan() || lowest <= 1e-12 * trace(stiffness) / trace(mass) {
                return Err(LanczosError::NotPositiveDefinite);
            }
        }
        let worst = modes.as_ref().map_or(f64::INFINITY, |m| m.residual);
        if exact || worst <= TOL {
            return modes.ok_or(LanczosError::NoConvergence);
        }
        let before = best.as_ref().map_or(f64::INFINITY, |b| b.residual);
        if worst <= 0.5 * before {
            stall = 0;
        } else {
            stall += 1;
        }
        if worst < before {
            best = modes;
        }
        if stall >= STALL {
            if let Some(b) = best.take().filter(|b| b.residual <= STALLED_TOL) {
                return Ok(b);
            }
            return Err(LanczosError::NoConvergence);
        }
        target = (target + (target / 4).max(8)).min(n);
    }
}

/// Column `j` of a column-major matrix as a slice.
fn col(a: &Mat<f64>, j: usize) -> &[f64] {
    a.col(j).try_as_col_major().expect("contiguous").as_slice()
}

/// Column `j` of a column-major matrix as a mutable slice.
fn col_mut(a: &mut Mat<f64>, j: usize) -> &mut [f64] {
    a.col_mut(j)
        .try_as_col_major_mut()
        .expect("contiguous")
        .as_slice_mut()
}

/// The sum of the diagonal entries.
fn trace(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    let (sym, val) = a.parts();
    let (start, row) = (sym.col_ptr(), sym.row_idx());
    (0..a.ncols())
        .flat_map(|j| (start[j]..start[j + 1]).filter(move |&p| row[p] == j))
        .map(|p| val[p].abs())
        .sum()
}

/// Block size: the Krylov space grows from this many start vectors, so an eigenvalue of up
/// to this multiplicity (the x and y planes of an axisymmetric rotor) has every copy in it
/// (a single start vector has only its projection on the eigenspace, one copy).
const BLOCK: usize = 3;

/// A deterministic start vector (no random state: the same modes on every run).
fn start_vector(seed: usize, w: &mut [f64]) {
    let f = seed as f64 + 1.0;
    for (i, v) in w.iter_mut().enumerate() {
        let i = i as f64;
        *v = 1.0 + 0.5 * (0.7 * i + f).sin() + 0.3 * (1.3 * i * f + 0.2).cos();
    }
}

/// The M-orthonormal basis V with M V and S = K⁻¹ M V kept beside it, and the Rayleigh–Ritz
/// matrix T = sym((MV)ᵀ S) of the columns so far (grown, never recomputed).
struct Krylov {
    v: Mat<f64>,
    mv: Mat<f64>,
    s: Mat<f64>,
    used: usize,
    t: Mat<f64>,
    /// Columns of `t` filled.
    t_done: usize,
    /// Whether the last push broke down (its vector lay in the space already).
    broke: bool,
    scratch: Vec<f64>,
    coef: Mat<f64>,
}

impl Krylov {
    fn new(n: usize, cap: usize) -> Self {
        Krylov {
            v: Mat::zeros(n, cap),
            mv: Mat::zeros(n, cap),
            s: Mat::zeros(n, cap),
            used: 0,
            t: Mat::zeros(0, 0),
            t_done: 0,
            broke: false,
            scratch: vec![0.0; n],
            coef: Mat::zeros(cap, 1),
        }
    }

    fn len(&self) -> usize {
        self.used
    }

    /// M-orthogonalises `w` against the basis (classical Gram–Schmidt, twice) and appends it
    /// with its K⁻¹ M v; `Some(false)` (nothing appended) when it lies in the space to
    /// rounding, `None` when the solve is not finite.
    fn push(
        &mut self,
        w: &mut [f64],
        llt: &Llt<usize, f64>,
        mass: SparseColMatRef<'_, usize, f64>,
    ) -> Option<bool> {
        let (n, m) = (w.len(), self.used);
        sparse_mul(mass, w, &mut self.scratch);
        let before = crate::linalg::dot(w, &self.scratch).max(0.0).sqrt();
        if self.coef.nrows() < m {
            self.coef
                .resize_with(m.max(2 * self.coef.nrows()), 1, |_, _| 0.0);
        }
        for _ in 0..2 {
            let mut c = self.coef.as_mut().submatrix_mut(0, 0, m, 1);
            let wm = MatRef::from_column_major_slice(w, n, 1);
            matmul(
                c.as_mut(),
                Accum::Replace,
                self.mv.subcols(0, m).transpose(),
                wm,
                1.0,
                Par::Seq,
            );
            let wm = MatMut::from_column_major_slice_mut(w, n, 1);
            matmul(
                wm,
                Accum::Add,
                self.v.subcols(0, m),
                c.as_ref(),
                -1.0,
                Par::Seq,
            );
        }
        sparse_mul(mass, w, &mut self.scratch);
        let beta = crate::linalg::dot(w, &self.scratch).max(0.0).sqrt();
        if beta.is_nan() || beta <= 1e-10 * before {
            self.broke = true;
            return Some(false);
        }
        self.broke = false;
        if m == self.v.ncols() {
            let cap = (2 * m).min(n).max(m + 1);
            for a in [&mut self.v, &mut self.mv, &mut self.s] {
                a.resize_with(n, cap, |_, _| 0.0);
            }
        }
        for (x, y) in col_mut(&mut self.v, m).iter_mut().zip(w.iter()) {
            *x = y / beta;
        }
        for (x, y) in col_mut(&mut self.mv, m).iter_mut().zip(&self.scratch) {
            *x = y / beta;
        }
        let (mv, s) = (&self.mv, &mut self.s);
        col_mut(s, m).copy_from_slice(col(mv, m));
        llt.solve_in_place(s.col_mut(m).as_mat_mut());
        if !col(&self.s, m).iter().all(|x| x.is_finite()) {
            return None;
        }
        self.used += 1;
        Some(true)
    }

    /// Grows T to the columns so far: T_ij = ½ (mv_iᵀ s_j + mv_jᵀ s_i) for the new j.
    fn grow_t(&mut self) {
        let (m, d) = (self.used, self.t_done);
        if m == d {
            return;
        }
        let mut t = Mat::zeros(m, m);
        t.as_mut()
            .submatrix_mut(0, 0, d, d)
            .copy_from(self.t.as_ref());
        let (mv, s) = (self.mv.subcols(0, m), self.s.subcols(0, m));
        let a = mv.transpose() * s.subcols(d, m - d); // m × new
        let b = mv.subcols(d, m - d).transpose() * s; // new × m
        for j in d..m {
            for i in 0..m {
                let v = 0.5 * (a[(i, j - d)] + b[(j - d, i)]);
                t[(i, j)] = v;
                t[(j, i)] = v;
            }
        }
        self.t = t;
        self.t_done = m;
    }

    /// The `count` lowest Ritz pairs and their worst relative residual (`exact`: the space is
    /// the whole space, so they are the eigenpairs). Rayleigh–Ritz on the operator,
    /// T = (MV)ᵀ K⁻¹ M V (θ = 1/λ, its norm 1/λ_min), not on K, whose norm (the stiffest FE
    /// mode) would cost the low modes their digits; the residual of a pair is the backward
    /// error ‖K⁻¹M x − θ x‖_M / θ_max. `None` when T has no `count` positive eigenvalues.
    fn ritz(
        &mut self,
        count: usize,
        exact: bool,
        mass: SparseColMatRef<'_, usize, f64>,
    ) -> Option<SymmetricModes> {
        self.grow_t();
        let (n, m) = (self.v.nrows(), self.used);
        let eig = self.t.self_adjoint_eigen(Side::Lower).ok()?;
        let (theta, u) = (eig.S().column_vector(), eig.U());
        // Largest θ first.
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| theta[b].total_cmp(&theta[a]));
        let order = &order[..count.min(m)];
        if order.len() < count || order.iter().any(|&o| theta[o].is_nan() || theta[o] <= 0.0) {
            return None;
        }
        let y = Mat::from_fn(m, count, |i, c| u[(i, order[c])]);
        let mut vectors = self.v.subcols(0, m) * &y;
        let sy = self.s.subcols(0, m) * &y;
        let mut r = vec![0.0; n];
        let mut residual = 0.0f64;
        let mut values = Vec::with_capacity(count);
        for (c, &o) in order.iter().enumerate() {
            let th = theta[o];
            let x = col_mut(&mut vectors, c);
            for ((ri, si), xi) in r.iter_mut().zip(col(&sy, c)).zip(x.iter()) {
                *ri = si - th * xi;
            }
            sparse_mul(mass, &r, &mut self.scratch);
            let res = crate::linalg::dot(&r, &self.scratch).max(0.0).sqrt() / theta[order[0]];
            residual = residual.max(if res.is_nan() { f64::INFINITY } else { res });
            let big = (0..n).fold(0usize, |b, i| if x[i].abs() > x[b].abs() { i } else { b });
            if x[big] < 0.0 {
                x.iter_mut().for_each(|v| *v = -*v);
            }
            values.push(1.0 / th);
        }
        Some(SymmetricModes {
            values,
            vectors,
            krylov: m,
            residual: if exact { 0.0 } else { residual },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    /// The fixed–fixed string of n masses m on springs k: λ_j = (2k/m)(1 − cos(jπ/(n+1)))
    /// exactly (Strang, *Linear Algebra*, §8.1), every one of them simple.
    type Entries = Vec<Triplet<usize, usize, f64>>;

    /// K and M of n masses m on springs k between fixed ends, the i-th diagonal of K scaled
    /// by 1 + grade·i.
    fn string(n: usize, k: f64, m: f64, grade: f64) -> (Entries, Entries) {
        let mut kt = Vec::new();
        let mut mt = Vec::new();
        for i in 0..n {
            kt.push(Triplet::new(i, i, 2.0 * k * (1.0 + grade * i as f64)));
            mt.push(Triplet::new(i, i, m));
            if i + 1 < n {
                kt.push(Triplet::new(i, i + 1, -k));
                kt.push(Triplet::new(i + 1, i, -k));
            }
        }
        (kt, mt)
    }

    fn sparse(n: usize, t: &[Triplet<usize, usize, f64>]) -> SparseColMat<usize, f64> {
        SparseColMat::try_new_from_triplets(n, n, t).unwrap()
    }

    #[test]
    fn lowest_modes_of_the_fixed_string_are_its_closed_form() {
        let (n, k, m) = (400usize, 3.0e4, 0.5);
        let (kt, mt) = string(n, k, m, 0.0);
        let (ks, ms) = (sparse(n, &kt), sparse(n, &mt));
        let modes = lowest_modes(ks.as_ref(), ms.as_ref(), 6).unwrap();
        for (j, l) in modes.values.iter().enumerate() {
            let exact = 2.0 * k / m
                * (1.0 - ((j + 1) as f64 * std::f64::consts::PI / (n + 1) as f64).cos());
            assert!((l / exact - 1.0).abs() < 1e-11, "mode {j}: {l} vs {exact}");
        }
        // M-orthonormal vectors.
        for a in 0..6 {
            for b in 0..6 {
                let d: f64 = (0..n)
                    .map(|i| m * modes.vectors[(i, a)] * modes.vectors[(i, b)])
                    .sum();
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-10, "({a}, {b}): {d}");
            }
        }
        assert!(modes.krylov < n / 4, "Krylov {}", modes.krylov);
        // A free string (no end springs: K singular) is refused.
        let free: Vec<_> = kt
            .iter()
            .map(|t| {
                let end = (t.row == 0 && t.col == 0) || (t.row == n - 1 && t.col == n - 1);
                Triplet::new(t.row, t.col, if end { k } else { t.val })
            })
            .collect();
        let kf = sparse(n, &free);
        assert!(lowest_modes(kf.as_ref(), ms.as_ref(), 3).is_err());
        // Two identical strings side by side: every eigenvalue double, both copies found.
        let twice = |t: &[Triplet<usize, usize, f64>]| -> Entries {
            t.iter()
                .flat_map(|e| [*e, Triplet::new(e.row + n, e.col + n, e.val)])
                .collect()
        };
        let (k2, m2) = (sparse(2 * n, &twice(&kt)), sparse(2 * n, &twice(&mt)));
        let pairs = lowest_modes(k2.as_ref(), m2.as_ref(), 6).unwrap();
        for (j, l) in pairs.values.iter().enumerate() {
            let exact = modes.values[j / 2];
            assert!((l / exact - 1.0).abs() < 1e-11, "copy {j}: {l} vs {exact}");
        }
    }

    /// A graded string (diagonal 2k(1 + i/100)) against faer's dense symmetric eigenvalues:
    /// a few modes from a small space, and the whole space (count near n), to 1e-12.
    #[test]
    fn lowest_modes_equal_the_dense_eigenvalues_up_to_the_whole_space() {
        let (n, k, m) = (50usize, 3.0e4, 0.5);
        let (kt, mt) = string(n, k, m, 0.01);
        let (ks, ms) = (sparse(n, &kt), sparse(n, &mt));
        let ev = ks.to_dense().self_adjoint_eigenvalues(Side::Lower).unwrap();
        for count in [5, 20, 40] {
            let modes = lowest_modes(ks.as_ref(), ms.as_ref(), count).unwrap();
            for j in 0..count {
                let e = (modes.values[j] / (ev[j] / m) - 1.0).abs();
                assert!(e < 1e-12, "count {count}, mode {j}: {e:e}");
            }
        }
    }
}
