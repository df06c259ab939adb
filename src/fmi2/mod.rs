//! The FMI 2.0 co-simulation interface, and the instance semantics it shares with the
//! FMI 3.0 one ([`crate::fmi3`]: only the C ABI differs).
//!
//! - [`api`]: the names an FMI version uses in messages;
//! - [`variables`]: value references and the model description, generated from
//!   `modelDescription/variables.json` by `build.rs`;
//! - [`admission`]: loading a calibration and building its estimator, as the FMU does;
//! - [`fsm`]: the state machine's allowed-call masks;
//! - [`instance`]: one instance's semantics in safe Rust;
//! - [`component`]: the model an instance is of (estimator or plant), chosen by GUID;
//! - [`plant`]: the plant FMU (the built-in simulator; its instance needs the `plant`
//!   feature);
//! - [`snapshot`]: saved and serialised FMU states;
//! - [`resource`]: `fmuResourceLocation` decoding;
//! - `ffi`: the exported C functions, with `fmi3::ffi` the only `unsafe` code of the
//!   runtime;
//! - [`package`] (offline): writing the FMU zip.

pub mod admission;
pub mod api;
pub mod component;
#[allow(unsafe_code)]
pub(crate) mod ffi;
pub mod fsm;
pub mod instance;
#[cfg(feature = "offline")]
pub mod package;
pub mod plant;
pub mod resource;
pub mod snapshot;
pub mod variables;
