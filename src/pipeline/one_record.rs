//! Stage 6 with a single record: no other record to score on, so the record's tail
//! (`validation_fraction`) is held out. The tower model is identified on the head (the
//! order is the identification's automatic choice), q (and γ) are tuned there by the
//! thrust RMSE, the fused settings in-sample on the head, and the tail is the validation.

use super::error::CalibrateError;
use super::estimate::{evaluate, run_estimator, SETTLE_S};
use super::final_fit::FinalFit;
use super::fitting::Fitting;
use super::fused;
use super::options::CalibrateOptions;
use super::records::{id_data_of, mean_thrust, noisy, signal_mean};
use super::Signals;
use crate::calibration::{Calibration, ThrustMethod};
use crate::estimator::Overrides;
use crate::model::TowerSignal;
use crate::sysid;

/// Fit a calibration on the heads of `records` and validate it on their tails.
pub fn fit(
    fitting: &Fitting,
    records: &[Signals],
    opts: &CalibrateOptions,
    progress: &dyn Fn(&str),
) -> Result<FinalFit, CalibrateError> {
    let rho = fitting.air_density_kg_m3;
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
    let (inverter, training, dataset) = fitting.fit_inverter(&id_parts)?;
    let mut cal = fitting.calibration(
        identification.model.clone(),
        inverter,
        mean_thrust(&id_parts),
        opts.thrust_process_noise_n2_per_s.unwrap_or(1e9),
        opts.forgetting_factor.unwrap_or(0.97),
    )?;
    progress("tuning the thrust estimator");
    let noisy_id = noisy(&id_parts, opts.deflection_noise_std_m, opts.seed)?;
    let mut tuning = tune(&mut cal, &noisy_id, opts, rho)?;
    if let Some(section) = fitting.fused_section(&id_parts) {
        progress("tuning the fused estimator (in-sample: one record)");
        cal.fused = Some(section);
        tuning.extend(tune_fused_in_sample(&mut cal, &noisy_id, opts, fitting)?);
    }
    progress("validating on the held-out data");
    let val_parts = noisy(&val_parts, opts.deflection_noise_std_m, opts.seed + 1000)?;
    let mut validation = Vec::new();
    for s in &val_parts {
        validation.push(evaluate(&cal, &Overrides::default(), s, rho)?);
    }
    Ok(FinalFit {
        calibration: cal,
        identification,
        training,
        dataset,
        validation,
        validation_signals: val_parts,
        tuning,
        cross_record: None,
    })
}

/// One record: no other record to score on, so the fused settings of `cal` (its fused
/// section set) are tuned on the head of the record with its own model (in-sample); the
/// tuning log, each line marked in-sample.
fn tune_fused_in_sample(
    cal: &mut Calibration,
    noisy_id: &[Signals],
    opts: &CalibrateOptions,
    fitting: &Fitting,
) -> Result<Vec<(String, f64)>, CalibrateError> {
    let rho = fitting.air_density_kg_m3;
    let pairs: Vec<(&Calibration, &Signals)> = noisy_id.iter().map(|s| (&*cal, s)).collect();
    let fc = fused::cross_tune(&pairs, rho, opts.lag_limit_s, fitting.blade_count)?;
    let mut tuning: Vec<(String, f64)> = fc
        .candidates
        .iter()
        .map(|c| (format!("{} (in-sample)", c.noise.label()), c.wind_rmse_m_s))
        .collect();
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
    fused::finish(cal, &fc.noise, fc.thrust_output, fc.wind_notch)?;
    Ok(tuning)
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
        return Err(CalibrateError::NoTuning);
    }
    cal.thrust_estimator.thrust_process_noise_n2_per_s = best.1;
    cal.thrust_estimator.forgetting_factor = best.2;
    Ok(log)
}
