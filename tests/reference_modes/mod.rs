//! Matching whirl's modes to a reference table of (ω_n, ω_d, log decrement) — ROSS's
//! `run_modal` or the dense eigenvalues of ROSS's matrices — shared by the ROSS tests.

use whirl::fe::{DofSet, Rotor};
use whirl::modal::{modal, ModalOptions};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Every reference mode `(wn, wd, log_dec)` at `speed` [rad/s] has a lateral whirl mode with
/// the same ω_n and ω_d (relative `tol[0]`) and log decrement (relative `tol[1]`), the whirl
/// mode taken as the nearest in (ω_n, ω_d); returns the largest relative differences seen.
pub fn lateral_modes_match(
    rotor: &mut Rotor,
    speed: f64,
    reference: &[(f64, f64, f64)],
    tol: [f64; 2],
) -> [f64; 3] {
    // 16 lateral modes cover ROSS's first 12; with axial and torsional DOFs ask for more.
    let count = if rotor.dof_set() == DofSet::Lateral {
        16
    } else {
        28
    };
    let ours: Vec<_> = modal(rotor, speed, &ModalOptions { modes: count })
        .points
        .into_iter()
        .filter(|m| m.whirl.is_lateral())
        .collect();
    let mut worst = [0.0f64; 3];
    for &(wn, wd, ld) in reference {
        let distance =
            |m: &whirl::modal::Mode| rel(m.natural_frequency, wn).max(rel(m.damped_frequency, wd));
        let m = ours
            .iter()
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
            .unwrap();
        let e = [
            rel(m.natural_frequency, wn),
            rel(m.damped_frequency, wd),
            rel(m.log_dec, ld),
        ];
        eprintln!(
            "{speed:8.3} wn {wn:12.6} wd {wd:12.6} ld {ld:8.5}: rel {:.1e} {:.1e} {:.1e}",
            e[0], e[1], e[2]
        );
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
        assert!(
            e[0] < tol[0] && e[1] < tol[0],
            "{speed} rad/s: ROSS ({wn}, {wd}), whirl ({}, {})",
            m.natural_frequency,
            m.damped_frequency
        );
        assert!(
            e[2] < tol[1],
            "{speed} rad/s: ROSS log dec {ld}, whirl {}",
            m.log_dec
        );
    }
    worst
}

/// [`lateral_modes_match`] at every speed of `reference` (speed [rad/s], its ten modes); the
/// largest relative errors over all of them.
#[allow(dead_code)] // not every test binary sweeps speeds
#[allow(clippy::type_complexity)]
pub fn lateral_modes_match_at(
    rotor: &mut Rotor,
    reference: &[(f64, [(f64, f64, f64); 10])],
    tol: [f64; 2],
) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    for (speed, modes) in reference {
        let e = lateral_modes_match(rotor, *speed, modes, tol);
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
    }
    worst
}
