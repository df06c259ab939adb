//! The one error type of the report toolkit.

use std::path::PathBuf;

/// Why a figure or a report could not be written. Every variant names the output file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The output file's extension is not one this toolkit writes.
    #[error("{}: unsupported output format (use .png or .svg)", path.display())]
    UnsupportedFormat {
        /// Output file.
        path: PathBuf,
    },
    /// The requested image size is outside the accepted range.
    #[error("{}: image size {width}x{height} px is outside 200x150 ..= 8000x8000 px", path.display())]
    InvalidSize {
        /// Output file.
        path: PathBuf,
        /// Requested width \[px\].
        width: u32,
        /// Requested height \[px\].
        height: u32,
    },
    /// A plot was asked for with no series (or a stacked plot with no panels).
    #[error("{}: nothing to plot ({what})", path.display())]
    NothingToPlot {
        /// Output file.
        path: PathBuf,
        /// What was empty.
        what: String,
    },
    /// A series has no points at all.
    #[error("{}: series \"{series}\" is empty", path.display())]
    EmptySeries {
        /// Output file.
        path: PathBuf,
        /// Name of the series.
        series: String,
    },
    /// A series' `x` and `y` differ in length.
    #[error("{}: series \"{series}\" has {x_len} x values but {y_len} y values", path.display())]
    LengthMismatch {
        /// Output file.
        path: PathBuf,
        /// Name of the series.
        series: String,
        /// Number of x values.
        x_len: usize,
        /// Number of y values.
        y_len: usize,
    },
    /// Every point of a series was skipped (non-finite, or non-positive on a log axis).
    #[error("{}: series \"{series}\" has no plottable point ({reason})", path.display())]
    NoPlottablePoint {
        /// Output file.
        path: PathBuf,
        /// Name of the series.
        series: String,
        /// Why the points were skipped.
        reason: String,
    },
    /// The panels of a stacked plot disagree on something they must share.
    #[error("{}: panel {panel}: {message}", path.display())]
    PanelMismatch {
        /// Output file.
        path: PathBuf,
        /// Index of the offending panel (0 = top).
        panel: usize,
        /// What disagrees.
        message: String,
    },
    /// The grid or values of a heat map are malformed.
    #[error("{}: heat map {field}: {message}", path.display())]
    BadGrid {
        /// Output file.
        path: PathBuf,
        /// `x`, `y`, `z` or `z_range`.
        field: String,
        /// What is wrong, with the offending index or value.
        message: String,
    },
    /// A report table row has the wrong number of cells.
    #[error(
        "{}: section \"{section}\", table {table}, row {row}: {found} cells, but the header has {expected}",
        path.display()
    )]
    TableShape {
        /// Output file.
        path: PathBuf,
        /// Heading of the section holding the table.
        section: String,
        /// Index of the table within the section (0-based).
        table: usize,
        /// Index of the row within the table (0-based, header not counted).
        row: usize,
        /// Number of header cells.
        expected: usize,
        /// Number of cells in the row.
        found: usize,
    },
    /// A report figure is not a relative path to an existing file.
    #[error("{}: section \"{section}\", figure {}: {message}", path.display(), figure.display())]
    BadFigure {
        /// Output file.
        path: PathBuf,
        /// Heading of the section holding the figure.
        section: String,
        /// The figure's path as given.
        figure: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The embedded font could not be loaded (should not happen: it is compiled in).
    #[error("{}: embedded font could not be registered", path.display())]
    Font {
        /// Output file.
        path: PathBuf,
    },
    /// The plotting library failed while drawing or encoding.
    #[error("{}: drawing failed: {message}", path.display())]
    Draw {
        /// Output file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// Writing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// Output file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
}
