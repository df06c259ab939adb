//! Simulator records of the turbine being calibrated, made on the fly and seeded: the
//! records of the unseen yardstick ([`super::unseen`]) and of `--augment` (mixed into
//! the fits, [`super::fitting::Fitting::with_augment`]).
//!
//! A set of cases spans the operating range (4 to 24 m/s, within the turbine's cut-in
//! and cut-out) at even steps, turns through the IEC normal turbulence classes B, A
//! and C and the shear exponents 0.2, 0.1 and 0.3, and gives every record a seed of its
//! own from a base seed, so the same options give the same records.

use super::error::CalibrateError;
use super::Signals;
use crate::aero::turbine::Turbine;
use crate::io::ChannelMap;
use crate::sim::SimOptions;
use crate::wind::turbulence::{GridSpec, TurbulenceConfig, TurbulenceLevel};
use crate::wind::IecTurbulenceClass;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Start-up transient simulated and dropped before every record [s].
pub const START_UP_S: f64 = 30.0;
/// Lowest mean hub wind of a set of cases [m/s] (or 1 m/s above cut-in).
pub const LOWEST_WIND_M_S: f64 = 4.0;
/// Highest mean hub wind of a set of cases [m/s] (or 1 m/s below cut-out).
pub const HIGHEST_WIND_M_S: f64 = 24.0;

/// One simulated record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimCase {
    /// Mean hub-height wind [m/s].
    pub mean_m_s: f64,
    /// IEC normal turbulence class.
    pub class: IecTurbulenceClass,
    /// Power-law shear exponent [1].
    pub shear: f64,
    /// Seed of the turbulent field.
    pub seed: u64,
    /// Length of the record kept, after [`START_UP_S`] [s].
    pub duration_s: f64,
}

impl SimCase {
    /// A machine-independent name (the record's path in reports).
    pub fn name(&self) -> String {
        format!(
            "sim U{:04.1} IEC-{:?} shear {:.1} seed {} {:.0} s",
            self.mean_m_s, self.class, self.shear, self.seed, self.duration_s
        )
    }
}

/// `n` cases of `turbine` of `duration_s` [s] each, across the operating range, seeds
/// `seed`, `seed + 1`, …
pub fn cases(turbine: &Turbine, n: usize, seed: u64, duration_s: f64) -> Vec<SimCase> {
    let op = &turbine.operation;
    let lo = LOWEST_WIND_M_S.max(op.cut_in_wind_m_s + 1.0);
    let hi = HIGHEST_WIND_M_S.min(op.cut_out_wind_m_s - 1.0).max(lo);
    let classes = [
        IecTurbulenceClass::B,
        IecTurbulenceClass::A,
        IecTurbulenceClass::C,
    ];
    let shears = [0.2, 0.1, 0.3];
    (0..n)
        .map(|i| SimCase {
            mean_m_s: if n == 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            },
            class: classes[i % 3],
            shear: shears[(i / 3) % 3],
            seed: seed + i as u64,
            duration_s,
        })
        .collect()
}

/// Simulate `case` on `turbine` at the sample time `dt_s` [s]: the signals after
/// [`START_UP_S`], named by [`SimCase::name`].
pub fn simulate(turbine: &Turbine, case: &SimCase, dt_s: f64) -> Result<Signals, CalibrateError> {
    let fail = |what: String| CalibrateError::Simulation {
        case: case.name(),
        reason: what,
    };
    let total = START_UP_S + case.duration_s;
    let field = turbulence_config(
        turbine,
        case.mean_m_s,
        case.class,
        case.shear,
        case.seed,
        total,
    )
    .generate()
    .map_err(|e| fail(format!("wind field: {e}")))?;
    let opts = SimOptions {
        duration_s: total,
        dt_s,
        initial_wind_m_s: case.mean_m_s,
        progress: false,
    };
    let rec = crate::sim::simulate(turbine, &field, &opts)
        .map_err(|e| fail(format!("simulation: {e}")))?;
    let rec = rec
        .window(START_UP_S, f64::INFINITY)
        .map_err(|e| fail(format!("record: {e}")))?;
    let mut s = Signals::from_record(&rec, &ChannelMap::default())
        .map_err(|e| fail(format!("record: {e}")))?;
    // The simulator's step, measured from its time column, carries rounding.
    s.dt_s = dt_s;
    s.path = PathBuf::from(case.name());
    Ok(s)
}

/// The IEC normal-turbulence field of a simulated record of `turbine`: mean hub-height
/// wind `mean_m_s` [m/s] in `class`, power-law shear exponent `shear` [1], `seed`, 15 × 15
/// points over the rotor every 0.05 s, long enough for `duration_s` [s] of simulation.
pub fn turbulence_config(
    turbine: &Turbine,
    mean_m_s: f64,
    class: IecTurbulenceClass,
    shear: f64,
    seed: u64,
    duration_s: f64,
) -> TurbulenceConfig {
    let mut cfg = TurbulenceConfig::new(
        turbine.rotor.hub_height_m,
        mean_m_s,
        TurbulenceLevel::Iec(class),
        GridSpec::for_rotor(2.0 * turbine.rotor.rotor_radius_m, 15),
    );
    cfg.shear_exponent = shear;
    cfg.dt_s = 0.05;
    cfg.nt = ((duration_s + 5.0) / cfg.dt_s).ceil() as usize;
    cfg.nt += cfg.nt % 2;
    cfg.seed = seed;
    cfg
}

/// Simulate every case of `cases` (in order).
pub fn simulate_all(
    turbine: &Turbine,
    cases: &[SimCase],
    dt_s: f64,
    progress: &dyn Fn(&str),
) -> Result<Vec<Signals>, CalibrateError> {
    cases
        .iter()
        .enumerate()
        .map(|(k, c)| {
            progress(&format!(
                "simulating record {}/{}: {}",
                k + 1,
                cases.len(),
                c.name()
            ));
            simulate(turbine, c, dt_s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_span_the_range_turn_through_the_classes_and_are_seeded() {
        let t = Turbine::builtin("nrel-5mw").unwrap();
        let c = cases(&t, 6, 100, 90.0);
        let v: Vec<f64> = c.iter().map(|c| c.mean_m_s).collect();
        assert_eq!(v, [4.0, 8.0, 12.0, 16.0, 20.0, 24.0]);
        assert_eq!(c[1].class, IecTurbulenceClass::A);
        assert_eq!(c[3].shear, 0.1);
        assert_eq!(c[5].seed, 105);
        assert_eq!(cases(&t, 1, 0, 90.0)[0].mean_m_s, 14.0);
        assert!(cases(&t, 0, 0, 90.0).is_empty());
        assert_ne!(c[0].name(), c[1].name());
    }
}
