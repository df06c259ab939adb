//! The top-level `.fst` file: which modules run, the environment, the file names.
//!
//! The generations differ here as follows: OpenFAST v3.x keeps `Gravity` in ElastoDyn up to
//! v3.1 and in the `.fst` from v3.2, and `AirDens` in AeroDyn up to v3.5 (the `.fst` from
//! v4). The module switches and file names are the same from v3.0 to v5.
//!
//! What the towerwse turbine cannot represent is turned into warnings (see
//! [`ImportWarning`]), never into a silently different turbine: an offshore substructure
//! (SubDyn, HydroDyn, mooring) and ice are dropped and the tower is clamped at `TowerBsHt`.

use super::text::DeckFile;
use super::ImportWarning;
use crate::aero::error::AeroError;

/// What the importer takes from the `.fst`.
#[derive(Debug, Clone)]
pub struct FstData {
    /// `Gravity` [m/s^2], when the `.fst` holds it (v3.2 on).
    pub gravity_m_s2: Option<f64>,
    /// `AirDens` [kg/m^3], when the `.fst` holds it (v4 on).
    pub air_density_kg_m3: Option<f64>,
    /// `EDFile`.
    pub elastodyn: String,
    /// `AeroFile`.
    pub aerodyn: String,
    /// `ServoFile`.
    pub servodyn: String,
    /// `BDBldFile(1)` when `CompElast` = 2 (BeamDyn blades).
    pub beamdyn_blade: Option<String>,
}

/// The value of switch `key` on its line, or `None` when the file has no such line.
fn switch(fst: &DeckFile, key: &str) -> Result<Option<(usize, i64)>, AeroError> {
    match fst.find(key) {
        Ok((i, v)) => v
            .parse::<i64>()
            .map(|n| Some((i, n)))
            .map_err(|_| fst.bad_at(i, key, &v, "not an integer switch")),
        Err(_) => Ok(None),
    }
}

/// A switch every generation has.
fn required_switch(fst: &DeckFile, key: &str) -> Result<(usize, i64), AeroError> {
    switch(fst, key)?.ok_or_else(|| fst.missing(key))
}

/// Check that `fst` is an OpenFAST (not FAST v7 or v8 `.fst` of another layout) top file.
fn check_generation(fst: &DeckFile) -> Result<(), AeroError> {
    if fst.find("EDFile").is_ok() {
        return Ok(());
    }
    let head = fst
        .lines
        .iter()
        .take(3)
        .cloned()
        .collect::<Vec<_>>()
        .join(" ");
    let what = if fst.find("ADAMSPrep").is_ok() || fst.find("TwrFile").is_ok() {
        "a FAST v7 input file (the structure is in the .fst itself); convert it to OpenFAST \
         (v3 or later) first, e.g. with the OpenFAST input-file converters of openfast_toolbox"
    } else {
        "not an OpenFAST top-level input file (no `EDFile` line)"
    };
    Err(AeroError::BadValue {
        file: fst.at(0),
        field: "EDFile".into(),
        value: head.chars().take(80).collect(),
        reason: what.into(),
    })
}

/// Read the module switches and file names; warnings for what is not represented.
pub fn read(fst: &DeckFile, warnings: &mut Vec<ImportWarning>) -> Result<FstData, AeroError> {
    check_generation(fst)?;
    let (i, comp_elast) = required_switch(fst, "CompElast")?;
    let beamdyn_blade = match comp_elast {
        1 => None,
        2 => Some(fst.string("BDBldFile(1)")?),
        v => {
            return Err(fst.unsupported_at(
                i,
                "CompElast",
                &v.to_string(),
                "the importer reads ElastoDyn (1) or ElastoDyn with BeamDyn blades (2); \
                 the simplified ElastoDyn (3) has no tower or blade properties to import",
            ))
        }
    };
    let (i, comp_aero) = required_switch(fst, "CompAero")?;
    if comp_aero != 2 {
        return Err(fst.unsupported_at(
            i,
            "CompAero",
            &comp_aero.to_string(),
            "the importer reads AeroDyn 15 (CompAero = 2)",
        ));
    }
    let (i, comp_servo) = required_switch(fst, "CompServo")?;
    if comp_servo != 1 {
        return Err(fst.unsupported_at(
            i,
            "CompServo",
            &comp_servo.to_string(),
            "the importer needs ServoDyn (CompServo = 1) for the controller",
        ));
    }
    if let Some((i, mhk)) = switch(fst, "MHK")? {
        if mhk != 0 {
            return Err(fst.unsupported_at(
                i,
                "MHK",
                &mhk.to_string(),
                "marine hydrokinetic turbines are not modelled (wind turbines only)",
            ));
        }
    }
    for (key, what) in [
        ("CompHydro", "hydrodynamic loads (HydroDyn)"),
        ("CompSub", "the substructure (SubDyn)"),
        ("CompMooring", "the mooring system"),
        ("CompIce", "ice loads"),
    ] {
        if let Some((i, v)) = switch(fst, key)? {
            if v != 0 {
                warnings.push(ImportWarning::new(
                    fst.at_display(i),
                    key,
                    &v.to_string(),
                    &format!(
                        "{what} not represented: the tower is clamped at ElastoDyn's TowerBsHt \
                         (land-based), so its frequencies are those of the tower alone"
                    ),
                ));
            }
        }
    }
    Ok(FstData {
        gravity_m_s2: fst.f64("Gravity").ok(),
        air_density_kg_m3: fst.f64("AirDens").ok(),
        elastodyn: fst.string("EDFile")?,
        aerodyn: fst.string("AeroFile")?,
        servodyn: fst.string("ServoFile")?,
        beamdyn_blade,
    })
}
