//! Write the synthetic test calibration (the 0.4 Hz tower and analytic rotor of the test
//! support) to a file, for the FMU tests in `fmu-tests/`, which compare the FMU with a
//! numpy model of the same tower.
//!
//! `cargo run --release --example synthetic_calibration -- OUT.json [akf|kf-rls|fused]`
//! (`fused`: with the fused section of the analytic rotor and drivetrain).

#[path = "../tests/support/synthetic.rs"]
mod synthetic;

use std::process::ExitCode;
use towerwse::calibration::ThrustMethod;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first() else {
        eprintln!("usage: synthetic_calibration OUT.json [akf|kf-rls|fused]");
        return ExitCode::FAILURE;
    };
    let method = match args.get(1).map(|s| s.parse::<ThrustMethod>()) {
        None => ThrustMethod::Akf,
        Some(Ok(m)) => m,
        Some(Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let cal = if method == ThrustMethod::Fused {
        synthetic::fused_calibration()
    } else {
        synthetic::calibration(method)
    };
    match cal.save(std::path::Path::new(out)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
