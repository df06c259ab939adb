//! The FMI 2.0 co-simulation state machine, as bit masks of the states in which each
//! function may be called (after Reference-FMUs' `MASK_fmi2*`).

/// States of a co-simulation slave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 1 << 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1 << 1,
    /// Ready for `fmi2DoStep`.
    StepComplete = 1 << 2,
    /// A step failed (not used: every step either completes or errs).
    StepFailed = 1 << 3,
    /// After `fmi2Terminate`.
    Terminated = 1 << 4,
    /// After a call returned `fmi2Error`; only `fmi2Reset` and `fmi2FreeInstance` lead out.
    Error = 1 << 5,
    /// After a call returned `fmi2Fatal`; only `fmi2FreeInstance` is allowed.
    Fatal = 1 << 6,
}

impl State {
    /// True if this state is in `mask`.
    pub fn is_in(self, mask: u32) -> bool {
        mask & self as u32 != 0
    }

    /// Decode from the serialised form.
    pub fn from_u32(v: u32) -> Option<State> {
        use State::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
            Fatal,
        ]
        .into_iter()
        .find(|s| *s as u32 == v)
    }
}

use State::*;
const I: u32 = Instantiated as u32;
const IM: u32 = InitializationMode as u32;
const SC: u32 = StepComplete as u32;
const SF: u32 = StepFailed as u32;
const T: u32 = Terminated as u32;
const E: u32 = Error as u32;

/// `fmi2SetDebugLogging`.
pub const SET_DEBUG_LOGGING: u32 = I | IM | SC | SF | T | E;
/// `fmi2SetupExperiment`.
pub const SETUP_EXPERIMENT: u32 = I;
/// `fmi2EnterInitializationMode`.
pub const ENTER_INITIALIZATION_MODE: u32 = I;
/// `fmi2ExitInitializationMode`.
pub const EXIT_INITIALIZATION_MODE: u32 = IM;
/// `fmi2Terminate`.
pub const TERMINATE: u32 = SC | SF;
/// `fmi2Reset`.
pub const RESET: u32 = I | IM | SC | SF | T | E;
/// `fmi2Get*`.
pub const GET: u32 = IM | SC | SF | T | E;
/// `fmi2SetReal` (inputs; fixed parameters only in `I | IM`).
pub const SET_REAL: u32 = I | IM | SC;
/// `fmi2SetInteger`, `fmi2SetBoolean`, `fmi2SetString`.
pub const SET_OTHER: u32 = I | IM | SC;
/// Fixed parameters may only be set in these states.
pub const SET_FIXED: u32 = I | IM;
/// `fmi2GetFMUstate`, `fmi2SetFMUstate`, `fmi2FreeFMUstate`, serialisation.
pub const FMU_STATE: u32 = I | IM | SC | SF | T | E;
/// `fmi2DoStep`.
pub const DO_STEP: u32 = SC;
/// `fmi2Get*Status`.
pub const GET_STATUS: u32 = SC | SF | T;
