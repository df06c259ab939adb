//! Stage 2, the candidates: the tower model structures (the signals the model uses and
//! its order) and the estimator settings (q, γ) the folds score.

use super::options::CalibrateOptions;
use super::Signals;
use crate::calibration::ThrustMethod;
use crate::model::TowerSignal;
use serde::{Deserialize, Serialize};

/// The q steps of the first search, in half decades of `q0` (see [`settings_grid`]):
/// whole decades from 1e-3 to 1e4.
pub fn coarse_steps() -> Vec<i32> {
    (-6..=8).step_by(2).collect()
}

/// The q steps of the refinement around a candidate of `q` [N²/s]: the half decades on
/// either side, in steps of `q0` (see [`settings_grid`]).
pub fn refine_steps(q: f64, q0: f64) -> [i32; 2] {
    let k = (2.0 * (q / q0).log10()).round() as i32;
    [k - 1, k + 1]
}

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
pub fn settings_grid(opts: &CalibrateOptions, q0: f64, ks: &[i32]) -> Vec<(f64, f64)> {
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

#[cfg(test)]
mod tests {
    use super::super::testing::record;
    use super::*;

    #[test]
    fn structures_span_the_signal_subsets_the_records_hold_and_the_orders() {
        let mut a = record("a.csv", 10, 0.1);
        a.base_moment_n_m = Some(vec![0.0; 10]);
        let opts = CalibrateOptions::default();
        let s = structures(std::slice::from_ref(&a), &opts);
        // {deflection}, {moment}, {deflection, moment} × (auto, 2, 4, .., max order).
        let orders = 1 + opts.sysid.max_order / 2;
        assert_eq!(s.len(), 3 * orders);
        assert_eq!(s[0].label(), "deflection, n auto");
        assert_eq!(s[1].label(), "deflection, n = 2");
        assert!(s.iter().any(|s| s.label() == "deflection+moment, n = 4"));
        // A record without the moment takes it out of every candidate.
        let b = record("b.csv", 10, 0.1);
        assert!(structures(&[a, b], &opts)
            .iter()
            .all(|s| s.signals == [TowerSignal::Deflection]));
    }

    #[test]
    fn the_grid_spans_decades_of_the_walk_intensity() {
        let opts = CalibrateOptions::default();
        let g = settings_grid(&opts, 100.0, &coarse_steps());
        assert_eq!(g.len(), 8);
        assert!(
            (g[0].0 - 0.1).abs() < 1e-12 && (g[7].0 - 1e6).abs() < 1e-6,
            "{g:?}"
        );
        assert!(g.iter().all(|&(_, gamma)| gamma == 0.97));
        let rls = CalibrateOptions {
            method: ThrustMethod::KfRls,
            ..CalibrateOptions::default()
        };
        assert_eq!(settings_grid(&rls, 100.0, &[0]).len(), 4);
        assert_eq!(refine_steps(1000.0, 100.0), [1, 3]);
        let fixed = CalibrateOptions {
            thrust_process_noise_n2_per_s: Some(5.0),
            ..CalibrateOptions::default()
        };
        assert_eq!(
            settings_grid(&fixed, 100.0, &coarse_steps()),
            vec![(5.0, 0.97)]
        );
    }

    #[test]
    fn the_walk_intensity_is_the_variance_of_the_steps_over_the_sample_time() {
        let mut a = record("a.csv", 5, 0.5);
        a.thrust_n = vec![0.0, 10.0, 0.0, 10.0, 0.0];
        // Steps ±10, mean 0: variance 100, over 0.5 s.
        assert!((thrust_walk_intensity(&[a]) - 200.0).abs() < 1e-9);
        // Never below 1 N²/s.
        assert_eq!(thrust_walk_intensity(&[record("b.csv", 1, 0.1)]), 1.0);
    }
}
