//! Static equilibrium of a composed model under its constant loads (gravity, static forces)
//! at each spin speed, and the linearised coefficients of its fluid-film bearings there:
//!
//! K(Ω) q + Σ_e f_e(q, 0; Ω) = f₀,
//!
//! solved by Newton's method with the elements' exact Jacobians, each speed started from the
//! last one's equilibrium. The first speed is reached from the unloaded, centred rotor by
//! raising the load (f₀ scaled by λ from 0 to 1); a speed step whose Newton iteration fails is
//! halved (down to 1/1024 of it) before the sweep ends with [`Status::NoEquilibrium`]. A
//! journal past its film's eccentricity limit ends it with [`Status::BearingContact`].
//!
//! Per film and speed: the eccentricity ratio ε, the attitude angle (between the load line
//! and the line of centres, positive in the sense of rotation), the Sommerfeld number
//! S = μ N L D / W · (R/c)² (N = Ω/2π [rev/s], W the load the film carries [N]; Hamrock et
//! al. 2004, eq. 12.56) and the eight coefficients k_ij = ∂f_i/∂q_j, c_ij = ∂f_i/∂q̇_j at the
//! equilibrium (the bearing force on the journal is −K q − C q̇ about it, ROSS's sign).

use crate::elements::short_film::ECCENTRICITY_LIMIT;
use crate::fe::rotor::Dof;
use crate::fe::{Bearing, Coefficient, Rotor};
use crate::linalg::Lu;
use crate::models::MechanicalModel;
use crate::system::{Context, ElementScratch, Film, ParamId, SecondOrderSystem, Status};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// One film at one equilibrium.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FilmPoint {
    /// Index of the element in the model's list.
    pub element: usize,
    /// ε = e/c [-].
    pub eccentricity_ratio: f64,
    /// Attitude angle [rad] (0 for a film carrying no load).
    pub attitude_angle: f64,
    /// Sommerfeld number [-] (journal bearings carrying a load; `null` otherwise).
    pub sommerfeld: Option<f64>,
    /// Radial clearance c [m].
    pub clearance: f64,
    /// Journal centre relative to the film centre, over the clearance: x/c, y/c [-].
    pub journal: [f64; 2],
    /// The load the film carries, the element's force at rest [N].
    pub load: [f64; 2],
    /// [kxx, kxy, kyx, kyy] [N/m].
    pub stiffness: [f64; 4],
    /// [cxx, cxy, cyx, cyy] [N·s/m].
    pub damping: [f64; 4],
}

/// The equilibrium at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EquilibriumPoint {
    /// Spin speed Ω [rad/s].
    pub speed: f64,
    /// The films, in element order.
    pub films: Vec<FilmPoint>,
    /// Newton iterations spent reaching it (load ramp and halved steps included).
    pub iterations: usize,
    /// max Re λ [1/s] of the rotor linearised there (`null` when not computed).
    #[serde(default)]
    pub growth: Option<f64>,
    /// |Im λ| [rad/s] of that eigenvalue: the whirl frequency at an onset.
    #[serde(default)]
    pub whirl_frequency: Option<f64>,
    /// The equilibrium displacement of every DOF [m] (not in JSON).
    #[serde(skip)]
    pub state: Vec<f64>,
}

/// Format version of [`EquilibriumResult`].
pub const SCHEMA_VERSION: u32 = 1;

/// A sweep of equilibria over speed (`kind = "bearing_equilibrium"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EquilibriumResult {
    /// Format version.
    pub schema_version: u32,
    /// `bearing_equilibrium`.
    pub kind: String,
    /// How the sweep ended; the points before a failure are kept.
    pub status: Status,
    /// One point per speed reached.
    pub points: Vec<EquilibriumPoint>,
    /// Where the equilibrium's stability changes: onsets of oil whirl (located).
    #[serde(default)]
    pub hopf: Vec<super::oil_whirl::HopfPoint>,
}

/// Newton's iteration limit per solve.
const MAX_ITERATIONS: usize = 40;
/// Converged when no DOF moves more than this fraction of the smallest clearance.
const STEP_TOLERANCE: f64 = 1e-12;
/// Most halvings of a failed speed (or load) step.
const MAX_HALVINGS: usize = 10;

/// The equilibria of `model` at `speeds` [rad/s], in order (see the module doc). A model
/// without a `speed` parameter is solved at its own speed, once per entry.
pub fn equilibria<S: SecondOrderSystem + Clone>(model: &S, speeds: &[f64]) -> EquilibriumResult {
    let mut m = model.clone();
    let handle = m.resolve_param(&ParamId("speed".into()));
    let n = m.ndof();
    let mut solver = Solver::new(&m);
    let mut q = vec![0.0; n];
    let mut points: Vec<EquilibriumPoint> = Vec::with_capacity(speeds.len());
    let mut status = Status::Success;
    for &speed in speeds {
        // The path to this speed: the load raised at the first, the speed moved after.
        let from = points.last().map_or((speed, 0.0), |p| (p.speed, 1.0));
        let mut iterations = 0;
        let mut at = |m: &mut S, (speed, lambda): (f64, f64)| {
            if let Some(h) = &handle {
                m.set_param_of(h, speed);
            }
            lambda
        };
        if let Err(last) =
            solver.follow(&mut m, &mut at, &mut q, from, (speed, 1.0), &mut iterations)
        {
            status = Status::NoEquilibrium { at: last };
            break;
        }
        let films = films(&m, &q, speed);
        if films
            .iter()
            .any(|f| f.eccentricity_ratio > ECCENTRICITY_LIMIT)
        {
            status = Status::BearingContact { at: speed };
            break;
        }
        points.push(EquilibriumPoint {
            speed,
            films,
            iterations,
            growth: None,
            whirl_frequency: None,
            state: q.clone(),
        });
    }
    EquilibriumResult {
        schema_version: SCHEMA_VERSION,
        kind: "bearing_equilibrium".into(),
        status,
        points,
        hopf: Vec::new(),
    }
}

/// The equilibrium at `speed` continued from the equilibrium `from` of `model` (`None` when
/// Newton fails on the way).
pub fn continued<S: SecondOrderSystem + Clone>(
    model: &S,
    from: &EquilibriumPoint,
    speed: f64,
) -> Option<EquilibriumPoint> {
    let mut m = model.clone();
    let handle = m.resolve_param(&ParamId("speed".into()))?;
    let mut solver = Solver::new(&m);
    let mut q = from.state.clone();
    let mut iterations = 0;
    let mut at = |m: &mut S, (speed, lambda): (f64, f64)| {
        m.set_param_of(&handle, speed);
        lambda
    };
    solver
        .follow(
            &mut m,
            &mut at,
            &mut q,
            (from.speed, 1.0),
            (speed, 1.0),
            &mut iterations,
        )
        .ok()?;
    Some(EquilibriumPoint {
        speed,
        films: films(&m, &q, speed),
        iterations,
        growth: None,
        whirl_frequency: None,
        state: q,
    })
}

/// The static equilibrium of `system` as it stands (its speed and parameters), reached from
/// the unloaded state by raising the constant loads; `None` when Newton fails on the way.
/// Harmonic balance starts from it on fluid films.
pub fn static_equilibrium<S: SecondOrderSystem + ?Sized>(system: &mut S) -> Option<Vec<f64>> {
    let mut q = vec![0.0; system.ndof()];
    let mut solver = Solver::new(system);
    let mut iterations = 0;
    let mut at = |_: &mut S, (_, lambda): (f64, f64)| lambda;
    solver
        .follow(
            system,
            &mut at,
            &mut q,
            (0.0, 0.0),
            (0.0, 1.0),
            &mut iterations,
        )
        .ok()
        .map(|()| q)
}

/// Whether `model` has a fluid-film element.
pub fn has_films<S: SecondOrderSystem + ?Sized>(model: &S) -> bool {
    model.nonlinear().iter().any(|e| e.film().is_some())
}

/// The films of `model` (a rotor's composed model) as linear bearings of `rotor` whose
/// coefficients are tables over the speeds `result` reached (PCHIP between them, the end
/// values beyond; one speed: constants). A film between two nodes is a bearing between them.
pub fn linearised_bearings(
    model: &MechanicalModel,
    rotor: &Rotor,
    result: &EquilibriumResult,
) -> Vec<Bearing> {
    let node_of = |x: usize| {
        let x = model.physical_dof(x)?;
        (0..rotor.nodes()).find(|&n| rotor.dof(n, Dof::X) == x)
    };
    let speeds: Vec<f64> = result.points.iter().map(|p| p.speed).collect();
    let mut out = Vec::new();
    for (slot, (index, e)) in model
        .nonlinear()
        .iter()
        .enumerate()
        .filter(|(_, e)| e.film().is_some())
        .enumerate()
    {
        let dofs = e.dofs();
        let Some(node) = node_of(dofs[0]) else {
            continue;
        };
        let to_node = if dofs.len() == 4 {
            node_of(dofs[2])
        } else {
            None
        };
        let column = |f: &dyn Fn(&FilmPoint) -> f64| {
            Coefficient::Pchip(
                result
                    .points
                    .iter()
                    .map(|p| {
                        let film = &p.films[slot];
                        debug_assert_eq!(film.element, index);
                        f(film)
                    })
                    .collect(),
            )
        };
        out.push(Bearing {
            node,
            to_node,
            speeds: speeds.clone(),
            stiffness: std::array::from_fn(|i| column(&|f| f.stiffness[i])),
            damping: std::array::from_fn(|i| column(&|f| f.damping[i])),
        });
    }
    out
}

/// Newton's workspace for one model size.
struct Solver {
    lu: Lu,
    r: Vec<f64>,
    load: Vec<f64>,
    /// q̇ = 0 at every DOF.
    zero: Vec<f64>,
    elements: ElementScratch,
    scale: f64,
}

impl Solver {
    fn new<S: SecondOrderSystem + ?Sized>(m: &S) -> Self {
        let n = m.ndof();
        let scale = m
            .nonlinear()
            .iter()
            .filter_map(|e| e.film())
            .map(|f| f.clearance)
            .fold(f64::INFINITY, f64::min);
        Solver {
            lu: Lu::new(n),
            r: vec![0.0; n],
            load: vec![0.0; n],
            zero: vec![0.0; n],
            elements: ElementScratch::for_elements(m.nonlinear()),
            scale: if scale.is_finite() { scale } else { 1.0 },
        }
    }

    /// Moves the equilibrium `q` from (speed, load factor) `from` to `to` in steps halved
    /// on failure, `at` setting the model at a point of the path and returning its load
    /// factor; `Err(speed)` with the last speed reached when a step fails after
    /// [`MAX_HALVINGS`] halvings (`q` is then that equilibrium and the model set there).
    fn follow<S: SecondOrderSystem + ?Sized>(
        &mut self,
        m: &mut S,
        at: &mut dyn FnMut(&mut S, (f64, f64)) -> f64,
        q: &mut [f64],
        from: (f64, f64),
        to: (f64, f64),
        iterations: &mut usize,
    ) -> Result<(), f64> {
        let (mut done, mut step, mut halvings) = (0.0f64, 1.0f64, 0);
        let point = |s: f64| (from.0 + s * (to.0 - from.0), from.1 + s * (to.1 - from.1));
        let mut trial = q.to_vec();
        while done < 1.0 {
            let s = (done + step).min(1.0);
            trial.copy_from_slice(q);
            let lambda = at(m, point(s));
            if self.solve(m, &mut trial, lambda, iterations) {
                q.copy_from_slice(&trial);
                done = s;
                step *= 2.0;
            } else {
                halvings += 1;
                if halvings > MAX_HALVINGS {
                    at(m, point(done));
                    return Err(point(done).0);
                }
                step *= 0.5;
            }
        }
        Ok(())
    }

    /// Newton at load factor λ from `q`, the model as set; true when converged with every
    /// film inside its clearance.
    fn solve<S: SecondOrderSystem + ?Sized>(
        &mut self,
        m: &S,
        q: &mut [f64],
        lambda: f64,
        iterations: &mut usize,
    ) -> bool {
        let n = q.len();
        self.load.iter_mut().for_each(|v| *v = 0.0);
        for h in m.forcing().iter().filter(|h| h.harmonic == 0) {
            for (l, c) in self.load.iter_mut().zip(&h.cos) {
                *l += lambda * c;
            }
        }
        let ctx = Context::of(m, 0.0, 0.0);
        for _ in 0..MAX_ITERATIONS {
            *iterations += 1;
            // r = K q + Σ f_e − λ f₀; J = K + Σ ∂f_e/∂q (at rest: q̇ = 0).
            let k = m.stiffness();
            for i in 0..n {
                let mut s = -self.load[i];
                for j in 0..n {
                    s += k[(i, j)] * q[j];
                }
                self.r[i] = s;
            }
            let zero = &self.zero;
            self.elements
                .add_forces(m.nonlinear(), &ctx, q, zero, &mut self.r);
            let mut jac = self.lu.storage_mut();
            jac.copy_from(k);
            self.elements
                .add_jacobians(m.nonlinear(), &ctx, q, zero, |i, j, kq, _| {
                    jac[(i, j)] += kq
                });
            if !self.r.iter().all(|v| v.is_finite()) {
                return false;
            }
            self.lu.factor_stored();
            self.lu.solve_in_place(&mut self.r);
            let step = crate::linalg::norm_inf(&self.r);
            if !step.is_finite() {
                return false;
            }
            // Damped near the wall: no journal goes more than half its way to it.
            let mut alpha = 1.0;
            while alpha > 1e-6 && !within_half_way(m, q, &self.r, alpha) {
                alpha *= 0.5;
            }
            for (qi, di) in q.iter_mut().zip(&self.r) {
                *qi -= alpha * di;
            }
            if alpha == 1.0 && step <= STEP_TOLERANCE * self.scale {
                return true;
            }
        }
        false
    }
}

/// Whether every film's journal at q − α Δ has gone at most half its way from q to the
/// wall.
fn within_half_way<S: SecondOrderSystem + ?Sized>(
    m: &S,
    q: &[f64],
    delta: &[f64],
    alpha: f64,
) -> bool {
    m.nonlinear().iter().all(|e| {
        let Some(f) = e.film() else { return true };
        let dofs = e.dofs();
        let before = relative(dofs, |i| q[i], &f).0;
        let after = relative(dofs, |i| q[i] - alpha * delta[i], &f).0;
        after <= before + 0.5 * (f.clearance - before)
    })
}

/// The size [m] and components of the journal's displacement from its film's centre, the
/// DOF values read through `q`.
fn relative(dofs: &[usize], q: impl Fn(usize) -> f64, f: &Film) -> (f64, [f64; 2]) {
    let mut d = [q(dofs[0]) - f.offset[0], q(dofs[1]) - f.offset[1]];
    if dofs.len() == 4 {
        d[0] -= q(dofs[2]);
        d[1] -= q(dofs[3]);
    }
    (d[0].hypot(d[1]), d)
}

/// The films of `m` at the equilibrium `q`, speed `speed`.
fn films<S: SecondOrderSystem + ?Sized>(m: &S, q: &[f64], speed: f64) -> Vec<FilmPoint> {
    let ctx = Context::of(m, 0.0, 0.0);
    let mut out = Vec::new();
    for (index, e) in m.nonlinear().iter().enumerate() {
        let Some(film) = e.film() else { continue };
        let dofs = e.dofs();
        let l = dofs.len();
        let local: Vec<f64> = dofs.iter().map(|&d| q[d]).collect();
        let zero = vec![0.0; l];
        let mut f = vec![0.0; l];
        e.add_force(&ctx, &local, &zero, &mut f);
        let (mut kq, mut cq) = (vec![0.0; l * l], vec![0.0; l * l]);
        e.add_jacobian(&ctx, &local, &zero, &mut kq, &mut cq);
        let (e_abs, d) = relative(dofs, |i| q[i], &film);
        let c = film.clearance;
        let w = f[0].hypot(f[1]);
        let attitude = if w > 0.0 && e_abs > 0.0 {
            let turn = d[1].atan2(d[0]) - f[1].atan2(f[0]);
            (turn + 3.0 * PI).rem_euclid(TAU) - PI
        } else {
            0.0
        };
        let sommerfeld = (film.spins && w > 0.0).then(|| {
            let revs = speed.abs() / TAU;
            film.viscosity * revs * film.length * 2.0 * film.radius / w * (film.radius / c).powi(2)
        });
        out.push(FilmPoint {
            element: index,
            eccentricity_ratio: e_abs / c,
            clearance: c,
            attitude_angle: attitude * speed.signum(),
            sommerfeld,
            journal: [d[0] / c, d[1] / c],
            load: [f[0], f[1]],
            stiffness: [kq[0], kq[1], kq[l], kq[l + 1]],
            damping: [cq[0], cq[1], cq[l], cq[l + 1]],
        });
    }
    out
}
