//! Score a packaged FMU on measured records, as a user judges it: run the FMU through
//! its C ABI over the whole record (start-up included, every sensor the record holds
//! connected), then compare its wind and thrust with the record's truth (OpenFAST's
//! `RtVAvgxh` and `RtAeroFxh`) from a settling time on. What `towerwse evaluate` prints.

pub mod runner;

use self::runner::{Inputs, Outputs, RunError};
use crate::pipeline::{Metrics, Signals};
use crate::signal::SignalError;
use std::path::{Path, PathBuf};

/// How an FMU did on one record.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuScore {
    /// The record.
    pub record: PathBuf,
    /// Start of the scored window, record time [s].
    pub score_from_s: f64,
    /// Estimated wind against the rotor-averaged wind [m/s].
    pub wind: Metrics,
    /// Estimated thrust against the true thrust [N].
    pub thrust: Metrics,
    /// Fraction of the scored steps the FMU flagged `valid` [1].
    pub valid_fraction: f64,
    /// Record time of every step [s].
    pub time_s: Vec<f64>,
    /// What the FMU output at every step (the whole record).
    pub outputs: Outputs,
}

/// Why an FMU could not be scored on a record.
#[derive(Debug, thiserror::Error)]
pub enum ScoreError {
    /// Running the FMU failed.
    #[error("{}: {source}", record.display())]
    Run {
        /// The record.
        record: PathBuf,
        /// The failure.
        source: RunError,
    },
    /// The scored window is too short to score.
    #[error(
        "{}: the record ends at {end_s} s, nothing left to score from {score_from_s} s (lower --score-from)",
        record.display()
    )]
    TooShort {
        /// The record.
        record: PathBuf,
        /// Last sample time [s].
        end_s: f64,
        /// Requested start of the scored window [s].
        score_from_s: f64,
    },
    /// The figures could not be computed (an estimate constant over the window, ...).
    #[error(
        "{}: the FMU's {what} estimate from {score_from_s} s cannot be scored \
         (it was flagged valid in {:.1} % of those steps): {source}",
        record.display(),
        100.0 * valid_fraction
    )]
    Metrics {
        /// The record.
        record: PathBuf,
        /// Which estimate: `wind` or `thrust`.
        what: &'static str,
        /// Start of the scored window, record time [s].
        score_from_s: f64,
        /// Fraction of the scored steps the FMU flagged `valid` [1].
        valid_fraction: f64,
        /// The failure.
        source: SignalError,
    },
}

/// Shortest scored window [s]: the lag search needs a few seconds either side.
const MIN_WINDOW_S: f64 = 20.0;

/// Run `fmu` over `signals` (air density `air_density_kg_m3` [kg/m³]), with `parameters`
/// (value reference, value) set before initialisation, and score it from record time
/// `score_from_s` [s] on.
pub fn score_fmu(
    fmu: &Path,
    signals: &Signals,
    air_density_kg_m3: f64,
    score_from_s: f64,
    parameters: &[(u32, f64)],
) -> Result<FmuScore, ScoreError> {
    let record = signals.path.clone();
    let n = signals.len();
    let time_s: Vec<f64> = (0..n)
        .map(|k| signals.t0_s + k as f64 * signals.dt_s)
        .collect();
    let k0 = time_s.partition_point(|&t| t < score_from_s);
    let end_s = time_s.last().copied().unwrap_or(signals.t0_s);
    if n < k0 + (MIN_WINDOW_S / signals.dt_s) as usize {
        return Err(ScoreError::TooShort {
            record,
            end_s,
            score_from_s,
        });
    }
    let outputs = runner::run(
        fmu,
        &Inputs::from_signals(signals, air_density_kg_m3),
        parameters,
    )
    .map_err(|source| ScoreError::Run {
        record: record.clone(),
        source,
    })?;
    let scored = &outputs.valid[k0..];
    let valid_fraction = scored.iter().filter(|&&v| v).count() as f64 / scored.len() as f64;
    let metrics = |what: &'static str, est: &[f64], truth: &[f64]| {
        Metrics::of(&est[k0..], &truth[k0..], signals.dt_s).map_err(|source| ScoreError::Metrics {
            record: record.clone(),
            what,
            score_from_s,
            valid_fraction,
            source,
        })
    };
    let wind = metrics("wind", &outputs.wind_speed_m_s, &signals.wind_m_s)?;
    let thrust = metrics("thrust", &outputs.thrust_n, &signals.thrust_n)?;
    Ok(FmuScore {
        record,
        score_from_s,
        wind,
        thrust,
        valid_fraction,
        time_s,
        outputs,
    })
}
