//! The C boundary both FMI fronts (`fmi2::ffi`, `fmi3::ffi`) share: the `unsafe` code
//! that is the same in FMI 2.0 and 3.0, written once. It turns the C arguments (an
//! instance handle, arrays with their lengths, C strings, the importer's FMU-state
//! slots) into Rust values, runs the safe [`Component`] method and hands back a
//! [`Status`]; each front maps that status to its C type and adds only what its
//! version's signatures differ in.
//!
//! With the two fronts and the controller loader `sim::discon`, this is the crate's
//! only `unsafe` code. Every function here
//! - catches panics (`catch_unwind`, in [`with`]): a caught panic is logged, moves the
//!   instance to the fatal state and returns [`Status::Fatal`]; nothing unwinds into the
//!   host;
//! - checks its pointers: a null instance, or a null array with a nonzero length, or a
//!   null out pointer, is an error (a null instance cannot log it);
//! - names the arguments in its messages as the instance's FMI version does
//!   ([`crate::fmu::api::Api`]).

use crate::fmu::component::{Component, ComponentState};
use crate::fmu::core::{Logger, Status};
use crate::fmu::fsm::State;
use crate::fmu::variables::{Repr, Value};
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// The text of a caught panic.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Run `body` on the instance behind the handle `c` of function `f`, catching panics.
/// A null handle is [`Status::Error`]; an instance in the fatal state is not called.
#[inline]
pub(crate) fn with(c: *mut c_void, f: &str, body: impl FnOnce(&mut Component) -> Status) -> Status {
    if c.is_null() {
        return Status::Error;
    }
    // SAFETY: a non-null handle was returned by `instantiate` and, by the FMI contract,
    // not yet freed; the importer does not call one instance concurrently.
    let inst = unsafe { &mut *(c as *mut Component) };
    if inst.core().state == State::Fatal {
        return Status::Fatal;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(s) => s,
        Err(p) => {
            let msg = format!("internal error (panic): {}", panic_message(p.as_ref()));
            let _ = catch_unwind(AssertUnwindSafe(|| inst.core().fatal(f, &msg)));
            Status::Fatal
        }
    }
}

/// Run `body` catching panics, with `fallback` as the result of a panic (for the
/// functions that have no instance yet or no status to return).
pub(crate) fn guard<R>(fallback: R, body: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

/// A log message's category and text as C strings (a NUL inside becomes a space).
pub(crate) fn c_message(category: &str, message: &str) -> (CString, CString) {
    let c = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
    (c(category), c(message))
}

/// Log a null array of nonzero length (the cold half of [`slice`] and [`slice_mut`]).
#[cold]
#[inline(never)]
fn null_array(inst: &mut Component, f: &str, what: &str, n: usize) {
    inst.core()
        .error(f, &format!("{what} is NULL but its length is {n}"));
}

/// Borrow a C array, or `None` (after logging) if it is null with a nonzero length.
///
/// # Safety
/// `ptr` must point to `n` valid elements when non-null.
#[inline]
unsafe fn slice<'a, T>(
    inst: &mut Component,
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
unsafe fn slice_mut<'a, T>(
    inst: &mut Component,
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

/// A C string as UTF-8; `None` if null or not UTF-8.
///
/// # Safety
/// `s` is null or a NUL-terminated string.
pub(crate) unsafe fn c_str<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-null, NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

/// An array of `n` C strings (`what`, for messages); `Err` after logging if the array or
/// an entry is NULL or not UTF-8.
///
/// # Safety
/// `ptr` holds `n` strings, each null or NUL-terminated, when non-null.
unsafe fn c_strs<'a>(
    inst: &mut Component,
    f: &str,
    what: &str,
    ptr: *const *const c_char,
    n: usize,
) -> Result<Vec<&'a str>, Status> {
    // SAFETY: ptr holds n entries when non-null (caller's contract).
    let Some(raw) = (unsafe { slice(inst, f, what, ptr, n) }) else {
        return Err(Status::Error);
    };
    let mut out = Vec::with_capacity(raw.len());
    for &p in raw {
        // SAFETY: each entry is null or NUL-terminated (caller's contract).
        match unsafe { c_str(p) } {
            Some(s) => out.push(s),
            None => {
                let m = format!("an entry of {what} is NULL or not UTF-8");
                return Err(inst.core().error(f, &m));
            }
        }
    }
    Ok(out)
}

/// `fmi2Instantiate`, `fmi3InstantiateCoSimulation` after their own checks: the model
/// of `guid` in a new handle, or NULL after logging why not through `logger`.
pub(crate) fn instantiate(
    api: &'static crate::fmu::api::Api,
    guid: Option<&str>,
    logger: Box<dyn Logger>,
    logging_on: bool,
    resources: Option<PathBuf>,
) -> *mut c_void {
    match Component::instantiate(api, guid, logger, logging_on, resources) {
        Ok(inst) => Box::into_raw(Box::new(inst)) as *mut c_void,
        Err((logger, e)) => {
            let m = format!("{}: {e}", api.instantiate);
            logger.log(Status::Error, "logStatusError", &m);
            std::ptr::null_mut()
        }
    }
}

/// `fmi*FreeInstance`.
///
/// # Safety
/// `c` is null or a handle from [`instantiate`] not freed yet.
pub(crate) unsafe fn free(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    guard((), || {
        // SAFETY: created by Box::into_raw in `instantiate`; freed exactly once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    });
}

/// `fmi*SetDebugLogging`.
///
/// # Safety
/// `categories` holds `n` strings (null or NUL-terminated) when non-null.
pub(crate) unsafe fn set_debug_logging(
    c: *mut c_void,
    f: &str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    with(c, f, |inst| {
        // SAFETY: forwarded under the caller's contract.
        match unsafe { c_strs(inst, f, "categories", categories, n) } {
            Ok(cats) => inst.core().set_debug_logging(on, &cats),
            Err(s) => s,
        }
    })
}

/// Check `n_values` against `nvr` (every variable is a scalar; in FMI 2.0 they are
/// one length).
#[inline]
fn scalars(inst: &mut Component, f: &str, nvr: usize, n_values: usize) -> bool {
    if nvr == n_values {
        return true;
    }
    not_scalars(inst, f, nvr, n_values);
    false
}

/// Log a length mismatch (the cold half of [`scalars`]).
#[cold]
#[inline(never)]
fn not_scalars(inst: &mut Component, f: &str, nvr: usize, n_values: usize) {
    let m = format!(
        "nValues = {n_values} but nValueReferences = {nvr}: every variable of this FMU is a scalar"
    );
    inst.core().error(f, &m);
}

/// The value references and the values of a getter or setter, checked.
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements when non-null.
#[inline]
unsafe fn arrays<'a, C>(
    inst: &mut Component,
    f: &str,
    vr: *const u32,
    nvr: usize,
    values: *const C,
    n_values: usize,
) -> Option<(&'a [u32], &'a [C])> {
    if !scalars(inst, f, nvr, n_values) {
        return None;
    }
    let api = inst.core().api();
    // SAFETY: vr and values hold nvr elements when non-null (caller's contract).
    let vr = unsafe { slice(inst, f, api.value_references, vr, nvr) }?;
    // SAFETY: as above.
    let values = unsafe { slice(inst, f, api.values, values, nvr) }?;
    Some((vr, values))
}

/// Mutable variant of [`arrays`].
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` writable elements when non-null.
#[inline]
unsafe fn arrays_mut<'a, C>(
    inst: &mut Component,
    f: &str,
    vr: *const u32,
    nvr: usize,
    values: *mut C,
    n_values: usize,
) -> Option<(&'a [u32], &'a mut [C])> {
    if !scalars(inst, f, nvr, n_values) {
        return None;
    }
    let api = inst.core().api();
    // SAFETY: vr and values hold nvr elements when non-null (caller's contract).
    let vr = unsafe { slice(inst, f, api.value_references, vr, nvr) }?;
    // SAFETY: as above.
    let values = unsafe { slice_mut(inst, f, api.values, values, nvr) }?;
    Some((vr, values))
}

/// The one getter behind `fmi2GetReal`, `fmi3GetFloat64`, ...: values of type `T` as
/// the C type `C`.
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements when non-null (FMI contract).
#[inline]
pub(crate) unsafe fn get<T: Value, C: Repr<T>>(
    c: *mut c_void,
    f: &str,
    vr: *const u32,
    nvr: usize,
    values: *mut C,
    n_values: usize,
) -> Status {
    with(c, f, |inst| {
        // SAFETY: forwarded under the caller's contract.
        match unsafe { arrays_mut(inst, f, vr, nvr, values, n_values) } {
            Some((vr, values)) => inst.get::<T, C>(vr, values),
            None => Status::Error,
        }
    })
}

/// The one setter behind `fmi2SetReal`, `fmi3SetFloat64`, ...
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements when non-null (FMI contract).
#[inline]
pub(crate) unsafe fn set<T: Value, C: Repr<T>>(
    c: *mut c_void,
    f: &str,
    vr: *const u32,
    nvr: usize,
    values: *const C,
    n_values: usize,
) -> Status {
    with(c, f, |inst| {
        // SAFETY: forwarded under the caller's contract.
        match unsafe { arrays(inst, f, vr, nvr, values, n_values) } {
            Some((vr, values)) => inst.set::<T, C>(vr, values),
            None => Status::Error,
        }
    })
}

/// `fmi*GetString`: every value points at the string, valid until it changes.
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements when non-null (FMI contract).
pub(crate) unsafe fn get_string(
    c: *mut c_void,
    f: &str,
    vr: *const u32,
    nvr: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> Status {
    with(c, f, |inst| {
        // SAFETY: forwarded under the caller's contract.
        let Some((vr, values)) = (unsafe { arrays_mut(inst, f, vr, nvr, values, n_values) }) else {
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

/// `fmi*SetString`.
///
/// # Safety
/// `vr` holds `nvr` and `values` `n_values` elements (each null or NUL-terminated) when
/// non-null (FMI contract).
pub(crate) unsafe fn set_string(
    c: *mut c_void,
    f: &str,
    vr: *const u32,
    nvr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> Status {
    with(c, f, |inst| {
        if !scalars(inst, f, nvr, n_values) {
            return Status::Error;
        }
        let api = inst.core().api();
        // SAFETY: vr holds nvr elements when non-null (caller's contract).
        let Some(vr) = (unsafe { slice(inst, f, api.value_references, vr, nvr) }) else {
            return Status::Error;
        };
        // SAFETY: values holds nvr strings when non-null (caller's contract).
        match unsafe { c_strs(inst, f, api.values, values, nvr) } {
            Ok(vals) => inst.set_string(vr, &vals),
            Err(s) => s,
        }
    })
}

/// Log that the pointer `what` of `f` is NULL and enter the error state.
fn null(inst: &mut Component, f: &str, what: &str) -> Status {
    inst.core().error(f, &format!("{what} is NULL"))
}

/// Put `snap` in the importer's slot: a new box if the slot is empty, else in place.
///
/// # Safety
/// `slot` is valid; a non-null `*slot` holds a state this FMU returned earlier.
unsafe fn store(slot: *mut *mut c_void, snap: ComponentState) {
    // SAFETY: the caller guarantees a valid slot.
    let slot = unsafe { &mut *slot };
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(snap)) as *mut c_void;
    } else {
        // SAFETY: a non-null slot holds a Box<ComponentState> made by this FMU.
        unsafe { *(*slot as *mut ComponentState) = snap };
    }
}

/// `fmi*GetFMUstate`.
///
/// # Safety
/// `slot` is null or the importer's valid slot (FMI contract).
pub(crate) unsafe fn get_state(c: *mut c_void, f: &str, slot: *mut *mut c_void) -> Status {
    with(c, f, |inst| {
        if slot.is_null() {
            return null_state(inst, f);
        }
        match inst.snapshot() {
            Ok(snap) => {
                // SAFETY: a valid slot (caller's contract).
                unsafe { store(slot, snap) };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// Log that the FMU-state argument of `f` is NULL (named as the instance's FMI
/// version names it) and enter the error state.
fn null_state(inst: &mut Component, f: &str) -> Status {
    let what = inst.core().api().fmu_state;
    null(inst, f, what)
}

/// `fmi*SetFMUstate`.
///
/// # Safety
/// `state` is null or a state this FMU made and has not freed (FMI contract).
pub(crate) unsafe fn set_state(c: *mut c_void, f: &str, state: *mut c_void) -> Status {
    with(c, f, |inst| {
        if state.is_null() {
            return null_state(inst, f);
        }
        // SAFETY: a non-null state was made by `get_state` or `deserialize`.
        let snap = unsafe { &*(state as *const ComponentState) };
        inst.restore(snap)
    })
}

/// `fmi*FreeFMUstate`.
///
/// # Safety
/// `slot` is null or the importer's valid slot (FMI contract).
pub(crate) unsafe fn free_state(c: *mut c_void, f: &str, slot: *mut *mut c_void) -> Status {
    with(c, f, |_| {
        if slot.is_null() {
            return Status::Ok;
        }
        // SAFETY: a valid pointer to the importer's slot.
        let slot = unsafe { &mut *slot };
        if !slot.is_null() {
            // SAFETY: the slot holds a Box<ComponentState> made by this FMU; freed once.
            drop(unsafe { Box::from_raw(*slot as *mut ComponentState) });
            *slot = std::ptr::null_mut();
        }
        Status::Ok
    })
}

/// `fmi*SerializedFMUstateSize`.
///
/// # Safety
/// `state` is null or a state this FMU made; `size` null or valid (FMI contract).
pub(crate) unsafe fn serialized_size(
    c: *mut c_void,
    f: &str,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    with(c, f, |inst| {
        if state.is_null() || size.is_null() {
            let m = format!("{} or size", inst.core().api().fmu_state);
            return null(inst, f, &m);
        }
        // SAFETY: a state made by this FMU, and a valid out pointer.
        unsafe { *size = (*(state as *const ComponentState)).encode().len() };
        Status::Ok
    })
}

/// `fmi*SerializeFMUstate`.
///
/// # Safety
/// `state` is null or a state this FMU made; `buffer` holds `size` writable bytes when
/// non-null (FMI contract).
pub(crate) unsafe fn serialize(
    c: *mut c_void,
    f: &str,
    state: *mut c_void,
    buffer: *mut u8,
    size: usize,
) -> Status {
    with(c, f, |inst| {
        if state.is_null() {
            return null_state(inst, f);
        }
        // SAFETY: a state made by this FMU.
        let bytes = unsafe { &*(state as *const ComponentState) }.encode();
        if size < bytes.len() {
            let m = format!(
                "buffer of {size} bytes is smaller than the {} needed",
                bytes.len()
            );
            return inst.core().error(f, &m);
        }
        // SAFETY: buffer holds size >= bytes.len() writable bytes.
        let Some(out) = (unsafe { slice_mut(inst, f, "serializedState", buffer, size) }) else {
            return Status::Error;
        };
        out[..bytes.len()].copy_from_slice(&bytes);
        Status::Ok
    })
}

/// `fmi*DeSerializeFMUstate`.
///
/// # Safety
/// `buffer` holds `size` bytes when non-null; `slot` is null or the importer's valid
/// slot (FMI contract).
pub(crate) unsafe fn deserialize(
    c: *mut c_void,
    f: &str,
    buffer: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Status {
    with(c, f, |inst| {
        if slot.is_null() {
            return null_state(inst, f);
        }
        // SAFETY: buffer holds size bytes when non-null.
        let Some(bytes) = (unsafe { slice(inst, f, "serializedState", buffer, size) }) else {
            return Status::Error;
        };
        match inst.deserialize(bytes) {
            Ok(snap) => {
                // SAFETY: a valid slot (caller's contract).
                unsafe { store(slot, snap) };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// A function this FMU does not provide: an error saying `why`.
pub(crate) fn unsupported(c: *mut c_void, f: &str, why: &str) -> Status {
    with(c, f, |inst| inst.core().error(f, why))
}

/// A getter or setter of a type (`type_name`) the model has no variables of: with no
/// value references it does nothing; any value reference is an error naming it.
///
/// # Safety
/// `vr` holds `nvr` elements when non-null.
pub(crate) unsafe fn absent(
    c: *mut c_void,
    f: &str,
    type_name: &str,
    vr: *const u32,
    nvr: usize,
) -> Status {
    with(c, f, |inst| {
        let api = inst.core().api();
        // SAFETY: vr holds nvr elements when non-null.
        let Some(vr) = (unsafe { slice(inst, f, api.value_references, vr, nvr) }) else {
            return Status::Error;
        };
        match vr.first() {
            None => Status::Ok,
            Some(r) => {
                let m = format!("no {type_name} variable has value reference {r} (this FMU has no {type_name} variables)");
                inst.core().error(f, &m)
            }
        }
    })
}

/// Write `value` through the out pointer `out` of `f` (`what`, for the message).
///
/// # Safety
/// `out` is null or valid for a write.
pub(crate) unsafe fn put<T>(
    inst: &mut Component,
    f: &str,
    what: &str,
    out: *mut T,
    value: T,
) -> Status {
    if out.is_null() {
        return null(inst, f, what);
    }
    // SAFETY: a non-null out pointer, valid by the caller's contract.
    unsafe { *out = value };
    Status::Ok
}
