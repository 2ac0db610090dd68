//! Invariant manifolds at large amplitude by the nonlinear Galerkin method
//! (`src/nnm/galerkin.rs`), each test against a reference it does not produce: the elliptic
//! Duffing backbone, the HB backbone of the 2-DOF benchmark, the asymptotic expansion where
//! both apply, and Dormand–Prince integration of the full damped model started on the
//! manifold.

mod support;

use whirl::models::nonlinear::{Attachment, PolynomialSpring};
use whirl::models::{duffing, MechanicalModel};
use whirl::nnm::galerkin::{galerkin, GalerkinOptions};
use whirl::nnm::manifold::{expand, Style};
use whirl::system::LocalNonlinearity;

/// One RK4 step of the reduced model (ρ̇, θ̇) = `polar`(ρ) from (ρ, θ).
fn reduced_step(polar: &dyn Fn(f64) -> (f64, f64), rho: f64, theta: f64, dt: f64) -> (f64, f64) {
    let (k1, l1) = polar(rho);
    let (k2, l2) = polar(rho + 0.5 * dt * k1);
    let (k3, l3) = polar(rho + 0.5 * dt * k2);
    let (k4, l4) = polar(rho + dt * k3);
    (
        rho + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4),
        theta + dt / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4),
    )
}

fn mat(rows: &[&[f64]]) -> faer::Mat<f64> {
    faer::Mat::from_fn(rows.len(), rows.len(), |i, j| rows[i][j])
}

/// The 2-DOF benchmark of Kerschen et al. (2009) with damping matrix `c`.
fn benchmark(c: faer::Mat<f64>) -> MechanicalModel {
    MechanicalModel::new(
        mat(&[&[1.0, 0.0], &[0.0, 1.0]]),
        c,
        mat(&[&[2.0, -1.0], &[-1.0, 2.0]]),
        vec![
            Box::new(PolynomialSpring::cubic(Attachment::Grounded(0), 0.5))
                as Box<dyn LocalNonlinearity>,
        ],
        vec![0.0, 0.0],
    )
}

/// The undamped Duffing oscillator ẍ + x + 0.5x³ = 0 to amplitude 2 (ω from 1 to 1.34): at
/// every collocation amplitude the manifold is the periodic orbit, so Ω(A) is the elliptic
/// closed form (Nayfeh & Mook 1979, §4.1) to the truncation of H = 15 harmonics (cn's
/// coefficients fall as the nome, q ≈ m/16 ≤ 0.02: far below 1e-9), and R vanishes.
#[test]
fn conservative_duffing_manifold_is_the_elliptic_backbone() {
    let model = duffing(1.0, 0.0, 1.0, 0.5, 0.0);
    let opts = GalerkinOptions {
        harmonics: 15,
        nodes: 10,
        samples: 64,
    };
    let g = galerkin(&model, 1, 2.0, None, &opts).unwrap();
    let mut worst = 0.0f64;
    for j in 1..g.rho.len() {
        let a = g.amplitude_at(0, g.rho[j]);
        let w0 = (1.0 + 0.5 * a * a).sqrt();
        let m = 0.5 * a * a / (2.0 * w0 * w0);
        let exact = std::f64::consts::PI * w0 / (2.0 * support::elliptic_k(m));
        worst = worst.max((g.omega[j] / exact - 1.0).abs());
        assert!(g.rate[j].abs() < 1e-12, "R = {}", g.rate[j]);
    }
    println!("Duffing Galerkin against the elliptic closed form: {worst:.2e}");
    assert!(worst < 1e-9, "{worst}");
}

/// The benchmark's in-phase and out-of-phase manifolds (H = 9) against the HB backbone
/// (H = 9, `nnm_backbone`) at equal amplitude of the phase DOF, up to x ≈ 1 (in phase,
/// ω ≈ 1.1) and 0.6 (out of phase): the same truncated orbits; HB is interpolated (cubic)
/// between its orbits, which bounds the agreement: 1e-6 (measured 1.7e-8 and 5.0e-8).
#[test]
fn conservative_benchmark_manifolds_are_the_hb_backbones() {
    use whirl::continuation::ContinuationOptions;
    use whirl::harmonic::HarmonicOptions;
    use whirl::nnm::{backbone, BackboneRange};
    use whirl::system::{ParamId, Silent};
    let model = benchmark(faer::Mat::zeros(2, 2));
    let hb = HarmonicOptions {
        harmonics: 9,
        samples: 64,
        ..Default::default()
    };
    for (mode, rho_max, energy) in [(1, 1.0, 1.5), (2, 0.6, 1.5)] {
        let range = BackboneRange {
            start_energy: 1e-4,
            frequency: None,
            energy,
        };
        // Hill stability is not needed here (and is most of the cost).
        let opts = ContinuationOptions {
            step_max: 0.02,
            stability: false,
            ..Default::default()
        };
        let unfolding = |j| ParamId(format!("damping[{j}][{j}]"));
        let bb = backbone(&model, &hb, &opts, mode, unfolding, &range, &mut Silent).unwrap();
        let g = galerkin(
            &model,
            mode,
            rho_max,
            None,
            &GalerkinOptions {
                harmonics: 9,
                nodes: 8,
                samples: 64,
            },
        )
        .unwrap();
        let mut worst = 0.0f64;
        for j in 1..g.rho.len() {
            let a = g.amplitude_at(g.phase_dof, g.rho[j]);
            // HB's ω at amplitude a: linear interpolation between the bracketing orbits
            // refined by the cubic through four.
            let pts: Vec<(f64, f64)> = bb
                .points
                .iter()
                .map(|p| (p.amplitude.abs(), p.frequency))
                .collect();
            let i = pts
                .iter()
                .position(|p| p.0 >= a)
                .expect("HB reaches the amplitude");
            let i = i.clamp(2, pts.len() - 2);
            let s = &pts[i - 2..i + 2];
            let w: f64 = (0..4)
                .map(|k| {
                    let l: f64 = (0..4)
                        .filter(|&m| m != k)
                        .map(|m| (a - s[m].0) / (s[k].0 - s[m].0))
                        .product();
                    l * s[k].1
                })
                .sum();
            worst = worst.max((g.omega[j] / w - 1.0).abs());
        }
        println!(
            "mode {mode}: Galerkin against HB to x = {:.2}: {worst:.2e}",
            g.amplitude_at(g.phase_dof, rho_max)
        );
        assert!(worst < 1e-6, "{worst}");
    }
}

/// Where the asymptotic expansion converges, the Galerkin manifold of the damped benchmark
/// (non-proportional damping) has its backbone and decay rate: the difference is the
/// expansion's O(ρ⁸) at order 7 (1e-9 at ρ = 0.1).
#[test]
fn damped_galerkin_manifold_meets_the_asymptotic_one_at_small_amplitude() {
    use whirl::nnm::reduced_model::ReducedDynamics;
    let model = benchmark(mat(&[&[0.05, -0.02], &[-0.02, 0.04]]));
    for mode in [1, 2] {
        let e = expand(&model, mode, 7, Style::NormalForm).unwrap();
        let g = galerkin(
            &model,
            mode,
            0.2,
            None,
            &GalerkinOptions {
                harmonics: 9,
                nodes: 10,
                samples: 64,
            },
        )
        .unwrap();
        for rho in [0.02, 0.05, 0.1] {
            let (we, _, de, _) = e.polar(rho);
            let (wg, _, dg, _) = g.polar(rho);
            let tol = 1e-9 * (rho / 0.1f64).powi(6).max(1e-3);
            println!(
                "mode {mode} ρ = {rho}: Δω {:.2e}, Δ(decay) {:.2e}",
                wg - we,
                (dg - de) / rho
            );
            assert!((wg - we).abs() < tol.max(1e-11), "{wg} {we}");
            assert!(((dg - de) / rho).abs() < tol.max(1e-11), "{dg} {de}");
        }
    }
}

/// The damped benchmark's in-phase manifold to x ≈ 0.8 is invariant under the full
/// equations: Dormand–Prince (rtol 1e-12) from the manifold's state at (ρ₀, θ = 0) for
/// 10 periods stays on the state the reduced model (ρ̇ = −D(ρ), θ̇ = ω(ρ), integrated alongside
/// by RK4) predicts, to 1e-8 of the amplitude (measured 3.5e-11). The asymptotic manifold of
/// order 7 from the same amplitude strays by 2e-2 (printed; it must be worse than 1e-5): the
/// Galerkin method is what carries to large amplitude.
#[test]
fn damped_galerkin_manifold_is_invariant_under_the_full_flow() {
    use whirl::nnm::reduced_model::ReducedDynamics;
    let model = benchmark(mat(&[&[0.03, -0.01], &[-0.01, 0.03]]));
    let g = galerkin(
        &model,
        1,
        0.9,
        None,
        &GalerkinOptions {
            harmonics: 11,
            nodes: 14,
            samples: 64,
        },
    )
    .unwrap();
    let e = expand(&model, 1, 7, Style::NormalForm).unwrap();
    let rho0 = 0.85;
    // The largest gap over 10 periods between the full flow from the manifold's (ρ₀, 0) and
    // the manifold at the reduced model's (ρ(t), θ(t)), relative to ρ₀; and the final ρ.
    let stray = |polar: &dyn Fn(f64) -> (f64, f64), state: &dyn Fn(f64, f64, &mut [f64])| {
        let mut x0 = vec![0.0; 4];
        state(rho0, 0.0, &mut x0);
        let mut sys = whirl::time::StateSpace::new(model.clone(), 1.0).unwrap();
        let mut dp = whirl::time::Dopri5::new(
            4,
            whirl::time::IntegratorOptions {
                rtol: 1e-12,
                atol: 1e-15,
                ..Default::default()
            },
        );
        dp.init(&mut sys, 0.0, &x0);
        let (mut rho, mut theta, dt) = (rho0, 0.0f64, 1e-3);
        let (mut worst, mut t) = (0.0f64, 0.0);
        let mut predicted = vec![0.0; 4];
        for step in 1..=(10.0 * std::f64::consts::TAU / dt) as usize {
            (rho, theta) = reduced_step(&polar, rho, theta, dt);
            t += dt;
            if step % 500 == 0 {
                dp.set_stop(Some(t));
                assert!(matches!(
                    dp.integrate_to(&mut sys, t),
                    whirl::system::Status::Success
                ));
                state(rho, theta, &mut predicted);
                let gap = (0..4).fold(0.0f64, |a, i| a.max((dp.x()[i] - predicted[i]).abs()));
                worst = worst.max(gap / rho0);
            }
        }
        (worst, rho)
    };
    let (galerkin_gap, rho) = stray(
        &|r| {
            let (w, _, d, _) = g.polar_at(r);
            (-d, w)
        },
        &|r, th, out| g.state_at(r, th, out),
    );
    let (asymptotic_gap, _) = stray(
        &|r| {
            let (w, _, d, _) = e.polar(r);
            (-d, w)
        },
        &|r, th, out| e.state_into(whirl::linalg::C64::from_polar(r, th), out),
    );
    println!(
        "the full flow stays on the Galerkin manifold to {galerkin_gap:.2e} (ρ from {rho0} to \
         {rho:.3}), on the order-7 expansion to {asymptotic_gap:.2e}"
    );
    assert!(rho < 0.6 * rho0, "decayed to {rho}");
    assert!(galerkin_gap < 1e-8, "{galerkin_gap}");
    assert!(asymptotic_gap > 1e-5, "{asymptotic_gap}");
}

/// studies/journal_rotor_nnm.toml (seed 10): the 6-DOF Craig–Bampton model of a shaft on two
/// short journal bearings under its weight at 500 rad/s. From each manifold's state (about the
/// static equilibrium) at 95 % of its largest amplitude, Dormand–Prince (rtol 1e-10) on the
/// 6-DOF model — films, gyroscopics and all — follows the manifold at the reduced model's
/// (ρ(t), θ(t)) over 5 periods while the amplitude decays (27-fold forward, 3.5-fold backward). The gap (largest over the
/// DOFs, each relative to its orbit's size at the start) is the phase truncation's: the
/// π film's force is not smooth where its film ruptures, so its harmonics fall slowly and the
/// gap with them (forward mode, 10 amplitudes: 2.1e-2 at H = 5, 8.1e-3 at H = 9, 2.9e-3 at
/// H = 13). Asserted: H = 9 at least 1.6× closer than H = 5, and within 1.5e-2.
#[test]
fn journal_rotor_manifolds_hold_under_the_reduced_models_flow() {
    use whirl::system::{ParamId, SecondOrderSystem};
    let study = whirl::study::resolve::load(std::path::Path::new("studies/journal_rotor_nnm.toml"))
        .unwrap();
    let mut model = study.model.matrix().unwrap().clone();
    model.set_param(&ParamId("speed".into()), 500.0);
    let q0 = whirl::modal::equilibrium::static_equilibrium(&mut model).unwrap();
    let n = model.ndof();
    let gap = |mode: usize, rho_max: f64, harmonics: usize| -> f64 {
        let opts = GalerkinOptions {
            harmonics,
            nodes: 10,
            samples: 0,
        };
        let g = galerkin(&model, mode, rho_max, Some(&q0), &opts).unwrap();
        let rho0 = 0.95 * rho_max;
        let mut x0 = vec![0.0; 2 * n];
        g.state_at(rho0, 0.0, &mut x0);
        for i in 0..n {
            x0[i] += q0[i];
        }
        let mut sys = whirl::time::StateSpace::new(model.clone(), 1.0).unwrap();
        let mut dp = whirl::time::Dopri5::new(
            2 * n,
            whirl::time::IntegratorOptions {
                rtol: 1e-10,
                atol: 1e-16,
                ..Default::default()
            },
        );
        dp.init(&mut sys, 0.0, &x0);
        let period = std::f64::consts::TAU / g.lambda.im;
        let (mut rho, mut theta) = (rho0, 0.0f64);
        let dt = period / 400.0;
        let (mut worst, mut t) = (0.0f64, 0.0);
        let mut predicted = vec![0.0; 2 * n];
        let f = |r: f64| {
            let (w, _, d, _) = g.polar_at(r);
            (-d, w)
        };
        // The size of the orbit at each DOF, to measure the gap against.
        let scale: Vec<f64> = (0..2 * n)
            .map(|i| {
                (0..32)
                    .map(|l| {
                        let mut s = vec![0.0; 2 * n];
                        g.state_at(rho0, std::f64::consts::TAU * l as f64 / 32.0, &mut s);
                        s[i].abs()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        for step in 1..=2000 {
            (rho, theta) = reduced_step(&f, rho, theta, dt);
            t += dt;
            if step % 20 == 0 {
                dp.set_stop(Some(t));
                assert!(matches!(
                    dp.integrate_to(&mut sys, t),
                    whirl::system::Status::Success
                ));
                g.state_at(rho, theta, &mut predicted);
                for i in 0..2 * n {
                    let base = if i < n { q0[i] } else { 0.0 };
                    worst = worst.max((dp.x()[i] - base - predicted[i]).abs() / scale[i]);
                }
            }
        }
        println!("mode {mode}, H = {harmonics}: the 6-DOF flow follows the manifold to {worst:.2e} (ρ {rho0:.3e} → {rho:.3e})");
        assert!(rho < 0.5 * rho0, "decayed to {rho}");
        worst
    };
    for (mode, rho_max) in [(4, 1.6e-4), (3, 1.1e-4)] {
        let (coarse, fine) = (gap(mode, rho_max, 5), gap(mode, rho_max, 9));
        assert!(fine < coarse / 1.6 && fine < 1.5e-2, "{coarse} {fine}");
    }
}
