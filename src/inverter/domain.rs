//! The region of (normalised thrust, pitch) an inverter is valid on.

use super::error::{increasing, InverterError};
use serde::{Deserialize, Serialize};

/// Valid inputs of an inverter: for each pitch, an interval of normalised thrust
/// `T / (½ρπR⁴ω²)`, linearly interpolated between the listed pitch angles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Pitch angles at which the bounds are given, increasing [rad].
    pub pitch_rad: Vec<f64>,
    /// Smallest normalised thrust at each pitch [1].
    pub ratio_min: Vec<f64>,
    /// Largest normalised thrust at each pitch [1].
    pub ratio_max: Vec<f64>,
}

/// Where a query fell relative to the domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clamped {
    /// Normalised thrust, clamped into the domain [1].
    pub ratio: f64,
    /// Pitch, clamped into the domain [rad].
    pub pitch_rad: f64,
    /// True if the query was inside the domain (nothing was clamped).
    pub inside: bool,
}

impl Domain {
    /// Clamp `(ratio, pitch)` into the domain and say whether it was inside.
    /// A non-finite query is reported as outside and mapped to the domain's middle.
    pub fn clamp(&self, ratio: f64, pitch_rad: f64) -> Clamped {
        let n = self.pitch_rad.len();
        let (p_lo, p_hi) = (self.pitch_rad[0], self.pitch_rad[n - 1]);
        if !(ratio.is_finite() && pitch_rad.is_finite()) {
            let p = 0.5 * (p_lo + p_hi);
            let (lo, hi) = self.bounds_at(p);
            return Clamped {
                ratio: 0.5 * (lo + hi),
                pitch_rad: p,
                inside: false,
            };
        }
        let p = pitch_rad.clamp(p_lo, p_hi);
        let (lo, hi) = self.bounds_at(p);
        let r = ratio.clamp(lo, hi);
        Clamped {
            ratio: r,
            pitch_rad: p,
            inside: p == pitch_rad && r == ratio,
        }
    }

    /// Interpolated `(ratio_min, ratio_max)` at a pitch inside the domain's pitch range.
    pub fn bounds_at(&self, pitch_rad: f64) -> (f64, f64) {
        let x = &self.pitch_rad;
        let n = x.len();
        if n == 1 || pitch_rad <= x[0] {
            return (self.ratio_min[0], self.ratio_max[0]);
        }
        if pitch_rad >= x[n - 1] {
            return (self.ratio_min[n - 1], self.ratio_max[n - 1]);
        }
        // The interval `x[j-1] <= pitch < x[j]`: guessed from the pitch's position in
        // the range (exact on a uniform grid, the trainer's), then stepped to.
        let at = (pitch_rad - x[0]) / (x[n - 1] - x[0]) * (n - 1) as f64;
        let mut j = (at as usize + 1).clamp(1, n - 1);
        while j > 1 && x[j - 1] > pitch_rad {
            j -= 1;
        }
        while j < n - 1 && x[j] <= pitch_rad {
            j += 1;
        }
        let t = (pitch_rad - x[j - 1]) / (x[j] - x[j - 1]);
        let lerp = |v: &[f64]| v[j - 1] + t * (v[j] - v[j - 1]);
        (lerp(&self.ratio_min), lerp(&self.ratio_max))
    }

    /// Check sizes, ordering and finiteness; `Err` names the field (`domain.…`) and
    /// the value.
    pub fn validate(&self) -> Result<(), InverterError> {
        let n = self.pitch_rad.len();
        if n == 0 {
            return Err(InverterError::size(
                "domain.pitch_rad",
                0,
                1,
                "at least one pitch",
            ));
        }
        let per_pitch = "one per entry of domain.pitch_rad";
        for (name, v) in [
            ("domain.ratio_min", &self.ratio_min),
            ("domain.ratio_max", &self.ratio_max),
        ] {
            if v.len() != n {
                return Err(InverterError::size(name, v.len(), n, per_pitch));
            }
        }
        if let Some(i) = self.pitch_rad.iter().position(|v| !v.is_finite()) {
            let f = format!("domain.pitch_rad[{i}]");
            return Err(InverterError::value(f, self.pitch_rad[i], "must be finite"));
        }
        increasing("domain.pitch_rad", &self.pitch_rad)?;
        for i in 0..n {
            let (lo, hi) = (self.ratio_min[i], self.ratio_max[i]);
            if !(lo.is_finite() && hi.is_finite() && hi >= lo) {
                return Err(InverterError::Interval {
                    min_field: format!("domain.ratio_min[{i}]"),
                    min: lo,
                    max_field: format!("domain.ratio_max[{i}]"),
                    max: hi,
                    order: "<=",
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamps_and_flags() {
        let d = Domain {
            pitch_rad: vec![0.0, 0.5],
            ratio_min: vec![0.01, 0.0],
            ratio_max: vec![0.05, 0.01],
        };
        d.validate().unwrap();
        let c = d.clamp(0.02, 0.25);
        assert!(c.inside);
        let c = d.clamp(0.05, 0.25); // max at 0.25 is 0.03
        assert!(!c.inside);
        assert!((c.ratio - 0.03).abs() < 1e-15);
        let c = d.clamp(f64::NAN, 0.0);
        assert!(!c.inside && c.ratio.is_finite());
    }

    /// The guessed-and-stepped interval is the bisection's, on uniform and uneven grids.
    #[test]
    fn bounds_interpolate_in_the_bracketing_interval() {
        let grids: [Vec<f64>; 3] = [
            (0..121).map(|i| 0.0349 + 0.00407 * i as f64).collect(),
            vec![0.0, 0.01, 0.02, 0.2, 0.21, 0.5],
            vec![-0.1, 0.4],
        ];
        for x in grids {
            let n = x.len();
            let d = Domain {
                ratio_min: x.iter().map(|p| 0.01 + 0.1 * p * p).collect(),
                ratio_max: x.iter().map(|p| 0.3 - 0.1 * p).collect(),
                pitch_rad: x.clone(),
            };
            d.validate().unwrap();
            for k in 0..=1000 {
                let p = x[0] + (x[n - 1] - x[0]) * k as f64 / 1000.0;
                let j = x.partition_point(|&v| v <= p).clamp(1, n - 1);
                let t = (p - x[j - 1]) / (x[j] - x[j - 1]);
                let lerp = |v: &[f64]| v[j - 1] + t * (v[j] - v[j - 1]);
                let want = if p <= x[0] {
                    (d.ratio_min[0], d.ratio_max[0])
                } else if p >= x[n - 1] {
                    (d.ratio_min[n - 1], d.ratio_max[n - 1])
                } else {
                    (lerp(&d.ratio_min), lerp(&d.ratio_max))
                };
                assert_eq!(d.bounds_at(p), want, "pitch {p} on {x:?}");
            }
        }
    }

    #[test]
    fn errors_name_the_field_and_value() {
        let d = Domain {
            pitch_rad: vec![0.0, 0.5, 0.4],
            ratio_min: vec![0.0; 3],
            ratio_max: vec![0.1; 3],
        };
        let e = d.validate().unwrap_err().to_string();
        assert_eq!(
            e,
            "domain.pitch_rad is not increasing at index 2: 0.5 -> 0.4"
        );
        let d = Domain {
            pitch_rad: vec![0.0, 0.5],
            ratio_min: vec![0.0, 0.2],
            ratio_max: vec![0.1, 0.1],
        };
        let e = d.validate().unwrap_err().to_string();
        assert_eq!(
            e,
            "domain.ratio_min[1] = 0.2 and domain.ratio_max[1] = 0.1: need finite min <= max"
        );
    }
}
