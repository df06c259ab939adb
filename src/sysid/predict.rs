//! Using an identified [`TowerModel`]: free-run simulation, the one-step-ahead Kalman
//! predictor, initial-state estimation, and the variance accounted for (VAF).
//!
//! All functions take and return physical units (thrust [N], outputs in their channel
//! units) and convert with the model's offsets and scales. States are in scaled units.
//!
//! ```text
//! free run:   x[k+1] = A x[k] + B u_s[k],                      ŷ_s[k] = C x[k] + D u_s[k]
//! predictor:  x[k+1] = A x[k] + B u_s[k] + K (y_s[k] - ŷ_s[k]), ŷ_s[k] = C x[k] + D u_s[k]
//! VAF = 100 % · (1 - var(y - ŷ) / var(y))
//! ```

use super::error::SysIdError;
use crate::model::TowerModel;
use nalgebra::{DMatrix, DVector};

/// Free-run response to thrust `u` [N] from the zero (scaled) state, i.e. starting at the
/// operating point of the model's offsets. Returns `y[channel][sample]`.
pub fn simulate(model: &TowerModel, u: &[f64]) -> Vec<Vec<f64>> {
    run(model, u, None, &DVector::zeros(model.order()))
}

/// Free-run response from the scaled initial state `x0` (length n).
pub fn simulate_from(
    model: &TowerModel,
    u: &[f64],
    x0: &DVector<f64>,
) -> Result<Vec<Vec<f64>>, SysIdError> {
    check_state(model, x0)?;
    Ok(run(model, u, None, x0))
}

/// One-step-ahead prediction `ŷ[k | k-1]` of the outputs `y[channel][sample]` from thrust
/// `u` [N] and the past outputs, with the Kalman predictor of the innovation model,
/// starting from the zero state.
pub fn predict_one_step(
    model: &TowerModel,
    u: &[f64],
    y: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>, SysIdError> {
    check_outputs(model, u, y)?;
    Ok(run(model, u, Some(y), &DVector::zeros(model.order())))
}

/// One-step-ahead prediction as [`predict_one_step`], from the scaled initial state `x0`.
pub fn predict_one_step_from(
    model: &TowerModel,
    u: &[f64],
    y: &[Vec<f64>],
    x0: &DVector<f64>,
) -> Result<Vec<Vec<f64>>, SysIdError> {
    check_outputs(model, u, y)?;
    check_state(model, x0)?;
    Ok(run(model, u, Some(y), x0))
}

/// Least-squares initial state (scaled units) of the free run that best fits `y`:
/// `min_x0 Σ_k |y_s[k] - ŷ_s,0[k] - C A^k x0|²`, with `ŷ_s,0` the zero-state response.
pub fn estimate_initial_state(
    model: &TowerModel,
    u: &[f64],
    y: &[Vec<f64>],
) -> Result<DVector<f64>, SysIdError> {
    check_outputs(model, u, y)?;
    let n = model.order();
    let p = model.outputs();
    let y0 = simulate(model, u);
    let mut phi = model.c.clone(); // C A^k
    let mut normal = DMatrix::<f64>::zeros(n, n);
    let mut rhs = DVector::<f64>::zeros(n);
    for k in 0..u.len() {
        let r = DVector::from_iterator(
            p,
            (0..p).map(|i| (y[i][k] - y0[i][k]) / model.output_scale[i]),
        );
        normal += phi.transpose() * &phi;
        rhs += phi.transpose() * r;
        phi = &phi * &model.a;
        if phi.amax() < 1e-15 * model.c.amax() {
            break; // the free response has died out
        }
    }
    let scale = normal.amax().max(f64::MIN_POSITIVE);
    for k in 0..n {
        normal[(k, k)] += 1e-12 * scale;
    }
    normal
        .cholesky()
        .map(|ch| ch.solve(&rhs))
        .ok_or(SysIdError::SingularLeastSquares {
            step: "initial state",
            rcond: 0.0,
        })
}

/// Variance accounted for, `100 (1 - var(y - ŷ) / var(y))` [%]. `None` if the lengths
/// differ, the signals are empty, or `y` is constant.
pub fn vaf(y: &[f64], y_hat: &[f64]) -> Option<f64> {
    if y.len() != y_hat.len() || y.is_empty() {
        return None;
    }
    let var = |x: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = x.collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / v.len() as f64
    };
    let vy = var(&mut y.iter().copied());
    if vy.is_nan() || vy <= 0.0 {
        return None;
    }
    let ve = var(&mut y.iter().zip(y_hat).map(|(a, b)| a - b));
    Some(100.0 * (1.0 - ve / vy))
}

fn check_state(model: &TowerModel, x0: &DVector<f64>) -> Result<(), SysIdError> {
    if x0.len() != model.order() {
        return Err(SysIdError::Inconsistent {
            record: 0,
            what: format!(
                "initial state has {} entries, model order is {}",
                x0.len(),
                model.order()
            ),
        });
    }
    Ok(())
}

fn check_outputs(model: &TowerModel, u: &[f64], y: &[Vec<f64>]) -> Result<(), SysIdError> {
    if y.len() != model.outputs() {
        return Err(SysIdError::Inconsistent {
            record: 0,
            what: format!(
                "{} output channels, the model has {}",
                y.len(),
                model.outputs()
            ),
        });
    }
    for (i, ch) in y.iter().enumerate() {
        if ch.len() != u.len() {
            return Err(SysIdError::Inconsistent {
                record: 0,
                what: format!(
                    "output {i} has {} samples, the thrust has {}",
                    ch.len(),
                    u.len()
                ),
            });
        }
    }
    Ok(())
}

/// Shared loop: free run (`y = None`) or predictor (`y = Some`).
fn run(model: &TowerModel, u: &[f64], y: Option<&[Vec<f64>]>, x0: &DVector<f64>) -> Vec<Vec<f64>> {
    let p = model.outputs();
    let mut x = x0.clone();
    let mut xn = DVector::<f64>::zeros(model.order());
    let mut yh = DVector::<f64>::zeros(p);
    let mut out = vec![Vec::with_capacity(u.len()); p];
    let b = model.b.column(0);
    let d = model.d.column(0);
    for (k, &uk) in u.iter().enumerate() {
        let us = model.to_scaled_input(uk);
        yh.gemv(1.0, &model.c, &x, 0.0);
        yh.axpy(us, &d, 1.0);
        xn.gemv(1.0, &model.a, &x, 0.0);
        xn.axpy(us, &b, 1.0);
        if let Some(y) = y {
            let e = DVector::from_iterator(
                p,
                (0..p).map(|i| model.to_scaled_output(i, y[i][k]) - yh[i]),
            );
            xn.gemv(1.0, &model.k, &e, 1.0);
        }
        for (i, o) in out.iter_mut().enumerate() {
            o.push(model.from_scaled_output(i, yh[i]));
        }
        std::mem::swap(&mut x, &mut xn);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn first_order(a: f64, k: f64) -> TowerModel {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        TowerModel {
            sample_time_s: 0.1,
            a: m(a),
            b: m(1.0 - a),
            c: m(1.0),
            d: m(0.0),
            k: m(k),
            innovation_covariance: m(1.0),
            input_scale_n: 2.0,
            input_offset_n: 10.0,
            output_scale: vec![0.5],
            output_offset: vec![1.0],
            output_channels: vec!["y".into()],
        }
    }

    #[test]
    fn step_response_reaches_the_static_gain_in_physical_units() {
        let model = first_order(0.9, 0.0);
        // Thrust step from the offset 10 N to 14 N: scaled input 2, unit static gain in
        // scaled units, so y -> 1 + 2 * 0.5 = 2.
        let y = simulate(&model, &vec![14.0; 200]);
        assert_relative_eq!(y[0][0], 1.0, epsilon = 1e-12);
        assert_relative_eq!(y[0][1], 1.0 + 0.5 * 2.0 * 0.1, epsilon = 1e-12);
        assert_relative_eq!(y[0][199], 2.0, epsilon = 1e-8);
        let g = model.static_gain().unwrap()[0];
        assert_relative_eq!(g, 0.25, epsilon = 1e-12); // 0.5 m / 2 N
    }

    #[test]
    fn predictor_with_unit_gain_on_a_random_walk_is_the_last_sample() {
        // a = 1 - b = 1 and K = 1: x[k+1] = y_s[k], so ŷ[k] = y[k-1].
        let model = first_order(1.0, 1.0);
        let y = vec![vec![1.0, 3.0, 2.0, 5.0, 4.0]];
        let yh = predict_one_step(&model, &[10.0; 5], &y).unwrap();
        assert_eq!(yh[0], vec![1.0, 1.0, 3.0, 2.0, 5.0]);
    }

    #[test]
    fn initial_state_is_recovered_from_a_free_decay() {
        let model = first_order(0.95, 0.0);
        let x0 = DVector::from_element(1, 3.0);
        let u = vec![10.0; 300];
        let y = simulate_from(&model, &u, &x0).unwrap();
        let x0_hat = estimate_initial_state(&model, &u, &y).unwrap();
        assert_relative_eq!(x0_hat[0], 3.0, epsilon = 1e-8);
    }

    #[test]
    fn vaf_known_values() {
        let y = [1.0, -1.0, 1.0, -1.0];
        assert_relative_eq!(vaf(&y, &y).unwrap(), 100.0);
        assert_relative_eq!(vaf(&y, &[0.0; 4]).unwrap(), 0.0);
        assert_relative_eq!(vaf(&y, &[0.5, -0.5, 0.5, -0.5]).unwrap(), 75.0);
        assert!(vaf(&y, &[0.0; 3]).is_none());
        assert!(vaf(&[2.0; 4], &[0.0; 4]).is_none());
    }
}
