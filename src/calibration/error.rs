use super::bounds::Bound;
use std::path::{Path, PathBuf};

/// Why a calibration could not be used. Every variant names the field at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// The file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The JSON is malformed, a field is missing or unknown, or has the wrong type.
    #[error("{}{message}", if path.is_empty() || path == "." { String::new() } else { format!("{path}: ") })]
    Parse {
        /// JSON path of the field at fault (`thrust_estimator.forgetting_factor`,
        /// `tower_model.a[3]`), from `serde_path_to_error`; empty for malformed JSON.
        path: String,
        /// serde's message.
        message: String,
        /// Line of the problem (1-based).
        line: usize,
        /// Column of the problem (1-based).
        column: usize,
    },
    /// A matrix or vector has the wrong size.
    #[error("{field} has the wrong size: expected {expected}, found {found}")]
    Dimension {
        /// Dotted path of the field.
        field: String,
        /// Expected size.
        expected: String,
        /// Size found.
        found: String,
    },
    /// A value is out of range or inconsistent.
    #[error("{field} {message}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// An error inside a named file.
    #[error("calibration {}: {source}", path.display())]
    InFile {
        /// The calibration file.
        path: PathBuf,
        /// The problem.
        source: Box<CalibrationError>,
    },
}

impl CalibrationError {
    pub(crate) fn invalid(field: &str, message: impl Into<String>) -> Self {
        CalibrationError::Invalid {
            field: field.to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn parse(e: serde_json::Error) -> Self {
        CalibrationError::Parse {
            path: String::new(),
            message: e.to_string(),
            line: e.line(),
            column: e.column(),
        }
    }

    pub(crate) fn parse_at(e: serde_path_to_error::Error<serde_json::Error>) -> Self {
        let path = e.path().to_string();
        let inner = e.into_inner();
        CalibrationError::Parse {
            path,
            message: inner.to_string(),
            line: inner.line(),
            column: inner.column(),
        }
    }

    /// A value outside its plausible range.
    pub(crate) fn implausible(field: &str, v: f64, bound: &Bound) -> Self {
        CalibrationError::invalid(
            field,
            format!(
                "is {}, outside the plausible range [{}, {}] {} ({})",
                short(v),
                short(bound.min),
                short(bound.max),
                bound.unit,
                bound.why
            ),
        )
    }

    /// Attach the file name (unless it is already there).
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            e @ (CalibrationError::Io { .. } | CalibrationError::InFile { .. }) => e,
            e => CalibrationError::InFile {
                path: path.to_path_buf(),
                source: Box::new(e),
            },
        }
    }
}

/// A number as people write it: `1e308`, not 309 digits.
fn short(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() >= 1e7 || v.abs() < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
