//! The FMI 3.0 C front: the exported `fmi3*` functions. Each converts its C types
//! (the status to `fmi3Status`, a C `bool` read as a byte, enumerations as `Int64`) and
//! calls the shared C boundary ([`crate::cabi`]), which checks the pointers, catches
//! panics and runs the safe [`crate::fmu::component::Component`] (the estimator or the
//! plant, by `instantiationToken`), as the FMI 2.0 front does.
//!
//! What is FMI 3.0's own lives here: `logMessage` (unformatted), the native resource
//! path, the start time in `fmi3EnterInitializationMode`, `fmi3DoStep`'s out
//! arguments, and the functions of what FMI 3.0 has and this FMU does not (no event
//! mode, clocks, configuration mode, derivatives, intermediate update, variables of the
//! other types): they return `fmi3Error` with a message saying so. The model-exchange
//! and scheduled-execution instantiation functions return NULL; their other functions
//! are exported (importers such as fmpy load every FMI 3.0 function) and return
//! `fmi3Error`. Signatures are checked against the official FMI 3.0 headers through
//! `fmi-sys`'s `fmi3*TYPE` types (the `const` block at the end).

#![allow(non_snake_case)]

use crate::cabi::{self, c_str, guard, with};
use crate::fmu::api::FMI3;
use crate::fmu::core::{Logger, Status};
use fmi_sys::fmi3::*;
use std::ffi::c_char;
use std::path::PathBuf;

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
        let (cat, msg) = cabi::c_message(category, message);
        // SAFETY: the callback and its environment come from the importer's
        // fmi3InstantiateCoSimulation; both strings are NUL-terminated and live across
        // the call.
        unsafe { cb(self.env, to_c(status), cat.as_ptr(), msg.as_ptr()) };
    }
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
    let f = FMI3.set_debug_logging;
    // SAFETY: forwarded under the FMI contract.
    to_c(unsafe { cabi::set_debug_logging(instance, f, loggingOn, nCategories, categories) })
}

/// Log an instantiation failure through `logMessage` (if any).
fn refuse(logMessage: fmi3LogMessageCallback, env: fmi3InstanceEnvironment, f: &str, msg: &str) {
    CallbackLogger {
        callback: logMessage,
        env,
    }
    .log(Status::Error, "logStatusError", &format!("{f}: {msg}"));
}

const CO_SIMULATION: &str = "this FMU supports co-simulation only";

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
    let f = "fmi3InstantiateModelExchange";
    guard((), || {
        refuse(logMessage, instanceEnvironment, f, CO_SIMULATION)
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
    let f = "fmi3InstantiateScheduledExecution";
    guard((), || {
        refuse(logMessage, instanceEnvironment, f, CO_SIMULATION)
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
    guard(std::ptr::null_mut(), || {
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
            return fail(
                "this FMU has no event mode (hasEventMode = false): eventModeUsed must be false",
            );
        }
        if nRequiredIntermediateVariables != 0 {
            return fail(
                "this FMU provides no intermediate update (providesIntermediateUpdate = false): requiredIntermediateVariables must be empty",
            );
        }
        // SAFETY: null or NUL-terminated.
        let token = unsafe { c_str(instantiationToken) };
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
        cabi::instantiate(&FMI3, token, Box::new(logger), loggingOn, resources)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: null or an instance from fmi3InstantiateCoSimulation (FMI contract).
    unsafe { cabi::free(instance) }
}

#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    let stop = stopTimeDefined.then_some(stopTime);
    to_c(with(
        instance,
        FMI3.enter_initialization_mode,
        |inst| match inst.setup_experiment(startTime, stop) {
            Status::Ok => inst.enter_initialization_mode(),
            s => s,
        },
    ))
}

#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    to_c(with(instance, FMI3.exit_initialization_mode, |inst| {
        inst.exit_initialization_mode()
    }))
}

/// A function of a capability this FMU does not have: `fmi3Error` and a message.
fn unsupported(instance: fmi3Instance, f: &'static str, why: &'static str) -> fmi3Status {
    to_c(cabi::unsupported(instance, f, why))
}

#[no_mangle]
pub extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EnterEventMode", NO_EVENT_MODE)
}

#[no_mangle]
pub extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    to_c(with(instance, FMI3.terminate, |inst| {
        inst.core().terminate()
    }))
}

#[no_mangle]
pub extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    to_c(with(instance, FMI3.reset, |inst| inst.reset()))
}

/// `fmi3Get<Type>` and `fmi3Set<Type>` of the scalar types: values of type `$t` as the
/// C type `$c` (read from the C type `$read`).
macro_rules! scalar {
    ($get:ident, $set:ident, $t:ty, $c:ty, $read:ty) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $c,
            nValues: usize,
        ) -> fmi3Status {
            let f = FMI3.getter(<$t as crate::fmu::variables::Value>::KIND);
            let (vr, n) = (valueReferences, nValueReferences);
            // SAFETY: the arrays hold their lengths when non-null (FMI contract).
            to_c(unsafe { cabi::get::<$t, $c>(instance, f, vr, n, values, nValues) })
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $c,
            nValues: usize,
        ) -> fmi3Status {
            let f = FMI3.setter(<$t as crate::fmu::variables::Value>::KIND);
            let (vr, n) = (valueReferences, nValueReferences);
            // SAFETY: the arrays hold their lengths when non-null (FMI contract); `$c`
            // and `$read` have one layout.
            to_c(unsafe {
                cabi::set::<$t, $read>(instance, f, vr, n, values.cast::<$read>(), nValues)
            })
        }
    };
}

scalar!(
    fmi3GetFloat64,
    fmi3SetFloat64,
    f64,
    fmi3Float64,
    fmi3Float64
);
scalar!(fmi3GetInt64, fmi3SetInt64, i32, fmi3Int64, fmi3Int64);
// A C `bool` is read as a byte: one other than 0 or 1 would be undefined behaviour as a
// Rust `bool`; any nonzero byte is true.
scalar!(fmi3GetBoolean, fmi3SetBoolean, bool, fmi3Boolean, u8);

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    // SAFETY: the arrays hold their lengths when non-null (FMI contract).
    to_c(unsafe { cabi::get_string(instance, "fmi3GetString", vr, n, values, nValues) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    // SAFETY: the arrays hold their lengths when non-null (FMI contract).
    to_c(unsafe { cabi::set_string(instance, "fmi3SetString", vr, n, values, nValues) })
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
            let f = stringify!($get);
            // SAFETY: valueReferences holds nValueReferences elements when non-null.
            to_c(unsafe { cabi::absent(instance, f, $name, valueReferences, nValueReferences) })
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $t,
            _nValues: usize,
        ) -> fmi3Status {
            let f = stringify!($set);
            // SAFETY: valueReferences holds nValueReferences elements when non-null.
            to_c(unsafe { cabi::absent(instance, f, $name, valueReferences, nValueReferences) })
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
    let f = "fmi3GetBinary";
    // SAFETY: valueReferences holds nValueReferences elements when non-null.
    to_c(unsafe { cabi::absent(instance, f, "Binary", valueReferences, nValueReferences) })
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
    let f = "fmi3SetBinary";
    // SAFETY: valueReferences holds nValueReferences elements when non-null.
    to_c(unsafe { cabi::absent(instance, f, "Binary", valueReferences, nValueReferences) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    let f = "fmi3GetClock";
    // SAFETY: valueReferences holds nValueReferences elements when non-null.
    to_c(unsafe { cabi::absent(instance, f, "Clock", valueReferences, nValueReferences) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    let f = "fmi3SetClock";
    // SAFETY: valueReferences holds nValueReferences elements when non-null.
    to_c(unsafe { cabi::absent(instance, f, "Clock", valueReferences, nValueReferences) })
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

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: FMUState is null or the importer's slot (FMI contract).
    to_c(unsafe { cabi::get_state(instance, "fmi3GetFMUState", FMUState) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    // SAFETY: FMUState is null or a state of this FMU (FMI contract).
    to_c(unsafe { cabi::set_state(instance, "fmi3SetFMUState", FMUState) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: FMUState is null or the importer's slot (FMI contract).
    to_c(unsafe { cabi::free_state(instance, "fmi3FreeFMUState", FMUState) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    let f = "fmi3SerializedFMUStateSize";
    // SAFETY: a state of this FMU and an out pointer, each null or valid (FMI contract).
    to_c(unsafe { cabi::serialized_size(instance, f, FMUState, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    let f = "fmi3SerializeFMUState";
    // SAFETY: serializedState holds size bytes when non-null (FMI contract).
    to_c(unsafe { cabi::serialize(instance, f, FMUState, serializedState, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    let f = FMI3.deserialize_fmu_state;
    // SAFETY: serializedState holds size bytes when non-null (FMI contract).
    to_c(unsafe { cabi::deserialize(instance, f, serializedState, size, FMUState) })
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
    to_c(with(instance, F, |inst| {
        if eventHandlingNeeded.is_null()
            || terminateSimulation.is_null()
            || earlyReturn.is_null()
            || lastSuccessfulTime.is_null()
        {
            return inst.core().error(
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
            *lastSuccessfulTime = inst.core().time;
        }
        s
    }))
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
