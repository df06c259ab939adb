//! Error figures of an estimate against its truth: RMSE, bias, correlation and lag.

use crate::signal::{self, SignalError};
use serde::{Deserialize, Serialize};

/// Longest lag searched for by [`Metrics::of`] [s].
pub const MAX_LAG_S: f64 = 5.0;

/// How an estimate compares with the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Root-mean-square error [unit of the signal].
    pub rmse: f64,
    /// Mean of estimate − truth [unit of the signal].
    pub bias: f64,
    /// Mean absolute error [unit of the signal].
    pub mae: f64,
    /// Pearson correlation at zero lag [1].
    pub correlation: f64,
    /// Lag of the estimate behind the truth at the cross-correlation peak [s].
    pub lag_s: f64,
    /// Mean of the estimate [unit of the signal].
    pub mean_estimate: f64,
    /// Mean of the truth [unit of the signal].
    pub mean_truth: f64,
    /// Samples compared.
    pub samples: usize,
}

impl Metrics {
    /// Compare `estimate` with `truth`, both sampled every `dt_s` [s].
    pub fn of(estimate: &[f64], truth: &[f64], dt_s: f64) -> Result<Metrics, SignalError> {
        let max_lag = MAX_LAG_S
            .min(0.5 * estimate.len() as f64 * dt_s - dt_s)
            .max(0.0);
        Ok(Metrics {
            rmse: signal::rmse(estimate, truth)?,
            bias: signal::mean(estimate)? - signal::mean(truth)?,
            mae: signal::mae(estimate, truth)?,
            correlation: signal::correlation(estimate, truth)?,
            lag_s: signal::lag_s(estimate, truth, dt_s, max_lag)?,
            mean_estimate: signal::mean(estimate)?,
            mean_truth: signal::mean(truth)?,
            samples: estimate.len(),
        })
    }

    /// The same figures scaled (for example N to kN).
    pub fn scaled(&self, f: f64) -> Metrics {
        Metrics {
            rmse: self.rmse * f,
            bias: self.bias * f,
            mae: self.mae * f,
            mean_estimate: self.mean_estimate * f,
            mean_truth: self.mean_truth * f,
            ..*self
        }
    }
}

impl std::fmt::Display for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "RMSE {:.3}, bias {:+.3}, correlation {:.3}, lag {:.2} s (mean {:.3} vs {:.3})",
            self.rmse, self.bias, self.correlation, self.lag_s, self.mean_estimate, self.mean_truth
        )
    }
}
