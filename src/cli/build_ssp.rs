//! `towerwse build-ssp`.

use crate::calibration::Calibration;
use crate::package::fmu;
use crate::package::plant::build_plant_fmu;
use crate::package::ssp::{write_ssp, Experiment};
use std::path::PathBuf;

/// Arguments of `build-ssp`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in turbine name (or turbine file for the plant; then give --calibration).
    #[arg(long, default_value = "windpact-1.5mw")]
    turbine: String,
    /// The estimator's calibration (default: the shipped default of `--turbine`).
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Mean hub-height wind speed of the plant [m/s].
    #[arg(long, default_value_t = 14.0)]
    wind_speed: f64,
    /// Turbulence intensity of the plant's wind [1].
    #[arg(long, default_value_t = 0.14)]
    turbulence_intensity: f64,
    /// Power-law shear exponent [1].
    #[arg(long, default_value_t = 0.2)]
    shear: f64,
    /// Turbulence seed.
    #[arg(long, default_value_t = 1)]
    seed: i32,
    /// Stop time of the default experiment and length of the wind [s].
    #[arg(long, default_value_t = 300.0)]
    duration: f64,
    /// Output SSP file.
    #[arg(long, default_value = "closed-loop.ssp")]
    out: PathBuf,
}

/// Run `build-ssp`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let turbine = super::load_turbine(&a.turbine)?;
    let cal = match &a.calibration {
        Some(p) => Calibration::load(p)?,
        None => crate::defaults::calibration(&a.turbine)?,
    };
    let ts = cal.tower_model.sample_time_s;
    let dt = crate::fmu::plant::variables::DEFAULT_STEP_SIZE_S;
    let k = (ts / dt).round();
    if k < 1.0 || (ts - k * dt).abs() > 1e-9 * ts {
        return Err(format!(
            "the calibration's sample time Ts = {ts} s is not a multiple of the plant's step {dt} s"
        )
        .into());
    }
    let e = Experiment {
        mean_wind_speed_m_s: a.wind_speed,
        turbulence_intensity: a.turbulence_intensity,
        shear_exponent: a.shear,
        seed: a.seed,
        duration_s: a.duration,
        step_size_s: ts,
    };
    // Refuse what the plant FMU would refuse, by the same checks.
    crate::sim::cosim::TurbulentWind {
        mean_wind_speed_m_s: e.mean_wind_speed_m_s,
        turbulence_intensity: e.turbulence_intensity,
        shear_exponent: e.shear_exponent,
        seed: u64::try_from(e.seed).map_err(|_| format!("--seed {}: must be ≥ 0", e.seed))?,
        grid_points: 15,
        duration_s: e.duration_s,
    }
    .validate()?;
    let dir = tempfile_dir(&a.out)?;
    let plant_fmu = dir.join("plant.fmu");
    let estimator_fmu = dir.join("estimator.fmu");
    let result = (|| -> Result<(), super::CliError> {
        build_plant_fmu(&turbine, &fmu::find_plant_library()?, &plant_fmu)?;
        fmu::build_fmu(&cal, &fmu::find_library()?, &estimator_fmu)?;
        write_ssp(&e, &plant_fmu, &estimator_fmu, &a.out)?;
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result?;
    println!(
        "wrote {} (plant: turbine {}, {} m/s, TI {}, seed {}; estimator: calibration of {}, Ts = {ts} s; {} s)",
        a.out.display(),
        turbine.name,
        e.mean_wind_speed_m_s,
        e.turbulence_intensity,
        e.seed,
        cal.turbine.name,
        e.duration_s
    );
    Ok(())
}

/// A scratch folder beside the output for the two FMUs.
fn tempfile_dir(out: &std::path::Path) -> Result<PathBuf, super::CliError> {
    let parent = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| std::path::Path::new("."));
    let dir = parent.join(format!(".towerwse-ssp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(dir)
}
