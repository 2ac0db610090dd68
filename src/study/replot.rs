//! `whirl plot DIR/NAME.json`: re-rendering a saved result without solving.
//!
//! A result file is input like a study file: it may have been edited, truncated or written by
//! another version. Before anything is drawn it is read with a size bound, its `kind` and
//! `schema_version` are checked, it is deserialised with the JSON path of any bad field, and
//! its sizes and indices are checked against each other ([`Consistent`]), so the plots never
//! index out of range or allocate from a number in the file.

use super::output::OutputDir;
use crate::explore::{Diagram, LyapunovEstimate, Spectrum, Trajectory};
use crate::harmonic::fold_curve::FoldCurve;
use crate::harmonic::response::ResponseCurve;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// The largest result file `whirl plot` reads [bytes] (a 201-speed Campbell of a large rotor is
/// a few MB; a bifurcation diagram of 10⁴ values × 10² points ~ 0.3 GB).
const MAX_RESULT_BYTES: u64 = 1 << 30;

/// The result kinds and the schema version each is written with.
const KINDS: &[(&str, u32)] = &[
    ("frf", crate::harmonic::response::SCHEMA_VERSION),
    ("continuation", crate::harmonic::response::SCHEMA_VERSION),
    ("shooting", crate::harmonic::response::SCHEMA_VERSION),
    ("fold_curve", crate::harmonic::response::SCHEMA_VERSION),
    ("nnm_backbone", crate::nnm::backbone::SCHEMA_VERSION),
    (
        "invariant_manifold",
        crate::nnm::reduced_model::SCHEMA_VERSION,
    ),
    (
        "bifurcation_diagram",
        crate::explore::bifurcation::SCHEMA_VERSION,
    ),
    (
        "period_doubling_cascade",
        crate::explore::bifurcation::SCHEMA_VERSION,
    ),
    ("time_series", crate::explore::trajectory::SCHEMA_VERSION),
    ("phase_portrait", crate::explore::trajectory::SCHEMA_VERSION),
    ("orbit", crate::explore::trajectory::SCHEMA_VERSION),
    ("poincare_map", crate::explore::trajectory::SCHEMA_VERSION),
    ("spectrum", crate::explore::trajectory::SCHEMA_VERSION),
    ("waterfall", crate::explore::waterfall::SCHEMA_VERSION),
    ("lyapunov", crate::explore::trajectory::SCHEMA_VERSION),
    ("modal", crate::modal::modal::SCHEMA_VERSION),
    ("campbell", crate::modal::modal::SCHEMA_VERSION),
    ("critical_speeds", crate::modal::modal::SCHEMA_VERSION),
    ("stability", crate::modal::modal::SCHEMA_VERSION),
    ("unbalance_response", crate::modal::modal::SCHEMA_VERSION),
    ("stability_map", crate::modal::modal::SCHEMA_VERSION),
    (
        "bearing_equilibrium",
        crate::modal::equilibrium::SCHEMA_VERSION,
    ),
    ("limit_cycles", crate::harmonic::response::SCHEMA_VERSION),
];

/// A located problem in a result file: the JSON path of the field and what is wrong.
fn at(path: &str, message: impl std::fmt::Display) -> String {
    format!("at `{path}`: {message}")
}

/// Deserialises a result of type `T`, naming the JSON path of a bad field, then checks its
/// sizes and indices.
pub(super) fn parse<T: DeserializeOwned + Consistent>(
    value: serde_json::Value,
) -> Result<T, String> {
    let r: T = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        at(if path.is_empty() { "." } else { &path }, e.into_inner())
    })?;
    r.consistent()?;
    Ok(r)
}

/// Re-renders the plots of a saved result `DIR/NAME.json` without solving; returns the files
/// written (NAME.svg, NAME.png beside it, through temporaries, the folder locked).
pub fn replot(json: &Path) -> Result<Vec<PathBuf>, String> {
    let here = |e: String| format!("{}: {e}", json.display());
    let size = std::fs::metadata(json)
        .map_err(|e| here(e.to_string()))?
        .len();
    if size > MAX_RESULT_BYTES {
        return Err(here(format!(
            "{size} bytes is larger than a whirl result can be ({MAX_RESULT_BYTES} at most)"
        )));
    }
    let text = std::fs::read_to_string(json).map_err(|e| here(e.to_string()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| here(format!("not a whirl result (JSON): {e}")))?;
    let name = json
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|_| json.extension().is_some_and(|e| e == "json"))
        .ok_or_else(|| here("expected a file NAME.json".into()))?;
    let kind = value
        .get("kind")
        .and_then(|k| k.as_str())
        .ok_or_else(|| here(at("kind", "missing; expected a whirl result kind")))?
        .to_string();
    let Some(&(_, version)) = KINDS.iter().find(|(k, _)| *k == kind) else {
        let known: Vec<&str> = KINDS.iter().map(|(k, _)| *k).collect();
        return Err(here(at(
            "kind",
            format!(
                "unknown result kind `{kind}`; expected one of {}",
                known.join(", ")
            ),
        )));
    };
    match value.get("schema_version").and_then(|v| v.as_u64()) {
        Some(v) if v == u64::from(version) => {}
        Some(v) => {
            return Err(here(at(
                "schema_version",
                format!("{v} is not a layout this whirl reads (it writes and reads {version})"),
            )))
        }
        None => {
            return Err(here(at(
                "schema_version",
                format!("missing or not a whole number; expected {version}"),
            )))
        }
    }
    let parent = json.parent().filter(|p| !p.as_os_str().is_empty());
    let dir = OutputDir::open(parent.unwrap_or(Path::new("."))).map_err(|e| e.to_string())?;
    let mut out = dir.stage(name);
    let drawn =
        match kind.as_str() {
            "frf" | "continuation" | "shooting" => parse::<ResponseCurve>(value)
                .map(|c| out.render(|p| crate::plot::response_curve(&c, p))),
            "fold_curve" => {
                parse::<FoldCurve>(value).map(|c| out.render(|p| crate::plot::fold_curve(&c, p)))
            }
            "nnm_backbone" => parse::<crate::nnm::Backbone>(value)
                .map(|b| out.render(|p| crate::plot::backbone(&b, p))),
            "invariant_manifold" => parse::<crate::nnm::reduced_model::InvariantManifold>(value)
                .map(|r| out.render(|p| crate::plot::invariant_manifold(&r, p))),
            "bifurcation_diagram" => parse::<Diagram>(value)
                .map(|d| out.render(|p| crate::plot::bifurcation_diagram(&d, p))),
            "period_doubling_cascade" => parse::<super::run_time::CascadeResult>(value)
                .map(|c| out.render(|p| crate::plot::bifurcation_diagram(&c.diagram, p))),
            "time_series" | "phase_portrait" | "orbit" | "poincare_map" => {
                parse::<Trajectory>(value).map(|t| out.render(|p| crate::plot::trajectory(&t, p)))
            }
            "spectrum" => {
                parse::<Spectrum>(value).map(|s| out.render(|p| crate::plot::spectrum(&s, p)))
            }
            "waterfall" => parse::<crate::explore::waterfall::Waterfall>(value)
                .map(|w| out.render(|p| crate::plot::waterfall(&w, p))),
            "lyapunov" => parse::<LyapunovEstimate>(value)
                .map(|l| out.render(|p| crate::plot::lyapunov(&l, p))),
            other => match super::run_rotor::replot(other, value, &mut out) {
                Some(r) => r.map(Ok),
                None => unreachable!("every kind in KINDS has a renderer"),
            },
        };
    drawn.map_err(here)?.map_err(|e| here(e.to_string()))?;
    let files = out.commit().map_err(|e| e.to_string())?;
    Ok(files.iter().map(|f| dir.path().join(f)).collect())
}

/// Sizes and indices of a result that must agree before it is drawn.
pub(super) trait Consistent {
    /// `Err` names the JSON path of the first field that disagrees.
    fn consistent(&self) -> Result<(), String>;
}

/// `index < len`, or a located message.
fn index(path: &str, index: usize, len: usize, of: &str) -> Result<(), String> {
    if index < len {
        Ok(())
    } else {
        Err(at(
            path,
            format!("{index} is out of range: there are {len} {of}"),
        ))
    }
}

/// `a == b`, or a located message.
fn same(path: &str, a: usize, b: usize, what: &str) -> Result<(), String> {
    if a == b {
        Ok(())
    } else {
        Err(at(path, format!("has {a} entries; expected {b} ({what})")))
    }
}

/// Harmonic-balance layouts a result may describe (the solver's own limits).
const MAX_HARMONICS: usize = 1024;

impl Consistent for ResponseCurve {
    fn consistent(&self) -> Result<(), String> {
        if self.ndof == 0 {
            return Err(at("ndof", "must be at least 1"));
        }
        index("response_dof", self.response_dof, self.ndof, "DOFs")?;
        if self.harmonics > MAX_HARMONICS {
            return Err(at("harmonics", format!("at most {MAX_HARMONICS}")));
        }
        let held = match &self.dofs {
            None => self.ndof,
            Some(dofs) => {
                for (j, &d) in dofs.iter().enumerate() {
                    index(&format!("dofs[{j}]"), d, self.ndof, "DOFs")?;
                }
                if !dofs.contains(&self.response_dof) {
                    return Err(at("dofs", "must hold `response_dof`"));
                }
                dofs.len()
            }
        };
        let hb = self.kind != "shooting";
        let blocks = 2 * self.harmonics + 1;
        for (k, p) in self.points.iter().enumerate() {
            let path = |f: &str| format!("points[{k}].{f}");
            if hb {
                same(
                    &path("coefficients"),
                    p.coefficients.len(),
                    held * blocks,
                    "DOFs held × (2 harmonics + 1)",
                )?;
                same(
                    &path("amplitudes"),
                    p.amplitudes.len(),
                    held,
                    "one per DOF held",
                )?;
            }
        }
        cross_indices(
            self.points.iter().map(|p| p.event),
            self.events.iter().map(|e| e.point),
        )
    }
}

impl Consistent for FoldCurve {
    fn consistent(&self) -> Result<(), String> {
        cross_indices(
            self.points.iter().map(|p| p.event),
            self.events.iter().map(|e| e.point),
        )
    }
}

/// Points name their event (`points[k].event`) and events their point (`events[k].point`):
/// both indices in range.
fn cross_indices(
    point_events: impl ExactSizeIterator<Item = Option<usize>>,
    event_points: impl ExactSizeIterator<Item = usize>,
) -> Result<(), String> {
    let (points, events) = (point_events.len(), event_points.len());
    for (k, e) in point_events.enumerate() {
        if let Some(e) = e {
            index(&format!("points[{k}].event"), e, events, "events")?;
        }
    }
    for (k, p) in event_points.enumerate() {
        index(&format!("events[{k}].point"), p, points, "points")?;
    }
    Ok(())
}

impl Consistent for Diagram {
    fn consistent(&self) -> Result<(), String> {
        if self.dim == 0 {
            return Err(at("dim", "must be at least 1"));
        }
        same(
            "names",
            self.names.len(),
            self.dim,
            "one per state component, `dim`",
        )?;
        index("component", self.component, self.dim, "state components")?;
        for (k, v) in self.values.iter().enumerate() {
            index(
                &format!("values[{k}].index"),
                v.index,
                self.grid.len(),
                "grid values",
            )?;
            if v.points.len() % self.dim != 0 {
                return Err(at(
                    &format!("values[{k}].points"),
                    format!(
                        "has {} entries; expected a multiple of dim = {}",
                        v.points.len(),
                        self.dim
                    ),
                ));
            }
        }
        if let Some(o) = &self.overlay {
            same(
                "overlay.value",
                o.value.len(),
                o.parameter.len(),
                "one per overlay parameter",
            )?;
            same(
                "overlay.stable",
                o.stable.len(),
                o.parameter.len(),
                "one per overlay parameter",
            )?;
        }
        Ok(())
    }
}

impl Consistent for super::run_time::CascadeResult {
    fn consistent(&self) -> Result<(), String> {
        self.diagram
            .consistent()
            .map_err(|e| e.replacen("at `", "at `diagram.", 1))
    }
}

impl Consistent for Trajectory {
    fn consistent(&self) -> Result<(), String> {
        same(
            "columns",
            self.columns.len(),
            self.names.len(),
            "one per state name",
        )?;
        same(
            "section",
            self.section.len(),
            self.names.len(),
            "one per state name",
        )?;
        for (k, c) in self.columns.iter().enumerate() {
            same(
                &format!("columns[{k}]"),
                c.len(),
                self.time.len(),
                "one per time",
            )?;
        }
        for (k, c) in self.section.iter().enumerate() {
            same(
                &format!("section[{k}]"),
                c.len(),
                self.section_time.len(),
                "one per section time",
            )?;
        }
        for (k, &c) in self.components.iter().enumerate() {
            index(
                &format!("components[{k}]"),
                c,
                self.names.len(),
                "state components",
            )?;
        }
        Ok(())
    }
}

impl Consistent for Spectrum {
    fn consistent(&self) -> Result<(), String> {
        same(
            "amplitude",
            self.amplitude.len(),
            self.frequency.len(),
            "one per frequency",
        )
    }
}

impl Consistent for crate::explore::waterfall::Waterfall {
    fn consistent(&self) -> Result<(), String> {
        same("speed", self.speed.len(), self.time.len(), "one per slice")?;
        same(
            "amplitude",
            self.amplitude.len(),
            self.time.len(),
            "one per slice",
        )?;
        for (i, a) in self.amplitude.iter().enumerate() {
            same(
                &format!("amplitude[{i}]"),
                a.len(),
                self.frequency.len(),
                "one per frequency",
            )?;
        }
        same(
            "order_amplitude",
            self.order_amplitude.len(),
            self.orders.len(),
            "one per order",
        )?;
        for (k, o) in self.order_amplitude.iter().enumerate() {
            same(
                &format!("order_amplitude[{k}]"),
                o.len(),
                self.time.len(),
                "one per slice",
            )?;
        }
        Ok(())
    }
}

impl Consistent for LyapunovEstimate {
    fn consistent(&self) -> Result<(), String> {
        same(
            "estimate",
            self.estimate.len(),
            self.time.len(),
            "one per time",
        )
    }
}

impl Consistent for crate::modal::ModalResult {
    fn consistent(&self) -> Result<(), String> {
        Ok(())
    }
}

/// The most modes a Campbell result may number (whirl tracks far fewer).
const MAX_MODES: usize = 10_000;

impl Consistent for crate::modal::CampbellResult {
    fn consistent(&self) -> Result<(), String> {
        for (k, p) in self.points.iter().enumerate() {
            if p.mode >= MAX_MODES {
                return Err(at(
                    &format!("points[{k}].mode"),
                    format!("at most {}", MAX_MODES - 1),
                ));
            }
        }
        for (k, c) in self.critical_speeds.iter().enumerate() {
            if c.mode >= MAX_MODES {
                return Err(at(
                    &format!("critical_speeds[{k}].mode"),
                    format!("at most {}", MAX_MODES - 1),
                ));
            }
        }
        Ok(())
    }
}

impl Consistent for crate::modal::CriticalSpeedsResult {
    fn consistent(&self) -> Result<(), String> {
        self.campbell
            .consistent()
            .map_err(|e| e.replacen("at `", "at `campbell.", 1))
    }
}

impl Consistent for crate::modal::UnbalanceResult {
    fn consistent(&self) -> Result<(), String> {
        if self.nodes.is_empty() {
            return Err(at("nodes", "is empty; expected at least one node"));
        }
        for (k, p) in self.points.iter().enumerate() {
            same(
                &format!("points[{k}].responses"),
                p.responses.len(),
                self.nodes.len(),
                "one per node",
            )?;
        }
        Ok(())
    }
}

impl Consistent for crate::harmonic::autonomous::LimitCycleResult {
    fn consistent(&self) -> Result<(), String> {
        match &self.curve {
            Some(c) => c
                .consistent()
                .map_err(|e| e.replacen("at `", "at `curve.", 1)),
            None => Ok(()),
        }
    }
}

impl Consistent for crate::nnm::Backbone {
    /// Every orbit's initial state has one entry per DOF of the first.
    fn consistent(&self) -> Result<(), String> {
        let n = self
            .points
            .first()
            .map_or(0, |p| p.initial_displacement.len());
        for (i, p) in self.points.iter().enumerate() {
            if p.initial_displacement.len() != n || p.initial_velocity.len() != n {
                return Err(at(
                    &format!("points[{i}]"),
                    format!("expected an initial state of {n} DOFs"),
                ));
            }
        }
        for (i, e) in self.events.iter().enumerate() {
            if e.point >= self.points.len() {
                return Err(at(
                    &format!("events[{i}].point"),
                    format!("expected an orbit index below {}", self.points.len()),
                ));
            }
        }
        Ok(())
    }
}

impl Consistent for crate::modal::EquilibriumResult {
    fn consistent(&self) -> Result<(), String> {
        let films = self.points.first().map_or(0, |p| p.films.len());
        for (k, p) in self.points.iter().enumerate() {
            same(
                &format!("points[{k}].films"),
                p.films.len(),
                films,
                "one per film, as at the first speed",
            )?;
        }
        Ok(())
    }
}

impl Consistent for crate::modal::StabilityMapResult {
    fn consistent(&self) -> Result<(), String> {
        Ok(())
    }
}

impl Consistent for crate::nnm::reduced_model::InvariantManifold {
    /// Every backbone point has one amplitude per DOF of the first.
    fn consistent(&self) -> Result<(), String> {
        let n = self.points.first().map_or(0, |p| p.amplitudes.len());
        for (k, p) in self.points.iter().enumerate() {
            same(
                &format!("points[{k}].amplitudes"),
                p.amplitudes.len(),
                n,
                "one per DOF, as at the first point",
            )?;
        }
        Ok(())
    }
}
