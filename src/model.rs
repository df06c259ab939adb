//! The identified tower model: a discrete-time LTI system in innovation form.
//!
//! ```text
//! x[k+1] = A x[k] + B u[k] + K e[k]
//! y[k]   = C x[k] + D u[k] + e[k],      E[e e'] = Re
//! ```
//!
//! `u` is the rotor thrust and `y` the tower-top fore-aft deflection (plus any further
//! outputs the model was identified with), both in *scaled* units:
//! `u_s = (T - input_offset_n) / input_scale_n` and
//! `y_s[i] = (y[i] - output_offset[i]) / output_scale[i]`. The matrices act on scaled
//! signals; [`TowerModel::to_scaled_input`] and friends convert.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A tower model in innovation form, identified at sample time `sample_time_s`.
///
/// All matrices are row-major nested arrays in JSON. Dimensions: `A` n×n, `B` n×1,
/// `C` p×n, `D` p×1, `K` n×p, `Re` p×p, where n is the order and p the number of outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TowerModel {
    /// Sample time of the discrete model [s].
    pub sample_time_s: f64,
    /// State matrix A (n×n) [1].
    #[serde(with = "crate::serde_matrix")]
    pub a: DMatrix<f64>,
    /// Input matrix B (n×1) [1/scaled input].
    #[serde(with = "crate::serde_matrix")]
    pub b: DMatrix<f64>,
    /// Output matrix C (p×n) [scaled output].
    #[serde(with = "crate::serde_matrix")]
    pub c: DMatrix<f64>,
    /// Feed-through D (p×1) [scaled output / scaled input]; ~0 for a displacement.
    #[serde(with = "crate::serde_matrix")]
    pub d: DMatrix<f64>,
    /// Steady-state Kalman (innovation) gain K (n×p).
    #[serde(with = "crate::serde_matrix")]
    pub k: DMatrix<f64>,
    /// Innovation covariance Re (p×p) [scaled output²].
    #[serde(with = "crate::serde_matrix")]
    pub innovation_covariance: DMatrix<f64>,
    /// Thrust scale: `u_s = (T - input_offset_n) / input_scale_n` [N].
    pub input_scale_n: f64,
    /// Thrust offset (the mean removed before identification) [N].
    pub input_offset_n: f64,
    /// Output scales, one per output [output unit, m for deflection].
    pub output_scale: Vec<f64>,
    /// Output offsets (means removed), one per output [output unit, m for deflection].
    pub output_offset: Vec<f64>,
    /// OpenFAST channel names of the outputs, in order (for example `["TTDspFA"]`).
    pub output_channels: Vec<String>,
}

impl TowerModel {
    /// Model order n (number of states).
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Number of outputs p.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// Static gain from thrust to each output, `(C (I - A)^-1 B + D)` rescaled to
    /// physical units [output unit / N]; for deflection this is the compliance [m/N].
    /// `None` if `I - A` is singular.
    pub fn static_gain(&self) -> Option<DVector<f64>> {
        let n = self.order();
        let i_minus_a = DMatrix::<f64>::identity(n, n) - &self.a;
        let x = i_minus_a.lu().solve(&self.b)?;
        let g = &self.c * x + &self.d;
        Some(DVector::from_iterator(
            self.outputs(),
            (0..self.outputs()).map(|i| g[(i, 0)] * self.output_scale[i] / self.input_scale_n),
        ))
    }

    /// Thrust [N] to scaled input.
    pub fn to_scaled_input(&self, thrust_n: f64) -> f64 {
        (thrust_n - self.input_offset_n) / self.input_scale_n
    }

    /// Scaled input to thrust [N].
    pub fn from_scaled_input(&self, u_s: f64) -> f64 {
        u_s * self.input_scale_n + self.input_offset_n
    }

    /// Physical output `i` to scaled output.
    pub fn to_scaled_output(&self, i: usize, y: f64) -> f64 {
        (y - self.output_offset[i]) / self.output_scale[i]
    }

    /// Scaled output `i` to physical output.
    pub fn from_scaled_output(&self, i: usize, y_s: f64) -> f64 {
        y_s * self.output_scale[i] + self.output_offset[i]
    }

    /// The tower signals of the outputs, in order; the error names the first channel
    /// that is not a known tower signal.
    pub fn output_signals(&self) -> Result<Vec<TowerSignal>, UnknownTowerSignal> {
        self.output_channels
            .iter()
            .map(|c| {
                TowerSignal::from_channel(c).ok_or_else(|| UnknownTowerSignal::Channel(c.clone()))
            })
            .collect()
    }

    /// Index of the deflection output, if the model has one.
    pub fn deflection_output(&self) -> Option<usize> {
        self.output_channels
            .iter()
            .position(|c| TowerSignal::from_channel(c) == Some(TowerSignal::Deflection))
    }

    /// Spectral radius of A (largest eigenvalue magnitude) [1].
    pub fn spectral_radius(&self) -> f64 {
        crate::linalg::spectral_radius(&self.a)
    }

    /// Continuous-time eigenfrequencies [Hz] and damping ratios [1] of A's eigenvalues,
    /// one entry per complex pair or real pole, sorted by frequency.
    pub fn modes(&self) -> Vec<Mode> {
        crate::linalg::modes(&self.a, self.sample_time_s)
    }
}

/// A tower signal a model may use as an output, by its OpenFAST channel name (the
/// name stored in [`TowerModel::output_channels`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TowerSignal {
    /// Tower-top fore-aft deflection [m] (`TTDspFA`; FMU input `tower_top_deflection`).
    Deflection,
    /// Tower-top fore-aft acceleration [m/s²] (`YawBrTAxp`, a nacelle accelerometer; FMU
    /// input `tower_top_acceleration`).
    Acceleration,
    /// Tower-base fore-aft bending moment [N·m] (`TwrBsMyt`, strain gauges; FMU input
    /// `tower_base_moment`).
    Moment,
}

impl TowerSignal {
    /// Every signal, in the order calibrations list them.
    pub const ALL: [TowerSignal; 3] = [
        TowerSignal::Deflection,
        TowerSignal::Acceleration,
        TowerSignal::Moment,
    ];

    /// The OpenFAST channel name stored in a model's `output_channels`.
    pub fn channel(self) -> &'static str {
        match self {
            TowerSignal::Deflection => "TTDspFA",
            TowerSignal::Acceleration => "YawBrTAxp",
            TowerSignal::Moment => "TwrBsMyt",
        }
    }

    /// The FMU input that carries it.
    pub fn fmu_input(self) -> &'static str {
        match self {
            TowerSignal::Deflection => "tower_top_deflection",
            TowerSignal::Acceleration => "tower_top_acceleration",
            TowerSignal::Moment => "tower_base_moment",
        }
    }

    /// The name used on the command line (`deflection`, `acceleration`, `moment`).
    pub fn name(self) -> &'static str {
        match self {
            TowerSignal::Deflection => "deflection",
            TowerSignal::Acceleration => "acceleration",
            TowerSignal::Moment => "moment",
        }
    }

    /// The SI unit of the signal.
    pub fn unit(self) -> &'static str {
        match self {
            TowerSignal::Deflection => "m",
            TowerSignal::Acceleration => "m/s2",
            TowerSignal::Moment => "N.m",
        }
    }

    /// The signal stored under `channel` (an OpenFAST name, `YawBrTDxp` also for the
    /// deflection); `None` if no tower signal has that name.
    pub fn from_channel(channel: &str) -> Option<TowerSignal> {
        match channel {
            "TTDspFA" | "YawBrTDxp" => Some(TowerSignal::Deflection),
            "YawBrTAxp" => Some(TowerSignal::Acceleration),
            "TwrBsMyt" => Some(TowerSignal::Moment),
            _ => None,
        }
    }
}

/// A name that is not one of the tower signals.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum UnknownTowerSignal {
    /// A model output channel that is none of the tower signals' OpenFAST channels.
    #[error(
        "channel `{0}` is not a tower signal the estimator reads (TTDspFA, YawBrTAxp or TwrBsMyt)"
    )]
    Channel(String),
    /// A measurement name (`--measurement`) that is none of the tower signals.
    #[error("unknown measurement `{0}` (expected deflection, acceleration or moment)")]
    Measurement(String),
}

impl std::str::FromStr for TowerSignal {
    type Err = UnknownTowerSignal;
    fn from_str(s: &str) -> Result<Self, UnknownTowerSignal> {
        TowerSignal::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| UnknownTowerSignal::Measurement(s.to_string()))
    }
}

/// One mode of a discrete model, mapped to continuous time through `s = ln(z) / Ts`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Undamped natural frequency [Hz].
    pub frequency_hz: f64,
    /// Damping ratio [1].
    pub damping_ratio: f64,
}
