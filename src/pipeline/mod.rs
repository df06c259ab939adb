//! The offline half: from simulation records of a turbine to the calibration file the
//! FMU reads.
//!
//! 1. read the records ([`data`]), drop the start-up transient, hold out the tail of
//!    each record for validation;
//! 2. identify the tower model from thrust to deflection ([`crate::sysid`]);
//! 3. compute the rotor's Ct(λ, β) by BEM ([`crate::aero`]);
//! 4. train the inverter ([`crate::train`]) on the BEM table, on the records
//!    (true thrust, rotor speed, pitch and rotor-averaged wind), or both;
//! 5. tune the thrust estimator's process noise (and forgetting factor) on the
//!    identification part;
//! 6. run the complete estimator on the validation part and report its errors.

pub mod crossval;
pub mod data;
pub mod estimator_comparison;
pub mod fir;
pub mod fused;
pub mod metrics;
pub mod report;

pub use crossval::{CrossRecord, Structure};
pub use data::Signals;
pub use metrics::Metrics;

use crate::aero::turbine::Turbine;
use crate::aero::RotorTable;
use crate::calibration::{
    Calibration, FusedCalibration, Limits, ThrustEstimatorSettings, ThrustMethod, TurbineInfo,
    SCHEMA_VERSION,
};
use crate::estimator::{Measurements, Overrides, WindSpeedEstimator};
use crate::inverter::{Domain, Inverter, TableInverter};
use crate::model::{TowerModel, TowerSignal};
use crate::sysid::{self, IdData, Identification, N4sidOptions};
use crate::train::{self as tr, Dataset, DatasetOptions, Records, TrainOptions};
use serde::{Deserialize, Serialize};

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
    /// Inconsistent inputs.
    #[error("{0}")]
    Invalid(String),
}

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
}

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
        }
    }
}

/// Errors of the complete estimator on one record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The record.
    pub record: String,
    /// Thrust estimate against the true thrust [N].
    pub thrust: Metrics,
    /// Wind estimate against the reference (rotor-averaged) wind [m/s].
    pub wind: Metrics,
    /// Fraction of samples flagged valid [1].
    pub valid_fraction: f64,
}

/// The complete estimator's output over a record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EstimateSeries {
    /// Thrust [N].
    pub thrust_n: Vec<f64>,
    /// Wind [m/s].
    pub wind_m_s: Vec<f64>,
    /// Validity.
    pub valid: Vec<bool>,
}

/// Run the online estimator over `s` (same sample time as the model).
pub fn run_estimator(
    cal: &Calibration,
    overrides: &Overrides,
    s: &Signals,
    air_density_kg_m3: f64,
) -> Result<EstimateSeries, CalibrateError> {
    let mut est = WindSpeedEstimator::new(cal, overrides)?;
    let mut out = EstimateSeries::default();
    for k in 0..s.len() {
        let at = |v: &Option<Vec<f64>>| v.as_ref().map_or(0.0, |v| v[k]);
        let e = est.step(&Measurements {
            tower_top_deflection_m: s.deflection_m[k],
            tower_top_acceleration_m_s2: at(&s.acceleration_m_s2),
            tower_base_moment_n_m: at(&s.base_moment_n_m),
            generator_torque_n_m: at(&s.generator_torque_n_m),
            rotor_speed_rad_s: s.rotor_speed_rad_s[k],
            blade_pitch_rad: s.pitch_rad[k],
            air_density_kg_m3,
        });
        out.thrust_n.push(e.thrust_n);
        out.wind_m_s.push(e.wind_speed_m_s);
        out.valid.push(e.valid);
    }
    Ok(out)
}

/// Settling time dropped before errors are computed [s].
pub const SETTLE_S: f64 = 10.0;

/// Run the estimator over `s` and compare it with the record's truths (after
/// [`SETTLE_S`]).
pub fn evaluate(
    cal: &Calibration,
    overrides: &Overrides,
    s: &Signals,
    air_density_kg_m3: f64,
) -> Result<Evaluation, CalibrateError> {
    let e = run_estimator(cal, overrides, s, air_density_kg_m3)?;
    let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
    Ok(Evaluation {
        record: s
            .path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        thrust: Metrics::of(&e.thrust_n[k0..], &s.thrust_n[k0..], s.dt_s)?,
        wind: Metrics::of(&e.wind_m_s[k0..], &s.wind_m_s[k0..], s.dt_s)?,
        valid_fraction: e.valid[k0..].iter().filter(|&&v| v).count() as f64 / (s.len() - k0) as f64,
    })
}

/// One row of the inverter comparison (the paper's Table 4), on true thrust.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InverterRow {
    /// Inverter name.
    pub name: String,
    /// Mean square wind error [m²/s²].
    pub mse_m2_s2: f64,
    /// Mean absolute wind error [m/s].
    pub mae_m_s: f64,
    /// Mean wind error [m/s].
    pub bias_m_s: f64,
}

/// Everything a calibration produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The calibration file's content.
    pub calibration: Calibration,
    /// Identification result and report.
    pub identification: Identification,
    /// The BEM rotor table.
    pub rotor_table: RotorTable,
    /// Inverter training report.
    pub training: tr::TrainReport,
    /// The complete estimator on each validation part.
    pub validation: Vec<Evaluation>,
    /// The complete estimator on whole records not used for calibration (see
    /// [`evaluate_unseen`]; empty unless some were given).
    pub unseen: Vec<Evaluation>,
    /// Inverters fed the true thrust on the validation parts.
    pub inverters: Vec<InverterRow>,
    /// The tuning search: (setting, thrust RMSE on the identification part [N]).
    pub tuning: Vec<(String, f64)>,
    /// The validation signals (for plots).
    pub validation_signals: Vec<Signals>,
    /// The RBF network trained on the same data as the MLP (for comparisons).
    pub rbf: tr::RbfNetwork,
    /// The exact inverter of the BEM table.
    pub exact: TableInverter,
    /// The leave-one-record-out validation (two records or more).
    pub cross_record: Option<CrossRecord>,
}

/// The BEM table grid: λ 1..18 by 0.25, β from fine pitch to 30° by 0.5°.
pub fn rotor_table(turbine: &Turbine) -> Result<RotorTable, CalibrateError> {
    rotor_table_with(turbine, crate::aero::bem::BemOptions::default())
}

/// [`rotor_table`]'s grid with the BEM settings `options` (e.g.
/// [`crate::aero::bem::BemOptions::rosco_ccblade`]).
pub fn rotor_table_with(
    turbine: &Turbine,
    options: crate::aero::bem::BemOptions,
) -> Result<RotorTable, CalibrateError> {
    let tsr: Vec<f64> = (0..=68).map(|i| 1.0 + 0.25 * i as f64).collect();
    let p0 = turbine.operation.fine_pitch_rad.to_degrees().floor();
    let pitch: Vec<f64> = (0..=((30.0 - p0) / 0.5) as usize)
        .map(|i| (p0 + 0.5 * i as f64).to_radians())
        .collect();
    Ok(crate::aero::rotor::RotorModel::try_new(turbine, options)?.table(&tsr, &pitch)?)
}

fn records_of(parts: &[Signals], rho: f64, r: f64) -> Records {
    let cat = |f: &dyn Fn(&Signals) -> &Vec<f64>| {
        parts.iter().flat_map(|s| f(s).iter().copied()).collect()
    };
    Records {
        thrust_n: cat(&|s| &s.thrust_n),
        rotor_speed_rad_s: cat(&|s| &s.rotor_speed_rad_s),
        pitch_rad: cat(&|s| &s.pitch_rad),
        wind_m_s: cat(&|s| &s.wind_m_s),
        air_density_kg_m3: rho,
        rotor_radius_m: r,
    }
}

/// Widen a domain to cover another (per pitch, on the first domain's grid).
fn union(a: &Domain, b: &Domain) -> Domain {
    let mut d = a.clone();
    for (i, &p) in a.pitch_rad.iter().enumerate() {
        if p >= b.pitch_rad[0] && p <= b.pitch_rad[b.pitch_rad.len() - 1] {
            let (lo, hi) = b.bounds_at(p);
            d.ratio_min[i] = d.ratio_min[i].min(lo);
            d.ratio_max[i] = d.ratio_max[i].max(hi);
        }
    }
    d
}

/// What every fit of a calibration shares: the turbine's data, the BEM table's training
/// set and the options. [`Fitting::identify`], [`Fitting::fit_inverter`] and
/// [`Fitting::calibration`] are the steps one fold (or the final fit) runs.
#[derive(Debug, Clone)]
pub struct Fitting {
    /// Air density [kg/m³].
    pub air_density_kg_m3: f64,
    /// Rotor radius [m].
    pub rotor_radius_m: f64,
    /// Number of blades [1] (the fused wind notch's blade-passing frequency).
    pub blade_count: u32,
    turbine_name: String,
    min_rotor_speed_rad_s: f64,
    record_filter: tr::RecordFilter,
    table_ds: Dataset,
    table_domain: Domain,
    opts: CalibrateOptions,
    /// The fused section (rotor table, drivetrain, untuned noises) if the method is
    /// fused; its initial wind is set per fit from the records.
    fused: Option<FusedCalibration>,
}

/// Samples between two record rows the inverter trains on: at 80 Hz, 10 Hz is plenty
/// for the (slow) operating point, and LM's cost grows with the rows.
pub const INVERTER_RECORD_STRIDE: usize = 8;

impl Fitting {
    /// Prepare the fits of `turbine` with its BEM table.
    pub fn new(
        turbine: &Turbine,
        rotor_table: &RotorTable,
        opts: &CalibrateOptions,
    ) -> Result<Fitting, CalibrateError> {
        let ds_opts = DatasetOptions {
            tsr_min: 1.5,
            tsr_max: 17.0,
            pitch_min_rad: Some(rotor_table.pitch_rad[0]),
            pitch_max_rad: Some(rotor_table.pitch_rad[rotor_table.pitch_rad.len() - 1]),
            ct_min: Some(0.0),
            ..DatasetOptions::default()
        };
        let (table_ds, table_domain) = tr::dataset_from_table(rotor_table, &ds_opts)?;
        Ok(Fitting {
            air_density_kg_m3: turbine.environment.air_density_kg_m3,
            rotor_radius_m: turbine.rotor.rotor_radius_m,
            blade_count: u32::try_from(turbine.rotor.number_of_blades).map_err(|_| {
                CalibrateError::Invalid(format!(
                    "rotor.number_of_blades is {}, too many",
                    turbine.rotor.number_of_blades
                ))
            })?,
            turbine_name: turbine.name.clone(),
            min_rotor_speed_rad_s: opts
                .min_rotor_speed_rad_s
                .unwrap_or(0.6 * turbine.operation.min_rotor_speed_rad_s),
            record_filter: tr::RecordFilter {
                min_rotor_speed_rad_s: 0.5 * turbine.operation.min_rotor_speed_rad_s,
                min_wind_m_s: 1.0,
                tsr_min: ds_opts.tsr_min,
                tsr_max: ds_opts.tsr_max,
                domain: None,
            },
            table_ds,
            table_domain,
            opts: opts.clone(),
            fused: (opts.method == ThrustMethod::Fused)
                .then(|| fused::section(turbine, rotor_table, 10.0)),
        })
    }

    /// The two-stage method of the fits: the options' method, or akf when that is fused
    /// (a fused calibration keeps tuned two-stage settings, for the FMU's
    /// `thrust_estimator` parameter).
    pub fn two_stage_method(&self) -> ThrustMethod {
        match self.opts.method {
            ThrustMethod::Fused => ThrustMethod::Akf,
            m => m,
        }
    }

    /// The fused section for fits on `parts` (initial wind: their mean wind), if the
    /// method is fused.
    pub fn fused_section(&self, parts: &[Signals]) -> Option<FusedCalibration> {
        self.fused.clone().map(|f| FusedCalibration {
            initial_wind_m_s: mean_wind(parts).max(1.0),
            ..f
        })
    }

    /// Train the inverter on the records `parts` (and the table, per the options):
    /// the inverter, its training report and the data set it learnt from.
    pub fn fit_inverter(
        &self,
        parts: &[Signals],
    ) -> Result<(Inverter, tr::TrainReport, Dataset), CalibrateError> {
        let strided: Vec<Signals> = parts
            .iter()
            .map(|s| s.strided(INVERTER_RECORD_STRIDE))
            .collect();
        let rec = records_of(&strided, self.air_density_kg_m3, self.rotor_radius_m);
        let (ds, domain): (Dataset, Domain) = match self.opts.inverter_data {
            InverterData::Table => (self.table_ds.clone(), self.table_domain.clone()),
            InverterData::Records => {
                let (d, _) = tr::dataset_from_records(&rec, &self.record_filter)?;
                let dom = tr::domain_of_samples(&d, 0.5f64.to_radians())?;
                (d, dom)
            }
            InverterData::Both => {
                let (d, _) = tr::dataset_from_records(&rec, &self.record_filter)?;
                let dom = tr::domain_of_samples(&d, 0.5f64.to_radians())?;
                // The records carry the dynamic rotor's behaviour; weigh them as much as
                // the whole table.
                let w = self.table_ds.len() as f64 / d.len().max(1) as f64;
                (
                    Dataset::combine(&[(&self.table_ds, 1.0), (&d, w.max(1.0))])?,
                    union(&self.table_domain, &dom),
                )
            }
        };
        let train_opts = TrainOptions {
            hidden: self.opts.hidden,
            seed: self.opts.seed,
            ..TrainOptions::default()
        };
        let (network, training) = tr::train_mlp(&ds, &train_opts)?;
        Ok((Inverter::Mlp { network, domain }, training, ds))
    }

    /// Identify the tower model of `structure` on the records `parts` (all of each).
    ///
    /// A model that a calibration could not hold (for example an innovation covariance
    /// that is not positive definite) is an error here, so that the structure is refused
    /// where it is fitted rather than when the calibration is assembled.
    pub fn identify(
        &self,
        parts: &[Signals],
        structure: &Structure,
    ) -> Result<Identification, CalibrateError> {
        let data = id_data_of(parts, &structure.signals)?;
        let opts = N4sidOptions {
            order: structure.order,
            validation_fraction: 0.0,
            ..self.opts.sysid.clone()
        };
        let id = sysid::identify(&data, &opts)?;
        crate::calibration::validate_model(&id.model)?;
        Ok(id)
    }

    /// A validated calibration from a model, an inverter and the estimator settings.
    pub fn calibration(
        &self,
        model: TowerModel,
        inverter: Inverter,
        initial_thrust_n: f64,
        q_n2_per_s: f64,
        gamma: f64,
    ) -> Result<Calibration, CalibrateError> {
        let mut cal = Calibration {
            schema_version: SCHEMA_VERSION,
            turbine: TurbineInfo {
                name: self.turbine_name.clone(),
                rotor_radius_m: self.rotor_radius_m,
            },
            tower_model: model,
            thrust_estimator: ThrustEstimatorSettings {
                method: self.two_stage_method(),
                forgetting_factor: gamma,
                thrust_process_noise_n2_per_s: q_n2_per_s,
                deflection_noise_std_m: self.opts.deflection_noise_std_m,
                initial_thrust_n,
                initial_thrust_std_n: initial_thrust_n.abs().max(1.0),
            },
            inverter,
            limits: Limits {
                min_rotor_speed_rad_s: self.min_rotor_speed_rad_s,
            },
            fused: None,
            provenance: serde_json::Value::Null,
        };
        cal.validate()?;
        Ok(cal)
    }
}

/// Mean thrust over records [N].
pub fn mean_thrust(parts: &[Signals]) -> f64 {
    signal_mean(
        &parts
            .iter()
            .flat_map(|s| s.thrust_n.iter().copied())
            .collect::<Vec<_>>(),
    )
}

/// Mean reference wind over records [m/s].
pub fn mean_wind(parts: &[Signals]) -> f64 {
    signal_mean(
        &parts
            .iter()
            .flat_map(|s| s.wind_m_s.iter().copied())
            .collect::<Vec<_>>(),
    )
}

/// Wind and thrust figures of an estimate, cheap enough for a search: after the
/// settling time, on every fourth sample, lags searched up to 2 s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FastScore {
    /// Thrust correlation [1].
    pub thrust_corr: f64,
    /// Wind RMSE [m/s].
    pub wind_rmse: f64,
    /// Wind correlation [1].
    pub wind_corr: f64,
    /// Wind lag [s].
    pub wind_lag_s: f64,
}

impl FastScore {
    /// Add `s / n` (for a mean over `n` records).
    pub fn add(&mut self, s: &FastScore, n: usize) {
        let n = n.max(1) as f64;
        self.thrust_corr += s.thrust_corr / n;
        self.wind_rmse += s.wind_rmse / n;
        self.wind_corr += s.wind_corr / n;
        self.wind_lag_s += s.wind_lag_s / n;
    }
}

/// The [`FastScore`] of `e` against the truths of `s`.
pub fn fast_score(e: &EstimateSeries, s: &Signals) -> Result<FastScore, CalibrateError> {
    const STEP: usize = 4;
    let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
    let dec = |v: &[f64]| -> Vec<f64> { v[k0..].iter().step_by(STEP).copied().collect() };
    let (we, wt) = (dec(&e.wind_m_s), dec(&s.wind_m_s));
    let dt = s.dt_s * STEP as f64;
    let max_lag = 2.0f64.min(0.5 * we.len() as f64 * dt - dt).max(0.0);
    let score = FastScore {
        thrust_corr: crate::signal::correlation(&dec(&e.thrust_n), &dec(&s.thrust_n))?,
        wind_rmse: crate::signal::rmse(&we, &wt)?,
        wind_corr: crate::signal::correlation(&we, &wt)?,
        wind_lag_s: crate::signal::lag_s(&we, &wt, dt, max_lag)?,
    };
    Ok(if score.wind_rmse.is_finite() {
        score
    } else {
        FastScore {
            wind_rmse: f64::INFINITY,
            ..score
        }
    })
}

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
/// calibration is then fitted on all the records, whole. With one record, the tail
/// `validation_fraction` is held out, the order is the identification's automatic
/// choice, q is tuned on the head and the tail is the validation.
pub fn calibrate(
    turbine: &Turbine,
    records: &[Signals],
    opts: &CalibrateOptions,
    progress: &dyn Fn(&str),
) -> Result<Outcome, CalibrateError> {
    let first = records
        .first()
        .ok_or_else(|| CalibrateError::Invalid("no data records given".into()))?;
    let dt = first.dt_s;
    if let Some(s) = records.iter().find(|s| (s.dt_s - dt).abs() > 1e-9 * dt) {
        return Err(CalibrateError::Invalid(format!(
            "{} has sample time {} s but {} has {} s: records must share one sample time",
            s.path.display(),
            s.dt_s,
            first.path.display(),
            dt
        )));
    }
    for m in &opts.measurements {
        if let Some(s) = records.iter().find(|s| s.tower(*m).is_none()) {
            return Err(CalibrateError::Invalid(format!(
                "--measurement {}: {} has no {} channel",
                m.name(),
                s.path.display(),
                m.channel()
            )));
        }
    }
    if opts.method == ThrustMethod::Fused {
        fused::require_generator_torque(records)?;
    }
    let rho = turbine.environment.air_density_kg_m3;
    let radius = turbine.rotor.rotor_radius_m;
    progress("computing the BEM rotor table");
    let rotor_table = rotor_table(turbine)?;
    let fitting = Fitting::new(turbine, &rotor_table, opts)?;
    // What the FMU will measure: the records' deflection plus the sensor noise.
    let noisy = |parts: &[Signals], seed: u64| -> Result<Vec<Signals>, CalibrateError> {
        parts
            .iter()
            .enumerate()
            .map(|(k, s)| s.with_deflection_noise(opts.deflection_noise_std_m, seed + k as u64))
            .collect()
    };

    let (cal, identification, training, ds, validation, val_parts, tuning, cross) = if records.len()
        >= 2
    {
        let (cross, identification) = crossval::cross_record(
            &fitting,
            records,
            &noisy(records, opts.seed + 1000)?,
            opts,
            progress,
        )?;
        progress(&format!(
            "fitting the shipped calibration on all records ({})",
            cross.structure.label()
        ));
        let (inverter, training, ds) = fitting.fit_inverter(records)?;
        let mut cal = fitting.calibration(
            identification.model.clone(),
            inverter,
            mean_thrust(records),
            cross.q_n2_per_s,
            cross.gamma,
        )?;
        let mut validation: Vec<Evaluation> =
            cross.rows.iter().map(|r| r.estimator.clone()).collect();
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
            cal.fused = fitting.fused_section(records);
            fused::finish(&mut cal, &fc.noise, fc.thrust_output, fc.wind_notch)?;
            validation = fc.rows.clone();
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
        (
            cal,
            identification,
            training,
            ds,
            validation,
            noisy(records, opts.seed + 1000)?,
            tuning,
            Some(cross),
        )
    } else {
        let (id_parts, val_parts): (Vec<Signals>, Vec<Signals>) = records
            .iter()
            .map(|s| s.split_tail(opts.validation_fraction))
            .unzip();
        progress("identifying the tower model (N4SID)");
        let signals = if opts.measurements.is_empty() {
            vec![TowerSignal::Deflection]
        } else {
            opts.measurements.clone()
        };
        let (id_d, val_d) = (
            id_data_of(&id_parts, &signals)?,
            id_data_of(&val_parts, &signals)?,
        );
        let identification = sysid::identify_with_validation(&id_d, &val_d, &opts.sysid)?;
        progress("training the inverter (Levenberg-Marquardt)");
        let (inverter, training, ds) = fitting.fit_inverter(&id_parts)?;
        let mut cal = fitting.calibration(
            identification.model.clone(),
            inverter,
            mean_thrust(&id_parts),
            opts.thrust_process_noise_n2_per_s.unwrap_or(1e9),
            opts.forgetting_factor.unwrap_or(0.97),
        )?;
        progress("tuning the thrust estimator");
        let noisy_id = noisy(&id_parts, opts.seed)?;
        let mut tuning = tune(&mut cal, &noisy_id, opts, rho)?;
        if let Some(section) = fitting.fused_section(&id_parts) {
            // One record: no other record to score on, so the fused settings are tuned
            // on the head of the record with its own model (in-sample).
            progress("tuning the fused estimator (in-sample: one record)");
            cal.fused = Some(section);
            let pairs: Vec<(&Calibration, &Signals)> = noisy_id.iter().map(|s| (&cal, s)).collect();
            let fc = fused::cross_tune(&pairs, rho, opts.lag_limit_s, fitting.blade_count)?;
            tuning.extend(
                fc.candidates
                    .iter()
                    .map(|c| (format!("{} (in-sample)", c.noise.label()), c.wind_rmse_m_s)),
            );
            tuning.extend(
                fc.notch_candidates
                    .iter()
                    .map(|n| (format!("{} (in-sample)", n.label()), n.score.wind_rmse_m_s)),
            );
            tuning.push((
                format!(
                    "fused thrust output {} (in-sample thrust corr: filter {:.3}, akf {:.3})",
                    fc.thrust_output.name(),
                    fc.thrust_output_corr[0],
                    fc.thrust_output_corr[1]
                ),
                fc.candidates[0].wind_rmse_m_s,
            ));
            fused::finish(&mut cal, &fc.noise, fc.thrust_output, fc.wind_notch)?;
        }
        progress("validating on the held-out data");
        let val_parts = noisy(&val_parts, opts.seed + 1000)?;
        let mut validation = Vec::new();
        for s in &val_parts {
            validation.push(evaluate(&cal, &Overrides::default(), s, rho)?);
        }
        (
            cal,
            identification,
            training,
            ds,
            validation,
            val_parts,
            tuning,
            None,
        )
    };
    let mut cal = cal;
    let exact = TableInverter::from_rotor_table(&rotor_table)
        .map_err(|e| CalibrateError::Invalid(format!("rotor table: {e}")))?;
    let (rbf, _) = tr::train_rbf(
        &ds,
        &tr::RbfOptions {
            seed: opts.seed,
            ..tr::RbfOptions::default()
        },
    )?;
    let inverters = compare_inverters(&cal, &exact, &rbf, &records_of(&val_parts, rho, radius))?;
    cal.provenance = serde_json::json!({
        "tool": concat!("towerwse ", env!("CARGO_PKG_VERSION")),
        "turbine": turbine.name,
        "data": records.iter().map(|s| s.path.display().to_string()).collect::<Vec<_>>(),
        "skip_start_s": opts.skip_start_s,
        "validation_fraction": opts.validation_fraction,
        "deflection_noise_std_m": opts.deflection_noise_std_m,
        "sysid": serde_json::to_value(&opts.sysid).unwrap_or_default(),
        "inverter_data": opts.inverter_data,
        "hidden_neurons": opts.hidden,
        "seed": opts.seed,
        "inputs": cal.inputs(),
        "identified_modes": identification.report.modes,
        "validation": if cross.is_some() { "leave-one-record-out" } else { "held-out tail" },
        "validation_results": validation,
        "cross_record": cross.as_ref().map(|c| serde_json::json!({
            "structure": c.structure.label(),
            "mean": c.mean(),
            "fir_thrust_corr": c.fir_thrust_corr(),
            "lag_limit_s": c.lag_limit_s,
        })),
    });
    Ok(Outcome {
        calibration: cal,
        identification,
        rotor_table,
        training,
        validation,
        unseen: Vec::new(),
        inverters,
        tuning,
        validation_signals: val_parts,
        rbf,
        exact,
        cross_record: cross,
    })
}

/// Run the calibrated estimator on whole records not used for calibration (with the
/// calibration's deflection sensor noise added, seeded from `seed`) and store the errors
/// in `outcome.unseen`, in the order given.
pub fn evaluate_unseen(
    outcome: &mut Outcome,
    records: &[Signals],
    air_density_kg_m3: f64,
    seed: u64,
) -> Result<(), CalibrateError> {
    let cal = &outcome.calibration;
    let dt = cal.tower_model.sample_time_s;
    let sigma = cal.thrust_estimator.deflection_noise_std_m;
    for (k, s) in records.iter().enumerate() {
        if (s.dt_s - dt).abs() > 1e-9 * dt {
            return Err(CalibrateError::Invalid(format!(
                "{} has sample time {} s but the calibration's model has {} s",
                s.path.display(),
                s.dt_s,
                dt
            )));
        }
        let noisy = s.with_deflection_noise(sigma, seed + 2000 + k as u64)?;
        let e = evaluate(cal, &Overrides::default(), &noisy, air_density_kg_m3)?;
        outcome.unseen.push(e);
    }
    Ok(())
}

/// Identification data (thrust to tower-top deflection) from signal records.
pub fn id_data(parts: &[Signals]) -> IdData {
    IdData {
        u: parts.iter().map(|s| s.thrust_n.clone()).collect(),
        y: parts.iter().map(|s| vec![s.deflection_m.clone()]).collect(),
        ts: parts.first().map_or(0.0, |s| s.dt_s),
        output_channels: vec![TowerSignal::Deflection.channel().into()],
    }
}

/// Identification data from thrust to the tower `signals` (model outputs, in order);
/// fails naming the record that lacks one.
pub fn id_data_of(parts: &[Signals], signals: &[TowerSignal]) -> Result<IdData, CalibrateError> {
    let mut y = Vec::new();
    for s in parts {
        let mut ys = Vec::new();
        for &t in signals {
            ys.push(
                s.tower(t)
                    .ok_or_else(|| {
                        CalibrateError::Invalid(format!(
                            "{} has no {} channel ({})",
                            s.path.display(),
                            t.name(),
                            t.channel()
                        ))
                    })?
                    .to_vec(),
            );
        }
        y.push(ys);
    }
    Ok(IdData {
        u: parts.iter().map(|s| s.thrust_n.clone()).collect(),
        y,
        ts: parts.first().map_or(0.0, |s| s.dt_s),
        output_channels: signals.iter().map(|t| t.channel().to_string()).collect(),
    })
}

fn signal_mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// Choose the process noise (and forgetting factor) that minimise the thrust RMSE on the
/// identification part. The grid spans 1e-3 to 1e4 times the empirical random-walk
/// intensity of the thrust, `q0 = var(ΔT) / Ts`, in half decades.
fn tune(
    cal: &mut Calibration,
    parts: &[Signals],
    opts: &CalibrateOptions,
    rho: f64,
) -> Result<Vec<(String, f64)>, CalibrateError> {
    let dt = cal.tower_model.sample_time_s;
    let diffs: Vec<f64> = parts
        .iter()
        .flat_map(|s| s.thrust_n.windows(2).map(|w| w[1] - w[0]))
        .collect();
    let m = signal_mean(&diffs);
    let q0 = (diffs.iter().map(|d| (d - m).powi(2)).sum::<f64>() / diffs.len().max(1) as f64 / dt)
        .max(1.0);
    let qs: Vec<f64> = match opts.thrust_process_noise_n2_per_s {
        Some(q) => vec![q],
        // Half decades from 1e-3 to 1e4 times q0: noise-free simulation records favour
        // the top of the range, noisy sensors the bottom.
        None => (-6..=8).map(|k| q0 * 10f64.powf(k as f64 / 2.0)).collect(),
    };
    let gammas: Vec<f64> = match (opts.method, opts.forgetting_factor) {
        (_, Some(g)) => vec![g],
        (ThrustMethod::Akf | ThrustMethod::Fused, None) => {
            vec![cal.thrust_estimator.forgetting_factor]
        }
        (ThrustMethod::KfRls, None) => vec![0.9, 0.95, 0.97, 0.99],
    };
    let mut log = Vec::new();
    let mut best = (f64::INFINITY, qs[0], gammas[0]);
    for &q in &qs {
        for &g in &gammas {
            let o = Overrides {
                thrust_process_noise_n2_per_s: Some(q),
                forgetting_factor: Some(g),
                ..Overrides::default()
            };
            let mut se = 0.0;
            let mut n = 0usize;
            let mut ok = true;
            for s in parts {
                match run_estimator(cal, &o, s, rho) {
                    Ok(e) => {
                        let k0 = ((SETTLE_S / dt) as usize).min(s.len() / 2);
                        for k in k0..s.len() {
                            se += (e.thrust_n[k] - s.thrust_n[k]).powi(2);
                            n += 1;
                        }
                    }
                    Err(_) => ok = false,
                }
            }
            let rmse = if ok && n > 0 {
                (se / n as f64).sqrt()
            } else {
                f64::INFINITY
            };
            log.push((format!("q = {q:.3e} N²/s, γ = {g}"), rmse));
            if rmse < best.0 {
                best = (rmse, q, g);
            }
        }
    }
    if !best.0.is_finite() {
        return Err(CalibrateError::Invalid(
            "no estimator setting in the tuning grid worked".into(),
        ));
    }
    cal.thrust_estimator.thrust_process_noise_n2_per_s = best.1;
    cal.thrust_estimator.forgetting_factor = best.2;
    Ok(log)
}

/// Feed true thrust, rotor speed and pitch to the calibration's MLP, the RBF network
/// and the exact BEM table inverter, and compare their wind with `rec.wind_m_s` (the
/// paper's Table 4).
pub fn compare_inverters(
    cal: &Calibration,
    exact: &TableInverter,
    rbf: &tr::RbfNetwork,
    rec: &Records,
) -> Result<Vec<InverterRow>, CalibrateError> {
    let filter = tr::RecordFilter {
        min_rotor_speed_rad_s: cal.limits.min_rotor_speed_rad_s,
        ..tr::RecordFilter::default()
    };
    let models: Vec<(&str, &dyn tr::TsrModel)> = vec![
        ("MLP", &cal.inverter),
        ("RBF", rbf),
        ("BEM table (exact)", exact),
    ];
    let cmp = tr::compare(rec, &filter, &models)?;
    Ok(cmp
        .rows
        .into_iter()
        .map(|r| InverterRow {
            name: r.name,
            mse_m2_s2: r.mse_m2_s2,
            mae_m_s: r.mae_m_s,
            bias_m_s: r.bias_m_s,
        })
        .collect())
}

/// Records for [`compare_inverters`] from signals, with `wind` as the truth.
pub fn records_for(parts: &[Signals], rho: f64, radius: f64) -> Records {
    records_of(parts, rho, radius)
}
