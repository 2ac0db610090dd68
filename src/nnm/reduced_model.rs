//! The one-DOF reduced-order model of an invariant manifold ([`super::manifold`], normal
//! form): its backbone ω(ρ) and decay rate, the physical orbit of each amplitude, and its
//! forced response near resonance.
//!
//! A harmonic load Re(F̂ e^{iΩt}) (F̂ = f_cos − i f_sin) enters the reduced dynamics at
//! leading order through the master's left eigenvector, ṗ = R(p) + f e^{iΩt} with
//! f = ½ ψᵀF̂ (the non-autonomous correction of the manifold, O(|F̂|), is neglected: Breunung &
//! Haller 2018, Ponsioen, Pedergnana & Haller 2019). With p = ρ e^{i(Ωt + φ)} its steady
//! states satisfy ρ²[(Ω − ω(ρ))² + d(ρ)²] = |f|², so each amplitude has the two frequencies
//! Ω = ω(ρ) ± √(|f|²/ρ² − d(ρ)²): the frequency response in closed form. In the polar
//! variables, with D = dρ, the Jacobian of (ρ̇, φ̇) at a steady state has trace −D′ − D/ρ and
//! determinant D′D/ρ + ρ(ω − Ω)ω′ + (ω − Ω)²: stable when the trace is negative and the
//! determinant positive; the folds are where the determinant vanishes.

use super::manifold::{Expansion, Style};
use crate::linalg::C64;
use crate::system::{SecondOrderSystem, Status};
use serde::{Deserialize, Serialize};

/// What the reduced-order model reads from a manifold in normal-form polar coordinates
/// ρ̇ = −D(ρ), θ̇ = ω(ρ), however it was computed.
pub trait ReducedDynamics {
    /// `asymptotic` or `galerkin`.
    fn method(&self) -> &'static str;
    /// The expansion's order, or the Galerkin manifold's highest harmonic.
    fn order(&self) -> usize;
    /// The master mode (1-based).
    fn mode(&self) -> usize;
    /// Its eigenvalue λ [1/s].
    fn lambda(&self) -> C64;
    /// The DOF where the master shape is largest.
    fn phase_dof(&self) -> usize;
    /// DOFs of the model.
    fn ndof(&self) -> usize;
    /// ψ: a load f enters ṗ as ψᵀf.
    fn left_displacement(&self) -> &[C64];
    /// Normal-form coefficients βₖ (empty when the manifold is not a polynomial).
    fn normal_form(&self) -> Vec<C64>;
    /// ω, dω/dρ, D and dD/dρ at ρ.
    fn polar(&self, rho: f64) -> (f64, f64, f64, f64);
    /// Largest |q_dof| over the orbit of amplitude ρ.
    fn amplitude(&self, dof: usize, rho: f64) -> f64;
    /// The state [q; q̇] at (ρ, θ = 0) (relative to the equilibrium).
    fn state_into(&self, rho: f64, out: &mut [f64]);
    /// How the computation ended.
    fn status(&self) -> Status {
        Status::Success
    }
}

impl ReducedDynamics for Expansion {
    fn method(&self) -> &'static str {
        "asymptotic"
    }
    fn order(&self) -> usize {
        self.order
    }
    fn mode(&self) -> usize {
        self.mode
    }
    fn lambda(&self) -> C64 {
        self.lambda
    }
    fn phase_dof(&self) -> usize {
        self.phase_dof
    }
    fn ndof(&self) -> usize {
        Expansion::ndof(self)
    }
    fn left_displacement(&self) -> &[C64] {
        Expansion::left_displacement(self)
    }
    fn normal_form(&self) -> Vec<C64> {
        assert_eq!(self.style, Style::NormalForm, "a graph has no backbone");
        Expansion::normal_form(self)
    }
    fn polar(&self, rho: f64) -> (f64, f64, f64, f64) {
        let (mut w, mut dw, mut dd, mut ddd) = (0.0, 0.0, 0.0, 0.0);
        for (k, b) in Expansion::normal_form(self).iter().enumerate() {
            let k2 = 2 * k as i32;
            w += b.im * rho.powi(k2);
            if k > 0 {
                dw += b.im * k2 as f64 * rho.powi(k2 - 1);
            }
            dd -= b.re * rho.powi(k2 + 1);
            ddd -= b.re * (k2 + 1) as f64 * rho.powi(k2);
        }
        (w, dw, dd, ddd)
    }
    fn amplitude(&self, dof: usize, rho: f64) -> f64 {
        Expansion::amplitude(self, dof, rho)
    }
    fn state_into(&self, rho: f64, out: &mut [f64]) {
        Expansion::state_into(self, C64::new(rho, 0.0), out)
    }
}

/// Two numbers, either of which may be `null` (NaN).
fn pair<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = crate::nan_json::vec(d)?;
    <[f64; 2]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(v.len(), &"two numbers"))
}

/// Layout version of [`InvariantManifold`].
pub const SCHEMA_VERSION: u32 = 1;

/// One amplitude of the reduced model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifoldPoint {
    /// Normal-form amplitude ρ (the phase DOF's amplitude to first order) [m].
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub rho: f64,
    /// θ̇ = ω(ρ) [rad/s].
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub frequency: f64,
    /// −ρ̇/ρ [1/s].
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub decay_rate: f64,
    /// d / √(d² + ω²): the linear damping ratio at ρ → 0.
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub damping_ratio: f64,
    /// Largest |q| of the response DOF over the orbit [m].
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub amplitude: f64,
    /// E = ½q̇ᵀMq̇ + ½qᵀKq + the elements' potential at θ = 0 [J].
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub energy: f64,
    /// Largest |q| of every DOF over the orbit [m].
    #[serde(deserialize_with = "crate::nan_json::vec")]
    pub amplitudes: Vec<f64>,
}

/// One steady state of the forced reduced model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcedPoint {
    /// Excitation frequency Ω [rad/s].
    pub omega: f64,
    /// Normal-form amplitude ρ [m].
    pub rho: f64,
    /// Largest |q| of the response DOF over the orbit [m].
    pub amplitude: f64,
    /// Stability of the reduced model's steady state.
    pub stable: bool,
}

/// The reduced-order model of an invariant manifold (the JSON of
/// `kind = "invariant_manifold"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InvariantManifold {
    /// Format version.
    pub schema_version: u32,
    /// `invariant_manifold`.
    pub kind: String,
    /// `asymptotic` or `galerkin`.
    pub method: String,
    /// Order of the expansion, or the Galerkin manifold's highest harmonic.
    pub order: usize,
    /// The master mode (1-based).
    pub mode: usize,
    /// Its eigenvalue [Re, Im] [1/s] (NaN when the manifold could not start).
    #[serde(deserialize_with = "pair")]
    pub eigenvalue: [f64; 2],
    /// The DOF where the master shape is largest (scaled to ½ there).
    pub phase_dof: usize,
    /// The DOF of `amplitude` and of the forced response.
    pub response_dof: usize,
    /// Its name (`node3.x`, `1`, …).
    pub response_label: String,
    /// Normal-form coefficients βₖ [Re, Im] of ṗ = Σ βₖ p^{k+1} p̄^k [1/(s·m^{2k})].
    pub normal_form: Vec<[f64; 2]>,
    /// The backbone over ρ.
    pub points: Vec<ManifoldPoint>,
    /// f = ½ψᵀF̂ [Re, Im] of the model's harmonic load (absent when unforced).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forcing: Option<[f64; 2]>,
    /// The forced response, branch by branch in ρ (empty when unforced).
    #[serde(default)]
    pub forced: Vec<Vec<ForcedPoint>>,
    /// Its folds, located by bisection in ρ on the determinant.
    #[serde(default)]
    pub folds: Vec<ForcedPoint>,
    /// The full model's HB frequency response drawn under the forced one (an earlier `frf`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlay: Option<Overlay>,
    /// `Success`, or the Galerkin continuation's failure (the manifold up to there kept).
    pub status: Status,
}

/// A frequency response of the full model, for comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Overlay {
    /// The analysis it comes from.
    pub analysis: String,
    /// Its points: Ω [rad/s], amplitude of the response DOF [m], stability when known.
    pub points: Vec<OverlayPoint>,
}

/// One point of an [`Overlay`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OverlayPoint {
    /// Ω [rad/s].
    pub omega: f64,
    /// Largest |q| of the response DOF [m].
    pub amplitude: f64,
    /// Hill stability, when computed.
    pub stable: Option<bool>,
}

/// What [`reduced_model`] samples and how.
#[derive(Clone, Debug, PartialEq)]
pub struct RomOptions {
    /// Largest amplitude ρ.
    pub rho_max: f64,
    /// Backbone points from ρ_max/points to ρ_max.
    pub points: usize,
    /// The DOF of `amplitude` and of the forced response.
    pub response_dof: usize,
    /// Its name.
    pub response_label: String,
    /// Whether the model's harmonic load is a free-frequency excitation to respond to (not
    /// an unbalance turning with the rotor).
    pub forced: bool,
    /// Whether the manifold grows from q = 0 (else the energy column is NaN: the elements'
    /// potential is measured from there).
    pub about_origin: bool,
}

/// Whether a forced response needs the model's harmonic-1 load, and that load (f_cos, f_sin).
fn harmonic_load<S: SecondOrderSystem>(model: &S) -> Option<(Vec<f64>, Vec<f64>)> {
    let h = model
        .forcing()
        .iter()
        .find(|h| h.harmonic == 1 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0))?;
    Some((h.cos.clone(), h.sin.clone()))
}

/// The reduced model of `e` at `points` amplitudes up to `rho_max`, with the forced response
/// when the model carries a harmonic load.
pub fn reduced_model<S: SecondOrderSystem>(
    model: &S,
    e: &dyn ReducedDynamics,
    opts: &RomOptions,
) -> InvariantManifold {
    let RomOptions {
        rho_max,
        points,
        response_dof,
        ..
    } = *opts;
    let n = e.ndof();
    let mut x = vec![0.0; 2 * n];
    let backbone: Vec<ManifoldPoint> = (1..=points)
        .map(|i| {
            let rho = rho_max * i as f64 / points as f64;
            let (w, _, dd, _) = e.polar(rho);
            let d = dd / rho;
            e.state_into(rho, &mut x);
            let (q, v) = x.split_at(n);
            let amplitudes: Vec<f64> = (0..n).map(|j| e.amplitude(j, rho)).collect();
            ManifoldPoint {
                rho,
                frequency: w,
                decay_rate: d,
                damping_ratio: d / d.hypot(w),
                amplitude: amplitudes[response_dof],
                energy: if opts.about_origin {
                    super::backbone::energy(model, q, v)
                } else {
                    f64::NAN
                },
                amplitudes,
            }
        })
        .collect();
    let load = if opts.forced {
        harmonic_load(model)
    } else {
        None
    };
    let forcing = load.map(|(fc, fs)| {
        let psi = e.left_displacement();
        let f: C64 = (0..n)
            .map(|i| psi[i] * C64::new(fc[i], -fs[i]))
            .sum::<C64>()
            * 0.5;
        f
    });
    let (forced, folds) = forcing.map_or_else(Default::default, |f| {
        forced_response(e, f.norm(), rho_max, points, response_dof)
    });
    let lambda = e.lambda();
    InvariantManifold {
        schema_version: SCHEMA_VERSION,
        kind: "invariant_manifold".into(),
        method: e.method().into(),
        order: e.order(),
        mode: e.mode(),
        eigenvalue: [lambda.re, lambda.im],
        phase_dof: e.phase_dof(),
        response_dof,
        response_label: opts.response_label.clone(),
        normal_form: e.normal_form().iter().map(|b| [b.re, b.im]).collect(),
        points: backbone,
        forcing: forcing.map(|f| [f.re, f.im]),
        forced,
        folds,
        overlay: None,
        status: e.status(),
    }
}

/// The steady state on the branch `sign` (−1 below the backbone, +1 above) at amplitude ρ,
/// if it exists within ω₀/2 … 2ω₀, and its determinant (negative between folds).
fn steady_state(
    e: &dyn ReducedDynamics,
    f: f64,
    rho: f64,
    sign: f64,
    dof: usize,
) -> Option<(ForcedPoint, f64)> {
    let w0 = e.lambda().im;
    let (w, dw, dd, ddd) = e.polar(rho);
    let disc = (f / rho).powi(2) - (dd / rho).powi(2);
    if disc < 0.0 {
        return None;
    }
    let omega = w + sign * disc.sqrt();
    if !(0.5 * w0..=2.0 * w0).contains(&omega) {
        return None;
    }
    let det = ddd * dd / rho + rho * (w - omega) * dw + (w - omega).powi(2);
    let trace = -ddd - dd / rho;
    let point = ForcedPoint {
        omega,
        rho,
        amplitude: e.amplitude(dof, rho),
        stable: trace < 0.0 && det > 0.0,
    };
    Some((point, det))
}

/// The steady states Ω = ω ± √(|f|²/ρ² − d²) on a grid in ρ (quadratic, fine near zero where
/// the response is far from resonance), as branches: each run of amplitudes with real roots
/// is the lower root going up in ρ and the upper one coming back; and the folds, where the
/// determinant changes sign between grid amplitudes, by bisection.
fn forced_response(
    e: &dyn ReducedDynamics,
    f: f64,
    rho_max: f64,
    points: usize,
    dof: usize,
) -> (Vec<Vec<ForcedPoint>>, Vec<ForcedPoint>) {
    let grid = 8 * points.max(8);
    let rhos: Vec<f64> = (1..=grid)
        .map(|i| rho_max * (i as f64 / grid as f64).powi(2))
        .collect();
    let mut branches = Vec::new();
    let mut folds = Vec::new();
    let (mut lower, mut upper): (Vec<ForcedPoint>, Vec<ForcedPoint>) = (Vec::new(), Vec::new());
    let mut last: [Option<(f64, f64)>; 2] = [None, None];
    let mut flush = |lower: &mut Vec<ForcedPoint>, upper: &mut Vec<ForcedPoint>| {
        if !lower.is_empty() || !upper.is_empty() {
            let mut b = std::mem::take(lower);
            b.extend(upper.drain(..).rev());
            branches.push(b);
        }
    };
    for &rho in &rhos {
        let states = [
            steady_state(e, f, rho, -1.0, dof),
            steady_state(e, f, rho, 1.0, dof),
        ];
        if states.iter().all(Option::is_none) {
            flush(&mut lower, &mut upper);
            last = [None, None];
            continue;
        }
        for (k, s) in states.into_iter().enumerate() {
            let sign = if k == 0 { -1.0 } else { 1.0 };
            let Some((point, det)) = s else {
                last[k] = None;
                continue;
            };
            if let Some((r0, d0)) = last[k] {
                if (d0 > 0.0) != (det > 0.0) {
                    let (mut a, mut b) = (r0, rho);
                    for _ in 0..60 {
                        let mid = 0.5 * (a + b);
                        match steady_state(e, f, mid, sign, dof) {
                            Some((_, dm)) if (dm > 0.0) == (d0 > 0.0) => a = mid,
                            _ => b = mid,
                        }
                    }
                    if let Some((p, _)) = steady_state(e, f, 0.5 * (a + b), sign, dof) {
                        folds.push(p);
                    }
                }
            }
            last[k] = Some((rho, det));
            if k == 0 {
                lower.push(point);
            } else {
                upper.push(point);
            }
        }
    }
    flush(&mut lower, &mut upper);
    (branches, folds)
}
