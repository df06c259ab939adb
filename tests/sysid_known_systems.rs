//! Subspace identification recovers known systems: a single lightly damped tower mode (a)
//! and a two-mode tower (b), with process and measurement noise (see `sysid_support`).
//! Tolerances: (a) frequency 1 %, damping 25 % relative, static gain 2 %; (b) both
//! frequencies 2 %; automatic order 2 on (a) and 4 on (b); free-run VAF > 95 % on a fresh
//! record.

mod sysid_support;

use sysid_support::*;
use towerwse::sysid::{
    identify, identify_with_validation, predict_one_step, vaf, Algorithm, GainMethod, IdData,
    Identification, N4sidOptions, OrderSelection, ValidationSource, Weighting,
};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn check_one_mode(id: &Identification, what: &str) {
    let truth = one_mode()[0];
    let modes = &id.report.modes;
    assert_eq!(modes.len(), 1, "{what}: modes {modes:?}");
    assert!(
        rel(modes[0].frequency_hz, truth.freq_hz) < 0.01,
        "{what}: {modes:?}"
    );
    assert!(
        rel(modes[0].damping_ratio, truth.zeta) < 0.25,
        "{what}: {modes:?}"
    );
    let g = id.report.static_gain[0];
    assert!(rel(g, truth.gain) < 0.02, "{what}: static gain {g}");
    assert!(id.report.spectral_radius < 1.0);
}

#[test]
fn single_mode_is_recovered_with_automatic_order_two() {
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 16000, 3.0, 1);
    let (uv, yv) = simulate_record(&one_mode(), GOOD_SNR, 8000, 3.0, 101);
    let id = identify_with_validation(&as_data(u, y), &as_data(uv, yv), &N4sidOptions::default())
        .unwrap();
    assert!(id.report.order_automatic);
    assert_eq!(
        id.report.order, 2,
        "singular values {:?}",
        id.report.singular_values
    );
    check_one_mode(&id, "one mode");
    assert_eq!(id.report.validation, ValidationSource::Separate);
    assert!(id.report.vaf_free_run[0] > 95.0, "{}", id.report);
    assert!(id.report.vaf_one_step[0] > 95.0, "{}", id.report);
    // D is forced to zero by default.
    assert_eq!(id.model.d[(0, 0)], 0.0);
    // The display names the numbers.
    let text = id.report.to_string();
    assert!(
        text.contains("order n = 2") && text.contains("TTDspFA"),
        "{text}"
    );
}

#[test]
fn two_modes_are_recovered_with_automatic_order_four() {
    let (u, y) = simulate_record(&two_modes(), GOOD_SNR, 16000, 3.0, 2);
    let (uv, yv) = simulate_record(&two_modes(), GOOD_SNR, 8000, 3.0, 102);
    let id = identify_with_validation(&as_data(u, y), &as_data(uv, yv), &N4sidOptions::default())
        .unwrap();
    assert_eq!(
        id.report.order, 4,
        "singular values {:?}",
        id.report.singular_values
    );
    let modes = &id.report.modes;
    assert_eq!(modes.len(), 2, "{modes:?}");
    for (m, t) in modes.iter().zip(two_modes()) {
        assert!(rel(m.frequency_hz, t.freq_hz) < 0.02, "{modes:?}");
        assert!(rel(m.damping_ratio, t.zeta) < 0.3, "{modes:?}");
    }
    let g = id.report.static_gain[0];
    assert!(
        rel(g, true_static_gain(&two_modes())) < 0.02,
        "static gain {g}"
    );
    assert!(id.report.vaf_free_run[0] > 95.0, "{}", id.report);
}

#[test]
fn several_records_are_combined() {
    // Three short experiments (none enough on its own for 1 % accuracy) identify as one.
    let mut data = IdData {
        u: Vec::new(),
        y: Vec::new(),
        ts: TS,
        output_channels: vec!["TTDspFA".into()],
    };
    for seed in [11, 12, 13] {
        let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 6000, 3.0, seed);
        data.u.push(u);
        data.y.push(vec![y]);
    }
    let id = identify(&data, &N4sidOptions::default()).unwrap();
    assert_eq!(id.report.identification_columns, 3 * (4500 - 80 + 1));
    assert_eq!(id.report.order, 2);
    check_one_mode(&id, "three records");
    assert!(id.report.vaf_free_run[0] > 95.0, "{}", id.report);
}

#[test]
fn moesp_and_cva_weightings_recover_the_mode() {
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 16000, 3.0, 3);
    let data = as_data(u, y);
    for w in [Weighting::Moesp, Weighting::Cva] {
        let opts = N4sidOptions {
            weighting: w,
            order: Some(2),
            ..N4sidOptions::default()
        };
        let id = identify(&data, &opts).unwrap();
        check_one_mode(&id, &format!("{w:?}"));
        if w == Weighting::Cva {
            // Canonical correlations lie in [0, 1].
            assert!(id.report.singular_values.iter().all(|&s| s <= 1.0 + 1e-9));
        }
    }
}

#[test]
fn state_regression_algorithm_recovers_the_mode() {
    // Van Overschee & De Moor's Algorithm 1 (docs/method.md §3, the paper's form).
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 16000, 3.0, 7);
    let opts = N4sidOptions {
        algorithm: Algorithm::StateRegression,
        ..N4sidOptions::default()
    };
    let id = identify(&as_data(u, y), &opts).unwrap();
    assert_eq!(id.report.order, 2);
    check_one_mode(&id, "state regression");
}

#[test]
fn decimated_identification_keeps_the_mode() {
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 20000, 3.0, 4);
    let opts = N4sidOptions {
        decimation: 4,
        horizon: 20,
        ..N4sidOptions::default()
    };
    let id = identify(&as_data(u, y), &opts).unwrap();
    assert!((id.model.sample_time_s - 4.0 * TS).abs() < 1e-15);
    assert_eq!(
        id.report.order, 2,
        "singular values {:?}",
        id.report.singular_values
    );
    check_one_mode(&id, "decimated by 4");
}

#[test]
fn estimated_feed_through_of_a_displacement_is_near_zero() {
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 16000, 3.0, 5);
    let opts = N4sidOptions {
        force_zero_d: false,
        ..N4sidOptions::default()
    };
    let id = identify(&as_data(u, y), &opts).unwrap();
    check_one_mode(&id, "D estimated");
    // Physical D [m/N] against the static compliance.
    let d = id.model.d[(0, 0)] * id.model.output_scale[0] / id.model.input_scale_n;
    assert!(d.abs() < 0.01 * one_mode()[0].gain, "D = {d}");
}

#[test]
fn innovation_covariance_matches_the_predictor_residuals() {
    // The Kalman predictor is (near) optimal, so its residual variance on fresh data is
    // Re; both gain methods must give a predictor close to that.
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 16000, 3.0, 6);
    let (uv, yv) = simulate_record(&one_mode(), GOOD_SNR, 8000, 3.0, 106);
    let data = as_data(u, y);
    for gain in [GainMethod::Riccati, GainMethod::Residuals] {
        let opts = N4sidOptions {
            gain,
            validation_fraction: 0.0,
            ..N4sidOptions::default()
        };
        let id = identify(&data, &opts).unwrap();
        assert_eq!(id.report.validation, ValidationSource::IdentificationData);
        let yh = predict_one_step(&id.model, &uv, std::slice::from_ref(&yv)).unwrap();
        let skip = 2000; // predictor transient from the zero state
        let e: Vec<f64> = yv[skip..]
            .iter()
            .zip(&yh[0][skip..])
            .map(|(a, b)| a - b)
            .collect();
        let var_e = e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64;
        let re = id.model.innovation_covariance[(0, 0)] * id.model.output_scale[0].powi(2);
        assert!(
            rel(var_e, re) < 0.1,
            "{gain:?}: residual var {var_e}, Re {re}"
        );
        let v = vaf(&yv[skip..], &yh[0][skip..]).unwrap();
        assert!(v > 99.0, "{gain:?}: one-step VAF {v}");
    }
}

/// Noise-free records whose deflections carry different offsets (as records from
/// different operating points can): the largest singular-value gap then includes a pole
/// at z ≈ 1 that only absorbs the offsets. The automatic order refuses it (it would make
/// the augmented Kalman filter's thrust drift) and keeps the tower mode.
#[test]
fn automatic_order_refuses_a_drift_mode() {
    let quiet = Noise {
        process: 0.0,
        measurement: 0.0,
    };
    let mut data = IdData {
        u: Vec::new(),
        y: Vec::new(),
        ts: TS,
        output_channels: vec!["TTDspFA".into()],
    };
    for (seed, offset_m) in [(21, 0.0), (22, 0.004), (23, -0.003)] {
        let (u, y) = simulate_record(&one_mode(), quiet, 6000, 3.0, seed);
        data.u.push(u);
        data.y.push(vec![y.iter().map(|v| v + offset_m).collect()]);
    }
    let opts = N4sidOptions {
        validation_fraction: 0.0,
        ..N4sidOptions::default()
    };
    let id = identify(&data, &opts).unwrap();
    eprintln!("{}", id.report);
    assert_eq!(id.report.order, 2, "{}", id.report);
    check_one_mode(&id, "offset records");
    let refused = &id.report.rejected_orders;
    assert!(
        refused.iter().any(|r| r.reason.contains("slower than")),
        "{refused:?}"
    );
    // The largest gap alone would take the drift mode: with the check it takes the
    // next gap; without it (slowest accepted mode 0 Hz) it keeps order 3.
    let gap = N4sidOptions {
        order_selection: OrderSelection::LargestGap,
        ..opts.clone()
    };
    let id = identify(&data, &gap).unwrap();
    assert_eq!(id.report.order, 2, "{}", id.report);
    assert_eq!(id.report.rejected_orders[0].order, 3, "{}", id.report);
    let unchecked = identify(
        &data,
        &N4sidOptions {
            slowest_mode_hz: 0.0,
            ..gap
        },
    );
    if let Ok(id) = unchecked {
        assert!(id.report.order > 2, "{}", id.report);
    }
}
