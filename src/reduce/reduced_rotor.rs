//! A finite-element rotor reduced on a basis T (q ≈ T p), each speed-independent part
//! projected on its own so that the speed dependence stays exact:
//!
//! M_r = TᵀMT,  C_r(Ω) = Tᵀ(C_i + Ω G)T + Σ D_bᵀ C_b(Ω) D_b,
//! K_r(Ω) = Tᵀ(K₀ + Ω K_c)T + Σ D_bᵀ K_b(Ω) D_b,
//!
//! D_b the rows of T that give bearing b's relative displacement (its node's x, y minus its
//! second node's, or its z for an axial bearing). The basis is built once, from M and the
//! symmetric part of K(Ω_ref) at a reference speed; the reduced model is then a structure
//! like any other, with [`ReducedRotor::expand`] mapping back to every physical DOF.

use super::basis::{craig_bampton, modal_truncation, Basis, Method, ReduceError};
use crate::fe::rotor::{Dof, RotorPart};
use crate::fe::{AxialBearing, Bearing, Rotor, Triplets};
use crate::system::SecondOrderSystem;
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

/// A rotor on a reduction basis.
#[derive(Clone, Debug)]
pub struct ReducedRotor {
    method: Method,
    basis: Basis,
    /// Labels of the reduced coordinates: the boundary DOFs' own, then `mode1`, `mode2`, ….
    labels: Vec<String>,
    /// Labels of the physical DOFs.
    physical: Vec<String>,
    mass: Mat<f64>,
    /// The speed-independent stiffness: the shaft's K₀ and the constant bearings'.
    stiffness0: Mat<f64>,
    gyroscopic: Mat<f64>,
    /// The speed-independent damping: the stationary C₀ and the constant bearings'.
    damping0: Mat<f64>,
    circulatory: Mat<f64>,
    /// The speed-dependent bearings (tables), with the rows D of their relative motion.
    bearings: Vec<(Bearing, Mat<f64>)>,
    axial: Vec<(AxialBearing, Mat<f64>)>,
    speed: f64,
    damping_now: Mat<f64>,
    stiffness_now: Mat<f64>,
}

impl ReducedRotor {
    /// Reduces `rotor` by `method` with `modes` modes, keeping `boundary` (physical DOF
    /// indices, ignored by modal truncation), the basis built at `reference_speed` [rad/s].
    pub fn new(
        rotor: &Rotor,
        method: Method,
        boundary: &[usize],
        modes: usize,
        reference_speed: f64,
    ) -> Result<Self, ReduceError> {
        let n = rotor.ndof();
        let full = rotor.sparse_matrices_at(reference_speed);
        // The basis sees the symmetric part of K(Ω_ref) (cross-coupled and circulatory terms
        // are projected exactly afterwards).
        let mut sym = Vec::new();
        let (s, v) = full.stiffness.parts();
        for c in 0..n {
            for p in s.col_ptr()[c]..s.col_ptr()[c + 1] {
                let r = s.row_idx()[p];
                sym.push(Triplet::new(r, c, 0.5 * v[p]));
                sym.push(Triplet::new(c, r, 0.5 * v[p]));
            }
        }
        let k_sym = SparseColMat::try_new_from_triplets(n, n, &sym).expect("indices in range");
        let basis = match method {
            Method::CraigBampton => {
                craig_bampton(k_sym.as_ref(), full.mass.as_ref(), boundary, modes)?
            }
            Method::Guyan => craig_bampton(k_sym.as_ref(), full.mass.as_ref(), boundary, 0)?,
            Method::ModalTruncation => modal_truncation(k_sym.as_ref(), full.mass.as_ref(), modes)?,
        };
        Ok(Self::on_basis(rotor, method, basis))
    }

    /// Projects `rotor` on `basis`.
    pub fn on_basis(rotor: &Rotor, method: Method, basis: Basis) -> Self {
        let t = &basis.transform;
        let r = t.ncols();
        let physical = rotor.dof_labels();
        let mut labels: Vec<String> = basis
            .boundary
            .iter()
            .map(|&b| physical[b].clone())
            .collect();
        labels.extend((labels.len()..r).map(|m| format!("mode{}", m + 1 - basis.boundary.len())));
        let project = |p: RotorPart| project(rotor.part(p), t);
        let rows = |dofs: &[(usize, f64)]| -> Vec<f64> {
            (0..r)
                .map(|j| dofs.iter().map(|&(q, s)| s * t[(q, j)]).sum())
                .collect()
        };
        let bearings: Vec<(Bearing, Mat<f64>)> = rotor
            .bearings()
            .iter()
            .map(|b| {
                let d: Vec<Vec<f64>> = [Dof::X, Dof::Y]
                    .iter()
                    .map(|&dof| {
                        let mut at = vec![(rotor.dof(b.node, dof), 1.0)];
                        if let Some(o) = b.to_node {
                            at.push((rotor.dof(o, dof), -1.0));
                        }
                        rows(&at)
                    })
                    .collect();
                (b.clone(), Mat::from_fn(2, r, |i, j| d[i][j]))
            })
            .collect();
        let axial: Vec<(AxialBearing, Mat<f64>)> = rotor
            .axial_bearings()
            .iter()
            .map(|b| {
                let mut at = vec![(rotor.dof(b.node, Dof::Z), 1.0)];
                if let Some(o) = b.to_node {
                    at.push((rotor.dof(o, Dof::Z), -1.0));
                }
                (b.clone(), Mat::from_fn(1, r, |_, j| rows(&at)[j]))
            })
            .collect();
        // Constant bearings are folded into the speed-independent parts once.
        let (mut stiffness0, mut damping0) = (
            project(RotorPart::Stiffness),
            project(RotorPart::InternalDamping),
        );
        let (bearings, fixed): (Vec<_>, Vec<_>) =
            bearings.into_iter().partition(|(b, _)| b.speed_dependent());
        for (b, d) in &fixed {
            add_projected(&mut stiffness0, d, &b.stiffness_at(0.0));
            add_projected(&mut damping0, d, &b.damping_at(0.0));
        }
        let (axial, fixed): (Vec<_>, Vec<_>) =
            axial.into_iter().partition(|(b, _)| b.speed_dependent());
        for (b, d) in &fixed {
            let (kz, cz) = b.at(0.0);
            add_projected(&mut stiffness0, d, &[[kz]]);
            add_projected(&mut damping0, d, &[[cz]]);
        }
        let mut out = ReducedRotor {
            method,
            labels,
            physical,
            mass: project(RotorPart::Mass),
            stiffness0,
            gyroscopic: project(RotorPart::Gyroscopic),
            damping0,
            circulatory: project(RotorPart::Circulatory),
            bearings,
            axial,
            speed: f64::NAN,
            damping_now: Mat::zeros(r, r),
            stiffness_now: Mat::zeros(r, r),
            basis,
        };
        out.set_speed(rotor.speed());
        out
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The basis (T, boundary, modal frequencies).
    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    /// Number of reduced coordinates.
    pub fn ndof(&self) -> usize {
        self.labels.len()
    }

    /// Number of physical DOFs.
    pub fn physical_ndof(&self) -> usize {
        self.physical.len()
    }

    /// Labels of the reduced coordinates (boundary DOFs by their physical label, then
    /// `mode1`, …).
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// Labels of the physical DOFs.
    pub fn physical_labels(&self) -> &[String] {
        &self.physical
    }

    /// The reduced coordinate that is physical DOF `dof` (`None`: not kept).
    pub fn coordinate_of(&self, dof: usize) -> Option<usize> {
        self.basis.boundary.iter().position(|&b| b == dof)
    }

    /// M_r [kg].
    pub fn mass(&self) -> &Mat<f64> {
        &self.mass
    }

    /// C_r(Ω) at the current speed [N·s/m].
    pub fn damping(&self) -> &Mat<f64> {
        &self.damping_now
    }

    /// K_r(Ω) at the current speed [N/m].
    pub fn stiffness(&self) -> &Mat<f64> {
        &self.stiffness_now
    }

    /// The current speed Ω [rad/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Sets Ω [rad/s]: C_r(Ω) and K_r(Ω) are reassembled from the projected parts.
    pub fn set_speed(&mut self, speed: f64) {
        if speed == self.speed {
            return;
        }
        self.speed = speed;
        let r = self.ndof();
        for j in 0..r {
            for i in 0..r {
                self.damping_now[(i, j)] = self.damping0[(i, j)] + speed * self.gyroscopic[(i, j)];
                self.stiffness_now[(i, j)] =
                    self.stiffness0[(i, j)] + speed * self.circulatory[(i, j)];
            }
        }
        let (c, k) = (&mut self.damping_now, &mut self.stiffness_now);
        for (b, d) in &self.bearings {
            add_projected(k, d, &b.stiffness_at(speed));
            add_projected(c, d, &b.damping_at(speed));
        }
        for (b, d) in &self.axial {
            let (kz, cz) = b.at(speed);
            add_projected(k, d, &[[kz]]);
            add_projected(c, d, &[[cz]]);
        }
    }

    /// The physical displacements q = T p into `q`.
    pub fn expand(&self, p: &[f64], q: &mut [f64]) {
        let t = &self.basis.transform;
        for (i, qi) in q.iter_mut().enumerate() {
            *qi = (0..p.len()).map(|j| t[(i, j)] * p[j]).sum();
        }
    }

    /// The generalised forces Tᵀ f of physical forces `f` into `out`.
    pub fn project_force(&self, f: &[f64], out: &mut [f64]) {
        let t = &self.basis.transform;
        for (j, o) in out.iter_mut().enumerate() {
            *o = f.iter().enumerate().map(|(i, fi)| t[(i, j)] * fi).sum();
        }
    }
}

/// Tᵀ A T of a matrix given as triplets (duplicates summed), in O(nnz·r + n·r²).
fn project(a: &Triplets, t: &Mat<f64>) -> Mat<f64> {
    let (n, r) = (t.nrows(), t.ncols());
    let mut at = Mat::<f64>::zeros(n, r);
    for e in a.entries() {
        for j in 0..r {
            at[(e.row, j)] += e.val * t[(e.col, j)];
        }
    }
    let p = t.transpose() * at;
    Mat::from_fn(r, r, |i, j| p[(i, j)])
}

/// a += Dᵀ B D for the p × r rows D of an element's relative motion and its p × p
/// coefficients B.
fn add_projected<const P: usize>(a: &mut Mat<f64>, d: &Mat<f64>, b: &[[f64; P]; P]) {
    let r = a.nrows();
    for (e, be) in b.iter().enumerate() {
        for (f, &v) in be.iter().enumerate() {
            if v == 0.0 {
                continue;
            }
            for j in 0..r {
                let dj = v * d[(f, j)];
                if dj == 0.0 {
                    continue;
                }
                for i in 0..r {
                    a[(i, j)] += d[(e, i)] * dj;
                }
            }
        }
    }
}
