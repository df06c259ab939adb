//! The Gram matrix of the block-Hankel data matrix, formed from lagged correlations.
//!
//! With q = m + p signals `z = [u; y]` and horizon i, the data matrix of one record with
//! N samples has `j = N - 2i + 1` columns and the rows (Van Overschee & De Moor's order)
//!
//! ```text
//! H = [U_{0|2i-1}; Y_{0|2i-1}],   row (u_a, block r) = [u_a(r), u_a(r+1), ..., u_a(r+j-1)]
//! ```
//!
//! so `Up = U_{0|i-1}`, `Uf = U_{i|2i-1}`, `Yp`, `Yf` alike. Row order does not change any
//! projection used later. Every entry of `G = H H' / J` is a lagged correlation,
//!
//! ```text
//! G[(a, r1), (b, r1 + d)] = 1/J Σ_c z_a(c + r1) z_b(c + r1 + d) =: S_ab(d, r1) / J,
//! S_ab(d, r1 + 1) = S_ab(d, r1) - z_a(r1) z_b(r1 + d) + z_a(r1 + j) z_b(r1 + j + d),
//! ```
//!
//! so G costs `O(N q² 2i)` and never needs the j-wide matrix. Several records (experiments)
//! add their column sums; J is the total number of columns. A Cholesky factor `L` of G is
//! then the L of the LQ factorisation `H / sqrt(J) = L Q` (up to the signs of Q's rows).

use nalgebra::DMatrix;

/// One record of multi-input multi-output data, already scaled (zero mean, unit variance
/// is what [`super::identify`] supplies). Channels are stored one vector per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct MimoRecord {
    /// Inputs, `u[channel][sample]` [scaled input].
    pub u: Vec<Vec<f64>>,
    /// Outputs, `y[channel][sample]` [scaled output].
    pub y: Vec<Vec<f64>>,
}

impl MimoRecord {
    /// Number of samples (of the first channel; [`super::n4sid`] checks all agree).
    pub fn len(&self) -> usize {
        self.u
            .first()
            .or(self.y.first())
            .map(|c| c.len())
            .unwrap_or(0)
    }

    /// True if the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn signal(&self, s: usize) -> &[f64] {
        let m = self.u.len();
        if s < m {
            &self.u[s]
        } else {
            &self.y[s - m]
        }
    }
}

/// Row of signal `s` (inputs first, then outputs) at block row `r` in H.
fn row_index(s: usize, r: usize, m: usize, p: usize, horizon: usize) -> usize {
    if s < m {
        r * m + s
    } else {
        2 * horizon * m + r * p + (s - m)
    }
}

/// `G = H H' / J` for all records together, and the total number of columns J.
///
/// Records shorter than `2 i` contribute nothing (the caller refuses them first). All
/// records must have the same number of inputs and outputs and equal channel lengths.
pub fn hankel_gram(records: &[MimoRecord], horizon: usize) -> (DMatrix<f64>, usize) {
    let (m, p) = records
        .first()
        .map(|r| (r.u.len(), r.y.len()))
        .unwrap_or((0, 0));
    let q = m + p;
    let rows_per_signal = 2 * horizon;
    let nr = rows_per_signal * q;
    let mut g = DMatrix::<f64>::zeros(nr, nr);
    let mut total_columns = 0;
    for rec in records {
        let n = rec.len();
        if n < rows_per_signal {
            continue;
        }
        let j = n - rows_per_signal + 1;
        total_columns += j;
        for a in 0..q {
            let za = rec.signal(a);
            for b in 0..q {
                let zb = rec.signal(b);
                for d in 0..rows_per_signal {
                    // Lag 0 is symmetric in (a, b): compute it once.
                    if d == 0 && b < a {
                        continue;
                    }
                    let mut s: f64 = za[..j].iter().zip(&zb[d..d + j]).map(|(x, y)| x * y).sum();
                    for r1 in 0..rows_per_signal - d {
                        if r1 > 0 {
                            let k = r1 - 1;
                            s += za[k + j] * zb[k + j + d] - za[k] * zb[k + d];
                        }
                        let ia = row_index(a, r1, m, p, horizon);
                        let ib = row_index(b, r1 + d, m, p, horizon);
                        g[(ia, ib)] += s;
                        if ia != ib {
                            g[(ib, ia)] += s;
                        }
                    }
                }
            }
        }
    }
    if total_columns > 0 {
        g /= total_columns as f64;
    }
    (g, total_columns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The explicit j-wide data matrix, for checking only.
    fn hankel_explicit(records: &[MimoRecord], horizon: usize) -> DMatrix<f64> {
        let (m, p) = (records[0].u.len(), records[0].y.len());
        let q = m + p;
        let nr = 2 * horizon * q;
        let cols: Vec<usize> = records.iter().map(|r| r.len() + 1 - 2 * horizon).collect();
        let mut h = DMatrix::<f64>::zeros(nr, cols.iter().sum());
        let mut c0 = 0;
        for (rec, &j) in records.iter().zip(&cols) {
            for s in 0..q {
                for r in 0..2 * horizon {
                    for c in 0..j {
                        h[(row_index(s, r, m, p, horizon), c0 + c)] = rec.signal(s)[c + r];
                    }
                }
            }
            c0 += j;
        }
        h
    }

    #[test]
    fn gram_equals_explicit_hankel_product_for_two_records() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut rec = |n: usize| MimoRecord {
            u: (0..2)
                .map(|_| (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect())
                .collect(),
            y: (0..3)
                .map(|_| (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect())
                .collect(),
        };
        let records = vec![rec(57), rec(31)];
        let horizon = 4;
        let (g, j) = hankel_gram(&records, horizon);
        let h = hankel_explicit(&records, horizon);
        assert_eq!(j, h.ncols());
        let g_ref = &h * h.transpose() / j as f64;
        assert!(
            (&g - &g_ref).amax() < 1e-12,
            "max diff {}",
            (&g - &g_ref).amax()
        );
    }
}
