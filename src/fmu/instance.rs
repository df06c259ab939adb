//! One FMU instance, in safe Rust: the FMI calls' semantics without the C ABI.
//!
//! Every method checks the state machine ([`super::fsm`]) first; a call in a state
//! where it is not allowed returns [`Status::Error`] and logs it. Any error moves the
//! instance to [`State::Error`], from which only `fmi2Reset` and `fmi2FreeInstance`
//! lead out: an error only escalates.
//!
//! The same instance serves the FMI 2.0 and the FMI 3.0 C ABI; its [`Api`] names the
//! functions and types in its messages.

use super::admission::{self, load, AdmissionError};
use super::api::{Api, FMI2};
use super::core::Core;
use super::fsm::{self, State};
use super::snapshot::Snapshot;
use super::variables::{
    self, slot, Causality, Kind, Repr, Settable, Table, Value, View, CATEGORIES,
};
use crate::calibration::{Calibration, ThrustMethod};
use crate::estimator::controller_signals::{
    SignalEstimator as WindSpeedEstimator, SignalOverrides as Overrides,
};
use crate::estimator::Measurements;
use crate::model::TowerSignal;
use std::ffi::CString;
use std::path::PathBuf;

pub use super::core::{Logger, Status};

/// Default value of the `calibration` parameter.
pub const DEFAULT_CALIBRATION: &str = "calibration.json";

/// One instance of the estimator FMU.
pub struct Instance {
    core: Core,
    resources: Option<PathBuf>,
    calibration_name: CString,
    calibration: Calibration,
    pub(super) overrides: Overrides,
    pub(super) estimator: WindSpeedEstimator,
    pub(super) inputs: Measurements,
    /// Bit i: the tower-signal input `TowerSignal::ALL[i]` was set since instantiation
    /// (or the last reset); bit [`GENERATOR_TORQUE_BIT`]: `generator_torque` was.
    inputs_set: u8,
    /// The warning about a needed input never set has been logged.
    warned_unset: bool,
    /// True once a held non-finite estimate has been logged.
    nonfinite_logged: bool,
}

/// The bit of `generator_torque` in the masks of inputs set and needed (after the
/// tower signals' bits).
const GENERATOR_TORQUE_BIT: u8 = 1 << TowerSignal::ALL.len();

/// Name of the generator-torque input.
const GENERATOR_TORQUE: &str = "generator_torque";

/// Bit mask of the inputs `estimator` reads: the tower signals of its model, and the
/// generator torque if it is `method` fused. Allocates nothing.
fn needed_inputs(estimator: &WindSpeedEstimator, method: ThrustMethod) -> u8 {
    let tower = estimator
        .signals()
        .iter()
        .filter_map(|s| TowerSignal::ALL.iter().position(|t| t == s))
        .fold(0, |m, i| m | (1 << i));
    if method == ThrustMethod::Fused {
        tower | GENERATOR_TORQUE_BIT
    } else {
        tower
    }
}

/// The value references of the tower-signal inputs, in the order of
/// [`TowerSignal::ALL`] (the bits of the masks; checked against the names in the tests).
const TOWER_INPUT_VRS: [u32; 3] = [
    variables::vr::TOWER_TOP_DEFLECTION,
    variables::vr::TOWER_TOP_ACCELERATION,
    variables::vr::TOWER_BASE_MOMENT,
];

/// The bits of the Real variables in the masks of inputs set and needed, by value
/// reference (0 for a variable the masks do not track).
const INPUT_BITS: [u8; 32] = {
    let mut bits = [0; 32];
    let mut i = 0;
    while i < TOWER_INPUT_VRS.len() {
        bits[TOWER_INPUT_VRS[i] as usize] = 1 << i;
        i += 1;
    }
    bits[variables::vr::GENERATOR_TORQUE as usize] = GENERATOR_TORQUE_BIT;
    bits
};

/// The bit of Real variable `vr` in the masks of inputs set and needed (0 if it is no
/// input the masks track).
#[inline]
fn input_bit(vr: u32) -> u8 {
    INPUT_BITS.get(vr as usize).copied().unwrap_or(0)
}

/// The input named by bit `i` of the masks.
fn input_name(i: usize) -> &'static str {
    TowerSignal::ALL
        .get(i)
        .map_or(GENERATOR_TORQUE, |s| s.fmu_input())
}

/// The variables of checked value references (see `Instance::lookup`).
fn resolve(vrs: &[u32], kind: Kind) -> impl Iterator<Item = &'static variables::Variable> + '_ {
    vrs.iter().filter_map(move |&r| variables::by_vr(r, kind))
}

impl Instance {
    /// Create an FMI 2.0 instance: load and check the default calibration from
    /// `resources`.
    pub fn new(
        logger: Box<dyn Logger>,
        logging_on: bool,
        resources: Option<PathBuf>,
    ) -> Result<Self, (Box<dyn Logger>, AdmissionError)> {
        Self::with_api(&FMI2, logger, logging_on, resources)
    }

    /// Create an instance served through `api`'s C ABI.
    pub fn with_api(
        api: &'static Api,
        logger: Box<dyn Logger>,
        logging_on: bool,
        resources: Option<PathBuf>,
    ) -> Result<Self, (Box<dyn Logger>, AdmissionError)> {
        let (calibration, estimator) = match admission::open(
            resources.as_deref(),
            DEFAULT_CALIBRATION,
            &Overrides::default(),
        ) {
            Ok(c) => c,
            Err(e) => return Err((logger, e)),
        };
        Ok(Instance {
            core: Core::new(api, logger, logging_on, CATEGORIES),
            resources,
            calibration_name: CString::new(DEFAULT_CALIBRATION).expect("no NUL"),
            calibration,
            overrides: Overrides::default(),
            estimator,
            inputs: Measurements::default(),
            inputs_set: 0,
            warned_unset: false,
            nonfinite_logged: false,
        })
    }

    /// The loaded calibration.
    pub fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// The machinery shared with the other models.
    #[inline]
    pub fn core(&mut self) -> &mut Core {
        &mut self.core
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.core.state
    }

    /// The FMI version this instance serves.
    pub fn api(&self) -> &'static Api {
        self.core.api()
    }

    /// The current simulation time [s].
    pub fn time(&self) -> f64 {
        self.core.time
    }

    /// Log a message if its category is enabled (errors always are).
    pub fn log(&self, status: Status, category: &str, message: &str) {
        self.core.log(status, category, message)
    }

    /// Log an error, enter the error state, return [`Status::Error`].
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        self.core.error(function, message)
    }

    /// `fmi2SetupExperiment`: the start time (the stop time does not matter).
    pub fn setup_experiment(&mut self, start_time: f64) -> Status {
        self.core.setup_experiment(start_time, None)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        self.core.enter_initialization_mode()
    }

    /// `fmi2ExitInitializationMode`: build the estimator with the parameters as set.
    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = self.core.api().exit_initialization_mode;
        if !self.core.allowed(f, fsm::EXIT_INITIALIZATION_MODE) {
            return Status::Error;
        }
        match admission::estimator(&self.calibration, &self.overrides) {
            Ok(e) => self.estimator = e,
            Err(e) => return self.error(f, &e.to_string()),
        }
        self.core.state = State::StepComplete;
        self.log(
            Status::Ok,
            "logEvents",
            &format!(
                "initialised: turbine {}, thrust estimator {}, Ts = {} s",
                self.calibration.turbine.name,
                self.method().name(),
                self.calibration.tower_model.sample_time_s
            ),
        );
        Status::Ok
    }

    /// `fmi2Reset`: back to the state right after instantiation, every variable at its
    /// default.
    pub fn reset(&mut self) -> Status {
        let f = self.core.api().reset;
        if !self.core.allowed(f, fsm::RESET) {
            return Status::Error;
        }
        if self.calibration_name.as_bytes() != DEFAULT_CALIBRATION.as_bytes() {
            match load(self.resources.as_deref(), DEFAULT_CALIBRATION) {
                Ok(c) => self.calibration = c,
                Err(e) => return self.error(f, &e.to_string()),
            }
            self.calibration_name = CString::new(DEFAULT_CALIBRATION).expect("no NUL");
        }
        self.overrides = Overrides::default();
        match admission::estimator(&self.calibration, &self.overrides) {
            Ok(e) => self.estimator = e,
            Err(e) => return self.error(f, &e.to_string()),
        }
        self.inputs = Measurements::default();
        self.inputs_set = 0;
        self.warned_unset = false;
        self.core.time = 0.0;
        self.nonfinite_logged = false;
        self.core.state = State::Instantiated;
        self.log(Status::Ok, "logEvents", "reset");
        Status::Ok
    }

    fn method(&self) -> ThrustMethod {
        self.overrides
            .method
            .unwrap_or(self.calibration.thrust_estimator.method)
    }

    /// Check that every value reference names a variable of `kind`, or log the bad one.
    /// Allocates nothing.
    fn lookup(&mut self, f: &str, vrs: &[u32], kind: Kind) -> bool {
        match vrs.iter().find(|&&r| variables::by_vr(r, kind).is_none()) {
            Some(&r) => {
                self.core.unknown_vr(f, kind, r);
                false
            }
            None => true,
        }
    }

    /// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean` with FMI 2.0's C types: see
    /// [`Instance::get_as`].
    pub fn get<T: Value>(&mut self, vrs: &[u32], values: &mut [T::C]) -> Status {
        self.get_as::<T, T::C>(vrs, values)
    }

    /// `fmi*Get<Type>` into the C type `C`: the generated tables of `variables.json`.
    /// Allocates nothing.
    pub fn get_as<T: Value, C: Repr<T>>(&mut self, vrs: &[u32], values: &mut [C]) -> Status {
        let f = self.core.api().getter(T::KIND);
        if !self.core.allowed(f, fsm::GET) {
            return Status::Error;
        }
        let view = View {
            inputs: &self.inputs,
            estimates: self.estimator.last(),
            overrides: &self.overrides,
            calibration: &self.calibration,
        };
        self.core.read::<T, C, Table>(f, &view, vrs, values)
    }

    /// `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean` with FMI 2.0's C types: see
    /// [`Instance::set_as`].
    pub fn set<T: Value>(&mut self, vrs: &[u32], values: &[T::C]) -> Status {
        self.set_as::<T, T::C>(vrs, values)
    }

    /// `fmi*Set<Type>` from the C type `C`: checks every value against its variable's
    /// causality and range before applying any. Allocates nothing unless it fails.
    pub fn set_as<T: Value, C: Repr<T>>(&mut self, vrs: &[u32], values: &[C]) -> Status {
        let f = self.core.api().setter(T::KIND);
        let mask = if T::KIND == Kind::Real {
            fsm::SET_REAL
        } else {
            fsm::SET_OTHER
        };
        if !self.core.allowed(f, mask) {
            return Status::Error;
        }
        // Every value is checked before any is applied, with one look-up in the generated
        // table a value; the reason for a refusal is worked out (and logged) only when
        // there is one. A non-finite value of an input is "no measurement this step" (a
        // dropped sample): accepted with a warning, and the estimator predicts across it.
        // (FMI 3.0's `time`, value reference 0, has no slot: it is refused.)
        let mut dropped = false;
        for (&r, &c) in vrs.iter().zip(values) {
            let settable = slot::<T, Table>(r).is_some_and(|s| {
                let input = s.var.causality == Causality::Input;
                (input || self.may_set(s.var))
                    && c.to_rust().is_some_and(|x| {
                        let no_sample = input && x.missing();
                        dropped |= no_sample;
                        no_sample || s.contains(x)
                    })
            });
            if !settable {
                return self.refuse_set::<T, C>(f, r, c);
            }
        }
        let method_before = self.overrides.method;
        let mut s = Settable {
            inputs: &mut self.inputs,
            overrides: &mut self.overrides,
        };
        let mut set_bits = 0;
        for (&r, &c) in vrs.iter().zip(values) {
            if let (Some(t), Some(x)) = (slot::<T, Table>(r), c.to_rust()) {
                if let Some(set) = t.set {
                    set(&mut s, x);
                }
            }
            if T::KIND == Kind::Real {
                set_bits |= input_bit(r);
            }
        }
        self.inputs_set |= set_bits;
        if self.overrides.method == Some(ThrustMethod::Fused) && self.calibration.fused.is_none() {
            self.overrides.method = method_before;
            return self.error(
                f,
                "`thrust_estimator` = 3 (fused): the loaded calibration has no `fused` section (calibrate with --thrust-estimator fused)",
            );
        }
        if dropped {
            return self.warn_dropped::<T, C>(f, vrs, values);
        }
        Status::Ok
    }

    /// Log which inputs of a `fmi*Set<Type>` call carried no measurement (a non-finite
    /// value) and return [`Status::Warning`] (the cold half of [`Instance::set_as`]).
    #[cold]
    #[inline(never)]
    fn warn_dropped<T: Value, C: Repr<T>>(&self, f: &str, vrs: &[u32], values: &[C]) -> Status {
        let names: Vec<String> = vrs
            .iter()
            .zip(values)
            .filter(|(_, c)| c.to_rust().is_some_and(|x| x.missing()))
            .filter_map(|(&r, c)| {
                variables::by_vr(r, T::KIND).map(|v| format!("`{}` = {c}", v.name))
            })
            .collect();
        let m = format!(
            "{f}: {} at t = {} s: no measurement this step (sensor dropout); the estimator predicts across it and flags `status`",
            names.join(", "),
            self.core.time
        );
        self.log(Status::Warning, "logStatusWarning", &m);
        Status::Warning
    }

    /// Log why `fmi*Set<Type>` refuses value `c` for value reference `r`, and enter the
    /// error state (the cold half of [`Instance::set_as`]'s checks).
    #[cold]
    #[inline(never)]
    fn refuse_set<T: Value, C: Repr<T>>(&mut self, f: &str, r: u32, c: C) -> Status {
        if self.core.is_time(r) {
            let m = format!(
                "value reference {r} is the independent variable `time`, which cannot be set"
            );
            return self.error(f, &m);
        }
        let Some(v) = variables::by_vr(r, T::KIND) else {
            return self.core.unknown_vr(f, T::KIND, r);
        };
        if !self.check_settable(f, v) {
            return Status::Error;
        }
        let Some(x) = c.to_rust() else {
            return self.error(f, &format!("`{}` = {c}: {}", v.name, v.range));
        };
        match T::check::<Table>(r, x) {
            Err(range) => self.error(f, &format!("`{}` = {x}: {range}", v.name)),
            // Not reached: `set_as` refuses only what one of the checks above refuses.
            Ok(()) => self.error(f, &format!("`{}` = {x}: refused", v.name)),
        }
    }

    /// `fmi2GetString` (`calibration`): the returned pointers stay valid until the
    /// parameter changes.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&CString, Status> {
        let f = self.core.api().getter(Kind::String);
        if !self.core.allowed(f, fsm::GET) || !self.lookup(f, vrs, Kind::String) {
            return Err(Status::Error);
        }
        Ok(&self.calibration_name)
    }

    /// True if variable `v` may be set now: an input, or a fixed parameter before
    /// initialisation ends.
    #[inline]
    fn may_set(&self, v: &variables::Variable) -> bool {
        match v.causality {
            Causality::Input => true,
            Causality::Parameter => self.core.state.is_in(fsm::SET_FIXED),
            _ => false,
        }
    }

    fn check_settable(&mut self, f: &str, v: &variables::Variable) -> bool {
        if self.may_set(v) {
            return true;
        }
        match v.causality {
            Causality::Parameter => {
                let m = format!(
                    "fixed parameter `{}` can only be set before {}",
                    v.name,
                    self.core.api().exit_initialization_mode
                );
                self.error(f, &m);
                false
            }
            _ => {
                self.error(f, &format!("`{}` is an output and cannot be set", v.name));
                false
            }
        }
    }

    /// `fmi2SetString` (`calibration`): loads and checks the named calibration at once.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        let f = self.core.api().setter(Kind::String);
        if !self.core.allowed(f, fsm::SET_OTHER) {
            return Status::Error;
        }
        if !self.lookup(f, vrs, Kind::String) {
            return Status::Error;
        }
        for (v, &s) in resolve(vrs, Kind::String).zip(values) {
            if !self.check_settable(f, v) {
                return Status::Error;
            }
            let (cal, estimator) =
                match admission::open(self.resources.as_deref(), s, &self.overrides) {
                    Ok(c) => c,
                    Err(e) => return self.error(f, &e.to_string()),
                };
            let Ok(name) = CString::new(s) else {
                return self.error(f, "the calibration name contains a NUL byte");
            };
            self.calibration = cal;
            self.calibration_name = name;
            self.estimator = estimator;
            self.log(
                Status::Ok,
                "logEvents",
                &format!("loaded calibration `{s}`"),
            );
        }
        Status::Ok
    }

    /// `fmi2DoStep`: `h / Ts` estimator steps with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let f = self.core.api().do_step;
        let ts = self.calibration.tower_model.sample_time_s;
        let k = match self.core.steps(
            t,
            h,
            ts,
            "the model's sample time Ts",
            " (the model is discrete; use h = k * Ts)",
        ) {
            Ok(k) => k,
            Err(s) => return s,
        };
        let missing = needed_inputs(&self.estimator, self.method()) & !self.inputs_set;
        if missing != 0 && !self.warned_unset {
            self.warned_unset = true;
            let names: Vec<&str> = (0..=TowerSignal::ALL.len())
                .filter(|i| missing & (1 << i) != 0)
                .map(input_name)
                .collect();
            let m = format!(
                "the calibration's estimator ({}) reads the input(s) {} but they were never set: `valid` stays false until they are",
                self.method().name(),
                names.join(", ")
            );
            self.log(Status::Warning, "logStatusWarning", &m);
        }
        self.estimator.set_inputs_missing(missing != 0);
        let mut status = Status::Ok;
        for i in 0..k {
            self.estimator.step(&self.inputs);
            if let Some(cause) = self.estimator.take_event() {
                status = Status::Warning;
                self.log_event(f, t + i as f64 * ts, cause);
            }
        }
        self.core.time = t + h;
        if !self.nonfinite_logged && self.estimator.held_nonfinite() > 0 {
            self.nonfinite_logged = true;
            let m = format!(
                "{f}: at t = {t} s an estimate was not finite (inputs: deflection {:?} m, rotor speed {:?} rad/s, pitch {:?} rad, air density {:?} kg/m3); outputs hold their last finite values and valid = false while this lasts (logged once)",
                self.inputs.tower_top_deflection_m,
                self.inputs.rotor_speed_rad_s,
                self.inputs.blade_pitch_rad,
                self.inputs.air_density_kg_m3
            );
            self.log(Status::Warning, "logStatusWarning", &m);
            status = Status::Warning;
        }
        status
    }

    /// Log a change of the consistency monitor's status: the input and its likely cause
    /// (the cold half of [`Instance::do_step`]).
    #[cold]
    #[inline(never)]
    fn log_event(&self, f: &str, t: f64, cause: crate::estimator::monitor::Cause) {
        if !self.core.enabled(Status::Warning, "logStatusWarning") {
            return;
        }
        let m = format!(
            "{f}: at t = {t} s: {} (status = {})",
            cause.message(),
            self.estimator.last().status
        );
        self.log(Status::Warning, "logStatusWarning", &m);
    }

    /// `fmi2GetFMUstate`.
    pub fn snapshot(&mut self) -> Result<Snapshot, Status> {
        let f = self.core.api().get_fmu_state;
        if !self.core.allowed_fmu_state(f) {
            return Err(Status::Error);
        }
        Ok(Snapshot {
            state: self.core.state,
            time: self.core.time,
            inputs: self.inputs,
            overrides: self.overrides,
            calibration: self.calibration_name.to_string_lossy().into_owned(),
            estimator: self.estimator.clone(),
        })
    }

    /// `fmi2SetFMUstate`.
    pub fn restore(&mut self, s: &Snapshot) -> Status {
        let f = self.core.api().set_fmu_state;
        if !self.core.allowed_fmu_state(f) {
            return Status::Error;
        }
        if s.calibration.as_bytes() != self.calibration_name.as_bytes() {
            match load(self.resources.as_deref(), &s.calibration) {
                Ok(c) => self.calibration = c,
                Err(e) => return self.error(f, &e.to_string()),
            }
            self.calibration_name =
                CString::new(s.calibration.clone()).expect("came from a CString");
        }
        self.inputs = s.inputs;
        self.overrides = s.overrides;
        self.estimator = s.estimator.clone();
        self.core.restored(s.state, s.time)
    }

    /// `fmi2DeSerializeFMUstate`: rebuild a snapshot from bytes.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot, Status> {
        let f = self.core.api().deserialize_fmu_state;
        if !self.core.allowed_fmu_state(f) {
            return Err(Status::Error);
        }
        let raw = match super::snapshot::decode(bytes) {
            Ok(r) => r,
            Err(e) => return Err(self.error(f, &e.to_string())),
        };
        let cal = if raw.calibration.as_bytes() == self.calibration_name.as_bytes() {
            self.calibration.clone()
        } else {
            load(self.resources.as_deref(), &raw.calibration)
                .map_err(|e| self.error(f, &e.to_string()))?
        };
        let mut est = admission::estimator(&cal, &raw.overrides)
            .map_err(|e| self.error(f, &e.to_string()))?;
        if !est.set_state(&raw.estimator_state) {
            return Err(self.error(f, "the serialised estimator state has the wrong length"));
        }
        Ok(Snapshot {
            state: raw.state,
            time: raw.time,
            inputs: raw.inputs,
            overrides: raw.overrides,
            calibration: raw.calibration,
            estimator: est,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tower_input_bits_follow_the_signals() {
        for (s, &r) in TowerSignal::ALL.iter().zip(&TOWER_INPUT_VRS) {
            let v = variables::by_vr(r, Kind::Real).expect("a Real variable");
            assert_eq!(v.name, s.fmu_input());
            assert_eq!(v.causality, Causality::Input);
        }
        let torque = variables::by_vr(variables::vr::GENERATOR_TORQUE, Kind::Real).unwrap();
        assert_eq!(torque.name, GENERATOR_TORQUE);
        assert_eq!(
            input_bit(variables::vr::GENERATOR_TORQUE),
            GENERATOR_TORQUE_BIT
        );
        assert_eq!(input_bit(variables::vr::ROTOR_SPEED), 0);
    }
}
