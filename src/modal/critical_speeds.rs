//! Critical speeds: the spin speeds Ω where a tracked mode's damped frequency equals an
//! excitation order n × Ω, bracketed on the Campbell samples and refined by the Illinois
//! variant of regula falsi on g(Ω) = ω_d(Ω) − n Ω, the mode followed by MAC at each trial.

use super::campbell::assign;
use super::modal::{modes, ModalOptions, Mode, Whirl};
use crate::fe::Rotor;
use serde::{Deserialize, Serialize};

/// A crossing of a mode with the n × Ω line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeed {
    /// Spin speed Ω [rad/s].
    pub speed: f64,
    /// The mode's damped frequency there (= order × speed) [rad/s].
    pub frequency: f64,
    /// Tracked mode index.
    pub mode: usize,
    /// Excitation order n.
    pub order: f64,
    /// Whirl direction of the mode there.
    pub whirl: Whirl,
}

/// Every crossing of every track with every order, refined to ~1e-9 relative (sign changes of
/// ω_d − nΩ where the track jumps between modes are dropped).
pub fn critical_speeds(
    rotor: &mut Rotor,
    speeds: &[f64],
    tracks: &[Vec<Option<Mode>>],
    orders: &[f64],
) -> Vec<CriticalSpeed> {
    let old = rotor.speed();
    let mut out = Vec::new();
    for (t, tr) in tracks.iter().enumerate() {
        for &n in orders {
            for k in 0..speeds.len().saturating_sub(1) {
                // Only between two speeds where the slot holds a mode (none where it is
                // overdamped).
                let (Some(a), Some(b)) = (&tr[k], &tr[k + 1]) else {
                    continue;
                };
                let (ga, gb) = (
                    a.damped_frequency - n * speeds[k],
                    b.damped_frequency - n * speeds[k + 1],
                );
                if ga == 0.0 || ga * gb < 0.0 {
                    let nearest = if ga.abs() < gb.abs() { a } else { b };
                    if let Some((speed, m)) =
                        refine(rotor, n, (speeds[k], ga), (speeds[k + 1], gb), nearest)
                    {
                        out.push(CriticalSpeed {
                            speed,
                            frequency: m.damped_frequency,
                            mode: t,
                            order: n,
                            whirl: m.whirl,
                        });
                    }
                }
            }
        }
    }
    rotor.set_speed(old);
    out.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    out
}

fn follow(rotor: &mut Rotor, speed: f64, like: &Mode) -> Option<Mode> {
    rotor.set_speed(speed);
    let cand = modes(rotor, &ModalOptions { modes: 12 }).ok()?;
    let p = assign(&[Some(like)], &cand)[0]?;
    cand.into_iter().nth(p)
}

fn refine(
    rotor: &mut Rotor,
    n: f64,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
    like: &Mode,
) -> Option<(f64, Mode)> {
    if ga == 0.0 {
        return follow(rotor, a, like).map(|m| (a, m));
    }
    let mut best = None;
    let mut side = 0;
    let mut residual = f64::INFINITY;
    for iteration in 0..40 {
        // Illinois converges superlinearly on a root: still far off after 8 steps means the
        // sign change is a jump of the track, not a crossing.
        if iteration == 8 && residual > 1e-4 {
            return None;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let m = follow(rotor, c, like)?;
        let gc = m.damped_frequency - n * c;
        best = Some((c, m));
        residual = gc.abs() / c.abs().max(1e-12);
        // Converged to the eigen-solver's accuracy (its Ritz residuals are ≤ 1e-10 |λ|).
        if gc == 0.0 || (b - a).abs() <= 1e-12 * c.abs().max(1e-12) || residual < 1e-9 {
            break;
        }
        if gc * gb < 0.0 {
            a = b;
            ga = gb;
            side = 0;
        } else {
            side += 1;
            if side > 1 {
                ga *= 0.5;
            }
        }
        b = c;
        gb = gc;
    }
    // A sign change that is a jump of the track between modes (g does not go to zero) is no
    // crossing.
    if residual > 1e-6 {
        return None;
    }
    best
}

/// The result of `kind = "critical_speeds"`: the crossings as rows, with the tracked modes
/// they were found on (for the plot).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeedsResult {
    /// Format version.
    pub schema_version: u32,
    /// `critical_speeds`.
    pub kind: String,
    /// How the run ended.
    pub status: crate::system::Status,
    /// The excitation orders.
    pub orders: Vec<f64>,
    /// One row per critical speed, increasing.
    pub points: Vec<CriticalSpeed>,
    /// The Campbell diagram the crossings were found on.
    pub campbell: super::campbell::CampbellResult,
}

/// Critical speeds of `options.modes` tracked modes with the orders of `options` over
/// `speeds` [rad/s].
pub fn critical_speed_analysis(
    rotor: &mut Rotor,
    speeds: &[f64],
    options: &super::campbell::CampbellOptions,
) -> CriticalSpeedsResult {
    let c = super::campbell::campbell(rotor, speeds, options);
    CriticalSpeedsResult {
        schema_version: super::modal::SCHEMA_VERSION,
        kind: "critical_speeds".into(),
        status: c.status.clone(),
        orders: c.orders.clone(),
        points: c.critical_speeds.clone(),
        campbell: c,
    }
}
