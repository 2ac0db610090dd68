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
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_whirl"))
        .arg("check")
        .arg(&study)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
