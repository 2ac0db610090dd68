//! Plots: one function per result type; depends on result types only.

mod backbone;
mod bearing;
mod manifold;
mod response;
mod rotor;
mod style;
mod time;
mod waterfall;

pub use backbone::backbone;
pub use bearing::{bearing_equilibrium, limit_cycles};
pub use manifold::invariant_manifold;
pub use response::{fold_curve, response_curve, response_curve_marked, Marks};
pub use rotor::{campbell, modal, stability, stability_map, unbalance};
pub use time::{bifurcation_diagram, lyapunov, spectrum, trajectory};
pub use waterfall::waterfall;

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The backend failed (file not writable, font problem, …).
    #[error("cannot draw {path}: {message}")]
    Draw { path: String, message: String },
    /// The file name ends in neither `.svg` nor `.png`.
    #[error("unsupported plot file extension: {0}")]
    Extension(String),
}
