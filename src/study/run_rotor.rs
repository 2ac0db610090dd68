//! Running the rotordynamic analyses of a `rotor` (or `ross`) model: modal, Campbell,
//! critical speeds, stability, unbalance response and stability maps, with their CSV, JSON
//! and plots, and re-plotting their saved results.

use super::output::{OutputError, Staged};
use super::rotor::RotorModel;
use super::rotor_analyses::RotorAnalysis;
use super::run::SummaryEvent;
use crate::modal::equilibrium::{has_films, linearised_bearings};
use crate::modal::hysteretic_rotor::{lossy_campbell, lossy_modal, lossy_stability};
use crate::modal::{
    campbell, critical_speed_analysis, equilibria, modal, stability, unbalance_response_streamed,
    CampbellOptions, CampbellPoint, CampbellResult, CriticalSpeedsResult, EquilibriumResult,
    ModalOptions, ModalResult, Unbalance, UnbalancePoint, UnbalanceResult,
};
use crate::system::Status;
use std::io::Write;

const MODE_HEADER: &str =
    "speed,mode,natural_frequency,damped_frequency,damping_ratio,log_dec,whirl\n";

fn campbell_csv(points: &[CampbellPoint]) -> String {
    let mut s = String::from(MODE_HEADER);
    for p in points {
        s.push_str(&format!(
            "{:.12e},{},{:.12e},{:.12e},{:.12e},{:.12e},{}\n",
            p.speed,
            p.mode,
            p.natural_frequency,
            p.damped_frequency,
            p.damping_ratio,
            p.log_dec,
            p.whirl.label()
        ));
    }
    s
}

fn modal_csv(r: &ModalResult) -> String {
    let mut s = String::from(MODE_HEADER);
    for (k, p) in r.points.iter().enumerate() {
        s.push_str(&format!(
            "{:.12e},{k},{:.12e},{:.12e},{:.12e},{:.12e},{}\n",
            r.speed,
            p.natural_frequency,
            p.damped_frequency,
            p.damping_ratio,
            p.log_dec,
            p.whirl.label()
        ));
    }
    s
}

fn critical_csv(r: &CriticalSpeedsResult) -> String {
    let mut s = String::from("speed,mode,order,frequency,whirl\n");
    for c in &r.points {
        s.push_str(&format!(
            "{:.12e},{},{},{:.12e},{}\n",
            c.speed,
            c.mode,
            c.order,
            c.frequency,
            c.whirl.label()
        ));
    }
    s
}

fn unbalance_header(nodes: &[usize]) -> String {
    let mut s = String::from("speed");
    for n in nodes {
        for q in ["x_amplitude", "x_phase", "y_amplitude", "y_phase", "major"] {
            s.push_str(&format!(",node{n}.{q}"));
        }
    }
    s.push('\n');
    s
}

fn unbalance_row(p: &UnbalancePoint) -> String {
    let mut s = format!("{:.12e}", p.speed);
    for q in &p.responses {
        s.push_str(&format!(
            ",{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
            q.x_amplitude, q.x_phase, q.y_amplitude, q.y_phase, q.major
        ));
    }
    s.push('\n');
    s
}

fn critical_events(c: &CampbellResult) -> Vec<SummaryEvent> {
    c.critical_speeds
        .iter()
        .map(|c| SummaryEvent {
            kind: "critical_speed".into(),
            parameter: c.speed,
            amplitude: c.frequency,
            omega: None,
        })
        .collect()
}

/// Runs a rotordynamic analysis into the stage `out`: NAME.json, NAME.csv, NAME.svg,
/// NAME.png. Returns the status and the summary events.
///
/// On fluid-film bearings the rotor's static equilibrium is solved first at the analysis's
/// speeds and the films enter as linear bearings with the coefficients there (tables over
/// those speeds); where the equilibrium is lost the analysis runs on the speeds before and
/// ends with the equilibrium's status.
/// A `limit_cycles` branch is kept in `earlier` under the analysis's `name`, for a later
/// diagram's overlay.
pub fn run(
    model: &RotorModel,
    a: &RotorAnalysis,
    out: &mut Staged,
    (name, earlier): (&str, &mut super::run_time::Earlier),
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let mut rotor = model.rotor.clone();
    let mut speeds = a.speeds();
    let mut film_status = None;
    if let Some(d) = model.dynamic.as_ref().filter(|d| has_films(*d)) {
        let mut eq = equilibria(d, &speeds);
        if let RotorAnalysis::BearingEquilibrium(_) = a {
            if let Some(h) = crate::modal::oil_whirl::locate_hopf(d, &mut eq) {
                eq.hopf = h;
            }
            return bearing_equilibrium(&eq, out);
        }
        if let RotorAnalysis::LimitCycles(l) = a {
            return limit_cycles(d, &mut eq, l, out, (name, earlier));
        }
        speeds.truncate(eq.points.len());
        if !eq.points.is_empty() {
            rotor = rotor.with_bearings(linearised_bearings(d, &model.rotor, &eq));
        }
        film_status = (!eq.status.is_success()).then_some(eq.status);
    }
    // The equilibrium's failure, unless the analysis failed first.
    let settle = |own: &mut Status| {
        if let (true, Some(s)) = (own.is_success(), &film_status) {
            *own = s.clone();
        }
    };
    match a {
        RotorAnalysis::BearingEquilibrium(_) | RotorAnalysis::LimitCycles(_) => {
            unreachable!("validated: the rotor has films")
        }
        RotorAnalysis::Modal(m) => {
            let options = ModalOptions { modes: m.modes };
            let mut r = match (&model.loss_factors, speeds.is_empty()) {
                (_, true) => ModalResult::new(m.speed, Status::Success, Vec::new()),
                (Some(loss), _) => lossy_modal(&rotor, loss, m.speed, &options),
                (None, _) => modal(&mut rotor, m.speed, &options),
            };
            settle(&mut r.status);
            out.write("csv", modal_csv(&r).as_bytes())?;
            out.json(&r)?;
            out.render(|p| crate::plot::modal(&r, p))?;
            Ok((r.status, Vec::new()))
        }
        RotorAnalysis::Campbell(s) => {
            let opts = CampbellOptions {
                modes: s.modes,
                orders: s.orders.clone(),
            };
            let mut r = match &model.loss_factors {
                Some(loss) => lossy_campbell(&rotor, loss, &speeds, &opts),
                None => campbell(&mut rotor, &speeds, &opts),
            };
            settle(&mut r.status);
            out.write("csv", campbell_csv(&r.points).as_bytes())?;
            out.json(&r)?;
            out.render(|p| crate::plot::campbell(&r, p))?;
            Ok((r.status.clone(), critical_events(&r)))
        }
        RotorAnalysis::CriticalSpeeds(s) => {
            let opts = CampbellOptions {
                modes: s.modes,
                orders: s.orders.clone(),
            };
            let mut r = critical_speed_analysis(&mut rotor, &speeds, &opts);
            settle(&mut r.status);
            out.write("csv", critical_csv(&r).as_bytes())?;
            out.json(&r)?;
            out.render(|p| crate::plot::campbell(&r.campbell, p))?;
            Ok((r.status.clone(), critical_events(&r.campbell)))
        }
        RotorAnalysis::Stability(s) => {
            let mut r = match &model.loss_factors {
                Some(loss) => lossy_stability(&rotor, loss, &speeds, s.modes),
                None => stability(&mut rotor, &speeds, s.modes),
            };
            settle(&mut r.status);
            out.write("csv", campbell_csv(&r.points).as_bytes())?;
            out.json(&r)?;
            out.render(|p| crate::plot::stability(&r, p))?;
            let events = r
                .threshold_speed
                .map(|t| SummaryEvent {
                    kind: "instability_threshold".into(),
                    parameter: t,
                    amplitude: 0.0,
                    omega: None,
                })
                .into_iter()
                .collect();
            Ok((r.status.clone(), events))
        }
        RotorAnalysis::Unbalance(u) => {
            let unbalances: Vec<Unbalance> = u
                .unbalance
                .iter()
                .map(|b| Unbalance {
                    node: b.node,
                    magnitude: b.magnitude,
                    phase: b.phase,
                })
                .collect();
            let mut nodes = u.nodes.clone();
            if nodes.is_empty() {
                nodes = unbalances.iter().map(|b| b.node).collect();
                nodes.sort_unstable();
                nodes.dedup();
            }
            // Rows streamed into the CSV's temporary as speeds are solved.
            let csv_path = out.path("csv");
            let mut csv = std::io::BufWriter::new(out.create("csv")?);
            let mut error = csv.write_all(unbalance_header(&nodes).as_bytes()).err();
            let mut r =
                unbalance_response_streamed(&rotor, &unbalances, &speeds, &nodes, &mut |p| {
                    if error.is_none() {
                        error = csv
                            .write_all(unbalance_row(p).as_bytes())
                            .and_then(|()| csv.flush())
                            .err();
                    }
                });
            if let Some(e) = error.or_else(|| csv.into_inner().err().map(|e| e.into_error())) {
                return Err(super::output::io_err(&csv_path)(e));
            }
            settle(&mut r.status);
            out.json(&r)?;
            out.render(|p| crate::plot::unbalance(&r, p))?;
            Ok((r.status.clone(), Vec::new()))
        }
        RotorAnalysis::StabilityMap(m) => {
            let rot = model.rotating.as_ref().expect("validated");
            let r = crate::modal::stability_map(
                rot,
                &speeds,
                &crate::explore::bifurcation::grid(
                    m.axial_force[0],
                    m.axial_force[1],
                    m.axial_points,
                ),
            );
            let mut csv = String::from("speed,axial_force,growth,stable\n");
            for p in &r.points {
                csv.push_str(&format!(
                    "{:.12e},{:.12e},{:.12e},{}\n",
                    p.speed, p.axial_force, p.growth, p.stable as u8
                ));
            }
            out.write("csv", csv.as_bytes())?;
            out.json(&r)?;
            out.render(|p| crate::plot::stability_map(&r, p))?;
            Ok((r.status.clone(), Vec::new()))
        }
    }
}

const EQUILIBRIUM_HEADER: &str = "speed,element,eccentricity_ratio,attitude_angle,sommerfeld,\
kxx,kxy,kyx,kyy,cxx,cxy,cyx,cyy,journal_x,journal_y,load_x,load_y,growth,whirl_frequency\n";

/// A Hopf point as a summary event: the speed, and the whirl frequency as `omega`.
fn hopf_event(h: &crate::modal::oil_whirl::HopfPoint) -> SummaryEvent {
    SummaryEvent {
        kind: "hopf".into(),
        parameter: h.speed,
        amplitude: 0.0,
        omega: Some(h.frequency),
    }
}

/// Writes a bearing-equilibrium sweep: a CSV row per film and speed (`sommerfeld` empty for
/// a film carrying no load or a damper; the rotor's growth and whirl frequency repeated on
/// each film's row), the JSON and the plot; its Hopf points are the summary's events.
fn bearing_equilibrium(
    r: &EquilibriumResult,
    out: &mut Staged,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let mut s = String::from(EQUILIBRIUM_HEADER);
    for p in &r.points {
        for f in &p.films {
            s.push_str(&format!(
                "{:.12e},{},{:.12e},{:.12e},{}",
                p.speed,
                f.element,
                f.eccentricity_ratio,
                f.attitude_angle,
                f.sommerfeld.map_or(String::new(), |v| format!("{v:.12e}"))
            ));
            for v in f
                .stiffness
                .iter()
                .chain(&f.damping)
                .chain(&f.journal)
                .chain(&f.load)
            {
                s.push_str(&format!(",{v:.12e}"));
            }
            for v in [p.growth, p.whirl_frequency] {
                s.push_str(&v.map_or(",".into(), |v| format!(",{v:.12e}")));
            }
            s.push('\n');
        }
    }
    out.write("csv", s.as_bytes())?;
    out.json(r)?;
    out.render(|p| crate::plot::bearing_equilibrium(r, p))?;
    let events = r.hopf.iter().map(hopf_event).collect();
    Ok((r.status.clone(), events))
}

/// The oil-whirl cycles of `model` from the first Hopf point of the equilibria `eq` where
/// the equilibrium loses stability: a CSV row per cycle (speed, whirl frequency and ratio,
/// amplitude at the response DOF, stability), the JSON and the branch's plot; `start_failed`
/// when the range holds no such Hopf point (the equilibria's own failure first).
fn limit_cycles(
    model: &crate::models::MechanicalModel,
    eq: &mut EquilibriumResult,
    l: &super::rotor_analyses::LimitCycleSpec,
    out: &mut Staged,
    (name, earlier): (&str, &mut super::run_time::Earlier),
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    use crate::harmonic::autonomous::{limit_cycles, LimitCycleResult};
    use crate::system::SecondOrderSystem;
    let hopf = crate::modal::oil_whirl::locate_hopf(model, eq).unwrap_or_default();
    let onset = hopf.iter().position(|h| h.loses_stability);
    let response_dof = l.response_dof.unwrap_or_else(|| {
        model
            .nonlinear()
            .iter()
            .find(|e| e.film().is_some())
            .map_or(0, |e| e.dofs()[0])
    });
    // The free whirl under the constant loads alone (unbalances and harmonic loads drive
    // the synchronous response of the other analyses).
    let mut loads = model.loads().clone();
    loads
        .list
        .retain(|l| matches!(l, crate::models::Load::Static(_)));
    let free = model.clone().with_loads(loads, model.spin(0.0).speed);
    let model = &free;
    let found = onset.and_then(|k| {
        // The equilibrium just below the Hopf speed starts the search.
        let near = eq.points.iter().rev().find(|p| p.speed <= hopf[k].speed)?;
        let opts = crate::harmonic::HarmonicOptions {
            harmonics: l.harmonics,
            samples: l.samples,
            subharmonic: 1,
            condense: l.condense,
        };
        limit_cycles(
            model,
            &opts,
            &crate::continuation::ContinuationOptions::default(),
            &hopf[k],
            near,
            (l.speed[0], l.speed[1]),
            response_dof,
            &mut crate::system::Silent,
        )
    });
    // The same branch by shooting, when asked for: an independent method over the range.
    let shooting = match (&found, l.shooting_steps) {
        (Some(c), Some(steps)) => crate::time::newmark_shooting::limit_cycles(
            model,
            &c.curve,
            steps,
            (l.speed[0], l.speed[1]),
            response_dof,
            &mut crate::system::Silent,
        )
        .or(Some(crate::harmonic::response::ResponseCurve {
            status: Status::StartFailed { residual: None },
            kind: "shooting".into(),
            points: Vec::new(),
            events: Vec::new(),
            ..c.curve.clone()
        })),
        _ => None,
    };
    let status = match (&found, eq.status.is_success()) {
        (Some(c), _) => match &shooting {
            Some(s) if c.curve.status.is_success() => s.status.clone(),
            _ => c.curve.status.clone(),
        },
        (None, false) => eq.status.clone(),
        (None, true) => Status::StartFailed { residual: None },
    };
    let r = LimitCycleResult {
        schema_version: crate::harmonic::response::SCHEMA_VERSION,
        kind: "limit_cycles".into(),
        status: status.clone(),
        hopf: onset.map(|k| hopf[k].clone()),
        criticality: found.as_ref().map(|c| c.criticality),
        curve: found.map(|c| c.curve),
        shooting,
    };
    let mut s = String::from("speed,frequency,whirl_ratio,amplitude,stable,method\n");
    let rows = [("harmonic_balance", &r.curve), ("shooting", &r.shooting)];
    for (method, curve) in rows {
        for p in curve.iter().flat_map(|c| &c.points) {
            let w = p.frequency.unwrap_or(f64::NAN);
            s.push_str(&format!(
                "{:.12e},{:.12e},{:.12e},{:.12e},{},{method}\n",
                p.parameter,
                w,
                w / p.parameter,
                p.amplitude,
                p.stable.map_or(String::new(), |b| u8::from(b).to_string())
            ));
        }
    }
    out.write("csv", s.as_bytes())?;
    out.json(&r)?;
    out.render(|p| crate::plot::limit_cycles(&r, p))?;
    if let Some(c) = &r.curve {
        earlier.push((name.to_string(), c.clone()));
    }
    let mut events: Vec<SummaryEvent> = r.hopf.iter().map(hopf_event).collect();
    events.extend(r.curve.iter().flat_map(|c| c.events.iter().map(Into::into)));
    events.extend(
        r.shooting
            .iter()
            .flat_map(|c| c.events.iter().map(Into::into)),
    );
    Ok((status, events))
}

/// Re-renders a saved rotordynamic result of `kind` into `out`; `None` when the kind is not
/// one of them.
pub(super) fn replot(
    kind: &str,
    value: serde_json::Value,
    out: &mut Staged,
) -> Option<Result<(), String>> {
    use super::replot::parse;
    let drawn = match kind {
        "modal" => parse::<ModalResult>(value).map(|r| out.render(|p| crate::plot::modal(&r, p))),
        "campbell" => {
            parse::<CampbellResult>(value).map(|r| out.render(|p| crate::plot::campbell(&r, p)))
        }
        "stability" => {
            parse::<CampbellResult>(value).map(|r| out.render(|p| crate::plot::stability(&r, p)))
        }
        "critical_speeds" => parse::<CriticalSpeedsResult>(value)
            .map(|r| out.render(|p| crate::plot::campbell(&r.campbell, p))),
        "limit_cycles" => parse::<crate::harmonic::autonomous::LimitCycleResult>(value)
            .map(|r| out.render(|p| crate::plot::limit_cycles(&r, p))),
        "bearing_equilibrium" => parse::<EquilibriumResult>(value)
            .map(|r| out.render(|p| crate::plot::bearing_equilibrium(&r, p))),
        "stability_map" => parse::<crate::modal::StabilityMapResult>(value)
            .map(|r| out.render(|p| crate::plot::stability_map(&r, p))),
        "unbalance_response" => {
            parse::<UnbalanceResult>(value).map(|r| out.render(|p| crate::plot::unbalance(&r, p)))
        }
        _ => return None,
    };
    Some(drawn.and_then(|d| d.map_err(|e| e.to_string())))
}
