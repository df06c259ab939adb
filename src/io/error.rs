//! The error type of the readers and writers.

use std::path::PathBuf;

/// What can go wrong reading, writing or interpreting a data file.
///
/// Every variant names the file; where it applies, also the channel, the row
/// (0-based sample index, or 1-based line number for text files) and what was
/// expected against what was found.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Os {
        /// File concerned.
        path: PathBuf,
        /// Operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The extension does not name a supported format.
    #[error("{}: unsupported file type (expected {expected})", path.display())]
    UnknownFormat {
        /// File concerned.
        path: PathBuf,
        /// The supported extensions.
        expected: &'static str,
    },
    /// A binary file ends before a field it announces.
    #[error(
        "{}: file truncated reading {what} at byte {offset}: needs {needed} bytes, {available} left",
        path.display()
    )]
    Truncated {
        /// File concerned.
        path: PathBuf,
        /// The field being read.
        what: String,
        /// Byte offset of the field.
        offset: usize,
        /// Bytes the field needs.
        needed: usize,
        /// Bytes left in the file.
        available: usize,
    },
    /// A binary file is longer than its header says.
    #[error(
        "{}: {extra} bytes left over after the data (header announces {expected} bytes in all, file has {found})",
        path.display()
    )]
    TrailingBytes {
        /// File concerned.
        path: PathBuf,
        /// File length the header implies [bytes].
        expected: usize,
        /// Actual file length [bytes].
        found: usize,
        /// Difference [bytes].
        extra: usize,
    },
    /// A header field has a value the format does not allow.
    #[error("{}: header field {field}: expected {expected}, found {found}", path.display())]
    BadHeader {
        /// File concerned.
        path: PathBuf,
        /// Header field name.
        field: &'static str,
        /// What the format allows.
        expected: String,
        /// What the file holds.
        found: String,
    },
    /// A text value could not be parsed.
    #[error("{}: line {line}, column {column} ({channel}): cannot read {text:?} as a number", path.display())]
    BadNumber {
        /// File concerned.
        path: PathBuf,
        /// Line number, 1-based.
        line: usize,
        /// Column number, 1-based.
        column: usize,
        /// Channel (column) name.
        channel: String,
        /// The offending text.
        text: String,
    },
    /// A text row has the wrong number of values.
    #[error("{}: line {line}: expected {expected} values, found {found}", path.display())]
    RowLength {
        /// File concerned.
        path: PathBuf,
        /// Line number, 1-based.
        line: usize,
        /// Number of channels in the header.
        expected: usize,
        /// Number of values on the line.
        found: usize,
    },
    /// A text file's header is not what the format needs.
    #[error("{}: line {line}: {message}", path.display())]
    BadTextHeader {
        /// File concerned.
        path: PathBuf,
        /// Line number, 1-based.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file holds no samples.
    #[error("{}: no data rows", path.display())]
    Empty {
        /// File concerned.
        path: PathBuf,
    },
    /// No channel of the record plays the requested role.
    #[error("{}: no channel for {role} (looked for {})", path.display(), tried.join(", "))]
    MissingChannel {
        /// File concerned.
        path: PathBuf,
        /// The signal role.
        role: String,
        /// Channel names looked for, in order.
        tried: Vec<String>,
    },
    /// A channel's unit is unknown, or not a unit of the role's quantity.
    #[error(
        "{}: channel {channel} has unit {unit:?}, expected a unit of {expected}",
        path.display()
    )]
    BadUnit {
        /// File concerned.
        path: PathBuf,
        /// Channel name.
        channel: String,
        /// Unit found in the file.
        unit: String,
        /// The physical quantity expected.
        expected: String,
    },
    /// The time step is not uniform.
    #[error(
        "{}: time step changes at row {row} (t = {time_s} s): step {found_s} s, expected {expected_s} s",
        path.display()
    )]
    NonUniformTime {
        /// File concerned.
        path: PathBuf,
        /// Sample index (0-based) that ends the offending step.
        row: usize,
        /// Time at that row [s].
        time_s: f64,
        /// Step expected (mean over the record) [s].
        expected_s: f64,
        /// Step found [s].
        found_s: f64,
    },
    /// A NaN or infinite value.
    #[error("{}: channel {channel}, row {row} (t = {time_s} s): non-finite value {value}", path.display())]
    NonFinite {
        /// File concerned.
        path: PathBuf,
        /// Channel name.
        channel: String,
        /// Sample index, 0-based.
        row: usize,
        /// Time at that row [s].
        time_s: f64,
        /// The value.
        value: f64,
    },
    /// The record is shorter than needed.
    #[error("{}: {what} needs at least {required} samples, the record has {samples}", path.display())]
    TooShort {
        /// File concerned.
        path: PathBuf,
        /// What needs the samples.
        what: String,
        /// Samples in the record.
        samples: usize,
        /// Samples required.
        required: usize,
    },
    /// A time window selects no samples or is reversed.
    #[error(
        "{}: window [{t_start_s}, {t_end_s}] s selects no samples of the record [{t_first_s}, {t_last_s}] s",
        path.display()
    )]
    EmptyWindow {
        /// File concerned.
        path: PathBuf,
        /// Window start [s].
        t_start_s: f64,
        /// Window end [s].
        t_end_s: f64,
        /// First time of the record [s].
        t_first_s: f64,
        /// Last time of the record [s].
        t_last_s: f64,
    },
    /// A channel override `ROLE=NAME` could not be parsed.
    #[error("channel override {text:?}: {reason}")]
    BadOverride {
        /// The override as given.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// The record cannot be written in the requested format.
    #[error("{}: cannot write: {reason}", path.display())]
    Unwritable {
        /// File concerned.
        path: PathBuf,
        /// Why not.
        reason: String,
    },
    /// Channel lengths disagree with the time vector.
    #[error("{}: channel {channel} has {found} samples, time has {expected}", path.display())]
    LengthMismatch {
        /// File concerned.
        path: PathBuf,
        /// Channel name.
        channel: String,
        /// Number of time samples.
        expected: usize,
        /// Number of channel samples.
        found: usize,
    },
    /// Two files that belong together disagree.
    #[error("{}: {message}", path.display())]
    Inconsistent {
        /// File concerned.
        path: PathBuf,
        /// What disagrees.
        message: String,
    },
}

impl IoError {
    /// Wraps an operating-system error with the file it concerns.
    pub fn os(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        IoError::Os {
            path: path.into(),
            source,
        }
    }
}
