#![allow(clippy::needless_range_loop)]
//! Validation of the rotor's optional axial and torsional DOFs (`DofSet::LateralAxialTorsional`)
//! against closed forms it did not produce:
//!
//! - the uniform rod (bar and torsion rod), free–free ω_n = nπ c / L and fixed–free
//!   ω_n = (2n − 1)π c / (2L) with c = √(E/ρ) (axial) or √(G/ρ) (torsion) (Rao, *Vibration of
//!   Continuous Systems*, 2007, §9.3–9.4 and §10.2), with the observed order of convergence;
//! - the fixed–free rod with a tip mass m (a tip disk Ip): β L tan β L = ρ A L / m
//!   (ρ J_p L / Ip), β = ω / c (Rao 2007, §9.4, end mass; the same for torsion, §10.2);
//! - the rod on an axial spring k at one end, free at the other: β L tan β L = k L / (E A);
//! - a two-inertia torsional system ω = √(k_t (1/I₁ + 1/I₂)) in the limit of a massless shaft,
//!   and its critical speed (the 1X line crosses the speed-independent torsional line at
//!   Ω = ω_t);
//!
//! and checks that the option changes nothing lateral (modes, unbalance response, hysteretic
//! modes equal those of the lateral rotor) and that the study keys are validated.
//!
//! The ROSS compressor's axial and torsional modes are checked against ROSS 3.0.0 in
//! tests/ross_compressor.rs.

mod support;

use nalgebra::DMatrix;
use whirl::fe::{AxialBearing, Bearing, Disk, Dof, DofSet, Material, Rotor, ShaftElement};
use whirl::modal::hysteretic::{hysteretic_modes, HystereticOptions};
use whirl::modal::stability::threshold;
use whirl::modal::{
    campbell, modal, unbalance_response, CampbellOptions, ModalOptions, Unbalance, Whirl,
};
use whirl::system::SecondOrderSystem;

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 211e9,
    shear_modulus: 81.2e9,
};
const PI: f64 = std::f64::consts::PI;

/// The same rotor with lateral DOFs only and with every DOF (`axial` bearings on the latter).
fn lateral_and_full(
    elements: Vec<ShaftElement>,
    disks: Vec<Disk>,
    bearings: Vec<Bearing>,
    axial: Vec<AxialBearing>,
) -> (Rotor, Rotor) {
    let elements: Vec<_> = elements.into_iter().enumerate().collect();
    let lateral =
        Rotor::with_element_nodes(elements.clone(), disks.clone(), bearings.clone()).unwrap();
    let full = Rotor::with_dofs(
        elements,
        disks,
        bearings,
        axial,
        DofSet::LateralAxialTorsional,
    )
    .unwrap();
    (lateral, full)
}

/// A uniform rod of length `l` [m] and diameter `d` [m] in `n` elements with every DOF.
fn rod(n: usize, l: f64, d: f64, disks: Vec<Disk>, axial: Vec<AxialBearing>) -> Rotor {
    let el = ShaftElement::new(l / n as f64, d, 0.0, STEEL);
    Rotor::with_dofs(
        vec![el; n].into_iter().enumerate().collect(),
        disks,
        vec![],
        axial,
        DofSet::LateralAxialTorsional,
    )
    .unwrap()
}

/// Natural frequencies [rad/s] of the rotor's `dof` block (K, M restricted to that DOF at
/// every node but `fixed`), by the symmetric eigenproblem L⁻¹ K L⁻ᵀ (M = L Lᵀ); rigid-body
/// zeros dropped.
fn block_frequencies(r: &Rotor, dof: Dof, fixed: Option<usize>) -> Vec<f64> {
    let idx: Vec<usize> = (0..r.nodes())
        .filter(|&k| Some(k) != fixed)
        .map(|k| r.dof(k, dof))
        .collect();
    let (m, k) = (r.mass(), r.stiffness());
    let n = idx.len();
    let mm = DMatrix::from_fn(n, n, |i, j| m[(idx[i], idx[j])]);
    let kk = DMatrix::from_fn(n, n, |i, j| k[(idx[i], idx[j])]);
    let l = mm.cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * kk * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut w: Vec<f64> = a
        .symmetric_eigenvalues()
        .iter()
        .map(|&x| x.max(0.0).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    let top = w.last().copied().unwrap_or(1.0);
    w.retain(|&x| x > 1e-6 * top);
    w
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The roots of x tan x = q on the branches (k π, k π + π/2), k = 0.., by bisection.
fn roots_x_tan_x(q: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| {
            let (mut a, mut b) = (k as f64 * PI + 1e-12, k as f64 * PI + PI / 2.0 - 1e-12);
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if c * c.tan() - q > 0.0 {
                    b = c;
                } else {
                    a = c;
                }
            }
            0.5 * (a + b)
        })
        .collect()
}

/// Uniform rod, 1 m, 50 mm: free–free and fixed–free, axial and torsion, modes 1–3, on 10 to
/// 160 elements. The consistent-mass bar is a Rayleigh–Ritz model, so every frequency is an
/// upper bound, and its error is (k h)² / 24 to leading order (k = ω / c, h the element
/// length): the observed order log₂(e_N / e_2N) must be 2 (within 0.02 on the finest pair,
/// where the next term, O(h⁴), is below 1 % of the leading one).
#[test]
fn uniform_rod_frequencies_converge_at_second_order() {
    let (l, d) = (1.0, 0.05);
    let meshes = [10usize, 20, 40, 80, 160];
    for (dof, modulus) in [
        (Dof::Z, STEEL.youngs_modulus),
        (Dof::ThetaZ, STEEL.shear_modulus),
    ] {
        let c = (modulus / STEEL.density).sqrt();
        for (support, fixed) in [("free–free", false), ("fixed–free", true)] {
            let exact = |mode: usize| {
                let m = mode as f64;
                if fixed {
                    (2.0 * m - 1.0) * PI * c / (2.0 * l)
                } else {
                    m * PI * c / l
                }
            };
            let errors: Vec<Vec<f64>> = meshes
                .iter()
                .map(|&n| {
                    let r = rod(n, l, d, vec![], vec![]);
                    let w = block_frequencies(&r, dof, fixed.then_some(0));
                    (1..=3)
                        .map(|mode| {
                            let e = (w[mode - 1] - exact(mode)) / exact(mode);
                            assert!(e > 0.0, "{dof:?} {support} mode {mode}: not an upper bound");
                            e
                        })
                        .collect()
                })
                .collect();
            for mode in 0..3 {
                let orders: Vec<f64> = errors
                    .windows(2)
                    .map(|p| (p[0][mode] / p[1][mode]).log2())
                    .collect();
                eprintln!(
                    "{dof:?} {support} mode {}: errors {:?}, orders {:.4?}",
                    mode + 1,
                    errors.iter().map(|e| e[mode]).collect::<Vec<_>>(),
                    orders
                );
                let last = *orders.last().unwrap();
                assert!((last - 2.0).abs() < 0.02, "order {last}");
                // Leading term (k h)² / 24 on the finest mesh, within 1 %.
                let kh = exact(mode + 1) / c * l / 160.0;
                let e = errors.last().unwrap()[mode];
                assert!(rel(e, kh * kh / 24.0) < 0.01, "{e} vs {}", kh * kh / 24.0);
            }
        }
    }
}

/// Fixed–free rod with a tip mass (axial) and a tip disk (torsion), β L tan β L = ρ A L / m and
/// ρ J_p L / Ip: the first three roots on 50, 100, 200 elements, second-order convergence
/// (observed order within 0.05 of 2) and, on 200 elements, below the uniform rod's leading
/// error (βL/N)² / 24 for the same βL (observed 0.5–0.9 of it: the tip inertia carries part of
/// the kinetic energy exactly).
#[test]
fn rod_with_tip_mass_and_tip_disk_matches_the_transcendental_roots() {
    let (l, d) = (0.8, 0.04);
    let area = PI * d * d / 4.0;
    let jp = PI * d.powi(4) / 32.0;
    let (m, ip) = (3.0, 0.002);
    for (dof, modulus, ratio) in [
        (Dof::Z, STEEL.youngs_modulus, STEEL.density * area * l / m),
        (
            Dof::ThetaZ,
            STEEL.shear_modulus,
            STEEL.density * jp * l / ip,
        ),
    ] {
        let c = (modulus / STEEL.density).sqrt();
        let exact: Vec<f64> = roots_x_tan_x(ratio, 3).iter().map(|x| x * c / l).collect();
        let errors: Vec<Vec<f64>> = [50usize, 100, 200]
            .iter()
            .map(|&n| {
                let r = rod(n, l, d, vec![Disk::new(n, m, ip, 0.0)], vec![]);
                let w = block_frequencies(&r, dof, Some(0));
                (0..3).map(|k| rel(w[k], exact[k])).collect()
            })
            .collect();
        for k in 0..3 {
            let p = (errors[1][k] / errors[2][k]).log2();
            eprintln!(
                "{dof:?} tip inertia mode {}: exact {:.6} rad/s, errors {:.3e} {:.3e} {:.3e}, order {p:.4}",
                k + 1,
                exact[k],
                errors[0][k],
                errors[1][k],
                errors[2][k]
            );
            assert!((p - 2.0).abs() < 0.05, "order {p}");
            let bl = exact[k] * l / c / 200.0;
            assert!(
                errors[2][k] < bl * bl / 24.0,
                "{} vs {}",
                errors[2][k],
                bl * bl / 24.0
            );
        }
    }
}

/// A rod on an axial spring k (an `AxialBearing` kzz) at node 0, free at the far end:
/// β L tan β L = k L / (E A). 200 elements: the error is the uniform rod's leading term
/// (βL/N)² / 24 (the spring carries no mass; within 1 %).
#[test]
fn rod_on_an_axial_spring_matches_its_frequency_equation() {
    let (l, d, n) = (0.8, 0.04, 200);
    let ea = STEEL.youngs_modulus * PI * d * d / 4.0;
    let k = 0.7 * ea / l;
    let r = rod(n, l, d, vec![], vec![AxialBearing::constant(0, k, 0.0)]);
    let c = (STEEL.youngs_modulus / STEEL.density).sqrt();
    let w = block_frequencies(&r, Dof::Z, None);
    for (i, x) in roots_x_tan_x(k * l / ea, 3).iter().enumerate() {
        let e = rel(w[i], x * c / l);
        let bound = (x / n as f64).powi(2) / 24.0;
        eprintln!(
            "axial spring mode {}: error {e:.3e} (bound {bound:.3e})",
            i + 1
        );
        assert!(rel(e, bound) < 0.01);
    }
}

/// A shaft on two stiff lateral bearings, free axially and in torsion (as the ROSS
/// compressor), with every DOF: `modal` drops the free twist and axial translation, labels
/// the axial and torsional modes, normalises them to a largest |z| (|θz|) of 1, and finds them
/// at the block frequencies of its own matrices to the eigen-solver's accuracy (1e-9: Ritz
/// residuals ≤ 1e-10 |λ|); the lateral modes are those of the lateral rotor, at rest and at
/// speed, to 1e-8 (both are Arnoldi solutions in different Krylov spaces; the damped modes'
/// eigenvalue condition makes their difference up to 1.4e-9 on the highest mode kept).
#[test]
fn modal_classifies_axial_and_torsional_modes_and_keeps_the_lateral_ones() {
    let n = 30;
    let el = ShaftElement::new(1.2 / n as f64, 0.06, 0.0, STEEL);
    let disks = vec![
        Disk::new(10, 20.0, 0.4, 0.2),
        Disk::new(20, 12.0, 0.25, 0.13),
    ];
    let b = |node| Bearing::constant(node, [5e7, 0.0, 0.0, 4e7], [2e3, 0.0, 0.0, 2e3]);
    let (mut lateral, mut full) = lateral_and_full(vec![el; n], disks, vec![b(0), b(n)], vec![]);
    assert_eq!(full.ndof(), 6 * (n + 1));
    assert_eq!(full.dof_labels()[4..6], ["node0.z", "node0.theta_z"]);
    let axial = block_frequencies(&full, Dof::Z, None);
    let torsional = block_frequencies(&full, Dof::ThetaZ, None);
    for speed in [0.0, 800.0] {
        let all = modal(&mut full, speed, &ModalOptions { modes: 24 }).points;
        assert!(
            all.iter().all(|m| m.natural_frequency > 1.0),
            "rigid mode kept"
        );
        let (mut ia, mut it) = (0, 0);
        for m in &all {
            match m.whirl {
                Whirl::Axial => {
                    assert!(rel(m.natural_frequency, axial[ia]) < 1e-9);
                    let big = m
                        .orbits
                        .iter()
                        .map(|o| o.z.unwrap()[0].abs())
                        .fold(0.0, f64::max);
                    assert!((big - 1.0).abs() < 1e-12);
                    ia += 1;
                }
                Whirl::Torsional => {
                    assert!(rel(m.natural_frequency, torsional[it]) < 1e-9);
                    let big = m
                        .orbits
                        .iter()
                        .map(|o| o.theta_z.unwrap()[0].abs())
                        .fold(0.0, f64::max);
                    assert!((big - 1.0).abs() < 1e-12);
                    it += 1;
                }
                _ => {}
            }
        }
        assert!(ia >= 1 && it >= 2, "axial {ia}, torsional {it}");
        let ours: Vec<_> = all.iter().filter(|m| m.whirl.is_lateral()).collect();
        let reference = modal(&mut lateral, speed, &ModalOptions { modes: ours.len() }).points;
        for (a, b) in ours.iter().zip(&reference) {
            assert!(
                rel(a.natural_frequency, b.natural_frequency) < 1e-8,
                "{speed}: {} vs {}",
                a.natural_frequency,
                b.natural_frequency
            );
            assert!(rel(a.damped_frequency, b.damped_frequency) < 1e-8);
            // Planar modes (at rest on anisotropic bearings: minor ≈ 1e-7 major) have a
            // rounding-level whirl direction; compare it where the orbits are ellipses.
            let flat = a.orbits.iter().all(|o| o.minor.abs() < 1e-3);
            if !flat {
                assert_eq!(a.whirl, b.whirl, "{speed}: {}", a.natural_frequency);
            }
        }
        eprintln!(
            "speed {speed}: {} modes, {ia} axial, {it} torsional, first torsional {:.4} rad/s",
            all.len(),
            torsional[0]
        );
    }
}

/// Two disks (Ip = 0.1 kg m² each) at the ends of a thin shaft (1 m, 20 mm, k_t = G J_p / L):
/// the torsional line is speed independent at √(k_t (1/I₁ + 1/I₂)) (the shaft's own inertia,
/// ρ J_p L = 1.2e-4 kg m², lowers it by ρ J_p L / (12 I) = 1e-4 — Rayleigh: each disk carries
/// a third of its half-shaft — checked to 1e-3), and
/// the 1X line crosses it at Ω = ω_t, reported as a torsional critical speed at the block
/// frequency of the rotor's own matrices (1e-8: the critical-speed refinement stops at 1e-9).
#[test]
fn the_1x_line_crossing_a_torsional_line_is_a_torsional_critical_speed() {
    let n = 20;
    let (l, d) = (1.0, 0.02);
    let ip = 0.1;
    let disks = vec![Disk::new(0, 1.0, ip, 0.05), Disk::new(n, 1.0, ip, 0.05)];
    let b = |node| Bearing::constant(node, [1e7, 0.0, 0.0, 1e7], [1e3, 0.0, 0.0, 1e3]);
    let el = ShaftElement::new(l / n as f64, d, 0.0, STEEL);
    let mut r = Rotor::with_dofs(
        vec![el; n].into_iter().enumerate().collect(),
        disks,
        vec![b(0), b(n)],
        vec![],
        DofSet::LateralAxialTorsional,
    )
    .unwrap();
    let kt = STEEL.shear_modulus * PI * d.powi(4) / 32.0 / l;
    let two_inertia = (kt * 2.0 / ip).sqrt();
    let wt = block_frequencies(&r, Dof::ThetaZ, None)[0];
    assert!(rel(wt, two_inertia) < 1e-3, "{wt} vs {two_inertia}");
    let speeds: Vec<f64> = (0..=20).map(|k| 2.0 * wt * k as f64 / 20.0).collect();
    let c = campbell(
        &mut r,
        &speeds,
        &CampbellOptions {
            modes: 4,
            orders: vec![1.0],
        },
    );
    let tors: Vec<_> = c
        .points
        .iter()
        .filter(|p| p.whirl == Whirl::Torsional)
        .collect();
    assert_eq!(
        tors.len(),
        speeds.len(),
        "one torsional track at every speed"
    );
    assert!(tors.iter().all(|p| rel(p.damped_frequency, wt) < 1e-9));
    let crit: Vec<_> = c
        .critical_speeds
        .iter()
        .filter(|c| c.whirl == Whirl::Torsional)
        .collect();
    assert_eq!(crit.len(), 1, "{:?}", c.critical_speeds);
    eprintln!(
        "torsional line {wt:.6} rad/s (two-inertia {two_inertia:.6}); critical {:.9}",
        crit[0].speed
    );
    assert!(rel(crit[0].speed, wt) < 1e-8);
}

/// The unbalance response and the hysteretic modes of a rotor with every DOF are those of the
/// lateral rotor (the axial and torsional DOFs are not coupled to the lateral ones): equal to
/// 1e-10 (the sparse LU's pivoting differs with the extra DOFs).
#[test]
fn unbalance_and_hysteretic_results_do_not_depend_on_the_option() {
    let n = 12;
    let el = ShaftElement::new(0.1, 0.05, 0.0, STEEL);
    let disks = vec![Disk::from_geometry(6, &STEEL, 0.05, 0.25, 0.05)];
    let b = |node| Bearing::constant(node, [2e7, 1e6, -1e6, 1.5e7], [1e3, 0.0, 0.0, 1e3]);
    let (lateral, full) = lateral_and_full(
        vec![el; n],
        disks,
        vec![b(0), b(n)],
        vec![AxialBearing::constant(0, 1e8, 1e3)],
    );
    let u = [Unbalance {
        node: 6,
        magnitude: 1e-4,
        phase: 0.3,
    }];
    let speeds: Vec<f64> = (1..40).map(|k| 50.0 * k as f64).collect();
    let (a, b) = (
        unbalance_response(&lateral, &u, &speeds, &[0, 6]),
        unbalance_response(&full, &u, &speeds, &[0, 6]),
    );
    for (p, q) in a.points.iter().zip(&b.points) {
        for (x, y) in p.responses.iter().zip(&q.responses) {
            assert!(rel(y.major, x.major) < 1e-10);
            assert!((y.x_phase - x.x_phase).abs() < 1e-10);
        }
    }
    let options = HystereticOptions {
        loss_factor: 0.01,
        modes: 4,
        ..Default::default()
    };
    let (ha, hb) = (
        hysteretic_modes(&lateral, 300.0, &options).unwrap(),
        hysteretic_modes(&full, 300.0, &options).unwrap(),
    );
    for (x, y) in ha.iter().zip(&hb) {
        assert!(rel(y.damped_frequency, x.damped_frequency) < 1e-10);
        assert!((y.eigenvalue[0] - x.eigenvalue[0]).abs() < 1e-10 * x.damped_frequency);
    }
}

/// Bad `dofs` values and axial keys without the option: exit 2 at the key, with what was
/// expected, nothing written; the good study passes `check`.
#[test]
fn bad_dofs_input_is_rejected_with_position() {
    let model = "[model]\nkind = \"rotor\"\nmaterial = { density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }\n\
                 shaft = [ { length = 0.25, outer_diameter = 0.05, elements = 6 } ]\n\
                 bearings = [ { node = 0, kxx = 1.0e6, kyy = 1.0e6, kzz = 1.0e7 }, { node = 6, kxx = 1.0e6, kyy = 1.0e6 } ]\n\
                 dofs = \"lateral_axial_torsional\"\n";
    let modal = "[[analysis]]\nname = \"m\"\nkind = \"modal\"\nspeed = 100.0\n";
    let good = format!("name = \"r\"\n{model}{modal}");
    let cases: Vec<(String, String, &str)> = vec![
        (
            good.replace("\"lateral_axial_torsional\"", "\"full\""),
            "7:8".into(),
            "unknown dofs `full`; expected one of \"lateral\", \"lateral_axial_torsional\"",
        ),
        (
            good.replace("dofs = \"lateral_axial_torsional\"\n", ""),
            "6:58".into(),
            "`kzz` acts on the axial DOF; expected dofs = \"lateral_axial_torsional\"",
        ),
        (
            good.replace("dofs = \"lateral_axial_torsional\"", "dofs = \"lateral\"")
                .replace("kzz = 1.0e7", "czz = 5.0"),
            "6:58".into(),
            "`czz` acts on the axial DOF",
        ),
        (
            good.replace(
                "elements = 6 }",
                "elements = 6, principal_second_moments = [3e-7, 2e-7] }",
            ),
            "5:92".into(),
            "an asymmetric shaft is lateral only",
        ),
        (
            "name = \"r\"\n[model]\nkind = \"ross\"\nfile = \"c.toml\"\ndofs = \"axial\"\n"
                .to_string()
                + modal,
            "5:8".into(),
            "unknown dofs `axial`",
        ),
    ];
    support::assert_rejected(&cases);
    support::assert_accepted(&good);
}

/// A `kind = "rotor"` study with every DOF and an axial bearing runs from `whirl run` (modal,
/// Campbell), labels its modes axial / torsional in the CSV, and every result re-plots.
#[test]
fn rotor_study_with_axial_and_torsional_dofs_runs_and_replots() {
    let study = "name = \"at\"\n[model]\nkind = \"rotor\"\ndofs = \"lateral_axial_torsional\"\n\
                 material = { density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }\n\
                 shaft = [ { length = 1.0, outer_diameter = 0.02, elements = 20 } ]\n\
                 disks = [ { node = 0, mass = 20.0, polar_inertia = 0.1, diametral_inertia = 0.05 }, \
                 { node = 20, mass = 20.0, polar_inertia = 0.1, diametral_inertia = 0.05 } ]\n\
                 bearings = [ { node = 0, kxx = 1e7, kyy = 1e7, cxx = 1e3, cyy = 1e3, kzz = 1e8, czz = 1e2 }, \
                 { node = 20, kxx = 1e7, kyy = 1e7, cxx = 1e3, cyy = 1e3 } ]\n\
                 [[analysis]]\nname = \"modal\"\nkind = \"modal\"\nspeed = 100.0\nmodes = 12\n\
                 [[analysis]]\nname = \"campbell\"\nkind = \"campbell\"\nspeed = [0.0, 320.0]\npoints = 9\nmodes = 4\n";
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("at.toml");
    std::fs::write(&file, study).unwrap();
    let out = tmp.path().join("out");
    let (code, err) = support::run(&file, &out);
    assert_eq!(code, Some(0), "{err}");
    let csv = std::fs::read_to_string(out.join("modal.csv")).unwrap();
    assert!(
        csv.contains(",torsional") && csv.contains(",axial"),
        "{csv}"
    );
    let campbell = std::fs::read_to_string(out.join("campbell.csv")).unwrap();
    assert!(campbell.contains(",torsional"), "{campbell}");
    for name in ["modal", "campbell"] {
        support::assert_replots(&out.join(format!("{name}.json")));
    }
}

/// The internal-damping threshold speed (Zorzi & Nelson 1977) of a rotor free axially and in
/// torsion is the lateral rotor's. The lateral model (136 states) is searched by dense QR, which
/// counts max Re λ within 1e-12 of the largest |λ| of the whole spectrum as zero and so places
/// the threshold where the growth exceeds that band; the 6-DOF model (204 states) is searched
/// on its lowest eigenvalues by shift-invert Arnoldi with a band relative to those. The two
/// differ by the band over d(Re λ)/dΩ: observed 3.1e-6, tolerance 1e-5. The free twist and
/// axial translation, a defective λ = 0 that rounding splits into tiny λ of either sign, must
/// not read as an instability at every speed.
#[test]
fn the_free_twist_is_no_instability() {
    let n = 16;
    let mut el = ShaftElement::new(0.05, 0.04, 0.0, STEEL);
    el.internal_damping = 2e-4;
    let disks = vec![Disk::new(8, 20.0, 0.2, 0.1)];
    let b = |node| Bearing::constant(node, [2e7, 0.0, 0.0, 1.5e7], [200.0, 0.0, 0.0, 200.0]);
    let (mut lateral, mut full) = lateral_and_full(vec![el; n], disks, vec![b(0), b(n)], vec![]);
    let speeds: Vec<f64> = (1..=30).map(|k| 100.0 * k as f64).collect();
    let a = threshold(&mut lateral, &speeds, 6).expect("internal damping destabilises");
    let b = threshold(&mut full, &speeds, 6).expect("the same threshold");
    eprintln!("threshold: lateral {a:.9} rad/s, with axial and torsional DOFs {b:.9}");
    assert!(rel(b, a) < 1e-5, "{b} vs {a}");
    assert!(a > speeds[0]);
}
