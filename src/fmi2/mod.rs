//! The FMI 2.0 co-simulation C front: the exported `fmi2*` functions, which convert the
//! C types and call the shared C boundary (`cabi`) over the version-neutral core
//! ([`crate::fmu`]).
//!
//! - `ffi`: the exported C functions (`unsafe`, with `cabi`, `fmi3::ffi` and
//!   `sim::discon` the only `unsafe` code of the crate).

#[allow(unsafe_code)]
pub(crate) mod ffi;
