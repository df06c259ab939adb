//! Options of the N4SID identification, with defaults suited to the tower
//! (80 Hz data, one fore-aft mode near 0.4 Hz).
//!
//! Four options have alternatives that only the unit tests reach (`super::tests`): the
//! MOESP and CVA weightings, the state-regression algorithm, the gain from the residuals
//! and the largest-gap order choice. They are compiled for the tests only; the product
//! (the command line, the pipeline, a calibration's provenance) has the defaults.

use super::error::SysIdError;
use serde::{Deserialize, Serialize};

/// Weighting of the oblique projection before the SVD, `W1 Oi W2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Weighting {
    /// N4SID: `W1 = I`, `W2 = I` (default).
    N4sid,
    /// MOESP: `W1 = I`, `W2 = Π_Uf⊥` (projection onto the complement of the future inputs).
    /// Tests only.
    #[cfg(test)]
    Moesp,
    /// CVA: `W1 = [(Yf/Uf⊥)(Yf/Uf⊥)']^(-1/2)`, `W2 = Π_Uf⊥`; the singular values are then
    /// canonical correlations between past and future (in `[0, 1]`). Tests only.
    #[cfg(test)]
    Cva,
}

/// How the automatic order is chosen (when `order` is `None`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrderSelection {
    /// The largest gap in the log singular values ([`super::order`]); the next largest
    /// gaps if that order is refused. Tests only.
    #[cfg(test)]
    LargestGap,
    /// Every order from 1 to `max_order` is identified, and the smallest whose free-run
    /// mean square output error (identification data, scaled outputs, so 1 − VAF) is
    /// within `order_tolerance` of the best wins: the most parsimonious of the models
    /// that reproduce the input-to-deflection map, which is what the thrust estimator
    /// inverts. (An information criterion overfits here: the residuals of a free run are
    /// strongly coloured, so the effective sample count is far below N.) Default. On the
    /// WindPACT OpenFAST runs the largest gap picks order 1 (no tower mode, free-run VAF
    /// 93 %) where this picks 2 (97.6 %).
    FreeRunFit,
}

/// How A, B, C, D are obtained once Γi and the states are known.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Van Overschee & De Moor's Algorithm 1, as the paper writes it (`docs/method.md` §3):
    /// `[Xi+1; Y_i|i] = [A B; C D] [Xi; U_i|i]` by least squares. Asymptotically unbiased
    /// only for white inputs or long horizons; with turbulent thrust and i = 40 it halves
    /// the static gain of the NREL 5 MW tower (measured). Tests only.
    #[cfg(test)]
    StateRegression,
    /// `C` = first block row of Γi, `A = Γ_lower^+ Γ_upper` (shift invariance), then B and
    /// D (and one initial state per record) by output-error least squares on the data
    /// ([`super::output_error`]). Default. On the NREL 5 MW OpenFAST run (14 m/s,
    /// thrust `RtAeroFxh` to `TTDspFA`, i = 40) it gives the compliance 5.5e-7 m/N of an
    /// unstructured FIR fit (5.6e-7) and a free-run VAF of 88 %, where the state
    /// regression gives 3.0e-7 m/N and 71 %.
    ShiftOutputError,
}

/// How the Kalman gain K and innovation covariance Re are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GainMethod {
    /// From the residual covariance `[Q S; S' R]` through the filtering Riccati equation
    /// (`crate::linalg::dare`): `K = (A P C' + S)(C P C' + R)^-1`, `Re = C P C' + R` (default).
    Riccati,
    /// Directly from the residuals, treating the states as Kalman states:
    /// `K = S R^-1`, `Re = R`. Tests only.
    #[cfg(test)]
    Residuals,
}

/// What to do when the identified A has spectral radius >= 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stability {
    /// Refuse the model with [`SysIdError::Unstable`] (default).
    Error,
    /// Reflect every eigenvalue `z` with `|z| >= 1` to `z / |z|²` (inside the unit circle,
    /// same frequency) through the real Schur form of A. B, C and D are kept and K is
    /// recomputed for the new A. The report says that it happened.
    Reflect,
}

/// Options of [`super::identify`]. `Default` gives the tower defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct N4sidOptions {
    /// Number of block rows i (the horizon), at the decimated rate [samples]. Default 40.
    pub horizon: usize,
    /// Model order n, at most p (i - 1); `None` chooses it automatically up to
    /// `max_order` (see `order_selection`). Default `None`.
    pub order: Option<usize>,
    /// Largest order the automatic choice considers (capped at p (i - 1)) [1]. Default 10.
    pub max_order: usize,
    /// How the automatic order is chosen. Default [`OrderSelection::FreeRunFit`].
    pub order_selection: OrderSelection,
    /// Free-run fit tolerance of [`OrderSelection::FreeRunFit`], in scaled mean square
    /// error (a fraction of the output variance) [1]. Default 0.005 (half a percent of
    /// VAF).
    pub order_tolerance: f64,
    /// Slowest mode the automatic order accepts [Hz] (undamped natural frequency of the
    /// continuous-time pole `ln(z) / Ts`). On noise-free records the largest singular-value
    /// gap can include a pole at z ≈ 1 that only absorbs per-record offsets; with it the
    /// augmented Kalman filter cannot tell that state from the thrust (A − I singular),
    /// and its estimate drifts. Orders with such a mode are skipped. Default 0.02 Hz, far
    /// below any tower mode; a manual `order` is not checked.
    pub slowest_mode_hz: f64,
    /// Weighting of the projection. Default [`Weighting::N4sid`].
    pub weighting: Weighting,
    /// How A, B, C, D follow from the subspace. Default [`Algorithm::ShiftOutputError`].
    pub algorithm: Algorithm,
    /// Decimation factor q >= 1: low-pass (windowed-sinc FIR, zero phase, cut-off at 80 %
    /// of the new Nyquist frequency) and keep every q-th sample. Default 1 (none).
    /// Caution: the filtered input has no content between the cut-off and the new Nyquist
    /// frequency, so its Hankel matrix is nearly rank deficient; on OpenFAST thrust with
    /// q = 4 or 8 the identified models were poor. Prefer q = 1 at 80 Hz (fast enough).
    pub decimation: usize,
    /// Force D = 0 (no feed-through). Default `true`: a displacement (and an acceleration
    /// sampled after the force acts) has no direct term from thrust.
    pub force_zero_d: bool,
    /// Kalman gain from the Riccati equation or from the residuals. Default Riccati.
    pub gain: GainMethod,
    /// What to do with an unstable result. Default [`Stability::Error`].
    pub stability: Stability,
    /// Fraction of each record (its tail) held out for validation (VAF), in `[0, 0.9]`.
    /// `0` validates on the identification data (said so in the report). Default 0.25.
    /// Ignored by [`super::identify_with_validation`].
    pub validation_fraction: f64,
}

impl Default for N4sidOptions {
    fn default() -> Self {
        Self {
            horizon: 40,
            order: None,
            max_order: 10,
            order_selection: OrderSelection::FreeRunFit,
            order_tolerance: 0.005,
            slowest_mode_hz: 0.02,
            weighting: Weighting::N4sid,
            algorithm: Algorithm::ShiftOutputError,
            decimation: 1,
            force_zero_d: true,
            gain: GainMethod::Riccati,
            stability: Stability::Error,
            validation_fraction: 0.25,
        }
    }
}

impl N4sidOptions {
    /// Check the ranges of the options (the order against i p is checked later, when the
    /// number of outputs is known).
    pub fn validate(&self) -> Result<(), SysIdError> {
        if self.horizon < 2 {
            return Err(SysIdError::InvalidOption {
                name: "horizon",
                value: self.horizon.to_string(),
                reason: "needs at least 2 block rows",
            });
        }
        if self.decimation == 0 {
            return Err(SysIdError::InvalidOption {
                name: "decimation",
                value: "0".into(),
                reason: "must be >= 1 (1 = no decimation)",
            });
        }
        if self.order == Some(0) {
            return Err(SysIdError::InvalidOption {
                name: "order",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        if self.order.is_none() && self.max_order == 0 {
            return Err(SysIdError::InvalidOption {
                name: "max_order",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        if !(self.order_tolerance.is_finite() && self.order_tolerance >= 0.0) {
            return Err(SysIdError::InvalidOption {
                name: "order_tolerance",
                value: self.order_tolerance.to_string(),
                reason: "must be finite and >= 0",
            });
        }
        if !(self.slowest_mode_hz.is_finite() && self.slowest_mode_hz >= 0.0) {
            return Err(SysIdError::InvalidOption {
                name: "slowest_mode_hz",
                value: self.slowest_mode_hz.to_string(),
                reason: "must be finite and >= 0 [Hz]",
            });
        }
        if !(0.0..=0.9).contains(&self.validation_fraction) {
            return Err(SysIdError::InvalidOption {
                name: "validation_fraction",
                value: self.validation_fraction.to_string(),
                reason: "must be in [0, 0.9]",
            });
        }
        Ok(())
    }
}
