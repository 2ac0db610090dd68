//! Harmonic balance condensed on the DOFs the nonlinear elements act on (exact dynamic
//! condensation, harmonic by harmonic).
//!
//! In the complex form z_k = c_k − i s_k of harmonic k, the linear part of the balance is the
//! dynamic stiffness Z(s) = K + s C + s² M at s = i k w. Splitting the DOFs into the retained
//! ones a (where the elements act, m of them) and the rest b, the rows b are linear and solved
//! exactly, z_b = Z_bb⁻¹ (F_b − Z_ba z_a), which leaves on the m(2H+1) unknowns of a
//!
//! S_k z_a + f̂_a − g_k = 0,  S_k = Z_aa − Z_ab Z_bb⁻¹ Z_ba,  g_k = F_a − Z_ab Z_bb⁻¹ F_b,
//!
//! the same equations as the full balance's rows a (an exact Schur complement, the
//! condensation on the nonlinear DOFs of Krack & Gross 2019, *Harmonic Balance for Nonlinear
//! Vibration Problems*). The same elimination at
//! s = σ + i k w solves Hill's operator at a real shift for the stability
//! (`hill_krylov.rs`). One LU of Z_bb per harmonic and parameter value, kept for the
//! reconstruction of every DOF and for the parameter derivative
//! ∂R_a/∂p = d_a − Z_ab Z_bb⁻¹ d_b (d = ∂F/∂p of the full balance at the reconstructed state).

use super::balance::HarmonicBalance;
use super::linear::Linear;
use crate::linalg::C64;
use crate::system::SecondOrderSystem;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::{DenseSolveCore, PartialPivLu, Solve};
use faer::sparse::linalg::lu::{
    factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, MatMut, Par};
use std::sync::Mutex;

/// Above this many eliminated DOFs a model with a sparse pattern (an FE rotor) factorises
/// Z_bb by a sparse LU (symbolic analysis once) instead of a dense one.
pub const SPARSE_ABOVE: usize = 60;

/// A factorised Z_bb.
enum Factor {
    Dense(PartialPivLu<C64>),
    Sparse(NumericLu<usize, C64>),
}

impl Factor {
    /// rhs ← Z_bb⁻¹ rhs (`sparse`: the pattern a sparse factor was made on).
    fn solve(&self, sparse: Option<&SparseZ>, rhs: MatMut<'_, C64>) {
        match (self, sparse) {
            (Factor::Dense(lu), _) => lu.solve_in_place(rhs),
            (Factor::Sparse(lu), Some(sp)) => sp.solve(lu, rhs),
            (Factor::Sparse(_), None) => unreachable!("a sparse factor comes with its pattern"),
        }
    }
}

/// Z_bb on the structural pattern of the eliminated DOFs (that of M, C(Ω), K(Ω) for every Ω),
/// with its symbolic LU analysis, done once.
pub(crate) struct SparseZ {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Position in the full pattern of each entry of Z_bb's.
    src: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    /// Scratch of the solves (a factorisation makes its own: they may run in parallel).
    stack: Mutex<MemBuffer>,
    /// Scratch size of a numeric factorisation.
    factor_scratch: faer::dyn_stack::StackReq,
}

impl SparseZ {
    /// The pattern of the rows and columns `drop` of a full CSC pattern (column starts, sorted
    /// row indices) of order n.
    fn new((start, rows): (&[usize], &[usize]), drop: &[usize], n: usize) -> Option<Self> {
        let mut local = vec![usize::MAX; n];
        for (i, &d) in drop.iter().enumerate() {
            local[d] = i;
        }
        let (mut col_ptr, mut row_idx, mut src) = (vec![0], Vec::new(), Vec::new());
        for &d in drop {
            for q in start[d]..start[d + 1] {
                let i = local[rows[q]];
                if i != usize::MAX {
                    row_idx.push(i);
                    src.push(q);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let nb = drop.len();
        let sym = SymbolicSparseColMatRef::new_checked(nb, nb, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_lu(sym, LuSymbolicParams::default()).ok()?;
        let factor_scratch =
            symbolic.factorize_numeric_lu_scratch::<C64>(Par::Seq, Default::default());
        // Solves take the retained DOFs' columns at most (X = Z_bb⁻¹ Z_ba).
        let req = symbolic.solve_in_place_scratch::<C64>((n - nb).max(1), Par::Seq);
        Some(SparseZ {
            col_ptr,
            row_idx,
            src,
            symbolic,
            stack: Mutex::new(MemBuffer::new(req)),
            factor_scratch,
        })
    }

    /// LU of Z_bb = K + sC + s²M from the full pattern's values of M, C, K.
    fn factor(&self, s: C64, [m, c, k]: [&[f64]; 3]) -> Option<NumericLu<usize, C64>> {
        let s2 = s * s;
        let vals: Vec<C64> = self
            .src
            .iter()
            .map(|&q| C64::new(k[q], 0.0) + s * c[q] + s2 * m[q])
            .collect();
        if !vals.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            return None;
        }
        let nb = self.col_ptr.len() - 1;
        let sym = SymbolicSparseColMatRef::new_checked(nb, nb, &self.col_ptr, None, &self.row_idx);
        let mut numeric = NumericLu::new();
        self.symbolic
            .factorize_numeric_lu(
                &mut numeric,
                SparseColMatRef::new(sym, &vals),
                Par::Seq,
                MemStack::new(&mut MemBuffer::new(self.factor_scratch)),
                Default::default(),
            )
            .ok()?;
        Some(numeric)
    }

    fn solve(&self, lu: &NumericLu<usize, C64>, rhs: MatMut<'_, C64>) {
        let lu = LuRef::new_unchecked(&self.symbolic, lu);
        lu.solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.stack.lock().expect("a solve never panics")),
        );
    }
}

/// One elimination: Z(σ + i k w) for k = 0..H, factorised on the DOFs b.
pub(crate) struct Level {
    /// Parameter value, shift σ and base frequency w it was built at (bit patterns: an
    /// autonomous balance changes w at a fixed parameter).
    key: (u64, u64, u64),
    /// Z_bb per harmonic.
    lu: Vec<Factor>,
    /// Z_bb⁻¹ per harmonic when asked for (many solves: Hill's Arnoldi), empty otherwise.
    inv: Vec<Mat<C64>>,
    /// Z_ab per harmonic (m × n_b).
    zab: Vec<Mat<C64>>,
    /// X = Z_bb⁻¹ Z_ba per harmonic (n_b × m).
    x: Vec<Mat<C64>>,
    /// S = Z_aa − Z_ab X per harmonic (m × m).
    s: Vec<Mat<C64>>,
    /// r = Z_bb⁻¹ F_b per harmonic (n_b).
    r: Vec<Vec<C64>>,
    /// g = F_a − Z_ab r per harmonic (m).
    g: Vec<Vec<C64>>,
}

/// The retained and eliminated DOFs and the eliminations of the last few parameter values
/// (a continuation step evaluates p and p ± h for ∂F/∂p).
pub(crate) struct Condensation {
    /// The retained and the eliminated DOFs.
    pub dofs: Split,
    levels: Vec<Level>,
}

/// Retained DOFs a and eliminated DOFs b.
pub(crate) struct Split {
    /// Retained DOFs a (sorted).
    pub keep: Vec<usize>,
    /// Eliminated DOFs b (sorted).
    pub drop: Vec<usize>,
    /// Per DOF: whether it is retained, and its index among the retained or the eliminated.
    slot: Vec<(bool, usize)>,
    /// Z_bb's sparse pattern and analysis, on large FE models.
    sparse: Option<SparseZ>,
}

impl Split {
    /// rhs ← Z_bb⁻¹ rhs with harmonic k's factor of `lev`.
    fn solve(&self, lev: &Level, k: usize, rhs: MatMut<'_, C64>) {
        lev.lu[k].solve(self.sparse.as_ref(), rhs);
    }
}

/// Eliminations kept.
const CACHE: usize = 4;

/// Eliminated DOFs from which the harmonics of an elimination are factorised in parallel.
const PARALLEL_ABOVE: usize = 2000;

/// One harmonic's part of a [`Level`].
struct Harmonic {
    lu: Factor,
    inv: Option<Mat<C64>>,
    zab: Mat<C64>,
    x: Mat<C64>,
    s: Mat<C64>,
    r: Vec<C64>,
    g: Vec<C64>,
}

/// Complex coefficient of harmonic k of DOF `i` in a real block layout with `stride` DOFs
/// per block: z = c − i s (k = 0: c₀).
#[inline]
pub(crate) fn complex_at(x: &[f64], stride: usize, k: usize, i: usize) -> C64 {
    if k == 0 {
        C64::new(x[i], 0.0)
    } else {
        C64::new(x[(2 * k - 1) * stride + i], -x[2 * k * stride + i])
    }
}

/// Adds the complex value `z` of harmonic k, DOF `i`, to the real layout (c += Re, s −= Im).
#[inline]
pub(crate) fn add_complex_at(out: &mut [f64], stride: usize, k: usize, i: usize, z: C64) {
    if k == 0 {
        out[i] += z.re;
    } else {
        out[(2 * k - 1) * stride + i] += z.re;
        out[2 * k * stride + i] -= z.im;
    }
}

impl Condensation {
    /// Retains `keep` (sorted, distinct DOFs of an `n`-DOF system); `pattern`: the system's
    /// structural sparse pattern (column starts, row indices), if it has one.
    pub fn new(keep: Vec<usize>, n: usize, pattern: Option<(&[usize], &[usize])>) -> Self {
        let drop: Vec<usize> = (0..n).filter(|d| keep.binary_search(d).is_err()).collect();
        let sparse = pattern
            .filter(|_| drop.len() > SPARSE_ABOVE)
            .and_then(|p| SparseZ::new(p, &drop, n));
        let mut slot = vec![(false, 0); n];
        keep.iter()
            .enumerate()
            .for_each(|(i, &d)| slot[d] = (true, i));
        drop.iter()
            .enumerate()
            .for_each(|(i, &d)| slot[d] = (false, i));
        Condensation {
            dofs: Split {
                keep,
                drop,
                slot,
                sparse,
            },
            levels: Vec::new(),
        }
    }

    /// The elimination at parameter value `p` and shift σ with the current matrices and the
    /// full forcing `force` (real block layout, n per block), built unless cached. `None`
    /// when some Z_bb is singular or not finite.
    #[allow(clippy::too_many_arguments)]
    pub fn level<'l>(
        &mut self,
        p: f64,
        sigma: f64,
        w: f64,
        h: usize,
        linear: impl FnOnce() -> Linear<'l>,
        force: impl FnOnce() -> Vec<f64>,
        inverse: bool,
    ) -> Option<(&Level, &Split)> {
        let key = (p.to_bits(), sigma.to_bits(), w.to_bits());
        if let Some(i) = self.levels.iter().position(|l| l.key == key) {
            return Some((&self.levels[i], &self.dofs));
        }
        let force = force();
        let d = &self.dofs;
        let linear = linear();
        let n = d.keep.len() + d.drop.len();
        let (na, nb) = (d.keep.len(), d.drop.len());
        let mut lev = Level {
            key,
            lu: Vec::with_capacity(h + 1),
            inv: Vec::new(),
            zab: Vec::with_capacity(h + 1),
            x: Vec::with_capacity(h + 1),
            s: Vec::with_capacity(h + 1),
            r: Vec::with_capacity(h + 1),
            g: Vec::with_capacity(h + 1),
        };
        // One harmonic's factor and products; on a large sparse model the harmonics are
        // factorised in parallel (each is independent; a small one would only pay the pool).
        let one = |kh: usize| -> Option<Harmonic> {
            let s = C64::new(sigma, kh as f64 * w);
            let s2 = s * s;
            let (mut zab, mut x, mut sc) =
                (Mat::zeros(na, nb), Mat::zeros(nb, na), Mat::zeros(na, na));
            let mut zbb = d.sparse.is_none().then(|| Mat::<C64>::zeros(nb, nb));
            linear.for_each(|i, j, mv, cv, kv| {
                let z = C64::new(kv, 0.0) + s * cv + s2 * mv;
                match (d.slot[i], d.slot[j]) {
                    ((true, a), (true, b)) => sc[(a, b)] += z,
                    ((true, a), (false, b)) => zab[(a, b)] += z,
                    ((false, a), (true, b)) => x[(a, b)] += z,
                    ((false, a), (false, b)) => {
                        if let Some(zbb) = zbb.as_mut() {
                            zbb[(a, b)] += z
                        }
                    }
                }
            });
            let lu = match (&d.sparse, &linear, zbb) {
                (
                    Some(sp),
                    Linear::Sparse {
                        values: [vm, vc, vk],
                        ..
                    },
                    _,
                ) => Factor::Sparse(sp.factor(s, [vm, vc, vk])?),
                (_, _, Some(zbb)) => Factor::Dense(zbb.partial_piv_lu()),
                _ => unreachable!("a sparse Z_bb is made on a sparse pattern"),
            };
            let solve = |rhs: MatMut<'_, C64>| lu.solve(d.sparse.as_ref(), rhs);
            solve(x.as_mut());
            sub_product(sc.as_mut(), &zab, &x);
            let mut r = Mat::<C64>::from_fn(nb, 1, |i, _| complex_at(&force, n, kh, d.drop[i]));
            solve(r.as_mut());
            let g: Vec<C64> = (0..na)
                .map(|i| {
                    let mut v = complex_at(&force, n, kh, d.keep[i]);
                    for j in 0..nb {
                        v -= zab[(i, j)] * r[(j, 0)];
                    }
                    v
                })
                .collect();
            let finite = |z: &C64| z.re.is_finite() && z.im.is_finite();
            let ok = (0..na).all(|j| (0..nb).all(|i| finite(&x[(i, j)])))
                && (0..na).all(|j| (0..na).all(|i| finite(&sc[(i, j)])))
                && g.iter().all(finite);
            if !ok {
                return None;
            }
            let inv = match (inverse, &lu) {
                (true, Factor::Dense(lu)) => Some(lu.inverse()),
                _ => None,
            };
            let r = (0..nb).map(|i| r[(i, 0)]).collect();
            Some(Harmonic {
                lu,
                inv,
                zab,
                x,
                s: sc,
                r,
                g,
            })
        };
        let parts: Vec<Harmonic> = if nb >= PARALLEL_ABOVE && d.sparse.is_some() {
            use rayon::prelude::*;
            (0..=h).into_par_iter().map(one).collect::<Option<_>>()?
        } else {
            (0..=h).map(one).collect::<Option<_>>()?
        };
        for p in parts {
            lev.lu.push(p.lu);
            lev.inv.extend(p.inv);
            lev.zab.push(p.zab);
            lev.x.push(p.x);
            lev.s.push(p.s);
            lev.r.push(p.r);
            lev.g.push(p.g);
        }
        if self.levels.len() == CACHE {
            self.levels.remove(0);
        }
        self.levels.push(lev);
        self.levels.last().map(|l| (l, &self.dofs))
    }
}

impl<S: SecondOrderSystem> HarmonicBalance<S> {
    /// The balance condensed on the DOFs its nonlinear elements act on: the unknowns are
    /// their m(2H+1) coefficients (`[c₀ | c₁ | s₁ | …]`, m per block, in increasing DOF
    /// order) and [`Self::expand`] gives every DOF's. Unchanged without elements or when they
    /// act on every DOF. The parameter may change the matrices only through `set_param`
    /// (each elimination is kept by parameter value).
    pub fn condensed(mut self) -> Self {
        let m = self.nl_dofs.len();
        if m == 0 || m == self.n {
            return self;
        }
        let pattern = self.system.sparse_pattern();
        self.condensation = Some(Condensation::new(self.nl_dofs.clone(), self.n, pattern));
        self.stride = m;
        self.nl_pos = (0..m).collect();
        let nb = 2 * self.h + 1;
        self.fd_plus = vec![0.0; m * nb];
        self.fd_minus = vec![0.0; m * nb];
        self
    }

    /// Whether the unknowns are the condensed ones.
    pub fn is_condensed(&self) -> bool {
        self.condensation.is_some()
    }

    /// DOFs per harmonic block of the unknowns (n, or m when condensed).
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Every DOF's coefficients (n per block) of the unknowns `x` at continuation value `p`:
    /// `x` itself unless condensed; NaN where the elimination is singular.
    pub fn expand(&mut self, x: &[f64], p: f64) -> Vec<f64> {
        let Some(mut cond) = self.condensation.take() else {
            return x.to_vec();
        };
        let mut full = vec![f64::NAN; self.n * (2 * self.h + 1)];
        self.apply_param(p);
        if let Some((lev, dofs)) = self.eliminate(&mut cond, p, 0.0, false) {
            lev.expand(dofs, x, true, &mut full);
        }
        self.condensation = Some(cond);
        full
    }

    /// The coefficients of `dofs` only (`dofs.len()` per block, in their order) of the
    /// unknowns `x` at `p`; NaN where the elimination is singular.
    pub fn expand_dofs(&mut self, x: &[f64], p: f64, dofs: &[usize]) -> Vec<f64> {
        let (n, nb) = (dofs.len(), 2 * self.h + 1);
        let mut out = vec![f64::NAN; n * nb];
        let Some(mut cond) = self.condensation.take() else {
            for b in 0..nb {
                for (i, &d) in dofs.iter().enumerate() {
                    out[b * n + i] = x[b * self.n + d];
                }
            }
            return out;
        };
        self.apply_param(p);
        if let Some((lev, split)) = self.eliminate(&mut cond, p, 0.0, false) {
            out.iter_mut().for_each(|v| *v = 0.0);
            for k in 0..=self.h {
                for (i, &d) in dofs.iter().enumerate() {
                    add_complex_at(&mut out, n, k, i, lev.coefficient(split, x, true, k, d));
                }
            }
        }
        self.condensation = Some(cond);
        out
    }

    /// The elimination at `p` (already applied) and shift σ; with `inverse`, Z_bb⁻¹ formed
    /// for many solves.
    pub(super) fn eliminate<'c>(
        &self,
        cond: &'c mut Condensation,
        p: f64,
        sigma: f64,
        inverse: bool,
    ) -> Option<(&'c Level, &'c Split)> {
        let w = self.base_frequency(p);
        let force = || {
            let mut f = vec![0.0; self.n * (2 * self.h + 1)];
            self.add_forcing(&mut f, -1.0);
            f
        };
        let linear = || Linear::of(&self.system);
        cond.level(p, sigma, w, self.h, linear, force, inverse)
    }

    pub(super) fn condensed_residual(&mut self, x: &[f64], p: f64, out: &mut [f64]) {
        self.apply_param(p);
        let w = self.base_frequency(p);
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut cond = self.condensation.take().expect("condensed");
        match self.eliminate(&mut cond, p, 0.0, false) {
            Some((lev, _)) => lev.add_linear(x, true, out),
            None => out.iter_mut().for_each(|v| *v = f64::NAN),
        }
        self.condensation = Some(cond);
        self.synthesize(x, w);
        self.sample_forces(false);
        self.add_nonlinear_coefficients(out);
    }

    pub(super) fn condensed_jacobian(&mut self, x: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        self.apply_param(p);
        let w = self.base_frequency(p);
        let mut cond = self.condensation.take().expect("condensed");
        match self.eliminate(&mut cond, p, 0.0, false) {
            Some((lev, _)) => lev.linear_into(jac.rb_mut()),
            None => jac.fill(f64::NAN),
        }
        self.condensation = Some(cond);
        self.synthesize(x, w);
        self.sample_forces(true);
        self.add_aft_blocks(w, jac, false);
    }

    /// ∂R_a/∂p = d_a − Z_ab Z_bb⁻¹ d_b, d = ∂F/∂p of the full balance at the reconstructed
    /// state (the elimination's own dependence on p cancels: R_b = 0 along it). d's linear
    /// part is exact in ω, central differences in other parameters (as the full balance's).
    pub(super) fn condensed_dfdp(&mut self, x: &[f64], p: f64, out: &mut [f64]) {
        let full = self.expand(x, p);
        let nfull = full.len();
        let mut d = vec![0.0; nfull];
        let mut dnl = vec![0.0; self.stride * (2 * self.h + 1)];
        if self.in_omega() {
            self.omega = p;
            self.add_dlinear_domega(&full, &mut d);
            self.add_dnonlinear_domega(x, &mut dnl);
        } else {
            let hstep = crate::system::fd_step(p);
            let (mut r, mut rn) = (vec![0.0; nfull], vec![0.0; dnl.len()]);
            for sign in [1.0, -1.0] {
                let q = p + sign * hstep;
                self.apply_param(q);
                let w = self.base_frequency(q);
                r.iter_mut().chain(rn.iter_mut()).for_each(|v| *v = 0.0);
                self.add_linear(&full, w, &mut r);
                self.add_forcing(&mut r, 1.0);
                self.synthesize(x, w);
                self.sample_forces(false);
                self.add_nonlinear_coefficients(&mut rn);
                let f = sign / (2.0 * hstep);
                d.iter_mut().zip(&r).for_each(|(a, b)| *a += f * b);
                dnl.iter_mut().zip(&rn).for_each(|(a, b)| *a += f * b);
            }
            self.apply_param(p);
        }
        let mut cond = self.condensation.take().expect("condensed");
        match self.eliminate(&mut cond, p, 0.0, false) {
            Some((lev, dofs)) => {
                let nb = dofs.drop.len();
                let zero = C64::new(0.0, 0.0);
                let (mut rest, mut db) = (vec![zero; (self.h + 1) * nb], vec![zero; nb]);
                lev.project(dofs, &d, out, &mut rest, &mut db)
            }
            None => out.iter_mut().for_each(|v| *v = f64::NAN),
        }
        self.condensation = Some(cond);
        out.iter_mut().zip(&dnl).for_each(|(a, b)| *a += b);
    }

    pub(super) fn condensed_linear_guess(&mut self, p: f64) -> Vec<f64> {
        self.apply_param(p);
        let mut cond = self.condensation.take().expect("condensed");
        let out = match self.eliminate(&mut cond, p, 0.0, false) {
            Some((lev, _)) => lev.linear_response(),
            None => vec![f64::NAN; self.stride * (2 * self.h + 1)],
        };
        self.condensation = Some(cond);
        out
    }

    /// The element blocks of Hill's matrices in the unknowns' layout at `x`, `p`: J₀ (of Δ₀,
    /// ∂f/∂q and ω ∂f/∂q̇ on the trial functions) and, with velocity-dependent elements, J₁
    /// (of Δ₁, ∂f/∂q̇).
    pub(super) fn element_hill_blocks(
        &mut self,
        x: &[f64],
        p: f64,
    ) -> (Mat<f64>, Option<Mat<f64>>) {
        self.apply_param(p);
        let w = self.base_frequency(p);
        let nd = self.stride * (2 * self.h + 1);
        let mut j0 = Mat::zeros(nd, nd);
        self.synthesize(x, w);
        self.sample_forces(true);
        self.add_aft_blocks(w, j0.as_mut(), false);
        let j1 = self.velocity.then(|| {
            let mut j1 = Mat::zeros(nd, nd);
            self.add_aft_blocks(w, j1.as_mut(), true);
            j1
        });
        (j0, j1)
    }
}

/// a −= b c.
fn sub_product(mut a: MatMut<'_, C64>, b: &Mat<C64>, c: &Mat<C64>) {
    faer::linalg::matmul::matmul(
        a.rb_mut(),
        faer::Accum::Add,
        b.as_ref(),
        c.as_ref(),
        C64::new(-1.0, 0.0),
        faer::Par::Seq,
    );
}

impl Level {
    /// Number of harmonics H.
    fn h(&self) -> usize {
        self.s.len() - 1
    }

    /// Adds the linear part S_k z_a − g_k (with `forced`) of the condensed residual at the
    /// condensed state `x` (m per block) to `out`.
    pub fn add_linear(&self, x: &[f64], forced: bool, out: &mut [f64]) {
        let na = self.g[0].len();
        for k in 0..=self.h() {
            let s = &self.s[k];
            for i in 0..na {
                let mut v = if forced {
                    -self.g[k][i]
                } else {
                    C64::new(0.0, 0.0)
                };
                for j in 0..na {
                    v += s[(i, j)] * complex_at(x, na, k, j);
                }
                add_complex_at(out, na, k, i, v);
            }
        }
    }

    /// Writes the real form of the block-diagonal S_k into `jac` (overwrites it).
    pub fn linear_into(&self, mut jac: MatMut<'_, f64>) {
        jac.fill(0.0);
        let na = self.g[0].len();
        for k in 0..=self.h() {
            let s = &self.s[k];
            for i in 0..na {
                for j in 0..na {
                    let z = s[(i, j)];
                    if k == 0 {
                        jac[(i, j)] = z.re;
                    } else {
                        let (rc, rs) = ((2 * k - 1) * na, 2 * k * na);
                        jac[(rc + i, rc + j)] = z.re;
                        jac[(rc + i, rs + j)] = z.im;
                        jac[(rs + i, rc + j)] = -z.im;
                        jac[(rs + i, rs + j)] = z.re;
                    }
                }
            }
        }
    }

    /// The complex coefficient of harmonic k of DOF `dof` at the condensed state `x`: z_a
    /// itself on a retained DOF, z_b = r − X z_a (`forced`) or −X z_a on an eliminated one.
    pub fn coefficient(&self, cond: &Split, x: &[f64], forced: bool, k: usize, dof: usize) -> C64 {
        let na = cond.keep.len();
        match cond.slot[dof] {
            (true, i) => complex_at(x, na, k, i),
            (false, i) => {
                let mut v = if forced {
                    self.r[k][i]
                } else {
                    C64::new(0.0, 0.0)
                };
                for j in 0..na {
                    v -= self.x[k][(i, j)] * complex_at(x, na, k, j);
                }
                v
            }
        }
    }

    /// The eliminated DOFs' coefficients z_b = r − X z_a (`forced`) or −X z_a, written into
    /// the full real layout `full` (n per block) together with z_a.
    pub fn expand(&self, cond: &Split, x: &[f64], forced: bool, full: &mut [f64]) {
        let n = cond.slot.len();
        full.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..=self.h() {
            for d in 0..n {
                add_complex_at(full, n, k, d, self.coefficient(cond, x, forced, k, d));
            }
        }
    }

    /// The condensed right-hand side of a full one: out_a = d_a − Z_ab Z_bb⁻¹ d_b per harmonic
    /// (`d` in the full real layout, `out` in the condensed one, overwritten); the eliminated
    /// part Z_bb⁻¹ d_b is left in `rest` (complex, n_b per harmonic, (H+1) n_b long) and `db`
    /// (n_b) is scratch, so repeated projections allocate nothing.
    pub fn project(
        &self,
        cond: &Split,
        d: &[f64],
        out: &mut [f64],
        rest: &mut [C64],
        db: &mut [C64],
    ) {
        let (na, nb) = (cond.keep.len(), cond.drop.len());
        let n = na + nb;
        out.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..=self.h() {
            let y = &mut rest[k * nb..(k + 1) * nb];
            if let Some(inv) = self.inv.get(k) {
                for (i, &dof) in cond.drop.iter().enumerate() {
                    db[i] = complex_at(d, n, k, dof);
                }
                y.iter_mut().for_each(|v| *v = C64::new(0.0, 0.0));
                for (j, &dj) in db.iter().enumerate() {
                    let col = inv.col(j);
                    for i in 0..nb {
                        y[i] += col[i] * dj;
                    }
                }
            } else {
                for (i, &dof) in cond.drop.iter().enumerate() {
                    y[i] = complex_at(d, n, k, dof);
                }
                cond.solve(self, k, MatMut::from_column_major_slice_mut(y, nb, 1));
            }
            for (i, &dof) in cond.keep.iter().enumerate() {
                let mut v = complex_at(d, n, k, dof);
                for j in 0..nb {
                    v -= self.zab[k][(i, j)] * y[j];
                }
                add_complex_at(out, na, k, i, v);
            }
        }
    }

    /// Solves S_k y = g_k harmonic by harmonic: the condensed linear response (no elements).
    pub fn linear_response(&self) -> Vec<f64> {
        let na = self.g[0].len();
        let mut out = vec![0.0; na * (2 * self.h() + 1)];
        for k in 0..=self.h() {
            let mut y = Mat::<C64>::from_fn(na, 1, |i, _| self.g[k][i]);
            if self.g[k].iter().all(|z| z.re == 0.0 && z.im == 0.0) {
                continue;
            }
            self.s[k].partial_piv_lu().solve_in_place(y.as_mut());
            for i in 0..na {
                add_complex_at(&mut out, na, k, i, y[(i, 0)]);
            }
        }
        out
    }

    /// X = Z_bb⁻¹ Z_ba per harmonic.
    pub fn x(&self, k: usize) -> &Mat<C64> {
        &self.x[k]
    }
}

use faer::reborrow::ReborrowMut;
