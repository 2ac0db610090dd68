//! Harmonic balance condensed on the DOFs of the nonlinear elements (exact dynamic
//! condensation, harmonic by harmonic) against the full balance on the same model, and its
//! Krylov Hill stability against the dense Hill eigenvalues and the monodromy matrix of a
//! time integration.

mod support;

use whirl::continuation::ContinuationOptions;
use whirl::harmonic::response::{continue_in_speed, ResponseCurve};
use whirl::harmonic::{hill, hill_krylov, HarmonicBalance, HarmonicOptions};
use whirl::linalg::C64;
use whirl::models::MechanicalModel;
use whirl::system::{ParamId, Silent};

fn model_of(path: &str, text: &str) -> MechanicalModel {
    let study = whirl::study::resolve(path, text).unwrap_or_else(|e| panic!("{e}"));
    study.model.matrix().expect("a composed model").clone()
}

/// studies/two_disk_rub.toml's rotor: 28 DOF, a rub at the larger disk (2 DOF).
fn two_disk_rub() -> MechanicalModel {
    let path = format!("{}/studies/two_disk_rub.toml", env!("CARGO_MANIFEST_DIR"));
    model_of(&path, &std::fs::read_to_string(&path).unwrap())
}

/// A 12-DOF rotor (two Timoshenko elements, the same disk, bearings and rub at mid-span),
/// small enough for a quick monodromy matrix by explicit integration.
fn small_rub() -> MechanicalModel {
    let text = r#"
name = "small_rub"
[model]
kind = "rotor"
material = { density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }
shaft = [ { length = 1.5, outer_diameter = 0.05, elements = 2 } ]
disks = [ { node = 1, width = 0.07, outer_diameter = 0.35, inner_diameter = 0.05 } ]
bearings = [
  { node = 0, kxx = 1.0e6, kyy = 0.8e6, cxx = 100.0, cyy = 100.0 },
  { node = 2, kxx = 1.0e6, kyy = 0.8e6, cxx = 100.0, cyy = 100.0 },
]
nonlinear = [ { kind = "rub", node = 1, clearance = 1.0e-4, stiffness = 2.0e6, friction = 0.1, radius = 0.025, smoothing = 2.0e-6 } ]
loads = [ { kind = "unbalance", node = 1, magnitude = 1.0e-4 } ]
[[analysis]]
name = "response"
kind = "frf"
parameter = "speed"
range = [60.0, 200.0]
"#;
    model_of("small_rub.toml", text)
}

fn options(h: usize, condense: bool) -> HarmonicOptions {
    HarmonicOptions {
        harmonics: h,
        samples: 128,
        condense: Some(condense),
        ..Default::default()
    }
}

/// The synchronous response from `from` to `to` rad/s without stability.
fn branch(m: &MechanicalModel, h: usize, condense: bool, from: f64, to: f64) -> ResponseCurve {
    let opts = ContinuationOptions {
        stability: false,
        ..Default::default()
    };
    let c = continue_in_speed(
        m.clone(),
        &options(h, condense),
        &opts,
        from,
        to,
        1,
        0,
        &mut Silent,
    );
    assert!(c.status.is_success(), "{:?}", c.status);
    c
}

/// The largest |a − b| over the entries, and the largest |a|.
fn largest_gap(a: &[f64], b: &[f64]) -> (f64, f64) {
    let size = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let gap = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    (gap, size)
}

/// The parameter values of a curve's folds.
fn folds(c: &ResponseCurve) -> Vec<f64> {
    c.events
        .iter()
        .filter(|e| e.kind == "fold")
        .map(|e| e.parameter)
        .collect()
}

/// The condensed unknowns (m per block) of a full HB state (n per block).
fn condensed_state(full: &[f64], n: usize, keep: &[usize]) -> Vec<f64> {
    (0..full.len() / n)
        .flat_map(|b| keep.iter().map(move |&d| full[b * n + d]))
        .collect()
}

fn hb_at(
    m: &MechanicalModel,
    h: usize,
    condense: bool,
    speed: f64,
) -> HarmonicBalance<MechanicalModel> {
    let hb = HarmonicBalance::new(
        m.clone(),
        &options(h, condense),
        ParamId("speed".into()),
        speed,
    )
    .with_order(1.0);
    if condense {
        hb.condensed()
    } else {
        hb
    }
}

/// Reference: the full balance (all 28 DOFs, n(2H+1) = 308 unknowns) on the same rotor. The
/// condensed one solves exactly the full balance's rows at the rub's DOFs with the others
/// eliminated, so both branches, continued from 80 rad/s through the first jump's folds onto
/// the partial rub at 86.6 rad/s, end on the same orbit to rounding (asserted 1e-10 of the
/// largest coefficient, every DOF and harmonic: the eliminated DOFs from the reconstruction),
/// and their folds (located by each branch's own tangent) agree to 1e-7 rad/s (the location
/// tolerance in scaled arclength, 1e-9 of the 30 rad/s scale, times the steps' conditioning).
#[test]
fn condensed_balance_equals_the_full_one() {
    let m = two_disk_rub();
    let full = branch(&m, 5, false, 80.0, 86.6);
    let cond = branch(&m, 5, true, 80.0, 86.6);
    let (a, b) = (full.points.last().unwrap(), cond.points.last().unwrap());
    // Both land on the bound (to the landing's rounding: the response moves ~1e-5 m per rad/s).
    assert!((a.parameter - 86.6).abs() < 1e-9 && (b.parameter - 86.6).abs() < 1e-9);
    assert_eq!(a.coefficients.len(), b.coefficients.len());
    let (gap, size) = largest_gap(&a.coefficients, &b.coefficients);
    println!(
        "end state: {gap:.2e} of {size:.3e}; {} vs {} points",
        full.points.len(),
        cond.points.len()
    );
    assert!(gap < 1e-10 * size, "{gap:e} of {size:e}");
    let (fa, fb) = (folds(&full), folds(&cond));
    println!("folds {fa:?} vs {fb:?}");
    assert_eq!(fa.len(), 2);
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!((x - y).abs() < 1e-7, "{x} vs {y}");
    }
}

/// Reference: the dense Hill eigenvalues (the companion matrix of all 2n(2H+1) = 392 states,
/// QR) on the partial-rub orbit at 83.5 rad/s, H = 3. Krylov — on the condensed balance and
/// on the full one's dense matrices — must find every exponent of the strip |Im λ| ≤ w/2
/// within |λ − σ| ≤ 0.6w, and those right of σ within w, to 1e-9 w (both are backward stable
/// on the same matrix pencil), and each exponent it reports (it may keep converged ones
/// beyond 0.6w) must be a dense one.
#[test]
fn krylov_hill_finds_the_dense_exponents() {
    let m = two_disk_rub();
    let n = 28;
    let end = branch(&m, 3, false, 80.0, 83.5).points.pop().unwrap();
    let (p, x) = (end.parameter, end.coefficients);
    let dense = hill::floquet_exponents(&mut hb_at(&m, 3, false, p), &x, p).unwrap();
    let mut hc = hb_at(&m, 3, true, p);
    let xc = condensed_state(&x, n, hc.nonlinear_dofs());
    let krylov = hill_krylov::floquet_exponents(&mut hc, &xc, p).unwrap();
    // The full balance's own Arnoldi (dense Δ's, one LU of Q(σ) at 196 unknowns).
    let full_krylov =
        hill_krylov::floquet_exponents_full(&mut hb_at(&m, 3, false, p), &x, p).expect("converges");
    let w = p;
    let sigma = C64::new(-0.02 * w, 0.0);
    let wanted: Vec<C64> = dense
        .iter()
        .copied()
        .filter(|l| {
            let d = (l - sigma).norm();
            d <= 0.6 * w || (l.re > sigma.re && d <= w)
        })
        .collect();
    println!("dense {wanted:?}\nkrylov {krylov:?}\nfull krylov {full_krylov:?}");
    // The result says which method gave its stability: Arnoldi on both, the full balance's
    // companion order 2n(2H+1) = 392 being above DENSE_HILL_MAX.
    assert!(2 * n * 7 > hill_krylov::DENSE_HILL_MAX);
    for (condense, method) in [(true, "hill_krylov"), (false, "hill_krylov")] {
        let c = continue_in_speed(
            m.clone(),
            &options(3, condense),
            &ContinuationOptions::default(),
            80.0,
            80.3,
            1,
            16,
            &mut Silent,
        );
        assert_eq!(c.stability_method.as_deref(), Some(method));
        // Its cost: the dense companion matrix's order 2n(2H+1), or the mean Krylov
        // dimension (at least the 8 strip exponents kept here, well below the dense order).
        let order = c.stability_order.expect("stability was computed");
        assert!((8.0..200.0).contains(&order), "Krylov dimension {order}");
    }
    assert!(wanted.len() >= 6);
    let nearest = |l: &C64, set: &[C64]| {
        set.iter()
            .map(|k| (k - l).norm())
            .fold(f64::INFINITY, f64::min)
    };
    for l in &wanted {
        let d = nearest(l, &krylov);
        assert!(d < 1e-9 * w, "{l}: nearest Krylov exponent {d:e} away");
    }
    for k in krylov.iter().chain(&full_krylov) {
        let d = nearest(k, &dense);
        assert!(
            d < 1e-9 * w,
            "Krylov {k}: nearest dense exponent {d:e} away"
        );
    }
    for l in &wanted {
        let d = nearest(l, &full_krylov);
        assert!(d < 1e-9 * w, "{l}: nearest full-Krylov exponent {d:e} away");
    }
}

/// Reference: the monodromy matrix of the rotor's equations of motion integrated over one
/// period by Dormand–Prince (rtol 1e-10) with their variational equation, from the HB
/// orbit's initial state (12-DOF rotor, 100 rad/s on the partial-rub branch, H = 9: an
/// unstable orbit, μ = −1.186 ± 0.311i). Each Krylov multiplier with |μ| > 0.55 must be a
/// monodromy multiplier and each monodromy multiplier above 0.55 a Krylov one, to 1e-3: the
/// HB orbit at H = 9 is not the exact orbit (the partial rub's contact is a short pulse per
/// revolution and the harmonics converge algebraically), and the multipliers move with it
/// (measured 2.9e-4 on the leading pair, 1e-13 on the others). The monodromy's remaining
/// multipliers belong to modes far above the harmonics, outside Hill's resolved strip.
#[test]
fn krylov_hill_matches_the_monodromy() {
    use whirl::system::FirstOrderSystem;
    let m = small_rub();
    let (n, h, w) = (12, 9, 100.0);
    let end = branch(&m, h, true, 60.0, w).points.pop().unwrap();
    let x = end.coefficients;
    let mut hc = hb_at(&m, h, true, w);
    let xc = condensed_state(&x, n, hc.nonlinear_dofs());
    let krylov = hill_krylov::floquet_multipliers(&mut hc, &xc, w).unwrap();
    // Initial state of the HB orbit: q(0) = c₀ + Σ c_k, q̇(0) = Σ k w s_k.
    let x0: Vec<f64> = (0..n)
        .map(|d| x[d] + (1..=h).map(|k| x[(2 * k - 1) * n + d]).sum::<f64>())
        .chain((0..n).map(|d| {
            (1..=h)
                .map(|k| k as f64 * w * x[2 * k * n + d])
                .sum::<f64>()
        }))
        .collect();
    let mut mm = m.clone();
    mm.set_speed(w);
    let mut sys = whirl::time::StateSpace::new(mm, w).unwrap();
    assert!(sys.set_param(&ParamId("speed".into()), w));
    let so = whirl::time::ShootingOptions {
        integrator: whirl::time::IntegratorOptions {
            rtol: 1e-10,
            atol: 1e-16,
            h_min: 1e-16,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut shooting = whirl::time::Shooting::forced(sys, ParamId("speed".into()), 1, so).unwrap();
    let mono = shooting.monodromy(&x0, w).expect("variational integration");
    let mono = whirl::linalg::eigenvalues(mono.as_ref()).unwrap();
    let big = |v: &[C64]| -> Vec<C64> { v.iter().copied().filter(|z| z.norm() > 0.55).collect() };
    let (a, b) = (big(&krylov), big(&mono));
    println!("krylov {a:?}\nmonodromy {b:?}");
    assert!(a.iter().any(|z| z.norm() > 1.2), "the orbit is unstable");
    for (from, to) in [(&a, &b), (&b, &a)] {
        for z in from.iter() {
            let d = to
                .iter()
                .map(|y| (y - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-3, "{z}: nearest {d:e} away");
        }
    }
}

/// `condense = true` where nothing can be eliminated (no elements, or elements on every DOF)
/// or on a fold curve (whose extended system is full): exit 2 at the key, nothing written.
#[test]
fn impossible_condensation_is_located() {
    let rotor = r#"name = "r"
[model]
kind = "rotor"
material = { density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }
shaft = [ { length = 1.0, outer_diameter = 0.05, elements = 4 } ]
bearings = [ { node = 0, kxx = 1e6, kyy = 1e6, cxx = 100.0, cyy = 100.0 }, { node = 4, kxx = 1e6, kyy = 1e6, cxx = 100.0, cyy = 100.0 } ]
loads = [ { kind = "unbalance", node = 2, magnitude = 1e-4 } ]
"#;
    let frf = "[[analysis]]\nname = \"f\"\nkind = \"frf\"\nparameter = \"speed\"\nrange = [10.0, 100.0]\ncondense = true\n";
    let duffing = "name = \"d\"\n[model]\nkind = \"duffing\"\ndamping = 0.1\nstiffness = 1.0\ncubic = 0.1\nforce = 0.1\n";
    let cases = vec![
        (format!("{rotor}{frf}"), "13:12", "some but not all of the model's 20 DOFs"),
        (
            format!("{duffing}[[analysis]]\nname = \"f\"\nkind = \"frf\"\nomega = [0.5, 2.0]\ncondense = true\n"),
            "12:12",
            "some but not all of the model's 1 DOFs",
        ),
        (
            format!(
                "{duffing}[[analysis]]\nname = \"f\"\nkind = \"fold_curve\"\nomega = [0.5, 2.0]\n\
                 parameter = \"force\"\nrange = [0.1, 0.2]\ncondense = true\n"
            ),
            "14:12",
            "only on `frf` and `continuation`",
        ),
    ];
    support::assert_rejected(&cases);
}

/// Reference: the full balance's own residual. studies/ross_compressor_run_up.toml's rotor
/// (ROSS's compressor, 224 DOF, two rubs: 4 retained DOFs, 220 eliminated by the sparse LU
/// of Z_bb on the FE pattern) continued by condensed HB (H = 3) from 400 to 600 rad/s; the
/// reconstructed orbit of every DOF at the end must satisfy all n(2H+1) = 1568 equations of
/// the full balance to rounding: asserted 1e-9 of the unbalance force m e Ω² (the equations'
/// terms are of that size; a wrong elimination or pattern leaves residuals of order 1).
#[test]
fn sparse_condensation_satisfies_the_full_balance() {
    use whirl::system::Residual;
    let path = format!(
        "{}/studies/ross_compressor_run_up.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let m = whirl::study::load(std::path::Path::new(&path))
        .unwrap()
        .model
        .matrix()
        .unwrap()
        .clone();
    let opts = ContinuationOptions {
        stability: false,
        ..Default::default()
    };
    let hb = HarmonicOptions {
        harmonics: 3,
        samples: 64,
        condense: Some(true),
        ..Default::default()
    };
    let c = continue_in_speed(m.clone(), &hb, &opts, 400.0, 600.0, 1, 116, &mut Silent);
    assert!(c.status.is_success(), "{:?}", c.status);
    let end = c.points.last().unwrap();
    let p = end.parameter;
    let mut full = HarmonicBalance::new(
        m,
        &HarmonicOptions {
            condense: Some(false),
            ..hb
        },
        ParamId("speed".into()),
        p,
    )
    .with_order(1.0);
    let mut r = vec![0.0; full.dim()];
    full.residual_into(&end.coefficients, p, &mut r);
    let worst = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let force = 1.0e-3 * p * p;
    println!(
        "{} points; full residual {worst:.2e} N of {force:.1} N",
        c.points.len()
    );
    assert!(worst < 1e-9 * force, "{worst:e}");
}

/// A 50-mass chain, fixed at one end (unit masses, springs 1e4 N/m, mass-proportional
/// damping 0.02 M), with a hardening cubic spring (1e6 N/m³) to ground at the free end,
/// forced there by 0.01 N: its first mode (3.11 rad/s) bends into a Duffing jump. Reference:
/// the full balance on all 50 DOFs (H = 3, 350 unknowns). The condensed balance (one DOF,
/// 7 unknowns) continued over the same range must end on the same orbit, every DOF and
/// harmonic to 1e-10 of the largest coefficient, with the same two folds to 1e-9 rad/s (each
/// branch locates them by its own tangent to 1e-9 in scaled arclength).
#[test]
fn condensed_chain_equals_the_full_one() {
    use whirl::models::nonlinear::{Attachment, PolynomialSpring};
    let n = 50;
    let mut k = faer::Mat::<f64>::zeros(n, n);
    for i in 0..n {
        k[(i, i)] = if i + 1 < n { 2e4 } else { 1e4 };
        if i + 1 < n {
            k[(i, i + 1)] = -1e4;
            k[(i + 1, i)] = -1e4;
        }
    }
    let m = faer::Mat::<f64>::identity(n, n);
    let c = faer::Mat::<f64>::from_fn(n, n, |i, j| if i == j { 0.02 } else { 0.0 });
    let mut force = vec![0.0; n];
    force[n - 1] = 0.01;
    let spring = PolynomialSpring::cubic(Attachment::Grounded(n - 1), 1e6);
    let model = MechanicalModel::new(m, c, k, vec![Box::new(spring)], force);
    let opts = ContinuationOptions {
        stability: false,
        ..Default::default()
    };
    let run = |condense: bool| {
        let c = whirl::harmonic::response::continue_response(
            model.clone(),
            &options(3, condense),
            &opts,
            ParamId::omega(),
            2.8,
            3.8,
            1.0,
            n - 1,
            &mut Silent,
        );
        assert!(c.status.is_success(), "{:?}", c.status);
        c
    };
    let (full, cond) = (run(false), run(true));
    let (a, b) = (full.points.last().unwrap(), cond.points.last().unwrap());
    let (gap, size) = largest_gap(&a.coefficients, &b.coefficients);
    let (fa, fb) = (folds(&full), folds(&cond));
    println!("end {gap:.2e} of {size:.3e}; folds {fa:?} vs {fb:?}");
    assert!(gap < 1e-10 * size, "{gap:e} of {size:e}");
    assert_eq!(fa.len(), 2, "{fa:?}");
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
}

/// `dofs = [...]` on an `frf`: the CSV and JSON hold the listed DOFs in their order, the
/// response DOF added when missing (here DOF 16 of studies/two_disk_rub.toml, listed
/// [3, 0] → [3, 0, 16]), each point's amplitudes equal to the every-DOF run's (the same
/// branch: only what is reconstructed differs; 1e-12 relative). Bad lists are refused at the
/// entry (exit 2, nothing written): out of range, listed twice, empty.
#[test]
fn listed_dofs_are_the_ones_written_and_bad_lists_are_located() {
    let path = format!("{}/studies/two_disk_rub.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let with = |dofs: &str| {
        text.replace(
            "response_dof = 16\n",
            &format!("response_dof = 16\ndofs = {dofs}\n"),
        )
    };
    let tmp = tempfile::tempdir().unwrap();
    let write = |name: &str, body: &str| {
        let file = tmp.path().join(name);
        std::fs::write(&file, body).unwrap();
        file.to_str().unwrap().to_string()
    };
    // The study names no other file, so it runs from the temporary folder as it is.
    let listed = support::run_only(
        &write("listed.toml", &with("[3, 0]")),
        "speed_response",
        &tmp.path().join("listed"),
    );
    let every = support::run_only(
        &write("every.toml", &text),
        "speed_response",
        &tmp.path().join("every"),
    );
    assert_eq!(listed["dofs"], serde_json::json!([3, 0, 16]));
    assert!(every.get("dofs").is_none());
    let csv = std::fs::read_to_string(tmp.path().join("listed/speed_response.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "speed,amplitude,amp_3,amp_0,amp_16,stable"
    );
    let (a, b) = (
        listed["points"].as_array().unwrap(),
        every["points"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(b) {
        for (k, d) in [3usize, 0, 16].iter().enumerate() {
            let (x, y) = (
                p["amplitudes"][k].as_f64().unwrap(),
                q["amplitudes"][*d].as_f64().unwrap(),
            );
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1e-300), "{x} vs {y}");
        }
        assert_eq!(p["coefficients"].as_array().unwrap().len(), 3 * 11);
    }
    let line = text
        .lines()
        .position(|l| l.starts_with("response_dof = 16"))
        .unwrap()
        + 2;
    let cases = vec![
        (
            with("[3, 28]"),
            format!("{line}:12"),
            "DOF 28 does not exist",
        ),
        (with("[3, 3]"), format!("{line}:12"), "listed twice"),
        (with("[]"), format!("{line}"), "at least one DOF"),
    ];
    support::assert_rejected(&cases);
}
