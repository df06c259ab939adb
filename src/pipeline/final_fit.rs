//! Stage 6, the final fit: the shipped calibration fitted on all the records whole with
//! the cross-record choice (structure, q, γ; the fused settings), and what it keeps of
//! the validation for the calibration file and the report.

use super::crossval::CrossRecord;
use super::error::CalibrateError;
use super::estimate::Evaluation;
use super::fitting::Fitting;
use super::fused;
use super::records::mean_thrust;
use super::Signals;
use crate::calibration::Calibration;
use crate::sysid::Identification;
use crate::train::{Dataset, TrainReport};

/// The shipped calibration and how it was validated.
#[derive(Debug, Clone)]
pub struct FinalFit {
    /// The calibration (its provenance not yet written).
    pub calibration: Calibration,
    /// The shipped model's identification.
    pub identification: Identification,
    /// The shipped inverter's training report.
    pub training: TrainReport,
    /// The data set the shipped inverter learnt from.
    pub dataset: Dataset,
    /// The complete estimator on each validation record (or part).
    pub validation: Vec<Evaluation>,
    /// The validation records (parts), with the sensor noise.
    pub validation_signals: Vec<Signals>,
    /// The tuning search: (setting, its wind or thrust RMSE [m/s] or [N]).
    pub tuning: Vec<(String, f64)>,
    /// The leave-one-record-out validation (two records or more).
    pub cross_record: Option<CrossRecord>,
}

/// The tuning log of a cross-record validation: every candidate and, for the fused
/// estimator, every wind notch and noise setting, each with its mean wind RMSE [m/s].
pub fn tuning_log(cross: &CrossRecord) -> Vec<(String, f64)> {
    let mut tuning: Vec<(String, f64)> = cross
        .candidates
        .iter()
        .map(|c| {
            (
                format!(
                    "{}, q = {:.2e} N²/s, γ = {}: thrust corr {:.3}, wind corr {:.3}, lag {:.2} s",
                    c.structure, c.q_n2_per_s, c.gamma, c.thrust_corr, c.wind_corr, c.wind_lag_s
                ),
                c.wind_rmse_m_s,
            )
        })
        .collect();
    if let Some(fc) = &cross.fused {
        tuning.extend(
            fc.notch_candidates
                .iter()
                .map(|n| (n.label(), n.score.wind_rmse_m_s)),
        );
        tuning.extend(fc.candidates.iter().map(|c| {
            (
                format!(
                    "{}: thrust corr {:.3}, wind corr {:.3}, lag {:.2} s",
                    c.noise.label(),
                    c.thrust_corr,
                    c.wind_corr,
                    c.wind_lag_s
                ),
                c.wind_rmse_m_s,
            )
        }));
    }
    tuning
}

/// Fit the shipped calibration on all `records` with the choice of `cross` and its
/// whole-record `identification`; `noisy` (the records with the sensor noise) are the
/// validation records.
pub fn fit_all(
    fitting: &Fitting,
    records: &[Signals],
    noisy: Vec<Signals>,
    cross: CrossRecord,
    identification: Identification,
    progress: &dyn Fn(&str),
) -> Result<FinalFit, CalibrateError> {
    progress(&format!(
        "fitting the shipped calibration on all records ({})",
        cross.structure.label()
    ));
    let (inverter, training, dataset) = fitting.fit_inverter(records)?;
    let mut calibration = fitting.calibration(
        identification.model.clone(),
        inverter,
        mean_thrust(records),
        cross.q_n2_per_s,
        cross.gamma,
    )?;
    let mut validation: Vec<Evaluation> = cross.rows.iter().map(|r| r.estimator.clone()).collect();
    if let Some(fc) = &cross.fused {
        calibration.fused = fitting.fused_section(records);
        fused::finish(&mut calibration, &fc.noise, fc.thrust_output, fc.wind_notch)?;
        validation = fc.rows.clone();
    }
    Ok(FinalFit {
        calibration,
        identification,
        training,
        dataset,
        validation,
        validation_signals: noisy,
        tuning: tuning_log(&cross),
        cross_record: Some(cross),
    })
}
