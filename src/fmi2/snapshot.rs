//! Saved FMU states (`fmi2GetFMUstate`) and their byte form
//! (`fmi2SerializeFMUstate`).
//!
//! Byte layout, little endian: magic `TWSE`, format version (u32), FSM state (u32),
//! time (f64), the four inputs (f64), overrides (method as i32, 0 = none, then three
//! `(flag u8, value f64)`), the calibration parameter (u32 length + UTF-8), and the
//! estimator state (u32 count + f64s). Floats are stored as their bits, so a restored
//! state reproduces the outputs exactly.

use super::fsm::State;
use crate::calibration::ThrustMethod;
use crate::estimator::{Measurements, Overrides, WindSpeedEstimator};

const MAGIC: &[u8; 4] = b"TWSE";
const VERSION: u32 = 2;

/// A saved instance state.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// State machine state.
    pub state: State,
    /// Simulation time [s].
    pub time: f64,
    /// Inputs as last set.
    pub inputs: Measurements,
    /// Tuning parameters as set.
    pub overrides: Overrides,
    /// The `calibration` parameter.
    pub calibration: String,
    /// The estimator, with its gains and state.
    pub estimator: WindSpeedEstimator,
}

/// A decoded byte form, before the estimator is rebuilt.
pub struct RawSnapshot {
    /// State machine state.
    pub state: State,
    /// Simulation time [s].
    pub time: f64,
    /// Inputs.
    pub inputs: Measurements,
    /// Tuning parameters.
    pub overrides: Overrides,
    /// The `calibration` parameter.
    pub calibration: String,
    /// [`WindSpeedEstimator::state`].
    pub estimator_state: Vec<f64>,
}

/// Encode a snapshot.
pub fn encode(s: &Snapshot) -> Vec<u8> {
    let mut b = Vec::with_capacity(256);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.extend_from_slice(&(s.state as u32).to_le_bytes());
    let i = &s.inputs;
    for v in [
        s.time,
        i.tower_top_deflection_m,
        i.rotor_speed_rad_s,
        i.blade_pitch_rad,
        i.air_density_kg_m3,
    ] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    let m: i32 = match s.overrides.method {
        None => 0,
        Some(ThrustMethod::KfRls) => 1,
        Some(ThrustMethod::Akf) => 2,
    };
    b.extend_from_slice(&m.to_le_bytes());
    let o = &s.overrides;
    for v in [
        o.forgetting_factor,
        o.thrust_process_noise_n2_per_s,
        o.deflection_noise_std_m,
        o.min_rotor_speed_rad_s,
    ] {
        b.push(u8::from(v.is_some()));
        b.extend_from_slice(&v.unwrap_or(0.0).to_le_bytes());
    }
    b.extend_from_slice(&(s.calibration.len() as u32).to_le_bytes());
    b.extend_from_slice(s.calibration.as_bytes());
    let st = s.estimator.state();
    b.extend_from_slice(&(st.len() as u32).to_le_bytes());
    for v in st {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| {
                format!(
                    "serialised state is truncated: {} bytes, needed more at byte {}",
                    self.b.len(),
                    self.at
                )
            })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn opt(&mut self) -> Result<Option<f64>, String> {
        let flag = self.take(1)?[0];
        let v = self.f64()?;
        Ok((flag != 0).then_some(v))
    }
}

/// Decode bytes from [`encode`]; `Err` says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<RawSnapshot, String> {
    let mut r = Reader { b: bytes, at: 0 };
    if r.take(4)? != MAGIC {
        return Err("serialised state does not start with the towerwse magic `TWSE`".into());
    }
    let version = r.u32()?;
    if version != VERSION {
        return Err(format!(
            "serialised state has format version {version}, this FMU reads {VERSION}"
        ));
    }
    let state = r.u32()?;
    let state = State::from_u32(state)
        .ok_or_else(|| format!("serialised state has unknown FSM state {state}"))?;
    let time = r.f64()?;
    let inputs = Measurements {
        tower_top_deflection_m: r.f64()?,
        rotor_speed_rad_s: r.f64()?,
        blade_pitch_rad: r.f64()?,
        air_density_kg_m3: r.f64()?,
        ..Measurements::default()
    };
    let method = match r.i32()? {
        0 => None,
        1 => Some(ThrustMethod::KfRls),
        2 => Some(ThrustMethod::Akf),
        m => return Err(format!("serialised state has unknown thrust estimator {m}")),
    };
    let overrides = Overrides {
        method,
        forgetting_factor: r.opt()?,
        thrust_process_noise_n2_per_s: r.opt()?,
        deflection_noise_std_m: r.opt()?,
        min_rotor_speed_rad_s: r.opt()?,
    };
    let n = r.u32()? as usize;
    let calibration = String::from_utf8(r.take(n)?.to_vec())
        .map_err(|_| "serialised calibration name is not UTF-8".to_string())?;
    let n = r.u32()? as usize;
    let mut estimator_state = Vec::with_capacity(n.min(4096));
    for _ in 0..n {
        estimator_state.push(r.f64()?);
    }
    if r.at != bytes.len() {
        return Err(format!(
            "serialised state has {} bytes left over",
            bytes.len() - r.at
        ));
    }
    Ok(RawSnapshot {
        state,
        time,
        inputs,
        overrides,
        calibration,
        estimator_state,
    })
}
