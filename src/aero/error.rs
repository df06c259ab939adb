//! Errors of the aerodynamics domain: turbine files, OpenFAST decks, rotor tables.

use std::path::PathBuf;

/// Everything that can go wrong reading, importing or checking turbine and rotor data.
///
/// Every variant names the file (when there is one) and the field, row or value at fault.
#[derive(Debug, thiserror::Error)]
pub enum AeroError {
    /// A file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A turbine JSON file does not follow the schema.
    #[error("{file}: invalid turbine JSON: {source}")]
    Json {
        /// The file (or built-in name).
        file: String,
        /// The serde error (names the field, line and column).
        source: serde_json::Error,
    },
    /// The turbine file has a schema version this build does not read.
    #[error("{file}: schema_version {found} is not supported (this build reads {supported})")]
    SchemaVersion {
        /// The file (or built-in name).
        file: String,
        /// Version found in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// A field of an input file is missing.
    #[error("{file}: field `{field}` not found")]
    MissingField {
        /// The file.
        file: PathBuf,
        /// The field (OpenFAST keyword or table).
        field: String,
    },
    /// A field of an input file is present but its value cannot be used.
    #[error("{file}: field `{field}`: bad value `{value}`: {reason}")]
    BadValue {
        /// The file.
        file: PathBuf,
        /// The field (OpenFAST keyword, table column or row).
        field: String,
        /// The text or number found.
        value: String,
        /// Why it was refused.
        reason: String,
    },
    /// An OpenFAST option this importer does not support.
    #[error("{file}: `{field}` = {value} is not supported: {reason}")]
    Unsupported {
        /// The file.
        file: PathBuf,
        /// The switch.
        field: String,
        /// Its value.
        value: String,
        /// What is supported.
        reason: String,
    },
    /// A turbine definition is inconsistent (checked after loading or importing).
    #[error("turbine `{turbine}`: `{field}`: {reason}")]
    InvalidTurbine {
        /// Turbine name.
        turbine: String,
        /// The field at fault.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A name that is neither a built-in turbine nor an existing file.
    #[error("`{name}` is neither a built-in turbine ({builtins}) nor a readable file: {source}")]
    UnknownTurbine {
        /// What was asked for.
        name: String,
        /// The built-in names, comma separated.
        builtins: String,
        /// Why the path could not be read.
        source: std::io::Error,
    },
    /// A rotor table (ROSCO text or in memory) is malformed.
    #[error("{file}: rotor table: {reason}")]
    BadTable {
        /// The file, or `<memory>`.
        file: String,
        /// What is wrong (names the block, row or column).
        reason: String,
    },
    /// A rotor-level calculation was asked at an operating point where it is undefined.
    #[error("rotor calculation: `{field}` = {value}: {reason}")]
    BadOperatingPoint {
        /// The argument.
        field: String,
        /// Its value.
        value: f64,
        /// Why it was refused.
        reason: String,
    },
}
