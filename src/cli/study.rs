//! `towerwse study`: the estimate in the controller's loop (see [`crate::study`]).

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::aero::turbine::Turbine;
use crate::calibration::Calibration;
use crate::report::{
    line_plot, stacked_plots, Figure, PlotSpec, Report, Section, Series, SeriesStyle, Table,
};
use crate::study::{
    discon_input_with_we_mode, steady_pitch_curve, Case, Run, RunMetrics, Study, StudySettings,
    Variant,
};
use crate::wind::IecTurbulenceClass;

/// Arguments of `study`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The DISCON controller library (e.g. ROSCO's libdiscon.so).
    #[arg(long)]
    controller: PathBuf,
    /// Its input file (ROSCO's DISCON.IN); copies with WE_Mode 2 and 0 go to --out-dir.
    #[arg(long)]
    controller_input: PathBuf,
    /// The towerwse calibration of the estimator (from `towerwse calibrate`; default: the
    /// shipped default calibration of `--turbine`, `calibrations/<turbine>.json`).
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Built-in turbine name or turbine file.
    #[arg(long, default_value = "nrel-5mw")]
    turbine: String,
    /// Mean wind speeds of the cases [m/s].
    #[arg(long, value_delimiter = ',', default_value = "8,11,14,18")]
    wind_speeds: Vec<f64>,
    /// Number of turbulence seeds per wind speed (seeds 1..=N).
    #[arg(long, default_value_t = 2)]
    seeds: u64,
    /// Simulated time per run [s].
    #[arg(long, default_value_t = 360.0)]
    duration: f64,
    /// Start-up left out of the metrics [s].
    #[arg(long, default_value_t = 60.0)]
    skip_start: f64,
    /// Simulator time step [s].
    #[arg(long, default_value_t = 0.0125)]
    dt: f64,
    /// IEC turbulence class (A, B, C).
    #[arg(long, default_value = "B")]
    iec_class: String,
    /// Grid points per side of the turbulent fields.
    #[arg(long, default_value_t = 11)]
    grid: usize,
    /// Gain of the pitch feed-forward of variant (d).
    #[arg(long, default_value_t = 1.0)]
    feed_forward_gain: f64,
    /// Output folder (report.html, report.md, metrics.csv, figures).
    #[arg(long, default_value = "study")]
    out_dir: PathBuf,
}

const METRICS: [(&str, &str); 8] = [
    ("rotor speed std", "rpm"),
    ("max overspeed", "%"),
    ("pitch travel", "deg/s"),
    ("power mean", "kW"),
    ("power std", "kW"),
    ("tower-base DEL (m=4)", "kN m"),
    ("blade-root DEL (m=10)", "kN m"),
    ("estimate RMSE", "m/s"),
];

fn values(m: &RunMetrics) -> [f64; 8] {
    [
        m.rotor_speed_std_rpm,
        m.max_overspeed_pct,
        m.pitch_travel_deg_s,
        m.power_mean_kw,
        m.power_std_kw,
        m.tower_del_knm,
        m.blade_del_knm,
        m.estimate_rmse_m_s,
    ]
}

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
    }
}

/// Run `study`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let turbine = super::load_turbine(&a.turbine)?;
    let calibration = match &a.calibration {
        Some(p) => Calibration::load(p)?,
        None => crate::defaults::calibration(&a.turbine)?,
    };
    let class = match a.iec_class.to_ascii_uppercase().as_str() {
        "A" => IecTurbulenceClass::A,
        "B" => IecTurbulenceClass::B,
        "C" => IecTurbulenceClass::C,
        other => return Err(format!("--iec-class {other}: expected A, B or C").into()),
    };
    if a.duration.is_nan() || a.duration <= a.skip_start + 10.0 || a.dt <= 0.0 || a.seeds == 0 {
        return Err(format!(
            "--duration {} must exceed --skip-start {} by at least 10 s, --dt {} be positive and --seeds {} at least 1",
            a.duration, a.skip_start, a.dt, a.seeds
        )
        .into());
    }
    if !a.controller.is_file() {
        return Err(format!(
            "controller library {}: no such file",
            a.controller.display()
        )
        .into());
    }
    std::fs::create_dir_all(&a.out_dir)?;
    let log_dir = a.out_dir.join("controller-logs");
    std::fs::create_dir_all(&log_dir)?;
    let input_own = discon_input_with_we_mode(&a.controller_input, &a.out_dir, "DISCON_WE2.IN", 2)?;
    let input_fed = discon_input_with_we_mode(&a.controller_input, &a.out_dir, "DISCON_WE0.IN", 0)?;
    let mut cases = Vec::new();
    for &v in &a.wind_speeds {
        for seed in 1..=a.seeds {
            cases.push(Case { wind_m_s: v, seed });
        }
    }
    let study = Study {
        turbine: &turbine,
        library: &a.controller,
        input_own,
        input_fed,
        calibration: &calibration,
        log_dir,
        settings: StudySettings {
            cases: cases.clone(),
            duration_s: a.duration,
            skip_s: a.skip_start,
            dt_s: a.dt,
            class,
            grid: a.grid,
            feed_forward_gain: a.feed_forward_gain,
        },
        pitch_curve: steady_pitch_curve(&turbine)?,
    };
    let bar = indicatif::ProgressBar::new((cases.len() * Variant::ALL.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("  study {bar:40} {pos}/{len} runs {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut runs: Vec<Run> = Vec::new();
    for case in &cases {
        bar.set_message(format!("{}: turbulence", case.name()));
        let wind = study.wind(case)?;
        for v in Variant::ALL {
            bar.set_message(format!("{}: {}", case.name(), v.label()));
            let mut r = study.run(case, v, &wind)?;
            // Keep the time series of the first case only (figures).
            if runs.len() >= Variant::ALL.len() {
                r.samples = Vec::new();
                r.estimates_m_s = Vec::new();
            }
            runs.push(r);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    write_outputs(&a, &turbine, &runs)?;
    Ok(())
}

/// A plotted signal: title, axis label and how it is read from a sample.
type Signal = (
    &'static str,
    &'static str,
    fn(&crate::sim::plant::Sample) -> f64,
);

fn mean_over(runs: &[&Run]) -> [f64; 8] {
    let mut out = [0.0; 8];
    for (k, o) in out.iter_mut().enumerate() {
        let vals: Vec<f64> = runs.iter().map(|r| values(&r.metrics)[k]).collect();
        *o = vals.iter().sum::<f64>() / vals.len().max(1) as f64;
    }
    out
}

fn rel(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

fn write_outputs(a: &Args, turbine: &Turbine, runs: &[Run]) -> Result<(), super::CliError> {
    let dir = &a.out_dir;
    // Per-run CSV.
    let mut csv = String::from("case,wind_m_s,seed,variant");
    for (n, u) in METRICS {
        csv.push_str(&format!(",{n} [{u}]"));
    }
    csv.push('\n');
    let mut run_rows = Vec::new();
    for r in runs {
        let v = values(&r.metrics);
        csv.push_str(&format!(
            "{},{},{},{}",
            r.case.name(),
            r.case.wind_m_s,
            r.case.seed,
            r.variant.label()
        ));
        for x in v {
            csv.push_str(&format!(",{x}"));
        }
        csv.push('\n');
        let mut row = vec![r.case.name(), r.variant.label().to_string()];
        row.extend(v.iter().map(|&x| fmt(x)));
        run_rows.push(row);
    }
    std::fs::write(dir.join("metrics.csv"), csv)?;
    // Means per variant, over all cases and per wind speed.
    let by_variant: BTreeMap<Variant, Vec<&Run>> = Variant::ALL
        .iter()
        .map(|&v| (v, runs.iter().filter(|r| r.variant == v).collect()))
        .collect();
    let means: BTreeMap<Variant, [f64; 8]> = by_variant
        .iter()
        .map(|(v, rs)| (*v, mean_over(rs)))
        .collect();
    let mut headers = vec!["variant".to_string()];
    headers.extend(METRICS.iter().map(|(n, u)| format!("{n} [{u}]")));
    let mean_rows: Vec<Vec<String>> = Variant::ALL
        .iter()
        .map(|v| {
            let mut row = vec![v.label().to_string()];
            row.extend(means[v].iter().map(|&x| fmt(x)));
            row
        })
        .collect();
    // What the estimate gains or costs: (b) against (a), (d) against (c).
    let mut verdict = Vec::new();
    for (with, without, what) in [
        (
            Variant::LibraryTowerwseEstimate,
            Variant::LibraryOwnEstimator,
            "ROSCO fed the towerwse estimate (b) against ROSCO with its own EKF (a)",
        ),
        (
            Variant::BuiltinFeedForward,
            Variant::Builtin,
            "The built-in controller with the estimate as pitch feed-forward (d) against without (c)",
        ),
    ] {
        let (w, o) = (means[&with], means[&without]);
        verdict.push(format!(
            "{what}, mean over {} runs: rotor speed std {:+.1} % ({} → {} rpm), largest overspeed {} → {} %, pitch travel {:+.1} %, power mean {:+.2} % ({} → {} kW), power std {:+.1} %, tower-base DEL {:+.1} % ({} → {} kN m), blade-root DEL {:+.1} %.",
            by_variant[&with].len(),
            rel(w[0], o[0]),
            fmt(o[0]),
            fmt(w[0]),
            fmt(o[1]),
            fmt(w[1]),
            rel(w[2], o[2]),
            rel(w[3], o[3]),
            fmt(o[3]),
            fmt(w[3]),
            rel(w[4], o[4]),
            rel(w[5], o[5]),
            fmt(o[5]),
            fmt(w[5]),
            rel(w[6], o[6]),
        ));
    }
    for v in &verdict {
        println!("{v}");
    }
    let mut report = Report {
        title: format!("The estimate in the controller's loop: {}", turbine.name),
        sections: Vec::new(),
    };
    let mut s = Section::new("Summary");
    s.paragraphs.push(format!(
        "{} cases (mean winds {:?} m/s, {} seeds each, IEC class {}, {} s simulated, the first {} s left out), each run four ways. Controller library {}. Estimator calibration {}.",
        runs.len() / Variant::ALL.len(),
        a.wind_speeds,
        a.seeds,
        a.iec_class,
        a.duration,
        a.skip_start,
        a.controller.display(),
        a.calibration.as_ref().map_or_else(
            || format!("the shipped default of {}", a.turbine),
            |p| p.display().to_string()
        )
    ));
    s.paragraphs.extend(verdict);
    s.tables.push(Table {
        headers: headers.clone(),
        rows: mean_rows,
    });
    report.sections.push(s);
    // Metric against wind speed, one line per variant.
    let mut figs = Section::new("Metrics against wind speed");
    for (k, (name, unit)) in METRICS.iter().enumerate() {
        let mut series = Vec::new();
        for (i, v) in Variant::ALL.iter().enumerate() {
            let mut per_v: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
            for r in &by_variant[v] {
                per_v
                    .entry((r.case.wind_m_s * 100.0).round() as i64)
                    .or_default()
                    .push(values(&r.metrics)[k]);
            }
            let x: Vec<f64> = per_v.keys().map(|&w| w as f64 / 100.0).collect();
            let y: Vec<f64> = per_v
                .values()
                .map(|vs| vs.iter().sum::<f64>() / vs.len() as f64)
                .collect();
            if y.iter().any(|v| v.is_finite()) {
                series.push(
                    Series::new(v.label(), x, y)
                        .with_style(SeriesStyle::LineMarkers)
                        .with_colour(i + 1),
                );
            }
        }
        if series.is_empty() {
            continue;
        }
        let file = format!("metric_{k}.png");
        let spec = PlotSpec::new(
            format!("{name} (mean over seeds)"),
            "Mean wind speed [m/s]",
            format!("{name} [{unit}]"),
        );
        line_plot(&dir.join(&file), &spec, &series)?;
        figs.figures.push(Figure {
            path: file.into(),
            caption: format!("{name} [{unit}] against the mean wind, per variant."),
        });
    }
    report.sections.push(figs);
    // Time series of the first case.
    let first: Vec<&Run> = runs.iter().filter(|r| !r.samples.is_empty()).collect();
    if let Some(r0) = first.first() {
        let t0 = a.skip_start;
        let t1 = (t0 + 120.0).min(a.duration);
        let mut panels = Vec::new();
        let rpm = 60.0 / (2.0 * std::f64::consts::PI);
        let sig: [Signal; 4] = [
            ("Rotor speed", "Rotor speed [rpm]", |s| s.rotor_speed_rad_s),
            ("Blade pitch", "Pitch [deg]", |s| s.pitch_rad.to_degrees()),
            ("Electrical power", "Power [kW]", |s| {
                s.generator_power_w / 1e3
            }),
            ("Tower-base fore-aft moment", "Moment [MN m]", |s| {
                s.tower_base_moment_n_m / 1e6
            }),
        ];
        for (title, ylabel, f) in sig {
            let series: Vec<Series> = first
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let (x, y): (Vec<f64>, Vec<f64>) = r
                        .samples
                        .iter()
                        .filter(|s| s.time_s >= t0 && s.time_s <= t1)
                        .step_by(4)
                        .map(|s| {
                            let v = f(s);
                            (s.time_s, if title == "Rotor speed" { v * rpm } else { v })
                        })
                        .unzip();
                    Series::new(r.variant.label(), x, y).with_colour(i + 1)
                })
                .collect();
            let mut spec = PlotSpec::new(title, "Time [s]", ylabel);
            spec.height = 260;
            panels.push((spec, series));
        }
        // The wind and the estimates fed.
        let mut wind_series = vec![{
            let (x, y): (Vec<f64>, Vec<f64>) = r0
                .samples
                .iter()
                .filter(|s| s.time_s >= t0 && s.time_s <= t1)
                .step_by(4)
                .map(|s| (s.time_s, s.rotor_avg_wind_m_s))
                .unzip();
            Series::new("rotor-averaged wind", x, y).with_colour(0)
        }];
        for (i, r) in first.iter().enumerate() {
            if r.estimates_m_s.len() == r.samples.len() {
                let (x, y): (Vec<f64>, Vec<f64>) = r
                    .samples
                    .iter()
                    .zip(&r.estimates_m_s)
                    .filter(|(s, _)| s.time_s >= t0 && s.time_s <= t1)
                    .step_by(4)
                    .map(|(s, e)| (s.time_s, *e))
                    .unzip();
                wind_series.push(
                    Series::new(format!("estimate fed in {}", r.variant.label()), x, y)
                        .with_colour(i + 1),
                );
            }
        }
        let mut spec = PlotSpec::new("Wind and the towerwse estimate", "Time [s]", "Wind [m/s]");
        spec.height = 260;
        panels.insert(0, (spec, wind_series));
        let file = format!("{}_timeseries.png", r0.case.name());
        stacked_plots(
            &dir.join(&file),
            &format!("{}: the four variants", r0.case.name()),
            &panels,
        )?;
        let mut ts = Section::new(format!("Time series, {}", r0.case.name()));
        ts.figures.push(Figure {
            path: file.into(),
            caption: format!("{}, {t0:.0}–{t1:.0} s.", r0.case.name()),
        });
        report.sections.push(ts);
    }
    let mut all = Section::new("All runs");
    let mut h = vec!["case".to_string()];
    h.extend(headers);
    all.tables.push(Table {
        headers: h,
        rows: run_rows,
    });
    report.sections.push(all);
    report.write_html(&dir.join("report.html"))?;
    report.write_markdown(&dir.join("report.md"))?;
    println!("wrote {}", dir.join("report.html").display());
    Ok(())
}
