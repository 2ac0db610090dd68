//! Two-parameter continuation of folds of the harmonic-balance response.
//!
//! A fold in ω is a solution where F_x is singular. The standard extended system
//! (Moore & Spence 1980; Seydel, *Practical Bifurcation and Stability Analysis*, §5.4)
//!
//! F(x; ω, p) = 0,  F_x(x; ω, p) φ = 0,  |φ|² − σ² = 0,
//!
//! in the unknowns (x, φ, ω) is regular at a quadratic fold and is continued in the second
//! parameter p by the same pseudo-arclength engine. Its Jacobian needs the second derivative
//! F_xx[φ, ·], which is one extra HB Jacobian: (F_x(x + hφ) − F_x(x))/h (symmetry of F_xx).
//! Where two folds meet and annihilate, the fold curve turns back in p: that fold of the
//! extended system is the **cusp**.

use super::balance::{HarmonicBalance, HarmonicOptions};
use super::measure::peak_amplitude;
use super::response::{continue_response, SCHEMA_VERSION};
use crate::continuation::{ContinuationOptions, Palc};
use crate::linalg::Lu;
use crate::system::{
    fd_step, Observer, ParamId, Residual, SecondOrderSystem, Silent, Stats, Status,
};
use faer::{Mat, MatMut};
use serde::{Deserialize, Serialize};

/// The extended fold system around a harmonic-balance residual continued in `p`.
pub struct FoldSystem<S: SecondOrderSystem> {
    /// The HB residual (its continuation parameter is the second parameter p).
    pub hb: HarmonicBalance<S>,
    sigma: f64,
    omega_scale: f64,
    jac: Mat<f64>,
    jac2: Mat<f64>,
    f: Vec<f64>,
    tmp: Vec<f64>,
}

impl<S: SecondOrderSystem> FoldSystem<S> {
    /// Number of HB unknowns N.
    fn nx(&self) -> usize {
        self.hb.dim()
    }
    /// Splits the unknowns v = (x, φ, ω̃) with ω = ω̃ · omega_scale.
    fn omega_of(&self, v: &[f64]) -> f64 {
        v[2 * self.nx()] * self.omega_scale
    }
}

impl<S: SecondOrderSystem> Residual for FoldSystem<S> {
    fn dim(&self) -> usize {
        2 * self.hb.dim() + 1
    }

    fn residual_into(&mut self, v: &[f64], p: f64, out: &mut [f64]) {
        let nx = self.nx();
        self.hb.omega = self.omega_of(v);
        let (x, phi) = (&v[..nx], &v[nx..2 * nx]);
        self.hb.residual_into(x, p, &mut out[..nx]);
        self.hb.jacobian_into(x, p, self.jac.as_mut());
        for i in 0..nx {
            let mut s = 0.0;
            for j in 0..nx {
                s += self.jac[(i, j)] * phi[j];
            }
            out[nx + i] = s;
        }
        // |φ|² = σ²: a normalisation that never degenerates as φ turns along the curve.
        out[2 * nx] = (crate::linalg::dot(phi, phi) - self.sigma * self.sigma) / (2.0 * self.sigma);
    }

    fn jacobian_into(&mut self, v: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        let nx = self.nx();
        let omega = self.omega_of(v);
        self.hb.omega = omega;
        let (x, phi) = (&v[..nx], &v[nx..2 * nx]);
        jac.fill(0.0);
        self.hb.jacobian_into(x, p, self.jac.as_mut());
        // F_xx[φ, ·] by a directional difference of the Jacobian.
        let pn = crate::linalg::norm_inf(phi).max(1e-300);
        let xn = crate::linalg::norm_inf(x).max(1e-300);
        let h = 1e-7 * xn / pn;
        let xp: Vec<f64> = x.iter().zip(phi).map(|(a, b)| a + h * b).collect();
        self.hb.jacobian_into(&xp, p, self.jac2.as_mut());
        for i in 0..nx {
            for j in 0..nx {
                let a = self.jac[(i, j)];
                jac[(i, j)] = a;
                jac[(nx + i, nx + j)] = a;
                jac[(nx + i, j)] = (self.jac2[(i, j)] - a) / h;
            }
        }
        // ω columns by central differences of the first two equation blocks.
        let hw = fd_step(omega);
        let mut vp = v.to_vec();
        vp[2 * nx] = (omega + hw) / self.omega_scale;
        self.f.resize(2 * nx + 1, 0.0);
        self.tmp.resize(2 * nx + 1, 0.0);
        let mut f = std::mem::take(&mut self.f);
        let mut tmp = std::mem::take(&mut self.tmp);
        self.residual_into(&vp, p, &mut f);
        vp[2 * nx] = (omega - hw) / self.omega_scale;
        self.residual_into(&vp, p, &mut tmp);
        for i in 0..2 * nx {
            jac[(i, 2 * nx)] = (f[i] - tmp[i]) / (2.0 * hw) * self.omega_scale;
        }
        self.f = f;
        self.tmp = tmp;
        self.hb.omega = omega;
        for j in 0..nx {
            jac[(2 * nx, nx + j)] = phi[j] / self.sigma;
        }
    }
}

/// One point of a fold curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FoldPoint {
    /// Excitation frequency of the fold ω [rad/s].
    pub omega: f64,
    /// Second parameter value.
    pub parameter: f64,
    /// max |q| at the response DOF at the fold.
    pub amplitude: f64,
    /// Index into `events` when this point is a cusp.
    pub event: Option<usize>,
}

/// A special point of a fold curve (a cusp).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FoldEvent {
    /// `cusp`.
    pub kind: String,
    /// Second parameter at the event.
    pub parameter: f64,
    /// ω at the event [rad/s].
    pub omega: f64,
    /// max |q| at the response DOF.
    pub amplitude: f64,
    /// Index of the event's point.
    pub point: usize,
    /// Located to the arclength tolerance.
    pub located: bool,
}

/// The result of a `fold_curve` analysis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FoldCurve {
    /// Layout version.
    pub schema_version: u32,
    /// `fold_curve`.
    pub kind: String,
    /// Name of the second parameter.
    pub parameter: String,
    /// The DOF whose amplitude is reported.
    pub response_dof: usize,
    /// Points in order along the curve.
    pub points: Vec<FoldPoint>,
    /// Cusps.
    pub events: Vec<FoldEvent>,
    /// How the run ended.
    pub status: Status,
    /// Work counters (of the fold continuation).
    pub stats: Stats,
}

/// Finds the `fold_index`-th fold of the FRF over `omega` at p = `from` and follows it in p
/// from `from` to `to`.
#[allow(clippy::too_many_arguments)]
pub fn fold_curve<S: SecondOrderSystem + Clone>(
    mut system: S,
    hb_opts: &HarmonicOptions,
    opts: &ContinuationOptions,
    omega: [f64; 2],
    param: ParamId,
    from: f64,
    to: f64,
    fold_index: usize,
    response_dof: usize,
    observer: &mut dyn Observer,
) -> FoldCurve {
    let fail = |status: Status, stats: Stats| FoldCurve {
        schema_version: SCHEMA_VERSION,
        kind: "fold_curve".into(),
        parameter: param.0.clone(),
        response_dof,
        points: Vec::new(),
        events: Vec::new(),
        status,
        stats,
    };
    system.set_param(&param, from);
    let mut frf_opts = opts.clone();
    frf_opts.stability = false;
    frf_opts.events = true;
    let frf = continue_response(
        system.clone(),
        hb_opts,
        &frf_opts,
        ParamId::omega(),
        omega[0],
        omega[1],
        0.0,
        response_dof,
        &mut Silent,
    );
    let Some(ev) = frf
        .events
        .iter()
        .filter(|e| e.kind == "fold")
        .nth(fold_index)
    else {
        return fail(Status::start_failed(f64::NAN), frf.stats);
    };
    let x0 = frf.points[ev.point].coefficients.clone();
    let omega0 = ev.parameter;
    let n = system.ndof();
    let mut hb = HarmonicBalance::new(system, hb_opts, param.clone(), omega0);
    let nx = hb.dim();
    // Null vector of F_x at the fold by two steps of inverse iteration.
    let mut j = Mat::zeros(nx, nx);
    hb.jacobian_into(&x0, from, j.as_mut());
    let mut lu = Lu::new(nx);
    lu.factor(j.as_ref());
    let mut phi: Vec<f64> = (0..nx).map(|i| 1.0 + 0.1 * (i as f64).sin()).collect();
    for _ in 0..3 {
        lu.solve_in_place(&mut phi);
        let m = crate::linalg::norm_inf(&phi);
        if !m.is_finite() || m == 0.0 {
            return fail(Status::start_failed(f64::NAN), frf.stats);
        }
        phi.iter_mut().for_each(|v| *v /= m);
    }
    let sx = crate::linalg::norm_inf(&x0).max(1e-300);
    phi.iter_mut().for_each(|v| *v *= sx);
    let sigma = crate::linalg::norm2(&phi);
    let omega_scale = omega0.abs().max(1e-300) / sx;
    let mut sys = FoldSystem {
        hb,
        sigma,
        omega_scale,
        jac: Mat::zeros(nx, nx),
        jac2: Mat::zeros(nx, nx),
        f: Vec::new(),
        tmp: Vec::new(),
    };
    let mut v0 = x0;
    v0.extend_from_slice(&phi);
    v0.push(omega0 / omega_scale);
    let mut fopts = opts.clone();
    fopts.stability = false;
    fopts.state_scale = sx;
    let branch = Palc::new(&mut sys, fopts, from, to, &param.0, observer).run(v0);
    let mut points = Vec::new();
    for p in &branch.points {
        let coef: Vec<f64> = (0..(2 * hb_opts.harmonics + 1))
            .map(|b| p.state[b * n + response_dof])
            .collect();
        points.push(FoldPoint {
            omega: p.state[2 * nx] * omega_scale,
            parameter: p.parameter,
            amplitude: peak_amplitude(&coef),
            event: p.event,
        });
    }
    let events = branch
        .events
        .iter()
        .filter(|e| e.kind == crate::continuation::EventKind::Fold)
        .map(|e| FoldEvent {
            kind: "cusp".into(),
            parameter: e.parameter,
            omega: points[e.point].omega,
            amplitude: points[e.point].amplitude,
            point: e.point,
            located: e.located,
        })
        .collect::<Vec<_>>();
    // Only cusps are reported; points keep their event index only if it is a cusp.
    let cusp_points: Vec<usize> = events.iter().map(|e| e.point).collect();
    for (i, p) in points.iter_mut().enumerate() {
        p.event = cusp_points.iter().position(|&k| k == i);
    }
    FoldCurve {
        schema_version: SCHEMA_VERSION,
        kind: "fold_curve".into(),
        parameter: param.0,
        response_dof,
        points,
        events,
        status: branch.status,
        stats: branch.stats,
    }
}
