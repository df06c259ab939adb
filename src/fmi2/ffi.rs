//! The FMI 2.0 C ABI: thin `extern "C"` shims over [`Component`], which forwards to the
//! model the instance was made for (the estimator, or with the `plant` feature the plant).
//!
//! With `fmi3::ffi` (and the controller loader `sim::discon`), this file holds the crate's
//! `unsafe` code. Every export
//! - catches panics (`catch_unwind`): a caught panic returns `fmi2Fatal` and never
//!   unwinds into the host;
//! - checks its pointers: a null instance or a null array with a nonzero length
//!   returns `fmi2Error`;
//! - forwards to the safe [`Component`] method of the same name.
//!
//! Signatures are checked against the official headers through `fmi-sys`'s generated
//! `fmi2*TYPE` function-pointer types (see the `const` block at the end).
//!
//! The pointer helpers ([`slice`], [`slice_mut`], [`c_str`]) serve `fmi3::ffi` too.

#![allow(non_snake_case)]

use crate::fmu::api::FMI2;
use crate::fmu::component::{Component, ComponentState};
use crate::fmu::instance::{Instance, Logger, Status};
use crate::fmu::plant::variables::PlantValue;
use crate::fmu::resource::resource_path;
use crate::fmu::variables::Value;
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;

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
        let cat = CString::new(category.replace('\0', " ")).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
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

pub(crate) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Run `body` on the instance behind `c`, catching panics.
#[inline]
fn with_instance(
    c: fmi2Component,
    f: &str,
    body: impl FnOnce(&mut Component) -> Status,
) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component was returned by fmi2Instantiate and, by the FMI
    // contract, not yet freed; the master does not call one instance concurrently.
    let inst = unsafe { &mut *(c as *mut Component) };
    if inst.state() == crate::fmu::fsm::State::Fatal {
        return FATAL;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(s) => to_c(s),
        Err(p) => {
            let msg = format!("internal error (panic): {}", panic_message(p.as_ref()));
            let _ = catch_unwind(AssertUnwindSafe(|| inst.fatal(f, &msg)));
            FATAL
        }
    }
}

/// What the pointer helpers report a bad pointer to: an instance of either FMI version.
pub(crate) trait Reports {
    /// Log an error and enter the error state.
    fn report(&mut self, function: &str, message: &str) -> Status;
}

impl Reports for Instance {
    fn report(&mut self, function: &str, message: &str) -> Status {
        self.error(function, message)
    }
}

impl Reports for Component {
    fn report(&mut self, function: &str, message: &str) -> Status {
        self.error(function, message)
    }
}

/// Log a null array of nonzero length (the cold half of [`slice`] and [`slice_mut`]).
#[cold]
#[inline(never)]
fn null_array(inst: &mut impl Reports, f: &str, what: &str, n: usize) {
    inst.report(f, &format!("{what} is NULL but its length is {n}"));
}

/// Borrow a C array, or `None` (after logging) if it is null with a nonzero length.
///
/// # Safety
/// `ptr` must point to `n` valid elements when non-null.
#[inline]
pub(crate) unsafe fn slice<'a, T>(
    inst: &mut impl Reports,
    f: &str,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if ptr.is_null() {
        null_array(inst, f, what, n);
        return None;
    }
    // SAFETY: the caller guarantees n valid elements at a non-null ptr.
    Some(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable variant of [`slice`].
///
/// # Safety
/// `ptr` must point to `n` writable elements when non-null.
#[inline]
pub(crate) unsafe fn slice_mut<'a, T>(
    inst: &mut impl Reports,
    f: &str,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if ptr.is_null() {
        null_array(inst, f, what, n);
        return None;
    }
    // SAFETY: the caller guarantees n writable elements at a non-null ptr.
    Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// # Safety
/// `s` is null or a NUL-terminated string.
pub(crate) unsafe fn c_str<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-null, NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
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
    catch_unwind(AssertUnwindSafe(|| {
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
            logger.log(
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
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
        match Component::instantiate(guid, Box::new(logger), loggingOn != 0, resources) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
            Err((logger, e)) => fail(logger.as_ref(), &e),
        }
    }))
    .unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in fmi2Instantiate; freed exactly once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2SetDebugLogging", |inst| {
        const F: &str = "fmi2SetDebugLogging";
        // SAFETY: categories holds nCategories strings when non-null.
        let Some(raw) = (unsafe { slice(inst, F, "categories", categories, nCategories) }) else {
            return Status::Error;
        };
        let mut cats = Vec::with_capacity(raw.len());
        for &p in raw {
            // SAFETY: each entry is null or NUL-terminated.
            match unsafe { c_str(p) } {
                Some(s) => cats.push(s),
                None => return inst.error(F, "a category is NULL or not UTF-8"),
            }
        }
        inst.set_debug_logging(loggingOn != 0, &cats)
    })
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
    with_instance(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterInitializationMode", |inst| {
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2ExitInitializationMode", |inst| {
        inst.exit_initialization_mode()
    })
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |inst| inst.terminate())
}

#[no_mangle]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |inst| inst.reset())
}

/// The one getter behind `fmi2GetReal`, `fmi2GetInteger` and `fmi2GetBoolean`.
///
/// # Safety
/// `vr` and `value` hold `nvr` elements when non-null (FMI contract).
unsafe fn get<T: Value + PlantValue>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> fmi2Status {
    let f = FMI2.getter(T::KIND);
    with_instance(c, f, |inst| {
        // SAFETY: vr and value hold nvr elements when non-null (FMI contract).
        let (Some(vr), Some(value)) = (unsafe { slice(inst, f, "vr", vr, nvr) }, unsafe {
            slice_mut(inst, f, "value", value, nvr)
        }) else {
            return Status::Error;
        };
        inst.get::<T>(vr, value)
    })
}

/// The one setter behind `fmi2SetReal`, `fmi2SetInteger` and `fmi2SetBoolean`.
///
/// # Safety
/// `vr` and `value` hold `nvr` elements when non-null (FMI contract).
unsafe fn set<T: Value + PlantValue>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T::C,
) -> fmi2Status {
    let f = FMI2.setter(T::KIND);
    with_instance(c, f, |inst| {
        // SAFETY: vr and value hold nvr elements when non-null (FMI contract).
        let (Some(vr), Some(value)) = (unsafe { slice(inst, f, "vr", vr, nvr) }, unsafe {
            slice(inst, f, "value", value, nvr)
        }) else {
            return Status::Error;
        };
        inst.set::<T>(vr, value)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded under the same contract.
    unsafe { get::<f64>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded under the same contract.
    unsafe { get::<i32>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded under the same contract.
    unsafe { get::<bool>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2GetString", |inst| {
        const F: &str = "fmi2GetString";
        // SAFETY: vr and value hold nvr elements when non-null.
        let (Some(vr), Some(value)) = (unsafe { slice(inst, F, "vr", vr, nvr) }, unsafe {
            slice_mut(inst, F, "value", value, nvr)
        }) else {
            return Status::Error;
        };
        match inst.get_string(vr) {
            Ok(s) => {
                let p = s.as_ptr();
                value.iter_mut().for_each(|v| *v = p);
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded under the same contract.
    unsafe { set::<f64>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded under the same contract.
    unsafe { set::<i32>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded under the same contract.
    unsafe { set::<bool>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2SetString", |inst| {
        const F: &str = "fmi2SetString";
        // SAFETY: vr and value hold nvr elements when non-null.
        let (Some(vr), Some(raw)) = (unsafe { slice(inst, F, "vr", vr, nvr) }, unsafe {
            slice(inst, F, "value", value, nvr)
        }) else {
            return Status::Error;
        };
        let mut vals = Vec::with_capacity(raw.len());
        for &p in raw {
            // SAFETY: each entry is null or NUL-terminated.
            match unsafe { c_str(p) } {
                Some(s) => vals.push(s),
                None => return inst.error(F, "a value is NULL or not UTF-8"),
            }
        }
        inst.set_string(vr, &vals)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, "fmi2GetFMUstate", |inst| {
        if FMUstate.is_null() {
            return inst.error("fmi2GetFMUstate", "FMUstate is NULL");
        }
        let snap = match inst.snapshot() {
            Ok(s) => s,
            Err(s) => return s,
        };
        // SAFETY: FMUstate is a valid pointer to the master's slot.
        let slot = unsafe { &mut *FMUstate };
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
        } else {
            // SAFETY: a non-null slot holds a state this FMU returned earlier.
            unsafe { *(*slot as *mut ComponentState) = snap };
        }
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    with_instance(c, "fmi2SetFMUstate", |inst| {
        if FMUstate.is_null() {
            return inst.error("fmi2SetFMUstate", "FMUstate is NULL");
        }
        // SAFETY: a non-null state was returned by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
        let snap = unsafe { &*(FMUstate as *const ComponentState) };
        inst.restore(snap)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, "fmi2FreeFMUstate", |_inst| {
        if FMUstate.is_null() {
            return Status::Ok;
        }
        // SAFETY: a valid pointer to the master's slot.
        let slot = unsafe { &mut *FMUstate };
        if !slot.is_null() {
            // SAFETY: the slot holds a Box<ComponentState> made by this FMU; freed once.
            drop(unsafe { Box::from_raw(*slot as *mut ComponentState) });
            *slot = std::ptr::null_mut();
        }
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance(c, "fmi2SerializedFMUstateSize", |inst| {
        if FMUstate.is_null() || size.is_null() {
            return inst.error("fmi2SerializedFMUstateSize", "FMUstate or size is NULL");
        }
        // SAFETY: a state made by this FMU, and a valid out pointer.
        unsafe { *size = (*(FMUstate as *const ComponentState)).encode().len() };
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance(c, "fmi2SerializeFMUstate", |inst| {
        const F: &str = "fmi2SerializeFMUstate";
        if FMUstate.is_null() {
            return inst.error(F, "FMUstate is NULL");
        }
        // SAFETY: a state made by this FMU.
        let bytes = unsafe { &*(FMUstate as *const ComponentState) }.encode();
        if size < bytes.len() {
            return inst.error(
                F,
                &format!(
                    "buffer of {size} bytes is smaller than the {} needed",
                    bytes.len()
                ),
            );
        }
        // SAFETY: serializedState holds size >= bytes.len() writable bytes.
        let Some(out) = (unsafe {
            slice_mut(
                inst,
                F,
                "serializedState",
                serializedState.cast::<u8>(),
                size,
            )
        }) else {
            return Status::Error;
        };
        out[..bytes.len()].copy_from_slice(&bytes);
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, "fmi2DeSerializeFMUstate", |inst| {
        const F: &str = "fmi2DeSerializeFMUstate";
        if FMUstate.is_null() {
            return inst.error(F, "FMUstate is NULL");
        }
        // SAFETY: serializedState holds size bytes when non-null.
        let Some(bytes) = (unsafe {
            slice(
                inst,
                F,
                "serializedState",
                serializedState.cast::<u8>(),
                size,
            )
        }) else {
            return Status::Error;
        };
        let snap = match inst.deserialize(bytes) {
            Ok(s) => s,
            Err(s) => return s,
        };
        // SAFETY: a valid pointer to the master's slot.
        let slot = unsafe { &mut *FMUstate };
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
        } else {
            // SAFETY: a non-null slot holds a state this FMU returned earlier.
            unsafe { *(*slot as *mut ComponentState) = snap };
        }
        Status::Ok
    })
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
    with_instance(c, "fmi2GetDirectionalDerivative", |inst| {
        inst.error(
            "fmi2GetDirectionalDerivative",
            "not provided (providesDirectionalDerivative = false)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2SetRealInputDerivatives", |inst| {
        inst.error(
            "fmi2SetRealInputDerivatives",
            "not supported (canInterpolateInputs = false)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2GetRealOutputDerivatives", |inst| {
        inst.error(
            "fmi2GetRealOutputDerivatives",
            "not supported (maxOutputDerivativeOrder = 0)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2DoStep", |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[no_mangle]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2CancelStep", |inst| {
        inst.error(
            "fmi2CancelStep",
            "no step is pending: fmi2DoStep always completes synchronously",
        )
    })
}

/// Status queries other than the last successful time: nothing is ever pending.
fn no_status(c: fmi2Component, f: &'static str) -> fmi2Status {
    let s = with_instance(c, f, |inst| {
        inst.log(
            Status::Discard,
            "logStatusDiscard",
            &format!("{f}: no asynchronous step is pending"),
        );
        Status::Discard
    });
    if s == FATAL || s == ERROR {
        s
    } else {
        DISCARD
    }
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
    if s != fmi2StatusKind_fmi2LastSuccessfulTime {
        return no_status(c, "fmi2GetRealStatus");
    }
    with_instance(c, "fmi2GetRealStatus", |inst| {
        if value.is_null() {
            return inst.error("fmi2GetRealStatus", "value is NULL");
        }
        match inst.last_successful_time() {
            Ok(t) => {
                // SAFETY: a valid out pointer.
                unsafe { *value = t };
                Status::Ok
            }
            Err(s) => s,
        }
    })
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
    if s != fmi2StatusKind_fmi2Terminated {
        return no_status(c, "fmi2GetBooleanStatus");
    }
    with_instance(c, "fmi2GetBooleanStatus", |inst| {
        if value.is_null() {
            return inst.error("fmi2GetBooleanStatus", "value is NULL");
        }
        // SAFETY: a valid out pointer. The slave never asks to terminate.
        unsafe { *value = 0 };
        Status::Ok
    })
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

#[allow(dead_code)]
const _OK: fmi2Status = OK;
