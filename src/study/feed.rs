//! The towerwse estimate inside a controller's loop.
//!
//! [`EstimateFeed`] runs the [`WindSpeedEstimator`] in-process on what the turbine
//! measures (tower-top deflection, rotor speed, pitch), one estimator sample every
//! `Ts / dt` simulator steps (the estimate held in between), and hands the estimate to the
//! controller it wraps, once a warm-up (`warm_up_s`, while the estimator settles from
//! its calibration's initial state; the wrapped controller sees the measured hub wind and
//! no feed-forward meanwhile) is over:
//!
//! - [`Feed::HubWind`]: in place of the hub-height wind (a DISCON library reads it in record
//!   27; ROSCO with `WE_Mode = 0` uses it as its wind speed estimate);
//! - [`Feed::PitchFeedForward`]: as a collective pitch feed-forward added to the wrapped
//!   controller's demand,
//!
//! ```text
//! Δβ_ff = β_ss(v̂_f) − β_ss(v̂_s)       v̂_f: estimate low-passed at ω_f, v̂_s: at ω_s ≪ ω_f
//! ```
//!
//! with `β_ss(v)` the steady pitch of [`crate::sim::steady::operating_point`] (fine pitch
//! below rated): the feed-forward carries the gusts, the feedback keeps the mean.

use crate::estimator::{Measurements as EstimatorInput, WindSpeedEstimator};
use crate::sim::control::{Commands, Measurements, SimError, TurbineControl};

/// How the estimate enters the wrapped controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Feed {
    /// In place of the measured hub-height wind.
    HubWind,
    /// As a pitch feed-forward through the steady pitch curve.
    PitchFeedForward(FeedForward),
}

/// The steady pitch curve and the filters of the feed-forward.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedForward {
    /// Wind speeds of the steady pitch curve, increasing [m/s].
    pub wind_m_s: Vec<f64>,
    /// Steady pitch at those wind speeds [rad].
    pub pitch_rad: Vec<f64>,
    /// Corner frequency of the fast filter on the estimate [rad/s].
    pub fast_corner_rad_s: f64,
    /// Corner frequency of the slow filter on the estimate [rad/s].
    pub slow_corner_rad_s: f64,
    /// Gain on the feed-forward [1].
    pub gain: f64,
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
}

/// A controller fed with the towerwse estimate.
#[derive(Debug)]
pub struct EstimateFeed<C> {
    /// The wrapped controller.
    pub inner: C,
    estimator: WindSpeedEstimator,
    feed: Feed,
    air_density_kg_m3: f64,
    sample_time_s: f64,
    next_sample_s: f64,
    estimate_m_s: f64,
    fast_m_s: f64,
    slow_m_s: f64,
    started: bool,
    /// Time before the estimate is fed [s].
    pub warm_up_s: f64,
    /// The estimate at every simulator step [m/s].
    pub estimates_m_s: Vec<f64>,
}

impl<C: TurbineControl> EstimateFeed<C> {
    /// Wraps `inner`; the estimator runs every `sample_time_s` [s] (the calibration's);
    /// `capacity` steps of estimates are reserved.
    pub fn new(
        inner: C,
        estimator: WindSpeedEstimator,
        feed: Feed,
        sample_time_s: f64,
        air_density_kg_m3: f64,
        capacity: usize,
    ) -> Self {
        EstimateFeed {
            inner,
            estimator,
            feed,
            air_density_kg_m3,
            sample_time_s,
            next_sample_s: 0.0,
            estimate_m_s: 0.0,
            fast_m_s: 0.0,
            slow_m_s: 0.0,
            started: false,
            warm_up_s: 30.0,
            estimates_m_s: Vec::with_capacity(capacity),
        }
    }
}

fn low_pass(y: f64, x: f64, corner_rad_s: f64, dt: f64) -> f64 {
    let a = (-corner_rad_s * dt).exp();
    a * y + (1.0 - a) * x
}

impl<C: TurbineControl> TurbineControl for EstimateFeed<C> {
    fn update(&mut self, m: &Measurements) -> Result<Commands, SimError> {
        if !self.started {
            // Start at the measured wind, as a controller's own estimator would.
            self.estimate_m_s = m.hub_wind_m_s;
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
            self.next_sample_s += self.sample_time_s;
        }
        self.estimates_m_s.push(self.estimate_m_s);
        if m.time_s < self.warm_up_s {
            self.fast_m_s = self.estimate_m_s;
            self.slow_m_s = self.estimate_m_s;
            return self.inner.update(m);
        }
        match &self.feed {
            Feed::HubWind => {
                let fed = Measurements {
                    hub_wind_m_s: self.estimate_m_s,
                    ..*m
                };
                self.inner.update(&fed)
            }
            Feed::PitchFeedForward(ff) => {
                self.fast_m_s = low_pass(
                    self.fast_m_s,
                    self.estimate_m_s,
                    ff.fast_corner_rad_s,
                    m.dt_s,
                );
                self.slow_m_s = low_pass(
                    self.slow_m_s,
                    self.estimate_m_s,
                    ff.slow_corner_rad_s,
                    m.dt_s,
                );
                let delta =
                    ff.gain * (ff.steady_pitch(self.fast_m_s) - ff.steady_pitch(self.slow_m_s));
                let mut c = self.inner.update(m)?;
                for p in &mut c.pitch_rad {
                    *p += delta;
                }
                Ok(c)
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
            fast_corner_rad_s: 1.0,
            slow_corner_rad_s: 0.05,
            gain: 1.0,
        };
        assert_eq!(ff.steady_pitch(5.0), 0.0);
        assert!((ff.steady_pitch(13.0) - 0.15).abs() < 1e-12);
        assert_eq!(ff.steady_pitch(30.0), 0.2);
    }
}
