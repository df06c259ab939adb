//! The simulator's closed loop stepped from outside, one step at a time: the numerics of
//! the plant FMU (`towerwse build-fmu --plant`), in safe Rust and without the FMI.
//!
//! [`ClosedLoop`] holds the plant state at time t and the built-in controller, and has the
//! step that starts at t already evaluated: the loads and measurements at t, the
//! controller's demands, and the [`Sample`] the simulator's record holds for t. So the
//! outputs at t are exactly the row for t of [`crate::sim::run::simulate_samples`] on the
//! same wind, and [`ClosedLoop::step`] only commits the pending step and evaluates the
//! next one. Nothing is allocated in a step.
//!
//! The dynamic state is [`ClosedLoop::state_len`] numbers ([`ClosedLoop::state`]): the
//! plant's states and the controller's (filtered speed, integrator, pitch and torque
//! commands) at t, then the three blades' flap deflections and their rates, before the
//! controller's update for the step that starts at t ([`ClosedLoop::STATE_LEN`] numbers);
//! then, when the turbine runs the unsteady airfoil model, [`UaState::LEN`] numbers per
//! blade element, and when it runs the dynamic BEM, [`InflowState::LEN`] numbers per blade
//! element.
//! Everything else is rebuilt from them deterministically, so a restored state reproduces
//! the trajectory bit for bit.

use super::control::{Actuators, Commands, Measurements};
use super::controller::Controller;
use super::plant::{Loads, Plant, PlantState, Sample};
use super::steady::steady_start;
use crate::aero::dynamic_inflow::InflowState;
use crate::aero::error::AeroError;
use crate::aero::turbine::Turbine;
use crate::aero::unsteady::UaState;
use crate::wind::turbulence::{GridSpec, TurbulenceConfig, TurbulenceLevel};
use crate::wind::{WindError, WindField};

/// Why a closed loop cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    /// A parameter is outside its range.
    #[error("parameter `{name}` = {value}: expected {expected}")]
    Parameter {
        /// The parameter (the plant FMU's variable name).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// A saved state of the wrong length.
    #[error("state has {got} numbers, this turbine's closed loop has {expected}")]
    StateLength {
        /// Numbers the closed loop has ([`ClosedLoop::state_len`]).
        expected: usize,
        /// Numbers given.
        got: usize,
    },
    /// The wind could not be made.
    #[error("wind: {0}")]
    Wind(#[from] WindError),
    /// The turbine's steady start could not be found.
    #[error("turbine: {0}")]
    Aero(#[from] AeroError),
}

/// The turbulent wind a plant runs in (IEC Kaimal spectra, Veers method; see
/// [`crate::wind::turbulence`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbulentWind {
    /// Mean hub-height wind speed [m/s].
    pub mean_wind_speed_m_s: f64,
    /// Turbulence intensity σ_u / V_hub [1] (0: a steady sheared wind).
    pub turbulence_intensity: f64,
    /// Power-law shear exponent [1].
    pub shear_exponent: f64,
    /// Seed of the random phases.
    pub seed: u64,
    /// Grid points per side of the square field (1.2 rotor diameters wide).
    pub grid_points: usize,
    /// Length of the field [s]; after it the wind holds its last value.
    pub duration_s: f64,
}

impl Default for TurbulentWind {
    fn default() -> Self {
        TurbulentWind {
            mean_wind_speed_m_s: 14.0,
            turbulence_intensity: 0.14,
            shear_exponent: 0.2,
            seed: 1,
            grid_points: 15,
            duration_s: 600.0,
        }
    }
}

impl TurbulentWind {
    /// The steady wind of the same mean speed and shear: a field of 2 × 2 points spanning
    /// the rotor, constant in time (for the outputs before the turbulent field exists).
    pub fn steady(&self, turbine: &Turbine) -> Result<WindField, CosimError> {
        self.validate()?;
        let half = 1.2 * turbine.rotor.rotor_radius_m;
        let hub = turbine.rotor.hub_height_m;
        let z = [hub - half.min(0.9 * hub), hub + half];
        let v = self.mean_wind_speed_m_s;
        let u: Vec<f32> = [z[0], z[0], z[1], z[1]]
            .iter()
            .map(|&zi| (v * (zi / hub).powf(self.shear_exponent)) as f32)
            .collect();
        let u = [u.clone(), u].concat();
        Ok(WindField {
            dt_s: 1.0,
            y_m: vec![-half, half],
            z_m: z.to_vec(),
            hub_height_m: hub,
            mean_hub_speed_m_s: v,
            v: vec![0.0; u.len()],
            w: vec![0.0; u.len()],
            u,
        })
    }
}

/// The time step of the field [s] (TurbSim's usual 20 Hz).
pub const WIND_TIME_STEP_S: f64 = 0.05;

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), CosimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(CosimError::Parameter {
            name,
            value,
            expected,
        })
    }
}

impl TurbulentWind {
    /// Checks the parameters, naming the first bad one by its plant FMU variable name.
    pub fn validate(&self) -> Result<(), CosimError> {
        let v = self.mean_wind_speed_m_s;
        check(
            "mean_wind_speed",
            v,
            (1.0..=50.0).contains(&v),
            "1 to 50 m/s",
        )?;
        let ti = self.turbulence_intensity;
        check(
            "turbulence_intensity",
            ti,
            (0.0..=0.5).contains(&ti),
            "0 to 0.5",
        )?;
        let a = self.shear_exponent;
        check("shear_exponent", a, (-0.5..=1.0).contains(&a), "-0.5 to 1")?;
        let n = self.grid_points as f64;
        check(
            "grid_points",
            n,
            (2..=64).contains(&self.grid_points),
            "2 to 64",
        )?;
        let d = self.duration_s;
        check(
            "wind_duration",
            d,
            d > 0.0 && d <= 7200.0,
            "more than 0 s, at most 7200 s",
        )?;
        Ok(())
    }

    /// Generate the field for `turbine` (`duration_s` plus 5 s for the frozen-turbulence
    /// look-ahead of the coned, overhung rotor).
    pub fn generate(&self, turbine: &Turbine) -> Result<WindField, CosimError> {
        self.validate()?;
        let mut cfg = TurbulenceConfig::new(
            turbine.rotor.hub_height_m,
            self.mean_wind_speed_m_s,
            TurbulenceLevel::Intensity(self.turbulence_intensity),
            GridSpec::for_rotor(2.0 * turbine.rotor.rotor_radius_m, self.grid_points),
        );
        cfg.shear_exponent = self.shear_exponent;
        cfg.seed = self.seed;
        cfg.dt_s = WIND_TIME_STEP_S;
        cfg.nt = ((self.duration_s + 5.0) / cfg.dt_s).ceil() as usize;
        cfg.nt += cfg.nt % 2;
        Ok(cfg.generate()?)
    }
}

/// The controller's dynamic state: filtered generator speed [rad/s], speed-error integral
/// [rad s], pitch command [rad], torque command [N m].
type ControllerState = [f64; 4];

fn controller_state(c: &Controller) -> ControllerState {
    [
        c.speed_filtered_rad_s,
        c.integral_rad,
        c.pitch_command_rad,
        c.torque_n_m,
    ]
}

fn set_controller_state(c: &mut Controller, s: &ControllerState) {
    c.speed_filtered_rad_s = s[0];
    c.integral_rad = s[1];
    c.pitch_command_rad = s[2];
    c.torque_n_m = s[3];
}

/// The turbine under its built-in controller in a wind field, stepped from outside.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    plant: Plant,
    wind: WindField,
    actuators: Actuators,
    dt_s: f64,
    /// The plant at t.
    state: PlantState,
    /// The controller's dynamic state at t, before its update for the step from t.
    controller_at_t: ControllerState,
    /// The controller after that update (its constants and its state at t + dt).
    controller: Controller,
    /// The plant at t + dt, computed with the pending step.
    next: PlantState,
    /// The record's row for t.
    sample: Sample,
    /// The loads at t.
    loads: Loads,
}

impl ClosedLoop {
    /// Numbers in [`ClosedLoop::state`] before the unsteady airfoil states.
    pub const STATE_LEN: usize = 20;

    /// Numbers in [`ClosedLoop::state`]: [`ClosedLoop::STATE_LEN`], [`UaState::LEN`] per
    /// unsteady airfoil state of the plant and [`InflowState::LEN`] per dynamic BEM state.
    pub fn state_len(&self) -> usize {
        Self::STATE_LEN
            + UaState::LEN * self.plant.unsteady_len()
            + InflowState::LEN * self.plant.inflow_len()
    }

    /// A closed loop for `turbine` in `wind`, starting at the steady operating point of
    /// the wind's mean speed at time 0, stepping by `dt_s` [s] (the simulator's default is
    /// 0.0125 s).
    pub fn new(turbine: &Turbine, wind: WindField, dt_s: f64) -> Result<Self, CosimError> {
        check(
            "step_size",
            dt_s,
            dt_s > 0.0 && dt_s <= 0.05,
            "more than 0 s, at most 0.05 s",
        )?;
        let s = steady_start(turbine, wind.mean_hub_speed_m_s.max(1.0))?;
        let n = turbine.drivetrain.gearbox_ratio;
        let controller = Controller::new(turbine, s.rotor_speed_rad_s * n, s.pitch_rad);
        let mut s = PlantState {
            generator_torque_n_m: controller.torque_n_m,
            ..s
        };
        let plant = Plant::new(turbine);
        plant.settle_blades(&wind, &mut s);
        let mut c = ClosedLoop {
            plant,
            wind,
            actuators: Controller::actuators(),
            dt_s,
            controller_at_t: controller_state(&controller),
            controller,
            next: s.clone(),
            state: s,
            sample: Sample::default(),
            loads: Loads::default(),
        };
        c.evaluate();
        Ok(c)
    }

    /// Evaluate the step that starts at the current state: measure, ask the controller,
    /// advance a copy of the state (exactly the simulator's loop).
    fn evaluate(&mut self) {
        set_controller_state(&mut self.controller, &self.controller_at_t);
        let (loads, m): (Loads, Measurements) =
            self.plant.measure(&self.wind, self.dt_s, &mut self.state);
        self.controller
            .step(m.dt_s, m.generator_speed_rad_s, m.pitch_rad[0]);
        let cmd = Commands {
            pitch_rad: [self.controller.pitch_command_rad; 3],
            generator_torque_n_m: self.controller.torque_n_m,
        };
        self.next.clone_from(&self.state);
        self.sample =
            self.plant
                .advance(self.dt_s, &mut self.next, &loads, &m, &cmd, &self.actuators);
        self.loads = loads;
    }

    /// Take the pending step: the state moves to t + dt. Allocates nothing.
    pub fn step(&mut self) {
        std::mem::swap(&mut self.state, &mut self.next);
        self.controller_at_t = controller_state(&self.controller);
        self.evaluate();
    }

    /// The record's row at the current time.
    pub fn sample(&self) -> &Sample {
        &self.sample
    }

    /// The loads at the current time.
    pub fn loads(&self) -> &Loads {
        &self.loads
    }

    /// The time step [s].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The wind field.
    pub fn wind(&self) -> &WindField {
        &self.wind
    }

    /// Give the wind field back (to restart a loop in it without generating it again).
    pub fn into_wind(self) -> WindField {
        self.wind
    }

    /// The air density of the turbine file [kg/m³].
    pub fn air_density_kg_m3(&self) -> f64 {
        self.plant.turbine.environment.air_density_kg_m3
    }

    /// The dynamic state (see the module docs).
    pub fn state(&self) -> Vec<f64> {
        let s = &self.state;
        let c = &self.controller_at_t;
        let mut x = Vec::with_capacity(self.state_len());
        x.extend_from_slice(&[
            s.time_s,
            s.azimuth_rad,
            s.rotor_speed_rad_s,
            s.generator_lss_speed_rad_s,
            s.drivetrain_twist_rad,
            s.tower_top_m,
            s.tower_top_velocity_m_s,
            s.tower_top_acceleration_m_s2,
            s.pitch_rad,
            s.generator_torque_n_m,
            c[0],
            c[1],
            c[2],
            c[3],
            s.blade_flap_m[0],
            s.blade_flap_m[1],
            s.blade_flap_m[2],
            s.blade_flap_velocity_m_s[0],
            s.blade_flap_velocity_m_s[1],
            s.blade_flap_velocity_m_s[2],
        ]);
        for u in &s.unsteady {
            x.extend_from_slice(&u.to_array());
        }
        for u in &s.inflow {
            x.extend_from_slice(&u.to_array());
        }
        x
    }

    /// Restore a state from [`ClosedLoop::state`] and evaluate its pending step.
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), CosimError> {
        if x.len() != self.state_len() {
            return Err(CosimError::StateLength {
                expected: self.state_len(),
                got: x.len(),
            });
        }
        let ua_end = Self::STATE_LEN + UaState::LEN * self.plant.unsteady_len();
        let unsteady: Vec<UaState> = x[Self::STATE_LEN..ua_end]
            .chunks_exact(UaState::LEN)
            .map(|c| {
                let mut a = [0.0; UaState::LEN];
                a.copy_from_slice(c);
                UaState::from_array(&a)
            })
            .collect();
        let inflow: Vec<InflowState> = x[ua_end..]
            .chunks_exact(InflowState::LEN)
            .map(|c| {
                let mut a = [0.0; InflowState::LEN];
                a.copy_from_slice(c);
                InflowState::from_array(&a)
            })
            .collect();
        self.state = PlantState {
            time_s: x[0],
            azimuth_rad: x[1],
            rotor_speed_rad_s: x[2],
            generator_lss_speed_rad_s: x[3],
            drivetrain_twist_rad: x[4],
            tower_top_m: x[5],
            tower_top_velocity_m_s: x[6],
            tower_top_acceleration_m_s2: x[7],
            pitch_rad: x[8],
            generator_torque_n_m: x[9],
            blade_flap_m: [x[14], x[15], x[16]],
            blade_flap_velocity_m_s: [x[17], x[18], x[19]],
            unsteady_pending: unsteady.clone(),
            unsteady,
            inflow_pending: inflow.clone(),
            inflow,
        };
        self.controller_at_t = [x[10], x[11], x[12], x[13]];
        self.evaluate();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::run::{simulate_samples, SimOptions};

    fn short_wind(t: &Turbine) -> WindField {
        TurbulentWind {
            grid_points: 5,
            duration_s: 6.0,
            ..TurbulentWind::default()
        }
        .generate(t)
        .unwrap()
    }

    #[test]
    fn reproduces_the_simulator_bit_for_bit() {
        let t = Turbine::load("windpact-1.5mw").unwrap();
        let wind = short_wind(&t);
        let opts = SimOptions {
            duration_s: 2.0,
            dt_s: 0.0125,
            initial_wind_m_s: wind.mean_hub_speed_m_s,
            progress: false,
        };
        let reference = simulate_samples(&t, &wind, &opts).unwrap();
        let mut c = ClosedLoop::new(&t, wind, 0.0125).unwrap();
        for (k, r) in reference.iter().enumerate() {
            assert_eq!(c.sample(), r, "step {k}");
            c.step();
        }
    }

    /// The loop of `t` in the short wind, 40 steps in.
    fn warmed_up(t: &Turbine) -> ClosedLoop {
        let mut c = ClosedLoop::new(t, short_wind(t), 0.0125).unwrap();
        for _ in 0..40 {
            c.step();
        }
        c
    }

    /// The next 40 samples of `c`.
    fn run(c: &mut ClosedLoop) -> Vec<Sample> {
        (0..40)
            .map(|_| {
                c.step();
                *c.sample()
            })
            .collect()
    }

    #[test]
    fn a_restored_state_reproduces_the_trajectory() {
        let t = Turbine::load("windpact-1.5mw").unwrap();
        let mut c = warmed_up(&t);
        let saved = c.state();
        let first = run(&mut c);
        c.set_state(&saved).unwrap();
        assert_eq!(run(&mut c), first);
        // The samples move: the test would catch a state that is not restored.
        assert_ne!(first[0].tower_top_m, first[39].tower_top_m);
    }

    /// The same with the unsteady airfoil model: its states are saved and restored too,
    /// and a state of another length is refused.
    #[test]
    fn a_restored_state_with_unsteady_airfoils_reproduces_the_trajectory() {
        let mut t = Turbine::load("windpact-1.5mw").unwrap();
        t.unsteady_aero = Some(crate::aero::unsteady::UnsteadyAero {
            ua_mod: 3,
            speed_of_sound_m_s: 335.0,
        });
        let mut c = warmed_up(&t);
        let saved = c.state();
        assert_eq!(saved.len(), c.state_len());
        assert!(saved.len() > ClosedLoop::STATE_LEN);
        let first = run(&mut c);
        c.set_state(&saved).unwrap();
        assert_eq!(run(&mut c), first);
        // Without the unsteady states restored the trajectory differs: they matter.
        let mut cold = saved.clone();
        for x in &mut cold[ClosedLoop::STATE_LEN..] {
            *x = 0.0;
        }
        c.set_state(&cold).unwrap();
        assert_ne!(run(&mut c), first);
        let e = c.set_state(&saved[..20]).unwrap_err().to_string();
        assert!(e.contains("20 numbers"), "{e}");
    }

    #[test]
    fn bad_parameters_are_named() {
        let t = Turbine::load("windpact-1.5mw").unwrap();
        let bad = TurbulentWind {
            turbulence_intensity: -0.1,
            ..TurbulentWind::default()
        };
        let e = bad.generate(&t).unwrap_err().to_string();
        assert!(
            e.contains("turbulence_intensity") && e.contains("-0.1"),
            "{e}"
        );
        let bad = TurbulentWind {
            mean_wind_speed_m_s: f64::NAN,
            ..TurbulentWind::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("mean_wind_speed"));
        let e = ClosedLoop::new(&t, short_wind(&t), 0.2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("step_size"), "{e}");
    }
}
