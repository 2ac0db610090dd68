//! NNM backbones by continuation (Kerschen, Peeters, Golinval & Vakakis 2009, *Mech. Syst.
//! Signal Process.* 23, 170–194; Peeters et al. 2009, same issue, 195–216): the free periodic
//! orbits of an undamped, unforced model M q̈ + K q + f(q) = 0 form, near each linear mode j,
//! a one-parameter family whose frequency ω varies with the energy E. Harmonic balance with
//! ω an unknown and a phase condition (the velocity of one DOF vanishes at t = 0,
//! Σ k s_k,ⱼ = 0, as in shooting; unlike s₁,ⱼ = 0 it still fixes the phase of an orbit without
//! a first harmonic, the thrice-traversed orbit at the tip of a 3:1 tongue) leaves the
//! family's Jacobian singular along the family itself; the unfolding of Muñoz-Almaraz,
//! Freire, Galán, Doedel & Vanderbauwhede (2003, *Physica D* 181, 1–38) adds a
//! damping term ε·(a damping parameter of the model) as an unknown: the energy it would
//! dissipate over a period, ε ∮ q̇ᵀ D q̇ dt, must vanish on a periodic orbit, so ε = 0 on
//! every solution and the extended system is regular. The family is then continued in ω by
//! the same PALC engine as every branch, each point's E = ½ q̇ᵀMq̇ + ½ qᵀKq + ∫₀¹ f(sq)·q ds
//! at t = 0 (the elements' potential by 8-point Gauss–Legendre along the straight path).

use crate::continuation::{ContinuationOptions, Palc, StepOutcome};
use crate::harmonic::{HarmonicBalance, HarmonicOptions};
use crate::linalg::C64;
use crate::system::{Context, Observer, ParamId, Residual, SecondOrderSystem, Status};
use faer::reborrow::ReborrowMut;
use faer::MatMut;

/// Why a backbone cannot start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BackboneError {
    /// The model has damping or a harmonic excitation.
    #[error("a backbone is the free orbits of an undamped, unforced model; this one is {0}")]
    NotConservative(&'static str),
    /// The linear mode asked for does not exist.
    #[error("expected a mode between 1 and {count}, found {mode}")]
    NoMode {
        /// Mode asked for (1-based).
        mode: usize,
        /// Modes the model has.
        count: usize,
    },
    /// The unfolding parameter is not one of the model's.
    #[error("the model has no parameter `{0}` to unfold the family with")]
    NoParameter(String),
    /// The first orbit near the linear mode was not found (or the mode is a rigid-body
    /// motion).
    #[error("no periodic orbit found near the linear mode at amplitude {0:e}")]
    NoStart(f64),
    /// The family has fewer located branch points than asked for.
    #[error("{}", match found {
        0 => format!("the family has no located branch point in its range, found branch_point = {asked}"),
        _ => format!("expected a branch point between 1 and {found} of the family, found {asked}"),
    })]
    NoBranchPoint {
        /// Branch point asked for (1-based).
        asked: usize,
        /// Branch points the family has.
        found: usize,
    },
}

/// One orbit of a backbone.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BackbonePoint {
    /// Base frequency ω [rad/s].
    pub frequency: f64,
    /// Energy E [J] (for SI models).
    pub energy: f64,
    /// Displacement of the phase DOF at t = 0, its turning point for a symmetric orbit [m].
    pub amplitude: f64,
    /// Hill stability (the two multipliers at +1 of the family removed), when computed.
    pub stable: Option<bool>,
    /// q(0) of the orbit, every DOF.
    pub initial_displacement: Vec<f64>,
    /// q̇(0) of the orbit, every DOF.
    pub initial_velocity: Vec<f64>,
    /// The unfolding parameter ε (zero to rounding: a check of the solution).
    pub unfolding: f64,
    /// The harmonic coefficients (the balance's layout; empty by shooting).
    pub coefficients: Vec<f64>,
}

/// A backbone: the family of free orbits continued from a linear mode (the JSON of
/// `kind = "nnm_backbone"`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Backbone {
    /// Format version.
    pub schema_version: u32,
    /// `nnm_backbone`.
    pub kind: String,
    /// How the orbits were found: `harmonic_balance` or `shooting`.
    #[serde(default = "harmonic_balance")]
    pub method: String,
    /// Highest harmonic H of the balance (0 by shooting).
    pub harmonics: usize,
    /// The linear mode it starts from (1-based) and its natural frequency [rad/s].
    pub mode: usize,
    /// For a family switched onto at a branch point of mode `mode`'s: that point's number
    /// (1-based, among the branch points of [`Backbone::events`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_branch_point: Option<usize>,
    /// Natural frequency of the linear mode [rad/s].
    pub linear_frequency: f64,
    /// The DOF of the phase condition (the mode's largest entry).
    pub phase_dof: usize,
    /// Orbits in the order they were continued.
    pub points: Vec<BackbonePoint>,
    /// Special points of the family, located (each is also one of `points`): folds in ω
    /// (the turns of an internal-resonance tongue) and branch points (where the family
    /// loses or regains stability through +1 and another family crosses it).
    #[serde(default)]
    pub events: Vec<BackboneEvent>,
    /// How the continuation ended.
    pub status: Status,
}

/// A special point of a backbone.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BackboneEvent {
    /// `fold` or `branch_point` (the continuation's event kinds).
    pub kind: String,
    /// Index of the orbit in [`Backbone::points`].
    pub point: usize,
    /// ω [rad/s] at the event.
    pub frequency: f64,
    /// Energy [J] at the event.
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub energy: f64,
    /// Whether it was located to the event tolerance (else only bracketed).
    pub located: bool,
}

/// The events of a continued family, with each point's energy.
pub(super) fn events(branch: &crate::continuation::Branch, energies: &[f64]) -> Vec<BackboneEvent> {
    branch
        .events
        .iter()
        .map(|e| BackboneEvent {
            kind: e.kind.name().into(),
            point: e.point,
            frequency: e.parameter,
            energy: energies.get(e.point).copied().unwrap_or(f64::NAN),
            located: e.located,
        })
        .collect()
}

/// Layout version of [`Backbone`].
pub const SCHEMA_VERSION: u32 = 1;

/// [`Backbone::method`] of the harmonic-balance families.
pub const HARMONIC_BALANCE: &str = "harmonic_balance";

fn harmonic_balance() -> String {
    HARMONIC_BALANCE.into()
}

/// HB with x = [u, ε·scale] at the parameter ω: [R(u; ω, ε); Σ k s_k,ⱼ] = 0.
struct Family<S: SecondOrderSystem> {
    hb: HarmonicBalance<S>,
    /// q̇ⱼ(0)/ω = Σ k s_k,ⱼ as (index of s_k,ⱼ, k).
    phase: Vec<(usize, f64)>,
    eps_scale: f64,
    scratch: Vec<f64>,
}

impl<S: SecondOrderSystem> Family<S> {
    /// The balance of `model` (never condensed) at the linear frequency, with the phase
    /// condition on the start's phase DOF and its unfolding.
    fn new(model: &S, hb_opts: &HarmonicOptions, begin: &Start) -> Self
    where
        S: Clone,
    {
        let hb_opts = HarmonicOptions {
            condense: Some(false),
            ..hb_opts.clone()
        };
        let hb = HarmonicBalance::new(model.clone(), &hb_opts, begin.unfolding.clone(), begin.w0);
        let nd = hb.dim();
        let phase: Vec<(usize, f64)> = (1..=hb.harmonics())
            .filter_map(|k| hb.unknown_index(2 * k, begin.j).map(|i| (i, k as f64)))
            .collect();
        Family {
            hb,
            phase,
            eps_scale: begin.eps_scale,
            scratch: vec![0.0; nd],
        }
    }

    fn eps(&self, x: &[f64]) -> f64 {
        x[self.hb.dim()] / self.eps_scale
    }
}

impl<S: SecondOrderSystem> Residual for Family<S> {
    fn dim(&self) -> usize {
        self.hb.dim() + 1
    }

    fn residual_into(&mut self, x: &[f64], w: f64, out: &mut [f64]) {
        let nd = self.hb.dim();
        self.hb.omega = w;
        let e = self.eps(x);
        self.hb.residual_into(&x[..nd], e, &mut out[..nd]);
        out[nd] = self.phase.iter().map(|&(i, k)| k * x[i]).sum();
    }

    fn jacobian_into(&mut self, x: &[f64], w: f64, mut jac: MatMut<'_, f64>) {
        let nd = self.hb.dim();
        self.hb.omega = w;
        let e = self.eps(x);
        self.hb
            .jacobian_into(&x[..nd], e, jac.rb_mut().submatrix_mut(0, 0, nd, nd));
        let mut col = std::mem::take(&mut self.scratch);
        self.hb.dfdp_into(&x[..nd], e, &mut col);
        for (i, v) in col.iter().enumerate() {
            jac[(i, nd)] = v / self.eps_scale;
        }
        self.scratch = col;
        for j in 0..=nd {
            jac[(nd, j)] = 0.0;
        }
        for &(i, k) in &self.phase {
            jac[(nd, i)] = k;
        }
    }

    /// ∂/∂ω by central differences (the balance's own ω derivative is not exposed here).
    fn dfdp_into(&mut self, x: &[f64], w: f64, out: &mut [f64]) {
        let nd = self.hb.dim();
        let h = 1e-7 * w.abs().max(1e-3);
        let e = self.eps(x);
        let mut minus = std::mem::take(&mut self.scratch);
        self.hb.omega = w + h;
        self.hb.residual_into(&x[..nd], e, &mut out[..nd]);
        self.hb.omega = w - h;
        self.hb.residual_into(&x[..nd], e, &mut minus);
        for (o, m) in out[..nd].iter_mut().zip(&minus) {
            *o = (*o - m) / (2.0 * h);
        }
        out[nd] = 0.0;
        self.hb.omega = w;
        self.scratch = minus;
    }

    fn prefers_newton(&self) -> bool {
        self.hb.prefers_newton()
    }

    /// Hill's multipliers less the family's two at +1 (time shift and the family itself).
    fn floquet_multipliers(&mut self, x: &[f64], w: f64) -> Option<Vec<C64>> {
        let nd = self.hb.dim();
        self.hb.omega = w;
        let e = self.eps(x);
        let mut m = self.hb.floquet_multipliers(&x[..nd], e)?;
        for _ in 0..2 {
            let one = C64::new(1.0, 0.0);
            let i = (0..m.len())
                .min_by(|&a, &b| (m[a] - one).norm().total_cmp(&(m[b] - one).norm()))?;
            m.remove(i);
        }
        // A conservative orbit's multipliers lie on the unit circle when it is stable:
        // pulled onto it within rounding so that "stable" means no multiplier outside.
        for z in m.iter_mut() {
            let r = z.norm();
            if (r - 1.0).abs() < 1e-6 {
                *z /= r;
            }
        }
        Some(m)
    }
}

/// Gauss–Legendre nodes and weights on [0, 1], 8 points.
const GAUSS8: [(f64, f64); 8] = [
    (0.019855071751231856, 0.05061426814518809),
    (0.10166676129318658, 0.11119051722668723),
    (0.2372337950418355, 0.1568533229389437),
    (0.4082826787521751, 0.181341891689181),
    (0.591717321247825, 0.181341891689181),
    (0.7627662049581645, 0.1568533229389437),
    (0.8983332387068135, 0.11119051722668723),
    (0.9801449282487682, 0.05061426814518809),
];

/// E = ½ vᵀMv + ½ qᵀKq + ∫₀¹ f(sq, 0)·q ds.
pub(super) fn energy<S: SecondOrderSystem>(m: &S, q: &[f64], v: &[f64]) -> f64 {
    let n = q.len();
    let quad = |a: &faer::Mat<f64>, x: &[f64]| -> f64 {
        (0..n)
            .map(|i| x[i] * (0..n).map(|j| a[(i, j)] * x[j]).sum::<f64>())
            .sum()
    };
    let ctx = Context::of(m, 0.0, 0.0);
    let zero = vec![0.0; n];
    let (mut f, mut qs) = (vec![0.0; n], vec![0.0; n]);
    let mut potential = 0.0;
    for (s, w) in GAUSS8 {
        qs.iter_mut().zip(q).for_each(|(a, b)| *a = s * b);
        f.iter_mut().for_each(|x| *x = 0.0);
        m.nonlinear_force_into(&ctx, &qs, &zero, &mut f);
        potential += w * f.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
    }
    0.5 * quad(m.mass(), v) + 0.5 * quad(m.stiffness(), q) + potential
}

/// Where a backbone starts and stops.
#[derive(Clone, Debug, PartialEq)]
pub struct BackboneRange {
    /// The energy of the first orbit [J] (its amplitude from the linear mode's energy
    /// ½ a² ω₀² φᵀMφ, φ scaled to 1 at its largest DOF).
    pub start_energy: f64,
    /// The family stops when it leaves [lo, hi] in ω [rad/s] (default [ω₀/10, 10ω₀]) …
    pub frequency: Option<(f64, f64)>,
    /// … or passes this energy [J].
    pub energy: f64,
}

/// The linear mode a backbone starts from, and its first orbit's size.
pub(super) struct Start {
    /// Natural frequency ω₀ [rad/s].
    pub w0: f64,
    /// The phase DOF: the mode's largest entry.
    pub j: usize,
    /// The mode shape, 1 at DOF j.
    pub phi: Vec<f64>,
    /// The first orbit's amplitude at DOF j (from `range.start_energy`).
    pub a: f64,
    /// The unfolding parameter of DOF j.
    pub unfolding: ParamId,
    /// ε's scale, a / (M_jj ω₀): its unknown then has the coefficients' size.
    pub eps_scale: f64,
}

/// Checks `model` (undamped, unforced, mode `mode` exists and is not rigid, the unfolding
/// parameter exists) and finds where the backbone starts.
pub(super) fn start<S: SecondOrderSystem>(
    model: &S,
    mode: usize,
    unfolding: impl Fn(usize) -> ParamId,
    range: &BackboneRange,
) -> Result<Start, BackboneError> {
    let n = model.ndof();
    if model
        .damping()
        .col_iter()
        .any(|c| c.iter().any(|&v| v != 0.0))
    {
        return Err(BackboneError::NotConservative("damped"));
    }
    let forced = model
        .forcing()
        .iter()
        .any(|h| h.harmonic > 0 && h.cos.iter().chain(&h.sin).any(|&v| v != 0.0));
    if forced {
        return Err(BackboneError::NotConservative("harmonically forced"));
    }
    let pairs =
        crate::modal::modal::dense_eigenpairs(model.mass(), model.damping(), model.stiffness(), n)
            .map_err(|_| BackboneError::NoMode { mode, count: 0 })?;
    if mode == 0 || mode > pairs.len() {
        return Err(BackboneError::NoMode {
            mode,
            count: pairs.len(),
        });
    }
    let (lambda, phi) = &pairs[mode - 1];
    let w0 = lambda.im;
    if w0.is_nan() || w0 <= 0.0 {
        return Err(BackboneError::NoStart(0.0));
    }
    let j = (0..n)
        .max_by(|&a, &b| phi[a].norm().total_cmp(&phi[b].norm()))
        .expect("a model has DOFs");
    let turn = phi[j].conj() / phi[j].norm();
    let phi: Vec<f64> = phi.iter().map(|z| (*z * turn / phi[j].norm()).re).collect();
    let unfolding = unfolding(j);
    if model.resolve_param(&unfolding).is_none() {
        return Err(BackboneError::NoParameter(unfolding.0.clone()));
    }
    let quad_m: f64 = (0..n)
        .map(|r| phi[r] * (0..n).map(|c| model.mass()[(r, c)] * phi[c]).sum::<f64>())
        .sum();
    let a = (2.0 * range.start_energy / (w0 * w0 * quad_m)).sqrt();
    let eps_scale = a / (model.mass()[(j, j)].abs().max(f64::MIN_POSITIVE) * w0);
    Ok(Start {
        w0,
        j,
        phi,
        a,
        unfolding,
        eps_scale,
    })
}

/// Where a family's continuation starts.
pub(super) enum Origin {
    /// A first orbit's unknowns and ω.
    Orbit(Vec<f64>, f64),
    /// A located branch point y = (unknowns, ω) of another family, whose tangent there is
    /// along `t`: the family that crosses it there.
    BranchPoint { y: Vec<f64>, t: Vec<f64> },
}

/// Continues the family `fam` in ω from its first orbit (`x1`, `w1`) within `range` (up for
/// a hardening family, down for a softening one), stopping past the energy bound; `state`
/// gives an orbit's (q(0), q̇(0)) from its unknowns and ω. The branch and each point's energy.
#[allow(clippy::too_many_arguments)]
pub(super) fn follow<S: SecondOrderSystem, R: Residual>(
    model: &S,
    fam: &mut R,
    from: Origin,
    begin: &Start,
    range: &BackboneRange,
    opts: &ContinuationOptions,
    observer: &mut dyn Observer,
    state: impl Fn(&[f64], f64) -> (Vec<f64>, Vec<f64>),
) -> (crate::continuation::Branch, Vec<f64>) {
    let mut opts = opts.clone();
    // Unless given, the scale follows the orbit's size (within a factor of 2), so that the
    // corrector's tolerance stays relative: a fixed start amplitude would ask 1e-14 relative
    // of orbits 10⁴ times larger, which the 3:1 tongue's end cannot give.
    let adapt = opts.state_scale == 0.0;
    if adapt {
        opts.state_scale = begin.a;
    }
    let w0 = begin.w0;
    let (lo, hi) = range.frequency.unwrap_or((0.1 * w0, 10.0 * w0));
    let w1 = match &from {
        Origin::Orbit(_, w1) => *w1,
        Origin::BranchPoint { y, .. } => y[y.len() - 1],
    };
    let end = if w1 >= w0 { hi } else { lo };
    let h = opts.step;
    let mut palc = Palc::new(fam, opts, w1, end, "omega", observer).with_bounds(lo, hi);
    let mut outcome = match from {
        Origin::Orbit(x1, _) => palc.init(x1),
        Origin::BranchPoint { y, t } => palc.init_switched(&y, &t, h),
    };
    let mut energies = Vec::new();
    loop {
        // Energies of the points added since the last look; past the limit the family stops.
        let fresh: Vec<f64> = palc.branch.points[energies.len()..]
            .iter()
            .map(|p| {
                let (q, v) = state(&p.state, p.parameter);
                energy(model, &q, &v)
            })
            .collect();
        energies.extend(fresh);
        if energies.last().is_some_and(|&e| e > range.energy) {
            palc.branch.status = Status::Success;
            break;
        }
        if let StepOutcome::Done(_) = outcome {
            break;
        }
        if adapt {
            let size = palc
                .branch
                .points
                .last()
                .map_or(0.0, |p| crate::linalg::norm_inf(&p.state));
            let ratio = size / palc.state_scale();
            if !(0.5..=2.0).contains(&ratio) {
                palc.rescale(size.max(begin.a));
            }
        }
        outcome = palc.step();
    }
    (palc.branch, energies)
}

/// The backbone of linear mode `mode` (1-based, by increasing frequency) of the undamped,
/// unforced `model`, continued in ω from the linear frequency (up for a hardening family,
/// down for a softening one) by harmonic balance with `hb_opts` within `range`, unfolded by
/// the model's damping parameter `unfolding(j)` for the phase DOF j (e.g. `damping[j][j]`:
/// any positive semi-definite damping the mode moves).
pub fn backbone<S: SecondOrderSystem + Clone>(
    model: &S,
    hb_opts: &HarmonicOptions,
    opts: &ContinuationOptions,
    mode: usize,
    unfolding: impl Fn(usize) -> ParamId,
    range: &BackboneRange,
    observer: &mut dyn Observer,
) -> Result<Backbone, BackboneError> {
    let begin = start(model, mode, unfolding, range)?;
    let (w0, j, a) = (begin.w0, begin.j, begin.a);
    let mut fam = Family::new(model, hb_opts, &begin);
    let nd = fam.hb.dim();
    let amp_index = fam
        .hb
        .unknown_index(1, j)
        .expect("the cosine of the first harmonic");
    let mut x = vec![0.0; nd + 1];
    for (d, p) in begin.phi.iter().enumerate() {
        if let Some(i) = fam.hb.unknown_index(1, d) {
            x[i] = a * p;
        }
    }
    // The first orbit: c₁,ⱼ = a held, ω free.
    let (x1, w1) =
        crate::continuation::newton::solve_holding(&mut fam, x, w0, (amp_index, a), 1e-12, None)
            .ok_or(BackboneError::NoStart(a))?;
    let out = continue_family(
        model,
        fam,
        Origin::Orbit(x1, w1),
        &begin,
        range,
        opts,
        observer,
    );
    Ok(Backbone { mode, ..out })
}

/// The family that crosses the HB backbone `primary` (of `model`, with the same `hb_opts`,
/// `mode`, `unfolding` and start energy) at its `k`-th branch point (1-based), continued
/// from there within `range` (Seydel's orthogonal null direction, [`Palc::init_switched`]):
/// where S11+ of the 2-DOF benchmark loses stability, the family of orbits that breaks its
/// symmetry.
#[allow(clippy::too_many_arguments)]
pub fn switch_at_branch_point<S: SecondOrderSystem + Clone>(
    model: &S,
    hb_opts: &HarmonicOptions,
    opts: &ContinuationOptions,
    primary: &Backbone,
    k: usize,
    unfolding: impl Fn(usize) -> ParamId,
    range: &BackboneRange,
    observer: &mut dyn Observer,
) -> Result<Backbone, BackboneError> {
    let points: Vec<&BackboneEvent> = primary
        .events
        .iter()
        .filter(|e| e.kind == "branch_point")
        .collect();
    let found = points.len();
    let e = *points
        .get(k.wrapping_sub(1))
        .ok_or(BackboneError::NoBranchPoint { asked: k, found })?;
    let begin = start(model, primary.mode, unfolding, range)?;
    let fam = Family::new(model, hb_opts, &begin);
    let unknowns = |p: &BackbonePoint| -> Vec<f64> {
        let mut y = p.coefficients.clone();
        y.push(p.unfolding * begin.eps_scale);
        y.push(p.frequency);
        y
    };
    let pts = &primary.points;
    let (i, n) = (e.point, pts.len());
    if n < 2 || i >= n || pts[i].coefficients.len() != fam.hb.dim() {
        return Err(BackboneError::NoBranchPoint { asked: k, found });
    }
    // The old family's tangent there: the secant through its neighbours.
    let (before, after) = (
        unknowns(&pts[i.saturating_sub(1)]),
        unknowns(&pts[(i + 1).min(n - 1)]),
    );
    let t: Vec<f64> = after.iter().zip(&before).map(|(a, b)| a - b).collect();
    let y = unknowns(&pts[i]);
    let out = continue_family(
        model,
        fam,
        Origin::BranchPoint { y, t },
        &begin,
        range,
        opts,
        observer,
    );
    Ok(Backbone {
        mode: primary.mode,
        from_branch_point: Some(k),
        ..out
    })
}

/// Continues the HB family `fam` from `from` and collects the backbone (its `mode` left 0).
fn continue_family<S: SecondOrderSystem>(
    model: &S,
    mut fam: Family<S>,
    from: Origin,
    begin: &Start,
    range: &BackboneRange,
    opts: &ContinuationOptions,
    observer: &mut dyn Observer,
) -> Backbone {
    let n = model.ndof();
    let (j, eps_scale) = (begin.j, begin.eps_scale);
    let nd = fam.hb.dim();
    let h = fam.hb.harmonics();
    let layout: Vec<Vec<Option<usize>>> = (0..n)
        .map(|d| (0..=2 * h).map(|b| fam.hb.unknown_index(b, d)).collect())
        .collect();
    let state = |u: &[f64], w: f64| initial_state(&layout, u, w);
    let (branch, energies) = follow(model, &mut fam, from, begin, range, opts, observer, state);
    let points = branch
        .points
        .iter()
        .zip(&energies)
        .map(|(p, &energy)| {
            let u = &p.state[..nd];
            let (q, v) = initial_state(&layout, u, p.parameter);
            BackbonePoint {
                frequency: p.parameter,
                energy,
                amplitude: q[j],
                stable: p.stable,
                initial_displacement: q,
                initial_velocity: v,
                unfolding: p.state.get(nd).map_or(f64::NAN, |e| e / eps_scale),
                coefficients: u.to_vec(),
            }
        })
        .collect();
    Backbone {
        schema_version: SCHEMA_VERSION,
        kind: "nnm_backbone".into(),
        method: HARMONIC_BALANCE.into(),
        harmonics: h,
        mode: 0,
        from_branch_point: None,
        linear_frequency: begin.w0,
        phase_dof: j,
        events: events(&branch, &energies),
        points,
        status: branch.status,
    }
}

/// q(0) = Σ c_k and q̇(0) = Σ k ω s_k of the coefficients `u` (`layout[d][b]`: the index of
/// DOF d's block b, 0 the mean, 2k − 1 and 2k harmonic k's cosine and sine).
fn initial_state(layout: &[Vec<Option<usize>>], u: &[f64], w: f64) -> (Vec<f64>, Vec<f64>) {
    let c = |d: usize, b: usize| layout[d][b].map_or(0.0, |i| u[i]);
    let h = (layout.first().map_or(1, Vec::len) - 1) / 2;
    layout
        .iter()
        .enumerate()
        .map(|(d, _)| {
            let q = c(d, 0) + (1..=h).map(|k| c(d, 2 * k - 1)).sum::<f64>();
            let v = (1..=h).map(|k| k as f64 * w * c(d, 2 * k)).sum::<f64>();
            (q, v)
        })
        .unzip()
}
