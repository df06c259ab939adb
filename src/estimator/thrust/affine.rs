//! A filter step's linear map, precomputed at construction and applied as one small
//! row-major matrix-vector product: `out = M v`.
//!
//! The steady-state filters' per-step work is fixed matrices times the state and the
//! measurement; combining them once (for example `A − K C` beside `K`) leaves one product
//! of a few rows per step, on flat slices, with no size checks or generic dispatch per
//! step (nalgebra's dynamic `gemv` costs more in set-up than in arithmetic at these
//! sizes).

use nalgebra::DMatrix;

/// A dense matrix stored row by row for [`RowMajor::apply`].
#[derive(Debug, Clone, PartialEq)]
pub struct RowMajor {
    rows: usize,
    cols: usize,
    /// `rows × cols` entries, row by row.
    data: Vec<f64>,
}

impl RowMajor {
    /// Copy `m` into row-major order.
    pub fn new(m: &DMatrix<f64>) -> Self {
        let (rows, cols) = m.shape();
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            data.extend(m.row(i).iter());
        }
        RowMajor { rows, cols, data }
    }

    /// `out[i] = Σ_j M[i, j] v[j]`, summed in column order. `v` holds at least `cols`
    /// values and `out` at least `rows`. Allocates nothing.
    #[inline]
    pub fn apply(&self, v: &[f64], out: &mut [f64]) {
        let v = &v[..self.cols];
        for (o, row) in out.iter_mut().zip(self.data.chunks_exact(self.cols)) {
            let mut s = 0.0;
            for (m, x) in row.iter().zip(v) {
                s += m * x;
            }
            *o = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn applies_the_matrix() {
        let m = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, -1.0, 0.5, 4.0]);
        let r = RowMajor::new(&m);
        let v = [2.0, -1.0, 0.5];
        let mut out = [0.0; 2];
        r.apply(&v, &mut out);
        let want = &m * nalgebra::DVector::from_column_slice(&v);
        assert_eq!(out, [want[0], want[1]]);
        assert_eq!((r.rows, r.cols), (2, 3));
    }
}
