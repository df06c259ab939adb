//! A filter step's linear map, precomputed at construction and applied as one small
//! matrix-vector product: `out = M v`.
//!
//! The steady-state filters' per-step work is fixed matrices times the state and the
//! measurement; combining them once (for example `A − K C` beside `K`) leaves one product
//! of a few rows per step, on flat slices, with no size checks or generic dispatch per
//! step (nalgebra's dynamic `gemv` costs more in set-up than in arithmetic at these
//! sizes).
//!
//! The matrix is stored column by column and the product is accumulated one column at a
//! time, `out = ((M₀ v₀ + M₁ v₁) + M₂ v₂) + …`: each row's sum is in column order (the
//! same bits as a row-by-row dot product), and the rows of one column are independent,
//! so with the number of rows fixed at compile time (up to 16: the filters of every
//! order up to 10 the identification offers, with a few outputs) the product is unrolled
//! and vectorised on stack accumulators.

use nalgebra::DMatrix;

/// A dense matrix stored column by column for [`StepMatrix::apply`].
#[derive(Debug, Clone, PartialEq)]
pub struct StepMatrix {
    rows: usize,
    cols: usize,
    /// `rows × cols` entries, column by column.
    data: Vec<f64>,
}

impl StepMatrix {
    /// Copy `m` (nalgebra's storage is column-major already).
    pub fn new(m: &DMatrix<f64>) -> Self {
        let (rows, cols) = m.shape();
        StepMatrix {
            rows,
            cols,
            data: m.as_slice().to_vec(),
        }
    }

    /// `out[i] = Σ_j M[i, j] v[j]`, summed in column order. `v` holds at least `cols`
    /// values and `out` at least `rows`. Allocates nothing.
    #[inline]
    pub fn apply(&self, v: &[f64], out: &mut [f64]) {
        macro_rules! fixed {
            ($($r:literal)*) => {
                match self.rows {
                    $($r => self.apply_fixed::<$r>(v, out),)*
                    _ => self.apply_any(v, out),
                }
            };
        }
        fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
    }

    /// [`StepMatrix::apply`] with `R` = `self.rows` rows, on stack accumulators.
    #[inline(always)]
    fn apply_fixed<const R: usize>(&self, v: &[f64], out: &mut [f64]) {
        let mut acc = [0.0; R];
        for (col, &x) in self.data.chunks_exact(R).zip(&v[..self.cols]) {
            for (a, m) in acc.iter_mut().zip(col) {
                *a += m * x;
            }
        }
        out[..R].copy_from_slice(&acc);
    }

    /// [`StepMatrix::apply`] for any size.
    fn apply_any(&self, v: &[f64], out: &mut [f64]) {
        let out = &mut out[..self.rows];
        out.fill(0.0);
        for (col, &x) in self.data.chunks_exact(self.rows).zip(&v[..self.cols]) {
            for (a, m) in out.iter_mut().zip(col) {
                *a += m * x;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every size, fixed or not, gives the bits of the row-by-row dot product.
    #[test]
    fn applies_the_matrix_in_column_order() {
        // 1..=16 rows take the fixed-size products, more the general loop.
        for rows in 1..=19 {
            for cols in 1..=7 {
                let m = DMatrix::from_fn(rows, cols, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
                let v: Vec<f64> = (0..cols).map(|j| (j as f64 * 1.3).cos() * 1e3).collect();
                let r = StepMatrix::new(&m);
                let mut out = vec![f64::NAN; rows + 1];
                r.apply(&v, &mut out);
                for (i, o) in out[..rows].iter().enumerate() {
                    let mut s = 0.0;
                    for (j, x) in v.iter().enumerate() {
                        s += m[(i, j)] * x;
                    }
                    assert_eq!(o.to_bits(), s.to_bits(), "{rows}×{cols}, row {i}");
                }
                assert!(out[rows].is_nan(), "{rows}×{cols}: wrote past the rows");
                assert_eq!((r.rows, r.cols), (rows, cols));
            }
        }
    }
}
