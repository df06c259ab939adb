//! The shipped default calibrations, one per built-in turbine, in `calibrations/` of the
//! project and embedded in the binary (`build-fmu` without `--calibration` packages one;
//! the demo uses the same), and the recipe that makes them ([`recipe`], `towerwse
//! make-defaults`).
//!
//! They are made from the built-in simulator only, across the operating range, and are
//! scored (in the tests) on OpenFAST runs that were never used to make them.

pub mod recipe;

use crate::calibration::{Calibration, CalibrationError};

/// The built-in turbines that have a default calibration.
pub const TURBINES: [&str; 2] = ["windpact-1.5mw", "nrel-5mw"];

/// The default calibrations' JSON text, as shipped in `calibrations/<turbine>.json`.
const FILES: [(&str, &str); 2] = [
    (
        "windpact-1.5mw",
        include_str!("../../calibrations/windpact-1.5mw.json"),
    ),
    ("nrel-5mw", include_str!("../../calibrations/nrel-5mw.json")),
];

/// Why a default calibration is not available.
#[derive(Debug, thiserror::Error)]
pub enum DefaultsError {
    /// No default for this turbine.
    #[error("no default calibration for turbine {name:?}; the defaults are for {known:?} (give one with --calibration FILE)")]
    UnknownTurbine {
        /// The name asked for.
        name: String,
        /// The turbines that have one.
        known: Vec<&'static str>,
    },
    /// The embedded file does not load (a build made with a broken `calibrations/`).
    #[error("the embedded default calibration calibrations/{turbine}.json is invalid")]
    Invalid {
        /// The turbine.
        turbine: String,
        /// Why.
        #[source]
        source: CalibrationError,
    },
}

/// The embedded JSON text of `turbine`'s default calibration.
pub fn json(turbine: &str) -> Result<&'static str, DefaultsError> {
    FILES
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(turbine))
        .map(|(_, t)| *t)
        .ok_or_else(|| DefaultsError::UnknownTurbine {
            name: turbine.to_string(),
            known: TURBINES.to_vec(),
        })
}

/// `turbine`'s default calibration, loaded and validated.
pub fn calibration(turbine: &str) -> Result<Calibration, DefaultsError> {
    Calibration::from_json(json(turbine)?).map_err(|source| DefaultsError::Invalid {
        turbine: turbine.to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_loads_and_names_its_turbine() {
        for t in TURBINES {
            let c = calibration(t).unwrap();
            assert_eq!(c.turbine.name, t);
            let prov = c.provenance.to_string();
            assert!(prov.contains("towerwse make-defaults"), "{prov}");
            assert!(!prov.contains("/tmp") && !prov.contains("/home"), "{prov}");
        }
        let e = calibration("vestas").unwrap_err();
        assert!(e.to_string().contains("windpact-1.5mw"), "{e}");
    }
}
