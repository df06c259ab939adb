//! `towerwse validate-sim`: the built-in simulator against OpenFAST runs on the same
//! TurbSim wind; tables, time-series overlays, tower spectra and operating points.

use crate::io::{FullField, Record};
use crate::report::{
    line_plot, stacked_plots, Figure, PlotSpec, Report, Section, Series, SeriesStyle, Table,
};
use crate::sim::discon::{Discon, DisconParameters};
use crate::sim::validate::{
    channel_si, steady_curve, validate_case, validate_case_with, BinnedPoint, CaseValidation,
    ValidateOptions, CHANNELS, TABLE_HEADERS,
};
use crate::sim::Actuators;
use std::path::{Path, PathBuf};

/// Arguments of `validate-sim`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in turbine name (`windpact-1.5mw`, `nrel-5mw`) or a turbine file.
    #[arg(long)]
    turbine: String,
    /// OpenFAST output (.outb/.out/.csv) of a run; repeat for several, paired in order with
    /// --wind-file.
    #[arg(long, required = true)]
    openfast: Vec<PathBuf>,
    /// The TurbSim full field (.bts, or .wnd with its .sum) that OpenFAST run used.
    #[arg(long, required = true)]
    wind_file: Vec<PathBuf>,
    /// Start-up transient left out of every statistic [s].
    #[arg(long, default_value_t = 60.0)]
    skip_start: f64,
    /// Simulated time (default: as long as the OpenFAST record) [s].
    #[arg(long)]
    duration: Option<f64>,
    /// Start of the 100 s time-series window plotted (default: the skipped start) [s].
    #[arg(long)]
    plot_start: Option<f64>,
    /// A Bladed-style controller library (e.g. ROSCO's libdiscon.so, as the OpenFAST runs
    /// used) in place of the built-in controller.
    #[arg(long, requires = "controller_input")]
    controller: Option<PathBuf>,
    /// The controller's input file (e.g. the runs' DISCON.IN).
    #[arg(long, requires = "controller")]
    controller_input: Option<PathBuf>,
    /// Output folder (tables, figures, report.md).
    #[arg(long, default_value = "validate-sim")]
    out_dir: PathBuf,
}

fn stem(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| "case".into())
        .split('.')
        .next()
        .unwrap_or("case")
        .to_string()
}

/// Run `validate-sim`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    if a.openfast.len() != a.wind_file.len() {
        return Err(format!(
            "{} --openfast runs but {} --wind-file fields: give one wind file per run, in the same order",
            a.openfast.len(),
            a.wind_file.len()
        )
        .into());
    }
    let turbine = super::load_turbine(&a.turbine)?;
    std::fs::create_dir_all(&a.out_dir)?;
    let mut opts = ValidateOptions::for_turbine(&turbine);
    opts.duration_s = a.duration;
    opts.compare.skip_start_s = a.skip_start;
    opts.bins.skip_start_s = a.skip_start;
    let mut report = Report {
        title: format!("Simulator against OpenFAST: {}", turbine.name),
        sections: Vec::new(),
    };
    let mut cases = Vec::new();
    for (of_path, wind_path) in a.openfast.iter().zip(&a.wind_file) {
        let name = stem(of_path);
        eprintln!("  - {name}: reading {}", of_path.display());
        let openfast = Record::read(of_path)?;
        let wind = FullField::read(wind_path)?;
        eprintln!("  - {name}: simulating on {}", wind_path.display());
        let case = match (&a.controller, &a.controller_input) {
            (Some(lib), Some(input)) => {
                let dt = openfast.dt()?;
                let mut discon = Discon::load(
                    lib,
                    input,
                    &a.out_dir.join(format!("{name}.SrvD")),
                    DisconParameters::for_turbine(&turbine, dt),
                )?;
                validate_case_with(
                    &turbine,
                    &openfast,
                    &wind,
                    &opts,
                    &mut discon,
                    &Actuators::direct(),
                )?
            }
            _ => validate_case(&turbine, &openfast, &wind, &opts)?,
        };
        let c = &case.comparison;
        println!(
            "\n## {name} ({:.0}–{:.0} s, {} samples)\n\n{}",
            c.window_s.0,
            c.window_s.1,
            c.samples,
            c.markdown_table()
        );
        std::fs::write(
            a.out_dir.join(format!("{name}_table.md")),
            c.markdown_table(),
        )?;
        std::fs::write(a.out_dir.join(format!("{name}_table.csv")), c.csv_table())?;
        let mut section = Section::new(format!("{name}: {}", of_path.display()));
        section.paragraphs.push(format!(
            "Wind {}; compared on {:.1}–{:.1} s ({} samples). Tower FA peak of TTDspFA: ours {:.4} Hz, OpenFAST {:.4} Hz.",
            wind_path.display(),
            c.window_s.0,
            c.window_s.1,
            c.samples,
            c.tower.ours_hz,
            c.tower.openfast_hz
        ));
        section.tables.push(Table {
            headers: TABLE_HEADERS.iter().map(|s| s.to_string()).collect(),
            rows: c.table_rows(),
        });
        let t_plot = a.plot_start.unwrap_or(c.window_s.0);
        let ts = format!("{name}_timeseries.png");
        time_series_plot(&a.out_dir.join(&ts), &name, &case, &openfast, t_plot)?;
        section.figures.push(Figure {
            path: ts.into(),
            caption: format!(
                "{name}: ours against OpenFAST, {t_plot:.0}–{:.0} s.",
                t_plot + 100.0
            ),
        });
        let psd = format!("{name}_ttdspfa_psd.png");
        psd_plot(&a.out_dir.join(&psd), &name, &case)?;
        section.figures.push(Figure {
            path: psd.into(),
            caption: format!("{name}: PSD of the tower-top fore-aft deflection TTDspFA."),
        });
        report.sections.push(section);
        cases.push(case);
    }

    // Operating points of all cases together.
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
        let steady = steady_curve(&turbine, &winds)?;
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
            &a.out_dir.join(file),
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
        let mut csv = String::from(
            "source,bin_m_s,blocks,wind_m_s,rotor_speed_rpm,pitch_deg,thrust_kn,tower_top_m\n",
        );
        for (src, bins) in [("openfast", &of_bins), ("ours", &our_bins)] {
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
        for o in &steady {
            csv.push_str(&format!(
                "steady,,,{:.4},{:.4},{:.4},{:.3},{:.5}\n",
                o.wind_m_s,
                o.rotor_speed_rad_s * rpm,
                o.pitch_rad.to_degrees(),
                o.thrust_n / 1e3,
                o.tower_top_m
            ));
        }
        std::fs::write(a.out_dir.join("operating_points.csv"), csv)?;
        let mut section = Section::new("Operating points");
        section.paragraphs.push(
            "OpenFAST and our records cut into 10 s blocks, binned by the block mean of RtVAvgxh (1 m/s bins), against our steady operating points.".into(),
        );
        section.figures.push(Figure {
            path: file.into(),
            caption: "Rotor speed, pitch, thrust and tower-top deflection against wind speed."
                .into(),
        });
        report.sections.push(section);
    }
    let md = a.out_dir.join("report.md");
    report.write_markdown(&md)?;
    println!("\nwrote {}", md.display());
    Ok(())
}

/// Six stacked panels, ours against OpenFAST's, over `[t0, t0 + 100 s]`.
fn time_series_plot(
    path: &Path,
    name: &str,
    case: &CaseValidation,
    openfast: &Record,
    t0: f64,
) -> Result<(), super::CliError> {
    let t1 = t0 + 100.0;
    let window = |r: &Record, spec| -> Result<(Vec<f64>, Vec<f64>), super::CliError> {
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
            return Err(format!("{name}: nothing to plot in {t0}–{t1} s").into());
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
fn psd_plot(path: &Path, name: &str, case: &CaseValidation) -> Result<(), super::CliError> {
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
