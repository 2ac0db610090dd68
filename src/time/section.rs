//! Poincaré sections on the trajectories of any [`Stepper`] ([`super::Dopri5`] or
//! [`super::Newmark`]).
//!
//! * Stroboscopic: the state once every ν forcing periods, x(t₀ + (N_transient + jν) T),
//!   j = 0, 1, …, the first sample at the end of the transient; each
//!   sample time is a landing point of the integrator (the last step before it is shortened),
//!   so samples carry the integration error only, no interpolation error.
//! * Hyperplane: the crossings of g(x) = n·x − c = 0 in a chosen direction, located on the
//!   dense output of the step that brackets them by the Illinois variant of regula falsi
//!   (Dowell & Jarratt 1971) to |Δt| ≤ 1e-13 (1 + |t|): the located time carries the dense
//!   output's error only (~rtol), well inside 1e-10 at rtol = 1e-12.

use super::Stepper;
use crate::system::{FirstOrderSystem, Status};
use serde::{Deserialize, Serialize};

/// Samples `samples` stroboscopic sections of `sys`, every `every` (ν ≥ 1) periods `period`
/// [s], after `transient_periods` periods, starting from the integrator's current time t₀ and
/// state: sample j is the state at t₀ + (transient_periods + j·every)·period, j = 0..samples. The states are appended to `out` (samples × dim, row after row). Zero samples, ν = 0
/// or a period that is not finite and > 0 end with `StartFailed` and append nothing.
pub fn stroboscopic<S: FirstOrderSystem, I: Stepper<S>>(
    sys: &mut S,
    integ: &mut I,
    period: f64,
    transient_periods: usize,
    samples: usize,
    every: usize,
    out: &mut Vec<f64>,
) -> Status {
    if samples == 0 || every == 0 || !(period.is_finite() && period > 0.0) {
        return Status::start_failed(f64::NAN);
    }
    let t0 = integ.t();
    let s = integ.integrate_to(sys, t0 + transient_periods as f64 * period);
    if !s.is_success() {
        return s;
    }
    for j in 0..samples {
        let k = transient_periods + j * every;
        let s = integ.integrate_to(sys, t0 + k as f64 * period);
        if !s.is_success() {
            return s;
        }
        out.extend_from_slice(integ.x());
    }
    Status::Success
}

/// Which crossings of a hyperplane count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crossing {
    /// g goes from negative to positive.
    Positive,
    /// g goes from positive to negative.
    Negative,
    /// Either way.
    Both,
}

/// The hyperplane g(x) = normal · x − offset = 0 with a crossing direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hyperplane {
    /// Normal vector (length dim).
    pub normal: Vec<f64>,
    /// Offset c in n · x = c.
    pub offset: f64,
    /// Counted direction.
    pub direction: Crossing,
}

impl Hyperplane {
    /// g(x).
    pub fn g(&self, x: &[f64]) -> f64 {
        self.normal.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() - self.offset
    }
    /// Whether g going from `g0` to `g1` is a crossing in the plane's direction.
    pub fn counts(&self, g0: f64, g1: f64) -> bool {
        let up = g0 < 0.0 && g1 >= 0.0;
        let down = g0 > 0.0 && g1 <= 0.0;
        match self.direction {
            Crossing::Positive => up,
            Crossing::Negative => down,
            Crossing::Both => up || down,
        }
    }
    /// Checks the plane against the system dimension.
    pub fn validate(&self, dim: usize) -> Result<(), String> {
        if self.normal.len() != dim {
            return Err(format!(
                "normal: expected {dim} components, got {}",
                self.normal.len()
            ));
        }
        if self.normal.iter().all(|v| *v == 0.0) || self.normal.iter().any(|v| !v.is_finite()) {
            return Err("normal: expected a finite, non-zero vector".into());
        }
        if !self.offset.is_finite() {
            return Err("offset: expected a finite number".into());
        }
        Ok(())
    }
}

/// Collects `samples` crossings of `plane` after integrating `transient_time` [s] from the
/// integrator's current point; the states at the crossings are appended to `out`. Ends with
/// `SectionNotCrossed { at }` when fewer than `samples` crossings happen within `time_limit`
/// [s] after the transient. Bad input (zero samples, a plane of the wrong dimension, a
/// non-positive time limit) ends with `StartFailed` before any work.
#[allow(clippy::too_many_arguments)]
pub fn hyperplane_crossings<S: FirstOrderSystem, I: Stepper<S>>(
    sys: &mut S,
    integ: &mut I,
    plane: &Hyperplane,
    transient_time: f64,
    samples: usize,
    time_limit: f64,
    out: &mut Vec<f64>,
) -> Status {
    hyperplane_crossings_timed(
        sys,
        integ,
        plane,
        transient_time,
        samples,
        time_limit,
        out,
        None,
    )
}

/// [`hyperplane_crossings`] that also appends the crossing times [s] to `times`.
#[allow(clippy::too_many_arguments)]
pub fn hyperplane_crossings_timed<S: FirstOrderSystem, I: Stepper<S>>(
    sys: &mut S,
    integ: &mut I,
    plane: &Hyperplane,
    transient_time: f64,
    samples: usize,
    time_limit: f64,
    out: &mut Vec<f64>,
    mut times: Option<&mut Vec<f64>>,
) -> Status {
    let n = sys.dim();
    if samples == 0
        || plane.validate(n).is_err()
        || !(time_limit.is_finite() && time_limit > 0.0)
        || !(transient_time.is_finite() && transient_time >= 0.0)
    {
        return Status::start_failed(f64::NAN);
    }
    let s = integ.integrate_to(sys, integ.t() + transient_time);
    if !s.is_success() {
        return s;
    }
    let t_limit = integ.t() + time_limit;
    let mut found = 0;
    let mut buf = vec![0.0; n];
    let mut g0 = plane.g(integ.x());
    integ.reset_step_budget();
    integ.set_stop(Some(t_limit));
    while found < samples {
        if integ.t() >= t_limit {
            integ.set_stop(None);
            return Status::SectionNotCrossed { at: integ.t() };
        }
        if let Err(s) = integ.step(sys) {
            integ.set_stop(None);
            return s;
        }
        let g1 = plane.g(integ.x());
        if plane.counts(g0, g1) {
            let tc = locate::<S, I>(integ, plane, g0, g1, &mut buf);
            integ.dense_into(tc, &mut buf);
            out.extend_from_slice(&buf);
            if let Some(ts) = times.as_deref_mut() {
                ts.push(tc);
            }
            found += 1;
        }
        g0 = g1;
    }
    integ.set_stop(None);
    Status::Success
}

/// Root of g(x(t)) on the last step [t_prev, t] by Illinois regula falsi on the dense output.
fn locate<S: ?Sized, I: Stepper<S>>(
    integ: &I,
    plane: &Hyperplane,
    g_a: f64,
    g_b: f64,
    buf: &mut [f64],
) -> f64 {
    let (mut a, mut b) = (integ.t_prev(), integ.t());
    let (mut fa, mut fb) = (g_a, g_b);
    if fb == 0.0 {
        return b;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= 1e-13 * (1.0 + b.abs()) {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c.is_finite() && c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        integ.dense_into(c, buf);
        let fc = plane.g(buf);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    if fa.abs() < fb.abs() {
        a
    } else {
        b
    }
}
