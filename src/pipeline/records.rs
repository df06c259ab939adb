//! Stage 1, the records: the checks every calibration's records pass (one sample time,
//! the channels asked for), the copies with the sensor noise the FMU will see, and the
//! data the fits take from them (identification data, means, inverter records).

use super::{CalibrateError, CalibrateOptions, Signals};
use crate::calibration::ThrustMethod;
use crate::model::TowerSignal;
use crate::sysid::IdData;
use crate::train::Records;

/// Check `records` for a calibration with `opts`: at least one, one sample time, every
/// measurement asked for, and generator torque for the fused estimator. Each error names
/// the first record at fault.
pub fn check(records: &[Signals], opts: &CalibrateOptions) -> Result<(), CalibrateError> {
    let first = records.first().ok_or(CalibrateError::NoRecords)?;
    let dt = first.dt_s;
    if let Some(s) = records.iter().find(|s| (s.dt_s - dt).abs() > 1e-9 * dt) {
        return Err(CalibrateError::MixedSampleTimes {
            record: s.path.clone(),
            dt_s: s.dt_s,
            first: first.path.clone(),
            first_dt_s: dt,
        });
    }
    for m in &opts.measurements {
        if let Some(s) = records.iter().find(|s| s.tower(*m).is_none()) {
            return Err(CalibrateError::MeasurementMissing {
                record: s.path.clone(),
                signal: m.name(),
                channel: m.channel(),
            });
        }
    }
    if opts.method == ThrustMethod::Fused {
        require_generator_torque(records)?;
    }
    Ok(())
}

/// Refuse records without generator torque, naming the first.
pub fn require_generator_torque(records: &[Signals]) -> Result<(), CalibrateError> {
    match records.iter().find(|s| s.generator_torque_n_m.is_none()) {
        Some(s) => Err(CalibrateError::NoGeneratorTorque {
            record: s.path.clone(),
        }),
        None => Ok(()),
    }
}

/// What the FMU will measure: each record's deflection plus the sensor noise of
/// standard deviation `std_m` [m], record `k` seeded with `seed + k`.
pub fn noisy(parts: &[Signals], std_m: f64, seed: u64) -> Result<Vec<Signals>, CalibrateError> {
    parts
        .iter()
        .enumerate()
        .map(|(k, s)| s.with_deflection_noise(std_m, seed + k as u64))
        .collect()
}

/// Identification data (thrust to tower-top deflection) from signal records.
pub fn id_data(parts: &[Signals]) -> IdData {
    IdData {
        u: parts.iter().map(|s| s.thrust_n.clone()).collect(),
        y: parts.iter().map(|s| vec![s.deflection_m.clone()]).collect(),
        ts: parts.first().map_or(0.0, |s| s.dt_s),
        output_channels: vec![TowerSignal::Deflection.channel().into()],
    }
}

/// Identification data from thrust to the tower `signals` (model outputs, in order);
/// fails naming the record that lacks one.
pub fn id_data_of(parts: &[Signals], signals: &[TowerSignal]) -> Result<IdData, CalibrateError> {
    let mut y = Vec::new();
    for s in parts {
        let mut ys = Vec::new();
        for &t in signals {
            ys.push(
                s.tower(t)
                    .ok_or_else(|| CalibrateError::ChannelMissing {
                        record: s.path.clone(),
                        signal: t.name(),
                        channel: t.channel(),
                    })?
                    .to_vec(),
            );
        }
        y.push(ys);
    }
    Ok(IdData {
        u: parts.iter().map(|s| s.thrust_n.clone()).collect(),
        y,
        ts: parts.first().map_or(0.0, |s| s.dt_s),
        output_channels: signals.iter().map(|t| t.channel().to_string()).collect(),
    })
}

/// The mean of `x`; 0 if it is empty.
pub(crate) fn signal_mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// Mean thrust over records [N].
pub fn mean_thrust(parts: &[Signals]) -> f64 {
    signal_mean(
        &parts
            .iter()
            .flat_map(|s| s.thrust_n.iter().copied())
            .collect::<Vec<_>>(),
    )
}

/// Mean reference wind over records [m/s].
pub fn mean_wind(parts: &[Signals]) -> f64 {
    signal_mean(
        &parts
            .iter()
            .flat_map(|s| s.wind_m_s.iter().copied())
            .collect::<Vec<_>>(),
    )
}

/// The inverter's training records from signals, with `wind` as the truth, for air of
/// `rho` [kg/m³] and a rotor of `radius` [m].
pub fn records_for(parts: &[Signals], rho: f64, radius: f64) -> Records {
    let cat = |f: &dyn Fn(&Signals) -> &Vec<f64>| {
        parts.iter().flat_map(|s| f(s).iter().copied()).collect()
    };
    Records {
        thrust_n: cat(&|s| &s.thrust_n),
        rotor_speed_rad_s: cat(&|s| &s.rotor_speed_rad_s),
        pitch_rad: cat(&|s| &s.pitch_rad),
        wind_m_s: cat(&|s| &s.wind_m_s),
        air_density_kg_m3: rho,
        rotor_radius_m: radius,
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::record;
    use super::*;

    #[test]
    fn records_must_share_one_sample_time_and_hold_what_is_asked() {
        let opts = CalibrateOptions::default();
        assert!(matches!(check(&[], &opts), Err(CalibrateError::NoRecords)));
        let (a, mut b) = (record("a.csv", 100, 0.1), record("b.csv", 100, 0.1));
        check(&[a.clone(), b.clone()], &opts).unwrap();
        b.dt_s = 0.05;
        let e = check(&[a.clone(), b], &opts).unwrap_err();
        assert!(matches!(e, CalibrateError::MixedSampleTimes { .. }), "{e}");
        assert!(
            e.to_string().contains("b.csv has sample time 0.05 s"),
            "{e}"
        );
        let asked = CalibrateOptions {
            measurements: vec![TowerSignal::Moment],
            ..CalibrateOptions::default()
        };
        let e = check(std::slice::from_ref(&a), &asked).unwrap_err();
        assert!(
            matches!(e, CalibrateError::MeasurementMissing { .. }),
            "{e}"
        );
        let fused = CalibrateOptions {
            method: ThrustMethod::Fused,
            ..CalibrateOptions::default()
        };
        let e = check(std::slice::from_ref(&a), &fused).unwrap_err();
        assert!(e.to_string().contains("a.csv: no generator torque"), "{e}");
    }

    #[test]
    fn the_noise_is_seeded_per_record_and_zero_noise_copies() {
        let r = [record("a.csv", 200, 0.1), record("b.csv", 200, 0.1)];
        assert_eq!(noisy(&r, 0.0, 7).unwrap(), r.to_vec());
        let n1 = noisy(&r, 0.01, 7).unwrap();
        assert_eq!(n1, noisy(&r, 0.01, 7).unwrap());
        // Record 1 with seed 7 is record 0 with seed 8.
        assert_eq!(
            n1[1].deflection_m,
            noisy(&r[..1], 0.01, 8).unwrap()[0].deflection_m
        );
        assert_ne!(n1[0].deflection_m, r[0].deflection_m);
        assert!(matches!(
            noisy(&r, -1.0, 7),
            Err(CalibrateError::DeflectionNoise { .. })
        ));
    }

    #[test]
    fn identification_data_names_the_record_without_a_channel() {
        let r = [record("a.csv", 50, 0.1)];
        let d = id_data_of(&r, &[TowerSignal::Deflection]).unwrap();
        assert_eq!(d.y[0][0], r[0].deflection_m);
        assert_eq!(d, id_data(&r));
        let e = id_data_of(&r, &[TowerSignal::Acceleration]).unwrap_err();
        assert!(
            e.to_string()
                .ends_with("a.csv has no acceleration channel (YawBrTAxp)"),
            "{e}"
        );
    }

    #[test]
    fn means_run_over_all_samples_of_all_records() {
        let mut a = record("a.csv", 2, 0.1);
        let mut b = record("b.csv", 1, 0.1);
        a.thrust_n = vec![1.0, 2.0];
        b.thrust_n = vec![6.0];
        assert_eq!(mean_thrust(&[a.clone(), b]), 3.0);
        assert_eq!(mean_thrust(&[]), 0.0);
        let rec = records_for(&[a.clone()], 1.2, 40.0);
        assert_eq!(rec.thrust_n, a.thrust_n);
        assert_eq!(rec.rotor_radius_m, 40.0);
    }
}
