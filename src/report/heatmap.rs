//! Heat maps over a rectangular grid, with a colour bar and circle outlines.
//!
//! `x[i]`, `y[j]` are cell *centres*; cell edges are the midpoints between neighbours,
//! and the outer edges lie half a spacing beyond the first and last centres. `z[j][i]` is
//! the value at `(x[i], y[j])`, i.e. rows run over `y`. Non-finite values are drawn grey.
//! Colours map `z` linearly over the colour-bar range: `z_range` if given, otherwise the
//! finite `z` values' range (symmetric about zero for [`Colormap::Diverging`]); values
//! outside the range take the end colours.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::Axis;
use super::colour::{Colormap, MISSING};
use super::error::ReportError;
use super::font::FAMILY;
use super::plots::{desc_height, fit_x_axis, MARGIN_LEFT, TICK_GAP, TITLE_BAND};
use super::render::{
    centred_text, check_target, render, text_size, Painter, DESC_SIZE, TICK_SIZE, TITLE_SIZE,
};

/// Titles, colours and size of a heat map.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapSpec {
    /// Title above the map (empty: none).
    pub title: String,
    /// Horizontal axis description with unit, e.g. `"y (lateral) [m]"`.
    pub x_label: String,
    /// Vertical axis description with unit, e.g. `"z (height) [m]"`.
    pub y_label: String,
    /// Colour bar description with unit, e.g. `"Correlation [-]"`.
    pub colorbar_label: String,
    /// Colour map.
    pub colormap: Colormap,
    /// Colour bar range `(low, high)` in the unit of `z`; `None`: from the data.
    pub z_range: Option<(f64, f64)>,
    /// Same scale on both axes, so that a circle looks round (the rotor disc).
    pub equal_aspect: bool,
    /// Image width \[px\].
    pub width: u32,
    /// Image height \[px\].
    pub height: u32,
}

impl Default for HeatmapSpec {
    fn default() -> Self {
        HeatmapSpec {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            colorbar_label: String::new(),
            colormap: Colormap::Viridis,
            z_range: None,
            equal_aspect: false,
            width: 900,
            height: 700,
        }
    }
}

/// Writes a heat map of `z` (rows over `y`) to `path` (`.png` or `.svg`), with outlines
/// of the circles `(centre x, centre y, radius)` in the units of `x` and `y`.
pub fn heatmap(
    path: &Path,
    spec: &HeatmapSpec,
    x: &[f64],
    y: &[f64],
    z: &[Vec<f64>],
    circles: &[(f64, f64, f64)],
) -> Result<(), ReportError> {
    check_target(path, (spec.width, spec.height))?;
    let bad = |field: &str, message: String| ReportError::BadGrid {
        path: path.to_path_buf(),
        field: field.into(),
        message,
    };
    let x_edges = edges(x).map_err(|m| bad("x", m))?;
    let y_edges = edges(y).map_err(|m| bad("y", m))?;
    if z.len() != y.len() {
        return Err(bad(
            "z",
            format!("has {} rows but y has {} values", z.len(), y.len()),
        ));
    }
    if let Some((j, row)) = z.iter().enumerate().find(|(_, r)| r.len() != x.len()) {
        return Err(bad(
            "z",
            format!("row {j} has {} values but x has {}", row.len(), x.len()),
        ));
    }
    let finite = z.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (z_lo, z_hi) = match spec.z_range {
        Some((a, b)) => {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(bad(
                    "z_range",
                    format!("({a}, {b}) is not a finite increasing range"),
                ));
            }
            (a, b)
        }
        None if lo > hi => return Err(bad("z", "has no finite value".into())),
        None if spec.colormap == Colormap::Diverging => {
            let m = lo.abs().max(hi.abs());
            if m > 0.0 {
                (-m, m)
            } else {
                (-1.0, 1.0)
            }
        }
        None if lo == hi => (
            lo - (lo.abs() * 0.1).max(1.0),
            hi + (hi.abs() * 0.1).max(1.0),
        ),
        None => (lo, hi),
    };
    if let Some((k, c)) = circles
        .iter()
        .enumerate()
        .find(|(_, c)| !(c.0.is_finite() && c.1.is_finite() && c.2.is_finite() && c.2 > 0.0))
    {
        return Err(bad(
            "circles",
            format!("circle {k} {c:?} needs a finite centre and a positive radius"),
        ));
    }
    let painter = HeatPainter {
        spec,
        x_edges,
        y_edges,
        z,
        z_range: (z_lo, z_hi),
        circles,
    };
    render(path, (spec.width, spec.height), &painter)
}

/// Cell edges from strictly increasing, finite centres (at least two).
fn edges(c: &[f64]) -> Result<Vec<f64>, String> {
    if c.len() < 2 {
        return Err(format!("needs at least 2 grid points, has {}", c.len()));
    }
    if let Some(i) = c.iter().position(|v| !v.is_finite()) {
        return Err(format!("value {i} is {}", c[i]));
    }
    if let Some(i) = c.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!(
            "must increase strictly, but value {} ({}) follows {}",
            i + 1,
            c[i + 1],
            c[i]
        ));
    }
    let n = c.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    Ok(e)
}

struct HeatPainter<'a> {
    spec: &'a HeatmapSpec,
    x_edges: Vec<f64>,
    y_edges: Vec<f64>,
    z: &'a [Vec<f64>],
    z_range: (f64, f64),
    circles: &'a [(f64, f64, f64)],
}

/// Colour bar width \[px\] and its gap from the map \[px\].
const BAR_W: u32 = 24;
const BAR_GAP: u32 = 26;
const MARGIN_RIGHT: u32 = 16;

/// Where the parts of a heat map go [px], and its axes.
struct Layout {
    /// Height of the title band.
    top: u32,
    /// Height of the x axis' labels.
    bottom: u32,
    /// Width of the y axis' labels.
    left: u32,
    /// Width of the colour bar's labels.
    bar_label_w: u32,
    /// The map's size.
    plot_w: u32,
    plot_h: u32,
    /// Padding that keeps an equal aspect ratio.
    pad_x: u32,
    pad_y: u32,
    /// The axes: x, y and the colour bar's.
    xa: Axis,
    ya: Axis,
    za: Axis,
}

impl HeatPainter<'_> {
    /// The layout on a canvas of `width` × `height` [px].
    fn layout(&self, width: u32, height: u32) -> Layout {
        let spec = self.spec;
        let (x_lo, x_hi) = (self.x_edges[0], self.x_edges[self.x_edges.len() - 1]);
        let (y_lo, y_hi) = (self.y_edges[0], self.y_edges[self.y_edges.len() - 1]);
        let top = if spec.title.is_empty() {
            16
        } else {
            TITLE_BAND
        };
        let bottom = text_size("0", TICK_SIZE).1 + 12 + desc_height(&spec.x_label) + 12;
        let mut plot_h = height.saturating_sub(top + bottom + 8).max(40);
        let ticks_for = |h: u32| (h / 60).clamp(2, 9) as usize;
        let za = Axis::new(
            self.z_range.0,
            self.z_range.1,
            false,
            0.0,
            ticks_for(plot_h),
        );
        let widest = |a: &Axis| {
            a.labels()
                .iter()
                .map(|l| text_size(l, TICK_SIZE).0)
                .max()
                .unwrap_or(0)
        };
        let bar_label_w = TICK_GAP + widest(&za) + 10 + desc_height(&spec.colorbar_label) + 6;
        let strip_w = BAR_GAP + BAR_W + bar_label_w;
        let ya0 = Axis::new(y_lo, y_hi, false, 0.0, ticks_for(plot_h));
        let left = desc_height(&spec.y_label) + 10 + widest(&ya0) + TICK_GAP;
        let mut plot_w = width
            .saturating_sub(MARGIN_LEFT + left + strip_w + MARGIN_RIGHT)
            .max(40);
        let (mut pad_x, mut pad_y) = (0, 0);
        if spec.equal_aspect {
            let aspect = (y_hi - y_lo) / (x_hi - x_lo);
            let want_h = (f64::from(plot_w) * aspect).round() as u32;
            if want_h < plot_h {
                pad_y = (plot_h - want_h) / 2;
                plot_h = want_h.max(40);
            } else {
                let want_w = (f64::from(plot_h) / aspect).round() as u32;
                pad_x = (plot_w.saturating_sub(want_w)) / 2;
                plot_w = want_w.clamp(40, plot_w);
            }
        }
        Layout {
            top,
            bottom,
            left,
            bar_label_w,
            plot_w,
            plot_h,
            pad_x,
            pad_y,
            xa: fit_x_axis(x_lo, x_hi, false, 0.0, plot_w),
            ya: Axis::new(y_lo, y_hi, false, 0.0, ticks_for(plot_h)),
            za: Axis::new(
                self.z_range.0,
                self.z_range.1,
                false,
                0.0,
                ticks_for(plot_h),
            ),
        }
    }

    /// The colour of the value `v` (grey if it is not finite).
    fn colour(&self, v: f64) -> RGBColor {
        let (z_lo, z_hi) = self.z_range;
        if v.is_finite() {
            self.spec.colormap.at((v - z_lo) / (z_hi - z_lo))
        } else {
            MISSING
        }
    }

    /// The map: its cells, the circles over them and the axes, on `main`.
    fn draw_map<DB: DrawingBackend>(
        &self,
        main: &DrawingArea<DB, Shift>,
        l: &Layout,
    ) -> Result<(), String> {
        let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let spec = self.spec;
        let (x_lo, x_hi) = (self.x_edges[0], self.x_edges[self.x_edges.len() - 1]);
        let (y_lo, y_hi) = (self.y_edges[0], self.y_edges[self.y_edges.len() - 1]);
        let mut chart = ChartBuilder::on(main)
            .margin_left(MARGIN_LEFT)
            .set_label_area_size(LabelAreaPosition::Left, l.left)
            .set_label_area_size(LabelAreaPosition::Bottom, l.bottom)
            .build_cartesian_2d(l.xa.clone(), l.ya.clone())
            .map_err(s)?;
        let x_fmt = |v: &f64| l.xa.label(*v);
        let y_fmt = |v: &f64| l.ya.label(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(spec.x_label.as_str())
            .y_desc(spec.y_label.as_str())
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((FAMILY, TICK_SIZE))
            .axis_desc_style((FAMILY, DESC_SIZE))
            .set_all_tick_mark_size(5)
            .draw()
            .map_err(s)?;
        let cells = self.z.iter().enumerate().flat_map(|(j, row)| {
            row.iter().enumerate().map(move |(i, &v)| {
                Rectangle::new(
                    [
                        (self.x_edges[i], self.y_edges[j]),
                        (self.x_edges[i + 1], self.y_edges[j + 1]),
                    ],
                    self.colour(v).filled(),
                )
            })
        });
        chart.draw_series(cells).map_err(s)?;
        for &(cx, cy, r) in self.circles {
            for seg in circle_segments(cx, cy, r, (x_lo, x_hi), (y_lo, y_hi)) {
                chart
                    .draw_series(LineSeries::new(seg.iter().copied(), BLACK.stroke_width(4)))
                    .map_err(s)?;
                chart
                    .draw_series(LineSeries::new(seg, WHITE.stroke_width(2)))
                    .map_err(s)?;
            }
        }
        let plot = chart.plotting_area().strip_coord_spec();
        let (w, h) = plot.dim_in_pixel();
        plot.draw(&Rectangle::new(
            [(0, 0), (w as i32 - 1, h as i32 - 1)],
            BLACK.stroke_width(1),
        ))
        .map_err(s)?;
        Ok(())
    }

    /// The colour bar on `bar`: a column of thin bands, labelled on the right.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        bar: &DrawingArea<DB, Shift>,
        l: &Layout,
    ) -> Result<(), String> {
        let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let za = &l.za;
        let mut cb = ChartBuilder::on(bar)
            .set_label_area_size(LabelAreaPosition::Right, l.bar_label_w)
            .set_label_area_size(LabelAreaPosition::Bottom, l.bottom)
            .build_cartesian_2d(0.0..1.0, za.clone())
            .map_err(s)?;
        let z_fmt = |v: &f64| za.label(*v);
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.spec.colorbar_label.as_str())
            .y_label_formatter(&z_fmt)
            .label_style((FAMILY, TICK_SIZE))
            .axis_desc_style((FAMILY, DESC_SIZE))
            .set_all_tick_mark_size(5)
            .draw()
            .map_err(s)?;
        let bands = l.plot_h.max(2) as usize;
        let step = (za.hi - za.lo) / bands as f64;
        cb.draw_series((0..bands).map(|k| {
            let a = za.lo + step * k as f64;
            let mid = a + 0.5 * step;
            Rectangle::new([(0.0, a), (1.0, a + step)], self.colour(mid).filled())
        }))
        .map_err(s)?;
        let bar_plot = cb.plotting_area().strip_coord_spec();
        let (w, h) = bar_plot.dim_in_pixel();
        bar_plot
            .draw(&Rectangle::new(
                [(0, 0), (w as i32 - 1, h as i32 - 1)],
                BLACK.stroke_width(1),
            ))
            .map_err(s)?;
        Ok(())
    }
}

impl Painter for HeatPainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _bitmap: bool,
    ) -> Result<(), String> {
        let (width, height) = root.dim_in_pixel();
        let l = self.layout(width, height);
        let y0 = l.top + l.pad_y;
        let main = root.clone().shrink(
            (l.pad_x, y0),
            (MARGIN_LEFT + l.left + l.plot_w, l.plot_h + l.bottom),
        );
        let bar = root.clone().shrink(
            (l.pad_x + MARGIN_LEFT + l.left + l.plot_w + BAR_GAP, y0),
            (BAR_W + l.bar_label_w, l.plot_h + l.bottom),
        );
        self.draw_map(&main, &l)?;
        self.draw_colour_bar(&bar, &l)?;
        let cx = (l.pad_x + MARGIN_LEFT + l.left + l.plot_w / 2) as i32;
        centred_text(
            root,
            &self.spec.title,
            TITLE_SIZE,
            true,
            (cx, TITLE_BAND as i32 / 2 + 4),
        )?;
        Ok(())
    }
}

/// A circle as polylines (720 segments), cut where it leaves the box.
fn circle_segments(
    cx: f64,
    cy: f64,
    r: f64,
    (x_lo, x_hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    const N: usize = 720;
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for k in 0..=N {
        let t = std::f64::consts::TAU * k as f64 / N as f64;
        let p = (cx + r * t.cos(), cy + r * t.sin());
        if p.0 >= x_lo && p.0 <= x_hi && p.1 >= y_lo && p.1 <= y_hi {
            cur.push(p);
        } else if cur.len() > 1 {
            out.push(std::mem::take(&mut cur));
        } else {
            cur.clear();
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_midpoints_and_half_spacings() {
        let e = edges(&[0.0, 1.0, 3.0]).unwrap();
        assert_eq!(e, vec![-0.5, 0.5, 2.0, 4.0]);
        assert!(edges(&[0.0]).is_err());
        let m = edges(&[0.0, 2.0, 1.0]).unwrap_err();
        assert!(m.contains("value 2"), "{m}");
        assert!(edges(&[0.0, f64::NAN]).is_err());
    }

    #[test]
    fn circle_is_cut_at_the_box() {
        // Whole circle inside: one closed polyline.
        let inside = circle_segments(0.0, 0.0, 1.0, (-2.0, 2.0), (-2.0, 2.0));
        assert_eq!(inside.len(), 1);
        assert_eq!(inside[0].len(), 721);
        // Box cuts off the right half: the remaining points all have x <= 0.
        let half = circle_segments(0.0, 0.0, 1.0, (-2.0, 0.0), (-2.0, 2.0));
        assert!(!half.is_empty());
        assert!(half.iter().flatten().all(|p| p.0 <= 0.0));
    }
}

#[cfg(test)]
mod png_tests {
    use super::*;
    use crate::report::test_support::Png;

    fn grid(n: usize, half: f64) -> Vec<f64> {
        (0..n)
            .map(|i| -half + 2.0 * half * i as f64 / (n - 1) as f64)
            .collect()
    }

    #[test]
    fn heatmap_with_nan_cells_draws_them_grey() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("corr.png");
        let y = grid(21, 70.0);
        let z_c = grid(21, 70.0);
        let mut z: Vec<Vec<f64>> = z_c
            .iter()
            .map(|zz| {
                y.iter()
                    .map(|yy| (-(yy * yy + zz * zz) / 3000.0).exp())
                    .collect()
            })
            .collect();
        let spec = HeatmapSpec {
            title: "Correlation with the rotor-effective wind".into(),
            x_label: "y [m]".into(),
            y_label: "z − hub height [m]".into(),
            colorbar_label: "Correlation [-]".into(),
            colormap: Colormap::Diverging,
            equal_aspect: true,
            ..HeatmapSpec::default()
        };
        heatmap(&path, &spec, &y, &z_c, &z, &[(0.0, 0.0, 63.0)]).unwrap();
        let clean = Png::read(&path);
        assert!(clean.distinct_colours() > 100);
        let grey = (MISSING.0, MISSING.1, MISSING.2);
        assert!(clean.count(grey) < 100, "{}", clean.count(grey));
        // A 3 x 3 block of NaN cells: each cell is about 25 px square.
        for row in z.iter_mut().take(3) {
            row[..3].fill(f64::NAN);
        }
        heatmap(&path, &spec, &y, &z_c, &z, &[(0.0, 0.0, 63.0)]).unwrap();
        let holes = Png::read(&path);
        assert!(holes.count(grey) > 2000, "{}", holes.count(grey));
    }

    #[test]
    fn heatmap_shapes_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("err.png");
        let spec = HeatmapSpec::default();
        let x = [1.0, 2.0, 3.0];
        let y = [0.0, 5.0];
        let e = heatmap(&path, &spec, &x, &y, &[vec![0.0; 3]], &[]).unwrap_err();
        assert!(e.to_string().contains("1 rows but y has 2"), "{e}");
        let e = heatmap(&path, &spec, &x, &y, &[vec![0.0; 3], vec![0.0; 2]], &[]).unwrap_err();
        assert!(e.to_string().contains("row 1 has 2 values"), "{e}");
        let e = heatmap(
            &path,
            &spec,
            &x,
            &y,
            &[vec![f64::NAN; 3], vec![f64::NAN; 3]],
            &[],
        )
        .unwrap_err();
        assert!(e.to_string().contains("no finite value"), "{e}");
        let e = heatmap(
            &path,
            &spec,
            &x,
            &y,
            &[vec![0.0; 3], vec![1.0; 3]],
            &[(0.0, 0.0, -1.0)],
        )
        .unwrap_err();
        assert!(e.to_string().contains("circle 0"), "{e}");
        let bad_range = HeatmapSpec {
            z_range: Some((1.0, 1.0)),
            ..HeatmapSpec::default()
        };
        let e = heatmap(
            &path,
            &bad_range,
            &x,
            &y,
            &[vec![0.0; 3], vec![1.0; 3]],
            &[],
        )
        .unwrap_err();
        assert!(matches!(e, ReportError::BadGrid { .. }) && e.to_string().contains("z_range"));
    }
}
