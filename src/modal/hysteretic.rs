//! Complex modes and the threshold speed of a rotor whose shaft has hysteretic (structural)
//! internal damping with loss factor η_h.
//!
//! # Model
//!
//! Hysteretic damping acts in the rotating frame with a force in phase with the strain rate but
//! of a size set by the strain, E* = E(1 + i η_h sgn ν), ν = ω − Ω the whirl frequency seen by
//! the rotating shaft (ω > 0 forward, ω < 0 backward whirl; Zorzi & Nelson 1977, Genta 2005 §4,
//! Melanson & Zu 1998). For harmonic motion at ν it is the viscous internal damping of the shaft
//! elements (C_i = η K_s, circulatory Ω η K_c, see `fe::shaft`) with the equivalent coefficient
//!
//! ```text
//!   η_eq = η_h / |ν|,
//! ```
//!
//! evaluated on the harmonic motion q̇ = iω q rather than on the decaying one q̇ = s q: the
//! shaft's internal force η_eq (K_s q̇ + Ω K_c q) becomes the complex stiffness
//!
//! ```text
//!   H(ω) = η_eq (i ω K_s + Ω K_c),
//! ```
//!
//! which on the forward-circular coordinates of an axisymmetric shaft (where K_c = −i K_s) is
//! exactly i η_h sgn(ω − Ω) K_s — the exact shaft's modulus (src/modal/exact_timoshenko.rs).
//! (Re-solving with a real viscous η_eq instead would add the spurious stiffness η_h σ/|ν| K_s,
//! σ = Re λ, which grows without bound as ν → 0.)
//!
//! # Iteration
//!
//! Per mode, a fixed point on the mode's whirl frequency: start from the mode of the rotor
//! without hysteretic damping (λ₀, shape φ₀, whirl direction d = ±1 from the orbit energy
//! Σ|F|² vs Σ|B|²); set ν = d·ω − Ω with ω = Im λ, η_eq = η_h / max(|ν|, ν_min) (the cap is
//! reported), solve the complex quadratic eigenproblem (M s² + C s + K + H(ω)) φ = 0 for the
//! eigenpair nearest the previous one by Newton's method on the bordered system (one (n+1)²
//! complex LU per step, quadratic convergence; if Newton strays — MAC with the previous shape
//! below 0.9 — the full dense eigen-solve and the pair with the largest MAC), and repeat until
//! |Δλ|/|λ| < `tolerance`. On an axisymmetric rotor H restricted to the mode's
//! circular subspace depends on sgn ν only, so the iteration stops after two or three solves;
//! with anisotropic bearings ω matters and the iteration converges linearly.
//!
//! [`SignFrom::Undamped`] takes ν from the mode's *undamped* whirl frequency instead (all
//! damping and circulatory terms off, the gyroscopic and bearing stiffness kept), the
//! convention of the exact shaft: the sign of the hysteretic term then switches exactly at the
//! undamped forward critical speed, and no iteration is needed.
//!
//! # Threshold
//!
//! Hysteretic damping opposes forward whirl below the forward critical speed Ω_cr (ω = Ω) and
//! feeds it above, by an amount independent of the spin speed. The first forward mode's Re λ
//! therefore jumps at Ω_cr: with external damping too small to absorb the feed the threshold is
//! Ω_cr itself; with enough external damping the rotor is stable at every speed (apart from the
//! weak speed dependence of the gyroscopic shaft). For the Jeffcott rotor (m, k, c_e, η_h:
//! m s² + c_e s + k(1 + i η_h sgn ν) = 0) Re λ = −(c_e + k η_h sgn ν / ω)/(2m) on the forward
//! mode, so Ω_th = ω_n = √(k/m) when η_h > c_e/(m ω_n) = 2ζ_e, otherwise there is none.

use super::modal::{dense_eigenpairs, mac, pencil_null_vector, upper_nearest, ModalError};
use crate::fe::rotor::{Dof, Rotor};

/// Lateral DOFs per node `[x, y, θx, θy]`: the numbering of [`HystereticProblem::dofs`].
const DOFS_PER_NODE: usize = 4;
use crate::linalg::C64;
use crate::system::SecondOrderSystem;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use serde::{Deserialize, Serialize};

/// Which whirl frequency sets the sign and size of the hysteretic term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SignFrom {
    /// The mode's own (damped) frequency Im λ, by fixed-point iteration.
    #[default]
    Damped,
    /// The mode's undamped whirl frequency (the exact shaft's convention).
    Undamped,
}

/// Options of the hysteretic modal analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct HystereticOptions {
    /// Shaft loss factor η_h [-] (on every shaft element).
    pub loss_factor: f64,
    /// Number of modes (lowest |λ| of the rotor without hysteretic damping).
    pub modes: usize,
    /// Convergence of the fixed point: |Δλ|/|λ| below this (or stalled below 1e-8, the
    /// eigensolver's rounding level on fine meshes).
    pub tolerance: f64,
    /// Iteration limit per mode.
    pub max_iterations: usize,
    /// Smallest |ν| used, relative to the mode's |ω|: η_eq ≤ η_h / (ν_min |ω|).
    pub min_relative_nu: f64,
    /// Which frequency sets ν.
    pub sign_from: SignFrom,
}

impl Default for HystereticOptions {
    fn default() -> Self {
        HystereticOptions {
            loss_factor: 0.0,
            modes: 6,
            tolerance: 1e-10,
            max_iterations: 50,
            min_relative_nu: 1e-6,
            sign_from: SignFrom::Damped,
        }
    }
}

/// One complex mode with hysteretic damping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HystereticMode {
    /// Eigenvalue λ = [Re, Im] [1/s], Im λ > 0.
    pub eigenvalue: [f64; 2],
    /// ω_d = Im λ [rad/s].
    pub damped_frequency: f64,
    /// ζ = −Re λ / |λ|.
    pub damping_ratio: f64,
    /// δ = −2π Re λ / Im λ.
    pub log_dec: f64,
    /// Re λ < 0.
    pub stable: bool,
    /// +1 forward, −1 backward whirl.
    pub direction: f64,
    /// ν = d·ω − Ω at the solution [rad/s] (d the direction, ω the frequency of `sign_from`).
    pub rotating_frequency: f64,
    /// The equivalent viscous coefficient η_h / |ν| used [s].
    pub equivalent_viscous: f64,
    /// |ν| fell below the cap and η_eq was limited.
    pub capped: bool,
    /// Eigen-solves done.
    pub iterations: usize,
    /// |Δλ|/|λ| reached the tolerance (or stalled below 1e-8).
    pub converged: bool,
    /// The last |Δλ|/|λ|.
    pub change: f64,
    /// Displacement part of the eigenvector (the kept DOFs).
    #[serde(skip)]
    pub shape: Vec<C64>,
}

/// The matrices of the rotor at one speed: M q̈ + C q̇ + K q = 0 plus the unit hysteretic parts
/// K_s (shaft bending stiffness, the C_i of η = 1) and K_c (the circulatory matrix of η = 1 per
/// unit speed), on the DOFs `dofs` (lateral indices: 4·node + {x, y, θx, θy}). The analysis is
/// of the lateral (whirling) modes: a rotor with axial and torsional DOFs contributes its
/// lateral rows only, which those DOFs are not coupled to.
#[derive(Clone, Debug)]
pub struct HystereticProblem {
    /// Spin speed Ω [rad/s].
    pub speed: f64,
    /// Mass M.
    pub mass: Mat<f64>,
    /// Damping C(Ω) (with Ω G).
    pub damping: Mat<f64>,
    /// Stiffness K(Ω).
    pub stiffness: Mat<f64>,
    /// Shaft stiffness K_s the loss acts on.
    pub loss_stiffness: Mat<f64>,
    /// Circulatory K_c (per unit η and speed).
    pub loss_circulatory: Mat<f64>,
    /// Lateral DOF index 4·node + {0: x, 1: y, 2: θx, 3: θy} of each row (the global index
    /// on a lateral rotor).
    pub dofs: Vec<usize>,
    /// The undamped problem's C and K (Ω G, and K(Ω) without the circulatory terms).
    pub undamped: (Mat<f64>, Mat<f64>),
}

fn elements_with(
    rotor: &Rotor,
    eta: impl Fn(usize, f64) -> f64,
) -> Vec<(usize, crate::fe::ShaftElement)> {
    rotor
        .elements()
        .iter()
        .enumerate()
        .map(|(i, (n, e))| {
            let mut e = e.clone();
            e.internal_damping = eta(i, e.internal_damping);
            // The loss matrices are the shaft's internal-damping terms alone: no stationary
            // proportional damping in them (it stays in the rotor's own C).
            e.alpha = 0.0;
            e.beta = 0.0;
            (*n, e)
        })
        .collect()
}

impl HystereticProblem {
    /// The rotor's matrices at `speed` [rad/s] with a unit loss on every shaft element (the
    /// loss factor then comes from [`HystereticOptions::loss_factor`]); the rotor's own viscous
    /// internal damping stays.
    pub fn from_rotor(rotor: &Rotor, speed: f64) -> Self {
        Self::with_loss_factors(rotor, speed, &vec![1.0; rotor.elements().len()])
    }

    /// As [`HystereticProblem::from_rotor`] with the loss factor η_h,e of each shaft element
    /// (`loss[e]`, in the order of `rotor.elements()`) built into K_s = Σ η_h,e K_e and K_c:
    /// solve it with `loss_factor = 1`.
    pub fn with_loss_factors(rotor: &Rotor, speed: f64, loss: &[f64]) -> Self {
        assert_eq!(
            loss.len(),
            rotor.elements().len(),
            "one loss factor per element"
        );
        let (damping, stiffness) = rotor.matrices_at(speed);
        let unit = rotor
            .rebuilt(elements_with(rotor, |i, _| loss[i]), vec![], vec![])
            .expect("the rotor's own elements assemble");
        let (ks, k0) = unit.matrices_at(0.0);
        let (_, k1) = unit.matrices_at(1.0);
        let kc = &k1 - &k0;
        let plain = rotor
            .rebuilt(
                elements_with(rotor, |_, _| 0.0),
                rotor.disks().to_vec(),
                rotor.bearings().to_vec(),
            )
            .expect("the rotor assembles");
        let (_, k_und) = plain.matrices_at(speed);
        let c_und = rotor.gyroscopic() * speed;
        let n = rotor.ndof();
        let mut problem = HystereticProblem {
            speed,
            mass: rotor.mass().clone(),
            damping,
            stiffness,
            loss_stiffness: ks,
            loss_circulatory: kc,
            dofs: (0..n).collect(),
            undamped: (c_und, k_und),
        };
        if rotor.dofs_per_node() != DOFS_PER_NODE {
            let lateral: Vec<usize> = (0..n)
                .filter(|&i| !matches!(rotor.dof_of(i).1, Dof::Z | Dof::ThetaZ))
                .collect();
            problem.retain(&lateral);
            problem.dofs = (0..lateral.len()).collect();
        }
        problem
    }

    /// Keeps only the rows and columns at the positions `keep` (supports by deleted DOFs).
    pub fn retain(&mut self, keep: &[usize]) {
        let sub = |a: &Mat<f64>| Mat::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])]);
        self.mass = sub(&self.mass);
        self.damping = sub(&self.damping);
        self.stiffness = sub(&self.stiffness);
        self.loss_stiffness = sub(&self.loss_stiffness);
        self.loss_circulatory = sub(&self.loss_circulatory);
        self.undamped = (sub(&self.undamped.0), sub(&self.undamped.1));
        self.dofs = keep.iter().map(|&i| self.dofs[i]).collect();
    }

    /// The forward (`dir` = 1) or backward (−1) circular part of a shape: per node
    /// (x, y) → (a, −i a), a = (x + i y)/2, and (θx, θy) → (i c, c), c = (θy − i θx)/2 (the
    /// signs flipped for backward); DOFs whose partner is deleted are kept as they are.
    fn circular_part(&self, shape: &[C64], dir: f64) -> Vec<C64> {
        let i = C64::new(0.0, dir);
        let mut out = shape.to_vec();
        let pos = |d: usize| self.dofs.iter().position(|&e| e == d);
        for (r, &d) in self.dofs.iter().enumerate() {
            match d % DOFS_PER_NODE {
                0 => {
                    if let Some(ry) = pos(d + 1) {
                        let a = (shape[r] + i * shape[ry]) * 0.5;
                        out[r] = a;
                        out[ry] = -(i * a);
                    }
                }
                2 => {
                    if let Some(ry) = pos(d + 1) {
                        let c = (shape[ry] - i * shape[r]) * 0.5;
                        out[r] = i * c;
                        out[ry] = c;
                    }
                }
                _ => {}
            }
        }
        out
    }

    /// A degenerate pair (an isotropic rotor without gyroscopic split, e.g. at rest or without
    /// disks) has arbitrary, possibly planar, shapes: replaces them by their forward and
    /// backward circular parts so each mode has a whirl direction. `pairs` sorted by |λ|.
    fn split_degenerate(&self, pairs: &mut [(C64, Vec<C64>)]) {
        let norm = |v: &[C64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>();
        for k in 1..pairs.len() {
            let (a, b) = (pairs[k - 1].0, pairs[k].0);
            if (a - b).norm() <= 1e-8 * a.norm() {
                let base = if norm(&pairs[k - 1].1) > 0.0 {
                    pairs[k - 1].1.clone()
                } else {
                    pairs[k].1.clone()
                };
                let (f, b) = (
                    self.circular_part(&base, 1.0),
                    self.circular_part(&base, -1.0),
                );
                if norm(&f) > 1e-12 * norm(&base) && norm(&b) > 1e-12 * norm(&base) {
                    pairs[k - 1].1 = f;
                    pairs[k].1 = b;
                }
            }
        }
    }

    /// +1 when the shape whirls forward overall (Σ|X + iY|² > Σ|X − iY|² over the nodes whose
    /// x and y are both kept), −1 otherwise.
    fn direction(&self, shape: &[C64]) -> f64 {
        let (mut f, mut b) = (0.0, 0.0);
        for (r, &d) in self.dofs.iter().enumerate() {
            if d % DOFS_PER_NODE == 0 {
                if let Some(ry) = self.dofs.iter().position(|&e| e == d + 1) {
                    let (x, y) = (shape[r], shape[ry]);
                    let iy = C64::new(-y.im, y.re);
                    f += (x + iy).norm_sqr();
                    b += (x - iy).norm_sqr();
                }
            }
        }
        if f >= b {
            1.0
        } else {
            -1.0
        }
    }
}

/// The `count` eigenpairs (λ, displacement part) of M s² + C s + (K_re + i K_im) = 0 with
/// Im λ > 0 nearest `near`: every eigenvalue of the balanced complex state matrix (as
/// `modal::state_matrix_of`) by the iteration-capped complex Schur form
/// ([`crate::linalg::complex_eigenvalues`]; faer's dense eigendecomposition, used before, could
/// hang as its real one did), then each vector by inverse iteration on the n × n pencil.
fn complex_eigenpairs(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    k_re: &Mat<f64>,
    k_im: &Mat<f64>,
    near: C64,
    count: usize,
) -> Result<Vec<(C64, Vec<C64>)>, ModalError> {
    let n = mass.nrows();
    let llt = mass
        .llt(Side::Lower)
        .map_err(|_| ModalError::SingularMass)?;
    let mk = llt.solve(k_re);
    let mki = llt.solve(k_im);
    let mc = llt.solve(damping);
    let mut big = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            big = big.max(C64::new(mk[(i, j)], mki[(i, j)]).norm());
        }
    }
    let s = if big > 0.0 { big.sqrt() } else { 1.0 };
    let a = Mat::<C64>::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            C64::new(if j == i + n { s } else { 0.0 }, 0.0)
        } else if j < n {
            C64::new(-mk[(i - n, j)] / s, -mki[(i - n, j)] / s)
        } else {
            C64::new(-mc[(i - n, j - n)], 0.0)
        }
    });
    let ev = crate::linalg::complex_eigenvalues(a.as_ref()).ok_or(ModalError::NoConvergence)?;
    let wanted = upper_nearest(ev, near, count);
    // Different start vectors (`seed`), so an exactly double eigenvalue gets two vectors.
    wanted
        .into_iter()
        .enumerate()
        .map(|(seed, l)| {
            pencil_null_vector(mass, damping, (k_re, Some(k_im)), l, seed, |_| {})
                .map(|v| (l, v))
                .ok_or(ModalError::NoConvergence)
        })
        .collect()
}

/// The eigenpair of M s² + C s + (K_re + i K_im) nearest the start (λ₀, φ₀) by Newton's method
/// on the bordered system [T(λ), T'(λ)φ; φ₀ᴴ, 0] [Δφ; Δλ] = −[T(λ)φ; φ₀ᴴφ − 1] (Ruhe, *Algorithms
/// for the nonlinear eigenvalue problem*, SIAM J. Numer. Anal. 10, 1973), T(λ) = M λ² + C λ + K:
/// one n + 1 complex LU per step instead of the 2n × 2n eigen-solve, converging quadratically
/// from the mode without (or with the previous) hysteretic term. `None` if ‖T(λ)φ‖ does not
/// fall below 1e-12 ‖T‖‖φ‖ in 20 steps.
fn newton_eigenpair(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    k_re: &Mat<f64>,
    k_im: &Mat<f64>,
    start: (C64, &[C64]),
) -> Option<(C64, Vec<C64>)> {
    let n = mass.nrows();
    let norm = start.1.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    if norm == 0.0 || !norm.is_finite() {
        return None;
    }
    let c: Vec<C64> = start.1.iter().map(|z| *z * (1.0 / norm)).collect();
    let mut phi = c.clone();
    let mut lambda = start.0;
    let scale = |l: C64| {
        let mut big = 0.0f64;
        for j in 0..n {
            for i in 0..n {
                let t = C64::new(k_re[(i, j)], k_im[(i, j)])
                    + l * damping[(i, j)]
                    + l * l * mass[(i, j)];
                big = big.max(t.norm());
            }
        }
        big
    };
    let t_norm = scale(lambda).max(f64::MIN_POSITIVE);
    let mut jac = Mat::<C64>::zeros(n + 1, n + 1);
    let mut rhs = Mat::<C64>::zeros(n + 1, 1);
    for _ in 0..20 {
        for j in 0..n {
            for i in 0..n {
                jac[(i, j)] = C64::new(k_re[(i, j)], k_im[(i, j)])
                    + lambda * damping[(i, j)]
                    + lambda * lambda * mass[(i, j)];
            }
        }
        let mut resid = 0.0f64;
        for i in 0..n {
            let (mut r, mut d) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
            for j in 0..n {
                r += jac[(i, j)] * phi[j];
                d += (lambda * (2.0 * mass[(i, j)]) + damping[(i, j)]) * phi[j];
            }
            rhs[(i, 0)] = -r;
            jac[(i, n)] = d;
            resid = resid.max(r.norm());
        }
        let mut cphi = C64::new(0.0, 0.0);
        for j in 0..n {
            jac[(n, j)] = c[j].conj();
            cphi += c[j].conj() * phi[j];
        }
        jac[(n, n)] = C64::new(0.0, 0.0);
        rhs[(n, 0)] = C64::new(1.0, 0.0) - cphi;
        if resid <= 1e-12 * t_norm && (cphi - 1.0).norm() <= 1e-12 {
            return Some((lambda, phi));
        }
        let step = jac.partial_piv_lu().solve(&rhs);
        for j in 0..n {
            phi[j] += step[(j, 0)];
        }
        lambda += step[(n, 0)];
        if !lambda.re.is_finite() || !lambda.im.is_finite() {
            return None;
        }
    }
    None
}

/// The pair whose shape best matches `shape` (MAC), ties to the nearest λ.
fn best_match(pairs: &[(C64, Vec<C64>)], shape: &[C64], near: C64) -> Option<usize> {
    let mut best: Option<(usize, f64, f64)> = None;
    for (i, (l, s)) in pairs.iter().enumerate() {
        let m = mac(shape, s);
        let d = (*l - near).norm();
        let better = match best {
            None => true,
            Some((_, bm, bd)) => m > bm + 1e-9 || (m > bm - 1e-9 && d < bd),
        };
        if better {
            best = Some((i, m, d));
        }
    }
    best.map(|b| b.0)
}

/// The complex modes of `problem` with shaft loss factor `options.loss_factor`, started from the
/// modes of the problem without it (lowest |λ|, Im λ > 0).
pub fn hysteretic_modes_of(
    problem: &HystereticProblem,
    options: &HystereticOptions,
) -> Result<Vec<HystereticMode>, ModalError> {
    let p = problem;
    // One more than asked for, so a degenerate partner of the last one is split with it.
    let mut start = dense_eigenpairs(&p.mass, &p.damping, &p.stiffness, options.modes + 1)?;
    start.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
    p.split_degenerate(&mut start);
    start.truncate(options.modes);
    let undamped = if options.sign_from == SignFrom::Undamped {
        Some(dense_eigenpairs(
            &p.mass,
            &p.undamped.0,
            &p.undamped.1,
            options.modes + 4,
        )?)
    } else {
        None
    };
    let omega = p.speed;
    let mut out = Vec::with_capacity(start.len());
    for (l0, shape0) in start {
        let dir = p.direction(&shape0);
        // The undamped frequency of this mode (fixed), if asked for.
        let w_und = undamped
            .as_ref()
            .and_then(|u| best_match(u, &shape0, C64::new(0.0, l0.im)).map(|i| u[i].0.im));
        let (mut lambda, mut shape) = (l0, shape0);
        let (mut iterations, mut converged, mut capped) = (0, false, false);
        let (mut nu, mut eta_eq) = (0.0, 0.0);
        let mut last_change = f64::INFINITY;
        if options.loss_factor == 0.0 {
            converged = true;
        }
        while !converged && iterations < options.max_iterations {
            let w = w_und.unwrap_or(lambda.im);
            nu = dir * w - omega;
            let floor = options.min_relative_nu * w.abs();
            capped = nu.abs() < floor;
            eta_eq = options.loss_factor / nu.abs().max(floor).max(f64::MIN_POSITIVE);
            let k_re = &p.stiffness + &p.loss_circulatory * (eta_eq * omega);
            let k_im = &p.loss_stiffness * (eta_eq * w);
            iterations += 1;
            // Newton from the current pair; the full eigen-solve when it strays (another mode).
            let (l1, s1) =
                match newton_eigenpair(&p.mass, &p.damping, &k_re, &k_im, (lambda, &shape)) {
                    Some((l, s)) if mac(&s, &shape) > 0.9 && l.im > 0.0 => (l, s),
                    _ => {
                        let pairs =
                            complex_eigenpairs(&p.mass, &p.damping, &k_re, &k_im, lambda, 6)?;
                        let Some(i) = best_match(&pairs, &shape, lambda) else {
                            return Err(ModalError::NoConvergence);
                        };
                        pairs[i].clone()
                    }
                };
            let change = (l1 - lambda).norm() / l1.norm();
            lambda = l1;
            shape = s1;
            // One solve suffices when ν is fixed (undamped sign); otherwise iterate on Im λ.
            // Converged: below the tolerance, or stalled at the eigensolver's rounding level
            // (the change stops shrinking below 1e-8).
            converged = (w_und.is_some() && iterations >= 1)
                || change < options.tolerance
                || (change < 1e-8 && change >= 0.5 * last_change);
            last_change = change;
        }
        out.push(HystereticMode {
            eigenvalue: [lambda.re, lambda.im],
            damped_frequency: lambda.im,
            damping_ratio: -lambda.re / lambda.norm(),
            log_dec: -2.0 * std::f64::consts::PI * lambda.re / lambda.im,
            stable: lambda.re < 0.0,
            direction: dir,
            rotating_frequency: nu,
            equivalent_viscous: eta_eq,
            capped,
            iterations,
            converged,
            change: if last_change.is_finite() {
                last_change
            } else {
                0.0
            },
            shape,
        });
    }
    // The loss keeps a pair degenerate where it was (at rest): split its shapes again.
    let mut pairs: Vec<(C64, Vec<C64>)> = out
        .iter_mut()
        .map(|m| {
            let l = C64::new(m.eigenvalue[0], m.eigenvalue[1]);
            (l, std::mem::take(&mut m.shape))
        })
        .collect();
    p.split_degenerate(&mut pairs);
    for (m, (_, shape)) in out.iter_mut().zip(pairs) {
        m.shape = shape;
    }
    Ok(out)
}

/// [`hysteretic_modes_of`] for `rotor` at `speed` [rad/s] (η_h on every shaft element, on top of
/// any viscous internal damping the elements have).
pub fn hysteretic_modes(
    rotor: &Rotor,
    speed: f64,
    options: &HystereticOptions,
) -> Result<Vec<HystereticMode>, ModalError> {
    hysteretic_modes_of(&HystereticProblem::from_rotor(rotor, speed), options)
}

/// Re λ of the first (lowest-frequency) forward mode of `problem(speed)`.
pub fn first_forward_growth(
    problem: &HystereticProblem,
    options: &HystereticOptions,
) -> Option<f64> {
    hysteretic_modes_of(problem, options)
        .ok()?
        .into_iter()
        .filter(|m| m.direction > 0.0)
        .min_by(|a, b| a.damped_frequency.total_cmp(&b.damped_frequency))
        .map(|m| m.eigenvalue[0])
}

/// The lowest speed in `speeds` [rad/s] at which the first forward mode's Re λ turns positive,
/// bisected to 1e-10 relative; `problem` builds the matrices at a speed. `None` when stable on
/// the whole grid or a solve fails.
pub fn threshold_of(
    problem: impl Fn(f64) -> HystereticProblem,
    speeds: &[f64],
    options: &HystereticOptions,
) -> Option<f64> {
    super::stability::first_crossing(speeds, 1e-10, |s| {
        first_forward_growth(&problem(s), options)
    })
}

/// [`threshold_of`] for `rotor` with shaft loss factor `options.loss_factor`.
pub fn threshold(rotor: &Rotor, speeds: &[f64], options: &HystereticOptions) -> Option<f64> {
    threshold_of(|s| HystereticProblem::from_rotor(rotor, s), speeds, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fallback eigen-solve against closed forms: two uncoupled DOFs m s² + c s +
    /// k(1 + iη) = 0 (roots s = (−c ± √(c² − 4mk(1 + iη)))/2m), and a coupled 3-DOF chain's
    /// roots against faer's dense complex eigendecomposition of the same state matrix (an
    /// independent solver; fine on so small a matrix). Vectors: ‖T(λ)φ‖ ≤ 1e-12 ‖T‖‖φ‖.
    #[test]
    fn complex_eigenpairs_match_closed_forms_and_faer() {
        let diag = |v: &[f64]| {
            Mat::<f64>::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
        };
        let (m, c, k, eta) = ([2.0, 1.0], [0.3, 0.1], [800.0, 50.0], [0.02, 0.05]);
        let (mm, cc, kk) = (diag(&m), diag(&c), diag(&k));
        let ki = diag(&[k[0] * eta[0], k[1] * eta[1]]);
        let got = complex_eigenpairs(&mm, &cc, &kk, &ki, C64::new(0.0, 0.0), 2).unwrap();
        assert_eq!(got.len(), 2);
        for (i, want_dof) in [(0, 1), (1, 0)] {
            let (l, _) = got[i];
            let d = (C64::new(c[want_dof] * c[want_dof], 0.0)
                - C64::new(
                    4.0 * m[want_dof] * k[want_dof],
                    4.0 * m[want_dof] * k[want_dof] * eta[want_dof],
                ))
            .sqrt();
            let roots = [
                (-c[want_dof] + d) / (2.0 * m[want_dof]),
                (-c[want_dof] - d) / (2.0 * m[want_dof]),
            ];
            let err = roots
                .iter()
                .map(|r| (*r - l).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(err < 1e-12 * l.norm(), "{l} vs {roots:?}");
        }
        let n = 3;
        let mm = diag(&[1.0, 1.5, 0.5]);
        let kk = Mat::<f64>::from_fn(n, n, |i, j| match (i as i64 - j as i64).abs() {
            0 => 2000.0,
            1 => -1000.0,
            _ => 0.0,
        });
        let cc = &kk * 1e-4;
        let ki = &kk * 0.03;
        let got = complex_eigenpairs(&mm, &cc, &kk, &ki, C64::new(0.0, 30.0), 3).unwrap();
        let a = Mat::<C64>::from_fn(2 * n, 2 * n, |i, j| {
            if i < n {
                C64::new(if j == i + n { 1.0 } else { 0.0 }, 0.0)
            } else if j < n {
                C64::new(-kk[(i - n, j)], -ki[(i - n, j)]) / mm[(i - n, i - n)]
            } else {
                C64::new(-cc[(i - n, j - n)] / mm[(i - n, i - n)], 0.0)
            }
        });
        let ev = a.eigen().unwrap();
        let all: Vec<C64> = (0..2 * n).map(|i| ev.S()[i]).collect();
        for (l, phi) in &got {
            let err = all
                .iter()
                .map(|r| (*r - *l).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(err < 1e-10 * l.norm(), "{l} not in {all:?}");
            let (mut res, mut tn, mut pn) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..n {
                let mut row = C64::new(0.0, 0.0);
                for j in 0..n {
                    let t =
                        C64::new(kk[(i, j)], ki[(i, j)]) + *l * cc[(i, j)] + *l * *l * mm[(i, j)];
                    tn = tn.max(t.norm());
                    row += t * phi[j];
                }
                res = res.max(row.norm());
                pn = pn.max(phi[i].norm());
            }
            assert!(res <= 1e-12 * tn * pn, "residual {res:e} of {l}");
        }
    }
}
