//! Global matrices from one assembly loop into either storage: a dense [`Mat`] (small rotors,
//! and the dense eigen-solvers) or a list of triplets that becomes a sparse column matrix
//! ([`SparseColMat`], for large rotors and sparse factorisations). The rotor's element, disk
//! and bearing loops are written once against [`Sink`], so both representations hold the same
//! sums (in the same order: faer sums duplicate triplets in the order they were pushed).

use faer::sparse::{SparseColMat, SymbolicSparseColMat, Triplet};
use faer::Mat;

/// Where an assembly loop adds its entries.
pub trait Sink {
    /// Adds `v` at `(i, j)`; a sparse sink may drop an exact zero.
    fn add(&mut self, i: usize, j: usize, v: f64);
    /// Adds `v` at `(i, j)`, keeping the entry in a sparse pattern even when `v` is zero (for
    /// coefficients that vanish at some speeds only: the pattern stays speed independent).
    fn add_structural(&mut self, i: usize, j: usize, v: f64) {
        self.add(i, j, v);
    }
}

impl Sink for Mat<f64> {
    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        self[(i, j)] += v;
    }
}

/// An n × n matrix as a list of `(row, column, value)`, duplicates summed on conversion.
#[derive(Clone, Debug, Default)]
pub struct Triplets {
    n: usize,
    entries: Vec<Triplet<usize, usize, f64>>,
}

impl Triplets {
    /// An empty n × n matrix.
    pub fn new(n: usize) -> Self {
        Triplets {
            n,
            entries: Vec::new(),
        }
    }

    /// The order n.
    pub fn order(&self) -> usize {
        self.n
    }

    /// The entries pushed so far (duplicates not yet summed).
    pub fn entries(&self) -> &[Triplet<usize, usize, f64>] {
        &self.entries
    }

    /// Pushes every entry of `other` scaled by `s`, zeros included (a speed-dependent term
    /// keeps its pattern at zero speed).
    pub fn add_scaled(&mut self, other: &Triplets, s: f64) {
        self.entries.extend(
            other
                .entries
                .iter()
                .map(|t| Triplet::new(t.row, t.col, s * t.val)),
        );
    }

    /// The compressed sparse column matrix (duplicates summed).
    pub fn to_sparse(&self) -> SparseColMat<usize, f64> {
        SparseColMat::try_new_from_triplets(self.n, self.n, &self.entries)
            .expect("indices below the order, checked on insertion")
    }

    /// The dense matrix (duplicates summed in insertion order).
    pub fn to_dense(&self) -> Mat<f64> {
        let mut m = Mat::zeros(self.n, self.n);
        for t in &self.entries {
            m[(t.row, t.col)] += t.val;
        }
        m
    }
}

impl Sink for Triplets {
    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        if v != 0.0 {
            self.add_structural(i, j, v);
        }
    }

    #[inline]
    fn add_structural(&mut self, i: usize, j: usize, v: f64) {
        assert!(
            i < self.n && j < self.n,
            "({i}, {j}) outside {0} × {0}",
            self.n
        );
        self.entries.push(Triplet::new(i, j, v));
    }
}

/// A compressed sparse column pattern: the union of several triplet lists' positions and the
/// whole diagonal. Values on it are summed by scattering each list through its slots (the
/// position of each of its entries in the pattern), O(nnz) and in the list's order.
#[derive(Clone, Debug)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl Pattern {
    /// The union of the positions in `lists` (all n × n) and the diagonal.
    pub fn union<'a>(n: usize, lists: impl IntoIterator<Item = &'a Triplets>) -> Self {
        let mut at: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        for t in lists {
            assert_eq!(t.n, n, "lists of one order");
            at.extend(t.entries.iter().map(|e| (e.col, e.row)));
        }
        at.sort_unstable();
        at.dedup();
        let mut col_ptr = vec![0; n + 1];
        for &(j, _) in &at {
            col_ptr[j + 1] += 1;
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        Pattern {
            n,
            col_ptr,
            row_idx: at.into_iter().map(|(_, i)| i).collect(),
        }
    }

    /// The order n.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Column pointers (n + 1).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices, increasing within each column.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// The slot of each entry of `t` (panics on a position outside the pattern).
    pub fn slots(&self, t: &Triplets) -> Vec<usize> {
        t.entries
            .iter()
            .map(|e| {
                let (a, b) = (self.col_ptr[e.col], self.col_ptr[e.col + 1]);
                a + self.row_idx[a..b]
                    .binary_search(&e.row)
                    .expect("entry inside the pattern")
            })
            .collect()
    }

    /// Adds `s` times the entries of `t` into `values` at their `slots` ([`Pattern::slots`]).
    #[inline]
    pub fn scatter(t: &Triplets, slots: &[usize], s: f64, values: &mut [f64]) {
        debug_assert_eq!(t.entries.len(), slots.len());
        for (e, &p) in t.entries.iter().zip(slots) {
            values[p] += s * e.val;
        }
    }

    /// The sparse matrix with `values` on this pattern.
    pub fn matrix(&self, values: Vec<f64>) -> SparseColMat<usize, f64> {
        let symbolic = SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        );
        SparseColMat::new(symbolic, values)
    }
}

/// The global matrices of a rotor at one speed in compressed sparse column form: M, the full
/// damping C_b(Ω) + C_i + C_p + Ω G and the full stiffness K + K_geo + K_b(Ω) + Ω K_c, all three
/// on one pattern ([`Pattern`]: their union and the diagonal). The pattern does not depend on
/// the speed (bearing coefficients and the Ω terms keep their entries when zero), so one
/// symbolic factorisation serves a whole sweep.
#[derive(Clone, Debug)]
pub struct SparseMatrices {
    /// M [kg, kg·m, kg·m²].
    pub mass: SparseColMat<usize, f64>,
    /// C(Ω) [N·s/m …].
    pub damping: SparseColMat<usize, f64>,
    /// K(Ω) [N/m …].
    pub stiffness: SparseColMat<usize, f64>,
}

impl SparseMatrices {
    /// M, C and K of a dense model on the pattern of their non-zeros and the diagonal.
    pub fn from_dense(mass: &Mat<f64>, damping: &Mat<f64>, stiffness: &Mat<f64>) -> Self {
        let n = mass.nrows();
        let mut at = Triplets::new(n);
        for j in 0..n {
            for i in 0..n {
                if mass[(i, j)] != 0.0 || damping[(i, j)] != 0.0 || stiffness[(i, j)] != 0.0 {
                    at.add_structural(i, j, 0.0);
                }
            }
        }
        let pattern = Pattern::union(n, [&at]);
        let values = |a: &Mat<f64>| {
            let mut v = Vec::with_capacity(pattern.nnz());
            for j in 0..n {
                for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                    v.push(a[(i, j)]);
                }
            }
            pattern.matrix(v)
        };
        SparseMatrices {
            mass: values(mass),
            damping: values(damping),
            stiffness: values(stiffness),
        }
    }

    /// The order n.
    pub fn order(&self) -> usize {
        self.mass.nrows()
    }

    /// Σ |M_ii| and Σ |K_ii|: the traces that set a model's frequency scale √(tr K / tr M).
    pub fn abs_traces(&self) -> (f64, f64) {
        let trace = |a: &SparseColMat<usize, f64>| {
            let (sym, val) = a.parts();
            (0..a.ncols())
                .map(|j| {
                    let r = sym.col_range(j);
                    sym.row_idx()[r.clone()]
                        .iter()
                        .zip(&val[r])
                        .filter(|(i, _)| **i == j)
                        .map(|(_, v)| v.abs())
                        .sum::<f64>()
                })
                .sum()
        };
        (trace(&self.mass), trace(&self.stiffness))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triplets_sum_duplicates_like_the_dense_matrix() {
        let mut t = Triplets::new(3);
        let mut d = Mat::<f64>::zeros(3, 3);
        for (i, j, v) in [
            (0, 0, 1.5),
            (2, 1, -2.0),
            (0, 0, 0.25),
            (1, 1, 0.0),
            (2, 1, 1e-17),
        ] {
            t.add(i, j, v);
            d.add(i, j, v);
        }
        t.add_structural(1, 2, 0.0);
        assert_eq!(t.entries().len(), 5);
        let s = t.to_sparse();
        assert_eq!(s.compute_nnz(), 3);
        assert_eq!(t.to_dense(), d);
        let back = s.to_dense();
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(back[(i, j)], d[(i, j)]);
            }
        }
    }
}
