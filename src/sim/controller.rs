//! The turbine's controller: generator torque through the partial-load regions and a
//! gain-scheduled PI collective pitch controller above rated.
//!
//! Torque (on the high-speed shaft, generator speed ω_g):
//!
//! ```text
//! region 2     Q = k ω_g²                                   (optimal-mode gain k)
//! region 2½    linear from k ω_a² at ω_a = 0.95 ω_rated to Q_rated at ω_rated
//! region 3     Q = P_rated / (η_gen ω_g)  (constant power)  or  Q_rated (constant torque)
//! ```
//!
//! region 3 once the pitch is more than 1° off fine pitch. Pitch: PI on the filtered
//! generator-speed error `e = ω_g,f − ω_ref`, gains scheduled with the pitch
//! ([`PitchController::gains_at`]), the integrator clamped to the pitch limits
//! (anti-windup), the command rate-limited, and the blades following through a
//! first-order actuator lag.

use super::control::{Actuators, Commands, Measurements, SimError, TurbineControl};
use crate::aero::turbine::{PitchController, Turbine};

/// Time constant of the pitch actuator [s].
pub const PITCH_ACTUATOR_TIME_CONSTANT_S: f64 = 0.1;

/// Default corner frequency of the generator-speed filter when the turbine file has none [rad/s].
pub const DEFAULT_SPEED_FILTER_RAD_S: f64 = std::f64::consts::FRAC_PI_2;

/// Controller state.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    pitch: PitchController,
    optimal_gain_n_m_s2: f64,
    rated_torque_n_m: f64,
    max_torque_n_m: f64,
    max_torque_rate_n_m_s: f64,
    rated_speed_rad_s: f64,
    rated_power_w: f64,
    generator_efficiency: f64,
    constant_power: bool,
    fine_pitch_rad: f64,
    max_pitch_rate_rad_s: f64,
    filter_corner_rad_s: f64,
    /// Filtered generator speed [rad/s].
    pub speed_filtered_rad_s: f64,
    /// Integral of the speed error [rad].
    pub integral_rad: f64,
    /// Pitch command [rad].
    pub pitch_command_rad: f64,
    /// Generator torque command [N m].
    pub torque_n_m: f64,
}

impl Controller {
    /// A controller for `turbine`, starting at generator speed `speed_rad_s` and pitch
    /// `pitch_rad`.
    pub fn new(turbine: &Turbine, speed_rad_s: f64, pitch_rad: f64) -> Self {
        let tc = &turbine.torque_controller;
        let pc = turbine.pitch_controller.clone();
        let mut c = Controller {
            optimal_gain_n_m_s2: tc.optimal_gain_n_m_s2,
            rated_torque_n_m: tc.rated_generator_torque_n_m,
            max_torque_n_m: tc.max_generator_torque_n_m,
            max_torque_rate_n_m_s: tc.max_torque_rate_n_m_s.unwrap_or(f64::INFINITY),
            rated_speed_rad_s: tc.rated_generator_speed_rad_s,
            rated_power_w: turbine.operation.rated_power_w,
            generator_efficiency: turbine.drivetrain.generator_efficiency,
            constant_power: tc.constant_power_above_rated,
            fine_pitch_rad: turbine.operation.fine_pitch_rad,
            max_pitch_rate_rad_s: pc.max_pitch_rate_rad_s.unwrap_or(0.1396),
            filter_corner_rad_s: pc
                .speed_filter_corner_rad_s
                .unwrap_or(DEFAULT_SPEED_FILTER_RAD_S),
            speed_filtered_rad_s: speed_rad_s,
            integral_rad: 0.0,
            pitch_command_rad: pitch_rad,
            torque_n_m: 0.0,
            pitch: pc,
        };
        // Start the integrator where the PI law gives the initial pitch at zero error.
        let (kp, ki, _) = c.pitch.gains_at(pitch_rad);
        let _ = kp;
        c.integral_rad = if ki.abs() > 0.0 { pitch_rad / ki } else { 0.0 };
        c.torque_n_m = c.torque_law(speed_rad_s, pitch_rad);
        c
    }

    /// The static torque law [N m] at generator speed `w` [rad/s] and pitch [rad].
    pub fn torque_law(&self, w: f64, pitch_rad: f64) -> f64 {
        let w = w.max(0.0);
        let region3 =
            pitch_rad > self.fine_pitch_rad + 1f64.to_radians() || w >= self.rated_speed_rad_s;
        let q = if region3 {
            if self.constant_power {
                self.rated_power_w / (self.generator_efficiency * w.max(1e-3))
            } else {
                self.rated_torque_n_m
            }
        } else {
            let wa = 0.95 * self.rated_speed_rad_s;
            let qa = self.optimal_gain_n_m_s2 * wa * wa;
            if w <= wa {
                self.optimal_gain_n_m_s2 * w * w
            } else {
                qa + (self.rated_torque_n_m - qa) * (w - wa) / (self.rated_speed_rad_s - wa)
            }
        };
        q.clamp(0.0, self.max_torque_n_m)
    }

    /// One controller sample of length `dt` [s] with measured generator speed [rad/s] and
    /// blade pitch [rad]; updates the torque and pitch commands.
    pub fn step(&mut self, dt: f64, generator_speed_rad_s: f64, pitch_rad: f64) {
        let a = (-self.filter_corner_rad_s * dt).exp();
        self.speed_filtered_rad_s =
            a * self.speed_filtered_rad_s + (1.0 - a) * generator_speed_rad_s;
        let w = self.speed_filtered_rad_s;
        // Pitch: PI with anti-windup by clamping the integral.
        let e = w - self.pitch.reference_generator_speed_rad_s;
        let (kp, ki, _) = self.pitch.gains_at(pitch_rad);
        self.integral_rad += e * dt;
        let (lo, hi) = (self.pitch.min_pitch_rad, self.pitch.max_pitch_rad);
        if ki.abs() > 0.0 {
            let i_lo = (lo - kp * e) / ki;
            let i_hi = (hi - kp * e) / ki;
            self.integral_rad = self.integral_rad.clamp(i_lo.min(i_hi), i_lo.max(i_hi));
        }
        let target = (kp * e + ki * self.integral_rad).clamp(lo, hi);
        let max_step = self.max_pitch_rate_rad_s * dt;
        self.pitch_command_rad += (target - self.pitch_command_rad).clamp(-max_step, max_step);
        // Torque, rate-limited.
        let q = self.torque_law(w, pitch_rad);
        let dq = self.max_torque_rate_n_m_s * dt;
        self.torque_n_m += (q - self.torque_n_m).clamp(-dq, dq);
    }
}

impl Controller {
    /// Add `delta_rad` [rad] to the pitch the integral term demands (a feed-forward
    /// integrated with the feedback; the anti-windup clamp of the next step holds for
    /// the sum). Nothing happens while the integral gain is zero.
    pub fn add_to_pitch_integral(&mut self, delta_rad: f64) {
        let (_, ki, _) = self.pitch.gains_at(self.pitch_command_rad);
        if ki.abs() > 0.0 && delta_rad.is_finite() {
            self.integral_rad += delta_rad / ki;
        }
    }

    /// The actuators the built-in controller was tuned with: a first-order pitch lag of
    /// [`PITCH_ACTUATOR_TIME_CONSTANT_S`] (the controller limits the rate itself) and the
    /// torque applied as commanded.
    pub fn actuators() -> Actuators {
        Actuators {
            pitch_time_constant_s: PITCH_ACTUATOR_TIME_CONSTANT_S,
            ..Actuators::direct()
        }
    }
}

impl TurbineControl for Controller {
    fn update(&mut self, m: &Measurements) -> Result<Commands, SimError> {
        self.step(m.dt_s, m.generator_speed_rad_s, m.pitch_rad[0]);
        Ok(Commands {
            pitch_rad: [self.pitch_command_rad; 3],
            generator_torque_n_m: self.torque_n_m,
        })
    }
}
