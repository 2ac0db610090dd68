//! Hardening of the numerics (issue 14): inputs and runs that used to panic, take gigabytes or
//! succeed with garbage. Each test names the failure it guards against.

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

/// Counts the bytes live on the calling thread and their peak, so that a test can measure
/// what one library call allocates (other test threads do not disturb it; a thread-local
/// `Cell` with a constant initialiser needs no allocation itself).
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn note(delta: isize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size() as isize);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size as isize - layout.size() as isize);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// The peak of bytes live on this thread while `f` runs, above what was live before.
fn peak_bytes<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let out = f();
    let peak = PEAK.with(Cell::get);
    (out, (peak - base).max(0) as usize)
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file
}

fn summary(out_dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap()
}

/// A lateral steel shaft of `elements` elements, 20 m long, 50 mm, pinned at both ends.
fn long_shaft(elements: usize, analysis: &str) -> String {
    format!(
        "name = \"long\"\n[model]\nkind = \"rotor\"\n\
         material = {{ density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }}\n\
         shaft = [ {{ length = 20.0, outer_diameter = 0.05, elements = {elements} }} ]\n\
         bearings = [ {{ node = 0, kxx = 1e8, kyy = 1e8 }}, {{ node = {elements}, kxx = 1e8, kyy = 1e8 }} ]\n\
         [[analysis]]\nname = \"a\"\n{analysis}"
    )
}

/// Item 1. Resolving a rotor study used to build the rotating-frame form of every rotor
/// (for a possible `stability_map`) with three dense n × n matrices: 1.5 GB to check
/// studies/line_shaft.toml, 9.4 GB for 5000 elements, an aborted 51 GB allocation for
/// 20 000. A rotor keeps triplets (O(nnz)); resolving one must not allocate as much as one
/// dense matrix of its order. Here 1000 elements (4004 DOF, one dense matrix 128 MB): the whole
/// resolve must stay below that.
#[test]
fn resolving_a_large_rotor_makes_no_dense_matrix() {
    let n = 4 * 1001;
    let dense = n * n * std::mem::size_of::<f64>();
    for analysis in [
        "kind = \"modal\"\nspeed = 0.0\n",
        "kind = \"unbalance_response\"\nspeed = [10.0, 100.0]\nunbalance = [ { node = 3, magnitude = 1e-4 } ]\n",
    ] {
        let text = long_shaft(1000, analysis);
        let (study, peak) = peak_bytes(|| whirl::study::resolve("long.toml", &text));
        let study = study.unwrap_or_else(|e| panic!("{e}"));
        let whirl::study::dynamics::Model::Rotor(r) = &study.model else {
            panic!("a rotor")
        };
        assert!(!r.rotor.has_dense_matrices());
        println!("resolve: peak {peak} B against one dense matrix {dense} B");
        assert!(peak < dense / 4, "resolve allocated {peak} B (dense: {dense} B)");
    }
}

/// Item 1, at the CLI: `whirl check` on a 20 000-element rotor (documented limit 100 000)
/// used to abort on a 51 GB allocation. It must succeed (exit 0); it takes 0.3 s and 0.1 GB
/// (triplets and their pattern).
#[test]
fn checking_a_20000_element_rotor_succeeds() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(
        tmp.path(),
        "big.toml",
        &long_shaft(20_000, "kind = \"modal\"\nspeed = 0.0\n"),
    );
    support::assert_checks(&file);
}

/// Item 2. Shooting (and the period-doubling cascade, which shares its checks) continued in ω
/// from a `range` that starts at ω ≤ 0 used to panic (`validated`: the model has no forcing
/// period at ω = 0). ω must be > 0 on the whole range: refused at the offending element of
/// `range` (line 10 of the beam study, 8 of the pendulum one), exit 2, nothing written.
#[test]
fn shooting_in_omega_from_zero_or_below_is_refused_at_the_range() {
    let beam = |range: &str, kind: &str| {
        format!(
            "name = \"b\"\n[model]\nkind = \"thin_walled_beam\"\nforcing_amplitude = 0.7\nomega = 85.0\n\
             [[analysis]]\nkind = \"{kind}\"\nname = \"s\"\nparameter = \"omega\"\nrange = {range}\n"
        )
    };
    let pendulum = |range: &str| {
        format!(
            "name = \"p\"\n[model]\nkind = \"spatial_pendulum\"\nspin_speed = 6.0\nswing_damping = 0.27\n\
             omega = 4.3\ntorque_amplitude = 0.65\n[[analysis]]\nkind = \"shooting\"\nname = \"s\"\n\
             parameter = \"omega\"\nrange = {range}\n"
        )
    };
    let cases: Vec<(String, &str, &str)> = vec![
        (beam("[0.0, 95.0]", "shooting"), "10:10", "expected ω > 0"),
        (beam("[-1.0, 95.0]", "shooting"), "10:10", "expected ω > 0"),
        (beam("[95.0, 0.0]", "shooting"), "10:16", "expected ω > 0"),
        (
            beam("[0.0, 95.0]", "period_doubling_cascade"),
            "10:10",
            "expected ω > 0",
        ),
        (pendulum("[0.0, 5.0]"), "12:10", "expected ω > 0"),
        (pendulum("[-4.0, 5.0]"), "12:10", "expected ω > 0"),
    ];
    support::assert_rejected(&cases);
}

/// Item 3. `stability` and `campbell` of a 4-element shaft with strong viscous internal
/// damping (η = 1e-2 s) used to panic with an index of usize::MAX in the mode tracking: η K
/// overdamps the high FE modes into real eigenvalues, leaving fewer oscillatory modes than
/// tracked slots at some speeds. Both must run (exit 0) and write every file.
#[test]
fn strongly_internally_damped_shaft_runs_stability_and_campbell() {
    for kind in ["stability", "campbell"] {
        let tmp = tempfile::tempdir().unwrap();
        let text = support::rotor_study(
            "{ length = 0.5, outer_diameter = 0.02, elements = 4, internal_damping = 1e-2 }",
            4,
        )
        .replace(
            "kind = \"modal\"\nspeed = 0.0\n",
            &format!("kind = \"{kind}\"\nspeed = [0.0, 600.0]\n"),
        );
        let file = write(tmp.path(), "damped.toml", &text);
        let out_dir = tmp.path().join("out");
        let (code, err) = support::run(&file, &out_dir);
        assert_eq!(code, Some(0), "{kind}: {err}");
        for ext in ["json", "csv", "svg", "png"] {
            assert!(out_dir.join(format!("m.{ext}")).exists(), "{kind}: m.{ext}");
        }
        support::assert_replots(&out_dir.join("m.json"));
    }
}

/// Item 5. DP5 with `fixed_step = 100` on an oscillator of ω_n = 1 (hλ ≈ 100i, far outside
/// the stability region, |R(hλ)| ≈ 1.7e9 per step) used to report success with |v| ≈ 1e73.
/// The run must end with `unstable_step` (exit 1), keeping the partial result files.
#[test]
fn an_unstable_fixed_step_ends_with_a_status() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(
        tmp.path(),
        "coarse.toml",
        "name = \"coarse\"\n[model]\nkind = \"duffing\"\ndamping = 0.05\nstiffness = 1.0\ncubic = 0.0\n\
         force = 0.2\n[[analysis]]\nname = \"ts\"\nkind = \"time_series\"\nomega = 1.0\n\
         integrator = { fixed_step = 100.0 }\ncomponents = [\"q0\", \"v0\"]\n",
    );
    let out_dir = tmp.path().join("out");
    let (code, err) = support::run(&file, &out_dir);
    assert_eq!(code, Some(1), "{err}");
    let s = summary(&out_dir);
    assert_eq!(s["analyses"][0]["status"], "unstable_step", "{s}");
    assert!(out_dir.join("ts.csv").exists() && out_dir.join("ts.json").exists());
    // A fixed step that DP5 resolves (h = T/100) is not flagged.
    let file = write(
        tmp.path(),
        "fine.toml",
        &std::fs::read_to_string(&file)
            .unwrap()
            .replace("fixed_step = 100.0", "fixed_step = 0.0628"),
    );
    let out_dir = tmp.path().join("fine");
    let (code, err) = support::run(&file, &out_dir);
    assert_eq!(code, Some(0), "{err}");
}

/// Item 6. A rotor with no bearings has rigid-body motions (λ = 0, defective, which rounding
/// splits into tiny eigenvalues of either sign); `stability` used to read one as a mode with
/// ζ = −0.5 and report a threshold at 0 rad/s. Rigid-body modes must be excluded: an undamped
/// free rotor is neutrally stable, so no threshold; no tracked point with a rounding-level
/// "damping ratio" of order one (ζ < −1e-3); and the modal analysis at rest starts at the free
/// shaft's first flexible mode, not at λ ≈ 0: a 1 m, 50 mm free–free steel shaft, Euler–
/// Bernoulli (4.730)² √(EI/ρA)/L² = 22.37 × 64.95 = 1453 rad/s (Timoshenko: 1444, within 2 %).
#[test]
fn a_rotor_without_bearings_has_no_rigid_body_instability() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"free\"\n[model]\nkind = \"rotor\"\n\
         material = { density = 7810.0, youngs_modulus = 211e9, shear_modulus = 81.2e9 }\n\
         shaft = [ { length = 1.0, outer_diameter = 0.05, elements = 10 } ]\nbearings = []\n\
         [[analysis]]\nname = \"st\"\nkind = \"stability\"\nspeed = [0.0, 500.0]\npoints = 11\n\
         [[analysis]]\nname = \"m\"\nkind = \"modal\"\nspeed = 0.0\n";
    let file = write(tmp.path(), "free.toml", text);
    let out_dir = tmp.path().join("out");
    let (code, err) = support::run(&file, &out_dir);
    assert_eq!(code, Some(0), "{err}");
    let st: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("st.json")).unwrap()).unwrap();
    assert!(st["threshold_speed"].is_null(), "{}", st["threshold_speed"]);
    let points = st["points"].as_array().unwrap();
    assert!(!points.is_empty());
    for p in points {
        assert!(p["damping_ratio"].as_f64().unwrap() > -1e-3, "{p}");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("m.json")).unwrap()).unwrap();
    let modes = m["points"].as_array().unwrap();
    let lowest = modes[0]["natural_frequency"].as_f64().unwrap();
    assert!((lowest - 1453.0).abs() < 0.02 * 1453.0, "{lowest}");
}
