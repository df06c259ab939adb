//! Calibration data: the signals a calibration needs, read from OpenFAST-style records
//! in SI units, with the start-up transient dropped and a validation tail split off.

use crate::io::IoError;
use crate::io::Record;
use crate::io::{ChannelMap, Role};
use crate::model::TowerSignal;
use std::path::{Path, PathBuf};

/// The signals of one record, in SI units, uniformly sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct Signals {
    /// The file they came from.
    pub path: PathBuf,
    /// Sample time [s].
    pub dt_s: f64,
    /// Time of the first sample [s].
    pub t0_s: f64,
    /// True aerodynamic thrust [N].
    pub thrust_n: Vec<f64>,
    /// Tower-top fore-aft deflection [m].
    pub deflection_m: Vec<f64>,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: Vec<f64>,
    /// Blade pitch [rad].
    pub pitch_rad: Vec<f64>,
    /// Reference (rotor-averaged) wind [m/s].
    pub wind_m_s: Vec<f64>,
    /// Tower-top fore-aft acceleration [m/s²], if the record has it (`YawBrTAxp`).
    pub acceleration_m_s2: Option<Vec<f64>>,
    /// Tower-base fore-aft bending moment [N·m], if the record has it (`TwrBsMyt`).
    pub base_moment_n_m: Option<Vec<f64>>,
    /// Generator torque [N·m], if the record has it (`GenTq`).
    pub generator_torque_n_m: Option<Vec<f64>>,
}

/// The channel playing `role`, or `None` if the record has none (other errors, such as
/// a wrong unit or a non-finite value, are errors).
fn optional(rec: &Record, role: Role, map: &ChannelMap) -> Result<Option<Vec<f64>>, IoError> {
    match rec.signal(role, map) {
        Ok(v) => Ok(Some(v)),
        Err(IoError::MissingChannel { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

impl Signals {
    /// Read `path` and extract the calibration signals after `skip_start_s` [s].
    pub fn read(path: &Path, map: &ChannelMap, skip_start_s: f64) -> Result<Signals, IoError> {
        let rec = Record::read(path)?;
        let t_end = rec.time_s.last().copied().unwrap_or(0.0);
        let rec = rec.window(
            rec.time_s.first().copied().unwrap_or(0.0) + skip_start_s,
            t_end,
        )?;
        Self::from_record(&rec, map)
    }

    /// Extract the signals from a record in memory.
    pub fn from_record(rec: &Record, map: &ChannelMap) -> Result<Signals, IoError> {
        let dt = rec.dt()?;
        Ok(Signals {
            path: rec.path.clone(),
            dt_s: dt,
            t0_s: rec.time_s.first().copied().unwrap_or(0.0),
            thrust_n: rec.signal(Role::Thrust, map)?,
            deflection_m: rec.signal(Role::TowerTopDeflection, map)?,
            rotor_speed_rad_s: rec.signal(Role::RotorSpeed, map)?,
            pitch_rad: rec.signal(Role::BladePitch, map)?,
            wind_m_s: rec.signal(Role::WindReference, map)?,
            acceleration_m_s2: optional(rec, Role::TowerTopAcceleration, map)?,
            base_moment_n_m: optional(rec, Role::TowerBaseMoment, map)?,
            generator_torque_n_m: optional(rec, Role::GeneratorTorque, map)?,
        })
    }

    /// The samples of a tower signal, if the record has it.
    pub fn tower(&self, s: TowerSignal) -> Option<&[f64]> {
        match s {
            TowerSignal::Deflection => Some(&self.deflection_m),
            TowerSignal::Acceleration => self.acceleration_m_s2.as_deref(),
            TowerSignal::Moment => self.base_moment_n_m.as_deref(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.thrust_n.len()
    }

    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.thrust_n.is_empty()
    }

    /// Every signal through `f`, with sample time `dt_s` and first sample at `t0_s`.
    fn map(&self, dt_s: f64, t0_s: f64, f: impl Fn(&[f64]) -> Vec<f64>) -> Signals {
        Signals {
            path: self.path.clone(),
            dt_s,
            t0_s,
            thrust_n: f(&self.thrust_n),
            deflection_m: f(&self.deflection_m),
            rotor_speed_rad_s: f(&self.rotor_speed_rad_s),
            pitch_rad: f(&self.pitch_rad),
            wind_m_s: f(&self.wind_m_s),
            acceleration_m_s2: self.acceleration_m_s2.as_deref().map(&f),
            base_moment_n_m: self.base_moment_n_m.as_deref().map(&f),
            generator_torque_n_m: self.generator_torque_n_m.as_deref().map(&f),
        }
    }

    /// Samples `range` of every signal.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Signals {
        let t0 = self.t0_s + range.start as f64 * self.dt_s;
        self.map(self.dt_s, t0, |v| v[range.clone()].to_vec())
    }

    /// Every `q`-th sample of every signal (no filtering), sample time `q dt`.
    pub fn strided(&self, q: usize) -> Signals {
        let q = q.max(1);
        self.map(self.dt_s * q as f64, self.t0_s, |v| {
            v.iter().step_by(q).copied().collect()
        })
    }

    /// Every signal interpolated linearly onto the sample time `dt_s` [s] (for a record
    /// sampled at a rate the FMU does not step at, e.g. OpenFAST's 0.01 s output for an
    /// FMU of 0.0125 s), from the first sample to the last one the record covers. The
    /// signals are not low-pass filtered first: records are sampled far above the
    /// tower's and the wind's bandwidth.
    pub fn resampled(&self, dt_s: f64) -> Signals {
        let n = self.len();
        if n < 2 || !(dt_s.is_finite() && dt_s > 0.0) {
            return self.clone();
        }
        let span = (n - 1) as f64 * self.dt_s;
        let m = (span / dt_s + 1e-9).floor() as usize + 1;
        let ratio = dt_s / self.dt_s;
        self.map(dt_s, self.t0_s, |v| {
            (0..m)
                .map(|k| {
                    let x = k as f64 * ratio;
                    let i = (x.floor() as usize).min(n - 2);
                    let w = x - i as f64;
                    v[i] + w * (v[i + 1] - v[i])
                })
                .collect()
        })
    }

    /// A copy with white Gaussian noise of standard deviation `std_m` [m] added to the
    /// deflection (a sensor's noise), reproducible from `seed`. `std_m = 0` copies; a
    /// negative or non-finite `std_m` is refused.
    pub fn with_deflection_noise(
        &self,
        std_m: f64,
        seed: u64,
    ) -> Result<Signals, super::CalibrateError> {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let normal = Normal::new(0.0, std_m)
            .ok()
            .filter(|_| std_m >= 0.0)
            .ok_or(super::CalibrateError::DeflectionNoise { std_m })?;
        let mut out = self.clone();
        if std_m > 0.0 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for d in &mut out.deflection_m {
                *d += normal.sample(&mut rng);
            }
        }
        Ok(out)
    }

    /// Split off the last `fraction` of the samples: `(head, tail)`.
    pub fn split_tail(&self, fraction: f64) -> (Signals, Signals) {
        let n = self.len();
        let cut = ((1.0 - fraction.clamp(0.0, 1.0)) * n as f64).round() as usize;
        (self.slice(0..cut), self.slice(cut..n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize, dt_s: f64) -> Signals {
        let v: Vec<f64> = (0..n).map(|k| 3.0 + 2.0 * k as f64 * dt_s).collect();
        Signals {
            path: "r.outb".into(),
            dt_s,
            t0_s: 5.0,
            thrust_n: v.clone(),
            deflection_m: v.clone(),
            rotor_speed_rad_s: v.clone(),
            pitch_rad: v.clone(),
            wind_m_s: v.clone(),
            acceleration_m_s2: Some(v),
            base_moment_n_m: None,
            generator_torque_n_m: None,
        }
    }

    #[test]
    fn resampling_a_ramp_onto_a_coarser_step_is_exact_and_keeps_the_span() {
        // 0.01 s for 1 s (101 samples) onto 0.0125 s: 81 samples, 0 to 1 s.
        let s = ramp(101, 0.01).resampled(0.0125);
        assert_eq!(s.len(), 81);
        assert_eq!((s.dt_s, s.t0_s), (0.0125, 5.0));
        for (k, v) in s.deflection_m.iter().enumerate() {
            approx::assert_relative_eq!(*v, 3.0 + 2.0 * k as f64 * 0.0125, epsilon = 1e-12);
        }
        assert_eq!(s.acceleration_m_s2.as_ref().map(Vec::len), Some(81));
        assert!(s.base_moment_n_m.is_none());
        // A span that is not a multiple of the new step ends at the last covered sample.
        assert_eq!(ramp(100, 0.01).resampled(0.0125).len(), 80);
    }

    #[test]
    fn slice_and_stride_move_the_first_sample_time() {
        let s = ramp(10, 0.5);
        let c = s.slice(2..6);
        assert_eq!((c.len(), c.t0_s, c.wind_m_s[0]), (4, 6.0, 5.0));
        let q = s.strided(3);
        assert_eq!((q.len(), q.dt_s, q.pitch_rad[1]), (4, 1.5, 6.0));
    }
}
