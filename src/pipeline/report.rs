//! The calibration report: figures (singular values, frequency response, inverter
//! error, validation time series) and `report.md` / `report.html` with the numbers.

use super::error::CalibrateError;
use super::estimate::run_estimator;
use super::outcome::Outcome;
use crate::inverter::Inverter;
use crate::model::TowerModel;
use crate::report::{heatmap, HeatmapSpec};
use crate::report::{line_plot, stacked_plots, PlotSpec, Series, SeriesStyle};
use crate::report::{Figure, Report, ReportError, Section, Table};
use nalgebra::{Complex, DMatrix};
use std::path::Path;

/// Magnitude of the model's frequency response from thrust to the first output at
/// `f` [Hz], in physical units [m/N].
pub fn frequency_response(m: &TowerModel, f: f64) -> f64 {
    let n = m.order();
    let z = Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * f * m.sample_time_s);
    let a = m.a.map(|v| Complex::new(v, 0.0));
    let zi_a = DMatrix::<Complex<f64>>::identity(n, n) * z - a;
    let b = m.b.map(|v| Complex::new(v, 0.0));
    let Some(x) = zi_a.lu().solve(&b) else {
        return f64::NAN;
    };
    let mut h = Complex::new(m.d[(0, 0)], 0.0);
    for j in 0..n {
        h += m.c[(0, j)] * x[(j, 0)];
    }
    h.norm() * m.output_scale[0] / m.input_scale_n
}

/// Why the calibration report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationReportError {
    /// The report folder could not be made.
    #[error("{}: {source}", path.display())]
    Folder {
        /// The folder.
        path: std::path::PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A figure or the report file.
    #[error(transparent)]
    Write(#[from] ReportError),
    /// The spectra of the frequency-response figure.
    #[error("frequency response: {0}")]
    Spectrum(#[from] crate::signal::SignalError),
    /// The JSON report.
    #[error("{}: {source}", path.display())]
    Json {
        /// The file.
        path: std::path::PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// Running the estimator for the validation figure.
    #[error("validation figure: {0}")]
    Estimate(#[from] CalibrateError),
}

/// The figures written: (file name, caption).
type Figures = Vec<(&'static str, &'static str)>;

/// Write the figures and the report into `dir`.
pub fn write(o: &Outcome, dir: &Path) -> Result<(), CalibrationReportError> {
    std::fs::create_dir_all(dir).map_err(|source| CalibrationReportError::Folder {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut figures = Figures::new();
    singular_values_figure(o, dir, &mut figures)?;
    if let Some(s) = o.validation_signals.first() {
        frequency_response_figure(o, s, dir, &mut figures)?;
        validation_figure(o, s, dir, &mut figures)?;
    }
    inverter_error_figure(o, dir, &mut figures)?;

    let mut rep = Report {
        title: format!("Calibration of {}", o.calibration.turbine.name),
        sections: vec![
            yardstick_section(&o.yardstick),
            regions_section(&o.yardstick),
            tower_model_section(o),
            inputs_section(o),
        ],
    };
    if !o.yardstick.unseen.is_empty() {
        rep.sections.insert(1, unseen_rows_section(&o.yardstick));
    }
    if let Some(c) = &o.cross_record {
        rep.sections.push(cross_record_section(c));
        if let Some(f) = &c.fused {
            rep.sections.push(fused_section(f, &c.structure.label()));
        }
        if let Some(cmp) = &c.comparison {
            rep.sections.push(comparison_section(cmp));
            coherence_figure(cmp, dir, &mut figures)?;
        }
    } else {
        rep.sections.extend(held_out_tail_sections(o));
    }
    if !o.unseen.is_empty() {
        let mut s = Section::new("The complete estimator on records not used for calibration");
        s.tables.push(evaluation_table(&o.unseen));
        rep.sections.push(s);
    }
    rep.sections.push(inverters_section(o));
    let mut s = Section::new("Figures");
    for (f, c) in figures {
        s.figures.push(Figure {
            path: f.into(),
            caption: c.into(),
        });
    }
    rep.sections.push(s);
    rep.write_markdown(&dir.join("report.md"))?;
    write_json(o, &dir.join("report.json"))?;
    rep.write_html(&dir.join("report.html"))?;
    Ok(())
}

/// The singular values of the identification, the chosen order marked.
fn singular_values_figure(
    o: &Outcome,
    dir: &Path,
    figures: &mut Figures,
) -> Result<(), CalibrationReportError> {
    let id = &o.identification.report;
    let sv = &id.singular_values;
    let k: Vec<f64> = (1..=sv.len().min(40)).map(|i| i as f64).collect();
    let mut spec = PlotSpec::new(
        "Singular values of the weighted oblique projection",
        "Index [-]",
        "Singular value [-]",
    );
    spec.log_y = true;
    line_plot(
        &dir.join("singular_values.png"),
        &spec,
        &[Series::new(
            format!("chosen order n = {}", id.order),
            k.clone(),
            sv[..k.len()].to_vec(),
        )
        .with_style(SeriesStyle::LineMarkers)],
    )?;
    figures.push((
        "singular_values.png",
        "Singular values; the order is chosen at the largest gap.",
    ));
    Ok(())
}

/// The model's frequency response against the empirical one (H1 = |Puy| / Puu) on the
/// validation record `s`.
fn frequency_response_figure(
    o: &Outcome,
    s: &super::Signals,
    dir: &Path,
    figures: &mut Figures,
) -> Result<(), CalibrationReportError> {
    let m = &o.calibration.tower_model;
    let seg = 8192.min(s.len() / 4).max(256);
    let (f, puu) = crate::signal::welch_psd(&s.thrust_n, s.dt_s, seg)?;
    let (_, puy) = crate::signal::welch_csd(&s.thrust_n, &s.deflection_m, s.dt_s, seg)?;
    let (fe, he): (Vec<f64>, Vec<f64>) = f
        .iter()
        .zip(puu.iter().zip(&puy))
        .skip(1)
        .filter(|(&fr, _)| fr <= 5.0)
        .map(|(&fr, (&p, c))| (fr, c.norm() / p))
        .filter(|(_, h)| h.is_finite() && *h > 0.0)
        .unzip();
    let hm: Vec<f64> = fe.iter().map(|&fr| frequency_response(m, fr)).collect();
    let mut spec = PlotSpec::new(
        "Thrust to tower-top deflection",
        "Frequency [Hz]",
        "|H| [m/N]",
    );
    spec.log_x = true;
    spec.log_y = true;
    line_plot(
        &dir.join("frequency_response.png"),
        &spec,
        &[
            Series::new("empirical (Welch, validation data)", fe.clone(), he).with_colour(0),
            Series::new("identified model", fe, hm).with_colour(1),
        ],
    )?;
    figures.push((
        "frequency_response.png",
        "Frequency response of the identified model against the empirical estimate H1 = |Puy|/Puu.",
    ));
    Ok(())
}

/// The complete estimator's thrust and wind on the validation record `s`.
fn validation_figure(
    o: &Outcome,
    s: &super::Signals,
    dir: &Path,
    figures: &mut Figures,
) -> Result<(), CalibrationReportError> {
    let e = run_estimator(&o.calibration, &Default::default(), s, 1.225)?;
    let t: Vec<f64> = (0..s.len())
        .map(|k| s.t0_s + k as f64 * s.dt_s)
        .step_by(4)
        .collect();
    let th = |v: &[f64]| v.iter().step_by(4).map(|x| x / 1e3).collect::<Vec<_>>();
    let w = |v: &[f64]| v.iter().step_by(4).copied().collect::<Vec<_>>();
    stacked_plots(
        &dir.join("validation.png"),
        &format!(
            "Validation on {}",
            s.path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        ),
        &[
            (
                PlotSpec::new("Thrust", "Time [s]", "Thrust [kN]"),
                vec![
                    Series::new("true", t.clone(), th(&s.thrust_n)).with_colour(0),
                    Series::new("estimated", t.clone(), th(&e.thrust_n)).with_colour(1),
                ],
            ),
            (
                PlotSpec::new("Wind", "Time [s]", "Wind speed [m/s]"),
                vec![
                    Series::new("rotor-averaged", t.clone(), w(&s.wind_m_s)).with_colour(0),
                    Series::new("estimated", t, w(&e.wind_m_s)).with_colour(1),
                ],
            ),
        ],
    )?;
    figures.push(("validation.png", "The complete estimator on held-out data."));
    Ok(())
}

/// The inverter's error over its domain: the MLP against the exact table inversion.
fn inverter_error_figure(
    o: &Outcome,
    dir: &Path,
    figures: &mut Figures,
) -> Result<(), CalibrationReportError> {
    let Inverter::Mlp { network, domain } = &o.calibration.inverter else {
        return Ok(());
    };
    let tsr: Vec<f64> = (0..=52).map(|i| 2.0 + 0.25 * i as f64).collect();
    let pitch: Vec<f64> = o.rotor_table.pitch_rad.iter().copied().step_by(2).collect();
    let z: Vec<Vec<f64>> = pitch
        .iter()
        .map(|&b| {
            tsr.iter()
                .map(|&l| {
                    let ct = o.rotor_table.ct_at(l, b);
                    let ratio = ct / (l * l);
                    let c = domain.clamp(ratio, b);
                    if !c.inside || !ratio.is_finite() {
                        return f64::NAN;
                    }
                    network.eval(ratio, b) - l
                })
                .collect()
        })
        .collect();
    let pitch_deg: Vec<f64> = pitch.iter().map(|p| p.to_degrees()).collect();
    let spec = HeatmapSpec {
        title: "Inverter error over its domain: λ(MLP) − λ(BEM)".into(),
        x_label: "Tip-speed ratio λ [-]".into(),
        y_label: "Pitch [deg]".into(),
        colorbar_label: "Δλ [-]".into(),
        ..HeatmapSpec::default()
    };
    heatmap(
        &dir.join("inverter_error.png"),
        &spec,
        &tsr,
        &pitch_deg,
        &z,
        &[],
    )?;
    figures.push(("inverter_error.png", "Error of the network against the exact inversion of the BEM table (grey: outside the domain)."));
    Ok(())
}

/// Each estimator's coherence with the rotor-averaged wind, cross-record.
fn coherence_figure(
    cmp: &super::estimator_comparison::Comparison,
    dir: &Path,
    figures: &mut Figures,
) -> Result<(), CalibrationReportError> {
    let series: Vec<Series> = cmp
        .estimators
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let (f, y): (Vec<f64>, Vec<f64>) = cmp
                .frequency_hz
                .iter()
                .zip(&e.coherence)
                .skip(1)
                .filter(|(&f, _)| f <= 2.0)
                .map(|(&f, &y)| (f, y))
                .unzip();
            Series::new(e.name.clone(), f, y).with_colour(i + 1)
        })
        .collect();
    let mut spec = PlotSpec::new(
        "Coherence with RtVAvgxh (cross-record)",
        "Frequency [Hz]",
        "Coherence [-]",
    );
    spec.log_x = true;
    line_plot(&dir.join("coherence.png"), &spec, &series)?;
    figures.push((
        "coherence.png",
        "Coherence |Pxy|/sqrt(Pxx Pyy) of each estimate with the rotor-averaged wind RtVAvgxh against frequency (Welch, 51 s Hann segments, mean over the left-out records), each record estimated by calibrations fitted on the others: where each estimator loses the wind.",
    ));
    Ok(())
}

/// The identified tower model and its modes.
fn tower_model_section(o: &Outcome) -> Section {
    let id = &o.identification.report;
    let mut s = Section::new("Tower model");
    s.paragraphs.push(id.to_string());
    s.tables.push(Table {
        headers: vec!["frequency [Hz]".into(), "damping ratio [%]".into()],
        rows: id
            .modes
            .iter()
            .map(|m| {
                vec![
                    format!("{:.4}", m.frequency_hz),
                    format!("{:.2}", 100.0 * m.damping_ratio),
                ]
            })
            .collect(),
    });
    s
}

/// One record: the tuning on its head and the validation on its tail.
fn held_out_tail_sections(o: &Outcome) -> [Section; 2] {
    let mut tuning = Section::new("Thrust estimator tuning (identification data)");
    tuning.tables.push(Table {
        headers: vec!["setting".into(), "thrust RMSE [kN]".into()],
        rows: o
            .tuning
            .iter()
            .map(|(k, v)| vec![k.clone(), format!("{:.2}", v / 1e3)])
            .collect(),
    });
    let mut validation = Section::new("Validation: the complete estimator on held-out data");
    validation.tables.push(evaluation_table(&o.validation));
    [tuning, validation]
}

/// The inverters fed the true thrust on the validation records (the paper's Table 4).
fn inverters_section(o: &Outcome) -> Section {
    let mut s = Section::new("Inverters fed the true thrust (validation data)");
    s.tables.push(Table {
        headers: vec![
            "inverter".into(),
            "MSE [m²/s²]".into(),
            "MAE [m/s]".into(),
            "bias [m/s]".into(),
        ],
        rows: o
            .inverters
            .iter()
            .map(|r| {
                vec![
                    r.name.clone(),
                    format!("{:.4}", r.mse_m2_s2),
                    format!("{:.3}", r.mae_m_s),
                    format!("{:+.3}", r.bias_m_s),
                ]
            })
            .collect(),
    });
    s
}

/// One row per evaluated record: thrust and wind errors.
fn evaluation_table(evaluations: &[crate::pipeline::Evaluation]) -> Table {
    Table {
        headers: vec![
            "record".into(),
            "thrust RMSE [kN]".into(),
            "thrust corr".into(),
            "thrust lag [s]".into(),
            "wind RMSE [m/s]".into(),
            "wind bias [m/s]".into(),
            "wind corr".into(),
            "wind lag [s]".into(),
            "valid [%]".into(),
        ],
        rows: evaluations
            .iter()
            .map(|v| {
                vec![
                    v.record.clone(),
                    format!("{:.2}", v.thrust.rmse / 1e3),
                    format!("{:.3}", v.thrust.correlation),
                    format!("{:.2}", v.thrust.lag_s),
                    format!("{:.3}", v.wind.rmse),
                    format!("{:+.3}", v.wind.bias),
                    format!("{:.3}", v.wind.correlation),
                    format!("{:.2}", v.wind.lag_s),
                    format!("{:.1}", 100.0 * v.valid_fraction),
                ]
            })
            .collect(),
    }
}

/// The FMU inputs the calibration reads.
fn inputs_section(o: &Outcome) -> Section {
    let mut s = Section::new("FMU inputs this calibration uses");
    s.paragraphs.push(format!(
        "{} (the tower model's outputs: {}). The FMU ignores its other inputs; an input in \
         this list that was never set after initialisation makes `valid` false.",
        o.calibration.inputs().join(", "),
        o.calibration.tower_model.output_channels.join(", ")
    ));
    s
}

/// The leave-one-record-out table, the FIR reference and the candidates.
fn cross_record_section(c: &super::CrossRecord) -> Section {
    let mut s = Section::new("Cross-record validation (leave one record out)");
    s.paragraphs.push(format!(
        "Each record is scored by a calibration (tower model, inverter, estimator) fitted on \
         the other records. Chosen: {}, q = {:.3e} N²/s, γ = {}: the lowest mean wind RMSE \
         among the {} candidates whose mean wind lag is within {} s. The shipped calibration \
         is then fitted on all records. Reference lines: a causal ridge FIR filter over the \
         last {} s of {} (penalty {:.0e}, chosen by the same split), and the inverter fed \
         the true thrust (the second stage alone).",
        c.structure.label(),
        c.q_n2_per_s,
        c.gamma,
        c.candidates.len(),
        c.lag_limit_s,
        super::fir::WINDOW_S,
        c.fir_inputs.join(", "),
        c.fir_penalty
    ));
    let n = c.rows.len().max(1) as f64;
    let mut rows: Vec<Vec<String>> = c
        .rows
        .iter()
        .map(|r| {
            let e = &r.estimator;
            vec![
                e.record.clone(),
                format!("{:.3}", e.thrust.correlation),
                format!("{:.3}", e.wind.rmse),
                format!("{:+.3}", e.wind.bias),
                format!("{:.3}", e.wind.correlation),
                format!("{:.2}", e.wind.lag_s),
                format!("{:+.3}", r.inverter_bias_m_s),
                format!("{:.3}", r.inverter_rmse_m_s),
                format!("{:.3}", r.fir_thrust.correlation),
                format!("{:.3}", r.fir_tower_thrust.correlation),
                format!("{:.3}", r.fir_wind.rmse),
            ]
        })
        .collect();
    let m = c.mean();
    let mean =
        |f: &dyn Fn(&super::crossval::CrossRow) -> f64| c.rows.iter().map(f).sum::<f64>() / n;
    rows.push(vec![
        "mean".into(),
        format!("{:.3}", m[0]),
        format!("{:.3}", m[1]),
        format!("{:+.3}", m[2]),
        format!("{:.3}", m[3]),
        format!("{:.2}", m[4]),
        format!("{:+.3}", mean(&|r| r.inverter_bias_m_s)),
        format!("{:.3}", mean(&|r| r.inverter_rmse_m_s)),
        format!("{:.3}", mean(&|r| r.fir_thrust.correlation)),
        format!("{:.3}", mean(&|r| r.fir_tower_thrust.correlation)),
        format!("{:.3}", mean(&|r| r.fir_wind.rmse)),
    ]);
    s.tables.push(Table {
        headers: [
            "left-out record",
            "thrust corr",
            "wind RMSE [m/s]",
            "wind bias [m/s]",
            "wind corr",
            "wind lag [s]",
            "inverter on true thrust: bias [m/s]",
            "inverter RMSE [m/s]",
            "FIR thrust corr",
            "FIR (tower only) thrust corr",
            "FIR wind RMSE [m/s]",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows,
    });
    s.paragraphs.push(format!(
        "The best candidates (of {}; mean over the left-out records, fast figures: every \
         fourth sample):",
        c.candidates.len()
    ));
    s.tables.push(Table {
        headers: [
            "structure",
            "q [N²/s]",
            "γ",
            "thrust corr",
            "wind RMSE [m/s]",
            "wind corr",
            "wind lag [s]",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows: c
            .candidates
            .iter()
            .take(30)
            .map(|k| {
                vec![
                    k.structure.clone(),
                    format!("{:.2e}", k.q_n2_per_s),
                    format!("{}", k.gamma),
                    format!("{:.3}", k.thrust_corr),
                    format!("{:.3}", k.wind_rmse_m_s),
                    format!("{:.3}", k.wind_corr),
                    format!("{:.2}", k.wind_lag_s),
                ]
            })
            .collect(),
    });
    if !c.refused.is_empty() {
        s.paragraphs
            .push(format!("Structures refused: {}", c.refused.join("; ")));
    }
    s
}

/// The fused estimator's leave-one-record-out rows and its tuning.
fn fused_section(f: &super::fused::FusedCross, structure: &str) -> Section {
    let mut s = Section::new("Fused estimator, cross-record (leave one record out)");
    s.paragraphs.push(format!(
        "One extended Kalman filter with the wind, the rotor speed and a thrust bias as \
         states beside the tower model's ({structure}, the fold models above), driven by \
         the measured generator torque and pitch. Chosen by the same yardstick (lowest mean \
         wind RMSE among the settings within the lag limit; of those within {:.0} % of \
         it, the best thrust correlation): {}.",
        100.0 * super::fused::WIND_RMSE_TIE,
        f.noise.label()
    ));
    s.paragraphs.push(format!(
        "Thrust output: {} (mean cross-record thrust correlation with this setting: the \
         filter's own T(v, ω, β) + b {:.3}, the akf on the same tower model beside it \
         {:.3}; the higher is chosen, and the wind is the same with either).",
        f.thrust_output.name(),
        f.thrust_output_corr[0],
        f.thrust_output_corr[1]
    ));
    s.paragraphs.push(format!(
        "Wind notch at the blade-passing harmonics: {} (chosen by the same yardstick, \
         with the setting above, over the {} notches below, no notch among them).",
        super::fused::notch_label(&f.wind_notch),
        f.notch_candidates.len()
    ));
    s.tables.push(Table {
        headers: ["wind notch", "wind RMSE [m/s]", "wind corr", "wind lag [s]"]
            .iter()
            .map(|h| h.to_string())
            .collect(),
        rows: f
            .notch_candidates
            .iter()
            .map(|n| {
                vec![
                    n.label(),
                    format!("{:.3}", n.score.wind_rmse_m_s),
                    format!("{:.3}", n.score.wind_corr),
                    format!("{:.2}", n.score.wind_lag_s),
                ]
            })
            .collect(),
    });
    let mut t = evaluation_table(&f.rows);
    let m = f.mean();
    t.rows.push(vec![
        "mean".into(),
        String::new(),
        format!("{:.3}", m[0]),
        String::new(),
        format!("{:.3}", m[1]),
        format!("{:+.3}", m[2]),
        format!("{:.3}", m[3]),
        format!("{:.2}", m[4]),
        String::new(),
    ]);
    s.tables.push(t);
    s.paragraphs.push(format!(
        "The settings scored (of {}; mean over the left-out records, fast figures):",
        f.candidates.len()
    ));
    s.tables.push(Table {
        headers: [
            "setting",
            "thrust corr",
            "wind RMSE [m/s]",
            "wind corr",
            "wind lag [s]",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows: f
            .candidates
            .iter()
            .take(20)
            .map(|k| {
                vec![
                    k.noise.label(),
                    format!("{:.3}", k.thrust_corr),
                    format!("{:.3}", k.wind_rmse_m_s),
                    format!("{:.3}", k.wind_corr),
                    format!("{:.2}", k.wind_lag_s),
                ]
            })
            .collect(),
    });
    s
}

/// The estimators side by side, cross-record.
fn comparison_section(c: &super::estimator_comparison::Comparison) -> Section {
    let mut s = Section::new("Estimators side by side (cross-record)");
    s.paragraphs.push(
        "Each left-out record estimated by calibrations fitted on the other records, \
         against RtVAvgxh after the settling time; means over the records (per record in \
         the JSON report). kf-rls and akf: the paper's single model (deflection alone); \
         best first stage: the two-stage estimator the cross-record validation chose; \
         fused: the extended Kalman filter on the same models; ROSCO: its WE_Vw from a \
         rosco.csv beside the record."
            .into(),
    );
    s.tables.push(Table {
        headers: [
            "estimator",
            "settings",
            "records",
            "wind RMSE [m/s]",
            "wind bias [m/s]",
            "wind corr",
            "wind lag [s]",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows: c
            .estimators
            .iter()
            .map(|e| {
                let m = e.mean();
                vec![
                    e.name.clone(),
                    e.detail.clone(),
                    format!("{}", e.records.len()),
                    format!("{:.3}", m[0]),
                    format!("{:+.3}", m[1]),
                    format!("{:.3}", m[2]),
                    format!("{:.2}", m[3]),
                ]
            })
            .collect(),
    });
    s
}

/// `report.json`: the yardstick (in-sample, cross-record and unseen rows and means, per
/// region) and the cross-record validation.
fn write_json(o: &Outcome, path: &Path) -> Result<(), CalibrationReportError> {
    let y = &o.yardstick;
    let [in_sample, cross, unseen] = y.means();
    let regions: Vec<serde_json::Value> = super::unseen::Region::ALL
        .iter()
        .map(|&r| {
            let [c, u] = y.region_means(r);
            serde_json::json!({"region": r, "cross_record": c, "unseen": u})
        })
        .collect();
    let v = serde_json::json!({
        "turbine": o.calibration.turbine.name,
        "accuracy": "unseen",
        "means": {"in_sample": in_sample, "cross_record": cross, "unseen": unseen},
        "regions": regions,
        "yardstick": y,
        "cross_record": o.cross_record,
    });
    let text = serde_json::to_string_pretty(&v).unwrap_or_default();
    std::fs::write(path, text).map_err(|source| CalibrationReportError::Json {
        path: path.to_path_buf(),
        source,
    })
}

fn opt3(v: Option<f64>) -> String {
    v.map_or_else(|| "–".into(), |x| format!("{x:.3}"))
}

/// One figure of a mean.
type MeanFigure = dyn Fn(&super::unseen::MeanFigures) -> f64;

/// In-sample, cross-record and unseen figures side by side; only the unseen are accuracy.
fn yardstick_section(y: &super::unseen::Yardstick) -> Section {
    let mut s =
        Section::new("Accuracy on unseen records, beside the in-sample and cross-record figures");
    let [ins, cross, unseen] = y.means();
    s.paragraphs.push(format!(
        "Accuracy is the unseen column: the shipped calibration on {} simulator records of \
         this turbine that no stage of the calibration saw (made on the fly: {}). In-sample: \
         the shipped calibration on the records it was fitted on. Cross-record ({}): each \
         record scored by a calibration fitted without it; the settings were chosen on \
         these scores, so they overstate unseen runs.",
        y.unseen.len(),
        y.unseen_cases
            .first()
            .map(|c| format!(
                "{:.0} s each after a {:.0} s start-up, {:.0} to {:.0} m/s, seeds from {}",
                c.duration_s,
                super::simulated::START_UP_S,
                c.mean_m_s,
                y.unseen_cases.last().map_or(c.mean_m_s, |l| l.mean_m_s),
                c.seed
            ))
            .unwrap_or_else(|| "switched off".into()),
        y.cross_kind
    ));
    let col = |m: &Option<super::unseen::MeanFigures>, f: &MeanFigure| opt3(m.as_ref().map(f));
    let figures: [(&str, &MeanFigure); 6] = [
        ("records", &|m| m.records as f64),
        ("wind RMSE [m/s]", &|m| m.wind_rmse_m_s),
        ("wind bias [m/s]", &|m| m.wind_bias_m_s),
        ("wind corr", &|m| m.wind_corr),
        ("wind lag [s]", &|m| m.wind_lag_s),
        ("thrust corr", &|m| m.thrust_corr),
    ];
    s.tables.push(Table {
        headers: [
            "figure (mean over records)",
            "in-sample",
            "cross-record",
            "unseen: accuracy",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows: figures
            .iter()
            .map(|(name, f)| {
                let cell = |m: &Option<super::unseen::MeanFigures>| {
                    if *name == "records" {
                        m.as_ref().map_or("0".into(), |m| m.records.to_string())
                    } else {
                        col(m, f)
                    }
                };
                vec![name.to_string(), cell(&ins), cell(&cross), cell(&unseen)]
            })
            .collect(),
    });
    s
}

/// The unseen records one by one.
fn unseen_rows_section(y: &super::unseen::Yardstick) -> Section {
    let mut s = Section::new("The unseen records one by one");
    s.tables.push(Table {
        headers: [
            "unseen record",
            "region",
            "mean wind [m/s]",
            "wind RMSE [m/s]",
            "wind corr",
            "wind lag [s]",
            "thrust corr",
            "FIR thrust corr",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows: y
            .unseen
            .iter()
            .map(|r| {
                let e = &r.estimator;
                vec![
                    e.record.clone(),
                    r.region.name().into(),
                    format!("{:.2}", r.mean_wind_m_s),
                    format!("{:.3}", e.wind.rmse),
                    format!("{:.3}", e.wind.correlation),
                    format!("{:.2}", e.wind.lag_s),
                    format!("{:.3}", e.thrust.correlation),
                    opt3(r.fir_thrust.map(|f| f.correlation)),
                ]
            })
            .collect(),
    });
    s
}

/// The thrust per operating region: the estimator beside the causal ridge FIR bound.
fn regions_section(y: &super::unseen::Yardstick) -> Section {
    let mut s = Section::new("Thrust per operating region, beside the linear bound");
    s.paragraphs.push(format!(
        "Region of a record by its pitch activity (below rated: pitched more than 1° beyond \
         fine pitch on under {:.0} % of its samples; above rated: on over {:.0} %; else \
         transition). Linear bound: a causal ridge FIR filter over the last {} s of {} \
         (penalty {:.0e}); cross-record, fitted on the other records (the fold's split); \
         unseen, fitted on all the calibration's records.",
        100.0 * super::unseen::REGION_FRACTION,
        100.0 * (1.0 - super::unseen::REGION_FRACTION),
        super::fir::WINDOW_S,
        y.fir_inputs.join(", "),
        y.fir_penalty
    ));
    s.tables.push(Table {
        headers: [
            "region",
            "cross-record records",
            "cross-record thrust corr",
            "cross-record FIR thrust corr",
            "unseen records",
            "unseen thrust corr",
            "unseen FIR thrust corr",
            "unseen wind RMSE [m/s]",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect(),
        rows: super::unseen::Region::ALL
            .iter()
            .map(|&r| {
                let [c, u] = y.region_means(r);
                vec![
                    r.name().into(),
                    c.map_or(0, |m| m.records).to_string(),
                    opt3(c.map(|m| m.thrust_corr)),
                    opt3(c.and_then(|m| m.fir_thrust_corr)),
                    u.map_or(0, |m| m.records).to_string(),
                    opt3(u.map(|m| m.thrust_corr)),
                    opt3(u.and_then(|m| m.fir_thrust_corr)),
                    opt3(u.map(|m| m.wind_rmse_m_s)),
                ]
            })
            .collect(),
    });
    s
}
