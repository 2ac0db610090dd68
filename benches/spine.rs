#![allow(clippy::needless_range_loop)]
//! Benchmarks of the spine: the whole Duffing FRF (as `whirl run` solves it) and one
//! continuation step on a 50-DOF cubic chain against one LU of its Jacobian and its Hill
//! stability at a point (shift-invert Arnoldi, and the dense QR it replaces); the invariant
//! manifold of the damped 2-DOF benchmark's in-phase mode, asymptotic (order 7) and Galerkin
//! (H = 9, 12 amplitudes).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::{Duration, Instant};
use whirl::continuation::{ContinuationOptions, Palc, StepOutcome};
use whirl::harmonic::response::continue_response;
use whirl::harmonic::{HarmonicBalance, HarmonicOptions};
use whirl::linalg::Lu;
use whirl::models::nonlinear::{Attachment, PolynomialSpring};
use whirl::models::{duffing, MechanicalModel};
use whirl::system::{LocalNonlinearity, ParamId, Residual, Silent};

/// A fixed–free chain of 50 unit masses, unit springs and cubic springs between neighbours.
pub fn chain(n: usize) -> MechanicalModel {
    let m = faer::Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 });
    let k = faer::Mat::from_fn(n, n, |i, j| {
        if i == j {
            if i + 1 == n {
                1.0
            } else {
                2.0
            }
        } else if i.abs_diff(j) == 1 {
            -1.0
        } else {
            0.0
        }
    });
    let c = faer::Mat::from_fn(n, n, |i, j| {
        0.01 * k[(i, j)] + if i == j { 0.01 } else { 0.0 }
    });
    let mut el: Vec<Box<dyn LocalNonlinearity>> = vec![Box::new(PolynomialSpring::cubic(
        Attachment::Grounded(0),
        0.5,
    ))];
    for i in 0..n - 1 {
        el.push(Box::new(PolynomialSpring::cubic(
            Attachment::Between(i, i + 1),
            0.5,
        )));
    }
    let mut f = vec![0.0; n];
    f[n - 1] = 0.01;
    MechanicalModel::new(m, c, k, el, f)
}

fn duffing_frf(c: &mut Criterion) {
    whirl::linalg::init_single_threaded();
    c.bench_function("duffing_frf_H7_0.5-2.5", |b| {
        b.iter(|| {
            let curve = continue_response(
                duffing(1.0, 0.05, 1.0, 0.5, 0.2),
                &HarmonicOptions::default(),
                &ContinuationOptions::default(),
                ParamId::omega(),
                0.5,
                2.5,
                0.0,
                0,
                &mut Silent,
            );
            assert_eq!(curve.events.len(), 2);
            black_box(curve)
        })
    });
}

fn chain_step(c: &mut Criterion) {
    whirl::linalg::init_single_threaded();
    let opts = HarmonicOptions {
        harmonics: 5,
        ..Default::default()
    };
    let mut hb = HarmonicBalance::new(chain(50), &opts, ParamId::omega(), 0.0);
    let nd = hb.dim();
    let x0 = hb.linear_guess(0.05);
    let mut j = faer::Mat::zeros(nd + 1, nd + 1);
    hb.jacobian_into(&x0, 0.05, j.as_mut().submatrix_mut(0, 0, nd, nd));
    for i in 0..=nd {
        j[(i, nd)] = 1.0;
        j[(nd, i)] = 1.0;
    }
    let mut lu = Lu::new(nd + 1);
    c.bench_function("chain50_H5_lu", |b| {
        b.iter(|| lu.factor(black_box(j.as_ref())))
    });
    let copts = ContinuationOptions {
        stability: false,
        max_steps: usize::MAX,
        ..Default::default()
    };
    // Steps of a real branch, restarted whenever it ends; only step() is timed.
    c.bench_function("chain50_H5_continuation_step", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let mut silent = Silent;
                let mut palc = Palc::new(&mut hb, copts.clone(), 0.05, 0.5, "omega", &mut silent);
                palc.init(x0.clone());
                while left > 0 {
                    let t = Instant::now();
                    let out = palc.step();
                    total += t.elapsed();
                    left -= 1;
                    if out != StepOutcome::Continue {
                        break;
                    }
                }
            }
            total
        })
    });
}

/// Hill stability of a point of the 50-DOF chain's branch (H = 5, 551 unknowns): shift-invert
/// Arnoldi (what the continuation uses at this size) against the dense QR of the 1100 × 1100
/// companion matrix.
fn chain_hill(c: &mut Criterion) {
    whirl::linalg::init_single_threaded();
    let opts = HarmonicOptions {
        harmonics: 5,
        ..Default::default()
    };
    let copts = ContinuationOptions {
        stability: false,
        ..Default::default()
    };
    let curve = continue_response(
        chain(50),
        &opts,
        &copts,
        ParamId::omega(),
        0.05,
        0.3,
        0.0,
        49,
        &mut Silent,
    );
    let end = curve.points.last().expect("a branch");
    let (x, w) = (end.coefficients.clone(), end.parameter);
    let mut hb = HarmonicBalance::new(chain(50), &opts, ParamId::omega(), 0.0);
    assert!(hb.hill_by_arnoldi());
    c.bench_function("chain50_H5_hill_arnoldi", |b| {
        b.iter(|| black_box(hb.floquet_multipliers(black_box(&x), w)))
    });
    c.bench_function("chain50_H5_hill_dense", |b| {
        b.iter(|| black_box(whirl::harmonic::hill::floquet_multipliers(&mut hb, &x, w)))
    });
}

/// The damped 2-DOF benchmark of studies/two_dof_manifold.toml.
fn benchmark() -> MechanicalModel {
    let mat = |r: [[f64; 2]; 2]| faer::Mat::from_fn(2, 2, |i, j| r[i][j]);
    MechanicalModel::new(
        mat([[1.0, 0.0], [0.0, 1.0]]),
        mat([[0.02, -0.01], [-0.01, 0.02]]),
        mat([[2.0, -1.0], [-1.0, 2.0]]),
        vec![Box::new(PolynomialSpring::cubic(
            Attachment::Grounded(0),
            0.5,
        ))],
        vec![0.01, 0.0],
    )
}

fn invariant_manifold(c: &mut Criterion) {
    use whirl::nnm::galerkin::{galerkin, GalerkinOptions};
    use whirl::nnm::manifold::{expand, Style};
    whirl::linalg::init_single_threaded();
    let model = benchmark();
    c.bench_function("manifold_asymptotic_order7_2dof", |b| {
        b.iter(|| black_box(expand(&model, 1, 7, Style::NormalForm).unwrap()))
    });
    let opts = GalerkinOptions {
        harmonics: 9,
        nodes: 12,
        samples: 0,
    };
    c.bench_function("manifold_galerkin_H9_N12_2dof", |b| {
        b.iter(|| black_box(galerkin(&model, 1, 1.2, None, &opts).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = duffing_frf, chain_step
}

criterion_group! {
    name = manifolds;
    config = Criterion::default().sample_size(10);
    targets = invariant_manifold, chain_hill
}
criterion_main!(benches, manifolds);
