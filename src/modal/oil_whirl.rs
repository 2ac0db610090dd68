//! Oil whirl: the stability of a rotor's static equilibrium on its fluid films along speed,
//! and the Hopf points where it is lost (or regained). At each equilibrium the linearised
//! rotor
//!
//! M q̈ + (C(Ω) + C_f) q̇ + (K(Ω) + K_f) q = 0
//!
//! (K_f, C_f the films' exact derivatives there) has eigenvalues λ of the state matrix; the
//! growth is max Re λ and the whirl frequency ν = |Im λ| of that eigenvalue. Where the growth
//! changes sign between two speeds of the sweep, the crossing is found by regula falsi
//! (Illinois) in speed, the equilibrium re-solved at each trial from the bracket's, to 1e-12
//! of the speed: a Hopf
//! point, the onset of oil whirl at the whirl frequency ratio ν/Ω (→ 1/2 for a lightly
//! loaded rigid rotor; Lund 1966, Childs 1993 §3.7).

use super::equilibrium::{EquilibriumPoint, EquilibriumResult};
use crate::linalg::C64;
use crate::system::{Context, ElementScratch, ParamId, SecondOrderSystem};
use faer::Mat;
use serde::{Deserialize, Serialize};

/// A Hopf point of the equilibrium branch.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HopfPoint {
    /// Speed Ω [rad/s].
    pub speed: f64,
    /// Whirl frequency ν [rad/s] of the crossing eigenvalues ±iν.
    pub frequency: f64,
    /// ν/Ω [-].
    pub whirl_ratio: f64,
    /// Whether the equilibrium loses stability with rising speed (false: regains it).
    pub loses_stability: bool,
}

/// Most states the dense eigenvalue problem is solved for (2n: a 1500-DOF rotor).
pub const MAX_STATES: usize = 3000;

/// The crossing's stop, relative to the speed.
const SPEED_TOLERANCE: f64 = 1e-12;

/// Fills each point's `growth` and `whirl_frequency` from the linearised `model` at its
/// equilibrium and returns the Hopf points between them, located (see the module doc).
/// Models over [`MAX_STATES`] states are left without (`None`).
pub fn locate_hopf<S: SecondOrderSystem + Clone>(
    model: &S,
    result: &mut EquilibriumResult,
) -> Option<Vec<HopfPoint>> {
    if 2 * model.ndof() > MAX_STATES {
        return None;
    }
    let mut m = model.clone();
    let speed = m.resolve_param(&ParamId("speed".into()))?;
    let leading_at = |m: &mut S, p: &EquilibriumPoint| {
        m.set_param_of(&speed, p.speed);
        leading(m, &p.state)
    };
    for p in &mut result.points {
        let l = leading_at(&mut m, p);
        p.growth = l.map(|(g, _)| g);
        p.whirl_frequency = l.map(|(_, z)| z.im.abs());
    }
    let mut hopf = Vec::new();
    for w in result.points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (Some(ga), Some(gb)) = (a.growth, b.growth) else {
            continue;
        };
        if (ga > 0.0) == (gb > 0.0) {
            continue;
        }
        // Regula falsi (Illinois) in speed on the growth, each trial's equilibrium continued
        // from the bracket end on its side.
        let (mut lo, mut hi) = ((a.clone(), ga), (b.clone(), gb));
        let mut last = None;
        let mut side = 0i8;
        let mut at = 0.5 * (a.speed + b.speed);
        for _ in 0..100 {
            let (s0, g0, s1, g1) = (lo.0.speed, lo.1, hi.0.speed, hi.1);
            let trial = s1 - g1 * (s1 - s0) / (g1 - g0);
            let trial = if trial.is_finite() && (trial - s0) * (trial - s1) < 0.0 {
                trial
            } else {
                0.5 * (s0 + s1)
            };
            let done = (trial - at).abs() <= SPEED_TOLERANCE * trial.abs()
                || (s1 - s0).abs() <= SPEED_TOLERANCE * s1.abs();
            at = trial;
            if done {
                break;
            }
            let from = if (trial - s0).abs() < (trial - s1).abs() {
                &lo.0
            } else {
                &hi.0
            };
            let Some(p) = super::equilibrium::continued(&m, from, trial) else {
                break;
            };
            m.set_param_of(&speed, trial);
            let Some((g, z)) = leading(&mut m, &p.state) else {
                break;
            };
            last = Some(z);
            if g == 0.0 {
                break;
            }
            if (g > 0.0) == (ga > 0.0) {
                lo = (p, g);
                if side == -1 {
                    hi.1 *= 0.5;
                }
                side = -1;
            } else {
                hi = (p, g);
                if side == 1 {
                    lo.1 *= 0.5;
                }
                side = 1;
            }
        }
        let frequency = last.map_or(b.whirl_frequency.unwrap_or(0.0), |z| z.im.abs());
        hopf.push(HopfPoint {
            speed: at,
            frequency,
            whirl_ratio: frequency / at.abs(),
            loses_stability: gb > 0.0,
        });
    }
    Some(hopf)
}

/// The state matrix A = [[0, I], [−M⁻¹K, −M⁻¹C]] of `m` linearised at the equilibrium `q`
/// (K, C with the elements' derivatives at rest there).
fn state_matrix<S: SecondOrderSystem + ?Sized>(m: &S, q: &[f64]) -> Mat<f64> {
    use faer::linalg::solvers::Solve;
    let n = m.ndof();
    let (mut k, mut c) = (m.stiffness().clone(), m.damping().clone());
    let ctx = Context::of(m, 0.0, 0.0);
    ElementScratch::for_elements(m.nonlinear()).add_jacobians(
        m.nonlinear(),
        &ctx,
        q,
        &vec![0.0; n],
        |i, j, kq, cq| {
            k[(i, j)] += kq;
            c[(i, j)] += cq;
        },
    );
    let lu = m.mass().partial_piv_lu();
    let mk = lu.solve(&k);
    let mc = lu.solve(&c);
    Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -mc[(i - n, j - n)],
    })
}

/// The growth max Re λ and the eigenvalue that has it, of `m` linearised at the equilibrium
/// `q` (rigid-body eigenvalues, |λ| below 1e-6 of the largest, left out; a growth within
/// 1e-12 of the largest |λ| is 0).
fn leading<S: SecondOrderSystem + ?Sized>(m: &mut S, q: &[f64]) -> Option<(f64, C64)> {
    let a = state_matrix(m, q);
    let ev = crate::linalg::eigenvalues(a.as_ref())?;
    let scale = ev.iter().fold(0.0f64, |s, z| s.max(z.norm()));
    let top = ev
        .iter()
        .filter(|z| z.norm() > 1e-6 * scale)
        .max_by(|x, y| x.re.total_cmp(&y.re))
        .copied()?;
    let g = if top.re.abs() <= 1e-12 * scale {
        0.0
    } else {
        top.re
    };
    Some((g, top))
}

/// The critical mode at a Hopf point: the eigenvalue λ ≈ iν of `m` linearised at `q` with
/// the largest real part (Im λ > 0) and its displacement part φ (n entries, normalised to
/// max |φ_i| = 1 with that entry real), by two steps of inverse iteration.
pub fn critical_mode<S: SecondOrderSystem + ?Sized>(m: &S, q: &[f64]) -> Option<(C64, Vec<C64>)> {
    use faer::linalg::solvers::Solve;
    let a = state_matrix(m, q);
    let ev = crate::linalg::eigenvalues(a.as_ref())?;
    let scale = ev.iter().fold(0.0f64, |s, z| s.max(z.norm()));
    let lambda = ev
        .iter()
        .filter(|z| z.norm() > 1e-6 * scale && z.im > 0.0)
        .max_by(|x, y| x.re.total_cmp(&y.re))
        .copied()?;
    let dim = a.nrows();
    let shift = lambda + C64::new(1e-9 * scale, 1e-9 * scale);
    let shifted = Mat::<C64>::from_fn(dim, dim, |i, j| {
        C64::new(a[(i, j)], 0.0) - if i == j { shift } else { C64::new(0.0, 0.0) }
    });
    let lu = shifted.partial_piv_lu();
    let mut v = Mat::<C64>::from_fn(dim, 1, |i, _| C64::new(1.0 + 0.1 * i as f64, 0.0));
    for _ in 0..3 {
        v = lu.solve(&v);
        let norm = (0..dim).fold(0.0f64, |s, i| s.max(v[(i, 0)].norm()));
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        for i in 0..dim {
            v[(i, 0)] /= norm;
        }
    }
    let n = dim / 2;
    let big = (0..n).max_by(|&i, &j| v[(i, 0)].norm().total_cmp(&v[(j, 0)].norm()))?;
    let unit = v[(big, 0)] / v[(big, 0)].norm();
    let phi: Vec<C64> = (0..n)
        .map(|i| v[(i, 0)] / unit / v[(big, 0)].norm())
        .collect();
    Some((lambda, phi))
}
