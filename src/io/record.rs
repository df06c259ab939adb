//! A time-series record: one time vector and named channels in the file's units.

use std::path::{Path, PathBuf};

use super::{csv, out_text, outb, IoError};

/// One output channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Channel name as in the file (`RotSpeed`).
    pub name: String,
    /// Unit as in the file, without brackets or parentheses (`rpm`).
    pub unit: String,
    /// Samples, one per time, in `unit`.
    pub values: Vec<f64>,
}

/// A time series read from (or to be written to) an output file.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// File the record came from (empty for a record built in memory).
    pub path: PathBuf,
    /// Sample times [s].
    pub time_s: Vec<f64>,
    /// Channels other than time, in file order.
    pub channels: Vec<Channel>,
}

/// Supported extensions, for error messages.
const FORMATS: &str = ".out, .outb, .csv or .csv.gz";

impl Record {
    /// A record built in memory; every channel must have one value per time.
    pub fn new(time_s: Vec<f64>, channels: Vec<Channel>) -> Result<Record, IoError> {
        let r = Record {
            path: PathBuf::new(),
            time_s,
            channels,
        };
        r.check_lengths()?;
        Ok(r)
    }

    /// Reads a record, choosing the format by extension: OpenFAST text `.out`,
    /// OpenFAST binary `.outb`, or CSV `.csv` / `.csv.gz` with a `Name [unit]` header.
    pub fn read(path: impl AsRef<Path>) -> Result<Record, IoError> {
        let path = path.as_ref();
        let name = path
            .file_name()
            .map(|s| s.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        if name.ends_with(".outb") {
            outb::read_outb(path)
        } else if name.ends_with(".out") {
            out_text::read_out(path)
        } else if name.ends_with(".csv") || name.ends_with(".csv.gz") {
            csv::read_csv(path)
        } else {
            Err(IoError::UnknownFormat {
                path: path.to_path_buf(),
                expected: FORMATS,
            })
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when the record holds no samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// The channel with this name: exact match first, then ignoring ASCII case
    /// (OpenFAST channel names are case-insensitive).
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name).or_else(|| {
            self.channels
                .iter()
                .find(|c| c.name.eq_ignore_ascii_case(name))
        })
    }

    /// Checks that every channel has one value per time sample.
    pub fn check_lengths(&self) -> Result<(), IoError> {
        for c in &self.channels {
            if c.values.len() != self.time_s.len() {
                return Err(IoError::LengthMismatch {
                    path: self.path.clone(),
                    channel: c.name.clone(),
                    expected: self.time_s.len(),
                    found: c.values.len(),
                });
            }
        }
        Ok(())
    }

    /// The samples with `t_start_s <= t <= t_end_s` (both ends inclusive, to within
    /// 1e-9 of the time step), as a new record with the same path and channels.
    pub fn window(&self, t_start_s: f64, t_end_s: f64) -> Result<Record, IoError> {
        let step = if self.len() > 1 {
            (self.time_s[self.len() - 1] - self.time_s[0]).abs() / (self.len() - 1) as f64
        } else {
            0.0
        };
        let eps = 1e-9 * step;
        let keep: Vec<usize> = (0..self.len())
            .filter(|&k| {
                let t = self.time_s[k];
                t >= t_start_s - eps && t <= t_end_s + eps
            })
            .collect();
        if keep.is_empty() || t_start_s > t_end_s || t_start_s.is_nan() || t_end_s.is_nan() {
            return Err(IoError::EmptyWindow {
                path: self.path.clone(),
                t_start_s,
                t_end_s,
                t_first_s: self.time_s.first().copied().unwrap_or(f64::NAN),
                t_last_s: self.time_s.last().copied().unwrap_or(f64::NAN),
            });
        }
        let (a, b) = (keep[0], keep[keep.len() - 1] + 1);
        Ok(Record {
            path: self.path.clone(),
            time_s: self.time_s[a..b].to_vec(),
            channels: self
                .channels
                .iter()
                .map(|c| Channel {
                    name: c.name.clone(),
                    unit: c.unit.clone(),
                    values: c.values.get(a..b).map(|v| v.to_vec()).unwrap_or_default(),
                })
                .collect(),
        })
    }
}
