//! The `towerwse` command line: the offline half (calibrate, package) and the demo.

mod build_fmu;
mod demo;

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
    /// Build the default FMU and run it through its C ABI on a built-in case.
    Demo(demo::Args),
}

/// Run the command line; errors are printed with their causes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::BuildFmu(a) => build_fmu::run(a),
        Command::Demo(a) => demo::run(a),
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

/// Boxed error for the command line.
pub type CliError = Box<dyn std::error::Error>;
