//! The waterfall (cascade) plot of a run-up: each slice's amplitude spectrum drawn as a trace
//! lifted to its mean speed, the n × Ω order lines over them.

use super::style::{self, Figure, Frame, OrMessage};
use super::PlotError;
use crate::explore::waterfall::Waterfall;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Draws a waterfall to `path` (`.svg` or `.png`).
pub fn waterfall(w: &Waterfall, path: &Path) -> Result<(), PlotError> {
    style::render(&WaterfallFigure(w), path)
}

struct WaterfallFigure<'w>(&'w Waterfall);

impl Figure for WaterfallFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let w = self.0;
        let fmax = w
            .frequency
            .iter()
            .copied()
            .filter(|f| f.is_finite())
            .fold(0.0, f64::max);
        // Show up to 1.5 × the highest tracked order (at least 1X) of the highest speed, or
        // the Nyquist limit if lower: 3 × for the default orders 0.5, 1, 2.
        let top_order = w
            .orders
            .iter()
            .copied()
            .filter(|n| n.is_finite())
            .fold(1.0, f64::max);
        let top_speed = w
            .speed
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let xmax = if top_speed > 0.0 {
            (1.5 * top_order * top_speed).min(fmax)
        } else {
            fmax
        }
        .max(1e-12);
        let (smin, smax) = w
            .speed
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (smin, smax) = if smin.is_finite() {
            (smin, smax)
        } else {
            (0.0, 1.0)
        };
        let step = if w.speed.len() > 1 {
            (smax - smin) / (w.speed.len() - 1) as f64
        } else {
            1.0
        }
        .max(1e-12);
        let peak = w
            .amplitude
            .iter()
            .flatten()
            .copied()
            .filter(|a| a.is_finite())
            .fold(0.0, f64::max);
        // The tallest trace rises three slice spacings.
        let lift = if peak > 0.0 { 3.0 * step / peak } else { 0.0 };
        let frame = Frame {
            title: format!("Waterfall of {}", w.component),
            x_desc: "frequency [rad/s]".into(),
            y_desc: format!(
                "Ω [rad/s] (+ amplitude of {}, peak {peak:.3e})",
                w.component
            ),
            x: (0.0, xmax),
            y: (smin - step, smax + 4.0 * step),
        };
        let mut chart = style::chart(root, &frame)?;
        let grey = BLACK.mix(0.35);
        for (k, &n) in w.orders.iter().enumerate() {
            let colour = style::PALETTE_ORDERS[k % style::PALETTE_ORDERS.len()];
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(n * frame.y.0, frame.y.0), (n * frame.y.1, frame.y.1)],
                    colour.mix(0.6).stroke_width(2),
                )))
                .msg()?
                .label(format!("{n}X"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 30, y)], colour.stroke_width(2))
                });
        }
        for (s, a) in w.speed.iter().zip(&w.amplitude) {
            let pts: Vec<(f64, f64)> = w
                .frequency
                .iter()
                .zip(a)
                .filter(|(f, _)| **f <= xmax)
                .filter_map(|(&f, &v)| style::finite(f, s + lift * v))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(pts, grey.stroke_width(1))))
                .msg()?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .label_font((style::FONT, 18))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .msg()?;
        Ok(())
    }
}
