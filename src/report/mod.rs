//! Figures and reports for people to read: `towerwse calibrate` writes an identification
//! report and an inverter error map with them, `towerwse demo` reproduces the paper's
//! figures (estimate vs truth, correlation over the rotor plane, spectra).
//!
//! * [`line_plot`]: curves on linear or log axes (time series, log-log spectra, semilog
//!   singular values with [`SeriesStyle::Markers`]);
//! * [`stacked_plots`]: panels sharing one `x` axis (thrust above wind);
//! * [`heatmap`]: a colour map over a grid with a colour bar and circle outlines
//!   (the rotor disc); NaN cells are grey;
//! * [`Report`]: headings, paragraphs, tables and figures, written as Markdown or as one
//!   self-contained HTML file that references the figures relatively.
//!
//! The format follows the file extension: `.png` (rendered with DejaVu Sans compiled into
//! the binary, so no system font is needed) or `.svg`. Every error names the output file.
//! Non-finite points, and non-positive ones on a log axis, are skipped (see [`plots`]).

mod axis;
mod colour;
mod document;
mod error;
mod font;
mod heatmap;
mod html;
mod markdown;
pub mod plots;
mod render;

pub use colour::{Colormap, PALETTE};
pub use document::{Figure, Report, Section, Table};
pub use error::ReportError;
pub use heatmap::{heatmap, HeatmapSpec};
pub use plots::{line_plot, stacked_plots, PlotSpec, Series, SeriesStyle};

#[cfg(test)]
mod test_support;
