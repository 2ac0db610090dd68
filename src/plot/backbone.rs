//! The frequency–energy plot of an NNM backbone (Kerschen et al. 2009): ω against log₁₀ E,
//! stable orbits solid, unstable ones dashed, the family's folds and branch points marked.

use super::style::{self, Figure, Frame, OrMessage};
use super::PlotError;
use crate::nnm::Backbone;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Draws `backbone`'s frequency–energy plot to `path` (`.svg` or `.png`).
pub fn backbone(backbone: &Backbone, path: &Path) -> Result<(), PlotError> {
    style::render(&BackboneFigure(backbone), path)
}

struct BackboneFigure<'b>(&'b Backbone);

impl Figure for BackboneFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let b = self.0;
        let xy = |p: &crate::nnm::BackbonePoint| {
            (p.energy > 0.0)
                .then(|| style::finite(p.energy.log10(), p.frequency))
                .flatten()
        };
        // Runs of consecutive points of one stability (a segment is dashed when either end
        // is unstable).
        let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
        let mut prev: Option<(bool, (f64, f64))> = None;
        for p in &b.points {
            let Some(pt) = xy(p) else {
                prev = None;
                continue;
            };
            let unstable = p.stable == Some(false);
            if let Some((pu, pp)) = prev {
                let dashed = pu || unstable;
                match runs.last_mut() {
                    Some((d, line)) if *d == dashed && line.last() == Some(&pp) => line.push(pt),
                    _ => runs.push((dashed, vec![pp, pt])),
                }
            } else if b.points.len() == 1 {
                runs.push((unstable, vec![pt]));
            }
            prev = Some((unstable, pt));
        }
        let data: Vec<(f64, f64)> = runs.iter().flat_map(|r| r.1.iter().copied()).collect();
        let ((x0, x1), (y0, y1)) = match style::bounds(&data) {
            Some((x, y)) => (style::padded(x.0, x.1), style::padded(y.0, y.1)),
            None => ((0.0, 1.0), (0.0, 1.0)),
        };
        let frame = Frame {
            title: match b.from_branch_point {
                Some(k) => format!("Family from branch point {k} of mode {}", b.mode),
                None => format!(
                    "Backbone of mode {} (ω₀ = {:.4} rad/s)",
                    b.mode, b.linear_frequency
                ),
            },
            x_desc: "log₁₀ energy [J]".into(),
            y_desc: "ω [rad/s]".into(),
            x: (x0, x1),
            y: (y0, y1),
        };
        let mut chart = style::chart(root, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no points");
        }
        let mut labels: Vec<String> = Vec::new();
        for (dashed, line) in &runs {
            let label = if *dashed { "unstable" } else { "stable" };
            let anno = if *dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        line.iter().copied(),
                        6,
                        4,
                        style::line_style(),
                    ))
                    .msg()?
            } else if line.len() == 1 {
                chart
                    .draw_series(
                        line.iter()
                            .map(|&p| Circle::new(p, 3, style::CURVE.filled())),
                    )
                    .msg()?
            } else {
                chart
                    .draw_series(LineSeries::new(line.iter().copied(), style::line_style()))
                    .msg()?
            };
            if !labels.iter().any(|l| l == label) {
                if *dashed {
                    anno.label(label).legend(style::dashed_sample);
                } else {
                    anno.label(label).legend(style::solid_sample);
                }
                labels.push(label.into());
            }
        }
        let groups = super::response::events_by_kind(
            b.events
                .iter()
                .filter(|e| e.energy > 0.0)
                .map(|e| (e.kind.as_str(), e.energy.log10(), e.frequency)),
        );
        super::response::draw_events(&mut chart, &groups, &mut labels)?;
        let mut lines: Vec<Vec<(f64, f64)>> = runs.into_iter().map(|r| r.1).collect();
        lines.extend(groups.iter().flat_map(|g| g.1.iter().map(|&p| vec![p])));
        style::legend(&mut chart, &lines, &labels)
    }
}
