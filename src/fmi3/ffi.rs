//! The FMI 3.0 co-simulation C ABI: thin `extern "C"` shims over the same
//! [`Instance`] as the FMI 2.0 ABI (`fmi2::ffi`), created with [`FMI3`] so that its
//! messages name the FMI 3.0 functions and types.
//!
//! With `fmi2::ffi`, this file holds the FMU's `unsafe` code. Every export
//! - catches panics (`catch_unwind`): a caught panic returns `fmi3Fatal` and never
//!   unwinds into the host;
//! - checks its pointers: a null instance or a null array with a nonzero length
//!   returns `fmi3Error`;
//! - checks `nValues` against the number of value references (every variable is a
//!   scalar);
//! - forwards to the safe [`Instance`] method, as the FMI 2.0 export does.
//!
//! What FMI 3.0 has and this FMU does not (no event mode, clocks, configuration mode,
//! derivatives, intermediate update, variables of the other types) returns `fmi3Error`
//! with a message saying so. The model-exchange and scheduled-execution instantiation
//! functions return NULL; their other functions are exported (importers such as fmpy
//! load every FMI 3.0 function) and return `fmi3Error`. Signatures are checked against the official FMI 3.0 headers
//! through `fmi-sys`'s `fmi3*TYPE` types (the `const` block at the end).

#![allow(non_snake_case)]

use crate::fmi2::ffi::{c_str, panic_message, slice, slice_mut};
use crate::fmu::api::FMI3;
use crate::fmu::fsm::State;
use crate::fmu::instance::{Instance, Logger, Status};
use crate::fmu::snapshot::{encode, Snapshot};
use crate::fmu::variables::{Value, GUID};
use fmi_sys::fmi3::*;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

const ERROR: fmi3Status = fmi3Status_fmi3Error;
const FATAL: fmi3Status = fmi3Status_fmi3Fatal;

fn to_c(s: Status) -> fmi3Status {
    match s {
        Status::Ok => fmi3Status_fmi3OK,
        Status::Warning => fmi3Status_fmi3Warning,
        Status::Discard => fmi3Status_fmi3Discard,
        Status::Error => fmi3Status_fmi3Error,
        Status::Fatal => fmi3Status_fmi3Fatal,
    }
}

/// The importer's `logMessage` callback (FMI 3.0 passes the message as it is: no format).
struct CallbackLogger {
    callback: fmi3LogMessageCallback,
    env: fmi3InstanceEnvironment,
}

impl Logger for CallbackLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(cb) = self.callback else { return };
        let cat = CString::new(category.replace('\0', " ")).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the callback and its environment come from the importer's
        // fmi3InstantiateCoSimulation; both strings are NUL-terminated and live across
        // the call.
        unsafe { cb(self.env, to_c(status), cat.as_ptr(), msg.as_ptr()) };
    }
}

/// Run `body` on the instance behind `c`, catching panics.
fn with_instance(
    c: fmi3Instance,
    f: &str,
    body: impl FnOnce(&mut Instance) -> Status,
) -> fmi3Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null instance was returned by fmi3InstantiateCoSimulation and, by
    // the FMI contract, not yet freed; the importer does not call one instance
    // concurrently.
    let inst = unsafe { &mut *(c as *mut Instance) };
    if inst.state() == State::Fatal {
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

/// Every variable is a scalar: `nValues` must equal `nValueReferences`.
fn scalars(inst: &mut Instance, f: &str, nvr: usize, n_values: usize) -> bool {
    if nvr == n_values {
        return true;
    }
    inst.error(
        f,
        &format!("nValues = {n_values} but nValueReferences = {nvr}: every variable of this FMU is a scalar"),
    );
    false
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    with_instance(instance, F, |inst| {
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
        inst.set_debug_logging(loggingOn, &cats)
    })
}

/// Log an instantiation failure through `logMessage` (if any) and return NULL.
fn refuse(logMessage: fmi3LogMessageCallback, env: fmi3InstanceEnvironment, f: &str, msg: &str) {
    CallbackLogger {
        callback: logMessage,
        env,
    }
    .log(Status::Error, "logStatusError", &format!("{f}: {msg}"));
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(|| {
        refuse(
            logMessage,
            instanceEnvironment,
            "fmi3InstantiateModelExchange",
            "this FMU supports co-simulation only",
        )
    });
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = catch_unwind(|| {
        refuse(
            logMessage,
            instanceEnvironment,
            "fmi3InstantiateScheduledExecution",
            "this FMU supports co-simulation only",
        )
    });
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    catch_unwind(AssertUnwindSafe(|| {
        let fail = |msg: &str| {
            refuse(logMessage, instanceEnvironment, F, msg);
            std::ptr::null_mut()
        };
        // SAFETY: instanceName is null or NUL-terminated.
        match unsafe { c_str(instanceName) } {
            Some(n) if !n.is_empty() => {}
            _ => return fail("instanceName is NULL or empty"),
        }
        if eventModeUsed {
            return fail("this FMU has no event mode (hasEventMode = false): eventModeUsed must be false");
        }
        if nRequiredIntermediateVariables != 0 {
            return fail(
                "this FMU provides no intermediate update (providesIntermediateUpdate = false): requiredIntermediateVariables must be empty",
            );
        }
        // SAFETY: null or NUL-terminated.
        match unsafe { c_str(instantiationToken) } {
            Some(g) if g == GUID => {}
            other => {
                let m = format!(
                    "instantiationToken `{}` does not match this FMU's `{GUID}`",
                    other.unwrap_or("(null)")
                );
                return fail(&m);
            }
        }
        // FMI 3.0 passes a native path (with a trailing separator), not a URI.
        // SAFETY: null or NUL-terminated.
        let resources = match unsafe { c_str(resourcePath) } {
            None | Some("") => None,
            Some(p) => Some(PathBuf::from(p)),
        };
        let logger = CallbackLogger {
            callback: logMessage,
            env: instanceEnvironment,
        };
        match Instance::with_api(&FMI3, Box::new(logger), loggingOn, resources) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as fmi3Instance,
            Err((logger, e)) => {
                logger.log(Status::Error, "logStatusError", &format!("{F}: {e}"));
                std::ptr::null_mut()
            }
        }
    }))
    .unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    if instance.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in fmi3InstantiateCoSimulation; freed once.
        drop(unsafe { Box::from_raw(instance as *mut Instance) });
    }));
}

#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    _stopTimeDefined: fmi3Boolean,
    _stopTime: fmi3Float64,
) -> fmi3Status {
    with_instance(instance, "fmi3EnterInitializationMode", |inst| {
        match inst.setup_experiment(startTime) {
            Status::Ok => inst.enter_initialization_mode(),
            s => s,
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, "fmi3ExitInitializationMode", |inst| {
        inst.exit_initialization_mode()
    })
}

/// A function of a capability this FMU does not have: `fmi3Error` and a message.
fn unsupported(instance: fmi3Instance, f: &'static str, why: &'static str) -> fmi3Status {
    with_instance(instance, f, |inst| inst.error(f, why))
}

#[no_mangle]
pub extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(
        instance,
        "fmi3EnterEventMode",
        "this FMU has no event mode (hasEventMode = false)",
    )
}

#[no_mangle]
pub extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, "fmi3Terminate", |inst| inst.terminate())
}

#[no_mangle]
pub extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    with_instance(instance, "fmi3Reset", |inst| inst.reset())
}

/// The one getter behind `fmi3GetFloat64`, `fmi3GetInt64` and `fmi3GetBoolean`.
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements when non-null (FMI contract).
unsafe fn get<T: Value, C: crate::fmu::variables::Repr<T>>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut C,
    n_values: usize,
) -> fmi3Status {
    let f = FMI3.getter(T::KIND);
    with_instance(instance, f, |inst| {
        if !scalars(inst, f, nvr, n_values) {
            return Status::Error;
        }
        // SAFETY: vr and values hold nvr elements when non-null (FMI contract).
        let (Some(vr), Some(values)) = (
            unsafe { slice(inst, f, "valueReferences", vr, nvr) },
            unsafe { slice_mut(inst, f, "values", values, nvr) },
        ) else {
            return Status::Error;
        };
        inst.get_as::<T, C>(vr, values)
    })
}

/// The one setter behind `fmi3SetFloat64`, `fmi3SetInt64` and `fmi3SetBoolean`.
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements when non-null (FMI contract).
unsafe fn set<T: Value, C: crate::fmu::variables::Repr<T>>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const C,
    n_values: usize,
) -> fmi3Status {
    let f = FMI3.setter(T::KIND);
    with_instance(instance, f, |inst| {
        if !scalars(inst, f, nvr, n_values) {
            return Status::Error;
        }
        // SAFETY: vr and values hold nvr elements when non-null (FMI contract).
        let (Some(vr), Some(values)) = (
            unsafe { slice(inst, f, "valueReferences", vr, nvr) },
            unsafe { slice(inst, f, "values", values, nvr) },
        ) else {
            return Status::Error;
        };
        inst.set_as::<T, C>(vr, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe { get::<f64, f64>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe { get::<i32, i64>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe { get::<bool, bool>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe { set::<f64, f64>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe { set::<i32, i64>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // Read as bytes: a C `bool` other than 0 or 1 would be undefined behaviour as a Rust
    // `bool`; any nonzero byte is true.
    // SAFETY: forwarded under the same contract; bool and u8 have the same layout.
    unsafe {
        set::<bool, u8>(
            instance,
            valueReferences,
            nValueReferences,
            values.cast::<u8>(),
            nValues,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetString";
    with_instance(instance, F, |inst| {
        if !scalars(inst, F, nValueReferences, nValues) {
            return Status::Error;
        }
        // SAFETY: valueReferences and values hold nValueReferences elements when non-null.
        let (Some(vr), Some(values)) = (
            unsafe {
                slice(
                    inst,
                    F,
                    "valueReferences",
                    valueReferences,
                    nValueReferences,
                )
            },
            unsafe { slice_mut(inst, F, "values", values, nValueReferences) },
        ) else {
            return Status::Error;
        };
        match inst.get_string(vr) {
            Ok(s) => {
                let p = s.as_ptr();
                values.iter_mut().for_each(|v| *v = p);
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetString";
    with_instance(instance, F, |inst| {
        if !scalars(inst, F, nValueReferences, nValues) {
            return Status::Error;
        }
        // SAFETY: valueReferences and values hold nValueReferences elements when non-null.
        let (Some(vr), Some(raw)) = (
            unsafe {
                slice(
                    inst,
                    F,
                    "valueReferences",
                    valueReferences,
                    nValueReferences,
                )
            },
            unsafe { slice(inst, F, "values", values, nValueReferences) },
        ) else {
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

/// A getter or setter of a type this FMU has no variables of: with no value
/// references it does nothing; any value reference is an error naming it.
///
/// # Safety
/// `vr` holds `nvr` elements when non-null.
unsafe fn absent(
    instance: fmi3Instance,
    f: &'static str,
    type_name: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    with_instance(instance, f, |inst| {
        // SAFETY: vr holds nvr elements when non-null.
        let Some(vr) = (unsafe { slice(inst, f, "valueReferences", vr, nvr) }) else {
            return Status::Error;
        };
        match vr.first() {
            None => Status::Ok,
            Some(r) => inst.error(
                f,
                &format!("no {type_name} variable has value reference {r} (this FMU has no {type_name} variables)"),
            ),
        }
    })
}

/// `fmi3Get<T>` and `fmi3Set<T>` of a type without variables.
macro_rules! absent_type {
    ($get:ident, $set:ident, $t:ty, $name:literal) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $t,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                absent(
                    instance,
                    stringify!($get),
                    $name,
                    valueReferences,
                    nValueReferences,
                )
            }
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $t,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                absent(
                    instance,
                    stringify!($set),
                    $name,
                    valueReferences,
                    nValueReferences,
                )
            }
        }
    };
}

absent_type!(fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32");
absent_type!(fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8");
absent_type!(fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8");
absent_type!(fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16");
absent_type!(fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16");
absent_type!(fmi3GetInt32, fmi3SetInt32, fmi3Int32, "Int32");
absent_type!(fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32");
absent_type!(fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64");

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe {
        absent(
            instance,
            "fmi3GetBinary",
            "Binary",
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe {
        absent(
            instance,
            "fmi3SetBinary",
            "Binary",
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe {
        absent(
            instance,
            "fmi3GetClock",
            "Clock",
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    // SAFETY: forwarded under the same contract.
    unsafe {
        absent(
            instance,
            "fmi3SetClock",
            "Clock",
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    _valueReference: fmi3ValueReference,
    _nDependencies: *mut usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetNumberOfVariableDependencies",
        "not provided (providesPerElementDependencies = false)",
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    _dependent: fmi3ValueReference,
    _elementIndicesOfDependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _elementIndicesOfIndependents: *mut usize,
    _dependencyKinds: *mut fmi3DependencyKind,
    _nDependencies: usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetVariableDependencies",
        "not provided (providesPerElementDependencies = false)",
    )
}

/// Store `snap` in the importer's slot: a new box if the slot is empty, else in place.
///
/// # Safety
/// `slot` is valid; a non-null `*slot` holds a state this FMU returned earlier.
unsafe fn store(slot: *mut fmi3FMUState, snap: Snapshot) {
    // SAFETY: the caller guarantees a valid slot.
    let slot = unsafe { &mut *slot };
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(snap)) as fmi3FMUState;
    } else {
        // SAFETY: a non-null slot holds a Box<Snapshot> made by this FMU.
        unsafe { *(*slot as *mut Snapshot) = snap };
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    with_instance(instance, "fmi3GetFMUState", |inst| {
        if FMUState.is_null() {
            return inst.error("fmi3GetFMUState", "FMUState is NULL");
        }
        match inst.snapshot() {
            Ok(snap) => {
                // SAFETY: FMUState is the importer's slot (FMI contract).
                unsafe { store(FMUState, snap) };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    with_instance(instance, "fmi3SetFMUState", |inst| {
        if FMUState.is_null() {
            return inst.error("fmi3SetFMUState", "FMUState is NULL");
        }
        // SAFETY: a non-null state was returned by fmi3GetFMUState or
        // fmi3DeserializeFMUState.
        let snap = unsafe { &*(FMUState as *const Snapshot) };
        inst.restore(snap)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    with_instance(instance, "fmi3FreeFMUState", |_inst| {
        if FMUState.is_null() {
            return Status::Ok;
        }
        // SAFETY: a valid pointer to the importer's slot.
        let slot = unsafe { &mut *FMUState };
        if !slot.is_null() {
            // SAFETY: the slot holds a Box<Snapshot> made by this FMU; freed once.
            drop(unsafe { Box::from_raw(*slot as *mut Snapshot) });
            *slot = std::ptr::null_mut();
        }
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    with_instance(instance, "fmi3SerializedFMUStateSize", |inst| {
        if FMUState.is_null() || size.is_null() {
            return inst.error("fmi3SerializedFMUStateSize", "FMUState or size is NULL");
        }
        // SAFETY: a state made by this FMU, and a valid out pointer.
        unsafe { *size = encode(&*(FMUState as *const Snapshot)).len() };
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    with_instance(instance, F, |inst| {
        if FMUState.is_null() {
            return inst.error(F, "FMUState is NULL");
        }
        // SAFETY: a state made by this FMU.
        let bytes = encode(unsafe { &*(FMUState as *const Snapshot) });
        if size < bytes.len() {
            let m = format!(
                "buffer of {size} bytes is smaller than the {} needed",
                bytes.len()
            );
            return inst.error(F, &m);
        }
        // SAFETY: serializedState holds size >= bytes.len() writable bytes.
        let Some(out) = (unsafe { slice_mut(inst, F, "serializedState", serializedState, size) })
        else {
            return Status::Error;
        };
        out[..bytes.len()].copy_from_slice(&bytes);
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    with_instance(instance, F, |inst| {
        if FMUState.is_null() {
            return inst.error(F, "FMUState is NULL");
        }
        // SAFETY: serializedState holds size bytes when non-null.
        let Some(bytes) = (unsafe { slice(inst, F, "serializedState", serializedState, size) })
        else {
            return Status::Error;
        };
        match inst.deserialize(bytes) {
            Ok(snap) => {
                // SAFETY: FMUState is the importer's slot (FMI contract).
                unsafe { store(FMUState, snap) };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _nUnknowns: usize,
    _knowns: *const fmi3ValueReference,
    _nKnowns: usize,
    _seed: *const fmi3Float64,
    _nSeed: usize,
    _sensitivity: *mut fmi3Float64,
    _nSensitivity: usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetDirectionalDerivative",
        "not provided (providesDirectionalDerivatives = false)",
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _nUnknowns: usize,
    _knowns: *const fmi3ValueReference,
    _nKnowns: usize,
    _seed: *const fmi3Float64,
    _nSeed: usize,
    _sensitivity: *mut fmi3Float64,
    _nSensitivity: usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetAdjointDerivative",
        "not provided (providesAdjointDerivatives = false)",
    )
}

const NO_STRUCTURAL: &str = "this FMU has no structural parameters (no configuration mode)";
const NO_CLOCKS: &str = "this FMU has no clocks";

#[no_mangle]
pub extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EnterConfigurationMode", NO_STRUCTURAL)
}

#[no_mangle]
pub extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3ExitConfigurationMode", NO_STRUCTURAL)
}

#[no_mangle]
pub extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _intervals: *mut fmi3Float64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsupported(instance, "fmi3GetIntervalDecimal", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsupported(instance, "fmi3GetIntervalFraction", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _shifts: *mut fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3GetShiftDecimal", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    unsupported(instance, "fmi3GetShiftFraction", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _intervals: *const fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetIntervalDecimal", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetIntervalFraction", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _shifts: *const fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetShiftDecimal", NO_CLOCKS)
}

#[no_mangle]
pub extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetShiftFraction", NO_CLOCKS)
}

const NO_EVENT_MODE: &str = "this FMU has no event mode (hasEventMode = false)";

#[no_mangle]
pub extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EvaluateDiscreteStates", NO_EVENT_MODE)
}

#[no_mangle]
pub extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    _discreteStatesNeedUpdate: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
    _nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    _valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    _nextEventTimeDefined: *mut fmi3Boolean,
    _nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3UpdateDiscreteStates", NO_EVENT_MODE)
}

#[no_mangle]
pub extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(
        instance,
        "fmi3EnterStepMode",
        "this FMU has no event mode (hasEventMode = false): fmi3ExitInitializationMode enters step mode",
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _nValues: usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetOutputDerivatives",
        "not provided (maxOutputDerivativeOrder = 0)",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    with_instance(instance, F, |inst| {
        if eventHandlingNeeded.is_null()
            || terminateSimulation.is_null()
            || earlyReturn.is_null()
            || lastSuccessfulTime.is_null()
        {
            return inst.error(
                F,
                "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL",
            );
        }
        let s = inst.do_step(currentCommunicationPoint, communicationStepSize);
        // SAFETY: non-null out pointers to the importer's variables (FMI contract). The
        // step never needs events, never asks to terminate and never returns early; the
        // time is the end of the step, or the unchanged current time if it failed.
        unsafe {
            *eventHandlingNeeded = false;
            *terminateSimulation = false;
            *earlyReturn = false;
            *lastSuccessfulTime = inst.time();
        }
        s
    })
}

const CO_SIMULATION_ONLY: &str =
    "this FMU supports co-simulation only (a model-exchange or scheduled-execution function)";

// Model-exchange and scheduled-execution functions: exported because importers (fmpy)
// load every FMI 3.0 function, but an instance is always a co-simulation one.

#[no_mangle]
pub extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EnterContinuousTimeMode", CO_SIMULATION_ONLY)
}

#[no_mangle]
pub extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    _enterEventMode: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    unsupported(instance, "fmi3CompletedIntegratorStep", CO_SIMULATION_ONLY)
}

#[no_mangle]
pub extern "C" fn fmi3SetTime(instance: fmi3Instance, _time: fmi3Float64) -> fmi3Status {
    unsupported(instance, "fmi3SetTime", CO_SIMULATION_ONLY)
}

#[no_mangle]
pub extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    _continuousStates: *const fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3SetContinuousStates", CO_SIMULATION_ONLY)
}

#[no_mangle]
pub extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    _derivatives: *mut fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetContinuousStateDerivatives",
        CO_SIMULATION_ONLY,
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    _eventIndicators: *mut fmi3Float64,
    _nEventIndicators: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3GetEventIndicators", CO_SIMULATION_ONLY)
}

#[no_mangle]
pub extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    _continuousStates: *mut fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3GetContinuousStates", CO_SIMULATION_ONLY)
}

#[no_mangle]
pub extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    _nominals: *mut fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetNominalsOfContinuousStates",
        CO_SIMULATION_ONLY,
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    _nEventIndicators: *mut usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetNumberOfEventIndicators",
        CO_SIMULATION_ONLY,
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    _nContinuousStates: *mut usize,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3GetNumberOfContinuousStates",
        CO_SIMULATION_ONLY,
    )
}

#[no_mangle]
pub extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    _clockReference: fmi3ValueReference,
    _activationTime: fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3ActivateModelPartition", CO_SIMULATION_ONLY)
}

// The exported signatures, checked against the official FMI 3.0 headers.
const _: () = {
    let _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
    let _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
    let _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
    let _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
    let _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
    let _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
    let _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
    let _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
    let _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
    let _: fmi3TerminateTYPE = Some(fmi3Terminate);
    let _: fmi3ResetTYPE = Some(fmi3Reset);
    let _: fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
    let _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
    let _: fmi3GetInt8TYPE = Some(fmi3GetInt8);
    let _: fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
    let _: fmi3GetInt16TYPE = Some(fmi3GetInt16);
    let _: fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
    let _: fmi3GetInt32TYPE = Some(fmi3GetInt32);
    let _: fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
    let _: fmi3GetInt64TYPE = Some(fmi3GetInt64);
    let _: fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
    let _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
    let _: fmi3GetStringTYPE = Some(fmi3GetString);
    let _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);
    let _: fmi3GetClockTYPE = Some(fmi3GetClock);
    let _: fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
    let _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
    let _: fmi3SetInt8TYPE = Some(fmi3SetInt8);
    let _: fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
    let _: fmi3SetInt16TYPE = Some(fmi3SetInt16);
    let _: fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
    let _: fmi3SetInt32TYPE = Some(fmi3SetInt32);
    let _: fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
    let _: fmi3SetInt64TYPE = Some(fmi3SetInt64);
    let _: fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
    let _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
    let _: fmi3SetStringTYPE = Some(fmi3SetString);
    let _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);
    let _: fmi3SetClockTYPE = Some(fmi3SetClock);
    let _: fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
    let _: fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
    let _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
    let _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
    let _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
    let _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
    let _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
    let _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
    let _: fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
    let _: fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
    let _: fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
    let _: fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
    let _: fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
    let _: fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
    let _: fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
    let _: fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
    let _: fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
    let _: fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
    let _: fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
    let _: fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
    let _: fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
    let _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
    let _: fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
    let _: fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
    let _: fmi3DoStepTYPE = Some(fmi3DoStep);
    let _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
    let _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
    let _: fmi3SetTimeTYPE = Some(fmi3SetTime);
    let _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
    let _: fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
    let _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
    let _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
    let _: fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
    let _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
    let _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
    let _: fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
};
