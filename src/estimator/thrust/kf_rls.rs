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

use super::{scale_outputs, EstimatorError, EstimatorSettings, NoiseCovariances, ThrustEstimate};
use crate::linalg::steady_state_kalman;
use crate::model::TowerModel;
use nalgebra::{DMatrix, DVector};

/// Kalman filter + RLS thrust estimator. All buffers are allocated in [`KfRls::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct KfRls {
    model: TowerModel,
    /// Kalman gain of the no-input filter.
    kf: DMatrix<f64>,
    /// A - Kf C.
    f: DMatrix<f64>,
    /// B as a vector.
    b: DVector<f64>,
    /// D as a vector.
    d: DVector<f64>,
    /// Re⁻¹.
    re_inv: DMatrix<f64>,
    gamma: f64,
    t0_s: f64,
    p0_s: f64,
    // State.
    x: DVector<f64>,
    m: DVector<f64>,
    t_s: f64,
    pb: f64,
    // Scratch.
    y_s: DVector<f64>,
    z: DVector<f64>,
    bs: DVector<f64>,
    w: DVector<f64>,
    xn: DVector<f64>,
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
        let mut e = KfRls {
            f: &model.a - &kf * &model.c,
            kf,
            b: model.b.column(0).into_owned(),
            d: model.d.column(0).into_owned(),
            re_inv,
            gamma: g,
            t0_s: model.to_scaled_input(s.initial_thrust_n),
            p0_s: p0,
            x: DVector::zeros(n),
            m: DVector::zeros(n),
            t_s: 0.0,
            pb: p0,
            y_s: DVector::zeros(p),
            z: DVector::zeros(p),
            bs: DVector::zeros(p),
            w: DVector::zeros(p),
            xn: DVector::zeros(n),
            model: model.clone(),
        };
        e.reset();
        Ok(e)
    }

    /// Return to the initial state.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
        self.m.fill(0.0);
        self.t_s = self.t0_s;
        self.pb = self.p0_s;
    }

    /// Advance one sample. Allocates nothing.
    pub fn step(&mut self, y: &[f64]) -> ThrustEstimate {
        let mdl = &self.model;
        scale_outputs(mdl, y, &mut self.y_s);
        // z̄ = y - C x̄ ; Bs = C M + D.
        self.z.copy_from(&self.y_s);
        self.z.gemv(-1.0, &mdl.c, &self.x, 1.0);
        self.bs.copy_from(&self.d);
        self.bs.gemv(1.0, &mdl.c, &self.m, 1.0);
        // Innovation with the current input estimate, before the update.
        let r0 = self.z[0] - self.bs[0] * self.t_s;
        let predicted = self.y_s[0] - r0;
        // RLS.
        self.w.gemv(1.0, &self.re_inv, &self.bs, 0.0);
        let pb_pred = self.pb / self.gamma;
        let d = self.bs.dot(&self.w);
        let denom = 1.0 + pb_pred * d;
        // Kb = pb_pred w' / denom ; residual r = z̄ - Bs T.
        let mut kb_r = 0.0;
        for i in 0..self.z.len() {
            kb_r += self.w[i] * (self.z[i] - self.bs[i] * self.t_s);
        }
        self.t_s += pb_pred * kb_r / denom;
        self.pb = pb_pred / denom;
        // Propagate the no-input filter and the sensitivity.
        self.xn.gemv(1.0, &mdl.a, &self.x, 0.0);
        self.xn.gemv(1.0, &self.kf, &self.z, 1.0);
        std::mem::swap(&mut self.x, &mut self.xn);
        self.xn.gemv(1.0, &self.f, &self.m, 0.0);
        self.xn += &self.b;
        std::mem::swap(&mut self.m, &mut self.xn);
        ThrustEstimate {
            thrust_n: mdl.from_scaled_input(self.t_s),
            thrust_std_n: self.pb.max(0.0).sqrt() * mdl.input_scale_n,
            innovation: r0 * mdl.output_scale[0],
            predicted_output: mdl.from_scaled_output(0, predicted),
        }
    }

    /// Dynamic state `[x̄, M, T, Pb]`.
    pub fn state(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.x.iter().chain(self.m.iter()).copied().collect();
        v.push(self.t_s);
        v.push(self.pb);
        v
    }

    /// Restore [`KfRls::state`].
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        let n = self.x.len();
        if s.len() != 2 * n + 2 {
            return false;
        }
        self.x.copy_from_slice(&s[..n]);
        self.m.copy_from_slice(&s[n..2 * n]);
        self.t_s = s[2 * n];
        self.pb = s[2 * n + 1];
        true
    }
}
