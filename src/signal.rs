//! Signal metrics and spectral estimates shared by the wind generator's checks, the
//! calibration and the demo.
//!
//! * `mean`, `std` (population, `1/n`), `rmse(a, b) = sqrt(mean((a − b)²))`, `mae`;
//! * `correlation`: Pearson's `ρ = Σ(a − ā)(b − b̄) / sqrt(Σ(a − ā)² Σ(b − b̄)²)`;
//! * `cross_correlation_peak` / `lag_s`: Pearson's ρ between `estimate[n + k]` and `truth[n]`
//!   over their overlap for every lag `|k| ≤ K`; the lag of the largest ρ, refined by the vertex
//!   of the parabola through the peak and its two neighbours,
//!   `δ = (ρ₋ − ρ₊) / (2 (ρ₋ − 2ρ₀ + ρ₊))`. The lag is positive when the estimate lags (is
//!   late on) the truth: `estimate(t) ≈ truth(t − lag)`;
//! * Welch estimates: segments of `M` samples with 50 % overlap, each with its mean removed and
//!   a periodic Hann window `w[n] = ½ (1 − cos(2πn / M))`; with `X_s`, `Y_s` the segment DFTs,
//!   the one-sided densities are `P_xy(f_k) = c_k mean_s(conj(X_s) Y_s) dt / Σ w²`, with `c_k = 2`
//!   except at DC and Nyquist (`c_k = 1`), at `f_k = k / (M dt)`, `k = 0 … M/2`. Then
//!   `∫ P_xx df` is the variance (up to the window's leakage and the removed means);
//! * `coherence`: the IEC (not squared) coherence `|P_xy| / sqrt(P_xx P_yy)`. A Welch estimate
//!   from `K` segments is biased upwards where the true coherence is small, about
//!   `|γ̂|² ≈ |γ|² + (1 − |γ|²) / K`.

use rustfft::{num_complex::Complex, FftPlanner};

/// Errors of the signal helpers.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SignalError {
    /// An input series is empty (or too short for the operation).
    #[error("series `{name}` has {len} samples, need at least {need}")]
    TooShort {
        /// Which argument.
        name: &'static str,
        /// Its length.
        len: usize,
        /// The least length accepted.
        need: usize,
    },
    /// Two series that must match in length do not.
    #[error("series lengths differ: `{a}` has {len_a} samples, `{b}` has {len_b}")]
    LengthMismatch {
        /// First argument.
        a: &'static str,
        /// Its length.
        len_a: usize,
        /// Second argument.
        b: &'static str,
        /// Its length.
        len_b: usize,
    },
    /// A parameter is out of range.
    #[error("parameter `{name}` = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What would be accepted.
        expected: &'static str,
    },
    /// A series contains NaN or infinity.
    #[error("series `{name}` has a non-finite value at index {index}")]
    NonFinite {
        /// Which argument.
        name: &'static str,
        /// Index of the first bad sample.
        index: usize,
    },
    /// A correlation is undefined because a series is constant.
    #[error("series `{name}` is constant, its correlation is undefined")]
    ZeroVariance {
        /// Which argument.
        name: &'static str,
    },
}

fn check(name: &'static str, x: &[f64], need: usize) -> Result<(), SignalError> {
    if x.len() < need {
        return Err(SignalError::TooShort {
            name,
            len: x.len(),
            need,
        });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFinite { name, index }),
        None => Ok(()),
    }
}

fn check_pair(a: &[f64], b: &[f64], need: usize) -> Result<(), SignalError> {
    check("a", a, need)?;
    check("b", b, need)?;
    if a.len() != b.len() {
        return Err(SignalError::LengthMismatch {
            a: "a",
            len_a: a.len(),
            b: "b",
            len_b: b.len(),
        });
    }
    Ok(())
}

fn mean_unchecked(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Arithmetic mean.
pub fn mean(x: &[f64]) -> Result<f64, SignalError> {
    check("x", x, 1)?;
    Ok(mean_unchecked(x))
}

/// Population standard deviation `sqrt(mean((x − x̄)²))`.
pub fn std(x: &[f64]) -> Result<f64, SignalError> {
    check("x", x, 1)?;
    let m = mean_unchecked(x);
    Ok((x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt())
}

/// Root-mean-square difference `sqrt(mean((a − b)²))`.
pub fn rmse(a: &[f64], b: &[f64]) -> Result<f64, SignalError> {
    check_pair(a, b, 1)?;
    let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    Ok((s / a.len() as f64).sqrt())
}

/// Mean absolute difference `mean(|a − b|)`.
pub fn mae(a: &[f64], b: &[f64]) -> Result<f64, SignalError> {
    check_pair(a, b, 1)?;
    Ok(a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64)
}

/// Pearson correlation of two equally long slices, `None` if either is constant.
fn pearson(a: &[f64], b: &[f64]) -> Result<f64, SignalError> {
    let (ma, mb) = (mean_unchecked(a), mean_unchecked(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if saa <= 0.0 {
        return Err(SignalError::ZeroVariance { name: "a" });
    }
    if sbb <= 0.0 {
        return Err(SignalError::ZeroVariance { name: "b" });
    }
    Ok(sab / (saa * sbb).sqrt())
}

/// Pearson correlation coefficient of `a` and `b` [-].
pub fn correlation(a: &[f64], b: &[f64]) -> Result<f64, SignalError> {
    check_pair(a, b, 2)?;
    pearson(a, b)
}

/// Peak of the lagged correlation between an estimate and the truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagPeak {
    /// Lag at the peak, positive when the estimate lags the truth [s].
    pub lag_s: f64,
    /// Correlation at the peak (parabola vertex) [-].
    pub correlation: f64,
}

/// Lag and peak correlation between `estimate` and `truth` sampled at `dt_s` [s], searching
/// lags up to `max_lag_s` [s] either way (at most half the record).
pub fn cross_correlation_peak(
    estimate: &[f64],
    truth: &[f64],
    dt_s: f64,
    max_lag_s: f64,
) -> Result<LagPeak, SignalError> {
    check("estimate", estimate, 4)?;
    check("truth", truth, 4)?;
    if estimate.len() != truth.len() {
        return Err(SignalError::LengthMismatch {
            a: "estimate",
            len_a: estimate.len(),
            b: "truth",
            len_b: truth.len(),
        });
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(SignalError::InvalidParameter {
            name: "dt_s",
            value: dt_s,
            expected: "a finite value > 0",
        });
    }
    let n = estimate.len();
    let max_k = n / 2;
    if !(max_lag_s.is_finite() && max_lag_s >= 0.0 && (max_lag_s / dt_s).round() as usize <= max_k)
    {
        return Err(SignalError::InvalidParameter {
            name: "max_lag_s",
            value: max_lag_s,
            expected: "a value in [0, half the record length]",
        });
    }
    let k_max = (max_lag_s / dt_s).round() as i64;
    let rho = |k: i64| -> Result<f64, SignalError> {
        let ku = k.unsigned_abs() as usize;
        if k >= 0 {
            pearson(&estimate[ku..], &truth[..n - ku])
        } else {
            pearson(&estimate[..n - ku], &truth[ku..])
        }
    };
    let values: Vec<f64> = (-k_max..=k_max).map(rho).collect::<Result<_, _>>()?;
    let (imax, &r0) = values
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .ok_or(SignalError::TooShort {
            name: "estimate",
            len: n,
            need: 4,
        })?;
    let mut lag = imax as f64 - k_max as f64;
    let mut peak = r0;
    if imax > 0 && imax + 1 < values.len() {
        let (rm, rp) = (values[imax - 1], values[imax + 1]);
        let den = rm - 2.0 * r0 + rp;
        if den < 0.0 {
            let delta = 0.5 * (rm - rp) / den;
            lag += delta;
            peak = r0 - 0.25 * (rm - rp) * delta;
        }
    }
    Ok(LagPeak {
        lag_s: lag * dt_s,
        correlation: peak,
    })
}

/// Lag [s] at which the correlation of `estimate` with `truth` peaks, positive when the
/// estimate lags the truth; see [`cross_correlation_peak`].
pub fn lag_s(
    estimate: &[f64],
    truth: &[f64],
    dt_s: f64,
    max_lag_s: f64,
) -> Result<f64, SignalError> {
    cross_correlation_peak(estimate, truth, dt_s, max_lag_s).map(|p| p.lag_s)
}

/// Welch cross-spectral density `P_xy` (one-sided) of `x` and `y` at `dt_s` [s] with segments
/// of `segment_len` samples: `(freq_hz, csd)` in [unit_x·unit_y/Hz].
pub fn welch_csd(
    x: &[f64],
    y: &[f64],
    dt_s: f64,
    segment_len: usize,
) -> Result<(Vec<f64>, Vec<Complex<f64>>), SignalError> {
    let (f, [_, _, pxy]) = welch_all(x, y, dt_s, segment_len)?;
    Ok((f, pxy))
}

/// Welch power spectral density (one-sided) of `x` sampled at `dt_s` [s], Hann segments of
/// `segment_len` samples with 50 % overlap: `(freq_hz, psd)` in [unit²/Hz].
pub fn welch_psd(
    x: &[f64],
    dt_s: f64,
    segment_len: usize,
) -> Result<(Vec<f64>, Vec<f64>), SignalError> {
    let (f, [pxx, _, _]) = welch_all(x, x, dt_s, segment_len)?;
    Ok((f, pxx.into_iter().map(|c| c.re).collect()))
}

/// Welch estimate of the IEC coherence `|P_xy| / sqrt(P_xx P_yy)` [-]: `(freq_hz, coherence)`
/// (0 where either density vanishes).
pub fn coherence(
    x: &[f64],
    y: &[f64],
    dt_s: f64,
    segment_len: usize,
) -> Result<(Vec<f64>, Vec<f64>), SignalError> {
    let (f, [pxx, pyy, pxy]) = welch_all(x, y, dt_s, segment_len)?;
    let coh = pxx
        .iter()
        .zip(&pyy)
        .zip(&pxy)
        .map(|((a, b), c)| {
            let d = (a.re * b.re).sqrt();
            if d > 0.0 {
                c.norm() / d
            } else {
                0.0
            }
        })
        .collect();
    Ok((f, coh))
}

/// `P_xx`, `P_yy`, `P_xy` on the Welch frequencies.
#[allow(clippy::type_complexity)]
fn welch_all(
    x: &[f64],
    y: &[f64],
    dt_s: f64,
    m: usize,
) -> Result<(Vec<f64>, [Vec<Complex<f64>>; 3]), SignalError> {
    if m < 4 {
        return Err(SignalError::InvalidParameter {
            name: "segment_len",
            value: m as f64,
            expected: "at least 4 samples",
        });
    }
    check("x", x, m)?;
    check("y", y, m)?;
    if x.len() != y.len() {
        return Err(SignalError::LengthMismatch {
            a: "x",
            len_a: x.len(),
            b: "y",
            len_b: y.len(),
        });
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(SignalError::InvalidParameter {
            name: "dt_s",
            value: dt_s,
            expected: "a finite value > 0",
        });
    }
    let hop = m / 2;
    let window: Vec<f64> = (0..m)
        .map(|i| 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / m as f64).cos()))
        .collect();
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(m);
    let nk = m / 2 + 1;
    let mut acc = [
        vec![Complex::new(0.0, 0.0); nk],
        vec![Complex::new(0.0, 0.0); nk],
        vec![Complex::new(0.0, 0.0); nk],
    ];
    let mut bx = vec![Complex::new(0.0, 0.0); m];
    let mut by = vec![Complex::new(0.0, 0.0); m];
    let mut scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let mut segments = 0usize;
    let mut start = 0;
    while start + m <= x.len() {
        for (buf, s) in [
            (&mut bx, &x[start..start + m]),
            (&mut by, &y[start..start + m]),
        ] {
            let mu = mean_unchecked(s);
            for ((b, v), w) in buf.iter_mut().zip(s).zip(&window) {
                *b = Complex::new((v - mu) * w, 0.0);
            }
            fft.process_with_scratch(buf, &mut scratch);
        }
        for k in 0..nk {
            acc[0][k] += bx[k].norm_sqr();
            acc[1][k] += by[k].norm_sqr();
            acc[2][k] += bx[k].conj() * by[k];
        }
        segments += 1;
        start += hop;
    }
    let base = dt_s / (w2 * segments as f64);
    for a in acc.iter_mut() {
        for (k, v) in a.iter_mut().enumerate() {
            let one_sided = if k == 0 || (m.is_multiple_of(2) && k == m / 2) {
                1.0
            } else {
                2.0
            };
            *v *= base * one_sided;
        }
    }
    let freq = (0..nk).map(|k| k as f64 / (m as f64 * dt_s)).collect();
    Ok((freq, acc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::StandardNormal;

    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| r.sample::<f64, _>(StandardNormal)).collect()
    }

    #[test]
    fn basic_metrics_known_values() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [2.0, 2.0, 2.0, 6.0];
        assert_eq!(mean(&a).unwrap(), 2.5);
        assert!((std(&a).unwrap() - 1.25f64.sqrt()).abs() < 1e-15);
        assert!((rmse(&a, &b).unwrap() - (6.0f64 / 4.0).sqrt()).abs() < 1e-15);
        assert_eq!(mae(&a, &b).unwrap(), 1.0);
        let c: Vec<f64> = a.iter().map(|x| -3.0 * x + 7.0).collect();
        assert!((correlation(&a, &c).unwrap() + 1.0).abs() < 1e-14);
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert!(matches!(mean(&[]), Err(SignalError::TooShort { .. })));
        assert!(matches!(
            rmse(&[1.0], &[1.0, 2.0]),
            Err(SignalError::LengthMismatch { .. })
        ));
        assert_eq!(
            correlation(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]),
            Err(SignalError::ZeroVariance { name: "a" })
        );
        assert_eq!(
            std(&[1.0, f64::NAN]),
            Err(SignalError::NonFinite {
                name: "x",
                index: 1
            })
        );
        assert!(welch_psd(&[0.0; 10], 0.1, 16).is_err());
        assert!(welch_psd(&[0.0; 100], -0.1, 16).is_err());
        assert!(lag_s(&[0.0; 10], &[0.0; 10], 0.1, 100.0).is_err());
    }

    #[test]
    fn white_noise_psd_is_flat_at_2_sigma2_dt() {
        let dt = 0.02;
        let x = noise(1 << 16, 1);
        let (f, p) = welch_psd(&x, dt, 256).unwrap();
        assert_eq!(f.len(), 129);
        assert!((f[1] - 1.0 / (256.0 * dt)).abs() < 1e-12);
        let inner = &p[2..127];
        let avg = inner.iter().sum::<f64>() / inner.len() as f64;
        assert!((avg / (2.0 * dt) - 1.0).abs() < 0.02, "{avg}");
        for v in inner {
            assert!((v / (2.0 * dt) - 1.0).abs() < 0.25, "{v}");
        }
    }

    #[test]
    fn sine_power_integrates_to_its_variance() {
        let dt = 0.01;
        let m = 512;
        // Frequency on a bin: amplitude 3, variance 4.5.
        let f0 = 20.0 / (m as f64 * dt);
        let x: Vec<f64> = (0..8192)
            .map(|i| 3.0 * (std::f64::consts::TAU * f0 * i as f64 * dt).sin())
            .collect();
        let (f, p) = welch_psd(&x, dt, m).unwrap();
        let df = f[1] - f[0];
        let total: f64 = p.iter().sum::<f64>() * df;
        assert!((total - 4.5).abs() < 1e-6, "{total}");
        let kmax = (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
        assert_eq!(kmax, 20);
    }

    #[test]
    fn coherence_of_mixed_noise_matches_theory() {
        // y = c x + sqrt(1 − c²) n: coherence c at every frequency.
        let c = 0.6;
        let x = noise(1 << 15, 2);
        let n = noise(1 << 15, 3);
        let y: Vec<f64> = x
            .iter()
            .zip(&n)
            .map(|(a, b)| c * a + (1.0 - c * c).sqrt() * b)
            .collect();
        let (_, coh) = coherence(&x, &y, 0.1, 128).unwrap();
        let avg = coh[1..64].iter().sum::<f64>() / 63.0;
        // 511 segments: bias of |γ̂|² about (1 − c²) / 511 ≈ 0.001.
        assert!((avg - c).abs() < 0.02, "{avg}");
        let (_, same) = coherence(&x, &x, 0.1, 128).unwrap();
        assert!(same[1..64].iter().all(|v| (v - 1.0).abs() < 1e-12));
    }

    /// Smooth signal: a few sines, evaluated at shifted times (exact fractional delay).
    fn smooth(t: f64) -> f64 {
        (0.37 * t).sin() + 0.5 * (1.1 * t + 0.3).sin() + 0.3 * (2.3 * t + 1.0).cos()
    }

    #[test]
    fn lag_finds_fractional_delay_with_sign() {
        let dt = 0.1;
        let delay = 0.537; // 5.37 samples
        let truth: Vec<f64> = (0..3000).map(|i| smooth(i as f64 * dt)).collect();
        let late: Vec<f64> = (0..3000).map(|i| smooth(i as f64 * dt - delay)).collect();
        let p = cross_correlation_peak(&late, &truth, dt, 3.0).unwrap();
        assert!((p.lag_s - delay).abs() < 0.01, "{p:?}");
        assert!(p.correlation > 0.999);
        let early = lag_s(&truth, &late, dt, 3.0).unwrap();
        assert!((early + delay).abs() < 0.01, "{early}");
        // Correlation at zero lag is lower than at the peak.
        assert!(correlation(&late, &truth).unwrap() < p.correlation);
    }
}
