//! NNM backbones by continuation (src/nnm/) against closed forms and a second method.

use whirl::continuation::ContinuationOptions;
use whirl::harmonic::HarmonicOptions;
use whirl::models::duffing;
use whirl::nnm::{backbone, BackboneRange};
use whirl::system::{ParamId, Silent};

/// The complete elliptic integral of the first kind K(m) = π / (2 AGM(1, √(1 − m)))
/// (Abramowitz & Stegun 17.6), to rounding.
fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..40 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// The undamped Duffing oscillator ẍ + k x + γ x³ = 0 (unit mass): x = A cn(ω₀ t, m) with
/// ω₀² = k + γA², m = γA²/(2ω₀²), so the frequency of the orbit of amplitude A is exactly
/// ω(A) = π ω₀ / (2 K(m)) (Nayfeh & Mook, *Nonlinear Oscillations*, 1979, §4.1; Kovacic &
/// Brennan, *The Duffing Equation*, 2011, §2.2). Its backbone by HB (H = 15: cn's Fourier
/// coefficients fall as the nome q^k, q ≈ m/16, so the truncation is far below 1e-12)
/// continued from the linear mode ω = 1 to ω = 2 (A up to 2.87, m up to 0.40) lies on the
/// closed form to 1e-8 relative at every point (measured 1.4e-11); the unfolding parameter stays at rounding,
/// every orbit is stable (a single-DOF conservative orbit has no other multipliers), and the
/// energy is ½ k A² + γ A⁴/4 (the turning point) to 1e-10.
#[test]
fn duffing_backbone_is_the_elliptic_closed_form() {
    let (k, gamma) = (1.0, 0.5);
    let model = duffing(1.0, 0.0, k, gamma, 0.0);
    let hb = HarmonicOptions {
        harmonics: 15,
        samples: 64,
        ..Default::default()
    };
    let opts = ContinuationOptions {
        step_max: 0.1,
        ..Default::default()
    };
    let bb = backbone(
        &model,
        &hb,
        &opts,
        1,
        |j| ParamId(format!("damping[{j}][{j}]")),
        &BackboneRange {
            start_amplitude: 1e-3,
            frequency: (0.5, 2.0),
            energy: f64::INFINITY,
        },
        &mut Silent,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    println!("{:?}, {} points", bb.status, bb.points.len());
    assert!(bb.points.len() > 10);
    assert!((bb.linear_frequency - 1.0).abs() < 1e-12);
    let last = bb.points.last().unwrap();
    assert!(
        (last.frequency - 2.0).abs() < 1e-9,
        "ends at {}",
        last.frequency
    );
    let mut worst = 0.0f64;
    for p in &bb.points {
        let a = p.amplitude.abs();
        let w0 = (k + gamma * a * a).sqrt();
        let m = gamma * a * a / (2.0 * w0 * w0);
        let exact = std::f64::consts::PI * w0 / (2.0 * elliptic_k(m));
        worst = worst.max((p.frequency / exact - 1.0).abs());
        let e = 0.5 * k * a * a + 0.25 * gamma * a.powi(4);
        assert!(
            (p.energy / e - 1.0).abs() < 1e-10,
            "energy {} vs {e}",
            p.energy
        );
        assert!(p.unfolding.abs() < 1e-9, "ε = {}", p.unfolding);
        assert!(p.initial_velocity[0].abs() < 1e-9 * a.max(1e-3));
        assert_eq!(p.stable, Some(true));
    }
    println!("worst {worst:.2e}, A up to {}", last.amplitude);
    assert!(worst < 1e-8, "{worst:e}");
    assert!(last.amplitude > 2.8);
}

/// The 2-DOF benchmark of Kerschen, Peeters, Golinval & Vakakis (2009, §3): two unit masses,
/// three unit springs (ground–1–2–ground) and a cubic spring 0.5 x₁³ from mass 1 to ground;
/// linear modes 1 (in phase) and √3 (out of phase).
fn kerschen() -> whirl::models::MechanicalModel {
    use whirl::models::nonlinear::{Attachment, PolynomialSpring};
    let m = faer::Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 });
    let k = faer::Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { -1.0 });
    whirl::models::MechanicalModel::new(
        m,
        faer::Mat::zeros(2, 2),
        k,
        vec![Box::new(PolynomialSpring::cubic(
            Attachment::Grounded(0),
            0.5,
        ))],
        vec![0.0, 0.0],
    )
}

/// Both backbones of the 2-DOF benchmark by HB (H = 9) against time integration, a method
/// that shares nothing with the balance: each orbit's initial state (q(0), q̇(0)) integrated
/// by Dormand–Prince (rtol 1e-11) over the period 2π/ω returns to itself within 1e-8 of its
/// size (measured 2.4e-10 at E ≈ 1: the HB truncation at H = 9 on these mildly anharmonic
/// orbits; 5.5e-12, the integrator's, near the linear limit), and every orbit is stable.
/// Kerschen et al.'s frequency–energy plot: the in-phase NNM S11+ hardens from 1 rad/s, the
/// out-of-phase S11− from √3, by 6.7 % and 1.2 % at E ≈ 1.03 and 1.06 J.
#[test]
fn two_dof_backbones_are_periodic_orbits_of_the_equations_of_motion() {
    for (mode, w_lin) in [(1, 1.0), (2, 3f64.sqrt())] {
        let bb = backbone(
            &kerschen(),
            &HarmonicOptions {
                harmonics: 9,
                samples: 64,
                ..Default::default()
            },
            &ContinuationOptions {
                step_max: 0.1,
                ..Default::default()
            },
            mode,
            |j| ParamId(format!("damping[{j}][{j}]")),
            &BackboneRange {
                start_amplitude: 1e-3,
                frequency: (0.5, 3.0),
                energy: 1.0,
            },
            &mut Silent,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!((bb.linear_frequency / w_lin - 1.0).abs() < 1e-12);
        let last = bb.points.last().unwrap();
        println!(
            "mode {mode}: {:?}, {} points, E {:.3} at ω = {:.5} (A = {:.4})",
            bb.status,
            bb.points.len(),
            last.energy,
            last.frequency,
            last.amplitude
        );
        assert!(last.energy > 1.0 && last.frequency > w_lin * 1.01);
        let mut worst = 0.0f64;
        assert!(bb.points.iter().all(|p| p.stable == Some(true)));
        // The first orbit, and one per decade of energy above 1e-4 J.
        let mut picked = vec![&bb.points[0]];
        for e in [1e-4, 1e-3, 1e-2, 1e-1, 1.0] {
            picked.extend(bb.points.iter().find(|p| p.energy >= e));
        }
        for p in picked {
            let w = p.frequency;
            let x0: Vec<f64> = p
                .initial_displacement
                .iter()
                .chain(&p.initial_velocity)
                .copied()
                .collect();
            let mut sys = whirl::time::StateSpace::new(kerschen(), w).unwrap();
            let mut dp = whirl::time::Dopri5::new(
                4,
                whirl::time::IntegratorOptions {
                    rtol: 1e-11,
                    atol: 1e-16,
                    ..Default::default()
                },
            );
            dp.init(&mut sys, 0.0, &x0);
            dp.set_stop(Some(std::f64::consts::TAU / w));
            let status = dp.integrate_to(&mut sys, std::f64::consts::TAU / w);
            assert!(
                matches!(status, whirl::system::Status::Success),
                "{status:?}"
            );
            let end = dp.x();
            let size = x0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let gap = (0..4).fold(0.0f64, |a, i| a.max((end[i] - x0[i]).abs())) / size;
            worst = worst.max(gap);
            println!("  ω = {w:.5}, E = {:.3e}: returns to {gap:.1e}", p.energy);
        }
        assert!(worst < 1e-8, "mode {mode}: {worst:e}");
    }
}
