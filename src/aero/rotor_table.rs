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

/// How a computed rotor table matches a published one (say a ROSCO toolbox
/// `Cp_Ct_Cq.txt`) on the published grid: the check `rotor-table --compare` prints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableAgreement {
    /// Largest Cp of the published table [1].
    pub peak_cp_published: f64,
    /// Largest Cp of ours on the same grid [1].
    pub peak_cp: f64,
    /// Root-mean-square of `Ct_ours / Ct_published − 1` over the compared points [1].
    pub ct_relative_rms: f64,
    /// Grid points compared: λ in [`TableAgreement::TSR_RANGE`], pitch in
    /// [`TableAgreement::PITCH_RANGE_DEG`] and published Cp above
    /// [`TableAgreement::MIN_CP`].
    pub points: usize,
}

impl TableAgreement {
    /// Tip-speed ratios compared [1].
    pub const TSR_RANGE: std::ops::RangeInclusive<f64> = 4.0..=12.0;
    /// Pitch angles compared [deg].
    pub const PITCH_RANGE_DEG: std::ops::RangeInclusive<f64> = -1e-9..=20.0;
    /// Published Cp above which a point is compared (the operating surface) [1].
    pub const MIN_CP: f64 = 0.1;

    /// Compare `ours` with `published`; `None` unless both are on the same grid.
    pub fn of(ours: &RotorTable, published: &RotorTable) -> Option<TableAgreement> {
        if ours.tsr != published.tsr
            || ours.pitch_rad != published.pitch_rad
            || ours.cp.len() != published.cp.len()
            || ours.ct.len() != published.ct.len()
        {
            return None;
        }
        let peak = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mut points, mut sq) = (0usize, 0.0);
        for (ip, p) in published.pitch_rad.iter().enumerate() {
            for (it, l) in published.tsr.iter().enumerate() {
                let k = published.index(ip, it);
                if Self::TSR_RANGE.contains(l)
                    && Self::PITCH_RANGE_DEG.contains(&p.to_degrees())
                    && published.cp[k] > Self::MIN_CP
                {
                    points += 1;
                    sq += (ours.ct[k] / published.ct[k] - 1.0).powi(2);
                }
            }
        }
        Some(TableAgreement {
            peak_cp_published: peak(&published.cp),
            peak_cp: peak(&ours.cp),
            ct_relative_rms: if points > 0 {
                (sq / points as f64).sqrt()
            } else {
                f64::NAN
            },
            points,
        })
    }

    /// Relative difference of the peak Cp, ours against the published [1].
    pub fn peak_cp_difference(&self) -> f64 {
        self.peak_cp / self.peak_cp_published - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(cp: f64, ct: f64) -> RotorTable {
        let tsr = vec![2.0, 6.0, 10.0, 14.0];
        let pitch_rad: Vec<f64> = [0.0f64, 10.0, 25.0]
            .iter()
            .map(|d| d.to_radians())
            .collect();
        let n = tsr.len() * pitch_rad.len();
        RotorTable {
            tsr,
            pitch_rad,
            cp: vec![cp; n],
            ct: vec![ct; n],
            cq: vec![0.0; n],
        }
    }

    #[test]
    fn agreement_compares_ct_only_on_the_operating_surface() {
        let published = table(0.4, 0.8);
        let mut ours = table(0.41, 0.8);
        // A point outside λ 4-12 (λ = 2) and one beyond 20° of pitch: not compared.
        let (i, j, k) = (ours.index(0, 0), ours.index(2, 1), ours.index(1, 2));
        ours.ct[i] = 5.0;
        ours.ct[j] = 5.0;
        // One compared point 10 % high: λ 6 and 10 at 0° and 10° are the four compared.
        ours.ct[k] = 0.88;
        let a = TableAgreement::of(&ours, &published).unwrap();
        assert_eq!(a.points, 4);
        approx::assert_relative_eq!(a.ct_relative_rms, (0.01f64 / 4.0).sqrt(), epsilon = 1e-12);
        approx::assert_relative_eq!(a.peak_cp_difference(), 0.025, epsilon = 1e-12);
        // Published Cp at or below 0.1 leaves nothing to compare.
        let low = TableAgreement::of(&table(0.05, 0.8), &table(0.05, 0.8)).unwrap();
        assert_eq!(low.points, 0);
        assert!(low.ct_relative_rms.is_nan());
        // Another grid is refused.
        let mut other = table(0.4, 0.8);
        other.tsr[1] = 6.5;
        assert!(TableAgreement::of(&other, &published).is_none());
    }
}
