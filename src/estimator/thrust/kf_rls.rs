//! Kalman filter with recursive least squares input estimation.
//!
//! The Kalman filter runs on the innovation model with the input set to zero
//! (predictor form, steady-state gain Kf):
//!
//! ```text
//! z̄(k)     = y(k) - C x̄(k|k-1)
//! x̄(k+1|k) = A x̄(k|k-1) + Kf z̄(k)
//! ```
//!
//! The unknown input's variation is process noise to this filter: Kf solves the
//! Riccati equation with `Q = K Re K' + B B' q Ts / scale²`, `S = K Re`,
//! `R = Re + diag(σ², 0, ...)` (q: the thrust process noise [N²/s], the same setting as
//! the augmented filter's; σ: the deflection sensor noise [m], scaled). With q = 0 and
//! σ = 0 the gain is the identified K; a larger q makes `A - Kf C` faster, so the
//! innovation answers a thrust change sooner, and the estimate lags less.
//!
//! A constant input T from k = 0 on biases this filter's prediction by `M(k) T` and
//! its innovation by `Bs(k) T`, with the sensitivity recursion
//!
//! ```text
//! Bs(k)   = C M(k) + D,        M(k+1) = (A - Kf C) M(k) + B,     M(0) = 0
//! ```
//!
//! and recursive least squares with forgetting factor γ estimates T from
//! `z̄(k) = Bs(k) T + e(k)`, `E[e e'] = Re` (the Riccati solution's innovation covariance
//! `C P C' + R` when Kf comes from it):
//!
//! ```text
//! Kb(k) = γ⁻¹ Pb Bs' (Bs γ⁻¹ Pb Bs' + Re)⁻¹ = γ⁻¹ Pb w' / (1 + γ⁻¹ Pb Bs' w),  w = Re⁻¹ Bs
//! T(k)  = T(k-1) + Kb(k) (z̄(k) - Bs(k) T(k-1))
//! Pb(k) = (1 - Kb(k) Bs(k)) γ⁻¹ Pb(k-1)
//! ```
//!
//! (the second form of Kb is the matrix-inversion lemma for a scalar input, so no
//! matrix is inverted per step). `Pb` is the variance of the thrust estimate.
//! `docs/method.md` §4.1 gives the paper's filter form too; with the identified
//! steady-state gain the predictor form needs one product fewer.
//!
//! Per step, one product ([`StepMatrix`]) of a matrix fixed at construction gives
//! `z̄`, `Bs`, `x̄(k+1|k) = (A - Kf C) x̄ + Kf y` and `M(k+1)` from `[x̄; M; y; 1]`; the
//! outputs agree with the textbook recursion to a few ulp of the scaled thrust (measured
//! in `fused_step_matches_the_textbook_form`).

use super::affine::StepMatrix;
use super::{EstimatorError, EstimatorSettings, NoiseCovariances, ThrustEstimate};
use crate::linalg::steady_state_kalman;
use crate::model::TowerModel;
use nalgebra::DMatrix;

/// Kalman filter + RLS thrust estimator. All buffers are allocated in [`KfRls::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct KfRls {
    model: TowerModel,
    /// `[z̄; Bs; x̄(k+1|k); M(k+1)] = G [x̄; M; y; 1]`: `2p + 2n` rows, `2n + p + 1`
    /// columns.
    step: StepMatrix,
    /// Re⁻¹, row by row (p × p).
    re_inv: StepMatrix,
    gamma: f64,
    t0_s: f64,
    p0_s: f64,
    /// `[x̄; M; y; 1]`: the state (x̄, M), the scaled measurement of the step, and 1.
    v: Vec<f64>,
    t_s: f64,
    pb: f64,
    // Scratch.
    out: Vec<f64>,
    w: Vec<f64>,
}

impl KfRls {
    /// Build from a model and settings.
    pub fn new(model: &TowerModel, s: &EstimatorSettings) -> Result<Self, EstimatorError> {
        let g = s.forgetting_factor;
        if !(g.is_finite() && g > 0.0 && g <= 1.0) {
            return Err(EstimatorError::Setting {
                name: "forgetting_factor",
                value: g,
                why: "must be in (0, 1]",
            });
        }
        let q = s.thrust_process_noise_n2_per_s;
        if !(q.is_finite() && q >= 0.0) {
            return Err(EstimatorError::Setting {
                name: "thrust_process_noise",
                value: q,
                why: "must be finite and >= 0 [N²/s]",
            });
        }
        let (n, p) = (model.order(), model.outputs());
        let noise = NoiseCovariances::new(model, s)?;
        // The filter gain and the innovation covariance the RLS weights with: the
        // identified ones, or those of the Riccati equation with the thrust's random walk
        // entering through B and the sensor noise added to R.
        let (kf, innovation_cov) = if q > 0.0 || NoiseCovariances::has_sensor_noise(s) {
            let q_u = q * model.sample_time_s / model.input_scale_n.powi(2);
            let qx = &noise.q + &model.b * model.b.transpose() * q_u;
            let (_, g) = steady_state_kalman(&model.a, &model.c, &qx, &noise.r, &noise.s)?;
            (g.predictor, g.innovation_covariance)
        } else {
            (model.k.clone(), model.innovation_covariance.clone())
        };
        let re_inv = innovation_cov
            .try_inverse()
            .ok_or(EstimatorError::SingularInnovation)?;
        let p0 = (s.initial_thrust_std_n / model.input_scale_n).powi(2);
        let f = &model.a - &kf * &model.c;
        // G = [-C 0 I 0; 0 C 0 D; F 0 Kf 0; 0 F 0 B].
        let (rows, cols) = (2 * p + 2 * n, 2 * n + p + 1);
        let mut gm = DMatrix::zeros(rows, cols);
        gm.view_mut((0, 0), (p, n)).copy_from(&(-&model.c));
        gm.view_mut((0, 2 * n), (p, p)).fill_diagonal(1.0);
        gm.view_mut((p, n), (p, n)).copy_from(&model.c);
        gm.view_mut((p, cols - 1), (p, 1)).copy_from(&model.d);
        gm.view_mut((2 * p, 0), (n, n)).copy_from(&f);
        gm.view_mut((2 * p, 2 * n), (n, p)).copy_from(&kf);
        gm.view_mut((2 * p + n, n), (n, n)).copy_from(&f);
        gm.view_mut((2 * p + n, cols - 1), (n, 1))
            .copy_from(&model.b);
        let mut e = KfRls {
            step: StepMatrix::new(&gm),
            re_inv: StepMatrix::new(&re_inv),
            gamma: g,
            t0_s: model.to_scaled_input(s.initial_thrust_n),
            p0_s: p0,
            v: vec![0.0; cols],
            t_s: 0.0,
            pb: p0,
            out: vec![0.0; rows],
            w: vec![0.0; p],
            model: model.clone(),
        };
        e.reset();
        Ok(e)
    }

    /// Return to the initial state.
    pub fn reset(&mut self) {
        self.v.fill(0.0);
        if let Some(one) = self.v.last_mut() {
            *one = 1.0;
        }
        self.t_s = self.t0_s;
        self.pb = self.p0_s;
    }

    /// Advance one sample. Allocates nothing.
    pub fn step(&mut self, y: &[f64]) -> ThrustEstimate {
        let mdl = &self.model;
        let (n, p) = (mdl.order(), mdl.outputs());
        for (i, v) in self.v[2 * n..2 * n + p].iter_mut().enumerate() {
            *v = mdl.to_scaled_output(i, y.get(i).copied().unwrap_or(f64::NAN));
        }
        self.step.apply(&self.v, &mut self.out);
        let (z, rest) = self.out.split_at(p);
        let (bs, next) = rest.split_at(p);
        // Innovation with the current input estimate, before the update.
        let r0 = z[0] - bs[0] * self.t_s;
        let predicted = self.v[2 * n] - r0;
        // RLS: w = Re⁻¹ Bs, Kb = pb_pred w' / (1 + pb_pred Bs' w), residual z̄ - Bs T.
        self.re_inv.apply(bs, &mut self.w);
        let pb_pred = self.pb / self.gamma;
        let mut d = 0.0;
        let mut kb_r = 0.0;
        for i in 0..p {
            d += bs[i] * self.w[i];
            kb_r += self.w[i] * (z[i] - bs[i] * self.t_s);
        }
        let denom = 1.0 + pb_pred * d;
        self.t_s += pb_pred * kb_r / denom;
        self.pb = pb_pred / denom;
        // The no-input filter's and the sensitivity's next values.
        self.v[..2 * n].copy_from_slice(next);
        ThrustEstimate {
            thrust_n: mdl.from_scaled_input(self.t_s),
            thrust_std_n: self.pb.max(0.0).sqrt() * mdl.input_scale_n,
            innovation: r0 * mdl.output_scale[0],
            predicted_output: mdl.from_scaled_output(0, predicted),
        }
    }

    /// Dynamic state `[x̄, M, T, Pb]`.
    pub fn state(&self) -> Vec<f64> {
        let mut v = self.v[..2 * self.model.order()].to_vec();
        v.push(self.t_s);
        v.push(self.pb);
        v
    }

    /// Restore [`KfRls::state`].
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        let n = self.model.order();
        if s.len() != 2 * n + 2 {
            return false;
        }
        self.v[..2 * n].copy_from_slice(&s[..2 * n]);
        self.t_s = s[2 * n];
        self.pb = s[2 * n + 1];
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::ThrustMethod;
    use nalgebra::DVector;

    #[test]
    fn fused_step_matches_the_textbook_form() {
        // Two outputs; q = 0 and no sensor noise, so Kf = K and Re the identified ones.
        let mdl = super::super::test_model();
        let ts = mdl.sample_time_s;
        let s = EstimatorSettings {
            method: ThrustMethod::KfRls,
            forgetting_factor: 0.995,
            thrust_process_noise_n2_per_s: 0.0,
            deflection_noise_std_m: 0.0,
            initial_thrust_n: 2.5e5,
            initial_thrust_std_n: 1e5,
        };
        let mut e = KfRls::new(&mdl, &s).unwrap();
        let re_inv = mdl.innovation_covariance.clone().try_inverse().unwrap();
        let f = &mdl.a - &mdl.k * &mdl.c;
        let (mut x, mut m) = (DVector::zeros(2), DVector::zeros(2));
        let mut t = mdl.to_scaled_input(s.initial_thrust_n);
        let mut pb = (s.initial_thrust_std_n / mdl.input_scale_n).powi(2);
        let mut worst: f64 = 0.0;
        for k in 0..4000 {
            let tk = k as f64 * ts;
            let y = [0.2 + 0.03 * (2.1 * tk).sin(), 0.1 + 0.2 * (5.3 * tk).cos()];
            let est = e.step(&y);
            let ys = DVector::from_fn(2, |i, _| mdl.to_scaled_output(i, y[i]));
            let zb = &ys - &mdl.c * &x;
            let bs = &mdl.c * &m + mdl.d.column(0);
            let wv = &re_inv * &bs;
            let pp = pb / s.forgetting_factor;
            let denom = 1.0 + pp * bs.dot(&wv);
            t += pp * wv.dot(&(&zb - &bs * t)) / denom;
            pb = pp / denom;
            x = &mdl.a * &x + &mdl.k * &zb;
            m = &f * &m + mdl.b.column(0);
            worst = worst.max((est.thrust_n - mdl.from_scaled_input(t)).abs() / mdl.input_scale_n);
            worst = worst
                .max((est.thrust_std_n - pb.sqrt() * mdl.input_scale_n).abs() / mdl.input_scale_n);
        }
        eprintln!("kf-rls: largest scaled difference from the textbook form {worst:e}");
        // In scaled units (thrust / input scale): a few ulp of the thrust's range.
        assert!(worst < 1e-13, "largest scaled difference {worst:e}");
    }
}
