//! The FMI 2.0 C front: the exported `fmi2*` functions. Each converts its C types
//! (`fmi2Boolean` to `bool`, the status to `fmi2Status`, a defined stop time to an
//! `Option`) and calls the shared C boundary ([`crate::cabi`]), which checks the
//! pointers, catches panics and runs the safe [`crate::fmu::component::Component`].
//!
//! What is FMI 2.0's own lives here: the callback logger with its `"%s"` format, the
//! `fmuResourceLocation` URI, `fmi2SetupExperiment`, the `fmi2Get*Status` queries.
//! Signatures are checked against the official headers through `fmi-sys`'s generated
//! `fmi2*TYPE` function-pointer types (the `const` block at the end).

#![allow(non_snake_case)]

use crate::cabi::{self, c_str, guard, with};
use crate::fmu::api::FMI2;
use crate::fmu::core::{Logger, Status};
use crate::fmu::resource::resource_path;
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CString};

fn to_c(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

/// The master's logger callback, always called with the format `"%s"`.
struct CallbackLogger {
    callback: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
}

impl Logger for CallbackLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(cb) = self.callback else { return };
        let (cat, msg) = cabi::c_message(category, message);
        // SAFETY: the callback and its environment come from the master's
        // fmi2CallbackFunctions; the format "%s" consumes exactly the one C string given.
        unsafe {
            cb(
                self.env,
                self.name.as_ptr(),
                to_c(status),
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        };
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    guard(std::ptr::null_mut(), || {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, points to the master's callback table.
        let functions = unsafe { &*functions };
        // SAFETY: instanceName is null or NUL-terminated.
        let name = unsafe { c_str(instanceName) }.unwrap_or("");
        let logger = CallbackLogger {
            callback: functions.logger,
            env: functions.componentEnvironment,
            name: CString::new(name).unwrap_or_default(),
        };
        let fail = |logger: &dyn Logger, msg: &str| {
            let m = format!("fmi2Instantiate: {msg}");
            logger.log(Status::Error, "logStatusError", &m);
            std::ptr::null_mut()
        };
        if instanceName.is_null() || name.is_empty() {
            return fail(&logger, "instanceName is NULL or empty");
        }
        if fmuType != fmi2Type_fmi2CoSimulation {
            return fail(
                &logger,
                "this FMU supports co-simulation only (fmuType must be fmi2CoSimulation)",
            );
        }
        // SAFETY: null or NUL-terminated.
        let guid = unsafe { c_str(fmuGUID) };
        // SAFETY: null or NUL-terminated.
        let resources = match unsafe { c_str(fmuResourceLocation) } {
            None | Some("") => None,
            Some(uri) => match resource_path(uri) {
                Ok(p) => Some(p),
                Err(e) => return fail(&logger, &e.to_string()),
            },
        };
        cabi::instantiate(&FMI2, guid, Box::new(logger), loggingOn != 0, resources)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: null or a component from fmi2Instantiate (FMI contract).
    unsafe { cabi::free(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let f = FMI2.set_debug_logging;
    // SAFETY: forwarded under the FMI contract.
    to_c(unsafe { cabi::set_debug_logging(c, f, loggingOn != 0, nCategories, categories) })
}

#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let stop = (stopTimeDefined != 0).then_some(stopTime);
    to_c(with(c, FMI2.setup_experiment, |inst| {
        inst.setup_experiment(startTime, stop)
    }))
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    to_c(with(c, FMI2.enter_initialization_mode, |inst| {
        inst.enter_initialization_mode()
    }))
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    to_c(with(c, FMI2.exit_initialization_mode, |inst| {
        inst.exit_initialization_mode()
    }))
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    to_c(with(c, FMI2.terminate, |inst| inst.core().terminate()))
}

#[no_mangle]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    to_c(with(c, FMI2.reset, |inst| inst.reset()))
}

/// `fmi2Get<Type>` and `fmi2Set<Type>` of the scalar types.
macro_rules! scalar {
    ($get:ident, $set:ident, $t:ty, $c:ty) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $c,
        ) -> fmi2Status {
            let f = FMI2.getter(<$t as crate::fmu::variables::Value>::KIND);
            // SAFETY: vr and value hold nvr elements when non-null (FMI contract).
            to_c(unsafe { cabi::get::<$t, $c>(c, f, vr, nvr, value, nvr) })
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $c,
        ) -> fmi2Status {
            let f = FMI2.setter(<$t as crate::fmu::variables::Value>::KIND);
            // SAFETY: vr and value hold nvr elements when non-null (FMI contract).
            to_c(unsafe { cabi::set::<$t, $c>(c, f, vr, nvr, value, nvr) })
        }
    };
}

scalar!(fmi2GetReal, fmi2SetReal, f64, fmi2Real);
scalar!(fmi2GetInteger, fmi2SetInteger, i32, fmi2Integer);
scalar!(fmi2GetBoolean, fmi2SetBoolean, bool, fmi2Boolean);

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: vr and value hold nvr elements when non-null (FMI contract).
    to_c(unsafe { cabi::get_string(c, "fmi2GetString", vr, nvr, value, nvr) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: vr and value hold nvr elements when non-null (FMI contract).
    to_c(unsafe { cabi::set_string(c, "fmi2SetString", vr, nvr, value, nvr) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: FMUstate is null or the master's slot (FMI contract).
    to_c(unsafe { cabi::get_state(c, "fmi2GetFMUstate", FMUstate) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMUstate is null or a state of this FMU (FMI contract).
    to_c(unsafe { cabi::set_state(c, "fmi2SetFMUstate", FMUstate) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: FMUstate is null or the master's slot (FMI contract).
    to_c(unsafe { cabi::free_state(c, "fmi2FreeFMUstate", FMUstate) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: a state of this FMU and an out pointer, each null or valid (FMI contract).
    to_c(unsafe { cabi::serialized_size(c, "fmi2SerializedFMUstateSize", FMUstate, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let f = "fmi2SerializeFMUstate";
    // SAFETY: serializedState holds size bytes when non-null (FMI contract).
    to_c(unsafe { cabi::serialize(c, f, FMUstate, serializedState.cast(), size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = FMI2.deserialize_fmu_state;
    // SAFETY: serializedState holds size bytes when non-null (FMI contract).
    to_c(unsafe { cabi::deserialize(c, f, serializedState.cast(), size, FMUstate) })
}

#[no_mangle]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let why = "not provided (providesDirectionalDerivative = false)";
    to_c(cabi::unsupported(c, "fmi2GetDirectionalDerivative", why))
}

#[no_mangle]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    let why = "not supported (canInterpolateInputs = false)";
    to_c(cabi::unsupported(c, "fmi2SetRealInputDerivatives", why))
}

#[no_mangle]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    let why = "not supported (maxOutputDerivativeOrder = 0)";
    to_c(cabi::unsupported(c, "fmi2GetRealOutputDerivatives", why))
}

#[no_mangle]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    to_c(with(c, FMI2.do_step, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    }))
}

#[no_mangle]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    let why = "no step is pending: fmi2DoStep always completes synchronously";
    to_c(cabi::unsupported(c, "fmi2CancelStep", why))
}

/// Status queries other than the last successful time: nothing is ever pending.
fn no_status(c: fmi2Component, f: &'static str) -> fmi2Status {
    let s = with(c, f, |inst| {
        let m = format!("{f}: no asynchronous step is pending");
        inst.core().log(Status::Discard, "logStatusDiscard", &m);
        Status::Discard
    });
    to_c(s.max(Status::Discard))
}

#[no_mangle]
pub extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    no_status(c, "fmi2GetStatus")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    if s != fmi2StatusKind_fmi2LastSuccessfulTime {
        return no_status(c, F);
    }
    to_c(with(c, F, |inst| {
        match inst.core().last_successful_time() {
            // SAFETY: value is null or valid (FMI contract).
            Ok(t) => unsafe { cabi::put(inst, F, "value", value, t) },
            Err(s) => s,
        }
    }))
}

#[no_mangle]
pub extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    no_status(c, "fmi2GetIntegerStatus")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    if s != fmi2StatusKind_fmi2Terminated {
        return no_status(c, F);
    }
    // The slave never asks to terminate.
    // SAFETY: value is null or valid (FMI contract).
    to_c(with(c, F, |inst| unsafe {
        cabi::put(inst, F, "value", value, 0)
    }))
}

#[no_mangle]
pub extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    no_status(c, "fmi2GetStringStatus")
}

// The exported signatures, checked against the official FMI 2.0 headers.
const _: () = {
    let _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
    let _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
    let _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
    let _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
    let _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
    let _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
    let _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
    let _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
    let _: fmi2TerminateTYPE = Some(fmi2Terminate);
    let _: fmi2ResetTYPE = Some(fmi2Reset);
    let _: fmi2GetRealTYPE = Some(fmi2GetReal);
    let _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
    let _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
    let _: fmi2GetStringTYPE = Some(fmi2GetString);
    let _: fmi2SetRealTYPE = Some(fmi2SetReal);
    let _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
    let _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
    let _: fmi2SetStringTYPE = Some(fmi2SetString);
    let _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
    let _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
    let _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
    let _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
    let _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
    let _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
    let _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
    let _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
    let _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
    let _: fmi2DoStepTYPE = Some(fmi2DoStep);
    let _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
    let _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
    let _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
    let _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
    let _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
    let _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
};
