//! Error statistics of a fitted model on a subset of a dataset.

use super::Dataset;

/// Errors of a model on one subset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetErrors {
    /// Number of samples.
    pub n: usize,
    /// Weighted mean square error of λ [1].
    pub mse_tsr: f64,
    /// Largest |error| of λ [1].
    pub max_abs_tsr: f64,
    /// RMS error of the wind speed `ωR/λ` over the samples with a known tip speed [m/s].
    pub rmse_wind_m_s: Option<f64>,
    /// Mean absolute error of the wind speed, likewise [m/s].
    pub mae_wind_m_s: Option<f64>,
}

/// Errors of a model fitted without iterations (RBF).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitReport {
    /// On the training samples.
    pub train: SetErrors,
    /// On the held-out test samples, if any.
    pub test: Option<SetErrors>,
}

/// Errors of `predict(ratio, pitch) -> λ` on the samples `idx` of `ds` (λ, and wind speed
/// `ωR/λ` where the tip speed is known from the sample or from `tip_speed`).
pub(crate) fn set_errors(
    ds: &Dataset,
    idx: &[usize],
    tip_speed: Option<f64>,
    predict: impl Fn(f64, f64) -> f64,
) -> SetErrors {
    let (mut se, mut wsum, mut max_abs) = (0.0, 0.0, 0.0_f64);
    let (mut v_se, mut v_ae, mut nv) = (0.0, 0.0, 0usize);
    for &i in idx {
        let s = &ds.samples[i];
        let l = predict(s.ratio, s.pitch_rad);
        let e = l - s.tsr;
        se += s.weight * e * e;
        wsum += s.weight;
        max_abs = max_abs.max(e.abs());
        if let Some(u) = s.tip_speed_m_s.or(tip_speed) {
            let dv = u / l - u / s.tsr;
            v_se += dv * dv;
            v_ae += dv.abs();
            nv += 1;
        }
    }
    SetErrors {
        n: idx.len(),
        mse_tsr: if wsum > 0.0 { se / wsum } else { f64::NAN },
        max_abs_tsr: max_abs,
        rmse_wind_m_s: (nv > 0).then(|| (v_se / nv as f64).sqrt()),
        mae_wind_m_s: (nv > 0).then(|| v_ae / nv as f64),
    }
}
