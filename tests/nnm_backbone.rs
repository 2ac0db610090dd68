//! NNM backbones by continuation (src/nnm/) against closed forms and a second method.

use whirl::continuation::ContinuationOptions;
use whirl::harmonic::HarmonicOptions;
use whirl::models::duffing;
use whirl::nnm::{backbone, BackboneRange};
use whirl::system::{ParamId, Silent};

/// The undamped Duffing oscillator ẍ + k x + γ x³ = 0 (unit mass): x = A cn(ω₀ t, m) with
/// ω₀² = k + γA², m = γA²/(2ω₀²), so the frequency of the orbit of amplitude A is exactly
/// ω(A) = π ω₀ / (2 K(m)) (Nayfeh & Mook, *Nonlinear Oscillations*, 1979, §4.1; Kovacic &
/// Brennan, *The Duffing Equation*, 2011, §2.2). Its backbone by HB (H = 15: cn's Fourier
/// coefficients fall as the nome q^k, q ≈ m/16, so the truncation is far below 1e-12)
/// continued from the linear mode ω = 1 to ω = 2 (A up to 2.87, m up to 0.40) lies on the
/// closed form to 1e-8 relative at every point (measured 2.0e-11); the unfolding parameter stays at rounding,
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
            start_energy: 1e-6,
            frequency: Some((0.5, 2.0)),
            energy: f64::INFINITY,
        },
        &mut Silent,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!((bb.linear_frequency - 1.0).abs() < 1e-12);
    assert_duffing_closed_form(&bb, (k, gamma), 1e-10, 1e-9);
}

/// Asserts the Duffing backbone `bb` (ẍ + k x + γ x³ = 0, unit mass) ends at ω = 2 with
/// amplitudes past 2.8, every orbit stable with ε at rounding (`eps`), its energy
/// ½ k A² + γ A⁴/4 to `energy` relative, its frequency π ω₀ / (2 K(m)) to 1e-8 relative;
/// returns the worst frequency error.
fn assert_duffing_closed_form(
    bb: &whirl::nnm::Backbone,
    (k, gamma): (f64, f64),
    energy: f64,
    eps: f64,
) -> f64 {
    assert!(bb.points.len() > 10, "{:?}", bb.status);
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
        let exact = std::f64::consts::PI * w0 / (2.0 * support::elliptic_k(m));
        worst = worst.max((p.frequency / exact - 1.0).abs());
        let e = 0.5 * k * a * a + 0.25 * gamma * a.powi(4);
        assert!(
            (p.energy / e - 1.0).abs() < energy,
            "energy {} vs {e}",
            p.energy
        );
        assert!(p.unfolding.abs() < eps, "ε = {}", p.unfolding);
        assert!(p.initial_velocity[0].abs() < 1e-9 * a.max(1e-3));
        assert_eq!(p.stable, Some(true));
    }
    println!(
        "{} points, worst {worst:.2e}, A up to {}",
        bb.points.len(),
        last.amplitude
    );
    assert!(worst < 1e-8, "{worst:e}");
    assert!(last.amplitude > 2.8);
    worst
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
                start_energy: 1e-6,
                frequency: Some((0.5, 3.0)),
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
            let gap = return_gap(&x0, w);
            worst = worst.max(gap);
            println!("  ω = {w:.5}, E = {:.3e}: returns to {gap:.1e}", p.energy);
        }
        assert!(worst < 1e-8, "mode {mode}: {worst:e}");
    }
}

mod support;

/// The orbit of initial state `x0` of the Kerschen system integrated over 2π/ω by
/// Dormand–Prince (rtol 1e-11): its largest gap to `x0`, relative to the largest entry.
fn return_gap(x0: &[f64], w: f64) -> f64 {
    let mut sys = whirl::time::StateSpace::new(kerschen(), w).unwrap();
    let mut dp = whirl::time::Dopri5::new(
        4,
        whirl::time::IntegratorOptions {
            rtol: 1e-11,
            atol: 1e-16,
            ..Default::default()
        },
    );
    let period = std::f64::consts::TAU / w;
    dp.init(&mut sys, 0.0, x0);
    dp.set_stop(Some(period));
    assert!(matches!(
        dp.integrate_to(&mut sys, period),
        whirl::system::Status::Success
    ));
    let size = x0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    (0..4).fold(0.0f64, |a, i| a.max((dp.x()[i] - x0[i]).abs())) / size
}

/// studies/two_dof_nnm.toml from the command line: both backbones from 1e-4 J to past 10 J,
/// frequencies rising from the linear ones (1 and √3 rad/s) along the branch, every orbit
/// stable, and the CSV's initial states periodic orbits of the equations of motion: the
/// highest-energy orbit of each (E ≈ 10 J, amplitudes to 3.4) integrated by Dormand–Prince
/// over 2π/ω returns within 1e-6 of its size (measured 2.8e-7 and 6.8e-9; H = 9 truncates the
/// strongly anharmonic in-phase orbit there; the shooting families' orbits are the
/// integrator's own). Its JSON replots.
#[test]
fn two_dof_nnm_study_writes_periodic_orbits() {
    let file = format!("{}/studies/two_dof_nnm.toml", env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(std::path::Path::new(&file), &out);
    assert_eq!(code, Some(0), "{err}");
    for (name, w_lin) in [
        ("in_phase", 1.0),
        ("out_of_phase", 3f64.sqrt()),
        ("in_phase_shooting", 1.0),
        ("out_of_phase_shooting", 3f64.sqrt()),
    ] {
        let csv = std::fs::read_to_string(out.join(format!("{name}.csv"))).unwrap();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next().unwrap(),
            "energy,frequency,amplitude,stable,q0_0,q0_1,v0_0,v0_1"
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let (first, last) = (&rows[0], rows.last().unwrap());
        assert!((first[0] / 1e-4 - 1.0).abs() < 1e-3, "first E {}", first[0]);
        // The family stops at its first orbit past 10 J.
        let before = &rows[rows.len() - 2];
        assert!(last[0] >= 10.0 && before[0] < 10.0, "last E {}", last[0]);
        assert!((first[1] / w_lin - 1.0).abs() < 1e-4);
        assert!(rows
            .windows(2)
            .all(|w| w[1][1] >= w[0][1] && w[1][0] > w[0][0]));
        assert!(rows.iter().all(|r| r[3] == 1.0));
        let gap = return_gap(&last[4..8], last[1]);
        println!(
            "{name}: {} orbits, ω {:.5} at E {:.3}: returns to {gap:.1e}",
            rows.len(),
            last[1],
            last[0]
        );
        assert!(gap < 1e-6, "{name}: {gap:e}");
        support::assert_replots(&out.join(format!("{name}.json")));
    }
}

/// Impossible backbones are errors at their key (exit 2, nothing written).
#[test]
fn bad_backbones_are_located_errors() {
    let file = format!("{}/studies/two_dof_nnm.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(file).unwrap();
    let study = &text[..text.find("[[analysis]]\nname = \"out_of_phase\"").unwrap()];
    let line = |t: &str, pat: &str| t.lines().position(|l| l.contains(pat)).unwrap() + 1;
    let cases: Vec<(String, usize, &str)> = [
        (
            "mode = 1",
            "mode = 3",
            "mode = 3",
            "expected a mode between 1 and 2",
        ),
        (
            "energy = [1.0e-4, 10.0]",
            "energy = [1.0, 0.5]",
            "energy =",
            "0 < from < to",
        ),
        (
            "harmonics = 9",
            "harmonics = 9\nfrequency = [2.0, 1.0]",
            "frequency =",
            "0 < lo < hi",
        ),
        (
            "harmonics = 9",
            "harmonics = 9\ncondense = true",
            "condense",
            "expected `condense` only on",
        ),
        (
            "stiffness = [[2.0, -1.0], [-1.0, 2.0]]",
            "stiffness = [[2.0, -1.0], [-1.0, 2.0]]\ndamping = [[0.1, 0.0], [0.0, 0.0]]",
            "kind = \"nnm_backbone\"",
            "expected a model without damping",
        ),
        (
            "stiffness = [[2.0, -1.0], [-1.0, 2.0]]",
            "stiffness = [[2.0, -1.0], [-1.0, 2.0]]\nforcing = { amplitude = [1.0, 0.0] }",
            "kind = \"nnm_backbone\"",
            "without harmonic forcing",
        ),
        ("mode = 1", "mode = 1\nenergies = 2", "energies", "energies"),
        (
            "mode = 1",
            "mode = 1\nbranch_point = 0",
            "branch_point",
            "expected the number of a branch point",
        ),
        (
            "mode = 1",
            "mode = 1\nbranch_point = 1\nmethod = \"shooting\"",
            "branch_point",
            "branch switching runs on the harmonic balance",
        ),
        (
            "mode = 1",
            "mode = 1\nmethod = \"collocation\"",
            "method",
            "expected `harmonic_balance` or `shooting`",
        ),
        (
            "mode = 1",
            "mode = 1\nintegrator = { rtol = 1e-8 }",
            "integrator",
            "expected `method = \"shooting\"` with it",
        ),
        (
            "mode = 1",
            "mode = 1\nmethod = \"shooting\"\nintegrator = { rtol = -1.0 }",
            "integrator",
            "rtol: expected a number in (0, 1)",
        ),
        (
            "mode = 1",
            "mode = 1\nmethod = \"shooting\"\nintegrator = { kind = \"newmark\", step = 1e-3 }",
            "integrator",
            "expected `kind = \"dormand_prince\"`",
        ),
    ]
    .iter()
    .map(|(from, to, at, msg)| {
        let t = study.replacen(from, to, 1);
        let l = line(&t, at);
        (t, l, *msg)
    })
    .collect();
    support::assert_rejected(&cases);
}

/// The Duffing backbone of the closed-form test above by shooting instead of HB
/// (Dormand–Prince at rtol 1e-11, no harmonic truncation): every orbit's frequency is
/// π ω₀ / (2 K(m)) at its amplitude to 1e-8 relative (measured ~1e-10: the integrator's
/// tolerance), its energy ½ k A² + γ A⁴/4, ε at rounding, and the result says `shooting`.
#[test]
fn duffing_backbone_by_shooting_is_the_elliptic_closed_form() {
    let (k, gamma) = (1.0, 0.5);
    let model = duffing(1.0, 0.0, k, gamma, 0.0);
    let opts = ContinuationOptions {
        step_max: 0.1,
        ..Default::default()
    };
    let bb = whirl::nnm::backbone_by_shooting(
        &model,
        &whirl::time::ShootingOptions::default(),
        &opts,
        1,
        |j| ParamId(format!("damping[{j}][{j}]")),
        &BackboneRange {
            start_energy: 1e-6,
            frequency: Some((0.5, 2.0)),
            energy: f64::INFINITY,
        },
        &mut Silent,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(bb.method, "shooting");
    assert_duffing_closed_form(&bb, (k, gamma), 1e-9, 1e-8);
}

/// HB backbone = shooting backbone on the 2-DOF benchmark (the cross-check of two
/// methods that share only the model): both families of both modes to 10 J, the shooting
/// family's frequency at each HB point's energy (cubic Lagrange interpolation in E over the
/// four nearest shooting points) equal to the HB frequency to 1e-6 relative, and every orbit
/// stable by both. Measured: 7.3e-9 out of phase, 8.2e-9 in phase (steps of at most 2 % of
/// the orbit's size for shooting, 10 % for HB; with steps of 20 % the interpolation's gap
/// was 2.5e-7, not the balance's truncation, which did not move it from H = 9 to H = 15).
#[test]
fn two_dof_backbones_by_hb_and_by_shooting_agree() {
    let model = kerschen();
    let range = BackboneRange {
        start_energy: 1e-4,
        frequency: None,
        energy: 10.0,
    };
    let opts = ContinuationOptions {
        step_max: 0.1,
        ..Default::default()
    };
    // The shooting family sampled 5× finer, so that interpolating it costs ~1e-10.
    let dense = ContinuationOptions {
        step_max: 0.02,
        ..Default::default()
    };
    let hb = HarmonicOptions {
        harmonics: 9,
        ..Default::default()
    };
    let unfolding = |j| ParamId(format!("damping[{j}][{j}]"));
    for mode in [1, 2] {
        let by_hb = backbone(&model, &hb, &opts, mode, unfolding, &range, &mut Silent).unwrap();
        let by_shooting = whirl::nnm::backbone_by_shooting(
            &model,
            &whirl::time::ShootingOptions::default(),
            &dense,
            mode,
            unfolding,
            &range,
            &mut Silent,
        )
        .unwrap();
        assert!(by_shooting.status.is_success(), "{:?}", by_shooting.status);
        let s: Vec<(f64, f64)> = by_shooting
            .points
            .iter()
            .map(|p| (p.energy, p.frequency))
            .collect();
        let mut worst = 0.0f64;
        let mut compared = 0;
        for p in &by_hb.points {
            let x = p.energy;
            let Some(k) = s.windows(2).position(|w| w[0].0 <= x && x <= w[1].0) else {
                continue;
            };
            if k == 0 || k + 2 >= s.len() {
                continue;
            }
            let nodes = &s[k - 1..k + 3];
            let w: f64 = (0..4)
                .map(|a| {
                    let l: f64 = (0..4)
                        .filter(|&b| b != a)
                        .map(|b| (x - nodes[b].0) / (nodes[a].0 - nodes[b].0))
                        .product();
                    l * nodes[a].1
                })
                .sum();
            worst = worst.max((w / p.frequency - 1.0).abs());
            compared += 1;
        }
        println!(
            "mode {mode}: {} HB and {} shooting points, {compared} compared, worst {worst:.2e}",
            by_hb.points.len(),
            by_shooting.points.len()
        );
        assert!(compared > 20);
        assert!(worst < 1e-6, "mode {mode}: {worst:e}");
        assert!(by_shooting.points.iter().all(|p| p.stable == Some(true)));
    }
}

/// A shooting backbone's `integrator` keys reach its Dormand–Prince (the rest stay the
/// defaults, rtol 1e-11 and atol 1e-13).
#[test]
fn shooting_backbone_takes_the_integrator_keys() {
    let file = format!("{}/studies/two_dof_nnm.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(file).unwrap().replace(
        "integrator = { rtol = 1e-11, atol = 1e-13 }",
        "integrator = { rtol = 1e-7 }",
    );
    let study = whirl::study::resolve("nnm.toml", &text).unwrap();
    let a = study
        .analyses
        .iter()
        .find(|a| a.name() == "in_phase_shooting")
        .unwrap();
    let whirl::study::schema::AnalysisKind::Backbone(b) = &a.kind else {
        panic!("a backbone")
    };
    let o = b.shooting().unwrap();
    assert_eq!((o.integrator.rtol, o.integrator.atol), (1e-7, 1e-13));
}

/// studies/two_dof_nnm_tongue.toml: the in-phase family continued to 10⁴ J enters the 3:1
/// internal-resonance tongue of Kerschen et al. (2009, §3.2) and leaves it.
/// - HB (H = 21) against shooting (no truncation, an independent method): every fold and
///   branch point that shooting locates is one of HB's, at the same ω to 1e-7 relative
///   (measured 4.2e-8 at the first branch point, 1.3e-8 at the tongue's fold, 1.4079618
///   rad/s: the H = 21 truncation); shooting finds all five (two folds, three branch
///   points); the tongue's top energy agrees to 1e-4 (a sampled maximum: measured 3e-5).
/// - The tip is the 3:1 resonance with the out-of-phase family S11−: the lowest-energy orbit
///   of the tongue (ω_s) has the energy of the S11− orbit of frequency 3ω_s, that family
///   continued separately by HB up to exactly 3ω_s (PALC lands on the bound), to 1e-3
///   (measured 7.8e-6; the tip is a sampled minimum whose neighbours lie ~1 J, 4e-3, above
///   it, so the bound is the sampling's).
/// - Past the tip both methods leave the tongue and go on along S11+ to 10⁴ J, and the JSONs
///   replot with their events.
#[test]
fn in_phase_family_enters_and_leaves_the_three_to_one_tongue() {
    let file = format!(
        "{}/studies/two_dof_nnm_tongue.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(std::path::Path::new(&file), &out);
    assert_eq!(code, Some(0), "{err}");
    let events = |name: &str| -> Vec<(String, f64)> {
        let j = support::read_json(&out.join(format!("{name}.json")));
        j["events"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                assert!(e["located"].as_bool().unwrap());
                (
                    e["kind"].as_str().unwrap().to_string(),
                    e["frequency"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let (hb, sh) = (events("in_phase"), events("in_phase_shooting"));
    assert!(sh.len() >= 5 && sh.iter().any(|e| e.0 == "fold"), "{sh:?}");
    for (kind, w) in &sh {
        let gap = hb
            .iter()
            .filter(|e| &e.0 == kind)
            .map(|e| (e.1 / w - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        println!("{kind} at {w:.10} rad/s: HB within {gap:.1e}");
        assert!(gap < 1e-7, "{kind} at {w}: {hb:?}");
    }
    // (energy, frequency) of each orbit; the tongue's top, its tip, and what follows.
    let rows = |name: &str| -> Vec<(f64, f64)> {
        std::fs::read_to_string(out.join(format!("{name}.csv")))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let mut v = l.split(',').map(|x| x.parse::<f64>().unwrap());
                (v.next().unwrap(), v.next().unwrap())
            })
            .collect()
    };
    let tongue = |r: &[(f64, f64)]| {
        let top = (0..r.len())
            .filter(|&i| r[i].1 > 1.40)
            .max_by(|&a, &b| r[a].0.total_cmp(&r[b].0))
            .unwrap();
        let tip = (top..r.len())
            .min_by(|&a, &b| r[a].0.total_cmp(&r[b].0))
            .unwrap();
        let beyond = r[tip..].iter().map(|p| p.0).fold(0.0, f64::max);
        (r[top], r[tip], beyond)
    };
    let (top_hb, tip_hb, beyond_hb) = tongue(&rows("in_phase"));
    let (top_sh, _, beyond_sh) = tongue(&rows("in_phase_shooting"));
    println!("top {top_hb:?} (HB) {top_sh:?} (shooting); tip {tip_hb:?}");
    assert!((top_hb.0 / top_sh.0 - 1.0).abs() < 1e-4);
    assert!(top_hb.0 > 4000.0 && tip_hb.0 < 0.1 * top_hb.0);
    assert!(
        beyond_hb >= 1e4 && beyond_sh >= 1e4,
        "{beyond_hb} {beyond_sh}"
    );
    let s11 = backbone(
        &kerschen(),
        &HarmonicOptions {
            harmonics: 9,
            ..Default::default()
        },
        &ContinuationOptions {
            step_max: 0.3,
            ..Default::default()
        },
        2,
        |j| ParamId(format!("damping[{j}][{j}]")),
        &BackboneRange {
            start_energy: 1e-4,
            frequency: Some((1.0, 3.0 * tip_hb.1)),
            energy: f64::INFINITY,
        },
        &mut Silent,
    )
    .unwrap();
    let last = s11.points.last().unwrap();
    assert!((last.frequency / (3.0 * tip_hb.1) - 1.0).abs() < 1e-12);
    let gap = tip_hb.0 / last.energy - 1.0;
    println!(
        "tip {:.4} J, S11- at 3ω {:.4} J: {gap:.1e}",
        tip_hb.0, last.energy
    );
    assert!(gap.abs() < 1e-3);
    for name in [
        "in_phase",
        "in_phase_shooting",
        "out_of_phase",
        "in_phase_branch_point_1",
    ] {
        support::assert_replots(&out.join(format!("{name}.json")));
    }
    switched_family_is_a_new_family_of_periodic_orbits(&out);
}

/// The family switched onto at S11+'s first branch point (`in_phase_branch_point_1` of the
/// tongue study, Seydel's orthogonal null direction): it starts at that branch point (ω to
/// 1e-9 of the located event), its orbits are periodic orbits of the equations of motion
/// (each initial state integrated by Dormand–Prince over 2π/ω returns within 1e-6 of its
/// size; measured 1.4e-8, the H = 21 truncation), and they are not S11+'s: mass 1 moves at the
/// instant mass 2 turns (|v0_0| up to 6 m/s, 0 to rounding on every S11+ orbit up to the
/// branch point).
fn switched_family_is_a_new_family_of_periodic_orbits(out: &std::path::Path) {
    let primary = support::read_json(&out.join("in_phase.json"));
    let bp = primary["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "branch_point")
        .unwrap()["frequency"]
        .as_f64()
        .unwrap();
    let csv = std::fs::read_to_string(out.join("in_phase_branch_point_1.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 20, "{} orbits", rows.len());
    assert!(
        (rows[0][1] / bp - 1.0).abs() < 1e-9,
        "{} vs {bp}",
        rows[0][1]
    );
    let moving = rows.iter().map(|r| r[6].abs()).fold(0.0, f64::max);
    assert!(moving > 1.0, "{moving}");
    let on_s11 = std::fs::read_to_string(out.join("in_phase.csv")).unwrap();
    let s11: Vec<Vec<f64>> = on_s11
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .take_while(|v: &Vec<f64>| v[1] <= bp)
        .collect();
    assert!(s11.len() > 20 && s11.iter().all(|v| v[6].abs() < 1e-12 * v[4].abs().max(1.0)));
    let mut worst = 0.0f64;
    for r in rows.iter().step_by(rows.len() / 8) {
        worst = worst.max(return_gap(&r[4..8], r[1]));
    }
    println!(
        "switched family: {} orbits, worst return gap {worst:.1e}",
        rows.len()
    );
    assert!(worst < 1e-6, "{worst:e}");
}

/// A branch point the family does not reach (S11+ to 10 J has none) is a status, exit 1,
/// with the reason on stderr and the files written.
#[test]
fn missing_branch_point_is_a_status() {
    let file = format!("{}/studies/two_dof_nnm.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(file).unwrap();
    let study = text[..text.find("[[analysis]]\nname = \"out_of_phase\"").unwrap()]
        .replace("mode = 1", "mode = 1\nbranch_point = 2");
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bp.toml");
    std::fs::write(&path, study).unwrap();
    let (code, err) = support::run(&path, &tmp.path().join("out"));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("no located branch point"), "{err}");
    assert!(tmp.path().join("out/in_phase.json").exists());
}
