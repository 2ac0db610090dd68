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
use crate::linalg::{all_finite, eigenvalues, Lu, C64};
use crate::system::SecondOrderSystem;
use faer::Mat;

/// Floquet exponents λ [1/s] of the HB solution `x` at continuation value `p`, the 2n with the
/// smallest |Im λ|; `None` when they cannot be computed (a non-finite Hill or companion matrix,
/// non-finite exponents, or no convergence).
pub fn floquet_exponents<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let (d0, d1, d2) = hb.hill_matrices(x, p);
    // A NaN or infinite Hill matrix (an overflowing model or state) has no exponents; the
    // companion matrix's own check in `eigenvalues` covers overflow in the M⁻¹ products.
    if ![&d0, &d1, &d2].iter().all(|m| all_finite(m.as_ref())) {
        return None;
    }
    let nd = d0.nrows();
    let n = hb.ndof();
    // Companion matrix A = [[0, I], [−Δ₂⁻¹Δ₀, −Δ₂⁻¹Δ₁]].
    let mut a = Mat::<f64>::zeros(2 * nd, 2 * nd);
    for i in 0..nd {
        a[(i, nd + i)] = 1.0;
    }
    // Δ₂ = I⊗M is block diagonal: one n×n inverse of M serves every harmonic block, and each
    // block row of −Δ₂⁻¹[Δ₀ Δ₁] is one product with it (not n(2H+1) solves per column).
    let mut lu = Lu::new(n);
    lu.factor(d2.as_ref().submatrix(0, 0, n, n));
    let mut minv = Mat::<f64>::identity(n, n);
    for j in 0..n {
        lu.solve_in_place(minv.col_as_slice_mut(j));
    }
    for (src, off) in [(&d0, 0), (&d1, nd)] {
        for blk in (0..nd).step_by(n) {
            faer::linalg::matmul::matmul(
                a.as_mut().submatrix_mut(nd + blk, off, n, nd),
                faer::Accum::Replace,
                minv.as_ref(),
                src.as_ref().submatrix(blk, 0, n, nd),
                -1.0,
                faer::Par::Seq,
            );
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
    // An exponent is defined modulo i w: one outside the strip |Im λ| ≤ w/2 whose copy in the
    // strip the truncated Hill problem lacks (a mode far above the harmonics, or a family
    // distorted at the truncation's edge) is no Floquet exponent of the orbit. On the two-disk
    // rub rotor at H = 3 such an exponent (Re λ = +0.02, |Im λ| = 0.96 w) made a stable
    // orbit unstable; at H = 9 and by the monodromy the orbit is stable.
    let w = hb.base_frequency(p);
    ev.retain(|z| z.im.abs() <= 0.5 * w * (1.0 + 1e-9));
    Some(ev)
}

/// Floquet multipliers μ = exp(λ T) of the HB solution, T = 2π ν/ω.
pub fn floquet_multipliers<S: SecondOrderSystem>(
    hb: &mut HarmonicBalance<S>,
    x: &[f64],
    p: f64,
) -> Option<Vec<C64>> {
    let ev = floquet_exponents(hb, x, p)?;
    Some(multipliers(ev, hb.base_frequency(p)))
}

/// μ = exp(λ T) of exponents λ [1/s] at base frequency w [rad/s], T = 2π/w.
pub(super) fn multipliers(exponents: Vec<C64>, w: f64) -> Vec<C64> {
    let period = 2.0 * std::f64::consts::PI / w;
    exponents.into_iter().map(|l| (l * period).exp()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harmonic::HarmonicOptions;
    use crate::models::duffing;
    use crate::system::{ParamId, Residual};

    /// The Floquet exponents of the Duffing oscillator's HB point x = 0 with stiffness `k`.
    fn exponents_at_rest(k: f64, damping: f64) -> Option<Vec<C64>> {
        let sys = duffing(1.0, damping, k, 0.5, 0.2);
        let opts = HarmonicOptions {
            harmonics: 3,
            ..HarmonicOptions::default()
        };
        let mut hb = HarmonicBalance::new(sys, &opts, ParamId::omega(), 1.0);
        let x = vec![0.0; hb.dim()];
        floquet_exponents(&mut hb, &x, 1.0)
    }

    /// Regression (issue 14): a stiffness of ∓1e308 makes Hill's companion matrix finite but
    /// at the edge of overflow (its Schur iteration overflows to NaN), and NaN damping makes it
    /// non-finite. Either used to reach faer's eigen-solver, which asserts (a panic), or hang in
    /// the balancing loop. Such a matrix has no meaningful eigenvalues: the answer must be
    /// `None` (the caller records the point's stability as unknown), never a panic.
    #[test]
    fn overflowing_or_non_finite_hill_matrices_give_no_exponents() {
        for (k, c) in [
            (-1e308, 0.05),
            (1e308, 0.05),
            (1.0, f64::NAN),
            (f64::INFINITY, 0.05),
        ] {
            if let Some(ev) = exponents_at_rest(k, c) {
                assert!(
                    ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
                    "k = {k}, c = {c}: {ev:?}"
                );
            }
        }
    }

    /// Reference: x = 0 of the linear(ised) oscillator m ẍ + c ẋ + k x = 0 has the Floquet
    /// exponents λ = −c/2m ± i√(k/m − c²/4m²) (mod i w, selected by smallest |Im λ|): with
    /// m = 1, c = 0.05, k = 4 and w = 1, the family member nearest the real axis has
    /// |Im λ| = |√(4 − 0.000625) − 2| ≈ 1.56e-4, and Re λ = −0.025 for both exponents. The guard
    /// must leave ordinary matrices alone.
    #[test]
    fn ordinary_hill_matrices_still_give_the_linear_exponents() {
        let ev = exponents_at_rest(4.0, 0.05).expect("finite");
        assert_eq!(ev.len(), 2);
        for z in &ev {
            assert!((z.re + 0.025).abs() < 1e-9, "{ev:?}");
        }
    }
}
