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
use super::variables::{self, Causality, Kind, Outputs, Parameters, PlantValue, CATEGORIES};
use crate::aero::turbine::Turbine;
use crate::fmu::api::FMI2;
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
    logger: Box<dyn Logger>,
    logging_on: bool,
    categories: u32,
    state: State,
    turbine: Turbine,
    parameters: Parameters,
    /// The loop and the parameters its wind was made with.
    closed_loop: Option<(ClosedLoop, TurbulentWind)>,
    outputs: Outputs,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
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
    /// Create an instance: load and check the turbine from `resources`.
    pub fn new(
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
            logger,
            logging_on,
            categories: u32::MAX,
            state: State::Instantiated,
            turbine,
            parameters: Parameters::default(),
            closed_loop: None,
            outputs: Outputs::default(),
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            steps: 0,
            warned_wind_end: false,
            no_string: CString::default(),
            preview_stale: true,
        })
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The turbine.
    pub fn turbine(&self) -> &Turbine {
        &self.turbine
    }

    /// Log a message if its category is enabled (errors always are).
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let always = status >= Status::Error;
        let bit = |name: &str| {
            CATEGORIES
                .iter()
                .position(|c| *c == name)
                .is_some_and(|i| self.categories & (1 << i) != 0)
        };
        if always || (self.logging_on && (bit("logAll") || bit(category))) {
            self.logger.log(status, category, message);
        }
    }

    /// Log an error, enter the error state, return [`Status::Error`].
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        self.log(
            Status::Error,
            "logStatusError",
            &format!("{function}: {message}"),
        );
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        Status::Error
    }

    /// Log a fatal error, enter the fatal state, return [`Status::Fatal`].
    pub fn fatal(&mut self, function: &str, message: &str) -> Status {
        self.log(
            Status::Fatal,
            "logStatusFatal",
            &format!("{function}: {message}"),
        );
        self.state = State::Fatal;
        Status::Fatal
    }

    fn allowed(&mut self, function: &str, mask: u32) -> bool {
        if self.state.is_in(mask) {
            return true;
        }
        let msg = format!(
            "illegal call sequence: not allowed in state {:?}",
            self.state
        );
        self.error(function, &msg);
        false
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        const F: &str = "fmi2SetDebugLogging";
        if !self.allowed(F, fsm::SET_DEBUG_LOGGING) {
            return Status::Error;
        }
        let mut mask = 0;
        for c in categories {
            match CATEGORIES.iter().position(|k| k == c) {
                Some(i) => mask |= 1 << i,
                None => {
                    let m = format!(
                        "unknown log category `{c}` (known: {})",
                        CATEGORIES.join(", ")
                    );
                    return self.error(F, &m);
                }
            }
        }
        self.logging_on = on;
        self.categories = if categories.is_empty() {
            u32::MAX
        } else {
            mask
        };
        Status::Ok
    }

    /// `fmi2SetupExperiment`: the start time, and the stop time the wind must reach.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if !self.allowed(F, fsm::SETUP_EXPERIMENT) {
            return Status::Error;
        }
        if !start_time.is_finite() {
            return self.error(F, &format!("startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                let m =
                    format!("stopTime = {stop} is not finite or before startTime = {start_time}");
                return self.error(F, &m);
            }
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        Status::Ok
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if !self.allowed(
            "fmi2EnterInitializationMode",
            fsm::ENTER_INITIALIZATION_MODE,
        ) {
            return Status::Error;
        }
        self.state = State::InitializationMode;
        self.preview_stale = true;
        Status::Ok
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
        const F: &str = "fmi2ExitInitializationMode";
        if !self.allowed(F, fsm::EXIT_INITIALIZATION_MODE) {
            return Status::Error;
        }
        if let Err(e) = self.build() {
            return self.error(F, &e.to_string());
        }
        self.steps = 0;
        self.time = self.start_time;
        self.warned_wind_end = false;
        self.state = State::StepComplete;
        let p = self.parameters;
        self.log(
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

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        if !self.allowed("fmi2Terminate", fsm::TERMINATE) {
            return Status::Error;
        }
        self.state = State::Terminated;
        Status::Ok
    }

    /// `fmi2Reset`: back to the state right after instantiation, every parameter at its
    /// default (a wind field already generated is kept for reuse).
    pub fn reset(&mut self) -> Status {
        if !self.allowed("fmi2Reset", fsm::RESET) {
            return Status::Error;
        }
        self.parameters = Parameters::default();
        self.outputs = Outputs::default();
        self.preview_stale = true;
        self.start_time = 0.0;
        self.stop_time = None;
        self.time = 0.0;
        self.steps = 0;
        self.warned_wind_end = false;
        self.state = State::Instantiated;
        self.log(Status::Ok, "logEvents", "reset");
        Status::Ok
    }

    /// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean`. Allocates nothing unless it
    /// fails.
    pub fn get<T: Value + PlantValue>(&mut self, vrs: &[u32], values: &mut [T::C]) -> Status {
        let f = FMI2.getter(T::KIND);
        if !self.allowed(f, fsm::GET) {
            return Status::Error;
        }
        if self.state == State::InitializationMode && self.preview_stale {
            if let Err(e) = self.preview() {
                return self.error(f, &e.to_string());
            }
        }
        for (&r, out) in vrs.iter().zip(values.iter_mut()) {
            match T::plant_get(&self.outputs, &self.parameters, r) {
                Some(x) => *out = <T::C as Repr<T>>::to_c(x),
                None => {
                    let m = format!("no {:?} variable has value reference {r}", T::KIND);
                    return self.error(f, &m);
                }
            }
        }
        Status::Ok
    }

    /// `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean`: parameters only, before
    /// `fmi2ExitInitializationMode`; every value is checked before any is applied.
    pub fn set<T: Value + PlantValue>(&mut self, vrs: &[u32], values: &[T::C]) -> Status {
        let f = FMI2.setter(T::KIND);
        if !self.allowed(f, fsm::SET_OTHER) {
            return Status::Error;
        }
        for (&r, &c) in vrs.iter().zip(values) {
            let Some(v) = variables::by_vr(r, T::KIND) else {
                let m = format!("no {:?} variable has value reference {r}", T::KIND);
                return self.error(f, &m);
            };
            if v.causality != Causality::Parameter {
                return self.error(f, &format!("`{}` is an output and cannot be set", v.name));
            }
            if !self.state.is_in(fsm::SET_FIXED) {
                let m = format!(
                    "fixed parameter `{}` can only be set before fmi2ExitInitializationMode",
                    v.name
                );
                return self.error(f, &m);
            }
            let Some(x) = c.to_rust() else {
                return self.error(f, &format!("`{}`: the value is not representable", v.name));
            };
            if let Err(range) = T::plant_check(r, x) {
                return self.error(f, &format!("`{}` = {x}: {range}", v.name));
            }
        }
        for (&r, &c) in vrs.iter().zip(values) {
            if let Some(x) = c.to_rust() {
                T::plant_set(&mut self.parameters, r, x);
            }
        }
        self.preview_stale = !vrs.is_empty() || self.preview_stale;
        Status::Ok
    }

    /// `fmi2GetString`, `fmi2SetString`: the plant has no String variables.
    pub fn string_call(&mut self, f: &str, vrs: &[u32]) -> Status {
        let mask = if f == "fmi2GetString" {
            fsm::GET
        } else {
            fsm::SET_OTHER
        };
        if !self.allowed(f, mask) {
            return Status::Error;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(r) => self.error(
                f,
                &format!("no {:?} variable has value reference {r}", Kind::String),
            ),
        }
    }

    /// `fmi2GetString`: the plant has no String variables, so only an empty call works.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&CString, Status> {
        match self.string_call("fmi2GetString", vrs) {
            Status::Ok => Ok(&self.no_string),
            s => Err(s),
        }
    }

    /// `fmi2DoStep`: `h / step_size` simulator steps.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if !self.allowed(F, fsm::DO_STEP) {
            return Status::Error;
        }
        let dt = self.parameters.step_size_s;
        if !(h.is_finite() && h > 0.0) {
            return self.error(F, &format!("communicationStepSize h = {h} s: must be > 0"));
        }
        if !(t - self.time).abs().le(&(1e-9 * self.time.abs().max(1.0))) {
            let m = format!(
                "currentCommunicationPoint = {t} s is not the FMU's current time {} s",
                self.time
            );
            return self.error(F, &m);
        }
        let k = (h / dt).round();
        if k < 1.0 || (h - k * dt).abs() > 1e-6 * dt {
            let m = format!(
                "communicationStepSize h = {h} s is not an integer multiple of the plant's step_size = {dt} s"
            );
            return self.error(F, &m);
        }
        let Some((c, wind)) = self.closed_loop.as_mut() else {
            return self.fatal(F, "the closed loop is missing after initialisation");
        };
        for _ in 0..k as u64 {
            c.step();
        }
        self.steps += k as u64;
        self.outputs = outputs_of(c);
        let end = wind.duration_s;
        self.time = t + h;
        if !self.warned_wind_end && self.steps as f64 * dt > end * (1.0 + 1e-9) {
            self.warned_wind_end = true;
            let m = format!(
                "{F}: at t = {} s the wind field ({end} s long) has ended: the wind holds its last value (set wind_duration, or stopTime in fmi2SetupExperiment)",
                self.time
            );
            self.log(Status::Warning, "logStatusWarning", &m);
        }
        Status::Ok
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        if !self.allowed("fmi2GetRealStatus", fsm::GET_STATUS) {
            return Err(Status::Error);
        }
        Ok(self.time)
    }

    /// `fmi2GetFMUstate`.
    pub fn snapshot(&mut self) -> Result<PlantSnapshot, Status> {
        if !self.allowed("fmi2GetFMUstate", fsm::FMU_STATE) {
            return Err(Status::Error);
        }
        Ok(PlantSnapshot {
            state: self.state,
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            steps: self.steps,
            parameters: self.parameters,
            dynamics: self
                .closed_loop
                .as_ref()
                .filter(|_| {
                    self.state != State::Instantiated && self.state != State::InitializationMode
                })
                .map(|(c, _)| c.state()),
            warned_wind_end: self.warned_wind_end,
        })
    }

    /// `fmi2SetFMUstate`: regenerates the wind if the state's parameters differ from
    /// those of the current field.
    pub fn restore(&mut self, s: &PlantSnapshot) -> Status {
        const F: &str = "fmi2SetFMUstate";
        if !self.allowed(F, fsm::FMU_STATE) {
            return Status::Error;
        }
        self.parameters = s.parameters;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        if let Some(x) = &s.dynamics {
            if let Err(e) = self.build() {
                return self.error(F, &e.to_string());
            }
            let (c, _) = self.closed_loop.as_mut().expect("built");
            if let Err(e) = c.set_state(x) {
                return self.error(F, &e.to_string());
            }
            self.outputs = outputs_of(c);
        } else {
            self.outputs = Outputs::default();
            self.preview_stale = true;
        }
        self.state = s.state;
        self.time = s.time;
        self.steps = s.steps;
        self.warned_wind_end = s.warned_wind_end;
        self.log(
            Status::Ok,
            "logEvents",
            &format!("restored the state at t = {} s", s.time),
        );
        Status::Ok
    }

    /// `fmi2DeSerializeFMUstate`.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<PlantSnapshot, Status> {
        const F: &str = "fmi2DeSerializeFMUstate";
        if !self.allowed(F, fsm::FMU_STATE) {
            return Err(Status::Error);
        }
        snapshot::decode(bytes).map_err(|e| self.error(F, &e.to_string()))
    }
}
