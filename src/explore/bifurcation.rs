//! Brute-force bifurcation diagrams: sweep a parameter, and at each value discard a transient
//! and record section points (Poincaré or stroboscopic) of the attractor reached.
//!
//! Sweeps run up and/or down the parameter grid, each value starting from the previous value's
//! final state, so coexisting attractors and hysteresis show (the jump-up and jump-down points
//! of a hardening resonance bracket its two folds). Independent sweeps run in parallel on rayon;
//! each sweep is sequential, so the result is the same for any number of threads. Finished
//! values reach the caller's sink in one fixed order (interleaved by sweep step), which lets the
//! CSV be streamed while the sweeps go on and still be byte-identical between runs.

use crate::system::Status;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::mpsc;

/// What a diagram needs from a dynamical system: set the swept parameter, then run from a
/// state through a transient and record section points. Implemented over the integrators and
/// sections of [`crate::time`] (and by maps in tests).
pub trait SectionSampler: Clone + Send + Sync {
    /// Length of one section point (the state dimension).
    fn dim(&self) -> usize;
    /// Sets the swept parameter; false when the value cannot be applied.
    fn set_parameter(&mut self, value: f64) -> bool;
    /// Starting from `state` (overwritten with the final state), discards the transient and
    /// appends the recorded section points (each `dim()` values) to `out`.
    fn sample(&mut self, state: &mut [f64], out: &mut Vec<f64>) -> Status;
}

/// Which sweeps to run over the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// Up from `from` to `to`, and down from `to` to `from`, in parallel (default).
    #[default]
    UpDown,
    /// Only from `from` to `to`.
    Up,
    /// Only from `to` to `from`.
    Down,
    /// Every value from the initial state (no memory: one attractor per basin of x₀).
    Independent,
}

/// Direction of the sweep a value belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Increasing grid index.
    Up,
    /// Decreasing grid index.
    Down,
    /// Started from the initial state.
    Independent,
}

impl Direction {
    /// The label used in CSV rows.
    pub fn label(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Independent => "independent",
        }
    }
}

/// Grid and sweep options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiagramOptions {
    /// Number of parameter values on the uniform grid, ≥ 2 (default 200).
    #[serde(default = "default_values")]
    pub values: usize,
    /// Which sweeps to run (default `up_down`).
    #[serde(default)]
    pub sweep: Sweep,
    /// Worker threads; 0 = rayon's default (one per core).
    #[serde(default)]
    pub threads: usize,
}

fn default_values() -> usize {
    200
}

impl Default for DiagramOptions {
    fn default() -> Self {
        DiagramOptions {
            values: default_values(),
            sweep: Sweep::default(),
            threads: 0,
        }
    }
}

impl DiagramOptions {
    /// Largest grid accepted.
    pub const MAX_VALUES: usize = 1_000_000;

    /// Checks the options; the error names the offending key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if !(2..=Self::MAX_VALUES).contains(&self.values) {
            return Err((
                "values",
                format!(
                    "expected 2 ≤ values ≤ {}, found {}",
                    Self::MAX_VALUES,
                    self.values
                ),
            ));
        }
        if self.threads > 1024 {
            return Err(("threads", "expected 0 (all cores) … 1024 threads".into()));
        }
        Ok(())
    }
}

/// The section points recorded at one parameter value of one sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiagramValue {
    /// The sweep it belongs to.
    pub direction: Direction,
    /// Index on the parameter grid.
    pub index: usize,
    /// The parameter value.
    pub parameter: f64,
    /// Section points, `dim` values each, row after row.
    pub points: Vec<f64>,
    /// How the integration at this value ended (a failure ends this value only).
    pub status: Status,
}

/// Version of the diagram JSON layout.
pub const SCHEMA_VERSION: u32 = 1;

/// A branch of periodic orbits drawn over a diagram: the section point of each orbit
/// (its state at the section phase), stable solid and unstable dashed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Overlay {
    /// The analysis the branch comes from.
    pub analysis: String,
    /// Parameter values (NaN between two branches).
    #[serde(deserialize_with = "crate::nan_json::vec")]
    pub parameter: Vec<f64>,
    /// The plotted component of the orbit's section point (NaN between two branches).
    #[serde(deserialize_with = "crate::nan_json::vec")]
    pub value: Vec<f64>,
    /// Stability per point, when known.
    pub stable: Vec<Option<bool>>,
    /// Located events: (kind, parameter, value).
    #[serde(deserialize_with = "crate::nan_json::labelled")]
    pub events: Vec<(String, f64, f64)>,
}

/// A finished diagram.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagram {
    /// Layout version.
    pub schema_version: u32,
    /// Always `bifurcation_diagram`.
    pub kind: String,
    /// Names of the state components.
    pub names: Vec<String>,
    /// The plotted component.
    pub component: usize,
    /// A continuation branch drawn over the diagram.
    pub overlay: Option<Overlay>,
    /// The swept parameter's name.
    pub parameter: String,
    /// The parameter grid, from `from` to `to`.
    pub grid: Vec<f64>,
    /// Length of one section point.
    pub dim: usize,
    /// Every value of every sweep, in the order the sink saw them.
    pub values: Vec<DiagramValue>,
    /// `Success`, or the first failure met (in that order); the rest of the sweep went on.
    pub status: Status,
}

/// The uniform grid of `n` values from `from` to `to` (both included; one value is `from`).
pub fn grid(from: f64, to: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![from];
    }
    (0..n)
        .map(|i| {
            if i + 1 == n {
                to
            } else {
                from + (to - from) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// One unit of parallel work: a sequence of grid indices run in order, carrying the state.
struct Task {
    direction: Direction,
    /// Position of the task among tasks that share a grid index (for the output order).
    lane: usize,
    indices: Vec<usize>,
}

fn tasks(sweep: Sweep, n: usize) -> (Vec<Task>, usize) {
    let up = || (0..n).collect::<Vec<_>>();
    let down = || (0..n).rev().collect::<Vec<_>>();
    match sweep {
        Sweep::UpDown => (
            vec![
                Task {
                    direction: Direction::Up,
                    lane: 0,
                    indices: up(),
                },
                Task {
                    direction: Direction::Down,
                    lane: 1,
                    indices: down(),
                },
            ],
            2,
        ),
        Sweep::Up => (
            vec![Task {
                direction: Direction::Up,
                lane: 0,
                indices: up(),
            }],
            1,
        ),
        Sweep::Down => (
            vec![Task {
                direction: Direction::Down,
                lane: 0,
                indices: down(),
            }],
            1,
        ),
        Sweep::Independent => (
            (0..n)
                .map(|i| Task {
                    direction: Direction::Independent,
                    lane: 0,
                    indices: vec![i],
                })
                .collect(),
            1,
        ),
    }
}

/// Runs the sweeps of `opts` over the grid `from..=to` of the parameter `name`, starting every
/// sweep from `initial`. Each finished value goes to `sink` in a fixed order (value k of every
/// sweep before value k + 1; up before down), as soon as the values before it are done.
/// After a failed value, the sweep restarts the next value from `initial`.
pub fn bifurcation_diagram<S: SectionSampler>(
    sampler: &S,
    name: &str,
    from: f64,
    to: f64,
    initial: &[f64],
    opts: &DiagramOptions,
    sink: &mut dyn FnMut(&DiagramValue, usize, usize),
) -> Diagram {
    let n = opts.values;
    let grid = grid(from, to, n);
    let (tasks, lanes) = tasks(opts.sweep, n);
    let total = tasks.iter().map(|t| t.indices.len()).sum::<usize>();
    let (tx, rx) = mpsc::channel::<(usize, DiagramValue)>();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build();
    let mut values = Vec::with_capacity(total);
    // The key orders the output: sweep step first, then lane (grid index when independent).
    let key = move |task: &Task, step: usize, i: usize| {
        if task.direction == Direction::Independent {
            i
        } else {
            step * lanes + task.lane
        }
    };
    let one_thread = pool.as_ref().map_or(true, |p| p.current_num_threads() == 1);
    std::thread::scope(|scope| {
        let grid = &grid;
        let tasks = &tasks;
        let parallel = move |tx: mpsc::Sender<(usize, DiagramValue)>| {
            tasks.par_iter().for_each_with(tx, |tx, task| {
                let mut s = sampler.clone();
                let mut state = initial.to_vec();
                for (step, &i) in task.indices.iter().enumerate() {
                    if crate::system::interrupt::requested() {
                        return;
                    }
                    let value = run_value(&mut s, &mut state, initial, task.direction, i, grid);
                    if tx.send((key(task, step, i), value)).is_err() {
                        return;
                    }
                }
            })
        };
        // One thread: the sweeps take turns, so values stream in output order instead of the
        // whole up sweep finishing before the down sweep starts.
        let interleaved = move |tx: mpsc::Sender<(usize, DiagramValue)>| {
            let mut runs: Vec<(S, Vec<f64>)> = (0..tasks.len())
                .map(|_| (sampler.clone(), initial.to_vec()))
                .collect();
            let steps = tasks.iter().map(|t| t.indices.len()).max().unwrap_or(0);
            for step in 0..steps {
                if crate::system::interrupt::requested() {
                    return;
                }
                for (task, (s, state)) in tasks.iter().zip(runs.iter_mut()) {
                    let Some(&i) = task.indices.get(step) else {
                        continue;
                    };
                    let value = run_value(s, state, initial, task.direction, i, grid);
                    if tx.send((key(task, step, i), value)).is_err() {
                        return;
                    }
                }
            }
        };
        scope.spawn(move || match pool {
            Ok(pool) if !one_thread => pool.install(|| parallel(tx)),
            _ => interleaved(tx),
        });
        // Reorder buffer: emit key `next` as soon as it is in.
        let mut pending = BTreeMap::new();
        let mut next = 0;
        for (key, value) in rx {
            pending.insert(key, value);
            while let Some(v) = pending.remove(&next) {
                next += 1;
                sink(&v, values.len() + 1, total);
                values.push(v);
            }
        }
    });
    // A stop request leaves values unsampled: that, not a failure of one value, is the news.
    let status = match values.last() {
        Some(v) if values.len() < total || matches!(v.status, Status::Interrupted { .. }) => {
            Status::Interrupted { at: v.parameter }
        }
        None if total > 0 => Status::Interrupted { at: f64::NAN },
        _ => values
            .iter()
            .map(|v| &v.status)
            .find(|s| !s.is_success())
            .cloned()
            .unwrap_or(Status::Success),
    };
    Diagram {
        schema_version: SCHEMA_VERSION,
        kind: "bifurcation_diagram".into(),
        names: (0..sampler.dim()).map(|i| format!("x{i}")).collect(),
        component: 0,
        overlay: None,
        parameter: name.to_string(),
        grid,
        dim: sampler.dim(),
        values,
        status,
    }
}

fn run_value<S: SectionSampler>(
    s: &mut S,
    state: &mut [f64],
    initial: &[f64],
    direction: Direction,
    index: usize,
    grid: &[f64],
) -> DiagramValue {
    let parameter = grid[index];
    let mut points = Vec::new();
    let status = if s.set_parameter(parameter) {
        s.sample(state, &mut points)
    } else {
        Status::NonFinite { at: parameter }
    };
    if !status.is_success() || state.iter().any(|x| !x.is_finite()) {
        state.copy_from_slice(initial);
    }
    DiagramValue {
        direction,
        index,
        parameter,
        points,
        status,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The logistic map x ← r x (1 − x): its period doublings are known in closed form.
    #[derive(Clone)]
    struct Logistic {
        r: f64,
    }

    impl SectionSampler for Logistic {
        fn dim(&self) -> usize {
            1
        }
        fn set_parameter(&mut self, value: f64) -> bool {
            self.r = value;
            value.is_finite()
        }
        fn sample(&mut self, state: &mut [f64], out: &mut Vec<f64>) -> Status {
            let mut x = state[0];
            for _ in 0..2000 {
                x = self.r * x * (1.0 - x);
            }
            for _ in 0..64 {
                x = self.r * x * (1.0 - x);
                out.push(x);
            }
            state[0] = x;
            if x.is_finite() {
                Status::Success
            } else {
                Status::NonFinite { at: self.r }
            }
        }
    }

    fn distinct(points: &[f64]) -> usize {
        let mut v = points.to_vec();
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        v.len()
    }

    /// Reference: the logistic map's fixed point loses stability at r = 3 and the period-2
    /// orbit at r = 1 + √6 ≈ 3.449 (May 1976); between them the attractor has two points.
    #[test]
    fn logistic_periods_and_order_are_thread_independent() {
        let opts = |threads| DiagramOptions {
            values: 41,
            sweep: Sweep::UpDown,
            threads,
        };
        let mut seen = Vec::new();
        let d1 = bifurcation_diagram(
            &Logistic { r: 0.0 },
            "r",
            2.8,
            3.6,
            &[0.3],
            &opts(1),
            &mut |v, k, n| seen.push((v.direction, v.index, k, n)),
        );
        let d2 = bifurcation_diagram(
            &Logistic { r: 0.0 },
            "r",
            2.8,
            3.6,
            &[0.3],
            &opts(2),
            &mut |_, _, _| {},
        );
        assert_eq!(d1, d2, "output must not depend on the thread count");
        assert!(d1.status.is_success());
        assert_eq!(seen.len(), 82);
        assert_eq!(seen[0], (Direction::Up, 0, 1, 82));
        assert_eq!(seen[1], (Direction::Down, 40, 2, 82));
        for v in &d1.values {
            let p = distinct(&v.points);
            if v.parameter < 2.99 {
                assert_eq!(p, 1, "r = {}", v.parameter);
            } else if v.parameter > 3.01 && v.parameter < 3.44 {
                assert_eq!(p, 2, "r = {}", v.parameter);
            } else if v.parameter > 3.46 && v.parameter < 3.54 {
                assert_eq!(p, 4, "r = {}", v.parameter);
            }
        }
    }

    /// A failing value is recorded and the sweep goes on from the initial state.
    #[test]
    fn failure_ends_only_that_value() {
        let d = bifurcation_diagram(
            &Logistic { r: 0.0 },
            "r",
            3.0,
            5.0,
            &[0.3],
            &DiagramOptions {
                values: 5,
                sweep: Sweep::Up,
                threads: 1,
            },
            &mut |_, _, _| {},
        );
        // r > 4 escapes to −∞ and becomes NaN; r ≤ 4 stays in [0, 1].
        assert_eq!(d.values.len(), 5);
        assert!(d.values[2].status.is_success(), "r = 4 stays bounded");
        assert!(!d.values[3].status.is_success());
        assert!(!d.values[4].status.is_success());
        assert!(matches!(d.status, Status::NonFinite { .. }));
    }
}
