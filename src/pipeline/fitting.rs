//! The fit steps one fold, or the final fit, runs on its records: the tower model's
//! identification, the inverter's training and the calibration assembled from them
//! (with the BEM rotor table they share). A tool of the fold fits ([`super::folds`]) and
//! of the final fit ([`super::final_fit`]); it imports no stage.

use super::candidates::Structure;
use super::error::CalibrateError;
use super::options::{AugmentFits, CalibrateOptions, InverterData};
use super::records::{id_data_of, mean_wind, records_for};
use super::Signals;
use crate::aero::turbine::Turbine;
use crate::aero::RotorTable;
use crate::calibration::{
    AeroTable, Calibration, DrivetrainInfo, FusedCalibration, Limits, ThrustEstimatorSettings,
    ThrustMethod, ThrustOutput, TurbineInfo, SCHEMA_VERSION,
};
use crate::inverter::{Domain, Inverter};
use crate::model::TowerModel;
use crate::sysid::{self, Identification, N4sidOptions};
use crate::train::{self as tr, Dataset, DatasetOptions, TrainOptions};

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
    /// Simulator records mixed into every fit (`--augment`), and which fits.
    augment: Vec<Signals>,
    augment_fits: AugmentFits,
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
                CalibrateError::BladeCount {
                    count: turbine.rotor.number_of_blades,
                }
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
                .then(|| fused_section(turbine, rotor_table, 10.0)),
            augment: Vec::new(),
            augment_fits: opts.augment_fits,
        })
    }

    /// The same fits with the simulator records `augment` mixed into every inverter
    /// training and, with [`AugmentFits::All`], every identification (each fold's and the
    /// final one). They are never scored on.
    pub fn with_augment(self, augment: Vec<Signals>) -> Fitting {
        Fitting { augment, ..self }
    }

    /// The augmenting records.
    pub fn augment(&self) -> &[Signals] {
        &self.augment
    }

    /// `parts` and the augmenting records if `enter`.
    fn mixed(&self, parts: &[Signals], enter: bool) -> Vec<Signals> {
        let mut v = parts.to_vec();
        if enter {
            v.extend(self.augment.iter().cloned());
        }
        v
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
        let strided: Vec<Signals> = self
            .mixed(parts, true)
            .iter()
            .map(|s| s.strided(INVERTER_RECORD_STRIDE))
            .collect();
        let rec = records_for(&strided, self.air_density_kg_m3, self.rotor_radius_m);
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
        let mixed = self.mixed(parts, self.augment_fits == AugmentFits::All);
        let data = id_data_of(&mixed, &structure.signals)?;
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

/// The fused section for `turbine` with the BEM `table` (normalised with the tip radius,
/// as [`rotor_table`] makes it) and untuned noise settings.
pub fn fused_section(
    turbine: &Turbine,
    table: &RotorTable,
    initial_wind_m_s: f64,
) -> FusedCalibration {
    let d = &turbine.drivetrain;
    FusedCalibration {
        rotor_table: AeroTable {
            tsr: table.tsr.clone(),
            pitch_rad: table.pitch_rad.clone(),
            ct: table.ct.clone(),
            cq: table.cq.clone(),
        },
        drivetrain: DrivetrainInfo {
            inertia_kg_m2: d.rotor_inertia_kg_m2
                + d.gearbox_ratio.powi(2) * d.generator_inertia_hss_kg_m2,
            gearbox_ratio: d.gearbox_ratio,
            gearbox_efficiency: d.gearbox_efficiency,
        },
        wind_process_noise_m2_per_s3: 3.0,
        thrust_bias_process_noise_n2_per_s: 1e10,
        rotor_speed_process_noise_rad2_per_s3: 3e-4,
        rotor_speed_noise_std_rad_s: 2e-3,
        initial_wind_m_s: initial_wind_m_s.max(1.0),
        initial_wind_std_m_s: 3.0,
        initial_thrust_bias_std_n: 0.2 * turbine.tower.rotor_mass_kg.max(1.0) * 9.81,
        wind_time_constant_s: None,
        thrust_output: ThrustOutput::Filter,
        wind_notch: None,
    }
}
