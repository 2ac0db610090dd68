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
use crate::fe::SparseMatrices;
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

/// Every eigenvalue of the state matrix at the rotor's current speed (for stability). The
/// rigid-body cluster is left out: a free twist, an axial translation, or the lateral
/// translations and tilts of a rotor without (enough) bearings is a defective λ = 0 that
/// rounding splits into ±√ε ‖A‖ (about 1e-8 of the largest |λ|, either sign), so eigenvalues
/// below 1e-6 of the largest |λ| are dropped.
pub fn eigenvalues(rotor: &Rotor) -> Result<Vec<C64>, ModalError> {
    let a = state_matrix(rotor)?;
    let mut ev = crate::linalg::eigenvalues(a.as_ref()).ok_or(ModalError::NoConvergence)?;
    let scale = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
    ev.retain(|z| z.norm() > 1e-6 * scale);
    Ok(ev)
}

/// State dimension up to which the full dense eigendecomposition is used; above it the
/// lowest modes come from shift-invert Arnoldi ([`arnoldi_modes`]) on the sparse matrices.
pub const DENSE_LIMIT: usize = 160;

/// State dimension up to which a dense eigendecomposition is the fallback when Arnoldi does
/// not converge (above it one would take minutes and n² memory: the analysis fails instead).
pub const DENSE_FALLBACK_LIMIT: usize = 2000;

/// The eigenvalues a stability test looks at.
#[derive(Clone, Debug, PartialEq)]
pub enum Spectrum {
    /// Every eigenvalue of the state matrix (dense QR).
    All(Vec<C64>),
    /// The `count` nearest zero with Im λ ≥ 0, real ones included (shift-invert Arnoldi).
    Lowest(Vec<C64>),
}

impl Spectrum {
    /// The eigenvalues.
    pub fn values(&self) -> &[C64] {
        match self {
            Spectrum::All(v) | Spectrum::Lowest(v) => v,
        }
    }
}

/// The spectrum of M q̈ + C q̇ + K q = 0 for a stability test: every eigenvalue up to
/// [`DENSE_LIMIT`] states; above it the `count` eigenvalues nearest zero (the lowest modes,
/// real eigenvalues of a divergence included) by shift-invert Arnoldi, or every eigenvalue if
/// Arnoldi does not converge (up to [`DENSE_FALLBACK_LIMIT`] states). A threshold of instability is the speed where the least stable
/// of the lowest modes crosses Re λ = 0: the high FE modes, far above the speed range, are not
/// searched on large models.
pub fn stability_spectrum(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: &Mat<f64>,
    count: usize,
) -> Result<Spectrum, ModalError> {
    spectrum_of(
        mass.nrows(),
        count,
        || SparseMatrices::from_dense(mass, damping, stiffness),
        || dense_spectrum(mass, damping, stiffness),
    )
}

/// [`stability_spectrum`] of the rotor at its current speed, from its sparse matrices above
/// [`DENSE_LIMIT`] states (no dense matrix is made there unless Arnoldi fails on a model of
/// at most [`DENSE_FALLBACK_LIMIT`] states).
pub fn rotor_stability_spectrum(rotor: &Rotor, count: usize) -> Result<Spectrum, ModalError> {
    spectrum_of(
        rotor.ndof(),
        count,
        || rotor.sparse_matrices_at(rotor.speed()),
        || dense_spectrum(rotor.mass(), rotor.damping(), rotor.stiffness()),
    )
}

/// The stability spectrum of an n-DOF model given its sparse and its dense forms.
fn spectrum_of(
    n: usize,
    count: usize,
    sparse: impl FnOnce() -> SparseMatrices,
    dense: impl FnOnce() -> Result<Spectrum, ModalError>,
) -> Result<Spectrum, ModalError> {
    if 2 * n > DENSE_LIMIT {
        let options = crate::linalg::arnoldi::ArnoldiOptions::for_count(count);
        if let Some(ev) =
            crate::linalg::arnoldi::eigenvalues_nearest_zero(&sparse(), count, &options)
        {
            return Ok(Spectrum::Lowest(ev));
        }
        if 2 * n > DENSE_FALLBACK_LIMIT {
            return Err(ModalError::NoConvergence);
        }
    }
    dense()
}

/// Every eigenvalue of the balanced state matrix (dense QR).
pub fn dense_spectrum(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: &Mat<f64>,
) -> Result<Spectrum, ModalError> {
    let a = state_matrix_of(mass, damping, stiffness)?;
    crate::linalg::eigenvalues(a.as_ref())
        .map(Spectrum::All)
        .ok_or(ModalError::NoConvergence)
}

/// The lowest `options.modes` modes (Im λ > 0, ordered by |λ|) at the rotor's current speed.
///
/// Small models take every eigenpair of the dense state matrix; larger ones the eigenpairs
/// nearest zero by shift-invert Arnoldi on the sparse matrices, falling back to the dense
/// solver if Arnoldi does not converge (up to [`DENSE_FALLBACK_LIMIT`] states).
pub fn modes(rotor: &Rotor, options: &ModalOptions) -> Result<Vec<Mode>, ModalError> {
    // Rigid-body motions (λ = 0: the free twist, the axial translation without axial
    // bearings, lateral ones without bearings) come out as rounding-level eigenvalues: ask for
    // six more (a free body has at most six), drop those below 1e-6 of the rotor's frequency
    // scale √(tr K / tr M).
    let (tr_m, tr_k) = rotor.sparse_matrices_at(rotor.speed()).abs_traces();
    let rigid = 1e-6 * (tr_k / tr_m.max(f64::MIN_POSITIVE)).sqrt();
    if rotor.dof_set() == DofSet::Lateral {
        // A laterally supported rotor has none: its lowest modes are the answer as they are.
        let out = lowest_modes(rotor, options)?;
        if out.iter().all(|m| m.natural_frequency > rigid) {
            return Ok(out);
        }
    }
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
        if 2 * n > DENSE_FALLBACK_LIMIT {
            return Err(ModalError::NoConvergence);
        }
    }
    dense_modes(rotor, options)
}

/// [`modes`] from the dense spectrum of the state matrix ([`dense_eigenpairs`]).
pub fn dense_modes(rotor: &Rotor, options: &ModalOptions) -> Result<Vec<Mode>, ModalError> {
    Ok(dense_eigenpairs(
        rotor.mass(),
        rotor.damping(),
        rotor.stiffness(),
        options.modes,
    )?
    .into_iter()
    .map(|(l, shape)| mode(rotor, l, shape))
    .collect())
}

/// The `count` eigenpairs (λ, displacement part of the eigenvector) of M q̈ + C q̇ + K q = 0
/// with Im λ > 0 nearest zero: every eigenvalue of the balanced state matrix
/// ([`crate::linalg::eigenvalues`], an iteration that cannot hang), then each wanted vector by
/// inverse iteration on the n × n pencil T(λ) = K + λC + λ²M (one complex LU, two solves).
/// Exactly repeated eigenvalues (an isotropic rotor at rest) get independent vectors,
/// orthogonalised within the cluster. (faer 0.24's dense eigendecomposition, used before,
/// never returned on some such rotors, e.g. 17 elements with end disks at rest.)
pub fn dense_eigenpairs(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: &Mat<f64>,
    count: usize,
) -> Result<Vec<(C64, Vec<C64>)>, ModalError> {
    let a = state_matrix_of(mass, damping, stiffness)?;
    let ev = crate::linalg::eigenvalues(a.as_ref()).ok_or(ModalError::NoConvergence)?;
    let wanted = upper_nearest(ev, C64::new(0.0, 0.0), count);
    let mut out: Vec<(C64, Vec<C64>)> = Vec::with_capacity(wanted.len());
    for (k, &lambda) in wanted.iter().enumerate() {
        let cluster: Vec<usize> = (0..k)
            .filter(|&p| (wanted[p] - lambda).norm() <= 1e-9 * lambda.norm())
            .collect();
        let shape = pencil_null_vector(
            mass,
            damping,
            (stiffness, None),
            lambda,
            cluster.len(),
            |x| {
                for &p in &cluster {
                    let v = &out[p].1;
                    let d: C64 = v.iter().zip(x.iter()).map(|(a, b)| a.conj() * b).sum();
                    x.iter_mut().zip(v).for_each(|(a, b)| *a -= d * b);
                }
            },
        )
        .ok_or(ModalError::NoConvergence)?;
        out.push((lambda, shape));
    }
    Ok(out)
}

/// The `count` eigenvalues of `ev` with Im λ > 0 (beyond rounding: 1e-9 of the largest |λ|)
/// nearest `near`, nearest first.
pub(crate) fn upper_nearest(ev: Vec<C64>, near: C64, count: usize) -> Vec<C64> {
    let scale = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
    let mut wanted: Vec<C64> = ev
        .into_iter()
        .filter(|z| z.im > 1e-9 * scale.max(1.0))
        .collect();
    wanted.sort_by(|a, b| (*a - near).norm().total_cmp(&(*b - near).norm()));
    wanted.truncate(count);
    wanted
}

/// A unit null vector of T(λ) = K + λC + λ²M by two steps of inverse iteration from the
/// `seed`-th start vector, `project` applied after each solve (deflation of a cluster); a
/// relative shift of 1e-14 is tried if T(λ) is singular to the last bit. K = K_re + i K_im
/// with `stiffness = (K_re, Some(K_im))` (a hysteretic loss).
pub(crate) fn pencil_null_vector(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: (&Mat<f64>, Option<&Mat<f64>>),
    lambda: C64,
    seed: usize,
    project: impl Fn(&mut [C64]),
) -> Option<Vec<C64>> {
    let n = mass.nrows();
    for shift in [0.0, 1e-14, 1e-12] {
        let l = lambda * (1.0 + shift);
        let (k_re, k_im) = stiffness;
        let t = Mat::<C64>::from_fn(n, n, |i, j| {
            let k = C64::new(k_re[(i, j)], k_im.map_or(0.0, |k| k[(i, j)]));
            k + l * damping[(i, j)] + l * l * mass[(i, j)]
        });
        let lu = t.partial_piv_lu();
        let f = seed as f64 + 1.0;
        let mut x = Mat::<C64>::from_fn(n, 1, |i, _| {
            let i = i as f64;
            C64::new(1.0 + 0.5 * (0.7 * i + f).sin(), 0.3 * (1.3 * i * f).cos())
        });
        let mut ok = true;
        for _ in 0..2 {
            x = lu.solve(&x);
            let mut v: Vec<C64> = (0..n).map(|i| x[(i, 0)]).collect();
            project(&mut v);
            let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                ok = false;
                break;
            }
            for (i, z) in v.iter().enumerate() {
                x[(i, 0)] = *z * (1.0 / norm);
            }
        }
        if ok {
            return Some((0..n).map(|i| x[(i, 0)]).collect());
        }
    }
    None
}

/// The `count` eigenpairs (λ, displacement part of the eigenvector) with Im λ > 0 nearest
/// zero, by shift-invert Arnoldi ([`crate::linalg::arnoldi::eigenpairs`]: a small negative real
/// shift, a sparse LU of K + σC + σ²M, the Krylov space extended until every wanted Ritz pair
/// has a residual below 1e-10 |θ|); `None` if it never does.
pub fn arnoldi_modes(rotor: &Rotor, count: usize) -> Option<Vec<(C64, Vec<C64>)>> {
    arnoldi_modes_with(
        rotor,
        count,
        &crate::linalg::arnoldi::ArnoldiOptions::for_count(count),
    )
}

/// [`arnoldi_modes`] with other Krylov sizes or shift; the second copy of a double eigenvalue
/// of an axisymmetric rotor comes from the symmetry ([`super::axisymmetry`]).
pub fn arnoldi_modes_with(
    rotor: &Rotor,
    count: usize,
    options: &crate::linalg::arnoldi::ArnoldiOptions,
) -> Option<Vec<(C64, Vec<C64>)>> {
    let a = rotor.sparse_matrices_at(rotor.speed());
    let pairs = crate::linalg::arnoldi::eigenpairs(&a, count, options)?.pairs;
    Some(super::axisymmetry::complete_doubles(
        rotor, &a, pairs, count,
    ))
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
    let set = |i: usize| match rotor.dof_of(i).1 {
        Dof::Z => 1,
        Dof::ThetaZ => 2,
        _ => 0,
    };
    let mut energy = [0.0f64; 3];
    for t in rotor.mass_entries().entries() {
        let (i, j) = (t.row, t.col);
        let sj = set(j);
        if set(i) == sj {
            energy[sj] += t.val * (shape[i].conj() * shape[j]).re;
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
    ModalResult::new(speed, status, points)
}

impl ModalResult {
    /// The result at `speed` [rad/s].
    pub fn new(speed: f64, status: crate::system::Status, points: Vec<Mode>) -> Self {
        ModalResult {
            schema_version: SCHEMA_VERSION,
            kind: "modal".into(),
            status,
            speed,
            points,
        }
    }
}
