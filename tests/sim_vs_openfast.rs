//! The built-in simulator against OpenFAST v5 runs on the same TurbSim fields
//! (`../shared/reference/openfast-runs`, see its README §9–10).
//!
//! Each test simulates the first few minutes of one case and compares after the start-up
//! transients. The tolerances follow from what the two models share and what they do not:
//!
//! * Wind: both sample the same `.bts` with the same Taylor placement (InflowWind's), so the
//!   rotor-averaged wind must follow OpenFAST's in time (correlation > 0.95 for a 60 s+
//!   window, RMS well under the turbulence σ). What is left differs only by the node
//!   positions (blade flap, tower shadow in AeroDyn) and the azimuth phase.
//! * WindPACT: the same controllers as the OpenFAST deck (ServoDyn's simple torque law,
//!   `PitchCntrl_ACH` gains), no dynamic inflow in either: mean rotor speed within 3 %
//!   (rated speed is the controller's set point; below rated the torque law and Cp fix
//!   the tip-speed ratio), mean thrust within 8 % (BEM against AeroDyn's BEM on the same
//!   blade and polars; the rigid blades of ours are the largest difference), mean tower-top
//!   deflection within 10 % (the thrust error plus the one-mode tower against ElastoDyn's
//!   two), and the tower peak of TTDspFA within 7 % of OpenFAST's. (The peak of a 240 s
//!   Welch PSD moves with the forcing's spectrum: OpenFAST's own peaks for the one tower
//!   are 0.3745 Hz above rated and 0.4140 Hz below. Ours, with the aerodynamic tilt
//!   moment on the tower, are 0.3935 and 0.3887 Hz, +5.1 % and −6.1 %, while the coupled
//!   tower-and-flap frequency at rest is 0.4051 Hz against ElastoDyn's linearised 0.4046 Hz,
//!   `sim::blade_mode` tests; without the tilt moment 0.3901 and 0.4031 Hz.)
//! * NREL 5 MW: OpenFAST ran ROSCO (wind-speed-estimator TSR tracking below rated, peak
//!   shaving near rated) and dynamic inflow; ours has a `k ω²` torque law and the same PI
//!   gains, quasi-steady BEM. So only the means are held tightly: rotor speed within 5 %,
//!   thrust within 12 % below rated (ours tracks a slightly higher tip-speed ratio) and 8 %
//!   above, pitch within 1.5° above rated, tower-top deflection within 12–15 %.
//!
//! When the shared folder is absent the tests print why and pass.

use std::path::PathBuf;

use towerwse::aero::turbine::Turbine;
use towerwse::io::{FullField, Record};
use towerwse::sim::validate::{validate_case, Comparison, ValidateOptions};

/// The case folder under `../shared` (or `../../shared` from a worktree).
fn case_dir(turbine_dir: &str, case: &str) -> Option<PathBuf> {
    let roots = [
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/reference/openfast-runs"
        ),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/reference/openfast-runs"
        ),
    ];
    for root in roots {
        let p = PathBuf::from(root).join(turbine_dir).join(case);
        if p.join(format!("{case}.outb")).is_file() && p.join(format!("{case}.bts")).is_file() {
            return Some(p);
        }
    }
    eprintln!(
        "skipped: OpenFAST run {turbine_dir}/{case} not found under {roots:?} (the shared reference folder is absent)"
    );
    None
}

/// Simulates `duration_s` of the case and compares after `skip_s`.
fn run(turbine: &str, dir: &str, case: &str, duration_s: f64, skip_s: f64) -> Option<Comparison> {
    let d = case_dir(dir, case)?;
    let t = Turbine::builtin(turbine).unwrap();
    let of = Record::read(d.join(format!("{case}.outb"))).unwrap();
    let wind = FullField::read(d.join(format!("{case}.bts"))).unwrap();
    let mut opts = ValidateOptions::for_turbine(&t);
    opts.duration_s = Some(duration_s);
    opts.compare.skip_start_s = skip_s;
    opts.bins.skip_start_s = skip_s;
    let v = validate_case(&t, &of, &wind, &opts).unwrap();
    let c = v.comparison;
    eprintln!("{turbine} {case}:\n{}", c.markdown_table());
    Some(c)
}

fn rel(c: &Comparison, name: &str) -> f64 {
    c.channel(name).unwrap().mean_error().abs()
}

fn corr(c: &Comparison, name: &str) -> f64 {
    c.channel(name).unwrap().correlation
}

fn assert_wind_follows(c: &Comparison) {
    let w = c.channel("RtVAvgxh").unwrap();
    assert!(
        w.correlation > 0.95,
        "RtVAvgxh correlation {}",
        w.correlation
    );
    assert!(
        w.rmse < 0.35 * w.openfast.std,
        "RtVAvgxh RMSE {} against σ {}",
        w.rmse,
        w.openfast.std
    );
    assert!(w.lag_s.abs() < 0.6, "RtVAvgxh lag {} s", w.lag_s);
    assert!(rel(c, "RtVAvgxh") < 0.02, "RtVAvgxh mean");
}

fn assert_tower_peak(c: &Comparison, tol: f64) {
    let t = &c.tower;
    let e = (t.ours_hz / t.openfast_hz - 1.0).abs();
    assert!(
        e < tol,
        "tower peak ours {} Hz, OpenFAST {} Hz",
        t.ours_hz,
        t.openfast_hz
    );
}

#[test]
fn windpact_above_rated_matches_openfast() {
    let Some(c) = run("windpact-1.5mw", "WP1.5MW", "U14_B_s2003", 300.0, 60.0) else {
        return;
    };
    assert_wind_follows(&c);
    assert!(rel(&c, "RotSpeed") < 0.03, "RotSpeed mean");
    assert!(rel(&c, "RtAeroFxh") < 0.08, "thrust mean");
    assert!(rel(&c, "TTDspFA") < 0.10, "TTDspFA mean");
    assert!(rel(&c, "GenPwr") < 0.03, "GenPwr mean");
    let p = c.channel("BldPitch1").unwrap();
    assert!(
        (p.ours.mean - p.openfast.mean).abs() < 1.5f64.to_radians(),
        "pitch mean"
    );
    // Same controller on the same wind: the pitch and the thrust follow OpenFAST's.
    assert!(corr(&c, "BldPitch1") > 0.9, "pitch correlation");
    assert!(corr(&c, "RtAeroFxh") > 0.8, "thrust correlation");
    assert!(corr(&c, "TTDspFA") > 0.8, "TTDspFA correlation");
    assert_tower_peak(&c, 0.07);
}

#[test]
fn windpact_below_rated_matches_openfast() {
    let Some(c) = run("windpact-1.5mw", "WP1.5MW", "U08_B_s2001", 300.0, 60.0) else {
        return;
    };
    assert_wind_follows(&c);
    assert!(rel(&c, "RotSpeed") < 0.03, "RotSpeed mean");
    assert!(rel(&c, "RtAeroFxh") < 0.08, "thrust mean");
    assert!(rel(&c, "TTDspFA") < 0.10, "TTDspFA mean");
    assert!(corr(&c, "RotSpeed") > 0.95, "rotor speed correlation");
    assert!(corr(&c, "RtAeroFxh") > 0.9, "thrust correlation");
    assert!(corr(&c, "TTDspFA") > 0.9, "TTDspFA correlation");
    // Fine pitch, no pitch activity in either.
    let p = c.channel("BldPitch1").unwrap();
    assert!((p.ours.mean - p.openfast.mean).abs() < 1e-3 && p.ours.std < 1e-6);
    assert_tower_peak(&c, 0.07);
}

#[test]
fn nrel_5mw_below_rated_means_match_openfast() {
    let Some(c) = run("nrel-5mw", "NREL5MW", "U08_B_s1001", 240.0, 60.0) else {
        return;
    };
    assert_wind_follows(&c);
    assert!(rel(&c, "RotSpeed") < 0.05, "RotSpeed mean");
    assert!(rel(&c, "RtAeroFxh") < 0.12, "thrust mean");
    assert!(rel(&c, "TTDspFA") < 0.15, "TTDspFA mean");
    assert!(corr(&c, "RtAeroFxh") > 0.9, "thrust correlation");
    assert_tower_peak(&c, 0.05);
}

#[test]
fn nrel_5mw_above_rated_means_match_openfast() {
    let Some(c) = run("nrel-5mw", "NREL5MW", "U14_B_s1003", 400.0, 60.0) else {
        return;
    };
    assert_wind_follows(&c);
    assert!(rel(&c, "RotSpeed") < 0.02, "RotSpeed mean (the set point)");
    assert!(rel(&c, "RtAeroFxh") < 0.08, "thrust mean");
    // No aerodynamic tilt moment on our tower and rigid blades (OpenFAST's bend
    // downwind and carry their weight with them): ours sits lower above rated.
    assert!(rel(&c, "TTDspFA") < 0.12, "TTDspFA mean");
    assert!(rel(&c, "GenPwr") < 0.03, "GenPwr mean");
    let p = c.channel("BldPitch1").unwrap();
    assert!(
        (p.ours.mean - p.openfast.mean).abs() < 1.5f64.to_radians(),
        "pitch mean"
    );
    assert!(corr(&c, "BldPitch1") > 0.8, "pitch correlation");
}
