//! The built-in turbine simulator: a reduced aeroelastic plant that writes records in
//! OpenFAST's channel names, so the calibration reads them like OpenFAST's own.
//!
//! - [`plant`]: rotor, drivetrain, tower mode and per-element BEM on the rotating blades;
//! - [`controller`]: torque and gain-scheduled pitch control;
//! - [`steady`]: steady operating points;
//! - [`tower_forcing`]: the generalised force on the tower mode;
//! - [`run`]: time integration into an OpenFAST-named [`crate::io::Record`];
//! - [`validate`]: the simulator against an OpenFAST run on the same wind.

pub mod controller;
pub mod plant;
pub mod run;
pub mod steady;
pub mod tower_forcing;
pub mod validate;

pub use run::{simulate, SimOptions};
