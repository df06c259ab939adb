//! The calibration file, `resources/calibration.json`: everything the online estimator
//! needs, written by `towerwse calibrate` and read by the FMU.
//!
//! The format is versioned by `schema_version` (currently [`SCHEMA_VERSION`]) and
//! documented in the README. Loading checks, and names in its error, every way the
//! file can be wrong: missing or unknown fields, matrix dimensions that disagree,
//! non-finite numbers, an unstable `A`, an innovation covariance that is not positive
//! semi-definite, a forgetting factor outside (0, 1], a network whose layers disagree.

pub mod bounds;
mod error;
pub use error::CalibrationError;

use crate::inverter::Inverter;
use crate::linalg;
use crate::model::TowerModel;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The calibration format version this build reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// Which thrust estimator the FMU runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThrustMethod {
    /// Kalman filter plus recursive least squares with forgetting (Tuan et al., Ma et al.).
    KfRls,
    /// Augmented Kalman filter with the thrust as a random-walk state (Lourens et al.).
    Akf,
    /// One extended Kalman filter with the wind as a state, tower and rotor together
    /// (see [`crate::estimator::fused`]); needs the calibration's `fused` section.
    Fused,
}

impl ThrustMethod {
    /// The name used in files and on the command line (`kf-rls`, `akf`).
    pub fn name(self) -> &'static str {
        match self {
            ThrustMethod::KfRls => "kf-rls",
            ThrustMethod::Akf => "akf",
            ThrustMethod::Fused => "fused",
        }
    }
}

impl std::str::FromStr for ThrustMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "kf-rls" => Ok(ThrustMethod::KfRls),
            "akf" => Ok(ThrustMethod::Akf),
            "fused" => Ok(ThrustMethod::Fused),
            _ => Err(format!(
                "unknown thrust estimator `{s}` (expected kf-rls, akf or fused)"
            )),
        }
    }
}

/// Settings of the thrust estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustEstimatorSettings {
    /// Which estimator runs by default.
    pub method: ThrustMethod,
    /// RLS forgetting factor γ per sample, in (0, 1] (`kf-rls`) [1].
    pub forgetting_factor: f64,
    /// Random-walk intensity of the thrust state, per-sample variance `q · Ts` (`akf`) [N²/s].
    pub thrust_process_noise_n2_per_s: f64,
    /// Standard deviation of the deflection sensor's noise [m], added to the identified
    /// innovation covariance (0, the default when absent: the identified noise only).
    #[serde(default)]
    pub deflection_noise_std_m: f64,
    /// Thrust the estimate starts from [N].
    pub initial_thrust_n: f64,
    /// Standard deviation of the starting thrust [N].
    pub initial_thrust_std_n: f64,
}

/// The rotor's steady coefficients for the fused filter, normalised with
/// `turbine.rotor_radius_m` R: `T = ½ρπR²v²Ct`, `Q = ½ρπR³v²Cq`, λ = ωR/v.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroTable {
    /// Tip-speed ratios, strictly increasing [1].
    pub tsr: Vec<f64>,
    /// Pitch angles, strictly increasing [rad].
    pub pitch_rad: Vec<f64>,
    /// Thrust coefficient, `[i_pitch * tsr.len() + i_tsr]` [1].
    pub ct: Vec<f64>,
    /// Torque coefficient, same layout [1].
    pub cq: Vec<f64>,
}

/// The drivetrain, seen from the low-speed shaft.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrivetrainInfo {
    /// Rotor plus generator inertia on the low-speed shaft, `J_rotor + G² J_gen` [kg·m²].
    pub inertia_kg_m2: f64,
    /// Gearbox ratio, generator speed / rotor speed [1].
    pub gearbox_ratio: f64,
    /// Gearbox efficiency, (0, 1] [1].
    pub gearbox_efficiency: f64,
}

/// Settings of the fused estimator (`method: "fused"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FusedCalibration {
    /// The rotor's Ct and Cq surfaces (BEM).
    pub rotor_table: AeroTable,
    /// The drivetrain.
    pub drivetrain: DrivetrainInfo,
    /// Wind random-walk intensity [m²/s³].
    pub wind_process_noise_m2_per_s3: f64,
    /// Thrust-bias random-walk intensity [N²/s].
    pub thrust_bias_process_noise_n2_per_s: f64,
    /// Rotor-speed process noise intensity [rad²/s³].
    pub rotor_speed_process_noise_rad2_per_s3: f64,
    /// Rotor-speed measurement noise [rad/s].
    pub rotor_speed_noise_std_rad_s: f64,
    /// Wind the filter starts from [m/s].
    pub initial_wind_m_s: f64,
    /// Its standard deviation [m/s].
    pub initial_wind_std_m_s: f64,
    /// Standard deviation of the starting thrust bias [N].
    pub initial_thrust_bias_std_n: f64,
    /// Time constant of the wind's first-order low-pass (Ornstein-Uhlenbeck) process
    /// about its running mean [s]; absent: a random walk.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_time_constant_s: Option<f64>,
    /// Where the estimator's thrust output comes from (absent: the filter's own).
    #[serde(default, skip_serializing_if = "ThrustOutput::is_filter")]
    pub thrust_output: ThrustOutput,
    /// A notch on the wind output at the blade-passing harmonics (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_notch: Option<WindNotch>,
}

/// A notch on the fused wind output at the blade-passing harmonics k N_b Ω, k = 1..=
/// `harmonics`, centred on the measured rotor speed Ω (see
/// [`crate::estimator::notch`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindNotch {
    /// Number of blades N_b, 1 to 20 [1].
    pub blade_count: u32,
    /// Harmonics of the blade-passing frequency notched, 1 to
    /// [`crate::estimator::notch::MAX_HARMONICS`] [1].
    pub harmonics: u32,
    /// Damping ratio ζ of each section's poles, (0, 2] [1]: the notch's width; its
    /// low-frequency group delay is 2ζ/ω_n [s].
    pub damping: f64,
}

/// The fused estimator's thrust output. The wind does not depend on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThrustOutput {
    /// The filter's own thrust on the tower, `T(v, ω, β) + b` [N].
    #[default]
    Filter,
    /// The two-stage augmented Kalman filter (`akf`) on the same tower model, with this
    /// calibration's `thrust_estimator` settings, stepped beside the fused filter. The
    /// calibration chooses it when its cross-record thrust correlation is the higher.
    Akf,
}

impl ThrustOutput {
    /// True for [`ThrustOutput::Filter`] (the default, not written to the file).
    pub fn is_filter(&self) -> bool {
        *self == ThrustOutput::Filter
    }

    /// The name in a calibration file.
    pub fn name(&self) -> &'static str {
        match self {
            ThrustOutput::Filter => "filter",
            ThrustOutput::Akf => "akf",
        }
    }
}

/// The turbine the calibration belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurbineInfo {
    /// Turbine name (for example `windpact-1.5mw`).
    pub name: String,
    /// Rotor radius R, from the rotor axis to the blade tip [m].
    pub rotor_radius_m: f64,
}

/// Operating limits of the wind-speed stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Below this rotor speed the wind estimate is held and flagged invalid [rad/s].
    pub min_rotor_speed_rad_s: f64,
}

/// A complete calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Format version; must equal [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The turbine.
    pub turbine: TurbineInfo,
    /// Identified tower model (thrust to deflection), innovation form.
    pub tower_model: TowerModel,
    /// Thrust estimator settings.
    pub thrust_estimator: ThrustEstimatorSettings,
    /// Thrust-to-wind inverter.
    pub inverter: Inverter,
    /// Operating limits.
    pub limits: Limits,
    /// The fused estimator's rotor, drivetrain and noise settings (absent: no `fused`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fused: Option<FusedCalibration>,
    /// How the calibration was made (tool, data, command, figures); free-form.
    #[serde(default)]
    pub provenance: serde_json::Value,
}

impl Calibration {
    /// Read and validate a calibration file.
    pub fn load(path: &Path) -> Result<Self, CalibrationError> {
        let text = std::fs::read_to_string(path).map_err(|e| CalibrationError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_json(&text).map_err(|e| e.in_file(path))
    }

    /// Parse and validate calibration JSON text.
    pub fn from_json(text: &str) -> Result<Self, CalibrationError> {
        // Check the version before the structure, so an old or new file gets the right message.
        #[derive(Deserialize)]
        struct Version {
            schema_version: Option<serde_json::Value>,
        }
        let v: Version = serde_json::from_str(text).map_err(CalibrationError::parse)?;
        match v.schema_version {
            None => return Err(CalibrationError::invalid("schema_version", "missing field")),
            Some(serde_json::Value::Number(n)) if n.as_u64() == Some(u64::from(SCHEMA_VERSION)) => {
            }
            Some(other) => {
                return Err(CalibrationError::invalid(
                    "schema_version",
                    format!("is {other}, this build reads version {SCHEMA_VERSION}"),
                ))
            }
        }
        let mut de = serde_json::Deserializer::from_str(text);
        let mut cal: Calibration =
            serde_path_to_error::deserialize(&mut de).map_err(CalibrationError::parse_at)?;
        de.end().map_err(CalibrationError::parse)?;
        cal.validate()?;
        Ok(cal)
    }

    /// Serialise to pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a calibration always serialises")
    }

    /// Validate and write to a file.
    pub fn save(&self, path: &Path) -> Result<(), CalibrationError> {
        let mut check = self.clone();
        check.validate()?;
        std::fs::write(path, self.to_json()).map_err(|e| CalibrationError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// The FMU inputs this calibration reads: its tower signals (the model's outputs),
    /// then `rotor_speed`, `blade_pitch` and `air_density`, and `generator_torque` if its
    /// estimator is fused. Other inputs are ignored.
    pub fn inputs(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = self
            .tower_model
            .output_signals()
            .unwrap_or_default()
            .into_iter()
            .map(|s| s.fmu_input())
            .collect();
        v.extend(["rotor_speed", "blade_pitch", "air_density"]);
        if self.thrust_estimator.method == ThrustMethod::Fused {
            v.push("generator_torque");
        }
        v
    }

    /// Check every field (and prepare the inverter's derived tables).
    pub fn validate(&mut self) -> Result<(), CalibrationError> {
        use CalibrationError as E;
        if self.schema_version != SCHEMA_VERSION {
            return Err(E::invalid(
                "schema_version",
                format!(
                    "is {}, this build reads version {SCHEMA_VERSION}",
                    self.schema_version
                ),
            ));
        }
        positive("turbine.rotor_radius_m", self.turbine.rotor_radius_m)?;
        plausible(
            "turbine.rotor_radius_m",
            self.turbine.rotor_radius_m,
            &bounds::ROTOR_RADIUS_M,
        )?;
        validate_model(&self.tower_model)?;
        let t = &self.thrust_estimator;
        let g = t.forgetting_factor;
        if !(g.is_finite() && g > 0.0 && g <= 1.0) {
            return Err(E::invalid(
                "thrust_estimator.forgetting_factor",
                format!("is {g}, must be in (0, 1]"),
            ));
        }
        non_negative(
            "thrust_estimator.thrust_process_noise_n2_per_s",
            t.thrust_process_noise_n2_per_s,
        )?;
        non_negative(
            "thrust_estimator.deflection_noise_std_m",
            t.deflection_noise_std_m,
        )?;
        finite("thrust_estimator.initial_thrust_n", t.initial_thrust_n)?;
        positive(
            "thrust_estimator.initial_thrust_std_n",
            t.initial_thrust_std_n,
        )?;
        non_negative(
            "limits.min_rotor_speed_rad_s",
            self.limits.min_rotor_speed_rad_s,
        )?;
        for (field, v, b) in [
            (
                "thrust_estimator.thrust_process_noise_n2_per_s",
                t.thrust_process_noise_n2_per_s,
                &bounds::THRUST_PROCESS_NOISE_N2_PER_S,
            ),
            (
                "thrust_estimator.deflection_noise_std_m",
                t.deflection_noise_std_m,
                &bounds::DEFLECTION_NOISE_STD_M,
            ),
            (
                "thrust_estimator.initial_thrust_n",
                t.initial_thrust_n,
                &bounds::THRUST_N,
            ),
            (
                "thrust_estimator.initial_thrust_std_n",
                t.initial_thrust_std_n,
                &bounds::THRUST_N,
            ),
            (
                "limits.min_rotor_speed_rad_s",
                self.limits.min_rotor_speed_rad_s,
                &bounds::MIN_ROTOR_SPEED_RAD_S,
            ),
        ] {
            plausible(field, v, b)?;
        }
        self.inverter
            .prepare()
            .map_err(|m| E::invalid("inverter", format!("section: {m}")))?;
        match &self.fused {
            Some(f) => validate_fused(f, self.turbine.rotor_radius_m)?,
            None if t.method == ThrustMethod::Fused => {
                return Err(E::invalid(
                    "fused",
                    "missing: thrust_estimator.method is \"fused\", which needs it",
                ))
            }
            None => {}
        }
        Ok(())
    }
}

fn finite(field: &str, v: f64) -> Result<(), CalibrationError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(CalibrationError::invalid(
            field,
            format!("is {v}, must be finite"),
        ))
    }
}

fn plausible(field: &str, v: f64, b: &bounds::Bound) -> Result<(), CalibrationError> {
    if b.holds(v) {
        Ok(())
    } else {
        Err(CalibrationError::implausible(field, v, b))
    }
}

fn positive(field: &str, v: f64) -> Result<(), CalibrationError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CalibrationError::invalid(
            field,
            format!("is {v}, must be finite and > 0"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), CalibrationError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(CalibrationError::invalid(
            field,
            format!("is {v}, must be finite and >= 0"),
        ))
    }
}

/// Check the fused section: the surfaces build, the drivetrain and noises are in range.
fn validate_fused(f: &FusedCalibration, radius_m: f64) -> Result<(), CalibrationError> {
    let t = &f.rotor_table;
    crate::estimator::aero_surface::RotorAero::new(&t.tsr, &t.pitch_rad, &t.ct, &t.cq, radius_m)
        .map_err(|e| CalibrationError::invalid("fused.rotor_table", e.to_string()))?;
    positive("fused.drivetrain.inertia_kg_m2", f.drivetrain.inertia_kg_m2)?;
    positive("fused.drivetrain.gearbox_ratio", f.drivetrain.gearbox_ratio)?;
    let eta = f.drivetrain.gearbox_efficiency;
    if !(eta.is_finite() && eta > 0.0 && eta <= 1.0) {
        return Err(CalibrationError::invalid(
            "fused.drivetrain.gearbox_efficiency",
            format!("is {eta}, must be in (0, 1]"),
        ));
    }
    positive(
        "fused.wind_process_noise_m2_per_s3",
        f.wind_process_noise_m2_per_s3,
    )?;
    non_negative(
        "fused.thrust_bias_process_noise_n2_per_s",
        f.thrust_bias_process_noise_n2_per_s,
    )?;
    non_negative(
        "fused.rotor_speed_process_noise_rad2_per_s3",
        f.rotor_speed_process_noise_rad2_per_s3,
    )?;
    positive(
        "fused.rotor_speed_noise_std_rad_s",
        f.rotor_speed_noise_std_rad_s,
    )?;
    positive("fused.initial_wind_m_s", f.initial_wind_m_s)?;
    positive("fused.initial_wind_std_m_s", f.initial_wind_std_m_s)?;
    non_negative(
        "fused.initial_thrust_bias_std_n",
        f.initial_thrust_bias_std_n,
    )?;
    if let Some(tau) = f.wind_time_constant_s {
        plausible(
            "fused.wind_time_constant_s",
            tau,
            &bounds::WIND_TIME_CONSTANT_S,
        )?;
    }
    if let Some(n) = &f.wind_notch {
        use crate::estimator::notch::{HarmonicNotch, NotchError};
        HarmonicNotch::check(n.blade_count, n.harmonics, n.damping).map_err(
            |NotchError::Setting { name, value, why }| {
                CalibrationError::invalid(
                    &format!("fused.wind_notch.{name}"),
                    format!("is {value}, {why}"),
                )
            },
        )?;
    }
    for (field, v, b) in [
        (
            "fused.drivetrain.inertia_kg_m2",
            f.drivetrain.inertia_kg_m2,
            &bounds::DRIVETRAIN_INERTIA_KG_M2,
        ),
        (
            "fused.drivetrain.gearbox_ratio",
            f.drivetrain.gearbox_ratio,
            &bounds::GEARBOX_RATIO,
        ),
        (
            "fused.wind_process_noise_m2_per_s3",
            f.wind_process_noise_m2_per_s3,
            &bounds::WIND_PROCESS_NOISE_M2_PER_S3,
        ),
        (
            "fused.thrust_bias_process_noise_n2_per_s",
            f.thrust_bias_process_noise_n2_per_s,
            &bounds::THRUST_PROCESS_NOISE_N2_PER_S,
        ),
        (
            "fused.rotor_speed_process_noise_rad2_per_s3",
            f.rotor_speed_process_noise_rad2_per_s3,
            &bounds::ROTOR_SPEED_PROCESS_NOISE_RAD2_PER_S3,
        ),
        (
            "fused.rotor_speed_noise_std_rad_s",
            f.rotor_speed_noise_std_rad_s,
            &bounds::ROTOR_SPEED_NOISE_STD_RAD_S,
        ),
        (
            "fused.initial_wind_m_s",
            f.initial_wind_m_s,
            &bounds::INITIAL_WIND_M_S,
        ),
        (
            "fused.initial_wind_std_m_s",
            f.initial_wind_std_m_s,
            &bounds::INITIAL_WIND_STD_M_S,
        ),
        (
            "fused.initial_thrust_bias_std_n",
            f.initial_thrust_bias_std_n,
            &bounds::THRUST_N,
        ),
    ] {
        plausible(field, v, b)?;
    }
    Ok(())
}

/// Check a tower model's dimensions, finiteness, stability and covariance.
pub fn validate_model(m: &TowerModel) -> Result<(), CalibrationError> {
    use CalibrationError as E;
    positive("tower_model.sample_time_s", m.sample_time_s)?;
    let n = m.a.nrows();
    let p = m.c.nrows();
    if n == 0 {
        return Err(E::invalid(
            "tower_model.a",
            "is empty: the model has no states",
        ));
    }
    if p == 0 {
        return Err(E::invalid(
            "tower_model.c",
            "is empty: the model has no outputs",
        ));
    }
    let dims: [(&str, &nalgebra::DMatrix<f64>, usize, usize); 6] = [
        ("a", &m.a, n, n),
        ("b", &m.b, n, 1),
        ("c", &m.c, p, n),
        ("d", &m.d, p, 1),
        ("k", &m.k, n, p),
        ("innovation_covariance", &m.innovation_covariance, p, p),
    ];
    for (name, mat, r, c) in dims {
        if mat.nrows() != r || mat.ncols() != c {
            return Err(E::Dimension {
                field: format!("tower_model.{name}"),
                expected: format!("{r}×{c}"),
                found: format!("{}×{}", mat.nrows(), mat.ncols()),
            });
        }
        if let Some(i) = mat.iter().position(|v| !v.is_finite()) {
            return Err(E::invalid(
                &format!("tower_model.{name}"),
                format!(
                    "entry {} (row {}, column {}) is not finite",
                    i,
                    i % r,
                    i / r
                ),
            ));
        }
    }
    for (name, v) in [
        ("output_scale", &m.output_scale),
        ("output_offset", &m.output_offset),
    ] {
        if v.len() != p {
            return Err(E::Dimension {
                field: format!("tower_model.{name}"),
                expected: format!("{p} entries (one per output)"),
                found: format!("{} entries", v.len()),
            });
        }
    }
    if m.output_channels.len() != p {
        return Err(E::Dimension {
            field: "tower_model.output_channels".into(),
            expected: format!("{p} names (one per output)"),
            found: format!("{} names", m.output_channels.len()),
        });
    }
    if let Err(e) = m.output_signals() {
        return Err(E::invalid("tower_model.output_channels", e.to_string()));
    }
    for (i, &s) in m.output_scale.iter().enumerate() {
        positive(&format!("tower_model.output_scale[{i}]"), s)?;
    }
    for (i, &s) in m.output_offset.iter().enumerate() {
        finite(&format!("tower_model.output_offset[{i}]"), s)?;
    }
    positive("tower_model.input_scale_n", m.input_scale_n)?;
    finite("tower_model.input_offset_n", m.input_offset_n)?;
    plausible(
        "tower_model.sample_time_s",
        m.sample_time_s,
        &bounds::SAMPLE_TIME_S,
    )?;
    plausible(
        "tower_model.input_scale_n",
        m.input_scale_n,
        &bounds::INPUT_SCALE_N,
    )?;
    plausible(
        "tower_model.input_offset_n",
        m.input_offset_n,
        &bounds::INPUT_OFFSET_N,
    )?;
    for (i, &s) in m.output_scale.iter().enumerate() {
        plausible(
            &format!("tower_model.output_scale[{i}]"),
            s,
            &bounds::OUTPUT_SCALE,
        )?;
    }
    for (i, &s) in m.output_offset.iter().enumerate() {
        plausible(
            &format!("tower_model.output_offset[{i}]"),
            s,
            &bounds::OUTPUT_OFFSET,
        )?;
    }
    let rho = linalg::spectral_radius(&m.a);
    if rho.is_nan() || rho >= 1.0 {
        return Err(E::invalid(
            "tower_model.a",
            format!("is not stable: spectral radius {rho:.6} >= 1"),
        ));
    }
    if !linalg::is_positive_semidefinite(&m.innovation_covariance, 1e-12)
        || m.innovation_covariance.diagonal().iter().any(|&v| v <= 0.0)
    {
        return Err(E::invalid(
            "tower_model.innovation_covariance",
            "is not positive definite",
        ));
    }
    let sym = (&m.innovation_covariance - m.innovation_covariance.transpose()).norm();
    if sym > 1e-9 * m.innovation_covariance.norm() {
        return Err(E::invalid(
            "tower_model.innovation_covariance",
            "is not symmetric",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod fused_bounds_tests {
    use super::*;

    /// The shipped 5 MW default with one fused field replaced.
    fn with(field: &str, value: f64) -> Result<Calibration, CalibrationError> {
        let mut v: serde_json::Value =
            serde_json::from_str(include_str!("../../calibrations/nrel-5mw.json")).unwrap();
        let mut node = &mut v["fused"];
        for part in field.split('.') {
            node = &mut node[part];
        }
        *node = serde_json::json!(value);
        Calibration::from_json(&v.to_string())
    }

    #[test]
    fn implausible_fused_fields_are_refused_with_their_bound() {
        assert!(with("drivetrain.gearbox_ratio", 97.0).is_ok());
        for (field, value) in [
            ("drivetrain.gearbox_ratio", 1e308),
            ("wind_process_noise_m2_per_s3", 1e308),
            ("drivetrain.inertia_kg_m2", 1e30),
            ("rotor_speed_noise_std_rad_s", 10.0),
            ("initial_wind_m_s", 500.0),
            ("thrust_bias_process_noise_n2_per_s", 1e300),
        ] {
            let e = with(field, value).expect_err(field).to_string();
            assert!(
                e.contains(&format!("fused.{field}")) && e.contains("plausible"),
                "{field} = {value}: {e}"
            );
        }
    }
}
