//! The linear part of a second-order system, M q̈ + C q̇ + K q, as harmonic balance reads
//! it: dense matrices, or the values on an FE rotor's structural sparse pattern, so that a
//! rotor of any size enters the balance, its condensation and Hill's operator without a
//! dense copy.

use crate::system::SecondOrderSystem;
use faer::Mat;

/// M, C, K: dense, or their values on the system's structural sparse pattern (an FE rotor:
/// no dense copy is ever made).
pub(crate) enum Linear<'a> {
    Dense([&'a Mat<f64>; 3]),
    Sparse {
        start: &'a [usize],
        rows: &'a [usize],
        values: [Vec<f64>; 3],
    },
}

impl<'a> Linear<'a> {
    /// The matrices of `system` at its current parameters, on its sparse pattern if it has one.
    pub fn of<S: SecondOrderSystem + ?Sized>(system: &'a S) -> Self {
        match system.sparse_pattern() {
            Some((start, rows)) => {
                let nnz = rows.len();
                let mut values = [vec![0.0; nnz], vec![0.0; nnz], vec![0.0; nnz]];
                let [m, c, k] = &mut values;
                system.sparse_values_into([m, c, k]);
                Linear::Sparse {
                    start,
                    rows,
                    values,
                }
            }
            None => Linear::Dense([system.mass(), system.damping(), system.stiffness()]),
        }
    }

    /// Calls `f(i, j, m, c, k)` for every stored entry (every entry of a dense matrix).
    pub fn for_each(&self, mut f: impl FnMut(usize, usize, f64, f64, f64)) {
        match self {
            Linear::Dense([m, c, k]) => {
                for j in 0..m.ncols() {
                    for i in 0..m.nrows() {
                        f(i, j, m[(i, j)], c[(i, j)], k[(i, j)]);
                    }
                }
            }
            Linear::Sparse {
                start,
                rows,
                values: [m, c, k],
            } => {
                for j in 0..start.len() - 1 {
                    for q in start[j]..start[j + 1] {
                        f(rows[q], j, m[q], c[q], k[q]);
                    }
                }
            }
        }
    }

    /// Whether C has a non-zero entry.
    pub fn damped(&self) -> bool {
        let mut any = false;
        self.for_each(|_, _, _, c, _| any |= c != 0.0);
        any
    }

    /// M and C on their non-zeros.
    pub fn mass_damping_columns(&self) -> [crate::linalg::Columns; 2] {
        let mut out = [crate::linalg::Columns::default(), Default::default()];
        match self {
            Linear::Dense([m, c, _]) => {
                out[0].fill_from(m.as_ref());
                out[1].fill_from(c.as_ref());
            }
            Linear::Sparse {
                start,
                rows,
                values,
            } => {
                for (col, v) in out.iter_mut().zip(values) {
                    col.set_pattern(start, rows);
                    col.values_mut().copy_from_slice(v);
                }
            }
        }
        out
    }

    /// Adds Λ(w) x of a full state (n DOFs per block, H harmonics) to `out`, or with
    /// `derivative = Some(s)` s · ∂Λ/∂w x: block k has cos rows (K − k²w²M) c + kwC s and
    /// sin rows (K − k²w²M) s − kwC c.
    pub fn add_balance(
        &self,
        x: &[f64],
        w: f64,
        h: usize,
        derivative: Option<f64>,
        out: &mut [f64],
    ) {
        let n = x.len() / (2 * h + 1);
        for kh in 0..=h {
            let k = kh as f64;
            let (dm, dc, dk) = match derivative {
                Some(s) => (-2.0 * k * k * w * s, k * s, 0.0),
                None => (-k * k * w * w, k * w, 1.0),
            };
            if kh == 0 {
                if dk != 0.0 {
                    self.for_each(|i, j, _, _, kv| out[i] += kv * x[j]);
                }
                continue;
            }
            let (rc, rs) = ((2 * kh - 1) * n, 2 * kh * n);
            self.for_each(|i, j, mv, cv, kv| {
                let d = dk * kv + dm * mv;
                let g = dc * cv;
                out[rc + i] += d * x[rc + j] + g * x[rs + j];
                out[rs + i] += d * x[rs + j] - g * x[rc + j];
            });
        }
    }
}
