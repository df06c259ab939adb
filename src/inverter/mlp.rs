//! The paper's inverter network: two inputs, one hidden `tanh` layer, linear output.
//!
//! ```text
//! x̃_i = 2 (x_i - min_i) / (max_i - min_i) - 1            (inputs scaled to [-1, 1])
//! ỹ   = b2 + Σ_j w2_j tanh(b1_j + Σ_i W1_ji x̃_i)
//! λ   = min_out + (ỹ + 1) (max_out - min_out) / 2
//! ```
//!
//! Inputs are the normalised thrust `T / (½ρπR⁴ω²)` [1] and the pitch β [rad]; the
//! output is the tip-speed ratio λ [1]. Evaluation allocates nothing.

use super::InverterError;
use serde::{Deserialize, Serialize};

/// `tanh(x)` as `(1 − t)/(1 + t)` with `t = e^(−2|x|)`, signed as `x`, the exponential
/// evaluated inline (no call into libm) so that a block of neurons vectorises.
///
/// `e^z` for `z = −2|x| ∈ [−40, 0]` (|x| is capped at 20, where tanh rounds to ±1): the
/// reduction `z = k ln 2 + r`, `|r| ≤ ln 2 / 2` (Cody–Waite, `ln 2` in two parts), the
/// degree-13 Taylor polynomial of `e^r` (truncation below 5e-18 relative, Estrin's scheme), and `2^k` put
/// into the exponent bits. Measured against `f64::tanh` on [−20, 20] (test
/// `tanh_is_within_5e16_of_the_library_one`): within 5e-16 *absolute* everywhere; near 0
/// the *relative* error grows, which the network, a weighted sum of these values, does
/// not see. NaN stays NaN, ±∞ give ±1, −0 gives −0.
///
/// The offline trainer (`train::levenberg_marquardt`) evaluates the network through this
/// same function, so training and the FMU compute bit-identical activations.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    /// `1.5 · 2^52`: adding it rounds a number of magnitude < 2^51 to an integer, which
    /// then sits in the low bits of the sum.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    /// `ln 2` in two parts; `k · LN2_HI` is exact for |k| < 2^11.
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let a = x.abs();
    // `a > 20` is false for NaN, which then propagates through every step.
    let a = if a > 20.0 { 20.0 } else { a };
    let z = -2.0 * a;
    let kr = z * std::f64::consts::LOG2_E + ROUND;
    let k = kr - ROUND;
    let r = (z - k * LN2_HI) - k * LN2_LO;
    // e^r = Σ r^i / i!, i ≤ 13, by Estrin's scheme (pairs, then powers r², r⁴, r⁸): a
    // short dependency chain, where Horner's would be 13 multiply-adds long.
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q0 = (C[0] + C[1] * r) + (C[2] + C[3] * r) * r2;
    let q1 = (C[4] + C[5] * r) + (C[6] + C[7] * r) * r2;
    let q2 = (C[8] + C[9] * r) + (C[10] + C[11] * r) * r2;
    let q3 = C[12] + C[13] * r;
    let p = (q0 + q1 * r4) + (q2 + q3 * r4) * r8;
    // 2^k, k in [−58, 0]: the integer k is the difference of the bit patterns.
    let ki = kr.to_bits().wrapping_sub(ROUND.to_bits()) as i64;
    let scale = f64::from_bits((ki.wrapping_add(1023) as u64) << 52);
    let t = p * scale;
    ((1.0 - t) / (1.0 + t)).copysign(x)
}

/// Neurons evaluated together (one block of activations the compiler vectorises).
const BLOCK: usize = 4;

/// Weights and scaling of a one-hidden-layer tanh network with `N_IN` = 2 inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mlp {
    /// Lower end of each input's scaling range (maps to -1): `[ratio [1], pitch [rad]]`.
    pub input_min: [f64; 2],
    /// Upper end of each input's scaling range (maps to +1): `[ratio [1], pitch [rad]]`.
    pub input_max: [f64; 2],
    /// Output value that maps to -1 (tip-speed ratio) [1].
    pub output_min: f64,
    /// Output value that maps to +1 (tip-speed ratio) [1].
    pub output_max: f64,
    /// Hidden-layer weights, one row `[w_ratio, w_pitch]` per neuron (on scaled inputs).
    pub hidden_weights: Vec<[f64; 2]>,
    /// Hidden-layer biases, one per neuron.
    pub hidden_biases: Vec<f64>,
    /// Output weights, one per neuron.
    pub output_weights: Vec<f64>,
    /// Output bias.
    pub output_bias: f64,
}

impl Mlp {
    /// Number of hidden neurons.
    pub fn width(&self) -> usize {
        self.hidden_biases.len()
    }

    /// Scale a physical input vector to the network's [-1, 1] range.
    pub fn scale_inputs(&self, x: [f64; 2]) -> [f64; 2] {
        let mut s = [0.0; 2];
        for i in 0..2 {
            s[i] = 2.0 * (x[i] - self.input_min[i]) / (self.input_max[i] - self.input_min[i]) - 1.0;
        }
        s
    }

    /// Network output on already-scaled inputs, itself scaled ([-1, 1] over the
    /// training range).
    pub fn eval_scaled(&self, s: [f64; 2]) -> f64 {
        // Blocks of `BLOCK` neurons: the pre-activations, their tanh (independent, so
        // vectorised), then the output sum in neuron order (the order of the plain loop,
        // so the result does not depend on the blocking).
        let mut y = self.output_bias;
        let w = &self.hidden_weights;
        let b = &self.hidden_biases;
        let v = &self.output_weights;
        let n = b.len().min(w.len()).min(v.len());
        let mut j = 0;
        while j < n {
            let m = (n - j).min(BLOCK);
            let mut a = [0.0; BLOCK];
            for i in 0..m {
                a[i] = b[j + i] + w[j + i][0] * s[0] + w[j + i][1] * s[1];
            }
            let mut t = [0.0; BLOCK];
            for (t, &a) in t.iter_mut().zip(&a) {
                *t = tanh(a);
            }
            for i in 0..m {
                y += v[j + i] * t[i];
            }
            j += BLOCK;
        }
        y
    }

    /// Tip-speed ratio λ [1] for normalised thrust `ratio` [1] and pitch [rad].
    pub fn eval(&self, ratio: f64, pitch_rad: f64) -> f64 {
        let y = self.eval_scaled(self.scale_inputs([ratio, pitch_rad]));
        self.output_min + (y + 1.0) * 0.5 * (self.output_max - self.output_min)
    }

    /// Check the layer sizes agree and every number is finite; `Err` names the field
    /// (`network.…`) and the value.
    pub fn validate(&self) -> Result<(), InverterError> {
        let n = self.hidden_biases.len();
        if n == 0 {
            return Err(InverterError::size(
                "network.hidden_biases",
                0,
                1,
                "at least one hidden neuron",
            ));
        }
        let neurons = "one per neuron of network.hidden_biases";
        if self.hidden_weights.len() != n {
            let found = self.hidden_weights.len();
            return Err(InverterError::size(
                "network.hidden_weights",
                found,
                n,
                neurons,
            ));
        }
        if self.output_weights.len() != n {
            let found = self.output_weights.len();
            return Err(InverterError::size(
                "network.output_weights",
                found,
                n,
                neurons,
            ));
        }
        let finite = "must be finite";
        for (j, w) in self.hidden_weights.iter().enumerate() {
            for (i, &v) in w.iter().enumerate() {
                if !v.is_finite() {
                    let f = format!("network.hidden_weights[{j}][{i}]");
                    return Err(InverterError::value(f, v, finite));
                }
            }
        }
        for (name, v) in [
            ("hidden_biases", &self.hidden_biases),
            ("output_weights", &self.output_weights),
        ] {
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(InverterError::value(
                    format!("network.{name}[{j}]"),
                    v[j],
                    finite,
                ));
            }
        }
        if !self.output_bias.is_finite() {
            return Err(InverterError::value(
                "network.output_bias",
                self.output_bias,
                finite,
            ));
        }
        for i in 0..2 {
            let (lo, hi) = (self.input_min[i], self.input_max[i]);
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(InverterError::Interval {
                    min_field: format!("network.input_min[{i}]"),
                    min: lo,
                    max_field: format!("network.input_max[{i}]"),
                    max: hi,
                    order: "<",
                });
            }
        }
        let (lo, hi) = (self.output_min, self.output_max);
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(InverterError::Interval {
                min_field: "network.output_min".into(),
                min: lo,
                max_field: "network.output_max".into(),
                max: hi,
                order: "<",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn single_neuron_matches_formula() {
        let net = Mlp {
            input_min: [0.0, 0.0],
            input_max: [2.0, 1.0],
            output_min: 2.0,
            output_max: 12.0,
            hidden_weights: vec![[0.5, -0.25]],
            hidden_biases: vec![0.1],
            output_weights: vec![0.8],
            output_bias: -0.05,
        };
        net.validate().unwrap();
        // ratio 1.5 -> 0.5 scaled; pitch 0.25 -> -0.5 scaled.
        let y = -0.05 + 0.8 * (0.1_f64 + 0.5 * 0.5 + 0.25 * 0.5).tanh();
        assert_relative_eq!(
            net.eval(1.5, 0.25),
            2.0 + (y + 1.0) * 5.0,
            max_relative = 1e-14
        );
    }

    #[test]
    fn tanh_is_within_5e16_of_the_library_one() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1e-4; // [-20, 20], through 0 and both saturations
            worst = worst.max((tanh(x) - x.tanh()).abs());
        }
        assert!(worst <= 5e-16, "worst absolute error {worst:e}");
        // Relative, away from 0 (where |tanh| ≥ 0.46): a few ulp.
        let mut worst_rel: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1e-4;
            if x.abs() >= 0.5 {
                worst_rel = worst_rel.max(((tanh(x) - x.tanh()) / x.tanh()).abs());
            }
        }
        eprintln!("tanh: worst absolute {worst:e}, relative (|x| >= 0.5) {worst_rel:e}");
        assert!(worst_rel <= 1e-15, "worst relative error {worst_rel:e}");
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn blocked_evaluation_is_the_plain_sum() {
        // Any width, full and partial blocks: the same bits as the neuron-by-neuron sum.
        for width in 1..=13 {
            let f = |i: usize, k: f64| ((i as f64 + 1.0) * k).sin();
            let net = Mlp {
                input_min: [0.0, 0.0],
                input_max: [0.1, 0.5],
                output_min: 1.0,
                output_max: 16.0,
                hidden_weights: (0..width)
                    .map(|i| [3.0 * f(i, 0.7), 2.0 * f(i, 1.3)])
                    .collect(),
                hidden_biases: (0..width).map(|i| f(i, 0.3)).collect(),
                output_weights: (0..width).map(|i| 0.1 * f(i, 2.1)).collect(),
                output_bias: 0.05,
            };
            for s in [[-1.0, -1.0], [0.3, -0.7], [1.0, 0.2], [0.0, 0.0]] {
                let mut plain = net.output_bias;
                for j in 0..width {
                    let w = net.hidden_weights[j];
                    plain += net.output_weights[j]
                        * tanh(net.hidden_biases[j] + w[0] * s[0] + w[1] * s[1]);
                }
                assert_eq!(
                    net.eval_scaled(s).to_bits(),
                    plain.to_bits(),
                    "width {width}"
                );
            }
        }
    }

    #[test]
    fn mismatched_layers_are_refused() {
        let net = Mlp {
            input_min: [0.0, 0.0],
            input_max: [1.0, 1.0],
            output_min: 0.0,
            output_max: 1.0,
            hidden_weights: vec![[0.0, 0.0]; 3],
            hidden_biases: vec![0.0; 3],
            output_weights: vec![0.0; 2],
            output_bias: 0.0,
        };
        let err = net.validate().unwrap_err();
        assert_eq!(
            err,
            InverterError::size(
                "network.output_weights",
                2,
                3,
                "one per neuron of network.hidden_biases"
            )
        );
        assert!(err
            .to_string()
            .starts_with("network.output_weights has 2 entries, expected 3"));
        let mut bad = net.clone();
        bad.output_weights = vec![0.0; 3];
        bad.hidden_weights[1][0] = f64::NAN;
        let err = bad.validate().unwrap_err().to_string();
        assert_eq!(err, "network.hidden_weights[1][0] = NaN: must be finite");
    }
}
