//! Shift-invert Arnoldi for the eigenvalues of M q̈ + C q̇ + K q = 0 nearest a real shift σ:
//! the Krylov space of the operator (A − σI)⁻¹ of the state form ẋ = A x, x = (q, q̇), applied
//! with one sparse LU of K + σC + σ²M (factored once; its symbolic analysis follows the
//! non-zeros of the three matrices):
//!
//! (A − σI) y = x ⇔ (K + σC + σ²M) y₁ = −M x₂ − (C + σM) x₁,  y₂ = x₁ + σ y₁,
//!
//! iterated on the balanced state (q, q̇ / s), s = √(tr K / tr M), so that the velocity part
//! (≈ |λ| times the displacement) does not dominate the Ritz residual. The shift is slightly
//! negative: −1e-4 s, at most a quarter of the lowest natural frequency.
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

use crate::fe::SparseMatrices;
use crate::linalg::hessenberg::{hessenberg_eigenvalues, HessInverse};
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
    /// The pattern, its symbolic LU analysis (done once, whatever the shifts) and the
    /// workspace; [`ShiftInvert::shift`] then factors.
    fn analyse(a: &SparseMatrices) -> Option<Self> {
        let n = a.order();
        let (sym, m) = a.mass.parts();
        assert!(
            a.damping.symbolic().row_idx() == sym.row_idx()
                && a.stiffness.symbolic().row_idx() == sym.row_idx()
                && a.damping.symbolic().col_ptr() == sym.col_ptr()
                && a.stiffness.symbolic().col_ptr() == sym.col_ptr(),
            "M, C and K on one pattern"
        );
        let (col_ptr, row_idx) = (sym.col_ptr().to_vec(), sym.row_idx().to_vec());
        let symbolic =
            factorize_symbolic_lu(sym_of(&col_ptr, &row_idx, n), LuSymbolicParams::default())
                .ok()?;
        let req = symbolic
            .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        Some(ShiftInvert {
            n,
            sigma: 0.0,
            scale: 1.0,
            col_ptr,
            row_idx,
            m_val: m.to_vec(),
            c_val: vec![0.0; m.len()],
            symbolic,
            numeric: NumericLu::new(),
            stack: MemBuffer::new(req),
            r: vec![0.0; n],
        })
    }

    /// Factors K + σC + σ²M (the symbolic analysis reused); false if it is singular to
    /// working precision.
    fn shift(&mut self, a: &SparseMatrices, sigma: f64) -> bool {
        let n = self.n;
        let (m, c, k) = (a.mass.val(), a.damping.val(), a.stiffness.val());
        self.sigma = sigma;
        for (cv, (c, m)) in self.c_val.iter_mut().zip(c.iter().zip(m)) {
            *cv = c + sigma * m;
        }
        let a_val: Vec<f64> = (0..m.len())
            .map(|p| k[p] + sigma * c[p] + sigma * sigma * m[p])
            .collect();
        if !a_val.iter().all(|x| x.is_finite()) {
            return false;
        }
        let matrix = SparseColMatRef::new(sym_of(&self.col_ptr, &self.row_idx, n), &a_val);
        if self
            .symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                matrix,
                Par::Seq,
                MemStack::new(&mut self.stack),
                Default::default(),
            )
            .is_err()
        {
            return false;
        }
        // Singularity check: one solve must reproduce its right-hand side.
        let b: Vec<f64> = (0..n).map(|i| 1.0 + 1.0 / (1.0 + i as f64)).collect();
        self.r.copy_from_slice(&b);
        self.solve();
        let mut ax = vec![0.0; n];
        for j in 0..n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                ax[self.row_idx[p]] += a_val[p] * self.r[j];
            }
        }
        let scale = a_val.iter().fold(0.0f64, |s, x| s.max(x.abs()))
            * self.r.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let worst = (0..n).fold(0.0f64, |w, i| w.max((ax[i] - b[i]).abs()));
        !(worst.is_nan() || worst > 1e-10 * scale.max(f64::MIN_POSITIVE))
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

    /// An estimate of the lowest natural frequency [rad/s] from two steps of inverse iteration
    /// on K⁻¹M (the operator at σ = 0, C left out): ω² ≈ xᵀMx / xᵀMy, x = K⁻¹M1, y = K⁻¹Mx;
    /// `None` if it is not a positive finite number.
    fn lowest_frequency(&mut self) -> Option<f64> {
        let n = self.n;
        let (mut x, mut mx) = (vec![1.0; n], vec![0.0; n]);
        for step in 0..2 {
            self.mass_times(&x, &mut mx);
            self.r.copy_from_slice(&mx);
            self.solve();
            if step == 0 {
                x.copy_from_slice(&self.r);
            }
        }
        // x = K⁻¹M1, mx = Mx, r = K⁻¹Mx.
        let xmx: f64 = x.iter().zip(&mx).map(|(a, b)| a * b).sum();
        let xmy: f64 = self.r.iter().zip(&mx).map(|(a, b)| a * b).sum();
        let w = (xmx / xmy).abs().sqrt();
        (w.is_finite() && w > 0.0).then_some(w)
    }

    /// out = M x.
    fn mass_times(&self, x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                out[self.row_idx[p]] += self.m_val[p] * x[j];
            }
        }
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
    /// The shift σ [rad/s]; `None`: the default (see [`eigenpairs`]).
    pub shift: Option<f64>,
}

impl ArnoldiOptions {
    /// The default sizes for `count` wanted pairs (2·count Ritz values): 4·count + 8 first,
    /// then 8 more at a time (on ROSS's compressor, 12 pairs converge at 56–64 vectors).
    pub fn for_count(count: usize) -> Self {
        ArnoldiOptions {
            start_size: 4 * count + 8,
            step: 8,
            shift: None,
        }
    }
}

/// The `count` eigenpairs of M q̈ + C q̇ + K q = 0 with Im λ > 0 nearest zero, by shift-invert
/// Arnoldi on the state scaled to x = (q, q̇ / s), which balances the displacement and velocity
/// parts of the Ritz residual, s = √(tr K / tr M). The shift is a small negative σ = −1e-4 s (a
/// free rotor's singular K does no harm), capped at a quarter of the lowest natural frequency
/// estimated by inverse iteration (s grows as h⁻² on fine meshes, where −1e-4 s would lie
/// beyond the wanted modes and Arnoldi would crawl). `None` if K + σC + σ²M is singular or the pairs do
/// not converge in the whole state space.
pub fn eigenpairs(
    a: &SparseMatrices,
    count: usize,
    options: &ArnoldiOptions,
) -> Option<Eigenpairs> {
    run(a, count, options, false)
}

/// The `count` eigenvalues of M q̈ + C q̇ + K q = 0 nearest zero with Im λ ≥ 0 (the real ones
/// included, a complex pair counted once), converged as in [`eigenpairs`]; no vectors.
pub fn eigenvalues_nearest_zero(
    a: &SparseMatrices,
    count: usize,
    options: &ArnoldiOptions,
) -> Option<Vec<C64>> {
    run(a, count, options, true).map(|e| e.pairs.into_iter().map(|p| p.0).collect())
}

fn run(
    a: &SparseMatrices,
    count: usize,
    options: &ArnoldiOptions,
    spectrum: bool,
) -> Option<Eigenpairs> {
    let n = a.order();
    // σ = −1e-4 s_trace (a free rotor's singular K does no harm there), but never beyond a
    // quarter of the lowest frequency, estimated by inverse iteration at σ = 0 when K can be
    // factored: s_trace grows as h⁻² and on a fine mesh would put σ past the wanted modes. A
    // rounding-level estimate (a rigid-body mode: √(ε ‖K‖/‖M‖) ≈ 1e-8 s_trace) is no bound.
    let trace = trace_scale(a);
    let mut op = ShiftInvert::analyse(a)?;
    let sigma = options.shift.unwrap_or_else(|| {
        let lowest = (op.shift(a, 0.0))
            .then(|| op.lowest_frequency())
            .flatten()
            .filter(|&w| w > 1e-7 * trace);
        -(1e-4 * trace).min(lowest.map_or(f64::INFINITY, |w| 0.25 * w))
    });
    if !op.shift(a, sigma) {
        return None;
    }
    op.scale = trace;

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

/// √(tr K / tr M) [rad/s]: a frequency scale of the whole spectrum (between the lowest and the
/// highest modes; near the highest on a fine mesh, where tr K grows as h⁻⁴).
fn trace_scale(a: &SparseMatrices) -> f64 {
    let (tr_m, tr_k) = a.abs_traces();
    (tr_k / tr_m.max(f64::MIN_POSITIVE)).sqrt().max(1e-3)
}

/// Whether a Ritz value has converged: its residual β |e_mᵀ s| ≤ tol |θ|, s the Ritz vector of
/// H_m (inverse iteration, O(m²) per value).
pub(crate) struct RitzTest {
    iter: HessInverse,
    beta: f64,
    m: usize,
}

impl RitzTest {
    /// `None` when the Ritz vector cannot be formed.
    pub(crate) fn converged(&mut self, theta: C64, tol: f64) -> Option<bool> {
        self.vector(theta, tol).map(|(c, _)| c)
    }

    /// Whether θ has converged, and its Ritz vector s of H_m.
    pub(crate) fn vector(&mut self, theta: C64, tol: f64) -> Option<(bool, Vec<C64>)> {
        let s = self.iter.null_vector(theta)?;
        Some((self.beta * s[self.m - 1].norm() <= tol * theta.norm(), s))
    }
}

/// A linear operator y = A x on ℝⁿ that Arnoldi iterates.
pub(crate) trait Operator {
    /// y = A x (`y` overwritten).
    fn apply(&mut self, x: &[f64], y: &mut [f64]);
}

impl Operator for ShiftInvert {
    fn apply(&mut self, x: &[f64], y: &mut [f64]) {
        ShiftInvert::apply(self, x, y)
    }
}

/// Basis size (values) from which Gram–Schmidt runs on every core.
const PARALLEL_BASIS: usize = 1 << 22;

/// An Arnoldi factorisation A V_m = V_m H_m + β v_{m+1} e_mᵀ.
pub(crate) struct Krylov {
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
    pub(crate) fn new(dim: usize, cap: usize) -> Self {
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

    pub(crate) fn set_start(&mut self, q: &[f64]) {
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
    pub(crate) fn extend<O: Operator + ?Sized>(&mut self, op: &mut O, size: usize) -> bool {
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
            let parallel = dim * (j + 1) >= PARALLEL_BASIS;
            let mut nw = before;
            for pass in 0..2 {
                let hj = if pass == 0 {
                    &mut self.proj
                } else {
                    &mut self.corr
                };
                orthogonalise(basis, w, &mut hj[..j + 1], parallel);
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

    /// Steps taken (the Krylov dimension) and whether the space became invariant.
    pub(crate) fn size(&self) -> (usize, bool) {
        (self.steps, self.breakdown)
    }

    /// The Ritz values θ (eigenvalues of H_m) and a test of their convergence.
    pub(crate) fn ritz_values(&self) -> Option<(Vec<C64>, RitzTest)> {
        let m = self.steps;
        let beta = if self.breakdown {
            0.0
        } else {
            self.h[(m, m - 1)]
        };
        let hm = self.h.as_ref().submatrix(0, 0, m, m);
        let theta = hessenberg_eigenvalues(hm)?;
        Some((
            theta,
            RitzTest {
                iter: HessInverse::new(hm),
                beta,
                m,
            },
        ))
    }

    /// The wanted Ritz pairs if they have converged.
    /// `spectrum`: the real eigenvalues are wanted too (and no vectors are formed).
    fn ritz(&self, count: usize, sigma: f64, n: usize, spectrum: bool) -> Option<Eigenpairs> {
        let m = self.steps;
        let (theta, mut test) = self.ritz_values()?;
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
        // Residuals on demand: (converged, s) per candidate.
        let mut memo: Vec<Option<(bool, Vec<C64>)>> = vec![None; cand.len()];
        let mut eval = |i: usize, memo: &mut Vec<Option<(bool, Vec<C64>)>>| -> Option<bool> {
            if memo[i].is_none() {
                memo[i] = Some(test.vector(cand[i].1, 1e-10)?);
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

/// h = Vᵀ w, then w ← w − V h (one classical Gram–Schmidt pass). With `parallel` (a basis of
/// tens of megabytes: a large condensed balance's Hill states) the rows are split between two
/// threads: the products are bound by memory bandwidth, which one core does not saturate.
fn orthogonalise(basis: MatRef<'_, f64>, w: &mut [f64], h: &mut [f64], parallel: bool) {
    let k = h.len();
    let project = |v: MatRef<'_, f64>, w: &[f64], h: &mut [f64]| {
        matmul(
            MatMut::from_column_major_slice_mut(h, k, 1),
            Accum::Replace,
            v.transpose(),
            MatRef::from_column_major_slice(w, w.len(), 1),
            1.0,
            Par::Seq,
        )
    };
    let update = |v: MatRef<'_, f64>, w: &mut [f64], h: &[f64]| {
        let rows = w.len();
        matmul(
            MatMut::from_column_major_slice_mut(w, rows, 1),
            Accum::Add,
            v,
            MatRef::from_column_major_slice(h, k, 1),
            -1.0,
            Par::Seq,
        )
    };
    if !parallel {
        project(basis, w, h);
        update(basis, w, h);
        return;
    }
    let half = w.len() / 2;
    let (top, bottom) = (basis.subrows(0, half), basis.subrows(half, w.len() - half));
    let mut h2 = vec![0.0; k];
    {
        let (w1, w2) = w.split_at(half);
        rayon::join(|| project(top, w1, h), || project(bottom, w2, &mut h2));
    }
    h.iter_mut().zip(&h2).for_each(|(a, b)| *a += b);
    let (w1, w2) = w.split_at_mut(half);
    rayon::join(|| update(top, w1, h), || update(bottom, w2, h));
}
