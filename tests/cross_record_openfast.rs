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
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let rel = format!("shared/reference/openfast-runs/NREL5MW/{name}/{name}.outb");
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
    if let Err(e) = towerwse::fmi2::admission::admit(&out.calibration) {
        panic!("the FMU refuses the calibration `calibrate` made: {e}");
    }
}
