//! Errors of the wind module: bad parameters, bad input files, numerical failure.

use std::path::PathBuf;

/// Everything that can go wrong when building or generating a wind input.
#[derive(Debug, thiserror::Error)]
pub enum WindError {
    /// A scalar parameter is outside its valid range.
    #[error("wind parameter `{name}` = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// Name of the parameter (as in the config struct).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A count (grid size, number of samples) is outside its valid range.
    #[error("wind parameter `{name}` = {value} is invalid: expected {expected}")]
    InvalidCount {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: usize,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A time series is malformed (lengths, ordering, non-finite values).
    #[error("wind time series `{name}`: {message} (at index {index})")]
    InvalidSeries {
        /// Which series.
        name: &'static str,
        /// Index of the first offending sample.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A wind file could not be read.
    #[error("cannot read wind file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A wind file has a malformed line.
    #[error("wind file {path}, line {line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line number, starting at 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The coherence matrix was not numerically positive definite.
    #[error("coherence matrix not positive definite at decay rate b = {decay_per_m} 1/m (frequency {frequency_hz} Hz); try a coarser grid")]
    NotPositiveDefinite {
        /// Coherence decay rate b of `exp(-b r)` [1/m].
        decay_per_m: f64,
        /// Frequency at which it happened [Hz].
        frequency_hz: f64,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, WindError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(WindError::InvalidParameter {
            name,
            value,
            expected: "a finite value > 0",
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, WindError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(WindError::InvalidParameter {
            name,
            value,
            expected: "a finite value >= 0",
        })
    }
}
