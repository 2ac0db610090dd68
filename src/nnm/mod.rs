//! Nonlinear normal modes: backbones (families of free periodic orbits of a conservative
//! model) continued from its linear modes, by harmonic balance or by shooting; invariant
//! manifolds of a mode pair and their one-DOF reduced dynamics.

pub mod backbone;
pub mod galerkin;
pub mod manifold;
pub mod reduced_model;
pub mod shooting;

pub use backbone::{
    backbone, switch_at_branch_point, Backbone, BackboneError, BackboneEvent, BackbonePoint,
    BackboneRange,
};
pub use shooting::backbone_by_shooting;
