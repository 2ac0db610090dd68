//! Running the rotordynamic analyses of a `rotor` (or `ross`) model: modal, Campbell,
//! critical speeds, stability, unbalance response and stability maps, with their CSV, JSON
//! and plots, and re-plotting their saved results.

use super::rotor::RotorModel;
use super::rotor_analyses::RotorAnalysis;
use super::run::{render, write_atomic, write_json, OutputError, SummaryEvent};
use crate::modal::hysteretic_rotor::{lossy_campbell, lossy_modal, lossy_stability};
use crate::modal::{
    campbell, critical_speed_analysis, modal, stability, unbalance_response, CampbellOptions,
    CampbellPoint, CampbellResult, CriticalSpeedsResult, ModalOptions, ModalResult, Unbalance,
    UnbalanceResult,
};
use crate::system::Status;
use std::path::Path;

fn linspace(r: [f64; 2], n: usize) -> Vec<f64> {
    crate::explore::bifurcation::grid(r[0], r[1], n)
}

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

fn unbalance_csv(r: &UnbalanceResult) -> String {
    let mut s = String::from("speed");
    for n in &r.nodes {
        for q in ["x_amplitude", "x_phase", "y_amplitude", "y_phase", "major"] {
            s.push_str(&format!(",node{n}.{q}"));
        }
    }
    s.push('\n');
    for p in &r.points {
        s.push_str(&format!("{:.12e}", p.speed));
        for q in &p.responses {
            s.push_str(&format!(
                ",{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
                q.x_amplitude, q.x_phase, q.y_amplitude, q.y_phase, q.major
            ));
        }
        s.push('\n');
    }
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

/// Runs a rotordynamic analysis named `name` into `dir`: NAME.json, NAME.csv, NAME.svg,
/// NAME.png. Returns the status and the summary events.
pub fn run(
    model: &RotorModel,
    a: &RotorAnalysis,
    name: &str,
    dir: &Path,
) -> Result<(Status, Vec<SummaryEvent>), OutputError> {
    let mut rotor = model.rotor.clone();
    let file = |ext: &str| dir.join(format!("{name}.{ext}"));
    match a {
        RotorAnalysis::Modal(m) => {
            let options = ModalOptions { modes: m.modes };
            let r = match &model.loss_factors {
                Some(loss) => lossy_modal(&rotor, loss, m.speed, &options),
                None => modal(&mut rotor, m.speed, &options),
            };
            write_atomic(&file("csv"), modal_csv(&r).as_bytes())?;
            write_json(&file("json"), &r)?;
            render(dir, name, |p| crate::plot::modal(&r, p))?;
            Ok((r.status, Vec::new()))
        }
        RotorAnalysis::Campbell(s) => {
            let opts = CampbellOptions {
                modes: s.modes,
                orders: s.orders.clone(),
            };
            let speeds = linspace(s.speed, s.points);
            let r = match &model.loss_factors {
                Some(loss) => lossy_campbell(&rotor, loss, &speeds, &opts),
                None => campbell(&mut rotor, &speeds, &opts),
            };
            write_atomic(&file("csv"), campbell_csv(&r.points).as_bytes())?;
            write_json(&file("json"), &r)?;
            render(dir, name, |p| crate::plot::campbell(&r, p))?;
            Ok((r.status.clone(), critical_events(&r)))
        }
        RotorAnalysis::CriticalSpeeds(s) => {
            let opts = CampbellOptions {
                modes: s.modes,
                orders: s.orders.clone(),
            };
            let r = critical_speed_analysis(&mut rotor, &linspace(s.speed, s.points), &opts);
            write_atomic(&file("csv"), critical_csv(&r).as_bytes())?;
            write_json(&file("json"), &r)?;
            render(dir, name, |p| crate::plot::campbell(&r.campbell, p))?;
            Ok((r.status.clone(), critical_events(&r.campbell)))
        }
        RotorAnalysis::Stability(s) => {
            let speeds = linspace(s.speed, s.points);
            let r = match &model.loss_factors {
                Some(loss) => lossy_stability(&rotor, loss, &speeds, s.modes),
                None => stability(&mut rotor, &speeds, s.modes),
            };
            write_atomic(&file("csv"), campbell_csv(&r.points).as_bytes())?;
            write_json(&file("json"), &r)?;
            render(dir, name, |p| crate::plot::stability(&r, p))?;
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
            let r = unbalance_response(&rotor, &unbalances, &linspace(u.speed, u.points), &nodes);
            write_atomic(&file("csv"), unbalance_csv(&r).as_bytes())?;
            write_json(&file("json"), &r)?;
            render(dir, name, |p| crate::plot::unbalance(&r, p))?;
            Ok((r.status.clone(), Vec::new()))
        }
        RotorAnalysis::StabilityMap(m) => {
            let rot = model.rotating.as_ref().expect("validated");
            let r = crate::modal::stability_map(
                rot,
                &linspace(m.speed, m.points),
                &linspace(m.axial_force, m.axial_points),
            );
            let mut csv = String::from("speed,axial_force,growth,stable\n");
            for p in &r.points {
                csv.push_str(&format!(
                    "{:.12e},{:.12e},{:.12e},{}\n",
                    p.speed, p.axial_force, p.growth, p.stable as u8
                ));
            }
            write_atomic(&file("csv"), csv.as_bytes())?;
            write_json(&file("json"), &r)?;
            render(dir, name, |p| crate::plot::stability_map(&r, p))?;
            Ok((r.status.clone(), Vec::new()))
        }
    }
}

/// Re-renders a saved rotordynamic result of `kind`; `None` when the kind is not one.
pub fn replot(
    kind: &str,
    value: serde_json::Value,
    dir: &Path,
    name: &str,
) -> Option<Result<Vec<std::path::PathBuf>, String>> {
    let bad = |e: serde_json::Error| e.to_string();
    let out = match kind {
        "modal" => serde_json::from_value::<ModalResult>(value)
            .map_err(bad)
            .and_then(|r| {
                render(dir, name, |p| crate::plot::modal(&r, p)).map_err(|e| e.to_string())
            }),
        "campbell" => serde_json::from_value::<CampbellResult>(value)
            .map_err(bad)
            .and_then(|r| {
                render(dir, name, |p| crate::plot::campbell(&r, p)).map_err(|e| e.to_string())
            }),
        "stability" => serde_json::from_value::<CampbellResult>(value)
            .map_err(bad)
            .and_then(|r| {
                render(dir, name, |p| crate::plot::stability(&r, p)).map_err(|e| e.to_string())
            }),
        "critical_speeds" => serde_json::from_value::<CriticalSpeedsResult>(value)
            .map_err(bad)
            .and_then(|r| {
                render(dir, name, |p| crate::plot::campbell(&r.campbell, p))
                    .map_err(|e| e.to_string())
            }),
        "stability_map" => serde_json::from_value::<crate::modal::StabilityMapResult>(value)
            .map_err(bad)
            .and_then(|r| {
                render(dir, name, |p| crate::plot::stability_map(&r, p)).map_err(|e| e.to_string())
            }),
        "unbalance_response" => serde_json::from_value::<UnbalanceResult>(value)
            .map_err(bad)
            .and_then(|r| {
                render(dir, name, |p| crate::plot::unbalance(&r, p)).map_err(|e| e.to_string())
            }),
        _ => return None,
    };
    Some(out)
}
