//! Min-max scaling of the inputs `(r, β)` and the output λ to [-1, 1] (MATLAB's
//! `mapminmax`): `x̃ = 2 (x - min) / (max - min) - 1`.

use serde::{Deserialize, Serialize};

use super::{Dataset, TrainError};

/// Ranges mapped to [-1, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scaling {
    /// Lower ends of the input ranges `[ratio [1], pitch [rad]]`.
    pub input_min: [f64; 2],
    /// Upper ends of the input ranges `[ratio [1], pitch [rad]]`.
    pub input_max: [f64; 2],
    /// Lower end of the output (tip-speed ratio) range [1].
    pub output_min: f64,
    /// Upper end of the output (tip-speed ratio) range [1].
    pub output_max: f64,
}

/// `(lo, hi)` widened to a non-empty interval if `lo == hi`.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let d = 1e-3 * lo.abs().max(1.0);
        (lo - d, hi + d)
    }
}

impl Scaling {
    /// Ranges of a (validated, non-empty) dataset; a constant input gets a small range.
    pub fn of(ds: &Dataset) -> Result<Scaling, TrainError> {
        ds.validate()?;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for s in &ds.samples {
            for (k, v) in [s.ratio, s.pitch_rad, s.tsr].into_iter().enumerate() {
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
        let r = widen(lo[0], hi[0]);
        let p = widen(lo[1], hi[1]);
        let l = widen(lo[2], hi[2]);
        Ok(Scaling {
            input_min: [r.0, p.0],
            input_max: [r.1, p.1],
            output_min: l.0,
            output_max: l.1,
        })
    }

    /// Scaled inputs.
    pub fn inputs(&self, ratio: f64, pitch_rad: f64) -> [f64; 2] {
        let f = |x: f64, i: usize| {
            2.0 * (x - self.input_min[i]) / (self.input_max[i] - self.input_min[i]) - 1.0
        };
        [f(ratio, 0), f(pitch_rad, 1)]
    }

    /// Scaled output.
    pub fn output(&self, tsr: f64) -> f64 {
        2.0 * (tsr - self.output_min) / (self.output_max - self.output_min) - 1.0
    }

    /// Tip-speed ratio from a scaled output [1].
    pub fn unscale_output(&self, y: f64) -> f64 {
        self.output_min + (y + 1.0) * 0.5 * (self.output_max - self.output_min)
    }

    /// Half-range of the output: λ error = this × scaled error [1].
    pub fn output_half_range(&self) -> f64 {
        0.5 * (self.output_max - self.output_min)
    }
}
