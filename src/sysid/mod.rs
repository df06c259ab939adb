//! Subspace identification of the tower model (N4SID family, Van Overschee & De Moor),
//! `docs/method.md` §3: from records of thrust `u` [N] and outputs `y` (tower-top
//! deflection [m], optionally accelerations) to a [`TowerModel`] in innovation form
//!
//! ```text
//! x[k+1] = A x[k] + B u[k] + K e[k],   y[k] = C x[k] + D u[k] + e[k],   E[e e'] = Re.
//! ```
//!
//! Steps of [`identify`]:
//! 1. check the data ([`IdData::validate`]); optionally decimate with an anti-alias filter
//!    ([`decimate`]); hold out the tail of each record for validation;
//! 2. remove the means and scale to unit variance (pooled over records; stored in the model);
//! 3. form `G = H H' / J` of the block-Hankel matrix `H = [Up; Uf; Yp; Yf]` of all records
//!    from lagged correlations ([`gram`]), `O(N (m+p)² i)`, and its Cholesky factor L, the
//!    L of the LQ factorisation of `H / sqrt(J)`;
//! 4. oblique projections `Oi`, `Oi-1`, weighted SVD, order, `Γi`, states; then A and C from
//!    the shift invariance of `Γi` and B, D from an output-error least squares on the data
//!    (default, [`output_error`]) or all four from the state regression (Algorithm 1);
//!    D = 0 by default; residual covariance, K from the Riccati equation ([`subspace`]);
//! 5. check stability (spectral radius < 1, else error or reflection, [`Stability`]);
//! 6. report singular values, order, modes, static gain, and one-step and free-run VAF on
//!    the held-out data ([`IdReport`]).
//!
//! The core [`n4sid`] handles m inputs and p outputs; the tower entry points take one input.

pub mod data;
pub mod decimate;
pub mod error;
pub mod gram;
pub mod options;
pub mod order;
pub mod output_error;
pub mod predict;
pub mod report;
pub mod stabilise;
pub mod subspace;
#[cfg(test)]
#[path = "../../tests/sysid_support/mod.rs"]
mod sysid_support;
#[cfg(test)]
mod tests;

pub use data::{IdData, Scaling};
pub use error::SysIdError;
pub use gram::MimoRecord;
pub use options::{Algorithm, GainMethod, N4sidOptions, OrderSelection, Stability, Weighting};
pub use predict::{
    estimate_initial_state, predict_one_step, predict_one_step_from, simulate, simulate_from, vaf,
};
pub use report::{IdReport, Identification, ValidationSource};
pub use subspace::{n4sid, OrderScore, RejectedOrder, StateSpace, SubspaceFit};

use crate::model::TowerModel;

/// Identify the tower model from `data`, holding out the tail fraction
/// `opts.validation_fraction` of every record for the VAF figures of the report.
pub fn identify(data: &IdData, opts: &N4sidOptions) -> Result<Identification, SysIdError> {
    opts.validate()?;
    data.validate()?;
    let dec = data.decimated(opts.decimation);
    if opts.validation_fraction > 0.0 {
        let (id, val) = dec.split_tail(opts.validation_fraction);
        let source = ValidationSource::HeldOut {
            fraction: opts.validation_fraction,
        };
        identify_decimated(&id, &val, source, opts)
    } else {
        identify_decimated(&dec, &dec, ValidationSource::IdentificationData, opts)
    }
}

/// Identify the tower model from `data` (all of it) and compute the VAF figures on the
/// separate records `validation` (same sample time and output channels).
pub fn identify_with_validation(
    data: &IdData,
    validation: &IdData,
    opts: &N4sidOptions,
) -> Result<Identification, SysIdError> {
    opts.validate()?;
    data.validate()?;
    validation.validate()?;
    if validation.output_channels != data.output_channels {
        return Err(SysIdError::Inconsistent {
            record: 0,
            what: format!(
                "validation outputs {:?} differ from identification outputs {:?}",
                validation.output_channels, data.output_channels
            ),
        });
    }
    if (validation.ts - data.ts).abs() > 1e-9 * data.ts {
        return Err(SysIdError::Inconsistent {
            record: 0,
            what: format!(
                "validation sample time {} s differs from identification sample time {} s",
                validation.ts, data.ts
            ),
        });
    }
    identify_decimated(
        &data.decimated(opts.decimation),
        &validation.decimated(opts.decimation),
        ValidationSource::Separate,
        opts,
    )
}

fn identify_decimated(
    id: &IdData,
    val: &IdData,
    source: ValidationSource,
    opts: &N4sidOptions,
) -> Result<Identification, SysIdError> {
    for (r, u) in id.u.iter().enumerate() {
        if u.len() < 2 * opts.horizon {
            return Err(SysIdError::RecordTooShort {
                record: r,
                needed: 2 * opts.horizon,
                available: u.len(),
                horizon: opts.horizon,
                decimation: opts.decimation,
            });
        }
    }
    let scaling = Scaling::from_data(id)?;
    let records = scaling.apply(id);
    let fit = n4sid(&records, id.ts, opts)?;
    let sm = fit.model;
    let model = TowerModel {
        sample_time_s: id.ts,
        a: sm.a,
        b: sm.b,
        c: sm.c,
        d: sm.d,
        k: sm.k,
        innovation_covariance: sm.re,
        input_scale_n: scaling.input_scale,
        input_offset_n: scaling.input_offset,
        output_scale: scaling.output_scale,
        output_offset: scaling.output_offset,
        output_channels: id.output_channels.clone(),
    };

    let (val, source) = if val.samples() >= 2 {
        (val, source)
    } else {
        (id, ValidationSource::IdentificationData)
    };
    let (vaf_one_step, vaf_free_run) = validate_model(&model, val)?;
    let static_gain = match model.static_gain() {
        Some(g) => g.iter().copied().collect(),
        None => vec![f64::NAN; model.outputs()],
    };
    let report = IdReport {
        singular_values: fit.singular_values,
        order: model.order(),
        order_automatic: fit.order_automatic,
        rejected_orders: fit.rejected_orders,
        order_scores: fit.order_scores,
        order_selection: opts.order_selection,
        horizon: opts.horizon,
        weighting: opts.weighting,
        algorithm: opts.algorithm,
        decimation: opts.decimation,
        sample_time_s: model.sample_time_s,
        force_zero_d: opts.force_zero_d,
        gain: opts.gain,
        stabilised: fit.stabilised,
        spectral_radius: model.spectral_radius(),
        modes: model.modes(),
        static_gain,
        identification_columns: fit.columns,
        regularisation: fit.regularisation,
        validation: source,
        validation_samples: val.samples(),
        output_channels: model.output_channels.clone(),
        vaf_one_step,
        vaf_free_run,
    };
    Ok(Identification { model, report })
}

/// One-step and free-run VAF per output over all records of `val` (pooled).
fn validate_model(model: &TowerModel, val: &IdData) -> Result<(Vec<f64>, Vec<f64>), SysIdError> {
    let p = model.outputs();
    let mut y_all = vec![Vec::new(); p];
    let mut one_all = vec![Vec::new(); p];
    let mut free_all = vec![Vec::new(); p];
    for (u, y) in val.u.iter().zip(&val.y) {
        if u.is_empty() {
            continue;
        }
        let x0 = estimate_initial_state(model, u, y)?;
        let one = predict_one_step_from(model, u, y, &x0)?;
        let free = simulate_from(model, u, &x0)?;
        for i in 0..p {
            y_all[i].extend_from_slice(&y[i]);
            one_all[i].extend_from_slice(&one[i]);
            free_all[i].extend_from_slice(&free[i]);
        }
    }
    let v = |hat: &[Vec<f64>]| -> Vec<f64> {
        (0..p)
            .map(|i| vaf(&y_all[i], &hat[i]).unwrap_or(f64::NAN))
            .collect()
    };
    Ok((v(&one_all), v(&free_all)))
}
