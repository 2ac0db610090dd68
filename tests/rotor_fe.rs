#![allow(clippy::needless_range_loop)]
//! Validation of the finite-element rotor against references it did not produce: the
//! printed frequencies of Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*
//! (2010), Examples 5.9.x; the exact pinned–pinned Euler–Bernoulli and Timoshenko
//! frequencies (closed forms) with the observed order of convergence; Euler's buckling load;
//! the Jeffcott rotor's internal-damping threshold and unbalance response (closed forms); and
//! the FE unbalance response against a steady state reached by an RK4 integrator written here.

mod sparse_dense;
use sparse_dense::assert_sparse_equals_dense;
use whirl::fe::{Bearing, Disk, Material, Rotor, ShaftElement};
use whirl::modal::{campbell, modal, stability, unbalance_response, CampbellOptions, ModalOptions};
use whirl::modal::{Unbalance, Whirl};
use whirl::system::SecondOrderSystem;

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 211e9,
    shear_modulus: 81.2e9,
};

/// Example 5.9.1–5.9.3 (Friswell et al. 2010, p. 206–209): a 1.5 m, 50 mm shaft in `n`
/// elements, disks (70 mm thick, bore 50 mm) of 280 and 350 mm diameter at 0.5 and 1.0 m,
/// bearings at the ends with stiffness (kxx, kyy).
fn two_disk(n: usize, kxx: f64, kyy: f64) -> Rotor {
    assert_eq!(n % 3, 0);
    let el = ShaftElement::new(1.5 / n as f64, 0.05, 0.0, STEEL);
    let disks = vec![
        Disk::from_geometry(n / 3, &STEEL, 0.07, 0.28, 0.05),
        Disk::from_geometry(2 * n / 3, &STEEL, 0.07, 0.35, 0.05),
    ];
    let b = |node| Bearing::constant(node, [kxx, 0.0, 0.0, kyy], [0.0; 4]);
    Rotor::new(vec![el; n], disks, vec![b(0), b(n)]).unwrap()
}

fn freqs(r: &mut Rotor, speed: f64) -> Vec<f64> {
    modal(r, speed, &ModalOptions { modes: 6 })
        .points
        .iter()
        .map(|m| m.natural_frequency)
        .collect()
}

fn close(got: &[f64], want: &[f64], rel: f64) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= rel * w, "got {got:?}, want {want:?}");
    }
}

#[test]
fn friswell_example_5_9_1_isotropic_bearings() {
    // Printed in the book (Hz, converted to rad/s; 6 elements): at rest 13.79, 43.66, 114.1 Hz
    // (each double); at 4000 rev/min 13.59, 13.97, 40.07, 46.90, 95.52, 131.6 Hz. The printed
    // values have 4 significant figures, so the tolerance is 5e-4 relative.
    let mut r = two_disk(6, 1e6, 1e6);
    close(
        &freqs(&mut r, 0.0),
        &[86.66, 86.66, 274.31, 274.31, 716.78, 716.78],
        5e-4,
    );
    let w = 4000.0 * std::f64::consts::PI / 30.0;
    close(
        &freqs(&mut r, w),
        &[85.39, 87.80, 251.78, 294.71, 600.18, 827.08],
        5e-4,
    );
    // Gyroscopic splitting: the lower of each pair whirls backward.
    let m = modal(&mut r, w, &ModalOptions { modes: 6 });
    let whirls: Vec<Whirl> = m.points.iter().map(|p| p.whirl).collect();
    assert_eq!(
        whirls,
        [
            Whirl::Backward,
            Whirl::Forward,
            Whirl::Backward,
            Whirl::Forward,
            Whirl::Backward,
            Whirl::Forward
        ]
    );
}

#[test]
fn friswell_example_5_9_2_anisotropic_bearings() {
    // Example 5.9.2: kxx = 1 MN/m, kyy = 0.8 MN/m, 48 elements; printed (rad/s) at rest
    // 82.65, 86.66, 254.52, 274.31, 679.49, 716.79; at 4000 rev/min 82.33, 86.86, 239.64,
    // 287.25, 583.49, 806.89.
    let mut r = two_disk(48, 1e6, 0.8e6);
    close(
        &freqs(&mut r, 0.0),
        &[82.65, 86.66, 254.52, 274.31, 679.49, 716.79],
        5e-4,
    );
    let w = 4000.0 * std::f64::consts::PI / 30.0;
    close(
        &freqs(&mut r, w),
        &[82.33, 86.86, 239.64, 287.25, 583.49, 806.89],
        5e-4,
    );
}

/// The lowest undamped frequencies [rad/s] of the rotor at rest with x and y held at the
/// listed nodes (DOFs deleted: exact pinned supports), from M and K of the assembled rotor.
fn pinned_frequencies(r: &Rotor, pinned: &[usize], count: usize) -> Vec<f64> {
    let n = r.ndof();
    let keep: Vec<usize> = (0..n)
        .filter(|&i| !(pinned.contains(&(i / 4)) && i % 4 < 2))
        .collect();
    let m = nalgebra::DMatrix::from_fn(keep.len(), keep.len(), |i, j| r.mass()[(keep[i], keep[j])]);
    let k = nalgebra::DMatrix::from_fn(keep.len(), keep.len(), |i, j| {
        r.stiffness()[(keep[i], keep[j])]
    });
    let l = m.cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut ev: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    // Each frequency appears twice (x–z and y–z planes); keep one of each pair.
    ev.iter().step_by(2).take(count).map(|v| v.sqrt()).collect()
}

fn pinned_shaft(n: usize, shear: bool, rotary: bool, axial: f64) -> Rotor {
    let mut el = ShaftElement::new(1.0 / n as f64, 0.05, 0.02, STEEL);
    el.effects.shear = shear;
    el.effects.rotary_inertia = rotary;
    el.effects.gyroscopic = false;
    el.axial_force = axial;
    Rotor::new(vec![el; n], vec![], vec![]).unwrap()
}

/// Exact pinned–pinned bending frequency of mode `j` of a uniform Timoshenko beam (shear
/// coefficient κ, rotary inertia): the smaller root in ω² of
/// ρ²I/(κG) ω⁴ − (ρA + ρI k² (1 + E/(κG))) ω² + E I k⁴ = 0, k = jπ/L (Timoshenko 1921; Han,
/// Benaroya & Wei, J. Sound Vib. 225, 1999, eq. 61). Euler–Bernoulli: ω = k² √(EI/ρA).
fn exact_pinned(j: usize, timoshenko: bool) -> f64 {
    let e = ShaftElement::new(1.0, 0.05, 0.02, STEEL);
    let (a, i) = (e.area(), e.second_moment());
    let (rho, ey, g) = (STEEL.density, STEEL.youngs_modulus, STEEL.shear_modulus);
    let k = j as f64 * std::f64::consts::PI;
    if !timoshenko {
        return k * k * (ey * i / (rho * a)).sqrt();
    }
    let kg = e.shear_coefficient() * g;
    let qa = rho * rho * i / kg;
    let qb = -(rho * a + rho * i * k * k * (1.0 + ey / kg));
    let qc = ey * i * k.powi(4);
    let w2 = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    w2.sqrt()
}

/// Least-squares slope of log(error) against log(h).
fn slope(hs: &[f64], errs: &[f64]) -> f64 {
    let x: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let y: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let (mx, my) = (x.iter().sum::<f64>() / 3.0, y.iter().sum::<f64>() / 3.0);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

#[test]
fn pinned_pinned_frequencies_converge_with_observed_order() {
    // Third mode against the closed forms. Euler–Bernoulli (shear and rotary inertia off,
    // 4/8/16 elements): Hermite cubics with consistent mass converge as h⁴. Timoshenko (both
    // on, 16/32/64 elements): the φ-dependent interdependent-interpolation element converges
    // as h² (observed: φ = 12EI/(κGAL²) grows as h⁻², so the shear shape terms never vanish).
    for (timoshenko, meshes, order) in [(false, [4, 8, 16], 4.0), (true, [16, 32, 64], 2.0)] {
        let exact = exact_pinned(3, timoshenko);
        let mut errs = Vec::new();
        let hs: Vec<f64> = meshes.iter().map(|&n| 1.0 / n as f64).collect();
        for n in meshes {
            let r = pinned_shaft(n, timoshenko, timoshenko, 0.0);
            let w = pinned_frequencies(&r, &[0, n], 3)[2];
            errs.push((w - exact).abs() / exact);
        }
        let p = slope(&hs, &errs);
        assert!((p - order).abs() < 0.2, "order {p}, errors {errs:?}");
    }
    // Fine meshes: first mode to 1e-8 (EB, 64 elements) and 1e-5 (Timoshenko, 128).
    for (timoshenko, n, tol) in [(false, 64, 1e-8), (true, 128, 1e-5)] {
        let r = pinned_shaft(n, timoshenko, timoshenko, 0.0);
        let w = pinned_frequencies(&r, &[0, n], 1)[0];
        let e1 = exact_pinned(1, timoshenko);
        assert!((w - e1).abs() < tol * e1, "{w} vs {e1}");
    }
}

#[test]
fn axial_load_softens_to_euler_buckling() {
    // Pinned–pinned Euler–Bernoulli: ω₁(P)² = ω₁(0)² (1 + P / P_cr), P_cr = π² E I / L²
    // (Euler 1744); the FE geometric stiffness reproduces it to the mesh error (~1e-6 at 32
    // elements), and K(P) loses definiteness at P = −P_cr.
    let e = ShaftElement::new(1.0, 0.05, 0.02, STEEL);
    let pcr = std::f64::consts::PI.powi(2) * STEEL.youngs_modulus * e.second_moment();
    let n = 32;
    let w0 = pinned_frequencies(&pinned_shaft(n, false, false, 0.0), &[0, n], 1)[0];
    for frac in [-0.5, -0.9, 0.5] {
        let w = pinned_frequencies(&pinned_shaft(n, false, false, frac * pcr), &[0, n], 1)[0];
        let ratio = (w / w0).powi(2);
        assert!((ratio - (1.0 + frac)).abs() < 2e-5, "{frac}: {ratio}");
    }
    let stable = pinned_frequencies(&pinned_shaft(n, false, false, -0.9999 * pcr), &[0, n], 1);
    assert!(stable[0].is_finite() && stable[0] > 0.0);
    let buckled = pinned_frequencies(&pinned_shaft(n, false, false, -1.0001 * pcr), &[0, n], 1);
    assert!(buckled[0].is_nan(), "{buckled:?}");
}

/// A Jeffcott rotor from elements: a light shaft (0.5 m, 20 mm, 1 % of steel's density) on
/// stiff bearings (1 GN/m) with a point mass m at mid-span and an external damper c_e there.
/// Returns the rotor, the effective stiffness k at the mass and the effective mass.
fn jeffcott(m: f64, ce: f64, eta: f64) -> (Rotor, f64, f64) {
    let light = Material {
        density: STEEL.density * 1e-2,
        ..STEEL
    };
    let mut el = ShaftElement::new(0.25, 0.02, 0.0, light);
    el.effects = whirl::fe::ShaftEffects {
        shear: false,
        rotary_inertia: false,
        gyroscopic: false,
    };
    el.internal_damping = eta;
    let ks = 48.0 * STEEL.youngs_modulus * el.second_moment() / 0.5f64.powi(3);
    let kb = 1e9;
    let bearings = vec![
        Bearing::constant(0, [kb, 0.0, 0.0, kb], [0.0; 4]),
        Bearing::constant(2, [kb, 0.0, 0.0, kb], [0.0; 4]),
        Bearing::constant(1, [0.0; 4], [ce, 0.0, 0.0, ce]),
    ];
    // Rayleigh's effective mass of the shaft (17/35 of it) corrects ω_n to O((m_s/m)²).
    let m_eff = m + 17.0 / 35.0 * 2.0 * el.mass_total();
    // The shaft spring k_s in series with the two bearings (2 k_b): k = k_s 2k_b / (k_s + 2k_b).
    let k = ks * 2.0 * kb / (ks + 2.0 * kb);
    let r = Rotor::new(vec![el; 2], vec![Disk::point_mass(1, m)], bearings).unwrap();
    (r, k, m_eff)
}

#[test]
fn jeffcott_internal_damping_threshold() {
    // Ω_th = ω_n (1 + c_e / c_i), c_i = η k (Friswell et al. 2010, §3.8; Zorzi & Nelson 1977).
    // The element Jeffcott differs from the ideal one by the shaft mass (1e-3 of m, corrected to
    // first order by Rayleigh's 17/35) and the bearings in series (corrected above): 2e-4.
    let (m, ce, eta) = (10.0, 20.0, 1e-4);
    let (mut r, k, m_eff) = jeffcott(m, ce, eta);
    let wn = (k / m_eff).sqrt();
    // Internal damping acts on the shaft spring only: in series with the bearings its
    // equivalent at the mass is c_i = η k · 2k_b / (k_s + 2k_b) (first order in η).
    let ks = 48.0 * STEEL.youngs_modulus * std::f64::consts::PI / 64.0 * 0.02f64.powi(4) / 0.125;
    let ci = eta * k * 2e9 / (ks + 2e9);
    let want = wn * (1.0 + ce / ci);
    let speeds: Vec<f64> = (0..=40).map(|i| i as f64 * 0.1 * want).collect();
    let s = stability(&mut r, &speeds, 2);
    let got = s.threshold_speed.expect("unstable above the threshold");
    assert!((got - want).abs() < 2e-4 * want, "{got} vs {want}");
    // Below it the forward mode's log decrement is positive, above it negative.
    let below = modal(&mut r, 0.9 * want, &ModalOptions { modes: 2 });
    let above = modal(&mut r, 1.1 * want, &ModalOptions { modes: 2 });
    let fwd = |res: &whirl::modal::ModalResult| {
        res.points
            .iter()
            .find(|p| p.whirl == Whirl::Forward)
            .unwrap()
            .log_dec
    };
    assert!(fwd(&below) > 0.0 && fwd(&above) < 0.0);
}

#[test]
fn jeffcott_unbalance_response_matches_closed_form() {
    // |r| = m e Ω² / √((k − mΩ²)² + (cΩ)²), a circular forward orbit (Friswell et al. 2010,
    // eq. 3.59), with k and m the effective values above. Tolerance 2e-4 for the remaining
    // shaft-mass effects.
    let (m, ce) = (10.0, 50.0);
    let (r, k, m) = jeffcott(m, ce, 0.0);
    let me = 1e-4;
    let speeds: Vec<f64> = (1..=60).map(|i| i as f64 * 10.0).collect();
    let res = unbalance_response(
        &r,
        &[Unbalance {
            node: 1,
            magnitude: me,
            phase: 0.3,
        }],
        &speeds,
        &[1],
    );
    assert!(res.status.is_success());
    for p in &res.points {
        let w = p.speed;
        let want = me * w * w / ((k - m * w * w).powi(2) + (ce * w).powi(2)).sqrt();
        let got = &p.responses[0];
        assert!(
            (got.x_amplitude - want).abs() < 2e-4 * want,
            "{w}: {got:?} {want}"
        );
        assert!((got.y_amplitude - want).abs() < 2e-4 * want);
        assert!((got.major - want).abs() < 2e-4 * want);
        // y lags x by 90° for a forward circular orbit.
        let lag = (got.x_phase - got.y_phase).rem_euclid(2.0 * std::f64::consts::PI);
        assert!((lag - std::f64::consts::FRAC_PI_2).abs() < 1e-6, "{lag}");
    }
}

#[test]
fn campbell_tracks_modes_and_locates_critical_speeds() {
    // Example 5.9.2 rotor (anisotropic bearings) over 0–4000 rev/min: the tracked modes at the
    // top speed are the book's values (as in the test above), and every located 1X critical
    // speed satisfies ω_d(Ω*) = Ω* in an independent modal solve there (refinement to 1e-9).
    let mut r = two_disk(6, 1e6, 0.8e6);
    let top = 4000.0 * std::f64::consts::PI / 30.0;
    let speeds: Vec<f64> = (0..=20).map(|i| i as f64 * top / 20.0).collect();
    let c = campbell(&mut r, &speeds, &CampbellOptions::default());
    assert!(c.status.is_success());
    assert_eq!(c.points.len(), 21 * 6);
    // The six lowest modes stay the six lowest over the range: every track is continuous.
    // (At rest the double modes are any combination of their forward and backward parts, so
    // the first step's MAC is only required to show the same pair, > 0.5.)
    assert!(
        c.points.iter().all(|p| p.continuity > 0.5),
        "{:?}",
        c.points.iter().map(|p| p.continuity).collect::<Vec<_>>()
    );
    let mut at_top: Vec<f64> = c.points[20 * 6..]
        .iter()
        .map(|p| p.natural_frequency)
        .collect();
    at_top.sort_by(|a, b| a.total_cmp(b));
    let direct = freqs(&mut r, top);
    close(&at_top, &direct, 1e-12);
    // Two modes below 419 rad/s (the first two pairs cross 1X, 4 crossings up to mode 4).
    assert!(c.critical_speeds.len() >= 4, "{:?}", c.critical_speeds);
    for cs in &c.critical_speeds {
        let m = modal(&mut r, cs.speed, &ModalOptions { modes: 8 });
        let best = m
            .points
            .iter()
            .map(|p| (p.damped_frequency - cs.speed).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9 * cs.speed, "{cs:?}: {best}");
    }
    // Tracks are continuous: no jump above 10 % of the frequency between neighbours.
    for t in 0..6 {
        let f: Vec<f64> = c
            .points
            .iter()
            .filter(|p| p.mode == t)
            .map(|p| p.damped_frequency)
            .collect();
        for w in f.windows(2) {
            assert!((w[1] - w[0]).abs() < 0.1 * w[0], "mode {t}: {f:?}");
        }
    }
}

#[test]
fn unbalance_response_matches_rk4_steady_state() {
    // The two-disk rotor (Example 5.9.5's damped bearings, c = 3 kN·s/m) with an unbalance of
    // 1e-4 kg·m on disk 2 at 300 rad/s, integrated from rest by classical RK4 (written here,
    // dt = 2e-6 s, 4 s, well inside the stability limit of the highest mode) until the
    // transient has decayed (slowest decay rate ≈ 3/s, e^{-12} left); its last-period
    // x amplitude at both disks against the frequency-domain solve: 1e-6 relative.
    let n = 6;
    let el = ShaftElement::new(1.5 / n as f64, 0.05, 0.0, STEEL);
    let disks = vec![
        Disk::from_geometry(2, &STEEL, 0.07, 0.28, 0.05),
        Disk::from_geometry(4, &STEEL, 0.07, 0.35, 0.05),
    ];
    let b = |node| Bearing::constant(node, [1e6, 0.0, 0.0, 1e6], [3e3, 0.0, 0.0, 3e3]);
    let mut r = Rotor::new(vec![el; n], disks, vec![b(0), b(n)]).unwrap();
    let w = 300.0;
    r.set_speed(w);
    let me = 1e-4;
    let res = unbalance_response(
        &r,
        &[Unbalance {
            node: 4,
            magnitude: me,
            phase: 0.0,
        }],
        &[w],
        &[2, 4],
    );
    let nd = r.ndof();
    let minv = nalgebra::DMatrix::from_fn(nd, nd, |i, j| r.mass()[(i, j)])
        .try_inverse()
        .unwrap();
    let kk = nalgebra::DMatrix::from_fn(nd, nd, |i, j| r.stiffness()[(i, j)]);
    let cc = nalgebra::DMatrix::from_fn(nd, nd, |i, j| r.damping()[(i, j)]);
    let (a_k, a_c) = (&minv * kk, &minv * cc);
    let f0 = me * w * w;
    let rhs = |t: f64, q: &nalgebra::DVector<f64>, v: &nalgebra::DVector<f64>| {
        let mut f = nalgebra::DVector::zeros(nd);
        f[16] = f0 * (w * t).cos();
        f[17] = f0 * (w * t).sin();
        (v.clone(), &minv * f - &a_k * q - &a_c * v)
    };
    let dt = 2e-6;
    let period = 2.0 * std::f64::consts::PI / w;
    let t_end = 4.0;
    let steps = (t_end / dt) as usize;
    let mut q = nalgebra::DVector::zeros(nd);
    let mut v = nalgebra::DVector::zeros(nd);
    let mut peak = [0.0f64; 2];
    for s in 0..steps {
        let t = s as f64 * dt;
        let (k1q, k1v) = rhs(t, &q, &v);
        let (k2q, k2v) = rhs(
            t + dt / 2.0,
            &(&q + &k1q * (dt / 2.0)),
            &(&v + &k1v * (dt / 2.0)),
        );
        let (k3q, k3v) = rhs(
            t + dt / 2.0,
            &(&q + &k2q * (dt / 2.0)),
            &(&v + &k2v * (dt / 2.0)),
        );
        let (k4q, k4v) = rhs(t + dt, &(&q + &k3q * dt), &(&v + &k3v * dt));
        q += (k1q + &k2q * 2.0 + &k3q * 2.0 + k4q) * (dt / 6.0);
        v += (k1v + &k2v * 2.0 + &k3v * 2.0 + k4v) * (dt / 6.0);
        if t + dt > t_end - period {
            peak[0] = peak[0].max(q[8].abs());
            peak[1] = peak[1].max(q[16].abs());
        }
    }
    for (k, p) in peak.iter().enumerate() {
        let want = res.points[0].responses[k].x_amplitude;
        assert!((p - want).abs() < 1e-6 * want, "{k}: {p} vs {want}");
    }
}

#[test]
fn shift_invert_arnoldi_matches_the_dense_eigensolver() {
    // Independent method: the full dense eigendecomposition of the state matrix. The 48-element
    // Example 5.9.2 rotor (392 states) at 4000 rev/min, with damped, cross-coupled bearings.
    let n = 48;
    let el = ShaftElement::new(1.5 / n as f64, 0.05, 0.0, STEEL);
    let disks = vec![
        Disk::from_geometry(16, &STEEL, 0.07, 0.28, 0.05),
        Disk::from_geometry(32, &STEEL, 0.07, 0.35, 0.05),
    ];
    let b = |node| Bearing::constant(node, [1e6, 2e5, -2e5, 0.8e6], [300.0, 0.0, 0.0, 200.0]);
    let mut r = Rotor::new(vec![el; n], disks, vec![b(0), b(n)]).unwrap();
    r.set_speed(418.879);
    let opts = ModalOptions { modes: 12 };
    let fast = whirl::modal::modal::arnoldi_modes(&r, 12).expect("converges");
    let dense = whirl::modal::modal::dense_modes(&r, &opts).unwrap();
    // Relative residual ‖(λ²M + λC + K) φ‖ / (‖K‖_row |φ|) of an eigenpair.
    type C = whirl::linalg::C64;
    let resid = |l: C, phi: &[C]| {
        let nd = r.ndof();
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for i in 0..nd {
            let mut acc = C::new(0.0, 0.0);
            for j in 0..nd {
                let a = l * l * r.mass()[(i, j)] + l * r.damping()[(i, j)] + r.stiffness()[(i, j)];
                acc += phi[j] * a;
                den = den.max(r.stiffness()[(i, j)].abs());
            }
            num = num.max(acc.norm());
        }
        let pn = phi.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        num / (den * pn)
    };
    for ((l, shape), d) in fast.iter().zip(&dense) {
        let dl = C::new(d.eigenvalue[0], d.eigenvalue[1]);
        // The two agree to 1e-8 |λ| (the dense QR's own error is ~ε‖A‖) ...
        assert!((*l - dl).norm() < 1e-8 * dl.norm(), "{l:?} vs {dl:?}");
        assert!(whirl::modal::modal::mac(shape, &d.shape) > 1.0 - 1e-8);
        // ... and Arnoldi's pairs satisfy the quadratic eigenproblem to rounding.
        assert!(resid(*l, shape) < 1e-10, "{}", resid(*l, shape));
    }
}

/// A light pinned asymmetric shaft (0.5 m, 16 elements, I₂ = 1.5 I₁) with a 10 kg point mass
/// at mid-span: rotating frame, no gyroscopic or rotary inertia, no damping.
fn asymmetric(gyro: bool) -> (whirl::fe::AsymmetricRotor, [f64; 2]) {
    let light = Material {
        density: STEEL.density * 1e-2,
        ..STEEL
    };
    let mut el = ShaftElement::new(0.5 / 16.0, 0.02, 0.0, light);
    el.effects = whirl::fe::ShaftEffects {
        shear: false,
        rotary_inertia: gyro,
        gyroscopic: gyro,
    };
    let i1 = el.second_moment();
    let els = vec![
        whirl::fe::AsymmetricShaftElement {
            shaft: el,
            second_moments: [i1, 1.5 * i1],
        };
        16
    ];
    let kb = 1e9;
    let bearings = vec![
        Bearing::constant(0, [kb, 0.0, 0.0, kb], [0.0; 4]),
        Bearing::constant(16, [kb, 0.0, 0.0, kb], [0.0; 4]),
    ];
    let r =
        whirl::fe::AsymmetricRotor::new(els, vec![Disk::point_mass(8, 10.0)], bearings).unwrap();
    (r, [i1, 1.5 * i1])
}

#[test]
fn asymmetric_shaft_is_unstable_between_its_critical_speeds() {
    // Rotating-frame stiffness asymmetry (Choi, Pierre & Ulsoy 1992; Friswell et al. 2010
    // §3.9): an undamped asymmetric Jeffcott rotor is unstable for √(k₁/m) < Ω < √(k₂/m).
    // Reference: k_i = 48 E I_i / L³ in series with the bearings and Rayleigh's effective mass
    // (as in the Jeffcott tests above; 2e-4). The band edges are located by bisection.
    use whirl::modal::stability_map::growth_rate;
    let (r, [i1, i2]) = asymmetric(false);
    let m_eff = 10.0 + 17.0 / 35.0 * (r.base.total_mass() - 10.0);
    let crit = |i: f64| {
        let ks = 48.0 * STEEL.youngs_modulus * i / 0.125;
        let k = ks * 2e9 / (ks + 2e9);
        (k / m_eff).sqrt()
    };
    let (w1, w2) = (crit(i1), crit(i2));
    let unstable = |s: f64| growth_rate(&r, s, 0.0).unwrap() > 0.0;
    assert!(
        !unstable(0.95 * w1) && unstable(1.05 * w1) && unstable(0.95 * w2) && !unstable(1.05 * w2)
    );
    let edge = |mut lo: f64, mut hi: f64, rising: bool| {
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if unstable(mid) == rising {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let e1 = edge(0.95 * w1, 1.05 * w1, true);
    let e2 = edge(0.95 * w2, 1.05 * w2, false);
    assert!((e1 - w1).abs() < 2e-4 * w1, "{e1} vs {w1}");
    assert!((e2 - w2).abs() < 2e-4 * w2, "{e2} vs {w2}");
}

#[test]
fn asymmetric_shaft_buckles_at_the_euler_load_of_its_weaker_plane() {
    // At rest, compression beyond P_cr = π² E I₁ / L² (the weaker plane; pinned ends, bearings
    // 1 GN/m ≈ rigid) makes the shaft diverge; the map is stable just below it (1e-3 margin
    // for the bearing compliance and the 16-element mesh).
    use whirl::modal::stability_map::{growth_rate, stability_map};
    let (r, [i1, _]) = asymmetric(true);
    let pcr = std::f64::consts::PI.powi(2) * STEEL.youngs_modulus * i1 / 0.25;
    assert_eq!(growth_rate(&r, 0.0, -0.998 * pcr).unwrap(), 0.0);
    assert!(growth_rate(&r, 0.0, -1.002 * pcr).unwrap() > 0.0);
    let map = stability_map(&r, &[0.0, 100.0, 300.0], &[0.0, -0.5 * pcr, -1.1 * pcr]);
    assert!(map.status.is_success());
    assert_eq!(map.points.len(), 9);
    // Beyond P_cr the band is 0 ≤ Ω < ω₂(P) (ω₁(P)² < 0): unstable at 0 and 100 rad/s, and
    // stabilised by Coriolis coupling above ω₂(P) ≈ √0.4 ω₁ ≈ 160 rad/s (both rotating-frame
    // stiffnesses negative). Without load, 300 rad/s lies inside √(k₁/m) < Ω < √(k₂/m).
    let stable: Vec<bool> = map.points.iter().map(|p| p.stable).collect();
    assert_eq!(
        stable,
        [true, true, false, true, true, false, false, true, true],
        "{:?}",
        map.points
    );
}

// ---------------------------------------------------------------------------------------
// Tapered (conical) shaft elements.

fn rel_diff(a: &whirl::fe::shaft::Mat8, b: &whirl::fe::shaft::Mat8) -> f64 {
    (a - b).norm() / b.norm()
}

/// The quadrature path with equal ends reproduces the closed-form uniform matrices.
#[test]
fn tapered_element_with_equal_ends_is_the_uniform_element() {
    for (shear, rotary) in [(true, true), (false, true), (true, false), (false, false)] {
        for (l, od, id) in [(0.3, 0.06, 0.02), (0.05, 0.2, 0.0), (0.5, 0.1, 0.09)] {
            let mut e = ShaftElement::new(l, od, id, STEEL);
            e.effects.shear = shear;
            e.effects.rotary_inertia = rotary;
            let dm = rel_diff(&e.mass_quadrature(), &e.mass());
            let dk = rel_diff(&e.stiffness_quadrature(), &e.stiffness());
            let dg = rel_diff(&e.gyroscopic_quadrature(), &e.gyroscopic());
            assert!(
                dm < 1e-12 && dk < 1e-12 && dg < 1e-12,
                "{dm:e} {dk:e} {dg:e}"
            );
        }
    }
}

/// ROSS's documented conical element (`ShaftElement(L=0.5, idl=0.05, idr=0.05, odl=0.1,
/// odr=0.15, material=steel)`, docstrings of `M()`, `K()`, `G()`, 8 printed decimals): the
/// closed-form Genta–Gugliotta matrices, against our quadrature with the same φ choice.
#[test]
fn tapered_element_matches_ross_documented_matrices() {
    let e = ShaftElement::tapered(0.5, 0.1, 0.05, 0.15, 0.05, STEEL);
    let (m, k, g) = (e.mass(), e.stiffness(), e.gyroscopic());
    let want_m = [
        (0, 0, 11.36986417),
        (0, 3, 0.86197637),
        (1, 2, -0.86197637),
        (2, 2, 0.08667495),
        (3, 3, 0.08667495),
        (0, 1, 0.0),
    ];
    for (i, j, v) in want_m {
        assert!(
            (m[(i, j)] - v).abs() < 1e-8,
            "M[{i},{j}] = {} vs {v}",
            m[(i, j)]
        );
    }
    let want_k = [
        (0, 0, 219.96144416),
        (0, 3, 41.29754659),
        (1, 2, -41.29754659),
        (2, 2, 12.23526375),
        (3, 3, 12.23526375),
    ];
    for (i, j, v) in want_k {
        let got = k[(i, j)] / 1e6;
        assert!((got - v).abs() < 1e-8, "K[{i},{j}]/1e6 = {got} vs {v}");
    }
    let want_g = [
        (0, 1, 0.30940809),
        (1, 0, -0.30940809),
        (0, 2, -0.01085902),
        (2, 0, 0.01085902),
        (1, 3, -0.01085902),
        (2, 3, 0.0067206),
        (3, 2, -0.0067206),
    ];
    for (i, j, v) in want_g {
        assert!(
            (g[(i, j)] - v).abs() < 1e-8,
            "G[{i},{j}] = {} vs {v}",
            g[(i, j)]
        );
    }
}

/// The mass of a tapered element is that of the frustum, ρ π L/12 [(D₁² + D₁D₂ + D₂²) −
/// (d₁² + d₁d₂ + d₂²)], both from `mass_total` and as the rigid-translation energy of M.
#[test]
fn tapered_element_mass_is_the_frustum() {
    let (l, d1, d2, i1, i2) = (0.4, 0.12, 0.07, 0.03, 0.05);
    let mut e = ShaftElement::tapered(l, d1, i1, d2, i2, STEEL);
    let frustum = STEEL.density * std::f64::consts::PI * l / 12.0
        * ((d1 * d1 + d1 * d2 + d2 * d2) - (i1 * i1 + i1 * i2 + i2 * i2));
    assert!((e.mass_total() - frustum).abs() < 1e-12 * frustum);
    for rotary in [true, false] {
        e.effects.rotary_inertia = rotary;
        let m = e.mass();
        for (a, b) in [(0, 4), (1, 5)] {
            let mut u = nalgebra::SVector::<f64, 8>::zeros();
            u[a] = 1.0;
            u[b] = 1.0;
            let got = (u.transpose() * m * u)[0];
            assert!(
                (got - frustum).abs() < 1e-12 * frustum,
                "{got} vs {frustum}"
            );
        }
    }
    // Rigid translation and tilt store no strain energy in the tapered K either.
    let k = e.stiffness();
    let mut u = nalgebra::SVector::<f64, 8>::zeros();
    u[0] = 1.0;
    u[4] = 1.0;
    assert!((k * u).norm() < 1e-6 * k.norm());
    let mut r = nalgebra::SVector::<f64, 8>::zeros();
    r[3] = 1.0;
    r[7] = 1.0;
    r[4] = l;
    assert!(
        (k * r).norm() < 1e-9 * k.norm(),
        "{}",
        (k * r).norm() / k.norm()
    );
}

/// Cantilever bending frequencies [rad/s] of a chain of elements in one plane (x–z: DOFs
/// x, θy of each node), clamped at node 0, from the element M and K.
fn cantilever_frequencies(elements: &[ShaftElement], count: usize) -> Vec<f64> {
    let n = 2 * elements.len();
    let mut m = nalgebra::DMatrix::<f64>::zeros(n + 2, n + 2);
    let mut k = nalgebra::DMatrix::<f64>::zeros(n + 2, n + 2);
    let plane = [0usize, 3, 4, 7];
    for (e, el) in elements.iter().enumerate() {
        let (me, ke) = (el.mass(), el.stiffness());
        for a in 0..4 {
            for b in 0..4 {
                m[(2 * e + a, 2 * e + b)] += me[(plane[a], plane[b])];
                k[(2 * e + a, 2 * e + b)] += ke[(plane[a], plane[b])];
            }
        }
    }
    let m = m.view((2, 2), (n, n)).into_owned();
    let k = k.view((2, 2), (n, n)).into_owned();
    let li = m.cholesky().unwrap().l().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut ev: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    ev.iter().take(count).map(|v| v.sqrt()).collect()
}

/// A hollow conical cantilever (1 m; outer 100 → 40 mm, bore 20 → 30 mm) in `n` tapered
/// elements, or in `n` uniform elements of the mid-element diameters (a stepped shaft).
fn cone(n: usize, tapered: bool, timoshenko: bool) -> Vec<ShaftElement> {
    let (l, o1, o2, i1, i2) = (1.0, 0.10, 0.04, 0.02, 0.03);
    let d = |x: f64| (o1 + (o2 - o1) * x, i1 + (i2 - i1) * x);
    (0..n)
        .map(|j| {
            let (a, b) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
            let mut e = if tapered {
                let ((oa, ia), (ob, ib)) = (d(a), d(b));
                ShaftElement::tapered(l / n as f64, oa, ia, ob, ib, STEEL)
            } else {
                let (om, im) = d(0.5 * (a + b));
                ShaftElement::new(l / n as f64, om, im, STEEL)
            };
            e.effects.shear = timoshenko;
            e.effects.rotary_inertia = timoshenko;
            e.effects.gyroscopic = false;
            e
        })
        .collect()
}

/// The conical cantilever converges under refinement of the tapered mesh to the limit of a
/// second, independent discretisation: stepped uniform elements (closed-form matrices,
/// piecewise-constant diameters; its O(h²) error removed by two Richardson steps over
/// 160/320/640 elements). Euler–Bernoulli: order 4, 40 tapered elements within 1e-5 on the
/// first four frequencies. Timoshenko with rotary inertia: order 2 as for the uniform element
/// (constant shear strain per element), 640 tapered elements within 1e-5.
#[test]
fn conical_cantilever_converges_to_the_stepped_shaft_limit() {
    for (timoshenko, meshes, fine, order) in [
        (false, vec![10, 20, 40], 40, 4.0),
        (true, vec![20, 40, 80, 160], 640, 2.0),
    ] {
        let s: Vec<Vec<f64>> = [160, 320, 640]
            .iter()
            .map(|&n| cantilever_frequencies(&cone(n, false, timoshenko), 4))
            .collect();
        let r1: Vec<f64> = (0..4).map(|j| (4.0 * s[1][j] - s[0][j]) / 3.0).collect();
        let r2: Vec<f64> = (0..4).map(|j| (4.0 * s[2][j] - s[1][j]) / 3.0).collect();
        let stepped: Vec<f64> = (0..4).map(|j| (16.0 * r2[j] - r1[j]) / 15.0).collect();
        let err = |n: usize| {
            let t = cantilever_frequencies(&cone(n, true, timoshenko), 4);
            (0..4)
                .map(|j| ((t[j] - stepped[j]) / stepped[j]).abs())
                .fold(0.0, f64::max)
        };
        let errs: Vec<f64> = meshes.iter().map(|&n| err(n)).collect();
        let hs: Vec<f64> = meshes.iter().map(|&n| 1.0 / n as f64).collect();
        let p = slope(&hs, &errs);
        let e_fine = err(fine);
        eprintln!(
            "timoshenko {timoshenko}: limit {stepped:?} rad/s, errors {errs:?}, order {p:.2}, \
             {fine} elements {e_fine:e}"
        );
        assert!((p - order).abs() < 0.35, "order {p}, errors {errs:?}");
        assert!(e_fine < 1e-5, "{e_fine:e}");
    }
}

/// A study-file conical section `{ length, outer_diameter, outer_diameter_right,
/// inner_diameter, inner_diameter_right, elements }` becomes `elements` tapered elements with
/// linearly interpolated end diameters, continuous from element to element, whose masses sum
/// to the frustum's.
#[test]
fn study_conical_section_is_split_into_tapered_elements() {
    let text = "name = \"t\"\n[model]\nkind = \"rotor\"\n\
        material = { density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }\n\
        shaft = [ { length = 0.5, outer_diameter = 0.08, outer_diameter_right = 0.05, \
        inner_diameter = 0.02, inner_diameter_right = 0.03, elements = 4 }, \
        { length = 0.2, outer_diameter = 0.05, inner_diameter = 0.03, elements = 2 } ]\n\
        [[analysis]]\nname = \"m\"\nkind = \"modal\"\nspeed = 0.0\n";
    let study = whirl::study::resolve("t.toml", text).unwrap();
    let whirl::study::dynamics::Model::Rotor(model) = &study.model else {
        panic!("not a rotor");
    };
    let els: Vec<&ShaftElement> = model.rotor.elements().iter().map(|(_, e)| e).collect();
    assert_eq!(els.len(), 6);
    for (j, e) in els[..4].iter().enumerate() {
        let x = |k: usize| k as f64 / 4.0;
        let want = ShaftElement::tapered(
            0.125,
            0.08 - 0.03 * x(j),
            0.02 + 0.01 * x(j),
            0.08 - 0.03 * x(j + 1),
            0.02 + 0.01 * x(j + 1),
            STEEL,
        );
        assert!((e.outer_diameter - want.outer_diameter).abs() < 1e-15);
        assert!((e.outer_diameter_right - want.outer_diameter_right).abs() < 1e-15);
        assert!((e.inner_diameter - want.inner_diameter).abs() < 1e-15);
        assert!((e.inner_diameter_right - want.inner_diameter_right).abs() < 1e-15);
        assert!(!e.is_uniform());
    }
    for w in els.windows(2) {
        assert_eq!(w[0].outer_diameter_right, w[1].outer_diameter);
        assert_eq!(w[0].inner_diameter_right, w[1].inner_diameter);
    }
    assert!(els[4].is_uniform() && els[5].is_uniform());
    let sq = |a: f64, b: f64| a * a + a * b + b * b;
    let frustum =
        STEEL.density * std::f64::consts::PI * 0.5 / 12.0 * (sq(0.08, 0.05) - sq(0.02, 0.03));
    let got: f64 = els[..4].iter().map(|e| e.mass_total()).sum();
    assert!(
        (got - frustum).abs() < 1e-12 * frustum,
        "{got} vs {frustum}"
    );
}

/// `Rotor::sparse_matrices_at` assembles by the same loops as the dense matrices: on a rotor
/// with every kind of part (tapered and concentric elements, internal damping, disks, a point
/// mass, speed tables, a bearing between nodes, axial bearings, lateral and 6-DOF nodes), M and
/// the speed-0 C and K equal the dense ones exactly (the same additions in the same order), and
/// C(Ω), K(Ω) to 1e-15 of each column's largest entry (Ω Σ G_e against Σ Ω G_e: one rounding).
/// The pattern is the same at every speed.
#[test]
fn sparse_matrices_equal_the_dense_ones() {
    use whirl::fe::{AxialBearing, Coefficient, DofSet};
    let mut damped = ShaftElement::new(0.1, 0.05, 0.01, STEEL);
    damped.internal_damping = 3e-4;
    damped.axial_force = -2e4;
    let elements = vec![
        (0, ShaftElement::tapered(0.08, 0.06, 0.0, 0.05, 0.0, STEEL)),
        (1, damped.clone()),
        (1, ShaftElement::new(0.1, 0.08, 0.05, STEEL)),
        (2, damped.clone()),
        (3, ShaftElement::new(0.12, 0.05, 0.0, STEEL)),
        (4, damped),
    ];
    let disks = vec![
        Disk::from_geometry(2, &STEEL, 0.04, 0.3, 0.05),
        Disk::point_mass(4, 3.0),
    ];
    let table = Bearing {
        node: 0,
        to_node: None,
        speeds: vec![100.0, 400.0, 900.0],
        stiffness: [
            Coefficient::Pchip(vec![1e7, 1.4e7, 2e7]),
            Coefficient::Table(vec![0.0, 1e5, 3e5]),
            Coefficient::Constant(-2e5),
            Coefficient::Pchip(vec![1.2e7, 1.3e7, 1.9e7]),
        ],
        damping: [
            Coefficient::Constant(1e3),
            Coefficient::Constant(0.0),
            Coefficient::Constant(0.0),
            Coefficient::Table(vec![900.0, 1100.0, 1400.0]),
        ],
    };
    let link = Bearing {
        to_node: Some(3),
        ..Bearing::constant(5, [5e6, 0.0, 0.0, 5e6], [50.0, 0.0, 0.0, 50.0])
    };
    for dofs in [DofSet::Lateral, DofSet::LateralAxialTorsional] {
        let axial = if dofs == DofSet::Lateral {
            vec![]
        } else {
            vec![
                AxialBearing::constant(0, 3e8, 2e3),
                AxialBearing {
                    to_node: Some(2),
                    ..AxialBearing::constant(5, 1e7, 0.0)
                },
            ]
        };
        let r = Rotor::with_dofs(
            elements.clone(),
            disks.clone(),
            vec![table.clone(), link.clone()],
            axial,
            dofs,
        )
        .unwrap();
        let pattern = |m: &faer::sparse::SparseColMat<usize, f64>| {
            (
                m.symbolic().col_ptr().to_vec(),
                m.symbolic().row_idx().to_vec(),
            )
        };
        let base = r.sparse_matrices_at(0.0);
        for speed in [0.0, 250.0, 628.3185307179587, 1500.0] {
            let s = r.sparse_matrices_at(speed);
            let (c, k) = r.matrices_at(speed);
            for (name, sp, de, exact) in [
                ("M", &s.mass, r.mass(), true),
                ("C", &s.damping, &c, speed == 0.0),
                ("K", &s.stiffness, &k, speed == 0.0),
            ] {
                assert_sparse_equals_dense(&format!("{dofs:?} {name} at {speed}"), sp, de, exact);
            }
            assert_eq!(pattern(&s.damping), pattern(&base.damping));
            assert_eq!(pattern(&s.stiffness), pattern(&base.stiffness));
        }
        eprintln!(
            "{dofs:?}: n = {}, nnz M {}, C {}, K {} (dense {})",
            r.ndof(),
            base.mass.compute_nnz(),
            base.damping.compute_nnz(),
            base.stiffness.compute_nnz(),
            r.ndof() * r.ndof()
        );
    }
}

/// Regression: the state matrix of this isotropic 20-element two-disk rotor at rest (168
/// states) made faer 0.24's QR loop forever in `stability`; `linalg::eigenvalues` now runs
/// nalgebra's bounded Schur iteration first. Reference: the lowest eigenvalues from the
/// independent shift-invert Arnoldi path of `modal` (its Ritz residuals ≤ 1e-10 |θ|) — every one
/// is among the full spectrum to 1e-8 (the dense QR on the balanced state matrix), and the
/// damped rotor is stable.
#[test]
fn stability_of_an_isotropic_rotor_at_rest_returns() {
    let steel = Material {
        density: 7810.0,
        youngs_modulus: 211e9,
        shear_modulus: 81.2e9,
    };
    let el = ShaftElement::new(0.05, 0.02, 0.0, steel);
    let b = |n| Bearing::constant(n, [1e7, 0.0, 0.0, 1e7], [1e3, 0.0, 0.0, 1e3]);
    let mut r = Rotor::new(
        vec![el; 20],
        vec![
            Disk::new(0, 20.0, 0.1, 0.05),
            Disk::new(20, 20.0, 0.1, 0.05),
        ],
        vec![b(0), b(20)],
    )
    .unwrap();
    let s = stability(&mut r, &[0.0, 1.0], 4);
    assert!(
        s.status.is_success() && s.threshold_speed.is_none(),
        "{s:?}"
    );
    r.set_speed(0.0);
    let all = whirl::modal::modal::eigenvalues(&r).unwrap();
    let low = modal(&mut r, 0.0, &ModalOptions { modes: 6 });
    for m in &low.points {
        let l = whirl::linalg::C64::new(m.eigenvalue[0], m.eigenvalue[1]);
        let d = all
            .iter()
            .map(|z| (*z - l).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-8 * l.norm(), "{l} not in the spectrum ({d})");
    }
}

/// Regression: faer 0.24's dense eigendecomposition never returned on this 17-element rotor at
/// rest (144 states, below the dense limit); `modal::dense_eigenpairs` takes the eigenvalues
/// from the bounded, balanced QR and each vector by inverse iteration on the pencil.
/// Reference: the independent shift-invert Arnoldi path (Ritz residuals ≤ 1e-10 |θ|) for the
/// eigenvalues (1e-9), and every dense pair's residual ‖T(λ)φ‖ ≤ 1e-9 ‖T(λ)‖ ‖φ‖; the double
/// eigenvalues of the isotropic rotor at rest get two independent vectors (MAC < 1e-6).
#[test]
fn dense_modes_of_an_isotropic_rotor_at_rest_return() {
    use whirl::modal::modal::{arnoldi_modes, dense_eigenpairs, mac};
    let mut r = end_disk_rotor(1e7);
    r.set_speed(0.0);
    let (m, c, k) = (r.mass(), r.damping(), r.stiffness());
    let dense = dense_eigenpairs(m, c, k, 6).unwrap();
    let fast = arnoldi_modes(&r, 6).unwrap();
    for ((l, phi), (la, _)) in dense.iter().zip(&fast) {
        assert!((*l - *la).norm() < 1e-9 * la.norm(), "{l} vs {la}");
        assert!(pencil_residual(m, c, k, *l, phi) <= 1e-9, "residual of {l}");
    }
    for pair in dense.chunks(2) {
        assert!(
            mac(&pair[0].1, &pair[1].1) < 1e-6,
            "a double eigenvalue, two vectors"
        );
    }
}

/// Regression: a single-vector Krylov space holds one direction of each double eigenspace, so
/// shift-invert Arnoldi on the isotropic 17-element rotor at rest with the shift σ = 0 returned
/// the first double eigenvalue (420 rad/s) once and the next (679 rad/s) in its place. The
/// quarter-turn symmetry of the rotor (`modal::axisymmetry`) now supplies the second copy:
/// the 6 eigenvalues equal the dense solver's (1e-9, reference: the bounded dense QR of the
/// state matrix), and each double gets two independent shapes (MAC < 0.9), each a mode
/// (‖T(λ)φ‖ ≤ 1e-9 ‖T(λ)‖ ‖φ‖). With an anisotropic bearing nothing is added.
#[test]
fn arnoldi_gets_both_copies_of_double_eigenvalues_at_rest() {
    use whirl::linalg::arnoldi::ArnoldiOptions;
    use whirl::modal::modal::{arnoldi_modes_with, dense_eigenpairs, mac};
    let at_zero = ArnoldiOptions {
        shift: Some(0.0),
        ..ArnoldiOptions::for_count(6)
    };
    let r = end_disk_rotor(1e7);
    let (m, c, k) = (r.mass(), r.damping(), r.stiffness());
    let dense = dense_eigenpairs(m, c, k, 6).unwrap();
    let fast = arnoldi_modes_with(&r, 6, &at_zero).unwrap();
    assert_eq!(fast.len(), 6);
    for ((l, _), (la, phi)) in dense.iter().zip(&fast) {
        assert!((*l - *la).norm() < 1e-9 * la.norm(), "{l} vs {la}");
        assert!(
            pencil_residual(m, c, k, *la, phi) <= 1e-9,
            "residual of {la}"
        );
    }
    for pair in fast.chunks(2) {
        // Independent: Rφ projected off φ has MAC 0; a copy Arnoldi found itself (the 186 rad/s
        // pair) is independent but not orthogonal (MAC 0.59).
        let m = mac(&pair[0].1, &pair[1].1);
        assert!(m < 0.9, "{}: two shapes (MAC {m})", pair[0].0);
    }
    // kyy ≠ kxx: no symmetry, simple eigenvalues, the Arnoldi pairs as they come.
    let r = end_disk_rotor(1.3e7);
    let dense = dense_eigenpairs(r.mass(), r.damping(), r.stiffness(), 6).unwrap();
    let fast = arnoldi_modes_with(&r, 6, &at_zero).unwrap();
    for ((l, _), (la, _)) in dense.iter().zip(&fast) {
        assert!((*l - *la).norm() < 1e-9 * la.norm(), "{l} vs {la}");
    }
}

/// ‖T(λ)φ‖∞ / (‖T(λ)‖max ‖φ‖∞) for T(λ) = K + λC + λ²M: a mode's relative residual.
fn pencil_residual(
    m: &faer::Mat<f64>,
    c: &faer::Mat<f64>,
    k: &faer::Mat<f64>,
    l: whirl::linalg::C64,
    phi: &[whirl::linalg::C64],
) -> f64 {
    use whirl::linalg::C64;
    let n = phi.len();
    let (mut res, mut tn, mut pn) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let mut row = C64::new(0.0, 0.0);
        for j in 0..n {
            let t = C64::new(k[(i, j)], 0.0) + l * c[(i, j)] + l * l * m[(i, j)];
            tn = tn.max(t.norm());
            row += t * phi[j];
        }
        res = res.max(row.norm());
        pn = pn.max(phi[i].norm());
    }
    res / (tn * pn)
}

/// 17 elements of a 20 mm steel shaft over 1 m, 20 kg disks at both ends, bearings there with
/// kxx = 1e7 N/m, `kyy` [N/m] and 1e3 N·s/m: isotropic (double eigenvalues at rest) when
/// kyy = 1e7.
fn end_disk_rotor(kyy: f64) -> Rotor {
    let ne = 17;
    let el = ShaftElement::new(1.0 / ne as f64, 0.02, 0.0, STEEL);
    let b = |n| Bearing::constant(n, [1e7, 0.0, 0.0, kyy], [1e3, 0.0, 0.0, 1e3]);
    let disks = vec![
        Disk::new(0, 20.0, 0.1, 0.05),
        Disk::new(ne, 20.0, 0.1, 0.05),
    ];
    Rotor::new(vec![el; ne], disks, vec![b(0), b(ne)]).unwrap()
}
