#![allow(clippy::needless_range_loop)]
//! The finite-element rotor (src/fe/: Timoshenko shaft elements with shear, rotary inertia and
//! gyroscopic terms, viscous internal damping) against the exact spinning, internally damped
//! Timoshenko shaft of src/modal/exact_timoshenko.rs (Melanson & Zu 1998; Zu & Han 1992), which
//! solves the transcendental frequency determinant and shares no code with the elements.
//!
//! # How the FE side is solved here
//!
//! The rotor model has bearings on the translations only, so a clamped end cannot be built from
//! rotor parts. Supports are therefore imposed by deleting DOFs of the assembled M, C(Ω), K(Ω):
//! pinned deletes x, y of the end node, clamped also θx, θy, free deletes nothing; this is exact
//! (no penalty). The pinned–pinned case is also solved the way a user would, with stiff bearings
//! and `whirl::modal::modal`, to show the penalty does not limit the agreement.
//!
//! The rotor is axisymmetric, so the forward-circular coordinates (x, y) = (1, −i)a,
//! (θy, θx) = (1, i)b of every node span an invariant subspace of M, C(Ω), K(Ω) (checked below).
//! Projected on it the real 4N-DOF problem becomes a complex 2N-DOF one in u = x + iy whose
//! eigenvalues s = σ + iω carry the exact side's sign convention: ω > 0 forward whirl, ω < 0
//! backward whirl. No mode classification by orbit is needed.
//!
//! Distributed external viscous damping c_e [N·s/m²] (the exact model's) is not a rotor part
//! either; its consistent matrix (c_e/ρA)·M_T, M_T the translational mass matrix (the assembled
//! mass with rotary inertia switched off), is added to C here. The study
//! studies/internally_damped_shaft_exact.toml lumps it into point dampers instead, and its
//! threshold is checked through `whirl::modal::stability` on the study's own model.
//!
//! Hysteretic internal damping (the exact model's η_h) is solved on the FE side by
//! src/modal/hysteretic.rs and checked against the exact shaft in tests/hysteretic_fe.rs.
//!
//! Observed orders, all six conditions, at rest and at Ω = 2ω₁: 2 (the shear-deformable
//! element below its shear length), 4 with shear off; see each test for the figures.

use nalgebra::{Complex, DMatrix};
use whirl::fe::{Bearing, Material, Rotor, ShaftElement};
use whirl::linalg::C64;
use whirl::modal::exact_timoshenko::{BoundaryConditions as Bc, ExactShaft};
use whirl::modal::{modal, ModalOptions, Whirl};
use whirl::system::SecondOrderSystem;

type Cx = Complex<f64>;

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 211e9,
    shear_modulus: 81.2e9,
};

/// A uniform solid steel shaft: length and diameter [m].
#[derive(Clone, Copy, Debug)]
struct Shaft {
    length: f64,
    diameter: f64,
}

/// L/d = 20: shear and rotary inertia change mode 1 by ≈ 0.3 %.
const SLENDER: Shaft = Shaft {
    length: 1.0,
    diameter: 0.05,
};
/// L/d = 5: shear and rotary inertia change mode 1 by ≈ 5 %, mode 4 by ≈ 35 %.
const STUBBY: Shaft = Shaft {
    length: 0.25,
    diameter: 0.05,
};

fn exact(s: Shaft) -> ExactShaft {
    ExactShaft::solid(
        STEEL.youngs_modulus,
        STEEL.shear_modulus,
        STEEL.density,
        s.diameter,
        s.length,
    )
}

/// `n` equal elements, every effect on, viscous internal damping η [s].
fn rotor(s: Shaft, n: usize, eta: f64, bearings: Vec<Bearing>) -> Rotor {
    rotor_with(s, n, eta, bearings, true)
}

/// As [`rotor`], with shear deformation switched on or off.
fn rotor_with(s: Shaft, n: usize, eta: f64, bearings: Vec<Bearing>, shear: bool) -> Rotor {
    let mut el = ShaftElement::new(s.length / n as f64, s.diameter, 0.0, STEEL);
    el.internal_damping = eta;
    el.effects.shear = shear;
    Rotor::new(vec![el; n], vec![], bearings).unwrap()
}

#[derive(Clone, Copy, PartialEq)]
enum End {
    Clamped,
    Pinned,
    Free,
}

fn ends(bc: Bc) -> (End, End) {
    match bc {
        Bc::ClampedClamped => (End::Clamped, End::Clamped),
        Bc::ClampedPinned => (End::Clamped, End::Pinned),
        Bc::ClampedFree => (End::Clamped, End::Free),
        Bc::PinnedPinned => (End::Pinned, End::Pinned),
        Bc::PinnedFree => (End::Pinned, End::Free),
        Bc::FreeFree => (End::Free, End::Free),
    }
}

/// The forward-circular basis T (4N × 2N, orthonormal columns): column 2k is node k's
/// translation a (x = 1, y = −i), column 2k + 1 its rotation b (θy = 1, θx = i), each / √2.
fn circular_basis(nodes: usize) -> DMatrix<Cx> {
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let mut t = DMatrix::zeros(4 * nodes, 2 * nodes);
    for k in 0..nodes {
        t[(4 * k, 2 * k)] = Cx::new(r, 0.0);
        t[(4 * k + 1, 2 * k)] = Cx::new(0.0, -r);
        t[(4 * k + 3, 2 * k + 1)] = Cx::new(r, 0.0);
        t[(4 * k + 2, 2 * k + 1)] = Cx::new(0.0, r);
    }
    t
}

fn to_complex(m: &faer::Mat<f64>) -> DMatrix<Cx> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| Cx::new(m[(i, j)], 0.0))
}

/// T^H A T, with ‖(I − T T^H) A T‖ / ‖A‖ (zero when the subspace is invariant).
fn project(t: &DMatrix<Cx>, a: &DMatrix<Cx>) -> (DMatrix<Cx>, f64) {
    let at = a * t;
    let p = t.adjoint() * &at;
    let leak = (&at - t * &p).norm() / a.norm().max(f64::MIN_POSITIVE);
    (p, leak)
}

/// The complex eigenvalues s of the supported FE shaft at `speed` [rad/s] in forward-circular
/// coordinates (ω > 0 forward, ω < 0 backward), with distributed external damping c_e
/// [N·s/m²]; rigid-body roots (|s| below `floor`) dropped. Also returns the subspace leak.
fn fe_roots(s: Shaft, n: usize, eta: f64, ce: f64, bc: Bc, speed: f64) -> Vec<C64> {
    fe_roots_with(s, n, eta, ce, bc, speed, 0.0, true).0
}

/// As [`fe_roots`], with roots below `floor` [rad/s] dropped, shear on or off, and the leak.
#[allow(clippy::too_many_arguments)]
fn fe_roots_with(
    s: Shaft,
    n: usize,
    eta: f64,
    ce: f64,
    bc: Bc,
    speed: f64,
    floor: f64,
    shear: bool,
) -> (Vec<C64>, f64) {
    let mut r = rotor_with(s, n, eta, vec![], shear);
    r.set_speed(speed);
    let nodes = r.nodes();
    let t = circular_basis(nodes);
    let (m, l1) = project(&t, &to_complex(r.mass()));
    let mut c_real = r.damping().clone();
    if ce != 0.0 {
        // M_T: the translational mass (rotary inertia off), times c_e/(ρA).
        let mut el = ShaftElement::new(s.length / n as f64, s.diameter, 0.0, STEEL);
        el.effects.rotary_inertia = false;
        let mt = Rotor::new(vec![el.clone(); n], vec![], vec![]).unwrap();
        let f = ce / (STEEL.density * el.area());
        c_real = &c_real + mt.mass() * f;
    }
    let (c, l2) = project(&t, &to_complex(&c_real));
    let (k, l3) = project(&t, &to_complex(r.stiffness()));
    // Supports: delete the translation (pinned) and the rotation (clamped) of the end nodes.
    let (e0, e1) = ends(bc);
    let mut drop = Vec::new();
    for (end, node) in [(e0, 0), (e1, nodes - 1)] {
        match end {
            End::Clamped => drop.extend([2 * node, 2 * node + 1]),
            End::Pinned => drop.push(2 * node),
            End::Free => {}
        }
    }
    let keep: Vec<usize> = (0..2 * nodes).filter(|i| !drop.contains(i)).collect();
    let sub =
        |a: &DMatrix<Cx>| DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])]);
    let (m, c, k) = (sub(&m), sub(&c), sub(&k));
    let nk = keep.len();
    let minv = m
        .clone()
        .lu()
        .try_inverse()
        .expect("M is positive definite");
    let mk = &minv * &k;
    let mc = &minv * &c;
    // Balanced state matrix [0, σI; −M⁻¹K/σ, −M⁻¹C], σ² = max |M⁻¹K| (same eigenvalues).
    let sc = mk.iter().fold(0.0f64, |a, z| a.max(z.norm())).sqrt();
    let a = faer::Mat::<C64>::from_fn(2 * nk, 2 * nk, |i, j| {
        let z = if i < nk {
            if j == i + nk {
                Cx::new(sc, 0.0)
            } else {
                Cx::new(0.0, 0.0)
            }
        } else if j < nk {
            -mk[(i - nk, j)] / sc
        } else {
            -mc[(i - nk, j - nk)]
        };
        C64::new(z.re, z.im)
    });
    let ev = a.eigenvalues().expect("complex eigenvalues (faer)");
    let roots = ev.into_iter().filter(|z| z.norm() > floor).collect();
    (roots, l1.max(l2).max(l3))
}

/// The first `count` forward (ω > 0, by ω) and backward (ω < 0, by |ω|) roots.
fn split(roots: &[C64], count: usize) -> (Vec<C64>, Vec<C64>) {
    let mut f: Vec<C64> = roots.iter().copied().filter(|z| z.im > 0.0).collect();
    let mut b: Vec<C64> = roots.iter().copied().filter(|z| z.im < 0.0).collect();
    f.sort_by(|x, y| x.im.total_cmp(&y.im));
    b.sort_by(|x, y| y.im.total_cmp(&x.im));
    f.truncate(count);
    b.truncate(count);
    (f, b)
}

/// Least-squares slope of log(error) against log(h).
fn slope(hs: &[f64], errs: &[f64]) -> f64 {
    let x: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let y: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

const MESHES: [usize; 5] = [2, 4, 8, 16, 32];

/// First forward pinned–pinned whirl frequency at rest [rad/s] (exact).
fn first_pinned(s: Shaft) -> f64 {
    exact(s)
        .whirl_roots(Bc::PinnedPinned, 0.0, 1)
        .unwrap()
        .forward[0]
        .im
}

/// Signed relative errors (ω_FE − ω) / ω of the first 4 forward then 4 backward roots for each mesh.
fn whirl_errors(s: Shaft, ex: &ExactShaft, bc: Bc, speed: f64, shear: bool) -> Vec<Vec<f64>> {
    let w = ex.whirl_roots(bc, speed, 4).unwrap();
    let floor = 0.3 * w.forward[0].im.min(-w.backward[0].im);
    let mut errs = vec![vec![]; 8];
    for n in MESHES {
        let (roots, leak) = fe_roots_with(s, n, 0.0, 0.0, bc, speed, floor, shear);
        // Reference for the subspace: an isotropic rotor keeps forward-circular motion
        // circular, so the leak is rounding (1e-16 of ‖A‖).
        assert!(leak < 1e-14, "leak {leak}");
        let (f, b) = split(&roots, 4);
        for j in 0..4 {
            let e = |got: Option<&C64>, want: C64| {
                got.map(|g| (g.im - want.im) / want.im).unwrap_or(f64::NAN)
            };
            errs[j].push(e(f.get(j), w.forward[j]));
            errs[4 + j].push(e(b.get(j), w.backward[j]));
        }
    }
    errs
}

fn fmt(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.2e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Reference: the exact frequency determinant (Zu & Han 1992, Melanson & Zu 1998), six
/// classical conditions, at rest and at Ω = 2ω₁ (ω₁ the first pinned–pinned frequency), 4
/// forward and 4 backward whirl modes, meshes of 2–32 elements.
///
/// Observed order (least-squares slope of log error on 8, 16, 32 elements): 2. The element is
/// the 2-node Timoshenko element with φ-dependent (static) shape functions (Nelson 1980): w
/// cubic, ψ quadratic tied to it by static equilibrium, so its shear strain w' − ψ is constant
/// along each element while the mode's shear force varies. The shear energy then carries an
/// O(h²) error of relative size ≈ (rk)²(kh)²/24, r² = EI/(κGA), k the mode's wavenumber
/// (k = π/L fits pinned–pinned mode 1 of both shafts within 15 %); with shear off it vanishes
/// and the cubic Hermite h⁴ remains (the Rayleigh-beam test below). The stubby shaft
/// (φ = 12EI/(κGAh²) = 5.6 … 90 on these meshes) shows 2.00 ± 0.07; the slender one
/// (φ = 0.35 … 5.6) is still leaving the Euler–Bernoulli regime (slope 2.15–2.31).
///
/// Tolerances: the orders within those bands; the 32-element errors below the observed ones
/// rounded up (slender ≤ 1e-3 on modes 1–4, ≤ 1e-5 on mode 1; stubby ≤ 5e-3 and ≤ 2e-4); FE
/// above exact at rest (Rayleigh–Ritz upper bound); Richardson extrapolation of 16 and 32
/// elements with p = 2 removes ≥ 98 % of the 32-element error on the stubby shaft (≥ 80 % on
/// the slender one, whose order is not yet exactly 2): the FE converges to the exact root, not
/// near it.
#[test]
fn whirl_frequencies_converge_for_all_six_conditions() {
    for (shaft, order_band, tol_all, tol_first, rich_tol) in [
        (SLENDER, (2.0, 2.45), 1e-3, 1e-5, 0.2),
        (STUBBY, (1.9, 2.1), 5e-3, 2e-4, 0.02),
    ] {
        let ex = exact(shaft);
        let w1 = first_pinned(shaft);
        for speed in [0.0, 2.0 * w1] {
            for bc in Bc::ALL {
                let errs = whirl_errors(shaft, &ex, bc, speed, true);
                let hs: Vec<f64> = MESHES[2..].iter().map(|&n| 1.0 / n as f64).collect();
                let mut orders = Vec::new();
                let mut worst_richardson = 0.0f64;
                for (j, e) in errs.iter().enumerate() {
                    if speed == 0.0 {
                        assert!(
                            e.iter().all(|&x| x.is_nan() || x > 0.0),
                            "{bc:?} {j}: {e:?}"
                        );
                    }
                    let e: Vec<f64> = e.iter().map(|x| x.abs()).collect();
                    let p = slope(&hs, &e[2..]);
                    orders.push(p);
                    assert!(
                        p > order_band.0 && p < order_band.1,
                        "{shaft:?} Ω = {speed} {bc:?} mode {j}: order {p}, errors {e:?}"
                    );
                    let fine = e[MESHES.len() - 1];
                    let tol = if j % 4 == 0 { tol_first } else { tol_all };
                    assert!(fine < tol, "{shaft:?} {bc:?} mode {j}: {e:?}");
                    let richardson = (4.0 * errs[j][4] - errs[j][3]) / 3.0;
                    worst_richardson = worst_richardson.max(richardson.abs() / fine);
                }
                assert!(worst_richardson < rich_tol, "{bc:?}: {worst_richardson}");
                println!(
                    "L = {} Ω = {speed:.0} {bc:?}: orders F {} B {}; 32 el. F {} B {}; \
                     Richardson/32 ≤ {worst_richardson:.1e}",
                    shaft.length,
                    fmt(&orders[..4]),
                    fmt(&orders[4..]),
                    fmt(&errs[..4].iter().map(|e| e[4].abs()).collect::<Vec<_>>()),
                    fmt(&errs[4..].iter().map(|e| e[4].abs()).collect::<Vec<_>>()),
                );
            }
        }
    }
}

/// Reference: the exact determinant with rotary inertia and the gyroscopic moment but G × 10⁸
/// (the Rayleigh beam), against the element with shear off, pinned–pinned and clamped–free at
/// Ω = 2ω₁. Cubic Hermite interpolation: observed order 4 (band 3.8–4.2, fitted on 4, 8, 16
/// elements; at 32 the clamped–free mode 1 levels off near 4e-8, the precision floor of the
/// comparison).
#[test]
fn rayleigh_beam_limit_converges_as_h4() {
    let shaft = SLENDER;
    let mut ex = exact(shaft);
    ex.shear_modulus *= 1e8;
    let speed = 2.0 * first_pinned(shaft);
    for bc in [Bc::PinnedPinned, Bc::ClampedFree] {
        let errs = whirl_errors(shaft, &ex, bc, speed, false);
        let hs: Vec<f64> = MESHES[1..4].iter().map(|&n| 1.0 / n as f64).collect();
        let orders: Vec<f64> = errs
            .iter()
            .map(|e| {
                let e: Vec<f64> = e[1..4].iter().map(|x| x.abs()).collect();
                slope(&hs, &e)
            })
            .collect();
        println!("Rayleigh {bc:?}: orders {}", fmt(&orders));
        // Modes 1–3 (mode 4 is still pre-asymptotic on 4 elements).
        for (j, p) in orders.iter().enumerate().filter(|(j, _)| j % 4 < 3) {
            assert!((p - 4.0).abs() < 0.2, "{bc:?} {j}: {p} {:?}", errs[j]);
        }
    }
}

/// Stiff bearings k_b on x, y of the end nodes, solved by `whirl::modal::modal` (real 4N-DOF
/// state space, whirl from the node orbits), against the exact pinned supports (deleted DOFs)
/// of the same 32-element mesh at Ω = 2ω₁. The penalty shifts the frequencies by ≈ k_mode/k_b:
/// observed 1.3e-6 (mode 1) … 1.8e-5 (mode 4) at k_b = 1e12 N/m, scaling as 1/k_b down to
/// 1e16 where rounding takes over. At k_b = 1e14 N/m the shift is ≤ 1.8e-7, three orders
/// below the discretisation error of the same mesh (1.9e-6 … 4.3e-4), so the penalty does not
/// limit the agreement with the exact shaft; tolerance 2.5e-7 relative. The labels must come out
/// backward/forward in turn (the lower of each split pair is backward).
#[test]
fn stiff_bearings_reproduce_pinned_supports() {
    let shaft = SLENDER;
    let n = 32;
    let speed = 2.0 * first_pinned(shaft);
    let (f, b) = split(&fe_roots(shaft, n, 0.0, 0.0, Bc::PinnedPinned, speed), 4);
    let kb = 1e14;
    let brg = |node| Bearing::constant(node, [kb, 0.0, 0.0, kb], [0.0; 4]);
    let mut r = rotor(shaft, n, 0.0, vec![brg(0), brg(n)]);
    let m = modal(&mut r, speed, &ModalOptions { modes: 8 });
    assert_eq!(m.points.len(), 8);
    for (i, p) in m.points.iter().enumerate() {
        let (whirl, want) = if i % 2 == 0 {
            (Whirl::Backward, -b[i / 2].im)
        } else {
            (Whirl::Forward, f[i / 2].im)
        };
        assert_eq!(p.whirl, whirl, "mode {i}");
        let d = (p.damped_frequency - want) / want;
        assert!(d.abs() < 2.5e-7, "mode {i}: {d:e}");
    }
}

/// The FE root nearest each wanted root.
fn nearest(roots: &[C64], want: &[C64]) -> Vec<C64> {
    want.iter()
        .map(|w| {
            *roots
                .iter()
                .min_by(|a, b| (**a - *w).norm().total_cmp(&(**b - *w).norm()))
                .unwrap()
        })
        .collect()
}

/// The slender shaft with viscous internal damping η = 1e-4 s and distributed external
/// damping c_e = ½ ρA η ω₁², which puts the Jeffcott-like estimate of the threshold at
/// ω₁(1 + c_e/(ρA η ω₁²)) = 1.5 ω₁.
fn damped_slender() -> (ExactShaft, f64, f64) {
    let mut ex = exact(SLENDER);
    let w1 = first_pinned(SLENDER);
    let eta = 1e-4;
    let ce = 0.5 * STEEL.density * ex.area * eta * w1 * w1;
    ex.internal_viscous = eta;
    ex.external_viscous = ce;
    (ex, eta, ce)
}

/// The spin speed where the FE's largest Re s crosses zero, bisected in [lo, hi] [rad/s].
fn fe_threshold(n: usize, eta: f64, ce: f64, mut lo: f64, mut hi: f64) -> f64 {
    let growth = |speed: f64| {
        fe_roots(SLENDER, n, eta, ce, Bc::PinnedPinned, speed)
            .iter()
            .fold(f64::NEG_INFINITY, |m, z| m.max(z.re))
    };
    assert!(growth(lo) < 0.0 && growth(hi) > 0.0);
    while hi - lo > 1e-10 * hi {
        let mid = 0.5 * (lo + hi);
        if growth(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Reference: the exact complex roots of the internally (viscous) and externally damped
/// pinned–pinned shaft (Melanson & Zu 1998: E* = E(1 + η(∂/∂t − iΩ)), the same on G; c_e on
/// the translation) and its threshold speed, against the FE with the same η (C_i = ηK and the
/// circulatory ΩηK_c of Zorzi & Nelson 1977) and the consistent external damping matrix.
/// Observed: the complex roots converge as h² like the undamped ones (|Δs|/|s| at 32
/// elements: 1.9e-6 mode 1, 1.5e-4 mode 3; Re s to 5e-6 and 3.3e-4 relative), and the
/// threshold (exact 960.684 rad/s = 1.503 ω₁) to 1.5e-5, 2.8e-6, 6.4e-7 on 8, 16, 32
/// elements (order → 2). Tolerances: those observations rounded up; the threshold order band
/// 1.9–2.8 (fitted on 8, 16, 32 it is 2.3, the slender shaft leaving the Euler–Bernoulli
/// regime).
#[test]
fn internal_viscous_damping_roots_and_threshold_converge() {
    let (ex, eta, ce) = damped_slender();
    let w1 = first_pinned(SLENDER);
    let meshes = [8, 16, 32];
    let hs: Vec<f64> = meshes.iter().map(|&n| 1.0 / n as f64).collect();
    for (speed, stable) in [(0.0, true), (1.2 * w1, true), (2.0 * w1, false)] {
        let w = ex.whirl_roots(Bc::PinnedPinned, speed, 3).unwrap();
        assert_eq!(w.forward[0].re < 0.0, stable, "exact at {speed}");
        let mut errs = vec![vec![]; 6];
        let mut re_errs = vec![0.0; 6];
        for &n in &meshes {
            let roots = fe_roots(SLENDER, n, eta, ce, Bc::PinnedPinned, speed);
            let want: Vec<C64> = w.forward.iter().chain(&w.backward).copied().collect();
            // Overdamped high FE modes sit near the real axis: match by distance, not order.
            let got = nearest(&roots, &want);
            for j in 0..6 {
                errs[j].push((got[j] - want[j]).norm() / want[j].norm());
                re_errs[j] = ((got[j].re - want[j].re) / want[j].re).abs();
            }
            if n == 32 {
                assert_eq!(got[0].re < 0.0, stable, "FE at {speed}");
            }
        }
        for j in 0..6 {
            let p = slope(&hs, &errs[j]);
            assert!(p > 1.9 && p < 2.5, "Ω {speed} root {j}: {p} {:?}", errs[j]);
            let (tol, re_tol) = if j % 3 == 0 {
                (2.5e-6, 6e-6)
            } else {
                (2e-4, 4e-4)
            };
            assert!(
                errs[j][2] < tol && re_errs[j] < re_tol,
                "Ω {speed} root {j}: {errs:?} {re_errs:?}"
            );
        }
        println!(
            "damped Ω = {speed:.0}: 32 el. |Δs|/|s| F {} B {}; ΔRe/Re F {} B {}",
            fmt(&errs[..3].iter().map(|e| e[2]).collect::<Vec<_>>()),
            fmt(&errs[3..].iter().map(|e| e[2]).collect::<Vec<_>>()),
            fmt(&re_errs[..3]),
            fmt(&re_errs[3..])
        );
    }
    let exact_th = ex
        .threshold_speed_below(Bc::PinnedPinned, 1, 3.0 * w1)
        .unwrap();
    assert!(exact_th > 1.45 * w1 && exact_th < 1.55 * w1, "{exact_th}");
    let errs: Vec<f64> = meshes
        .iter()
        .map(|&n| {
            let th = fe_threshold(n, eta, ce, 1.3 * w1, 1.7 * w1);
            (th - exact_th).abs() / exact_th
        })
        .collect();
    let p = slope(&hs, &errs);
    println!(
        "threshold exact {exact_th:.4} rad/s; FE errors {} (order {p:.2})",
        fmt(&errs)
    );
    assert!(p > 1.9 && p < 2.8, "{p} {errs:?}");
    assert!(errs[2] < 1e-6, "{errs:?}");
}

/// Reference: the exact threshold of the shaft of studies/internally_damped_shaft_exact.toml
/// (η = 1e-4 s, c_e = 320 N·s/m² distributed; 967.451 rad/s, in the study's comment) against
/// the study's own model (16 elements, stiff bearings 1e14 N/m, c_e lumped as point dampers
/// c_e·h) through `whirl::modal::stability` on the study's speed grid. The same model with 8
/// and 32 elements shows the error shrinking as h² (observed 7.7e-5, 1.5e-5, 4.1e-6: the
/// Timoshenko discretisation, the lumping of c_e and the penalty together). Tolerance 3e-5 at
/// 16 elements (observed 1.45e-5); the threshold is above the first critical speed ω₁.
#[test]
fn study_threshold_matches_exact_shaft() {
    let mut ex = exact(SLENDER);
    ex.internal_viscous = 1e-4;
    ex.external_viscous = 320.0;
    let w1 = first_pinned(SLENDER);
    let want = ex
        .threshold_speed_below(Bc::PinnedPinned, 1, 3.0 * w1)
        .unwrap();
    assert!(
        (want - 967.451).abs() < 1e-3,
        "the study's comment says 967.451: {want}"
    );
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/internally_damped_shaft_exact.toml"
    );
    let study = whirl::study::load(std::path::Path::new(path)).unwrap();
    let whirl::study::dynamics::Model::Rotor(mut r) = study.model else {
        panic!("the study's model is a rotor")
    };
    let Some(spec) = study.analyses.iter().find_map(|a| match &a.kind {
        whirl::study::schema::AnalysisKind::Rotor(
            whirl::study::rotor_analyses::RotorAnalysis::Stability(s),
        ) => Some(s.clone()),
        _ => None,
    }) else {
        panic!("the study has a stability analysis")
    };
    let [a, b] = spec.speed;
    let speeds: Vec<f64> = (0..spec.points)
        .map(|i| a + (b - a) * i as f64 / (spec.points - 1) as f64)
        .collect();
    let got = whirl::modal::stability(&mut r.rotor, &speeds, spec.modes)
        .threshold_speed
        .expect("unstable above the threshold");
    let err = (got - want) / want;
    println!("study threshold: exact {want:.4} rad/s, FE {got:.4} rad/s ({err:.1e})");
    assert!(err.abs() < 3e-5 && got > w1);
}
