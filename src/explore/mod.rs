//! Samplers over parameter space and views of trajectories: brute-force bifurcation
//! diagrams, sampled trajectories with their sections, amplitude spectra.

pub mod bifurcation;
pub mod trajectory;
pub mod waterfall;

pub use bifurcation::{
    bifurcation_diagram, Diagram, DiagramOptions, DiagramValue, Direction, Overlay, SectionSampler,
    Sweep,
};
pub use trajectory::{
    amplitude_spectrum, sample_trajectory, LyapunovEstimate, Spectrum, Trajectory, Window,
};
