//! `towerwse make-defaults`: the shipped default calibrations, from the built-in
//! simulator (see [`crate::defaults::recipe`]).

use crate::aero::turbine::Turbine;
use crate::defaults::{recipe, TURBINES};
use std::path::PathBuf;

/// Arguments of `make-defaults`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder: writes `<turbine>.json` there.
    #[arg(long, default_value = "calibrations")]
    out: PathBuf,
    /// Folder of the calibration reports (`<turbine>/report.html`, figures); not shipped.
    #[arg(long, default_value = "make-defaults-report")]
    report_dir: PathBuf,
    /// Only these turbines (default: every built-in one): built-in names, turbine JSON
    /// files or OpenFAST decks (`.fst`, imported on the fly); writes `<turbine name>.json`.
    #[arg(long = "turbine", value_name = "NAME")]
    turbines: Vec<String>,
}

/// Run `make-defaults`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let names: Vec<String> = if a.turbines.is_empty() {
        TURBINES.iter().map(|s| s.to_string()).collect()
    } else {
        a.turbines.clone()
    };
    std::fs::create_dir_all(&a.out)?;
    let start = std::time::Instant::now();
    for arg in &names {
        let turbine = if TURBINES.contains(&arg.as_str()) {
            Turbine::builtin(arg)?
        } else {
            super::load_turbine(arg)?
        };
        let name = &turbine.name;
        let cases = recipe::cases(&turbine);
        let bar = indicatif::ProgressBar::new(cases.len() as u64 + 1);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix:>15} {bar:40} {pos}/{len} [{elapsed_precise}] {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_prefix(name.clone());
        let mut records = Vec::with_capacity(cases.len());
        for c in &cases {
            bar.set_message(format!("simulating {}", c.name()));
            records.push(recipe::simulate(&turbine, c)?);
            bar.inc(1);
        }
        let outcome = recipe::calibrate(&turbine, &records, &|m| bar.set_message(m.to_string()))?;
        bar.inc(1);
        bar.finish_with_message("calibrated");
        let file = a.out.join(format!("{name}.json"));
        outcome.calibration.save(&file)?;
        let report = a.report_dir.join(name);
        crate::pipeline::report::write(&outcome, &report)?;
        println!(
            "{name}: {} records, tower model of order {}, validation wind RMSE {}; wrote {} and {}",
            records.len(),
            outcome.calibration.tower_model.order(),
            outcome
                .validation
                .iter()
                .map(|v| format!("{:.2}", v.wind.rmse))
                .collect::<Vec<_>>()
                .join(" "),
            file.display(),
            report.display()
        );
    }
    println!("made in {:.0} s", start.elapsed().as_secs_f64());
    Ok(())
}
