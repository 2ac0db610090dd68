//! Newton, pseudo-arclength continuation with located special points, and the branch result.

pub mod branch;
pub mod newton;
pub mod palc;

pub use branch::{Branch, BranchPoint, Event, EventKind};
pub use palc::{ContinuationOptions, Palc, StepOutcome};
