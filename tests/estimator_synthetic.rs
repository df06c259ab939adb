//! The online estimator on the synthetic single-mode tower: thrust tracks the truth,
//! and with the exact inverter the wind does too.

mod support;
use support::synthetic;

use towerwse::calibration::ThrustMethod;
use towerwse::estimator::{Measurements, Overrides, WindSpeedEstimator};

use towerwse::signal;

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    signal::rmse(a, b).unwrap()
}
fn corr(a: &[f64], b: &[f64]) -> f64 {
    signal::correlation(a, b).unwrap()
}
/// Lag [s] of the estimate behind the truth at the cross-correlation peak.
fn lag_s(est: &[f64], truth: &[f64], dt: f64) -> f64 {
    signal::lag_s(est, truth, dt, 5.0).unwrap()
}

struct Run {
    thrust: Vec<f64>,
    wind: Vec<f64>,
    valid: Vec<bool>,
}

fn run(method: ThrustMethod, case: &synthetic::SyntheticCase) -> Run {
    let cal = synthetic::calibration(method);
    let mut est = WindSpeedEstimator::new(&cal, &Overrides::default()).unwrap();
    let mut r = Run {
        thrust: vec![],
        wind: vec![],
        valid: vec![],
    };
    for k in 0..case.thrust_n.len() {
        let e = est.step(&Measurements {
            tower_top_deflection_m: case.deflection_m[k],
            rotor_speed_rad_s: case.rotor_speed_rad_s[k],
            blade_pitch_rad: case.pitch_rad[k],
            air_density_kg_m3: 1.225,
            ..Measurements::default()
        });
        r.thrust.push(e.thrust_n);
        r.wind.push(e.wind_speed_m_s);
        r.valid.push(e.valid);
    }
    r
}

#[test]
fn both_estimators_track_thrust_and_wind() {
    let case = synthetic::case(120.0, 7);
    let skip = (20.0 / case.dt_s) as usize;
    let mut results = Vec::new();
    for method in [ThrustMethod::KfRls, ThrustMethod::Akf] {
        let r = run(method, &case);
        let (t, tt) = (&r.thrust[skip..], &case.thrust_n[skip..]);
        let (w, wt) = (&r.wind[skip..], &case.wind_m_s[skip..]);
        let c = corr(t, tt);
        let e = rmse(t, tt);
        let l = lag_s(t, tt, case.dt_s);
        let cw = corr(w, wt);
        let ew = rmse(w, wt);
        let lw = lag_s(w, wt, case.dt_s);
        eprintln!(
            "{}: thrust corr {c:.4} rmse {:.2} kN lag {l:.3} s | wind corr {cw:.4} rmse {ew:.3} m/s lag {lw:.3} s",
            method.name(),
            e / 1e3
        );
        results.push((
            method,
            c,
            e,
            l,
            cw,
            ew,
            lw,
            r.valid[skip..].iter().all(|&v| v),
        ));
    }
    // Measured (release, seed 7): kf-rls thrust corr 0.905, RMSE 13.5 kN, lag 0.65 s,
    // wind RMSE 0.39 m/s; akf thrust corr 0.951, RMSE 9.9 kN, lag 0.21 s, wind 0.29 m/s.
    for &(method, c, _e, _l, cw, ew, _lw, valid) in &results {
        let (c_min, ew_max) = match method {
            ThrustMethod::KfRls => (0.88, 0.45),
            ThrustMethod::Akf => (0.94, 0.33),
            ThrustMethod::Fused => unreachable!("only the two-stage estimators run here"),
        };
        assert!(valid, "{} estimate flagged invalid", method.name());
        assert!(c > c_min, "{} thrust correlation {c}", method.name());
        assert!(cw > c_min, "{} wind correlation {cw}", method.name());
        assert!(ew < ew_max, "{} wind rmse {ew}", method.name());
    }
    let (kf, akf) = (&results[0], &results[1]);
    assert!(akf.2 < kf.2, "the augmented filter's thrust RMSE is lower");
    assert!(akf.3 < kf.3, "the augmented filter lags less");
}

/// A model identified on noise-free records trusts the deflection completely (tiny Re);
/// fed a noisy sensor it passes the noise into the thrust. Declaring the sensor noise
/// (`deflection_noise_std_m`) restores the estimate to within 15 % of the RMSE of the
/// model whose Re includes that noise.
#[test]
fn declared_sensor_noise_repairs_a_model_identified_without_noise() {
    let case = synthetic::case(120.0, 7); // 3 mm deflection noise
    let skip = (20.0 / case.dt_s) as usize;
    let thrust_rmse = |cal: &towerwse::calibration::Calibration| {
        let mut est = WindSpeedEstimator::new(cal, &Overrides::default()).unwrap();
        let t: Vec<f64> = (0..case.thrust_n.len())
            .map(|k| {
                est.step(&Measurements {
                    tower_top_deflection_m: case.deflection_m[k],
                    rotor_speed_rad_s: case.rotor_speed_rad_s[k],
                    blade_pitch_rad: case.pitch_rad[k],
                    air_density_kg_m3: 1.225,
                    ..Measurements::default()
                })
                .thrust_n
            })
            .collect();
        rmse(&t[skip..], &case.thrust_n[skip..])
    };
    let noisy_model = synthetic::calibration(ThrustMethod::Akf);
    let mut noise_free = noisy_model.clone();
    noise_free.tower_model =
        synthetic::SyntheticTower::default().tower_model(2.0e5, 1.0e5, 2.0e3, 1e-6);
    let mut declared = noise_free.clone();
    declared.thrust_estimator.deflection_noise_std_m = 0.003;
    declared.validate().unwrap();
    let (e_ref, e_bad, e_fixed) = (
        thrust_rmse(&noisy_model),
        thrust_rmse(&noise_free),
        thrust_rmse(&declared),
    );
    eprintln!(
        "thrust RMSE: identified with noise {:.2} kN, without {:.2} kN, declared {:.2} kN",
        e_ref / 1e3,
        e_bad / 1e3,
        e_fixed / 1e3
    );
    assert!(e_bad > 2.0 * e_ref, "the noise-free model should suffer");
    assert!(
        e_fixed < 1.15 * e_ref,
        "declared noise: {e_fixed} vs {e_ref}"
    );
    // A negative noise is refused with the field's name.
    let mut bad = declared.clone();
    bad.thrust_estimator.deflection_noise_std_m = -1.0;
    let err = bad.validate().unwrap_err().to_string();
    assert!(err.contains("deflection_noise_std_m"), "{err}");
}

/// The measurements of step `k` of `case` for a fused estimator, with the generator
/// torque about the synthetic rotor's at 11 m/s and 2 rad/s.
fn fused_measurements(case: &synthetic::SyntheticCase, k: usize) -> Measurements {
    Measurements {
        tower_top_deflection_m: case.deflection_m[k],
        rotor_speed_rad_s: case.rotor_speed_rad_s[k],
        blade_pitch_rad: case.pitch_rad[k],
        generator_torque_n_m: 5.9e3,
        air_density_kg_m3: 1.225,
        ..Measurements::default()
    }
}

/// An estimator of `cal` restored from `saved` (the state after step `half` of `case`)
/// repeats the rest of `case` exactly as one that ran through it; returns the restored
/// estimator.
fn assert_restores(
    cal: &towerwse::calibration::Calibration,
    case: &synthetic::SyntheticCase,
    half: usize,
    saved: &[f64],
) -> WindSpeedEstimator {
    let mut restored = WindSpeedEstimator::new(cal, &Overrides::default()).unwrap();
    assert!(restored.set_state(saved));
    let mut again = WindSpeedEstimator::new(cal, &Overrides::default()).unwrap();
    for k in 0..=half {
        again.step(&fused_measurements(case, k));
    }
    for k in half + 1..case.thrust_n.len() {
        let m = fused_measurements(case, k);
        assert_eq!(restored.step(&m), again.step(&m), "step {k}");
    }
    restored
}

/// The fused estimator with its thrust output from the akf beside it: the wind is the
/// fused filter's, bit for bit; the thrust is the two-stage akf's on the same model and
/// settings, bit for bit; and the saved state holds both filters.
#[test]
fn the_fused_thrust_output_from_the_akf_leaves_the_wind_alone() {
    use towerwse::calibration::ThrustOutput;
    let case = synthetic::case(60.0, 3);
    let own = synthetic::fused_calibration();
    let mut beside = own.clone();
    beside.fused.as_mut().unwrap().thrust_output = ThrustOutput::Akf;
    beside.validate().unwrap();
    let akf_only = Overrides {
        method: Some(ThrustMethod::Akf),
        ..Overrides::default()
    };
    let mut est_own = WindSpeedEstimator::new(&own, &Overrides::default()).unwrap();
    let mut est_beside = WindSpeedEstimator::new(&beside, &Overrides::default()).unwrap();
    let mut est_akf = WindSpeedEstimator::new(&own, &akf_only).unwrap();
    let m = |k: usize| fused_measurements(&case, k);
    let half = case.thrust_n.len() / 2;
    let mut max_thrust_diff: f64 = 0.0;
    let mut saved = Vec::new();
    let (mut tower_trusted, mut compared) = (true, 0usize);
    for k in 0..case.thrust_n.len() {
        let (a, b, c) = (
            est_own.step(&m(k)),
            est_beside.step(&m(k)),
            est_akf.step(&m(k)),
        );
        assert_eq!(a.wind_speed_m_s, b.wind_speed_m_s, "step {k}");
        assert_eq!(a.wind_speed_std_m_s, b.wind_speed_std_m_s, "step {k}");
        // The fused estimator's cross check stops feeding the tower to both filters once
        // it finds the tower drifting against the rotor (this synthetic rotor turns at a
        // constant speed in a varying wind); the akf alone has no cross check. Up to then
        // the thrust is the akf's, bit for bit (and so is `valid`, which judges the thrust
        // output too).
        tower_trusted &= !est_beside.cross_check().is_some_and(|v| v.drift);
        if tower_trusted {
            assert_eq!(a.valid, b.valid, "step {k}");
            assert_eq!(b.thrust_n, c.thrust_n, "step {k}");
            assert_eq!(b.thrust_std_n, c.thrust_std_n, "step {k}");
            compared += 1;
        }
        max_thrust_diff = max_thrust_diff.max((a.thrust_n - b.thrust_n).abs());
        if k == half {
            saved = est_beside.state();
        }
    }
    // The two thrust outputs are different estimates (else the test shows nothing), and
    // the akf's was compared over at least 20 s.
    assert!(max_thrust_diff > 1e3, "{max_thrust_diff} N");
    assert!(
        compared as f64 * case.dt_s >= 20.0,
        "{compared} steps compared"
    );
    // Restored, the estimator repeats the second half exactly.
    let mut restored = assert_restores(&beside, &case, half, &saved);
    // A state without the akf's part is refused, not half-restored.
    let own_state = est_own.state();
    assert!(!restored.set_state(&own_state));
}

/// The fused estimator with a wind notch: the wind is the un-notched wind passed
/// through the same notch on the measured rotor speed, bit for bit; the thrust, the
/// wind's std and `valid` are untouched; and the saved state holds the notch.
#[test]
fn the_fused_wind_notch_filters_the_wind_alone() {
    use towerwse::calibration::WindNotch;
    use towerwse::estimator::notch::HarmonicNotch;
    let case = synthetic::case(60.0, 3);
    let plain = synthetic::fused_calibration();
    let mut notched = plain.clone();
    let setting = WindNotch {
        blade_count: 3,
        harmonics: 2,
        damping: 0.25,
    };
    notched.fused.as_mut().unwrap().wind_notch = Some(setting);
    notched.validate().unwrap();
    let mut a = WindSpeedEstimator::new(&plain, &Overrides::default()).unwrap();
    let mut b = WindSpeedEstimator::new(&notched, &Overrides::default()).unwrap();
    let mut alone = HarmonicNotch::new(3, 2, 0.25, plain.tower_model.sample_time_s).unwrap();
    let m = |k: usize| fused_measurements(&case, k);
    let half = case.thrust_n.len() / 2;
    let (mut max_diff, mut sum_a, mut sum_b): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut saved = Vec::new();
    for k in 0..case.thrust_n.len() {
        let (ea, eb) = (a.step(&m(k)), b.step(&m(k)));
        assert_eq!(
            eb.wind_speed_m_s,
            alone.step(ea.wind_speed_m_s, case.rotor_speed_rad_s[k]),
            "step {k}"
        );
        assert_eq!(ea.thrust_n, eb.thrust_n, "step {k}");
        assert_eq!(ea.wind_speed_std_m_s, eb.wind_speed_std_m_s, "step {k}");
        assert_eq!(ea.valid, eb.valid, "step {k}");
        max_diff = max_diff.max((ea.wind_speed_m_s - eb.wind_speed_m_s).abs());
        if k >= half {
            sum_a += ea.wind_speed_m_s;
            sum_b += eb.wind_speed_m_s;
        }
        if k == half {
            saved = b.state();
        }
    }
    // The notch did something, and kept the mean.
    assert!(max_diff > 1e-3, "{max_diff} m/s");
    let n = (case.thrust_n.len() - half) as f64;
    assert!((sum_a - sum_b).abs() / n < 0.01, "mean moved");
    // Restored, the estimator repeats the second half exactly.
    let mut restored = assert_restores(&notched, &case, half, &saved);
    // A state without the notch's part is refused, and so is a bad setting.
    assert!(!restored.set_state(&a.state()));
    let mut bad = notched.clone();
    bad.fused.as_mut().unwrap().wind_notch = Some(WindNotch {
        harmonics: 9,
        ..setting
    });
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("fused.wind_notch.harmonics"), "{e}");
}
