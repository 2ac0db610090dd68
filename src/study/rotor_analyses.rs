//! The rotordynamic analyses of rotor study files — `modal`, `campbell`, `critical_speeds`,
//! `stability`, `unbalance_response`, `stability_map` — their keys, defaults and validation
//! against the rotor (every error positioned); `run_rotor` runs them.

use super::error::{Source, StudyError};
use super::resolve::finite;
use super::rotor::{node_exists, positive, RotorModel, MAX_SPEED};
use crate::path;
use serde::Deserialize;

fn six() -> usize {
    6
}
fn thirty_one() -> usize {
    31
}
fn three_hundred_one() -> usize {
    301
}
fn synchronous() -> Vec<f64> {
    vec![1.0]
}

/// The rotordynamic analysis kinds.
#[derive(Clone, Debug)]
pub enum RotorAnalysis {
    /// `modal`.
    Modal(ModalSpec),
    /// `campbell`.
    Campbell(SweepSpec),
    /// `critical_speeds`.
    CriticalSpeeds(SweepSpec),
    /// `stability`.
    Stability(StabilitySpec),
    /// `unbalance_response`.
    Unbalance(UnbalanceSpec),
    /// `stability_map`.
    StabilityMap(StabilityMapSpec),
    /// `bearing_equilibrium`.
    BearingEquilibrium(EquilibriumSpec),
    /// `limit_cycles`.
    LimitCycles(LimitCycleSpec),
}

fn eight() -> usize {
    8
}

/// Keys of `limit_cycles`: the oil-whirl cycles born at the first Hopf point of the film
/// equilibrium branch in `speed`, by autonomous harmonic balance.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitCycleSpec {
    /// [from, to] spin speed [rad/s], 0 < from < to: where the Hopf point is searched and
    /// the cycles continued.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub speed: [f64; 2],
    /// Equilibrium speeds bracketing the Hopf point (default 31).
    #[serde(default = "thirty_one")]
    pub points: usize,
    /// Harmonics H (default 8).
    #[serde(default = "eight")]
    pub harmonics: usize,
    /// AFT samples per period (default 0: the HB default).
    #[serde(default)]
    pub samples: usize,
    /// The plotted DOF (default: the first film's journal x).
    pub response_dof: Option<usize>,
    /// HB condensed on the films' DOFs (absent: when it pays).
    pub condense: Option<bool>,
    /// Also trace the branch by shooting on the HHT-α map with this many steps per period
    /// (≥ 64; absent: HB only), from the HB branch's second cycle.
    pub shooting_steps: Option<usize>,
}

/// Keys of `bearing_equilibrium`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EquilibriumSpec {
    /// [from, to] spin speed [rad/s], both > 0; from > to sweeps down (a coast-down).
    #[serde(deserialize_with = "super::fixed::exact")]
    pub speed: [f64; 2],
    /// Speeds sampled, evenly spaced (default 31).
    #[serde(default = "thirty_one")]
    pub points: usize,
}

fn twenty_one() -> usize {
    21
}

/// Keys of `stability_map`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityMapSpec {
    /// [from, to] spin speed [rad/s], 0 ≤ from < to.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub speed: [f64; 2],
    /// Speeds sampled (default 31).
    #[serde(default = "thirty_one")]
    pub points: usize,
    /// [from, to] uniform axial force [N], tension positive (replaces the sections' own).
    #[serde(deserialize_with = "super::fixed::exact")]
    pub axial_force: [f64; 2],
    /// Axial forces sampled (default 21).
    #[serde(default = "twenty_one")]
    pub axial_points: usize,
}

impl RotorAnalysis {
    /// The `kind` tag.
    pub fn kind(&self) -> &'static str {
        match self {
            RotorAnalysis::Modal(_) => "modal",
            RotorAnalysis::Campbell(_) => "campbell",
            RotorAnalysis::CriticalSpeeds(_) => "critical_speeds",
            RotorAnalysis::Stability(_) => "stability",
            RotorAnalysis::Unbalance(_) => "unbalance_response",
            RotorAnalysis::StabilityMap(_) => "stability_map",
            RotorAnalysis::BearingEquilibrium(_) => "bearing_equilibrium",
            RotorAnalysis::LimitCycles(_) => "limit_cycles",
        }
    }

    /// The speeds [rad/s] the analysis evaluates the rotor at (its equilibria on film
    /// bearings), in order.
    pub fn speeds(&self) -> Vec<f64> {
        let grid = |r: [f64; 2], n: usize| crate::explore::bifurcation::grid(r[0], r[1], n);
        match self {
            RotorAnalysis::Modal(m) => vec![m.speed],
            RotorAnalysis::Campbell(s) | RotorAnalysis::CriticalSpeeds(s) => {
                grid(s.speed, s.points)
            }
            RotorAnalysis::Stability(s) => grid(s.speed, s.points),
            RotorAnalysis::Unbalance(u) => grid(u.speed, u.points),
            RotorAnalysis::StabilityMap(m) => grid(m.speed, m.points),
            RotorAnalysis::BearingEquilibrium(e) => grid(e.speed, e.points),
            RotorAnalysis::LimitCycles(l) => grid(l.speed, l.points),
        }
    }
}

/// Keys of `modal`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalSpec {
    /// Spin speed [rad/s].
    pub speed: f64,
    /// Modes kept (default 6).
    #[serde(default = "six")]
    pub modes: usize,
}

/// Keys of `campbell` and `critical_speeds`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// [from, to] spin speed [rad/s], 0 ≤ from < to.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub speed: [f64; 2],
    /// Speeds sampled, evenly spaced (default 31).
    #[serde(default = "thirty_one")]
    pub points: usize,
    /// Tracked modes (default 6).
    #[serde(default = "six")]
    pub modes: usize,
    /// Excitation orders n of the n × Ω lines (default [1]; `[]` on a Campbell diagram:
    /// no lines, no critical speeds).
    #[serde(default = "synchronous")]
    pub orders: Vec<f64>,
}

/// Keys of `stability`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilitySpec {
    /// [from, to] spin speed [rad/s], 0 ≤ from < to.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub speed: [f64; 2],
    /// Speeds sampled (default 31).
    #[serde(default = "thirty_one")]
    pub points: usize,
    /// Tracked modes (default 6).
    #[serde(default = "six")]
    pub modes: usize,
}

/// One unbalance.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceItem {
    /// Node index.
    pub node: usize,
    /// m e [kg·m].
    pub magnitude: f64,
    /// Phase [rad] (default 0).
    #[serde(default)]
    pub phase: f64,
}

/// Keys of `unbalance_response`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceSpec {
    /// [from, to] spin speed = excitation frequency [rad/s], 0 ≤ from < to.
    #[serde(deserialize_with = "super::fixed::exact")]
    pub speed: [f64; 2],
    /// Speeds sampled (default 301).
    #[serde(default = "three_hundred_one")]
    pub points: usize,
    /// The unbalances.
    pub unbalance: Vec<UnbalanceItem>,
    /// Nodes reported (default: the unbalanced nodes).
    #[serde(default)]
    pub nodes: Vec<usize>,
}

fn speed_range(src: &Source<'_>, i: usize, r: &[f64; 2]) -> Result<(), StudyError> {
    finite(src, r[0], &path!["analysis", i, "speed", 0])?;
    finite(src, r[1], &path!["analysis", i, "speed", 1])?;
    if r[1] > MAX_SPEED {
        return Err(src.at(
            &path!["analysis", i, "speed", 1],
            format!("expected a speed ≤ {MAX_SPEED:e} rad/s, found {:e}", r[1]),
        ));
    }
    if !(r[0] >= 0.0 && r[1] > r[0]) {
        return Err(src.at(
            &path!["analysis", i, "speed"],
            format!(
                "expected [from, to] with 0 ≤ from < to [rad/s], found [{}, {}]",
                r[0], r[1]
            ),
        ));
    }
    Ok(())
}

fn count(
    src: &Source<'_>,
    i: usize,
    key: &str,
    v: usize,
    lo: usize,
    hi: usize,
) -> Result<(), StudyError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(src.at(
            &path!["analysis", i, key],
            format!("expected {lo} ≤ {key} ≤ {hi}, found {v}"),
        ))
    }
}

/// On film bearings every speed must be > 0 (a film carries no load at rest).
fn film_speeds(src: &Source<'_>, i: usize, a: &RotorAnalysis) -> Result<(), StudyError> {
    let (at, low) = match a {
        RotorAnalysis::Modal(m) => (path!["analysis", i, "speed"].to_vec(), m.speed),
        RotorAnalysis::Campbell(SweepSpec { speed, .. })
        | RotorAnalysis::CriticalSpeeds(SweepSpec { speed, .. })
        | RotorAnalysis::Stability(StabilitySpec { speed, .. })
        | RotorAnalysis::Unbalance(UnbalanceSpec { speed, .. })
        | RotorAnalysis::StabilityMap(StabilityMapSpec { speed, .. })
        | RotorAnalysis::LimitCycles(LimitCycleSpec { speed, .. })
        | RotorAnalysis::BearingEquilibrium(EquilibriumSpec { speed, .. }) => {
            let k = usize::from(speed[1] < speed[0]);
            (path!["analysis", i, "speed", k].to_vec(), speed[k])
        }
    };
    if low > 0.0 {
        return Ok(());
    }
    Err(src.at(
        &at,
        format!(
            "a fluid film carries no load at rest; expected speeds > 0 [rad/s] on film \
             bearings, found {low}"
        ),
    ))
}

/// Validates a rotordynamic analysis against the rotor.
pub fn validate(
    src: &Source<'_>,
    i: usize,
    a: &RotorAnalysis,
    model: &RotorModel,
) -> Result<(), StudyError> {
    let rotor = &model.rotor;
    if model.asymmetric && !matches!(a, RotorAnalysis::StabilityMap(_)) {
        return Err(src.at(
            &path!["analysis", i, "kind"],
            "an asymmetric shaft (`principal_second_moments`) is modelled in the rotating frame; \
             expected `kind = \"stability_map\"`",
        ));
    }
    let max_modes = rotor.nodes() * rotor.dofs_per_node();
    let films = model
        .dynamic
        .as_ref()
        .is_some_and(crate::modal::equilibrium::has_films);
    if films {
        film_speeds(src, i, a)?;
    }
    match a {
        RotorAnalysis::Modal(m) => {
            finite(src, m.speed, &path!["analysis", i, "speed"])?;
            if !(0.0..=MAX_SPEED).contains(&m.speed) {
                return Err(src.at(
                    &path!["analysis", i, "speed"],
                    format!(
                        "expected a speed ≥ 0 and ≤ {MAX_SPEED:e} [rad/s], found {}",
                        m.speed
                    ),
                ));
            }
            count(src, i, "modes", m.modes, 1, max_modes)
        }
        RotorAnalysis::Campbell(s) | RotorAnalysis::CriticalSpeeds(s) => {
            speed_range(src, i, &s.speed)?;
            count(src, i, "points", s.points, 2, 10_000)?;
            count(
                src,
                i,
                "modes",
                s.modes,
                1,
                max_modes.saturating_sub(4).max(1),
            )?;
            // A Campbell diagram without order lines skips the critical-speed refinement;
            // a critical-speed analysis needs a line to cross.
            if s.orders.is_empty() && matches!(a, RotorAnalysis::CriticalSpeeds(_)) {
                return Err(src.at(
                    &path!["analysis", i, "orders"],
                    "expected at least one order n > 0",
                ));
            }
            // Each order is a line to cross with every mode (a refinement per crossing).
            const MAX_ORDERS: usize = 32;
            if s.orders.len() > MAX_ORDERS {
                return Err(src.at(
                    &path!["analysis", i, "orders", MAX_ORDERS],
                    format!(
                        "expected at most {MAX_ORDERS} orders, got {}",
                        s.orders.len()
                    ),
                ));
            }
            for (k, &n) in s.orders.iter().enumerate() {
                positive(src, n, &path!["analysis", i, "orders", k], "an order n")?;
                if s.orders[..k].contains(&n) {
                    return Err(src.at(
                        &path!["analysis", i, "orders", k],
                        format!("order {n} is listed twice; expected distinct orders"),
                    ));
                }
            }
            Ok(())
        }
        RotorAnalysis::Stability(s) => {
            speed_range(src, i, &s.speed)?;
            count(src, i, "points", s.points, 2, 10_000)?;
            count(
                src,
                i,
                "modes",
                s.modes,
                1,
                max_modes.saturating_sub(4).max(1),
            )
        }
        RotorAnalysis::Unbalance(u) => {
            speed_range(src, i, &u.speed)?;
            count(src, i, "points", u.points, 1, 1_000_000)?;
            if u.unbalance.is_empty() {
                return Err(src.at(
                    &path!["analysis", i, "unbalance"],
                    "expected at least one { node, magnitude, phase }",
                ));
            }
            let last = rotor.nodes() - 1;
            for (k, b) in u.unbalance.iter().enumerate() {
                node_exists(
                    src,
                    b.node,
                    last,
                    &path!["analysis", i, "unbalance", k, "node"],
                )?;
                finite(
                    src,
                    b.magnitude,
                    &path!["analysis", i, "unbalance", k, "magnitude"],
                )?;
                finite(src, b.phase, &path!["analysis", i, "unbalance", k, "phase"])?;
            }
            for (k, &n) in u.nodes.iter().enumerate() {
                node_exists(src, n, last, &path!["analysis", i, "nodes", k])?;
            }
            Ok(())
        }
        RotorAnalysis::BearingEquilibrium(e) => {
            if !films {
                return Err(src.at(
                    &path!["analysis", i, "kind"],
                    "the rotor has no fluid-film element; expected a `short_journal`, \
                     `long_journal`, `finite_journal` or `squeeze_film_damper` in \
                     `[model] nonlinear`",
                ));
            }
            // Either way: a coast-down follows the equilibrium down to where it is lost.
            for (k, &v) in e.speed.iter().enumerate() {
                finite(src, v, &path!["analysis", i, "speed", k])?;
                if !(v > 0.0 && v <= MAX_SPEED) {
                    return Err(src.at(
                        &path!["analysis", i, "speed", k],
                        format!("expected a speed in (0, {MAX_SPEED:e}] rad/s, found {v}"),
                    ));
                }
            }
            if e.speed[0] == e.speed[1] && e.points > 1 {
                return Err(src.at(
                    &path!["analysis", i, "speed"],
                    "expected two different speeds [from, to] for more than one point",
                ));
            }
            count(src, i, "points", e.points, 1, 100_000)
        }
        RotorAnalysis::LimitCycles(l) => {
            if !films {
                return Err(src.at(
                    &path!["analysis", i, "kind"],
                    "limit cycles start at a Hopf point of a film equilibrium; expected a \
                     `short_journal`, `long_journal` or `finite_journal` in `[model] nonlinear`",
                ));
            }
            speed_range(src, i, &l.speed)?;
            count(src, i, "points", l.points, 2, 100_000)?;
            count(src, i, "harmonics", l.harmonics, 1, 64)?;
            if l.samples != 0 {
                count(src, i, "samples", l.samples, 4 * l.harmonics + 1, 1 << 16)?;
            }
            if let Some(d) = l.response_dof {
                count(
                    src,
                    i,
                    "response_dof",
                    d,
                    0,
                    rotor.nodes() * rotor.dofs_per_node() - 1,
                )?;
            }
            if let Some(n) = l.shooting_steps {
                count(src, i, "shooting_steps", n, 64, 100_000)?;
            }
            Ok(())
        }
        RotorAnalysis::StabilityMap(m) => {
            if films {
                return Err(src.at(
                    &path!["analysis", i, "kind"],
                    "a stability map analyses the rotating frame of an asymmetric shaft, \
                     without film bearings",
                ));
            }
            if let Err(e) = &model.rotating {
                return Err(src.at(&path!["analysis", i, "kind"], e.clone()));
            }
            speed_range(src, i, &m.speed)?;
            count(src, i, "points", m.points, 1, 10_000)?;
            count(src, i, "axial_points", m.axial_points, 1, 10_000)?;
            for k in 0..2 {
                finite(
                    src,
                    m.axial_force[k],
                    &path!["analysis", i, "axial_force", k],
                )?;
            }
            if m.axial_force[1] < m.axial_force[0] {
                return Err(src.at(
                    &path!["analysis", i, "axial_force"],
                    "expected [from, to] with from ≤ to [N]",
                ));
            }
            Ok(())
        }
    }
}
