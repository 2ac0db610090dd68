//! Hysteretic internal damping from a study file (`loss_factor` of a shaft section):
//! studies/hysteretic_shaft.toml run by the CLI against the exact spinning Timoshenko shaft with
//! E* = E(1 + iη_h sgn(ω − Ω)) and distributed external damping (src/modal/exact_timoshenko.rs,
//! Melanson & Zu 1998: roots of the transcendental frequency determinant, an independent method),
//! and the keys' bad input.

mod support;

use std::path::Path;
use whirl::linalg::C64;
use whirl::modal::exact_timoshenko::{BoundaryConditions as Bc, ExactShaft};

/// The study's shaft: steel, 1 m, 50 mm, η_h = 0.01, c_e = 16 × 3.064 N·s/m² (the study's
/// lumped point dampers c_e·h, h = 1/16 m, spread back over the length).
fn exact() -> ExactShaft {
    let mut e = ExactShaft::solid(211e9, 81.2e9, 7810.0, 0.05, 1.0);
    e.internal_hysteretic = 0.01;
    e.external_viscous = 16.0 * 3.064;
    e
}

fn json(dir: &Path, name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// References and tolerances:
/// - threshold: the exact shaft's (σ of forward mode 1 crosses zero, 640.2919 rad/s, just above
///   ω₁ = 639.31 rad/s: the forward critical speed). The FE threshold is the FE's forward critical
///   speed, within the 16-element mesh error (tests/hysteretic_fe.rs: 8.8e-6 with exact supports;
///   here with the 1e14 N/m bearings and the damped-frequency sign, observed 5.6e-6): 2e-5.
/// - modes at Ω = 1280 rad/s = 2ω₁ (supercritical): forward mode 1 unstable and backward mode 1
///   damped, as on the exact shaft; |Δλ|/|λ| < 2e-5 (the h² mesh error, observed 4e-6) and Re λ
///   within 2e-4 of itself (observed 5e-6 forward, 2.4e-5 backward: the external damping lumped
///   into 17 point dampers instead of distributed).
/// - the solver converged everywhere (status success) and the results re-plot.
#[test]
fn hysteretic_shaft_study_matches_exact_shaft() {
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/hysteretic_shaft.toml");
    let tmp = tempfile::tempdir().unwrap();
    let (code, err) = support::run(Path::new(study), tmp.path());
    assert_eq!(code, Some(0), "{err}");
    let ex = exact();
    let w1 = ExactShaft::solid(211e9, 81.2e9, 7810.0, 0.05, 1.0)
        .whirl_roots(Bc::PinnedPinned, 0.0, 1)
        .unwrap()
        .forward[0]
        .im;
    let want = ex
        .threshold_speed_below(Bc::PinnedPinned, 1, 3.0 * w1)
        .unwrap();
    let stability = json(tmp.path(), "stability");
    assert_eq!(stability["status"]["kind"], "success");
    let got = stability["threshold_speed"].as_f64().unwrap();
    let err_th = (got - want).abs() / want;
    let modal = json(tmp.path(), "supercritical_modes");
    assert_eq!(modal["status"]["kind"], "success");
    let speed = modal["speed"].as_f64().unwrap();
    let roots = ex.whirl_roots(Bc::PinnedPinned, speed, 1).unwrap();
    let (fw, bw) = (roots.forward[0], roots.backward[0].conj());
    let pick = |whirl: &str| {
        let p = modal["points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["whirl"] == whirl)
            .unwrap();
        C64::new(
            p["eigenvalue"][0].as_f64().unwrap(),
            p["eigenvalue"][1].as_f64().unwrap(),
        )
    };
    let (f, b) = (pick("forward"), pick("backward"));
    println!(
        "threshold {got:.6} vs exact {want:.6} rad/s ({err_th:.2e}); at {speed} rad/s forward \
         {f:.6} vs {fw:.6}, backward {b:.6} vs {bw:.6}"
    );
    assert!(err_th < 2e-5, "{got} vs {want}");
    assert!(fw.re > 0.0 && f.re > 0.0, "forward mode unstable: {f} {fw}");
    assert!(bw.re < 0.0 && b.re < 0.0, "backward mode damped: {b} {bw}");
    for (g, w) in [(f, fw), (b, bw)] {
        assert!((g - w).norm() < 2e-5 * w.norm(), "{g} vs {w}");
        assert!((g.re - w.re).abs() < 2e-4 * w.re.abs(), "{g} vs {w}");
    }
    for name in ["stability", "supercritical_modes", "campbell"] {
        support::assert_replots(&tmp.path().join(format!("{name}.json")));
    }
}

#[test]
fn bad_loss_factors_are_rejected_at_their_key() {
    let study = |section: &str| support::rotor_study(section, 1);
    support::assert_rejected(&[
        (
            study("{ length = 0.5, outer_diameter = 0.05, loss_factor = -0.01 }"),
            "5:64",
            "expected a loss factor 0 ≤ η_h < 1",
        ),
        (
            study("{ length = 0.5, outer_diameter = 0.05, loss_factor = 1.5 }"),
            "5:64",
            "found 1.5",
        ),
        (
            study(
                "{ length = 0.5, outer_diameter = 0.05, loss_factor = 0.01, \
                 principal_second_moments = [3e-7, 2e-7] }",
            ),
            "5:64",
            "no loss factor on an asymmetric section",
        ),
        (
            study("{ length = 0.5, outer_diameter = 0.05, loss_factor = 0.01 }").replace(
                "kind = \"rotor\"\n",
                "kind = \"rotor\"\ndofs = \"lateral_axial_torsional\"\n",
            ),
            "6:64",
            "hysteretic loss acts on bending only",
        ),
    ]);
    support::assert_accepted(&study(
        "{ length = 0.5, outer_diameter = 0.05, loss_factor = 0.01 }",
    ));
}
