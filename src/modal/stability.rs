//! Stability over speed: the logarithmic decrement of the tracked modes and the threshold
//! speed of instability, the lowest speed at which an eigenvalue of the state matrix crosses
//! into Re λ > 0 (located by bisection on max Re λ; internal damping, cross-coupled bearings).
//! Models up to [`super::modal::DENSE_LIMIT`] states search every eigenvalue; larger ones the
//! `modes + 4` nearest zero (the tracked modes and the tracking's spare candidates, real
//! eigenvalues included) by shift-invert Arnoldi ([`rotor_stability_spectrum`]).

use super::campbell::{rows, track, CampbellResult};
use super::modal::{rotor_stability_spectrum, Spectrum};
use crate::fe::Rotor;
use crate::system::Status;

/// A stability result (a [`CampbellResult`] with `kind = "stability"` and the threshold).
pub type StabilityResult = CampbellResult;

/// max Re λ of a spectrum, 0 within its rounding: 1e-12 of the largest |λ| for the whole
/// spectrum (the QR's ε‖A‖ on rigid-body and undamped modes), 1e-10 of it for the lowest ones
/// (Arnoldi's Ritz residual bound, relative to a much smaller |λ|).
pub(crate) fn growth_of(spectrum: &Spectrum) -> f64 {
    let ev = spectrum.values();
    let scale = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
    let g = ev.iter().fold(f64::NEG_INFINITY, |m, z| m.max(z.re));
    let tol = match spectrum {
        Spectrum::All(_) => 1e-12,
        Spectrum::Lowest(_) => 1e-10,
    };
    if g.abs() <= tol * scale {
        0.0
    } else {
        g
    }
}

/// Largest real part of the eigenvalues searched at `speed` (see the module doc). The
/// rigid-body cluster (a free twist or axial translation, the lateral translations and tilts
/// of a rotor without bearings: a defective λ = 0 that rounding splits into tiny λ of either
/// sign, which would read as growth at every speed) is left out: eigenvalues below 1e-6 of the
/// largest |λ| of the whole spectrum, or of √(tr K / tr M) for the lowest ones (the filter of
/// [`super::modal::eigenvalues`] and [`super::modal::modes`]); with such a cluster present,
/// the real parts of the eigenvalues near it are read with their rounding error.
fn growth(rotor: &mut Rotor, speed: f64, count: usize) -> Option<f64> {
    rotor.set_speed(speed);
    let mut sp = rotor_stability_spectrum(rotor, count).ok()?;
    let (ev, scale) = match &mut sp {
        Spectrum::All(ev) => {
            let big = ev.iter().fold(0.0f64, |a, z| a.max(z.norm()));
            (ev, big)
        }
        Spectrum::Lowest(ev) => {
            let (tr_m, tr_k) = rotor.sparse_matrices_at(speed).abs_traces();
            (ev, (tr_k / tr_m.max(f64::MIN_POSITIVE)).sqrt())
        }
    };
    let all = ev.len();
    ev.retain(|z| z.norm() > 1e-6 * scale);
    if ev.len() < all {
        // The rotor has rigid-body motions. Eigenvalues near their defective λ = 0 are
        // ill-conditioned: a perturbation of size ε s² splits the cluster to about √ε s and
        // moves a simple eigenvalue at distance |λ| by about ε s²/|λ| (the precession
        // λ = ±iΩ I_p/I_d of a free spinning rotor's rigid tilt, which leaves the cluster as
        // the speed rises, carries real parts of that size). Within ten times that a real
        // part is rounding, not growth; the flexible modes (|λ| ≫ √ε s) keep the usual test.
        let noise = |z: &crate::linalg::C64| 10.0 * f64::EPSILON * scale * scale / z.norm();
        ev.retain(|z| z.re.abs() > noise(z));
    }
    Some(growth_of(&sp))
}

/// Log decrements of `modes` tracked modes over `speeds` and the threshold speed.
pub fn stability(rotor: &mut Rotor, speeds: &[f64], modes: usize) -> StabilityResult {
    let old = rotor.speed();
    let mut result = CampbellResult::new("stability", speeds, &[1.0]);
    match track(rotor, speeds, modes) {
        Ok(tracks) => result.points = rows(speeds, &tracks),
        Err((at, _)) => {
            result.status = Status::NonFinite { at };
            return result;
        }
    }
    result.threshold_speed = threshold(rotor, speeds, modes);
    rotor.set_speed(old);
    result
}

/// The lowest speed in `speeds` where max Re λ turns positive, refined by bisection; on large
/// models λ ranges over the `modes + 4` eigenvalues nearest zero (see the module doc).
pub fn threshold(rotor: &mut Rotor, speeds: &[f64], modes: usize) -> Option<f64> {
    let old = rotor.speed();
    let found = first_crossing(speeds, 1e-12, |s| growth(rotor, s, modes + 4));
    rotor.set_speed(old);
    found
}

/// The lowest of `speeds` where `growth` turns positive, bisected between it and the speed
/// before down to `rel_tol` of the speed (at most 60 halvings); `None` when it never does or
/// `growth` fails. The threshold search of every stability analysis (viscous and hysteretic).
pub(crate) fn first_crossing(
    speeds: &[f64],
    rel_tol: f64,
    mut growth: impl FnMut(f64) -> Option<f64>,
) -> Option<f64> {
    let mut prev: Option<f64> = None;
    for &s in speeds {
        if growth(s)? > 0.0 {
            let Some(mut lo) = prev else { return Some(s) };
            let mut hi = s;
            for _ in 0..60 {
                if hi - lo <= rel_tol * hi.abs() {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if growth(mid)? > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        prev = Some(s);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::{Bearing, Disk, Material, ShaftElement};
    use crate::modal::modal::{dense_spectrum, stability_spectrum};
    use crate::system::SecondOrderSystem;

    /// A 48-element internally damped shaft (392 states, above the dense limit) with one disk
    /// and damped bearings.
    fn damped_rotor() -> Rotor {
        let steel = Material {
            density: 7810.0,
            youngs_modulus: 211e9,
            shear_modulus: 81.2e9,
        };
        let mut el = ShaftElement::new(1.5 / 48.0, 0.05, 0.0, steel);
        el.internal_damping = 2e-4;
        let disks = vec![Disk::from_geometry(24, &steel, 0.07, 0.28, 0.05)];
        let b = |node| Bearing::constant(node, [2e7, 0.0, 0.0, 2e7], [400.0, 0.0, 0.0, 400.0]);
        Rotor::new(vec![el; 48], disks, vec![b(0), b(48)]).unwrap()
    }

    /// Independent reference: the full dense QR spectrum of the 392-state matrix. The
    /// threshold found on the lowest eigenvalues by Arnoldi must be where the dense max Re λ
    /// changes sign; checked 1e-4 away from it, where |Re λ| of the crossing mode (slope
    /// ≈ 0.014 /s per rad/s here) is ~2e-4 /s, far above the dense QR's error on it
    /// (ε‖A‖ ≈ 1e-6 /s: the whole FE spectrum reaches |λ| ~ 1e10 /s) and the Arnoldi one.
    /// (At this size the dense path's own zero tolerance, 1e-12 of the largest |λ|, would
    /// swallow growth rates up to ~0.02 /s: the lowest modes are the better test.)
    #[test]
    fn threshold_on_the_lowest_modes_is_the_dense_threshold() {
        let mut r = damped_rotor();
        assert!(2 * r.ndof() > crate::modal::modal::DENSE_LIMIT);
        let speeds: Vec<f64> = (0..=40).map(|i| 50.0 * i as f64).collect();
        let th = threshold(&mut r, &speeds, 4).expect("unstable within 2000 rad/s");
        let dense_max_re = |r: &mut Rotor, s: f64| {
            r.set_speed(s);
            let sp = dense_spectrum(r.mass(), r.damping(), r.stiffness()).unwrap();
            sp.values()
                .iter()
                .fold(f64::NEG_INFINITY, |m, z| m.max(z.re))
        };
        let below = dense_max_re(&mut r, th * (1.0 - 1e-4));
        let above = dense_max_re(&mut r, th * (1.0 + 1e-4));
        println!("threshold {th} rad/s; dense max Re λ {below:e} below, {above:e} above");
        assert!(below < 0.0 && above > 0.0, "{below:e} {above:e}");
        // Away from the threshold both give the same max Re λ (the least stable eigenvalue is
        // among the lowest), to 1e-5 /s: ten times the dense QR's absolute error above
        // (observed difference 1.5e-6 /s on Re λ ≈ −1 /s).
        for s in [0.5 * th, 1.5 * th] {
            r.set_speed(s);
            let fast =
                growth_of(&stability_spectrum(r.mass(), r.damping(), r.stiffness(), 8).unwrap());
            let full = dense_max_re(&mut r, s);
            println!("{s}: max Re λ {fast:e} (Arnoldi), {full:e} (dense)");
            assert!((fast - full).abs() < 1e-5, "{s}: {fast:e} vs {full:e}");
        }
    }
}
