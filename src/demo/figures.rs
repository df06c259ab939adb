//! The demo's figures (the paper's Figures 4, 7, 8, 9 and 10) and its report.

use super::cases::{CaseResult, DT_S};
use crate::calibration::Calibration;
use crate::report::{heatmap, HeatmapSpec};
use crate::report::{line_plot, stacked_plots, PlotSpec, Series};
use crate::report::{Figure, Report, Section, Table};
use std::path::Path;

/// Every `step`-th sample (plots of long records at 80 Hz).
fn thin(v: &[f64], step: usize) -> Vec<f64> {
    v.iter().step_by(step.max(1)).copied().collect()
}

fn series(name: &str, t: &[f64], y: &[f64], colour: usize) -> Series {
    Series::new(name, thin(t, 4), thin(y, 4)).with_colour(colour)
}

/// Write all figures into `dir/figures/`.
pub fn write_all(results: &[CaseResult], dir: &Path) -> Result<(), super::DemoError> {
    let fig = dir.join("figures");
    std::fs::create_dir_all(&fig)?;
    for r in results {
        let kn: Vec<f64> = r.thrust_n.iter().map(|v| v / 1e3).collect();
        let kn_est: Vec<f64> = r.thrust_est_n.iter().map(|v| v / 1e3).collect();
        let thrust_panel = (
            PlotSpec::new("Aerodynamic thrust", "Time [s]", "Thrust [kN]"),
            vec![
                series("simulated", &r.time_s, &kn, 0),
                series("estimated (FMU)", &r.time_s, &kn_est, 1),
            ],
        );
        let wind_panel = (
            PlotSpec::new("Wind speed", "Time [s]", "Wind speed [m/s]"),
            vec![
                series("hub height", &r.time_s, &r.hub_m_s, 3),
                series("rotor-averaged", &r.time_s, &r.rotor_avg_m_s, 0),
                series("estimated (FMU)", &r.time_s, &r.wind_est_m_s, 1),
            ],
        );
        stacked_plots(
            &fig.join(format!("{}_time_series.png", r.name)),
            &format!("{}: estimates against the simulation", r.title),
            &[thrust_panel, wind_panel],
        )?;
        // A 100 s close-up of the wind.
        let n = r.time_s.len().min((100.0 / DT_S) as usize);
        line_plot(
            &fig.join(format!("{}_wind_zoom.png", r.name)),
            &PlotSpec::new(
                format!("{}: wind, first 100 s", r.title),
                "Time [s]",
                "Wind speed [m/s]",
            ),
            &[
                series("hub height", &r.time_s[..n], &r.hub_m_s[..n], 3),
                series("rotor-averaged", &r.time_s[..n], &r.rotor_avg_m_s[..n], 0),
                series("estimated (FMU)", &r.time_s[..n], &r.wind_est_m_s[..n], 1),
            ],
        )?;
        // Spectra (Figure 10).
        let seg = 4096.min(r.wind_est_m_s.len() / 2).max(64);
        let (f, p_est) = crate::signal::welch_psd(&r.wind_est_m_s, DT_S, seg)?;
        let (_, p_hub) = crate::signal::welch_psd(&r.hub_m_s, DT_S, seg)?;
        let (_, p_avg) = crate::signal::welch_psd(&r.rotor_avg_m_s, DT_S, seg)?;
        let keep = |p: &[f64]| -> (Vec<f64>, Vec<f64>) {
            f.iter()
                .zip(p)
                .skip(1)
                .filter(|(&fr, &v)| fr <= 10.0 && v > 0.0)
                .map(|(&a, &b)| (a, b))
                .unzip()
        };
        let (fe, pe) = keep(&p_est);
        let (fh, ph) = keep(&p_hub);
        let (fa, pa) = keep(&p_avg);
        let mut spec = PlotSpec::new(
            format!("{}: wind spectra", r.title),
            "Frequency [Hz]",
            "PSD [(m/s)²/Hz]",
        );
        spec.log_x = true;
        spec.log_y = true;
        line_plot(
            &fig.join(format!("{}_spectra.png", r.name)),
            &spec,
            &[
                Series::new("hub height", fh, ph).with_colour(3),
                Series::new("rotor-averaged", fa, pa).with_colour(0),
                Series::new("estimated (FMU)", fe, pe).with_colour(1),
            ],
        )?;
        // Correlation map (Figure 9).
        if let Some(field) = &r.field {
            let t0 = r.time_s[0];
            let ratio = (field.dt_s / DT_S).round() as usize;
            let it0 = (t0 / field.dt_s).ceil() as usize;
            let est: Vec<f64> = (it0..field.nt())
                .map(|it| (it * ratio).saturating_sub((t0 / DT_S).round() as usize))
                .take_while(|&k| k < r.wind_est_m_s.len())
                .map(|k| r.wind_est_m_s[k])
                .collect();
            let m = est.len();
            let z: Vec<Vec<f64>> = (0..field.z_m.len())
                .map(|iz| {
                    (0..field.y_m.len())
                        .map(|iy| {
                            let u: Vec<f64> = (it0..it0 + m)
                                .map(|it| f64::from(field.u[field.index(it, iz, iy)]))
                                .collect();
                            crate::signal::correlation(&est, &u).unwrap_or(f64::NAN)
                        })
                        .collect()
                })
                .collect();
            let spec = HeatmapSpec {
                title: format!(
                    "{}: correlation of the estimated wind with the field",
                    r.title
                ),
                x_label: "y (lateral) [m]".into(),
                y_label: "z (height) [m]".into(),
                colorbar_label: "Correlation coefficient [-]".into(),
                equal_aspect: true,
                ..HeatmapSpec::default()
            };
            heatmap(
                &fig.join(format!("{}_correlation_map.png", r.name)),
                &spec,
                &field.y_m,
                &field.z_m,
                &z,
                &[(0.0, r.rotor.1, r.rotor.0)],
            )?;
        }
    }
    Ok(())
}

fn f3(v: f64) -> String {
    format!("{v:.3}")
}

/// Write `dir/report.md` and `dir/report.html`.
pub fn write_report(
    results: &[CaseResult],
    cal: &Calibration,
    dir: &Path,
) -> Result<(), super::DemoError> {
    let mut rep = Report {
        title: "towerwse demo: wind speed from tower deflection".into(),
        sections: vec![
            calibration_section(cal),
            thrust_section(results),
            wind_means_section(results),
            inverters_section(results),
            wind_section(results),
        ],
    };
    rep.sections
        .extend(results.iter().map(|r| case_section(r, dir)));
    rep.write_markdown(&dir.join("report.md"))?;
    rep.write_html(&dir.join("report.html"))?;
    Ok(())
}

/// The shipped calibration the demo runs.
fn calibration_section(cal: &Calibration) -> Section {
    let mut s = Section::new("Calibration");
    let modes = cal
        .tower_model
        .modes()
        .iter()
        .filter(|m| m.frequency_hz > 0.0)
        .map(|m| {
            format!(
                "{:.3} Hz, ζ {:.1} %",
                m.frequency_hz,
                100.0 * m.damping_ratio
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    s.paragraphs.push(format!(
        "The shipped default calibration of {} (calibrations/{}.json, made by `{}` from the built-in simulator; the FMU `build-fmu --turbine {}` packages): tower model of order {} ({}); thrust estimator {} with q = {:.3e} N²/s, deflection sensor noise {} m.",
        cal.turbine.name,
        cal.turbine.name,
        crate::defaults::recipe::COMMAND,
        cal.turbine.name,
        cal.tower_model.order(),
        modes,
        cal.thrust_estimator.method.name(),
        cal.thrust_estimator.thrust_process_noise_n2_per_s,
        cal.thrust_estimator.deflection_noise_std_m
    ));
    s
}

/// Table 2: the thrust errors per case.
fn thrust_section(results: &[CaseResult]) -> Section {
    let mut s = Section::new("Table 2: mean absolute thrust error");
    s.tables.push(Table {
        headers: vec![
            "case".into(),
            "MAE [kN]".into(),
            "MAE / mean thrust [%]".into(),
            "RMSE [kN]".into(),
            "correlation".into(),
            "lag [s]".into(),
        ],
        rows: results
            .iter()
            .map(|r| {
                vec![
                    r.title.clone(),
                    format!("{:.2}", r.thrust.mae / 1e3),
                    format!(
                        "{:.1}",
                        100.0 * r.thrust.mae / r.thrust.mean_truth.abs().max(1.0)
                    ),
                    format!("{:.2}", r.thrust.rmse / 1e3),
                    f3(r.thrust.correlation),
                    format!("{:.2}", r.thrust.lag_s),
                ]
            })
            .collect(),
    });
    s
}

/// Table 3: the mean winds per case.
fn wind_means_section(results: &[CaseResult]) -> Section {
    let mut s = Section::new("Table 3: mean wind speeds");
    s.tables.push(Table {
        headers: vec![
            "case".into(),
            "estimated [m/s]".into(),
            "hub height [m/s]".into(),
            "rotor plane [m/s]".into(),
            "rotor-averaged [m/s]".into(),
        ],
        rows: results
            .iter()
            .map(|r| {
                vec![
                    r.title.clone(),
                    f3(r.wind_vs_hub.mean_estimate),
                    f3(r.wind_vs_hub.mean_truth),
                    f3(r.mean_rotor_plane_m_s),
                    f3(r.wind_vs_rotor_avg.mean_truth),
                ]
            })
            .collect(),
    });
    s
}

/// Table 4: the inverters on the true thrust, per case.
fn inverters_section(results: &[CaseResult]) -> Section {
    let mut s = Section::new("Table 4: the second stage alone (true thrust, rotor speed, pitch)");
    s.paragraphs.push(
        "Errors against the hub-height wind, as in the paper, and against the rotor-averaged wind."
            .into(),
    );
    let mut rows = Vec::new();
    for r in results {
        for (h, a) in r.inverters_vs_hub.iter().zip(&r.inverters_vs_rotor_avg) {
            rows.push(vec![
                r.title.clone(),
                h.name.clone(),
                format!("{:.4}", h.mse_m2_s2),
                f3(h.mae_m_s),
                format!("{:.4}", a.mse_m2_s2),
                f3(a.mae_m_s),
            ]);
        }
    }
    s.tables.push(Table {
        headers: vec![
            "case".into(),
            "inverter".into(),
            "MSE vs hub [m²/s²]".into(),
            "MAE vs hub [m/s]".into(),
            "MSE vs rotor-avg [m²/s²]".into(),
            "MAE vs rotor-avg [m/s]".into(),
        ],
        rows,
    });
    s
}

/// The wind estimate against the rotor-averaged wind, per case.
fn wind_section(results: &[CaseResult]) -> Section {
    let mut s = Section::new("Wind estimate against the rotor-averaged wind");
    s.tables.push(Table {
        headers: vec![
            "case".into(),
            "RMSE [m/s]".into(),
            "bias [m/s]".into(),
            "correlation".into(),
            "lag [s]".into(),
            "valid [%]".into(),
        ],
        rows: results
            .iter()
            .map(|r| {
                let m = &r.wind_vs_rotor_avg;
                vec![
                    r.title.clone(),
                    f3(m.rmse),
                    f3(m.bias),
                    f3(m.correlation),
                    format!("{:.2}", m.lag_s),
                    format!("{:.1}", 100.0 * r.valid_fraction),
                ]
            })
            .collect(),
    });
    s
}

/// One case's figures (those written).
fn case_section(r: &CaseResult, dir: &Path) -> Section {
    let mut s = Section::new(r.title.clone());
    let mut add = |file: String, caption: String| {
        if dir.join("figures").join(&file).exists() {
            s.figures.push(Figure {
                path: Path::new("figures").join(file),
                caption,
            });
        }
    };
    add(
        format!("{}_time_series.png", r.name),
        "Thrust and wind: estimates against the simulation (paper Figures 4, 7, 8).".into(),
    );
    add(
        format!("{}_wind_zoom.png", r.name),
        "The first 100 s of the wind.".into(),
    );
    add(format!("{}_correlation_map.png", r.name), "Correlation coefficient between the estimated wind and the wind at each point of the field; the circle is the rotor disc (paper Figure 9).".into());
    add(
        format!("{}_spectra.png", r.name),
        "Spectra of the estimated, rotor-averaged and hub-height wind (paper Figure 10).".into(),
    );
    s
}
