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
    Accessors, Causality, Kind, Outputs, Parameters, Settable, Table, View, LAYOUT, VARIABLES,
};
use crate::fmu::fsm::State;
use crate::fmu::snapshot::{put_f64, put_header, Reader, SnapshotError};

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

/// Encode a snapshot.
pub fn encode(s: &PlantSnapshot) -> Vec<u8> {
    let mut b = Vec::with_capacity(256);
    put_header(&mut b, MAGIC, VERSION, LAYOUT, s.state);
    put_f64(&mut b, s.start_time);
    b.push(u8::from(s.stop_time.is_some()));
    put_f64(&mut b, s.stop_time.unwrap_or(0.0));
    put_f64(&mut b, s.time);
    b.extend_from_slice(&s.steps.to_le_bytes());
    let o = Outputs::default();
    let view = View {
        outputs: &o,
        parameters: &s.parameters,
    };
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        match v.kind {
            Kind::Real => put_f64(&mut b, Table::get_real(&view, v.vr).unwrap_or_default()),
            _ => b.extend_from_slice(
                &Table::get_integer(&view, v.vr)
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

/// Decode bytes from [`encode`]; `Err` says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<PlantSnapshot, SnapshotError> {
    let (mut r, state) = Reader::open(bytes, MAGIC, VERSION, LAYOUT)?;
    let start_time = r.f64()?;
    let has_stop = r.flag()?;
    let stop = r.f64()?;
    let time = r.f64()?;
    let steps = r.u64()?;
    let mut parameters = Parameters::default();
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let bad = |value: f64, range| SnapshotError::Range {
            name: v.name,
            value,
            range,
        };
        let mut s = Settable {
            parameters: &mut parameters,
        };
        match v.kind {
            Kind::Real => {
                let x = r.f64()?;
                Table::check_real(v.vr, x).map_err(|e| bad(x, e))?;
                Table::set_real(&mut s, v.vr, x);
            }
            _ => {
                let x = r.i32()?;
                Table::check_integer(v.vr, x).map_err(|e| bad(f64::from(x), e))?;
                Table::set_integer(&mut s, v.vr, x);
            }
        }
    }
    let warned_wind_end = r.flag()?;
    let has_dynamics = r.flag()?;
    let len = r.u32()? as usize;
    let x = r.f64s(len)?;
    r.finish()?;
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
            Err(SnapshotError::Truncated { .. })
        ));
        let mut extra = b.clone();
        extra.push(0);
        assert_eq!(decode(&extra), Err(SnapshotError::Trailing(1)));
        let mut other = b.clone();
        other[0] = b'X';
        assert_eq!(decode(&other), Err(SnapshotError::Magic(MAGIC)));
    }
}
