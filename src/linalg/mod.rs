//! The linear algebra whirl shares, on faer: a reusable LU with partial pivoting (factor once,
//! solve many right-hand sides, sign of the determinant for bifurcation tests) and the
//! eigenvalues of a general real matrix ([`hessenberg`]: the reduction and the Francis QR);
//! [`arnoldi`]: shift-invert Arnoldi behind an `Operator` trait (the sparse state form's
//! eigenvalues nearest a shift, and the Hill operators of `harmonic::hill_krylov`);
//! [`lanczos`]: the lowest modes of a sparse symmetric pencil (Craig–Bampton's fixed-interface
//! modes, modal truncation).

pub mod arnoldi;
pub mod hessenberg;
pub mod lanczos;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Mat, MatMut, MatRef, Par};

/// Complex number used for eigenvalues and Floquet multipliers.
pub type C64 = faer::complex::Complex<f64>;

/// Make faer single-threaded: on two cores its threads lose to rayon across sweep points.
pub fn init_single_threaded() {
    faer::set_global_parallelism(Par::Seq);
}

/// A dense LU factorisation P A = L U whose storage is reused across factorisations of
/// matrices of the same size (Newton iterations, continuation steps).
pub struct Lu {
    lu: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    transpositions: usize,
    stack: MemBuffer,
}

impl Lu {
    /// Storage for `n × n` factorisations.
    pub fn new(n: usize) -> Self {
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq))
            .or(solve::solve_transpose_in_place_scratch::<usize, f64>(
                n,
                1,
                Par::Seq,
            ));
        Lu {
            lu: Mat::zeros(n, n),
            perm: vec![0; n],
            perm_inv: vec![0; n],
            transpositions: 0,
            stack: MemBuffer::new(req),
        }
    }

    /// Dimension of the factorised matrix.
    pub fn dim(&self) -> usize {
        self.lu.nrows()
    }

    /// Factorises `a` (copied into the internal storage).
    pub fn factor(&mut self, a: MatRef<'_, f64>) {
        self.lu.copy_from(a);
        self.factor_stored();
    }

    /// Mutable access to the storage, to assemble a matrix in place before [`Lu::factor_stored`].
    pub fn storage_mut(&mut self) -> MatMut<'_, f64> {
        self.lu.as_mut()
    }

    /// Factorises the matrix currently held in the storage.
    pub fn factor_stored(&mut self) {
        let (info, _) = factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.stack),
            Default::default(),
        );
        self.transpositions = info.transposition_count;
    }

    /// Solves A x = b in place (`b` becomes x).
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        solve::solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
    }

    /// Solves Aᵀ x = b in place.
    pub fn solve_transpose_in_place(&mut self, b: &mut [f64]) {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        solve::solve_transpose_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
    }

    /// Sign of det A (−1, 0 or +1), from the diagonal of U and the pivot parity.
    pub fn det_sign(&self) -> f64 {
        let mut s = if self.transpositions.is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        for i in 0..self.dim() {
            let d = self.lu[(i, i)];
            if d == 0.0 {
                return 0.0;
            }
            if d < 0.0 {
                s = -s;
            }
        }
        s
    }

    /// ln |det A| (−∞ for a singular matrix).
    pub fn log_abs_det(&self) -> f64 {
        (0..self.dim()).map(|i| self.lu[(i, i)].abs().ln()).sum()
    }

    /// Smallest |U_ii| relative to the largest: a cheap singularity indicator.
    pub fn pivot_ratio(&self) -> f64 {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..self.dim() {
            let d = self.lu[(i, i)].abs();
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if hi == 0.0 {
            0.0
        } else {
            lo / hi
        }
    }
}

/// Eigenvalues of a general real square matrix: balanced, reduced to Hessenberg form and
/// iterated by the Francis double-shift QR without vectors ([`hessenberg`]; EISPACK's `orthes`
/// and `hqr`: no Schur vectors; on the Duffing FRF's 30 × 30 Hill matrices about a quarter less
/// time than nalgebra's Schur form with its vectors). Should that not converge (30 n
/// iterations), nalgebra's real Schur form with an iteration cap (100 n sweeps), then faer's.
/// faer comes last because its QR in 0.24 never returns on some exactly structured matrices
/// (observed on the state matrix of an isotropic 20-element two-disk rotor at rest, 168
/// states).
///
/// `None` for a matrix with a NaN or infinite entry (faer's solver asserts on one, and the
/// balancing would never end on an infinite row sum) and when no iteration converges.
/// A matrix whose largest entry is beyond [`EIGEN_SCALE_LIMIT`] (or below its inverse) is first
/// scaled by a power of two, exactly, so that the QR's norms and shifts cannot overflow, and the
/// eigenvalues are scaled back (they may then overflow to infinity: callers check).
pub fn eigenvalues(a: MatRef<'_, f64>) -> Option<Vec<C64>> {
    let n = a.nrows();
    let big = max_abs_finite(a)?;
    let scale = power_of_two_scale(big);
    let back = |z: C64| C64::new(z.re / scale, z.im / scale);
    let balanced = || {
        let mut m: Vec<f64> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .map(|(i, j)| a[(i, j)] * scale)
            .collect();
        balance(&mut m, n);
        m
    };
    let mut m = balanced();
    let mut work = Vec::new();
    hessenberg::reduce_to_hessenberg(&mut m, n, &mut work);
    let h = MatRef::from_column_major_slice(&m, n, n);
    if let Some(ev) = hessenberg::hessenberg_qr(h, &mut work) {
        return Some(ev.into_iter().map(back).collect());
    }
    let m = nalgebra::DMatrix::from_column_slice(n, n, &balanced());
    if let Some(schur) = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 100 * n.max(1)) {
        let ev = schur.complex_eigenvalues();
        return Some(ev.iter().map(|z| back(C64::new(z.re, z.im))).collect());
    }
    let scaled = Mat::from_fn(n, a.ncols(), |i, j| a[(i, j)] * scale);
    let ev = scaled.eigenvalues().ok()?;
    Some(ev.into_iter().map(back).collect())
}

/// Beyond this largest |entry| (or below its inverse) [`eigenvalues`] scales the matrix first:
/// 2^500 ≈ 3e150, far from any physical model's entries and from overflow in squares.
pub const EIGEN_SCALE_LIMIT: f64 = 3.273390607896142e150;

/// Whether every entry of `a` is finite.
pub fn all_finite(a: MatRef<'_, f64>) -> bool {
    max_abs_finite(a).is_some()
}

/// The largest |entry| of `a`, `None` if an entry is NaN or infinite.
fn max_abs_finite<T: AbsLike>(a: MatRef<'_, T>) -> Option<f64> {
    let mut big = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)].abs_like();
            if !v.is_finite() {
                return None;
            }
            big = big.max(v);
        }
    }
    Some(big)
}

/// |z| up to a factor √2 for the entry types of [`eigenvalues`] and [`complex_eigenvalues`]
/// (NaN when any part is NaN or infinite).
trait AbsLike {
    fn abs_like(&self) -> f64;
}

impl AbsLike for f64 {
    fn abs_like(&self) -> f64 {
        self.abs()
    }
}

impl AbsLike for C64 {
    fn abs_like(&self) -> f64 {
        if self.re.is_finite() && self.im.is_finite() {
            self.re.abs().max(self.im.abs())
        } else {
            f64::NAN
        }
    }
}

/// 1, or (for `big` beyond [`EIGEN_SCALE_LIMIT`] or below its inverse, not zero) the power of
/// two that brings `big` to about 1: multiplying by it, and dividing back, is exact.
fn power_of_two_scale(big: f64) -> f64 {
    if big == 0.0 || (1.0 / EIGEN_SCALE_LIMIT..=EIGEN_SCALE_LIMIT).contains(&big) {
        return 1.0;
    }
    let e = (big.log2().round() as i32).clamp(-1000, 1000);
    2f64.powi(-e)
}

/// Every eigenvalue of a complex square matrix by nalgebra's complex Schur form, the QR
/// iteration capped at 100 n sweeps (so it cannot hang); `None` if it does not converge.
/// `None` for a non-finite entry; scaled as [`eigenvalues`] when its entries are extreme.
pub fn complex_eigenvalues(a: MatRef<'_, C64>) -> Option<Vec<C64>> {
    let n = a.nrows();
    let scale = power_of_two_scale(max_abs_finite(a)?);
    let m = nalgebra::DMatrix::from_fn(n, a.ncols(), |i, j| {
        let z = a[(i, j)];
        nalgebra::Complex::new(z.re * scale, z.im * scale)
    });
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 100 * n.max(1))?;
    let ev = schur.eigenvalues()?;
    Some(
        ev.iter()
            .map(|z| C64::new(z.re / scale, z.im / scale))
            .collect(),
    )
}

/// Balances `m` in place by a diagonal similarity D⁻¹ M D with powers of two (exact in floating
/// point, eigenvalues unchanged), so that each row and its column have comparable 1-norms
/// (Parlett & Reinsch, *Balancing a matrix for calculation of eigenvalues and eigenvectors*,
/// Numer. Math. 13, 1969; LAPACK's dgebal without the permutations): the QR algorithm's
/// errors are relative to the balanced norm, which keeps the small eigenvalues of stiff FE
/// models (penalty bearings) accurate. `m` is n×n, column-major.
fn balance(m: &mut [f64], n: usize) {
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += m[i * n + j].abs();
                    r += m[j * n + i].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut c2, mut r2) = (c, r);
            while c2 < r2 / 2.0 {
                c2 *= 2.0;
                r2 /= 2.0;
                f *= 2.0;
            }
            while c2 >= r2 * 2.0 {
                c2 /= 2.0;
                r2 *= 2.0;
                f /= 2.0;
            }
            if (c2 + r2) < 0.95 * s {
                done = false;
                for j in 0..n {
                    m[j * n + i] /= f;
                    m[i * n + j] *= f;
                }
            }
        }
    }
}

/// The non-zeros of a dense matrix by columns (compressed sparse columns), refilled in place:
/// products with a banded FE matrix cost its O(nnz), not O(n²), and the storage is reused
/// when a speed-dependent matrix is re-read.
#[derive(Clone, Debug, Default)]
pub struct Columns {
    start: Vec<usize>,
    row: Vec<usize>,
    val: Vec<f64>,
}

impl Columns {
    /// Re-reads the non-zeros of `m` (column-major scan).
    pub fn fill_from(&mut self, m: MatRef<'_, f64>) {
        self.start.clear();
        self.row.clear();
        self.val.clear();
        self.start.push(0);
        for j in 0..m.ncols() {
            let col = m.col(j);
            for i in 0..m.nrows() {
                let v = col[i];
                if v != 0.0 {
                    self.row.push(i);
                    self.val.push(v);
                }
            }
            self.start.push(self.row.len());
        }
    }

    /// Takes the pattern (column starts, row indices) of a sparse matrix; the values are
    /// then written through [`Columns::values_mut`].
    pub fn set_pattern(&mut self, start: &[usize], row: &[usize]) {
        self.start.clear();
        self.start.extend_from_slice(start);
        self.row.clear();
        self.row.extend_from_slice(row);
        self.val.resize(row.len(), 0.0);
    }

    /// The values, in pattern order.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.val
    }

    /// out += s · A x.
    pub fn mul_add(&self, s: f64, x: &[f64], out: &mut [f64]) {
        for (j, w) in self.start.windows(2).enumerate() {
            let xj = s * x[j];
            if xj == 0.0 {
                continue;
            }
            for p in w[0]..w[1] {
                out[self.row[p]] += self.val[p] * xj;
            }
        }
    }

    /// out += s · A (dense, same size).
    pub fn add_scaled_to(&self, s: f64, mut out: MatMut<'_, f64>) {
        for (j, w) in self.start.windows(2).enumerate() {
            for p in w[0]..w[1] {
                out[(self.row[p], j)] += s * self.val[p];
            }
        }
    }
}

/// Infinity norm of a vector.
pub fn norm_inf(v: &[f64]) -> f64 {
    // NaN propagates (f64::max would drop it and call a NaN vector small).
    v.iter().fold(0.0, |m: f64, x| {
        let a = x.abs();
        if a > m || a.is_nan() {
            a
        } else {
            m
        }
    })
}

/// Euclidean norm of a vector.
pub fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Dot product with eight independent partial sums (vectorises; a different summation order
/// than [`dot`]).
pub fn dot_unrolled(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (ca, cb) = (a[..n].chunks_exact(8), b[..n].chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut acc = [0.0f64; 8];
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Products and scaled sums through the column store equal the dense ones.
    #[test]
    fn columns_match_dense_products() {
        let a = Mat::from_fn(3, 3, |i, j| {
            [[1.0, 0.0, 2.0], [0.0, 0.0, -1.0], [4.0, 0.0, 0.5]][i][j]
        });
        let mut c = Columns::default();
        c.fill_from(a.as_ref());
        let x = [1.0, 2.0, -3.0];
        let mut y = [1.0; 3];
        c.mul_add(2.0, &x, &mut y);
        for i in 0..3 {
            let d: f64 = (0..3).map(|j| a[(i, j)] * x[j]).sum();
            assert_eq!(y[i], 1.0 + 2.0 * d);
        }
        let mut m = Mat::<f64>::identity(3, 3);
        c.add_scaled_to(-1.0, m.as_mut());
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 } - a[(i, j)];
                assert_eq!(m[(i, j)], e);
            }
        }
    }

    #[test]
    fn lu_solves_and_signs() {
        // A with det = -2 (hand computed): [[0,1],[2,3]] → det = 0*3 - 1*2 = -2.
        let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [2.0, 3.0]][i][j]);
        let mut lu = Lu::new(2);
        lu.factor(a.as_ref());
        assert_eq!(lu.det_sign(), -1.0);
        let mut b = [1.0, 5.0];
        lu.solve_in_place(&mut b);
        // x = [1, 1]: 0+1 = 1, 2+3 = 5.
        assert!((b[0] - 1.0).abs() < 1e-14 && (b[1] - 1.0).abs() < 1e-14);
        let mut c = [2.0, 4.0];
        lu.solve_transpose_in_place(&mut c);
        // Aᵀ = [[0,2],[1,3]]: 2 y = 2 → y=1; x + 3 = 4 → x = 1.
        assert!((c[0] - 1.0).abs() < 1e-14 && (c[1] - 1.0).abs() < 1e-14);
    }
}
