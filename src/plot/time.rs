//! Plots of time-domain results: bifurcation diagrams (with an optional continuation branch
//! drawn over them), time series, phase portraits with section points, orbits, Poincaré maps,
//! amplitude spectra (log scale) and Lyapunov-exponent convergence.

use super::style::{self, Figure, Frame, Marker, OrMessage};
use super::PlotError;
use crate::explore::{Diagram, Direction, Spectrum, Trajectory};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Colours of the sweeps and of the trajectory components (Tableau 10).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draws a bifurcation diagram to `path` (`.svg` or `.png`).
pub fn bifurcation_diagram(d: &Diagram, path: &Path) -> Result<(), PlotError> {
    style::render(&DiagramFigure(d), path)
}

/// Draws a trajectory view (time series, phase portrait, orbit or Poincaré map) to `path`.
pub fn trajectory(t: &Trajectory, path: &Path) -> Result<(), PlotError> {
    style::render(&TrajectoryFigure(t), path)
}

/// Draws an amplitude spectrum with a logarithmic amplitude axis to `path`.
pub fn spectrum(s: &Spectrum, path: &Path) -> Result<(), PlotError> {
    style::render(&SpectrumFigure(s), path)
}

/// Draws the running estimate of the largest Lyapunov exponent to `path`.
pub fn lyapunov(l: &crate::explore::LyapunovEstimate, path: &Path) -> Result<(), PlotError> {
    style::render(&LyapunovFigure(l), path)
}

fn ranges(data: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let pts: Vec<(f64, f64)> = data.filter_map(|(x, y)| style::finite(x, y)).collect();
    match style::bounds(&pts) {
        Some((x, y)) => (style::padded(x.0, x.1), style::padded(y.0, y.1)),
        None => ((0.0, 1.0), (0.0, 1.0)),
    }
}

fn name_of(names: &[String], i: usize) -> String {
    names.get(i).cloned().unwrap_or_else(|| format!("x{i}"))
}

struct DiagramFigure<'d>(&'d Diagram);

impl DiagramFigure<'_> {
    /// (parameter, value) of every recorded section point of one direction.
    fn points(&self, direction: Direction) -> Vec<(f64, f64)> {
        let d = self.0;
        let dim = d.dim.max(1);
        d.values
            .iter()
            .filter(|v| v.direction == direction)
            .flat_map(|v| {
                v.points
                    .chunks_exact(dim)
                    .filter_map(move |p| p.get(d.component).map(|&y| (v.parameter, y)))
            })
            .filter_map(|(x, y)| style::finite(x, y))
            .collect()
    }
}

impl Figure for DiagramFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let d = self.0;
        let sweeps: Vec<(Direction, Vec<(f64, f64)>)> =
            [Direction::Down, Direction::Up, Direction::Independent]
                .into_iter()
                .map(|dir| (dir, self.points(dir)))
                .filter(|s| !s.1.is_empty())
                .collect();
        let branch: Vec<Option<(f64, f64)>> = d
            .overlay
            .iter()
            .flat_map(|o| {
                o.parameter
                    .iter()
                    .zip(&o.value)
                    .map(|(&x, &y)| style::finite(x, y))
            })
            .collect();
        let mut x_data: Vec<(f64, f64)> = sweeps.iter().flat_map(|s| s.1.clone()).collect();
        x_data.extend(branch.iter().flatten());
        // The grid fixes the x range even where the sweep failed.
        if let (Some(&a), Some(&b)) = (d.grid.first(), d.grid.last()) {
            if let Some(&(_, y)) = x_data.first() {
                x_data.push((a, y));
                x_data.push((b, y));
            }
        }
        let (x, y) = ranges(x_data.iter().copied());
        let comp = name_of(&d.names, d.component);
        let frame = Frame {
            title: if d.kind == "period_doubling_cascade" {
                format!("Period-doubling cascade in {}", d.parameter)
            } else {
                format!("Bifurcation diagram in {}", d.parameter)
            },
            x_desc: axis_name(&d.parameter),
            y_desc: format!("{comp} at the section"),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if x_data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no section points");
        }
        let mut labels = Vec::new();
        let mut shapes: Vec<Vec<(f64, f64)>> = Vec::new();
        for (dir, pts) in &sweeps {
            let colour = match dir {
                Direction::Up => PALETTE[0],
                Direction::Down => PALETTE[1],
                Direction::Independent => style::CURVE,
            };
            let label = match dir {
                Direction::Up => "sweep up",
                Direction::Down => "sweep down",
                Direction::Independent => "independent starts",
            };
            // Down sweeps as rings under the filled up-sweep dots: where the sweeps agree
            // both show, where they differ (hysteresis) each is plain.
            let (r, fill) = match dir {
                Direction::Down => (3, colour.stroke_width(1)),
                _ => (2, colour.filled()),
            };
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, r, fill)))
                .msg()?
                .label(label)
                .legend(move |(px, py)| Circle::new((px + 20, py), r + 1, fill));
            labels.push(label.to_string());
            shapes.extend(pts.iter().step_by(7).map(|&p| vec![p]));
        }
        if let Some(o) = &d.overlay {
            let mut solid = false;
            let mut dashed = false;
            for run in stability_runs(&branch, &o.stable) {
                shapes.push(run.1.clone());
                if run.0 {
                    let s = DashedLineSeries::new(
                        run.1,
                        style::DASH.0,
                        style::DASH.1,
                        style::line_style(),
                    );
                    let a = chart.draw_series(s).msg()?;
                    if !dashed {
                        a.label(format!("{} unstable", o.analysis))
                            .legend(style::dashed_sample);
                        labels.push(format!("{} unstable", o.analysis));
                        dashed = true;
                    }
                } else {
                    let a = chart
                        .draw_series(LineSeries::new(run.1, style::line_style()))
                        .msg()?;
                    if !solid {
                        a.label(format!("{} stable", o.analysis))
                            .legend(style::solid_sample);
                        labels.push(format!("{} stable", o.analysis));
                        solid = true;
                    }
                }
            }
            let mut kinds: Vec<&str> = o.events.iter().map(|e| e.0.as_str()).collect();
            kinds.sort_by_key(|k| Marker::of(k));
            kinds.dedup();
            for kind in kinds {
                let marker = Marker::of(kind);
                let pts: Vec<(f64, f64)> = o
                    .events
                    .iter()
                    .filter(|e| e.0 == kind)
                    .filter_map(|e| style::finite(e.1, e.2))
                    .collect();
                shapes.extend(pts.iter().map(|&p| vec![p]));
                let label = Marker::label(kind);
                chart
                    .draw_series(pts.into_iter().map(|p| marker.element(p)))
                    .msg()?
                    .label(label.as_str())
                    .legend(move |p| marker.sample(p));
                labels.push(label);
            }
        }
        style::legend(&mut chart, &shapes, &labels)
    }
}

/// Consecutive runs of a branch drawn in one style: `(dashed, points)`; a segment is dashed
/// when either end is known unstable; missing points break the runs.
fn stability_runs(
    points: &[Option<(f64, f64)>],
    stable: &[Option<bool>],
) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    let mut open = false;
    for i in 1..points.len() {
        let (Some(a), Some(b)) = (points[i - 1], points[i]) else {
            open = false;
            continue;
        };
        let unstable = |k: usize| stable.get(k).copied().flatten() == Some(false);
        let dashed = unstable(i - 1) || unstable(i);
        match runs.last_mut() {
            Some(run) if open && run.0 == dashed => run.1.push(b),
            _ => runs.push((dashed, vec![a, b])),
        }
        open = true;
    }
    runs
}

/// Axis label of a parameter, with units where the name says them.
/// The axis label of a continuation or sweep parameter (with its unit when known).
pub(super) fn axis_name(parameter: &str) -> String {
    match parameter {
        "omega" => "ω [rad/s]".into(),
        "speed" => "Ω [rad/s]".into(),
        p => p.to_string(),
    }
}

struct TrajectoryFigure<'t>(&'t Trajectory);

impl Figure for TrajectoryFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let t = self.0;
        let comps: Vec<usize> = t
            .components
            .iter()
            .copied()
            .filter(|&c| c < t.columns.len())
            .collect();
        match t.kind.as_str() {
            "time_series" => self.time_series(root, &comps),
            _ => self.plane(root, &comps),
        }
    }
}

impl TrajectoryFigure<'_> {
    fn time_series<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        comps: &[usize],
    ) -> Result<(), String> {
        let t = self.0;
        let lines: Vec<Vec<(f64, f64)>> = comps
            .iter()
            .map(|&c| {
                t.time
                    .iter()
                    .zip(&t.columns[c])
                    .filter_map(|(&x, &y)| style::finite(x, y))
                    .collect()
            })
            .collect();
        let (x, y) = ranges(lines.iter().flatten().copied());
        let frame = Frame {
            title: "Time series".into(),
            x_desc: "t [s]".into(),
            y_desc: comps
                .iter()
                .map(|&c| name_of(&t.names, c))
                .collect::<Vec<_>>()
                .join(", "),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if lines.iter().all(|l| l.is_empty()) {
            return style::centre_note(&mut chart, &frame, "no samples");
        }
        let mut labels = Vec::new();
        for (k, (line, &c)) in lines.iter().zip(comps).enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let label = name_of(&t.names, c);
            chart
                .draw_series(LineSeries::new(line.clone(), colour.stroke_width(1)))
                .msg()?
                .label(label.as_str())
                .legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 40, py)], colour.stroke_width(3))
                });
            labels.push(label);
        }
        style::legend(&mut chart, &lines, &labels)
    }

    /// Phase portrait, orbit or Poincaré map: component a against component b.
    fn plane<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        comps: &[usize],
    ) -> Result<(), String> {
        let t = self.0;
        let (a, b) = match comps {
            [a, b, ..] => (*a, *b),
            [a] => (*a, *a),
            [] => (0, 0),
        };
        let get = |cols: &Vec<Vec<f64>>| -> Vec<(f64, f64)> {
            match (cols.get(a), cols.get(b)) {
                (Some(x), Some(y)) => x
                    .iter()
                    .zip(y)
                    .filter_map(|(&x, &y)| style::finite(x, y))
                    .collect(),
                _ => Vec::new(),
            }
        };
        let map = t.kind == "poincare_map";
        let line = if map { Vec::new() } else { get(&t.columns) };
        let section = if t.kind == "orbit" {
            Vec::new()
        } else {
            get(&t.section)
        };
        let (mut x, mut y) = ranges(line.iter().chain(&section).copied());
        if t.kind == "orbit" {
            // Equal scales: a circular whirl orbit must look circular.
            let aspect = f64::from(style::SIZE.0 - 190) / f64::from(style::SIZE.1 - 130);
            let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
            let half_y = (0.5 * (y.1 - y.0)).max(0.5 * (x.1 - x.0) / aspect);
            let half_x = half_y * aspect;
            x = (cx - half_x, cx + half_x);
            y = (cy - half_y, cy + half_y);
        }
        let title = match t.kind.as_str() {
            "orbit" => "Orbit",
            "poincare_map" => "Poincaré map",
            _ => "Phase portrait",
        };
        let frame = Frame {
            title: title.into(),
            x_desc: name_of(&t.names, a),
            y_desc: name_of(&t.names, b),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if line.is_empty() && section.is_empty() {
            return style::centre_note(&mut chart, &frame, "no samples");
        }
        let mut labels = Vec::new();
        let mut shapes: Vec<Vec<(f64, f64)>> = Vec::new();
        if !line.is_empty() {
            chart
                .draw_series(LineSeries::new(line.clone(), PALETTE[0].stroke_width(1)))
                .msg()?
                .label("trajectory")
                .legend(|(px, py)| {
                    PathElement::new(vec![(px, py), (px + 40, py)], PALETTE[0].stroke_width(3))
                });
            labels.push("trajectory".to_string());
            shapes.push(line);
        }
        if !section.is_empty() {
            let (r, colour) = if map {
                (2, style::CURVE)
            } else {
                (4, PALETTE[3])
            };
            chart
                .draw_series(section.iter().map(|&p| Circle::new(p, r, colour.filled())))
                .msg()?
                .label("section points")
                .legend(move |(px, py)| Circle::new((px + 20, py), 4, colour.filled()));
            labels.push("section points".to_string());
            shapes.extend(section.iter().map(|&p| vec![p]));
        }
        style::legend(&mut chart, &shapes, &labels)
    }
}

struct SpectrumFigure<'s>(&'s Spectrum);

impl Figure for SpectrumFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let s = self.0;
        let pts: Vec<(f64, f64)> = s
            .frequency
            .iter()
            .zip(&s.amplitude)
            .filter_map(|(&f, &a)| style::finite(f, a))
            .filter(|p| p.1 > 0.0)
            .collect();
        let top = pts.iter().map(|p| p.1).fold(0.0, f64::max);
        // Eleven decades below the peak: beyond that lies integrator noise.
        let floor = (top * 1e-11).max(f64::MIN_POSITIVE);
        let y = if top > 0.0 {
            (floor, top * 3.0)
        } else {
            (1e-12, 1.0)
        };
        let fmax = pts.last().map_or(1.0, |p| p.0).max(1e-12);
        root.fill(&WHITE).msg()?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("Amplitude spectrum of {}", s.component),
                (style::FONT, 24),
            )
            .margin(20)
            .margin_right(40)
            .x_label_area_size(70)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..fmax, (y.0..y.1).log_scale())
            .msg()?;
        let fx = style::tick_formatter(0.0, fmax);
        chart
            .configure_mesh()
            .x_desc("ω [rad/s]")
            .y_desc(format!("0-peak amplitude of {}", s.component))
            .axis_desc_style((style::FONT, 20))
            .label_style((style::FONT, 18))
            .x_labels(10)
            .y_labels(12)
            .x_label_formatter(&fx)
            .y_label_formatter(&|v: &f64| format!("{v:.0e}"))
            .bold_line_style(BLACK.mix(0.15))
            .light_line_style(BLACK.mix(0.05))
            .axis_style(BLACK.stroke_width(1))
            .draw()
            .msg()?;
        if let Some(w) = s.forcing_frequency.filter(|w| *w > 0.0 && w.is_finite()) {
            let n = ((fmax / w).floor() as usize).min(50);
            chart
                .draw_series((1..=n).map(|k| {
                    let f = k as f64 * w;
                    PathElement::new(
                        vec![(f, y.0), (f, y.1)],
                        PALETTE[3].mix(0.5).stroke_width(1),
                    )
                }))
                .msg()?
                .label("multiples of the forcing frequency")
                .legend(|(px, py)| {
                    PathElement::new(
                        vec![(px, py), (px + 40, py)],
                        PALETTE[3].mix(0.7).stroke_width(2),
                    )
                });
        }
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|&(f, a)| (f, a.max(y.0))),
                style::CURVE.stroke_width(1),
            ))
            .msg()?
            .label(format!("{:?} window", s.window).to_lowercase())
            .legend(style::solid_sample);
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .margin(12)
            .legend_area_size(48)
            .label_font((style::FONT, 18))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.6))
            .draw()
            .msg()
    }
}

struct LyapunovFigure<'l>(&'l crate::explore::LyapunovEstimate);

impl Figure for LyapunovFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let l = self.0;
        let line: Vec<(f64, f64)> = l
            .time
            .iter()
            .zip(&l.estimate)
            .filter_map(|(&t, &e)| style::finite(t, e))
            .collect();
        let (x, mut y) = ranges(
            line.iter()
                .copied()
                .chain(std::iter::once((line.first().map_or(0.0, |p| p.0), 0.0))),
        );
        if y.0 > 0.0 {
            y.0 = 0.0;
        }
        let frame = Frame {
            title: format!("Largest Lyapunov exponent: λ₁ = {:.4} 1/s", l.exponent),
            x_desc: "t [s]".into(),
            y_desc: "running estimate of λ₁ [1/s]".into(),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if line.is_empty() {
            return style::centre_note(&mut chart, &frame, "no estimate");
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x.0, 0.0), (x.1, 0.0)],
                BLACK.mix(0.4).stroke_width(1),
            )))
            .msg()?;
        chart
            .draw_series(LineSeries::new(line.clone(), style::line_style()))
            .msg()?
            .label("λ₁(t)")
            .legend(style::solid_sample);
        style::legend(&mut chart, &[line], &["λ₁(t)".to_string()])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explore::bifurcation::{DiagramValue, Overlay, SCHEMA_VERSION};
    use crate::explore::{LyapunovEstimate, Window};
    use crate::system::Status;

    fn out(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("whirl_plot_time_{name}"))
    }

    fn both(name: &str, draw: impl Fn(&Path) -> Result<(), PlotError>) {
        for ext in ["svg", "png"] {
            let p = out(&format!("{name}.{ext}"));
            draw(&p).unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 0);
        }
    }

    fn diagram(values: Vec<DiagramValue>, overlay: Option<Overlay>) -> Diagram {
        Diagram {
            schema_version: SCHEMA_VERSION,
            kind: "bifurcation_diagram".into(),
            names: vec!["q0".into(), "v0".into()],
            component: 0,
            overlay,
            parameter: "omega".into(),
            grid: vec![1.0, 2.0],
            dim: 2,
            values,
            status: Status::Success,
        }
    }

    #[test]
    fn diagrams_draw_including_degenerate_ones() {
        let values: Vec<DiagramValue> = (0..40)
            .flat_map(|i| {
                let p = 1.0 + i as f64 / 39.0;
                [Direction::Up, Direction::Down].map(|direction| DiagramValue {
                    direction,
                    index: i,
                    parameter: p,
                    points: (0..8)
                        .flat_map(|k| [p.sin() * k as f64, f64::NAN])
                        .collect(),
                    status: Status::Success,
                })
            })
            .collect();
        let overlay = Overlay {
            analysis: "frf".into(),
            parameter: (0..50).map(|i| 1.0 + i as f64 / 49.0).collect(),
            value: (0..50).map(|i| (i as f64 / 10.0).cos()).collect(),
            stable: (0..50).map(|i| Some(!(20..30).contains(&i))).collect(),
            events: vec![
                ("fold".into(), 1.4, 0.5),
                ("period_doubling".into(), 1.6, 0.1),
            ],
        };
        both("diagram", |p| {
            bifurcation_diagram(&diagram(values.clone(), Some(overlay.clone())), p)
        });
        both("diagram_empty", |p| {
            bifurcation_diagram(&diagram(vec![], None), p)
        });
    }

    #[test]
    fn trajectory_views_and_spectrum_draw() {
        let mut t = Trajectory::empty("time_series", vec!["q0".into(), "v0".into()], Some(1.0));
        for i in 0..500 {
            let s = i as f64 * 0.01;
            t.time.push(s);
            t.columns[0].push(s.cos());
            t.columns[1].push(-s.sin());
        }
        t.section_time = vec![0.0, 1.0];
        t.section = vec![vec![1.0, 0.5], vec![0.0, -0.8]];
        for kind in ["time_series", "phase_portrait", "orbit", "poincare_map"] {
            t.kind = kind.into();
            both(kind, |p| trajectory(&t, p));
            let e = Trajectory::empty(kind, vec!["a".into()], None);
            both(&format!("{kind}_empty"), |p| trajectory(&e, p));
        }
        let s = Spectrum {
            schema_version: 1,
            kind: "spectrum".into(),
            component: "q0".into(),
            window: Window::Hann,
            frequency: (0..200).map(|k| k as f64 * 0.1).collect(),
            amplitude: (0..200)
                .map(|k| 1e-3 / (1.0 + (k as f64 - 30.0).powi(2)))
                .collect(),
            forcing_frequency: Some(3.0),
            status: Status::Success,
        };
        both("spectrum", |p| spectrum(&s, p));
        let empty = Spectrum {
            frequency: vec![],
            amplitude: vec![],
            ..s.clone()
        };
        both("spectrum_empty", |p| spectrum(&empty, p));
        let l = LyapunovEstimate {
            schema_version: 1,
            kind: "lyapunov".into(),
            exponent: 0.9,
            time: (1..100).map(|i| i as f64).collect(),
            estimate: (1..100).map(|i| 0.9 + 1.0 / i as f64).collect(),
            status: Status::Success,
        };
        both("lyapunov", |p| lyapunov(&l, p));
    }
}
