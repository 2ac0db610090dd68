//! Assembly of shaft elements, disks and bearings into global matrices over the DOF map
//! `node{i}.{x, y, theta_x, theta_y}` (lateral, the default) or, with
//! [`DofSet::LateralAxialTorsional`], `node{i}.{x, y, theta_x, theta_y, z, theta_z}`, and the
//! assembled rotor as a [`SecondOrderSystem`] with the spin speed `speed` [rad/s] as its
//! parameter:
//!
//! M q̈ + (C_b(Ω) + C_i + C_p + Ω G) q̇ + (K + K_geo + K_b(Ω) + Ω K_c) q = f(t),
//!
//! with C_i the internal damping's fixed-frame part and C_p = Σ (α M_e + β K_e) the shafts'
//! stationary proportional damping.
//!
//! The axial (z) and torsional (θz) DOFs are uncoupled from the lateral ones and from each
//! other in this linear model (as in ROSS 3.0.0): no gyroscopic, bearing cross or torque
//! terms join them, so each mode is lateral, axial or torsional.

use super::assembly::{Pattern, Sink, SparseMatrices, Triplets};
use super::bearing::{AxialBearing, Bearing};
use super::disk::Disk;
use super::shaft::{Mat2, Mat8, ShaftElement};
use crate::system::{
    HarmonicForce, LocalNonlinearity, Param, ParamId, ParamTarget, SecondOrderSystem,
};
use faer::Mat;
use std::sync::OnceLock;

/// Names of the DOFs of a node, in order ([`DofSet::LateralAxialTorsional`] uses all six,
/// [`DofSet::Lateral`] the first four).
pub const DOF_NAMES: [&str; 6] = ["x", "y", "theta_x", "theta_y", "z", "theta_z"];

/// Which DOFs each node carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DofSet {
    /// `[x, y, θx, θy]`: bending in two planes.
    #[default]
    Lateral,
    /// `[x, y, θx, θy, z, θz]`: bending plus the axial displacement z [m] and the twist θz
    /// [rad] (ROSS's 6 DOF per node, in whirl's order: lateral first).
    LateralAxialTorsional,
}

impl DofSet {
    /// DOFs per node: 4 or 6.
    pub fn per_node(&self) -> usize {
        match self {
            DofSet::Lateral => 4,
            DofSet::LateralAxialTorsional => 6,
        }
    }

    /// The study-file name: `lateral` or `lateral_axial_torsional`.
    pub fn label(&self) -> &'static str {
        match self {
            DofSet::Lateral => "lateral",
            DofSet::LateralAxialTorsional => "lateral_axial_torsional",
        }
    }
}

/// One DOF of a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Lateral displacement x [m].
    X,
    /// Lateral displacement y [m].
    Y,
    /// Rotation θx about x [rad].
    ThetaX,
    /// Rotation θy about y [rad].
    ThetaY,
    /// Axial displacement z [m] ([`DofSet::LateralAxialTorsional`] only).
    Z,
    /// Twist θz about the shaft axis [rad] ([`DofSet::LateralAxialTorsional`] only).
    ThetaZ,
}

impl Dof {
    /// Position within the node: x 0, y 1, θx 2, θy 3, z 4, θz 5.
    pub fn offset(&self) -> usize {
        match self {
            Dof::X => 0,
            Dof::Y => 1,
            Dof::ThetaX => 2,
            Dof::ThetaY => 3,
            Dof::Z => 4,
            Dof::ThetaZ => 5,
        }
    }
}

/// Why a rotor cannot be assembled.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RotorError {
    /// A disk or bearing names a node the shaft does not have.
    #[error("{what} {index} is at node {node}, but the shaft has nodes 0..={last}")]
    UnknownNode {
        what: &'static str,
        index: usize,
        node: usize,
        last: usize,
    },
    /// No shaft elements.
    #[error("a rotor needs at least one shaft element")]
    Empty,
    /// No element starts at a node before the last one.
    #[error("no shaft element joins node {node} to node {}", node + 1)]
    Gap { node: usize },
    /// Axial bearing coefficients on a rotor without axial DOFs.
    #[error("axial bearing coefficients (kzz, czz) need dofs = \"lateral_axial_torsional\"")]
    AxialWithoutDofs,
}

/// An assembled finite-element rotor. Each element joins its node `n` to `n + 1`; several
/// elements may share a span (concentric sleeves, as ROSS allows with equal `n`). Every node
/// carries the DOFs of the rotor's [`DofSet`], indexed by [`Rotor::dof`].
#[derive(Clone, Debug)]
pub struct Rotor {
    elements: Vec<(usize, ShaftElement)>,
    nodes: usize,
    dofs: DofSet,
    disks: Vec<Disk>,
    bearings: Vec<Bearing>,
    axial_bearings: Vec<AxialBearing>,
    positions: Vec<f64>,
    /// The speed-independent global matrices as triplets: O(nnz) memory whatever the size.
    parts: Parts<Triplets>,
    /// Their union pattern (with the bearings' entries) and where each list adds into it.
    layout: Layout,
    speed: f64,
    /// Dense copies of `parts`, made on the first call of a dense solver (n² memory each).
    dense: OnceLock<Parts<Mat<f64>>>,
    /// Dense C(Ω), K(Ω) at `speed`, made on first use.
    now: OnceLock<(Mat<f64>, Mat<f64>)>,
}

/// The common pattern of M, C(Ω), K(Ω) and the slots of each part and of the bearings'
/// entries (whose values change with the speed, their positions do not).
#[derive(Clone, Debug)]
struct Layout {
    pattern: Pattern,
    slots: Parts<Vec<usize>>,
    bearing_damping: Vec<usize>,
    bearing_stiffness: Vec<usize>,
}

impl Layout {
    /// A placeholder until the rotor's parts exist.
    fn empty() -> Self {
        Layout {
            pattern: Pattern::union(0, []),
            slots: Parts {
                mass: vec![],
                stiffness: vec![],
                gyroscopic: vec![],
                internal_damping: vec![],
                circulatory: vec![],
            },
            bearing_damping: vec![],
            bearing_stiffness: vec![],
        }
    }
}

/// Adds an element's lateral matrix at nodes `e`, `e + 1` (node size `per_node`).
fn add8(global: &mut impl Sink, per_node: usize, e: usize, m: &Mat8) {
    let at = |i: usize| per_node * (e + i / 4) + i % 4;
    for i in 0..8 {
        for j in 0..8 {
            global.add(at(i), at(j), m[(i, j)]);
        }
    }
}

/// Adds an element's axial or torsional matrix on DOF `offset` of nodes `e`, `e + 1`.
fn add2(global: &mut impl Sink, per_node: usize, e: usize, offset: usize, m: &Mat2) {
    for i in 0..2 {
        for j in 0..2 {
            global.add(
                per_node * (e + i) + offset,
                per_node * (e + j) + offset,
                m[(i, j)],
            );
        }
    }
}

/// The speed-independent parts of a rotor's matrices: M q̈ + (C_i + C_b(Ω) + Ω G) q̇ +
/// (K₀ + K_b(Ω) + Ω K_c) q.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotorPart {
    /// M [kg].
    Mass,
    /// K₀: bending, axial, torsional and geometric stiffness [N/m].
    Stiffness,
    /// G, per unit speed [kg·m²].
    Gyroscopic,
    /// C_i: internal (η K) and proportional damping [N·s/m].
    InternalDamping,
    /// K_c, the circulatory stiffness of internal damping, per unit speed [N·s/m].
    Circulatory,
}

/// The speed-independent global matrices in one storage.
#[derive(Clone, Debug)]
struct Parts<S> {
    mass: S,
    /// Shaft bending (and axial, torsional) stiffness plus geometric stiffness.
    stiffness: S,
    gyroscopic: S,
    /// Speed-independent shaft damping: internal η K and proportional α M + β K.
    internal_damping: S,
    circulatory: S,
}

/// The one element and disk loop behind the dense and the sparse matrices.
fn assemble<S: Sink>(
    elements: &[(usize, ShaftElement)],
    disks: &[Disk],
    dofs: DofSet,
    new: impl Fn() -> S,
) -> Parts<S> {
    let per_node = dofs.per_node();
    let (mut mass, mut k, mut g, mut ci, mut kc) = (new(), new(), new(), new(), new());
    let (z, tz) = (Dof::Z.offset(), Dof::ThetaZ.offset());
    for (e, el) in elements.iter() {
        let e = *e;
        add8(&mut mass, per_node, e, &el.mass());
        add8(
            &mut k,
            per_node,
            e,
            &(el.stiffness() + el.geometric_stiffness() + el.torque_stiffness()),
        );
        add8(&mut g, per_node, e, &el.gyroscopic());
        if el.internal_damping != 0.0 {
            add8(&mut ci, per_node, e, &el.internal_damping_matrix());
            add8(&mut kc, per_node, e, &el.circulatory());
        }
        // Stationary proportional damping α M_e + β K_e: fixed-frame C, no circulatory term.
        let proportional = el.has_proportional_damping();
        if proportional {
            add8(&mut ci, per_node, e, &el.proportional_damping_matrix());
        }
        if dofs == DofSet::LateralAxialTorsional {
            let (ma, ka) = (el.axial_mass(), el.axial_stiffness());
            let (mt, kt) = (el.torsional_mass(), el.torsional_stiffness());
            add2(&mut mass, per_node, e, z, &ma);
            add2(&mut k, per_node, e, z, &ka);
            add2(&mut mass, per_node, e, tz, &mt);
            add2(&mut k, per_node, e, tz, &kt);
            let eta = el.internal_damping;
            if eta != 0.0 || proportional {
                let (a, b) = (el.alpha, el.beta + eta);
                add2(&mut ci, per_node, e, z, &(ma * a + ka * b));
                add2(&mut ci, per_node, e, tz, &(mt * a + kt * b));
            }
        }
    }
    for d in disks {
        let o = per_node * d.node;
        let (dm, dg) = (d.mass_matrix(), d.gyroscopic());
        for i in 0..4 {
            for j in 0..4 {
                mass.add(o + i, o + j, dm[(i, j)]);
                g.add(o + i, o + j, dg[(i, j)]);
            }
        }
        if dofs == DofSet::LateralAxialTorsional {
            mass.add(o + z, o + z, d.mass);
            mass.add(o + tz, o + tz, d.polar_inertia);
        }
    }
    Parts {
        mass,
        stiffness: k,
        gyroscopic: g,
        internal_damping: ci,
        circulatory: kc,
    }
}

impl Rotor {
    /// Assembles the rotor; element `e` joins nodes `e` and `e + 1`, so nodes are numbered
    /// 0..=elements.len() along the shaft.
    pub fn new(
        elements: Vec<ShaftElement>,
        disks: Vec<Disk>,
        bearings: Vec<Bearing>,
    ) -> Result<Self, RotorError> {
        Self::with_element_nodes(elements.into_iter().enumerate().collect(), disks, bearings)
    }

    /// Assembles the rotor from `(n, element)` pairs, the element joining nodes n and n + 1
    /// (ROSS's `ShaftElement.n`); several elements may share a span. Node positions follow
    /// the first element listed for each span.
    pub fn with_element_nodes(
        elements: Vec<(usize, ShaftElement)>,
        disks: Vec<Disk>,
        bearings: Vec<Bearing>,
    ) -> Result<Self, RotorError> {
        Self::with_dofs(elements, disks, bearings, Vec::new(), DofSet::Lateral)
    }

    /// Assembles the rotor as [`Rotor::with_element_nodes`] with the DOF set `dofs` and, with
    /// [`DofSet::LateralAxialTorsional`], the axial bearings `axial` (an error with
    /// [`DofSet::Lateral`] unless empty). Disks add their mass on z and their polar inertia on
    /// θz; no support acts on θz.
    pub fn with_dofs(
        elements: Vec<(usize, ShaftElement)>,
        disks: Vec<Disk>,
        bearings: Vec<Bearing>,
        axial: Vec<AxialBearing>,
        dofs: DofSet,
    ) -> Result<Self, RotorError> {
        if dofs == DofSet::Lateral && !axial.is_empty() {
            return Err(RotorError::AxialWithoutDofs);
        }
        if elements.is_empty() {
            return Err(RotorError::Empty);
        }
        let last = elements.iter().map(|e| e.0).max().unwrap_or(0) + 1;
        if last > elements.len() {
            // More nodes than elements: some node has none (found without allocating `last`
            // slots, which a corrupt file can make astronomically many).
            let mut nodes: Vec<usize> = elements.iter().map(|e| e.0).collect();
            nodes.sort_unstable();
            nodes.dedup();
            let node = nodes
                .iter()
                .enumerate()
                .find(|(i, n)| i != *n)
                .map_or(nodes.len(), |(i, _)| i);
            return Err(RotorError::Gap { node });
        }
        let mut span_length = vec![None; last];
        for (n, el) in &elements {
            span_length[*n].get_or_insert(el.length);
        }
        if let Some(node) = span_length.iter().position(Option::is_none) {
            return Err(RotorError::Gap { node });
        }
        for (i, d) in disks.iter().enumerate() {
            if d.node > last {
                return Err(RotorError::UnknownNode {
                    what: "disk",
                    index: i,
                    node: d.node,
                    last,
                });
            }
        }
        let ends = bearings
            .iter()
            .map(|b| (b.node, b.to_node))
            .chain(axial.iter().map(|b| (b.node, b.to_node)));
        for (i, (node, to_node)) in ends.enumerate() {
            for node in std::iter::once(node).chain(to_node) {
                if node > last {
                    return Err(RotorError::UnknownNode {
                        what: "bearing",
                        index: i,
                        node,
                        last,
                    });
                }
            }
        }
        let n = dofs.per_node() * (last + 1);
        let mut positions = vec![0.0];
        for l in span_length.iter().flatten() {
            positions.push(positions.last().copied().unwrap_or(0.0) + l);
        }
        let parts = assemble(&elements, &disks, dofs, || Triplets::new(n));
        let mut rotor = Rotor {
            elements,
            nodes: last + 1,
            dofs,
            disks,
            bearings,
            axial_bearings: axial,
            positions,
            layout: Layout::empty(),
            parts,
            speed: 0.0,
            dense: OnceLock::new(),
            now: OnceLock::new(),
        };
        rotor.layout = rotor.layout();
        Ok(rotor)
    }

    /// The pattern and slots of the current parts and bearings.
    fn layout(&self) -> Layout {
        let n = self.ndof();
        let (mut cb, mut kb) = (Triplets::new(n), Triplets::new(n));
        self.add_bearings(0.0, &mut cb, &mut kb);
        let p = &self.parts;
        let pattern = Pattern::union(
            n,
            [
                &p.mass,
                &p.stiffness,
                &p.gyroscopic,
                &p.internal_damping,
                &p.circulatory,
                &cb,
                &kb,
            ],
        );
        Layout {
            slots: Parts {
                mass: pattern.slots(&p.mass),
                stiffness: pattern.slots(&p.stiffness),
                gyroscopic: pattern.slots(&p.gyroscopic),
                internal_damping: pattern.slots(&p.internal_damping),
                circulatory: pattern.slots(&p.circulatory),
            },
            bearing_damping: pattern.slots(&cb),
            bearing_stiffness: pattern.slots(&kb),
            pattern,
        }
    }

    /// Adds a speed-independent fixed-frame damping matrix C0 [N·s/m …] (ROSS's rotor-level
    /// damping) to the shafts' stationary damping, in the dense and the sparse matrices alike
    /// (C0's entries join the sparse pattern). [`Rotor::rebuilt`] leaves it out.
    ///
    /// # Panics
    /// If `c0` is not of the rotor's order.
    pub fn with_stationary_damping(mut self, c0: &Triplets) -> Self {
        assert_eq!(c0.order(), self.ndof(), "C0 of another order");
        self.parts.internal_damping.add_scaled(c0, 1.0);
        self.dense = OnceLock::new();
        self.now = OnceLock::new();
        self.layout = self.layout();
        self
    }

    /// Adds the bearings `extra` (on existing nodes: linearised film bearings), keeping
    /// everything else, the stationary damping included.
    ///
    /// # Panics
    /// If a bearing names a node the rotor does not have.
    pub fn with_bearings(mut self, extra: Vec<Bearing>) -> Self {
        for b in &extra {
            assert!(
                b.node < self.nodes && b.to_node.is_none_or(|t| t < self.nodes),
                "bearing on a node the rotor does not have"
            );
        }
        self.bearings.extend(extra);
        self.now = OnceLock::new();
        self.layout = self.layout();
        self
    }

    /// The dense speed-independent matrices, assembled on first use.
    fn dense(&self) -> &Parts<Mat<f64>> {
        self.dense.get_or_init(|| {
            let p = &self.parts;
            Parts {
                mass: p.mass.to_dense(),
                stiffness: p.stiffness.to_dense(),
                gyroscopic: p.gyroscopic.to_dense(),
                internal_damping: p.internal_damping.to_dense(),
                circulatory: p.circulatory.to_dense(),
            }
        })
    }

    /// Dense C(Ω), K(Ω) at the current speed, assembled on first use.
    fn now(&self) -> &(Mat<f64>, Mat<f64>) {
        self.now.get_or_init(|| self.matrices_at(self.speed))
    }

    /// Whether a dense copy of the global matrices has been made (by a dense solver or an
    /// accessor returning [`Mat`]); large rotors analysed by the sparse solvers never make one.
    pub fn has_dense_matrices(&self) -> bool {
        self.dense.get().is_some() || self.now.get().is_some()
    }

    /// The entries of the mass matrix M as triplets (duplicates not summed): O(nnz).
    pub fn mass_entries(&self) -> &Triplets {
        &self.parts.mass
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.nodes
    }

    /// Axial positions of the nodes [m].
    pub fn positions(&self) -> &[f64] {
        &self.positions
    }

    /// The shaft elements with the node each one starts at.
    pub fn elements(&self) -> &[(usize, ShaftElement)] {
        &self.elements
    }

    /// The disks and point masses.
    pub fn disks(&self) -> &[Disk] {
        &self.disks
    }

    /// The bearings and seals.
    pub fn bearings(&self) -> &[Bearing] {
        &self.bearings
    }

    /// The axial bearings (kzz, czz).
    pub fn axial_bearings(&self) -> &[AxialBearing] {
        &self.axial_bearings
    }

    /// The DOF set.
    pub fn dof_set(&self) -> DofSet {
        self.dofs
    }

    /// DOFs per node: 4 (lateral) or 6 (lateral, axial, torsional).
    pub fn dofs_per_node(&self) -> usize {
        self.dofs.per_node()
    }

    /// Global index of `dof` at `node`, `None` when the rotor does not have that DOF.
    pub fn try_dof(&self, node: usize, dof: Dof) -> Option<usize> {
        (dof.offset() < self.dofs_per_node() && node < self.nodes)
            .then(|| self.dofs_per_node() * node + dof.offset())
    }

    /// Global index of `dof` at `node`.
    ///
    /// # Panics
    /// If the rotor has no such DOF (z or θz on a lateral rotor).
    pub fn dof(&self, node: usize, dof: Dof) -> usize {
        assert!(
            dof.offset() < self.dofs_per_node(),
            "{dof:?} needs dofs = \"lateral_axial_torsional\""
        );
        self.dofs_per_node() * node + dof.offset()
    }

    /// The node and the DOF of global index `index`.
    pub fn dof_of(&self, index: usize) -> (usize, Dof) {
        const ALL: [Dof; 6] = [
            Dof::X,
            Dof::Y,
            Dof::ThetaX,
            Dof::ThetaY,
            Dof::Z,
            Dof::ThetaZ,
        ];
        let p = self.dofs_per_node();
        (index / p, ALL[index % p])
    }

    /// The DOF map: `node3.x`, `node3.y`, `node3.theta_x`, `node3.theta_y` (and `node3.z`,
    /// `node3.theta_z` with axial and torsional DOFs), … in global order.
    pub fn dof_labels(&self) -> Vec<String> {
        let names = &DOF_NAMES[..self.dofs_per_node()];
        (0..self.nodes())
            .flat_map(|n| names.iter().map(move |d| format!("node{n}.{d}")))
            .collect()
    }

    /// Reassembles with other elements, disks and bearings but the same DOF set and axial
    /// bearings (without a damping added by [`Rotor::with_stationary_damping`]).
    pub fn rebuilt(
        &self,
        elements: Vec<(usize, ShaftElement)>,
        disks: Vec<Disk>,
        bearings: Vec<Bearing>,
    ) -> Result<Self, RotorError> {
        Self::with_dofs(
            elements,
            disks,
            bearings,
            self.axial_bearings.clone(),
            self.dofs,
        )
    }

    /// The speed-independent part `part` of the global matrices as triplets, for reductions
    /// that project each part on its own (so the Ω dependence stays exact); the bearings'
    /// K_b(Ω), C_b(Ω) are [`Rotor::bearings`] and [`Rotor::axial_bearings`].
    pub fn part(&self, part: RotorPart) -> &Triplets {
        let p = &self.parts;
        match part {
            RotorPart::Mass => &p.mass,
            RotorPart::Stiffness => &p.stiffness,
            RotorPart::Gyroscopic => &p.gyroscopic,
            RotorPart::InternalDamping => &p.internal_damping,
            RotorPart::Circulatory => &p.circulatory,
        }
    }

    /// Total mass [kg] (shaft, disks and point masses).
    pub fn total_mass(&self) -> f64 {
        self.elements.iter().map(|e| e.1.mass_total()).sum::<f64>()
            + self.disks.iter().map(|d| d.mass).sum::<f64>()
    }

    /// The gyroscopic matrix G (per unit speed) [kg·m²] (dense).
    pub fn gyroscopic(&self) -> &Mat<f64> {
        &self.dense().gyroscopic
    }

    /// The current spin speed Ω [rad/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Sets the spin speed Ω [rad/s]; C(Ω) and K(Ω) follow (dense ones are reassembled when
    /// next asked for).
    pub fn set_speed(&mut self, speed: f64) {
        self.speed = speed;
        self.now = OnceLock::new();
    }

    /// The full damping C_b(Ω) + C_i + C_p + Ω G and stiffness K + K_b(Ω) + Ω K_c at `speed`
    /// (dense).
    pub fn matrices_at(&self, speed: f64) -> (Mat<f64>, Mat<f64>) {
        let d = self.dense();
        let n = d.mass.nrows();
        let mut c = Mat::from_fn(n, n, |i, j| {
            d.internal_damping[(i, j)] + speed * d.gyroscopic[(i, j)]
        });
        let mut k = Mat::from_fn(n, n, |i, j| {
            d.stiffness[(i, j)] + speed * d.circulatory[(i, j)]
        });
        self.add_bearings(speed, &mut c, &mut k);
        (c, k)
    }

    /// M, C(Ω) and K(Ω) at `speed` as sparse column matrices on one pattern (fixed over the
    /// speed), summed from the same element, disk and bearing entries as the dense ones (equal
    /// to them entry for entry up to one rounding of the Ω terms), in O(nnz) time and memory:
    /// the storage of large rotors, where a dense matrix is the cost.
    pub fn sparse_matrices_at(&self, speed: f64) -> SparseMatrices {
        let nnz = self.layout.pattern.nnz();
        let (mut m, mut c, mut k) = (vec![0.0; nnz], vec![0.0; nnz], vec![0.0; nnz]);
        self.sparse_values_at(speed, [&mut m, &mut c, &mut k]);
        let pattern = &self.layout.pattern;
        SparseMatrices {
            mass: pattern.matrix(m),
            damping: pattern.matrix(c),
            stiffness: pattern.matrix(k),
        }
    }

    /// The common pattern of [`Rotor::sparse_matrices_at`].
    pub fn sparse_pattern(&self) -> &Pattern {
        &self.layout.pattern
    }

    /// The values of M, C(Ω), K(Ω) at `speed` on [`Rotor::sparse_pattern`], written into
    /// `[m, c, k]` (each of its length): for sweeps that keep their own buffers.
    pub fn sparse_values_at(&self, speed: f64, [m, c, k]: [&mut [f64]; 3]) {
        let n = self.ndof();
        let (p, l) = (&self.parts, &self.layout);
        let (mut cb, mut kb) = (Triplets::new(n), Triplets::new(n));
        self.add_bearings(speed, &mut cb, &mut kb);
        for v in [&mut *m, &mut *c, &mut *k] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        Pattern::scatter(&p.mass, &l.slots.mass, 1.0, m);
        Pattern::scatter(&p.internal_damping, &l.slots.internal_damping, 1.0, c);
        Pattern::scatter(&p.gyroscopic, &l.slots.gyroscopic, speed, c);
        Pattern::scatter(&cb, &l.bearing_damping, 1.0, c);
        Pattern::scatter(&p.stiffness, &l.slots.stiffness, 1.0, k);
        Pattern::scatter(&p.circulatory, &l.slots.circulatory, speed, k);
        Pattern::scatter(&kb, &l.bearing_stiffness, 1.0, k);
    }

    /// Adds the bearings' C_b(Ω) and K_b(Ω) (every coefficient kept, zero or not).
    fn add_bearings(&self, speed: f64, c: &mut impl Sink, k: &mut impl Sink) {
        for b in &self.bearings {
            let kb = b.stiffness_at(speed);
            let cb = b.damping_at(speed);
            let a = self.dof(b.node, Dof::X);
            let other = b.to_node.map(|t| self.dof(t, Dof::X));
            for i in 0..2 {
                for j in 0..2 {
                    k.add_structural(a + i, a + j, kb[i][j]);
                    c.add_structural(a + i, a + j, cb[i][j]);
                    if let Some(o) = other {
                        k.add_structural(o + i, o + j, kb[i][j]);
                        c.add_structural(o + i, o + j, cb[i][j]);
                        k.add_structural(a + i, o + j, -kb[i][j]);
                        c.add_structural(a + i, o + j, -cb[i][j]);
                        k.add_structural(o + i, a + j, -kb[i][j]);
                        c.add_structural(o + i, a + j, -cb[i][j]);
                    }
                }
            }
        }
        for b in &self.axial_bearings {
            let (kz, cz) = b.at(speed);
            let a = self.dof(b.node, Dof::Z);
            k.add_structural(a, a, kz);
            c.add_structural(a, a, cz);
            if let Some(t) = b.to_node {
                let o = self.dof(t, Dof::Z);
                k.add_structural(o, o, kz);
                c.add_structural(o, o, cz);
                k.add_structural(a, o, -kz);
                c.add_structural(a, o, -cz);
                k.add_structural(o, a, -kz);
                c.add_structural(o, a, -cz);
            }
        }
    }
}

impl SecondOrderSystem for Rotor {
    fn ndof(&self) -> usize {
        self.nodes * self.dofs.per_node()
    }
    /// M (dense, assembled on first use).
    fn mass(&self) -> &Mat<f64> {
        &self.dense().mass
    }
    /// C_b(Ω) + C_i + C_p + Ω G at the current speed (dense, assembled on first use).
    fn damping(&self) -> &Mat<f64> {
        &self.now().0
    }
    /// K + K_geo + K_b(Ω) + Ω K_c at the current speed (dense, assembled on first use).
    fn stiffness(&self) -> &Mat<f64> {
        &self.now().1
    }
    fn sparse_pattern(&self) -> Option<(&[usize], &[usize])> {
        let p = &self.layout.pattern;
        Some((p.col_ptr(), p.row_idx()))
    }
    fn sparse_values_into(&self, mck: [&mut [f64]; 3]) {
        self.sparse_values_at(self.speed, mck);
    }
    fn nonlinear(&self) -> &[Box<dyn LocalNonlinearity>] {
        &[]
    }
    fn forcing(&self) -> &[HarmonicForce] {
        &[]
    }
    fn param(&self, id: &ParamId) -> Option<f64> {
        self.param_of(&self.resolve_param(id)?)
    }
    fn set_param(&mut self, id: &ParamId, value: f64) -> bool {
        self.resolve_param(id)
            .is_some_and(|p| self.set_param_of(&p, value))
    }
    fn resolve_param(&self, id: &ParamId) -> Option<Param> {
        (id.0 == "speed").then(|| Param::new(id, ParamTarget::Speed))
    }
    fn param_of(&self, p: &Param) -> Option<f64> {
        (p.target == ParamTarget::Speed).then_some(self.speed)
    }
    fn set_param_of(&mut self, p: &Param, value: f64) -> bool {
        let speed = p.target == ParamTarget::Speed;
        if speed {
            self.set_speed(value);
        }
        speed
    }
    fn param_names(&self) -> Vec<String> {
        vec!["speed".into()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::Material;

    #[test]
    fn concentric_elements_add_up() {
        // Two half-stiffness, half-density sleeves on one span assemble to the full element.
        let steel = Material {
            density: 7810.0,
            youngs_modulus: 211e9,
            shear_modulus: 81.2e9,
        };
        let half = Material {
            density: 3905.0,
            youngs_modulus: 105.5e9,
            shear_modulus: 40.6e9,
        };
        let full = Rotor::new(
            vec![ShaftElement::new(0.2, 0.05, 0.0, steel)],
            vec![],
            vec![],
        )
        .unwrap();
        let el = ShaftElement::new(0.2, 0.05, 0.0, half);
        let two =
            Rotor::with_element_nodes(vec![(0, el.clone()), (0, el)], vec![], vec![]).unwrap();
        assert_eq!(two.nodes(), 2);
        assert_eq!(two.positions(), &[0.0, 0.2]);
        for i in 0..8 {
            for j in 0..8 {
                let (a, b) = (full.mass()[(i, j)], two.mass()[(i, j)]);
                assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0));
                let (a, b) = (full.stiffness()[(i, j)], two.stiffness()[(i, j)]);
                assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0));
            }
        }
        let gap = Rotor::with_element_nodes(
            vec![(1, ShaftElement::new(0.2, 0.05, 0.0, steel))],
            vec![],
            vec![],
        );
        assert_eq!(gap.unwrap_err(), RotorError::Gap { node: 0 });
    }
}
