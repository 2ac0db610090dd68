//! Invariant-manifold NNMs by asymptotic expansion (`src/nnm/manifold.rs`) and by the
//! nonlinear Galerkin method (`src/nnm/galerkin.rs`), each test against a reference the
//! manifold does not produce: the Lindstedt–Poincaré coefficient and the elliptic closed form
//! of the Duffing oscillator, Shaw & Pierre's cubic graph of the 2-DOF benchmark derived by
//! hand, the HB backbone and forced response, the model's own vector field, and
//! Dormand–Prince integration of the full damped model started on the manifold.

mod support;

use whirl::linalg::C64;
use whirl::models::nonlinear::{Attachment, PolynomialSpring};
use whirl::models::{duffing, MechanicalModel};
use whirl::nnm::galerkin::{galerkin, GalerkinOptions};
use whirl::nnm::manifold::{expand, ManifoldError, Style};
use whirl::system::LocalNonlinearity;

/// ẍ + k x + γ x³ = 0: the orbit of amplitude A has ω = π ω₀ / (2 K(m)), ω₀² = k + γA²,
/// m = γA²/(2ω₀²) (Nayfeh & Mook 1979, §4.1).
fn duffing_exact(k: f64, gamma: f64, a: f64) -> f64 {
    let w0 = (k + gamma * a * a).sqrt();
    std::f64::consts::PI * w0 / (2.0 * support::elliptic_k(gamma * a * a / (2.0 * w0 * w0)))
}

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

/// The 2-DOF benchmark of Kerschen et al. (2009): unit masses, unit springs ground–1–2–ground,
/// 0.5 x₁³ to ground, with an optional damping matrix.
fn benchmark(damping: faer::Mat<f64>) -> MechanicalModel {
    MechanicalModel::new(
        mat(&[&[1.0, 0.0], &[0.0, 1.0]]),
        damping,
        mat(&[&[2.0, -1.0], &[-1.0, 2.0]]),
        vec![
            Box::new(PolynomialSpring::cubic(Attachment::Grounded(0), 0.5))
                as Box<dyn LocalNonlinearity>,
        ],
        vec![0.0, 0.0],
    )
}

/// The normal form's first nonlinear coefficient of ẍ + ω₀²x + γx³ = 0 is the
/// Lindstedt–Poincaré frequency correction: x ≈ ρ cos θ with θ̇ = ω₀ + 3γρ²/(8ω₀) (Nayfeh &
/// Mook 1979, eq. 4.1.20), and there is no decay. Exact to rounding.
#[test]
fn duffing_normal_form_is_lindstedt_poincare() {
    for (k, gamma) in [(1.0, 0.5), (4.0, -0.3), (2.5, 7.0)] {
        let model = duffing(1.0, 0.0, k, gamma, 0.0);
        let e = expand(&model, 1, 7, Style::NormalForm).unwrap();
        let beta = e.normal_form();
        let w0 = f64::sqrt(k);
        assert!((beta[0] - C64::new(0.0, w0)).norm() < 1e-14 * w0);
        let expected = 3.0 * gamma / (8.0 * w0);
        assert!(
            (beta[1].im - expected).abs() < 1e-13 * expected.abs(),
            "β₁ = {} against 3γ/(8ω₀) = {expected}",
            beta[1]
        );
        for b in &beta {
            assert!(
                b.re.abs() < 1e-12 * b.norm().max(1.0),
                "decay {b} of a conservative model"
            );
        }
    }
}

/// The reduced model's backbone against the elliptic closed form: an order-N expansion of
/// the odd Duffing force leaves the frequency wrong at O(A^{N+1}). Its error over A⁴ (order 3)
/// and over A⁶ (order 5) stays bounded as A → 0 while the amplitude falls by 16; the log–log
/// slopes are printed.
#[test]
fn duffing_backbone_converges_at_the_expansion_order() {
    let (k, gamma) = (1.0, 0.5);
    let model = duffing(1.0, 0.0, k, gamma, 0.0);
    for (order, power) in [(3usize, 4i32), (5, 6), (7, 8)] {
        let e = expand(&model, 1, order, Style::NormalForm).unwrap();
        let mut ratios = Vec::new();
        let mut errors = Vec::new();
        for rho in [0.4, 0.2, 0.1, 0.05, 0.025] {
            let (w, d) = e.backbone(rho).unwrap();
            assert_eq!(d, 0.0);
            let a = e.amplitude(0, rho);
            let err = (w - duffing_exact(k, gamma, a)).abs();
            errors.push((a, err));
            ratios.push(err / a.powi(power));
        }
        let slope = (errors[3].1 / errors[1].1).ln() / (errors[3].0 / errors[1].0).ln();
        println!("order {order}: error/A^{power} {ratios:.3?}, slope {slope:.2}");
        let (lo, hi) = ratios[1..]
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), r| (l.min(*r), h.max(*r)));
        assert!(hi < 1.5 * lo && lo > 0.0, "not O(A^{power}): {ratios:?}");
        assert!((slope - power as f64).abs() < 0.2, "slope {slope}");
    }
}

/// Shaw & Pierre's graph of the benchmark's in-phase mode, derived by hand. With mass-
/// normalised modes φ₁ = (1, 1)/√2 (ω₁ = 1), φ₂ = (1, −1)/√2 (ω₂² = 3), master coordinates
/// u = η₁, v = η̇₁ and x₁ = (η₁ + η₂)/√2, the force on mode 2 to cubic order is u³/8; writing
/// η₂ = X(u, v), η̇₂ = Y(u, v) as cubics in the invariance equations Ẋ = Y,
/// Ẏ = −3X − u³/8 with u̇ = v, v̇ = −u gives X = −u³/24 − uv²/16 and Y = −v³/16 exactly.
#[test]
fn graph_style_gives_shaw_pierre_cubic_coefficients() {
    let e = expand(&benchmark(faer::Mat::zeros(2, 2)), 1, 3, Style::Graph).unwrap();
    // W's master pair: q = φ p + conj, φ = (½, ½), so u = √2 Re p, v = −√2 Im p
    // (ω₁ = 1): p = (u − i v)/√2.
    let s2 = std::f64::consts::SQRT_2;
    let cubic = |u: f64, v: f64, component: usize| -> f64 {
        let p = C64::new(u, -v) / s2;
        let mut total = 0.0;
        for b in 0..=3 {
            let w = e.coefficient(3 - b, b);
            // η₂ = φ₂ᵀ M q, η̇₂ = φ₂ᵀ M q̇.
            let eta = (w[component] - w[component + 1]) / s2;
            total += (eta * p.powu(3 - b as u32) * p.conj().powu(b as u32)).re;
        }
        total
    };
    for (component, expected) in [
        (0usize, [-1.0 / 24.0, 0.0, -1.0 / 16.0, 0.0]),
        (2, [0.0, 0.0, 0.0, -1.0 / 16.0]),
    ] {
        // a₁u³ + a₂u²v + a₃uv² + a₄v³ from four evaluations.
        let (p10, p01) = (cubic(1.0, 0.0, component), cubic(0.0, 1.0, component));
        let (p11, p1m) = (cubic(1.0, 1.0, component), cubic(1.0, -1.0, component));
        let got = [p10, 0.5 * (p11 - p1m) - p01, 0.5 * (p11 + p1m) - p10, p01];
        for (g, x) in got.iter().zip(expected) {
            assert!((g - x).abs() < 1e-14, "{got:?} against {expected:?}");
        }
        // Quadratic terms vanish for an odd force.
        for b in 0..=2 {
            assert!(e.coefficient(2 - b, b).iter().all(|z| z.norm() < 1e-15));
        }
    }
}

/// Invariance against the model's own vector field, on a damped model with a circulatory
/// (skew) stiffness and a gyroscopic (skew) damping: at points W(p) of the manifold the
/// full equations' ẋ must equal DW·R; the defect of an order-N expansion is O(ρ^{N+1}).
/// Measured by central differences of W along the flow direction — the linearised reduced
/// model reproduces the model's eigenvalue exactly.
#[test]
fn expansion_is_invariant_under_the_full_flow() {
    let c = mat(&[&[0.02, 0.3], &[-0.3, 0.05]]);
    let mut model = benchmark(c);
    // A circulatory term: K + [[0, 0.1], [−0.1, 0]].
    let k = mat(&[&[2.0, -0.9], &[-1.1, 2.0]]);
    model = MechanicalModel::new(
        model.mass().clone(),
        model.damping().clone(),
        k,
        vec![
            Box::new(PolynomialSpring::cubic(Attachment::Grounded(0), 0.5))
                as Box<dyn LocalNonlinearity>,
            Box::new(PolynomialSpring::new(
                Attachment::Between(0, 1),
                vec![0.0, 0.3, -0.2],
            )),
        ],
        vec![0.0, 0.0],
    );
    use whirl::system::SecondOrderSystem;
    let eig =
        whirl::modal::modal::dense_eigenpairs(model.mass(), model.damping(), model.stiffness(), 2)
            .unwrap();
    for style in [Style::NormalForm, Style::Graph] {
        for mode in [1, 2] {
            for order in [3usize, 5] {
                let e = expand(&model, mode, order, style).unwrap();
                let lam = e.lambda;
                assert!(eig
                    .iter()
                    .any(|(l, _)| (l - lam).norm() < 1e-12 * lam.norm()));
                let d: Vec<f64> = [0.16, 0.08, 0.04]
                    .iter()
                    .map(|&rho| {
                        (0..8)
                            .map(|l| defect(&model, &e, C64::from_polar(rho, 0.7 * l as f64)))
                            .fold(0.0, f64::max)
                    })
                    .collect();
                let slope = (d[0] / d[2]).ln() / 4f64.ln();
                println!("{style:?} mode {mode} order {order}: defects {d:.3?}, slope {slope:.2}");
                assert!(
                    slope > order as f64 + 0.7,
                    "defect slope {slope} at order {order}"
                );
            }
        }
    }
}

/// |B DW·R − (A W + F(W))| at p, DW·R by a central difference of W along ṗ = R(p).
fn defect(model: &MechanicalModel, e: &whirl::nnm::manifold::Expansion, p: C64) -> f64 {
    use whirl::system::{Context, SecondOrderSystem};
    let n = model.ndof();
    let r = e.rate(p);
    let h = 1e-4 / r.norm().max(1e-300) * p.norm();
    let (mut xp, mut xm, mut x) = (vec![0.0; 2 * n], vec![0.0; 2 * n], vec![0.0; 2 * n]);
    e.state_into(p + r * h, &mut xp);
    e.state_into(p - r * h, &mut xm);
    e.state_into(p, &mut x);
    // Fourth-order accuracy: Richardson with h/2.
    let (mut xp2, mut xm2) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    e.state_into(p + r * (h / 2.0), &mut xp2);
    e.state_into(p - r * (h / 2.0), &mut xm2);
    let dx: Vec<f64> = (0..2 * n)
        .map(|i| {
            let d1 = (xp[i] - xm[i]) / (2.0 * h);
            let d2 = (xp2[i] - xm2[i]) / h;
            (4.0 * d2 - d1) / 3.0
        })
        .collect();
    let (q, v) = x.split_at(n);
    let mut f = vec![0.0; n];
    model.nonlinear_force_into(&Context::of(model, 0.0, 0.0), q, v, &mut f);
    let mut worst = 0.0f64;
    for i in 0..n {
        worst = worst.max((dx[i] - v[i]).abs());
        let mut res = f[i];
        for j in 0..n {
            res += model.mass()[(i, j)] * dx[n + j]
                + model.damping()[(i, j)] * v[j]
                + model.stiffness()[(i, j)] * q[j];
        }
        worst = worst.max(res.abs());
    }
    worst
}

/// Internal resonance: with ω₂ = 3ω₁ exactly (springs 1, 4 and a unit coupling … chosen so
/// that K = [[5, −4], [−4, 5]] has ω² = 1 and 9), 3λ₁ meets λ₂ at order 3.
#[test]
fn three_to_one_resonance_is_refused_with_the_pair() {
    let model = MechanicalModel::new(
        mat(&[&[1.0, 0.0], &[0.0, 1.0]]),
        faer::Mat::zeros(2, 2),
        mat(&[&[5.0, -4.0], &[-4.0, 5.0]]),
        vec![
            Box::new(PolynomialSpring::cubic(Attachment::Grounded(0), 0.5))
                as Box<dyn LocalNonlinearity>,
        ],
        vec![0.0, 0.0],
    );
    match expand(&model, 1, 5, Style::NormalForm) {
        Err(ManifoldError::InternalResonance {
            order,
            a,
            b,
            slave_mode,
            ..
        }) => {
            assert_eq!((order, a, b, slave_mode), (3, 3, 0, 2));
        }
        other => panic!("expected the 3:1 resonance, got {other:?}"),
    }
    // Mode 2 meets no combination of itself with mode 1's eigenvalue at order ≤ 5.
    assert!(expand(&model, 2, 5, Style::NormalForm).is_ok());
}

#[test]
fn non_polynomial_elements_and_bad_orders_are_refused() {
    let model = duffing(1.0, 0.0, 1.0, 0.5, 0.0);
    assert_eq!(
        expand(&model, 1, 1, Style::NormalForm).unwrap_err(),
        ManifoldError::Order(1)
    );
    assert_eq!(
        expand(&model, 2, 3, Style::NormalForm).unwrap_err(),
        ManifoldError::NoMode { mode: 2, count: 1 }
    );
    let rub = MechanicalModel::new(
        mat(&[&[1.0]]),
        faer::Mat::zeros(1, 1),
        mat(&[&[1.0]]),
        vec![Box::new(whirl::models::nonlinear::UnilateralSpring::new(
            Attachment::Grounded(0),
            0.1,
            10.0,
        )) as Box<dyn LocalNonlinearity>],
        vec![0.0],
    );
    assert_eq!(
        expand(&rub, 1, 3, Style::NormalForm).unwrap_err(),
        ManifoldError::NotPolynomial(0)
    );
}

/// The benchmark's HB backbone (H = 9, `nnm_backbone`) against the reduced model's: at each
/// HB orbit's amplitude A (phase DOF at its turning point) the ROM's ω at the same amplitude
/// (ρ found by bisection) differs by O(A⁴) at order 3 and O(A⁶) at order 5; the printed
/// ratios and slopes show it. Both families, to 0.05 (x₁ ≈ 0.2).
#[test]
fn benchmark_backbones_agree_with_hb_at_the_expansion_order() {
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
    // HB converged far below the order-5 error at A = 0.03 (~2e-12 on mode 2): the
    // corrector's tolerance is relative to the orbit's size.
    let opts = ContinuationOptions {
        step_max: 0.02,
        tolerance: 1e-13,
        ..Default::default()
    };
    for mode in [1, 2] {
        let range = BackboneRange {
            start_energy: 1e-5,
            frequency: None,
            energy: 0.03,
        };
        let unfolding = |j| ParamId(format!("damping[{j}][{j}]"));
        let bb = backbone(&model, &hb, &opts, mode, unfolding, &range, &mut Silent).unwrap();
        for (order, power) in [(3usize, 4i32), (5, 6)] {
            let e = expand(&model, mode, order, Style::NormalForm).unwrap();
            assert_eq!(e.phase_dof, bb.phase_dof);
            let mut errors = Vec::new();
            for p in &bb.points {
                let a = p.amplitude.abs();
                if !(0.004..=0.2).contains(&a) {
                    continue;
                }
                // ρ with amplitude(ρ) = A (monotone here).
                let (mut lo, mut hi) = (0.0, 2.0 * a);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if e.amplitude(e.phase_dof, mid) < a {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let w = e.backbone(0.5 * (lo + hi)).unwrap().0;
                errors.push((a, (w - p.frequency).abs()));
            }
            assert!(errors.len() > 10, "{} points", errors.len());
            // The slope between A = 0.03 and 0.1, where the errors are above HB's rounding and
            // the next order is not yet felt.
            let at = |x: f64| {
                *errors
                    .iter()
                    .min_by(|p, q| (p.0 - x).abs().total_cmp(&(q.0 - x).abs()))
                    .unwrap()
            };
            let (first, last) = (at(0.03), at(0.1));
            let slope = (last.1 / first.1).ln() / (last.0 / first.0).ln();
            let ratios: Vec<f64> = errors
                .iter()
                .step_by(errors.len() / 6)
                .map(|(a, e)| e / a.powi(power))
                .collect();
            println!("mode {mode} order {order}: error/A^{power} {ratios:.3?}, slope {slope:.2}, at A = 0.2: {:.2e}", errors.last().unwrap().1);
            assert!((slope - power as f64).abs() < 0.3, "slope {slope}");
        }
    }
}

/// The forced reduced model against the full model's HB frequency response of the damped,
/// forced Duffing oscillator (ẍ + 0.01ẋ + x + 0.5x³ = F cos Ωt, H = 9) at two load levels:
/// the peak (the FRF's upper fold) in frequency and amplitude. The load enters the ROM at
/// leading order only (ε p⁰; the neglected ε p^a p̄^b terms are O(ρ²) relative, the order of
/// the backbone's frequency shift), so the peak's error must stay below that shift
/// (Ω_peak/ω₀ − 1: 0.7 % and 4.2 % here; measured 0.12 % and 1.9 % in amplitude).
#[test]
fn forced_reduced_model_matches_the_hb_response_near_resonance() {
    use whirl::continuation::ContinuationOptions;
    use whirl::harmonic::response::continue_response;
    use whirl::harmonic::HarmonicOptions;
    use whirl::nnm::reduced_model::{reduced_model, RomOptions};
    use whirl::system::{ParamId, Silent};
    for force in [0.002, 0.005] {
        let model = duffing(1.0, 0.01, 1.0, 0.5, force);
        let hb = HarmonicOptions {
            harmonics: 9,
            samples: 64,
            ..Default::default()
        };
        let curve = continue_response(
            model.clone(),
            &hb,
            &ContinuationOptions {
                step_max: 0.01,
                ..Default::default()
            },
            ParamId::omega(),
            0.8,
            1.4,
            0.0,
            0,
            &mut Silent,
        );
        let peak = curve
            .points
            .iter()
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            .unwrap();
        let e = expand(&model, 1, 7, Style::NormalForm).unwrap();
        let rom = reduced_model(
            &model,
            &e,
            &RomOptions {
                rho_max: 0.8,
                points: 200,
                response_dof: 0,
                response_label: "0".into(),
                forced: true,
                about_origin: true,
            },
        );
        let top = rom
            .forced
            .iter()
            .flatten()
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            .unwrap();
        let (da, dw) = (
            top.amplitude / peak.amplitude - 1.0,
            top.omega / peak.parameter - 1.0,
        );
        println!(
            "F = {force}: HB peak {:.6} at {:.6}, ROM {:.6} at {:.6}: {da:.2e}, {dw:.2e}",
            peak.amplitude, peak.parameter, top.amplitude, top.omega
        );
        let shift = peak.parameter - 1.0;
        assert!(
            da.abs() < shift && dw.abs() < 0.1 * shift,
            "{da} {dw} against {shift}"
        );
        // The hardening response folds over at the larger load: its middle branch is unstable
        // (the ROM's stability flips at its folds), as HB's.
        let unstable = |s: Option<bool>| s == Some(false);
        assert_eq!(
            rom.forced.iter().flatten().any(|p| !p.stable),
            curve.points.iter().any(|p| unstable(p.stable))
        );
    }
}

/// The bundled study: the reduced model's folds lie near the full model's HB folds (the
/// lower one to 0.05 % in ω, the upper to 0.2 %: the leading-order load, see
/// `forced_reduced_model_matches_the_hb_response_near_resonance`), its CSV header is the
/// documented one, its JSON carries the overlay and replots.
#[test]
fn study_reduced_model_meets_the_full_hb_response() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, err) = support::run(
        std::path::Path::new("studies/two_dof_manifold.toml"),
        tmp.path(),
    );
    assert_eq!(code, Some(0), "{err}");
    let summary = support::read_json(&tmp.path().join("summary.json"));
    let folds = |name: &str| -> Vec<f64> {
        let a = summary["analyses"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["name"] == name)
            .unwrap();
        let mut f = support::event_parameters(a, "fold");
        f.sort_by(f64::total_cmp);
        f
    };
    let (hb, rom) = (folds("frf"), folds("in_phase"));
    assert_eq!((hb.len(), rom.len()), (2, 2), "{hb:?} {rom:?}");
    assert!(
        (rom[0] / hb[0] - 1.0).abs() < 5e-4,
        "{rom:?} against {hb:?}"
    );
    assert!(
        (rom[1] / hb[1] - 1.0).abs() < 2e-3,
        "{rom:?} against {hb:?}"
    );
    let csv = std::fs::read_to_string(tmp.path().join("in_phase.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "rho,frequency,decay_rate,damping_ratio,amplitude,energy,amp_0,amp_1"
    );
    assert_eq!(csv.lines().count(), 101);
    let json = support::read_json(&tmp.path().join("in_phase.json"));
    assert_eq!(json["overlay"]["analysis"], "frf");
    // The decay rate at small amplitude is the mode's: −Re λ.
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((first[2] + json["eigenvalue"][0].as_f64().unwrap()).abs() < 1e-6 * first[2]);
    support::assert_replots(&tmp.path().join("in_phase.json"));
}

/// Bad `invariant_manifold` keys are refused at their position, nothing written.
#[test]
fn bad_manifold_keys_are_located() {
    let study = |model_extra: &str, keys: &str| {
        format!(
            "name = \"m\"\n[model]\nkind = \"mechanical\"\nmass = [[1.0, 0.0], [0.0, 1.0]]\n\
             stiffness = [[2.0, -1.0], [-1.0, 2.0]]\n{model_extra}\n\
             [[analysis]]\nname = \"a\"\nkind = \"invariant_manifold\"\n{keys}\n"
        )
    };
    let cubic = "nonlinear = [ { kind = \"cubic_spring\", dof = 0, coefficient = 0.5 } ]";
    let cases = vec![
        (study(cubic, "amplitude = -1.0"), "10:13".to_string(), "expected an amplitude > 0"),
        (study(cubic, "amplitude = 0.5\nmode = 3"), "11:8".to_string(), "expected a mode between 1 and 2"),
        (study(cubic, "amplitude = 0.5\norder = 40"), "11:9".to_string(), "expected an order between 2 and 25"),
        (study(cubic, "amplitude = 0.5\npoints = 0"), "11:10".to_string(), "expected 1 to 100000 points"),
        (study(cubic, "amplitude = 0.5\nmethod = \"shooting\""), "11:10".to_string(), "expected `asymptotic` or `galerkin`"),
        (study(cubic, "amplitude = 0.5\noverlay = \"nothing\""), "11:11".to_string(), "earlier `frf`"),
        (study(cubic, "amplitude = 0.5\nresponse_dof = 2"), "11:16".to_string(), "DOF 2 does not exist"),
        (study(cubic, "amplitude = 0.5\nharmonics = 5"), "11:13".to_string(), "are the Galerkin manifold's"),
        (
            study(cubic, "amplitude = 0.5\nmethod = \"galerkin\"\norder = 5"),
            "12:9".to_string(),
            "the Galerkin manifold takes `harmonics`",
        ),
        (
            study(cubic, "amplitude = 0.5\nmethod = \"galerkin\"\nharmonics = 60\nnodes = 40"),
            "12:13".to_string(),
            "unknowns, solved densely",
        ),
        (
            study(cubic, "amplitude = 0.5\nspeed = 100.0"),
            "11:9".to_string(),
            "this model does not spin",
        ),
        (
            study("nonlinear = [ { kind = \"unilateral_spring\", dof = 0, gap = 0.1, stiffness = 1.0 } ]", "amplitude = 0.5"),
            "9:8".to_string(),
            "not a polynomial spring",
        ),
        (
            // K = [[5, −4], [−4, 5]]: ω₂ = 3ω₁ exactly.
            study(cubic, "amplitude = 0.5").replace("[[2.0, -1.0], [-1.0, 2.0]]", "[[5.0, -4.0], [-4.0, 5.0]]"),
            "7:1".to_string(),
            "internal resonance at order 3: 3λ + 0λ̄",
        ),
        (
            study(&format!("{cubic}\nloads = [ {{ kind = \"static\", dof = 0, force = 0.1 }} ]"), "amplitude = 0.5"),
            "10:8".to_string(),
            "expected no static or higher-harmonic load",
        ),
    ];
    support::assert_rejected(&cases);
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
