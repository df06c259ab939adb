//! The `towerwse` command line: the offline half (calibrate, package) and the demo.

mod build_fmu;
mod build_ssp;
pub mod calibrate;
mod demo;
mod discon_update;
mod evaluate;
mod import_turbine;
mod make_defaults;
mod simulate;
mod study;
mod validate_sim;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Rotor-effective wind speed estimation from tower deflection.
#[derive(Debug, Parser)]
#[command(name = "towerwse", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Package a calibration into an FMI 2.0 co-simulation FMU.
    BuildFmu(build_fmu::Args),
    /// Write the closed loop (plant FMU feeding the estimator FMU) as an SSP 1.0 file.
    BuildSsp(build_ssp::Args),
    /// Calibrate a turbine from simulation records: identification, BEM, inverter training.
    Calibrate(calibrate::CalibrateArgs),
    /// Identify the tower model alone.
    Identify(calibrate::IdentifyArgs),
    /// Write a copy of a ROSCO DISCON.IN (any 2.x) that the installed ROSCO runs.
    DisconUpdate(discon_update::Args),
    /// One initialisation of a controller library (used by discon-update).
    #[command(hide = true)]
    DisconProbe(discon_update::ProbeArgs),
    /// Import an OpenFAST deck (v3.x, v4, v5) into a turbine JSON.
    ImportTurbine(import_turbine::Args),
    /// Write the BEM Cp, Ct, Cq surfaces (ROSCO text format or CSV).
    RotorTable(calibrate::RotorTableArgs),
    /// Simulate the turbine in a turbulent, uniform or TurbSim wind.
    Simulate(simulate::Args),
    /// Controller study: ROSCO and the built-in controller with and without the estimate.
    Study(study::Args),
    /// Compare the simulator with OpenFAST runs on the same TurbSim wind.
    ValidateSim(validate_sim::Args),
    /// Score a packaged FMU on measured records (OpenFAST outputs) through its C ABI.
    Evaluate(evaluate::Args),
    /// Build the default FMU and run it through its C ABI on a built-in case.
    Demo(demo::Args),
    /// Make the shipped default calibrations (`calibrations/`) from the built-in simulator.
    MakeDefaults(make_defaults::Args),
}

/// Run the command line; errors are printed with their causes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::BuildFmu(a) => build_fmu::run(a),
        Command::BuildSsp(a) => build_ssp::run(a),
        Command::Demo(a) => demo::run(a),
        Command::MakeDefaults(a) => make_defaults::run(a),
        Command::Calibrate(a) => calibrate::run_calibrate(a),
        Command::Identify(a) => calibrate::run_identify(a),
        Command::DisconUpdate(a) => discon_update::run(a),
        Command::DisconProbe(a) => discon_update::run_probe(a),
        Command::ImportTurbine(a) => import_turbine::run(a),
        Command::RotorTable(a) => calibrate::run_rotor_table(a),
        Command::Simulate(a) => simulate::run(a),
        Command::ValidateSim(a) => validate_sim::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Study(a) => study::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            let mut src = e.source();
            while let Some(s) = src {
                eprintln!("  caused by: {s}");
                src = s.source();
            }
            ExitCode::FAILURE
        }
    }
}

pub use import_turbine::load_turbine;

/// Boxed error for the command line.
pub type CliError = Box<dyn std::error::Error>;
