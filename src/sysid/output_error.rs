//! Output-error least squares for B, D and the initial states, with A and C fixed.
//!
//! Given A and C, the free-run output of every record r is linear in B, D and the record's
//! initial state x0_r:
//!
//! ```text
//! y[k] = C A^k x0_r + Σ_a Σ_j B[j,a] (C Z_a[k])[:, j] + Σ_a D[:, a] u_a[k],
//! Z_a[k+1] = A Z_a[k] + I u_a[k],  Z_a[0] = 0   (n×n per input a)
//! ```
//!
//! Z_a[k] = Σ_j A^j u_a[k-1-j] is a polynomial in A, so it commutes with A, and the
//! regressors `R_a = C Z_a` (p×n) follow `R_a[k+1] = R_a[k] A + u_a[k] C`: p n² work per
//! sample and input instead of n³.
//!
//! so `min Σ_r Σ_k |y[k] - ŷ[k]|²` is a linear least-squares problem, solved here through
//! its normal equations (n m + p m + n R unknowns for R records). Unlike the
//! state-sequence regression of Algorithm 1, it is unbiased for coloured (for example
//! turbulent-thrust) inputs in open loop whenever A and C are, and it fits the free-run
//! response, hence the static gain, directly. It is the B, D step of the
//! shift-invariance variant (MOESP / robust N4SID family).

use super::error::SysIdError;
use super::gram::MimoRecord;
use nalgebra::{DMatrix, DVector};

/// The output-error fit: B, D and how well the free run fits.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputErrorFit {
    /// Input matrix (n×m).
    pub b: DMatrix<f64>,
    /// Feed-through (p×m), zero if it was forced.
    pub d: DMatrix<f64>,
    /// Mean square free-run output error per output sample (each record from its fitted
    /// initial state), in the units of the records' outputs.
    pub mse: f64,
}

/// B (n×m) and D (p×m, zero if `zero_d`) minimising the free-run output error over all
/// records, each with its own fitted initial state.
pub fn fit_b_d(
    records: &[MimoRecord],
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    zero_d: bool,
) -> Result<OutputErrorFit, SysIdError> {
    let n = a.nrows();
    let p = c.nrows();
    let m = records.first().map(|r| r.u.len()).unwrap_or(0);
    let nb = n * m;
    let nd = if zero_d { 0 } else { p * m };
    let nx = n * records.len();
    let np = nb + nd + nx;
    let mut normal = DMatrix::<f64>::zeros(np, np);
    let mut rhs = DVector::<f64>::zeros(np);
    let mut phi = vec![0.0; np];
    let (mut yty, mut count) = (0.0, 0usize);
    let mut active: Vec<usize> = Vec::with_capacity(nb + nd + n);
    // rr[a] is R_a = C Z_a (p×n), rn the next value.
    let mut rr = vec![DMatrix::<f64>::zeros(p, n); m];
    let mut rn = DMatrix::<f64>::zeros(p, n);
    for (r, rec) in records.iter().enumerate() {
        rr.iter_mut().for_each(|ra| ra.fill(0.0));
        let mut cak = c.clone(); // C A^k
        let mut transient = true;
        for k in 0..rec.len() {
            for i in 0..p {
                phi.iter_mut().for_each(|v| *v = 0.0);
                for (ia, ra) in rr.iter().enumerate() {
                    for j in 0..n {
                        phi[ia * n + j] = ra[(i, j)];
                    }
                    if !zero_d {
                        phi[nb + ia * p + i] = rec.u[ia][k];
                    }
                }
                if transient {
                    for j in 0..n {
                        phi[nb + nd + r * n + j] = cak[(i, j)];
                    }
                }
                let y = rec.y[i][k];
                yty += y * y;
                count += 1;
                // Rank-one update of the upper triangle, over the entries that can be
                // non-zero: B, D, and this record's initial state while it matters.
                active.clear();
                active.extend(0..nb + nd);
                if transient {
                    active.extend(nb + nd + r * n..nb + nd + (r + 1) * n);
                }
                for (ai, &row) in active.iter().enumerate() {
                    let pr = phi[row];
                    if pr == 0.0 {
                        continue;
                    }
                    rhs[row] += pr * y;
                    for &col in &active[ai..] {
                        normal[(row, col)] += pr * phi[col];
                    }
                }
            }
            for (ia, ra) in rr.iter_mut().enumerate() {
                rn.copy_from(c);
                rn.gemm(1.0, ra, a, rec.u[ia][k]);
                std::mem::swap(ra, &mut rn);
            }
            if transient {
                cak = &cak * a;
                transient = cak.amax() > 1e-14 * c.amax();
            }
        }
    }
    for row in 0..np {
        for col in 0..row {
            normal[(row, col)] = normal[(col, row)];
        }
    }
    if !normal.iter().all(|v| v.is_finite()) || !rhs.iter().all(|v| v.is_finite()) {
        return Err(SysIdError::Numerical(
            "output-error least squares: non-finite regressors",
        ));
    }
    // Scale to unit diagonal, then solve by SVD with a rank check.
    let scale: Vec<f64> = (0..np)
        .map(|k| normal[(k, k)].sqrt().max(f64::MIN_POSITIVE))
        .collect();
    let scaled = DMatrix::from_fn(np, np, |r, c| normal[(r, c)] / (scale[r] * scale[c]));
    let svd = scaled.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
    // Normal equations square the condition number: allow down to 1e-14 here.
    if rcond.is_nan() || rcond < 1e-14 {
        return Err(SysIdError::SingularLeastSquares {
            step: "output-error least squares for B, D",
            rcond,
        });
    }
    let b_scaled = DVector::from_fn(np, |k, _| rhs[k] / scale[k]);
    let theta_scaled = svd
        .solve(&b_scaled, 0.0)
        .map_err(|_| SysIdError::Numerical("output-error least squares: SVD solve"))?;
    let theta = DVector::from_fn(np, |k, _| theta_scaled[k] / scale[k]);
    // Residual sum of squares of the least-squares solution: y'y - θ' Φ'y.
    let rss = (yty - theta.dot(&rhs)).max(0.0);
    let b = DMatrix::from_fn(n, m, |j, ia| theta[ia * n + j]);
    let d = if zero_d {
        DMatrix::zeros(p, m)
    } else {
        DMatrix::from_fn(p, m, |i, ia| theta[nb + ia * p + i])
    };
    Ok(OutputErrorFit {
        b,
        d,
        mse: rss / count.max(1) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn recovers_b_d_and_ignores_initial_states_of_two_records() {
        let a = DMatrix::from_row_slice(2, 2, &[1.5, -0.7, 1.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.5, -0.2]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.3]);
        let d = DMatrix::from_element(1, 1, 0.1);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut records = Vec::new();
        for x0 in [[3.0, -1.0], [-2.0, 0.5]] {
            let mut x = DVector::from_row_slice(&x0);
            let mut rec = MimoRecord {
                u: vec![Vec::new()],
                y: vec![Vec::new()],
            };
            for _ in 0..400 {
                let u: f64 = rng.gen_range(-1.0..1.0);
                rec.u[0].push(u);
                rec.y[0].push((&c * &x)[0] + d[(0, 0)] * u);
                x = &a * x + &b * u;
            }
            records.push(rec);
        }
        let fit = fit_b_d(&records, &a, &c, false).unwrap();
        assert!((&fit.b - &b).amax() < 1e-9, "{}", fit.b);
        assert!((&fit.d - &d).amax() < 1e-9, "{}", fit.d);
        assert!(
            fit.mse < 1e-12,
            "noise-free records fit exactly: {}",
            fit.mse
        );
        // With the wrong A the free run cannot fit: the error is reported.
        let wrong = DMatrix::from_row_slice(2, 2, &[1.2, -0.5, 1.0, 0.0]);
        assert!(fit_b_d(&records, &wrong, &c, false).unwrap().mse > 1e-3);
    }
}
