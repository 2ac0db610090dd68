//! Harmonic balance (AFT) and Hill stability of periodic responses.

pub mod balance;
pub mod hill;
pub mod measure;

pub use balance::{HarmonicBalance, HarmonicOptions};
pub mod fold_curve;
pub mod response;
