//! # towerwse
//!
//! Rotor-effective wind speed estimation from the fore-aft deflection of a wind
//! turbine tower, delivered as an FMI 2.0 or FMI 3.0 co-simulation FMU (one shared
//! library serves both).
//!
//! Two online stages (see `docs/method.md` of the project), in [`estimator`]:
//! 1. [`estimator::thrust`]: thrust from deflection, with a Kalman filter plus recursive
//!    least squares (`kf-rls`) or an augmented Kalman filter (`akf`), on an identified
//!    [`model::TowerModel`];
//! 2. [`inverter`]: wind from thrust, inverting `T / (½ρπR⁴ω²) = Ct(λ, β)/λ²` for λ.
//!
//! The runtime (what the FMU's shared library holds) is [`model`], [`linalg`],
//! [`calibration`], [`estimator`], [`inverter`], [`fmu`], [`fmi2`] and [`fmi3`]. Everything else is the
//! offline half (identification, BEM, training, simulation, reports, the command line)
//! and is compiled only with the default-on `offline` feature; the FMU's library is
//! built without it. All `unsafe` code is in the C boundary of the FMI fronts (`cabi`,
//! `fmi2::ffi`, `fmi3::ffi`) and in the controller loader `sim::discon`; the rest of the
//! crate denies it. The `plant` feature (part of `offline`) adds the simulator's
//! numerics ([`aero`], [`wind`], [`sim`]) and the plant FMU ([`fmu::plant`]) to the
//! runtime, for the plant FMU's library.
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
