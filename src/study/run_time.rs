//! Running the time-domain analyses: bifurcation diagrams (CSV streamed as values finish),
//! trajectory views, spectra, Lyapunov exponents, shooting continuation and period-doubling
//! cascades. Every analysis was validated by [`super::resolve_time`]; failures of the
//! numerics end as a status with the partial result written.

use super::dynamics::{Dynamics, Integrator, Model};
use super::output::{OutputError, Staged};
use super::resolve_time::{self as rt, Horizon, Section};
use super::run::SummaryEvent;
use super::schema::AnalysisKind;
use super::time_kinds::{TimeAnalysis, ViewKind};
use crate::continuation::Palc;
use crate::explore::{
    amplitude_spectrum, bifurcation_diagram, sample_trajectory, Diagram, DiagramOptions,
    LyapunovEstimate, Overlay, SectionSampler, Spectrum, Trajectory,
};
use crate::harmonic::response::{curve_events, CurvePoint, ResponseCurve};
use crate::system::{FirstOrderSystem, Observer, ParamId, Status};
use crate::time::{
    largest_lyapunov, period_doubling_cascade, section::hyperplane_crossings_timed, stroboscopic,
    CascadeOptions, Dopri5, IntegratorOptions, Method, Shooting, ShootingOptions, Stepper,
};
use serde::{Deserialize, Serialize};
use std::io::Write;

/// Results kept for later analyses of the same study (overlays).
pub(super) type Earlier = Vec<(String, ResponseCurve)>;

/// Time allowed per requested hyperplane crossing before `section_not_crossed` [s].
const CROSSING_TIME_LIMIT: f64 = 1e3;

/// The validated integrator of an analysis.
fn method<T>(t: &TimeAnalysis<T>) -> Method {
    t.time
        .integrator
        .as_ref()
        .map_or_else(Method::default, |s| {
            s.method(&IntegratorOptions::default()).expect("validated")
        })
}

/// The validated Dormand–Prince options of an analysis on variational equations, `base` when
/// none are given.
fn dormand_prince<T>(t: &TimeAnalysis<T>, base: &IntegratorOptions) -> IntegratorOptions {
    t.time.integrator.as_ref().map_or_else(
        || base.clone(),
        |s| {
            s.dormand_prince(&IntegratorOptions::default())
                .expect("validated")
        },
    )
}

fn setup<T>(model: &Model, t: &TimeAnalysis<T>) -> (Dynamics, Vec<f64>) {
    let d = rt::dynamics(model, t).expect("validated");
    let x0 = rt::initial_state(&d, t).expect("validated");
    (d, x0)
}

/// Runs time-domain analysis `name`; returns its status and events.
pub(super) fn run(
    model: &Model,
    name: &str,
    kind: &AnalysisKind,
    out: &mut Staged,
    earlier: &mut Earlier,
    progress: &mut dyn Observer,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    match kind {
        AnalysisKind::BifurcationDiagram(t) => diagram(model, t, out, earlier, progress),
        AnalysisKind::View(v, t) => view(model, *v, t, out),
        AnalysisKind::Lyapunov(t) => lyapunov(model, t, out),
        AnalysisKind::Shooting(t) => shooting(model, name, t, out, earlier, progress),
        AnalysisKind::Cascade(t) => cascade(model, t, out),
        _ => unreachable!("harmonic-balance kinds run in run.rs"),
    }
}

/// Brute-force section points of a [`Dynamics`] at one parameter value.
#[derive(Clone)]
struct TimeSampler {
    sys: Dynamics,
    param: ParamId,
    method: Method,
    transient: Horizon,
    transient_periods: Option<f64>,
    points: usize,
    perturbation: f64,
    section: Section,
}

impl SectionSampler for TimeSampler {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn set_parameter(&mut self, value: f64) -> bool {
        self.sys.set_param(&self.param, value)
    }
    fn sample(&mut self, state: &mut [f64], out: &mut Vec<f64>) -> Status {
        state.iter_mut().for_each(|x| *x += self.perturbation);
        let mut integ = Integrator::new(&self.sys, &self.method);
        if let Err(s) = integ.start(&mut self.sys, 0.0, state) {
            return s;
        }
        let status = match &self.section {
            Section::Stroboscopic { every } => {
                let Some(tf) = self.sys.forcing_period() else {
                    return Status::start_failed(f64::NAN);
                };
                // A transient in periods stays a number of periods while ω is swept.
                let periods = match self.transient_periods {
                    Some(p) => p,
                    None => self.transient.transient / tf,
                };
                stroboscopic(
                    &mut self.sys,
                    &mut integ,
                    tf,
                    periods.ceil() as usize,
                    self.points,
                    *every,
                    out,
                )
            }
            Section::Hyperplane(plane) => hyperplane_crossings_timed(
                &mut self.sys,
                &mut integ,
                plane,
                self.transient.transient,
                self.points,
                CROSSING_TIME_LIMIT * self.points as f64,
                out,
                None,
            ),
        };
        state.copy_from_slice(integ.x());
        status
    }
}

fn component_or_first(d: &Dynamics, c: &Option<String>) -> usize {
    c.as_ref()
        .map(|c| rt::component(d, c, Vec::new()).expect("validated"))
        .unwrap_or(0)
}

fn status_text(s: &Status) -> &'static str {
    s.label()
}

fn diagram(
    model: &Model,
    t: &TimeAnalysis<super::time_kinds::DiagramSpec>,
    out: &mut Staged,
    earlier: &Earlier,
    progress: &mut dyn Observer,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let (d, x0) = setup(model, t);
    let spec = &t.spec;
    let horizon = rt::horizon(&d, t, (200.0, 0.0), false).expect("validated");
    let section = rt::section(&d, t.section.as_ref())
        .expect("validated")
        .expect("validated");
    let names = d.state_names();
    let component = component_or_first(&d, &spec.component);
    let transient_periods = match (t.horizon.transient_time, d.forcing_period()) {
        (None, Some(_)) => Some(t.horizon.transient_periods.unwrap_or(200.0)),
        _ => None,
    };
    let sampler = TimeSampler {
        param: ParamId(spec.parameter.clone()),
        method: method(t),
        transient: horizon,
        transient_periods,
        points: spec.points,
        perturbation: spec.perturbation,
        section,
        sys: d,
    };
    let opts = DiagramOptions {
        values: spec.values,
        sweep: spec.sweep,
        threads: spec.threads,
    };
    // Rows are streamed as values finish, in the diagram's fixed order.
    let csv_path = out.path("csv");
    let file = out.create("csv")?;
    let mut csv = std::io::BufWriter::new(file);
    let mut header = format!("direction,index,{},point", spec.parameter);
    for n in &names {
        header.push(',');
        header.push_str(n);
    }
    header.push_str(",status\n");
    let mut error = csv.write_all(header.as_bytes()).err();
    let dim = names.len();
    let mut sink = |v: &crate::explore::DiagramValue, done: usize, total: usize| {
        let mut rows = String::new();
        for (k, p) in v.points.chunks_exact(dim).enumerate() {
            rows.push_str(&format!(
                "{},{},{:.12e},{k}",
                v.direction.label(),
                v.index,
                v.parameter
            ));
            for x in p {
                rows.push_str(&format!(",{x:.12e}"));
            }
            rows.push_str(&format!(",{}\n", status_text(&v.status)));
        }
        if v.points.is_empty() {
            rows.push_str(&format!(
                "{},{},{:.12e},,{}{}\n",
                v.direction.label(),
                v.index,
                v.parameter,
                ",".repeat(dim.saturating_sub(1)),
                status_text(&v.status)
            ));
        }
        if error.is_none() {
            error = csv
                .write_all(rows.as_bytes())
                .and_then(|_| csv.flush())
                .err();
        }
        progress.progress(done as f64 / total as f64);
    };
    let mut diagram = bifurcation_diagram(
        &sampler,
        &spec.parameter,
        spec.range[0],
        spec.range[1],
        &x0,
        &opts,
        &mut sink,
    );
    if let Some(e) = error {
        return Err(OutputError::Io {
            path: csv_path.display().to_string(),
            source: e,
        });
    }
    diagram.names = names;
    diagram.component = component;
    diagram.overlay = spec
        .overlay
        .as_ref()
        .and_then(|o| earlier.iter().find(|(n, _)| n == o))
        .map(|(n, c)| overlay(n, c, component, &sampler.section));
    out.json(&diagram)?;
    out.render(|p| crate::plot::bifurcation_diagram(&diagram, p))?;
    Ok((diagram.status.clone(), Vec::new()))
}

/// The section point of each orbit of a branch, for an overlay: the state at t = 0 mod T
/// (stroboscopic), or where a harmonic-balance orbit first crosses the hyperplane (its
/// points carrying their own frequency, as limit cycles do).
fn overlay(name: &str, c: &ResponseCurve, component: usize, section: &Section) -> Overlay {
    let value = |p: &CurvePoint| -> f64 {
        if c.kind == "shooting" {
            return p.coefficients.get(component).copied().unwrap_or(f64::NAN);
        }
        if let (Section::Hyperplane(plane), Some(w)) = (section, p.frequency) {
            return hyperplane_value(plane, &p.coefficients, c.ndof, w, component);
        }
        // Harmonic balance: q(0) = c₀ + Σ cₖ, q̇(0) = Σ k (ω/ν) sₖ, blocks of n DOFs (the
        // curve's reported DOFs when it holds only some).
        let (dof, velocity) = if component < c.ndof {
            (component, false)
        } else {
            (component - c.ndof, true)
        };
        let (n, dof) = match &c.dofs {
            None => (c.ndof, dof),
            Some(d) => match d.iter().position(|&i| i == dof) {
                Some(at) => (d.len(), at),
                None => return f64::NAN,
            },
        };
        let omega = if c.parameter == "omega" {
            p.parameter
        } else {
            c.omega.unwrap_or(f64::NAN)
        };
        let base = omega / c.subharmonic.max(1) as f64;
        let nb = p.coefficients.len() / n.max(1);
        let mut v = if velocity { 0.0 } else { p.coefficients[dof] };
        for k in 1..=(nb.saturating_sub(1) / 2) {
            let (ck, sk) = (
                p.coefficients[(2 * k - 1) * n + dof],
                p.coefficients[2 * k * n + dof],
            );
            v += if velocity { k as f64 * base * sk } else { ck };
        }
        v
    };
    Overlay {
        analysis: name.to_string(),
        parameter: c.points.iter().map(|p| p.parameter).collect(),
        value: c.points.iter().map(value).collect(),
        stable: c.points.iter().map(|p| p.stable).collect(),
        events: c
            .events
            .iter()
            .map(|e| (e.kind.clone(), e.parameter, value(&c.points[e.point])))
            .collect(),
    }
}

/// Component `component` of the HB orbit (n DOFs, base frequency `w` [rad/s]) where it first
/// crosses `plane` in its direction over θ ∈ [0, 2π): 256 samples, the crossing refined by
/// bisection; NaN when the orbit does not cross it.
fn hyperplane_value(
    plane: &crate::time::Hyperplane,
    coef: &[f64],
    n: usize,
    w: f64,
    component: usize,
) -> f64 {
    use crate::harmonic::measure::state_at;
    let m = 256;
    let at = |theta: f64| state_at(coef, n, w, theta);
    let dt = std::f64::consts::TAU / m as f64;
    let mut g0 = plane.g(&at(0.0));
    for j in 1..=m {
        let g1 = plane.g(&at(j as f64 * dt));
        if plane.counts(g0, g1) {
            let (mut a, mut b, mut ga) = ((j - 1) as f64 * dt, j as f64 * dt, g0);
            for _ in 0..50 {
                let c = 0.5 * (a + b);
                let gc = plane.g(&at(c));
                if (gc > 0.0) == (ga > 0.0) {
                    (a, ga) = (c, gc);
                } else {
                    b = c;
                }
            }
            return at(0.5 * (a + b))
                .get(component)
                .copied()
                .unwrap_or(f64::NAN);
        }
        g0 = g1;
    }
    f64::NAN
}

/// Section points of the recorded window `[transient, transient + duration]`.
fn section_points(
    d: &mut Dynamics,
    x0: &[f64],
    method: &Method,
    section: &Section,
    horizon: Horizon,
    limit: Option<usize>,
    traj: &mut Trajectory,
) -> Status {
    let mut integ = Integrator::new(d, method);
    if let Err(s) = integ.start(d, 0.0, x0) {
        return s;
    }
    let mut points = Vec::new();
    let mut times = Vec::new();
    let status = match section {
        Section::Stroboscopic { every } => {
            let tf = d.forcing_period().expect("validated");
            let transient = (horizon.transient / tf).round() as usize;
            let n = match limit {
                Some(n) => n,
                None => (horizon.duration / (tf * *every as f64) + 1e-9).floor() as usize,
            };
            if n == 0 {
                return Status::Success;
            }
            let s = stroboscopic(d, &mut integ, tf, transient, n, *every, &mut points);
            let k = points.len() / d.dim();
            times.extend((0..k).map(|j| (transient + j * every) as f64 * tf));
            s
        }
        Section::Hyperplane(plane) => {
            let (n, window) = match limit {
                Some(n) => (n, CROSSING_TIME_LIMIT * n as f64),
                None => (rt::MAX_SAMPLES, horizon.duration),
            };
            let s = hyperplane_crossings_timed(
                d,
                &mut integ,
                plane,
                horizon.transient,
                n,
                window,
                &mut points,
                Some(&mut times),
            );
            // Marks of a window: running out of window is how the collection ends.
            match (s, limit) {
                (Status::SectionNotCrossed { .. }, None) => Status::Success,
                (s, _) => s,
            }
        }
    };
    crate::explore::trajectory::push_section(traj, &times, &points);
    status
}

fn worse(a: Status, b: Status) -> Status {
    if a.is_success() {
        b
    } else {
        a
    }
}

fn view(
    model: &Model,
    v: ViewKind,
    t: &TimeAnalysis<super::time_kinds::ViewSpec>,
    out: &mut Staged,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let (mut d, x0) = setup(model, t);
    let opts = method(t);
    let poincare = v == ViewKind::PoincareMap;
    let horizon = rt::horizon(&d, t, (100.0, 20.0), !poincare).expect("validated");
    let section = rt::section(&d, t.section.as_ref()).expect("validated");
    let components = rt::view_components(&d, v, &t.spec.components).expect("validated");
    let names = d.state_names();
    let period = d.forcing_period();
    let mut traj = Trajectory::empty(v.tag(), names.clone(), period);
    traj.components = components.clone();
    let mut status = Status::Success;
    if poincare {
        let n = t.spec.samples.unwrap_or(500);
        let s = section.as_ref().expect("validated");
        status = section_points(&mut d, &x0, &opts, s, horizon, Some(n), &mut traj);
    } else {
        let n = t.spec.samples.unwrap_or(4096);
        let mut x = x0.clone();
        let mut integ = Integrator::new(&d, &opts);
        sample_trajectory(
            &mut d,
            &mut integ,
            &mut x,
            horizon.transient,
            horizon.duration,
            n,
            &mut traj,
        );
        status = worse(status, traj.status.clone());
        if v == ViewKind::PhasePortrait {
            if let Some(s) = &section {
                let s = section_points(&mut d, &x0, &opts, s, horizon, None, &mut traj);
                status = worse(status, s);
            }
        }
    }
    traj.status = status.clone();
    if v == ViewKind::Waterfall {
        let c = components[0];
        let n = t.spec.samples.unwrap_or(4096);
        let dt = horizon.duration / n as f64;
        let t0 = horizon.transient;
        let spin = |t: f64| match &d {
            super::dynamics::Dynamics::Matrix(m) => {
                crate::system::SecondOrderSystem::spin(m.system(), t0 + t).speed
            }
            _ => 0.0,
        };
        let orders = t.spec.orders.clone().unwrap_or_else(|| vec![0.5, 1.0, 2.0]);
        let mut w = crate::explore::waterfall::waterfall(
            &names[c],
            &traj.columns[c],
            dt,
            t.spec.slices.unwrap_or(40),
            t.spec.window,
            &orders,
            spin,
        );
        w.status = status.clone();
        out.write("csv", crate::explore::waterfall::order_csv(&w).as_bytes())?;
        out.json(&w)?;
        out.render(|p| crate::plot::waterfall(&w, p))?;
        return Ok((status, Vec::new()));
    }
    if v == ViewKind::Spectrum {
        let c = components[0];
        let dt = horizon.duration / t.spec.samples.unwrap_or(4096) as f64;
        let (frequency, amplitude) = amplitude_spectrum(&traj.columns[c], dt, t.spec.window);
        let s = Spectrum {
            schema_version: crate::explore::trajectory::SCHEMA_VERSION,
            kind: "spectrum".into(),
            component: names[c].clone(),
            window: t.spec.window,
            frequency,
            amplitude,
            forcing_frequency: period.map(|p| std::f64::consts::TAU / p),
            status: status.clone(),
        };
        let mut csv = String::from("frequency,amplitude\n");
        for (f, a) in s.frequency.iter().zip(&s.amplitude) {
            csv.push_str(&format!("{f:.12e},{a:.12e}\n"));
        }
        out.write("csv", csv.as_bytes())?;
        out.json(&s)?;
        out.render(|p| crate::plot::spectrum(&s, p))?;
        return Ok((status, Vec::new()));
    }
    out.write("csv", trajectory_csv(&traj).as_bytes())?;
    out.json(&traj)?;
    out.render(|p| crate::plot::trajectory(&traj, p))?;
    Ok((status, Vec::new()))
}

/// CSV of a trajectory: `t,<components>,section` rows, section points flagged with 1.
fn trajectory_csv(traj: &Trajectory) -> String {
    use std::fmt::Write as _;
    let rows = traj.time.len() + traj.section_time.len();
    let mut s = String::with_capacity(20 * (traj.names.len() + 2) * (rows + 1));
    s.push('t');
    for n in &traj.names {
        s.push(',');
        s.push_str(n);
    }
    s.push_str(",section\n");
    let row = |s: &mut String, t: f64, cols: &[Vec<f64>], k: usize, flag: u8| {
        let _ = write!(s, "{t:.12e}");
        for c in cols {
            let _ = write!(s, ",{:.12e}", c[k]);
        }
        let _ = writeln!(s, ",{flag}");
    };
    for (k, &t) in traj.time.iter().enumerate() {
        row(&mut s, t, &traj.columns, k, 0);
    }
    for (k, &t) in traj.section_time.iter().enumerate() {
        row(&mut s, t, &traj.section, k, 1);
    }
    s
}

fn lyapunov(
    model: &Model,
    t: &TimeAnalysis<super::time_kinds::LyapunovSpec>,
    out: &mut Staged,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let (mut d, x0) = setup(model, t);
    let opts = dormand_prince(t, &IntegratorOptions::default());
    let horizon = rt::horizon(&d, t, (100.0, 500.0), true).expect("validated");
    let every = t
        .spec
        .renormalise_every
        .or(d.forcing_period())
        .unwrap_or(1.0);
    let r = largest_lyapunov(
        &mut d,
        &x0,
        0.0,
        &opts,
        horizon.transient,
        horizon.duration,
        every,
    );
    let est = LyapunovEstimate {
        schema_version: crate::explore::trajectory::SCHEMA_VERSION,
        kind: "lyapunov".into(),
        exponent: r.exponent,
        time: r.history.iter().map(|h| h.0).collect(),
        estimate: r.history.iter().map(|h| h.1).collect(),
        status: r.status.clone(),
    };
    let mut csv = String::from("t,exponent\n");
    for (a, b) in est.time.iter().zip(&est.estimate) {
        csv.push_str(&format!("{a:.12e},{b:.12e}\n"));
    }
    out.write("csv", csv.as_bytes())?;
    out.json(&est)?;
    out.render(|p| crate::plot::lyapunov(&est, p))?;
    Ok((r.status, Vec::new()))
}

/// Integrates `periods` forcing periods from `x0` (the settled state is the shooting guess).
fn settle(
    d: &mut Dynamics,
    x0: &[f64],
    opts: &IntegratorOptions,
    periods: f64,
) -> Result<Vec<f64>, Status> {
    let tf = d.forcing_period().expect("validated");
    let mut integ = Dopri5::new(d.dim(), opts.clone());
    integ.init(d, 0.0, x0);
    match integ.integrate_to(d, periods * tf) {
        Status::Success => Ok(integ.x().to_vec()),
        s => Err(s),
    }
}

/// Streams the shooting branch: parameter, the orbit's section point, stability.
struct ShootingStream<'a> {
    out: std::io::BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
    progress: &'a mut dyn Observer,
}

impl Observer for ShootingStream<'_> {
    fn point(&mut self, parameter: f64, state: &[f64], stable: Option<bool>) {
        let mut row = format!("{parameter:.12e}");
        for x in state {
            row.push_str(&format!(",{x:.12e}"));
        }
        row.push_str(match stable {
            Some(true) => ",1\n",
            Some(false) => ",0\n",
            None => ",\n",
        });
        if self.error.is_none() {
            self.error = self
                .out
                .write_all(row.as_bytes())
                .and_then(|_| self.out.flush())
                .err();
        }
        self.progress.point(parameter, state, stable);
    }
    fn progress(&mut self, f: f64) {
        self.progress.progress(f);
    }
}

/// Largest matrix model whose shooting metric is scaled by the linear response estimate.
const SCALE_ESTIMATE_DOFS: usize = 200;

/// The arclength metric's response scale of a forced shooting branch when none is given: for
/// a matrix model, harmonic balance's estimate from the linear response over the range
/// ([`crate::harmonic::response::response_scale`], H = 1) times max(1, ω) at the range's
/// middle (the state holds velocities too). The settled start state's size alone makes the
/// metric as small as the response is there: the Duffing FRF of `studies/duffing_frf.toml`
/// by shooting took 762 steps at the 0.26 m of ω = 0.5 rad/s, 128 with this scale (the folds
/// unchanged to 1e-10). Other models, and matrix models above [`SCALE_ESTIMATE_DOFS`] (whose
/// uncondensed estimate would be dense LUs of 3n unknowns), keep the start state's size (0:
/// PALC's default).
fn shooting_scale(d: &Dynamics, param: &ParamId, range: [f64; 2], u0: &[f64]) -> f64 {
    let Dynamics::Matrix(ss) = d else {
        return 0.0;
    };
    if ss.ndof() > SCALE_ESTIMATE_DOFS {
        return 0.0;
    }
    let opts = crate::harmonic::HarmonicOptions {
        harmonics: 1,
        ..Default::default()
    };
    let omega = ss.omega();
    let mut hb = crate::harmonic::response::response_balance(
        ss.system().clone(),
        &opts,
        param.clone(),
        omega,
    );
    let guess = hb.linear_guess(range[0]);
    let scale = crate::harmonic::response::response_scale(&mut hb, range[0], range[1], &guess);
    let w = if param.is_omega() {
        0.5 * (range[0] + range[1])
    } else {
        omega
    };
    let scale = scale * w.abs().max(1.0);
    if scale.is_finite() {
        scale.max(crate::linalg::norm_inf(u0))
    } else {
        0.0
    }
}

fn shooting(
    model: &Model,
    name: &str,
    t: &TimeAnalysis<super::time_kinds::ShootingSpec>,
    out: &mut Staged,
    earlier: &mut Earlier,
    progress: &mut dyn Observer,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let (mut d, x0) = setup(model, t);
    let s = &t.spec;
    let param = ParamId(s.parameter.clone());
    let component = component_or_first(&d, &s.component);
    let names = d.state_names();
    let sopts = ShootingOptions {
        integrator: dormand_prince(t, &ShootingOptions::default().integrator),
        ..Default::default()
    };
    d.set_param(&param, s.range[0]);
    let omega = d.param(&ParamId::omega());
    let csv_path = out.path("csv");
    let file = out.create("csv")?;
    let mut stream = ShootingStream {
        out: std::io::BufWriter::new(file),
        error: None,
        progress,
    };
    let mut header = s.parameter.clone();
    for n in &names {
        header.push(',');
        header.push_str(n);
    }
    header.push_str(",stable\n");
    stream.error = stream.out.write_all(header.as_bytes()).err();
    let n = d.dim();
    let mut curve = ResponseCurve {
        schema_version: crate::harmonic::response::SCHEMA_VERSION,
        kind: "shooting".into(),
        parameter: s.parameter.clone(),
        omega: if param.is_omega() { None } else { omega },
        response_dof: component,
        response_label: None,
        ndof: n,
        dofs: None,
        harmonics: 0,
        subharmonic: s.subharmonic,
        samples: 0,
        points: Vec::new(),
        events: Vec::new(),
        status: Status::Success,
        stats: Default::default(),
        stability_method: s.continuation.stability.then(|| "monodromy".to_string()),
        stability_order: s.continuation.stability.then_some(n as f64),
    };
    let guess = settle(
        &mut d,
        &x0,
        &sopts.integrator,
        (s.settle_periods * s.subharmonic) as f64,
    );
    match guess {
        Err(status) => curve.status = status,
        Ok(u0) => {
            let mut copts = s.continuation.clone();
            if copts.state_scale == 0.0 {
                copts.state_scale = shooting_scale(&d, &param, s.range, &u0);
            }
            let mut sh = Shooting::forced(d, param.clone(), s.subharmonic, sopts)
                .expect("validated: forced model, known parameter");
            let branch = Palc::new(
                &mut sh,
                copts,
                s.range[0],
                s.range[1],
                &s.parameter,
                &mut stream,
            )
            .run(u0);
            curve.points = branch
                .points
                .iter()
                .map(|p| {
                    let amplitude = sh.peak_amplitude(&p.state, p.parameter, component);
                    CurvePoint {
                        parameter: p.parameter,
                        amplitude,
                        amplitudes: vec![amplitude],
                        stable: p.stable,
                        multipliers: p.multipliers.clone(),
                        event: p.event,
                        coefficients: p.state.clone(),
                        frequency: None,
                    }
                })
                .collect();
            curve.events = curve_events(&branch.events, &curve.points);
            curve.status = branch.status;
            curve.stats = branch.stats;
        }
    }
    let error = stream.error.take();
    super::run::finish_curve(name, out, (&csv_path, error), curve, earlier)
}

/// The result of `period_doubling_cascade`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CascadeResult {
    /// Layout version.
    pub schema_version: u32,
    /// Always `period_doubling_cascade`.
    pub kind: String,
    /// The continued parameter.
    pub parameter: String,
    /// Located doublings, with the Feigenbaum ratios and the branches.
    pub cascade: crate::time::Cascade,
    /// The branches' section points drawn as a diagram.
    pub diagram: Diagram,
}

fn cascade(
    model: &Model,
    t: &TimeAnalysis<super::time_kinds::CascadeSpec>,
    out: &mut Staged,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let (d, x0) = setup(model, t);
    let s = &t.spec;
    let component = component_or_first(&d, &s.component);
    let names = d.state_names();
    let defaults = CascadeOptions::default();
    let opts = CascadeOptions {
        continuation: s.continuation.clone(),
        shooting: ShootingOptions {
            integrator: dormand_prince(t, &defaults.shooting.integrator),
            ..defaults.shooting.clone()
        },
        max_doublings: s.doublings,
        ..defaults
    };
    let c = period_doubling_cascade(
        d,
        ParamId(s.parameter.clone()),
        s.range[0],
        s.range[1],
        &x0,
        &opts,
    );
    // Branches joined by a break (NaN), doublings as events.
    let mut ov = Overlay {
        analysis: "shooting".into(),
        parameter: Vec::new(),
        value: Vec::new(),
        stable: Vec::new(),
        events: Vec::new(),
    };
    for b in &c.branches {
        for p in &b.points {
            ov.parameter.push(p.parameter);
            ov.value
                .push(p.state.get(component).copied().unwrap_or(f64::NAN));
            ov.stable.push(p.stable);
        }
        ov.parameter.push(f64::NAN);
        ov.value.push(f64::NAN);
        ov.stable.push(None);
    }
    ov.events = c
        .doublings
        .iter()
        .map(|p| {
            (
                "period_doubling".to_string(),
                p.parameter,
                p.state.get(component).copied().unwrap_or(f64::NAN),
            )
        })
        .collect();
    let diagram = Diagram {
        schema_version: crate::explore::bifurcation::SCHEMA_VERSION,
        kind: "period_doubling_cascade".into(),
        names,
        component,
        overlay: Some(ov),
        parameter: s.parameter.clone(),
        grid: vec![s.range[0], s.range[1]],
        dim: x0.len(),
        values: Vec::new(),
        status: c.status.clone(),
    };
    let mut csv = format!(
        "doubling,subharmonic,{},multiplier_re,multiplier_im,ratio\n",
        s.parameter
    );
    for (k, p) in c.doublings.iter().enumerate() {
        let m = p.multiplier.unwrap_or([f64::NAN, f64::NAN]);
        let ratio = if k >= 2 {
            c.ratios.get(k - 2).copied()
        } else {
            None
        };
        csv.push_str(&format!(
            "{},{},{:.12e},{:.12e},{:.12e},{}\n",
            k + 1,
            p.subharmonic,
            p.parameter,
            m[0],
            m[1],
            ratio.map(|r| format!("{r:.12e}")).unwrap_or_default()
        ));
    }
    out.write("csv", csv.as_bytes())?;
    let events = c
        .doublings
        .iter()
        .map(|p| SummaryEvent {
            kind: "period_doubling".into(),
            parameter: p.parameter,
            amplitude: p.state.get(component).copied().unwrap_or(f64::NAN),
            omega: None,
        })
        .collect();
    let status = c.status.clone();
    let result = CascadeResult {
        schema_version: crate::explore::bifurcation::SCHEMA_VERSION,
        kind: "period_doubling_cascade".into(),
        parameter: s.parameter.clone(),
        cascade: c,
        diagram,
    };
    out.json(&result)?;
    out.render(|p| crate::plot::bifurcation_diagram(&result.diagram, p))?;
    Ok((status, events))
}
