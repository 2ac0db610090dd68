//! # whirl
//!
//! Nonlinear dynamics of rotating machinery and flexible structures. A model (matrices plus
//! local nonlinear elements) feeds harmonic balance; pseudo-arclength continuation follows its
//! periodic responses in frequency or in any named parameter, with Hill stability and located
//! folds, branch points, period doublings and Neimark–Sacker points; results are written as
//! CSV + JSON and plotted to SVG/PNG.
//!
//! Finite-element rotors ([`fe`]: Timoshenko shaft elements, disks, bearings, the asymmetric
//! shaft in the rotating frame) feed the linear rotordynamic analyses of [`modal`]: complex
//! modes, Campbell diagrams with critical speeds, stability thresholds, unbalance response and
//! stability maps.
//!
//! Workflow: build a [`models::MechanicalModel`], wrap it in
//! [`harmonic::HarmonicBalance`] (a [`system::Residual`]), continue it with
//! [`continuation::Palc`]; or let [`harmonic::response`] do all three. In the time domain,
//! [`time::StateSpace`] turns the model into x' = f(t, x) for [`time::Dopri5`] (or integrate it
//! directly with [`time::Newmark`]), [`time::section`] samples Poincaré sections, and
//! [`time::Shooting`] is the periodic-orbit [`system::Residual`] that the same PALC engine
//! continues, with Floquet multipliers from the monodromy matrix.
//!
//! ```
//! use whirl::harmonic::{response, HarmonicOptions};
//! use whirl::continuation::ContinuationOptions;
//! use whirl::system::{ParamId, Silent};
//!
//! // x'' + 0.05 x' + x + 0.3 x³ = 0.2 cos(ω t), ω from 0.6 to 2.0 rad/s.
//! let duffing = whirl::models::duffing(1.0, 0.05, 1.0, 0.3, 0.2);
//! let curve = response::continue_response(
//!     duffing, &HarmonicOptions::default(), &ContinuationOptions::default(),
//!     ParamId::omega(), 0.6, 2.0, 0.0, 0, &mut Silent);
//! assert!(curve.status.is_success());
//! let folds = curve.events.iter().filter(|e| e.kind == "fold").count();
//! assert_eq!(folds, 2);
//! ```

// Index loops read like the equations in numeric kernels; keep them.
#![allow(clippy::needless_range_loop)]

pub mod continuation;
pub mod elements;
pub mod explore;
pub mod fe;
pub mod harmonic;
pub mod linalg;
pub mod modal;
pub mod models;
pub mod nan_json;
pub mod nnm;
pub mod plot;
pub mod reduce;
pub mod study;
pub mod system;
pub mod time;
