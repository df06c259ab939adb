//! Checks a record must pass before estimation: a uniform time step, finite values,
//! enough samples.
//!
//! The time step is uniform when every step `Δt_k = t_{k+1} − t_k` satisfies
//! `|Δt_k − Δt̄| ≤ tol · Δt̄`, with `Δt̄ = (t_{n−1} − t_0)/(n − 1)` and `tol` relative
//! ([`DT_REL_TOL`] = 1e-6 by default). Text files that print time with few decimals
//! (OpenFAST's `F10.4` at 160 Hz, `%g`-style CSV) need a looser `tol`; pass it to
//! [`Record::dt_with_tolerance`].

use super::record::Record;
use super::IoError;

/// Default relative tolerance on the time step.
pub const DT_REL_TOL: f64 = 1e-6;

impl Record {
    /// The (uniform) time step [s], checked with [`DT_REL_TOL`].
    pub fn dt(&self) -> Result<f64, IoError> {
        self.dt_with_tolerance(DT_REL_TOL)
    }

    /// The time step [s], checked to be uniform to within `rel_tol` (relative) and positive.
    /// The error names the first row where the step differs.
    pub fn dt_with_tolerance(&self, rel_tol: f64) -> Result<f64, IoError> {
        self.require_len(2, "a time step")?;
        self.check_finite_time()?;
        let t = &self.time_s;
        let n = t.len();
        let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
        let positive = mean > 0.0;
        for k in 0..n - 1 {
            let step = t[k + 1] - t[k];
            if !positive || (step - mean).abs() > rel_tol * mean {
                return Err(IoError::NonUniformTime {
                    path: self.path.clone(),
                    row: k + 1,
                    time_s: t[k + 1],
                    expected_s: mean,
                    found_s: step,
                });
            }
        }
        Ok(mean)
    }

    fn check_finite_time(&self) -> Result<(), IoError> {
        check_finite(self, "Time", &self.time_s)
    }

    /// Checks that time and every channel hold only finite values; the error names
    /// the channel and the first bad row.
    pub fn check_finite(&self) -> Result<(), IoError> {
        self.check_finite_time()?;
        for c in &self.channels {
            check_finite(self, &c.name, &c.values)?;
        }
        Ok(())
    }

    /// Checks that the record has at least `min_samples` samples; `what` says what
    /// needs them (for example `"identification horizon of 600 s"`).
    pub fn require_len(&self, min_samples: usize, what: &str) -> Result<(), IoError> {
        if self.len() < min_samples {
            return Err(IoError::TooShort {
                path: self.path.clone(),
                what: what.to_string(),
                samples: self.len(),
                required: min_samples,
            });
        }
        Ok(())
    }
}

/// Checks that `values` (a channel of `record`) are finite.
pub(crate) fn check_finite(record: &Record, channel: &str, values: &[f64]) -> Result<(), IoError> {
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(IoError::NonFinite {
            path: record.path.clone(),
            channel: channel.to_string(),
            row: k,
            time_s: record.time_s.get(k).copied().unwrap_or(f64::NAN),
            value: values[k],
        });
    }
    Ok(())
}
