//! Packaging the plant FMU (`towerwse build-fmu --plant`).
//!
//! ```text
//! TowerPlant.fmu
//! ├── modelDescription.xml              (generated from modelDescription/plant.json)
//! ├── binaries/linux64/TowerPlant.so    (this crate's cdylib with the `plant` feature;
//! │                                      binaries/x86_64-linux/ in FMI 3.0)
//! ├── resources/turbine.json            (the turbine, checked)
//! └── documentation/index.html
//! ```

use crate::aero::turbine::Turbine;
use crate::fmu::plant::instance::TURBINE_FILE;
use crate::fmu::plant::variables::{
    MODEL_DESCRIPTION, MODEL_DESCRIPTION_FMI3, MODEL_IDENTIFIER, VARIABLES,
};
use crate::package::fmu::{io_error, write_zip, FmiVersion, PackageError, LIBRARY_FILE};
use std::path::Path;

fn documentation(turbine: &Turbine, version: FmiVersion) -> String {
    let mut rows = String::new();
    for v in VARIABLES.iter() {
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{}</td></tr>\n",
            v.name, v.vr, v.kind, v.causality, v.range
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{MODEL_IDENTIFIER}</title></head><body>\n\
         <h1>{MODEL_IDENTIFIER}: the towerwse turbine simulator</h1>\n\
         <p>FMI {fmi} co-simulation. Made by towerwse {ver}. Turbine <b>{name}</b> (rotor radius {r} m, hub height {h} m), \
         under its built-in torque and pitch controller, in a turbulent field generated at \
         ExitInitializationMode from the parameters. Each communication step must be an integer \
         multiple of <code>step_size</code>. Outputs are named like the TowerWSE estimator's inputs.</p>\n\
         <table border=\"1\"><tr><th>variable</th><th>value reference</th><th>type</th><th>causality</th><th>range</th></tr>\n{rows}</table>\n\
         </body></html>\n",
        ver = env!("CARGO_PKG_VERSION"),
        fmi = version.number(),
        name = turbine.name.replace('&', "&amp;").replace('<', "&lt;"),
        r = turbine.rotor.rotor_radius_m,
        h = turbine.rotor.hub_height_m,
    )
}

/// Write the FMI 2.0 plant FMU of `turbine` to `out`, with the shared library at
/// `library` (built with the `plant` feature: see
/// [`crate::package::fmu::find_plant_library`]).
pub fn build_plant_fmu(turbine: &Turbine, library: &Path, out: &Path) -> Result<(), PackageError> {
    build_plant_fmu_version(turbine, library, out, FmiVersion::Fmi2)
}

/// Write the plant FMU of `turbine` in FMI version `version` to `out` (the same library
/// serves both versions).
pub fn build_plant_fmu_version(
    turbine: &Turbine,
    library: &Path,
    out: &Path,
    version: FmiVersion,
) -> Result<(), PackageError> {
    // The FMU reads the turbine back as it is written here: check it the same way.
    let json = turbine.to_json_string();
    Turbine::from_json_str(&json, &turbine.name).map_err(|e| PackageError::Io {
        path: Path::new(TURBINE_FILE).to_path_buf(),
        message: e.to_string(),
    })?;
    let lib = std::fs::read(library).map_err(io_error(library))?;
    let ext = Path::new(LIBRARY_FILE)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("so");
    let description = match version {
        FmiVersion::Fmi2 => MODEL_DESCRIPTION,
        FmiVersion::Fmi3 => MODEL_DESCRIPTION_FMI3,
    };
    let platform = version.platform();
    let entries: [(String, Vec<u8>); 4] = [
        (
            "modelDescription.xml".into(),
            description.as_bytes().to_vec(),
        ),
        (format!("binaries/{platform}/{MODEL_IDENTIFIER}.{ext}"), lib),
        (format!("resources/{TURBINE_FILE}"), json.into_bytes()),
        (
            "documentation/index.html".into(),
            documentation(turbine, version).into_bytes(),
        ),
    ];
    write_zip(out, entries)
}
