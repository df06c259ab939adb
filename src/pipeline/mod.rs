//! The offline half: from simulation records of a turbine to the calibration file the
//! FMU reads, in stages, each a module with a typed output, none importing a later one:
//!
//! 1. **records** ([`records`]): the records read ([`data`]) are checked, and copied with
//!    the sensor noise the FMU will see;
//! 2. **candidates** ([`candidates`]): the tower model structures (signals, order) and
//!    the estimator settings (q, γ);
//! 3. **fold fits** ([`folds`]): per fold, the inverter and every structure's model fitted
//!    on the other records ([`fitting`]: identification by [`crate::sysid`], the inverter
//!    by [`crate::train`] on the BEM table of [`crate::aero`] and the records);
//! 4. **scores** ([`scores`]): every candidate scored on the records its fold left out;
//! 5. **choice** ([`choice`]): the best within the lag limit, refined, accepted if it fits
//!    all the records; then its scores on records it did not choose with ([`left_out`]),
//!    the fused estimator tuned on its folds ([`fused`]) and the estimators compared
//!    ([`estimator_comparison`]); [`crossval`] runs 3 to 5;
//! 6. **final fit** ([`final_fit`]): the shipped calibration fitted on all records (with
//!    a single record, [`one_record`]: identified and tuned on its head, validated on its
//!    tail);
//! 7. **calibration** ([`outcome`]): its provenance, the inverters compared;
//! 8. **report** ([`report`]): figures and `report.md` / `report.html`.
//!
//! [`estimate`] (running and scoring the online estimator), [`metrics`] and [`fir`] are
//! the tools the stages share.

pub mod candidates;
pub mod choice;
pub mod crossval;
pub mod data;
pub mod error;
pub mod estimate;
pub mod estimator_comparison;
pub mod final_fit;
pub mod fir;
pub mod fitting;
pub mod folds;
pub mod fused;
pub mod left_out;
pub mod metrics;
pub mod one_record;
pub mod options;
pub mod outcome;
pub mod records;
pub mod report;
pub mod scores;
#[cfg(test)]
mod testing;

pub use candidates::Structure;
pub use crossval::CrossRecord;
pub use data::Signals;
pub use error::CalibrateError;
pub use estimate::{evaluate, run_estimator, EstimateSeries, Evaluation, FastScore, SETTLE_S};
pub use fitting::{rotor_table, rotor_table_with, Fitting, INVERTER_RECORD_STRIDE};
pub use metrics::Metrics;
pub use options::{CalibrateOptions, InverterData};
pub use outcome::{compare_inverters, evaluate_unseen, InverterRow, Outcome};
pub use records::{id_data, id_data_of, mean_thrust, mean_wind, records_for};

use crate::aero::turbine::Turbine;
use crate::calibration::ThrustMethod;

/// The estimator `calibrate` chooses when none is asked for: fused if every record holds
/// generator torque (it needs it), else akf.
///
/// Decided cross-record on the shared OpenFAST runs (each run scored by a calibration
/// fitted on the other, default options): fused against the best two-stage estimator,
/// wind RMSE 0.398 against 0.602 m/s on the NREL 5 MW (corr. 0.957 / 0.942, lag
/// 0.28 / 0.30 s) and 0.301 against 0.415 m/s on the WindPACT 1.5 MW (corr. 0.976 /
/// 0.968, lag 0.27 / 0.26 s): lower RMSE on both, within the lag limit.
pub fn default_method(records: &[Signals]) -> ThrustMethod {
    if !records.is_empty() && records.iter().all(|s| s.generator_torque_n_m.is_some()) {
        ThrustMethod::Fused
    } else {
        ThrustMethod::Akf
    }
}

/// Calibrate `turbine` from the signals `records` (already read).
///
/// With two records or more, the structure (signals, order) and the estimator settings
/// are chosen by leave-one-record-out validation ([`crossval`]) and the shipped
/// calibration is then fitted on all the records, whole ([`final_fit`]). With one
/// record, the tail `validation_fraction` is held out ([`one_record`]).
pub fn calibrate(
    turbine: &Turbine,
    records: &[Signals],
    opts: &CalibrateOptions,
    progress: &dyn Fn(&str),
) -> Result<Outcome, CalibrateError> {
    records::check(records, opts)?;
    progress("computing the BEM rotor table");
    let rotor_table = rotor_table(turbine)?;
    let fitting = Fitting::new(turbine, &rotor_table, opts)?;
    let fit = if records.len() >= 2 {
        let noisy = records::noisy(records, opts.deflection_noise_std_m, opts.seed + 1000)?;
        let (cross, identification) =
            crossval::cross_record(&fitting, records, &noisy, opts, progress)?;
        final_fit::fit_all(&fitting, records, noisy, cross, identification, progress)?
    } else {
        one_record::fit(&fitting, records, opts, progress)?
    };
    outcome::assemble(turbine, records, opts, rotor_table, fit)
}
