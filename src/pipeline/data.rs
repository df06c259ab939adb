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

    /// Samples `range` of every signal.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Signals {
        Signals {
            path: self.path.clone(),
            dt_s: self.dt_s,
            t0_s: self.t0_s + range.start as f64 * self.dt_s,
            thrust_n: self.thrust_n[range.clone()].to_vec(),
            deflection_m: self.deflection_m[range.clone()].to_vec(),
            rotor_speed_rad_s: self.rotor_speed_rad_s[range.clone()].to_vec(),
            pitch_rad: self.pitch_rad[range.clone()].to_vec(),
            wind_m_s: self.wind_m_s[range.clone()].to_vec(),
            acceleration_m_s2: self
                .acceleration_m_s2
                .as_ref()
                .map(|v| v[range.clone()].to_vec()),
            base_moment_n_m: self
                .base_moment_n_m
                .as_ref()
                .map(|v| v[range.clone()].to_vec()),
            generator_torque_n_m: self
                .generator_torque_n_m
                .as_ref()
                .map(|v| v[range].to_vec()),
        }
    }

    /// Every `q`-th sample of every signal (no filtering), sample time `q dt`.
    pub fn strided(&self, q: usize) -> Signals {
        let q = q.max(1);
        let st = |v: &[f64]| -> Vec<f64> { v.iter().step_by(q).copied().collect() };
        Signals {
            path: self.path.clone(),
            dt_s: self.dt_s * q as f64,
            t0_s: self.t0_s,
            thrust_n: st(&self.thrust_n),
            deflection_m: st(&self.deflection_m),
            rotor_speed_rad_s: st(&self.rotor_speed_rad_s),
            pitch_rad: st(&self.pitch_rad),
            wind_m_s: st(&self.wind_m_s),
            acceleration_m_s2: self.acceleration_m_s2.as_deref().map(st),
            base_moment_n_m: self.base_moment_n_m.as_deref().map(st),
            generator_torque_n_m: self.generator_torque_n_m.as_deref().map(st),
        }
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
