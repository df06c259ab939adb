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
//! 8. **yardstick** ([`unseen`]): the shipped calibration in-sample, cross-record and on
//!    simulator records of the turbine no stage saw ([`simulated`], made on the fly);
//!    only the last is accuracy;
//! 9. **report** ([`report`]): figures and `report.md` / `report.html` / `report.json`.
//!
//! With `augment_records` > 0, simulator records of the turbine ([`simulated`]) are mixed
//! into every fit (never scored on).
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
pub mod simulated;
#[cfg(test)]
mod testing;
pub mod unseen;

pub use candidates::Structure;
pub use crossval::CrossRecord;
pub use data::Signals;
pub use error::CalibrateError;
pub use estimate::{evaluate, run_estimator, EstimateSeries, Evaluation, FastScore, SETTLE_S};
pub use fitting::{rotor_table, rotor_table_with, Fitting, INVERTER_RECORD_STRIDE};
pub use metrics::Metrics;
pub use options::{AugmentFits, CalibrateOptions, InverterData};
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
    check_sim_options(opts)?;
    progress("computing the BEM rotor table");
    let rotor_table = rotor_table(turbine)?;
    let dt = records[0].dt_s;
    let augment = simulated::simulate_all(
        turbine,
        &augment_cases(turbine, records, opts),
        dt,
        progress,
    )?;
    let fitting = Fitting::new(turbine, &rotor_table, opts)?.with_augment(augment);
    let noisy = records::noisy(records, opts.deflection_noise_std_m, opts.seed + 1000)?;
    let fit = if records.len() >= 2 {
        let (cross, identification) =
            crossval::cross_record(&fitting, records, &noisy, opts, progress)?;
        final_fit::fit_all(
            &fitting,
            records,
            noisy.clone(),
            cross,
            identification,
            progress,
        )?
    } else {
        one_record::fit(&fitting, records, opts, progress)?
    };
    let cases = unseen::cases(turbine, opts);
    if !cases.is_empty() {
        progress(&format!(
            "the yardstick: {} simulator records of {} no stage saw",
            cases.len(),
            turbine.name
        ));
    }
    let unseen_records = simulated::simulate_all(turbine, &cases, dt, progress)?;
    let yardstick = unseen::measure(
        turbine,
        &fitting,
        &unseen::Scored {
            calibration: &fit.calibration,
            records,
            noisy: &noisy,
            cross: fit.cross_record.as_ref(),
            validation: &fit.validation,
            validation_signals: &fit.validation_signals,
        },
        cases,
        &unseen_records,
        opts.seed,
    )?;
    outcome::assemble(turbine, records, opts, rotor_table, fit, yardstick)
}

/// Refuse unseen or augment options out of range, naming the option.
fn check_sim_options(opts: &CalibrateOptions) -> Result<(), CalibrateError> {
    let bad = |option, value, expected| {
        Err(CalibrateError::SimOption {
            option,
            value,
            expected,
        })
    };
    if opts.unseen_records > 0
        && !(opts.unseen_duration_s >= 30.0 && opts.unseen_duration_s <= 3600.0)
    {
        return bad(
            "unseen_duration_s",
            opts.unseen_duration_s,
            "a length from 30 to 3600 s",
        );
    }
    if opts.augment_records > 0 && !(opts.augment_weight > 0.0 && opts.augment_weight <= 20.0) {
        return bad(
            "augment_weight",
            opts.augment_weight,
            "more than 0 and at most 20",
        );
    }
    Ok(())
}

/// Shortest and longest augmenting record [s].
pub const AUGMENT_DURATION_S: (f64, f64) = (60.0, 1200.0);

/// The augmenting records' cases: `augment_records` across the range, each of the
/// length that gives them together `augment_weight` times the records' total length
/// (within [`AUGMENT_DURATION_S`]).
pub fn augment_cases(
    turbine: &Turbine,
    records: &[Signals],
    opts: &CalibrateOptions,
) -> Vec<simulated::SimCase> {
    let n = opts.augment_records;
    if n == 0 {
        return Vec::new();
    }
    let total: f64 = records.iter().map(|s| s.len() as f64 * s.dt_s).sum();
    let each = (opts.augment_weight * total / n as f64)
        .clamp(AUGMENT_DURATION_S.0, AUGMENT_DURATION_S.1)
        .round();
    simulated::cases(turbine, n, opts.augment_seed, each)
}
