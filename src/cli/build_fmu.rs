//! `towerwse build-fmu`.

use crate::calibration::Calibration;
use crate::package::fmu::{self, FmiVersion};
use std::path::PathBuf;

/// Arguments of `build-fmu`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Calibration file (default: the shipped default calibration of `--turbine`).
    #[arg(long, conflicts_with = "turbine")]
    calibration: Option<PathBuf>,
    /// Built-in turbine whose default calibration (`calibrations/<turbine>.json`,
    /// embedded) is packaged when no `--calibration` is given.
    #[arg(long, default_value = "windpact-1.5mw")]
    turbine: String,
    /// Output FMU file.
    #[arg(long, default_value = "TowerWSE.fmu")]
    out: PathBuf,
    /// The FMU's shared library (default: libtowerwse.so next to this executable).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Package the plant FMU instead: the built-in simulator of `--turbine` (a built-in
    /// name or a turbine file) under its own controller, in a turbulent wind (in the FMI
    /// version of `--fmi-version`).
    #[arg(long, conflicts_with = "calibration")]
    plant: bool,
    /// FMI version of the FMU: 2 (FMI 2.0) or 3 (FMI 3.0); both are co-simulation FMUs
    /// of the same model (estimator or plant), with the same shared library.
    #[arg(long, default_value = "2", value_parser = parse_version)]
    fmi_version: FmiVersion,
}

fn parse_version(s: &str) -> Result<FmiVersion, String> {
    match s {
        "2" | "2.0" => Ok(FmiVersion::Fmi2),
        "3" | "3.0" => Ok(FmiVersion::Fmi3),
        _ => Err(format!("FMI version `{s}`: must be 2 or 3")),
    }
}

/// Run `build-fmu`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    if a.plant {
        let turbine = super::load_turbine(&a.turbine)?;
        let lib = match a.library {
            Some(l) => l,
            None => fmu::find_plant_library()?,
        };
        crate::package::plant::build_plant_fmu_version(&turbine, &lib, &a.out, a.fmi_version)?;
        println!(
            "wrote {} (plant, FMI {}: turbine {}, step {} s)",
            a.out.display(),
            a.fmi_version.number(),
            turbine.name,
            crate::fmu::plant::variables::DEFAULT_STEP_SIZE_S
        );
        return Ok(());
    }
    let cal = match &a.calibration {
        Some(p) => Calibration::load(p)?,
        None => crate::defaults::calibration(&a.turbine)?,
    };
    let lib = match a.library {
        Some(l) => l,
        None => fmu::find_library()?,
    };
    fmu::build_fmu_version(&cal, &lib, &a.out, a.fmi_version)?;
    println!(
        "wrote {} (FMI {}, turbine {}, Ts = {} s, thrust estimator {})",
        a.out.display(),
        a.fmi_version.number(),
        cal.turbine.name,
        cal.tower_model.sample_time_s,
        cal.thrust_estimator.method.name()
    );
    Ok(())
}
