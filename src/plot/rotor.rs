//! Plots of rotordynamic results: mode shapes (orbit size along the shaft; for axial and
//! torsional modes the axial displacement or the twist, signed), Campbell diagrams
//! (forward/backward coloured, n × Ω lines, critical speeds marked), log decrement over speed
//! with the threshold, and Bode plots of the unbalance response. Speeds are drawn in rev/min
//! and frequencies in Hz (the data stay in rad/s).

use super::style::{self, Figure, Frame, OrMessage};
use super::PlotError;
use crate::modal::{CampbellResult, ModalResult, StabilityMapResult, UnbalanceResult, Whirl};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

const RPM: f64 = 30.0 / std::f64::consts::PI;
const HZ: f64 = 1.0 / (2.0 * std::f64::consts::PI);
const FORWARD: RGBColor = RGBColor(31, 90, 180);
const BACKWARD: RGBColor = RGBColor(200, 50, 40);
const MIXED: RGBColor = RGBColor(120, 120, 120);
const AXIAL: RGBColor = RGBColor(40, 150, 60);
const TORSIONAL: RGBColor = RGBColor(140, 70, 170);
pub(super) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 90, 180),
    RGBColor(200, 50, 40),
    RGBColor(40, 150, 60),
    RGBColor(140, 70, 170),
    RGBColor(230, 130, 20),
    RGBColor(20, 160, 170),
    RGBColor(120, 80, 40),
    RGBColor(90, 90, 90),
];

fn whirl_colour(w: Whirl) -> RGBColor {
    match w {
        Whirl::Forward => FORWARD,
        Whirl::Backward => BACKWARD,
        Whirl::Mixed => MIXED,
        Whirl::Axial => AXIAL,
        Whirl::Torsional => TORSIONAL,
    }
}

pub(super) fn ranges(data: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    match style::bounds(data) {
        Some((x, y)) => (style::padded(x.0, x.1), style::padded(y.0, y.1)),
        None => ((0.0, 1.0), (0.0, 1.0)),
    }
}

pub(super) fn sample(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], c.stroke_width(style::LINE_WIDTH))
}

/// Draws a modal result: the major semi-axis of each mode's node orbits along the shaft.
pub fn modal(result: &ModalResult, path: &Path) -> Result<(), PlotError> {
    style::render(&ModalFigure(result), path)
}

/// Draws a Campbell diagram (also used for critical speeds).
pub fn campbell(result: &CampbellResult, path: &Path) -> Result<(), PlotError> {
    style::render(&CampbellFigure(result), path)
}

/// Draws log decrement against speed, with the threshold speed when there is one.
pub fn stability(result: &CampbellResult, path: &Path) -> Result<(), PlotError> {
    style::render(&StabilityFigure(result), path)
}

/// Draws a stability map: unstable grid points filled, stable ones open, in (speed, axial
/// force).
pub fn stability_map(result: &StabilityMapResult, path: &Path) -> Result<(), PlotError> {
    style::render(&MapFigure(result), path)
}

struct MapFigure<'a>(&'a StabilityMapResult);

impl Figure for MapFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        let pts: Vec<((f64, f64), bool)> = r
            .points
            .iter()
            .filter_map(|p| {
                style::finite(p.speed * RPM, p.axial_force / 1e3).map(|q| (q, p.stable))
            })
            .collect();
        let data: Vec<(f64, f64)> = pts.iter().map(|p| p.0).collect();
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: "Stability map of the asymmetric shaft".into(),
            x_desc: "rotor speed [rev/min]".into(),
            y_desc: "axial force [kN] (tension > 0)".into(),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no points");
        }
        let unstable: Vec<(f64, f64)> = pts.iter().filter(|p| !p.1).map(|p| p.0).collect();
        let stable: Vec<(f64, f64)> = pts.iter().filter(|p| p.1).map(|p| p.0).collect();
        let mut labels = Vec::new();
        chart
            .draw_series(
                stable
                    .iter()
                    .map(|&p| Circle::new(p, 3, MIXED.stroke_width(1))),
            )
            .msg()?
            .label("stable")
            .legend(|(x, y)| Circle::new((x + 15, y), 3, MIXED.stroke_width(1)));
        labels.push("stable".to_string());
        chart
            .draw_series(
                unstable
                    .iter()
                    .map(|&p| Circle::new(p, 5, BACKWARD.filled())),
            )
            .msg()?
            .label("unstable")
            .legend(|(x, y)| Circle::new((x + 15, y), 5, BACKWARD.filled()));
        labels.push("unstable".to_string());
        let shapes: Vec<Vec<(f64, f64)>> = data.iter().map(|&p| vec![p]).collect();
        style::legend(&mut chart, &shapes, &labels)
    }
}

/// Draws the Bode plot of an unbalance response: major semi-axis and phase of x per node.
pub fn unbalance(result: &UnbalanceResult, path: &Path) -> Result<(), PlotError> {
    style::render(&UnbalanceFigure(result), path)
}

struct ModalFigure<'a>(&'a ModalResult);

impl Figure for ModalFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        let lines: Vec<Vec<(f64, f64)>> = r
            .points
            .iter()
            .map(|m| {
                m.orbits
                    .iter()
                    .filter_map(|o| {
                        // Axial and torsional modes are normalised real at their largest
                        // amplitude: the real part shows the shape with its nodes.
                        let v = match m.whirl {
                            Whirl::Axial => o.z.map_or(0.0, |z| z[0]),
                            Whirl::Torsional => o.theta_z.map_or(0.0, |t| t[0]),
                            _ => o.major,
                        };
                        style::finite(o.position, v)
                    })
                    .collect()
            })
            .collect();
        let non_lateral = r.points.iter().any(|m| !m.whirl.is_lateral());
        let mut data: Vec<(f64, f64)> = lines.iter().flatten().copied().collect();
        data.push((data.first().map_or(0.0, |p| p.0), 0.0));
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: format!(
                "Mode shapes at {:.0} rev/min ({:.4} rad/s)",
                r.speed * RPM,
                r.speed
            ),
            x_desc: "axial position [m]".into(),
            y_desc: if non_lateral {
                "orbit major semi-axis; axial z, twist θz (dotted) [normalised]".into()
            } else {
                "orbit major semi-axis [normalised]".into()
            },
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if r.points.is_empty() {
            return style::centre_note(&mut chart, &frame, "no modes");
        }
        let mut labels = Vec::new();
        for (k, (m, line)) in r.points.iter().zip(&lines).enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            let label = format!(
                "mode {k}: {:.2} Hz, {}, δ = {:.3}",
                m.damped_frequency * HZ,
                m.whirl.label(),
                // No "-0.000" for an undamped mode's rounding.
                if m.log_dec.abs() < 5e-4 {
                    0.0
                } else {
                    m.log_dec
                }
            );
            let style = c.stroke_width(style::LINE_WIDTH);
            let anno = if m.whirl == Whirl::Backward {
                chart
                    .draw_series(DashedLineSeries::new(line.clone(), 9, 6, style))
                    .msg()?
            } else if !m.whirl.is_lateral() {
                chart
                    .draw_series(DashedLineSeries::new(line.clone(), 2, 4, style))
                    .msg()?
            } else {
                chart
                    .draw_series(LineSeries::new(line.clone(), style))
                    .msg()?
            };
            anno.label(label.as_str()).legend(sample(c));
            chart
                .draw_series(line.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .msg()?;
            labels.push(label);
        }
        style::legend(&mut chart, &lines, &labels)
    }
}

struct CampbellFigure<'a>(&'a CampbellResult);

impl Figure for CampbellFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        let nmodes = r.points.iter().map(|p| p.mode + 1).max().unwrap_or(0);
        let mut segments: Vec<(Whirl, Vec<(f64, f64)>)> = Vec::new();
        for m in 0..nmodes {
            let pts: Vec<_> = r.points.iter().filter(|p| p.mode == m).collect();
            for w in pts.windows(2) {
                let (a, b) = (w[0], w[1]);
                // A track that jumped to another mode is not a line.
                if b.continuity < 0.5 {
                    continue;
                }
                if let (Some(pa), Some(pb)) = (
                    style::finite(a.speed * RPM, a.damped_frequency * HZ),
                    style::finite(b.speed * RPM, b.damped_frequency * HZ),
                ) {
                    segments.push((a.whirl, vec![pa, pb]));
                }
            }
        }
        let data: Vec<(f64, f64)> = segments.iter().flat_map(|s| s.1.clone()).collect();
        let (x, mut y) = ranges(&data);
        y.0 = y.0.min(0.0);
        let x = (
            x.0.max(r.speeds.first().copied().unwrap_or(0.0) * RPM)
                .min(x.0),
            x.1,
        );
        let frame = Frame {
            title: "Campbell diagram".into(),
            x_desc: "rotor speed [rev/min]".into(),
            y_desc: "damped natural frequency [Hz]".into(),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no modes");
        }
        let mut labels = Vec::new();
        let mut shown = [false; 5];
        for (w, seg) in &segments {
            let c = whirl_colour(*w);
            let anno = chart
                .draw_series(LineSeries::new(
                    seg.clone(),
                    c.stroke_width(style::LINE_WIDTH),
                ))
                .msg()?;
            let k = *w as usize;
            if !shown[k] {
                shown[k] = true;
                anno.label(w.label()).legend(sample(c));
                labels.push(w.label().to_string());
            }
        }
        let mut lines: Vec<Vec<(f64, f64)>> = segments.iter().map(|s| s.1.clone()).collect();
        for &n in &r.orders {
            // n × Ω in Hz against rev/min: f = n · rpm / 60, clipped to the frame.
            let x_end = (frame.y.1 * 60.0 / n).min(frame.x.1);
            let line = vec![
                (frame.x.0.max(0.0), n * frame.x.0.max(0.0) / 60.0),
                (x_end, n * x_end / 60.0),
            ];
            let label = format!("{n}X");
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    line.clone(),
                    6,
                    4,
                    BLACK.stroke_width(1),
                )))
                .msg()?
                .label(label.as_str())
                .legend(style::dashed_sample);
            labels.push(label);
            lines.push(line);
        }
        let crit: Vec<(f64, f64)> = r
            .critical_speeds
            .iter()
            .filter_map(|c| style::finite(c.speed * RPM, c.frequency * HZ))
            .collect();
        if !crit.is_empty() {
            chart
                .draw_series(
                    crit.iter()
                        .map(|&p| Circle::new(p, 6, BLACK.stroke_width(2))),
                )
                .msg()?
                .label("critical speed")
                .legend(|(x, y)| Circle::new((x + 15, y), 6, BLACK.stroke_width(2)));
            labels.push("critical speed".into());
            lines.extend(crit.iter().map(|&p| vec![p]));
        }
        style::legend(&mut chart, &lines, &labels)
    }
}

struct StabilityFigure<'a>(&'a CampbellResult);

impl Figure for StabilityFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        let nmodes = r.points.iter().map(|p| p.mode + 1).max().unwrap_or(0);
        let lines: Vec<(Whirl, Vec<(f64, f64)>)> = (0..nmodes)
            .map(|m| {
                let pts: Vec<_> = r.points.iter().filter(|p| p.mode == m).collect();
                let w = pts.last().map_or(Whirl::Mixed, |p| p.whirl);
                (
                    w,
                    pts.iter()
                        .filter_map(|p| style::finite(p.speed * RPM, p.log_dec))
                        .collect(),
                )
            })
            .collect();
        let mut data: Vec<(f64, f64)> = lines.iter().flat_map(|l| l.1.clone()).collect();
        if let Some(&(x0, _)) = data.first() {
            data.push((x0, 0.0));
        }
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: match r.threshold_speed {
                Some(t) => format!(
                    "Stability: threshold {:.1} rev/min ({:.4} rad/s)",
                    t * RPM,
                    t
                ),
                None => "Stability: no instability in the range".into(),
            },
            x_desc: "rotor speed [rev/min]".into(),
            y_desc: "logarithmic decrement [–]".into(),
            x,
            y,
        };
        let mut chart = style::chart(root, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no modes");
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(frame.x.0, 0.0), (frame.x.1, 0.0)],
                BLACK.stroke_width(1),
            )))
            .msg()?;
        let mut labels = Vec::new();
        for (k, (w, line)) in lines.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            let label = format!("mode {k} ({})", w.label());
            chart
                .draw_series(LineSeries::new(
                    line.clone(),
                    c.stroke_width(style::LINE_WIDTH),
                ))
                .msg()?
                .label(label.as_str())
                .legend(sample(c));
            labels.push(label);
        }
        let mut shapes: Vec<Vec<(f64, f64)>> = lines.iter().map(|l| l.1.clone()).collect();
        if let Some(t) = r.threshold_speed {
            let line = vec![(t * RPM, frame.y.0), (t * RPM, frame.y.1)];
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    line.clone(),
                    6,
                    4,
                    BLACK.stroke_width(2),
                )))
                .msg()?
                .label("threshold speed")
                .legend(style::dashed_sample);
            labels.push("threshold speed".into());
            shapes.push(line);
        }
        style::legend(&mut chart, &shapes, &labels)
    }
}

struct UnbalanceFigure<'a>(&'a UnbalanceResult);

impl Figure for UnbalanceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let r = self.0;
        root.fill(&WHITE).msg()?;
        let (top, bottom) = root.split_vertically(style::SIZE.1 * 3 / 5);
        let amp: Vec<Vec<(f64, f64)>> = (0..r.nodes.len())
            .map(|k| {
                r.points
                    .iter()
                    .filter_map(|p| style::finite(p.speed * RPM, p.responses[k].major * 1e6))
                    .collect()
            })
            .collect();
        let phase: Vec<Vec<(f64, f64)>> = (0..r.nodes.len())
            .map(|k| {
                r.points
                    .iter()
                    .filter_map(|p| {
                        style::finite(p.speed * RPM, p.responses[k].x_phase.to_degrees())
                    })
                    .collect()
            })
            .collect();
        let mut data: Vec<(f64, f64)> = amp.iter().flatten().copied().collect();
        if let Some(&(x0, _)) = data.first() {
            data.push((x0, 0.0));
        }
        let (x, y) = ranges(&data);
        let frame = Frame {
            title: "Unbalance response".into(),
            x_desc: "rotor speed [rev/min]".into(),
            y_desc: "orbit major semi-axis [µm]".into(),
            x,
            y,
        };
        let mut chart = style::chart(&top, &frame)?;
        if data.is_empty() {
            return style::centre_note(&mut chart, &frame, "no points");
        }
        let mut labels = Vec::new();
        for (k, line) in amp.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            let label = format!("node {}", r.nodes[k]);
            chart
                .draw_series(LineSeries::new(
                    line.clone(),
                    c.stroke_width(style::LINE_WIDTH),
                ))
                .msg()?
                .label(label.as_str())
                .legend(sample(c));
            labels.push(label);
        }
        style::legend(&mut chart, &amp, &labels)?;
        let pframe = Frame {
            title: String::new(),
            x_desc: "rotor speed [rev/min]".into(),
            y_desc: "phase of x [deg]".into(),
            x: frame.x,
            y: (-190.0, 190.0),
        };
        let mut pchart = style::chart(&bottom, &pframe)?;
        for (k, line) in phase.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            pchart
                .draw_series(line.iter().map(|&p| Circle::new(p, 2, c.filled())))
                .msg()?;
        }
        Ok(())
    }
}
