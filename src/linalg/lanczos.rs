//! The lowest eigenpairs of the symmetric pencil K x = λ M x (K positive definite, M positive
//! definite, both sparse): Lanczos on the operator K⁻¹M in the M inner product (shift-invert
//! at σ = 0, Ericsson & Ruhe 1980), with full reorthogonalisation (two classical Gram–Schmidt
//! passes, Parlett 1980 §13-4), one sparse Cholesky factor of K for every solve, and
//! Rayleigh–Ritz on the operator in the M-orthonormal Krylov basis V:
//! (MV)ᵀ K⁻¹ M V y = θ y, λ = 1/θ, x = V y (on the operator, whose norm is 1/λ_min: K's own
//! norm, the stiffest FE mode, ~1e19 on a rotor with short elements, would leave the low
//! modes only a few digits). A Ritz pair has converged when ‖K⁻¹M x − θ x‖_M ≤ 1e-10 θ (its
//! eigenvalue is then good to ~1e-20 relative to the gap, Parlett §11-5); the space grows by
//! 8 vectors until the `count` lowest have, or it is the whole space (then the pairs are
//! exact to rounding).

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::SparseColMatRef;
use faer::{Mat, Side};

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
}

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
        });
    }
    let mut space = Krylov::new(n, (2 * count + 8).min(n));
    let mut w = vec![0.0; n];
    let mut target = (2 * count + 8).min(n);
    let (mut seed, mut breakdowns) = (0usize, 0usize);
    loop {
        while space.len() < target {
            // The next direction: K⁻¹ M v_j, or a fresh start (first, or after a breakdown).
            if space.len() < BLOCK || space.broke {
                start_vector(seed, &mut w);
                seed += 1;
            } else {
                let j = space.len() - BLOCK;
                w.iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v = space.s[(i, j)]);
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
        if let Some(modes) = space.ritz(count, space.len() == n, mass) {
            // A rounding-level eigenvalue is a rigid-body motion K's factor did not catch.
            let (tk, tm) = (trace(stiffness), trace(mass));
            let lowest = modes.values[0];
            if lowest.is_nan() || lowest <= 1e-12 * tk / tm {
                return Err(LanczosError::NotPositiveDefinite);
            }
            return Ok(modes);
        }
        if space.len() == n {
            return Err(LanczosError::NoConvergence);
        }
        target = (target + 8).min(n);
    }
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

/// The M-orthonormal basis V with M V and S = K⁻¹ M V kept beside it.
struct Krylov {
    v: Mat<f64>,
    mv: Mat<f64>,
    s: Mat<f64>,
    used: usize,
    /// Whether the last push broke down (its vector lay in the space already).
    broke: bool,
    scratch: Vec<f64>,
    col: Mat<f64>,
}

impl Krylov {
    fn new(n: usize, cap: usize) -> Self {
        Krylov {
            v: Mat::zeros(n, cap),
            mv: Mat::zeros(n, cap),
            s: Mat::zeros(n, cap),
            used: 0,
            broke: false,
            scratch: vec![0.0; n],
            col: Mat::zeros(n, 1),
        }
    }

    fn len(&self) -> usize {
        self.used
    }

    /// M-orthogonalises `w` against the basis (twice) and appends it with its K⁻¹ M v;
    /// `Some(false)` (nothing appended) when it lies in the space to rounding, `None` when
    /// the solve is not finite.
    fn push(
        &mut self,
        w: &mut [f64],
        llt: &Llt<usize, f64>,
        mass: SparseColMatRef<'_, usize, f64>,
    ) -> Option<bool> {
        let n = w.len();
        sparse_mul(mass, w, &mut self.scratch);
        let before = crate::linalg::dot(w, &self.scratch).max(0.0).sqrt();
        for _ in 0..2 {
            for j in 0..self.used {
                let c: f64 = (0..n).map(|i| self.mv[(i, j)] * w[i]).sum();
                for i in 0..n {
                    w[i] -= c * self.v[(i, j)];
                }
            }
        }
        sparse_mul(mass, w, &mut self.scratch);
        let beta = crate::linalg::dot(w, &self.scratch).max(0.0).sqrt();
        if beta.is_nan() || beta <= 1e-10 * before {
            self.broke = true;
            return Some(false);
        }
        self.broke = false;
        if self.used == self.v.ncols() {
            let cap = (2 * self.used).min(n).max(self.used + 1);
            for m in [&mut self.v, &mut self.mv, &mut self.s] {
                m.resize_with(n, cap, |_, _| 0.0);
            }
        }
        let j = self.used;
        for i in 0..n {
            self.v[(i, j)] = w[i] / beta;
            self.mv[(i, j)] = self.scratch[i] / beta;
            self.col[(i, 0)] = self.mv[(i, j)];
        }
        llt.solve_in_place(self.col.as_mut());
        for i in 0..n {
            self.s[(i, j)] = self.col[(i, 0)];
        }
        if !(0..n).all(|i| self.s[(i, j)].is_finite()) {
            return None;
        }
        self.used += 1;
        Some(true)
    }

    /// The `count` lowest Ritz pairs if they have converged (`exact`: the space is the whole
    /// space, so they are the eigenpairs). Rayleigh–Ritz on the operator, T = (MV)ᵀ K⁻¹ M V
    /// (θ = 1/λ, its norm 1/λ_min), not on K, whose norm (the stiffest FE mode) would cost
    /// the low modes their digits; a pair has converged when ‖K⁻¹M x − θ x‖_M ≤ 1e-10 θ.
    fn ritz(
        &mut self,
        count: usize,
        exact: bool,
        mass: SparseColMatRef<'_, usize, f64>,
    ) -> Option<SymmetricModes> {
        let (n, m) = (self.v.nrows(), self.used);
        let v = self.v.subcols(0, m);
        let (mv, s) = (self.mv.subcols(0, m), self.s.subcols(0, m));
        let t = mv.transpose() * s;
        let t = Mat::from_fn(m, m, |i, j| 0.5 * (t[(i, j)] + t[(j, i)]));
        let eig = t.self_adjoint_eigen(Side::Lower).ok()?;
        let (theta, u) = (eig.S().column_vector(), eig.U());
        // Largest θ first.
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| theta[b].total_cmp(&theta[a]));
        let mut values = Vec::with_capacity(count);
        let mut vectors = Mat::zeros(n, count);
        let mut r = vec![0.0; n];
        for (c, &o) in order.iter().take(count).enumerate() {
            let th = theta[o];
            if th.is_nan() || th <= 0.0 {
                return None;
            }
            let y = u.col(o);
            let x = v * y;
            let sx = s * y;
            for i in 0..n {
                r[i] = sx[i] - th * x[i];
            }
            sparse_mul(mass, &r, &mut self.scratch);
            let res = crate::linalg::dot(&r, &self.scratch).max(0.0).sqrt();
            if !exact && (res.is_nan() || res > 1e-10 * th) {
                return None;
            }
            let big = (0..n).fold(0usize, |b, i| if x[i].abs() > x[b].abs() { i } else { b });
            let sign = if x[big] < 0.0 { -1.0 } else { 1.0 };
            for i in 0..n {
                vectors[(i, c)] = sign * x[i];
            }
            values.push(1.0 / th);
        }
        Some(SymmetricModes {
            values,
            vectors,
            krylov: m,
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
