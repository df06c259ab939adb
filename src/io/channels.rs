//! Signal roles: which channel of a record is the thrust, the tower-top deflection,
//! the rotor speed, …, with OpenFAST's names as defaults, user overrides, and
//! conversion to SI by the unit the file gives.
//!
//! Defaults, tried in order (first present wins):
//!
//! | role | channels | file unit → SI |
//! |---|---|---|
//! | `thrust` | `RtAeroFxh`, `RtFldFxh` (AeroDyn, aerodynamic), `RotThrust` (ElastoDyn) | N, kN → N |
//! | `tower_top_deflection` | `TTDspFA`, `YawBrTDxp` | m |
//! | `tower_top_velocity` | `YawBrTVxp` | m/s |
//! | `tower_top_acceleration` | `YawBrTAxp` | m/s² |
//! | `rotor_speed` | `RotSpeed`, `LSSTipVxa` | rpm → rad/s |
//! | `generator_speed` | `GenSpeed`, `HSShftV` | rpm → rad/s |
//! | `blade_pitch` | `BldPitch1`, `BlPitch1` | deg → rad |
//! | `wind_reference` | `RtVAvgxh` (rotor-averaged disc velocity), `Wind1VelX` | m/s |
//! | `hub_wind` | `Wind1VelX`, `WindVxi` | m/s |
//! | `generator_torque` | `GenTq`, `HSShftTq` | kN-m → N·m |
//! | `generator_power` | `GenPwr`, `HSShftPwr` | kW → W |
//! | `rotor_torque` | `RotTorq`, `LSShftTq` | kN-m → N·m |
//! | `aero_torque` | `RtAeroMxh`, `RtFldMxh` | N-m |
//! | `azimuth` | `Azimuth`, `LSSTipPxa` | deg → rad |
//! | `tower_base_moment` | `TwrBsMyt` | kN-m → N·m |
//! | `tower_top_shear` | `YawBrFxp` | kN → N |
//!
//! `RotThrust` is ElastoDyn's low-speed-shaft force: it includes the rotor weight
//! component along the tilted shaft (about 100 kN above the aerodynamic thrust for the
//! NREL 5 MW, 24 kN for the WindPACT 1.5 MW), so it is only a fallback.
//!
//! Overrides are strings `ROLE=NAME` or `ROLE=NAME[unit]` (the unit then replaces the
//! file's), for example `thrust=MyThrust` or `rotor_speed=Omega[rad/s]`.

use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;

use super::record::{Channel, Record};
use super::units::{parse_unit, Quantity};
use super::validate::check_finite;
use super::IoError;

/// What a signal means to the estimator, independent of the file's channel names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// Rotor thrust [N].
    Thrust,
    /// Tower-top fore-aft deflection [m].
    TowerTopDeflection,
    /// Tower-top fore-aft velocity [m/s].
    TowerTopVelocity,
    /// Tower-top fore-aft acceleration [m/s²].
    TowerTopAcceleration,
    /// Rotor (low-speed shaft) speed [rad/s].
    RotorSpeed,
    /// Generator (high-speed shaft) speed [rad/s].
    GeneratorSpeed,
    /// Blade pitch angle [rad].
    BladePitch,
    /// Reference (rotor-effective) wind speed, the estimation target [m/s].
    WindReference,
    /// Hub-height wind speed [m/s].
    HubWind,
    /// Generator torque [N·m].
    GeneratorTorque,
    /// Generator electrical power [W].
    GeneratorPower,
    /// Low-speed-shaft torque [N·m].
    RotorTorque,
    /// Aerodynamic rotor torque [N·m].
    AeroTorque,
    /// Rotor azimuth [rad].
    Azimuth,
    /// Tower-base fore-aft bending moment [N·m].
    TowerBaseMoment,
    /// Tower-top fore-aft shear force [N].
    TowerTopShear,
}

impl Role {
    /// Every role.
    pub const ALL: [Role; 16] = [
        Role::Thrust,
        Role::TowerTopDeflection,
        Role::TowerTopVelocity,
        Role::TowerTopAcceleration,
        Role::RotorSpeed,
        Role::GeneratorSpeed,
        Role::BladePitch,
        Role::WindReference,
        Role::HubWind,
        Role::GeneratorTorque,
        Role::GeneratorPower,
        Role::RotorTorque,
        Role::AeroTorque,
        Role::Azimuth,
        Role::TowerBaseMoment,
        Role::TowerTopShear,
    ];

    /// The name used in overrides (`tower_top_deflection`).
    pub fn name(self) -> &'static str {
        match self {
            Role::Thrust => "thrust",
            Role::TowerTopDeflection => "tower_top_deflection",
            Role::TowerTopVelocity => "tower_top_velocity",
            Role::TowerTopAcceleration => "tower_top_acceleration",
            Role::RotorSpeed => "rotor_speed",
            Role::GeneratorSpeed => "generator_speed",
            Role::BladePitch => "blade_pitch",
            Role::WindReference => "wind_reference",
            Role::HubWind => "hub_wind",
            Role::GeneratorTorque => "generator_torque",
            Role::GeneratorPower => "generator_power",
            Role::RotorTorque => "rotor_torque",
            Role::AeroTorque => "aero_torque",
            Role::Azimuth => "azimuth",
            Role::TowerBaseMoment => "tower_base_moment",
            Role::TowerTopShear => "tower_top_shear",
        }
    }

    /// The physical quantity of the role (its SI unit is the unit of [`Record::signal`]).
    pub fn quantity(self) -> Quantity {
        match self {
            Role::Thrust | Role::TowerTopShear => Quantity::Force,
            Role::TowerTopDeflection => Quantity::Length,
            Role::TowerTopVelocity | Role::WindReference | Role::HubWind => Quantity::Velocity,
            Role::TowerTopAcceleration => Quantity::Acceleration,
            Role::RotorSpeed | Role::GeneratorSpeed => Quantity::AngularVelocity,
            Role::BladePitch | Role::Azimuth => Quantity::Angle,
            Role::GeneratorTorque
            | Role::RotorTorque
            | Role::AeroTorque
            | Role::TowerBaseMoment => Quantity::Moment,
            Role::GeneratorPower => Quantity::Power,
        }
    }

    /// OpenFAST channel names for the role, in order of preference.
    pub fn default_channels(self) -> &'static [&'static str] {
        match self {
            Role::Thrust => &["RtAeroFxh", "RtFldFxh", "RotThrust"],
            Role::TowerTopDeflection => &["TTDspFA", "YawBrTDxp"],
            Role::TowerTopVelocity => &["YawBrTVxp"],
            Role::TowerTopAcceleration => &["YawBrTAxp"],
            Role::RotorSpeed => &["RotSpeed", "LSSTipVxa"],
            Role::GeneratorSpeed => &["GenSpeed", "HSShftV"],
            Role::BladePitch => &["BldPitch1", "BlPitch1"],
            Role::WindReference => &["RtVAvgxh", "Wind1VelX"],
            Role::HubWind => &["Wind1VelX", "WindVxi"],
            Role::GeneratorTorque => &["GenTq", "HSShftTq"],
            Role::GeneratorPower => &["GenPwr", "HSShftPwr"],
            Role::RotorTorque => &["RotTorq", "LSShftTq"],
            Role::AeroTorque => &["RtAeroMxh", "RtFldMxh"],
            Role::Azimuth => &["Azimuth", "LSSTipPxa"],
            Role::TowerBaseMoment => &["TwrBsMyt"],
            Role::TowerTopShear => &["YawBrFxp"],
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

fn squash(s: &str) -> String {
    s.chars()
        .filter(|c| !matches!(c, '_' | '-' | ' '))
        .flat_map(char::to_lowercase)
        .collect()
}

impl FromStr for Role {
    type Err = IoError;

    /// Parses a role name, ignoring case and `_`/`-` (`tower_top_deflection`,
    /// `TowerTopDeflection`), plus the short forms `pitch`, `wind`, `deflection`.
    fn from_str(s: &str) -> Result<Role, IoError> {
        let k = squash(s);
        let short = match k.as_str() {
            "pitch" => Some(Role::BladePitch),
            "wind" => Some(Role::WindReference),
            "deflection" => Some(Role::TowerTopDeflection),
            _ => None,
        };
        short
            .or_else(|| Role::ALL.iter().copied().find(|r| squash(r.name()) == k))
            .ok_or_else(|| IoError::BadOverride {
                text: s.to_string(),
                reason: format!(
                    "unknown role; known roles: {}",
                    Role::ALL.map(|r| r.name()).join(", ")
                ),
            })
    }
}

/// Where a role's values come from: candidate channel names and, optionally, a unit
/// that replaces the file's.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Channel names tried in order.
    pub names: Vec<String>,
    /// Unit to assume instead of the file's, if given.
    pub unit: Option<String>,
}

/// Channel choice per role: OpenFAST defaults (the `Default`), with user overrides.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChannelMap {
    overrides: HashMap<Role, Selection>,
}

impl ChannelMap {
    /// The map of OpenFAST defaults with the given overrides (`ROLE=NAME` or
    /// `ROLE=NAME[unit]`) applied in order.
    pub fn with_overrides<S: AsRef<str>>(overrides: &[S]) -> Result<ChannelMap, IoError> {
        let mut m = ChannelMap::default();
        for o in overrides {
            m.apply(o.as_ref())?;
        }
        Ok(m)
    }

    /// Applies one override `ROLE=NAME` or `ROLE=NAME[unit]`.
    pub fn apply(&mut self, text: &str) -> Result<(), IoError> {
        let bad = |reason: &str| IoError::BadOverride {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (role, rhs) = text
            .split_once('=')
            .ok_or_else(|| bad("expected ROLE=NAME or ROLE=NAME[unit]"))?;
        if role.trim().is_empty() {
            return Err(bad("missing role before '='"));
        }
        let role: Role = role.trim().parse().map_err(|e| match e {
            IoError::BadOverride { reason, .. } => bad(&reason),
            other => other,
        })?;
        let rhs = rhs.trim();
        let (name, unit) = match rhs.find('[') {
            Some(i) => {
                let unit = rhs[i + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| bad("unit must be closed by ']' at the end"))?
                    .trim();
                if unit.is_empty() {
                    return Err(bad("empty unit in brackets"));
                }
                (rhs[..i].trim(), Some(unit.to_string()))
            }
            None => (rhs, None),
        };
        if name.is_empty() {
            return Err(bad("missing channel name after '='"));
        }
        if name.contains(|c: char| c.is_whitespace() || c == '=' || c == ']') {
            return Err(bad("channel name contains white space, '=' or ']'"));
        }
        if let Some(u) = &unit {
            if parse_unit(u).is_none_or(|(q, _)| q != role.quantity()) {
                return Err(bad(&format!(
                    "unit {u:?} is not a known unit of {}",
                    role.quantity()
                )));
            }
        }
        self.set(
            role,
            Selection {
                names: vec![name.to_string()],
                unit,
            },
        );
        Ok(())
    }

    /// Replaces the selection of one role.
    pub fn set(&mut self, role: Role, selection: Selection) {
        self.overrides.insert(role, selection);
    }

    /// The selection for a role (the override if any, else the OpenFAST defaults).
    pub fn selection(&self, role: Role) -> Selection {
        self.overrides
            .get(&role)
            .cloned()
            .unwrap_or_else(|| Selection {
                names: role
                    .default_channels()
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
                unit: None,
            })
    }
}

/// The channel chosen for a role, and how to bring it to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved<'a> {
    /// The channel.
    pub channel: &'a Channel,
    /// Its unit (the override's, if one was given).
    pub unit: &'a str,
    /// Factor from that unit to SI.
    pub si_factor: f64,
    /// True when the channel is not the first candidate (a fallback was used).
    pub fallback: bool,
}

impl Record {
    /// Finds the channel playing `role` under `map`, checking its unit.
    pub fn resolve<'a>(&'a self, role: Role, map: &'a ChannelMap) -> Result<Resolved<'a>, IoError> {
        let sel = map.selection(role);
        let found = sel
            .names
            .iter()
            .enumerate()
            .find_map(|(i, n)| self.channel(n).map(|c| (i, c)));
        let (i, channel) = found.ok_or_else(|| IoError::MissingChannel {
            path: self.path.clone(),
            role: role.name().to_string(),
            tried: sel.names.clone(),
        })?;
        let unit: &str = match map.overrides.get(&role).and_then(|s| s.unit.as_deref()) {
            Some(u) => u,
            None => &channel.unit,
        };
        let si_factor = parse_unit(unit)
            .and_then(|(q, f)| (q == role.quantity()).then_some(f))
            .ok_or_else(|| IoError::BadUnit {
                path: self.path.clone(),
                channel: channel.name.clone(),
                unit: unit.to_string(),
                expected: role.quantity().to_string(),
            })?;
        Ok(Resolved {
            channel,
            unit,
            si_factor,
            fallback: i > 0,
        })
    }

    /// The values of the channel playing `role`, in SI units; fails if no channel
    /// matches, the unit is wrong, or a value is NaN or infinite.
    pub fn signal(&self, role: Role, map: &ChannelMap) -> Result<Vec<f64>, IoError> {
        let r = self.resolve(role, map)?;
        check_finite(self, &r.channel.name, &r.channel.values)?;
        Ok(r.channel.values.iter().map(|v| v * r.si_factor).collect())
    }
}
