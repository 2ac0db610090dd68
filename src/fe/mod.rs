//! Finite-element rotors: rotating Timoshenko shaft elements, rigid disks and point masses,
//! linear bearings and seals, and their assembly into a [`SecondOrderSystem`] with the spin
//! speed as parameter (dense, or sparse from the same loop: [`assembly`]); lateral DOFs per
//! node, optionally with the axial and torsional ones ([`DofSet`]); rotors read from ROSS
//! files.
//!
//! [`SecondOrderSystem`]: crate::system::SecondOrderSystem

pub mod assembly;
pub mod asymmetric_shaft;
pub mod bearing;
pub mod disk;
pub mod ross;
pub mod rotor;
pub mod shaft;

pub use assembly::{Pattern, SparseMatrices, Triplets};
pub use asymmetric_shaft::{AsymmetricRotor, AsymmetricShaftElement};
pub use bearing::{AxialBearing, Bearing, Coefficient};
pub use disk::Disk;
pub use rotor::{Dof, DofSet, Rotor, RotorError, RotorPart};
pub use shaft::{Material, ShaftEffects, ShaftElement};
