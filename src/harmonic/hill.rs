//! Stability of harmonic-balance solutions by Hill's method.
//!
//! A perturbation e^{λt} p(t) with p periodic, expanded on the same harmonics as the solution,
//! gives the quadratic eigenproblem (Δ₂ λ² + Δ₁ λ + Δ₀) v = 0 (see
//! [`super::balance::HarmonicBalance::hill_matrices`]). It is linearised to the first-order
//! companion form of size 2n(2H+1). Its eigenvalues come in families λ + i k w; of the
//! 2n(2H+1) eigenvalues the 2n physically meaningful Floquet exponents are the ones with the
//! smallest |Im λ| (the standard selection; Moore 2005, Lazarus & Thomas 2010, *C. R. Méc.*
//! 338:510). The Floquet multipliers are μ = exp(λ T) with T = 2π/w, the base period.

use super::balance::HarmonicBalance;
use crate::linalg::{eigenvalues, Lu, C64};
use crate::system::SecondOrderSystem;
use faer::Mat;

/// Floquet exponents λ [1/s] of the HB solution `x` at continuation value `p`, the 2n with the
/// smallest |Im λ|.
pub fn floquet_exponents<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let (d0, d1, d2) = hb.hill_matrices(x, p);
    let nd = d0.nrows();
    let n = hb.ndof();
    // Companion matrix A = [[0, I], [−Δ₂⁻¹Δ₀, −Δ₂⁻¹Δ₁]].
    let mut a = Mat::<f64>::zeros(2 * nd, 2 * nd);
    for i in 0..nd {
        a[(i, nd + i)] = 1.0;
    }
    // Δ₂ = I⊗M is block diagonal: one n×n factorisation of M serves every harmonic block.
    let mut lu = Lu::new(n);
    lu.factor(d2.as_ref().submatrix(0, 0, n, n));
    let mut col = vec![0.0; n];
    for (src, off) in [(&d0, 0), (&d1, nd)] {
        for j in 0..nd {
            for blk in (0..nd).step_by(n) {
                for i in 0..n {
                    col[i] = -src[(blk + i, j)];
                }
                lu.solve_in_place(&mut col);
                for i in 0..n {
                    a[(nd + blk + i, off + j)] = col[i];
                }
            }
        }
    }
    let mut ev = eigenvalues(a.as_ref())?;
    if ev.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return None;
    }
    ev.sort_by(|a, b| {
        a.im.abs()
            .partial_cmp(&b.im.abs())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(b.re.partial_cmp(&a.re).unwrap_or(std::cmp::Ordering::Equal))
    });
    ev.truncate(2 * n);
    Some(ev)
}

/// Floquet multipliers μ = exp(λ T) of the HB solution, T = 2π ν/ω.
pub fn floquet_multipliers<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let period = 2.0 * std::f64::consts::PI / hb.base_frequency(p);
    let ev = floquet_exponents(hb, x, p)?;
    Some(ev.into_iter().map(|l| (l * period).exp()).collect())
}
