//! The simulator's steady operating points, and the calibration pipeline on simulator
//! records: the identified tower mode and the validated estimator errors.

use towerwse::aero::turbine::Turbine;
use towerwse::demo::Case;
use towerwse::io::ChannelMap;
use towerwse::pipeline::{self, CalibrateOptions, Signals};
use towerwse::sim::steady::operating_point;

#[test]
fn windpact_steady_operating_points() {
    let t = Turbine::builtin("windpact-1.5mw").unwrap();
    let rated = t.operation.rated_rotor_speed_rad_s;
    let below = operating_point(&t, 8.0).unwrap();
    let above = operating_point(&t, 16.0).unwrap();
    // Below rated: fine pitch, rotor slower than rated, power well under 1.5 MW.
    assert!(below.rotor_speed_rad_s < 0.99 * rated, "{below:?}");
    assert!((below.pitch_rad - t.operation.fine_pitch_rad).abs() < 1e-9);
    assert!(below.power_w < 0.8 * t.operation.rated_power_w, "{below:?}");
    // Above rated: rated speed, pitched, aerodynamic power at rated (within the
    // drivetrain losses), thrust lower than near rated.
    assert!((above.rotor_speed_rad_s - rated).abs() < 1e-9);
    assert!(
        above.pitch_rad > t.operation.fine_pitch_rad + 0.05,
        "{above:?}"
    );
    let p = above.power_w / t.operation.rated_power_w;
    assert!((0.97..1.15).contains(&p), "power ratio {p}");
    let near = operating_point(&t, 11.5).unwrap();
    assert!(above.thrust_n < near.thrust_n);
    // Deflection is thrust over the first-mode stiffness: 0.1 to 0.5 m at rated.
    assert!((0.05..0.5).contains(&near.tower_top_m), "{near:?}");
}

#[test]
fn calibration_on_simulated_records_finds_the_tower_and_tracks_thrust() {
    let t = Turbine::builtin("windpact-1.5mw").unwrap();
    let mut signals = Vec::new();
    for (i, v) in [8.0, 14.0].into_iter().enumerate() {
        let rec = towerwse::demo::cases::simulate(
            &t,
            &Case::turbulent(v, None, 300 + i as u64, 150.0),
            false,
        )
        .unwrap();
        let s = Signals::from_record(
            &rec.window(20.0, f64::INFINITY).unwrap(),
            &ChannelMap::default(),
        )
        .unwrap();
        signals.push(s);
    }
    let opts = CalibrateOptions {
        skip_start_s: 20.0,
        // The unseen yardstick off (tests/unseen.rs has it): nothing is simulated for it.
        unseen_records: 0,
        ..CalibrateOptions::default()
    };
    let out = pipeline::calibrate(&t, &signals, &opts, &|_| {}).unwrap();
    assert!(out.yardstick.unseen.is_empty() && out.yardstick.unseen_cases.is_empty());
    assert_eq!(out.yardstick.in_sample.len(), 2);
    let f = t
        .tower
        .fore_aft_mode(1, t.environment.gravity_m_s2)
        .frequency_hz;
    let modes = &out.identification.report.modes;
    assert!(
        modes.iter().any(|m| (m.frequency_hz - f).abs() < 0.03 * f),
        "tower mode {f} Hz not among {modes:?}"
    );
    for v in &out.validation {
        assert!(v.thrust.correlation > 0.95, "{v:?}");
        // 0.602 m/s measured on the second record once the simulator's blades flap
        // (their 1.24 Hz mode sits between thrust and the tower); 0.6 before.
        assert!(v.wind.rmse < 0.65, "{v:?}");
        assert!(v.valid_fraction > 0.9, "{v:?}");
    }
    // The calibration it wrote loads back.
    let text = out.calibration.to_json();
    towerwse::calibration::Calibration::from_json(&text).unwrap();
}
