//! The identification result: the model and a report of how it was found and how well it
//! predicts, with a human-readable summary (`Display`).

use super::options::{Algorithm, GainMethod, Weighting};
use crate::model::{Mode, TowerModel};
use serde::{Deserialize, Serialize};
use std::fmt;

/// An identified model and its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The tower model (innovation form, scaled units, scales stored).
    pub model: TowerModel,
    /// How it was identified and how well it fits.
    pub report: IdReport,
}

/// Which data the VAF figures were computed on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum ValidationSource {
    /// The tail of every record, not used for identification.
    HeldOut {
        /// Fraction of each record held out [1].
        fraction: f64,
    },
    /// Separate records given by the caller.
    Separate,
    /// The identification data itself (no data was held out): optimistic figures.
    IdentificationData,
}

/// Diagnostics of one identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdReport {
    /// Singular values of the weighted oblique projection, largest first [1].
    pub singular_values: Vec<f64>,
    /// Chosen model order n [1].
    pub order: usize,
    /// True if the order was chosen automatically (largest log gap).
    pub order_automatic: bool,
    /// How the automatic order was chosen.
    pub order_selection: super::OrderSelection,
    /// Orders the automatic choice refused, and why.
    #[serde(default)]
    pub rejected_orders: Vec<super::RejectedOrder>,
    /// The criterion of every acceptable order compared (free-run fit selection).
    #[serde(default)]
    pub order_scores: Vec<super::OrderScore>,
    /// Horizon i (block rows) [samples at the model rate].
    pub horizon: usize,
    /// Weighting used.
    pub weighting: Weighting,
    /// How A, B, C, D were obtained from the subspace.
    pub algorithm: Algorithm,
    /// Decimation factor applied before identification [1].
    pub decimation: usize,
    /// Sample time of the model [s].
    pub sample_time_s: f64,
    /// True if D was forced to zero.
    pub force_zero_d: bool,
    /// How K was obtained.
    pub gain: GainMethod,
    /// True if unstable eigenvalues were reflected into the unit circle.
    pub stabilised: bool,
    /// Spectral radius of A [1].
    pub spectral_radius: f64,
    /// Modes of A (continuous-time equivalents), sorted by frequency.
    pub modes: Vec<Mode>,
    /// Static gain from thrust to each output [output unit / N] (compliance [m/N] for a
    /// deflection); NaN if `I - A` is singular.
    pub static_gain: Vec<f64>,
    /// Number of Hankel columns used, over all records [1].
    pub identification_columns: usize,
    /// Relative diagonal regularisation of the Gram matrix (0 if none was needed) [1].
    pub regularisation: f64,
    /// Where the VAF figures come from.
    pub validation: ValidationSource,
    /// Number of validation samples, over all records [1].
    pub validation_samples: usize,
    /// Output channel names.
    pub output_channels: Vec<String>,
    /// One-step-ahead (Kalman predictor) VAF per output, started from the same fitted
    /// initial state as the free run [%].
    pub vaf_one_step: Vec<f64>,
    /// Free-run VAF per output, initial state fitted by least squares per record [%].
    pub vaf_free_run: Vec<f64>,
}

impl fmt::Display for IdReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "Subspace identification ({:?} weighting)",
            self.weighting
        )?;
        writeln!(
            f,
            "  sample time {:.6} s (decimation {}), horizon {} block rows, {} Hankel columns",
            self.sample_time_s, self.decimation, self.horizon, self.identification_columns
        )?;
        if self.regularisation > 0.0 {
            writeln!(
                f,
                "  Gram matrix regularised by {:.1e} (weak excitation)",
                self.regularisation
            )?;
        }
        let shown: Vec<String> = self
            .singular_values
            .iter()
            .take(12)
            .map(|v| format!("{v:.4e}"))
            .collect();
        writeln!(f, "  singular values: {}", shown.join(" "))?;
        writeln!(
            f,
            "  order n = {} ({})",
            self.order,
            match (self.order_automatic, self.order_selection) {
                (false, _) => "manual",
                #[cfg(test)]
                (true, super::OrderSelection::LargestGap) =>
                    "automatic: largest gap in log singular values",
                (true, super::OrderSelection::FreeRunFit) =>
                    "automatic: smallest order within the tolerance of the best free-run fit",
            }
        )?;
        for s in &self.order_scores {
            writeln!(
                f,
                "    n = {:>2}: free-run VAF {:6.2} % (identification data)",
                s.order,
                100.0 * (1.0 - s.free_run_mse)
            )?;
        }
        for r in &self.rejected_orders {
            writeln!(f, "    refused n = {}: {}", r.order, r.reason)?;
        }
        writeln!(
            f,
            "  D {}, K from {:?}, spectral radius {:.6}{}",
            if self.force_zero_d {
                "forced to 0"
            } else {
                "estimated"
            },
            self.gain,
            self.spectral_radius,
            if self.stabilised {
                " (unstable eigenvalues were reflected)"
            } else {
                ""
            }
        )?;
        writeln!(f, "  modes:")?;
        for m in &self.modes {
            writeln!(
                f,
                "    {:10.5} Hz   damping {:7.3} %",
                m.frequency_hz,
                100.0 * m.damping_ratio
            )?;
        }
        let source = match self.validation {
            ValidationSource::HeldOut { fraction } => {
                format!("held-out tail ({:.0} % of each record)", 100.0 * fraction)
            }
            ValidationSource::Separate => "separate validation records".into(),
            ValidationSource::IdentificationData => {
                "identification data (nothing held out; optimistic)".into()
            }
        };
        writeln!(
            f,
            "  validation on {source}, {} samples",
            self.validation_samples
        )?;
        writeln!(
            f,
            "    {:<16} {:>16} {:>12} {:>12}",
            "output", "static gain /N", "VAF 1-step", "VAF free"
        )?;
        for (i, name) in self.output_channels.iter().enumerate() {
            writeln!(
                f,
                "    {:<16} {:>16.6e} {:>11.2} % {:>10.2} %",
                name, self.static_gain[i], self.vaf_one_step[i], self.vaf_free_run[i]
            )?;
        }
        Ok(())
    }
}
