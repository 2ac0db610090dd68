//! Closed-form and matrix models: the generic mechanical system and its nonlinear elements, the
//! spatial pendulum and the Galerkin-reduced thin-walled beam.

mod beam_modes;
pub mod loads;
pub mod mechanical;
pub mod nonlinear;
pub mod on_boundary;
pub mod spatial_pendulum;
pub mod speed_profile;
pub mod thin_walled_beam;

pub use loads::{Load, Loads};
pub use mechanical::{duffing, MechanicalModel, Structure};
pub use spatial_pendulum::{SpatialPendulum, SpatialPendulumParams, SpinMode};
pub use speed_profile::SpeedProfile;
pub use thin_walled_beam::{
    BeamBoundary, BeamDirection, BeamField, BeamForcing, SectionProperties, SectionShape,
    ThinWalledBeam, ThinWalledBeamParams,
};
