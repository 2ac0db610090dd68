//! Nonlinear elements acting on any number of DOFs, each with its analytic Jacobian. (The
//! scalar springs and dampers of the matrix models live in `models::nonlinear`.)
//!
//! * [`Polynomial`] — a polynomial force over several DOFs.
//! * [`Rub`] — rotor–stator rub: radial contact with Coulomb friction at a node.
//! * [`BallBearing`] — a ball bearing with clearance, Hertz contacts and varying compliance.
//! * [`FilmBearing`] — a short fluid-film journal bearing or squeeze-film damper
//!   ([`short_film`]: the Reynolds film and its closed-form integrals).

pub mod ball_bearing;
pub mod film_bearing;
pub mod polynomial;
pub mod rub;
pub mod short_film;

pub use ball_bearing::BallBearing;
pub use film_bearing::FilmBearing;
pub use polynomial::Polynomial;
pub use rub::Rub;
pub use short_film::{Cavitation, ShortFilm};

/// Central differences of an element's own force, for the Jacobian tests: ∂f/∂q and ∂f/∂q̇
/// (row-major m × m) at (`q`, `v`) in `ctx`, with steps `hq` in q and `hv` in q̇.
#[cfg(test)]
pub(crate) fn finite_difference_jacobians(
    e: &dyn crate::system::LocalNonlinearity,
    ctx: &crate::system::Context,
    q: &[f64],
    v: &[f64],
    (hq, hv): (f64, f64),
) -> (Vec<f64>, Vec<f64>) {
    let m = q.len();
    let force = |q: &[f64], v: &[f64]| {
        let mut f = vec![0.0; m];
        e.add_force(ctx, q, v, &mut f);
        f
    };
    let (mut kq, mut cq) = (vec![0.0; m * m], vec![0.0; m * m]);
    for b in 0..m {
        for (on_v, h, out) in [(false, hq, &mut kq), (true, hv, &mut cq)] {
            let (mut qp, mut qm, mut vp, mut vm) = (q.to_vec(), q.to_vec(), v.to_vec(), v.to_vec());
            if on_v {
                vp[b] += h;
                vm[b] -= h;
            } else {
                qp[b] += h;
                qm[b] -= h;
            }
            let (fp, fm) = (force(&qp, &vp), force(&qm, &vm));
            for a in 0..m {
                out[a * m + b] = (fp[a] - fm[a]) / (2.0 * h);
            }
        }
    }
    (kq, cq)
}
