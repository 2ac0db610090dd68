//! Nonlinear elements acting on any number of DOFs, each with its analytic Jacobian. (The
//! scalar springs and dampers of the matrix models live in `models::nonlinear`.)
//!
//! * [`Polynomial`] — a polynomial force over several DOFs.
//! * [`Rub`] — rotor–stator rub: radial contact with Coulomb friction at a node.
//! * [`BallBearing`] — a ball bearing with clearance, Hertz contacts and varying compliance.

pub mod ball_bearing;
pub mod polynomial;
pub mod rub;

pub use ball_bearing::BallBearing;
pub use polynomial::Polynomial;
pub use rub::Rub;
