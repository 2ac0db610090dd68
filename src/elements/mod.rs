//! Nonlinear elements acting on any number of DOFs, each with its analytic Jacobian. (The
//! scalar springs and dampers of the matrix models live in `models::nonlinear`.)

pub mod polynomial;

pub use polynomial::Polynomial;
