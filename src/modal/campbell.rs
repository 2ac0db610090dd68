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
    /// Index of the tracked mode (ordered by frequency at the first speed).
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
    /// MAC of the shape with the same track's shape at the previous speed (1 at the first):
    /// below one half, the track has jumped to another mode (one that entered the lowest
    /// modes as the tracked one left them), and plots break the line there.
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

/// Follows `count` modes over `speeds`; `tracks[t][k]` is mode t at `speeds[k]`.
///
/// Tracking starts at the highest speed, where gyroscopic splitting separates the forward
/// and backward modes that are double at rest, and steps down; candidates at each speed are
/// the `count + 4` lowest modes, matched greedily by decreasing MAC with the previous speed.
/// Tracks are then numbered by damped frequency at the first speed.
pub fn track(
    rotor: &mut Rotor,
    speeds: &[f64],
    count: usize,
) -> Result<Vec<Vec<Mode>>, (f64, ModalError)> {
    let old = rotor.speed();
    let result = track_inner(rotor, speeds, count);
    rotor.set_speed(old);
    result
}

fn track_inner(
    rotor: &mut Rotor,
    speeds: &[f64],
    count: usize,
) -> Result<Vec<Vec<Mode>>, (f64, ModalError)> {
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
    let mut all = all.into_iter().rev();
    let mut first = all.next().expect("at least one speed")?;
    first.truncate(count);
    let mut tracks: Vec<Vec<Mode>> = first.into_iter().map(|m| vec![m]).collect();
    for cand in all {
        let cand = cand?;
        let prev: Vec<&Mode> = tracks
            .iter()
            .map(|t| t.last().expect("non-empty"))
            .collect();
        let picks = assign(&prev, &cand);
        let mut cand: Vec<Option<Mode>> = cand.into_iter().map(Some).collect();
        for (t, p) in picks.into_iter().enumerate() {
            let m = cand[p].take().expect("assigned once");
            tracks[t].push(m);
        }
    }
    for t in &mut tracks {
        t.reverse();
    }
    tracks.sort_by(|a, b| {
        let key = |m: &Mode| (m.damped_frequency, m.whirl != Whirl::Backward);
        let (ka, kb) = (key(&a[0]), key(&b[0]));
        ka.0.total_cmp(&kb.0).then(ka.1.cmp(&kb.1))
    });
    Ok(tracks)
}

/// Greedy assignment of candidates to previous modes by decreasing MAC (ties by frequency).
pub(crate) fn assign(prev: &[&Mode], cand: &[Mode]) -> Vec<usize> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (t, p) in prev.iter().enumerate() {
        for (c, m) in cand.iter().enumerate() {
            let closeness = 1e-6
                / (1.0
                    + (m.damped_frequency - p.damped_frequency).abs()
                        / p.natural_frequency.max(1e-12));
            pairs.push((mac(&p.shape, &m.shape) + closeness, t, c));
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out = vec![usize::MAX; prev.len()];
    let mut used = vec![false; cand.len()];
    for (_, t, c) in pairs {
        if out[t] == usize::MAX && !used[c] {
            out[t] = c;
            used[c] = true;
        }
    }
    out
}

/// A Campbell diagram over `speeds` [rad/s] (increasing) with critical speeds located.
pub fn campbell(rotor: &mut Rotor, speeds: &[f64], options: &CampbellOptions) -> CampbellResult {
    let mut result = CampbellResult {
        schema_version: SCHEMA_VERSION,
        kind: "campbell".into(),
        status: Status::Success,
        speeds: speeds.to_vec(),
        orders: options.orders.clone(),
        points: Vec::new(),
        critical_speeds: Vec::new(),
        threshold_speed: None,
    };
    match track(rotor, speeds, options.modes) {
        Ok(tracks) => {
            result.points = rows(speeds, &tracks);
            result.critical_speeds = critical_speeds(rotor, speeds, &tracks, &options.orders);
        }
        Err((at, _)) => result.status = Status::NonFinite { at },
    }
    result
}

/// The CSV rows of tracked modes, speed-major.
pub(crate) fn rows(speeds: &[f64], tracks: &[Vec<Mode>]) -> Vec<CampbellPoint> {
    let mut out = Vec::with_capacity(speeds.len() * tracks.len());
    for (k, &s) in speeds.iter().enumerate() {
        for (t, tr) in tracks.iter().enumerate() {
            let continuity = if k == 0 {
                1.0
            } else {
                mac(&tr[k - 1].shape, &tr[k].shape)
            };
            out.push(CampbellPoint::of(s, t, &tr[k], continuity));
        }
    }
    out
}
