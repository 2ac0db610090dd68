//! Galerkin mode shapes of the thin-walled beam, in ξ = x/L: sines (simply supported),
//! cantilever beam functions in a numerically stable form, the warping-torsion cantilever
//! functions (roots of their 4×4 boundary determinant), and Gauss–Legendre quadrature.

use std::f64::consts::PI;

/// Mode shape families (raw, before normalisation), in ξ = x/L.
#[derive(Clone, Debug)]
pub(super) enum Shape {
    /// sin(k ξ).
    Sine { k: f64 },
    /// Cantilever beam function cosh βξ − cos βξ − σ (sinh βξ − sin βξ) in a stable form.
    Beam {
        beta: f64,
        sigma: f64,
        one_minus_sigma: f64,
    },
    /// Warping-torsion cantilever function c₀ e^{−aξ} + c₁ e^{a(ξ−1)} + c₂ cos bξ + c₃ sin bξ.
    Warping { a: f64, b: f64, c: [f64; 4] },
}

/// k-th derivative of cos and sin at z (k = 0..3).
pub(super) fn trig_derivs(z: f64, k: usize) -> (f64, f64) {
    let (s, c) = z.sin_cos();
    match k % 4 {
        0 => (c, s),
        1 => (-s, c),
        2 => (-c, -s),
        _ => (s, -c),
    }
}

impl Shape {
    /// Value and first three ξ-derivatives at ξ.
    pub(super) fn eval(&self, xi: f64) -> [f64; 4] {
        let mut out = [0.0; 4];
        for (k, o) in out.iter_mut().enumerate() {
            *o = match *self {
                Shape::Sine { k: kk } => kk.powi(k as i32) * trig_derivs(kk * xi, k).1,
                Shape::Beam {
                    beta,
                    sigma,
                    one_minus_sigma,
                } => {
                    let (c, s) = trig_derivs(beta * xi, k);
                    let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                    beta.powi(k as i32)
                        * (0.5 * one_minus_sigma * (beta * xi).exp()
                            + 0.5 * (1.0 + sigma) * sign * (-beta * xi).exp()
                            - c
                            + sigma * s)
                }
                Shape::Warping { a, b, c } => {
                    let (cc, ss) = trig_derivs(b * xi, k);
                    let ki = k as i32;
                    c[0] * (-a).powi(ki) * (-a * xi).exp()
                        + c[1] * a.powi(ki) * (a * (xi - 1.0)).exp()
                        + b.powi(ki) * (c[2] * cc + c[3] * ss)
                }
            };
        }
        out
    }
}

/// Root k (1-based) of cos z cosh z + 1 = 0, by bisection to round-off.
pub(super) fn cantilever_root(k: usize) -> f64 {
    let f = |z: f64| z.cos() + 1.0 / z.cosh();
    let mid = (k as f64 - 0.5) * PI;
    let (mut lo, mut hi) = (mid - 0.5, mid + 0.5);
    let flo = f(lo);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if (f(m) > 0.0) == (flo > 0.0) {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

pub(super) fn beam_function(k: usize) -> Shape {
    let beta = cantilever_root(k);
    let den = beta.cosh() + beta.cos();
    Shape::Beam {
        beta,
        sigma: (beta.sinh() - beta.sin()) / den,
        one_minus_sigma: ((-beta).exp() + beta.cos() + beta.sin()) / den,
    }
}

/// Boundary-condition matrix of the warping-torsion cantilever for wavenumber b (κ² = GJL²/EΓ).
pub(super) fn warping_matrix(b: f64, kappa2: f64) -> ([[f64; 4]; 4], f64) {
    let a = (b * b + kappa2).sqrt();
    let ea = (-a).exp();
    let (sb, cb) = b.sin_cos();
    (
        [
            [1.0, ea, 1.0, 0.0],                           // φ(0) = 0
            [-a, a * ea, 0.0, b],                          // φ′(0) = 0
            [a * a * ea, a * a, -b * b * cb, -b * b * sb], // φ″(1) = 0
            [b * ea, -b, -a * sb, a * cb],                 // (κ²φ′ − φ‴)(1)/(a b) = 0
        ],
        a,
    )
}

pub(super) fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Cofactors of row `r` of a 4 × 4 matrix (a null vector when the matrix is singular).
pub(super) fn cofactors(m: &[[f64; 4]; 4], r: usize) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (c, o) in out.iter_mut().enumerate() {
        let mut s = [[0.0; 3]; 3];
        for (ii, i) in (0..4).filter(|&i| i != r).enumerate() {
            for (jj, j) in (0..4).filter(|&j| j != c).enumerate() {
                s[ii][jj] = m[i][j];
            }
        }
        let sign = if (r + c).is_multiple_of(2) { 1.0 } else { -1.0 };
        *o = sign * det3(&s);
    }
    out
}

pub(super) fn det4(m: &[[f64; 4]; 4]) -> f64 {
    let c = cofactors(m, 0);
    (0..4).map(|j| m[0][j] * c[j]).sum()
}

/// The first `count` warping-torsion cantilever functions: roots b of the 4 × 4 determinant by a
/// scan in b and bisection.
pub(super) fn warping_functions(count: usize, kappa2: f64) -> Vec<Shape> {
    let mut out = Vec::with_capacity(count);
    let f = |b: f64| det4(&warping_matrix(b, kappa2).0);
    let step = 0.01;
    let mut b0 = 1e-3;
    let mut f0 = f(b0);
    while out.len() < count {
        let b1 = b0 + step;
        let f1 = f(b1);
        if f0 == 0.0 || (f0 > 0.0) != (f1 > 0.0) {
            let (mut lo, mut hi, flo) = (b0, b1, f0);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                if m <= lo || m >= hi {
                    break;
                }
                if (f(m) > 0.0) == (flo > 0.0) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let b = 0.5 * (lo + hi);
            let (m, a) = warping_matrix(b, kappa2);
            let c = (0..4)
                .map(|r| cofactors(&m, r))
                .max_by(|x, y| {
                    let nx: f64 = x.iter().map(|v| v * v).sum();
                    let ny: f64 = y.iter().map(|v| v * v).sum();
                    nx.partial_cmp(&ny).unwrap()
                })
                .unwrap();
            out.push(Shape::Warping { a, b, c });
        }
        b0 = b1;
        f0 = f1;
    }
    out
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on Pₙ).
pub(super) fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}
