//! The packaged FMU imported with the `fmi` crate (a Rust co-simulation master): its
//! model description matches the code's variable table, and stepped through its C ABI
//! on the synthetic case its thrust and wind estimates track the truth.
//!
//! `cargo test` builds the crate's cdylib next to the rlib (`target/<profile>/`), where
//! [`towerwse::package::fmu::find_library`] finds it from the test binary in `deps/`.

mod support;
use support::synthetic;

use fmi::fmi2::import::Fmi2Import;
use fmi::schema::fmi2::{Causality as XmlCausality, ScalarVariableElement};
use fmi::traits::FmiImport;
use std::path::{Path, PathBuf};
use towerwse::calibration::ThrustMethod;
use towerwse::evaluate::runner::{self, Inputs};
use towerwse::fmu::variables::{self, Causality, Kind, VARIABLES};
use towerwse::package::fmu;

fn build(dir: &Path, method: ThrustMethod) -> PathBuf {
    let lib = fmu::find_library().expect("cargo test builds the cdylib next to the tests");
    let out = dir.join(format!("TowerWSE-{}.fmu", method.name()));
    fmu::build_fmu(&synthetic::calibration(method), &lib, &out).expect("packaging works");
    out
}

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

#[test]
fn model_description_matches_the_variable_table() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build(dir.path(), ThrustMethod::Akf);
    let import: Fmi2Import = fmi::import::from_path(&fmu).unwrap();
    let md = import.model_description();
    assert_eq!(md.guid, variables::GUID);
    assert_eq!(
        md.co_simulation.as_ref().unwrap().model_identifier,
        variables::MODEL_IDENTIFIER
    );
    let step = md.default_experiment.as_ref().unwrap().step_size;
    assert_eq!(
        step,
        Some(
            synthetic::calibration(ThrustMethod::Akf)
                .tower_model
                .sample_time_s
        )
    );
    let xml: Vec<_> = md.get_model_variables().collect();
    assert_eq!(xml.len(), VARIABLES.len());
    for (x, v) in xml.iter().zip(VARIABLES) {
        assert_eq!(x.name, v.name);
        assert_eq!(x.value_reference, v.vr, "{}", v.name);
        let kind = match x.elem {
            ScalarVariableElement::Real(_) => Kind::Real,
            ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => Kind::Integer,
            ScalarVariableElement::Boolean(_) => Kind::Boolean,
            ScalarVariableElement::String => Kind::String,
        };
        assert_eq!(kind, v.kind, "{}", v.name);
        let causality = match &x.causality {
            XmlCausality::Input => Causality::Input,
            XmlCausality::Output => Causality::Output,
            XmlCausality::Parameter => Causality::Parameter,
            XmlCausality::CalculatedParameter => Causality::CalculatedParameter,
            other => panic!("{}: unexpected causality {other:?}", v.name),
        };
        assert_eq!(causality, v.causality, "{}", v.name);
        // Every value reference resolves to this variable in the code.
        assert_eq!(variables::by_vr(v.vr, v.kind), Some(v));
    }
    // The outputs of the model structure are exactly the output variables.
    let outputs: Vec<u32> = md
        .model_structure
        .outputs
        .unknowns
        .iter()
        .map(|u| xml[u.index as usize - 1].value_reference)
        .collect();
    let want: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    assert_eq!(outputs, want);
}

#[test]
fn imported_fmu_tracks_the_synthetic_case() {
    let dir = tempfile::tempdir().unwrap();
    let case = synthetic::case(120.0, 7);
    let skip = (20.0 / case.dt_s) as usize;
    let inputs = Inputs {
        step_s: case.dt_s,
        deflection_m: case.deflection_m.clone(),
        rotor_speed_rad_s: case.rotor_speed_rad_s.clone(),
        pitch_rad: case.pitch_rad.clone(),
        air_density_kg_m3: 1.225,
        ..Inputs::default()
    };
    let mut rmses = Vec::new();
    for (method, c_min, w_max) in [
        (ThrustMethod::Akf, 0.94, 0.33),
        (ThrustMethod::KfRls, 0.88, 0.45),
    ] {
        let fmu = build(dir.path(), method);
        let out = runner::run(&fmu, &inputs, &[]).unwrap();
        assert_eq!(out.thrust_n.len(), case.thrust_n.len());
        let (t, tt) = (&out.thrust_n[skip..], &case.thrust_n[skip..]);
        let (w, wt) = (&out.wind_speed_m_s[skip..], &case.wind_m_s[skip..]);
        let (c, e, ew) = (corr(t, tt), rmse(t, tt), rmse(w, wt));
        eprintln!(
            "{} through the fmi crate: thrust corr {c:.4} RMSE {:.2} kN, wind RMSE {ew:.3} m/s",
            method.name(),
            e / 1e3
        );
        assert!(c > c_min, "{}: thrust correlation {c}", method.name());
        assert!(ew < w_max, "{}: wind RMSE {ew}", method.name());
        assert!(out.valid[skip..].iter().all(|&v| v));
        assert!(out.thrust_std_n[skip..].iter().all(|&s| s > 0.0));
        rmses.push(e);
    }
    assert!(rmses[0] < rmses[1], "akf's thrust RMSE is below kf-rls's");
}

#[test]
fn imported_fmu_reproduces_the_rust_estimator_exactly() {
    use towerwse::estimator::{Measurements, Overrides, WindSpeedEstimator};
    let dir = tempfile::tempdir().unwrap();
    let fmu = build(dir.path(), ThrustMethod::Akf);
    let case = synthetic::case(10.0, 3);
    let inputs = Inputs {
        step_s: case.dt_s,
        deflection_m: case.deflection_m.clone(),
        rotor_speed_rad_s: case.rotor_speed_rad_s.clone(),
        pitch_rad: case.pitch_rad.clone(),
        air_density_kg_m3: 1.225,
        ..Inputs::default()
    };
    let out = runner::run(&fmu, &inputs, &[]).unwrap();
    // The same calibration after a JSON round trip, as the FMU reads it.
    let cal = towerwse::calibration::Calibration::from_json(
        &synthetic::calibration(ThrustMethod::Akf).to_json(),
    )
    .unwrap();
    let mut est = WindSpeedEstimator::new(&cal, &Overrides::default()).unwrap();
    for k in 0..case.thrust_n.len() {
        let e = est.step(&Measurements {
            tower_top_deflection_m: case.deflection_m[k],
            rotor_speed_rad_s: case.rotor_speed_rad_s[k],
            blade_pitch_rad: case.pitch_rad[k],
            air_density_kg_m3: 1.225,
            ..Measurements::default()
        });
        assert_eq!(out.thrust_n[k].to_bits(), e.thrust_n.to_bits(), "step {k}");
        assert_eq!(out.wind_speed_m_s[k].to_bits(), e.wind_speed_m_s.to_bits());
    }
}
