#![allow(clippy::needless_range_loop)]
//! Shooting validated against harmonic balance (orbit, Hill multipliers, folds), the published
//! Van der Pol period, a period-doubling cascade's Feigenbaum ratios and the Floquet
//! prediction of a Lyapunov exponent.

mod common;
mod support;

use whirl::continuation::newton::{self, NewtonOptions};
use whirl::continuation::{ContinuationOptions, EventKind, Palc};
use whirl::harmonic::hill;
use whirl::harmonic::response::continue_response;
use whirl::harmonic::{HarmonicBalance, HarmonicOptions};
use whirl::models::duffing;
use whirl::system::{FirstOrderSystem, ParamId, Residual, Silent, Stats};
use whirl::time::{
    largest_lyapunov, period_doubling_cascade, CascadeOptions, IntegratorOptions, Shooting,
    ShootingOptions, StateSpace,
};

const PI: f64 = std::f64::consts::PI;

fn newton_opts(scale: f64) -> NewtonOptions {
    NewtonOptions {
        tolerance: 1e-12,
        max_iterations: 30,
        scale,
    }
}

/// Double-well Duffing x'' + δx' − x + x³ = γ cos ωt, δ = 0.3, ω = 1.2 (Holmes 1979;
/// Guckenheimer & Holmes 1983 §2.2).
fn double_well(gamma: f64) -> StateSpace<whirl::models::MechanicalModel> {
    StateSpace::new(duffing(1.0, 0.3, -1.0, 1.0, gamma), 1.2).unwrap()
}

/// The Duffing oscillator x'' + 0.05x' + x + 0.3x³ = 0.2 cos ωt.
fn soft_duffing() -> whirl::models::MechanicalModel {
    duffing(1.0, 0.05, 1.0, 0.3, 0.2)
}

/// HB solution (H harmonics) at ω by Newton from the linear guess, continued from `from`.
fn hb_solution(h: usize, w: f64) -> (HarmonicBalance<whirl::models::MechanicalModel>, Vec<f64>) {
    let opts = HarmonicOptions {
        harmonics: h,
        ..Default::default()
    };
    let mut hb = HarmonicBalance::new(soft_duffing(), &opts, ParamId::omega(), w);
    let mut x = hb.linear_guess(w);
    let rep = newton::solve(&mut hb, &mut x, w, &newton_opts(1.0), &mut Stats::default());
    assert!(rep.converged);
    (hb, x)
}

/// Shooting against harmonic balance (an independent method) on the Duffing oscillator away
/// from resonance (ω = 0.7 and 1.6 on the lower branch, one solution each): the initial
/// states agree to 1e-9 and the peak amplitudes to 1e-8 (HB with H = 15 truncates at ~1e-12
/// here, shooting's integration error at rtol 1e-11 is ~1e-11; the peak search on the dense
/// output adds ~rtol). Floquet multipliers from the monodromy matrix agree with Hill's to 1e-8
/// (Hill's selection of the 2n exponents converges like the orbit with H).
#[test]
fn shooting_matches_harmonic_balance() {
    for w in [0.7, 1.6] {
        let (mut hb, x) = hb_solution(15, w);
        let y0 = common::hb_initial_state(&x, 1, w);
        let hb_peak = whirl::harmonic::measure::peak_amplitude(&hb.dof_coefficients(&x, 0));
        let hill = hill::floquet_multipliers(&mut hb, &x, w).unwrap();

        let sys = StateSpace::new(soft_duffing(), w).unwrap();
        let mut sh =
            Shooting::forced(sys, ParamId::omega(), 1, ShootingOptions::default()).unwrap();
        let mut u = vec![y0[0] + 1e-3, y0[1] - 1e-3];
        let rep = newton::solve(&mut sh, &mut u, w, &newton_opts(1.0), &mut Stats::default());
        assert!(rep.converged, "ω = {w}: {rep:?}");
        let du = (u[0] - y0[0]).abs().max((u[1] - y0[1]).abs());
        let peak = sh.peak_amplitude(&u, w, 0);
        let mu = sh.floquet_multipliers(&u, w).unwrap();
        let dmu = mu
            .iter()
            .map(|a| {
                hill.iter()
                    .map(|b| (a - b).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        println!("ω = {w}: Δx0 = {du:.2e}, peak {peak:.12} vs HB {hb_peak:.12}, Δμ = {dmu:.2e}, μ = {mu:?}");
        assert!(du < 1e-9, "ω = {w}: Δx0 = {du}");
        assert!(
            (peak - hb_peak).abs() < 1e-8,
            "ω = {w}: {peak} vs {hb_peak}"
        );
        assert!(dmu < 1e-8, "ω = {w}: Δμ = {dmu}");
        // Liouville: det Φ = exp(−c T / m) exactly for this system.
        let det = (mu[0] * mu[1]).re;
        assert!((det - (-0.05f64 * 2.0 * PI / w).exp()).abs() < 1e-9);
        // The sampled orbit closes on itself.
        let orbit = sh.orbit(&u, w, 16);
        assert_eq!(orbit.len(), 17);
        assert!((orbit[16].1[0] - u[0]).abs() < 1e-9 && (orbit[16].0 - 2.0 * PI / w).abs() < 1e-12);
    }
}

/// Shooting continued in ω by the PALC engine finds the same two folds as HB continuation of
/// the same oscillator (H = 9: HB folds converged to < 1e-9 for this mild case, see
/// tests/harmonic_balance.rs); both are located to the event tolerance, so 1e-6 relative is
/// what the issue asks and what both methods clear with margin.
#[test]
fn shooting_continuation_finds_hb_folds() {
    let (from, to) = (0.6, 2.0);
    let hb_curve = continue_response(
        soft_duffing(),
        &HarmonicOptions {
            harmonics: 9,
            ..Default::default()
        },
        &ContinuationOptions::default(),
        ParamId::omega(),
        from,
        to,
        0.0,
        0,
        &mut Silent,
    );
    let hb_folds: Vec<f64> = hb_curve
        .events
        .iter()
        .filter(|e| e.kind == "fold")
        .map(|e| e.parameter)
        .collect();
    assert_eq!(hb_folds.len(), 2);

    let (_, x) = hb_solution(9, from);
    let y0 = common::hb_initial_state(&x, 1, from);
    let sys = StateSpace::new(soft_duffing(), from).unwrap();
    let mut sh = Shooting::forced(sys, ParamId::omega(), 1, ShootingOptions::default()).unwrap();
    let opts = ContinuationOptions {
        state_scale: 1.0,
        ..Default::default()
    };
    let branch = Palc::new(&mut sh, opts, from, to, "omega", &mut Silent).run(y0);
    assert!(branch.status.is_success(), "{:?}", branch.status);
    let folds: Vec<f64> = branch
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Fold)
        .map(|e| e.parameter)
        .collect();
    println!(
        "shooting folds {folds:?}, HB folds {hb_folds:?}, {} points",
        branch.points.len()
    );
    assert_eq!(folds.len(), 2, "{folds:?}");
    for (a, b) in folds.iter().zip(&hb_folds) {
        assert!((a - b).abs() < 1e-6 * b, "{a} vs {b}");
    }
    // The middle branch between the folds is unstable, the others stable.
    assert!(branch.points.iter().any(|p| p.stable == Some(false)));
}

/// Van der Pol as x' = y, y' = μ(1 − x²)y − x with parameter `mu`.
#[derive(Clone)]
struct Vdp(f64);
impl FirstOrderSystem for Vdp {
    fn dim(&self) -> usize {
        2
    }
    fn rhs_into(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = x[1];
        d[1] = self.0 * (1.0 - x[0] * x[0]) * x[1] - x[0];
    }
    fn forcing_period(&self) -> Option<f64> {
        None
    }
    fn param(&self, id: &ParamId) -> Option<f64> {
        (id.0 == "mu").then_some(self.0)
    }
    fn set_param(&mut self, id: &ParamId, v: f64) -> bool {
        if id.0 == "mu" {
            self.0 = v;
        }
        id.0 == "mu"
    }
    fn param_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
}

/// Van der Pol x'' − μ(1 − x²)x' + x = 0 at μ = 1: limit-cycle period T = 6.6632868593…
/// (published to 10+ digits, e.g. Andersen & Geer, SIAM J. Appl. Math. 42, 1982; Strogatz
/// §7.5). Autonomous shooting with the phase condition ẋ(0) = 0 at rtol 1e-11 gives T to
/// ~1e-10; the bound 1e-8 is the issue's.
#[test]
fn van_der_pol_period() {
    let mut sh =
        Shooting::autonomous(Vdp(1.0), ParamId("mu".into()), ShootingOptions::default()).unwrap();
    let mut u = vec![2.0, 0.0, 6.5];
    let rep = newton::solve(
        &mut sh,
        &mut u,
        1.0,
        &newton_opts(1.0),
        &mut Stats::default(),
    );
    assert!(rep.converged, "{rep:?}");
    println!("Van der Pol: T = {:.12}, x0 = {:.10}", u[2], u[0]);
    assert!((u[2] - 6.6632868593).abs() < 1e-8, "T = {}", u[2]);
    // One non-trivial multiplier, stable (the trivial 1 is dropped).
    let mu = sh.floquet_multipliers(&u, 1.0).unwrap();
    assert_eq!(mu.len(), 1);
    assert!(mu[0].norm() < 1.0);
    // Continuation in μ runs on the same residual.
    let opts = ContinuationOptions {
        state_scale: 2.0,
        max_steps: 30,
        ..Default::default()
    };
    let b = Palc::new(&mut sh, opts, 1.0, 1.5, "mu", &mut Silent).run(u);
    assert!(b.status.is_success(), "{:?}", b.status);
    assert!(b.points.iter().all(|p| p.stable == Some(true)));
}

/// Period-doubling cascade of the double-well Duffing oscillator x'' + 0.3x' − x + x³ =
/// γ cos 1.2t, continued in γ by shooting and PALC with branch switching at each doubling.
/// Checks what does not depend on our numbers: at every doubling the critical multiplier is
/// −1 (to the location tolerance), the doublings accumulate (successive gaps shrink), and the
/// Feigenbaum ratios approach δ = 4.6692… (Feigenbaum 1978): each within 0.5 and the later one
/// closer than the first.
#[test]
fn period_doubling_cascade_feigenbaum() {
    let c = period_doubling_cascade(
        double_well(0.2),
        ParamId("force".into()),
        0.2,
        0.4,
        &[1.0, 0.0],
        &CascadeOptions::default(),
    );
    assert!(c.status.is_success(), "{:?}", c.status);
    for d in &c.doublings {
        println!(
            "PD of the period-{} orbit at γ = {:.10}, μ = {:?}",
            d.subharmonic, d.parameter, d.multiplier
        );
        let m = d.multiplier.unwrap();
        assert!(
            d.located && (m[0] + 1.0).abs() < 1e-6 && m[1].abs() < 1e-9,
            "{d:?}"
        );
    }
    assert_eq!(c.doublings.len(), 4);
    let g: Vec<f64> = c.doublings.iter().map(|d| d.parameter).collect();
    assert!(g
        .windows(3)
        .all(|w| w[2] - w[1] < w[1] - w[0] && w[1] > w[0]));
    println!("Feigenbaum ratios {:?}", c.ratios);
    assert_eq!(c.ratios.len(), 2);
    let delta = 4.669_201_609;
    assert!(c.ratios.iter().all(|r| (r - delta).abs() < 0.5));
    assert!((c.ratios[1] - delta).abs() < (c.ratios[0] - delta).abs());
}

/// A stable periodic orbit of the damped Duffing oscillator: Benettin's exponent equals the
/// Floquet prediction ln|μ_max| / T (= −c/2 for the complex pair of this 1-DOF system,
/// Liouville). The finite-time estimate converges like 1/t (the tangent's oscillation inside
/// the complex pair): 1e-3 after 2000 s.
#[test]
fn lyapunov_of_periodic_orbit_matches_floquet() {
    let w = 0.7;
    let (_, x) = hb_solution(15, w);
    let y0 = common::hb_initial_state(&x, 1, w);
    let sys = StateSpace::new(soft_duffing(), w).unwrap();
    let mut sh = Shooting::forced(sys, ParamId::omega(), 1, ShootingOptions::default()).unwrap();
    let mut u = y0.clone();
    assert!(newton::solve(&mut sh, &mut u, w, &newton_opts(1.0), &mut Stats::default()).converged);
    let mu = sh.floquet_multipliers(&u, w).unwrap();
    let t = 2.0 * PI / w;
    let predicted = mu
        .iter()
        .map(|z| z.norm().ln())
        .fold(f64::NEG_INFINITY, f64::max)
        / t;
    let mut sys = StateSpace::new(soft_duffing(), w).unwrap();
    let res = largest_lyapunov(
        &mut sys,
        &u,
        0.0,
        &IntegratorOptions::default(),
        0.0,
        2000.0,
        t,
    );
    println!("λ₁ = {:.6}, Floquet ln|μ|/T = {predicted:.6}", res.exponent);
    assert!(res.status.is_success());
    assert!((res.exponent - predicted).abs() < 1e-3);
    assert!(res.exponent < 0.0);
}

/// Bad input to the shooting adapter is an error, not a panic.
#[test]
fn shooting_rejects_bad_input() {
    let sys = StateSpace::new(soft_duffing(), 1.0).unwrap();
    assert!(Shooting::forced(
        sys.clone(),
        ParamId("nope".into()),
        1,
        ShootingOptions::default()
    )
    .is_err());
    assert!(
        Shooting::forced(sys.clone(), ParamId::omega(), 0, ShootingOptions::default()).is_err()
    );
    assert!(
        Shooting::autonomous(sys.clone(), ParamId::omega(), ShootingOptions::default()).is_err()
    );
    let c = period_doubling_cascade(
        sys.clone(),
        ParamId("force".into()),
        0.2,
        0.4,
        &[1.0],
        &CascadeOptions::default(),
    );
    assert!(matches!(
        c.status,
        whirl::system::Status::StartFailed { .. }
    ));
    let mut bad = ShootingOptions::default();
    bad.integrator.rtol = -1.0;
    assert!(Shooting::forced(sys, ParamId::omega(), 1, bad).is_err());
}

/// The analytic shooting Jacobian (monodromy − I, the period column and phase row) and ∂F/∂p
/// (sensitivity equation) against central differences of the residual with step 1e-4: the
/// integration noise (~1e-11) over the step gives ~1e-7, the truncation ~1e-8; bound 1e-5.
#[test]
fn shooting_derivatives_match_finite_differences() {
    fn check<R: Residual>(r: &mut R, u: &[f64], p: f64) {
        let n = r.dim();
        let mut j = faer::Mat::zeros(n, n);
        r.jacobian_into(u, p, j.as_mut());
        let mut fp = vec![0.0; n];
        r.dfdp_into(u, p, &mut fp);
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let h = 1e-4;
        for c in 0..=n {
            let (mut up, mut um) = (u.to_vec(), u.to_vec());
            let (mut pp, mut pm) = (p, p);
            if c < n {
                up[c] += h;
                um[c] -= h;
            } else {
                pp += h;
                pm -= h;
            }
            r.residual_into(&up, pp, &mut a);
            r.residual_into(&um, pm, &mut b);
            for i in 0..n {
                let fd = (a[i] - b[i]) / (2.0 * h);
                let an = if c < n { j[(i, c)] } else { fp[i] };
                assert!(
                    (fd - an).abs() < 1e-5 * (1.0 + an.abs()),
                    "({i},{c}): FD {fd} vs {an}"
                );
            }
        }
    }
    let sys = StateSpace::new(soft_duffing(), 1.3).unwrap();
    let mut sh =
        Shooting::forced(sys.clone(), ParamId::omega(), 1, ShootingOptions::default()).unwrap();
    check(&mut sh, &[0.4, 0.1], 1.3);
    let mut sh =
        Shooting::forced(sys, ParamId("force".into()), 2, ShootingOptions::default()).unwrap();
    check(&mut sh, &[0.4, 0.1], 0.2);
    let mut sh =
        Shooting::autonomous(Vdp(1.0), ParamId("mu".into()), ShootingOptions::default()).unwrap();
    check(&mut sh, &[1.9, 0.1, 6.5], 1.2);
}

/// Forced Van der Pol x'' − μ(1 − x²)x' + x = F cos ωt, parameters `force`, `omega`.
#[derive(Clone)]
struct ForcedVdp {
    mu: f64,
    force: f64,
    omega: f64,
}
impl FirstOrderSystem for ForcedVdp {
    fn dim(&self) -> usize {
        2
    }
    fn rhs_into(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = x[1];
        d[1] = self.mu * (1.0 - x[0] * x[0]) * x[1] - x[0] + self.force * (self.omega * t).cos();
    }
    fn forcing_period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
    fn param(&self, id: &ParamId) -> Option<f64> {
        match id.0.as_str() {
            "force" => Some(self.force),
            "omega" => Some(self.omega),
            _ => None,
        }
    }
    fn set_param(&mut self, id: &ParamId, v: f64) -> bool {
        match id.0.as_str() {
            "force" => self.force = v,
            "omega" => self.omega = v,
            _ => return false,
        }
        true
    }
    fn param_names(&self) -> Vec<String> {
        vec!["force".into(), "omega".into()]
    }
}

/// Neimark–Sacker points of the forced Van der Pol oscillator continued in F by shooting +
/// PALC, against first-order averaging: with x ≈ a cos ωt + b sin ωt the averaged system has a
/// Hopf point (the torus birth of the full system) at r² = a² + b² = 2, i.e.
/// F_NS² = 2(ω²μ²/4 + (ω² − 1)²) (van der Pol's averaged equations; Guckenheimer & Holmes
/// 1983, §2.1). Averaging is accurate to O(ε) (ε ~ μ, ω² − 1), so the relative gap must be
/// below 0.03 μ and shrink with μ. The crossing pair lies on the unit circle. Below F_NS the
/// motion is quasi-periodic: λ₁ ≈ 0 (|λ₁| < 2e-3 after 3000 s: the estimate decays like
/// 1/t), unlike the chaotic λ₁ > 0 of Lorenz; above, the entrained orbit has λ₁ = ln|μ|/T < 0.
#[test]
fn neimark_sacker_and_quasi_periodicity() {
    let mut gaps = vec![];
    for (mu, w) in [(0.05, 1.05), (0.1, 1.1)] {
        let fns = (2.0f64 * (w * w * mu * mu / 4.0 + (w * w - 1.0f64).powi(2))).sqrt();
        let mut sys = ForcedVdp {
            mu,
            force: 1.0,
            omega: w,
        };
        let mut integ = whirl::time::Dopri5::new(2, IntegratorOptions::default());
        integ.init(&mut sys, 0.0, &[1.0, 0.0]);
        assert!(integ
            .integrate_to(&mut sys, 200.0 * 2.0 * PI / w)
            .is_success());
        let u0 = integ.x().to_vec();
        let mut sh =
            Shooting::forced(sys, ParamId("force".into()), 1, ShootingOptions::default()).unwrap();
        let opts = ContinuationOptions {
            state_scale: 1.0,
            ..Default::default()
        };
        let b = Palc::new(&mut sh, opts, 1.0, 0.01, "force", &mut Silent).run(u0);
        let ns: Vec<_> = b
            .events
            .iter()
            .filter(|e| e.kind == EventKind::NeimarkSacker)
            .collect();
        assert_eq!(ns.len(), 1, "{:?}", b.events);
        let m = ns[0].multiplier.unwrap();
        assert!(
            (m[0].hypot(m[1]) - 1.0).abs() < 1e-6 && m[1].abs() > 0.1,
            "{m:?}"
        );
        let gap = (ns[0].parameter - fns).abs() / fns;
        println!(
            "μ = {mu}, ω = {w}: NS at F = {:.8}, averaging {fns:.8}, relative gap {gap:.2e}",
            ns[0].parameter
        );
        assert!(gap < 0.03 * mu, "gap {gap}");
        gaps.push(gap);

        if mu == 0.1 {
            let t = 2.0 * PI / w;
            let mut below = ForcedVdp {
                mu,
                force: 0.7 * fns,
                omega: w,
            };
            let l = largest_lyapunov(
                &mut below,
                &[1.0, 0.0],
                0.0,
                &IntegratorOptions::default(),
                300.0,
                3000.0,
                t,
            );
            let above_f = 1.3 * fns;
            let mut above = ForcedVdp {
                mu,
                force: above_f,
                omega: w,
            };
            let l2 = largest_lyapunov(
                &mut above,
                &[1.0, 0.0],
                0.0,
                &IntegratorOptions::default(),
                300.0,
                3000.0,
                t,
            );
            // The Floquet prediction at F = 1.3 F_NS from the branch point nearest to it.
            let p = b
                .points
                .iter()
                .min_by(|x, y| {
                    (x.parameter - above_f)
                        .abs()
                        .partial_cmp(&(y.parameter - above_f).abs())
                        .unwrap()
                })
                .unwrap();
            let mut u = p.state.clone();
            assert!(
                newton::solve(
                    &mut sh,
                    &mut u,
                    above_f,
                    &newton_opts(1.0),
                    &mut Stats::default()
                )
                .converged
            );
            let pred = sh
                .floquet_multipliers(&u, above_f)
                .unwrap()
                .iter()
                .map(|z| z.norm().ln())
                .fold(f64::NEG_INFINITY, f64::max)
                / t;
            println!(
                "λ₁ below F_NS {:.2e}, above {:.5} (Floquet {pred:.5})",
                l.exponent, l2.exponent
            );
            assert!(l.exponent.abs() < 2e-3, "{}", l.exponent);
            assert!((l2.exponent - pred).abs() < 2e-3 && pred < -5e-3);
        }
    }
    assert!(gaps[0] < gaps[1]);
}

/// The bundled `studies/duffing_frf.toml` by shooting (`frf_shooting`, rtol 1e-9) against
/// its HB curve at H = 15 (folds converged in H to < 1e-10, tests/harmonic_balance.rs):
/// both folds to 1e-8 rad/s (measured 1.6e-9 on the upper one: the integrator's rtol times
/// the fold's sensitivity; AUTO-07p's collocation, NTST = 20, is 3e-9 off there). The
/// metric's scale from the linear response keeps the branch to a few hundred steps (it took
/// 762 at the start state's size); the step count is a resolution check, not a timing.
#[test]
fn bundled_duffing_frf_by_shooting_has_the_hb_folds() {
    let dir = tempfile::tempdir().unwrap();
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/duffing_frf.toml");
    let json = support::run_only(study, "frf_shooting", dir.path());
    let folds = support::event_parameters(&json, "fold");
    let hb = continue_response(
        duffing(1.0, 0.05, 1.0, 0.5, 0.2),
        &HarmonicOptions {
            harmonics: 15,
            ..Default::default()
        },
        &ContinuationOptions::default(),
        ParamId::omega(),
        0.5,
        2.5,
        0.0,
        0,
        &mut Silent,
    );
    let hb_folds: Vec<f64> = hb.events.iter().map(|e| e.parameter).collect();
    let steps = json["stats"]["steps"].as_u64().unwrap();
    println!("shooting folds {folds:?}, HB {hb_folds:?}, {steps} steps");
    assert_eq!(folds.len(), 2);
    assert_eq!(hb_folds.len(), 2);
    for (a, b) in folds.iter().zip(&hb_folds) {
        assert!((a - b).abs() < 1e-8, "{a} vs {b}");
    }
    assert!(steps < 300, "{steps} steps");
}
