//! Reduction bases q ≈ T p of a linear structure from its sparse symmetric K and M.
//!
//! **Craig–Bampton** (Craig & Bampton 1968; Géradin & Rixen, *Mechanical Vibrations*, 3rd ed.,
//! §6.4): the boundary DOFs b are kept physical, the interior DOFs i follow the static
//! constraint modes Ψ = −K_ii⁻¹ K_ib (the interior's static response to a unit displacement of
//! each boundary DOF) plus k fixed-interface modes Φ (K_ii φ = ω² M_ii φ, boundary held, the
//! lowest k, M_ii-orthonormal):
//!
//! q_b = p_b,  q_i = Ψ p_b + Φ η,  T = [I 0; Ψ Φ] (rows in the physical order).
//!
//! **Guyan** (static condensation, Guyan 1965) is Craig–Bampton with k = 0. **Modal
//! truncation** keeps the k lowest free modes of the whole structure and no physical DOF. One
//! sparse Cholesky factor of K_ii gives both Ψ and the Lanczos solves of Φ
//! ([`crate::linalg::lanczos`]).

use crate::linalg::lanczos::{lowest_modes_factored, LanczosError};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Mat, Side};

/// The reduction method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Boundary DOFs + static constraint modes + fixed-interface modes.
    CraigBampton,
    /// Boundary DOFs + static constraint modes.
    Guyan,
    /// The lowest free modes.
    ModalTruncation,
}

impl Method {
    /// Every method, in the order `whirl list` and error messages name them.
    pub const ALL: [Method; 3] = [Method::CraigBampton, Method::Guyan, Method::ModalTruncation];

    /// `craig_bampton`, `guyan` or `modal_truncation`.
    pub fn label(&self) -> &'static str {
        match self {
            Method::CraigBampton => "craig_bampton",
            Method::Guyan => "guyan",
            Method::ModalTruncation => "modal_truncation",
        }
    }
}

/// A reduction basis.
#[derive(Clone, Debug)]
pub struct Basis {
    /// T (n × r): q ≈ T p.
    pub transform: Mat<f64>,
    /// The physical DOFs kept: p_j = q_{boundary[j]} for j < boundary.len(); the rest of p are
    /// modal amplitudes.
    pub boundary: Vec<usize>,
    /// Natural frequencies of the modal columns [rad/s]: fixed-interface modes for
    /// Craig–Bampton, free modes for modal truncation.
    pub frequencies: Vec<f64>,
    /// Krylov dimension the modes took (0 without modes).
    pub krylov: usize,
}

/// Why a basis could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReduceError {
    /// A boundary DOF out of range.
    #[error("DOF {dof} does not exist; expected an index below {n}")]
    Missing {
        /// The DOF.
        dof: usize,
        /// The structure's order.
        n: usize,
    },
    /// A boundary DOF listed twice.
    #[error("DOF {0} is listed twice")]
    Repeated(usize),
    /// More modes than interior DOFs.
    #[error("expected at most {interior} modes (the interior DOFs), found {modes}")]
    TooManyModes {
        /// Modes asked for.
        modes: usize,
        /// Interior DOFs.
        interior: usize,
    },
    /// K_ii singular: the boundary does not hold the interior.
    #[error(
        "the boundary does not hold the interior: its stiffness with the boundary fixed is \
         singular or indefinite (a free rigid-body motion); expected more boundary DOFs"
    )]
    FreeInterior,
    /// The whole structure is free (modal truncation of an unsupported structure).
    #[error("the structure's stiffness is singular or indefinite (a free rigid-body motion)")]
    Free,
    /// Nothing kept.
    #[error("the reduced model would have no coordinates")]
    Empty,
    /// The modes did not converge.
    #[error("the Lanczos iteration for the modes did not converge")]
    NoConvergence,
}

/// The Craig–Bampton basis with `modes` fixed-interface modes (`modes = 0`: Guyan) of the
/// structure with symmetric `stiffness` and `mass`, keeping `boundary` (in that order).
pub fn craig_bampton(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: SparseColMatRef<'_, usize, f64>,
    boundary: &[usize],
    modes: usize,
) -> Result<Basis, ReduceError> {
    let n = stiffness.nrows();
    // slot[q] = (is boundary, position in its set).
    let mut slot: Vec<Option<(bool, usize)>> = vec![None; n];
    for (j, &b) in boundary.iter().enumerate() {
        if b >= n {
            return Err(ReduceError::Missing { dof: b, n });
        }
        if slot[b].is_some() {
            return Err(ReduceError::Repeated(b));
        }
        slot[b] = Some((true, j));
    }
    let interior: Vec<usize> = (0..n).filter(|&q| slot[q].is_none()).collect();
    for (s, &q) in interior.iter().enumerate() {
        slot[q] = Some((false, s));
    }
    let (nb, ni) = (boundary.len(), interior.len());
    if modes > ni {
        return Err(ReduceError::TooManyModes {
            modes,
            interior: ni,
        });
    }
    if nb + modes == 0 {
        return Err(ReduceError::Empty);
    }
    let mut transform = Mat::zeros(n, nb + modes);
    for (j, &b) in boundary.iter().enumerate() {
        transform[(b, j)] = 1.0;
    }
    if ni == 0 {
        return Ok(Basis {
            transform,
            boundary: boundary.to_vec(),
            frequencies: Vec::new(),
            krylov: 0,
        });
    }
    // K_ii, M_ii sparse; K_ib dense (n_i × n_b).
    let at = |q: usize| slot[q].expect("every DOF has a slot");
    let (mut kii, mut mii) = (Vec::new(), Vec::new());
    let mut kib = Mat::<f64>::zeros(ni, nb);
    for_each_entry(stiffness, |r, c, v| match (at(r), at(c)) {
        ((false, i), (false, j)) => kii.push(Triplet::new(i, j, v)),
        ((false, i), (true, j)) => kib[(i, j)] += v,
        _ => {}
    });
    for_each_entry(mass, |r, c, v| {
        if let ((false, i), (false, j)) = (at(r), at(c)) {
            mii.push(Triplet::new(i, j, v));
        }
    });
    let kii = SparseColMat::try_new_from_triplets(ni, ni, &kii).expect("indices in range");
    let mii = SparseColMat::try_new_from_triplets(ni, ni, &mii).expect("indices in range");
    let llt = kii
        .sp_cholesky(Side::Lower)
        .map_err(|_| ReduceError::FreeInterior)?;
    // Ψ = −K_ii⁻¹ K_ib.
    let mut psi = kib;
    llt.solve_in_place(psi.as_mut());
    if !(0..nb).all(|j| (0..ni).all(|i| psi[(i, j)].is_finite())) {
        return Err(ReduceError::FreeInterior);
    }
    // At least one mode, so that a singular K_ii that Cholesky let through shows as a
    // rounding-level eigenvalue.
    let fixed = lowest_modes_factored(&llt, kii.as_ref(), mii.as_ref(), modes.max(1)).map_err(
        |e| match e {
            LanczosError::NotPositiveDefinite => ReduceError::FreeInterior,
            LanczosError::NoConvergence => ReduceError::NoConvergence,
        },
    )?;
    for (s, &q) in interior.iter().enumerate() {
        for j in 0..nb {
            transform[(q, j)] = -psi[(s, j)];
        }
        for m in 0..modes {
            transform[(q, nb + m)] = fixed.vectors[(s, m)];
        }
    }
    Ok(Basis {
        transform,
        boundary: boundary.to_vec(),
        frequencies: fixed.values[..modes].iter().map(|l| l.sqrt()).collect(),
        krylov: fixed.krylov,
    })
}

/// The basis of the `modes` lowest free modes (M-orthonormal) of the whole structure.
pub fn modal_truncation(
    stiffness: SparseColMatRef<'_, usize, f64>,
    mass: SparseColMatRef<'_, usize, f64>,
    modes: usize,
) -> Result<Basis, ReduceError> {
    let n = stiffness.nrows();
    if modes == 0 {
        return Err(ReduceError::Empty);
    }
    if modes > n {
        return Err(ReduceError::TooManyModes { modes, interior: n });
    }
    let llt = stiffness
        .sp_cholesky(Side::Lower)
        .map_err(|_| ReduceError::Free)?;
    let free = lowest_modes_factored(&llt, stiffness, mass, modes).map_err(|e| match e {
        LanczosError::NotPositiveDefinite => ReduceError::Free,
        LanczosError::NoConvergence => ReduceError::NoConvergence,
    })?;
    Ok(Basis {
        transform: free.vectors,
        boundary: Vec::new(),
        frequencies: free.values.iter().map(|l| l.sqrt()).collect(),
        krylov: free.krylov,
    })
}

/// Calls `f(row, col, value)` for every stored entry.
fn for_each_entry(a: SparseColMatRef<'_, usize, f64>, mut f: impl FnMut(usize, usize, f64)) {
    let (sym, val) = a.parts();
    let (start, row) = (sym.col_ptr(), sym.row_idx());
    for c in 0..a.ncols() {
        for p in start[c]..start[c + 1] {
            f(row[p], c, val[p]);
        }
    }
}
