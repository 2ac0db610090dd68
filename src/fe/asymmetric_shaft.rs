//! The asymmetric shaft: dissimilar principal second moments I₁ ≠ I₂, written in the frame
//! rotating with the shaft, where its stiffness is constant (Choi, Pierre & Ulsoy, *Consistent
//! modeling of rotating Timoshenko shafts subject to axial loads*, J. Vib. Acoust. 114, 1992).
//!
//! With axisymmetric inertia (M and G commute with the rotation generator J), isotropic
//! bearings (K_b, C_b = a I + b J per node) and q_f = R(Ωt) q_r, the rotating-frame equations
//! are, exactly,
//!
//! M q̈ + (C_b + η K_s + Ω(2 M J + G)) q̇ + (K_s + P K_g + K_b − Ω² M + Ω C_b J + Ω² G J) q = 0,
//!
//! with K_s the shaft's rotating-frame bending stiffness (I₁ in the x_r–z plane, I₂ in the
//! y_r–z plane), K_g the geometric stiffness per unit axial force P [N] (tension positive) and
//! η the viscous internal damping (already in the rotating frame: no circulatory term). The
//! section's inertia is that of the circular envelope (`outer_diameter`, `inner_diameter`);
//! only the stiffness is asymmetric. Time-invariant, so stability is an eigenvalue problem:
//! the undamped shaft is unstable between the two critical speeds of each mode pair.

use super::assembly::{Sink, Triplets};
use super::bearing::Bearing;
use super::disk::Disk;
use super::rotor::{Rotor, RotorError};
use super::shaft::{Mat8, ShaftElement, XZ, YZ};
use crate::system::SecondOrderSystem;
use faer::Mat;
use std::sync::OnceLock;

/// DOFs per node: the asymmetric shaft is lateral only (`[x, y, θx, θy]`; its base rotor is
/// assembled with `DofSet::Lateral`).
const DOFS_PER_NODE: usize = 4;

/// A shaft element with principal second moments `[I₁, I₂]` [m⁴] in the rotating frame.
#[derive(Clone, Debug, PartialEq)]
pub struct AsymmetricShaftElement {
    /// Geometry (for the inertia), material, effects, internal damping.
    pub shaft: ShaftElement,
    /// `[I₁, I₂]` [m⁴]: about the rotating y_r axis (x_r–z bending) and the x_r axis.
    pub second_moments: [f64; 2],
}

impl AsymmetricShaftElement {
    /// Rotating-frame bending stiffness: I₁ in the x_r–z plane, I₂ in the y_r–z plane.
    pub fn stiffness(&self) -> Mat8 {
        let mut out = Mat8::zeros();
        for (plane, i) in [(XZ, self.second_moments[0]), (YZ, self.second_moments[1])] {
            let p = self.shaft.plane_stiffness_for(i);
            for (a, &(r, sr)) in plane.iter().enumerate() {
                for (b, &(c, sc)) in plane.iter().enumerate() {
                    out[(r, c)] += sr * sc * p[(a, b)];
                }
            }
        }
        out
    }
}

/// A rotor with asymmetric shaft elements, in the rotating frame.
///
/// Like [`Rotor`], it keeps its shaft matrices as triplets (O(nnz) memory) and makes dense
/// copies only when [`AsymmetricRotor::matrices`] is first called: a study resolves this form
/// for every rotor (`stability_map` may be among its analyses), so building it must not cost
/// n² memory on a rotor that never uses it.
#[derive(Clone, Debug)]
pub struct AsymmetricRotor {
    /// The axisymmetric part (inertia, gyroscopic, bearings), assembled as usual.
    pub base: Rotor,
    shaft: ShaftParts<Triplets>,
    /// Dense copies of `shaft`, made on the first call of [`AsymmetricRotor::matrices`].
    dense: OnceLock<ShaftParts<Mat<f64>>>,
}

/// The rotating-frame shaft matrices in one storage.
#[derive(Clone, Debug)]
struct ShaftParts<S> {
    /// Asymmetric bending stiffness K_s.
    stiffness: S,
    /// Geometric stiffness per unit axial force K_g.
    geometric_unit: S,
    /// Internal damping η K_s.
    internal: S,
    /// The isotropic bending stiffness the base rotor carries (replaced by K_s).
    base_stiffness: S,
}

/// Why an asymmetric rotor cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AsymmetricRotorError {
    /// As for any rotor.
    #[error(transparent)]
    Rotor(#[from] RotorError),
    /// A bearing is not invariant under rotation.
    #[error("bearing {0} is not isotropic (need kxx = kyy, kxy = −kyx, the same for c, constant in speed) as the rotating frame requires")]
    Anisotropic(usize),
}

impl AsymmetricRotor {
    /// Element e joins nodes e and e + 1.
    pub fn new(
        elements: Vec<AsymmetricShaftElement>,
        disks: Vec<Disk>,
        bearings: Vec<Bearing>,
    ) -> Result<Self, AsymmetricRotorError> {
        for (i, b) in bearings.iter().enumerate() {
            let (k, c) = (b.stiffness_at(0.0), b.damping_at(0.0));
            let iso = |m: [[f64; 2]; 2]| {
                let s = m
                    .iter()
                    .flatten()
                    .fold(0.0f64, |a, v| a.max(v.abs()))
                    .max(1e-300);
                (m[0][0] - m[1][1]).abs() <= 1e-12 * s && (m[0][1] + m[1][0]).abs() <= 1e-12 * s
            };
            if !iso(k) || !iso(c) || b.speed_dependent() {
                return Err(AsymmetricRotorError::Anisotropic(i));
            }
        }
        let base_elements: Vec<ShaftElement> = elements
            .iter()
            .map(|e| ShaftElement {
                axial_force: 0.0,
                internal_damping: 0.0,
                ..e.shaft.clone()
            })
            .collect();
        let base = Rotor::new(base_elements, disks, bearings)?;
        let n = base.ndof();
        let mut ks = Triplets::new(n);
        let mut kg = Triplets::new(n);
        let mut ci = Triplets::new(n);
        for (e, el) in elements.iter().enumerate() {
            let k = el.stiffness();
            let unit = ShaftElement {
                axial_force: 1.0,
                ..el.shaft.clone()
            };
            let g = unit.geometric_stiffness();
            let o = DOFS_PER_NODE * e;
            for i in 0..8 {
                for j in 0..8 {
                    ks.add(o + i, o + j, k[(i, j)]);
                    kg.add(o + i, o + j, g[(i, j)]);
                    ci.add(o + i, o + j, el.shaft.internal_damping * k[(i, j)]);
                }
            }
        }
        let mut k_iso = Triplets::new(n);
        for (e, el) in base.elements() {
            let s = el.stiffness();
            let o = DOFS_PER_NODE * e;
            for i in 0..8 {
                for j in 0..8 {
                    k_iso.add(o + i, o + j, s[(i, j)]);
                }
            }
        }
        Ok(AsymmetricRotor {
            base,
            shaft: ShaftParts {
                stiffness: ks,
                geometric_unit: kg,
                internal: ci,
                base_stiffness: k_iso,
            },
            dense: OnceLock::new(),
        })
    }

    /// The dense shaft matrices, made on first use.
    fn dense(&self) -> &ShaftParts<Mat<f64>> {
        self.dense.get_or_init(|| ShaftParts {
            stiffness: self.shaft.stiffness.to_dense(),
            geometric_unit: self.shaft.geometric_unit.to_dense(),
            internal: self.shaft.internal.to_dense(),
            base_stiffness: self.shaft.base_stiffness.to_dense(),
        })
    }

    /// Whether the dense shaft matrices have been made (only [`AsymmetricRotor::matrices`]
    /// makes them).
    pub fn has_dense_matrices(&self) -> bool {
        self.dense.get().is_some() || self.base.has_dense_matrices()
    }

    /// The rotation generator J (x' = −y, y' = x, θx' = −θy, θy' = θx at every node) applied
    /// on the right of `a`: (a J)[i, j].
    fn times_j(a: &Mat<f64>) -> Mat<f64> {
        let n = a.ncols();
        Mat::from_fn(a.nrows(), n, |i, j| {
            // (aJ)[i, j] = Σ_k a[i, k] J[k, j]; J[y, x] = 1, J[x, y] = −1, J[θy, θx] = 1,
            // J[θx, θy] = −1.
            let (node, d) = (j / DOFS_PER_NODE, j % DOFS_PER_NODE);
            let o = DOFS_PER_NODE * node;
            match d {
                0 => a[(i, o + 1)],
                1 => -a[(i, o)],
                2 => a[(i, o + 3)],
                _ => -a[(i, o + 2)],
            }
        })
    }

    /// Rotating-frame damping and stiffness at spin speed Ω [rad/s] and axial force P [N].
    pub fn matrices(&self, speed: f64, axial_force: f64) -> (Mat<f64>, Mat<f64>) {
        let (cb, kb) = self.base.matrices_at(0.0); // bearings only (no speed terms at Ω = 0)
        let n = self.base.ndof();
        let m = self.base.mass();
        let g = self.base.gyroscopic();
        let mj = Self::times_j(m);
        let gj = Self::times_j(g);
        let cbj = Self::times_j(&cb);
        // `kb` holds the bearings and the base rotor's isotropic bending stiffness; the latter is
        // replaced by the asymmetric one.
        let shaft = self.dense();
        let k_shaft_iso = &shaft.base_stiffness;
        let c = Mat::from_fn(n, n, |i, j| {
            cb[(i, j)] + shaft.internal[(i, j)] + speed * (2.0 * mj[(i, j)] + g[(i, j)])
        });
        let k = Mat::from_fn(n, n, |i, j| {
            kb[(i, j)] - k_shaft_iso[(i, j)]
                + shaft.stiffness[(i, j)]
                + axial_force * shaft.geometric_unit[(i, j)]
                - speed * speed * m[(i, j)]
                + speed * cbj[(i, j)]
                + speed * speed * gj[(i, j)]
        });
        (c, k)
    }
}
