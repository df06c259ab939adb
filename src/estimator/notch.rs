//! A notch on the wind estimate at the rotor's blade-passing harmonics, its centres
//! scheduled on the measured rotor speed.
//!
//! Each blade samples a wind field that is not uniform (shear, turbulence), so the
//! rotor's thrust and torque, and with them the tower, carry the blade-passing
//! frequency N_b Ω and its multiples. That content is real load, but it is not the
//! rotor-effective wind a controller wants, and where the thrust is insensitive to the
//! wind (above rated) the filter turns it into large wind swings. Measured on the
//! shared 5 MW run at 14 m/s, the fused estimate held 2.5 % of the wind's variance
//! between 0.5 and 0.7 Hz (3P at 12.1 rpm is 0.61 Hz) where `RtVAvgxh` held 0.6 %.
//!
//! Each section is `H(s) = (s² + ω_n²) / (s² + 2 ζ ω_n s + ω_n²)` at `ω_n = k N_b Ω`,
//! k = 1..=harmonics: unit gain at DC, zero gain at ω_n, a low-frequency group delay of
//! `2 ζ / ω_n`. It is discretised by the bilinear transform prewarped at ω_n, its
//! coefficients recomputed every sample from the measured rotor speed, and run in
//! direct form I (tan(k ω_1 Ts/2) from tan(ω_1 Ts/2) by the addition formula, so one
//! tangent per sample). A section whose centre reaches [`MAX_CENTRE_FRACTION`] of the
//! Nyquist frequency passes the signal through (and tracks it, so it re-enters
//! smoothly).

/// Most harmonics a notch may have.
pub const MAX_HARMONICS: usize = 4;

/// A section is bypassed when its centre frequency is above this fraction of the
/// Nyquist frequency [1].
pub const MAX_CENTRE_FRACTION: f64 = 0.8;

/// Length of [`HarmonicNotch::state`].
pub const STATE_LEN: usize = 4 * MAX_HARMONICS + 1;

/// Why a notch could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotchError {
    /// A setting is out of range.
    #[error("wind notch setting `{name}` = {value}: {why}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
}

/// The rotor-speed-scheduled notch at the blade-passing harmonics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicNotch {
    /// Blades N_b [1].
    blades: f64,
    /// Sections in use.
    harmonics: usize,
    /// Damping ratio ζ of the sections' poles [1].
    damping: f64,
    /// Sample time [s].
    dt_s: f64,
    /// Per section: input one and two samples back, output one and two samples back.
    mem: [[f64; 4]; MAX_HARMONICS],
    /// False until the first sample, which sets every section to its steady state.
    primed: bool,
}

impl HarmonicNotch {
    /// Check the settings of [`HarmonicNotch::new`] (the calibration file's
    /// `fused.wind_notch` is checked by this too).
    pub fn check(blade_count: u32, harmonics: u32, damping: f64) -> Result<(), NotchError> {
        let bad = |name, value: f64, why| Err(NotchError::Setting { name, value, why });
        if !(1..=20).contains(&blade_count) {
            return bad("blade_count", f64::from(blade_count), "must be 1 to 20");
        }
        if harmonics == 0 || harmonics as usize > MAX_HARMONICS {
            return bad("harmonics", f64::from(harmonics), "must be 1 to 4");
        }
        if !(damping.is_finite() && damping > 0.0 && damping <= 2.0) {
            return bad("damping", damping, "must be in (0, 2] [1]");
        }
        Ok(())
    }

    /// A notch at k N_b Ω for k = 1..=`harmonics`, with pole damping `damping`, sampled
    /// every `dt_s` [s].
    pub fn new(
        blade_count: u32,
        harmonics: u32,
        damping: f64,
        dt_s: f64,
    ) -> Result<HarmonicNotch, NotchError> {
        Self::check(blade_count, harmonics, damping)?;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(NotchError::Setting {
                name: "sample time",
                value: dt_s,
                why: "must be finite and > 0 [s]",
            });
        }
        Ok(HarmonicNotch {
            blades: f64::from(blade_count),
            harmonics: harmonics as usize,
            damping,
            dt_s,
            mem: [[0.0; 4]; MAX_HARMONICS],
            primed: false,
        })
    }

    /// Filter one sample `x` at the rotor speed `rotor_speed_rad_s` [rad/s]. A
    /// non-finite `x` or rotor speed passes `x` through and leaves the state alone.
    /// Allocates nothing.
    pub fn step(&mut self, x: f64, rotor_speed_rad_s: f64) -> f64 {
        if !(x.is_finite() && rotor_speed_rad_s.is_finite()) {
            return x;
        }
        if !self.primed {
            self.mem = [[x; 4]; MAX_HARMONICS];
            self.primed = true;
        }
        let top = MAX_CENTRE_FRACTION * std::f64::consts::FRAC_PI_2;
        let w1 = self.blades * rotor_speed_rad_s.abs();
        let h1 = 0.5 * w1 * self.dt_s;
        // tan(k h1) by the addition formula from tan(h1): one tan per sample.
        let t1 = h1.tan();
        let mut tk = 0.0;
        let mut u = x;
        for (k, m) in self.mem.iter_mut().take(self.harmonics).enumerate() {
            let kf = (k + 1) as f64;
            let wn = kf * w1;
            tk = if k == 0 {
                t1
            } else {
                (tk + t1) / (1.0 - tk * t1)
            };
            let y = if h1 > 1e-9 && kf * h1 < top {
                // Prewarped bilinear transform: s = c (z − 1)/(z + 1), c = ω_n / tan(ω_n Ts/2).
                let c = wn / tk;
                let (c2, w2, cz) = (c * c, wn * wn, 2.0 * self.damping * wn * c);
                let inv_a0 = 1.0 / (c2 + cz + w2);
                let b0 = (c2 + w2) * inv_a0;
                let b1 = 2.0 * (w2 - c2) * inv_a0;
                let a2 = (c2 - cz + w2) * inv_a0;
                // b2 = b0 and a1 = b1: the zeros sit on the unit circle.
                b0 * (u + m[1]) + b1 * (m[0] - m[2]) - a2 * m[3]
            } else {
                u
            };
            *m = [u, m[0], y, m[2]];
            u = y;
        }
        u
    }

    /// Forget the past: the next sample primes the sections again.
    pub fn reset(&mut self) {
        self.primed = false;
    }

    /// The dynamic state, [`STATE_LEN`] values.
    pub fn state(&self) -> [f64; STATE_LEN] {
        let mut s = [0.0; STATE_LEN];
        for (k, m) in self.mem.iter().enumerate() {
            s[4 * k..4 * k + 4].copy_from_slice(m);
        }
        s[STATE_LEN - 1] = if self.primed { 1.0 } else { 0.0 };
        s
    }

    /// Restore [`HarmonicNotch::state`]; `false` (and nothing changed) if `s` has the
    /// wrong length or a non-finite value.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        if s.len() != STATE_LEN || s.iter().any(|v| !v.is_finite()) {
            return false;
        }
        for (k, m) in self.mem.iter_mut().enumerate() {
            m.copy_from_slice(&s[4 * k..4 * k + 4]);
        }
        self.primed = s[STATE_LEN - 1] != 0.0;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const DT: f64 = 0.0125;

    /// Mean and RMS about the mean of the notch's output over the last `tail` s of
    /// `seconds` of input `f(t)`.
    fn out_stats(
        n: &mut HarmonicNotch,
        omega: f64,
        seconds: f64,
        tail: f64,
        f: impl Fn(f64) -> f64,
    ) -> (f64, f64) {
        let steps = (seconds / DT) as usize;
        let from = steps - (tail / DT) as usize;
        let ys: Vec<f64> = (0..steps)
            .map(|i| n.step(f(i as f64 * DT), omega))
            .collect();
        let tail = &ys[from..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let var = tail.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / tail.len() as f64;
        (mean, var.sqrt())
    }

    #[test]
    fn removes_the_blade_passing_harmonics_and_keeps_the_mean() {
        let omega = 12.1 * PI / 30.0; // 3P at 0.605 Hz
        for k in 1..=3 {
            let mut n = HarmonicNotch::new(3, 3, 0.25, DT).unwrap();
            let w = 3.0 * k as f64 * omega;
            // The mean passes with unit gain; the harmonic (RMS 0.707) is gone.
            let (mean, ac) = out_stats(&mut n, omega, 60.0, 20.0, |t| 11.0 + (w * t).sin());
            assert!((mean - 11.0).abs() < 1e-3, "harmonic {k}: mean {mean}");
            assert!(ac < 0.01, "harmonic {k}: rms left {ac}");
        }
        // Far below the notches a slow wind change passes nearly untouched.
        let mut n = HarmonicNotch::new(3, 3, 0.25, DT).unwrap();
        let slow = 2.0 * PI * 0.02;
        let (_, ac) = out_stats(&mut n, omega, 200.0, 100.0, |t| (slow * t).sin());
        assert!((ac - 0.5f64.sqrt()).abs() < 0.01, "0.02 Hz rms {ac}");
    }

    #[test]
    fn follows_the_rotor_speed() {
        // A notch tuned to one rotor speed leaves a tone at another one's 3P.
        let tone = 2.0 * PI * 0.605;
        let mut at = HarmonicNotch::new(3, 1, 0.1, DT).unwrap();
        let mut off = at;
        let (_, on) = out_stats(&mut at, tone / 3.0, 60.0, 20.0, |t| (tone * t).sin());
        let (_, away) = out_stats(&mut off, 1.6 * tone / 3.0, 60.0, 20.0, |t| (tone * t).sin());
        assert!(on < 0.01, "on {on}");
        assert!(away > 0.4, "away {away}");
    }

    #[test]
    fn passes_through_above_nyquist_and_bad_samples() {
        let mut n = HarmonicNotch::new(3, 2, 0.5, DT).unwrap();
        // 3Ω beyond 0.8 of Nyquist (40 Hz): identity.
        let fast = 2.0 * PI * 15.0;
        for i in 0..100 {
            let x = (i as f64).sin();
            assert_eq!(n.step(x, fast), x);
        }
        let before = n.state();
        assert!(n.step(f64::NAN, 1.0).is_nan());
        assert_eq!(n.step(2.0, f64::NAN), 2.0);
        assert_eq!(n.state(), before);
    }

    #[test]
    fn state_round_trips_and_bad_settings_are_refused() {
        let mut a = HarmonicNotch::new(3, 3, 0.25, DT).unwrap();
        for i in 0..50 {
            a.step(10.0 + (0.3 * i as f64).sin(), 1.2);
        }
        let mut b = HarmonicNotch::new(3, 3, 0.25, DT).unwrap();
        assert!(b.set_state(&a.state()));
        for i in 0..50 {
            let x = 10.0 + (0.7 * i as f64).cos();
            assert_eq!(a.step(x, 1.3), b.step(x, 1.3));
        }
        assert!(!b.set_state(&[0.0; 3]));
        let mut nan = a.state();
        nan[2] = f64::NAN;
        assert!(!b.set_state(&nan));
        assert!(HarmonicNotch::new(0, 1, 0.2, DT).is_err());
        assert!(HarmonicNotch::new(3, 5, 0.2, DT).is_err());
        assert!(HarmonicNotch::new(3, 1, 0.0, DT).is_err());
        assert!(HarmonicNotch::new(3, 1, 0.2, f64::NAN).is_err());
    }
}
