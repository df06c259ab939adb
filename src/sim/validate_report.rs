//! The report of the simulator's validation against OpenFAST (`towerwse validate-sim`):
//! per case its tables (Markdown, CSV), the time-series overlay and the tower spectra;
//! for all cases together the binned operating points against the steady curve.

use std::path::{Path, PathBuf};

use super::validate::{
    channel_si, steady_curve, BinnedPoint, CaseValidation, ValidateError, CHANNELS, TABLE_HEADERS,
};
use crate::aero::error::AeroError;
use crate::aero::turbine::Turbine;
use crate::io::Record;
use crate::report::{
    line_plot, stacked_plots, Figure, PlotSpec, ReportError, Section, Series, SeriesStyle, Table,
};

/// Why the validation report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ValidateReportError {
    /// Writing a table.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A figure.
    #[error(transparent)]
    Figure(#[from] ReportError),
    /// A channel of a record.
    #[error(transparent)]
    Channel(#[from] ValidateError),
    /// The steady operating points.
    #[error("steady operating points: {0}")]
    Steady(#[from] AeroError),
    /// The time-series window holds no sample.
    #[error("{case}: nothing to plot in {t0_s}–{t1_s} s")]
    NothingToPlot {
        /// The case.
        case: String,
        /// Window start [s].
        t0_s: f64,
        /// Window end [s].
        t1_s: f64,
    },
}

fn write(path: &Path, text: String) -> Result<(), ValidateReportError> {
    std::fs::write(path, text).map_err(|source| ValidateReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A case: its name, the OpenFAST run and the wind it ran on, and the comparison.
pub struct Case<'a> {
    /// The case's name (the run's file stem).
    pub name: &'a str,
    /// The OpenFAST output file.
    pub openfast_path: &'a Path,
    /// The wind file.
    pub wind_path: &'a Path,
    /// The OpenFAST record.
    pub openfast: &'a Record,
    /// Ours against it.
    pub validation: &'a CaseValidation,
}

/// Write a case's tables (`<name>_table.md`, `.csv`) and figures (time series from
/// `plot_start` [s], default the compared window's start, and the TTDspFA spectra) into
/// `out_dir`; its report section.
pub fn case_section(
    c: &Case<'_>,
    plot_start: Option<f64>,
    out_dir: &Path,
) -> Result<Section, ValidateReportError> {
    let name = c.name;
    let cmp = &c.validation.comparison;
    write(
        &out_dir.join(format!("{name}_table.md")),
        cmp.markdown_table(),
    )?;
    write(&out_dir.join(format!("{name}_table.csv")), cmp.csv_table())?;
    let mut section = Section::new(format!("{name}: {}", c.openfast_path.display()));
    section.paragraphs.push(format!(
        "Wind {}; compared on {:.1}–{:.1} s ({} samples). Tower FA peak of TTDspFA: ours {:.4} Hz, OpenFAST {:.4} Hz.",
        c.wind_path.display(),
        cmp.window_s.0,
        cmp.window_s.1,
        cmp.samples,
        cmp.tower.ours_hz,
        cmp.tower.openfast_hz
    ));
    section.tables.push(Table {
        headers: TABLE_HEADERS.iter().map(|s| s.to_string()).collect(),
        rows: cmp.table_rows(),
    });
    let t_plot = plot_start.unwrap_or(cmp.window_s.0);
    let ts = format!("{name}_timeseries.png");
    time_series_plot(&out_dir.join(&ts), name, c.validation, c.openfast, t_plot)?;
    section.figures.push(Figure {
        path: ts.into(),
        caption: format!(
            "{name}: ours against OpenFAST, {t_plot:.0}–{:.0} s.",
            t_plot + 100.0
        ),
    });
    let psd = format!("{name}_ttdspfa_psd.png");
    psd_plot(&out_dir.join(&psd), name, c.validation)?;
    section.figures.push(Figure {
        path: psd.into(),
        caption: format!("{name}: PSD of the tower-top fore-aft deflection TTDspFA."),
    });
    Ok(section)
}

/// The binned operating points of all `cases` together against `turbine`'s steady curve:
/// `operating_points.png` and `.csv` in `out_dir`, and the report section (`None` if no
/// bin holds a block).
pub fn operating_points_section(
    turbine: &Turbine,
    cases: &[CaseValidation],
    out_dir: &Path,
) -> Result<Option<Section>, ValidateReportError> {
    let pooled = |f: &dyn Fn(&CaseValidation) -> &Vec<BinnedPoint>| -> Vec<BinnedPoint> {
        let mut v: Vec<BinnedPoint> = cases.iter().flat_map(|c| f(c).iter().copied()).collect();
        v.sort_by(|a, b| a.wind_m_s.total_cmp(&b.wind_m_s));
        v
    };
    let of_bins = pooled(&|c| &c.openfast_bins);
    let our_bins = pooled(&|c| &c.ours_bins);
    let (lo, hi) = of_bins
        .iter()
        .chain(&our_bins)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
            (lo.min(b.bin_m_s), hi.max(b.bin_m_s))
        });
    if lo.is_finite() {
        let winds: Vec<f64> = (0..=((hi - lo + 1.0) / 0.25).round() as usize)
            .map(|k| lo - 0.5 + 0.25 * k as f64)
            .filter(|&v| v > 0.5)
            .collect();
        let steady = steady_curve(turbine, &winds)?;
        let file = "operating_points.png";
        let panel = |title: &str, ylabel: &str, get: &dyn Fn(&BinnedPoint) -> f64, st: Vec<f64>| {
            let xs = |b: &[BinnedPoint]| b.iter().map(|p| p.wind_m_s).collect::<Vec<_>>();
            let ys = |b: &[BinnedPoint]| b.iter().map(get).collect::<Vec<_>>();
            let mut spec = PlotSpec::new(title, "Rotor-averaged wind RtVAvgxh [m/s]", ylabel);
            spec.height = 320;
            (
                spec,
                vec![
                    Series::new("OpenFAST, 10 s averages binned", xs(&of_bins), ys(&of_bins))
                        .with_style(SeriesStyle::Markers)
                        .with_colour(0),
                    Series::new("ours, same binning", xs(&our_bins), ys(&our_bins))
                        .with_style(SeriesStyle::Markers)
                        .with_colour(1),
                    Series::new("ours, steady operating point", winds.clone(), st).with_colour(2),
                ],
            )
        };
        let rpm = 30.0 / std::f64::consts::PI;
        stacked_plots(
            &out_dir.join(file),
            &format!("Operating points: {}", turbine.name),
            &[
                panel(
                    "Rotor speed",
                    "RotSpeed [rpm]",
                    &|p| p.rotor_speed_rad_s * rpm,
                    steady.iter().map(|o| o.rotor_speed_rad_s * rpm).collect(),
                ),
                panel(
                    "Blade pitch",
                    "BldPitch1 [deg]",
                    &|p| p.pitch_rad.to_degrees(),
                    steady.iter().map(|o| o.pitch_rad.to_degrees()).collect(),
                ),
                panel(
                    "Aerodynamic thrust",
                    "RtAeroFxh [kN]",
                    &|p| p.thrust_n / 1e3,
                    steady.iter().map(|o| o.thrust_n / 1e3).collect(),
                ),
                panel(
                    "Tower-top fore-aft deflection",
                    "TTDspFA [m]",
                    &|p| p.tower_top_m,
                    steady.iter().map(|o| o.tower_top_m).collect(),
                ),
            ],
        )?;
        write(
            &out_dir.join("operating_points.csv"),
            operating_points_csv(&of_bins, &our_bins, &steady),
        )?;
        let mut section = Section::new("Operating points");
        section.paragraphs.push(
            "OpenFAST and our records cut into 10 s blocks, binned by the block mean of RtVAvgxh (1 m/s bins), against our steady operating points.".into(),
        );
        section.figures.push(Figure {
            path: file.into(),
            caption: "Rotor speed, pitch, thrust and tower-top deflection against wind speed."
                .into(),
        });
        Ok(Some(section))
    } else {
        Ok(None)
    }
}

/// The binned points of OpenFAST and ours and our steady points, as CSV.
fn operating_points_csv(
    of_bins: &[BinnedPoint],
    our_bins: &[BinnedPoint],
    steady: &[crate::sim::steady::OperatingPoint],
) -> String {
    let rpm = 30.0 / std::f64::consts::PI;
    let mut csv = String::from(
        "source,bin_m_s,blocks,wind_m_s,rotor_speed_rpm,pitch_deg,thrust_kn,tower_top_m\n",
    );
    for (src, bins) in [("openfast", of_bins), ("ours", our_bins)] {
        for b in bins.iter() {
            csv.push_str(&format!(
                "{src},{},{},{:.4},{:.4},{:.4},{:.3},{:.5}\n",
                b.bin_m_s,
                b.blocks,
                b.wind_m_s,
                b.rotor_speed_rad_s * rpm,
                b.pitch_rad.to_degrees(),
                b.thrust_n / 1e3,
                b.tower_top_m
            ));
        }
    }
    for o in steady {
        csv.push_str(&format!(
            "steady,,,{:.4},{:.4},{:.4},{:.3},{:.5}\n",
            o.wind_m_s,
            o.rotor_speed_rad_s * rpm,
            o.pitch_rad.to_degrees(),
            o.thrust_n / 1e3,
            o.tower_top_m
        ));
    }
    csv
}

/// Six stacked panels, ours against OpenFAST's, over `[t0, t0 + 100 s]`.
fn time_series_plot(
    path: &Path,
    name: &str,
    case: &CaseValidation,
    openfast: &Record,
    t0: f64,
) -> Result<(), ValidateReportError> {
    let t1 = t0 + 100.0;
    let window = |r: &Record, spec| -> Result<(Vec<f64>, Vec<f64>), ValidateReportError> {
        let v = channel_si(r, spec, "record")?;
        Ok(r.time_s
            .iter()
            .zip(&v)
            .filter(|(t, _)| (t0..=t1).contains(*t))
            .step_by(2)
            .map(|(&t, &x)| (t, x * spec.display_factor))
            .unzip())
    };
    let mut panels = Vec::new();
    for spec in &CHANNELS {
        let (to, yo) = window(openfast, spec)?;
        let (tm, ym) = window(&case.ours, spec)?;
        if to.is_empty() || tm.is_empty() {
            return Err(ValidateReportError::NothingToPlot {
                case: name.to_string(),
                t0_s: t0,
                t1_s: t1,
            });
        }
        let mut p = PlotSpec::new(
            spec.name,
            "Time [s]",
            format!("{} [{}]", spec.name, spec.display_unit),
        );
        p.height = 260;
        panels.push((
            p,
            vec![
                Series::new("OpenFAST", to, yo).with_colour(0),
                Series::new("ours", tm, ym).with_colour(1),
            ],
        ));
    }
    stacked_plots(path, &format!("{name}: ours against OpenFAST"), &panels)?;
    Ok(())
}

/// PSD of TTDspFA, both records, log-log up to 3 Hz.
fn psd_plot(path: &Path, name: &str, case: &CaseValidation) -> Result<(), ValidateReportError> {
    let t = &case.comparison.tower;
    let keep = |p: &[f64]| -> (Vec<f64>, Vec<f64>) {
        t.frequency_hz
            .iter()
            .zip(p)
            .filter(|(&f, _)| f > 0.0 && f <= 3.0)
            .map(|(&f, &v)| (f, v))
            .unzip()
    };
    let (fo, po) = keep(&t.openfast_psd);
    let (fm, pm) = keep(&t.ours_psd);
    let mut spec = PlotSpec::new(
        format!(
            "{name}: TTDspFA PSD (peak ours {:.3} Hz, OpenFAST {:.3} Hz)",
            t.ours_hz, t.openfast_hz
        ),
        "Frequency [Hz]",
        "PSD [m²/Hz]",
    );
    spec.log_x = true;
    spec.log_y = true;
    line_plot(
        path,
        &spec,
        &[
            Series::new("OpenFAST", fo, po).with_colour(0),
            Series::new("ours", fm, pm).with_colour(1),
        ],
    )?;
    Ok(())
}
