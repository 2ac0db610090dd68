//! Plots: one function per result type; depends on result types only.

mod style;

pub mod response;

pub use response::{fold_curve, response_curve, PlotError};
pub use style::init_fonts;
