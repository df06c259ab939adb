//! What a controller reads from the estimate: the estimate with the tower's fore-aft
//! frequency notched out, and that notched estimate low-passed at a corner the controller
//! designer chooses.
//!
//! The estimate is made from the tower's motion, so whatever the estimator gets wrong
//! about the tower shows up at the tower's first fore-aft frequency `f_t` (0.32 Hz on the
//! NREL 5 MW). A controller that pitches on that content closes a loop
//! pitch → thrust → tower → estimate → pitch at the tower's resonance. Two signals break
//! it (`docs/controller-study.md` measures where each is needed):
//!
//! - **notched**: one section `H(s) = (s² + ω_t²) / (s² + 2 ζ ω_t s + ω_t²)`,
//!   `ω_t = 2π f_t`, the [`HarmonicNotch`] of the blade-passing notch with one "blade"
//!   and a fixed centre: unit gain at DC, zero at `f_t`, a low-frequency group delay of
//!   `2 ζ / ω_t` (0.25 s at ζ = 0.25, f_t = 0.32 Hz);
//! - **filtered**: the notched estimate through a first-order low pass at the corner
//!   `ω_c` [rad/s], `y_k = a y_{k−1} + (1 − a) x_k`, `a = exp(−ω_c Ts)` (the exact
//!   discretisation of `ω_c / (s + ω_c)` for a held input): the smooth wind for peak
//!   shaving, minimum pitch and gain scheduling (ROSCO's `F_WECornerFreq`, 0.209 rad/s
//!   on the 5 MW), or the coherence-bandwidth wind of a feed-forward.
//!
//! Both start at the first sample's value (no start-up transient). A non-finite sample
//! leaves the state alone and the last outputs stand.

use super::notch::{HarmonicNotch, NotchError, STATE_LEN as NOTCH_STATE_LEN};
use super::thrust::EstimatorError;
use super::{Estimates, Measurements, Overrides, WindSpeedEstimator};
use crate::calibration::Calibration;

/// Length of [`ControllerSignals::state`].
pub const STATE_LEN: usize = NOTCH_STATE_LEN + 3;

/// Settings of [`ControllerSignals`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalSettings {
    /// Corner frequency ω_c of the low pass [rad/s].
    pub corner_rad_s: f64,
    /// The tower's first fore-aft frequency f_t, the notch's centre [Hz].
    pub tower_frequency_hz: f64,
    /// Damping ratio ζ of the notch's poles [1] (its width: −3 dB at about
    /// `f_t (1 ± ζ)`).
    pub notch_damping: f64,
}

/// Why the signals could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// A setting is out of range.
    #[error("controller signal setting `{name}` = {value}: {why}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
}

impl From<NotchError> for SignalError {
    fn from(e: NotchError) -> Self {
        match e {
            NotchError::Setting { name, value, why } => SignalError::Setting { name, value, why },
        }
    }
}

/// One sample of the signals [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signals {
    /// The estimate with the tower's fore-aft frequency notched out [m/s].
    pub notched_m_s: f64,
    /// The notched estimate low-passed at the corner [m/s].
    pub filtered_m_s: f64,
}

/// The notch and low pass, stepped once per estimator sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSignals {
    notch: HarmonicNotch,
    tower_rad_s: f64,
    decay: f64,
    last: Signals,
    primed: bool,
}

impl ControllerSignals {
    /// Check `s` for a sample time `dt_s` [s]: the corner and the tower frequency finite,
    /// positive and below the Nyquist frequency, the damping in (0, 2].
    pub fn check(s: &SignalSettings, dt_s: f64) -> Result<(), SignalError> {
        let bad = |name, value: f64, why| Err(SignalError::Setting { name, value, why });
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return bad("sample time", dt_s, "must be finite and > 0 [s]");
        }
        let nyquist_rad_s = std::f64::consts::PI / dt_s;
        if !(s.corner_rad_s.is_finite() && s.corner_rad_s > 0.0 && s.corner_rad_s < nyquist_rad_s) {
            return bad(
                "wind_filter_corner_frequency",
                s.corner_rad_s,
                "must be > 0 and below the Nyquist frequency pi/Ts [rad/s]",
            );
        }
        let w_t = 2.0 * std::f64::consts::PI * s.tower_frequency_hz;
        if !(w_t.is_finite() && w_t > 0.0 && w_t < 0.8 * nyquist_rad_s) {
            return bad(
                "tower_notch_frequency",
                w_t,
                "must be > 0 and below 0.8 of the Nyquist frequency pi/Ts [rad/s]",
            );
        }
        HarmonicNotch::check(1, 1, s.notch_damping)?;
        Ok(())
    }

    /// The signals for `settings`, sampled every `dt_s` [s].
    pub fn new(settings: &SignalSettings, dt_s: f64) -> Result<Self, SignalError> {
        Self::check(settings, dt_s)?;
        Ok(ControllerSignals {
            notch: HarmonicNotch::new(1, 1, settings.notch_damping, dt_s)?,
            tower_rad_s: 2.0 * std::f64::consts::PI * settings.tower_frequency_hz,
            decay: (-settings.corner_rad_s * dt_s).exp(),
            last: Signals {
                notched_m_s: f64::NAN,
                filtered_m_s: f64::NAN,
            },
            primed: false,
        })
    }

    /// One estimator sample `wind_m_s` [m/s] in, the signals out. Allocates nothing.
    pub fn step(&mut self, wind_m_s: f64) -> Signals {
        if !wind_m_s.is_finite() {
            return self.last;
        }
        if !self.primed {
            self.last = Signals {
                notched_m_s: wind_m_s,
                filtered_m_s: wind_m_s,
            };
            self.primed = true;
        }
        // The notch is the blade-passing section with one blade at "rotor speed" ω_t.
        let notched = self.notch.step(wind_m_s, self.tower_rad_s);
        let filtered = self.decay * self.last.filtered_m_s + (1.0 - self.decay) * notched;
        self.last = Signals {
            notched_m_s: notched,
            filtered_m_s: filtered,
        };
        self.last
    }

    /// The last outputs (NaN before the first finite sample).
    pub fn last(&self) -> Signals {
        self.last
    }

    /// Forget the past: the next sample primes both filters again.
    pub fn reset(&mut self) {
        self.notch.reset();
        self.primed = false;
    }

    /// The dynamic state, [`STATE_LEN`] values (the notch's, the two last outputs, primed).
    pub fn state(&self) -> [f64; STATE_LEN] {
        let mut s = [0.0; STATE_LEN];
        s[..NOTCH_STATE_LEN].copy_from_slice(&self.notch.state());
        s[NOTCH_STATE_LEN] = self.last.notched_m_s;
        s[NOTCH_STATE_LEN + 1] = self.last.filtered_m_s;
        s[NOTCH_STATE_LEN + 2] = if self.primed { 1.0 } else { 0.0 };
        s
    }

    /// Restore [`ControllerSignals::state`]; `false` (and nothing changed) if `s` has the
    /// wrong length or the notch's part is not finite. The outputs may be NaN (not yet
    /// primed).
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        if s.len() != STATE_LEN {
            return false;
        }
        let mut notch = self.notch;
        if !notch.set_state(&s[..NOTCH_STATE_LEN]) || !s[NOTCH_STATE_LEN + 2].is_finite() {
            return false;
        }
        self.notch = notch;
        self.last = Signals {
            notched_m_s: s[NOTCH_STATE_LEN],
            filtered_m_s: s[NOTCH_STATE_LEN + 1],
        };
        self.primed = s[NOTCH_STATE_LEN + 2] != 0.0;
        true
    }
}

/// ROSCO's `F_WECornerFreq` on the NREL 5 MW (and its tuning default): the default
/// corner of `wind_speed_filtered` [rad/s].
pub const DEFAULT_CORNER_RAD_S: f64 = 0.20944;

/// Default damping ratio of the tower notch [1] (its −3 dB width ≈ ±ζ f_t).
pub const DEFAULT_NOTCH_DAMPING: f64 = 0.25;

/// Below this damping ratio an identified mode counts as the tower's (the lowest such
/// mode above [`MIN_TOWER_FREQUENCY_HZ`] is the first fore-aft mode) [1].
const MAX_TOWER_DAMPING: f64 = 0.5;

/// Lowest frequency taken for the tower's first mode [Hz] (identified slow poles below
/// it are the thrust's dynamics, not the tower's).
const MIN_TOWER_FREQUENCY_HZ: f64 = 0.05;

impl Calibration {
    /// The default corner of the FMU's `wind_speed_filtered`, ROSCO's `F_WECornerFreq`
    /// [rad/s] (the same for every calibration: [`DEFAULT_CORNER_RAD_S`]).
    pub fn wind_filter_corner_rad_s(&self) -> f64 {
        DEFAULT_CORNER_RAD_S
    }

    /// The tower's first fore-aft frequency as the calibration's tower model has it, the
    /// default of the FMU's `tower_notch_frequency` [rad/s]: the lowest-frequency mode of
    /// `A` above 0.05 Hz with a damping ratio below 0.5 (2π · 0.309 Hz on the shipped
    /// NREL 5 MW default). NaN if the model has none (the FMU then refuses to initialise
    /// until `tower_notch_frequency` is set). Allocates (an eigen-decomposition).
    pub fn tower_frequency_rad_s(&self) -> f64 {
        self.tower_model
            .modes()
            .into_iter()
            .find(|m| {
                m.frequency_hz >= MIN_TOWER_FREQUENCY_HZ && m.damping_ratio < MAX_TOWER_DAMPING
            })
            .map_or(f64::NAN, |m| 2.0 * std::f64::consts::PI * m.frequency_hz)
    }
}

/// The FMU's parameters: the estimator's [`Overrides`] and those of the controller
/// signals (`None`: the calibration's default). Dereferences to the estimator's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SignalOverrides {
    /// The estimator's parameters.
    pub estimator: Overrides,
    /// Corner of `wind_speed_filtered` [rad/s] (default [`DEFAULT_CORNER_RAD_S`]).
    pub wind_filter_corner_rad_s: Option<f64>,
    /// Centre of the tower notch [rad/s] (default [`Calibration::tower_frequency_rad_s`]).
    pub tower_notch_frequency_rad_s: Option<f64>,
}

impl std::ops::Deref for SignalOverrides {
    type Target = Overrides;
    fn deref(&self) -> &Overrides {
        &self.estimator
    }
}

impl std::ops::DerefMut for SignalOverrides {
    fn deref_mut(&mut self) -> &mut Overrides {
        &mut self.estimator
    }
}

impl SignalOverrides {
    /// The signal settings these parameters give over `cal`.
    pub fn settings(&self, cal: &Calibration) -> SignalSettings {
        SignalSettings {
            corner_rad_s: self
                .wind_filter_corner_rad_s
                .unwrap_or_else(|| cal.wind_filter_corner_rad_s()),
            tower_frequency_hz: self
                .tower_notch_frequency_rad_s
                .unwrap_or_else(|| cal.tower_frequency_rad_s())
                / (2.0 * std::f64::consts::PI),
            notch_damping: DEFAULT_NOTCH_DAMPING,
        }
    }
}

/// One sample of the FMU's outputs: the estimator's and the controller signals.
/// Dereferences to the estimator's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SignalEstimates {
    /// The estimator's outputs.
    pub estimates: Estimates,
    /// `wind_speed` with the tower's fore-aft frequency notched out [m/s].
    pub wind_speed_notched_m_s: f64,
    /// The notched estimate low-passed at the corner [m/s].
    pub wind_speed_filtered_m_s: f64,
}

impl std::ops::Deref for SignalEstimates {
    type Target = Estimates;
    fn deref(&self) -> &Estimates {
        &self.estimates
    }
}

/// The estimator with the controller signals after it: what the FMU steps.
/// Dereferences to the [`WindSpeedEstimator`] for everything but [`step`](Self::step),
/// [`last`](Self::last), [`state`](Self::state) and [`set_state`](Self::set_state).
#[derive(Debug, Clone, PartialEq)]
pub struct SignalEstimator {
    estimator: WindSpeedEstimator,
    signals: ControllerSignals,
    last: SignalEstimates,
}

impl std::ops::Deref for SignalEstimator {
    type Target = WindSpeedEstimator;
    fn deref(&self) -> &WindSpeedEstimator {
        &self.estimator
    }
}

impl std::ops::DerefMut for SignalEstimator {
    fn deref_mut(&mut self) -> &mut WindSpeedEstimator {
        &mut self.estimator
    }
}

impl SignalEstimator {
    /// The estimator of `cal` with the parameters `o`, and its signals. A signal
    /// setting out of range is an [`EstimatorError::Setting`] naming the FMU parameter.
    pub fn new(cal: &Calibration, o: &SignalOverrides) -> Result<Self, EstimatorError> {
        let estimator = WindSpeedEstimator::new(cal, &o.estimator)?;
        let signals = ControllerSignals::new(&o.settings(cal), cal.tower_model.sample_time_s)
            .map_err(
                |SignalError::Setting { name, value, why }| EstimatorError::Setting {
                    name,
                    value,
                    why,
                },
            )?;
        let e = *estimator.last();
        Ok(SignalEstimator {
            estimator,
            signals,
            last: SignalEstimates {
                estimates: e,
                wind_speed_notched_m_s: e.wind_speed_m_s,
                wind_speed_filtered_m_s: e.wind_speed_m_s,
            },
        })
    }

    /// One sample: the estimator, then the signals on its wind estimate. Allocates
    /// nothing.
    pub fn step(&mut self, m: &Measurements) -> SignalEstimates {
        let e = self.estimator.step(m);
        let s = self.signals.step(e.wind_speed_m_s);
        self.last = SignalEstimates {
            estimates: e,
            wind_speed_notched_m_s: s.notched_m_s,
            wind_speed_filtered_m_s: s.filtered_m_s,
        };
        self.last
    }

    /// The last outputs.
    pub fn last(&self) -> &SignalEstimates {
        &self.last
    }

    /// The whole dynamic state: the estimator's, then the signals' ([`STATE_LEN`]).
    pub fn state(&self) -> Vec<f64> {
        let mut v = self.estimator.state();
        v.extend_from_slice(&self.signals.state());
        v
    }

    /// Restore [`SignalEstimator::state`]; `false` (and nothing changed) if it does not
    /// fit.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        if s.len() < STATE_LEN {
            return false;
        }
        let (head, tail) = s.split_at(s.len() - STATE_LEN);
        let mut signals = self.signals;
        let mut estimator = self.estimator.clone();
        if !(signals.set_state(tail) && estimator.set_state(head)) {
            return false;
        }
        let out = signals.last();
        let e = *estimator.last();
        let or = |x: f64| if x.is_finite() { x } else { e.wind_speed_m_s };
        self.last = SignalEstimates {
            estimates: e,
            wind_speed_notched_m_s: or(out.notched_m_s),
            wind_speed_filtered_m_s: or(out.filtered_m_s),
        };
        self.estimator = estimator;
        self.signals = signals;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const TS: f64 = 0.05;

    fn settings() -> SignalSettings {
        SignalSettings {
            corner_rad_s: 0.2,
            tower_frequency_hz: 0.32,
            notch_damping: 0.25,
        }
    }

    /// RMS about the mean of the outputs over the last half of `seconds` of `f(t)`.
    fn rms(seconds: f64, f: impl Fn(f64) -> f64) -> (f64, f64) {
        let mut c = ControllerSignals::new(&settings(), TS).unwrap();
        let n = (seconds / TS) as usize;
        let out: Vec<Signals> = (0..n).map(|k| c.step(f(k as f64 * TS))).collect();
        let tail = &out[n / 2..];
        let r = |g: &dyn Fn(&Signals) -> f64| {
            let m = tail.iter().map(g).sum::<f64>() / tail.len() as f64;
            (tail.iter().map(|s| (g(s) - m).powi(2)).sum::<f64>() / tail.len() as f64).sqrt()
        };
        (r(&|s| s.notched_m_s), r(&|s| s.filtered_m_s))
    }

    #[test]
    fn notch_removes_the_tower_frequency_and_keeps_the_mean() {
        // A sine at f_t: the notch takes it out (< 2 % left); 0.05 Hz passes (> 95 %).
        let amp = 1.0 / 2f64.sqrt();
        let (at_tower, _) = rms(400.0, |t| 10.0 + (2.0 * PI * 0.32 * t).sin());
        assert!(at_tower < 0.02 * amp, "{at_tower}");
        let (slow, slow_f) = rms(400.0, |t| 10.0 + (2.0 * PI * 0.05 * t).sin());
        assert!(slow > 0.95 * amp && slow < 1.05 * amp, "{slow}");
        // The low pass at 0.2 rad/s: |H| = 1/sqrt(1 + (0.314/0.2)^2) = 0.537 at 0.05 Hz.
        let expect = amp / (1.0 + (2.0 * PI * 0.05 / 0.2f64).powi(2)).sqrt();
        assert!((slow_f / expect - 1.0).abs() < 0.05, "{slow_f} vs {expect}");
        // A constant stays put from the first sample on.
        let mut c = ControllerSignals::new(&settings(), TS).unwrap();
        for _ in 0..100 {
            let s = c.step(11.0);
            assert!((s.notched_m_s - 11.0).abs() < 1e-12 && (s.filtered_m_s - 11.0).abs() < 1e-12);
        }
    }

    #[test]
    fn low_pass_step_response_has_the_corner_time_constant() {
        let mut c = ControllerSignals::new(&settings(), TS).unwrap();
        c.step(8.0);
        // After 1/ω_c = 5 s of a 1 m/s step: 1 − e^{−(5 − d)/5} of it, d = 2ζ/ω_t the
        // notch's low-frequency group delay (0.25 s).
        let mut last = c.last();
        for _ in 0..(5.0 / TS) as usize {
            last = c.step(9.0);
        }
        let d = 2.0 * 0.25 / (2.0 * PI * 0.32);
        let expect = 1.0 - (-(5.0 - d) / 5.0f64).exp();
        assert!(
            (last.filtered_m_s - 8.0 - expect).abs() < 0.005,
            "{last:?} vs {expect}"
        );
    }

    #[test]
    fn bad_settings_name_the_field_and_value() {
        let mut s = settings();
        s.corner_rad_s = -1.0;
        let e = ControllerSignals::new(&s, TS).unwrap_err().to_string();
        assert!(
            e.contains("wind_filter_corner_frequency") && e.contains("-1"),
            "{e}"
        );
        let mut s = settings();
        s.tower_frequency_hz = 9.0;
        let e = ControllerSignals::new(&s, TS).unwrap_err().to_string();
        let w = format!("{}", 2.0 * PI * 9.0);
        assert!(
            e.contains("tower_notch_frequency") && e.contains(&w) && e.contains("rad/s"),
            "{e}"
        );
        let mut s = settings();
        s.notch_damping = 0.0;
        let e = ControllerSignals::new(&s, TS).unwrap_err().to_string();
        assert!(e.contains("damping"), "{e}");
    }

    #[test]
    fn state_round_trip_continues_identically() {
        let mut a = ControllerSignals::new(&settings(), TS).unwrap();
        for k in 0..50 {
            a.step(10.0 + (k as f64 * 0.3).sin());
        }
        let saved = a.state();
        let mut b = ControllerSignals::new(&settings(), TS).unwrap();
        assert!(b.set_state(&saved));
        for k in 50..80 {
            let x = 10.0 + (k as f64 * 0.3).sin();
            assert_eq!(a.step(x), b.step(x));
        }
        assert!(!b.set_state(&saved[1..]));
        // NaN in passes nothing on and changes nothing.
        let before = b.state();
        let out = b.step(f64::NAN);
        assert_eq!(out, b.last());
        assert_eq!(before, b.state());
    }

    /// The FMU's estimator: the default calibration's tower mode is the notch's centre,
    /// the signals follow the wind estimate, and a saved state continues identically.
    #[test]
    fn signal_estimator_steps_saves_and_restores() {
        let cal = crate::defaults::calibration("nrel-5mw").unwrap();
        // The NREL 5 MW tower's first fore-aft mode is at 0.32 Hz (ElastoDyn); the
        // identified model has it at 0.309 Hz.
        let f_t = cal.tower_frequency_rad_s() / (2.0 * PI);
        assert!((0.28..0.34).contains(&f_t), "{f_t}");
        let o = SignalOverrides::default();
        assert_eq!(o.settings(&cal).corner_rad_s, DEFAULT_CORNER_RAD_S);
        let mut a = SignalEstimator::new(&cal, &o).unwrap();
        let m = |k: usize| Measurements {
            tower_top_deflection_m: 0.3 + 0.02 * (k as f64 * 0.05).sin(),
            generator_torque_n_m: 4.0e4,
            rotor_speed_rad_s: 1.2,
            blade_pitch_rad: 0.0,
            ..Measurements::default()
        };
        for k in 0..2000 {
            let e = a.step(&m(k));
            assert_eq!(e.wind_speed_m_s, a.last().wind_speed_m_s);
            assert!(e.wind_speed_notched_m_s.is_finite() && e.wind_speed_filtered_m_s.is_finite());
        }
        let saved = a.state();
        let mut b = SignalEstimator::new(&cal, &o).unwrap();
        assert!(b.set_state(&saved));
        assert_eq!(a.last(), b.last());
        for k in 2000..2100 {
            assert_eq!(a.step(&m(k)), b.step(&m(k)));
        }
        assert!(!b.set_state(&saved[..saved.len() - 1]));
        // A corner above the Nyquist frequency is refused, naming the FMU parameter.
        let bad = SignalOverrides {
            wind_filter_corner_rad_s: Some(1.0e4),
            ..SignalOverrides::default()
        };
        let e = SignalEstimator::new(&cal, &bad).unwrap_err().to_string();
        assert!(e.contains("wind_filter_corner_frequency"), "{e}");
    }
}
