//! The fused estimator's part of a calibration: its rotor table and drivetrain from the
//! turbine, and its noise intensities tuned by the cross-record yardstick.
//!
//! Tuning: for every record i, the tower model is identified on the *other* records
//! (leave one record out), and the fused filter with each candidate setting runs on
//! record i; the setting with the lowest mean wind RMSE over the held-out records wins.
//! With a single record there is no other record, and the tuning falls back to that
//! record (in-sample; the log says so).

use super::{id_data, run_estimator, CalibrateError, CalibrateOptions, Signals, SETTLE_S};
use crate::aero::turbine::Turbine;
use crate::aero::RotorTable;
use crate::calibration::{AeroTable, Calibration, DrivetrainInfo, FusedCalibration, ThrustMethod};
use crate::estimator::Overrides;
use crate::model::TowerModel;
use crate::sysid;

/// Wind random-walk intensities tried [m²/s³].
pub const WIND_NOISE_GRID: [f64; 5] = [0.03, 0.1, 0.3, 1.0, 3.0];
/// Thrust-bias random-walk intensities tried [N²/s].
pub const BIAS_NOISE_GRID: [f64; 4] = [1e6, 1e7, 1e8, 1e9];
/// Rotor-speed measurement noise tried [rad/s] (the model has no drivetrain torsion).
pub const SPEED_NOISE_GRID: [f64; 2] = [0.003, 0.03];

/// The fused section for `turbine` with the BEM `table` (normalised with the tip radius,
/// as [`crate::aero::rotor_table`] makes it) and untuned noise settings.
pub fn section(turbine: &Turbine, table: &RotorTable, initial_wind_m_s: f64) -> FusedCalibration {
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
        wind_process_noise_m2_per_s3: 0.3,
        thrust_bias_process_noise_n2_per_s: 1e7,
        rotor_speed_process_noise_rad2_per_s3: 1e-6,
        rotor_speed_noise_std_rad_s: 0.01,
        initial_wind_m_s: initial_wind_m_s.max(1.0),
        initial_wind_std_m_s: 3.0,
        initial_thrust_bias_std_n: 0.2 * turbine.tower.rotor_mass_kg.max(1.0) * 9.81,
    }
}

/// Refuse records without generator torque, naming the first.
pub fn require_generator_torque(records: &[Signals]) -> Result<(), CalibrateError> {
    match records
        .iter()
        .find(|s| s.generator_torque_n_m.len() != s.len())
    {
        Some(s) => Err(CalibrateError::Invalid(format!(
            "{}: no generator torque channel (GenTq or HSShftTq); the fused estimator needs it \
             (or choose --thrust-estimator akf)",
            s.path.display()
        ))),
        None => Ok(()),
    }
}

/// Tower models for the leave-one-record-out folds: `(model identified without record i,
/// i)`; a single record gives `(its own model, 0)`.
pub fn fold_models(
    cal: &Calibration,
    id_parts: &[Signals],
    val_parts: &[Signals],
    opts: &CalibrateOptions,
) -> Result<Vec<(TowerModel, usize)>, CalibrateError> {
    if id_parts.len() < 2 {
        return Ok(vec![(cal.tower_model.clone(), 0)]);
    }
    let mut out = Vec::new();
    for i in 0..id_parts.len() {
        let others = |p: &[Signals]| -> Vec<Signals> {
            p.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, s)| s.clone())
                .collect()
        };
        let id = sysid::identify_with_validation(
            &id_data(&others(id_parts)),
            &id_data(&others(val_parts)),
            &opts.sysid,
        )?;
        out.push((id.model, i));
    }
    Ok(out)
}

/// Mean held-out wind RMSE [m/s] of `cal` (method fused) over the folds.
fn score(
    cal: &Calibration,
    folds: &[(TowerModel, usize)],
    records: &[Signals],
    rho: f64,
) -> Result<f64, CalibrateError> {
    let mut total = 0.0;
    for (model, i) in folds {
        let mut c = cal.clone();
        c.tower_model = model.clone();
        let s = &records[*i];
        let e = run_estimator(&c, &Overrides::default(), s, rho)?;
        let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
        let n = s.len() - k0;
        let se: f64 = (k0..s.len())
            .map(|k| (e.wind_m_s[k] - s.wind_m_s[k]).powi(2))
            .sum();
        let rmse = (se / n.max(1) as f64).sqrt();
        total += if rmse.is_finite() {
            rmse
        } else {
            f64::INFINITY
        };
    }
    Ok(total / folds.len().max(1) as f64)
}

/// Tune the fused noise intensities of `cal` on `records` with the tower models of
/// `folds`; returns the search log (setting, mean held-out wind RMSE [m/s]).
pub fn tune(
    cal: &mut Calibration,
    folds: &[(TowerModel, usize)],
    records: &[Signals],
    rho: f64,
) -> Result<Vec<(String, f64)>, CalibrateError> {
    let mut c = cal.clone();
    c.thrust_estimator.method = ThrustMethod::Fused;
    let base = c
        .fused
        .clone()
        .ok_or_else(|| CalibrateError::Invalid("fused section missing".into()))?;
    let in_sample = folds.len() == 1 && records.len() == 1;
    let mut log = Vec::new();
    let mut best = (f64::INFINITY, base.clone());
    for &qv in &WIND_NOISE_GRID {
        for &qb in &BIAS_NOISE_GRID {
            for &sw in &SPEED_NOISE_GRID {
                let f = FusedCalibration {
                    wind_process_noise_m2_per_s3: qv,
                    thrust_bias_process_noise_n2_per_s: qb,
                    rotor_speed_noise_std_rad_s: sw,
                    ..base.clone()
                };
                c.fused = Some(f.clone());
                let r = score(&c, folds, records, rho)?;
                log.push((
                    format!(
                        "fused q_v = {qv:.3e} m²/s³, q_b = {qb:.1e} N²/s, σ_ω = {sw} rad/s{}",
                        if in_sample { " (in-sample)" } else { "" }
                    ),
                    r,
                ));
                if r < best.0 {
                    best = (r, f);
                }
            }
        }
    }
    if !best.0.is_finite() {
        return Err(CalibrateError::Invalid(
            "no fused setting in the tuning grid gave a finite wind estimate".into(),
        ));
    }
    cal.fused = Some(best.1);
    Ok(log)
}
