//! One plant FMU instance, in safe Rust: the FMI calls' semantics without the C ABI.
//!
//! The same discipline as the estimator's [`crate::fmu::instance::Instance`]: every
//! method checks the state machine ([`crate::fmu::fsm`]) first; a call where it is not
//! allowed, an unknown value reference, a value out of range or bad data returns
//! [`Status::Error`], logs why, and moves the instance to the error state, which only
//! `fmi2Reset` and `fmi2FreeInstance` leave.
//!
//! Life cycle: the turbine (`resources/turbine.json`) is loaded and checked at
//! instantiation; the wind field is generated and the turbine put at its steady
//! operating point in `fmi2ExitInitializationMode`, with the parameters as set (a field
//! already made with the same parameters is kept, for `fmi2Reset`). `fmi2DoStep` takes
//! `h / step_size` simulator steps.

use super::snapshot::{self, PlantSnapshot};
use super::variables::{
    self, Causality, Kind, Outputs, Parameters, Settable, Table, View, CATEGORIES,
};
use crate::aero::turbine::Turbine;
use crate::fmu::api::Api;
use crate::fmu::core::Core;
use crate::fmu::fsm::{self, State};
use crate::fmu::instance::{Logger, Status};
use crate::fmu::variables::{Repr, Value};
use crate::sim::cosim::{ClosedLoop, CosimError, TurbulentWind};
use std::ffi::CString;
use std::path::{Path, PathBuf};

/// Name of the turbine file in the FMU's resources.
pub const TURBINE_FILE: &str = "turbine.json";

/// Why an instance cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// No resource folder was given.
    #[error(
        "no fmuResourceLocation: the plant FMU reads its turbine from resources/{TURBINE_FILE}"
    )]
    NoResources,
    /// The turbine file could not be loaded.
    #[error("turbine {}: {message}", path.display())]
    Turbine {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// One instance of the plant FMU.
pub struct PlantInstance {
    core: Core,
    turbine: Turbine,
    parameters: Parameters,
    /// The loop and the parameters its wind was made with.
    closed_loop: Option<(ClosedLoop, TurbulentWind)>,
    outputs: Outputs,
    start_time: f64,
    stop_time: Option<f64>,
    /// Steps taken since initialisation.
    steps: u64,
    warned_wind_end: bool,
    /// What `fmi2GetString` of no variables points to.
    no_string: CString,
    /// In initialisation mode: the outputs must be recomputed for the parameters as set.
    preview_stale: bool,
}

fn wind_of(p: &Parameters, horizon_s: Option<f64>) -> TurbulentWind {
    TurbulentWind {
        mean_wind_speed_m_s: p.mean_wind_speed_m_s,
        turbulence_intensity: p.turbulence_intensity,
        shear_exponent: p.shear_exponent,
        seed: u64::try_from(p.seed).unwrap_or(0),
        grid_points: usize::try_from(p.grid_points).unwrap_or(0),
        duration_s: p.wind_duration_s.max(horizon_s.unwrap_or(0.0)),
    }
}

fn outputs_of(c: &ClosedLoop) -> Outputs {
    let s = c.sample();
    Outputs {
        tower_top_deflection_m: s.tower_top_m,
        rotor_speed_rad_s: s.rotor_speed_rad_s,
        blade_pitch_rad: s.pitch_rad,
        air_density_kg_m3: c.air_density_kg_m3(),
        tower_top_acceleration_m_s2: s.tower_top_acceleration_m_s2,
        tower_base_moment_n_m: s.tower_base_moment_n_m,
        generator_torque_n_m: s.generator_torque_n_m,
        rotor_effective_wind_speed_m_s: s.rotor_avg_wind_m_s,
        thrust_n: s.thrust_n,
        hub_wind_speed_m_s: s.hub_wind_m_s,
    }
}

impl PlantInstance {
    /// Create an instance served through `api`'s C ABI: load and check the turbine
    /// from `resources`.
    pub fn new(
        api: &'static Api,
        logger: Box<dyn Logger>,
        logging_on: bool,
        resources: Option<&Path>,
    ) -> Result<Self, (Box<dyn Logger>, PlantError)> {
        let Some(dir) = resources else {
            return Err((logger, PlantError::NoResources));
        };
        let path = dir.join(TURBINE_FILE);
        let loaded = std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|text| {
                Turbine::from_json_str(&text, &path.to_string_lossy()).map_err(|e| e.to_string())
            });
        let turbine = match loaded {
            Ok(t) => t,
            Err(message) => return Err((logger, PlantError::Turbine { path, message })),
        };
        Ok(PlantInstance {
            core: Core::new(api, logger, logging_on, CATEGORIES),
            turbine,
            parameters: Parameters::default(),
            closed_loop: None,
            outputs: Outputs::default(),
            start_time: 0.0,
            stop_time: None,
            steps: 0,
            warned_wind_end: false,
            no_string: CString::default(),
            preview_stale: true,
        })
    }

    /// The machinery shared with the other models.
    pub fn core(&mut self) -> &mut Core {
        &mut self.core
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.core.state
    }

    /// The turbine.
    pub fn turbine(&self) -> &Turbine {
        &self.turbine
    }

    /// `fmi2SetupExperiment`: the start time, and the stop time the wind must reach.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        let s = self.core.setup_experiment(start_time, stop_time);
        if s == Status::Ok {
            self.start_time = start_time;
            self.stop_time = stop_time;
        }
        s
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        let s = self.core.enter_initialization_mode();
        self.preview_stale = true;
        s
    }

    /// The outputs in initialisation mode: the turbine at the steady operating point of
    /// the mean wind, in the steady sheared wind of that speed.
    fn preview(&mut self) -> Result<(), CosimError> {
        let wind = wind_of(&self.parameters, None);
        let c = ClosedLoop::new(
            &self.turbine,
            wind.steady(&self.turbine)?,
            self.parameters.step_size_s,
        )?;
        self.outputs = outputs_of(&c);
        self.preview_stale = false;
        Ok(())
    }

    /// Build (or keep) the closed loop for the parameters as set, at its start.
    fn build(&mut self) -> Result<(), CosimError> {
        let horizon = self.stop_time.map(|s| s - self.start_time);
        let wind = wind_of(&self.parameters, horizon);
        wind.validate()?;
        let dt = self.parameters.step_size_s;
        let keep = matches!(&self.closed_loop, Some((c, w)) if *w == wind && c.dt_s() == dt);
        let c = if keep {
            let (old, _) = self.closed_loop.take().expect("checked");
            // The same field: only the loop restarts.
            ClosedLoop::new(&self.turbine, old.into_wind(), dt)?
        } else {
            let field = wind.generate(&self.turbine)?;
            ClosedLoop::new(&self.turbine, field, dt)?
        };
        self.outputs = outputs_of(&c);
        self.closed_loop = Some((c, wind));
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: generate the wind and start the turbine.
    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = self.core.api().exit_initialization_mode;
        if !self.core.allowed(f, fsm::EXIT_INITIALIZATION_MODE) {
            return Status::Error;
        }
        if let Err(e) = self.build() {
            return self.core.error(f, &e.to_string());
        }
        self.steps = 0;
        self.core.time = self.start_time;
        self.warned_wind_end = false;
        self.core.state = State::StepComplete;
        let p = self.parameters;
        self.core.log(
            Status::Ok,
            "logEvents",
            &format!(
                "initialised: turbine {}, mean wind {} m/s, turbulence intensity {}, shear {}, seed {}, step {} s",
                self.turbine.name,
                p.mean_wind_speed_m_s,
                p.turbulence_intensity,
                p.shear_exponent,
                p.seed,
                p.step_size_s
            ),
        );
        Status::Ok
    }

    /// `fmi2Reset`: back to the state right after instantiation, every parameter at its
    /// default (a wind field already generated is kept for reuse).
    pub fn reset(&mut self) -> Status {
        if !self.core.allowed(self.core.api().reset, fsm::RESET) {
            return Status::Error;
        }
        self.parameters = Parameters::default();
        self.outputs = Outputs::default();
        self.preview_stale = true;
        self.start_time = 0.0;
        self.stop_time = None;
        self.core.time = 0.0;
        self.steps = 0;
        self.warned_wind_end = false;
        self.core.state = State::Instantiated;
        self.core.log(Status::Ok, "logEvents", "reset");
        Status::Ok
    }

    /// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean`. Allocates nothing unless it
    /// fails.
    pub fn get_as<T: Value, C: Repr<T>>(&mut self, vrs: &[u32], values: &mut [C]) -> Status {
        let f = self.core.api().getter(T::KIND);
        if !self.core.allowed(f, fsm::GET) {
            return Status::Error;
        }
        if self.core.state == State::InitializationMode && self.preview_stale {
            if let Err(e) = self.preview() {
                return self.core.error(f, &e.to_string());
            }
        }
        let view = View {
            outputs: &self.outputs,
            parameters: &self.parameters,
        };
        self.core.read::<T, C, Table>(f, &view, vrs, values)
    }

    /// `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean`: parameters only, before
    /// `fmi2ExitInitializationMode`; every value is checked before any is applied.
    pub fn set_as<T: Value, C: Repr<T>>(&mut self, vrs: &[u32], values: &[C]) -> Status {
        let f = self.core.api().setter(T::KIND);
        if !self.core.allowed(f, fsm::SET_OTHER) {
            return Status::Error;
        }
        for (&r, &c) in vrs.iter().zip(values) {
            let Some(v) = variables::by_vr(r, T::KIND) else {
                return self.core.unknown_vr(f, T::KIND, r);
            };
            if v.causality != Causality::Parameter {
                return self
                    .core
                    .error(f, &format!("`{}` is an output and cannot be set", v.name));
            }
            if !self.core.state.is_in(fsm::SET_FIXED) {
                let m = format!(
                    "fixed parameter `{}` can only be set before {}",
                    v.name,
                    self.core.api().exit_initialization_mode
                );
                return self.core.error(f, &m);
            }
            let Some(x) = c.to_rust() else {
                return self
                    .core
                    .error(f, &format!("`{}`: the value is not representable", v.name));
            };
            if let Err(range) = T::check::<Table>(r, x) {
                return self.core.error(f, &format!("`{}` = {x}: {range}", v.name));
            }
        }
        for (&r, &c) in vrs.iter().zip(values) {
            if let Some(x) = c.to_rust() {
                T::set::<Table>(
                    &mut Settable {
                        parameters: &mut self.parameters,
                    },
                    r,
                    x,
                );
            }
        }
        self.preview_stale = !vrs.is_empty() || self.preview_stale;
        Status::Ok
    }

    /// `fmi2GetString`, `fmi2SetString`: the plant has no String variables.
    pub fn string_call(&mut self, f: &str, vrs: &[u32]) -> Status {
        let mask = if f == self.core.api().getter(Kind::String) {
            fsm::GET
        } else {
            fsm::SET_OTHER
        };
        if !self.core.allowed(f, mask) {
            return Status::Error;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(&r) => self.core.unknown_vr(f, Kind::String, r),
        }
    }

    /// `fmi2GetString`: the plant has no String variables, so only an empty call works.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&CString, Status> {
        match self.string_call(self.core.api().getter(Kind::String), vrs) {
            Status::Ok => Ok(&self.no_string),
            s => Err(s),
        }
    }

    /// `fmi2DoStep`: `h / step_size` simulator steps.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let f = self.core.api().do_step;
        let dt = self.parameters.step_size_s;
        let k = match self.core.steps(t, h, dt, "the plant's step_size", "") {
            Ok(k) => k,
            Err(s) => return s,
        };
        let Some((c, wind)) = self.closed_loop.as_mut() else {
            return self
                .core
                .fatal(f, "the closed loop is missing after initialisation");
        };
        for _ in 0..k {
            c.step();
        }
        self.steps += k;
        self.outputs = outputs_of(c);
        let end = wind.duration_s;
        self.core.time = t + h;
        if !self.warned_wind_end && self.steps as f64 * dt > end * (1.0 + 1e-9) {
            self.warned_wind_end = true;
            let m = format!(
                "{f}: at t = {} s the wind field ({end} s long) has ended: the wind holds its last value (set wind_duration, or stopTime in fmi2SetupExperiment)",
                self.core.time
            );
            self.core.log(Status::Warning, "logStatusWarning", &m);
        }
        Status::Ok
    }

    /// `fmi2GetFMUstate`.
    pub fn snapshot(&mut self) -> Result<PlantSnapshot, Status> {
        let f = self.core.api().get_fmu_state;
        if !self.core.allowed_fmu_state(f) {
            return Err(Status::Error);
        }
        Ok(PlantSnapshot {
            state: self.core.state,
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.core.time,
            steps: self.steps,
            parameters: self.parameters,
            dynamics: self
                .closed_loop
                .as_ref()
                .filter(|_| {
                    self.core.state != State::Instantiated
                        && self.core.state != State::InitializationMode
                })
                .map(|(c, _)| c.state()),
            warned_wind_end: self.warned_wind_end,
        })
    }

    /// `fmi2SetFMUstate`: regenerates the wind if the state's parameters differ from
    /// those of the current field.
    pub fn restore(&mut self, s: &PlantSnapshot) -> Status {
        let f = self.core.api().set_fmu_state;
        if !self.core.allowed_fmu_state(f) {
            return Status::Error;
        }
        self.parameters = s.parameters;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        if let Some(x) = &s.dynamics {
            if let Err(e) = self.build() {
                return self.core.error(f, &e.to_string());
            }
            let (c, _) = self.closed_loop.as_mut().expect("built");
            if let Err(e) = c.set_state(x) {
                return self.core.error(f, &e.to_string());
            }
            self.outputs = outputs_of(c);
        } else {
            self.outputs = Outputs::default();
            self.preview_stale = true;
        }
        self.steps = s.steps;
        self.warned_wind_end = s.warned_wind_end;
        self.core.restored(s.state, s.time)
    }

    /// `fmi2DeSerializeFMUstate`.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<PlantSnapshot, Status> {
        let f = self.core.api().deserialize_fmu_state;
        if !self.core.allowed_fmu_state(f) {
            return Err(Status::Error);
        }
        snapshot::decode(bytes).map_err(|e| self.core.error(f, &e.to_string()))
    }
}
