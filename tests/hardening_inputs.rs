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
