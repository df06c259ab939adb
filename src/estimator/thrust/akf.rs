//! Augmented Kalman filter: the thrust is a state with random-walk dynamics.
//!
//! ```text
//! xa = [x; u],   Aa = [A B; 0 1],   Ca = [C D]
//! xa[k+1] = Aa xa[k] + [K e[k]; η[k]],   y[k] = Ca xa[k] + e[k]
//! E[e e'] = Re,  E[η²] = q Ts / scale²,  so Qa = [K Re K' 0; 0 q̃], Sa = [K Re; 0]
//! ```
//!
//! With a sensor noise σ [m] on the deflection, the measurement covariance is
//! `R = Re + diag(σ², 0, ...)` (scaled) in place of Re.
//!
//! The steady-state predicted covariance Pa solves the Riccati equation
//! ([`crate::linalg::dare`]); [`crate::linalg::kalman_gains`] gives the predictor gain is `Kp = (Aa Pa Ca' + Sa) S⁻¹` and the
//! filter gain `L = Pa Ca' S⁻¹` with `S = Ca Pa Ca' + Re`. Each step reports the
//! filtered thrust `u(k|k) = u(k|k-1) + L_u z(k)` and its standard deviation from
//! `P(k|k) = Pa - L Ca Pa`.

use super::{scale_outputs, EstimatorError, EstimatorSettings, NoiseCovariances, ThrustEstimate};
use crate::linalg::steady_state_kalman;
use crate::model::TowerModel;
use nalgebra::{DMatrix, DVector};

/// Augmented Kalman filter thrust estimator. All buffers are allocated in [`Akf::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Akf {
    model: TowerModel,
    aa: DMatrix<f64>,
    ca: DMatrix<f64>,
    kp: DMatrix<f64>,
    /// Last row of the filter gain (thrust), 1×p.
    l_u: DVector<f64>,
    /// Filtered thrust variance (scaled).
    var_u: f64,
    t0_s: f64,
    // State.
    xa: DVector<f64>,
    // Scratch.
    y_s: DVector<f64>,
    z: DVector<f64>,
    xn: DVector<f64>,
}

impl Akf {
    /// Build from a model and settings; solves the augmented Riccati equation.
    pub fn new(model: &TowerModel, s: &EstimatorSettings) -> Result<Self, EstimatorError> {
        let q = s.thrust_process_noise_n2_per_s;
        if !(q.is_finite() && q > 0.0) {
            return Err(EstimatorError::Setting {
                name: "thrust_process_noise",
                value: q,
                why: "must be finite and > 0 [N²/s]",
            });
        }
        let (n, p) = (model.order(), model.outputs());
        let na = n + 1;
        let mut aa = DMatrix::zeros(na, na);
        aa.view_mut((0, 0), (n, n)).copy_from(&model.a);
        aa.view_mut((0, n), (n, 1)).copy_from(&model.b);
        aa[(n, n)] = 1.0;
        let mut ca = DMatrix::zeros(p, na);
        ca.view_mut((0, 0), (p, n)).copy_from(&model.c);
        ca.view_mut((0, n), (p, 1)).copy_from(&model.d);
        let noise = NoiseCovariances::new(model, s)?;
        let re = &noise.r;
        let mut qa = DMatrix::zeros(na, na);
        qa.view_mut((0, 0), (n, n)).copy_from(&noise.q);
        qa[(n, n)] = q * model.sample_time_s / model.input_scale_n.powi(2);
        let mut sa = DMatrix::zeros(na, p);
        sa.view_mut((0, 0), (n, p)).copy_from(&noise.s);
        let (pa, gains) = steady_state_kalman(&aa, &ca, &qa, re, &sa)?;
        let (kp, l) = (gains.predictor, gains.filter);
        let pf = &pa - &l * &ca * &pa;
        let l_u = l.row(n).transpose().into_owned();
        let mut e = Akf {
            aa,
            ca,
            kp,
            l_u,
            var_u: pf[(n, n)].max(0.0),
            t0_s: model.to_scaled_input(s.initial_thrust_n),
            xa: DVector::zeros(na),
            y_s: DVector::zeros(p),
            z: DVector::zeros(p),
            xn: DVector::zeros(na),
            model: model.clone(),
        };
        e.reset();
        Ok(e)
    }

    /// Return to the initial state: the tower at rest under the initial thrust.
    pub fn reset(&mut self) {
        let n = self.model.order();
        self.xa.fill(0.0);
        // Steady state of x = A x + B u for the starting thrust.
        let eye = DMatrix::<f64>::identity(n, n);
        if let Some(x) = (eye - &self.model.a)
            .lu()
            .solve(&(&self.model.b * self.t0_s))
        {
            self.xa.rows_mut(0, n).copy_from(&x.column(0));
        }
        self.xa[n] = self.t0_s;
    }

    /// Advance one sample. Allocates nothing.
    pub fn step(&mut self, y: &[f64]) -> ThrustEstimate {
        let mdl = &self.model;
        let n = mdl.order();
        scale_outputs(mdl, y, &mut self.y_s);
        self.z.copy_from(&self.y_s);
        self.z.gemv(-1.0, &self.ca, &self.xa, 1.0);
        let predicted = self.y_s[0] - self.z[0];
        let u_filtered = self.xa[n] + self.l_u.dot(&self.z);
        self.xn.gemv(1.0, &self.aa, &self.xa, 0.0);
        self.xn.gemv(1.0, &self.kp, &self.z, 1.0);
        std::mem::swap(&mut self.xa, &mut self.xn);
        ThrustEstimate {
            thrust_n: mdl.from_scaled_input(u_filtered),
            thrust_std_n: self.var_u.sqrt() * mdl.input_scale_n,
            innovation: self.z[0] * mdl.output_scale[0],
            predicted_output: mdl.from_scaled_output(0, predicted),
        }
    }

    /// Dynamic state `[x, u]`.
    pub fn state(&self) -> Vec<f64> {
        self.xa.iter().copied().collect()
    }

    /// Restore [`Akf::state`].
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        if s.len() != self.xa.len() {
            return false;
        }
        self.xa.copy_from_slice(s);
        true
    }
}
