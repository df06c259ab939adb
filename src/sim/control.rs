//! What a controller sees and commands, and the actuators between its commands and the
//! plant.
//!
//! Each step the plant hands a controller its [`Measurements`]; the controller answers
//! with [`Commands`] (blade pitch and generator torque demands); the [`Actuators`] turn
//! the demands into the pitch and torque the plant feels:
//!
//! ```text
//! β̇  = clamp((β_cmd − β) / τ_β, ±β̇_max)     (τ_β = 0: β = clamp(β_cmd) at once, ElastoDyn's way)
//! Q̇g = (Q_cmd − Q_g) / τ_Q                  (τ_Q = 0: Q_g = Q_cmd, ServoDyn's way)
//! ```

#[cfg(feature = "offline")]
use super::discon::DisconError;
use crate::aero::error::AeroError;

/// Errors of a simulation in closed loop.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The plant (aerodynamics, operating point) failed.
    #[error(transparent)]
    Aero(#[from] AeroError),
    /// The controller library failed.
    #[cfg(feature = "offline")]
    #[error(transparent)]
    Controller(#[from] DisconError),
    /// A controller of another kind failed.
    #[error("controller: {0}")]
    Other(String),
}

/// What the turbine measures at the start of a step (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurements {
    /// Time [s].
    pub time_s: f64,
    /// Step length [s].
    pub dt_s: f64,
    /// Generator (high-speed shaft) speed [rad/s].
    pub generator_speed_rad_s: f64,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Blade pitch angles [rad].
    pub pitch_rad: [f64; 3],
    /// Generator torque applied in the last step [N m].
    pub generator_torque_n_m: f64,
    /// Electrical power in the last step [W].
    pub electrical_power_w: f64,
    /// Aerodynamic rotor torque [N m].
    pub aero_torque_n_m: f64,
    /// Hub-height wind speed [m/s].
    pub hub_wind_m_s: f64,
    /// Tower-top fore-aft deflection [m].
    pub tower_top_m: f64,
    /// Tower-top fore-aft acceleration of the last step [m/s²].
    pub tower_top_acceleration_m_s2: f64,
    /// Tower-base fore-aft bending moment [N m].
    pub tower_base_moment_n_m: f64,
    /// Azimuth of blade 1 [rad].
    pub azimuth_rad: f64,
    /// Rotor thrust [N].
    pub thrust_n: f64,
    /// Blade-root out-of-plane bending moments [N m].
    pub root_oop_moment_n_m: [f64; 3],
    /// Blade-root in-plane bending moments [N m].
    pub root_ip_moment_n_m: [f64; 3],
}

/// A controller's demands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Commands {
    /// Blade pitch demands [rad].
    pub pitch_rad: [f64; 3],
    /// Generator torque demand [N m].
    pub generator_torque_n_m: f64,
}

impl Commands {
    /// The collective pitch demand: the blades' mean [rad].
    pub fn collective_pitch_rad(&self) -> f64 {
        self.pitch_rad.iter().sum::<f64>() / 3.0
    }
}

/// A turbine controller in the simulator's loop.
pub trait TurbineControl {
    /// The demands for the step that starts with `m`.
    fn update(&mut self, m: &Measurements) -> Result<Commands, SimError>;
    /// Called once after the last step.
    fn finish(&mut self, _m: &Measurements) -> Result<(), SimError> {
        Ok(())
    }
}

/// The pitch and generator actuators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators {
    /// Time constant of the pitch actuator; 0: the pitch follows the demand at once [s].
    pub pitch_time_constant_s: f64,
    /// Largest pitch rate [rad/s].
    pub max_pitch_rate_rad_s: f64,
    /// Smallest pitch [rad].
    pub min_pitch_rad: f64,
    /// Largest pitch [rad].
    pub max_pitch_rad: f64,
    /// Time constant of the generator torque; 0: the torque follows the demand at once [s].
    pub generator_time_constant_s: f64,
}

impl Actuators {
    /// OpenFAST's: ElastoDyn sets the pitch to ServoDyn's demand, ServoDyn applies the
    /// library's torque, both at once (the library models its own actuator if it has one).
    pub fn direct() -> Actuators {
        Actuators {
            pitch_time_constant_s: 0.0,
            max_pitch_rate_rad_s: f64::INFINITY,
            min_pitch_rad: f64::NEG_INFINITY,
            max_pitch_rad: f64::INFINITY,
            generator_time_constant_s: 0.0,
        }
    }

    /// The pitch after a step of `dt` [s] from `pitch` towards `demand` [rad].
    pub fn pitch_step(&self, dt: f64, pitch: f64, demand: f64) -> f64 {
        let demand = demand.clamp(self.min_pitch_rad, self.max_pitch_rad);
        let target = if self.pitch_time_constant_s > 0.0 {
            let a = (-dt / self.pitch_time_constant_s).exp();
            a * pitch + (1.0 - a) * demand
        } else {
            demand
        };
        let max_step = self.max_pitch_rate_rad_s * dt;
        pitch + (target - pitch).clamp(-max_step, max_step)
    }

    /// The generator torque after a step of `dt` [s] from `torque` towards `demand` [N m].
    pub fn torque_step(&self, dt: f64, torque: f64, demand: f64) -> f64 {
        if self.generator_time_constant_s > 0.0 {
            let a = (-dt / self.generator_time_constant_s).exp();
            a * torque + (1.0 - a) * demand
        } else {
            demand
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actuators_lag_and_limit() {
        let mut a = Actuators::direct();
        assert_eq!(a.pitch_step(0.01, 0.0, 0.2), 0.2);
        a.max_pitch_rate_rad_s = 0.1;
        assert!((a.pitch_step(0.01, 0.0, 0.2) - 0.001).abs() < 1e-15);
        a.max_pitch_rad = 0.1;
        a.max_pitch_rate_rad_s = f64::INFINITY;
        assert_eq!(a.pitch_step(0.01, 0.0, 0.2), 0.1);
        a.pitch_time_constant_s = 0.1;
        let p = a.pitch_step(0.1, 0.0, 0.1);
        assert!((p - 0.1 * (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{p}");
        a.generator_time_constant_s = 0.02;
        let q = a.torque_step(0.02, 0.0, 1000.0);
        assert!((q - 1000.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    }
}
