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
                s.tower_frequency_hz,
                "must be > 0 and below 0.8 of the Nyquist frequency 1/(2 Ts) [Hz]",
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
        assert!(
            e.contains("tower_notch_frequency") && e.contains('9'),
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
}
