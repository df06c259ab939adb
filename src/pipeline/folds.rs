//! Stage 3, the fold fits: for each fold, the inverter and every candidate structure's
//! tower model fitted on the records the fold leaves out of its scoring (the *other*
//! records), with the means the calibrations of the fold start from.

use super::candidates::{thrust_walk_intensity, Structure};
use super::error::CalibrateError;
use super::fitting::Fitting;
use super::records::mean_thrust;
use super::Signals;
use crate::calibration::{Calibration, FusedCalibration};
use crate::inverter::Inverter;
use crate::model::TowerModel;

/// At most this many folds: with more records, record `i` is left out in fold `i mod
/// MAX_FOLDS` (with two to four records, this is leave-one-record-out).
pub const MAX_FOLDS: usize = 4;

/// The fold that leaves record `i` out, of `nfold` folds.
pub fn fold_of(i: usize, nfold: usize) -> usize {
    i % nfold
}

/// The number of folds for `nrec` records.
pub fn fold_count(nrec: usize) -> usize {
    nrec.min(MAX_FOLDS)
}

/// What every fold fitted.
#[derive(Debug, Clone)]
pub struct FoldFits {
    /// The number of folds.
    pub nfold: usize,
    /// `models[f][s]`: structure `s`'s tower model fitted in fold `f`; `None` if the
    /// structure was refused (in this fold or an earlier one).
    pub models: Vec<Vec<Option<TowerModel>>>,
    /// Each fold's inverter.
    pub inverters: Vec<Inverter>,
    /// Each fold's mean thrust over its training records [N] (the estimator's start).
    pub mean_thrust_n: Vec<f64>,
    /// Each fold's fused section (method fused only).
    pub fused_sections: Vec<Option<FusedCalibration>>,
    /// Per structure, why it was refused (`None`: it fitted in every fold).
    pub refused: Vec<Option<String>>,
    /// The mean over the folds of the thrust's random-walk intensity [N²/s], the scale
    /// of the q grid.
    pub q0: f64,
}

impl FoldFits {
    /// The fold that leaves record `i` out.
    pub fn fold_of(&self, i: usize) -> usize {
        fold_of(i, self.nfold)
    }

    /// The model of structure `si` in the fold of record `i`, if it fitted.
    pub fn model(&self, i: usize, si: usize) -> Option<&TowerModel> {
        self.models[self.fold_of(i)][si].as_ref()
    }

    /// Whether structure `si` fitted in every fold.
    pub fn fitted_everywhere(&self, si: usize) -> bool {
        self.models.iter().all(|m| m[si].is_some())
    }

    /// The calibration that scores record `i` with structure `si` (labelled
    /// `structure`, for the error) and the settings `(q, γ)`: fitted without record `i`.
    pub fn calibration(
        &self,
        fitting: &Fitting,
        i: usize,
        si: usize,
        structure: &Structure,
        q_n2_per_s: f64,
        gamma: f64,
    ) -> Result<Calibration, CalibrateError> {
        let f = self.fold_of(i);
        let model = self
            .model(i, si)
            .cloned()
            .ok_or_else(|| CalibrateError::FoldModelMissing {
                fold: f,
                structure: structure.label(),
            })?;
        fitting.calibration(
            model,
            self.inverters[f].clone(),
            self.mean_thrust_n[f],
            q_n2_per_s,
            gamma,
        )
    }
}

/// Fit every fold on `records`: the inverter, and the tower model of every structure of
/// `structs` not refused yet (a structure whose fit fails in one fold is refused in all).
pub fn fit_folds(
    fitting: &Fitting,
    records: &[Signals],
    structs: &[Structure],
    progress: &dyn Fn(&str),
) -> Result<FoldFits, CalibrateError> {
    let nrec = records.len();
    let nfold = fold_count(nrec);
    let mut models: Vec<Vec<Option<TowerModel>>> = vec![vec![None; structs.len()]; nfold];
    let mut refused: Vec<Option<String>> = vec![None; structs.len()];
    let (mut inverters, mut grids, mut means, mut fused_sections) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (f, fold_models) in models.iter_mut().enumerate() {
        let train: Vec<Signals> = (0..nrec)
            .filter(|&j| fold_of(j, nfold) != f)
            .map(|j| records[j].clone())
            .collect();
        let left: Vec<String> = (0..nrec)
            .filter(|&j| fold_of(j, nfold) == f)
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
                Ok(id) => fold_models[si] = Some(id.model),
                Err(e) => refused[si] = Some(format!("{}: {e}", st.label())),
            }
        }
        grids.push(thrust_walk_intensity(&train));
        means.push(mean_thrust(&train));
        fused_sections.push(fitting.fused_section(&train));
        inverters.push(inv.0);
    }
    Ok(FoldFits {
        nfold,
        models,
        inverters,
        mean_thrust_n: means,
        fused_sections,
        refused,
        q0: grids.iter().sum::<f64>() / grids.len() as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn up_to_four_records_each_is_its_own_fold_then_they_wrap() {
        assert_eq!(fold_count(2), 2);
        assert_eq!(fold_count(9), MAX_FOLDS);
        let folds: Vec<usize> = (0..6).map(|i| fold_of(i, fold_count(6))).collect();
        assert_eq!(folds, [0, 1, 2, 3, 0, 1]);
    }
}
