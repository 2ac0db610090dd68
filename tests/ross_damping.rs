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
//! Rotor-level damping (`[parameters]` `alpha`, `beta`): `tests/data/ross/
//! compressor_rotor_damped.toml` is the compressor with `torque = 2e5` [N·m] and
//! `axial_force = -2e5` [N] on all 91 shaft elements (element `alpha`, `beta` 0) and
//! `[parameters] alpha = 2.0, beta = 1e-05` (made by `/work/refs/make_compressor_torque.py`).
//! ROSS 3.0.0 computed with `/work/refs/ross_torque.py` (raw output
//! `/work/refs/ross_torque.json`) `run_modal` and the dense eigenvalues of its state matrix at
//! 0 and 628.3185307179587 rad/s ([`ROTOR_MODAL`], [`ROTOR_EXACT`], [`ROTOR_TORSIONAL_AXIAL`]),
//! and checked: ROSS's C₀ is α M₀ + β K₀ to 1.9e-16 relative with K₀ the sum of the shaft,
//! disk and point-mass `K()` (the torque and axial-force terms included, no bearings);
//! `default_damping_ratio = 0.05` alone leaves C₀ = 0 (it acts only with
//! `modal_damping_ratio`); element `alpha` with rotor-level `alpha` warns ("More than one type
//! of damping was provided…") and C₀ is the rotor-level α M₀ alone (difference 3.6e-15).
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
use reference_modes::lateral_modes_match_at;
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

/// ROSS 3.0.0 `run_modal(speed, num_modes=24)` on the compressor with rotor-level α, β (and
/// torque, axial force), the lateral modes of the first 12: (speed, [(wn, wd, log_dec)]).
#[allow(clippy::type_complexity)]
const ROTOR_MODAL: [(f64, [(f64, f64, f64); 10]); 2] = [
    (
        0.0,
        [
            (1029.8642107998692, 1010.174127244678, 1.2465984178501517), // Backward
            (1056.1317655955186, 1037.5060831745648, 1.1959033814564881), // Forward
            (2220.2637870425174, 2207.079396514752, 0.6878021590813588), // Forward
            (2242.7534345698896, 2227.2828084048506, 0.7418463625587383), // Backward
            (3354.7999695436147, 3307.7870911198233, 1.0630952801258284), // Mixed
            (3415.6155004855905, 3365.775647869178, 1.0852816917193222), // Backward
            (4888.549351430105, 4636.355657482937, 2.1003930030370386),  // Backward
            (5084.2096223634435, 4791.339090630355, 2.2301877005165),    // Forward
            (6854.703916072446, 6171.446734290212, 3.037337375670808),   // Mixed
            (7553.82982284341, 6526.652762612689, 3.6611775159817372),   // Mixed
        ],
    ),
    (
        628.3185307179587,
        [
            (1906.542019951716, 973.7050425673053, 10.57718735091132), // Mixed
            (1844.4316994133437, 977.4403548614878, 10.05461956970173), // Backward
            (1025.6296950523574, 990.3470957316332, 1.6920589380571425), // Backward
            (1044.6806542975219, 1032.9889018250888, 0.948008556035948), // Forward
            (1917.79926971618, 1278.9012863969388, 7.02117149672356),  // Backward
            (2006.0086609412765, 1314.6499883584681, 7.241583639024661), // Forward
            (2219.8804601377283, 2200.005904089668, 0.8464675077099272), // Backward
            (2264.8160637475326, 2249.6250137831767, 0.7314179706998806), // Forward
            (3701.6890058156314, 3632.3401416680786, 1.233628374857947), // Backward
            (3826.505068653602, 3761.490349010752, 1.1732465708077513), // Forward
        ],
    ),
];

/// The same modes from the dense eigenvalues of ROSS 3.0.0's state matrix (its M, K(Ω),
/// C(Ω) = C₀ + C_b(Ω), G).
#[allow(clippy::type_complexity)]
const ROTOR_EXACT: [(f64, [(f64, f64, f64); 10]); 2] = [
    (
        0.0,
        [
            (1029.864210731032, 1010.1741271846454, 1.2465984176061529), // rel to run_modal 6.7e-11
            (1056.1317655371545, 1037.5060831181888, 1.195903381424874), // rel to run_modal 5.5e-11
            (2220.2637878403525, 2207.0793973568284, 0.6878021577923347), // rel to run_modal 3.6e-10
            (2242.7534348317445, 2227.282808611963, 0.7418463638411722), // rel to run_modal 1.2e-10
            (3354.799972528372, 3307.7870940658922, 1.0630952800895803), // rel to run_modal 8.9e-10
            (3415.615499598295, 3365.775646637072, 1.0852816957012077),  // rel to run_modal 2.6e-10
            (4888.549350918793, 4636.35566094616, 2.1003929852426335),   // rel to run_modal 1.0e-10
            (5084.20961512411, 4791.339074301591, 2.2301877400634127),   // rel to run_modal 1.4e-09
            (6854.7039138661785, 6171.446732016939, 3.037337376416301),  // rel to run_modal 3.2e-10
            (7553.829803881171, 6526.6527707555315, 3.6611774617018695), // rel to run_modal 2.5e-09
        ],
    ),
    (
        628.3185307179587,
        [
            (1906.5420197810236, 973.7050428998591, 10.577187344742967), // rel to run_modal 9.0e-11
            (1844.4316992065774, 977.4403547846465, 10.054619569233541), // rel to run_modal 1.1e-10
            (1025.6296950523551, 990.347095731041, 1.6920589380720488),  // rel to run_modal 2.2e-15
            (1044.6806542967856, 1032.9889018246054, 0.9480085560258705), // rel to run_modal 7.0e-13
            (1917.7992697225238, 1278.901286503233, 7.021171495714498), // rel to run_modal 3.3e-12
            (2006.008660978847, 1314.6499882844366, 7.241583639977178), // rel to run_modal 1.9e-11
            (2219.8804600518847, 2200.005903987748, 0.8464675080735136), // rel to run_modal 3.9e-11
            (2264.8160638238846, 2249.6250138657283, 0.7314179705366631), // rel to run_modal 3.4e-11
            (3701.6890081070105, 3632.3401438319024, 1.23362837563228), // rel to run_modal 6.2e-10
            (3826.5050702447625, 3761.4903506317924, 1.173246570280863), // rel to run_modal 4.2e-10
        ],
    ),
];

/// ROSS 3.0.0's torsional and axial modes of the rotor-level damped compressor (dense
/// eigenvalues; the same at 0 and 628.32 rad/s to 1e-12): (whirl, wn, wd, log_dec). Their log
/// decrements differ from the element-level case ([`ROSS_TORSIONAL`]: 0.106741 against
/// 0.106858 at 3341 rad/s) because ROSS's M₀ includes the disks, whose polar inertia then
/// carries α Ip on θz.
const ROTOR_TORSIONAL_AXIAL: [(Whirl, f64, f64, f64); 4] = [
    (
        Whirl::Torsional,
        3341.041265771137,
        3340.5581939541325,
        0.10685796416800988,
    ),
    (
        Whirl::Torsional,
        5596.3460096495355,
        5594.126592773154,
        0.17700732319712836,
    ),
    (
        Whirl::Axial,
        7830.449684297856,
        7824.406493755457,
        0.24699385497318527,
    ),
    (
        Whirl::Torsional,
        8719.122230096973,
        8710.788911904265,
        0.2749026635113513,
    ),
];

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
    let exact = lateral_modes_match_at(&mut rotor, &EXACT, [1e-9, 1e-8]);
    eprintln!(
        "against ROSS's exact eigenvalues (wn, wd, log dec): {:.1e} {:.1e} {:.1e}",
        exact[0], exact[1], exact[2]
    );
    let worst = lateral_modes_match_at(&mut rotor, &MODAL, [1e-8, 1e-7]);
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
    lateral_modes_match_at(&mut rotor, &MODAL, [1e-8, 1e-7]);
    let w = lateral_modes_match_at(&mut rotor, &EXACT, [1e-8, 1e-7]);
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
        let worst = classical_damping_error(&r, &keep, alpha, beta);
        assert!(worst < 1e-11);
    }
}

/// The largest relative distance, over the first 8 bending modes of `r` restricted to the DOFs
/// `keep` (at its current speed), between the damped eigenvalues of its M, C, K and the
/// classical λ = −ζ ω ± i ω √(1 − ζ²), ζ = α / (2ω) + β ω / 2, of the undamped ω_k of (M, K).
fn classical_damping_error(r: &Rotor, keep: &[usize], alpha: f64, beta: f64) -> f64 {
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
    let mut worst = 0.0f64;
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
        worst = worst.max(e);
    }
    worst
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

fn rotor_damped_compressor(dofs: DofSet) -> Rotor {
    let path = format!(
        "{}/tests/data/ross/compressor_rotor_damped.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    load_with(&path, &text, dofs).unwrap_or_else(|e| panic!("{e}"))
}

/// Rotor-level `[parameters]` α, β: the imported rotor's C is C_b(Ω) + α M₀ + β K₀ (M₀, K₀
/// without bearings, K₀ with the torque and axial-force terms; checked entry by entry against
/// the same file without `[parameters]` damping, dense and sparse), and its lateral modes match ROSS 3.0.0 at
/// rest and at 6000 rev/min: `run_modal` to 1e-8 (ω) and 1e-7 (log dec), the exact
/// eigenvalues of ROSS's matrices to 1e-9 and 1e-8 (as [`damped_compressor_modes_match_ross`]).
#[test]
fn rotor_level_damping_of_the_compressor_matches_ross() {
    let mut rotor = rotor_damped_compressor(DofSet::Lateral);
    for (_, e) in rotor.elements() {
        assert_eq!((e.alpha, e.beta), (0.0, 0.0));
        assert_eq!((e.torque, e.axial_force), (2e5, -2e5));
    }
    let path = format!(
        "{}/tests/data/ross/compressor_rotor_damped.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let plain = load("p.toml", &text.replace("alpha = 2.0\nbeta = 1e-05\n", "")).unwrap();
    let free = Rotor::with_element_nodes(rotor.elements().to_vec(), rotor.disks().to_vec(), vec![])
        .unwrap();
    let (_, k0) = free.matrices_at(0.0);
    for speed in [0.0, 628.3185307179587] {
        let (c, k) = rotor.matrices_at(speed);
        let (cp, kp) = plain.matrices_at(speed);
        // The sparse path (large rotors) carries C₀ too.
        let sparse = rotor.sparse_matrices_at(speed).damping.to_dense();
        for i in 0..rotor.ndof() {
            for j in 0..rotor.ndof() {
                let want = cp[(i, j)] + 2.0 * free.mass()[(i, j)] + 1e-5 * k0[(i, j)];
                for (what, got) in [("C", c[(i, j)]), ("sparse C", sparse[(i, j)])] {
                    assert!(
                        (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                        "{what} ({i}, {j})"
                    );
                }
                assert_eq!(k[(i, j)], kp[(i, j)]);
            }
        }
    }
    let exact = lateral_modes_match_at(&mut rotor, &ROTOR_EXACT, [1e-9, 1e-8]);
    eprintln!(
        "rotor-level damping, against ROSS's exact eigenvalues (wn, wd, log dec): {:.1e} {:.1e} \
         {:.1e}",
        exact[0], exact[1], exact[2]
    );
    let worst = lateral_modes_match_at(&mut rotor, &ROTOR_MODAL, [1e-8, 1e-7]);
    eprintln!(
        "rotor-level damping, against ROSS's run_modal (wn, wd, log dec): {:.1e} {:.1e} {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

/// With 6 DOF per node the rotor-level C₀ damps the torsional and axial modes too (α M₀ + β K₀
/// on z and θz, M₀ with the disks' mass and polar inertia): ω_n, ω_d to 1e-8 and log
/// decrements to 1e-7 of ROSS's dense eigenvalues at 0 and 628.32 rad/s; the lateral modes
/// still match ROSS's exact eigenvalues (1e-8, 1e-7 on the 336-DOF path).
#[test]
fn rotor_level_damping_with_axial_and_torsional_dofs_matches_ross() {
    let mut rotor = rotor_damped_compressor(DofSet::LateralAxialTorsional);
    for speed in [0.0, 628.3185307179587] {
        let ours = modal(&mut rotor, speed, &ModalOptions { modes: 28 }).points;
        for (whirl, wn, wd, ld) in ROTOR_TORSIONAL_AXIAL {
            let m = ours
                .iter()
                .filter(|m| m.whirl == whirl)
                .min_by(|a, b| {
                    rel(a.natural_frequency, wn).total_cmp(&rel(b.natural_frequency, wn))
                })
                .unwrap_or_else(|| panic!("{speed}: no {whirl:?} mode"));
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
    let w = lateral_modes_match_at(&mut rotor, &ROTOR_EXACT, [1e-8, 1e-7]);
    eprintln!(
        "6 DOF, rotor-level damping, lateral against ROSS's exact eigenvalues: {:.1e} {:.1e} \
         {:.1e}",
        w[0], w[1], w[2]
    );
}

/// A ROSS file of a uniform steel shaft (16 elements, 1 m, 50/20 mm, gyroscopic off, no
/// bearings) with `[parameters]` α, β.
fn ross_shaft(alpha: f64, beta: f64) -> String {
    let mut t =
        format!("ross_version = \"3.0.0\"\n\n[parameters]\nalpha = {alpha:?}\nbeta = {beta:?}\n");
    for i in 0..16 {
        t += &format!(
            "\n[\"ShaftElement_ShaftElement {i}\"]\nL = 0.0625\nidl = 0.02\nodl = 0.05\n\
             idr = 0.02\nodr = 0.05\nn = {i}\naxial_force = 0\ntorque = 0\n\
             shear_effects = true\nrotary_inertia = true\ngyroscopic = false\n\
             shear_method_calc = \"cowper\"\nalpha = 0.0\nbeta = 0.0\n\n\
             [\"ShaftElement_ShaftElement {i}\".material]\nrho = 7810.0\nE = 211e9\n\
             G_s = 81.2e9\n"
        );
    }
    t
}

/// Rotor-level proportional damping is classical: the shaft of [`ross_shaft`] imported with
/// `[parameters]` α, β, pinned–pinned (x, y held at both ends by deleting those DOFs, so no
/// bearing stiffness is missing from β K₀), at rest, has λ = −ζ ω ± i ω √(1 − ζ²) with ζ_k =
/// α / (2 ω_k) + β ω_k / 2 (Rayleigh 1877; Caughey 1960) on its first 8 bending modes, for β
/// only, α only and both: to 1e-11 relative, as the element-level test
/// [`proportional_damping_gives_the_classical_modal_damping_ratios`] (same balanced dense
/// eigen-solve; observed ≤ 3e-13).
#[test]
fn rotor_level_damping_gives_the_classical_modal_damping_ratios() {
    for (alpha, beta) in [(0.0, 2e-5), (40.0, 0.0), (15.0, 1e-5)] {
        let r = load("shaft.toml", &ross_shaft(alpha, beta)).unwrap_or_else(|e| panic!("{e}"));
        let n = 16;
        let keep: Vec<usize> = (0..r.ndof())
            .filter(|&i| !((i / 4 == 0 || i / 4 == n) && i % 4 < 2))
            .collect();
        let worst = classical_damping_error(&r, &keep, alpha, beta);
        eprintln!("rotor-level α {alpha} β {beta}: largest rel {worst:.1e}");
        assert!(worst < 1e-11);
    }
}

/// Both levels at once, and what ROSS 3.0.0 would not apply, are refused at `[parameters]`:
/// rotor-level α with the elements' own α, β (ROSS keeps the rotor level only, with a
/// warning), `default_damping_ratio` alone (no effect in ROSS), `modal_damping_ratio`, a
/// negative rotor-level β, a non-finite α.
#[test]
fn ambiguous_or_ineffective_rotor_level_damping_is_rejected_at_its_key() {
    let path = format!(
        "{}/tests/data/ross/compressor_damped.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let damped = std::fs::read_to_string(path).unwrap();
    let shaft = ross_shaft(0.0, 0.0);
    for (text, key, what) in [
        (&damped, "alpha = 1.0", "ignores the elements' damping"),
        (
            &shaft,
            "default_damping_ratio = 0.02",
            "no effect in ROSS 3.0.0",
        ),
        (&shaft, "modal_damping_ratio = [0.01]", "modal damping"),
        (&shaft, "beta = -1e-6", "negative"),
        (&shaft, "alpha = nan", "finite"),
    ] {
        let name = key.split(" = ").next().unwrap();
        // Replace the key where it exists, else add it under [parameters].
        let existing = format!("\n{name} = ");
        let bad = match text.find(&existing) {
            Some(at) if text[..at].rfind('[') == text.find("[parameters]") => {
                let from = at + 1;
                let to = from + text[from..].find('\n').unwrap();
                format!("{}{key}{}", &text[..from], &text[to..])
            }
            _ => text.replace("[parameters]\n", &format!("[parameters]\n{key}\n")),
        };
        let e = load("c.toml", &bad).expect_err(key);
        let msg = e.to_string();
        let line = bad[..bad.find(key).unwrap()].matches('\n').count() + 1;
        assert_eq!(e.line, line, "{msg}");
        assert!(msg.contains(&format!("[parameters] `{name}`")), "{msg}");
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
