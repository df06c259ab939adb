//! Leave-one-record-out validation, the yardstick of a calibration from several records:
//! the stages from the fold fits to the choice and its scores, run in order.
//!
//! For each record in turn: the tower model is identified, the inverter trained and the
//! estimator run on all the *other* records ([`super::folds`]), and the result is scored
//! on the one left out ([`super::scores`]). Every candidate structure (the tower signals
//! the model uses and its order) and every estimator setting (q, γ) is scored this way
//! ([`super::candidates`]); the one with the lowest mean wind RMSE among those whose
//! mean wind lag is within the lag limit wins, the smallest lag if none is
//! ([`super::choice`]). The choice is then scored on the left-out records
//! ([`super::left_out`]), beside the linear bound, a causal ridge FIR filter
//! ([`super::fir`]) on the same signals with its penalty chosen by the same split; the
//! fused estimator is tuned on the choice's fold calibrations ([`super::fused`]), and the
//! estimators are compared ([`super::estimator_comparison`]).

use super::candidates::{coarse_steps, refine_steps, settings_grid, structures, Structure};
use super::choice::{self, Choice};
use super::error::CalibrateError;
use super::estimate::mean_of;
use super::estimator_comparison::{self, Compared, Comparison};
use super::fitting::Fitting;
use super::folds::{fit_folds, FoldFits};
use super::fused::{self, FusedCross};
use super::left_out;
pub use super::left_out::CrossRow;
use super::options::CalibrateOptions;
use super::scores::{score_all, score_settings, CandidateScore, Scored};
use super::Signals;
use crate::calibration::Calibration;
use crate::sysid::Identification;
use serde::{Deserialize, Serialize};

pub use super::candidates::thrust_walk_intensity;
pub use super::folds::MAX_FOLDS;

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
    pub fused: Option<FusedCross>,
    /// The estimators side by side on the left-out records ([`super::estimator_comparison`]).
    pub comparison: Option<Comparison>,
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

/// Score the candidates on the folds and choose: the chosen structure is identified on
/// all the records whole for the shipped model (a structure whose whole-record fit fails
/// is refused like one whose fold fit failed, and the next best candidate is taken).
/// Returns every candidate scored, and the choice.
fn score_and_choose(
    fitting: &Fitting,
    folds: &mut FoldFits,
    structs: &[Structure],
    records: &[Signals],
    noisy: &[Signals],
    opts: &CalibrateOptions,
    progress: &dyn Fn(&str),
) -> Result<(Scored, Choice<Identification>), CalibrateError> {
    let grid = settings_grid(opts, folds.q0, &coarse_steps());
    progress(&format!(
        "scoring {} structures × {} settings on the left-out records",
        structs.len(),
        grid.len()
    ));
    let mut cands = score_all(fitting, folds, noisy, structs, &grid)?;
    let q0 = folds.q0;
    let scored: &FoldFits = folds;
    let mut refine = |si: usize, c: &CandidateScore| {
        let near = settings_grid(opts, q0, &refine_steps(c.q_n2_per_s, q0));
        score_settings(fitting, scored, noisy, si, &structs[si], &near)
    };
    let mut accept = |si: usize| {
        progress(&format!(
            "identifying {} on all records for the shipped model",
            structs[si].label()
        ));
        fitting.identify(records, &structs[si])
    };
    let mut refused = scored.refused.clone();
    let chosen = choice::choose(
        &mut cands,
        structs,
        &mut refused,
        opts.lag_limit_s,
        opts.thrust_process_noise_n2_per_s
            .is_none()
            .then_some(&mut refine as choice::Refine<'_>),
        &mut accept,
    )?;
    folds.refused = refused;
    Ok((cands, chosen))
}

/// Run the leave-one-record-out validation over `records` (at least two; `noisy` are the
/// same records with the sensor noise the FMU will see) and choose the structure and
/// settings. Also returns the chosen structure's model identified on all the records
/// whole (the shipped model).
pub fn cross_record(
    fitting: &Fitting,
    records: &[Signals],
    noisy: &[Signals],
    opts: &CalibrateOptions,
    progress: &dyn Fn(&str),
) -> Result<(CrossRecord, Identification), CalibrateError> {
    let structs = structures(records, opts);
    let mut folds = fit_folds(fitting, records, &structs, progress)?;
    let (cands, chosen) = score_and_choose(
        fitting, &mut folds, &structs, records, noisy, opts, progress,
    )?;
    let si = chosen.structure_index;
    let structure = structs[si].clone();

    progress("scoring the chosen candidate and the FIR reference per record");
    let left = left_out::score_left_out(
        fitting,
        &folds,
        records,
        noisy,
        (si, &structure),
        &chosen.candidate,
    )?;
    let fused = if fitting.fused_section(records).is_some() {
        progress(&format!(
            "tuning the fused estimator: up to {} settings on the left-out records",
            fused::max_settings()
        ));
        let pairs: Vec<(&Calibration, &Signals)> =
            left.fold_calibrations.iter().zip(noisy).collect();
        Some(fused::cross_tune(
            &pairs,
            fitting.air_density_kg_m3,
            opts.lag_limit_s,
            fitting.blade_count,
        )?)
    } else {
        None
    };
    progress("comparing kf-rls, akf, the best first stage, fused and ROSCO per record");
    let comparison = estimator_comparison::compare(
        &Compared {
            fitting,
            folds: &folds,
            structs: &structs,
            noisy,
            chosen_index: si,
            chosen: &chosen.candidate,
            fold_calibrations: &left.fold_calibrations,
            fused: fused.as_ref(),
        },
        opts,
    )?;
    let mut candidates: Vec<CandidateScore> = cands.into_iter().map(|(_, c)| c).collect();
    choice::rank(&mut candidates, opts.lag_limit_s);
    let cross = CrossRecord {
        rows: left.rows,
        candidates,
        structure,
        q_n2_per_s: chosen.candidate.q_n2_per_s,
        gamma: chosen.candidate.gamma,
        lag_limit_s: opts.lag_limit_s,
        fir_penalty: left.fir_penalty,
        fir_inputs: left.fir_inputs,
        refused: folds.refused.into_iter().flatten().collect(),
        fused,
        comparison: Some(comparison),
    };
    Ok((cross, chosen.accepted))
}
