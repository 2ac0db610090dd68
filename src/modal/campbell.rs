//! Campbell diagrams: the modes followed over a speed range by shape correlation (the modal
//! assurance criterion between neighbouring speeds, never by sorting the frequencies), with
//! their whirl directions and the critical speeds where a mode's damped frequency meets an
//! excitation order n × Ω.

use super::critical_speeds::{critical_speeds, CriticalSpeed as Crit};
use super::modal::{mac, modes, ModalError, ModalOptions, Mode, Whirl, SCHEMA_VERSION};
use crate::fe::Rotor;
use crate::system::Status;
use serde::{Deserialize, Serialize};

pub use super::critical_speeds::CriticalSpeed;

/// Options of a Campbell diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct CampbellOptions {
    /// Number of tracked modes.
    pub modes: usize,
    /// Excitation orders n of the n × Ω lines (1 = synchronous).
    pub orders: Vec<f64>,
}

impl Default for CampbellOptions {
    fn default() -> Self {
        CampbellOptions {
            modes: 6,
            orders: vec![1.0],
        }
    }
}

/// One tracked mode at one speed: a row of the CSV.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampbellPoint {
    /// Spin speed Ω [rad/s].
    pub speed: f64,
    /// Mode number: the tracks present at the first speed are 0, 1, … by damped frequency
    /// there; a track that loses its mode (continuity below one half) ends, and the mode it
    /// continues with gets the next free number (in order of the speed where it begins), so a
    /// number always denotes one continuously followed mode.
    pub mode: usize,
    /// ω_n [rad/s].
    pub natural_frequency: f64,
    /// ω_d [rad/s].
    pub damped_frequency: f64,
    /// ζ.
    pub damping_ratio: f64,
    /// Logarithmic decrement.
    pub log_dec: f64,
    /// Whirl direction.
    pub whirl: Whirl,
    /// MAC of the shape with the shape matched to the same tracking slot at the previous speed
    /// (1 at the first speed): below one half the slot has jumped to another mode (one that
    /// entered the lowest modes as the tracked one left them) and this point is the first of a
    /// new mode number.
    #[serde(default = "unit")]
    pub continuity: f64,
}

fn unit() -> f64 {
    1.0
}

impl CampbellPoint {
    fn of(speed: f64, mode: usize, m: &Mode, continuity: f64) -> Self {
        CampbellPoint {
            continuity,
            speed,
            mode,
            natural_frequency: m.natural_frequency,
            damped_frequency: m.damped_frequency,
            damping_ratio: m.damping_ratio,
            log_dec: m.log_dec,
            whirl: m.whirl,
        }
    }
}

/// The result of `kind = "campbell"` (and `critical_speeds`, `stability`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampbellResult {
    /// Format version.
    pub schema_version: u32,
    /// `campbell`, `critical_speeds` or `stability`.
    pub kind: String,
    /// How the run ended.
    pub status: Status,
    /// The speeds [rad/s].
    pub speeds: Vec<f64>,
    /// The excitation orders drawn.
    pub orders: Vec<f64>,
    /// Rows: every tracked mode at every speed, speed-major.
    pub points: Vec<CampbellPoint>,
    /// Where tracked modes meet the n × Ω lines.
    pub critical_speeds: Vec<Crit>,
    /// Threshold speed of instability [rad/s] (`stability` only; `None` if stable throughout).
    #[serde(default)]
    pub threshold_speed: Option<f64>,
}

impl CampbellResult {
    /// A successful, still empty result of `kind` over `speeds` with the excitation `orders`.
    pub fn new(kind: &str, speeds: &[f64], orders: &[f64]) -> Self {
        CampbellResult {
            schema_version: SCHEMA_VERSION,
            kind: kind.into(),
            status: Status::Success,
            speeds: speeds.to_vec(),
            orders: orders.to_vec(),
            points: Vec::new(),
            critical_speeds: Vec::new(),
            threshold_speed: None,
        }
    }
}

/// Tracking slots: `tracks[t][k]` is the mode slot t holds at `speeds[k]`, `None` where it
/// holds none (fewer oscillatory modes there than slots: strong damping turns modes into
/// overdamped, real eigenvalue pairs, which are not modes with a frequency).
pub type Tracks = Vec<Vec<Option<Mode>>>;

/// Follows `count` modes over `speeds`; `tracks[t][k]` is mode t at `speeds[k]`.
///
/// Tracking starts at the highest speed, where gyroscopic splitting separates the forward
/// and backward modes that are double at rest, and steps down; candidates at each speed are
/// the `count + 4` lowest modes, matched greedily by decreasing MAC with the previous speed.
/// Tracks are then numbered by damped frequency at the first speed.
pub fn track(rotor: &mut Rotor, speeds: &[f64], count: usize) -> Result<Tracks, (f64, ModalError)> {
    let old = rotor.speed();
    let result = track_inner(rotor, speeds, count);
    rotor.set_speed(old);
    result
}

fn track_inner(
    rotor: &mut Rotor,
    speeds: &[f64],
    count: usize,
) -> Result<Tracks, (f64, ModalError)> {
    use rayon::prelude::*;
    let candidates = ModalOptions { modes: count + 4 };
    // The modes at every speed are independent: solved in parallel, one contiguous chunk of
    // speeds per thread (each on its own copy of the rotor), then tracked in order, so the
    // result does not depend on the thread count.
    let chunk = speeds
        .len()
        .div_ceil(rayon::current_num_threads().max(1))
        .max(1);
    let all: Vec<Result<Vec<Mode>, (f64, ModalError)>> = speeds
        .par_chunks(chunk)
        .flat_map_iter(|part| {
            let mut r = rotor.clone();
            part.iter()
                .map(|&speed| {
                    r.set_speed(speed);
                    modes(&r, &candidates).map_err(|e| (speed, e))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let per_speed = all.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(follow(per_speed, count))
}

/// Tracks `count` modes through the candidate modes of each speed (`per_speed[k]`, lowest
/// first, in speed order): from the last speed down, matched by [`assign`], then numbered by
/// damped frequency at the first speed (backward before forward on a tie).
///
/// A speed need not have `count` candidates: where strong damping has made some modes
/// overdamped (real eigenvalues, no frequency) there are fewer, and the slots left without a
/// match are empty there; an empty slot takes the lowest candidate left over at a later step
/// (a new mode number, see [`numbering`]).
pub(crate) fn follow(per_speed: Vec<Vec<Mode>>, count: usize) -> Tracks {
    let mut all = per_speed.into_iter().rev();
    let mut first = all.next().unwrap_or_default();
    first.truncate(count);
    let mut tracks: Tracks = first.into_iter().map(|m| vec![Some(m)]).collect();
    for cand in all {
        let prev: Vec<Option<&Mode>> = tracks
            .iter()
            .map(|t| t.last().expect("non-empty").as_ref())
            .collect();
        let picks = assign(&prev, &cand);
        let mut cand: Vec<Option<Mode>> = cand.into_iter().map(Some).collect();
        for (t, p) in picks.into_iter().enumerate() {
            tracks[t].push(p.and_then(|p| cand[p].take()));
        }
    }
    for t in &mut tracks {
        t.reverse();
    }
    // Slots holding a mode at the first speed by its damped frequency there, then the others
    // by the speed where their first mode appears.
    let key = |t: &Vec<Option<Mode>>| {
        let k = t.iter().position(Option::is_some).unwrap_or(t.len());
        let m = t.get(k).and_then(Option::as_ref);
        (
            k,
            m.map_or(f64::INFINITY, |m| m.damped_frequency),
            m.is_some_and(|m| m.whirl != Whirl::Backward),
        )
    };
    tracks.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.cmp(&kb.2))
    });
    tracks
}

/// Greedy assignment of candidates to previous modes by decreasing MAC (ties by frequency):
/// the candidate of each slot, `None` when none is left for it. Slots without a previous mode
/// (`None`) then take the candidates left over, lowest first.
pub(crate) fn assign(prev: &[Option<&Mode>], cand: &[Mode]) -> Vec<Option<usize>> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (t, p) in prev.iter().enumerate() {
        let Some(p) = p else { continue };
        for (c, m) in cand.iter().enumerate() {
            let closeness = 1e-6
                / (1.0
                    + (m.damped_frequency - p.damped_frequency).abs()
                        / p.natural_frequency.max(1e-12));
            pairs.push((mac(&p.shape, &m.shape) + closeness, t, c));
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out = vec![None; prev.len()];
    let mut used = vec![false; cand.len()];
    for (_, t, c) in pairs {
        if out[t].is_none() && !used[c] {
            out[t] = Some(c);
            used[c] = true;
        }
    }
    let mut left = (0..cand.len()).filter(|&c| !used[c]);
    for (t, p) in prev.iter().enumerate() {
        if p.is_none() {
            out[t] = left.next();
        }
    }
    out
}

/// A Campbell diagram over `speeds` [rad/s] (increasing) with critical speeds located.
pub fn campbell(rotor: &mut Rotor, speeds: &[f64], options: &CampbellOptions) -> CampbellResult {
    let mut result = CampbellResult::new("campbell", speeds, &options.orders);
    match track(rotor, speeds, options.modes) {
        Ok(tracks) => diagram_into(&mut result, rotor, &tracks, &options.orders),
        Err((at, _)) => result.status = Status::NonFinite { at },
    }
    result
}

/// Fills `result` (its `speeds` set) from `tracks`: the numbered rows and the critical
/// speeds, refined on `rotor`.
pub(crate) fn diagram_into(
    result: &mut CampbellResult,
    rotor: &mut Rotor,
    tracks: &[Vec<Option<Mode>>],
    orders: &[f64],
) {
    let speeds = &result.speeds;
    let (numbers, _) = numbering(tracks);
    let mut crit = critical_speeds(rotor, speeds, tracks, orders);
    for c in &mut crit {
        c.mode = crossing_number(speeds, tracks, &numbers, c);
    }
    result.points = rows(speeds, tracks);
    result.critical_speeds = crit;
}

/// The mode number of a critical speed found on tracking slot `c.mode`: the slot's number
/// on the bracketing interval, or where the slot jumps inside it, the number at the end
/// nearer the crossing (the end the refinement followed the mode from).
fn crossing_number(
    speeds: &[f64],
    tracks: &[Vec<Option<Mode>>],
    numbers: &[Vec<usize>],
    c: &Crit,
) -> usize {
    let t = c.mode;
    if speeds.len() < 2 {
        return numbers[t][0];
    }
    let k = speeds
        .iter()
        .rposition(|&s| s <= c.speed)
        .unwrap_or(0)
        .min(speeds.len() - 2);
    if numbers[t][k] == numbers[t][k + 1] {
        return numbers[t][k];
    }
    // A crossing is only found between two speeds where the slot holds a mode.
    let g = |k: usize| {
        tracks[t][k].as_ref().map_or(f64::INFINITY, |m| {
            (m.damped_frequency - c.order * speeds[k]).abs()
        })
    };
    if g(k) < g(k + 1) {
        numbers[t][k]
    } else {
        numbers[t][k + 1]
    }
}

/// Mode numbers and continuities of the tracks: `numbers[t][k]`, `continuity[t][k]` for slot
/// t at speed k. Slot t starts as mode t; where its continuity drops below one half it starts
/// a new number, counted on from the number of slots holding a mode at the first speed, in
/// order of speed (then slot). A mode in a slot that was empty at the speed before has
/// continuity 0 (a new number); where the slot is empty the entries mean nothing.
pub(crate) fn numbering(tracks: &[Vec<Option<Mode>>]) -> (Vec<Vec<usize>>, Vec<Vec<f64>>) {
    let len = tracks.first().map_or(0, |t| t.len());
    let mut numbers: Vec<Vec<usize>> = (0..tracks.len()).map(|t| vec![t; len]).collect();
    let mut continuity: Vec<Vec<f64>> = vec![vec![1.0; len]; tracks.len()];
    let mut next = tracks.iter().filter(|t| t[0].is_some()).count();
    let mut current: Vec<usize> = (0..tracks.len()).collect();
    for k in 1..len {
        for (t, tr) in tracks.iter().enumerate() {
            let Some(now) = &tr[k] else { continue };
            let c = tr[k - 1]
                .as_ref()
                .map_or(0.0, |p| mac(&p.shape, &now.shape));
            continuity[t][k] = c;
            if c < 0.5 {
                current[t] = next;
                next += 1;
            }
            numbers[t][k] = current[t];
        }
    }
    (numbers, continuity)
}

/// The CSV rows of tracked modes, speed-major, numbered by [`numbering`].
pub(crate) fn rows(speeds: &[f64], tracks: &[Vec<Option<Mode>>]) -> Vec<CampbellPoint> {
    let (numbers, continuity) = numbering(tracks);
    let mut out = Vec::with_capacity(speeds.len() * tracks.len());
    for (k, &s) in speeds.iter().enumerate() {
        for (t, tr) in tracks.iter().enumerate() {
            if let Some(m) = &tr[k] {
                out.push(CampbellPoint::of(s, numbers[t][k], m, continuity[t][k]));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::C64;

    fn mode_with(shape: [f64; 2], wd: f64) -> Mode {
        Mode {
            eigenvalue: [-1.0, wd],
            natural_frequency: wd,
            damped_frequency: wd,
            damping_ratio: 0.0,
            log_dec: 0.0,
            whirl: Whirl::Forward,
            orbits: Vec::new(),
            shape: shape.iter().map(|&x| C64::new(x, 0.0)).collect(),
        }
    }

    /// Hand-built tracks (reference: the MAC of real unit vectors is cos² of their angle):
    /// slot 0 keeps shape (1, 0) then turns to (0, 1) at the third speed (MAC 0, a jump); slot 1
    /// turns by 30° a step (MAC 0.75, continuous). Slot 0's jump starts mode 2 there.
    #[test]
    fn a_track_that_loses_its_mode_starts_a_new_mode_number() {
        let c = |deg: f64| [deg.to_radians().cos(), deg.to_radians().sin()];
        let tracks: Tracks = vec![
            vec![
                mode_with([1.0, 0.0], 10.0),
                mode_with([1.0, 0.0], 11.0),
                mode_with([0.0, 1.0], 30.0),
                mode_with([0.0, 1.0], 31.0),
            ],
            vec![
                mode_with(c(0.0), 20.0),
                mode_with(c(30.0), 21.0),
                mode_with(c(60.0), 22.0),
                mode_with(c(90.0), 23.0),
            ],
        ]
        .into_iter()
        .map(|t| t.into_iter().map(Some).collect())
        .collect();
        let (numbers, continuity) = numbering(&tracks);
        assert_eq!(numbers, vec![vec![0, 0, 2, 2], vec![1, 1, 1, 1]]);
        assert!(continuity[0][2] < 1e-30 && (continuity[1][2] - 0.75).abs() < 1e-12);
        let speeds = [0.0, 1.0, 2.0, 3.0];
        let pts = rows(&speeds, &tracks);
        let modes: Vec<usize> = pts.iter().map(|p| p.mode).collect();
        assert_eq!(modes, [0, 1, 0, 1, 2, 1, 2, 1]);
        // A crossing found on slot 0 inside the jump interval belongs to the end nearer it.
        let crit = |speed: f64| Crit {
            speed,
            frequency: speed,
            mode: 0,
            order: 10.0,
            whirl: Whirl::Forward,
        };
        // g = ω_d − 10 Ω: 11 − 10 = 1 at speed 1, 30 − 20 = 10 at speed 2: speed 1 is nearer.
        assert_eq!(crossing_number(&speeds, &tracks, &numbers, &crit(1.5)), 0);
        assert_eq!(crossing_number(&speeds, &tracks, &numbers, &crit(2.5)), 2);
    }

    /// ROSS's compressor (tests/data/ross): seal-dominated modes enter the lowest eight as the
    /// speed rises. Reference: ROSS 3.0.0 `run_campbell(linspace(0, 1000, 31), frequencies=8)`
    /// (tests/ross_compressor.rs, /work/refs/ross_reference.md), whose eighth and seventh
    /// frequencies at 666.67 rad/s, 1113.435773485877 and 1120.342446060959 rad/s, are not
    /// continuations of modes present at rest. Whirl must carry them under mode numbers ≥ 8
    /// (new tracks), to 1e-8 as the Campbell test; every mode number is one run of speeds whose
    /// points after the first all have continuity ≥ 0.5.
    #[test]
    fn compressor_modes_entering_the_diagram_get_new_numbers() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/ross/compressor_example.toml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let mut r = crate::fe::ross::load(path, &text).unwrap();
        let speeds: Vec<f64> = (0..31).map(|k| 1000.0 * k as f64 / 30.0).collect();
        let c = campbell(
            &mut r,
            &speeds,
            &CampbellOptions {
                modes: 8,
                orders: vec![1.0],
            },
        );
        assert!(c.status.is_success());
        for wd in [1113.435773485877, 1120.342446060959] {
            let p = c
                .points
                .iter()
                .filter(|p| (p.speed - speeds[20]).abs() < 1e-9)
                .min_by(|a, b| {
                    (a.damped_frequency - wd)
                        .abs()
                        .total_cmp(&(b.damped_frequency - wd).abs())
                })
                .unwrap();
            assert!((p.damped_frequency - wd).abs() < 1e-8 * wd, "{p:?}");
            assert!(p.mode >= 8, "{p:?}");
        }
        let last = c.points.iter().map(|p| p.mode).max().unwrap();
        for m in 0..=last {
            let idx: Vec<usize> = c
                .points
                .iter()
                .filter(|p| p.mode == m)
                .map(|p| speeds.iter().position(|&s| s == p.speed).unwrap())
                .collect();
            assert!(!idx.is_empty(), "mode {m} unused");
            assert!(
                idx.windows(2).all(|w| w[1] == w[0] + 1),
                "mode {m}: {idx:?}"
            );
            let pts: Vec<&CampbellPoint> = c.points.iter().filter(|p| p.mode == m).collect();
            assert!(pts[1..].iter().all(|p| p.continuity >= 0.5), "mode {m}");
            assert!(
                m < 8 || pts[0].continuity < 0.5,
                "mode {m} starts without a jump"
            );
        }
        for cs in &c.critical_speeds {
            assert!(cs.mode <= last);
        }
    }

    /// Regression (issue 14): a 4-element shaft with strong viscous internal damping
    /// (η = 1e-2 s) has, at some speeds, fewer oscillatory modes (Im λ > 0) than the slots
    /// tracked: η K overdamps the high FE modes into real eigenvalue pairs, and how many
    /// depends on the speed (the circulatory Ω η K_c term). Tracking used to assume `count`
    /// candidates at every speed and indexed with usize::MAX. Now the slots left without a
    /// mode are empty there: the diagram must succeed, every point be a finite oscillatory mode
    /// (ω_d > 0), and each mode number still be one run of consecutive speeds whose points
    /// after the first all have continuity ≥ 0.5.
    #[test]
    fn overdamped_modes_leave_slots_empty_instead_of_breaking_tracking() {
        use crate::fe::{Bearing, Material, ShaftElement};
        let steel = Material {
            density: 7810.0,
            youngs_modulus: 211e9,
            shear_modulus: 81.2e9,
        };
        let mut el = ShaftElement::new(0.5 / 4.0, 0.02, 0.0, steel);
        el.internal_damping = 1e-2;
        let b = |node| Bearing::constant(node, [1e8, 0.0, 0.0, 1e8], [0.0; 4]);
        let mut r = Rotor::new(vec![el; 4], vec![], vec![b(0), b(4)]).unwrap();
        let speeds: Vec<f64> = (0..31).map(|k| 20.0 * k as f64).collect();
        // The premise: the number of oscillatory modes changes over the speed range and is
        // below the 6 + 4 candidates asked for somewhere.
        let counts: Vec<usize> = speeds
            .iter()
            .map(|&s| {
                r.set_speed(s);
                modes(&r, &ModalOptions { modes: 10 }).unwrap().len()
            })
            .collect();
        assert!(counts.iter().any(|&c| c < 6), "{counts:?}");
        let c = campbell(&mut r, &speeds, &CampbellOptions::default());
        assert!(c.status.is_success(), "{:?}", c.status);
        assert!(!c.points.is_empty());
        assert!(c
            .points
            .iter()
            .all(|p| p.damped_frequency > 0.0 && p.damping_ratio.is_finite()));
        let last = c.points.iter().map(|p| p.mode).max().unwrap();
        for m in 0..=last {
            let pts: Vec<&CampbellPoint> = c.points.iter().filter(|p| p.mode == m).collect();
            let idx: Vec<usize> = pts
                .iter()
                .map(|p| speeds.iter().position(|&s| s == p.speed).unwrap())
                .collect();
            assert!(
                idx.windows(2).all(|w| w[1] == w[0] + 1),
                "mode {m}: {idx:?}"
            );
            assert!(pts.iter().skip(1).all(|p| p.continuity >= 0.5), "mode {m}");
        }
        let st = crate::modal::stability(&mut r, &speeds, 6);
        assert!(st.status.is_success(), "{:?}", st.status);
    }

    /// Hand-built: three slots, and a middle speed with only one candidate (shape (0, 1), the
    /// mode of the slot at ω_d ≈ 20). The other two slots are empty there; going down to the
    /// first speed the empty slot whose mode left takes the candidate left over. A mode after a
    /// gap is a new mode number (continuity 0: nothing says it is the one that left).
    #[test]
    fn a_speed_with_fewer_candidates_than_slots_leaves_slots_empty() {
        let per_speed = vec![
            vec![mode_with([1.0, 0.0], 10.0), mode_with([0.0, 1.0], 20.0)],
            vec![mode_with([0.0, 1.0], 21.0)],
            vec![
                mode_with([1.0, 0.0], 12.0),
                mode_with([0.0, 1.0], 22.0),
                mode_with([1.0, 1.0], 30.0),
            ],
        ];
        let tracks = follow(per_speed, 3);
        let present: Vec<Vec<bool>> = tracks
            .iter()
            .map(|t| t.iter().map(Option::is_some).collect())
            .collect();
        // By damped frequency at the first speed (10, 20), then the slot appearing later.
        assert_eq!(
            present,
            vec![
                vec![true, false, true],
                vec![true, true, true],
                vec![false, false, true],
            ]
        );
        let pts = rows(&[0.0, 1.0, 2.0], &tracks);
        assert_eq!(pts.len(), 6);
        let point = |speed: f64, wd: f64| {
            pts.iter()
                .find(|p| p.speed == speed && p.damped_frequency == wd)
                .unwrap()
        };
        let numbers: Vec<usize> = [
            (0.0, 10.0),
            (0.0, 20.0),
            (1.0, 21.0),
            (2.0, 22.0),
            (2.0, 12.0),
            (2.0, 30.0),
        ]
        .iter()
        .map(|&(s, w)| point(s, w).mode)
        .collect();
        assert_eq!(numbers, [0, 1, 1, 1, 2, 3]);
        assert_eq!(point(2.0, 12.0).continuity, 0.0);
        assert_eq!(point(1.0, 21.0).continuity, 1.0);
    }
}
