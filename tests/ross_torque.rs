//! A shaft element's constant torque (ROSS `torque`, [`ShaftElement::torque_stiffness`]),
//! imported from a ROSS file and checked against ROSS 3.0.0 itself, and against Greenhill's
//! critical torque of a pinned–pinned shaft.
//!
//! # Reference
//!
//! `tests/data/ross/compressor_torque.toml` is ROSS's compressor example
//! (`compressor_example.toml`) with `torque = 200000.0` [N·m] on all 91 shaft elements (sleeves
//! included; made by `/work/refs/make_compressor_torque.py`, see tests/data/ross/README.md).
//! The torque moves the lowest lateral frequencies by about 0.5 % (1048.746 → 1043.201 and
//! 1063.696 → 1069.306 rad/s at rest: it splits each pair), far above the 1e-8 agreement checked.
//! ROSS 3.0.0 (`ross-rotordynamics` from PyPI, Python 3.12, numpy 2.5.5) computed, once, with
//! `/work/refs/ross_torque.py` (raw output `/work/refs/ross_torque.json`), for
//! `rotor = ross.Rotor.load(file)` at 0 and 628.3185307179587 rad/s:
//! - `rotor.run_modal(speed, num_modes=24)`: `wn`, `wd`, `log_dec` of the first 12 modes, the
//!   lateral ones (whirl direction not "None") in [`MODAL`];
//! - the dense eigenvalues (`scipy.linalg.eig`) of the state matrix of ROSS's own `rotor.M`,
//!   `rotor.K(speed)`, `rotor.C(speed)`, `rotor.G()` — the K with ROSS's non-symmetric `Ktq`
//!   terms — for the same modes in [`EXACT`] (nearest in ω_n, ω_d to each `run_modal` mode;
//!   they differ from `run_modal` by up to 5.7e-9 relative, ARPACK's scatter).
//!
//! # Tolerances
//!
//! Both codes build the same matrices, so what remains is eigen-solver round-off, as in
//! tests/ross_damping.rs: `run_modal` to 1e-8 in ω and 1e-7 in log dec (ARPACK's own scatter
//! is 6e-9), the exact eigenvalues to 1e-9 and 1e-8 (whirl's Arnoldi stops at Ritz residuals
//! 1e-10 |λ|; log decrements are differences of nearly equal quantities).

mod reference_modes;
use reference_modes::lateral_modes_match_at;

use whirl::fe::ross::load_with;
use whirl::fe::{DofSet, Material, Rotor, ShaftEffects, ShaftElement};
use whirl::modal::{modal, ModalOptions, Whirl};
use whirl::system::SecondOrderSystem;

fn torqued_compressor(dofs: DofSet) -> Rotor {
    let path = format!(
        "{}/tests/data/ross/compressor_torque.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    load_with(&path, &text, dofs).unwrap_or_else(|e| panic!("{e}"))
}

/// ROSS 3.0.0 `run_modal(speed, num_modes=24)` on the torqued compressor, the lateral modes of
/// the first 12: (speed, [(wn, wd, log_dec)]).
#[allow(clippy::type_complexity)]
const MODAL: [(f64, [(f64, f64, f64); 10]); 2] = [
    (
        0.0,
        [
            (1043.2007721483403, 1024.0945879699775, 1.2193490443333317), // Backward
            (1069.3062505821463, 1051.084297444236, 1.1750266396338145),  // Forward
            (2240.0125575103034, 2229.382020285028, 0.6143237834351276),  // Forward
            (2261.9208122945797, 2249.3168643932718, 0.666086118637297),  // Backward
            (3391.0310186365323, 3353.854561069021, 0.9381168540184033),  // Mixed
            (3451.873239777182, 3412.862719169948, 0.952716837912273),    // Backward
            (4972.483720481475, 4759.786486244628, 1.8992423997196743),   // Backward
            (5178.680060111926, 4933.23105499606, 2.0065300649368485),    // Forward
            (7179.191369723485, 6591.358305945052, 2.712111817274511),    // Mixed
            (8082.260039129577, 7281.097294174347, 3.027516180028637),    // Mixed
        ],
    ),
    (
        628.3185307179587,
        [
            (1903.5451884076645, 979.5523185025494, 10.469265333525797), // Mixed
            (1842.9219154495995, 983.2896632547213, 9.95994822750466),   // Backward
            (1038.0031219528867, 1003.2763260059503, 1.6674118859609763), // Backward
            (1056.80498478444, 1045.1491311319924, 0.9409905526083688),  // Forward
            (1914.1463049743732, 1278.4866582499585, 7.001167786285305), // Backward
            (1998.9722913027742, 1311.700041183864, 7.225498917312298),  // Forward
            (2238.0839199881716, 2221.740329334028, 0.7635178246956428), // Backward
            (2284.313638089811, 2272.0602796886856, 0.6534272857958837), // Forward
            (3719.9353600411955, 3666.434753532254, 1.0772854466333786), // Backward
            (3843.80817493784, 3794.0241713219575, 1.021197505580008),   // Forward
        ],
    ),
];

/// The same modes from the dense eigenvalues of ROSS 3.0.0's state matrix (its M, K(Ω) with
/// the torque terms, C(Ω), G; `scipy.linalg.eig`): exact to rounding.
#[allow(clippy::type_complexity)]
const EXACT: [(f64, [(f64, f64, f64); 10]); 2] = [
    (
        0.0,
        [
            (1043.2007721145028, 1024.0945879339208, 1.2193490444264725), // rel to run_modal 3.2e-11
            (1069.3062505141372, 1051.0842973691647, 1.1750266399057945), // rel to run_modal 6.4e-11
            (2240.0125564053005, 2229.3820191984732, 0.6143237830508802), // rel to run_modal 4.9e-10
            (2261.920811449465, 2249.3168635907987, 0.6660861176265356), // rel to run_modal 3.7e-10
            (3391.0310217407814, 3353.8545635888368, 0.9381168610785254), // rel to run_modal 9.2e-10
            (3451.8732428936946, 3412.8627223571402, 0.9527168365969051), // rel to run_modal 9.0e-10
            (4972.48372797764, 4759.786494113636, 1.8992423964144263), // rel to run_modal 1.5e-09
            (5178.680062738432, 4933.231062190827, 2.0065300443122784), // rel to run_modal 5.1e-10
            (7179.191383401204, 6591.358318888532, 2.712111816264044), // rel to run_modal 1.9e-09
            (8082.260085036949, 7281.097316251478, 3.0275162225734755), // rel to run_modal 5.7e-09
        ],
    ),
    (
        628.3185307179587,
        [
            (1903.5451884964891, 979.5523188057937, 10.469265329781894), // rel to run_modal 4.7e-11
            (1842.9219154120274, 983.2896631460753, 9.959948228759256),  // rel to run_modal 2.0e-11
            (1038.0031219606908, 1003.2763260142971, 1.6674118859406837), // rel to run_modal 7.5e-12
            (1056.8049847912455, 1045.1491311387936, 0.9409905526054633), // rel to run_modal 6.4e-12
            (1914.1463048345977, 1278.4866583685439, 7.001167784189886), // rel to run_modal 7.3e-11
            (1998.9722912865539, 1311.7000407964351, 7.225498920957282), // rel to run_modal 8.1e-12
            (2238.083919807687, 2221.7403290887833, 0.7635178262561715), // rel to run_modal 8.1e-11
            (2284.3136383747824, 2272.0602800082424, 0.6534272848251781), // rel to run_modal 1.2e-10
            (3719.9353612542823, 3666.4347545717205, 1.0772854482402323), // rel to run_modal 3.3e-10
            (3843.808173724879, 3794.02417043948, 1.021197502287929), // rel to run_modal 3.2e-10
        ],
    ),
];

/// ROSS 3.0.0's torsional (3341.04, 5596.35, 8719.12 rad/s) and axial (7830.45 rad/s) modes of
/// the torqued compressor, dense eigenvalues at 0 and 628.32 rad/s: ω_n the same as without
/// torque to ≤ 7e-11 (the `Ktq` terms couple lateral DOFs only), undamped.
const ROSS_TORSIONAL_AXIAL: [(Whirl, f64); 4] = [
    (Whirl::Torsional, 3341.0412657715137),
    (Whirl::Torsional, 5596.346009650381),
    (Whirl::Axial, 7830.449684295284),
    (Whirl::Torsional, 8719.122230096547),
];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The imported elements carry ROSS's torque, and the torqued compressor's lateral modes match
/// ROSS's at rest and at 6000 rev/min: `run_modal` to 1e-8 (ω) and 1e-7 (log dec), the exact
/// eigenvalues of ROSS's matrices to 1e-9 and 1e-8.
#[test]
fn torqued_compressor_modes_match_ross() {
    let mut rotor = torqued_compressor(DofSet::Lateral);
    assert_eq!(rotor.elements().len(), 91);
    assert!(rotor.elements().iter().all(|(_, e)| e.torque == 2e5));
    // The bearing-free K is not symmetric: ±T/2 between θx and θy where a torqued span ends
    // (max |K − Kᵀ| = 4e5 where two sleeves end at one node), as ROSS's K0 (`checks` in the
    // JSON: 400000.0).
    let free = Rotor::with_element_nodes(rotor.elements().to_vec(), rotor.disks().to_vec(), vec![])
        .unwrap();
    let (_, k) = free.matrices_at(0.0);
    let skew = (0..k.nrows())
        .flat_map(|i| (0..k.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| (k[(i, j)] - k[(j, i)]).abs())
        .fold(0.0, f64::max);
    assert!((skew - 4e5).abs() < 1e-6, "{skew}");
    let exact = lateral_modes_match_at(&mut rotor, &EXACT, [1e-9, 1e-8]);
    eprintln!(
        "against ROSS's exact eigenvalues (wn, wd, log dec): {:.1e} {:.1e} {:.1e}",
        exact[0], exact[1], exact[2]
    );
    let worst = lateral_modes_match_at(&mut rotor, &MODAL, [1e-8, 1e-7]);
    eprintln!(
        "against ROSS's run_modal (wn, wd, log dec): {:.1e} {:.1e} {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

/// With ROSS's 6 DOF per node the torque leaves the torsional and axial modes where they were
/// (to 1e-8 of ROSS's dense eigenvalues) and the lateral modes still match ROSS (1e-8, 1e-7).
#[test]
fn torqued_compressor_with_axial_and_torsional_dofs_matches_ross() {
    let mut rotor = torqued_compressor(DofSet::LateralAxialTorsional);
    for speed in [0.0, 628.3185307179587] {
        let ours = modal(&mut rotor, speed, &ModalOptions { modes: 28 }).points;
        for (kind, wn) in ROSS_TORSIONAL_AXIAL {
            let m = ours
                .iter()
                .filter(|m| m.whirl == kind)
                .min_by(|a, b| {
                    rel(a.natural_frequency, wn).total_cmp(&rel(b.natural_frequency, wn))
                })
                .unwrap_or_else(|| panic!("{speed}: no {kind:?} mode"));
            let e = rel(m.natural_frequency, wn);
            eprintln!("{speed:8.3} {kind:?} {wn:.6}: rel {e:.1e}");
            assert!(e < 1e-8, "{speed}: {kind:?} {m:?}");
        }
    }
    let w = lateral_modes_match_at(&mut rotor, &EXACT, [1e-8, 1e-7]);
    eprintln!(
        "6 DOF, lateral against ROSS's exact eigenvalues: {:.1e} {:.1e} {:.1e}",
        w[0], w[1], w[2]
    );
}

/// Greenhill's critical torque, independent of ROSS: a pinned–pinned Euler–Bernoulli shaft
/// (x, y held at both ends by deleting those DOFs; rotations free) under a constant torque T
/// has a non-trivial static equilibrium first at T_cr = 2π E I / L, the n-th at 2πn E I / L
/// (Greenhill 1883; Timoshenko & Gere, *Theory of Elastic Stability*, 1961, §2.15:
/// (P / EI) + (T / 2EI)² = (π / L)² at P = 0; Ziegler, *Principles of Structural Stability*,
/// 1968, for which torque models the static criterion applies). whirl's K(T) = K + T K_T is
/// singular at T = 1/μ for the eigenvalues μ of −K⁻¹ K_T (K_T of T = 1 N·m): the two lowest
/// |T| (each a ± pair, ×2 planes) converge to 2π E I / L and 4π E I / L as O(h⁴): the order
/// between successive halvings of 8…64 elements is 3.88 to 4.00 (asserted in [3.85, 4.1];
/// 4 elements are pre-asymptotic, 3.77 on the second torque), and the 64-element T₁ is within
/// 2e-7 of T_cr (observed 1.29e-7). ROSS's `Ktq` model gives the same values (checked with
/// ROSS 3.0.0's own element matrices by `/work/refs/ross_greenhill.py`: T₁ / T_cr = 1.000510,
/// 1.0000327, 1.0000021, 1.00000013 for 8, 16, 32, 64 elements).
#[test]
fn torque_stiffness_gives_greenhills_critical_torque() {
    let steel = Material {
        density: 7810.0,
        youngs_modulus: 211e9,
        shear_modulus: 81.2e9,
    };
    let (len, d): (f64, f64) = (1.0, 0.02);
    let ei = steel.youngs_modulus * std::f64::consts::PI * d.powi(4) / 64.0;
    let t_cr = 2.0 * std::f64::consts::PI * ei / len;
    let mut errors = Vec::new();
    for n in [8usize, 16, 32, 64] {
        let element = |torque: f64| {
            let mut e = ShaftElement::new(len / n as f64, d, 0.0, steel);
            e.effects = ShaftEffects {
                shear: false,
                rotary_inertia: false,
                gyroscopic: false,
            };
            e.torque = torque;
            e
        };
        let k0 = Rotor::new(vec![element(0.0); n], vec![], vec![]).unwrap();
        let k1 = Rotor::new(vec![element(1.0); n], vec![], vec![]).unwrap();
        let keep: Vec<usize> = (0..k0.ndof())
            .filter(|&i| !((i / 4 == 0 || i / 4 == n) && i % 4 < 2))
            .collect();
        let sub = |a: &faer::Mat<f64>, b: Option<&faer::Mat<f64>>| {
            nalgebra::DMatrix::from_fn(keep.len(), keep.len(), |i, j| {
                a[(keep[i], keep[j])] - b.map_or(0.0, |b| b[(keep[i], keep[j])])
            })
        };
        let kb = sub(k0.stiffness(), None);
        let kt = sub(k1.stiffness(), Some(k0.stiffness()));
        let a = -kb.lu().solve(&kt).unwrap();
        let mut t: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .filter(|mu| mu.norm() > 1e-6 / t_cr)
            .map(|mu| {
                assert!(
                    mu.im.abs() <= 1e-6 * mu.norm(),
                    "complex critical torque {mu}"
                );
                1.0 / mu.re.abs()
            })
            .collect();
        t.sort_by(|a, b| a.total_cmp(b));
        let (first, second) = (t[0] / t_cr, t[4] / t_cr);
        eprintln!("{n:3} elements: T1 / T_cr = {first:.9}, T2 / T_cr = {second:.9}");
        // Four coincident values per critical torque: ±T, two planes.
        assert!(rel(t[3], t[0]) < 1e-9, "{t:?}");
        errors.push((n, first - 1.0, second / 2.0 - 1.0));
    }
    for w in errors.windows(2) {
        for (a, b) in [(w[0].1, w[1].1), (w[0].2, w[1].2)] {
            let order = (a.abs() / b.abs()).log2();
            eprintln!("{} → {} elements: order {order:.2}", w[0].0, w[1].0);
            assert!((3.85..4.1).contains(&order), "order {order}");
        }
    }
    let last = errors.last().unwrap();
    assert!(last.1 > 0.0 && last.1 < 2e-7, "{last:?}");
}
