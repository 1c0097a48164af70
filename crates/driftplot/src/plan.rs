//! Plan views (paper Figs. 3, 4 and 6): the curvilinear grid seen from above, each cell
//! filled with the colour of a field (depth, speed), dry cells grey, piers dark grey, and
//! the logs drawn as their element circles coloured by state. One panel per saved time,
//! stacked top to bottom, with a common colour bar and a key below them.
//!
//! The x and y axes have the same scale (metres per pixel), so bends and log lengths look
//! as they are: the panel's plot area is as wide as the figure allows, its height follows
//! from the channel's extent (within limits; the shorter data range is widened to fill).
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::axis::{auto_range, Scale};
use crate::chart::ChartFrame;
use crate::colormap::Colormap;
use crate::error::{draw_err, Error, Result};
use crate::font::{self, FAMILY};
use crate::image::Image;
use crate::label_with_unit;

/// Colour of dry cells (and of cells with a NaN value).
pub const DRY_COLOUR: (u8, u8, u8) = (205, 205, 205);
/// Colour of piers.
pub const PIER_COLOUR: (u8, u8, u8) = (60, 60, 60);
/// Colour of riparian trees.
pub const TREE_COLOUR: (u8, u8, u8) = (30, 110, 40);

/// A kind of log in the key, e.g. a log status: its name and the colour its logs are drawn
/// in. The caller says which kinds there are (the CLI: the statuses of logs in the channel),
/// so that the statuses are defined once, in driftcore.
#[derive(Debug, Clone, PartialEq)]
pub struct LogKind {
    pub name: String,
    pub colour: (u8, u8, u8),
}

/// One log: the world positions of its elements, their diameter, its kind.
#[derive(Debug, Clone, PartialEq)]
pub struct LogShape {
    pub elements: Vec<[f64; 2]>,
    pub diameter_m: f64,
    /// Index into [`PlanView::log_kinds`].
    pub kind: usize,
}

/// One panel: a field at one time, and the logs then.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanPanel {
    /// E.g. `t = 120 s`.
    pub title: String,
    /// One value per cell, index `i*nj+j`; NaN marks a dry cell (drawn grey).
    pub values: Vec<f64>,
    pub logs: Vec<LogShape>,
}

/// A plan-view figure.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanView {
    /// Figure title (top); may be empty.
    pub title: String,
    /// Cells along ξ and across η.
    pub ni: usize,
    pub nj: usize,
    /// Node coordinates [m], `(ni+1)*(nj+1)` each, index `i*(nj+1)+j`.
    pub x_nodes: Vec<f64>,
    pub y_nodes: Vec<f64>,
    /// Field name and unit for the colour bar, e.g. `depth`, `m`.
    pub field: String,
    pub unit: String,
    pub panels: Vec<PlanPanel>,
    /// Colour range; `None` spans the finite values of all panels.
    pub range: Option<(f64, f64)>,
    /// Pier footprints: four corners each [m].
    pub piers: Vec<[[f64; 2]; 4]>,
    /// Riparian trees: centre and radius [m].
    pub trees: Vec<([f64; 2], f64)>,
    /// The kinds of logs, in key order; the logs are drawn kind by kind in this order, so
    /// the last kind shows on top.
    pub log_kinds: Vec<LogKind>,
    /// Figure width [px].
    pub width: u32,
    pub colormap: Colormap,
}

impl PlanView {
    /// An empty view of a grid, 1400 px wide, viridis.
    pub fn new(ni: usize, nj: usize, x_nodes: Vec<f64>, y_nodes: Vec<f64>) -> Self {
        PlanView {
            title: String::new(),
            ni,
            nj,
            x_nodes,
            y_nodes,
            field: "depth".into(),
            unit: "m".into(),
            panels: vec![],
            range: None,
            piers: vec![],
            trees: vec![],
            log_kinds: vec![],
            width: 1400,
            colormap: Colormap::default(),
        }
    }
}

/// Where things landed in a rendered plan view.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanFrame {
    /// Plot area and axes of each panel.
    pub panels: Vec<ChartFrame>,
    /// The colour bar in pixels: left, top, right, bottom (exclusive).
    pub colour_bar: (i32, i32, i32, i32),
    /// The colour range used.
    pub range: (f64, f64),
}

/// Renders the plan view and writes it as PNG to `path` (atomically).
pub fn plan_view(view: &PlanView, path: &Path) -> Result<PlanFrame> {
    let (image, frame) = render(view)?;
    image.save_png(path)?;
    Ok(frame)
}

// Layout [px].
const TITLE_H: u32 = 40;
const PANEL_TITLE_H: u32 = 28;
const MARGIN: u32 = 10;
const MARGIN_RIGHT: u32 = 24;
const X_LABEL_H: u32 = 44;
const Y_LABEL_W: u32 = 76;
const MIN_PLOT_H: u32 = 90;
const MAX_PLOT_H: u32 = 700;
const KEY_H: u32 = 96;

fn check(view: &PlanView) -> Result<()> {
    let nodes = (view.ni + 1) * (view.nj + 1);
    if view.ni == 0 || view.nj == 0 {
        return Err(Error::Data(format!(
            "plan view: the grid has {} × {} cells",
            view.ni, view.nj
        )));
    }
    if view.x_nodes.len() != nodes || view.y_nodes.len() != nodes {
        return Err(Error::Data(format!(
            "plan view: {} x and {} y node values for a {} × {} grid (expected {nodes})",
            view.x_nodes.len(),
            view.y_nodes.len(),
            view.ni,
            view.nj
        )));
    }
    if view.panels.is_empty() {
        return Err(Error::Data("plan view: no panel to draw".into()));
    }
    for p in &view.panels {
        if p.values.len() != view.ni * view.nj {
            return Err(Error::Data(format!(
                "plan view panel `{}`: {} cell values, expected {}",
                p.title,
                p.values.len(),
                view.ni * view.nj
            )));
        }
    }
    Ok(())
}

/// Renders the plan view into an image.
pub fn render(view: &PlanView) -> Result<(Image, PlanFrame)> {
    font::ensure_registered();
    check(view)?;
    let range = match view.range {
        Some(r) => r,
        None => {
            let vals = view.panels.iter().flat_map(|p| p.values.iter().copied());
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for v in vals.filter(|v| v.is_finite()) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
            if lo > hi {
                (0.0, 1.0) // every cell dry: the bar still shows the colours
            } else if hi - lo < 1e-12 {
                auto_range([lo, hi].into_iter(), false).expect("finite")
            } else {
                (lo, hi)
            }
        }
    };
    if !(range.0.is_finite() && range.1.is_finite() && range.0 < range.1) {
        return Err(Error::Data(format!(
            "plan view: colour range [{}, {}] needs lo < hi",
            range.0, range.1
        )));
    }

    // Equal-aspect data ranges and the plot height they need.
    let finite = |v: &&f64| v.is_finite();
    let (xlo, xhi) = auto_range(view.x_nodes.iter().filter(finite).copied(), false)
        .ok_or_else(|| Error::Data("plan view: no finite node x".into()))?;
    let (ylo, yhi) = auto_range(view.y_nodes.iter().filter(finite).copied(), false)
        .ok_or_else(|| Error::Data("plan view: no finite node y".into()))?;
    let w = view.width.max(400);
    let plot_w = w - MARGIN - MARGIN_RIGHT - Y_LABEL_W;
    let mut px_per_m = plot_w as f64 / (xhi - xlo);
    let mut plot_h = ((yhi - ylo) * px_per_m).round() as u32;
    if plot_h > MAX_PLOT_H {
        px_per_m = MAX_PLOT_H as f64 / (yhi - ylo);
        plot_h = MAX_PLOT_H;
    }
    plot_h = plot_h.max(MIN_PLOT_H);
    let widen = |lo: f64, hi: f64, px: u32| {
        let half = 0.5 * px as f64 / px_per_m;
        let mid = 0.5 * (lo + hi);
        (mid - half, mid + half)
    };
    let xs = widen(xlo, xhi, plot_w);
    let ys = widen(ylo, yhi, plot_h);
    let x_scale = Scale::linear(xs.0, xs.1);
    let y_scale = Scale::linear(ys.0, ys.1);

    let title_h = if view.title.is_empty() { 0 } else { TITLE_H };
    let panel_h = PANEL_TITLE_H + MARGIN + plot_h + X_LABEL_H;
    let h = title_h + panel_h * view.panels.len() as u32 + KEY_H;
    let (image, (frames, colour_bar)) = crate::canvas::draw_image((w, h), |root| {
        let mut frames = vec![];
        if !view.title.is_empty() {
            root.draw(&Text::new(
                view.title.clone(),
                (MARGIN as i32, 10),
                (FAMILY, 22).into_font().color(&BLACK),
            ))
            .map_err(draw_err)?;
        }
        for (k, panel) in view.panels.iter().enumerate() {
            let top = (title_h + k as u32 * panel_h) as i32;
            let area = root.clone().shrink((0, top), (w, panel_h));
            frames.push(draw_panel(
                view, panel, &area, x_scale, y_scale, px_per_m, range,
            )?);
        }
        let key_top = (title_h + view.panels.len() as u32 * panel_h) as i32;
        let key = root.clone().shrink((0, key_top), (w, KEY_H));
        let colour_bar = draw_key(view, &key, range, key_top)?;
        Ok((frames, colour_bar))
    })?;
    Ok((
        image,
        PlanFrame {
            panels: frames,
            colour_bar,
            range,
        },
    ))
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn draw_panel(
    view: &PlanView,
    panel: &PlanPanel,
    area: &DrawingArea<crate::canvas::Canvas<'_>, Shift>,
    x_scale: Scale,
    y_scale: Scale,
    px_per_m: f64,
    range: (f64, f64),
) -> Result<ChartFrame> {
    area.draw(&Text::new(
        panel.title.clone(),
        ((MARGIN + Y_LABEL_W) as i32, 6),
        (FAMILY, 19).into_font().color(&BLACK),
    ))
    .map_err(draw_err)?;
    let mut c = ChartBuilder::on(area)
        .margin_top(PANEL_TITLE_H)
        .margin_left(MARGIN)
        .margin_right(MARGIN_RIGHT)
        .margin_bottom(MARGIN)
        .x_label_area_size(X_LABEL_H)
        .y_label_area_size(Y_LABEL_W)
        .build_cartesian_2d(x_scale, y_scale)
        .map_err(draw_err)?;
    c.configure_mesh()
        .disable_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .x_labels(12)
        .y_labels(6)
        .draw()
        .map_err(draw_err)?;

    let (ni, nj) = (view.ni, view.nj);
    let node = |i: usize, j: usize| {
        let n = i * (nj + 1) + j;
        (view.x_nodes[n], view.y_nodes[n])
    };
    let cells = (0..ni).flat_map(|i| (0..nj).map(move |j| (i, j)));
    let polys = cells.filter_map(|(i, j)| {
        let v = panel.values[i * nj + j];
        let colour = if v.is_finite() {
            rgb(view.colormap.map(v, range.0, range.1))
        } else {
            rgb(DRY_COLOUR)
        };
        let pts = vec![
            node(i, j),
            node(i + 1, j),
            node(i + 1, j + 1),
            node(i, j + 1),
        ];
        if pts.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
            return None;
        }
        Some((pts, colour))
    });
    for (pts, colour) in polys {
        // The outline in the same colour closes the seams between neighbouring fills.
        let mut ring = pts.clone();
        ring.push(pts[0]);
        c.draw_series([Polygon::new(pts, colour.filled())])
            .map_err(draw_err)?;
        c.draw_series([PathElement::new(ring, colour.stroke_width(1))])
            .map_err(draw_err)?;
    }
    for p in &view.piers {
        let pts: Vec<(f64, f64)> = p.iter().map(|q| (q[0], q[1])).collect();
        c.draw_series([Polygon::new(pts, rgb(PIER_COLOUR).filled())])
            .map_err(draw_err)?;
    }
    for &(centre, radius) in &view.trees {
        let r = ((radius * px_per_m).round() as i32).max(1);
        c.draw_series([Circle::new(
            (centre[0], centre[1]),
            r,
            rgb(TREE_COLOUR).filled(),
        )])
        .map_err(draw_err)?;
    }
    // Logs: kind by kind, so the last kind shows on top.
    for (kind, k) in view.log_kinds.iter().enumerate() {
        let colour = rgb(k.colour);
        for log in panel.logs.iter().filter(|l| l.kind == kind) {
            let r = ((0.5 * log.diameter_m * px_per_m).round() as i32).max(1);
            c.draw_series(
                log.elements
                    .iter()
                    .filter(|e| e[0].is_finite() && e[1].is_finite())
                    .map(|e| Circle::new((e[0], e[1]), r, colour.filled())),
            )
            .map_err(draw_err)?;
        }
    }
    // The frame of the plot area, over the cells.
    let (xr, yr) = c.plotting_area().get_pixel_range();
    let (ox, oy) = area.get_base_pixel();
    c.plotting_area()
        .draw(&Rectangle::new(
            [(x_scale.lo, y_scale.lo), (x_scale.hi, y_scale.hi)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_err)?;
    let _ = (ox, oy);
    Ok(ChartFrame {
        left: xr.start,
        top: yr.start,
        right: xr.end,
        bottom: yr.end,
        x: x_scale,
        y: y_scale,
    })
}

/// The colour bar (left) and the key of the drawn symbols (right); returns the colour
/// bar's pixel rectangle in figure coordinates.
fn draw_key(
    view: &PlanView,
    area: &DrawingArea<crate::canvas::Canvas<'_>, Shift>,
    range: (f64, f64),
    key_top: i32,
) -> Result<(i32, i32, i32, i32)> {
    let bar_left = (MARGIN + Y_LABEL_W) as i32;
    let bar_w = ((view.width.max(400) as f64 * 0.35) as i32).clamp(200, 520);
    let bar_top = 34;
    let bar_h = 20;
    area.draw(&Text::new(
        label_with_unit(&view.field, &view.unit),
        (bar_left, 8),
        (FAMILY, 18).into_font().color(&BLACK),
    ))
    .map_err(draw_err)?;
    let bar_scale = Scale::linear(range.0, range.1);
    // One colour per pixel column, the extreme colours in the end columns.
    for k in 0..bar_w {
        let colour = rgb(view.colormap.at(k as f64 / (bar_w - 1) as f64));
        let x = bar_left + k;
        area.draw(&Rectangle::new(
            [(x, bar_top), (x + 1, bar_top + bar_h)],
            colour.filled(),
        ))
        .map_err(draw_err)?;
    }
    area.draw(&Rectangle::new(
        [
            (bar_left - 1, bar_top - 1),
            (bar_left + bar_w, bar_top + bar_h),
        ],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_err)?;
    let label_font = (FAMILY, 15).into_font().color(&BLACK);
    let ticks = bar_scale.ticks(7);
    let step = if ticks.len() >= 2 {
        ticks[1] - ticks[0]
    } else {
        range.1 - range.0
    };
    for t in ticks {
        let px = bar_scale.pixel(t, bar_left, bar_left + bar_w - 1);
        area.draw(&PathElement::new(
            vec![(px, bar_top + bar_h), (px, bar_top + bar_h + 5)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_err)?;
        let text = bar_scale.label_with_step(t, step);
        let (tw, _) = area
            .estimate_text_size(&text, &label_font)
            .map_err(draw_err)?;
        area.draw(&Text::new(
            text,
            (px - tw as i32 / 2, bar_top + bar_h + 8),
            label_font.clone(),
        ))
        .map_err(draw_err)?;
    }

    // Key: the log states, dry cells, piers.
    let key_left = bar_left + bar_w + 50;
    let mut x = key_left;
    let mut y = bar_top + bar_h / 2;
    let mut entries: Vec<((u8, u8, u8), &str, bool)> = view
        .log_kinds
        .iter()
        .map(|k| (k.colour, k.name.as_str(), true))
        .collect();
    entries.push((DRY_COLOUR, "dry", false));
    if !view.piers.is_empty() {
        entries.push((PIER_COLOUR, "pier", false));
    }
    if !view.trees.is_empty() {
        entries.push((TREE_COLOUR, "tree", false));
    }
    area.draw(&Text::new(
        "logs:",
        (x, 8),
        (FAMILY, 18).into_font().color(&BLACK),
    ))
    .map_err(draw_err)?;
    let row_h = 26;
    let label_w = |name: &str| {
        area.estimate_text_size(name, &label_font)
            .map(|s| s.0 as i32)
    };
    for (colour, name, is_log) in entries {
        // Wrap to a second row rather than run off the figure.
        let need = 32 + label_w(name).map_err(draw_err)?;
        if x + need > view.width.max(400) as i32 - MARGIN as i32 && y < bar_top + row_h {
            x = key_left;
            y += row_h;
        }
        if is_log {
            area.draw(&PathElement::new(
                vec![(x, y), (x + 26, y)],
                rgb(colour).stroke_width(5),
            ))
            .map_err(draw_err)?;
        } else {
            area.draw(&Rectangle::new(
                [(x, y - 8), (x + 26, y + 8)],
                rgb(colour).filled(),
            ))
            .map_err(draw_err)?;
        }
        let (tw, _) = area
            .estimate_text_size(name, &label_font)
            .map_err(draw_err)?;
        area.draw(&Text::new(name, (x + 32, y - 8), label_font.clone()))
            .map_err(draw_err)?;
        x += 32 + tw as i32 + 24;
    }
    Ok((
        bar_left,
        key_top + bar_top,
        bar_left + bar_w,
        key_top + bar_top + bar_h,
    ))
}
