//! Newton's method at a fixed parameter, for the first point of a branch and for landing on a
//! parameter bound.

use crate::linalg::Lu;
use crate::system::{Residual, Stats};
use faer::reborrow::ReborrowMut;

/// Options of the Newton solver.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Converged when max_i |Δu_i| ≤ tolerance · scale.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Scale of the unknowns [units of u].
    pub scale: f64,
}

/// The outcome of a Newton solve.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonReport {
    /// Whether the step criterion was met.
    pub converged: bool,
    /// Iterations done.
    pub iterations: usize,
    /// ‖F‖∞ at the returned iterate.
    pub residual: f64,
}

/// Solves F(u; p) = 0 for u in place, with a full Newton iteration (one LU per iteration).
pub fn solve<R: Residual + ?Sized>(
    r: &mut R,
    u: &mut [f64],
    p: f64,
    opts: &NewtonOptions,
    stats: &mut Stats,
) -> NewtonReport {
    let n = r.dim();
    let mut lu = Lu::new(n);
    let mut f = vec![0.0; n];
    let mut report = NewtonReport {
        converged: false,
        iterations: 0,
        residual: f64::INFINITY,
    };
    for it in 0..opts.max_iterations {
        r.residual_into(u, p, &mut f);
        stats.residuals += 1;
        report.residual = crate::linalg::norm_inf(&f);
        if !report.residual.is_finite() {
            return report;
        }
        r.jacobian_into(u, p, lu.storage_mut());
        stats.jacobians += 1;
        lu.factor_stored();
        stats.factorizations += 1;
        lu.solve_in_place(&mut f);
        for (ui, di) in u.iter_mut().zip(&f) {
            *ui -= di;
        }
        let step = crate::linalg::norm_inf(&f);
        stats.newton_iterations += 1;
        report.iterations = it + 1;
        if !step.is_finite() {
            return report;
        }
        if step <= opts.tolerance * opts.scale {
            r.residual_into(u, p, &mut f);
            stats.residuals += 1;
            report.residual = crate::linalg::norm_inf(&f);
            report.converged = report.residual.is_finite();
            return report;
        }
    }
    report
}

/// Solves F(u; p) = 0 with u[`held`] = `value` and p free: Newton on the bordered system
/// [F(u; p); u_held − value] in (u, p), from the guess (`u`, `p`) — the point of a branch
/// where one unknown (an orbit's amplitude) takes a given value. A step that would move p by
/// more than `max_p_change` · |p| is scaled down to it (near a bifurcation p moves by
/// O(value²), and the full step's higher-order terms could fling it). Converged when the
/// largest change of u is ≤ `tolerance` · |value|; `None` after 200 iterations or on a
/// non-finite step.
pub fn solve_holding<R: Residual + ?Sized>(
    r: &mut R,
    mut u: Vec<f64>,
    mut p: f64,
    (held, value): (usize, f64),
    tolerance: f64,
    max_p_change: Option<f64>,
) -> Option<(Vec<f64>, f64)> {
    let n = r.dim();
    let mut lu = Lu::new(n + 1);
    let mut f = vec![0.0; n + 1];
    let mut col = vec![0.0; n];
    for _ in 0..200 {
        r.residual_into(&u, p, &mut f[..n]);
        f[n] = u[held] - value;
        {
            let mut jac = lu.storage_mut();
            jac.fill(0.0);
            r.jacobian_into(&u, p, jac.rb_mut().submatrix_mut(0, 0, n, n));
            r.dfdp_into(&u, p, &mut col);
            for (i, v) in col.iter().enumerate() {
                jac[(i, n)] = *v;
            }
            jac[(n, held)] = 1.0;
        }
        lu.factor_stored();
        lu.solve_in_place(&mut f);
        if !f.iter().all(|v| v.is_finite()) {
            return None;
        }
        let alpha = max_p_change.map_or(1.0, |c| (c * p.abs() / f[n].abs()).min(1.0));
        for (ui, d) in u.iter_mut().zip(&f) {
            *ui -= alpha * d;
        }
        p -= alpha * f[n];
        let step = alpha * crate::linalg::norm_inf(&f[..n]);
        if alpha == 1.0 && step <= tolerance * value.abs() {
            return Some((u, p));
        }
    }
    None
}
