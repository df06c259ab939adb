//! Writes one example of each figure kind and a report that shows them, to look at.
//!
//! `cargo run --example report_gallery -- <out-dir>` (default `examples-out`). The data are
//! made up here (sums of sines, analytic spectra); only the look of the figures matters.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use towerwse::report::{
    heatmap, line_plot, stacked_plots, Colormap, Figure, HeatmapSpec, PlotSpec, Report,
    ReportError, Section, Series, SeriesStyle, Table,
};

fn main() -> Result<(), ReportError> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or("examples-out".into()));
    std::fs::create_dir_all(&out).map_err(|source| ReportError::Io {
        path: out.clone(),
        source,
    })?;
    let p = |name: &str| out.join(name);

    // Wind: mean 12 m/s plus a few sines; estimate: delayed, smoothed, noisy.
    let dt = 0.05;
    let t: Vec<f64> = (0..12_000).map(|k| k as f64 * dt).collect();
    let wind = |t: f64| {
        12.0 + 1.2 * (2.0 * PI * 0.011 * t).sin()
            + 0.7 * (2.0 * PI * 0.037 * t + 1.0).sin()
            + 0.35 * (2.0 * PI * 0.13 * t + 2.0).sin()
            + 0.15 * (2.0 * PI * 0.41 * t).sin()
    };
    let truth: Vec<f64> = t.iter().map(|&t| wind(t)).collect();
    let est: Vec<f64> = t
        .iter()
        .map(|&t| wind(t - 1.5) - 0.05 + 0.08 * (2.0 * PI * 1.7 * t).sin())
        .collect();
    let spec = PlotSpec::new("Rotor-effective wind speed", "Time [s]", "Wind speed [m/s]");
    line_plot(
        &p("timeseries.png"),
        &spec,
        &[
            Series::new("truth (OpenFAST)", t.clone(), truth.clone()).with_colour(0),
            Series::new("estimate (KF-RLS)", t.clone(), est.clone()),
        ],
    )?;
    line_plot(
        &p("timeseries.svg"),
        &spec,
        &[
            Series::new("truth (OpenFAST)", t.clone(), truth.clone()).with_colour(0),
            Series::new("estimate (KF-RLS)", t.clone(), est.clone()),
        ],
    )?;

    // Stacked: thrust above wind, like the paper's Figure 4.
    let thrust = |v: f64| 0.5 * 1.225 * PI * 63.0f64.powi(2) * 0.75 * v * v / 1e3 * 0.6;
    let mut top = PlotSpec::new("Rotor thrust", "Time [s]", "Thrust [kN]");
    top.height = 340;
    let mut bottom = PlotSpec::new("Rotor-effective wind speed", "Time [s]", "Wind speed [m/s]");
    bottom.height = 340;
    stacked_plots(
        &p("stacked.png"),
        "Estimation from tower-top fore-aft deflection",
        &[
            (
                top,
                vec![
                    Series::new(
                        "truth",
                        t.clone(),
                        truth.iter().map(|&v| thrust(v)).collect(),
                    )
                    .with_colour(0),
                    Series::new(
                        "estimate",
                        t.clone(),
                        est.iter().map(|&v| thrust(v)).collect(),
                    ),
                ],
            ),
            (
                bottom,
                vec![
                    Series::new("truth", t.clone(), truth.clone()).with_colour(0),
                    Series::new("estimate", t.clone(), est.clone()),
                ],
            ),
        ],
    )?;

    // Log-log spectra: Kaimal-like wind spectrum, estimate rolling off, 3P peak.
    let f: Vec<f64> = (0..2000).map(|k| k as f64 * 0.0025).collect();
    let kaimal = |f: f64| {
        4.0 * 1.2f64.powi(2) * 340.0 / 12.0 / (1.0 + 6.0 * f * 340.0 / 12.0).powf(5.0 / 3.0)
    };
    let psd_true: Vec<f64> = f.iter().map(|&f| kaimal(f)).collect();
    let psd_est: Vec<f64> = f
        .iter()
        .map(|&f| {
            kaimal(f) / (1.0 + (f / 0.15).powi(4))
                + 1e-3 * (-((f - 0.6) / 0.01).powi(2)).exp()
                + 2e-6
        })
        .collect();
    let mut sp = PlotSpec::new(
        "Power spectral density",
        "Frequency [Hz]",
        "PSD [(m/s)²/Hz]",
    );
    sp.log_x = true;
    sp.log_y = true;
    line_plot(
        &p("spectrum.png"),
        &sp,
        &[
            Series::new("truth", f.clone(), psd_true).with_colour(0),
            Series::new("estimate", f.clone(), psd_est),
        ],
    )?;

    // Semilog singular values with markers.
    let k: Vec<f64> = (1..=30).map(f64::from).collect();
    let sv: Vec<f64> = k
        .iter()
        .map(|&k| {
            if k <= 4.0 {
                10f64.powf(1.5 - 0.5 * k)
            } else {
                10f64.powf(-1.0 - 0.18 * k)
            }
        })
        .collect();
    let mut svs = PlotSpec::new(
        "Singular values of the block-Hankel matrix",
        "Index [-]",
        "Singular value [-]",
    );
    svs.log_y = true;
    line_plot(
        &p("singular_values.png"),
        &svs,
        &[Series::new("singular values", k, sv).with_style(SeriesStyle::Markers)],
    )?;

    // Correlation over the rotor plane, rotor disc drawn, one missing cell.
    let r = 63.0;
    let grid: Vec<f64> = (0..33).map(|i| -80.0 + 5.0 * f64::from(i)).collect();
    let mut corr: Vec<Vec<f64>> = grid
        .iter()
        .map(|&z| {
            grid.iter()
                .map(|&y| {
                    let d = (y * y + z * z).sqrt() / r;
                    0.95 * (-(d - 0.7).powi(2) / 0.25).exp() - 0.15 * (d > 1.1) as u8 as f64
                })
                .collect()
        })
        .collect();
    corr[30][3] = f64::NAN;
    heatmap(
        &p("correlation.png"),
        &HeatmapSpec {
            title: "Correlation of point wind with the estimate".into(),
            x_label: "Lateral position y [m]".into(),
            y_label: "Height above hub z [m]".into(),
            colorbar_label: "Correlation coefficient [-]".into(),
            colormap: Colormap::Diverging,
            z_range: Some((-1.0, 1.0)),
            equal_aspect: true,
            ..HeatmapSpec::default()
        },
        &grid,
        &grid,
        &corr,
        &[(0.0, 0.0, r)],
    )?;

    heatmap(
        &p("correlation.svg"),
        &HeatmapSpec {
            title: "Correlation of point wind with the estimate".into(),
            x_label: "Lateral position y [m]".into(),
            y_label: "Height above hub z [m]".into(),
            colorbar_label: "Correlation coefficient [-]".into(),
            colormap: Colormap::Diverging,
            equal_aspect: true,
            ..HeatmapSpec::default()
        },
        &grid,
        &grid,
        &corr,
        &[(0.0, 0.0, r)],
    )?;

    // Inverter error over (λ, β).
    let lam: Vec<f64> = (0..61).map(|i| 2.0 + 0.2 * f64::from(i)).collect();
    let beta: Vec<f64> = (0..51).map(|j| 0.5 * f64::from(j)).collect();
    let err: Vec<Vec<f64>> = beta
        .iter()
        .map(|&b| {
            lam.iter()
                .map(|&l| {
                    let ct_slope = ((l - 7.5) / 3.0).powi(2) * 0.02 + 0.002 * b;
                    if l > 11.0 && b > 18.0 {
                        f64::NAN
                    } else {
                        ct_slope.min(0.5)
                    }
                })
                .collect()
        })
        .collect();
    heatmap(
        &p("inverter_error.png"),
        &HeatmapSpec {
            title: "Inverter wind-speed error".into(),
            x_label: "Tip-speed ratio λ [-]".into(),
            y_label: "Blade pitch β [deg]".into(),
            colorbar_label: "|Error| [m/s]".into(),
            ..HeatmapSpec::default()
        },
        &lam,
        &beta,
        &err,
        &[],
    )?;

    let mut modes = Section::new("Identified tower model");
    modes.paragraphs.push(
        "Subspace identification from 600 s of tower-top deflection; model order chosen at the \
         gap in the singular values (order < 8 keeps 99.9 % of the energy)."
            .into(),
    );
    modes.tables.push(Table {
        headers: vec![
            "Mode".into(),
            "Frequency [Hz]".into(),
            "Damping ratio [%]".into(),
        ],
        rows: vec![
            vec!["1st fore-aft".into(), "0.324".into(), "1.8".into()],
            vec!["2nd fore-aft".into(), "2.91".into(), "0.9".into()],
        ],
    });
    modes.figures.push(Figure {
        path: "singular_values.png".into(),
        caption: "Singular values: the gap after index 4 gives the model order.".into(),
    });
    let mut wind_s = Section::new("Wind-speed estimate");
    for (file, cap) in [
        ("timeseries.png", "Estimate vs truth."),
        ("stacked.png", "Thrust and wind speed, estimate vs truth."),
        ("spectrum.png", "Spectra of estimate and truth."),
        (
            "correlation.png",
            "Correlation over the rotor plane; the circle is the rotor disc (R = 63 m).",
        ),
        (
            "inverter_error.png",
            "Inverter error over (λ, β); grey: outside the table.",
        ),
    ] {
        wind_s.figures.push(Figure {
            path: file.into(),
            caption: cap.into(),
        });
    }
    let report = Report {
        title: "towerwse calibration report <example>".into(),
        sections: vec![modes, wind_s],
    };
    report.write_html(&p("report.html"))?;
    report.write_markdown(&p("report.md"))?;
    println!("wrote figures and report to {}", Path::new(&out).display());
    Ok(())
}
