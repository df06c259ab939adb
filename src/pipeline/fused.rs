//! The fused estimator's part of a calibration: its rotor table and drivetrain from the
//! turbine, and its noise intensities chosen by the cross-record yardstick.
//!
//! Tuning (two records or more): every fold's tower model and inverter are the ones the
//! leave-one-record-out validation ([`super::crossval`]) fitted on the *other* records for
//! the chosen structure; the fused filter with each candidate setting runs on the record
//! left out. The setting with the lowest mean wind RMSE among those whose mean wind lag is
//! within the lag limit wins (the smallest lag if none is), as for the two-stage
//! estimator. With a single record there is no other record: the tuning runs on the
//! head of that record with its own model (in-sample; the log says so).

use super::{evaluate, fast_score, run_estimator, CalibrateError, Evaluation, FastScore, Signals};
use crate::aero::turbine::Turbine;
use crate::aero::RotorTable;
use crate::calibration::{AeroTable, Calibration, DrivetrainInfo, FusedCalibration, ThrustMethod};
use crate::estimator::Overrides;
use serde::{Deserialize, Serialize};

/// Wind random-walk intensities tried [m²/s³].
pub const WIND_NOISE_GRID: [f64; 5] = [0.03, 0.1, 0.3, 1.0, 3.0];
/// Thrust-bias random-walk intensities tried [N²/s].
pub const BIAS_NOISE_GRID: [f64; 4] = [1e6, 1e7, 1e8, 1e9];
/// Rotor-speed measurement noise tried [rad/s] (the model has no drivetrain torsion).
pub const SPEED_NOISE_GRID: [f64; 2] = [0.003, 0.03];

/// The noise intensities the tuning chooses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FusedNoise {
    /// Wind random-walk intensity [m²/s³].
    pub wind_process_noise_m2_per_s3: f64,
    /// Thrust-bias random-walk intensity [N²/s].
    pub thrust_bias_process_noise_n2_per_s: f64,
    /// Rotor-speed measurement noise [rad/s].
    pub rotor_speed_noise_std_rad_s: f64,
}

impl FusedNoise {
    /// `f` with these intensities.
    pub fn apply(&self, f: &FusedCalibration) -> FusedCalibration {
        FusedCalibration {
            wind_process_noise_m2_per_s3: self.wind_process_noise_m2_per_s3,
            thrust_bias_process_noise_n2_per_s: self.thrust_bias_process_noise_n2_per_s,
            rotor_speed_noise_std_rad_s: self.rotor_speed_noise_std_rad_s,
            ..f.clone()
        }
    }

    /// A short label.
    pub fn label(&self) -> String {
        format!(
            "fused q_v = {:.3e} m²/s³, q_b = {:.1e} N²/s, σ_ω = {} rad/s",
            self.wind_process_noise_m2_per_s3,
            self.thrust_bias_process_noise_n2_per_s,
            self.rotor_speed_noise_std_rad_s
        )
    }
}

/// The candidate settings: every combination of the grids.
pub fn grid() -> Vec<FusedNoise> {
    let mut v = Vec::new();
    for &qv in &WIND_NOISE_GRID {
        for &qb in &BIAS_NOISE_GRID {
            for &sw in &SPEED_NOISE_GRID {
                v.push(FusedNoise {
                    wind_process_noise_m2_per_s3: qv,
                    thrust_bias_process_noise_n2_per_s: qb,
                    rotor_speed_noise_std_rad_s: sw,
                });
            }
        }
    }
    v
}

/// The mean cross-record score of one fused setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FusedCandidate {
    /// The setting.
    pub noise: FusedNoise,
    /// Mean thrust correlation over the left-out records [1].
    pub thrust_corr: f64,
    /// Mean wind RMSE [m/s].
    pub wind_rmse_m_s: f64,
    /// Mean wind correlation [1].
    pub wind_corr: f64,
    /// Mean wind lag [s].
    pub wind_lag_s: f64,
}

/// The fused estimator's cross-record validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FusedCross {
    /// The chosen setting.
    pub noise: FusedNoise,
    /// Every setting scored, best first (within the lag limit first).
    pub candidates: Vec<FusedCandidate>,
    /// The chosen setting on each left-out record, in the order given.
    pub rows: Vec<Evaluation>,
}

impl FusedCross {
    /// Mean figures: `[thrust corr, wind RMSE, wind bias, wind corr, wind lag]`.
    pub fn mean(&self) -> [f64; 5] {
        super::crossval::mean_of(&self.rows.iter().collect::<Vec<_>>())
    }
}

/// The fused section for `turbine` with the BEM `table` (normalised with the tip radius,
/// as [`super::rotor_table`] makes it) and untuned noise settings.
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
    match records.iter().find(|s| s.generator_torque_n_m.is_none()) {
        Some(s) => Err(CalibrateError::Invalid(format!(
            "{}: no generator torque channel (GenTq); the fused estimator needs it \
             (or choose --thrust-estimator akf)",
            s.path.display()
        ))),
        None => Ok(()),
    }
}

/// `cal` (whose `fused` section is set) switched to the fused estimator with `noise`.
fn with_noise(cal: &Calibration, noise: &FusedNoise) -> Result<Calibration, CalibrateError> {
    let mut c = cal.clone();
    let f = c
        .fused
        .as_ref()
        .ok_or_else(|| CalibrateError::Invalid("fused section missing".into()))?;
    c.fused = Some(noise.apply(f));
    c.thrust_estimator.method = ThrustMethod::Fused;
    c.validate()?;
    Ok(c)
}

/// Score every setting of [`grid`]: for each, the mean [`FastScore`] over the pairs
/// `(calibration, record)` (each calibration fitted without its record). Settings whose
/// estimate fails or is not finite on some record are dropped. Best first.
pub fn score_grid(
    pairs: &[(&Calibration, &Signals)],
    rho: f64,
    lag_limit_s: f64,
) -> Result<Vec<FusedCandidate>, CalibrateError> {
    let mut out = Vec::new();
    for noise in grid() {
        let mut acc = FastScore::default();
        let mut ok = true;
        for (cal, s) in pairs {
            let c = with_noise(cal, &noise)?;
            match run_estimator(&c, &Overrides::default(), s, rho).and_then(|e| fast_score(&e, s)) {
                Ok(f) if f.wind_rmse.is_finite() => acc.add(&f, pairs.len()),
                _ => {
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            out.push(FusedCandidate {
                noise,
                thrust_corr: acc.thrust_corr,
                wind_rmse_m_s: acc.wind_rmse,
                wind_corr: acc.wind_corr,
                wind_lag_s: acc.wind_lag_s,
            });
        }
    }
    // Within the lag limit first, then by wind RMSE; if none is within, the smallest lag
    // first.
    let any_within = out.iter().any(|c| c.wind_lag_s.abs() <= lag_limit_s);
    out.sort_by(|a, b| {
        let la = a.wind_lag_s.abs() > lag_limit_s;
        let lb = b.wind_lag_s.abs() > lag_limit_s;
        if any_within {
            la.cmp(&lb)
                .then(a.wind_rmse_m_s.total_cmp(&b.wind_rmse_m_s))
        } else {
            a.wind_lag_s.abs().total_cmp(&b.wind_lag_s.abs())
        }
    });
    if out.is_empty() {
        return Err(CalibrateError::Invalid(
            "no fused setting in the tuning grid gave a finite wind estimate on every record"
                .into(),
        ));
    }
    Ok(out)
}

/// Leave-one-record-out tuning: `pairs[i]` is the calibration fitted without record
/// `i` (with its `fused` section) and record `i`.
pub fn cross_tune(
    pairs: &[(&Calibration, &Signals)],
    rho: f64,
    lag_limit_s: f64,
) -> Result<FusedCross, CalibrateError> {
    let candidates = score_grid(pairs, rho, lag_limit_s)?;
    let noise = candidates[0].noise;
    let mut rows = Vec::new();
    for (cal, s) in pairs {
        rows.push(evaluate(
            &with_noise(cal, &noise)?,
            &Overrides::default(),
            s,
            rho,
        )?);
    }
    Ok(FusedCross {
        noise,
        candidates,
        rows,
    })
}

/// Switch `cal` (its `fused` section set) to the fused estimator with `noise`.
pub fn finish(cal: &mut Calibration, noise: &FusedNoise) -> Result<(), CalibrateError> {
    *cal = with_noise(cal, noise)?;
    Ok(())
}
