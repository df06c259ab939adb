//! The fused estimator's part of a calibration: its rotor table and drivetrain from the
//! turbine, and its noise intensities chosen by the cross-record yardstick.
//!
//! Tuning (two records or more): every fold's tower model and inverter are the ones the
//! leave-one-record-out validation ([`super::folds`], [`super::left_out`]) fitted on the *other* records for
//! the chosen structure; the fused filter with each candidate setting runs on the record
//! left out. The setting with the lowest mean wind RMSE among those whose mean wind lag is
//! within the lag limit is the best for the wind (the smallest lag if none is), as for
//! the two-stage estimator; of the settings within [`WIND_RMSE_TIE`] of its wind RMSE,
//! the one whose thrust output correlates best with the true thrust is chosen. Then the
//! wind notch at the blade-passing harmonics is chosen by the same yardstick
//! ([`choose_wind_notch`], no notch among the choices) with that setting. With a single
//! record there is no other record: the tuning runs on the head of that record with its
//! own model (in-sample; the log says so).

use super::error::CalibrateError;
use super::estimate::{evaluate, mean_fast_score, mean_of, Evaluation};
use super::Signals;
use crate::calibration::{Calibration, FusedCalibration, ThrustMethod, ThrustOutput, WindNotch};
use crate::estimator::Overrides;
use serde::{Deserialize, Serialize};

/// Wind process-noise intensities q_v tried [m²/s³] (log-spaced).
pub const WIND_NOISE_GRID: [f64; 8] = [0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0];
/// Time constants τ_v of the wind's low-pass process tried [s]; infinite: a random walk.
pub const WIND_TIME_CONSTANT_GRID: [f64; 6] = [f64::INFINITY, 1.5, 3.0, 6.0, 12.0, 24.0];
/// Thrust-bias random-walk intensities q_b tried [N²/s] (log-spaced).
pub const BIAS_NOISE_GRID: [f64; 9] = [1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14];
/// Rotor-speed measurement noise σ_ω tried [rad/s] (log-spaced).
pub const SPEED_NOISE_GRID: [f64; 7] = [6.25e-5, 1.25e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 4e-3];
/// Rotor-speed process-noise intensities q_ω tried (the torque model's error over J)
/// [rad²/s³] (log-spaced).
pub const SPEED_PROCESS_NOISE_GRID: [f64; 7] = [1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2];
/// Most passes of the coordinate search over the grids.
pub const MAX_PASSES: usize = 2;
/// Settings whose mean wind RMSE is within this fraction of the best one's (and whose
/// lag is within the limit) count as equally good for the wind; among them the one
/// with the highest thrust correlation is chosen [1]. The thrust-bias intensity q_b
/// barely moves the wind (on the two shared WindPACT runs, q_b from 1e10 to 1e14 N²/s
/// moved the cross-record wind RMSE by 1 %) but sets how much of the tower's motion the
/// bias takes up, so the thrust output decides it.
pub const WIND_RMSE_TIE: f64 = 0.02;

/// Damping ratios ζ of the wind notch tried [1] (see [`choose_wind_notch`]).
pub const NOTCH_DAMPING_GRID: [f64; 3] = [0.1, 0.25, 0.5];
/// Most harmonics of the blade-passing frequency the wind notch tried takes [1].
pub const NOTCH_MAX_HARMONICS: u32 = 3;

/// The noise intensities the tuning chooses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FusedNoise {
    /// Wind process-noise intensity q_v [m²/s³].
    pub wind_process_noise_m2_per_s3: f64,
    /// Time constant of the wind's low-pass process [s]; `None`: a random walk.
    pub wind_time_constant_s: Option<f64>,
    /// Thrust-bias random-walk intensity [N²/s].
    pub thrust_bias_process_noise_n2_per_s: f64,
    /// Rotor-speed measurement noise [rad/s].
    pub rotor_speed_noise_std_rad_s: f64,
    /// Rotor-speed process-noise intensity [rad²/s³].
    pub rotor_speed_process_noise_rad2_per_s3: f64,
}

impl FusedNoise {
    /// `f` with these intensities.
    pub fn apply(&self, f: &FusedCalibration) -> FusedCalibration {
        FusedCalibration {
            wind_process_noise_m2_per_s3: self.wind_process_noise_m2_per_s3,
            wind_time_constant_s: self.wind_time_constant_s,
            thrust_bias_process_noise_n2_per_s: self.thrust_bias_process_noise_n2_per_s,
            rotor_speed_noise_std_rad_s: self.rotor_speed_noise_std_rad_s,
            rotor_speed_process_noise_rad2_per_s3: self.rotor_speed_process_noise_rad2_per_s3,
            ..f.clone()
        }
    }

    /// A short label.
    pub fn label(&self) -> String {
        let tau = match self.wind_time_constant_s {
            Some(t) => format!("τ_v = {t} s"),
            None => "random walk".into(),
        };
        format!(
            "fused q_v = {:.3e} m²/s³ ({tau}), q_b = {:.1e} N²/s, σ_ω = {} rad/s, q_ω = {:.0e} rad²/s³",
            self.wind_process_noise_m2_per_s3,
            self.thrust_bias_process_noise_n2_per_s,
            self.rotor_speed_noise_std_rad_s,
            self.rotor_speed_process_noise_rad2_per_s3
        )
    }

    /// The five coordinates the search moves along (τ_v infinite for a random walk).
    fn coords(&self) -> [f64; 5] {
        [
            self.wind_process_noise_m2_per_s3,
            self.wind_time_constant_s.unwrap_or(f64::INFINITY),
            self.rotor_speed_process_noise_rad2_per_s3,
            self.thrust_bias_process_noise_n2_per_s,
            self.rotor_speed_noise_std_rad_s,
        ]
    }

    /// The setting at coordinates `c` (see [`FusedNoise::coords`]).
    fn from_coords(c: [f64; 5]) -> FusedNoise {
        FusedNoise {
            wind_process_noise_m2_per_s3: c[0],
            wind_time_constant_s: c[1].is_finite().then_some(c[1]),
            rotor_speed_process_noise_rad2_per_s3: c[2],
            thrust_bias_process_noise_n2_per_s: c[3],
            rotor_speed_noise_std_rad_s: c[4],
        }
    }
}

/// The grid of each coordinate of [`FusedNoise::coords`].
fn axes() -> [&'static [f64]; 5] {
    [
        &WIND_NOISE_GRID,
        &WIND_TIME_CONSTANT_GRID,
        &SPEED_PROCESS_NOISE_GRID,
        &BIAS_NOISE_GRID,
        &SPEED_NOISE_GRID,
    ]
}

/// The coarse joint start of the search: τ_v, q_v and q_ω, which trade the wind's
/// bandwidth against the rotor's and interact too much for a search along one axis at a
/// time, on a joint grid; q_b and σ_ω in the middle of theirs.
pub fn coarse_grid() -> Vec<FusedNoise> {
    let mut v = Vec::new();
    for &tau in &[f64::INFINITY, 1.5, 3.0, 6.0, 12.0] {
        for &qv in &[0.3, 1.0, 3.0, 10.0, 30.0] {
            for &qw in &[1e-4, 1e-3] {
                v.push(FusedNoise::from_coords([qv, tau, qw, 1e11, 1e-3]));
            }
        }
    }
    v
}

/// Most settings the search scores: the coarse grid and [`MAX_PASSES`] passes over
/// every axis.
pub fn max_settings() -> usize {
    coarse_grid().len() + MAX_PASSES * axes().iter().map(|a| a.len()).sum::<usize>()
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

/// The mean cross-record score of one wind notch (with the chosen noise setting).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotchCandidate {
    /// The notch; `None`: none.
    pub wind_notch: Option<WindNotch>,
    /// Its score.
    pub score: FusedCandidate,
}

impl NotchCandidate {
    /// A short label.
    pub fn label(&self) -> String {
        notch_label(&self.wind_notch)
    }
}

/// A short label of a wind notch.
pub fn notch_label(n: &Option<WindNotch>) -> String {
    match n {
        None => "no wind notch".into(),
        Some(n) => format!(
            "wind notch at {} harmonic{} of {}P, ζ = {}",
            n.harmonics,
            if n.harmonics == 1 { "" } else { "s" },
            n.blade_count,
            n.damping
        ),
    }
}

/// The fused estimator's cross-record validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FusedCross {
    /// The chosen setting.
    pub noise: FusedNoise,
    /// The chosen wind notch (see [`choose_wind_notch`]).
    pub wind_notch: Option<WindNotch>,
    /// Every wind notch scored, the chosen one first.
    pub notch_candidates: Vec<NotchCandidate>,
    /// The chosen thrust output (see [`choose_thrust_output`]).
    pub thrust_output: ThrustOutput,
    /// Mean thrust correlation over the left-out records of each thrust output with the
    /// chosen setting, `[filter, akf]` [1].
    pub thrust_output_corr: [f64; 2],
    /// Every setting scored, best first (within the lag limit first).
    pub candidates: Vec<FusedCandidate>,
    /// The chosen setting on each left-out record, in the order given.
    pub rows: Vec<Evaluation>,
}

impl FusedCross {
    /// Mean figures: `[thrust corr, wind RMSE, wind bias, wind corr, wind lag]`.
    pub fn mean(&self) -> [f64; 5] {
        mean_of(&self.rows.iter().collect::<Vec<_>>())
    }
}

/// `cal` (whose `fused` section is set) switched to the fused estimator with `noise`
/// (its thrust output as `cal` has it).
pub fn with_noise(cal: &Calibration, noise: &FusedNoise) -> Result<Calibration, CalibrateError> {
    let out = cal
        .fused
        .as_ref()
        .map_or_else(ThrustOutput::default, |f| f.thrust_output);
    with_choice(cal, noise, out)
}

/// `cal` (whose `fused` section is set) switched to the fused estimator with `noise`
/// and the thrust output `out`.
pub fn with_choice(
    cal: &Calibration,
    noise: &FusedNoise,
    out: ThrustOutput,
) -> Result<Calibration, CalibrateError> {
    let mut c = cal.clone();
    let f = c.fused.as_ref().ok_or(CalibrateError::NoFusedSection)?;
    c.fused = Some(FusedCalibration {
        thrust_output: out,
        ..noise.apply(f)
    });
    c.thrust_estimator.method = ThrustMethod::Fused;
    c.validate()?;
    Ok(c)
}

/// `cal` (whose `fused` section is set) with the wind notch `notch`.
pub fn with_notch(
    cal: &Calibration,
    notch: Option<WindNotch>,
) -> Result<Calibration, CalibrateError> {
    let mut c = cal.clone();
    c.fused
        .as_mut()
        .ok_or(CalibrateError::NoFusedSection)?
        .wind_notch = notch;
    c.validate()?;
    Ok(c)
}

/// The calibrations of `pairs`, each with the wind notch `notch`.
fn each_with_notch(
    pairs: &[(&Calibration, &Signals)],
    notch: Option<WindNotch>,
) -> Result<Vec<Calibration>, CalibrateError> {
    pairs.iter().map(|(c, _)| with_notch(c, notch)).collect()
}

/// The wind notches tried for a rotor of `blade_count` blades: none, and every
/// harmonic count up to [`NOTCH_MAX_HARMONICS`] with every damping of
/// [`NOTCH_DAMPING_GRID`].
pub fn notch_grid(blade_count: u32) -> Vec<Option<WindNotch>> {
    let mut v = vec![None];
    for harmonics in 1..=NOTCH_MAX_HARMONICS {
        for &damping in &NOTCH_DAMPING_GRID {
            v.push(Some(WindNotch {
                blade_count,
                harmonics,
                damping,
            }));
        }
    }
    v
}

/// Choose the wind notch by the yardstick: each of [`notch_grid`] runs with `noise` on
/// the pairs `(calibration, record)`; the lowest mean wind RMSE among those whose mean
/// lag is within `lag_limit_s` wins (the smallest lag if none is). Returns every notch
/// scored, the chosen one first.
///
/// Why a notch: the blade-passing harmonics in the loads are not the rotor-effective
/// wind (see [`crate::estimator::notch`]), yet the fused filter, whose wind must move
/// within a fraction of a second to keep its lag, passes them. Whether removing them
/// pays for the delay a notch adds depends on the turbine, so the records decide, and
/// no notch is one of the choices.
pub fn choose_wind_notch(
    pairs: &[(&Calibration, &Signals)],
    noise: &FusedNoise,
    rho: f64,
    lag_limit_s: f64,
    blade_count: u32,
) -> Result<Vec<NotchCandidate>, CalibrateError> {
    let mut out = Vec::new();
    for notch in notch_grid(blade_count) {
        let cals = each_with_notch(pairs, notch)?;
        let p: Vec<(&Calibration, &Signals)> =
            cals.iter().zip(pairs.iter().map(|(_, s)| *s)).collect();
        if let Some(score) = score_one(&p, noise, rho)? {
            out.push(NotchCandidate {
                wind_notch: notch,
                score,
            });
        }
    }
    if out.is_empty() {
        return Err(CalibrateError::NoWindNotch);
    }
    out.sort_by(|a, b| rank(&a.score, &b.score, lag_limit_s));
    Ok(out)
}

/// The thrust output and the evaluations (one per pair) of the fused estimator with
/// `noise` on the pairs `(calibration, record)`: each thrust output is run, and the one
/// with the higher mean thrust correlation is chosen (the filter's on a tie). The wind
/// is the same with either: only the thrust output differs. Also returns each output's
/// mean thrust correlation, `[filter, akf]`.
///
/// The fused filter's own thrust `T(v, ω, β) + b` rests on the static Ct map and a bias
/// tuned beside the wind; the akf on the same tower model estimates the thrust from the
/// tower alone, tuned for the two-stage wind. Which follows the true thrust better
/// depends on the turbine and the signals (measured on the two shared WindPACT runs,
/// cross-record: 0.926 for the filter, 0.980 for the akf), so the records decide.
pub fn choose_thrust_output(
    pairs: &[(&Calibration, &Signals)],
    noise: &FusedNoise,
    rho: f64,
) -> Result<(ThrustOutput, Vec<Evaluation>, [f64; 2]), CalibrateError> {
    let mut runs = Vec::new();
    for out in [ThrustOutput::Filter, ThrustOutput::Akf] {
        let mut rows = Vec::new();
        for (cal, s) in pairs {
            rows.push(evaluate(
                &with_choice(cal, noise, out)?,
                &Overrides::default(),
                s,
                rho,
            )?);
        }
        let n = rows.len().max(1) as f64;
        let corr = rows.iter().map(|e| e.thrust.correlation).sum::<f64>() / n;
        runs.push((out, rows, corr));
    }
    let corr = [runs[0].2, runs[1].2];
    let k = usize::from(corr[1] > corr[0]);
    let (out, rows, _) = runs.swap_remove(k);
    Ok((out, rows, corr))
}

/// The mean [`super::estimate::FastScore`] of `noise` over the pairs `(calibration, record)` (each
/// calibration fitted without its record); `None` if its estimate fails or is not
/// finite on some record.
fn score_one(
    pairs: &[(&Calibration, &Signals)],
    noise: &FusedNoise,
    rho: f64,
) -> Result<Option<FusedCandidate>, CalibrateError> {
    let runs = pairs
        .iter()
        .map(|(cal, s)| (with_noise(cal, noise).map(Some), *s));
    let Some(acc) = mean_fast_score(runs, &Overrides::default(), rho)? else {
        return Ok(None);
    };
    Ok(Some(FusedCandidate {
        noise: *noise,
        thrust_corr: acc.thrust_corr,
        wind_rmse_m_s: acc.wind_rmse,
        wind_corr: acc.wind_corr,
        wind_lag_s: acc.wind_lag_s,
    }))
}

/// The yardstick's order: settings within the lag limit first, by wind RMSE; then the
/// others, by their lag.
fn rank(a: &FusedCandidate, b: &FusedCandidate, lag_limit_s: f64) -> std::cmp::Ordering {
    let (oa, ob) = (
        a.wind_lag_s.abs() > lag_limit_s,
        b.wind_lag_s.abs() > lag_limit_s,
    );
    oa.cmp(&ob).then_with(|| {
        if oa {
            a.wind_lag_s.abs().total_cmp(&b.wind_lag_s.abs())
        } else {
            a.wind_rmse_m_s.total_cmp(&b.wind_rmse_m_s)
        }
    })
}

/// Search the settings by the yardstick: the [`coarse_grid`], then a coordinate search
/// from its best, each axis in turn over its whole log-spaced grid (q_v, τ_v, q_ω, q_b,
/// σ_ω), until a pass changes nothing or after [`MAX_PASSES`]. Every setting scored,
/// the chosen one first (see [`choose`]), then the others by the yardstick; settings
/// whose estimate fails on some record are dropped.
pub fn score_grid(
    pairs: &[(&Calibration, &Signals)],
    rho: f64,
    lag_limit_s: f64,
) -> Result<Vec<FusedCandidate>, CalibrateError> {
    let mut seen: Vec<([f64; 5], Option<FusedCandidate>)> = Vec::new();
    let mut score = |n: FusedNoise| -> Result<Option<FusedCandidate>, CalibrateError> {
        let key = n.coords();
        if let Some((_, c)) = seen.iter().find(|(k, _)| *k == key) {
            return Ok(c.clone());
        }
        let c = score_one(pairs, &n, rho)?;
        seen.push((key, c.clone()));
        Ok(c)
    };
    let mut best: Option<FusedCandidate> = None;
    let better = |c: &FusedCandidate, b: &Option<FusedCandidate>| {
        b.as_ref()
            .is_none_or(|b| rank(c, b, lag_limit_s) == std::cmp::Ordering::Less)
    };
    for n in coarse_grid() {
        if let Some(c) = score(n)? {
            if better(&c, &best) {
                best = Some(c);
            }
        }
    }
    for _ in 0..MAX_PASSES {
        let Some(start) = best.clone() else { break };
        for (axis, grid) in axes().iter().enumerate() {
            for &g in grid.iter() {
                let Some(b) = best.clone() else { break };
                let mut c = b.noise.coords();
                c[axis] = g;
                if let Some(cand) = score(FusedNoise::from_coords(c))? {
                    if better(&cand, &best) {
                        best = Some(cand);
                    }
                }
            }
        }
        if best.as_ref().map(|b| b.noise) == Some(start.noise) {
            break;
        }
    }
    let mut out: Vec<FusedCandidate> = seen.into_iter().filter_map(|(_, c)| c).collect();
    out.sort_by(|a, b| rank(a, b, lag_limit_s));
    if out.is_empty() {
        return Err(CalibrateError::NoFusedSetting);
    }
    let chosen = out.remove(choose(&out, lag_limit_s));
    out.insert(0, chosen);
    Ok(out)
}

/// The index of the chosen setting among `ranked` (sorted by `rank`, not empty): of
/// the settings within the lag limit whose wind RMSE is within [`WIND_RMSE_TIE`] of the
/// best, the one with the highest mean thrust correlation; the first if none is within
/// the lag limit.
pub fn choose(ranked: &[FusedCandidate], lag_limit_s: f64) -> usize {
    let best = &ranked[0];
    if best.wind_lag_s.abs() > lag_limit_s {
        return 0;
    }
    let limit = best.wind_rmse_m_s * (1.0 + WIND_RMSE_TIE);
    ranked
        .iter()
        .enumerate()
        .filter(|(_, c)| c.wind_lag_s.abs() <= lag_limit_s && c.wind_rmse_m_s <= limit)
        .filter(|(_, c)| c.thrust_corr.is_finite())
        .min_by(|a, b| b.1.thrust_corr.total_cmp(&a.1.thrust_corr))
        .map_or(0, |(i, _)| i)
}

/// Leave-one-record-out tuning: `pairs[i]` is the calibration fitted without record
/// `i` (with its `fused` section) and record `i`; the rotor has `blade_count` blades.
/// The noise setting ([`score_grid`]), then the wind notch with it
/// ([`choose_wind_notch`]), then the thrust output ([`choose_thrust_output`]).
pub fn cross_tune(
    pairs: &[(&Calibration, &Signals)],
    rho: f64,
    lag_limit_s: f64,
    blade_count: u32,
) -> Result<FusedCross, CalibrateError> {
    let candidates = score_grid(pairs, rho, lag_limit_s)?;
    let noise = candidates[0].noise;
    let notch_candidates = choose_wind_notch(pairs, &noise, rho, lag_limit_s, blade_count)?;
    let wind_notch = notch_candidates[0].wind_notch;
    let cals = each_with_notch(pairs, wind_notch)?;
    let notched: Vec<(&Calibration, &Signals)> =
        cals.iter().zip(pairs.iter().map(|(_, s)| *s)).collect();
    let (thrust_output, rows, thrust_output_corr) = choose_thrust_output(&notched, &noise, rho)?;
    Ok(FusedCross {
        noise,
        wind_notch,
        notch_candidates,
        thrust_output,
        thrust_output_corr,
        candidates,
        rows,
    })
}

/// Switch `cal` (its `fused` section set) to the fused estimator with `noise`, the
/// thrust output `out` and the wind notch `notch`.
pub fn finish(
    cal: &mut Calibration,
    noise: &FusedNoise,
    out: ThrustOutput,
    notch: Option<WindNotch>,
) -> Result<(), CalibrateError> {
    *cal = with_choice(&with_notch(cal, notch)?, noise, out)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cand(q_b: f64, thrust_corr: f64, wind_rmse_m_s: f64, wind_lag_s: f64) -> FusedCandidate {
        FusedCandidate {
            noise: FusedNoise::from_coords([3.0, f64::INFINITY, 1e-3, q_b, 1e-3]),
            thrust_corr,
            wind_rmse_m_s,
            wind_corr: 0.97,
            wind_lag_s,
        }
    }

    #[test]
    fn the_thrust_breaks_ties_in_the_wind() {
        let mut c = vec![
            cand(1e12, 0.51, 0.301, 0.27),
            cand(1e11, 0.76, 0.302, 0.27),
            cand(1e10, 0.93, 0.304, 0.24),
            // Better thrust, but its wind is 4 % worse: not a tie.
            cand(1e9, 0.97, 0.313, 0.20),
            // Best thrust and a tie in RMSE, but over the lag limit.
            cand(1e8, 0.99, 0.302, 0.35),
        ];
        c.sort_by(|a, b| rank(a, b, 0.3));
        let i = choose(&c, 0.3);
        assert_eq!(c[i].noise.thrust_bias_process_noise_n2_per_s, 1e10);
    }

    #[test]
    fn with_nothing_within_the_lag_limit_the_smallest_lag_stays() {
        let mut c = vec![cand(1e12, 0.5, 0.30, 0.40), cand(1e10, 0.9, 0.30, 0.45)];
        c.sort_by(|a, b| rank(a, b, 0.3));
        assert_eq!(choose(&c, 0.3), 0);
        assert_eq!(c[0].wind_lag_s, 0.40);
    }
}
