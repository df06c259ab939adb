//! What the FMU admits: a calibration is loaded and its estimator built here, the same
//! way for `fmi2Instantiate`, `fmi2SetString(calibration)`, `fmi2Reset`, restored
//! states, and `towerwse build-fmu` (which so refuses what the FMU would refuse).

use super::variables;
use crate::calibration::{Calibration, CalibrationError};
use crate::estimator::controller_signals::{
    SignalEstimator as WindSpeedEstimator, SignalOverrides as Overrides,
};
use crate::estimator::thrust::EstimatorError;
use std::path::{Path, PathBuf};

/// Why the FMU refuses a calibration or its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdmissionError {
    /// A relative calibration name without a resource folder to resolve it in.
    #[error("calibration `{name}` is relative, but no fmuResourceLocation was given")]
    Relative {
        /// The name as given.
        name: String,
    },
    /// The calibration file is unreadable or invalid.
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
    /// The estimator cannot be built from the calibration with these parameters.
    #[error("{}", describe(.source, .method))]
    Estimator {
        /// What the estimator refused.
        source: EstimatorError,
        /// The thrust estimator that was being built (`akf`, `kf-rls`).
        method: &'static str,
    },
    /// The problem, in a named calibration file.
    #[error("calibration {}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The problem.
        source: Box<AdmissionError>,
    },
}

/// An estimator error, with the calibration field behind the FMU parameter it names.
fn describe(e: &EstimatorError, method: &str) -> String {
    match e {
        EstimatorError::Setting { name, .. } => {
            let field = variables::by_name(name)
                .and_then(|v| v.calibration_field)
                .map(|f| format!(" (calibration field `{f}`)"))
                .unwrap_or_default();
            format!("thrust estimator {method}: {e}{field}")
        }
        _ => format!("thrust estimator {method}: {e}"),
    }
}

/// Build the estimator the FMU runs for `cal` with the parameters `overrides`.
pub fn estimator(
    cal: &Calibration,
    overrides: &Overrides,
) -> Result<WindSpeedEstimator, AdmissionError> {
    let method = overrides.method.unwrap_or(cal.thrust_estimator.method);
    WindSpeedEstimator::new(cal, overrides).map_err(|source| AdmissionError::Estimator {
        source,
        method: method.name(),
    })
}

/// Check `cal` exactly as `fmi2Instantiate` will: its JSON form read back as the FMU
/// reads `resources/calibration.json`, then its estimator built with every parameter
/// at its default. Returns the calibration as the FMU will see it.
pub fn admit(cal: &Calibration) -> Result<Calibration, AdmissionError> {
    let read = Calibration::from_json(&cal.to_json())?;
    estimator(&read, &Overrides::default())?;
    Ok(read)
}

/// Load the calibration named by the `calibration` parameter and build its estimator
/// with `overrides`; an error names the file.
pub fn open(
    resources: Option<&Path>,
    name: &str,
    overrides: &Overrides,
) -> Result<(Calibration, WindSpeedEstimator), AdmissionError> {
    let cal = load(resources, name)?;
    match estimator(&cal, overrides) {
        Ok(e) => Ok((cal, e)),
        Err(e) => Err(AdmissionError::InFile {
            path: full_path(resources, name)?,
            source: Box::new(e),
        }),
    }
}

fn full_path(resources: Option<&Path>, name: &str) -> Result<PathBuf, AdmissionError> {
    let path = Path::new(name);
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    match resources {
        Some(r) => Ok(r.join(path)),
        None => Err(AdmissionError::Relative {
            name: name.to_string(),
        }),
    }
}

/// Load a calibration named by the `calibration` parameter: an absolute path, or a
/// name inside `resources`.
pub fn load(resources: Option<&Path>, name: &str) -> Result<Calibration, AdmissionError> {
    let full = full_path(resources, name)?;
    Ok(Calibration::load(&full)?)
}
