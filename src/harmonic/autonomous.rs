//! Autonomous harmonic balance: free periodic orbits (limit cycles) whose frequency ω is an
//! unknown, continued in a parameter p (the spin speed for oil whirl) by the same PALC engine.
//! The unknowns are the Fourier coefficients u and ω; the equations are the balance
//! R(u; ω, p) = 0 and a phase condition s₁,ⱼ = 0 (the sine coefficient of the first harmonic
//! of one DOF j vanishes: it fixes the orbit's time origin, which an autonomous system leaves
//! free). Hill's method gives the Floquet multipliers; one is exactly 1 (the orbit's time
//! shift) and is removed before stability is judged.
//!
//! A branch starts at a Hopf point (p_h, ν, eigenvector φ of λ = iν of the linearised
//! equilibrium q₀): from the guess u = q₀ + a Re(φ e^{iνt}) at a small amplitude a the point
//! with c₁,ⱼ = a held is solved for (u, ω, p) together, and the branch is continued from it;
//! p(a) − p_h > 0 on the side where the equilibrium is unstable makes the Hopf supercritical
//! (stable small cycles), < 0 subcritical (Kuznetsov, *Elements of Applied Bifurcation
//! Theory*, 3rd ed., 2004, §3.5; Seydel, *Practical Bifurcation and Stability Analysis*, §7).

use super::balance::HarmonicBalance;
use crate::linalg::C64;
use crate::system::{Film, Residual, SecondOrderSystem, Status, CONTACT_RATIO};
use faer::MatMut;

/// Harmonic balance with the base frequency unknown: x = [u, z], ω = z / `omega_scale`
/// (z of the size of the coefficients, so one state scale serves both).
pub struct Autonomous<S: SecondOrderSystem> {
    /// The balance (its `omega` set from the last x).
    pub hb: HarmonicBalance<S>,
    /// Index in u of the coefficient held at zero (s₁ of the phase DOF).
    phase: usize,
    /// z = `omega_scale` · ω [coefficient units · s/rad].
    pub omega_scale: f64,
    scratch: Vec<f64>,
}

impl<S: SecondOrderSystem> Autonomous<S> {
    /// The autonomous form of `hb` (its parameter the continuation parameter, not ω), the
    /// time origin fixed on DOF `phase_dof`, ω carried as z = `omega_scale` · ω.
    pub fn new(hb: HarmonicBalance<S>, phase_dof: usize, omega_scale: f64) -> Option<Self> {
        let phase = hb.unknown_index(2, phase_dof)?;
        let nd = hb.dim();
        Some(Autonomous {
            hb,
            phase,
            omega_scale,
            scratch: vec![0.0; nd],
        })
    }

    /// ω [rad/s] of the unknowns `x`.
    pub fn omega_of(&self, x: &[f64]) -> f64 {
        x[self.hb.dim()] / self.omega_scale
    }

    /// ∂R/∂ω at (u, ω, p) into `out`, by central differences in ω (the condensed balance has
    /// no exact one in this layout).
    fn dfdomega(&mut self, u: &[f64], w: f64, p: f64, out: &mut [f64]) {
        let h = 1e-7 * w.abs().max(1e-3);
        let mut minus = std::mem::take(&mut self.scratch);
        self.hb.omega = w + h;
        self.hb.residual_into(u, p, out);
        self.hb.omega = w - h;
        self.hb.residual_into(u, p, &mut minus);
        for (o, m) in out.iter_mut().zip(&minus) {
            *o = (*o - m) / (2.0 * h);
        }
        self.hb.omega = w;
        self.scratch = minus;
    }

    /// Solves for the orbit of amplitude c₁,ⱼ = `amplitude` near the guess (u, ω) at p,
    /// with p free (near a Hopf point p moves by O(a²): a step moving it by more than 1 % is
    /// scaled down). Returns (x = [u, ω], p).
    pub fn orbit_of_amplitude(
        &mut self,
        x: Vec<f64>,
        p: f64,
        amplitude: f64,
        tolerance: f64,
    ) -> Option<(Vec<f64>, f64)> {
        let held = self.phase - self.hb.stride();
        crate::continuation::newton::solve_holding(
            self,
            x,
            p,
            (held, amplitude),
            tolerance,
            Some(1e-2),
        )
    }
}

use faer::reborrow::ReborrowMut;

impl<S: SecondOrderSystem> Residual for Autonomous<S> {
    fn dim(&self) -> usize {
        self.hb.dim() + 1
    }

    fn residual_into(&mut self, x: &[f64], p: f64, out: &mut [f64]) {
        let nd = self.hb.dim();
        self.hb.omega = self.omega_of(x);
        self.hb.residual_into(&x[..nd], p, &mut out[..nd]);
        out[nd] = x[self.phase];
    }

    fn jacobian_into(&mut self, x: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        let nd = self.hb.dim();
        let w = self.omega_of(x);
        self.hb.omega = w;
        self.hb
            .jacobian_into(&x[..nd], p, jac.rb_mut().submatrix_mut(0, 0, nd, nd));
        let mut col = vec![0.0; nd];
        self.dfdomega(&x[..nd], w, p, &mut col);
        for (i, v) in col.iter().enumerate() {
            jac[(i, nd)] = *v / self.omega_scale;
        }
        for j in 0..=nd {
            jac[(nd, j)] = 0.0;
        }
        jac[(nd, self.phase)] = 1.0;
    }

    fn dfdp_into(&mut self, x: &[f64], p: f64, out: &mut [f64]) {
        let nd = self.hb.dim();
        self.hb.omega = self.omega_of(x);
        self.hb.dfdp_into(&x[..nd], p, &mut out[..nd]);
        out[nd] = 0.0;
    }

    fn prefers_newton(&self) -> bool {
        self.hb.prefers_newton()
    }

    /// Every DOF's coefficients, then ω [rad/s].
    fn reported_state(&mut self, x: &[f64], p: f64) -> Vec<f64> {
        let nd = self.hb.dim();
        let w = self.omega_of(x);
        self.hb.omega = w;
        let mut s = self.hb.reported_state(&x[..nd], p);
        s.push(w);
        s
    }

    /// Hill's multipliers less the trivial one (the nearest to +1).
    fn floquet_multipliers(&mut self, x: &[f64], p: f64) -> Option<Vec<C64>> {
        let nd = self.hb.dim();
        self.hb.omega = self.omega_of(x);
        let mut m = self.hb.floquet_multipliers(&x[..nd], p)?;
        let trivial = m
            .iter()
            .enumerate()
            .min_by(|a, b| {
                (a.1 - C64::new(1.0, 0.0))
                    .norm()
                    .total_cmp(&(b.1 - C64::new(1.0, 0.0)).norm())
            })
            .map(|(i, _)| i)?;
        m.remove(trivial);
        Some(m)
    }
}

/// Which way the limit cycles leave a Hopf point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Criticality {
    /// Small cycles on the unstable side of the equilibrium (stable cycles: a soft onset).
    Supercritical,
    /// Small cycles on the stable side (unstable cycles: a hard onset, hysteresis).
    Subcritical,
}

/// The limit cycles born at a Hopf point of a model's equilibrium branch in its speed.
#[derive(Clone, Debug)]
pub struct LimitCycles {
    /// The branch (each point's `frequency` the cycle's ω [rad/s]).
    pub curve: super::response::ResponseCurve,
    /// The Hopf point's criticality, from the branch's first point.
    pub criticality: Criticality,
}

/// Continues the limit cycles of `model` born at the Hopf point `hopf` (speed [rad/s], whirl
/// frequency ν [rad/s], `loses_stability` with rising speed) of its equilibrium branch, whose
/// equilibrium near it is `near`, by autonomous harmonic balance in the speed within `range`,
/// first towards the bound on the side the cycles are born (a subcritical branch that turns
/// at a fold goes on to the other). `None` when the model is harmonically excited (the orbits are free: only
/// constant loads), or no equilibrium, critical mode or first cycle is found.
#[allow(clippy::too_many_arguments)]
pub fn limit_cycles<S: SecondOrderSystem + Clone>(
    model: &S,
    hb_opts: &super::HarmonicOptions,
    opts: &crate::continuation::ContinuationOptions,
    hopf: &crate::modal::oil_whirl::HopfPoint,
    near: &crate::modal::EquilibriumPoint,
    range: (f64, f64),
    response_dof: usize,
    observer: &mut dyn crate::system::Observer,
) -> Option<LimitCycles> {
    use crate::system::ParamId;
    // A free orbit: no harmonic excitation (only constant loads).
    let forced = model
        .forcing()
        .iter()
        .any(|h| h.harmonic > 0 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0));
    if forced {
        return None;
    }
    let eq = crate::modal::equilibrium::continued(model, near, hopf.speed)?;
    let mut m = model.clone();
    let speed = m.resolve_param(&ParamId("speed".into()))?;
    m.set_param_of(&speed, hopf.speed);
    let (lambda, phi) = crate::modal::oil_whirl::critical_mode(&m, &eq.state)?;
    let nu = lambda.im;
    let n = m.ndof();
    let clearance = m
        .nonlinear()
        .iter()
        .filter_map(|e| e.film())
        .map(|f| f.clearance)
        .fold(f64::INFINITY, f64::min);
    let films: Vec<(Vec<usize>, Film)> = m
        .nonlinear()
        .iter()
        .filter_map(|e| Some((e.dofs().to_vec(), e.film()?)))
        .collect();
    let mut hb = HarmonicBalance::new(m, hb_opts, ParamId("speed".into()), nu);
    if hb_opts.condensed_on(&hb.system).is_some() {
        hb = hb.condensed();
    }
    // The phase DOF: the critical mode's largest entry among the unknowns' DOFs.
    let j = (0..n)
        .filter(|&d| hb.unknown_index(0, d).is_some())
        .max_by(|&a, &b| phi[a].norm().total_cmp(&phi[b].norm()))?;
    let turn = phi[j].conj() / phi[j].norm();
    let phi: Vec<C64> = phi.iter().map(|z| *z * turn / phi[j].norm()).collect();
    let a = 0.02
        * if clearance.is_finite() {
            clearance
        } else {
            1e-3
        };
    let nd = hb.dim();
    let mut x = vec![0.0; nd + 1];
    for d in 0..n {
        if let Some(i) = hb.unknown_index(0, d) {
            x[i] = eq.state[d];
            x[hb.unknown_index(1, d)?] = a * phi[d].re;
            x[hb.unknown_index(2, d)?] = -a * phi[d].im;
        }
    }
    let omega_scale = a / nu;
    x[nd] = nu * omega_scale;
    let mut auto = Autonomous::new(hb, j, omega_scale)?;
    let (x1, p1) = auto.orbit_of_amplitude(x, hopf.speed, a, 1e-10)?;
    let above = p1 > hopf.speed;
    let criticality = if above == hopf.loses_stability {
        Criticality::Supercritical
    } else {
        Criticality::Subcritical
    };
    let to = if above {
        range.0.max(range.1)
    } else {
        range.0.min(range.1)
    };
    let hb_out = super::HarmonicOptions {
        harmonics: auto.hb.harmonics(),
        samples: auto.hb.samples(),
        subharmonic: auto.hb.subharmonic(),
        condense: Some(auto.hb.is_condensed()),
    };
    let mut opts = opts.clone();
    if opts.state_scale == 0.0 {
        opts.state_scale = if clearance.is_finite() {
            clearance
        } else {
            50.0 * a
        };
    }
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    let mut branch = crate::continuation::Palc::new(&mut auto, opts, p1, to, "speed", observer)
        .with_bounds(lo, hi)
        .run(x1);
    // A whirl orbit grown to fill a clearance ends the branch at the wall, not at a step
    // too small.
    if !matches!(branch.status, Status::Success) {
        if let Some(last) = branch.points.last() {
            if peak_eccentricity(&auto.hb, &films, &last.state) > CONTACT_RATIO {
                branch.status = Status::BearingContact { at: last.parameter };
            }
        }
    }
    let frequencies: Vec<f64> = branch
        .points
        .iter_mut()
        .map(|p| p.state.pop().unwrap_or(f64::NAN))
        .collect();
    let mut curve = super::response::curve_from_branch(
        branch,
        "limit_cycles",
        None,
        response_dof,
        n,
        None,
        &hb_out,
    );
    for (p, w) in curve.points.iter_mut().zip(frequencies) {
        p.frequency = Some(w);
    }
    Some(LimitCycles { curve, criticality })
}

/// The largest eccentricity ratio a film's journal reaches over the orbit with harmonic
/// coefficients `x` (sampled at 64 instants per harmonic).
fn peak_eccentricity<S: SecondOrderSystem>(
    hb: &HarmonicBalance<S>,
    films: &[(Vec<usize>, Film)],
    x: &[f64],
) -> f64 {
    let h = hb.harmonics();
    let samples = 64 * h;
    let at = |d: usize, t: f64| -> f64 {
        let coef = |b: usize| hb.unknown_index(b, d).map_or(0.0, |i| x[i]);
        (1..=h).fold(coef(0), |acc, k| {
            let (sn, cs) = (k as f64 * t).sin_cos();
            acc + coef(2 * k - 1) * cs + coef(2 * k) * sn
        })
    };
    let mut peak = 0.0f64;
    for (dofs, film) in films {
        for i in 0..samples {
            let t = std::f64::consts::TAU * i as f64 / samples as f64;
            peak = peak.max(film.eccentricity(dofs, |d| at(d, t)));
        }
    }
    peak
}

/// The result of `kind = "limit_cycles"`: the Hopf point the cycles start at, its criticality
/// and the branch (`null` when no Hopf point lies in the speed range).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct LimitCycleResult {
    /// Format version.
    pub schema_version: u32,
    /// `limit_cycles`.
    pub kind: String,
    /// How the run ended.
    pub status: crate::system::Status,
    /// The Hopf point of the equilibrium branch.
    pub hopf: Option<crate::modal::oil_whirl::HopfPoint>,
    /// Super- or subcritical.
    pub criticality: Option<Criticality>,
    /// The cycles (each point's `frequency` the whirl frequency ω [rad/s]).
    pub curve: Option<super::response::ResponseCurve>,
    /// The same cycles by shooting on the HHT-α map, when asked for (`kind` `shooting`,
    /// each point's `frequency` 2π/T, `coefficients` the unknowns [q₀; v₀/ν_r; τ]).
    #[serde(default)]
    pub shooting: Option<super::response::ResponseCurve>,
}
