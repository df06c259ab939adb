//! The identification's options whose alternatives are compiled for the tests only
//! ([`super::options`]): each recovers the known one-mode tower of `sysid_support`
//! (`tests/sysid_support`, shared with the integration tests) as the defaults do
//! (`tests/sysid_known_systems.rs`).

use super::sysid_support::*;
use super::{
    identify, predict_one_step, vaf, Algorithm, GainMethod, IdData, N4sidOptions, OrderSelection,
    ValidationSource, Weighting,
};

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
