//! The version-neutral FMU core: everything an instance is and does, written once, in safe
//! Rust. The FMI 2.0 and FMI 3.0 C fronts ([`crate::fmi2`], [`crate::fmi3`]) only convert
//! types and call into it, through the C boundary they share (`cabi`).
//!
//! - [`api`]: the names an FMI version uses in messages;
//! - [`variables`]: value references and the model descriptions, generated from
//!   `modelDescription/variables.json` by `build.rs`;
//! - [`admission`]: loading a calibration and building its estimator, as the FMU does;
//! - [`core`]: the instance machinery every model shares (status, logging, errors,
//!   allowed calls, start time, step checks);
//! - [`fsm`]: the state machine's allowed-call masks;
//! - [`instance`]: one estimator instance's semantics;
//! - [`component`]: the model an instance is of (estimator or plant), chosen by GUID;
//! - [`plant`]: the plant FMU (the built-in simulator; its instance needs the `plant`
//!   feature);
//! - [`snapshot`]: saved and serialised FMU states;
//! - [`resource`]: `fmuResourceLocation` decoding.

pub mod admission;
pub mod api;
pub mod component;
pub mod core;
pub mod fsm;
pub mod instance;
pub mod plant;
pub mod resource;
pub mod snapshot;
pub mod variables;
