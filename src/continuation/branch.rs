//! The result of a continuation run: points, located special points, status and work counts.

use crate::system::{Stats, Status};
use serde::{Deserialize, Serialize};

/// One solution on a branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// Continuation parameter value (SI units of the parameter).
    pub parameter: f64,
    /// The unknowns u of the residual (for harmonic balance: the Fourier coefficients).
    pub state: Vec<f64>,
    /// Scaled pseudo-arclength from the start of the branch.
    pub arclength: f64,
    /// Stability, when the residual knows it (Floquet multipliers all inside the unit circle).
    pub stable: Option<bool>,
    /// Floquet multipliers as (re, im) pairs, when known.
    pub multipliers: Vec<[f64; 2]>,
    /// Index into the branch's events when this point is a located special point.
    pub event: Option<usize>,
}

/// Kinds of special points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// Limit point: the branch turns back in the parameter (a real multiplier through +1).
    Fold,
    /// Simple branch point: two branches cross (the bordered Jacobian's determinant changes sign).
    BranchPoint,
    /// A real Floquet multiplier through −1: a period-2ν branch is born.
    PeriodDoubling,
    /// A complex pair of Floquet multipliers through the unit circle: a torus is born.
    NeimarkSacker,
    /// A pair of eigenvalues of an equilibrium through the imaginary axis.
    Hopf,
    /// On a fold curve: two folds meet and disappear (the fold curve turns in its parameter).
    Cusp,
}

impl EventKind {
    /// The snake_case name used in files.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::Fold => "fold",
            EventKind::BranchPoint => "branch_point",
            EventKind::PeriodDoubling => "period_doubling",
            EventKind::NeimarkSacker => "neimark_sacker",
            EventKind::Hopf => "hopf",
            EventKind::Cusp => "cusp",
        }
    }
}

/// A special point found along the branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// What happens there.
    pub kind: EventKind,
    /// Index of the point in [`Branch::points`].
    pub point: usize,
    /// Parameter value at the event.
    pub parameter: f64,
    /// Whether the test function's zero was located (to the arclength tolerance) or only
    /// bracketed between two points.
    pub located: bool,
    /// The Floquet multiplier that crosses the unit circle, as (re, im), when known.
    pub multiplier: Option<[f64; 2]>,
}

/// A continuation result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// Name of the continuation parameter.
    pub parameter: String,
    /// Points in the order they were computed, located special points included.
    pub points: Vec<BranchPoint>,
    /// Special points, in order along the branch.
    pub events: Vec<Event>,
    /// How the run ended.
    pub status: Status,
    /// Work counters.
    pub stats: Stats,
}
