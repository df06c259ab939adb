//! Wind from thrust: inverting `T / (½ρπR⁴ω²) = Ct(λ, β)/λ²` for the tip-speed ratio
//! λ, then `v = ωR/λ`.
//!
//! Two kinds, selected in the calibration file: [`Mlp`] (the paper's network, with the
//! [`Domain`] it was trained on) and [`TableInverter`] (exact inversion of a Ct table,
//! the reference for every learned inverter).

pub mod domain;
pub mod error;
pub mod mlp;
pub mod table;

pub use domain::Domain;
pub use error::InverterError;
pub use mlp::Mlp;
pub use table::TableInverter;

use serde::{Deserialize, Serialize};

/// An inverter as stored in the calibration file (`"kind": "mlp"` or `"table"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Inverter {
    /// A one-hidden-layer tanh network and the domain it was trained on.
    Mlp {
        /// The network's weights and scaling.
        network: Mlp,
        /// Where the network may be trusted.
        domain: Domain,
    },
    /// Exact inversion of a Ct table.
    Table(TableInverter),
}

/// Result of one inversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inversion {
    /// Tip-speed ratio λ [1] (from the clamped input when outside the domain).
    pub tip_speed_ratio: f64,
    /// True when the input was inside the valid domain.
    pub inside: bool,
}

impl Inverter {
    /// Check the inverter's data and prepare derived tables; `Err` names the field.
    pub fn prepare(&mut self) -> Result<(), InverterError> {
        match self {
            Inverter::Mlp { network, domain } => {
                network.validate()?;
                domain.validate()
            }
            Inverter::Table(t) => t.prepare(),
        }
    }

    /// λ for normalised thrust `ratio` = T/(½ρπR⁴ω²) [1] and pitch [rad].
    /// Allocates nothing.
    pub fn invert(&self, ratio: f64, pitch_rad: f64) -> Inversion {
        match self {
            Inverter::Mlp { network, domain } => {
                let c = domain.clamp(ratio, pitch_rad);
                Inversion {
                    tip_speed_ratio: network.eval(c.ratio, c.pitch_rad),
                    inside: c.inside,
                }
            }
            Inverter::Table(t) => {
                let (l, _, inside) = t.invert(ratio, pitch_rad);
                Inversion {
                    tip_speed_ratio: l,
                    inside,
                }
            }
        }
    }
}
