#![allow(clippy::needless_range_loop)]
//! Test-local references: a classical RK4 integrator for the equations of motion and their
//! variational equation, written independently of whirl's solvers.
#![allow(dead_code)]

use whirl::system::SecondOrderSystem;

/// Dense n×n matrix-vector product.
fn matvec(m: &faer::Mat<f64>, x: &[f64], out: &mut [f64]) {
    for i in 0..m.nrows() {
        out[i] = (0..m.ncols()).map(|j| m[(i, j)] * x[j]).sum();
    }
}

/// Solves M a = r for a (small dense Gauss elimination with partial pivoting).
fn solve_mass(m: &faer::Mat<f64>, r: &[f64]) -> Vec<f64> {
    let n = r.len();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row: Vec<f64> = (0..n).map(|j| m[(i, j)]).collect();
            row.push(r[i]);
            row
        })
        .collect();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].abs().partial_cmp(&a[j][k].abs()).unwrap())
            .unwrap();
        a.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..=n {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i][j] * x[j]).sum();
        x[i] = (a[i][n] - s) / a[i][i];
    }
    x
}

/// State derivative of M q'' + C q' + K q + f_nl(q, q') = f_ext(t), y = (q, q').
pub fn rhs<S: SecondOrderSystem>(sys: &S, omega: f64, t: f64, y: &[f64]) -> Vec<f64> {
    let n = sys.ndof();
    let (q, v) = (&y[..n], &y[n..]);
    let mut f = vec![0.0; n];
    sys.external_force_into(t, omega, &mut f);
    let mut tmp = vec![0.0; n];
    matvec(sys.stiffness(), q, &mut tmp);
    for i in 0..n {
        f[i] -= tmp[i];
    }
    matvec(sys.damping(), v, &mut tmp);
    for i in 0..n {
        f[i] -= tmp[i];
    }
    sys.nonlinear_force_into(&whirl::system::Context::of(sys, t, omega), q, v, &mut tmp);
    for i in 0..n {
        f[i] -= tmp[i];
    }
    let a = solve_mass(sys.mass(), &f);
    let mut out = v.to_vec();
    out.extend(a);
    out
}

/// Classical RK4 over [0, t_end] with `steps` steps.
pub fn rk4<F: Fn(f64, &[f64]) -> Vec<f64>>(f: F, y0: &[f64], t_end: f64, steps: usize) -> Vec<f64> {
    let h = t_end / steps as f64;
    let mut y = y0.to_vec();
    let n = y.len();
    for s in 0..steps {
        let t = s as f64 * h;
        let k1 = f(t, &y);
        let y2: Vec<f64> = (0..n).map(|i| y[i] + 0.5 * h * k1[i]).collect();
        let k2 = f(t + 0.5 * h, &y2);
        let y3: Vec<f64> = (0..n).map(|i| y[i] + 0.5 * h * k2[i]).collect();
        let k3 = f(t + 0.5 * h, &y3);
        let y4: Vec<f64> = (0..n).map(|i| y[i] + h * k3[i]).collect();
        let k4 = f(t + h, &y4);
        for i in 0..n {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    y
}

/// Initial state (q(0), q'(0)) of an HB solution with n DOFs (t = 0: θ = 0).
pub fn hb_initial_state(coef: &[f64], n: usize, base_frequency: f64) -> Vec<f64> {
    let h = (coef.len() / n - 1) / 2;
    let mut y = vec![0.0; 2 * n];
    for d in 0..n {
        y[d] = coef[d];
        for k in 1..=h {
            y[d] += coef[(2 * k - 1) * n + d];
            y[n + d] += k as f64 * base_frequency * coef[2 * k * n + d];
        }
    }
    y
}

/// Floquet multipliers of the periodic orbit through y0 (period `period`) from the monodromy
/// matrix, integrating the variational equation by RK4 with a central-difference Jacobian of
/// the right-hand side, and the eigenvalues of the 2n×2n monodromy matrix.
pub fn monodromy_multipliers<S: SecondOrderSystem>(
    sys: &S,
    omega: f64,
    y0: &[f64],
    period: f64,
    steps: usize,
) -> Vec<(f64, f64)> {
    let m = y0.len();
    let f = |t: f64, z: &[f64]| -> Vec<f64> {
        let y = &z[..m];
        let mut out = rhs(sys, omega, t, y);
        // Jacobian of the right-hand side by central differences.
        let mut jac = vec![vec![0.0; m]; m];
        for j in 0..m {
            let h = 1e-6 * (1.0 + y[j].abs());
            let mut yp = y.to_vec();
            let mut ym = y.to_vec();
            yp[j] += h;
            ym[j] -= h;
            let (fp, fm) = (rhs(sys, omega, t, &yp), rhs(sys, omega, t, &ym));
            for i in 0..m {
                jac[i][j] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        // Φ' = J Φ, Φ stored column-major after y: Φ[k][c] = z[m + c m + k].
        for c in 0..m {
            for i in 0..m {
                out.push((0..m).map(|k| jac[i][k] * z[m + c * m + k]).sum());
            }
        }
        out
    };
    // z = (y, Φ column-major: Φ[:, c] at m + c m ..).
    let mut z0 = y0.to_vec();
    for c in 0..m {
        for i in 0..m {
            z0.push(if i == c { 1.0 } else { 0.0 });
        }
    }
    let z = rk4(f, &z0, period, steps);
    let phi = faer::Mat::from_fn(m, m, |i, c| z[m + c * m + i]);
    let ev = phi.eigenvalues().unwrap();
    let mut v: Vec<(f64, f64)> = ev.iter().map(|c| (c.re, c.im)).collect();
    v.sort_by(|a, b| (b.0.hypot(b.1)).partial_cmp(&a.0.hypot(a.1)).unwrap());
    v
}
