//! The shipped default calibrations (`calibrations/`, made from the built-in simulator
//! by `towerwse make-defaults`) scored on the shared OpenFAST runs, which were never
//! used to make them; and `build-fmu` packaging them.
//!
//! Against AeroDyn's rotor-averaged wind `RtVAvgxh` and thrust `RtAeroFxh`, after the
//! first 60 s (the start-up), with the calibration's 1 mm deflection sensor noise added.
//! Thresholds are the measured figures with a margin (the README lists the figures).

mod support;

use std::io::Read;
use std::process::Command;
use towerwse::estimator::Overrides;
use towerwse::io::ChannelMap;
use towerwse::pipeline::{self, Evaluation, Signals};

fn score(turbine: &str, run: &str) -> Option<Evaluation> {
    let path = support::shared(&format!("reference/openfast-runs/{run}.outb"))?;
    let cal = towerwse::defaults::calibration(turbine).unwrap();
    let s = Signals::read(&path, &ChannelMap::default(), 60.0).unwrap();
    let sigma = cal.thrust_estimator.deflection_noise_std_m;
    let s = s.with_deflection_noise(sigma, 77).unwrap();
    let e = pipeline::evaluate(&cal, &Overrides::default(), &s, 1.225).unwrap();
    eprintln!(
        "{turbine} on {run}: wind {} | thrust {} kN | valid {:.3}",
        e.wind,
        e.thrust.scaled(1e-3),
        e.valid_fraction
    );
    Some(e)
}

/// (max wind RMSE [m/s], min wind correlation, max |lag| [s], min thrust correlation)
fn check(e: &Evaluation, limits: (f64, f64, f64, f64)) {
    let (rmse, corr, lag, tcorr) = limits;
    assert!(e.wind.rmse <= rmse, "wind RMSE {} > {rmse}", e.wind.rmse);
    assert!(
        e.wind.correlation >= corr,
        "wind corr {} < {corr}",
        e.wind.correlation
    );
    assert!(
        e.wind.lag_s.abs() <= lag,
        "wind lag {} > {lag}",
        e.wind.lag_s
    );
    assert!(
        e.thrust.correlation >= tcorr,
        "thrust corr {} < {tcorr}",
        e.thrust.correlation
    );
    assert!(e.valid_fraction > 0.99, "valid {}", e.valid_fraction);
}

#[test]
fn windpact_default_on_openfast_runs() {
    if let Some(e) = score("windpact-1.5mw", "WP1.5MW/U08_B_s2001/U08_B_s2001") {
        check(&e, WP_U08);
    }
    if let Some(e) = score("windpact-1.5mw", "WP1.5MW/U14_B_s2003/U14_B_s2003") {
        check(&e, WP_U14);
    }
}

#[test]
fn nrel5mw_default_on_openfast_runs() {
    if let Some(e) = score("nrel-5mw", "NREL5MW/U08_B_s1001/U08_B_s1001") {
        check(&e, NREL_U08);
    }
    if let Some(e) = score("nrel-5mw", "NREL5MW/U14_B_s1003/U14_B_s1003") {
        check(&e, NREL_U14);
    }
}

/// `build-fmu` without a calibration packages the WindPACT default; with `--turbine
/// nrel-5mw` the 5 MW one; an unknown turbine is refused with the known ones named.
#[test]
fn build_fmu_packages_the_defaults() {
    let lib = towerwse::fmi2::package::find_library().expect("the cdylib is built by cargo test");
    let dir = tempfile::tempdir().unwrap();
    for (args, turbine) in [
        (vec![], "windpact-1.5mw"),
        (vec!["--turbine", "nrel-5mw"], "nrel-5mw"),
    ] {
        let fmu = dir.path().join(format!("{turbine}.fmu"));
        let out = Command::new(env!("CARGO_BIN_EXE_towerwse"))
            .arg("build-fmu")
            .args(&args)
            .arg("--library")
            .arg(&lib)
            .arg("--out")
            .arg(&fmu)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        let mut text = String::new();
        zip.by_name("resources/calibration.json")
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        let packaged = towerwse::calibration::Calibration::from_json(&text).unwrap();
        assert_eq!(packaged, towerwse::defaults::calibration(turbine).unwrap());
        assert_eq!(packaged.turbine.name, turbine);
    }
    let out = Command::new(env!("CARGO_BIN_EXE_towerwse"))
        .args(["build-fmu", "--turbine", "vestas-v52", "--out"])
        .arg(dir.path().join("x.fmu"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("nrel-5mw"), "{err}");
}

// Measured (README, "Default calibrations"; wind RMSE, corr, lag, thrust corr):
// WindPACT U08 0.406 0.936 0.36 0.977, U14 0.553 0.947 0.23 0.940;
// 5 MW U08 0.492 0.938 0.55 0.981, U14 0.622 0.927 0.45 0.887. Limits with a margin.
const WP_U08: (f64, f64, f64, f64) = (0.46, 0.92, 0.45, 0.96);
const WP_U14: (f64, f64, f64, f64) = (0.61, 0.93, 0.3, 0.92);
const NREL_U08: (f64, f64, f64, f64) = (0.55, 0.92, 0.62, 0.96);
const NREL_U14: (f64, f64, f64, f64) = (0.68, 0.91, 0.52, 0.86);
