//! Issue 14 (hardening), inputs: values that were accepted but never finished or meant
//! nothing are refused at their key (exit 2, `file:line:col`, the expected form, nothing
//! written), and undamped forced responses start and end with a clear status.

mod support;

/// A Duffing study with one `frf` whose `omega` line is `omega`.
fn duffing_frf(omega: &str) -> String {
    format!(
        "name = \"d\"\n[model]\nkind = \"duffing\"\ndamping = 0.05\nstiffness = 1.0\n\
         cubic = 0.5\nforce = 0.2\n[[analysis]]\nname = \"frf\"\nkind = \"frf\"\n{omega}\n"
    )
}

/// Every fixed-length array of the schema is read in full: `omega = [0.5, 2.5, 100, -7]` ran
/// 0.5 → 2.5 with the rest silently dropped, `principal_second_moments` took 4 entries. One
/// case per kind of table the arrays live in (harmonic, time-domain, rotor model, rotor
/// analysis, element attachment); the error sits at the array (its column) and says how many
/// values were expected and found.
#[test]
fn fixed_length_arrays_take_exactly_their_length() {
    let rotor_asym = support::rotor_study(
        "{ length = 1.0, outer_diameter = 0.05, elements = 4, \
         principal_second_moments = [3e-7, 3.1e-7, 1.0, 2.0] }",
        4,
    );
    let cases = vec![
        (
            duffing_frf("omega = [0.5, 2.5, 100, -7]"),
            "11:9".to_string(),
            "expected an array of exactly two values `[a, b]`, found 4",
        ),
        (duffing_frf("omega = [0.5]"), "11:9".to_string(), "found 1"),
        (
            duffing_frf(
                "omega = [0.5, 2.5]\n[[analysis]]\nname = \"c\"\nkind = \"continuation\"\n\
                         parameter = \"force\"\nomega = 1.4\nrange = [0.01, 1.5, 3.0]",
            ),
            "17:9".to_string(),
            "found 3",
        ),
        (
            duffing_frf(
                "omega = [0.5, 2.5]\n[[analysis]]\nname = \"s\"\nkind = \"shooting\"\n\
                         omega = 1.0\nparameter = \"omega\"\nrange = [1.0, 1.2, 1.4]",
            ),
            "17:9".to_string(),
            "found 3",
        ),
        (rotor_asym, "5:91".to_string(), "found 4"),
        (
            support::rotor_study("{ length = 1.0, outer_diameter = 0.05, elements = 4 }", 4)
                .replace(
                    "kind = \"modal\"\nspeed = 0.0\n",
                    "kind = \"campbell\"\nspeed = [0.0, 100.0, 200.0]\n",
                ),
            "10:9".to_string(),
            "found 3",
        ),
        (
            "name = \"m\"\n[model]\nkind = \"mechanical\"\nmass = [[1.0, 0.0], [0.0, 1.0]]\n\
             stiffness = [[2.0, -1.0], [-1.0, 2.0]]\nforcing.amplitude = [1.0, 0.0]\n\
             nonlinear = [ { kind = \"cubic_spring\", dofs = [0, 1, 1], coefficient = 1.0 } ]\n\
             [[analysis]]\nname = \"f\"\nkind = \"frf\"\nomega = [0.5, 2.5]\n"
                .to_string(),
            "7:47".to_string(),
            "found 3",
        ),
    ];
    support::assert_rejected(&cases);
}

/// A copy of ROSS's compressor file with line `line` (1-based) replaced by `with`, in a temp
/// folder next to a study that imports it; returns the folder, the study and the ROSS file.
fn ross_case(
    line: usize,
    with: &str,
) -> (tempfile::TempDir, std::path::PathBuf, std::path::PathBuf) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ross/compressor_example.toml"
    ))
    .unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[line - 1] = with;
    let tmp = tempfile::tempdir().unwrap();
    let ross = tmp.path().join("rotor.toml");
    std::fs::write(&ross, lines.join("\n")).unwrap();
    let study = tmp.path().join("study.toml");
    std::fs::write(
        &study,
        "name = \"r\"\n[model]\nkind = \"ross\"\nfile = \"rotor.toml\"\n\
         [[analysis]]\nname = \"m\"\nkind = \"modal\"\nspeed = 100.0\n",
    )
    .unwrap();
    (tmp, study, ross)
}

/// NaN in a ROSS file (a shaft length, a disk mass, one entry of a bearing's `kxx` table)
/// passed `whirl check` and reached the solvers; a one-value `kxx` table against the eight
/// speeds of `frequency` was stretched into a constant. Each is refused at its place in the
/// ROSS file (file:line:col of the value), by `check` and `run`, with nothing written. A plain
/// number for a coefficient stays a constant (ROSS's own meaning), and the unchanged file is
/// accepted.
#[test]
fn ross_files_with_nan_or_short_tables_are_refused_in_the_ross_file() {
    let nan_kxx = "kxx = [ 114058356.52767764, nan, 151278062.82261127, 167517574.25501704, \
                   182482162.32682845, 196142055.47605363, 208733674.93027526, 220397122.1576906,]";
    let cases = [
        (11, "L = nan", "11:5", "expected a finite number, found NaN"),
        (
            1559,
            "m = nan",
            "1559:5",
            "expected a finite number, found NaN",
        ),
        (
            1628,
            nan_kxx,
            "1628:29",
            "`kxx`[1]: expected a finite number, found NaN",
        ),
        (
            1628,
            "kxx = [ 114058356.52767764,]",
            "1628:7",
            "1 values, but `frequency` has 8",
        ),
    ];
    for (line, with, position, phrase) in cases {
        let (tmp, study, ross) = ross_case(line, with);
        for cmd in ["check", "run"] {
            let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_whirl"));
            c.arg(cmd).arg(&study);
            if cmd == "run" {
                c.arg("--out").arg(tmp.path().join("out"));
            }
            let out = c.output().unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} `{with}`: {err}");
            let prefix = format!("{}:{position}:", ross.display());
            assert!(
                err.starts_with(&prefix),
                "{cmd}: expected `{prefix}`, got {err}"
            );
            assert!(err.contains(phrase), "{cmd}: expected `{phrase}` in {err}");
            assert!(!tmp.path().join("out").exists());
        }
    }
    let (_tmp, study, _) = ross_case(1628, "kxx = 114058356.52767764");
    support::assert_checks(&study);
}

/// Runs `study` (text) and returns the exit code and the JSON result of analysis `name`.
fn run_study(study: &str, name: &str) -> (Option<i32>, serde_json::Value) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("s.toml");
    std::fs::write(&file, study).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    let text = std::fs::read_to_string(out.join(format!("{name}.json")))
        .unwrap_or_else(|e| panic!("{name}.json: {e}; {err}"));
    (code, serde_json::from_str(&text).unwrap())
}

/// An undamped Duffing m x'' + k x + γ x³ = F cos ωt (m = 1, k = 1, F = 0.2) with the
/// analyses `analyses` (TOML text).
fn undamped(cubic: f64, analyses: &str) -> String {
    format!(
        "name = \"u\"\n[model]\nkind = \"duffing\"\ndamping = 0.0\nstiffness = 1.0\n\
         cubic = {cubic}\nforce = 0.2\n{analyses}"
    )
}

/// (parameter, c₁) of every point of an H = 1 response curve (coefficients [c₀, c₁, s₁]).
fn first_harmonic(curve: &serde_json::Value) -> Vec<(f64, f64, f64)> {
    curve["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let c = p["coefficients"].as_array().unwrap();
            (
                p["parameter"].as_f64().unwrap(),
                c[1].as_f64().unwrap(),
                c[2].as_f64().unwrap(),
            )
        })
        .collect()
}

/// The undamped linear oscillator x'' + x = 0.2 cos ωt, H = 1: its HB response is exactly
/// c₁ = F/(k − mω²), s₁ = 0. From below the resonance the branch climbs the asymptote at ω = 1
/// and ends `unbounded` (exit 1) just below ω = 1 with every point kept — before the fix it
/// spent its 5000 steps creeping up the asymptote (`max_steps` at a ≈ 100). From above (ω from
/// 1.2 to 2.5) it is the out-of-phase branch c₁ < 0 and succeeds.
///
/// Tolerances: the chord corrector stops when its step is below `tolerance` × the response
/// scale (0.42 here), leaving an error of that order, so the closed-form comparisons ask for
/// `tolerance = 1e-12` and hold to 1e-10 relative (with the default 1e-10 the error reaches
/// 1.3e-10 of c₁ ≈ 7.5); below the resonance that run stops at ω = 0.9999, as a tolerance
/// fixed in units of the scale cannot be met once c₁ is 10⁴ scales (rounding of the
/// residual). The run to the asymptote uses the defaults and is held to 1e-9 where
/// |1 − ω²| > 0.05: nearer the pole a point within tolerance in the scaled arclength metric
/// (p to 2e-10) is far off in c₁ at fixed ω (dc₁/dω = 2ωF/(1 − ω²)² ≈ 2000 at c₁ = 14).
#[test]
fn undamped_linear_response_matches_the_closed_form_and_ends_at_the_asymptote() {
    let frf = |from: f64, to: f64, tolerance: f64| {
        format!(
            "[[analysis]]\nname = \"frf\"\nkind = \"frf\"\nharmonics = 1\n\
             omega = [{from}, {to}]\ncontinuation = {{ tolerance = {tolerance:e} }}\n"
        )
    };
    let check = |curve: &serde_json::Value, rel: f64, gap: f64| {
        for &(w, c1, s1) in &first_harmonic(curve) {
            let exact = 0.2 / (1.0 - w * w);
            if (1.0 - w * w).abs() < gap {
                continue;
            }
            assert!(
                ((c1 - exact) / exact).abs() < rel,
                "ω = {w}: {c1} vs {exact}"
            );
            assert!(s1.abs() <= rel * exact.abs(), "ω = {w}: s₁ = {s1}");
        }
    };
    let (code, below) = run_study(&undamped(0.0, &frf(0.5, 2.5, 1e-10)), "frf");
    assert_eq!(code, Some(1));
    assert_eq!(below["status"]["kind"], "unbounded", "{}", below["status"]);
    let at = below["status"]["at"].as_f64().unwrap();
    assert!(at < 1.0 && 1.0 - at < 1e-5, "ended at ω = {at}");
    let pts = first_harmonic(&below);
    assert!(pts.len() > 10 && pts.len() < 1000, "{} points", pts.len());
    assert!(pts.last().unwrap().1 > 1e5);
    check(&below, 1e-9, 0.05);
    let (code, tight) = run_study(&undamped(0.0, &frf(0.5, 0.9999, 1e-12)), "frf");
    assert_eq!(code, Some(0), "{}", tight["status"]);
    check(&tight, 1e-10, 0.0);
    let (code, above) = run_study(&undamped(0.0, &frf(1.2, 2.5, 1e-12)), "frf");
    assert_eq!(code, Some(0), "{}", above["status"]);
    assert!(first_harmonic(&above).iter().all(|p| p.1 < 0.0));
    check(&above, 1e-10, 0.0);
}

/// The undamped Duffing with H = 1 satisfies (k − mω²) a + ¾ γ a³ = F exactly (the H = 1
/// balance of x'' + x + 0.5 x³ = 0.2 cos ωt). The FRF from ω = 0.5 follows the in-phase
/// branch past ω = 1, bent over along the backbone, to ω = 2.5; the force continuation at
/// ω = 1.4 follows the out-of-phase branch a < 0 up to its fold at F = (2/3) κ s (κ = mω² − k,
/// s = √(4κ/9γ), where dF/da = 0) and back down the middle branch. Both were `start_failed`
/// with H = 7 (ω = 0.5 puts the second harmonic on ω_n: a zero block in the linear guess).
/// Tolerances: the balance to 1e-10 of F (corrector tolerance 1e-10 of the response scale,
/// scale ~ 1); the fold's F to 1e-8 (located to 1e-9 in scaled arclength, F quadratic in the
/// arclength there, so far better in practice).
#[test]
fn undamped_duffing_matches_its_first_harmonic_closed_form_past_the_fold() {
    let gamma = 0.5;
    let analyses =
        "[[analysis]]\nname = \"frf\"\nkind = \"frf\"\nharmonics = 1\nomega = [0.5, 2.5]\n\
                    [[analysis]]\nname = \"force\"\nkind = \"continuation\"\nharmonics = 1\n\
                    parameter = \"force\"\nomega = 1.4\nrange = [0.01, 1.5]\n";
    let (code, frf) = run_study(&undamped(gamma, analyses), "frf");
    assert_eq!(code, Some(0), "{}", frf["status"]);
    let pts = first_harmonic(&frf);
    assert!(pts.iter().any(|p| p.0 > 2.4) && pts.iter().all(|p| p.1 > 0.0));
    for &(w, a, _) in &pts {
        let balance = (1.0 - w * w) * a + 0.75 * gamma * a.powi(3) - 0.2;
        assert!(
            balance.abs() < 1e-10 * 0.2,
            "ω = {w}: a = {a}, balance {balance}"
        );
    }
    let (_, force) = run_study(&undamped(gamma, analyses), "force");
    assert_eq!(force["status"]["kind"], "success", "{}", force["status"]);
    let w: f64 = 1.4;
    for &(f, a, _) in &first_harmonic(&force) {
        let balance = (1.0 - w * w) * a + 0.75 * gamma * a.powi(3) - f;
        assert!(
            balance.abs() < 1e-10 * f.abs().max(0.2),
            "F = {f}: a = {a}, balance {balance}"
        );
    }
    let kappa = w * w - 1.0;
    let s = (4.0 * kappa / (9.0 * gamma)).sqrt();
    let fold = 2.0 / 3.0 * kappa * s;
    let events = force["events"].as_array().unwrap();
    let folds: Vec<f64> = events
        .iter()
        .filter(|e| e["kind"] == "fold")
        .map(|e| e["parameter"].as_f64().unwrap())
        .collect();
    assert_eq!(folds.len(), 1, "{events:?}");
    assert!(
        (folds[0] - fold).abs() < 1e-8,
        "fold at F = {} vs {fold}",
        folds[0]
    );
    let past = first_harmonic(&force);
    assert!(
        past.last().unwrap().1 < -s,
        "the middle branch beyond the fold: {:?}",
        past.last()
    );
}

/// Conservative forced responses start, with the default H = 7 from ω = 0.5 = ω_n/2: the
/// undamped linear oscillator (ending `unbounded` at ω = 1), the undamped Duffing of
/// studies/duffing_frf.toml with damping = 0 (success), and an oscillator whose only damping
/// is a quadratic damper (success). All three ended `start_failed` at the first ω.
#[test]
fn undamped_responses_start_with_several_harmonics() {
    let frf = "[[analysis]]\nname = \"frf\"\nkind = \"frf\"\nomega = [0.5, 2.5]\n";
    let (_, lin) = run_study(&undamped(0.0, frf), "frf");
    assert_eq!(lin["status"]["kind"], "unbounded", "{}", lin["status"]);
    let (code, duff) = run_study(&undamped(0.5, frf), "frf");
    assert_eq!(code, Some(0), "{}", duff["status"]);
    let quadratic = format!(
        "name = \"q\"\n[model]\nkind = \"mechanical\"\nmass = [[1.0]]\nstiffness = [[1.0]]\n\
         forcing.amplitude = [0.2]\n\
         nonlinear = [ {{ kind = \"quadratic_damper\", dof = 0, coefficient = 0.05 }} ]\n{frf}"
    );
    let (code, q) = run_study(&quadratic, "frf");
    assert_eq!(code, Some(0), "{}", q["status"]);
    let first = first_harmonic(&q)[0];
    assert_eq!(first.0, 0.5);
}

/// Values that made the work unbounded (runs that never finished, or were killed at 24 GB)
/// are refused at their key with the limit and, for costs, the estimate. Each case ran for
/// more than 20 s before (a time-out, or a kill for memory); the limits are far beyond real
/// machines (README: key tables): bearing |k| ≤ 1e15 N/m, |c| ≤ 1e10 N·s/m, speeds ≤ 1e6
/// rad/s, a Duffing mass ≥ 1e-20 kg, ≤ 1e7 cycles of the fastest motion per time-domain
/// analysis, ≤ 16 GiB of estimated harmonic-balance memory. A mass of 1e-12 kg with
/// c = 0.05 is refused by the cost (its damping rate c/m = 5e10 1/s sets the explicit step),
/// not by the mass floor.
#[test]
fn unbounded_work_is_refused_at_its_key() {
    let rotor = |bearing: &str, analysis: &str| {
        format!(
            "name = \"r\"\n[model]\nkind = \"rotor\"\n\
             material = {{ density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }}\n\
             shaft = [ {{ length = 1.5, outer_diameter = 0.05, elements = 12 }} ]\n\
             bearings = [ {bearing}, {{ node = 12, kxx = 1e6, kyy = 1e6 }} ]\n\
             [[analysis]]\nname = \"a\"\n{analysis}\n"
        )
    };
    let modal = "kind = \"modal\"\nspeed = 100.0";
    let duffing = |mass: &str, analysis: &str| {
        format!(
            "name = \"d\"\n[model]\nkind = \"duffing\"\n{mass}damping = 0.05\nstiffness = 1.0\n\
             cubic = 0.5\nforce = 0.2\n[[analysis]]\nname = \"a\"\n{analysis}\n"
        )
    };
    let series = |horizon: &str| {
        duffing(
            "",
            &format!("kind = \"time_series\"\nomega = 1.0\n{horizon}"),
        )
    };
    let cases = vec![
        (
            rotor("{ node = 0, kxx = 1e308, kyy = 1e6 }", modal),
            "6:32".to_string(),
            "expected |kxx| ≤ 1e15 N/m",
        ),
        (
            rotor("{ node = 0, kxx = 1e6, kyy = 1e6, cyy = 1e308 }", modal),
            "6:54".to_string(),
            "expected |cyy| ≤ 1e10 N·s/m",
        ),
        (
            rotor(
                "{ node = 0, speed = [0.0, 100.0], kxx = [1e6, 1e308], kyy = 1e6 }",
                modal,
            ),
            "6:60".to_string(),
            "expected |kxx| ≤ 1e15 N/m",
        ),
        (
            rotor(
                "{ node = 0, kxx = 1e6, kyy = 1e6 }",
                "kind = \"modal\"\nspeed = 1e308",
            ),
            "10:9".to_string(),
            "expected a speed ≥ 0 and ≤ 1e6",
        ),
        (
            rotor(
                "{ node = 0, kxx = 1e6, kyy = 1e6 }",
                "kind = \"campbell\"\nspeed = [0.0, 1e308]",
            ),
            "10:15".to_string(),
            "expected a speed ≤ 1e6 rad/s",
        ),
        (
            duffing("mass = 1e-308\n", "kind = \"frf\"\nomega = [0.5, 2.5]"),
            "4:8".to_string(),
            "expected a mass ≥ 1e-20 kg",
        ),
        (
            series("periods = 1e308"),
            "12:11".to_string(),
            "expected at most 1e7 cycles",
        ),
        (
            series("duration = 1e308"),
            "12:12".to_string(),
            "expected at most 1e7 cycles",
        ),
        (
            series("transient_periods = 9223372036854775807"),
            "12:21".to_string(),
            "~9.2e18 cycles",
        ),
        (
            duffing("mass = 1e-12\n", "kind = \"time_series\"\nomega = 1.0"),
            "9:1".to_string(),
            "ω ≈ 5.000e10 rad/s",
        ),
        (
            duffing(
                "",
                "kind = \"frf\"\nomega = [0.5, 2.5]\nharmonics = 1000\nsamples = 1048576",
            ),
            "13:11".to_string(),
            "needs ~62.8 GiB, mostly for the AFT tables",
        ),
    ];
    support::assert_rejected(&cases);
}

/// Issue 14 item 11: the cost of a high harmonic count is visible before the run — a note per
/// HB analysis whose estimated work per continuation point is notable (H = 300 on one DOF:
/// LUs of 601 unknowns and Hill by Arnoldi, ~0.6 GFLOP; H = 80 no longer is, since its Hill
/// problem of order 322 is Arnoldi's, not a dense QR), none for the bundled H = 7 study.
#[test]
fn high_harmonic_counts_get_a_cost_note() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("h.toml");
    std::fs::write(
        &file,
        "name = \"h\"\n[model]\nkind = \"duffing\"\ndamping = 0.05\nstiffness = 1.0\ncubic = 0.5\nforce = 0.2\n\
         [[analysis]]\nname = \"low\"\nkind = \"frf\"\nharmonics = 7\nomega = [0.5, 2.5]\n\
         [[analysis]]\nname = \"high\"\nkind = \"frf\"\nharmonics = 300\nomega = [0.5, 2.5]\n",
    )
    .unwrap();
    let study = whirl::study::load(&file).unwrap();
    let notes = whirl::study::cost_notes(&study, None);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].starts_with("note: high: 300 harmonics on 1 DOFs"),
        "{}",
        notes[0]
    );
    assert!(notes[0].contains("GFLOP"));
    assert!(whirl::study::cost_notes(&study, Some("low")).is_empty());
}
