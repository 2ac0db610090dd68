//! Shared plot machinery: embedded font, backend choice by file extension, padded axis
//! ranges, tick labels, chart frame, legend placement and the event markers.

use super::PlotError;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{ComposedElement, DashedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::fmt::Display;
use std::path::Path;
use std::sync::Once;

/// Image size in pixels (PNG) or user units (SVG).
pub(crate) const SIZE: (u32, u32) = (1000, 700);
/// The one registered font family.
pub(crate) const FONT: &str = "sans-serif";

/// Colours of the n × Ω order lines (Tableau: red, blue, green, purple, orange).
pub(crate) const PALETTE_ORDERS: [RGBColor; 5] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];
/// Line width of curves [px].
pub(crate) const LINE_WIDTH: u32 = 2;
/// Dash length and gap of unstable branches [px].
pub(crate) const DASH: (u32, u32) = (9, 6);
/// Colour of response and fold curves.
pub(crate) const CURVE: RGBColor = RGBColor(20, 20, 20);

const TITLE_SIZE: u32 = 24;
const DESC_SIZE: u32 = 20;
const TICK_SIZE: u32 = 18;
const LEGEND_SIZE: u32 = 18;
/// Width of the sample column of the legend [px].
pub(crate) const LEGEND_SAMPLE: i32 = 40;
/// Values beyond this magnitude are treated as non-finite (keeps the axis arithmetic finite).
const HUGE: f64 = 1e300;

/// Backend (pixel) coordinates, as `plotters_backend::BackendCoord`.
pub(crate) type Px = (i32, i32);

static FONTS: Once = Once::new();

/// Registers the embedded DejaVu Sans as `sans-serif` (once; later calls do nothing).
pub(crate) fn init_fonts() {
    FONTS.call_once(|| {
        // The font is compiled in and known to parse; a failure would only lose the text.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// Converts any displayable drawing error into the message carried by [`PlotError`].
pub(crate) trait OrMessage<T> {
    fn msg(self) -> Result<T, String>;
}

impl<T, E: Display> OrMessage<T> for Result<T, E> {
    fn msg(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// A figure that can be drawn on any backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Draws `figure` into `path`, choosing SVG or PNG by the extension. The study layer hands it
/// a fresh temporary and renames it into place (`study::output`), so a failed draw leaves no
/// half-written plot.
pub(crate) fn render(figure: &impl Figure, path: &Path) -> Result<(), PlotError> {
    draw_file(figure, path, path)
}

/// Draws `figure` into `target` with the backend that `path`'s extension names.
fn draw_file(figure: &impl Figure, path: &Path, target: &Path) -> Result<(), PlotError> {
    init_fonts();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let fail = |message: String| PlotError::Draw {
        path: path.display().to_string(),
        message,
    };
    match ext.as_str() {
        "svg" => {
            let root = SVGBackend::new(target, SIZE).into_drawing_area();
            figure.draw(&root).map_err(fail)?;
            root.present().msg().map_err(fail)
        }
        "png" => {
            let root = BitMapBackend::new(target, SIZE).into_drawing_area();
            figure.draw(&root).map_err(fail)?;
            root.present().msg().map_err(fail)
        }
        _ => Err(PlotError::Extension(if ext.is_empty() {
            format!("(none) in {}", path.display())
        } else {
            ext
        })),
    }
}

/// The point when both coordinates are usable.
pub(crate) fn finite(x: f64, y: f64) -> Option<(f64, f64)> {
    let ok = |v: f64| v.is_finite() && v.abs() < HUGE;
    (ok(x) && ok(y)).then_some((x, y))
}

/// Splits a sequence of optional points into polylines broken at missing points; a lone
/// point becomes a one-point polyline.
pub(crate) fn polylines(points: impl Iterator<Item = Option<(f64, f64)>>) -> Vec<Vec<(f64, f64)>> {
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for p in points {
        match (p, lines.last_mut()) {
            (Some(p), Some(line)) if open => line.push(p),
            (Some(p), _) => lines.push(vec![p]),
            (None, _) => {}
        }
        open = p.is_some();
    }
    lines
}

/// Data bounds of `points`, or `None` when there are none.
pub(crate) fn bounds<'p>(
    points: impl IntoIterator<Item = &'p (f64, f64)>,
) -> Option<((f64, f64), (f64, f64))> {
    points.into_iter().fold(None, |acc, &(x, y)| {
        Some(match acc {
            None => ((x, x), (y, y)),
            Some(((x0, x1), (y0, y1))) => ((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y))),
        })
    })
}

/// `[lo, hi]` widened by 5 % on each side; a zero-width range is opened around its value.
pub(crate) fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    // Below a millionth of the magnitude the tick labels could not tell the values apart.
    if span > 1e-6 * mag && span > 1e-200 {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let half = if mag > 1e-200 { 0.05 * mag } else { 1.0 };
        (lo - half, hi + half)
    }
}

/// Tick-label formatter for an axis over `[lo, hi]`: fixed point with as many decimals as
/// the tick spacing needs, scientific for very small or very large magnitudes.
pub(crate) fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let step = ((hi - lo).abs() / 10.0).max(f64::MIN_POSITIVE);
    let mag = lo.abs().max(hi.abs());
    let scientific = !(1e-3..1e5).contains(&mag);
    move |v: &f64| {
        let v = *v;
        if !v.is_finite() {
            return String::new();
        }
        if v.abs() <= step * 1e-6 {
            return "0".into();
        }
        if scientific {
            let digits = (v.abs().log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
            let s = format!("{v:.digits$e}");
            match s.split_once('e') {
                Some((m, e)) => format!("{}e{e}", trim_zeros(m)),
                None => s,
            }
        } else {
            let decimals = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
            trim_zeros(&format!("{v:.decimals$}")).to_string()
        }
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// Title, axis descriptions and (padded) ranges of a chart.
pub(crate) struct Frame {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub x: (f64, f64),
    pub y: (f64, f64),
}

pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// White background, title, axes, mesh and tick labels.
pub(crate) fn chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    frame: &Frame,
) -> Result<Chart<'a, DB>, String> {
    chart_with_x_labels(root, frame, 10)
}

/// [`chart`] with at most `x_labels` tick labels on x (narrow panels).
pub(crate) fn chart_with_x_labels<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    frame: &Frame,
    x_labels: usize,
) -> Result<Chart<'a, DB>, String> {
    root.fill(&WHITE).msg()?;
    let mut chart = ChartBuilder::on(root)
        .caption(&frame.title, (FONT, TITLE_SIZE))
        .margin(20)
        .margin_right(40)
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(frame.x.0..frame.x.1, frame.y.0..frame.y.1)
        .msg()?;
    let fx = tick_formatter(frame.x.0, frame.x.1);
    let fy = tick_formatter(frame.y.0, frame.y.1);
    chart
        .configure_mesh()
        .x_desc(frame.x_desc.as_str())
        .y_desc(frame.y_desc.as_str())
        .axis_desc_style((FONT, DESC_SIZE))
        .label_style((FONT, TICK_SIZE))
        .x_labels(x_labels)
        .y_labels(10)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.05))
        .max_light_lines(4)
        .axis_style(BLACK.stroke_width(1))
        .draw()
        .msg()?;
    Ok(chart)
}

/// Writes `text` in the middle of the plotting area.
pub(crate) fn centre_note<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    frame: &Frame,
    text: &str,
) -> Result<(), String> {
    let at = (0.5 * (frame.x.0 + frame.x.1), 0.5 * (frame.y.0 + frame.y.1));
    let grey = BLACK.mix(0.6);
    let style = TextStyle::from((FONT, DESC_SIZE).into_font())
        .color(&grey)
        .pos(Pos::new(HPos::Center, VPos::Center));
    chart
        .draw_series(std::iter::once(Text::new(text.to_string(), at, style)))
        .msg()?;
    Ok(())
}

/// Draws the legend (entries `labels`) in the corner of the plot that the drawn `lines`
/// (markers as one-point lines) cross least, preferring upper right, then upper left.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    lines: &[Vec<(f64, f64)>],
    labels: &[String],
) -> Result<(), String> {
    const MARGIN: i32 = 12;
    if labels.is_empty() {
        return Ok(());
    }
    let font = TextStyle::from((FONT, LEGEND_SIZE).into_font());
    let area = chart.plotting_area();
    let text_w = labels
        .iter()
        .map(|l| match area.estimate_text_size(l, &font) {
            Ok((w, _)) => w as i32,
            Err(_) => 10 * l.chars().count() as i32,
        })
        .max()
        .unwrap_or(0);
    let w = text_w + LEGEND_SAMPLE + 8 + 2 * MARGIN;
    let h = labels.len() as i32 * (LEGEND_SIZE as i32 * 13 / 10) + 2 * MARGIN;
    let (xr, yr) = area.get_pixel_range();
    // Legend boxes (x0, y0, x1, y1) in backend pixels, widened by a clearance.
    let clear = 8;
    let left = (xr.start + 5 - clear, xr.start + 5 + w + clear);
    let right = (xr.end - 5 - w - clear, xr.end - 5 + clear);
    let top = (yr.start + 5 - clear, yr.start + 5 + h + clear);
    let bottom = (yr.end - 5 - h - clear, yr.end - 5 + clear);
    let mut candidates = [
        (SeriesLabelPosition::UpperRight, right, top, 0usize),
        (SeriesLabelPosition::UpperLeft, left, top, 0),
        (SeriesLabelPosition::LowerRight, right, bottom, 0),
        (SeriesLabelPosition::LowerLeft, left, bottom, 0),
    ];
    let mut visit = |(x, y): (f64, f64)| {
        for c in candidates.iter_mut() {
            if c.1 .0 as f64 <= x && x <= c.1 .1 as f64 && c.2 .0 as f64 <= y && y <= c.2 .1 as f64
            {
                c.3 += 1;
            }
        }
    };
    for line in lines {
        let px: Vec<(f64, f64)> = line
            .iter()
            .map(|p| {
                let (x, y) = chart.backend_coord(p);
                (f64::from(x), f64::from(y))
            })
            .collect();
        if let Some(&first) = px.first() {
            visit(first);
        }
        for s in px.windows(2) {
            let (a, b) = (s[0], s[1]);
            let steps = ((b.0 - a.0).hypot(b.1 - a.1) / 3.0)
                .ceil()
                .clamp(1.0, 1000.0) as usize;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                visit((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
    }
    // `min_by_key` keeps the first of equals.
    let position = candidates
        .into_iter()
        .min_by_key(|c| c.3)
        .map(|c| c.0)
        .unwrap_or(SeriesLabelPosition::UpperRight);
    chart
        .configure_series_labels()
        .position(position)
        .margin(MARGIN)
        .legend_area_size(LEGEND_SAMPLE + 8)
        .label_font(font)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.6))
        .draw()
        .msg()
}

/// Style of curve lines.
pub(crate) fn line_style() -> ShapeStyle {
    CURVE.stroke_width(LINE_WIDTH)
}

/// Legend sample of a solid line.
pub(crate) fn solid_sample((x, y): Px) -> PathElement<Px> {
    PathElement::new(vec![(x, y), (x + LEGEND_SAMPLE, y)], line_style())
}

/// Legend sample of a dashed line.
pub(crate) fn dashed_sample((x, y): Px) -> DashedPathElement<std::vec::IntoIter<Px>, u32> {
    let points = vec![(x, y), (x + LEGEND_SAMPLE, y)];
    DashedPathElement::new(points, DASH.0, DASH.1, line_style())
}

/// An event marker: a filled pixel-space outline with a thin dark edge, placed at a data
/// (or backend) coordinate. One concrete type for every shape, so that it can be drawn as a
/// series on any backend.
pub(crate) type MarkerElement<C, DB> = ComposedElement<C, DB, Polygon<Px>, PathElement<Px>>;

/// Marker shape and colour of an event kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Marker {
    Fold,
    BranchPoint,
    PeriodDoubling,
    NeimarkSacker,
    Hopf,
    Cusp,
    Other,
}

impl Marker {
    pub(crate) fn of(kind: &str) -> Self {
        match kind {
            "fold" => Self::Fold,
            "branch_point" => Self::BranchPoint,
            "period_doubling" => Self::PeriodDoubling,
            "neimark_sacker" => Self::NeimarkSacker,
            "hopf" => Self::Hopf,
            "cusp" => Self::Cusp,
            _ => Self::Other,
        }
    }

    /// Legend text of an event kind.
    pub(crate) fn label(kind: &str) -> String {
        match Self::of(kind) {
            Self::Fold => "fold".into(),
            Self::BranchPoint => "branch point".into(),
            Self::PeriodDoubling => "period doubling".into(),
            Self::NeimarkSacker => "Neimark–Sacker".into(),
            Self::Hopf => "Hopf".into(),
            Self::Cusp => "cusp".into(),
            Self::Other => kind.replace('_', " "),
        }
    }

    fn colour(self) -> RGBColor {
        match self {
            Self::Fold => RGBColor(214, 39, 40),
            Self::BranchPoint => RGBColor(31, 119, 180),
            Self::PeriodDoubling => RGBColor(44, 160, 44),
            Self::NeimarkSacker => RGBColor(148, 103, 189),
            Self::Hopf => RGBColor(255, 127, 14),
            Self::Cusp => BLACK,
            Self::Other => RGBColor(127, 127, 127),
        }
    }

    /// Closed outline of the marker around (0, 0) in pixels (y down).
    fn outline(self) -> Vec<Px> {
        let f: Vec<(f64, f64)> = match self {
            Self::Fold | Self::Other => (0..20)
                .map(|k| {
                    let t = f64::from(k) * std::f64::consts::TAU / 20.0;
                    (6.5 * t.cos(), 6.5 * t.sin())
                })
                .collect(),
            // Equilateral, circumradius 8, apex up.
            Self::BranchPoint => vec![(0.0, -8.0), (6.93, 4.0), (-6.93, 4.0)],
            Self::PeriodDoubling => vec![(-6.0, -6.0), (6.0, -6.0), (6.0, 6.0), (-6.0, 6.0)],
            Self::Hopf | Self::Cusp => vec![(0.0, -8.5), (7.0, 0.0), (0.0, 8.5), (-7.0, 0.0)],
            // A plus sign of half-length 9 and half-width 2, turned by 45°: an X.
            Self::NeimarkSacker => {
                let (l, w) = (9.0, 2.0);
                let plus = [
                    (w, -l),
                    (w, -w),
                    (l, -w),
                    (l, w),
                    (w, w),
                    (w, l),
                    (-w, l),
                    (-w, w),
                    (-l, w),
                    (-l, -w),
                    (-w, -w),
                    (-w, -l),
                ];
                let r = std::f64::consts::FRAC_1_SQRT_2;
                plus.iter()
                    .map(|&(x, y)| (r * (x - y), r * (x + y)))
                    .collect()
            }
        };
        let mut px: Vec<Px> = f
            .iter()
            .map(|&(x, y)| (x.round() as i32, y.round() as i32))
            .collect();
        if let Some(&first) = px.first() {
            px.push(first);
        }
        px
    }

    /// The marker as a legend sample, centred in the sample column.
    pub(crate) fn sample<DB: DrawingBackend>(self, (x, y): Px) -> MarkerElement<Px, DB> {
        self.element((x + LEGEND_SAMPLE / 2, y))
    }

    /// The marker element centred at `at` (data or backend coordinates).
    pub(crate) fn element<C, DB: DrawingBackend>(self, at: C) -> MarkerElement<C, DB> {
        let outline = self.outline();
        EmptyElement::at(at)
            + Polygon::new(outline.clone(), self.colour().filled())
            + PathElement::new(outline, BLACK.stroke_width(1))
    }
}
