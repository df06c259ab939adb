//! One instance of either model this library serves, chosen by the GUID given to
//! `fmi2Instantiate`: the estimator ([`Instance`], GUID of `variables.json`) and, with
//! the `plant` feature, the plant ([`PlantInstance`], GUID of `plant.json`). The
//! exported functions (`ffi`) hold a [`Component`] and forward every call to it; it
//! forwards to the model's safe instance. Without the `plant` feature the enum has one
//! variant and the estimator's library holds no simulator code.

use super::instance::{Instance, Logger, Status};
#[cfg(feature = "plant")]
use super::plant::instance::PlantInstance;
#[cfg(feature = "plant")]
use super::plant::snapshot::PlantSnapshot;
use super::plant::variables::PlantValue;
use super::snapshot::{encode, Snapshot};
use super::variables::Value;
use std::ffi::CString;
use std::path::PathBuf;

/// An instance of one of the models.
// Each lives in its own heap allocation (the `fmi2Component`), so the variants' sizes
// do not matter.
#[allow(clippy::large_enum_variant)]
pub enum Component {
    /// The wind-speed estimator.
    Estimator(Instance),
    /// The turbine simulator.
    #[cfg(feature = "plant")]
    Plant(PlantInstance),
}

/// A saved state of either model.
#[derive(Debug, Clone)]
// Each lives in its own heap allocation (the `fmi2FMUstate`).
#[allow(clippy::large_enum_variant)]
pub enum ComponentState {
    /// The estimator's.
    Estimator(Snapshot),
    /// The plant's.
    #[cfg(feature = "plant")]
    Plant(PlantSnapshot),
}

impl ComponentState {
    /// The serialised form.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            ComponentState::Estimator(s) => encode(s),
            #[cfg(feature = "plant")]
            ComponentState::Plant(s) => super::plant::snapshot::encode(s),
        }
    }
}

/// Run the same expression on whichever instance `c` holds.
macro_rules! each {
    ($c:expr, $i:ident => $body:expr) => {
        match $c {
            Component::Estimator($i) => $body,
            #[cfg(feature = "plant")]
            Component::Plant($i) => $body,
        }
    };
}

/// The GUIDs this library instantiates, for messages.
fn known_guids() -> String {
    let mut s = format!("`{}` (TowerWSE)", super::variables::GUID);
    if cfg!(feature = "plant") {
        s.push_str(&format!(
            ", `{}` ({})",
            super::plant::variables::GUID,
            super::plant::variables::MODEL_IDENTIFIER
        ));
    }
    s
}

impl Component {
    /// `fmi2Instantiate` after its pointer checks: the model of `guid`.
    pub fn instantiate(
        guid: Option<&str>,
        logger: Box<dyn Logger>,
        logging_on: bool,
        resources: Option<PathBuf>,
    ) -> Result<Component, (Box<dyn Logger>, String)> {
        match guid {
            Some(g) if g == super::variables::GUID => Instance::new(logger, logging_on, resources)
                .map(Component::Estimator)
                .map_err(|(l, e)| (l, e.to_string())),
            #[cfg(feature = "plant")]
            Some(g) if g == super::plant::variables::GUID => {
                PlantInstance::new(logger, logging_on, resources.as_deref())
                    .map(Component::Plant)
                    .map_err(|(l, e)| (l, e.to_string()))
            }
            other => {
                let m = format!(
                    "GUID `{}` is none of this library's: {}",
                    other.unwrap_or("(null)"),
                    known_guids()
                );
                Err((logger, m))
            }
        }
    }

    /// Current state.
    pub fn state(&self) -> super::fsm::State {
        each!(self, i => i.state())
    }

    /// Log through the master's logger.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        each!(self, i => i.log(status, category, message))
    }

    /// Log an error and enter the error state.
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        each!(self, i => i.error(function, message))
    }

    /// Log a fatal error and enter the fatal state.
    pub fn fatal(&mut self, function: &str, message: &str) -> Status {
        each!(self, i => i.fatal(function, message))
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        each!(self, i => i.set_debug_logging(on, categories))
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        match self {
            Component::Estimator(i) => {
                let _ = stop_time;
                i.setup_experiment(start_time)
            }
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.setup_experiment(start_time, stop_time),
        }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        each!(self, i => i.enter_initialization_mode())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Status {
        each!(self, i => i.exit_initialization_mode())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        each!(self, i => i.terminate())
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Status {
        each!(self, i => i.reset())
    }

    /// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean`.
    pub fn get<T: Value + PlantValue>(&mut self, vrs: &[u32], values: &mut [T::C]) -> Status {
        each!(self, i => i.get::<T>(vrs, values))
    }

    /// `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean`.
    pub fn set<T: Value + PlantValue>(&mut self, vrs: &[u32], values: &[T::C]) -> Status {
        each!(self, i => i.set::<T>(vrs, values))
    }

    /// `fmi2GetString`.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&CString, Status> {
        match self {
            Component::Estimator(i) => i.get_string(vrs),
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.get_string(vrs),
        }
    }

    /// `fmi2SetString`.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        match self {
            Component::Estimator(i) => i.set_string(vrs, values),
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.string_call("fmi2SetString", vrs),
        }
    }

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        each!(self, i => i.do_step(t, h))
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        each!(self, i => i.last_successful_time())
    }

    /// `fmi2GetFMUstate`.
    pub fn snapshot(&mut self) -> Result<ComponentState, Status> {
        match self {
            Component::Estimator(i) => i.snapshot().map(ComponentState::Estimator),
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.snapshot().map(ComponentState::Plant),
        }
    }

    /// `fmi2SetFMUstate`: a state of the other model is refused.
    pub fn restore(&mut self, s: &ComponentState) -> Status {
        match (self, s) {
            (Component::Estimator(i), ComponentState::Estimator(s)) => i.restore(s),
            #[cfg(feature = "plant")]
            (Component::Plant(i), ComponentState::Plant(s)) => i.restore(s),
            #[cfg(feature = "plant")]
            (c, _) => c.error(
                "fmi2SetFMUstate",
                "the FMUstate belongs to an instance of the other model of this library",
            ),
        }
    }

    /// `fmi2DeSerializeFMUstate`.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<ComponentState, Status> {
        match self {
            Component::Estimator(i) => i.deserialize(bytes).map(ComponentState::Estimator),
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.deserialize(bytes).map(ComponentState::Plant),
        }
    }
}
