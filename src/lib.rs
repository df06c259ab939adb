//! # towerwse
//!
//! Rotor-effective wind speed of a wind turbine from the fore-aft motion of its tower,
//! delivered as an FMI 2.0 or FMI 3.0 co-simulation FMU (one shared library serves both).
//! This page is the map of the crate; the project's `README.md` is the user's front door,
//! `docs/method.md` gives the equations as implemented, `docs/fmu.md` the FMU's variables.
//!
//! # Where to start
//!
//! - **Running the estimator** in Rust: [`calibration::Calibration::load`] a calibration
//!   file (or [`defaults::calibration`] a shipped one), build an
//!   [`estimator::WindSpeedEstimator::new`] from it (with default
//!   [`estimator::Overrides`]: the calibration's settings), and call
//!   [`estimator::WindSpeedEstimator::step`] once per sample with
//!   [`estimator::Measurements`] (SI: m, rad/s, rad, N·m, kg/m³); it returns
//!   [`estimator::Estimates`] (wind speed in m/s, thrust in N, `valid`). This is exactly
//!   what the FMU runs.
//! - **Making a calibration**: [`pipeline::calibrate`] (the `towerwse calibrate` command)
//!   from records read by [`pipeline::Signals::read`] and a [`aero::turbine::Turbine`].
//! - **Packaging and running FMUs**: [`package::fmu`] writes the estimator FMU,
//!   [`package::plant`] the plant FMU, [`package::ssp`] the closed loop; [`evaluate`]
//!   runs a packaged FMU through its C ABI and scores it.
//! - **The command line**: [`cli`] (`towerwse --help`).
//!
//! # Layers
//!
//! **Runtime** (what the FMU's shared library holds; built with `--no-default-features`):
//! - [`model`]: the identified tower model [`model::TowerModel`] in innovation form;
//!   [`linalg`]: eigenvalues, positive-definiteness, the discrete Riccati equation.
//! - [`calibration`]: the calibration file [`calibration::Calibration`] (schema, loading,
//!   plausibility bounds; every refusal names the field).
//! - [`estimator`]: the online estimator. Stage 1, thrust from the tower
//!   ([`estimator::thrust`]: `kf-rls` and `akf`); stage 2, wind from thrust
//!   ([`inverter`]: an MLP or an exact table inversion of `Ct(λ, β)/λ²`); or both at once
//!   in the default [`estimator::fused`] extended Kalman filter (tower, rotor speed, wind
//!   and thrust bias in one state, on the BEM surfaces of [`estimator::aero_surface`],
//!   with the blade-passing notch of [`estimator::notch`]).
//! - [`fmu`]: the version-neutral FMU core: [`fmu::instance::Instance`] (state machine,
//!   inputs, steps, saved states), its variables generated from
//!   `modelDescription/variables.json` ([`fmu::variables`]), and the plant FMU
//!   ([`fmu::plant`], feature `plant`). [`fmi2`] and [`fmi3`] are the C fronts over it;
//!   the C boundary they share (handles, arrays, C strings, panics) is `cabi`. Those three
//!   and the controller loader [`sim::discon`] hold all the `unsafe` code.
//!
//! **Offline** (the default `offline` feature): [`io`] reads OpenFAST, TurbSim and CSV
//! records; [`sysid`] identifies the tower model (N4SID); [`aero`] holds the turbine
//! format, the OpenFAST deck importer and BEM; [`train`] trains the inverter;
//! [`pipeline`] is the calibration pipeline and its cross-record validation; [`sim`] and
//! [`wind`] are the built-in simulator and its turbulent winds (also in the plant FMU,
//! feature `plant`); [`defaults`] the shipped calibrations and their recipe; [`study`]
//! the controller study; [`demo`] the main job; [`report`] figures and reports;
//! [`signal`] the metrics (RMSE, correlation, lag, spectra).
//!
//! Units are SI inside. Nothing crosses the FFI as a panic: every exported function
//! catches them and returns an FMI error status.
#![warn(missing_docs)]
#![deny(unsafe_code)]
#![allow(rustdoc::broken_intra_doc_links)]

// The C boundary both FMI fronts share (pointer, string and FMU-state conversion,
// panic catching): with `fmi2::ffi`, `fmi3::ffi` and `sim::discon`, the crate's only
// `unsafe` code.
#[allow(unsafe_code)]
mod cabi;
pub mod calibration;
pub mod estimator;
pub mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod inverter;
pub mod linalg;
pub mod model;
pub mod serde_matrix;

#[cfg(feature = "plant")]
pub mod aero;
#[cfg(feature = "offline")]
pub mod cli;
#[cfg(feature = "offline")]
pub mod defaults;
#[cfg(feature = "offline")]
pub mod demo;
#[cfg(feature = "offline")]
pub mod evaluate;
#[cfg(feature = "offline")]
pub mod io;
#[cfg(feature = "offline")]
pub mod package;
#[cfg(feature = "offline")]
pub mod pipeline;
#[cfg(feature = "offline")]
pub mod report;
#[cfg(feature = "offline")]
pub mod signal;
#[cfg(feature = "plant")]
pub mod sim;
#[cfg(feature = "offline")]
pub mod study;
#[cfg(feature = "offline")]
pub mod sysid;
// Test support shared with `tests/` (the synthetic tower); not part of the product. Its
// `towerwse::` paths resolve inside the crate through the alias.
#[cfg(all(test, feature = "offline"))]
extern crate self as towerwse;
#[cfg(all(test, feature = "offline"))]
#[path = "../tests/support/synthetic.rs"]
pub(crate) mod synthetic;
#[cfg(feature = "offline")]
pub mod train;
#[cfg(feature = "plant")]
pub mod wind;
