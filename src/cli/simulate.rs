//! `towerwse simulate`.

use crate::sim::discon::{Discon, DisconParameters};
use crate::sim::run::to_record;
use crate::sim::{simulate, simulate_with, Actuators, SimOptions};
use crate::wind::source::WindSource;
use crate::wind::turbulence::{GridSpec, TurbulenceConfig, TurbulenceLevel};
use crate::wind::uniform::UniformWind;
use crate::wind::IecTurbulenceClass;
use std::path::PathBuf;

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in turbine name or turbine file.
    #[arg(long, default_value = "windpact-1.5mw")]
    turbine: String,
    /// Mean hub-height wind speed [m/s].
    #[arg(long, default_value_t = 12.0)]
    wind_speed: f64,
    /// Turbulence intensity [1] (default: IEC class given by --iec-class).
    #[arg(long)]
    turbulence_intensity: Option<f64>,
    /// IEC turbulence class (A, B, C) of the normal turbulence model.
    #[arg(long, default_value = "B")]
    iec_class: String,
    /// Power-law shear exponent.
    #[arg(long, default_value_t = 0.2)]
    shear: f64,
    /// Grid points per side of the turbulent field.
    #[arg(long, default_value_t = 15)]
    grid: usize,
    /// Random seed of the turbulence.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulated time [s].
    #[arg(long, default_value_t = 660.0)]
    duration: f64,
    /// Time step and output interval [s].
    #[arg(long, default_value_t = 0.0125)]
    dt: f64,
    /// Uniform wind, constant at --wind-speed (no turbulence).
    #[arg(long, conflicts_with_all = ["steps", "wind_file", "hub_series"])]
    uniform: bool,
    /// The paper's uniform staircase 8 → 16 → 8 m/s.
    #[arg(long)]
    steps: bool,
    /// A hub-height time series (CSV: time [s], speed [m/s]) as uniform wind.
    #[arg(long)]
    hub_series: Option<PathBuf>,
    /// A TurbSim full field (.bts, or Bladed-style .wnd with its .sum beside it).
    #[arg(long)]
    wind_file: Option<PathBuf>,
    /// A Bladed-style controller library (`DISCON`, e.g. ROSCO's libdiscon.so) in place
    /// of the built-in controller.
    #[arg(long, requires = "controller_input")]
    controller: Option<PathBuf>,
    /// The controller's input file (e.g. ROSCO's DISCON.IN).
    #[arg(long, requires = "controller")]
    controller_input: Option<PathBuf>,
    /// Output: `.out` for OpenFAST text, anything else CSV.
    #[arg(long, default_value = "simulation.csv")]
    out: PathBuf,
}

/// Run `simulate`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let turbine = super::load_turbine(&a.turbine)?;
    let field;
    let full_field;
    let uniform;
    let wind: &dyn WindSource = if let Some(p) = &a.wind_file {
        // The file's own time placement (InflowWind's), so that this run sees the wind an
        // OpenFAST run on the same file sees, at the same time.
        full_field = crate::io::FullField::read(p)?;
        full_field.field.validate()?;
        &full_field
    } else if a.steps || a.uniform || a.hub_series.is_some() {
        uniform = if a.steps {
            UniformWind::paper_steps()
        } else if let Some(p) = &a.hub_series {
            UniformWind::from_csv(p)?
        } else {
            UniformWind::constant(a.wind_speed)?
        }
        .with_shear(turbine.rotor.hub_height_m, a.shear)?;
        &uniform
    } else {
        let level = match a.turbulence_intensity {
            Some(ti) => TurbulenceLevel::Intensity(ti),
            None => TurbulenceLevel::Iec(match a.iec_class.to_ascii_uppercase().as_str() {
                "A" => IecTurbulenceClass::A,
                "B" => IecTurbulenceClass::B,
                "C" => IecTurbulenceClass::C,
                other => return Err(format!("--iec-class {other}: expected A, B or C").into()),
            }),
        };
        let mut cfg = TurbulenceConfig::new(
            turbine.rotor.hub_height_m,
            a.wind_speed,
            level,
            GridSpec::for_rotor(2.0 * turbine.rotor.rotor_radius_m, a.grid),
        );
        cfg.shear_exponent = a.shear;
        cfg.seed = a.seed;
        cfg.dt_s = 0.05;
        cfg.nt = ((a.duration + 5.0) / cfg.dt_s).ceil() as usize;
        cfg.nt += cfg.nt % 2;
        eprintln!(
            "  - generating the turbulent field ({0} × {0} points)",
            a.grid
        );
        field = cfg.generate()?;
        &field
    };
    let v0 = wind.hub_speed(0.0).max(1.0);
    let opts = SimOptions {
        duration_s: a.duration,
        dt_s: a.dt,
        initial_wind_m_s: v0,
        progress: true,
    };
    let rec = match (&a.controller, &a.controller_input) {
        (Some(lib), Some(input)) => {
            // The library's own logs (ROSCO: <root>.RO.dbg) go beside the output.
            let root = a.out.with_extension("SrvD");
            let mut discon = Discon::load(
                lib,
                input,
                &root,
                DisconParameters::for_turbine(&turbine, a.dt),
            )?;
            let samples = simulate_with(&turbine, wind, &opts, &mut discon, &Actuators::direct())?;
            for w in &discon.warnings {
                eprintln!("  controller: {w}");
            }
            to_record(&samples)
        }
        _ => simulate(&turbine, wind, &opts)?,
    };
    if a.out.extension().is_some_and(|e| e == "out") {
        crate::io::write_out(&rec, &a.out)?;
    } else {
        crate::io::write_csv(&rec, &a.out)?;
    }
    println!(
        "wrote {} ({} samples, {} channels)",
        a.out.display(),
        rec.time_s.len(),
        rec.channels.len()
    );
    Ok(())
}
