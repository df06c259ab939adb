//! `towerwse evaluate`: a packaged FMU scored on measured records (OpenFAST outputs),
//! through its C ABI, as a co-simulation master would run it.

use crate::evaluate::{score_fmu, FmuScore};
use crate::io::ChannelMap;
use crate::pipeline::Signals;
use crate::report::{stacked_plots, Figure, PlotSpec, Report, Section, Series, Table};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The FMU to score (made by `towerwse build-fmu`).
    #[arg(long)]
    fmu: PathBuf,
    /// Record holding the sensors and the truth (OpenFAST .out/.outb, or CSV with
    /// `Name [unit]` headers); repeat for several.
    #[arg(long = "data", required = true)]
    data: Vec<PathBuf>,
    /// Map a signal role to a channel name, e.g. `thrust=MyThrust` (repeatable).
    #[arg(long = "channel", value_name = "ROLE=NAME")]
    channel: Vec<String>,
    /// Start of the scored window, record time [s]: the FMU runs from the record's start,
    /// and the figures leave out its start-up.
    #[arg(long, default_value_t = 60.0)]
    score_from: f64,
    /// Air density fed to the FMU [kg/m³].
    #[arg(long, default_value_t = 1.225)]
    air_density: f64,
    /// Set a real parameter of the FMU before initialisation, e.g.
    /// `thrust_process_noise=1e9` (repeatable; names as in its modelDescription.xml).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Folder for a report (table, time series CSV and figures); none if absent.
    #[arg(long)]
    out_dir: Option<PathBuf>,
}

const HEADERS: [&str; 7] = [
    "record",
    "wind RMSE [m/s]",
    "wind bias [m/s]",
    "wind corr. [1]",
    "wind lag [s]",
    "thrust corr. [1]",
    "valid [1]",
];

fn row(name: &str, s: &FmuScore) -> Vec<String> {
    vec![
        name.to_string(),
        format!("{:.3}", s.wind.rmse),
        format!("{:+.3}", s.wind.bias),
        format!("{:.3}", s.wind.correlation),
        format!("{:.2}", s.wind.lag_s),
        format!("{:.3}", s.thrust.correlation),
        format!("{:.3}", s.valid_fraction),
    ]
}

fn mean_row(scores: &[&FmuScore]) -> Vec<String> {
    let m = |f: &dyn Fn(&FmuScore) -> f64| {
        scores.iter().map(|s| f(s)).sum::<f64>() / scores.len() as f64
    };
    vec![
        "mean".into(),
        format!("{:.3}", m(&|s| s.wind.rmse)),
        format!("{:+.3}", m(&|s| s.wind.bias)),
        format!("{:.3}", m(&|s| s.wind.correlation)),
        format!("{:.2}", m(&|s| s.wind.lag_s)),
        format!("{:.3}", m(&|s| s.thrust.correlation)),
        format!("{:.3}", m(&|s| s.valid_fraction)),
    ]
}

fn name_of(p: &Path) -> String {
    p.file_stem()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| "record".into())
}

/// The value reference and value of a `--set NAME=VALUE`.
fn parameter(text: &str) -> Result<(u32, f64), super::CliError> {
    use crate::fmu::variables::{Causality, Kind, VARIABLES};
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set {text}: expected NAME=VALUE"))?;
    let settable: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.kind == Kind::Real && v.causality == Causality::Parameter)
        .map(|v| v.name)
        .collect();
    let var = VARIABLES
        .iter()
        .find(|v| v.name == name.trim())
        .filter(|v| v.kind == Kind::Real && v.causality == Causality::Parameter)
        .ok_or_else(|| {
            format!(
                "--set {text}: `{name}` is not a real parameter of the FMU (those are: {})",
                settable.join(", ")
            )
        })?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|e| format!("--set {text}: value `{value}`: {e}"))?;
    Ok((var.vr, v))
}

/// Run `evaluate`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    if !a.fmu.is_file() {
        return Err(format!("--fmu {}: no such file", a.fmu.display()).into());
    }
    if !(a.air_density.is_finite() && a.air_density > 0.0) {
        return Err(format!(
            "--air-density {} kg/m³: must be finite and > 0",
            a.air_density
        )
        .into());
    }
    let map = ChannelMap::with_overrides(&a.channel)?;
    let parameters = a
        .set
        .iter()
        .map(|p| parameter(p))
        .collect::<Result<Vec<_>, _>>()?;
    let mut scores = Vec::new();
    let mut rows = Vec::new();
    let fmu_step = crate::evaluate::runner::step_size(&a.fmu)?;
    for p in &a.data {
        let mut signals = Signals::read(p, &map, 0.0)?;
        if let Some(ts) =
            fmu_step.filter(|&ts| !crate::evaluate::runner::is_multiple(signals.dt_s, ts))
        {
            println!(
                "{}: sampled at {} s, not a multiple of the FMU's step {ts} s: interpolated \
                 linearly onto {ts} s",
                p.display(),
                signals.dt_s
            );
            signals = signals.resampled(ts);
        }
        let s = score_fmu(&a.fmu, &signals, a.air_density, a.score_from, &parameters)?;
        rows.push(row(&name_of(p), &s));
        scores.push((signals, s));
    }
    if scores.len() > 1 {
        let only: Vec<&FmuScore> = scores.iter().map(|(_, s)| s).collect();
        rows.push(mean_row(&only));
    }
    let table = Table {
        headers: HEADERS.iter().map(|h| h.to_string()).collect(),
        rows,
    };
    println!(
        "{} scored from {} s against RtVAvgxh and RtAeroFxh:\n",
        a.fmu.display(),
        a.score_from
    );
    println!("{}", markdown(&table));
    if let Some(dir) = &a.out_dir {
        write_report(dir, &a, &scores, table)?;
    }
    Ok(())
}

fn markdown(t: &Table) -> String {
    let mut s = format!("| {} |\n", t.headers.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(t.headers.len()));
    for r in &t.rows {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    s
}

fn write_report(
    dir: &Path,
    a: &Args,
    scores: &[(Signals, FmuScore)],
    table: Table,
) -> Result<(), super::CliError> {
    std::fs::create_dir_all(dir)?;
    let mut report = Report {
        title: format!("{} on measured records", name_of(&a.fmu)),
        sections: Vec::new(),
    };
    let mut summary = Section::new("Figures");
    summary.paragraphs.push(format!(
        "The FMU {} ran through its C ABI over each whole record, with every sensor the record holds connected; the figures are from {} s on, against the record's rotor-averaged wind and thrust.",
        a.fmu.display(),
        a.score_from
    ));
    summary.tables.push(table);
    report.sections.push(summary);
    for (signals, s) in scores {
        let name = name_of(&s.record);
        let mut csv =
            String::from("time_s,wind_m_s,wind_estimate_m_s,thrust_n,thrust_estimate_n,valid\n");
        for k in 0..s.time_s.len() {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{}",
                s.time_s[k],
                signals.wind_m_s[k],
                s.outputs.wind_speed_m_s[k],
                signals.thrust_n[k],
                s.outputs.thrust_n[k],
                u8::from(s.outputs.valid[k])
            );
        }
        std::fs::write(dir.join(format!("{name}.csv")), csv)?;
        // 200 s from the start of the scored window, every 4th sample.
        let k0 = s.time_s.partition_point(|&t| t < s.score_from_s);
        let step = (0.05 / signals.dt_s).round().max(1.0) as usize;
        let k1 = (k0 + (200.0 / signals.dt_s) as usize).min(s.time_s.len());
        let pick = |v: &[f64]| -> Vec<f64> { v[k0..k1].iter().step_by(step).copied().collect() };
        let t = pick(&s.time_s);
        let kn = |v: &[f64]| -> Vec<f64> { pick(v).iter().map(|x| x / 1e3).collect() };
        let file = format!("{name}_time_series.png");
        stacked_plots(
            &dir.join(&file),
            &format!("{name}: the FMU against the record"),
            &[
                (
                    PlotSpec::new("Rotor-effective wind", "Time [s]", "Wind speed [m/s]"),
                    vec![
                        Series::new("RtVAvgxh", t.clone(), pick(&signals.wind_m_s)).with_colour(0),
                        Series::new("FMU", t.clone(), pick(&s.outputs.wind_speed_m_s))
                            .with_colour(1),
                    ],
                ),
                (
                    PlotSpec::new("Aerodynamic thrust", "Time [s]", "Thrust [kN]"),
                    vec![
                        Series::new("RtAeroFxh", t.clone(), kn(&signals.thrust_n)).with_colour(0),
                        Series::new("FMU", t, kn(&s.outputs.thrust_n)).with_colour(1),
                    ],
                ),
            ],
        )?;
        let mut section = Section::new(name.clone());
        section.paragraphs.push(format!(
            "{}: wind RMSE {:.3} m/s, corr. {:.3}, lag {:.2} s; thrust corr. {:.3}. Time series: `{name}.csv`.",
            s.record.display(),
            s.wind.rmse,
            s.wind.correlation,
            s.wind.lag_s,
            s.thrust.correlation
        ));
        section.figures.push(Figure {
            path: file.into(),
            caption: format!("{name}: wind and thrust, 200 s from {} s.", s.score_from_s),
        });
        report.sections.push(section);
    }
    let md = dir.join("report.md");
    report.write_markdown(&md)?;
    println!("wrote {}", md.display());
    Ok(())
}
