//! NNM backbones by shooting (Peeters, Viguié, Sérandour, Kerschen & Golinval 2009, *Mech.
//! Syst. Signal Process.* 23, 195–216): each free periodic orbit of the family is the
//! initial state x₀ = (q₀, q̇₀) that Dormand–Prince carries back to itself over one period
//! T = 2π/ω, with the phase condition q̇₀,ⱼ = 0 (an extremum of the phase DOF at t = 0) and
//! the same Muñoz-Almaraz unfolding as the harmonic-balance families ([`super::backbone`]):
//! the unknowns are (x₀, ε), ω is continued by PALC, and the Jacobian is the monodromy matrix
//! less the identity with the sensitivities ∂φ_T/∂ε and ∂φ_T/∂T = f(φ_T) from one
//! variational integration. No harmonic truncation: the orbits are those of the equations of
//! motion to the integrator's tolerance, whatever their harmonic content.

use super::backbone::{
    follow, start, Backbone, BackboneError, BackbonePoint, BackboneRange, Origin,
};
use crate::continuation::ContinuationOptions;
use crate::linalg::C64;
use crate::system::{Observer, ParamId, Residual, SecondOrderSystem};
use crate::time::StateSpace;
use crate::time::{Shooting, ShootingOptions};
use faer::{Mat, MatMut};

/// [`Backbone::method`] of the shooting families.
pub const SHOOTING: &str = "shooting";

/// Shooting with x = [x₀, ε·scale] at the parameter ω: [φ_T(x₀; ε) − x₀; q̇₀,ⱼ] = 0, T = 2π/ω.
/// Wraps the autonomous [`Shooting`] residual, whose unknowns are [x₀; T] at the parameter ε:
/// the roles of T and ε are swapped.
struct Family<S: SecondOrderSystem> {
    shoot: Shooting<StateSpace<S>>,
    /// State dimension 2n.
    m: usize,
    eps_scale: f64,
    /// [x₀; T] of the wrapped residual.
    u: Vec<f64>,
    /// Its (2n + 1)² Jacobian and a column.
    jac: Mat<f64>,
    col: Vec<f64>,
}

impl<S: SecondOrderSystem> Family<S> {
    /// Loads [x₀; 2π/ω] and returns ε.
    fn load(&mut self, x: &[f64], w: f64) -> f64 {
        self.u[..self.m].copy_from_slice(&x[..self.m]);
        self.u[self.m] = 2.0 * std::f64::consts::PI / w;
        x[self.m] / self.eps_scale
    }
}

impl<S: SecondOrderSystem> Residual for Family<S> {
    fn dim(&self) -> usize {
        self.m + 1
    }

    fn residual_into(&mut self, x: &[f64], w: f64, out: &mut [f64]) {
        let e = self.load(x, w);
        self.shoot.residual_into(&self.u, e, out);
    }

    fn jacobian_into(&mut self, x: &[f64], w: f64, mut jac: MatMut<'_, f64>) {
        let e = self.load(x, w);
        let m = self.m;
        self.shoot.jacobian_into(&self.u, e, self.jac.as_mut());
        self.shoot.dfdp_into(&self.u, e, &mut self.col);
        for i in 0..=m {
            for k in 0..m {
                jac[(i, k)] = self.jac[(i, k)];
            }
            jac[(i, m)] = self.col[i] / self.eps_scale;
        }
    }

    /// ∂/∂ω = ∂/∂T · dT/dω, dT/dω = −2π/ω² (the column of T in the wrapped Jacobian, from
    /// the same cached variational integration).
    fn dfdp_into(&mut self, x: &[f64], w: f64, out: &mut [f64]) {
        let e = self.load(x, w);
        let m = self.m;
        self.shoot.jacobian_into(&self.u, e, self.jac.as_mut());
        let dt = -2.0 * std::f64::consts::PI / (w * w);
        for (i, o) in out.iter_mut().enumerate().take(m + 1) {
            *o = self.jac[(i, m)] * dt;
        }
    }

    /// The monodromy's multipliers less the family's two at +1 (the wrapped residual drops
    /// one), pulled onto the unit circle within rounding as the balance's are.
    fn floquet_multipliers(&mut self, x: &[f64], w: f64) -> Option<Vec<C64>> {
        let e = self.load(x, w);
        let mut mu = self.shoot.floquet_multipliers(&self.u, e)?;
        let one = C64::new(1.0, 0.0);
        let i =
            (0..mu.len()).min_by(|&a, &b| (mu[a] - one).norm().total_cmp(&(mu[b] - one).norm()))?;
        mu.remove(i);
        for z in mu.iter_mut() {
            let r = z.norm();
            if (r - 1.0).abs() < 1e-6 {
                *z /= r;
            }
        }
        Some(mu)
    }
}

/// The backbone of linear mode `mode` of the undamped, unforced `model` by shooting with the
/// integrator of `shooting` (its `phase_component` is set here), otherwise as
/// [`super::backbone`]: the same start, unfolding, range and stopping rules.
#[allow(clippy::too_many_arguments)]
pub fn backbone_by_shooting<S: SecondOrderSystem + Clone>(
    model: &S,
    shooting: &ShootingOptions,
    opts: &ContinuationOptions,
    mode: usize,
    unfolding: impl Fn(usize) -> ParamId,
    range: &BackboneRange,
    observer: &mut dyn Observer,
) -> Result<Backbone, BackboneError> {
    let n = model.ndof();
    let begin = start(model, mode, unfolding, range)?;
    let (w0, j, a, eps_scale) = (begin.w0, begin.j, begin.a, begin.eps_scale);
    let system = StateSpace::new(model.clone(), 0.0).map_err(|_| BackboneError::NoStart(a))?;
    let options = ShootingOptions {
        // The state is (q, q̇) and f = (q̇, q̈): f's component j is q̇ⱼ.
        phase_component: j,
        ..shooting.clone()
    };
    let shoot = Shooting::autonomous(system, begin.unfolding.clone(), options)
        .map_err(|_| BackboneError::NoStart(a))?;
    let m = 2 * n;
    let mut fam = Family {
        shoot,
        m,
        eps_scale,
        u: vec![0.0; m + 1],
        jac: Mat::zeros(m + 1, m + 1),
        col: vec![0.0; m + 1],
    };
    let mut x = vec![0.0; m + 1];
    for (d, p) in begin.phi.iter().enumerate() {
        x[d] = a * p;
    }
    // The first orbit: q₀,ⱼ = a held, ω free.
    let (x1, w1) = crate::continuation::newton::solve_holding(&mut fam, x, w0, (j, a), 1e-12, None)
        .ok_or(BackboneError::NoStart(a))?;
    let state = |u: &[f64], _w: f64| (u[..n].to_vec(), u[n..2 * n].to_vec());
    let (branch, energies) = follow(
        model,
        &mut fam,
        Origin::Orbit(x1, w1),
        &begin,
        range,
        opts,
        observer,
        state,
    );
    let points = branch
        .points
        .iter()
        .zip(&energies)
        .map(|(p, &energy)| BackbonePoint {
            frequency: p.parameter,
            energy,
            amplitude: p.state[j],
            stable: p.stable,
            initial_displacement: p.state[..n].to_vec(),
            initial_velocity: p.state[n..m].to_vec(),
            unfolding: p.state.get(m).map_or(f64::NAN, |e| e / eps_scale),
            coefficients: Vec::new(),
        })
        .collect();
    Ok(Backbone {
        schema_version: super::backbone::SCHEMA_VERSION,
        kind: "nnm_backbone".into(),
        method: SHOOTING.into(),
        harmonics: 0,
        mode,
        from_branch_point: None,
        linear_frequency: w0,
        phase_dof: j,
        events: super::backbone::events(&branch, &energies),
        points,
        status: branch.status,
    })
}
