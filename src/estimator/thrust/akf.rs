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
//!
//! Per step, one product ([`StepMatrix`]) of the matrix fixed at construction
//!
//! ```text
//! [ xa(k+1|k) ]   [ Aa - Kp Ca        Kp   ] [ xa(k|k-1) ]
//! [ u(k|k)    ] = [ e_u' - L_u' Ca    L_u' ] [ y(k)      ]
//! [ ŷ₀(k|k-1) ]   [ Ca row 0          0    ]
//! ```
//!
//! (`e_u` picks the thrust state), the same filter as `xa+ = Aa xa + Kp (y - Ca xa)`:
//! the outputs agree with that form to a few ulp of the scaled state (measured in
//! `fused_step_matches_the_textbook_form`).

use super::affine::StepMatrix;
use super::{EstimatorError, EstimatorSettings, NoiseCovariances, ThrustEstimate};
use crate::linalg::steady_state_kalman;
use crate::model::TowerModel;
use nalgebra::DMatrix;

/// Augmented Kalman filter thrust estimator. All buffers are allocated in [`Akf::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Akf {
    model: TowerModel,
    /// The step's matrix (see the module documentation): `na + 2` rows, `na + p` columns.
    step: StepMatrix,
    /// Filtered thrust variance (scaled).
    var_u: f64,
    t0_s: f64,
    /// `[xa(k|k-1); y(k)]`: the state, then the scaled measurement of the step.
    v: Vec<f64>,
    /// The product's result (scratch).
    out: Vec<f64>,
}

/// The augmented filter's matrices: `Aa`, `Ca`, the steady-state predicted covariance
/// `Pa`, the predictor gain `Kp` and the filter gain `L`.
struct Design {
    aa: DMatrix<f64>,
    ca: DMatrix<f64>,
    pa: DMatrix<f64>,
    kp: DMatrix<f64>,
    l: DMatrix<f64>,
}

/// Check the settings, augment the model and solve its Riccati equation.
fn design(model: &TowerModel, s: &EstimatorSettings) -> Result<Design, EstimatorError> {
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
    Ok(Design {
        aa,
        ca,
        pa,
        kp: gains.predictor,
        l: gains.filter,
    })
}

impl Akf {
    /// Build from a model and settings; solves the augmented Riccati equation.
    pub fn new(model: &TowerModel, s: &EstimatorSettings) -> Result<Self, EstimatorError> {
        let (n, p) = (model.order(), model.outputs());
        let na = n + 1;
        let Design { aa, ca, pa, kp, l } = design(model, s)?;
        let pf = &pa - &l * &ca * &pa;
        // [Aa - Kp Ca, Kp; e_u' - L_u' Ca, L_u'; Ca row 0, 0].
        let mut m = DMatrix::zeros(na + 2, na + p);
        m.view_mut((0, 0), (na, na)).copy_from(&(&aa - &kp * &ca));
        m.view_mut((0, na), (na, p)).copy_from(&kp);
        let l_u = l.rows(n, 1);
        m.view_mut((na, 0), (1, na)).copy_from(&(-(l_u * &ca)));
        m[(na, n)] += 1.0;
        m.view_mut((na, na), (1, p)).copy_from(&l_u);
        m.view_mut((na + 1, 0), (1, na)).copy_from(&ca.rows(0, 1));
        let mut e = Akf {
            step: StepMatrix::new(&m),
            var_u: pf[(n, n)].max(0.0),
            t0_s: model.to_scaled_input(s.initial_thrust_n),
            v: vec![0.0; na + p],
            out: vec![0.0; na + 2],
            model: model.clone(),
        };
        e.reset();
        Ok(e)
    }

    /// Return to the initial state: the tower at rest under the initial thrust.
    pub fn reset(&mut self) {
        let n = self.model.order();
        self.v.fill(0.0);
        // Steady state of x = A x + B u for the starting thrust.
        let eye = DMatrix::<f64>::identity(n, n);
        if let Some(x) = (eye - &self.model.a)
            .lu()
            .solve(&(&self.model.b * self.t0_s))
        {
            self.v[..n].copy_from_slice(x.as_slice());
        }
        self.v[n] = self.t0_s;
    }

    /// Advance one sample. Allocates nothing.
    pub fn step(&mut self, y: &[f64]) -> ThrustEstimate {
        let mdl = &self.model;
        let na = mdl.order() + 1;
        for (i, v) in self.v[na..].iter_mut().enumerate() {
            *v = mdl.to_scaled_output(i, y.get(i).copied().unwrap_or(f64::NAN));
        }
        self.step.apply(&self.v, &mut self.out);
        let y0 = self.v[na];
        self.v[..na].copy_from_slice(&self.out[..na]);
        let (u_filtered, predicted) = (self.out[na], self.out[na + 1]);
        ThrustEstimate {
            thrust_n: mdl.from_scaled_input(u_filtered),
            thrust_std_n: self.var_u.sqrt() * mdl.input_scale_n,
            innovation: (y0 - predicted) * mdl.output_scale[0],
            predicted_output: mdl.from_scaled_output(0, predicted),
        }
    }

    /// Dynamic state `[x, u]`.
    pub fn state(&self) -> Vec<f64> {
        self.v[..self.model.order() + 1].to_vec()
    }

    /// Restore [`Akf::state`].
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        let na = self.model.order() + 1;
        if s.len() != na {
            return false;
        }
        self.v[..na].copy_from_slice(s);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_model as model;
    use super::*;
    use crate::calibration::ThrustMethod;
    use nalgebra::DVector;

    #[test]
    fn fused_step_matches_the_textbook_form() {
        let mdl = model();
        let s = EstimatorSettings {
            method: ThrustMethod::Akf,
            forgetting_factor: 1.0,
            thrust_process_noise_n2_per_s: 1e8,
            deflection_noise_std_m: 1e-3,
            initial_thrust_n: 2.5e5,
            initial_thrust_std_n: 1e5,
        };
        let mut akf = Akf::new(&mdl, &s).unwrap();
        let Design { aa, ca, kp, l, .. } = design(&mdl, &s).unwrap();
        let n = mdl.order();
        let mut xa = DVector::from_column_slice(&akf.state());
        let mut worst: f64 = 0.0;
        for k in 0..4000 {
            let t = k as f64 * mdl.sample_time_s;
            let y = [0.2 + 0.03 * (2.1 * t).sin(), 0.1 + 0.2 * (5.3 * t).cos()];
            let e = akf.step(&y);
            // xa+ = Aa xa + Kp z, u(k|k) = u + L_u z, z = y - Ca xa.
            let ys = DVector::from_fn(2, |i, _| mdl.to_scaled_output(i, y[i]));
            let z = &ys - &ca * &xa;
            let u = xa[n] + (l.row(n) * &z)[0];
            let pred = mdl.from_scaled_output(0, ys[0] - z[0]);
            xa = &aa * &xa + &kp * &z;
            let thrust = mdl.from_scaled_input(u);
            worst = worst.max((e.thrust_n - thrust).abs() / mdl.input_scale_n);
            worst = worst.max((e.predicted_output - pred).abs() / mdl.output_scale[0]);
            worst =
                worst.max((e.innovation - z[0] * mdl.output_scale[0]).abs() / mdl.output_scale[0]);
        }
        let state: Vec<f64> = xa.iter().copied().collect();
        for (a, b) in akf.state().iter().zip(&state) {
            worst = worst.max((a - b).abs());
        }
        eprintln!("akf: largest scaled difference from the textbook form {worst:e}");
        // In scaled units (thrust / input scale, deflection / output scale): a few ulp.
        assert!(worst < 1e-14, "largest scaled difference {worst:e}");
    }
}
