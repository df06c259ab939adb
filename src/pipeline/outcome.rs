//! Stage 7, the calibration: the final fit's calibration with its provenance, the
//! inverters compared on the validation records (the paper's Table 4), and everything
//! the report shows ([`Outcome`]); then, on request, the calibration on records it never
//! saw ([`evaluate_unseen`]).

use super::crossval::CrossRecord;
use super::error::CalibrateError;
use super::estimate::{evaluate, Evaluation};
use super::final_fit::FinalFit;
use super::options::CalibrateOptions;
use super::records::records_for;
use super::unseen::Yardstick;
use super::Signals;
use crate::aero::turbine::Turbine;
use crate::aero::RotorTable;
use crate::calibration::Calibration;
use crate::estimator::Overrides;
use crate::inverter::TableInverter;
use crate::sysid::Identification;
use crate::train::{self as tr, Records};
use serde::{Deserialize, Serialize};

/// One row of the inverter comparison (the paper's Table 4), on true thrust.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InverterRow {
    /// Inverter name.
    pub name: String,
    /// Mean square wind error [m²/s²].
    pub mse_m2_s2: f64,
    /// Mean absolute wind error [m/s].
    pub mae_m_s: f64,
    /// Mean wind error [m/s].
    pub bias_m_s: f64,
}

/// Everything a calibration produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The calibration file's content.
    pub calibration: Calibration,
    /// Identification result and report.
    pub identification: Identification,
    /// The BEM rotor table.
    pub rotor_table: RotorTable,
    /// Inverter training report.
    pub training: tr::TrainReport,
    /// The complete estimator on each validation part.
    pub validation: Vec<Evaluation>,
    /// The complete estimator on whole records not used for calibration (see
    /// [`evaluate_unseen`]; empty unless some were given).
    pub unseen: Vec<Evaluation>,
    /// Inverters fed the true thrust on the validation parts.
    pub inverters: Vec<InverterRow>,
    /// The tuning search: (setting, thrust RMSE on the identification part [N]).
    pub tuning: Vec<(String, f64)>,
    /// The validation signals (for plots).
    pub validation_signals: Vec<Signals>,
    /// The RBF network trained on the same data as the MLP (for comparisons).
    pub rbf: tr::RbfNetwork,
    /// The exact inverter of the BEM table.
    pub exact: TableInverter,
    /// The leave-one-record-out validation (two records or more).
    pub cross_record: Option<CrossRecord>,
    /// The shipped calibration in-sample, cross-record and on unseen simulator records
    /// ([`super::unseen`]).
    pub yardstick: Yardstick,
}

/// The calibration's provenance: the tool, the turbine, the records and the options,
/// what was identified and how it was validated.
fn provenance(
    turbine: &Turbine,
    records: &[Signals],
    opts: &CalibrateOptions,
    fit: &FinalFit,
    yardstick: &Yardstick,
) -> serde_json::Value {
    let cross = &fit.cross_record;
    let [in_sample, cross_mean, unseen] = yardstick.means();
    serde_json::json!({
        "tool": concat!("towerwse ", env!("CARGO_PKG_VERSION")),
        "turbine": turbine.name,
        "data": records.iter().map(|s| s.path.display().to_string()).collect::<Vec<_>>(),
        "skip_start_s": opts.skip_start_s,
        "validation_fraction": opts.validation_fraction,
        "deflection_noise_std_m": opts.deflection_noise_std_m,
        "sysid": serde_json::to_value(&opts.sysid).unwrap_or_default(),
        "inverter_data": opts.inverter_data,
        "hidden_neurons": opts.hidden,
        "seed": opts.seed,
        "inputs": fit.calibration.inputs(),
        "identified_modes": fit.identification.report.modes,
        "validation": if cross.is_some() { "leave-one-record-out" } else { "held-out tail" },
        "validation_results": fit.validation,
        "cross_record": cross.as_ref().map(|c| serde_json::json!({
            "structure": c.structure.label(),
            "mean": c.mean(),
            "fir_thrust_corr": c.fir_thrust_corr(),
            "lag_limit_s": c.lag_limit_s,
        })),
        "augment": (opts.augment_records > 0).then(|| serde_json::json!({
            "records": opts.augment_records,
            "weight": opts.augment_weight,
            "seed": opts.augment_seed,
            "fits": opts.augment_fits,
        })),
        "yardstick": {
            "in_sample": in_sample,
            "cross_record": cross_mean,
            "unseen": unseen,
            "unseen_records": yardstick.unseen_cases.len(),
            "unseen_duration_s": opts.unseen_duration_s,
            "unseen_seed": opts.unseen_seed,
        },
    })
}

/// The outcome of the final fit `fit` of `turbine` on `records` with `opts`: the
/// inverters compared on its validation records (the calibration's MLP, an RBF network
/// trained on the same data, the exact inverter of `rotor_table`) and the calibration's
/// provenance written.
pub fn assemble(
    turbine: &Turbine,
    records: &[Signals],
    opts: &CalibrateOptions,
    rotor_table: RotorTable,
    fit: FinalFit,
    yardstick: Yardstick,
) -> Result<Outcome, CalibrateError> {
    let rho = turbine.environment.air_density_kg_m3;
    let radius = turbine.rotor.rotor_radius_m;
    let exact =
        TableInverter::from_rotor_table(&rotor_table).map_err(CalibrateError::RotorTable)?;
    let (rbf, _) = tr::train_rbf(
        &fit.dataset,
        &tr::RbfOptions {
            seed: opts.seed,
            ..tr::RbfOptions::default()
        },
    )?;
    let inverters = compare_inverters(
        &fit.calibration,
        &exact,
        &rbf,
        &records_for(&fit.validation_signals, rho, radius),
    )?;
    let provenance = provenance(turbine, records, opts, &fit, &yardstick);
    Ok(Outcome {
        calibration: Calibration {
            provenance,
            ..fit.calibration
        },
        identification: fit.identification,
        rotor_table,
        training: fit.training,
        validation: fit.validation,
        unseen: Vec::new(),
        inverters,
        tuning: fit.tuning,
        validation_signals: fit.validation_signals,
        rbf,
        exact,
        cross_record: fit.cross_record,
        yardstick,
    })
}

/// Run the calibrated estimator on whole records not used for calibration (with the
/// calibration's deflection sensor noise added, seeded from `seed`) and store the errors
/// in `outcome.unseen`, in the order given.
pub fn evaluate_unseen(
    outcome: &mut Outcome,
    records: &[Signals],
    air_density_kg_m3: f64,
    seed: u64,
) -> Result<(), CalibrateError> {
    let cal = &outcome.calibration;
    let dt = cal.tower_model.sample_time_s;
    let sigma = cal.thrust_estimator.deflection_noise_std_m;
    for (k, s) in records.iter().enumerate() {
        if (s.dt_s - dt).abs() > 1e-9 * dt {
            return Err(CalibrateError::ModelSampleTime {
                record: s.path.clone(),
                dt_s: s.dt_s,
                model_dt_s: dt,
            });
        }
        let noisy = s.with_deflection_noise(sigma, seed + 2000 + k as u64)?;
        let e = evaluate(cal, &Overrides::default(), &noisy, air_density_kg_m3)?;
        outcome.unseen.push(e);
    }
    Ok(())
}

/// Feed true thrust, rotor speed and pitch to the calibration's MLP, the RBF network
/// and the exact BEM table inverter, and compare their wind with `rec.wind_m_s` (the
/// paper's Table 4).
pub fn compare_inverters(
    cal: &Calibration,
    exact: &TableInverter,
    rbf: &tr::RbfNetwork,
    rec: &Records,
) -> Result<Vec<InverterRow>, CalibrateError> {
    let filter = tr::RecordFilter {
        min_rotor_speed_rad_s: cal.limits.min_rotor_speed_rad_s,
        ..tr::RecordFilter::default()
    };
    let models: Vec<(&str, &dyn tr::TsrModel)> = vec![
        ("MLP", &cal.inverter),
        ("RBF", rbf),
        ("BEM table (exact)", exact),
    ];
    let cmp = tr::compare(rec, &filter, &models)?;
    Ok(cmp
        .rows
        .into_iter()
        .map(|r| InverterRow {
            name: r.name,
            mse_m2_s2: r.mse_m2_s2,
            mae_m_s: r.mae_m_s,
            bias_m_s: r.bias_m_s,
        })
        .collect())
}
