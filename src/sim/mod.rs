//! The built-in turbine simulator: a reduced aeroelastic plant that writes records in
//! OpenFAST's channel names, so the calibration reads them like OpenFAST's own.
//!
//! - [`plant`]: rotor, drivetrain, tower mode, blade flap modes and per-element BEM on the
//!   rotating blades;
//! - [`blade_mode`]: the blade's first flapwise mode from its structure;
//! - [`control`]: what a controller measures and commands, and the actuators;
//! - [`controller`]: the built-in torque and gain-scheduled pitch control;
//! - [`discon`]: a Bladed-style controller library (`DISCON`, e.g. ROSCO) in the loop;
//! - [`steady`]: steady operating points;
//! - [`tower_forcing`]: the generalised force on the tower mode;
//! - [`cosim`]: the closed loop stepped from outside, one communication step at a time
//!   (the plant FMU's numerics);
//! - [`run`]: time integration into an OpenFAST-named [`crate::io::Record`];
//! - [`discon_update`]: a ROSCO `DISCON.IN` of an older 2.x brought to the installed ROSCO.
//! - [`validate`]: the simulator against an OpenFAST run on the same wind;
//!   [`validate_report`]: its tables, figures and report.
//!
//! With the `plant` feature alone (the plant FMU's library) only the numerics are
//! compiled; `discon`, `run` and `validate` need `offline`.

pub mod blade_mode;
pub mod control;
pub mod controller;
pub mod cosim;
#[cfg(feature = "offline")]
pub mod discon;
#[cfg(feature = "offline")]
pub mod discon_update;
pub mod plant;
#[cfg(feature = "offline")]
pub mod run;
pub mod steady;
pub mod tower_forcing;
#[cfg(feature = "offline")]
pub mod validate;
#[cfg(feature = "offline")]
pub mod validate_report;

pub use control::{Actuators, Commands, Measurements, SimError, TurbineControl};
#[cfg(feature = "offline")]
pub use run::{simulate, simulate_with, SimOptions};
