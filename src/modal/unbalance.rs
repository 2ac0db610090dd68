//! Steady unbalance response: for unbalances m e [kg·m] at nodes with phases φ, the
//! synchronous forces f_x + i f_y = m e Ω² e^{i(Ωt + φ)} give complex amplitudes
//! F_x = m e Ω² e^{iφ}, F_y = −i m e Ω² e^{iφ} (x = Re(X e^{iΩt})), and at every speed Ω one
//! sparse LU solve of
//!
//! (K(Ω) − Ω² M + i Ω (C(Ω) + Ω G)) Q = F
//!
//! on the rotor's sparse pattern ([`Rotor::sparse_matrices_at`]: O(nnz) per speed, no dense
//! matrix; the symbolic factorisation is computed once and reused; no inverse is formed). Only the requested nodes' responses are kept, so memory is
//! linear in the number of speeds. Reported per node: 0-peak amplitude and phase of x and y
//! (x = |X| cos(Ωt + arg X)), and the orbit's major semi-axis |F| + |B| (Friswell et al. 2010,
//! §3.7 and §5.10).

use super::modal::SCHEMA_VERSION;
use crate::fe::rotor::Dof;
use crate::fe::Rotor;
use crate::linalg::C64;
use crate::system::{SecondOrderSystem, Status};
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, Mat};
use serde::{Deserialize, Serialize};

/// An unbalance at a node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unbalance {
    /// Node index.
    pub node: usize,
    /// m e [kg·m].
    pub magnitude: f64,
    /// Phase φ [rad].
    pub phase: f64,
}

/// The response of one node at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeResponse {
    /// Node index.
    pub node: usize,
    /// 0-peak amplitude of x [m].
    pub x_amplitude: f64,
    /// Phase of x [rad].
    pub x_phase: f64,
    /// 0-peak amplitude of y [m].
    pub y_amplitude: f64,
    /// Phase of y [rad].
    pub y_phase: f64,
    /// Major semi-axis of the orbit [m].
    pub major: f64,
}

/// The responses at one speed: a CSV row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnbalancePoint {
    /// Spin speed Ω = excitation frequency [rad/s].
    pub speed: f64,
    /// One entry per requested node.
    pub responses: Vec<NodeResponse>,
}

/// The result of `kind = "unbalance_response"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnbalanceResult {
    /// Format version.
    pub schema_version: u32,
    /// `unbalance_response`.
    pub kind: String,
    /// How the run ended.
    pub status: Status,
    /// The unbalances.
    pub unbalances: Vec<Unbalance>,
    /// The nodes reported.
    pub nodes: Vec<usize>,
    /// One point per speed.
    pub points: Vec<UnbalancePoint>,
}

/// The complex force amplitudes at speed Ω.
fn force(rotor: &Rotor, unbalances: &[Unbalance], speed: f64) -> Vec<C64> {
    let mut f = vec![C64::new(0.0, 0.0); rotor.ndof()];
    for u in unbalances {
        let a = u.magnitude * speed * speed;
        let e = C64::new(u.phase.cos(), u.phase.sin()) * a;
        f[rotor.dof(u.node, Dof::X)] += e;
        f[rotor.dof(u.node, Dof::Y)] += C64::new(e.im, -e.re);
    }
    f
}

/// The steady response to `unbalances` at each of `speeds` [rad/s], at `nodes`.
pub fn unbalance_response(
    rotor: &Rotor,
    unbalances: &[Unbalance],
    speeds: &[f64],
    nodes: &[usize],
) -> UnbalanceResult {
    unbalance_response_streamed(rotor, unbalances, speeds, nodes, &mut |_| {})
}

/// [`unbalance_response`] handing each finished speed to `on_point` as it is solved (the CLI
/// streams CSV rows from it); stops with [`Status::Interrupted`] when a stop is requested.
pub fn unbalance_response_streamed(
    rotor: &Rotor,
    unbalances: &[Unbalance],
    speeds: &[f64],
    nodes: &[usize],
    on_point: &mut dyn FnMut(&UnbalancePoint),
) -> UnbalanceResult {
    let n = rotor.ndof();
    let mut result = UnbalanceResult {
        schema_version: SCHEMA_VERSION,
        kind: "unbalance_response".into(),
        status: Status::Success,
        unbalances: unbalances.to_vec(),
        nodes: nodes.to_vec(),
        points: Vec::with_capacity(speeds.len()),
    };
    // M, C(Ω), K(Ω) share one pattern at every speed: one symbolic factorisation for all, the
    // values refilled in place.
    let pattern = rotor.sparse_pattern();
    let nnz = pattern.nnz();
    let symbolic_pattern = SymbolicSparseColMat::new_checked(
        n,
        n,
        pattern.col_ptr().to_vec(),
        None,
        pattern.row_idx().to_vec(),
    );
    let mut a = SparseColMat::new(symbolic_pattern, vec![C64::new(0.0, 0.0); nnz]);
    let Ok(symbolic) = SymbolicLu::try_new(a.symbolic()) else {
        result.status = Status::NonFinite {
            at: speeds.first().copied().unwrap_or(0.0),
        };
        return result;
    };
    let (mut m, mut c, mut k) = (vec![0.0; nnz], vec![0.0; nnz], vec![0.0; nnz]);
    let mut rhs = Mat::<C64>::zeros(n, 1);
    for &speed in speeds {
        if crate::system::interrupt::requested() {
            result.status = Status::Interrupted {
                at: result.points.last().map_or(f64::NAN, |p| p.speed),
            };
            return result;
        }
        rotor.sparse_values_at(speed, [&mut m, &mut c, &mut k]);
        for (p, v) in a.val_mut().iter_mut().enumerate() {
            *v = C64::new(k[p] - speed * speed * m[p], speed * c[p]);
        }
        let lu = match Lu::try_new_with_symbolic(symbolic.clone(), a.as_ref()) {
            Ok(lu) => lu,
            Err(_) => {
                result.status = Status::NonFinite { at: speed };
                return result;
            }
        };
        let f = force(rotor, unbalances, speed);
        for i in 0..n {
            rhs[(i, 0)] = f[i];
        }
        lu.solve_in_place_with_conj(Conj::No, rhs.as_mut());
        let mut responses = Vec::with_capacity(nodes.len());
        for &node in nodes {
            let x = rhs[(rotor.dof(node, Dof::X), 0)];
            let y = rhs[(rotor.dof(node, Dof::Y), 0)];
            if !(x.re.is_finite() && x.im.is_finite() && y.re.is_finite() && y.im.is_finite()) {
                result.status = Status::NonFinite { at: speed };
                return result;
            }
            let iy = C64::new(-y.im, y.re);
            responses.push(NodeResponse {
                node,
                x_amplitude: x.norm(),
                x_phase: x.im.atan2(x.re),
                y_amplitude: y.norm(),
                y_phase: y.im.atan2(y.re),
                major: ((x + iy).norm() + (x - iy).norm()) / 2.0,
            });
        }
        let point = UnbalancePoint { speed, responses };
        on_point(&point);
        result.points.push(point);
    }
    result
}
