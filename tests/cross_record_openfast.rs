//! The calibration's leave-one-record-out yardstick on the two shared OpenFAST runs of the
//! NREL 5 MW (8 and 14 m/s, `../shared/reference/openfast-runs/NREL5MW`), with the default
//! options: the estimator's cross-record thrust correlation must not fall more than 0.02
//! below the causal ridge FIR filter on the same signals and split (the linear bound),
//! and its wind figures must stay near what was measured.
//!
//! Measured (deflection + acceleration chosen, n = 4): thrust corr. 0.945 against the
//! FIR's 0.933, wind RMSE 0.602 m/s, corr. 0.942, lag 0.30 s.

use towerwse::aero::turbine::Turbine;
use towerwse::io::ChannelMap;
use towerwse::pipeline::{self, CalibrateOptions, Signals};

fn run(name: &str) -> std::path::PathBuf {
    run_of("NREL5MW", name)
}

fn run_of(turbine: &str, name: &str) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let rel = format!("shared/reference/openfast-runs/{turbine}/{name}/{name}.outb");
    let near = root.join("..").join(&rel);
    if near.exists() {
        near
    } else {
        root.join("../..").join(rel)
    }
}

#[test]
fn nrel5mw_cross_record_thrust_is_within_the_linear_bound() {
    let turbine = Turbine::builtin("nrel-5mw").unwrap();
    let opts = CalibrateOptions::default();
    let records: Vec<Signals> = ["U08_B_s1001", "U14_B_s1003"]
        .iter()
        .map(|n| Signals::read(&run(n), &ChannelMap::default(), opts.skip_start_s).unwrap())
        .collect();
    let out = pipeline::calibrate(&turbine, &records, &opts, &|_| {}).unwrap();
    let c = out
        .cross_record
        .as_ref()
        .expect("two records: cross-record validation");
    assert_eq!(c.rows.len(), 2);
    let [thrust_corr, wind_rmse, _bias, wind_corr, wind_lag] = c.mean();
    let fir = c.fir_thrust_corr();
    assert!(
        thrust_corr >= fir - 0.02,
        "estimator thrust corr {thrust_corr:.3} is more than 0.02 below the FIR's {fir:.3}"
    );
    // Measured 0.945, 0.602 m/s, 0.942, 0.30 s; the margins allow for another choice
    // among nearly equal candidates.
    assert!(thrust_corr > 0.92, "thrust corr {thrust_corr:.3}");
    assert!(wind_rmse < 0.68, "wind RMSE {wind_rmse:.3} m/s");
    assert!(wind_corr > 0.92, "wind corr {wind_corr:.3}");
    assert!(wind_lag.abs() < 0.4, "wind lag {wind_lag:.2} s");
    // The second stage alone (true thrust through the fold's inverter) is scored per record.
    for r in &c.rows {
        assert!(r.inverter_bias_m_s.abs() < 0.6, "{r:?}");
    }
    // The shipped calibration uses what was chosen and lists its inputs.
    let inputs = out.calibration.inputs();
    for s in &c.structure.signals {
        assert!(inputs.contains(&s.fmu_input()), "{inputs:?}");
    }
    // And the FMU admits it as it stands (build-fmu and fmi2Instantiate run this check):
    // a model with several tower signals was once refused.
    if let Err(e) = towerwse::fmu::admission::admit(&out.calibration) {
        panic!("the FMU refuses the calibration `calibrate` made: {e}");
    }
    // Side by side: the paper's estimators, the chosen one, and ROSCO's WE_Vw from the
    // rosco.csv beside the runs (measured RMSE 0.978, 0.828, 0.602 and 0.503 m/s; ROSCO's
    // lag 1.88 s).
    let cmp = c.comparison.as_ref().expect("the comparison is made");
    let names: Vec<&str> = cmp.estimators.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["kf-rls", "akf", "best first stage", "ROSCO WE_Vw"]);
    let best = cmp.estimators[2].mean();
    assert!(
        (best[0] - wind_rmse).abs() < 1e-9,
        "the chosen one is the table's"
    );
    let rosco = cmp.estimators[3].mean();
    assert!(rosco[3] > 1.0, "ROSCO's lag {:.2} s", rosco[3]);
    assert!(cmp.estimators.iter().all(|e| e.records.len() == 2
        && e.coherence.len() == cmp.frequency_hz.len()
        && e.coherence[1] > 0.8));
}

/// The fused estimator cross-record on the NREL 5 MW, one direction to stay cheap: the
/// fold calibration fitted on the 8 m/s run (deflection + acceleration, n = 4, the
/// structure the default calibration chooses) and its noise searched and scored on the
/// 14 m/s run (above rated, the harder one). Measured: wind RMSE 0.420 m/s, bias
/// −0.027 m/s, corr. 0.959, lag 0.27 s (on this run, the old 40-setting grid's choice
/// gave 0.564 m/s, corr. 0.928, lag 0.25 s).
#[test]
fn nrel5mw_fused_one_direction_tracks_the_wind_above_rated() {
    use towerwse::model::TowerSignal;
    let turbine = Turbine::builtin("nrel-5mw").unwrap();
    let opts = CalibrateOptions {
        method: towerwse::calibration::ThrustMethod::Fused,
        ..CalibrateOptions::default()
    };
    let read = |n: &str| Signals::read(&run(n), &ChannelMap::default(), opts.skip_start_s).unwrap();
    let (train, left) = (vec![read("U08_B_s1001")], read("U14_B_s1003"));
    let fitting =
        pipeline::Fitting::new(&turbine, &pipeline::rotor_table(&turbine).unwrap(), &opts).unwrap();
    let structure = pipeline::Structure {
        signals: vec![TowerSignal::Deflection, TowerSignal::Acceleration],
        order: Some(4),
    };
    let model = fitting.identify(&train, &structure).unwrap().model;
    let (inverter, _, _) = fitting.fit_inverter(&train).unwrap();
    let mut cal = fitting
        .calibration(model, inverter, pipeline::mean_thrust(&train), 1e10, 0.97)
        .unwrap();
    cal.fused = fitting.fused_section(&train);
    let rho = turbine.environment.air_density_kg_m3;
    let f =
        pipeline::fused::cross_tune(&[(&cal, &left)], rho, opts.lag_limit_s, fitting.blade_count)
            .unwrap();
    let w = f.rows[0].wind;
    eprintln!("{}: {w}", f.noise.label());
    assert!(w.rmse < 0.46, "fused wind RMSE {:.3} m/s", w.rmse);
    assert!(w.correlation > 0.95, "fused wind corr {:.3}", w.correlation);
    assert!(w.lag_s.abs() < 0.32, "fused wind lag {:.2} s", w.lag_s);
    assert!(w.bias.abs() < 0.08, "fused wind bias {:+.3} m/s", w.bias);
    // The search covered the widened grid: more than the old 40 settings, and the
    // chosen one is within the lag limit.
    assert!(f.candidates.len() > 40, "{} settings", f.candidates.len());
    assert!(f.candidates[0].wind_lag_s.abs() <= opts.lag_limit_s);
    // Above rated the blade-passing harmonics cost the wind: a notch is chosen, and it
    // lowers the RMSE against no notch by more than 2 % (measured: 0.412 against
    // 0.425 m/s, corr. 0.961 against 0.958, with ζ = 0.1 at 3P, 6P and 9P).
    for n in &f.notch_candidates {
        eprintln!(
            "  {}: {:.3} m/s, corr {:.3}, lag {:.2} s",
            n.label(),
            n.score.wind_rmse_m_s,
            n.score.wind_corr,
            n.score.wind_lag_s
        );
    }
    let none = f
        .notch_candidates
        .iter()
        .find(|n| n.wind_notch.is_none())
        .expect("no notch is a candidate");
    assert!(f.wind_notch.is_some(), "no notch chosen");
    assert!(
        f.notch_candidates[0].score.wind_rmse_m_s < 0.98 * none.score.wind_rmse_m_s,
        "notch {:.3} against none {:.3} m/s",
        f.notch_candidates[0].score.wind_rmse_m_s,
        none.score.wind_rmse_m_s
    );
}

/// Issue 9's target from tower-top acceleration alone, through the fused estimator on
/// the WindPACT runs (both directions; the order fixed at the one the automatic choice
/// made, n = 2, to stay cheap): an acceleration carries no static thrust, so the
/// two-stage estimator cannot place the mean wind, but the rotor's power balance does.
/// Measured: wind RMSE 0.301 m/s, corr. 0.976, lag 0.27 s (target ≤ 0.5 m/s, ≥ 0.95,
/// ≤ 0.3 s); the two-stage estimator on the same models: 3.6 m/s.
#[test]
fn windpact_fused_from_acceleration_alone_meets_the_target() {
    use towerwse::model::TowerSignal;
    let turbine = Turbine::builtin("windpact-1.5mw").unwrap();
    let mut opts = CalibrateOptions {
        method: towerwse::calibration::ThrustMethod::Fused,
        measurements: vec![TowerSignal::Acceleration],
        ..CalibrateOptions::default()
    };
    opts.sysid.order = Some(2);
    let records = windpact_records(&opts);
    assert_eq!(pipeline::default_method(&records), opts.method);
    let out = pipeline::calibrate(&turbine, &records, &opts, &|_| {}).unwrap();
    assert_eq!(out.calibration.thrust_estimator.method, opts.method);
    let inputs = out.calibration.inputs();
    assert!(inputs.contains(&"generator_torque"), "{inputs:?}");
    assert!(inputs.contains(&"tower_top_acceleration"), "{inputs:?}");
    assert!(!inputs.contains(&"tower_top_deflection"), "{inputs:?}");
    let c = out.cross_record.as_ref().unwrap();
    let f = c.fused.as_ref().expect("fused is tuned cross-record");
    let [_, rmse, _, corr, lag] = f.mean();
    let two_stage = c.mean()[1];
    assert!(
        rmse < 0.5 * two_stage,
        "fused {rmse:.3} vs two-stage {two_stage:.3} m/s"
    );
    assert!(rmse < 0.36, "fused wind RMSE {rmse:.3} m/s");
    assert!(corr > 0.965, "fused wind corr {corr:.3}");
    assert!(lag.abs() < 0.32, "fused wind lag {lag:.2} s");
    // The validation rows the calibration reports are the fused ones.
    assert_eq!(out.validation, f.rows);
    // The thrust output is the one with the higher cross-record thrust correlation, and
    // the rows are that output's. From acceleration alone neither follows the thrust (an
    // acceleration has no static content; measured: filter −0.035, akf −0.076).
    assert_chosen_thrust_output(f);
    assert_eq!(
        out.calibration.fused.as_ref().unwrap().thrust_output,
        f.thrust_output
    );
    // And the FMU admits it as it stands (build-fmu and fmi2Instantiate run this check).
    if let Err(e) = towerwse::fmu::admission::admit(&out.calibration) {
        panic!("the FMU refuses the calibration `calibrate` made: {e}");
    }
}

/// The two shared WindPACT runs, read with `opts`' start-up skip.
fn windpact_records(opts: &CalibrateOptions) -> Vec<Signals> {
    ["U08_B_s2001", "U14_B_s2003"]
        .iter()
        .map(|n| {
            Signals::read(
                &run_of("WP1.5MW", n),
                &ChannelMap::default(),
                opts.skip_start_s,
            )
            .unwrap()
        })
        .collect()
}

/// The fused cross-record result took the thrust output with the higher mean thrust
/// correlation, and its rows are that output's.
fn assert_chosen_thrust_output(f: &pipeline::fused::FusedCross) {
    use towerwse::calibration::ThrustOutput;
    let [own, akf] = f.thrust_output_corr;
    eprintln!("thrust output corr: filter {own:.3}, akf {akf:.3}");
    let best = if akf > own {
        ThrustOutput::Akf
    } else {
        ThrustOutput::Filter
    };
    assert_eq!(f.thrust_output, best, "filter {own:.3}, akf {akf:.3}");
    assert!((f.mean()[0] - own.max(akf)).abs() < 1e-12, "{:?}", f.mean());
}

/// Issue 9's WindPACT target through the default estimator (fused, the records hold
/// GenTq) on the structure the default options choose on these runs (acceleration and
/// tower-base moment; the order fixed at the automatic choice on both records, n = 6, to
/// stay cheap). The fused filter's own thrust rests on the static Ct map; the akf beside
/// it follows the tower, and is chosen. Measured: thrust corr. filter 0.944, akf 0.974;
/// wind RMSE 0.303 m/s, corr. 0.976, lag 0.25 s (target: thrust ≥ 0.95, RMSE ≤ 0.42 m/s,
/// corr. ≥ 0.95, lag ≤ 0.3 s; with the order chosen per fold, as `calibrate` does: akf
/// 0.980, filter 0.926).
#[test]
fn windpact_fused_thrust_and_wind_meet_the_target() {
    use towerwse::calibration::ThrustOutput;
    use towerwse::model::TowerSignal;
    let turbine = Turbine::builtin("windpact-1.5mw").unwrap();
    let mut opts = CalibrateOptions {
        method: towerwse::calibration::ThrustMethod::Fused,
        measurements: vec![TowerSignal::Acceleration, TowerSignal::Moment],
        ..CalibrateOptions::default()
    };
    opts.sysid.order = Some(6);
    let records = windpact_records(&opts);
    let out = pipeline::calibrate(&turbine, &records, &opts, &|_| {}).unwrap();
    let c = out.cross_record.as_ref().unwrap();
    let f = c.fused.as_ref().expect("fused is tuned cross-record");
    assert_chosen_thrust_output(f);
    assert_eq!(f.thrust_output, ThrustOutput::Akf);
    let [thrust, rmse, _, corr, lag] = f.mean();
    eprintln!("thrust {thrust:.3}, wind {rmse:.3} m/s, corr {corr:.3}, lag {lag:.2} s");
    assert!(
        thrust >= c.fir_thrust_corr() - 0.02,
        "thrust corr {thrust:.3}"
    );
    assert!(thrust > 0.96, "thrust corr {thrust:.3}");
    assert!(rmse < 0.34, "wind RMSE {rmse:.3} m/s");
    assert!(corr > 0.965, "wind corr {corr:.3}");
    assert!(lag.abs() <= 0.3, "wind lag {lag:.2} s");
}
