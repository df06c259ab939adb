//! Running the online estimator over a record and scoring its output: the tool every
//! scoring stage uses (it imports no stage).

use super::{CalibrateError, Metrics, Signals};
use crate::calibration::Calibration;
use crate::estimator::{Measurements, Overrides, WindSpeedEstimator};
use serde::{Deserialize, Serialize};

/// Settling time dropped before errors are computed [s].
pub const SETTLE_S: f64 = 10.0;

/// The first sample scored of a record of `len` samples at `dt_s` [s]: after
/// [`SETTLE_S`], at most half the record.
pub fn settled_start(dt_s: f64, len: usize) -> usize {
    ((SETTLE_S / dt_s) as usize).min(len / 2)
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

/// Run the estimator over `s` and compare it with the record's truths (after
/// [`SETTLE_S`]).
pub fn evaluate(
    cal: &Calibration,
    overrides: &Overrides,
    s: &Signals,
    air_density_kg_m3: f64,
) -> Result<Evaluation, CalibrateError> {
    let e = run_estimator(cal, overrides, s, air_density_kg_m3)?;
    evaluation_of(&e, s)
}

/// The [`Evaluation`] of the estimate `e` against the truths of `s`.
pub fn evaluation_of(e: &EstimateSeries, s: &Signals) -> Result<Evaluation, CalibrateError> {
    let k0 = settled_start(s.dt_s, s.len());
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

/// Means over the rows: `(thrust corr, wind RMSE, wind bias, wind corr, wind lag)`.
pub fn mean_of(rows: &[&Evaluation]) -> [f64; 5] {
    let n = rows.len().max(1) as f64;
    let mut m = [0.0; 5];
    for e in rows {
        m[0] += e.thrust.correlation / n;
        m[1] += e.wind.rmse / n;
        m[2] += e.wind.bias / n;
        m[3] += e.wind.correlation / n;
        m[4] += e.wind.lag_s / n;
    }
    m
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
    let k0 = settled_start(s.dt_s, s.len());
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

/// The mean [`FastScore`] of the runs `(calibration, record)` (each calibration built
/// lazily; `Ok(None)`: that record is not scored), or `None` if some calibration is
/// missing or its estimate fails or is not finite. An error building a calibration is
/// an error.
pub fn mean_fast_score<'a>(
    runs: impl ExactSizeIterator<Item = (Result<Option<Calibration>, CalibrateError>, &'a Signals)>,
    overrides: &Overrides,
    rho: f64,
) -> Result<Option<FastScore>, CalibrateError> {
    let n = runs.len();
    let mut acc = FastScore::default();
    for (cal, s) in runs {
        let Some(cal) = cal? else {
            return Ok(None);
        };
        match run_estimator(&cal, overrides, s, rho).and_then(|e| fast_score(&e, s)) {
            Ok(f) if f.wind_rmse.is_finite() => acc.add(&f, n),
            _ => return Ok(None),
        }
    }
    Ok(Some(acc))
}

#[cfg(test)]
mod tests {
    use super::super::testing::record as synthetic;
    use super::*;

    fn record(n: usize) -> Signals {
        synthetic("rec.csv", n, 0.1)
    }

    #[test]
    fn the_settling_time_is_dropped_but_never_more_than_half() {
        assert_eq!(settled_start(0.1, 1000), 100);
        assert_eq!(settled_start(0.1, 50), 25);
    }

    #[test]
    fn a_perfect_estimate_scores_zero_error_and_a_shifted_one_its_lag() {
        let s = record(2000);
        let exact = EstimateSeries {
            thrust_n: s.thrust_n.clone(),
            wind_m_s: s.wind_m_s.clone(),
            valid: vec![true; s.len()],
        };
        let f = fast_score(&exact, &s).unwrap();
        assert!(
            f.wind_rmse < 1e-12 && (f.wind_corr - 1.0).abs() < 1e-12,
            "{f:?}"
        );
        let e = evaluation_of(&exact, &s).unwrap();
        assert_eq!(e.record, "rec.csv");
        assert_eq!(e.valid_fraction, 1.0);
        // The estimate 0.8 s late: the lag is found on the fourth samples (0.4 s grid).
        let late = EstimateSeries {
            wind_m_s: (0..s.len())
                .map(|k| s.wind_m_s[k.saturating_sub(8)])
                .collect(),
            ..exact
        };
        let f = fast_score(&late, &s).unwrap();
        assert!((f.wind_lag_s.abs() - 0.8).abs() < 0.01, "{f:?}");
        assert!(f.wind_rmse > 0.01, "{f:?}");
    }

    #[test]
    fn a_diverged_estimate_ranks_last() {
        let s = record(400);
        let e = EstimateSeries {
            thrust_n: s.thrust_n.clone(),
            wind_m_s: vec![f64::NAN; s.len()],
            valid: vec![false; s.len()],
        };
        let f = fast_score(&e, &s).unwrap_or(FastScore {
            wind_rmse: f64::INFINITY,
            ..FastScore::default()
        });
        assert_eq!(f.wind_rmse, f64::INFINITY);
    }

    #[test]
    fn means_add_up_over_records() {
        let mut acc = FastScore::default();
        for r in [1.0, 3.0] {
            acc.add(
                &FastScore {
                    wind_rmse: r,
                    ..FastScore::default()
                },
                2,
            );
        }
        assert_eq!(acc.wind_rmse, 2.0);
    }
}
