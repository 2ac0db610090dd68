//! Plots of fluid-film bearing equilibria: the journal-centre locus of each film in its
//! clearance circle (x/c, y/c, the speed range noted; hollow marks where the equilibrium is
//! unstable, the first Hopf point in the legend), and the first film's dimensionless
//! stiffness k c/W and damping d Ω c/W (clearance c, load W) against the Sommerfeld number (the
//! classical bearing-design chart, Someya's and Raimondi–Boyd's form).

use super::rotor::{ranges, sample, PALETTE};
use super::style::{self, Figure, Frame, OrMessage};
use super::PlotError;
use crate::modal::EquilibriumResult;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const NAMES: [&str; 8] = ["kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"];
const RPM: f64 = 30.0 / std::f64::consts::PI;

/// Draws a bearing-equilibrium sweep: loci left, coefficients over Sommerfeld number right.
pub fn bearing_equilibrium(result: &EquilibriumResult, path: &Path) -> Result<(), PlotError> {
    style::render(&EquilibriumFigure(result), path)
}

struct EquilibriumFigure<'a>(&'a EquilibriumResult);

impl Figure for EquilibriumFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        root.fill(&WHITE).msg()?;
        let (left, right) = root.split_horizontally(style::SIZE.0 * 11 / 20);
        let films = r.points.first().map_or(0, |p| p.films.len());
        // Loci in the clearance circle, drawn round: the longer axis of the plotting area
        // (the panel less its caption, label areas and margins) gets the wider range.
        let (w, h) = left.dim_in_pixel();
        let aspect = (h as f64 - 160.0).max(1.0) / (w as f64 - 170.0).max(1.0);
        let speeds = match (r.points.first(), r.points.last()) {
            (Some(a), Some(b)) => format!(", {:.0}–{:.0} rev/min", a.speed * RPM, b.speed * RPM),
            _ => String::new(),
        };
        let frame = Frame {
            title: format!("Journal centre locus{speeds}"),
            x_desc: "x / c".into(),
            y_desc: "y / c".into(),
            x: (-1.1 / aspect.min(1.0), 1.1 / aspect.min(1.0)),
            y: (-1.1 * aspect.max(1.0), 1.1 * aspect.max(1.0)),
        };
        let mut chart = style::chart(&left, &frame)?;
        let circle: Vec<(f64, f64)> = (0..=200)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 200.0;
                (a.cos(), a.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(circle, BLACK.stroke_width(1)))
            .msg()?;
        if r.points.is_empty() {
            return style::centre_note(&mut chart, &frame, "no equilibrium");
        }
        let mut loci = Vec::new();
        let mut labels = Vec::new();
        for k in 0..films {
            let c = PALETTE[k % PALETTE.len()];
            let line: Vec<(f64, f64)> = r
                .points
                .iter()
                .filter_map(|p| style::finite(p.films[k].journal[0], p.films[k].journal[1]))
                .collect();
            let label = format!("element {}", r.points[0].films[k].element);
            let label = match (k, r.hopf.first()) {
                (0, Some(h)) => format!(
                    "{label}; Hopf {:.0} rev/min, ν/Ω = {:.3}",
                    h.speed * RPM,
                    h.whirl_ratio
                ),
                _ => label,
            };
            chart
                .draw_series(LineSeries::new(
                    line.clone(),
                    c.stroke_width(style::LINE_WIDTH),
                ))
                .msg()?
                .label(label.as_str())
                .legend(sample(c));
            // Filled: a stable equilibrium; hollow: unstable (oil whirl grows).
            let marks = r.points.iter().filter_map(|p| {
                let at = style::finite(p.films[k].journal[0], p.films[k].journal[1])?;
                let style = match p.growth {
                    Some(g) if g > 0.0 => c.stroke_width(1),
                    _ => c.filled(),
                };
                Some(Circle::new(at, 3, style))
            });
            chart.draw_series(marks).msg()?;
            loci.push(line);
            labels.push(label);
        }
        style::legend(&mut chart, &loci, &labels)?;
        // Dimensionless coefficients of the first loaded journal bearing over log₁₀ S.
        let series: Vec<Vec<(f64, f64)>> = (0..8)
            .map(|i| {
                r.points
                    .iter()
                    .filter_map(|p| {
                        let f = p.films.first()?;
                        let s = f.sommerfeld?;
                        let scale = f.clearance / f.load[0].hypot(f.load[1]);
                        let value = if i < 4 {
                            f.stiffness[i] * scale
                        } else {
                            f.damping[i - 4] * p.speed * scale
                        };
                        style::finite(s.log10(), value)
                    })
                    .collect()
            })
            .collect();
        let data: Vec<(f64, f64)> = series.iter().flatten().copied().collect();
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: "Film coefficients (element 0)".into(),
            x_desc: "log₁₀ Sommerfeld number S".into(),
            y_desc: "k c/W, d Ω c/W (dashed) [-]".into(),
            x,
            y,
        };
        let mut chart = style::chart(&right, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no loaded journal bearing");
        }
        let names: Vec<String> = NAMES.iter().map(|s| s.to_string()).collect();
        for (i, line) in series.iter().enumerate() {
            let c = PALETTE[i % 4];
            let style = c.stroke_width(style::LINE_WIDTH);
            if i < 4 {
                chart
                    .draw_series(LineSeries::new(line.clone(), style))
                    .msg()?
                    .label(names[i].as_str())
                    .legend(sample(c));
            } else {
                chart
                    .draw_series(DashedLineSeries::new(line.clone(), 9, 6, style))
                    .msg()?
                    .label(names[i].as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + 12, y)],
                            c.stroke_width(style::LINE_WIDTH),
                        )
                    });
            }
        }
        style::legend(&mut chart, &series, &names)
    }
}

/// Draws the oil-whirl limit cycles: the branch's amplitude over speed as a response curve
/// (stable solid, unstable dashed, events marked), or a note when no Hopf point was found.
pub fn limit_cycles(
    result: &crate::harmonic::autonomous::LimitCycleResult,
    path: &Path,
) -> Result<(), PlotError> {
    match (&result.curve, &result.shooting) {
        (Some(c), Some(s)) => {
            let marks = super::Marks {
                label: "shooting",
                points: s
                    .points
                    .iter()
                    .map(|p| (p.parameter, p.amplitude, p.stable))
                    .collect(),
            };
            super::response_curve_marked(c, &marks, path)
        }
        (Some(c), None) => super::response_curve(c, path),
        (None, _) => style::render(&NoCycles, path),
    }
}

struct NoCycles;

impl Figure for NoCycles {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let frame = Frame {
            title: "Oil-whirl limit cycles".into(),
            x_desc: "Ω [rad/s]".into(),
            y_desc: "amplitude [m]".into(),
            x: (0.0, 1.0),
            y: (0.0, 1.0),
        };
        let mut chart = style::chart(root, &frame)?;
        style::centre_note(&mut chart, &frame, "no Hopf point in the speed range")
    }
}
