//! `towerwse build-fmu`.

use crate::calibration::{Calibration, ThrustMethod};
use crate::fmi2::package;
use std::path::PathBuf;

/// Arguments of `build-fmu`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Calibration file (default: the built-in default calibration).
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Output FMU file.
    #[arg(long, default_value = "TowerWSE.fmu")]
    out: PathBuf,
    /// The FMU's shared library (default: libtowerwse.so next to this executable).
    #[arg(long)]
    library: Option<PathBuf>,
}

/// The calibration packaged when none is given.
pub fn default_calibration() -> Calibration {
    crate::synthetic::calibration(ThrustMethod::Akf)
}

/// Run `build-fmu`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let cal = match &a.calibration {
        Some(p) => Calibration::load(p)?,
        None => default_calibration(),
    };
    let lib = match a.library {
        Some(l) => l,
        None => package::find_library()?,
    };
    package::build_fmu(&cal, &lib, &a.out)?;
    println!(
        "wrote {} (turbine {}, Ts = {} s, thrust estimator {})",
        a.out.display(),
        cal.turbine.name,
        cal.tower_model.sample_time_s,
        cal.thrust_estimator.method.name()
    );
    Ok(())
}
