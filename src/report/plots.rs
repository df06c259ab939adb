//! Line plots (time series, spectra, singular values) and stacked panels sharing `x`.
//!
//! Points that an axis cannot show — non-finite values anywhere, and values `≤ 0` on a log
//! axis — are **skipped**, and the line is broken there rather than bridged, so a gap in the
//! data shows as a gap. A series all of whose points are skipped is an error
//! ([`ReportError::NoPlottablePoint`]), as are an empty series and `x`/`y` of different
//! lengths.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{to_plot, Axis};
use super::colour::palette;
use super::error::ReportError;
use super::font::FAMILY;
use super::render::{
    centred_text, render, text_size, Painter, DESC_SIZE, PANEL_TITLE_SIZE, TICK_SIZE, TITLE_SIZE,
};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A line through the points.
    #[default]
    Line,
    /// A filled circle at each point, no line (scatter, singular values).
    Markers,
    /// Both.
    LineMarkers,
}

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry; also names the series in errors. An empty name keeps it out of the legend.
    pub name: String,
    /// Abscissae, in the unit of the plot's `x_label`.
    pub x: Vec<f64>,
    /// Ordinates, in the unit of the plot's `y_label`.
    pub y: Vec<f64>,
    /// Line, markers or both.
    pub style: SeriesStyle,
    /// Index into [`PALETTE`](super::PALETTE) (0 = black); `None` takes the next palette
    /// colour from 1 on, counting only the series of the plot without a colour.
    pub colour: Option<usize>,
}

impl Series {
    /// A line series with automatic colour.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            style: SeriesStyle::Line,
            colour: None,
        }
    }

    /// The same series drawn with `style`.
    pub fn with_style(mut self, style: SeriesStyle) -> Series {
        self.style = style;
        self
    }

    /// The same series in palette colour `index` (0 = black).
    pub fn with_colour(mut self, index: usize) -> Series {
        self.colour = Some(index);
        self
    }
}

/// Titles, axes and size of one plot (or of one panel of a stacked plot).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Title above the plot (empty: none).
    pub title: String,
    /// Horizontal axis description, with its unit, e.g. `"Time [s]"`.
    pub x_label: String,
    /// Vertical axis description, with its unit, e.g. `"Wind speed [m/s]"`.
    pub y_label: String,
    /// Logarithmic horizontal axis.
    pub log_x: bool,
    /// Logarithmic vertical axis.
    pub log_y: bool,
    /// Image (or panel) width \[px\].
    pub width: u32,
    /// Image (or panel) height \[px\].
    pub height: u32,
}

impl Default for PlotSpec {
    fn default() -> Self {
        PlotSpec {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
            width: 1000,
            height: 600,
        }
    }
}

impl PlotSpec {
    /// Linear axes, 1000 x 600 px.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> PlotSpec {
        PlotSpec {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..PlotSpec::default()
        }
    }
}

/// Writes a plot of `series` to `path` (`.png` or `.svg`).
///
/// Linear axes get 5 % padding in `y` and none in `x` (3 % if there are markers); log axes are base 10 with decade
/// labels. The legend goes in the corner of the plot that hides the fewest points.
pub fn line_plot(path: &Path, spec: &PlotSpec, series: &[Series]) -> Result<(), ReportError> {
    super::render::check_target(path, (spec.width, spec.height))?;
    let panel = PanelData::new(path, spec, series)?;
    let painter = StackPainter {
        title: "",
        panels: vec![panel],
    };
    render(path, (spec.width, spec.height), &painter)
}

/// Writes panels stacked vertically and sharing one `x` axis (ticks and range) to `path`.
///
/// The figure is as wide as the widest panel and as tall as the panels' heights added up
/// (plus a title band). Only the bottom panel shows `x` tick labels and its `x_label`;
/// each panel's `title` is written small above it. All panels must agree on `log_x`.
pub fn stacked_plots(
    path: &Path,
    title: &str,
    panels: &[(PlotSpec, Vec<Series>)],
) -> Result<(), ReportError> {
    let Some(first) = panels.first() else {
        return Err(ReportError::NothingToPlot {
            path: path.to_path_buf(),
            what: "no panels".into(),
        });
    };
    let width = panels.iter().map(|(s, _)| s.width).max().unwrap_or(0);
    let title_h = if title.is_empty() { 0 } else { TITLE_BAND };
    let height = panels.iter().map(|(s, _)| s.height).sum::<u32>() + title_h;
    super::render::check_target(path, (width, height))?;
    let mut data = Vec::with_capacity(panels.len());
    for (i, (spec, series)) in panels.iter().enumerate() {
        if spec.log_x != first.0.log_x {
            return Err(ReportError::PanelMismatch {
                path: path.to_path_buf(),
                panel: i,
                message: format!(
                    "log_x = {} but panel 0 has log_x = {}",
                    spec.log_x, first.0.log_x
                ),
            });
        }
        data.push(PanelData::new(path, spec, series)?);
    }
    let painter = StackPainter {
        title,
        panels: data,
    };
    render(path, (width, height), &painter)
}

/// Height of the band holding a stacked figure's title \[px\].
pub(crate) const TITLE_BAND: u32 = 44;
/// Margins around a plot area \[px\].
const MARGIN_RIGHT: u32 = 30;
pub(crate) const MARGIN_LEFT: u32 = 10;
/// Tick mark length plus gap to its label \[px\].
pub(crate) const TICK_GAP: u32 = 14;

/// A series mapped to plot coordinates, split at skipped points.
struct Prepared {
    name: String,
    colour: RGBColor,
    style: SeriesStyle,
    segments: Vec<Vec<(f64, f64)>>,
}

impl Prepared {
    fn points(&self) -> impl Iterator<Item = &(f64, f64)> {
        self.segments.iter().flatten()
    }
}

/// One panel's validated data.
struct PanelData<'a> {
    spec: &'a PlotSpec,
    series: Vec<Prepared>,
    /// Bounds in plot coordinates: (x_min, x_max, y_min, y_max).
    bounds: (f64, f64, f64, f64),
}

impl<'a> PanelData<'a> {
    fn new(path: &Path, spec: &'a PlotSpec, series: &[Series]) -> Result<Self, ReportError> {
        if series.is_empty() {
            return Err(ReportError::NothingToPlot {
                path: path.to_path_buf(),
                what: format!("no series in plot \"{}\"", spec.title),
            });
        }
        let mut prepared = Vec::with_capacity(series.len());
        let mut b = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        let mut auto = 0;
        for s in series {
            let p = prepare(path, s, auto, spec.log_x, spec.log_y)?;
            if s.colour.is_none() {
                auto += 1;
            }
            for &(x, y) in p.points() {
                b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
            }
            prepared.push(p);
        }
        Ok(PanelData {
            spec,
            series: prepared,
            bounds: b,
        })
    }
}

/// Validates `s` and maps it to plot coordinates; `auto` is its automatic colour number.
fn prepare(
    path: &Path,
    s: &Series,
    auto: usize,
    log_x: bool,
    log_y: bool,
) -> Result<Prepared, ReportError> {
    if s.x.len() != s.y.len() {
        return Err(ReportError::LengthMismatch {
            path: path.to_path_buf(),
            series: s.name.clone(),
            x_len: s.x.len(),
            y_len: s.y.len(),
        });
    }
    if s.x.is_empty() {
        return Err(ReportError::EmptySeries {
            path: path.to_path_buf(),
            series: s.name.clone(),
        });
    }
    let mut segments = Vec::new();
    let mut current = Vec::new();
    for (&x, &y) in s.x.iter().zip(&s.y) {
        match (to_plot(x, log_x), to_plot(y, log_y)) {
            (Some(px), Some(py)) => current.push((px, py)),
            _ => {
                if !current.is_empty() {
                    segments.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    if segments.is_empty() {
        let reason = if log_x || log_y {
            "every point is non-finite or non-positive on a log axis"
        } else {
            "every point is non-finite"
        };
        return Err(ReportError::NoPlottablePoint {
            path: path.to_path_buf(),
            series: s.name.clone(),
            reason: reason.into(),
        });
    }
    Ok(Prepared {
        name: s.name.clone(),
        colour: palette(s.colour.unwrap_or(auto + 1)),
        style: s.style,
        segments,
    })
}

/// Lays out and draws a column of panels (one panel for [`line_plot`]).
struct StackPainter<'a> {
    /// Figure title ("" for a single plot, whose panel title is then drawn large).
    title: &'a str,
    panels: Vec<PanelData<'a>>,
}

/// Pixel layout of one panel inside its area.
struct Geometry {
    top: u32,
    left: u32,
    bottom: u32,
    plot_w: u32,
    plot_h: u32,
    /// Legend corner: 0 upper right, 1 upper left, 2 lower right, 3 lower left.
    legend: usize,
}

impl Painter for StackPainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        bitmap: bool,
    ) -> Result<(), String> {
        let (width, _) = root.dim_in_pixel();
        let single = self.panels.len() == 1 && self.title.is_empty();
        let title_size = if single { TITLE_SIZE } else { PANEL_TITLE_SIZE };
        let (title_area, body) = if self.title.is_empty() {
            (None, root.clone())
        } else {
            let (t, b) = root.split_vertically(TITLE_BAND);
            (Some(t), b)
        };
        let n = self.panels.len();
        // Panel areas, split at the cumulative heights.
        let mut breaks = Vec::with_capacity(n);
        let mut acc = 0;
        for p in &self.panels[..n - 1] {
            acc += p.spec.height;
            breaks.push(acc);
        }
        let areas = body.split_by_breakpoints::<u32, u32, _, _>(Vec::<u32>::new(), breaks);
        // Vertical layout and y axes per panel; one left margin for all (aligned plots).
        let (x_min, x_max) = self
            .panels
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.bounds.0), b.max(p.bounds.1))
            });
        let log_x = self.panels[0].spec.log_x;
        // Markers at the very edge would be cut in half: pad x when there are any.
        let markers = self
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .any(|s| s.style != SeriesStyle::Line);
        let x_pad = if markers { 0.03 } else { 0.0 };
        let mut ys = Vec::with_capacity(n);
        let mut geoms = Vec::with_capacity(n);
        for (i, (p, area)) in self.panels.iter().zip(&areas).enumerate() {
            let (_, h) = area.dim_in_pixel();
            let show_x = i == n - 1;
            let top = if p.spec.title.is_empty() {
                16
            } else {
                text_size(&p.spec.title, title_size).1 + 20
            };
            let bottom = if show_x {
                text_size("0", TICK_SIZE).1 + 12 + desc_height(&p.spec.x_label) + 12
            } else {
                10
            };
            let plot_h = h.saturating_sub(top + bottom).max(20);
            let max_ticks = (plot_h / 55).clamp(2, 9) as usize;
            ys.push(Axis::new(
                p.bounds.2,
                p.bounds.3,
                p.spec.log_y,
                0.05,
                max_ticks,
            ));
            geoms.push(Geometry {
                top,
                left: 0,
                bottom,
                plot_w: 0,
                plot_h,
                legend: 0,
            });
        }
        let left_for = |ys: &[Axis]| {
            self.panels
                .iter()
                .zip(ys)
                .map(|(p, ya)| desc_height(&p.spec.y_label) + 10 + widest_label(ya) + TICK_GAP)
                .max()
                .unwrap_or(0)
        };
        let plot_w_for = |left: u32| {
            width
                .saturating_sub(left + MARGIN_LEFT + MARGIN_RIGHT)
                .max(20)
        };
        // Legend corner: the one hiding the fewest points; if every corner hides some,
        // raise the top of the y range so that the legend sits above the data.
        let plot_w = plot_w_for(left_for(&ys));
        let xa = fit_x_axis(x_min, x_max, log_x, x_pad, plot_w);
        for ((p, g), ya) in self.panels.iter().zip(&mut geoms).zip(&mut ys) {
            let Some(size) = legend_size(&p.series) else {
                continue;
            };
            let frame = (plot_w as i32, g.plot_h as i32);
            let hits = corner_hits(&p.series, &xa, ya, frame, size);
            let best = (0..4).min_by_key(|&k| (hits[k], k)).unwrap_or(0);
            g.legend = best;
            if hits[best] > 0 {
                let f = f64::from(size.1 + 2 * LEGEND_INSET) / f64::from(g.plot_h);
                if f < 0.6 {
                    let (lo, top) = (ya.lo, p.bounds.3);
                    let hi = (top - f * lo) / (1.0 - f);
                    let max_ticks = (g.plot_h / 55).clamp(2, 9) as usize;
                    *ya = Axis::new(lo, hi, p.spec.log_y, 0.0, max_ticks);
                    g.legend = 0;
                }
            }
        }
        let left = left_for(&ys);
        let plot_w = plot_w_for(left);
        for g in &mut geoms {
            g.left = left;
            g.plot_w = plot_w;
        }
        // Shared x axis: the union of the panels' x ranges, as many ticks as fit.
        let xa = fit_x_axis(x_min, x_max, log_x, x_pad, plot_w);
        if let Some(t) = title_area {
            let x = (MARGIN_LEFT + left + plot_w / 2) as i32;
            centred_text(
                &t,
                self.title,
                TITLE_SIZE,
                true,
                (x, TITLE_BAND as i32 / 2 + 4),
            )?;
        }
        for (i, ((p, area), (g, ya))) in self
            .panels
            .iter()
            .zip(&areas)
            .zip(geoms.iter().zip(&ys))
            .enumerate()
        {
            let show_x = i == n - 1;
            draw_panel(area, p, g, &xa, ya, show_x, title_size, single, bitmap)?;
        }
        Ok(())
    }
}

/// Width of the widest tick label of `a` \[px\].
pub(crate) fn widest_label(a: &Axis) -> u32 {
    a.labels()
        .iter()
        .map(|l| text_size(l, TICK_SIZE).0)
        .max()
        .unwrap_or(0)
}

pub(crate) fn desc_height(text: &str) -> u32 {
    if text.is_empty() {
        0
    } else {
        text_size("Ag", DESC_SIZE).1 + 4
    }
}

/// The x axis with as many ticks as fit `plot_w` pixels without labels crowding.
pub(crate) fn fit_x_axis(x_min: f64, x_max: f64, log: bool, pad: f64, plot_w: u32) -> Axis {
    let mut max_ticks = (plot_w / 90).clamp(2, 11) as usize;
    loop {
        let a = Axis::new(x_min, x_max, log, pad, max_ticks);
        let widest = widest_label(&a);
        let needed = (widest + 24) as usize * a.major.len();
        if needed <= plot_w as usize || max_ticks <= 2 {
            return a;
        }
        max_ticks -= 1;
    }
}

#[allow(clippy::too_many_arguments)]
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PanelData<'_>,
    g: &Geometry,
    xa: &Axis,
    ya: &Axis,
    show_x: bool,
    title_size: u32,
    bold_title: bool,
    bitmap: bool,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .margin_top(g.top)
        .margin_left(MARGIN_LEFT)
        .margin_right(MARGIN_RIGHT)
        .set_label_area_size(LabelAreaPosition::Left, g.left)
        .set_label_area_size(LabelAreaPosition::Bottom, g.bottom)
        .build_cartesian_2d(xa.clone(), ya.clone())
        .map_err(s)?;
    let x_fmt = |v: &f64| {
        if show_x {
            xa.label(*v)
        } else {
            String::new()
        }
    };
    let y_fmt = |v: &f64| ya.label(*v);
    chart
        .configure_mesh()
        .x_desc(if show_x { p.spec.x_label.as_str() } else { "" })
        .y_desc(p.spec.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FAMILY, TICK_SIZE))
        .axis_desc_style((FAMILY, DESC_SIZE))
        .bold_line_style(RGBColor(210, 210, 210))
        .light_line_style(RGBColor(236, 236, 236))
        .max_light_lines(9)
        .set_tick_mark_size(LabelAreaPosition::Left, 5)
        .set_tick_mark_size(LabelAreaPosition::Bottom, if show_x { 5 } else { 0 })
        .draw()
        .map_err(s)?;
    let plot = chart.plotting_area().strip_coord_spec();
    for ser in &p.series {
        for seg in &ser.segments {
            let lined = ser.style != SeriesStyle::Markers;
            if lined && seg.len() >= 2 {
                draw_polyline(&chart, &plot, seg, ser.colour, bitmap).map_err(s)?;
            }
            if !lined || ser.style == SeriesStyle::LineMarkers || seg.len() == 1 {
                let r = if lined && ser.style == SeriesStyle::Line {
                    2
                } else {
                    4
                };
                chart
                    .draw_series(seg.iter().map(|&q| Circle::new(q, r, ser.colour.filled())))
                    .map_err(s)?;
            }
        }
    }
    // Frame round the plot area.
    let (w, h) = plot.dim_in_pixel();
    plot.draw(&Rectangle::new(
        [(0, 0), (w as i32 - 1, h as i32 - 1)],
        BLACK.stroke_width(1),
    ))
    .map_err(s)?;
    draw_legend(&plot, &p.series, g.legend).map_err(s)?;
    // Title centred over the plot area.
    let x = (MARGIN_LEFT + g.left + g.plot_w / 2) as i32;
    centred_text(
        area,
        &p.spec.title,
        title_size,
        bold_title,
        (x, g.top as i32 / 2 + 2),
    )?;
    Ok(())
}

/// Draws a 2 px wide line through `seg`.
///
/// On bitmaps plotters' wide lines leave holes and stray fragments where many short
/// segments zigzag (a long time series), so the line is drawn as four 1 px lines, offset
/// by one pixel, through the points mapped to pixels with repeated pixels dropped.
fn draw_polyline<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    plot: &DrawingArea<DB, Shift>,
    seg: &[(f64, f64)],
    colour: RGBColor,
    bitmap: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let base = chart.plotting_area().get_base_pixel();
    let mut px: Vec<(i32, i32)> = Vec::with_capacity(seg.len().min(8192));
    for q in seg {
        let (x, y) = chart.backend_coord(q);
        let p = (x - base.0, y - base.1);
        if px.last() != Some(&p) {
            px.push(p);
        }
    }
    if bitmap {
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let shifted: Vec<(i32, i32)> = px.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
            plot.draw(&PathElement::new(shifted, colour.stroke_width(1)))?;
        }
    } else {
        plot.draw(&PathElement::new(px, colour.stroke_width(2)))?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

const LEGEND_ROW: i32 = 22;
const LEGEND_SAMPLE: i32 = 28;
const LEGEND_PAD: i32 = 8;
const LEGEND_INSET: i32 = 10;

/// Legend box size \[px\], or `None` if no series is named.
fn legend_size(series: &[Prepared]) -> Option<(i32, i32)> {
    let named: Vec<&Prepared> = series.iter().filter(|s| !s.name.is_empty()).collect();
    let text_w = named
        .iter()
        .map(|e| text_size(&e.name, TICK_SIZE).0 as i32)
        .max()?;
    Some((
        LEGEND_PAD + LEGEND_SAMPLE + 8 + text_w + LEGEND_PAD,
        LEGEND_PAD + LEGEND_ROW * named.len() as i32 + LEGEND_PAD / 2,
    ))
}

/// Top-left corners of the legend box in the four candidate places, in plot-area pixels:
/// upper right, upper left, lower right, lower left.
fn legend_corners((w, h): (i32, i32), (bw, bh): (i32, i32)) -> [(i32, i32); 4] {
    [
        (w - LEGEND_INSET - bw, LEGEND_INSET),
        (LEGEND_INSET, LEGEND_INSET),
        (w - LEGEND_INSET - bw, h - LEGEND_INSET - bh),
        (LEGEND_INSET, h - LEGEND_INSET - bh),
    ]
}

/// How many points (and line crossings, sampled) each legend place would hide.
fn corner_hits(
    series: &[Prepared],
    xa: &Axis,
    ya: &Axis,
    frame: (i32, i32),
    size: (i32, i32),
) -> [usize; 4] {
    let corners = legend_corners(frame, size);
    let (w, h) = (f64::from(frame.0), f64::from(frame.1));
    let to_px = |&(x, y): &(f64, f64)| {
        (
            (x - xa.lo) / (xa.hi - xa.lo) * w,
            (ya.hi - y) / (ya.hi - ya.lo) * h,
        )
    };
    let mut hits = [0usize; 4];
    for s in series {
        for seg in &s.segments {
            // Points, plus midpoints of long segments so that lines count too.
            let mut prev: Option<(f64, f64)> = None;
            for q in seg {
                let p = to_px(q);
                let mut probes = vec![p];
                if let (Some(a), true) = (prev, s.style != SeriesStyle::Markers) {
                    let n = ((p.0 - a.0).hypot(p.1 - a.1) / 6.0) as usize;
                    probes.extend((1..n.min(200)).map(|k| {
                        let t = k as f64 / n as f64;
                        (a.0 + t * (p.0 - a.0), a.1 + t * (p.1 - a.1))
                    }));
                }
                for (px, py) in probes {
                    for (k, &(cx, cy)) in corners.iter().enumerate() {
                        let (cx, cy) = (f64::from(cx), f64::from(cy));
                        if px >= cx - 3.0
                            && px <= cx + f64::from(size.0) + 3.0
                            && py >= cy - 3.0
                            && py <= cy + f64::from(size.1) + 3.0
                        {
                            hits[k] += 1;
                        }
                    }
                }
                prev = Some(p);
            }
        }
    }
    hits
}

/// Draws the legend in corner `corner` (see [`legend_corners`]) of the plot area.
fn draw_legend<DB: DrawingBackend>(
    plot: &DrawingArea<DB, Shift>,
    series: &[Prepared],
    corner: usize,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let Some(size) = legend_size(series) else {
        return Ok(());
    };
    let (w, h) = plot.dim_in_pixel();
    let (x0, y0) = legend_corners((w as i32, h as i32), size)[corner.min(3)];
    let (box_w, box_h) = size;
    plot.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        WHITE.mix(0.9).filled(),
    ))?;
    plot.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        RGBColor(150, 150, 150).stroke_width(1),
    ))?;
    let font = (FAMILY, TICK_SIZE)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let named = series.iter().filter(|s| !s.name.is_empty());
    for (i, e) in named.enumerate() {
        let cy = y0 + LEGEND_PAD + LEGEND_ROW * i as i32 + LEGEND_ROW / 2 - 2;
        let sx = x0 + LEGEND_PAD;
        if e.style != SeriesStyle::Markers {
            for dy in [0, 1] {
                plot.draw(&PathElement::new(
                    vec![(sx, cy + dy), (sx + LEGEND_SAMPLE, cy + dy)],
                    e.colour.stroke_width(1),
                ))?;
            }
        }
        if e.style != SeriesStyle::Line {
            plot.draw(&Circle::new(
                (sx + LEGEND_SAMPLE / 2, cy),
                4,
                e.colour.filled(),
            ))?;
        }
        plot.draw_text(&e.name, &font, (sx + LEGEND_SAMPLE + 8, cy))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::Png;
    use crate::report::PALETTE;

    fn sine(n: usize, f: f64, a: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.1).collect();
        let y = t.iter().map(|t| 8.0 + a * (f * t).sin()).collect();
        (t, y)
    }

    #[test]
    fn time_series_png_has_both_series_colours_and_text() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ts.png");
        let (t, truth) = sine(600, 0.3, 2.0);
        let (_, est) = sine(600, 0.31, 1.8);
        let spec = PlotSpec::new("Rotor-effective wind speed", "Time [s]", "Wind speed [m/s]");
        line_plot(
            &path,
            &spec,
            &[
                Series::new("truth", t.clone(), truth).with_colour(0),
                Series::new("estimate", t, est),
            ],
        )
        .unwrap();
        let png = Png::read(&path);
        assert_eq!(png.img.dimensions(), (1000, 600));
        // Anti-aliased text gives many grey levels; an empty canvas would have 1 colour.
        assert!(png.distinct_colours() > 50, "{}", png.distinct_colours());
        assert!(
            png.count(PALETTE[1]) > 500,
            "estimate line drawn in palette 1"
        );
        assert!(png.ink() > 0.02 && png.ink() < 0.5, "ink {}", png.ink());
    }

    #[test]
    fn legend_avoids_the_data() {
        // Data only in the upper right quarter: the legend goes upper left (corner 1).
        let x: Vec<f64> = (0..100).map(|k| 50.0 + 0.5 * f64::from(k)).collect();
        let y: Vec<f64> = x.iter().map(|_| 9.0).collect();
        let s =
            vec![prepare(Path::new("a.png"), &Series::new("a", x, y), 0, false, false).unwrap()];
        let xa = Axis::new(0.0, 100.0, false, 0.0, 5);
        let ya = Axis::new(0.0, 10.0, false, 0.0, 5);
        let size = legend_size(&s).unwrap();
        let hits = corner_hits(&s, &xa, &ya, (800, 400), size);
        assert!(hits[0] > 0, "{hits:?}");
        assert_eq!(hits[1..], [0, 0, 0]);
    }

    #[test]
    fn log_log_spectrum_skips_non_positive_values() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("psd.png");
        let f: Vec<f64> = (0..400).map(|k| k as f64 * 0.01).collect(); // starts at 0 Hz
        let psd: Vec<f64> = f
            .iter()
            .map(|f| 1.0 / (1.0 + (f / 0.1f64).powi(2)))
            .collect();
        let mut spec = PlotSpec::new("Spectrum", "Frequency [Hz]", "PSD [(m/s)²/Hz]");
        spec.log_x = true;
        spec.log_y = true;
        let mut with_negative = psd.clone();
        with_negative[10] = -1.0;
        line_plot(
            &path,
            &spec,
            &[
                Series::new("model", f.clone(), psd),
                Series::new("noisy", f.clone(), with_negative),
            ],
        )
        .unwrap();
        let png = Png::read(&path);
        assert!(png.count(PALETTE[2]) > 300);

        let e = line_plot(
            &path,
            &spec,
            &[Series::new("all zero", f.clone(), vec![0.0; f.len()])],
        )
        .unwrap_err();
        assert!(matches!(e, ReportError::NoPlottablePoint { .. }), "{e}");
        assert!(e.to_string().contains("\"all zero\""), "{e}");
    }

    #[test]
    fn skipped_points_break_the_line() {
        let s = Series::new(
            "g",
            vec![1.0, 2.0, 3.0, 4.0, 5.0],
            vec![1.0, 2.0, -1.0, 4.0, 5.0],
        );
        let p = prepare(Path::new("a.png"), &s, 0, false, true).unwrap();
        assert_eq!(p.segments.len(), 2);
        assert_eq!(
            p.segments[1],
            vec![(4.0, 4f64.log10()), (5.0, 5f64.log10())]
        );
        let lin = prepare(Path::new("a.png"), &s, 0, false, false).unwrap();
        assert_eq!(lin.segments.len(), 1);
    }

    #[test]
    fn semilog_markers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sv.png");
        let k: Vec<f64> = (1..=20).map(f64::from).collect();
        let sv: Vec<f64> = k.iter().map(|k| 10f64.powf(2.0 - 0.4 * k)).collect();
        let mut spec = PlotSpec::new("Hankel singular values", "Index [-]", "σ [-]");
        spec.log_y = true;
        line_plot(
            &path,
            &spec,
            &[Series::new("σ", k, sv).with_style(SeriesStyle::Markers)],
        )
        .unwrap();
        let png = Png::read(&path);
        // 20 filled circles of radius 4 px (~45 px each) plus the legend marker.
        let n = png.count(PALETTE[1]);
        assert!(n > 20 * 30, "{n}");
    }

    #[test]
    fn bad_series_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        let spec = PlotSpec::new("t", "x [-]", "y [-]");
        let e = line_plot(&path, &spec, &[Series::new("thrust", vec![], vec![])]).unwrap_err();
        assert!(matches!(e, ReportError::EmptySeries { .. }), "{e}");
        assert!(e.to_string().contains("\"thrust\"") && e.to_string().contains("bad.png"));
        let e = line_plot(
            &path,
            &spec,
            &[Series::new("wind", vec![1.0, 2.0], vec![1.0])],
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                ReportError::LengthMismatch {
                    x_len: 2,
                    y_len: 1,
                    ..
                }
            ),
            "{e}"
        );
        let e = line_plot(&path, &spec, &[]).unwrap_err();
        assert!(matches!(e, ReportError::NothingToPlot { .. }), "{e}");
        let e = line_plot(
            &path,
            &spec,
            &[Series::new(
                "gap",
                vec![0.0, 1.0],
                vec![f64::NAN, f64::INFINITY],
            )],
        )
        .unwrap_err();
        assert!(matches!(e, ReportError::NoPlottablePoint { .. }), "{e}");
        assert!(!path.exists(), "nothing written on error");
    }

    #[test]
    fn unwritable_path_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-dir").join("x.png");
        let spec = PlotSpec::new("t", "x [-]", "y [-]");
        let e = line_plot(
            &path,
            &spec,
            &[Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0])],
        )
        .unwrap_err();
        assert!(matches!(e, ReportError::Draw { .. }), "{e}");
        assert!(e.to_string().contains("missing-dir"), "{e}");
    }

    #[test]
    fn stacked_panels_share_width_and_add_heights() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("stack.png");
        let (t, wind) = sine(3000, 0.2, 1.5);
        let thrust: Vec<f64> = wind.iter().map(|v| 0.3 * v * v).collect();
        let mut top = PlotSpec::new("Thrust", "Time [s]", "Thrust [kN]");
        top.height = 320;
        let mut bottom = PlotSpec::new("Wind", "Time [s]", "Wind speed [m/s]");
        bottom.height = 320;
        stacked_plots(
            &path,
            "Estimation from tower deflection",
            &[
                (
                    top.clone(),
                    vec![Series::new("thrust", t.clone(), thrust).with_colour(3)],
                ),
                (
                    bottom,
                    vec![Series::new("wind", t.clone(), wind).with_colour(4)],
                ),
            ],
        )
        .unwrap();
        let png = Png::read(&path);
        assert_eq!(png.img.dimensions(), (1000, 640 + TITLE_BAND));
        assert!(png.count(PALETTE[3]) > 500 && png.count(PALETTE[4]) > 500);
        // The thrust panel's line stays in the top panel, the wind's in the bottom one.
        let rows_with = |c: (u8, u8, u8)| -> (u32, u32) {
            let ys: Vec<u32> = png
                .img
                .enumerate_pixels()
                .filter(|(_, _, p)| p.0 == [c.0, c.1, c.2])
                .map(|(_, y, _)| y)
                .collect();
            (*ys.iter().min().unwrap(), *ys.iter().max().unwrap())
        };
        let split = TITLE_BAND + 320;
        assert!(rows_with(PALETTE[3]).1 < split);
        assert!(rows_with(PALETTE[4]).0 > split);

        let mut log_top = top;
        log_top.log_x = true;
        let e = stacked_plots(
            &path,
            "",
            &[
                (
                    PlotSpec::default(),
                    vec![Series::new("a", vec![1.0, 2.0], vec![1.0, 2.0])],
                ),
                (
                    log_top,
                    vec![Series::new("b", vec![1.0, 2.0], vec![1.0, 2.0])],
                ),
            ],
        )
        .unwrap_err();
        assert!(
            matches!(e, ReportError::PanelMismatch { panel: 1, .. }),
            "{e}"
        );
    }

    #[test]
    fn svg_output_names_the_font_family_and_escapes_text() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.svg");
        let spec = PlotSpec::new("Ct <λ> & β", "λ [-]", "Ct [-]");
        line_plot(
            &path,
            &spec,
            &[Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0])],
        )
        .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..40]);
        assert!(text.contains("sans-serif"));
        assert!(text.contains("Ct &lt;λ&gt; &amp; β"));
    }
}
