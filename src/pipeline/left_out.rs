//! The choice scored on records it did not choose with. Here: each record left out by
//! its fold, run through the chosen candidate's calibration fitted on the other records,
//! with the references beside it (the inverter alone on the true thrust, the causal FIR
//! filter, [`super::fir`], on the same signals).
//!
//! The scores of the choice are kept apart from the scores the choice was made on
//! ([`super::scores`]): another set of records the choice did not see (simulator
//! records made on the fly) is scored the same way, row by row, with [`score_row`].

use super::candidates::Structure;
use super::error::CalibrateError;
use super::estimate::{evaluate, settled_start, Evaluation};
use super::fir::{self, FirGram};
use super::fitting::Fitting;
use super::folds::FoldFits;
use super::scores::CandidateScore;
use super::{Metrics, Signals};
use crate::calibration::Calibration;
use crate::estimator::Overrides;
use crate::inverter::Inverter;
use crate::model::TowerSignal;
use serde::{Deserialize, Serialize};

/// One left-out record: the estimator trained on the others, and the references.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossRow {
    /// The complete estimator (chosen candidate).
    pub estimator: Evaluation,
    /// The second stage alone: the true thrust through the inverter trained on the other
    /// records, mean wind error [m/s].
    pub inverter_bias_m_s: f64,
    /// Its wind RMSE [m/s].
    pub inverter_rmse_m_s: f64,
    /// The FIR filter on the estimator's signals (tower signals, ω, β): thrust [N].
    pub fir_thrust: Metrics,
    /// The FIR thrust through the same inverter: wind [m/s].
    pub fir_wind: Metrics,
    /// The FIR filter on the tower signals alone: thrust [N].
    pub fir_tower_thrust: Metrics,
}

/// The true thrust through `inv`: `(bias, RMSE)` of the wind after the settling time [m/s].
fn inverter_alone(inv: &Inverter, s: &Signals, rho: f64, radius: f64, min_w: f64) -> (f64, f64) {
    let k0 = settled_start(s.dt_s, s.len());
    let (mut se, mut sb, mut n) = (0.0, 0.0, 0usize);
    for k in k0..s.len() {
        let w = s.rotor_speed_rad_s[k];
        if !(w >= min_w && w > 0.0) {
            continue;
        }
        let ratio = s.thrust_n[k] / (0.5 * rho * std::f64::consts::PI * radius.powi(4) * w * w);
        let v = w * radius / inv.invert(ratio, s.pitch_rad[k]).tip_speed_ratio;
        if v.is_finite() {
            let e = v - s.wind_m_s[k];
            se += e * e;
            sb += e;
            n += 1;
        }
    }
    let n = n.max(1) as f64;
    (sb / n, (se / n).sqrt())
}

/// The wind from a thrust series through `inv` (held below the minimum rotor speed).
fn wind_of(
    inv: &Inverter,
    thrust: &[f64],
    s: &Signals,
    rho: f64,
    radius: f64,
    min_w: f64,
) -> Vec<f64> {
    let mut last = s.wind_m_s.first().copied().unwrap_or(0.0);
    thrust
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let w = s.rotor_speed_rad_s[k];
            if w >= min_w && w > 0.0 {
                let ratio = t / (0.5 * rho * std::f64::consts::PI * radius.powi(4) * w * w);
                let v = w * radius / inv.invert(ratio, s.pitch_rad[k]).tip_speed_ratio;
                if v.is_finite() {
                    last = v;
                }
            }
            last
        })
        .collect()
}

/// The FIR inputs of a record: the tower signals, then (with `rotor`) ω and β.
fn fir_inputs<'a>(s: &'a Signals, signals: &[TowerSignal], rotor: bool) -> Vec<&'a [f64]> {
    let mut v: Vec<&[f64]> = signals.iter().filter_map(|&t| s.tower(t)).collect();
    if rotor {
        v.push(&s.rotor_speed_rad_s);
        v.push(&s.pitch_rad);
    }
    v
}

/// Leave-one-record-out FIR: per record, the thrust estimate of the filter fitted on the
/// others, with the penalty that maximises the mean thrust correlation.
fn fir_cross(
    records: &[Signals],
    signals: &[TowerSignal],
    rotor: bool,
    nfold: usize,
) -> (f64, Vec<Vec<f64>>) {
    let taps = fir::taps(records[0].dt_s);
    let grams: Vec<FirGram> = records
        .iter()
        .map(|s| FirGram::of(&fir_inputs(s, signals, rotor), &s.thrust_n, taps))
        .collect();
    let mut best: (f64, f64, Vec<Vec<f64>>) = (f64::NEG_INFINITY, fir::PENALTIES[0], Vec::new());
    for &pen in &fir::PENALTIES {
        let mut preds = Vec::new();
        let mut corr = 0.0;
        for (i, s) in records.iter().enumerate() {
            let others = grams
                .iter()
                .enumerate()
                .filter(|(j, _)| j % nfold != i % nfold)
                .map(|(_, g)| g);
            let Some(f) = FirGram::sum(others).and_then(|g| g.fit(pen)) else {
                corr = f64::NEG_INFINITY;
                break;
            };
            let p = f.predict(&fir_inputs(s, signals, rotor));
            let k0 = settled_start(s.dt_s, s.len());
            corr += crate::signal::correlation(&p[k0..], &s.thrust_n[k0..]).unwrap_or(f64::NAN);
            preds.push(p);
        }
        if corr > best.0 {
            best = (corr, pen, preds);
        }
    }
    (best.1, best.2)
}

/// The chosen candidate on the left-out records.
#[derive(Debug, Clone)]
pub struct LeftOut {
    /// One row per record, in the order given.
    pub rows: Vec<CrossRow>,
    /// The calibration that scored each record (fitted without it), with its fold's
    /// fused section.
    pub fold_calibrations: Vec<Calibration>,
    /// The FIR's ridge penalty (same inputs as the estimator) [1].
    pub fir_penalty: f64,
    /// The FIR's inputs.
    pub fir_inputs: Vec<String>,
}

/// One record's row: the estimator `cal` and the inverter `inv` on `noisy` (the truths
/// of the inverter alone from `clean`, the same record without sensor noise), the FIR
/// thrust estimates `fir_thrust` (on the estimator's signals) and `fir_tower` (tower
/// signals alone) beside them; air density and rotor radius from `fitting`.
pub fn score_row(
    fitting: &Fitting,
    cal: &Calibration,
    inv: &Inverter,
    clean: &Signals,
    noisy: &Signals,
    fir_thrust: &[f64],
    fir_tower: &[f64],
) -> Result<CrossRow, CalibrateError> {
    let rho = fitting.air_density_kg_m3;
    let radius = fitting.rotor_radius_m;
    let estimator = evaluate(cal, &Overrides::default(), noisy, rho)?;
    let s = noisy;
    let min_w = cal.limits.min_rotor_speed_rad_s;
    let (inverter_bias_m_s, inverter_rmse_m_s) = inverter_alone(inv, clean, rho, radius, min_w);
    let k0 = settled_start(s.dt_s, s.len());
    let fw = wind_of(inv, fir_thrust, s, rho, radius, min_w);
    Ok(CrossRow {
        estimator,
        inverter_bias_m_s,
        inverter_rmse_m_s,
        fir_thrust: Metrics::of(&fir_thrust[k0..], &s.thrust_n[k0..], s.dt_s)?,
        fir_wind: Metrics::of(&fw[k0..], &s.wind_m_s[k0..], s.dt_s)?,
        fir_tower_thrust: Metrics::of(&fir_tower[k0..], &s.thrust_n[k0..], s.dt_s)?,
    })
}

/// Score the choice (structure `si`, `structure`, with the settings of `chosen`) on each
/// record of `records` left out by its fold (`noisy`: the same with the sensor noise).
pub fn score_left_out(
    fitting: &Fitting,
    folds: &FoldFits,
    records: &[Signals],
    noisy: &[Signals],
    (si, structure): (usize, &Structure),
    chosen: &CandidateScore,
) -> Result<LeftOut, CalibrateError> {
    let (fir_penalty, fir_preds) = fir_cross(noisy, &structure.signals, true, folds.nfold);
    let (_, fir_tower) = fir_cross(noisy, &structure.signals, false, folds.nfold);
    let mut rows = Vec::new();
    let mut fold_calibrations = Vec::new();
    for i in 0..records.len() {
        let f = folds.fold_of(i);
        let cal = folds.calibration(fitting, i, si, structure, chosen.q_n2_per_s, chosen.gamma)?;
        rows.push(score_row(
            fitting,
            &cal,
            &folds.inverters[f],
            &records[i],
            &noisy[i],
            &fir_preds[i],
            &fir_tower[i],
        )?);
        fold_calibrations.push(Calibration {
            fused: folds.fused_sections[f].clone(),
            ..cal
        });
    }
    let mut fir_inputs: Vec<String> = structure
        .signals
        .iter()
        .map(|s| s.channel().to_string())
        .collect();
    fir_inputs.extend(["RotSpeed".to_string(), "BldPitch1".to_string()]);
    Ok(LeftOut {
        rows,
        fold_calibrations,
        fir_penalty,
        fir_inputs,
    })
}

#[cfg(test)]
mod tests {
    use super::super::testing::record;
    use super::*;

    /// An exact inverter of the rotor Ct(λ) = 0.9 (1 - exp(-0.35 λ)) at fine pitch.
    fn inverter() -> Inverter {
        let ct = |l: f64| 0.9 * (1.0 - (-0.35 * l).exp());
        let tsr: Vec<f64> = (0..=600).map(|i| 1.0 + 0.025 * i as f64).collect();
        let pitch = vec![0.0, 0.5];
        let table = pitch
            .iter()
            .map(|_| tsr.iter().map(|&l| ct(l)).collect())
            .collect();
        Inverter::Table(crate::inverter::TableInverter::new(tsr, pitch, table).unwrap())
    }

    /// A record of that rotor (radius 35 m, air 1.2 kg/m³) whose thrust is the wind's.
    fn rotor_record() -> Signals {
        let mut s = record("a.csv", 400, 0.1);
        let (rho, r) = (1.2, 35.0);
        s.thrust_n = s
            .wind_m_s
            .iter()
            .zip(&s.rotor_speed_rad_s)
            .map(|(&v, &w)| {
                let l: f64 = w * r / v;
                0.5 * rho * std::f64::consts::PI * r * r * v * v * 0.9 * (1.0 - (-0.35 * l).exp())
            })
            .collect();
        s
    }

    #[test]
    fn the_true_thrust_through_an_exact_inverter_gives_the_wind() {
        let s = rotor_record();
        let (bias, rmse) = inverter_alone(&inverter(), &s, 1.2, 35.0, 0.5);
        assert!(bias.abs() < 1e-3 && rmse < 1e-3, "{bias} {rmse}");
        let w = wind_of(&inverter(), &s.thrust_n, &s, 1.2, 35.0, 0.5);
        assert!((w[100] - s.wind_m_s[100]).abs() < 1e-3);
        // Below the minimum rotor speed the last wind is held.
        let mut slow = s.clone();
        slow.rotor_speed_rad_s[101] = 0.1;
        let w = wind_of(&inverter(), &s.thrust_n, &slow, 1.2, 35.0, 0.5);
        assert_eq!(w[101], w[100]);
    }

    #[test]
    fn the_fir_fits_each_record_on_the_others() {
        let recs: Vec<Signals> = (0..3)
            .map(|k| {
                let mut r = record(&format!("{k}.csv"), 800, 0.05);
                // The deflection is the thrust scaled: the FIR finds it on the others.
                r.deflection_m = r
                    .thrust_n
                    .iter()
                    .map(|t| 2e-6 * t + 0.01 * k as f64)
                    .collect();
                r
            })
            .collect();
        let (pen, preds) = fir_cross(&recs, &[TowerSignal::Deflection], false, 3);
        assert!(fir::PENALTIES.contains(&pen));
        assert_eq!(preds.len(), 3);
        for (p, r) in preds.iter().zip(&recs) {
            let k0 = settled_start(r.dt_s, r.len());
            let c = crate::signal::correlation(&p[k0..], &r.thrust_n[k0..]).unwrap();
            assert!(c > 0.99, "{c}");
        }
    }
}
