//! Uniform wind: one speed over the rotor plane that varies only in time, with an optional
//! power-law shear.
//!
//! The hub-height speed is piecewise linear between knots `(t_i, V_i)` with non-decreasing
//! times; two knots at the same time make a step. Before the first knot and after the last,
//! the end value is held. With shear, `u(t, z) = V(t) (z / z_hub)^α`; v = w = 0.

use std::path::Path;

use super::error::{non_negative, WindError};
use super::shear::PowerLawShear;
use super::source::WindSource;

/// A spatially uniform wind varying in time (optionally sheared).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UniformWind {
    /// Knot times, non-decreasing [s].
    times_s: Vec<f64>,
    /// Hub-height speed at each knot [m/s].
    speeds_m_s: Vec<f64>,
    /// Vertical shear; `None` for a speed that is the same at every height.
    shear: Option<PowerLawShear>,
}

impl UniformWind {
    /// A wind from knots: times [s] non-decreasing and finite, speeds [m/s] finite and ≥ 0.
    pub fn from_series(times_s: Vec<f64>, speeds_m_s: Vec<f64>) -> Result<Self, WindError> {
        if times_s.is_empty() || times_s.len() != speeds_m_s.len() {
            return Err(WindError::InvalidSeries {
                name: "speeds_m_s",
                index: times_s.len().min(speeds_m_s.len()),
                message: format!(
                    "need as many speeds as times, at least one ({} times, {} speeds)",
                    times_s.len(),
                    speeds_m_s.len()
                ),
            });
        }
        for (i, (&t, &v)) in times_s.iter().zip(&speeds_m_s).enumerate() {
            if !t.is_finite() || (i > 0 && t < times_s[i - 1]) {
                return Err(WindError::InvalidSeries {
                    name: "times_s",
                    index: i,
                    message: format!("time {t} is not finite or decreases"),
                });
            }
            if !(v.is_finite() && v >= 0.0) {
                return Err(WindError::InvalidSeries {
                    name: "speeds_m_s",
                    index: i,
                    message: format!("speed {v} m/s is not finite or is negative"),
                });
            }
        }
        Ok(Self {
            times_s,
            speeds_m_s,
            shear: None,
        })
    }

    /// A constant speed `speed_m_s` [m/s].
    pub fn constant(speed_m_s: f64) -> Result<Self, WindError> {
        Self::from_series(vec![0.0], vec![speed_m_s])
    }

    /// A linear ramp from `v0_m_s` at `t0_s` to `v1_m_s` at `t1_s` (held outside) [s, m/s].
    pub fn ramp(t0_s: f64, v0_m_s: f64, t1_s: f64, v1_m_s: f64) -> Result<Self, WindError> {
        Self::from_series(vec![t0_s, t1_s], vec![v0_m_s, v1_m_s])
    }

    /// Steps: `initial_m_s` [m/s], then at each `(t_s, v_m_s)` a change to `v_m_s`, taking
    /// `rise_time_s` [s] (0 for a jump) from `t_s` on. Step times must increase by at least the
    /// rise time.
    pub fn steps(
        initial_m_s: f64,
        steps: &[(f64, f64)],
        rise_time_s: f64,
    ) -> Result<Self, WindError> {
        non_negative("rise_time_s", rise_time_s)?;
        let mut t = vec![0.0];
        let mut v = vec![initial_m_s];
        for &(ts, vs) in steps {
            let last = *v.last().unwrap_or(&initial_m_s);
            t.push(ts);
            v.push(last);
            t.push(ts + rise_time_s);
            v.push(vs);
        }
        if let Some(&first) = t.get(1) {
            if first < 0.0 {
                t[0] = first;
            }
        }
        Self::from_series(t, v)
    }

    /// The preset for the paper's uniform-wind test (its Figure 4 shows a uniform wind varying
    /// in time): a staircase 8 → 10 → 12 → 14 → 16 → 14 → 12 → 10 → 8 m/s, each level held
    /// 50 s with 1 s linear transitions (steps at 50, 100, …, 400 s; 450 s in all). It crosses
    /// below-rated, rated and above-rated operation of a 1.5 MW to 5 MW turbine both ways.
    pub fn paper_steps() -> Self {
        let levels = [8.0, 10.0, 12.0, 14.0, 16.0, 14.0, 12.0, 10.0, 8.0];
        let mut times_s = vec![0.0];
        let mut speeds_m_s = vec![levels[0]];
        for (i, pair) in levels.windows(2).enumerate() {
            let t = 50.0 * (i + 1) as f64;
            times_s.extend([t, t + 1.0]);
            speeds_m_s.extend([pair[0], pair[1]]);
        }
        times_s.push(450.0);
        speeds_m_s.push(levels[levels.len() - 1]);
        Self {
            times_s,
            speeds_m_s,
            shear: None,
        }
    }

    /// Reads a hub-height series from a CSV file: time [s] in the first column, speed [m/s] in
    /// the second, further columns ignored. One header line (not numeric) is allowed; blank
    /// lines and lines starting with `#` are skipped. The reference file
    /// `wind_Kaimal_1224_uniform.csv` (AeroDyn hub-height columns) reads as is.
    pub fn from_csv(path: impl AsRef<Path>) -> Result<Self, WindError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| WindError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut t = Vec::new();
        let mut v = Vec::new();
        let mut first_content = true;
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut cols = line.split(',').map(str::trim);
            let parsed = (
                cols.next().map(str::parse::<f64>),
                cols.next().map(str::parse::<f64>),
            );
            match parsed {
                (Some(Ok(a)), Some(Ok(b))) => {
                    t.push(a);
                    v.push(b);
                    first_content = false;
                }
                _ if first_content => first_content = false, // header
                _ => {
                    return Err(WindError::Parse {
                        path: path.to_path_buf(),
                        line: i + 1,
                        message: format!("expected `time, speed, ...` numbers, got `{line}`"),
                    })
                }
            }
        }
        Self::from_series(t, v).map_err(|e| match e {
            WindError::InvalidSeries { index, message, .. } => WindError::Parse {
                path: path.to_path_buf(),
                line: index + 1,
                message,
            },
            other => other,
        })
    }

    /// Adds a power-law shear of exponent `exponent` [-] about `hub_height_m` [m].
    pub fn with_shear(mut self, hub_height_m: f64, exponent: f64) -> Result<Self, WindError> {
        self.shear = Some(PowerLawShear::new(hub_height_m, exponent)?);
        Ok(self)
    }

    /// Knot times [s].
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// Hub-height speed at time `t_s` [s] [m/s].
    pub fn hub_speed_at(&self, t_s: f64) -> f64 {
        let (t, v) = (&self.times_s, &self.speeds_m_s);
        let n = t.len();
        if n == 0 {
            return 0.0;
        }
        if t_s.is_nan() || t_s <= t[0] {
            return v[0];
        }
        if t_s >= t[n - 1] {
            return v[n - 1];
        }
        // First knot strictly after t_s; the one before is at or before t_s.
        let hi = t.partition_point(|&x| x <= t_s).clamp(1, n - 1);
        let lo = hi - 1;
        let span = t[hi] - t[lo];
        if span <= 0.0 {
            return v[hi];
        }
        v[lo] + (v[hi] - v[lo]) * (t_s - t[lo]) / span
    }

    /// Longitudinal speed at time `t_s` [s] and height `z_m` [m] [m/s].
    pub fn speed_at(&self, t_s: f64, z_m: f64) -> f64 {
        let f = self.shear.map_or(1.0, |s| s.factor(z_m));
        self.hub_speed_at(t_s) * f
    }
}

impl WindSource for UniformWind {
    fn velocity(&self, t_s: f64, _y_m: f64, z_m: f64) -> [f64; 3] {
        [self.speed_at(t_s, z_m), 0.0, 0.0]
    }

    fn hub_speed(&self, t_s: f64) -> f64 {
        self.hub_speed_at(t_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_ramps_and_holds() {
        let w = UniformWind::steps(8.0, &[(10.0, 12.0), (20.0, 6.0)], 2.0).unwrap();
        assert_eq!(w.hub_speed_at(-5.0), 8.0);
        assert_eq!(w.hub_speed_at(10.0), 8.0);
        assert!((w.hub_speed_at(11.0) - 10.0).abs() < 1e-12);
        assert_eq!(w.hub_speed_at(15.0), 12.0);
        assert!((w.hub_speed_at(21.5) - 7.5).abs() < 1e-12);
        assert_eq!(w.hub_speed_at(1e6), 6.0);
        let jump = UniformWind::steps(8.0, &[(10.0, 12.0)], 0.0).unwrap();
        assert_eq!(jump.hub_speed_at(9.999), 8.0);
        assert_eq!(jump.hub_speed_at(10.0), 12.0);
        let r = UniformWind::ramp(0.0, 4.0, 100.0, 24.0).unwrap();
        assert!((r.hub_speed_at(25.0) - 9.0).abs() < 1e-12);
    }

    #[test]
    fn paper_preset_is_the_documented_staircase() {
        let w = UniformWind::paper_steps();
        let expect = [8.0, 10.0, 12.0, 14.0, 16.0, 14.0, 12.0, 10.0, 8.0];
        for (i, e) in expect.iter().enumerate() {
            assert_eq!(w.hub_speed_at(25.0 + 50.0 * i as f64), *e);
        }
        assert_eq!(*w.times_s().last().unwrap(), 450.0);
    }

    #[test]
    fn shear_applies_power_law() {
        let w = UniformWind::constant(10.0)
            .unwrap()
            .with_shear(80.0, 0.2)
            .unwrap();
        let [u, v, wv] = w.velocity(3.0, 17.0, 40.0);
        assert!((u - 10.0 * 0.5f64.powf(0.2)).abs() < 1e-12);
        assert_eq!((v, wv), (0.0, 0.0));
        assert_eq!(w.hub_speed(3.0), 10.0);
    }

    #[test]
    fn bad_series_are_refused_with_index() {
        let e = UniformWind::from_series(vec![0.0, 2.0, 1.0], vec![1.0; 3]).unwrap_err();
        assert!(e.to_string().contains("index 2"), "{e}");
        let e = UniformWind::from_series(vec![0.0, 1.0], vec![1.0, -2.0]).unwrap_err();
        assert!(e.to_string().contains("speeds_m_s"), "{e}");
        assert!(UniformWind::constant(f64::NAN).is_err());
        assert!(UniformWind::from_series(vec![], vec![]).is_err());
    }

    #[test]
    fn reads_reference_hub_height_csv() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/reference/WindPACT_1.5MW/wind_Kaimal_1224_uniform.csv"
        );
        let w = UniformWind::from_csv(path).unwrap();
        assert_eq!(w.times_s().len(), 13_200);
        assert_eq!(w.hub_speed_at(0.0), 12.99);
        // README: over 10–610 s the mean is 12.17 m/s.
        let n = 12_000;
        let mean: f64 = (0..n)
            .map(|i| w.hub_speed_at(10.0 + 0.05 * i as f64))
            .sum::<f64>()
            / n as f64;
        assert!((mean - 12.17).abs() < 0.01, "{mean}");
    }

    #[test]
    fn bad_csv_names_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("w.csv");
        std::fs::write(&p, "t,v\n0,8\n1,abc\n").unwrap();
        let e = UniformWind::from_csv(&p).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        assert!(UniformWind::from_csv(dir.path().join("missing.csv")).is_err());
    }
}
