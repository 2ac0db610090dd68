//! Large rotors run on the sparse path: a 20-span line shaft of 2000 elements (8004 DOF,
//! 16 008 states; a dense matrix of it would take 512 MB, seven of them 3.6 GB) solved by
//! modal, Campbell, stability and unbalance-response analyses without a dense matrix ever
//! being made (`Rotor::has_dense_matrices`), against references the FE code does not share.
//!
//! The shaft is uniform and pinned (1e14 N/m bearings) at every span end, spans equal: its
//! lowest mode is then exactly the single pinned–pinned span's, repeated with alternating sign
//! (zero displacement and moment at each support, slopes continuous across it; the support
//! takes the jump in shear), spinning or not, and a midspan load on every span with
//! alternating sign is answered the same way. So:
//!
//! - the lowest forward and backward whirl roots and the internal-damping threshold are those
//!   of the exact spinning Timoshenko span (src/modal/exact_timoshenko.rs: the transcendental
//!   frequency determinant, Melanson & Zu 1998), pinned–pinned;
//! - the unbalance response (Euler–Bernoulli: shear, rotary inertia, gyroscopics off) is the
//!   closed form of a pinned–pinned span under a harmonic midspan force P:
//!   w(l/2) = P (tan u − tanh u) / (4 EI β³), u = βl/2, β⁴ = ρAΩ²/EI (the half-span solution
//!   A sin βx + B sinh βx with zero slope and shear −P/2 at midspan; static limit Pl³/48EI).
//!
//! 100 elements a span keep the condition number near (100)⁴ = 1e8: one span of 2000
//! elements (1e13) loses 1e-4 in a linear solve to rounding alone. The discretisation error
//! of mode 1 at 100 elements a span is ≈ 2e-7 (1.9e-6 at 32 elements, ∝ h²:
//! tests/exact_vs_fe.rs), the penalty's ≈ 1e-8.

use whirl::fe::{Bearing, Material, Rotor, ShaftElement};
use whirl::modal::exact_timoshenko::{BoundaryConditions as Bc, ExactShaft};
use whirl::modal::{
    campbell, modal, stability, unbalance_response, CampbellOptions, ModalOptions, Unbalance, Whirl,
};
use whirl::system::SecondOrderSystem;

mod support;

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 211e9,
    shear_modulus: 81.2e9,
};
/// Span length [m] and shaft diameter [m].
const SPAN: f64 = 1.0;
const DIAMETER: f64 = 0.05;
const SPANS: usize = 20;
const PER_SPAN: usize = 100;
const ELEMENTS: usize = SPANS * PER_SPAN;
const PIN: f64 = 1e14;

fn long_shaft(effects_on: bool, internal_damping: f64) -> Rotor {
    let mut el = ShaftElement::new(SPAN / PER_SPAN as f64, DIAMETER, 0.0, STEEL);
    el.internal_damping = internal_damping;
    el.effects.shear = effects_on;
    el.effects.rotary_inertia = effects_on;
    el.effects.gyroscopic = effects_on;
    let pin = |node| Bearing::constant(node, [PIN, 0.0, 0.0, PIN], [0.0; 4]);
    let pins = (0..=SPANS).map(|k| pin(k * PER_SPAN)).collect();
    Rotor::new(vec![el; ELEMENTS], vec![], pins).unwrap()
}

fn exact() -> ExactShaft {
    ExactShaft::solid(
        STEEL.youngs_modulus,
        STEEL.shear_modulus,
        STEEL.density,
        DIAMETER,
        SPAN,
    )
}

/// The lowest backward and forward whirl frequencies among `frequencies` (signed by whirl).
fn lowest(points: impl Iterator<Item = (Whirl, f64)>) -> (f64, f64) {
    let (mut b, mut f) = (f64::INFINITY, f64::INFINITY);
    for (w, d) in points {
        match w {
            Whirl::Backward => b = b.min(d),
            Whirl::Forward => f = f.min(d),
            _ => {}
        }
    }
    (b, f)
}

/// Modal at Ω = 2ω₁ and a 5-speed Campbell: the lowest backward and forward roots equal the
/// exact span's to 5e-7 (observed ≤ 1.9e-7: the mesh's h² error, see the module doc).
#[test]
fn modes_of_a_2000_element_line_shaft_match_the_exact_span_without_dense_matrices() {
    let ex = exact();
    let w1 = ex.whirl_roots(Bc::PinnedPinned, 0.0, 1).unwrap().forward[0].im;
    let mut r = long_shaft(true, 0.0);
    assert_eq!(r.ndof(), 8004);
    let check = |speed: f64, got: (f64, f64)| {
        let roots = ex.whirl_roots(Bc::PinnedPinned, speed, 1).unwrap();
        let want = (-roots.backward[0].im, roots.forward[0].im);
        for (g, w) in [(got.0, want.0), (got.1, want.1)] {
            let d = (g - w) / w;
            eprintln!("Ω = {speed:.1}: {g} vs {w}: {d:.2e}");
            assert!(d.abs() < 5e-7, "Ω = {speed}: {g} vs {w}: {d:e}");
        }
    };
    let speed = 2.0 * w1;
    let m = modal(&mut r, speed, &ModalOptions { modes: 6 });
    assert_eq!(m.points.len(), 6);
    check(
        speed,
        lowest(m.points.iter().map(|p| (p.whirl, p.damped_frequency))),
    );
    let speeds: Vec<f64> = (1..6).map(|k| k as f64 * 0.5 * w1).collect();
    let c = campbell(
        &mut r,
        &speeds,
        &CampbellOptions {
            modes: 6,
            orders: vec![1.0],
        },
    );
    assert!(c.status.is_success(), "{:?}", c.status);
    for &s in &speeds {
        let at = c.points.iter().filter(|p| p.speed == s);
        check(s, lowest(at.map(|p| (p.whirl, p.damped_frequency))));
    }
    assert!(
        !r.has_dense_matrices(),
        "a sparse analysis made a dense matrix"
    );
}

/// Internal viscous damping η = 1e-5 s alone: the threshold of instability is where the
/// lowest forward mode whirls at the spin speed; the FE threshold (bisection on the
/// eigenvalues nearest zero) equals the exact span's to 1e-6 (observed 3e-7: the penalty and
/// mesh errors plus the bisection's speed tolerance).
#[test]
fn internal_damping_threshold_of_a_2000_element_line_shaft() {
    let eta = 1e-5;
    let mut ex = exact();
    ex.internal_viscous = eta;
    let want = ex.threshold_speed(Bc::PinnedPinned, 1).unwrap();
    let mut r = long_shaft(true, eta);
    let speeds: Vec<f64> = (0..4).map(|k| want * (0.5 + 0.4 * k as f64)).collect();
    let s = stability(&mut r, &speeds, 2);
    let got = s.threshold_speed.expect("unstable above the threshold");
    let d = (got - want) / want;
    eprintln!("threshold {got} vs exact {want}: {d:.2e}");
    assert!(d.abs() < 1e-6, "{got} vs {want}: {d:e}");
    assert!(
        !r.has_dense_matrices(),
        "a sparse analysis made a dense matrix"
    );
}

/// Equal unbalances m e at every midspan, phases alternating 0, π (Euler–Bernoulli shaft):
/// the synchronous response is circular, |X| = |Y| = w(l/2) with P = m e Ω² (closed form in
/// the module doc), below, between and above the span's first two critical speeds.
/// Tolerance 1e-5 relative (observed ≤ 4.1e-6, near the second and third critical speeds 4ω₁
/// and 9ω₁, whose frequencies carry the mesh's h² error; ≤ 8e-7 around the first).
#[test]
fn unbalance_response_of_a_2000_element_line_shaft_matches_the_closed_form() {
    let r = long_shaft(false, 0.0);
    let area = std::f64::consts::PI * DIAMETER * DIAMETER / 4.0;
    let ei = STEEL.youngs_modulus * std::f64::consts::PI * DIAMETER.powi(4) / 64.0;
    let w1 = std::f64::consts::PI.powi(2) * (ei / (STEEL.density * area)).sqrt() / SPAN.powi(2);
    let me = 1e-4;
    let speeds: Vec<f64> = [0.05, 0.5, 0.97, 1.03, 2.0, 3.0, 6.0, 8.7, 9.3]
        .iter()
        .map(|f| f * w1)
        .collect();
    let unbalances: Vec<Unbalance> = (0..SPANS)
        .map(|k| Unbalance {
            node: k * PER_SPAN + PER_SPAN / 2,
            magnitude: me,
            phase: if k % 2 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            },
        })
        .collect();
    let nodes = [PER_SPAN / 2, ELEMENTS / 2 + PER_SPAN / 2];
    let u = unbalance_response(&r, &unbalances, &speeds, &nodes);
    assert!(u.status.is_success(), "{:?}", u.status);
    for p in &u.points {
        let omega = p.speed;
        let beta = (STEEL.density * area * omega * omega / ei).powf(0.25);
        let h = beta * SPAN / 2.0;
        let want = (me * omega * omega * (h.tan() - h.tanh()) / (4.0 * ei * beta.powi(3))).abs();
        for n in &p.responses {
            eprintln!(
                "Ω/ω₁ = {:.2}, node {}: {:.3e}",
                omega / w1,
                n.node,
                n.x_amplitude / want - 1.0
            );
            for got in [n.x_amplitude, n.y_amplitude, n.major] {
                let d = (got - want) / want;
                assert!(
                    d.abs() < 1e-5,
                    "Ω/ω₁ = {}: {got} vs {want}: {d:e}",
                    omega / w1
                );
            }
        }
    }
    assert!(
        !r.has_dense_matrices(),
        "a sparse analysis made a dense matrix"
    );
}

/// ω₁ of the Euler–Bernoulli span, π² √(EI/ρA) / l² [rad/s], with EI and ρA.
fn span_constants() -> (f64, f64, f64) {
    let area = std::f64::consts::PI * DIAMETER * DIAMETER / 4.0;
    let ei = STEEL.youngs_modulus * std::f64::consts::PI * DIAMETER.powi(4) / 64.0;
    let w1 = std::f64::consts::PI.powi(2) * (ei / (STEEL.density * area)).sqrt() / SPAN.powi(2);
    (w1, ei, STEEL.density * area)
}

/// Harmonic balance condensed on a rub at the first midspan of the 8004-DOF line shaft
/// (Euler–Bernoulli, undamped; the unbalances as above), with a clearance it never reaches,
/// continued in speed from 0.5ω₁ to 0.6ω₁ at H = 1: the 8002 other DOFs are eliminated by
/// one sparse LU per harmonic, so every point's amplitude at the rub must be the closed form
/// of the module doc (tolerance 1e-5 as the linear response's: same mesh; observed ~2e-7),
/// and no dense matrix (512 MB) may have been made, by the balance, its eliminations or
/// its reporting of two DOFs.
#[test]
fn condensed_hb_of_a_2000_element_line_shaft_matches_the_closed_form() {
    use whirl::continuation::ContinuationOptions;
    use whirl::harmonic::response::{continue_balance, speed_balance};
    use whirl::harmonic::HarmonicOptions;
    use whirl::models::{Load, Loads, MechanicalModel, Structure};
    let r = long_shaft(false, 0.0);
    let (w1, ei, rho_a) = span_constants();
    let me = 1e-4;
    let node = PER_SPAN / 2;
    let (x, y) = (4 * node, 4 * node + 1);
    assert_eq!(r.dof_labels()[x], format!("node{node}.x"));
    let loads = Loads {
        list: (0..SPANS)
            .map(|k| {
                let d = 4 * (k * PER_SPAN + PER_SPAN / 2);
                Load::Unbalance {
                    x: d,
                    y: d + 1,
                    magnitude: me,
                    phase: if k % 2 == 0 {
                        0.0
                    } else {
                        std::f64::consts::PI
                    },
                }
            })
            .collect(),
    };
    let rub = whirl::elements::Rub::new(x, y, 1.0, 1e6, 0.0);
    let model = MechanicalModel::rotor(r, 0.5 * w1, vec![Box::new(rub)], loads);
    let hb_opts = HarmonicOptions {
        harmonics: 1,
        condense: Some(true),
        ..Default::default()
    };
    let mut hb = speed_balance(model, &hb_opts, 0.5 * w1, 1).reporting(vec![x, y]);
    let opts = ContinuationOptions {
        stability: false,
        ..Default::default()
    };
    let c = continue_balance(
        &mut hb,
        (0.5 * w1, 0.6 * w1),
        &opts,
        x,
        &mut whirl::system::Silent,
    );
    assert!(c.status.is_success(), "{:?}", c.status);
    assert_eq!(c.dofs.as_deref(), Some(&[x, y][..]));
    assert!(c.points.len() >= 3);
    let mut worst = 0.0f64;
    for p in &c.points {
        let omega = p.parameter;
        let beta = (rho_a * omega * omega / ei).powf(0.25);
        let h = beta * SPAN / 2.0;
        let want = (me * omega * omega * (h.tan() - h.tanh()) / (4.0 * ei * beta.powi(3))).abs();
        for got in &p.amplitudes {
            worst = worst.max(((got - want) / want).abs());
        }
    }
    println!(
        "{} points: worst relative error {worst:.2e}",
        c.points.len()
    );
    assert!(worst < 1e-5, "{worst:e}");
    let Structure::Rotor(r) = hb.system.structure() else {
        panic!("a rotor")
    };
    assert!(
        !r.has_dense_matrices(),
        "the condensed balance made a dense matrix"
    );
}

/// A 10-span line shaft of 1000 elements (4004 DOF, above the 3000 of the dense analyses) with
/// viscous dampers at the midspans and a rub at the first one that the unbalances push into
/// contact, as a study: `frf` in speed is condensed on the rub by itself, and its files hold
/// only the rub's DOFs (`dofs` absent: above 3000 DOFs every DOF at every point would be
/// megabytes); `dofs = [...]` picks others; a time-domain analysis is refused at its kind.
/// Reference for the orbit: the full balance's own residual on all n(2H+1) = 28 028
/// equations at the last point's reconstructed orbit (the dense full balance, 128 MB a
/// matrix, made here only to check): 1e-9 of the largest unbalance force m e Ω².
#[test]
fn a_4004_dof_rotor_with_a_rub_runs_condensed_from_a_study() {
    use whirl::continuation::ContinuationOptions;
    use whirl::harmonic::response::{continue_balance, speed_balance};
    use whirl::harmonic::{HarmonicBalance, HarmonicOptions};
    use whirl::system::{ParamId, Residual};
    let spans = 10;
    let mut bearings: Vec<String> = (0..=spans)
        .map(|k| format!("{{ node = {}, kxx = 1e14, kyy = 1e14 }}", 100 * k))
        .collect();
    bearings.extend(
        (0..spans).map(|k| format!("{{ node = {}, cxx = 300.0, cyy = 300.0 }}", 100 * k + 50)),
    );
    let loads: Vec<String> = (0..spans)
        .map(|k| {
            let phase = if k % 2 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            };
            format!(
                "{{ kind = \"unbalance\", node = {}, magnitude = 1e-4, phase = {phase:?} }}",
                100 * k + 50
            )
        })
        .collect();
    let study = |analysis: &str| {
        format!(
            "name = \"large\"\n[model]\nkind = \"rotor\"\n\
             material = {{ density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }}\n\
             shaft = [ {{ length = 10.0, outer_diameter = 0.05, elements = 1000 }} ]\n\
             bearings = [ {} ]\n\
             nonlinear = [ {{ kind = \"rub\", node = 50, clearance = 5.0e-5, stiffness = 2.0e6, \
             friction = 0.1, radius = 0.025, smoothing = 2.0e-6 }} ]\n\
             loads = [ {} ]\n[[analysis]]\nname = \"a\"\n{analysis}",
            bearings.join(", "),
            loads.join(", ")
        )
    };
    let frf = "kind = \"frf\"\nparameter = \"speed\"\nrange = [560.0, 600.0]\nharmonics = 3\n\
               response_dof = 200\ncontinuation = { stability = false }\n";
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("large.toml");
    std::fs::write(&file, study(frf)).unwrap();
    let json = support::run_only(file.to_str().unwrap(), "a", &tmp.path().join("out"));
    assert_eq!(json["ndof"], 4004);
    assert_eq!(json["dofs"], serde_json::json!([200, 201]));
    let csv = std::fs::read_to_string(tmp.path().join("out/a.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "speed,amplitude,amp_200,amp_201,stable"
    );
    // Contact: the rub's DOF passes its clearance on the branch.
    let peak = json["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["amplitude"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(peak > 5.0e-5, "{peak}");

    // Listed DOFs (the response DOF added), and the refusals above 3000 DOFs.
    let listed = frf.replace(
        "response_dof = 200",
        "response_dof = 200\ndofs = [2000, 2001]",
    );
    let s = whirl::study::resolve("large.toml", &study(&listed)).unwrap();
    assert_eq!(s.analyses[0].reported_dofs(), Some(&vec![2000, 2001, 200]));
    for (analysis, key) in [
        (
            "kind = \"time_series\"\nset = { speed = 500.0 }\nduration = 0.01\n",
            "kind",
        ),
        (
            &frf.replace("harmonics = 3", "harmonics = 3\ncondense = false"),
            "condense",
        ),
    ] {
        let Err(e) = whirl::study::resolve("large.toml", &study(analysis)) else {
            panic!("accepted: {analysis}")
        };
        let e = e.to_string();
        assert!(e.contains("4004 DOFs"), "{e}");
        assert!(e.contains(&format!("analysis[0].{key}")), "{e}");
    }

    // The orbit against the full balance's equations.
    let s = whirl::study::resolve("large.toml", &study(frf)).unwrap();
    let model = s.model.matrix().unwrap().clone();
    let hb_opts = HarmonicOptions {
        harmonics: 3,
        condense: Some(true),
        ..Default::default()
    };
    let opts = ContinuationOptions {
        stability: false,
        ..Default::default()
    };
    let mut hb = speed_balance(model.clone(), &hb_opts, 560.0, 1);
    let c = continue_balance(
        &mut hb,
        (560.0, 600.0),
        &opts,
        200,
        &mut whirl::system::Silent,
    );
    assert!(c.status.is_success(), "{:?}", c.status);
    let end = c.points.last().unwrap();
    let p = end.parameter;
    let full_opts = HarmonicOptions {
        condense: Some(false),
        ..hb_opts
    };
    let mut full =
        HarmonicBalance::new(model, &full_opts, ParamId("speed".into()), p).with_order(1.0);
    let mut r = vec![0.0; full.dim()];
    full.residual_into(&end.coefficients, p, &mut r);
    let worst = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let force = 1e-4 * p * p;
    println!("full residual {worst:.2e} N of {force:.2} N");
    assert!(worst < 1e-9 * force, "{worst:e}");
}
