//! Hysteretic internal damping in the finite-element rotor (src/modal/hysteretic.rs) against
//! the exact spinning Timoshenko shaft with E* = E(1 + iη_h sgn(ω − Ω)) (src/modal/
//! exact_timoshenko.rs; Melanson & Zu 1998) and against the Jeffcott rotor's closed form.
//!
//! Supports are imposed as in tests/exact_vs_fe.rs: pinned ends delete x, y of the end nodes
//! (exact, no penalty), and the exact model's distributed external damping c_e [N·s/m²] enters
//! as its consistent matrix (c_e/ρA)·M_T, M_T the translational mass matrix.

use whirl::fe::{Material, Rotor, ShaftElement};
use whirl::linalg::C64;
use whirl::modal::exact_timoshenko::{BoundaryConditions as Bc, ExactShaft};
use whirl::modal::hysteretic::{
    hysteretic_modes_of, threshold_of, HystereticMode, HystereticOptions, HystereticProblem,
    SignFrom,
};
use whirl::system::SecondOrderSystem;

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 211e9,
    shear_modulus: 81.2e9,
};
const LENGTH: f64 = 1.0;
const DIAMETER: f64 = 0.05;
/// Loss factor of the shaft.
const ETA_H: f64 = 0.01;

fn exact() -> ExactShaft {
    ExactShaft::solid(
        STEEL.youngs_modulus,
        STEEL.shear_modulus,
        STEEL.density,
        DIAMETER,
        LENGTH,
    )
}

fn w1() -> f64 {
    exact()
        .whirl_roots(Bc::PinnedPinned, 0.0, 1)
        .unwrap()
        .forward[0]
        .im
}

/// c_e = 2ζ_e ρA ω₁ with ζ_e = η_h/4: the hysteretic feed above the critical speed (η_h/2 per
/// unit ω) beats the external damping (ζ_e), so the shaft is unstable above it.
fn external() -> f64 {
    let a = std::f64::consts::PI * DIAMETER * DIAMETER / 4.0;
    2.0 * (ETA_H / 4.0) * STEEL.density * a * w1()
}

/// The pinned–pinned FE shaft of `n` elements at `speed` with external damping c_e.
fn problem(n: usize, ce: f64, speed: f64) -> HystereticProblem {
    let el = ShaftElement::new(LENGTH / n as f64, DIAMETER, 0.0, STEEL);
    let rotor = Rotor::new(vec![el.clone(); n], vec![], vec![]).unwrap();
    let mut t = el.clone();
    t.effects.rotary_inertia = false;
    let mt = Rotor::new(vec![t; n], vec![], vec![]).unwrap();
    let extra = mt.mass() * (ce / (STEEL.density * el.area()));
    let mut p = HystereticProblem::from_rotor(&rotor, speed);
    p.damping = &p.damping + extra;
    pinned(p, n)
}

/// `p` of an `n`-element shaft with x, y of both end nodes deleted (pinned ends).
fn pinned(mut p: HystereticProblem, n: usize) -> HystereticProblem {
    let last = 4 * n;
    let keep: Vec<usize> = (0..4 * (n + 1))
        .filter(|&i| ![0, 1, last, last + 1].contains(&i))
        .collect();
    p.retain(&keep);
    p
}

fn opts(sign_from: SignFrom) -> HystereticOptions {
    HystereticOptions {
        loss_factor: ETA_H,
        modes: 2,
        sign_from,
        ..Default::default()
    }
}

/// First forward and first backward mode (Im λ > 0; the backward one is the conjugate of the
/// exact root with ω < 0).
fn first_pair(modes: &[HystereticMode]) -> (C64, C64) {
    let pick = |d: f64| {
        let m = modes
            .iter()
            .filter(|m| m.direction == d)
            .min_by(|a, b| a.damped_frequency.total_cmp(&b.damped_frequency))
            .unwrap();
        assert!(m.converged, "{m:?}");
        C64::new(m.eigenvalue[0], m.eigenvalue[1])
    };
    (pick(1.0), pick(-1.0))
}

fn slope(hs: &[f64], errs: &[f64]) -> f64 {
    let x: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let y: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

const MESHES: [usize; 3] = [8, 16, 32];
/// Meshes of the threshold test.
const THRESHOLD_MESHES: [usize; 3] = [8, 16, 32];

/// Reference: the exact complex roots of the pinned–pinned shaft with η_h = 0.01 and
/// c_e = ½η_h ρA ω₁ (Melanson & Zu 1998's modulus with the hysteretic sign of the mode), first
/// forward and backward modes at Ω = 0.5 ω₁ (subcritical: both damped) and Ω = 2 ω₁
/// (supercritical: forward unstable, backward damped), against the FE with the hysteretic
/// solver's default (damped-frequency) fixed point.
/// Tolerances: the observed order of |Δλ|/|λ| on 8, 16, 32 elements in 1.8–2.6 (the element's
/// h² shear error, as for the viscous case in tests/exact_vs_fe.rs), 32-element errors
/// |Δλ|/|λ| < 1e-5 and |ΔRe λ|/|Re λ| < 1e-5, stability flags equal to the exact ones.
#[test]
fn complex_roots_converge_to_exact_shaft() {
    let ex = {
        let mut e = exact();
        e.internal_hysteretic = ETA_H;
        e.external_viscous = external();
        e
    };
    let w1 = w1();
    let hs: Vec<f64> = MESHES.iter().map(|&n| 1.0 / n as f64).collect();
    for (factor, forward_stable) in [(0.5, true), (2.0, false)] {
        let speed = factor * w1;
        let w = ex.whirl_roots(Bc::PinnedPinned, speed, 1).unwrap();
        let (fw, bw) = (w.forward[0], w.backward[0].conj());
        assert_eq!(fw.re < 0.0, forward_stable);
        assert!(bw.re < 0.0);
        let mut errs = [vec![], vec![]];
        let mut re_errs = [0.0; 2];
        for n in MESHES {
            let modes =
                hysteretic_modes_of(&problem(n, external(), speed), &opts(SignFrom::Damped))
                    .unwrap();
            let (f, b) = first_pair(&modes);
            for (j, (got, want)) in [(f, fw), (b, bw)].into_iter().enumerate() {
                errs[j].push((got - want).norm() / want.norm());
                re_errs[j] = ((got.re - want.re) / want.re).abs();
            }
            if n == 32 {
                assert_eq!(f.re < 0.0, forward_stable);
                assert!(b.re < 0.0);
                println!(
                    "Ω = {factor} ω₁: exact F {fw:.6} B {bw:.6}; FE(32) F {f:.6} B {b:.6}; \
                     iterations {:?}",
                    modes.iter().map(|m| m.iterations).collect::<Vec<_>>()
                );
            }
        }
        for j in 0..2 {
            let p = slope(&hs, &errs[j]);
            println!(
                "Ω = {factor} ω₁ {}: |Δλ|/|λ| {:.2e} {:.2e} {:.2e} (order {p:.2}), ΔRe/Re(32) {:.2e}",
                ["forward", "backward"][j],
                errs[j][0],
                errs[j][1],
                errs[j][2],
                re_errs[j]
            );
            assert!(p > 1.8 && p < 2.6, "{p} {:?}", errs[j]);
            assert!(errs[j][2] < 1e-5, "{:?}", errs[j]);
            assert!(re_errs[j] < 1e-5, "{re_errs:?}");
        }
    }
}

/// Reference: the exact threshold (ExactShaft::threshold_speed_below: σ of forward mode 1 crosses
/// zero), which with hysteretic damping is the undamped forward critical speed Ω_cr (ω = Ω) when
/// η_h beats the external damping. FE with the exact model's sign convention
/// (SignFrom::Undamped): the threshold is the FE's own forward critical speed and converges
/// with order 1.8–2.8 on 8, 16, 32 elements to < 5e-6 relative at 32 (observed 2.4e-6; each
/// bisection step is a few Newton steps per mode, see `hysteretic.rs`). With the default
/// damped-frequency sign the sign switches where Im λ = Ω instead; tolerance 1e-4 (the shift
/// is of order ζ² ≈ 1e-5, plus the mesh error).
#[test]
fn threshold_is_the_forward_critical_speed_like_the_exact_shaft() {
    let ex = {
        let mut e = exact();
        e.internal_hysteretic = ETA_H;
        e.external_viscous = external();
        e
    };
    let w1 = w1();
    let want = ex
        .threshold_speed_below(Bc::PinnedPinned, 1, 3.0 * w1)
        .unwrap();
    let speeds: Vec<f64> = (0..=6).map(|k| w1 * (0.7 + 0.1 * k as f64)).collect();
    let hs: Vec<f64> = THRESHOLD_MESHES.iter().map(|&n| 1.0 / n as f64).collect();
    let mut errs = vec![];
    for n in THRESHOLD_MESHES {
        let th = threshold_of(
            |s| problem(n, external(), s),
            &speeds,
            &opts(SignFrom::Undamped),
        )
        .unwrap();
        errs.push((th - want).abs() / want);
    }
    let p = slope(&hs, &errs);
    let damped = threshold_of(
        |s| problem(16, external(), s),
        &speeds,
        &opts(SignFrom::Damped),
    )
    .unwrap();
    let err_d = (damped - want).abs() / want;
    println!(
        "threshold: exact {want:.6} rad/s = {:.6} ω₁; FE (undamped sign) errors {:.2e} {:.2e} \
         {:.2e} (order {p:.2}); FE(16, damped sign) {damped:.6} ({err_d:.2e})",
        want / w1,
        errs[0],
        errs[1],
        errs[2]
    );
    assert!(want > w1 && want < 1.05 * w1, "{want}");
    assert!(p > 1.8 && p < 2.8, "{p} {errs:?}");
    assert!(errs[2] < 5e-6, "{errs:?}");
    assert!(err_d < 1e-4, "{err_d}");
}

/// A Jeffcott rotor (m, k on x, y; external damping c_e; hysteretic loss η_h on k; no
/// gyroscopic term) as a [`HystereticProblem`].
fn jeffcott(m: f64, k: f64, ce: f64, speed: f64) -> HystereticProblem {
    let diag = |v: f64| faer::Mat::<f64>::from_fn(2, 2, |i, j| if i == j { v } else { 0.0 });
    // Circulatory per unit η and speed: +k on (x, y), −k on (y, x) (as fe::shaft's planes_skew).
    let kc = faer::Mat::<f64>::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => k,
        (1, 0) => -k,
        _ => 0.0,
    });
    HystereticProblem {
        speed,
        mass: diag(m),
        damping: diag(ce),
        stiffness: diag(k),
        loss_stiffness: diag(k),
        loss_circulatory: kc,
        dofs: vec![0, 1],
        undamped: (diag(0.0), diag(k)),
    }
}

/// The root with Im s > 0 of m s² + c s + k(1 + iη) = 0.
fn jeffcott_root(m: f64, k: f64, c: f64, eta: f64) -> C64 {
    let disc = C64::new(c * c - 4.0 * m * k, -4.0 * m * k * eta);
    let sq = disc.sqrt();
    let r = [(-c + sq.re, sq.im), (-c - sq.re, -sq.im)]
        .map(|(re, im)| C64::new(re / (2.0 * m), im / (2.0 * m)));
    if r[0].im > 0.0 {
        r[0]
    } else {
        r[1]
    }
}

/// Reference: the Jeffcott rotor's closed form m s² + c_e s + k(1 + iη_h sgn ν) = 0 (in the
/// forward-whirl coordinate u = x + iy; ν = ω − Ω, sgn from the undamped ω = ±ω_n). The
/// forward root is the Im s > 0 root with sgn ν = sgn(ω_n − Ω); the backward mode (ν < 0
/// always) is the conjugate of the root with sgn = −1, i.e. the Im s > 0 root with η_h.
/// Its Re s = −(c_e + kη_h sgn ν / ω)/(2m), so the threshold is Ω_th = ω_n when
/// η_h > c_e/(m ω_n) = 2ζ_e and there is none otherwise. Tolerances: roots to 1e-12
/// relative (both sign conventions, away from Ω = ω_n), the threshold to 1e-6 with the
/// undamped sign (the cap |ν| ≥ 1e-6 ω weakens η_eq right at ω_n: observed 2.5e-7) and 3e-4
/// with the damped one (its sign switches at Im λ = Ω, ≈ ζ² = 1e-4 away; observed 4.7e-5).
#[test]
fn jeffcott_closed_form_roots_and_threshold() {
    let (m, k): (f64, f64) = (10.0, 1e6);
    let wn = (k / m).sqrt();
    let eta = 0.02;
    for (ce, has_threshold) in [(0.25 * eta * m * wn, true), (2.0 * eta * m * wn, false)] {
        for sign_from in [SignFrom::Damped, SignFrom::Undamped] {
            let o = HystereticOptions {
                loss_factor: eta,
                modes: 2,
                sign_from,
                ..Default::default()
            };
            for factor in [0.0, 0.5, 1.5, 3.0] {
                let speed = factor * wn;
                let modes = hysteretic_modes_of(&jeffcott(m, k, ce, speed), &o).unwrap();
                let sgn = if factor < 1.0 { 1.0 } else { -1.0 };
                let want_f = jeffcott_root(m, k, ce, eta * sgn);
                let want_b = jeffcott_root(m, k, ce, eta);
                let (f, b) = first_pair(&modes);
                for (got, want) in [(f, want_f), (b, want_b)] {
                    assert!(
                        (got - want).norm() < 1e-12 * want.norm(),
                        "{sign_from:?} c_e {ce} Ω {factor} ω_n: {got} vs {want}"
                    );
                }
                // The closed-form real part.
                let re = -(ce + k * eta * sgn / want_f.im) / (2.0 * m);
                assert!((want_f.re - re).abs() < 1e-9 * re.abs());
            }
            let speeds: Vec<f64> = (1..=30).map(|j| wn * 0.1 * j as f64).collect();
            let th = threshold_of(|s| jeffcott(m, k, ce, s), &speeds, &o);
            println!("Jeffcott c_e {ce:.3}, {sign_from:?}: threshold {th:?} (ω_n {wn:.6})");
            match (has_threshold, th) {
                (true, Some(t)) => {
                    let tol = if sign_from == SignFrom::Undamped {
                        1e-6
                    } else {
                        3e-4
                    };
                    assert!((t - wn).abs() < tol * wn, "{t} vs {wn}");
                }
                (false, None) => {}
                other => panic!("{sign_from:?} c_e {ce}: {other:?}"),
            }
        }
    }
}

/// A shaft with a central disk on two bearings (kyy = `aniso`·kxx), the user's route
/// (`hysteretic_modes`, `threshold` on a [`Rotor`]).
fn disk_rotor(aniso: f64, c: f64) -> Rotor {
    use whirl::fe::{Bearing, Disk};
    let n = 8;
    let el = ShaftElement::new(LENGTH / n as f64, DIAMETER, 0.0, STEEL);
    let b = |node| Bearing::constant(node, [1e7, 0.0, 0.0, aniso * 1e7], [c, 0.0, 0.0, c]);
    Rotor::new(
        vec![el; n],
        vec![Disk::new(4, 10.0, 0.1, 0.05)],
        vec![b(0), b(n)],
    )
    .unwrap()
}

/// Reference: without loss (η_h = 0) the solver returns `modal::modes`' eigenvalues (1e-9);
/// with η_h = 0.01 every mode's fixed point converges, also on anisotropic bearings where ω
/// matters (kyy = 2 kxx; iterations reported); with the undamped sign the threshold of the
/// isotropic rotor is its undamped forward critical speed (Im λ of forward mode 1 of the rotor
/// without damping equal to Ω), to 1e-6: the cap |ν| ≥ 1e-6 ω shifts it (observed 2.4e-7).
#[test]
fn rotor_route_matches_modal_and_critical_speed() {
    use whirl::modal::hysteretic::{hysteretic_modes, threshold};
    use whirl::modal::modal::modes;
    use whirl::modal::ModalOptions;
    for aniso in [1.0, 2.0] {
        let mut r = disk_rotor(aniso, 300.0);
        let speed = 300.0;
        r.set_speed(speed);
        let plain = modes(&r, &ModalOptions { modes: 4 }).unwrap();
        let o0 = HystereticOptions {
            modes: 4,
            ..Default::default()
        };
        let h0 = hysteretic_modes(&r, speed, &o0).unwrap();
        for (a, b) in plain.iter().zip(&h0) {
            let (a, b) = (C64::new(a.eigenvalue[0], a.eigenvalue[1]), b.eigenvalue);
            assert!(
                (a - C64::new(b[0], b[1])).norm() < 1e-9 * a.norm(),
                "{a} {b:?}"
            );
        }
        let o = HystereticOptions {
            loss_factor: ETA_H,
            modes: 4,
            ..Default::default()
        };
        let h = hysteretic_modes(&r, speed, &o).unwrap();
        for m in &h {
            assert!(m.converged && !m.capped, "{m:?}");
            println!(
                "kyy/kxx {aniso}: λ = {:.5} {:+.5}i, {} whirl, ν {:.2}, η_eq {:.3e} s, {} iterations",
                m.eigenvalue[0],
                m.eigenvalue[1],
                if m.direction > 0.0 { "forward" } else { "backward" },
                m.rotating_frequency,
                m.equivalent_viscous,
                m.iterations
            );
        }
    }
    // The isotropic rotor's undamped forward critical speed, by bisection on ω_f(Ω) − Ω.
    let und = disk_rotor(1.0, 0.0);
    let fwd = |s: f64| {
        let mut u = und.clone();
        u.set_speed(s);
        modes(&u, &ModalOptions { modes: 4 })
            .unwrap()
            .into_iter()
            .filter(|m| m.whirl == whirl::modal::Whirl::Forward)
            .map(|m| m.damped_frequency)
            .fold(f64::INFINITY, f64::min)
    };
    let w0 = fwd(0.0);
    let (mut lo, mut hi) = (0.5 * w0, 2.0 * w0);
    while hi - lo > 1e-13 * hi {
        let mid = 0.5 * (lo + hi);
        if fwd(mid) > mid {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let crit = 0.5 * (lo + hi);
    let r = disk_rotor(1.0, 300.0);
    let speeds: Vec<f64> = (1..=20).map(|k| 0.15 * k as f64 * w0).collect();
    let o = HystereticOptions {
        loss_factor: ETA_H,
        modes: 2,
        sign_from: SignFrom::Undamped,
        ..Default::default()
    };
    let th = threshold(&r, &speeds, &o).expect("unstable above the critical speed");
    println!("disk rotor: forward critical {crit:.6} rad/s, hysteretic threshold {th:.6}");
    assert!((th - crit).abs() < 1e-6 * crit, "{th} vs {crit}");
}

/// Per-element loss factors (a study's `loss_factor` per section) through
/// `hysteretic_rotor::lossy_modes`. Reference: first-order perturbation — the loss adds
/// ζ = (η_h/2)·(strain energy in the lossy elements)/(total strain energy) to a mode of an
/// undamped rotor, so on a shaft symmetric about its middle, mode 1 (symmetric) with the loss on
/// the left half only has half the damping ratio of the fully lossy shaft, up to the second-order
/// change of the shape (η_h = 1e-3: observed 2.4e-7 relative; tolerance 1e-5). The fully lossy
/// case equals `from_rotor` with the same loss factor (1e-10).
#[test]
fn loss_on_half_the_shaft_halves_the_damping_of_the_symmetric_mode() {
    use whirl::fe::Bearing;
    use whirl::modal::hysteretic::hysteretic_modes;
    use whirl::modal::hysteretic_rotor::lossy_modes;
    let n = 8;
    let el = ShaftElement::new(LENGTH / n as f64, DIAMETER, 0.0, STEEL);
    let b = |node| Bearing::constant(node, [1e8, 0.0, 0.0, 1e8], [0.0; 4]);
    let rotor = Rotor::new(vec![el; n], vec![], vec![b(0), b(n)]).unwrap();
    let speed = 0.3 * w1();
    let eta = 1e-3;
    let full = lossy_modes(&rotor, &[eta; 8], speed, 2).unwrap().0;
    let half_loss: Vec<f64> = (0..n).map(|e| if e < n / 2 { eta } else { 0.0 }).collect();
    let half = lossy_modes(&rotor, &half_loss, speed, 2).unwrap().0;
    let o = HystereticOptions {
        loss_factor: eta,
        modes: 2,
        ..Default::default()
    };
    let direct = hysteretic_modes(&rotor, speed, &o).unwrap();
    for k in 0..2 {
        let (a, d) = (full[k].eigenvalue, direct[k].eigenvalue);
        assert!(
            (C64::new(a[0], a[1]) - C64::new(d[0], d[1])).norm()
                < 1e-10 * full[k].natural_frequency,
            "{a:?} {d:?}"
        );
        let ratio = half[k].damping_ratio / full[k].damping_ratio;
        println!(
            "mode {k} ({:?}): ζ full {:.6e}, half {:.6e}, ratio {ratio:.9}",
            full[k].whirl, full[k].damping_ratio, half[k].damping_ratio
        );
        // Below η_h/2: the bearings store part of the strain energy.
        assert!(full[k].damping_ratio < eta / 2.0 && full[k].damping_ratio > 0.9 * eta / 2.0);
        assert!((ratio - 0.5).abs() < 5e-6, "{ratio}");
    }
}

/// Hysteretic loss together with stiffness-proportional damping β (a shaft section with both
/// `loss_factor` and `beta`). Reference: the non-rotating pinned–pinned shaft with C = βK and
/// K(1 + iη_h) is classically damped, so each mode of the undamped FE shaft (ω_k, same mesh)
/// obeys s² + βω_k² s + ω_k²(1 + iη_h) = 0 exactly (forward whirl, ν = ω > 0); the FE pairs
/// match the root with Im s > 0 to 1e-10 (the eigen-solvers' rounding).
#[test]
fn loss_factor_and_proportional_damping_add_as_in_the_closed_form() {
    let n = 8;
    let beta = 2e-5;
    let mut el = ShaftElement::new(LENGTH / n as f64, DIAMETER, 0.0, STEEL);
    el.effects.gyroscopic = false;
    let plain = Rotor::new(vec![el.clone(); n], vec![], vec![]).unwrap();
    el.beta = beta;
    let rotor = Rotor::new(vec![el; n], vec![], vec![]).unwrap();
    let modes = |r: &Rotor, loss_factor: f64| {
        let p = pinned(HystereticProblem::from_rotor(r, 0.0), n);
        let o = HystereticOptions {
            loss_factor,
            modes: 4,
            ..Default::default()
        };
        hysteretic_modes_of(&p, &o).unwrap()
    };
    let (got, und) = (modes(&rotor, ETA_H), modes(&plain, 0.0));
    for (g, u) in got.iter().zip(&und) {
        let w = u.damped_frequency;
        // s = (−βω² ± √(β²ω⁴ − 4ω²(1 + iη)))/2, the root with Im s > 0.
        let b = C64::new(beta * w * w, 0.0);
        let disc = (b * b - C64::new(4.0 * w * w, 4.0 * w * w * ETA_H)).sqrt();
        let roots = [(-b + disc) * 0.5, (-b - disc) * 0.5];
        let want = if roots[0].im > 0.0 {
            roots[0]
        } else {
            roots[1]
        };
        let s = C64::new(g.eigenvalue[0], g.eigenvalue[1]);
        println!("ω {w:.4}: {s:.8} vs {want:.8}");
        assert!((s - want).norm() < 1e-10 * want.norm(), "{s} vs {want}");
    }
}
