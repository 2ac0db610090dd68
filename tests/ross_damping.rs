//! Proportional damping (`alpha`, `beta`) and the axial force of ROSS shaft elements, imported
//! from a ROSS file and checked against ROSS 3.0.0 itself, and the closed form of classical
//! damping.
//!
//! # Reference
//!
//! `tests/data/ross/compressor_damped.toml` is ROSS's compressor example
//! (`compressor_example.toml`) with `alpha = 2.0` [1/s], `beta = 1e-5` [s] and
//! `axial_force = -2e5` [N] (compression, about 5 % of the shaft's Euler load) on all 91 shaft
//! elements (see tests/data/ross/README.md). ROSS 3.0.0 (`ross-rotordynamics` from PyPI,
//! Python 3.12, numpy 2.x) computed, once, with `/work/refs/ross_damped.py` (raw output
//! `/work/refs/ross_damped.json`), for `rotor = ross.Rotor.load(file)` at 0, 628.3185307179587
//! (a point of every bearing and seal table) and 1000 rad/s:
//! - `rotor.run_modal(speed, num_modes=24)`: `wn`, `wd`, `log_dec` of the first 12 modes (the
//!   lateral ones, whirl direction not "None", are in [`MODAL`]);
//! - the dense eigenvalues (`scipy.linalg.eig`) of the state matrix of ROSS's own
//!   `rotor.M`, `rotor.K(speed)`, `rotor.C(speed)`, `rotor.G()`: the torsional and axial modes
//!   in [`ROSS_TORSIONAL`], [`ROSS_AXIAL`] (the same at every speed to 1e-12), free of ARPACK's
//!   scatter (ROSS's `run_modal` and the dense values differ by up to 6e-9 relative).
//!
//! The script also checks that ROSS's element `C()` is `alpha M() + beta K()` (difference 0)
//! and that every element carries the three values.
//!
//! # Tolerances
//!
//! Both codes build the same element matrices (the Timoshenko geometric stiffness of the axial
//! force with φ, and C_e = α M_e + β K_e of the full element mass and stiffness), so what
//! remains is eigen-solver round-off as in tests/ross_compressor.rs: ROSS's ARPACK values
//! scatter by up to 6e-9 relative against the exact eigenvalues of its matrices, so
//! frequencies are checked to 1e-8 and log decrements to 1e-7 relative (differences of nearly
//! equal quantities on the lightly damped modes); against the dense eigenvalues (torsional,
//! axial) to 1e-8 as well (whirl's Arnoldi stops at Ritz residuals 1e-10 |λ|).

mod reference_modes;
#[allow(dead_code)] // this file uses `assert_rejected` only
mod support;

use whirl::fe::ross::{load, load_with};
use whirl::fe::{DofSet, Material, Rotor, ShaftElement};
use whirl::modal::{modal, ModalOptions, Whirl};
use whirl::system::SecondOrderSystem;

fn damped_compressor(dofs: DofSet) -> Rotor {
    let path = format!(
        "{}/tests/data/ross/compressor_damped.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    load_with(&path, &text, dofs).unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// ROSS 3.0.0 `run_modal(speed, num_modes=24)` on the damped compressor, lateral modes of the
/// first 12: (speed, [(wn, wd, log_dec)]).
#[allow(clippy::type_complexity)]
const MODAL: [(f64, [(f64, f64, f64); 10]); 3] = [
    (
        628.3185307179587,
        [
            (1903.6670934195747, 973.9265817158655, 10.552351802002164), // Mixed
            (1846.4614754462373, 979.2887719883477, 10.043585471479835), // Backward
            (1031.6844192228475, 998.1909867890844, 1.6412726913808453), // Backward
            (1038.5434914706175, 1026.0325011674731, 0.9841924534283328), // Forward
            (1919.6471225813307, 1281.8631746515343, 7.004101657494279), // Backward
            (2004.4367173453538, 1313.1224978596483, 7.246390145932022), // Forward
            (2198.453364505501, 2179.521141685518, 0.8299581615076107),  // Backward
            (2283.0064805412358, 2267.194713006976, 0.7433554991354685), // Forward
            (3697.2234089239005, 3625.970656487928, 1.2517185185441384), // Backward
            (3832.673425030563, 3769.6318586759057, 1.153897093786513),  // Forward
        ],
    ),
    (
        1000.0,
        [
            (1039.5805110681647, 998.532196672392, 1.8200342382412589), // Backward
            (1036.929954832653, 1030.8029792233135, 0.6860795927624241), // Forward
            (1977.6776139230924, 1625.6454306035666, 4.35308176675065), // Backward
            (2008.3175790494802, 1658.925835125792, 4.287252730338327), // Forward
            (1890.0362475790605, 1723.694156173118, 2.8261721518980503), // Backward
            (1940.339976413044, 1748.4866691149336, 3.0230568274800875), // Forward
            (2194.320847123394, 2169.8784124196245, 0.9457339653401896), // Backward
            (2317.2025802981966, 2301.044617623248, 0.7459104929634025), // Forward
            (3826.8798561055855, 3768.9546123658843, 1.1058103277864604), // Backward
            (4005.440641338622, 3958.721317696544, 0.9681513460989809), // Forward
        ],
    ),
    (
        0.0,
        [
            (1035.4377205370945, 1017.454817289448, 1.1865273350373695), // Backward
            (1050.3477551298465, 1030.1169957869367, 1.251352278435088), // Forward
            (2230.0188627793054, 2215.888443840057, 0.7107055332271349), // Backward
            (2233.3574948687506, 2218.8275097990613, 0.7202371388294776), // Forward
            (3355.6441707535328, 3308.835609748667, 1.06059713545817),   // Backward
            (3417.1626683354375, 3367.060694931222, 1.087943666825309),  // Forward
            (4898.636575519288, 4647.417222901308, 2.093662575748123),   // Backward
            (5076.09838393795, 4782.055865297517, 2.237010871220845),    // Forward
            (6853.629816436375, 6171.598467233939, 3.034429461157992),   // Forward
            (7561.4527302787565, 6529.111996831571, 3.670299305856121),  // Forward
        ],
    ),
];

/// The same modes as [`MODAL`] from the dense eigenvalues of ROSS 3.0.0's state matrix (its own
/// M, K(Ω), C(Ω), G; `scipy.linalg.eig`): exact to rounding, without ARPACK's scatter.
#[allow(clippy::type_complexity)]
const EXACT: [(f64, [(f64, f64, f64); 10]); 3] = [
    (
        628.3185307179587,
        [
            (1903.6670931330696, 973.9265815430851, 10.552351802386726),
            (1846.4614756072433, 979.2887719226317, 10.043585473636103),
            (1031.6844192219942, 998.190986787738, 1.6412726913942493),
            (1038.543491469309, 1026.03250116634, 0.9841924534219364),
            (1919.6471224495592, 1281.863174621134, 7.004101656926364),
            (2004.4367176443654, 1313.1224982079375, 7.246390144458675),
            (2198.4533643397, 2179.521141528588, 0.8299581613423304),
            (2283.006480401538, 2267.194712881058, 0.7433554988311514),
            (3697.223408091853, 3625.970655649148, 1.251718518750039),
            (3832.673425063912, 3769.6318585498307, 1.1538970952771026),
        ],
    ),
    (
        1000.0,
        [
            (1039.580511066545, 998.5321966705488, 1.820034238248022),
            (1036.9299548308024, 1030.8029792214786, 0.6860795927621556),
            (1977.6776139593208, 1625.6454306553003, 4.353081766569386),
            (2008.3175791323506, 1658.9258351730743, 4.287252730510555),
            (1890.036247560579, 1723.6941561592546, 2.8261721518689042),
            (1940.3399764018768, 1748.4866691007346, 3.0230568275181287),
            (2194.3208470837812, 2169.878412390982, 0.9457339651330581),
            (2317.2025802480966, 2301.0446175731554, 0.7459104929713688),
            (3826.8798557017644, 3768.954612055124, 1.1058103269373478),
            (4005.4406405398527, 3958.721316847946, 0.9681513467226711),
        ],
    ),
    (
        0.0,
        [
            (1035.4377205407804, 1017.4548172923463, 1.1865273350618777),
            (1050.3477551185179, 1030.1169957730597, 1.2513522785231768),
            (2230.018862543264, 2215.8884436031667, 0.7107055332866552),
            (2233.3574948206856, 2218.827509798269, 0.7202371376541473),
            (3355.6441678840974, 3308.8356069358138, 1.0605971352666221),
            (3417.162670182947, 3367.060695979698, 1.0879436753940792),
            (4898.636576355495, 4647.41722303666, 2.093662578714154),
            (5076.098387082133, 4782.055874899813, 2.2370108436092244),
            (6853.629776104373, 6171.598432414463, 3.0344294572611523),
            (7561.452731822429, 6529.112004582038, 3.6702992916761463),
        ],
    ),
];

/// ROSS 3.0.0's torsional modes of the damped compressor (dense eigenvalues of its state
/// matrix at speed 0): (wn, wd, log_dec). Damped by α M + β K only (nothing else acts on θz).
const ROSS_TORSIONAL: [(f64, f64, f64); 3] = [
    (3341.041262257837, 3340.559245085708, 0.10674122878525029),
    (5596.346005738908, 5594.131742829575, 0.17680155694063646),
    (8719.122213887202, 8710.800444090191, 0.2747118431038053),
];
/// The same for the axial modes.
const ROSS_AXIAL: [(f64, f64, f64); 2] = [
    (7830.449687091854, 7824.413202515812, 0.24685661696608172),
    (13840.384958728944, 13807.161031721233, 0.436143349850726),
];

/// [`reference_modes::lateral_modes_match`] at every speed of `reference`; the largest
/// relative differences over all of them.
#[allow(clippy::type_complexity)]
fn lateral_modes_match(
    rotor: &mut Rotor,
    reference: &[(f64, [(f64, f64, f64); 10]); 3],
    tol: [f64; 2],
) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    for (speed, modes) in reference {
        let e = reference_modes::lateral_modes_match(rotor, *speed, modes, tol);
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
    }
    worst
}

/// The imported elements carry ROSS's α, β and axial force, and the damped compressor's
/// lateral modes match ROSS's at rest, at 6000 rev/min and at 1000 rad/s: `run_modal` to 1e-8
/// (ω) and 1e-7 (log dec), and the exact eigenvalues of ROSS's matrices to 1e-9 and 1e-8
/// (whirl's Arnoldi residuals 1e-10 |λ|; observed ≤ 7.2e-11 and 1.4e-10).
#[test]
fn damped_compressor_modes_match_ross() {
    let mut rotor = damped_compressor(DofSet::Lateral);
    assert_eq!(rotor.elements().len(), 91);
    for (_, e) in rotor.elements() {
        assert_eq!((e.alpha, e.beta, e.axial_force), (2.0, 1e-5, -2e5));
    }
    let exact = lateral_modes_match(&mut rotor, &EXACT, [1e-9, 1e-8]);
    eprintln!(
        "against ROSS's exact eigenvalues (wn, wd, log dec): {:.1e} {:.1e} {:.1e}",
        exact[0], exact[1], exact[2]
    );
    let worst = lateral_modes_match(&mut rotor, &MODAL, [1e-8, 1e-7]);
    eprintln!(
        "largest relative differences (wn, wd, log dec): {:.1e} {:.1e} {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

/// With ROSS's 6 DOF per node the torsional and axial modes carry the proportional damping of
/// the bar and torsion-rod matrices (and the disks' inertia, which is why their ζ is not
/// α/2ω + βω/2): ω_n, ω_d to 1e-8 and log decrements to 1e-7 of ROSS's dense eigenvalues; the
/// lateral modes still match `run_modal` and ROSS's exact eigenvalues to 1e-8 and 1e-7 (on the
/// 336-DOF Arnoldi path whirl's own error reaches 3.8e-9 in ω and 1.1e-8 in log dec).
#[test]
fn damped_compressor_axial_and_torsional_modes_match_ross() {
    let mut rotor = damped_compressor(DofSet::LateralAxialTorsional);
    for speed in [0.0, 628.3185307179587] {
        let ours = modal(&mut rotor, speed, &ModalOptions { modes: 28 }).points;
        for (whirl, reference) in [
            (Whirl::Torsional, &ROSS_TORSIONAL[..]),
            (Whirl::Axial, &ROSS_AXIAL[..1]),
        ] {
            let found: Vec<_> = ours.iter().filter(|m| m.whirl == whirl).collect();
            assert!(found.len() >= reference.len(), "{speed}: {whirl:?}");
            for (m, &(wn, wd, ld)) in found.iter().zip(reference) {
                let e = [
                    rel(m.natural_frequency, wn),
                    rel(m.damped_frequency, wd),
                    rel(m.log_dec, ld),
                ];
                eprintln!(
                    "{speed:8.3} {whirl:?} wn {wn:.6}: rel {:.1e} {:.1e} {:.1e}",
                    e[0], e[1], e[2]
                );
                assert!(e[0] < 1e-8 && e[1] < 1e-8, "{speed}: {whirl:?} {m:?}");
                assert!(e[2] < 1e-7, "{speed}: {whirl:?} {m:?}");
            }
        }
    }
    lateral_modes_match(&mut rotor, &MODAL, [1e-8, 1e-7]);
    let w = lateral_modes_match(&mut rotor, &EXACT, [1e-8, 1e-7]);
    eprintln!(
        "6 DOF, lateral against ROSS's exact eigenvalues: {:.1e} {:.1e} {:.1e}",
        w[0], w[1], w[2]
    );
}

/// Classical damping, exact: a pinned–pinned steel shaft (x, y held at both ends by deleting
/// those DOFs: no bearing stiffness outside β K), at rest, gyroscopic and every other damping
/// off, with C = α M + β K, has per mode λ = −ζ ω ± i ω √(1 − ζ²), ζ_k = α / (2 ω_k) +
/// β ω_k / 2 with ω_k the undamped frequencies of (M, K) (Rayleigh 1877; Caughey 1960). β only,
/// α only and both, on the first 8 bending modes (ζ from 5e-4 to 0.37): the damped
/// eigenvalues of whirl's M, C, K agree to 1e-11 relative (a dense eigen-solver on a balanced
/// 120-state problem, rounding ~1e-16 ω_max / ω_k; observed ≤ 3e-13).
#[test]
fn proportional_damping_gives_the_classical_modal_damping_ratios() {
    let steel = Material {
        density: 7810.0,
        youngs_modulus: 211e9,
        shear_modulus: 81.2e9,
    };
    let n = 16;
    for (alpha, beta) in [(0.0, 2e-5), (40.0, 0.0), (15.0, 1e-5)] {
        let mut el = ShaftElement::new(1.0 / n as f64, 0.05, 0.02, steel);
        el.effects.gyroscopic = false;
        el.alpha = alpha;
        el.beta = beta;
        let r = Rotor::new(vec![el; n], vec![], vec![]).unwrap();
        let keep: Vec<usize> = (0..r.ndof())
            .filter(|&i| !((i / 4 == 0 || i / 4 == n) && i % 4 < 2))
            .collect();
        let sub = |a: &faer::Mat<f64>| {
            nalgebra::DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])])
        };
        let (m, c, k) = (sub(r.mass()), sub(r.damping()), sub(r.stiffness()));
        // Undamped ω_k² and modes V from the symmetric problem A = L⁻¹ K L⁻ᵀ (M = L Lᵀ).
        let l = m.clone().cholesky().unwrap().l();
        let li = l.try_inverse().unwrap();
        let sym = |x: &nalgebra::DMatrix<f64>| {
            let y = &li * x * li.transpose();
            (&y + y.transpose()) * 0.5
        };
        let eig = sym(&k).symmetric_eigen();
        let mut w2: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        w2.sort_by(|a, b| a.total_cmp(b));
        // Damped eigenvalues of the balanced first-order form of M q̈ + C q̇ + K q = 0 in
        // y = (A^½ Lᵀ q, Lᵀ q̇): [0, A^½; −A^½, −L⁻¹ C L⁻ᵀ], whose norm is ω_max (not ω_max², as
        // the plain [0, I; −M⁻¹K, −M⁻¹C], which loses ~1e-6 on the lowest modes to rounding).
        let nk = keep.len();
        let root = &eig.eigenvectors
            * nalgebra::DMatrix::from_diagonal(&eig.eigenvalues.map(f64::sqrt))
            * eig.eigenvectors.transpose();
        let mut s = nalgebra::DMatrix::<f64>::zeros(2 * nk, 2 * nk);
        s.view_mut((0, nk), (nk, nk)).copy_from(&root);
        s.view_mut((nk, 0), (nk, nk)).copy_from(&(-&root));
        s.view_mut((nk, nk), (nk, nk)).copy_from(&(-sym(&c)));
        let lam = s.complex_eigenvalues();
        for j in 0..8 {
            // Each bending frequency twice (x–z and y–z planes).
            let w = w2[2 * j].sqrt();
            let zeta = alpha / (2.0 * w) + beta * w / 2.0;
            let want = nalgebra::Complex::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
            let got = lam
                .iter()
                .min_by(|a, b| (*a - want).norm().total_cmp(&(*b - want).norm()))
                .unwrap();
            let e = (got - want).norm() / want.norm();
            eprintln!("α {alpha} β {beta}: ω {w:10.3} ζ {zeta:.4}: rel {e:.1e}");
            assert!(e < 1e-11, "mode {j}: {got} vs {want}");
        }
    }
}

/// What the ROSS import still refuses at the element's key: negative α or β, a non-finite
/// torque (exit 2 at the key).
#[test]
fn negative_damping_and_non_finite_torque_are_rejected_at_their_key() {
    let path = format!(
        "{}/tests/data/ross/compressor_damped.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    let header = "[\"ShaftElement_ShaftElement 5\"]";
    let h = text.find(header).unwrap();
    for (key, value, what) in [
        ("torque", "inf", "finite"),
        ("alpha", "-1.0", "negative"),
        ("beta", "-1e-5", "negative"),
    ] {
        let from = h + text[h..].find(&format!("\n{key} = ")).unwrap() + 1;
        let to = from + text[from..].find('\n').unwrap();
        let bad = format!("{}{key} = {value}{}", &text[..from], &text[to..]);
        let line = text[..from].matches('\n').count() + 1;
        let e = load("c.toml", &bad).expect_err(key);
        let msg = e.to_string();
        assert_eq!(e.line, line, "{msg}");
        assert!(
            msg.contains("ShaftElement 5") && msg.contains(&format!("`{key}`")),
            "{msg}"
        );
        assert!(msg.contains(what), "{msg}");
    }
}

fn study(section: &str) -> String {
    support::rotor_study(section, 2)
}

/// Study files: `alpha` [1/s] and `beta` [s] of a `shaft[i]` section reach every element of
/// the section (and add α M + β K to the rotor's C, nothing to K).
#[test]
fn study_sections_take_alpha_and_beta() {
    let text =
        study("{ length = 0.5, outer_diameter = 0.05, elements = 2, alpha = 3.0, beta = 2e-5 }");
    let s = whirl::study::resolve("s.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let whirl::study::dynamics::Model::Rotor(model) = &s.model else {
        panic!("not a rotor");
    };
    let r = &model.rotor;
    assert!(r
        .elements()
        .iter()
        .all(|(_, e)| (e.alpha, e.beta) == (3.0, 2e-5)));
    let plain = study("{ length = 0.5, outer_diameter = 0.05, elements = 2 }");
    let p = whirl::study::resolve("p.toml", &plain).unwrap();
    let whirl::study::dynamics::Model::Rotor(pm) = &p.model else {
        panic!("not a rotor");
    };
    let (c, k) = r.matrices_at(0.0);
    let (c0, k0) = pm.rotor.matrices_at(0.0);
    for i in 0..r.ndof() {
        for j in 0..r.ndof() {
            let want = c0[(i, j)] + 3.0 * r.mass()[(i, j)] + 2e-5 * (k0[(i, j)] - bearing(i, j));
            assert!(
                (c[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "C ({i}, {j})"
            );
            assert_eq!(k[(i, j)], k0[(i, j)]);
        }
    }
}

/// The bearings' stiffness in the test rotor of [`study`] (1e8 N/m on x, y of nodes 0 and 2).
fn bearing(i: usize, j: usize) -> f64 {
    if i == j && (i / 4 == 0 || i / 4 == 2) && i % 4 < 2 {
        1e8
    } else {
        0.0
    }
}

/// Bad `alpha`, `beta` in a study file exit 2 at the key's line:col.
#[test]
fn bad_alpha_and_beta_are_rejected_at_their_key() {
    support::assert_rejected(&[
        (
            study("{ length = 0.5, outer_diameter = 0.05, alpha = -1.0 }"),
            "5:58",
            "expected a mass-proportional damping factor α ≥ 0 [1/s], found -1",
        ),
        (
            study("{ length = 0.5, outer_diameter = 0.05, beta = -1e-5 }"),
            "5:57",
            "expected a stiffness-proportional damping factor β ≥ 0 [s]",
        ),
        (
            study("{ length = 0.5, outer_diameter = 0.05, beta = nan }"),
            "5:57",
            "finite",
        ),
        (
            study(
                "{ length = 0.5, outer_diameter = 0.05, alpha = 1.0, \
                 principal_second_moments = [3e-7, 2e-7] }",
            ),
            "5:58",
            "no proportional damping on an asymmetric section",
        ),
    ]);
}
