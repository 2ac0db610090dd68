//! Modal analysis at one spin speed: the complex eigenvalues λ of the state-space form
//!
//! ẋ = A x,  A = [0, I; −M⁻¹K(Ω), −M⁻¹(C(Ω) + Ω G)],  x = (q, q̇),
//!
//! and for each mode (λ with Im λ > 0, ordered by |λ|) the undamped natural frequency
//! ω_n = |λ|, the damped frequency ω_d = Im λ, the damping ratio ζ = −Re λ / |λ|, the
//! logarithmic decrement δ = −2π Re λ / Im λ and the whirl direction from the orbits of the
//! nodes (Friswell et al. 2010, §3.6 and §5.7): with x = Re(X e^{iωt}), y = Re(Y e^{iωt}),
//! x + i y = F e^{iωt} + B e^{−iωt}, |F| = |X + iY| / 2, |B| = |X − iY| / 2; a node whirls
//! forward when |F| > |B|. The orbit's major semi-axis is |F| + |B|, its minor |F| − |B|.
//!
//! On a rotor with axial and torsional DOFs a mode whose kinetic energy φᴴ M φ is more than
//! 99 % in the axial DOFs z (the twists θz) is `axial` (`torsional`), ROSS's whirl "None"; in
//! whirl's linear model these DOFs are uncoupled from the lateral ones, so the fractions are
//! 1 or 0 to rounding. Such a mode is normalised to a largest |z| (|θz|) of 1, real there. The
//! rigid-body motions of a free rotor (λ = 0: the free twist, and the axial translation
//! without axial bearings) are dropped, as ROSS drops |λ| < 0.1 rad/s.

use crate::fe::rotor::{Dof, DofSet, Rotor};
use crate::linalg::C64;
use crate::system::SecondOrderSystem;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use serde::{Deserialize, Serialize};

/// The schema version of modal, Campbell, stability and unbalance results.
pub const SCHEMA_VERSION: u32 = 1;

/// Whirl direction of a mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Whirl {
    /// Every node whirls in the direction of rotation.
    Forward,
    /// Every node whirls against the rotation.
    Backward,
    /// Some nodes forward, some backward.
    Mixed,
    /// No whirl: the energy is (almost) all in the axial DOFs z.
    Axial,
    /// No whirl: the energy is (almost) all in the twists θz.
    Torsional,
}

impl Whirl {
    /// `forward`, `backward`, `mixed`, `axial` or `torsional`.
    pub fn label(&self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::Mixed => "mixed",
            Whirl::Axial => "axial",
            Whirl::Torsional => "torsional",
        }
    }

    /// Whether the mode whirls (lateral), rather than axial or torsional.
    pub fn is_lateral(&self) -> bool {
        !matches!(self, Whirl::Axial | Whirl::Torsional)
    }
}

/// The orbit of one node in a mode: x = Re(X e^{iωt}), y = Re(Y e^{iωt}) [normalised].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeOrbit {
    /// Axial position [m].
    pub position: f64,
    /// Re X, Im X.
    pub x: [f64; 2],
    /// Re Y, Im Y.
    pub y: [f64; 2],
    /// Major semi-axis |F| + |B|.
    pub major: f64,
    /// Signed minor semi-axis |F| − |B| (positive: forward).
    pub minor: f64,
    /// Re Z, Im Z of the axial displacement (rotors with axial DOFs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[f64; 2]>,
    /// Re Θz, Im Θz of the twist (rotors with torsional DOFs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_z: Option<[f64; 2]>,
}

/// One mode at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Eigenvalue λ = [Re, Im] [1/s].
    pub eigenvalue: [f64; 2],
    /// ω_n = |λ| [rad/s].
    pub natural_frequency: f64,
    /// ω_d = Im λ [rad/s].
    pub damped_frequency: f64,
    /// ζ = −Re λ / |λ|.
    pub damping_ratio: f64,
    /// δ = −2π Re λ / Im λ.
    pub log_dec: f64,
    /// Whirl direction.
    pub whirl: Whirl,
    /// Orbits of the nodes, normalised to a largest major semi-axis of 1.
    pub orbits: Vec<NodeOrbit>,
    /// The displacement part of the eigenvector (all DOFs), for tracking across speeds.
    #[serde(skip)]
    pub shape: Vec<C64>,
}

/// Options of a modal analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalOptions {
    /// Number of modes kept (lowest |λ| first).
    pub modes: usize,
}

impl Default for ModalOptions {
    fn default() -> Self {
        ModalOptions { modes: 6 }
    }
}

/// Why a modal analysis failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// M is not positive definite.
    #[error("the mass matrix is not positive definite")]
    SingularMass,
    /// The eigenvalue iteration did not converge.
    #[error("the eigenvalue solver did not converge")]
    NoConvergence,
}

/// The state matrix at the rotor's current speed, for the scaled state x = (q, q̇ / s):
/// A = [0, s I; −M⁻¹K / s, −M⁻¹C], s = √‖M⁻¹K‖_max. Similar to the unscaled matrix (same
/// eigenvalues, same displacement part of the eigenvectors) but balanced, which keeps stiff
/// light DOFs from swamping the low modes in rounding error.
pub fn state_matrix(rotor: &Rotor) -> Result<Mat<f64>, ModalError> {
    state_matrix_of(rotor.mass(), rotor.damping(), rotor.stiffness())
}

/// The balanced state matrix of M q̈ + C q̇ + K q = 0 (see [`state_matrix`]).
pub fn state_matrix_of(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: &Mat<f64>,
) -> Result<Mat<f64>, ModalError> {
    let n = mass.nrows();
    let llt = mass
        .llt(Side::Lower)
        .map_err(|_| ModalError::SingularMass)?;
    let mk = llt.solve(stiffness);
    let mc = llt.solve(damping);
    let mut big = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            big = big.max(mk[(i, j)].abs());
        }
    }
    let s = if big > 0.0 { big.sqrt() } else { 1.0 };
    Ok(Mat::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            if j == i + n {
                s
            } else {
                0.0
            }
        } else if j < n {
            -mk[(i - n, j)] / s
        } else {
            -mc[(i - n, j - n)]
        }
    }))
}

/// Every eigenvalue of the state matrix at the rotor's current speed (for stability). On a
/// rotor with axial and torsional DOFs the rigid-body cluster is left out: a free twist or
/// axial translation is a defective λ = 0 that rounding splits into ±√ε ‖A‖ (about 1e-8 of
/// the largest |λ|, either sign), so eigenvalues below 1e-6 of the largest |λ| are dropped.
pub fn eigenvalues(rotor: &Rotor) -> Result<Vec<C64>, ModalError> {
    let a = state_matrix(rotor)?;
    let mut ev = crate::linalg::eigenvalues(a.as_ref()).ok_or(ModalError::NoConvergence)?;
    if rotor.dof_set() != DofSet::Lateral {
        let scale = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        ev.retain(|z| z.norm() > 1e-6 * scale);
    }
    Ok(ev)
}

/// State dimension up to which the full dense eigendecomposition is used; above it the
/// lowest modes come from shift-invert Arnoldi ([`arnoldi_modes`]).
pub const DENSE_LIMIT: usize = 160;

/// The lowest `options.modes` modes (Im λ > 0, ordered by |λ|) at the rotor's current speed.
///
/// Small models take every eigenpair of the dense state matrix; larger ones the eigenpairs
/// nearest zero by shift-invert Arnoldi, falling back to the dense solver if Arnoldi does not
/// converge.
pub fn modes(rotor: &Rotor, options: &ModalOptions) -> Result<Vec<Mode>, ModalError> {
    if rotor.dof_set() == DofSet::Lateral {
        return lowest_modes(rotor, options);
    }
    // Rigid-body motions (λ = 0: the free twist, the axial translation without axial
    // bearings, lateral ones without bearings) come out as rounding-level eigenvalues: ask for
    // six more (a free body has at most six), drop those below 1e-6 of the rotor's frequency
    // scale √(tr K / tr M).
    let (m, k) = (rotor.mass(), rotor.stiffness());
    let n = rotor.ndof();
    let tr_k: f64 = (0..n).map(|i| k[(i, i)].abs()).sum();
    let tr_m: f64 = (0..n).map(|i| m[(i, i)].abs()).sum();
    let rigid = 1e-6 * (tr_k / tr_m.max(f64::MIN_POSITIVE)).sqrt();
    let more = ModalOptions {
        modes: options.modes + 6,
    };
    let mut out: Vec<Mode> = lowest_modes(rotor, &more)?
        .into_iter()
        .filter(|m| m.natural_frequency > rigid)
        .collect();
    out.truncate(options.modes);
    Ok(out)
}

/// [`modes`] without dropping rigid-body modes.
fn lowest_modes(rotor: &Rotor, options: &ModalOptions) -> Result<Vec<Mode>, ModalError> {
    let n = rotor.ndof();
    if 2 * n > DENSE_LIMIT {
        if let Some(pairs) = arnoldi_modes(rotor, options.modes) {
            return Ok(pairs
                .into_iter()
                .map(|(l, shape)| mode(rotor, l, shape))
                .collect());
        }
    }
    dense_modes(rotor, options)
}

/// [`modes`] from the full dense eigendecomposition of the state matrix.
pub fn dense_modes(rotor: &Rotor, options: &ModalOptions) -> Result<Vec<Mode>, ModalError> {
    let n = rotor.ndof();
    let a = state_matrix(rotor)?;
    let evd = a.eigen().map_err(|_| ModalError::NoConvergence)?;
    let s = evd.S();
    let u = evd.U();
    let scale = (0..2 * n).fold(0.0f64, |m, i| m.max(s[i].norm()));
    let mut idx: Vec<usize> = (0..2 * n)
        .filter(|&i| s[i].im > 1e-9 * scale.max(1.0))
        .collect();
    idx.sort_by(|&i, &j| s[i].norm().total_cmp(&s[j].norm()));
    idx.truncate(options.modes);
    Ok(idx
        .into_iter()
        .map(|i| {
            let shape: Vec<C64> = (0..n).map(|r| u[(r, i)]).collect();
            mode(rotor, s[i], shape)
        })
        .collect())
}

/// The `count` eigenpairs (λ, displacement part of the eigenvector) with Im λ > 0 nearest
/// zero, by Arnoldi on the shift-invert operator (A − σI)⁻¹ with a small negative real shift σ
/// (so a free rotor's singular K does no harm). Applying the operator is one solve with the
/// n × n matrix K + σC + σ²M, factored once:
/// (A − σI) y = x ⇔ (K + σC + σ²M) y₁ = −M x₂ − (C + σM) x₁, y₂ = x₁ + σ y₁.
/// The Krylov space grows (40 + 4·count vectors, doubled up to 2n) until every wanted Ritz
/// pair has a residual below 1e-10 |θ|; `None` if it never does.
pub fn arnoldi_modes(rotor: &Rotor, count: usize) -> Option<Vec<(C64, Vec<C64>)>> {
    let n = rotor.ndof();
    let (m, c, k) = (rotor.mass(), rotor.damping(), rotor.stiffness());
    let tr_k: f64 = (0..n).map(|i| k[(i, i)].abs()).sum();
    let tr_m: f64 = (0..n).map(|i| m[(i, i)].abs()).sum();
    let sigma = -1e-4 * (tr_k / tr_m.max(f64::MIN_POSITIVE)).sqrt().max(1e-3);
    let mut lu = crate::linalg::Lu::new(n);
    {
        let mut a = lu.storage_mut();
        for j in 0..n {
            for i in 0..n {
                a[(i, j)] = k[(i, j)] + sigma * c[(i, j)] + sigma * sigma * m[(i, j)];
            }
        }
    }
    lu.factor_stored();
    if lu.pivot_ratio() < 1e-14 {
        return None;
    }
    let dim = 2 * n;
    // The non-zeros of M and C + σM by column (FE matrices are banded: this keeps the
    // operator's cost linear in the model size).
    let mut cols: Vec<Vec<(usize, f64, f64)>> = vec![Vec::new(); n];
    for (j, col) in cols.iter_mut().enumerate() {
        for i in 0..n {
            let (mij, cij) = (m[(i, j)], c[(i, j)] + sigma * m[(i, j)]);
            if mij != 0.0 || cij != 0.0 {
                col.push((i, mij, cij));
            }
        }
    }
    let apply = |lu: &mut crate::linalg::Lu, x: &[f64], y: &mut [f64]| {
        let (x1, x2) = x.split_at(n);
        let mut r = vec![0.0; n];
        for (j, col) in cols.iter().enumerate() {
            let (a1, a2) = (x1[j], x2[j]);
            if a1 == 0.0 && a2 == 0.0 {
                continue;
            }
            for &(i, mij, cij) in col {
                r[i] -= mij * a2 + cij * a1;
            }
        }
        lu.solve_in_place(&mut r);
        for i in 0..n {
            y[i] = r[i];
            y[n + i] = x1[i] + sigma * r[i];
        }
    };
    let mut size = (40 + 4 * count).min(dim);
    loop {
        if let Some(out) = arnoldi_pass(&mut lu, &apply, dim, n, size, count, sigma) {
            return Some(out);
        }
        if size == dim {
            return None;
        }
        size = (2 * size).min(dim);
    }
}

type Apply<'a> = dyn Fn(&mut crate::linalg::Lu, &[f64], &mut [f64]) + 'a;

fn arnoldi_pass(
    lu: &mut crate::linalg::Lu,
    apply: &Apply<'_>,
    dim: usize,
    n: usize,
    size: usize,
    count: usize,
    sigma: f64,
) -> Option<Vec<(C64, Vec<C64>)>> {
    let mut v: Vec<Vec<f64>> = Vec::with_capacity(size + 1);
    let mut h = nalgebra::DMatrix::<f64>::zeros(size + 1, size);
    let mut q: Vec<f64> = (0..dim)
        .map(|i| 1.0 + 0.5 * ((i as f64) * 0.7).sin())
        .collect();
    let nq = crate::linalg::norm2(&q);
    q.iter_mut().for_each(|x| *x /= nq);
    v.push(q);
    let mut w = vec![0.0; dim];
    let mut steps = size;
    for j in 0..size {
        apply(lu, &v[j], &mut w);
        // Modified Gram–Schmidt, twice (keeps the basis orthogonal to rounding).
        for _ in 0..2 {
            for (i, vi) in v.iter().enumerate() {
                let d = crate::linalg::dot_unrolled(vi, &w);
                h[(i, j)] += d;
                w.iter_mut().zip(vi).for_each(|(a, b)| *a -= d * b);
            }
        }
        let nw = crate::linalg::norm2(&w);
        h[(j + 1, j)] = nw;
        if !nw.is_finite() {
            return None;
        }
        if nw <= 1e-14 * h[(j, j)].abs().max(1.0) {
            steps = j + 1;
            break;
        }
        v.push(w.iter().map(|x| x / nw).collect());
    }
    let beta = if steps < size || steps == dim {
        0.0
    } else {
        h[(steps, steps - 1)]
    };
    // Ritz pairs from the Hessenberg matrix.
    let hf = Mat::from_fn(steps, steps, |i, j| h[(i, j)]);
    let evd = hf.eigen().ok()?;
    let (theta, svec) = (evd.S(), evd.U());
    let mut cands: Vec<(C64, Vec<C64>)> = Vec::new();
    for t in 0..steps {
        let th = theta[t];
        if th.norm() == 0.0 {
            continue;
        }
        let lambda = C64::new(sigma, 0.0) + C64::new(1.0, 0.0) / th;
        if lambda.im <= 1e-9 * lambda.norm() {
            continue;
        }
        let sn = (0..steps)
            .map(|i| svec[(i, t)].norm_sqr())
            .sum::<f64>()
            .sqrt();
        let s: Vec<C64> = (0..steps).map(|i| svec[(i, t)] * (1.0 / sn)).collect();
        let resid = beta * s[steps - 1].norm();
        if resid > 1e-10 * th.norm() {
            continue;
        }
        // The Ritz vector is formed below, for the kept pairs only.
        cands.push((lambda, s));
    }
    // Every converged pair must be accounted for before the wanted ones are trusted: the
    // largest |θ| (smallest |λ − σ|) converge first, so require `count` converged ones and
    // that none of the unconverged is nearer zero than the last wanted one.
    cands.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
    if cands.len() < count {
        return None;
    }
    let last = cands[count - 1].0.norm();
    for t in 0..steps {
        let th = theta[t];
        let lambda = C64::new(sigma, 0.0) + C64::new(1.0, 0.0) / th;
        if lambda.im > 1e-9 * lambda.norm()
            && lambda.norm() < last * (1.0 - 1e-9)
            && !cands
                .iter()
                .any(|c| (c.0 - lambda).norm() <= 1e-8 * lambda.norm())
        {
            return None;
        }
    }
    cands.truncate(count);
    let ritz = |s: &[C64]| {
        let mut y = vec![C64::new(0.0, 0.0); n];
        for (jj, vj) in v.iter().take(steps).enumerate() {
            let sj = s[jj];
            for i in 0..n {
                y[i] += sj * vj[i];
            }
        }
        y
    };
    Some(cands.into_iter().map(|(l, s)| (l, ritz(&s))).collect())
}

pub(crate) fn mode(rotor: &Rotor, lambda: C64, mut shape: Vec<C64>) -> Mode {
    let wn = lambda.norm();
    let nodes = rotor.nodes();
    let at = |node: usize, d: Dof| rotor.dof(node, d);
    let fb = |s: &[C64], node: usize| {
        let x = s[at(node, Dof::X)];
        let y = s[at(node, Dof::Y)];
        let iy = C64::new(-y.im, y.re);
        ((x + iy).norm() / 2.0, (x - iy).norm() / 2.0)
    };
    let kind = non_lateral_kind(rotor, &shape);
    // Normalise: the largest orbit has major semi-axis 1 and its x (or y) amplitude is real;
    // an axial or torsional mode: the largest |z| or |θz| is 1, real.
    let (big, r) = if let Some(d) = kind {
        let (mut r, mut big) = (C64::new(0.0, 0.0), -1.0);
        for k in 0..nodes {
            let v = shape[at(k, d)];
            if v.norm() > big {
                big = v.norm();
                r = v;
            }
        }
        (big, r)
    } else {
        let (mut best, mut big) = (0, -1.0);
        for k in 0..nodes {
            let (f, b) = fb(&shape, k);
            if f + b > big {
                big = f + b;
                best = k;
            }
        }
        let (x, y) = (shape[at(best, Dof::X)], shape[at(best, Dof::Y)]);
        (big, if x.norm() >= y.norm() { x } else { y })
    };
    if big > 0.0 && r.norm() > 0.0 {
        let phase = C64::new(r.re / r.norm(), -r.im / r.norm());
        for v in shape.iter_mut() {
            *v = *v * phase * (1.0 / big);
        }
    }
    let full = rotor.dof_set() == DofSet::LateralAxialTorsional;
    let mut orbits = Vec::with_capacity(nodes);
    let (mut fwd, mut bwd) = (false, false);
    for k in 0..nodes {
        let (f, b) = fb(&shape, k);
        let (x, y) = (shape[at(k, Dof::X)], shape[at(k, Dof::Y)]);
        if f + b > 1e-3 {
            // Circular-ish orbits decide; a flat (line) orbit within 1e-6 counts as neither.
            if f > b * (1.0 + 1e-6) {
                fwd = true;
            } else if b > f * (1.0 + 1e-6) {
                bwd = true;
            }
        }
        let part = |d: Dof| {
            full.then(|| {
                let v = shape[at(k, d)];
                [v.re, v.im]
            })
        };
        orbits.push(NodeOrbit {
            position: rotor.positions()[k],
            x: [x.re, x.im],
            y: [y.re, y.im],
            major: f + b,
            minor: f - b,
            z: part(Dof::Z),
            theta_z: part(Dof::ThetaZ),
        });
    }
    let whirl = match (kind, fwd, bwd) {
        (Some(Dof::Z), _, _) => Whirl::Axial,
        (Some(_), _, _) => Whirl::Torsional,
        (None, true, false) => Whirl::Forward,
        (None, false, true) => Whirl::Backward,
        _ => Whirl::Mixed,
    };
    Mode {
        eigenvalue: [lambda.re, lambda.im],
        natural_frequency: wn,
        damped_frequency: lambda.im,
        damping_ratio: -lambda.re / wn,
        log_dec: -2.0 * std::f64::consts::PI * lambda.re / lambda.im,
        whirl,
        orbits,
        shape,
    }
}

/// `Some(Dof::Z)` or `Some(Dof::ThetaZ)` when more than 99 % of the shape's kinetic energy
/// φᴴ M φ is in the axial displacements or the twists (M does not couple them to the lateral
/// DOFs, so the energy splits by DOF set); `None` on a lateral rotor or for a lateral mode.
fn non_lateral_kind(rotor: &Rotor, shape: &[C64]) -> Option<Dof> {
    if rotor.dof_set() == DofSet::Lateral {
        return None;
    }
    let m = rotor.mass();
    let n = shape.len();
    let mut energy = [0.0f64; 3];
    for j in 0..n {
        let set = |i: usize| match rotor.dof_of(i).1 {
            Dof::Z => 1,
            Dof::ThetaZ => 2,
            _ => 0,
        };
        let sj = set(j);
        for i in 0..n {
            let mij = m[(i, j)];
            if mij != 0.0 && set(i) == sj {
                energy[sj] += mij * (shape[i].conj() * shape[j]).re;
            }
        }
    }
    let total: f64 = energy.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    if energy[1] > 0.99 * total {
        Some(Dof::Z)
    } else if energy[2] > 0.99 * total {
        Some(Dof::ThetaZ)
    } else {
        None
    }
}

/// Modal assurance criterion |aᴴb|² / (|a|² |b|²) of two complex shapes.
pub fn mac(a: &[C64], b: &[C64]) -> f64 {
    let mut ab = C64::new(0.0, 0.0);
    let (mut aa, mut bb) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += C64::new(x.re, -x.im) * *y;
        aa += x.norm_sqr();
        bb += y.norm_sqr();
    }
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab.norm_sqr() / (aa * bb)
    }
}

/// The result of `kind = "modal"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModalResult {
    /// Format version.
    pub schema_version: u32,
    /// `modal`.
    pub kind: String,
    /// How the run ended.
    pub status: crate::system::Status,
    /// The spin speed [rad/s].
    pub speed: f64,
    /// The modes, lowest |λ| first.
    pub points: Vec<Mode>,
}

/// Runs a modal analysis at `speed` [rad/s] (the rotor's speed is restored afterwards).
pub fn modal(rotor: &mut Rotor, speed: f64, options: &ModalOptions) -> ModalResult {
    let old = rotor.speed();
    rotor.set_speed(speed);
    let result = modes(rotor, options);
    rotor.set_speed(old);
    let (status, points) = match result {
        Ok(m) => (crate::system::Status::Success, m),
        Err(_) => (crate::system::Status::NonFinite { at: speed }, Vec::new()),
    };
    ModalResult {
        schema_version: SCHEMA_VERSION,
        kind: "modal".into(),
        status,
        speed,
        points,
    }
}
