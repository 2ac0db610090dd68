//! What every bad-input CLI test checks, in one place.

use std::process::Command;

/// Runs `whirl run` and `whirl check` on each bad study `(text, position, phrase)`: both exit
/// 2, the message starts with `file:position:` (`position` is `line` or `line:col`) and
/// contains `phrase`, and no output folder is created. (Not every test crate that includes
/// this module checks bad studies.)
#[allow(dead_code)]
pub fn assert_rejected<P: std::fmt::Display>(cases: &[(String, P, &str)]) {
    let whirl = || Command::new(env!("CARGO_BIN_EXE_whirl"));
    for (i, (text, position, expect)) in cases.iter().enumerate() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join(format!("bad{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out_dir = tmp.path().join("out");
        let out = whirl()
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {i}: {err}");
        let prefix = format!("{}:{position}:", file.display());
        assert!(
            err.starts_with(&prefix),
            "case {i}: expected `{prefix}`, got {err}"
        );
        assert!(
            err.contains(expect),
            "case {i}: expected `{expect}` in {err}"
        );
        assert!(!out_dir.exists(), "case {i}: output written for bad input");
        let check = whirl().arg("check").arg(&file).output().unwrap();
        assert_eq!(check.status.code(), Some(2), "case {i}: `whirl check`");
    }
}

/// `whirl run FILE --out DIR`: its exit code and standard error.
#[allow(dead_code)]
pub fn run(file: &std::path::Path, out_dir: &std::path::Path) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .arg("run")
        .arg(file)
        .arg("--out")
        .arg(out_dir)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `whirl plot JSON` re-renders a saved result (exit 0).
#[allow(dead_code)]
pub fn assert_replots(json: &std::path::Path) {
    let plot = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .arg("plot")
        .arg(json)
        .output()
        .unwrap();
    assert_ok(&plot);
}

/// `whirl check` accepts the study text `good` (exit 0). (Not every test crate that includes
/// this module checks a good study.)
#[allow(dead_code)]
pub fn assert_accepted(good: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("good.toml");
    std::fs::write(&file, good).unwrap();
    assert_checks(&file);
}

/// `whirl check FILE` accepts the study file (exit 0).
#[allow(dead_code)]
pub fn assert_checks(file: &std::path::Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .arg("check")
        .arg(file)
        .output()
        .unwrap();
    assert_ok(&out);
}

/// A steel one-section rotor study with `section` as its `shaft` (a TOML inline table), two
/// bearings at nodes 0 and `last_node`, and one modal analysis: the template of bad-input and
/// key tests.
#[allow(dead_code)]
pub fn rotor_study(section: &str, last_node: usize) -> String {
    format!(
        "name = \"s\"\n[model]\nkind = \"rotor\"\n\
         material = {{ density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }}\n\
         shaft = [ {section} ]\n\
         bearings = [ {{ node = 0, kxx = 1e8, kyy = 1e8 }}, {{ node = {last_node}, kxx = 1e8, kyy = 1e8 }} ]\n\
         [[analysis]]\nname = \"m\"\nkind = \"modal\"\nspeed = 0.0\n"
    )
}

/// A JSON file, parsed.
#[allow(dead_code)]
pub fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `whirl run STUDY --only NAME --out DIR` (exit 0 asserted): the analysis's JSON result.
#[allow(dead_code)]
pub fn run_only(study: &str, name: &str, out_dir: &std::path::Path) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .args(["run", study, "--only", name, "--out"])
        .arg(out_dir)
        .output()
        .unwrap();
    assert_ok(&out);
    read_json(&out_dir.join(format!("{name}.json")))
}

/// The process exited 0 (its standard error shown if not).
fn assert_ok(out: &std::process::Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The parameter values of a result's (or a summary entry's) events of `kind`, in order.
#[allow(dead_code)]
pub fn event_parameters(result: &serde_json::Value, kind: &str) -> Vec<f64> {
    result["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == kind)
        .map(|e| e["parameter"].as_f64().unwrap())
        .collect()
}

/// The complete elliptic integral of the first kind K(m) = π / (2 AGM(1, √(1 − m)))
/// (Abramowitz & Stegun 17.6), to rounding.
#[allow(dead_code)]
pub fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..40 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}
