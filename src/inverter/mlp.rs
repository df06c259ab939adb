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

/// Beyond ±`TANH_CLAMP` [`tanh`] holds its value there, 1 − 7.6e-11 (f64's tanh is 1 from
/// 19.06 on).
pub const TANH_CLAMP: f64 = 12.0;

/// The numerator `P(s)` of [`tanh`]'s rational approximation, in `s = x²`, lowest
/// power first.
const TANH_P: [f64; 6] = [
    0.999_999_893_721_399_5,
    0.135_205_781_468_131_92,
    0.003_672_184_952_571_191_4,
    2.427_106_320_663_599_2e-5,
    2.250_861_334_374_584e-8,
    -7.036_044_096_703_852e-12,
];

/// The denominator `Q(s)` of [`tanh`]'s rational approximation, lowest power first.
const TANH_Q: [f64; 5] = [
    1.0,
    0.468_538_720_594_741_16,
    0.026_518_853_788_062_513,
    3.600_598_068_405_335_4e-4,
    1.038_377_105_648_656_7e-6,
];

/// `tanh(x)` as a rational function: `x P(x²) / Q(x²)` of degree 11/8 on `x` clamped to
/// ±[`TANH_CLAMP`], the minimax fit of the absolute error on [0, 12] (Lawson-weighted
/// linearised least squares, `scripts/fit_tanh.py`).
///
/// Within 2.2e-8 of `f64::tanh` everywhere (measured in `tanh_is_within_2e8_of_the_library_one`),
/// odd to the bit, and NaN for NaN. In the inverter network, whose output weights
/// sum to |w₂| ≈ 250 on a λ scale of ±7.75 (the WindPACT default), that bounds the change
/// in λ by 4e-5, far below the network's own fit; over the shipped defaults' domains λ
/// moves by at most 1.6e-5 from the networks with f64's tanh (measured in
/// `the_rational_tanh_moves_the_shipped_networks_by_under_3e5`). No `exp` and no branch: the
/// network evaluates two neurons at a time in SSE2 lanes; a 10-neuron network takes 287
/// instructions, against 1008 with libm's `exp` (callgrind). The offline trainer
/// (`train::levenberg_marquardt`) evaluates the network through this same function, so
/// training and the FMU compute bit-identical activations.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    // `if`s rather than `clamp`, which would panic-check its bounds; NaN passes through.
    let x = if x > TANH_CLAMP { TANH_CLAMP } else { x };
    let x = if x < -TANH_CLAMP { -TANH_CLAMP } else { x };
    let s = x * x;
    let p = TANH_P[0]
        + s * (TANH_P[1] + s * (TANH_P[2] + s * (TANH_P[3] + s * (TANH_P[4] + s * TANH_P[5]))));
    let q = TANH_Q[0] + s * (TANH_Q[1] + s * (TANH_Q[2] + s * (TANH_Q[3] + s * TANH_Q[4])));
    x * p / q
}

/// Neurons evaluated together in [`Mlp::eval_scaled`]: the two f64 lanes of SSE2, the
/// baseline x86-64 vector (4 lanes measured 316 instructions per 10-neuron network, 2
/// lanes 287).
const LANES: usize = 2;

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
    ///
    /// The activations of `LANES` (2) neurons at a time are computed side by side (the
    /// compiler vectorises them); the output sums them in neuron order, so the result
    /// has the bits of the neuron-by-neuron sum.
    pub fn eval_scaled(&self, s: [f64; 2]) -> f64 {
        let neuron = |w: &[f64; 2], b: f64| tanh(b + w[0] * s[0] + w[1] * s[1]);
        let (w, b, v) = (
            self.hidden_weights.chunks_exact(LANES),
            self.hidden_biases.chunks_exact(LANES),
            self.output_weights.chunks_exact(LANES),
        );
        let (w_tail, b_tail, v_tail) = (w.remainder(), b.remainder(), v.remainder());
        let mut y = self.output_bias;
        for ((w, b), v) in w.zip(b).zip(v) {
            let mut a = [0.0; LANES];
            for ((a, w), &b) in a.iter_mut().zip(w).zip(b) {
                *a = neuron(w, b);
            }
            for (&a, &v) in a.iter().zip(v) {
                y += v * a;
            }
        }
        for ((w, &b), &v) in w_tail.iter().zip(b_tail).zip(v_tail) {
            y += v * neuron(w, b);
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
    use approx::assert_abs_diff_eq;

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
        // The activation is within 2.2e-8 of f64's tanh: λ within 0.8 · 5 times that.
        assert_abs_diff_eq!(
            net.eval(1.5, 0.25),
            2.0 + (y + 1.0) * 5.0,
            epsilon = 0.8 * 5.0 * 2.2e-8
        );
    }

    #[test]
    fn tanh_is_within_2e8_of_the_library_one() {
        let mut worst: f64 = 0.0;
        let mut worst_rel: f64 = 0.0;
        for i in -250_000..=250_000 {
            let x = i as f64 * 1e-4; // [-25, 25], through 0, the clamp and saturation
            let e = (tanh(x) - x.tanh()).abs();
            worst = worst.max(e);
            if x != 0.0 {
                worst_rel = worst_rel.max(e / x.tanh().abs());
            }
            assert_eq!(tanh(-x).to_bits(), (-tanh(x)).to_bits(), "odd at {x}");
        }
        eprintln!("tanh: worst absolute {worst:e}, relative {worst_rel:e}");
        // Measured 2.16e-8 absolute (at the fit's equioscillation points) and 1.1e-7
        // relative (near 0, where tanh x ≈ x).
        assert!(worst <= 2.2e-8, "worst absolute error {worst:e}");
        assert!(worst_rel <= 1.2e-7, "worst relative error {worst_rel:e}");
        for x in [f64::INFINITY, 1e300, 19.0] {
            assert!((tanh(x) - 1.0).abs() <= 2.2e-8, "tanh({x}) = {}", tanh(x));
            assert_eq!(tanh(x), tanh(TANH_CLAMP));
        }
        assert_eq!(tanh(f64::NEG_INFINITY), -tanh(TANH_CLAMP));
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
    }

    /// The shipped default calibrations' networks, trained with the `exp` form of tanh
    /// (within 5e-16 of f64's), evaluated with [`tanh`] and with f64's tanh over their
    /// domains: the tip-speed ratios differ by the measured bound below.
    #[test]
    fn the_rational_tanh_moves_the_shipped_networks_by_under_3e5() {
        for name in ["windpact-1.5mw", "nrel-5mw"] {
            let path = format!("{}/calibrations/{name}.json", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(&path).expect("a shipped calibration");
            let cal: serde_json::Value = serde_json::from_str(&text).expect("JSON");
            let inv: crate::inverter::Inverter =
                serde_json::from_value(cal["inverter"].clone()).expect("an inverter");
            let crate::inverter::Inverter::Mlp { network, domain } = inv else {
                panic!("{name}: the shipped inverter is an MLP");
            };
            let textbook = |ratio: f64, pitch: f64| {
                let s = network.scale_inputs([ratio, pitch]);
                let mut y = network.output_bias;
                for ((w, b), v) in network
                    .hidden_weights
                    .iter()
                    .zip(&network.hidden_biases)
                    .zip(&network.output_weights)
                {
                    y += v * (b + w[0] * s[0] + w[1] * s[1]).tanh();
                }
                network.output_min + (y + 1.0) * 0.5 * (network.output_max - network.output_min)
            };
            let mut worst: f64 = 0.0;
            for (i, &pitch) in domain.pitch_rad.iter().enumerate() {
                let (lo, hi) = (domain.ratio_min[i], domain.ratio_max[i]);
                for k in 0..=200 {
                    let ratio = lo + (hi - lo) * k as f64 / 200.0;
                    let d = (network.eval(ratio, pitch) - textbook(ratio, pitch)).abs();
                    worst = worst.max(d);
                }
            }
            eprintln!("{name}: largest tip-speed-ratio change {worst:e}");
            // Measured: 1.6e-5 (WindPACT), 2.4e-6 (NREL 5 MW).
            assert!(worst < 3e-5, "{name}: λ moved by {worst:e}");
        }
    }

    #[test]
    fn evaluation_is_the_neuron_sum() {
        // Any width: the same bits as the neuron-by-neuron sum the trainer computes.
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
