//! Harmonic balance (AFT) and Hill stability of periodic responses.

pub mod autonomous;
pub mod balance;
pub mod condensed;
pub mod cost;
pub mod hill;
pub mod hill_krylov;
mod linear;
pub mod measure;

pub use balance::{HarmonicBalance, HarmonicOptions};
pub mod fold_curve;
pub mod response;
