//! What a harmonic-balance run needs, estimated from its sizes before anything is allocated:
//! memory and work per continuation point of the full balance or of the condensed one, and
//! whether a model is condensed.

use super::balance::HarmonicOptions;
use crate::system::SecondOrderSystem;

impl HarmonicOptions {
    /// What one harmonic-balance run of an `ndof`-DOF system with these options needs, from
    /// the sizes alone (nothing is allocated): see [`HarmonicCost`]. `condensed`: how the
    /// balance is condensed, if it is ([`Self::condensed_on`]).
    pub fn cost(&self, ndof: usize, condensed: Option<Condensed>, stability: bool) -> HarmonicCost {
        let nb = (2 * self.harmonics + 1) as f64;
        let nd = ndof as f64 * nb;
        let nt = self.sample_count() as f64;
        // AFT tables: basis, its derivative, projection and scratch, (2H+1) × N each.
        let aft = 4.0 * nb * nt * 8.0;
        if let Some(Condensed {
            retained: m,
            sparse,
        }) = condensed
        {
            // Condensed: ~6 eliminations per point, each H + 1 complex LUs of the n − m
            // eliminated DOFs kept for 4 parameter values: dense (8/3 n_b³ real flops, and
            // Z_bb⁻¹ formed for Hill) or sparse on an FE band (~64 n_b entries, ~500 n_b
            // flops); PALC on m(2H+1); Hill by Arnoldi on the 2n(2H+1) states (~60 vectors).
            let (nbd, nh) = ((ndof - m) as f64, (self.harmonics + 1) as f64);
            let md = m as f64 * nb;
            let (lu, factor, solve) = if sparse {
                (nh * 500.0 * nbd, 64.0 * nbd * 16.0, nh * 8.0 * 64.0 * nbd)
            } else {
                let lu = nh * 8.0 / 3.0 * nbd.powi(3);
                (lu, 2.0 * nbd * nbd * 16.0, nh * 8.0 * nbd * nbd)
            };
            let levels = 4.0 * nh * factor;
            let palc = 4.0 * (md + 1.0) * (md + 1.0) * 8.0;
            let hill = if stability {
                61.0 * 2.0 * nd * 8.0
            } else {
                0.0
            };
            let flops = 6.0 * lu
                + if stability {
                    2.0 * lu + 60.0 * (4.0 * 2.0 * nd * 60.0 + solve) + 2e6
                } else {
                    0.0
                };
            return HarmonicCost {
                bytes: aft + levels + palc + hill,
                aft_bytes: aft,
                matrix_bytes: levels + palc + hill,
                flops_per_point: flops,
            };
        }
        // PALC: three bordered (nd+1)² LUs and one Newton LU.
        let palc = 4.0 * (nd + 1.0) * (nd + 1.0) * 8.0;
        // Hill up to the companion order DENSE_HILL_MAX: Δ₀, Δ₁, Δ₂ (nd²) and the companion
        // matrix (2nd)² with its eigen workspace (about three more copies), ~10 (2nd)³ flops
        // for its eigenvalues. Above it, shift-invert Arnoldi: the Δ's and the LU of Q(σ)
        // (2/3 nd³) with ~60 Krylov vectors of 2nd, each step a solve and two products (6 nd²).
        let dense_hill = 2.0 * nd <= super::hill_krylov::DENSE_HILL_MAX as f64;
        let (hill, hill_flops) = match (stability, dense_hill) {
            (false, _) => (0.0, 0.0),
            (true, true) => ((3.0 + 4.0 * 4.0) * nd * nd * 8.0, 10.0 * (2.0 * nd).powi(3)),
            (true, false) => (
                (4.0 * nd * nd + 61.0 * 2.0 * nd) * 8.0,
                (2.0 / 3.0) * nd.powi(3) + 60.0 * 6.0 * nd * nd,
            ),
        };
        // Per point: the LUs (2/3 nd³ each, ~2 per point) and Hill's.
        let flops = 2.0 * (2.0 / 3.0) * nd.powi(3) + hill_flops;
        HarmonicCost {
            bytes: aft + palc + hill,
            aft_bytes: aft,
            matrix_bytes: palc + hill,
            flops_per_point: flops,
        }
    }

    /// How harmonic balance of `system` is condensed with these options
    /// ([`Self::condenses`]), `None` for the full balance.
    pub fn condensed_on<S: SecondOrderSystem + ?Sized>(&self, system: &S) -> Option<Condensed> {
        let n = system.ndof();
        let dofs = super::balance::nonlinear_dofs(system);
        let damped = super::linear::Linear::of(system).damped();
        let m = dofs.len();
        self.condenses(n, m, damped).then(|| Condensed {
            retained: m,
            sparse: system.sparse_pattern().is_some() && n - m > super::condensed::SPARSE_ABOVE,
        })
    }

    /// Whether an `n`-DOF system with elements on `m` DOFs, damping `damped`, is condensed:
    /// as asked, or by default when the elimination leaves at most half the DOFs of a model of
    /// 8 or more with damping (an undamped structure can have a singular Z_bb at a harmonic of
    /// the response, where the full balance still solves).
    pub fn condenses(&self, n: usize, m: usize, damped: bool) -> bool {
        let possible = m > 0 && m < n;
        possible && self.condense.unwrap_or(n >= 8 && 2 * m <= n && damped)
    }
}

/// How a balance is condensed: the retained DOFs and whether the eliminations are sparse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condensed {
    /// DOFs m kept (those of the nonlinear elements).
    pub retained: usize,
    /// Z_bb factorised by sparse LUs.
    pub sparse: bool,
}

/// Largest memory a harmonic-balance run may need by [`HarmonicOptions::cost`] [bytes].
pub const MAX_BYTES: f64 = 16.0 * 1024.0 * 1024.0 * 1024.0;

/// The work of a harmonic-balance run estimated from its sizes (n DOFs, H harmonics, N AFT
/// samples): the dense Jacobian is n(2H+1) square and Hill's matrices as large (the
/// companion matrix 2n(2H+1) up to [`super::hill_krylov::DENSE_HILL_MAX`], Arnoldi above),
/// so memory grows as (nH)² and the time per point as (nH)³. Callers print it or refuse
/// with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HarmonicCost {
    /// Total memory [bytes].
    pub bytes: f64,
    /// Of which the AFT tables, 4 (2H+1) N values [bytes].
    pub aft_bytes: f64,
    /// Of which the dense Jacobian, bordered LUs and Hill matrices [bytes].
    pub matrix_bytes: f64,
    /// Floating-point operations per continuation point (LUs and, with stability, the Hill
    /// eigenvalues).
    pub flops_per_point: f64,
}

impl HarmonicCost {
    /// A message when the memory passes [`MAX_BYTES`], naming the part that dominates.
    pub fn refusal(&self, opts: &HarmonicOptions, ndof: usize) -> Option<String> {
        if self.bytes <= MAX_BYTES {
            return None;
        }
        let gb = |b: f64| b / (1024.0 * 1024.0 * 1024.0);
        let what = if self.aft_bytes >= self.matrix_bytes {
            format!(
                "the AFT tables ({} harmonics × {} samples)",
                opts.harmonics,
                opts.sample_count()
            )
        } else {
            format!(
                "the dense HB Jacobian and Hill matrices ({} DOFs × {} harmonics, {} unknowns)",
                ndof,
                opts.harmonics,
                ndof * (2 * opts.harmonics + 1)
            )
        };
        Some(format!(
            "harmonics = {} with samples = {} on {ndof} DOFs needs ~{:.1} GiB, mostly for {what}; \
             expected at most {:.0} GiB (fewer harmonics or samples)",
            opts.harmonics,
            opts.sample_count(),
            gb(self.bytes),
            gb(MAX_BYTES)
        ))
    }
}

#[cfg(test)]
mod cost_tests {
    use super::MAX_BYTES;
    use crate::harmonic::HarmonicOptions;

    /// The estimate from sizes alone: `harmonics = 1000, samples = 2²⁰` (killed for memory at
    /// 24 GB before) is over the limit and dominated by the AFT tables, 4 · 2001 · 2²⁰ · 8 B
    /// = 62.5 GiB exactly; the default H = 7 is a few hundred kB; without stability the time
    /// per point of a 1-DOF Duffing grows as H³ (H = 100 vs 50: 8× within 2 %, the lower-order
    /// terms); Hill's share follows the method the run takes: the dense QR's ~10 (2nd)³ at
    /// H = 7 (2nd = 30), Arnoldi's LU and ~60 steps at H = 100 (2nd = 402), some 30× less
    /// than a dense QR there.
    #[test]
    fn cost_from_sizes() {
        let big = HarmonicOptions {
            harmonics: 1000,
            samples: 1 << 20,
            subharmonic: 1,
            condense: None,
        };
        let c = big.cost(1, None, true);
        assert_eq!(c.aft_bytes, 4.0 * 2001.0 * (1u64 << 20) as f64 * 8.0);
        assert!(c.bytes > MAX_BYTES && c.refusal(&big, 1).unwrap().contains("AFT tables"));
        let small = HarmonicOptions::default().cost(1, None, true);
        assert!(small.bytes < 1e6 && small.refusal(&HarmonicOptions::default(), 1).is_none());
        let at = |h: usize, stability: bool| {
            HarmonicOptions {
                harmonics: h,
                ..Default::default()
            }
            .cost(1, None, stability)
            .flops_per_point
        };
        assert!((at(100, false) / at(50, false) / 8.0 - 1.0).abs() < 0.02);
        let nd: f64 = 15.0;
        assert_eq!(at(7, true) - at(7, false), 10.0 * (2.0 * nd).powi(3));
        let nd: f64 = 201.0;
        let hill = at(100, true) - at(100, false);
        assert!((hill / ((2.0 / 3.0) * nd.powi(3) + 360.0 * nd * nd) - 1.0).abs() < 1e-12);
        assert!(10.0 * (2.0 * nd).powi(3) > 30.0 * hill);
    }
}
