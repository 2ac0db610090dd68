//! Nonlinear normal modes: backbones (families of free periodic orbits of a conservative
//! model) continued from its linear modes.

pub mod backbone;

pub use backbone::{backbone, Backbone, BackboneError, BackbonePoint, BackboneRange};
