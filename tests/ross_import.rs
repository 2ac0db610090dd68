//! Reading ROSS rotor files (src/fe/ross.rs): the two files ROSS ships parse to the element
//! counts and masses ROSS itself reports, and broken files fail at the offending line:column.

use whirl::fe::ross::{parse, RossBearingKind, RossError};

fn data(name: &str) -> String {
    let path = format!("{}/tests/data/ross/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Reference: ROSS 2.3.0 from PyPI (and 3.0.0, identical), computed once outside the project:
/// `ross.Rotor.load(...)` then `rotor.m_shaft`, `rotor.m_disks`, `rotor.m`:
/// compressor_example.toml and rotor.toml share the shaft and disks,
/// m_shaft = 190.0804318935778 kg, m_disks = 56.789932462458424 kg, m = 246.87036435603625 kg,
/// 91 shaft elements, 7 disks, 14 bearing/seal elements, 56 nodes. The shaft mass is recomputed
/// here from diameters, lengths and densities (ρ π L/12 (d_o² + d_o d_o' + d_o'² − …)): the only
/// difference from ROSS is summation order, so the tolerance is 1e-12 relative.
#[test]
fn both_ross_files_parse_to_rosss_counts_and_masses() {
    for name in ["compressor_example.toml", "rotor.toml"] {
        let rotor = parse(name, &data(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(rotor.version, "2.0.0");
        assert_eq!(rotor.shaft.len(), 91, "{name}");
        assert_eq!(rotor.n_nodes(), 56, "{name}");
        assert_eq!(rotor.disks.len(), 7, "{name}");
        let bearings = rotor
            .bearings
            .iter()
            .filter(|b| b.kind == RossBearingKind::Bearing);
        let seals = rotor
            .bearings
            .iter()
            .filter(|b| b.kind == RossBearingKind::Seal);
        assert_eq!((bearings.count(), seals.count()), (2, 12), "{name}");
        assert!(rotor.point_masses.is_empty());
        assert!(
            rel(rotor.shaft_mass(), 190.0804318935778) < 1e-12,
            "{}",
            rotor.shaft_mass()
        );
        assert!(
            rel(rotor.disk_mass(), 56.789932462458424) < 1e-12,
            "{}",
            rotor.disk_mass()
        );
        assert!(
            rel(rotor.total_mass(), 246.87036435603625) < 1e-12,
            "{}",
            rotor.total_mass()
        );
        // Every coefficient table is as long as its frequency table.
        for b in &rotor.bearings {
            assert!(b.frequency.len() >= 6, "{}", b.tag);
            for c in [
                &b.kxx, &b.kxy, &b.kyx, &b.kyy, &b.cxx, &b.cxy, &b.cyx, &b.cyy, &b.mxx,
            ] {
                assert_eq!(c.len(), b.frequency.len(), "{}", b.tag);
            }
        }
    }
}

/// Spot values read by eye from compressor_example.toml (lines 10–26, 1557–1564, 1620–1641,
/// 2140–2150): the first shaft element, its material subtable, a disk and Bearing 0's tables.
#[test]
fn compressor_values_come_through_unchanged() {
    let rotor = parse("c.toml", &data("compressor_example.toml")).unwrap();
    let e0 = &rotor.shaft[0];
    assert_eq!(e0.tag, "ShaftElement 0");
    assert_eq!(
        (e0.n, e0.l, e0.idl, e0.odl),
        (0, 0.035500000000000004, 0.1409954, 0.151003)
    );
    assert!(e0.shear_effects && e0.rotary_inertia && e0.gyroscopic);
    assert_eq!(e0.shear_method_calc, "cowper");
    assert_eq!(e0.material.name, "shaft_mat_3");
    assert_eq!(
        (e0.material.rho, e0.material.e, e0.material.g_s),
        (7833.412, 206842300000.0, 82736940000.0)
    );
    // Poisson from E/(2G) − 1 (the file stores none).
    assert!((e0.material.poisson - 0.25).abs() < 1e-6); // 206842.3/(2·82736.94) − 1 = 0.2499997
                                                        // Elements 8 and 9 share node 8 (a sleeve of soft material over the shaft).
    assert_eq!((rotor.shaft[8].n, rotor.shaft[9].n), (8, 8));
    assert_eq!(rotor.shaft[9].material.e, 6894.75);
    let d1 = rotor.disks.iter().find(|d| d.tag == "Disk 1").unwrap();
    assert_eq!(
        (d1.n, d1.m, d1.id, d1.ip),
        (
            20,
            6.909991782278354,
            0.02499983979288977,
            0.046999698810632776
        )
    );
    let b0 = rotor
        .bearings
        .iter()
        .find(|b| b.tag == "Bearing 0")
        .unwrap();
    assert_eq!(
        (b0.n, b0.n_link, b0.kind),
        (7, None, RossBearingKind::Bearing)
    );
    assert_eq!(b0.frequency.len(), 8);
    assert_eq!(b0.frequency[0], 418.87902047863906);
    assert_eq!(b0.kxx[0], 114058356.52767764);
    assert_eq!(b0.cyx[7], -112.24754505122908);
}

/// A small file whose line numbers the error tests rely on.
const MINI: &str = r#"ross_version = "2.0.0"

["ShaftElement_ShaftElement 0"]
L = 0.5
idl = 0.0
odl = 0.05
idr = 0.0
odr = 0.05
n = 0
shear_effects = true
rotary_inertia = true
gyroscopic = true

["ShaftElement_ShaftElement 0".material]
rho = 7810.0
E = 211e9
G_s = 81.2e9

["BearingElement_Bearing 0"]
n = 0
frequency = [0.0, 100.0, 200.0]
kxx = [1e6, 1.1e6, 1.2e6]
kxy = 0
kyx = 0
kyy = [1e6, 1.1e6, 1.2e6]
cxx = 0
cxy = 0
cyx = 0
cyy = 0
"#;

fn err(text: &str) -> RossError {
    parse("mini.toml", text).expect_err("should fail")
}

#[test]
fn the_mini_file_parses_and_broadcasts_constants() {
    let r = parse("mini.toml", MINI).unwrap();
    assert_eq!(r.shaft.len(), 1);
    assert_eq!(r.shaft[0].tag, "ShaftElement 0"); // from the table name
    let b = &r.bearings[0];
    assert_eq!(b.kxy, vec![0.0; 3]);
    assert_eq!(b.mxx, vec![0.0; 3]);
    assert_eq!(b.kyy, vec![1e6, 1.1e6, 1.2e6]);
    let expected = 7810.0 * std::f64::consts::PI / 4.0 * 0.05f64.powi(2) * 0.5;
    assert!(rel(r.shaft_mass(), expected) < 1e-14);
}

/// ROSS 3.0.0 (`Rotor.save`) writes rotor-level `[parameters]` and a bearing `interpolation`
/// key; the rest of the layout is that of 2.x (checked by saving compressor_example.toml with
/// ROSS 3.0.0).
#[test]
fn ross_3_parameters_and_interpolation_are_read() {
    let text = MINI
        .replace(
            "\"2.0.0\"",
            "\"3.0.0\"\n\n[parameters]\ndefault_damping_ratio = 0.0\nalpha = 0.5\nbeta = 1e-5",
        )
        .replace(
            "n = 0\nfrequency",
            "n = 0\ninterpolation = \"pchip\"\nfrequency",
        );
    let r = parse("mini3.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.version, "3.0.0");
    assert_eq!((r.parameters.alpha, r.parameters.beta), (0.5, 1e-5));
    assert_eq!(r.bearings[0].interpolation.as_deref(), Some("pchip"));
    assert_eq!(
        parse("mini.toml", MINI).unwrap().bearings[0].interpolation,
        None
    );
    let e = err(&text.replace("alpha = 0.5", "gamma = 0.5"));
    assert_eq!((e.line, e.col), (5, 1), "{e}");
    assert!(
        e.message.contains("[parameters]: unknown key `gamma`"),
        "{e}"
    );
}

#[test]
fn unknown_major_version_points_at_the_value() {
    let e = err(&MINI.replace("\"2.0.0\"", "\"1.5.0\""));
    assert_eq!((e.line, e.col), (1, 16), "{e}");
    assert!(
        e.message.contains("major version 1") && e.message.contains("2.x"),
        "{e}"
    );
    assert!(e.to_string().starts_with("mini.toml:1:16: "), "{e}");
}

#[test]
fn unsupported_element_type_is_named_with_its_table() {
    let text = format!("{MINI}\n[\"MagneticBearingElement_AMB 0\"]\nn = 0\n");
    let e = err(&text);
    assert_eq!(e.line, 31, "{e}");
    assert!(e.message.contains("`MagneticBearingElement`"), "{e}");
    assert!(
        e.message.contains("[\"MagneticBearingElement_AMB 0\"]"),
        "{e}"
    );
    assert!(e.message.contains("ShaftElement, DiskElement"), "{e}");
}

#[test]
fn missing_keys_point_at_their_table() {
    let e = err(&MINI.replace("L = 0.5\n", ""));
    assert_eq!(e.line, 3, "{e}");
    assert!(e.message.contains("missing key `L`"), "{e}");
    let e = err(&MINI.replace("E = 211e9\n", ""));
    assert_eq!(e.line, 14, "{e}");
    assert!(
        e.message
            .contains("[\"ShaftElement_ShaftElement 0\".material]"),
        "{e}"
    );
    assert!(e.message.contains("missing key `E`"), "{e}");
    let e = err(&MINI.replace("cyx = 0\n", ""));
    assert_eq!(e.line, 19, "{e}");
    assert!(e.message.contains("missing key `cyx`"), "{e}");
}

#[test]
fn non_increasing_frequency_table_points_at_the_value() {
    let e = err(&MINI.replace("[0.0, 100.0, 200.0]", "[0.0, 200.0, 100.0]"));
    assert_eq!((e.line, e.col), (21, 26), "{e}");
    assert!(e.message.contains("strictly increasing"), "{e}");
}

#[test]
fn unequal_table_lengths_point_at_the_key() {
    let e = err(&MINI.replace("kyy = [1e6, 1.1e6, 1.2e6]", "kyy = [1e6, 1.1e6]"));
    assert_eq!((e.line, e.col), (25, 7), "{e}");
    assert!(e.message.contains("2 values, but `frequency` has 3"), "{e}");
}

#[test]
fn unknown_keys_wrong_types_and_syntax_errors_are_positioned() {
    let e = err(&MINI.replace("n = 0\nshear", "n = 0\nspeed = 3\nshear"));
    assert_eq!((e.line, e.col), (10, 1), "{e}");
    assert!(e.message.contains("unknown key `speed`"), "{e}");
    let e = err(&MINI.replace("L = 0.5", "L = \"long\""));
    assert_eq!((e.line, e.col), (4, 5), "{e}");
    assert!(e.message.contains("expected a number"), "{e}");
    let e = err(&MINI.replace("odl = 0.05", "odl = 0.05 0.06"));
    assert_eq!(e.line, 6, "{e}");
    assert!(e.message.starts_with("TOML syntax"), "{e}");
}

/// With ROSS's 6 DOF per node (`load_with(…, DofSet::LateralAxialTorsional)`) a bearing's `kzz`
/// and `czz` tables become an axial bearing evaluated as the lateral tables (PCHIP: the table
/// values at the table speeds); the lateral import ignores them as before. A non-zero `mzz` and
/// point masses (whose axial `mz` ROSS does not write) are refused at their table or key with
/// the option on, accepted without it.
#[test]
fn axial_bearing_tables_come_through_with_axial_dofs() {
    use whirl::fe::ross::load_with;
    use whirl::fe::DofSet;
    let full = DofSet::LateralAxialTorsional;
    let text = MINI.replace("cyy = 0\n", "cyy = 0\nkzz = [1e7, 2e7, 4e7]\nczz = 5.0\n");
    let r = load_with("mini.toml", &text, full).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.axial_bearings().len(), 1);
    let a = &r.axial_bearings()[0];
    assert_eq!((a.node, a.to_node), (0, None));
    for (speed, k) in [(0.0, 1e7), (100.0, 2e7), (200.0, 4e7)] {
        assert_eq!(a.at(speed), (k, 5.0));
    }
    let lateral = load_with("mini.toml", &text, DofSet::Lateral).unwrap();
    assert!(lateral.axial_bearings().is_empty());
    assert_eq!(lateral.dofs_per_node(), 4);

    let mzz = MINI.replace("cyy = 0\n", "cyy = 0\nmzz = 0.5\n");
    let e = load_with("mini.toml", &mzz, full).expect_err("mzz refused");
    let line = mzz.lines().position(|l| l.starts_with("mzz")).unwrap() + 1;
    assert_eq!(e.line, line, "{e}");
    assert!(e.message.contains("mzz = 0.5"), "{e}");
    assert!(load_with("mini.toml", &mzz, DofSet::Lateral).is_ok());

    let pm = format!("{MINI}\n[\"PointMass_PM 0\"]\nn = 1\nmx = 2.0\nmy = 2.0\n");
    let e = load_with("mini.toml", &pm, full).expect_err("point mass refused");
    let line = pm
        .lines()
        .position(|l| l.contains("PointMass_PM 0"))
        .unwrap()
        + 1;
    assert_eq!(e.line, line, "{e}");
    assert!(e.message.contains("point mass"), "{e}");
    assert!(load_with("mini.toml", &pm, DofSet::Lateral).is_ok());
}
