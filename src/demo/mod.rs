//! The main job, `towerwse demo`: the paper's method end to end on the default turbine
//! (WindPACT 1.5 MW), with the built-in simulator as the plant.
//!
//! 1. package the shipped default calibration (`calibrations/<turbine>.json`, made by
//!    `towerwse make-defaults` from the built-in simulator) into the FMU, as `build-fmu`
//!    does;
//! 2. run the FMU through its C ABI on unseen records: a uniform wind varying in time
//!    (the paper's Figure 4) and two turbulent fields with shear, test 1 at the higher
//!    and test 2 at the lower turbulence intensity (the paper's Table 1);
//! 3. report the paper's tables (mean absolute thrust error, mean winds, the second stage
//!    alone) and RMSE, correlation and lag against the rotor-averaged wind;
//! 4. draw the paper's figures and write a report.

pub mod cases;
mod figures;

pub use cases::{Case, CaseResult, TestCase};

use crate::aero::turbine::Turbine;
use crate::calibration::Calibration;
use crate::inverter::TableInverter;
use crate::package::fmu;
use crate::pipeline;
use crate::train::rbf::RbfNetwork;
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
    /// FMU's input in the test cases. Default
    /// [`DEFLECTION_NOISE_M`] on the command line.
    pub deflection_noise_std_m: f64,
}

/// Why the demo failed.
pub type DemoError = Box<dyn std::error::Error>;

/// Default standard deviation of the deflection sensor noise added to the FMU's input in
/// the test cases [m] (the default calibrations are tuned for it): a tower-top position sensor of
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
    let test_len: f64 = if opts.quick { 150.0 } else { 630.0 };
    println!(
        "towerwse demo: {} ({} m rotor radius), deflection sensor noise {} mm",
        turbine.name,
        turbine.rotor.rotor_radius_m,
        1e3 * sigma
    );

    // 1. The shipped default calibration, packaged as `build-fmu --turbine NAME` does.
    println!(
        "1. packaging the default calibration (calibrations/{}.json)",
        turbine.name
    );
    let calibration = crate::defaults::calibration(&turbine.name)?;
    let cal_path = dir.join("calibration.json");
    calibration.save(&cal_path)?;
    let fmu = dir.join("TowerWSE.fmu");
    fmu::build_fmu(&calibration, &fmu::find_library()?, &fmu)?;
    println!(
        "   built {} (tower model of order {}, thrust estimator {})",
        fmu.display(),
        calibration.tower_model.order(),
        calibration.thrust_estimator.method.name()
    );
    println!("2. the second stage's references: the exact BEM table inverter and an RBF network");
    let refs = References::new(&turbine, calibration)?;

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
        let r = cases::run_case(&turbine, &refs, &fmu, t, opts.deflection_noise_std_m, dir)?;
        results.push(r);
    }
    cases::print_tables(&results);
    figures::write_all(&results, dir)?;
    figures::write_report(&results, &refs.calibration, dir)?;
    println!("wrote the report {}", dir.join("report.html").display());
    Ok(())
}

/// The calibration the FMU holds and the references its second stage is compared with
/// (the paper's Table 4).
#[derive(Debug, Clone)]
pub struct References {
    /// The packaged calibration.
    pub calibration: Calibration,
    /// Exact inversion of the turbine's BEM table.
    pub exact: TableInverter,
    /// A Gaussian RBF network trained on the same table.
    pub rbf: RbfNetwork,
}

impl References {
    /// The references for `calibration` on `turbine`.
    pub fn new(turbine: &Turbine, calibration: Calibration) -> Result<References, DemoError> {
        let table = pipeline::rotor_table(turbine)?;
        let exact =
            TableInverter::from_rotor_table(&table).map_err(|e| format!("the BEM table: {e}"))?;
        let (ds, _) = crate::train::dataset::dataset_from_table(
            &table,
            &crate::train::dataset::DatasetOptions {
                tsr_min: 1.5,
                tsr_max: 17.0,
                ct_min: Some(0.0),
                ..crate::train::dataset::DatasetOptions::default()
            },
        )?;
        let (rbf, _) =
            crate::train::rbf::train_rbf(&ds, &crate::train::rbf::RbfOptions::default())?;
        Ok(References {
            calibration,
            exact,
            rbf,
        })
    }
}

/// The file a test case's record is written to.
pub fn record_path(dir: &Path, name: &str) -> PathBuf {
    dir.join("records").join(format!("{name}.csv"))
}
