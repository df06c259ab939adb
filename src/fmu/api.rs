//! The FMI version an instance serves: the names of its functions, types and states in
//! log messages.
//!
//! An [`Instance`](super::instance::Instance) has the same semantics behind the FMI 2.0
//! ABI (`fmi2::ffi`) and the FMI 3.0 ABI (`fmi3::ffi`); only the words of its messages
//! differ (`fmi2DoStep` or `fmi3DoStep`, `Real` or `Float64`, `StepComplete` or
//! `StepMode`), and they come from here.

use super::fsm::State;
use super::variables::Kind;

/// The names one FMI version uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Api {
    /// `fmiVersion` of the model description (`2.0`, `3.0`).
    pub version: &'static str,
    /// The instantiation function.
    pub instantiate: &'static str,
    /// `fmi*SetDebugLogging`.
    pub set_debug_logging: &'static str,
    /// The function that sets the start time (`fmi2SetupExperiment`,
    /// `fmi3EnterInitializationMode`).
    pub setup_experiment: &'static str,
    /// `fmi*EnterInitializationMode`.
    pub enter_initialization_mode: &'static str,
    /// `fmi*ExitInitializationMode`.
    pub exit_initialization_mode: &'static str,
    /// `fmi*Terminate`.
    pub terminate: &'static str,
    /// `fmi*Reset`.
    pub reset: &'static str,
    /// `fmi*DoStep`.
    pub do_step: &'static str,
    /// The function that reports the last successful time (`fmi2GetRealStatus`,
    /// `fmi3DoStep`'s `lastSuccessfulTime`).
    pub last_successful_time: &'static str,
    /// `fmi*GetFMUstate`.
    pub get_fmu_state: &'static str,
    /// `fmi*SetFMUstate`.
    pub set_fmu_state: &'static str,
    /// `fmi*DeSerializeFMUstate`.
    pub deserialize_fmu_state: &'static str,
    /// Getters of Real, Integer, Boolean, String variables (in [`Kind`]'s order).
    getters: [&'static str; 4],
    /// Setters, in [`Kind`]'s order.
    setters: [&'static str; 4],
    /// The model description's type names, in [`Kind`]'s order.
    types: [&'static str; 4],
    /// The name of [`State::StepComplete`].
    step_state: &'static str,
    /// The name of a saved state in messages (`FMUstate`, `FMUState`).
    pub fmu_state: &'static str,
    /// The name of the value-reference array of the getters and setters.
    pub value_references: &'static str,
    /// The name of the value array of the getters and setters.
    pub values: &'static str,
    /// The name of the model description's GUID at instantiation.
    pub token: &'static str,
    /// True if the model description declares the independent variable `time`
    /// ([`super::variables::TIME_VR`]), which the Real getter reads.
    pub independent_time: bool,
}

/// FMI 2.0.
pub const FMI2: Api = Api {
    version: "2.0",
    instantiate: "fmi2Instantiate",
    set_debug_logging: "fmi2SetDebugLogging",
    setup_experiment: "fmi2SetupExperiment",
    enter_initialization_mode: "fmi2EnterInitializationMode",
    exit_initialization_mode: "fmi2ExitInitializationMode",
    terminate: "fmi2Terminate",
    reset: "fmi2Reset",
    do_step: "fmi2DoStep",
    last_successful_time: "fmi2GetRealStatus",
    get_fmu_state: "fmi2GetFMUstate",
    set_fmu_state: "fmi2SetFMUstate",
    deserialize_fmu_state: "fmi2DeSerializeFMUstate",
    getters: [
        "fmi2GetReal",
        "fmi2GetInteger",
        "fmi2GetBoolean",
        "fmi2GetString",
    ],
    setters: [
        "fmi2SetReal",
        "fmi2SetInteger",
        "fmi2SetBoolean",
        "fmi2SetString",
    ],
    types: ["Real", "Integer", "Boolean", "String"],
    step_state: "StepComplete",
    fmu_state: "FMUstate",
    value_references: "vr",
    values: "value",
    token: "GUID",
    independent_time: false,
};

/// FMI 3.0 (co-simulation). Enumerations are read and written as `Int64`.
pub const FMI3: Api = Api {
    version: "3.0",
    instantiate: "fmi3InstantiateCoSimulation",
    set_debug_logging: "fmi3SetDebugLogging",
    setup_experiment: "fmi3EnterInitializationMode",
    enter_initialization_mode: "fmi3EnterInitializationMode",
    exit_initialization_mode: "fmi3ExitInitializationMode",
    terminate: "fmi3Terminate",
    reset: "fmi3Reset",
    do_step: "fmi3DoStep",
    last_successful_time: "fmi3DoStep",
    get_fmu_state: "fmi3GetFMUState",
    set_fmu_state: "fmi3SetFMUState",
    deserialize_fmu_state: "fmi3DeserializeFMUState",
    getters: [
        "fmi3GetFloat64",
        "fmi3GetInt64",
        "fmi3GetBoolean",
        "fmi3GetString",
    ],
    setters: [
        "fmi3SetFloat64",
        "fmi3SetInt64",
        "fmi3SetBoolean",
        "fmi3SetString",
    ],
    types: ["Float64", "Int64", "Boolean", "String"],
    step_state: "StepMode",
    fmu_state: "FMUState",
    value_references: "valueReferences",
    values: "values",
    token: "instantiationToken",
    independent_time: true,
};

fn at(k: Kind) -> usize {
    match k {
        Kind::Real => 0,
        Kind::Integer => 1,
        Kind::Boolean => 2,
        Kind::String => 3,
    }
}

impl Api {
    /// The getter of variables of `kind`.
    pub fn getter(&self, kind: Kind) -> &'static str {
        self.getters[at(kind)]
    }

    /// The setter of variables of `kind`.
    pub fn setter(&self, kind: Kind) -> &'static str {
        self.setters[at(kind)]
    }

    /// The type name of `kind` in this version (the C API's: `Int64` for enumerations in
    /// FMI 3.0).
    pub fn type_name(&self, kind: Kind) -> &'static str {
        self.types[at(kind)]
    }

    /// The name of a state in this version's state machine.
    pub fn state_name(&self, s: State) -> &'static str {
        match s {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => self.step_state,
            State::StepFailed => "StepFailed",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_version() {
        for (api, p) in [(&FMI2, "fmi2"), (&FMI3, "fmi3")] {
            for k in [Kind::Real, Kind::Integer, Kind::Boolean, Kind::String] {
                assert!(api.getter(k).starts_with(&format!("{p}Get")));
                assert!(api.setter(k).starts_with(&format!("{p}Set")));
                assert!(api.getter(k).ends_with(api.type_name(k)));
            }
            assert!(api.do_step.starts_with(p) && api.reset.starts_with(p));
        }
        assert_eq!(FMI2.state_name(State::StepComplete), "StepComplete");
        assert_eq!(FMI3.state_name(State::StepComplete), "StepMode");
    }
}
