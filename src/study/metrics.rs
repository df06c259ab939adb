//! Metrics of one run, and the lifetime-weighted DEL of a campaign.
//!
//! The lifetime-weighted DEL over the wind bins `i` (one per simulated mean wind, edges
//! half-way between them) with Rayleigh probabilities at the IEC wind class's annual mean
//! `V_ave` (IEC 61400-1: class I 10 m/s, II 8.5, III 7.5),
//!
//! ```text
//! F(v) = 1 − exp(−π/4 (v / V_ave)²)     P_i = (F(hi_i) − F(lo_i)) / Σ_j (F(hi_j) − F(lo_j))
//! DEL_life = (Σ_i P_i mean_seeds(DEL_i,s^m))^(1/m)
//! ```
//!
//! is the 1 Hz DEL of the lifetime's load spectrum per second of operation in the
//! simulated range (the probabilities renormalised over the bins simulated; the seeds of a
//! bin averaged in damage, `DEL^m`, not in DEL).

use crate::sim::plant::Sample;

use super::rainflow;

/// Metrics of one run over the window after the start-up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunMetrics {
    /// Standard deviation of the rotor speed [rpm].
    pub rotor_speed_std_rpm: f64,
    /// Largest rotor speed over rated, relative [%] (negative if never reached).
    pub max_overspeed_pct: f64,
    /// Pitch travel, `Σ |Δβ|`, per second of window [deg/s].
    pub pitch_travel_deg_s: f64,
    /// Mean electrical power [kW].
    pub power_mean_kw: f64,
    /// Standard deviation of the electrical power [kW].
    pub power_std_kw: f64,
    /// Tower-base fore-aft DEL, m = 4, 1 Hz [kN m].
    pub tower_del_knm: f64,
    /// Blade-1 root out-of-plane DEL, m = 10, 1 Hz [kN m].
    pub blade_del_knm: f64,
    /// RMS error of the estimate fed to the controller against the rotor-averaged wind
    /// (NaN when the run feeds none) [m/s].
    pub estimate_rmse_m_s: f64,
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt()
}

/// The metrics of `samples` after `skip_s` [s]; `rated_rotor_speed_rad_s` for the
/// overspeed; `estimates` (one per sample, or empty) for the estimate's error.
pub fn metrics(
    samples: &[Sample],
    estimates: &[f64],
    skip_s: f64,
    rated_rotor_speed_rad_s: f64,
) -> RunMetrics {
    let first = samples.partition_point(|s| s.time_s < skip_s);
    let w = &samples[first..];
    if w.len() < 2 {
        return RunMetrics {
            estimate_rmse_m_s: f64::NAN,
            ..RunMetrics::default()
        };
    }
    let span = w[w.len() - 1].time_s - w[0].time_s;
    let rpm = 60.0 / (2.0 * std::f64::consts::PI);
    let col = |f: &dyn Fn(&Sample) -> f64| w.iter().map(f).collect::<Vec<f64>>();
    let speed = col(&|s| s.rotor_speed_rad_s);
    let power = col(&|s| s.generator_power_w / 1e3);
    let pitch_travel: f64 = w
        .windows(2)
        .map(|p| (p[1].pitch_rad - p[0].pitch_rad).abs())
        .sum::<f64>()
        .to_degrees();
    let max_speed = speed.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let estimate_rmse_m_s = if estimates.len() == samples.len() {
        let e = &estimates[first..];
        let se: f64 = e
            .iter()
            .zip(w)
            .map(|(v, s)| (v - s.rotor_avg_wind_m_s).powi(2))
            .sum();
        (se / e.len() as f64).sqrt()
    } else {
        f64::NAN
    };
    RunMetrics {
        rotor_speed_std_rpm: std_dev(&speed) * rpm,
        max_overspeed_pct: 100.0 * (max_speed / rated_rotor_speed_rad_s - 1.0),
        pitch_travel_deg_s: pitch_travel / span.max(1e-9),
        power_mean_kw: power.iter().sum::<f64>() / power.len() as f64,
        power_std_kw: std_dev(&power),
        tower_del_knm: rainflow::damage_equivalent_load(
            &col(&|s| s.tower_base_moment_n_m / 1e3),
            4.0,
            span,
        ),
        blade_del_knm: rainflow::damage_equivalent_load(
            &col(&|s| s.root_oop_moment_n_m / 1e3),
            10.0,
            span,
        ),
        estimate_rmse_m_s,
    }
}

/// IEC 61400-1 wind classes: the annual mean wind speed at hub height.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindClass {
    /// Class I: V_ave = 10 m/s.
    I,
    /// Class II: V_ave = 8.5 m/s.
    II,
    /// Class III: V_ave = 7.5 m/s.
    III,
}

impl WindClass {
    /// The annual mean wind speed V_ave [m/s].
    pub fn mean_wind_m_s(self) -> f64 {
        match self {
            WindClass::I => 10.0,
            WindClass::II => 8.5,
            WindClass::III => 7.5,
        }
    }

    /// "I", "II" or "III" (any case).
    pub fn parse(s: &str) -> Option<WindClass> {
        match s.to_ascii_uppercase().as_str() {
            "I" | "1" => Some(WindClass::I),
            "II" | "2" => Some(WindClass::II),
            "III" | "3" => Some(WindClass::III),
            _ => None,
        }
    }
}

/// The Rayleigh probabilities of the bins around the sorted, distinct mean winds `winds`
/// [m/s] at annual mean `mean_m_s` [m/s], renormalised to sum to 1 (see the module docs).
pub fn rayleigh_bin_weights(winds: &[f64], mean_m_s: f64) -> Vec<f64> {
    let cdf = |v: f64| 1.0 - (-std::f64::consts::FRAC_PI_4 * (v.max(0.0) / mean_m_s).powi(2)).exp();
    let n = winds.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 1 {
        return vec![1.0];
    }
    let edge = |k: usize| -> f64 {
        if k == 0 {
            winds[0] - 0.5 * (winds[1] - winds[0])
        } else if k == n {
            winds[n - 1] + 0.5 * (winds[n - 1] - winds[n - 2])
        } else {
            0.5 * (winds[k - 1] + winds[k])
        }
    };
    let p: Vec<f64> = (0..n).map(|k| cdf(edge(k + 1)) - cdf(edge(k))).collect();
    let total: f64 = p.iter().sum();
    p.into_iter().map(|x| x / total).collect()
}

/// The lifetime-weighted DEL [the DELs' unit] of `(mean wind [m/s], DEL)` pairs (several
/// seeds per wind allowed) with Wöhler exponent `m` at the class's annual mean wind.
pub fn lifetime_del(runs: &[(f64, f64)], m: f64, class: WindClass) -> f64 {
    let mut winds: Vec<f64> = runs.iter().map(|r| r.0).collect();
    winds.sort_by(f64::total_cmp);
    winds.dedup();
    let w = rayleigh_bin_weights(&winds, class.mean_wind_m_s());
    let damage: f64 = winds
        .iter()
        .zip(&w)
        .map(|(v, p)| {
            let d: Vec<f64> = runs
                .iter()
                .filter(|r| r.0 == *v)
                .map(|r| r.1.powf(m))
                .collect();
            p * d.iter().sum::<f64>() / d.len() as f64
        })
        .sum();
    damage.powf(1.0 / m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_known_run() {
        // 100 s at 10 Hz: rotor speed 1 ± 0.1 rad/s sine, pitch ramping 0 → 0.1 rad,
        // power constant, tower moment a 1 Hz sine of amplitude 1 MN m.
        let samples: Vec<Sample> = (0..=1000)
            .map(|k| {
                let t = k as f64 * 0.1;
                Sample {
                    time_s: t,
                    rotor_speed_rad_s: 1.0 + 0.1 * (0.5 * t).sin(),
                    pitch_rad: 0.001 * t,
                    generator_power_w: 2e6,
                    tower_base_moment_n_m: 1e6 * (2.0 * std::f64::consts::PI * 0.25 * t).sin(),
                    rotor_avg_wind_m_s: 10.0,
                    ..Sample::default()
                }
            })
            .collect();
        let est = vec![10.5; samples.len()];
        let m = metrics(&samples, &est, 0.0, 1.0);
        let rpm = 60.0 / (2.0 * std::f64::consts::PI);
        assert!(
            (m.rotor_speed_std_rpm / (0.1 / 2f64.sqrt() * rpm) - 1.0).abs() < 0.05,
            "{m:?}"
        );
        assert!((m.max_overspeed_pct - 10.0).abs() < 0.1, "{m:?}");
        assert!(
            (m.pitch_travel_deg_s - 0.001f64.to_degrees()).abs() < 1e-9,
            "{m:?}"
        );
        assert!((m.power_mean_kw - 2000.0).abs() < 1e-9 && m.power_std_kw < 1e-9);
        // 25 cycles of range 2000 kN m in 100 s: DEL = 2000 (25/100)^(1/4).
        let expect = 2000.0 * 0.25f64.powf(0.25);
        assert!(
            (m.tower_del_knm / expect - 1.0).abs() < 0.02,
            "{m:?} vs {expect}"
        );
        assert!((m.estimate_rmse_m_s - 0.5).abs() < 1e-12);
        assert!(metrics(&samples, &[], 0.0, 1.0).estimate_rmse_m_s.is_nan());
    }

    #[test]
    fn rayleigh_weights_and_lifetime_del() {
        // Bins 6, 9, 12: edges 4.5, 7.5, 10.5, 13.5 at V_ave = 10.
        let f = |v: f64| 1.0 - (-std::f64::consts::FRAC_PI_4 * (v / 10.0f64).powi(2)).exp();
        let w = rayleigh_bin_weights(&[6.0, 9.0, 12.0], 10.0);
        let raw = [f(7.5) - f(4.5), f(10.5) - f(7.5), f(13.5) - f(10.5)];
        let t: f64 = raw.iter().sum();
        for k in 0..3 {
            assert!((w[k] - raw[k] / t).abs() < 1e-12, "{w:?}");
        }
        // One bin: its damage-mean DEL. Two seeds of 1 and 2 at m = 4: (17/2)^(1/4).
        let d = lifetime_del(&[(9.0, 1.0), (9.0, 2.0)], 4.0, WindClass::I);
        assert!((d - 8.5f64.powf(0.25)).abs() < 1e-12, "{d}");
        // Three bins: the weighted power mean; a lower class mean weighs the low bin more.
        let runs = [(6.0, 1.0), (9.0, 2.0), (12.0, 3.0)];
        let d1 = lifetime_del(&runs, 4.0, WindClass::I);
        let e1 = (w[0] + w[1] * 16.0 + w[2] * 81.0).powf(0.25);
        assert!((d1 - e1).abs() < 1e-12);
        assert!(lifetime_del(&runs, 4.0, WindClass::III) < d1);
        assert_eq!(WindClass::parse("ii"), Some(WindClass::II));
        assert_eq!(WindClass::parse("IV"), None);
    }
}
