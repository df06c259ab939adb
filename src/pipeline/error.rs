//! Why a calibration failed: one variant per cause, each naming what it was about (the
//! record's file, the field and the value).

use std::path::PathBuf;

/// Why a calibration failed.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// Reading a record.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    /// Identification.
    #[error("identification: {0}")]
    SysId(#[from] crate::sysid::SysIdError),
    /// BEM or turbine data.
    #[error("rotor aerodynamics: {0}")]
    Aero(#[from] crate::aero::error::AeroError),
    /// Inverter training.
    #[error("inverter training: {0}")]
    Train(#[from] crate::train::TrainError),
    /// Building the estimator.
    #[error("estimator: {0}")]
    Estimator(#[from] crate::estimator::thrust::EstimatorError),
    /// The calibration failed validation.
    #[error("calibration: {0}")]
    Calibration(#[from] crate::calibration::CalibrationError),
    /// Computing error figures.
    #[error("metrics: {0}")]
    Signal(#[from] crate::signal::SignalError),
    /// The exact inverter of the BEM table could not be built.
    #[error("rotor table: {0}")]
    RotorTable(#[source] crate::inverter::InverterError),
    /// A simulator record of the unseen yardstick or of `--augment` could not be made.
    #[error("simulator record {case}: {reason}")]
    Simulation {
        /// The case ([`super::simulated::SimCase::name`]).
        case: String,
        /// Why.
        reason: String,
    },
    /// An option of the unseen yardstick or of `--augment` out of its range.
    #[error("{option} = {value}: {expected}")]
    SimOption {
        /// The option.
        option: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// No record was given.
    #[error("no data records given")]
    NoRecords,
    /// Two records with different sample times.
    #[error(
        "{} has sample time {dt_s} s but {} has {first_dt_s} s: records must share one sample time",
        record.display(),
        first.display()
    )]
    MixedSampleTimes {
        /// The record that differs.
        record: PathBuf,
        /// Its sample time [s].
        dt_s: f64,
        /// The first record.
        first: PathBuf,
        /// The first record's sample time [s].
        first_dt_s: f64,
    },
    /// A record whose sample time is not the calibration's model's.
    #[error(
        "{} has sample time {dt_s} s but the calibration's model has {model_dt_s} s",
        record.display()
    )]
    ModelSampleTime {
        /// The record.
        record: PathBuf,
        /// Its sample time [s].
        dt_s: f64,
        /// The model's sample time [s].
        model_dt_s: f64,
    },
    /// A measurement asked for (`--measurement`) that a record does not hold.
    #[error("--measurement {signal}: {} has no {channel} channel", record.display())]
    MeasurementMissing {
        /// The record.
        record: PathBuf,
        /// The tower signal's name.
        signal: &'static str,
        /// Its channel.
        channel: &'static str,
    },
    /// A record without a tower signal a model structure uses.
    #[error("{} has no {signal} channel ({channel})", record.display())]
    ChannelMissing {
        /// The record.
        record: PathBuf,
        /// The tower signal's name.
        signal: &'static str,
        /// Its channel.
        channel: &'static str,
    },
    /// A record without generator torque, for the fused estimator.
    #[error(
        "{}: no generator torque channel (GenTq); the fused estimator needs it \
         (or choose --thrust-estimator akf)",
        record.display()
    )]
    NoGeneratorTorque {
        /// The record.
        record: PathBuf,
    },
    /// The deflection sensor noise is negative or not finite.
    #[error("deflection noise {std_m} m: must be finite and >= 0 [m]")]
    DeflectionNoise {
        /// The value given [m].
        std_m: f64,
    },
    /// More blades than the fused estimator's notch can count.
    #[error("rotor.number_of_blades is {count}, too many")]
    BladeCount {
        /// The turbine's blade count.
        count: usize,
    },
    /// No setting of the one-record tuning grid gave an estimate.
    #[error("no estimator setting in the tuning grid worked")]
    NoTuning,
    /// No candidate structure survived the folds and the whole-record fit.
    #[error(
        "no candidate structure worked on every left-out record and on all records: {}",
        refused.join("; ")
    )]
    NoStructure {
        /// Why each structure was refused.
        refused: Vec<String>,
    },
    /// A fold lacks the model of a structure it was asked for.
    #[error("fold {fold}: no model of {structure}")]
    FoldModelMissing {
        /// The fold (from 0).
        fold: usize,
        /// The structure's label.
        structure: String,
    },
    /// A fused setting applied to a calibration without a fused section.
    #[error("fused section missing")]
    NoFusedSection,
    /// No fused noise setting gave a finite wind on every record.
    #[error("no fused setting in the tuning grid gave a finite wind estimate on every record")]
    NoFusedSetting,
    /// No wind notch gave a finite wind with the chosen fused setting.
    #[error("the chosen fused setting gave no finite wind estimate with any wind notch")]
    NoWindNotch,
    /// ROSCO's estimate beside a record (`rosco.csv`) is unusable.
    #[error("{}: {why}", path.display())]
    RoscoEstimate {
        /// The `rosco.csv` file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
}
