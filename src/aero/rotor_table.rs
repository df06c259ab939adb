//! Rotor performance surfaces Cp, Ct, Cq over tip-speed ratio and pitch.

use serde::{Deserialize, Serialize};

/// Steady rotor coefficients on a rectangular (λ, β) grid.
///
/// Values are stored `[i_pitch][i_tsr]`, flattened (`i_pitch * tsr.len() + i_tsr`),
/// the layout of ROSCO's `Cp_Ct_Cq` files (one row per TSR there, transposed here).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorTable {
    /// Tip-speed ratios λ = ωR/v, increasing [1].
    pub tsr: Vec<f64>,
    /// Blade pitch angles, increasing [rad].
    pub pitch_rad: Vec<f64>,
    /// Power coefficient Cp [1].
    pub cp: Vec<f64>,
    /// Thrust coefficient Ct [1].
    pub ct: Vec<f64>,
    /// Torque coefficient Cq [1].
    pub cq: Vec<f64>,
}

impl RotorTable {
    /// Flat index of (pitch index, tsr index).
    pub fn index(&self, i_pitch: usize, i_tsr: usize) -> usize {
        i_pitch * self.tsr.len() + i_tsr
    }
}
