//! The main job, `towerwse demo`: the paper's method end to end on the default turbine
//! (WindPACT 1.5 MW), with the built-in simulator as the plant.
//!
//! 1. simulate calibration records over the operating range (turbulent, IEC class B),
//!    calibrate (identification and inverter training), and build the FMU;
//! 2. run the FMU through its C ABI on unseen records: a uniform wind varying in time
//!    (the paper's Figure 4) and two turbulent fields with shear, test 1 at the higher
//!    and test 2 at the lower turbulence intensity (the paper's Table 1);
//! 3. report the paper's tables (mean absolute thrust error, mean winds, the second stage
//!    alone) and RMSE, correlation and lag against the rotor-averaged wind;
//! 4. draw the paper's figures and write a report.

pub mod cases;
mod figures;
pub mod runner;

pub use cases::{Case, CaseResult, TestCase};

use crate::aero::turbine::Turbine;
use crate::fmi2::package;
use crate::io::ChannelMap;
use crate::pipeline::{self, CalibrateOptions, Signals};
use std::path::{Path, PathBuf};

/// Settings of the demo.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoOptions {
    /// Where everything is written.
    pub out_dir: PathBuf,
    /// Built-in turbine name or turbine file.
    pub turbine: String,
    /// Shorter records (for tests and a quick look).
    pub quick: bool,
    /// Standard deviation of the deflection sensor noise [m]: added (seeded) to the
    /// FMU's input in the test cases, and given to the calibration. Default
    /// [`DEFLECTION_NOISE_M`] on the command line.
    pub deflection_noise_std_m: f64,
}

/// Why the demo failed.
pub type DemoError = Box<dyn std::error::Error>;

/// Mean hub winds of the calibration records [m/s].
pub const CALIBRATION_WINDS_M_S: [f64; 8] = [5.0, 7.0, 9.0, 11.0, 13.0, 15.0, 17.0, 20.0];

/// Default standard deviation of the deflection sensor noise added to the FMU's input in
/// the test cases, and given to the calibration [m]: a tower-top position sensor of
/// millimetre class (the simulated deflection itself is noise-free).
pub const DEFLECTION_NOISE_M: f64 = 0.001;

/// Run the demo; prints its progress and results, writes files under `out_dir`.
pub fn run(opts: &DemoOptions) -> Result<(), DemoError> {
    let dir = &opts.out_dir;
    std::fs::create_dir_all(dir.join("records"))?;
    let turbine = Turbine::load(&opts.turbine)?;
    let sigma = opts.deflection_noise_std_m;
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(format!("--deflection-noise {sigma} m: must be finite and >= 0").into());
    }
    let (cal_len, test_len): (f64, f64) = if opts.quick {
        (150.0, 150.0)
    } else {
        (330.0, 630.0)
    };
    println!(
        "towerwse demo: {} ({} m rotor radius), deflection sensor noise {} mm",
        turbine.name,
        turbine.rotor.rotor_radius_m,
        1e3 * sigma
    );

    // 1. Calibration records.
    println!(
        "1. simulating {} calibration records of {cal_len} s",
        CALIBRATION_WINDS_M_S.len()
    );
    let mut signals = Vec::new();
    for (i, &v) in CALIBRATION_WINDS_M_S.iter().enumerate() {
        let case = Case::turbulent(v, None, 1000 + i as u64, cal_len);
        let rec = cases::simulate(&turbine, &case, true)?;
        let path = dir
            .join("records")
            .join(format!("calibration_{:02}ms.csv", v as u32));
        crate::io::write_csv(&rec, &path)?;
        let mut s =
            Signals::from_record(&rec.window(30.0, f64::INFINITY)?, &ChannelMap::default())?;
        s.path = path;
        signals.push(s);
    }
    println!("2. calibrating");
    let copts = CalibrateOptions {
        skip_start_s: 30.0,
        deflection_noise_std_m: opts.deflection_noise_std_m,
        ..CalibrateOptions::default()
    };
    let outcome = pipeline::calibrate(&turbine, &signals, &copts, &crate::cli::calibrate::step)?;
    let cal_path = dir.join("calibration.json");
    outcome.calibration.save(&cal_path)?;
    pipeline::report::write(&outcome, &dir.join("calibration-report"))?;
    crate::cli::calibrate::print_summary(&outcome);
    let fmu = dir.join("TowerWSE.fmu");
    package::build_fmu(&outcome.calibration, &package::find_library()?, &fmu)?;
    println!("   built {}", fmu.display());

    // 2. Unseen test records through the FMU.
    println!("3. running the FMU on unseen records");
    let tests = [
        TestCase {
            name: "uniform",
            title: "Uniform wind varying in time",
            case: Case::uniform_steps(test_len.min(450.0)),
            noise_seed: 7000,
        },
        TestCase {
            name: "test1",
            title: "Turbulent test 1 (higher TI)",
            case: Case::turbulent(15.0, Some(0.16), 7001, test_len),
            noise_seed: 7001,
        },
        TestCase {
            name: "test2",
            title: "Turbulent test 2 (lower TI)",
            case: Case::turbulent(11.0, Some(0.08), 7002, test_len),
            noise_seed: 7002,
        },
    ];
    let mut results = Vec::new();
    for t in &tests {
        let r = cases::run_case(
            &turbine,
            &outcome,
            &fmu,
            t,
            opts.deflection_noise_std_m,
            dir,
        )?;
        results.push(r);
    }
    cases::print_tables(&results);
    figures::write_all(&results, &outcome, dir)?;
    figures::write_report(&results, &outcome, dir)?;
    println!("wrote the report {}", dir.join("report.html").display());
    Ok(())
}

/// The file a test case's record is written to.
pub fn record_path(dir: &Path, name: &str) -> PathBuf {
    dir.join("records").join(format!("{name}.csv"))
}
