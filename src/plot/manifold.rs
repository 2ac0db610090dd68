//! The reduced-order model of an invariant manifold: its backbone (amplitude over ω), its
//! forced response (stable solid, unstable dashed) and, when given, the full model's HB
//! frequency response as dots underneath.

use super::style::{self, Figure, Frame, OrMessage};
use super::PlotError;
use crate::nnm::reduced_model::InvariantManifold;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// Draws `rom` to `path` (`.svg` or `.png`).
pub fn invariant_manifold(rom: &InvariantManifold, path: &Path) -> Result<(), PlotError> {
    style::render(&ManifoldFigure(rom), path)
}

struct ManifoldFigure<'r>(&'r InvariantManifold);

/// Forced-response colour (the backbone is the dark curve colour).
const FORCED: RGBColor = style::PALETTE_ORDERS[0];
/// Colour of the full model's HB dots.
const FULL: RGBColor = RGBColor(150, 150, 150);

impl Figure for ManifoldFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        let backbone: Vec<(f64, f64)> = r
            .points
            .iter()
            .filter_map(|p| style::finite(p.frequency, p.amplitude))
            .collect();
        // Runs of one stability along each forced branch (a segment is dashed when either
        // end is unstable).
        let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
        for branch in &r.forced {
            let mut prev: Option<(bool, (f64, f64))> = None;
            for p in branch {
                let Some(pt) = style::finite(p.omega, p.amplitude) else {
                    prev = None;
                    continue;
                };
                if let Some((ps, pp)) = prev {
                    let dashed = !ps || !p.stable;
                    match runs.last_mut() {
                        Some((d, line)) if *d == dashed && line.last() == Some(&pp) => {
                            line.push(pt)
                        }
                        _ => runs.push((dashed, vec![pp, pt])),
                    }
                }
                prev = Some((p.stable, pt));
            }
        }
        let full: Vec<(f64, f64)> = r
            .overlay
            .iter()
            .flat_map(|o| &o.points)
            .filter_map(|p| style::finite(p.omega, p.amplitude))
            .collect();
        // The frame: the backbone and the forced response above a tenth of its peak (its tails
        // reach ω₀/2 and 2ω₀ and would flatten the resonance); the overlay only inside it.
        let peak = runs
            .iter()
            .flat_map(|r| r.1.iter().map(|p| p.1))
            .fold(0.0f64, f64::max);
        let mut data = backbone.clone();
        data.extend(
            runs.iter()
                .flat_map(|r| r.1.iter().copied())
                .filter(|p| p.1 >= 0.1 * peak),
        );
        let ((x0, x1), (_, y1)) = style::bounds(&data).unwrap_or(((0.0, 1.0), (0.0, 1.0)));
        let x = style::padded(x0, x1);
        let inside = |p: &(f64, f64)| (x.0..=x.1).contains(&p.0);
        for run in &mut runs {
            run.1.retain(inside);
        }
        runs.retain(|r| r.1.len() > 1);
        let frame = Frame {
            title: format!(
                "Invariant manifold of mode {}, {}",
                r.mode,
                if r.method == "galerkin" {
                    format!("Galerkin H = {}", r.order)
                } else {
                    format!("order {}", r.order)
                }
            ),
            x_desc: "ω [rad/s]".into(),
            y_desc: amplitude_label(r),
            x,
            y: (0.0, style::padded(0.0, y1).1),
        };
        // With damping, a side panel of the damping ratio over the same amplitude axis.
        let damped = r
            .points
            .iter()
            .any(|p| p.decay_rate != 0.0 && p.decay_rate.is_finite());
        let (main, side) = if damped {
            let (left, right) = root.split_horizontally(style::SIZE.0 * 5 / 8);
            (left, Some(right))
        } else {
            (root.clone(), None)
        };
        if let Some(side) = &side {
            damping_panel(r, side, frame.y)?;
        }
        let mut chart = style::chart(&main, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no points");
        }
        let mut labels: Vec<String> = Vec::new();
        let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
        if let Some(o) = &r.overlay {
            let shown: Vec<(f64, f64)> = full.iter().copied().filter(inside).collect();
            let label = format!("full model, HB ({})", o.analysis);
            chart
                .draw_series(shown.iter().map(|&p| Circle::new(p, 2, FULL.filled())))
                .msg()?
                .label(label.clone())
                .legend(|(px, py)| Circle::new((px + 20, py), 3, FULL.filled()));
            labels.push(label);
            lines.extend(shown.iter().step_by(5).map(|&p| vec![p]));
        }
        chart
            .draw_series(LineSeries::new(
                backbone.iter().copied(),
                style::line_style(),
            ))
            .msg()?
            .label("backbone (reduced model)")
            .legend(style::solid_sample);
        labels.push("backbone (reduced model)".into());
        lines.push(backbone);
        let (mut solid, mut dashed) = (false, false);
        let stroke = FORCED.stroke_width(style::LINE_WIDTH);
        for (is_dashed, line) in runs {
            let label = if is_dashed {
                "forced, unstable"
            } else {
                "forced, stable"
            };
            let anno = if is_dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        line.iter().copied(),
                        style::DASH.0,
                        style::DASH.1,
                        stroke,
                    ))
                    .msg()?
            } else {
                chart
                    .draw_series(LineSeries::new(line.iter().copied(), stroke))
                    .msg()?
            };
            let first = if is_dashed { &mut dashed } else { &mut solid };
            if !*first {
                *first = true;
                let anno = anno.label(label);
                if is_dashed {
                    anno.legend(move |(px, py): (i32, i32)| {
                        let pts = vec![(px, py), (px + style::LEGEND_SAMPLE, py)];
                        DashedPathElement::new(pts, style::DASH.0, style::DASH.1, stroke)
                    });
                } else {
                    anno.legend(move |(px, py): (i32, i32)| {
                        PathElement::new(vec![(px, py), (px + style::LEGEND_SAMPLE, py)], stroke)
                    });
                }
                labels.push(label.into());
            }
            lines.push(line);
        }
        style::legend(&mut chart, &lines, &labels)
    }
}

/// The amplitude axis's name.
fn amplitude_label(r: &InvariantManifold) -> String {
    if r.response_label.parse::<usize>().is_ok() {
        format!("max |q{}| [m]", r.response_label)
    } else {
        format!("max |{}| [m]", r.response_label)
    }
}

/// The reduced model's damping ratio over the amplitude (the main panel's y axis).
fn damping_panel<DB: DrawingBackend>(
    r: &InvariantManifold,
    area: &DrawingArea<DB, Shift>,
    y: (f64, f64),
) -> Result<(), String> {
    // ζ in per cent.
    let line: Vec<(f64, f64)> = r
        .points
        .iter()
        .filter_map(|p| style::finite(100.0 * p.damping_ratio, p.amplitude))
        .collect();
    let (lo, hi) = line
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let x = if lo.is_finite() {
        style::padded(lo, hi)
    } else {
        (0.0, 1.0)
    };
    let frame = Frame {
        title: "Damping ratio".into(),
        x_desc: "ζ [%]".into(),
        y_desc: amplitude_label(r),
        x,
        y,
    };
    let mut chart = style::chart_with_x_labels(area, &frame, 4)?;
    chart
        .draw_series(LineSeries::new(line, style::line_style()))
        .msg()?;
    Ok(())
}
