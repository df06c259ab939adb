//! The towerwse estimate inside a controller's loop.
//!
//! [`EstimateFeed`] runs the [`WindSpeedEstimator`] in-process on what the turbine
//! measures (tower-top deflection, rotor speed, pitch), one estimator sample every
//! `Ts / dt` simulator steps (the estimate held in between), passes each sample through
//! the [`ControllerSignals`] (the tower's fore-aft frequency notched out; that low-passed),
//! and hands the chosen signal ([`Signal`]) to the controller it wraps, once a warm-up
//! (`warm_up_s`, while the estimator settles from its calibration's initial state; the
//! wrapped controller sees the measured hub wind and no feed-forward meanwhile) is over:
//!
//! - [`Feed::HubWind`]: in place of the hub-height wind (a DISCON library reads it in record
//!   27; ROSCO with `WE_Mode = 0` low-passes it at `F_WECornerFreq / 10` into its wind
//!   speed estimate `WE_Vw`, ControllerBlocks.f90 of ROSCO 2.10);
//! - [`Feed::RoscoEstimate`]: as ROSCO's `WE_Vw` itself. ROSCO has no input for an outside
//!   estimate; record 27 is written so that its `WE_Mode = 0` filter (first order, Tustin,
//!   `y_k = (−a₀ y_{k−1} + b (x_k + x_{k−1})) / a₁`, `a₁ = 2 + ω dt`, `a₀ = ω dt − 2`,
//!   `b = ω dt`, `ω = F_WECornerFreq / 10`) puts out the signal `d` exactly:
//!   `x_k = (a₁ d_k + a₀ d_{k−1}) / b − x_{k−1}`, `x₀ = d₀` ([`RoscoInverse`]);
//! - [`Feed::PitchFeedForward`]: as a collective pitch feed-forward,
//!
//! ```text
//! position form:  Δβ_ff = g (β_ss(v̂_f) − β_ss(v̂_s))   v̂_f, v̂_s: low-passed at ω_f, ω_s ≪ ω_f
//! rate form:      dβ_ff = g β_ss'(v̂_f) (v̂_f,k − v̂_f,k−1), added to the pitch integrator
//! ```
//!
//! with `β_ss(v)` the steady pitch of [`crate::sim::steady::operating_point`] (fine pitch
//! below rated). The rate form is the LiDAR-assisted design (IEA Wind Task 32/52, the
//! feed-forward of the LiDAR-assisted ROSCO): the pitch rate from the steady pitch curve,
//! integrated with the feedback's integral term so that the feedback keeps the mean and
//! the anti-windup limits hold for the sum.

use crate::estimator::controller_signals::{ControllerSignals, SignalSettings, Signals};
use crate::estimator::{Measurements as EstimatorInput, WindSpeedEstimator};
use crate::sim::control::{Commands, Measurements, SimError, TurbineControl};
use crate::sim::controller::Controller;
use crate::sim::discon::Discon;

/// Which of the estimate's signals is fed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// The estimate as the estimator puts it out.
    Raw,
    /// The estimate with the tower's fore-aft frequency notched out.
    Notched,
    /// The notched estimate low-passed at the signals' corner.
    Filtered,
}

impl Signal {
    fn pick(self, raw: f64, s: &Signals) -> f64 {
        match self {
            Signal::Raw => raw,
            Signal::Notched => s.notched_m_s,
            Signal::Filtered => s.filtered_m_s,
        }
    }
}

/// How the estimate enters the wrapped controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Feed {
    /// In place of the measured hub-height wind.
    HubWind(Signal),
    /// As ROSCO's wind speed estimate `WE_Vw` (record 27 pre-inverted through ROSCO's
    /// `WE_Mode = 0` filter at `hub_filter_corner_rad_s` = `F_WECornerFreq / 10` [rad/s]).
    RoscoEstimate {
        /// The signal.
        signal: Signal,
        /// ROSCO's hub-wind filter corner, `F_WECornerFreq / 10` [rad/s].
        hub_filter_corner_rad_s: f64,
    },
    /// As a pitch feed-forward through the steady pitch curve.
    PitchFeedForward(FeedForward),
}

/// The two forms of the feed-forward.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedForwardForm {
    /// `Δβ = g (β_ss(v̂_f) − β_ss(v̂_s))` added to the demand.
    Position,
    /// `g β_ss'(v̂_f) Δv̂_f` per step into the pitch integrator (the wrapped controller
    /// must take it: [`PitchIntegral`]).
    Rate,
}

/// The steady pitch curve and the filters of the feed-forward.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedForward {
    /// Wind speeds of the steady pitch curve, increasing [m/s].
    pub wind_m_s: Vec<f64>,
    /// Steady pitch at those wind speeds [rad].
    pub pitch_rad: Vec<f64>,
    /// The signal the feed-forward starts from.
    pub signal: Signal,
    /// Corner frequency of the fast filter on that signal [rad/s].
    pub fast_corner_rad_s: f64,
    /// Corner frequency of the slow filter (position form) [rad/s].
    pub slow_corner_rad_s: f64,
    /// Gain on the feed-forward [1].
    pub gain: f64,
    /// Position or rate form.
    pub form: FeedForwardForm,
}

impl FeedForward {
    /// The steady pitch at `v` [m/s], linearly interpolated, held beyond the ends [rad].
    pub fn steady_pitch(&self, v: f64) -> f64 {
        let x = &self.wind_m_s;
        let y = &self.pitch_rad;
        match x.len() {
            0 => 0.0,
            1 => y[0],
            n => {
                if v <= x[0] {
                    return y[0];
                }
                if v >= x[n - 1] {
                    return y[n - 1];
                }
                let k = x.partition_point(|&xi| xi <= v).clamp(1, n - 1);
                let f = (v - x[k - 1]) / (x[k] - x[k - 1]);
                y[k - 1] + f * (y[k] - y[k - 1])
            }
        }
    }

    /// The slope of the steady pitch curve at `v` [rad/(m/s)] (0 beyond the ends).
    pub fn steady_pitch_slope(&self, v: f64) -> f64 {
        let x = &self.wind_m_s;
        let y = &self.pitch_rad;
        let n = x.len();
        if n < 2 || v <= x[0] || v >= x[n - 1] {
            return 0.0;
        }
        let k = x.partition_point(|&xi| xi <= v).clamp(1, n - 1);
        (y[k] - y[k - 1]) / (x[k] - x[k - 1])
    }
}

/// A controller whose pitch integrator takes a feed-forward increment.
pub trait PitchIntegral {
    /// Add `delta_rad` [rad] to the pitch the integral term demands; `false` if the
    /// controller has no such integrator.
    fn add_pitch_integral(&mut self, delta_rad: f64) -> bool;
}

impl PitchIntegral for Controller {
    fn add_pitch_integral(&mut self, delta_rad: f64) -> bool {
        self.add_to_pitch_integral(delta_rad);
        true
    }
}

impl PitchIntegral for Discon {
    fn add_pitch_integral(&mut self, _delta_rad: f64) -> bool {
        false
    }
}

/// Record 27 such that ROSCO's `WE_Mode = 0` filter puts out a given signal (see the
/// module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoscoInverse {
    corner_rad_s: f64,
    last_in: f64,
    last_out: f64,
    started: bool,
}

impl RoscoInverse {
    /// The inverse of ROSCO's filter at `corner_rad_s` [rad/s].
    pub fn new(corner_rad_s: f64) -> Self {
        RoscoInverse {
            corner_rad_s,
            last_in: 0.0,
            last_out: 0.0,
            started: false,
        }
    }

    /// The record-27 value for wanted output `d` [m/s] over a controller step `dt` [s].
    pub fn input_for(&mut self, d: f64, dt: f64) -> f64 {
        if !self.started {
            self.started = true;
            self.last_in = d;
            self.last_out = d;
            return d;
        }
        let wdt = self.corner_rad_s * dt;
        let (a1, a0, b) = (2.0 + wdt, wdt - 2.0, wdt);
        let x = (a1 * d + a0 * self.last_out) / b - self.last_in;
        self.last_in = x;
        self.last_out = d;
        x
    }
}

/// A controller fed with the towerwse estimate.
#[derive(Debug)]
pub struct EstimateFeed<C> {
    /// The wrapped controller.
    pub inner: C,
    estimator: WindSpeedEstimator,
    signals: ControllerSignals,
    feed: Feed,
    air_density_kg_m3: f64,
    sample_time_s: f64,
    next_sample_s: f64,
    estimate_m_s: f64,
    current: Signals,
    fast_m_s: f64,
    slow_m_s: f64,
    inverse: Option<RoscoInverse>,
    started: bool,
    /// Time before the estimate is fed [s].
    pub warm_up_s: f64,
    /// The raw estimate at every simulator step [m/s].
    pub estimates_m_s: Vec<f64>,
    /// The signal fed (the estimate, notched or filtered as the feed says) at every step
    /// [m/s].
    pub fed_m_s: Vec<f64>,
}

impl<C: TurbineControl + PitchIntegral> EstimateFeed<C> {
    /// Wraps `inner`; the estimator runs every `sample_time_s` [s] (the calibration's),
    /// its signals with `signals`; `capacity` steps of estimates are reserved.
    pub fn new(
        inner: C,
        estimator: WindSpeedEstimator,
        signals: &SignalSettings,
        feed: Feed,
        sample_time_s: f64,
        air_density_kg_m3: f64,
        capacity: usize,
    ) -> Result<Self, crate::estimator::controller_signals::SignalError> {
        let inverse = match &feed {
            Feed::RoscoEstimate {
                hub_filter_corner_rad_s,
                ..
            } => Some(RoscoInverse::new(*hub_filter_corner_rad_s)),
            _ => None,
        };
        Ok(EstimateFeed {
            inner,
            estimator,
            signals: ControllerSignals::new(signals, sample_time_s)?,
            feed,
            air_density_kg_m3,
            sample_time_s,
            next_sample_s: 0.0,
            estimate_m_s: 0.0,
            current: Signals {
                notched_m_s: 0.0,
                filtered_m_s: 0.0,
            },
            fast_m_s: 0.0,
            slow_m_s: 0.0,
            inverse,
            started: false,
            warm_up_s: 30.0,
            estimates_m_s: Vec::with_capacity(capacity),
            fed_m_s: Vec::with_capacity(capacity),
        })
    }
}

fn low_pass(y: f64, x: f64, corner_rad_s: f64, dt: f64) -> f64 {
    let a = (-corner_rad_s * dt).exp();
    a * y + (1.0 - a) * x
}

impl<C: TurbineControl + PitchIntegral> TurbineControl for EstimateFeed<C> {
    fn update(&mut self, m: &Measurements) -> Result<Commands, SimError> {
        if !self.started {
            // Start at the measured wind, as a controller's own estimator would.
            self.estimate_m_s = m.hub_wind_m_s;
            self.current = Signals {
                notched_m_s: m.hub_wind_m_s,
                filtered_m_s: m.hub_wind_m_s,
            };
            self.fast_m_s = m.hub_wind_m_s;
            self.slow_m_s = m.hub_wind_m_s;
            self.next_sample_s = m.time_s;
            self.started = true;
        }
        if m.time_s + 1e-9 >= self.next_sample_s {
            let e = self.estimator.step(&EstimatorInput {
                tower_top_deflection_m: m.tower_top_m,
                tower_top_acceleration_m_s2: m.tower_top_acceleration_m_s2,
                tower_base_moment_n_m: m.tower_base_moment_n_m,
                generator_torque_n_m: m.generator_torque_n_m,
                rotor_speed_rad_s: m.rotor_speed_rad_s,
                blade_pitch_rad: m.pitch_rad.iter().sum::<f64>() / 3.0,
                air_density_kg_m3: self.air_density_kg_m3,
            });
            if e.wind_speed_m_s.is_finite() && e.wind_speed_m_s > 0.0 {
                self.estimate_m_s = e.wind_speed_m_s;
            }
            self.current = self.signals.step(self.estimate_m_s);
            self.next_sample_s += self.sample_time_s;
        }
        self.estimates_m_s.push(self.estimate_m_s);
        let warm = m.time_s < self.warm_up_s;
        let (signal, ff) = match &self.feed {
            Feed::HubWind(s) | Feed::RoscoEstimate { signal: s, .. } => (*s, None),
            Feed::PitchFeedForward(ff) => (ff.signal, Some(ff)),
        };
        let value = signal.pick(self.estimate_m_s, &self.current);
        self.fed_m_s.push(if warm { m.hub_wind_m_s } else { value });
        match ff {
            None => {
                let hub = if warm { m.hub_wind_m_s } else { value };
                let hub = match &mut self.inverse {
                    Some(inv) => inv.input_for(hub, m.dt_s),
                    None => hub,
                };
                let fed = Measurements {
                    hub_wind_m_s: hub,
                    ..*m
                };
                self.inner.update(&fed)
            }
            Some(ff) => {
                if warm {
                    self.fast_m_s = value;
                    self.slow_m_s = value;
                    return self.inner.update(m);
                }
                let fast_before = self.fast_m_s;
                self.fast_m_s = low_pass(self.fast_m_s, value, ff.fast_corner_rad_s, m.dt_s);
                self.slow_m_s = low_pass(self.slow_m_s, value, ff.slow_corner_rad_s, m.dt_s);
                match ff.form {
                    FeedForwardForm::Position => {
                        let delta = ff.gain
                            * (ff.steady_pitch(self.fast_m_s) - ff.steady_pitch(self.slow_m_s));
                        let mut c = self.inner.update(m)?;
                        for p in &mut c.pitch_rad {
                            *p += delta;
                        }
                        Ok(c)
                    }
                    FeedForwardForm::Rate => {
                        let delta = ff.gain
                            * ff.steady_pitch_slope(self.fast_m_s)
                            * (self.fast_m_s - fast_before);
                        if !self.inner.add_pitch_integral(delta) {
                            return Err(SimError::Other(
                                "the rate-form feed-forward needs a controller with a pitch integrator (the built-in one)".into(),
                            ));
                        }
                        self.inner.update(m)
                    }
                }
            }
        }
    }

    fn finish(&mut self, m: &Measurements) -> Result<(), SimError> {
        self.inner.finish(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_pitch_interpolates_and_holds() {
        let ff = FeedForward {
            wind_m_s: vec![10.0, 12.0, 14.0],
            pitch_rad: vec![0.0, 0.1, 0.2],
            signal: Signal::Raw,
            fast_corner_rad_s: 1.0,
            slow_corner_rad_s: 0.05,
            gain: 1.0,
            form: FeedForwardForm::Position,
        };
        assert_eq!(ff.steady_pitch(5.0), 0.0);
        assert!((ff.steady_pitch(13.0) - 0.15).abs() < 1e-12);
        assert_eq!(ff.steady_pitch(30.0), 0.2);
        assert!((ff.steady_pitch_slope(13.0) - 0.05).abs() < 1e-12);
        assert_eq!(ff.steady_pitch_slope(30.0), 0.0);
    }

    /// ROSCO's WE_Mode 0 filter (ControllerBlocks.f90 / Filters.f90 `LPFilter`, first
    /// order, Tustin), written out here, fed the inverse's record 27, returns the wanted
    /// signal.
    #[test]
    fn rosco_inverse_makes_roscos_filter_put_out_the_signal() {
        let (w, dt) = (0.020944, 0.0125);
        let (a1, a0, b) = (2.0 + w * dt, w * dt - 2.0, w * dt);
        let mut inv = RoscoInverse::new(w);
        let (mut y_last, mut x_last) = (0.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 0..48_000 {
            // A held, stepping estimate (new sample every 4 steps) with gusts.
            let t = (k / 4) as f64 * 4.0 * dt;
            let d = 11.0 + 2.0 * (0.3 * t).sin() + 0.5 * (2.0 * t).sin();
            let x = inv.input_for(d, dt);
            let y = if k == 0 {
                x
            } else {
                (-a0 * y_last + b * (x + x_last)) / a1
            };
            worst = worst.max((y - d).abs());
            y_last = y;
            x_last = x;
        }
        assert!(worst < 1e-6, "{worst}");
    }
}
