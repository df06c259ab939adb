//! Units as OpenFAST (and common tools) write them, and their SI factors.
//!
//! A value `x` in unit `u` is `x · f(u)` in SI, with `f` from the table below
//! (for example `rpm`: 2π/60 rad/s, `deg`: π/180 rad, `kN-m`: 1000 N·m). Unit strings
//! are matched ignoring ASCII case and surrounding brackets.

use std::f64::consts::PI;
use std::fmt;

/// The physical quantity a unit measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Force [N].
    Force,
    /// Moment or torque [N·m].
    Moment,
    /// Power [W].
    Power,
    /// Length or displacement [m].
    Length,
    /// Velocity [m/s].
    Velocity,
    /// Acceleration [m/s²].
    Acceleration,
    /// Angle [rad].
    Angle,
    /// Angular velocity [rad/s].
    AngularVelocity,
    /// Angular acceleration [rad/s²].
    AngularAcceleration,
    /// Time [s].
    Time,
    /// Dimensionless [1].
    Dimensionless,
}

impl Quantity {
    /// The SI unit of the quantity.
    pub fn si_unit(self) -> &'static str {
        match self {
            Quantity::Force => "N",
            Quantity::Moment => "N-m",
            Quantity::Power => "W",
            Quantity::Length => "m",
            Quantity::Velocity => "m/s",
            Quantity::Acceleration => "m/s^2",
            Quantity::Angle => "rad",
            Quantity::AngularVelocity => "rad/s",
            Quantity::AngularAcceleration => "rad/s^2",
            Quantity::Time => "s",
            Quantity::Dimensionless => "-",
        }
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Quantity::Force => "force",
            Quantity::Moment => "moment",
            Quantity::Power => "power",
            Quantity::Length => "length",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Angle => "angle",
            Quantity::AngularVelocity => "angular velocity",
            Quantity::AngularAcceleration => "angular acceleration",
            Quantity::Time => "time",
            Quantity::Dimensionless => "dimensionless",
        };
        write!(f, "{name} (SI {})", self.si_unit())
    }
}

const RPM: f64 = 2.0 * PI / 60.0;
const DEG: f64 = PI / 180.0;

/// (unit in lower case, quantity, SI factor).
const TABLE: &[(&str, Quantity, f64)] = &[
    ("n", Quantity::Force, 1.0),
    ("kn", Quantity::Force, 1e3),
    ("mn", Quantity::Force, 1e6),
    ("n-m", Quantity::Moment, 1.0),
    ("n*m", Quantity::Moment, 1.0),
    ("n.m", Quantity::Moment, 1.0),
    ("nm", Quantity::Moment, 1.0),
    ("n·m", Quantity::Moment, 1.0),
    ("kn-m", Quantity::Moment, 1e3),
    ("kn*m", Quantity::Moment, 1e3),
    ("kn.m", Quantity::Moment, 1e3),
    ("knm", Quantity::Moment, 1e3),
    ("kn·m", Quantity::Moment, 1e3),
    ("mn-m", Quantity::Moment, 1e6),
    ("mnm", Quantity::Moment, 1e6),
    ("w", Quantity::Power, 1.0),
    ("kw", Quantity::Power, 1e3),
    ("mw", Quantity::Power, 1e6),
    ("m", Quantity::Length, 1.0),
    ("mm", Quantity::Length, 1e-3),
    ("cm", Quantity::Length, 1e-2),
    ("km", Quantity::Length, 1e3),
    ("m/s", Quantity::Velocity, 1.0),
    ("km/h", Quantity::Velocity, 1.0 / 3.6),
    ("m/s^2", Quantity::Acceleration, 1.0),
    ("m/s2", Quantity::Acceleration, 1.0),
    ("m/s**2", Quantity::Acceleration, 1.0),
    ("m/s²", Quantity::Acceleration, 1.0),
    ("rad", Quantity::Angle, 1.0),
    ("deg", Quantity::Angle, DEG),
    ("°", Quantity::Angle, DEG),
    ("rad/s", Quantity::AngularVelocity, 1.0),
    ("rpm", Quantity::AngularVelocity, RPM),
    ("deg/s", Quantity::AngularVelocity, DEG),
    ("rad/s^2", Quantity::AngularAcceleration, 1.0),
    ("rad/s2", Quantity::AngularAcceleration, 1.0),
    ("deg/s^2", Quantity::AngularAcceleration, DEG),
    ("deg/s2", Quantity::AngularAcceleration, DEG),
    ("s", Quantity::Time, 1.0),
    ("sec", Quantity::Time, 1.0),
    ("-", Quantity::Dimensionless, 1.0),
    ("1", Quantity::Dimensionless, 1.0),
];

/// The quantity and SI factor of a unit string, if known.
pub fn parse_unit(unit: &str) -> Option<(Quantity, f64)> {
    let u = unit
        .trim()
        .trim_start_matches(['(', '['])
        .trim_end_matches([')', ']'])
        .trim()
        .to_lowercase();
    TABLE
        .iter()
        .find(|(name, _, _)| *name == u)
        .map(|&(_, q, f)| (q, f))
}

/// The factor turning values in `unit` into SI values of `quantity`, or `None` if the
/// unit is unknown or measures another quantity.
pub fn si_factor(unit: &str, quantity: Quantity) -> Option<f64> {
    parse_unit(unit).and_then(|(q, f)| (q == quantity).then_some(f))
}
