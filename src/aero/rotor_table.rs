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

    /// Ct [1] at (λ [1], β [rad]), bilinear in the grid and clamped to its edges.
    pub fn ct_at(&self, tsr: f64, pitch_rad: f64) -> f64 {
        let cell = |axis: &[f64], x: f64| -> (usize, f64) {
            let n = axis.len();
            if n < 2 || x <= axis[0] {
                return (0, 0.0);
            }
            if x >= axis[n - 1] {
                return (n - 2, 1.0);
            }
            let j = axis.partition_point(|&a| a <= x).clamp(1, n - 1);
            (j - 1, (x - axis[j - 1]) / (axis[j] - axis[j - 1]))
        };
        if self.tsr.is_empty() || self.pitch_rad.is_empty() {
            return f64::NAN;
        }
        let (i, s) = cell(&self.tsr, tsr);
        let (j, t) = cell(&self.pitch_rad, pitch_rad);
        let i1 = (i + 1).min(self.tsr.len() - 1);
        let j1 = (j + 1).min(self.pitch_rad.len() - 1);
        let v = |jj: usize, ii: usize| self.ct[self.index(jj, ii)];
        (1.0 - t) * ((1.0 - s) * v(j, i) + s * v(j, i1))
            + t * ((1.0 - s) * v(j1, i) + s * v(j1, i1))
    }
}
