//! The yardstick of accuracy: the shipped calibration on simulator records of the same
//! turbine that no stage of the calibration saw ([`super::simulated`]: across 4 to
//! 24 m/s, the IEC classes and shears in turn, seeds of their own), beside its figures
//! in-sample (on the records it was fitted on) and cross-record (each record scored by a
//! calibration fitted without it, [`super::left_out`]).
//!
//! Only the unseen figures are accuracy: the cross-record figures come from the records
//! the choice among the candidates was made on, so with two records they overstate
//! runs nobody has seen (issue 26: on three unseen OpenFAST runs of the 5 MW a
//! calibration on the two shared runs gave wind RMSE 0.495 m/s against its cross-record
//! 0.381 m/s).
//!
//! Per operating region (below rated, transition, above rated; from each record's
//! pitch activity, [`Region::of`]) the thrust correlation of the estimator is set beside
//! the linear bound: the causal ridge FIR filter ([`super::fir`]) on the same signals,
//! fitted on the calibration's records.

use super::crossval::CrossRecord;
use super::error::CalibrateError;
use super::estimate::{evaluate, mean_of, settled_start, Evaluation};
use super::fir::{self, FirGram};
use super::fitting::Fitting;
use super::options::CalibrateOptions;
use super::simulated::{self, SimCase};
use super::{Metrics, Signals};
use crate::aero::turbine::Turbine;
use crate::calibration::Calibration;
use crate::estimator::Overrides;
use crate::model::TowerSignal;
use serde::{Deserialize, Serialize};

/// Pitch above fine pitch that counts as pitching [rad] (1°).
pub const PITCHING_RAD: f64 = 0.017_453_292_519_943_295;
/// A record pitching on less than this fraction of its samples is below rated, on more
/// than `1 −` it above rated, in between in the transition [1].
pub const REGION_FRACTION: f64 = 0.1;
/// Seed offset of the sensor noise added to the unseen records.
const NOISE_SEED: u64 = 2000;

/// The operating region of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Region {
    /// Pitch at fine pitch (torque control).
    BelowRated,
    /// Pitching part of the time (around rated).
    Transition,
    /// Pitching (nearly) all the time.
    AboveRated,
}

impl Region {
    /// All regions, from low wind to high.
    pub const ALL: [Region; 3] = [Region::BelowRated, Region::Transition, Region::AboveRated];

    /// The region of `s` for a turbine of fine pitch `fine_pitch_rad` [rad]: by the
    /// fraction of its samples (after the settling time) pitched more than
    /// [`PITCHING_RAD`] beyond fine pitch.
    pub fn of(s: &Signals, fine_pitch_rad: f64) -> Region {
        let k0 = settled_start(s.dt_s, s.len());
        let p = &s.pitch_rad[k0..];
        let f = p
            .iter()
            .filter(|&&b| b > fine_pitch_rad + PITCHING_RAD)
            .count() as f64
            / p.len().max(1) as f64;
        if f < REGION_FRACTION {
            Region::BelowRated
        } else if f > 1.0 - REGION_FRACTION {
            Region::AboveRated
        } else {
            Region::Transition
        }
    }

    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Region::BelowRated => "below rated",
            Region::Transition => "transition",
            Region::AboveRated => "above rated",
        }
    }
}

/// One record of the yardstick: the estimator's figures, its region and the FIR bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YardstickRow {
    /// The complete (shipped, or fold) estimator on the record.
    pub estimator: Evaluation,
    /// The record's operating region.
    pub region: Region,
    /// Its mean rotor-averaged wind [m/s] (after the settling time).
    pub mean_wind_m_s: f64,
    /// The standard deviation of its rotor-averaged wind [m/s] (after the settling time).
    pub wind_std_m_s: f64,
    /// The FIR bound's thrust on the record (`None` where none was fitted).
    pub fir_thrust: Option<Metrics>,
}

/// The mean figures of a set of records.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanFigures {
    /// Records averaged.
    pub records: usize,
    /// Thrust correlation [1].
    pub thrust_corr: f64,
    /// Wind RMSE [m/s].
    pub wind_rmse_m_s: f64,
    /// Wind bias [m/s].
    pub wind_bias_m_s: f64,
    /// Wind correlation [1].
    pub wind_corr: f64,
    /// Wind lag [s].
    pub wind_lag_s: f64,
    /// The FIR bound's thrust correlation (mean over the records that have one) [1].
    pub fir_thrust_corr: Option<f64>,
}

impl MeanFigures {
    /// The means over `rows` (`None` if there are none).
    pub fn of<'a>(rows: impl IntoIterator<Item = &'a YardstickRow>) -> Option<MeanFigures> {
        let rows: Vec<&YardstickRow> = rows.into_iter().collect();
        if rows.is_empty() {
            return None;
        }
        let m = mean_of(&rows.iter().map(|r| &r.estimator).collect::<Vec<_>>());
        let fir: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.fir_thrust.map(|f| f.correlation))
            .collect();
        Some(MeanFigures {
            records: rows.len(),
            thrust_corr: m[0],
            wind_rmse_m_s: m[1],
            wind_bias_m_s: m[2],
            wind_corr: m[3],
            wind_lag_s: m[4],
            fir_thrust_corr: (!fir.is_empty()).then(|| fir.iter().sum::<f64>() / fir.len() as f64),
        })
    }
}

/// The calibration scored three ways.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Yardstick {
    /// The shipped calibration on the records it was fitted on (whole, with the sensor
    /// noise): in-sample, not accuracy.
    pub in_sample: Vec<YardstickRow>,
    /// How the cross-record rows were made ("leave-one-record-out" or "held-out tail").
    pub cross_kind: String,
    /// Each record scored by a calibration fitted without it (or its held-out tail): the
    /// figures the choice was made on, not accuracy.
    pub cross_record: Vec<YardstickRow>,
    /// The shipped calibration on the simulator records no stage saw: accuracy.
    pub unseen: Vec<YardstickRow>,
    /// The unseen records' cases.
    pub unseen_cases: Vec<SimCase>,
    /// The FIR's inputs (channels).
    pub fir_inputs: Vec<String>,
    /// The FIR's ridge penalty [1].
    pub fir_penalty: f64,
}

impl Yardstick {
    /// Means: `(in-sample, cross-record, unseen)`.
    pub fn means(&self) -> [Option<MeanFigures>; 3] {
        [
            MeanFigures::of(&self.in_sample),
            MeanFigures::of(&self.cross_record),
            MeanFigures::of(&self.unseen),
        ]
    }

    /// Means of one region: `(cross-record, unseen)`.
    pub fn region_means(&self, region: Region) -> [Option<MeanFigures>; 2] {
        let of =
            |rows: &[YardstickRow]| MeanFigures::of(rows.iter().filter(|r| r.region == region));
        [of(&self.cross_record), of(&self.unseen)]
    }

    /// The unseen wind RMSE the yardstick claims for a record of mean rotor-averaged
    /// wind `mean_wind_m_s` [m/s]: the unseen rows' RMSE interpolated linearly in mean
    /// wind (held beyond the first and last); `None` without unseen rows.
    pub fn claimed_rmse_at(&self, mean_wind_m_s: f64) -> Option<f64> {
        interpolate(
            self.unseen
                .iter()
                .map(|r| (r.mean_wind_m_s, r.estimator.wind.rmse))
                .collect(),
            mean_wind_m_s,
        )
    }

    /// The unseen wind RMSE the yardstick claims for a record of mean rotor-averaged
    /// wind `mean_wind_m_s` and wind standard deviation `wind_std_m_s` [m/s]: the unseen
    /// rows' RMSE relative to their wind's standard deviation, interpolated linearly in
    /// mean wind, times `wind_std_m_s` (so a record more turbulent than the unseen one
    /// at its wind is claimed a larger error); `None` without unseen rows.
    pub fn claimed_rmse_for(&self, mean_wind_m_s: f64, wind_std_m_s: f64) -> Option<f64> {
        interpolate(
            self.unseen
                .iter()
                .filter(|r| r.wind_std_m_s > 0.0)
                .map(|r| (r.mean_wind_m_s, r.estimator.wind.rmse / r.wind_std_m_s))
                .collect(),
            mean_wind_m_s,
        )
        .map(|rel| rel * wind_std_m_s)
    }
}

/// `pts` (x, y) interpolated linearly at `x` (held beyond the first and last).
fn interpolate(mut pts: Vec<(f64, f64)>, mean_wind_m_s: f64) -> Option<f64> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (first, last) = (pts.first()?, pts.last()?);
    if mean_wind_m_s <= first.0 {
        return Some(first.1);
    }
    if mean_wind_m_s >= last.0 {
        return Some(last.1);
    }
    pts.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (mean_wind_m_s >= x0 && mean_wind_m_s <= x1).then(|| {
            if x1 > x0 {
                y0 + (y1 - y0) * (mean_wind_m_s - x0) / (x1 - x0)
            } else {
                y0
            }
        })
    })
}

/// The FIR inputs of a record: the tower signals, then ω and β.
fn fir_inputs<'a>(s: &'a Signals, signals: &[TowerSignal]) -> Vec<&'a [f64]> {
    let mut v: Vec<&[f64]> = signals.iter().filter_map(|&t| s.tower(t)).collect();
    v.push(&s.rotor_speed_rad_s);
    v.push(&s.pitch_rad);
    v
}

fn settled_std(s: &Signals) -> f64 {
    let k0 = settled_start(s.dt_s, s.len());
    let w = &s.wind_m_s[k0..];
    let m = super::records::signal_mean(w);
    (w.iter().map(|v| (v - m).powi(2)).sum::<f64>() / w.len().max(1) as f64).sqrt()
}

fn settled_mean(s: &Signals) -> f64 {
    let k0 = settled_start(s.dt_s, s.len());
    super::records::signal_mean(&s.wind_m_s[k0..])
}

/// The unseen records' cases of `opts` for `turbine`.
pub fn cases(turbine: &Turbine, opts: &CalibrateOptions) -> Vec<SimCase> {
    simulated::cases(
        turbine,
        opts.unseen_records,
        opts.unseen_seed,
        opts.unseen_duration_s,
    )
}

/// The calibration `cal` of `turbine` on the simulator records `unseen` (with the
/// calibration's deflection sensor noise added, record `k` seeded `seed + 2000 + k`) in
/// air of `rho` [kg/m³]; `fir` gives the FIR bound's thrust on a noisy record, if any.
pub fn score(
    turbine: &Turbine,
    cal: &Calibration,
    unseen: &[Signals],
    rho: f64,
    seed: u64,
    fir: &dyn Fn(&Signals) -> Result<Option<Metrics>, CalibrateError>,
) -> Result<Vec<YardstickRow>, CalibrateError> {
    let dt = cal.tower_model.sample_time_s;
    let sigma = cal.thrust_estimator.deflection_noise_std_m;
    let mut rows = Vec::new();
    for (k, s) in unseen.iter().enumerate() {
        if (s.dt_s - dt).abs() > 1e-9 * dt {
            return Err(CalibrateError::ModelSampleTime {
                record: s.path.clone(),
                dt_s: s.dt_s,
                model_dt_s: dt,
            });
        }
        let noisy = s.with_deflection_noise(sigma, seed + NOISE_SEED + k as u64)?;
        let mut estimator = evaluate(cal, &Overrides::default(), &noisy, rho)?;
        estimator.record = s.path.display().to_string();
        rows.push(YardstickRow {
            estimator,
            region: Region::of(s, turbine.operation.fine_pitch_rad),
            mean_wind_m_s: settled_mean(s),
            wind_std_m_s: settled_std(s),
            fir_thrust: fir(&noisy)?,
        });
    }
    Ok(rows)
}

/// What [`measure`] scores: the calibration and the records of its fit.
pub struct Scored<'a> {
    /// The shipped calibration.
    pub calibration: &'a Calibration,
    /// The calibration's records as given.
    pub records: &'a [Signals],
    /// The same with the sensor noise the FMU will see.
    pub noisy: &'a [Signals],
    /// The leave-one-record-out validation (two records or more).
    pub cross: Option<&'a CrossRecord>,
    /// The validation rows of the shipped method (cross-record, or the held-out tails).
    pub validation: &'a [Evaluation],
    /// The validation records (the held-out tails with one record; else `noisy`).
    pub validation_signals: &'a [Signals],
}

/// Score `scored` in-sample, cross-record and on the unseen simulator records `unseen`
/// (already made, [`simulated::simulate_all`] on [`cases`]), of `turbine` with `fitting`'s
/// air density.
pub fn measure(
    turbine: &Turbine,
    fitting: &Fitting,
    scored: &Scored<'_>,
    unseen_cases: Vec<SimCase>,
    unseen: &[Signals],
    seed: u64,
) -> Result<Yardstick, CalibrateError> {
    let cal = scored.calibration;
    let rho = fitting.air_density_kg_m3;
    let fine = turbine.operation.fine_pitch_rad;
    let signals: Vec<TowerSignal> = match scored.cross {
        Some(c) => c.structure.signals.clone(),
        None => cal
            .tower_model
            .output_channels
            .iter()
            .filter_map(|c| TowerSignal::from_channel(c))
            .collect(),
    };
    let fir_penalty = scored.cross.map_or(1e-4, |c| c.fir_penalty);
    let taps = fir::taps(scored.noisy[0].dt_s);
    let gram = FirGram::sum(
        scored
            .noisy
            .iter()
            .map(|s| FirGram::of(&fir_inputs(s, &signals), &s.thrust_n, taps))
            .collect::<Vec<_>>()
            .iter(),
    );
    let fir = gram.and_then(|g| g.fit(fir_penalty));
    let fir_on = |s: &Signals| -> Result<Option<Metrics>, CalibrateError> {
        let Some(f) = &fir else { return Ok(None) };
        if signals.iter().any(|&t| s.tower(t).is_none()) {
            return Ok(None);
        }
        let p = f.predict(&fir_inputs(s, &signals));
        let k0 = settled_start(s.dt_s, s.len());
        Ok(Some(Metrics::of(&p[k0..], &s.thrust_n[k0..], s.dt_s)?))
    };
    let in_sample = scored
        .noisy
        .iter()
        .map(|s| {
            Ok(YardstickRow {
                estimator: evaluate(cal, &Overrides::default(), s, rho)?,
                region: Region::of(s, fine),
                mean_wind_m_s: settled_mean(s),
                wind_std_m_s: settled_std(s),
                fir_thrust: fir_on(s)?,
            })
        })
        .collect::<Result<Vec<_>, CalibrateError>>()?;
    let cross_record = scored
        .validation
        .iter()
        .zip(scored.validation_signals)
        .enumerate()
        .map(|(i, (e, s))| YardstickRow {
            estimator: e.clone(),
            region: Region::of(s, fine),
            mean_wind_m_s: settled_mean(s),
            wind_std_m_s: settled_std(s),
            fir_thrust: scored
                .cross
                .and_then(|c| c.rows.get(i))
                .map(|r| r.fir_thrust),
        })
        .collect();
    let rows = score(turbine, cal, unseen, rho, seed, &fir_on)?;
    let mut fir_names: Vec<String> = signals.iter().map(|s| s.channel().to_string()).collect();
    fir_names.extend(["RotSpeed".to_string(), "BldPitch1".to_string()]);
    Ok(Yardstick {
        in_sample,
        cross_kind: if scored.cross.is_some() {
            "leave-one-record-out".into()
        } else {
            "held-out tail".into()
        },
        cross_record,
        unseen: rows,
        unseen_cases,
        fir_inputs: fir_names,
        fir_penalty,
    })
}

#[cfg(test)]
mod tests {
    use super::super::testing::record;
    use super::*;

    #[test]
    fn a_record_s_region_is_its_pitch_activity() {
        let mut s = record("a.csv", 1000, 0.1);
        s.pitch_rad = vec![0.0; 1000];
        assert_eq!(Region::of(&s, 0.0), Region::BelowRated);
        s.pitch_rad = vec![0.1; 1000];
        assert_eq!(Region::of(&s, 0.0), Region::AboveRated);
        // Fine pitch 0.1 rad: the same record is below rated.
        assert_eq!(Region::of(&s, 0.1), Region::BelowRated);
        for b in s.pitch_rad.iter_mut().skip(500) {
            *b = 0.0;
        }
        assert_eq!(Region::of(&s, 0.0), Region::Transition);
    }

    fn row(v: f64, rmse: f64) -> YardstickRow {
        let m = |r: f64| Metrics {
            rmse: r,
            bias: 0.0,
            mae: r,
            correlation: 0.9,
            lag_s: 0.2,
            mean_estimate: v,
            mean_truth: v,
            samples: 10,
        };
        YardstickRow {
            estimator: Evaluation {
                record: format!("{v}"),
                thrust: m(1.0),
                wind: m(rmse),
                valid_fraction: 1.0,
            },
            region: Region::BelowRated,
            mean_wind_m_s: v,
            wind_std_m_s: 0.1 * v,
            fir_thrust: None,
        }
    }

    #[test]
    fn the_claim_interpolates_in_mean_wind_and_the_means_add_up() {
        let y = Yardstick {
            in_sample: vec![],
            cross_kind: String::new(),
            cross_record: vec![],
            unseen: vec![row(12.0, 0.5), row(4.0, 0.1), row(8.0, 0.3)],
            unseen_cases: vec![],
            fir_inputs: vec![],
            fir_penalty: 0.0,
        };
        assert_eq!(y.claimed_rmse_at(2.0), Some(0.1));
        assert!((y.claimed_rmse_at(10.0).unwrap() - 0.4).abs() < 1e-12);
        assert_eq!(y.claimed_rmse_at(30.0), Some(0.5));
        // Relative to the wind's spread: at 8 m/s 0.3 / 0.8; twice the spread, twice that.
        let r = y.claimed_rmse_for(8.0, 1.6).unwrap();
        assert!((r - 0.6).abs() < 1e-12, "{r}");
        let [a, b, c] = y.means();
        assert!(a.is_none() && b.is_none());
        let c = c.unwrap();
        assert_eq!(c.records, 3);
        assert!((c.wind_rmse_m_s - 0.3).abs() < 1e-12);
        assert_eq!(c.fir_thrust_corr, None);
        let [_, u] = y.region_means(Region::BelowRated);
        assert_eq!(u.unwrap().records, 3);
        assert!(y.region_means(Region::AboveRated)[1].is_none());
    }
}
