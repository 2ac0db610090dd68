//! An isotropic Jeffcott rotor with von Kármán (isotropic cubic) stiffening under a rotating
//! force, m z̈ + c ż + k z + γ |z|² z = F e^{iωt} with z = x + i y (the polynomial element over
//! two DOFs, f = γ (x² + y²)(x, y)). Its steady state is an exact circular forward whirl
//! z = A e^{iωt}: no harmonic truncation, so harmonic balance with any H must reproduce
//!
//!   r² [(k − mω² + γ r²)² + (c ω)²] = F²,   r = |A|,
//!
//! a cubic in r² (derived here: substitute z = A e^{iωt}, |z|² = r² is constant). The folds
//! of the response are where that cubic has a double root, found in the test by Newton on
//! G = 0, ∂G/∂u = 0 (u = r²), independently of the continuation.

use faer::Mat;
use whirl::continuation::ContinuationOptions;
use whirl::elements::polynomial::Polynomial;
use whirl::harmonic::response::continue_response;
use whirl::harmonic::HarmonicOptions;
use whirl::system::{HarmonicForce, LocalNonlinearity, ParamId, SecondOrderSystem, Silent};

const M: f64 = 1.0;
const C: f64 = 0.05;
const K: f64 = 1.0;
const GAMMA: f64 = 0.5;
const F: f64 = 0.2;

struct Jeffcott {
    m: Mat<f64>,
    c: Mat<f64>,
    k: Mat<f64>,
    elements: Vec<Box<dyn LocalNonlinearity>>,
    forcing: Vec<HarmonicForce>,
}

impl Jeffcott {
    fn new() -> Self {
        let diag = |v: f64| Mat::from_fn(2, 2, |i, j| if i == j { v } else { 0.0 });
        Jeffcott {
            m: diag(M),
            c: diag(C),
            k: diag(K),
            elements: vec![Box::new(Polynomial::isotropic_cubic(0, 1, GAMMA))],
            // x = F cos ωt, y = F sin ωt: a forward rotating force.
            forcing: vec![HarmonicForce {
                harmonic: 1,
                cos: vec![F, 0.0],
                sin: vec![0.0, F],
            }],
        }
    }
}

impl SecondOrderSystem for Jeffcott {
    fn ndof(&self) -> usize {
        2
    }
    fn mass(&self) -> &Mat<f64> {
        &self.m
    }
    fn damping(&self) -> &Mat<f64> {
        &self.c
    }
    fn stiffness(&self) -> &Mat<f64> {
        &self.k
    }
    fn nonlinear(&self) -> &[Box<dyn LocalNonlinearity>] {
        &self.elements
    }
    fn forcing(&self) -> &[HarmonicForce] {
        &self.forcing
    }
    fn param(&self, _: &ParamId) -> Option<f64> {
        None
    }
    fn set_param(&mut self, _: &ParamId, _: f64) -> bool {
        false
    }
    fn param_names(&self) -> Vec<String> {
        Vec::new()
    }
}

/// The HB response with `h` harmonics continued in ω from 0.5 to `to` [rad/s].
fn frf(h: usize, to: f64) -> whirl::harmonic::response::ResponseCurve {
    continue_response(
        Jeffcott::new(),
        &HarmonicOptions {
            harmonics: h,
            ..Default::default()
        },
        &ContinuationOptions::default(),
        ParamId::omega(),
        0.5,
        to,
        0.0,
        0,
        &mut Silent,
    )
}

/// G(u, ω) = u [(k − mω² + γu)² + (cω)²] − F², u = r².
fn g(u: f64, w: f64) -> f64 {
    let s = K - M * w * w + GAMMA * u;
    u * (s * s + (C * w).powi(2)) - F * F
}

/// ∂G/∂u.
fn g_u(u: f64, w: f64) -> f64 {
    let s = K - M * w * w + GAMMA * u;
    s * s + (C * w).powi(2) + 2.0 * GAMMA * u * s
}

/// Every point of the HB branch (H = 3) is the exact circle: its radius satisfies the cubic to
/// 1e-9 of F² (the corrector's tolerance; observed 4.9e-10), the other harmonics vanish to 1e-10 of r, y lags x by a quarter
/// period, and the plotted amplitude is r. The two located folds equal the double roots of
/// the cubic to 1e-6 (the event accuracy; observed 7e-14).
#[test]
fn hb_reproduces_the_exact_circular_whirl_and_its_folds() {
    let h = 3;
    let curve = frf(h, 2.5);
    assert!(curve.status.is_success(), "{:?}", curve.status);
    let n = 2;
    let mut rmax: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for p in &curve.points {
        let c = &p.coefficients;
        assert_eq!(c.len(), n * (2 * h + 1));
        let (c1x, s1x, c1y, s1y) = (c[n], c[2 * n], c[n + 1], c[2 * n + 1]);
        let r = c1x.hypot(s1x);
        rmax = rmax.max(r);
        // The cubic's residual relative to F² (a radius error near a fold is magnified by
        // 1/∂G/∂u → ∞, so the residual, not the radius, is what the corrector bounds; the
        // default corrector tolerance leaves up to 4.9e-10).
        let w = p.parameter;
        worst = worst.max(g(r * r, w).abs() / (F * F));
        assert!(
            g(r * r, w).abs() < 1e-9 * F * F,
            "ω = {w}: G/F² = {:e}",
            g(r * r, w) / (F * F)
        );
        assert!(
            (c1y + s1x).abs() < 1e-10 * r && (s1y - c1x).abs() < 1e-10 * r,
            "not a forward circle at ω = {}",
            p.parameter
        );
        for (b, v) in c.iter().enumerate() {
            if !(n..3 * n).contains(&b) {
                assert!(
                    v.abs() < 1e-10 * r,
                    "ω = {}: harmonic block {b} = {v}",
                    p.parameter
                );
            }
        }
        assert!(
            (p.amplitude - r).abs() < 1e-8 * r,
            "ω = {}: amplitude {} vs r {r}",
            p.parameter,
            p.amplitude
        );
    }
    eprintln!(
        "largest |G|/F² over {} points: {worst:.2e}",
        curve.points.len()
    );
    // The branch climbs the bent resonance: the peak is where the backbone meets the damping
    // limit, r ≈ F/(cω), well above the linear static deflection F/k.
    assert!(rmax > 10.0 * F / K, "rmax = {rmax}");
    let folds: Vec<_> = curve.events.iter().filter(|e| e.kind == "fold").collect();
    assert_eq!(folds.len(), 2, "{:?}", curve.events);
    for e in folds {
        assert!(e.located);
        // Newton on (G, G_u) = 0 in (u, ω) from the event (2 × 2, central differences).
        let (mut u, mut w) = (e.amplitude * e.amplitude, e.parameter);
        for _ in 0..60 {
            let d = 1e-7;
            let (r1, r2) = (g(u, w), g_u(u, w));
            let j11 = (g(u + d, w) - g(u - d, w)) / (2.0 * d);
            let j12 = (g(u, w + d) - g(u, w - d)) / (2.0 * d);
            let j21 = (g_u(u + d, w) - g_u(u - d, w)) / (2.0 * d);
            let j22 = (g_u(u, w + d) - g_u(u, w - d)) / (2.0 * d);
            let det = j11 * j22 - j12 * j21;
            u -= (j22 * r1 - j12 * r2) / det;
            w -= (j11 * r2 - j21 * r1) / det;
        }
        assert!(g(u, w).abs() < 1e-14 && g_u(u, w).abs() < 1e-12);
        eprintln!(
            "fold at ω = {}: relative error {:.1e}",
            e.parameter,
            (e.parameter - w).abs() / w
        );
        assert!(
            (e.parameter - w).abs() < 1e-6 * w,
            "fold at {} vs exact {w}",
            e.parameter
        );
    }
}

/// The element of four monomials over two DOFs runs through the AFT like any other: the same
/// branch with H = 1 and H = 5 agrees to 1e-10 (the solution is exactly one harmonic).
#[test]
fn harmonic_count_does_not_change_the_exact_branch() {
    let (a, b) = (frf(1, 1.0), frf(5, 1.0));
    let last = |c: &whirl::harmonic::response::ResponseCurve| c.points.last().unwrap().amplitude;
    assert!((last(&a) - last(&b)).abs() < 1e-10 * last(&a));
}
