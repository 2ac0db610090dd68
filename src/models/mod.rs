//! Closed-form and matrix models: the generic mechanical system and its nonlinear elements.

pub mod mechanical;
pub mod nonlinear;

pub use mechanical::{duffing, MechanicalModel};
