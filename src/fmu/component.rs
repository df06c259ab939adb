//! One instance of either model this library serves, chosen by the GUID given to
//! `fmi2Instantiate`: the estimator ([`Instance`], GUID of `variables.json`) and, with
//! the `plant` feature, the plant ([`PlantInstance`], GUID of `plant.json`). The
//! exported functions (`ffi`) hold a [`Component`] and forward every call to it; it
//! forwards to the model's safe instance. Without the `plant` feature the enum has one
//! variant and the estimator's library holds no simulator code.

use super::api::Api;
use super::core::Core;
use super::instance::{Instance, Logger, Status};
#[cfg(feature = "plant")]
use super::plant::instance::PlantInstance;
#[cfg(feature = "plant")]
use super::plant::snapshot::PlantSnapshot;
use super::snapshot::{encode, Snapshot};
use super::variables::{Repr, Value};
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
    /// `fmi2Instantiate`, `fmi3InstantiateCoSimulation` after their pointer checks: the
    /// model of `guid`, served through `api`'s C ABI.
    pub fn instantiate(
        api: &'static Api,
        guid: Option<&str>,
        logger: Box<dyn Logger>,
        logging_on: bool,
        resources: Option<PathBuf>,
    ) -> Result<Component, (Box<dyn Logger>, String)> {
        match guid {
            Some(g) if g == super::variables::GUID => {
                Instance::with_api(api, logger, logging_on, resources)
                    .map(Component::Estimator)
                    .map_err(|(l, e)| (l, e.to_string()))
            }
            #[cfg(feature = "plant")]
            Some(g) if g == super::plant::variables::GUID => {
                PlantInstance::new(api, logger, logging_on, resources.as_deref())
                    .map(Component::Plant)
                    .map_err(|(l, e)| (l, e.to_string()))
            }
            other => {
                let m = format!(
                    "{} `{}` is none of this library's: {}",
                    api.token,
                    other.unwrap_or("(null)"),
                    known_guids()
                );
                Err((logger, m))
            }
        }
    }

    /// The machinery all models share: state, time, logging, errors.
    #[inline]
    pub fn core(&mut self) -> &mut Core {
        each!(self, i => i.core())
    }

    /// `fmi2SetupExperiment` (FMI 3.0: the start and stop time of
    /// `fmi3EnterInitializationMode`).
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

    /// `fmi*EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        each!(self, i => i.enter_initialization_mode())
    }

    /// `fmi*ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Status {
        each!(self, i => i.exit_initialization_mode())
    }

    /// `fmi*Reset`.
    pub fn reset(&mut self) -> Status {
        each!(self, i => i.reset())
    }

    /// `fmi2GetReal`, `fmi3GetFloat64`, ...: values of type `T` as the C type `C`.
    #[inline]
    pub fn get<T: Value, C: Repr<T>>(&mut self, vrs: &[u32], values: &mut [C]) -> Status {
        each!(self, i => i.get_as::<T, C>(vrs, values))
    }

    /// `fmi2SetReal`, `fmi3SetFloat64`, ...: values of type `T` from the C type `C`.
    #[inline]
    pub fn set<T: Value, C: Repr<T>>(&mut self, vrs: &[u32], values: &[C]) -> Status {
        each!(self, i => i.set_as::<T, C>(vrs, values))
    }

    /// `fmi*GetString`.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&CString, Status> {
        each!(self, i => i.get_string(vrs))
    }

    /// `fmi*SetString`.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        match self {
            Component::Estimator(i) => i.set_string(vrs, values),
            #[cfg(feature = "plant")]
            Component::Plant(i) => {
                let f = i.core().api().setter(super::variables::Kind::String);
                i.string_call(f, vrs)
            }
        }
    }

    /// `fmi*DoStep`.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        each!(self, i => i.do_step(t, h))
    }

    /// `fmi*GetFMUstate`.
    pub fn snapshot(&mut self) -> Result<ComponentState, Status> {
        match self {
            Component::Estimator(i) => i.snapshot().map(ComponentState::Estimator),
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.snapshot().map(ComponentState::Plant),
        }
    }

    /// `fmi*SetFMUstate`: a state of the other model is refused.
    pub fn restore(&mut self, s: &ComponentState) -> Status {
        match (self, s) {
            (Component::Estimator(i), ComponentState::Estimator(s)) => i.restore(s),
            #[cfg(feature = "plant")]
            (Component::Plant(i), ComponentState::Plant(s)) => i.restore(s),
            #[cfg(feature = "plant")]
            (c, _) => {
                let core = c.core();
                let f = core.api().set_fmu_state;
                core.error(
                    f,
                    "the FMUstate belongs to an instance of the other model of this library",
                )
            }
        }
    }

    /// `fmi*DeSerializeFMUstate`.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<ComponentState, Status> {
        match self {
            Component::Estimator(i) => i.deserialize(bytes).map(ComponentState::Estimator),
            #[cfg(feature = "plant")]
            Component::Plant(i) => i.deserialize(bytes).map(ComponentState::Plant),
        }
    }
}
