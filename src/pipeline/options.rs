//! The settings of a calibration.

use crate::calibration::ThrustMethod;
use crate::model::TowerSignal;
use crate::sysid::N4sidOptions;
use serde::{Deserialize, Serialize};

/// What the inverter is trained on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum InverterData {
    /// The static BEM Ct table only.
    Table,
    /// The simulation records only (true thrust, ω, β, rotor-averaged wind).
    Records,
    /// Both: the table for coverage, the records where the turbine operates.
    Both,
}

/// Settings of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// Start-up transient dropped from every record [s].
    pub skip_start_s: f64,
    /// Tail fraction of every record held out for validation [1].
    pub validation_fraction: f64,
    /// Identification settings (order, horizon, decimation).
    pub sysid: N4sidOptions,
    /// Default thrust estimator of the calibration.
    pub method: ThrustMethod,
    /// Thrust process noise [N²/s]; `None` tunes it on the identification data.
    pub thrust_process_noise_n2_per_s: Option<f64>,
    /// RLS forgetting factor [1]; `None` tunes it (kf-rls).
    pub forgetting_factor: Option<f64>,
    /// Noise of the deflection sensor the FMU will see [m] (standard deviation). Stored in
    /// the calibration (the estimator adds it to the identified innovation covariance),
    /// and added, seeded, to the deflection of the records the tuning and the validation
    /// run on, so both see what the FMU will see. The identification uses the records as
    /// given. Default 0: the records' own noise only.
    pub deflection_noise_std_m: f64,
    /// What the inverter learns from.
    pub inverter_data: InverterData,
    /// Hidden neurons of the inverter network.
    pub hidden: usize,
    /// Seed of the training.
    pub seed: u64,
    /// Below this rotor speed the wind estimate is held [rad/s]; `None`: 60 % of the
    /// turbine's minimum rotor speed.
    pub min_rotor_speed_rad_s: Option<f64>,
    /// The tower signals the model uses as outputs; empty: chosen by cross-record
    /// validation among those every record holds (deflection alone with one record).
    pub measurements: Vec<TowerSignal>,
    /// Largest mean wind lag [s] a candidate may have to be chosen by wind RMSE.
    pub lag_limit_s: f64,
    /// Simulator records of the turbine, never seen by any stage, that the shipped
    /// calibration is scored on ([`super::unseen`]); 0 switches the yardstick off.
    pub unseen_records: usize,
    /// Length of each unseen record, after the simulated start-up [s].
    pub unseen_duration_s: f64,
    /// Seed of the first unseen record (the next ones count up).
    pub unseen_seed: u64,
    /// Simulator records of the turbine mixed into the fits ([`super::fitting`]); 0: none.
    pub augment_records: usize,
    /// Weight of the simulator records in the fits: their total length over the
    /// records' given [1] (each simulated record is made that long).
    pub augment_weight: f64,
    /// Seed of the first augmenting record (the next ones count up).
    pub augment_seed: u64,
    /// Which fits the augmenting records enter.
    pub augment_fits: AugmentFits,
}

/// The fits that `--augment` records enter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum AugmentFits {
    /// The inverter only (the rotor's aerodynamics are the BEM's in both).
    Inverter,
    /// The inverter and the tower model's identification.
    All,
}

/// The number of unseen simulator records `towerwse calibrate` makes by default.
///
/// With 12 records of 240 s the claimed mean wind RMSE of the shipped WindPACT default
/// moved by 1.2 % (standard deviation) over three seed bases (0.362, 0.369, 0.369 m/s);
/// with 6 records of 120 s by 11.9 % over four (0.366 to 0.471 m/s): too little to
/// claim a figure to within 10 %. Cost: about 21 s of CPU time.
pub const DEFAULT_UNSEEN_RECORDS: usize = 12;
/// The default length of an unseen record [s].
pub const DEFAULT_UNSEEN_DURATION_S: f64 = 240.0;
/// The default seed of the first unseen record (apart from `make-defaults`' 5000 on).
pub const DEFAULT_UNSEEN_SEED: u64 = 9001;
/// The default seed of the first augmenting record.
pub const DEFAULT_AUGMENT_SEED: u64 = 8001;

impl Default for CalibrateOptions {
    fn default() -> Self {
        CalibrateOptions {
            skip_start_s: 60.0,
            validation_fraction: 0.25,
            sysid: N4sidOptions {
                validation_fraction: 0.0,
                ..N4sidOptions::default()
            },
            method: ThrustMethod::Akf,
            thrust_process_noise_n2_per_s: None,
            forgetting_factor: None,
            deflection_noise_std_m: 0.0,
            inverter_data: InverterData::Both,
            hidden: 10,
            seed: 1,
            min_rotor_speed_rad_s: None,
            measurements: Vec::new(),
            lag_limit_s: 0.3,
            unseen_records: DEFAULT_UNSEEN_RECORDS,
            unseen_duration_s: DEFAULT_UNSEEN_DURATION_S,
            unseen_seed: DEFAULT_UNSEEN_SEED,
            augment_records: 0,
            augment_weight: 1.0,
            augment_seed: DEFAULT_AUGMENT_SEED,
            augment_fits: AugmentFits::All,
        }
    }
}
