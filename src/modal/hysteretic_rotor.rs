//! The rotordynamic analyses of a rotor whose shaft elements carry hysteretic loss factors
//! η_h,e (`loss_factor` per shaft section in study files): `modal`, `campbell` and `stability`
//! with the complex modes of [`super::hysteretic`] in place of the real-matrix modes.
//!
//! Each speed solves the hysteretic fixed point of the `count + 4` lowest modes of the rotor
//! without the loss (every mode from its own start, see `hysteretic.rs`), converts them to
//! [`Mode`]s (frequencies, damping, whirl, orbits as for any mode) and tracks them over speed
//! by the same MAC assignment as the Campbell diagram. Critical speeds are refined on the rotor
//! without the loss: hysteretic damping moves the damped frequencies by O(η_h²) only, far
//! below the located crossings' use. The threshold speed is the lowest speed at which one of
//! the `count` lowest hysteretic modes has Re λ > 0, bisected to 1e-10 relative; on a shaft
//! whose loss exceeds the external damping it is the forward critical speed, where the loss
//! term of the forward mode changes sign (ν = ω − Ω passes zero).

use super::campbell::{diagram_into, follow, rows, CampbellOptions, CampbellResult};
use super::hysteretic::{hysteretic_modes_of, HystereticOptions, HystereticProblem};
use super::modal::{mode, ModalError, ModalOptions, ModalResult, Mode};
use super::stability::first_crossing;
use crate::fe::{Dof, Rotor};
use crate::linalg::C64;
use crate::system::SecondOrderSystem;
use crate::system::Status;

/// Modes of `rotor` at `speed` [rad/s] with element loss factors `loss`, lowest |λ| of the
/// loss-free rotor first; the largest fixed-point change of a mode that did not converge is
/// returned beside them.
pub fn lossy_modes(
    rotor: &Rotor,
    loss: &[f64],
    speed: f64,
    count: usize,
) -> Result<(Vec<Mode>, Option<f64>), ModalError> {
    let problem = HystereticProblem::with_loss_factors(rotor, speed, loss);
    let options = HystereticOptions {
        loss_factor: 1.0,
        modes: count,
        ..Default::default()
    };
    let found = hysteretic_modes_of(&problem, &options)?;
    let unconverged = found
        .iter()
        .filter(|m| !m.converged)
        .map(|m| m.change)
        .reduce(f64::max);
    let mut at = rotor.clone();
    at.set_speed(speed);
    let modes = found
        .into_iter()
        .map(|m| {
            let lambda = C64::new(m.eigenvalue[0], m.eigenvalue[1]);
            mode(&at, lambda, all_dofs(rotor, m.shape))
        })
        .collect();
    Ok((modes, unconverged))
}

/// A shape on the lateral DOFs (the hysteretic problem of a rotor with axial and torsional
/// DOFs keeps only those, `[x, y, θx, θy]` per node) on all the rotor's DOFs.
fn all_dofs(rotor: &Rotor, shape: Vec<C64>) -> Vec<C64> {
    if shape.len() == rotor.ndof() {
        return shape;
    }
    const LATERAL: [Dof; 4] = [Dof::X, Dof::Y, Dof::ThetaX, Dof::ThetaY];
    let mut full = vec![C64::new(0.0, 0.0); rotor.ndof()];
    for (j, z) in shape.into_iter().enumerate() {
        full[rotor.dof(j / 4, LATERAL[j % 4])] = z;
    }
    full
}

fn not_converged(at: f64, change: Option<f64>) -> Status {
    Status::CorrectorFailed {
        at,
        residual: change.filter(|c| c.is_finite()),
    }
}

/// `modal` with hysteretic loss: the lowest `options.modes` modes at `speed` [rad/s].
/// A mode whose fixed point does not converge is kept and the status says so.
pub fn lossy_modal(rotor: &Rotor, loss: &[f64], speed: f64, options: &ModalOptions) -> ModalResult {
    let (status, points) = match lossy_modes(rotor, loss, speed, options.modes) {
        Ok((m, None)) => (Status::Success, m),
        Ok((m, change)) => (not_converged(speed, change), m),
        Err(_) => (Status::NonFinite { at: speed }, Vec::new()),
    };
    ModalResult::new(speed, status, points)
}

/// `count` hysteretic modes tracked over `speeds` (`tracks[t][k]` is mode t at `speeds[k]`),
/// solved in parallel and followed from the highest speed down as in [`super::campbell::track`];
/// the status notes the first speed at which a fixed point did not converge.
#[allow(clippy::type_complexity)]
pub fn lossy_track(
    rotor: &Rotor,
    loss: &[f64],
    speeds: &[f64],
    count: usize,
) -> Result<(super::campbell::Tracks, Status), (f64, ModalError)> {
    use rayon::prelude::*;
    let all: Vec<_> = speeds
        .par_iter()
        .map(|&s| lossy_modes(rotor, loss, s, count + 4).map_err(|e| (s, e)))
        .collect();
    let mut status = Status::Success;
    let mut per_speed = Vec::with_capacity(all.len());
    for (r, &s) in all.into_iter().zip(speeds) {
        let (m, change) = r?;
        if change.is_some() && status.is_success() {
            status = not_converged(s, change);
        }
        per_speed.push(m);
    }
    let tracks = follow(per_speed, count);
    Ok((tracks, status))
}

/// `campbell` with hysteretic loss (critical speeds refined on the loss-free rotor).
pub fn lossy_campbell(
    rotor: &Rotor,
    loss: &[f64],
    speeds: &[f64],
    options: &CampbellOptions,
) -> CampbellResult {
    let mut result = CampbellResult::new("campbell", speeds, &options.orders);
    match lossy_track(rotor, loss, speeds, options.modes) {
        Ok((tracks, status)) => {
            result.status = status;
            diagram_into(&mut result, &mut rotor.clone(), &tracks, &options.orders);
        }
        Err((at, _)) => result.status = Status::NonFinite { at },
    }
    result
}

/// Largest Re λ of the `count` lowest hysteretic modes at `speed` (noise below 1e-12 |λ|
/// counts as zero).
fn growth(rotor: &Rotor, loss: &[f64], speed: f64, count: usize) -> Option<f64> {
    let (modes, _) = lossy_modes(rotor, loss, speed, count).ok()?;
    modes
        .iter()
        .map(|m| {
            let g = m.eigenvalue[0];
            if g.abs() <= 1e-12 * m.natural_frequency {
                0.0
            } else {
                g
            }
        })
        .reduce(f64::max)
}

/// `stability` with hysteretic loss: log decrements of `count` tracked modes over `speeds` and
/// the threshold speed (the lowest speed where one of them grows), bisected to 1e-10.
pub fn lossy_stability(
    rotor: &Rotor,
    loss: &[f64],
    speeds: &[f64],
    count: usize,
) -> CampbellResult {
    let mut result = CampbellResult::new("stability", speeds, &[1.0]);
    match lossy_track(rotor, loss, speeds, count) {
        Ok((tracks, status)) => {
            result.status = status;
            result.points = rows(speeds, &tracks);
        }
        Err((at, _)) => {
            result.status = Status::NonFinite { at };
            return result;
        }
    }
    let mut failed = None;
    result.threshold_speed = first_crossing(speeds, 1e-10, |s| {
        let g = growth(rotor, loss, s, count);
        if g.is_none() {
            failed = Some(s);
        }
        g
    });
    if let Some(at) = failed {
        result.status = Status::NonFinite { at };
    }
    result
}
