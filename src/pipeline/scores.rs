//! Stage 4, the scores: every candidate (structure and settings) run on each record by
//! the calibration its fold fitted without that record, and scored there (the mean
//! [`FastScore`] over the records).

use super::candidates::Structure;
use super::error::CalibrateError;
use super::estimate::{mean_fast_score, FastScore};
use super::fitting::Fitting;
use super::folds::FoldFits;
use super::Signals;
use crate::estimator::Overrides;
use serde::{Deserialize, Serialize};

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

impl CandidateScore {
    /// The score of `structure` with the settings `(q, γ)` from its mean figures.
    pub fn new(structure: &Structure, (q_n2_per_s, gamma): (f64, f64), s: &FastScore) -> Self {
        CandidateScore {
            structure: structure.label(),
            q_n2_per_s,
            gamma,
            thrust_corr: s.thrust_corr,
            wind_rmse_m_s: s.wind_rmse,
            wind_corr: s.wind_corr,
            wind_lag_s: s.wind_lag_s,
        }
    }
}

/// Scored candidates: `(structure index, score)`.
pub type Scored = Vec<(usize, CandidateScore)>;

/// Score structure `si` (`structure`) with each of `settings` on the records `noisy`
/// (each by its fold's calibration). A setting whose estimate fails or diverges on some
/// record, or whose structure has no model in some fold, is dropped.
pub fn score_settings(
    fitting: &Fitting,
    folds: &FoldFits,
    noisy: &[Signals],
    si: usize,
    structure: &Structure,
    settings: &[(f64, f64)],
) -> Result<Vec<CandidateScore>, CalibrateError> {
    let mut out = Vec::new();
    for &(q, g) in settings {
        let runs = noisy.iter().enumerate().map(|(i, s)| {
            let cal = match folds.model(i, si) {
                Some(_) => folds.calibration(fitting, i, si, structure, q, g).map(Some),
                None => Ok(None),
            };
            (cal, s)
        });
        let score = mean_fast_score(runs, &Overrides::default(), fitting.air_density_kg_m3)?;
        if let Some(f) = score {
            out.push(CandidateScore::new(structure, (q, g), &f));
        }
    }
    Ok(out)
}

/// Score every structure of `structs` not refused with `settings`: `(structure index,
/// score)`, in the order of the structures and the settings.
pub fn score_all(
    fitting: &Fitting,
    folds: &FoldFits,
    noisy: &[Signals],
    structs: &[Structure],
    settings: &[(f64, f64)],
) -> Result<Scored, CalibrateError> {
    let mut cands = Vec::new();
    for (si, st) in structs.iter().enumerate() {
        if folds.refused[si].is_none() {
            for c in score_settings(fitting, folds, noisy, si, st, settings)? {
                cands.push((si, c));
            }
        }
    }
    Ok(cands)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::TowerSignal;

    #[test]
    fn a_score_carries_its_structure_and_settings() {
        let st = Structure {
            signals: vec![TowerSignal::Deflection, TowerSignal::Moment],
            order: Some(4),
        };
        let f = FastScore {
            thrust_corr: 0.9,
            wind_rmse: 0.4,
            wind_corr: 0.95,
            wind_lag_s: 0.2,
        };
        let c = CandidateScore::new(&st, (1e9, 0.97), &f);
        assert_eq!(c.structure, "deflection+moment, n = 4");
        assert_eq!((c.q_n2_per_s, c.gamma), (1e9, 0.97));
        assert_eq!((c.wind_rmse_m_s, c.wind_lag_s), (0.4, 0.2));
    }
}
