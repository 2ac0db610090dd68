//! Craig–Bampton, Guyan and modal-truncation reductions of FE rotors (src/reduce/) against
//! the full FE model they reduce, which whirl solves by a different path (the sparse or dense
//! eigen-solvers of src/modal/ on the unreduced matrices).
//!
//! Facts used (Géradin & Rixen, *Mechanical Vibrations*, 3rd ed., §6.4; Craig & Kurdila,
//! *Fundamentals of Structural Dynamics*, 2006, §14.5): a reduction q = T p of an undamped
//! symmetric structure is a Rayleigh–Ritz subspace, so each reduced natural frequency bounds
//! the full one from above (Poincaré separation) and the bounds tighten as columns are added;
//! Craig–Bampton with every fixed-interface mode spans the whole space (exact); Guyan is exact
//! at zero frequency only.

mod support;

use whirl::fe::ross::load_with;
use whirl::fe::{Bearing, DofSet, Material, Rotor, ShaftElement};
use whirl::linalg::C64;
use whirl::modal::modal::dense_eigenpairs;
use whirl::reduce::{Method, ReducedRotor};
use whirl::system::SecondOrderSystem;

fn compressor() -> Rotor {
    let path = format!(
        "{}/tests/data/ross/compressor_example.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    load_with(&path, &text, DofSet::Lateral).unwrap_or_else(|e| panic!("{e}"))
}

/// The lowest `count` eigenvalues (Im λ > 0, by |λ|) of M q̈ + C q̇ + K q = 0.
fn lowest(m: &faer::Mat<f64>, c: &faer::Mat<f64>, k: &faer::Mat<f64>, count: usize) -> Vec<C64> {
    dense_eigenpairs(m, c, k, count)
        .unwrap()
        .into_iter()
        .map(|(l, _)| l)
        .collect()
}

/// The x, y DOFs of `nodes`.
fn node_dofs(rotor: &Rotor, nodes: &[usize]) -> Vec<usize> {
    use whirl::fe::Dof;
    nodes
        .iter()
        .flat_map(|&n| [rotor.dof(n, Dof::X), rotor.dof(n, Dof::Y)])
        .collect()
}

/// The x, y DOFs of the bearing nodes: the boundary a rotor engineer keeps.
fn bearing_dofs(rotor: &Rotor) -> Vec<usize> {
    let nodes: Vec<usize> = rotor.bearings().iter().map(|b| b.node).collect();
    node_dofs(rotor, &nodes)
}

/// The largest relative error of the damped frequencies Im λ of `reduced` against `full`.
fn worst(full: &[C64], reduced: &[C64]) -> f64 {
    full.iter()
        .zip(reduced)
        .map(|(a, b)| (b.im / a.im - 1.0).abs())
        .fold(0.0, f64::max)
}

/// ROSS's compressor (224 lateral DOF, bearing and seal tables in speed), reduced with the
/// bearings' stiffness at 0 rad/s in the basis. Its 8 lowest modes (up to 4925 rad/s) at
/// rest and at 900 rad/s (gyroscopics and the tables at that speed projected exactly)
/// converge to the full model's as fixed-interface modes are added (k = 8, 16, 32, 64): every
/// step lowers the worst relative error of Im λ, which at k = 64 is below 1e-3 (measured
/// 1.0e-4; the eighth mode needs fixed-interface modes far above it, the error falling
/// roughly as (ω/ω_k)⁴). With the twelve damping seals in the boundary too (28 DOF) the
/// error is lower at every k (measured 7.1e-3 … 4.1e-5 against 3.7e-2 … 1.0e-4). With every
/// fixed-interface mode the reduction is exact (1e-9).
#[test]
fn compressor_frequencies_converge_as_fixed_interface_modes_are_added() {
    let mut rotor = compressor();
    let bearings = node_dofs(&rotor, &[7, 48]);
    let seals = bearing_dofs(&rotor);
    assert_eq!(seals.len(), 28);
    let count = 8;
    for speed in [0.0, 900.0] {
        rotor.set_speed(speed);
        let full = lowest(rotor.mass(), rotor.damping(), rotor.stiffness(), count);
        let reduced = |method, boundary: &[usize], modes| {
            let mut red = ReducedRotor::new(&rotor, method, boundary, modes, 0.0).unwrap();
            red.set_speed(speed);
            assert_eq!(red.ndof(), boundary.len() + modes);
            lowest(red.mass(), red.damping(), red.stiffness(), count)
        };
        let mut table = Vec::new();
        for (name, boundary) in [("bearings", &bearings), ("seals", &seals)] {
            let mut errors = Vec::new();
            for modes in [8usize, 16, 32, 64] {
                let r = reduced(Method::CraigBampton, boundary, modes);
                assert_eq!(r.len(), count);
                let e = worst(&full, &r);
                if let Some(&last) = errors.last() {
                    assert!(
                        e < last,
                        "{name}, {modes} modes at {speed} rad/s: {e:e} ≥ {last:e}"
                    );
                }
                errors.push(e);
            }
            let shown: Vec<String> = errors.iter().map(|e| format!("{e:.1e}")).collect();
            eprintln!(
                "{speed:4.0} rad/s, boundary at the {name}: k = 8, 16, 32, 64: {}",
                shown.join(", ")
            );
            assert!(errors[3] < 1e-3, "{name} at {speed} rad/s: {errors:?}");
            table.push(errors);
        }
        for k in 0..4 {
            assert!(
                table[1][k] < table[0][k],
                "seals vs bearings at {speed} rad/s: {table:?}"
            );
        }
        // Every fixed-interface mode: exact.
        let all = reduced(Method::CraigBampton, &bearings, rotor.ndof() - 4);
        assert!(worst(&full, &all) < 1e-9, "{:e}", worst(&full, &all));
    }
}

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 211e9,
    shear_modulus: 81.2e9,
};

/// A uniform steel shaft (1 m, 40 mm, 24 Timoshenko elements) with a 10 kg disk at
/// mid-span on two undamped isotropic bearings (1e7 N/m) at its ends: the shaft of seed 10
/// (Legrand, Jiang, Pierre & Shaw 2004), linear.
fn seed_shaft() -> Rotor {
    let el = ShaftElement::new(1.0 / 24.0, 0.04, 0.0, STEEL);
    let disk = whirl::fe::Disk::from_geometry(12, &STEEL, 0.03, 0.25, 0.04);
    let k = 1e7;
    let b = |node| Bearing::constant(node, [k, 0.0, 0.0, k], [0.0; 4]);
    Rotor::new(vec![el; 24], vec![disk], vec![b(0), b(24)]).unwrap()
}

/// Seed 10's reduction: the shaft to 6 DOF, the two bearings' x, y kept plus one
/// fixed-interface mode per plane (the first, double, fixed–fixed mode). The first natural
/// frequency at rest is within 1e-4 of the full FE model's (the bound; measured
/// 9.2e-7, printed); every reduced frequency of the undamped
/// model at rest lies above the full one (Rayleigh–Ritz), and with every fixed-interface mode
/// the reduction is exact (1e-9: the rounding of the projected 100-DOF pencil); Guyan on the
/// same 4 DOF (no mode) is more than ten times further off (measured, printed). At 3000
/// rad/s the gyroscopic split of the first pair is reproduced (both whirls within 1e-4).
#[test]
fn seed_shaft_reduced_to_six_dofs_keeps_its_first_frequency() {
    let mut rotor = seed_shaft();
    let n = rotor.ndof();
    let boundary = bearing_dofs(&rotor);
    let red = ReducedRotor::new(&rotor, Method::CraigBampton, &boundary, 2, 0.0).unwrap();
    assert_eq!(red.ndof(), 6);
    assert_eq!(red.labels()[0], "node0.x");
    assert_eq!(red.labels()[5], "mode2");
    let full = lowest(rotor.mass(), rotor.damping(), rotor.stiffness(), 6);
    let r = lowest(red.mass(), red.damping(), red.stiffness(), 6);
    let e1 = r[0].im / full[0].im - 1.0;
    eprintln!(
        "first frequency {:.6} rad/s full, {:.6} reduced: {e1:.2e}",
        full[0].im, r[0].im
    );
    assert!((0.0..1e-4).contains(&e1), "{e1:e}");
    for (a, b) in full.iter().zip(&r) {
        assert!(b.im >= a.im * (1.0 - 1e-12), "{} below {}", b.im, a.im);
    }
    // Every fixed-interface mode: the whole space.
    let exact = ReducedRotor::new(&rotor, Method::CraigBampton, &boundary, n - 4, 0.0).unwrap();
    let x = lowest(exact.mass(), exact.damping(), exact.stiffness(), 6);
    assert!(worst(&full, &x) < 1e-9, "{:e}", worst(&full, &x));
    // Guyan on the same 4 DOF: exact statically, a worse upper bound dynamically.
    let guyan = ReducedRotor::new(&rotor, Method::Guyan, &boundary, 0, 0.0).unwrap();
    let g = lowest(guyan.mass(), guyan.damping(), guyan.stiffness(), 1);
    let eg = g[0].im / full[0].im - 1.0;
    eprintln!("Guyan: {eg:.2e}");
    assert!(eg > 10.0 * e1, "Guyan {eg:e} vs Craig–Bampton {e1:e}");
    // Spinning: the gyroscopic terms projected.
    rotor.set_speed(3000.0);
    let mut red = red;
    red.set_speed(3000.0);
    let full = lowest(rotor.mass(), rotor.damping(), rotor.stiffness(), 2);
    let r = lowest(red.mass(), red.damping(), red.stiffness(), 2);
    assert!(full[1].im - full[0].im > 1.0, "no split: {full:?}");
    assert!(worst(&full, &r) < 1e-4, "{:e}", worst(&full, &r));
}

/// Bad reductions are errors, not panics: too many modes for the interior, a boundary DOF
/// twice or out of range, and a boundary that leaves the interior free (a shaft held at one
/// node's x, y only can still tilt about it: K_ii singular) — the last by Craig–Bampton and
/// by Guyan alike.
#[test]
fn impossible_reductions_are_refused() {
    use whirl::reduce::ReduceError;
    let rotor = seed_shaft();
    let n = rotor.ndof();
    let b = bearing_dofs(&rotor);
    let err = |m, bd: &[usize], k| ReducedRotor::new(&rotor, m, bd, k, 0.0).unwrap_err();
    assert_eq!(
        err(Method::CraigBampton, &b, n),
        ReduceError::TooManyModes {
            modes: n,
            interior: n - 4
        }
    );
    assert_eq!(
        err(Method::CraigBampton, &[0, 1, 0], 2),
        ReduceError::Repeated(0)
    );
    assert!(matches!(
        err(Method::Guyan, &[n + 3], 0),
        ReduceError::Missing { .. }
    ));
    // A free shaft (no bearings), held at one end's x and y only.
    let el = ShaftElement::new(0.1, 0.04, 0.0, STEEL);
    let free = Rotor::new(vec![el; 6], vec![], vec![]).unwrap();
    for m in [Method::CraigBampton, Method::Guyan] {
        let e = ReducedRotor::new(&free, m, &[0, 1], 2, 0.0).unwrap_err();
        assert_eq!(e, ReduceError::FreeInterior, "{m:?}");
    }
    assert_eq!(
        ReducedRotor::new(&free, Method::ModalTruncation, &[], 2, 0.0).unwrap_err(),
        ReduceError::Free
    );
}

/// studies/two_disk_rub.toml's rotor and rub with its speed response alone, and `extra`
/// (a `reduce` table or nothing) in its model.
fn two_disk_rub_study(extra: &str) -> String {
    let path = format!("{}/studies/two_disk_rub.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let model = &text[..text.find("[[analysis]]").unwrap()];
    format!(
        "{model}{extra}\n[[analysis]]\nname = \"r\"\nkind = \"frf\"\nparameter = \"speed\"\n\
         range = [70.0, 100.0]\nharmonics = 5\nsamples = 128\nresponse_dof = 16\n\
         continuation = {{ step_max = 0.1 }}\n"
    )
}

/// The folds (speed, rad/s) and the CSV header of `whirl run` on `text`.
fn folds_of(text: &str) -> (Vec<f64>, String) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(0), "{err}");
    let json = support::read_json(&out.join("r.json"));
    let folds = json["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "fold")
        .map(|e| e["parameter"].as_f64().unwrap())
        .collect();
    let csv = std::fs::read_to_string(out.join("r.csv")).unwrap();
    (folds, csv.lines().next().unwrap().to_string())
}

/// A study's rotor enters harmonic balance through its Craig–Bampton reduction: the two-disk
/// rub rotor (28 DOF) kept at the rub's two DOFs plus k fixed-interface modes. The reference
/// is the same study on the full FE model (condensed HB there, itself equal to the full
/// balance to 1e-9: tests/condensed_hb.rs). The four folds of the two jumps (83–90 rad/s)
/// converge with k: at k = 16 (18 coordinates) within 1e-4 rad/s (measured 2.5e-5: the
/// modes missing lie above 2e4 rad/s, whose quasi-static part the constraint modes carry),
/// at k = 8 within 1e-2 (measured 4.1e-3). The response DOF 16 (node 4, x) is resolved to the
/// reduced coordinate that keeps it, and the CSV names every coordinate.
#[test]
fn reduced_rotor_in_harmonic_balance_keeps_the_full_models_folds() {
    let (full, _) = folds_of(&two_disk_rub_study(""));
    assert_eq!(full.len(), 4, "{full:?}");
    for (modes, tol) in [(16, 1e-4), (8, 1e-2)] {
        let (red, header) = folds_of(&two_disk_rub_study(&format!(
            "reduce = {{ modes = {modes} }}"
        )));
        assert_eq!(red.len(), 4, "k = {modes}: {red:?}");
        let gap = full
            .iter()
            .zip(&red)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("k = {modes}: folds {red:?}, worst gap {gap:.2e} rad/s");
        assert!(gap < tol, "k = {modes}: {gap:e}");
        assert!(
            header.starts_with("speed,amplitude,amp_node4.x,amp_node4.y,amp_mode1,"),
            "{header}"
        );
        assert!(
            header.ends_with(&format!("amp_mode{modes},stable")),
            "{header}"
        );
    }
}

/// Every impossible `reduce` table is an error at its key (exit 2, nothing written).
#[test]
fn bad_reductions_are_located_errors() {
    let s = two_disk_rub_study;
    let line = |text: &str, pat: &str| text.lines().position(|l| l.contains(pat)).unwrap() + 1;
    let base = s("reduce = { modes = 4 }");
    let red = line(&base, "reduce =");
    let resp = line(&base, "response_dof");
    let cases = vec![
        (
            s("reduce = { method = \"krylov\", modes = 4 }"),
            red,
            "unknown method `krylov`",
        ),
        (s("reduce = { }"), red, "expected `modes = k`"),
        (
            s("reduce = { modes = 4, boundary = [\"node4.x\"] }"),
            red,
            "acts on `node4.y`",
        ),
        (
            s("reduce = { modes = 4, boundary = [\"node4.x\", \"node4.y\", \"node4.x\"] }"),
            red,
            "listed twice",
        ),
        (
            s("reduce = { modes = 4, boundary = [\"node9.x\"] }"),
            red,
            "node9",
        ),
        (
            s("reduce = { method = \"guyan\", modes = 2 }"),
            red,
            "Guyan reduction keeps no modes",
        ),
        (
            s("reduce = { method = \"modal_truncation\", modes = 4 }"),
            red,
            "modal truncation keeps no physical DOF",
        ),
        (
            s("reduce = { modes = 40 }"),
            red,
            "expected at most 26 modes",
        ),
        (
            s("reduce = { modes = 4, speed = -1.0 }"),
            red,
            "reference speed ≥ 0",
        ),
        (s("reduce = { modes = 4, extra = 1 }"), red, "extra"),
        (
            base.replace("response_dof = 16", "response_dof = 20"),
            resp,
            "the reduction does not keep `node5.x`",
        ),
    ];
    support::assert_rejected(&cases);
}

/// `whirl run` on `text` (a study whose `file` keys resolve from the studies folder): the
/// (speed, amplitude) points of its analysis `speed_response`, in speed order.
fn speed_response(text: &str) -> Vec<(f64, f64)> {
    let dir = format!("{}/studies", env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("s.toml");
    std::fs::write(
        &file,
        text.replace("\"../tests/", &format!("\"{dir}/../tests/")),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(0), "{err}");
    let csv = std::fs::read_to_string(out.join("speed_response.csv")).unwrap();
    let mut pts: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let mut f = l.split(',').map(|v| v.parse::<f64>().unwrap());
            (f.next().unwrap(), f.next().unwrap())
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

/// Linear interpolation of sorted points at `x`.
fn interpolate(pts: &[(f64, f64)], x: f64) -> f64 {
    let i = pts.partition_point(|p| p.0 < x).clamp(1, pts.len() - 1);
    let ((a, ya), (b, yb)) = (pts[i - 1], pts[i]);
    ya + (yb - ya) * (x - a) / (b - a)
}

/// studies/ross_compressor_rub_reduced.toml against studies/ross_compressor_rub_speed.toml:
/// the same rubbing compressor (224 DOF, bearing and seal tables in speed) by harmonic
/// balance on its Craig–Bampton reduction and on the full FE model (condensed exactly on
/// the rubs, equal to the full balance to 1e-9: tests/condensed_hb.rs). The synchronous
/// response through the first critical speed converges to the full one as fixed-interface
/// modes are added: the largest gap at the full curve's points, over its peak, is below 1e-2
/// at 16 modes and 3e-3 at the study's 32 (measured 3.5e-3 and 9.9e-4, part of it the linear
/// interpolation between the reduced curve's own points, ~13 rad/s apart).
#[test]
fn reduced_compressor_rub_response_converges_to_the_full_models() {
    let dir = format!("{}/studies", env!("CARGO_MANIFEST_DIR"));
    let read = |f: &str| std::fs::read_to_string(format!("{dir}/{f}")).unwrap();
    let full = speed_response(&read("ross_compressor_rub_speed.toml"));
    let peak = full.iter().map(|p| p.1).fold(0.0, f64::max);
    let reduced = read("ross_compressor_rub_reduced.toml");
    let mut last = f64::INFINITY;
    for (modes, tol) in [(16, 1e-2), (32, 3e-3)] {
        let text = reduced.replace("modes = 32", &format!("modes = {modes}"));
        let red = speed_response(&text);
        let gap = full
            .iter()
            .map(|&(s, a)| (interpolate(&red, s) - a).abs())
            .fold(0.0, f64::max)
            / peak;
        println!(
            "{modes} modes: {} points, gap {gap:.2e} of the peak {peak:.3e} m",
            red.len()
        );
        assert!(gap < tol && gap < last, "{modes} modes: {gap:e}");
        last = gap;
    }
}
