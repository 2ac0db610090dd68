//! The traits every layer speaks.
//!
//! * [`Residual`] — F(u; p) = 0, the single interface behind Newton, pseudo-arclength
//!   continuation and every bifurcation test.
//! * [`SecondOrderSystem`] — M q'' + C q' + K q + f_nl(q, q') = f_ext(t), with local
//!   nonlinear elements and named scalar parameters.
//! * [`FirstOrderSystem`] — x' = f(t, x; p), what time integrators, Poincaré sections and
//!   shooting take (a [`SecondOrderSystem`] enters through the state-space adapter in `time`).
//! * [`Status`], [`Stats`], [`Observer`] — how a run reports its outcome, its cost and its
//!   progress without printing.

use faer::{Mat, MatMut};
use serde::{Deserialize, Serialize};

/// A nonlinear system of `dim()` equations F(u; p) = 0 in `dim()` unknowns `u` and one scalar
/// parameter `p`.
///
/// `residual_into` is required. `jacobian_into` (∂F/∂u) and `dfdp_into` (∂F/∂p) default to
/// forward finite differences; adapters override them with analytic versions for speed and
/// accuracy. Methods take `&mut self` so that implementations can keep scratch buffers and never
/// allocate while being evaluated.
pub trait Residual {
    /// Number of equations (= number of unknowns in `u`).
    fn dim(&self) -> usize;

    /// Writes F(u; p) into `out` (length `dim()`).
    fn residual_into(&mut self, u: &[f64], p: f64, out: &mut [f64]);

    /// Writes ∂F/∂u into `jac` (`dim() × dim()`). Default: forward differences.
    fn jacobian_into(&mut self, u: &[f64], p: f64, mut jac: MatMut<'_, f64>) {
        let n = self.dim();
        let mut f0 = vec![0.0; n];
        let mut f1 = vec![0.0; n];
        let mut v = u.to_vec();
        self.residual_into(u, p, &mut f0);
        for j in 0..n {
            let h = fd_step(u[j]);
            v[j] = u[j] + h;
            self.residual_into(&v, p, &mut f1);
            v[j] = u[j];
            for i in 0..n {
                jac[(i, j)] = (f1[i] - f0[i]) / h;
            }
        }
    }

    /// Floquet multipliers of the periodic solution `u` at `p`, for residuals whose zeros are
    /// periodic orbits (harmonic balance through Hill's method, shooting through the monodromy
    /// matrix). `None` for residuals without a stability notion.
    fn floquet_multipliers(&mut self, _u: &[f64], _p: f64) -> Option<Vec<crate::linalg::C64>> {
        None
    }

    /// Whether a corrector should use Newton's method from the first iteration (a Jacobian
    /// that costs little next to a residual) rather than chord iterations on the last one.
    fn prefers_newton(&self) -> bool {
        false
    }

    /// The state of a solution `u` at `p` as reported to observers and stored in a branch:
    /// `u` itself unless the unknowns are a reduced form of it (a condensed harmonic
    /// balance reports every DOF).
    fn reported_state(&mut self, u: &[f64], _p: f64) -> Vec<f64> {
        u.to_vec()
    }

    /// Writes ∂F/∂p into `out`. Default: central differences.
    fn dfdp_into(&mut self, u: &[f64], p: f64, out: &mut [f64]) {
        let n = self.dim();
        let h = fd_step(p);
        let mut f1 = vec![0.0; n];
        self.residual_into(u, p + h, out);
        self.residual_into(u, p - h, &mut f1);
        for i in 0..n {
            out[i] = (out[i] - f1[i]) / (2.0 * h);
        }
    }
}

/// Finite-difference step scaled to the magnitude of `x` (√ε relative, absolute floor).
pub fn fd_step(x: f64) -> f64 {
    1.5e-8 * x.abs().max(1e-3)
}

/// When and at what spin an element is evaluated: besides q and q̇, a journal bearing needs
/// the spin speed, a rolling-element bearing the cage angle (time and speed), a moving load the
/// time. Time integrators pass the current time and the speed profile's Ω(t), Ω̇(t); harmonic
/// balance passes each AFT sample's time within the period at the steady speed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Context {
    /// Time t [s].
    pub t: f64,
    /// Shaft angle φ = ∫ Ω dt [rad] (Ω t at a fixed speed; 0 without rotation).
    pub angle: f64,
    /// Spin speed Ω [rad/s] (0 for models without rotation).
    pub speed: f64,
    /// Spin acceleration Ω̇ [rad/s²].
    pub acceleration: f64,
    /// Excitation frequency ω [rad/s] of the analysis (0 when unforced).
    pub omega: f64,
}

impl Context {
    /// The context at time `t` [s] of `system` driven at ω = `omega` [rad/s].
    pub fn of<S: SecondOrderSystem + ?Sized>(system: &S, t: f64, omega: f64) -> Self {
        let Spin {
            angle,
            speed,
            acceleration,
        } = system.spin(t);
        Context {
            t,
            angle,
            speed,
            acceleration,
            omega,
        }
    }
}

/// The rotor's rotation at an instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spin {
    /// Shaft angle φ [rad].
    pub angle: f64,
    /// Spin speed Ω = φ̇ [rad/s].
    pub speed: f64,
    /// Spin acceleration Ω̇ [rad/s²].
    pub acceleration: f64,
}

impl Spin {
    /// Constant speed Ω [rad/s] at time t [s]: φ = Ω t.
    pub fn steady(speed: f64, t: f64) -> Self {
        Spin {
            angle: speed * t,
            speed,
            acceleration: 0.0,
        }
    }
}

/// A nonlinear force element acting on any number of DOFs: f = f(q_local, q̇_local; context)
/// added to the left-hand side of the equations of motion at `dofs()`.
pub trait LocalNonlinearity: Send + Sync {
    /// A boxed copy (models are cloned for parallel sweeps and fold searches).
    fn clone_box(&self) -> Box<dyn LocalNonlinearity>;
    /// Global DOF indices the element acts on (its local ordering).
    fn dofs(&self) -> &[usize];
    /// Adds the element forces [N] for local displacements `q` [m] and velocities `v` [m/s]
    /// to `f` (all of length `dofs().len()`), evaluated in `ctx`.
    fn add_force(&self, ctx: &Context, q: &[f64], v: &[f64], f: &mut [f64]);
    /// Adds ∂f/∂q into `kq` and ∂f/∂q̇ into `cq`, both row-major `m × m`, m = `dofs().len()`.
    fn add_jacobian(&self, ctx: &Context, q: &[f64], v: &[f64], kq: &mut [f64], cq: &mut [f64]);
    /// Whether the force depends on velocity (lets solvers skip the ∂f/∂q̇ work).
    fn depends_on_velocity(&self) -> bool {
        false
    }
    /// Named scalar parameters of the element (e.g. `coefficient`, `gap`).
    fn param_names(&self) -> Vec<String>;
    /// Value of a named scalar.
    fn param(&self, name: &str) -> Option<f64>;
    /// Sets a named scalar; returns false when the name is unknown.
    fn set_param(&mut self, name: &str, value: f64) -> bool;
    /// The film of a fluid-film bearing or damper (`None` for every other element): what
    /// static equilibria and their linearised coefficients report per bearing.
    fn film(&self) -> Option<Film> {
        None
    }
    /// The coefficients c₁, c₂, … [N/mᵏ] when the force is the polynomial s(δ) = Σ cₖ δᵏ of
    /// displacement alone, along δ = q₀ on one DOF or δ = q₀ − q₁ between two (`None` for
    /// every other element): what the asymptotic invariant manifolds expand.
    fn polynomial(&self) -> Option<&[f64]> {
        None
    }
}

/// A fluid film's geometry, as equilibrium analyses report it (eccentricity ratio,
/// Sommerfeld number). Its element's local DOFs start with the journal's x, y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Film {
    /// Journal radius R [m].
    pub radius: f64,
    /// Film length L [m].
    pub length: f64,
    /// Radial clearance c [m].
    pub clearance: f64,
    /// Dynamic viscosity μ [Pa·s].
    pub viscosity: f64,
    /// Whether the journal turns with the rotor (a journal bearing; not a damper).
    pub spins: bool,
    /// The film centre's offset from the element's reference position [m].
    pub offset: [f64; 2],
}

/// Eccentricity ratio past which a journal is taken to be at the wall in a dynamic analysis
/// (the films hold it at 0.999).
pub const CONTACT_RATIO: f64 = 0.99;

impl Film {
    /// The eccentricity ratio of the journal whose element acts on the global DOFs `dofs`
    /// ([x_j, y_j] or [x_j, y_j, x_h, y_h]), with displacement `at(dof)`.
    pub fn eccentricity(&self, dofs: &[usize], at: impl Fn(usize) -> f64) -> f64 {
        let mut r = [at(dofs[0]), at(dofs[1])];
        if dofs.len() == 4 {
            r[0] -= at(dofs[2]);
            r[1] -= at(dofs[3]);
        }
        (r[0] - self.offset[0]).hypot(r[1] - self.offset[1]) / self.clearance
    }
}

/// Whether some film element of `elements` has its journal at the wall at displacement `q`.
pub fn film_contact(elements: &[Box<dyn LocalNonlinearity>], q: &[f64]) -> bool {
    elements.iter().any(|e| {
        e.film()
            .is_some_and(|f| f.eccentricity(e.dofs(), |d| q[d]) > CONTACT_RATIO)
    })
}

/// A forced mechanical system
/// M q'' + C q' + K q + Σ f_e(q, q̇) = Σ_k [f_c,k cos(k ω t) + f_s,k sin(k ω t)]
/// with dense symmetric M, C, K and local nonlinear elements. The excitation frequency ω
/// [rad/s] is a parameter of the analysis, not of the system.
pub trait SecondOrderSystem {
    /// Number of degrees of freedom.
    fn ndof(&self) -> usize;
    /// Mass matrix [kg].
    fn mass(&self) -> &Mat<f64>;
    /// Viscous damping matrix [N·s/m].
    fn damping(&self) -> &Mat<f64>;
    /// Stiffness matrix [N/m].
    fn stiffness(&self) -> &Mat<f64>;
    /// The local nonlinear elements.
    fn nonlinear(&self) -> &[Box<dyn LocalNonlinearity>];
    /// Harmonic forcing: `(k, cos_amplitude, sin_amplitude)` per excited harmonic k ≥ 0 of ω,
    /// amplitudes [N] per DOF.
    fn forcing(&self) -> &[HarmonicForce];
    /// Values of named scalar parameters; see [`Params`].
    fn param(&self, id: &ParamId) -> Option<f64>;
    /// Sets a named scalar parameter; returns false when the name is unknown.
    fn set_param(&mut self, id: &ParamId, value: f64) -> bool;
    /// Every parameter name the system understands (for error messages and `whirl list`).
    fn param_names(&self) -> Vec<String>;
    /// Resolves `id` once into what solvers hold and set at every evaluation (`None`: the
    /// name is unknown). The default keeps the name; systems with parsed names (matrix
    /// entries, element fields, aliases) resolve them here.
    fn resolve_param(&self, id: &ParamId) -> Option<Param> {
        self.param(id).map(|_| Param::named(id))
    }
    /// Value of a resolved parameter.
    fn param_of(&self, p: &Param) -> Option<f64> {
        self.param(&p.id)
    }
    /// Sets a resolved parameter; false when it does not apply.
    fn set_param_of(&mut self, p: &Param, value: f64) -> bool {
        self.set_param(&p.id, value)
    }

    /// Shaft angle, spin speed and acceleration at time `t` [s]: all 0 for models without
    /// rotation, (Ω t, Ω, 0) at a fixed speed, a speed profile's values during a run-up.
    fn spin(&self, _t: f64) -> Spin {
        Spin::default()
    }

    /// Brings the speed-dependent matrices to the spin at time `t` [s] when the system follows
    /// a prescribed speed history (a run-up); returns whether K or C changed (callers holding
    /// copies re-read them). Systems at a steady speed return false.
    fn follow_spin(&mut self, _t: f64) -> bool {
        false
    }

    /// Whether the speed follows a prescribed history (then the motion is not periodic).
    fn speed_profiled(&self) -> bool {
        false
    }

    /// The one sparsity pattern of M, C and K at every speed (compressed columns: column
    /// starts, row indices) when the system assembles them sparsely (FE rotors): integrators
    /// then re-read them in O(nnz) through [`SecondOrderSystem::sparse_values_into`] instead of
    /// the dense matrices. `None` for dense systems.
    fn sparse_pattern(&self) -> Option<(&[usize], &[usize])> {
        None
    }

    /// The values of M, C and K at the current speed on [`SecondOrderSystem::sparse_pattern`]
    /// into `[m, c, k]` (each nnz long); untouched by dense systems.
    fn sparse_values_into(&self, _mck: [&mut [f64]; 3]) {}

    /// Names of the coordinates when they are not the DOFs `q0`, `q1`, … (a reduced model:
    /// its kept DOFs' labels and its modal amplitudes `mode1`, …).
    fn coordinate_names(&self) -> Option<Vec<String>> {
        None
    }

    /// The excitation frequency [rad/s] the system imposes itself, when its loads turn with
    /// the rotor (an unbalance: ω = Ω); `None` when ω is the analysis's choice.
    fn synchronous_omega(&self) -> Option<f64> {
        None
    }

    /// Sum of the nonlinear element forces at displacement `q`, velocity `v` (global vectors)
    /// in `ctx`. Allocates its local buffers; solvers keep an [`ElementScratch`] and call
    /// [`ElementScratch::add_forces`] instead.
    fn nonlinear_force_into(&self, ctx: &Context, q: &[f64], v: &[f64], f: &mut [f64]) {
        f.iter_mut().for_each(|x| *x = 0.0);
        ElementScratch::for_elements(self.nonlinear()).add_forces(self.nonlinear(), ctx, q, v, f);
    }

    /// External force at time t [s] for excitation frequency ω [rad/s].
    fn external_force_into(&self, t: f64, omega: f64, f: &mut [f64]) {
        f.iter_mut().for_each(|x| *x = 0.0);
        for h in self.forcing() {
            let (sn, cs) = ((h.harmonic as f64) * omega * t).sin_cos();
            for i in 0..f.len() {
                f[i] += h.cos[i] * cs + h.sin[i] * sn;
            }
        }
    }
}

/// Local buffers for evaluating elements that act on any number of DOFs: the gathered q, q̇,
/// the local force and the row-major local Jacobians, sized once for the largest element so
/// that evaluations in inner loops never allocate.
#[derive(Clone, Debug, Default)]
pub struct ElementScratch {
    /// Local displacements [m].
    pub q: Vec<f64>,
    /// Local velocities [m/s].
    pub v: Vec<f64>,
    /// Local forces [N].
    pub f: Vec<f64>,
    /// ∂f/∂q, row-major m × m.
    pub kq: Vec<f64>,
    /// ∂f/∂q̇, row-major m × m.
    pub cq: Vec<f64>,
}

impl ElementScratch {
    /// Buffers for the largest of `elements`.
    pub fn for_elements(elements: &[Box<dyn LocalNonlinearity>]) -> Self {
        let m = elements.iter().map(|e| e.dofs().len()).max().unwrap_or(0);
        ElementScratch {
            q: vec![0.0; m],
            v: vec![0.0; m],
            f: vec![0.0; m],
            kq: vec![0.0; m * m],
            cq: vec![0.0; m * m],
        }
    }

    /// Gathers the element's local q, q̇ from `q`, `v` through `map` (global indices, or any
    /// indexing the caller uses) and zeroes its local force and Jacobians; returns m.
    pub fn gather(
        &mut self,
        map: &[usize],
        q: impl Fn(usize) -> f64,
        v: impl Fn(usize) -> f64,
    ) -> usize {
        let m = map.len();
        for (a, &i) in map.iter().enumerate() {
            self.q[a] = q(i);
            self.v[a] = v(i);
        }
        self.f[..m].iter_mut().for_each(|x| *x = 0.0);
        self.kq[..m * m].iter_mut().for_each(|x| *x = 0.0);
        self.cq[..m * m].iter_mut().for_each(|x| *x = 0.0);
        m
    }

    /// Adds every element's force at global `q`, `v` in `ctx` into `f`.
    pub fn add_forces(
        &mut self,
        elements: &[Box<dyn LocalNonlinearity>],
        ctx: &Context,
        q: &[f64],
        v: &[f64],
        f: &mut [f64],
    ) {
        for e in elements {
            let d = e.dofs();
            let m = self.gather(d, |i| q[i], |i| v[i]);
            e.add_force(ctx, &self.q[..m], &self.v[..m], &mut self.f[..m]);
            for (a, &i) in d.iter().enumerate() {
                f[i] += self.f[a];
            }
        }
    }

    /// Adds every element's ∂f/∂q into `kt` and ∂f/∂q̇ into `ct` at global `q`, `v` in `ctx`;
    /// `add(i, j, k, c)` receives each entry.
    pub fn add_jacobians(
        &mut self,
        elements: &[Box<dyn LocalNonlinearity>],
        ctx: &Context,
        q: &[f64],
        v: &[f64],
        mut add: impl FnMut(usize, usize, f64, f64),
    ) {
        for e in elements {
            let d = e.dofs();
            let m = self.gather(d, |i| q[i], |i| v[i]);
            e.add_jacobian(
                ctx,
                &self.q[..m],
                &self.v[..m],
                &mut self.kq[..m * m],
                &mut self.cq[..m * m],
            );
            for a in 0..m {
                for b in 0..m {
                    add(d[a], d[b], self.kq[a * m + b], self.cq[a * m + b]);
                }
            }
        }
    }
}

/// An explicit ordinary differential equation x' = f(t, x; p) of dimension `dim()`.
///
/// Periodically forced systems report their forcing period; autonomous ones return `None`.
/// `jacobian_into` (∂f/∂x) defaults to forward differences; models override it with the
/// analytic one, which the variational equations (monodromy, Lyapunov exponents) integrate.
/// Methods take `&mut self` so models can keep scratch buffers; parallel sweeps clone the model.
pub trait FirstOrderSystem {
    /// Dimension of the state x.
    fn dim(&self) -> usize;

    /// Writes f(t, x) into `dxdt`.
    fn rhs_into(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]);

    /// Writes ∂f/∂x at (t, x) into `jac` (`dim() × dim()`). Default: forward differences.
    fn jacobian_into(&mut self, t: f64, x: &[f64], mut jac: MatMut<'_, f64>) {
        let n = self.dim();
        let mut f0 = vec![0.0; n];
        let mut f1 = vec![0.0; n];
        let mut v = x.to_vec();
        self.rhs_into(t, x, &mut f0);
        for j in 0..n {
            let h = fd_step(x[j]);
            v[j] = x[j] + h;
            self.rhs_into(t, &v, &mut f1);
            v[j] = x[j];
            for i in 0..n {
                jac[(i, j)] = (f1[i] - f0[i]) / h;
            }
        }
    }

    /// Period [s] of the external forcing, `None` for an autonomous system.
    fn forcing_period(&self) -> Option<f64>;

    /// Whether the state `x` has a journal at its bearing's wall (film elements), which ends
    /// a time integration with `bearing_contact`.
    fn at_wall(&self, _x: &[f64]) -> bool {
        false
    }

    /// Value of a named scalar parameter (the forcing frequency is `omega` [rad/s] when forced).
    fn param(&self, id: &ParamId) -> Option<f64>;
    /// Sets a named scalar parameter; returns false when the name is unknown.
    fn set_param(&mut self, id: &ParamId, value: f64) -> bool;
    /// Every parameter name the system understands.
    fn param_names(&self) -> Vec<String>;
    /// Resolves `id` once into what solvers hold and set at every evaluation (`None`: the
    /// name is unknown). The default keeps the name; systems with parsed names (matrix
    /// entries, element fields, aliases) resolve them here.
    fn resolve_param(&self, id: &ParamId) -> Option<Param> {
        self.param(id).map(|_| Param::named(id))
    }
    /// Value of a resolved parameter.
    fn param_of(&self, p: &Param) -> Option<f64> {
        self.param(&p.id)
    }
    /// Sets a resolved parameter; false when it does not apply.
    fn set_param_of(&mut self, p: &Param, value: f64) -> bool {
        self.set_param(&p.id, value)
    }
    /// Names of the state components, e.g. `q0`, `v0` or `theta`, `theta_dot` (CSV headers).
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }
}

/// One harmonic of the excitation: f = cos[i]·cos(k ω t) + sin[i]·sin(k ω t) [N].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HarmonicForce {
    /// Harmonic index k of the excitation frequency (0 = static load).
    pub harmonic: usize,
    /// Cosine amplitudes per DOF [N].
    pub cos: Vec<f64>,
    /// Sine amplitudes per DOF [N].
    pub sin: Vec<f64>,
}

/// A named scalar parameter, e.g. `omega`, `forcing.amplitude`, `nonlinear[0].coefficient`,
/// `stiffness[0][1]`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ParamId(pub String);

impl ParamId {
    /// The excitation frequency ω [rad/s], owned by the harmonic-balance analysis.
    pub fn omega() -> Self {
        ParamId("omega".into())
    }
    /// Whether this is the excitation frequency.
    pub fn is_omega(&self) -> bool {
        self.0 == "omega"
    }
}

/// A parameter resolved once against a system ([`SecondOrderSystem::resolve_param`],
/// [`FirstOrderSystem::resolve_param`]): solvers hold it and set it at every evaluation
/// without looking its name up again.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The name it was resolved from (messages, CSV headers).
    pub id: ParamId,
    /// What it sets.
    pub target: ParamTarget,
}

/// What a resolved parameter sets.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamTarget {
    /// The excitation frequency ω [rad/s].
    Omega,
    /// The spin speed Ω [rad/s].
    Speed,
    /// The scale of the forcing.
    ForcingAmplitude,
    /// A symmetric entry (i, j) of the mass, damping or stiffness matrix.
    Matrix(MatrixPart, usize, usize),
    /// A named scalar of nonlinear element `index`.
    Element(usize, String),
    /// A named scalar of load `index` (an unbalance's `magnitude`, a harmonic load's
    /// `amplitude`, either's `phase`).
    Load(usize, String),
    /// The name itself, for systems that do not resolve theirs.
    Named,
}

/// Which matrix a [`ParamTarget::Matrix`] entry belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixPart {
    /// M.
    Mass,
    /// C.
    Damping,
    /// K.
    Stiffness,
}

impl Param {
    /// `id` kept by name.
    pub fn named(id: &ParamId) -> Self {
        Param {
            id: id.clone(),
            target: ParamTarget::Named,
        }
    }
    /// `id` resolved to `target`.
    pub fn new(id: &ParamId, target: ParamTarget) -> Self {
        Param {
            id: id.clone(),
            target,
        }
    }
    /// Whether this is the excitation frequency.
    pub fn is_omega(&self) -> bool {
        self.target == ParamTarget::Omega
            || (self.target == ParamTarget::Named && self.id.is_omega())
    }
}

impl std::fmt::Display for ParamId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Reads and writes named parameters of a system, with ω handled by the caller.
pub trait Params {
    /// Current value of `id`.
    fn get(&self, id: &ParamId) -> Option<f64>;
    /// Sets `id`; false when unknown.
    fn set(&mut self, id: &ParamId, value: f64) -> bool;
}

impl<S: SecondOrderSystem + ?Sized> Params for S {
    fn get(&self, id: &ParamId) -> Option<f64> {
        self.param(id)
    }
    fn set(&mut self, id: &ParamId, value: f64) -> bool {
        self.set_param(id, value)
    }
}

/// How a run ended. Anything but `Success` keeps the partial result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Status {
    /// Reached the end of the requested range.
    Success,
    /// Used the allowed number of steps before reaching the end.
    MaxSteps { steps: usize },
    /// The adaptive step fell below its floor at parameter value `at`.
    StepSizeTooSmall { at: f64 },
    /// The first solution could not be found; `residual` is Newton's last ‖F‖∞ when finite
    /// (JSON has no NaN, so an unknown residual is `null`).
    StartFailed { residual: Option<f64> },
    /// A non-finite value appeared at parameter (or time) `at`.
    NonFinite { at: f64 },
    /// An implicit step's (or a corrector's) Newton iteration did not converge at `at`;
    /// `residual` is its last ‖F‖∞ when finite.
    CorrectorFailed { at: f64, residual: Option<f64> },
    /// A Poincaré section was not crossed before the time limit; `at` is the time reached [s].
    SectionNotCrossed { at: f64 },
    /// Stopped on request ([`interrupt`], SIGINT in the CLI) after the point at `at`.
    Interrupted { at: f64 },
    /// A fixed time step is numerically unstable: from time `at` [s] back, step after step the
    /// state grew several-fold while the step's own error estimate was a sizeable part of it
    /// (the step resolves nothing and amplifies; a smaller `fixed_step` or error control is
    /// needed). The trajectory up to `at` is kept.
    UnstableStep { at: f64 },
    /// The branch went to infinity: the largest unknown |u_i| grew past `bound` (10⁶ × the
    /// response scale of the arclength metric) at parameter `at`, as on the asymptote of an
    /// undamped linear resonance; `norm` is that largest |u_i|. The points before are kept.
    Unbounded { at: f64, norm: f64, bound: f64 },
    /// No static equilibrium beyond speed `at` [rad/s]: the films cannot carry the load
    /// (Newton failed however small the speed step). The speeds before are kept.
    NoEquilibrium { at: f64 },
    /// A journal reached its bearing's wall (eccentricity ratio past the film's limit) at
    /// speed (or time) `at`. The points before are kept.
    BearingContact { at: f64 },
}

impl Status {
    /// A failed start with Newton's last residual norm (kept only when finite).
    pub fn start_failed(residual: f64) -> Self {
        Status::StartFailed {
            residual: residual.is_finite().then_some(residual),
        }
    }

    /// True for [`Status::Success`].
    pub fn is_success(&self) -> bool {
        matches!(self, Status::Success)
    }
    /// Short snake_case label used in summaries.
    pub fn label(&self) -> &'static str {
        match self {
            Status::Success => "success",
            Status::MaxSteps { .. } => "max_steps",
            Status::StepSizeTooSmall { .. } => "step_size_too_small",
            Status::StartFailed { .. } => "start_failed",
            Status::NonFinite { .. } => "non_finite",
            Status::CorrectorFailed { .. } => "corrector_failed",
            Status::SectionNotCrossed { .. } => "section_not_crossed",
            Status::Interrupted { .. } => "interrupted",
            Status::UnstableStep { .. } => "unstable_step",
            Status::Unbounded { .. } => "unbounded",
            Status::NoEquilibrium { .. } => "no_equilibrium",
            Status::BearingContact { .. } => "bearing_contact",
        }
    }
}

/// Work counters carried by every result.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Residual evaluations.
    pub residuals: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// LU factorisations.
    pub factorizations: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Accepted continuation steps.
    pub steps: usize,
    /// Rejected (retried) continuation steps.
    pub rejected_steps: usize,
    /// Stability (eigenvalue) evaluations.
    pub eigen_solves: usize,
}

/// Receives progress from long runs. Library code never prints; the CLI's progress bar and the
/// streaming CSV writer are observers.
pub trait Observer {
    /// A new point was accepted: its parameter value, state and stability (if known).
    fn point(&mut self, _parameter: f64, _state: &[f64], _stable: Option<bool>) {}
    /// A fraction of the run in [0, 1] is done.
    fn progress(&mut self, _fraction: f64) {}
}

/// A process-wide request to stop long runs early. The CLI raises it on SIGINT; solvers poll
/// it once per accepted point (continuation step, sweep value, integration step) and end with
/// [`Status::Interrupted`], keeping what they finished.
pub mod interrupt {
    use std::sync::atomic::{AtomicBool, Ordering};

    static REQUESTED: AtomicBool = AtomicBool::new(false);

    /// Asks every running solver to stop after its current point (async-signal-safe).
    pub fn request() {
        REQUESTED.store(true, Ordering::Relaxed);
    }
    /// Whether a stop was requested.
    pub fn requested() -> bool {
        REQUESTED.load(Ordering::Relaxed)
    }
    /// Withdraws the request (for library users running several studies in one process).
    pub fn clear() {
        REQUESTED.store(false, Ordering::Relaxed);
    }
}

/// An observer that ignores everything.
pub struct Silent;
impl Observer for Silent {}
