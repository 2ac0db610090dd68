//! Global matrices from one assembly loop into either storage: a dense [`Mat`] (small rotors,
//! and the dense eigen-solvers) or a list of triplets that becomes a sparse column matrix
//! ([`SparseColMat`], for large rotors and sparse factorisations). The rotor's element, disk
//! and bearing loops are written once against [`Sink`], so both representations hold the same
//! sums (in the same order: faer sums duplicate triplets in the order they were pushed).

use faer::sparse::{SparseColMat, Triplet};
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

/// The global matrices of a rotor at one speed in compressed sparse column form: M, the full
/// damping C_b(Ω) + C_i + C_p + Ω G and the full stiffness K + K_geo + K_b(Ω) + Ω K_c. The pattern
/// does not depend on the speed (bearing coefficients and the Ω terms keep their entries
/// when zero), so one symbolic factorisation serves a whole sweep.
#[derive(Clone, Debug)]
pub struct SparseMatrices {
    /// M [kg, kg·m, kg·m²].
    pub mass: SparseColMat<usize, f64>,
    /// C(Ω) [N·s/m …].
    pub damping: SparseColMat<usize, f64>,
    /// K(Ω) [N/m …].
    pub stiffness: SparseColMat<usize, f64>,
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
