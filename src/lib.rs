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

pub mod aero;
pub mod inverter;
pub mod io;
pub mod linalg;
pub mod model;
pub mod serde_matrix;
pub mod wind;
