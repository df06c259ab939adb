//! The built-in turbine simulator: a reduced aeroelastic plant that writes records in
//! OpenFAST's channel names, so the calibration reads them like OpenFAST's own.
//!
//! - [`plant`]: rotor, drivetrain, tower mode and per-element BEM on the rotating blades;
//! - [`control`]: what a controller measures and commands, and the actuators;
//! - [`controller`]: the built-in torque and gain-scheduled pitch control;
//! - [`discon`]: a Bladed-style controller library (`DISCON`, e.g. ROSCO) in the loop;
//! - [`steady`]: steady operating points;
//! - [`tower_forcing`]: the generalised force on the tower mode;
//! - [`run`]: time integration into an OpenFAST-named [`crate::io::Record`];
//! - [`validate`]: the simulator against an OpenFAST run on the same wind.

pub mod control;
pub mod controller;
pub mod discon;
pub mod plant;
pub mod run;
pub mod steady;
pub mod tower_forcing;
pub mod validate;

pub use control::{Actuators, Commands, Measurements, SimError, TurbineControl};
pub use run::{simulate, simulate_with, SimOptions};
