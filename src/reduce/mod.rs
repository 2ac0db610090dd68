//! Linear reductions: Craig–Bampton, Guyan and modal truncation ([`basis`]), and the rotor
//! projected on such a basis ([`ReducedRotor`]), which is again a structure: a composed model
//! on it ([`crate::models::MechanicalModel::reduced`]) takes the nonlinear elements and loads
//! on its kept boundary DOFs and runs every dynamics analysis.

pub mod basis;
pub mod reduced_rotor;

pub use basis::{craig_bampton, modal_truncation, Basis, Method, ReduceError};
pub use reduced_rotor::ReducedRotor;
