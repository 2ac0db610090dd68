//! The composed model in study files: `nonlinear = [...]` elements and `loads = [...]` on a
//! matrix model (`mechanical`) or a rotor (`rotor`, `ross`), their DOFs named by index or by
//! label (`node3.x` on rotors, `q3` on matrix models). The kinds themselves live one file
//! each in [`super::elements`] and [`super::loads`].

use super::elements::ElementSpec;
use super::error::{Seg, Source, StudyError};
use super::loads::LoadSpec;
use super::resolve::finite;
use super::schema::DofRef;
use crate::fe::rotor::Dof;
use crate::fe::Rotor;
use crate::models::Loads;
use crate::system::LocalNonlinearity;
use faer::Mat;

/// The elements and loads listed under a model.
#[derive(Clone, Debug, Default)]
pub struct Attached {
    /// `nonlinear = [...]`.
    pub nonlinear: Vec<ElementSpec>,
    /// `loads = [...]`.
    pub loads: Vec<LoadSpec>,
}

impl Attached {
    /// Whether nothing is attached.
    pub fn is_empty(&self) -> bool {
        self.nonlinear.is_empty() && self.loads.is_empty()
    }
}

/// Why a speed-driven analysis is refused on a model without a spin speed.
pub const NO_SPEED: &str =
    "this model has no spin `speed`; expected a `rotor` or `ross` model, or an `unbalance` load";

/// The DOF names of the model the parts attach to.
pub struct DofMap<'a> {
    labels: Vec<String>,
    rotor: Option<&'a Rotor>,
}

impl<'a> DofMap<'a> {
    /// A matrix model's `n` DOFs, labelled `q0` … `q{n−1}`.
    pub fn matrix(n: usize) -> Self {
        DofMap {
            labels: (0..n).map(|i| format!("q{i}")).collect(),
            rotor: None,
        }
    }

    /// A rotor's DOFs, labelled `node{i}.{x, y, theta_x, …}`.
    pub fn rotor(rotor: &'a Rotor) -> Self {
        DofMap {
            labels: rotor.dof_labels(),
            rotor: Some(rotor),
        }
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether the model has no DOFs.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// The rotor the DOFs belong to (`None` on matrix models).
    pub fn of_rotor(&self) -> Option<&Rotor> {
        self.rotor
    }

    /// The index of a DOF reference found at `at`.
    pub fn dof(&self, src: &Source<'_>, r: &DofRef, at: &[Seg]) -> Result<usize, StudyError> {
        let n = self.len();
        match r {
            DofRef::Index(i) if *i < n => Ok(*i),
            DofRef::Index(i) => Err(src.at(
                at,
                format!(
                    "DOF {i} does not exist; expected 0..{}",
                    n.saturating_sub(1)
                ),
            )),
            DofRef::Label(l) => self.labels.iter().position(|x| x == l).ok_or_else(|| {
                let last = self.labels.last().map_or("", String::as_str);
                let hint = match self.rotor {
                    Some(r) => format!(
                        "a label `node0.x` … `{last}` (nodes 0..={}) or an index",
                        r.nodes() - 1
                    ),
                    None => format!("a label `q0` … `{last}` or an index"),
                };
                src.at(at, format!("unknown DOF `{l}`; expected {hint}"))
            }),
        }
    }

    /// The x–y pair of a rotor node, or of `dofs = [x, y]`, found at `at`.
    pub fn pair(
        &self,
        src: &Source<'_>,
        node: Option<usize>,
        dofs: Option<&[DofRef]>,
        at: &[Seg],
    ) -> Result<(usize, usize), StudyError> {
        let key = |k: &str| {
            let mut p = at.to_vec();
            p.push(Seg::from(k));
            p
        };
        match (node, dofs) {
            (Some(n), None) => match self.rotor {
                Some(r) if n < r.nodes() => Ok((r.dof(n, Dof::X), r.dof(n, Dof::Y))),
                Some(r) => Err(src.at(
                    &key("node"),
                    format!("node {n} does not exist; expected 0..={}", r.nodes() - 1),
                )),
                None => Err(src.at(
                    &key("node"),
                    "a matrix model has no nodes; expected `dofs = [x, y]`",
                )),
            },
            (None, Some([x, y])) => {
                let (x, y) = (
                    self.dof(src, x, &key("dofs"))?,
                    self.dof(src, y, &key("dofs"))?,
                );
                if x == y {
                    return Err(src.at(&key("dofs"), "expected two different DOFs [x, y]"));
                }
                Ok((x, y))
            }
            (None, Some(d)) => Err(src.at(
                &key("dofs"),
                format!(
                    "expected the x–y pair `dofs = [x, y]`, found {} DOFs",
                    d.len()
                ),
            )),
            _ => Err(src.at(
                at,
                "expected exactly one of `node = n` (a rotor node's x–y pair) or `dofs = [x, y]`",
            )),
        }
    }
}

/// A value ≥ 0 (finite), or an error at `at`.
pub fn non_negative(src: &Source<'_>, v: f64, at: &[Seg], what: &str) -> Result<(), StudyError> {
    finite(src, v, at)?;
    if v < 0.0 {
        return Err(src.at(at, format!("expected {what} ≥ 0, found {v}")));
    }
    Ok(())
}

/// Builds the elements and loads of `attached` on the DOFs of `map`; `mass` gives gravity
/// its consistent load M·r·g (r the rigid translation), built at most once.
pub fn build(
    src: &Source<'_>,
    attached: &Attached,
    map: &DofMap<'_>,
    mass: impl FnOnce() -> Mat<f64>,
) -> Result<(Vec<Box<dyn LocalNonlinearity>>, Loads), StudyError> {
    let mut elements = Vec::new();
    for (e, el) in attached.nonlinear.iter().enumerate() {
        elements.push(el.build(src, e, map)?);
    }
    let mut loads = Loads::default();
    let mut mass = Some(mass);
    let mut built: Option<Mat<f64>> = None;
    let mut mass = || {
        built
            .get_or_insert_with(|| mass.take().map(|f| f()).expect("built once"))
            .clone()
    };
    for (l, spec) in attached.loads.iter().enumerate() {
        loads.list.push(spec.build(src, l, map, &mut mass)?);
    }
    Ok((elements, loads))
}
