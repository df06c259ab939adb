//! The project's own turbine file format (JSON, `schema_version` 1).
//!
//! A [`Turbine`] holds what the BEM, the rotor tables, the tower model and the built-in
//! simulator need: blade geometry and airfoil polars, rotor and drivetrain data, controller
//! settings and the tower fore-aft modal data. Every physical field carries its unit in its
//! name (`rotor_radius_m`) and in its doc comment; everything is SI (angles in rad, speeds in
//! rad/s). Unknown fields are refused (`deny_unknown_fields`), so a misspelt field is an
//! error, not a silently ignored value.
//!
//! Shipped turbines (`turbines/*.json` at the crate root) are embedded in the binary and are
//! reached with [`Turbine::builtin`] or [`Turbine::load`]; they were produced by the OpenFAST
//! importer ([`crate::aero::openfast`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::dynamic_inflow::DynamicInflow;
use super::error::AeroError;
use super::polar::Polar;
use super::unsteady::UnsteadyAero;

/// Schema version written and read by this build.
pub const SCHEMA_VERSION: u32 = 1;

/// Built-in turbines: name and embedded JSON text.
const BUILTINS: &[(&str, &str)] = &[
    (
        "nrel-5mw",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/turbines/nrel-5mw.json"
        )),
    ),
    (
        "windpact-1.5mw",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/turbines/windpact-1.5mw.json"
        )),
    ),
];

/// A complete turbine definition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Turbine {
    /// Version of this file format; must equal [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Short name, for example `nrel-5mw`.
    pub name: String,
    /// Where the data came from.
    pub provenance: Provenance,
    /// Air and gravity the data was made for.
    pub environment: Environment,
    /// Rotor geometry and blade aerodynamic stations.
    pub rotor: Rotor,
    /// Airfoil polars, referenced by [`BladeStation::airfoil`] (0-based).
    pub airfoils: Vec<Polar>,
    /// The unsteady airfoil model (AeroDyn `UA_Mod`, `SpdSound`); none: quasi-steady
    /// polars. Every airfoil then carries its [`Polar::unsteady`] coefficients.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsteady_aero: Option<UnsteadyAero>,
    /// The dynamic BEM (AeroDyn `DBEMT_Mod`, `tau1_const`); none: quasi-steady induction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic_inflow: Option<DynamicInflow>,
    /// Drivetrain, generator and rotating inertia.
    pub drivetrain: Drivetrain,
    /// Operating envelope.
    pub operation: Operation,
    /// Generator-torque controller.
    pub torque_controller: TorqueController,
    /// Collective blade-pitch controller.
    pub pitch_controller: PitchController,
    /// Tower fore-aft modal data (ElastoDyn form).
    pub tower: Tower,
}

/// Provenance: the repositories, commits and files a turbine was converted from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// One-line description of the model and its origin.
    pub description: String,
    /// Source repositories with their commits.
    pub sources: Vec<SourceRef>,
    /// Files the importer read, relative to the directory of the `.fst` file, in reading order.
    pub files: Vec<String>,
    /// Where each value that is not in the OpenFAST deck came from.
    pub notes: Vec<String>,
}

/// One source repository at one commit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceRef {
    /// `owner/name` (GitHub) or another identifier.
    pub repo: String,
    /// Full commit hash.
    pub commit: String,
    /// What was taken from it.
    pub what: String,
}

/// Environment the turbine data refers to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Air density [kg/m^3].
    pub air_density_kg_m3: f64,
    /// Gravitational acceleration [m/s^2].
    pub gravity_m_s2: f64,
}

/// Rotor geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotor {
    /// Number of blades [1].
    pub number_of_blades: usize,
    /// Rotor radius: rotor apex to blade tip along the (coned) blade (ElastoDyn `TipRad`) [m].
    pub rotor_radius_m: f64,
    /// Hub radius: rotor apex to blade root (ElastoDyn `HubRad`) [m].
    pub hub_radius_m: f64,
    /// Precone angle, negative for blades coned upwind as in ElastoDyn (`PreCone`) [rad].
    pub precone_rad: f64,
    /// Shaft tilt, negative for the rotor tilted up as in ElastoDyn (`ShftTilt`) [rad].
    pub shaft_tilt_rad: f64,
    /// Yaw axis to rotor apex, negative upwind (ElastoDyn `OverHang`) [m].
    pub overhang_m: f64,
    /// Hub height above ground: `TowerHt + Twr2Shft + OverHang sin(ShftTilt)` [m].
    pub hub_height_m: f64,
    /// Blade aerodynamic stations (AeroDyn blade nodes), root to tip.
    pub blade: Vec<BladeStation>,
    /// The blade's structure for its first flapwise mode (ElastoDyn's blade file); absent:
    /// rigid blades.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blade_structure: Option<BladeStructure>,
}

/// A blade's distributed structure and first flapwise mode, in ElastoDyn's form.
///
/// The mode shape is `φ(x) = Σ_{i=2..6} c_i x^i`, `x = (r − HubRad)/(TipRad − HubRad)` the
/// span fraction from the root, normalised so that φ(1) = 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeStructure {
    /// Station span fractions from the root, 0..1 increasing (`BlFract`) [1].
    pub span_fraction: Vec<f64>,
    /// Mass per length at each station (with `AdjBlMs`) [kg/m].
    pub mass_density_kg_m: Vec<f64>,
    /// Flapwise bending stiffness EI at each station (with `AdjFlSt`) [N m^2].
    pub flap_stiffness_n_m2: Vec<f64>,
    /// Structural twist at each station, positive towards feather (`StrcTwst`) [rad].
    pub structural_twist_rad: Vec<f64>,
    /// First flapwise mode coefficients c_2..c_6 (`BldFl1Sh`) [1].
    pub flap_mode1_coefficients: [f64; 5],
    /// Modal stiffness tuner of the first flapwise mode (`FlStTunr(1)`) [1].
    pub flap_stiffness_tuner: f64,
    /// Structural damping ratio of the first flapwise mode (`BldFlDmp(1)` / 100) [1].
    pub flap_damping_ratio: f64,
    /// Number of elements ElastoDyn integrates over (`BldNodes`) [1].
    pub elastodyn_nodes: usize,
    /// Tip-brake point mass (`TipMass(1)`) [kg].
    pub tip_mass_kg: f64,
}

/// One blade aerodynamic station.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeStation {
    /// Distance from the rotor apex along the blade (`HubRad + BlSpn`) [m].
    pub radius_m: f64,
    /// Chord [m].
    pub chord_m: f64,
    /// Aerodynamic twist, positive towards feather (AeroDyn `BlTwist`) [rad].
    pub twist_rad: f64,
    /// Index into [`Turbine::airfoils`] (0-based; AeroDyn `BlAFID` − 1).
    pub airfoil: usize,
    /// Prebend (precurve): out-of-plane offset of the aerodynamic centre from the pitch axis,
    /// positive downwind, negative for a blade curved upwind (AeroDyn `BlCrvAC`, CCBlade's
    /// `precurve`) [m]. Absent in a turbine file: 0 (a straight blade). Only the BEM with
    /// [`super::bem::BemOptions::precurve`] reads it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub prebend_m: f64,
}

/// Whether a value is exactly zero (a field left out of the turbine file when it is).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Drivetrain and rotating inertia.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drivetrain {
    /// Gearbox ratio, generator speed / rotor speed [1].
    pub gearbox_ratio: f64,
    /// Gearbox efficiency [1] (0..1).
    pub gearbox_efficiency: f64,
    /// Generator efficiency, electrical / mechanical power [1] (0..1).
    pub generator_efficiency: f64,
    /// Rotor inertia about the shaft, blades and hub (ElastoDyn `RotIner`) [kg m^2].
    pub rotor_inertia_kg_m2: f64,
    /// Generator inertia about the high-speed shaft (ElastoDyn `GenIner`) [kg m^2].
    pub generator_inertia_hss_kg_m2: f64,
    /// Drivetrain torsional stiffness, low-speed side (`DTTorSpr`) [N m/rad].
    pub torsional_stiffness_n_m_per_rad: f64,
    /// Drivetrain torsional damping, low-speed side (`DTTorDmp`) [N m s/rad].
    pub torsional_damping_n_m_s_per_rad: f64,
    /// Mass of one blade (ElastoDyn discretisation, with `AdjBlMs`) [kg].
    pub blade_mass_kg: f64,
    /// Hub mass [kg].
    pub hub_mass_kg: f64,
}

/// Operating envelope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operation {
    /// Rated electrical power [W].
    pub rated_power_w: f64,
    /// Rated rotor speed [rad/s].
    pub rated_rotor_speed_rad_s: f64,
    /// Minimum rotor speed of the torque controller (0 when it has none) [rad/s].
    pub min_rotor_speed_rad_s: f64,
    /// Maximum rotor speed of normal operation (the rated speed for these controllers) [rad/s].
    pub max_rotor_speed_rad_s: f64,
    /// Cut-in wind speed [m/s].
    pub cut_in_wind_m_s: f64,
    /// Cut-out wind speed [m/s].
    pub cut_out_wind_m_s: f64,
    /// Fine pitch: the blade pitch held below rated [rad].
    pub fine_pitch_rad: f64,
}

/// Generator-torque controller, on the high-speed (generator) shaft.
///
/// Below rated: `T_gen = optimal_gain · ω_gen²` (ω_gen in rad/s), capped at the rated torque.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueController {
    /// Optimal-mode gain k, generator side: `T_gen = k ω_gen²` [N m s^2].
    pub optimal_gain_n_m_s2: f64,
    /// Rated generator torque [N m].
    pub rated_generator_torque_n_m: f64,
    /// Maximum generator torque [N m].
    pub max_generator_torque_n_m: f64,
    /// Maximum torque rate, if the controller limits it [N m/s].
    pub max_torque_rate_n_m_s: Option<f64>,
    /// Rated generator speed of the torque law [rad/s].
    pub rated_generator_speed_rad_s: f64,
    /// Above rated: hold power (torque = rated power / speed) instead of holding torque.
    pub constant_power_above_rated: bool,
    /// Where these values came from.
    pub source: String,
}

impl TorqueController {
    /// The optimal-mode gain referred to the rotor (low-speed) shaft, `k N³`:
    /// rotor-side torque `N T_gen = k N³ ω_rotor²` [N m s^2].
    pub fn optimal_gain_rotor_n_m_s2(&self, gearbox_ratio: f64) -> f64 {
        self.optimal_gain_n_m_s2 * gearbox_ratio.powi(3)
    }
}

/// Gain-scheduled PI(D) collective pitch controller on generator-speed error.
///
/// With `e = ω_gen − reference` [rad/s] and the current pitch θ, and the scheduled gains
/// `kp(θ), ki(θ), kd(θ)` ([`PitchController::gains_at`]: linear in θ between the table
/// angles, held constant outside):
///
/// ```text
/// θ_cmd  = θ_I + L[kp(θ) e + kd(θ) ė]          L = 1/(1 + τ s), τ = pd_filter_time_constant_s
/// dθ_I/dt = ki(θ) (e − k_aw (θ_cmd − θ_sat))    k_aw = anti_windup (else θ_I is clamped)
/// ```
///
/// θ_sat is θ_cmd limited to [min, max] pitch. Gains are positive: overspeed pitches to
/// feather.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchController {
    /// Reference generator speed [rad/s].
    pub reference_generator_speed_rad_s: f64,
    /// Gain-schedule pitch angles, increasing [rad].
    pub schedule_pitch_rad: Vec<f64>,
    /// Proportional gain at each schedule angle [s] (rad of pitch per rad/s of speed error).
    pub schedule_kp_s: Vec<f64>,
    /// Integral gain at each schedule angle [1] (rad of pitch per rad of integrated error).
    pub schedule_ki: Vec<f64>,
    /// Derivative gain at each schedule angle [s^2].
    pub schedule_kd_s2: Vec<f64>,
    /// First-order lag on the proportional-derivative branch (0 = none) [s].
    pub pd_filter_time_constant_s: f64,
    /// Back-calculation anti-windup gain, if the controller uses one [rad/s per rad].
    pub anti_windup_rad_s_per_rad: Option<f64>,
    /// Low-pass corner frequency on the measured generator speed, if any [rad/s].
    pub speed_filter_corner_rad_s: Option<f64>,
    /// Minimum pitch [rad].
    pub min_pitch_rad: f64,
    /// Maximum pitch [rad].
    pub max_pitch_rad: f64,
    /// Maximum pitch rate, if limited [rad/s].
    pub max_pitch_rate_rad_s: Option<f64>,
    /// Controller sample time, if discrete [s].
    pub sample_time_s: Option<f64>,
    /// Where these values came from.
    pub source: String,
}

impl PitchController {
    /// Scheduled (kp [s], ki [1], kd [s^2]) at pitch `pitch_rad`, linear between the table
    /// angles and constant outside them.
    pub fn gains_at(&self, pitch_rad: f64) -> (f64, f64, f64) {
        let x = &self.schedule_pitch_rad;
        let n = x.len();
        if n == 0 {
            return (0.0, 0.0, 0.0);
        }
        if n == 1 || pitch_rad <= x[0] {
            return (
                self.schedule_kp_s[0],
                self.schedule_ki[0],
                self.schedule_kd_s2[0],
            );
        }
        if pitch_rad >= x[n - 1] {
            return (
                self.schedule_kp_s[n - 1],
                self.schedule_ki[n - 1],
                self.schedule_kd_s2[n - 1],
            );
        }
        let j = x.partition_point(|&v| v <= pitch_rad).clamp(1, n - 1);
        let t = (pitch_rad - x[j - 1]) / (x[j] - x[j - 1]);
        let lerp = |v: &[f64]| v[j - 1] + t * (v[j] - v[j - 1]);
        (
            lerp(&self.schedule_kp_s),
            lerp(&self.schedule_ki),
            lerp(&self.schedule_kd_s2),
        )
    }
}

/// Tower data for the fore-aft model, in ElastoDyn's form.
///
/// Mode shapes are `φ(x) = Σ_{i=2..6} c_i x^i`, `x = (h − base)/(tower_height − base)`,
/// normalised so that φ(1) = 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tower {
    /// Tower-top height above ground (ElastoDyn `TowerHt`) [m].
    pub tower_height_m: f64,
    /// Tower-base height above ground (ElastoDyn `TowerBsHt`) [m].
    pub tower_base_height_m: f64,
    /// Vertical distance tower top to shaft (ElastoDyn `Twr2Shft`) [m].
    pub tower_top_to_shaft_m: f64,
    /// Station height fractions of the flexible tower, 0..1 increasing [1].
    pub station_height_fraction: Vec<f64>,
    /// Mass per length at each station (with `AdjTwMa`) [kg/m].
    pub mass_density_kg_m: Vec<f64>,
    /// Fore-aft bending stiffness EI at each station (with `AdjFASt`) [N m^2].
    pub fa_stiffness_n_m2: Vec<f64>,
    /// First fore-aft mode coefficients c_2..c_6 (`TwFAM1Sh`) [1].
    pub fa_mode1_coefficients: [f64; 5],
    /// Second fore-aft mode coefficients c_2..c_6 (`TwFAM2Sh`) [1].
    pub fa_mode2_coefficients: [f64; 5],
    /// Modal stiffness tuners of the two fore-aft modes (`FAStTunr`) [1].
    pub fa_stiffness_tuner: [f64; 2],
    /// Structural damping ratios of the two fore-aft modes (`TwrFADmp` / 100) [1].
    pub fa_damping_ratio: [f64; 2],
    /// Number of elements ElastoDyn integrates over (`TwrNodes`) [1].
    pub elastodyn_nodes: usize,
    /// Tower-top mass: nacelle + hub + blades + yaw bearing [kg].
    pub top_mass_kg: f64,
    /// Rotor mass: hub + blades [kg].
    pub rotor_mass_kg: f64,
    /// Rotor centre of mass from the tower top: downwind, vertical (apex, moved along the
    /// shaft by the blades' coned CM offset) [m].
    pub rotor_cm_m: [f64; 2],
    /// Rotor inertia about a horizontal diametral axis through its CM, ½ of the blades'
    /// polar inertia (no hub share) [kg m^2].
    pub rotor_nodding_inertia_kg_m2: f64,
    /// Nacelle mass [kg].
    pub nacelle_mass_kg: f64,
    /// Nacelle centre of mass from the tower top: downwind, lateral, vertical (`NacCM*n`) [m].
    pub nacelle_cm_m: [f64; 3],
}

impl Turbine {
    /// Names of the built-in turbines.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTINS.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in turbine by name (`nrel-5mw`, `windpact-1.5mw`).
    pub fn builtin(name: &str) -> Result<Turbine, AeroError> {
        match BUILTINS.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => Turbine::from_json_str(text, n),
            None => Err(AeroError::UnknownTurbine {
                name: name.to_string(),
                builtins: Self::builtin_names().join(", "),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "not a built-in name"),
            }),
        }
    }

    /// A built-in turbine by name, or else a turbine JSON file at that path.
    pub fn load(name_or_path: &str) -> Result<Turbine, AeroError> {
        if BUILTINS.iter().any(|(n, _)| *n == name_or_path) {
            return Turbine::builtin(name_or_path);
        }
        let path = Path::new(name_or_path);
        match std::fs::read_to_string(path) {
            Ok(text) => Turbine::from_json_str(&text, name_or_path),
            Err(source) => Err(AeroError::UnknownTurbine {
                name: name_or_path.to_string(),
                builtins: Self::builtin_names().join(", "),
                source,
            }),
        }
    }

    /// Parse and validate turbine JSON; `origin` names the file in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Turbine, AeroError> {
        // Check the version first, so an old file gets a version error, not a field error.
        #[derive(Deserialize)]
        struct Version {
            schema_version: u32,
        }
        let v: Version = serde_json::from_str(text).map_err(|source| AeroError::Json {
            file: origin.to_string(),
            source,
        })?;
        if v.schema_version != SCHEMA_VERSION {
            return Err(AeroError::SchemaVersion {
                file: origin.to_string(),
                found: v.schema_version,
                supported: SCHEMA_VERSION,
            });
        }
        let t: Turbine = serde_json::from_str(text).map_err(|source| AeroError::Json {
            file: origin.to_string(),
            source,
        })?;
        t.validate()?;
        Ok(t)
    }

    /// Pretty JSON text (ends with a newline), the form shipped in `turbines/`.
    pub fn to_json_string(&self) -> String {
        // Serialising plain structs of numbers, strings and vectors cannot fail.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// An invalid-turbine error for `field`.
    fn bad(&self, field: &str, reason: String) -> AeroError {
        AeroError::InvalidTurbine {
            turbine: self.name.clone(),
            field: field.to_string(),
            reason,
        }
    }

    /// Refuse `v` of `field` unless it is finite and positive.
    fn positive(&self, field: &str, v: f64) -> Result<(), AeroError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.bad(field, format!("must be finite and > 0, is {v}")))
        }
    }

    /// Check internal consistency: table lengths, orderings, ranges, airfoil indices.
    pub fn validate(&self) -> Result<(), AeroError> {
        self.validate_rotor()?;
        self.validate_aero_models()?;
        self.validate_drivetrain_and_control()?;
        self.validate_tower()?;
        self.validate_blade_structure()
    }

    /// The rotor's size and blade stations.
    fn validate_rotor(&self) -> Result<(), AeroError> {
        let r = &self.rotor;
        if r.number_of_blades == 0 {
            return Err(self.bad("rotor.number_of_blades", "must be at least 1".into()));
        }
        self.positive("rotor.rotor_radius_m", r.rotor_radius_m)?;
        if !(r.hub_radius_m >= 0.0 && r.hub_radius_m < r.rotor_radius_m) {
            return Err(self.bad(
                "rotor.hub_radius_m",
                format!("must be in [0, rotor_radius_m), is {}", r.hub_radius_m),
            ));
        }
        if r.blade.len() < 2 {
            return Err(self.bad("rotor.blade", "needs at least 2 stations".into()));
        }
        for (i, s) in r.blade.iter().enumerate() {
            if i > 0 && s.radius_m <= r.blade[i - 1].radius_m {
                return Err(self.bad(
                    &format!("rotor.blade[{i}].radius_m"),
                    format!(
                        "radii must increase ({} after {})",
                        s.radius_m,
                        r.blade[i - 1].radius_m
                    ),
                ));
            }
            if s.radius_m < r.hub_radius_m - 1e-9 || s.radius_m > r.rotor_radius_m + 1e-9 {
                return Err(self.bad(
                    &format!("rotor.blade[{i}].radius_m"),
                    format!("{} is outside [hub_radius_m, rotor_radius_m]", s.radius_m),
                ));
            }
            self.positive(&format!("rotor.blade[{i}].chord_m"), s.chord_m)?;
            if !s.twist_rad.is_finite() {
                return Err(self.bad(&format!("rotor.blade[{i}].twist_rad"), "not finite".into()));
            }
            if !s.prebend_m.is_finite() {
                return Err(self.bad(&format!("rotor.blade[{i}].prebend_m"), "not finite".into()));
            }
            if s.airfoil >= self.airfoils.len() {
                return Err(self.bad(
                    &format!("rotor.blade[{i}].airfoil"),
                    format!(
                        "index {} but only {} airfoils",
                        s.airfoil,
                        self.airfoils.len()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The airfoils and the unsteady-aerodynamics and dynamic-inflow models.
    fn validate_aero_models(&self) -> Result<(), AeroError> {
        for (i, p) in self.airfoils.iter().enumerate() {
            p.validate().map_err(|reason| {
                self.bad(&format!("airfoils[{i}] ({})", p.name), reason.to_string())
            })?;
        }
        if let Some(ua) = &self.unsteady_aero {
            if ua.ua_mod != 3 {
                return Err(self.bad(
                    "unsteady_aero.ua_mod",
                    format!(
                        "only 3 (Beddoes-Leishman, Minnema/Pierce) is implemented, is {}",
                        ua.ua_mod
                    ),
                ));
            }
            self.positive("unsteady_aero.speed_of_sound_m_s", ua.speed_of_sound_m_s)?;
            if let Some((i, p)) = self
                .airfoils
                .iter()
                .enumerate()
                .find(|(_, p)| p.unsteady.is_none())
            {
                return Err(self.bad(
                    &format!("airfoils[{i}] ({}).unsteady", p.name),
                    "missing: the unsteady airfoil model needs every airfoil's coefficients".into(),
                ));
            }
        }
        if let Some(di) = &self.dynamic_inflow {
            match di.dbemt_mod {
                1 => self.positive("dynamic_inflow.tau1_const_s", di.tau1_const_s)?,
                2 => {}
                m => {
                    return Err(self.bad(
                        "dynamic_inflow.dbemt_mod",
                        format!("only 1 (constant tau1) and 2 (time-dependent tau1) are implemented, is {m}"),
                    ))
                }
            }
        }
        Ok(())
    }

    /// The drivetrain, the operating ratings and the pitch controller's schedule.
    fn validate_drivetrain_and_control(&self) -> Result<(), AeroError> {
        let d = &self.drivetrain;
        self.positive("drivetrain.gearbox_ratio", d.gearbox_ratio)?;
        for (f, v) in [
            ("drivetrain.gearbox_efficiency", d.gearbox_efficiency),
            ("drivetrain.generator_efficiency", d.generator_efficiency),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(self.bad(f, format!("must be in (0, 1], is {v}")));
            }
        }
        self.positive("drivetrain.rotor_inertia_kg_m2", d.rotor_inertia_kg_m2)?;
        let o = &self.operation;
        self.positive("operation.rated_power_w", o.rated_power_w)?;
        self.positive(
            "operation.rated_rotor_speed_rad_s",
            o.rated_rotor_speed_rad_s,
        )?;
        let pc = &self.pitch_controller;
        let n = pc.schedule_pitch_rad.len();
        if n == 0
            || pc.schedule_kp_s.len() != n
            || pc.schedule_ki.len() != n
            || pc.schedule_kd_s2.len() != n
        {
            return Err(self.bad(
                "pitch_controller.schedule_*",
                format!(
                    "schedule columns must be non-empty and of equal length (pitch {}, kp {}, ki {}, kd {})",
                    n,
                    pc.schedule_kp_s.len(),
                    pc.schedule_ki.len(),
                    pc.schedule_kd_s2.len()
                ),
            ));
        }
        if pc.schedule_pitch_rad.windows(2).any(|w| w[1] <= w[0]) {
            return Err(self.bad(
                "pitch_controller.schedule_pitch_rad",
                "must increase".into(),
            ));
        }
        Ok(())
    }

    /// The tower's stations and first fore-aft mode.
    fn validate_tower(&self) -> Result<(), AeroError> {
        let t = &self.tower;
        self.positive(
            "tower.tower_height_m",
            t.tower_height_m - t.tower_base_height_m,
        )?;
        let m = t.station_height_fraction.len();
        if m < 2 || t.mass_density_kg_m.len() != m || t.fa_stiffness_n_m2.len() != m {
            return Err(self.bad(
                "tower.station_*",
                format!(
                    "need >= 2 stations and equal column lengths (fraction {}, mass {}, EI {})",
                    m,
                    t.mass_density_kg_m.len(),
                    t.fa_stiffness_n_m2.len()
                ),
            ));
        }
        let f = &t.station_height_fraction;
        if f[0].abs() > 1e-9 || (f[m - 1] - 1.0).abs() > 1e-9 || f.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(self.bad(
                "tower.station_height_fraction",
                "must increase from 0 to 1".into(),
            ));
        }
        if t.elastodyn_nodes == 0 {
            return Err(self.bad("tower.elastodyn_nodes", "must be at least 1".into()));
        }
        let sum: f64 = t.fa_mode1_coefficients.iter().sum();
        if (sum - 1.0).abs() > 1e-3 {
            return Err(self.bad(
                "tower.fa_mode1_coefficients",
                format!("coefficients must sum to 1 (φ(1) = 1), sum is {sum}"),
            ));
        }
        self.positive("tower.top_mass_kg", t.top_mass_kg)?;
        Ok(())
    }

    /// The blades' structure, if the turbine has one.
    fn validate_blade_structure(&self) -> Result<(), AeroError> {
        let Some(b) = &self.rotor.blade_structure else {
            return Ok(());
        };
        let m = b.span_fraction.len();
        if m < 2
            || b.mass_density_kg_m.len() != m
            || b.flap_stiffness_n_m2.len() != m
            || b.structural_twist_rad.len() != m
        {
            return Err(self.bad(
                "rotor.blade_structure",
                format!(
                    "need >= 2 stations and equal column lengths (fraction {}, mass {}, EI {}, twist {})",
                    m,
                    b.mass_density_kg_m.len(),
                    b.flap_stiffness_n_m2.len(),
                    b.structural_twist_rad.len()
                ),
            ));
        }
        let f = &b.span_fraction;
        if f[0].abs() > 1e-9 || (f[m - 1] - 1.0).abs() > 1e-9 || f.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(self.bad(
                "rotor.blade_structure.span_fraction",
                "must increase from 0 to 1".into(),
            ));
        }
        for (field, col) in [
            ("mass_density_kg_m", &b.mass_density_kg_m),
            ("flap_stiffness_n_m2", &b.flap_stiffness_n_m2),
        ] {
            if let Some(v) = col.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(self.bad(
                    &format!("rotor.blade_structure.{field}"),
                    format!("must be finite and > 0, has {v}"),
                ));
            }
        }
        if let Some(v) = b
            .structural_twist_rad
            .iter()
            .find(|v| !v.is_finite() || v.abs() >= 1.6)
        {
            return Err(self.bad(
                "rotor.blade_structure.structural_twist_rad",
                format!("must be finite and within ±1.6 rad, has {v}"),
            ));
        }
        let sum: f64 = b.flap_mode1_coefficients.iter().sum();
        if (sum - 1.0).abs() > 1e-3 {
            return Err(self.bad(
                "rotor.blade_structure.flap_mode1_coefficients",
                format!("coefficients must sum to 1 (φ(1) = 1), sum is {sum}"),
            ));
        }
        self.positive(
            "rotor.blade_structure.flap_stiffness_tuner",
            b.flap_stiffness_tuner,
        )?;
        if !(b.flap_damping_ratio.is_finite() && (0.0..1.0).contains(&b.flap_damping_ratio)) {
            return Err(self.bad(
                "rotor.blade_structure.flap_damping_ratio",
                format!("must be in [0, 1), is {}", b.flap_damping_ratio),
            ));
        }
        if b.elastodyn_nodes == 0 {
            return Err(self.bad(
                "rotor.blade_structure.elastodyn_nodes",
                "must be at least 1".into(),
            ));
        }
        if !(b.tip_mass_kg.is_finite() && b.tip_mass_kg >= 0.0) {
            return Err(self.bad(
                "rotor.blade_structure.tip_mass_kg",
                format!("must be finite and >= 0, is {}", b.tip_mass_kg),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_and_validate() {
        for name in Turbine::builtin_names() {
            let t = Turbine::builtin(name).expect(name);
            assert_eq!(t.name, name);
            assert_eq!(t.schema_version, SCHEMA_VERSION);
        }
        let t = Turbine::load("nrel-5mw").expect("load by name");
        assert_eq!(t.rotor.number_of_blades, 3);
        assert!((t.rotor.rotor_radius_m - 63.0).abs() < 1e-12);
    }

    #[test]
    fn unknown_name_lists_builtins() {
        let e = Turbine::load("no-such-turbine").unwrap_err().to_string();
        assert!(
            e.contains("nrel-5mw") && e.contains("windpact-1.5mw"),
            "{e}"
        );
        assert!(Turbine::builtin("nrel5mw").is_err());
    }

    #[test]
    fn unknown_field_and_version_are_refused() {
        let t = Turbine::builtin("windpact-1.5mw").expect("builtin");
        let mut v: serde_json::Value = serde_json::from_str(&t.to_json_string()).expect("json");
        v["rotor"]["tip_radius"] = serde_json::json!(35.0);
        let e = Turbine::from_json_str(&v.to_string(), "x.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.json") && e.contains("tip_radius"), "{e}");
        let mut v: serde_json::Value = serde_json::from_str(&t.to_json_string()).expect("json");
        v["schema_version"] = serde_json::json!(99);
        let e = Turbine::from_json_str(&v.to_string(), "x.json").unwrap_err();
        assert!(matches!(e, AeroError::SchemaVersion { found: 99, .. }));
    }

    #[test]
    fn bad_airfoil_index_is_refused() {
        let mut t = Turbine::builtin("windpact-1.5mw").expect("builtin");
        t.rotor.blade[3].airfoil = 17;
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains("rotor.blade[3].airfoil"), "{e}");
    }

    #[test]
    fn load_from_path_roundtrips() {
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("t.json");
        std::fs::write(&p, t.to_json_string()).expect("write");
        let u = Turbine::load(p.to_str().expect("utf8")).expect("load path");
        assert_eq!(t, u);
    }

    #[test]
    fn gain_schedule_interpolates_and_holds() {
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let pc = &t.pitch_controller;
        let (kp0, _, _) = pc.gains_at(-1.0);
        assert_eq!(kp0, pc.schedule_kp_s[0]);
        let mid = 0.5 * (pc.schedule_pitch_rad[0] + pc.schedule_pitch_rad[1]);
        let (kp, ki, _) = pc.gains_at(mid);
        assert!((kp - 0.5 * (pc.schedule_kp_s[0] + pc.schedule_kp_s[1])).abs() < 1e-12);
        assert!((ki - 0.5 * (pc.schedule_ki[0] + pc.schedule_ki[1])).abs() < 1e-12);
    }
}
