//! The study's report (HTML and Markdown): every variant against its baseline
//! ([`super::variant::Variant::baseline`]), means over all runs, lifetime-weighted DELs,
//! metrics against the mean wind, the time series of the first case, and every run.

use std::collections::BTreeMap;
use std::path::Path;

use super::campaign::{metric_values, RunResult, METRIC_COLUMNS};
use super::metrics::{lifetime_del, WindClass};
use super::variant::Variant;
use super::{Case, StudyError};
use crate::report::{
    line_plot, stacked_plots, Figure, PlotSpec, Report, Section, Series, SeriesStyle, Table,
};

/// What the report says about the campaign besides its results.
#[derive(Debug, Clone)]
pub struct ReportContext {
    /// The turbine's name.
    pub turbine: String,
    /// One paragraph on the cases, settings and files used.
    pub summary: String,
    /// The IEC wind class of the lifetime weighting.
    pub wind_class: WindClass,
    /// Start-up left out [s].
    pub skip_s: f64,
    /// Simulated time per run [s].
    pub duration_s: f64,
}

/// Means of each metric of `variant` over its runs.
pub fn means(results: &[RunResult], variant: Variant) -> [f64; 8] {
    let rs: Vec<&RunResult> = results.iter().filter(|r| r.variant == variant).collect();
    let mut out = [0.0; 8];
    for (k, o) in out.iter_mut().enumerate() {
        *o = rs.iter().map(|r| metric_values(&r.metrics)[k]).sum::<f64>() / rs.len().max(1) as f64;
    }
    out
}

/// Lifetime-weighted tower (m = 4) and blade (m = 10) DELs of `variant` [kN m].
pub fn lifetime_dels(results: &[RunResult], variant: Variant, class: WindClass) -> (f64, f64) {
    let rs: Vec<&RunResult> = results.iter().filter(|r| r.variant == variant).collect();
    let t: Vec<(f64, f64)> = rs
        .iter()
        .map(|r| (r.case.wind_m_s, r.metrics.tower_del_knm))
        .collect();
    let b: Vec<(f64, f64)> = rs
        .iter()
        .map(|r| (r.case.wind_m_s, r.metrics.blade_del_knm))
        .collect();
    (lifetime_del(&t, 4.0, class), lifetime_del(&b, 10.0, class))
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

fn rel(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

/// The variants present in `results`, in [`Variant::ALL`]'s order.
pub fn variants_in(results: &[RunResult]) -> Vec<Variant> {
    Variant::ALL
        .iter()
        .copied()
        .filter(|v| results.iter().any(|r| r.variant == *v))
        .collect()
}

/// The comparison table: each variant whose baseline ran, its change against it.
pub fn comparison_table(results: &[RunResult], class: WindClass) -> Table {
    let mut rows = Vec::new();
    let present = variants_in(results);
    for &v in &present {
        let b = v.baseline();
        if b == v || !present.contains(&b) {
            continue;
        }
        let (w, o) = (means(results, v), means(results, b));
        let (lw, lo) = (
            lifetime_dels(results, v, class),
            lifetime_dels(results, b, class),
        );
        rows.push(vec![
            v.name().to_string(),
            b.name().to_string(),
            format!("{:+.1} %", rel(w[0], o[0])),
            format!("{} → {}", fmt(o[1]), fmt(w[1])),
            format!("{:+.1} %", rel(w[2], o[2])),
            format!("{:+.2} %", rel(w[3], o[3])),
            format!("{:+.1} %", rel(w[4], o[4])),
            format!("{:+.1} %", rel(w[5], o[5])),
            format!("{:+.1} %", rel(w[6], o[6])),
            format!("{:+.1} %", rel(lw.0, lo.0)),
            format!("{:+.1} %", rel(lw.1, lo.1)),
        ]);
    }
    Table {
        headers: [
            "variant",
            "against",
            "rotor speed std",
            "max overspeed [%]",
            "pitch travel",
            "power mean",
            "power std",
            "tower DEL (mean)",
            "blade DEL (mean)",
            "tower DEL (lifetime)",
            "blade DEL (lifetime)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    }
}

fn means_table(results: &[RunResult], class: WindClass) -> Table {
    let mut headers = vec!["variant".to_string()];
    headers.extend(METRIC_COLUMNS.iter().map(|(n, u)| format!("{n} [{u}]")));
    headers.push("tower DEL lifetime [kN m]".into());
    headers.push("blade DEL lifetime [kN m]".into());
    let rows = variants_in(results)
        .into_iter()
        .map(|v| {
            let mut row = vec![v.name().to_string()];
            row.extend(means(results, v).iter().map(|&x| fmt(x)));
            let (t, b) = lifetime_dels(results, v, class);
            row.push(fmt(t));
            row.push(fmt(b));
            row
        })
        .collect();
    Table { headers, rows }
}

fn metric_figures(results: &[RunResult], dir: &Path) -> Result<Section, StudyError> {
    let mut figs = Section::new("Metrics against wind speed");
    for (k, (name, unit)) in METRIC_COLUMNS.iter().enumerate() {
        let mut series = Vec::new();
        for (i, v) in variants_in(results).into_iter().enumerate() {
            let mut per_v: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
            for r in results.iter().filter(|r| r.variant == v) {
                per_v
                    .entry((r.case.wind_m_s * 100.0).round() as i64)
                    .or_default()
                    .push(metric_values(&r.metrics)[k]);
            }
            let x: Vec<f64> = per_v.keys().map(|&w| w as f64 / 100.0).collect();
            let y: Vec<f64> = per_v
                .values()
                .map(|vs| vs.iter().sum::<f64>() / vs.len() as f64)
                .collect();
            if y.iter().any(|v| v.is_finite()) {
                series.push(
                    Series::new(v.name(), x, y)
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
        line_plot(&dir.join(&file), &spec, &series).map_err(|e| report_error(dir, e))?;
        figs.figures.push(Figure {
            path: file.into(),
            caption: format!("{name} [{unit}] against the mean wind, per variant."),
        });
    }
    Ok(figs)
}

fn report_error(dir: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Campaign {
        path: dir.into(),
        why: e.to_string(),
    }
}

/// The time series of the first case, read back from its `.out` files in `series`:
/// rotor speed, pitch, power, tower-base moment and the wind with the signals fed.
fn series_section(
    series: &Path,
    case: &Case,
    variants: &[Variant],
    ctx: &ReportContext,
    dir: &Path,
) -> Result<Option<Section>, StudyError> {
    let mut records = Vec::new();
    for &v in variants {
        let path = series.join(format!("{}_{}.out", case.name(), v.name()));
        if let Ok(r) = crate::io::read_out(&path) {
            records.push((v, r));
        }
    }
    if records.is_empty() {
        return Ok(None);
    }
    let t0 = ctx.skip_s;
    let t1 = (t0 + 120.0).min(ctx.duration_s);
    let pick = |r: &crate::io::Record, name: &str| -> Option<(Vec<f64>, Vec<f64>)> {
        let c = r.channel(name)?;
        Some(
            r.time_s
                .iter()
                .zip(&c.values)
                .filter(|(t, _)| **t >= t0 && **t <= t1)
                .step_by(4)
                .map(|(t, v)| (*t, *v))
                .unzip(),
        )
    };
    let mut panels = Vec::new();
    let mut wind = Vec::new();
    if let Some((x, y)) = pick(&records[0].1, "RtVAvgxh") {
        wind.push(Series::new("rotor-averaged wind", x, y).with_colour(0));
    }
    for (i, (v, r)) in records.iter().enumerate() {
        if let Some((x, y)) = pick(r, "WSEFed") {
            wind.push(Series::new(format!("fed in {}", v.name()), x, y).with_colour(i + 1));
        }
    }
    let mut spec = PlotSpec::new("Wind and the signal fed", "Time [s]", "Wind [m/s]");
    spec.height = 260;
    panels.push((spec, wind));
    for (title, channel, ylabel) in [
        ("Rotor speed", "RotSpeed", "Rotor speed [rpm]"),
        ("Blade pitch", "BldPitch1", "Pitch [deg]"),
        ("Electrical power", "GenPwr", "Power [kW]"),
        ("Tower-base fore-aft moment", "TwrBsMyt", "Moment [kN m]"),
    ] {
        let series: Vec<Series> = records
            .iter()
            .enumerate()
            .filter_map(|(i, (v, r))| {
                pick(r, channel).map(|(x, y)| Series::new(v.name(), x, y).with_colour(i + 1))
            })
            .collect();
        let mut spec = PlotSpec::new(title, "Time [s]", ylabel);
        spec.height = 260;
        panels.push((spec, series));
    }
    let file = format!("{}_timeseries.png", case.name());
    stacked_plots(
        &dir.join(&file),
        &format!("{}: the variants", case.name()),
        &panels,
    )
    .map_err(|e| report_error(dir, e))?;
    let mut ts = Section::new(format!("Time series, {}", case.name()));
    ts.figures.push(Figure {
        path: file.into(),
        caption: format!("{}, {t0:.0}–{t1:.0} s.", case.name()),
    });
    Ok(Some(ts))
}

fn all_runs_table(results: &[RunResult]) -> Table {
    let mut headers = vec!["case".to_string(), "variant".to_string()];
    headers.extend(METRIC_COLUMNS.iter().map(|(n, u)| format!("{n} [{u}]")));
    let rows = results
        .iter()
        .map(|r| {
            let mut row = vec![r.case.name(), r.variant.name().to_string()];
            row.extend(metric_values(&r.metrics).iter().map(|&x| fmt(x)));
            row
        })
        .collect();
    Table { headers, rows }
}

/// Writes `report.html` and `report.md` into `dir`; the time series of the first of
/// `cases` are read from the `.out` files in `series` (none without).
pub fn write_report(
    dir: &Path,
    ctx: &ReportContext,
    results: &[RunResult],
    series: Option<&Path>,
    cases: &[Case],
    variants: &[Variant],
) -> Result<(), StudyError> {
    let mut report = Report {
        title: format!("The estimate in the controller's loop: {}", ctx.turbine),
        sections: Vec::new(),
    };
    let mut s = Section::new("Summary");
    s.paragraphs.push(ctx.summary.clone());
    s.paragraphs.push(format!(
        "Each variant against its baseline, means over all runs (changes of the means), and the lifetime-weighted DELs over a Rayleigh distribution at the IEC class {:?} annual mean of {} m/s.",
        ctx.wind_class,
        ctx.wind_class.mean_wind_m_s()
    ));
    s.tables.push(comparison_table(results, ctx.wind_class));
    s.tables.push(means_table(results, ctx.wind_class));
    report.sections.push(s);
    report.sections.push(metric_figures(results, dir)?);
    if let (Some(series), Some(case)) = (series, cases.first()) {
        if let Some(ts) = series_section(series, case, variants, ctx, dir)? {
            report.sections.push(ts);
        }
    }
    let mut all = Section::new("All runs");
    all.tables.push(all_runs_table(results));
    report.sections.push(all);
    report
        .write_html(&dir.join("report.html"))
        .map_err(|e| report_error(dir, e))?;
    report
        .write_markdown(&dir.join("report.md"))
        .map_err(|e| report_error(dir, e))?;
    Ok(())
}
