//! Offline packaging: the FMU zips and the SSP closed loop.
//!
//! - [`fmu`]: the estimator FMU (FMI 2.0 or 3.0, one library);
//! - [`plant`]: the plant FMU (the built-in simulator);
//! - [`ssp`]: the closed loop as an SSP 1.0 file;
//! - [`reference`]: the FMUs' reference page `docs/fmu.md`, generated from the same
//!   variable sources.

pub mod fmu;
pub mod plant;
pub mod reference;
pub mod ssp;
