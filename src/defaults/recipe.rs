//! The recipe of the default calibrations (`towerwse make-defaults`): simulated records
//! across the operating range, calibrated with the pipeline's default options.
//!
//! For each built-in turbine: mean hub winds from cut-in to cut-out, denser around rated,
//! IEC normal turbulence classes A, B and C in turn, power-law shear exponents 0.1, 0.2
//! and 0.3 in turn, a seed of its own per record, 330 s each (the first 30 s dropped),
//! 1 mm of deflection sensor noise (a tower-top position sensor of millimetre class).
//! The fused estimator ([`options`]).
//! Everything is seeded: the same crate version gives the same files.

use crate::aero::turbine::Turbine;
use crate::io::ChannelMap;
use crate::model::TowerSignal;
use crate::pipeline::{self, CalibrateOptions, Outcome, Signals};
use crate::sim::SimOptions;
use crate::wind::IecTurbulenceClass;
use std::path::PathBuf;

/// The command that makes the defaults (recorded in their provenance).
pub const COMMAND: &str = "towerwse make-defaults --out calibrations";

/// Sample time of the records and of the calibrated model [s].
pub const DT_S: f64 = 0.0125;
/// Start-up transient dropped from every record [s].
pub const SKIP_S: f64 = 30.0;
/// Deflection sensor noise the defaults are tuned for [m].
pub const DEFLECTION_NOISE_M: f64 = 0.001;

/// One simulated record of the recipe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecipeCase {
    /// Mean hub-height wind [m/s].
    pub mean_m_s: f64,
    /// IEC turbulence class of the normal turbulence model.
    pub class: IecTurbulenceClass,
    /// Power-law shear exponent [1].
    pub shear: f64,
    /// Seed of the turbulent field.
    pub seed: u64,
    /// Simulated time [s], including the start-up [`SKIP_S`].
    pub duration_s: f64,
}

impl RecipeCase {
    /// A machine-independent name for the provenance and reports.
    pub fn name(&self) -> String {
        format!(
            "sim U{:04.1} IEC-{:?} shear {:.1} seed {} {:.0} s",
            self.mean_m_s, self.class, self.shear, self.seed, self.duration_s
        )
    }
}

/// The records of `turbine`'s default calibration.
pub fn cases(turbine: &Turbine) -> Vec<RecipeCase> {
    let op = &turbine.operation;
    let (lo, hi) = (op.cut_in_wind_m_s.max(3.0) + 1.0, op.cut_out_wind_m_s - 1.0);
    // Cut-in to cut-out by 2 m/s, plus every 1 m/s from 9 to 17 m/s (around rated).
    let mut winds: Vec<f64> = (0..)
        .map(|i| lo + 2.0 * i as f64)
        .take_while(|&v| v <= hi)
        .collect();
    winds.extend((9..=17).map(f64::from));
    winds.push(hi);
    winds.sort_by(f64::total_cmp);
    winds.dedup_by(|a, b| (*a - *b).abs() < 0.5);
    let classes = [
        IecTurbulenceClass::A,
        IecTurbulenceClass::B,
        IecTurbulenceClass::C,
    ];
    let shears = [0.2, 0.1, 0.3];
    winds
        .iter()
        .enumerate()
        .map(|(i, &v)| RecipeCase {
            mean_m_s: v,
            class: classes[i % 3],
            shear: shears[(i / 3) % 3],
            seed: 5000 + i as u64,
            duration_s: 330.0,
        })
        .collect()
}

/// Why making a default failed.
#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    /// The turbulent field.
    #[error("wind field: {0}")]
    Wind(#[from] crate::wind::WindError),
    /// The simulator.
    #[error("simulation: {0}")]
    Sim(#[from] crate::aero::error::AeroError),
    /// The simulated record.
    #[error("record: {0}")]
    Record(#[from] crate::io::IoError),
    /// The calibration pipeline.
    #[error("calibration: {0}")]
    Calibrate(#[from] pipeline::CalibrateError),
}

/// Simulate one case; the signals after [`SKIP_S`], named by [`RecipeCase::name`].
pub fn simulate(turbine: &Turbine, case: &RecipeCase) -> Result<Signals, RecipeError> {
    let field = pipeline::simulated::turbulence_config(
        turbine,
        case.mean_m_s,
        case.class,
        case.shear,
        case.seed,
        case.duration_s,
    )
    .generate()?;
    let opts = SimOptions {
        duration_s: case.duration_s,
        dt_s: DT_S,
        initial_wind_m_s: case.mean_m_s,
        progress: false,
    };
    let rec = crate::sim::simulate(turbine, &field, &opts)?;
    let mut s = Signals::from_record(&rec.window(SKIP_S, f64::INFINITY)?, &ChannelMap::default())?;
    s.path = PathBuf::from(case.name());
    Ok(s)
}

/// The calibration options of the defaults.
///
/// The fused estimator (tower and rotor in one filter; the FMU then needs the generator
/// torque): made from the simulator and scored on the shared OpenFAST runs, which were
/// never used to make them, it beat the two-stage akf default on both turbines (from
/// 60 s, the packaged FMUs, mean of U08 and U14; wind RMSE / corr. / lag): WindPACT
/// 0.301 m/s / 0.976 / 0.28 s against 0.429 / 0.961 / 0.33 s, NREL 5 MW 0.477 / 0.943 /
/// 0.20 s against 0.547 / 0.936 / 0.50 s. The two-stage settings are tuned too and kept
/// in the file, so the FMU's `thrust_estimator` parameter can still select akf or kf-rls.
pub fn options() -> CalibrateOptions {
    CalibrateOptions {
        skip_start_s: SKIP_S,
        deflection_noise_std_m: DEFLECTION_NOISE_M,
        // The deflection alone: the simulator's acceleration and base moment come from
        // its one modal tower and do not carry over to a real (OpenFAST) tower, where
        // the cross-record choice among simulated records picked them and failed.
        measurements: vec![TowerSignal::Deflection],
        method: crate::calibration::ThrustMethod::Fused,
        ..CalibrateOptions::default()
    }
}

/// Calibrate `turbine` on the simulated `records` (from [`simulate`] on [`cases`]) and
/// write the provenance: the command, the crate version, the records by name.
pub fn calibrate(
    turbine: &Turbine,
    records: &[Signals],
    progress: &dyn Fn(&str),
) -> Result<Outcome, RecipeError> {
    let mut out = pipeline::calibrate(turbine, records, &options(), progress)?;
    // The records' step, measured from their time column, carries rounding (0.0125 s
    // came out as 0.01249999999999325 s); the model's sample time is a whole multiple
    // of the recipe's DT_S, and masters step the FMU with that exact value.
    let ts = &mut out.calibration.tower_model.sample_time_s;
    let k = (*ts / DT_S).round();
    if k >= 1.0 && (*ts - k * DT_S).abs() <= 1e-9 * *ts {
        *ts = k * DT_S;
    }
    let mut prov = serde_json::json!({
        "tool": concat!("towerwse ", env!("CARGO_PKG_VERSION")),
        "command": COMMAND,
        "made_from": "the built-in simulator (no OpenFAST data)",
        "recipe": "src/defaults/recipe.rs",
    });
    if let (Some(p), serde_json::Value::Object(old)) =
        (prov.as_object_mut(), out.calibration.provenance.take())
    {
        for (k, v) in old {
            p.entry(k).or_insert(v);
        }
    }
    out.calibration.provenance = prov;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_span_the_operating_range_with_every_class() {
        for name in super::super::TURBINES {
            let t = Turbine::builtin(name).unwrap();
            let c = cases(&t);
            let v: Vec<f64> = c.iter().map(|c| c.mean_m_s).collect();
            assert!(v[0] <= t.operation.cut_in_wind_m_s + 1.0, "{v:?}");
            assert!(
                *v.last().unwrap() >= t.operation.cut_out_wind_m_s - 1.0,
                "{v:?}"
            );
            assert!(v.windows(2).all(|w| w[1] > w[0]), "{v:?}");
            for class in [
                IecTurbulenceClass::A,
                IecTurbulenceClass::B,
                IecTurbulenceClass::C,
            ] {
                assert!(c.iter().filter(|c| c.class == class).count() >= 3);
            }
            let mut seeds: Vec<u64> = c.iter().map(|c| c.seed).collect();
            seeds.dedup();
            assert_eq!(seeds.len(), c.len());
        }
    }
}
