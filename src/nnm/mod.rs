//! Nonlinear normal modes: backbones (families of free periodic orbits of a conservative
//! model) continued from its linear modes, by harmonic balance or by shooting.

pub mod backbone;
pub mod shooting;

pub use backbone::{backbone, Backbone, BackboneError, BackbonePoint, BackboneRange};
pub use shooting::backbone_by_shooting;
