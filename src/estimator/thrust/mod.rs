//! Thrust from deflection: the first online stage.
//!
//! Both estimators work on the identified [`TowerModel`] in scaled units and keep all
//! their working memory preallocated: [`ThrustEstimator::step`] allocates nothing.
//!
//! - [`KfRls`]: the paper's Kalman filter run with no input, plus recursive least
//!   squares on its innovation through the input sensitivity (Tuan et al. 1996,
//!   Ma et al. 2003).
//! - [`Akf`]: an augmented Kalman filter with the thrust as a random-walk state
//!   (Lourens et al. 2012), with steady-state gains from the Riccati equation.

mod affine;
mod akf;
mod kf_rls;

pub use akf::Akf;
pub use kf_rls::KfRls;

use crate::calibration::ThrustMethod;
use crate::linalg::RiccatiError;
use crate::model::TowerModel;
use nalgebra::DMatrix;

/// Settings the estimators take beyond the model (all may be changed without
/// recalibrating).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorSettings {
    /// Which estimator.
    pub method: ThrustMethod,
    /// RLS forgetting factor γ per sample, (0, 1] (`kf-rls`) [1].
    pub forgetting_factor: f64,
    /// Thrust random-walk intensity (`akf`) [N²/s].
    pub thrust_process_noise_n2_per_s: f64,
    /// Standard deviation of the deflection sensor's noise [m], added to the identified
    /// innovation covariance of the deflection output (if the model has one): models identified on noise-free
    /// simulation records otherwise trust the measurement completely. 0 = the identified
    /// noise only.
    pub deflection_noise_std_m: f64,
    /// Starting thrust [N].
    pub initial_thrust_n: f64,
    /// Starting thrust standard deviation [N].
    pub initial_thrust_std_n: f64,
}

/// Why an estimator could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimatorError {
    /// A setting is out of range.
    #[error("{name} = {value} is out of range: {why}")]
    Setting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
    /// The augmented filter's Riccati equation has no stabilising solution.
    #[error("the augmented Kalman filter gain could not be computed: {0}")]
    Riccati(#[from] RiccatiError),
    /// A model output is not a tower signal the estimator can read.
    #[error("the tower model has an output that is not a known tower signal (TTDspFA, YawBrTAxp or TwrBsMyt)")]
    UnknownOutput,
    /// The innovation covariance is singular.
    #[error("the innovation covariance of the tower model is singular")]
    SingularInnovation,
    /// The fused estimator refused its settings or tables.
    #[error(transparent)]
    Fused(#[from] crate::estimator::fused::FusedError),
}

/// Noise covariances of the innovation model `x+ = A x + B u + K e`, `y = C x + e + v`
/// with sensor noise `v` (variance σ² on the deflection output, none on the others), in
/// scaled units: `Q = K Re K'`, `S = K Re`, `R = Re + diag(σ² / scale²)` at the deflection.
pub(crate) struct NoiseCovariances {
    /// Process noise covariance Q (n×n).
    pub q: DMatrix<f64>,
    /// Process-measurement cross covariance S (n×p).
    pub s: DMatrix<f64>,
    /// Measurement noise covariance R (p×p).
    pub r: DMatrix<f64>,
}

impl NoiseCovariances {
    /// The covariances for `model` with the sensor noise of `settings`.
    pub fn new(model: &TowerModel, settings: &EstimatorSettings) -> Result<Self, EstimatorError> {
        let sigma = settings.deflection_noise_std_m;
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(EstimatorError::Setting {
                name: "deflection_noise_std",
                value: sigma,
                why: "must be finite and >= 0 [m]",
            });
        }
        let re = &model.innovation_covariance;
        let mut r = re.clone();
        if let Some(i) = model.deflection_output() {
            r[(i, i)] += (sigma / model.output_scale[i]).powi(2);
        }
        Ok(Self {
            q: &model.k * re * model.k.transpose(),
            s: &model.k * re,
            r,
        })
    }

    /// True if sensor noise was added (the identified K is then no longer optimal).
    pub fn has_sensor_noise(settings: &EstimatorSettings) -> bool {
        settings.deflection_noise_std_m > 0.0
    }
}

/// One step's thrust estimate, in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ThrustEstimate {
    /// Estimated thrust [N].
    pub thrust_n: f64,
    /// Standard deviation of the thrust estimate [N].
    pub thrust_std_n: f64,
    /// Innovation of the first output, measured minus predicted (with the estimated
    /// input) [m for deflection].
    pub innovation: f64,
    /// Predicted first output, before this step's measurement [m for deflection].
    pub predicted_output: f64,
}

/// A thrust estimator of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum ThrustEstimator {
    /// Kalman filter plus RLS.
    KfRls(KfRls),
    /// Augmented Kalman filter.
    Akf(Akf),
}

impl ThrustEstimator {
    /// Build the estimator that `settings.method` names.
    pub fn new(model: &TowerModel, settings: &EstimatorSettings) -> Result<Self, EstimatorError> {
        Ok(match settings.method {
            ThrustMethod::KfRls => ThrustEstimator::KfRls(KfRls::new(model, settings)?),
            ThrustMethod::Akf => ThrustEstimator::Akf(Akf::new(model, settings)?),
            ThrustMethod::Fused => {
                return Err(EstimatorError::Setting {
                    name: "thrust_estimator",
                    value: 3.0,
                    why: "fused is one filter, not a thrust stage (see estimator::fused)",
                })
            }
        })
    }

    /// Advance one sample with the measured outputs `y` (physical units, one per model
    /// output). Allocates nothing.
    pub fn step(&mut self, y: &[f64]) -> ThrustEstimate {
        match self {
            ThrustEstimator::KfRls(e) => e.step(y),
            ThrustEstimator::Akf(e) => e.step(y),
        }
    }

    /// Return to the initial state.
    pub fn reset(&mut self) {
        match self {
            ThrustEstimator::KfRls(e) => e.reset(),
            ThrustEstimator::Akf(e) => e.reset(),
        }
    }

    /// The dynamic state as a flat vector (for FMU state save and serialisation).
    pub fn state(&self) -> Vec<f64> {
        match self {
            ThrustEstimator::KfRls(e) => e.state(),
            ThrustEstimator::Akf(e) => e.state(),
        }
    }

    /// Restore a state from [`ThrustEstimator::state`]; `false` if the length is wrong.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        match self {
            ThrustEstimator::KfRls(e) => e.set_state(s),
            ThrustEstimator::Akf(e) => e.set_state(s),
        }
    }
}

/// A lightly damped 0.4 Hz mode with two outputs (deflection, acceleration), in scaled
/// units: the filters' unit-test model.
#[cfg(test)]
pub(crate) fn test_model() -> TowerModel {
    let ts = 0.0125;
    let (w, z) = (2.0 * std::f64::consts::PI * 0.4, 0.02);
    let a = DMatrix::from_row_slice(2, 2, &[1.0, ts, -w * w * ts, 1.0 - 2.0 * z * w * ts]);
    TowerModel {
        sample_time_s: ts,
        b: DMatrix::from_row_slice(2, 1, &[0.0, 0.05]),
        c: DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.3, 0.8]),
        d: DMatrix::from_row_slice(2, 1, &[0.0, 0.1]),
        k: DMatrix::from_row_slice(2, 2, &[0.3, 0.05, 0.2, 0.1]),
        innovation_covariance: DMatrix::from_row_slice(2, 2, &[1e-3, 1e-4, 1e-4, 2e-3]),
        input_scale_n: 1e5,
        input_offset_n: 2e5,
        output_scale: vec![0.05, 0.5],
        output_offset: vec![0.2, 0.1],
        output_channels: vec!["TTDspFA".into(), "YawBrTAxp".into()],
        a,
    }
}
