//! Line charts: named series of (x, y) points against linear or log axes, with a legend
//! and optional vertical error bars. Used for the accumulation rate against time (paper
//! Fig. 7), water level along the centreline (Fig. 8), work-precision diagrams (error
//! against wall time, log–log) and probabilities with confidence intervals.
use std::path::Path;

use plotters::element::ErrorBar;
use plotters::prelude::*;

use crate::axis::{auto_range, Scale};
use crate::error::{draw_err, Error, Result};
use crate::font::{self, FAMILY};
use crate::image::Image;
use crate::{label_with_unit, PALETTE};

/// One axis of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Label including the unit, e.g. `time [s]`.
    pub label: String,
    /// Base-10 logarithmic scale; non-positive values are left out.
    pub log: bool,
    /// Fixed range; `None` fits the data (with a small margin).
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis labelled `name [unit]` (no brackets for a dimensionless unit `1`).
    pub fn new(name: &str, unit: &str) -> Self {
        Axis {
            label: label_with_unit(name, unit),
            log: false,
            range: None,
        }
    }

    /// The same axis on a log scale.
    pub fn log(mut self) -> Self {
        self.log = true;
        self
    }

    /// The same axis with a fixed range.
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A line through the points (a NaN point breaks the line).
    #[default]
    Line,
    /// A dashed line.
    Dashed,
    /// A filled circle at each point.
    Markers,
    /// Both.
    LineMarkers,
}

/// One named series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Optional vertical error bar per point: (lower, upper) ends, in data units.
    pub y_err: Option<Vec<(f64, f64)>>,
    pub style: SeriesStyle,
    /// Colour; `None` takes the next colour of [`PALETTE`].
    pub colour: Option<(u8, u8, u8)>,
}

impl Series {
    /// A line series from x and y values.
    pub fn line(name: &str, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            name: name.to_string(),
            x,
            y,
            ..Series::default()
        }
    }

    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }

    pub fn with_colour(mut self, colour: (u8, u8, u8)) -> Self {
        self.colour = Some(colour);
        self
    }

    pub fn with_errors(mut self, y_err: Vec<(f64, f64)>) -> Self {
        self.y_err = Some(y_err);
        self
    }
}

/// A chart: title, two axes, series; size in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub width: u32,
    pub height: u32,
    /// Draw the legend (upper right corner of the plot area).
    pub legend: bool,
}

impl LineChart {
    /// A 1000 × 650 chart with a legend.
    pub fn new(title: &str, x: Axis, y: Axis) -> Self {
        LineChart {
            title: title.to_string(),
            x,
            y,
            series: vec![],
            width: 1000,
            height: 650,
            legend: true,
        }
    }
}

/// Where the plot area of a rendered chart is and what it shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartFrame {
    /// Plot area in pixels: left, top, right, bottom (exclusive).
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    pub x: Scale,
    pub y: Scale,
}

impl ChartFrame {
    /// Pixel (column, row) of the data point (x, y).
    pub fn to_pixel(&self, x: f64, y: f64) -> (i32, i32) {
        (
            self.x.pixel(x, self.left, self.right - 1),
            self.y.pixel(y, self.bottom - 1, self.top),
        )
    }
}

/// Renders the chart and writes it as PNG to `path` (atomically).
pub fn line_chart(chart: &LineChart, path: &Path) -> Result<ChartFrame> {
    let (image, frame) = render(chart)?;
    image.save_png(path)?;
    Ok(frame)
}

fn axis_scale(axis: &Axis, values: impl Iterator<Item = f64>, what: &str) -> Result<Scale> {
    let (lo, hi) = match axis.range {
        Some(r) => r,
        None => auto_range(values, axis.log).ok_or_else(|| {
            Error::Data(format!(
                "{what} axis `{}`: no finite{} value to draw",
                axis.label,
                if axis.log { " positive" } else { "" }
            ))
        })?,
    };
    if !(lo.is_finite() && hi.is_finite() && lo < hi) || (axis.log && lo <= 0.0) {
        return Err(Error::Data(format!(
            "{what} axis `{}`: range [{lo}, {hi}] is not usable{}",
            axis.label,
            if axis.log {
                " (a log axis needs 0 < lo < hi)"
            } else {
                " (needs lo < hi)"
            }
        )));
    }
    Ok(if axis.log {
        Scale::log(lo, hi)
    } else {
        Scale::linear(lo, hi)
    })
}

/// Renders the chart into an image.
pub fn render(chart: &LineChart) -> Result<(Image, ChartFrame)> {
    font::ensure_registered();
    for s in &chart.series {
        if s.x.len() != s.y.len() {
            return Err(Error::Data(format!(
                "series `{}`: {} x values but {} y values",
                s.name,
                s.x.len(),
                s.y.len()
            )));
        }
        if let Some(e) = &s.y_err {
            if e.len() != s.y.len() {
                return Err(Error::Data(format!(
                    "series `{}`: {} error bars for {} points",
                    s.name,
                    e.len(),
                    s.y.len()
                )));
            }
        }
    }
    let xs = chart.series.iter().flat_map(|s| s.x.iter().copied());
    let x = axis_scale(&chart.x, xs, "x")?;
    let ys = chart.series.iter().flat_map(|s| {
        let errs = s.y_err.iter().flatten().flat_map(|&(a, b)| [a, b]);
        s.y.iter().copied().chain(errs)
    });
    let y = axis_scale(&chart.y, ys, "y")?;

    let (w, h) = (chart.width.max(200), chart.height.max(150));
    crate::canvas::draw_image((w, h), |root| {
        let mut c = ChartBuilder::on(&root)
            .caption(&chart.title, (FAMILY, 24))
            .margin(14)
            .margin_right(28)
            .x_label_area_size(52)
            .y_label_area_size(82)
            .build_cartesian_2d(x, y)
            .map_err(draw_err)?;
        c.configure_mesh()
            .x_desc(chart.x.label.as_str())
            .y_desc(chart.y.label.as_str())
            .label_style((FAMILY, 16))
            .axis_desc_style((FAMILY, 18))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240))
            .x_labels(10)
            .y_labels(10)
            .draw()
            .map_err(draw_err)?;
        let (xr, yr) = c.plotting_area().get_pixel_range();
        let frame = ChartFrame {
            left: xr.start,
            top: yr.start,
            right: xr.end,
            bottom: yr.end,
            x,
            y,
        };
        let usable = |px: f64, py: f64| {
            px.is_finite() && py.is_finite() && (!x.log || px > 0.0) && (!y.log || py > 0.0)
        };
        for (k, s) in chart.series.iter().enumerate() {
            let (r, g, b) = s.colour.unwrap_or(PALETTE[k % PALETTE.len()]);
            let colour = RGBColor(r, g, b);
            let line_style = colour.stroke_width(2);
            // Line segments between NaN (or, on a log axis, non-positive) points.
            let mut segments: Vec<Vec<(f64, f64)>> = vec![vec![]];
            for (&px, &py) in s.x.iter().zip(&s.y) {
                if usable(px, py) {
                    segments.last_mut().expect("never empty").push((px, py));
                } else if !segments.last().expect("never empty").is_empty() {
                    segments.push(vec![]);
                }
            }
            let line = matches!(s.style, SeriesStyle::Line | SeriesStyle::LineMarkers);
            let markers = matches!(s.style, SeriesStyle::Markers | SeriesStyle::LineMarkers);
            for seg in segments.iter().filter(|s| !s.is_empty()) {
                if line {
                    c.draw_series(LineSeries::new(seg.iter().copied(), line_style))
                        .map_err(draw_err)?;
                } else if s.style == SeriesStyle::Dashed {
                    c.draw_series(DashedLineSeries::new(
                        seg.iter().copied(),
                        10,
                        6,
                        line_style,
                    ))
                    .map_err(draw_err)?;
                }
                if markers {
                    c.draw_series(seg.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                        .map_err(draw_err)?;
                }
            }
            if let Some(errs) = &s.y_err {
                let bars =
                    s.x.iter()
                        .zip(&s.y)
                        .zip(errs)
                        .filter(|((&px, &py), _)| usable(px, py))
                        .map(|((&px, &py), &(lo, hi))| {
                            let lo = if y.log && (lo.is_nan() || lo <= 0.0) {
                                y.lo
                            } else {
                                lo
                            };
                            ErrorBar::new_vertical(px, lo, py, hi, colour.stroke_width(2), 10)
                        });
                c.draw_series(bars).map_err(draw_err)?;
            }
            // Legend entry (drawn by configure_series_labels below).
            if chart.legend && !s.name.is_empty() {
                let style = s.style;
                c.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(draw_err)?
                    .label(s.name.as_str())
                    .legend(move |(lx, ly)| {
                        // A short line (solid, dashed or none) with an optional marker.
                        let markers =
                            matches!(style, SeriesStyle::Markers | SeriesStyle::LineMarkers);
                        let line = style != SeriesStyle::Markers;
                        let middle = matches!(style, SeriesStyle::Line | SeriesStyle::LineMarkers);
                        let a = |on: bool| if on { 1.0 } else { 0.0 };
                        EmptyElement::at((lx, ly))
                            + PathElement::new(
                                vec![(0, 0), (9, 0)],
                                colour.mix(a(line)).stroke_width(2),
                            )
                            + PathElement::new(
                                vec![(9, 0), (15, 0)],
                                colour.mix(a(middle)).stroke_width(2),
                            )
                            + PathElement::new(
                                vec![(15, 0), (24, 0)],
                                colour.mix(a(line)).stroke_width(2),
                            )
                            + Circle::new(
                                (12, 0),
                                if markers { 4 } else { 0 },
                                colour.mix(a(markers)).filled(),
                            )
                    });
            }
        }
        if chart.legend && chart.series.iter().any(|s| !s.name.is_empty()) {
            c.configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font((FAMILY, 16))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(120, 120, 120))
                .draw()
                .map_err(draw_err)?;
        }
        Ok(frame)
    })
}

/// A probability (0 … 1) against a parameter: one series per curve, markers joined by lines,
/// with a vertical bar from `ci` (lower, upper) at each point.
pub fn probability_chart(
    title: &str,
    x: Axis,
    y_name: &str,
    curves: Vec<(String, Vec<f64>, Vec<f64>, Vec<(f64, f64)>)>,
) -> LineChart {
    let mut chart = LineChart::new(title, x, Axis::new(y_name, "1").range(-0.02, 1.02));
    for (name, xs, p, ci) in curves {
        chart.series.push(
            Series::line(&name, xs, p)
                .with_style(SeriesStyle::LineMarkers)
                .with_errors(ci),
        );
    }
    chart
}
