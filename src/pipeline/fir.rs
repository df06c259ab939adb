//! The linear bound: a causal FIR filter from the last [`WINDOW_S`] of the measured
//! signals to the thrust, fitted by ridge-regularised least squares.
//!
//! A steady-state Kalman filter is itself a causal linear filter of its inputs, so this
//! plain regression is the reference the thrust estimator should reach on the same
//! signals and the same cross-record split. Regressors: each input signal at the lags
//! `0, s, 2s, …` up to [`WINDOW_S`] (`s` = [`TAP_STRIDE`] samples), standardised over
//! the training records; the penalty `λ` multiplies the identity on the standardised
//! regressors (unit diagonal), so one grid suits every signal set.
//!
//! Training accumulates one Gram matrix per record ([`FirGram::of`]); a
//! leave-one-record-out fold sums the others, so each record is read once.

use nalgebra::{DMatrix, DVector};

/// Length of the filter's memory [s].
pub const WINDOW_S: f64 = 2.0;
/// Samples between two taps [samples] (at 80 Hz: 0.05 s, 41 taps over 2 s).
pub const TAP_STRIDE: usize = 4;
/// The ridge penalties tried (on standardised regressors) [1].
pub const PENALTIES: [f64; 9] = [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1];

/// Sums over the usable rows of one or more records: `X'X`, `X'y`, `Σx`, `Σy`, the count.
#[derive(Debug, Clone, PartialEq)]
pub struct FirGram {
    xtx: DMatrix<f64>,
    xty: DVector<f64>,
    sx: DVector<f64>,
    sy: f64,
    n: usize,
    taps: usize,
}

/// A fitted causal FIR filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Fir {
    /// Weights, one per (signal, tap), signal-major [thrust unit / signal unit].
    weights: DVector<f64>,
    /// Intercept [thrust unit].
    intercept: f64,
    taps: usize,
    /// The ridge penalty used [1].
    pub penalty: f64,
}

/// Number of taps at sample time `dt_s` [s].
pub fn taps(dt_s: f64) -> usize {
    ((WINDOW_S / dt_s / TAP_STRIDE as f64).round() as usize).max(1) + 1
}

fn first_row(taps: usize) -> usize {
    (taps - 1) * TAP_STRIDE
}

fn fill_row(inputs: &[&[f64]], taps: usize, k: usize, row: &mut [f64]) {
    for (j, x) in inputs.iter().enumerate() {
        for t in 0..taps {
            row[j * taps + t] = x[k - t * TAP_STRIDE];
        }
    }
}

impl FirGram {
    /// The sums of one record: `inputs` (equal lengths) against `target`.
    pub fn of(inputs: &[&[f64]], target: &[f64], taps: usize) -> FirGram {
        let d = inputs.len() * taps;
        let mut g = FirGram {
            xtx: DMatrix::zeros(d, d),
            xty: DVector::zeros(d),
            sx: DVector::zeros(d),
            sy: 0.0,
            n: 0,
            taps,
        };
        let k0 = first_row(taps);
        let n = target.len();
        if n <= k0 {
            return g;
        }
        const CHUNK: usize = 2048;
        let mut k = k0;
        let mut row = vec![0.0; d];
        while k < n {
            let m = CHUNK.min(n - k);
            let mut x = DMatrix::<f64>::zeros(m, d);
            let mut y = DVector::<f64>::zeros(m);
            for r in 0..m {
                fill_row(inputs, taps, k + r, &mut row);
                for (c, &v) in row.iter().enumerate() {
                    x[(r, c)] = v;
                }
                y[r] = target[k + r];
            }
            g.xtx.gemm_tr(1.0, &x, &x, 1.0);
            g.xty.gemv_tr(1.0, &x, &y, 1.0);
            for c in 0..d {
                g.sx[c] += x.column(c).sum();
            }
            g.sy += y.sum();
            g.n += m;
            k += m;
        }
        g
    }

    /// The sums of several records together.
    pub fn sum<'a>(grams: impl IntoIterator<Item = &'a FirGram>) -> Option<FirGram> {
        let mut it = grams.into_iter();
        let mut acc = it.next()?.clone();
        for g in it {
            acc.xtx += &g.xtx;
            acc.xty += &g.xty;
            acc.sx += &g.sx;
            acc.sy += g.sy;
            acc.n += g.n;
        }
        Some(acc)
    }

    /// Fit with ridge penalty `penalty` on the standardised regressors; `None` if there
    /// are no rows or the system is singular.
    pub fn fit(&self, penalty: f64) -> Option<Fir> {
        if self.n < 2 {
            return None;
        }
        let n = self.n as f64;
        let mu = &self.sx / n;
        let ybar = self.sy / n;
        let c = &self.xtx / n - &mu * mu.transpose();
        let cy = &self.xty / n - &mu * ybar;
        let d = c.nrows();
        let sd: DVector<f64> = DVector::from_iterator(d, (0..d).map(|i| c[(i, i)].max(0.0).sqrt()));
        let inv: DVector<f64> = sd.map(|s| if s > 0.0 { 1.0 / s } else { 0.0 });
        let mut cs = DMatrix::zeros(d, d);
        for i in 0..d {
            for j in 0..d {
                cs[(i, j)] = c[(i, j)] * inv[i] * inv[j];
            }
            cs[(i, i)] += penalty;
        }
        let cys = cy.component_mul(&inv);
        let bs = cs.cholesky()?.solve(&cys);
        let weights = bs.component_mul(&inv);
        let intercept = ybar - mu.dot(&weights);
        Some(Fir {
            weights,
            intercept,
            taps: self.taps,
            penalty,
        })
    }
}

impl Fir {
    /// Filter `inputs` (the same signals, in the same order, as the fit): one estimate
    /// per sample; the first samples, before the window is full, repeat the first full one.
    pub fn predict(&self, inputs: &[&[f64]]) -> Vec<f64> {
        let n = inputs.first().map_or(0, |x| x.len());
        let k0 = first_row(self.taps);
        let mut out = vec![f64::NAN; n];
        let mut row = vec![0.0; self.weights.len()];
        for (k, o) in out.iter_mut().enumerate().skip(k0) {
            fill_row(inputs, self.taps, k, &mut row);
            *o = self.intercept
                + row
                    .iter()
                    .zip(self.weights.iter())
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
        }
        if n > k0 {
            let first = out[k0];
            out[..k0].fill(first);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_causal_filter_and_pools_records() {
        // y[k] = 2 + 3 x[k] - x[k - 4] (taps at stride 4), with x pseudo-random.
        let mk = |seed: u64, n: usize| -> (Vec<f64>, Vec<f64>) {
            let mut s = seed;
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                })
                .collect();
            let y = (0..n)
                .map(|k| 2.0 + 3.0 * x[k] - if k >= 4 { x[k - 4] } else { 0.0 })
                .collect();
            (x, y)
        };
        let (x1, y1) = mk(1, 3000);
        let (x2, y2) = mk(2, 3000);
        let taps = 3;
        let g1 = FirGram::of(&[&x1], &y1, taps);
        let g2 = FirGram::of(&[&x2], &y2, taps);
        let fir = FirGram::sum([&g1, &g2]).unwrap().fit(1e-9).unwrap();
        let yhat = fir.predict(&[&x1]);
        let err = (8..3000)
            .map(|k| (yhat[k] - y1[k]).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "max error {err}");
        // A heavy penalty shrinks the weights towards zero: the estimate tends to the mean.
        let flat = FirGram::sum([&g1, &g2]).unwrap().fit(1e6).unwrap();
        let spread = flat.predict(&[&x1])[8..]
            .iter()
            .fold(0.0f64, |m, v| m.max((v - 2.0).abs()));
        assert!(spread < 0.01, "spread {spread}");
    }
}
