//! Run a resolved study and write its outputs: NAME.json, NAME.csv (streamed while the branch
//! grows), NAME.svg, NAME.png per analysis, and summary.json.

use super::output::{OutputDir, OutputError, Staged};
use super::resolve::Study;
use super::schema::{AnalysisKind, AnalysisSpec};
use crate::harmonic::fold_curve::{fold_curve, FoldCurve, FoldEvent};
use crate::harmonic::response::{
    continue_balance, dof_amplitudes, response_balance, speed_balance, CurveEvent, ResponseCurve,
};
use crate::system::{Observer, ParamId, SecondOrderSystem, Status};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

/// One event in summary.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SummaryEvent {
    /// Event kind.
    pub kind: String,
    /// Continuation parameter at the event.
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub parameter: f64,
    /// Plotted measure at the event (NaN, written `null`, when it has none).
    #[serde(deserialize_with = "crate::nan_json::f64")]
    pub amplitude: f64,
    /// ω at the event, for fold curves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
}

impl From<&CurveEvent> for SummaryEvent {
    fn from(e: &CurveEvent) -> Self {
        SummaryEvent {
            kind: e.kind.clone(),
            parameter: e.parameter,
            amplitude: e.amplitude,
            omega: None,
        }
    }
}

impl From<&FoldEvent> for SummaryEvent {
    fn from(e: &FoldEvent) -> Self {
        SummaryEvent {
            kind: e.kind.clone(),
            parameter: e.parameter,
            amplitude: e.amplitude,
            omega: Some(e.omega),
        }
    }
}

/// One analysis in summary.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SummaryEntry {
    /// Analysis name.
    pub name: String,
    /// Analysis kind.
    pub kind: String,
    /// `success`, the failure label of the numerics, or `write_failed` when its files could
    /// not be written (then `files` is empty and `error` says why).
    pub status: String,
    /// The full status of the numerics.
    pub detail: Status,
    /// Wall time [s].
    pub wall_seconds: f64,
    /// Files this run wrote for the analysis (all of them or none: they are put in place
    /// together).
    pub files: Vec<String>,
    /// Located special points.
    pub events: Vec<SummaryEvent>,
    /// Why the files could not be written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl SummaryEntry {
    /// True when the numerics succeeded and the files were written.
    pub fn succeeded(&self) -> bool {
        self.detail.is_success() && self.error.is_none()
    }
}

/// summary.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    /// Study name.
    pub study: String,
    /// whirl version.
    pub whirl_version: String,
    /// Analyses run.
    pub analyses: Vec<SummaryEntry>,
}

impl Summary {
    /// True when every analysis succeeded.
    pub fn all_succeeded(&self) -> bool {
        self.analyses.iter().all(SummaryEntry::succeeded)
    }
    /// True when the run was stopped by an interrupt (SIGINT).
    pub fn interrupted(&self) -> bool {
        self.analyses
            .iter()
            .any(|a| matches!(a.detail, Status::Interrupted { .. }))
    }
}

/// Streams rows of a response curve to NAME.csv as points are accepted.
struct CsvStream<'a> {
    out: BufWriter<File>,
    /// The reported coordinates' names (DOF indices, or labels on a reduced rotor).
    names: Vec<String>,
    error: Option<std::io::Error>,
    progress: &'a mut dyn Observer,
}

impl CsvStream<'_> {
    fn header(&mut self, parameter: &str) {
        let mut h = format!("{parameter},amplitude");
        for n in &self.names {
            h.push_str(&format!(",amp_{n}"));
        }
        h.push_str(",stable\n");
        self.write(h.as_bytes());
    }
    fn write(&mut self, bytes: &[u8]) {
        if self.error.is_none() {
            if let Err(e) = self.out.write_all(bytes).and_then(|_| self.out.flush()) {
                self.error = Some(e);
            }
        }
    }
}

fn response_row(parameter: f64, amplitude: f64, amps: &[f64], stable: Option<bool>) -> String {
    let mut row = format!("{parameter:.12e},{amplitude:.12e}");
    for a in amps {
        row.push_str(&format!(",{a:.12e}"));
    }
    let s = match stable {
        Some(true) => "1",
        Some(false) => "0",
        None => "",
    };
    row.push_str(&format!(",{s}\n"));
    row
}

struct StreamObserver<'a, 'b> {
    csv: &'b mut CsvStream<'a>,
    /// The response DOF's place among the reported ones.
    response: usize,
}

impl Observer for StreamObserver<'_, '_> {
    fn point(&mut self, parameter: f64, state: &[f64], stable: Option<bool>) {
        let amps = dof_amplitudes(state, self.csv.names.len());
        let row = response_row(parameter, amps[self.response], &amps, stable);
        self.csv.write(row.as_bytes());
        self.csv.progress.point(parameter, state, stable);
    }
    fn progress(&mut self, f: f64) {
        self.csv.progress.progress(f);
    }
}

/// Runs every analysis (or only `only`) of `study` into `dir`; `progress` sees every point.
/// Returns the entries of this run.
///
/// summary.json is rewritten after every analysis, so an interrupted study still says what
/// finished; entries of an earlier run of the same study whose analyses were not run again
/// (`--only`) are kept, so it lists every result in the folder. A stop requested through
/// [`crate::system::interrupt`] ends the current analysis with its partial result and runs no
/// further one.
pub fn run(
    study: &Study,
    dir: &OutputDir,
    only: Option<&str>,
    progress: &mut dyn FnMut(&str) -> Box<dyn Observer>,
) -> Result<Summary, OutputError> {
    let mut this_run = Summary {
        study: study.name.clone(),
        whirl_version: env!("CARGO_PKG_VERSION").to_string(),
        analyses: Vec::new(),
    };
    let mut file = earlier_summary(dir, &study.name).unwrap_or_else(|| this_run.clone());
    let mut earlier = Vec::new();
    for a in &study.analyses {
        if only.is_some_and(|o| o != a.name()) {
            continue;
        }
        let t0 = Instant::now();
        let mut obs = progress(a.name());
        let mut stage = dir.stage(a.name());
        let outcome = run_one(study, a, &mut stage, &mut earlier, obs.as_mut());
        drop(obs);
        let entry = match outcome.and_then(|(status, events)| {
            let files = stage.commit()?;
            Ok((status, events, files))
        }) {
            Ok((status, events, files)) => entry(a, status, events, files, None, t0),
            Err(e) => entry(a, Status::Success, Vec::new(), Vec::new(), Some(e), t0),
        };
        match file.analyses.iter_mut().find(|e| e.name == entry.name) {
            Some(old) => *old = entry.clone(),
            None => file.analyses.push(entry.clone()),
        }
        this_run.analyses.push(entry);
        let text = serde_json::to_string_pretty(&file).expect("summaries serialise");
        dir.write_file("summary.json", text.as_bytes())?;
        if crate::system::interrupt::requested() {
            break;
        }
    }
    Ok(this_run)
}

/// Floating-point work per continuation point above which [`cost_notes`] speaks [flop]
/// (about a tenth of a second on one core).
const NOTABLE_FLOPS: f64 = 1e8;

/// One line per harmonic-balance analysis of `study` (or only `only`) whose estimated work per
/// continuation point is notable: the dense Hill form grows as (nH)³, so a user sees the cost
/// before waiting for it (the CLI prints these on stderr).
pub fn cost_notes(study: &Study, only: Option<&str>) -> Vec<String> {
    let Some(model) = study.model.matrix() else {
        return Vec::new();
    };
    study
        .analyses
        .iter()
        .filter(|a| a.is_harmonic() && only.is_none_or(|o| o == a.name()))
        .filter_map(|a| {
            let h = a.harmonic();
            let condensed = a.condensed_on(model);
            let cost = h.cost(model.ndof(), condensed, a.common.continuation.stability);
            let growth = match condensed {
                Some(c) if c.sparse => format!(
                    "condensed on {} DOFs by sparse eliminations: the work grows as n·H",
                    c.retained
                ),
                Some(c) => format!(
                    "condensed on {} DOFs: the eliminations grow as H·(n − m)³, Hill's \
                     Arnoldi as n·H",
                    c.retained
                ),
                None => "dense Jacobian and Hill matrices grow as (n·H)³".to_string(),
            };
            (cost.flops_per_point > NOTABLE_FLOPS).then(|| {
                format!(
                    "note: {}: {} harmonics on {} DOFs: ~{:.1} GFLOP and {:.0} MB per \
                     continuation point ({growth})",
                    a.name(),
                    h.harmonics,
                    model.ndof(),
                    cost.flops_per_point / 1e9,
                    cost.bytes / 1e6
                )
            })
        })
        .collect()
}

/// The summary an earlier run of study `name` left in `dir`, if it is one.
fn earlier_summary(dir: &OutputDir, name: &str) -> Option<Summary> {
    let text = std::fs::read_to_string(dir.path().join("summary.json")).ok()?;
    let s: Summary = serde_json::from_str(&text).ok()?;
    (s.study == name).then_some(s)
}

fn run_one(
    study: &Study,
    a: &AnalysisSpec,
    out: &mut Staged,
    earlier: &mut super::run_time::Earlier,
    progress: &mut dyn Observer,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let name = a.name();
    if let (super::dynamics::Model::Rotor(r), AnalysisKind::Rotor(kind)) = (&study.model, &a.kind) {
        return super::run_rotor::run(r, kind, out, (name, earlier));
    }
    let Some(model) = study.model.matrix().filter(|_| a.on_matrix()) else {
        return super::run_time::run(&study.model, name, &a.kind, out, earlier, progress);
    };
    match &a.kind {
        AnalysisKind::Rotor(_) => unreachable!("resolve checks rotor analyses have rotor models"),
        AnalysisKind::Frf(f) => match (f.omega, f.range) {
            (Some(w), _) => {
                let range = (ParamId::omega(), w[0], w[1], 0.0);
                run_response(model, a, range, None, out, earlier, progress)
            }
            (None, Some(r)) => {
                let range = (ParamId("speed".into()), r[0], r[1], 0.0);
                let order = f.order.unwrap_or(1);
                run_response(model, a, range, Some(order), out, earlier, progress)
            }
            (None, None) => unreachable!("resolve checks the frf's range"),
        },
        AnalysisKind::Continuation(c) => {
            let range = (
                ParamId(c.parameter.clone()),
                c.range[0],
                c.range[1],
                c.omega,
            );
            // An unbalance turns with the rotor: a rotor's spin is the fixed ω.
            if model.synchronous_omega().is_some() {
                let mut spun = model.clone();
                spun.set_param(&ParamId("speed".into()), c.omega);
                return run_response(&spun, a, range, None, out, earlier, progress);
            }
            run_response(model, a, range, None, out, earlier, progress)
        }
        AnalysisKind::FoldCurve(f) => {
            let curve = fold_curve(
                model.clone(),
                &a.harmonic(),
                &a.common.continuation,
                f.omega,
                ParamId(f.parameter.clone()),
                f.range[0],
                f.range[1],
                f.fold,
                a.common.response_dof,
                progress,
            );
            out.write("csv", fold_csv(&curve).as_bytes())?;
            out.json(&curve)?;
            out.render(|p| crate::plot::fold_curve(&curve, p))?;
            Ok((curve.status, curve.events.iter().map(Into::into).collect()))
        }
        AnalysisKind::Backbone(b) => run_backbone(model, a, b, out, progress),
        AnalysisKind::Manifold(s) => super::manifold::run(model, s, out, earlier),
        _ => unreachable!("time-domain kinds run in run_time.rs"),
    }
}

/// `nnm_backbone`: the family continued, its CSV (`energy`, `frequency`, `amplitude`,
/// `stable`, the initial state `q0_<dof>`, `v0_<dof>`), JSON and frequency–energy plot.
fn run_backbone(
    model: &crate::models::MechanicalModel,
    a: &AnalysisSpec,
    b: &super::schema::BackboneSpec,
    out: &mut Staged,
    progress: &mut dyn Observer,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    use crate::nnm::{backbone, backbone_by_shooting, Backbone, BackboneRange};
    let n = model.ndof();
    let range = BackboneRange {
        start_energy: b.energy[0],
        frequency: b.frequency.map(|f| (f[0], f[1])),
        energy: b.energy[1],
    };
    let unfolding = |j| ParamId(format!("damping[{j}][{j}]"));
    let opts = &a.common.continuation;
    let result = if b.by_shooting() {
        let shooting = b.shooting().expect("checked by resolve");
        backbone_by_shooting(model, &shooting, opts, b.mode, unfolding, &range, progress)
    } else {
        let primary = backbone(
            model,
            &a.harmonic(),
            opts,
            b.mode,
            unfolding,
            &range,
            progress,
        );
        match (primary, b.branch_point) {
            (Ok(p), Some(k)) => {
                let switched = crate::nnm::switch_at_branch_point(
                    model,
                    &a.harmonic(),
                    opts,
                    &p,
                    k,
                    unfolding,
                    &range,
                    progress,
                );
                if let Err(e) = &switched {
                    eprintln!("{}: {e}", a.name());
                }
                switched
            }
            (primary, _) => primary,
        }
    };
    // The model and keys are checked by resolve: what is left is a first orbit not found.
    let bb = result.unwrap_or_else(|_| Backbone {
        schema_version: crate::nnm::backbone::SCHEMA_VERSION,
        kind: "nnm_backbone".into(),
        method: b
            .method
            .clone()
            .unwrap_or_else(|| crate::nnm::backbone::HARMONIC_BALANCE.into()),
        harmonics: a.common.harmonics,
        mode: b.mode,
        from_branch_point: b.branch_point,
        linear_frequency: crate::modal::modal::dense_eigenpairs(
            model.mass(),
            model.damping(),
            model.stiffness(),
            n,
        )
        .ok()
        .and_then(|p| p.get(b.mode - 1).map(|(l, _)| l.im))
        .unwrap_or(0.0),
        phase_dof: 0,
        points: Vec::new(),
        events: Vec::new(),
        status: Status::StartFailed { residual: None },
    });
    let names: Vec<String> = model
        .coordinate_names()
        .unwrap_or_else(|| (0..n).map(|d| d.to_string()).collect());
    let mut csv = String::from("energy,frequency,amplitude,stable");
    for prefix in ["q0", "v0"] {
        for name in &names {
            csv.push_str(&format!(",{prefix}_{name}"));
        }
    }
    csv.push('\n');
    for p in &bb.points {
        let stable = match p.stable {
            Some(true) => "1",
            Some(false) => "0",
            None => "",
        };
        csv.push_str(&format!(
            "{:.12e},{:.12e},{:.12e},{stable}",
            p.energy, p.frequency, p.amplitude
        ));
        for v in p.initial_displacement.iter().chain(&p.initial_velocity) {
            csv.push_str(&format!(",{v:.12e}"));
        }
        csv.push('\n');
    }
    out.write("csv", csv.as_bytes())?;
    out.json(&bb)?;
    out.render(|p| crate::plot::backbone(&bb, p))?;
    let events = bb
        .events
        .iter()
        .map(|e| SummaryEvent {
            kind: e.kind.clone(),
            parameter: e.frequency,
            amplitude: e.energy,
            omega: None,
        })
        .collect();
    Ok((bb.status, events))
}

fn entry(
    a: &AnalysisSpec,
    status: Status,
    events: Vec<SummaryEvent>,
    files: Vec<String>,
    error: Option<OutputError>,
    t0: Instant,
) -> SummaryEntry {
    SummaryEntry {
        name: a.name().to_string(),
        kind: a.kind().to_string(),
        status: match error {
            Some(_) => "write_failed".to_string(),
            None => status.label().to_string(),
        },
        detail: status,
        wall_seconds: t0.elapsed().as_secs_f64(),
        files,
        events,
        error: error.map(|e| e.to_string()),
    }
}

/// An `frf` or `continuation` analysis: `(parameter, from, to, fixed ω)`, CSV streamed;
/// `order` ties ω to the speed (ω = order · Ω, `parameter = "speed"`).
fn run_response(
    model: &crate::models::MechanicalModel,
    a: &AnalysisSpec,
    (param, from, to, omega): (ParamId, f64, f64, f64),
    order: Option<usize>,
    out: &mut Staged,
    earlier: &mut super::run_time::Earlier,
    progress: &mut dyn Observer,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let name = a.name();
    let csv_path = out.path("csv");
    let file = out.create("csv")?;
    let names = model.coordinate_names();
    let name_of = |d: usize| names.as_ref().map_or(d.to_string(), |n| n[d].clone());
    let reported = a.reported_dofs().cloned();
    let response_dof = a.common.response_dof;
    let mut csv = CsvStream {
        out: BufWriter::new(file),
        names: match &reported {
            Some(d) => d.iter().map(|&d| name_of(d)).collect(),
            None => (0..model.ndof()).map(name_of).collect(),
        },
        error: None,
        progress,
    };
    csv.header(&param.0);
    let mut obs = StreamObserver {
        csv: &mut csv,
        response: reported
            .as_ref()
            .map_or(Some(response_dof), |d| {
                d.iter().position(|&i| i == response_dof)
            })
            .expect("resolve adds the response DOF to the reported ones"),
    };
    // The plotted DOF by name: a reduced rotor's coordinate, or an FE rotor's node DOF.
    let label = match (&names, model.structure()) {
        (Some(n), _) => n.get(response_dof).cloned(),
        (None, crate::models::Structure::Rotor(r)) => r.dof_labels().get(response_dof).cloned(),
        _ => None,
    };
    let mut model = model.clone();
    let hb = match order {
        Some(order) => speed_balance(model, &a.harmonic(), from, order),
        None => {
            if model.synchronous_omega().is_some() {
                // A continuation at fixed ω on a model whose unbalance turns with the rotor:
                // the speed is ω.
                model.set_speed(omega);
            }
            response_balance(model, &a.harmonic(), param, omega)
        }
    };
    let mut hb = match reported {
        Some(d) => hb.reporting(d),
        None => hb,
    };
    let mut curve = continue_balance(
        &mut hb,
        (from, to),
        &a.common.continuation,
        response_dof,
        &mut obs,
    );
    curve.response_label = label;
    finish_curve(name, out, (&csv_path, csv.error.take()), curve, earlier)
}

/// Ends a streamed branch analysis: reports a CSV write error, writes the JSON and the plots,
/// and keeps the curve for later overlays.
pub(super) fn finish_curve(
    name: &str,
    out: &mut Staged,
    (csv_path, csv_error): (&Path, Option<std::io::Error>),
    curve: ResponseCurve,
    earlier: &mut super::run_time::Earlier,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    if let Some(e) = csv_error {
        return Err(OutputError::Io {
            path: csv_path.display().to_string(),
            source: e,
        });
    }
    out.json(&curve)?;
    out.render(|p| crate::plot::response_curve(&curve, p))?;
    let events = curve.events.iter().map(Into::into).collect();
    let status = curve.status.clone();
    earlier.push((name.to_string(), curve));
    Ok((status, events))
}

fn fold_csv(curve: &FoldCurve) -> String {
    let mut s = format!("omega,{},amplitude\n", curve.parameter);
    for p in &curve.points {
        s.push_str(&format!(
            "{:.12e},{:.12e},{:.12e}\n",
            p.omega, p.parameter, p.amplitude
        ));
    }
    s
}
