//! Linear rotordynamics of finite-element rotors: modal analysis, Campbell diagrams, critical
//! speeds, stability (log decrement, threshold speed) and unbalance response; the exact
//! rotating Timoshenko shaft the finite elements are checked against.

pub mod axisymmetry;
pub mod campbell;
pub mod critical_speeds;
pub mod equilibrium;
pub mod exact_timoshenko;
pub mod hysteretic;
pub mod hysteretic_rotor;
// `modal::modal` is the analysis of the same name as the family; the layout is one file per concept.
#[allow(clippy::module_inception)]
pub mod modal;
pub mod oil_whirl;
pub mod stability;
pub mod stability_map;
pub mod unbalance;

pub use campbell::{campbell, CampbellOptions, CampbellPoint, CampbellResult, CriticalSpeed};
pub use critical_speeds::{critical_speed_analysis, CriticalSpeedsResult};
pub use equilibrium::{equilibria, EquilibriumPoint, EquilibriumResult, FilmPoint};
pub use modal::{modal, ModalOptions, ModalResult, Mode, Whirl};
pub use stability::{stability, StabilityResult};
pub use stability_map::{stability_map, StabilityMapPoint, StabilityMapResult};
pub use unbalance::{
    unbalance_response, unbalance_response_streamed, NodeResponse, Unbalance, UnbalancePoint,
    UnbalanceResult,
};
