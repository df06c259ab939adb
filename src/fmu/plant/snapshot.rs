//! The plant FMU's saved states (`fmi2GetFMUstate`) and their byte form.
//!
//! Byte layout, little endian: magic `TWSP`, format version (u32), the layout hash of
//! `plant.json` (u64, [`LAYOUT`]), FSM state (u32), start time (f64), stop-time flag (u8)
//! and stop time (f64), time (f64), steps taken (u64), the parameters in the table's
//! order (Real as f64, Integer as i32), the wind-end warning flag (u8), a flag (u8), the
//! number of the closed loop's state numbers (u32, [`crate::sim::cosim::ClosedLoop::state_len`]; 0 without
//! a state) and those numbers. Floats are stored as
//! their bits, so a restored state reproduces the trajectory exactly. The wind field is
//! not stored: it is made again from the parameters.

use super::variables::{
    get_integer, get_real, set_integer, set_real, Causality, Kind, Outputs, Parameters, LAYOUT,
    VARIABLES,
};
use crate::fmu::fsm::State;

const MAGIC: &[u8; 4] = b"TWSP";
/// 2: the state gained the blades' flap deflections and rates (20 numbers, was 14).
/// 3: the state's length is stored; it grew by the unsteady airfoil states.
/// 4: the state grew by the dynamic BEM's states (the 5 MW runs it and its unsteady
/// airfoil model), so a version-3 state of the same turbine has another length.
const VERSION: u32 = 4;

/// A saved plant state.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantSnapshot {
    /// State machine state.
    pub state: State,
    /// Start time of the experiment [s].
    pub start_time: f64,
    /// Stop time of the experiment, if defined [s].
    pub stop_time: Option<f64>,
    /// Time [s].
    pub time: f64,
    /// Simulator steps since initialisation.
    pub steps: u64,
    /// The parameters.
    pub parameters: Parameters,
    /// The closed loop's state, once initialised.
    pub dynamics: Option<Vec<f64>>,
    /// The warning that the wind ended was logged.
    pub warned_wind_end: bool,
}

/// Why a serialised plant state cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantSnapshotError {
    /// Too few bytes.
    #[error("serialised plant state is truncated: {len} bytes, needed more at byte {at}")]
    Truncated {
        /// Bytes given.
        len: usize,
        /// Where more were needed.
        at: usize,
    },
    /// Bytes left after the end.
    #[error("serialised plant state has {0} bytes left over")]
    Trailing(usize),
    /// Not a towerwse plant state.
    #[error("serialised state does not start with the towerwse plant magic `TWSP`")]
    Magic,
    /// Another format version.
    #[error("serialised plant state has format version {0}, this FMU reads {VERSION}")]
    Version(u32),
    /// Written by an FMU with other variables.
    #[error("serialised plant state was written by an FMU with other variables (layout {found:#x}, this FMU's {LAYOUT:#x})")]
    Layout {
        /// The layout hash found.
        found: u64,
    },
    /// An unknown state-machine state.
    #[error("serialised plant state has unknown FSM state {0}")]
    State(u32),
    /// A parameter out of its range.
    #[error("serialised plant state has `{name}` = {value}: {range}")]
    Range {
        /// Parameter.
        name: &'static str,
        /// Value found.
        value: f64,
        /// Allowed range.
        range: &'static str,
    },
}

/// Encode a snapshot.
pub fn encode(s: &PlantSnapshot) -> Vec<u8> {
    let mut b = Vec::with_capacity(256);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.extend_from_slice(&LAYOUT.to_le_bytes());
    b.extend_from_slice(&(s.state as u32).to_le_bytes());
    b.extend_from_slice(&s.start_time.to_le_bytes());
    b.push(u8::from(s.stop_time.is_some()));
    b.extend_from_slice(&s.stop_time.unwrap_or(0.0).to_le_bytes());
    b.extend_from_slice(&s.time.to_le_bytes());
    b.extend_from_slice(&s.steps.to_le_bytes());
    let o = Outputs::default();
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        match v.kind {
            Kind::Real => b.extend_from_slice(
                &get_real(&o, &s.parameters, v.vr)
                    .unwrap_or_default()
                    .to_le_bytes(),
            ),
            _ => b.extend_from_slice(
                &get_integer(&o, &s.parameters, v.vr)
                    .unwrap_or_default()
                    .to_le_bytes(),
            ),
        }
    }
    b.push(u8::from(s.warned_wind_end));
    b.push(u8::from(s.dynamics.is_some()));
    let x = s.dynamics.as_deref().unwrap_or(&[]);
    b.extend_from_slice(&(x.len() as u32).to_le_bytes());
    for v in x {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], PlantSnapshotError> {
        let end = self
            .at
            .checked_add(N)
            .filter(|&e| e <= self.b.len())
            .ok_or(PlantSnapshotError::Truncated {
                len: self.b.len(),
                at: self.at,
            })?;
        let mut out = [0u8; N];
        out.copy_from_slice(&self.b[self.at..end]);
        self.at = end;
        Ok(out)
    }
    fn f64(&mut self) -> Result<f64, PlantSnapshotError> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    fn flag(&mut self) -> Result<bool, PlantSnapshotError> {
        Ok(self.take::<1>()?[0] != 0)
    }
}

/// Decode bytes from [`encode`]; `Err` says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<PlantSnapshot, PlantSnapshotError> {
    let mut r = Reader { b: bytes, at: 0 };
    if &r.take::<4>()? != MAGIC {
        return Err(PlantSnapshotError::Magic);
    }
    let version = u32::from_le_bytes(r.take()?);
    if version != VERSION {
        return Err(PlantSnapshotError::Version(version));
    }
    let layout = u64::from_le_bytes(r.take()?);
    if layout != LAYOUT {
        return Err(PlantSnapshotError::Layout { found: layout });
    }
    let st = u32::from_le_bytes(r.take()?);
    let state = State::from_u32(st).ok_or(PlantSnapshotError::State(st))?;
    let start_time = r.f64()?;
    let has_stop = r.flag()?;
    let stop = r.f64()?;
    let time = r.f64()?;
    let steps = u64::from_le_bytes(r.take()?);
    let mut parameters = Parameters::default();
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let bad = |value: f64, range| PlantSnapshotError::Range {
            name: v.name,
            value,
            range,
        };
        match v.kind {
            Kind::Real => {
                let x = r.f64()?;
                super::variables::check_real(v.vr, x).map_err(|e| bad(x, e))?;
                set_real(&mut parameters, v.vr, x);
            }
            _ => {
                let x = i32::from_le_bytes(r.take()?);
                super::variables::check_integer(v.vr, x).map_err(|e| bad(f64::from(x), e))?;
                set_integer(&mut parameters, v.vr, x);
            }
        }
    }
    let warned_wind_end = r.flag()?;
    let has_dynamics = r.flag()?;
    let len = u32::from_le_bytes(r.take()?) as usize;
    if len > (bytes.len() - r.at) / 8 {
        return Err(PlantSnapshotError::Truncated {
            len: bytes.len(),
            at: bytes.len(),
        });
    }
    let mut x = vec![0.0; len];
    for v in &mut x {
        *v = r.f64()?;
    }
    if r.at != bytes.len() {
        return Err(PlantSnapshotError::Trailing(bytes.len() - r.at));
    }
    Ok(PlantSnapshot {
        state,
        start_time,
        stop_time: has_stop.then_some(stop),
        time,
        steps,
        parameters,
        dynamics: has_dynamics.then_some(x),
        warned_wind_end,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::cosim::ClosedLoop;

    #[test]
    fn round_trips_and_refuses_bad_bytes() {
        let s = PlantSnapshot {
            state: State::StepComplete,
            start_time: 0.0,
            stop_time: Some(300.0),
            time: 1.25,
            steps: 100,
            parameters: Parameters {
                seed: 7,
                turbulence_intensity: 0.1,
                ..Parameters::default()
            },
            dynamics: Some(vec![0.5; ClosedLoop::STATE_LEN + 3]),
            warned_wind_end: false,
        };
        let b = encode(&s);
        assert_eq!(decode(&b).unwrap(), s);
        assert!(matches!(
            decode(&b[..b.len() - 1]),
            Err(PlantSnapshotError::Truncated { .. })
        ));
        let mut extra = b.clone();
        extra.push(0);
        assert_eq!(decode(&extra), Err(PlantSnapshotError::Trailing(1)));
        let mut other = b.clone();
        other[0] = b'X';
        assert_eq!(decode(&other), Err(PlantSnapshotError::Magic));
    }
}
