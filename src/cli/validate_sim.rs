//! `towerwse validate-sim`: the built-in simulator against OpenFAST runs on the same
//! TurbSim wind; tables, time-series overlays, tower spectra and operating points
//! ([`crate::sim::validate_report`]).

use crate::io::{FullField, Record};
use crate::report::Report;
use crate::sim::discon::{Discon, DisconParameters};
use crate::sim::validate::{validate_case, validate_case_with, ValidateOptions};
use crate::sim::validate_report;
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
        report.sections.push(validate_report::case_section(
            &validate_report::Case {
                name: &name,
                openfast_path: of_path,
                wind_path,
                openfast: &openfast,
                validation: &case,
            },
            a.plot_start,
            &a.out_dir,
        )?);
        cases.push(case);
    }
    if let Some(s) = validate_report::operating_points_section(&turbine, &cases, &a.out_dir)? {
        report.sections.push(s);
    }
    let md = a.out_dir.join("report.md");
    report.write_markdown(&md)?;
    println!("\nwrote {}", md.display());
    Ok(())
}
