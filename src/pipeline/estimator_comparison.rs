//! The estimators side by side, cross-record: each left-out record is estimated by
//! calibrations fitted on the other records (the folds of [`super::folds`]), and every
//! estimate is scored against the rotor-averaged wind (RMSE, bias, correlation, lag) and
//! by its coherence with it against frequency.
//!
//! The estimators:
//! * `kf-rls` and `akf`: the paper's, one tower model from the deflection alone (automatic
//!   order), q (and γ for kf-rls) chosen by the same yardstick as every other setting
//!   (lowest mean wind RMSE within the lag limit);
//! * `best first stage`: the two-stage estimator the cross-record validation chose
//!   (tower signals, order, q);
//! * `fused`: the fused filter on the same fold models, its noise chosen by the yardstick;
//! * `ROSCO WE_Vw`: ROSCO's extended Kalman filter, read from a `rosco.csv` beside the
//!   record (time column and `WE_Vw [m/s]`), where there is one.
//!
//! Coherence: the IEC coherence `|P_xy| / sqrt(P_xx P_yy)` of [`crate::signal::coherence`]
//! (Welch, Hann segments of [`COHERENCE_SEGMENT`] samples, 50 % overlap), after the
//! settling time, averaged over the records.

use super::candidates::{coarse_steps, settings_grid, Structure};
use super::error::CalibrateError;
use super::estimate::{mean_fast_score, run_estimator, EstimateSeries, FastScore, SETTLE_S};
use super::fitting::Fitting;
use super::folds::FoldFits;
use super::fused::{self, FusedCross};
use super::options::CalibrateOptions;
use super::scores::CandidateScore;
use super::{Metrics, Signals};
use crate::calibration::{Calibration, ThrustMethod};
use crate::estimator::Overrides;
use crate::io::Record;
use crate::model::TowerSignal;
use serde::{Deserialize, Serialize};

/// Samples per Welch segment of the coherence (4096 at 80 Hz: 51 s, 0.02 Hz bins).
pub const COHERENCE_SEGMENT: usize = 4096;

/// One estimator's cross-record figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparedEstimator {
    /// Its name.
    pub name: String,
    /// What it is (structure and settings).
    pub detail: String,
    /// Wind figures per left-out record (records without this estimate are left out).
    pub records: Vec<(String, Metrics)>,
    /// Coherence with the reference wind at [`Comparison::frequency_hz`], mean over
    /// the records [1].
    pub coherence: Vec<f64>,
}

impl ComparedEstimator {
    /// Means over the records: `[RMSE, bias, correlation, lag]` ([m/s], [m/s], [1], [s]).
    pub fn mean(&self) -> [f64; 4] {
        let n = self.records.len().max(1) as f64;
        let mut m = [0.0; 4];
        for (_, r) in &self.records {
            m[0] += r.rmse / n;
            m[1] += r.bias / n;
            m[2] += r.correlation / n;
            m[3] += r.lag_s / n;
        }
        m
    }
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The coherence's frequencies [Hz].
    pub frequency_hz: Vec<f64>,
    /// The estimators, in the order of the module documentation.
    pub estimators: Vec<ComparedEstimator>,
}

/// One estimate of one record: its series after the settling time is scored.
pub struct Entry<'a> {
    /// The record (with the sensor noise the FMU sees).
    pub record: &'a Signals,
    /// The wind estimate, one value per sample of `record` [m/s].
    pub wind_m_s: Vec<f64>,
}

/// What the comparison compares: the folds, the records they score, and the choice.
pub struct Compared<'a> {
    /// The fit steps.
    pub fitting: &'a Fitting,
    /// The fold fits.
    pub folds: &'a FoldFits,
    /// The candidate structures the folds fitted.
    pub structs: &'a [Structure],
    /// The records with the sensor noise, each scored by the calibration fitted without it.
    pub noisy: &'a [Signals],
    /// The chosen structure's index.
    pub chosen_index: usize,
    /// The chosen candidate.
    pub chosen: &'a CandidateScore,
    /// The chosen candidate's calibration for each record (fitted without it).
    pub fold_calibrations: &'a [Calibration],
    /// The fused tuning on them (method fused only).
    pub fused: Option<&'a FusedCross>,
}

/// The paper's estimators on the deflection-only structure of the options' order (the
/// chosen one if that did not fit in every fold), with q (and γ) chosen by the yardstick.
fn paper_estimators(
    c: &Compared<'_>,
    opts: &CalibrateOptions,
) -> Result<Vec<ComparedEstimator>, CalibrateError> {
    let (fitting, folds, noisy) = (c.fitting, c.folds, c.noisy);
    let rho = fitting.air_density_kg_m3;
    let paper = c
        .structs
        .iter()
        .position(|st| st.signals == [TowerSignal::Deflection] && st.order == opts.sysid.order)
        .filter(|&i| folds.fitted_everywhere(i))
        .unwrap_or(c.chosen_index);
    let paper_st = &c.structs[paper];
    let paper_label = paper_st.label();
    let paper_cal = |i: usize, q: f64, g: f64| folds.calibration(fitting, i, paper, paper_st, q, g);
    let mut compared = Vec::new();
    for method in [ThrustMethod::KfRls, ThrustMethod::Akf] {
        let o = CalibrateOptions {
            method,
            ..opts.clone()
        };
        let over = Overrides {
            method: Some(method),
            ..Overrides::default()
        };
        let mut scored: Vec<((f64, f64), FastScore)> = Vec::new();
        for (q, g) in settings_grid(&o, folds.q0, &coarse_steps()) {
            let runs = noisy
                .iter()
                .enumerate()
                .map(|(i, s)| (paper_cal(i, q, g).map(Some), s));
            if let Some(acc) = mean_fast_score(runs, &over, rho)? {
                scored.push(((q, g), acc));
            }
        }
        let within = scored
            .iter()
            .filter(|(_, f)| f.wind_lag_s.abs() <= opts.lag_limit_s)
            .min_by(|a, b| a.1.wind_rmse.total_cmp(&b.1.wind_rmse));
        let Some(&((q, g), _)) = within.or_else(|| {
            scored
                .iter()
                .min_by(|a, b| a.1.wind_lag_s.abs().total_cmp(&b.1.wind_lag_s.abs()))
        }) else {
            continue;
        };
        let mut entries = Vec::new();
        for (i, s) in noisy.iter().enumerate() {
            entries.push(Entry {
                record: s,
                wind_m_s: wind_of(&paper_cal(i, q, g)?, method, s, rho)?,
            });
        }
        let detail = match method {
            ThrustMethod::KfRls => format!("{paper_label}, q = {q:.2e} N²/s, γ = {g}"),
            _ => format!("{paper_label}, q = {q:.2e} N²/s"),
        };
        compared.push(score(method.name(), &detail, &entries)?);
    }
    Ok(compared)
}

/// The estimators side by side on the left-out records: kf-rls, akf, the best first
/// stage, fused (method fused only) and ROSCO (where its estimate is beside the records).
pub fn compare(c: &Compared<'_>, opts: &CalibrateOptions) -> Result<Comparison, CalibrateError> {
    let (fitting, noisy) = (c.fitting, c.noisy);
    let rho = fitting.air_density_kg_m3;
    let structure = &c.structs[c.chosen_index];
    let mut compared = paper_estimators(c, opts)?;
    let two_stage = fitting.two_stage_method();
    let mut entries = Vec::new();
    for (cal, s) in c.fold_calibrations.iter().zip(noisy) {
        entries.push(Entry {
            record: s,
            wind_m_s: wind_of(cal, two_stage, s, rho)?,
        });
    }
    compared.push(score(
        "best first stage",
        &format!(
            "{} {}, q = {:.2e} N²/s",
            two_stage.name(),
            structure.label(),
            c.chosen.q_n2_per_s
        ),
        &entries,
    )?);
    if let Some(fc) = c.fused {
        let mut entries = Vec::new();
        for (cal, s) in c.fold_calibrations.iter().zip(noisy) {
            let cal = fused::with_notch(&fused::with_noise(cal, &fc.noise)?, fc.wind_notch)?;
            entries.push(Entry {
                record: s,
                wind_m_s: wind_of(&cal, ThrustMethod::Fused, s, rho)?,
            });
        }
        compared.push(score(
            "fused",
            &format!(
                "{}, {}, {}",
                structure.label(),
                fc.noise.label(),
                fused::notch_label(&fc.wind_notch)
            ),
            &entries,
        )?);
    }
    let mut entries = Vec::new();
    for s in noisy {
        if let Some(w) = rosco_wind(s)? {
            entries.push(Entry {
                record: s,
                wind_m_s: w,
            });
        }
    }
    if !entries.is_empty() {
        compared.push(score(
            "ROSCO WE_Vw",
            "ROSCO's extended Kalman filter (rosco.csv beside the record)",
            &entries,
        )?);
    }
    Ok(Comparison {
        frequency_hz: frequencies(noisy[0].dt_s, noisy[0].len()),
        estimators: compared,
    })
}

/// Score one estimator over its entries.
pub fn score(
    name: &str,
    detail: &str,
    entries: &[Entry<'_>],
) -> Result<ComparedEstimator, CalibrateError> {
    let mut records = Vec::new();
    let mut coh_sum: Vec<f64> = Vec::new();
    for e in entries {
        let s = e.record;
        let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
        let (est, truth) = (&e.wind_m_s[k0..], &s.wind_m_s[k0..]);
        records.push((record_name(s), Metrics::of(est, truth, s.dt_s)?));
        let seg = COHERENCE_SEGMENT.min(est.len() / 2).max(16);
        let (_, c) = crate::signal::coherence(est, truth, s.dt_s, seg)?;
        if coh_sum.is_empty() {
            coh_sum = vec![0.0; c.len()];
        }
        for (a, b) in coh_sum.iter_mut().zip(&c) {
            *a += b / entries.len() as f64;
        }
    }
    Ok(ComparedEstimator {
        name: name.into(),
        detail: detail.into(),
        records,
        coherence: coh_sum,
    })
}

/// The coherence's frequencies for records sampled at `dt_s` [s] of `len` samples.
pub fn frequencies(dt_s: f64, len: usize) -> Vec<f64> {
    let k0 = ((SETTLE_S / dt_s) as usize).min(len / 2);
    let seg = COHERENCE_SEGMENT.min((len - k0) / 2).max(16);
    (0..=seg / 2)
        .map(|k| k as f64 / (seg as f64 * dt_s))
        .collect()
}

/// The file name of a record.
pub fn record_name(s: &Signals) -> String {
    s.path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The wind of `cal` run on `s` with the estimator `method`.
pub fn wind_of(
    cal: &Calibration,
    method: ThrustMethod,
    s: &Signals,
    rho: f64,
) -> Result<Vec<f64>, CalibrateError> {
    let o = Overrides {
        method: Some(method),
        ..Overrides::default()
    };
    let e: EstimateSeries = run_estimator(cal, &o, s, rho)?;
    Ok(e.wind_m_s)
}

/// ROSCO's `WE_Vw` on the samples of `s`, from a `rosco.csv` beside the record: `None`
/// if there is none; an error if it is there but unreadable, has no `WE_Vw`, another
/// sample time, or does not cover the record.
pub fn rosco_wind(s: &Signals) -> Result<Option<Vec<f64>>, CalibrateError> {
    let Some(path) = s.path.parent().map(|d| d.join("rosco.csv")) else {
        return Ok(None);
    };
    if !path.is_file() {
        return Ok(None);
    }
    let rec = Record::read(&path)?;
    let bad = |why: String| CalibrateError::RoscoEstimate {
        path: path.clone(),
        why,
    };
    let we = rec
        .channel("WE_Vw")
        .ok_or_else(|| bad("no WE_Vw column".into()))?;
    // Row by row on the record's samples: each row's time within half a step of the
    // sample's (the time column may be printed with fewer digits than the step needs).
    let first = rec
        .time_s
        .iter()
        .position(|&t| t >= s.t0_s - 0.5 * s.dt_s)
        .ok_or_else(|| bad(format!("ends before the record's start {} s", s.t0_s)))?;
    if first + s.len() > we.values.len() {
        return Err(bad(format!(
            "has {} rows from {} s, the record needs {}",
            we.values.len() - first,
            rec.time_s[first],
            s.len()
        )));
    }
    for k in 0..s.len() {
        let t = s.t0_s + k as f64 * s.dt_s;
        if (rec.time_s[first + k] - t).abs() > 0.5 * s.dt_s {
            return Err(bad(format!(
                "row at {} s where the record has a sample at {t} s (the step must be the record's, {} s)",
                rec.time_s[first + k],
                s.dt_s
            )));
        }
    }
    let k0 = first;
    Ok(Some(we.values[k0..k0 + s.len()].to_vec()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of `n` samples at 80 Hz from t0 = 60 s, wind a sum of sines, in `dir`.
    fn record(dir: &std::path::Path, n: usize) -> Signals {
        let dt = 0.0125;
        let wind: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                11.0 + (0.05 * t).sin() + 0.5 * (0.31 * t).sin() + 0.2 * (1.3 * t).sin()
            })
            .collect();
        Signals {
            path: dir.join("run.outb"),
            dt_s: dt,
            t0_s: 60.0,
            thrust_n: vec![0.0; n],
            deflection_m: vec![0.0; n],
            rotor_speed_rad_s: vec![1.0; n],
            pitch_rad: vec![0.0; n],
            wind_m_s: wind,
            acceleration_m_s2: None,
            base_moment_n_m: None,
            generator_torque_n_m: None,
        }
    }

    #[test]
    fn a_late_estimate_scores_its_lag_and_a_coherence_near_one() {
        let dir = tempfile::tempdir().unwrap();
        let s = record(dir.path(), 24_000);
        // 40 samples (0.5 s) late, 0.3 m/s high.
        let late: Vec<f64> = (0..s.len())
            .map(|k| s.wind_m_s[k.saturating_sub(40)] + 0.3)
            .collect();
        let e = score(
            "late",
            "",
            &[Entry {
                record: &s,
                wind_m_s: late,
            }],
        )
        .unwrap();
        let m = e.mean();
        assert!((m[1] - 0.3).abs() < 0.01, "bias {}", m[1]);
        assert!((m[3] - 0.5).abs() < 0.02, "lag {}", m[3]);
        let f = frequencies(s.dt_s, s.len());
        assert_eq!(f.len(), e.coherence.len());
        // A pure delay keeps the coherence at one where the wind has power.
        let k = f
            .iter()
            .position(|&x| x >= 0.31 / (2.0 * std::f64::consts::PI))
            .unwrap();
        assert!(e.coherence[k] > 0.95, "coherence {}", e.coherence[k]);
    }

    #[test]
    fn rosco_wind_is_aligned_on_the_records_samples_and_refused_when_short() {
        let dir = tempfile::tempdir().unwrap();
        let s = record(dir.path(), 800);
        assert_eq!(rosco_wind(&s).unwrap(), None, "no rosco.csv: none");
        // Times printed with 6 significant digits, as ROSCO's output is: 100.013 for
        // 100.0125; the value is 1000 × the time.
        let mut csv = String::from("Time [s],WE_Vw [m/s]\n");
        for k in 0..12_000 {
            let t = k as f64 * 0.0125;
            csv.push_str(&format!("{},{}\n", format_g6(t), 1000.0 * t));
        }
        std::fs::write(dir.path().join("rosco.csv"), &csv).unwrap();
        let w = rosco_wind(&s).unwrap().unwrap();
        assert_eq!(w.len(), s.len());
        assert!((w[0] - 60_000.0).abs() < 1e-6, "{}", w[0]);
        assert!((w[799] - 1000.0 * (60.0 + 799.0 * 0.0125)).abs() < 1e-6);
        let long = record(dir.path(), 20_000);
        let e = rosco_wind(&long).unwrap_err().to_string();
        assert!(e.contains("rosco.csv") && e.contains("rows"), "{e}");
    }

    /// `%g` with 6 significant digits.
    fn format_g6(t: f64) -> String {
        if t == 0.0 {
            return "0".into();
        }
        let digits = 5 - t.abs().log10().floor() as i32;
        let s = format!("{:.*}", digits.max(0) as usize, t);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}
