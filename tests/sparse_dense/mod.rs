//! The one check that a sparse global matrix equals its dense twin.

use faer::sparse::SparseColMat;
use faer::Mat;

/// `sparse` equals `dense` entry for entry: exactly when `exact` (the same additions in the
/// same order), else to 1e-15 of each column's largest dense entry (Ω Σ G_e against Σ Ω G_e:
/// one rounding). `what` names the matrix in the failure message.
pub fn assert_sparse_equals_dense(
    what: &str,
    sparse: &SparseColMat<usize, f64>,
    dense: &Mat<f64>,
    exact: bool,
) {
    let sd = sparse.to_dense();
    let n = dense.nrows();
    for j in 0..n {
        let scale = (0..n).fold(0.0f64, |m, i| m.max(dense[(i, j)].abs()));
        for i in 0..n {
            let (a, b) = (sd[(i, j)], dense[(i, j)]);
            if exact {
                assert_eq!(a, b, "{what} ({i}, {j})");
            } else {
                assert!(
                    (a - b).abs() <= 1e-15 * scale,
                    "{what} ({i}, {j}): {a} vs {b}"
                );
            }
        }
    }
}
