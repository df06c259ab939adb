//! Stage 5, the choice: the candidate with the lowest mean wind RMSE among those whose
//! mean wind lag is within the lag limit (the smallest lag if none is), its q refined by
//! half decades once per structure, and accepted only if its structure also fits all
//! the records whole (else that structure is refused and the next best is taken).

use super::candidates::Structure;
use super::error::CalibrateError;
use super::scores::CandidateScore;

/// The index of the best of `cands` by the yardstick with the lag limit `lag_limit_s`
/// [s]; `None` if there is none.
pub fn pick(cands: &[(usize, CandidateScore)], lag_limit_s: f64) -> Option<usize> {
    let within = cands
        .iter()
        .enumerate()
        .filter(|(_, (_, s))| s.wind_lag_s.abs() <= lag_limit_s)
        .min_by(|a, b| a.1 .1.wind_rmse_m_s.total_cmp(&b.1 .1.wind_rmse_m_s));
    within
        .or_else(|| {
            cands
                .iter()
                .enumerate()
                .min_by(|a, b| a.1 .1.wind_lag_s.abs().total_cmp(&b.1 .1.wind_lag_s.abs()))
        })
        .map(|(i, _)| i)
}

/// Scores more settings of a structure around its best candidate: `(structure index,
/// best) -> scores`.
pub type Refine<'a> =
    &'a mut dyn FnMut(usize, &CandidateScore) -> Result<Vec<CandidateScore>, CalibrateError>;

/// The chosen candidate.
#[derive(Debug, Clone)]
pub struct Choice<T> {
    /// Its structure's index.
    pub structure_index: usize,
    /// Its score.
    pub candidate: CandidateScore,
    /// What accepting it gave (the structure fitted on all the records).
    pub accepted: T,
}

/// Choose among `cands` (`(structure index, score)`; the refined scores are added to
/// it) with the lag limit `lag_limit_s` [s]. `refine(si, c)` scores more settings of
/// structure `si` around its best `c` (called once per structure; `None`: no
/// refinement); `accept(si)` fits structure `si` on all the records, and an error there
/// refuses the structure (noted in `refused[si]`).
pub fn choose<T>(
    cands: &mut Vec<(usize, CandidateScore)>,
    structs: &[Structure],
    refused: &mut [Option<String>],
    lag_limit_s: f64,
    mut refine: Option<Refine<'_>>,
    accept: &mut dyn FnMut(usize) -> Result<T, CalibrateError>,
) -> Result<Choice<T>, CalibrateError> {
    let mut refined = vec![false; structs.len()];
    loop {
        let best = pick(cands, lag_limit_s).ok_or_else(|| CalibrateError::NoStructure {
            refused: refused.iter().flatten().cloned().collect(),
        })?;
        let (si, c) = cands[best].clone();
        if let Some(refine) = refine.as_mut().filter(|_| !refined[si]) {
            refined[si] = true;
            for extra in refine(si, &c)? {
                cands.push((si, extra));
            }
            continue;
        }
        match accept(si) {
            Ok(accepted) => {
                return Ok(Choice {
                    structure_index: si,
                    candidate: c,
                    accepted,
                })
            }
            Err(e) => {
                refused[si] = Some(format!("{} (all records): {e}", structs[si].label()));
                cands.retain(|(s, _)| *s != si);
            }
        }
    }
}

/// Sort the scores by the yardstick: within the lag limit first, then by wind RMSE.
pub fn rank(cands: &mut [CandidateScore], lag_limit_s: f64) {
    cands.sort_by(|a, b| {
        let la = a.wind_lag_s.abs() > lag_limit_s;
        let lb = b.wind_lag_s.abs() > lag_limit_s;
        la.cmp(&lb)
            .then(a.wind_rmse_m_s.total_cmp(&b.wind_rmse_m_s))
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::TowerSignal;

    fn score(q: f64, rmse: f64, lag: f64) -> CandidateScore {
        CandidateScore {
            structure: String::new(),
            q_n2_per_s: q,
            gamma: 0.97,
            thrust_corr: 0.9,
            wind_rmse_m_s: rmse,
            wind_corr: 0.9,
            wind_lag_s: lag,
        }
    }

    fn structs(n: usize) -> Vec<Structure> {
        (0..n)
            .map(|k| Structure {
                signals: vec![TowerSignal::Deflection],
                order: Some(2 * k + 2),
            })
            .collect()
    }

    #[test]
    fn the_lowest_rmse_within_the_lag_limit_wins_else_the_smallest_lag() {
        let c = vec![
            (0, score(1.0, 0.3, 0.4)),
            (1, score(1.0, 0.5, 0.2)),
            (1, score(1.0, 0.4, -0.25)),
        ];
        assert_eq!(pick(&c, 0.3), Some(2));
        assert_eq!(pick(&c, 0.1), Some(1));
        assert_eq!(pick(&[], 0.3), None);
    }

    /// [`choose`] with the lag limit 0.3 s and a refinement, which must succeed.
    fn choose_refined(
        cands: &mut Vec<(usize, CandidateScore)>,
        s: &[Structure],
        refused: &mut [Option<String>],
        refine: Refine<'_>,
        accept: &mut dyn FnMut(usize) -> Result<usize, CalibrateError>,
    ) -> Choice<usize> {
        choose(cands, s, refused, 0.3, Some(refine), accept).unwrap()
    }

    #[test]
    fn a_structure_is_refined_once_and_refused_if_it_does_not_fit_whole() {
        let s = structs(2);
        let mut cands = vec![(0, score(10.0, 0.3, 0.1)), (1, score(10.0, 0.35, 0.1))];
        let mut refused = vec![None, None];
        let mut refinements = Vec::new();
        let mut refine = |si: usize, c: &CandidateScore| {
            refinements.push(si);
            // Structure 1's refinement is better than everything.
            Ok(if si == 1 {
                vec![score(c.q_n2_per_s * 3.0, 0.2, 0.1)]
            } else {
                Vec::new()
            })
        };
        // Structure 0 fits whole, structure 1 does not.
        let mut accept = |si: usize| {
            if si == 1 {
                Err(CalibrateError::NoRecords)
            } else {
                Ok(si * 10)
            }
        };
        let c = choose_refined(&mut cands, &s, &mut refused, &mut refine, &mut accept);
        assert_eq!(refinements, [0]);
        assert_eq!((c.structure_index, c.accepted), (0, 0));
        assert_eq!(c.candidate.wind_rmse_m_s, 0.3);
        assert!(refused[0].is_none());

        // The other way round: 1's refinement wins, 1 is refused, 0 is taken after its own
        // refinement.
        let mut cands = vec![(0, score(10.0, 0.35, 0.1)), (1, score(10.0, 0.3, 0.1))];
        let mut refused = vec![None, None];
        let mut order = Vec::new();
        let mut refine = |si: usize, c: &CandidateScore| {
            order.push(si);
            Ok(vec![score(c.q_n2_per_s * 3.0, c.wind_rmse_m_s - 0.01, 0.1)])
        };
        let c = choose_refined(&mut cands, &s, &mut refused, &mut refine, &mut accept);
        assert_eq!(order, [1, 0]);
        assert_eq!(c.structure_index, 0);
        assert_eq!(c.candidate.q_n2_per_s, 30.0);
        assert!(cands.iter().all(|(si, _)| *si == 0));
        assert!(refused[1]
            .as_deref()
            .unwrap()
            .contains("(all records): no data records given"));
    }

    #[test]
    fn nothing_left_is_an_error_naming_the_refusals() {
        let s = structs(1);
        let mut cands = vec![(0, score(10.0, 0.3, 0.1))];
        let mut refused = vec![None];
        let e = choose::<()>(&mut cands, &s, &mut refused, 0.3, None, &mut |_| {
            Err(CalibrateError::NoTuning)
        })
        .unwrap_err();
        assert!(
            matches!(e, CalibrateError::NoStructure { ref refused } if refused.len() == 1),
            "{e}"
        );
    }

    #[test]
    fn the_ranking_puts_the_lag_limit_first() {
        let mut c = vec![
            score(1.0, 0.2, 0.5),
            score(1.0, 0.4, 0.1),
            score(1.0, 0.3, 0.2),
        ];
        rank(&mut c, 0.3);
        let r: Vec<f64> = c.iter().map(|c| c.wind_rmse_m_s).collect();
        assert_eq!(r, [0.3, 0.4, 0.2]);
    }
}
