//! The FMI 2.0 co-simulation C front: the exported `fmi2*` functions, which convert the
//! C types and call the version-neutral core ([`crate::fmu`]).
//!
//! - `ffi`: the exported C functions, with `fmi3::ffi` the only `unsafe` code of the
//!   runtime.

#[allow(unsafe_code)]
pub(crate) mod ffi;
