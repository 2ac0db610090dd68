//! Study files: schema (serde), resolve/validate, run, output writers.

pub mod composed;
pub mod dynamics;
pub mod elements;
pub mod error;
pub mod fixed;
mod kinds;
pub mod loads;
pub mod manifold;
pub mod output;
pub mod reduce;
mod replot;
pub mod resolve;
pub mod resolve_time;
pub mod ross;
pub mod rotor;
pub mod rotor_analyses;
pub mod run;
mod run_rotor;
mod run_time;
pub mod schema;
pub mod time_kinds;

pub use error::StudyError;
pub use output::{OutputDir, OutputError};
pub use replot::replot;
pub use resolve::{load, resolve, resolve_in, Study};
pub use run::{cost_notes, run, Summary};

/// One line per model kind, analysis kind and nonlinear element kind, for `whirl list`.
pub fn catalogue() -> Vec<(&'static str, &'static str, &'static str)> {
    vec![
        (
            "model",
            "mechanical",
            "M q'' + C q' + K q + f_nl(q, q') = amplitude·cos(ω t), dense symmetric matrices",
        ),
        (
            "model",
            "duffing",
            "m x'' + c x' + k x + cubic·x³ = force·cos(ω t)",
        ),
        (
            "model",
            "thin_walled_beam",
            "open-section beam, large displacements, warping, flexure–flexure–torsion; Galerkin modes",
        ),
        (
            "model",
            "spatial_pendulum",
            "rigid pendulum on a horizontal axis carried by a vertical axis, free or driven spin",
        ),
        (
            "model",
                        "rotor",
            "finite-element rotor: Timoshenko shaft sections, disks, bearings (speed tables); \
             with `nonlinear` and `loads` it runs every dynamics analysis too",
        ),
        (
            "model",
            "ross",
            "a rotor saved by ROSS (`file`, TOML): shaft elements, disks, bearings and seals",
        ),
        (
            "analysis",
            "frf",
            "harmonic-balance response continued in ω, Hill stability, located events",
        ),
        (
            "analysis",
            "continuation",
            "harmonic-balance response continued in any named parameter at fixed ω",
        ),
        (
            "analysis",
            "fold_curve",
            "a fold followed in (ω, second parameter), cusps located",
        ),
        (
            "analysis",
            "nnm_backbone",
            "NNM backbone: free orbits of an undamped model continued from a linear mode",
        ),
        (
            "analysis",
            "invariant_manifold",
            "a mode's invariant manifold to an order: one-DOF reduced model, backbone, damping, forced response",
        ),
        (
            "analysis",
            "bifurcation_diagram",
            "brute-force section points over a parameter grid, swept up and down in parallel",
        ),
        ("analysis", "time_series", "state components against time (Dormand–Prince 5(4) or Newmark / HHT-α)"),
        ("analysis", "phase_portrait", "velocity against displacement, section points marked"),
        ("analysis", "orbit", "one component against another on equal scales (x–y whirl)"),
        ("analysis", "poincare_map", "stroboscopic or hyperplane section points"),
        ("analysis", "spectrum", "windowed FFT amplitude spectrum of one component, log scale"),
        (
            "analysis",
            "waterfall",
            "run-up spectra over speed with n×Ω order lines; order-tracking CSV (0.5X, 1X, 2X)",
        ),
        ("analysis", "lyapunov", "largest Lyapunov exponent from the variational equation"),
        (
            "analysis",
            "shooting",
            "periodic orbits by shooting, continued by PALC, Floquet stability and events",
        ),
        (
            "analysis",
            "period_doubling_cascade",
            "successive period doublings located by shooting, Feigenbaum ratios",
        ),
        (
            "analysis",
                        "modal",
            "rotor: complex modes at a speed (ω_n, ω_d, ζ, log dec, whirl, orbits)",
        ),
        (
            "analysis",
            "campbell",
            "rotor: modes tracked over speed by MAC, n×Ω lines, critical speeds",
        ),
        (
            "analysis",
            "critical_speeds",
            "rotor: speeds where a tracked mode's frequency equals n × speed",
        ),
        (
            "analysis",
            "stability",
            "rotor: log decrement over speed and the threshold speed of instability",
        ),
        (
            "analysis",
            "unbalance_response",
            "rotor: steady unbalance response over speed, one sparse solve per speed",
        ),
        (
            "analysis",
            "stability_map",
            "rotor: unstable regions of an asymmetric shaft in (speed, axial force), rotating frame",
        ),
        (
            "analysis",
            "bearing_equilibrium",
            "rotor on film bearings: static equilibrium over speed, eccentricity, attitude, \
             Sommerfeld number, the 8 linearised coefficients",
        ),
        (
            "analysis",
            "limit_cycles",
            "rotor on film bearings: oil-whirl limit cycles from the Hopf point by autonomous \
             harmonic balance, super/subcritical, Hill stability",
        ),
    ]
    .into_iter()
    .chain(elements::catalogue().map(|(k, s)| ("element", k, s)))
    .chain(loads::catalogue().map(|(k, s)| ("load", k, s)))
    .collect()
}
