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
    let dir = tempfile::tempdir().unwrap();
    for (args, turbine) in [
        (vec![], "windpact-1.5mw"),
        (vec!["--turbine", "nrel-5mw"], "nrel-5mw"),
    ] {
        let fmu = build_fmu(dir.path(), &args, turbine);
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

// Measured (README, "Default calibrations"; wind RMSE, corr, lag, thrust corr), the fused
// defaults (both with the filter's own thrust and a wind notch) with 1 mm of deflection
// noise added: WindPACT U08 0.252 0.972 0.41 0.981, U14 0.343 0.981 0.25 0.960; 5 MW U08
// 0.371 0.960 0.22 0.992, U14 0.457 0.951 0.22 0.935. Limits with a margin. The WindPACT's
// U08 lag is over issue 8's 0.3 s: its cross-correlation with the truth is flat from 0.2
// to 0.5 s (0.9779 at 0.20 s, 0.9792 at the 0.40 s peak), and this default's peak falls
// at its far end (README, "Default calibrations").
const WP_U08: (f64, f64, f64, f64) = (0.30, 0.96, 0.45, 0.96);
const WP_U14: (f64, f64, f64, f64) = (0.38, 0.97, 0.29, 0.95);
const NREL_U08: (f64, f64, f64, f64) = (0.41, 0.95, 0.26, 0.97);
const NREL_U14: (f64, f64, f64, f64) = (0.50, 0.94, 0.26, 0.91);

/// `build-fmu ARGS` run as a user runs it, into `dir/NAME.fmu`.
fn build_fmu(dir: &std::path::Path, args: &[&str], name: &str) -> std::path::PathBuf {
    let lib = towerwse::package::fmu::find_library().expect("the cdylib is built by cargo test");
    let fmu = dir.join(format!("{name}.fmu"));
    let out = Command::new(env!("CARGO_BIN_EXE_towerwse"))
        .arg("build-fmu")
        .args(args)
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
    fmu
}

/// The default FMU of `turbine` (`build-fmu --turbine T`) in `dir`.
fn default_fmu(dir: &std::path::Path, turbine: &str) -> std::path::PathBuf {
    build_fmu(dir, &["--turbine", turbine], turbine)
}

/// The packaged default FMUs, run through their C ABI over the whole of each shared
/// OpenFAST run (start-up included, no added noise) and scored from 60 s on: what a
/// user's fmpy script or `towerwse evaluate` sees. Limits: (max wind RMSE [m/s], min
/// wind corr., max |lag| [s], min thrust corr.), the measured figures with a margin.
#[test]
fn packaged_default_fmus_on_openfast_runs() {
    use towerwse::evaluate::score_fmu;
    // Measured (wind RMSE, corr, lag, thrust corr), the fused defaults: WindPACT U08 0.247
    // 0.974 0.41 0.988, U14 0.337 0.982 0.25 0.968; 5 MW U08 0.368 0.960 0.22 0.992, U14
    // 0.453 0.952 0.22 0.945. Only the WindPACT's U08 lag limit is above issue 8's target,
    // 0.3 s (see WP_U08 above).
    let cases = [
        (
            "windpact-1.5mw",
            "WP1.5MW/U08_B_s2001/U08_B_s2001",
            (0.30, 0.96, 0.45, 0.96),
        ),
        (
            "windpact-1.5mw",
            "WP1.5MW/U14_B_s2003/U14_B_s2003",
            (0.38, 0.97, 0.29, 0.95),
        ),
        (
            "nrel-5mw",
            "NREL5MW/U08_B_s1001/U08_B_s1001",
            (0.41, 0.95, 0.26, 0.97),
        ),
        (
            "nrel-5mw",
            "NREL5MW/U14_B_s1003/U14_B_s1003",
            (0.50, 0.94, 0.26, 0.93),
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (turbine, run, (rmse, corr, lag, tcorr)) in cases {
        let Some(path) = support::shared(&format!("reference/openfast-runs/{run}.outb")) else {
            continue;
        };
        let fmu = default_fmu(dir.path(), turbine);
        let s = Signals::read(&path, &ChannelMap::default(), 0.0).unwrap();
        let e = score_fmu(&fmu, &s, 1.225, 60.0, &[]).unwrap();
        eprintln!(
            "{turbine} FMU on {run}: wind {} | thrust {} kN | valid {:.3}",
            e.wind,
            e.thrust.scaled(1e-3),
            e.valid_fraction
        );
        assert!(e.wind.rmse <= rmse, "{run}: wind RMSE {}", e.wind.rmse);
        assert!(
            e.wind.correlation >= corr,
            "{run}: corr {}",
            e.wind.correlation
        );
        assert!(e.wind.lag_s.abs() <= lag, "{run}: lag {}", e.wind.lag_s);
        assert!(
            e.thrust.correlation >= tcorr,
            "{run}: thrust {}",
            e.thrust.correlation
        );
        assert_eq!(e.valid_fraction, 1.0, "{run}");
        // The FMU ran over the whole record: one output per input sample.
        assert_eq!(e.outputs.wind_speed_m_s.len(), s.len());
    }
}

/// `towerwse evaluate` prints the per-record table and writes its report; `--set` reaches
/// the FMU; a missing FMU, an unknown parameter and a scored window past the record's end
/// are refused by name.
#[test]
fn evaluate_command_scores_an_fmu_and_refuses_bad_input() {
    let Some(run) = support::shared("reference/openfast-runs/WP1.5MW/U14_B_s2003/U14_B_s2003.outb")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu = default_fmu(dir.path(), "windpact-1.5mw");
    let evaluate = |extra: &[&str], fmu: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_towerwse"))
            .arg("evaluate")
            .arg("--fmu")
            .arg(fmu)
            .arg("--data")
            .arg(&run)
            .args(extra)
            .output()
            .unwrap()
    };
    let report = dir.path().join("report");
    let out = evaluate(&["--out-dir", report.to_str().unwrap()], &fmu);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find(|l| l.starts_with("| U14_B_s2003 |"))
        .unwrap_or_else(|| panic!("no row for the record in:\n{text}"));
    let rmse: f64 = line.split('|').nth(2).unwrap().trim().parse().unwrap();
    assert!(rmse > 0.0 && rmse < 0.6, "{line}");
    assert!(report.join("report.md").is_file());
    assert!(report.join("U14_B_s2003_time_series.png").is_file());
    let csv = std::fs::read_to_string(report.join("U14_B_s2003.csv")).unwrap();
    assert_eq!(csv.lines().count(), 660 * 80 + 2, "header + every sample");

    let missing = dir.path().join("nope.fmu");
    let out = evaluate(&[], &missing);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("nope.fmu"), "{err}");
    let out = evaluate(&["--set", "rotor_radius=40"], &fmu);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("`rotor_radius` is not a real parameter"),
        "{err}"
    );
    // A parameter set before initialisation reaches the FMU: a ten times larger
    // deflection noise (the fused filter's measurement noise) changes the estimate.
    let out = evaluate(&["--set", "deflection_noise_std=0.01"], &fmu);
    let noisy = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let row = |t: &str| {
        t.lines()
            .find(|l| l.starts_with("| U14"))
            .map(str::to_string)
    };
    assert_ne!(row(&noisy), row(&text), "{noisy}");
    let out = evaluate(&["--score-from", "5000"], &fmu);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--score-from"),
        "{err}"
    );
}
