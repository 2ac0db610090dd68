//! Double eigenvalues of axisymmetric rotors. When M, C and K commute with the quarter turn
//! R about the shaft axis — (x, y, θx, θy, z, θz) ↦ (−y, x, −θy, θx, z, θz) at every node — and
//! a mode φ of λ is not circular (Rφ ∦ φ: at rest, or with the gyroscopic and circulatory terms
//! off), Rφ is a second, independent mode of the same λ. A single-vector Krylov space holds
//! only one direction of each eigenspace and leaves the second copy to rounding, which may take
//! long or never come (a shift of exactly zero on an isotropic rotor at rest lost it); the
//! symmetry supplies it exactly, in O(nnz) for the test and O(n) per mode.

use crate::fe::{Dof, Rotor, SparseMatrices};
use crate::linalg::C64;
use crate::system::SecondOrderSystem;

/// The quarter turn as a signed permutation: R e_j = s_j e_{p(j)}, `(p(j), s_j)` for each DOF.
fn quarter_turn(rotor: &Rotor) -> Vec<(usize, f64)> {
    (0..rotor.ndof())
        .map(|j| {
            let (node, dof) = rotor.dof_of(j);
            let (to, s) = match dof {
                Dof::X => (Dof::Y, 1.0),
                Dof::Y => (Dof::X, -1.0),
                Dof::ThetaX => (Dof::ThetaY, 1.0),
                Dof::ThetaY => (Dof::ThetaX, -1.0),
                d => (d, 1.0),
            };
            (rotor.dof(node, to), s)
        })
        .collect()
}

/// Whether Rᵀ A R = A for M, C and K (entries equal to 1e-12 relative).
fn invariant(a: &SparseMatrices, turn: &[(usize, f64)]) -> bool {
    [&a.mass, &a.damping, &a.stiffness].iter().all(|m| {
        let (sym, val) = m.parts();
        let (col_ptr, row_idx) = (sym.col_ptr(), sym.row_idx());
        let big = val.iter().fold(0.0f64, |b, v| b.max(v.abs()));
        let at = |i: usize, j: usize| {
            let r = col_ptr[j]..col_ptr[j + 1];
            row_idx[r.clone()]
                .binary_search(&i)
                .map_or(0.0, |k| val[r.start + k])
        };
        (0..m.ncols()).all(|j| {
            (col_ptr[j]..col_ptr[j + 1]).all(|p| {
                let i = row_idx[p];
                let ((pi, si), (pj, sj)) = (turn[i], turn[j]);
                let (v, w) = (val[p], si * sj * at(pi, pj));
                (v - w).abs() <= 1e-12 * v.abs().max(w.abs()) + 1e-15 * big
            })
        })
    })
}

/// `pairs` (λ, displacement shape) with the second copy Rφ of every double eigenvalue the
/// symmetry implies and the list lacks, by increasing |λ|, the first `count` kept. Unchanged
/// when the matrices `a` (the rotor's at the pairs' speed) are not invariant under R.
pub fn complete_doubles(
    rotor: &Rotor,
    a: &SparseMatrices,
    pairs: Vec<(C64, Vec<C64>)>,
    count: usize,
) -> Vec<(C64, Vec<C64>)> {
    let turn = quarter_turn(rotor);
    if !invariant(a, &turn) {
        return pairs;
    }
    let dot = |u: &[C64], v: &[C64]| -> C64 { u.iter().zip(v).map(|(a, b)| a.conj() * b).sum() };
    let found = pairs.len();
    let mut out = pairs;
    for i in 0..found {
        let lambda = out[i].0;
        let mut psi = vec![C64::new(0.0, 0.0); out[i].1.len()];
        for (j, &(p, s)) in turn.iter().enumerate() {
            psi[p] = out[i].1[j] * s;
        }
        let before = dot(&psi, &psi).re.sqrt();
        // An orthonormal basis of the modes of λ found so far, then ψ projected off it.
        let mut basis: Vec<Vec<C64>> = Vec::new();
        for (mu, v) in &out {
            if (*mu - lambda).norm() <= 1e-8 * lambda.norm() {
                let mut q = v.clone();
                for b in &basis {
                    let d = dot(b, &q);
                    q.iter_mut().zip(b).for_each(|(a, b)| *a -= d * b);
                }
                let nq = dot(&q, &q).re.sqrt();
                if nq > 1e-8 * dot(v, v).re.sqrt() {
                    q.iter_mut().for_each(|z| *z /= nq);
                    basis.push(q);
                }
            }
        }
        for b in &basis {
            let d = dot(b, &psi);
            psi.iter_mut().zip(b).for_each(|(a, b)| *a -= d * b);
        }
        let after = dot(&psi, &psi).re.sqrt();
        if after > 1e-4 * before {
            psi.iter_mut().for_each(|z| *z /= after);
            out.push((lambda, psi));
        }
    }
    out.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
    out.truncate(count);
    out
}
