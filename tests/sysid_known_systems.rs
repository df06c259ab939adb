//! Subspace identification recovers known systems: a single lightly damped tower mode (a)
//! and a two-mode tower (b), with process and measurement noise (see `sysid_support`).
//! Tolerances: (a) frequency 1 %, damping 25 % relative, static gain 2 %; (b) both
//! frequencies 2 %; automatic order 2 on (a) and 4 on (b); free-run VAF > 95 % on a fresh
//! record. The options whose alternatives exist for the tests only (weightings, the
//! state regression, the gain from residuals, the largest-gap order) are tested inside
//! the crate (`src/sysid/tests.rs`), on the same systems.

mod sysid_support;

use sysid_support::*;
use towerwse::sysid::{identify, identify_with_validation, IdData, N4sidOptions, ValidationSource};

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
