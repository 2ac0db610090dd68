#![allow(clippy::needless_range_loop)]
//! Harmonic balance and continuation validated against references whirl did not produce:
//! the exact linear FRF, the classical single-harmonic Duffing relation, time integration of
//! the HB orbit, and Floquet multipliers from the monodromy matrix.

mod common;

use whirl::continuation::ContinuationOptions;
use whirl::harmonic::response::{continue_response, ResponseCurve};
use whirl::harmonic::{HarmonicBalance, HarmonicOptions};
use whirl::models::nonlinear::{Attachment, PolynomialSpring};
use whirl::models::{duffing, MechanicalModel};
use whirl::system::{ParamId, Residual, SecondOrderSystem, Silent};

const PI: f64 = std::f64::consts::PI;

fn hb(h: usize) -> HarmonicOptions {
    HarmonicOptions {
        harmonics: h,
        ..Default::default()
    }
}

/// The Duffing oscillator of studies/duffing_frf.toml.
fn study_duffing() -> MechanicalModel {
    duffing(1.0, 0.05, 1.0, 0.5, 0.2)
}

fn frf(model: MechanicalModel, h: usize, from: f64, to: f64) -> ResponseCurve {
    continue_response(
        model,
        &hb(h),
        &ContinuationOptions::default(),
        ParamId::omega(),
        from,
        to,
        0.0,
        0,
        &mut Silent,
    )
}

fn folds(c: &ResponseCurve) -> Vec<f64> {
    c.events
        .iter()
        .filter(|e| e.kind == "fold")
        .map(|e| e.parameter)
        .collect()
}

/// Linear 2-DOF system: HB with no nonlinear element is exact, so every point must equal the
/// complex FRF |F / (K − ω²M + iωC)| (solved here by Cramer's rule on the 2×2 complex system)
/// to 1e-10 relative — the only error left is the linear solve's rounding.
#[test]
fn linear_system_matches_exact_frf() {
    let m = faer::Mat::from_fn(2, 2, |i, j| [[1.0, 0.0], [0.0, 2.0]][i][j]);
    let c = faer::Mat::from_fn(2, 2, |i, j| [[0.03, -0.01], [-0.01, 0.02]][i][j]);
    let k = faer::Mat::from_fn(2, 2, |i, j| [[2.0, -1.0], [-1.0, 1.5]][i][j]);
    let model = MechanicalModel::new(m.clone(), c.clone(), k.clone(), vec![], vec![0.1, 0.05]);
    // The corrector stops once its scaled step is below `tolerance`; a tight one makes the
    // remaining error rounding only.
    let opts = ContinuationOptions {
        tolerance: 1e-13,
        ..Default::default()
    };
    let curve = continue_response(
        model,
        &hb(3),
        &opts,
        ParamId::omega(),
        0.2,
        2.0,
        0.0,
        0,
        &mut Silent,
    );
    assert!(curve.status.is_success());
    assert!(curve.points.len() > 50);
    for p in &curve.points {
        let w = p.parameter;
        // D = K − ω²M + iωC, x = D⁻¹ f.
        let d = |i: usize, j: usize| (k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)]);
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let sub = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0, a.1 - b.1);
        let det = sub(mul(d(0, 0), d(1, 1)), mul(d(0, 1), d(1, 0)));
        let (f0, f1) = ((0.1, 0.0), (0.05, 0.0));
        let num0 = sub(mul(f0, d(1, 1)), mul(d(0, 1), f1));
        let num1 = sub(mul(d(0, 0), f1), mul(d(1, 0), f0));
        let amp = |num: (f64, f64)| num.0.hypot(num.1) / det.0.hypot(det.1);
        for (dof, exact) in [(0, amp(num0)), (1, amp(num1))] {
            let got = p.amplitudes[dof];
            assert!(
                (got - exact).abs() <= 1e-10 * exact,
                "ω={w} dof {dof}: {got} vs {exact}"
            );
        }
    }
}

/// Folds of the Duffing FRF converge as H grows (odd harmonics matter for the symmetric
/// cubic). Table printed with --nocapture. H = 7 and H = 9 agree to 1e-7 relative: the
/// harmonic content falls off geometrically for this mildly nonlinear case.
#[test]
fn duffing_folds_converge_with_harmonics() {
    let mut rows = Vec::new();
    for h in [1, 3, 5, 7, 9] {
        let f = folds(&frf(study_duffing(), h, 0.5, 2.5));
        assert_eq!(f.len(), 2, "H = {h}: {f:?}");
        rows.push((h, f[0], f[1]));
    }
    println!("  H   upper fold ω [rad/s]   lower fold ω [rad/s]");
    for (h, a, b) in &rows {
        println!("{h:>3}   {a:.12}         {b:.12}");
    }
    let d = |i: usize| (rows[i].1 - rows[i + 1].1).abs() + (rows[i].2 - rows[i + 1].2).abs();
    assert!(
        d(0) > d(1) && d(1) > d(2) && d(2) > d(3),
        "not converging: {rows:?}"
    );
    assert!(d(3) < 1e-7 * rows[4].1, "H = 7 vs 9 differ by {}", d(3));
}

/// H = 1 against the classical single-harmonic (averaging) result for
/// m x'' + c x' + k x + γ x³ = F cos ωt: [(k − mω² + ¾γa²)² + (cω)²] a² = F²
/// (Nayfeh & Mook, *Nonlinear Oscillations*, 1979, §4.1). The relation must hold at every
/// point to the corrector's accuracy (it stops when its step is below 1e-10 of the state's
/// scale, and |∂G/∂a| ≲ 1 here: |G| < 1e-10, ~1e-11 measured), and the folds must match those of the relation, found here by Newton on
/// G = 0, ∂G/∂a = 0 (1e-6 relative is the location requirement; we get ~1e-10).
#[test]
fn single_harmonic_matches_closed_form() {
    let (m, c, k, g, f) = (1.0, 0.05, 1.0, 0.5, 0.2);
    let curve = frf(duffing(m, c, k, g, f), 1, 0.5, 2.5);
    let rel = |a: f64, w: f64| {
        let s = k - m * w * w + 0.75 * g * a * a;
        (s * s + (c * w).powi(2)) * a * a - f * f
    };
    let worst = curve
        .points
        .iter()
        .map(|p| rel(p.amplitude, p.parameter).abs())
        .fold(0.0f64, f64::max);
    println!("largest |G| on the curve: {worst:e}");
    for p in &curve.points {
        assert!(
            rel(p.amplitude, p.parameter).abs() < 1e-10,
            "ω = {}: G = {:e}",
            p.parameter,
            rel(p.amplitude, p.parameter)
        );
    }
    // Closed-form folds: solve G(a, ω) = 0 and ∂G/∂a = 0 by Newton from the HB guesses.
    let ga = |a: f64, w: f64| {
        let s = k - m * w * w + 0.75 * g * a * a;
        2.0 * a * (s * s + (c * w).powi(2)) + a * a * 2.0 * s * 1.5 * g * a
    };
    for e in curve.events.iter().filter(|e| e.kind == "fold") {
        let (mut a, mut w) = (e.amplitude, e.parameter);
        for _ in 0..50 {
            let h = 1e-7;
            let (r1, r2) = (rel(a, w), ga(a, w));
            let j11 = (rel(a + h, w) - rel(a - h, w)) / (2.0 * h);
            let j12 = (rel(a, w + h) - rel(a, w - h)) / (2.0 * h);
            let j21 = (ga(a + h, w) - ga(a - h, w)) / (2.0 * h);
            let j22 = (ga(a, w + h) - ga(a, w - h)) / (2.0 * h);
            let det = j11 * j22 - j12 * j21;
            a -= (j22 * r1 - j12 * r2) / det;
            w -= (j11 * r2 - j21 * r1) / det;
        }
        assert!(
            (e.parameter - w).abs() < 1e-6 * w,
            "fold at {} vs closed form {w}",
            e.parameter
        );
        assert!(e.located);
    }
}

/// The stability flag changes only at located events, and folds bound the unstable part.
#[test]
fn stability_changes_exactly_at_events() {
    let curve = frf(study_duffing(), 7, 0.5, 2.5);
    assert_eq!(folds(&curve).len(), 2);
    let mut changes = 0;
    for w in curve.points.windows(2) {
        if w[0].stable != w[1].stable {
            changes += 1;
            assert!(
                w[0].event.is_some() || w[1].event.is_some(),
                "stability changes between ω = {} and {} without an event",
                w[0].parameter,
                w[1].parameter
            );
        }
    }
    assert_eq!(changes, 2);
    // Middle branch (between the folds along the curve) is unstable.
    let (i0, i1) = (curve.events[0].point, curve.events[1].point);
    assert!(curve.points[i0 + 1..i1]
        .iter()
        .all(|p| p.stable == Some(false)));
}

/// An HB orbit integrated over one period by a test-local RK4 returns to its start. With
/// H = 15 the truncation error of the orbit is ~1e-9 of its amplitude; RK4 with 20 000 steps
/// per period adds ~1e-12; 1e-7 leaves room for both.
#[test]
fn hb_orbit_is_periodic_in_time() {
    let curve = frf(study_duffing(), 15, 0.5, 2.5);
    let sys = study_duffing();
    for p in curve.points.iter().step_by(37) {
        let w = p.parameter;
        let y0 = common::hb_initial_state(&p.coefficients, 1, w);
        let period = 2.0 * PI / w;
        let y1 = common::rk4(|t, y| common::rhs(&sys, w, t, y), &y0, period, 20_000);
        let err = (y1[0] - y0[0]).abs().max((y1[1] - y0[1]).abs());
        let scale = y0[0].abs().max(y0[1].abs()).max(p.amplitude);
        assert!(err < 1e-7 * scale, "ω = {w}: return error {err}");
    }
}

/// Hill's multipliers agree with those of the monodromy matrix (variational equation by RK4)
/// on all three branches of the Duffing curve at ω = 1.4 [rad/s] and on both sides of a fold
/// of the 2-DOF system. 1e-5: Hill's method converges with H like the orbit itself (H = 15),
/// and RK4's error on Φ is ~1e-10 at 4 000 steps.
#[test]
fn hill_agrees_with_monodromy() {
    let check = |model: MechanicalModel, h: usize, from: f64, to: f64, at: &[f64]| {
        let n = model.ndof();
        let sys = model.clone();
        let curve = frf(model, h, from, to);
        let mut checked = 0;
        for w in curve.points.windows(2) {
            for &target in at {
                let (a, b) = (w[0].parameter, w[1].parameter);
                if (a - target) * (b - target) > 0.0 {
                    continue;
                }
                let p = &w[0];
                let y0 = common::hb_initial_state(&p.coefficients, n, p.parameter);
                let period = 2.0 * PI / p.parameter;
                let mono = common::monodromy_multipliers(&sys, p.parameter, &y0, period, 4000);
                let hill: Vec<(f64, f64)> = p.multipliers.iter().map(|z| (z[0], z[1])).collect();
                assert_eq!(hill.len(), mono.len());
                // Each monodromy multiplier has a Hill multiplier next to it.
                for y in &mono {
                    let d = hill
                        .iter()
                        .map(|x| (x.0 - y.0).hypot(x.1 - y.1))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        d < 1e-5,
                        "ω = {}: Hill {hill:?} vs monodromy {mono:?}",
                        p.parameter
                    );
                }
                checked += 1;
            }
        }
        checked
    };
    assert_eq!(check(study_duffing(), 15, 0.5, 2.5, &[1.4]), 3);
    // The 2-DOF system of studies/two_dof_internal_resonance.toml: three branches at 1.2 rad/s.
    let two = MechanicalModel::new(
        faer::Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 }),
        faer::Mat::from_fn(2, 2, |i, j| if i == j { 0.004 } else { 0.0 }),
        faer::Mat::from_fn(2, 2, |i, j| [[5.25, -4.25], [-4.25, 5.25]][i][j]),
        vec![Box::new(PolynomialSpring::cubic(
            Attachment::Grounded(0),
            0.6,
        ))],
        vec![0.03, 0.0],
    );
    assert_eq!(check(two, 9, 0.8, 1.5, &[1.2]), 3);
}

/// The analytic AFT Jacobian equals finite differences of the HB residual (for a model with
/// every element kind, including velocity dependence).
#[test]
fn aft_jacobian_matches_finite_differences() {
    use whirl::models::nonlinear::{QuadraticDamper, UnilateralSpring};
    let model = MechanicalModel::new(
        faer::Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 }),
        faer::Mat::from_fn(2, 2, |i, j| if i == j { 0.05 } else { 0.0 }),
        faer::Mat::from_fn(2, 2, |i, j| [[2.0, -1.0], [-1.0, 2.0]][i][j]),
        vec![
            Box::new(PolynomialSpring::new(
                Attachment::Between(0, 1),
                vec![0.0, 0.2, 0.5],
            )),
            Box::new(QuadraticDamper::new(Attachment::Grounded(1), 0.3)),
            Box::new(UnilateralSpring::new(Attachment::Grounded(0), 10.0, 5.0)),
        ],
        vec![0.15, 0.0],
    );
    let mut r = HarmonicBalance::new(model, &hb(4), ParamId::omega(), 0.0);
    let nd = r.dim();
    let x: Vec<f64> = (0..nd)
        .map(|i| 0.3 * ((i * 7 % 5) as f64 - 2.0) / (1 + i) as f64)
        .collect();
    let w = 1.3;
    let mut j = faer::Mat::zeros(nd, nd);
    r.jacobian_into(&x, w, j.as_mut());
    let (mut fp, mut fm) = (vec![0.0; nd], vec![0.0; nd]);
    for c in 0..nd {
        let h = 1e-6;
        let mut xp = x.clone();
        xp[c] += h;
        r.residual_into(&xp, w, &mut fp);
        xp[c] -= 2.0 * h;
        r.residual_into(&xp, w, &mut fm);
        for i in 0..nd {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (j[(i, c)] - fd).abs() < 1e-7,
                "J[{i},{c}] = {} vs {fd}",
                j[(i, c)]
            );
        }
    }
    // ∂F/∂ω, analytic linear part + differenced velocity part, against differences.
    let mut d = vec![0.0; nd];
    r.dfdp_into(&x, w, &mut d);
    r.residual_into(&x, w + 1e-6, &mut fp);
    r.residual_into(&x, w - 1e-6, &mut fm);
    for i in 0..nd {
        assert!((d[i] - (fp[i] - fm[i]) / 2e-6).abs() < 1e-6);
    }
}

/// The cusp of the single-harmonic Duffing fold curve against its closed form. With u = a²,
/// β = ¾γ, S = k − mω² + βu, the relation G(u) = u(S² + c²ω²) − F² has a triple root where
/// G = G_u = G_uu = 0: S = −βu/2, ¾β²u² = c²ω², hence
/// ω_c = (√3 c + √(3c² + 4k))/2 (m = 1), u_c = 2cω_c/(√3 β), F_c² = (4/3) u_c c² ω_c².
/// The cusp is a fold of the fold curve located to 1e-9 in arclength; F is stationary there,
/// so 1e-6 relative in F and ω is a loose bound.
#[test]
fn fold_curve_cusp_matches_closed_form() {
    use whirl::harmonic::fold_curve::fold_curve;
    let (c, k, g) = (0.05f64, 1.0f64, 0.5f64);
    let beta = 0.75 * g;
    let wc = (3f64.sqrt() * c + (3.0 * c * c + 4.0 * k).sqrt()) / 2.0;
    let uc = 2.0 * c * wc / (3f64.sqrt() * beta);
    let fc = (4.0 / 3.0 * uc * c * c * wc * wc).sqrt();
    let curve = fold_curve(
        duffing(1.0, c, k, g, 0.2),
        &hb(1),
        &ContinuationOptions::default(),
        [0.5, 2.5],
        ParamId("force".into()),
        0.2,
        0.002,
        0,
        0,
        &mut Silent,
    );
    assert!(curve.status.is_success(), "{:?}", curve.status);
    assert_eq!(curve.events.len(), 1);
    let e = &curve.events[0];
    assert!(
        (e.parameter - fc).abs() < 1e-6 * fc,
        "F {} vs {fc}",
        e.parameter
    );
    assert!((e.omega - wc).abs() < 1e-6 * wc, "ω {} vs {wc}", e.omega);
    assert!((e.amplitude - uc.sqrt()).abs() < 1e-5 * uc.sqrt());
}

/// Subharmonic bookkeeping: with base frequency ω/2 and harmonics 0..6, the period-1 Duffing
/// response is the solution whose odd harmonics vanish, so its folds must equal those of the
/// ν = 1, H = 3 computation (the same harmonics of ω) to the location tolerance.
#[test]
fn subharmonic_base_contains_period_one_response() {
    let one = folds(&frf(study_duffing(), 3, 0.5, 2.5));
    let opts = HarmonicOptions {
        harmonics: 6,
        subharmonic: 2,
        ..Default::default()
    };
    let two = continue_response(
        study_duffing(),
        &opts,
        &ContinuationOptions {
            stability: false,
            ..Default::default()
        },
        ParamId::omega(),
        0.5,
        2.5,
        0.0,
        0,
        &mut Silent,
    );
    let two = folds(&two);
    assert_eq!(one.len(), 2);
    assert_eq!(two.len(), 2);
    for (a, b) in one.iter().zip(&two) {
        assert!((a - b).abs() < 1e-8 * a, "{a} vs {b}");
    }
}
