//! Bad data and options are refused with specific errors; unstable results are refused or
//! reflected into the unit circle, as asked.

mod sysid_support;

use sysid_support::*;
use towerwse::sysid::{identify, IdData, N4sidOptions, Stability, SysIdError};

fn small_record() -> IdData {
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 3000, 3.0, 9);
    as_data(u, y)
}

#[test]
fn record_too_short_for_the_horizon_names_samples_needed_and_available() {
    let mut data = small_record();
    data.u.push(data.u[0][..50].to_vec());
    data.y.push(vec![data.y[0][0][..50].to_vec()]);
    let err = identify(&data, &N4sidOptions::default()).unwrap_err();
    // 50 samples, 25 % held out (12.5 rounds to 13) -> 37 for identification, horizon 40 needs 80.
    assert_eq!(
        err,
        SysIdError::RecordTooShort {
            record: 1,
            needed: 80,
            available: 37,
            horizon: 40,
            decimation: 1
        }
    );
    assert!(err.to_string().contains("37") && err.to_string().contains("80"));
}

#[test]
fn order_above_the_horizon_limit_is_refused() {
    let opts = N4sidOptions {
        horizon: 5,
        order: Some(6),
        ..N4sidOptions::default()
    };
    match identify(&small_record(), &opts) {
        Err(SysIdError::OrderTooLarge {
            order: 6, max: 4, ..
        }) => {}
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn non_finite_sample_is_located() {
    let mut data = small_record();
    data.y[0][0][1234] = f64::NAN;
    match identify(&data, &N4sidOptions::default()) {
        Err(SysIdError::NonFinite {
            record: 0,
            channel,
            sample: 1234,
            ..
        }) => assert_eq!(channel, "TTDspFA"),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn constant_channel_and_mismatched_lengths_are_refused() {
    let mut data = small_record();
    data.u[0] = vec![1e5; data.u[0].len()];
    assert!(matches!(
        identify(&data, &N4sidOptions::default()),
        Err(SysIdError::ConstantChannel { .. })
    ));
    let mut data = small_record();
    data.y[0][0].pop();
    assert!(matches!(
        identify(&data, &N4sidOptions::default()),
        Err(SysIdError::Inconsistent { record: 0, .. })
    ));
    for opts in [
        N4sidOptions {
            horizon: 1,
            ..N4sidOptions::default()
        },
        N4sidOptions {
            decimation: 0,
            ..N4sidOptions::default()
        },
        N4sidOptions {
            validation_fraction: 0.95,
            ..N4sidOptions::default()
        },
    ] {
        assert!(matches!(
            identify(&small_record(), &opts),
            Err(SysIdError::InvalidOption { .. })
        ));
    }
}

/// A slowly diverging first-order system `x+ = 1.002 x + u`, `y = x + v`.
fn unstable_record() -> IdData {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let nrm = Normal::new(0.0, 1.0).unwrap();
    let n = 3000;
    let mut x = 0.0;
    let (mut u, mut y) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let uk: f64 = nrm.sample(&mut rng);
        u.push(uk);
        y.push(x + 0.01 * nrm.sample(&mut rng));
        x = 1.002 * x + uk;
    }
    IdData::single(u, vec![y], 0.1, vec!["y".into()])
}

#[test]
fn unstable_result_is_refused_or_reflected() {
    let opts = N4sidOptions {
        horizon: 10,
        order: Some(1),
        validation_fraction: 0.0,
        ..N4sidOptions::default()
    };
    match identify(&unstable_record(), &opts) {
        Err(SysIdError::Unstable { spectral_radius }) => {
            assert!((spectral_radius - 1.002).abs() < 5e-4, "{spectral_radius}")
        }
        other => panic!("unexpected {other:?}"),
    }
    let opts = N4sidOptions {
        stability: Stability::Reflect,
        ..opts
    };
    let id = identify(&unstable_record(), &opts).unwrap();
    assert!(id.report.stabilised);
    assert!((id.report.spectral_radius - 1.0 / 1.002).abs() < 5e-4);
}
