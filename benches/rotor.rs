//! Rotordynamic analyses on a 56-node FE rotor (224 DOF), comparable in size and layout to
//! ROSS's compressor example (stepped shaft, three disks, two bearings with speed-dependent
//! coefficients): modal at one speed, a 31-speed Campbell diagram, a 301-speed unbalance
//! response. Short runs: 10 samples each.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use whirl::fe::{Bearing, Coefficient, Disk, Material, Rotor, ShaftElement};
use whirl::modal::{campbell, modal, unbalance_response, CampbellOptions, ModalOptions, Unbalance};

/// 55 elements over 1.2 m: thin ends (80 mm), a thick middle (150/140 mm hollow), three disks.
pub fn rotor56() -> Rotor {
    let steel = Material {
        density: 7810.0,
        youngs_modulus: 211e9,
        shear_modulus: 81.2e9,
    };
    let elements: Vec<ShaftElement> = (0..55)
        .map(|e| {
            if (10..45).contains(&e) {
                ShaftElement::new(1.2 / 55.0, 0.15, 0.14, steel)
            } else {
                ShaftElement::new(1.2 / 55.0, 0.08, 0.0, steel)
            }
        })
        .collect();
    let disks = vec![
        Disk::new(20, 30.0, 0.5, 0.3),
        Disk::new(28, 35.0, 0.6, 0.35),
        Disk::new(36, 30.0, 0.5, 0.3),
    ];
    let speeds = vec![0.0, 500.0, 1000.0, 1500.0];
    let table = |a: f64, b: f64| Coefficient::Table(vec![a, a + b, a + 2.0 * b, a + 3.0 * b]);
    let bearing = |node| Bearing {
        node,
        to_node: None,
        speeds: speeds.clone(),
        stiffness: [
            table(5e7, 1e7),
            table(1e6, 1e6),
            table(-1e6, -1e6),
            table(4e7, 1e7),
        ],
        damping: [
            table(3e4, 1e3),
            Coefficient::Constant(0.0),
            Coefficient::Constant(0.0),
            table(3e4, 1e3),
        ],
    };
    Rotor::new(elements, disks, vec![bearing(5), bearing(50)]).unwrap()
}

fn benches(c: &mut Criterion) {
    whirl::linalg::init_single_threaded();
    let mut g = c.benchmark_group("rotor56");
    g.sample_size(10);
    let mut r = rotor56();
    g.bench_function("modal_one_speed", |b| {
        b.iter(|| black_box(modal(&mut r, 1000.0, &ModalOptions { modes: 12 })))
    });
    let speeds: Vec<f64> = (0..31).map(|k| k as f64 * 50.0).collect();
    g.bench_function("campbell_31_speeds", |b| {
        b.iter(|| black_box(campbell(&mut r, &speeds, &CampbellOptions::default())))
    });
    let freqs: Vec<f64> = (0..301).map(|k| 5.0 * k as f64).collect();
    let u = [Unbalance {
        node: 28,
        magnitude: 1e-3,
        phase: 0.0,
    }];
    g.bench_function("unbalance_301_speeds", |b| {
        b.iter(|| black_box(unbalance_response(&r, &u, &freqs, &[20, 28, 36])))
    });
    g.finish();
}

/// The ROSS compressor example imported from the file ROSS saved (91 shaft elements on 56
/// nodes, 7 disks, 2 bearings + 12 seals with speed tables; 224 lateral DOFs, 336 in ROSS),
/// run as ROSS 3.0.0 was timed in /work/refs/ross_reference.py: modal at 628.32 rad/s
/// (12 modes), a 31-speed Campbell diagram over 0–1000 rad/s (8 modes), a 301-frequency
/// unbalance response over 0–1000 rad/s.
///
/// Measured 2026-12-12 on the shared 2-core machine (load ≈ 2): import 2.4 ms, modal 1.6 ms,
/// Campbell tracks 66 ms (2 threads, the second core mostly busy with other builds; 42 ms when
/// it was free; 65 ms on one), Campbell with critical speeds 89 ms, threshold over 31 speeds
/// 46 ms, unbalance 63 ms (before the Arnoldi rework: modal 8.6 ms, tracks 153 / 268 ms). ROSS on the same model (ross_reference.md): ≈ 3 s per modal run,
/// 5.0 s per 31-speed Campbell, 12.3 s per 301-frequency unbalance at its least loaded
/// (2.3.0); ROSS 3.0.0's run: 5.8 s, 82.8 s, 181.7 s.
fn ross_compressor(c: &mut Criterion) {
    whirl::linalg::init_single_threaded();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ross/compressor_example.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut r = whirl::fe::ross::load(path, &text).unwrap();
    let mut g = c.benchmark_group("ross_compressor");
    g.sample_size(10);
    g.bench_function("import", |b| {
        b.iter(|| black_box(whirl::fe::ross::load(path, &text).unwrap()))
    });
    g.bench_function("modal_one_speed", |b| {
        b.iter(|| {
            black_box(modal(
                &mut r,
                628.3185307179587,
                &ModalOptions { modes: 12 },
            ))
        })
    });
    let speeds: Vec<f64> = (0..31).map(|k| 1000.0 * k as f64 / 30.0).collect();
    let options = CampbellOptions {
        modes: 8,
        orders: vec![1.0],
    };
    g.bench_function("campbell_31_speeds", |b| {
        b.iter(|| black_box(campbell(&mut r, &speeds, &options)))
    });
    // The tracked diagram alone (what ROSS's run_campbell computes), without locating the
    // critical speeds.
    g.bench_function("campbell_31_speeds_tracks_only", |b| {
        b.iter(|| black_box(whirl::modal::campbell::track(&mut r, &speeds, 8).unwrap()))
    });
    // The threshold search alone: max Re λ of the 12 eigenvalues nearest zero at each of the
    // 31 speeds (the compressor is stable up to 1000 rad/s, so no bisection follows).
    g.bench_function("threshold_31_speeds", |b| {
        b.iter(|| black_box(whirl::modal::stability::threshold(&mut r, &speeds, 8)))
    });
    let freqs: Vec<f64> = (0..301).map(|k| 1000.0 * k as f64 / 300.0).collect();
    let u = [Unbalance {
        node: 29,
        magnitude: 1e-3,
        phase: 0.0,
    }];
    g.bench_function("unbalance_301_frequencies", |b| {
        b.iter(|| black_box(unbalance_response(&r, &u, &freqs, &[7, 29])))
    });
    g.finish();
}

/// A uniform line shaft (50 mm, steel) pinned every metre, 100 elements a span: `spans` = 20
/// gives 2000 elements (8004 DOF: one dense matrix would be 512 MB). The analyses use the
/// sparse matrices only (tests/large_rotor.rs). Measured 2026-12-12 (quiet machine): modal
/// 154 ms, 11-speed Campbell 2.9 s (the 20 modes of each span band lie close together, so
/// each speed needs a large Krylov space), 101-frequency unbalance 444 ms.
fn line_shaft(spans: usize) -> Rotor {
    let steel = Material {
        density: 7810.0,
        youngs_modulus: 211e9,
        shear_modulus: 81.2e9,
    };
    let el = ShaftElement::new(0.01, 0.05, 0.0, steel);
    let pins = (0..=spans)
        .map(|k| Bearing::constant(100 * k, [1e14, 0.0, 0.0, 1e14], [10.0, 0.0, 0.0, 10.0]))
        .collect();
    Rotor::new(vec![el; 100 * spans], vec![], pins).unwrap()
}

fn large_rotors(c: &mut Criterion) {
    whirl::linalg::init_single_threaded();
    let mut g = c.benchmark_group("line_shaft");
    g.sample_size(10);
    let mut r = line_shaft(20);
    g.bench_function("2000_elements_modal_6_modes", |b| {
        b.iter(|| black_box(modal(&mut r, 1000.0, &ModalOptions { modes: 6 })))
    });
    let speeds: Vec<f64> = (1..=11).map(|k| 150.0 * k as f64).collect();
    let options = CampbellOptions {
        modes: 6,
        orders: vec![1.0],
    };
    g.bench_function("2000_elements_campbell_11_speeds", |b| {
        b.iter(|| black_box(campbell(&mut r, &speeds, &options)))
    });
    let freqs: Vec<f64> = (0..101).map(|k| 20.0 * k as f64).collect();
    let u = [Unbalance {
        node: 50,
        magnitude: 1e-4,
        phase: 0.0,
    }];
    g.bench_function("2000_elements_unbalance_101_frequencies", |b| {
        b.iter(|| black_box(unbalance_response(&r, &u, &freqs, &[50, 1050])))
    });
    g.finish();
}

/// The two-disk rotor of studies/two_disk_rub.toml meshed into `elements` (a multiple of 3:
/// disks at a third and two thirds, bearings at the ends) with a rub of keys `rub` at the
/// larger disk and an unbalance there, resolved as a study.
fn two_disk(elements: usize, rub: &str) -> whirl::models::MechanicalModel {
    let (d1, d2) = ((elements + 1) / 3, (2 * elements + 1) / 3);
    let text = format!(
        r#"name = "b"
[model]
kind = "rotor"
material = {{ density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }}
shaft = [ {{ length = 1.5, outer_diameter = 0.05, elements = {elements} }} ]
disks = [
  {{ node = {d1}, width = 0.07, outer_diameter = 0.28, inner_diameter = 0.05 }},
  {{ node = {d2}, width = 0.07, outer_diameter = 0.35, inner_diameter = 0.05 }},
]
bearings = [
  {{ node = 0, kxx = 1.0e6, kyy = 0.8e6, cxx = 100.0, cyy = 100.0 }},
  {{ node = {elements}, kxx = 1.0e6, kyy = 0.8e6, cxx = 100.0, cyy = 100.0 }},
]
nonlinear = [ {{ kind = "rub", node = {d2}, {rub} }} ]
loads = [ {{ kind = "unbalance", node = {d2}, magnitude = 1e-4 }} ]
[[analysis]]
name = "hb"
kind = "frf"
parameter = "speed"
range = [10.0, 400.0]
"#
    );
    let study = whirl::study::resolve("b.toml", &text).unwrap();
    study.model.matrix().unwrap().clone()
}

/// The composed model of a bundled study (resolved as `whirl run` does).
fn study_model(name: &str) -> whirl::models::MechanicalModel {
    let path = format!("{}/studies/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let study = whirl::study::load(std::path::Path::new(&path)).unwrap();
    study.model.matrix().unwrap().clone()
}

/// Harmonic balance continued in speed (ω = Ω) with rotor elements: the Jeffcott rub of
/// studies/jeffcott_rub.toml (H = 5, 256 AFT samples, Hill stability, located folds and NS
/// points), the 28-DOF two-disk FE rotor with a non-touching rub and an unbalance (H = 2,
/// without stability), and studies/two_disk_rub.toml's partial rub (H = 5, Hill stability,
/// condensed on the rub's two DOFs).
fn nonlinear_rotors(c: &mut Criterion) {
    use whirl::continuation::ContinuationOptions;
    use whirl::harmonic::response::continue_in_speed;
    use whirl::harmonic::HarmonicOptions;
    use whirl::system::Silent;
    whirl::linalg::init_single_threaded();
    let mut g = c.benchmark_group("nonlinear_rotor");
    g.sample_size(10);
    let rub = study_model("jeffcott_rub");
    let hb = HarmonicOptions {
        harmonics: 5,
        samples: 256,
        ..Default::default()
    };
    g.bench_function("jeffcott_rub_speed_H5_stability", |b| {
        b.iter(|| {
            let opts = ContinuationOptions::default();
            black_box(continue_in_speed(
                rub.clone(),
                &hb,
                &opts,
                150.0,
                700.0,
                1,
                0,
                &mut Silent,
            ))
        })
    });
    let fe = two_disk(
        6,
        "clearance = 1e-2, stiffness = 1e8, friction = 0.2, radius = 0.025",
    );
    let hb2 = HarmonicOptions {
        harmonics: 2,
        ..Default::default()
    };
    // studies/ross_compressor_run_up.toml's integration: 224 DOF, two rubs, an unbalance,
    // 400 → 1050 rad/s in 0.5 s by HHT-α at 100 µs (5000 steps), node 29 read every 1 ms.
    let run_up =
        study_model("ross_compressor_run_up").with_profile(whirl::models::SpeedProfile::Ramp {
            from: 400.0,
            to: 1050.0,
            duration: 0.5,
        });
    g.bench_function("ross_compressor_run_up_5000_newmark_steps_two_rubs", |b| {
        use whirl::time::Stepper;
        b.iter(|| {
            let n = whirl::system::SecondOrderSystem::ndof(&run_up);
            let mut sys = whirl::time::StateSpace::new(run_up.clone(), 1050.0).unwrap();
            let mut nm = whirl::time::Newmark::new(
                n,
                whirl::time::NewmarkOptions {
                    dt: 1e-4,
                    alpha: -0.05,
                    ..Default::default()
                },
            );
            Stepper::start(&mut nm, &mut sys, 0.0, &vec![0.0; 2 * n]).unwrap();
            let mut peak = 0.0f64;
            for k in 1..=500 {
                assert!(Stepper::integrate_to(&mut nm, &mut sys, k as f64 * 1e-3).is_success());
                peak = peak.max(nm.q()[116].abs());
            }
            black_box(peak)
        })
    });
    let partial = study_model("two_disk_rub");
    let hb5 = HarmonicOptions {
        harmonics: 5,
        samples: 128,
        ..Default::default()
    };
    g.bench_function("two_disk_rub_speed_H5_stability_condensed", |b| {
        b.iter(|| {
            let opts = ContinuationOptions {
                step_max: 0.1,
                ..Default::default()
            };
            black_box(continue_in_speed(
                partial.clone(),
                &hb5,
                &opts,
                70.0,
                100.0,
                1,
                16,
                &mut Silent,
            ))
        })
    });
    g.bench_function("two_disk_fe_28dof_speed_H2", |b| {
        b.iter(|| {
            let opts = ContinuationOptions {
                stability: false,
                ..Default::default()
            };
            black_box(continue_in_speed(
                fe.clone(),
                &hb2,
                &opts,
                10.0,
                400.0,
                1,
                16,
                &mut Silent,
            ))
        })
    });
    g.finish();
}

/// Journal bearings: one film force with its Jacobian (a journal off centre with a squeeze
/// velocity, L/D = 0.3) by the short and long closed forms (half-Sommerfeld) and the finite
/// film on its default 60 × 20 grid (full, half-Sommerfeld, Reynolds), and the Jeffcott rotor of
/// `studies/jeffcott_journal_bearings.toml` (28 DOF, two films): its 100-speed equilibrium
/// sweep, and that sweep with the growth at every speed and the Hopf point located.
fn film_bearings(c: &mut Criterion) {
    use whirl::elements::{Cavitation, FiniteFilm, ShortFilm};
    whirl::linalg::init_single_threaded();
    let mut g = c.benchmark_group("film_bearings");
    let film = ShortFilm {
        radius: 0.05,
        length: 0.03,
        clearance: 1e-4,
        viscosity: 0.01,
        cavitation: Cavitation::HalfSommerfeld,
    };
    g.bench_function("short_film_force_and_jacobian", |b| {
        b.iter(|| {
            black_box(film.evaluate(
                black_box(400.0),
                black_box([3e-5, -4e-5]),
                black_box([1e-3, 2e-3]),
                true,
            ))
        })
    });
    g.bench_function("long_film_force_and_jacobian", |b| {
        b.iter(|| {
            black_box(whirl::elements::long_film::evaluate(
                &film,
                black_box(400.0),
                black_box([3e-5, -4e-5]),
                black_box([1e-3, 2e-3]),
                true,
            ))
        })
    });
    let grid = FiniteFilm::new(60, 20);
    for (name, cavitation) in [
        ("finite_film_60x20_full_film", Cavitation::FullFilm),
        (
            "finite_film_60x20_half_sommerfeld",
            Cavitation::HalfSommerfeld,
        ),
        ("finite_film_60x20_reynolds", Cavitation::Reynolds),
    ] {
        let f = ShortFilm { cavitation, ..film };
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(grid.evaluate(
                    &f,
                    black_box(400.0),
                    black_box([3e-5, -4e-5]),
                    black_box([1e-3, 2e-3]),
                    true,
                ))
            })
        });
    }
    g.sample_size(20);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/jeffcott_journal_bearings.toml"
    );
    let study = whirl::study::resolve("jeffcott", &std::fs::read_to_string(path).unwrap()).unwrap();
    let whirl::study::dynamics::Model::Rotor(rm) = &study.model else {
        panic!("a rotor study")
    };
    let model = rm.dynamic.clone().unwrap();
    let speeds: Vec<f64> = (0..100).map(|k| 20.0 + 20.0 * k as f64).collect();
    g.bench_function("jeffcott_equilibrium_100_speeds", |b| {
        b.iter(|| black_box(whirl::modal::equilibria(&model, &speeds)))
    });
    g.bench_function("jeffcott_equilibrium_stability_hopf", |b| {
        b.iter(|| {
            let mut r = whirl::modal::equilibria(&model, &speeds);
            black_box(whirl::modal::oil_whirl::locate_hopf(&model, &mut r))
        })
    });
    g.finish();
}

/// Craig–Bampton bases (static constraint modes and fixed-interface modes by block Lanczos
/// on one sparse Cholesky factor of K_ii) and the projection of every rotor part: the
/// 8004-DOF line shaft to 20 coordinates (mid-span x, y of the first two spans + 16 modes)
/// and to 84 (+ 80 modes, the first band of its 20 spans and more); ROSS's compressor
/// (224 lateral DOF) to 20 (the bearings' x, y + 16 modes).
fn reduction(c: &mut Criterion) {
    use whirl::fe::Dof;
    use whirl::reduce::{Method, ReducedRotor};
    whirl::linalg::init_single_threaded();
    let mut g = c.benchmark_group("craig_bampton");
    g.sample_size(10);
    let shaft = line_shaft(20);
    let mid: Vec<usize> = [50, 150]
        .iter()
        .flat_map(|&n| [shaft.dof(n, Dof::X), shaft.dof(n, Dof::Y)])
        .collect();
    for modes in [16, 80] {
        g.bench_function(format!("line_shaft_8004_dof_to_{}", modes + 4), |b| {
            b.iter(|| {
                black_box(ReducedRotor::new(
                    &shaft,
                    Method::CraigBampton,
                    &mid,
                    modes,
                    0.0,
                ))
            })
        });
    }
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ross/compressor_example.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let comp = whirl::fe::ross::load_with(path, &text, whirl::fe::DofSet::Lateral).unwrap();
    let ends: Vec<usize> = [7, 48]
        .iter()
        .flat_map(|&n| [comp.dof(n, Dof::X), comp.dof(n, Dof::Y)])
        .collect();
    g.bench_function("ross_compressor_224_dof_to_20", |b| {
        b.iter(|| {
            black_box(ReducedRotor::new(
                &comp,
                Method::CraigBampton,
                &ends,
                16,
                0.0,
            ))
        })
    });
    g.finish();
}

/// Harmonic balance of a 10 004-DOF rotor: studies/two_disk_rub.toml's rotor meshed into
/// 2500 elements (the disks at nodes 833 and 1667, the rub at the larger one), continued in
/// speed over 70 → 72 rad/s (16 points, H = 5, 128 AFT samples), condensed on the rub's two
/// DOFs: the other 10 002 are eliminated by one sparse LU per harmonic and speed, and no dense
/// matrix is made. With Hill stability (Arnoldi on the 220 088 companion states) and without.
fn large_condensed_hb(c: &mut Criterion) {
    use whirl::continuation::ContinuationOptions;
    use whirl::harmonic::response::{continue_balance, speed_balance};
    use whirl::harmonic::HarmonicOptions;
    use whirl::system::{SecondOrderSystem, Silent};
    whirl::linalg::init_single_threaded();
    let model = two_disk(
        2500,
        "clearance = 1.0e-4, stiffness = 2.0e6, friction = 0.1, radius = 0.025, smoothing = 2.0e-6",
    );
    assert_eq!(model.ndof(), 10_004);
    let hb = HarmonicOptions {
        harmonics: 5,
        samples: 128,
        ..Default::default()
    };
    let mut g = c.benchmark_group("large_condensed_hb");
    g.sample_size(10);
    for stability in [false, true] {
        let opts = ContinuationOptions {
            stability,
            step_max: 0.1,
            ..Default::default()
        };
        let name = if stability {
            "stability"
        } else {
            "no_stability"
        };
        g.bench_function(format!("rotor_10004_dof_speed_H5_{name}"), |b| {
            b.iter(|| {
                let mut hb = speed_balance(model.clone(), &hb, 70.0, 1).reporting(vec![6668, 6669]);
                black_box(continue_balance(
                    &mut hb,
                    (70.0, 72.0),
                    &opts,
                    6668,
                    &mut Silent,
                ))
            })
        });
    }
    g.finish();
}

criterion_group!(
    rotor,
    benches,
    ross_compressor,
    large_rotors,
    nonlinear_rotors,
    film_bearings,
    reduction,
    large_condensed_hb
);
criterion_main!(rotor);
