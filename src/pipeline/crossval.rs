//! Leave-one-record-out validation, the yardstick of a calibration from several records.
//!
//! For each record in turn: the tower model is identified, the inverter trained and the
//! estimator run on all the *other* records, and the result is scored on the one left
//! out. Every candidate structure (the tower signals the model uses and its order) and
//! every estimator setting (q, γ) is scored this way; the one with the lowest mean wind
//! RMSE among those whose mean wind lag is within the lag limit wins (the smallest lag
//! if none is). The linear bound, a causal ridge FIR filter ([`super::fir`]) on the same
//! signals with its penalty chosen by the same split, is scored beside it.

use super::fir::{self, FirGram};
use super::{
    fast_score, run_estimator, CalibrateError, CalibrateOptions, Evaluation, FastScore, Fitting,
    Metrics, Signals, SETTLE_S,
};
use crate::calibration::{Calibration, ThrustMethod};
use crate::estimator::Overrides;
use crate::inverter::Inverter;
use crate::model::{TowerModel, TowerSignal};
use crate::sysid::Identification;
use serde::{Deserialize, Serialize};

/// At most this many folds: with more records, record `i` is left out in fold `i mod
/// MAX_FOLDS` (with two to four records, this is leave-one-record-out).
pub const MAX_FOLDS: usize = 4;

/// A tower model structure: the signals it uses as outputs and its order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Structure {
    /// The measured tower signals (model outputs), in order.
    pub signals: Vec<TowerSignal>,
    /// Model order; `None`: the identification's automatic choice.
    pub order: Option<usize>,
}

impl Structure {
    /// A short label, for example `deflection+moment, n = 4`.
    pub fn label(&self) -> String {
        let s: Vec<&str> = self.signals.iter().map(|s| s.name()).collect();
        match self.order {
            Some(n) => format!("{}, n = {n}", s.join("+")),
            None => format!("{}, n auto", s.join("+")),
        }
    }
}

/// The mean cross-record score of one candidate (structure and settings).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateScore {
    /// The structure's label.
    pub structure: String,
    /// Thrust process noise q [N²/s].
    pub q_n2_per_s: f64,
    /// Forgetting factor γ [1] (kf-rls).
    pub gamma: f64,
    /// Mean thrust correlation over the left-out records [1].
    pub thrust_corr: f64,
    /// Mean wind RMSE [m/s].
    pub wind_rmse_m_s: f64,
    /// Mean wind correlation [1].
    pub wind_corr: f64,
    /// Mean wind lag [s].
    pub wind_lag_s: f64,
}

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

/// The whole cross-record validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossRecord {
    /// One row per left-out record, in the order given.
    pub rows: Vec<CrossRow>,
    /// Every candidate scored (mean over the left-out records), best first.
    pub candidates: Vec<CandidateScore>,
    /// The chosen structure.
    pub structure: Structure,
    /// The chosen q [N²/s].
    pub q_n2_per_s: f64,
    /// The chosen γ [1].
    pub gamma: f64,
    /// The wind lag limit of the choice [s].
    pub lag_limit_s: f64,
    /// The FIR's ridge penalty (same inputs as the estimator) [1].
    pub fir_penalty: f64,
    /// The FIR's inputs.
    pub fir_inputs: Vec<String>,
    /// Structures that could not be identified on some fold, and why.
    pub refused: Vec<String>,
    /// The fused estimator on the chosen structure's fold models, its noise intensities
    /// chosen by the same yardstick (method fused only).
    pub fused: Option<super::fused::FusedCross>,
    /// The estimators side by side on the left-out records ([`super::compare`]).
    pub comparison: Option<super::estimator_comparison::Comparison>,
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

impl CrossRecord {
    /// Mean figures of the estimator: `[thrust corr, wind RMSE, wind bias, wind corr, wind lag]`.
    pub fn mean(&self) -> [f64; 5] {
        mean_of(&self.rows.iter().map(|r| &r.estimator).collect::<Vec<_>>())
    }

    /// Mean thrust correlation of the FIR on the estimator's signals [1].
    pub fn fir_thrust_corr(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.fir_thrust.correlation)
            .sum::<f64>()
            / self.rows.len().max(1) as f64
    }
}

/// The candidate structures: the given signal set, or every non-empty subset of the
/// tower signals all records hold; the given order, or automatic and the even orders 2
/// to `max_order`.
pub fn structures(records: &[Signals], opts: &CalibrateOptions) -> Vec<Structure> {
    let sets: Vec<Vec<TowerSignal>> = if opts.measurements.is_empty() {
        let avail: Vec<TowerSignal> = TowerSignal::ALL
            .into_iter()
            .filter(|&s| records.iter().all(|r| r.tower(s).is_some()))
            .collect();
        (1..(1usize << avail.len()))
            .map(|mask| {
                avail
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| mask & (1 << i) != 0)
                    .map(|(_, &s)| s)
                    .collect()
            })
            .collect()
    } else {
        vec![opts.measurements.clone()]
    };
    let orders: Vec<Option<usize>> = match opts.sysid.order {
        Some(n) => vec![Some(n)],
        // Even orders (pairs of modes); the automatic choice covers odd ones.
        None => std::iter::once(None)
            .chain((2..=opts.sysid.max_order).step_by(2).map(Some))
            .collect(),
    };
    sets.iter()
        .flat_map(|s| {
            orders.iter().map(move |&order| Structure {
                signals: s.clone(),
                order,
            })
        })
        .collect()
}

/// The (q, γ) grid: q in decades (`half` adds the half decades) from 1e-3 to 1e4 times
/// the thrust's empirical random-walk intensity `q0`.
fn settings_grid(opts: &CalibrateOptions, q0: f64, ks: &[i32]) -> Vec<(f64, f64)> {
    let qs: Vec<f64> = match opts.thrust_process_noise_n2_per_s {
        Some(q) => vec![q],
        None => ks
            .iter()
            .map(|&k| q0 * 10f64.powf(k as f64 / 2.0))
            .collect(),
    };
    let gs: Vec<f64> = match (opts.method, opts.forgetting_factor) {
        (_, Some(g)) => vec![g],
        (ThrustMethod::Akf | ThrustMethod::Fused, None) => vec![0.97],
        (ThrustMethod::KfRls, None) => vec![0.9, 0.95, 0.97, 0.99],
    };
    qs.iter()
        .flat_map(|&q| gs.iter().map(move |&g| (q, g)))
        .collect()
}

/// The empirical random-walk intensity of the thrust, `var(ΔT) / Ts` [N²/s].
pub fn thrust_walk_intensity(parts: &[Signals]) -> f64 {
    let dt = parts.first().map_or(1.0, |s| s.dt_s);
    let diffs: Vec<f64> = parts
        .iter()
        .flat_map(|s| s.thrust_n.windows(2).map(|w| w[1] - w[0]))
        .collect();
    let n = diffs.len().max(1) as f64;
    let m = diffs.iter().sum::<f64>() / n;
    (diffs.iter().map(|d| (d - m).powi(2)).sum::<f64>() / n / dt).max(1.0)
}

/// The true thrust through `inv`: `(bias, RMSE)` of the wind after the settling time [m/s].
fn inverter_alone(inv: &Inverter, s: &Signals, rho: f64, radius: f64, min_w: f64) -> (f64, f64) {
    let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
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
            let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
            corr += crate::signal::correlation(&p[k0..], &s.thrust_n[k0..]).unwrap_or(f64::NAN);
            preds.push(p);
        }
        if corr > best.0 {
            best = (corr, pen, preds);
        }
    }
    (best.1, best.2)
}

/// Run the leave-one-record-out validation over `records` (at least two; `noisy` are the
/// same records with the sensor noise the FMU will see) and choose the structure and
/// settings. Also returns the chosen structure's model identified on all the records
/// whole (the shipped model): a structure whose whole-record fit fails is refused like
/// one whose fold fit failed, and the next best candidate is taken.
// Folds, records and structures index parallel tables.
#[allow(clippy::needless_range_loop)]
pub fn cross_record(
    fitting: &Fitting,
    records: &[Signals],
    noisy: &[Signals],
    opts: &CalibrateOptions,
    progress: &dyn Fn(&str),
) -> Result<(CrossRecord, Identification), CalibrateError> {
    let nrec = records.len();
    let nfold = nrec.min(MAX_FOLDS);
    let fold_of = |i: usize| i % nfold;
    let structs = structures(records, opts);
    let rho = fitting.air_density_kg_m3;
    let radius = fitting.rotor_radius_m;
    let coarse: Vec<i32> = (-6..=8).step_by(2).collect();
    let mut models: Vec<Vec<Option<TowerModel>>> = vec![vec![None; structs.len()]; nfold];
    let mut inverters = Vec::new();
    let mut refused: Vec<Option<String>> = vec![None; structs.len()];
    let mut grids = Vec::new();
    let mut means = Vec::new();
    let mut fused_sections = Vec::new();
    for f in 0..nfold {
        let train: Vec<Signals> = (0..nrec)
            .filter(|&j| fold_of(j) != f)
            .map(|j| records[j].clone())
            .collect();
        let left: Vec<String> = (0..nrec)
            .filter(|&j| fold_of(j) == f)
            .map(|j| records[j].path.display().to_string())
            .collect();
        progress(&format!(
            "cross-record fold {}/{nfold}: fitting on the other records, scoring on {}",
            f + 1,
            left.join(", ")
        ));
        let inv = fitting.fit_inverter(&train)?;
        for (si, st) in structs.iter().enumerate() {
            if refused[si].is_some() {
                continue;
            }
            match fitting.identify(&train, st) {
                Ok(id) => models[f][si] = Some(id.model),
                Err(e) => refused[si] = Some(format!("{}: {e}", st.label())),
            }
        }
        grids.push(thrust_walk_intensity(&train));
        means.push(super::mean_thrust(&train));
        fused_sections.push(fitting.fused_section(&train));
        inverters.push(inv.0);
    }
    let q0 = grids.iter().sum::<f64>() / grids.len() as f64;
    let score_settings =
        |si: usize, settings: &[(f64, f64)]| -> Result<Vec<CandidateScore>, CalibrateError> {
            let mut out = Vec::new();
            for &(q, g) in settings {
                let mut acc = FastScore::default();
                let mut ok = true;
                for i in 0..nrec {
                    let f = fold_of(i);
                    let Some(model) = &models[f][si] else {
                        ok = false;
                        break;
                    };
                    let cal =
                        fitting.calibration(model.clone(), inverters[f].clone(), means[f], q, g)?;
                    let o = Overrides::default();
                    // A setting whose estimate fails or diverges (non-finite) is dropped.
                    match run_estimator(&cal, &o, &noisy[i], rho)
                        .and_then(|e| fast_score(&e, &noisy[i]))
                    {
                        Ok(f) => acc.add(&f, nrec),
                        Err(_) => {
                            ok = false;
                            break;
                        }
                    }
                }
                if ok && acc.wind_rmse.is_finite() {
                    out.push(CandidateScore {
                        structure: structs[si].label(),
                        q_n2_per_s: q,
                        gamma: g,
                        thrust_corr: acc.thrust_corr,
                        wind_rmse_m_s: acc.wind_rmse,
                        wind_corr: acc.wind_corr,
                        wind_lag_s: acc.wind_lag_s,
                    });
                }
            }
            Ok(out)
        };
    progress(&format!(
        "scoring {} structures × {} settings on the left-out records",
        structs.len(),
        settings_grid(opts, q0, &coarse).len()
    ));
    let mut cands: Vec<(usize, CandidateScore)> = Vec::new();
    for si in 0..structs.len() {
        if refused[si].is_none() {
            for c in score_settings(si, &settings_grid(opts, q0, &coarse))? {
                cands.push((si, c));
            }
        }
    }
    let lag_limit = opts.lag_limit_s;
    let pick = |c: &[(usize, CandidateScore)]| -> Option<usize> {
        let within = c
            .iter()
            .enumerate()
            .filter(|(_, (_, s))| s.wind_lag_s.abs() <= lag_limit)
            .min_by(|a, b| a.1 .1.wind_rmse_m_s.total_cmp(&b.1 .1.wind_rmse_m_s));
        within
            .or_else(|| {
                c.iter()
                    .enumerate()
                    .min_by(|a, b| a.1 .1.wind_lag_s.abs().total_cmp(&b.1 .1.wind_lag_s.abs()))
            })
            .map(|(i, _)| i)
    };
    let mut refined = vec![false; structs.len()];
    let (si, chosen, whole) = loop {
        let best = pick(&cands).ok_or_else(|| {
            CalibrateError::Invalid(format!(
                "no candidate structure worked on every left-out record and on all records: {}",
                refused
                    .iter()
                    .flatten()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join("; ")
            ))
        })?;
        // Refine q by half decades around the best.
        let (si, c) = cands[best].clone();
        if opts.thrust_process_noise_n2_per_s.is_none() && !refined[si] {
            refined[si] = true;
            let k = (2.0 * (c.q_n2_per_s / q0).log10()).round() as i32;
            for extra in score_settings(si, &settings_grid(opts, q0, &[k - 1, k + 1]))? {
                cands.push((si, extra));
            }
            continue;
        }
        progress(&format!(
            "identifying {} on all records for the shipped model",
            structs[si].label()
        ));
        match fitting.identify(records, &structs[si]) {
            Ok(id) => break (si, c, id),
            Err(e) => {
                refused[si] = Some(format!("{} (all records): {e}", structs[si].label()));
                cands.retain(|(s, _)| *s != si);
            }
        }
    };
    let structure = structs[si].clone();

    // Full figures of the chosen candidate, and the references, per left-out record.
    progress("scoring the chosen candidate and the FIR reference per record");
    let (fir_pen, fir_preds) = fir_cross(noisy, &structure.signals, true, nfold);
    let (_, fir_tower) = fir_cross(noisy, &structure.signals, false, nfold);
    let mut rows = Vec::new();
    let mut fold_cals = Vec::new();
    for i in 0..nrec {
        let f = fold_of(i);
        let model = models[f][si]
            .clone()
            .ok_or_else(|| CalibrateError::Invalid("chosen model missing".into()))?;
        let cal = fitting.calibration(
            model,
            inverters[f].clone(),
            means[f],
            chosen.q_n2_per_s,
            chosen.gamma,
        )?;
        let estimator = super::evaluate(&cal, &Overrides::default(), &noisy[i], rho)?;
        fold_cals.push(Calibration {
            fused: fused_sections[f].clone(),
            ..cal.clone()
        });
        let s = &noisy[i];
        let min_w = cal.limits.min_rotor_speed_rad_s;
        let (inverter_bias_m_s, inverter_rmse_m_s) =
            inverter_alone(&inverters[f], &records[i], rho, radius, min_w);
        let k0 = ((SETTLE_S / s.dt_s) as usize).min(s.len() / 2);
        let fw = wind_of(&inverters[f], &fir_preds[i], s, rho, radius, min_w);
        rows.push(CrossRow {
            estimator,
            inverter_bias_m_s,
            inverter_rmse_m_s,
            fir_thrust: Metrics::of(&fir_preds[i][k0..], &s.thrust_n[k0..], s.dt_s)?,
            fir_wind: Metrics::of(&fw[k0..], &s.wind_m_s[k0..], s.dt_s)?,
            fir_tower_thrust: Metrics::of(&fir_tower[i][k0..], &s.thrust_n[k0..], s.dt_s)?,
        });
    }
    let fused = if fitting.fused_section(records).is_some() {
        progress(&format!(
            "tuning the fused estimator: up to {} settings on the left-out records",
            super::fused::max_settings()
        ));
        let pairs: Vec<(&Calibration, &Signals)> = fold_cals.iter().zip(noisy).collect();
        Some(super::fused::cross_tune(
            &pairs,
            rho,
            opts.lag_limit_s,
            fitting.blade_count,
        )?)
    } else {
        None
    };
    // The estimators side by side.
    progress("comparing kf-rls, akf, the best first stage, fused and ROSCO per record");
    let paper = structs
        .iter()
        .position(|st| st.signals == [TowerSignal::Deflection] && st.order == opts.sysid.order)
        .filter(|&i| (0..nfold).all(|f| models[f][i].is_some()))
        .unwrap_or(si);
    let paper_label = structs[paper].label();
    let paper_cal = |i: usize, q: f64, g: f64| -> Result<Calibration, CalibrateError> {
        let f = fold_of(i);
        let model = models[f][paper]
            .clone()
            .ok_or_else(|| CalibrateError::Invalid("fold model missing".into()))?;
        fitting.calibration(model, inverters[f].clone(), means[f], q, g)
    };
    let mut compared = Vec::new();
    for method in [ThrustMethod::KfRls, ThrustMethod::Akf] {
        let o = CalibrateOptions {
            method,
            ..opts.clone()
        };
        let mut scored: Vec<((f64, f64), FastScore)> = Vec::new();
        for (q, g) in settings_grid(&o, q0, &coarse) {
            let mut acc = FastScore::default();
            let mut ok = true;
            for i in 0..nrec {
                let o = Overrides {
                    method: Some(method),
                    ..Overrides::default()
                };
                match run_estimator(&paper_cal(i, q, g)?, &o, &noisy[i], rho)
                    .and_then(|e| fast_score(&e, &noisy[i]))
                {
                    Ok(f) if f.wind_rmse.is_finite() => acc.add(&f, nrec),
                    _ => {
                        ok = false;
                        break;
                    }
                }
            }
            if ok {
                scored.push(((q, g), acc));
            }
        }
        let within = scored
            .iter()
            .filter(|(_, f)| f.wind_lag_s.abs() <= lag_limit)
            .min_by(|a, b| a.1.wind_rmse.total_cmp(&b.1.wind_rmse));
        let Some(&((q, g), _)) = within.or_else(|| {
            scored
                .iter()
                .min_by(|a, b| a.1.wind_lag_s.abs().total_cmp(&b.1.wind_lag_s.abs()))
        }) else {
            continue;
        };
        let mut entries = Vec::new();
        for i in 0..nrec {
            entries.push(super::estimator_comparison::Entry {
                record: &noisy[i],
                wind_m_s: super::estimator_comparison::wind_of(
                    &paper_cal(i, q, g)?,
                    method,
                    &noisy[i],
                    rho,
                )?,
            });
        }
        let detail = match method {
            ThrustMethod::KfRls => format!("{paper_label}, q = {q:.2e} N²/s, γ = {g}"),
            _ => format!("{paper_label}, q = {q:.2e} N²/s"),
        };
        compared.push(super::estimator_comparison::score(
            method.name(),
            &detail,
            &entries,
        )?);
    }
    let two_stage = fitting.two_stage_method();
    let mut entries = Vec::new();
    for i in 0..nrec {
        entries.push(super::estimator_comparison::Entry {
            record: &noisy[i],
            wind_m_s: super::estimator_comparison::wind_of(
                &fold_cals[i],
                two_stage,
                &noisy[i],
                rho,
            )?,
        });
    }
    compared.push(super::estimator_comparison::score(
        "best first stage",
        &format!(
            "{} {}, q = {:.2e} N²/s",
            two_stage.name(),
            structure.label(),
            chosen.q_n2_per_s
        ),
        &entries,
    )?);
    if let Some(fc) = &fused {
        let mut entries = Vec::new();
        for i in 0..nrec {
            let c = super::fused::with_notch(
                &super::fused::with_noise(&fold_cals[i], &fc.noise)?,
                fc.wind_notch,
            )?;
            entries.push(super::estimator_comparison::Entry {
                record: &noisy[i],
                wind_m_s: super::estimator_comparison::wind_of(
                    &c,
                    ThrustMethod::Fused,
                    &noisy[i],
                    rho,
                )?,
            });
        }
        compared.push(super::estimator_comparison::score(
            "fused",
            &format!(
                "{}, {}, {}",
                structure.label(),
                fc.noise.label(),
                super::fused::notch_label(&fc.wind_notch)
            ),
            &entries,
        )?);
    }
    let mut entries = Vec::new();
    for s in noisy {
        if let Some(w) = super::estimator_comparison::rosco_wind(s)? {
            entries.push(super::estimator_comparison::Entry {
                record: s,
                wind_m_s: w,
            });
        }
    }
    if !entries.is_empty() {
        compared.push(super::estimator_comparison::score(
            "ROSCO WE_Vw",
            "ROSCO's extended Kalman filter (rosco.csv beside the record)",
            &entries,
        )?);
    }
    let comparison = Some(super::estimator_comparison::Comparison {
        frequency_hz: super::estimator_comparison::frequencies(noisy[0].dt_s, noisy[0].len()),
        estimators: compared,
    });
    let mut candidates: Vec<CandidateScore> = cands.into_iter().map(|(_, c)| c).collect();
    candidates.sort_by(|a, b| {
        let la = a.wind_lag_s.abs() > lag_limit;
        let lb = b.wind_lag_s.abs() > lag_limit;
        la.cmp(&lb)
            .then(a.wind_rmse_m_s.total_cmp(&b.wind_rmse_m_s))
    });
    let mut fir_names: Vec<String> = structure
        .signals
        .iter()
        .map(|s| s.channel().to_string())
        .collect();
    fir_names.extend(["RotSpeed".to_string(), "BldPitch1".to_string()]);
    let cross = CrossRecord {
        rows,
        candidates,
        structure,
        q_n2_per_s: chosen.q_n2_per_s,
        gamma: chosen.gamma,
        lag_limit_s: lag_limit,
        fir_penalty: fir_pen,
        fir_inputs: fir_names,
        refused: refused.into_iter().flatten().collect(),
        fused,
        comparison,
    };
    Ok((cross, whole))
}
