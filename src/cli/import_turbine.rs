//! `towerwse import-turbine`, and the one resolver of every command's `--turbine`: a
//! built-in name, a turbine JSON, or an OpenFAST deck (`.fst`, imported on the fly).

use crate::aero::openfast::{import_deck, ImportOptions, Imported};
use crate::aero::turbine::Turbine;
use std::path::{Path, PathBuf};

/// Arguments of `import-turbine`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The deck's top-level OpenFAST input file (v3.x, v4 or v5 format).
    #[arg(long)]
    fst: PathBuf,
    /// The turbine JSON to write.
    #[arg(long)]
    out: PathBuf,
    /// Turbine name (default: the `.fst` file stem).
    #[arg(long)]
    name: Option<String>,
}

/// Whether `arg` names an OpenFAST deck (a `.fst` file), not a built-in or a JSON file.
fn is_deck(arg: &str) -> bool {
    Path::new(arg)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fst"))
}

/// Import `fst`, printing the warnings (to standard error).
fn import_printing(fst: &Path, name: Option<&str>) -> Result<Imported, super::CliError> {
    let imported = import_deck(fst, &ImportOptions::for_deck(fst, name))?;
    for w in &imported.warnings {
        eprintln!("warning: {w}");
    }
    Ok(imported)
}

/// The turbine a `--turbine` argument names: a built-in name, a turbine JSON, or an
/// OpenFAST deck (`.fst`), which is imported on the fly with a line saying so.
pub fn load_turbine(arg: &str) -> Result<Turbine, super::CliError> {
    if !is_deck(arg) {
        return Ok(Turbine::load(arg)?);
    }
    eprintln!(
        "importing the OpenFAST deck {arg} on the fly (`towerwse import-turbine --fst {arg} \
         --out turbine.json` writes it once)"
    );
    Ok(import_printing(Path::new(arg), None)?.turbine)
}

/// Run `import-turbine`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let imported = import_printing(&a.fst, a.name.as_deref())?;
    let t = &imported.turbine;
    std::fs::write(&a.out, t.to_json_string()).map_err(|e| format!("{}: {e}", a.out.display()))?;
    println!(
        "{}: {} blades, rotor radius {:.2} m, hub height {:.2} m, rated {:.0} kW at {:.2} rpm; \
         {} files read, {} warnings; wrote {}",
        t.name,
        t.rotor.number_of_blades,
        t.rotor.rotor_radius_m,
        t.rotor.hub_height_m,
        t.operation.rated_power_w / 1e3,
        t.operation.rated_rotor_speed_rad_s * 30.0 / std::f64::consts::PI,
        t.provenance.files.len(),
        imported.warnings.len(),
        a.out.display()
    );
    Ok(())
}
