//! Decimation with an anti-alias filter.
//!
//! A linear-phase FIR low-pass (Hamming-windowed sinc, `2h + 1` taps, `h = 8 q`) with
//! cut-off `f_c = 0.8 · 0.5 / q` cycles per sample (80 % of the new Nyquist frequency) and
//! unit DC gain, applied centred (zero phase), then every q-th sample is kept. Only
//! outputs whose window lies wholly inside the record are formed, so the `h` samples at
//! each end are lost and no edge transient enters the data:
//!
//! ```text
//! x_q[k] = Σ_{t=-h..h} w[t] x[h + q k - t],   k = 0, 1, ..., ⌊(N - 1 - 2h) / q⌋
//! ```
//!
//! The same filter applied to input and output keeps the input-output relation of an LTI
//! system (filtering commutes with it), so identification at the lower rate is consistent.

use std::f64::consts::PI;

/// Half-length h of the anti-alias filter for decimation factor q [samples].
pub fn filter_half_length(q: usize) -> usize {
    8 * q
}

/// Taps of the anti-alias filter for factor q (length `2h + 1`, sum 1).
pub fn anti_alias_taps(q: usize) -> Vec<f64> {
    let h = filter_half_length(q) as i64;
    let fc = 0.4 / q as f64;
    let len = (2 * h + 1) as f64;
    let mut w: Vec<f64> = (-h..=h)
        .map(|t| {
            let t = t as f64;
            let sinc = if t == 0.0 {
                2.0 * fc
            } else {
                (2.0 * PI * fc * t).sin() / (PI * t)
            };
            let hamming = 0.54 + 0.46 * (2.0 * PI * t / (len - 1.0)).cos();
            sinc * hamming
        })
        .collect();
    let sum: f64 = w.iter().sum();
    w.iter_mut().for_each(|v| *v /= sum);
    w
}

/// Decimate `x` by `q` (anti-alias filtered). `q = 1` returns a copy. Returns an empty
/// vector when the record is shorter than the filter.
pub fn decimate(x: &[f64], q: usize) -> Vec<f64> {
    if q <= 1 {
        return x.to_vec();
    }
    let taps = anti_alias_taps(q);
    let h = filter_half_length(q);
    if x.len() < 2 * h + 1 {
        return Vec::new();
    }
    let count = (x.len() - 1 - 2 * h) / q + 1;
    (0..count)
        .map(|k| {
            let start = q * k; // window x[start ..= start + 2h], centred on start + h
            taps.iter()
                .zip(&x[start..=start + 2 * h])
                .map(|(w, v)| w * v)
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(f: f64, n: usize) -> Vec<f64> {
        (0..n).map(|k| (2.0 * PI * f * k as f64).sin()).collect()
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    #[test]
    fn passes_low_frequencies_and_removes_aliases() {
        let q = 4;
        // 0.02 cycles/sample is well inside the new band (Nyquist 0.125): kept, in phase.
        let x = sine(0.02, 4000);
        let xd = decimate(&x, q);
        let h = filter_half_length(q);
        let expected: Vec<f64> = (0..xd.len())
            .map(|k| (2.0 * PI * 0.02 * (h + q * k) as f64).sin())
            .collect();
        let err: Vec<f64> = xd.iter().zip(&expected).map(|(a, b)| a - b).collect();
        assert!(
            rms(&err) < 0.01 * rms(&expected),
            "passband error {}",
            rms(&err)
        );
        // 0.3 cycles/sample would alias onto 0.05 after decimation: must be suppressed.
        let alias = decimate(&sine(0.3, 4000), q);
        assert!(rms(&alias) < 0.005, "alias rms {}", rms(&alias));
    }

    #[test]
    fn lengths_and_identity() {
        assert_eq!(decimate(&[1.0, 2.0], 1), vec![1.0, 2.0]);
        assert!(decimate(&[1.0; 10], 2).is_empty());
        let x = vec![3.0; 200];
        let xd = decimate(&x, 2);
        assert_eq!(xd.len(), (200 - 1 - 32) / 2 + 1);
        assert!(xd.iter().all(|v| (v - 3.0).abs() < 1e-12));
    }
}
