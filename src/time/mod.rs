//! Time-domain analysis: explicit and implicit integrators, Poincaré sections, shooting and
//! Lyapunov exponents.
//!
//! * [`Dopri5`] — Dormand–Prince 5(4) with PI step control, FSAL and the 4th-order dense output
//!   of Hairer, Nørsett & Wanner, *Solving ODEs I* (2nd ed., 1993), §II.4–II.6; or fixed steps
//!   for reproducible sampling ([`IntegratorOptions::fixed_step`]).
//! * [`Newmark`] — Newmark average acceleration and HHT-α (Hilber, Hughes & Taylor 1977) for
//!   [`crate::system::SecondOrderSystem`]s, Newton iterations on the nonlinear forces.
//! * [`StateSpace`] — a second-order system as x' = f(t, x) with x = [q; q̇].
//! * [`Stepper`] — the face both integrators show to sections, sampled trajectories and
//!   diagrams; [`Method`] names the one an analysis runs.
//! * [`section`] — stroboscopic and hyperplane Poincaré sections.
//! * [`Shooting`] — periodic orbits as a [`crate::system::Residual`] (forced or autonomous), with
//!   the monodromy matrix from the variational equations and Floquet multipliers;
//!   [`period_doubling_cascade`] follows a cascade by continuation and branch switching.
//! * [`lyapunov`] — the largest Lyapunov exponent (Benettin et al. 1980).
//!
//! ```
//! use whirl::system::{FirstOrderSystem, ParamId, Residual};
//! use whirl::time::{section, Dopri5, IntegratorOptions, Shooting, ShootingOptions, StateSpace};
//!
//! // x'' + 0.05 x' + x + 0.3 x³ = 0.2 cos(0.7 t): 10 stroboscopic samples after 200 periods.
//! let model = whirl::models::duffing(1.0, 0.05, 1.0, 0.3, 0.2);
//! let mut sys = StateSpace::new(model, 0.7).unwrap();
//! let period = sys.forcing_period().unwrap();
//! let mut integ = Dopri5::new(sys.dim(), IntegratorOptions::default());
//! integ.init(&mut sys, 0.0, &[0.0, 0.0]);
//! let mut samples = Vec::new();
//! let status = section::stroboscopic(&mut sys, &mut integ, period, 200, 10, 1, &mut samples);
//! assert!(status.is_success() && samples.len() == 20);
//!
//! // The same orbit by shooting: F(x₀) = φ_T(x₀) − x₀ ≈ 0 at the settled sample.
//! let mut shooting = Shooting::forced(sys, ParamId::omega(), 1, ShootingOptions::default()).unwrap();
//! let mut f = [0.0; 2];
//! shooting.residual_into(&samples[18..], 0.7, &mut f);
//! assert!(f.iter().all(|v| v.abs() < 1e-6));
//! let multipliers = shooting.floquet_multipliers(&samples[18..], 0.7).unwrap();
//! assert!(multipliers.iter().all(|m| m.norm() < 1.0)); // stable
//! ```
//!
//! Bad input never panics and never hangs: step-size underflow, blow-up and non-converging
//! implicit steps end as a [`crate::system::Status`]; invalid options are reported by
//! `validate()`.

mod dopri5;
pub mod lyapunov;
mod newmark;
pub mod newmark_shooting;
pub mod section;
mod shooting;
mod state_space;
mod stepper;
mod variational;

pub use dopri5::Dopri5;
pub use lyapunov::{largest_lyapunov, LyapunovResult};
pub use newmark::{Newmark, NewmarkOptions};
pub use newmark_shooting::NewmarkShooting;
pub use section::{hyperplane_crossings, stroboscopic, Crossing, Hyperplane};
pub use shooting::{
    period_doubling_cascade, Cascade, CascadeOptions, DoublingPoint, Shooting, ShootingOptions,
};
pub use state_space::{is_forced, StateSpace};
pub use stepper::{Method, Stepper};
pub use variational::Variational;

use serde::{Deserialize, Serialize};

/// Options of the explicit integrator [`Dopri5`].
///
/// The local error estimate e of each step is accepted when
/// ‖e / (atol + rtol·max(|x_old|, |x_new|))‖_rms ≤ 1 (Hairer et al. 1993, eq. II.4.11).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorOptions {
    /// Relative tolerance of the local error (> 0).
    pub rtol: f64,
    /// Absolute tolerance of the local error [state units] (> 0).
    pub atol: f64,
    /// First step [s]; `None` picks it from the rhs (Hairer's `hinit`).
    pub h_init: Option<f64>,
    /// Floor of the step, relative: a step below `h_min · max(1, |t|)` ends the run with
    /// `StepSizeTooSmall` (1e-14 is ~50 ulps of t).
    pub h_min: f64,
    /// Largest step [s] (may be infinite; JSON writes infinity as `null`, which reads back as
    /// infinity).
    #[serde(deserialize_with = "infinite_if_null")]
    pub h_max: f64,
    /// Largest number of step attempts (accepted + rejected) per `integrate_to`/`step` run.
    pub max_steps: usize,
    /// Fixed step [s]: no error control, every step is exactly this long except the last one
    /// before a target time, which is shortened to land on it.
    pub fixed_step: Option<f64>,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        IntegratorOptions {
            rtol: 1e-9,
            atol: 1e-12,
            h_init: None,
            h_min: 1e-14,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            fixed_step: None,
        }
    }
}

impl IntegratorOptions {
    /// Checks the options; the message names the offending key and what was expected.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.rtol) || self.rtol >= 1.0 {
            return Err(format!(
                "rtol: expected a number in (0, 1), got {}",
                self.rtol
            ));
        }
        if !pos(self.atol) {
            return Err(format!(
                "atol: expected a finite number > 0, got {}",
                self.atol
            ));
        }
        if let Some(h) = self.h_init {
            if !pos(h) {
                return Err(format!("h_init: expected a finite number > 0, got {h}"));
            }
        }
        if !pos(self.h_min) || self.h_min >= 1e-2 {
            return Err(format!(
                "h_min: expected a number in (0, 0.01), got {}",
                self.h_min
            ));
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return Err(format!("h_max: expected a number > 0, got {}", self.h_max));
        }
        if self.max_steps == 0 {
            return Err("max_steps: expected a whole number ≥ 1".into());
        }
        if let Some(h) = self.fixed_step {
            if !pos(h) {
                return Err(format!("fixed_step: expected a finite number > 0, got {h}"));
            }
        }
        Ok(())
    }
}

/// Reads a number, `null` meaning +∞ (serde_json writes non-finite numbers as `null`).
fn infinite_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// Work counters of an integrator.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegratorStats {
    /// Right-hand-side evaluations (for [`Newmark`]: residual evaluations).
    pub rhs_evaluations: usize,
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
    /// Newton iterations (implicit integrators).
    pub newton_iterations: usize,
    /// LU factorisations (implicit integrators).
    pub factorizations: usize,
}
