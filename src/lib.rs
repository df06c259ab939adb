//! # towerwse
//!
//! Rotor-effective wind speed estimation from the fore-aft deflection of a wind
//! turbine tower, delivered as an FMI 2.0 co-simulation FMU.
//!
//! Two online stages (see `METHOD.md` of the project):
//! 1. [`estimator`]: thrust from deflection, with a Kalman filter plus recursive least
//!    squares (`kf-rls`) or an augmented Kalman filter (`akf`), on an identified
//!    [`model::TowerModel`];
//! 2. [`inverter`]: wind from thrust, inverting `T / (½ρπR⁴ω²) = Ct(λ, β)/λ²` for λ.
#![warn(missing_docs)]
#![allow(rustdoc::broken_intra_doc_links)]

pub mod aero;
pub mod calibrate;
pub mod calibration;
pub mod cli;
pub mod demo;
pub mod estimator;
pub mod fmi2;
pub mod inverter;
pub mod io;
pub mod linalg;
pub mod model;
pub mod package;
pub mod report;
pub mod runner;
pub mod serde_matrix;
pub mod signal;
pub mod sim;
pub mod synthetic;
pub mod sysid;
pub mod wind;
pub mod wse;
