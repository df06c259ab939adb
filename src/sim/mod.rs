//! The built-in turbine simulator: a reduced aeroelastic plant that writes records in
//! OpenFAST's channel names, so the calibration reads them like OpenFAST's own.
//!
//! - [`plant`]: rotor, drivetrain, tower mode and per-element BEM on the rotating blades;
//! - [`controller`]: torque and gain-scheduled pitch control;
//! - [`steady`]: steady operating points;
//! - [`run`]: time integration into an OpenFAST-named [`crate::io::Record`].

pub mod controller;
pub mod plant;
pub mod run;
pub mod steady;

pub use run::{simulate, SimOptions};
