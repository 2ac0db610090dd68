//! Upper Hessenberg matrices H: the reduction of a general matrix to H by Householder
//! similarities, the Francis double-shift QR iteration on H (no vectors) for its eigenvalues —
//! the eigenvalues of Hill matrices and state matrices ([`super::eigenvalues`]) and the Ritz
//! problem of the shift-invert Arnoldi ([`super::arnoldi`]) — and inverse iteration on H − θI
//! for the wanted eigenvectors only (O(m²) per solve).

use crate::linalg::C64;
use faer::MatRef;

/// Reduces the n×n column-major `a` in place to upper Hessenberg form by Householder
/// similarities P_k A P_k (Golub & Van Loan 2013, Alg. 7.4.2; the scaling of EISPACK's
/// `orthes`), without accumulating them: 10n³/3 flops, the eigenvalues unchanged. Entries
/// below the sub-diagonal are set to zero. `w` is scratch (n values).
pub(crate) fn reduce_to_hessenberg(a: &mut [f64], n: usize, w: &mut Vec<f64>) {
    debug_assert_eq!(a.len(), n * n);
    w.clear();
    w.resize(2 * n, 0.0);
    let (u, au) = w.split_at_mut(n);
    for k in 0..n.saturating_sub(2) {
        let scale: f64 = a[k * n + k + 1..(k + 1) * n].iter().map(|x| x.abs()).sum();
        if scale == 0.0 {
            continue;
        }
        let mut h = 0.0;
        for i in k + 1..n {
            u[i] = a[k * n + i] / scale;
            h += u[i] * u[i];
        }
        let g = if u[k + 1] >= 0.0 { -h.sqrt() } else { h.sqrt() };
        // P = I − u uᵀ / h with h = ‖u‖²/2 after the update of u[k+1].
        h -= u[k + 1] * g;
        u[k + 1] -= g;
        let uk = &u[k + 1..n];
        // From the left on columns k+1.. (column k is set below).
        for j in k + 1..n {
            let col = &mut a[j * n + k + 1..(j + 1) * n];
            let f = uk.iter().zip(col.iter()).map(|(x, y)| x * y).sum::<f64>() / h;
            col.iter_mut().zip(uk).for_each(|(c, x)| *c -= f * x);
        }
        a[k * n + k + 1] = scale * g;
        a[k * n + k + 2..(k + 1) * n].fill(0.0);
        // From the right on every row: A ← A − (A u) uᵀ / h.
        au.fill(0.0);
        for (j, &x) in (k + 1..n).zip(uk) {
            let col = &a[j * n..(j + 1) * n];
            au.iter_mut().zip(col).for_each(|(s, c)| *s += c * x);
        }
        for (j, &x) in (k + 1..n).zip(uk) {
            let f = x / h;
            let col = &mut a[j * n..(j + 1) * n];
            col.iter_mut().zip(au.iter()).for_each(|(c, s)| *c -= f * s);
        }
    }
}

/// Eigenvalues of a (small) upper Hessenberg matrix.
pub(crate) fn hessenberg_eigenvalues(h: MatRef<'_, f64>) -> Option<Vec<C64>> {
    let mut work = Vec::new();
    hessenberg_qr(h, &mut work)
}

/// Inverse iteration on H − θI for an upper Hessenberg H (O(m²) per solve: Gaussian
/// elimination with partial pivoting between neighbouring rows).
pub(crate) struct HessInverse {
    m: usize,
    /// H, row-major.
    h: Vec<f64>,
    /// max |H_ij|.
    hnorm: f64,
    a: Vec<C64>,
    x: Vec<C64>,
    /// Per elimination step: rows swapped, multiplier.
    steps: Vec<(bool, C64)>,
}

impl HessInverse {
    pub(crate) fn new(h: MatRef<'_, f64>) -> Self {
        let m = h.nrows();
        let mut hr = vec![0.0; m * m];
        let mut hnorm = 0.0f64;
        for j in 0..m {
            for i in 0..(j + 2).min(m) {
                hr[i * m + j] = h[(i, j)];
                hnorm = hnorm.max(h[(i, j)].abs());
            }
        }
        HessInverse {
            m,
            h: hr,
            hnorm,
            a: vec![C64::new(0.0, 0.0); m * m],
            x: vec![C64::new(0.0, 0.0); m],
            steps: vec![(false, C64::new(0.0, 0.0)); m],
        }
    }

    /// A unit vector s with (H − θI) s ≈ 0 (θ an eigenvalue of H to working precision).
    pub(crate) fn null_vector(&mut self, theta: C64) -> Option<Vec<C64>> {
        let m = self.m;
        // Row-major copy of H − θI (the Hessenberg part; the rest stays zero).
        let a = &mut self.a;
        for i in 0..m {
            let lo = i.saturating_sub(1);
            for j in lo..m {
                a[i * m + j] = C64::new(self.h[i * m + j], 0.0);
            }
            a[i * m + i] -= theta;
        }
        let hnorm = self.hnorm;
        let tiny = f64::EPSILON * hnorm.max(theta.norm()).max(f64::MIN_POSITIVE);
        // Eliminate the sub-diagonal, pivoting between rows k and k + 1: P(H − θI) = L U.
        // Inverse iteration solves U x = b directly (the L factor only mixes b).
        for k in 0..m.saturating_sub(1) {
            let (p, q) = (a[k * m + k], a[(k + 1) * m + k]);
            let swap = q.norm_sqr() > p.norm_sqr();
            if swap {
                for j in k..m {
                    a.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = a[k * m + k];
            let piv = if piv.norm_sqr() < tiny * tiny {
                C64::new(tiny, 0.0)
            } else {
                piv
            };
            a[k * m + k] = piv;
            let f = a[(k + 1) * m + k] / piv;
            a[(k + 1) * m + k] = C64::new(0.0, 0.0);
            self.steps[k] = (swap, f);
            if f.re != 0.0 || f.im != 0.0 {
                for j in k + 1..m {
                    let u = a[k * m + j];
                    a[(k + 1) * m + j] -= f * u;
                }
            }
        }
        if a[(m - 1) * m + m - 1].norm_sqr() < tiny * tiny {
            a[(m - 1) * m + m - 1] = C64::new(tiny, 0.0);
        }
        let x = &mut self.x;
        x.iter_mut().for_each(|v| *v = C64::new(1.0, 0.0));
        for pass in 0..2 {
            if pass > 0 {
                // x ← L⁻¹ P x (the first pass takes b = L⁻¹ P b' for some b').
                for k in 0..m.saturating_sub(1) {
                    let (swap, f) = self.steps[k];
                    if swap {
                        x.swap(k, k + 1);
                    }
                    let xk = x[k];
                    x[k + 1] -= f * xk;
                }
            }
            for i in (0..m).rev() {
                let mut acc = x[i];
                for j in i + 1..m {
                    acc -= a[i * m + j] * x[j];
                }
                x[i] = acc / a[i * m + i];
            }
            let nx = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            if !nx.is_finite() || nx == 0.0 {
                return None;
            }
            x.iter_mut().for_each(|z| *z *= 1.0 / nx);
            // One solve from b = 1 amplifies the eigenvector by ~1/(ε‖H‖) when θ is an
            // eigenvalue to working precision; a second only when it did not.
            if nx * tiny >= 1e-3 {
                break;
            }
        }
        Some(x.clone())
    }
}

/// Eigenvalues of the upper Hessenberg `h` by the Francis double-shift QR iteration without
/// accumulating transformations (Golub & Van Loan 2013, Alg. 7.5.1–7.5.2; the deflation,
/// shift and exceptional-shift rules of EISPACK's `hqr`, Wilkinson & Reinsch 1971, II/14).
/// `work` holds m² values. `None` if an eigenvalue needs more than 30 m iterations.
pub fn hessenberg_qr(h: MatRef<'_, f64>, work: &mut Vec<f64>) -> Option<Vec<C64>> {
    let m = h.nrows();
    work.clear();
    work.resize(m * m, 0.0);
    let a = work.as_mut_slice();
    let mut norm = 0.0f64;
    for i in 0..m {
        for j in i.saturating_sub(1)..m {
            a[i * m + j] = h[(i, j)];
            norm += h[(i, j)].abs();
        }
    }
    let at = |i: usize, j: usize| i * m + j;
    let mut out = vec![C64::new(0.0, 0.0); m];
    if m == 0 {
        return Some(out);
    }
    let eps = f64::EPSILON;
    let mut nn = m as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let n_ = nn as usize;
            // A negligible sub-diagonal element splits the matrix.
            let mut l = n_;
            while l >= 1 {
                let mut s = a[at(l - 1, l - 1)].abs() + a[at(l, l)].abs();
                if s == 0.0 {
                    s = norm;
                }
                if a[at(l, l - 1)].abs() <= eps * s {
                    a[at(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[at(n_, n_)];
            if l == n_ {
                out[n_] = C64::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = a[at(n_ - 1, n_ - 1)];
            let mut w = a[at(n_, n_ - 1)] * a[at(n_ - 1, n_)];
            if l == n_ - 1 {
                // A 2 × 2 block: its two eigenvalues.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    let lo = if z != 0.0 { x - w / z } else { x + z };
                    out[n_ - 1] = C64::new(x + z, 0.0);
                    out[n_] = C64::new(lo, 0.0);
                } else {
                    out[n_ - 1] = C64::new(x + p, z);
                    out[n_] = C64::new(x + p, -z);
                }
                nn -= 2;
                break;
            }
            if its >= 30 * m {
                return None;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=n_ {
                    a[at(i, i)] -= x;
                }
                let s = a[at(n_, n_ - 1)].abs() + a[at(n_ - 1, n_ - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // The double shift's first column, and two consecutive small sub-diagonal
            // elements to start the bulge at.
            let mut mm = n_ - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[at(mm, mm)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[at(mm + 1, mm)] + a[at(mm, mm + 1)];
                q = a[at(mm + 1, mm + 1)] - z - rr - ss;
                r = a[at(mm + 2, mm + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if mm == l {
                    break;
                }
                let u = a[at(mm, mm - 1)].abs() * (q.abs() + r.abs());
                let v =
                    p.abs() * (a[at(mm - 1, mm - 1)].abs() + z.abs() + a[at(mm + 1, mm + 1)].abs());
                if u <= eps * v {
                    break;
                }
                mm -= 1;
            }
            for i in mm + 2..=n_ {
                a[at(i, i - 2)] = 0.0;
                if i != mm + 2 {
                    a[at(i, i - 3)] = 0.0;
                }
            }
            // The double-shift QR step on rows and columns l..=nn, by 3 × 3 reflectors.
            let mut xk = 0.0;
            for k in mm..n_ {
                if k != mm {
                    p = a[at(k, k - 1)];
                    q = a[at(k + 1, k - 1)];
                    r = if k != n_ - 1 {
                        a[at(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    xk = p.abs() + q.abs() + r.abs();
                    if xk != 0.0 {
                        p /= xk;
                        q /= xk;
                        r /= xk;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s == 0.0 {
                    continue;
                }
                if k == mm {
                    if l != mm {
                        a[at(k, k - 1)] = -a[at(k, k - 1)];
                    }
                } else {
                    a[at(k, k - 1)] = -s * xk;
                }
                p += s;
                let (vx, vy, vz) = (p / s, q / s, r / s);
                q /= p;
                r /= p;
                // Rows k, k+1 (and k+2) over columns k..=n_, as slices (no index checks in
                // the loop: this sweep is most of the work).
                let (rk, rest) = a[k * m..].split_at_mut(m);
                let (rk1, rest) = rest.split_at_mut(m);
                let (rk, rk1) = (&mut rk[k..=n_], &mut rk1[k..=n_]);
                if k != n_ - 1 {
                    let rk2 = &mut rest[k..=n_];
                    for ((x, y), z) in rk.iter_mut().zip(rk1.iter_mut()).zip(rk2.iter_mut()) {
                        let pp = *x + q * *y + r * *z;
                        *z -= pp * vz;
                        *y -= pp * vy;
                        *x -= pp * vx;
                    }
                } else {
                    for (x, y) in rk.iter_mut().zip(rk1.iter_mut()) {
                        let pp = *x + q * *y;
                        *y -= pp * vy;
                        *x -= pp * vx;
                    }
                }
                let imax = if n_ < k + 3 { n_ } else { k + 3 };
                for i in l..=imax {
                    let row = &mut a[i * m + k..i * m + (k + 3).min(m)];
                    let mut pp = vx * row[0] + vy * row[1];
                    if k != n_ - 1 {
                        pp += vz * row[2];
                        row[2] -= pp * r;
                    }
                    row[1] -= pp * q;
                    row[0] -= pp;
                }
            }
        }
    }
    if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(out)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// The largest distance between `ours` and `theirs` matched greedily pair by pair.
    fn mismatch(ours: &[C64], theirs: &[nalgebra::Complex<f64>]) -> f64 {
        let mut used = vec![false; theirs.len()];
        let mut worst = 0.0f64;
        for z in ours {
            let (best, d) = (0..theirs.len())
                .filter(|&j| !used[j])
                .map(|j| (j, (C64::new(theirs[j].re, theirs[j].im) - z).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("one left");
            used[best] = true;
            worst = worst.max(d);
        }
        worst
    }

    /// Independent reference: nalgebra's Schur decomposition (Hessenberg reduction + QR with
    /// its own shifts) of the same matrices; eigenvalues matched pairwise to 1e-12 of ‖H‖ (both
    /// are backward stable, and these random matrices have well-separated eigenvalues).
    #[test]
    fn hessenberg_qr_matches_nalgebra() {
        let mut work = Vec::new();
        for (m, seed) in [
            (1usize, 1.0f64),
            (2, 2.0),
            (3, 3.0),
            (7, 4.0),
            (40, 5.0),
            (90, 6.0),
        ] {
            let h = Mat::from_fn(m, m, |i, j| {
                if i > j + 1 {
                    0.0
                } else {
                    ((i * 31 + j * 17) as f64 * 0.37 + seed).sin()
                }
            });
            let ours = hessenberg_qr(h.as_ref(), &mut work).expect("converges");
            let nm = nalgebra::DMatrix::from_fn(m, m, |i, j| h[(i, j)]);
            let theirs = nm.complex_eigenvalues();
            let scale = (0..m)
                .flat_map(|i| (0..m).map(move |j| (i, j)))
                .fold(0.0f64, |s, (i, j)| s.max(h[(i, j)].abs()));
            let d = mismatch(&ours, theirs.as_slice());
            assert!(d < 1e-12 * scale * m as f64, "m = {m}: off by {d:e}");
        }
    }

    /// The reduction keeps the eigenvalues: general (full) matrices, reduced and iterated here,
    /// against nalgebra's Schur form of the unreduced matrix (independent Hessenberg reduction
    /// and shifts), matched pairwise to 1e-11 of max |A| · n; and the reduced matrix is upper
    /// Hessenberg with an unchanged Frobenius norm (orthogonal similarity) to 1e-13.
    #[test]
    fn householder_reduction_keeps_the_eigenvalues() {
        let mut work = Vec::new();
        for (n, seed) in [
            (1usize, 0.3f64),
            (2, 1.1),
            (3, 0.7),
            (8, 2.0),
            (30, 3.0),
            (61, 4.0),
        ] {
            let a = Mat::from_fn(n, n, |i, j| ((i * 13 + j * 7) as f64 * 0.61 + seed).cos());
            let mut m: Vec<f64> = (0..n)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| a[(i, j)])
                .collect();
            let fro = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let before = fro(&m);
            reduce_to_hessenberg(&mut m, n, &mut work);
            assert!(
                (fro(&m) - before).abs() < 1e-13 * before.max(1.0),
                "n = {n}"
            );
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(m[j * n + i], 0.0, "n = {n}: ({i}, {j})");
                }
            }
            let h = MatRef::from_column_major_slice(&m, n, n);
            let ours = hessenberg_qr(h, &mut work).expect("converges");
            let theirs = nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)]).complex_eigenvalues();
            let d = mismatch(&ours, theirs.as_slice());
            assert!(d < 1e-11 * n as f64, "n = {n}: off by {d:e}");
        }
    }
}
