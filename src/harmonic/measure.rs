//! Measures of a periodic response given by its Fourier coefficients (c₀, c₁, s₁, …, c_H, s_H).

use std::f64::consts::PI;

/// q(θ), q'(θ), q''(θ) with θ = w t, derivatives with respect to θ. One sin/cos: the
/// multiple angles by the rotation (cos (k+1)θ, sin (k+1)θ) = R(θ) (cos kθ, sin kθ), whose
/// rounding grows as k ε (≤ 1e-13 for H ≤ 1000).
fn eval(coef: &[f64], theta: f64) -> (f64, f64, f64) {
    let (s1, c1) = theta.sin_cos();
    eval_rotated(coef, s1, c1)
}

/// [`eval`] at the angle whose sine and cosine are `s1`, `c1`.
fn eval_rotated(coef: &[f64], s1: f64, c1: f64) -> (f64, f64, f64) {
    let h = (coef.len() - 1) / 2;
    let (mut q, mut dq, mut ddq) = (coef[0], 0.0, 0.0);
    let (mut s, mut c) = (s1, c1);
    for k in 1..=h {
        let kf = k as f64;
        let (a, b) = (coef[2 * k - 1], coef[2 * k]);
        q += a * c + b * s;
        dq += kf * (-a * s + b * c);
        ddq -= kf * kf * (a * c + b * s);
        (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
    }
    (q, dq, ddq)
}

/// The true maximum over one period of |q(t)|: sampled on a grid of 16 (H + 1) points, then
/// refined by Newton's method on q'(θ) = 0 around the best sample (converges to machine
/// precision for smooth q, so the event amplitudes are not limited by the AFT sampling).
pub fn peak_amplitude(coef: &[f64]) -> f64 {
    peak(coef).1
}

/// The angle θ ∈ [0, 2π) of the maximum of |q(θ)| and that maximum, as [`peak_amplitude`].
pub fn peak(coef: &[f64]) -> (f64, f64) {
    let h = (coef.len() - 1) / 2;
    if h == 0 {
        return (0.0, coef[0].abs());
    }
    let m = 16 * (h + 1);
    let dt = 2.0 * PI / m as f64;
    let (mut best_t, mut best) = (0.0, -1.0);
    // The grid angles by rotation too (rounding ≤ m ε, far below the Newton refinement's).
    let (ds, dc) = dt.sin_cos();
    let (mut sj, mut cj) = (0.0f64, 1.0f64);
    for j in 0..m {
        let v = eval_rotated(coef, sj, cj).0.abs();
        if v > best {
            best = v;
            best_t = j as f64 * dt;
        }
        (sj, cj) = (sj * dc + cj * ds, cj * dc - sj * ds);
    }
    let mut t = best_t;
    for _ in 0..20 {
        let (_, d1, d2) = eval(coef, t);
        if d2 == 0.0 {
            break;
        }
        let step = (d1 / d2).clamp(-dt, dt);
        t -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    let refined = eval(coef, t).0.abs();
    if (t - best_t).abs() <= 1.5 * dt && refined >= best {
        (t.rem_euclid(2.0 * PI), refined)
    } else {
        (best_t, best)
    }
}

/// The state x = [q; q̇] at θ = ω t of an HB solution with `n` DOFs (blocks c₀, c₁, s₁, …
/// of n each) and base frequency ω [rad/s].
pub fn state_at(coef: &[f64], n: usize, omega: f64, theta: f64) -> Vec<f64> {
    let nb = coef.len() / n;
    let mut x = vec![0.0; 2 * n];
    let mut c: Vec<f64> = vec![0.0; nb];
    for d in 0..n {
        for (b, v) in c.iter_mut().enumerate() {
            *v = coef[b * n + d];
        }
        let (q, dq, _) = eval(&c, theta);
        x[d] = q;
        x[n + d] = omega * dq;
    }
    x
}

/// Amplitude of harmonic k: √(c_k² + s_k²) (k = 0: |c₀|).
pub fn harmonic_amplitude(coef: &[f64], k: usize) -> f64 {
    if k == 0 {
        coef[0].abs()
    } else {
        coef[2 * k - 1].hypot(coef[2 * k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_of_two_harmonics_matches_dense_search() {
        // q = 0.1 + cos θ + 0.3 sin 3θ: reference maximum by a 10⁶-point search.
        let coef = [0.1, 1.0, 0.0, 0.0, 0.0, 0.0, 0.3];
        let mut best = 0.0f64;
        for j in 0..1_000_000 {
            let t = 2.0 * PI * j as f64 / 1e6;
            best = best.max(eval(&coef, t).0.abs());
        }
        assert!((peak_amplitude(&coef) - best).abs() < 1e-10);
    }
}
