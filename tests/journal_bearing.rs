//! Short journal bearings: static equilibrium and linearised coefficients against ROSS and
//! the closed-form short-bearing results.

use faer::Mat;
use whirl::elements::{Cavitation, FilmBearing, ShortFilm};
use whirl::modal::equilibria;
use whirl::models::{Load, Loads, MechanicalModel};
use whirl::system::LocalNonlinearity;

/// A journal of mass `mass` [kg] under a static load of 500 N along −y, on one short bearing:
/// D = 0.1 m, L = 0.03 m, c = 0.1 mm, μ = 0.01 Pa·s (the bearing of
/// `tests/data/ross_short_bearing.md`).
fn journal_on_bearing(mass: f64) -> MechanicalModel {
    let film = ShortFilm {
        radius: 0.05,
        length: 0.03,
        clearance: 1e-4,
        viscosity: 0.01,
        cavitation: Cavitation::HalfSommerfeld,
    };
    let bearing = FilmBearing::journal((0, 1), film);
    let elements: Vec<Box<dyn LocalNonlinearity>> = vec![Box::new(bearing)];
    MechanicalModel::new(
        Mat::<f64>::identity(2, 2) * faer::Scale(mass),
        Mat::zeros(2, 2),
        Mat::zeros(2, 2),
        elements,
        vec![0.0; 2],
    )
    .with_loads(
        Loads {
            list: vec![Load::Static(vec![0.0, -500.0])],
        },
        0.0,
    )
}

/// ROSS 2.3.0's `CylindricalBearing` at six speeds (the CSV block of
/// `tests/data/ross_short_bearing.md`, made once with ROSS from PyPI; see the file for how):
/// speed, ε, attitude (ROSS's, see below), S, then kxx … cyy.
fn ross_rows() -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ross_short_bearing.md"
    ))
    .expect("reference file");
    let block = text
        .split("```csv\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("csv block");
    block
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect()
}

/// Equilibrium eccentricity, Sommerfeld number and the eight coefficients against ROSS's
/// closed-form short bearing (Friswell et al. 2010 §5.5: ε from the quartic in the modified
/// Sommerfeld number, then k_ij = (W/c) a_ij(ε), c_ij = (W/(cΩ)) b_ij(ε)). whirl solves the
/// equilibrium by Newton on its own film integrals and differentiates them exactly, so the
/// two agree to the rounding of ROSS's quartic root and of the Newton stop (1e-12 c): ε to
/// 1e-9, coefficients to 1e-8 of the largest of their matrix. The attitude angle is checked
/// against the textbook tan ψ = π √(1 − ε²)/(4ε) (Hamrock et al. 2004, eq. 12.50):
/// ROSS 2.3.0's own column evaluates arctan(π √(1 − ε²)/4 · ε) (operator precedence), which
/// the reference file documents.
#[test]
fn equilibrium_and_coefficients_match_ross() {
    let rows = ross_rows();
    assert_eq!(rows.len(), 6);
    let speeds: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let result = equilibria(&journal_on_bearing(1.0), &speeds);
    assert!(result.status.is_success(), "{:?}", result.status);
    for (row, p) in rows.iter().zip(&result.points) {
        let f = &p.films[0];
        let eps = row[1];
        assert!(
            (f.eccentricity_ratio - eps).abs() < 1e-9,
            "Ω = {}: ε {} vs ROSS {eps}",
            row[0],
            f.eccentricity_ratio
        );
        let textbook = (std::f64::consts::PI * (1.0 - eps * eps).sqrt() / (4.0 * eps)).atan();
        assert!(
            (f.attitude_angle - textbook).abs() < 1e-9,
            "Ω = {}: attitude {} vs {textbook}",
            row[0],
            f.attitude_angle
        );
        let s = f.sommerfeld.expect("a loaded journal bearing");
        assert!((s - row[3]).abs() < 1e-12 * row[3], "S {s} vs {}", row[3]);
        // The load line: the film carries (0, −500) N.
        assert!((f.load[1] + 500.0).abs() < 1e-6 && f.load[0].abs() < 1e-6);
        let kmax = row[4..8].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let cmax = row[8..12].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..4 {
            assert!(
                (f.stiffness[i] - row[4 + i]).abs() < 1e-8 * kmax,
                "Ω = {}: k[{i}] {} vs ROSS {}",
                row[0],
                f.stiffness[i],
                row[4 + i]
            );
            assert!(
                (f.damping[i] - row[8 + i]).abs() < 1e-8 * cmax,
                "Ω = {}: c[{i}] {} vs ROSS {}",
                row[0],
                f.damping[i],
                row[8 + i]
            );
        }
    }
}

/// A load beyond what the film carries at the lowest speed ends the sweep with
/// `no_equilibrium` or `bearing_contact` at that speed, never a panic or NaN; the speeds
/// reached before are kept.
#[test]
fn overload_is_a_status() {
    let model = journal_on_bearing(1.0);
    // At ε = 0.999 (the film's limit) the modified Sommerfeld number (1 − ε²)²/(ε √(π²(1 − ε²)
    // + 16ε²)) is 1.0e-6, i.e. 500 N is carried only above Ω ≈ 1.5e-3 rad/s.
    let r = equilibria(&model, &[100.0, 1.0, 1e-4]);
    assert_eq!(r.points.len(), 2, "{:?}", r.status);
    assert!(
        matches!(r.status.label(), "no_equilibrium" | "bearing_contact"),
        "{:?}",
        r.status
    );
    let at = match r.status {
        whirl::system::Status::NoEquilibrium { at }
        | whirl::system::Status::BearingContact { at } => at,
        _ => unreachable!(),
    };
    assert!((1e-4..1.0).contains(&at), "lost at {at}");
    for p in &r.points {
        assert!(p.films[0].stiffness.iter().all(|k| k.is_finite()));
    }
}

/// Friswell et al. (2010) §5.5 short-bearing coefficients in closed form (as ROSS uses them,
/// `tests/data/ross_short_bearing.md`): the dimensionless K̄ = K c/W and C̄ = C Ω c/W at
/// eccentricity ratio ε, [xx, xy, yx, yy] each, the load along −y.
fn friswell(e: f64) -> ([f64; 4], [f64; 4]) {
    use std::f64::consts::PI;
    let p2 = PI * PI;
    let (e2, s) = (e * e, (1.0 - e * e).sqrt());
    let h0 = 1.0 / (p2 * (1.0 - e2) + 16.0 * e2).powf(1.5);
    let k = [
        4.0 * h0 * (p2 * (2.0 - e2) + 16.0 * e2),
        h0 * PI * (p2 * (1.0 - e2).powi(2) - 16.0 * e2 * e2) / (e * s),
        -h0 * PI * (p2 * (1.0 - e2) * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2)) / (e * s),
        4.0 * h0 * (p2 * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2) / (1.0 - e2)),
    ];
    let cxy = -8.0 * h0 * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2);
    let c = [
        2.0 * PI * h0 * s * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2) / e,
        cxy,
        cxy,
        2.0 * PI * h0 * (p2 * (1.0 - e2).powi(2) + 48.0 * e2) / (e * s),
    ];
    (k, c)
}

/// Lund's threshold of a rigid rotor on two identical bearings (Lund 1966; Childs 1993,
/// §3.7): from dimensionless K̄, C̄, the equivalent stiffness κ and whirl ratio γ = ν/Ω at
/// the onset, and the critical mass parameter M̄_c = m c Ω²/W = κ/γ² (γ² ≤ 0: stable at any
/// mass).
fn lund(k: [f64; 4], c: [f64; 4]) -> (f64, f64) {
    let kappa = (k[0] * c[3] + k[3] * c[0] - k[1] * c[2] - k[2] * c[1]) / (c[0] + c[3]);
    let g2 = ((k[0] - kappa) * (k[3] - kappa) - k[1] * k[2]) / (c[0] * c[3] - c[1] * c[2]);
    (kappa, g2)
}

/// The linear stability of a rigid rotor on short bearings. (1) The published limits of the
/// short bearing (Lund 1966; Childs 1993 §3.7): the whirl ratio at onset → 1/2 as ε → 0,
/// and no threshold (stable at any mass) above ε ≈ 0.756 — from whirl's own equilibrium
/// coefficients, ε scanned by speed: γ within 1e-3 of 1/2 at ε < 0.02 (γ − 1/2 = O(ε²)) and
/// the sign change of γ² at 0.7560 ± 1e-3 (the closed form puts it at 0.75603).
/// (2) A 50.97 kg journal (W = m g = 500 N): the speed where the eigenvalues of whirl's
/// linearised 2-DOF model cross the axis, found by bisection, against Lund's critical mass
/// from Friswell's closed-form coefficients at whirl's equilibrium ε: m c Ω² / W = M̄_c to
/// 1e-6 and the crossing eigenvalue's frequency ν/Ω = γ to 1e-6 (bisection to 1e-10 Ω).
#[test]
fn rigid_rotor_threshold_matches_lund() {
    let model = journal_on_bearing(1.0);
    let w = 500.0;
    let c = 1e-4;
    let dimensionless = |p: &whirl::modal::EquilibriumPoint| {
        let f = &p.films[0];
        let k = f.stiffness.map(|v| v * c / w);
        let d = f.damping.map(|v| v * p.speed * c / w);
        (f.eccentricity_ratio, k, d)
    };
    // (1) the limits, over a speed scan.
    let speeds: Vec<f64> = (0..400).map(|i| 5.0 * 1.03f64.powi(i)).collect();
    let r = equilibria(&model, &speeds);
    assert!(r.status.is_success(), "{:?}", r.status);
    let mut small = None;
    let mut sign_change = None;
    let mut last: Option<(f64, f64)> = None;
    for p in &r.points {
        let (eps, k, d) = dimensionless(p);
        let (_, g2) = lund(k, d);
        if eps < 0.02 && small.is_none() {
            small = Some((eps, g2.sqrt()));
        }
        if let Some((e0, g0)) = last {
            if (g0 > 0.0) != (g2 > 0.0) {
                sign_change = Some(e0 + (eps - e0) * g0 / (g0 - g2));
            }
        }
        last = Some((eps, g2));
    }
    let (eps, gamma) = small.expect("a nearly centred journal in the scan");
    assert!((gamma - 0.5).abs() < 1e-3, "ε = {eps}: γ = {gamma}");
    let onset = sign_change.expect("the threshold's end in the scan");
    assert!(
        (onset - 0.7560).abs() < 1e-3,
        "no threshold above ε = {onset}"
    );

    // (2) the eigenvalue crossing of a 500 N journal against Lund's formula.
    let m = w / 9.81;
    let growth = |speed: f64| -> (f64, f64, f64) {
        let r = equilibria(&model, &[speed]);
        let f = &r.points[0].films[0];
        let a = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 2) | (1, 3) => 1.0,
            (2 | 3, 0 | 1) => -f.stiffness[(i - 2) * 2 + j] / m,
            (2 | 3, 2 | 3) => -f.damping[(i - 2) * 2 + j - 2] / m,
            _ => 0.0,
        });
        let ev = whirl::linalg::eigenvalues(a.as_ref()).expect("eigenvalues");
        let top = ev
            .iter()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .copied()
            .expect("four");
        (top.re, top.im.abs(), f.eccentricity_ratio)
    };
    let (mut lo, mut hi) = (50.0, 5000.0);
    assert!(growth(lo).0 < 0.0 && growth(hi).0 > 0.0);
    while hi - lo > 1e-10 * hi {
        let mid = 0.5 * (lo + hi);
        if growth(mid).0 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (_, nu, eps) = growth(hi);
    let (k, d) = friswell(eps);
    let (kappa, g2) = lund(k, d);
    let critical = kappa / g2;
    let mass_parameter = m * c * hi * hi / w;
    println!(
        "threshold {hi} rad/s at ε = {eps}: M̄ = {mass_parameter}, Lund {critical}; ν/Ω = {}",
        nu / hi
    );
    assert!(
        (mass_parameter - critical).abs() < 1e-6 * critical,
        "M̄ {mass_parameter} vs Lund {critical}"
    );
    assert!(
        (nu / hi - g2.sqrt()).abs() < 1e-6,
        "whirl ratio {} vs {}",
        nu / hi,
        g2.sqrt()
    );

    // (3) The Hopf point located on the equilibrium branch of the nonlinear model (the
    // `bearing_equilibrium` analysis's search) is that threshold: to 1e-6 of the speed and
    // of the whirl ratio, losing stability with rising speed.
    let heavy = journal_on_bearing(m);
    let mut branch = equilibria(&heavy, &[300.0, 600.0, 900.0, 1200.0]);
    let hopf = whirl::modal::oil_whirl::locate_hopf(&heavy, &mut branch).expect("small model");
    assert_eq!(hopf.len(), 1, "{hopf:?}");
    let h = &hopf[0];
    assert!(
        (h.speed - hi).abs() < 1e-6 * hi,
        "Hopf at {} vs threshold {hi}",
        h.speed
    );
    assert!((h.whirl_ratio - g2.sqrt()).abs() < 1e-6, "{h:?}");
    assert!(h.loses_stability);
    assert!(branch.points[0].growth.unwrap() < 0.0 && branch.points[3].growth.unwrap() > 0.0);
}

mod support;

/// A Jeffcott rotor on two short bearings (the study's model) with `analyses` appended, and
/// the bearing table's extra keys `extra` on the first bearing.
fn rotor_study(extra: &str, analyses: &str) -> String {
    format!(
        r#"name = "films"
[model]
kind = "rotor"
material = {{ density = 7850.0, youngs_modulus = 2.1e11, shear_modulus = 8.1e10 }}
shaft = [ {{ length = 0.6, outer_diameter = 0.04, elements = 6 }} ]
disks = [ {{ node = 3, mass = 10.0, polar_inertia = 0.05, diametral_inertia = 0.025 }} ]
nonlinear = [
  {{ kind = "short_journal", node = 0, length = 0.02, diameter = 0.04, clearance = 4.0e-5, viscosity = 0.01{extra} }},
  {{ kind = "short_journal", node = 6, length = 0.02, diameter = 0.04, clearance = 4.0e-5, viscosity = 0.01 }},
]
loads = [ {{ kind = "gravity", acceleration = [0.0, -9.81] }} ]
{analyses}"#
    )
}

const EQUILIBRIUM: &str = r#"
[[analysis]]
name = "eq"
kind = "bearing_equilibrium"
speed = [20.0, 2000.0]
points = 5
"#;

/// Bad film input is refused at its key (exit 2, nothing written): non-positive geometry
/// and viscosity, a clearance beyond the radius, a housing on the journal's node or on no
/// node, an unknown cavitation model, a finite film's keys on a closed form, Reynolds
/// cavitation on the long film, grids too small, odd, too large or malformed, a groove at
/// no angle, speeds from rest, an equilibrium without films, too few shooting steps.
#[test]
fn bad_film_input_is_rejected_at_its_key() {
    let modal0 = "\n[[analysis]]\nname = \"m\"\nkind = \"modal\"\nspeed = 0.0\n";
    let campbell0 = "\n[[analysis]]\nname = \"c\"\nkind = \"campbell\"\nspeed = [0.0, 100.0]\n";
    let cycles_shot = "\n[[analysis]]\nname = \"l\"\nkind = \"limit_cycles\"\nspeed = [800.0, \
                       1100.0]\nshooting_steps = 10\n";
    let cases = vec![
        (
            rotor_study(", clearance = -1e-5", EQUILIBRIUM).replacen("clearance = 4.0e-5, ", "", 1),
            "8:101".to_string(),
            "expected a radial clearance [m] > 0",
        ),
        (
            rotor_study("", EQUILIBRIUM).replacen("viscosity = 0.01", "viscosity = 0.0", 1),
            "8".to_string(),
            "expected a dynamic viscosity [Pa·s] > 0",
        ),
        (
            rotor_study("", EQUILIBRIUM).replacen("clearance = 4.0e-5", "clearance = 0.03", 1),
            "8".to_string(),
            "below the journal radius",
        ),
        (
            rotor_study(", housing = 0", EQUILIBRIUM),
            "8".to_string(),
            "other than the journal's `node`",
        ),
        (
            rotor_study(", housing = 9", EQUILIBRIUM),
            "8".to_string(),
            "node 9 does not exist",
        ),
        (
            rotor_study("", EQUILIBRIUM).replacen("node = 0, length", "node = 7, length", 1),
            "8".to_string(),
            "node 7 does not exist",
        ),
        (
            rotor_study(", cavitation = \"elrod\"", EQUILIBRIUM),
            "8".to_string(),
            "half_sommerfeld",
        ),
        (
            rotor_study(", grid = [60, 20]", EQUILIBRIUM),
            "8".to_string(),
            "`grid` is a key of `finite_journal`, not of `short_journal`",
        ),
        (
            rotor_study(", groove = 1.0", EQUILIBRIUM).replacen("short_journal", "long_journal", 1),
            "8".to_string(),
            "`groove` is a key of `finite_journal`",
        ),
        (
            rotor_study(", cavitation = \"reynolds\"", EQUILIBRIUM).replacen(
                "short_journal",
                "long_journal",
                1,
            ),
            "8".to_string(),
            "no closed form with Reynolds cavitation",
        ),
        (
            rotor_study(", grid = [4, 20]", EQUILIBRIUM).replacen(
                "short_journal",
                "finite_journal",
                1,
            ),
            "8".to_string(),
            "expected 8 ≤ cells around the film ≤ 720, found 4",
        ),
        (
            rotor_study(", grid = [60, 21]", EQUILIBRIUM).replacen(
                "short_journal",
                "finite_journal",
                1,
            ),
            "8".to_string(),
            "cells along the film (even)",
        ),
        (
            rotor_study(", grid = [60, 1000]", EQUILIBRIUM).replacen(
                "short_journal",
                "finite_journal",
                1,
            ),
            "8".to_string(),
            "≤ 160, found 1000",
        ),
        (
            rotor_study(", grid = [60]", EQUILIBRIUM).replacen(
                "short_journal",
                "finite_journal",
                1,
            ),
            "8".to_string(),
            "expected an array of exactly two values",
        ),
        (
            rotor_study(", groove = inf", EQUILIBRIUM).replacen(
                "short_journal",
                "finite_journal",
                1,
            ),
            "8".to_string(),
            "expected a finite number, found inf",
        ),
        (
            rotor_study("", modal0),
            "16".to_string(),
            "a fluid film carries no load at rest",
        ),
        (
            rotor_study("", campbell0),
            "16".to_string(),
            "a fluid film carries no load at rest",
        ),
        (
            rotor_study("", EQUILIBRIUM)
                .replace("short_journal", "rub")
                .replace(
                    "length = 0.02, diameter = 0.04, clearance = 4.0e-5, viscosity = 0.01",
                    "clearance = 1e-4, stiffness = 1e6",
                ),
            "15".to_string(),
            "the rotor has no fluid-film element",
        ),
        (
            rotor_study("", cycles_shot),
            "17".to_string(),
            "`analysis[0].shooting_steps`",
        ),
    ];
    support::assert_rejected(&cases);
}

/// studies/journal_bearing_theories.toml, and its bearings as short and long films: all run
/// (exit 0) and find oil whirl. At L/D = 0.5 both closed forms neglect a pressure flow the
/// finite film has (side or circumferential leakage), so each carries more: the finite
/// journal sits at a larger eccentricity than either (0.81 against 0.76 and 0.40 at
/// 20 rad/s) and its whirl ratio is near 1/2 like theirs. The finite film itself is checked
/// in src/elements/finite_film.rs (limits, grid order, Raimondi & Boyd).
#[test]
fn finite_bearings_lie_beyond_both_closed_forms() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/journal_bearing_theories.toml"
    ))
    .unwrap();
    let closed = |kind: &str| {
        text.replace("finite_journal", kind)
            .replace(
                "cavitation = \"reynolds\", grid = [60, 20], groove = 1.5707963",
                "",
            )
            .replace("points = 200", "points = 20")
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut first = Vec::new();
    for (name, study) in [
        ("finite", text.replace("points = 200", "points = 20")),
        ("short", closed("short_journal")),
        ("long", closed("long_journal")),
    ] {
        let file = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&file, &study).unwrap();
        let out = tmp.path().join(name);
        let (code, err) = support::run(&file, &out);
        assert_eq!(code, Some(0), "{name}: {err}");
        let eq: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("equilibrium.json")).unwrap())
                .unwrap();
        let hopf = &eq["hopf"][0];
        let ratio = hopf["whirl_ratio"].as_f64().unwrap();
        assert!((ratio - 0.5).abs() < 0.01, "{name}: whirl ratio {ratio}");
        first.push(
            eq["points"][0]["films"][0]["eccentricity_ratio"]
                .as_f64()
                .unwrap(),
        );
    }
    assert!(first[0] > first[1] && first[0] > first[2], "{first:?}");
}

/// A rotor too heavy for its films at the low speeds: a coast-down equilibrium sweep ends
/// with `no_equilibrium` or `bearing_contact` (exit 1) at a speed inside the sweep and keeps
/// the speeds reached before; a Campbell diagram from a speed the films cannot carry the
/// rotor at ends with the same status, its files written.
#[test]
fn equilibrium_lost_is_a_status_with_the_speeds_before() {
    let heavy = rotor_study(
        "",
        r#"
[[analysis]]
name = "eq"
kind = "bearing_equilibrium"
speed = [2000.0, 0.01]
points = 6

[[analysis]]
name = "campbell"
kind = "campbell"
speed = [0.01, 100.0]
points = 4
"#,
    )
    .replace("mass = 10.0", "mass = 5000.0");
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("heavy.toml");
    std::fs::write(&file, &heavy).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(1), "{err}");
    let summary = support::read_json(&out.join("summary.json"));
    for a in summary["analyses"].as_array().unwrap() {
        let status = a["status"].as_str().unwrap();
        assert!(
            matches!(status, "no_equilibrium" | "bearing_contact"),
            "{a}"
        );
        for f in a["files"].as_array().unwrap() {
            assert!(out.join(f.as_str().unwrap()).exists(), "{f}");
        }
    }
    let eq: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("eq.json")).unwrap()).unwrap();
    let kept = eq["points"].as_array().unwrap().len();
    assert!((1..6).contains(&kept), "{kept} speeds kept");
    let at = eq["status"]["at"].as_f64().unwrap();
    let last = eq["points"][kept - 1]["speed"].as_f64().unwrap();
    assert!(at <= last && at > 0.01, "lost at {at}, last kept {last}");
    support::assert_replots(&out.join("eq.json"));
}

/// The two routes to a film-supported rotor's small unbalance response agree: harmonic
/// balance on the nonlinear film forces (condensed on the journals, H = 3, Newton at each
/// speed from the static equilibrium) against the linear unbalance response of the rotor
/// with the films' linearised coefficients at its equilibrium (one complex solve). They
/// differ only by the films' nonlinearity over the orbit, whose first-harmonic effect is
/// relative O(a²) in the orbit a (quadratic terms return to the first harmonic at third
/// order): measured 9.5e-6 at orbits of ~1e-2 c and 9.5e-8 at 10× less unbalance (the
/// O(a²) slope exactly); asserted < 1e-6 at the smaller and falling ≥ 30× (room for the next
/// order). (This test found `MechanicalModel::with_loads` leaving a rotor's C(Ω), K(Ω) at
/// the old speed: a 0.3 % difference without the gyroscopic terms.)
#[test]
fn harmonic_balance_on_films_tends_to_the_linearised_response() {
    use whirl::harmonic::{HarmonicBalance, HarmonicOptions};
    use whirl::modal::equilibrium::linearised_bearings;
    use whirl::modal::{unbalance_response_streamed, Unbalance};
    use whirl::system::{ParamId, Stats};
    let text = rotor_study("", EQUILIBRIUM);
    let study = whirl::study::resolve("films.toml", &text).expect("valid study");
    let whirl::study::dynamics::Model::Rotor(rm) = &study.model else {
        panic!("a rotor")
    };
    let base = rm.dynamic.clone().expect("films build the composed model");
    let (node, x) = (3, rm.rotor.dof(3, whirl::fe::Dof::X));
    let n = whirl::system::SecondOrderSystem::ndof(&base);
    let mut errors = Vec::new();
    for magnitude in [1e-6, 1e-7] {
        let mut worst = 0.0f64;
        for speed in [300.0, 600.0, 900.0] {
            // Linear: equilibrium, coefficients, unbalance response.
            let eq = equilibria(&base, &[speed]);
            let rotor = rm
                .rotor
                .clone()
                .with_bearings(linearised_bearings(&base, &rm.rotor, &eq));
            let unbalance = [Unbalance {
                node,
                magnitude,
                phase: 0.0,
            }];
            let lin =
                unbalance_response_streamed(&rotor, &unbalance, &[speed], &[node], &mut |_| {});
            let r = &lin.points[0].responses[0];
            // Nonlinear: the same unbalance as a load of the composed model.
            let mut loads = base.loads().clone();
            loads.list.push(Load::Unbalance {
                x,
                y: x + 1,
                magnitude,
                phase: 0.0,
            });
            let model = base.clone().with_loads(loads, speed);
            let opts = HarmonicOptions {
                harmonics: 3,
                samples: 64,
                subharmonic: 1,
                condense: Some(true),
            };
            let mut hb = HarmonicBalance::new(model, &opts, ParamId("speed".into()), speed)
                .with_order(1.0)
                .condensed();
            let mut u = hb.linear_guess(speed);
            let report = whirl::continuation::newton::solve(
                &mut hb,
                &mut u,
                speed,
                &whirl::continuation::newton::NewtonOptions {
                    tolerance: 1e-13,
                    max_iterations: 30,
                    scale: 1e-5,
                },
                &mut Stats::default(),
            );
            assert!(report.converged, "Ω = {speed}: {report:?}");
            let full = hb.expand(&u, speed);
            let (c1, s1) = (full[n + x], full[2 * n + x]);
            let (cy, sy) = (full[n + x + 1], full[2 * n + x + 1]);
            let hb_x = c1.hypot(s1);
            let hb_y = cy.hypot(sy);
            let ex = (hb_x - r.x_amplitude).abs() / r.x_amplitude;
            let ey = (hb_y - r.y_amplitude).abs() / r.y_amplitude;
            worst = worst.max(ex).max(ey);
        }
        errors.push(worst);
    }
    println!("relative differences {errors:?}");
    assert!(errors[1] < 1e-6, "{errors:?}");
    assert!(errors[0] / errors[1] > 30.0, "not O(a²): {errors:?}");
}

/// The synchronous unbalance response by harmonic balance on the nonlinear films (Hill
/// stability, condensed on the journals) loses stability at a Neimark–Sacker point that tends
/// to the Hopf point of the equilibrium branch as the unbalance vanishes — two independent
/// routes to the onset of oil whirl (Floquet multipliers of a periodic orbit vs eigenvalues
/// of the linearised equilibrium). The unbalance shifts the onset by O(me²): measured 2.8e-6
/// and 2.8e-8 of the speed at me = 1e-6 and 1e-7 kg·m; asserted < 1e-7 at the smaller and a
/// ≥ 30× fall (the slope 100×). The crossing multiplier's angle is 2π ν/Ω with the Hopf's
/// whirl ratio, to 1e-5.
#[test]
fn neimark_sacker_of_the_unbalance_response_tends_to_the_hopf_point() {
    let equilibrium = rotor_study(
        "",
        r#"
[[analysis]]
name = "eq"
kind = "bearing_equilibrium"
speed = [900.0, 1000.0]
points = 3
"#,
    );
    let tmp = tempfile::tempdir().unwrap();
    let run = |text: &str, name: &str| -> serde_json::Value {
        let file = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = tmp.path().join(name);
        let (code, err) = support::run(&file, &out);
        assert_eq!(code, Some(0), "{err}");
        serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap())
            .unwrap()
    };
    let eq = run(&equilibrium, "eq");
    let hopf = &eq["hopf"][0];
    let (speed, ratio) = (
        hopf["speed"].as_f64().unwrap(),
        hopf["whirl_ratio"].as_f64().unwrap(),
    );
    let mut shifts = Vec::new();
    for me in ["1.0e-6", "1.0e-7"] {
        let text = rotor_study(
            "",
            r#"
[[analysis]]
name = "hb"
kind = "frf"
parameter = "speed"
range = [900.0, 1000.0]
harmonics = 4
samples = 64
response_dof = 12
condense = true
"#,
        )
        .replace(
            "loads = [ { kind = \"gravity\", acceleration = [0.0, -9.81] } ]",
            &format!(
                "loads = [ {{ kind = \"gravity\", acceleration = [0.0, -9.81] }}, \
                 {{ kind = \"unbalance\", node = 3, magnitude = {me} }} ]"
            ),
        );
        let hb = run(&text, "hb");
        let ns: Vec<&serde_json::Value> = hb["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["kind"] == "neimark_sacker")
            .collect();
        assert_eq!(ns.len(), 1, "{:?}", hb["events"]);
        let at = ns[0]["parameter"].as_f64().unwrap();
        let mu = &ns[0]["multiplier"];
        let angle = mu[1].as_f64().unwrap().atan2(mu[0].as_f64().unwrap()).abs();
        let rotation = 1.0 - angle / std::f64::consts::TAU;
        assert!(
            (rotation - ratio).abs() < 1e-5,
            "ν/Ω {rotation} vs Hopf {ratio}"
        );
        shifts.push((at - speed).abs() / speed);
    }
    println!("NS − Hopf, relative: {shifts:?}");
    assert!(shifts[1] < 1e-7, "{shifts:?}");
    assert!(shifts[0] / shifts[1] > 30.0, "not O(me²): {shifts:?}");
}

mod common;

/// Oil whirl limit cycles of the rigid 500 N journal (`rigid_rotor_threshold_matches_lund`):
/// born at the Hopf point by autonomous harmonic balance (H = 8), the branch is supercritical
/// for this bearing at ε ≈ 0.40 (stable cycles above the threshold, whirl ratio 0.524 at
/// onset) and its first-order amplitude grows as √(Ω − Ω_h) (checked: the amplitude² over
/// Ω − Ω_h is constant to 10 % over the first 0.2 % of the speed). Against an independent
/// long-time integration (classical RK4, 2e5 steps per 100 periods, from the HB orbit
/// perturbed by 5 %): the attracting orbit's period 2π/ω to 1e-6 and its peak |x − x₀| to
/// 1e-4 relative (H = 8 truncation ~1e-6, RK4 error ~1e-9; 100 periods of decay of the
/// perturbation at the stable cycle's Floquet rate).
#[test]
fn oil_whirl_limit_cycles_by_autonomous_balance_match_integration() {
    use whirl::harmonic::autonomous::{limit_cycles, Criticality};
    use whirl::harmonic::HarmonicOptions;
    use whirl::system::{ParamId, SecondOrderSystem};
    let m = 500.0 / 9.81;
    let heavy = journal_on_bearing(m);
    let mut branch = equilibria(&heavy, &[600.0, 900.0]);
    let hopf = whirl::modal::oil_whirl::locate_hopf(&heavy, &mut branch).unwrap();
    let h = &hopf[0];
    let opts = HarmonicOptions {
        harmonics: 8,
        samples: 64,
        subharmonic: 1,
        condense: None,
    };
    let c = whirl::continuation::ContinuationOptions::default();
    let lc = limit_cycles(
        &heavy,
        &opts,
        &c,
        h,
        &branch.points[0],
        (600.0, 830.0),
        0,
        &mut whirl::system::Silent,
    )
    .expect("a cycle branch");
    assert_eq!(lc.criticality, Criticality::Supercritical);
    assert!(lc.curve.status.is_success(), "{:?}", lc.curve.status);
    let first = &lc.curve.points[0];
    let ratio = first.frequency.unwrap() / first.parameter;
    assert!(
        (ratio - h.whirl_ratio).abs() < 1e-2,
        "onset whirl ratio {ratio} vs {}",
        h.whirl_ratio
    );
    assert!(lc.curve.points.iter().all(|p| p.stable == Some(true)));
    // Normal form: r² ∝ Ω − Ω_h near the onset (r the first harmonic of x).
    let slopes: Vec<f64> = lc
        .curve
        .points
        .iter()
        .filter(|p| p.parameter - h.speed < 2e-3 * h.speed)
        .map(|p| (p.coefficients[2].powi(2) + p.coefficients[4].powi(2)) / (p.parameter - h.speed))
        .collect();
    assert!(slopes.len() >= 3, "{} points near the onset", slopes.len());
    let (lo, hi) = slopes
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(hi < 1.1 * lo, "r²/(Ω − Ω_h) from {lo:e} to {hi:e}");
    // The point nearest 820 rad/s, integrated at its speed.
    let p = lc
        .curve
        .points
        .iter()
        .min_by(|a, b| {
            (a.parameter - 820.0)
                .abs()
                .total_cmp(&(b.parameter - 820.0).abs())
        })
        .unwrap();
    let w = p.frequency.unwrap();
    let period = std::f64::consts::TAU / w;
    let mut sys = heavy.clone();
    sys.set_param(&ParamId("speed".into()), p.parameter);
    let n = 2;
    let mut y = common::hb_initial_state(&p.coefficients, n, w);
    let x0 = p.coefficients[0];
    for v in y.iter_mut() {
        *v *= 1.05;
    }
    let f = |t: f64, y: &[f64]| common::rhs(&sys, 0.0, t, y);
    let steps = 2000;
    y = common::rk4(f, &y, 100.0 * period, 100 * steps);
    // The last period, sampled: peak |x − x₀| and the upward crossings of x₀ for the period.
    let hstep = period / steps as f64;
    let (mut peak, mut crossings, mut t) = (0.0f64, Vec::new(), 0.0);
    for _ in 0..3 * steps {
        let next = common::rk4(f, &y, hstep, 1);
        if y[0] < x0 && next[0] >= x0 {
            crossings.push(t + hstep * (x0 - y[0]) / (next[0] - y[0]));
        }
        peak = peak.max((next[0] - x0).abs());
        y = next;
        t += hstep;
    }
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    assert!(
        (measured - period).abs() < 1e-6 * period,
        "period {measured} vs HB {period}"
    );
    // HB's peak of x − x₀ over one period, densely sampled.
    let hb_peak = (0..4000)
        .map(|k| {
            let th = std::f64::consts::TAU * k as f64 / 4000.0;
            (1..=8)
                .map(|j| {
                    let (c, s) = (p.coefficients[(2 * j - 1) * n], p.coefficients[2 * j * n]);
                    c * (j as f64 * th).cos() + s * (j as f64 * th).sin()
                })
                .sum::<f64>()
                .abs()
        })
        .fold(0.0f64, f64::max);
    assert!(
        (peak - hb_peak).abs() < 1e-4 * hb_peak,
        "peak {peak:e} vs HB {hb_peak:e}"
    );
    let _ = SecondOrderSystem::ndof(&sys);
}

/// The Friswell two-disk rotor on two short journal bearings
/// (studies/two_disk_journal_bearings.toml) against ROSS 2.3.0 on the same rotor (numbers
/// made once with ROSS from PyPI: tests/data/ross_two_disk_journal.md; ROSS's
/// `CylindricalBearing` under the statics' reactions, a rotor per speed so its coefficients
/// are exact there, the threshold by bisection to 1e-12). The eccentricities at 100 and
/// 200 rad/s and the stability threshold with its whirl ratio agree to 1e-8 (measured 2e-10:
/// both sides solve the same short-bearing and Timoshenko models to rounding). Continued
/// past 225 rad/s, the oil-whirl cycle fills the clearance: `bearing_contact` (exit 1), its
/// branch kept.
#[test]
fn two_disk_rotor_on_journal_bearings_matches_ross() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/two_disk_journal_bearings.toml"
    ))
    .unwrap();
    let model = &text[..text.find("[[analysis]]").unwrap()];
    let study = format!(
        r#"{model}
[[analysis]]
name = "eq"
kind = "bearing_equilibrium"
speed = [100.0, 200.0]
points = 2

[[analysis]]
name = "threshold"
kind = "bearing_equilibrium"
speed = [150.0, 300.0]
points = 4

[[analysis]]
name = "cycles"
kind = "limit_cycles"
speed = [150.0, 300.0]
points = 16
harmonics = 6
condense = true
"#
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("two_disk.toml");
    std::fs::write(&file, &study).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(1), "{err}");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap())
            .unwrap()
    };
    let eq = read("eq");
    // ROSS: ε at nodes 0 and 12.
    let ross = [
        [0.34762740545338244, 0.3730542002128957],
        [0.21016254705959547, 0.23124810780474833],
    ];
    for (p, want) in eq["points"].as_array().unwrap().iter().zip(ross) {
        for (f, w) in p["films"].as_array().unwrap().iter().zip(want) {
            let e = f["eccentricity_ratio"].as_f64().unwrap();
            assert!((e - w).abs() < 1e-8 * w, "{e} vs ROSS {w}");
        }
    }
    let hopf = &read("threshold")["hopf"][0];
    let (speed, ratio) = (
        hopf["speed"].as_f64().unwrap(),
        hopf["whirl_ratio"].as_f64().unwrap(),
    );
    assert!(
        (speed / 217.167333497855 - 1.0).abs() < 1e-8,
        "threshold {speed}"
    );
    assert!(
        (ratio / 0.5040728909500595 - 1.0).abs() < 1e-8,
        "whirl ratio {ratio}"
    );
    let cycles = read("cycles");
    assert_eq!(
        cycles["status"]["kind"], "bearing_contact",
        "{}",
        cycles["status"]
    );
    assert!(cycles["curve"]["points"].as_array().unwrap().len() > 10);
}

/// The squeeze-film damper rotor's jump in the unbalance magnitude
/// (studies/squeeze_film_damper_rotor.toml, `continuation` in `loads[0].magnitude` at
/// 495 rad/s) and its jump in speed are two sections of one fold curve in (Ω, m e): the
/// response continued in speed at the unbalance of a magnitude fold has a fold at 495 rad/s.
/// Both folds are located to the continuation's event tolerance; agreement to 1e-6 of the
/// speed (measured ~1e-8).
#[test]
fn unbalance_magnitude_and_speed_folds_lie_on_one_fold_curve() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/squeeze_film_damper_rotor.toml"
    ))
    .unwrap();
    let model = &text[..text.find("[[analysis]]").unwrap()];
    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, study: String| -> serde_json::Value {
        let file = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&file, &study).unwrap();
        let out = tmp.path().join(name);
        let (code, err) = support::run(&file, &out);
        assert_eq!(code, Some(0), "{err}");
        serde_json::from_str(&std::fs::read_to_string(out.join("a.json")).unwrap()).unwrap()
    };
    let common = "harmonics = 4\nsamples = 64\nresponse_dof = 0\ncondense = true\n";
    let sweep = run(
        "magnitude",
        format!(
            "{model}[[analysis]]\nname = \"a\"\nkind = \"continuation\"\nparameter = \
             \"loads[0].magnitude\"\nrange = [1.0e-4, 1.0e-3]\nomega = 495.0\n{common}"
        ),
    );
    let folds: Vec<f64> = sweep["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "fold")
        .map(|e| e["parameter"].as_f64().unwrap())
        .collect();
    assert_eq!(folds.len(), 2, "{folds:?}");
    for me in folds {
        let speed = run(
            "speed",
            format!(
                "{}[[analysis]]\nname = \"a\"\nkind = \"frf\"\nparameter = \"speed\"\nrange = \
                 [100.0, 600.0]\n{common}",
                model.replace("magnitude = 5.0e-4", &format!("magnitude = {me:e}"))
            ),
        );
        let nearest = speed["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["kind"] == "fold")
            .map(|e| e["parameter"].as_f64().unwrap())
            .min_by(|a, b| (a - 495.0).abs().total_cmp(&(b - 495.0).abs()))
            .unwrap();
        assert!(
            (nearest / 495.0 - 1.0).abs() < 1e-6,
            "m e = {me}: fold at {nearest} rad/s"
        );
    }
}

/// Past the Neimark–Sacker point of the Jeffcott rotor's unbalance branch
/// (studies/jeffcott_journal_bearings.toml, `whirl_torus`: Newmark at 50 µs, 1000 periods of
/// transient, 6000 stroboscopic samples at 1000 rad/s) the section points lie on a closed
/// curve — a circle about the static position, radius spread 1 %, no gap wider than 60° —
/// the quasi-periodic motion on a torus. Its radius and rotation number are those of the
/// free oil-whirl cycle by autonomous HB at the same speed (an independent method): radius
/// within 1 % (measured 0.2 %), rotation number within 1e-4 of ν/Ω (measured 3e-5; the small
/// unbalance's orbit rides on the whirl).
#[test]
fn quasi_periodic_whirl_is_a_closed_curve_on_the_limit_cycle() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/jeffcott_journal_bearings.toml"
    ))
    .unwrap();
    let model = &text[..text.find("[[analysis]]").unwrap()];
    let block = |name: &str| {
        let a = text
            .find(&format!("[[analysis]]\nname = \"{name}\""))
            .unwrap();
        let b = text[a + 1..]
            .find("[[analysis]]")
            .map_or(text.len(), |b| a + 1 + b);
        text[a..b].replace("shooting_steps = 128", "")
    };
    let (cycles, torus) = (block("whirl_cycles"), block("whirl_torus"));
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("torus.toml");
    std::fs::write(&file, format!("{model}{cycles}{torus}")).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(0), "{err}");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap())
            .unwrap()
    };
    let section = read("whirl_torus");
    let col = |k: usize| -> Vec<f64> {
        section["section"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (x, y) = (col(0), col(1));
    let n = x.len() as f64;
    let (cx, cy) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let r: Vec<f64> = x
        .iter()
        .zip(&y)
        .map(|(a, b)| (a - cx).hypot(b - cy))
        .collect();
    let mean = r.iter().sum::<f64>() / n;
    let spread = (r.iter().cloned().fold(f64::MIN, f64::max)
        - r.iter().cloned().fold(f64::MAX, f64::min))
        / mean;
    assert!(spread < 0.03, "radius spread {spread}");
    let tau = std::f64::consts::TAU;
    let mut angles: Vec<f64> = x
        .iter()
        .zip(&y)
        .map(|(a, b)| (b - cy).atan2(a - cx))
        .collect();
    let rotation = angles
        .windows(2)
        .map(|w| (w[1] - w[0]).rem_euclid(tau))
        .sum::<f64>()
        / (n - 1.0)
        / tau;
    angles.sort_by(f64::total_cmp);
    let gap = angles
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(angles[0] + tau - angles[angles.len() - 1], f64::max);
    assert!(
        gap < 60f64.to_radians(),
        "largest gap {} deg",
        gap.to_degrees()
    );
    // The HB cycle at 1000 rad/s, between its two nearest points.
    let curve = read("whirl_cycles");
    let pts: Vec<(f64, f64, f64)> = curve["curve"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["stable"] == true)
        .map(|p| {
            let s = p["parameter"].as_f64().unwrap();
            (
                s,
                p["frequency"].as_f64().unwrap() / s,
                p["amplitude"].as_f64().unwrap(),
            )
        })
        .collect();
    let k = pts
        .windows(2)
        .position(|w| w[0].0 <= 1000.0 && w[1].0 > 1000.0)
        .unwrap();
    let (a, b) = (pts[k], pts[k + 1]);
    let t = (1000.0 - a.0) / (b.0 - a.0);
    let (ratio, radius) = (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2));
    assert!(
        (mean / radius - 1.0).abs() < 0.01,
        "torus radius {mean} vs cycle {radius}"
    );
    assert!(
        (rotation - ratio).abs() < 1e-4,
        "rotation {rotation} vs ν/Ω {ratio}"
    );
}

/// The same oil-whirl cycle of the rigid 500 N journal by an independent method: autonomous
/// shooting (the period unknown, phase ẋ(0) = 0, Dormand–Prince at rtol 1e-11 with its
/// variational equations) from the HB orbit at the point nearest 820 rad/s. Shooting's period
/// equals HB's 2π/ω to 1e-7 (measured 2e-11; H = 8 truncation), and its Floquet multipliers
/// (the trivial one dropped) equal Hill's to 1e-4 in modulus (Hill's truncation at H = 8); the
/// cycle is stable by both. Continued in speed by the same PALC, the shooting branch stays
/// stable and its period follows HB's to 1e-5 at 830 rad/s (HB's nearest point within
/// 0.5 rad/s).
#[test]
fn oil_whirl_cycles_by_shooting_match_autonomous_balance() {
    use whirl::continuation::newton::{self, NewtonOptions};
    use whirl::continuation::Palc;
    use whirl::harmonic::autonomous::limit_cycles;
    use whirl::harmonic::HarmonicOptions;
    use whirl::system::{ParamId, Residual, Stats};
    use whirl::time::{Shooting, ShootingOptions, StateSpace};
    let heavy = journal_on_bearing(500.0 / 9.81);
    let mut branch = equilibria(&heavy, &[600.0, 900.0]);
    let hopf = whirl::modal::oil_whirl::locate_hopf(&heavy, &mut branch).unwrap();
    let opts = HarmonicOptions {
        harmonics: 8,
        samples: 64,
        subharmonic: 1,
        condense: None,
    };
    let c = whirl::continuation::ContinuationOptions::default();
    let lc = limit_cycles(
        &heavy,
        &opts,
        &c,
        &hopf[0],
        &branch.points[0],
        (600.0, 830.0),
        0,
        &mut whirl::system::Silent,
    )
    .unwrap();
    let near = |s: f64| {
        lc.curve
            .points
            .iter()
            .min_by(|a, b| (a.parameter - s).abs().total_cmp(&(b.parameter - s).abs()))
            .unwrap()
            .clone()
    };
    let p = near(820.0);
    let w = p.frequency.unwrap();
    let mut sh = Shooting::autonomous(
        StateSpace::new(heavy.clone(), 0.0).unwrap(),
        ParamId("speed".into()),
        ShootingOptions {
            phase_component: 1,
            ..ShootingOptions::default()
        },
    )
    .unwrap();
    let mut u = common::hb_initial_state(&p.coefficients, 2, w);
    u.push(std::f64::consts::TAU / w);
    // Steps to 1e-11 of the 1e-5 m orbit scale, 1e-16 absolute: the period (~1.6e-2 s) is
    // resolved to ~3e-18, so a 1e-17 criterion (1e-12) stalls at round-off on some HB
    // points (residual 7e-17 after 30 iterations at the point nearest 820 rad/s).
    let newton_opts = NewtonOptions {
        tolerance: 1e-11,
        max_iterations: 30,
        scale: 1e-5,
    };
    let rep = newton::solve(
        &mut sh,
        &mut u,
        p.parameter,
        &newton_opts,
        &mut Stats::default(),
    );
    assert!(rep.converged, "{rep:?}");
    let period = std::f64::consts::TAU / w;
    assert!(
        (u[4] / period - 1.0).abs() < 1e-7,
        "T {} vs HB {period}",
        u[4]
    );
    let mut shooting: Vec<f64> = sh
        .floquet_multipliers(&u, p.parameter)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .collect();
    let mut hill: Vec<f64> = p.multipliers.iter().map(|z| z[0].hypot(z[1])).collect();
    shooting.sort_by(f64::total_cmp);
    hill.sort_by(f64::total_cmp);
    assert_eq!(shooting.len(), hill.len(), "{shooting:?} vs {hill:?}");
    for (a, b) in shooting.iter().zip(&hill) {
        assert!((a - b).abs() < 1e-4, "|μ| {a} (shooting) vs {b} (Hill)");
    }
    assert!(shooting.iter().all(|&m| m < 1.0));
    let c = whirl::continuation::ContinuationOptions {
        // The state mixes positions (~1e-5 m) and velocities (~1e-2 m/s).
        state_scale: 1e-3,
        step: 0.2,
        step_max: 1.0,
        max_steps: 500,
        ..Default::default()
    };
    let b = Palc::new(
        &mut sh,
        c,
        p.parameter,
        830.0,
        "speed",
        &mut whirl::system::Silent,
    )
    .run(u);
    assert!(b.status.is_success(), "{:?}", b.status);
    assert!(b.points.iter().all(|q| q.stable == Some(true)));
    let last = b.points.last().unwrap();
    let hb = near(last.parameter);
    let t_hb = std::f64::consts::TAU / hb.frequency.unwrap();
    assert!(
        (last.parameter - hb.parameter).abs() < 0.5,
        "{} vs {}",
        last.parameter,
        hb.parameter
    );
    let dt = (last.state[4] / t_hb - 1.0).abs();
    assert!(
        dt < 1e-5,
        "period at {}: {} vs HB {t_hb} ({dt:e})",
        last.parameter,
        last.state[4]
    );
}

/// A time integration that drives a journal into its bearing's wall (a rotor 5000× too heavy
/// for its films, released from the centre) ends `bearing_contact` at the instant the
/// eccentricity passes 0.99 (exit 1), its series up to there written — not a silent passage
/// through the wall where the film is held at its limit.
#[test]
fn a_journal_driven_into_its_wall_ends_the_integration() {
    let heavy = rotor_study(
        "",
        r#"
[[analysis]]
name = "drop"
kind = "time_series"
set = { speed = 100.0 }
transient_time = 0.0
duration = 0.5
components = ["q0", "q1"]
samples = 500
integrator = { kind = "newmark", step = 1.0e-4 }
"#,
    )
    .replace("mass = 10.0", "mass = 50000.0");
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("drop.toml");
    std::fs::write(&file, &heavy).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(1), "{err}");
    let summary = support::read_json(&out.join("summary.json"));
    let a = &summary["analyses"][0];
    assert_eq!(a["status"], "bearing_contact", "{a}");
    let at = a["detail"]["at"].as_f64().unwrap();
    assert!(at > 0.0 && at < 0.5, "{at}");
    let csv = std::fs::read_to_string(out.join("drop.csv")).unwrap();
    assert!(csv.lines().count() > 10);
}

/// The same end by Dormand–Prince: a 5000 kg journal on one short bearing (a matrix model)
/// under 500 kN falls into its wall at once: `bearing_contact` (exit 1), not a success with
/// the journal held past its clearance.
#[test]
fn dormand_prince_ends_at_the_wall_too() {
    let study = r#"name = "dp"
[model]
kind = "mechanical"
mass = [[5000.0, 0.0], [0.0, 5000.0]]
damping = [[0.0, 0.0], [0.0, 0.0]]
stiffness = [[0.0, 0.0], [0.0, 0.0]]
nonlinear = [ { kind = "short_journal", dofs = [0, 1], length = 0.02, diameter = 0.04, clearance = 4.0e-5, viscosity = 0.01 } ]
loads = [ { kind = "static", dof = 1, force = -5.0e5 } ]

[[analysis]]
name = "drop"
kind = "time_series"
set = { speed = 100.0 }
transient_time = 0.0
duration = 0.5
components = ["q0", "q1"]
samples = 500
"#;
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("dp.toml");
    std::fs::write(&file, study).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(1), "{err}");
    let summary = support::read_json(&out.join("summary.json"));
    assert_eq!(summary["analyses"][0]["status"], "bearing_contact");
}

/// Oil whip in the Jeffcott study's run-up (studies/jeffcott_journal_bearings.toml,
/// `run_up_waterfall`: Newmark at 50 µs, 700 → 2000 rad/s in 6.5 s, the disk's x). The
/// subsynchronous peak of each slice (Hann window, bins 24 rad/s wide, refined by a parabola
/// through the log amplitudes) is first the oil whirl at half the speed (ratio 0.5 ± 0.02 at
/// 1250–1300 rad/s), then past twice the first critical speed it stays at that critical while
/// the speed goes on (Muszynska, *Rotordynamics*, 2005, §4.3; Childs, *Turbomachinery
/// Rotordynamics*, 1993, §4.6): over 1600–2000 rad/s it moves by less than 0.3 % (measured
/// 0.2 %) while the ratio falls below 0.42, and it lies within 1.5 % (measured 0.6 %) of
/// Rayleigh's estimate of the first critical of the shaft on rigid supports,
/// √(48EI/L³ / (m_disk + 17/35 m_shaft)) = 674.9 rad/s (Euler–Bernoulli, static deflection
/// shape: an upper bound, a little above the FE rotor's 670.8 rad/s at low speed, where the
/// films are stiff; the films in whip are stiff too, the journals near their walls).
#[test]
fn oil_whirl_turns_into_whip_at_the_first_critical_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/jeffcott_journal_bearings.toml"
    );
    let w = support::run_only(study, "run_up_waterfall", tmp.path());
    let floats = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let f = floats(&w["frequency"]);
    let df = f[1] - f[0];
    let peaks: Vec<(f64, f64)> = floats(&w["speed"])
        .into_iter()
        .zip(w["amplitude"].as_array().unwrap())
        .map(|(s, a)| {
            let a = floats(a);
            let k = (1..f.len() - 1)
                .filter(|&i| f[i] > 100.0 && f[i] < 0.8 * s)
                .max_by(|&i, &j| a[i].total_cmp(&a[j]))
                .unwrap();
            let (y0, y1, y2) = (a[k - 1].ln(), a[k].ln(), a[k + 1].ln());
            (s, f[k] + 0.5 * df * (y0 - y2) / (y0 - 2.0 * y1 + y2))
        })
        .collect();
    for &(s, p) in peaks.iter().filter(|(s, _)| (1250.0..1300.0).contains(s)) {
        assert!((p / s - 0.5).abs() < 0.02, "whirl at {s} rad/s: {p} rad/s");
    }
    let whip: Vec<(f64, f64)> = peaks.into_iter().filter(|(s, _)| *s >= 1600.0).collect();
    assert!(whip.len() >= 6, "{whip:?}");
    let (lo, hi) = whip.iter().fold((f64::MAX, f64::MIN), |(a, b), (_, p)| {
        (a.min(*p), b.max(*p))
    });
    assert!(hi / lo - 1.0 < 3e-3, "whip frequency drifts: {whip:?}");
    assert!(whip.iter().all(|(s, p)| p / s < 0.42), "{whip:?}");
    // Rayleigh: E = 210 GPa, d = 40 mm, L = 0.6 m, steel 7850 kg/m³, disk 10 kg.
    let ei = 2.1e11 * std::f64::consts::PI * 0.04f64.powi(4) / 64.0;
    let shaft = 7850.0 * std::f64::consts::PI * 0.02f64.powi(2) * 0.6;
    let rayleigh = (48.0 * ei / 0.6f64.powi(3) / (10.0 + 17.0 / 35.0 * shaft)).sqrt();
    assert!((rayleigh - 674.9).abs() < 0.1, "{rayleigh}");
    for (s, p) in &whip {
        assert!(
            (p / rayleigh - 1.0).abs() < 0.015,
            "whip at {s} rad/s: {p} vs {rayleigh}"
        );
    }
}

/// The Jeffcott FE rotor of studies/jeffcott_journal_bearings.toml under its weight alone
/// (the unbalance dropped): its free oil-whirl cycles.
fn jeffcott_free() -> MechanicalModel {
    use whirl::system::SecondOrderSystem;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/jeffcott_journal_bearings.toml"
    );
    let m = whirl::study::load(std::path::Path::new(path))
        .unwrap()
        .model
        .matrix()
        .unwrap()
        .clone();
    let mut loads = m.loads().clone();
    loads.list.retain(|l| matches!(l, Load::Static(_)));
    let speed = m.spin(0.0).speed;
    m.with_loads(loads, speed)
}

/// A stiff FE rotor's whirl cycle by an independent method: shooting on the HHT-α map
/// (α = −0.05) with its exact discrete derivative (whirl::time::NewmarkShooting), from the HB
/// cycle (H = 12) of the Jeffcott rotor at the stable point nearest 1000 rad/s, started where
/// the journal's x peaks. The map's period error is (ωh)²/12 = 1.3e-5 at N = 512 steps and
/// falls as 1/N²; HB's truncation at H = 12 is far smaller. Asserted: the period within 2e-5
/// of 2π/ω (measured 1.27e-5), 4× closer at N = 1024 (measured 4.0: second order); the
/// journal's peak |x| within 1e-5 (measured 2.8e-6, then 7e-7); the Floquet multipliers: the
/// three largest moduli those of Hill's method to 1e-5 (measured 1e-6), the next pair to 2e-3
/// (measured 7e-4: a mode near 2600 rad/s, 5ω, resolved less well by both), all inside the
/// unit circle. (At H = 6 Hill misplaces that mode at |μ| = 0.98: its period is too short
/// for six harmonics.)
#[test]
fn stiff_rotor_whirl_cycles_by_newmark_shooting_match_harmonic_balance() {
    use whirl::continuation::newton::{self, NewtonOptions};
    use whirl::system::{ParamId, Residual, SecondOrderSystem, Stats};
    let model = jeffcott_free();
    let speeds: Vec<f64> = (0..31).map(|k| 800.0 + 10.0 * k as f64).collect();
    let mut branch = equilibria(&model, &speeds);
    let hopf = whirl::modal::oil_whirl::locate_hopf(&model, &mut branch).unwrap();
    let k = hopf.iter().position(|h| h.loses_stability).unwrap();
    let near = branch
        .points
        .iter()
        .rev()
        .find(|p| p.speed <= hopf[k].speed)
        .unwrap();
    let opts = whirl::harmonic::HarmonicOptions {
        harmonics: 12,
        samples: 128,
        subharmonic: 1,
        condense: Some(true),
    };
    let lc = whirl::harmonic::autonomous::limit_cycles(
        &model,
        &opts,
        &whirl::continuation::ContinuationOptions::default(),
        &hopf[k],
        near,
        (800.0, 1100.0),
        0,
        &mut whirl::system::Silent,
    )
    .unwrap();
    let p = lc
        .curve
        .points
        .iter()
        .filter(|p| p.stable == Some(true))
        .min_by(|a, b| {
            (a.parameter - 1000.0)
                .abs()
                .total_cmp(&(b.parameter - 1000.0).abs())
        })
        .unwrap()
        .clone();
    let n = model.ndof();
    let w = p.frequency.unwrap();
    let period = std::f64::consts::TAU / w;
    let c0: Vec<f64> = (0..p.coefficients.len() / n)
        .map(|b| p.coefficients[b * n])
        .collect();
    let theta = whirl::harmonic::measure::peak(&c0).0;
    let x0 = whirl::harmonic::measure::state_at(&p.coefficients, n, w, theta);
    let mut hill: Vec<f64> = p.multipliers.iter().map(|z| z[0].hypot(z[1])).collect();
    hill.sort_by(|a, b| b.total_cmp(a));
    let mut errors = Vec::new();
    for steps in [512, 1024] {
        let mut sh = whirl::time::NewmarkShooting::new(
            model.clone(),
            &ParamId("speed".into()),
            steps,
            0,
            period,
            4e-5,
        )
        .unwrap();
        let mut u = sh.unknowns(&x0, period);
        let rep = newton::solve(
            &mut sh,
            &mut u,
            p.parameter,
            &NewtonOptions {
                tolerance: 1e-10,
                max_iterations: 30,
                scale: 4e-5,
            },
            &mut Stats::default(),
        );
        assert!(rep.converged, "{rep:?} {:?}", sh.last_status);
        let e = sh.period(&u) / period - 1.0;
        errors.push(e);
        let amp = sh.peak_amplitudes(&u, p.parameter).unwrap()[0];
        assert!(
            (amp / p.amplitude - 1.0).abs() < 1e-5,
            "N {steps}: peak {amp} vs {}",
            p.amplitude
        );
        let mut mu: Vec<f64> = sh
            .floquet_multipliers(&u, p.parameter)
            .unwrap()
            .iter()
            .map(|z| z.norm())
            .collect();
        mu.sort_by(|a, b| b.total_cmp(a));
        assert!(mu[0] < 1.0, "{mu:?}");
        for (k, tol) in [
            (0, 1e-5),
            (1, 1e-5),
            (2, 1e-5),
            (3, 2e-3),
            (4, 2e-3),
            (5, 1e-5),
        ] {
            assert!(
                (mu[k] - hill[k]).abs() < tol,
                "N {steps}: |μ| {:?} vs Hill {:?}",
                &mu[..6],
                &hill[..6]
            );
        }
    }
    assert!(errors[0].abs() < 2e-5, "period error {errors:?}");
    let order = (errors[0] / errors[1]).log2();
    assert!(
        (order - 2.0).abs() < 0.2,
        "period error {errors:?}: order {order}"
    );
}

/// The Jeffcott study's oil-whirl cycles (studies/jeffcott_journal_bearings.toml,
/// `whirl_cycles`) by its two methods: autonomous HB (H = 6) and, from the same study file,
/// shooting on the HHT-α map (N = 128 steps a period, whose period error is
/// (ωh)²/12 = 2.0e-4). Both find the subcritical branch's one fold, at the same speed to
/// 3e-4 (measured 1.2e-4), unstable before it and stable after; on the stable part past
/// 960 rad/s the shooting amplitudes are HB's (interpolated between its points) to 2e-3
/// (measured 7e-4: HB's truncation and interpolation) and the whirl frequencies to 3e-4
/// (measured 2.1e-4, the map's period error).
#[test]
fn study_whirl_cycles_by_shooting_trace_the_harmonic_balance_branch() {
    let tmp = tempfile::tempdir().unwrap();
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/jeffcott_journal_bearings.toml"
    );
    let r = support::run_only(study, "whirl_cycles", tmp.path());
    // (speed, amplitude, frequency, stable) per point, and the fold speeds.
    type Cycles = (Vec<(f64, f64, f64, bool)>, Vec<f64>);
    let branch = |key: &str| -> Cycles {
        let c = &r[key];
        assert_eq!(c["status"]["kind"], "success", "{key}");
        let points = c["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                (
                    p["parameter"].as_f64().unwrap(),
                    p["amplitude"].as_f64().unwrap(),
                    p["frequency"].as_f64().unwrap(),
                    p["stable"].as_bool().unwrap(),
                )
            })
            .collect();
        let folds = c["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["kind"] == "fold")
            .map(|e| e["parameter"].as_f64().unwrap())
            .collect();
        (points, folds)
    };
    let (hb, hb_folds) = branch("curve");
    let (sh, sh_folds) = branch("shooting");
    assert_eq!(
        (hb_folds.len(), sh_folds.len()),
        (1, 1),
        "{hb_folds:?} {sh_folds:?}"
    );
    assert!(
        (sh_folds[0] / hb_folds[0] - 1.0).abs() < 3e-4,
        "folds {sh_folds:?} vs {hb_folds:?}"
    );
    for b in [&hb, &sh] {
        let k = b.iter().position(|p| p.3).unwrap();
        assert!(b[..k].iter().all(|p| !p.3) && b[k..].iter().all(|p| p.3));
        assert!((b[k].0 / hb_folds[0] - 1.0).abs() < 1e-2);
    }
    let stable: Vec<_> = hb.iter().filter(|p| p.3).collect();
    let mut compared = 0;
    for &(s, a, f, _) in sh.iter().filter(|p| p.3 && p.0 >= 960.0) {
        let Some(k) = stable.windows(2).position(|w| w[0].0 <= s && s < w[1].0) else {
            continue;
        };
        let (p, q) = (stable[k], stable[k + 1]);
        let t = (s - p.0) / (q.0 - p.0);
        let (ah, fh) = (p.1 + t * (q.1 - p.1), p.2 + t * (q.2 - p.2));
        assert!(
            (a / ah - 1.0).abs() < 2e-3,
            "{s} rad/s: amplitude {a} vs HB {ah}"
        );
        assert!(
            (f / fh - 1.0).abs() < 3e-4,
            "{s} rad/s: frequency {f} vs HB {fh}"
        );
        compared += 1;
    }
    assert!(compared >= 20, "{compared} points compared");
}

/// The Jeffcott study's brute-force diagram in speed (studies/jeffcott_journal_bearings.toml,
/// `whirl_diagram`: Newmark at 25 µs, 1 s at each of 18 speeds, swept up and down from the
/// last state; the journal's x where ẋ crosses zero downwards) against its HB cycles
/// (`whirl_cycles`, drawn over it), independent methods. Swept up, the rotor stays at its
/// equilibrium until the Hopf speed (962.46 rad/s, bracketed by the last speed at rest and the
/// first on the cycle) and jumps; swept down, it stays on the cycles down to the HB fold
/// (928.70 rad/s, bracketed the same way): the hysteresis of a subcritical Hopf point. On the
/// cycles (940–1070 rad/s, the speed of the jump up excluded: still growing) its peaks are
/// HB's to 3e-3 (measured 1.6e-3: 80 periods at each speed leave 9 % of the start's
/// deviation at the cycles' multiplier 0.97, and H = 6).
#[test]
fn brute_force_diagram_in_speed_shows_the_subcritical_hysteresis_of_the_cycles() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/jeffcott_journal_bearings.toml"
    ))
    .unwrap();
    let model = &text[..text.find("[[analysis]]").unwrap()];
    let a = text.find("[[analysis]]\nname = \"whirl_cycles\"").unwrap();
    let b = text.find("[[analysis]]\nname = \"whirl_torus\"").unwrap();
    // The HB cycles alone (the shooting is tested above).
    let analyses = text[a..b].replace("shooting_steps = 128", "");
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("diagram.toml");
    std::fs::write(&file, format!("{model}{analyses}")).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(0), "{err}");
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("whirl_diagram.json")).unwrap())
            .unwrap();
    let dim = d["dim"].as_u64().unwrap() as usize;
    let ov = &d["overlay"];
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let fold = ov["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e[0] == "fold")
        .map(|e| f(&e[1]))
        .unwrap();
    assert!((fold - 928.70).abs() < 0.01, "{fold}");
    let stable: Vec<(f64, f64)> = (0..ov["parameter"].as_array().unwrap().len())
        .filter(|&k| ov["stable"][k] == true)
        .map(|k| (f(&ov["parameter"][k]), f(&ov["value"][k])))
        .collect();
    // Per direction: (speed, peaks) in sweep order.
    let mut up = Vec::new();
    let mut down = Vec::new();
    for v in d["values"].as_array().unwrap() {
        assert_eq!(v["status"]["kind"], "success", "{}", v["parameter"]);
        let pts: Vec<f64> = v["points"]
            .as_array()
            .unwrap()
            .iter()
            .step_by(dim)
            .map(f)
            .collect();
        let entry = (f(&v["parameter"]), pts);
        if v["direction"] == "up" {
            up.push(entry)
        } else {
            down.push(entry)
        }
    }
    up.sort_by(|a, b| a.0.total_cmp(&b.0));
    down.sort_by(|a, b| b.0.total_cmp(&a.0));
    let at_rest = |p: &[f64]| p.iter().all(|&x| x < 1e-5);
    let on_cycle = |p: &[f64]| p.iter().all(|&x| x > 2e-5);
    // The jump up brackets the Hopf speed, the jump down the fold.
    let k = up.iter().position(|(_, p)| !at_rest(p)).unwrap();
    assert!(up[..k].iter().all(|(_, p)| at_rest(p)));
    assert!(up[k + 1..].iter().all(|(_, p)| on_cycle(p)));
    assert!(
        up[k - 1].0 < 962.46 && 962.46 < up[k].0,
        "jump up at {}",
        up[k].0
    );
    let j = down.iter().position(|(_, p)| at_rest(p)).unwrap();
    assert!(down[..j].iter().all(|(_, p)| on_cycle(p)));
    assert!(down[j..].iter().all(|(_, p)| at_rest(p)));
    assert!(
        down[j].0 < fold && fold < down[j - 1].0,
        "jump down at {}",
        down[j].0
    );
    let mut compared = 0;
    for (s, p) in up[k + 1..].iter().chain(&down[..j]) {
        if *s < 940.0 {
            continue;
        }
        let Some(w) = stable.windows(2).find(|w| w[0].0 <= *s && *s < w[1].0) else {
            continue;
        };
        let hb = w[0].1 + (s - w[0].0) / (w[1].0 - w[0].0) * (w[1].1 - w[0].1);
        let peak = p.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            (peak / hb - 1.0).abs() < 3e-3,
            "{s} rad/s: {peak} vs HB {hb}"
        );
        compared += 1;
    }
    assert!(compared >= 20, "{compared}");
}
