//! Elements and loads moved onto a reduced rotor's coordinates: a Craig–Bampton or Guyan
//! reduction keeps the DOFs they act on physical (its boundary), so their force laws are
//! unchanged and only their DOF indices move.

use super::loads::{Load, Loads};
use crate::reduce::ReducedRotor;
use crate::system::{Context, Film, LocalNonlinearity};

/// An element moved from the physical DOFs to the reduced coordinates that keep them (the
/// local DOFs, and so the force law, are unchanged).
struct OnBoundary {
    inner: Box<dyn LocalNonlinearity>,
    dofs: Vec<usize>,
}

impl LocalNonlinearity for OnBoundary {
    fn clone_box(&self) -> Box<dyn LocalNonlinearity> {
        Box::new(OnBoundary {
            inner: self.inner.clone_box(),
            dofs: self.dofs.clone(),
        })
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn add_force(&self, ctx: &Context, q: &[f64], v: &[f64], f: &mut [f64]) {
        self.inner.add_force(ctx, q, v, f)
    }
    fn add_jacobian(&self, ctx: &Context, q: &[f64], v: &[f64], kq: &mut [f64], cq: &mut [f64]) {
        self.inner.add_jacobian(ctx, q, v, kq, cq)
    }
    fn depends_on_velocity(&self) -> bool {
        self.inner.depends_on_velocity()
    }
    fn param_names(&self) -> Vec<String> {
        self.inner.param_names()
    }
    fn param(&self, name: &str) -> Option<f64> {
        self.inner.param(name)
    }
    fn set_param(&mut self, name: &str, value: f64) -> bool {
        self.inner.set_param(name, value)
    }
    fn film(&self) -> Option<Film> {
        self.inner.film()
    }
}

/// The elements on the reduced coordinates of `reduced`; `Err(dof)`: an element acts on the
/// physical DOF `dof`, which the reduction does not keep.
pub fn on_boundary(
    reduced: &ReducedRotor,
    elements: Vec<Box<dyn LocalNonlinearity>>,
) -> Result<Vec<Box<dyn LocalNonlinearity>>, usize> {
    elements
        .into_iter()
        .map(|e| {
            let dofs = e
                .dofs()
                .iter()
                .map(|&d| reduced.coordinate_of(d).ok_or(d))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Box::new(OnBoundary { inner: e, dofs }) as Box<dyn LocalNonlinearity>)
        })
        .collect()
}

/// The loads on the reduced coordinates: point loads and unbalances on the boundary DOFs that
/// keep theirs, constant load vectors projected (Tᵀ f); `Err(dof)`: a point load or an
/// unbalance acts on the physical DOF `dof`, which the reduction does not keep.
pub fn loads_on_boundary(reduced: &ReducedRotor, loads: &Loads) -> Result<Loads, usize> {
    let at = |d: usize| reduced.coordinate_of(d).ok_or(d);
    let list = loads
        .list
        .iter()
        .map(|l| {
            Ok(match l {
                Load::Harmonic {
                    dof,
                    amplitude,
                    phase,
                    order,
                } => Load::Harmonic {
                    dof: at(*dof)?,
                    amplitude: *amplitude,
                    phase: *phase,
                    order: *order,
                },
                Load::Unbalance {
                    x,
                    y,
                    magnitude,
                    phase,
                } => Load::Unbalance {
                    x: at(*x)?,
                    y: at(*y)?,
                    magnitude: *magnitude,
                    phase: *phase,
                },
                Load::Static(v) => {
                    let mut out = vec![0.0; reduced.ndof()];
                    reduced.project_force(v, &mut out);
                    Load::Static(out)
                }
            })
        })
        .collect::<Result<Vec<_>, usize>>()?;
    Ok(Loads { list })
}

/// The physical DOFs the elements and the point loads act on, ascending: the default
/// boundary of a Craig–Bampton or Guyan reduction.
pub fn attached_dofs(elements: &[Box<dyn LocalNonlinearity>], loads: &Loads) -> Vec<usize> {
    let mut dofs: Vec<usize> = elements.iter().flat_map(|e| e.dofs().to_vec()).collect();
    for l in &loads.list {
        match *l {
            Load::Harmonic { dof, .. } => dofs.push(dof),
            Load::Unbalance { x, y, .. } => dofs.extend([x, y]),
            Load::Static(_) => {}
        }
    }
    dofs.sort_unstable();
    dofs.dedup();
    dofs
}
