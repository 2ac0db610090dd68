//! Plots of response curves (FRF or continuation in a named parameter) and fold curves.

use super::style::{self, Figure, Frame, Marker, OrMessage};
use super::PlotError;
use crate::harmonic::fold_curve::FoldCurve;
use crate::harmonic::response::ResponseCurve;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Draws a response curve to `path` (`.svg` or `.png`): stable parts solid, unstable parts
/// dashed, events marked by kind.
pub fn response_curve(curve: &ResponseCurve, path: &Path) -> Result<(), PlotError> {
    style::render(&ResponseFigure(curve, None), path)
}

/// Another method's solutions of the same branch, drawn as markers over a response curve:
/// hollow circles where stable, crosses where unstable.
pub struct Marks<'m> {
    /// Legend label of the stable markers (the unstable ones get "… (unstable)").
    pub label: &'m str,
    /// (parameter, amplitude, stable).
    pub points: Vec<(f64, f64, Option<bool>)>,
}

/// [`response_curve`] with `marks` drawn over it.
pub fn response_curve_marked(
    curve: &ResponseCurve,
    marks: &Marks<'_>,
    path: &Path,
) -> Result<(), PlotError> {
    style::render(&ResponseFigure(curve, Some(marks)), path)
}

/// Color of [`Marks`].
const MARKS: RGBColor = RGBColor(200, 50, 40);

/// Draws a fold curve in the (ω, parameter) plane to `path` (`.svg` or `.png`), cusps marked.
pub fn fold_curve(curve: &FoldCurve, path: &Path) -> Result<(), PlotError> {
    style::render(&FoldFigure(curve), path)
}

/// A run of consecutive segments drawn in one style.
struct Run {
    dashed: bool,
    /// Index of the last point in the run.
    end: usize,
    points: Vec<(f64, f64)>,
}

/// Splits a response curve into solid/dashed runs; a segment is dashed when either end is
/// known unstable. Returns the runs and the finite points not on any segment.
fn runs(curve: &ResponseCurve) -> (Vec<Run>, Vec<(f64, f64)>) {
    let pts = &curve.points;
    let xy: Vec<Option<(f64, f64)>> = pts
        .iter()
        .map(|p| style::finite(p.parameter, p.amplitude))
        .collect();
    let mut used = vec![false; pts.len()];
    let mut runs: Vec<Run> = Vec::new();
    for i in 1..pts.len() {
        let (Some(a), Some(b)) = (xy[i - 1], xy[i]) else {
            continue;
        };
        let dashed = pts[i - 1].stable == Some(false) || pts[i].stable == Some(false);
        used[i - 1] = true;
        used[i] = true;
        match runs.last_mut() {
            Some(run) if run.dashed == dashed && run.end == i - 1 => {
                run.points.push(b);
                run.end = i;
            }
            _ => runs.push(Run {
                dashed,
                end: i,
                points: vec![a, b],
            }),
        }
    }
    let lone = xy
        .iter()
        .zip(&used)
        .filter_map(|(p, &u)| if u { None } else { *p })
        .collect();
    (runs, lone)
}

/// Finite event positions grouped by kind, in marker order.
pub(super) fn events_by_kind<'k>(
    events: impl Iterator<Item = (&'k str, f64, f64)>,
) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (kind, x, y) in events {
        let Some(p) = style::finite(x, y) else {
            continue;
        };
        match groups.iter_mut().find(|g| g.0 == kind) {
            Some(g) => g.1.push(p),
            None => groups.push((kind.to_string(), vec![p])),
        }
    }
    groups.sort_by_key(|g| Marker::of(&g.0));
    groups
}

/// Axis ranges of the data (unit square when there is none).
fn ranges(data: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    match style::bounds(data) {
        Some((x, y)) => (style::padded(x.0, x.1), style::padded(y.0, y.1)),
        None => ((0.0, 1.0), (0.0, 1.0)),
    }
}

/// Draws event markers, one labelled series per kind; appends their legend labels.
pub(super) fn draw_events<'a, DB: DrawingBackend + 'a>(
    chart: &mut style::Chart<'a, DB>,
    groups: &[(String, Vec<(f64, f64)>)],
    labels: &mut Vec<String>,
) -> Result<(), String> {
    for (kind, points) in groups {
        let marker = Marker::of(kind);
        let label = Marker::label(kind);
        chart
            .draw_series(points.iter().map(|&p| marker.element(p)))
            .msg()?
            .label(label.as_str())
            .legend(move |p| marker.sample(p));
        labels.push(label);
    }
    Ok(())
}

/// Everything drawn, as polylines (single points for markers): for ranges and legend placement.
fn shapes<'s>(
    lines: impl Iterator<Item = &'s Vec<(f64, f64)>>,
    points: impl Iterator<Item = (f64, f64)>,
) -> Vec<Vec<(f64, f64)>> {
    lines.cloned().chain(points.map(|p| vec![p])).collect()
}

struct ResponseFigure<'c>(&'c ResponseCurve, Option<&'c Marks<'c>>);

impl Figure for ResponseFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let curve = self.0;
        let (runs, lone) = runs(curve);
        let events = events_by_kind(
            curve
                .events
                .iter()
                .map(|e| (e.kind.as_str(), e.parameter, e.amplitude)),
        );
        let marks: Vec<((f64, f64), bool)> = self
            .1
            .iter()
            .flat_map(|m| &m.points)
            .filter_map(|&(x, y, s)| Some((style::finite(x, y)?, s != Some(false))))
            .collect();
        let shapes = shapes(
            runs.iter().map(|r| &r.points),
            lone.iter()
                .chain(events.iter().flat_map(|g| &g.1))
                .copied()
                .chain(marks.iter().map(|m| m.0)),
        );
        let data: Vec<(f64, f64)> = shapes.iter().flatten().copied().collect();
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: match (curve.kind.as_str(), curve.parameter.as_str()) {
                ("frf", "speed") => "Synchronous response in speed (ω = Ω)".into(),
                ("frf", _) => "Frequency response".into(),
                _ => format!("Continuation in {}", curve.parameter),
            },
            x_desc: super::time::axis_name(&curve.parameter),
            y_desc: match &curve.response_label {
                Some(l) => format!("max |{l}| [m]"),
                None => format!("max |q{}| [m]", curve.response_dof),
            },
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no points");
        }
        let solid_label = if curve.points.iter().any(|p| p.stable.is_some()) {
            "stable"
        } else {
            "response"
        };
        let mut labels: Vec<String> = Vec::new();
        let (mut solid_labelled, mut dashed_labelled) = (false, false);
        for run in runs {
            if run.points.iter().all(|p| *p == run.points[0]) {
                // Zero length: a line would be invisible.
                let dot = Circle::new(run.points[0], 3, style::CURVE.filled());
                chart.draw_series(std::iter::once(dot)).msg()?;
            } else if run.dashed {
                let series = DashedLineSeries::new(
                    run.points,
                    style::DASH.0,
                    style::DASH.1,
                    style::line_style(),
                );
                let anno = chart.draw_series(series).msg()?;
                if !dashed_labelled {
                    anno.label("unstable").legend(style::dashed_sample);
                    labels.push("unstable".into());
                    dashed_labelled = true;
                }
            } else {
                let anno = chart
                    .draw_series(LineSeries::new(run.points, style::line_style()))
                    .msg()?;
                if !solid_labelled {
                    anno.label(solid_label).legend(style::solid_sample);
                    labels.push(solid_label.into());
                    solid_labelled = true;
                }
            }
        }
        chart
            .draw_series(
                lone.iter()
                    .map(|&p| Circle::new(p, 3, style::CURVE.filled())),
            )
            .msg()?;
        if let Some(m) = self.1 {
            for stable in [true, false] {
                let at: Vec<(f64, f64)> = marks
                    .iter()
                    .filter(|p| p.1 == stable)
                    .map(|p| p.0)
                    .collect();
                if at.is_empty() {
                    continue;
                }
                let style = MARKS.stroke_width(1);
                let anno = if stable {
                    chart
                        .draw_series(at.iter().map(|&p| Circle::new(p, 4, style)))
                        .msg()?
                } else {
                    chart
                        .draw_series(at.iter().map(|&p| Cross::new(p, 4, style)))
                        .msg()?
                };
                let label = if stable {
                    m.label.to_string()
                } else {
                    format!("{} (unstable)", m.label)
                };
                let anno = anno.label(label.as_str());
                if stable {
                    anno.legend(move |p| Circle::new(p, 4, style));
                } else {
                    anno.legend(move |p| Cross::new(p, 4, style));
                }
                labels.push(label);
            }
        }
        draw_events(&mut chart, &events, &mut labels)?;
        style::legend(&mut chart, &shapes, &labels)
    }
}

struct FoldFigure<'c>(&'c FoldCurve);

impl Figure for FoldFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let curve = self.0;
        let lines = style::polylines(
            curve
                .points
                .iter()
                .map(|p| style::finite(p.omega, p.parameter)),
        );
        let events = events_by_kind(
            curve
                .events
                .iter()
                .map(|e| (e.kind.as_str(), e.omega, e.parameter)),
        );
        let shapes = shapes(lines.iter(), events.iter().flat_map(|g| &g.1).copied());
        let data: Vec<(f64, f64)> = shapes.iter().flatten().copied().collect();
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: format!("Fold curve in (ω, {})", curve.parameter),
            x_desc: "ω [rad/s]".into(),
            y_desc: curve.parameter.clone(),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no points");
        }
        let mut labels: Vec<String> = Vec::new();
        for line in lines {
            let anno = if line.len() == 1 {
                chart
                    .draw_series(
                        line.into_iter()
                            .map(|p| Circle::new(p, 3, style::CURVE.filled())),
                    )
                    .msg()?
            } else {
                chart
                    .draw_series(LineSeries::new(line, style::line_style()))
                    .msg()?
            };
            if labels.is_empty() {
                anno.label("fold curve").legend(style::solid_sample);
                labels.push("fold curve".into());
            }
        }
        draw_events(&mut chart, &events, &mut labels)?;
        style::legend(&mut chart, &shapes, &labels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harmonic::fold_curve::{FoldEvent, FoldPoint};
    use crate::harmonic::response::{CurveEvent, CurvePoint, SCHEMA_VERSION};
    use crate::system::Status;
    use std::path::PathBuf;

    fn point(parameter: f64, amplitude: f64, stable: Option<bool>) -> CurvePoint {
        CurvePoint {
            parameter,
            amplitude,
            amplitudes: vec![amplitude],
            stable,
            multipliers: Vec::new(),
            event: None,
            coefficients: Vec::new(),
            frequency: None,
        }
    }

    fn event(kind: &str, point: usize, points: &[CurvePoint]) -> CurveEvent {
        CurveEvent {
            kind: kind.into(),
            parameter: points[point].parameter,
            amplitude: points[point].amplitude,
            point,
            located: true,
            multiplier: None,
        }
    }

    fn curve(
        kind: &str,
        parameter: &str,
        points: Vec<CurvePoint>,
        events: Vec<CurveEvent>,
    ) -> ResponseCurve {
        ResponseCurve {
            schema_version: SCHEMA_VERSION,
            kind: kind.into(),
            parameter: parameter.into(),
            omega: None,
            response_dof: 0,
            response_label: None,
            ndof: 1,
            dofs: None,
            harmonics: 3,
            subharmonic: 1,
            samples: 64,
            points,
            events,
            status: Status::Success,
            stats: Default::default(),
            stability_method: None,
            stability_order: None,
        }
    }

    /// An S-shaped FRF with two folds, its middle part unstable, one NaN point.
    fn s_curve() -> ResponseCurve {
        let n = 200;
        let mut points: Vec<CurvePoint> = (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                let x = 3.0 * t.powi(3) - 4.5 * t * t + 2.0 * t;
                let stable = !(n / 3 < i && i < 2 * n / 3);
                point(0.8 + 0.8 * x, 1e-3 * (0.1 + t * t), Some(stable))
            })
            .collect();
        points[30].amplitude = f64::NAN;
        let kinds = [
            ("fold", n / 3),
            ("fold", 2 * n / 3),
            ("branch_point", n / 2),
            ("period_doubling", 170),
            ("neimark_sacker", 185),
            ("hopf", 150),
        ];
        let events: Vec<CurveEvent> = kinds.iter().map(|&(k, i)| event(k, i, &points)).collect();
        for (e, ev) in events.iter().enumerate() {
            points[ev.point].event = Some(e);
        }
        curve("frf", "omega", points, events)
    }

    fn out(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("whirl_plot_test_{name}"))
    }

    fn assert_written(path: &Path) {
        let len = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} missing or empty", path.display());
    }

    #[test]
    fn plot_response_curve_svg_and_png() {
        let c = s_curve();
        for ext in ["svg", "png"] {
            let path = out(&format!("frf.{ext}"));
            let _ = std::fs::remove_file(&path);
            response_curve(&c, &path).unwrap();
            assert_written(&path);
        }
    }

    #[test]
    fn plot_degenerate_curves_do_not_panic() {
        let nan = f64::NAN;
        let cases = vec![
            ("empty", curve("frf", "omega", vec![], vec![])),
            (
                "single",
                curve(
                    "continuation",
                    "forcing.amplitude",
                    vec![point(1.0, 0.0, None)],
                    vec![],
                ),
            ),
            (
                "allnan",
                curve(
                    "frf",
                    "omega",
                    vec![point(nan, nan, None), point(1.0, nan, Some(true))],
                    vec![],
                ),
            ),
            (
                "constant",
                curve(
                    "continuation",
                    "k3",
                    vec![point(2.0, 1.0, None), point(2.0, 1.0, None)],
                    vec![],
                ),
            ),
            (
                "huge",
                curve(
                    "continuation",
                    "k3",
                    vec![
                        point(-1e299, 1e299, Some(false)),
                        point(1e299, f64::INFINITY, Some(true)),
                        point(0.0, 1e298, Some(true)),
                    ],
                    vec![],
                ),
            ),
            ("nostability", {
                let pts: Vec<CurvePoint> = (0..50)
                    .map(|i| point(i as f64 * 0.1, (i as f64 * 0.1).sin().abs() * 5e4, None))
                    .collect();
                let ev = vec![
                    event("weird_kind", 10, &pts),
                    CurveEvent {
                        amplitude: nan,
                        ..event("fold", 5, &pts)
                    },
                ];
                curve("continuation", "damping.c", pts, ev)
            }),
        ];
        for (name, c) in cases {
            for ext in ["svg", "png"] {
                let path = out(&format!("{name}.{ext}"));
                response_curve(&c, &path).unwrap();
                assert_written(&path);
            }
        }
    }

    #[test]
    fn plot_fold_curve_and_errors() {
        let points: Vec<FoldPoint> = (0..=100)
            .map(|i| {
                let s = i as f64 / 50.0 - 1.0;
                FoldPoint {
                    omega: 1.2 + 0.3 * s * s,
                    parameter: 0.5 + s.powi(3) * 0.1 + 0.2 * s,
                    amplitude: 0.01,
                    event: None,
                }
            })
            .collect();
        let c = FoldCurve {
            schema_version: SCHEMA_VERSION,
            kind: "fold_curve".into(),
            parameter: "forcing.amplitude".into(),
            response_dof: 0,
            events: vec![FoldEvent {
                kind: "cusp".into(),
                parameter: points[50].parameter,
                omega: points[50].omega,
                amplitude: 0.01,
                point: 50,
                located: true,
            }],
            points,
            status: Status::Success,
            stats: Default::default(),
        };
        for ext in ["svg", "png"] {
            let path = out(&format!("fold.{ext}"));
            fold_curve(&c, &path).unwrap();
            assert_written(&path);
        }
        let empty = FoldCurve {
            points: vec![],
            events: vec![],
            ..c.clone()
        };
        fold_curve(&empty, &out("fold_empty.png")).unwrap();
        assert!(
            matches!(fold_curve(&c, &out("fold.pdf")), Err(PlotError::Extension(e)) if e == "pdf")
        );
        assert!(matches!(
            fold_curve(&c, &out("fold")),
            Err(PlotError::Extension(_))
        ));
        let bad = std::env::temp_dir().join("whirl_no_such_dir/x/fold.png");
        assert!(matches!(fold_curve(&c, &bad), Err(PlotError::Draw { .. })));
        let bad = std::env::temp_dir().join("whirl_no_such_dir/x/fold.svg");
        assert!(matches!(fold_curve(&c, &bad), Err(PlotError::Draw { .. })));
    }
}
