//! Errors of dataset building and training.

use thiserror::Error;

/// Why a dataset could not be built or a model could not be trained.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrainError {
    /// No usable sample: the options or filters left nothing.
    #[error("empty dataset: {0}")]
    EmptyDataset(String),
    /// A value that must be finite is not.
    #[error("{field}[{row}] = {value} is not finite")]
    NonFinite {
        /// Field or channel holding the value.
        field: &'static str,
        /// Row (sample or record index).
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// Two record channels differ in length.
    #[error("records: channel `{channel}` has {len} rows but `thrust_n` has {expected}")]
    LengthMismatch {
        /// The channel whose length differs.
        channel: &'static str,
        /// Its length.
        len: usize,
        /// Length of the thrust channel.
        expected: usize,
    },
    /// An option is out of its valid range.
    #[error("option `{name}` = {value}: {reason}")]
    BadOption {
        /// Option name.
        name: &'static str,
        /// Its value, formatted.
        value: String,
        /// What is required.
        reason: &'static str,
    },
    /// The rotor table is malformed or has no usable branch.
    #[error("rotor table: {0}")]
    Table(#[from] crate::inverter::InverterError),
    /// A linear system could not be solved (not positive definite).
    #[error("singular linear system in {0}")]
    Singular(&'static str),
    /// Too few samples to split into training, validation and test sets.
    #[error("{n} samples are too few for a split with validation {val} and test {test} fractions")]
    TooFewSamples {
        /// Number of samples.
        n: usize,
        /// Validation fraction.
        val: f64,
        /// Test fraction.
        test: f64,
    },
    /// Training produced non-finite weights.
    #[error("training diverged: {0}")]
    Diverged(String),
}
