//! Synthetic records for the pipeline's unit tests.

use super::Signals;
use std::path::PathBuf;

/// A record `name` of `n` samples at `dt_s` [s]: a slow wind sine around 10 m/s, the
/// thrust following its square, the deflection following the thrust, the rotor at
/// 1.5 rad/s and fine pitch; no optional channel.
pub fn record(name: &str, n: usize, dt_s: f64) -> Signals {
    let wind: Vec<f64> = (0..n)
        .map(|k| 10.0 + (0.5 * k as f64 * dt_s).sin())
        .collect();
    let thrust: Vec<f64> = wind.iter().map(|v| 2e3 * v * v).collect();
    Signals {
        path: PathBuf::from("dir").join(name),
        t0_s: 0.0,
        dt_s,
        deflection_m: thrust.iter().map(|t| 1e-6 * t).collect(),
        thrust_n: thrust,
        acceleration_m_s2: None,
        base_moment_n_m: None,
        generator_torque_n_m: None,
        rotor_speed_rad_s: vec![1.5; n],
        pitch_rad: vec![0.0; n],
        wind_m_s: wind,
    }
}
