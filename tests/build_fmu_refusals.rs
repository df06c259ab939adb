//! `build-fmu` refuses at the door what the FMU would refuse at `fmi2Instantiate`,
//! naming the field: a calibration is read back from its JSON form and its estimator
//! built exactly as the FMU does (`fmi2::admission::admit`) before anything is written.

use towerwse::calibration::{Calibration, ThrustMethod};
use towerwse::package::fmu::{self, PackageError};
mod support;
use support::synthetic;

/// Package `cal` (with a stand-in library: a refusal comes before the library is read).
fn refusal(cal: &Calibration) -> String {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("libstandin.so");
    std::fs::write(&lib, b"not a library").unwrap();
    let out = dir.path().join("Refused.fmu");
    let e = fmu::build_fmu(cal, &lib, &out).expect_err("the FMU would refuse this");
    assert!(matches!(e, PackageError::Refused(_)), "{e:?}");
    assert!(
        !out.exists(),
        "nothing is written for a refused calibration"
    );
    e.to_string()
}

#[test]
fn akf_without_process_noise_is_refused_naming_the_field() {
    let mut cal = synthetic::calibration(ThrustMethod::Akf);
    cal.thrust_estimator.thrust_process_noise_n2_per_s = 0.0;
    let msg = refusal(&cal);
    for w in [
        "thrust estimator akf",
        "thrust_process_noise = 0",
        "> 0",
        "thrust_estimator.thrust_process_noise_n2_per_s",
    ] {
        assert!(msg.contains(w), "`{w}` in: {msg}");
    }
    // The same numbers with kf-rls (q = 0: the identified gain) are fine.
    cal.thrust_estimator.method = ThrustMethod::KfRls;
    towerwse::fmu::admission::admit(&cal).expect("kf-rls takes q = 0");
}

#[test]
fn implausible_physical_fields_are_refused_with_the_bound() {
    type Edit = fn(&mut Calibration);
    let cases: [(Edit, &str, &str); 6] = [
        (
            |c| c.turbine.rotor_radius_m = 1e308,
            "turbine.rotor_radius_m is 1e308",
            "[0.5, 300] m",
        ),
        (
            |c| c.tower_model.sample_time_s = 1e308,
            "tower_model.sample_time_s is 1e308",
            "[1e-5, 1] s",
        ),
        (
            |c| c.tower_model.input_scale_n = 1e300,
            "tower_model.input_scale_n is 1e300",
            "[0.001, 1e9] N",
        ),
        (
            |c| c.tower_model.output_offset[0] = -1e200,
            "tower_model.output_offset[0] is -1e200",
            "plausible range",
        ),
        (
            |c| c.limits.min_rotor_speed_rad_s = 500.0,
            "limits.min_rotor_speed_rad_s is 500",
            "[0, 20] rad/s",
        ),
        (
            |c| c.thrust_estimator.deflection_noise_std_m = 1e6,
            "thrust_estimator.deflection_noise_std_m is 1000000",
            "[0, 10] m",
        ),
    ];
    for (edit, field, bound) in cases {
        let mut cal = synthetic::calibration(ThrustMethod::Akf);
        edit(&mut cal);
        let msg = refusal(&cal);
        assert!(msg.contains(field), "`{field}` in: {msg}");
        assert!(msg.contains(bound), "`{bound}` in: {msg}");
    }
}

#[test]
fn load_errors_give_the_json_path_of_the_field() {
    let cal = synthetic::calibration(ThrustMethod::Akf);
    let mut v: serde_json::Value = serde_json::from_str(&cal.to_json()).unwrap();
    v["thrust_estimator"]["forgetting_factor"] = serde_json::json!("0.99");
    let e = Calibration::from_json(&v.to_string())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("thrust_estimator.forgetting_factor: invalid type"),
        "{e}"
    );
    let mut v: serde_json::Value = serde_json::from_str(&cal.to_json()).unwrap();
    v["tower_model"]["a"][1][0] = serde_json::json!(null);
    let e = Calibration::from_json(&v.to_string())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("tower_model.a"), "{e}");
}

/// A model output the estimator cannot read is refused naming the field and the channel;
/// an unknown `--measurement` names itself.
#[test]
fn unknown_tower_signals_are_named() {
    let mut cal = synthetic::calibration(ThrustMethod::Akf);
    cal.tower_model.output_channels = vec!["NcIMUTAxs".into()];
    let msg = refusal(&cal);
    for w in [
        "tower_model.output_channels",
        "channel `NcIMUTAxs`",
        "TTDspFA, YawBrTAxp or TwrBsMyt",
    ] {
        assert!(msg.contains(w), "`{w}` in: {msg}");
    }
    use towerwse::model::{TowerSignal, UnknownTowerSignal};
    assert_eq!(
        "moment".parse::<TowerSignal>(),
        Ok(TowerSignal::Moment),
        "a known name parses"
    );
    let e = "strain".parse::<TowerSignal>().unwrap_err();
    assert_eq!(e, UnknownTowerSignal::Measurement("strain".into()));
    assert!(e
        .to_string()
        .contains("expected deflection, acceleration or moment"));
}
